"""``record_scenario``: one scenario's results as a ``.rrd`` file with its layout, no viewer.

A sink: it draws what the result objects hold and computes no metric. Errors come from the
comparisons (``ResponseComparison.errors``, ``MatrixComparison.error_maps``), verdicts and
tolerances too. See the package docstring for the entity layout.
"""

from __future__ import annotations

import dataclasses
import math
import time
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import rerun as rr

from harness.analysis.linear import ModalTable
from harness.analysis.response import Response
from harness.check.compare import MatrixComparison, ResponseComparison
from harness.check.convergence import ConvergenceStudy
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.model.description import Model
from harness.nightly.record.layout import SERIES_ROOT, TIMELINE, Layout
from harness.nightly.record.matrices import ERROR_LOG_FLOOR, log_matrices
from harness.nightly.record.properties import (
    APPLICATION_ID,
    log_properties,
    provenance_markdown,
)
from harness.nightly.record.series import TOLERANCE_COMPONENT, Plot, Table
from harness.nightly.record.signals import Signal, colour, join, signals
from harness.nightly.record.studies import work_precision_diagram, work_precision_tab
from harness.nightly.record.tables import report_markdown
from harness.nightly.record.vehicle import ANIMATION_RATE_HZ, drawable, log_road, log_vehicle
from harness.nightly.units import DisplayUnit, display_unit
from harness.releases.lock import engine_versions

__all__ = ["APPLICATION_ID", "DEFAULT_VERTICAL_SCALE", "ERROR_LOG_FLOOR", "RecordingInfo",
           "record_scenario"]

#: Default exaggeration of vertical motion in the 3D views [-]: a few centimetres of body
#: motion against a 3 m wheelbase are invisible unscaled.
DEFAULT_VERTICAL_SCALE = 5.0
#: Line width of the reference's series [points]: wider than the engines' 1.5, so that it shows
#: around an engine that agrees with it to the line width instead of vanishing beneath it.
REFERENCE_WIDTH = 4.0
#: Line width of the engines' series and errors [points].
ENGINE_WIDTH = 1.5
#: Line width of the tolerance lines [points]: thinner than the errors they bound.
TOLERANCE_WIDTH = 0.75


@dataclasses.dataclass(frozen=True)
class RecordingInfo:
    """What ``record_scenario`` wrote.

    Parameters
    ----------
    path : Path
        The ``.rrd`` file.
    bytes : int
        Its size [B].
    seconds : float
        Wall time to build and write it [s].
    entity_paths : tuple of str
        Every entity path logged, sorted (recording properties excluded).
    recording_id : str
        The recording id inside the file.
    """

    path: Path
    bytes: int
    seconds: float
    entity_paths: tuple[str, ...]
    recording_id: str


@dataclasses.dataclass
class _Writer:
    """One open recording and what has been written to it."""

    rec: rr.RecordingStream
    order: Sequence[str]
    written: set[str] = dataclasses.field(default_factory=set)

    def text(self, entity: str, text: str) -> None:
        self.rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN),
                     static=True)
        self.written.add(entity)


def _check(scenario_name: str, responses, vertical_scale: float, speed, scenario_info):
    if not responses:
        raise BadInput(f"record {scenario_name}: no response to record")
    if not (math.isfinite(vertical_scale) and vertical_scale > 0):
        raise BadInput(f"record {scenario_name}: vertical_scale must be finite and > 0, "
                       f"got {vertical_scale!r}")
    if speed is None and isinstance(scenario_info.get("speed_m_s"), int | float):
        speed = float(scenario_info["speed_m_s"])
    if speed is not None and not (math.isfinite(speed) and speed > 0):
        raise BadInput(f"record {scenario_name}: speed must be finite and > 0 [m/s], "
                       f"got {speed!r}")
    return speed


