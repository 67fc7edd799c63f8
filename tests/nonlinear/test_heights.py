"""Points off the pitch axis (``points.z``): the engines build them, the exact equations see the
stiffness the tilting elements add, and the deformation method (the paper's assumption) does not.

``raised.toml`` is the half car with the front top mount 0.25 m above the body's pitch axis and
the rear 0.2 m below. A suspension of static tension T and length L whose body end sits h above
the axis adds ``T (h^2 / L - h)`` to the pitch stiffness: at the reference pose the element is
vertical, so ``d^2 L / d theta^2 = (dx/dtheta)^2 / L + d^2 z/dtheta^2 = h^2 / L - h``, derived
here by hand.
"""

from pathlib import Path

import numpy as np
import pytest

from harness.check.compare import Verdict, compare_matrices
from harness.engines import engine
from harness.engines.geometry import layout
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.linearise import linearise
from harness.nonlinear.statics import statics
from harness.sources import reference_matrices

RAISED = Path(__file__).with_name("raised.toml")
#: The hand formula against the symbolic linearisation evaluated in float [-].
FORMULA_RTOL = 1e-12


def _tilt_stiffness(model) -> float:
    equations = derive(model)
    held = statics(model, equations, compiled(equations), STANDARD_GRAVITY)
    heights = {p.name: float(p.z) for p in model.points}
    return sum(tension * (heights[e.b] ** 2 / length - heights[e.b])
               for e, tension, length in zip(model.elements, held.tensions, held.lengths,
                                             strict=True))


def test_the_paper_misses_the_tilting_suspensions_stiffness_and_only_it():
    model = load_model(RAISED)
    gap = linearise(model).S - assemble(model).S
    expected = np.zeros_like(gap)
    expected[3, 3] = _tilt_stiffness(model)
    assert abs(expected[3, 3]) > 100.0  # N m/rad: 0.1 % of the pitch stiffness
    assert np.max(np.abs(gap - expected)) <= FORMULA_RTOL * abs(expected[3, 3])


def test_control_on_the_pitch_axes_there_is_no_gap():
    model = load_vehicle("half_car")
    assert _tilt_stiffness(model) == 0.0
    assert np.array_equal(linearise(model).S, assemble(model).S)
    assert reference_matrices(model).source == "deformation"


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", ["mujoco", "exudyn", "drake"])
def test_every_engine_builds_the_mounts_where_the_description_puts_them(name):
    """Judged against the exact equations' linearisation (the nightly's reference for this
    vehicle), each engine passes; against the paper's matrices it would fail (the control)."""
    model = load_model(RAISED)
    mine = engine(name).matrices(model)
    assert reference_matrices(model).source == "nonlinear"
    assert compare_matrices(mine, reference_matrices(model)).verdict is Verdict.PASS
    assert compare_matrices(mine, assemble(model)).verdict is Verdict.FAIL


def test_a_height_on_a_translating_body_or_at_zero_length_is_one_line(tmp_path):
    text = RAISED.read_text()
    on_axle = text.replace('name = "hub_front"\nbody = "front_axle"',
                           'name = "hub_front"\nbody = "front_axle"\nz = 0.1')
    (tmp_path / "axle.toml").write_text(on_axle)
    with pytest.raises(BadInput, match=r"points.hub_front.z: a point on point mass"):
        load_model(tmp_path / "axle.toml")
    flat = text.replace("z = 0.25", "z = -0.6")  # the front mount down at the hub's height
    (tmp_path / "flat.toml").write_text(flat)
    with pytest.raises(BadInput, match=r"suspension_front: its ends are at one height"):
        layout(load_model(tmp_path / "flat.toml"), "mujoco")


