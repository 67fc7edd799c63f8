"""Reading a recording back: with rerun's file reader, and the way the viewer opens it.

``read_back`` uses ``rerun.chunk.RrdReader`` (what the tests compare with what was computed).
``open_as_viewer`` takes the route of ``rerun FILE.rrd``: rerun 0.41's viewer registers a local
file with its own catalog server and loads each segment from it, which fails on files that
``rerun rrd verify`` and ``RrdReader`` accept (recording property names that clash once the
catalog turns ``.`` into ``_``). It needs the ``rerun-sdk[catalog]`` extra.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pyarrow as pa
import rerun as rr

from harness.nightly.record.diagrams import STRETCH_COMPONENT, from_decades
from harness.nightly.record.layout import TIMELINE, without_properties
from harness.nightly.record.series import COMPONENT, SAME, TOLERANCE_COMPONENT

__all__ = ["RecordingContents", "Series", "ViewerOpen", "open_as_viewer", "read_back"]


@dataclasses.dataclass(frozen=True)
class Series:
    """One scalar time series read back from a recording.

    Parameters
    ----------
    t : ndarray, shape (nt,)
        Values of the ``sim_time`` timeline [s], sorted.
    values : ndarray, shape (nt, k)
        The field's lines as stored (float32 widened to float64), in the display unit.
    unit : str
        The display unit (``"mm"``...).
    factor : float
        ``values = factor * SI value`` [-].
    """

    t: np.ndarray
    values: np.ndarray
    unit: str
    factor: float
    names: tuple[str, ...] = ()

    def line(self, name: str) -> np.ndarray:
        """The values of the line ``name``, shape (nt,): its legend entry, or one of the names
        of a line stored once for several (``linear = mujoco``)."""
        return self.values[:, self.index(name)]

    def index(self, name: str) -> int:
        """The column of the line ``name`` (see ``line``); ValueError if none."""
        for k, entry in enumerate(self.names):
            if name == entry or name in entry.split(SAME):
                return k
        raise ValueError(f"no line {name!r} in {self.names}")


@dataclasses.dataclass(frozen=True)
class RecordingContents:
    """A recording as rerun's reader sees it (see ``read_back``).

    Parameters
    ----------
    application_id, recording_id : str
    entity_paths : frozenset of str
        Every entity with data, recording properties excluded.
    series : mapping of str to Series
        Every stored field by entity and name, ``{entity}:{group}.{field}``
        (``/series:signals.q1``, ``/series:errors.q1``, ``/series:inputs.u1``, the tolerance
        lines ``/series:tolerance.errors.q1``), its lines named by their legend entries.
    properties : mapping of str to mapping of str to object
        Recording properties by name (``crosscheck``, ``scenario``, ``recorder``), each a
        mapping of field to value (one-element lists unwrapped).
    texts : mapping of str to str
        Every ``TextDocument`` by entity.
    tensors : mapping of str to ndarray
        Every ``Tensor`` by entity.
    rows : mapping of str to int
        Rows on ``sim_time`` by entity (samples of a grid, frames of an animation).
    view_origins : frozenset of str
        The origin of every view of the file's blueprint (empty without one).
    view_names : frozenset of str
        The title of every view of the file's blueprint.
    tensor_dims : mapping of str to tuple of str
        The dimension names of every ``Tensor`` by entity.
    diagrams : mapping of str to mapping of str to ndarray
        Every log-log diagram (``diagrams.Diagram``) by its root entity (``/work_precision``,
        ``/frequency/gain``...): each curve's points ``(x, y)`` in the diagram's units, shape
        (n, 2), by its label (float32 decades: 1e-6 relative).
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
    view_names: frozenset[str]
    tensor_dims: Mapping[str, tuple[str, ...]] = dataclasses.field(default_factory=dict)
    diagrams: Mapping[str, Mapping[str, np.ndarray]] = dataclasses.field(default_factory=dict)


def _last(batch, name: str) -> list:
    """The last row of a column that holds one (the batcher may merge static rows)."""
    return [v for v in batch.column(name).to_pylist() if v is not None][-1]


def _first(batch, name: str):
    return batch.column(name).to_pylist()[-1][0]


