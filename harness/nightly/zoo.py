"""The zoo run: ``crosscheck run --vehicle all`` (or a list) cross-checks every vehicle named.

Each vehicle gets a whole nightly run of its own (``harness.nightly.job.job``: matrices, modes,
responses, recordings, report) in ``<out>/<vehicle>/``; ``<out>/summary.json`` and
``<out>/summary.md`` hold one section per vehicle (its headline, its verdict counts, a link to its
folder) and a headline over all. ``all`` stands for every shipped vehicle
(``harness.model.zoo.vehicle_names``); names run in the order given, each once.

History: **a file per vehicle**. Key metrics are named by scenario and source, not by vehicle,
so one shared file would compare the quarter car's errors with the half car's. ``--history
FILE`` names the stem: vehicle ``v`` reads and appends ``FILE`` with ``.v`` before its suffix
(``reports/history.jsonl`` -> ``reports/history.half_car.jsonl``); without ``--history`` that is
``history.<v>.jsonl`` beside the zoo's folder, as a single run keeps ``history.jsonl`` beside its
own. The history format and drift check (``harness.nightly.history``) are unchanged.

Exit status: the worst over the vehicles. 2 for bad input (an unknown name, or an option one
of the vehicles cannot take, such as ``--set`` of a parameter it lacks): every vehicle is loaded
first, so nothing is created before the refusal; 1 when any vehicle failed or drifted (the
other vehicles still run and keep their reports); 0 when all pass; 130 on SIGINT and 143 on
SIGTERM, which stop the zoo (the vehicle under way is marked interrupted by its own run, the
zoo's summary.json is marked interrupted and lists the vehicles not begun as ``not_run``).
"""

from __future__ import annotations

import dataclasses
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from harness.errors import BadInput
from harness.model.zoo import vehicle_names
from harness.nightly.config import RunConfig
from harness.nightly.files import json_safe, write_atomic
from harness.nightly.folder import SUMMARY, claim, mark_interrupted
from harness.nightly.job import job
from harness.nightly.provenance import new_run_id
from harness.nightly.signals import Interrupted, handled

__all__ = ["ALL", "VehicleOutcome", "history_for", "is_zoo", "zoo_configs", "zoo_job"]

#: The name that stands for every shipped vehicle.
ALL = "all"
#: The order of the verdict counts in the tables.
COUNTS = ("pass", "fail", "error", "informative")


def is_zoo(names: Sequence[str] | None) -> bool:
    """Whether ``--vehicle`` asks for the zoo layout (``all`` or more than one name)."""
    return bool(names) and (len(names) > 1 or ALL in names)


def _vehicles(names: Sequence[str]) -> tuple[str, ...]:
    known = vehicle_names()
    unknown = [n for n in names if n != ALL and n not in known]
    if unknown:
        raise BadInput(f"--vehicle {' '.join(unknown)}: no such vehicle (known: "
                       f"{' '.join(known)} or {ALL})")
    expanded = [v for n in names for v in (known if n == ALL else (n,))]
    return tuple(dict.fromkeys(expanded))


def zoo_configs(config: RunConfig, names: Sequence[str]) -> tuple[RunConfig, ...]:
    """One run configuration per vehicle named, each model loaded (bad input raises here).

    Parameters
    ----------
    config : RunConfig
        The options every vehicle shares (engines, scenarios, seed, overrides...).
    names : sequence of str
        Shipped vehicle names, ``all`` for every one.
    """
    configs = tuple(dataclasses.replace(config, vehicle=v) for v in _vehicles(names))
    for c in configs:
        c.model()
    return configs


def history_for(history: str | None, folder: Path, vehicle: str) -> Path:
    """The vehicle's history file: ``--history`` with ``.<vehicle>`` before its suffix."""
    base = Path(history) if history else folder.parent / "history.jsonl"
    return base.with_name(f"{base.stem}.{vehicle}{base.suffix}")


@dataclasses.dataclass(frozen=True)
class VehicleOutcome:
    """One vehicle's run as the zoo's summary shows it.

    Parameters
    ----------
    vehicle : str
    status : int
        The vehicle run's exit status.
    summary : dict
        Its summary.json (empty if it could not be read).
    """

    vehicle: str
    status: int
    summary: dict

    @property
    def verdict(self) -> str:
        return self.summary.get("verdict", f"no summary (exit {self.status})")

    def to_json(self) -> dict:
        s = self.summary
        return {"vehicle": self.vehicle, "folder": self.vehicle, "exit_status": self.status,
                "passed": self.status == 0, "run_id": s.get("run_id"), "verdict": self.verdict,
                "failure_count": s.get("failure_count"), "verdict_counts": s.get(
                    "verdict_counts", {}), "report": f"{self.vehicle}/summary.md"}


