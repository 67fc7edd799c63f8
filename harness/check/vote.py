"""Three-way verdicts: with three engines and the assembler, the one source that disagrees.

Two sources *agree* when their difference lies within what both being right allows: an engine
and the reference when the engine's check passes; two engines when their difference is at most
the sum of their own bounds against the reference (each within its bound of the truth, by the
triangle inequality). The *outlier* is the one source that every disagreement involves, and
that disagrees with at least two others: the others agree with each other and two of them
outvote it. It may be an engine, or the reference itself (the engines disagreeing with the
assembler and agreeing with each other). A source whose bound is too wide to tell may agree
with the outlier too. Any other pattern of disagreement names none, and says so.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Iterable, Mapping, Sequence

from harness.check.compare import (
    MatrixComparison,
    ResponseComparison,
    Verdict,
    compare_matrices,
)
from harness.check.tolerances import PAIR_MATRIX_TOLERANCE
from harness.equations.matrices import Matrices

__all__ = ["Vote", "matrix_vote", "response_vote", "vote"]


@dataclasses.dataclass(frozen=True)
class Vote:
    """Which sources agree on one check, and the outlier if there is one.

    Parameters
    ----------
    check : str
        ``"matrices"`` or the scenario's name.
    sources : tuple of str
        Every source that voted, the reference first.
    disagreeing : tuple of (str, str)
        The pairs that disagree.
    outlier : str or None
        The one source that disagrees with all the others, which agree with each other.
    """

    check: str
    sources: tuple[str, ...]
    disagreeing: tuple[tuple[str, str], ...]
    outlier: str | None

    @property
    def agreed(self) -> bool:
        return not self.disagreeing

    @property
    def message(self) -> str:
        """One line: who disagrees with whom."""
        if self.agreed:
            return f"all of {', '.join(self.sources)} agree"
        if self.outlier is not None:
            against = [s for s in self.sources if (self.outlier, s) in self.disagreeing
                       or (s, self.outlier) in self.disagreeing]
            others = [s for s in self.sources if s != self.outlier and s not in against]
            return (f"{self.outlier} disagrees with {', '.join(against)}, which agree"
                    + (f" ({', '.join(others)} cannot tell)" if others else ""))
        pairs = "; ".join(f"{a} vs {b}" for a, b in self.disagreeing)
        return f"no single outlier: {pairs} disagree"

    def to_json(self) -> dict:
        return {"check": self.check, "sources": list(self.sources),
                "disagreeing": [list(p) for p in self.disagreeing], "outlier": self.outlier,
                "message": self.message}


def vote(check: str, sources: Sequence[str], disagreeing: Iterable[tuple[str, str]]) -> Vote:
    """The outlier among ``sources`` given the pairs that disagree.

    With fewer than three sources no outlier can be named (two that disagree are one against
    one); nor when one pair alone disagrees (either may be wrong).
    """
    pairs = tuple((a, b) for a, b in itertools.combinations(sources, 2)
                  if (a, b) in set(disagreeing) or (b, a) in set(disagreeing))
    against = {s: {b if a == s else a for a, b in pairs if s in (a, b)} for s in sources}
    outliers = [s for s in sources if len(against[s]) >= 2 and all(s in p for p in pairs)]
    return Vote(check, tuple(sources), pairs, outliers[0] if len(outliers) == 1 else None)


def matrix_vote(reference: Matrices, matrices: Mapping[str, Matrices],
                checks: Sequence[MatrixComparison], engines: Sequence[str]) -> Vote:
    """The engines' matrices and the assembler's: each engine's check against the reference,
    and each pair of engines within ``PAIR_MATRIX_TOLERANCE``.

    ``engines`` names the engines that delivered matrices (keys of ``matrices``).
    """
    pairs = [(c.source, reference.source) for c in checks
             if c.source in engines and c.verdict is not Verdict.PASS]
    for a, b in itertools.combinations(engines, 2):
        if compare_matrices(matrices[a], matrices[b], PAIR_MATRIX_TOLERANCE).verdict \
                is not Verdict.PASS:
            pairs.append((a, b))
    return vote("matrices", (reference.source, *engines), pairs)


def response_vote(scenario: str, comparisons: Sequence[ResponseComparison],
                  cross: Sequence[ResponseComparison]) -> Vote:
    """One scenario's engines and the exact reference: each engine's verdict, and each pair of
    engines within the sum of their bounds (a pair with an unknown bound disagrees)."""
    if not comparisons:
        return vote(scenario, (), ())
    reference = comparisons[0].reference
    bound = {c.source: c.tolerance.value if c.tolerance else math.nan for c in comparisons}
    pairs = [(c.source, reference) for c in comparisons if c.verdict is not Verdict.PASS]
    for c in cross:
        allowed = bound.get(c.source, math.nan) + bound.get(c.reference, math.nan)
        if not c.worst <= allowed:  # NaN (unknown bound or error) disagrees
            pairs.append((c.source, c.reference))
    return vote(scenario, (reference, *bound), pairs)
