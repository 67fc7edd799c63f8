"""The nightly floor benchmark's parts: the recording mode, the recorded road, the replays; the
shared convergence reference and the heap release. Nothing here is timed."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from harness import engines
from harness.check import convergence
from harness.check.compare import Tolerance
from harness.heap import release
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nightly import floor
from harness.nightly.footprint import Footprint
from harness.testing import assert_close

#: The recorded road looked up at the very half steps it was sampled on: exact.
TABLE = Tolerance("RECORDED_ROAD_RTOL", 0.0, "np.interp at its own breakpoints is exact")


@pytest.fixture
def recorded(tmp_path, monkeypatch):
    """The engines and exact_response in recording mode, restored afterwards."""
    from harness.analysis import linear

    saved = dict(engines._FACTORIES)
    monkeypatch.setattr(linear, "exact_response", linear.exact_response)
    recorder = floor._Recorder(str(tmp_path / "calls.pickle"))
    floor._install(recorder)
    yield recorder, tmp_path / "calls.pickle"
    for name, target in saved.items():
        engines.register(name, target)


@pytest.mark.crosscheck
def test_recording_mode_records_every_call_and_the_road(recorded):
    from harness.analysis import linear
    from harness.equations.deformation import assemble

    recorder, path = recorded
    model = load_vehicle()
    exc = get_scenario("bump-10").excitation(model)
    engines.engine("mujoco").simulate(model, exc, t_end=0.05, dt=1e-3, integrator="euler")
    linear.exact_response(assemble(model), exc, t_end=0.05, dt=1e-3, substeps=4)
    recorder.file.close()
    calls, overhead = floor._read_calls(path)
    assert [(c.engine, c.integrator, c.substeps) for c in calls] == [
        ("mujoco", "euler", 1), (None, None, 4)]
    sim = calls[0]
    assert (sim.t_end, sim.dt, len(sim.road.u)) == (0.05, 1e-3, 101)
    half = np.arange(101) * 5e-4
    assert_close("recorded road", floor._table(sim)(half).u, exc(half).u, TABLE)
    assert overhead > 0.0


@pytest.mark.crosscheck
def test_calls_made_in_a_forked_computation_are_recorded(recorded):
    # the job computes in a forked child (harness.nightly.computation) that exits without
    # flushing what it inherited: every call must reach the file all the same
    import multiprocessing

    recorder, path = recorded
    model = load_vehicle()
    exc = get_scenario("bump-10").excitation(model)

    def call():
        engines.engine("mujoco").simulate(model, exc, t_end=0.05, dt=1e-3)

    child = multiprocessing.get_context("fork").Process(target=call)
    child.start()
    child.join()
    assert child.exitcode == 0
    recorder.file.close()
    calls, _ = floor._read_calls(path)
    assert [c.engine for c in calls] == ["mujoco"]


@pytest.mark.crosscheck
@pytest.mark.parametrize("engine", ["mujoco", "exudyn", "drake"])
def test_each_engine_replays_a_recorded_call(engine):
    model = load_vehicle()
    exc = get_scenario("bump-10").excitation(model)
    road = exc(np.arange(101) * 5e-4)
    call = floor.Call(engine, model, None, 0.05, 1e-3, None, 1, road, 0.0)
    floor._NATIVE[engine](call)()  # runs the engine's own way without error


def test_replayed_references_cover_every_recorded_one():
    from harness.equations.deformation import assemble

    call = floor.Call(None, None, assemble(load_vehicle()), 0.05, 1e-3, None, 8, None, 0.0)
    assert floor._reference(call) > 0.0


def test_floor_describes_its_parts():
    memory = Footprint(350.0, 420.0, 300.0, 2, 900)
    f = floor.Floor(12.0, {"scenarios": 5.0}, memory, 1.0, 2.0, 0.5, {"mujoco": 2.0}, 3)
    assert f.seconds == 3.5
    text = f.describe()
    assert "job 12.0 s" in text and "floor 3.5 s" in text
    assert "350 MB PSS of its 2 processes" in text and "RSS summed 420" in text


def test_studies_share_one_ladder_reference():
    model = load_vehicle()
    exc = get_scenario("convergence-10").excitation(model)
    first = convergence.ladder_reference(model, exc, t_end=0.02, dt=2.5e-4)
    assert convergence.ladder_reference(model, exc, t_end=0.02, dt=2.5e-4) is first
    other = get_scenario("convergence-10").excitation(model)  # an equal but other object
    assert convergence.ladder_reference(model, other, t_end=0.02, dt=2.5e-4) is not first
    assert convergence.ladder_reference(model, other, t_end=0.02, dt=5e-4) is not first


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's malloc_trim")
def test_release_returns_heap_on_glibc():
    assert release() is True
