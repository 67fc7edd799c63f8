"""What produced a run: its id, versions, commit, machine, parameters and configuration."""

from __future__ import annotations

import dataclasses
import hashlib
import platform
import secrets
import subprocess
import sys
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path

__all__ = ["PROVENANCE_PACKAGES", "new_run_id", "provenance"]

#: The packages whose versions a run records.
PROVENANCE_PACKAGES = ("crosscheck", "numpy", "scipy", "sympy", "mujoco", "exudyn",
                       "drake", "rerun-sdk", "matplotlib")
#: How long ``git rev-parse`` may take before the commit is recorded as unknown [s].
GIT_TIMEOUT = 10


def new_run_id() -> str:
    """A UTC timestamp and a random suffix: runs never collide."""
    return datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ") + "-" + secrets.token_hex(3)


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).parent, timeout=GIT_TIMEOUT, check=False)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):  # no git, or it hung (TimeoutExpired)
        return "unknown"


def _version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def fingerprint(model) -> str:
    """What the vehicle is, whatever file it came from: a hash of the description with its
    values (everything ``Model`` holds but ``origin``, which names a path that differs between
    checkouts, and a file copied elsewhere is the same vehicle). 16 hex digits of SHA-256."""
    text = repr(dataclasses.replace(model, origin=""))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def provenance(run_id: str, model, config) -> dict:
    """The provenance block of a run.

    Parameters
    ----------
    run_id : str
    model : harness.model.description.Model
        The vehicle checked (its name, origin, parameter values and ``fingerprint`` are
        recorded).
    config : harness.nightly.pipeline.RunConfig
        The run's configuration (``to_json()`` is recorded).
    """
    return {
        "run_id": run_id,
        "started": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_commit": _git_commit(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "versions": {name: _version(name) for name in PROVENANCE_PACKAGES},
        "model": {"name": model.name, "origin": model.origin, "parameters": model.values,
                  "fingerprint": fingerprint(model)},
        "config": config.to_json(),
    }
