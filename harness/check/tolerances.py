"""Every tolerance of the cross-check, each a named constant with its reason and derivation.

A tolerance is a ``Tolerance``: a name (as reports and test failures print it), a value and one
line saying where the error it bounds comes from. The fixed ones (matrices, exact derivations,
modes, observed orders) are constants here; the time-response bound depends on the integrator,
the step and the input and is made by ``response_tolerance``. The exact reference's own input
sampling (``*_REFERENCE_SUBSTEPS``) lives here too, since it is part of every response's error
budget.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = [
    "CONVERGENCE_REFERENCE_SUBSTEPS",
    "EXACT_TOLERANCE",
    "EXPECTED_ORDERS",
    "GEOMETRIC_NONLINEARITY_FLOOR",
    "INTEGRATOR_ORDER",
    "MATRIX_TOLERANCE",
    "MODAL_TOLERANCES",
    "SCENARIO_REFERENCE_SUBSTEPS",
    "STEP_ERROR_COEFFICIENT",
    "OrderRange",
    "Tolerance",
    "response_tolerance",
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
#: Input samples per output step of the exact reference each nightly scenario is judged
#: against (``harness.analysis.linear.exact_response``): its first-order hold errs by about
#: (dt/substeps)^2 u''/8 between samples. At the scenarios' dt = 1e-3 s, 8 substeps keep that
#: far below every engine's own error at the same step (the engines step at dt, the hold at
#: dt/8); a finer hold costs time per scenario and changes no verdict.
SCENARIO_REFERENCE_SUBSTEPS = 8
#: The same for the convergence study, whose reference sits at the finest rung (2.5e-4 s) and
#: must stay below the finest engine error (RK4: ~3e-8). Measured: with 8 the RK4 study floors
#: at 1.4e-7 (the reference's own error); with 64 the reference stays below 3e-9.
CONVERGENCE_REFERENCE_SUBSTEPS = 64

# -- time responses ---------------------------------------------------------------------------
#: The order of the leading error term each engine's integrator shows on our inputs, as
#: measured by the convergence study: MuJoCo's Euler (semi-implicit) and implicit(fast) are
#: first order; RK4 with the road prescribed inside its sub-stages is capped near second order
#: when u'' or u' jump (bumps); Exudyn's generalized-alpha and trapezoidal rule are second order.
INTEGRATOR_ORDER = {
    ("mujoco", "euler"): 1,
    ("mujoco", "implicit"): 1,
    ("mujoco", "implicitfast"): 1,
    ("mujoco", "rk4"): 2,
    ("exudyn", "generalized-alpha"): 2,
    ("exudyn", "trapezoidal"): 2,
}
#: Coefficient C of the bound C (omega_max dt)^p: one-step methods of order p make a
#: peak-normalised error of about (omega dt)^p per period at the highest excited frequency;
#: damping keeps it from accumulating. Measured at dt = 1e-3: at most 0.26 of the bound
#: (MuJoCo Euler on cleat-10), 0.30 (Exudyn generalized-alpha, cleat-10).
STEP_ERROR_COEFFICIENT = 1.0
#: The engines are geometric (pitch by rotation, tendons between moving sites), the reference
#: linear: their difference grows with amplitude, measured 7.5e-5 peak-normalised at a 50 mm
#: bump and 8.5e-7 at 5 mm. 2e-4 covers the shipped scenarios (road amplitudes <= 70 mm).
GEOMETRIC_NONLINEARITY_FLOOR = 2e-4


def response_tolerance(source: str, integrator: str, dt: float, smoothness,
                       omega_max: float = 2 * np.pi * 11.7) -> Tolerance:
    """The bound on an engine's peak-normalised error against the exact linear response.

    Parameters
    ----------
    source, integrator : str
    dt : float
        The engine's step [s].
    smoothness : harness.inputs.profiles.Smoothness
        Of the road input (only recorded: the orders above are those measured on the roughest
        shipped inputs).
    omega_max : float
        Highest undamped natural frequency of the vehicle [rad/s] (default: the half_car's
        wheel hop).
    """
    order = INTEGRATOR_ORDER.get((source, integrator))
    if order is None:
        return Tolerance(f"RESPONSE_{source}_{integrator}", float("nan"),
                         "no measured order for this integrator", integrator, dt)
    value = STEP_ERROR_COEFFICIENT * (omega_max * dt) ** order + GEOMETRIC_NONLINEARITY_FLOOR
    reason = (f"order-{order} integrator: {STEP_ERROR_COEFFICIENT:g} (omega_max dt)^{order} "
              f"with omega_max = {omega_max:.1f} rad/s, plus the geometric-nonlinearity floor "
              f"{GEOMETRIC_NONLINEARITY_FLOOR:g}; input {getattr(smoothness, 'name', smoothness)}")
    return Tolerance(f"RESPONSE_{source.upper()}_{integrator.upper().replace('-', '_')}",
                     value, reason, integrator, dt)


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
}
