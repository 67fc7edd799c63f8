"""The vehicle in MuJoCo: build, coordinate mapping, matrices by the deformation method, simulation.

The model is ``mjcf/half_car.xml``, written from the vehicle's geometry (axles on vertical
slides, the body on a heave slide and a pitch hinge through its centre of mass, tyres and
suspensions as spatial tendons between sites at the attachment points, a heavy road body on a
vertical slide under each tyre). Only parameter *values* come from the harness: ``build`` sets
them through ``mujoco.MjSpec`` by element name (``PARAMETER_TARGETS``) and never edits XML text.

Coordinates
-----------
``COORDINATES`` and ``INPUTS`` are the one mapping between MuJoCo's joints and the paper's
coordinates: a permutation (which joint) and a sign, ``paper = sign * (qpos - qpos0)``; velocities,
accelerations and generalized forces map with the same permutation and signs. The vehicle faces
+x in the MJCF (front axle at x = +b1, rear at x = -b2) and the pitch hinge turns about +y, so a
positive hinge angle lowers the front and raises the rear: the paper's q4, sign +1.

Matrices
--------
``matrices`` runs the deformation method on the engine: at the static equilibrium it moves one
coordinate, one velocity or one road coordinate / rate by a small step and reads the generalized
forces MuJoCo's inverse dynamics (``mj_inverse``) needs, by central differences; M comes from
``mj_fullM``. ``step_sweep`` measures the error against a reference for a range of steps, which
is where ``FD_STEP`` comes from; ``compare_inverse_fd`` and ``compare_state_matrix`` check the
result against MuJoCo's own ``mjd_inverseFD`` and against central differences of ``qacc``.

Integrators and the tendon damping
----------------------------------
All four spring-dampers are tendons whose two ends lie on different kinematic trees (road ↔
axle, axle ↔ body), so their damping couples degrees of freedom that MuJoCo's mass matrix does not
couple. How each integrator treats that damping, and the agreement with the exact linear
response it gives (measured on this model with MuJoCo 4.0.1, dt = 1e-3 s, a smooth
(1 - cos)^2 road of 10 um at 2 Hz, relative to each coordinate's peak):

``rk4``
    Classical Runge-Kutta, fully explicit: every stage re-evaluates the tendon damping, so the
    damping is integrated to fourth order like everything else. The road joints are part of the
    RK4 state; ``simulate`` drives them so that their sub-stages follow the road (see there),
    which keeps the fourth order (error ratio 14.5 from dt 4e-3 to 2e-3). Agreement 2e-9,
    floored by the reference's input hold; on a 1 cm road 2e-5, the engine's geometric
    nonlinearity (sin of the pitch), which the linear model omits.
``euler``
    Semi-implicit Euler. Its implicit damping ("eulerdamp") covers joint damping only; tendon
    damping is explicit. First order: 5.6e-3.
``implicitfast``, ``implicit``
    Implicit in velocity through ``qDeriv``, which keeps only the entries inside ``m.D_*``
    sparsity: for this model each tree's own block. The diagonal terms of every tendon
    damping and the body's heave-pitch coupling are implicit, the cross-tree couplings
    (axle-body, road-axle) explicit. First order, with the extra numerical dissipation of the
    implicit part: 7.8e-3 (``implicitfast``), 8.0e-3 (``implicit``, which adds only the RNE
    velocity derivative, zero here). The recorded accelerations (forward ``qacc``) differ by
    5e-2: the half-implicit damping excites the wheel-hop modes slightly.
``discrete``
    New in MuJoCo 4 ("discrete step map: constraint solve in the effective metric"). Measured
    to be backward Euler linearised on the whole system: its ``qacc`` solves
    (M + dt K + dt^2 S) a = f - dt S q', cross-tree tendon couplings included, so the damping
    and the stiffness are both implicit; ``qacc`` after the forward pass is this step
    acceleration, not the continuous one. First order and the most dissipative: 1.3e-2.
"""

from __future__ import annotations

import copy
import dataclasses
import enum
import time
from collections.abc import Callable, Mapping
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from harness.analysis.linear import state_space
from harness.analysis.response import Response
from harness.bench import Benchmark
from harness.check.compare import compare_matrices, relative_error
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import Model, load_vehicle

__all__ = [
    "COORDINATES",
    "FD_STEP",
    "INPUTS",
    "MJCF_PATH",
    "PARAMETER_TARGETS",
    "Agreement",
    "Axis",
    "CoordinateMap",
    "Equilibrium",
    "Gravity",
    "Integrator",
    "StepSweep",
    "benchmark",
    "build",
    "compare_inverse_fd",
    "compare_state_matrix",
    "equilibrium",
    "matrices",
    "simulate",
    "step_sweep",
]

SOURCE = "mujoco"
MODEL_NAME = "half_car"
MJCF_PATH = Path(__file__).resolve().parents[2] / "mjcf" / "half_car.xml"

#: Central-difference step [m, rad; m/s, rad/s] for the matrices, from ``step_sweep`` against
#: the assembler: the error is truncation, about 0.3 h^2 (sin and cos of the pitch), above
#: 1e-5 and round-off, about 3e-16 / h, below 1e-6; 1e-5 is the bottom (3e-11 worst, S).
FD_STEP = 1e-5
#: Steps [m, rad] that ``step_sweep`` tries by default.
SWEEP_STEPS = tuple(10.0 ** -k for k in range(1, 10))


