"""The MuJoCo model of any vehicle description, assembled part by part through ``MjSpec``.

Each kind of part has one builder, used for every instance (as dm_control's mjcf attaches
reusable parts): ``add_road`` (a heavy road body on a vertical slide with its integrator drive),
``add_body`` (a body with a slide for its heave and, for a rigid body, a hinge for its pitch,
its mass at the centre of mass), ``add_element`` (a spatial tendon between two sites, with the
element's stiffness and damping). Sites sit at the points' physical positions, and an element
end on a body that only slides (an axle, a road) has its own site on the element's vertical
line, wherever its point is: the body moves every site of it alike
(``harness.engines.geometry.layout``, which also refuses what a tendon cannot represent).

MuJoCo's frame: x points to the front (x_mujoco = -x_paper), z up, the hinge turns about +y,
so a positive hinge angle raises the points behind the axis: the paper's pitch, sign +1;
slides along +z: the paper's heave, sign +1.
"""

from __future__ import annotations

import mujoco

import harness.engines.mujoco.compat as compat
from harness.engines.geometry import BodyPlace, ElementPlace, InputPlace, Layout, layout
from harness.engines.mujoco.blueprint import ROAD_MASS, Blueprint
from harness.engines.mujoco.coordinates import Axis
from harness.model.description import BodyKind, Model

__all__ = ["POINT_MASS_INERTIA", "add_body", "add_element", "add_road", "blueprint"]

#: Rotational inertia given to a point mass [kg m^2]: MuJoCo needs a positive one, and a body
#: on a slide joint alone never rotates, so its value acts on nothing.
POINT_MASS_INERTIA = 1.0
#: Drawing sizes [m]: wheel radius, body shell half-height, road slab half-size.
_WHEEL, _SHELL, _SLAB = 0.25, 0.1, (0.4, 0.25, 0.05)


def _spec(name: str) -> mujoco.MjSpec:
    spec = mujoco.MjSpec()
    spec.modelname = name
    options = compat.compiler(spec)
    options.degree = False
    options.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.option.timestep = 1e-3
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.gravity = [0.0, 0.0, -9.81]
    main = compat.defaults(spec)
    main.geom.contype = 0
    main.geom.conaffinity = 0
    main.site.size = [0.03, 0.03, 0.03]
    main.tendon.width = 0.03
    spec.stat.center = [0.0, 0.0, 0.4]
    spec.worldbody.add_light(pos=[0.0, -3.0, 4.0], dir=[0.0, 1.0, -1.0])
    return spec


def road_joint(name: str) -> str:
    """The slide joint of road input ``name``."""
    return f"{name}_z"


def add_road(spec: mujoco.MjSpec, place: InputPlace, plan: Layout) -> tuple[Axis, str]:
    """A road body under input ``place`` on a vertical slide, its sites and its drive.

    The body weighs ``ROAD_MASS`` with its weight compensated (``gravcomp``); its integrator
    actuator (force = gain * act, act' = ctrl, gain = ``ROAD_MASS``) lets the harness drive it
    with the road's acceleration inside the integrator's stages.
    """
    body = spec.worldbody.add_body(name=f"{place.name}_road", pos=[-place.x, 0.0, 0.0],
                                   gravcomp=1.0, mass=ROAD_MASS, ipos=[0.0, 0.0, 0.0],
                                   inertia=[ROAD_MASS] * 3)
    joint = body.add_joint(name=road_joint(place.name), type=mujoco.mjtJoint.mjJNT_SLIDE,
                           axis=[0.0, 0.0, 1.0])
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(_SLAB), pos=[0.0, 0.0, -_SLAB[2]],
                  rgba=[0.3, 0.3, 0.3, 1.0])
    for site in plan.sites_on(input=place.name):
        body.add_site(name=site.name, pos=[-site.offset, 0.0, 0.0])
    drive = f"{place.name}_drive"
    spec.add_actuator(name=drive, trntype=mujoco.mjtTrn.mjTRN_JOINT, target=joint.name,
                      dyntype=mujoco.mjtDyn.mjDYN_INTEGRATOR,
                      gainprm=[ROAD_MASS] + [0.0] * 9, ctrllimited=False, actlimited=False)
    return Axis(place.name, joint.name, 1.0), drive


