"""The seed paper's printed formulas, transcribed as printed, and their audit.

Everything below is copied from the OCR text of Ferenczi (1975), section 5, without any
correction: the closed-form matrices, the equilibrium equations of method A, the ordered
equation set (2), the energies and derivatives of method B, and the force lists of method C.
Products are written with ``*`` and powers with ``**``; dots over symbols become ``d``/``dd``
suffixes (``q1d`` is q1', ``q1dd`` is q1''). Where the OCR text can be read more than one
way, the transcription keeps the literal reading and carries a note.

``audit()`` compares each printed item with the symbolic deformation-method derivation of the
shipped ``half_car`` model and lists the disagreements, and nothing else.
"""

from __future__ import annotations

import dataclasses

import sympy

from harness.equations.deformation import assemble_symbolic
from harness.model.zoo import load_vehicle

__all__ = ["Finding", "PrintedEntry", "PrintedExpression", "audit"]

_NAMES = "m1 m2 m3 J c1 c2 c3 c4 k1 k2 k3 k4 b1 b2"
_STATE = ("q1 q2 q3 q4 q1d q2d q3d q4d q1dd q2dd q3dd q4dd u1 u2 u1d u2d "
          "y1 y2 y1d y2d")


@dataclasses.dataclass(frozen=True)
class PrintedEntry:
    """One printed matrix entry (or one force of a force list, which is a matrix entry).

    ``row`` and ``col`` are 1-based, as the paper counts.
    """

    where: str
    matrix: str
    row: int
    col: int
    printed: str
    note: str = ""


@dataclasses.dataclass(frozen=True)
class PrintedExpression:
    """One printed equation (``lhs = rhs``) or expression, with what it must equal.

    ``kind`` says what the derivation compares it with: ``"equation i"`` (row i of
    M q'' + K q' + S q - G u' - H u = 0), ``"dU/dq i"`` (row i of S q - H u), ``"T"``,
    ``"D"`` or ``"U"``.
    """

    where: str
    kind: str
    printed: str
    note: str = ""


@dataclasses.dataclass(frozen=True)
class Finding:
    """A place where the printed text disagrees with the derivation."""

    where: str
    printed: str
    derived: str
    matrix: str | None = None
    row: int | None = None
    col: int | None = None
    note: str = ""

    def to_json(self) -> dict:
        out = {"where": self.where, "printed": self.printed, "derived": self.derived}
        if self.matrix is not None:
            out.update(matrix=self.matrix, row=self.row, col=self.col)
        if self.note:
            out["note"] = self.note
        return out


def _matrix_entries(where: str, name: str, rows: list[list[str]]) -> list[PrintedEntry]:
    return [PrintedEntry(where, name, i + 1, j + 1, text)
            for i, row in enumerate(rows) for j, text in enumerate(row)]


_CLOSED_FORM = "section 5, closed-form solution"

#: The closed-form matrices printed at the start of section 5, as printed.
PRINTED_MATRICES: tuple[PrintedEntry, ...] = tuple(
    _matrix_entries(_CLOSED_FORM, "M", [["m1", "0", "0", "0"], ["0", "m2", "0", "0"],
                                        ["0", "0", "m3", "0"], ["0", "0", "0", "J"]])
    + _matrix_entries(_CLOSED_FORM, "K", [
        ["k1 + k3", "0", "-k3", "k3*b1"],
        ["0", "k2 + k4", "-k4", "-k4*b2"],
        ["-k3", "-k4", "k3 + k4", "k4*k2 - k3*b1"],
        ["k3*b1", "-k4*k2", "k4*b2 - k3*b1", "k3*b1**2 + k4*b2**2"]])
    + _matrix_entries(_CLOSED_FORM, "S", [
        ["c1 + c3", "0", "-c3", "c3*b1"],
        ["0", "c2 + c4", "-c4", "-c4*b2"],
        ["-c3", "-c4", "c3 + c4", "c4*b2 - c3*b1"],
        ["c3*b1", "-c4*b2", "c4*b2 - c3*b1", "c3*b1**2 + c4*b2**2"]])
    + _matrix_entries(_CLOSED_FORM, "G", [["k1", "0"], ["0", "k2"], ["0", "0"], ["0", "0"]])
    + _matrix_entries(_CLOSED_FORM, "H", [["c1", "0"], ["0", "c2"], ["0", "0"], ["0", "0"]])
)

_C = "section 5 C"
_FORCE_ON = ("force on m1", "force on m2", "force on m3", "moment on m3")


def _force_list(label: str, matrix: str, col: int, forces: list[str]) -> list[PrintedEntry]:
    return [PrintedEntry(f"{_C}, {label}, {_FORCE_ON[i]}", matrix, i + 1, col, text)
            for i, text in enumerate(forces)]


