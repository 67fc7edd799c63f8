"""A Drake ``MultibodyPlant`` of any model description, built from its geometry.

Only the description's bodies, points, elements, inputs and parameter *values* are used; never a
matrix. The plant is continuous (``MultibodyPlant(0.0)``), in the vertical x-z plane of Drake's
world with the vehicle facing +x (the paper's x, positive rearwards, is Drake's -x):

* a **point mass** is a body with its mass at its origin on a prismatic joint ``<body>.heave``
  along +z from a frame of the world at the body's reference point;
* a **rigid body** hangs on a massless carrier ``<body>.carrier``: the carrier slides on
  ``<body>.heave`` and the body turns on the revolute joint ``<body>.pitch`` about +y through
  its reference point; its centre of mass sits at its ``cg`` offset and its pitch inertia is the
  description's, about the centre of mass;
* an **input** is a road body ``road.<input>`` of ``ROAD_MASS`` on the prismatic joint
  ``road.<input>.z`` with the actuator ``road.<input>.drive``, in the model instance ``road``,
  whose gravity is switched off (``simulate`` drives it, see ``integrate``);
* an **element** is a ``LinearSpringDamper`` between its two sites on its vertical line
  (``harness.engines.geometry.element_lines``, the rule MuJoCo and Exudyn follow too).

Heights: the roads are at z = 0 and the bodies at the levels ``geometry.layout`` gives
(as in MuJoCo, Exudyn and the nonlinear reference), so every element has a positive length.
All points of a body lie at its pitch axis' height, so the pitch moves them
horizontally only at second order and neither a preload nor gravity adds a stiffness
(the gravity-free test shows it).

What cannot be represented, refused with ``BadInput`` (one line, by ``element_lines``): an
element between two pitching bodies at different longitudinal positions (a
``LinearSpringDamper`` acts along the line between its points; the description's elements act
vertically), between two roads, or inside one body. A point on a body that only translates (a
point mass, a road) moves with it wherever it sits, so an element's line is placed at its
pitching end's position, or at end ``a``'s if neither end pitches. Loads give
their column of F from Drake's point Jacobian (``linearise``); the plant applies no load force
in time, so ``simulate`` refuses a load with a time history.

Preloads (``Gravity.ON``): the springs' tensions T that hold the reference pose solve
``J^T T = tau_g`` (J the Jacobian of the stiff elements' lengths by the vehicle's velocities
from Drake's point Jacobians, tau_g Drake's gravity forces; of the many T of a vehicle with
more springs than degrees of freedom, the structure's own, ``harness.engines.preload``); each
free length is then
``L - T / c``, so that the reference pose is the static equilibrium. The tyres' static load on
the roads is returned as ``road_static`` for the drive to cancel.

Given free lengths (``Element.free_length``): every spring has its own, and the plant's
static equilibrium is found by Drake's own forces (``statics.equilibrium``); the coordinate map
measures from it (``CoordinateMap.origin``), the contexts, the linearisation and the
simulations start there at rest, and ``road_static`` is the tyres' load there.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import (
    FixedOffsetFrame,
    JacobianWrtVariable,
    LinearSpringDamper,
    PrismaticJoint,
    RevoluteJoint,
    RotationalInertia,
    SpatialInertia,
    UnitInertia,
)

from harness.arrays import frozen
from harness.engines.geometry import ElementEnd, element_lines, layout
from harness.engines.preload import structure_tensions
from harness.errors import BadInput
from harness.model.description import BodyKind, Model, Motion

from .coordinates import Axis, CoordinateMap
from .statics import equilibrium

__all__ = ["ROAD_MASS", "DrakeVehicle", "Gravity", "Spring", "build", "point_frame"]

#: Mass of every road body [kg]: the largest tyre force (a truck's static load, ~5e4 N, is
#: cancelled by the drive; the dynamic part is < 1e4 N) moves it by F / m < 1e-16 m/s^2, below
#: the round-off of the road accelerations it is driven with, so the road follows u''(t).
ROAD_MASS = 1e20
#: Relative residual of the preload solve above which the springs cannot hold the pose.
PRELOAD_RTOL = 1e-10


class Gravity(enum.Enum):
    """Gravity on with preloaded springs (the nightly model), or off with unloaded springs."""

    ON = "on"
    OFF = "off"


@dataclasses.dataclass(frozen=True)
class Spring:
    """One description element as a ``LinearSpringDamper``.

    Parameters
    ----------
    name : str
        The element's name.
    stiffness : float
        [N/m]; 0 for a pure damper.
    damping : float
        [N s/m].
    free_length : float
        [m]; the length at the reference pose minus the preload's extension.
    length : float
        The length at the reference pose [m].
    """

    name: str
    stiffness: float
    damping: float
    free_length: float
    length: float


@dataclasses.dataclass(frozen=True)
class DrakeVehicle:
    """A finalised plant of one description, with its coordinate map.

    Parameters
    ----------
    plant : MultibodyPlant
        Continuous, finalised; gravity per ``gravity``.
    cmap : CoordinateMap
        Paper coordinates and road inputs as Drake joints.
    gravity : Gravity
    springs : tuple of Spring
        In the description's element order.
    road_static : ndarray, shape (m,)
        Generalized force [N] the preloaded tyres exert on each road joint at the reference
        pose (Drake signs, road order of ``cmap``); zero without gravity.
    road_mass : float
        Mass of each road body [kg].
    description : str
        The model's name and origin, for messages.
    pose : ndarray, shape (n,), optional
        With given free lengths, the plant's static equilibrium in the paper's coordinates
        from the described pose [m, rad]; None: the described pose.
    """

    plant: MultibodyPlant
    cmap: CoordinateMap
    gravity: Gravity
    springs: tuple[Spring, ...]
    road_static: np.ndarray
    road_mass: float
    description: str
    pose: np.ndarray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "road_static", frozen(self.road_static))

    def context(self, *, q=None, qd=None, u=None, ud=None):
        """A plant context at the given paper state (zeros where not given) [m, rad, /s]."""
        cmap = self.cmap
        n, m = len(cmap.coordinates), len(cmap.inputs)
        context = self.plant.CreateDefaultContext()
        self.plant.SetPositions(context, cmap.positions(
            np.zeros(n) if q is None else q, np.zeros(m) if u is None else u))
        self.plant.SetVelocities(context, cmap.velocities(
            np.zeros(n) if qd is None else qd, np.zeros(m) if ud is None else ud))
        return context


# -- geometry ------------------------------------------------------------------------------
def _joint_names(model: Model) -> tuple[tuple[Axis, ...], tuple[Axis, ...]]:
    suffix = {Motion.HEAVE: "heave", Motion.PITCH: "pitch"}
    coordinates = tuple(Axis(c.name, f"{c.body}.{suffix[c.motion]}", 1.0)
                        for c in model.coordinates)
    inputs = tuple(Axis(i.name, f"road.{i.name}.z", 1.0) for i in model.inputs)
    return coordinates, inputs


def _value(model: Model, text: str | None) -> float:
    return 0.0 if text is None else float(model.evaluate(text, model.values))


def _heights(model: Model) -> dict[str, float]:
    """Height [m] of each body's reference point: the level ``geometry.layout`` gives it, the
    same as MuJoCo's and Exudyn's and the nonlinear reference's (the heights enter the
    engines' geometric nonlinearity, at third order in the pitch through the preloads)."""
    return {b.name: b.z for b in layout(model, "drake").bodies}


