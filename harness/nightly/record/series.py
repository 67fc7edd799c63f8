"""The time series of a recording, stored compactly: one struct of float32 columns per time grid.

rerun's ``Scalars`` are float64 and cost a row id, a time and a list offset per sample and
entity (about 2.8 times the raw bytes with one entity per series). Here every series on one time
grid is a field of one nested Arrow struct, ``series:values``, sent once with ``send_columns``
on one shared time column. A field holds what one view plots, one value per source (a
fixed-size list, no offsets): ``.signals.{signal}``, ``.inputs.{input}``,
``.errors.{coordinate}`` (one per engine). A view plots a field with one ``SeriesLines``
visualizer and a component mapping (``Plot.visualizer``, selector ``.signals.q1[]``), rerun's
"plot any scalar" (0.30 and later): each visualizer costs several kB of blueprint, so there is
one per view and grid, not one per line.

Field names are identifiers (the mapping's selector takes no quoted names): ``q1``,
``acceleration_body_cg``. Values are float32 in the display unit their view names: float32's
relative resolution (6e-8) is far below what a plot shows, and errors are stored as they are, so
their relative error to the reference's peak is kept to 1e-7 or better.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping, Sequence

import numpy as np
import pyarrow as pa
import rerun as rr
from rerun.blueprint.encodings import ComponentSourceKind, VisualizerComponentMapping

from harness.errors import BadInput
from harness.nightly.record.layout import TIMELINE

__all__ = ["COMPONENT", "SAME", "SAME_RTOL", "STORED_DTYPE", "STYLE", "TOLERANCE_COMPONENT",
           "Plot", "Table", "key"]

#: The component that holds a grid's series (archetype ``series``, field ``values``).
COMPONENT = "series:values"
#: The component of the tolerance lines: two rows, the first and last time of the reference.
TOLERANCE_COMPONENT = "tolerance:values"
#: How values are stored: float32, whose resolution (2^-24 of the value) is far finer than a
#: plot's (about 1e-3 of its height); halves the bytes of float64.
STORED_DTYPE = np.float32
#: The style components of a grid's static row (``{archetype}:{component}``, each a struct of
#: one list per field, like the values) by the ``SeriesLines`` component each is mapped to.
STYLE = {"names": "names", "colors": "colors", "widths": "widths",
         "visible_series": "visible"}
#: Lines of one field that differ by no more than this, relative to their peak, are one line:
#: one unit in the last place of float32 (2^-23), what storage cannot tell apart anyway.
SAME_RTOL = 2.0 ** -23
#: How the names of lines drawn once are joined (``linear = mujoco``).
SAME = " = "
_NOT_IDENTIFIER = re.compile(r"\W")


def key(text: str) -> str:
    """A field name from ``text``: every character that is not a letter, digit or ``_``
    becomes ``_`` (``acceleration/body/cg`` -> ``acceleration_body_cg``)."""
    out = _NOT_IDENTIFIER.sub("_", text.strip("/"))
    return f"_{out}" if out[:1].isdigit() or not out else out


@dataclasses.dataclass(frozen=True)
class Plot:
    """The lines one view draws from one field: where they are stored and how they look.

    Parameters
    ----------
    entity : str
        The grid's entity (``/series``, or ``/series/{source}`` for a source on its own grid).
    selector : str
        The field, ``.signals.q1[]`` and the like (``[]``: every value of the list).
    names : tuple of str
        Legend entry of each line, in the field's order.
    colours : tuple of tuple of int
        RGB [0..255] of each line.
    widths : tuple of float
        Line widths [points].
    visible : tuple of bool
        Whether each line is drawn before its legend entry is clicked.
    component : str
        The component the field is in.
    """

    entity: str
    selector: str
    names: tuple[str, ...]
    colours: tuple[tuple[int, int, int], ...]
    widths: tuple[float, ...]
    visible: tuple[bool, ...]
    component: str = COMPONENT

    def visualizer(self):
        """A ``SeriesLines`` visualizer that plots this field, its names, colours, widths and
        visibility mapped from the grid's static style row (``STYLE``): in the data, not in
        the blueprint, where they would cost a chunk of several kB per view."""
        archetype = self.component.split(":")[0]
        mappings = [VisualizerComponentMapping(
            target=target, source_kind=ComponentSourceKind.SourceComponent,
            source_component=source, selector=self.selector)
            for target, source in [("Scalars:scalars", self.component),
                                   *((f"SeriesLines:{t}", f"{archetype}:{c}")
                                     for t, c in STYLE.items())]]
        return rr.SeriesLines().visualizer(mappings=mappings)


@dataclasses.dataclass(frozen=True)
class _Column:
    name: str  # legend entry
    values: np.ndarray  # (nt,), stored dtype
    colour: tuple[int, int, int]
    width: float
    visible: bool


@dataclasses.dataclass
class Table:
    """The series of one time grid, gathered column by column, then sent as one struct.

    Parameters
    ----------
    entity : str
        Where it is sent.
    t : ndarray, shape (nt,)
        The grid [s].
    component : str
        ``COMPONENT``, or ``TOLERANCE_COMPONENT`` for the tolerance lines.
    """

    entity: str
    t: np.ndarray
    component: str = COMPONENT
    fields: dict[str, dict[str, list[_Column]]] = dataclasses.field(default_factory=dict)
    units: dict[str, tuple[str, float]] = dataclasses.field(default_factory=dict)
    origins: dict[str, str] = dataclasses.field(default_factory=dict)

    def add(self, group: str, field: str, values: np.ndarray, unit, *, name: str,
            colour: tuple[int, int, int], width: float = 1.5, visible: bool = True) -> None:
        """Store ``unit.factor * values`` (shape (nt,)) as one more line of ``.{group}.{field}``
        (``field`` made an identifier, ``unit`` a ``DisplayUnit``); a line that storage cannot
        tell from one already there is not stored again: that one's name gains `` = {name}``
        (sources applying the same road input, for example).

        Raises BadInput for a shape other than the grid's, or two fields made equal.
        """
        values = np.asarray(values, dtype=np.float64)
        if values.shape != self.t.shape:
            raise BadInput(f"record: {group} {field} {name} has shape {values.shape}, "
                           f"its grid {self.t.shape}")
        columns = self.fields.setdefault(group, {})
        selector = f"{group}.{key(field)}"
        if self.origins.setdefault(selector, field) != field:
            raise BadInput(f"record: {group} {field} and {self.origins[selector]} share the "
                           f"field name {key(field)!r}")
        self.units[selector] = (unit.label, unit.factor)
        stored = (unit.factor * values).astype(STORED_DTYPE)
        lines = columns.setdefault(key(field), [])
        for k, line in enumerate(lines):
            if _same(line.values, stored):  # drawn once, named by both
                lines[k] = dataclasses.replace(line, name=f"{line.name}{SAME}{name}")
                return
        lines.append(_Column(name, stored, colour, width, visible))

    def plot(self, group: str, field: str) -> Plot | None:
        """What a view draws from ``.{group}.{field}`` (None if nothing is stored there)."""
        columns = self.fields.get(group, {}).get(key(field))
        if not columns:
            return None
        return Plot(self.entity, f".{group}.{key(field)}[]", tuple(c.name for c in columns),
                    tuple(c.colour for c in columns), tuple(c.width for c in columns),
                    tuple(c.visible for c in columns), self.component)

    def send(self, rec: rr.RecordingStream) -> None:
        """One ``send_columns`` of every field on the grid; the fields, their line names and
        units as one static row (``field``, ``lines``, ``display_unit``, ``display_factor``)."""
        if not self.fields:
            return
        values = _struct({g: _struct({f: _fixed([c.values for c in cols])
                                      for f, cols in fields.items()})
                          for g, fields in self.fields.items()})
        archetype, component = self.component.split(":")
        rec.send_columns(self.entity, indexes=[rr.TimeColumn(TIMELINE, duration=self.t)],
                         columns=rr.DynamicArchetype.columns(archetype=archetype,
                                                             components={component: values}))
        names = [f"{g}.{f}" for g, fields in self.fields.items() for f in fields]
        lines = ["\t".join(c.name for c in self.fields[n.split(".")[0]][n.split(".")[1]])
                 for n in names]
        style = {"names": (lambda c: c.name, pa.utf8()),
                 "colors": (lambda c: _rgba(c.colour), pa.uint32()),
                 "widths": (lambda c: c.width, pa.float32()),
                 "visible": (lambda c: c.visible, pa.bool_())}
        rec.log(self.entity, rr.DynamicArchetype(archetype, components={
            "field": names, "lines": lines,
            "display_unit": [self.units[n][0] for n in names],
            "display_factor": [self.units[n][1] for n in names],
            **{component: _struct({g: _struct({f: pa.array([[get(c) for c in cols]],
                                                            pa.list_(kind))
                                               for f, cols in fields.items()})
                                   for g, fields in self.fields.items()})
               for component, (get, kind) in style.items()}}), static=True)


def _fixed(columns: Sequence[np.ndarray]) -> pa.FixedSizeListArray:
    """Columns of shape (nt,) as one fixed-size list per row, shape (nt, k)."""
    stacked = np.column_stack(columns)
    return pa.FixedSizeListArray.from_arrays(pa.array(stacked.ravel()), stacked.shape[1])


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether ``a`` and ``b`` agree within ``SAME_RTOL`` of their peak."""
    peak = max(float(np.abs(a).max(initial=0.0)), float(np.abs(b).max(initial=0.0)))
    diff = np.abs(a.astype(np.float64) - b.astype(np.float64)).max(initial=0.0)
    return bool(diff <= SAME_RTOL * peak)


def _rgba(rgb: tuple[int, int, int]) -> int:
    """An opaque colour as rerun packs it, 0xRRGGBBAA."""
    r, g, b = rgb
    return (r << 24) | (g << 16) | (b << 8) | 0xFF


def _struct(fields: Mapping[str, pa.Array]) -> pa.StructArray:
    return pa.StructArray.from_arrays(list(fields.values()), names=list(fields))
