"""Rerun recordings of one cross-check scenario, with a ready layout; the only rerun importer.

Logging is a sink: ``record_scenario`` takes the harness's result objects (``Model``,
``Response``, ``ResponseComparison``, ``Matrices``, ``ModalTable``) and writes one ``.rrd`` file
with no viewer, with a default blueprint, so that ``rerun FILE.rrd`` opens ready to read.
Nothing else in the project imports rerun; ``read_back`` reads a file with rerun's own reader
(``rerun.chunk.RrdReader``) for the tests.

Timeline
--------
``sim_time``: simulation time, a duration [s] (stored as integer nanoseconds). Every time
series and every animation frame is sent on it with ``send_columns``; the rest is static.

Entity layout
-------------
``{source}`` is a key of ``responses`` (``linear``, ``mujoco``, ``exudyn``, ...) or of
``matrices`` (``deformation``, ``mujoco``, ...); ``{engine}`` is any response source other than
the reference (``linear``). Only the sources given are recorded; nothing assumes a fixed set.

=============================================  =================================================
entity                                          content
=============================================  =================================================
``/timeseries/{q}/{source}``                    coordinate ``q`` (``q1..qn``) [m or rad]
``/timeseries/acceleration/{body}/cg/{source}`` vertical acceleration of ``body`` at its centre
                                                of mass, ``heave'' + cg pitch''`` [m/s^2]
``/timeseries/acceleration/{body}/{point}/``    the same at each attachment point of a rigid body
``{source}``                                    (``heave'' + x pitch''``, ``x`` its offset) [m/s^2]
``/errors/{signal}/{engine}``                   ``engine - reference`` on the reference's time
                                                grid (engine interpolated linearly), ``{signal}``
                                                as under ``/timeseries`` [SI unit of the signal]
``/inputs/{u}/{source}``                        road input ``u`` (``u1..um``) as the source
                                                applied it [m]
``/vehicle/{source}/...``                       3D vehicle at <= 100 frames/s: ``road`` (line
                                                strip), ``elements`` (spring-dampers as zigzag
                                                strips), ``axles`` (point-mass bodies as balls),
                                                ``points`` (attachment points), ``{body}`` with a
                                                ``Transform3D`` and its ``box`` (rigid bodies)
``/matrices/{source}/{M,K,S,G,H}``              the five matrices as tensors (rows: coordinates;
                                                columns: coordinates or inputs) [SI]
``/matrix_errors/{source}/{M,K,S,G,H}``         ``|A - A_ref| / max|A_ref|`` against the matrix
                                                reference (``deformation``), as heatmaps [-]
``/report``                                     markdown: the caller's report text, the
                                                verdicts, matrix errors, the modal table
``/provenance``                                 markdown: every recording property, as JSON
=============================================  =================================================

Path parts are escaped with ``rerun.escape_entity_path_part``. Every time-series entity has a
static ``SeriesLines`` (name = source, one colour per source, the same in every view).

3D drawing
----------
``x`` is the model's longitudinal axis (positive rearwards), ``z`` is up. Drawing heights are
nominal, not model data: road at 0, point-mass bodies (axles) at ``AXLE_HEIGHT``, points on
rigid bodies at ``BODY_HEIGHT``. **Vertical motion is exaggerated** by ``vertical_scale``
(default ``DEFAULT_VERTICAL_SCALE``), which is stated in the 3D views' names, on the body
labels, in the report and in the recording properties. The road surface is rebuilt from the
wheels' input histories when the forward ``speed`` is given; otherwise it is the polyline
through the contact points under the wheels, extended flat fore and aft.

Recording properties
--------------------
Everything in ``properties`` (run id, git commit, versions, parameters, seeds, scenario
definitions; nested mappings flattened to dotted names, other values that rerun cannot hold
as JSON text), under the property ``crosscheck``; ``scenario_info`` under ``scenario``; the
recorder's own facts (rerun version, vertical scale, frame rate, sources) under ``recorder``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
import uuid
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from harness.analysis.linear import ModalTable
from harness.analysis.response import Response
from harness.check.compare import ResponseComparison, relative_error
from harness.equations.matrices import MATRIX_NAMES, Matrices
from harness.errors import BadInput
from harness.model.description import BodyKind, Model, Motion

__all__ = [
    "ANIMATION_RATE_HZ",
    "APPLICATION_ID",
    "DEFAULT_VERTICAL_SCALE",
    "TIMELINE",
    "RecordingContents",
    "RecordingInfo",
    "Series",
    "read_back",
    "record_scenario",
]

#: The application id of every recording (the viewer groups recordings by it).
APPLICATION_ID = "crosscheck"
#: The timeline: simulation time as a duration.
TIMELINE = "sim_time"
#: Largest frame rate of the 3D animation [1/s]: enough to follow wheel hop (~12 Hz) by eye,
#: a tenth of the frames of a 1 kHz response.
ANIMATION_RATE_HZ = 100.0
#: Default exaggeration of vertical motion in the 3D views [-]: a few centimetres of body
#: motion against a 3 m wheelbase are invisible unscaled.
DEFAULT_VERTICAL_SCALE = 5.0
#: Nominal drawing heights [m] (not model data): hubs of point-mass bodies and rigid bodies.
AXLE_HEIGHT = 0.35
BODY_HEIGHT = 0.9
#: Drawing sizes [m]: box height and width of a rigid body, axle ball radius, road overhang.
_BOX_HEIGHT = 0.35
_BOX_WIDTH = 0.8
_AXLE_RADIUS = 0.12
_ROAD_OVERHANG = 2.0
_ROAD_SAMPLES = 81
_ZIGZAG_TURNS = 6
_ZIGZAG_WIDTH = 0.06

_COLOURS = {"linear": (230, 230, 230), "deformation": (230, 230, 230),
            "mujoco": (255, 127, 14), "exudyn": (31, 119, 180)}
_SPARE_COLOURS = ((44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
                  (227, 119, 194), (188, 189, 34), (23, 190, 207))


# -- results ----------------------------------------------------------------------------------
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


@dataclasses.dataclass(frozen=True)
class Series:
    """One scalar time series read back from a recording.

    Parameters
    ----------
    t : ndarray, shape (nt,)
        Values of the ``sim_time`` timeline [s], sorted.
    values : ndarray, shape (nt,)
        The scalars, as stored (float64).
    """

    t: np.ndarray
    values: np.ndarray


@dataclasses.dataclass(frozen=True)
class RecordingContents:
    """A recording as rerun's reader sees it (see ``read_back``).

    Parameters
    ----------
    application_id, recording_id : str
    entity_paths : frozenset of str
        Every entity with data, recording properties excluded.
    series : mapping of str to Series
        Every entity with ``Scalars`` on ``sim_time``.
    properties : mapping of str to mapping of str to object
        Recording properties by name (``crosscheck``, ``scenario``, ``recorder``), each a
        mapping of field to value (one-element lists unwrapped).
    texts : mapping of str to str
        Every ``TextDocument`` by entity.
    tensors : mapping of str to ndarray
        Every ``Tensor`` by entity.
    rows : mapping of str to int
        Rows on ``sim_time`` by entity (samples of a series, frames of an animation).
    view_origins : frozenset of str
        The origin of every view of the file's blueprint (empty without one).
    """

    application_id: str
    recording_id: str
    entity_paths: frozenset[str]
    series: Mapping[str, Series]
    properties: Mapping[str, Mapping[str, object]]
    texts: Mapping[str, str]
    tensors: Mapping[str, np.ndarray]
    rows: Mapping[str, int]
    view_origins: frozenset[str]


# -- signals ----------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class _Signal:
    """A linear combination of one response's coordinates, ``sum w_j x_j``.

    ``field`` is ``"q"`` (displacements) or ``"qdd"`` (accelerations).
    """

    path: str
    label: str
    unit: str
    field: str
    weights: Mapping[str, float]

    def of(self, response: Response) -> np.ndarray | None:
        """The signal of ``response``, shape (nt,); None if it lacks a coordinate."""
        index = {name: j for j, name in enumerate(response.coordinates)}
        if any(name not in index for name in self.weights):
            return None
        data = getattr(response, self.field)
        out = np.zeros(len(response.t))
        for name, w in self.weights.items():
            out = out + w * data[:, index[name]]
        return out


def _signals(model: Model) -> tuple[_Signal, ...]:
    """Every coordinate, then the vertical accelerations of each body (see the module doc)."""
    out = [_Signal(_join("timeseries", c.name), f"{c.name}: {c.description or c.name}",
                   c.unit, "q", {c.name: 1.0}) for c in model.coordinates]
    names = {(c.body, c.motion): c.name for c in model.coordinates}
    rigid_first = sorted(model.bodies, key=lambda b: b.kind is not BodyKind.RIGID)
    for body in rigid_first:
        heave = names[(body.name, Motion.HEAVE)]
        places = [("cg", model.evaluate(body.cg, model.values))]
        if body.kind is BodyKind.RIGID:
            places += [(p.name, model.evaluate(p.x, model.values))
                       for p in model.points if p.body == body.name]
        for where, x in places:
            weights = {heave: 1.0}
            if body.kind is BodyKind.RIGID and x != 0.0:
                weights[names[(body.name, Motion.PITCH)]] = x
            out.append(_Signal(_join("timeseries", "acceleration", body.name, where),
                               f"{body.name} at {where} (x = {x:+.3f} m): vertical acceleration",
                               "m/s^2", "qdd", weights))
    return tuple(out)


def _join(*parts: str) -> str:
    return "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


def _colour(source: str, order: Sequence[str]) -> tuple[int, int, int]:
    if source in _COLOURS:
        return _COLOURS[source]
    spare = [s for s in order if s not in _COLOURS]
    return _SPARE_COLOURS[spare.index(source) % len(_SPARE_COLOURS)]


# -- the recorder -----------------------------------------------------------------------------
def record_scenario(path: str | Path, *, scenario_name: str, scenario_info: Mapping,
                    model: Model, responses: Mapping[str, Response],
                    comparisons: Sequence[ResponseComparison],
                    matrices: Mapping[str, Matrices], modal: Mapping[str, ModalTable],
                    report_text: str, properties: Mapping,
                    reference: str = "linear", matrix_reference: str = "deformation",
                    speed: float | None = None,
                    vertical_scale: float = DEFAULT_VERTICAL_SCALE,
                    recording_id: str | None = None) -> RecordingInfo:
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
        Verdicts of the responses, rendered in ``/report``.
    matrices : mapping of str to Matrices
        By source; ``matrices[matrix_reference]`` is the reference of the error heatmaps.
    modal : mapping of str to ModalTable
        Modes by source, rendered as a table in ``/report``.
    report_text : str
        Markdown that opens ``/report``.
    properties : mapping
        What produced the file (run id, git commit, versions, parameters, seeds, scenario
        definitions), JSON-like; recorded as the property ``crosscheck``.
    reference : str
        The key of the reference response (errors are ``engine - reference``).
    matrix_reference : str
        The key of the reference matrices.
    speed : float or None
        Forward speed [m/s]; when None, ``scenario_info["speed_m_s"]`` if present (the key of
        ``Scenario.to_json``). With a speed the 3D road surface is rebuilt from the wheels'
        input histories; without one it is drawn through the contact points only.
    vertical_scale : float
        Exaggeration of vertical motion in the 3D views [-], > 0.
    recording_id : str or None
        The recording id; a random UUID when None.

    Returns
    -------
    RecordingInfo

    Raises
    ------
    BadInput
        For no responses, a non-positive or non-finite ``vertical_scale`` or ``speed``.
    """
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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    recording_id = recording_id or str(uuid.uuid4())
    order = list(dict.fromkeys([*responses, *matrices]))
    signals = _signals(model)
    layout = _Layout(model, tuple(responses), tuple(matrices), reference,
                     matrix_reference, signals, vertical_scale)
    recorder = {"rerun_version": rr.__version__, "timeline": TIMELINE,
                "vertical_scale": vertical_scale, "animation_rate_hz": ANIMATION_RATE_HZ,
                "response_sources": list(responses), "matrix_sources": list(matrices),
                "reference": reference, "matrix_reference": matrix_reference,
                "speed_m_s": speed, "model": model.name, "model_origin": model.origin}
    strict = rr.strict_mode()
    rr.set_strict_mode(True)  # a rerun misuse raises here instead of dropping data
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
    written: set[str] = set()
    try:
        rec.save(path, default_blueprint=layout.blueprint())
        rec.send_recording_name(f"crosscheck {scenario_name}")
        _log_properties(rec, {"crosscheck": properties, "scenario": scenario_info,
                              "recorder": recorder})
        for source, response in responses.items():
            colour = _colour(source, order)
            _log_series(rec, signals, source, response, colour, written)
            _log_inputs(rec, source, response, colour, written)
            _log_vehicle(rec, model, source, response, colour, vertical_scale, speed, written)
        if reference in responses:
            for source, response in responses.items():
                if source != reference:
                    _log_errors(rec, signals, source, response, responses[reference],
                                _colour(source, order), written)
        _log_matrices(rec, matrices, matrix_reference, written)
        _log_text(rec, "/report", _report(scenario_name, report_text, comparisons, matrices,
                                          matrix_reference, modal, vertical_scale), written)
        _log_text(rec, "/provenance", _provenance(properties, scenario_info, recorder), written)
        rec.flush()
    finally:
        rec.disconnect()  # closes the file and writes its footer
        rr.set_strict_mode(strict)
    return RecordingInfo(path, path.stat().st_size, time.perf_counter() - start,
                         tuple(sorted(written)), recording_id)


