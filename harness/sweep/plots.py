"""PNG accuracy maps of a sweep (matplotlib, no display): each row's error over its own
tolerance against omega_max dt, one line at 1 (``harness.sweep.analysis.judged``)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from harness.sweep.analysis import (  # noqa: E402
    VERDICT_COLOURS,
    AccuracyMap,
    Analysis,
    judged,
)

__all__ = ["write_maps"]
#: Rows without a ratio to draw (diverged, or no bound) are crosses on a line this factor above
#: the largest drawn ratio (at least 10), so that the others keep the scale.
_OFF_SCALE = 10.0


def _map(m: AccuracyMap, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ratio, drawable = judged(m)
    top = _OFF_SCALE * max(1.0, float(ratio[drawable].max()) if drawable.any() else 1.0)
    for verdict, colour in VERDICT_COLOURS.items():
        sel = np.array([v == verdict for v in m.verdict], dtype=bool)
        ok, off = sel & drawable, sel & ~drawable
        rgb = np.array(colour) / 255
        if ok.any():
            ax.scatter(m.omega_dt[ok], ratio[ok], s=12, color=rgb,
                       label=f"{verdict} ({int(sel.sum())})")
        if off.any():
            ax.scatter(m.omega_dt[off], np.full(int(off.sum()), top), marker="x", color=rgb,
                       label=f"{verdict}, diverged or unbounded ({int(off.sum())})")
    ax.axhline(1.0, color="k", ls="--", lw=1, label="its own tolerance (pass below)")
    if m.stability.diverged:
        ax.axvline(m.stability.diverged_min, color="grey", lw=0.8, ls=":",
                   label=f"first divergence {m.stability.diverged_min:.3g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("omega_max dt [-]")
    ax.set_ylabel("response error / its tolerance [-]")
    ax.set_title(f"{m.engine} {m.integrator}: {len(m.verdict)} rows")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_maps(analysis: Analysis, out: Path) -> dict[tuple[str, str], str]:
    """One PNG per engine and integrator in ``out``; their file names by (engine, integrator)."""
    names = {}
    for m in analysis.maps:
        name = f"map-{m.engine}-{m.integrator}.png"
        _map(m, out / name)
        names[(m.engine, m.integrator)] = name
    return names
