"""The seed's 4-DOF two-axle vehicle (Ferenczi 1975, Fig. 1) built with Exudyn's own items.

The model is written from the vehicle's geometry, not from its linear equations: only parameter
*values* are shared with the rest of the harness.

Geometry (Exudyn's frame)
-------------------------
Exudyn's planar frame: ``x`` points forwards (the driving direction), ``y`` upwards, rotations
are counter-clockwise about ``z``. The body's centre of mass is at ``(0, BODY_HEIGHT)``, the
front axle at ``(+b1, AXLE_HEIGHT)`` and the rear axle at ``(-b2, AXLE_HEIGHT)``; the road point
under each tyre is on ``y = 0`` below its axle.

Items
-----
- body: ``NodeRigidBody2D`` + ``ObjectRigidBody2D`` (mass ``m3``, inertia ``J`` about its centre
  of mass); its horizontal coordinate is held by a ``CoordinateConstraint`` to ground;
- axles: ``NodePoint2D`` + ``ObjectMassPoint2D`` (``m1`` front, ``m2`` rear), each held to the
  vertical by a ``CoordinateConstraint`` on its ``x``;
- road: a massless ``NodePoint2D`` under each tyre, its ``x`` held and its ``y`` prescribed by a
  ``CoordinateConstraint`` whose offset (and offset rate) follow the road;
- elements: ``ObjectConnectorSpringDamper`` between position markers at the physical attachment
  points: tyres from road point to axle (``c1, k1`` front, ``c2, k2`` rear), suspensions from axle
  to the body at ``b1`` ahead of and ``b2`` behind its centre of mass (``c3, k3``, ``c4, k4``);
- gravity: ``LoadMassProportional`` on every body. Each connector carries the static force of the
  lever rule as its constant ``force`` at its reference length, so the reference pose is the
  static equilibrium.

Road inputs come as samples on a uniform time grid (``RoadTable``), interpolated linearly. With
Exudyn's symbolic user functions the table's breakpoints become an expression tree (a balanced
search over the intervals), evaluated in C++ with no Python in the step loop; Python user
functions doing the same look-up are the alternative, cheaper for long tables whose recording
would cost more than it saves (``RoadFunctions.AUTO`` picks).

Run this file on its own to show the model driving over a bump in Exudyn's renderer (where a
display exists; otherwise it solves without one and prints the result).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import dataclasses
import enum
import os
from collections.abc import Callable, Mapping

import exudyn as exu
import exudyn.graphics as graphics
import exudyn.itemInterface as eii
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction

__all__ = [
    "AXLE_HEIGHT",
    "BODY_HEIGHT",
    "PARAMETER_NAMES",
    "STANDARD_GRAVITY",
    "HalfCarSystem",
    "RoadFunctions",
    "RoadTable",
    "breakpoints",
    "build_half_car",
    "static_forces",
]

#: The paper's parameter names: masses [kg], pitch inertia [kg m^2], stiffnesses c [N/m],
#: dampings k [N s/m], distances of the axles from the centre of mass b [m].
PARAMETER_NAMES = ("m1", "m2", "m3", "J", "c1", "c2", "c3", "c4", "k1", "k2", "k3", "k4",
                   "b1", "b2")
#: Standard gravity [m/s^2].
STANDARD_GRAVITY = 9.81
#: Height of the body's centre of mass above the road at the reference pose [m] (drawing only:
#: all elements are vertical, so heights do not enter the dynamics).
BODY_HEIGHT = 0.65
#: Height of the wheel centres above the road (tyre radius) [m].
AXLE_HEIGHT = 0.30


class RoadFunctions(enum.Enum):
    """How the road constraints evaluate their prescribed offsets."""

    #: Exudyn's symbolic user functions: expression trees evaluated in C++.
    SYMBOLIC = "symbolic"
    #: Python user functions, called from the step loop.
    PYTHON = "python"
    #: Whichever costs less for the table (see ``SYMBOLIC_BREAKPOINTS_PER_STEP``).
    AUTO = "auto"


@dataclasses.dataclass(frozen=True)
class RoadTable:
    """Road displacement and rate under each tyre, sampled at ``t = k * dt``, k = 0..nt-1.

    Parameters
    ----------
    dt : float
        Sample spacing [s].
    u : ndarray, shape (nt, 2)
        Road displacement under the front and the rear tyre [m] (positive up).
    ud : ndarray, shape (nt, 2)
        Their rates [m/s].
    """

    dt: float
    u: np.ndarray
    ud: np.ndarray

    def __post_init__(self) -> None:
        for name in ("u", "ud"):
            value = np.array(getattr(self, name), dtype=float)
            if value.ndim != 2 or value.shape[1] != 2 or value.shape[0] < 2:
                raise ValueError(f"RoadTable.{name} must be (nt >= 2, 2), got {value.shape}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if self.u.shape != self.ud.shape:
            raise ValueError(f"RoadTable: u {self.u.shape} and ud {self.ud.shape} differ")
        if not self.dt > 0.0:
            raise ValueError(f"RoadTable.dt must be positive, got {self.dt!r}")


@dataclasses.dataclass(frozen=True)
class HalfCarSystem:
    """An assembled Exudyn half-car and the indices an adapter needs.

    Parameters
    ----------
    system_container : exudyn.SystemContainer
        Owns ``mbs`` (and the renderer's view of it).
    mbs : exudyn.MainSystem
        The assembled system.
    body, front_axle, rear_axle, road_front, road_rear : exudyn.NodeIndex
        The nodes: body (x [m], y [m], rotation [rad]); axles and road points (x [m], y [m]).
    road_constraints : tuple of exudyn.ObjectIndex
        The constraints prescribing the road under the front and the rear tyre.
    elements : mapping of str to exudyn.ObjectIndex
        The spring-dampers ``tyre_front``, ``tyre_rear``, ``suspension_front``,
        ``suspension_rear``.
    preloads : mapping of str to float
        The static compression of each element at the reference pose [N].
    gravity : float
        Gravitational acceleration used [m/s^2].
    keep_alive : tuple
        User-function objects that must live as long as ``mbs`` (symbolic expression trees).
    """

    system_container: exu.SystemContainer
    mbs: exu.MainSystem
    body: exu.NodeIndex
    front_axle: exu.NodeIndex
    rear_axle: exu.NodeIndex
    road_front: exu.NodeIndex
    road_rear: exu.NodeIndex
    road_constraints: tuple[exu.ObjectIndex, exu.ObjectIndex]
    elements: Mapping[str, exu.ObjectIndex]
    preloads: Mapping[str, float]
    gravity: float
    keep_alive: tuple = ()


def static_forces(parameters: Mapping[str, float], gravity: float) -> dict[str, float]:
    """The compressive force [N] each element carries in static equilibrium (lever rule).

    Parameters
    ----------
    parameters : mapping of str to float
        Values by the paper's names (``m1, m2, m3`` [kg], ``b1, b2`` [m] are used).
    gravity : float
        Gravitational acceleration [m/s^2].
    """
    p = parameters
    wheelbase = p["b1"] + p["b2"]
    front = p["m3"] * gravity * p["b2"] / wheelbase
    rear = p["m3"] * gravity * p["b1"] / wheelbase
    return {"suspension_front": front, "suspension_rear": rear,
            "tyre_front": front + p["m1"] * gravity, "tyre_rear": rear + p["m2"] * gravity}


def build_half_car(parameters: Mapping[str, float], *, gravity: float = STANDARD_GRAVITY,
                   road: RoadTable | None = None,
                   road_functions: RoadFunctions = RoadFunctions.AUTO) -> HalfCarSystem:
    """Build and assemble the half-car in a new Exudyn system.

    Parameters
    ----------
    parameters : mapping of str to float
        Values by the paper's names (``PARAMETER_NAMES``) in SI units: m1, m2, m3 [kg],
        J [kg m^2], c1..c4 [N/m], k1..k4 [N s/m], b1, b2 [m].
    gravity : float, optional
        Gravitational acceleration [m/s^2], acting downwards; 0 for a gravity-free model.
    road : RoadTable, optional
        The road under each tyre; without one the road stays at 0 (no user functions at all).
    road_functions : RoadFunctions, optional
        How the road constraints evaluate the table: Exudyn's symbolic user functions (no
        Python in the step loop, but recording costs per breakpoint), Python user functions,
        or (default) whichever is cheaper for this table.

    Returns
    -------
    HalfCarSystem
        The assembled system at its reference pose (the static equilibrium), at rest, with the
        road nodes at ``road.u[0]`` moving at ``road.ud[0]``.
    """
    missing = [name for name in PARAMETER_NAMES if name not in parameters]
    if missing:
        raise ValueError(f"build_half_car: missing parameter {missing[0]!r}")
    p = {name: float(parameters[name]) for name in PARAMETER_NAMES}
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    ground_coordinate = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def hold(node: exu.NodeIndex, coordinate: int, **kwargs) -> exu.ObjectIndex:
        marker = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        return mbs.AddObject(eii.CoordinateConstraint(
            markerNumbers=[ground_coordinate, marker],
            visualization=eii.VCoordinateConstraint(show=False), **kwargs))

    body_node, body = _add_body(mbs, p)
    front_node, front = _add_axle(mbs, p["m1"], p["b1"])
    rear_node, rear = _add_axle(mbs, p["m2"], -p["b2"])
    u0 = np.zeros(2) if road is None else road.u[0]
    ud0 = np.zeros(2) if road is None else road.ud[0]
    road_front = _add_road_point(mbs, p["b1"], u0[0], ud0[0])
    road_rear = _add_road_point(mbs, -p["b2"], u0[1], ud0[1])
    for node in (body_node, front_node, rear_node, road_front, road_rear):
        hold(node, 0)
    road_constraints = (hold(road_front, 1, offset=float(u0[0])),
                        hold(road_rear, 1, offset=float(u0[1])))

    preloads = static_forces(p, gravity)
    markers = {
        "road_front": _node_marker(mbs, road_front), "road_rear": _node_marker(mbs, road_rear),
        "hub_front": _body_marker(mbs, front, 0.0), "hub_rear": _body_marker(mbs, rear, 0.0),
        "body_front": _body_marker(mbs, body, p["b1"]),
        "body_rear": _body_marker(mbs, body, -p["b2"]),
    }
    layout = {  # element: (lower point, upper point, stiffness, damping, length at reference)
        "tyre_front": ("road_front", "hub_front", p["c1"], p["k1"], AXLE_HEIGHT),
        "tyre_rear": ("road_rear", "hub_rear", p["c2"], p["k2"], AXLE_HEIGHT),
        "suspension_front": ("hub_front", "body_front", p["c3"], p["k3"],
                             BODY_HEIGHT - AXLE_HEIGHT),
        "suspension_rear": ("hub_rear", "body_rear", p["c4"], p["k4"],
                            BODY_HEIGHT - AXLE_HEIGHT),
    }
    elements = {}
    for name, (lower, upper, stiffness, damping, length) in layout.items():
        elements[name] = mbs.AddObject(eii.ObjectConnectorSpringDamper(
            markerNumbers=[markers[lower], markers[upper]], referenceLength=length,
            stiffness=stiffness, damping=damping, force=-preloads[name],  # > 0 is tension
            visualization=eii.VObjectConnectorSpringDamper(drawSize=0.06)))
    for item in (body, front, rear):
        mass = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=item))
        mbs.AddLoad(eii.LoadMassProportional(markerNumber=mass, loadVector=[0.0, -gravity, 0.0]))

    keep_alive: tuple = ()
    if road is not None:
        keep_alive = _drive_road(mbs, road, road_constraints, road_functions)
    mbs.Assemble()
    return HalfCarSystem(sc, mbs, body_node, front_node, rear_node, road_front, road_rear,
                         road_constraints, elements, preloads, float(gravity), keep_alive)


# -- items --------------------------------------------------------------------------------
def _add_body(mbs: exu.MainSystem, p: Mapping[str, float]):
    length = p["b1"] + p["b2"] + 0.6
    centre = 0.5 * (p["b1"] - p["b2"])
    shape = graphics.Brick(centerPoint=[centre, 0.15, 0.0], size=[length, 0.5, 0.3],
                           color=graphics.color.steelblue)
    node = mbs.AddNode(eii.NodeRigidBody2D(referenceCoordinates=[0.0, BODY_HEIGHT, 0.0]))
    body = mbs.AddObject(eii.ObjectRigidBody2D(
        nodeNumber=node, mass=p["m3"], inertia=p["J"],
        visualization=eii.VObjectRigidBody2D(graphicsData=[shape])))
    return node, body


def _add_axle(mbs: exu.MainSystem, mass: float, x: float):
    wheel = graphics.Cylinder(pAxis=[0.0, 0.0, -0.1], vAxis=[0.0, 0.0, 0.2],
                              radius=0.8 * AXLE_HEIGHT, color=graphics.color.grey, nTiles=32)
    node = mbs.AddNode(eii.NodePoint2D(referenceCoordinates=[x, AXLE_HEIGHT]))
    axle = mbs.AddObject(eii.ObjectMassPoint2D(
        nodeNumber=node, mass=mass, visualization=eii.VObjectMassPoint2D(graphicsData=[wheel])))
    return node, axle


def _add_road_point(mbs: exu.MainSystem, x: float, u0: float, ud0: float) -> exu.NodeIndex:
    return mbs.AddNode(eii.NodePoint2D(referenceCoordinates=[x, 0.0],
                                       initialCoordinates=[0.0, float(u0)],
                                       initialVelocities=[0.0, float(ud0)],
                                       visualization=eii.VNodePoint2D(drawSize=0.08)))


def _node_marker(mbs: exu.MainSystem, node: exu.NodeIndex) -> exu.MarkerIndex:
    return mbs.AddMarker(eii.MarkerNodePosition(nodeNumber=node))


def _body_marker(mbs: exu.MainSystem, body: exu.ObjectIndex, x: float) -> exu.MarkerIndex:
    return mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=body, localPosition=[x, 0.0, 0.0]))


# -- road functions -----------------------------------------------------------------------
#: Measured on the default vehicle (10 s at dt = 1e-3, generalized-alpha): recording a symbolic
#: table costs about 5 us per breakpoint, evaluating it adds about 1.8 us per step, Python
#: offset functions add about 3.3 us per step. Symbolic tables therefore pay when the four
#: tables together have fewer breakpoints than this fraction of the steps.
SYMBOLIC_BREAKPOINTS_PER_STEP = 0.25
#: A table is thinned to its breakpoints only if linear interpolation between them reproduces
#: every sample to this fraction of the table's largest magnitude (round-off only).
BREAKPOINT_RTOL = 1.0e-13


def breakpoints(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples a piecewise-linear table needs: its ends and where its slope changes.

    Parameters
    ----------
    samples : ndarray, shape (nt,)
        Values at ``t = k dt`` [any unit].

    Returns
    -------
    index, value : ndarray, shape (nb,)
        The kept sample numbers ``k`` (ascending, first and last included) and their values;
        all samples if thinning would change any of them by more than ``BREAKPOINT_RTOL``.
    """
    samples = np.asarray(samples, dtype=float)
    k = np.arange(len(samples))
    scale = float(np.max(np.abs(samples), initial=0.0))
    bend = np.abs(np.diff(samples, 2)) > BREAKPOINT_RTOL * scale
    keep = np.concatenate([[0], 1 + np.flatnonzero(bend), [len(samples) - 1]])
    if np.max(np.abs(np.interp(k, keep, samples[keep]) - samples)) > BREAKPOINT_RTOL * scale:
        keep = k
    return keep, samples[keep]


