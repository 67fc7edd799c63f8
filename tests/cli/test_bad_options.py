"""Bad options are one line and exit 2, before any work; the step count is capped."""

import pytest

from harness.analysis.response import MAX_STEPS, step_count
from harness.cli import main
from harness.errors import BadInput

BAD = [
    (["derive", "--compare-methods", "--repeat", "0"], "--repeat 0"),
    (["derive", "--compare-methods", "--max-dof", "0"], "--max-dof 0"),
    (["run", "--seed", "-1"], "--seed -1"),
    (["run", "--jobs", "0"], "--jobs 0"),
    (["response", "--scenario", "bump-10", "--source", "linear", "--dt", "5"],
     "longer than the duration"),
    (["response", "--scenario", "bump-10", "--source", "linear", "--dt", "1e-12"],
     "MAX_STEPS"),
    (["response", "--scenario", "bump-10", "--source", "mujoco", "--dt", "1e-12"],
     "MAX_STEPS"),
]


@pytest.mark.parametrize(("argv", "named"), BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_option_is_one_line_and_exit_2(argv, named, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0]
    assert not any(tmp_path.iterdir())  # refused before any folder was made


def test_step_count_accepts_the_cap_and_refuses_one_more():
    assert step_count("t", MAX_STEPS * 1e-3, 1e-3) == MAX_STEPS
    with pytest.raises(BadInput, match="MAX_STEPS"):
        step_count("t", (MAX_STEPS + 1) * 1e-3, 1e-3)


@pytest.mark.parametrize("dt", [0.0, -1e-3, float("nan"), float("inf")])
def test_step_count_refuses_non_positive_or_non_finite_steps(dt):
    with pytest.raises(BadInput, match="dt"):
        step_count("t", 1.0, dt)