# -- the plant -----------------------------------------------------------------------------
def _add_bodies(plant: MultibodyPlant, model: Model, vehicle, road) -> None:
    world = plant.world_frame()
    heights = _heights(model)
    for body in model.bodies:
        mass, x = _value(model, body.mass), _value(model, body.x)
        frame = plant.AddFrame(FixedOffsetFrame(f"{body.name}.rest", world,
                                                RigidTransform([-x, 0.0, heights[body.name]])))
        if body.kind is BodyKind.POINT_MASS:
            link = plant.AddRigidBody(body.name, vehicle,
                                      SpatialInertia(mass, [0.0, 0.0, 0.0], UnitInertia(0, 0, 0)))
            plant.AddJoint(PrismaticJoint(f"{body.name}.heave", frame, link.body_frame(),
                                          [0.0, 0.0, 1.0]))
            continue
        j = _value(model, body.inertia)
        carrier = plant.AddRigidBody(f"{body.name}.carrier", vehicle, SpatialInertia.Zero())
        link = plant.AddRigidBody(body.name, vehicle, SpatialInertia.MakeFromCentralInertia(
            mass, [-_value(model, body.cg), 0.0, _value(model, body.cg_z)],
            RotationalInertia(j, j, j)))
        plant.AddJoint(PrismaticJoint(f"{body.name}.heave", frame, carrier.body_frame(),
                                      [0.0, 0.0, 1.0]))
        plant.AddJoint(RevoluteJoint(f"{body.name}.pitch", carrier.body_frame(),
                                     link.body_frame(), [0.0, 1.0, 0.0]))
    for i in model.inputs:
        link = plant.AddRigidBody(f"road.{i.name}", road,
                                  SpatialInertia(ROAD_MASS, [0.0, 0.0, 0.0], UnitInertia(0, 0, 0)))
        frame = plant.AddFrame(FixedOffsetFrame(
            f"road.{i.name}.rest", world, RigidTransform([-_value(model, i.x), 0.0, 0.0])))
        joint = plant.AddJoint(PrismaticJoint(f"road.{i.name}.z", frame, link.body_frame(),
                                              [0.0, 0.0, 1.0]))
        plant.AddJointActuator(f"road.{i.name}.drive", joint)


