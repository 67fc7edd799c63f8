"""``crosscheck frf``: each engine's measured gain and phase beside the exact ones."""

from __future__ import annotations

import json

import pytest

from harness.cli import main


@pytest.mark.crosscheck
def test_frf_prints_exact_and_measured_lines(capsys):
    assert main(["frf", "--sources", "mujoco", "--output", "acc_body_cg"]) == 0
    out = capsys.readouterr().out
    rows = [r for r in out.splitlines() if r.strip().split()[1:2] == ["acc_body_cg"]]
    assert out.startswith("# mujoco rk4, u1: pass") and len(rows) == 16


@pytest.mark.crosscheck
def test_frf_json_over_the_road(capsys):
    assert main(["frf", "--sources", "mujoco", "--speed", "20", "--format", "json"]) == 0
    (check,) = json.loads(capsys.readouterr().out)
    assert check["drive"] == "road at 20 m/s" and check["verdict"] == "pass"
    assert 0 < check["worst_ratio"] <= 1


@pytest.mark.parametrize("argv", [["frf", "--sources", "linear"],
                                  ["frf", "--sources", "mujoco", "--output", "acc_nowhere"],
                                  ["frf", "--sources", "mujoco", "--speed", "-5"]])
def test_frf_bad_input_is_one_line_and_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err and "\n" not in err


@pytest.mark.crosscheck
def test_frf_plot_is_written(tmp_path, capsys):
    png = tmp_path / "frf.png"
    assert main(["frf", "--sources", "mujoco", "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