def _resolve(how: RoadFunctions, road: RoadTable) -> RoadFunctions:
    if how is not RoadFunctions.AUTO:
        return how
    count = sum(len(breakpoints(table[:, j])[0]) for table in (road.u, road.ud)
                for j in range(2))
    steps = len(road.u) - 1
    return (RoadFunctions.SYMBOLIC if count <= SYMBOLIC_BREAKPOINTS_PER_STEP * steps
            else RoadFunctions.PYTHON)


def _drive_road(mbs: exu.MainSystem, road: RoadTable, constraints, how: RoadFunctions) -> tuple:
    how = _resolve(how, road)
    keep = []
    for column, constraint in enumerate(constraints):
        for field, samples in (("offsetUserFunction", road.u[:, column]),
                               ("offsetUserFunction_t", road.ud[:, column])):
            if how is RoadFunctions.SYMBOLIC:
                function = CreateSymbolicUserFunction(
                    mbs, _symbolic_table(road.dt, samples), field, constraint)
                keep.append(function)
            else:
                function = _python_table(road.dt, samples)
            mbs.SetObjectParameter(constraint, field, function)
    return tuple(keep)


def _python_table(dt: float, samples: np.ndarray) -> Callable:
    """A Python offset function: linear interpolation in ``samples`` spaced ``dt`` [s]."""
    values = [float(v) for v in samples]
    last = len(values) - 1
    rate = 1.0 / dt

    def offset(mbs, t, itemNumber, lOffset):  # noqa: N803 (Exudyn's argument names)
        s = t * rate
        i = int(s)
        if i >= last:
            return values[last]
        if i < 0:
            return values[0]
        return values[i] + (s - i) * (values[i + 1] - values[i])

    return offset


