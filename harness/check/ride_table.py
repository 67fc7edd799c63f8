"""The ride metrics as an engineer reads them, exact and for each engine, side by side.

Every metric of ``harness.analysis.ride.ride_metrics`` (ISO 2631-1 a_w, suspension travel RMS,
dynamic tyre load RMS, DLC, lift share) is read three ways on one class and speed:

- **exact, spectrum**: item 1's integral of the continuous ISO 8608 ``Gd`` over the road band;
- **exact, lines**: the same metric on the check's road (``harness.check.road_lines``), from
  the exact line amplitudes ``Y_i``: ``a_w^2 = sum |W(f_i)|^2 |Y_i|^2 / 2``, RMS likewise
  without ``W``; it differs from the spectrum by the road's discretisation into lines;
- **each engine**: the same formulas on the engine's read-out lines ``Yhat_i``, judged against
  the exact lines. Its bound follows from the RMS bound of the read-out (``RideCheck``):
  ``|a_w(Yhat) - a_w(Y)| <= sqrt(sum |W_i|^2 |E_i|^2 / 2) <= max_i |W(f_i)| rms_bound``; a DLC's
  is the force's over the static load; a lift share's is the change of ``Phi(-1 / DLC)`` over
  the DLC's bound (it is monotonic).

The engines ran at ``road_lines.AMPLITUDE``; every value here is scaled back to the class's real
amplitude (linear: the nonlinear issue says where that stops being good enough).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from harness.analysis.comfort import Weighting, gain
from harness.analysis.ride import RideMetric, lift_share
from harness.check.compare import Verdict
from harness.check.road_lines import RideCheck

__all__ = ["EngineMetric", "RideRow", "ride_rows", "ride_table"]


@dataclasses.dataclass(frozen=True)
class EngineMetric:
    """One engine's value of one metric, its error against the exact lines and its bound
    (the metric's unit), and the verdict."""

    source: str
    integrator: str
    value: float
    error: float
    bound: float

    @property
    def verdict(self) -> Verdict:
        return Verdict.PASS if abs(self.error) <= self.bound else Verdict.FAIL

    def to_json(self) -> dict:
        return {**dataclasses.asdict(self), "verdict": self.verdict.value}


@dataclasses.dataclass(frozen=True)
class RideRow:
    """One metric of one output: exact from the spectrum and from the lines, and each engine."""

    metric: str
    output: str
    unit: str
    spectrum: float
    lines: float
    engines: tuple[EngineMetric, ...]

    def to_json(self) -> dict:
        return {"metric": self.metric, "output": self.output, "unit": self.unit,
                "exact_spectrum": self.spectrum, "exact_lines": self.lines,
                "engines": [e.to_json() for e in self.engines]}


def _line_metric(metric: RideMetric, check: RideCheck, static: dict[str, float]
                 ) -> tuple[float, float, float] | None:
    """(exact, measured, bound) of ``metric`` from ``check``'s lines at the class's real
    amplitude; None for a metric no engine measures (the static load)."""
    k = check.outputs.index(metric.output)
    s = check.scale
    if metric.metric.startswith("a_w"):
        weighting = Weighting.WE if "(We)" in metric.metric else Weighting.WK
        w = np.abs(gain(weighting, check.frequency_hz))
        rms = [math.sqrt(0.5 * float(np.sum(w**2 * np.abs(y[:, k]) ** 2))) / s
               for y in (check.exact, check.measured)]
        return rms[0], rms[1], float(w.max()) * check.rms_bound[k] / s
    exact, measured, bound = (check.exact_rms[k] / s, check.measured_rms[k] / s,
                              check.rms_bound[k] / s)
    if metric.metric in ("RMS", "dynamic load RMS"):
        return exact, measured, bound
    if metric.metric == "static load":
        return None
    load = static[metric.output]
    dlc, got, width = exact / load, measured / load, bound / load
    if metric.metric == "DLC":
        return dlc, got, width
    if metric.metric == "lift share":
        change = max(lift_share(dlc + width) - lift_share(dlc),
                     lift_share(dlc) - lift_share(max(dlc - width, 0.0)))
        return lift_share(dlc), lift_share(got), change
    raise ValueError(f"ride metric {metric.metric!r}: no line form")


def ride_rows(metrics: tuple[RideMetric, ...], checks: list[RideCheck]) -> tuple[RideRow, ...]:
    """The side-by-side rows of ``metrics`` (exact, from the spectrum) and of ``checks`` (one
    per engine, on the same class and speed)."""
    static = {m.output: m.value for m in metrics if m.metric == "static load"}
    rows = []
    for m in metrics:
        engines, lines = [], math.nan
        for c in checks:
            got = _line_metric(m, c, static)
            if got is None:
                continue
            lines = got[0]
            engines.append(EngineMetric(c.source, c.integrator, got[1], got[1] - got[0],
                                        got[2]))
        rows.append(RideRow(m.metric, m.output, m.unit, m.value,
                            m.value if m.metric == "static load" else lines, tuple(engines)))
    return tuple(rows)


def ride_table(rows: tuple[RideRow, ...], checks: list[RideCheck]) -> list[str]:
    """Text lines: per metric the exact values and each engine's value, error / bound and
    verdict; then each engine's verdict over every line and RMS of its run."""
    head = f"{'metric':<17} {'output':<25} {'unit':<6} {'spectrum':>11} {'lines':>11}"
    for c in checks:
        head += f" | {c.source + ' ' + c.integrator:>31}"
    out = [head, f"{'':<50} {'exact':>11} {'exact':>11}"
           + "".join(f" | {'value':>11} {'err/bound':>9} {'':>9}" for _ in checks)]
    for r in rows:
        line = f"{r.metric:<17} {r.output:<25} {r.unit:<6} {r.spectrum:11.5g} {r.lines:11.5g}"
        for e in r.engines:
            ratio = abs(e.error) / e.bound if e.bound > 0 else math.inf
            line += f" | {e.value:11.5g} {ratio:9.3g} {e.verdict.value:>9}"
        out.append(line)
    for c in checks:
        out.append(f"# {c.source} {c.integrator}: {c.verdict.value} (worst line "
                   f"{c.line_ratio.max():.3g}, worst RMS {c.rms_ratio.max():.3g} of its bound "
                   f"over {len(c.outputs)} outputs and {len(c.frequency_hz)} lines; tol "
                   f"{c.tolerance:.2g})")
    return out
