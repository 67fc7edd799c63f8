"""Time responses with Drake's own integrators, the road prescribed at the integrators' times.

The diagram is the vehicle's plant and a road drive whose output, the actuation of the road
bodies, is ``m_road * u''(t)`` (plus the constant force that cancels the tyres' static load).
The road bodies are ``ROAD_MASS`` heavy with gravity off, so each road joint's acceleration is
``u''(t)`` to round-off (the tyre forces change it by less) at every time Drake evaluates the
derivatives. The road joints start at ``u(0)``, ``u'(0)`` and are integrated by the same
integrator as the vehicle: vehicle and road form one non-autonomous ODE that the integrator
solves to its own order, and the response records the road as the plant applied it (its joint
positions and rates). After every step the road joints are set back onto the road (``advance``),
so that a kink or a jump of u'' costs one step's error, not a drift. Two drives
(``RoadPrescription``), both exact where Drake looks:

``function``
    ``RoadDrive``, a leaf system that evaluates the excitation at the context's own time: any
    stage of any step, fixed or adapted (one Python call per derivative evaluation).
``table``
    ``road_table``, a C++ ``TrajectorySource``: a first-order hold through the excitation at
    ``k dt / 2``, which are all the stage times of the fixed-step Euler, RK2 and RK3 schemes;
    it equals ``function`` to round-off there (tested) and is the default for those schemes.

``Integrator`` lists Drake's integrators by their ``ResetIntegratorFromFlags`` schemes. The
error-controlled ones run with ``dt`` as the largest step and a target accuracy relative to
the road's largest displacement (``ACCURACY``); their ``-fixed`` variants take exactly ``dt``
(the convergence study measures their orders). The grid values are published by
``VectorLogSink``s every ``dt`` (the simulator ends a step on every publish time); q'' is the
plant's generalized-acceleration output at those times.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from harness.analysis.response import Response, step_count
from harness.errors import BadInput, parse_enum, positive_number
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import Model

from .build import DrakeVehicle, build

__all__ = ["ACCURACY", "Integrator", "RoadDrive", "RoadPrescription", "Scheme", "advance",
           "road_table", "simulate"]

SOURCE = "drake"
#: Target accuracy of the error-controlled integrators, relative to the road's largest
#: displacement [-]. On the convergence road at dt = 1e-3 s (measured): RK3 5.7e-6 (its
#: fixed step 1.5e-5), 1e-5 gives 1.4e-7; implicit Euler 2.6e-2 in 4200 steps, and far more
#: steps without a gain below (its local error control: 3.5e-3 in 10000 steps at 1e-4).
ACCURACY = 1e-3
#: Published sample times may differ from k dt by accumulated round-off [s / s].
GRID_RTOL = 1e-9


@dataclasses.dataclass(frozen=True)
class Scheme:
    """How one ``Integrator`` runs: Drake's scheme name, fixed step or not, its order."""

    flag: str
    fixed: bool
    order: int
    error_estimate: bool
    half_grid: bool = False


class Integrator(enum.Enum):
    """Drake's integrators (``pydrake.systems.analysis.GetIntegrationSchemes``)."""

    EXPLICIT_EULER = "explicit-euler"
    SEMI_EXPLICIT_EULER = "semi-explicit-euler"
    RK2 = "rk2"
    RK3_FIXED = "rk3-fixed"
    RK3 = "rk3"
    RK5 = "rk5"
    IMPLICIT_EULER_FIXED = "implicit-euler-fixed"
    IMPLICIT_EULER = "implicit-euler"
    RADAU3 = "radau3"

    @property
    def order(self) -> int:
        """The order of accuracy of the propagated solution [-]."""
        return _SCHEMES[self].order

    @property
    def scheme(self) -> Scheme:
        """Drake's scheme and how it is run."""
        return _SCHEMES[self]

    @classmethod
    def parse(cls, value: Integrator | str) -> Integrator:
        """An integrator from itself or its name, or BadInput listing Drake's."""
        if isinstance(value, str):
            value = value.strip().lower()
        return parse_enum(cls, value, "drake: --integrator")


