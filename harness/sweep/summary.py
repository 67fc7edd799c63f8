"""summary.md of a sweep, with its PNGs and recording: the sink that writes them.

``write_summary(out)`` reads the sweep's rows, analyses them (``harness.sweep.analysis``) and
writes ``summary.md`` with its PNGs (``harness.sweep.plots``) and ``sweep.rrd``
(``harness.sweep.record``).
"""

from __future__ import annotations

import math
from pathlib import Path

from harness.check.compare import Verdict
from harness.sweep.analysis import Analysis, analyse
from harness.sweep.compute import DIVERGENCE_ERROR
from harness.sweep.plan import SweepSpec
from harness.sweep.store import ResultStore

__all__ = ["write_summary"]


def _g(value: float) -> str:
    return "-" if math.isnan(value) else f"{value:.3g}"


def _markdown(spec: SweepSpec, a: Analysis, pngs: dict[tuple[str, str], str],
              total: int) -> str:
    pop = spec.population
    varied = ", ".join(f"{r.name} in [{r.low:g}, {r.high:g}] ({r.scale.value})"
                       for r in pop.ranges) or "nothing (the base vehicle alone)"
    lines = ["# Population sweep", "",
             f"Base vehicle `{spec.model_file or spec.vehicle}`; {pop.size} vehicles by a Latin "
             f"hypercube of seed {pop.seed}, varying {varied}.",
             f"Scenarios {', '.join(spec.scenarios)}; steps "
             f"{', '.join(f'{d:g} s' for d in spec.dts) or 'each scenario own'}.", "",
             f"Rows: {a.rows} of {total} tasks; {a.failed} failed (exception or lost worker), "
             f"{a.diverged} diverged.", "",
             "Engine matrices against the assembler, worst relative error: "
             + ", ".join(f"{e} {v:.2e}" for e, v in a.matrix_worst.items()) + ".", "",
             "## Accuracy and stability per engine and integrator", "",
             "| engine | integrator | rows | pass | fail | error | first not passing at "
             "omega_max dt | stable up to | diverged from | stability boundary |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for m in a.maps:
        s = m.stability
        boundary = ("none found" if not s.diverged else
                    "sharp" if s.sharp else "overlaps (depends on the vehicle)")
        lines.append(f"| {m.engine} | {m.integrator} | {len(m.verdict)} | "
                     f"{m.count(Verdict.PASS)} | {m.count(Verdict.FAIL)} | "
                     f"{m.count(Verdict.ERROR)} | {_g(m.first_failure)} | {_g(s.stable_max)} | "
                     f"{_g(s.diverged_min)} | {boundary} |")
    lines += ["", "Each map plots the peak-normalised response error against omega_max dt "
              "(highest natural frequency times the step), coloured by verdict, with the "
              "tolerance `response_tolerance` gives at that omega_max dt. Its bound "
              "(omega_max dt)^p exceeds 1 once omega_max dt does: a pass there only says the "
              "response stayed bounded. Rows whose error exceeds "
              f"{DIVERGENCE_ERROR:g} (or is not finite) count as diverged.", ""]
    for m in a.maps:
        lines += [f"![{m.engine} {m.integrator}]({pngs[(m.engine, m.integrator)]})", ""]
    lines += ["## The worst rows", "",
              "Failed rows first, then diverged ones, then by error over tolerance. `run` "
              "repeats the nightly check of that vehicle and scenario (each scenario's own "
              "step, the engine's default integrator); `response` gives that row's response "
              "exactly.", ""]
    for k, w in enumerate(a.worst, 1):
        lines += [f"{k}. `{w.task_id}` {w.engine} {w.integrator} dt {w.dt:g} s on {w.scenario}: "
                  f"{w.outcome}, verdict {w.verdict}, error {w.error:.3g} (tolerance "
                  f"{w.tolerance:.3g})" + (f"; {w.message}" if w.message else ""),
                  f"   - `{w.run_command}`", f"   - `{w.response_command}`"]
    return "\n".join(lines) + "\n"


def write_summary(out: str | Path) -> Path:
    """Write ``summary.md``, its PNGs and ``sweep.rrd`` into a sweep's folder; return the .md."""
    from harness.sweep.plan import plan
    from harness.sweep.plots import write_maps  # matplotlib, loaded only to write
    from harness.sweep.record import record_maps

    store = ResultStore(Path(out))
    spec = store.spec()
    total = sum(len(c.tasks) for c in plan(spec, spec.base_model()))
    analysis = analyse(store.table(), spec)
    pngs = write_maps(analysis, store.out)
    text = _markdown(spec, analysis, pngs, total)
    path = store.out / "summary.md"
    path.write_text(text, encoding="utf-8")
    record_maps(analysis, store.out / "sweep.rrd", text)
    return path
