"""The default blueprint of a recording: what ``rerun FILE.rrd`` shows when it opens.

Tabs: Overview (every source's vehicle overlaid, each engine's error per coordinate),
Coordinates, Accelerations, Road inputs, Matrices, Matrix errors, Work-precision (the
convergence scenario's and bump-10's recordings, ``studies``), Report (few views per tab: the
viewer labels its y axis in steps of a power of ten, and a short plot shows only "0"). The side
panels start collapsed (the views get the whole window; a click on the panel buttons at the top
right opens them), legends sit in the viewer's default bottom-right corner (the bumps are at
the start of each scenario, and the responses have settled near zero, mid-plot, at its end),
every view title names its quantity and unit, and error views are titled as errors.

Every view and view property is an entity of the blueprint, a chunk of a few kB in the file
whatever it holds: views are few, line styles are data (``series.STYLE``), and no property is
set that the viewer's default gives.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import rerun as rr
import rerun.blueprint as rrb

from harness.model.description import Model
from harness.nightly.record.matrices import (
    ERRORS_ENTITY,
    MATRICES_ROOT,
    MATRIX_ERRORS_ROOT,
    VALUES_ENTITY,
)
from harness.nightly.record.signals import Signal, join
from harness.nightly.record.vehicle import BODY_HEIGHT, view_span

__all__ = ["SERIES_ROOT", "TIMELINE", "Layout", "without_properties"]

#: The timeline: simulation time as a duration.
TIMELINE = "sim_time"
#: The entity of the reference's time grid (``series``); a source on its own grid is a child.
SERIES_ROOT = "/series"
#: Colour maps of the heatmaps: diverging for signed entries (zero in the middle of a
#: symmetric range), sequential for log10 errors.
_SIGNED = rr.components.Colormap.CyanToYellow
_ERROR = rr.components.Colormap.Viridis
#: A stacked matrix ``(source, row, column)`` is drawn row by column, the source on a slider
#: (the viewer would otherwise take the two longest dimensions, the sources among them).
_SLICE = rrb.TensorSliceSelection(
    width=2, height=1, indices=[rr.components.TensorDimensionIndexSelection(dimension=0, index=0)],
    slider=[0])


@dataclasses.dataclass(frozen=True)
class Layout:
    """What the blueprint shows.

    Parameters
    ----------
    model : Model
    responses : tuple of str
        Response sources recorded, the reference first.
    matrix_sources : tuple of str
        Matrix sources recorded, the reference first.
    reference, matrix_reference : str
    signals : tuple of Signal
    error_units : mapping of str to str
        Display unit of each ``/errors/{q}`` view that has data.
    units : mapping of str to str
        Display unit of each ``/timeseries/...`` and ``/inputs/{u}`` view.
    scale : float
        Vertical exaggeration of the 3D views [-].
    plots : mapping of str to tuple of Plot
        What each time-series view draws, by the key of its units (``/timeseries/...``,
        ``/inputs/{u}``, ``/errors/{q}``): one ``series.Plot`` per time grid.
    tabs : tuple of rrb.Container
        Further tabs (the study's Work-precision), placed before the Report.
    """

    model: Model
    responses: tuple[str, ...]
    matrix_sources: tuple[str, ...]
    reference: str
    matrix_reference: str
    signals: tuple[Signal, ...]
    error_units: Mapping[str, str]
    units: Mapping[str, str]
    scale: float
    plots: Mapping[str, tuple] = dataclasses.field(default_factory=dict)
    tabs: tuple = ()

    def blueprint(self) -> rrb.Blueprint:
        """The tabs, with the blueprint and selection panels collapsed."""
        tabs = [self._overview(),
                rrb.Grid(*[self._series(s) for s in self.signals if s.field == "q"],
                         name="Coordinates"),
                rrb.Grid(*[self._series(s) for s in self.signals if s.field == "qdd"],
                         name="Accelerations")]
        tabs += [rrb.Grid(*[self._plot(
                     join("inputs", i.name), f"road input {i.name} {i.description or ''} "
                     f"[{self.units.get(join('inputs', i.name), 'm')}]")
                     for i in self.model.inputs], name="Road inputs"),
                 *self._matrix_tabs(), *self.tabs,
                 rrb.Horizontal(rrb.TextDocumentView(origin="/report", name="Report"),
                                rrb.TextDocumentView(origin="/provenance", name="Provenance"),
                                column_shares=[3, 2], name="Report")]
        return rrb.Blueprint(rrb.Tabs(*tabs, active_tab=0),
                             rrb.BlueprintPanel(state=rrb.PanelState.Collapsed),
                             rrb.SelectionPanel(state=rrb.PanelState.Collapsed),
                             rrb.TimePanel(timeline=TIMELINE, state=rrb.PanelState.Collapsed))

    def _plot(self, view: str, name: str) -> rrb.TimeSeriesView:
        """A time-series view of the plots of ``view``, each drawn from its field."""
        overrides: dict[str, list] = {}
        for plot in self.plots.get(view, ()):
            overrides.setdefault(plot.entity, []).append(plot.visualizer())
        # only the entities drawn: the viewer would plot another grid's fields on its own
        return rrb.TimeSeriesView(origin=SERIES_ROOT, contents=list(overrides) or [SERIES_ROOT],
                                  name=name, overrides=overrides)

    def _series(self, signal: Signal) -> rrb.TimeSeriesView:
        unit = self.units.get(signal.path, signal.unit)
        return self._plot(signal.path, f"{signal.label} [{unit}]")

    def _error_views(self) -> list[rrb.TimeSeriesView]:
        out = []
        for s in self.signals:
            path = s.path.replace("/timeseries", "/errors", 1)
            if path in self.error_units:
                out.append(self._plot(path, f"ERROR of {s.label} vs {self.reference} "
                                            f"[{self.error_units[path]}]"))
        return out

    def _eye(self) -> rrb.EyeControls3D:
        """From the vehicle's right side (-y), a little above, framing the wheelbase."""
        rear, front = view_span(self.model)
        mid, span = (rear + front) / 2, front - rear + 2.0
        return rrb.EyeControls3D(position=[mid, -0.95 * span, 0.55 * BODY_HEIGHT + 0.15 * span],
                                 look_target=[mid, 0.0, 0.55 * BODY_HEIGHT],
                                 eye_up=[0.0, 0.0, 1.0])

    def _overlaid(self) -> rrb.Spatial3DView:
        return rrb.Spatial3DView(origin="/vehicle", eye_controls=self._eye(),
                                 name=f"all sources overlaid: 3D, x to the front, "
                                      f"vertical x{self.scale:g}")

    def _overview(self) -> rrb.Container:
        """Every source's vehicle overlaid above, each engine's error per coordinate below:
        what the recording is about, at a glance (the verdicts are the Report tab's: its
        eight-column table does not fit a third of the window).

        A view is shown once (each costs about 10 kB of every file, whatever it draws): the
        errors are this tab's, not a tab of their own. One source's vehicle alone: hide the
        others (each is an entity, ``/vehicle/{source}``, with its eye in the blueprint
        panel); a view per source would cost 40 kB of every file and show nothing the overlay
        does not."""
        errors = self._error_views()
        if not errors:  # the reference alone
            return rrb.Vertical(self._overlaid(), name="Overview")
        # a square grid: a row of four would cut the units off the ends of their titles
        grid = rrb.Grid(*errors, grid_columns=math.ceil(math.sqrt(len(errors))))
        return rrb.Vertical(self._overlaid(), grid, row_shares=[1, 2], name="Overview")

    def _matrix_tabs(self) -> list[rrb.Horizontal]:
        """The values and one heatmap of each source's five matrices side by side (each over
        its largest entry), the source on a slider; the errors against the matrix reference
        and one heatmap of each engine's five, side by side."""
        def tab(root: str, view: rrb.TensorView, name: str) -> rrb.Horizontal:
            text = rrb.TextDocumentView(origin=f"{root}/values", name=f"{name}: values")
            return rrb.Horizontal(text, view, column_shares=[2, 3], name=name)

        if not self.matrix_sources:
            return []
        tabs = [tab(MATRICES_ROOT, rrb.TensorView(
            origin=f"{MATRICES_ROOT}/{VALUES_ENTITY}",
            scalar_mapping=rrb.TensorScalarMapping(colormap=_SIGNED), slice_selection=_SLICE,
            name="each source (slider), M | K | S | G | H, each over its largest entry, "
                 "blue < 0 < yellow"), "Matrices")]
        ref = self.matrix_reference
        if ref in self.matrix_sources and any(s != ref for s in self.matrix_sources):
            tabs.append(tab(MATRIX_ERRORS_ROOT, rrb.TensorView(
                origin=f"{MATRIX_ERRORS_ROOT}/{ERRORS_ENTITY}",
                scalar_mapping=rrb.TensorScalarMapping(colormap=_ERROR), slice_selection=_SLICE,
                name="ERROR of each engine (slider), M | K | S | G | H, log10 of relative"),
                f"Matrix errors vs {ref}"))
        return tabs


def without_properties(items) -> frozenset[str]:
    """Entity paths, recording properties left out."""
    return frozenset(e for e in items if not e.startswith("/__properties"))