def read_back(path: str | Path) -> RecordingContents:
    """Read a recording with rerun's own reader (``rerun.chunk.RrdReader``).

    Parameters
    ----------
    path : str or Path
        An ``.rrd`` file written by ``record_scenario``.

    Returns
    -------
    RecordingContents
        Times converted from integer nanoseconds to seconds.
    """
    reader = rr.chunk.RrdReader(str(path))
    store = reader.recordings()[0]
    pieces: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    units: dict[str, tuple[str, float]] = {}
    properties: dict[str, dict[str, object]] = {}
    texts: dict[str, str] = {}
    tensors: dict[str, np.ndarray] = {}
    dims: dict[str, tuple[str, ...]] = {}
    entities: set[str] = set()
    rows: dict[str, int] = {}
    diagrams: dict[str, dict[str, np.ndarray]] = {}
    for chunk in reader.stream(store=store):
        entity, batch = chunk.entity_path, chunk.to_record_batch()
        names = batch.schema.names
        if entity.startswith("/__properties/"):
            fields = properties.setdefault(entity.removeprefix("/__properties/"), {})
            for name in names:
                if not name.startswith("rerun.controls."):
                    value = batch.column(name).to_pylist()[0]
                    fields[name] = value[0] if isinstance(value, list) and len(value) == 1 \
                        else value
            continue
        entities.add(entity)
        if TIMELINE in names:
            rows[entity] = rows.get(entity, 0) + batch.num_rows
        for component in (COMPONENT, TOLERANCE_COMPONENT):
            archetype = component.split(":")[0]
            prefix = f"{entity}:" + ("" if component == COMPONENT else f"{archetype}.")
            if component in names and TIMELINE in names:
                t = batch.column(TIMELINE).cast("int64").to_numpy() * 1e-9
                for field, values in _leaves(batch.column(component).flatten(), prefix):
                    pieces.setdefault(field, []).append((t, values))
            if f"{archetype}:field" in names:
                columns = [_last(batch, f"{archetype}:{c}")
                           for c in ("field", "lines", "display_unit", "display_factor")]
                for field, lines, unit, factor in zip(*columns, strict=True):
                    units[prefix + field] = (unit, factor, tuple(lines.split("\t")))
        if f"diagram:{STRETCH_COMPONENT}" in names:
            stretch = _first(batch, f"diagram:{STRETCH_COMPONENT}")
            grid = _first(batch, "diagram:grid_lines")
            curves = diagrams.setdefault(entity, {})
            for label, strip in list(zip(_last(batch, "LineStrips2D:labels"),
                                         _last(batch, "LineStrips2D:strips"),
                                         strict=True))[grid:]:
                curves[label] = from_decades(strip, stretch)
        if "TextDocument:text" in names:
            texts[entity] = _first(batch, "TextDocument:text")
        if "Tensor:data" in names:
            data = _first(batch, "Tensor:data")
            tensors[entity] = np.array(data["buffer"]).reshape(data["shape"])
            dims[entity] = tuple(data["names"] or ())
    series = {}
    for field, parts in pieces.items():
        t = np.concatenate([p[0] for p in parts])
        v = np.concatenate([p[1] for p in parts])
        order = np.argsort(t, kind="stable")
        series[field] = Series(t[order], v[order], *units.get(field, ("", 1.0, ())))
    origins, titles = _views(reader)
    return RecordingContents(store.application_id, store.recording_id,
                             without_properties(entities), series, properties, texts, tensors,
                             rows, origins, titles, dims, diagrams)


def _leaves(array: pa.StructArray, prefix: str):
    """(dotted field name, values (nt, k) as float64) of every fixed-size-list leaf of a
    nested struct."""
    for k, name in enumerate(array.type.names):
        child = array.field(k)
        if pa.types.is_struct(child.type):
            yield from _leaves(child, f"{prefix}{name}.")
        else:
            flat = child.flatten().to_numpy(zero_copy_only=False).astype(np.float64)
            yield f"{prefix}{name}", flat.reshape(len(child), child.type.list_size)


def _views(reader) -> tuple[frozenset[str], frozenset[str]]:
    origins: set[str] = set()
    titles: set[str] = set()
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            for column, into in (("ViewBlueprint:space_origin", origins),
                                 ("ViewBlueprint:display_name", titles)):
                if column in batch.schema.names:
                    for value in batch.column(column).to_pylist():
                        into.update(value or ())
    return frozenset(origins), frozenset(titles)


@dataclasses.dataclass(frozen=True)
class ViewerOpen:
    """What the viewer's catalog route made of a file.

    Parameters
    ----------
    segments : tuple of str
        The segment (recording) ids it found.
    errors : tuple of str
        One line per failure (reading the segment table, or loading a segment); empty when
        every segment loads.
    """

    segments: tuple[str, ...]
    errors: tuple[str, ...]

    @property
    def ok(self) -> bool:
        return bool(self.segments) and not self.errors


def open_as_viewer(path: str | Path) -> ViewerOpen:
    """Open ``path`` the way ``rerun FILE.rrd`` does: through a local catalog server.

    Registers the file with ``rerun.server.Server`` and loads every segment with the
    dataset's ``segment_store``. Needs the ``rerun-sdk[catalog]`` extra.
    """
    from rerun.server import Server  # the catalog extra: only the tests and tools need it

    server = Server(host="127.0.0.1", datasets={"ds": [str(Path(path).resolve())]})
    try:
        dataset = server.client().get_dataset(name="ds")
        try:
            segments = tuple(dataset.segment_ids())
        except Exception as exc:  # noqa: BLE001 - any failure is the finding
            return ViewerOpen((), (_line(exc),))
        errors = []
        for segment in segments:
            try:
                dataset.segment_store(segment)
            except Exception as exc:  # noqa: BLE001
                errors.append(f"segment {segment}: {_line(exc)}")
        return ViewerOpen(segments, tuple(errors))
    finally:
        server.shutdown()


def _line(exc: Exception) -> str:
    return f"{type(exc).__name__}: {' '.join(str(exc).split())[:400]}"
