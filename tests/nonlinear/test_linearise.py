"""The nonlinear reference's symbolic linearisation against the deformation method: equal,
letter by letter, for every shipped vehicle (the paper's heights), and not equal when one
element of the reference is deliberately wrong."""

import pytest
import sympy

from harness.model.zoo import load_vehicle, vehicle_names
from harness.nonlinear import equations
from harness.nonlinear.cache import CheckedCache
from harness.nonlinear.linearise import paper_gap

#: The tractor's derivation and simplification take about 11 s.
SLOW = {"tractor_semitrailer"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n
                                  for n in vehicle_names()])
def test_linearisation_is_the_deformation_method_exactly(name):
    gap = paper_gap(load_vehicle(name))
    assert all(matrix.is_zero_matrix for matrix in gap.values()), {
        letter: matrix for letter, matrix in gap.items() if not matrix.is_zero_matrix}


def test_control_a_stiffer_suspension_inside_the_reference_shows_in_s(monkeypatch):
    """5 % more tension in the front suspension of the reference (nowhere else)."""
    plain = equations._element_force

    def stiffer(placer, model, element, sites, free_length):
        length, pair = plain(placer, model, element, sites, free_length)
        factor = sympy.Rational(105, 100) if element.name == "suspension_front" else 1
        return length, [(point, factor * force) for point, force in pair]

    monkeypatch.setattr(equations, "_DERIVED", CheckedCache(
        "derive", equations._derive, equations._same_derivation))
    monkeypatch.setattr(equations, "_element_force", stiffer)
    gap = paper_gap(load_vehicle("half_car"))
    assert not gap["S"].is_zero_matrix and not gap["K"].is_zero_matrix
    assert gap["M"].is_zero_matrix