def _symbolic_table(dt: float, samples: np.ndarray) -> Callable:
    """A function to record as a symbolic offset: the look-up of ``_python_table``.

    The table's ``breakpoints`` become a balanced tree of ``IfThenElse`` over the intervals
    (Exudyn evaluates only the branch taken: about log2(nb) comparisons per call), a linear
    interpolant ``a + b s`` in each leaf (``s = t / dt``), the end values held outside.
    """
    esym = exu.symbolic
    index, value = breakpoints(samples)
    slope = np.diff(value) / np.diff(index)
    intercept = value[:-1] - slope * index[:-1]

    def tree(s, lo: int, hi: int):  # intervals lo..hi-1; interval j is [index[j], index[j+1])
        if hi - lo == 1:
            return esym.Real(float(intercept[lo])) + esym.Real(float(slope[lo])) * s
        mid = (lo + hi) // 2
        return esym.IfThenElse(s < esym.Real(float(index[mid])), tree(s, lo, mid),
                               tree(s, mid, hi))

    def offset(mbs, t, itemNumber, lOffset):  # noqa: N803 (Exudyn's argument names)
        s = t * esym.Real(1.0 / dt)
        inside = tree(s, 0, len(index) - 1)
        return esym.IfThenElse(s < esym.Real(0.0), esym.Real(float(value[0])),
                               esym.IfThenElse(s < esym.Real(float(index[-1])), inside,
                                               esym.Real(float(value[-1]))))

    return offset


