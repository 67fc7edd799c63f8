"""Real suspension geometry in every engine: one rule for where an element acts.

``harness.engines.geometry.element_lines`` places every element on a vertical line: at its
pitching end's x, at end ``a``'s when neither end pitches, refused when both pitch at
different x. The van (``vehicles/van.toml``: a front strut whose top mount sits behind the
axle line, a rear leaf spring acting at its two eyes) and every shipped vehicle must give the
deformation method's matrices in MuJoCo, Exudyn and Drake, and responses that pass; the
exported MJCF of the van must open alone at its equilibrium. The negative controls build the
engines with the other end's x as the line (the rule a naive port would take) and the checks
fail.
"""

from __future__ import annotations

import dataclasses
import importlib
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mujoco_support import EXPORTED_QACC, MASS, MATRIX

from harness.analysis.linear import modes
from harness.check.compare import Tolerance, Verdict
from harness.check.judgement import judge_responses
from harness.cli import main
from harness.engines import drake as dk
from harness.engines import exudyn as ex
from harness.engines import geometry
from harness.engines import mujoco as mj
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.inputs.scenarios import get_scenario
from harness.model.toml import load_model
from harness.model.zoo import load_vehicle, vehicle_names
from harness.sources import ENGINES, matrices_of, respond
from harness.testing import assert_close

VAN = Path(__file__).parent / "vehicles" / "van.toml"

#: Exudyn's ComputeLinearizedSystem and Drake's autodiff differentiate analytically: the same
#: float64 sums as the assembler in another order (measured 0 and 2.5e-16 on the van).
ANALYTIC = Tolerance("ANALYTIC_MATRIX_RTOL", 1e-12, "analytic Jacobians of the same forces: "
                     "round-off of differently ordered sums (measured 0 Exudyn, 2.5e-16 Drake)")

@pytest.fixture(scope="module")
def van():
    return load_model(VAN)


def _matrices(source: str, model):
    return {"mujoco": mj.matrices, "exudyn": ex.matrices, "drake": dk.matrices}[source](model)


def _assert_equal_to_assembler(source: str, model) -> None:
    ours, reference = _matrices(source, model), assemble(model)
    for name in ("M", "K", "S", "G", "H"):
        tolerance = (MASS if name == "M" else MATRIX) if source == "mujoco" else ANALYTIC
        assert_close(f"{source} {model.name} {name}", ours.matrix(name),
                     reference.matrix(name), tolerance)


# -- the rule ------------------------------------------------------------------------------
def test_each_element_acts_on_its_pitching_ends_line(van):
    lines = {line.name: line for line in geometry.element_lines(van, "test")}
    b1, b2, s, e = (van.values[k] for k in ("b1", "b2", "s", "e"))
    assert lines["strut_front"].x == pytest.approx(-b1 + s)
    assert lines["leaf_front"].x == pytest.approx(b2 - e)
    assert lines["leaf_rear"].x == pytest.approx(b2 + e)
    strut = lines["strut_front"]
    assert strut.a.site == "strut_front.a" and strut.a.offset == pytest.approx(s)
    assert strut.b.site == "strut_top" and strut.b.pitches
    assert lines["tyre_front"].a.site == "road_front"  # already on its line: the point's own
    assert lines["tyre_front"].x == pytest.approx(-b1)


def test_two_translating_ends_act_at_end_a(van):
    """A tyre whose contact patch is 0.05 m ahead of the hub: the line is at the patch."""
    inputs = tuple(dataclasses.replace(i, x="-b1 - 0.05") if i.name == "u1" else i
                   for i in van.inputs)
    lines = {ln.name: ln for ln in geometry.element_lines(
        dataclasses.replace(van, inputs=inputs), "test")}
    assert lines["tyre_front"].x == pytest.approx(-van.values["b1"] - 0.05)
    assert lines["tyre_front"].b.site == "tyre_front.b"
    assert lines["tyre_front"].b.offset == pytest.approx(-0.05)


