"""The history of runs (one JSON line per run) and drift: key errors that grew since the last.

A sink of ``harness.nightly.metrics``: each run appends its key metrics and its vehicle; the
next run compares its own with the last line of the same vehicle. The history can never break a
run: a damaged line (not UTF-8, not JSON, not an object, no metrics) is skipped with a warning
naming its line number; a history that cannot be read or written is a failure of the history
stage, and the run still completes. Appends are one ``write`` of one whole line under an
exclusive lock, and start on a new line even after a truncated last line, so concurrent runs
lose nothing.
"""

from __future__ import annotations

import dataclasses
import fcntl
import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path

from harness.nightly.files import json_safe
from harness.nightly.metrics import ORDER_PREFIX, key_metrics
from harness.nightly.pipeline import RunResult

__all__ = ["DRIFT_FACTOR", "DRIFT_FLOOR", "Drift", "DriftCheck", "History", "append_history",
           "append_line",
           "check_drift", "drift", "read_history", "vehicle_of", "version_changes"]

#: A key error that grows by more than this factor since the previous run is flagged as drift
#: even while within tolerance: errors of a deterministic computation on the same machine
#: repeat to a few percent, so a factor of 2 is a real change.
DRIFT_FACTOR = 2.0
#: Errors below this are round-off noise, whose ratios mean nothing; drift ignores them.
DRIFT_FLOOR = 1e-12


#: Mode of a new history file (readable by all, as the rest of the report).
HISTORY_MODE = 0o644


@dataclasses.dataclass(frozen=True)
class History:
    """What could be read of a history file.

    Parameters
    ----------
    path : Path
    runs : tuple of dict
        The valid lines (objects with a ``metrics`` object), oldest first.
    warnings : tuple of str
        One per skipped line, naming its line number.
    error : str
        Why the file could not be read at all ("" when it could).
    """

    path: Path
    runs: tuple[dict, ...] = ()
    warnings: tuple[str, ...] = ()
    error: str = ""

    def to_json(self) -> dict:
        return {"path": str(self.path), "runs": len(self.runs), "warnings": list(self.warnings),
                "error": self.error}


def _parse(number: int, raw: bytes) -> tuple[dict | None, str]:
    try:
        value = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        return None, f"line {number}: not UTF-8"
    except json.JSONDecodeError as exc:
        return None, f"line {number}: not JSON ({exc.msg})"
    if not isinstance(value, dict):
        return None, f"line {number}: not a JSON object"
    if not isinstance(value.get("metrics"), dict):
        return None, f"line {number}: no metrics object"
    return value, ""


