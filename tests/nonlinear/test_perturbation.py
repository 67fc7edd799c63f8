"""The perturbation floor against the exact motion: the departure ``q2 + q3 + q4`` follows the
exact motion's distance from the linear one over the whole time history, within the allowance
for the higher orders (``REMAINDER_FACTOR`` times ``q4``), on two bumps of the half car; a
third derivative without Taylor's factor or with the rates' terms dropped, or a fourth without
its factor, misses it. On the pitch axes ``q2`` vanishes (and without the statics' free
lengths it does not); the kept derivatives are checked against central differences on reuse.
"""

import dataclasses
import functools

import numpy as np
import pytest

from harness.analysis.linear import exact_response
from harness.check.tolerances import Tolerance
from harness.equations.deformation import assemble
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nonlinear import perturbation as module
from harness.nonlinear.cache import CheckedCache, StaleCache
from harness.nonlinear.equations import derive
from harness.nonlinear.integrate import exact_motion
from harness.nonlinear.kinks import kink_times
from harness.nonlinear.perturbation import REMAINDER_FACTOR, perturbation
from harness.testing import assert_close

#: Input samples per step of the linear response the exact motion is measured from, per road:
#: its hold error (first order on the C0 bump, second on the C1 one) must stay below what the
#: departure leaves beyond ``q4`` (2.2e-7 and 1e-8 of the peak here, against allowances of
#: 1.6e-6 and 9.6e-7).
SUBSTEPS = {"bump-10": 2048, "smooth-bump-10": 256}
#: ``q2`` on the pitch axes, peak-normalised as the floor [-]: round-off of weight-sized sums
#: that cancel (measured 4e-18 on the cleat), against departures of 1e-6 .. 1e-3.
SECOND_ORDER_ROUNDOFF = Tolerance(
    "SECOND_ORDER_ROUNDOFF", 1e-14,
    "on the pitch axes D2R along the linear motion cancels to round-off (the module)")


@functools.cache
def _road(name: str):
    """The half car, the road, the exact motion and a fine linear response to it."""
    model = load_vehicle("half_car")
    scenario, matrices = get_scenario(name), assemble(model)
    excitation = scenario.excitation(model)
    linear = exact_response(matrices, excitation, t_end=scenario.duration, dt=scenario.dt,
                            substeps=SUBSTEPS[name])
    exact = exact_motion(model, excitation, linear.t, kinks=kink_times(scenario, model))
    return model, matrices, excitation, linear, exact.q


def _beyond(name: str):
    """The perturbation, and ``max_j max_t |(q_nl - q_lin - (q2 + q3 + q4))_j| / max_t
    |q_nl_j|`` [-]: what the exact departure leaves beyond it."""
    model, matrices, excitation, linear, exact = _road(name)
    found = perturbation(model, matrices, excitation, linear)
    gap = exact - linear.q - found.difference
    return found, float(np.max(np.max(np.abs(gap), axis=0) / np.max(np.abs(exact), axis=0)))


@pytest.mark.parametrize("name", ["smooth-bump-10", "bump-10"])
def test_the_departure_follows_the_exact_motion_over_the_whole_history(name):
    found, beyond = _beyond(name)
    assert 0 < beyond <= found.remainder, (
        f"{name}: q_nl - q_lin - (q2 + q3 + q4) is {beyond:.3e} of the peak, above the "
        f"allowance {found.remainder:.3e} = REMAINDER_FACTOR {REMAINDER_FACTOR} x q4")
    _, _, _, linear, exact = _road(name)
    departure = exact - linear.q
    measured = float(np.max(np.max(np.abs(departure), axis=0) / np.max(np.abs(exact), axis=0)))
    assert measured <= found.floor <= measured + 2 * found.remainder + found.error_estimate, (
        f"{name}: floor {found.floor:.4e} against the exact departure {measured:.4e}")
    assert found.error_estimate < 1e-2 * found.departure  # the hold: a percent of the floor


@pytest.mark.parametrize("wrong", ["third-factor", "third-rates", "fourth-factor"])
def test_control_a_wrong_derivative_misses_the_exact_motion(monkeypatch, wrong):
    """The third derivative without Taylor's 1/3! (1/2 in its place) or with its rates' terms
    dropped (the dampers' and the velocity products'), or the fourth with 1/3! for 1/4!:
    the departure leaves the exact one by more than twice the honest allowance."""
    honest_floor, _ = _beyond("smooth-bump-10")
    equations = derive(load_vehicle("half_car"))
    honest = module.derivatives(equations)
    n = len(equations.q)

    def rates_dropped(d, p):
        kept = np.array(d, dtype=float)
        kept[:, n:2 * n] = 0.0
        return honest.third(kept, p)
    planted = {"third-factor": {"third": lambda d, p: 3 * honest.third(d, p)},
               "third-rates": {"third": rates_dropped},
               "fourth-factor": {"fourth": lambda d, p: 4 * honest.fourth(d, p)}}[wrong]
    cache = CheckedCache("perturbation", module._derivatives, lambda kept, e: "")
    cache._values[equations] = dataclasses.replace(honest, **planted)
    monkeypatch.setattr(module, "_DERIVATIVES", cache)
    _, beyond = _beyond("smooth-bump-10")
    assert beyond > 2 * honest_floor.remainder, (
        f"{wrong}: {beyond:.3e} vs {honest_floor.remainder:.3e}")


