"""Time integration of the MuJoCo vehicle over a prescribed road.

Two ways take the same steps. The step loop writes the road joints' position and velocity
(and, for RK4 and discrete, their drives) before every step from Python. For Euler, implicit
and implicitfast, where the vehicle's geometry makes it the same step, ``replay`` has MuJoCo
take every step in one call instead, the roads as mocap bodies (tested against the loop: bit
for bit with undamped tyres, 2.4e-14 with damped ones). Per Euler step on the half car, in one
run: simulate 6.0 us by the replay, 8.5 by the loop; ``mujoco.rollout`` 5.0 of the mocap model,
5.6 of the joint model.

Integrators and the tendon damping
----------------------------------
Every spring-damper is a tendon whose two ends lie on different kinematic trees (road <->
axle, axle <-> body), so its damping couples degrees of freedom that MuJoCo's mass matrix does
not couple. How each integrator treats that damping, and the agreement with the exact linear
response it gives (measured on the half car with MuJoCo 4.0.1, dt = 1e-3 s, a smooth
(1 - cos)^2 road of 10 um at 2 Hz, relative to each coordinate's peak):

``rk4``
    Classical Runge-Kutta, fully explicit: every stage re-evaluates the tendon damping, so the
    damping is integrated to fourth order like everything else. The road joints are part of the
    RK4 state; ``simulate`` drives them so that their sub-stages follow the road (see there),
    which keeps the fourth order (error ratio 14.5 from dt 4e-3 to 2e-3). Agreement 2e-9,
    floored by the reference's input hold; on a 1 cm road 2e-5, the engine's geometric
    nonlinearity (sin of the pitch), which the linear model omits.
``euler``
    Semi-implicit Euler. Its implicit damping ("eulerdamp") covers joint damping only; tendon
    damping is explicit. First order: 5.6e-3.
``implicitfast``, ``implicit``
    Implicit in velocity through ``qDeriv``, which keeps only the entries inside ``m.D_*``
    sparsity: for this model each tree's own block. The diagonal terms of every tendon
    damping and the body's heave-pitch coupling are implicit, the cross-tree couplings
    (axle-body, road-axle) explicit. First order, with the extra numerical dissipation of the
    implicit part: 7.8e-3 (``implicitfast``), 8.0e-3 (``implicit``, which adds only the RNE
    velocity derivative, zero here). The recorded accelerations (forward ``qacc``) differ by
    5e-2: the half-implicit damping excites the wheel-hop modes slightly.
``discrete``
    New in MuJoCo 4 ("discrete step map: constraint solve in the effective metric"). Measured
    to be backward Euler linearised on the whole system: its ``qacc`` solves
    (M + dt K + dt^2 S) a = f - dt S q', cross-tree tendon couplings included, so the damping
    and the stiffness are both implicit; ``qacc`` after the forward pass is this step
    acceleration, not the continuous one. First order and the most dissipative: 1.3e-2.
"""

from __future__ import annotations

import dataclasses
import enum
from pathlib import Path

import mujoco
import numpy as np
from numpy.lib.stride_tricks import as_strided

from harness.analysis.response import Response
from harness.engines.mujoco.compiler import Compiled, compiled
from harness.engines.mujoco.replay import Motion, replay_of
from harness.engines.mujoco.road import Drives, RoadPlan, grid, road_plan
from harness.errors import BadInput, parse_enum
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["REPLAYED", "STAGED", "Drives", "Integrator", "RoadPlan", "grid", "integrate",
           "road_plan", "simulate"]

SOURCE = "mujoco"


class Integrator(enum.Enum):
    """The integrators of MuJoCo 4 (``mujoco.mjtIntegrator``), by their MJCF names."""

    EULER = "euler"
    RK4 = "rk4"
    IMPLICIT = "implicit"
    IMPLICITFAST = "implicitfast"
    DISCRETE = "discrete"

    @property
    def mjt(self) -> mujoco.mjtIntegrator:
        """The ``mujoco.mjtIntegrator`` value."""
        return getattr(mujoco.mjtIntegrator, f"mjINT_{self.name}")

    @classmethod
    def parse(cls, value: Integrator | str) -> Integrator:
        """An integrator from itself or its name (any case); BadInput for another name."""
        if not isinstance(value, cls):
            value = str(value).strip().lower()
        return parse_enum(cls, value, "--integrator: not a MuJoCo integrator")


