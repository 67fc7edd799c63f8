"""The replay (mocap roads, ``mujoco.batch``) takes the step loop's steps, and only where the
vehicle makes that exact (``harness.engines.mujoco.equivalence``)."""

from __future__ import annotations

from importlib import resources

import mujoco
import numpy as np
import pytest
import scipy.linalg
from mujoco_support import EXACT, SMOOTH_ROAD_OMEGA, smooth_road

from harness.check.compare import Tolerance
from harness.engines import mujoco as mj
from harness.engines.mujoco import equivalence
from harness.engines.mujoco import replay as replay_module
from harness.engines.mujoco.compiler import Compiled
from harness.engines.mujoco.coordinates import CoordinateMap
from harness.engines.mujoco.equivalence import refusal
from harness.engines.mujoco.integrate import REPLAYED, Integrator, integrate, road_plan, step_loop
from harness.engines.mujoco.replay import replay_of
from harness.equations.deformation import assemble
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle
from harness.testing import assert_close, relative_error

STEPS, DT = 2000, 1e-3
INTEGRATORS = sorted(i.value for i in REPLAYED)
#: The replay adds the tyre damping's road share as an applied force instead of inside the
#: tendon's velocity: the same sum rounded in another order, a few ulps of a force per step.
#: The vehicle is damped, so the state's discrepancy does not grow beyond adding those up: at
#: most STEPS * 4 eps of the peak (1.8e-12 here; measured at most 2.4e-14 for q, q').
REPLAY = Tolerance("REPLAY_RTOL", STEPS * 4 * np.finfo(float).eps,
                   "the step loop's sums in another order, a few ulps per step, added up over "
                   "the steps (measured at most 2.4e-14 of the peak for q, q')")
#: What a bypassed check must miss by, at least, to count as caught [-].
CAUGHT = 1e3 * REPLAY.value


def _acceleration_tolerance(model) -> Tolerance:
    """q'' reads the state's discrepancy through the stiffest mode: (omega_max / omega_road)^2
    times the state's tolerance, relative to the road-driven peak."""
    m = assemble(model)
    omega_max = float(np.sqrt(scipy.linalg.eigh(m.S, m.M, eigvals_only=True).max()))
    return Tolerance("REPLAY_ACCELERATION_RTOL",
                     REPLAY.value * (omega_max / SMOOTH_ROAD_OMEGA) ** 2,
                     f"REPLAY_RTOL times (omega_max {omega_max:.0f} rad/s / the road's "
                     f"{SMOOTH_ROAD_OMEGA:.1f})^2 (measured at most 1.3e-12 of the peak)")


def _loop_and_replay(model, integrator, *, engine=None, steps=STEPS, dt=DT):
    """``integrate`` (the replay where it applies) and the step loop on the same engine."""
    engine = engine or mj.compiled(model)
    road = smooth_road(0.01, model.input_names)
    replayed = integrate(engine, model, road, steps, dt, integrator)
    raw = step_loop(engine, road_plan(engine, road, steps, dt), integrator)
    cmap = engine.cmap
    return replayed, (cmap.q(raw.qpos), cmap.v(raw.qvel), cmap.v(raw.qacc))


def _assert_same(label, replayed, loop, model, tolerance=None):
    q, qd, qdd = loop
    assert_close(f"{label} q", replayed.q, q, tolerance or REPLAY)
    assert_close(f"{label} q'", replayed.qd, qd, tolerance or REPLAY)
    assert_close(f"{label} q''", replayed.qdd, qdd, tolerance or _acceleration_tolerance(model))


# -- the same steps ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["half_car", "three_axle", "tractor_semitrailer"])
@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_replay_takes_the_step_loops_steps(name, integrator):
    model = load_vehicle(name)
    assert refusal(mj.compiled(model)) is None
    _assert_same(f"{name} {integrator}", *_loop_and_replay(model, Integrator.parse(integrator)),
                 model)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_with_undamped_tyres_the_replay_is_the_loop_bit_for_bit(integrator):
    """No feed-forward, nothing summed in another order: the kinematics, the implicit blocks
    and the rows' alignment are then checked exactly."""
    model = load_vehicle("half_car", {"k1": 0.0, "k2": 0.0})
    _assert_same(f"undamped tyres, {integrator}",
                 *_loop_and_replay(model, Integrator.parse(integrator)), model, EXACT)


