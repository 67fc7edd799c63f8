"""PNG plots of a run (matplotlib, no display): responses and errors, convergence, eigenvalues,
history.

A sink: the errors drawn are the comparisons' own (``ResponseComparison.error``), tolerances
and expected orders are the checks', history metrics the report's. Every axis names its
quantity and unit; legends sit outside the data. Figures use matplotlib's constrained layout
at ``DPI`` (constrained layout at most; the scenario figures have fixed margins: any
layout engine costs them more than their drawing).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator, NullFormatter  # noqa: E402

from harness.check.error_model import SAFETY_FACTOR  # noqa: E402
from harness.nightly.metrics import key_metrics  # noqa: E402
from harness.nightly.pipeline import RunResult, ScenarioResult  # noqa: E402
from harness.nightly.units import display_unit  # noqa: E402
from harness.nightly.workers import Lost, Workers  # noqa: E402

__all__ = ["DPI", "Plot", "Plots", "frequency_errors", "write_plots"]

#: Resolution of the PNGs [dots per inch]: 80 keeps 7-point labels legible at the sizes below.
DPI = 80
#: Zero and negative history values are drawn at this floor (a log axis has no zero).
HISTORY_FLOOR = 1e-17
_REFERENCE = "linear"
_COLOURS = {"linear": "0.45", "mujoco": "tab:orange", "exudyn": "tab:blue", "drake": "tab:green"}


def _colour(source: str, k: int) -> str:
    return _COLOURS.get(source, f"C{(k + 3) % 10}")


def _scaled(unit: str, peak: float) -> tuple[float, str]:
    shown = display_unit(unit, peak)
    return shown.factor, shown.label


def _margins(fig, height: float, *, left: float, top: float, right: float = 0.15,
             bottom: float = 0.5, width: float = 11.0) -> None:
    """Fixed margins [in]: a layout engine costs more than the drawing itself here."""
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, hspace=0.28, wspace=0.16)


def _write_png(fig, out: Path, name: str) -> str:
    """Write ``out/name`` under a temporary name and rename it: an interrupt or a full disk
    never leaves a partial PNG under the real name."""
    partial = out / f".{name}.partial"
    try:
        fig.savefig(partial, dpi=DPI, format="png")
        os.replace(partial, out / name)
    finally:
        partial.unlink(missing_ok=True)
    return name


def _save(fig, out: Path, name: str) -> str:
    try:
        return _write_png(fig, out, name)
    finally:
        plt.close(fig)


def _scenarios(result: RunResult, out: Path) -> list[str]:
    """One figure per scenario, drawn into one reused figure per coordinate count: building
    the axes and their ticks costs as much as drawing them."""
    figures: dict[int, tuple] = {}
    made = []
    try:
        for s in result.scenarios:
            n = len(s.responses[_REFERENCE].coordinates)
            if n not in figures:
                height = 1.8 * n + 1.2
                fig, axes = plt.subplots(n, 2, figsize=(11, height), sharex=True,
                                         squeeze=False)
                _margins(fig, height, left=0.75, top=1.0)
                for ax in axes[:-1].flat:  # no x label above the bottom row: placing one
                    ax.xaxis.set_label_coords(0.5, 0.0)  # would measure every shared axis
                figures[n] = (fig, axes, height)
            fig, axes, height = figures[n]
            for ax in axes.flat:
                for artist in [*ax.lines, *ax.texts]:
                    artist.remove()
                ax.set_axis_on()
            for legend in list(fig.legends):
                legend.remove()
            _scenario(result, s, fig, axes, height)
            for ax in axes.flat:
                ax.relim()
                ax.autoscale_view()
            made.append(_write_png(fig, out, f"scenario-{s.name}.png"))
    finally:
        for fig, _axes, _height in figures.values():
            plt.close(fig)
    return made


def _scenario(result: RunResult, s: ScenarioResult, fig, axes, height: float) -> None:
    ref = s.responses[_REFERENCE]
    coords = {c.name: c for c in result.model.coordinates}
    against = [c for c in s.comparisons if c.reference == _REFERENCE and c.errors.size]
    for j, name in enumerate(ref.coordinates):
        ax, ax_err = axes[j]
        unit = coords[name].unit if name in coords else "m"
        factor, shown = _scaled(unit, max(np.abs(r.q[:, j]).max() for r in s.responses.values()))
        for k, (source, resp) in enumerate(s.responses.items()):
            ref_line = source == _REFERENCE
            ax.plot(resp.t, factor * resp.q[:, j], lw=2.4 if ref_line else 1.0,
                    ls="-" if ref_line else "--", color=_colour(source, k), label=source)
        what = coords[name].description if name in coords else name
        ax.set_ylabel(f"{name} [{shown}]", fontsize=8)
        ax.set_title(f"{name}: {what} [{shown}]", fontsize=7, loc="left", pad=2, y=1.0)
        _errors(ax_err, ref.t, against, j, unit, list(s.responses))
    top = 1 - 0.3 / height
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="upper left", ncol=4, fontsize=7,
               bbox_to_anchor=(0.095, top), title="response", title_fontsize=7, frameon=False)
    handles, labels = axes[0, 1].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper right", ncol=2, fontsize=7, frameon=False,
                   bbox_to_anchor=(0.99, top), title_fontsize=7,
                   title="error against the exact linear response")
    fig.suptitle(f"{s.name}: {s.definition.get('description', '')}", fontsize=9, y=0.999)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")


def _errors(ax, t: np.ndarray, against, j: int, unit: str, order: Sequence[str]) -> None:
    """Each engine's error of coordinate ``j`` and its tolerance (dashed, or noted)."""
    if not against:
        ax.set_axis_off()
        return
    peak = max(float(np.abs(c.errors[:, j]).max()) for c in against)
    factor, shown = _scaled(unit, peak)
    notes = []
    for c in against:
        colour = _colour(c.source, order.index(c.source) if c.source in order else 0)
        ax.plot(t, factor * c.errors[:, j], lw=0.9, color=colour,
                label=f"{c.source} - {c.reference}")
        if c.tolerance is None or not math.isfinite(c.tolerance.value):
            continue
        bound = c.tolerance.value * c.metrics[j].reference_peak
        if bound <= 5 * peak:  # drawn while the error still fills a fifth of the axes
            for sign in (1, -1):
                ax.axhline(sign * factor * bound, color=colour, ls=":", lw=1.0,
                           label=f"{c.source} tolerance" if sign > 0 else None)
        else:
            notes.append(f"{c.source} +-{factor * bound:.3g} ({bound / peak:.0f}x)")
    if notes:
        ax.text(1.0, 1.0, "tolerance off scale: " + ", ".join(notes), transform=ax.transAxes,
                ha="right", va="bottom", fontsize=6, color="0.3")
    name = against[0].metrics[j].signal
    ax.set_ylabel(f"error [{shown}]", fontsize=8)
    ax.set_title(f"error of {name} vs exact linear [{shown}]", fontsize=7, loc="left", pad=2,
                 y=1.0)