# -- integrators ---------------------------------------------------------------------------
class Integrator(enum.Enum):
    """The integrators of MuJoCo 4 (``mujoco.mjtIntegrator``), by their MJCF names."""

    EULER = "euler"
    RK4 = "rk4"
    IMPLICIT = "implicit"
    IMPLICITFAST = "implicitfast"
    DISCRETE = "discrete"

    @property
    def mjt(self) -> mujoco.mjtIntegrator:
        """The ``mujoco.mjtIntegrator`` value."""
        return getattr(mujoco.mjtIntegrator, f"mjINT_{self.name}")

    @classmethod
    def parse(cls, value: Integrator | str) -> Integrator:
        """An integrator from itself or its name (any case).

        Raises
        ------
        BadInput
            For a name MuJoCo does not offer.
        """
        if isinstance(value, cls):
            return value
        try:
            return cls(str(value).strip().lower())
        except ValueError:
            known = ", ".join(i.value for i in cls)
            raise BadInput(f"--integrator {value}: not a MuJoCo integrator "
                           f"(known: {known})") from None


class Gravity(enum.Enum):
    """Whether the built model has gravity (with preloaded springs) or none (unloaded springs)."""

    ON = "on"
    OFF = "off"


# -- the coordinate mapping ----------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Axis:
    """One paper coordinate as one MuJoCo joint: ``paper = sign * (qpos - qpos0)``.

    Parameters
    ----------
    paper : str
        The paper's name (``q1`` .. ``q4``, ``u1``, ``u2``).
    joint : str
        The MJCF joint (a slide [m] or a hinge [rad]).
    sign : float
        +1 or -1.
    """

    paper: str
    joint: str
    sign: float


#: The vehicle's free coordinates: front axle, rear axle, body heave, body pitch.
COORDINATES = (
    Axis("q1", "front_axle_z", 1.0),
    Axis("q2", "rear_axle_z", 1.0),
    Axis("q3", "body_z", 1.0),
    Axis("q4", "body_pitch", 1.0),
)
#: The road under the front and the rear tyre.
INPUTS = (
    Axis("u1", "road_front_z", 1.0),
    Axis("u2", "road_rear_z", 1.0),
)


_SCALAR_JOINTS = (int(mujoco.mjtJoint.mjJNT_SLIDE), int(mujoco.mjtJoint.mjJNT_HINGE))


