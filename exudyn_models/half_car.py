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

Its parts come from ``exudyn_models.parts`` and its road from ``exudyn_models.roads`` (the
same builders the harness uses for any description); the layout, the coordinates and the
preloads (the lever rule, ``static_forces``) are written here by hand, for this vehicle only:
this script is the independent Exudyn model of the half car, as ``mjcf/half_car.xml`` is
MuJoCo's.

Run it on its own (``python -m exudyn_models.half_car``) to show the model driving over a bump
in Exudyn's renderer (where a display exists; otherwise it solves without one and prints the
result).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import dataclasses
import os
from collections.abc import Mapping

import exudyn as exu
import numpy as np

from exudyn_models import compat, parts
from exudyn_models.roads import RoadFunctions, RoadTable, drive_road

__all__ = [
    "AXLE_HEIGHT",
    "BODY_HEIGHT",
    "PARAMETER_NAMES",
    "STANDARD_GRAVITY",
    "HalfCarSystem",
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
    base = parts.ground(mbs)
    body_node, body = parts.add_rigid_body(
        mbs, x=0.0, y=BODY_HEIGHT, mass=p["m3"], inertia=p["J"],
        length=p["b1"] + p["b2"] + 0.6, centre=0.5 * (p["b1"] - p["b2"]))
    front_node, front = parts.add_mass_point(mbs, x=p["b1"], y=AXLE_HEIGHT, mass=p["m1"],
                                             radius=0.8 * AXLE_HEIGHT)
    rear_node, rear = parts.add_mass_point(mbs, x=-p["b2"], y=AXLE_HEIGHT, mass=p["m2"],
                                           radius=0.8 * AXLE_HEIGHT)
    u0 = np.zeros(2) if road is None else road.u[0]
    ud0 = np.zeros(2) if road is None else road.ud[0]
    road_front = parts.add_road_point(mbs, x=p["b1"], u0=u0[0], ud0=ud0[0])
    road_rear = parts.add_road_point(mbs, x=-p["b2"], u0=u0[1], ud0=ud0[1])
    for node in (body_node, front_node, rear_node, road_front, road_rear):
        parts.hold(mbs, base, node, 0)
    road_constraints = (parts.hold(mbs, base, road_front, 1, offset=float(u0[0])),
                        parts.hold(mbs, base, road_rear, 1, offset=float(u0[1])))

    preloads = static_forces(p, gravity)
    markers = {
        "road_front": parts.node_marker(mbs, road_front),
        "road_rear": parts.node_marker(mbs, road_rear),
        "hub_front": parts.body_marker(mbs, front, 0.0),
        "hub_rear": parts.body_marker(mbs, rear, 0.0),
        "body_front": parts.body_marker(mbs, body, p["b1"]),
        "body_rear": parts.body_marker(mbs, body, -p["b2"]),
    }
    layout = {  # element: (lower point, upper point, stiffness, damping, length at reference)
        "tyre_front": ("road_front", "hub_front", p["c1"], p["k1"], AXLE_HEIGHT),
        "tyre_rear": ("road_rear", "hub_rear", p["c2"], p["k2"], AXLE_HEIGHT),
        "suspension_front": ("hub_front", "body_front", p["c3"], p["k3"],
                             BODY_HEIGHT - AXLE_HEIGHT),
        "suspension_rear": ("hub_rear", "body_rear", p["c4"], p["k4"],
                            BODY_HEIGHT - AXLE_HEIGHT),
    }
    elements = {name: parts.add_spring_damper(
        mbs, markers[lower], markers[upper], length=length, stiffness=stiffness,
        damping=damping, force=-preloads[name])
        for name, (lower, upper, stiffness, damping, length) in layout.items()}
    for item in (body, front, rear):
        parts.add_weight(mbs, item, gravity)

    keep_alive: tuple = ()
    if road is not None:
        keep_alive = drive_road(mbs, road, road_constraints, road_functions)
    mbs.Assemble()
    return HalfCarSystem(sc, mbs, body_node, front_node, rear_node, road_front, road_rear,
                         road_constraints, elements, preloads, float(gravity), keep_alive)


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
    compat.set_setting(settings, "solution.file.write", False)
    sc = system.system_container
    rendering = _display_available() and sc.renderer.Start()
    if rendering:
        compat.set_setting(settings, "timeIntegration.realtime.active", True)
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
