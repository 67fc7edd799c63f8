"""A run's folder: claimed by exclusively creating its summary.json, never overwritten, and
marked interrupted (keeping what it holds) when a signal stops the run."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import sys
from pathlib import Path

from harness.errors import BadInput
from harness.nightly.files import json_safe, write_atomic
from harness.nightly.signals import Interrupted, ignored

__all__ = ["DEFAULT_REPORTS", "PARTIAL", "SUMMARY", "claim", "mark_interrupted"]

#: Where runs go unless ``--out`` says otherwise (relative to the working directory).
DEFAULT_REPORTS = Path("reports")
#: The file whose exclusive creation claims a run's folder.
SUMMARY = "summary.json"
#: The suffix of a recording being written (``.<name>.rrd.partial``): never a finished file.
PARTIAL = ".partial"


def claim(out: str | None, run_id: str) -> Path:
    """Create or adopt the run's folder and claim it by creating its summary.json exclusively."""
    path = Path(out) if out else DEFAULT_REPORTS / run_id
    try:
        path.mkdir(parents=True, exist_ok=True)
        if any(p.name != SUMMARY for p in path.iterdir()):
            raise BadInput(f"--out {path}: exists and is not empty (runs never overwrite "
                           "each other)")
        fd = os.open(path / SUMMARY, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        if not path.is_dir():
            raise BadInput(f"--out {path}: exists and is not a folder") from None
        raise BadInput(f"--out {path}: exists and is not empty (runs never overwrite each "
                       "other)") from None
    except NotADirectoryError:
        raise BadInput(f"--out {path}: a parent is not a folder") from None
    except OSError as exc:
        raise BadInput(f"--out {path}: cannot be created ({exc.strerror or exc})") from None
    os.close(fd)
    return path


def mark_interrupted(folder: Path, run_id: str, exc: Interrupted | KeyboardInterrupt,
                 stage: str, last: str = "") -> int:
    """Mark the summary interrupted (keeping what it already holds); return the exit status.

    ``last`` is the latest progress line (the unit the job was at, e.g. ``scenario iso-b-20
    drake``), kept as ``interrupted.last``.
    """
    status = exc.status if isinstance(exc, Interrupted) else 130
    name = signal.Signals(status - 128).name
    with ignored():
        try:
            summary = json.loads((folder / SUMMARY).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            summary = {"run_id": run_id}
        for partial in folder.glob(f".*{PARTIAL}"):  # a recording its killed worker left
            with contextlib.suppress(OSError):
                partial.unlink()
        summary.update(status="interrupted", passed=False, verdict=f"INTERRUPTED ({name})",
                       interrupted={"signal": name, "stage": stage, "last": last})
        with contextlib.suppress(OSError):
            write_atomic(folder / SUMMARY, json.dumps(json_safe(summary), indent=1))
    print(f"crosscheck: interrupted by {name} during {stage}; {folder} holds only complete "
          "files and a summary marked interrupted", file=sys.stderr)
    return status
