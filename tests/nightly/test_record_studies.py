"""The studies' tabs: Work-precision in the convergence scenario's recording, and
``frequency.rrd``'s Frequency tab, read back equal to the results they draw.

The studies are made up (a convergence study is frozen numbers; a frequency check is the exact
lines and a measurement off them), so that the tabs are tested without running an engine.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from recording_case import record_case

from harness.check.compare import Tolerance, Verdict
from harness.check.convergence import ConvergenceStudy
from harness.check.frequency_check import FrequencyCheck
from harness.check.frequency_model import LineCoefficients
from harness.errors import BadInput
from harness.nightly import record
from harness.nightly.record.studies import (
    FREQUENCY_ROOT,
    WORK_PRECISION_ROOT,
    record_frequency,
)

#: Diagrams are stored as float32 decades: 2^-24 of a decade of up to 16 is 1e-6 of a value
#: (ln 10 x 16 x 6e-8 = 2.2e-6), so 1e-5 relative.
DECADES = Tolerance("DECADES_RTOL", 1e-5, "float32 storage of log10 of each value")

STUDIES = (
    ConvergenceStudy("convergence-10", "mujoco", "rk4", (4e-3, 2e-3, 1e-3), (2e-5, 1.3e-6, 8e-8),
                     4.0, (3.9, 4.0), (0.011, 0.021, 0.043)),
    ConvergenceStudy("convergence-10", "mujoco", "euler", (4e-3, 2e-3, 1e-3),
                     (3e-2, 1.5e-2, 7.6e-3), 1.0, (1.0, 1.0), (0.008, 0.016, 0.031)),
    ConvergenceStudy("convergence-10", "exudyn", "trapezoidal", (4e-3, 2e-3, 1e-3),
                     (4e-4, 1e-4, 2.5e-5), 2.0, (2.0, 2.0), (0.05, 0.1, 0.2)),
)


def frequency_check(source: str = "mujoco", error: float = 0.3, seed: int = 0
                    ) -> FrequencyCheck:
    """A check whose measured lines are off the exact ones by ``error`` of the tightest of
    its bounds (amplitude, gain, phase; a random direction per line and coordinate): passes
    for ``error`` < 1."""
    rng = np.random.default_rng(seed)
    f = np.geomspace(0.5, 30.0, 8)
    exact = (1e-3 / (1 + 1j * f[:, None] / np.array([1.2, 9.0])[None, :])).astype(complex)
    bound = np.array([2e-8, 5e-9])
    at = FrequencyCheck(source, "rk4", "road at 20 m/s", f, exact, exact, bound, 1e-6,
                        np.full(len(f), 1e-3, complex), 1e-3, np.ones(exact.shape),
                        np.full(exact.shape, 1e-7), LineCoefficients(2.0, 0.05, 0.02))
    # |delta| relative moves the gain by at most |delta| and the phase by arcsin |delta|
    relative = np.minimum(bound[None, :] / np.abs(exact),
                          np.minimum(at.gain_bound, np.sin(at.phase_bound)))
    turn = np.exp(2j * np.pi * rng.random(exact.shape))
    return dataclasses.replace(at, measured=exact * (1 + error * relative * turn))


def test_work_precision_tab_holds_each_timed_study(tmp_path):
    studies = (*STUDIES, dataclasses.replace(STUDIES[0], integrator="untimed", seconds=()))
    case = record_case(tmp_path / "c.rrd", ("mujoco",), studies=studies)
    drawn = case.contents.diagrams[WORK_PRECISION_ROOT]
    assert set(drawn) == {"mujoco rk4", "mujoco euler", "exudyn trapezoidal"}
    for s in STUDIES:
        points = drawn[f"{s.source} {s.integrator}"]
        np.testing.assert_allclose(points[:, 0], s.seconds, rtol=DECADES.value)
        np.testing.assert_allclose(points[:, 1], s.errors, rtol=DECADES.value)
    assert any(n.startswith("largest peak-normalised") for n in case.contents.view_names)
    assert WORK_PRECISION_ROOT in case.contents.entity_paths


def test_negative_control_a_recording_without_studies_has_no_work_precision_tab(tmp_path):
    case = record_case(tmp_path / "c.rrd", ("mujoco",))
    assert WORK_PRECISION_ROOT not in case.contents.diagrams
    assert not any(e.startswith(WORK_PRECISION_ROOT) for e in case.contents.entity_paths)


def test_a_passing_checks_errors_lie_within_their_bounds():
    c = frequency_check(error=0.999)
    assert c.verdict is Verdict.PASS
    assert np.all(c.line_gain_error <= c.line_gain_bound)
    assert np.all(c.line_phase_error <= c.line_phase_bound)


def test_negative_control_a_failing_check_leaves_its_gain_bound():
    c = frequency_check(error=1.0)
    off = dataclasses.replace(c, measured=c.exact * (1 + 2 * c.gain_bound))
    assert off.verdict is Verdict.FAIL
    assert np.all(off.line_gain_error > off.line_gain_bound)


@pytest.fixture(scope="module")
def frequency_file(tmp_path_factory):
    checks = (frequency_check("mujoco"), frequency_check("exudyn", error=3.0, seed=1))
    path = tmp_path_factory.mktemp("freq") / "frequency.rrd"
    info = record_frequency(path, checks, report_text="# Frequency\n",
                            properties={"run_id": "test"})
    return checks, info, record.read_back(path)


def test_frequency_tab_holds_gain_phase_and_ratio_with_bounds(frequency_file):
    checks, info, contents = frequency_file
    assert info.path.stat().st_size == info.bytes
    for c in checks:
        name = f"{c.source} {c.integrator}"
        for diagram, errors, bound in (("gain", c.line_gain_error, c.line_gain_bound),
                                       ("phase", c.line_phase_error, c.line_phase_bound)):
            drawn = contents.diagrams[f"{FREQUENCY_ROOT}/{diagram}"]
            np.testing.assert_allclose(drawn[name][:, 0], c.frequency_hz, rtol=DECADES.value)
            np.testing.assert_allclose(drawn[name][:, 1], errors, rtol=DECADES.value)
            np.testing.assert_allclose(drawn[f"{name} bound"][:, 1], bound, rtol=DECADES.value)
        ratio = contents.diagrams[f"{FREQUENCY_ROOT}/ratio"]
        np.testing.assert_allclose(ratio[name][:, 1], c.line_ratio, rtol=DECADES.value)
    assert contents.texts["/report"].startswith("# Frequency")
    titles = contents.view_names
    for quantity in ("|gain error|", "|phase error|", "error over its bound"):
        assert any(t.startswith(quantity) for t in titles), (quantity, titles)


def test_frequency_tab_shows_a_pass_below_its_line_and_a_fail_above(frequency_file):
    """The passing engine's points sit at or below the bound they are judged by; the failing
    one (3 times its bound, the control) has points above it."""
    _, _, contents = frequency_file
    ratio = contents.diagrams[f"{FREQUENCY_ROOT}/ratio"]
    assert np.all(ratio["mujoco rk4"][:, 1] <= 1.0)
    assert np.any(ratio["exudyn rk4"][:, 1] > 1.0)
    np.testing.assert_allclose(ratio["bound (pass at or below)"][:, 1], 1.0,
                               rtol=DECADES.value)
    gain = contents.diagrams[f"{FREQUENCY_ROOT}/gain"]
    assert np.all(gain["mujoco rk4"][:, 1] <= gain["mujoco rk4 bound"][:, 1] * (1 + 1e-5))


def test_frequency_tab_draws_each_engines_transfer_and_line_powers_over_the_exact(
        frequency_file):
    """On the coordinate the drive moves most (the second of the made checks: its pole at
    9 Hz keeps its lines the larger): the exact curve once, each engine's measured gain and
    powers, read back equal; the control: the engine 3 times its bound off is drawn off the
    exact."""
    checks, _, contents = frequency_file
    j = 1
    transfer = contents.diagrams[f"{FREQUENCY_ROOT}/transfer"]
    power = contents.diagrams[f"{FREQUENCY_ROOT}/power"]
    exact = checks[0].exact[:, j]
    np.testing.assert_allclose(transfer["exact"][:, 1], np.abs(exact) / 1e-3,
                               rtol=DECADES.value)
    np.testing.assert_allclose(power["exact"][:, 1], np.abs(exact) ** 2 / 2, rtol=DECADES.value)
    for c in checks:
        name = f"{c.source} {c.integrator}"
        np.testing.assert_allclose(transfer[name][:, 1], np.abs(c.measured[:, j]) / 1e-3,
                                   rtol=DECADES.value)
        np.testing.assert_allclose(power[name][:, 1], np.abs(c.measured[:, j]) ** 2 / 2,
                                   rtol=DECADES.value)
    assert not np.allclose(transfer["exudyn rk4"][:, 1], transfer["exact"][:, 1], rtol=1e-7,
                           atol=0)
    assert any(t.startswith("gain |coordinate 2|") for t in contents.view_names)


def test_no_frequency_check_is_refused(tmp_path):
    with pytest.raises(BadInput, match="no frequency check"):
        record_frequency(tmp_path / "f.rrd", (), report_text="", properties={})
