"""The convergence study's CPU times and the work-precision table read from them."""

from __future__ import annotations

import math

from harness.check.convergence import ConvergenceStudy, study
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle
from harness.nightly.report import WORK_PRECISION_ERRORS, work_precision_lines
from harness.sources import Source


def _cells(lines):
    rows = [r for r in lines if r.startswith("| ") and "source" not in r]
    return [c.strip().rstrip("*") for r in rows for c in r.strip("|").split("|")[2:]]


def test_a_study_times_each_step_and_the_table_reads_them():
    """Positive, finite CPU seconds per step; the table has one positive, finite cell per
    error. Nothing is asserted about the values."""
    model = load_vehicle()
    scenario = get_scenario("convergence-10")
    c = study(model, scenario.excitation(model), scenario=scenario.name,
              source=Source.MUJOCO, integrator="rk4", t_end=0.5,
              ladder=(4e-3, 2e-3, 1e-3))
    assert len(c.seconds) == 3 and all(s > 0 and math.isfinite(s) for s in c.seconds)
    cells = _cells(work_precision_lines([c]))
    assert len(cells) == len(WORK_PRECISION_ERRORS)
    assert all(float(x) > 0 and math.isfinite(float(x)) for x in cells)


def test_a_study_without_usable_times_says_so():
    """Negative control: non-finite CPU times give 'n/a', which the check above refuses."""
    broken = ConvergenceStudy("convergence-10", "mujoco", "rk4", (2e-3, 1e-3), (1e-4, 1e-5),
                              4.0, (3.3,), (math.nan, math.nan))
    cells = _cells(work_precision_lines([broken]))
    assert cells == ["n/a"] * len(WORK_PRECISION_ERRORS)