#: The force lists of method C (section 5 C), as printed.
PRINTED_FORCE_LISTS: tuple[PrintedEntry, ...] = tuple(
    _force_list("q1 displaced by 1 (column 1 of S)", "S", 1, ["c1 + c2", "0", "-c3", "c3*b1"])
    + _force_list("q2 displaced by 1 (column 2 of S)", "S", 2,
                  ["0", "c2 + c4", "-c4", "-c4*b2"])
    + _force_list("q3 given velocity -1 (column 3 of K)", "K", 3,
                  ["-k3", "-k4", "k3 + k4", "k4*b2 - k3*b1"])
    + _force_list("u1 displaced by +1 (column 1 of H)", "H", 1, ["c1", "0", "0", "0"])
)

_A = "section 5 A, equilibrium of"
_EQ2 = "section 5 A, ordered equation set (2), row"
_LOST_PARENS = ("ambiguous: the OCR text has no parentheses here; read literally as printed. "
                "If parentheses were lost in the scan, (c3 + c4) q3 + (c4 b2 - c3 b1) q4 "
                "would agree with the derivation")
_LOST_DOTS = ("ambiguous: a dissipation function must be quadratic in the rates q', u'; the "
              "OCR text may have lost the dots over q and u. Read literally as printed")

#: Method A's equilibrium equations, the ordered set (2), and method B's expressions.
PRINTED_EXPRESSIONS: tuple[PrintedExpression, ...] = (
    PrintedExpression(f"{_A} the front running gear", "equation 1",
                      "m1*q1dd = -c1*(q1 - u1) + c3*(y1 - q1) - k1*(q1d - u1d) + k3*(y1d - q1d)"),
    PrintedExpression(f"{_A} the rear running gear", "equation 2",
                      "m2*q2dd = -c1*(q2 - u2) + c4*(y2 - q2) - k2*(q2d - u2d) + k4*(y2d - q2d)"),
    PrintedExpression(f"{_A} the body (heave)", "equation 3",
                      "m3*q3dd = -c3*(y1 - q1) - c4*(y2 - q2) - k3*(y1d - q1d) - k4*(y2d - q2d)"),
    PrintedExpression(f"{_A} the body (pitch)", "equation 4",
                      "J*q4dd = c3*b1*(y1 - q1) - c4*b2*(y2 - q2) + k3*b1*(y1d - q1d)"
                      " - k4*b2*(y2d - q2d)"),
    PrintedExpression(f"{_EQ2} 1", "equation 1",
                      "m1*q1dd + (k1 + k3)*q1d - k3*q3d + k3*b1*q4d + (c1 + c3)*q1 - c3*q3"
                      " + c3*b1*q4 = k1*u1d + c1*u1"),
    PrintedExpression(f"{_EQ2} 2", "equation 2",
                      "m2*q2dd + (k2 + k4)*q2d - k4*q3d - k4*b2*q4d + (c2 + c4)*q2 - c4*q3"
                      " - c4*b2*c4 = k2*u2d + c2*u2"),
    PrintedExpression(f"{_EQ2} 3", "equation 3",
                      "m3*q3dd - k3*q1d - k4*q2d + (k3 + k4)*q3d + (k4*b2 - k3*b1)*q4d - c3*q1"
                      " - c4*q2 + c3 + c4*q3 + c4*b2 - c3*b1*q4 = 0", _LOST_PARENS),
    PrintedExpression(f"{_EQ2} 4", "equation 4",
                      "J*q4dd + k3*b1*q1d - k4*b2*q2d + (k4*b2 - k3*b1)*q3d"
                      " + (k3*b1**2 + k4*b2**2)*q4d + c3*b1*q1 - c4*b2*q2 + (c4*b2 - c3*b1)*q3"
                      " + (c3*b1**2 + c4*b2**2)*q4 = 0"),
    PrintedExpression("section 5 B, kinetic energy T", "T",
                      "m1*q1d**2/2 + m2*q2d**2/2 + m3*q3d**2/2 + J*q4d**2/2"),
    PrintedExpression("section 5 B, dissipation function D", "D",
                      "k1*(q1 - u1)**2/2 + k2*(q2 - u2)**2/2 + k3*(y1 - q1)**2/2"
                      " + k4*(y2 - q2)**2/2", _LOST_DOTS),
    PrintedExpression("section 5 B, potential energy U", "U",
                      "c1*(q1 - u1)**2/2 + c2*(q2 - u2)**2/2 + c3*(y1 - q1)**2/2"
                      " + c4*(y2 - q2)**2/2"),
    PrintedExpression("section 5 B, dU/dq1", "dU/dq 1", "c1*(q1 - u1) - c3*(q3 - b1*q4 - q1)"),
    PrintedExpression("section 5 B, dU/dq2", "dU/dq 2", "c2*(q2 - u2) - c4*(q3 + b2*q4 - q2)"),
    PrintedExpression("section 5 B, dU/dq3", "dU/dq 3",
                      "c3*(q3 - b1*q4 - q1) + c4*(q3 + b2*q4 - q2)"),
    PrintedExpression("section 5 B, dU/dq4", "dU/dq 4",
                      "-c3*b1*(q3 - b1*q4 - q1) + c4*b2*(q3 + b2*q4 - q2)"),
)


