"""The markdown of a recording's Report view, read from the comparison results.

Nothing here computes a metric: verdicts come as the run's shared verdict rows
(``harness.nightly.verdicts``, the rows summary.md shows), errors and tolerances from the
comparisons, modes from the ``ModalTable`` s.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from harness.analysis.linear import ModalTable
from harness.check.compare import MatrixComparison
from harness.equations.matrices import MATRIX_NAMES
from harness.nightly.verdicts import markdown as verdict_markdown
from harness.nightly.verdicts import matrix_row, number_text

__all__ = ["report_markdown"]


def report_markdown(*, scenario: str, report_text: str,
                    matrix_checks: Sequence[MatrixComparison],
                    modal: Mapping[str, ModalTable], scale: float) -> str:
    """The Report view: the caller's text (the scenario's verdicts), then the matrix checks
    (shared verdict rows and the error of each matrix) and the modes."""
    parts = [report_text.rstrip(), "", f"## Recording of `{scenario}`", "",
             f"3D views: x to the front, vertical motion exaggerated **x{scale:g}**, drawing "
             "heights nominal. Errors are `engine - reference` on the reference's grid, in the "
             "unit each view names; click `+tolerance` / `-tolerance` in a legend to show the "
             "engine's bound (tolerance x the reference's peak).", ""]
    parts += _matrix_table(matrix_checks)
    parts += _modal_table(modal)
    return "\n".join(parts) + "\n"


def _matrix_table(checks: Sequence[MatrixComparison]) -> list[str]:
    if not checks:
        return []
    rows = [f"### Matrices against `{checks[0].reference}`", "",
            *verdict_markdown([matrix_row(c) for c in checks]), "",
            "max|A - A_ref| / max|A_ref| of each matrix:", "",
            "| source | " + " | ".join(MATRIX_NAMES) + " |",
            "|---|" + "---|" * len(MATRIX_NAMES)]
    for c in checks:
        rows.append(f"| {c.source} | " + " | ".join(
            number_text(c.errors[n]) if n in c.errors else "n/a" for n in MATRIX_NAMES) + " |")
    return [*rows, ""]


def _modal_table(modal: Mapping[str, ModalTable]) -> list[str]:
    if not modal:
        return []
    sources = list(modal)
    rows = ["### Modes of the damped system: |lambda|/2pi [Hz] / damping ratio [-]", "",
            "| mode | dominant coordinate | " + " | ".join(sources) + " |",
            "|---|---|" + "---|" * len(sources)]
    first = modal[sources[0]]
    count = max(len(t.modes) for t in modal.values())
    for k in range(count):
        dominant = ""
        if k < len(first.modes):
            dominant = first.coordinates[int(np.argmax(np.abs(first.modes[k].shape)))]
        cells = [f"{modal[s].modes[k].frequency_hz:.3f} / {modal[s].modes[k].damping_ratio:.3f}"
                 if k < len(modal[s].modes) else "-" for s in sources]
        rows.append(f"| {k + 1} | {dominant} | " + " | ".join(cells) + " |")
    return [*rows, "", "|lambda|/2pi is the modulus of the damped eigenvalue; the damped "
            "frequency Im(lambda)/2pi and the undamped frequencies of S v = w^2 M v differ "
            "from it where the damping couples the modes.", ""]
