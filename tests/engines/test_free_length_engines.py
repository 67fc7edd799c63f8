"""Every engine with given free lengths: its own static equilibrium, against the exact
reference's, its matrices there and its motion from there."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from harness.check.compare import Verdict, compare_matrices
from harness.check.equilibrium import EQUILIBRIUM_TOLERANCE, compare_equilibrium
from harness.engines import engine
from harness.inputs.excitation import Excitation
from harness.model.toml import load_model
from harness.sources import reference_matrices

FREE = Path(__file__).parents[1] / "nonlinear" / "free.toml"
ENGINES = ("mujoco", "exudyn", "drake")
#: How far a response at rest on a still road may drift from the equilibrium [m, rad]: the
#: equilibrium's own error (below 1e-12 m, see EQUILIBRIUM_TOLERANCE) times the stiffness
#: over the mass, integrated over 0.2 s, is round-off; a start at the described pose instead
#: would swing by centimetres.
AT_REST_ATOL = 1e-10
#: The negative control's error in one spring's free length [m].
FREE_LENGTH_FAULT = 1e-3
#: How much closer than its tolerance an engine's equilibrium must come [-]: measured 2.4e-16
#: .. 3.2e-16 m, seven decades inside EQUILIBRIUM_ATOL; 1e-3 of it still tells a solver that
#: stopped early (at 1e-9 of the weight) from one that converged.
EQUILIBRIUM_MARGIN = 1e-3
#: The test vehicle's equilibrium is this far from its described pose at least [m]: 41 mm of
#: body heave (tests/nonlinear/free.toml), so a solver that stayed put cannot pass.
SAG_AT_LEAST = 0.04
#: How far beyond its tolerance the control's equilibrium must be [-]: 1 mm of free length
#: moves it by 8e-4 m (measured), 8e5 times EQUILIBRIUM_ATOL; 1e4 leaves margin.
FAULT_BEYOND = 1e4


@pytest.fixture(scope="module")
def model():
    return load_model(FREE)


@pytest.fixture(scope="module")
def reference(model):
    return reference_matrices(model)


def _off(model, element: str, by: float):
    """``model`` with the free length of ``element`` moved by ``by`` [m]."""
    elements = tuple(dataclasses.replace(e, free_length=e.free_length + by)
                     if e.name == element else e for e in model.elements)
    return dataclasses.replace(model, elements=elements)


@pytest.mark.parametrize("name", ENGINES)
def test_each_engine_finds_the_references_equilibrium(name, model, reference):
    mat = engine(name).matrices(model)
    check = compare_equilibrium(mat, reference)
    assert check.verdict is Verdict.PASS, check
    assert check.errors["q0"] <= EQUILIBRIUM_MARGIN * EQUILIBRIUM_TOLERANCE.value
    assert np.max(np.abs(mat.pose)) > SAG_AT_LEAST  # and it is far from the described pose
    matrices = compare_matrices(mat, reference)
    assert matrices.verdict is Verdict.PASS, matrices


@pytest.mark.parametrize("name", ENGINES)
def test_one_free_length_a_millimetre_off_fails(name, model, reference, monkeypatch):
    """The control: inside one engine the front suspension 1 mm longer."""
    adapter = engine(name)
    honest = adapter.matrices_fn
    monkeypatch.setattr(adapter, "matrices_fn", lambda m: honest(
        _off(m, "suspension_front", FREE_LENGTH_FAULT)))
    check = compare_equilibrium(adapter.matrices(model), reference)
    assert check.verdict is Verdict.FAIL
    assert check.errors["q0"] > FAULT_BEYOND * EQUILIBRIUM_TOLERANCE.value
    assert "q" in check.message


@pytest.mark.parametrize("name", ENGINES)
def test_each_engine_starts_at_rest_in_its_equilibrium(name, model):
    still = engine(name).simulate(model, Excitation.zero(model.input_names), t_end=0.2,
                                  dt=1e-3)
    assert np.max(np.abs(still.q)) < AT_REST_ATOL


def test_no_pose_is_an_error_not_a_pass(model, reference):
    described = dataclasses.replace(reference, pose=None)
    assert compare_equilibrium(described, reference).verdict is Verdict.ERROR


def test_the_nightly_matrices_stage_judges_each_equilibrium(model, monkeypatch):
    from harness.model.zoo import load_vehicle
    from harness.nightly import pipeline
    from harness.nightly.config import RunConfig

    config = RunConfig(model_file=str(FREE))
    reference, _, checks = pipeline._matrices_stage(model, config, [])
    rows = {c.source: c for c in checks}
    assert reference.source == "nonlinear" and reference.pose is not None
    for name in ENGINES:
        assert rows[f"{name} equilibrium"].verdict is Verdict.PASS
        assert rows[name].verdict is Verdict.PASS
    adapter, honest = engine("drake"), engine("drake").matrices_fn
    monkeypatch.setattr(adapter, "matrices_fn", lambda m: honest(
        _off(m, "tyre_rear", FREE_LENGTH_FAULT)))
    _, _, faulty = pipeline._matrices_stage(model, config, [])
    assert {c.source for c in faulty if c.verdict is not Verdict.PASS} >= {"drake equilibrium"}
    monkeypatch.undo()
    _, _, plain = pipeline._matrices_stage(load_vehicle("half_car"), RunConfig(), [])
    assert not any(c.source.endswith("equilibrium") for c in plain)


def test_exudyn_refuses_a_centre_of_mass_off_the_reference_point(model):
    """Its rigid body's node sits at the centre of mass, held horizontally: pitched at the
    equilibrium, its reference point would move sideways (measured: 2.3e-8 m off the
    reference's equilibrium and 4.6e-6 off its matrices with cg = 0.2 m)."""
    from harness.errors import BadInput

    bodies = tuple(dataclasses.replace(b, cg="0.2") if b.name == "body" else b
                   for b in model.bodies)
    moved = dataclasses.replace(model, bodies=bodies)
    with pytest.raises(BadInput) as info:
        engine("exudyn").matrices(moved)
    assert "bodies.body.cg" in str(info.value) and "\n" not in str(info.value)
    reference = reference_matrices(moved)
    for name in ("mujoco", "drake"):  # their bodies turn about the reference point
        assert compare_equilibrium(engine(name).matrices(moved), reference).verdict \
            is Verdict.PASS