def test_replay_of_the_anchor_and_without_gravity():
    model = load_vehicle("half_car")
    anchor = mj.compiled(model, mjcf=mj.MJCF_PATH)
    _assert_same("anchor euler", *_loop_and_replay(model, Integrator.EULER, engine=anchor), model)
    weightless = mj.compiled(model, mj.Gravity.OFF)
    _assert_same("no gravity, euler",
                 *_loop_and_replay(model, Integrator.EULER, engine=weightless), model)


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
    assert relative_error(replayed.qd, loop[1]) > CAUGHT
    with pytest.raises(AssertionError):
        _assert_same("euler without the feed-forward", replayed, loop, model)


# -- where the replay declines ----------------------------------------------------------------
def _tyre_on_the_body(tmp_path, overrides=None):
    """The half car with its front tyre under the pitching body instead of the axle."""
    text = (resources.files("harness.model") / "vehicles" / "half_car.toml").read_text(
        encoding="utf-8")
    old = 'a = "road_front"\nb = "hub_front"\nstiffness = "c1"\ndamping = "k1"'
    assert old in text
    path = tmp_path / "tyre_on_body.toml"
    path.write_text(text.replace(old, old.replace("hub_front", "body_front")), encoding="utf-8")
    return load_model(path, overrides)


def test_a_damped_tyre_under_a_pitching_body_runs_the_step_loop(tmp_path):
    """Its Jacobian turns with the pitch: the replay declines, ``integrate`` is the loop."""
    model = _tyre_on_the_body(tmp_path)
    assert "turns or stretches" in refusal(mj.compiled(model))
    _assert_same("tyre on the body, euler", *_loop_and_replay(model, Integrator.EULER), model,
                 EXACT)


def test_an_undamped_tyre_under_a_pitching_body_is_replayed(tmp_path):
    """No damping, no feed-forward: the tendon's length alone is exact for any geometry."""
    model = _tyre_on_the_body(tmp_path, {"k1": 0.0})
    assert refusal(mj.compiled(model)) is None
    _assert_same("undamped tyre on the body", *_loop_and_replay(model, Integrator.EULER), model)


def test_geometry_check_catches_a_turning_jacobian(tmp_path, monkeypatch):
    """Negative control: replayed anyway, the tyre under the pitching body is no longer the
    step loop's vehicle, by far more than the replay's tolerance."""
    monkeypatch.setattr(equivalence, "_constant_jacobian", lambda *args: True)
    model = _tyre_on_the_body(tmp_path)
    assert replay_of(mj.compiled(model)) is not None
    replayed, loop = _loop_and_replay(model, Integrator.EULER)
    assert relative_error(replayed.q, loop[0]) > CAUGHT


def _front_tyre(change) -> Compiled:
    """The half car compiled with ``change(tendon, spec)`` made to its front tyre's spec."""
    plan = mj.compiled(load_vehicle("half_car")).blueprint
    change(plan.spec.tendon("tyre_front"), plan.spec)
    m = plan.spec.compile()
    return Compiled(m, mujoco.MjData(m), CoordinateMap.of(m, plan.coordinates, plan.inputs),
                    plan)


def _actuated(tendon, spec):
    spec.add_actuator(name="tyre_motor", trntype=mujoco.mjtTrn.mjTRN_TENDON,
                      target=tendon.name, gainprm=[1.0] + [0.0] * 9)


def _limited(tendon, _spec):
    tendon.limited, tendon.range = mujoco.mjtLimited.mjLIMITED_TRUE, [0.0, 0.3]


#: Road-tendon properties the feed-forward does not carry: (label, change, refusal's words).
EXTRAS = [
    ("polynomial damping", lambda t, _s: setattr(t, "damping", [0.0, 2e4, 0.0]), "polynomial"),
    ("friction loss", lambda t, _s: setattr(t, "frictionloss", 20.0), "friction loss"),
    ("a limit", _limited, "a limit"),
    ("armature", lambda t, _s: setattr(t, "armature", 5.0), "armature"),
    ("an actuator", _actuated, "carries an actuator"),
]


