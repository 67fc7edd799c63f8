"""Exudyn as a source: the half-car of ``exudyn_models/half_car.py`` in the paper's coordinates.

The model is built by ``exudyn_models.half_car.build_half_car`` from the parameter values only.
This adapter owns the one mapping between Exudyn's coordinates and the paper's (``COORDINATE_MAP``),
the two routes to M, K, S, G, H (``LinearisationMethod``), the undamped and damped eigenvalues
Exudyn computes, the static-equilibrium check, time integration over a road input, and the
``exudyn-step`` benchmark.

Exudyn's equations are ``M q'' + D q' + K q = f`` in its own letters (K stiffness, D damping);
the paper's are ``M q'' + K q' + S q = G u' + H u``. With ``P`` (4 x nODE2) and ``R``
(2 x nODE2) the signed selections of ``COORDINATE_MAP`` (``q = P x``, ``u = R x``), the paper's
matrices are ``M = P M_e P^T``, ``K = P D_e P^T``, ``S = P K_e P^T``, ``G = -P D_e R^T`` and
``H = -P K_e R^T``: the road terms move to the right-hand side.
"""

from __future__ import annotations

import contextlib
import dataclasses
import enum
import importlib
import importlib.util
import math
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from harness.analysis.response import Response
from harness.bench import Benchmark
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import Model

__all__ = [
    "COORDINATE_MAP",
    "SOURCE",
    "CoordinateMap",
    "Eigenvalues",
    "Equilibrium",
    "Integrator",
    "LinearisationMethod",
    "benchmark",
    "build",
    "coordinate_map",
    "eigenvalues",
    "equilibrium",
    "matrices",
    "simulate",
]

SOURCE = "exudyn"
#: Central-difference step in displacements for S and H [m, rad]: truncation (the pitch
#: geometry's sin) ~step^2 / 6 relative, round-off ~1e-16 * preload [N] / step absolute.
POSITION_STEP = 1.0e-5
#: Step in velocities for K and G [m/s, rad/s]: the damper forces are linear in the
#: velocities at a fixed pose (no truncation), so a large step only shrinks round-off.
VELOCITY_STEP = 1.0e-2
#: Exudyn's default spectral radius at infinite frequency for generalized-alpha [-].
SPECTRAL_RADIUS = 0.9
#: Sensor times may differ from the grid k*dt by accumulated round-off only [fraction of dt].
GRID_TIME_RTOL = 1.0e-6


def _half_car_module():
    """``exudyn_models.half_car``, imported by name or, outside the repository root, by path."""
    name = "exudyn_models.half_car"
    if name in sys.modules:
        return sys.modules[name]
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name not in ("exudyn_models", name):
            raise
    path = Path(__file__).resolve().parents[2] / "exudyn_models" / "half_car.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


half_car = _half_car_module()


class LinearisationMethod(enum.Enum):
    """How the matrices are obtained from Exudyn."""

    #: ``MainSystem.ComputeLinearizedSystem``: Exudyn's own mass matrix and Jacobians.
    EXUDYN = "exudyn-linearized"
    #: The harness's central differences of Exudyn's ODE2 right-hand side (the residual
    #: forces) under unit states, with Exudyn's mass matrix: the deformation method run on the
    #: engine.
    RESIDUAL = "residual-differences"


class Integrator(enum.Enum):
    """Exudyn's implicit time integrators, all with index-3 road constraints unless named."""

    #: Generalized-alpha (Chung-Hulbert), spectral radius ``SPECTRAL_RADIUS``.
    GENERALIZED_ALPHA = "generalized-alpha"
    #: Newmark beta = 1/4, gamma = 1/2 (the trapezoidal rule), index-3 constraints.
    TRAPEZOIDAL = "trapezoidal"
    #: Exudyn's ``TrapezoidalIndex2``: the same rule with velocity-level constraints (the road
    #: position is then only as good as the integral of u').
    TRAPEZOIDAL_INDEX2 = "trapezoidal-index2"


# -- coordinates ------------------------------------------------------------------------------
#: The one mapping: paper coordinate -> (node of ``HalfCarSystem``, node coordinate, sign).
#: Exudyn's x points forwards and its rotation is counter-clockwise, so a positive rotation
#: lifts the front (at x = +b1); the paper's pitch q4 lifts the rear: q4 = -rotation.
COORDINATE_MAP = {
    "q1": ("front_axle", 1, 1.0),
    "q2": ("rear_axle", 1, 1.0),
    "q3": ("body", 1, 1.0),
    "q4": ("body", 2, -1.0),
    "u1": ("road_front", 1, 1.0),
    "u2": ("road_rear", 1, 1.0),
}
_COORDINATES = ("q1", "q2", "q3", "q4")
_INPUTS = ("u1", "u2")