def _send_scalars(rec: rr.RecordingStream, entity: str, t: np.ndarray, values: np.ndarray,
                  name: str, colour: tuple[int, int, int], written: set[str]) -> None:
    rec.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE, duration=t)],
                     columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))
    rec.log(entity, rr.SeriesLines(colors=[colour], names=[name], widths=[1.5]), static=True)
    written.add(entity)


def _log_series(rec, signals: Sequence[_Signal], source: str, response: Response,
                colour, written: set[str]) -> None:
    """Every coordinate and body acceleration of one source under ``/timeseries``."""
    for signal in signals:
        values = signal.of(response)
        if values is not None:
            _send_scalars(rec, signal.path + _join(source), response.t, values, source, colour,
                          written)


def _log_inputs(rec, source: str, response: Response, colour, written: set[str]) -> None:
    """The road inputs as the source applied them, under ``/inputs``."""
    for k, name in enumerate(response.inputs):
        _send_scalars(rec, _join("inputs", name, source), response.t, response.u[:, k], source,
                      colour, written)


def _log_errors(rec, signals: Sequence[_Signal], source: str, response: Response,
                ref: Response, colour, written: set[str]) -> None:
    """``engine - reference`` on the reference's grid, under ``/errors``."""
    for signal in signals:
        values, ref_values = signal.of(response), signal.of(ref)
        if values is None or ref_values is None:
            continue
        entity = signal.path.replace("/timeseries", "/errors", 1) + _join(source)
        error = np.interp(ref.t, response.t, values) - ref_values
        _send_scalars(rec, entity, ref.t, error, f"{source} - {ref.source}", colour, written)