def read_history(path: Path) -> History:
    """The runs recorded so far in ``path`` (missing: none), skipping damaged lines."""
    path = Path(path)
    if not path.exists():
        return History(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        return History(path, error=f"history {path}: cannot be read ({exc.strerror or exc})")
    runs, warnings = [], []
    for number, raw in enumerate(data.split(b"\n"), start=1):
        if not raw.strip():
            continue
        value, warning = _parse(number, raw)
        if value is None:
            warnings.append(f"history {path} {warning}: skipped")
        else:
            runs.append(value)
    return History(path, tuple(runs), tuple(warnings))


@dataclasses.dataclass(frozen=True)
class Drift:
    """One key error that grew by more than ``DRIFT_FACTOR`` since the previous run, and the
    dependency changes between the two runs (``"mujoco 4.0.1 -> 4.2.0"``; "" when none)."""

    metric: str
    previous: float
    now: float
    factor: float
    versions: str = ""

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


@dataclasses.dataclass(frozen=True)
class DriftCheck:
    """The drift check of a run against the last line of the history.

    Parameters
    ----------
    checked : bool
        False on a first run (no earlier line): drift was not checked.
    previous_run : str or None
        The run compared with.
    drifted : tuple of Drift
    note : str
        Why drift was not checked ("" when it was).
    version_changes : tuple of str
        The dependencies whose versions differ between the two runs (``"mujoco 4.0.1 ->
        4.2.0"``): the comparison is across versions when there are any.
    """

    checked: bool
    previous_run: str | None
    drifted: tuple[Drift, ...]
    note: str = ""
    version_changes: tuple[str, ...] = ()

    def to_json(self) -> dict:
        return {"checked": self.checked, "previous_run": self.previous_run,
                "drifted": [d.to_json() for d in self.drifted], "note": self.note,
                "version_changes": list(self.version_changes)}


def vehicle_of(provenance: Mapping) -> dict | None:
    """What identifies a run's vehicle in the history: its name and its ``fingerprint`` (the
    description and its values, not the path it was read from, which differs between
    checkouts); None if the run recorded none."""
    model = provenance.get("model")
    if not isinstance(model, Mapping):
        return None
    return json_safe({k: model.get(k) for k in ("name", "fingerprint")})


def check_drift(result: RunResult, previous: Sequence[Mapping]) -> DriftCheck:
    """Drift of ``result``'s key metrics against the last run of the same vehicle in
    ``previous`` (``vehicle_of``): another vehicle's errors are another vehicle's, and a run of
    ``--model FILE`` beside the default run's history would otherwise drift against the half
    car. A line that names no vehicle (written before lines did) counts as the same: once,
    after the upgrade, such a line of another vehicle is compared."""
    vehicle = vehicle_of(result.provenance)
    same = [line for line in previous
            if vehicle is None or line.get("vehicle") in (None, vehicle)]
    last = same[-1] if same else None
    if last is None:
        note = ("first run: no earlier run in the history" if not previous else
                f"first run of vehicle {vehicle['name']} (fingerprint "
                f"{vehicle['fingerprint']}) in the history")
        return DriftCheck(False, None, (), note)
    changes = version_changes(last.get("versions"), result.provenance.get("versions", {}))
    found = drift(key_metrics(result), last["metrics"])
    joined = ", ".join(changes)
    return DriftCheck(True, last.get("run_id"), tuple(Drift(**d, versions=joined) for d in found),
                      version_changes=tuple(changes))


def version_changes(before: Mapping[str, str] | None, now: Mapping[str, str]) -> list[str]:
    """``"mujoco 4.0.1 -> 4.2.0"`` for every package whose version differs between two runs;
    a previous run that recorded no versions says so."""
    if not isinstance(before, Mapping):
        return ["versions of the previous run unknown (its history line names none)"]
    return [f"{name} {before.get(name, 'not recorded')} -> {version}"
            for name, version in now.items() if before.get(name) != version]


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


def history_line(result: RunResult, passed: bool) -> dict:
    """The line one run appends: id, start, commit, versions, verdict and key metrics."""
    return json_safe({"run_id": result.run_id, "started": result.provenance["started"],
                      "git_commit": result.provenance["git_commit"],
                      "versions": result.provenance.get("versions", {}),
                      "vehicle": vehicle_of(result.provenance), "passed": passed,
                      "metrics": key_metrics(result)})


def append_history(path: Path, result: RunResult, *, passed: bool) -> None:
    """Append this run's line (see ``append_line``)."""
    append_line(path, history_line(result, passed))


def append_line(path: Path, record: Mapping) -> None:
    """Append ``record`` as one JSON line: one ``write`` under an exclusive ``flock``, after a
    newline if the file does not end in one (a truncated last line stays a line of its own).

    Raises
    ------
    OSError
        If the file cannot be opened, locked or written (the caller records it).
    """
    line = json.dumps(record).encode("utf-8") + b"\n"
    fd = os.open(path, os.O_RDWR | os.O_APPEND | os.O_CREAT, HISTORY_MODE)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        size = os.fstat(fd).st_size
        if size and os.pread(fd, 1, size - 1) != b"\n":
            line = b"\n" + line
        os.write(fd, line)
        os.fsync(fd)
    finally:
        os.close(fd)  # closing releases the lock
