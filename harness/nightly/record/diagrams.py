"""Log-log diagrams in a recording: the Work-precision and Frequency tabs, as 2D views.

rerun's time series views plot against a timeline only, on linear axes; a diagram of an error
against CPU time or frequency is drawn instead in a 2D view, in decades: the point ``(x, y)``
at ``(s log10 x, -log10 y)`` (a 2D view's y axis points down, so smaller errors sit lower, as
on log-log paper). A 2D view keeps one scale for both axes, so a decade of the abscissa is
stretched by ``s`` (``x_per_decade``, stored beside the curves as ``diagram:x_per_decade``)
to make the diagram about ``ASPECT`` times as wide as high. A grid line at every decade of the
data's span, labelled at the diagram's left and bottom edge, stands for the axes; the view's
title names both quantities and units.

Each diagram is one static entity in one row, whatever it draws (every entity and every chunk
costs a few kB): a ``LineStrips2D`` of the decade lines (the first ``diagram:grid_lines``
strips, unlabelled) and one strip per curve labelled with its legend entry, and a ``Points2D``
of a marker at each measured point and the decades' labels. The decades are a display mapping
of what the caller's results hold; nothing is computed here (``to_decades`` and its inverse
``from_decades`` are the whole mapping, the reader undoes it).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

__all__ = ["CURVE_WIDTH", "BOUND_WIDTH", "Curve", "Diagram", "from_decades", "shade",
           "to_decades"]

#: Line width of a measured curve [points], like an engine's series.
CURVE_WIDTH = 1.5
#: Line width of a bound [points]: thinner than what it bounds, like the tolerance lines.
BOUND_WIDTH = 0.75
#: Radius of a measured point's marker [points]: visible beside a 1.5-point line.
MARKER_RADIUS = 3.0
#: The grid's colour: faint grey, readable on the viewer's dark and light themes.
GRID_COLOUR = (90, 90, 90)
#: Its line width [points].
GRID_WIDTH = 0.5
#: Where a decade's label sits beyond the grid's edge [decades]: clear of the lines, and the
#: abscissa's below the ordinate's lowest (the viewer's label boxes are about half a decade
#: high on a diagram of eight).
LABEL_OFFSET = 0.35
X_LABEL_OFFSET = 0.75
#: The width over the height a diagram is drawn with [-]: a view in a wide window.
ASPECT = 1.6
#: The abscissa's stretch stays within these [-]: a few decades of errors against one or two
#: of CPU time or frequency need about 5; a single point's span is taken as one decade.
STRETCH_RANGE = (1.0, 20.0)
#: The component that holds the stretch.
STRETCH_COMPONENT = "x_per_decade"
#: The view's frame beyond the grid [drawn units]: left, right, top, bottom; room for the
#: ordinate's labels on the left, half a label beyond the right edge's, the abscissa's below.
FRAME_MARGIN = (1.6, 0.8, 0.5, 1.3)


def to_decades(x, y, stretch: float = 1.0) -> np.ndarray:
    """Points ``(x, y)`` (both > 0) as drawn: ``(stretch log10 x, -log10 y)``, (n, 2)."""
    return np.column_stack([stretch * np.log10(np.asarray(x, float)),
                            -np.log10(np.asarray(y, float))])


def from_decades(points, stretch: float = 1.0) -> np.ndarray:
    """The inverse of ``to_decades``: ``(x, y)`` from drawn points, shape (n, 2)."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.column_stack([10.0 ** (p[:, 0] / stretch), 10.0 ** -p[:, 1]])


def _stretch(points: np.ndarray) -> float:
    """The abscissa's stretch for ``points`` in unstretched decades (``ASPECT``)."""
    span = np.ptp(points, axis=0) if len(points) else np.ones(2)
    return float(np.clip(ASPECT * max(span[1], 1.0) / max(span[0], 1.0), *STRETCH_RANGE))


