"""The matrices of a recording: one tensor of every source's five, and their text.

Every entity and every view costs a few kB of a recording whatever it holds (its schema, a
column of the file's footer, and a row of its chunk index), far more than a 4 x 4 matrix. So a
source's five matrices are one block ``[M | K | S | G | H]``, each matrix divided by its
largest entry over every source (a heatmap shows where the entries are, their signs and how
the sources differ; one colour scale over all five would leave a mass matrix of 1e3 white
beside stiffnesses of 1e5), the blocks of every source stacked on the first dimension (a
slider in the view): one tensor, one view. The values of every source are one markdown text,
matrix by matrix, with each matrix's scale. The same for the errors of the matrix comparisons,
stacked over the engines compared; they share one scale (relative to the reference), so their
blocks are not divided.

==============================================  ================================================
entity                                          content
==============================================  ================================================
``/matrices/all``                               every source's ``[M | K | S | G | H]``, each
                                                matrix over its largest entry, shape
                                                ``(source, row, column)``, range +-1 [-]
``/matrices/values``                            markdown: every source's values, by matrix
``/matrix_errors/all``                          ``log10(|A - A_ref| / max|A_ref|)`` of every
                                                engine, its matrices side by side
                                                (``[M | K | S | G | H]``, one scale), floor
                                                ``ERROR_LOG_FLOOR``
``/matrix_errors/values``                       markdown: those errors, by matrix
==============================================  ================================================

The first dimension is named by the sources in its order (``deformation mujoco ...``), the
others by the coordinates and inputs, so the viewer's slider and hover say what is shown.
A source whose matrix has another shape than the first source's cannot be stacked: its values
text says so and it is left out of that heatmap.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import rerun as rr

from harness.check.compare import MatrixComparison
from harness.equations.matrices import MATRIX_NAMES, Matrices
from harness.nightly.record.signals import join

__all__ = ["ERRORS_ENTITY", "ERROR_LOG_FLOOR", "MATRICES_ROOT", "MATRIX_ERRORS_ROOT",
           "VALUES_ENTITY", "log_matrices", "scales", "values_markdown"]

#: Error heatmaps show log10 of the relative error; an exact entry (0) is drawn at
#: this floor, just below float64's relative resolution (2.2e-16).
ERROR_LOG_FLOOR = -16.0
#: Where the matrices and their comparisons' errors are logged.
MATRICES_ROOT = "/matrices"
MATRIX_ERRORS_ROOT = "/matrix_errors"
#: The entity of the error blocks, under ``MATRIX_ERRORS_ROOT``.
ERRORS_ENTITY = "all"
#: The entity of the value blocks, under ``MATRICES_ROOT`` (``values`` is their text).
VALUES_ENTITY = "all"


def _stack(entries: Mapping[str, np.ndarray]) -> tuple[list[str], np.ndarray, list[str]]:
    """The sources whose matrix has the first one's shape, stacked: (sources, tensor, left
    out)."""
    shape = next(iter(entries.values())).shape
    kept = [s for s, a in entries.items() if a.shape == shape]
    return kept, np.stack([entries[s] for s in kept]), [s for s in entries if s not in kept]


def scales(values: Mapping[str, Mapping[str, np.ndarray]]) -> dict[str, float]:
    """Each matrix's largest finite entry over every source (1 for a matrix of zeros): what
    its block of the heatmap is divided by. A broken engine's NaN or inf is left out of the
    scale (it would blank every other source's block), and shows in the values text."""
    out = {}
    for name in MATRIX_NAMES:
        entries = [np.abs(v[name]) for v in values.values() if name in v]
        top = max((float(a[np.isfinite(a)].max(initial=0.0)) for a in entries), default=0.0)
        out[name] = top if top > 0 else 1.0
    return out


def _table(mats: Matrices, name: str, value: np.ndarray, fmt: str) -> list[str]:
    columns = mats.coordinates if name in "MKS" else mats.inputs
    rows = ["| | " + " | ".join(columns) + " |", "|---|" + "---|" * len(columns)]
    rows += [f"| {row} | " + " | ".join(f"{v + 0.0:{fmt}}" for v in value[i]) + " |"
             for i, row in enumerate(mats.coordinates)]
    return rows


def values_markdown(title: str, shapes: Mapping[str, Matrices],
                    values: Mapping[str, Mapping[str, np.ndarray]], fmt: str = ".4g") -> str:
    """Markdown of every source's matrices under ``title``, matrix by matrix.

    ``values`` maps a source to its matrices by name (``M``...), ``shapes`` a source to the
    ``Matrices`` whose coordinates and inputs name the rows and columns.
    """
    parts = [f"# {title}", ""]
    for name in MATRIX_NAMES:
        sources = [s for s in values if name in values[s]]
        if not sources:
            continue
        parts += [f"## {name}", ""]
        for source in sources:
            parts += [f"**{name}** of `{source}`", "",
                      *_table(shapes[source], name, values[source][name], fmt), ""]
    return "\n".join(parts) + "\n"


def _tensor(rec, entity: str, value: np.ndarray, dims: list[str],
            value_range: tuple[float, float], written: set[str]) -> None:
    rec.log(entity, rr.Tensor(value, dim_names=dims, value_range=value_range), static=True)
    written.add(entity)


def _text(rec, entity: str, text: str, written: set[str]) -> None:
    rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)
    written.add(entity)