def _symbols() -> dict[str, sympy.Symbol]:
    names = dict.fromkeys(_NAMES.split())
    syms = {n: sympy.Symbol(n, positive=True) for n in names}
    syms.update({n: sympy.Symbol(n, real=True) for n in _STATE.split()})
    return syms


def _parse(text: str, syms: dict) -> sympy.Expr:
    if "=" in text:
        lhs, rhs = text.split("=")
        return sympy.sympify(lhs, locals=syms) - sympy.sympify(rhs, locals=syms)
    return sympy.sympify(text, locals=syms)


class _Derivation:
    """The deformation-method closed form of ``half_car`` in the audit's symbols."""

    def __init__(self) -> None:
        model = load_vehicle("half_car")
        self.syms = _symbols()
        rename = {model.symbols[n]: self.syms[n] for n in model.symbols}
        closed = assemble_symbolic(model)
        self.matrices = {k: closed.matrix(k).xreplace(rename) for k in "MKSGH"}
        s = self.syms
        self.q = sympy.Matrix([s[f"q{i}"] for i in range(1, 5)])
        self.qd = sympy.Matrix([s[f"q{i}d"] for i in range(1, 5)])
        self.qdd = sympy.Matrix([s[f"q{i}dd"] for i in range(1, 5)])
        self.u = sympy.Matrix([s["u1"], s["u2"]])
        self.ud = sympy.Matrix([s["u1d"], s["u2d"]])
        self.aux = {s["y1"]: s["q3"] - s["b1"] * s["q4"], s["y2"]: s["q3"] + s["b2"] * s["q4"],
                    s["y1d"]: s["q3d"] - s["b1"] * s["q4d"],
                    s["y2d"]: s["q3d"] + s["b2"] * s["q4d"]}

    def expected(self, kind: str) -> sympy.Expr:
        mt = self.matrices
        if kind.startswith("equation"):
            i = int(kind.split()[1]) - 1
            rows = (mt["M"] * self.qdd + mt["K"] * self.qd + mt["S"] * self.q
                    - mt["G"] * self.ud - mt["H"] * self.u)
            return rows[i]
        if kind.startswith("dU/dq"):
            i = int(kind.split()[1]) - 1
            return (mt["S"] * self.q - mt["H"] * self.u)[i]
        if kind == "T":
            return (self.qd.T * mt["M"] * self.qd)[0] / 2
        if kind in ("D", "U"):
            a, b, x, w = (("K", "G", self.qd, self.ud) if kind == "D"
                          else ("S", "H", self.q, self.u))
            return sympy.expand((x.T * mt[a] * x)[0] / 2 - (x.T * mt[b] * w)[0]
                                + self._input_energy(kind, w))
        raise ValueError(kind)

    def _input_energy(self, kind: str, w: sympy.Matrix) -> sympy.Expr:
        # the part of D or U in the inputs alone: the tyres' (1/2) c u^2 (or k u'^2)
        s = self.syms
        coeff = ("k1", "k2") if kind == "D" else ("c1", "c2")
        return s[coeff[0]] * w[0] ** 2 / 2 + s[coeff[1]] * w[1] ** 2 / 2


def _pretty(expr: sympy.Expr) -> str:
    return str(sympy.factor_terms(sympy.expand(expr)))


def audit() -> list[Finding]:
    """Every place where the printed formulas disagree with the derivation, in paper order."""
    ref = _Derivation()
    findings: list[Finding] = []
    for entry in PRINTED_MATRICES + PRINTED_FORCE_LISTS:
        printed = _parse(entry.printed, ref.syms)
        derived = ref.matrices[entry.matrix][entry.row - 1, entry.col - 1]
        if sympy.expand(printed - derived) != 0:
            findings.append(Finding(entry.where, entry.printed, _pretty(derived), entry.matrix,
                                    entry.row, entry.col, entry.note))
    for item in PRINTED_EXPRESSIONS:
        printed = _parse(item.printed, ref.syms).xreplace(ref.aux)
        derived = ref.expected(item.kind)
        if sympy.expand(printed - derived) != 0:
            findings.append(Finding(item.where, item.printed, _derived_text(item, derived),
                                    note=item.note))
    return findings


def _derived_text(item: PrintedExpression, derived: sympy.Expr) -> str:
    if not item.kind.startswith("equation"):
        return _pretty(derived)
    syms = _symbols()
    lhs_vars = [syms[f"q{i}{d}"] for d in ("dd", "d", "") for i in range(1, 5)]
    rhs_vars = [syms[f"u{i}{d}"] for d in ("d", "") for i in range(1, 3)]
    poly = sympy.expand(derived)
    lhs = " + ".join(f"({sympy.factor_terms(poly.coeff(v))})*{v}" for v in lhs_vars
                     if poly.coeff(v) != 0)
    rhs = " + ".join(f"({sympy.factor_terms(-poly.coeff(v))})*{v}" for v in rhs_vars
                     if poly.coeff(v) != 0)
    return f"{lhs} = {rhs or 0}"
