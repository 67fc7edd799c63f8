"""The memory of a process and all its descendants together, sampled while it runs.

The nightly job is several processes (its own, the computation's, ``--jobs`` workers), forked
from each other, so their pages are partly shared: summing their resident sets counts a shared
page once per process. ``Footprint`` keeps both sums, sampled every ``interval`` seconds:

- **PSS** (proportional set size): each resident page divided among the processes mapping
  it, summed over the tree. A page the tree shares with a process outside it (a shared library
  the sampling process also maps) counts only in part, so on a quiet machine this is the tree's
  memory to within the few MB of libraries such a process maps.
- **RSS**: every process's resident set in full, summed: an upper bound, as shared pages
  count once per process that maps them.

A peak shorter than the interval can be missed; the job's memory grows and falls in stages of
seconds (an engine's libraries, a recording), far longer than the default 50 ms.
"""

from __future__ import annotations

import dataclasses
import threading

import psutil

__all__ = ["SAMPLE_INTERVAL_S", "Footprint", "Sampler"]

#: Time between samples of the process tree [s]; one sample of three processes costs ~2 ms.
SAMPLE_INTERVAL_S = 0.05
_MB = 1024.0 * 1024.0


@dataclasses.dataclass(frozen=True)
class Footprint:
    """Peaks over the samples of a process tree's memory.

    Parameters
    ----------
    pss_mb : float
        The largest sum of the processes' PSS [MB].
    rss_mb : float
        The largest sum of their RSS [MB] (an upper bound).
    largest_mb : float
        The largest RSS of one process [MB].
    processes : int
        The most processes seen at once [-].
    samples : int
        Samples taken [-].
    """

    pss_mb: float
    rss_mb: float
    largest_mb: float
    processes: int
    samples: int

    def describe(self) -> str:
        return (f"{self.pss_mb:.0f} MB PSS of its {self.processes} processes together "
                f"(RSS summed {self.rss_mb:.0f}, largest process {self.largest_mb:.0f}; "
                f"{self.samples} samples)")


def _tree(pid: int) -> list[psutil.Process]:
    root = psutil.Process(pid)
    return [root, *root.children(recursive=True)]


def _sample(pid: int) -> tuple[float, float, float, int]:
    """(PSS sum, RSS sum, largest RSS) [B] and the count of the tree's processes now."""
    pss = rss = largest = 0.0
    count = 0
    for process in _tree(pid):
        try:
            info = process.memory_full_info()
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            continue  # it ended between listing and reading
        pss, rss, largest = pss + info.pss, rss + info.rss, max(largest, info.rss)
        count += 1
    return pss, rss, largest, count


class Sampler:
    """Samples the tree of ``pid`` in a thread from entering to leaving (``footprint``).

    Parameters
    ----------
    pid : int
        The root process.
    interval : float
        Time between samples [s].
    """

    def __init__(self, pid: int, *, interval: float = SAMPLE_INTERVAL_S) -> None:
        self.pid, self.interval = pid, interval
        self._peaks = [0.0, 0.0, 0.0, 0]
        self._samples = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="footprint", daemon=True)

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                now = _sample(self.pid)
            except psutil.NoSuchProcess:  # the root has ended
                return
            self._peaks = [max(a, b) for a, b in zip(self._peaks, now, strict=True)]
            self._samples += 1
            self._stop.wait(self.interval)

    def __enter__(self) -> Sampler:
        self._thread.start()
        return self

    def __exit__(self, *_exc) -> None:
        self._stop.set()
        self._thread.join()

    @property
    def footprint(self) -> Footprint:
        pss, rss, largest, count = self._peaks
        return Footprint(pss / _MB, rss / _MB, largest / _MB, int(count), self._samples)
