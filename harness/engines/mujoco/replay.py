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
  which is exact while both Jacobians are constant (a tyre under an axle);
- the vehicle trees' blocks of the implicit integrators' derivatives are unchanged.

Where the vehicle is not like that (a damped tyre under a pitching body, a road tendon with
friction loss or a limit, ``engine.m`` changed after compiling: ``equivalence.refusal``),
``replay_of`` declines and the step loop runs.

Checked in ``tests/test_replay.py`` against the step loop: bit for bit with undamped tyres,
to 2.4e-14 of the peak with damped ones; each refusal has a negative control. A step that
raises any of MuJoCo's warnings (a diverging run) stops the batch; ``integrate`` then runs the
step loop, which lets the state go non-finite as before.
"""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
from mujoco.batch import Batch

from harness.arrays import frozen
from harness.engines.mujoco.compiler import Compiled
from harness.engines.mujoco.coordinates import CoordinateMap
from harness.engines.mujoco.equivalence import refusal, road_tendons, tendon_jacobian

__all__ = ["CONTROLS", "Motion", "Replay", "replay_of"]

#: The rollout's controls: the feed-forward force and the road bodies' positions.
CONTROLS = mujoco.mjtState.mjSTATE_QFRC_APPLIED | mujoco.mjtState.mjSTATE_MOCAP_POS
#: The column of a warning's count in ``Batch.warning`` (mjWarningStat: lastinfo, number).
_NUMBER = 1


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
        """The rollout's control rows for the road joints' motion on the grid.

        Parameters
        ----------
        qpos : ndarray, shape (nt, m)
            The road joints' positions as the step loop writes them [m].
        qvel : ndarray, shape (nt, m)
            Their velocities [m/s].

        Returns
        -------
        ndarray, shape (nt, ncontrol)
            In MuJoCo's state order: ``qfrc_applied`` (nv) [N, N m], then ``mocap_pos`` [m].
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
        """Take ``nt - 1`` steps over the road table, from rest at the reference pose.

        Parameters
        ----------
        qpos, qvel : ndarray, shape (nt, m)
            The road joints' positions [m] and velocities [m/s] on the grid (see ``controls``).
        dt : float
            The time step [s].
        integrator : mujoco.mjtIntegrator
            Euler, implicit or implicitfast (``integrate.REPLAYED``).

        Returns
        -------
        Motion or None
            The paper coordinates on the grid as the step loop records them (q'' the forward
            pass's ``qacc``), or None if a step raised a warning (the run diverges).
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
        # A warning prints (and writes MUJOCO_LOG.TXT) only when its count is 0; any warning
        # that rises stops the batch, its remaining records repeating its last.
        batch.warning[0, :, _NUMBER] = 1
        before = int(batch.warning[0, :, _NUMBER].sum())
        batch.rollout(nt - 1, rows[:, :-1], control_spec=int(CONTROLS),
                      record=("qpos", "qvel", "qacc"),
                      out={"qpos": moved["qpos"][:, 1:], "qvel": moved["qvel"][:, 1:],
                           "qacc": moved["qacc"][:, :-1]})
        if int(batch.warning[0, :, _NUMBER].sum()) > before:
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


def replay_of(engine: Compiled) -> Replay | None:
    """The mocap replay of ``engine``, or None where it would not take the step loop's steps
    (``equivalence.refusal`` says why)."""
    if refusal(engine) is not None:
        return None
    m, d, cmap = engine.m, engine.d, engine.cmap
    mujoco.mj_resetData(m, d)  # engine.d is scratch: every user resets it first
    mujoco.mj_forward(m, d)
    joints = m.dof_jntid[cmap.road_dof]
    bodies = m.jnt_bodyid[joints]
    jac = tendon_jacobian(m, d)
    damped = np.array([t for t in road_tendons(m, bodies) if m.tendon_damping[t] > 0.0],
                      dtype=int)
    rm = _mocap_model(engine)
    names = [m.joint(j).name for j in m.dof_jntid]
    vehicle = np.setdiff1d(np.arange(m.nv), cmap.road_dof)
    into = np.array([rm.jnt_dofadr[rm.joint(names[v]).id] for v in vehicle], dtype=int)
    feed = np.zeros((rm.nv, len(joints)))
    feed[into] = -(jac[np.ix_(damped, vehicle)] * m.tendon_damping[damped, None]).T \
        @ jac[np.ix_(damped, cmap.road_dof)]
    mocap = np.array([rm.body_mocapid[rm.body(m.body(b).name).id] for b in bodies], dtype=int)
    return Replay(rm, CoordinateMap.of(rm, engine.blueprint.coordinates, ()), mocap,
                  m.body_pos[bodies],
                  d.xaxis[joints], m.qpos0[cmap.road_qpos], feed)
