"""The nightly floor benchmark's parts: the floored engines, the native counterparts, the
registry given back, the floor's sum; and the shared convergence reference. Nothing here is
timed."""

from __future__ import annotations

import numpy as np
import pytest

from harness import engines
from harness.check import convergence
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nightly import floor


@pytest.mark.parametrize("engine", ["mujoco", "exudyn", "drake"])
def test_a_floored_engine_gives_the_engines_own_response_and_times_its_native_run(engine):
    model = load_vehicle()
    road = get_scenario("smooth-bump-10").excitation(model)
    plain = engines.engine(engine)
    tally = floor._Tally()
    floored = floor._Floored(plain, tally)
    ours = floored.simulate(model, road, t_end=0.05, dt=1e-3)
    theirs = plain.simulate(model, road, t_end=0.05, dt=1e-3)
    assert np.array_equal(ours.q, theirs.q) and ours.integrator == theirs.integrator
    assert tally.calls == 1 and tally.by_engine[engine] > 0.0
    assert tally.measuring >= tally.by_engine[engine]


def test_measure_gives_the_registry_back(monkeypatch):
    """After the job (here a stand-in that only asks the registry), the engines are the
    registry's own again."""
    before = {name: engines.engine(name) for name in engines.engine_names()}
    seen = []

    def job(config, *, out, history):
        seen.append({n: type(engines.engine(n)).__name__ for n in engines.engine_names()})
        from pathlib import Path
        Path(out).mkdir(parents=True)
        (Path(out) / "summary.json").write_text('{"timings_s": {"matrices": 0.1}}')
        return 0

    import harness.nightly.job as job_module
    monkeypatch.setattr(job_module, "job", job)
    monkeypatch.setattr(floor, "_imports", lambda: 0.5)
    result = floor.measure()
    assert set(seen[0].values()) == {"_Floored"}
    assert {n: engines.engine(n) for n in engines.engine_names()} == before
    assert result.calls == 0 and result.seconds == 0.5 and result.stages == {"matrices": 0.1}


def test_floor_describes_its_parts():
    f = floor.Floor(12.0, {"simulations": 5.0}, 350.0, 1.0, {"mujoco": 2.0, "drake": 0.5}, 3)
    assert f.seconds == 3.5
    text = f.describe()
    assert "job 12.0 s" in text and "floor 3.5 s" in text and "3 engine calls 2.50" in text
    assert "350 MB RSS" in text


def test_studies_share_one_ladder_reference():
    model = load_vehicle()
    exc = get_scenario("convergence-10").excitation(model)
    first = convergence.ladder_reference(model, exc, t_end=0.02, dt=2.5e-4)
    assert convergence.ladder_reference(model, exc, t_end=0.02, dt=2.5e-4) is first
    other = get_scenario("convergence-10").excitation(model)  # an equal but other object
    assert convergence.ladder_reference(model, other, t_end=0.02, dt=2.5e-4) is not first
    assert convergence.ladder_reference(model, other, t_end=0.02, dt=5e-4) is not first
