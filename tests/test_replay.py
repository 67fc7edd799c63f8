"""The replay (mocap roads, ``mujoco.batch``) takes the step loop's steps, and only where its
geometry makes that exact."""

from __future__ import annotations

from importlib import resources

import numpy as np
import pytest
import scipy.linalg
from mujoco_support import EXACT, smooth_road

from harness.check.compare import Tolerance
from harness.engines import mujoco as mj
from harness.engines.mujoco import replay as replay_module
from harness.engines.mujoco.integrate import REPLAYED, Integrator, integrate, road_plan, step_loop
from harness.engines.mujoco.replay import replay_of
from harness.equations.deformation import assemble
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle
from harness.testing import assert_close, relative_error

STEPS, DT = 2000, 1e-3
#: The replay adds the tyre damping's road share as an applied force instead of inside the
#: tendon's velocity: the same sum rounded in another order, a few ulps of a force per step.
#: The vehicle is damped, so the state's discrepancy does not grow beyond adding those up: at
#: most STEPS * 4 eps of the peak (1.8e-12 here; measured at most 2.4e-14 for q, q').
REPLAY = Tolerance("REPLAY_RTOL", STEPS * 4 * np.finfo(float).eps,
                   "the step loop's sums in another order, a few ulps per step, added up over "
                   "the steps (measured at most 2.4e-14 of the peak for q, q')")
#: The road's frequency in ``smooth_road`` [rad/s]: its accelerations' scale.
ROAD_OMEGA = 2.0 * np.pi * 2.0


def _acceleration_tolerance(model) -> Tolerance:
    """q'' reads the state's discrepancy through the stiffest mode: (omega_max / omega_road)^2
    times the state's tolerance, relative to the road-driven peak."""
    m = assemble(model)
    omega_max = float(np.sqrt(scipy.linalg.eigh(m.S, m.M, eigvals_only=True).max()))
    return Tolerance("REPLAY_ACCELERATION_RTOL", REPLAY.value * (omega_max / ROAD_OMEGA) ** 2,
                     f"REPLAY_RTOL times (omega_max {omega_max:.0f} rad/s / the road's "
                     f"{ROAD_OMEGA:.1f})^2 (measured at most 1.3e-12 of the peak)")


def _loop_and_replay(model, integrator, *, mjcf=None):
    engine = mj.compiled(model, mjcf=mjcf)
    road = smooth_road(0.01, model.input_names)
    replayed = integrate(engine, model, road, STEPS, DT, integrator)
    plan = road_plan(engine, road, STEPS, DT)
    raw = step_loop(engine, plan, integrator)
    cmap = engine.cmap
    return replayed, (cmap.q(raw.qpos), cmap.v(raw.qvel), cmap.v(raw.qacc))


def _assert_same(label, replayed, loop, model, tolerance=None):
    q, qd, qdd = loop
    assert_close(f"{label} q", replayed.q, q, tolerance or REPLAY)
    assert_close(f"{label} q'", replayed.qd, qd, tolerance or REPLAY)
    assert_close(f"{label} q''", replayed.qdd, qdd, tolerance or _acceleration_tolerance(model))


@pytest.mark.parametrize("name", ["half_car", "tractor_semitrailer"])
@pytest.mark.parametrize("integrator", sorted(i.value for i in REPLAYED))
def test_replay_takes_the_step_loops_steps(name, integrator):
    model = load_vehicle(name)
    assert replay_of(mj.compiled(model)) is not None
    _assert_same(f"{name} {integrator}", *_loop_and_replay(model, Integrator.parse(integrator)),
                 model)


def test_replay_of_the_hand_written_anchor():
    model = load_vehicle("half_car")
    _assert_same("anchor euler", *_loop_and_replay(model, Integrator.EULER, mjcf=mj.MJCF_PATH),
                 model)


def test_replay_check_catches_a_missing_feed_forward(monkeypatch):
    """Negative control: without the damping's road share the replay is another vehicle,
    and the comparison above sees it."""
    original = replay_module.Replay.controls

    def without_feed(self, qpos, qvel):
        rows = original(self, qpos, qvel)
        rows[:, :self.m.nv] = 0.0
        return rows
    monkeypatch.setattr(replay_module.Replay, "controls", without_feed)
    model = load_vehicle("half_car")
    replayed, loop = _loop_and_replay(model, Integrator.EULER)
    assert relative_error(replayed.qd, loop[1]) > 1e6 * REPLAY.value
    with pytest.raises(AssertionError):
        _assert_same("euler without the feed-forward", replayed, loop, model)