def _window(d: mujoco.MjData, *fields: np.ndarray) -> np.ndarray:
    """A flat float64 view of ``d``'s memory from the lowest to the highest of ``fields``.

    MjData keeps its fixed-size arrays (qpos, qvel, act, ctrl, qacc, ...) in one buffer, so
    one view spans them and a single fancy-indexed assignment or read touches several of
    them: one numpy operation per step instead of one per array (0.3 us against 1.7 us for
    two slice writes, measured). The view's base chain keeps ``d`` alive.
    """
    starts = [a.ctypes.data for a in fields]
    ends = [a.ctypes.data + a.nbytes for a in fields]
    base = d.qpos.ctypes.data  # qpos opens MjData's buffer of d.nbuffer bytes
    if min(starts) < base or max(ends) > base + d.nbuffer:
        raise RuntimeError("mujoco: the step loop's arrays are not all in MjData's buffer")
    first = fields[int(np.argmin(starts))]
    return as_strided(first, shape=((max(ends) - min(starts)) // first.itemsize,),
                      strides=(first.itemsize,))


def _offsets(window: np.ndarray, field: np.ndarray, addresses: np.ndarray) -> np.ndarray:
    """Indices into ``window`` of ``field[addresses]``."""
    start = (field.ctypes.data - window.ctypes.data) // window.itemsize
    return start + np.asarray(addresses, dtype=np.intp)


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Raw MuJoCo state on the grid: qpos (nt, nq), qvel and qacc (nt, nv)."""

    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray


#: The integrators whose step sees the road's acceleration: RK4 through its stages, discrete
#: through its implicit solve, which couples the trees. The others (Euler, implicit,
#: implicitfast) update each tree on its own (their implicit part keeps M's sparsity), so
#: the road drives, whose position and velocity are written at every step anyway, act on the
#: road's own acceleration only and are left idle.
STAGED = frozenset({Integrator.RK4, Integrator.DISCRETE})
#: The integrators stepped by ``replay`` (mocap roads, ``mujoco.batch``) where the geometry
#: makes it exact: those that update each tree on its own (see ``STAGED``).
REPLAYED = frozenset(Integrator) - STAGED


#: The warnings of mj_step's checks of qpos, qvel and qacc (non-finite or huge values).
_CHECKED = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
            mujoco.mjtWarning.mjWARN_BADQACC)


def step_loop(engine: Compiled, road: RoadPlan, integrator: Integrator, *,
              drives: bool | None = None) -> Trajectory:
    """Step through the grid: write the road (and its drives), step, record.

    Per step there is one write of the road (a fancy-indexed assignment into a view of
    MjData's buffer), one MuJoCo call and one copy of the buffer's span holding qpos, qvel
    and qacc into a preallocated block (``BLOCK``). Every integrator but RK4 runs
    ``mj_step`` (forward pass + integrator in one call), recording after it: their
    integrators leave the forward pass's ``qacc`` in ``d.qacc`` (tested bit-for-bit against
    ``mj_forward``), and the recorded road entries of qpos and qvel are restored from the
    plan afterwards. RK4 overwrites ``d.qacc`` in its stages, so it records between
    ``mj_forward`` and ``mj_RungeKutta``. Auto-reset is disabled while stepping, so a
    diverging run shows its non-finite state as it did with separate calls.

    Parameters
    ----------
    engine : Compiled
        The model, with ``opt.timestep`` and ``opt.integrator`` set.
    road : RoadPlan
        The road on the grid.
    integrator : Integrator
        Which loop to run (``m.opt.integrator`` decides MuJoCo's).
    drives : bool, optional
        Write the road drives' act and ctrl (default: for RK4 and discrete only).
    """
    m, d, cmap = engine.m, engine.d, engine.cmap
    drives = integrator in STAGED if drives is None else drives
    addresses = Drives.of(engine)
    nt, nq, nv = len(road.qpos), m.nq, m.nv
    mujoco.mj_resetData(m, d)
    d.qfrc_applied[cmap.road_dof] = road.static
    window = _window(d, d.qpos, d.qvel, d.qacc, d.act, d.ctrl)
    written = [_offsets(window, d.qpos, cmap.road_qpos), _offsets(window, d.qvel, cmap.road_dof)]
    rows = [road.qpos, road.qvel]
    if drives:
        written += [_offsets(window, d.act, addresses.act),
                    _offsets(window, d.ctrl, addresses.ctrl)]
        rows += [road.act, road.ctrl]
    into = np.concatenate(written)
    plan = np.ascontiguousarray(np.hstack(rows))
    read = np.concatenate([_offsets(window, d.qpos, np.arange(nq)),
                           _offsets(window, d.qvel, np.arange(nv)),
                           _offsets(window, d.qacc, np.arange(nv))])
    record = np.empty((nt, nq + 2 * nv))
    flags = m.opt.disableflags
    m.opt.disableflags = flags | mujoco.mjtDisableBit.mjDSBL_AUTORESET
    # mj_step's state checks print (and log to MUJOCO_LOG.TXT) a warning whose count is 0;
    # separate calls never checked, so the counts start at 1 and are given back afterwards.
    for kind in _CHECKED:
        d.warning[kind].number += 1
    try:
        if integrator is Integrator.RK4:
            _forward_then_step(m, d, window, into, plan, read, record)
        else:
            _step_then_record(m, d, window, into, plan, read, record)
    finally:
        m.opt.disableflags = flags
        for kind in _CHECKED:
            d.warning[kind].number -= 1
    out = Trajectory(record[:, :nq], record[:, nq:nq + nv], record[:, nq + nv:])
    out.qpos[:, cmap.road_qpos] = road.qpos
    out.qvel[:, cmap.road_dof] = road.qvel
    return out


#: Steps recorded per block: each step copies the contiguous span of MjData's buffer that
#: holds qpos, qvel and qacc (one plain copy, 0.5 us against 0.9 us for a fancy-indexed
#: read, measured), and each block is compacted to those entries at once.
BLOCK = 512


class _Reader:
    """Records qpos, qvel and qacc of each step into rows of ``record``, a block at a time."""

    def __init__(self, window: np.ndarray, read: np.ndarray, record: np.ndarray) -> None:
        lo, hi = int(read.min()), int(read.max()) + 1
        self.span, self.local, self.record = window[lo:hi], read - lo, record
        self.block = np.empty((BLOCK, hi - lo))

    def blocks(self, count: int):
        """(first, stop) of each block of ``count`` rows."""
        return ((first, min(first + BLOCK, count)) for first in range(0, count, BLOCK))

    def keep(self, first: int, stop: int) -> None:
        """Move the block's rows into ``record[first:stop]``."""
        self.record[first:stop] = self.block[: stop - first, self.local]


def _forward_then_step(m, d, window, into, plan, read, record) -> None:
    """RK4: write, forward, record row k, integrate (RK4 overwrites qacc in its stages)."""
    forward, runge_kutta = mujoco.mj_forward, mujoco.mj_RungeKutta
    reader = _Reader(window, read, record)
    span = reader.span
    for first, stop in reader.blocks(len(plan) - 1):
        for row, out in zip(plan[first:stop], reader.block, strict=False):
            window[into] = row
            forward(m, d)
            out[:] = span
            runge_kutta(m, d, 4)
        reader.keep(first, stop)
    window[into] = plan[-1]
    forward(m, d)
    record[-1] = window[read]


def _step_then_record(m, d, window, into, plan, read, record) -> None:
    """The others: write, mj_step, read (q, q' of row k + 1 and q'' of row k), then shift."""
    nq, nv = m.nq, m.nv
    start = window[read][: nq + nv]
    step = mujoco.mj_step
    reader = _Reader(window, read, record)
    span = reader.span
    for first, stop in reader.blocks(len(plan) - 1):
        for row, out in zip(plan[first:stop], reader.block, strict=False):
            window[into] = row
            step(m, d)
            out[:] = span
        reader.keep(first, stop)
    window[into] = plan[-1]
    mujoco.mj_forward(m, d)
    last = window[read][nq + nv:]
    state = record[:, : nq + nv]
    state[1:] = state[:-1].copy()
    state[0] = start
    record[-1, nq + nv:] = last


def integrate(engine: Compiled, model: Model, excitation: Excitation, steps: int, dt: float,
               integrator: Integrator) -> Response:
    """``simulate`` on a compiled engine: MuJoCo's own rollout where ``replay`` makes it the
    same step (``REPLAYED`` integrators, geometry permitting), else the step loop."""
    engine.m.opt.timestep = dt
    engine.m.opt.integrator = integrator.mjt
    road = road_plan(engine, excitation, steps, dt, stages=integrator in STAGED)
    replay = replay_of(engine) if integrator in REPLAYED else None
    moved = replay.run(road.qpos, road.qvel, dt, integrator.mjt) if replay else None
    if moved is None:
        raw, cmap = step_loop(engine, road, integrator), engine.cmap
        moved = Motion(cmap.q(raw.qpos), cmap.v(raw.qvel), cmap.v(raw.qacc))
    return Response(source=SOURCE, coordinates=model.coordinate_names,
                    inputs=model.input_names, t=np.arange(steps + 1) * dt,
                    q=moved.q, qd=moved.qd, qdd=moved.qdd,
                    u=road.u, ud=road.ud, integrator=integrator.value, dt=dt)


def simulate(model: Model, excitation: Excitation, *, t_end: float, dt: float,
             integrator: Integrator | str = Integrator.RK4,
             mjcf: str | Path | None = None) -> Response:
    """The MuJoCo vehicle's response to a prescribed road, from rest at the equilibrium.

    The excitation is evaluated once, on the grid and at the half steps (RK4's stage times).
    Before each step the road joints' position and velocity are written, and each road's
    integrator actuator is set so that its force is ``m_road * u''`` at the stage times
    (``act`` = u''(t), ``ctrl`` = 2 (u''(t + dt/2) - u''(t)) / dt, scaled by road mass / gain):
    inside RK4's sub-stages the road joints then follow the road exactly as RK4 would follow
    a prescribed u(t). The tyres' static load on the road bodies is cancelled by a constant
    ``qfrc_applied``.

    Parameters
    ----------
    model : Model
        The vehicle [SI].
    excitation : Excitation
        The road inputs u1, u2 [m] with their rates [m/s] and accelerations [m/s^2].
    t_end : float
        End time [s]; the grid is ``t = k * dt``, ``k = 0 .. round(t_end / dt)``.
    dt : float
        The MuJoCo time step [s].
    integrator : Integrator or str
        ``euler``, ``rk4``, ``implicit``, ``implicitfast`` or ``discrete`` (see the module
        docstring for what each does with the tendon damping).
    mjcf : str or Path, optional
        The hand-written anchor MJCF instead of the model generated from the description.

    Returns
    -------
    Response
        Source ``"mujoco"``: q, q', q'' from the equilibrium (q'' is MuJoCo's ``qacc`` at each
        grid time after the forward pass; for ``discrete`` that is the step's implicit
        acceleration), and u, u' as written to the road joints.

    Raises
    ------
    BadInput
        For an unknown integrator, a non-positive ``t_end`` or ``dt``, or an excitation for
        other inputs than the model's.
    """
    integrator = Integrator.parse(integrator)
    steps = grid(t_end, dt)
    if tuple(excitation.inputs) != model.input_names:
        raise BadInput(f"mujoco: the excitation drives {excitation.inputs}, the vehicle has "
                       f"inputs {model.input_names}")
    return integrate(compiled(model, mjcf=mjcf), model, excitation, steps, float(dt), integrator)


