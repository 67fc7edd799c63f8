"""Rerun recordings of one cross-check scenario, with a ready layout; the only rerun importer.

Logging is a sink: ``record_scenario`` takes the harness's result objects (``Model``,
``Response``, ``ResponseComparison``, ``Matrices``, ``MatrixComparison``, ``ModalTable``) and
writes one ``.rrd`` file with no viewer and a default blueprint, so that ``rerun FILE.rrd``
opens ready to read. It draws what the comparisons hold and computes no metric.
``read_back`` reads a file with rerun's own reader for the tests; ``open_as_viewer`` opens it
the way the viewer does (its catalog route); ``crosscheck screenshot`` photographs every tab in
the real viewer (``screenshot``).

Modules: ``writer`` (``record_scenario``), ``series`` (the series as float32 columns, one
struct per time grid, their line styles as data), ``signals`` (what is plotted, colours,
display units), ``vehicle`` (the 3D drawing), ``matrices`` (the matrices, one stacked tensor),
``layout`` (the blueprint), ``tables`` (the Report's markdown), ``properties``
(recording properties), ``diagrams`` (log-log diagrams as 2D views), ``studies`` (the
Work-precision tab and ``frequency.rrd``, ``record_frequency``), ``reader``, ``screenshot``.

Size: every entity of the data and every view of the blueprint costs a chunk of a few kB
(its schema, and a row of the file's chunk index) whatever it holds, so both are few: one
struct entity per time grid, one tensor of every source's matrices, a view per
quantity, line styles in the data.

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
                                                engine, as the comparison holds it); lines that
                                                float32 cannot tell apart are one, named
                                                ``linear = mujoco``; ``tolerance:values``:
                                                ``.errors.{q}`` +- each engine's tolerance x
                                                the reference's peak at the grid's ends
                                                (hidden until clicked); static:
                                                ``series:names``/``colors``/``widths``/
                                                ``visible`` (each line's style, mapped by the
                                                views)
``/series/{source}``                            the same for sources on another grid (named by
                                                the first of them)
``/vehicle/road``                               the road, from the reference, <= 50 frames/s,
                                                through its bends only
``/vehicle/{source}/...``                       3D vehicle at <= 50 frames/s: ``elements``
                                                (springs, straight), ``points`` (axles' balls,
                                                attachment points), ``{body}``
                                                (``Transform3D``, and its static box)
``/matrices/all``                               every source's ``[M | K | S | G | H]``, each
                                                matrix over its largest entry, a tensor
                                                ``(source, row, column)``, range +-1 [-]
``/matrices/values``                            markdown: every source's values, by matrix
``/matrix_errors/all``                          ``log10(|A - A_ref| / max|A_ref|)`` of every
                                                engine, ``[M | K | S | G | H]`` side by side,
                                                floor ``ERROR_LOG_FLOOR``
``/matrix_errors/values``                       markdown: those errors, by matrix
``/work_precision``                              the convergence scenario's and bump-10's
                                                (``studies``): each timed study's error against
                                                its CPU time, a log-log diagram (``diagrams``)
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
