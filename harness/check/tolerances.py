"""Every tolerance of the cross-check, each a named constant with its reason and derivation.

A tolerance is a ``Tolerance``: a name (as reports and test failures print it), a value and one
line saying where the error it bounds comes from. The fixed ones (matrices, exact derivations,
modes, observed orders) are constants here; the time-response bound depends on the integrator,
the step and the input and is made by ``harness.check.error_model.response_tolerance`` from
fitted constants written down there.
"""

from __future__ import annotations

import dataclasses

__all__ = [
    "CONVERGENCE_LADDERS",
    "CONVERGENCE_REFERENCE_SUBSTEPS",
    "EXACT_TOLERANCE",
    "EXPECTED_ORDERS",
    "MATRIX_TOLERANCE",
    "MODAL_TOLERANCES",
    "PAIR_MATRIX_TOLERANCE",
    "SCHEME_ABSOLUTE_FLOOR",
    "SCHEME_GEOMETRIC_COEFFICIENT",
    "OrderRange",
    "Tolerance",
]


@dataclasses.dataclass(frozen=True)
class Tolerance:
    """A named tolerance and why it has its value.

    Parameters
    ----------
    name : str
    value : float
        The bound [-] (relative, or as the check that uses it says).
    reason : str
        One line: where the error comes from and why this bound.
    integrator : str
        The integrator it holds for (``"any"`` for matrices).
    dt : float or None
        The step it holds for [s].
    """

    name: str
    value: float
    reason: str
    integrator: str = "any"
    dt: float | None = None

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


# -- matrices and modes -----------------------------------------------------------------------
#: Engine matrices by central differences against the assembler.
MATRIX_TOLERANCE = Tolerance(
    "MATRIX_FD_RTOL", 1e-8,
    "central differences at a step of ~1e-6: truncation O(h^2) ~1e-12, round-off "
    "eps/h ~1e-10 of the largest entry; 1e-8 leaves two decades of margin")
#: Two engines' matrices against each other, for the three-way vote (``harness.check.vote``).
PAIR_MATRIX_TOLERANCE = Tolerance(
    "MATRIX_PAIR_RTOL", 2 * MATRIX_TOLERANCE.value,
    "each engine within MATRIX_FD_RTOL of the truth: two differ by at most twice it "
    "(triangle inequality)")
#: Method A and B against C: exact rational arithmetic, then one float evaluation.
EXACT_TOLERANCE = Tolerance(
    "EXACT_RTOL", 1e-12, "the derivations are symbolic and exact; only float64 evaluation "
    "round-off separates them")

MODAL_TOLERANCES = {
    "frequency": Tolerance("MODAL_FREQUENCY_RTOL", 1e-7,
                           "eigenvalues are continuous in the matrices: a 1e-8 matrix error "
                           "moves a well-separated eigenvalue by about as much, times the "
                           "condition of the eigenvector basis (< 10 here)"),
    "damping": Tolerance("MODAL_DAMPING_ATOL", 1e-7, "as for the frequencies"),
    "mac": Tolerance("MODAL_MAC_MIN_DEFECT", 1e-6,
                     "1 - MAC is quadratic in the shape error: matrix errors of 1e-8 give "
                     "~1e-14; 1e-6 flags any real change of shape"),
}

# -- the exact reference ----------------------------------------------------------------------
#: Input samples per finest step of the convergence study's exact reference (at 2.5e-4 s), whose
#: hold errs by O((dt/substeps)^2) and must stay below the finest engine error (RK4: ~3e-9).
#: The nightly scenarios' references choose their substeps themselves, against the bound they
#: serve (``harness.check.reference``). Measured: with 8 the RK4 study floors
#: at 1.4e-7 (the reference's own error); with 64 the reference stays below 3e-9.
CONVERGENCE_REFERENCE_SUBSTEPS = 64

# -- convergence orders -----------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class OrderRange:
    """The observed order of accuracy a convergence study must show, and why.

    Parameters
    ----------
    low, high : float
        The accepted range of the least-squares order [-].
    reason : str
    """

    low: float
    high: float
    reason: str

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


