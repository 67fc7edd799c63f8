"""Expressions over parameter names in a model file (``"m1"``, ``"-b1"``, ``"b2 + b3"``)."""

from __future__ import annotations

from collections.abc import Mapping

import sympy

from harness.errors import BadInput

__all__ = ["parse_expression"]


def parse_expression(text: object, symbols: Mapping[str, sympy.Symbol], origin: str,
                     where: str) -> sympy.Expr:
    """The sympy expression of ``text`` over the parameter ``symbols``.

    Parameters
    ----------
    text : str or number
        The expression as written in the file.
    symbols : mapping of str to sympy.Symbol
        The declared parameters.
    origin, where : str
        The file and the key, for the message.

    Raises
    ------
    BadInput
        For text that is not an expression over the declared parameters.
    """
    if isinstance(text, int | float) and not isinstance(text, bool):
        text = repr(float(text))
    if not isinstance(text, str):
        raise BadInput(f"{origin}: {where}: expected an expression string, got {text!r}")
    try:
        expr = sympy.sympify(text, locals=dict(symbols), rational=False)
    except (sympy.SympifyError, SyntaxError, TypeError) as exc:
        raise BadInput(f"{origin}: {where}: cannot parse expression {text!r} ({exc})") from None
    unknown = {str(s) for s in expr.free_symbols} - set(symbols)
    if unknown:
        raise BadInput(f"{origin}: {where}: unknown parameter {sorted(unknown)[0]!r} in {text!r}")
    return expr
