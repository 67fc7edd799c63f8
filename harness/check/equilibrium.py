"""Each engine's static equilibrium against the exact reference's, for a vehicle whose free
lengths are given.

Such a vehicle settles away from its described pose; the exact reference solves where
(``harness.nonlinear.statics``) and every engine finds its own with its own machinery
(``Matrices.pose``: MuJoCo's Newton on ``mj_inverse``, Exudyn's ``SolveStatic``, Drake's Newton
on its inverse dynamics). The check compares the two poses coordinate by coordinate, in metres
and radians; it is a row of the nightly's matrices checks (source ``"<engine> equilibrium"``,
error ``"q0"``), since an engine's matrices are taken at its own equilibrium and mean nothing
at another.
"""

from __future__ import annotations

import numpy as np

from harness.check.compare import MatrixComparison, Verdict
from harness.check.tolerances import Tolerance
from harness.equations.matrices import Matrices

__all__ = ["EQUILIBRIUM_TOLERANCE", "compare_equilibrium"]

#: The largest difference of an engine's equilibrium from the reference's [m, rad], absolute.
EQUILIBRIUM_TOLERANCE = Tolerance(
    "EQUILIBRIUM_ATOL", 1e-9,
    "every solver stops at 1e-11 of the weight W (the reference at 1e-12), which leaves the "
    "pose within 1e-11 W / lambda_min(S): 3e-12 m on the half car (W 6.4 kN, lambda_min "
    "2e4 N/m; measured 3e-16); 1e-9 keeps 300x for softer vehicles, while 1 mm off one free "
    "length moves the pose by its share of the compliance, 1e-4 m and more")


def compare_equilibrium(candidate: Matrices, reference: Matrices,
                        tolerance: Tolerance = EQUILIBRIUM_TOLERANCE) -> MatrixComparison:
    """``max |q0_engine - q0_reference|`` [m, rad] over the coordinates, as a matrices check.

    Parameters
    ----------
    candidate : Matrices
        An engine's, with its ``pose``.
    reference : Matrices
        The exact linearisation's (``linearise``), with the reference's ``pose``.
    """
    source = f"{candidate.source} equilibrium"
    if candidate.pose is None or reference.pose is None:
        return MatrixComparison(source, reference.source, {}, tolerance, Verdict.ERROR,
                                "no equilibrium to compare (pose not given)")
    if candidate.coordinates != reference.coordinates:
        return MatrixComparison(source, reference.source, {}, tolerance, Verdict.ERROR,
                                "coordinates differ")
    gap = np.abs(candidate.pose - reference.pose)
    worst = float(np.max(gap, initial=0.0))
    finite = bool(np.all(np.isfinite(gap)))
    verdict = (Verdict.PASS if finite and worst <= tolerance.value
               else Verdict.FAIL if finite else Verdict.ERROR)
    worst_at = reference.coordinates[int(np.argmax(gap))] if gap.size and finite else ""
    message = "" if verdict is Verdict.PASS else (
        f"{worst_at}: {candidate.pose[reference.coordinates.index(worst_at)]:.9g} against "
        f"{reference.pose[reference.coordinates.index(worst_at)]:.9g}" if finite
        else "non-finite equilibrium")
    return MatrixComparison(source, reference.source, {"q0": worst}, tolerance, verdict,
                            message)
