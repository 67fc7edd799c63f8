"""The nonlinear reference's caches, each checked against the plain way on its first reuse.

Deriving, compiling and linearising the exact equations cost seconds each (the
tractor-semitrailer's tens of seconds), and the validity ladder, ``matrices --source
nonlinear`` and every check of a vehicle off the pitch axes reuse them. A ``CheckedCache``
keeps a result per key; the first time an entry is served again it is checked against the plain
way (``verify``: computed afresh and compared, or evaluated by a cheaper independent route), and
a difference raises ``StaleCache`` naming the cache and the key's owner. From then on the entry
is served as kept. The check covers the first description that reuses a key, not every later
one: it catches a key that misses what the value depends on as soon as a reuse shows it, and
the keys are built to hold all a value reads (``equations._structure``: the description's
structure and texts; a derivation object, immutable, for the other two). A forked worker
starts with the parent's entries and checks them again on its own first reuse.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["CheckedCache", "StaleCache"]

V = TypeVar("V")


class StaleCache(AssertionError):
    """A kept value differs from the plain way's: a bug in a cache's key, never bad input."""


class CheckedCache(Generic[V]):
    """A bounded cache (oldest entry dropped first) whose entries are checked on first reuse.

    Parameters
    ----------
    name : str
        For the error.
    compute : callable
        ``compute(*args) -> value``: the plain way.
    verify : callable
        ``verify(kept, *args) -> str``: "" when ``kept`` is what the plain way gives for
        ``args``, else one line saying how it differs.
    kept : int
        How many entries to keep.
    """

    def __init__(self, name: str, compute: Callable[..., V],
                 verify: Callable[..., str], *, kept: int = 16) -> None:
        self.name, self.compute, self.verify, self.kept = name, compute, verify, kept
        self._values: dict[Hashable, V] = {}
        self._checked: set[Hashable] = set()

    def __len__(self) -> int:
        return len(self._values)

    def get(self, key: Hashable, *args, owner: str = "") -> V:
        """The value for ``key``, computed from ``args`` when not kept.

        Raises
        ------
        StaleCache
            On the first reuse of an entry that the plain way contradicts.
        """
        if key not in self._values:
            if len(self._values) >= self.kept:
                oldest = next(iter(self._values))
                self._values.pop(oldest)
                self._checked.discard(oldest)
            self._values[key] = self.compute(*args)
            return self._values[key]
        value = self._values[key]
        if key not in self._checked:
            difference = self.verify(value, *args)
            if difference:
                raise StaleCache(f"{self.name} cache of {owner or 'an entry'}: the kept value "
                                 f"differs from the plain way's: {difference}")
            self._checked.add(key)
        return value

    def clear(self) -> None:
        self._values.clear()
        self._checked.clear()
