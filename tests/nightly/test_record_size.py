"""The size of a recording, held per case against the size today's files had.

The control is a size recorded from the files of commit 3ddbe55 (before the compact series),
not that writer kept alive: each was measured as ``record_case(path, sources).info.bytes``
(``tests/nightly/recording_case.py``: the smooth bump, the exact reference and fake engines).
The budget covers what the convergence scenario's recording adds, its Work-precision tab (each
case is also held with the convergence studies), and ``frequency.rrd``.
"""

from __future__ import annotations

import dataclasses

import pytest
from recording_case import record_case
from test_record_studies import STUDIES, frequency_check

from harness.nightly.record.diagrams import Diagram
from harness.nightly.record.studies import record_frequency

#: Bytes of the test case's recording at commit 3ddbe55, by fake engines recorded (measured
#: 2026-12-23 with rerun-sdk 0.41.0: one Scalars entity per series, float64, 100 frames/s).
TODAY_BYTES = {(): 1_210_243, ("mujoco",): 2_303_310, ("mujoco", "exudyn"): 3_349_430}
#: The budget of each case, a fraction of its size at 3ddbe55: about 5 % above what the writer
#: gives on it with the Work-precision tab (0.399, 0.358, 0.285, measured 2026-12-24; headroom
#: for rerun's chunking). The fixed cost of a file, its blueprint (a chunk and a few footer
#: columns of about 0.6 kB each per view), weighs most on the smallest case. Issue #27 asks
#: for 0.2 of the default run's files: the README's Recordings section says where they are.
BUDGET_FRACTION = {(): 0.42, ("mujoco",): 0.375, ("mujoco", "exudyn"): 0.30}


def budget(sources: tuple[str, ...]) -> float:
    """The size a recording of the test case with ``sources`` may have [B]."""
    return BUDGET_FRACTION[sources] * TODAY_BYTES[sources]


@pytest.mark.parametrize("studies", [(), STUDIES], ids=["scenario", "with-work-precision"])
@pytest.mark.parametrize("sources", list(TODAY_BYTES), ids=["reference-only", "two", "three"])
def test_recording_is_within_its_size_budget(tmp_path, sources, studies):
    size = record_case(tmp_path / "case.rrd", sources, studies=studies).info.bytes
    assert size <= budget(sources), (size, budget(sources))


@pytest.mark.parametrize("sources", list(TODAY_BYTES), ids=["reference-only", "two", "three"])
def test_negative_control_todays_size_fails_the_budget(sources):
    assert TODAY_BYTES[sources] > budget(sources)


#: The budget of ``frequency.rrd`` for three engines' checks [B]: about 5 % above what the
#: writer gives (146.7 kB, measured 2026-12-23 with rerun-sdk 0.41.0, with the transfer and the
#: line powers; 109 kB before them; nearly all of it the fixed cost of its 7 entities, 10 views
#: and containers and its properties, a chunk of a few kB each).
FREQUENCY_BUDGET = 154_000


def _frequency_bytes(path) -> int:
    checks = [frequency_check(s, seed=k) for k, s in enumerate(("mujoco", "exudyn", "drake"))]
    return record_frequency(path, checks, report_text="# Frequency\n",
                            properties={"run_id": "test-run-0001"}).bytes


def test_frequency_recording_is_within_its_size_budget(tmp_path):
    size = _frequency_bytes(tmp_path / "frequency.rrd")
    assert size <= FREQUENCY_BUDGET, (size, FREQUENCY_BUDGET)


def test_negative_control_one_entity_per_curve_fails_the_frequency_budget(tmp_path,
                                                                         monkeypatch):
    """The layout the recordings left behind (an entity per line) on the same checks."""
    whole = Diagram.log

    def per_curve(self, rec, written):
        for k, curve in enumerate(self.curves):
            whole(dataclasses.replace(self, entity=f"{self.entity}/{k}", curves=(curve,)), rec,
                  written)

    monkeypatch.setattr(Diagram, "log", per_curve)
    size = _frequency_bytes(tmp_path / "frequency.rrd")
    assert size > FREQUENCY_BUDGET, (size, FREQUENCY_BUDGET)
