"""One isolated, cached virtual environment per engine release.

An engine release's environment holds the lock's versions of everything (``constraints.txt``)
except that engine's release and, only where that release requires other versions, what it
requires: the lock's pins of the engine's own dependency closure are then dropped, and the
environment records which (``Environment.relaxed``). The harness itself is the working copy,
put on the environment's path by a ``.pth`` file, so an environment is made once per engine
release, lock, Python and working copy, and reused: ``uv`` installs from its wheel cache, and the
environment is marked ready only once it is complete and imports its engine.

Environments live under ``$CROSSCHECK_ENV_CACHE`` (default ``~/.cache/crosscheck/envs``).
"""

from __future__ import annotations

import dataclasses
import enum
import fcntl
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from collections.abc import Mapping
from pathlib import Path

from harness.releases.lock import Lock, canonical, engine_family

__all__ = ["CACHE_VARIABLE", "ROOT", "Environment", "ReleaseUnavailable", "Stage",
           "environment", "environment_of", "project_dependencies", "requirement_name",
           "requirements"]

#: The environment variable naming the cache of environments.
CACHE_VARIABLE = "CROSSCHECK_ENV_CACHE"
#: The repository's root: its pyproject.toml, and the code every environment runs.
ROOT = Path(__file__).resolve().parents[2]
#: The module whose import proves an engine is usable, by engine name.
IMPORTS = {"mujoco": "mujoco", "exudyn": "exudyn", "drake": "pydrake.all"}
#: The optional dependencies an environment adds to the project's: the tests' (pytest,
#: hypothesis, rerun's catalog for the viewer tests), for the CI step that runs the engines'
#: tests at their oldest releases.
RUNNER_EXTRA = "test"
#: The marker of a complete environment (its engine, release, versions and relaxed pins).
READY = "crosscheck-environment.json"
#: Prints an interpreter's site-packages.
_PURELIB = "import sysconfig; print(sysconfig.get_paths()['purelib'])"
#: How long one installation may take [s]: a cold cache downloads a few hundred MB.
INSTALL_TIMEOUT_S = 1800


class Stage(enum.Enum):
    """Where an engine release failed before any cross-check ran."""

    INSTALL = "install"
    IMPORT = "import"


class ReleaseUnavailable(Exception):
    """An engine release could not be installed or imported (``stage``), in one line."""

    def __init__(self, stage: Stage, message: str) -> None:
        super().__init__(message)
        self.stage = stage


@dataclasses.dataclass(frozen=True)
class Environment:
    """A ready environment of one engine release.

    Parameters
    ----------
    engine, release : str
    path : Path
        The virtual environment.
    versions : mapping of str to str
        Every installed distribution's version, by canonical name.
    relaxed : tuple of str
        The lock's pins dropped because this release requires other versions.
    """

    engine: str
    release: str
    path: Path
    versions: Mapping[str, str]
    relaxed: tuple[str, ...] = ()

    @property
    def python(self) -> Path:
        """The environment's interpreter."""
        return self.path / "bin" / "python"

    def differences(self, lock: Lock) -> list[str]:
        """``"numpy 1.26.4 (lock 2.4.6)"`` for each distribution not at the lock's version."""
        return [f"{name} {version} (lock {lock.pins[name]})"
                for name, version in sorted(self.versions.items())
                if name in lock.pins and lock.pins[name] != version]


def cache_root() -> Path:
    """Where the environments live (``$CROSSCHECK_ENV_CACHE`` or ``~/.cache/crosscheck``)."""
    value = os.environ.get(CACHE_VARIABLE)
    return Path(value) if value else Path.home() / ".cache" / "crosscheck" / "envs"


def _project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def project_dependencies() -> list[str]:
    """The project's dependencies as pyproject.toml declares them."""
    return list(_project()["dependencies"])


def runner_dependencies() -> list[str]:
    """What the tests need beside the project's dependencies (its ``test`` extra)."""
    return list(_project()["optional-dependencies"][RUNNER_EXTRA])


def requirement_name(requirement: str) -> str:
    """The canonical distribution name of a requirement string."""
    return canonical(re.match(r"[A-Za-z0-9._-]+", requirement)[0])


def requirements(releases: Mapping[str, str]) -> list[str]:
    """The project's dependencies with each engine of ``releases`` at its release, and the
    tests' own dependencies (``runner_dependencies``)."""
    pinned = {canonical(e): r for e, r in releases.items()}
    out = []
    for requirement in project_dependencies():
        name = requirement_name(requirement)
        out.append(f"{name}=={pinned[name]}" if name in pinned else requirement)
    return out + runner_dependencies()


def _uv() -> str:
    from uv import find_uv_bin

    return find_uv_bin()