@dataclasses.dataclass(frozen=True)
class CoordinateMap:
    """``COORDINATE_MAP`` resolved to Exudyn's ODE2 indices of one assembled system.

    Parameters
    ----------
    size : int
        Number of Exudyn ODE2 coordinates.
    q_index, u_index : tuple of int
        The ODE2 index of each paper coordinate (q1..q4) and input (u1, u2).
    q_sign, u_sign : tuple of float
        The sign relating them: ``q_i = q_sign[i] * x[q_index[i]]``.
    """

    size: int
    q_index: tuple[int, ...]
    q_sign: tuple[float, ...]
    u_index: tuple[int, ...]
    u_sign: tuple[float, ...]

    @property
    def P(self) -> np.ndarray:  # noqa: N802 (the matrix's name)
        """Selection ``q = P x``, shape (4, size)."""
        return _selection(self.size, self.q_index, self.q_sign)

    @property
    def R(self) -> np.ndarray:  # noqa: N802
        """Selection ``u = R x``, shape (2, size)."""
        return _selection(self.size, self.u_index, self.u_sign)

    def to_exudyn(self, q: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        """Exudyn ODE2 vector (size,) of paper coordinates ``q`` (4,) and inputs ``u`` (2,)."""
        x = self.P.T @ np.asarray(q, dtype=float)
        return x if u is None else x + self.R.T @ np.asarray(u, dtype=float)


def _selection(size: int, index: tuple[int, ...], sign: tuple[float, ...]) -> np.ndarray:
    out = np.zeros((len(index), size))
    out[np.arange(len(index)), index] = sign
    return out


def coordinate_map(system) -> CoordinateMap:
    """Resolve ``COORDINATE_MAP`` on an assembled ``HalfCarSystem``."""
    def entry(name: str) -> tuple[int, float]:
        node, coordinate, sign = COORDINATE_MAP[name]
        ltg = system.mbs.systemData.GetNodeLTGODE2(getattr(system, node))
        return int(ltg[coordinate]), sign

    q = [entry(name) for name in _COORDINATES]
    u = [entry(name) for name in _INPUTS]
    return CoordinateMap(system.mbs.systemData.ODE2Size(), tuple(i for i, _ in q),
                         tuple(s for _, s in q), tuple(i for i, _ in u), tuple(s for _, s in u))


# -- validation -------------------------------------------------------------------------------
def _check_model(model: object) -> dict[str, float]:
    if not isinstance(model, Model):
        raise BadInput(f"exudyn: expected a harness Model, got {type(model).__name__}")
    if model.name != "half_car":
        raise BadInput(f"exudyn: the Exudyn model is the half_car only, got {model.name!r}")
    if model.coordinate_names != _COORDINATES or model.input_names != _INPUTS:
        raise BadInput(f"exudyn: {model.name}: expected coordinates {_COORDINATES} and inputs "
                       f"{_INPUTS}, got {model.coordinate_names} and {model.input_names}")
    values = model.values
    missing = [name for name in half_car.PARAMETER_NAMES if name not in values]
    if missing:
        raise BadInput(f"exudyn: {model.name}: missing parameter {missing[0]!r}")
    return {name: values[name] for name in half_car.PARAMETER_NAMES}


def _check_gravity(gravity: float) -> float:
    if isinstance(gravity, bool) or not isinstance(gravity, int | float) \
            or not math.isfinite(gravity) or gravity < 0.0:
        raise BadInput(f"exudyn: gravity must be a finite number >= 0 m/s^2, got {gravity!r}")
    return float(gravity)


def _enum(cls, value, what: str):
    if isinstance(value, cls):
        return value
    try:
        return cls(value)
    except ValueError:
        known = ", ".join(m.value for m in cls)
        raise BadInput(f"exudyn: unknown {what} {value!r} (known: {known})") from None


def _positive(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) \
            or not math.isfinite(value) or value <= 0.0:
        raise BadInput(f"exudyn: {name} must be a positive finite number of seconds, "
                       f"got {value!r}")
    return float(value)


# -- engine calls -----------------------------------------------------------------------------
@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence Exudyn's console output for the duration."""
    import exudyn as exu

    before = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        yield
    finally:
        exu.config.printToConsole = before


def _silent_settings():
    import exudyn as exu

    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.active = False
    settings.staticSolver.verboseMode = 0
    settings.timeIntegration.verboseMode = 0
    settings.show.computationTime = False
    settings.show.statistics = False
    settings.show.globalTimers = False
    return settings


def build(model: Model, *, gravity: float = half_car.STANDARD_GRAVITY, road=None):
    """The Exudyn half-car (``exudyn_models.half_car.HalfCarSystem``) of a harness model.

    Parameters
    ----------
    model : Model
        The ``half_car`` vehicle; only its parameter values are passed on.
    gravity : float, optional
        Gravitational acceleration [m/s^2].
    road : exudyn_models.half_car.RoadTable, optional
        Road samples; without, the road stays at 0.
    """
    values = _check_model(model)
    gravity = _check_gravity(gravity)
    with _quiet():
        return half_car.build_half_car(values, gravity=gravity, road=road)


# -- matrices ---------------------------------------------------------------------------------
def matrices(model: Model, *, method: LinearisationMethod | str = LinearisationMethod.EXUDYN,
             gravity: float = half_car.STANDARD_GRAVITY) -> Matrices:
    """M, K, S, G, H of the Exudyn half-car about its reference pose, in paper coordinates.

    Parameters
    ----------
    model : Model
        The ``half_car`` vehicle (its parameter values).
    method : LinearisationMethod or str, optional
        ``EXUDYN`` (``ComputeLinearizedSystem``) or ``RESIDUAL`` (central differences of
        Exudyn's residual forces, steps ``POSITION_STEP`` and ``VELOCITY_STEP``).
    gravity : float, optional
        Gravitational acceleration [m/s^2]; the springs are preloaded so that the reference
        pose is the static equilibrium, and the matrices do not depend on it.

    Returns
    -------
    Matrices
        Source ``"exudyn"``; M [kg, kg m^2], K [N s/m ...], S [N/m ...], G, H (4 x 2).

    Raises
    ------
    BadInput
        For a model other than the half_car, an unknown method or a bad gravity.
    """
    method = _enum(LinearisationMethod, method, "linearisation method")
    system = build(model, gravity=gravity)
    cmap = coordinate_map(system)
    with _quiet():
        if method is LinearisationMethod.EXUDYN:
            mass, stiffness, damping = system.mbs.ComputeLinearizedSystem(_silent_settings())
            parts = _from_exudyn(cmap, np.asarray(mass), np.asarray(stiffness),
                                 np.asarray(damping))
        else:
            parts = _from_residual(system, cmap)
    return Matrices(SOURCE, _COORDINATES, _INPUTS, parameters=model.values, **parts)


def _from_exudyn(cmap: CoordinateMap, mass: np.ndarray, stiffness: np.ndarray,
                 damping: np.ndarray) -> dict[str, np.ndarray]:
    P, R = cmap.P, cmap.R  # noqa: N806
    return {"M": P @ mass @ P.T, "K": P @ damping @ P.T, "S": P @ stiffness @ P.T,
            "G": -P @ damping @ R.T, "H": -P @ stiffness @ R.T}


class _Residual:
    """Exudyn's ODE2 right-hand side ``f(x, x')`` (``M x'' = f``) at chosen states."""

    def __init__(self, system) -> None:
        import exudyn as exu

        self._exu = exu
        self._mbs = system.mbs
        self._settings = _silent_settings()
        self._solver = exu.MainSolverImplicitSecondOrder()
        self._solver.InitializeSolver(self._mbs, self._settings)
        self._size = self._solver.GetODE2size()

    def __call__(self, x: np.ndarray, v: np.ndarray) -> np.ndarray:
        current = self._exu.ConfigurationType.Current
        self._mbs.systemData.SetODE2Coordinates(list(x), current)
        self._mbs.systemData.SetODE2Coordinates_t(list(v), current)
        self._solver.ComputeODE2RHS(self._mbs)
        return np.array(self._solver.GetSystemResidual()[:self._size])

    def mass(self) -> np.ndarray:
        self._solver.ComputeMassMatrix(self._mbs)
        return np.array(self._solver.GetSystemMassMatrix())[:self._size, :self._size]

    def close(self) -> None:
        zero = [0.0] * self._size
        self._mbs.systemData.SetODE2Coordinates(zero, self._exu.ConfigurationType.Current)
        self._mbs.systemData.SetODE2Coordinates_t(zero, self._exu.ConfigurationType.Current)
        self._solver.FinalizeSolver(self._mbs, self._settings)


def _from_residual(system, cmap: CoordinateMap) -> dict[str, np.ndarray]:
    """Unit states of the paper's coordinates and inputs, forces by central differences.

    Each column is ``(Q(+h e_j) - Q(-h e_j)) / 2h`` of the generalised forces ``Q = P f`` on
    q1..q4; ``S = -dQ/dq``, ``K = -dQ/dq'``, ``H = dQ/du``, ``G = dQ/du'``.
    """
    residual = _Residual(system)
    P = cmap.P  # noqa: N806
    # about the state 0 a step (eps + 0) - 0 is eps itself: exactly representable as written
    slots = {"q": (0, 4, POSITION_STEP), "qd": (4, 4, VELOCITY_STEP),
             "u": (8, 2, POSITION_STEP), "ud": (10, 2, VELOCITY_STEP)}

    def force(state: np.ndarray) -> np.ndarray:
        x = cmap.to_exudyn(state[0:4], state[8:10])
        v = cmap.to_exudyn(state[4:8], state[10:12])
        return P @ residual(x, v)

    def derivative(kind: str) -> np.ndarray:
        start, size, h = slots[kind]
        columns = []
        for j in range(size):
            step = np.zeros(12)
            step[start + j] = h
            columns.append((force(step) - force(-step)) / (2.0 * h))
        return np.column_stack(columns)

    try:
        parts = {"S": -derivative("q"), "K": -derivative("qd"), "H": derivative("u"),
                 "G": derivative("ud"), "M": P @ residual.mass() @ P.T}
    finally:
        residual.close()
    return parts


# -- eigenvalues and equilibrium --------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Eigenvalues:
    """Eigenvalues of the vehicle with the road held still, from ``ComputeODE2Eigenvalues``.

    The undamped ones come from Exudyn's matrices with the coordinates other than q1..q4
    deleted, the damped ones from its projection into the nullspace of the constraints: two
    routes to the same four degrees of freedom.

    Parameters
    ----------
    omega_squared : ndarray, shape (4,)
        Undamped ``omega^2`` [rad^2/s^2], ascending.
    damped : ndarray of complex, shape (8,)
        Eigenvalues of the damped first-order system [1/s], sorted by imaginary part then
        real part.
    """

    omega_squared: np.ndarray
    damped: np.ndarray

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies [Hz]."""
        return np.sqrt(self.omega_squared) / (2.0 * np.pi)


def eigenvalues(model: Model, *, gravity: float = half_car.STANDARD_GRAVITY) -> Eigenvalues:
    """Exudyn's eigenvalues of the half-car, every coordinate but q1..q4 held fixed.

    Parameters
    ----------
    model : Model
        The ``half_car`` vehicle.
    gravity : float, optional
        Gravitational acceleration [m/s^2].
    """
    system = build(model, gravity=gravity)
    cmap = coordinate_map(system)
    fixed = [i for i in range(cmap.size) if i not in cmap.q_index]
    with _quiet():
        omega2, _ = system.mbs.ComputeODE2Eigenvalues(
            _silent_settings(), constrainedCoordinates=fixed, ignoreAlgebraicEquations=True,
            useAbsoluteValues=False)
        # Exudyn 1.13.6 fails on computeComplexEigenvalues with constrainedCoordinates (its
        # first-order block uses the unreduced size); project into the nullspace of the
        # constraints instead (they hold every horizontal coordinate and the road).
        damped, _ = system.mbs.ComputeODE2Eigenvalues(
            _silent_settings(), computeComplexEigenvalues=True, useAbsoluteValues=False)
    damped = np.asarray(damped, dtype=complex)
    order = np.lexsort((damped.real, damped.imag))
    return Eigenvalues(np.sort(np.asarray(omega2, dtype=float)), damped[order])


@dataclasses.dataclass(frozen=True)
class Equilibrium:
    """The state of the Exudyn half-car at its reference pose, at rest, with gravity.

    Parameters
    ----------
    gravity : float
        Gravitational acceleration [m/s^2].
    force : ndarray, shape (4,)
        Residual generalised forces on q1..q4 [N, N, N, N m]; 0 in equilibrium.
    qdd : ndarray, shape (4,)
        Accelerations ``M^-1 force`` [m/s^2, rad/s^2]; 0 in equilibrium.
    weight : float
        Total weight of the vehicle [N], the scale of ``force``.
    """

    gravity: float
    force: np.ndarray
    qdd: np.ndarray
    weight: float


def equilibrium(model: Model, *, gravity: float = half_car.STANDARD_GRAVITY) -> Equilibrium:
    """Residual forces and accelerations of the half-car at rest in its reference pose."""
    values = _check_model(model)
    system = build(model, gravity=gravity)
    cmap = coordinate_map(system)
    with _quiet():
        residual = _Residual(system)
        try:
            force = cmap.P @ residual(np.zeros(cmap.size), np.zeros(cmap.size))
            mass = cmap.P @ residual.mass() @ cmap.P.T
        finally:
            residual.close()
    weight = (values["m1"] + values["m2"] + values["m3"]) * system.gravity
    return Equilibrium(system.gravity, force, np.linalg.solve(mass, force), weight)


# -- simulation -------------------------------------------------------------------------------
def simulate(model: Model, excitation: Excitation, *, t_end: float, dt: float,
             integrator: Integrator | str = Integrator.GENERALIZED_ALPHA,
             gravity: float = half_car.STANDARD_GRAVITY) -> Response:
    """Integrate the Exudyn half-car over a road input with a fixed step.

    Parameters
    ----------
    model : Model
        The ``half_car`` vehicle.
    excitation : Excitation
        Road inputs u1, u2 [m] with their rates [m/s]; sampled on the grid and prescribed to
        the road nodes through Exudyn's symbolic user functions.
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
        For a model other than the half_car, an excitation of other inputs, a non-positive or
        non-finite ``t_end`` or ``dt``, ``dt > t_end``, or an unknown integrator.
    """
    _check_model(model)
    integrator = _enum(Integrator, integrator, "integrator")
    t_end, dt = _positive("t_end", t_end), _positive("dt", dt)
    steps = round(t_end / dt)
    if steps < 1:
        raise BadInput(f"exudyn: dt = {dt} s is longer than t_end = {t_end} s")
    if not isinstance(excitation, Excitation) or tuple(excitation.inputs) != _INPUTS:
        got = getattr(excitation, "inputs", type(excitation).__name__)
        raise BadInput(f"exudyn: the excitation must drive inputs {_INPUTS}, got {got}")
    t = np.arange(steps + 1) * dt
    sample = excitation(t)
    road = half_car.RoadTable(dt, sample.u, sample.ud)
    system = build(model, gravity=gravity, road=road)
    recorder = _Recorder(system)
    with _quiet():
        system.mbs.SolveDynamic(_integration_settings(integrator, steps, dt),
                                solverType=_solver_type(integrator))
    return recorder.response(t, integrator, dt)


def _solver_type(integrator: Integrator):
    import exudyn as exu

    if integrator is Integrator.TRAPEZOIDAL_INDEX2:
        return exu.DynamicSolverType.TrapezoidalIndex2
    return exu.DynamicSolverType.GeneralizedAlpha


def _integration_settings(integrator: Integrator, steps: int, dt: float, *,
                          sensors: bool = True):
    settings = _silent_settings()
    ti = settings.timeIntegration
    ti.numberOfSteps = steps
    ti.endTime = steps * dt
    ti.generalizedAlpha.spectralRadius = SPECTRAL_RADIUS
    if integrator is Integrator.TRAPEZOIDAL:
        ti.generalizedAlpha.useNewmark = True
        ti.generalizedAlpha.newmarkBeta = 0.25
        ti.generalizedAlpha.newmarkGamma = 0.5
    settings.solution.sensors.active = sensors
    settings.solution.sensors.writePeriod = dt
    return settings


class _Recorder:
    """Sensors (stored in memory) of position, velocity and acceleration of every node used."""

    _KINDS = ("Coordinates", "Coordinates_t", "Coordinates_tt")

    def __init__(self, system) -> None:
        import exudyn as exu
        import exudyn.itemInterface as eii

        self._mbs = system.mbs
        self._sensors = {}
        for node in sorted({node for node, _, _ in COORDINATE_MAP.values()}):
            for kind in self._KINDS:
                self._sensors[node, kind] = system.mbs.AddSensor(eii.SensorNode(
                    nodeNumber=getattr(system, node), storeInternal=True, writeToFile=False,
                    outputVariableType=getattr(exu.OutputVariableType, kind)))
        system.mbs.Assemble()

    def _column(self, name: str, kind: str, t: np.ndarray) -> np.ndarray:
        node, coordinate, sign = COORDINATE_MAP[name]
        data = np.asarray(self._mbs.GetSensorStoredData(self._sensors[node, kind]))
        if data.shape[0] != len(t) or not np.allclose(data[:, 0], t, rtol=0.0,
                                                      atol=GRID_TIME_RTOL * (t[1] - t[0])):
            raise RuntimeError(f"exudyn: sensor of {node} {kind} recorded {data.shape[0]} "
                               f"samples off the grid of {len(t)}")
        return sign * data[:, 1 + coordinate]

    def response(self, t: np.ndarray, integrator: Integrator, dt: float) -> Response:
        def block(names, kind):
            return np.column_stack([self._column(name, kind, t) for name in names])

        return Response(SOURCE, _COORDINATES, _INPUTS, t,
                        q=block(_COORDINATES, "Coordinates"),
                        qd=block(_COORDINATES, "Coordinates_t"),
                        qdd=block(_COORDINATES, "Coordinates_tt"),
                        u=block(_INPUTS, "Coordinates"), ud=block(_INPUTS, "Coordinates_t"),
                        integrator=integrator.value, dt=dt)


# -- benchmark --------------------------------------------------------------------------------
def _bump(wheelbase: float, *, speed: float = 10.0, height: float = 0.05,
          length: float = 2.0, start: float = 0.5) -> Excitation:
    """A smooth (1 - cos) bump of ``height`` [m] and ``length`` [m] met at ``speed`` [m/s]."""
    delays = np.array([start, start + wheelbase / speed])

    def function(t: np.ndarray) -> InputSample:
        phase = (t[:, None] - delays) * (speed / length)
        inside = (phase >= 0.0) & (phase <= 1.0)
        arg = 2.0 * np.pi * phase
        rate = 2.0 * np.pi * speed / length
        u = np.where(inside, 0.5 * height * (1.0 - np.cos(arg)), 0.0)
        ud = np.where(inside, 0.5 * height * rate * np.sin(arg), 0.0)
        udd = np.where(inside, 0.5 * height * rate**2 * np.cos(arg), 0.0)
        return InputSample(u, ud, udd)

    return Excitation(_INPUTS, function, f"1-cos bump {height} m x {length} m at {speed} m/s")


def benchmark(model: Model | None = None, *, t_end: float = 10.0, dt: float = 1.0e-3,
              repeats: int = 5) -> Benchmark:
    """Cost per step of ``simulate`` against Exudyn solving the same model with no inputs.

    Both are timed end to end in this run (building the system included; the harness also
    samples the road, builds the symbolic road functions and reads its sensors back); the
    best of ``repeats`` runs of each is kept.

    Parameters
    ----------
    model : Model, optional
        The half_car (default: the shipped parameter set).
    t_end : float, optional
        Simulated duration [s].
    dt : float, optional
        Step [s].
    repeats : int, optional
        Runs of each; the fastest counts.
    """
    from harness.model.description import load_vehicle

    model = load_vehicle("half_car") if model is None else model
    values = _check_model(model)
    steps = round(t_end / dt)
    excitation = _bump(values["b1"] + values["b2"])

    def harness_run() -> None:
        simulate(model, excitation, t_end=t_end, dt=dt)

    def floor_run() -> None:
        with _quiet():
            system = half_car.build_half_car(values)
            system.mbs.SolveDynamic(
                _integration_settings(Integrator.GENERALIZED_ALPHA, steps, dt, sensors=False),
                solverType=_solver_type(Integrator.GENERALIZED_ALPHA))

    harness_best, floor_best = math.inf, math.inf
    for _ in range(repeats):  # interleaved, so that drifts of the machine hit both alike
        harness_best = min(harness_best, _timed(harness_run))
        floor_best = min(floor_best, _timed(floor_run))
    return Benchmark("exudyn-step", harness_best / steps, floor_best / steps, 2.0,
                     note=(f"half_car, generalized-alpha, {steps} steps of {dt} s, best of "
                           f"{repeats}; harness: simulate() over a 1-cos bump (symbolic road "
                           f"functions, sensors); floor: same model, road fixed, no user "
                           f"functions, no sensors; both include building the system"))


def _timed(run) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start