_SCHEMES = {
    Integrator.EXPLICIT_EULER: Scheme("explicit_euler", True, 1, False, True),
    Integrator.SEMI_EXPLICIT_EULER: Scheme("semi_explicit_euler", True, 1, False, True),
    Integrator.RK2: Scheme("runge_kutta2", True, 2, False, True),
    Integrator.RK3_FIXED: Scheme("runge_kutta3", True, 3, True, True),
    Integrator.RK3: Scheme("runge_kutta3", False, 3, True),
    Integrator.RK5: Scheme("runge_kutta5", False, 5, True),
    Integrator.IMPLICIT_EULER_FIXED: Scheme("implicit_euler", True, 1, True, True),
    Integrator.IMPLICIT_EULER: Scheme("implicit_euler", False, 1, True),
    Integrator.RADAU3: Scheme("radau3", False, 3, True),
}


class RoadPrescription(enum.Enum):
    """How the road actuation reaches the plant (both give ``m_road u''(t)`` exactly)."""

    #: ``RoadDrive``: the excitation evaluated at the context's time, at any time.
    FUNCTION = "function"
    #: A ``TrajectorySource``: first-order hold of the excitation on the half-step grid,
    #: exact at the stage times of the fixed-step schemes with ``Scheme.half_grid``.
    TABLE = "table"


class RoadDrive(LeafSystem):
    """The road bodies' actuation [N]: ``m_road * u''(t) - static``, from the context's time.

    Parameters
    ----------
    vehicle : DrakeVehicle
        Gives the road joints' order and signs, the road mass and the static tyre load.
    excitation : Excitation
        u, u', u'' of the model's inputs [m, m/s, m/s^2].
    delay : float
        Evaluate the excitation at ``t - delay`` [s] (0; a fault for the negative controls).
    """

    def __init__(self, vehicle: DrakeVehicle, excitation: Excitation, *, delay: float = 0.0):
        super().__init__()
        self._excitation = excitation
        self._gain = vehicle.road_mass * vehicle.cmap.road_sign
        self._offset = -np.asarray(vehicle.road_static)
        self._delay = float(delay)
        self.DeclareVectorOutputPort("actuation", len(vehicle.cmap.inputs), self._calc,
                                     prerequisites_of_calc={self.time_ticket()})

    def _calc(self, context, output: BasicVector) -> None:
        sample = self._excitation(context.get_time() - self._delay)
        output.SetFromVector(self._gain * sample.udd[0] + self._offset)


def road_table(vehicle: DrakeVehicle, excitation: Excitation, steps: int, dt: float, *,
               delay: float = 0.0) -> tuple[TrajectorySource, InputSample]:
    """The road actuation [N] as a first-order hold through ``t = k dt / 2``, k = 0 .. 2 steps.

    At those times it equals ``RoadDrive`` to round-off; they are all the stage times of
    explicit Euler, RK2 (t, t + dt) and RK3 (t, t + dt/2, t + dt) at the step dt. Returns
    the source and the excitation on the grid ``k dt`` (evaluated once with the table).
    """
    times = np.arange(2 * steps + 1) * (0.5 * dt)
    half = excitation(times - delay)
    force = (vehicle.road_mass * vehicle.cmap.road_sign * half.udd
             - np.asarray(vehicle.road_static))
    grid = InputSample(half.u[::2], half.ud[::2], half.udd[::2])
    return TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, force.T)), grid


@dataclasses.dataclass(frozen=True)
class Run:
    """A built diagram ready to run: simulator, loggers and the vehicle."""

    simulator: Simulator
    state: object
    acceleration: object | None
    vehicle: DrakeVehicle