def _log_matrices(rec, matrices: Mapping[str, Matrices], matrix_reference: str,
                  written: set[str]) -> None:
    """The five matrices of every source, and their relative-error heatmaps."""
    ref = matrices.get(matrix_reference)
    for source, mats in matrices.items():
        for name in MATRIX_NAMES:
            cols = "q" if name in "MKS" else "u"
            dims = [f"row ({', '.join(mats.coordinates)})",
                    f"column ({', '.join(mats.coordinates if cols == 'q' else mats.inputs)})"]
            entity = _join("matrices", source, name)
            rec.log(entity, rr.Tensor(mats.matrix(name), dim_names=dims), static=True)
            written.add(entity)
            if ref is None or source == matrix_reference or not _comparable(mats, ref):
                continue
            entity = _join("matrix_errors", source, name)
            rec.log(entity, rr.Tensor(_relative_error_map(mats.matrix(name), ref.matrix(name)),
                                      dim_names=dims), static=True)
            written.add(entity)


def _comparable(a: Matrices, b: Matrices) -> bool:
    return (a.coordinates, a.inputs) == (b.coordinates, b.inputs)


def _relative_error_map(a: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """``|a - ref| / max|ref|`` entry by entry (absolute if ``ref`` is all zero)."""
    scale = float(np.abs(ref).max()) if ref.size else 0.0
    return np.abs(a - ref) / (scale if scale > 0 else 1.0)


def _log_text(rec, entity: str, text: str, written: set[str]) -> None:
    rec.log(entity, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN), static=True)
    written.add(entity)