def record_scenario(path: str | Path, *, scenario_name: str, scenario_info: Mapping,
                    model: Model, responses: Mapping[str, Response],
                    comparisons: Sequence[ResponseComparison],
                    matrices: Mapping[str, Matrices],
                    matrix_checks: Sequence[MatrixComparison],
                    modal: Mapping[str, ModalTable], report_text: str, properties: Mapping,
                    reference: str = "linear", matrix_reference: str = "deformation",
                    speed: float | None = None,
                    vertical_scale: float = DEFAULT_VERTICAL_SCALE,
                    recording_id: str | None = None,
                    studies: Sequence[ConvergenceStudy] = ()) -> RecordingInfo:
    """Write one scenario's recording to ``path`` with a default blueprint, no viewer.

    Parameters
    ----------
    path : str or Path
        The ``.rrd`` file to write (its folder is created; an existing file is replaced).
    scenario_name : str
        Shown as the recording's name.
    scenario_info : mapping
        The scenario's definition (road, speed, duration, step...), JSON-like; recorded as
        the property ``scenario``.
    model : Model
        The vehicle: coordinates, bodies and points give the signals and the 3D drawing.
    responses : mapping of str to Response
        By source; ``responses[reference]`` is the exact reference, the others engines. Any
        set of sources, at least one.
    comparisons : sequence of ResponseComparison
        Of the responses: those against ``reference`` give the error views (their ``errors``)
        and the tolerance lines.
    matrices : mapping of str to Matrices
        By source, shown with their values and as signed heatmaps.
    matrix_checks : sequence of MatrixComparison
        Their comparisons: those against ``matrix_reference`` give the error heatmaps (their
        ``error_maps``); all are rows of the Report's matrix table (the shared verdict rows).
    modal : mapping of str to ModalTable
        Modes by source, a table in ``/report``.
    report_text : str
        Markdown that opens ``/report``: the job gives the scenario's verdict table
        (``harness.nightly.verdicts.scenario_report``, the rows summary.md shows).
    properties : mapping
        What produced the file (run id, git commit, versions, parameters, seeds, scenario
        definitions), JSON-like; recorded as the property ``crosscheck``.
    reference, matrix_reference : str
        The keys of the reference response and matrices.
    speed : float or None
        Forward speed [m/s]; when None, ``scenario_info["speed_m_s"]`` if present. With a
        speed the 3D road is rebuilt from the wheels' input histories.
    vertical_scale : float
        Exaggeration of vertical motion in the 3D views [-], > 0.
    recording_id : str or None
        The recording id; a random UUID when None.
    studies : sequence of ConvergenceStudy
        The run's studies of this scenario (the convergence scenario's, or the bump's
        work-precision ladder): a
        Work-precision tab draws each timed study's error against its CPU time (the job
        adds summary.md's work-precision table to ``report_text``).

    Returns
    -------
    RecordingInfo

    Raises
    ------
    BadInput
        For no responses, a non-positive or non-finite ``vertical_scale`` or ``speed``.
    """
    speed = _check(scenario_name, responses, vertical_scale, speed, scenario_info)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    recording_id = recording_id or str(uuid.uuid4())
    sigs = signals(model)
    against = [c for c in comparisons
               if c.reference == reference and c.errors.size and c.source in responses]
    units = _units(sigs, responses, model)
    error_units = _error_units(sigs, against)
    order = list(dict.fromkeys([*responses, *matrices]))
    tables = _series(sigs, responses, units, reference, order)
    tolerances = _errors(tables[0] if reference in responses else None, sigs, against,
                         error_units, order)
    tables += [tolerances] if tolerances is not None else []
    layout = Layout(model, tuple(responses), tuple(matrices), reference, matrix_reference,
                    sigs, {p: u.label for p, u in error_units.items()},
                    {p: u.label for p, u in units.items()}, vertical_scale,
                    _plots(tables, sigs, model))
    work = work_precision_diagram(studies, order)
    if work is not None:
        layout = dataclasses.replace(layout, tabs=(work_precision_tab(work),))
    recorder = {"rerun_version": rr.__version__, "engine_versions": engine_versions(),
                "timeline": TIMELINE,
                "vertical_scale": vertical_scale, "animation_rate_hz": ANIMATION_RATE_HZ,
                "response_sources": list(responses), "matrix_sources": list(matrices),
                "reference": reference, "matrix_reference": matrix_reference,
                "speed_m_s": speed, "vehicle": model.name, "vehicle_file": model.origin,
                "drawing_frame": "x to the front (model x negated), z up"}
    groups = {"crosscheck": properties, "scenario": scenario_info, "recorder": recorder}
    strict = rr.strict_mode()
    rr.set_strict_mode(True)  # a rerun misuse raises here instead of dropping data
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
    out = _Writer(rec, order)
    try:
        rec.save(path, default_blueprint=layout.blueprint())
        rec.send_recording_name(f"crosscheck {scenario_name}")
        log_properties(rec, groups)
        for table in tables:
            table.send(rec)
            out.written.add(table.entity)
        drawn = [r for r in responses.values() if drawable(model, r)]
        if drawn:
            log_road(rec, model, responses.get(reference, drawn[0]), vertical_scale, speed,
                     out.written)
        for source, response in responses.items():
            log_vehicle(rec, model, source, response, colour(source, out.order),
                        vertical_scale, speed, out.written)
        log_matrices(rec, matrices, [c for c in matrix_checks
                                     if c.reference == matrix_reference], out.written)
        if work is not None:
            work.log(rec, out.written)
        out.text("/report", report_markdown(
            scenario=scenario_name, report_text=report_text, matrix_checks=matrix_checks,
            modal=modal, scale=vertical_scale))
        out.text("/provenance", provenance_markdown(groups))
        rec.flush()
    finally:
        rec.disconnect()  # closes the file and writes its footer
        rr.set_strict_mode(strict)
    return RecordingInfo(path, path.stat().st_size, time.perf_counter() - start,
                         tuple(sorted(out.written)), recording_id)