def add_body(spec: mujoco.MjSpec, place: BodyPlace, plan: Layout) -> tuple[Axis, ...]:
    """A body at its reference point: a heave slide, a pitch hinge if rigid, its sites.

    The mass sits at the centre of mass (``cg`` behind the reference point); a rigid body's
    pitch inertia is about it (roll and yaw equal to it: they act on nothing and must satisfy
    the triangle inequality).
    """
    rigid = place.kind is BodyKind.RIGID
    inertia = place.inertia if rigid else POINT_MASS_INERTIA
    body = spec.worldbody.add_body(name=place.name, pos=[-place.x, 0.0, place.z],
                                   mass=place.mass, ipos=[-place.cg, 0.0, place.cg_z],
                                   inertia=[inertia] * 3)
    axes = [Axis(place.heave, body.add_joint(name=f"{place.name}_heave",
                                             type=mujoco.mjtJoint.mjJNT_SLIDE,
                                             axis=[0.0, 0.0, 1.0]).name, 1.0)]
    if rigid:
        axes.append(Axis(place.pitch, body.add_joint(name=f"{place.name}_pitch",
                                                     type=mujoco.mjtJoint.mjJNT_HINGE,
                                                     axis=[0.0, 1.0, 0.0]).name, 1.0))
    sites = plan.sites_on(body=place.name)
    for site in sites:
        body.add_site(name=site.name, pos=[-site.offset, 0.0, site.height])
    _draw_body(body, place, [s.offset for s in sites])
    return tuple(axes)


def _draw_body(body, place: BodyPlace, offsets: list[float]) -> None:
    if place.kind is BodyKind.POINT_MASS:
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[_WHEEL, 0.1, 0.0],
                      zaxis=[0.0, 1.0, 0.0], rgba=[0.1, 0.1, 0.1, 0.4])
        return
    front, rear = min(offsets + [place.cg], default=0.0), max(offsets + [place.cg], default=0.0)
    half = 0.5 * (rear - front) + 0.3
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[half, 0.4, _SHELL],
                  pos=[-0.5 * (front + rear), 0.0, 0.0], rgba=[0.2, 0.4, 0.8, 0.5])


def add_element(spec: mujoco.MjSpec, place: ElementPlace) -> None:
    """A spatial tendon from site ``a`` to site ``b`` with the element's stiffness and damping.

    Its spring length is the reference length here; ``build`` preloads it for gravity.
    """
    tendon = spec.add_tendon(name=place.name, stiffness=compat.tendon_coefficient(place.stiffness),
                             damping=compat.tendon_coefficient(place.damping),
                             springlength=[place.length, place.length],
                             rgba=[0.9, 0.5, 0.1, 1.0])
    tendon.wrap_site(place.a)
    tendon.wrap_site(place.b)


def blueprint(model: Model) -> Blueprint:
    """The MuJoCo spec of ``model``, built from its geometry only.

    Raises
    ------
    BadInput
        For a part MuJoCo's tendons cannot represent (see ``harness.engines.geometry``).
    """
    plan = layout(model, "mujoco")
    spec = _spec(model.name)
    roads = [add_road(spec, place, plan) for place in plan.inputs]
    axes = {axis.paper: axis for place in plan.bodies for axis in add_body(spec, place, plan)}
    for place in plan.elements:
        add_element(spec, place)
    compat.save_inertial(spec)
    return Blueprint(spec, tuple(axes[name] for name in model.coordinate_names),
                     tuple(axis for axis, _ in roads), tuple(drive for _, drive in roads),
                     f"generated from {model.name}")
