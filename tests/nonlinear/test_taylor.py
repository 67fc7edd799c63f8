"""The truncated Taylor series node by node equals sympy's own series of the whole
expression, and a node without a rule is refused, naming it."""

import pytest
import sympy

from harness.nonlinear.taylor import coefficients


def test_the_coefficients_equal_sympys_series_along_the_direction():
    x, y, a = sympy.symbols("x y a")
    dx, dy, e = sympy.symbols("dx dy e")
    shared = sympy.sqrt(3 + a * x + x * y)
    expressions = [shared * sympy.sin(x) / (2 + y) ** 3 + sympy.cos(y) ** 2,
                   shared ** 2 * x - y ** 3 / shared]  # a shared node, an integer power
    got = coefficients(expressions, {x: dx, y: dy}, 3)
    for expr, series in zip(expressions, got, strict=True):
        along = expr.xreplace({x: e * dx, y: e * dy})
        want = sympy.series(along, e, 0, 4).removeO()
        for k, term in enumerate(series):
            assert sympy.simplify(term - want.coeff(e, k)) == 0, (expr, k)


def test_control_a_node_without_a_rule_is_refused():
    x, y = sympy.symbols("x y")
    with pytest.raises(ValueError, match="atan2"):
        coefficients([sympy.atan2(x, 1 + y)], {x: 1, y: 1}, 3)
    with pytest.raises(ValueError, match="variable exponent"):
        coefficients([2 ** x], {x: 1}, 3)
