"""The first release at which a key metric moves beyond its tolerance, in about log2(n) runs.

Between a GOOD release and a BAD one (by the package index's order) the metric's value at
GOOD is the reference: a release whose value differs from it by more than the metric's
tolerance (``key_tolerances``) is *moved*. The search keeps the last release known unmoved
and the first known moved, and runs the release halfway between; a release that cannot be
installed, imported or run is stepped over (it is reported, and the next one is tried).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

from harness.errors import BadInput
from harness.releases.study import ReleaseRun

__all__ = ["Bisection", "bisect_releases"]


@dataclasses.dataclass(frozen=True)
class Bisection:
    """What the search found.

    Parameters
    ----------
    metric : str
    last_unmoved, first_moved : ReleaseRun or None
        The two sides; ``first_moved`` is None when BAD has not moved.
    runs : tuple of ReleaseRun
        Every release run, in the order run.
    """

    metric: str
    last_unmoved: ReleaseRun
    first_moved: ReleaseRun | None
    runs: tuple[ReleaseRun, ...]


def _value(run: ReleaseRun, metric: str) -> float:
    if metric not in run.metrics:
        raise BadInput(f"versions --metric {metric}: not a key metric of {run.release} "
                       f"(known: {', '.join(sorted(run.metrics)) or 'none'})")
    return float(run.metrics[metric])


def bisect_releases(releases: list[str], metric: str,
                    run: Callable[[str], ReleaseRun]) -> Bisection:
    """Search ``releases`` (GOOD first, BAD last) for the first one whose ``metric`` moved.

    Raises
    ------
    BadInput
        When GOOD cannot be measured or has no such metric.
    """
    done: list[ReleaseRun] = []

    def measured(release: str) -> ReleaseRun:
        result = run(release)
        done.append(result)
        return result

    good = measured(releases[0])
    if not good.outcome.measured:
        raise BadInput(f"versions --bisect: the good release {good.release} was not "
                       f"measured ({good.message})")
    reference, tolerance = _value(good, metric), good.tolerances.get(metric)
    if tolerance is None:
        raise BadInput(f"versions --metric {metric}: informative, it has no tolerance")

    def moved(result: ReleaseRun) -> bool:
        return abs(_value(result, metric) - reference) > tolerance

    lo, hi = 0, len(releases) - 1
    bad = measured(releases[hi])
    while not bad.outcome.measured and hi > lo + 1:  # a BAD that does not run: step back
        hi -= 1
        bad = measured(releases[hi])
    if not bad.outcome.measured or not moved(bad):
        return Bisection(metric, good, None, tuple(done))
    last, first = good, bad
    while hi - lo > 1:
        mid = (lo + hi) // 2
        probe = measured(releases[mid])
        probe_at = mid
        while not probe.outcome.measured and probe_at + 1 < hi:  # step over what cannot run
            probe_at += 1
            probe = measured(releases[probe_at])
        if not probe.outcome.measured:
            break  # nothing between can be measured: the pair stands
        if moved(probe):
            hi, first = probe_at, probe
        else:
            lo, last = probe_at, probe
    return Bisection(metric, last, first, tuple(done))