def shade(rgb: tuple[int, int, int], k: int) -> tuple[int, int, int]:
    """The ``k``-th shade of a source's colour (its own, then darker, then lighter, ...), so
    that several integrators of one engine keep the engine's hue."""
    if k == 0:
        return rgb
    target, share = ((0, 0, 0), 0.45) if k % 2 else ((255, 255, 255), 0.45)
    share = min(0.8, share * (1 + (k - 1) // 2))
    return tuple(int(round(c + share * (t - c))) for c, t in zip(rgb, target, strict=True))


@dataclasses.dataclass(frozen=True)
class Curve:
    """One line of a diagram.

    Parameters
    ----------
    label : str
        Its legend entry (shown beside the line).
    x, y : ndarray, shape (n,)
        Its points in the diagram's units; points where either is not finite and positive
        are not drawn (a log axis has no place for them).
    colour : tuple of int
        RGB [0..255].
    width : float
        Line width [points].
    markers : bool
        Whether each point gets a marker (the measured points; not a bound).
    """

    label: str
    x: np.ndarray
    y: np.ndarray
    colour: tuple[int, int, int]
    width: float = CURVE_WIDTH
    markers: bool = True

    def drawn(self, stretch: float = 1.0) -> np.ndarray:
        """The drawable points, in decades, shape (m, 2)."""
        x, y = np.asarray(self.x, float), np.asarray(self.y, float)
        keep = np.isfinite(x) & np.isfinite(y) & (x > 0) & (y > 0)
        return to_decades(x[keep], y[keep], stretch)


@dataclasses.dataclass(frozen=True)
class Diagram:
    """A log-log diagram: its entity, its view's title and its curves.

    Parameters
    ----------
    entity : str
        The root of its two entities (``/work_precision``...).
    title : str
        The view's title: both quantities with units, and which way is which.
    x_unit, y_unit : str
        Units the decade labels carry (``"s"``, ``"Hz"``, ``""`` for a ratio).
    curves : tuple of Curve
    """

    entity: str
    title: str
    x_unit: str
    y_unit: str
    curves: tuple[Curve, ...]

    def _frame(self):
        """The drawable curves and their points (drawn), the stretch and the grid's decades
        ``(x0, x1, y0, y1)`` (drawn ``y``; ``x`` before the stretch); None if nothing."""
        flat = [(c, p) for c in self.curves if len(p := c.drawn())]
        if not flat:
            return None
        stretch = _stretch(np.concatenate([p for _, p in flat]))
        drawn = [(c, c.drawn(stretch)) for c, _ in flat]
        points = np.concatenate([p for _, p in drawn])
        x0 = math.floor(points[:, 0].min() / stretch)
        x1 = max(math.ceil(points[:, 0].max() / stretch), x0 + 1)
        y0 = math.floor(points[:, 1].min())
        y1 = max(math.ceil(points[:, 1].max()), y0 + 1)
        return drawn, stretch, (x0, x1, y0, y1)

    def log(self, rec: rr.RecordingStream, written: set[str]) -> None:
        """Log the curves and the grid, static; their entities into ``written``."""
        frame = self._frame()
        if frame is None:
            return
        drawn, stretch, decades = frame
        lines, ticks, texts = _grid(stretch, decades, self.x_unit, self.y_unit)
        marked = np.concatenate([p for c, p in drawn if c.markers] or [np.zeros((0, 2))])
        marker_colours = [c.colour for c, p in drawn if c.markers for _ in p]
        # one row, so one chunk: the grid and the curves as strips (a grid line has no label),
        # the markers and the decades' labels as points, and the stretch
        rec.log(self.entity, rr.LineStrips2D(
            [*lines, *(p for _, p in drawn)],
            colors=[GRID_COLOUR] * len(lines) + [c.colour for c, _ in drawn],
            labels=[""] * len(lines) + [c.label for c, _ in drawn],
            radii=rr.Radius.ui_points([GRID_WIDTH / 2] * len(lines)
                                      + [c.width / 2 for c, _ in drawn]), show_labels=True),
            rr.Points2D(np.concatenate([marked, ticks]),
                        colors=[*marker_colours, *[GRID_COLOUR] * len(ticks)],
                        labels=[""] * len(marked) + texts,
                        radii=rr.Radius.ui_points([MARKER_RADIUS] * len(marked)
                                                  + [0.0] * len(ticks)), show_labels=True),
            rr.DynamicArchetype("diagram", components={STRETCH_COMPONENT: [stretch],
                                                      "grid_lines": [len(lines)]}),
            static=True)
        written.add(self.entity)

    def view(self) -> rrb.Spatial2DView:
        """Its 2D view, framed on the grid and its labels (the viewer's own framing cuts off
        a wide diagram's right edge)."""
        frame = self._frame()
        if frame is None:
            return rrb.Spatial2DView(origin=self.entity, name=self.title)
        _, stretch, (x0, x1, y0, y1) = frame
        bounds = rrb.VisualBounds2D(
            x_range=[stretch * x0 - FRAME_MARGIN[0], stretch * x1 + FRAME_MARGIN[1]],
            y_range=[y0 - FRAME_MARGIN[2], y1 + FRAME_MARGIN[3]])
        return rrb.Spatial2DView(origin=self.entity, name=self.title, visual_bounds=bounds)


def _decade_text(exponent: int, unit: str) -> str:
    text = f"1e{exponent}" if exponent not in (0, 1) else ("1" if exponent == 0 else "10")
    return f"{text} {unit}".strip()


def _grid(stretch: float, decades: tuple[int, int, int, int], x_unit: str, y_unit: str):
    """The decade lines, their labels' places and texts: the abscissa's below the grid, the
    ordinate's to its left (``-y`` is the ordinate's exponent)."""
    x0, x1, y0, y1 = decades
    xs, ys = range(x0, x1 + 1), range(y0, y1 + 1)
    left, right = stretch * x0, stretch * x1
    lines = [np.array([[stretch * x, y0], [stretch * x, y1]]) for x in xs] + \
        [np.array([[left, y], [right, y]]) for y in ys]
    ticks = np.array([[stretch * x, y1 + X_LABEL_OFFSET] for x in xs]
                     + [[left - LABEL_OFFSET * ASPECT, y] for y in ys], dtype=float)
    texts = [_decade_text(x, x_unit) for x in xs] + [_decade_text(-y, y_unit) for y in ys]
    return lines, ticks, texts