def diagram(vehicle: DrakeVehicle, drive: LeafSystem, dt: float, *, accelerations: bool) -> Run:
    """The plant driven by ``drive``, its state (and accelerations) published every ``dt``."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(vehicle.plant)
    builder.AddSystem(drive)
    road = plant.GetModelInstanceByName("road")
    builder.Connect(drive.get_output_port(0), plant.get_actuation_input_port(road))
    state = LogVectorOutput(plant.get_state_output_port(), builder, dt)
    acc = (LogVectorOutput(plant.get_generalized_acceleration_output_port(), builder, dt)
           if accelerations else None)
    return Run(Simulator(builder.Build()), state, acc, vehicle)


def configure(run: Run, integrator: Integrator, dt: float, accuracy: float) -> None:
    """Install ``integrator`` with the largest step ``dt`` [s] and Drake's ``accuracy``."""
    scheme = integrator.scheme
    drake_integrator = ResetIntegratorFromFlags(run.simulator, scheme.flag, dt)
    if scheme.error_estimate:
        drake_integrator.set_fixed_step_mode(scheme.fixed)
    if not scheme.fixed:
        drake_integrator.set_target_accuracy(accuracy)


def start(run: Run, u0: np.ndarray, ud0: np.ndarray) -> None:
    """Time 0, the vehicle at rest at the equilibrium, the roads at ``u0`` [m], ``ud0`` [m/s]."""
    plant, cmap = run.vehicle.plant, run.vehicle.cmap
    n = len(cmap.coordinates)
    root = run.simulator.get_mutable_context()
    root.SetTime(0.0)
    context = plant.GetMyMutableContextFromRoot(root)
    plant.SetPositions(context, cmap.positions(np.zeros(n), u0))
    plant.SetVelocities(context, cmap.velocities(np.zeros(n), ud0))
    for logger in (run.state, run.acceleration):
        if logger is not None:
            logger.FindMutableLog(root).Clear()
    run.simulator.Initialize()


def advance(run: Run, grid: InputSample, steps: int, dt: float) -> None:
    """Integrate step by step, the road joints put back on the road after every step.

    Within a step the road bodies follow ``u''`` at the integrator's own stage times; at
    ``k dt`` their positions and rates are set to ``u(k dt)``, ``u'(k dt)`` [m, m/s] (after
    the grid's values are published), as MuJoCo's adapter writes its road joints. Without
    it, a road whose rate jumps (C0: a jump of u' is an impulse u'' cannot carry) or whose
    u'' jumps inside a step (C1: the table's hold smears it) leaves the road bodies off the
    road for the rest of the run (measured on bump-10: 9 m after 3 s).
    """
    plant, cmap = run.vehicle.plant, run.vehicle.cmap
    context = plant.GetMyMutableContextFromRoot(run.simulator.get_mutable_context())
    # the road's entries of the state and their values on the grid, prepared once
    entries = np.concatenate([cmap.road_q, cmap.nq + np.asarray(cmap.road_v)])
    values = np.hstack([cmap.road_sign * grid.u, cmap.road_sign * grid.ud])
    advance_to = run.simulator.AdvanceTo
    for k in range(1, steps + 1):
        advance_to(k * dt)
        x = context.get_mutable_continuous_state_vector()
        state = x.CopyToVector()
        state[entries] = values[k]
        x.SetFromVector(state)


def samples(logger, run: Run, steps: int, dt: float) -> np.ndarray:
    """The published values on the grid ``k dt``, shape (steps + 1, size)."""
    log = logger.FindLog(run.simulator.get_context())
    times, data = log.sample_times(), log.data().T
    want = np.arange(steps + 1) * dt
    if len(times) != steps + 1 or np.max(np.abs(times - want)) > GRID_RTOL * max(want[-1], 1):
        raise RuntimeError(f"drake: published {len(times)} samples, expected {steps + 1} "
                           f"on the grid of {dt} s")
    return data


