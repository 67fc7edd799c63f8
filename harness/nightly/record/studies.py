"""The run's studies as diagrams: work-precision (in ``convergence-10.rrd``) and frequency
(``frequency.rrd``, written by ``record_frequency``).

A sink like the rest of the recorder: the diagrams draw what the results hold, the study's
``errors`` and ``seconds`` (``harness.check.convergence.ConvergenceStudy``) and the frequency
check's per-line errors and bounds (``harness.check.frequency.FrequencyCheck``).

Why the frequency check has a file of its own: it belongs to the vehicle, not to a scenario
(the multisine road is none of the scenarios, and the run has it once whatever scenarios it
records); in a scenario's file a user opening it weeks later would take it for that scenario's.
Its name says what it holds beside the scenarios' files of the same run.

``frequency.rrd``: ``/frequency/transfer`` and ``/frequency/power`` (the gain and the line
powers of the coordinate the drive moves most, each engine over the exact), ``/frequency/gain``,
``/frequency/phase``, ``/frequency/ratio`` (each a diagram, ``diagrams.Diagram``, one static
entity), ``/report`` (the caller's text: the
frequency verdict rows), ``/provenance``; tabs Frequency and Report. Static data only: the
file has no timeline.
"""

from __future__ import annotations

import dataclasses
import time
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from harness.check.convergence import ConvergenceStudy
from harness.check.frequency_check import FrequencyCheck
from harness.errors import BadInput
from harness.nightly.record.diagrams import BOUND_WIDTH, Curve, Diagram, shade
from harness.nightly.record.properties import (
    APPLICATION_ID,
    log_properties,
    provenance_markdown,
)
from harness.nightly.record.signals import colour

__all__ = ["FREQUENCY_ROOT", "WORK_PRECISION_ROOT", "FrequencyInfo", "frequency_diagrams",
           "frequency_tab", "record_frequency", "response_diagrams", "work_precision_diagram",
           "work_precision_tab"]

#: The work-precision diagram's entity in ``convergence-10.rrd``.
WORK_PRECISION_ROOT = "/work_precision"
#: The root of the frequency diagrams in ``frequency.rrd``.
FREQUENCY_ROOT = "/frequency"
#: The ratio at which a line is judged: amplitude error over its bound, pass at most 1.
PASS_RATIO = 1.0
#: The colour of that line: near white, apart from every engine's and from the grey grid.
BOUND_COLOUR = (235, 235, 235)


def work_precision_diagram(studies: Sequence[ConvergenceStudy],
                           order: Sequence[str]) -> Diagram | None:
    """Each timed study's error against its simulations' CPU time, one curve each, the
    engine's colour shaded per integrator (None without a timed study)."""
    timed = [s for s in studies if s.seconds]
    if not timed:
        return None
    seen: dict[str, int] = {}
    curves = []
    for s in timed:
        k = seen[s.source] = seen.get(s.source, -1) + 1
        curves.append(Curve(f"{s.source} {s.integrator}", s.seconds, s.errors,
                            shade(colour(s.source, order), k)))
    return Diagram(WORK_PRECISION_ROOT,
                   "largest peak-normalised coordinate error [-] (down: smaller) against CPU "
                   "time of the simulation [s] (right: more), log-log", "s", "", tuple(curves))


def work_precision_tab(diagram: Diagram) -> rrb.Container:
    """The Work-precision tab: the diagram alone (the table read off it is the Report's, as
    in summary.md: a view of its own would cost the smallest recordings their size budget)."""
    return rrb.Horizontal(diagram.view(), name="Work-precision")


def frequency_diagrams(checks: Sequence[FrequencyCheck],
                       order: Sequence[str]) -> tuple[Diagram, ...]:
    """Gain error and phase error (per line, of the coordinate closest to its bound, over that
    bound: the fitted line error model's, ``harness.check.frequency_model``) and each line's
    worst amplitude, gain or phase error over its bound (the verdict's own quantity, pass at
    or below 1), against frequency, one curve per check."""
    if not checks:
        return ()
    seen: dict[str, int] = {}
    gain, phase, ratio = [], [], []
    for c in checks:
        k = seen[c.source] = seen.get(c.source, -1) + 1
        rgb = shade(colour(c.source, order), k)
        name = f"{c.source} {c.integrator}"
        f = c.frequency_hz
        gain += [Curve(name, f, c.line_gain_error, rgb),
                 Curve(f"{name} bound", f, c.line_gain_bound, rgb, BOUND_WIDTH, False)]
        phase += [Curve(name, f, c.line_phase_error, rgb),
                  Curve(f"{name} bound", f, c.line_phase_bound, rgb, BOUND_WIDTH, False)]
        ratio.append(Curve(name, f, c.line_ratio, rgb))
    span = [min(c.frequency_hz.min() for c in checks), max(c.frequency_hz.max() for c in checks)]
    ratio.append(Curve("bound (pass at or below)", span, [PASS_RATIO] * 2, BOUND_COLOUR,
                       markers=False))
    drive = checks[0].drive
    return (Diagram(f"{FREQUENCY_ROOT}/gain", f"|gain error| [-], the coordinate closest to "
                    f"its bound per line, and that bound, against frequency [Hz], {drive}, "
                    "log-log", "Hz", "", tuple(gain)),
            Diagram(f"{FREQUENCY_ROOT}/phase", f"|phase error| [rad], the coordinate closest "
                    f"to its bound per line, and that bound, against frequency [Hz], {drive}, "
                    "log-log", "Hz", "rad", tuple(phase)),
            Diagram(f"{FREQUENCY_ROOT}/ratio", "error over its bound [-], the worst of "
                    "amplitude, gain and phase per line (pass at or below 1), against "
                    "frequency [Hz], log-log", "Hz", "", tuple(ratio)))