# -- properties -------------------------------------------------------------------------------
def _log_properties(rec, groups: Mapping[str, Mapping]) -> None:
    """Each group as one recording property of flattened fields."""
    for name, values in groups.items():
        flat = _flatten(values)
        if flat:
            rec.send_property(name, rr.AnyValues(**flat))


def _flatten(values: Mapping, prefix: str = "") -> dict[str, object]:
    """Nested mappings to dotted names; values rerun cannot hold become JSON text."""
    out: dict[str, object] = {}
    for key, value in values.items():
        name = f"{prefix}{key}"
        if isinstance(value, np.generic):
            value = value.item()
        if value is None:
            continue  # rerun fixes a field's type process-wide: None would clash with numbers
        if isinstance(value, Mapping):
            out.update(_flatten(value, f"{name}."))
        elif isinstance(value, bool | str):
            out[name] = value
        elif isinstance(value, int | float):
            out[name] = float(value)  # one numeric type per field name, for the same reason
        elif (isinstance(value, list | tuple) and value
              and all(isinstance(v, str) for v in value)):
            out[name] = list(value)
        elif (isinstance(value, list | tuple) and value
              and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)):
            out[name] = [float(v) for v in value]
        else:
            out[name] = json.dumps(value, default=str)
    return out


def _provenance(properties: Mapping, scenario_info: Mapping, recorder: Mapping) -> str:
    body = json.dumps({"crosscheck": properties, "scenario": scenario_info,
                       "recorder": recorder}, indent=2, default=str, sort_keys=True)
    return f"# What produced this recording\n\n```json\n{body}\n```\n"


# -- the 3D vehicle ---------------------------------------------------------------------------
def _frames(t: np.ndarray) -> np.ndarray:
    """Indices of the animation frames: every sample, decimated to <= ANIMATION_RATE_HZ."""
    if len(t) < 2:
        return np.arange(len(t))
    step = float(t[1] - t[0])
    stride = max(1, math.ceil(1.0 / (ANIMATION_RATE_HZ * step) - 1e-9))
    return np.arange(0, len(t), stride)