def _prescription(integrator: Integrator, road: RoadPrescription | str | None
                  ) -> RoadPrescription:
    if road is None:
        return (RoadPrescription.TABLE if integrator.scheme.half_grid
                else RoadPrescription.FUNCTION)
    road = parse_enum(RoadPrescription, road, "drake: road prescription")
    if road is RoadPrescription.TABLE and not integrator.scheme.half_grid:
        raise BadInput(f"drake: the road table is exact only at the stage times of fixed-step "
                       f"Euler, RK2 and RK3, not of {integrator.value}")
    return road


def simulate(model: Model, excitation: Excitation, *, t_end: float, dt: float,
             integrator: Integrator | str | None = None, accuracy: float = ACCURACY,
             road: RoadPrescription | str | None = None, road_delay: float = 0.0) -> Response:
    """The Drake vehicle's response to a prescribed road, from rest at the equilibrium.

    Parameters
    ----------
    model : Model
        Any description ``build`` can represent [SI].
    excitation : Excitation
        The road inputs [m] with their rates [m/s] and accelerations [m/s^2].
    t_end : float
        End time [s]; the grid is ``t = k dt``, ``k = 0 .. round(t_end / dt)``.
    dt : float
        The step [s] (the largest step of the error-controlled integrators).
    integrator : Integrator or str, optional
        Default ``rk3-fixed``.
    accuracy : float
        Target accuracy of the error-controlled integrators, relative to the road's largest
        displacement on the grid [-] (Drake's own measure is absolute for states below 1).
    road : RoadPrescription or str, optional
        ``table`` for the fixed-step schemes whose stages lie on the half-step grid,
        ``function`` otherwise (the default picks so).
    road_delay : float
        Drive the road with the excitation at ``t - road_delay`` [s]; 0 except to show that
        the response check catches a delayed road.

    Returns
    -------
    Response
        Source ``"drake"``: q, q', q'' from the equilibrium, and u, u' of the road joints.

    Raises
    ------
    BadInput
        For an unknown integrator, a bad grid, an excitation of other inputs, or a load with
        a time history.
    """
    integrator = Integrator.parse(Integrator.RK3_FIXED if integrator is None else integrator)
    steps, dt = step_count("drake", t_end, dt), float(dt)
    accuracy = positive_number("drake: accuracy", accuracy, "1")
    road = _prescription(integrator, road)
    if tuple(excitation.inputs) != model.input_names:
        raise BadInput(f"drake: the excitation drives {excitation.inputs}, the vehicle has "
                       f"inputs {model.input_names}")
    timed = [ld.name for ld in model.loads if ld.time is not None]
    if timed:
        raise BadInput(f"drake: load {timed[0]} of {model.name} has a time history; the Drake "
                       "plant applies no loads in time")
    vehicle = build(model)
    if road is RoadPrescription.TABLE:
        drive, grid = road_table(vehicle, excitation, steps, dt, delay=road_delay)
    else:
        drive = RoadDrive(vehicle, excitation, delay=road_delay)
        grid = excitation(np.arange(steps + 1) * dt - road_delay)
    run = diagram(vehicle, drive, dt, accelerations=True)
    peak = float(np.max(np.abs(grid.u))) or 1.0
    configure(run, integrator, dt, accuracy * peak)
    start(run, grid.u[0], grid.ud[0])
    advance(run, grid, steps, dt)
    state = samples(run.state, run, steps, dt)
    acc = samples(run.acceleration, run, steps, dt)
    cmap, nq = vehicle.cmap, vehicle.cmap.nq
    return Response(source=SOURCE, coordinates=model.coordinate_names,
                    inputs=model.input_names, t=np.arange(steps + 1) * dt,
                    q=cmap.paper_q(state[:, :nq]), qd=cmap.paper_v(state[:, nq:]),
                    qdd=cmap.paper_v(acc), u=cmap.paper_u(state[:, :nq]),
                    ud=cmap.paper_ud(state[:, nq:]), integrator=integrator.value, dt=dt)
