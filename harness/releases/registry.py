"""Which releases of an engine the package index offers for this Python and platform, and
the release names ``crosscheck versions`` accepts (a version, ``lock`` or ``newest``)."""

from __future__ import annotations

import subprocess
import sys

from packaging.version import InvalidVersion, Version

from harness.errors import BadInput
from harness.releases.lock import ENGINE_DISTRIBUTIONS, Lock, canonical

__all__ = ["RANGE_BETWEEN", "available_releases", "pick_range", "resolve"]

#: How many releases ``--range`` picks between its two ends (about evenly spaced).
RANGE_BETWEEN = 5


def available_releases(engine: str) -> list[str]:
    """The engine's releases the index offers here, oldest first (``pip index versions``).

    Raises
    ------
    BadInput
        When the index cannot be asked or knows no release.
    """
    dist = ENGINE_DISTRIBUTIONS[engine]
    out = subprocess.run([sys.executable, "-m", "pip", "index", "versions", dist],
                         capture_output=True, text=True, timeout=300, check=False)
    line = next((x for x in out.stdout.splitlines() if x.startswith("Available versions:")), "")
    releases = [v.strip() for v in line.partition(":")[2].split(",") if v.strip()]
    if not releases:
        raise BadInput(f"versions: the package index lists no release of {dist} "
                       f"({(out.stderr.strip().splitlines() or ['no answer'])[-1]})")
    return sorted(releases, key=Version)


def _version(text: str) -> Version:
    try:
        return Version(text)
    except InvalidVersion:
        raise BadInput(f"versions: {text!r} is not a release (a version, 'lock' or "
                       "'newest')") from None


def resolve(engine: str, name: str, lock: Lock, newest: str | None = None) -> str:
    """A release name as a version: ``lock`` is the lock's, ``newest`` the index's newest."""
    if name == "lock":
        return lock.pins[canonical(ENGINE_DISTRIBUTIONS[engine])]
    if name == "newest":
        return newest or available_releases(engine)[-1]
    return str(_version(name))


def between(releases: list[str], old: str, new: str) -> list[str]:
    """The releases from ``old`` to ``new`` inclusive, oldest first."""
    lo, hi = _version(old), _version(new)
    if lo > hi:
        raise BadInput(f"versions: {old} is newer than {new}")
    return [r for r in releases if lo <= Version(r) <= hi]


def pick_range(releases: list[str], old: str, new: str) -> list[str]:
    """``--range OLD:NEW``: the oldest, the newest and ``RANGE_BETWEEN`` about evenly spaced
    releases between them."""
    span = between(releases, old, new)
    if len(span) <= RANGE_BETWEEN + 2:
        return span
    step = (len(span) - 1) / (RANGE_BETWEEN + 1)
    picks = sorted({round(k * step) for k in range(RANGE_BETWEEN + 2)})
    return [span[i] for i in picks]