@dataclasses.dataclass(frozen=True)
class CoordinateMap:
    """``COORDINATES`` and ``INPUTS`` resolved to addresses in one compiled model.

    Parameters
    ----------
    qpos, dof : ndarray of int, shape (n,)
        Addresses of q1..q4 in ``qpos`` and in ``qvel`` / ``qacc`` / forces.
    sign : ndarray, shape (n,)
        Their signs.
    road_qpos, road_dof : ndarray of int, shape (m,)
        Addresses of u1, u2.
    road_sign : ndarray, shape (m,)
        Their signs.
    qpos0 : ndarray, shape (nq,)
        The reference pose (the static equilibrium) [m, rad].
    """

    qpos: np.ndarray
    dof: np.ndarray
    sign: np.ndarray
    road_qpos: np.ndarray
    road_dof: np.ndarray
    road_sign: np.ndarray
    qpos0: np.ndarray

    @classmethod
    def of(cls, m: mujoco.MjModel) -> CoordinateMap:
        """Resolve the mapping in ``m``.

        Raises
        ------
        BadInput
            If a joint of the mapping is missing or is not a slide or hinge.
        """
        def resolve(axes: tuple[Axis, ...]):
            qpos, dof = [], []
            for axis in axes:
                jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, axis.joint)
                if jid < 0:
                    raise BadInput(f"{MJCF_PATH.name}: no joint {axis.joint!r} for {axis.paper}")
                if int(m.jnt_type[jid]) not in _SCALAR_JOINTS:
                    raise BadInput(f"{MJCF_PATH.name}: joint {axis.joint!r} for {axis.paper} "
                                   "must be a slide or a hinge")
                qpos.append(m.jnt_qposadr[jid])
                dof.append(m.jnt_dofadr[jid])
            return (np.array(qpos), np.array(dof), np.array([a.sign for a in axes]))

        q, v, s = resolve(COORDINATES)
        rq, rv, rs = resolve(INPUTS)
        return cls(q, v, s, rq, rv, rs, np.array(m.qpos0))

    def q(self, qpos: np.ndarray) -> np.ndarray:
        """Paper coordinates [m, rad] from ``qpos`` of shape (..., nq)."""
        return self.sign * (qpos[..., self.qpos] - self.qpos0[self.qpos])

    def u(self, qpos: np.ndarray) -> np.ndarray:
        """Road coordinates [m] from ``qpos`` of shape (..., nq)."""
        return self.road_sign * (qpos[..., self.road_qpos] - self.qpos0[self.road_qpos])

    def v(self, vector: np.ndarray) -> np.ndarray:
        """Paper components of a velocity, acceleration or generalized force of shape (..., nv)."""
        return self.sign * vector[..., self.dof]

    def ud(self, qvel: np.ndarray) -> np.ndarray:
        """Road rates [m/s] from ``qvel`` of shape (..., nv)."""
        return self.road_sign * qvel[..., self.road_dof]

    def qpos_of(self, q: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``qpos`` [m, rad] for paper coordinates ``q`` (n,) and road coordinates ``u`` (m,)."""
        qpos = self.qpos0.copy()
        qpos[self.qpos] += self.sign * np.asarray(q, dtype=float)
        qpos[self.road_qpos] += self.road_sign * np.asarray(u, dtype=float)
        return qpos


# -- building the model --------------------------------------------------------------------
class _Field(enum.Enum):
    """What a parameter sets on an MJCF element."""

    MASS = "body mass [kg]"
    PITCH_INERTIA = "body diaginertia [kg m^2]"
    STIFFNESS = "tendon stiffness [N/m]"
    DAMPING = "tendon damping [N s/m]"
    BODY_X = "body x position [m]"
    SITE_X = "site x position [m]"


@dataclasses.dataclass(frozen=True)
class _Target:
    """One MJCF element field a parameter sets: ``field`` of element ``name`` = sign * value."""

    field: _Field
    name: str
    sign: float = 1.0


#: Which MJCF elements each parameter of the half car sets, by element name. The x positions
#: are MuJoCo's (front positive); the pitch inertia also fills the roll and yaw entries, which
#: act on nothing and must satisfy the triangle inequality.
PARAMETER_TARGETS: Mapping[str, tuple[_Target, ...]] = {
    "m1": (_Target(_Field.MASS, "front_axle"),),
    "m2": (_Target(_Field.MASS, "rear_axle"),),
    "m3": (_Target(_Field.MASS, "body"),),
    "J": (_Target(_Field.PITCH_INERTIA, "body"),),
    "c1": (_Target(_Field.STIFFNESS, "tyre_front"),),
    "c2": (_Target(_Field.STIFFNESS, "tyre_rear"),),
    "c3": (_Target(_Field.STIFFNESS, "suspension_front"),),
    "c4": (_Target(_Field.STIFFNESS, "suspension_rear"),),
    "k1": (_Target(_Field.DAMPING, "tyre_front"),),
    "k2": (_Target(_Field.DAMPING, "tyre_rear"),),
    "k3": (_Target(_Field.DAMPING, "suspension_front"),),
    "k4": (_Target(_Field.DAMPING, "suspension_rear"),),
    "b1": (_Target(_Field.BODY_X, "front_axle"), _Target(_Field.BODY_X, "road_front"),
           _Target(_Field.SITE_X, "body_front")),
    "b2": (_Target(_Field.BODY_X, "rear_axle", -1.0), _Target(_Field.BODY_X, "road_rear", -1.0),
           _Target(_Field.SITE_X, "body_rear", -1.0)),
}


def _element(spec: mujoco.MjSpec, target: _Target):
    if target.field in (_Field.STIFFNESS, _Field.DAMPING):
        return spec.tendon(target.name)
    if target.field is _Field.SITE_X:
        return spec.site(target.name)
    return spec.body(target.name)


def _set(element, target: _Target, value: float) -> None:
    value = target.sign * value
    match target.field:
        case _Field.MASS:
            element.mass = value
        case _Field.PITCH_INERTIA:
            element.inertia = [value, value, value]
        case _Field.STIFFNESS:
            element.stiffness = [value, 0.0, 0.0]
        case _Field.DAMPING:
            element.damping = [value, 0.0, 0.0]
        case _Field.BODY_X | _Field.SITE_X:
            element.pos = [value, element.pos[1], element.pos[2]]


def _check_vehicle(model: Model) -> None:
    if model.name != MODEL_NAME:
        raise BadInput(f"--source mujoco: {MJCF_PATH.name} models the {MODEL_NAME} vehicle only, "
                       f"got {model.name!r}")
    names = (tuple(a.paper for a in COORDINATES), tuple(a.paper for a in INPUTS))
    if (model.coordinate_names, model.input_names) != names:
        raise BadInput(f"--source mujoco: {model.name} must have coordinates {names[0]} and "
                       f"inputs {names[1]}, got {model.coordinate_names} {model.input_names}")


def _load_spec(path: Path) -> mujoco.MjSpec:
    try:
        return mujoco.MjSpec.from_file(str(path))
    except (ValueError, OSError) as exc:
        raise BadInput(f"{path}: MuJoCo cannot read it: {_first_line(exc)}") from None


def _compile(spec: mujoco.MjSpec, path: Path) -> mujoco.MjModel:
    try:
        return spec.compile()
    except ValueError as exc:
        raise BadInput(f"{path}: the vehicle does not compile with these parameters: "
                       f"{_first_line(exc)}") from None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _apply_parameters(spec: mujoco.MjSpec, model: Model, path: Path) -> None:
    for name, value in model.values.items():
        targets = PARAMETER_TARGETS.get(name)
        if targets is None:
            raise BadInput(f"--source mujoco: parameter {name} of {model.name} has no element "
                           f"in {path.name}")
        for target in targets:
            element = _element(spec, target)
            if element is None:
                raise BadInput(f"{path.name}: no {target.field.value.split()[0]} named "
                               f"{target.name!r} for parameter {name}")
            _set(element, target, value)


def _static_tendon_forces(m: mujoco.MjModel) -> np.ndarray:
    """Tendon forces [N] (positive pushing the ends apart) that hold the reference pose."""
    work = copy.copy(m)
    work.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SPRING
    d = mujoco.MjData(work)
    mujoco.mj_forward(work, d)
    cmap = CoordinateMap.of(work)
    moment = np.zeros((work.ntendon, work.nv))
    mujoco.mju_sparse2dense(moment, d.ten_J, work.ten_J_rownnz, work.ten_J_rowadr,
                            work.ten_J_colind)
    need = d.qfrc_bias[cmap.dof] - d.qfrc_passive[cmap.dof]
    forces, *_ = np.linalg.lstsq(moment[:, cmap.dof].T, need, rcond=None)
    if not np.allclose(moment[:, cmap.dof].T @ forces, need, rtol=1e-12, atol=1e-9):
        raise BadInput(f"{MJCF_PATH.name}: the tendons cannot hold the reference pose")
    return forces


def _preload(spec: mujoco.MjSpec, m: mujoco.MjModel, path: Path) -> None:
    """Set every tendon's springlength so that the reference pose is the static equilibrium."""
    forces = _static_tendon_forces(m)
    d = mujoco.MjData(m)
    mujoco.mj_fwdPosition(m, d)
    for i in range(m.ntendon):
        stiffness = m.tendon_stiffness[i]
        if forces[i] != 0.0 and stiffness <= 0.0:
            raise BadInput(f"{path.name}: tendon {m.tendon(i).name!r} has no stiffness and cannot "
                           f"carry its static load of {forces[i]:.6g} N")
        length = d.ten_length[i] + (forces[i] / stiffness if forces[i] != 0.0 else 0.0)
        spec.tendon(m.tendon(i).name).springlength = [length, length]


def build(model: Model, *, gravity: Gravity = Gravity.ON,
          mjcf: str | Path = MJCF_PATH) -> mujoco.MjModel:
    """Compile the MJCF with the parameter values of ``model``, at static equilibrium.

    Parameters
    ----------
    model : Model
        The half car (``model.name == "half_car"``) with its parameter values [SI].
    gravity : Gravity
        ``ON``: gravity on, each tendon's ``springlength`` preloaded by its static force [N] so
        that the reference pose is the static equilibrium. ``OFF``: no gravity, unloaded springs
        (the reference pose is the equilibrium as well).
    mjcf : str or Path
        The MJCF file [path]; the shipped ``mjcf/half_car.xml`` by default.

    Returns
    -------
    mujoco.MjModel

    Raises
    ------
    BadInput
        If the model is not the half car, a parameter has no element in the MJCF, an element is
        missing, or the model does not compile.
    """
    _check_vehicle(model)
    path = Path(mjcf)
    spec = _load_spec(path)
    _apply_parameters(spec, model, path)
    if gravity is Gravity.OFF:
        spec.option.gravity = [0.0, 0.0, 0.0]
    for axis in COORDINATES + INPUTS:
        if spec.joint(axis.joint) is None:
            raise BadInput(f"{path.name}: no joint {axis.joint!r} for {axis.paper}")
    _preload(spec, _compile(spec, path), path)
    return _compile(spec, path)


# -- matrices by the deformation method ----------------------------------------------------
@dataclasses.dataclass(frozen=True)
class _Engine:
    """A compiled model, its data and its coordinate map."""

    m: mujoco.MjModel
    d: mujoco.MjData
    cmap: CoordinateMap

    @classmethod
    def of(cls, model: Model, gravity: Gravity = Gravity.ON) -> _Engine:
        m = build(model, gravity=gravity)
        return cls(m, mujoco.MjData(m), CoordinateMap.of(m))


def _inverse_force(engine: _Engine, qpos: np.ndarray, qvel: np.ndarray,
                   qacc: np.ndarray) -> np.ndarray:
    """Generalized force [N, N m] on q1..q4 that ``mj_inverse`` needs for this motion."""
    d = engine.d
    d.qpos[:], d.qvel[:], d.qacc[:] = qpos, qvel, qacc
    mujoco.mj_inverse(engine.m, d)
    return engine.cmap.v(d.qfrc_inverse).copy()


def _representable(x: float, step: float) -> float:
    """A relative step ``step * max(1, |x|)`` made exact in floating point."""
    h = step * max(1.0, abs(x))
    return (x + h) - x


class _Slot(enum.Enum):
    QPOS = "qpos"
    QVEL = "qvel"
    QACC = "qacc"


def _force_derivative(engine: _Engine, slot: _Slot, address: int, sign: float,
                      step: float) -> np.ndarray:
    """Central difference of the inverse-dynamics force wrt one paper coordinate, shape (n,)."""
    base = {_Slot.QPOS: engine.cmap.qpos0, _Slot.QVEL: np.zeros(engine.m.nv),
            _Slot.QACC: np.zeros(engine.m.nv)}
    h = _representable(base[slot][address], step)
    forces = []
    for direction in (1.0, -1.0):
        state = {key: value.copy() for key, value in base.items()}
        state[slot][address] += direction * sign * h
        forces.append(_inverse_force(engine, state[_Slot.QPOS], state[_Slot.QVEL],
                                     state[_Slot.QACC]))
    return (forces[0] - forces[1]) / (2.0 * h)


def _columns(engine: _Engine, slot: _Slot, addresses, signs, step: float) -> np.ndarray:
    return np.column_stack([_force_derivative(engine, slot, int(a), float(s), step)
                            for a, s in zip(addresses, signs, strict=True)])


def _mass_matrix(engine: _Engine) -> np.ndarray:
    """M [kg, kg m, kg m^2] in paper coordinates from ``mj_fullM`` at the reference pose."""
    m, d, cmap = engine.m, engine.d, engine.cmap
    d.qpos[:], d.qvel[:] = cmap.qpos0, 0.0
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    return np.outer(cmap.sign, cmap.sign) * full[np.ix_(cmap.dof, cmap.dof)]


def _engine_matrices(engine: _Engine, model: Model, step: float) -> Matrices:
    cmap = engine.cmap
    return Matrices(
        source=SOURCE,
        coordinates=model.coordinate_names,
        inputs=model.input_names,
        M=_mass_matrix(engine),
        K=_columns(engine, _Slot.QVEL, cmap.dof, cmap.sign, step),
        S=_columns(engine, _Slot.QPOS, cmap.qpos, cmap.sign, step),
        G=-_columns(engine, _Slot.QVEL, cmap.road_dof, cmap.road_sign, step),
        H=-_columns(engine, _Slot.QPOS, cmap.road_qpos, cmap.road_sign, step),
        parameters=model.values,
    )


def matrices(model: Model, *, step: float = FD_STEP,
             gravity: Gravity = Gravity.ON) -> Matrices:
    """M, K, S, G, H of the MuJoCo model by the deformation method run on the engine.

    At the static equilibrium, each free coordinate, each velocity and each road coordinate and
    rate is moved by ``±step`` in turn and MuJoCo's inverse dynamics (``mj_inverse``) gives the
    generalized forces on q1..q4; their central differences are the columns of S, K, -H, -G.
    M comes from ``mj_fullM``.

    Parameters
    ----------
    model : Model
        The half car with its parameter values [SI].
    step : float
        Central-difference step [m for heave and road, rad for pitch; m/s, rad/s for rates],
        relative to ``max(1, |x|)``.
    gravity : Gravity
        Linearise the gravity-loaded, preloaded model (default) or the gravity-free one.

    Returns
    -------
    Matrices
        With source ``"mujoco"``, in the paper's coordinates and SI units.
    """
    return _engine_matrices(_Engine.of(model, gravity), model, _check_step(step))


def _check_step(step: float) -> float:
    if not (np.isfinite(step) and 0.0 < step < 1.0):
        raise BadInput(f"mujoco: finite-difference step must be in (0, 1), got {step!r}")
    return float(step)


# -- checks of the matrices ----------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Agreement:
    """Relative differences between two ways of obtaining the same matrices.

    Parameters
    ----------
    what : str
        The two ways compared.
    errors : mapping of str to float
        Per matrix, ``max |a - b| / max |b|`` (``b`` the reference) [-].
    """

    what: str
    errors: Mapping[str, float]

    @property
    def worst(self) -> float:
        """The largest of ``errors`` [-]."""
        return max(self.errors.values())


def matrix_errors(value: Matrices, reference: Matrices) -> dict[str, float]:
    """Relative error of each of M, K, S, G, H of ``value`` against ``reference`` [-]."""
    return compare_matrices(value, reference).errors


def compare_inverse_fd(model: Model, *, step: float = FD_STEP) -> Agreement:
    """The adapter's matrices against MuJoCo's own ``mjd_inverseFD`` at the equilibrium.

    ``mjd_inverseFD`` returns the transposed Jacobians of ``qfrc_inverse`` wrt qpos, qvel and
    qacc; in paper coordinates M = DfDa', K = DfDv', S = DfDq' (vehicle block) and
    G = -DfDv', H = -DfDq' (vehicle rows, road columns).

    Parameters
    ----------
    model : Model
        The half car [SI].
    step : float
        The step of both [m, rad, m/s, rad/s, m/s^2].

    Returns
    -------
    Agreement
        Relative difference per matrix, ``mjd_inverseFD`` against the adapter's.
    """
    engine = _Engine.of(model)
    ours = _engine_matrices(engine, model, _check_step(step))
    m, d, cmap = engine.m, engine.d, engine.cmap
    m.opt.integrator = Integrator.EULER.mjt  # mjd_inverseFD refuses RK4; irrelevant here
    d.qpos[:], d.qvel[:], d.qacc[:] = cmap.qpos0, 0.0, 0.0
    dfdq, dfdv, dfda = (np.zeros((m.nv, m.nv)) for _ in range(3))
    mujoco.mjd_inverseFD(m, d, step, False, dfdq, dfdv, dfda, None, None, None, None)
    veh = np.outer(cmap.sign, cmap.sign)
    road = np.outer(cmap.sign, cmap.road_sign)
    theirs = {
        "M": veh * dfda.T[np.ix_(cmap.dof, cmap.dof)],
        "K": veh * dfdv.T[np.ix_(cmap.dof, cmap.dof)],
        "S": veh * dfdq.T[np.ix_(cmap.dof, cmap.dof)],
        "G": -road * dfdv.T[np.ix_(cmap.dof, cmap.road_dof)],
        "H": -road * dfdq.T[np.ix_(cmap.dof, cmap.road_dof)],
    }
    return Agreement("mjd_inverseFD vs mj_inverse central differences",
                     {k: relative_error(v, ours.matrix(k)) for k, v in theirs.items()})


def _qacc(engine: _Engine, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    d = engine.d
    d.qpos[:], d.qvel[:] = qpos, qvel
    mujoco.mj_forward(engine.m, d)
    return engine.cmap.v(d.qacc).copy()


def _qacc_derivative(engine: _Engine, slot: _Slot, address: int, sign: float,
                     step: float) -> np.ndarray:
    cmap = engine.cmap
    h = _representable(0.0, step)
    out = []
    for direction in (1.0, -1.0):
        qpos, qvel = cmap.qpos0.copy(), np.zeros(engine.m.nv)
        (qpos if slot is _Slot.QPOS else qvel)[address] += direction * sign * h
        out.append(_qacc(engine, qpos, qvel))
    return (out[0] - out[1]) / (2.0 * h)


def qacc_state_matrices(model: Model, *, step: float = FD_STEP) -> tuple[np.ndarray, np.ndarray]:
    """A (2n, 2n) and B (2n, 2m) from central differences of ``qacc`` after ``mj_forward``.

    Parameters
    ----------
    model : Model
        The half car [SI].
    step : float
        Step [m, rad, m/s, rad/s].
    """
    engine = _Engine.of(model)
    cmap, step = engine.cmap, _check_step(step)

    def cols(slot, addresses, signs):
        return np.column_stack([_qacc_derivative(engine, slot, int(a), float(s), step)
                                for a, s in zip(addresses, signs, strict=True)])

    n, nu = len(cmap.qpos), len(cmap.road_qpos)
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [cols(_Slot.QPOS, cmap.qpos, cmap.sign), cols(_Slot.QVEL, cmap.dof, cmap.sign)]])
    b = np.block([[np.zeros((n, 2 * nu))],
                  [cols(_Slot.QPOS, cmap.road_qpos, cmap.road_sign),
                   cols(_Slot.QVEL, cmap.road_dof, cmap.road_sign)]])
    return a, b