class _Geometry:
    """Where the model's points are drawn, per frame, for one response."""

    def __init__(self, model: Model, response: Response, frames: np.ndarray,
                 scale: float) -> None:
        self.model = model
        self.scale = scale
        index = {name: j for j, name in enumerate(response.coordinates)}
        coords = {(c.body, c.motion): c.name for c in model.coordinates}
        q = response.q[frames]
        self.heave = {b.name: q[:, index[coords[(b.name, Motion.HEAVE)]]] for b in model.bodies}
        self.pitch = {b.name: (q[:, index[coords[(b.name, Motion.PITCH)]]]
                               if b.kind is BodyKind.RIGID else np.zeros(len(frames)))
                      for b in model.bodies}
        u_index = {name: k for k, name in enumerate(response.inputs)}
        self.u = {i.name: response.u[frames, u_index[i.name]] for i in model.inputs}
        self.input_x = {i.name: model.evaluate(i.x, model.values) for i in model.inputs}
        self.body_x = {b.name: model.evaluate(b.x, model.values) for b in model.bodies}

    def point(self, name: str) -> np.ndarray:
        """Drawn positions of a point, shape (nframes, 3)."""
        p = self.model.point(name)
        offset = self.model.evaluate(p.x, self.model.values)
        if p.input is not None:
            x, z = self.input_x[p.input] + offset, self.scale * self.u[p.input]
        else:
            body = self.model.body(p.body)
            x = self.body_x[body.name] + offset
            base = BODY_HEIGHT if body.kind is BodyKind.RIGID else AXLE_HEIGHT
            z = base + self.scale * (self.heave[body.name] + offset * self.pitch[body.name])
        out = np.zeros((len(z), 3))
        out[:, 0], out[:, 2] = x, z
        return out