def _convergence(result: RunResult, out: Path) -> str:
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    markers = "osD^v<>"
    styles = ["-", "--", "-.", ":"]
    for k, (c, check) in enumerate(zip(result.convergence, result.convergence_checks,
                                       strict=True)):
        colour = f"C{k}"
        dts, errors = np.array(c.dts) * 1e3, np.array(c.errors)
        low, high = check.expected.low, check.expected.high
        ax.loglog(dts, errors, marker=markers[k % len(markers)], ls=styles[k % len(styles)],
                  ms=7 - k, mfc="none", color=colour, lw=1.2,
                  label=f"{c.source} {c.integrator}: p = {c.order:.2f} "
                        f"(expected {low:g}..{high:g}, {check.verdict.value})")
        # the expected orders as a wedge through the finest point
        ratio = dts / dts[-1]
        ax.fill_between(dts, errors[-1] * ratio ** low, errors[-1] * ratio ** high,
                        color=colour, alpha=0.12, lw=0)
    ax.set_xticks(np.array(sorted({dt for c in result.convergence for dt in c.dts})) * 1e3)
    ax.xaxis.set_major_formatter(plt.FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("step dt [ms]")
    ax.set_ylabel("largest peak-normalised coordinate error [-]")
    ax.set_title("convergence on the smooth scenario; shaded: the expected orders", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    fig.legend(loc="outside lower center", ncol=2, fontsize=7)
    return _save(fig, out, "convergence.png")


def _work_precision(result: RunResult, out: Path) -> str:
    """Error against CPU time per engine and integrator: what accuracy a CPU second buys, on
    the smooth scenario and, beside it where the run has it, on the bump."""
    panels = [(result.convergence, "smooth scenario (against the exact linear response)"),
              (result.work_precision, "bump-10 (against the exact nonlinear motion)")]
    panels = [(studies, title) for studies, title in panels if any(s.seconds for s in studies)]
    if not panels:  # no study was timed: no diagram
        return ""
    fig, axes = plt.subplots(1, len(panels), figsize=(7.5 * len(panels) ** 0.5 + 1, 4.8),
                             layout="constrained", squeeze=False)
    markers = "osD^v<>"
    for ax, (studies, title) in zip(axes[0], panels, strict=True):
        for k, c in enumerate(s for s in studies if s.seconds):
            ax.loglog(np.array(c.seconds) * 1e3, c.errors, marker=markers[k % len(markers)],
                      mfc="none", color=f"C{k}", lw=1.2,
                      label=f"{c.source} {c.integrator}" if ax is axes[0][0] else None)
        ax.set_xlabel("CPU time of the simulation [ms] (one BLAS thread)")
        ax.set_ylabel("largest peak-normalised coordinate error [-]")
        ax.set_title(f"work-precision on the {title}", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
    fig.legend(loc="outside lower center", ncol=3, fontsize=7)
    return _save(fig, out, "work-precision.png")


def frequency_errors(checks, path: Path) -> Path:
    """Gain and phase error against frequency of each ``harness.check.frequency`` check, the
    worst coordinate (or output) per line: where an integrator's dispersion shows."""
    fig = _frequency_figure(checks)
    path = Path(path)
    try:
        fig.savefig(path, dpi=DPI)
    finally:
        plt.close(fig)
    return path


def _frequency(result: RunResult, out: Path) -> str:
    return _save(_frequency_figure(result.frequency), out, "frequency.png")


def _frequency_figure(checks):
    fig, (gain, phase) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True,
                                      layout="constrained")
    for k, c in enumerate(checks):
        label = f"{c.source} {c.integrator}, {c.drive}"
        gain.loglog(c.frequency_hz, c.line_gain_error, marker="o",
                    mfc="none", color=f"C{k}", label=label)
        phase.loglog(c.frequency_hz, c.line_phase_error, marker="o",
                     mfc="none", color=f"C{k}")
        # the bound: the fitted line error model (harness.check.frequency_model), the largest
        # coordinate's at each line
        gain.loglog(c.frequency_hz, c.line_gain_bound, ls="--", lw=0.8, color=f"C{k}",
                    label=f"{label}: bound")
        phase.loglog(c.frequency_hz, c.line_phase_bound, ls="--", lw=0.8, color=f"C{k}")
    gain.set_ylabel("|gain error| [-]")
    phase.set_ylabel("|phase error| [rad]")
    phase.set_xlabel("frequency [Hz]")
    for ax in (gain, phase):
        ax.grid(True, which="both", alpha=0.3)
    gain.set_title("each engine's frequency response against the exact transfer; dashed: "
                   f"its bound ({SAFETY_FACTOR:g} x the fitted line error model)", fontsize=9)
    fig.legend(loc="outside lower center", ncol=2, fontsize=7)
    return fig


def _eigenvalues(result: RunResult, out: Path) -> str:
    fig, ax = plt.subplots(figsize=(7, 4.5), layout="constrained")
    for k, (source, table) in enumerate(result.modal.items()):
        lam = np.array([m.eigenvalue for m in table.modes])
        ax.plot(lam.real, lam.imag, "ox+*sd"[k % 6], mfc="none", ms=10 - k, label=source,
                color=f"C{k}")
    ax.set_xlabel("real part of the eigenvalue, -zeta w [1/s]")
    ax.set_ylabel("imaginary part, damped w [rad/s]")
    ax.set_title("eigenvalues of each source (upper half plane)", fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.legend(loc="outside right upper", fontsize=7)
    return _save(fig, out, "eigenvalues.png")


def _history(result: RunResult, previous: Sequence[Mapping], now: Mapping[str, float],
             drifted: Sequence[Mapping], out: Path) -> str:
    runs = [*previous, {"run_id": result.run_id, "metrics": dict(now)}]
    names = sorted({k for r in runs for k in r.get("metrics", {}) if not k.startswith("order/")})
    drift = {d["metric"]: d["factor"] for d in drifted}
    fig, ax = plt.subplots(figsize=(10, 5), layout="constrained")
    colours = plt.get_cmap("tab20").colors
    x = np.arange(len(runs))
    for k, name in enumerate(names):
        ys = np.array([_value(r.get("metrics", {}).get(name)) for r in runs])
        style = dict(color=colours[k % len(colours)], ls=["-", "--", ":"][k // len(colours) % 3])
        if name in drift:
            ax.semilogy(x, ys, "o-", lw=3.0, ms=7, color="black", zorder=5,
                        label=f"DRIFT x{drift[name]:.1f}: {name}")
        else:
            ax.semilogy(x, ys, marker=".", lw=0.9, alpha=0.8, label=name, **style)
    ax.axhline(HISTORY_FLOOR, color="0.5", lw=0.8, ls=":")
    ax.text(0, HISTORY_FLOOR * 2, "exactly 0 (drawn at the floor)", fontsize=6, color="0.4")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlim(-0.3, max(len(runs) - 0.7, 0.3))
    ax.set_xlabel("run number (oldest first; the last is this run)")
    ax.set_ylabel("worst error of each check [-]")
    ax.set_title(f"key errors over {len(runs)} runs; {len(drift)} drifted since the previous",
                 fontsize=9)
    ax.grid(True, which="major", alpha=0.3)
    fig.legend(loc="outside right upper", fontsize=6, ncol=1 + len(names) // 30)
    return _save(fig, out, "history.png")


def _value(y) -> float:
    if isinstance(y, int | float) and math.isfinite(y):
        return max(float(y), HISTORY_FLOOR)
    return np.nan


@dataclasses.dataclass(frozen=True)
class Plot:
    """A unit of the plots for the job's workers: ``draw(*arguments)`` writes PNGs into the
    run's folder and returns their names."""

    name: str
    draw: Callable[..., list[str]]
    arguments: tuple

    @property
    def label(self) -> str:
        return f"plots {self.name}"

    def run(self) -> list[str]:
        return self.draw(*self.arguments)


@dataclasses.dataclass(frozen=True)
class Plots:
    """The PNGs written, in a fixed order, and the units whose worker died (``Lost``)."""

    files: tuple[str, ...]
    lost: tuple[Lost, ...] = ()


def _listed(draw: Callable[..., str]) -> Callable[..., list[str]]:
    return functools.partial(_one, draw)


def _one(draw: Callable[..., str], *arguments) -> list[str]:
    """The file ``draw`` wrote, if it wrote one ("" for nothing to draw)."""
    written = draw(*arguments)
    return [written] if written else []


def write_plots(result: RunResult, out: Path, previous: list[dict], *,
                metrics: Mapping[str, float] | None = None,
                drifted: Sequence[Mapping] = (), workers: Workers | None = None) -> Plots:
    """Write every plot into ``out``; return the files written and the units lost.

    The scenario figures are split into one unit per worker (each unit reuses its figures
    from one scenario to the next), the others are a unit each.

    Parameters
    ----------
    result : RunResult
    out : Path
        The run's folder.
    previous : list of dict
        Earlier runs from the history (``{"run_id", "metrics"}``), oldest first.
    metrics : mapping of str to float, optional
        This run's key metrics (default: ``key_metrics(result)``).
    drifted : sequence of mapping
        The report's drift records (``{"metric", "factor", ...}``), highlighted.
    workers : Workers, optional
        The job's processes (default: this process).
    """
    if metrics is None:
        metrics = key_metrics(result)
    workers = workers or Workers(1)
    lean = dataclasses.replace(result, scenarios=())
    step = min(workers.jobs, len(result.scenarios))  # unit k: scenarios k, k + step, ...
    units = [Plot(f"scenarios {k + 1}/{step}", _scenarios,
                  (dataclasses.replace(result, scenarios=result.scenarios[k::step]), out))
             for k in range(step)]
    if result.convergence:
        units.append(Plot("convergence", _listed(_convergence), (lean, out)))
        units.append(Plot("work-precision", _listed(_work_precision), (lean, out)))
    if result.frequency:
        units.append(Plot("frequency", _listed(_frequency), (lean, out)))
    units.append(Plot("eigenvalues", _listed(_eigenvalues), (lean, out)))
    units.append(Plot("history", _listed(_history), (lean, previous, metrics, drifted, out)))
    done = workers.map(units)
    ordered: list[str | None] = [None] * len(result.scenarios)
    for k, drawn in enumerate(done[:step]):
        if not isinstance(drawn, Lost):
            ordered[k::step] = drawn
    files = [f for f in ordered if f is not None]
    files += [f for drawn in done[step:] if not isinstance(drawn, Lost) for f in drawn]
    return Plots(tuple(files), tuple(d for d in done if isinstance(d, Lost)))
