"""``crosscheck validity``, ``large-roads``, ``exact-detection`` and ``energy``: the nonlinear
reference's commands (``harness.nonlinear``, ``harness.check.large_roads``,
``harness.check.exact_detection``, ``harness.check.energy``), kept apart from
``harness.commands`` for its size."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from harness.commands import Format, model_from_args
from harness.errors import BadInput

ENGINES = ("mujoco", "exudyn", "drake")


def _check_engines(names) -> None:
    """BadInput naming the first of ``names`` that is not an engine."""
    for name in names:
        if name not in ENGINES:
            raise BadInput(f"--engines {name}: not an engine ({', '.join(ENGINES)})")


def cmd_validity(args: argparse.Namespace) -> int:
    from harness.nonlinear.validity import Road

    try:
        roads = tuple(Road(r) for r in args.roads)
    except ValueError:
        known = ", ".join(r.value for r in Road)
        raise BadInput(f"--roads {' '.join(args.roads)}: unknown road (known: {known})") from None
    models = _models(args)  # bad input stops here, before anything is computed
    out = Path(args.out) if args.out else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    results = []
    for model in models:
        results.append(_one_validity(model, roads, args, out))
        if out is not None:  # after every vehicle: a later failure loses no result
            _write_validity(results, out)
    if Format(args.format) is Format.JSON:
        print(json.dumps([r.to_json() for r in results] if len(results) > 1
                         else results[0].to_json(), indent=1))
    return 0


def _models(args: argparse.Namespace):
    from harness.nightly import zoo

    names = args.vehicle
    if args.model or not zoo.is_zoo(names):
        single = argparse.Namespace(**{**vars(args), "vehicle": (names or [None])[0]})
        return [model_from_args(single)]
    configs = zoo.zoo_configs(_zoo_config(args), names)
    return [c.model() for c in configs]


def _zoo_config(args: argparse.Namespace):
    from harness.commands import parse_overrides
    from harness.nightly.config import RunConfig

    return RunConfig(overrides=parse_overrides(args.set))


def _one_validity(model, roads, args: argparse.Namespace, out: Path | None):
    from harness.nonlinear.validity import validity

    result = validity(model, roads, progress=lambda rung: print(
        f"validity {model.name}: {rung}", file=sys.stderr, flush=True))
    plot = args.plot or (str(out / f"validity-{model.name}.png") if out is not None else None)
    if plot:
        from harness.nonlinear.plot import validity_plot

        validity_plot(result, plot)
    if Format(args.format) is Format.TEXT:
        for ladder in result.ladders:
            print(f"{model.name}, {ladder.road.value}: {ladder.description}")
            print(f"  {'rung':<16} {'amplitude [mm]':>14} {'error':>10} {'exact bar':>10} "
                  f"{'linear bar':>10} {'lift-off':>9}")
            for r in ladder.rungs:
                print(f"  {r.label:<16} {r.amplitude * 1e3:14.4g} {r.error:10.3g} "
                      f"{r.error_bar:10.2g} {r.linear_error:10.2g} {r.lift_off:9.1%}")
        print(result.summary_line())
    return result


def _write_validity(results, out: Path) -> None:
    """``validity.json`` (every vehicle) and ``summary.md`` (one line per vehicle) in ``out``."""
    (out / "validity.json").write_text(json.dumps([r.to_json() for r in results], indent=1))
    lines = ["# Validity of the linear equations against the exact nonlinear motion", ""]
    lines += [f"- {r.summary_line()}" for r in results]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def cmd_large_roads(args: argparse.Namespace) -> int:
    from harness.check.compare import Verdict
    from harness.check.large_roads import LARGE_ROADS, check_large_road, large_road
    from harness.engines import engine

    _check_engines(args.engines)
    scenarios = [large_road(n) for n in args.scenarios] if args.scenarios else LARGE_ROADS
    model = model_from_args(args)
    engines = [engine(n) for n in args.engines]
    checks = []
    for scenario in scenarios:
        print(f"large-roads: {scenario.name}", file=sys.stderr, flush=True)
        checks.append(check_large_road(model, scenario, engines))
    if Format(args.format) is Format.JSON:
        print(json.dumps([c.to_json() for c in checks], indent=1))
    else:
        for c in checks:
            print(f"{c.scenario}: {c.verdict.value}  (exact nonlinear reference, error bar "
                  f"{c.reference.worst_error_bar:.1e}; the linear reference is "
                  f"{c.linear_gap:.2e} of the peak from it); {c.lift_off.describe()}")
            for r in c.comparisons:
                print(f"  {r.source:<7} {r.integrator:<18} error {r.worst:.3e}  bound "
                      f"{r.tolerance.value:.3e}  {r.verdict.value}")
    return int(any(c.verdict is not Verdict.PASS for c in checks))


def cmd_exact_detection(args: argparse.Namespace) -> int:
    from harness.check.compare import Verdict
    from harness.check.exact_detection import detect
    from harness.check.large_roads import LARGE_ROADS
    from harness.engines import engine
    from harness.inputs.scenarios import get_scenario, scenario_names

    _check_engines(args.engines)
    if not (args.size > 0 and args.size < 1):
        raise BadInput(f"--size {args.size}: a relative error in (0, 1)")
    large = {s.name: s for s in LARGE_ROADS}
    if args.scenario not in large and args.scenario not in scenario_names():
        known = " ".join([*scenario_names(), *large])
        raise BadInput(f"--scenario {args.scenario}: unknown (known: {known})")
    scenario = large.get(args.scenario) or get_scenario(args.scenario)
    model = model_from_args(args)
    result = detect(model, scenario, [engine(n) for n in args.engines], size=args.size,
                    progress=lambda name: print(f"exact-detection: {name}", file=sys.stderr,
                                                flush=True))
    if Format(args.format) is Format.JSON:
        print(json.dumps(result.to_json(), indent=1))
    else:
        print("\n".join(result.text()))
    return int(result.verdict is not Verdict.PASS)


def cmd_energy(args: argparse.Namespace) -> int:
    from harness.check.compare import Verdict
    from harness.check.energy import check_energy, conservative
    from harness.engines import engine

    _check_engines(args.engines)
    model = model_from_args(args)
    conservative(model)  # bad input stops here, before anything is computed
    print("energy: the exact motion by DOP853 and Radau, then the engines",
          file=sys.stderr, flush=True)
    check = check_energy(model, [engine(n) for n in args.engines])
    if Format(args.format) is Format.JSON:
        print(json.dumps(check.to_json(), indent=1))
    else:
        print(f"{check.model}, dampers off, bump-10 then still road to {check.t_end:g} s: "
              f"{check.verdict.value}; drift = max |E(t) - E(t0)| / (E(t0) - E_rest) over "
              f"t >= t0 = {check.t0:.3g} s; amplification a = {check.amplification:.3g}, the fit "
              f"saw the highest mode ring {check.seen:.3g} s")
        print("  reference " + ", ".join(f"{m} {d:.1e}" for m, d in check.reference.items())
              + ("" if check.reference_ok else " (not a tenth of the tightest bound)"))
        print(f"  {'engine':<7} {'integrator':<18} {'step [s]':>9} {'drift':>9} {'bound':>9} "
              f"{'ratio':>8} {'free err':>9} {'its bound':>9}  verdict")
        for d in check.drifts:
            verdict = "not judged" if d.verdict is None else d.verdict.value
            print(f"  {d.source:<7} {d.integrator:<18} {d.dt:9.3g} {d.drift:9.2e} "
                  f"{d.bound:9.2e} {d.ratio:8.3g} {d.free_error:9.2e} {d.free_bound:9.2e}  "
                  f"{verdict}" + (f" ({d.reason})" if d.reason else ""))
    return int(check.verdict is not Verdict.PASS)
