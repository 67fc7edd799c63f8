"""The Exudyn model of any vehicle description, built from its geometry, at static equilibrium.

Every part comes from ``exudyn_models.parts`` at its place in ``harness.engines.geometry.layout``
(which refuses what a spring-damper between markers cannot represent): a rigid body per rigid
body (node at its centre of mass, horizontal coordinate held), a mass point per point mass, a
massless road node per road site (held horizontally, its height prescribed by the road), a
spring-damper between position markers per element, gravity on every body. A marker sits at
each site: an element end on a mass point or a road is on the element's vertical line, which
moves with it wherever its point is (the node is held horizontally). The coordinate map
is written as the parts are built (``CoordinateMap``).

Preloads come from Exudyn's static solver: the model is built without a road and with every
stiffness scaled by ``STATICS_STIFFENING`` (a common factor leaves the distribution of the
static forces unchanged, in statically indeterminate structures too, and shrinks the sag by it,
so that no element collapses), solved for its static equilibrium under gravity, and each
element's force there becomes its constant force at the reference length; then, with the
element's own stiffnesses, solved again until the reference pose itself is the equilibrium
(each pass leaves only the geometric nonlinearity of the last deflection; the own stiffness
keeps the round-off of the forces at 1e-16 m times it). At the reference pose every element
exerts exactly its preload, whatever its stiffness, so the vehicle built with its own
stiffnesses is in equilibrium there. Any topology works; no lever rule.

Given free lengths (``Element.free_length``): every spring-damper's reference length is its
free length and carries no constant force; Exudyn's static solver (``SolveStatic``) finds the
vehicle's equilibrium from the described pose, and the vehicle is then built again with every
node's reference configuration moved there (a rigid body's reference rotation included), so
that its ODE2 coordinates, its linearisation (Exudyn's, at the initial values) and its
simulations start at rest in Exudyn's own equilibrium; the rebuilt system is solved once more
and must not move by more than ``STATICS_ATOL``. ``VehicleSystem.pose`` is that equilibrium
in the paper's coordinates (``CoordinateMap.P``, exact for a centre of mass at the reference
point: the map is linear in the rotation).
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator, Mapping

import exudyn as exu
import numpy as np

from exudyn_models import compat, parts
from exudyn_models.roads import RoadFunctions, RoadTable, drive_road
from harness.engines.exudyn.coordinates import CoordinateMap, Entry
from harness.engines.geometry import Layout, layout
from harness.errors import BadInput, finite_number
from harness.model.description import BodyKind, Model

__all__ = ["STANDARD_GRAVITY", "STATICS_ATOL", "VehicleSystem", "build", "check_gravity",
           "check_model", "quiet", "silent_settings"]

#: Standard gravity [m/s^2].
STANDARD_GRAVITY = 9.81
#: The reference pose is the static equilibrium once the static solver moves it by less than
#: this [m, rad]: round-off of kN forces over 0.1-1 MN/m stiffnesses is ~1e-14.
STATICS_ATOL = 1e-13
#: Newton's tolerance of the static solver [-]: the preloads are its forces, so it is set to
#: round-off.
STATICS_NEWTON_RTOL = 1e-10
#: Passes of the static solver at most; each shrinks the deflection by its own relative size
#: (~1e-4 after the stiffened first pass), so 4 passes reach round-off.
STATICS_PASSES = 8
#: Common factor on every stiffness while the static forces are found [-]: a sag of 0.6 m (a
#: 1.3 t body on 11 kN/m, longer than the suspension drawn) becomes 6e-5 m.
STATICS_STIFFENING = 1e4


@dataclasses.dataclass(frozen=True)
class VehicleSystem:
    """An assembled Exudyn vehicle and what an adapter needs of it.

    Parameters
    ----------
    system_container : exudyn.SystemContainer
    mbs : exudyn.MainSystem
    cmap : CoordinateMap
        The one map between its ODE2 coordinates and the paper's.
    nodes : mapping of str to exudyn.NodeIndex
        The node of each body, and of each road site (by site name: a road point's
        own, an element end's ``<element>.a``/``.b``).
    elements : mapping of str to exudyn.ObjectIndex
        The spring-damper of each element.
    preloads : mapping of str to float
        Each element's constant force at the reference pose [N], > 0 tension.
    gravity : float
        [m/s^2].
    keep_alive : tuple
        User-function objects that must live as long as ``mbs``.
    pose : ndarray, shape (n,), optional
        With given free lengths, Exudyn's static equilibrium in the paper's coordinates from
        the described pose [m, rad]; None: the described pose.
    """

    system_container: exu.SystemContainer
    mbs: exu.MainSystem
    cmap: CoordinateMap
    nodes: Mapping[str, exu.NodeIndex]
    elements: Mapping[str, exu.ObjectIndex]
    preloads: Mapping[str, float]
    gravity: float
    keep_alive: tuple = ()
    pose: np.ndarray | None = None

    def release(self) -> None:
        """Free the system now: ``SystemContainer.Reset()``.

        A road's symbolic user functions and the system refer to each other through C++
        (the constraint holds the function, the function its ``mbs``), a cycle Python's
        garbage collector cannot see: without this, every system built with a road stays in
        memory with its sensors' data. The system is empty afterwards.
        """
        self.system_container.Reset()


def check_model(model: object) -> Layout:
    """The layout of ``model``, or BadInput for anything Exudyn cannot represent exactly."""
    if not isinstance(model, Model):
        raise BadInput(f"exudyn: expected a harness Model, got {type(model).__name__}")
    plan = layout(model, "exudyn")
    for b in plan.bodies:
        if b.cg_z != 0.0:
            raise BadInput(f"--source exudyn: {model.name}: bodies.{b.name}.cg_z: a centre of "
                           "mass off the pitch axis cannot be represented (the rigid body's "
                           "node sits at its centre of mass, held horizontally)")
        if b.cg != 0.0 and model.free_lengths_given:
            raise BadInput(f"--source exudyn: {model.name}: bodies.{b.name}.cg: a centre of "
                           "mass off the reference point cannot be represented with given "
                           "free lengths (the node at the centre of mass is held "
                           "horizontally, so at a pitched equilibrium the reference point "
                           "would move sideways)")
    return plan


def check_gravity(gravity: object) -> float:
    """``gravity`` [m/s^2] as a finite float >= 0, or BadInput."""
    value = finite_number("exudyn: gravity", gravity, "m/s^2")
    if value < 0.0:
        raise BadInput(f"exudyn: gravity must be >= 0 [m/s^2], got {gravity!r}")
    return value


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence Exudyn's console output for the duration."""
    before = compat.set_console_output(False)
    try:
        yield
    finally:
        compat.set_console_output(before)


def silent_settings() -> exu.SimulationSettings:
    """Simulation settings that write no files and print nothing."""
    settings = exu.SimulationSettings()
    compat.set_setting(settings, "solution.file.write", False)
    compat.set_setting(settings, "solution.sensors.active", False)
    settings.staticSolver.verboseMode = 0
    settings.timeIntegration.verboseMode = 0
    for flag in ("computationTime", "statistics", "globalTimers"):
        compat.set_setting(settings, f"show.{flag}", False)
    return settings


def _assemble(model: Model, plan: Layout, gravity: float, preloads: Mapping[str, float],
              road: RoadTable | None, *, stiffening: float = 1.0,
              rest: Mapping[str, np.ndarray] | None = None) -> VehicleSystem:
    """The system; ``rest`` moves each body's node (by name) by its coordinates [m, rad] in
    the reference configuration, and given free lengths become the reference lengths."""
    moved = rest or {}
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    base = parts.ground(mbs)
    n_index = {name: j for j, name in enumerate(model.coordinate_names)}
    u_index = {name: j for j, name in enumerate(model.input_names)}
    to_x, to_xu, to_q, to_u = [], [], [], []
    nodes, markers, objects = {}, {}, []
    for b in plan.bodies:
        shift = moved.get(b.name, np.zeros(3))
        if b.kind is BodyKind.RIGID:
            node, body = parts.add_rigid_body(mbs, x=-(b.x + b.cg) + shift[0], y=b.z + shift[1],
                                              mass=b.mass, inertia=b.inertia, drawn=False,
                                              rotation=shift[2])
            h, p = n_index[b.heave], n_index[b.pitch]
            to_x += [Entry(node, 1, h, 1.0), Entry(node, 1, p, b.cg), Entry(node, 2, p, -1.0)]
            to_q += [Entry(node, 1, h, 1.0), Entry(node, 2, h, b.cg), Entry(node, 2, p, -1.0)]
        else:
            node, body = parts.add_mass_point(mbs, x=-b.x + shift[0], y=b.z + shift[1],
                                              mass=b.mass, drawn=False)
            to_x.append(Entry(node, 1, n_index[b.heave], 1.0))
            to_q.append(Entry(node, 1, n_index[b.heave], 1.0))
        parts.hold(mbs, base, node, 0)
        parts.add_weight(mbs, body, gravity)
        nodes[b.name] = node
        for site in plan.sites_on(body=b.name):
            local = site.offset - (b.cg if b.kind is BodyKind.RIGID else 0.0)
            markers[site.name] = parts.body_marker(mbs, body, -local, site.height)
    constraints, columns = [], []
    for i in plan.inputs:
        column = u_index[i.name]
        u0 = 0.0 if road is None else road.u[0, column]
        ud0 = 0.0 if road is None else road.ud[0, column]
        surface = list(plan.sites_on(input=i.name)) or [None]
        for k, site in enumerate(surface):
            x = i.x if site is None else site.x
            node = parts.add_road_point(mbs, x=-x, u0=u0, ud0=ud0)
            parts.hold(mbs, base, node, 0)
            constraints.append(parts.hold(mbs, base, node, 1, offset=u0))
            columns.append(column)
            to_xu.append(Entry(node, 1, column, 1.0))
            if k == 0:
                to_u.append(Entry(node, 1, column, 1.0))
            if site is not None:
                nodes[site.name] = node
                markers[site.name] = parts.node_marker(mbs, node)
    free = {e.name: e.free_length for e in model.elements if e.free_length is not None}
    elements = {e.name: parts.add_spring_damper(
        mbs, markers[e.a], markers[e.b], length=free.get(e.name, e.length),
        stiffness=stiffening * e.stiffness, damping=e.damping,
        force=preloads.get(e.name, 0.0)) for e in plan.elements}
    objects = ()
    if road is not None:
        objects = drive_road(mbs, road, constraints, RoadFunctions.AUTO, columns)
    mbs.Assemble()
    cmap = CoordinateMap.of(mbs, len(n_index), len(u_index), to_exudyn=to_x, to_exudyn_u=to_xu,
                            to_paper=to_q, to_paper_u=to_u)
    return VehicleSystem(sc, mbs, cmap, nodes, elements, dict(preloads), gravity, objects)


def _element_force(system: VehicleSystem, name: str, plan: Layout) -> float:
    """The force [N] (> 0 tension) element ``name`` carries in the current state."""
    mbs = system.mbs
    item = system.elements[name]
    force = np.asarray(mbs.GetObjectOutput(item, exu.OutputVariableType.Force))[:2]
    a, b = mbs.GetObjectParameter(item, "markerNumbers")
    pa = np.asarray(mbs.GetMarkerOutput(a, exu.OutputVariableType.Position))[:2]
    pb = np.asarray(mbs.GetMarkerOutput(b, exu.OutputVariableType.Position))[:2]
    return float(force @ (pb - pa) / np.linalg.norm(pb - pa))


def _static_settings() -> exu.SimulationSettings:
    settings = silent_settings()
    newton = settings.staticSolver.newton
    newton.relativeTolerance = STATICS_NEWTON_RTOL
    newton.absoluteTolerance = STATICS_NEWTON_RTOL
    return settings


def _static_preloads(model: Model, plan: Layout, gravity: float) -> dict[str, float]:
    """Element forces [N] for which the reference pose is the static equilibrium."""
    preloads = {e.name: 0.0 for e in plan.elements}
    if gravity == 0.0:
        return preloads
    system = _assemble(model, plan, gravity, preloads, None, stiffening=STATICS_STIFFENING)
    mbs = system.mbs
    zero = [0.0] * mbs.systemData.ODE2Size()
    for _ in range(STATICS_PASSES):
        with quiet():
            try:
                solved = mbs.SolveStatic(_static_settings())
            except (RuntimeError, ValueError) as exc:
                solved, reason = False, str(exc).splitlines()[0] if str(exc) else ""
            else:
                reason = ""
        if not solved:
            raise BadInput(f"exudyn: {model.name}: no static equilibrium under gravity "
                           f"(a body held by dampers only?) {reason}".rstrip())
        x = np.asarray(mbs.systemData.GetODE2Coordinates())
        preloads = {e.name: _element_force(system, e.name, plan) for e in plan.elements}
        for e in plan.elements:  # the first pass found the forces; the rest refine them
            mbs.SetObjectParameter(system.elements[e.name], "force", preloads[e.name])
            mbs.SetObjectParameter(system.elements[e.name], "stiffness", e.stiffness)
        for configuration in (exu.ConfigurationType.Current, exu.ConfigurationType.Initial):
            mbs.systemData.SetODE2Coordinates(zero, configuration)
        if np.max(np.abs(x), initial=0.0) <= STATICS_ATOL:
            return preloads
    raise BadInput(f"exudyn: {model.name}: the static solver does not settle at the reference "
                   f"pose in {STATICS_PASSES} passes")


def build(model: Model, *, gravity: float = STANDARD_GRAVITY,
          road: RoadTable | None = None) -> VehicleSystem:
    """The assembled Exudyn vehicle of ``model``, at rest in its static equilibrium.

    Parameters
    ----------
    model : Model
        Any description Exudyn can represent exactly (see ``harness.engines.geometry``).
    gravity : float, optional
        Gravitational acceleration [m/s^2]; the elements are preloaded for it.
    road : RoadTable, optional
        Road samples, one column per input; without, the road stays at 0.

    Raises
    ------
    BadInput
        For a part Exudyn cannot represent, a bad gravity, or no static equilibrium.
    """
    plan = check_model(model)
    gravity = check_gravity(gravity)
    if model.free_lengths_given:
        return _at_equilibrium(model, plan, gravity, road)
    preloads = _static_preloads(model, plan, gravity)
    with quiet():
        return _assemble(model, plan, gravity, preloads, road)


def _solve_static(system: VehicleSystem, model: Model) -> None:
    """Exudyn's static solve of ``system`` in place, or BadInput in one line."""
    with quiet():
        try:
            solved = system.mbs.SolveStatic(_static_settings())
        except (RuntimeError, ValueError) as exc:
            solved, reason = False, str(exc).splitlines()[0] if str(exc) else ""
        else:
            reason = ""
    if not solved:
        raise BadInput(f"exudyn: {model.name}: no static equilibrium from the given free "
                       f"lengths {reason}".rstrip())


def _at_equilibrium(model: Model, plan: Layout, gravity: float,
                    road: RoadTable | None) -> VehicleSystem:
    """The vehicle of given free lengths, built again at Exudyn's own equilibrium."""
    none = {e.name: 0.0 for e in plan.elements}
    with quiet():
        first = _assemble(model, plan, gravity, none, None)
    _solve_static(first, model)
    mbs = first.mbs
    rest = {b.name: np.asarray(mbs.GetNodeOutput(first.nodes[b.name],
                                                 exu.OutputVariableType.Coordinates),
                               dtype=float)[:3] if b.kind is BodyKind.RIGID else
            np.append(np.asarray(mbs.GetNodeOutput(first.nodes[b.name],
                                                   exu.OutputVariableType.Coordinates),
                                 dtype=float)[:2], 0.0)
            for b in plan.bodies}
    pose = first.cmap.P @ np.asarray(mbs.systemData.GetODE2Coordinates(), dtype=float)
    first.release()
    with quiet():
        check = _assemble(model, plan, gravity, none, None, rest=rest)
    _solve_static(check, model)
    moved = np.max(np.abs(np.asarray(check.mbs.systemData.GetODE2Coordinates())), initial=0.0)
    check.release()
    if not moved <= STATICS_ATOL:
        raise BadInput(f"exudyn: {model.name}: rebuilt at its equilibrium, the vehicle still "
                       f"moves by {moved:.3g} under its static solve")
    with quiet():
        system = _assemble(model, plan, gravity, none, road, rest=rest)
    return dataclasses.replace(system, pose=pose)