def _peak(arrays) -> float:
    peaks = [float(np.abs(a).max()) for a in arrays if a is not None and np.size(a)]
    return max(peaks, default=0.0)


def _units(sigs: Sequence[Signal], responses: Mapping[str, Response],
           model: Model) -> dict[str, DisplayUnit]:
    """One display unit per signal and input, from its peak over every source."""
    out = {s.path: display_unit(s.unit, _peak(s.of(r) for r in responses.values()))
           for s in sigs}
    for name in model.input_names:
        peak = _peak(r.u[:, r.inputs.index(name)] for r in responses.values()
                     if name in r.inputs)
        out[join("inputs", name)] = display_unit("m", peak)
    return out


def _error_units(sigs: Sequence[Signal],
                 against: Sequence[ResponseComparison]) -> dict[str, DisplayUnit]:
    """One display unit per coordinate error view, from the worst engine's error."""
    out = {}
    for s in sigs:
        cols = [c.errors[:, j] for c in against
                if (j := _column(c, s.coordinate)) is not None]
        if cols:
            out[s.path.replace("/timeseries", "/errors", 1)] = display_unit(s.unit, _peak(cols))
    return out


def _column(c: ResponseComparison, coordinate: str | None) -> int | None:
    """The column of ``coordinate`` in ``c.errors`` (None if not compared)."""
    names = [m.signal for m in c.metrics]
    return names.index(coordinate) if coordinate in names else None


def _series(sigs: Sequence[Signal], responses: Mapping[str, Response],
            units: Mapping[str, DisplayUnit], reference: str, order: Sequence[str]
            ) -> list[Table]:
    """Every source's signals and inputs, one table per time grid: the reference's first, at
    ``/series``; a source on another grid at ``/series/{source}``."""
    first = responses[reference] if reference in responses else next(iter(responses.values()))
    tables = [Table(SERIES_ROOT, first.t)]
    for source, response in responses.items():
        table = next((tb for tb in tables if np.array_equal(tb.t, response.t)), None)
        if table is None:
            table = Table(SERIES_ROOT + join(source), response.t)
            tables.append(table)
        style = {"name": source, "colour": colour(source, order),
                 "width": REFERENCE_WIDTH if source == reference else ENGINE_WIDTH}
        for s in sigs:
            values = s.of(response)
            if values is not None:
                table.add("signals", _field(s.path), values, units[s.path], **style)
        for k, name in enumerate(response.inputs):
            table.add("inputs", name, response.u[:, k],
                      units.get(join("inputs", name), DisplayUnit("m", 1.0)), **style)
    return tables


def _field(path: str) -> str:
    """The field of a signal or error view: its path below ``/timeseries`` or ``/errors``."""
    return path.split("/", 2)[2]


def _errors(table: Table | None, sigs: Sequence[Signal], against: Sequence[ResponseComparison],
            units: Mapping[str, DisplayUnit], order: Sequence[str]) -> Table | None:
    """Each engine's error per coordinate into the reference's ``table`` (the comparisons
    hold them on its grid), and the tolerance lines (hidden +-bounds) at its ends."""
    if table is None:
        return None
    lines = Table(table.entity, table.t[[0, -1]], TOLERANCE_COMPONENT)
    for s in sigs:
        view = s.path.replace("/timeseries", "/errors", 1)
        if view not in units:
            continue
        for c in against:
            j = _column(c, s.coordinate)
            if j is None:
                continue
            rgb = colour(c.source, order)
            table.add("errors", s.coordinate, c.errors[:, j], units[view],
                      name=f"{c.source} - {c.reference}", colour=rgb)
            if c.tolerance is not None and math.isfinite(c.tolerance.value):
                bound = c.tolerance.value * c.metrics[j].reference_peak
                for sign in (1.0, -1.0):
                    lines.add("errors", s.coordinate, np.full(2, sign * bound), units[view],
                              name=f"{c.source} {'+' if sign > 0 else '-'}tolerance",
                              colour=rgb, width=TOLERANCE_WIDTH, visible=False)
    return lines


def _plots(tables: Sequence[Table], sigs: Sequence[Signal],
           model: Model) -> dict[str, tuple[Plot, ...]]:
    """What each time-series view draws (keyed like the units), one ``Plot`` per table."""
    views = {s.path: ("signals", _field(s.path)) for s in sigs}
    views |= {join("inputs", u): ("inputs", u) for u in model.input_names}
    views |= {s.path.replace("/timeseries", "/errors", 1): ("errors", s.coordinate)
              for s in sigs if s.coordinate is not None}
    out = {}
    for view, (group, field) in views.items():
        plots = tuple(p for tb in tables if (p := tb.plot(group, field)) is not None)
        if plots:
            out[view] = plots
    return out
