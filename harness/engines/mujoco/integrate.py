"""Time integration of the MuJoCo vehicle over a prescribed road.

MuJoCo takes every step itself, through its own step loop of the vehicle's model: before
every step the loop writes the road joints' position and velocity and their drives, then
calls ``mj_step`` (``mj_forward`` and ``mj_RungeKutta`` for RK4, which is what ``mj_step``
does for it, so that the forward pass's ``qacc`` can be recorded before RK4's stages
overwrite it). Nothing rests on MuJoCo's internals: the drives are written for every
integrator, whether or not its step couples the road to the vehicle, and that ``mj_step``
leaves the forward pass's ``qacc`` in ``d.qacc`` is checked on every run
(``_check_recorded_acceleration``).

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

import harness.engines.mujoco.compat as compat
from harness.analysis.response import Response
from harness.engines.mujoco.compiler import Compiled, compiled
from harness.engines.mujoco.road import Drives, RoadPlan, grid, road_plan
from harness.errors import BadInput, parse_enum
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["Drives", "Integrator", "RoadPlan", "Trajectory", "grid", "integrate", "road_plan",
           "simulate", "step_loop"]

SOURCE = "mujoco"


class Integrator(enum.Enum):
    """The installed MuJoCo's integrators (``mujoco.mjtIntegrator``), by their MJCF names."""

    EULER = "euler"
    RK4 = "rk4"
    IMPLICIT = "implicit"
    IMPLICITFAST = "implicitfast"
    if compat.integrator("discrete") is not None:  # MuJoCo 4 on
        DISCRETE = "discrete"

    @property
    def mjt(self) -> mujoco.mjtIntegrator:
        """The ``mujoco.mjtIntegrator`` value."""
        return compat.integrator(self.name)

    @classmethod
    def parse(cls, value: Integrator | str) -> Integrator:
        """An integrator from itself or its name (any case); BadInput for another name."""
        if not isinstance(value, cls):
            value = str(value).strip().lower()
        return parse_enum(cls, value, "--integrator: not a MuJoCo integrator")


@dataclasses.dataclass(frozen=True)
class Trajectory:
    """Raw MuJoCo state on the grid: qpos (nt, nq), qvel and qacc (nt, nv)."""

    qpos: np.ndarray
    qvel: np.ndarray
    qacc: np.ndarray


#: The warnings of mj_step's checks of qpos, qvel and qacc (non-finite or huge values).
_CHECKED = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
            mujoco.mjtWarning.mjWARN_BADQACC)


class RecordedAccelerationChanged(RuntimeError):
    """``mj_step`` did not leave the forward pass's ``qacc`` in ``d.qacc`` (a MuJoCo release
    that changed what its integrators leave there): the loop records after ``mj_forward``."""


def step_loop(engine: Compiled, road: RoadPlan, integrator: Integrator) -> Trajectory:
    """Step through the grid: write the road and its drives, step, record.

    Every integrator but RK4 runs ``mj_step`` and records after it: qpos and qvel of the next
    row, ``qacc`` of this one (the forward pass's, which ``_check_recorded_acceleration``
    verifies on this run; where it fails the run is taken again recording after an explicit
    ``mj_forward``). RK4 records between ``mj_forward`` and ``mj_RungeKutta``. The recorded
    road entries of qpos and qvel are the plan's. Auto-reset is disabled while stepping, so a
    diverging run shows its non-finite state.

    Parameters
    ----------
    engine : Compiled
        The model, with ``opt.timestep`` and ``opt.integrator`` set.
    road : RoadPlan
        The road on the grid.
    integrator : Integrator
        Which loop to run (``m.opt.integrator`` decides MuJoCo's).
    """
    m, d, cmap = engine.m, engine.d, engine.cmap
    nt = len(road.qpos)
    qpos, qvel, qacc = np.empty((nt, m.nq)), np.empty((nt, m.nv)), np.empty((nt, m.nv))
    flags = m.opt.disableflags
    m.opt.disableflags = flags | mujoco.mjtDisableBit.mjDSBL_AUTORESET
    try:
        writes = _RoadWrites(engine, road)
        if integrator is Integrator.RK4:
            _forward_then_advance(m, d, writes, qpos, qvel, qacc,
                                  lambda m, d: mujoco.mj_RungeKutta(m, d, 4))
        else:
            try:
                _step_then_record(m, d, writes, qpos, qvel, qacc)
            except RecordedAccelerationChanged:
                _forward_then_advance(m, d, writes, qpos, qvel, qacc, mujoco.mj_step)
    finally:
        m.opt.disableflags = flags
        for kind in _CHECKED:
            d.warning[kind].number -= 1
    qpos[:, cmap.road_qpos] = road.qpos
    qvel[:, cmap.road_dof] = road.qvel
    return Trajectory(qpos, qvel, qacc)


