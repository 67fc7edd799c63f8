"""``crosscheck versions``: the cross-check on several releases of one engine, or the search
for the release that moved a metric.

Exit status: 1 on a flagged change or when a release's own run fails (an unknown or
uninstallable release included), and for ``--bisect`` when a release moved the metric; 2
for a malformed option; 0 otherwise.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

from packaging.version import Version

from harness.errors import BadInput
from harness.releases import registry
from harness.releases.bisect import bisect_releases
from harness.releases.lock import ENGINE_DISTRIBUTIONS, read_lock
from harness.releases.report import version_report, write_version_report
from harness.releases.study import ReleaseRun, run_release

__all__ = ["versions"]


def _out(path: str) -> Path:
    out = Path(path)
    if (out / "summary.json").exists() or (out / "releases").exists():
        raise BadInput(f"versions --out {out}: holds an earlier report (runs never overwrite)")
    return out


def _runner(engine: str, out: Path, vehicle: str, cache: Path | None):
    lock = read_lock()

    def run(release: str) -> ReleaseRun:
        result = run_release(engine, release, out / "releases" / release, lock,
                             vehicle=vehicle, cache=cache)
        print(f"versions: {engine} {release}: {result.outcome.value} "
              f"({result.seconds:.1f} s) {result.message}", file=sys.stderr)
        return result
    return run, lock


def _ordered(runs: list[ReleaseRun]) -> list[ReleaseRun]:
    unique = {r.release: r for r in runs}
    return sorted(unique.values(), key=lambda r: Version(r.release))


def versions(engine: str, out: str, *, releases: list[str] | None = None,
             span: str | None = None, bisect: list[str] | None = None,
             metric: str | None = None, vehicle: str = "half_car",
             cache: Path | None = None) -> int:
    """Run the command; its exit status (see the module docstring).

    Parameters
    ----------
    engine : str
        ``mujoco``, ``exudyn`` or ``drake``.
    out : str
        The report's folder.
    releases, span, bisect : optional
        Exactly one: release names (versions, ``lock``, ``newest``); ``OLD:NEW``; GOOD BAD.
    metric : str, optional
        The key metric ``bisect`` follows.
    vehicle : str
        The shipped vehicle checked.
    cache : Path, optional
        The environments' cache.
    """
    if engine not in ENGINE_DISTRIBUTIONS:
        raise BadInput(f"versions --engine {engine}: not one of {', '.join(ENGINE_DISTRIBUTIONS)}")
    if sum(x is not None for x in (releases, span, bisect)) != 1:
        raise BadInput("versions: give exactly one of --releases, --range and --bisect")
    if (bisect is None) != (metric is None):
        raise BadInput("versions: --metric goes with --bisect, and --bisect needs it")
    folder = _out(out)
    run, lock = _runner(engine, folder, vehicle, cache)
    if bisect is not None:
        return _bisect(engine, folder, vehicle, bisect, metric, run, lock)
    if span is not None:
        old, sep, new = span.partition(":")
        if not sep:
            raise BadInput(f"versions --range {span}: must be OLD:NEW")
        names = registry.pick_range(registry.available_releases(engine),
                                    registry.resolve(engine, old, lock),
                                    registry.resolve(engine, new, lock))
    else:
        newest = None
        if "newest" in releases:
            newest = registry.available_releases(engine)[-1]
        names = [registry.resolve(engine, r, lock, newest) for r in releases]
    runs = _ordered([run(r) for r in dict.fromkeys(names)])
    report = version_report(engine, vehicle, runs)
    write_version_report(report, folder)
    verdict = "PASSED" if report.passed else (
        f"FAILED: {len(report.flags)} flagged change(s), {len(report.failed)} release(s) "
        "whose own run did not pass")
    print(f"crosscheck versions {engine} {' '.join(r.release for r in runs)}: {verdict}; "
          f"report {folder / 'summary.md'}")
    return 0 if report.passed else 1


def _bisect(engine, folder, vehicle, sides, metric, run, lock) -> int:
    good, bad = (registry.resolve(engine, s, lock) for s in sides)
    span = registry.between(registry.available_releases(engine), good, bad)
    if not span or span[0] != good or span[-1] != bad:
        raise BadInput(f"versions --bisect {good} {bad}: both must be releases on the index")
    found = bisect_releases(span, metric, run)
    report = version_report(engine, vehicle, _ordered(list(found.runs)))
    write_version_report(report, folder)

    def again(r: ReleaseRun) -> str:
        return (f"crosscheck versions --engine {engine} --releases {r.release} --vehicle "
                f"{vehicle} --out DIR   # or, in its environment: {r.command}")
    last = found.last_unmoved
    print(f"versions: last release where {metric} has not moved: {last.release} "
          f"({last.metrics.get(metric)!r}); reproduce: {again(last)}")
    if found.first_moved is None:
        print(f"versions: {metric} has not moved beyond its tolerance up to {bad}")
        return 0
    first = found.first_moved
    print(f"versions: first release where {metric} moved: {first.release} "
          f"({first.metrics.get(metric)!r}); reproduce: {again(first)}")
    print(f"crosscheck versions --bisect: {metric} moved at {engine} {first.release} "
          f"(after {last.release}), {len(found.runs)} releases run; "
          f"report {folder / 'summary.md'}; " + shlex.join(["compare:", last.release,
                                                            first.release]))
    return 1