def compare_state_matrix(model: Model, *, step: float = FD_STEP) -> Agreement:
    """A and B (``harness.linear.state_space`` of the adapter's matrices) against ``qacc``.

    The continuous state matrix from central differences of ``qacc`` after ``mj_forward``
    (``qacc_state_matrices``) against A = [[0, I], [-M^-1 S, -M^-1 K]] and the input matrix
    B = [[0, 0], [M^-1 H, M^-1 G]] built from ``matrices``.

    Returns
    -------
    Agreement
        Relative difference of A and of B, ``qacc`` differences against the matrices'.
    """
    system = state_space(matrices(model, step=step))
    a, b = system.A, system.B
    a_fd, b_fd = qacc_state_matrices(model, step=step)
    return Agreement("central differences of qacc vs A, B from M, K, S, G, H",
                     {"A": relative_error(a_fd, a), "B": relative_error(b_fd, b)})


@dataclasses.dataclass(frozen=True)
class StepSweep:
    """Error of the finite-difference matrices against a reference, per step.

    Parameters
    ----------
    steps : ndarray, shape (ns,)
        The steps tried [m, rad, m/s, rad/s].
    errors : mapping of str to ndarray, shape (ns,)
        Relative error of each of K, S, G, H per step [-].
    """

    steps: np.ndarray
    errors: Mapping[str, np.ndarray]

    @property
    def worst(self) -> np.ndarray:
        """The largest error over the matrices, per step [-], shape (ns,)."""
        return np.max(np.vstack(list(self.errors.values())), axis=0)

    @property
    def best_step(self) -> float:
        """The step with the smallest worst error [m, rad]."""
        return float(self.steps[int(np.argmin(self.worst))])


