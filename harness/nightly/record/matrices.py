"""The matrices of a recording: one tensor per matrix with every source stacked, and their text.

Every entity and every view costs a few kB of a recording whatever it holds (its schema, and a
row of the file's chunk index), far more than a 4 x 4 matrix. So each matrix is one tensor of
shape ``(source, row, column)`` with the sources stacked on its first dimension (a slider in
the view), and the values of every source are one markdown text, matrix by matrix: one
heatmap view per matrix, not one per matrix and source. The same for the errors of the matrix
comparisons, stacked over the engines compared; as they share one scale, an engine's five error
maps are one block ``[M | K | S | G | H]``, one view.

==============================================  ================================================
entity                                          content
==============================================  ================================================
``/matrices/{M,K,S,G,H}``                       the matrix of every source, shape
                                                ``(source, row, column)``, range +-max|A| [SI]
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
           "log_matrices", "values_markdown"]

#: Error heatmaps show log10 of the relative error; an exact entry (0) is drawn at
#: this floor, just below float64's relative resolution (2.2e-16).
ERROR_LOG_FLOOR = -16.0
#: Where the matrices and their comparisons' errors are logged.
MATRICES_ROOT = "/matrices"
MATRIX_ERRORS_ROOT = "/matrix_errors"
#: The entity of the error blocks, under ``MATRIX_ERRORS_ROOT``.
ERRORS_ENTITY = "all"


def _stack(entries: Mapping[str, np.ndarray]) -> tuple[list[str], np.ndarray, list[str]]:
    """The sources whose matrix has the first one's shape, stacked: (sources, tensor, left
    out)."""
    shape = next(iter(entries.values())).shape
    kept = [s for s, a in entries.items() if a.shape == shape]
    return kept, np.stack([entries[s] for s in kept]), [s for s in entries if s not in kept]


def _dims(sources: Sequence[str], mats: Matrices, name: str) -> list[str]:
    columns = mats.coordinates if name in "MKS" else mats.inputs
    return [" ".join(sources), " ".join(mats.coordinates), " ".join(columns)]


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
        notes = []
        for name in MATRIX_NAMES:
            kept, stacked, left = _stack({s: v[name] for s, v in values.items()})
            top = float(np.abs(stacked).max()) if stacked.size else 0.0
            _tensor(rec, join(MATRICES_ROOT[1:], name), stacked,
                    _dims(kept, matrices[kept[0]], name),
                    (-top, top) if top > 0 else (-1.0, 1.0), written)
            notes += [f"{name} of `{s}` has another shape: not in the heatmap." for s in left]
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
