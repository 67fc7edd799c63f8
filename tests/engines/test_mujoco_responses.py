"""MuJoCo's time responses over a prescribed road against the exact linear response, the step loop,
its benchmark, and bad simulation input.

Tests that compare the engine with the assembler are marked ``crosscheck``.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from mujoco_support import EXACT, smooth_road
from mujoco_support import reference as reference  # a fixture
from mujoco_support import vehicle as vehicle  # a fixture

from harness.analysis.linear import exact_response
from harness.check.compare import Tolerance
from harness.engines import mujoco as mj
from harness.engines.bench import bench_road
from harness.engines.mujoco.bench import mujoco_step_benchmark, same_steps
from harness.engines.mujoco.compiler import compiled
from harness.engines.mujoco.integrate import Integrator, grid, integrate
from harness.engines.mujoco.native import native_rollout
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

RK4_RESPONSE = Tolerance("RK4_RESPONSE_RTOL", 1e-7, "RK4 at dt = 1e-3 on a smooth 10 um road: "
                         "fourth order (measured 2e-9, floored by the reference's input hold "
                         "at 1e-5 s); geometric nonlinearity (~theta^2) below 1e-10")
#: Error ratio for dt 4e-3 -> 2e-3: 16 for fourth order, 4 for second (measured 14.5; a
#: constant road force per step gives 3-6).
RK4_ORDER_RATIO = 10.0
FIRST_ORDER_RESPONSE = Tolerance("FIRST_ORDER_RESPONSE_RTOL", 3e-2, "explicit/semi-implicit "
                                 "first-order integrators at dt = 1e-3 on the same road: O(dt) "
                                 "(measured 5.6e-3 euler, 7.8e-3 implicitfast, 1.3e-2 "
                                 "discrete)")
#: ``discrete`` is new in MuJoCo 4; the older releases the adapter supports have no such integrator.
DISCRETE = pytest.param("discrete", marks=pytest.mark.skipif(
    not hasattr(mj.Integrator, "DISCRETE"), reason="this MuJoCo has no discrete integrator"))
REST = Tolerance("REST_ATOL", 1e-12, "zero road: the vehicle must not move from the "
                 "equilibrium beyond round-off [m, rad]")


# -- simulation ----------------------------------------------------------------------------
def test_simulation_starts_at_rest_and_is_finite(vehicle):
    road = smooth_road(0.01)
    r = mj.ENGINE.simulate(vehicle, road, t_end=0.5, dt=1e-3)
    assert r.source == "mujoco" and r.integrator == "rk4" and r.finite
    assert r.t.shape == (501,) and r.t[-1] == pytest.approx(0.5)
    assert_close("q at t = 0", r.q[0], np.zeros(4), EXACT)
    assert_close("q' at t = 0", r.qd[0], np.zeros(4), EXACT)
    sample = road(r.t)
    assert_close("u written", r.u, sample.u, REST)
    assert_close("u' written", r.ud, sample.ud, REST)
    assert np.max(np.abs(r.q[:, 2])) > 1e-3  # the body does move


def test_zero_road_stays_at_rest(vehicle):
    r = mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=1.0, dt=1e-3,
                    integrator=mj.Integrator.EULER)
    assert_close("q on a flat road", r.q, np.zeros_like(r.q), REST)


def _peak_relative(ours, exact) -> np.ndarray:
    return np.abs(ours.q - exact.q) / np.max(np.abs(exact.q), axis=0)


@pytest.mark.crosscheck
def test_crosscheck_response_rk4(vehicle, reference):
    road = smooth_road(1e-5)
    ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator="rk4")
    exact = exact_response(reference, road, t_end=1.0, dt=1e-3, substeps=100)
    assert_close("rk4 q / peak", _peak_relative(ours, exact), 0.0 * ours.q, RK4_RESPONSE)


@pytest.mark.crosscheck
def test_crosscheck_rk4_is_fourth_order(vehicle, reference):
    """Halving dt divides the error by about 16: the road drives keep RK4's order."""
    road = smooth_road(1e-5)
    errors = []
    for dt in (4e-3, 2e-3):
        ours = mj.simulate(vehicle, road, t_end=1.0, dt=dt, integrator=mj.Integrator.RK4)
        exact = exact_response(reference, road, t_end=1.0, dt=dt, substeps=round(dt / 1e-5))
        errors.append(np.max(np.abs(ours.q - exact.q)))
    assert errors[0] / errors[1] >= RK4_ORDER_RATIO, errors


