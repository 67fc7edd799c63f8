"""Whether the replay takes the step loop's steps, judged on the compiled joint model.

The replay (``replay.py``) puts each road body where its joint would put it and feeds the
damping's road share forward as an applied force. That is the step loop's step when:

- each road joint is the only joint of a body on the world (its body then moves by it alone);
- each tendon with a site on a road body (chosen by structure, not by its Jacobian at one
  pose) acts through its length and a scalar damping only: no polynomial damping, friction
  loss, limit, armature, plasticity or actuator, whose road share the feed-forward does not
  carry (an armature would even couple the road's tree to the vehicle's in M);
- each such tendon that is damped keeps its Jacobian constant: two sites, the tendon
  parallel to the road's slide and both its ends only sliding along it (a tyre under an
  axle), so that ``-c J_vehicle^T J_road u'`` is the missing force at every pose;
- ``engine.m`` is still what its spec compiles to: the replay's model is compiled from the
  spec, so a value changed in ``engine.m`` afterwards would not reach it.

``refusal`` returns the first condition that fails, as a sentence, or None.
"""

from __future__ import annotations

import mujoco
import numpy as np

from harness.engines.mujoco.compiler import Compiled

__all__ = ["PARALLEL_TOL", "refusal", "road_tendons", "tendon_jacobian"]

#: Largest sine of the angle between a damped road tendon and its road's slide [-]. Both ends
#: slide along the axis only, so the angle at any pose is asin(offset / length) for the fixed
#: sideways offset of the two sites: the Jacobian's entries, the cosine of it, move with the
#: length by less than sin^2 = 1e-18 here, far below float64's resolution at 1. The
#: generated vehicles put a tyre's two sites at the same x: sine 0 exactly.
PARALLEL_TOL = 1e-9
_SLIDE = int(mujoco.mjtJoint.mjJNT_SLIDE)
#: What a road tendon must not have (MjModel field, what it is), beyond scalar damping.
_EXTRAS = (("tendon_dampingpoly", "polynomial damping"), ("tendon_frictionloss", "friction loss"),
           ("tendon_limited", "a limit"), ("tendon_armature", "armature"),
           ("tendon_springyield", "plasticity"))
#: Options the replay sets itself: the step and the integrator (auto-reset: see ``_flags``).
_SET_BY_RUN = frozenset({"timestep", "integrator"})