# -- demonstration --------------------------------------------------------------------------
_DEMO_PARAMETERS = {"m1": 40.0, "m2": 45.0, "m3": 650.0, "J": 1100.0, "c1": 2.0e5, "c2": 2.0e5,
                    "c3": 2.2e4, "c4": 2.5e4, "k1": 150.0, "k2": 150.0, "k3": 1800.0,
                    "k4": 2000.0, "b1": 1.2, "b2": 1.5}


def _demo_road(p: Mapping[str, float], *, speed: float, height: float, length: float,
               dt: float, t_end: float) -> RoadTable:
    """A 1 - cos bump [m] of ``length`` [m] met by the front tyre at 0.2 s, then the rear."""
    t = np.arange(round(t_end / dt) + 1) * dt
    delays = np.array([0.2, 0.2 + (p["b1"] + p["b2"]) / speed])
    phase = (t[:, None] - delays) * speed / length
    inside = (phase >= 0.0) & (phase <= 1.0)
    u = np.where(inside, 0.5 * height * (1.0 - np.cos(2.0 * np.pi * phase)), 0.0)
    ud = np.where(inside, 0.5 * height * 2.0 * np.pi * speed / length
                  * np.sin(2.0 * np.pi * phase), 0.0)
    return RoadTable(dt, u, ud)


