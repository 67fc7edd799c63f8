"""The version report's flags, the bisection and the release names, on made-up runs (fast)."""

from __future__ import annotations

import math

import pytest

from harness.cli import main
from harness.releases import registry
from harness.releases.bisect import bisect_releases
from harness.releases.report import changes, markdown, version_report
from harness.releases.study import Outcome, ReleaseRun

TOLERANCE = 1e-8


def _run(release: str, value: float | None, outcome: Outcome = Outcome.OK) -> ReleaseRun:
    if not outcome.measured:
        return ReleaseRun("mujoco", release, outcome, f"{release}: {outcome.value}")
    return ReleaseRun("mujoco", release, outcome, "PASSED", metrics={"matrices/mujoco": value},
                      tolerances={"matrices/mujoco": TOLERANCE})


def test_a_change_beyond_the_metrics_tolerance_is_flagged_a_smaller_one_is_a_number():
    runs = [_run("4.0.1", 3e-11), _run("4.1.0", 3e-11 + 0.5 * TOLERANCE),
            _run("4.2.0", 3e-11 + 2.0 * TOLERANCE)]
    found = changes(runs)
    assert [(c.after_release, c.flagged) for c in found] == [("4.1.0", False), ("4.2.0", True)]
    report = version_report("mujoco", "half_car", runs)
    assert not report.passed and [c.after_release for c in report.flags] == ["4.2.0"]
    assert "**2e-08**" in markdown(report)  # the flagged cell, in bold
    assert math.isclose(found[0].size, 0.5 * TOLERANCE)


def test_unmeasured_releases_are_their_own_verdicts_and_are_stepped_over():
    runs = [_run("4.0.1", 3e-11), _run("4.0.2", None, Outcome.INSTALL_FAILED),
            _run("4.1.0", 3e-11)]
    report = version_report("mujoco", "half_car", runs)
    assert report.flags == () and [r.release for r in report.failed] == ["4.0.2"]
    assert [(c.before_release, c.after_release) for c in report.changes] == [("4.0.1", "4.1.0")]
    assert "install failed" in markdown(report) and not report.passed


def test_no_change_passes():
    """Negative control of the flag: equal numbers, nothing flagged, the report passes."""
    report = version_report("mujoco", "half_car", [_run("4.0.1", 3e-11), _run("4.1.0", 3e-11)])
    assert report.passed and report.flags == ()


def test_bisect_finds_the_first_moved_release_in_log2_runs():
    releases = [f"3.{k}.0" for k in range(17)]
    first = 11

    def run(release):
        k = int(release.split(".")[1])
        if k == 10:
            return _run(release, None, Outcome.IMPORT_FAILED)
        return _run(release, 1.0 if k >= first else 0.0)
    found = bisect_releases(releases, "matrices/mujoco", run)
    assert found.first_moved.release == "3.11.0" and found.last_unmoved.release == "3.9.0"
    assert len(found.runs) <= math.ceil(math.log2(len(releases))) + 3


def test_bisect_reports_no_move_when_bad_has_not_moved():
    found = bisect_releases(["1.0", "1.1", "1.2"], "matrices/mujoco",
                            lambda r: _run(r, 3e-11))
    assert found.first_moved is None and len(found.runs) == 2


def test_range_picks_the_ends_and_about_five_between():
    releases = [f"3.{k}.0" for k in range(20)]
    picked = registry.pick_range(releases, "3.0.0", "3.19.0")
    assert picked[0] == "3.0.0" and picked[-1] == "3.19.0" and len(picked) == 7
    assert registry.pick_range(releases, "3.2.0", "3.4.0") == ["3.2.0", "3.3.0", "3.4.0"]


@pytest.mark.parametrize("argv", [
    ["versions", "--engine", "bullet", "--releases", "1.0"],
    ["versions", "--engine", "mujoco", "--releases", "4.1.0", "--range", "4.0.1:4.2.0"],
    ["versions", "--engine", "mujoco", "--releases", "4.1.0", "--metric", "matrices/mujoco"],
    ["versions", "--engine", "mujoco", "--bisect", "4.0.1", "4.2.0"],
    ["versions", "--engine", "mujoco", "--range", "4.2.0"],
    ["versions", "--engine", "mujoco", "--releases", "four"],
])
def test_malformed_options_exit_2_in_one_line(tmp_path, capsys, argv):
    assert main([*argv, "--out", str(tmp_path / "v")]) == 2
    assert capsys.readouterr().err.count("\n") == 1
