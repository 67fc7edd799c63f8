"""Time integration of the Exudyn vehicle over a road input with a fixed step.

The road is sampled on the grid and prescribed to the road nodes through Exudyn's symbolic
user functions (``exudyn_models.roads.RoadTable``); sensors stored in memory record the
nodes' coordinates, rates and accelerations on the grid.
"""

from __future__ import annotations

import enum

import exudyn as exu
import exudyn.itemInterface as eii
import numpy as np

from exudyn_models import compat
from exudyn_models.roads import RoadTable
from harness.analysis.response import Response, step_count
from harness.engines import refuse_load_histories
from harness.engines.exudyn.system import (
    STANDARD_GRAVITY,
    build,
    check_model,
    quiet,
    silent_settings,
)
from harness.errors import BadInput, parse_enum
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["GRID_TIME_RTOL", "SPECTRAL_RADIUS", "Integrator", "integration_settings",
           "simulate", "solver_type"]

SOURCE = "exudyn"
#: Exudyn's default spectral radius at infinite frequency for generalized-alpha [-].
SPECTRAL_RADIUS = 0.9
#: Sensor times may differ from the grid k*dt by accumulated round-off only [fraction of dt].
GRID_TIME_RTOL = 1.0e-6


class Integrator(enum.Enum):
    """Exudyn's implicit time integrators, all with index-3 road constraints unless named."""

    #: Generalized-alpha (Chung-Hulbert), spectral radius ``SPECTRAL_RADIUS``.
    GENERALIZED_ALPHA = "generalized-alpha"
    #: Newmark beta = 1/4, gamma = 1/2 (the trapezoidal rule), index-3 constraints.
    TRAPEZOIDAL = "trapezoidal"
    #: Exudyn's ``TrapezoidalIndex2``: the same rule with velocity-level constraints (the road
    #: position is then only as good as the integral of u').
    TRAPEZOIDAL_INDEX2 = "trapezoidal-index2"


def simulate(model: Model, excitation: Excitation, *, t_end: float, dt: float,
             integrator: Integrator | str = Integrator.GENERALIZED_ALPHA,
             gravity: float = STANDARD_GRAVITY) -> Response:
    """Integrate the Exudyn vehicle over a road input with a fixed step.

    Parameters
    ----------
    model : Model
        The vehicle.
    excitation : Excitation
        Road inputs [m] with their rates [m/s]; sampled on the grid and prescribed to the road
        nodes through Exudyn's symbolic user functions.
    t_end : float
        Duration [s]; the grid is ``t = k dt``, k = 0..round(t_end / dt).
    dt : float
        The step of the integrator and of the grid [s].
    integrator : Integrator or str, optional
        Exudyn's integrator (default generalized-alpha).
    gravity : float, optional
        Gravitational acceleration [m/s^2]; coordinates are returned relative to the static
        equilibrium whatever its value.

    Returns
    -------
    Response
        Source ``"exudyn"``; q, qd, qdd in paper coordinates; u, ud as the road nodes moved.

    Raises
    ------
    BadInput
        For a model Exudyn cannot represent, an excitation of other inputs, a non-positive or
        non-finite ``t_end`` or ``dt``, ``dt > t_end``, or an unknown integrator.
    """
    check_model(model)
    inputs = model.input_names
    integrator = parse_enum(Integrator, integrator, "exudyn: integrator")
    steps, t_end, dt = step_count("exudyn", t_end, dt), float(t_end), float(dt)
    if not isinstance(excitation, Excitation) or tuple(excitation.inputs) != inputs:
        got = getattr(excitation, "inputs", type(excitation).__name__)
        raise BadInput(f"exudyn: the excitation must drive inputs {inputs}, got {got}")
    t = np.arange(steps + 1) * dt
    sample = excitation(t)
    refuse_load_histories("exudyn", excitation, sample.w)
    system = build(model, gravity=gravity, road=RoadTable(dt, sample.u, sample.ud))
    try:
        recorder = _Recorder(system)
        with quiet():
            system.mbs.SolveDynamic(integration_settings(integrator, steps, dt),
                                    solverType=solver_type(integrator))
        return recorder.response(model, t, integrator, dt)
    finally:
        system.release()


def solver_type(integrator: Integrator) -> exu.DynamicSolverType:
    """Exudyn's solver for ``integrator``."""
    if integrator is Integrator.TRAPEZOIDAL_INDEX2:
        return exu.DynamicSolverType.TrapezoidalIndex2
    return exu.DynamicSolverType.GeneralizedAlpha


