"""``crosscheck sweep`` as one call: options to a specification, the run, the summary, a status.

Exit status: 0 every task has a row and none failed; 1 some task failed (an exception or a
lost worker: its row holds the message); 130 stopped by Ctrl-C (finished rows are kept:
``--resume`` continues); bad input raises ``BadInput`` before anything is computed.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from harness.errors import BadInput
from harness.sources import ENGINES
from harness.sweep.plan import SweepSpec
from harness.sweep.population import Population, load_ranges, parse_vary
from harness.sweep.runner import SweepRun, run_sweep
from harness.sweep.store import ResultStore

__all__ = ["INTERRUPTED", "SweepOptions", "sweep_job"]

#: Exit status after Ctrl-C (128 + SIGINT), as a shell reports it.
INTERRUPTED = 130


@dataclasses.dataclass(frozen=True)
class SweepOptions:
    """The command line's sweep options; None where not given.

    Parameters
    ----------
    population : int or None
        Number of vehicles.
    vary : tuple of str
        ``NAME=LO:HI[:log]`` items.
    ranges_file : str or None
        TOML file of ranges (``[vary.NAME]`` tables).
    dts : tuple of float
        Steps [s].
    """

    vehicle: str | None = None
    model_file: str | None = None
    population: int | None = None
    vary: tuple[str, ...] = ()
    ranges_file: str | None = None
    seed: int | None = None
    scenarios: tuple[str, ...] = ()
    engines: tuple[str, ...] = ()
    integrators: tuple[str, ...] = ()
    dts: tuple[float, ...] = ()

    def given(self) -> bool:
        """Whether any option of the specification was given."""
        return any(bool(v) or v == 0 for v in dataclasses.astuple(self) if v is not None)

    def spec(self) -> SweepSpec:
        """The specification these options ask for (defaults filled in)."""
        ranges = tuple(parse_vary(v) for v in self.vary)
        if self.ranges_file:
            ranges = load_ranges(self.ranges_file) + ranges
        size = self.population if self.population is not None else (10 if ranges else 1)
        population = Population(ranges, size, 0 if self.seed is None else self.seed)
        kwargs = {"vehicle": self.vehicle} if self.vehicle else {}
        return SweepSpec(population, self.scenarios or ("bump-10",),
                         self.engines or tuple(e.value for e in ENGINES), self.integrators,
                         self.dts, model_file=self.model_file, **kwargs)


def _report(run: SweepRun, summary: Path | None) -> None:
    print(f"{run.written} rows written ({run.failed} failed, {run.diverged} diverged), "
          f"{run.done_before + run.written} of {run.tasks} tasks done, in {run.seconds:.1f} s "
          f"({run.rate:.2f} tasks/s on {run.workers} workers)")
    if summary is not None:
        print(f"summary: {summary}")


def sweep_job(options: SweepOptions, *, out: str | Path, resume: bool = False,
              scheduler: str | None = None, workers: int | None = None,
              progress: bool = True) -> int:
    """Run (or resume) a sweep into ``out``, write its summary; return the exit status."""
    from harness.sweep.summary import write_summary

    out = Path(out)
    if resume and options.given():
        raise BadInput("--resume continues the sweep stored in --out: give no other sweep "
                       "options")
    spec = ResultStore(out).spec() if resume else options.spec()
    try:
        run = run_sweep(spec, out=out, resume=resume, scheduler=scheduler, workers=workers,
                        progress=progress)
        if run.interrupted:
            _report(run, None)
            print(f"stopped: finished rows are kept; continue with crosscheck sweep --out {out} "
                  "--resume", file=sys.stderr)
            return INTERRUPTED
        summary = write_summary(out)
    except KeyboardInterrupt:
        print(f"stopped: continue with crosscheck sweep --out {out} --resume", file=sys.stderr)
        return INTERRUPTED
    _report(run, summary)
    return 1 if run.failed else 0