def _read(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _headline(outcomes: Sequence[VehicleOutcome], not_run: Sequence[str]) -> str:
    failed = [o.vehicle for o in outcomes if o.status != 0]
    if not failed and not not_run:
        return f"PASSED: {len(outcomes)} vehicle(s)"
    total = len(outcomes) + len(not_run)
    text = f"FAILED: {len(failed)} of {total} vehicle(s) ({', '.join(failed) or 'none'})"
    return text + (f"; not run: {', '.join(not_run)}" if not_run else "")


def _summary_json(run_id: str, outcomes, not_run, *, status: str) -> dict:
    return json_safe({"run_id": run_id, "status": status,
                      "passed": not not_run and all(o.status == 0 for o in outcomes),
                      "verdict": _headline(outcomes, not_run),
                      "vehicles": [o.to_json() for o in outcomes], "not_run": list(not_run)})


def _summary_markdown(summary: dict) -> str:
    lines = [f"# crosscheck zoo run {summary['run_id']}: {summary['verdict']}", "",
             "| vehicle | verdict | " + " | ".join(COUNTS) + " | report |",
             "|---|---|" + "---|" * len(COUNTS) + "---|"]
    for v in summary["vehicles"]:
        counts = " | ".join(str(v["verdict_counts"].get(c, "")) for c in COUNTS)
        lines.append(f"| {v['vehicle']} | {v['verdict']} | {counts} | "
                     f"[{v['report']}]({v['report']}) |")
    for v in summary["vehicles"]:
        counts = ", ".join(f"{v['verdict_counts'].get(c, 0)} {c}" for c in COUNTS)
        lines += ["", f"## {v['vehicle']}", "", f"**{v['verdict']}** (exit {v['exit_status']}, "
                  f"run `{v['run_id']}`): {counts}. Report: [{v['report']}]({v['report']}), "
                  f"folder [{v['folder']}/]({v['folder']}/)."]
    if summary["not_run"]:
        lines += ["", "## Not run", "", ", ".join(summary["not_run"])]
    return "\n".join(lines) + "\n"


def _write(folder: Path, summary: dict) -> None:
    write_atomic(folder / SUMMARY, json.dumps(summary, indent=1))
    write_atomic(folder / "summary.md", _summary_markdown(summary))


def zoo_job(configs: Sequence[RunConfig], *, out: str | None = None, record: bool = True,
            history: str | None = None) -> int:
    """Run each vehicle's nightly cross-check into ``<out>/<vehicle>/``; return the worst status.

    Parameters
    ----------
    configs : sequence of RunConfig
        From ``zoo_configs`` (one per vehicle, already validated).
    out : str, optional
        The zoo's folder (default ``reports/<run id>``).
    record : bool
        Whether to write the rerun recordings.
    history : str, optional
        The stem of the per-vehicle history files (see the module docstring).
    """
    run_id = new_run_id()
    folder = claim(out, run_id)
    outcomes: list[VehicleOutcome] = []
    names = [c.vehicle for c in configs]
    stage = "start"
    try:
        with handled():
            _write(folder, _summary_json(run_id, [], names, status="running"))
            for i, config in enumerate(configs, 1):
                stage = f"vehicle {config.vehicle} ({i} of {len(configs)})"
                print(f"crosscheck zoo: {stage}", file=sys.stderr)
                status = job(config, out=str(folder / config.vehicle), record=record,
                             history=str(history_for(history, folder, config.vehicle)))
                outcomes.append(VehicleOutcome(config.vehicle, status,
                                               _read(folder / config.vehicle / SUMMARY)))
                rest = names[i:]
                _write(folder, _summary_json(run_id, outcomes, rest,
                                             status="running" if rest else "complete"))
                if status >= 128:  # the vehicle's own run caught a signal: stop the zoo
                    raise Interrupted(status - 128)
    except KeyboardInterrupt as exc:
        return mark_interrupted(folder, run_id, exc, stage)
    print(f"crosscheck zoo run {run_id}: {_headline(outcomes, ())}; report "
          f"{folder / 'summary.md'}")
    return max((o.status for o in outcomes), default=0)