#: What the convergence study (convergence-10: a C2 input of 10 um, ladder 4e-3 .. 2.5e-4 s)
#: must observe. Measured: MuJoCo Euler 1.01, implicitfast 1.00, RK4 3.92 (local orders 5.1,
#: 4.0, 3.9, 2.7: the last halving reaches the reference's 3e-9), Exudyn generalized-alpha
#: and trapezoidal 2.00.
EXPECTED_ORDERS = {
    ("mujoco", "euler"): OrderRange(0.9, 1.1, "semi-implicit Euler is first order"),
    ("mujoco", "implicitfast"): OrderRange(0.9, 1.1, "implicit-in-velocity Euler: first order"),
    ("mujoco", "rk4"): OrderRange(3.5, 4.5, "fourth order on a C2 input, with the road "
                                  "prescribed inside RK4's sub-stages by the road actuators"),
    ("exudyn", "generalized-alpha"): OrderRange(1.9, 2.1, "generalized-alpha is second order"),
    ("exudyn", "trapezoidal"): OrderRange(1.9, 2.1, "the trapezoidal rule is second order"),
    ("drake", "rk3-fixed"): OrderRange(2.9, 3.1, "Drake's RK3 at a fixed step is third order "
                                       "(the road exact at its stage times)"),
    ("drake", "rk2"): OrderRange(1.9, 2.1, "Drake's RK2 (Heun) is second order"),
    ("drake", "explicit-euler"): OrderRange(0.9, 1.1, "explicit Euler is first order"),
}
#: The ladder of an engine's convergence study where it is not the default (4e-3 .. 2.5e-4 s).
#: Drake: 2e-3 .. 2.5e-4 s, where all three of its integrators the nightly runs are
#: asymptotic. Measured on convergence-10 from 4e-3 to 2.5e-4 s, local orders: RK3 2.96, 3.00,
#: 3.00, 3.00; RK2 2.02, 2.01, 2.01, 2.00; explicit Euler 1.25, 1.10, 1.05, 1.03. At 4e-3 s
#: (omega_max dt = 0.29) explicit Euler's second-order term is still a fifth of its error,
#: so the default ladder reads 1.10 for a first-order scheme; from 2e-3 s on it reads 1.06.
#: (Before the road joints were reset after every step, RK3 too looked pre-asymptotic at
#: 4e-3 s, local order 7.7: that was the road bodies drifting off the road, not RK3.)
CONVERGENCE_LADDERS = {"drake": (2e-3, 1e-3, 5e-4, 2.5e-4)}

# -- integrator identity (harness.check.dissipation) -------------------------------------------
#: The geometric floor of the scheme check, ``G theta^2`` with theta the peak pitch [1/rad^2]:
#: the engine rotates, the matrices do not. Measured (engine against its declared scheme at
#: h = 0.02 s over the check's cleat scaled to 1e-3 and 1e-2 m, where the geometry dominates):
#: difference / theta^2 = 2.05 and 1.53 (generalized-alpha), 2.04 and 1.12 (trapezoidal); the
#: largest, rounded up. Above the response checks' 0.918: this input is short and the check
#: normalises each coordinate by its own peak.
SCHEME_GEOMETRIC_COEFFICIENT = Tolerance(
    "SCHEME_GEOMETRIC_COEFFICIENT", 2.1,
    "largest measured (engine - declared scheme) / theta^2 on the check's cleat at 1e-3 and "
    "1e-2 m: 2.05 (generalized-alpha), 2.04 (trapezoidal)")
#: The absolute floor of the scheme check [m]: the engine's static equilibrium and Newton
#: residual leave an offset that does not scale with the road, so the peak-normalised
#: difference is this over the cleat height. Measured at 1e-6 and 1e-5 m (where it dominates):
#: difference x height = 2.8e-15 and 3.0e-15 m (generalized-alpha), 2.6e-15 m (trapezoidal).
SCHEME_ABSOLUTE_FLOOR = Tolerance(
    "SCHEME_ABSOLUTE_FLOOR", 3e-15,
    "largest measured (engine - declared scheme) x cleat height at 1e-6 and 1e-5 m [m]")
