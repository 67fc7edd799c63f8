"""``crosscheck ride``: the exact ride metrics on an ISO 8608 road and, with ``--engines``, each
engine's beside them (``harness.check.ride_table``), kept apart from ``harness.commands`` for
its size."""

from __future__ import annotations

import argparse
import json

from harness.commands import Format, model_from_args
from harness.errors import BadInput

ENGINES = ("mujoco", "exudyn", "drake")


def cmd_ride(args: argparse.Namespace) -> int:
    from harness.analysis.comfort import comfort
    from harness.analysis.ride import ride_metrics
    from harness.equations.deformation import assemble
    from harness.errors import positive_number
    from harness.inputs.iso8608 import IsoClass

    road, speed = IsoClass.from_name(args.road), positive_number("--speed", args.speed, "m/s")
    engines = tuple(args.engines or ENGINES) if args.engines is not None else ()
    for name in engines:
        if name not in ENGINES:
            raise BadInput(f"--engines {name}: not an engine ({', '.join(ENGINES)})")
    model = model_from_args(args)
    metrics = ride_metrics(model, assemble(model), road, speed=speed)
    if engines:
        return _with_engines(model, metrics, road, speed, engines, Format(args.format))
    if Format(args.format) is Format.JSON:
        print(json.dumps([m.to_json() for m in metrics], indent=1))
        return 0
    print(f"{model.name} on an ISO 8608 class {road.name} road at {speed:g} m/s (exact, "
          "the road band 0.01..5 cycles/m)")
    for m in metrics:
        band = f"  ({', '.join(comfort(m.value))})" if m.metric == "a_w (Wk)" else ""
        print(f"{m.metric:<18} {m.output:<28} {m.value:12.5g} {m.unit}{band}")
    return 0


def _with_engines(model, metrics, road, speed: float, engines: tuple[str, ...],
                  fmt: Format) -> int:
    from harness.check.compare import Verdict
    from harness.check.frequency import AMPLITUDE
    from harness.check.ride_table import ride_rows, ride_table
    from harness.check.road_lines import ROAD_LINES, ROAD_SEED, check_road
    from harness.engines import engine

    checks = [check_road(engine(name), model, road, speed) for name in engines]
    rows = ride_rows(metrics, checks)
    failed = any(c.verdict is not Verdict.PASS for c in checks) or any(
        e.verdict is not Verdict.PASS for r in rows for e in r.engines)
    if fmt is Format.JSON:
        print(json.dumps({"rows": [r.to_json() for r in rows],
                          "checks": [c.to_json() for c in checks]}, indent=1))
        return int(failed)
    print(f"{model.name} on an ISO 8608 class {road.name} road at {speed:g} m/s. spectrum: "
          "exact over the road band 0.01..5 cycles/m; lines: exact on the check's road "
          f"({ROAD_LINES} lines, seed {ROAD_SEED}); engines: run on that road at "
          f"{AMPLITUDE * 1e3:g} mm peak, scaled back to the class")
    print("\n".join(ride_table(rows, checks)))
    return int(failed)
