"""Every recording opens the way rerun's viewer opens it, and a file it cannot open is caught.

``rerun FILE.rrd`` (rerun 0.41) registers the file with its own catalog server and loads each
segment from it; the catalog turns ``.`` in recording-property field names into ``_`` and
fails on names that then clash, a file that ``rerun rrd verify`` and ``RrdReader`` accept.
``record.open_as_viewer`` takes the same route (``rerun.server.Server``, then the dataset's
``segment_store`` per segment; the ``rerun-sdk[catalog]`` extra of the test dependencies).
"""

from __future__ import annotations

import pytest
import rerun as rr
from recording_case import RUN_PROPERTIES, record_case

from harness.nightly import record
from harness.nightly.record.properties import catalog_clashes, flatten


@pytest.mark.parametrize("sources", [(), ("mujoco",), ("mujoco", "exudyn")],
                         ids=["reference-only", "two", "three"])
def test_crosscheck_recording_opens_in_the_viewers_catalog(tmp_path, sources):
    case = record_case(tmp_path / "run.rrd", sources)
    opened = record.open_as_viewer(case.info.path)
    assert opened.ok, opened.errors
    assert opened.segments == (case.info.recording_id,)


def test_the_studies_recordings_open_in_the_viewers_catalog(tmp_path):
    """The convergence scenario's (with its Work-precision tab) and frequency.rrd, static
    data only, with the run's provenance as its properties."""
    from test_record_studies import STUDIES, frequency_check

    from harness.nightly.record.studies import record_frequency

    case = record_case(tmp_path / "convergence.rrd", ("mujoco",), studies=STUDIES)
    path = tmp_path / "frequency.rrd"
    record_frequency(path, [frequency_check()], report_text="# Frequency\n",
                     properties=RUN_PROPERTIES, recording_id="frequency-test")
    for file, recording in ((case.info.path, case.info.recording_id),
                            (path, "frequency-test")):
        opened = record.open_as_viewer(file)
        assert opened.ok, opened.errors
        assert opened.segments == (recording,)


def _clashing_file(path):
    """What the recorder wrote before: ``model.origin`` and ``model_origin`` in two groups
    (a release's field, ``versions.mujoco``, is still flattened that way)."""
    rec = rr.RecordingStream(record.APPLICATION_ID, recording_id="clash")
    rec.save(path)
    rec.send_property("crosscheck", rr.AnyValues(**flatten({"versions": {"mujoco": "4.0"}})))
    rec.send_property("recorder", rr.AnyValues(versions_mujoco="4.0"))
    rec.log("/x", rr.Scalars([1.0]))
    rec.disconnect()


def test_negative_control_a_file_with_clashing_property_names_does_not_open(tmp_path):
    path = tmp_path / "clash.rrd"
    _clashing_file(path)
    assert record.read_back(path).properties["recorder"]["versions_mujoco"] == "4.0"
    opened = record.open_as_viewer(path)
    assert not opened.ok
    assert any("versions_mujoco" in e for e in opened.errors), opened.errors


def test_catalog_clashes_are_found_and_refused(tmp_path):
    groups = {"crosscheck": flatten(RUN_PROPERTIES), "recorder": {"versions_mujoco": "x"}}
    assert catalog_clashes(groups) == [
        "versions_mujoco: crosscheck:versions.mujoco, recorder:versions_mujoco"]
    assert catalog_clashes({"a": {"p.q": 1.0}, "b": {"p.q": "s"}}) == []  # same name: fine
    assert catalog_clashes({"a": {"p.q": 1.0, "p_q": 2.0}}) == ["p_q: a:p.q, a:p_q"]
    with pytest.raises(ValueError, match="engine_versions_mujoco"):
        record_case_with_properties(tmp_path / "refused.rrd",
                                    {**RUN_PROPERTIES, "engine_versions_mujoco": "y"})


def record_case_with_properties(path, properties):
    """The recorder with caller properties that clash with its own ``vehicle_file``."""
    from harness.analysis.linear import exact_response
    from harness.equations.deformation import assemble
    from harness.inputs.excitation import Excitation
    from harness.model.zoo import load_vehicle

    model = load_vehicle()
    response = exact_response(assemble(model), Excitation.zero(model.input_names),
                              t_end=0.01, dt=1e-3)
    return record.record_scenario(
        path, scenario_name="x", scenario_info={}, model=model,
        responses={"linear": response}, comparisons=[], matrices={}, matrix_checks=[],
        modal={}, report_text="", properties=properties)