@pytest.mark.parametrize(("label", "change", "words"), EXTRAS, ids=[e[0] for e in EXTRAS])
def test_a_road_tendon_with_more_than_a_spring_and_a_damper_runs_the_loop(label, change, words):
    engine = _front_tyre(change)
    assert words in refusal(engine)
    model = load_vehicle("half_car")
    _assert_same(f"tyre with {label}", *_loop_and_replay(model, Integrator.EULER,
                                                         engine=engine), model, EXACT)


@pytest.mark.parametrize("label", ["polynomial damping", "friction loss", "a limit"])
def test_road_tendon_check_catches_what_the_feed_forward_leaves_out(label, monkeypatch):
    """Negative control: replayed anyway, a tyre with a velocity-dependent force beyond its
    scalar damping (or a limit) is not the step loop's vehicle."""
    change = next(e[1] for e in EXTRAS if e[0] == label)
    monkeypatch.setattr(equivalence, "_tendon_refusal", lambda *args: None)
    engine = _front_tyre(change)
    assert replay_of(engine) is not None
    replayed, loop = _loop_and_replay(load_vehicle("half_car"), Integrator.EULER, engine=engine)
    assert relative_error(replayed.qd, loop[1]) > CAUGHT


CHANGES = [
    ("tendon_damping", lambda m: m.tendon_damping.__setitem__(0, 2.0 * m.tendon_damping[0])),
    ("jnt_stiffness", lambda m: m.jnt_stiffness.__setitem__(2, 1e4)),
    ("opt.disableflags", lambda m: setattr(
        m.opt, "disableflags", m.opt.disableflags | mujoco.mjtDisableBit.mjDSBL_SPRING)),
]


@pytest.mark.parametrize(("field", "change"), CHANGES, ids=[c[0] for c in CHANGES])
def test_a_model_changed_after_compiling_runs_the_step_loop(field, change):
    """The replay's model comes from the spec: a value changed in ``engine.m`` since makes
    it decline, and ``integrate`` steps the changed model."""
    model = load_vehicle("half_car")
    engine = mj.compiled(model)
    change(engine.m)
    assert refusal(engine) == f"engine.m's {field} was changed after compiling"
    replayed, loop = _loop_and_replay(model, Integrator.EULER, engine=engine)
    assert_close(f"{field} changed, q", replayed.q, loop[0], EXACT)


@pytest.mark.parametrize(("field", "change"), CHANGES, ids=[c[0] for c in CHANGES])
def test_model_check_catches_a_changed_value(field, change, monkeypatch):
    """Negative control: without the check the replay steps the spec's vehicle, not the
    changed one."""
    monkeypatch.setattr(equivalence, "_changed", lambda *args: None)
    model = load_vehicle("half_car")
    engine = mj.compiled(model)
    change(engine.m)
    replayed, loop = _loop_and_replay(model, Integrator.EULER, engine=engine)
    assert relative_error(replayed.q, loop[0]) > CAUGHT


# -- a diverging run --------------------------------------------------------------------------
def test_a_diverging_replay_gives_way_quietly(tmp_path, monkeypatch):
    """An unstable step (omega dt ~ 3.5) raises a warning in the batch: the replay returns
    None, without MuJoCo's printed warning or MUJOCO_LOG.TXT, and ``integrate`` then gives
    the step loop's run, non-finite rows included."""
    monkeypatch.chdir(tmp_path)
    model = load_vehicle("half_car")
    engine = mj.compiled(model)
    plan = road_plan(engine, smooth_road(0.01), 600, 0.05, stages=False)
    assert replay_of(engine).run(plan.qpos, plan.qvel, 0.05, Integrator.EULER.mjt) is None
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    replayed, loop = _loop_and_replay(model, Integrator.EULER, engine=engine, steps=600,
                                      dt=0.05)
    assert not np.isfinite(replayed.q[-1]).any()
    for got, want in zip((replayed.q, replayed.qd, replayed.qdd), loop, strict=True):
        assert np.array_equal(got, want, equal_nan=True)
