"""Rerun recordings: written, verified by rerun's CLI, read back equal to what was computed.

The recordings are read back with rerun's own reader (``harness.record.read_back`` wraps
``rerun.chunk.RrdReader``) and checked by ``rerun rrd verify``. The responses are exact
(``exact_response``) on the default vehicle; the "engines" are exact responses of slightly
perturbed matrices on a coarser grid, renamed, so that the errors and their interpolation onto
the reference grid are exercised without running an engine.
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from harness.analysis.linear import exact_response, modes
from harness.check.compare import Tolerance, compare_responses
from harness.equations.deformation import assemble
from harness.equations.matrices import MATRIX_NAMES
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import load_vehicle
from harness.nightly import record

#: sim_time is stored as integer nanoseconds, the SDK truncating the float seconds it is given:
#: one quantum (1e-9 s) plus the float64 round-off of k * dt.
TIME_ATOL = 1.5e-9
#: Scalars are stored as float64, exactly as sent: the series the recorder computed itself
#: (coordinates, inputs) must come back bit for bit. Signals the test forms on its own
#: (heave'' + x pitch'', engine - reference) may differ by the round-off of one multiply-add
#: and one interpolation, relative to the signal's peak.
DERIVED_RTOL = 1e-12
#: Matrices and their error maps are float64 tensors: exact, but for the test's own division.
TENSOR_RTOL = 1e-15

SCENARIO = "smooth-bump-10"
RUN_PROPERTIES = {"run_id": "test-run-0001", "git_commit": "0123456789abcdef",
                  "versions": {"mujoco": "4.0.1", "exudyn": "1.13.6", "numpy": np.__version__},
                  "parameters": {"m3": 650.0, "b1": 1.2}, "seeds": [8608], "empty": [],
                  "nothing": None}


def _one_minus_cosine(model, *, height=0.05, length=1.0, start=1.0, speed=10.0) -> Excitation:
    """A 1-cos bump at ``speed``, each wheel delayed by its distance behind the front one."""
    x = np.array([model.evaluate(i.x, model.values) for i in model.inputs])
    lag = x - x.min()
    k = 2 * np.pi / length

    def function(t: np.ndarray) -> InputSample:
        phase = k * (speed * t[:, None] - lag[None, :] - start)
        on = (phase > 0) & (phase < 2 * np.pi)
        half = height / 2
        return InputSample(np.where(on, half * (1 - np.cos(phase)), 0.0),
                           np.where(on, half * k * speed * np.sin(phase), 0.0),
                           np.where(on, half * (k * speed) ** 2 * np.cos(phase), 0.0))

    return Excitation(model.input_names, function, "1-cos bump 50 mm x 1 m at 10 m/s")


def _scenario(model):
    """The registry's smooth bump if there is a registry, else the same bump made here."""
    try:
        from harness.inputs.scenarios import get_scenario
    except ImportError:
        info = {"name": SCENARIO, "speed_m_s": 10.0, "duration_s": 3.0, "dt_s": 1e-3}
        return _one_minus_cosine(model), info, 3.0, 1e-3
    scenario = get_scenario(SCENARIO)
    return scenario.excitation(model), scenario.to_json(), scenario.duration, scenario.dt


@dataclasses.dataclass(frozen=True)
class Case:
    """Everything a recording is made from, and what it wrote."""

    model: object
    responses: dict
    matrices: dict
    info: record.RecordingInfo
    contents: record.RecordingContents
    report_text: str


def _record(path: Path, sources: tuple[str, ...]) -> Case:
    model = load_vehicle()
    exc, info, duration, dt = _scenario(model)
    mats = assemble(model)
    perturbed = {"mujoco": dataclasses.replace(mats, source="mujoco", K=mats.K * 1.001),
                 "exudyn": dataclasses.replace(mats, source="exudyn", S=mats.S * (1 - 1e-4))}
    responses = {"linear": exact_response(mats, exc, t_end=duration, dt=dt, substeps=2)}
    for source in sources:
        coarse = exact_response(perturbed[source], exc, t_end=duration, dt=2 * dt)
        responses[source] = dataclasses.replace(coarse, source=source)
    matrices = {"deformation": mats, **{s: perturbed[s] for s in sources}}
    tolerance = Tolerance("TEST_RTOL", 1e-2, "a test bound, not a claim")
    comparisons = [compare_responses(SCENARIO, responses[s], responses["linear"], tolerance)
                   for s in sources]
    text = f"# Cross-check of {SCENARIO}\n\nA test recording."
    written = record.record_scenario(
        path, scenario_name=SCENARIO, scenario_info=info, model=model, responses=responses,
        comparisons=comparisons, matrices=matrices,
        modal={name: modes(m) for name, m in matrices.items()}, report_text=text,
        properties=RUN_PROPERTIES)
    return Case(model, responses, matrices, written, record.read_back(path), text)


