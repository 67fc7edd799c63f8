"""Builders for each kind of part of a planar Exudyn vehicle model, one function per kind.

Exudyn's planar frame: ``x`` points forwards (the driving direction), ``y`` upwards, rotations
are counter-clockwise about ``z``. Every part is built at its reference position; its motion is
the node's ODE2 coordinates (displacements from there).

- ``add_rigid_body``: ``NodeRigidBody2D`` + ``ObjectRigidBody2D`` (node at the centre of mass);
- ``add_mass_point``: ``NodePoint2D`` + ``ObjectMassPoint2D``;
- ``add_road_point``: a massless ``NodePoint2D`` whose coordinates constraints hold or prescribe;
- ``hold``: a ``CoordinateConstraint`` of one node coordinate to ground (with an offset that a
  road function may drive);
- ``add_spring_damper``: ``ObjectConnectorSpringDamper`` between two position markers, with a
  constant force at its reference length (the static preload; > 0 is tension);
- ``add_weight``: ``LoadMassProportional`` on a body.
"""

from __future__ import annotations

import exudyn as exu
import exudyn.graphics as graphics
import exudyn.itemInterface as eii

from exudyn_models import compat

__all__ = ["Ground", "add_mass_point", "add_rigid_body", "add_road_point", "add_spring_damper",
           "add_weight", "body_marker", "ground", "hold", "node_marker"]


class Ground:
    """The ground node and the coordinate marker that constraints refer to."""

    def __init__(self, mbs: exu.MainSystem) -> None:
        self.node = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
        self.coordinate = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=self.node,
                                                                 coordinate=0))


def ground(mbs: exu.MainSystem) -> Ground:
    """The ground of ``mbs``."""
    return Ground(mbs)


def hold(mbs: exu.MainSystem, base: Ground, node: exu.NodeIndex, coordinate: int,
         offset: float = 0.0) -> exu.ObjectIndex:
    """Hold coordinate ``coordinate`` of ``node`` at ``offset`` [m or rad] from its reference."""
    marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
    return mbs.AddObject(eii.CoordinateConstraint(
        markerNumbers=[base.coordinate, marker], offset=float(offset),
        visualization=eii.VCoordinateConstraint(show=False)))


def add_rigid_body(mbs: exu.MainSystem, *, x: float, y: float, mass: float, inertia: float,
                   length: float = 1.0, centre: float = 0.0, drawn: bool = True,
                   rotation: float = 0.0):
    """A planar rigid body with its centre of mass at (``x``, ``y``) [m], turned by
    ``rotation`` [rad] (counter-clockwise) in its reference configuration.

    Parameters
    ----------
    mass : float
        [kg].
    inertia : float
        About the centre of mass [kg m^2].
    length, centre : float
        Drawing only: the length of the box [m] and its centre's x from the centre of mass [m].
    drawn : bool
        Whether to give it graphics for Exudyn's renderer (building them costs milliseconds).

    Returns
    -------
    node, body : exudyn.NodeIndex, exudyn.ObjectIndex
    """
    shapes = [graphics.Brick(centerPoint=[centre, 0.15, 0.0], size=[length, 0.5, 0.3],
                             color=graphics.color.steelblue)] if drawn else []
    node = mbs.AddNode(eii.NodeRigidBody2D(referenceCoordinates=[x, y, float(rotation)]))
    body = mbs.AddObject(eii.ObjectRigidBody2D(
        nodeNumber=node, **compat.mass_parameters(mass, inertia),
        visualization=eii.VObjectRigidBody2D(graphicsData=shapes)))
    return node, body


def add_mass_point(mbs: exu.MainSystem, *, x: float, y: float, mass: float,
                   radius: float = 0.24, drawn: bool = True):
    """A point mass [kg] at (``x``, ``y``) [m], drawn (if ``drawn``) as a wheel of ``radius``."""
    shapes = [graphics.Cylinder(pAxis=[0.0, 0.0, -0.1], vAxis=[0.0, 0.0, 0.2], radius=radius,
                                color=graphics.color.grey, nTiles=32)] if drawn else []
    node = mbs.AddNode(eii.NodePoint2D(referenceCoordinates=[x, y]))
    body = mbs.AddObject(eii.ObjectMassPoint2D(
        nodeNumber=node, **compat.mass_parameters(mass),
        visualization=eii.VObjectMassPoint2D(graphicsData=shapes)))
    return node, body


def add_road_point(mbs: exu.MainSystem, *, x: float, u0: float = 0.0,
                   ud0: float = 0.0) -> exu.NodeIndex:
    """A massless road node on the surface y = 0 at ``x`` [m], starting at ``u0`` [m], ``ud0``."""
    return mbs.AddNode(eii.NodePoint2D(referenceCoordinates=[x, 0.0],
                                       initialCoordinates=[0.0, float(u0)],
                                       initialVelocities=[0.0, float(ud0)],
                                       visualization=eii.VNodePoint2D(drawSize=0.08)))


def node_marker(mbs: exu.MainSystem, node: exu.NodeIndex) -> exu.MarkerIndex:
    """A position marker at a node."""
    return mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=node))


def body_marker(mbs: exu.MainSystem, body: exu.ObjectIndex, x: float,
                y: float = 0.0) -> exu.MarkerIndex:
    """A position marker on a body at local ``x`` [m] (forwards) and ``y`` [m] (up) from its
    node."""
    return mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body,
                                                localPosition=[x, float(y), 0.0]))


def add_spring_damper(mbs: exu.MainSystem, a: exu.MarkerIndex, b: exu.MarkerIndex, *,
                      length: float, stiffness: float, damping: float,
                      force: float = 0.0) -> exu.ObjectIndex:
    """A linear spring-damper from marker ``a`` to ``b``.

    Parameters
    ----------
    length : float
        Reference length [m]: the distance of the markers at the reference pose.
    stiffness : float
        [N/m].
    damping : float
        [N s/m].
    force : float
        Constant force at the reference length [N], > 0 tension (a compressed preload < 0).
    """
    return mbs.AddObject(eii.ObjectConnectorSpringDamper(
        markerNumbers=[a, b], referenceLength=length, stiffness=stiffness, damping=damping,
        force=force, visualization=eii.VObjectConnectorSpringDamper(drawSize=0.06)))


def add_weight(mbs: exu.MainSystem, body: exu.ObjectIndex, gravity: float) -> exu.LoadIndex:
    """Gravity [m/s^2], downwards, on every mass of ``body``."""
    mass = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=body))
    return mbs.AddLoad(eii.LoadMassProportional(markerNumber=mass,
                                                loadVector=[0.0, -gravity, 0.0]))