def tendon_jacobian(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """The tendons' Jacobian (ntendon, nv) at ``d``'s pose, dense."""
    moment = np.zeros((m.ntendon, m.nv))
    mujoco.mju_sparse2dense(moment, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
    return moment


def road_tendons(m: mujoco.MjModel, road_bodies: np.ndarray) -> np.ndarray:
    """The tendons with a wrap site on one of ``road_bodies``."""
    sites = m.wrap_type == mujoco.mjtWrap.mjWRAP_SITE
    on_road = np.zeros(len(m.wrap_type), dtype=bool)
    on_road[sites] = np.isin(m.site_bodyid[m.wrap_objid[sites]], road_bodies)
    return np.array([t for t in range(m.ntendon) if
                     on_road[m.tendon_adr[t]:m.tendon_adr[t] + m.tendon_num[t]].any()],
                    dtype=int)


def _slides_only_along(m: mujoco.MjModel, d: mujoco.MjData, body: int,
                       axis: np.ndarray) -> bool:
    """Whether ``body`` (a child of the world) moves only by slides along ``axis``."""
    if m.body_parentid[body] != 0:
        return False
    joints = range(m.body_jntadr[body], m.body_jntadr[body] + m.body_jntnum[body])
    return all(m.jnt_type[j] == _SLIDE
               and np.linalg.norm(np.cross(d.xaxis[j], axis)) <= PARALLEL_TOL for j in joints)


def _constant_jacobian(m: mujoco.MjModel, d: mujoco.MjData, tendon: int,
                       axis: np.ndarray) -> bool:
    """Whether a two-site tendon stays parallel to ``axis``, both ends sliding along it."""
    adr, num = m.tendon_adr[tendon], m.tendon_num[tendon]
    if num != 2 or any(m.wrap_type[adr + i] != mujoco.mjtWrap.mjWRAP_SITE for i in range(2)):
        return False
    sites = m.wrap_objid[adr:adr + 2]
    span = d.site_xpos[sites[1]] - d.site_xpos[sites[0]]
    length = np.linalg.norm(span)
    return (length > 0.0 and np.linalg.norm(np.cross(span / length, axis)) <= PARALLEL_TOL
            and all(_slides_only_along(m, d, m.site_bodyid[s], axis) for s in sites))


def _flags(value: int) -> int:
    """Disable flags without auto-reset, which the step loop and the replay switch off."""
    return value & ~int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)


def _saved(m: mujoco.MjModel) -> np.ndarray:
    """``m`` as MuJoCo saves it (MJB): every size, option and array, no pointers."""
    buffer = np.empty(mujoco.mj_sizeModel(m), dtype=np.uint8)
    mujoco.mj_saveModel(m, None, buffer)
    return buffer


def _changed(m: mujoco.MjModel, fresh: mujoco.MjModel) -> str | None:
    """The first array or option in which ``m`` differs from ``fresh``, or None.

    Compared as saved models first (0.03 ms), field by field only to name the difference.
    """
    fresh.opt.timestep, fresh.opt.integrator = m.opt.timestep, m.opt.integrator
    autoreset = int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    fresh.opt.disableflags = _flags(fresh.opt.disableflags) | (m.opt.disableflags & autoreset)
    if np.array_equal(_saved(m), _saved(fresh)):
        return None
    for name in dir(m):
        value = getattr(m, name)
        if (not name.startswith("_") and isinstance(value, np.ndarray)
                and not np.array_equal(value, getattr(fresh, name))):
            return name
    for name in dir(m.opt):
        if name.startswith("_") or name in _SET_BY_RUN or callable(getattr(m.opt, name)):
            continue
        ours, theirs = getattr(m.opt, name), getattr(fresh.opt, name)
        if name == "disableflags":
            ours, theirs = _flags(ours), _flags(theirs)
        if not np.array_equal(ours, theirs):
            return f"opt.{name}"
    return "saved model"


def _tendon_refusal(m: mujoco.MjModel, d: mujoco.MjData, tendon: int, axis: np.ndarray,
                    actuated: set) -> str | None:
    name = m.tendon(tendon).name
    for field, what in _EXTRAS:
        if np.any(getattr(m, field)[tendon]):
            return f"road tendon {name!r} has {what}"
    if tendon in actuated:
        return f"road tendon {name!r} carries an actuator"
    if m.tendon_damping[tendon] > 0.0 and not _constant_jacobian(m, d, tendon, axis):
        return f"damped road tendon {name!r} turns or stretches across its road's slide"
    return None


def refusal(engine: Compiled) -> str | None:
    """Why the replay of ``engine`` would not take the step loop's steps, or None."""
    m, d, cmap = engine.m, engine.d, engine.cmap
    mujoco.mj_resetData(m, d)  # engine.d is scratch: every user resets it first
    mujoco.mj_forward(m, d)
    joints = m.dof_jntid[cmap.road_dof]
    bodies = m.jnt_bodyid[joints]
    for body, joint in zip(bodies, joints, strict=True):
        if m.body_parentid[body] != 0 or m.body_jntnum[body] != 1 or m.jnt_type[joint] != _SLIDE:
            return f"road joint {m.joint(joint).name!r} is not a lone slide on the world"
    tendon_transmission = m.actuator_trntype == mujoco.mjtTrn.mjTRN_TENDON
    actuated = set(m.actuator_trnid[tendon_transmission, 0].tolist())
    road_of_body = dict(zip(bodies.tolist(), joints.tolist(), strict=True))
    for tendon in road_tendons(m, bodies):
        wraps = range(m.tendon_adr[tendon], m.tendon_adr[tendon] + m.tendon_num[tendon])
        road_body = next(m.site_bodyid[m.wrap_objid[w]] for w in wraps
                         if m.wrap_type[w] == mujoco.mjtWrap.mjWRAP_SITE
                         and m.site_bodyid[m.wrap_objid[w]] in road_of_body)
        axis = d.xaxis[road_of_body[road_body]]
        reason = _tendon_refusal(m, d, tendon, axis, actuated)
        if reason:
            return reason
    changed = _changed(m, engine.blueprint.spec.compile())
    return f"engine.m's {changed} was changed after compiling" if changed else None