def log_matrices(rec: rr.RecordingStream, matrices: Mapping[str, Matrices],
                 checks: Sequence[MatrixComparison], written: set[str]) -> None:
    """Every source's matrices (stacked signed heatmaps and values), and the ``checks``'
    error maps (stacked log10 heatmaps and values); the entities written into ``written``."""
    if matrices:
        values = {s: {n: m.matrix(n) for n in MATRIX_NAMES} for s, m in matrices.items()}
        scale = scales(values)
        blocks = {s: _block(matrices[s], {n: v[n] / scale[n] for n in MATRIX_NAMES})
                  for s, v in values.items()}
        kept, stacked, left = _stack({s: b for s, (b, _) in blocks.items()})
        rows, columns = blocks[kept[0]][1]
        _tensor(rec, join(MATRICES_ROOT[1:], VALUES_ENTITY), stacked,
                [" ".join(kept), rows, columns], (-1.0, 1.0), written)
        notes = [f"`{s}`'s matrices have other shapes: not in the heatmap." for s in left]
        notes.insert(0, "The heatmap shows each matrix over its largest entry over every "
                     "source: " + ", ".join(f"{n} {scale[n]:.4g}" for n in MATRIX_NAMES) + ".\n")
        text = values_markdown("Matrices of every source [SI]", matrices, values)
        _text(rec, join(MATRICES_ROOT[1:], "values"), text + "\n".join(notes), written)
    checks = [c for c in checks if c.source in matrices and c.error_maps]
    if not checks:
        return
    errors = {c.source: dict(c.error_maps) for c in checks}
    blocks = {s: _block(matrices[s], e) for s, e in errors.items()}
    kept, stacked, left = _stack({s: b for s, (b, _) in blocks.items()})
    with np.errstate(divide="ignore"):
        shown = np.maximum(np.log10(stacked), ERROR_LOG_FLOOR)
    rows, columns = blocks[kept[0]][1]
    _tensor(rec, join(MATRIX_ERRORS_ROOT[1:], ERRORS_ENTITY), shown,
            [" ".join(kept), rows, columns], (ERROR_LOG_FLOOR, 0.0), written)
    notes = [f"`{s}`'s matrices have other shapes: not in the heatmap." for s in left]
    reference = checks[0].reference
    text = values_markdown(f"|A - A_{reference}| / max|A_{reference}| of every engine [-]",
                           matrices, errors, ".1e")
    _text(rec, join(MATRIX_ERRORS_ROOT[1:], "values"), text + "\n".join(notes), written)


def _block(mats: Matrices, maps: Mapping[str, np.ndarray]) -> tuple[np.ndarray, tuple[str, str]]:
    """One engine's error maps side by side, ``[M | K | S | G | H]`` (those it has), and the
    names of the block's rows and columns."""
    names = [n for n in MATRIX_NAMES if n in maps]
    columns = " | ".join(f"{n}: " + " ".join(mats.coordinates if n in "MKS" else mats.inputs)
                         for n in names)
    return np.hstack([maps[n] for n in names]), (" ".join(mats.coordinates), columns)
