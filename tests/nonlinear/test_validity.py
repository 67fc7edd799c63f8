"""The validity ladder: its threshold reading, what its errors measure, and its command."""

import json

import pytest

from harness.cli import main
from harness.model.zoo import load_vehicle
from harness.nonlinear import validity as v

#: The tests' rungs are this long [s]: the bump is crossed by 0.47 s, and the peaks of the
#: motion it sets off come within 0.6 s, which the error is read over (the command's 2 s add
#: the body's later swings, at a cost the tests need not pay).
SHORT = 0.6


def _ladder(errors, amplitudes=(0.001, 0.01, 0.1)):
    return v.Ladder(v.Road.BUMP, "synthetic", tuple(
        v.Rung(f"{a}", a, e, 0.0, 0.0) for a, e in zip(amplitudes, errors, strict=True)))


def test_a_threshold_is_read_on_the_log_log_line_between_rungs():
    """Errors growing as the amplitude squared, 1e-4 at 10 mm: 1 % is crossed at 100 mm."""
    ladder = _ladder([1e-6, 1e-4, 1e-2 * 4], amplitudes=(0.001, 0.01, 0.2))
    assert ladder.threshold(0.01) == pytest.approx(0.1, rel=1e-12)


def test_control_a_ladder_below_the_level_has_no_threshold_but_an_extrapolation():
    ladder = _ladder([1e-6, 1e-5, 1e-4])  # slope 1: 1 % at 100 x the last rung
    assert ladder.threshold(0.01) is None
    assert ladder.extrapolated(0.01) == pytest.approx(10.0, rel=1e-12)


@pytest.mark.slow
def test_the_ladder_measures_the_geometry_growing_as_the_amplitude_squared(monkeypatch):
    """Half car, bumps of 30 and 100 mm: the error grows 11x for 3.3x the height (the pitch's
    geometric nonlinearity, amplitude squared), far above the references' own errors.
    Control: the unrefined linear reference (its first-order hold's own error, 4.7e-4 on this
    bump) would make the error the same on both rungs."""
    monkeypatch.setattr(v, "BUMP_HEIGHTS", (0.03, 0.1))
    monkeypatch.setattr(v, "DURATION", SHORT)
    monkeypatch.setattr(v, "LINEAR_TARGET", 1e-7)  # 300 times below the 30 mm rung's error
    model = load_vehicle("half_car")
    small, large = v.validity(model, (v.Road.BUMP,)).ladders[0].rungs
    assert large.error / small.error == pytest.approx((0.1 / 0.03) ** 2, rel=0.1)
    assert small.error > 10 * max(small.linear_error, small.error_bar)

    from harness.analysis import linear

    def unrefined(matrices, excitation, *, t_end, dt, target, coarse=None):
        from harness.check.reference import Reference

        return Reference(linear.exact_response(matrices, excitation, t_end=t_end, dt=dt), 1,
                         0.0, target)

    monkeypatch.setattr(v, "reference", unrefined)
    small, large = v.validity(model, (v.Road.BUMP,)).ladders[0].rungs
    assert large.error / small.error < 2


def test_a_vehicle_without_rotation_is_linear_and_the_command_says_so(monkeypatch, capsys):
    """The quarter car only translates along vertical lines: its exact equations are linear,
    so every rung's error is the references' own."""
    monkeypatch.setattr(v, "BUMP_HEIGHTS", (0.01, 0.15))
    monkeypatch.setattr(v, "DURATION", SHORT)
    assert main(["validity", "--vehicle", "quarter_car", "--roads", "bump",
                 "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    (ladder,) = out["ladders"]
    for rung in ladder["rungs"]:
        assert rung["error"] < 1e-5, rung
    assert ladder["thresholds_m"]["0.01"] is None


def test_an_unknown_road_is_one_line(capsys):
    assert main(["validity", "--roads", "cobbles"]) == 2
    assert "--roads cobbles: unknown road" in capsys.readouterr().err


def test_out_writes_one_summary_line_per_vehicle(monkeypatch, tmp_path, capsys):
    """Two vehicles, one small rung each: validity.json holds both, summary.md a line each;
    an unknown vehicle is one line, before anything is computed."""
    monkeypatch.setattr(v, "BUMP_HEIGHTS", (0.01,))
    monkeypatch.setattr(v, "DURATION", SHORT)
    out = tmp_path / "validity"
    assert main(["validity", "--vehicle", "quarter_car", "half_car", "--roads", "bump",
                 "--out", str(out)]) == 0
    lines = [ln for ln in (out / "summary.md").read_text().splitlines() if ln.startswith("- ")]
    assert [ln.split(":")[0] for ln in lines] == ["- quarter_car", "- half_car"]
    assert len(json.loads((out / "validity.json").read_text())) == 2
    assert (out / "validity-half_car.png").stat().st_size > 0
    assert main(["validity", "--vehicle", "quarter_car", "hovercraft"]) == 2
    assert "hovercraft: no such vehicle" in capsys.readouterr().err


#: The smallest rung's error on the vehicle of given free lengths [-]: at 1 mm the exact
#: motion about its equilibrium is linear to the square of its pitch, a few 1e-5 rad, and
#: the linear reference there is its linearisation; 1e-3 is far above that and far below
#: what the paper's matrices, taken at the described pose, leave (the control: 3e-2 or more,
#: the cos^2 of a 7.8 mrad pitch missing from K44 and the other gaps, at every amplitude).
FREE_SMALL_RUNG = 1e-3


def test_a_vehicle_of_given_free_lengths_is_linear_at_small_amplitude(monkeypatch):
    """The ladder's linear response is the linearisation at the equilibrium; with the
    paper's matrices at the described pose (the control) the smallest rung would err by its
    pose, not by the amplitude."""
    from pathlib import Path

    from harness.equations.deformation import assemble
    from harness.model.toml import load_model

    monkeypatch.setattr(v, "BUMP_HEIGHTS", (0.001,))
    monkeypatch.setattr(v, "DURATION", SHORT)
    model = load_model(Path(__file__).parent / "free.toml")
    (rung,) = v.validity(model, (v.Road.BUMP,)).ladders[0].rungs
    assert rung.error < FREE_SMALL_RUNG, rung
    monkeypatch.setattr(v, "reference_matrices", assemble)
    (paper,) = v.validity(model, (v.Road.BUMP,)).ladders[0].rungs
    assert paper.error > 10 * FREE_SMALL_RUNG, paper
