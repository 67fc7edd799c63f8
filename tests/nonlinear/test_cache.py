"""The nonlinear reference's caches: checked against the plain way on first reuse, and a kept
value that the plain way contradicts (a stale entry planted under another key) raises."""

import dataclasses

import pytest
import sympy

from harness.model.zoo import load_vehicle
from harness.nonlinear import compiled as compiled_module
from harness.nonlinear import equations, linearise
from harness.nonlinear.cache import CheckedCache, StaleCache


def test_an_entry_is_computed_once_and_checked_on_its_first_reuse_only():
    calls = {"compute": 0, "verify": 0}

    def compute(x):
        calls["compute"] += 1
        return x * x

    def verify(kept, x):
        calls["verify"] += 1
        return "" if kept == x * x else "wrong"

    cache = CheckedCache("square", compute, verify, kept=2)
    assert [cache.get(3, 3) for _ in range(4)] == [9] * 4
    assert calls == {"compute": 1, "verify": 1}
    cache.get(4, 4), cache.get(5, 5)  # the third key drops the oldest
    assert len(cache) == 2 and cache.get(3, 3) == 9 and calls["compute"] == 4


def test_control_a_planted_value_raises_on_first_reuse():
    cache = CheckedCache("square", lambda x: x * x, lambda kept, x: "" if kept == x * x
                         else f"{kept} is not {x}^2")
    cache.get(3, 3)
    cache._values[3] = 10
    with pytest.raises(StaleCache, match="square cache of three: .* 10 is not 3"):
        cache.get(3, 3, owner="three")


@pytest.fixture
def fresh(monkeypatch):
    """Empty caches of the three kinds, so that planting leaves the process's own alone."""
    monkeypatch.setattr(equations, "_DERIVED", CheckedCache(
        "derive", equations._derive, equations._same_derivation))
    monkeypatch.setattr(compiled_module, "_COMPILED", CheckedCache(
        "compiled", compiled_module._compile, compiled_module._same_compiled))
    monkeypatch.setattr(linearise, "_LINEARISED", CheckedCache(
        "linearised", linearise._linearised, linearise._same_linearisation))


@pytest.mark.usefixtures("fresh")
def test_honest_reuse_passes_every_check():
    model = load_vehicle("quarter_car")
    first = equations.derive(model)
    assert equations.derive(model) is first
    functions = compiled_module.compiled(first)
    assert compiled_module.compiled(first) is functions
    symbolic = linearise.linearise_symbolic(model)
    assert linearise.linearise_symbolic(model) is symbolic


@pytest.mark.usefixtures("fresh")
def test_control_wrong_values_planted_under_the_quarter_cars_keys_raise():
    """The half car's equations; compiled functions and a linearisation of the quarter car's
    own with the forcing, and S, 0.1 % off: each under the quarter car's key (the quarter car
    for its cost: it derives in a fifth of the half car's time)."""
    model = load_vehicle("quarter_car")
    derived = equations.derive(model)
    key = equations._structure(model)
    equations._DERIVED._values[key] = equations.derive(load_vehicle("half_car"))
    with pytest.raises(StaleCache, match="derive cache of quarter_car: .*mass matrix"):
        equations.derive(model)
    equations._DERIVED._values[key] = derived

    honest = compiled_module.compiled(derived)
    compiled_module._COMPILED._values[derived] = dataclasses.replace(
        honest, forcing=lambda *a: 1.001 * honest.forcing(*a))
    with pytest.raises(StaleCache, match="compiled cache of quarter_car: .*forcing"):
        compiled_module.compiled(derived)
    compiled_module._COMPILED._values[derived] = honest

    symbolic = linearise.linearise_symbolic(model)
    names = (model.coordinate_names, model.input_names)
    linearise._LINEARISED._values[(derived, *names)] = dataclasses.replace(
        symbolic, S=symbolic.S * sympy.Rational(1001, 1000))
    with pytest.raises(StaleCache, match="linearised cache of quarter_car: .*its S is 1.0e-03"):
        linearise.linearise_symbolic(model)