def response_diagrams(checks: Sequence[FrequencyCheck], order: Sequence[str],
                      coordinates: Sequence[str] = ()) -> tuple[Diagram, Diagram]:
    """On the coordinate the drive moves most (the largest exact line of the first check):
    each engine's gain per line over the exact one, and each line's power ``|X|^2 / 2`` over
    the exact power."""
    first = checks[0]
    j = int(np.argmax(np.abs(first.exact).max(axis=0)))
    name = coordinates[j] if j < len(coordinates) else f"coordinate {j + 1}"
    road = np.abs(first.amplitude)
    f = first.frequency_hz
    gain = [Curve("exact", f, np.abs(first.exact[:, j]) / road, BOUND_COLOUR, markers=False)]
    power = [Curve("exact", f, np.abs(first.exact[:, j]) ** 2 / 2, BOUND_COLOUR,
                   markers=False)]
    seen: dict[str, int] = {}
    for c in checks:
        k = seen[c.source] = seen.get(c.source, -1) + 1
        rgb = shade(colour(c.source, order), k)
        label = f"{c.source} {c.integrator}"
        gain.append(Curve(label, c.frequency_hz,
                          np.abs(c.measured[:, j]) / np.abs(c.amplitude), rgb))
        power.append(Curve(label, c.frequency_hz, np.abs(c.measured[:, j]) ** 2 / 2, rgb))
    return (Diagram(f"{FREQUENCY_ROOT}/transfer", f"gain |{name}| / |road| per line, each "
                    f"engine over the exact transfer, against frequency [Hz], {first.drive}, "
                    "log-log", "Hz", "", tuple(gain)),
            Diagram(f"{FREQUENCY_ROOT}/power", f"line power |{name}|^2 / 2 (its unit squared), "
                    f"each engine over the exact, against frequency [Hz], {first.drive}, "
                    "log-log", "Hz", "", tuple(power)))


def frequency_tab(diagrams: Sequence[Diagram]) -> rrb.Container:
    """The Frequency tab: the transfer and the line powers over the exact ones, gain and
    phase error side by side below, the verdict's ratio at the bottom."""
    gain, phase, ratio, transfer, power = (d.view() for d in diagrams)
    return rrb.Vertical(rrb.Horizontal(transfer, power), rrb.Horizontal(gain, phase), ratio,
                        row_shares=[3, 3, 2], name="Frequency")


@dataclasses.dataclass(frozen=True)
class FrequencyInfo:
    """What ``record_frequency`` wrote: the file, its size [B], the wall time to write it
    [s] and every entity logged (recording properties left out), sorted."""

    path: Path
    bytes: int
    seconds: float
    entity_paths: tuple[str, ...]


def record_frequency(path: str | Path, checks: Sequence[FrequencyCheck], *, report_text: str,
                     properties: Mapping, recording_id: str | None = None,
                     coordinates: Sequence[str] = ()) -> FrequencyInfo:
    """Write the run's frequency checks as ``path`` (``frequency.rrd``), a blueprint, no
    viewer.

    Parameters
    ----------
    path : str or Path
        The ``.rrd`` file (its folder is created; an existing file is replaced).
    checks : sequence of FrequencyCheck
        One per engine, at least one.
    report_text : str
        Markdown for the Report tab (the frequency verdict rows).
    properties : mapping
        What produced the file, JSON-like; recorded as the property ``crosscheck``.
    recording_id : str or None
        The recording id; a random UUID when None.
    coordinates : sequence of str
        The checks' coordinate names, for the transfer's and the powers' titles.

    Raises
    ------
    BadInput
        Without a check.
    """
    if not checks:
        raise BadInput("record frequency: no frequency check to record")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    order = list(dict.fromkeys(c.source for c in checks))
    diagrams = (*frequency_diagrams(checks, order),
                *response_diagrams(checks, order, coordinates))
    groups = {"crosscheck": dict(properties),
              "recorder": {"rerun_version": rr.__version__, "sources": order,
                           "drive": checks[0].drive}}
    blueprint = rrb.Blueprint(
        rrb.Tabs(frequency_tab(diagrams),
                 rrb.Horizontal(rrb.TextDocumentView(origin="/report", name="Report"),
                                rrb.TextDocumentView(origin="/provenance", name="Provenance"),
                                column_shares=[3, 2], name="Report"), active_tab=0),
        rrb.BlueprintPanel(state=rrb.PanelState.Collapsed),
        rrb.SelectionPanel(state=rrb.PanelState.Collapsed),
        rrb.TimePanel(state=rrb.PanelState.Collapsed))
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id or str(uuid.uuid4()))
    written: set[str] = set()
    try:
        rec.save(path, default_blueprint=blueprint)
        rec.send_recording_name("crosscheck frequency")
        log_properties(rec, groups)
        for d in diagrams:
            d.log(rec, written)
        for entity, text in (("/report", report_text), ("/provenance",
                                                        provenance_markdown(groups))):
            rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN),
                    static=True)
            written.add(entity)
        rec.flush()
    finally:
        rec.disconnect()
    return FrequencyInfo(path, path.stat().st_size, time.perf_counter() - start,
                         tuple(sorted(written)))