def _log_vehicle(rec, model: Model, source: str, response: Response, colour,
                 scale: float, speed: float | None, written: set[str]) -> None:
    """The vehicle of one source over time: road, elements, axles, points, rigid bodies."""
    if not (set(model.coordinate_names) <= set(response.coordinates)
            and set(model.input_names) <= set(response.inputs)):
        return  # a source that lacks a coordinate or input cannot be drawn
    frames = _frames(response.t)
    geo = _Geometry(model, response, frames, scale)
    times = [rr.TimeColumn(TIMELINE, duration=response.t[frames])]
    nf = len(frames)
    root = _join("vehicle", source)
    for entity in ("/vehicle", root):
        rec.log(entity, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        written.add(entity)

    road = _road(model, response, frames, scale, speed)
    rec.send_columns(root + "/road", indexes=times,
                     columns=rr.LineStrips3D.columns(strips=list(road)))
    rec.log(root + "/road", rr.LineStrips3D.from_fields(colors=[(120, 120, 120)],
                                                        radii=[0.01]), static=True)
    written.add(root + "/road")

    if model.elements:
        ends = [(geo.point(e.a), geo.point(e.b)) for e in model.elements]
        strips = [_zigzag(a[f], b[f]) for f in range(nf) for a, b in ends]
        rec.send_columns(root + "/elements", indexes=times,
                         columns=rr.LineStrips3D.columns(strips=strips)
                         .partition([len(ends)] * nf))
        rec.log(root + "/elements", rr.LineStrips3D.from_fields(
            colors=[colour], radii=[0.008]), static=True)
        written.add(root + "/elements")

    if model.points:
        pts = np.stack([geo.point(p.name) for p in model.points], axis=1)  # (nf, np, 3)
        rec.send_columns(root + "/points", indexes=times,
                         columns=rr.Points3D.columns(positions=pts.reshape(-1, 3))
                         .partition([len(model.points)] * nf))
        rec.log(root + "/points", rr.Points3D.from_fields(colors=[colour], radii=[0.025]),
                static=True)
        written.add(root + "/points")

    axles = [b for b in model.bodies if b.kind is BodyKind.POINT_MASS]
    if axles:
        pos = np.zeros((nf, len(axles), 3))
        for k, b in enumerate(axles):
            pos[:, k, 0] = geo.body_x[b.name]
            pos[:, k, 2] = AXLE_HEIGHT + scale * geo.heave[b.name]
        rec.send_columns(root + "/axles", indexes=times,
                         columns=rr.Points3D.columns(positions=pos.reshape(-1, 3))
                         .partition([len(axles)] * nf))
        rec.log(root + "/axles", rr.Points3D.from_fields(
            colors=[colour], radii=[_AXLE_RADIUS], labels=[b.name for b in axles],
            show_labels=False), static=True)
        written.add(root + "/axles")

    for body in model.bodies:
        if body.kind is BodyKind.RIGID:
            _log_rigid_body(rec, model, root, body, geo, times, source, colour, scale, written)


def _log_rigid_body(rec, model: Model, root: str, body, geo: _Geometry, times, source: str,
                    colour, scale: float, written: set[str]) -> None:
    """A rigid body: a ``Transform3D`` per frame (heave and pitch) and a static box."""
    entity = root + _join(body.name)
    translation = np.zeros((len(geo.heave[body.name]), 3))
    translation[:, 0] = geo.body_x[body.name]
    translation[:, 2] = BODY_HEIGHT + scale * geo.heave[body.name]
    # A point at offset x rises by x * pitch; a rotation by phi about +y lowers it by
    # x sin(phi): phi = -atan(scale * pitch). Quaternions are xyzw.
    phi = -np.arctan(scale * geo.pitch[body.name])
    quaternion = np.column_stack([np.zeros_like(phi), np.sin(phi / 2), np.zeros_like(phi),
                                  np.cos(phi / 2)])
    rec.send_columns(entity, indexes=times,
                     columns=rr.Transform3D.columns(translation=translation,
                                                    quaternion=quaternion))
    xs = [model.evaluate(p.x, model.values) for p in model.points if p.body == body.name]
    xs = xs or [-0.5, 0.5]
    lo, hi = min(xs) - 0.3, max(xs) + 0.3
    rec.log(entity + "/box", rr.Boxes3D(
        centers=[((lo + hi) / 2, 0.0, _BOX_HEIGHT / 2)],
        half_sizes=[((hi - lo) / 2, _BOX_WIDTH / 2, _BOX_HEIGHT / 2)], colors=[colour],
        labels=[f"{source} {body.name} (vertical motion x{scale:g})"]), static=True)
    written.update({entity, entity + "/box"})


def _zigzag(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A spring drawn from ``a`` to ``b``: straight ends and a zigzag between, shape (k, 3)."""
    n = 2 * _ZIGZAG_TURNS
    s = np.concatenate([[0.0], np.linspace(0.2, 0.8, n + 1), [1.0]])
    pts = a[None, :] + s[:, None] * (b - a)[None, :]
    k = np.arange(n + 1)
    side = np.where((k == 0) | (k == n), 0.0, _ZIGZAG_WIDTH * (-1.0) ** (k + 1))
    pts[1:-1, 0] += side
    return pts


def _road(model: Model, response: Response, frames: np.ndarray, scale: float,
          speed: float | None) -> np.ndarray:
    """The road surface under the vehicle per frame, shape (nframes, k, 3)."""
    u_index = {name: k for k, name in enumerate(response.inputs)}
    wheels = sorted((model.evaluate(i.x, model.values), u_index[i.name])
                    for i in model.inputs if i.name in u_index)
    xs_all = [x for x, _ in wheels] or [0.0]
    x = np.union1d(np.linspace(min(xs_all) - _ROAD_OVERHANG, max(xs_all) + _ROAD_OVERHANG,
                               _ROAD_SAMPLES), xs_all)  # through every contact point
    t = response.t[frames]
    z = np.zeros((len(frames), len(x)))
    if wheels and speed is not None:
        # The road point now at x passed (or will pass) wheel k at t - (x - x_k) / v; take the
        # nearest wheel whose history covers that time.
        best = np.full(z.shape, np.inf)
        for xk, k in wheels:
            tau = t[:, None] - (x[None, :] - xk) / speed
            covered = (tau >= response.t[0]) & (tau <= response.t[-1])
            dist = np.where(covered, np.abs(x - xk)[None, :], np.inf)
            take = dist < best
            z = np.where(take, np.interp(tau, response.t, response.u[:, k]), z)
            best = np.where(take, dist, best)
    elif wheels:
        xk = np.array([xw for xw, _ in wheels])
        uk = response.u[frames][:, [k for _, k in wheels]]
        z = np.stack([np.interp(x, xk, row) for row in uk])
    out = np.zeros((len(frames), len(x), 3))
    out[:, :, 0] = x[None, :]
    out[:, :, 2] = scale * z
    return out


# -- the report -------------------------------------------------------------------------------
def _report(scenario: str, report_text: str, comparisons: Sequence[ResponseComparison],
            matrices: Mapping[str, Matrices], matrix_reference: str,
            modal: Mapping[str, ModalTable], scale: float) -> str:
    parts = [report_text.rstrip(), "", f"# Recording of scenario `{scenario}`", "",
             f"3D views: vertical motion exaggerated **x{scale:g}**; drawing heights are "
             "nominal. Errors are `engine - reference` on the reference's grid.", ""]
    parts += _verdict_table(comparisons)
    parts += _matrix_table(matrices, matrix_reference)
    parts += _modal_table(modal)
    return "\n".join(parts) + "\n"


def _verdict_table(comparisons: Sequence[ResponseComparison]) -> list[str]:
    if not comparisons:
        return ["## Response verdicts", "", "(none)", ""]
    rows = ["## Response verdicts", "",
            "| scenario | source | reference | integrator | dt [s] | worst peak-norm. error "
            "| tolerance | verdict |", "|---|---|---|---|---|---|---|---|"]
    for c in comparisons:
        tol = f"{c.tolerance.name} = {c.tolerance.value:.3g}" if c.tolerance else "(informative)"
        rows.append(f"| {c.scenario} | {c.source} | {c.reference} | {c.integrator} | "
                    f"{c.dt:.3g} | {c.worst:.3e} | {tol} | **{c.verdict.value}** "
                    f"{c.message} |")
    return [*rows, ""]


def _matrix_table(matrices: Mapping[str, Matrices], matrix_reference: str) -> list[str]:
    ref = matrices.get(matrix_reference)
    others = [s for s in matrices if s != matrix_reference]
    if ref is None or not others:
        return []
    rows = [f"## Matrices: max|A - A_{matrix_reference}| / max|A_{matrix_reference}|", "",
            "| source | " + " | ".join(MATRIX_NAMES) + " |",
            "|---|" + "---|" * len(MATRIX_NAMES)]
    for source in others:
        if not _comparable(matrices[source], ref):
            rows.append(f"| {source} | " + " | ".join("n/a" for _ in MATRIX_NAMES) + " |")
            continue
        errs = [relative_error(matrices[source].matrix(n), ref.matrix(n)) for n in MATRIX_NAMES]
        rows.append(f"| {source} | " + " | ".join(f"{e:.2e}" for e in errs) + " |")
    return [*rows, ""]


def _modal_table(modal: Mapping[str, ModalTable]) -> list[str]:
    if not modal:
        return []
    sources = list(modal)
    rows = ["## Modes: undamped frequency [Hz] / damping ratio [-]", "",
            "| mode | dominant coordinate | " + " | ".join(sources) + " |",
            "|---|---|" + "---|" * len(sources)]
    first = modal[sources[0]]
    count = max(len(t.modes) for t in modal.values())
    for k in range(count):
        dominant = ""
        if k < len(first.modes):
            dominant = first.coordinates[int(np.argmax(np.abs(first.modes[k].shape)))]
        cells = []
        for s in sources:
            modes = modal[s].modes
            cells.append(f"{modes[k].frequency_hz:.4f} / {modes[k].damping_ratio:.4f}"
                         if k < len(modes) else "-")
        rows.append(f"| {k + 1} | {dominant} | " + " | ".join(cells) + " |")
    return [*rows, ""]


# -- the blueprint ----------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class _Layout:
    """The default blueprint of a recording (see ``blueprint``)."""

    model: Model
    responses: tuple[str, ...]
    matrix_sources: tuple[str, ...]
    reference: str
    matrix_reference: str
    signals: tuple[_Signal, ...]
    scale: float

    def blueprint(self) -> rrb.Blueprint:
        """Tabs: overview, signals, errors, road inputs, vehicle, matrices, their errors, report."""
        tabs = [self._overview(), self._signal_grid("Signals", "timeseries", "")]
        if self._has_errors():
            tabs.append(self._signal_grid(f"Errors (engine - {self.reference})", "errors",
                                          "error: "))
        inputs = [rrb.TimeSeriesView(origin=_join("inputs", i.name),
                                     name=f"{i.name} [m]: {i.description or i.name}")
                  for i in self.model.inputs]
        tabs += [rrb.Grid(*inputs, name="Road inputs"), self._vehicle(), *self._matrix_tabs(),
                 rrb.Horizontal(rrb.TextDocumentView(origin="/report", name="Report"),
                                rrb.TextDocumentView(origin="/provenance", name="Provenance"),
                                column_shares=[3, 2], name="Report")]
        return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=0),
                             rrb.TimePanel(timeline=TIMELINE),
                             collapse_panels=False)

    def _has_errors(self) -> bool:
        return self.reference in self.responses and len(self.responses) > 1

    def _eye(self) -> rrb.EyeControls3D:
        """A camera from the vehicle's left side (-y), slightly above, on the wheelbase."""
        xs = [self.model.evaluate(i.x, self.model.values) for i in self.model.inputs] or [0.0]
        mid, span = (min(xs) + max(xs)) / 2, max(xs) - min(xs) + 2 * _ROAD_OVERHANG
        return rrb.EyeControls3D(position=[mid, -1.2 * span, 0.3 * span],
                                 look_target=[mid, 0.0, BODY_HEIGHT / 2], eye_up=[0.0, 0.0, 1.0])

    def _vehicle_views(self) -> list[rrb.Spatial3DView]:
        return [rrb.Spatial3DView(origin=_join("vehicle", s), eye_controls=self._eye(),
                                  name=f"{s} (vertical motion x{self.scale:g})")
                for s in self.responses]

    def _overview(self):
        accel = [s for s in self.signals if s.field == "qdd"]
        focus = accel[0] if accel else self.signals[0]
        lower = [rrb.TimeSeriesView(origin=focus.path, name=f"{focus.label} [{focus.unit}]")]
        if self._has_errors():
            lower.append(rrb.TimeSeriesView(
                origin=focus.path.replace("/timeseries", "/errors", 1),
                name=f"error: {focus.label} [{focus.unit}]"))
        lower.append(rrb.TextDocumentView(origin="/report", name="Report"))
        return rrb.Vertical(rrb.Horizontal(*self._vehicle_views()), rrb.Horizontal(*lower),
                            row_shares=[3, 2], name="Overview")

    def _signal_grid(self, name: str, root: str, prefix: str) -> rrb.Grid:
        return rrb.Grid(*[rrb.TimeSeriesView(origin=s.path.replace("/timeseries", f"/{root}", 1),
                                             name=f"{prefix}{s.label} [{s.unit}]")
                          for s in self.signals], name=name)

    def _vehicle(self):
        overlaid = rrb.Spatial3DView(origin="/vehicle", eye_controls=self._eye(),
                                     name=f"all sources overlaid (vertical motion "
                                          f"x{self.scale:g})")
        return rrb.Vertical(rrb.Horizontal(*self._vehicle_views()), overlaid, name="Vehicle")

    def _matrix_tabs(self) -> list:
        def grid(root: str, source: str):
            return rrb.Grid(*[rrb.TensorView(origin=_join(root, source, n), name=f"{source} {n}")
                              for n in MATRIX_NAMES], grid_columns=3, name=source)

        tabs = [rrb.Tabs(*[grid("matrices", s) for s in self.matrix_sources], name="Matrices")]
        others = [s for s in self.matrix_sources if s != self.matrix_reference]
        if others and self.matrix_reference in self.matrix_sources:
            tabs.append(rrb.Tabs(*[grid("matrix_errors", s) for s in others],
                                 name=f"Matrix errors vs {self.matrix_reference}"))
        return tabs


def _without_properties(items: Iterable[str]) -> frozenset[str]:
    return frozenset(e for e in items if not e.startswith("/__properties"))


# -- reading back -----------------------------------------------------------------------------
def read_back(path: str | Path) -> RecordingContents:
    """Read a recording with rerun's own reader (``rerun.chunk.RrdReader``).

    Parameters
    ----------
    path : str or Path
        An ``.rrd`` file written by ``record_scenario``.

    Returns
    -------
    RecordingContents
        Entity paths, the scalar series on ``sim_time`` (times converted from integer
        nanoseconds to seconds), the recording properties, the text documents and tensors.
    """
    reader = rr.chunk.RrdReader(str(path))
    store = reader.recordings()[0]
    pieces: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    properties: dict[str, dict[str, object]] = {}
    texts: dict[str, str] = {}
    tensors: dict[str, np.ndarray] = {}
    entities: set[str] = set()
    rows: dict[str, int] = {}
    for chunk in reader.stream(store=store):
        entity, batch = chunk.entity_path, chunk.to_record_batch()
        names = batch.schema.names
        if entity.startswith("/__properties/"):
            fields = properties.setdefault(entity.removeprefix("/__properties/"), {})
            for name in names:
                if name.startswith("rerun.controls."):
                    continue
                value = batch.column(name).to_pylist()[0]
                fields[name] = value[0] if isinstance(value, list) and len(value) == 1 else value
            continue
        entities.add(entity)
        if TIMELINE in names:
            rows[entity] = rows.get(entity, 0) + batch.num_rows
        if "Scalars:scalars" in names and TIMELINE in names:
            t = batch.column(TIMELINE).cast("int64").to_numpy() * 1e-9
            values = batch.column("Scalars:scalars").flatten().to_numpy(zero_copy_only=False)
            pieces.setdefault(entity, []).append((t, values))
        if "TextDocument:text" in names:
            texts[entity] = batch.column("TextDocument:text").to_pylist()[-1][0]
        if "Tensor:data" in names:
            data = batch.column("Tensor:data").to_pylist()[-1][0]
            tensors[entity] = np.array(data["buffer"]).reshape(data["shape"])
    series = {}
    for entity, parts in pieces.items():
        t = np.concatenate([p[0] for p in parts])
        v = np.concatenate([p[1] for p in parts])
        order = np.argsort(t, kind="stable")
        series[entity] = Series(t[order], v[order])
    return RecordingContents(store.application_id, store.recording_id,
                             _without_properties(entities), series, properties, texts, tensors,
                             rows, _view_origins(reader))


def _view_origins(reader) -> frozenset[str]:
    origins: set[str] = set()
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            if "ViewBlueprint:space_origin" in batch.schema.names:
                for value in batch.column("ViewBlueprint:space_origin").to_pylist():
                    origins.update(value or ())
    return frozenset(origins)
