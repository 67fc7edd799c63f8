"""How the assembler's cost grows: the deformation method against a plain incidence assembly.

The paper's argument for method C is that a unit state deforms only the elements attached to
the released coordinate, so the assembly of an n-mass chain costs O(n). The baseline is the
textbook linear-algebra assembly that gives the same matrices with numpy: the element-by-
coordinate incidence ``A`` and element-by-input incidence ``B`` (the chain's are bidiagonal),
``S = A^T diag(c) A``, ``K = A^T diag(k) A``, ``H = -A^T diag(c) B``, ``G = -A^T diag(k) B``,
``M = diag(m)``. Only the products are timed (the baseline is handed its arrays), so the ratio
is, if anything, unfair to the assembler.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from harness.arrays import relative_error
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.model.zoo import chain_model
from harness.timing import Benchmark

__all__ = ["ASSEMBLE_TARGET_RATIO", "CHAIN_SIZES", "AssemblyScaling", "ChainCost",
           "assemble_benchmark", "assembly_scaling", "best_time", "chain_cost",
           "growth_exponent", "incidence_matrices"]

#: Chain sizes measured (issue 16).
CHAIN_SIZES = (64, 256, 1024)
#: The assembler may cost at most this many times the incidence products at n = 1024.
ASSEMBLE_TARGET_RATIO = 10.0
#: Both ways give the same matrices: each entry is a sum of at most two float products, a few
#: float64 roundings relative to the largest entry.
SAME_MATRICES_RTOL = 1e-14


@dataclasses.dataclass(frozen=True)
class ChainCost:
    """The cost of assembling one chain.

    Parameters
    ----------
    n : int
        Number of masses.
    seconds : float
        ``assemble`` (columns, rest-position and inertia checks) [s], best of the repeats.
    baseline_seconds : float
        The numpy incidence products [s], best of the repeats.
    """

    n: int
    seconds: float
    baseline_seconds: float

    @property
    def ratio(self) -> float:
        return self.seconds / self.baseline_seconds


def best_time(action, repeat: int) -> float:
    """The best wall time of ``repeat`` calls of ``action`` [s]."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        best = min(best, time.perf_counter() - start)
    return best


def _incidence(model) -> dict[str, np.ndarray]:
    """The chain's arrays for the baseline: A, B and the element and mass values."""
    n, values = len(model.coordinates), model.values
    return {"A": np.eye(n) - np.eye(n, k=-1), "B": -np.eye(n, 1),
            "c": np.array([values[f"c{i}"] for i in range(1, n + 1)]),
            "k": np.array([values[f"k{i}"] for i in range(1, n + 1)]),
            "m": np.array([values[f"m{i}"] for i in range(1, n + 1)])}


def incidence_matrices(arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """M, K, S, G, H by the incidence products (the baseline)."""
    a, b = arrays["A"], arrays["B"]
    ca, ka = arrays["c"][:, None] * a, arrays["k"][:, None] * a
    return {"M": np.diag(arrays["m"]), "K": a.T @ ka, "S": a.T @ ca,
            "G": -(ka.T @ b), "H": -(ca.T @ b)}


def chain_cost(n: int, *, repeat: int = 3) -> ChainCost:
    """Time both ways on an n-mass chain, after checking they give the same matrices.

    Raises
    ------
    AssertionError
        If the baseline and the assembler disagree (the comparison would be meaningless).
    """
    model = chain_model(n)
    arrays = _incidence(model)
    ours, theirs = assemble(model), incidence_matrices(arrays)
    for name in MATRIX_NAMES:
        error = relative_error(ours.matrix(name), theirs[name])
        if not error <= SAME_MATRICES_RTOL:
            raise AssertionError(f"chain {n}: {name} of the baseline differs by {error:.3g}")
    return ChainCost(n, best_time(lambda: assemble(model), repeat),
                     best_time(lambda: incidence_matrices(arrays), repeat))


def growth_exponent(sizes, seconds) -> float:
    """The slope of log(seconds) against log(n), least squares."""
    return float(np.polyfit(np.log(sizes), np.log(seconds), 1)[0])


@dataclasses.dataclass(frozen=True)
class AssemblyScaling:
    """The chain costs at every size and how they grow.

    Parameters
    ----------
    costs : tuple of ChainCost
        One per size, in ``CHAIN_SIZES`` order.
    exponent, baseline_exponent : float
        Growth ``seconds ~ n^exponent`` of the assembler and of the baseline [-].
    """

    costs: tuple[ChainCost, ...]
    exponent: float
    baseline_exponent: float

    def describe(self) -> str:
        """One line: each size's times and ratio, and both growth exponents."""
        table = "; ".join(f"n={c.n}: {c.seconds:.3g} s vs {c.baseline_seconds:.3g} s "
                          f"(ratio {c.ratio:.2f})" for c in self.costs)
        return (f"chain against numpy S = A^T diag(c) A (products only); {table}; growth "
                f"n^{self.exponent:.2f} (baseline n^{self.baseline_exponent:.2f})")


def assembly_scaling(sizes=CHAIN_SIZES) -> AssemblyScaling:
    """``crosscheck bench --only assemble``: chains of 64, 256 and 1024 masses."""
    costs = tuple(chain_cost(n) for n in sizes)
    return AssemblyScaling(costs, growth_exponent(sizes, [c.seconds for c in costs]),
                           growth_exponent(sizes, [c.baseline_seconds for c in costs]))


def assemble_benchmark() -> Benchmark:
    """The assembler against the numpy incidence assembly, at the largest chain."""
    scaling = assembly_scaling()
    last = scaling.costs[-1]
    return Benchmark("assemble", last.seconds, last.baseline_seconds, ASSEMBLE_TARGET_RATIO,
                     f"ratio at n = {last.n}; {scaling.describe()}")