def test_two_pitching_ends_at_different_x_are_refused(van):
    tractor = load_vehicle("tractor_semitrailer")
    joined = next(e for e in tractor.elements
                  if all(tractor.point(p).body is not None
                         and tractor.body(tractor.point(p).body).kind.value == "rigid"
                         for p in (e.a, e.b)))
    points = tuple(dataclasses.replace(p, x=f"({p.x or 0}) + 0.1") if p.name == joined.b
                   else p for p in tractor.points)
    bent = dataclasses.replace(tractor, points=points)
    for source in ("mujoco", "exudyn", "drake"):
        with pytest.raises(BadInput,
                           match=f"elements.{joined.name}: .*two pitching bodies") as info:
            _matrices(source, bent)
        assert "\n" not in str(info.value)


# -- the van and every shipped vehicle in every engine -------------------------------------
@pytest.mark.crosscheck
@pytest.mark.parametrize("source", ["mujoco", "exudyn", "drake"])
def test_crosscheck_van_matrices_equal_the_assembler(van, source):
    _assert_equal_to_assembler(source, van)


@pytest.mark.crosscheck
@pytest.mark.parametrize("source", ["mujoco", "exudyn", "drake"])
@pytest.mark.parametrize("name", vehicle_names())
def test_crosscheck_shipped_vehicle_matrices_equal_the_assembler(name, source):
    _assert_equal_to_assembler(source, load_vehicle(name))


def _on_the_other_end(model, engine):
    """The wrong rule: every line at the translating end's x (where the point sits)."""
    out = []
    for line in _right_rule(model, engine):
        ends = (line.a, line.b)
        moved = tuple(dataclasses.replace(end, offset=model.evaluate(
            model.point(end.point).x or "0", model.values), site=end.point)
            if not end.pitches else end for end in ends)
        out.append(dataclasses.replace(line, a=moved[0], b=moved[1]))
    return tuple(out)


_right_rule = geometry.element_lines


@pytest.mark.crosscheck
@pytest.mark.parametrize("source", ["mujoco", "exudyn", "drake"])
def test_negative_control_the_wrong_line_fails_the_matrix_check(van, source, monkeypatch):
    """Each engine built with the translating ends' sites at their points (the strut's axle
    end under the axle, 0.10 m from the strut top) gives a slanted element: its matrices
    are not the deformation method's."""
    target = (importlib.import_module("harness.engines.drake.build") if source == "drake"
              else geometry)
    monkeypatch.setattr(target, "element_lines", _on_the_other_end)
    with pytest.raises((AssertionError, BadInput)):
        _assert_equal_to_assembler(source, van)


@pytest.mark.crosscheck
def test_crosscheck_van_responses_pass_in_every_engine(van):
    scenario = get_scenario("bump-10")
    exc = scenario.excitation(van)
    responses = {e.value: respond(e, van, exc, t_end=scenario.duration, dt=scenario.dt)
                 for e in ENGINES}
    omegas = {e.value: 2 * np.pi * max(m.frequency_hz for m in modes(matrices_of(e, van)).modes)
              for e in ENGINES}
    judged = judge_responses(scenario.name, van, assemble(van), exc,
                             smoothness=scenario.smoothness, t_end=scenario.duration,
                             dt=scenario.dt, responses=responses, omega_max=omegas)
    assert len(judged.comparisons) == len(ENGINES)
    for result in judged.comparisons:
        assert result.verdict is Verdict.PASS, (result.source, result.worst, result.tolerance)


def test_exported_van_opens_alone_at_equilibrium(van, tmp_path):
    path = tmp_path / "van.xml"
    assert main(["export", "--engine", "mujoco", "--model", str(VAN), "--out", str(path)]) == 0
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert m.ntendon == len(van.elements)
    assert_close("van qacc at rest", d.qacc, np.zeros(m.nv), EXPORTED_QACC)
    with pytest.raises(AssertionError):  # negative control: one tendon 1 mm too long
        m.tendon_lengthspring[2] += 1e-3
        mujoco.mj_forward(m, d)
        assert_close("van qacc, a spring 1 mm long", d.qacc, np.zeros(m.nv), EXPORTED_QACC)
