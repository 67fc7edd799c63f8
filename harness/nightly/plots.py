"""PNG plots of a run (matplotlib, no display): overlays, errors, convergence, eigenvalues."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from harness.nightly.metrics import key_metrics  # noqa: E402
from harness.nightly.pipeline import RunResult, ScenarioResult  # noqa: E402

__all__ = ["write_plots"]


def _save(fig, out: Path, name: str) -> str:
    fig.tight_layout()
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    return name


def _scenario(s: ScenarioResult, out: Path) -> str:
    ref = s.responses["linear"]
    n = len(ref.coordinates)
    fig, axes = plt.subplots(n, 2, figsize=(11, 2.0 * n), sharex=True, squeeze=False)
    for j, name in enumerate(ref.coordinates):
        ax, ax_err = axes[j]
        for k, (source, resp) in enumerate(s.responses.items()):
            colour = f"C{k}"  # one colour per source in both columns
            ax.plot(resp.t, resp.q[:, j], lw=1.0 if source == "linear" else 0.8,
                    ls="-" if source == "linear" else "--", label=source, color=colour)
            if source != "linear":
                ax_err.plot(ref.t, np.interp(ref.t, resp.t, resp.q[:, j]) - ref.q[:, j],
                            lw=0.8, label=source, color=colour)
        ax.set_ylabel(name)
        ax_err.set_ylabel(f"{name} - linear")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title(f"{s.name}: response")
    axes[0, 1].set_title("error against the exact linear response")
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    return _save(fig, out, f"scenario-{s.name}.png")


def _convergence(result: RunResult, out: Path) -> str:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for c in result.convergence:
        ax.loglog(c.dts, c.errors, "o-", label=f"{c.source} {c.integrator} (p={c.order:.2f})")
    ax.set_xlabel("dt [s]")
    ax.set_ylabel("max peak-normalised error")
    ax.set_title("convergence on the smooth scenario")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, out, "convergence.png")


def _eigenvalues(result: RunResult, out: Path) -> str:
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for k, (source, table) in enumerate(result.modal.items()):
        lam = np.array([m.eigenvalue for m in table.modes])
        ax.plot(lam.real, lam.imag, "ox+*sd"[k % 6], mfc="none", label=source)
    ax.set_xlabel("Re lambda [1/s]")
    ax.set_ylabel("Im lambda [1/s]")
    ax.set_title("eigenvalues of each source")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, out, "eigenvalues.png")


def _history(result: RunResult, previous: list[dict], out: Path) -> str:
    runs = previous + [{"run_id": result.run_id, "metrics": key_metrics(result)}]
    names = sorted({k for r in runs for k in r["metrics"] if not k.startswith("order/")})
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name in names:
        ys = [r["metrics"].get(name) for r in runs]
        ys = [y if isinstance(y, float) and y > 0 else np.nan for y in ys]
        ax.semilogy(range(len(runs)), ys, ".-", lw=0.8, label=name)
    ax.set_xlabel("run (oldest first)")
    ax.set_ylabel("worst error")
    ax.set_title("key errors over runs")
    ax.legend(fontsize=5, ncol=2)
    return _save(fig, out, "history.png")


def write_plots(result: RunResult, out: Path, previous: list[dict]) -> list[str]:
    """Write every plot into ``out``; return the file names."""
    made = [_scenario(s, out) for s in result.scenarios]
    if result.convergence:
        made.append(_convergence(result, out))
    made.append(_eigenvalues(result, out))
    made.append(_history(result, previous, out))
    return made
