"""What a sweep found, read back from its rows: accuracy maps, stability boundaries, the worst.

``analyse(table)`` turns the Parquet rows into frozen results; ``write_summary(out)`` writes
``summary.md`` with its PNGs (``harness.sweep.plots``) and ``sweep.rrd`` (``harness.sweep.record``).
"""

from __future__ import annotations

import dataclasses
import json
import math
import shlex
from pathlib import Path

import numpy as np
import pyarrow as pa

from harness.check.compare import Verdict, response_tolerance
from harness.inputs.profiles import Smoothness
from harness.sweep.compute import DIVERGENCE_ERROR, Outcome
from harness.sweep.plan import SweepSpec
from harness.sweep.store import ResultStore

__all__ = ["AccuracyMap", "Analysis", "Stability", "Worst", "analyse", "tolerance_curve",
           "write_summary"]

#: How many rows the summary lists as the worst.
WORST_COUNT = 10


def tolerance_curve(engine: str, integrator: str, omega_dt: np.ndarray) -> np.ndarray:
    """The vehicle part of the response tolerance as a function of omega_max dt [-] (NaN: no
    error model), on a C2 road: the bound's term in omega_max dt alone, evaluated at dt = 1 s
    with omega_max = omega_dt (the input's own rate and the geometry add to it per road).
    """
    return np.array([response_tolerance(engine, integrator, 1.0, Smoothness.C2,
                                        float(x)).value for x in omega_dt])


@dataclasses.dataclass(frozen=True)
class Stability:
    """Where one engine's integrator stopped being stable, in omega_max dt [-].

    ``stable_max`` is the largest omega_max dt of a row that did not diverge, ``diverged_min``
    the smallest of one that did (NaN if none). A boundary is sharp when the first is below
    the second; otherwise the vehicles' damping moves it and both are reported.
    """

    stable_max: float
    diverged_min: float
    diverged: int

    @property
    def sharp(self) -> bool:
        return self.diverged > 0 and self.stable_max < self.diverged_min


@dataclasses.dataclass(frozen=True)
class AccuracyMap:
    """The rows of one engine and integrator: error against omega_max dt, by verdict."""

    engine: str
    integrator: str
    omega_dt: np.ndarray
    error: np.ndarray
    tolerance: np.ndarray
    verdict: tuple[str, ...]
    task_ids: tuple[str, ...]
    stability: Stability

    def count(self, verdict: Verdict) -> int:
        return sum(v == verdict.value for v in self.verdict)

    @property
    def first_failure(self) -> float:
        """The smallest omega_max dt [-] of a row that did not pass (NaN if all passed)."""
        bad = np.array([v != Verdict.PASS.value for v in self.verdict], dtype=bool)
        return float(self.omega_dt[bad].min()) if bad.any() else math.nan


@dataclasses.dataclass(frozen=True)
class Worst:
    """One of the worst rows and the commands that reproduce it alone."""

    task_id: str
    engine: str
    integrator: str
    dt: float
    scenario: str
    overrides: dict
    error: float
    tolerance: float
    verdict: str
    outcome: str
    message: str
    run_command: str
    response_command: str


@dataclasses.dataclass(frozen=True)
class Analysis:
    """Everything the summary shows."""

    rows: int
    failed: int
    diverged: int
    maps: tuple[AccuracyMap, ...]
    worst: tuple[Worst, ...]
    matrix_worst: dict[str, float]


def _columns(table: pa.Table) -> dict[str, np.ndarray]:
    return {name: np.asarray(table.column(name).to_pylist(), dtype=object
                             if pa.types.is_string(table.schema.field(name).type) else float)
            for name in table.column_names}


def _stability(omega_dt: np.ndarray, outcome: np.ndarray) -> Stability:
    diverged = outcome == Outcome.DIVERGED.value
    stable = outcome == Outcome.COMPUTED.value
    return Stability(float(omega_dt[stable].max()) if stable.any() else math.nan,
                     float(omega_dt[diverged].min()) if diverged.any() else math.nan,
                     int(diverged.sum()))


def _commands(spec: SweepSpec, cols: dict, k: int) -> tuple[str, str]:
    base = ["--model", spec.model_file] if spec.model_file else ["--vehicle", spec.vehicle]
    sets = [a for name, value in sorted(json.loads(cols["overrides"][k]).items())
            for a in ("--set", f"{name}={value!r}")]
    run = ["crosscheck", "run", *base, *sets, "--scenarios", cols["scenario"][k],
           "--engines", cols["engine"][k], "--no-convergence"]
    response = ["crosscheck", "response", *base, *sets, "--scenario", cols["scenario"][k],
                "--source", cols["engine"][k], "--integrator", cols["integrator"][k],
                "--dt", repr(float(cols["dt"][k]))]
    return shlex.join(run), shlex.join(response)


def _worst(spec: SweepSpec, cols: dict) -> tuple[Worst, ...]:
    """Failed rows first, then diverged, then by error over tolerance."""
    n = len(cols["task_id"])
    rank = {Outcome.FAILED.value: 0, Outcome.DIVERGED.value: 1, Outcome.COMPUTED.value: 2}
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = cols["response_error"] / cols["tolerance"]
    ratio = np.where(np.isfinite(ratio), ratio, cols["response_error"])
    order = sorted(range(n), key=lambda k: (rank[cols["outcome"][k]], -np.nan_to_num(
        ratio[k], nan=-np.inf), cols["task_id"][k]))
    out = []
    for k in order[:WORST_COUNT]:
        run, response = _commands(spec, cols, k)
        out.append(Worst(cols["task_id"][k], cols["engine"][k], cols["integrator"][k],
                         float(cols["dt"][k]), cols["scenario"][k],
                         json.loads(cols["overrides"][k]), float(cols["response_error"][k]),
                         float(cols["tolerance"][k]), cols["verdict"][k], cols["outcome"][k],
                         cols["message"][k], run, response))
    return tuple(out)


def analyse(table: pa.Table, spec: SweepSpec) -> Analysis:
    """Accuracy maps, stability boundaries and the worst rows of a sweep's rows."""
    cols = _columns(table)
    maps = []
    pairs = dict.fromkeys(zip(cols["engine"], cols["integrator"], strict=True))
    for engine, integrator in sorted(pairs):
        sel = (cols["engine"] == engine) & (cols["integrator"] == integrator)
        sel &= cols["outcome"] != Outcome.FAILED.value
        if not sel.any():
            continue
        maps.append(AccuracyMap(engine, integrator, cols["omega_max_dt"][sel],
                                cols["response_error"][sel], cols["tolerance"][sel],
                                tuple(cols["verdict"][sel]), tuple(cols["task_id"][sel]),
                                _stability(cols["omega_max_dt"][sel], cols["outcome"][sel])))
    matrix_worst = {}
    for engine in sorted(set(cols["engine"])):
        values = cols["matrix_error"][cols["engine"] == engine]
        matrix_worst[engine] = float(np.nanmax(values)) if np.isfinite(values).any() else math.nan
    return Analysis(len(cols["task_id"]), int((cols["outcome"] == Outcome.FAILED.value).sum()),
                    int((cols["outcome"] == Outcome.DIVERGED.value).sum()), tuple(maps),
                    _worst(spec, cols), matrix_worst)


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
    from harness.sweep.plots import write_maps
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
