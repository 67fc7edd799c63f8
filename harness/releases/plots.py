"""The version report's pictures: each key metric against release, and a rerun recording.

One PNG per kind of metric (matrices, modes, responses, orders), every metric a line over the
measured releases, flagged changes ringed; the recording holds the same series on a
``release`` sequence timeline (release k is the k-th measured one, in the report's order) and
the report's text, so the numbers can be opened beside the nightly recordings.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["write_plots", "write_recording"]

#: The kinds of key metric, by the prefix of their names, and each plot's file.
KINDS = {"matrices": "versions-matrices.png", "modes": "versions-modes.png",
         "response": "versions-responses.png", "order": "versions-orders.png"}
#: Errors are drawn on a log scale, which cannot show an exact zero: drawn at this floor [-].
LOG_FLOOR = 1e-17


def write_plots(report, out: Path) -> list[str]:
    """One PNG per kind of metric that the report has; the names written."""
    measured = [r for r in report.runs if r.outcome.measured]
    if not measured:
        return []
    flagged = {(c.metric, c.after_release) for c in report.flags}
    written = []
    for kind, name in KINDS.items():
        metrics = [m for m in report.metrics if m.split("/", 1)[0] == kind]
        if not metrics:
            continue
        fig, ax = plt.subplots(figsize=(8, 4.5))
        x = range(len(measured))
        for metric in metrics:
            y = [r.metrics.get(metric) for r in measured]
            y = [float("nan") if v is None else (v if kind == "order" else max(v, LOG_FLOOR))
                 for v in y]
            line, = ax.plot(x, y, marker="o", label=metric)
            for i, r in enumerate(measured):
                if (metric, r.release) in flagged:
                    ax.plot([i], [y[i]], "o", ms=14, mfc="none", mec="red", mew=2)
        ax.set_xticks(list(x), [r.release for r in measured])
        ax.set_xlabel(f"{report.engine} release")
        ax.set_ylabel("observed order [-]" if kind == "order" else "error [-] (relative)")
        if kind != "order":
            ax.set_yscale("log")
        ax.set_title(f"{kind}: key metrics by release (red ring: flagged change)")
        ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.savefig(out / name, dpi=90, bbox_inches="tight")
        plt.close(fig)
        written.append(name)
    return written


def write_recording(report, path: Path, text: str) -> str:
    """``versions.rrd``: every key metric on the ``release`` timeline, and the report."""
    import rerun as rr

    measured = [r for r in report.runs if r.outcome.measured]
    rec = rr.RecordingStream("crosscheck-versions")
    rec.save(path)
    try:
        rec.send_recording_name(f"crosscheck versions {report.engine}")
        rec.log("report", rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)
        for k, run in enumerate(measured):
            rec.set_time("release", sequence=k)
            rec.log("releases", rr.TextLog(f"{report.engine} {run.release}: "
                                           f"{run.outcome.value}"))
            for metric, value in run.metrics.items():
                if value is not None:
                    rec.log(f"metrics/{metric}", rr.Scalars(float(value)))
        rec.flush()
    finally:
        rec.disconnect()
    return path.name