class _RoadWrites:
    """Writes row k of the road plan into MjData: the road joints' qpos and qvel and their
    drives' act and ctrl (four indexed assignments into views of MjData's arrays)."""

    def __init__(self, engine: Compiled, road: RoadPlan) -> None:
        d, cmap, drives = engine.d, engine.cmap, Drives.of(engine)
        self.d, self.static, self.road_dof = d, road.static, cmap.road_dof
        self.rest = cmap.qpos0
        self.qpos, self.qvel, self.act, self.ctrl = d.qpos, d.qvel, d.act, d.ctrl
        self.at = (cmap.road_qpos, cmap.road_dof, drives.act, drives.ctrl)
        self.rows = (road.qpos, road.qvel, road.act, road.ctrl)

    def reset(self, m: mujoco.MjModel) -> None:
        """From rest at the reference pose, the tyres' static load carried.

        mj_step's state checks print (and log to MUJOCO_LOG.TXT) a warning whose count is 0;
        a diverging run is reported by its non-finite state instead, so the counts start at 1
        (``step_loop`` gives them back afterwards).
        """
        mujoco.mj_resetData(m, self.d)
        self.d.qpos[:] = self.rest  # the equilibrium of given free lengths, else qpos0
        self.d.qfrc_applied[self.road_dof] = self.static
        for kind in _CHECKED:
            self.d.warning[kind].number = 1

    def __call__(self, k: int) -> None:
        (iq, iv, ia, ic), (q, v, a, c) = self.at, self.rows
        self.qpos[iq], self.qvel[iv], self.act[ia], self.ctrl[ic] = q[k], v[k], a[k], c[k]


def _forward_then_advance(m, d, writes, qpos, qvel, qacc, advance) -> None:
    """Write, ``mj_forward``, record row k, then ``advance`` (RK4, or the fallback)."""
    writes.reset(m)
    last = len(qpos) - 1
    for k in range(last + 1):
        writes(k)
        mujoco.mj_forward(m, d)
        qpos[k], qvel[k], qacc[k] = d.qpos, d.qvel, d.qacc
        if k < last:
            advance(m, d)


def _step_then_record(m, d, writes, qpos, qvel, qacc) -> None:
    """Write, ``mj_step``, record q, q' of row k + 1 and q'' of row k."""
    writes.reset(m)
    last = len(qpos) - 1
    checked = last // 2
    qpos[0], qvel[0] = d.qpos, d.qvel
    step = mujoco.mj_step
    for k in range(last):
        writes(k)
        if k == checked:
            _check_recorded_acceleration(m, d)
        else:
            step(m, d)
        qpos[k + 1], qvel[k + 1], qacc[k] = d.qpos, d.qvel, d.qacc
    writes(last)
    mujoco.mj_forward(m, d)
    qacc[last] = d.qacc


def _check_recorded_acceleration(m: mujoco.MjModel, d: mujoco.MjData) -> None:
    """One ``mj_step`` from ``d``'s state, checked to leave ``mj_forward``'s ``qacc`` there.

    The loop reads q'' after ``mj_step`` because MuJoCo documents that the quantities of the
    forward pass stay those of the step's start; this holds it to that on the installed
    release, once per run, at the run's middle step (where the vehicle is moving).

    Raises
    ------
    RecordedAccelerationChanged
        When ``d.qacc`` after ``mj_step`` differs from ``mj_forward``'s at the same state.
    """
    mujoco.mj_forward(m, d)
    forward = d.qacc.copy()
    mujoco.mj_step(m, d)
    if not np.array_equal(d.qacc, forward):
        raise RecordedAccelerationChanged(
            "mujoco: mj_step left another qacc than its forward pass's")


def integrate(engine: Compiled, model: Model, excitation: Excitation, steps: int, dt: float,
              integrator: Integrator) -> Response:
    """``simulate`` on a compiled engine: MuJoCo's step loop over the planned road."""
    engine.m.opt.timestep = dt
    engine.m.opt.integrator = integrator.mjt
    road = road_plan(engine, excitation, steps, dt)
    raw, cmap = step_loop(engine, road, integrator), engine.cmap
    return Response(source=SOURCE, coordinates=model.coordinate_names,
                    inputs=model.input_names, t=np.arange(steps + 1) * dt,
                    q=cmap.q(raw.qpos), qd=cmap.v(raw.qvel), qdd=cmap.v(raw.qacc),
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


