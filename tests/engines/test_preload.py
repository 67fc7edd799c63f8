"""Every engine preloads the structure's own spring forces (``harness.engines.preload``), also
where the vehicle is statically indeterminate and other forces would hold its pose too."""

from __future__ import annotations

import numpy as np
import pytest

from harness.engines.drake.build import build as drake_build
from harness.engines.mujoco.compiler import build as mujoco_build
from harness.engines.preload import structure_tensions
from harness.model.zoo import load_vehicle
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import statics

#: How far an engine's free length may be from the exact reference's [m]: the same rule on
#: Jacobians and weights that agree to round-off (forces of 1e4 N over stiffnesses of 1e5 N/m:
#: 1e-16 x 0.1 m); 1e-12 m leaves margin. The least-norm forces the engines took before give
#: free lengths 1.1e-3 m off on ``three_axle`` (measured with the old rule; the control).
FREE_LENGTH_ATOL = 1e-12
#: The rule on the reference's own Jacobian gives back the reference's tensions [-]: the same
#: formula, round-off of a solve whose condition is below 1e5 (1e-16 x 1e5); 1e-9 leaves
#: margin, while the least-norm tensions differ by hundreds of newtons (1.1 mm of free length,
#: the control).
TENSION_RTOL = 1e-9


@pytest.fixture(scope="module")
def three_axle():
    model = load_vehicle("three_axle")
    equations = derive(model)
    return model, statics(model, equations, compiled(equations), STANDARD_GRAVITY)


def _mujoco_free_lengths(model) -> dict[str, float]:
    m = mujoco_build(model)
    return {m.tendon(i).name: float(m.tendon_lengthspring[i, 0]) for i in range(m.ntendon)}


def _drake_free_lengths(model) -> dict[str, float]:
    return {s.name: s.free_length for s in drake_build(model).springs}


@pytest.mark.parametrize("read", [_mujoco_free_lengths, _drake_free_lengths],
                         ids=["mujoco", "drake"])
def test_each_engine_preloads_the_structures_own_forces(three_axle, read):
    model, exact = three_axle
    engine = read(model)
    springs = [k for k, e in enumerate(model.elements) if e.stiffness]
    for k in springs:
        name = model.elements[k].name
        assert abs(engine[name] - exact.free_lengths[k]) <= FREE_LENGTH_ATOL, name


def test_control_the_least_norm_forces_are_another_vehicle(three_axle):
    """The rule the engines took before: forces that hold the same pose, other free lengths."""
    model, exact = three_axle
    springs = [k for k, e in enumerate(model.elements) if e.stiffness]
    c = np.array([model.evaluate(model.elements[k].stiffness, model.values) for k in springs])
    # the exact reference's tensions hold the pose: recover the force they balance from them
    tensions = exact.tensions[springs]
    jacobian = _length_jacobian(model, springs)
    force = jacobian.T @ tensions
    np.testing.assert_allclose(structure_tensions(jacobian, c, force), tensions,
                               rtol=TENSION_RTOL)
    least_norm, *_ = np.linalg.lstsq(jacobian.T, force, rcond=None)
    gap = np.max(np.abs((least_norm - tensions) / c))
    assert gap > 1e3 * FREE_LENGTH_ATOL, gap


def _length_jacobian(model, springs) -> np.ndarray:
    equations = derive(model)
    functions = compiled(equations)
    exact = statics(model, equations, functions, STANDARD_GRAVITY)
    n, n_u = len(equations.q), len(equations.u)
    full = functions.lengths_q(np.zeros(n), np.zeros(n_u), exact.constants)
    return full.reshape(len(model.elements), n)[springs]


def _least_norm(jacobian, stiffness, force):
    """The rule the engines took before: the least-norm forces that hold the pose."""
    solved, *_ = np.linalg.lstsq(jacobian.T, force, rcond=None)
    return solved


@pytest.mark.parametrize("module, read", [("harness.engines.mujoco.compiler",
                                           _mujoco_free_lengths),
                                          ("harness.engines.drake.build", _drake_free_lengths)],
                         ids=["mujoco", "drake"])
def test_control_an_engine_with_the_least_norm_rule_fails(three_axle, module, read,
                                                          monkeypatch):
    import importlib

    # the module itself: ``harness.engines.drake.build`` is also the package's function
    monkeypatch.setattr(importlib.import_module(module), "structure_tensions", _least_norm)
    model, exact = three_axle
    engine = read(model)
    gaps = [abs(engine[e.name] - exact.free_lengths[k])
            for k, e in enumerate(model.elements) if e.stiffness]
    assert max(gaps) > 1e6 * FREE_LENGTH_ATOL, max(gaps)