@pytest.fixture(scope="module")
def case(tmp_path_factory) -> Case:
    return _record(tmp_path_factory.mktemp("rrd") / f"{SCENARIO}.rrd", ("mujoco",))


def _acceleration_points(model) -> dict[str, tuple[str, dict[str, float]]]:
    """Entity suffix -> (body, weights over coordinate names), formed from the geometry."""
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
            weights = {heave: 1.0} | ({pitch: x} if pitch is not None else {})
            out[f"acceleration/{body.name}/{where}"] = (body.name, weights)
    return out


def _expected_entities(case: Case) -> set[str]:
    model = case.model
    signals = [*model.coordinate_names, *_acceleration_points(model)]
    engines = [s for s in case.responses if s != "linear"]
    out = {"/report", "/provenance", "/vehicle"}
    for source in case.responses:
        out |= {f"/timeseries/{s}/{source}" for s in signals}
        out |= {f"/inputs/{u}/{source}" for u in model.input_names}
        root = f"/vehicle/{source}"
        out |= {root, f"{root}/road", f"{root}/elements", f"{root}/points", f"{root}/axles",
                f"{root}/body", f"{root}/body/box"}
    out |= {f"/errors/{s}/{e}" for s in signals for e in engines}
    out |= {f"/matrices/{m}/{n}" for m in case.matrices for n in MATRIX_NAMES}
    out |= {f"/matrix_errors/{m}/{n}" for m in case.matrices if m != "deformation"
            for n in MATRIX_NAMES}
    return out


