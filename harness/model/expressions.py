"""Expressions in a model file (``"m1"``, ``"-b1"``, ``"b2 + b3"``): parsed, never executed.

A model file is data. Its expressions are read with Python's ``ast`` (parse only; nothing is
evaluated, ``sympify`` never sees the text) against a whitelist, and the sympy expression is
built node by node from what the whitelist allows:

- numbers (``12``, ``0.5``, ``2e5``), finite and real;
- declared names (the parameters; a load's time function also ``t`` and ``pi``);
- ``+ - * /``, unary ``-`` and ``+``, parentheses;
- ``**`` with a constant exponent of at most ``MAX_EXPONENT`` in size (so that no file can ask
  for a number with billions of digits);
- the functions ``sqrt``, ``sin``, ``cos``, ``abs`` of one argument.

Anything else (attributes, calls of other names, subscripts, comparisons, strings, complex
numbers, non-ASCII letters, which Python would silently fold into ASCII ones) is ``BadInput``
naming the file, the key and the column. The same tree is evaluated with floats for the numeric
path (``Expression.value``), so no value goes through sympy.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import operator
from collections.abc import Collection, Mapping
from functools import cached_property

import numpy as np
import sympy

from harness.errors import BadInput

__all__ = ["FUNCTIONS", "MAX_EXPONENT", "Expression", "parse_expression"]

#: Largest size of a constant exponent: a vehicle needs squares and square roots, not more.
MAX_EXPONENT = 8
#: The functions an expression may call: name -> (sympy function, float function).
FUNCTIONS = {
    "sqrt": (sympy.sqrt, math.sqrt),
    "sin": (sympy.sin, math.sin),
    "cos": (sympy.cos, math.cos),
    "abs": (sympy.Abs, abs),
}
_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


@dataclasses.dataclass(frozen=True)
class Expression:
    """A checked expression: its text, its tree and the names it uses.

    Parameters
    ----------
    text : str
        As written in the file.
    tree : ast.expr
        The parsed tree; only whitelisted nodes.
    names : frozenset of str
        The declared names it uses.
    where : str
        File and key, for messages.
    """

    text: str
    tree: ast.expr
    names: frozenset[str]
    where: str

    def sympy(self, symbols: Mapping[str, sympy.Basic]) -> sympy.Expr:
        """The sympy expression with each name replaced by ``symbols[name]``."""
        return _build(self.tree, symbols, _SYMPY)

    def value(self, values: Mapping[str, float]) -> float:
        """The float value with each name given by ``values[name]`` [SI].

        Raises
        ------
        BadInput
            If it has no finite real value there (a square root of a negative number, a
            division by zero, an overflow).
        """
        try:
            result = float(_build(self.tree, values, _FLOAT))
        except (ValueError, ZeroDivisionError, OverflowError, TypeError) as exc:
            raise BadInput(f"{self.where}: {self.text!r} has no finite real value ({exc})") \
                from None
        if not math.isfinite(result):
            raise BadInput(f"{self.where}: {self.text!r} is not finite ({result!r})")
        return result

    def samples(self, values: Mapping[str, object]) -> np.ndarray:
        """The values on arrays (``values`` may hold numpy arrays, such as the times ``t``)."""
        with np.errstate(all="ignore"):
            return np.asarray(_build(self.tree, values, _NUMPY), dtype=float)

    @cached_property
    def is_zero(self) -> bool:
        """Whether it is identically zero, whatever the values."""
        return self.sympy({n: sympy.Symbol(n, real=True) for n in self.names}) == 0


@dataclasses.dataclass(frozen=True)
class _Backend:
    number: object
    functions: Mapping[str, object]


_SYMPY = _Backend(lambda v: sympy.Integer(v) if isinstance(v, int) else sympy.Float(v),
                  {name: pair[0] for name, pair in FUNCTIONS.items()})
_FLOAT = _Backend(float, {name: pair[1] for name, pair in FUNCTIONS.items()})
_NUMPY = _Backend(float, {"sqrt": np.sqrt, "sin": np.sin, "cos": np.cos, "abs": np.abs})


def _build(node: ast.expr, names: Mapping[str, object], backend: _Backend):
    """The value of a checked tree in one backend (sympy objects or floats)."""
    if isinstance(node, ast.Constant):
        return backend.number(node.value)
    if isinstance(node, ast.Name):
        return names[node.id]
    if isinstance(node, ast.UnaryOp):
        return _UNARY[type(node.op)](_build(node.operand, names, backend))
    if isinstance(node, ast.BinOp):
        return _BINARY[type(node.op)](_build(node.left, names, backend),
                                      _build(node.right, names, backend))
    return backend.functions[node.func.id](_build(node.args[0], names, backend))


def parse_expression(text: object, names: Collection[str], origin: str,
                     where: str) -> Expression:
    """Check ``text`` against the whitelist and return it parsed.

    Parameters
    ----------
    text : str or number
        The expression as written in the file (a TOML number is taken as its decimal text).
    names : collection of str
        The declared names it may use (parameters; ``t`` and ``pi`` in a time function).
    origin, where : str
        The file and the key, for the message.

    Raises
    ------
    BadInput
        For text that is not an expression over the declared names within the whitelist; the
        message names the file, the key and the column.
    """
    place = f"{origin}: {where}"
    if isinstance(text, int | float) and not isinstance(text, bool):
        if not math.isfinite(text):
            raise BadInput(f"{place}: must be finite, got {text!r}")
        text = repr(float(text))
    if not isinstance(text, str):
        raise BadInput(f"{place}: expected an expression string, got {text!r}")
    for column, char in enumerate(text, 1):
        if not (char.isascii() and (char.isprintable() or char == " ")):
            raise BadInput(f"{place}: column {column}: character {char!r} is not allowed in "
                           f"an expression {text!r}")
    try:
        tree = ast.parse(text.strip(), mode="eval").body
    except SyntaxError as exc:
        column = exc.offset or 1
        raise BadInput(f"{place}: column {column}: cannot parse expression {text!r} "
                       f"({exc.msg})") from None
    used: set[str] = set()
    _check(tree, set(names), used, place, text)
    return Expression(text, tree, frozenset(used), place)


def _check(node: ast.AST, names: set[str], used: set[str], place: str, text: str) -> None:
    """Refuse any node outside the whitelist (BadInput with its column)."""

    def refuse(what: str) -> None:
        column = getattr(node, "col_offset", 0) + 1 + (len(text) - len(text.lstrip()))
        raise BadInput(f"{place}: column {column}: {what} is not allowed in an expression "
                       f"{text!r}")

    if isinstance(node, ast.Constant):
        value = node.value
        if isinstance(value, bool) or not isinstance(value, int | float):
            refuse(f"the constant {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            refuse(f"the non-finite number {value!r}")
    elif isinstance(node, ast.Name):
        if node.id not in names:
            refuse(f"the unknown parameter {node.id!r}")
        used.add(node.id)
    elif isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        _check(node.operand, names, used, place, text)
    elif isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        if isinstance(node.op, ast.Pow):
            _check_exponent(node.right, refuse)
        _check(node.left, names, used, place, text)
        _check(node.right, names, used, place, text)
    elif isinstance(node, ast.Call):
        func = node.func
        if not (isinstance(func, ast.Name) and func.id in FUNCTIONS):
            refuse(f"calling {ast.unparse(func)!r} (known functions: {' '.join(FUNCTIONS)})")
        if len(node.args) != 1 or node.keywords or isinstance(node.args[0], ast.Starred):
            refuse(f"{func.id} with other than one argument")
        _check(node.args[0], names, used, place, text)
    else:
        refuse(f"{type(node).__name__} {ast.unparse(node)!r}")


def _check_exponent(node: ast.expr, refuse) -> None:
    """An exponent is a number (or a negated one) of at most ``MAX_EXPONENT`` in size."""
    inner = node.operand if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY else node
    value = inner.value if isinstance(inner, ast.Constant) else None
    if (isinstance(value, bool) or not isinstance(value, int | float)
            or not abs(value) <= MAX_EXPONENT):
        refuse(f"the exponent {ast.unparse(node)!r} (a number of at most {MAX_EXPONENT} in size)")