@pytest.mark.crosscheck
@pytest.mark.parametrize("integrator", ["euler", "implicitfast", "implicit", DISCRETE])
def test_crosscheck_response_first_order(vehicle, reference, integrator):
    road = smooth_road(1e-5)
    ours = mj.simulate(vehicle, road, t_end=1.0, dt=1e-3, integrator=integrator)
    exact = exact_response(reference, road, t_end=1.0, dt=1e-3, substeps=20)
    assert ours.integrator == integrator
    assert_close(f"{integrator} q / peak", _peak_relative(ours, exact), 0.0 * ours.q,
                 FIRST_ORDER_RESPONSE)


def _plain_loop(engine_model, plan, method):
    """The step loop written plainly: one write per array, mj_forward, a copy of each array,
    then the integrator's own entry point (mj_step for discrete, which has none); the road
    drives written for every integrator, as the step loop writes them."""
    from harness.engines.mujoco.integrate import Drives, Integrator

    m, d, cmap = engine_model.m, engine_model.d, engine_model.cmap
    drives = Drives.of(engine_model)
    advance = {Integrator.EULER: mujoco.mj_Euler, Integrator.IMPLICIT: mujoco.mj_implicit,
               Integrator.IMPLICITFAST: mujoco.mj_implicit,
               Integrator.RK4: lambda m, d: mujoco.mj_RungeKutta(m, d, 4)}
    advance = advance.get(method, mujoco.mj_step)  # discrete (MuJoCo 4) has no entry point
    mujoco.mj_resetData(m, d)
    d.qfrc_applied[cmap.road_dof] = plan.static
    rows = []
    for k in range(len(plan.qpos)):
        d.qpos[cmap.road_qpos], d.qvel[cmap.road_dof] = plan.qpos[k], plan.qvel[k]
        d.act[drives.act], d.ctrl[drives.ctrl] = plan.act[k], plan.ctrl[k]
        mujoco.mj_forward(m, d)
        rows.append((d.qpos.copy(), d.qvel.copy(), d.qacc.copy()))
        if k < len(plan.qpos) - 1:
            advance(m, d)
    return [np.array(column) for column in zip(*rows, strict=True)]


def _planned(name, integrator):
    from harness.engines.mujoco.integrate import Integrator, road_plan

    model = load_vehicle(name)
    method = Integrator.parse(integrator)
    engine_model = mj.compiled(model)
    engine_model.m.opt.timestep, engine_model.m.opt.integrator = 1e-3, method.mjt
    # 1100 steps: two full blocks of the recorder and a partial one
    plan = road_plan(engine_model, smooth_road(0.01, model.input_names), 1100, 1e-3)
    return engine_model, plan, method


@pytest.mark.parametrize("name", ["half_car", "tractor_semitrailer"])
@pytest.mark.parametrize("integrator", ["euler", "rk4", "implicit", "implicitfast", DISCRETE])
def test_step_loop_is_the_plain_loop(name, integrator):
    """One write, one MuJoCo call and one read per step give the plain loop's numbers exactly:
    the road writes hit the right arrays, and mj_step leaves the forward pass's qacc."""
    from harness.engines.mujoco.integrate import step_loop

    engine_model, plan, method = _planned(name, integrator)
    q, v, a = _plain_loop(engine_model, plan, method)
    fast = step_loop(engine_model, plan, method)
    assert_close(f"{integrator} qpos", fast.qpos, q, EXACT)
    assert_close(f"{integrator} qvel", fast.qvel, v, EXACT)
    assert_close(f"{integrator} qacc", fast.qacc, a, EXACT)


