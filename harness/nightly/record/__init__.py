"""Rerun recordings of one cross-check scenario, with a ready layout; the only rerun importer.

Logging is a sink: ``record_scenario`` takes the harness's result objects (``Model``,
``Response``, ``ResponseComparison``, ``Matrices``, ``MatrixComparison``, ``ModalTable``) and
writes one ``.rrd`` file with no viewer and a default blueprint, so that ``rerun FILE.rrd``
opens ready to read. It draws what the comparisons hold and computes no metric.
``read_back`` reads a file with rerun's own reader for the tests; ``open_as_viewer`` opens it
the way the viewer does (its catalog route); ``crosscheck screenshot`` photographs every tab in
the real viewer (``screenshot``).

Modules: ``writer`` (``record_scenario``), ``series`` (the series as float32 columns, one
struct per time grid), ``signals`` (what is plotted, colours, display units), ``vehicle`` (the 3D
drawing), ``layout`` (the blueprint), ``tables`` (the Report's markdown), ``properties``
(recording properties), ``reader``, ``screenshot``.

Timeline
--------
``sim_time``: simulation time, a duration [s] (integer nanoseconds). Every series and every
animation frame is sent on it with ``send_columns``; the rest is static.

Entity layout
-------------
``{source}`` is a key of ``responses`` (``linear``, ``mujoco``, ``exudyn``, ...) or of
``matrices`` (``deformation``, ``mujoco``, ...); ``{engine}`` a source compared against the
reference. Only the sources given are recorded. Every series is stored in float32 in the display
unit its view title names (the static ``series:field``/``display_unit``/``display_factor``
rows say which, ``series:lines`` names each field's lines).

==============================================  ================================================
entity                                          content
==============================================  ================================================
``/series``                                     ``series:values``, every series on the
                                                reference's grid, one row per sample: the
                                                fields ``.signals.{q}`` (coordinate ``q``),
                                                ``.signals.acceleration_{body}_{where}``
                                                (``heave'' + x pitch''`` at ``cg`` or an
                                                attachment point), ``.inputs.{u}`` (road input
                                                as each source applied it), each a fixed-size
                                                list of one value per source, and
                                                ``.errors.{q}`` (``engine - reference`` per
                                                engine, as the comparison holds it);
                                                ``tolerance:values``: ``.errors.{q}`` +- each
                                                engine's tolerance x the reference's peak at
                                                the grid's ends (hidden until clicked)
``/series/{source}``                            the same for sources on another grid (named by
                                                the first of them)
``/vehicle/road``                               the road, from the reference, <= 50 frames/s
``/vehicle/{source}/...``                       3D vehicle at <= 50 frames/s: ``elements``
                                                (springs), ``axles``, ``points``, ``{body}``
                                                (``Transform3D``) and its ``box``
``/matrices/{source}/{M,K,S,G,H}``              the matrices as tensors, range +-max|A| [SI]
``/matrices/{source}/values``                   markdown: their values
``/matrix_errors/{engine}/{M,K,S,G,H}``         ``log10(|A - A_ref| / max|A_ref|)`` from the
                                                matrix comparison, floor ``ERROR_LOG_FLOOR``
``/report``                                     markdown: the caller's text, verdicts, matrix
                                                errors, modes
``/provenance``                                 markdown: every recording property, as JSON
==============================================  ================================================

3D drawing: x to the front (the model's x, positive rearwards, negated), z up, vertical motion
exaggerated by ``vertical_scale`` (stated in the view titles and the properties). Recording
properties: the caller's ``properties`` under ``crosscheck``, ``scenario_info`` under
``scenario``, the recorder's own facts under ``recorder``.
"""

from harness.nightly.record.layout import TIMELINE
from harness.nightly.record.reader import (
    RecordingContents,
    Series,
    ViewerOpen,
    open_as_viewer,
    read_back,
)
from harness.nightly.record.vehicle import ANIMATION_RATE_HZ
from harness.nightly.record.writer import (
    APPLICATION_ID,
    DEFAULT_VERTICAL_SCALE,
    RecordingInfo,
    record_scenario,
)

__all__ = [
    "ANIMATION_RATE_HZ",
    "APPLICATION_ID",
    "DEFAULT_VERTICAL_SCALE",
    "TIMELINE",
    "RecordingContents",
    "RecordingInfo",
    "Series",
    "ViewerOpen",
    "open_as_viewer",
    "read_back",
    "record_scenario",
]