def step_sweep(model: Model, reference: Matrices, *,
               steps: tuple[float, ...] = SWEEP_STEPS) -> StepSweep:
    """Measure the error of K, S, G, H against ``reference`` for each step in ``steps``.

    Parameters
    ----------
    model : Model
        The half car [SI].
    reference : Matrices
        Matrices to compare with (the assembler's).
    steps : tuple of float
        Central-difference steps [m, rad, m/s, rad/s].
    """
    engine = _Engine.of(model)
    names = ("K", "S", "G", "H")
    errors = {name: [] for name in names}
    for step in steps:
        mats = _engine_matrices(engine, model, _check_step(step))
        for name in names:
            errors[name].append(relative_error(mats.matrix(name), reference.matrix(name)))
    return StepSweep(np.array(steps, float), {k: np.array(v) for k, v in errors.items()})


@dataclasses.dataclass(frozen=True)
class Equilibrium:
    """The reference pose as a static equilibrium.

    Parameters
    ----------
    qacc : ndarray, shape (n,)
        Accelerations of q1..q4 at rest in the reference pose, gravity on [m/s^2, rad/s^2].
    road_qacc : ndarray, shape (m,)
        Accelerations of the (unprescribed) road joints there [m/s^2].
    gravity_free : mapping of str to float
        Relative difference of each matrix, gravity-free against gravity-loaded [-].
    """

    qacc: np.ndarray
    road_qacc: np.ndarray
    gravity_free: Mapping[str, float]


