"""The lock: the exact versions CI passed with, and the installed versions against it.

The lock is a pip constraints file, ``constraints.txt`` at the repository's root, written by
``pip freeze`` from the environment ``.ci/run`` passed in. The README's two commands install
with it (``pip install -c constraints.txt``), so a fresh clone gets what was tested; every run
says in one line when the installed engines differ from it.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from importlib import metadata
from pathlib import Path

from harness.errors import BadInput

__all__ = ["ENGINE_DISTRIBUTIONS", "LOCK_PATH", "Lock", "canonical", "engine_family",
           "engine_lock_warning", "engine_versions", "installed_versions", "lock_differences",
           "read_lock"]

#: The lock file, at the repository's root beside pyproject.toml.
LOCK_PATH = Path(__file__).resolve().parents[2] / "constraints.txt"
#: The engines' distributions on the package index, by engine name.
ENGINE_DISTRIBUTIONS = {"mujoco": "mujoco", "exudyn": "exudyn", "drake": "drake"}
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([A-Za-z0-9.+!_-]+)$")


def canonical(name: str) -> str:
    """A distribution's name as the index compares it (PEP 503)."""
    return re.sub(r"[-_.]+", "-", name).lower()


@dataclasses.dataclass(frozen=True)
class Lock:
    """Pinned versions by canonical distribution name, and the file they came from."""

    path: Path
    pins: Mapping[str, str]

    def without(self, names) -> Lock:
        """The lock with the pins of ``names`` dropped."""
        drop = {canonical(n) for n in names}
        return Lock(self.path, {k: v for k, v in self.pins.items() if k not in drop})

    def text(self) -> str:
        """As a constraints file."""
        return "".join(f"{name}=={version}\n" for name, version in sorted(self.pins.items()))


def read_lock(path: Path = LOCK_PATH) -> Lock:
    """The lock in ``path``.

    Raises
    ------
    BadInput
        For a missing file or a line that is not ``name==version`` (naming the line).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BadInput(f"lock {path}: cannot be read ({exc})") from None
    pins = {}
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        match = _PIN.match(line)
        if match is None:
            raise BadInput(f"lock {path} line {number}: {line!r} is not NAME==VERSION")
        pins[canonical(match[1])] = match[2]
    return Lock(path, pins)


def engine_family(engine: str, names) -> list[str]:
    """The distributions among ``names`` that make up ``engine``'s release: the engine's own
    and those named after it (``mujoco-core``, ``mujoco-studio``), versioned with it."""
    base = canonical(ENGINE_DISTRIBUTIONS.get(engine, engine))
    return [n for n in names if canonical(n) == base or canonical(n).startswith(base + "-")]


def installed_versions(names) -> dict[str, str]:
    """The installed version of each distribution (``"not installed"`` where absent)."""
    out = {}
    for name in names:
        try:
            out[canonical(name)] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[canonical(name)] = "not installed"
    return out


def engine_versions() -> dict[str, str]:
    """The installed release of each engine, by engine name (``"not installed"`` where absent):
    what every recording and report names."""
    return {engine: installed_versions([dist])[canonical(dist)]
            for engine, dist in ENGINE_DISTRIBUTIONS.items()}


def lock_differences(lock: Lock, installed: Mapping[str, str]) -> list[str]:
    """``"mujoco 4.2.0 (lock 4.1.0)"`` for each distribution whose installed version is not
    the lock's; ``installed`` is keyed by canonical name."""
    return [f"{name} {installed[name]} (lock {lock.pins.get(name, 'not pinned')})"
            for name in sorted(installed) if installed[name] != lock.pins.get(name)]


def engine_lock_warning(path: Path = LOCK_PATH) -> str:
    """One line when the installed engines differ from the lock ("" when they agree)."""
    try:
        lock = read_lock(path)
    except BadInput as exc:
        return f"crosscheck: warning: {exc}: the engines' versions are not checked"
    names = [n for engine in ENGINE_DISTRIBUTIONS
             for n in engine_family(engine, lock.pins) or [ENGINE_DISTRIBUTIONS[engine]]]
    differences = lock_differences(lock, installed_versions(names))
    if not differences:
        return ""
    return ("crosscheck: warning: the installed engines differ from the lock "
            f"{lock.path.name}: {', '.join(differences)}")