def test_run_time_check_catches_an_mj_step_that_leaves_another_qacc(monkeypatch):
    """RK4's mj_step overwrites qacc in its stages. Stepped by the one-stage loop, the run-time
    check sees it, and the fallback (record after mj_forward) still gives the plain loop's
    numbers exactly. Negative control: with the check bypassed, the recorded qacc is wrong."""
    from harness.engines.mujoco import integrate

    engine_model, plan, method = _planned("half_car", "rk4")
    _, _, a = _plain_loop(engine_model, plan, method)
    checked = []
    original = integrate._check_recorded_acceleration

    def spy(m, d):
        try:
            original(m, d)
        except integrate.RecordedAccelerationChanged:
            checked.append("caught")
            raise
    monkeypatch.setattr(integrate, "_check_recorded_acceleration", spy)
    fallback = integrate.step_loop(engine_model, plan, integrate.Integrator.EULER)
    assert checked == ["caught"]
    assert_close("rk4 qacc after the fallback", fallback.qacc, a, EXACT)
    monkeypatch.setattr(integrate, "_check_recorded_acceleration", mujoco.mj_step)
    wrong = integrate.step_loop(engine_model, plan, integrate.Integrator.EULER)
    with pytest.raises(AssertionError):
        assert_close("rk4 qacc recorded after the step", wrong.qacc, a, EXACT)


def test_diverging_run_stays_non_finite(vehicle, tmp_path, monkeypatch):
    """Auto-reset is off while stepping: an unstable Euler step (omega dt ~ 3.5 for the tyres)
    ends non-finite instead of restarting from qpos0, quietly (no MUJOCO_LOG.TXT written),
    and the model's flags are given back."""
    monkeypatch.chdir(tmp_path)
    from harness.engines.mujoco.integrate import Integrator, integrate

    engine_model = mj.compiled(vehicle)
    flags = engine_model.m.opt.disableflags
    r = integrate(engine_model, vehicle, smooth_road(0.01), 600, 0.05, Integrator.EULER)
    assert np.isfinite(r.q[:50]).all() and not np.isfinite(r.q[-1]).any()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    assert engine_model.m.opt.disableflags == flags


@pytest.mark.parametrize("integrator", ["rk4", "implicitfast"])
def test_benchmark_steps_the_same_model_both_ways(integrator):
    """Before timing, the benchmark checks that mujoco.rollout steps the model simulate steps:
    bit-identical while the road is at rest (its bump starts at 0.5 s). Negative controls: a
    rollout one step behind is refused, and so is one of another model (a stiffer spring)."""
    b = mujoco_step_benchmark(t_end=1.0, repeats=1, integrator=integrator)
    assert b.seconds > 0.0 and b.baseline_seconds > 0.0
    model = load_vehicle("half_car")
    steps, road, chosen = grid(1.0, 1e-3), bench_road(model), Integrator.parse(integrator)
    engine = compiled(model)
    ours = integrate(engine, model, road, steps, 1e-3, chosen)
    state = native_rollout(engine, road, steps, 1e-3, chosen)()[0][0]
    same_steps(engine, ours, state)
    with pytest.raises(RuntimeError, match="same steps"):
        same_steps(engine, ours, np.concatenate([state[:1], state[:-1]]))
    stiffer = compiled(model.with_values({"c1": model.values["c1"] * 1.01}))
    other = native_rollout(stiffer, road, steps, 1e-3, chosen)()[0][0]
    with pytest.raises(RuntimeError, match="same steps"):
        same_steps(engine, ours, other)


# -- bad input -----------------------------------------------------------------------------
def test_unknown_integrator_is_bad_input(vehicle):
    with pytest.raises(BadInput, match="not a MuJoCo integrator") as info:
        mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=0.01, dt=1e-3,
                    integrator="leapfrog")
    assert "\n" not in str(info.value)


def test_excitation_with_loads_is_bad_input(vehicle):
    """The engines apply road inputs only: a load history is refused, never dropped."""
    zero = Excitation.zero(("u1", "u2"))

    def function(t):
        sample = zero(t)
        return InputSample(sample.u, sample.ud, sample.udd, np.ones((len(t), 1)))
    loaded = Excitation(("u1", "u2"), function, "a load", loads=("body_force",))
    with pytest.raises(BadInput, match="drives the loads body_force"):
        mj.simulate(vehicle, loaded, t_end=0.01, dt=1e-3)
    from harness.engines import exudyn as ex

    with pytest.raises(BadInput, match="drives the loads body_force"):
        ex.simulate(vehicle, loaded, t_end=0.01, dt=1e-3)


@pytest.mark.parametrize(("t_end", "dt"), [(0.0, 1e-3), (1.0, 0.0), (1e-4, 1e-3),
                                           (float("nan"), 1e-3)])
def test_bad_grid_is_bad_input(vehicle, t_end, dt):
    with pytest.raises(BadInput):
        mj.simulate(vehicle, Excitation.zero(("u1", "u2")), t_end=t_end, dt=dt)