def equilibrium(model: Model, *, step: float = FD_STEP) -> Equilibrium:
    """Show that the reference pose is the equilibrium and gravity leaves the linearisation alone.

    Parameters
    ----------
    model : Model
        The half car [SI].
    step : float
        Central-difference step of the matrices [m, rad, m/s, rad/s].
    """
    engine = _Engine.of(model)
    cmap = engine.cmap
    d = engine.d
    d.qpos[:], d.qvel[:] = cmap.qpos0, 0.0
    mujoco.mj_forward(engine.m, d)
    qacc, road = cmap.v(d.qacc).copy(), cmap.road_sign * d.qacc[cmap.road_dof]
    loaded = _engine_matrices(engine, model, _check_step(step))
    free = matrices(model, step=step, gravity=Gravity.OFF)
    return Equilibrium(qacc, road, matrix_errors(free, loaded))


# -- simulation ----------------------------------------------------------------------------
#: The integrator actuators that drive the road joints of ``INPUTS``, in the same order.
ROAD_DRIVES = ("road_front_drive", "road_rear_drive")


@dataclasses.dataclass(frozen=True)
class _Drives:
    """Addresses of the road drives: ``act`` in ``d.act``, ``ctrl`` in ``d.ctrl``; gains [N]."""

    act: np.ndarray
    ctrl: np.ndarray
    gain: np.ndarray

    @classmethod
    def of(cls, m: mujoco.MjModel, cmap: CoordinateMap) -> _Drives:
        act, ctrl, gain = [], [], []
        for name, dof in zip(ROAD_DRIVES, cmap.road_dof, strict=True):
            aid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            if aid < 0 or m.actuator_actnum[aid] != 1 or m.actuator_gainprm[aid, 0] == 0.0:
                raise BadInput(f"{MJCF_PATH.name}: no integrator actuator {name!r} with a gain")
            if m.jnt_dofadr[m.actuator_trnid[aid, 0]] != dof:
                raise BadInput(f"{MJCF_PATH.name}: actuator {name!r} must drive its road joint")
            act.append(m.actuator_actadr[aid])
            ctrl.append(aid)
            gain.append(m.actuator_gainprm[aid, 0])
        return cls(np.array(act), np.array(ctrl), np.array(gain))


