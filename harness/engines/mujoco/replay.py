"""The first-order integrators' response stepped by MuJoCo itself, the roads as mocap bodies.

Why it is the same step
-----------------------
For Euler, implicit and implicitfast the step loop (``integrate.step_loop``) writes the road
joints' position and velocity before every step and throws their own update away: MuJoCo's
mass matrix does not couple the road trees to the vehicle's, and the implicit integrators'
velocity derivative keeps each tree's own block only, so a road joint acts on the vehicle
through the tendons' forces alone. A model whose road bodies are mocap bodies, placed from a
table, then takes the same steps, and ``mujoco.batch.Batch.rollout`` takes them all in one
call, with no Python between the steps:

- every tendon has the same length: a mocap body is put where the road joint puts its body,
  ``body_pos + axis (q - qpos0)`` (MuJoCo's slide kinematics);
- a mocap body has no velocity, so a damped tendon to a road misses the road's part of its
  velocity, ``J_road u'``. It is given back as the applied force ``-c J_vehicle^T J_road u'``,
  which is exact while both Jacobians are constant: the tendon stays parallel to the road's
  slide and both of its ends only slide along it (a tyre under an axle). For any other damped
  tendon to a road (a tyre under a pitching body) ``replay_of`` declines, and the step loop
  runs;
- the vehicle trees' blocks of the implicit integrators' derivatives are unchanged.

Checked in ``tests/test_replay.py`` against the step loop on the half car: agreement to
2e-14 of each coordinate's peak (measured), with the feed-forward left out as the negative
control. A step that raises one of MuJoCo's state warnings (a diverging run) stops the batch;
``integrate`` then runs the step loop, which lets the state go non-finite as before.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
from mujoco.batch import Batch

from harness.arrays import frozen
from harness.engines.mujoco.compiler import Compiled
from harness.engines.mujoco.coordinates import Axis, CoordinateMap

__all__ = ["PARALLEL_TOL", "Motion", "Replay", "replay_of"]

#: Largest sine of the angle between a damped road tendon and its road's slide [-]. The
#: feed-forward takes the tendon's Jacobian as constant; its entries are the cosine of that
#: angle, which moves from 1 by sin^2 / 2: at 1e-9, 5e-19, below float64's resolution at 1.
#: The generated vehicles put a tyre's two sites at the same x, angle 0 (sine 0 exactly).
PARALLEL_TOL = 1e-9
#: The rollout's controls: the feed-forward force and the road bodies' positions.
CONTROLS = mujoco.mjtState.mjSTATE_QFRC_APPLIED | mujoco.mjtState.mjSTATE_MOCAP_POS
#: MuJoCo's warnings of non-finite or huge qpos, qvel, qacc: a diverging step.
_CHECKED = np.array([int(w) for w in (mujoco.mjtWarning.mjWARN_BADQPOS,
                                      mujoco.mjtWarning.mjWARN_BADQVEL,
                                      mujoco.mjtWarning.mjWARN_BADQACC)])
#: The column of a warning's count in ``Batch.warning`` (mjWarningStat: lastinfo, number).
_NUMBER = 1
_SLIDE = int(mujoco.mjtJoint.mjJNT_SLIDE)


@dataclasses.dataclass(frozen=True)
class Motion:
    """The vehicle's paper coordinates on the grid: q [m, rad], q' and q'' (nt, n)."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclasses.dataclass(frozen=True)