def _display_available() -> bool:
    """Whether an X display can be opened (Exudyn's renderer aborts the process if not)."""
    if not os.environ.get("DISPLAY"):
        return bool(os.environ.get("WAYLAND_DISPLAY"))
    try:
        x11 = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    except OSError:
        return False
    x11.XOpenDisplay.restype = ctypes.c_void_p
    x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
    handle = x11.XOpenDisplay(None)
    if not handle:
        return False
    x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
    x11.XCloseDisplay(handle)
    return True


def main() -> None:
    """Drive the default vehicle over a bump; show it in Exudyn's renderer if a display exists."""
    dt, t_end = 1.0e-3, 3.0
    road = _demo_road(_DEMO_PARAMETERS, speed=5.0, height=0.05, length=1.0, dt=dt, t_end=t_end)
    system = build_half_car(_DEMO_PARAMETERS, road=road)
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = round(t_end / dt)
    settings.timeIntegration.endTime = t_end
    settings.timeIntegration.verboseMode = 1
    settings.solution.file.write = False
    sc = system.system_container
    rendering = _display_available() and sc.renderer.Start()
    if rendering:
        settings.timeIntegration.realtime.active = True
        sc.visualizationSettings.nodes.drawNodesAsPoint = False
        sc.renderer.ZoomAll()
        sc.renderer.DoIdleTasks(waitSeconds=-1.0)  # until the user presses space
    else:
        print("no display (or no OpenGL): solving without the renderer")
    system.mbs.SolveDynamic(settings)
    if rendering:
        sc.renderer.DoIdleTasks(waitSeconds=-1.0)  # look at the end state, 'Q' closes
        sc.renderer.Stop()
    y = system.mbs.GetNodeOutput(system.body, exu.OutputVariableType.Coordinates)
    print(f"body at t = {t_end} s: heave {y[1]:+.3e} m, rotation {y[2]:+.3e} rad")


if __name__ == "__main__":
    main()