def test_on_the_pitch_axes_the_second_order_vanishes_and_without_statics_it_does_not(
        monkeypatch):
    """The cancellation is each body's static moment balance (the module): with every free
    length 1 mm shorter than the statics' (the preloads no longer balance the weights'
    moments), ``q2`` is far above round-off."""
    model = load_vehicle("half_car")
    scenario, matrices = get_scenario("cleat-10"), assemble(model)
    excitation = scenario.excitation(model)
    linear = exact_response(matrices, excitation, t_end=scenario.duration, dt=scenario.dt,
                            substeps=8)
    honest = module.statics

    def off(*args):
        held = honest(*args)
        constants = held.constants.copy()
        first = len(model.values)  # then one free length per element [m]
        constants[first:first + len(model.elements)] -= 1e-3
        return dataclasses.replace(held, constants=constants)
    for statics, vanishes in ((honest, True), (off, False)):
        monkeypatch.setattr(module, "statics", statics)
        found = perturbation(model, matrices, excitation, linear)
        second = float(np.max(np.max(np.abs(found.second), axis=0)
                              / np.max(np.abs(linear.q), axis=0)))
        if vanishes:
            assert second <= SECOND_ORDER_ROUNDOFF.value, f"q2 {second:.1e}"
        else:
            assert second > 1e6 * SECOND_ORDER_ROUNDOFF.value, f"q2 {second:.1e}"


def test_the_kept_derivatives_are_checked_against_central_differences(monkeypatch):
    equations = derive(load_vehicle("half_car"))
    fresh = CheckedCache("perturbation", module._derivatives, module._same_derivatives)
    monkeypatch.setattr(module, "_DERIVATIVES", fresh)
    honest = module.derivatives(equations)
    assert module.derivatives(equations) is honest  # honest reuse passes the check
    for field, wrong in (("third", lambda d, p: 1.01 * honest.third(d, p)),
                         ("second", honest.third), ("fourth", honest.third)):
        fresh._values[equations] = dataclasses.replace(honest, **{field: wrong})
        fresh._checked.clear()
        with pytest.raises(StaleCache) as raised:
            module.derivatives(equations)
        assert f"perturbation cache of half_car: the kept value differs from the plain " \
            f"way's: its {field} derivative" in str(raised.value), str(raised.value)


def test_the_differences_agree_with_the_symbolic_derivatives_to_their_tolerance():
    """The check's own premise, at its test state: the fourth-order stencils against the
    compiled derivatives, relative to the first derivative (``DERIVATIVE_FD_RTOL``)."""
    from harness.nonlinear.compiled import compiled, evaluation_point

    equations = derive(load_vehicle("half_car"))
    at = evaluation_point(equations)
    n = len(equations.q)
    direction = np.concatenate([at["q"], at["qd"], at["qd"][::-1], at["r"]])
    first, second, third, fourth = module.central_differences(compiled(equations), direction,
                                                              n, at["p"])
    found = module.derivatives(equations)
    tolerance = Tolerance("DERIVATIVE_FD_RTOL", module.DERIVATIVE_FD_RTOL, "the module")
    scale = float(np.max(np.abs(first)))
    for name, got, want in (("second", found.second(direction[None], at["p"])[0], second),
                            ("third", found.third(direction[None], at["p"])[0], third),
                            ("fourth", found.fourth(direction[None], at["p"])[0], fourth)):
        gap = float(np.max(np.abs(got - want))) / scale
        assert gap <= tolerance.value, f"{name}: {gap:.1e} > {tolerance.value:g}"
    assert_close("the third derivative", found.third(direction[None], at["p"])[0], third,
                 Tolerance("THIRD_FD", 1e-6, "the stencil's truncation, measured 2e-8"))


def test_a_vehicle_of_given_free_lengths_is_refused():
    """It settles away from the described pose (``tests/nonlinear/free.toml``), about which the
    expansion is made: its floor is the exact motion's (``sources.paper_exact``)."""
    from pathlib import Path

    from harness.errors import BadInput
    from harness.model.toml import load_model

    model = load_model(Path(__file__).with_name("free.toml"))
    scenario, matrices = get_scenario("cleat-10"), assemble(model)
    excitation = scenario.excitation(model)
    linear = exact_response(matrices, excitation, t_end=scenario.duration, dt=scenario.dt)
    with pytest.raises(BadInput, match="free lengths are given"):
        perturbation(model, matrices, excitation, linear)
