"""The hand-written half car (``mjcf/half_car.xml``): the independent anchor of the generator.

The MJCF was written by hand from the vehicle's geometry (axles on vertical slides, the body on
a heave slide and a pitch hinge through its centre of mass, tyres and suspensions as spatial
tendons between sites at the attachment points, a heavy road body on a vertical slide under
each tyre). Only parameter *values* come from the harness: they are set through
``mujoco.MjSpec`` by element name (``PARAMETER_TARGETS``), never by editing XML text. The tests
check that the model generated from the description (``parts``) gives the same matrices and
responses as this one.

The vehicle faces +x in the MJCF (front axle at x = +b1, rear at x = -b2) and the pitch hinge
turns about +y, so a positive hinge angle lowers the front and raises the rear: the paper's q4,
sign +1 (``COORDINATES``).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping
from importlib import resources
from pathlib import Path

import mujoco

import harness.engines.mujoco.compat as compat
from harness.engines.mujoco.blueprint import Blueprint
from harness.engines.mujoco.coordinates import Axis
from harness.errors import BadInput
from harness.model.description import Model

__all__ = ["COORDINATES", "INPUTS", "MJCF_PATH", "PARAMETER_TARGETS", "ROAD_DRIVES",
           "anchor_blueprint", "first_line", "mjcf_file"]

MODEL_NAME = "half_car"


def mjcf_file(name: str) -> Path:
    """A shipped MJCF file ``mjcf/<name>`` (package data) as a path."""
    return Path(str(resources.files("mjcf").joinpath(name)))


MJCF_PATH = mjcf_file(f"{MODEL_NAME}.xml")

#: The hand-written vehicle's free coordinates: front axle, rear axle, body heave, body pitch.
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
#: The integrator actuators that drive the road joints of ``INPUTS``, in the same order.
ROAD_DRIVES = ("road_front_drive", "road_rear_drive")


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
        return compat.element(spec, "tendon", target.name)
    if target.field is _Field.SITE_X:
        return compat.element(spec, "site", target.name)
    return compat.element(spec, "body", target.name)


def _set(element, target: _Target, value: float) -> None:
    value = target.sign * value
    match target.field:
        case _Field.MASS:
            element.mass = value
        case _Field.PITCH_INERTIA:
            element.inertia = [value, value, value]
        case _Field.STIFFNESS:
            element.stiffness = compat.tendon_coefficient(value)
        case _Field.DAMPING:
            element.damping = compat.tendon_coefficient(value)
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
        raise BadInput(f"{path}: MuJoCo cannot read it: {first_line(exc)}") from None


def first_line(exc: BaseException) -> str:
    """The first line of an exception's message (MuJoCo's are several lines long)."""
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


def anchor_blueprint(model: Model, mjcf: str | Path = MJCF_PATH) -> Blueprint:
    """The hand-written MJCF with the parameter values of ``model`` (the half car only).

    Raises
    ------
    BadInput
        If the model is not the half car, a parameter has no element in the MJCF, an element is
        missing, or a joint of the mapping is missing.
    """
    _check_vehicle(model)
    path = Path(mjcf)
    spec = _load_spec(path)
    _apply_parameters(spec, model, path)
    for axis in COORDINATES + INPUTS:
        if compat.element(spec, "joint", axis.joint) is None:
            raise BadInput(f"{path.name}: no joint {axis.joint!r} for {axis.paper}")
    return Blueprint(spec, COORDINATES, INPUTS, ROAD_DRIVES, path.name)
