"""The vehicle in MuJoCo: the MJCF with the model's parameter values, at static equilibrium.

The model is ``mjcf/half_car.xml`` (package data, found through ``importlib.resources``),
written from the vehicle's geometry (axles on vertical slides, the body on a heave slide and a
pitch hinge through its centre of mass, tyres and suspensions as spatial tendons between sites
at the attachment points, a heavy road body on a vertical slide under each tyre). Only
parameter *values* come from the harness: ``build`` sets them through ``mujoco.MjSpec`` by
element name (``PARAMETER_TARGETS``) and never edits XML text.

The vehicle faces +x in the MJCF (front axle at x = +b1, rear at x = -b2) and the pitch hinge
turns about +y, so a positive hinge angle lowers the front and raises the rear: the paper's q4,
sign +1 (``COORDINATES``).
"""

from __future__ import annotations

import copy
import dataclasses
import enum
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np

from harness.engines.mujoco.coordinates import Axis, CoordinateMap
from harness.errors import BadInput
from harness.model.description import Model

__all__ = ["COORDINATES", "INPUTS", "MJCF_PATH", "PARAMETER_TARGETS", "Compiled", "Gravity",
           "build", "compiled", "mjcf_file"]

MODEL_NAME = "half_car"


def mjcf_file(name: str) -> Path:
    """The shipped MJCF ``mjcf/<name>.xml`` (package data) as a file path."""
    return Path(str(resources.files("mjcf").joinpath(f"{name}.xml")))


MJCF_PATH = mjcf_file(MODEL_NAME)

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


class Gravity(enum.Enum):
    """Whether the built model has gravity (with preloaded springs) or none (unloaded springs)."""

    ON = "on"
    OFF = "off"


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
    cmap = CoordinateMap.of(work, COORDINATES, INPUTS)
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


@dataclasses.dataclass(frozen=True)
class Compiled:
    """A compiled model, its data and its coordinate map."""

    m: mujoco.MjModel
    d: mujoco.MjData
    cmap: CoordinateMap


def compiled(model: Model, gravity: Gravity = Gravity.ON) -> Compiled:
    """``build`` the model and resolve its coordinate map."""
    m = build(model, gravity=gravity)
    return Compiled(m, mujoco.MjData(m), CoordinateMap.of(m, COORDINATES, INPUTS))
