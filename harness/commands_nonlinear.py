"""``crosscheck validity`` and ``crosscheck large-roads``: the nonlinear reference's commands
(``harness.nonlinear``, ``harness.check.large_roads``), kept apart from ``harness.commands``
for its size."""

from __future__ import annotations

import argparse
import json
import sys

from harness.commands import Format, model_from_args
from harness.errors import BadInput

ENGINES = ("mujoco", "exudyn", "drake")


def cmd_validity(args: argparse.Namespace) -> int:
    from harness.nonlinear.validity import Road, validity

    try:
        roads = tuple(Road(r) for r in args.roads)
    except ValueError:
        known = ", ".join(r.value for r in Road)
        raise BadInput(f"--roads {' '.join(args.roads)}: unknown road (known: {known})") from None
    model = model_from_args(args)
    result = validity(model, roads, progress=lambda rung: print(f"validity: {rung}",
                                                                file=sys.stderr, flush=True))
    if args.plot:
        from harness.nonlinear.plot import validity_plot

        validity_plot(result, args.plot)
    if Format(args.format) is Format.JSON:
        print(json.dumps(result.to_json(), indent=1))
        return 0
    for ladder in result.ladders:
        print(f"{ladder.road.value}: {ladder.description}")
        print(f"  {'rung':<16} {'amplitude [mm]':>14} {'error':>10} {'exact bar':>10} "
              f"{'linear bar':>10} {'lift-off':>9}")
        for r in ladder.rungs:
            print(f"  {r.label:<16} {r.amplitude * 1e3:14.4g} {r.error:10.3g} "
                  f"{r.error_bar:10.2g} {r.linear_error:10.2g} {r.lift_off:9.1%}")
    print(result.summary_line())
    return 0


def cmd_large_roads(args: argparse.Namespace) -> int:
    from harness.check.compare import Verdict
    from harness.check.large_roads import LARGE_ROADS, check_large_road, large_road
    from harness.engines import engine

    for name in args.engines:
        if name not in ENGINES:
            raise BadInput(f"--engines {name}: not an engine ({', '.join(ENGINES)})")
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
