"""The history of runs (one JSON line per run) and drift: key errors that grew since the last.

A sink of ``harness.nightly.metrics``: each run appends its key metrics; the next run compares
its own with the last line's.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

from harness.nightly.files import json_safe
from harness.nightly.metrics import ORDER_PREFIX, key_metrics
from harness.nightly.pipeline import RunResult

__all__ = ["DRIFT_FACTOR", "DRIFT_FLOOR", "append_history", "drift", "read_history"]

#: A key error that grows by more than this factor since the previous run is flagged as drift
#: even while within tolerance: errors of a deterministic computation on the same machine
#: repeat to a few percent, so a factor of 2 is a real change.
DRIFT_FACTOR = 2.0
#: Errors below this are round-off noise, whose ratios mean nothing; drift ignores them.
DRIFT_FLOOR = 1e-12


def read_history(path: Path) -> list[dict]:
    """The runs recorded so far (a damaged line is skipped, not fatal)."""
    if not path.exists():
        return []
    out = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return out


def drift(now: Mapping[str, float], previous: Mapping[str, float] | None) -> list[dict]:
    """Key errors that grew by more than ``DRIFT_FACTOR`` since the previous run."""
    if not previous:
        return []
    out = []
    for name, value in now.items():
        before = previous.get(name)
        if name.startswith(ORDER_PREFIX) or before is None:
            continue
        if not (isinstance(value, float) and isinstance(before, float)):
            continue
        if value <= DRIFT_FLOOR:
            continue
        factor = value / max(before, DRIFT_FLOOR)
        if factor > DRIFT_FACTOR:
            out.append({"metric": name, "previous": before, "now": value, "factor": factor})
    return out


def history_line(result: RunResult) -> dict:
    """The line one run appends: id, start, commit, verdict and key metrics."""
    return json_safe({"run_id": result.run_id, "started": result.provenance["started"],
                      "git_commit": result.provenance["git_commit"], "passed": result.passed,
                      "metrics": key_metrics(result)})


def append_history(path: Path, result: RunResult) -> None:
    """Append one line for this run (O_APPEND: concurrent runs do not interleave lines)."""
    with open(path, "a", encoding="utf-8") as handle:
        handle.write(json.dumps(history_line(result)) + "\n")