@dataclasses.dataclass(frozen=True)
class _Attachment:
    """An element's two ends in Drake: bodies and positions in their frames [m]."""

    name: str
    body_a: str
    p_a: np.ndarray
    body_b: str
    p_b: np.ndarray
    stiffness: float
    damping: float


def _drake_body(end: ElementEnd) -> str:
    return end.body if end.body is not None else f"road.{end.input}"


def _attachments(model: Model) -> tuple[_Attachment, ...]:
    """Each element between its two sites on its line (``element_lines``), in Drake's x."""
    return tuple(_Attachment(line.name, _drake_body(line.a),
                             np.array([-line.a.offset, 0.0, line.a.height]),
                             _drake_body(line.b), np.array([-line.b.offset, 0.0, line.b.height]),
                             _value(model, e.stiffness), _value(model, e.damping))
                 for e, line in zip(model.elements, element_lines(model, "drake"), strict=True))


def point_frame(model: Model, plant: MultibodyPlant, point_name: str):
    """The Drake body frame a description point sits on and its position there [m].

    A body point lies at its offset along the body (Drake's -x), at the body's height; an
    input point at its road body's origin (a road only translates).
    """
    point = model.point(point_name)
    if point.input is not None:
        return plant.GetBodyByName(f"road.{point.input}").body_frame(), np.zeros(3)
    return (plant.GetBodyByName(point.body).body_frame(),
            np.array([-_value(model, point.x), 0.0, _value(model, point.z)]))


def _plant(model: Model, gravity: Gravity, attachments, free_lengths) -> MultibodyPlant:
    plant = MultibodyPlant(0.0)
    vehicle, road = plant.AddModelInstance("vehicle"), plant.AddModelInstance("road")
    _add_bodies(plant, model, vehicle, road)
    for att, free in zip(attachments, free_lengths, strict=True):
        plant.AddForceElement(LinearSpringDamper(
            plant.GetBodyByName(att.body_a), att.p_a, plant.GetBodyByName(att.body_b), att.p_b,
            free, att.stiffness, att.damping))
    plant.set_gravity_enabled(road, False)
    if gravity is Gravity.OFF:
        plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    return plant


