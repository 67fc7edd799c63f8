"""Rerun recordings: written, verified by rerun's CLI, read back equal to what was computed.

The recordings are read back with rerun's own reader (``record.read_back`` wraps
``rerun.chunk.RrdReader``) and checked by ``rerun rrd verify``; ``test_record_viewer.py`` opens
them the way the viewer does. The responses are exact (``exact_response``) on the default
vehicle; the "engines" are exact responses of slightly perturbed matrices on a coarser grid,
renamed, so that the errors and their interpolation onto the reference grid are exercised
without running an engine.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from recording_case import SCENARIO, Case, record_case

from harness.analysis.linear import exact_response, modes
from harness.check.compare import Tolerance
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.model.zoo import load_vehicle
from harness.nightly import record, verdicts
from harness.nightly.record import vehicle
from harness.nightly.record.writer import ERROR_LOG_FLOOR
from harness.nightly.units import DisplayUnit, display_unit
from harness.testing import assert_close

#: sim_time is stored as integer nanoseconds, the SDK truncating the float seconds it is given:
#: one quantum (1e-9 s) plus the float64 round-off of k * dt, relative to the 3 s duration.
TIME = Tolerance("TIME_RTOL", 1.5e-9 / 3.0, "one nanosecond quantum of the timeline over 3 s")
#: Signals the test forms on its own (heave'' + x pitch'', engine - reference) may differ from
#: the recorder's by the round-off of one multiply-add and one interpolation.
DERIVED = Tolerance("DERIVED_RTOL", 1e-12, "a few float64 roundings of the same arithmetic")
#: Series are stored as float32: half a unit in the last place is 2^-24 (6e-8) of a value, so
#: of the peak; twice that covers the derived round-off above as well.
STORED = Tolerance("STORED_RTOL", 2.0 ** -23, "float32 storage of each series")

@pytest.fixture(scope="module")
def case(tmp_path_factory) -> Case:
    return record_case(tmp_path_factory.mktemp("rrd") / f"{SCENARIO}.rrd", ("mujoco",))


def _acceleration_points(model) -> dict[str, dict[str, float]]:
    """Entity suffix -> weights over coordinate names, formed from the geometry."""
    out = {}
    for body in model.bodies:
        heave = next(c.name for c in model.coordinates
                     if c.body == body.name and c.motion.value == "heave")
        pitch = next((c.name for c in model.coordinates
                      if c.body == body.name and c.motion.value == "pitch"), None)
        places = {"cg": model.evaluate(body.cg, model.values)}
        if pitch is not None:
            places |= {p.name: model.evaluate(p.x, model.values)
                       for p in model.points if p.body == body.name}
        for where, x in places.items():
            out[f"acceleration/{body.name}/{where}"] = {heave: 1.0} | (
                {pitch: x} if pitch is not None else {})
    return out


def _expected_entities(case: Case) -> set[str]:
    engines = [s for s in case.responses if s != "linear"]
    out = {"/report", "/provenance", "/vehicle", "/vehicle/road", "/series"}
    out |= {f"/series/{engines[0]}"} if engines else set()  # the engines' coarser grid
    for source in case.responses:
        root = f"/vehicle/{source}"
        out |= {f"{root}/elements", f"{root}/points", f"{root}/body"}
    out |= {"/matrices/all", "/matrices/values"}
    out |= {"/matrix_errors/all", "/matrix_errors/values"} if engines else set()
    return out


def _line(case: Case, field: str, name: str):
    """The stored series of the line ``name`` in ``field`` (``signals.q1``...), whichever grid
    holds it: (its Series, its values)."""
    found = [s for k, s in case.contents.series.items()
             if k.split(":", 1)[1] == field and any(name in n.split(" = ") for n in s.names)]
    assert len(found) == 1, f"{field} {name}: {len(found)} series"
    return found[0], found[0].line(name)


def _stored(values) -> np.ndarray:
    """What float32 storage makes of ``values``."""
    return np.asarray(values).astype(np.float32).astype(np.float64)


def _signal(response, weights: dict[str, float], field: str) -> np.ndarray:
    data = getattr(response, field)
    return sum(w * data[:, response.coordinates.index(n)] for n, w in weights.items())


# -- the file ---------------------------------------------------------------------------------
def test_recording_recording_is_written(case):
    assert case.info.path.is_file()
    assert case.info.bytes == case.info.path.stat().st_size > 0
    assert case.info.seconds > 0
    assert case.contents.application_id == record.APPLICATION_ID
    assert case.contents.recording_id == case.info.recording_id


def test_recording_recording_passes_rerun_verify(case):
    cli = Path(sys.executable).with_name("rerun")
    command = str(cli) if cli.exists() else shutil.which("rerun")
    assert command is not None, "the rerun command ships with rerun-sdk"
    done = subprocess.run([command, "rrd", "verify", str(case.info.path)], capture_output=True,
                          text=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr[-2000:]


def test_recording_recording_holds_every_expected_entity(case):
    expected = _expected_entities(case)
    missing = expected - case.contents.entity_paths
    assert not missing, f"missing entities: {sorted(missing)}"
    assert set(case.info.entity_paths) == case.contents.entity_paths
    assert not any("deformation" in d.split()
                   for e, dims in case.contents.tensor_dims.items()
                   if e.startswith("/matrix_errors") for d in dims[:1])
    assert not any("linear - linear" in s.names for s in case.contents.series.values())


# -- the series -------------------------------------------------------------------------------
def test_display_units_read_between_one_and_a_thousand():
    assert display_unit("m", 0.05) == DisplayUnit("mm", 1e3)
    assert display_unit("m", 8e-5) == DisplayUnit("um", 1e6)
    assert display_unit("m/s^2", 81.0) == DisplayUnit("m/s^2", 1.0)
    assert display_unit("rad", 0.0) == DisplayUnit("rad", 1.0)
    for peak in (3e-13, 2e-7, 0.9, 1.0, 999.0, 4e4):
        unit = display_unit("m", peak)
        assert 1.0 <= unit.factor * peak < 1000.0, (peak, unit)


def test_recording_coordinates_and_inputs_read_back_exactly(case):
    for source, response in case.responses.items():
        for j, q in enumerate(response.coordinates):
            series, values = _line(case, f"signals.{q}", source)
            assert_close(f"{source} {q} time", series.t, response.t, TIME)
            peak = max(np.abs(r.q[:, j]).max() for r in case.responses.values())
            unit = case.model.coordinates[j].unit
            assert (series.unit, series.factor) == dataclasses.astuple(display_unit(unit, peak))
            np.testing.assert_array_equal(values, _stored(series.factor * response.q[:, j]),
                                          err_msg=f"{source} {q}")
            assert_close(f"{source} {q}", values / series.factor, response.q[:, j], STORED)
        for k, u in enumerate(response.inputs):
            series, values = _line(case, f"inputs.{u}", source)
            assert series.unit == "mm" and series.factor == 1e3  # a 50 mm bump
            np.testing.assert_array_equal(values, _stored(1e3 * response.u[:, k]),
                                          err_msg=f"{source} {u}")


def test_recording_body_accelerations_read_back(case):
    points = _acceleration_points(case.model)
    assert {"acceleration/body/cg", "acceleration/body/body_front",
            "acceleration/body/body_rear", "acceleration/front_axle/cg"} <= set(points)
    for source, response in case.responses.items():
        for suffix, weights in points.items():
            series, values = _line(case, f"signals.{suffix.replace('/', '_')}", source)
            assert_close(f"{source} {suffix}", values / series.factor,
                         _signal(response, weights, "qdd"), STORED)


def test_recording_errors_are_the_comparisons_on_the_reference_grid(case):
    ref = case.responses["linear"]
    for c in case.comparisons:
        response = case.responses[c.source]
        assert len(response.t) < len(ref.t)  # the fake engine's grid is coarser
        for j, q in enumerate(ref.coordinates):
            series, values = _line(case, f"errors.{q}", f"{c.source} - linear")
            assert_close(f"{c.source} {q} error time", series.t, ref.t, TIME)
            np.testing.assert_array_equal(values, _stored(series.factor * c.errors[:, j]))
            # and the comparison's error is engine - reference, formed here independently
            expected = np.interp(ref.t, response.t, response.q[:, j]) - ref.q[:, j]
            assert_close(f"{c.source} - linear, {q}", values / series.factor, expected, STORED)
            assert 1.0 <= np.abs(values).max() < 1000.0, series.unit


def test_recording_tolerance_lines_are_the_bound_on_the_error(case):
    for c in case.comparisons:
        for j, q in enumerate(case.model.coordinate_names):
            lines, upper = _line(case, f"tolerance.errors.{q}", f"{c.source} +tolerance")
            lower = lines.line(f"{c.source} -tolerance")
            error, _ = _line(case, f"errors.{q}", f"{c.source} - linear")
            bound = c.tolerance.value * np.abs(case.responses["linear"].q[:, j]).max()
            assert lines.unit == error.unit
            np.testing.assert_array_equal(lines.t, error.t[[0, -1]])
            assert_close(f"{c.source} {q} tolerance", np.column_stack([upper, lower])
                         / lines.factor, np.array([[bound, -bound], [bound, -bound]]), STORED)


def test_recording_animation_is_decimated_to_the_display_rate(case):
    assert record.ANIMATION_RATE_HZ == 50.0  # the README states it
    for source, response in case.responses.items():
        duration = response.t[-1] - response.t[0]
        frames = case.contents.rows[f"/vehicle/{source}/points"]
        assert frames <= duration * record.ANIMATION_RATE_HZ + 1
        assert frames >= duration * record.ANIMATION_RATE_HZ / 2
        for part in ("elements", "body"):
            assert case.contents.rows[f"/vehicle/{source}/{part}"] == frames, part
        if source == "linear":  # the road is drawn once, from the reference
            assert case.contents.rows["/vehicle/road"] == frames


def test_lines_storage_cannot_tell_apart_are_stored_once_named_by_both():
    from harness.nightly.record.series import SAME_RTOL, Table
    t = np.linspace(0.0, 1.0, 11)
    road = np.sin(t)
    table = Table("/series", t)
    unit = DisplayUnit("mm", 1e3)
    for name, values in [("linear", road), ("mujoco", road * (1 + SAME_RTOL / 4)),
                         ("exudyn", road * (1 + 4 * SAME_RTOL))]:  # the control: 4 ulps off
        table.add("inputs", "u1", values, unit, name=name, colour=(1, 2, 3))
    plot = table.plot("inputs", "u1")
    assert plot.names == ("linear = mujoco", "exudyn")
    assert len(table.fields["inputs"]["u1"]) == 2


# -- the 3D drawing ---------------------------------------------------------------------------
def test_road_surface_passes_through_every_contact_point_drawn_front_forward(case):
    model, response = case.model, case.responses["linear"]
    at = vehicle.frames(response.t)
    xk = [model.evaluate(i.x, model.values) for i in model.inputs]
    for speed in (10.0, None):
        road = vehicle.road_surface(model, response, at, 5.0, speed)
        for k, x in enumerate(xk):
            column = int(np.flatnonzero(road[0, :, 0] == -x)[0])  # drawn x = -model x
            assert_close(f"road at {model.inputs[k].name}, speed {speed}", road[:, column, 2],
                         5.0 * response.u[at, k], DERIVED)
    front, rear = (-model.evaluate(i.x, model.values) for i in model.inputs)  # u1, u2
    assert front > 0 > rear  # u1 is the front wheel: x points to the front in the drawing
    assert vehicle.view_span(model) == (rear, front)


def test_pitch_rotation_raises_the_rear_for_positive_pitch():
    x, y, z, w = vehicle.pitch_quaternion(np.array([0.1]))[0]
    rear = np.array([-1.0, 0.0, 0.0])  # drawn x of a point 1 m behind the centre
    u = np.array([x, y, z])
    rotated = rear + 2 * w * np.cross(u, rear) + 2 * np.cross(u, np.cross(u, rear))
    assert rotated[2] > 0, "positive pitch (the paper's sign) must raise the rear"
    assert_close("rise of a point 1 m behind", rotated[2], np.sin(np.arctan(0.1)), DERIVED)


# -- matrices, text, properties, layout -------------------------------------------------------
def test_recording_matrices_and_error_heatmaps_read_back(case):
    sources = list(case.matrices)
    stacked = case.contents.tensors["/matrices/all"]  # [M | K | S | G | H] per source
    dims = case.contents.tensor_dims["/matrices/all"]
    assert dims[0] == " ".join(sources) and dims[2].startswith("M: q1 q2 q3 q4 | K: ")
    top = {n: max(np.abs(m.matrix(n)).max() for m in case.matrices.values())
           for n in MATRIX_NAMES}
    for k, (source, mats) in enumerate(case.matrices.items()):
        want = np.hstack([mats.matrix(n) / (top[n] or 1.0) for n in MATRIX_NAMES])
        np.testing.assert_array_equal(stacked[k], want.astype(stacked.dtype), err_msg=source)
    assert np.abs(stacked).max() == 1.0  # each matrix over its largest entry
    values = case.contents.texts["/matrices/values"]
    assert f"S {top['S']:.4g}" in values  # the scale the heatmap's S block is divided by
    for source, mats in case.matrices.items():
        assert f"**S** of `{source}`" in values
        assert f"{mats.matrix('S')[0, 0]:.4g}" in values
    engines = [c.source for c in case.matrix_checks]
    shown = case.contents.tensors["/matrix_errors/all"]  # [M | K | S | G | H] per engine
    dims = case.contents.tensor_dims["/matrix_errors/all"]
    assert dims[0] == " ".join(engines) and dims[2].startswith("M: q1 q2 q3 q4 | K: ")
    for k, c in enumerate(case.matrix_checks):
        with np.errstate(divide="ignore"):
            want = np.maximum(np.log10(np.hstack([c.error_maps[n] for n in MATRIX_NAMES])),
                              ERROR_LOG_FLOOR)
        np.testing.assert_array_equal(shown[k], want, err_msg=c.source)
    n = len(case.model.coordinate_names)
    k_error = shown[engines.index("mujoco"), :, n:2 * n]  # K, the second block
    assert_close("largest K error of the fake mujoco", 10 ** k_error.max(), 1e-3, DERIVED)
    assert k_error.min() == ERROR_LOG_FLOOR  # K's zero entries are exact
    assert "**K** of `mujoco`" in case.contents.texts["/matrix_errors/values"]


def test_recording_report_holds_coherent_verdicts_and_modal_table(case):
    text = case.contents.texts["/report"]
    assert text.startswith(case.report_text)  # the scenario's shared verdict rows
    assert "| response | smooth-bump-10 | mujoco | foh-exact/1 | 0.002 |" in text
    for row in verdicts.markdown([verdicts.matrix_row(c) for c in case.matrix_checks]):
        assert row in text  # the rows summary.md shows for the matrices
    assert "| mujoco | 0.00e+00 | 1.00e-03 |" in text  # the check's K error, as it holds it
    table = modes(case.matrices["deformation"])
    for mode in table.modes:
        assert f"{mode.frequency_hz:.3f} / {mode.damping_ratio:.3f}" in text
    assert "|lambda|/2pi" in text and "undamped frequency" not in text
    assert f"x{record.DEFAULT_VERTICAL_SCALE:g}" in text


def test_informative_rows_carry_no_verdict(tmp_path):
    case = record_case(tmp_path / "three.rrd", ("mujoco", "exudyn"))
    row = next(line for line in case.contents.texts["/report"].splitlines()
               if "exudyn vs mujoco" in line)
    assert "informative" in row and "PASS" not in row.upper()


def test_recording_properties_say_what_produced_the_file(case):
    props = case.contents.properties
    run = props["crosscheck"]
    assert run["run_id"] == "test-run-0001"
    assert run["git_commit"] == "0123456789abcdef"
    assert run["versions.mujoco"] == "4.0.1"  # the releases: a field each
    assert json.loads(run["parameters"]) == {"m3": 650.0, "b1": 1.2}  # other mappings: JSON
    assert json.loads(run["model"])["origin"] == "harness/model/vehicles/x.toml"
    assert run["seeds"] == 8608.0  # a one-element list comes back unwrapped
    assert run["empty"] == "[]" and "nothing" not in run  # None is left out (see flatten)
    assert props["recorder"]["rerun_version"].startswith("0.41")
    from harness.releases.lock import engine_versions
    versions = engine_versions()  # the engines the recording was made with, whoever called
    assert {e: props["recorder"][f"engine_versions.{e}"] for e in versions} == versions
    assert props["recorder"]["response_sources"] == list(case.responses)
    assert props["scenario"]["speed_m_s"] == 10.0
    assert '"run_id": "test-run-0001"' in case.contents.texts["/provenance"]


def test_recording_blueprint_lays_out_every_view_with_distinct_titles(case):
    origins = case.contents.view_origins
    want = {"/vehicle", "/report", "/provenance", "/series", "/matrices/all",
            "/matrices/values", "/matrix_errors/all", "/matrix_errors/values"}
    assert want <= origins, sorted(want - origins)
    names = case.contents.view_names
    assert any(n.startswith("ERROR of q1") and n.endswith("[um]") for n in names), names
    assert any(n.startswith("q1 ") and n.endswith("[mm]") for n in names), names
    assert sum(n.startswith("ERROR of each engine (slider), M | K") for n in names) == 1
    assert sum(n.startswith("each source (slider), M | K") for n in names) == 1


# -- whatever sources exist -------------------------------------------------------------------
@pytest.mark.parametrize("sources", [(), ("mujoco", "exudyn")], ids=["reference-only", "three"])
def test_recording_records_whatever_sources_exist(tmp_path, sources):
    case = record_case(tmp_path / "run.rrd", sources)
    missing = _expected_entities(case) - case.contents.entity_paths
    assert not missing, sorted(missing)
    extra = {p for p in case.contents.entity_paths
             if any(p.endswith(f"/{s}") for s in ("mujoco", "exudyn") if s not in sources)}
    assert not extra
    if not sources:
        assert not any(p.startswith(("/errors", "/matrix_errors"))
                       for p in case.contents.entity_paths)
    assert case.info.bytes < 20e6


def test_bad_input_is_refused(tmp_path):
    model = load_vehicle()
    common = dict(scenario_name="x", scenario_info={}, model=model, comparisons=[],
                  matrices={}, matrix_checks=[], modal={}, report_text="", properties={})
    with pytest.raises(BadInput, match="no response"):
        record.record_scenario(tmp_path / "a.rrd", responses={}, **common)
    response = exact_response(assemble(model), _zero(model), t_end=0.01, dt=1e-3)
    with pytest.raises(BadInput, match="vertical_scale"):
        record.record_scenario(tmp_path / "b.rrd", responses={"linear": response},
                               vertical_scale=0.0, **common)


def _zero(model):
    from harness.inputs.excitation import Excitation
    return Excitation.zero(model.input_names)


def test_a_broken_engines_nan_or_inf_leaves_the_heatmaps_scale_alone():
    """The scale is the largest finite entry, whatever the sources' order; the control: the
    plain maximum over an inf is inf (every other block would be drawn as zero)."""
    from harness.nightly.record.matrices import scales

    good = {n: np.full((2, 2), 4.0) for n in MATRIX_NAMES}
    broken = {n: np.array([[np.nan, 1.0], [np.inf, 2.0]]) for n in MATRIX_NAMES}
    for order in ({"good": good, "broken": broken}, {"broken": broken, "good": good}):
        assert scales(order) == dict.fromkeys(MATRIX_NAMES, 4.0)
    assert np.abs(broken["M"]).max() == np.inf or np.isnan(np.abs(broken["M"]).max())
