"""PNG accuracy maps of a sweep (matplotlib, no display): error against omega_max dt."""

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
    tolerance_curve,
)
from harness.sweep.compute import DIVERGENCE_ERROR  # noqa: E402

__all__ = ["write_maps"]
#: Diverged rows (non-finite, or an error above DIVERGENCE_ERROR) are drawn as crosses on a
#: line this factor above DIVERGENCE_ERROR, so that the stable rows keep the scale.
_OFF_SCALE = 10.0


def _map(m: AccuracyMap, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    finite = np.isfinite(m.error) & (m.error > 0) & (m.error <= DIVERGENCE_ERROR)
    top = DIVERGENCE_ERROR * _OFF_SCALE
    for verdict, colour in VERDICT_COLOURS.items():
        sel = np.array([v == verdict for v in m.verdict])
        ok, off = sel & finite, sel & ~finite
        rgb = np.array(colour) / 255
        if ok.any():
            ax.scatter(m.omega_dt[ok], m.error[ok], s=12, color=rgb,
                       label=f"{verdict} ({int(sel.sum())})")
        if off.any():
            ax.scatter(m.omega_dt[off], np.full(int(off.sum()), top), marker="x", color=rgb,
                       label=f"{verdict}, diverged ({int(off.sum())})")
    x = np.geomspace(m.omega_dt.min(), m.omega_dt.max(), 60) if len(m.omega_dt) else []
    tol = tolerance_curve(m.engine, m.integrator, np.asarray(x))
    if len(x) and np.isfinite(tol).all():
        ax.plot(x, tol, "k--", lw=1, label="tolerance")
    if m.stability.diverged:
        ax.axvline(m.stability.diverged_min, color="grey", lw=0.8, ls=":",
                   label=f"first divergence {m.stability.diverged_min:.3g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("omega_max dt [-]")
    ax.set_ylabel("peak-normalised response error [-]")
    ax.axhline(DIVERGENCE_ERROR, color="grey", lw=0.5)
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