def _tyre_on_the_body(tmp_path, overrides=None):
    """The half car with its front tyre under the pitching body instead of the axle."""
    text = (resources.files("harness.model") / "vehicles" / "half_car.toml").read_text(
        encoding="utf-8")
    old = 'a = "road_front"\nb = "hub_front"\nstiffness = "c1"\ndamping = "k1"'
    new = 'a = "road_front"\nb = "body_front"\nstiffness = "c1"\ndamping = "k1"'
    assert old in text
    path = tmp_path / "tyre_on_body.toml"
    path.write_text(text.replace(old, new), encoding="utf-8")
    return load_model(path, overrides)


def test_a_damped_tyre_under_a_pitching_body_runs_the_step_loop(tmp_path):
    """Its Jacobian turns with the pitch, so the replay declines, and ``integrate`` gives the
    step loop's numbers exactly."""
    model = _tyre_on_the_body(tmp_path)
    assert replay_of(mj.compiled(model)) is None
    _assert_same("tyre on the body, euler", *_loop_and_replay(model, Integrator.EULER), model,
                 EXACT)


def test_an_undamped_tyre_under_a_pitching_body_is_replayed(tmp_path):
    """No damping, no feed-forward: the tendon's length alone is exact for any geometry."""
    model = _tyre_on_the_body(tmp_path, {"k1": 0.0})
    assert replay_of(mj.compiled(model)) is not None
    _assert_same("undamped tyre on the body", *_loop_and_replay(model, Integrator.EULER), model)


def test_geometry_check_catches_a_turning_jacobian(tmp_path, monkeypatch):
    """Negative control: replayed anyway, the tyre under the pitching body is no longer the
    step loop's vehicle, by far more than the replay's tolerance."""
    monkeypatch.setattr(replay_module, "_constant_jacobian", lambda *args: True)
    model = _tyre_on_the_body(tmp_path)
    assert replay_of(mj.compiled(model)) is not None
    replayed, loop = _loop_and_replay(model, Integrator.EULER)
    assert relative_error(replayed.q, loop[0]) > 1e3 * REPLAY.value
    with pytest.raises(AssertionError):
        _assert_same("tyre on the body, replayed anyway", replayed, loop, model)


def test_a_diverging_replay_gives_way_quietly(tmp_path, monkeypatch):
    """An unstable step (omega dt ~ 3.5) raises a state warning in the batch: the replay
    returns None, without MuJoCo's printed warning or MUJOCO_LOG.TXT."""
    monkeypatch.chdir(tmp_path)
    model = load_vehicle("half_car")
    engine = mj.compiled(model)
    plan = road_plan(engine, smooth_road(0.01), 600, 0.05, stages=False)
    assert replay_of(engine).run(plan.qpos, plan.qvel, 0.05, Integrator.EULER.mjt) is None
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_compiled_model_changed_afterwards_runs_the_step_loop():
    """The replay's model comes from the engine's spec: a value changed in ``engine.m`` since
    (here the front tyre's damping doubled) makes it decline, and ``integrate`` steps the
    changed model."""
    model = load_vehicle("half_car")
    engine = mj.compiled(model)
    engine.m.tendon_damping[0] *= 2.0
    assert replay_of(engine) is None
    replayed = integrate(engine, model, smooth_road(0.01), STEPS, DT, Integrator.EULER)
    raw = step_loop(engine, road_plan(engine, smooth_road(0.01), STEPS, DT), Integrator.EULER)
    assert_close("changed model, q", replayed.q, engine.cmap.q(raw.qpos), EXACT)


def test_a_changed_option_runs_the_step_loop():
    """Options count too: springs switched off in ``engine.m`` after compiling."""
    import mujoco

    engine = mj.compiled(load_vehicle("half_car"))
    assert replay_of(engine) is not None
    engine.m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_SPRING
    assert replay_of(engine) is None


def test_model_check_catches_a_changed_damping(monkeypatch):
    """Negative control: without the check the replay would step the spec's vehicle, not the
    changed one, and differ from the step loop."""
    monkeypatch.setattr(replay_module, "_same_vehicle", lambda *args: True)
    model = load_vehicle("half_car")
    engine = mj.compiled(model)
    engine.m.tendon_damping[0] *= 2.0
    replayed = integrate(engine, model, smooth_road(0.01), STEPS, DT, Integrator.EULER)
    raw = step_loop(engine, road_plan(engine, smooth_road(0.01), STEPS, DT), Integrator.EULER)
    assert relative_error(replayed.q, engine.cmap.q(raw.qpos)) > 1e3 * REPLAY.value
