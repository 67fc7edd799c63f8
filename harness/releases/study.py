"""The cross-check run in one engine release's environment, and what came of it.

Each release's environment (``environment``) runs the harness of this working copy: first
the engine alone builds and linearises the vehicle (``crosscheck matrices``), so that a
release whose adapter cannot build the model is told apart from one whose numbers changed;
then the nightly cross-check on that engine (``crosscheck run --engines ENGINE``: matrices,
modes, every scenario's response, the convergence orders), whose summary.json gives the key
metrics and the tolerances their checks judged them by.
"""

from __future__ import annotations

import dataclasses
import enum
import json
import os
import shlex
import subprocess
import time
from collections.abc import Mapping
from pathlib import Path

from harness.releases.environment import Environment, ReleaseUnavailable, environment
from harness.releases.lock import Lock

__all__ = ["ReleaseRun", "Outcome", "run_release"]

#: How long one release's cross-check may take [s] (it takes well under a minute).
RUN_TIMEOUT_S = 1800


class Outcome(enum.Enum):
    """What one release's run came to. Only ``OK`` and ``CHECKS_FAILED`` have numbers."""

    OK = "ok"
    CHECKS_FAILED = "checks failed"
    INSTALL_FAILED = "install failed"
    IMPORT_FAILED = "import failed"
    BUILD_FAILED = "build failed"
    RUN_FAILED = "run failed"

    @property
    def measured(self) -> bool:
        """Whether the run produced key metrics."""
        return self in (Outcome.OK, Outcome.CHECKS_FAILED)


@dataclasses.dataclass(frozen=True)
class ReleaseRun:
    """One release's cross-check.

    Parameters
    ----------
    engine, release : str
    outcome : Outcome
    message : str
        One line: the run's verdict, or why it failed.
    metrics, tolerances : mapping
        The run's ``key_metrics`` and ``key_tolerances`` (empty unless measured).
    versions : mapping of str to str
        The distributions that differ from the lock in this environment (``"numpy"`` ...).
    folder : Path or None
        The run's own report.
    seconds : float
        Wall time of the release, the environment included [s].
    command : str
        The command that reproduces the run.
    """

    engine: str
    release: str
    outcome: Outcome
    message: str
    metrics: Mapping[str, float] = dataclasses.field(default_factory=dict)
    tolerances: Mapping[str, float | None] = dataclasses.field(default_factory=dict)
    versions: tuple[str, ...] = ()
    folder: Path | None = None
    seconds: float = 0.0
    command: str = ""

    def to_json(self) -> dict:
        return {"engine": self.engine, "release": self.release, "outcome": self.outcome.value,
                "message": self.message, "versions_differing_from_lock": list(self.versions),
                "folder": str(self.folder) if self.folder else None, "seconds": self.seconds,
                "command": self.command, "metrics": dict(self.metrics),
                "tolerances": dict(self.tolerances)}


def _child(python: Path, args: list[str], timeout: float) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    try:
        return subprocess.run([str(python), "-m", "harness", *args], capture_output=True,
                              text=True, timeout=timeout, env=env, check=False)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(args, -1, "", f"timed out after {timeout:g} s")


def _last_line(text: str) -> str:
    lines = [line.strip() for line in text.splitlines() if line.strip()
             and not line.startswith("crosscheck: warning:")]
    return (lines or ["(no output)"])[-1][:400]


def run_release(engine: str, release: str, folder: Path, lock: Lock, *, vehicle: str,
                cache: Path | None = None) -> ReleaseRun:
    """Make (or reuse) the release's environment and run the cross-check in it.

    Parameters
    ----------
    engine, release : str
        The engine and its release on the package index.
    folder : Path
        Where the run's report goes (must not exist).
    lock : Lock
        The versions of everything else.
    vehicle : str
        The shipped vehicle checked.
    cache : Path, optional
        The environments' cache (default ``environment.cache_root()``).
    """
    start = time.perf_counter()

    def done(outcome: Outcome, message: str, env: Environment | None = None, **fields):
        return ReleaseRun(engine, release, outcome, message,
                          versions=tuple(env.differences(lock)) if env else (),
                          seconds=time.perf_counter() - start, **fields)
    try:
        env = environment(engine, release, lock, cache=cache)
    except ReleaseUnavailable as exc:
        outcome = {"install": Outcome.INSTALL_FAILED, "import": Outcome.IMPORT_FAILED}
        return done(outcome[exc.stage.value], str(exc))
    build = _child(env.python, ["matrices", "--source", engine, "--vehicle", vehicle,
                                "--format", "json"], RUN_TIMEOUT_S)
    if build.returncode:
        return done(Outcome.BUILD_FAILED, f"{engine} {release}: the model does not build: "
                    f"{_last_line(build.stderr)}", env)
    args = ["run", "--vehicle", vehicle, "--engines", engine, "--out", str(folder),
            "--history", str(folder.parent / f"{folder.name}.history.jsonl"),
            "--no-sensitivity", "--no-record"]
    command = shlex.join([str(env.python), "-m", "harness", *args])
    run = _child(env.python, args, RUN_TIMEOUT_S)
    summary_path = folder / "summary.json"
    try:
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
        metrics, tolerances = summary["key_metrics"], summary["key_tolerances"]
    except (OSError, ValueError, KeyError, TypeError):
        return done(Outcome.RUN_FAILED, f"{engine} {release}: the run left no summary "
                    f"(exit {run.returncode}: {_last_line(run.stderr)})", env, folder=folder,
                    command=command)
    outcome = Outcome.OK if run.returncode == 0 and summary.get("passed") else \
        Outcome.CHECKS_FAILED
    return done(outcome, str(summary.get("verdict", "")), env, metrics=metrics,
                tolerances=tolerances, folder=folder, command=command)