def _assert_close(name: str, actual: np.ndarray, expected: np.ndarray, rtol: float) -> None:
    scale = max(float(np.abs(expected).max()), np.finfo(float).tiny)
    np.testing.assert_allclose(actual, expected, rtol=0, atol=rtol * scale, err_msg=name)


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
    if command is None:
        pytest.skip("the rerun command is not installed")
    done = subprocess.run([command, "rrd", "verify", str(case.info.path)], capture_output=True,
                          text=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr[-2000:]


def test_recording_recording_holds_every_expected_entity(case):
    expected = _expected_entities(case)
    missing = expected - case.contents.entity_paths
    assert not missing, f"missing entities: {sorted(missing)}"
    assert set(case.info.entity_paths) == case.contents.entity_paths
    assert not any(p.startswith("/matrix_errors/deformation") for p in case.info.entity_paths)
    assert not any(p.startswith("/errors/") and p.endswith("/linear")
                   for p in case.info.entity_paths)


# -- the series -------------------------------------------------------------------------------
def test_recording_coordinates_and_inputs_read_back_exactly(case):
    for source, response in case.responses.items():
        for j, q in enumerate(response.coordinates):
            series = case.contents.series[f"/timeseries/{q}/{source}"]
            np.testing.assert_allclose(series.t, response.t, rtol=0, atol=TIME_ATOL,
                                       err_msg=f"{source} {q} time")
            np.testing.assert_array_equal(series.values, response.q[:, j],
                                          err_msg=f"{source} {q}")
        for k, u in enumerate(response.inputs):
            series = case.contents.series[f"/inputs/{u}/{source}"]
            np.testing.assert_array_equal(series.values, response.u[:, k],
                                          err_msg=f"{source} {u}")


def test_recording_body_accelerations_read_back(case):
    points = _acceleration_points(case.model)
    assert {"acceleration/body/cg", "acceleration/body/body_front",
            "acceleration/body/body_rear"} <= set(points)
    for source, response in case.responses.items():
        for suffix, (_body, weights) in points.items():
            series = case.contents.series[f"/timeseries/{suffix}/{source}"]
            _assert_close(f"{source} {suffix}", series.values,
                          _signal(response, weights, "qdd"), DERIVED_RTOL)


def test_recording_errors_are_engine_minus_reference_on_its_grid(case):
    ref = case.responses["linear"]
    signals = {q: ({q: 1.0}, "q") for q in case.model.coordinate_names}
    signals |= {s: (w, "qdd") for s, (_b, w) in _acceleration_points(case.model).items()}
    for source, response in case.responses.items():
        if source == "linear":
            continue
        assert len(response.t) < len(ref.t)  # the fake engine's grid is coarser
        for name, (weights, field) in signals.items():
            series = case.contents.series[f"/errors/{name}/{source}"]
            np.testing.assert_allclose(series.t, ref.t, rtol=0, atol=TIME_ATOL)
            expected = (np.interp(ref.t, response.t, _signal(response, weights, field))
                        - _signal(ref, weights, field))
            _assert_close(f"{source} - linear, {name}", series.values, expected, DERIVED_RTOL)


def test_recording_animation_is_decimated_to_100_hz(case):
    for source, response in case.responses.items():
        duration = response.t[-1] - response.t[0]
        frames = case.contents.rows[f"/vehicle/{source}/axles"]
        assert frames <= duration * record.ANIMATION_RATE_HZ + 1
        assert frames >= duration * record.ANIMATION_RATE_HZ / 2
        for part in ("road", "elements", "points", "body"):
            assert case.contents.rows[f"/vehicle/{source}/{part}"] == frames, part


def test_road_surface_passes_through_every_contact_point(case):
    model, response = case.model, case.responses["linear"]
    frames = record._frames(response.t)
    xk = [model.evaluate(i.x, model.values) for i in model.inputs]
    for speed in (10.0, None):
        road = record._road(model, response, frames, 5.0, speed)
        for k, x in enumerate(xk):
            column = int(np.flatnonzero(road[0, :, 0] == x)[0])
            _assert_close(f"road at {model.inputs[k].name}, speed {speed}", road[:, column, 2],
                          5.0 * response.u[frames, k], DERIVED_RTOL)


# -- matrices, text, properties, layout -------------------------------------------------------
def test_recording_matrices_and_error_heatmaps_read_back(case):
    ref = case.matrices["deformation"]
    for source, mats in case.matrices.items():
        for name in MATRIX_NAMES:
            np.testing.assert_array_equal(case.contents.tensors[f"/matrices/{source}/{name}"],
                                          mats.matrix(name), err_msg=f"{source} {name}")
            if source == "deformation":
                continue
            expected = (np.abs(mats.matrix(name) - ref.matrix(name))
                        / np.abs(ref.matrix(name)).max())
            np.testing.assert_allclose(case.contents.tensors[f"/matrix_errors/{source}/{name}"],
                                       expected, rtol=TENSOR_RTOL, atol=0,
                                       err_msg=f"{source} {name} error")
    assert case.contents.tensors["/matrix_errors/mujoco/K"].max() == pytest.approx(1e-3)


def test_recording_report_holds_verdicts_and_modal_table(case):
    text = case.contents.texts["/report"]
    assert text.startswith(case.report_text)
    assert "| mujoco | linear |" in text and "**pass**" in text
    table = modes(case.matrices["deformation"])
    for mode in table.modes:
        assert f"{mode.frequency_hz:.4f} / {mode.damping_ratio:.4f}" in text
    assert f"x{record.DEFAULT_VERTICAL_SCALE:g}" in text


def test_recording_properties_say_what_produced_the_file(case):
    props = case.contents.properties
    run = props["crosscheck"]
    assert run["run_id"] == "test-run-0001"
    assert run["git_commit"] == "0123456789abcdef"
    assert run["versions.mujoco"] == "4.0.1"
    assert run["parameters.m3"] == 650.0
    assert run["seeds"] == 8608.0  # a one-element list comes back unwrapped
    assert run["empty"] == "[]" and "nothing" not in run  # None is left out (see _flatten)
    assert props["recorder"]["rerun_version"].startswith("0.41")
    assert props["recorder"]["response_sources"] == list(case.responses)
    assert props["scenario"]["speed_m_s"] == 10.0
    assert '"run_id": "test-run-0001"' in case.contents.texts["/provenance"]


def test_recording_blueprint_lays_out_every_view(case):
    origins = case.contents.view_origins
    want = {"/vehicle", "/report", "/provenance", "/inputs/u1", "/timeseries/q1", "/errors/q1",
            "/timeseries/acceleration/body/cg", "/matrices/deformation/M",
            "/matrix_errors/mujoco/H"}
    want |= {f"/vehicle/{s}" for s in case.responses}
    assert want <= origins, sorted(want - origins)


# -- whatever sources exist -------------------------------------------------------------------
@pytest.mark.parametrize("sources", [(), ("mujoco", "exudyn")], ids=["reference-only", "three"])
def test_recording_records_whatever_sources_exist(tmp_path, sources):
    case = _record(tmp_path / "run.rrd", sources)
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
                  matrices={}, modal={}, report_text="", properties={})
    with pytest.raises(BadInput, match="no response"):
        record.record_scenario(tmp_path / "a.rrd", responses={}, **common)
    response = exact_response(assemble(model), Excitation.zero(model.input_names),
                              t_end=0.01, dt=1e-3)
    with pytest.raises(BadInput, match="vertical_scale"):
        record.record_scenario(tmp_path / "b.rrd", responses={"linear": response},
                               vertical_scale=0.0, **common)
