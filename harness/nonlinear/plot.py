"""The validity ladder's picture: the linear model's error against the road's amplitude."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from harness.nonlinear.validity import LEVELS, Validity  # noqa: E402

__all__ = ["validity_plot"]

#: An exact zero cannot be drawn on a log scale: drawn at this floor [-].
LOG_FLOOR = 1e-17


def validity_plot(result: Validity, path: str | Path) -> Path:
    """One PNG: each ladder's error against its amplitude, the levels as lines, and the
    floors below which an error is the references' own (their error bars)."""
    fig, ax = plt.subplots(figsize=(8, 5))
    for ladder in result.ladders:
        x = [r.amplitude * 1e3 for r in ladder.rungs]
        line, = ax.loglog(x, [max(r.error, LOG_FLOOR) for r in ladder.rungs], "o-",
                          label=f"{ladder.road.value}: {ladder.description}")
        floor = [max(r.linear_error, r.error_bar, LOG_FLOOR) for r in ladder.rungs]
        ax.loglog(x, floor, ":", color=line.get_color(),
                  label=f"{ladder.road.value}: the references' own error")
    for level in LEVELS:
        ax.axhline(level, color="k", linestyle="--", linewidth=0.8)
        ax.annotate(f"{level:.0%}", (ax.get_xlim()[0], level), va="bottom")
    ax.set_xlabel("road amplitude [mm] (bump height, random road RMS)")
    ax.set_ylabel("linear response error / peak of the exact response [-]")
    ax.set_title(f"{result.vehicle}: the linear equations against the exact nonlinear motion")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    out = Path(path)
    fig.savefig(out, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return out
