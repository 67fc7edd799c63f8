"""The sweep's accuracy maps as a rerun recording (a sink: reads an ``Analysis`` only).

One 2-D view per engine and integrator: each row a point at (log10 omega_max dt, log10 of its
error over its own tolerance) coloured by verdict, the line at 0 (the ratio 1) that every
verdict was judged by, the summary as a text document. Property and
component names hold no '.' or '_', so the viewer's renaming of '.' to '_' cannot merge two.
rerun is imported when a recording is written, not with this module: the sweep's workers and
everything upstream of this sink never load it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from harness.sweep.analysis import VERDICT_COLOURS, AccuracyMap, Analysis, judged

if TYPE_CHECKING:
    import rerun as rr

__all__ = ["APPLICATION_ID", "record_maps"]

APPLICATION_ID = "crosscheck-sweep"
#: Rows without a ratio to draw are this many decades above the largest drawn one (at least
#: above 1), as in the PNGs.
_OFF_SCALE_DECADES = 1.0


def _entity(m: AccuracyMap) -> str:
    return f"/maps/{m.engine}/{m.integrator}"


def _log_map(rec: rr.RecordingStream, m: AccuracyMap) -> None:
    import rerun as rr

    x = np.log10(m.omega_dt)
    ratio, drawable = judged(m)
    top = max(0.0, float(np.log10(ratio[drawable]).max()) if drawable.any() else 0.0)
    y = np.full(len(m.error), top + _OFF_SCALE_DECADES)
    y[drawable] = np.log10(ratio[drawable])
    colours = np.array([VERDICT_COLOURS[v] for v in m.verdict], dtype=np.uint8)
    rec.log(f"{_entity(m)}/rows", rr.Points2D(np.column_stack([x, y]), colors=colours,
                                              radii=0.01),
            rr.AnyValues(task=list(m.task_ids), verdict=list(m.verdict),
                         omegadt=m.omega_dt.astype(float), error=m.error.astype(float),
                         tolerance=m.tolerance.astype(float)),
            static=True)
    if len(x):
        rec.log(f"{_entity(m)}/tolerance",  # log10(error / own tolerance) = 0: pass below
                rr.LineStrips2D([[[float(x.min()), 0.0], [float(x.max()), 0.0]]],
                                colors=[(0, 0, 0)]), static=True)


def record_maps(analysis: Analysis, path: str | Path, summary: str) -> Path:
    """Write the maps and ``summary`` (markdown) to the .rrd file ``path``."""
    import rerun as rr
    import rerun.blueprint as rrb

    path = Path(path)
    views = [rrb.Spatial2DView(origin=_entity(m), name=f"{m.engine} {m.integrator}")
             for m in analysis.maps]
    blueprint = rrb.Blueprint(rrb.Horizontal(rrb.Grid(*views) if views else
                                             rrb.TextDocumentView(origin="/summary"),
                                             rrb.TextDocumentView(origin="/summary")))
    rec = rr.RecordingStream(APPLICATION_ID)
    try:
        rec.save(path, default_blueprint=blueprint)
        rec.send_property("sweep", rr.AnyValues(rows=float(analysis.rows),
                                                failed=float(analysis.failed),
                                                diverged=float(analysis.diverged)))
        for m in analysis.maps:
            _log_map(rec, m)
        rec.log("/summary", rr.TextDocument(summary, media_type=rr.MediaType.MARKDOWN),
                static=True)
        rec.flush()
    finally:
        rec.disconnect()
    return path