@dataclasses.dataclass(frozen=True)
class _Road:
    """The road prescription on the grid, in MuJoCo's units of the road joints and drives.

    ``qpos``, ``qvel``, ``act`` and ``ctrl`` (nt, m) are written before each step; ``static``
    (m,) is the applied force that carries the tyres' static load, set once.
    """

    u: np.ndarray
    ud: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    act: np.ndarray
    ctrl: np.ndarray
    static: np.ndarray


def _grid(t_end: float, dt: float) -> int:
    for name, value in (("t_end", t_end), ("dt", dt)):
        if not (isinstance(value, int | float) and np.isfinite(value) and value > 0.0):
            raise BadInput(f"mujoco: {name} must be a positive number of seconds, got {value!r}")
    steps = round(t_end / dt)
    if steps < 1:
        raise BadInput(f"mujoco: t_end {t_end} s is shorter than one step dt {dt} s")
    return steps


def _road_plan(engine: _Engine, excitation: Excitation, steps: int, dt: float) -> _Road:
    """Evaluate the excitation once, on the grid and at the RK4 stage times, and plan the road.

    The drive's act is the road acceleration at the start of the step and its ctrl the rate
    that makes it the acceleration at mid-step when RK4 evaluates its stages 2 and 3 (act grows
    by ctrl * dt / 2 by then): RK4 then integrates the road as the non-autonomous system it is.
    """
    cmap, m, d = engine.cmap, engine.m, engine.d
    drives = _Drives.of(m, cmap)
    half = excitation(np.arange(2 * steps + 1) * (0.5 * dt))
    u, ud, udd = half.u[::2], half.ud[::2], half.udd
    start, mid = udd[::2], np.vstack([udd[1::2], udd[-1:]])
    d.qpos[:], d.qvel[:], d.act[:] = cmap.qpos0, 0.0, 0.0
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    per_accel = cmap.road_sign * full[cmap.road_dof, cmap.road_dof] / drives.gain
    # The static load on the road joints (tyre preloads; the road's weight is compensated).
    static = d.qfrc_bias[cmap.road_dof] - d.qfrc_passive[cmap.road_dof]
    return _Road(u=u, ud=ud,
                 qpos=np.ascontiguousarray(cmap.qpos0[cmap.road_qpos] + cmap.road_sign * u),
                 qvel=np.ascontiguousarray(cmap.road_sign * ud),
                 act=np.ascontiguousarray(per_accel * start),
                 ctrl=np.ascontiguousarray(per_accel * 2.0 * (mid - start) / dt),
                 static=static)


def _advance(integrator: Integrator) -> Callable[[mujoco.MjModel, mujoco.MjData], None]:
    """The integration part of ``mj_step`` (the forward pass is done by the caller)."""
    match integrator:
        case Integrator.EULER:
            return mujoco.mj_Euler
        case Integrator.RK4:
            return lambda m, d: mujoco.mj_RungeKutta(m, d, 4)
        case Integrator.IMPLICIT | Integrator.IMPLICITFAST:
            return mujoco.mj_implicit
        case Integrator.DISCRETE:
            return mujoco.mj_step  # no separate entry point; repeats the forward pass


def _slice(addresses: np.ndarray) -> slice | np.ndarray:
    """A slice for contiguous addresses (cheaper to assign through than an index array)."""
    first = int(addresses[0])
    if np.array_equal(addresses, np.arange(first, first + len(addresses))):
        return slice(first, first + len(addresses))
    return addresses


@dataclasses.dataclass(frozen=True)
class _Trajectory:
    """Raw MuJoCo state on the grid: qpos (nt, nq), qvel and qacc (nt, nv)."""

    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray


def _step_loop(engine: _Engine, road: _Road, advance) -> _Trajectory:
    """Step through the grid: write the road, forward, record, integrate.

    Everything per step is a write into a view cached before the loop; no array is allocated.
    """
    m, d, cmap = engine.m, engine.d, engine.cmap
    drives = _Drives.of(m, cmap)
    nt = len(road.qpos)
    out = _Trajectory(np.empty((nt, m.nq)), np.empty((nt, m.nv)), np.empty((nt, m.nv)))
    mujoco.mj_resetData(m, d)
    d.qfrc_applied[cmap.road_dof] = road.static
    qpos, qvel, qacc, act, ctrl = d.qpos, d.qvel, d.qacc, d.act, d.ctrl
    rq, rv, ra, rc = (_slice(a) for a in (cmap.road_qpos, cmap.road_dof, drives.act,
                                           drives.ctrl))
    road_q, road_v, road_a, road_c = road.qpos, road.qvel, road.act, road.ctrl
    out_q, out_v, out_a = out.qpos, out.qvel, out.qacc
    forward = mujoco.mj_forward
    last = nt - 1
    for k in range(nt):
        qpos[rq] = road_q[k]
        qvel[rv] = road_v[k]
        act[ra] = road_a[k]
        ctrl[rc] = road_c[k]
        forward(m, d)
        out_q[k] = qpos
        out_v[k] = qvel
        out_a[k] = qacc
        if k < last:
            advance(m, d)
    return out


def _integrate(engine: _Engine, model: Model, excitation: Excitation, steps: int, dt: float,
               integrator: Integrator) -> Response:
    engine.m.opt.timestep = dt
    engine.m.opt.integrator = integrator.mjt
    road = _road_plan(engine, excitation, steps, dt)
    raw = _step_loop(engine, road, _advance(integrator))
    cmap = engine.cmap
    return Response(source=SOURCE, coordinates=model.coordinate_names,
                    inputs=model.input_names, t=np.arange(steps + 1) * dt,
                    q=cmap.q(raw.qpos), qd=cmap.v(raw.qvel), qdd=cmap.v(raw.qacc),
                    u=road.u, ud=road.ud, integrator=integrator.value, dt=dt)


