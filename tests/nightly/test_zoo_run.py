"""The zoo run: ``crosscheck run --vehicle all`` / a list, a folder and a history per vehicle."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.cli import main
from harness.model.zoo import vehicle_names
from harness.nightly import zoo

FAST = ["--scenarios", "smooth-bump-10", "--no-convergence", "--no-record", "--no-sensitivity"]


def _summary(folder: Path) -> dict:
    return json.loads((folder / "summary.json").read_text())


class _FakeJob:
    """Stands in for one vehicle's nightly run: writes its summary.json, returns a status."""

    def __init__(self, statuses: dict[str, int] | None = None) -> None:
        self.statuses = statuses or {}
        self.calls: list[tuple[str, Path, Path]] = []

    def __call__(self, config, *, out, record, history):
        status = self.statuses.get(config.vehicle, 0)
        self.calls.append((config.vehicle, Path(out), Path(history)))
        Path(out).mkdir(parents=True)
        verdict = "PASSED" if status == 0 else "FAILED: 1 failures (matrices mujoco S)"
        (Path(out) / "summary.json").write_text(json.dumps({
            "run_id": f"run-{config.vehicle}", "verdict": verdict,
            "failure_count": int(status != 0),
            "verdict_counts": {"pass": 4, "fail": int(status != 0), "error": 0,
                               "informative": 0}}))
        return status


@pytest.fixture
def fake(monkeypatch):
    def install(statuses=None):
        job = _FakeJob(statuses)
        monkeypatch.setattr(zoo, "job", job)
        return job
    return install


def test_a_list_runs_each_vehicle_into_its_folder(tmp_path, fake, capsys):
    job = fake()
    out = tmp_path / "zoo"
    assert main(["run", "--vehicle", "quarter_car", "three_axle", "--out", str(out), *FAST]) == 0
    assert [c[0] for c in job.calls] == ["quarter_car", "three_axle"]
    assert [c[1] for c in job.calls] == [out / "quarter_car", out / "three_axle"]
    assert [c[2].name for c in job.calls] == ["history.quarter_car.jsonl",
                                              "history.three_axle.jsonl"]
    summary = _summary(out)
    assert summary["passed"] is True and summary["status"] == "complete"
    assert [v["vehicle"] for v in summary["vehicles"]] == ["quarter_car", "three_axle"]
    assert summary["vehicles"][0]["verdict_counts"]["pass"] == 4
    text = (out / "summary.md").read_text()
    for name in ("quarter_car", "three_axle"):
        assert f"## {name}" in text and f"]({name}/summary.md)" in text
    assert "PASSED: 2 vehicle(s)" in capsys.readouterr().out


def test_all_is_every_shipped_vehicle_once(tmp_path, fake):
    job = fake()
    assert main(["run", "--vehicle", "all", "half_car", "--out", str(tmp_path / "z"), *FAST]) == 0
    assert tuple(c[0] for c in job.calls) == vehicle_names()


def test_a_failing_vehicle_exits_1_and_the_others_are_kept(tmp_path, fake):
    job = fake({"half_car": 1})
    out = tmp_path / "zoo"
    argv = ["run", "--vehicle", "quarter_car", "half_car", "three_axle", "--out", str(out)]
    assert main([*argv, *FAST]) == 1
    assert [c[0] for c in job.calls] == ["quarter_car", "half_car", "three_axle"]
    summary = _summary(out)
    assert summary["passed"] is False
    assert summary["verdict"].startswith("FAILED: 1 of 3 vehicle(s) (half_car)")
    assert [v["exit_status"] for v in summary["vehicles"]] == [0, 1, 0]
    assert (out / "three_axle" / "summary.json").exists()


def test_a_signal_stops_the_zoo_with_its_status(tmp_path, fake):
    fake({"quarter_car": 143})
    out = tmp_path / "zoo"
    assert main(["run", "--vehicle", "quarter_car", "half_car", "--out", str(out), *FAST]) == 143
    summary = _summary(out)
    assert summary["status"] == "interrupted" and summary["not_run"] == ["half_car"]
    assert not (out / "half_car").exists()


@pytest.mark.parametrize("argv", [["--vehicle", "quarter_car", "moon"],
                                  ["--vehicle", "all", "--set", "mw=50"]])
def test_bad_input_is_exit_2_in_one_line_before_any_folder(tmp_path, fake, capsys, argv):
    job = fake()
    out = tmp_path / "zoo"
    assert main(["run", *argv, "--out", str(out), *FAST]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists() and not job.calls


def test_only_all_or_several_names_make_a_zoo():
    assert not zoo.is_zoo(None) and not zoo.is_zoo(["half_car"])
    assert zoo.is_zoo(["all"]) and zoo.is_zoo(["half_car", "quarter_car"])


@pytest.mark.slow  # a whole (short) nightly run
def test_one_name_keeps_the_single_run(tmp_path, fake):
    job = fake()
    assert main(["run", "--vehicle", "quarter_car", "--out", str(tmp_path / "one"),
                 "--engines", "mujoco", *FAST]) == 0
    assert not job.calls and _summary(tmp_path / "one")["verdict"] == "PASSED"
    assert not (tmp_path / "one" / "quarter_car").exists()


@pytest.mark.slow  # two whole (short) nightly runs in every engine
@pytest.mark.crosscheck
def test_zoo_end_to_end_two_vehicles(tmp_path, capsys):
    out = tmp_path / "zoo"
    argv = ["run", "--vehicle", "quarter_car", "half_car_driver", "--out", str(out),
            "--scenarios", "smooth-bump-10", "--no-convergence", "--no-sensitivity"]
    assert main(argv) == 0
    summary = _summary(out)
    assert summary["passed"] is True
    for v in summary["vehicles"]:
        own = _summary(out / v["vehicle"])
        assert own["provenance"]["model"]["name"] == v["vehicle"]
        assert v["verdict"] == own["verdict"] == "PASSED" and v["run_id"] == own["run_id"]
        assert v["verdict_counts"] == own["verdict_counts"] and own["verdict_counts"]["pass"] > 0
        assert (out / v["vehicle"] / "summary.md").exists()
        assert (out / v["vehicle"] / "smooth-bump-10.rrd").exists()
        assert len((tmp_path / f"history.{v['vehicle']}.jsonl").read_text().splitlines()) == 1


@pytest.mark.slow  # two whole (short) nightly runs in one engine
def test_a_really_failing_vehicle_fails_the_zoo_and_keeps_the_other(tmp_path, monkeypatch):
    """Negative control on real runs: MuJoCo's response breaks for the quarter car only."""
    from harness.engines import engine

    mj = engine("mujoco")
    working = mj.simulate_fn

    def broken_for_quarter_car(model, *args, **kwargs):
        if model.name == "quarter_car":
            raise RuntimeError("solver exploded")
        return working(model, *args, **kwargs)

    monkeypatch.setattr(mj, "simulate_fn", broken_for_quarter_car)
    out = tmp_path / "zoo"
    argv = ["run", "--vehicle", "quarter_car", "half_car", "--engines", "mujoco", "--out",
            str(out), *FAST]
    assert main(argv) == 1
    summary = _summary(out)
    assert [v["exit_status"] for v in summary["vehicles"]] == [1, 0]
    assert summary["verdict"] == "FAILED: 1 of 2 vehicle(s) (quarter_car)"
    # the broken engine's response and its frequency drive, each its own error
    assert _summary(out / "quarter_car")["verdict_counts"]["error"] == 2
    assert _summary(out / "half_car")["verdict"] == "PASSED"