def _lengths_and_jacobian(plant: MultibodyPlant, attachments,
                          positions: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Element lengths [m] at the default pose (or at ``positions`` [m, rad]) and their
    Jacobian by the velocities (ne, nv)."""
    context = plant.CreateDefaultContext()
    if positions is not None:
        plant.SetPositions(context, positions)
    world = plant.world_frame()
    lengths, rows = [], []
    for att in attachments:
        ends = []
        for body, p in ((att.body_a, att.p_a), (att.body_b, att.p_b)):
            frame = plant.GetBodyByName(body).body_frame()
            position = plant.CalcPointsPositions(context, frame, p.reshape(3, 1), world)[:, 0]
            jac = plant.CalcJacobianTranslationalVelocity(
                context, JacobianWrtVariable.kV, frame, p, world, world)
            ends.append((position, jac))
        (pa, ja), (pb, jb) = ends
        length = float(np.linalg.norm(pb - pa))
        lengths.append(length)
        rows.append((pb - pa) / length @ (jb - ja))
    return np.array(lengths), np.array(rows)


def build(model: Model, *, gravity: Gravity = Gravity.ON, preload: bool = True) -> DrakeVehicle:
    """The Drake plant of ``model``, at static equilibrium in its reference pose.

    Parameters
    ----------
    model : Model
        Any validated description with its parameter values [SI].
    gravity : Gravity
        ``ON``: Drake's standard gravity, springs preloaded; ``OFF``: no gravity, every
        spring at its free length.
    preload : bool
        Solve the preloads (default); False leaves every spring at its rest length even with
        gravity on, so the reference pose is no equilibrium (a fault for negative controls).
        Not used with given free lengths: the springs have those, and the reference pose is
        the equilibrium they reach.

    Raises
    ------
    BadInput
        For an element the plant cannot represent (see the module docstring), or springs
        that cannot hold the vehicle's weight.
    """
    attachments = _attachments(model)
    if model.free_lengths_given:
        return _given(model, gravity, attachments)
    probe = _plant(model, gravity, attachments, [1.0] * len(attachments))
    lengths, jac = _lengths_and_jacobian(probe, attachments)
    coordinates, inputs = _joint_names(model)
    cmap = CoordinateMap.of(probe, coordinates, inputs)
    tension = (_preload(model, probe, jac, cmap, attachments)
               if gravity is Gravity.ON and preload else np.zeros(len(attachments)))
    stiffness = np.array([a.stiffness for a in attachments])
    free = lengths - np.divide(tension, stiffness, out=np.zeros_like(tension),
                               where=stiffness > 0.0)
    for att, length in zip(attachments, free, strict=True):
        if length <= 0.0:
            raise BadInput(f"drake: {model.name}: element {att.name}: its preload needs a free "
                           f"length of {length:.3g} m")
    plant = _plant(model, gravity, attachments, free)
    springs = tuple(Spring(a.name, a.stiffness, a.damping, float(f), float(ln))
                    for a, f, ln in zip(attachments, free, lengths, strict=True))
    road_static = -(jac[:, cmap.road_v].T @ tension)
    return DrakeVehicle(plant, CoordinateMap.of(plant, coordinates, inputs), gravity, springs,
                        road_static, ROAD_MASS, f"{model.name} ({model.origin})")


def _given(model: Model, gravity: Gravity, attachments) -> DrakeVehicle:
    """The plant of given free lengths, its coordinates measured from its own equilibrium."""
    described, _ = _lengths_and_jacobian(
        _plant(model, gravity, attachments, [1.0] * len(attachments)), attachments)
    free = np.array([e.free_length if e.free_length is not None else length
                     for e, length in zip(model.elements, described, strict=True)])
    plant = _plant(model, gravity, attachments, free)
    coordinates, inputs = _joint_names(model)
    plain = CoordinateMap.of(plant, coordinates, inputs)
    positions = equilibrium(plant, plain, f"{model.name} ({model.origin})")
    lengths, jac = _lengths_and_jacobian(plant, attachments, positions)
    stiffness = np.array([a.stiffness for a in attachments])
    tension = stiffness * (lengths - free)
    springs = tuple(Spring(a.name, a.stiffness, a.damping, float(f), float(ln))
                    for a, f, ln in zip(attachments, free, lengths, strict=True))
    cmap = CoordinateMap.of(plant, coordinates, inputs, origin=positions)
    return DrakeVehicle(plant, cmap, gravity, springs, -(jac[:, cmap.road_v].T @ tension),
                        ROAD_MASS, f"{model.name} ({model.origin})",
                        pose=plain.paper_q(positions))


def _preload(model: Model, plant: MultibodyPlant, jac: np.ndarray, cmap: CoordinateMap,
             attachments) -> np.ndarray:
    """Tensions [N] of the elements that hold the reference pose against gravity: the
    structure's own (``harness.engines.preload``)."""
    tau_g = plant.CalcGravityGeneralizedForces(plant.CreateDefaultContext())[cmap.v]
    stiff = np.array([a.stiffness > 0.0 for a in attachments])
    a = jac[np.ix_(stiff, cmap.v)].T
    solution = structure_tensions(a.T, np.array([x.stiffness for x in attachments])[stiff],
                                  tau_g)
    residual = np.linalg.norm(a @ solution - tau_g)
    if not residual <= PRELOAD_RTOL * max(np.linalg.norm(tau_g), 1.0):
        raise BadInput(f"drake: {model.name}: the springs cannot hold the vehicle's weight "
                       f"(residual {residual:.3g} N)")
    tension = np.zeros(len(attachments))
    tension[stiff] = solution
    return tension