def simulate(model: Model, excitation: Excitation, *, t_end: float, dt: float,
             integrator: Integrator | str = Integrator.RK4) -> Response:
    """The MuJoCo vehicle's response to a prescribed road, from rest at the equilibrium.

    The excitation is evaluated once, on the grid and at the half steps (RK4's stage times).
    Before each step the road joints' position and velocity are written, and each road's
    integrator actuator is set so that its force is ``m_road * u''`` at the stage times
    (``act`` = u''(t), ``ctrl`` = 2 (u''(t + dt/2) - u''(t)) / dt, scaled by road mass / gain):
    inside RK4's sub-stages the road joints then follow the road exactly as RK4 would follow
    a prescribed u(t). The tyres' static load on the road bodies is cancelled by a constant
    ``qfrc_applied``.

    Parameters
    ----------
    model : Model
        The half car [SI].
    excitation : Excitation
        The road inputs u1, u2 [m] with their rates [m/s] and accelerations [m/s^2].
    t_end : float
        End time [s]; the grid is ``t = k * dt``, ``k = 0 .. round(t_end / dt)``.
    dt : float
        The MuJoCo time step [s].
    integrator : Integrator or str
        ``euler``, ``rk4``, ``implicit``, ``implicitfast`` or ``discrete`` (see the module
        docstring for what each does with the tendon damping).

    Returns
    -------
    Response
        Source ``"mujoco"``: q, q', q'' from the equilibrium (q'' is MuJoCo's ``qacc`` at each
        grid time after the forward pass; for ``discrete`` that is the step's implicit
        acceleration), and u, u' as written to the road joints.

    Raises
    ------
    BadInput
        For an unknown integrator, a non-positive ``t_end`` or ``dt``, or an excitation for
        other inputs than the model's.
    """
    integrator = Integrator.parse(integrator)
    steps = _grid(t_end, dt)
    if tuple(excitation.inputs) != model.input_names:
        raise BadInput(f"mujoco: the excitation drives {excitation.inputs}, the vehicle has "
                       f"inputs {model.input_names}")
    return _integrate(_Engine.of(model), model, excitation, steps, float(dt), integrator)


# -- benchmark -----------------------------------------------------------------------------
def _benchmark_excitation(inputs: tuple[str, ...], delay: float) -> Excitation:
    """A smooth sinusoidal road, 2 cm at 1.5 Hz, reaching the rear tyre ``delay`` s later."""
    amplitude, omega = 0.02, 2.0 * np.pi * 1.5

    def function(t: np.ndarray) -> InputSample:
        phase = omega * (t[:, None] - np.array([0.0, delay]))
        return InputSample(amplitude * np.sin(phase), amplitude * omega * np.cos(phase),
                           -amplitude * omega**2 * np.sin(phase))
    return Excitation(tuple(inputs), function, "sine 2 cm, 1.5 Hz")


def _best_time(function: Callable[[], object], repeats: int) -> float:
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def benchmark(*, t_end: float = 10.0, dt: float = 1e-3, repeats: int = 5,
              integrator: Integrator = Integrator.RK4) -> Benchmark:
    """Cost per step of ``simulate``'s loop against ``mujoco.rollout`` on the same model.

    Both run the default half car for ``round(t_end / dt)`` steps with the same integrator.
    The harness's way is ``simulate`` without the model compilation: evaluating the road,
    writing the road joints and drives each step, the forward pass, recording, integrating
    and mapping to paper coordinates. The baseline is ``rollout.rollout`` on the same compiled
    model, the roads driven by their actuators only (rollout cannot write qpos): controls =
    the same drive rates and the static road load, prepared beforehand. Each is the best of
    ``repeats`` runs after a warm-up, in the same process.

    Parameters
    ----------
    t_end : float
        Simulated time [s].
    dt : float
        Time step [s].
    repeats : int
        Timed runs of each [-].
    integrator : Integrator
        The integrator of both.

    Returns
    -------
    Benchmark
        ``"mujoco-step"``: seconds per step of each, target ratio 2.
    """
    model = load_vehicle(MODEL_NAME)
    engine = _Engine.of(model)
    steps = _grid(t_end, dt)
    excitation = _benchmark_excitation(model.input_names, delay=0.1)
    m = engine.m
    m.opt.timestep, m.opt.integrator = dt, integrator.mjt

    def ours():
        _integrate(engine, model, excitation, steps, dt, integrator)

    road = _road_plan(engine, excitation, steps, dt)
    drives = _Drives.of(m, engine.cmap)
    spec = mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED
    control = np.zeros((1, steps, m.nu + m.nv))
    control[0][:, drives.ctrl] = road.ctrl[:-1]
    control[0][:, m.nu + engine.cmap.road_dof] = road.static
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    native_data = mujoco.MjData(m)
    native_data.act[drives.act] = road.act[0]
    state0 = np.zeros((1, mujoco.mj_stateSize(m, full)))
    mujoco.mj_getState(m, native_data, state0[0], full)

    def native():
        rollout.rollout(m, native_data, state0, control, control_spec=spec, nstep=steps)

    ours()
    native()
    seconds = _best_time(ours, repeats) / steps
    baseline = _best_time(native, repeats) / steps
    return Benchmark(
        name="mujoco-step", seconds=seconds, baseline_seconds=baseline, target_ratio=2.0,
        note=(f"half_car, {steps} steps of {dt:g} s, {integrator.value}, best of {repeats}: "
              "simulate's loop (road written each step, recorded, mapped) vs mujoco.rollout "
              "on the same model, roads driven by their actuators"))
