"""What a sweep found, read back from its rows: accuracy maps, stability boundaries, the worst.

``analyse(table, spec)`` turns the Parquet rows into frozen results. This module holds the
analysis types only; the sinks that show them (``harness.sweep.summary``: summary.md,
``harness.sweep.plots``: the PNGs, ``harness.sweep.record``: sweep.rrd) import it, and it
imports none of them.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shlex

import numpy as np
import pyarrow as pa

from harness.check.compare import Verdict
from harness.sweep.compute import DIVERGENCE_ERROR, Outcome
from harness.sweep.plan import SweepSpec

__all__ = ["VERDICT_COLOURS", "AccuracyMap", "Analysis", "Stability", "Worst", "analyse",
           "judged"]

#: One colour per verdict, in the PNGs and the recording (RGB, 0-255).
VERDICT_COLOURS = {Verdict.PASS.value: (44, 160, 44), Verdict.FAIL.value: (255, 127, 14),
                   Verdict.ERROR.value: (214, 39, 40)}
#: How many rows the summary lists as the worst.
WORST_COUNT = 10


def judged(m: AccuracyMap) -> tuple[np.ndarray, np.ndarray]:
    """Each row's error over the tolerance its own verdict used [-], and which rows have one
    to draw (a finite, positive ratio of a row that did not diverge).

    A row passes where the ratio is at most 1: the maps draw one line there, so no passing
    point can sit beyond the line it was judged by (a bound drawn for all rows would not be
    any row's: each row's bound has its road's input and geometry terms).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = m.error / m.tolerance
    drawable = (np.isfinite(ratio) & (ratio > 0) & np.isfinite(m.error)
                & (m.error <= DIVERGENCE_ERROR))
    return ratio, drawable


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
