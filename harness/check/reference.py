"""The exact linear reference a response is judged against, accurate enough to judge it.

``exact_response`` is exact for an input linear between its samples (first-order hold); the
hold errs by O(h^2) for a sampling step h = dt / substeps. Rather than one fixed number of
substeps (too few for a 10 um C2 bump judged at RK4's 3e-7, needlessly many for a random road
whose thousands of cosines make every extra sample expensive), the reference doubles its
substeps until the a-posteriori estimate of its own error is below the bound it must serve:
with an O(h^2) error, ``|r(h) - r(2h)| / 3`` estimates the error of ``r(h)`` (Richardson).
"""

from __future__ import annotations

import dataclasses

from harness.analysis.linear import exact_response
from harness.analysis.response import Response
from harness.check.compare import compare_responses
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation

__all__ = ["FIRST_SUBSTEPS", "MAX_SUBSTEPS", "REFERENCE_MARGIN", "Reference", "reference"]

#: Substeps of the first (coarsest) reference: enough for every shipped input at a tolerance of
#: 1e-5 (measured hold errors at dt = 1e-3 s: 1.2e-6 .. 9.5e-6 on C2 and C1 roads, 5e-5 on
#: the C0 bump).
FIRST_SUBSTEPS = 8
#: The most substeps ever used (at dt = 1e-3 s: a 7.8 us sampling step). Reached only by the
#: 10 um convergence bump at RK4's bound; a random road stops at 16.
MAX_SUBSTEPS = 128
#: The reference's own error must stay below the tightest bound it serves divided by this, so
#: that an engine's measured error is the engine's and not the reference's.
REFERENCE_MARGIN = 10.0
#: Richardson's factor for an O(h^2) error halving h: e(h) = |r(h) - r(2h)| / (2^2 - 1).
_RICHARDSON = 3.0


@dataclasses.dataclass(frozen=True)
class Reference:
    """The exact response and how accurate it is.

    Parameters
    ----------
    response : Response
        Source ``"linear"``, on the grid ``t = k dt``.
    substeps : int
        Input samples per output step it used.
    error_estimate : float
        Estimated peak-normalised error of ``response`` [-] (Richardson, see the module).
    target : float
        The error it had to reach [-] (inf when any accuracy would do).
    """

    response: Response
    substeps: int
    error_estimate: float
    target: float

    @property
    def converged(self) -> bool:
        return bool(self.error_estimate <= self.target)

    def to_json(self) -> dict:
        return {"substeps": self.substeps, "error_estimate": self.error_estimate,
                "target": self.target, "converged": self.converged}


def reference(matrices: Matrices, excitation: Excitation, *, t_end: float, dt: float,
              target: float, coarse: Response | None = None) -> Reference:
    """The exact response, its substeps doubled until its estimated error is below ``target``.

    Parameters
    ----------
    matrices : Matrices
        The assembler's matrices.
    excitation : Excitation
    t_end, dt : float
        Duration and output step [s].
    target : float
        The peak-normalised error the reference must reach [-] (``REFERENCE_MARGIN`` below the
        tightest tolerance it serves).
    coarse : Response, optional
        The response at ``FIRST_SUBSTEPS`` if the caller already has it.
    """
    if coarse is None:
        coarse = exact_response(matrices, excitation, t_end=t_end, dt=dt,
                                substeps=FIRST_SUBSTEPS)
    substeps = FIRST_SUBSTEPS
    while True:
        substeps *= 2
        fine = exact_response(matrices, excitation, t_end=t_end, dt=dt, substeps=substeps)
        estimate = compare_responses("reference", coarse, fine, None).worst / _RICHARDSON
        if estimate <= target or substeps >= MAX_SUBSTEPS:
            return Reference(fine, substeps, float(estimate), float(target))
        coarse = fine