class Replay:
    """The vehicle with its roads as mocap bodies, and how the road table drives them.

    Parameters
    ----------
    m : mujoco.MjModel
        The model without road joints or drives; its options are set by ``run``.
    cmap : CoordinateMap
        The paper's coordinates in ``m`` (no road inputs).
    mocap : ndarray of int, shape (m,)
        The mocap index of each input's road body.
    origin : ndarray, shape (m, 3)
        Each road body's position at its joint's ``qpos0`` [m].
    axis : ndarray, shape (m, 3)
        Each road slide's direction in the world [-].
    qpos0 : ndarray, shape (m,)
        The road joints' reference positions in the joint model [m].
    feed : ndarray, shape (nv, m)
        Applied force on ``m``'s dofs per unit road-joint velocity [N s/m, N s].
    """

    m: mujoco.MjModel
    cmap: CoordinateMap
    mocap: np.ndarray
    origin: np.ndarray
    axis: np.ndarray
    qpos0: np.ndarray
    feed: np.ndarray

    def __post_init__(self) -> None:
        for field in ("origin", "axis", "qpos0", "feed"):
            object.__setattr__(self, field, frozen(getattr(self, field)))

    def controls(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """The control rows (nt, ncontrol) for road joint positions ``qpos`` and rates ``qvel``.

        Components in MuJoCo's state order: ``qfrc_applied`` (nv), then ``mocap_pos``.
        """
        m = self.m
        rows = np.zeros((len(qpos), mujoco.mj_stateSize(m, CONTROLS)))
        rows[:, :m.nv] = qvel @ self.feed.T
        place = rows[:, m.nv:].reshape(len(qpos), m.nmocap, 3)
        mocap = m.body_mocapid >= 0
        place[:, m.body_mocapid[mocap]] = m.body_pos[mocap]  # any other mocap body stays put
        place[:, self.mocap] = self.origin + self.axis * (qpos - self.qpos0)[:, :, None]
        return rows

    def run(self, qpos: np.ndarray, qvel: np.ndarray, dt: float,
            integrator: mujoco.mjtIntegrator) -> Motion | None:
        """Step over the road table: ``qpos``, ``qvel`` (nt, m) of the road joints on the grid.

        Returns None if a step raised a state warning (the run diverges).
        """
        m = self.m
        m.opt.timestep, m.opt.integrator = dt, integrator
        # A reset would zero the counts and restart from qpos0, hiding the divergence.
        m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        rows = self.controls(qpos, qvel)[None]
        nt = rows.shape[1]
        # Recorded in place: the rollout writes rows 1.. of q, q' and rows ..-1 of q''.
        moved = {name: np.empty((1, nt, size)) for name, size in
                 (("qpos", m.nq), ("qvel", m.nv), ("qacc", m.nv))}
        moved["qpos"][0, 0], moved["qvel"][0, 0] = m.qpos0, 0.0
        batch = Batch(m, 1, nthread=1)
        batch.reset()
        # A warning prints (and writes MUJOCO_LOG.TXT) only when its count is 0.
        batch.warning[0, _CHECKED, _NUMBER] = 1
        batch.rollout(nt - 1, rows[:, :-1], control_spec=int(CONTROLS),
                      record=("qpos", "qvel", "qacc"),
                      out={"qpos": moved["qpos"][:, 1:], "qvel": moved["qvel"][:, 1:],
                           "qacc": moved["qacc"][:, :-1]})
        if (batch.warning[0, _CHECKED, _NUMBER] > 1).any():
            return None
        qpos_v, qvel_v, qacc_v = (moved[name][0] for name in ("qpos", "qvel", "qacc"))
        qacc_v[-1] = self._last_qacc(qpos_v[-1], qvel_v[-1], rows[0, -1])
        cmap = self.cmap
        return Motion(cmap.q(qpos_v), cmap.v(qvel_v), cmap.v(qacc_v))

    def _last_qacc(self, qpos: np.ndarray, qvel: np.ndarray, row: np.ndarray) -> np.ndarray:
        """The forward pass's qacc at the last grid time (the step loop's last record)."""
        m = self.m
        d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_setState(m, d, row, CONTROLS)
        mujoco.mj_forward(m, d)
        return d.qacc.copy()


def _dense_tendon_jacobian(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    moment = np.zeros((m.ntendon, m.nv))
    mujoco.mju_sparse2dense(moment, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
    return moment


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


def _mocap_model(engine: Compiled) -> mujoco.MjModel:
    """The engine's preloaded spec with each road joint and drive removed, its body mocap."""
    plan = engine.blueprint
    spec = plan.spec.copy()
    for axis, drive in zip(plan.inputs, plan.drives, strict=True):
        joint = spec.joint(axis.joint)
        body = joint.parent
        spec.delete(joint)
        spec.delete(spec.actuator(drive))
        body.mocap = True
    return spec.compile()


#: The compiled arrays the replay's model must share with the engine's, by tendon and by
#: vehicle body and dof: what a change made to ``engine.m`` after compiling would touch.
_TENDON_FIELDS = ("tendon_stiffness", "tendon_damping", "tendon_lengthspring",
                  "tendon_armature", "tendon_frictionloss")
_BODY_FIELDS = ("body_mass", "body_inertia", "body_ipos", "body_iquat", "body_pos",
                "body_quat", "body_gravcomp")
_DOF_FIELDS = ("dof_damping", "dof_armature", "dof_frictionloss")


def _same_vehicle(m: mujoco.MjModel, rm: mujoco.MjModel, vehicle: np.ndarray,
                  into: np.ndarray) -> bool:
    """Whether ``rm`` (from the engine's spec) still has ``m``'s values (``m`` is mutable)."""
    bodies = [b for b in range(1, m.nbody) if m.body_mocapid[b] < 0 and m.body_jntnum[b]
              and m.jnt_dofadr[m.body_jntadr[b]] in set(vehicle)]
    theirs = [rm.body(m.body(b).name).id for b in bodies]
    return (all(np.array_equal(getattr(m, f), getattr(rm, f)) for f in _TENDON_FIELDS)
            and all(np.array_equal(getattr(m, f)[bodies], getattr(rm, f)[theirs])
                    for f in _BODY_FIELDS)
            and all(np.array_equal(getattr(m, f)[vehicle], getattr(rm, f)[into])
                    for f in _DOF_FIELDS)
            and _same_options(m.opt, rm.opt))


#: Options ``run`` sets itself: the step, the integrator, and (in the flags) auto-reset off.
_SET_BY_RUN = frozenset({"timestep", "integrator"})


def _same_options(ours: mujoco.MjOption, theirs: mujoco.MjOption) -> bool:
    """Whether two models' options agree in everything ``Replay.run`` does not set."""
    autoreset = int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    for name in dir(ours):
        if name.startswith("_") or name in _SET_BY_RUN or callable(getattr(ours, name)):
            continue
        a, b = getattr(ours, name), getattr(theirs, name)
        if name == "disableflags":
            a, b = a & ~autoreset, b & ~autoreset
        if not np.array_equal(a, b):
            return False
    return True


def replay_of(engine: Compiled) -> Replay | None:
    """The mocap replay of ``engine``, or None if its geometry does not make it exact.

    Judged on the compiled joint model at its reference pose: each road joint must be the
    only joint of a body on the world, and each damped tendon with a road in its Jacobian
    must keep that Jacobian constant (``_constant_jacobian``). The replay's model is compiled
    from the engine's spec; if ``engine.m`` has been changed since (its tendons, its vehicle
    bodies or dofs, its options), the replay declines too.
    """
    m, cmap = engine.m, engine.cmap
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    joints = m.dof_jntid[cmap.road_dof]
    bodies = m.jnt_bodyid[joints]
    if any(m.body_parentid[b] != 0 or m.body_jntnum[b] != 1 or m.jnt_type[j] != _SLIDE
           for b, j in zip(bodies, joints, strict=True)):
        return None
    jac = _dense_tendon_jacobian(m, d)
    road = jac[:, cmap.road_dof]
    damped = np.flatnonzero((m.tendon_damping > 0.0) & (road != 0.0).any(axis=1))
    for t in damped:
        axis = d.xaxis[joints[np.flatnonzero(road[t])[0]]]
        if not _constant_jacobian(m, d, t, axis):
            return None
    rm = _mocap_model(engine)
    names = [m.joint(j).name for j in m.dof_jntid]
    vehicle = np.setdiff1d(np.arange(m.nv), cmap.road_dof)
    into = np.array([rm.jnt_dofadr[rm.joint(names[v]).id] for v in vehicle], dtype=int)
    if not _same_vehicle(m, rm, vehicle, into):
        return None
    mocap = np.array([rm.body_mocapid[rm.body(m.body(b).name).id] for b in bodies], dtype=int)
    feed = np.zeros((rm.nv, len(joints)))
    feed[into] = -(jac[damped][:, vehicle] * m.tendon_damping[damped, None]).T @ road[damped]
    axes = tuple(Axis(f"q{i}", names[v], s) for i, (v, s) in
                 enumerate(zip(cmap.dof, cmap.sign, strict=True)))
    return Replay(rm, CoordinateMap.of(rm, axes, ()), mocap, m.body_pos[bodies],
                  d.xaxis[joints], m.qpos0[cmap.road_qpos], feed)
