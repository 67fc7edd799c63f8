"""Where a scenario's road input has a kink: the times at which u, u' or u'' of some wheel
jumps, so that a high-order integrator can restart there instead of stepping across."""

from __future__ import annotations

from harness.inputs.road import wheel_lags
from harness.inputs.scenarios import Scenario
from harness.model.description import Model

__all__ = ["kink_times"]


def kink_times(scenario: Scenario, model: Model) -> tuple[float, ...]:
    """Every time [s] a wheel of ``model`` crosses a breakpoint of the scenario's profile,
    sorted, within its duration (the leading wheel starts at s = 0 and wheel ``k`` runs its
    lag behind, as ``road.excitation`` drives them)."""
    lags = wheel_lags(model)
    times = {(b + lag) / scenario.speed for b in scenario.profile.breakpoints for lag in lags}
    return tuple(sorted(t for t in times if 0.0 < t < scenario.duration))