def _run(command: list[str], timeout: float = INSTALL_TIMEOUT_S) -> subprocess.CompletedProcess:
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False,
                          env={k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"})


def _last_line(text: str) -> str:
    lines = [line.strip(" ×╰─▶│") for line in text.splitlines() if line.strip()]
    lines = [line.removeprefix("cause: ") for line in lines]
    reasons = [line for line in lines if line.startswith("Because")]
    errors = [line for line in lines if "error" in line.lower()]
    return (reasons or errors or lines or ["(no output)"])[0 if reasons else -1][:400]


def _free(releases: Mapping[str, str], lock: Lock) -> Lock:
    """The lock without the distributions of the engines in ``releases``."""
    return lock.without([n for e in releases for n in engine_family(e, lock.pins)])


def _install(path: Path, releases: Mapping[str, str], lock: Lock) -> tuple[str, ...]:
    """Install into ``path``; the lock pins relaxed for the releases (empty if none)."""
    python = str(path / "bin" / "python")
    constraints = _free(releases, lock)
    wanted = requirements(releases)
    relaxed: tuple[str, ...] = ()
    for attempt in range(2):
        file = path / "constraints.txt"
        file.write_text(constraints.text(), encoding="utf-8")
        out = _run([_uv(), "pip", "install", "--quiet", "--python", python,
                    "--constraint", str(file), *wanted])
        if out.returncode == 0:
            return relaxed
        if attempt == 0:
            needs = _closure_of(releases) - {canonical(e) for e in releases}
            relaxed = tuple(sorted(needs & set(constraints.pins)))
            if not relaxed:
                break
            constraints = constraints.without(relaxed)
    raise ReleaseUnavailable(Stage.INSTALL, f"{_named(releases)}: cannot be installed "
                             f"({_last_line(out.stderr)})")


def _named(releases: Mapping[str, str]) -> str:
    return ", ".join(f"{e} {r}" for e, r in releases.items())


def _closure_of(releases: Mapping[str, str]) -> set[str]:
    """The distributions the engine releases require, transitively (canonical names)."""
    out = subprocess.run([_uv(), "pip", "compile", "--quiet", "--no-header", "--python-version",
                          f"{sys.version_info.major}.{sys.version_info.minor}", "-"],
                         input="".join(f"{e}=={r}\n" for e, r in releases.items()),
                         capture_output=True, text=True,
                         timeout=600, check=False)
    return set() if out.returncode else {
        canonical(line.split("==")[0]) for line in out.stdout.splitlines() if "==" in line}


def _freeze(python: Path) -> dict[str, str]:
    out = _run([_uv(), "pip", "freeze", "--python", str(python)], timeout=120)
    return {canonical(name): version for name, _, version in
            (line.partition("==") for line in out.stdout.splitlines()) if version}


def _key(releases: Mapping[str, str], lock: Lock) -> str:
    # The working copy too: its .pth is in the environment, and another worktree's must not be.
    text = json.dumps([sys.version, str(ROOT), requirements(releases),
                       _free(releases, lock).text()])
    named = "-".join(f"{e}-{r}" for e, r in sorted(releases.items()))
    return f"{named}-{hashlib.sha256(text.encode()).hexdigest()[:12]}"


def environment(engine: str, release: str, lock: Lock, *, cache: Path | None = None
                ) -> Environment:
    """The ready environment of ``engine`` at ``release`` (see ``environment_of``)."""
    return environment_of({engine: release}, lock, cache=cache)


def environment_of(releases: Mapping[str, str], lock: Lock, *, cache: Path | None = None
                   ) -> Environment:
    """The ready environment with each engine of ``releases`` at its release, the rest at the
    lock's versions; made if it is not cached.

    Raises
    ------
    ReleaseUnavailable
        ``Stage.INSTALL`` when the release (or what it requires) cannot be installed, for an
        unknown release too; ``Stage.IMPORT`` when it installs but its engine does not import.
    """
    root = Path(cache) if cache is not None else cache_root()
    root.mkdir(parents=True, exist_ok=True)
    path = root / _key(releases, lock)
    engine, release = ", ".join(releases), ", ".join(releases.values())
    with open(root / f"{path.name}.lock", "w") as guard:
        fcntl.flock(guard, fcntl.LOCK_EX)  # one maker per environment; the others reuse it
        ready = path / READY
        if ready.exists():
            data = json.loads(ready.read_text(encoding="utf-8"))
            return Environment(engine, release, path, data["versions"], tuple(data["relaxed"]))
        shutil.rmtree(path, ignore_errors=True)  # an incomplete one, from a stopped run
        made = _run([_uv(), "venv", "--quiet", "--python", sys.executable, str(path)], 300)
        if made.returncode:
            raise ReleaseUnavailable(Stage.INSTALL, f"{_named(releases)}: no environment "
                                     f"({_last_line(made.stderr)})")
        relaxed = _install(path, releases, lock)
        python = path / "bin" / "python"
        site = _run([str(python), "-c", _PURELIB], 60).stdout.strip()
        Path(site, "crosscheck-working-copy.pth").write_text(f"{ROOT}\n", encoding="utf-8")
        for name in releases:
            probe = _run([str(python), "-c", f"import {IMPORTS.get(name, name)}"], 300)
            if probe.returncode:
                raise ReleaseUnavailable(Stage.IMPORT, f"{name} {releases[name]}: installs but "
                                         f"does not import ({_last_line(probe.stderr)})")
        versions = _freeze(python)
        partial = path / f".{READY}"
        partial.write_text(json.dumps({"releases": dict(releases),
                                       "versions": versions, "relaxed": list(relaxed)},
                                      indent=1), encoding="utf-8")
        partial.replace(ready)
        return Environment(engine, release, path, versions, relaxed)