def _judged(model, engines, monkeypatch=None, fitted=False):
    import math

    from harness.analysis.linear import modes
    from harness.check import judgement
    from harness.check.substeps import simulate
    from harness.inputs.scenarios import get_scenario
    from harness.nonlinear.kinks import kink_times

    if fitted:  # the fitted G theta^2 in place of the computed floor
        from types import SimpleNamespace

        from harness.check.error_model import GEOMETRIC_COEFFICIENT, input_scale

        def fitted_floor(model, matrices, excitation, *, coarse, **_):
            pitch = input_scale(model, excitation, coarse, scenario.smoothness).pitch
            return SimpleNamespace(value=GEOMETRIC_COEFFICIENT * pitch ** 2,
                                   method=SimpleNamespace(value="fitted"))
        monkeypatch.setattr(judgement, "geometric_floor", fitted_floor)
    import dataclasses

    # the bump's crossing and the swings it sets off (the scenario runs 3 s), for its cost
    scenario = dataclasses.replace(get_scenario("smooth-bump-10"), duration=1.2)
    excitation = scenario.excitation(model)
    responses = {e.name: simulate(e, model, excitation, t_end=scenario.duration, dt=scenario.dt)
                 for e in engines}
    omega = {e.name: 2 * math.pi * max(m.frequency_hz for m in modes(e.matrices(model)).modes)
             for e in engines}
    return judgement.judge_responses(scenario.name, model, reference_matrices(model),
                                     excitation, smoothness=scenario.smoothness,
                                     t_end=scenario.duration, dt=scenario.dt,
                                     responses=responses, omega_max=omega, pairs=False,
                                     kinks=kink_times(scenario, model))


@pytest.mark.crosscheck
def test_off_the_axes_the_responses_are_judged_with_the_computed_geometry(monkeypatch):
    """Every engine passes with the geometric floor computed from the exact motion. Controls:
    the fitted ``G theta^2`` (which assumes the points on the axes) fails them, and so does
    k3 x 1.05 inside MuJoCo with the computed floor."""
    from harness.check.faults import FaultyEngine, catalogue, find_fault

    model = load_model(RAISED)
    engines = [engine(n) for n in ("mujoco", "exudyn", "drake")]
    judged = _judged(model, engines)
    assert judged.scale.geometry is not None and judged.scale.geometry > 0
    assert all(c.verdict is Verdict.PASS for c in judged.comparisons), [
        (c.source, c.worst, c.tolerance.value) for c in judged.comparisons]
    faulty = FaultyEngine(engine("mujoco"), find_fault(catalogue(model, parameter_size=0.05),
                                                       "k3"))
    assert _judged(model, [faulty]).comparisons[0].verdict is Verdict.FAIL
    fitted = _judged(model, engines, monkeypatch, fitted=True)
    assert any(c.verdict is Verdict.FAIL for c in fitted.comparisons)


def test_the_matrices_command_names_the_gap_term_by_term(capsys):
    import json

    from harness.cli import main

    assert main(["matrices", "--source", "nonlinear", "--model", str(RAISED),
                 "--format", "json"]) == 0
    (entry,) = json.loads(capsys.readouterr().out)["paper_gap"]
    assert (entry["matrix"], entry["row"], entry["column"]) == ("S", "q4", "q4")
    assert entry["value"] == pytest.approx(_tilt_stiffness(load_model(RAISED)), rel=1e-12)
    assert "L0_suspension_front" in entry["term"]  # the preload enters through the free length
    assert main(["matrices", "--source", "nonlinear"]) == 0  # the half car: on the axes
    assert "paper's matrices): none" in capsys.readouterr().out


TALL = Path(__file__).with_name("tall.toml")


def test_a_centre_of_mass_above_the_axis_adds_inertia_and_a_negative_stiffness():
    """The hand formulas: m h^2 on the pitch inertia, -m g h on the pitch stiffness, nothing
    else; the half car (on the axis) is the control of ``test_control_on_the_pitch_axes``."""
    model = load_model(TALL)
    mass, height = model.values["m3"], 0.3
    exact, paper = linearise(model), assemble(model)
    expected_m, expected_s = np.zeros((4, 4)), np.zeros((4, 4))
    expected_m[3, 3] = mass * height ** 2
    expected_s[3, 3] = -mass * STANDARD_GRAVITY * height
    assert np.max(np.abs(exact.M - paper.M - expected_m)) <= FORMULA_RTOL * expected_m[3, 3]
    assert np.max(np.abs(exact.S - paper.S - expected_s)) <= FORMULA_RTOL * abs(expected_s[3, 3])


@pytest.mark.crosscheck
@pytest.mark.parametrize("name", ["mujoco", "drake"])
def test_mujoco_and_drake_put_the_mass_where_the_description_does(name):
    model = load_model(TALL)
    mine = engine(name).matrices(model)
    assert compare_matrices(mine, reference_matrices(model)).verdict is Verdict.PASS
    assert compare_matrices(mine, assemble(model)).verdict is Verdict.FAIL


def test_exudyn_refuses_a_centre_of_mass_off_the_axis_in_one_line():
    with pytest.raises(BadInput, match=r"bodies.body.cg_z: a centre of mass off the pitch axis"):
        engine("exudyn").matrices(load_model(TALL))