def integration_settings(integrator: Integrator, steps: int, dt: float, *,
                         sensors: bool = True) -> exu.SimulationSettings:
    """Silent settings for ``steps`` steps of ``dt`` [s] with ``integrator``."""
    settings = silent_settings()
    ti = settings.timeIntegration
    ti.numberOfSteps = steps
    ti.endTime = steps * dt
    ti.generalizedAlpha.spectralRadius = SPECTRAL_RADIUS
    if integrator is Integrator.TRAPEZOIDAL:
        ti.generalizedAlpha.useNewmark = True
        ti.generalizedAlpha.newmarkBeta = 0.25
        ti.generalizedAlpha.newmarkGamma = 0.5
    compat.set_setting(settings, "solution.sensors.active", sensors)
    compat.set_setting(settings, "solution.sensors.writePeriod", dt)
    return settings


def time_slack(t: np.ndarray) -> float:
    """How far Exudyn's sensor times may be off the grid ``t`` [s]: ``GRID_TIME_RTOL`` of a
    step, or the round-off its time accumulates over the steps (``t += h``: up to one ulp of
    the time per step, four times ``n eps t_end``) where that is larger (long runs)."""
    dt = t[1] - t[0]
    return max(GRID_TIME_RTOL * dt, 4 * len(t) * np.finfo(float).eps * abs(t[-1]))


def _without_repeated_end(data: np.ndarray, samples: int, slack: float) -> np.ndarray:
    """``data`` without the record of a round-off step at the end: where the accumulated time
    of ``numberOfSteps`` steps falls a round-off short of ``endTime``, Exudyn takes one more
    step of that round-off and records it (seen on 461,600 steps of 62.5 us: a step of
    2.5e-10 s). The record of the last whole step is the grid's sample; the extra one is
    dropped only when it is within ``slack`` [s] (``time_slack``) of the one before, otherwise
    it stays and the length check refuses the run."""
    if data.shape[0] == samples + 1 and abs(data[-1, 0] - data[-2, 0]) <= slack:
        return data[:-1]
    return data


class _Recorder:
    """Sensors (stored in memory) of the coordinates, rates and accelerations of the nodes.

    Accelerations are recorded only for nodes that carry a paper coordinate (the response
    has no road acceleration); every sensor's times are checked against the grid at once.
    """

    _KINDS = ("Coordinates", "Coordinates_t", "Coordinates_tt")

    def __init__(self, system) -> None:
        self._mbs = system.mbs
        self._cmap = system.cmap
        self._sensors: dict[str, list[tuple[str, list[int], object]]] = {k: [] for k in
                                                                          self._KINDS}
        used = np.flatnonzero(np.any(system.cmap.P != 0.0, axis=0))
        for name, node in system.nodes.items():
            ltg = list(system.mbs.systemData.GetNodeLTGODE2(node))
            for kind in self._KINDS:
                if kind == "Coordinates_tt" and not np.isin(ltg, used).any():
                    continue
                self._sensors[kind].append((name, ltg, system.mbs.AddSensor(eii.SensorNode(
                    nodeNumber=node, storeInternal=True, writeToFile=False,
                    outputVariableType=getattr(exu.OutputVariableType, kind)))))
        system.mbs.Assemble()

    def _states(self, kind: str, t: np.ndarray) -> np.ndarray:
        """The recorded ODE2 coordinates (rates, accelerations) on the grid, (nt, size)."""
        out = np.zeros((len(t), self._cmap.size))
        worst, slack = 0.0, time_slack(t)
        for name, ltg, sensor in self._sensors[kind]:
            data = _without_repeated_end(np.asarray(self._mbs.GetSensorStoredData(sensor)),
                                         len(t), slack)
            if data.shape[0] != len(t):
                raise RuntimeError(f"exudyn: sensor of {name} {kind} recorded "
                                   f"{data.shape[0]} samples, the grid has {len(t)}")
            worst = max(worst, float(np.max(np.abs(data[:, 0] - t))))
            out[:, ltg] = data[:, 1:1 + len(ltg)]
        if worst > slack:
            raise RuntimeError(f"exudyn: {kind} sensors recorded off the grid by {worst:.3g} s")
        return out

    def response(self, model: Model, t: np.ndarray, integrator: Integrator,
                 dt: float) -> Response:
        x, v, a = (self._states(kind, t) for kind in self._KINDS)
        P, R = self._cmap.P, self._cmap.R  # noqa: N806
        return Response(SOURCE, model.coordinate_names, model.input_names, t,
                        q=x @ P.T, qd=v @ P.T, qdd=a @ P.T, u=x @ R.T, ud=v @ R.T,
                        integrator=integrator.value, dt=dt)
