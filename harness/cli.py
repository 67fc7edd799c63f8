"""The ``crosscheck`` command: argument parsing, output formats and exit codes only.

Exit status: 0 success (and, for ``run``, everything within tolerance), 1 a cross-check
failed, 2 bad input (one line on stderr naming the culprit).
"""

from __future__ import annotations

import argparse
import dataclasses
import enum
import json
import sys

import numpy as np
import sympy

from harness.equations.matrices import MATRIX_NAMES, Matrices
from harness.errors import BadInput
from harness.model.description import (
    DEFAULT_VEHICLE,
    Model,
    load_model,
    load_vehicle,
    parse_overrides,
)

__all__ = ["main"]


class Format(enum.Enum):
    """Output formats."""

    TEXT = "text"
    JSON = "json"
    LATEX = "latex"
    CSV = "csv"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit with status 2 in one line."""

    def error(self, message: str) -> None:  # noqa: D102
        raise BadInput(f"{self.prog}: {message}")


def _model_options(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--vehicle", default=None,
                       help=f"a shipped vehicle by name (default {DEFAULT_VEHICLE})")
    group.add_argument("--model", default=None, help="a TOML parameter file")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter [SI units], repeatable")


def _format_option(parser: argparse.ArgumentParser, formats: tuple[Format, ...]) -> None:
    parser.add_argument("--format", default=formats[0].value,
                        choices=[f.value for f in formats])


def model_from_args(args: argparse.Namespace) -> Model:
    overrides = parse_overrides(args.set)
    if args.model:
        return load_model(args.model, overrides)
    return load_vehicle(args.vehicle or DEFAULT_VEHICLE, overrides)


# -- matrices -----------------------------------------------------------------------------
def _matrices_text(mat: Matrices) -> str:
    lines = [f"source: {mat.source}", f"coordinates: {' '.join(mat.coordinates)}",
             f"inputs: {' '.join(mat.inputs)}"]
    with np.printoptions(linewidth=120, precision=6, suppress=False):
        for name in MATRIX_NAMES:
            lines += [f"{name} =", str(mat.matrix(name))]
        if mat.loads:
            lines += [f"loads: {' '.join(mat.loads)}", "F =", str(mat.F)]
    return "\n".join(lines)


def _cmd_matrices(args: argparse.Namespace) -> int:
    from harness.equations.classical import Method, derive
    from harness.sources import Source, matrices_of

    model = model_from_args(args)
    source = Source.parse(args.source)
    fmt = Format(args.format)
    if args.symbolic or fmt is Format.LATEX:
        if source not in (Source.DEFORMATION, Source.NEWTON, Source.LAGRANGE):
            raise BadInput(f"--symbolic: source {source.value} has no closed form")
        loads = [ld.name for ld in model.loads]
        names = (*MATRIX_NAMES, "F") if loads else MATRIX_NAMES
        derived = derive(model, Method(source.value))
        closed = {name: derived.matrix(name) for name in names}
        if fmt is Format.LATEX:
            print("\n".join(f"{name} = {sympy.latex(closed[name])}" for name in names)
                  + (f"\nloads = {', '.join(loads)}" if loads else ""))
        elif fmt is Format.JSON:
            print(json.dumps({"source": source.value, "coordinates": list(model.coordinate_names),
                              "inputs": list(model.input_names),
                              **({"loads": loads} if loads else {}),
                              "matrices": {k: [[str(e) for e in closed[k].row(i)]
                                               for i in range(closed[k].rows)]
                                           for k in names}}, indent=1))
        else:
            print("\n".join(f"{name} = {closed[name]}" for name in names)
                  + (f"\nloads: {' '.join(loads)}" if loads else ""))
        return 0
    mat = matrices_of(source, model)
    print(json.dumps(mat.to_json(), indent=1) if fmt is Format.JSON else _matrices_text(mat))
    return 0


# -- modes --------------------------------------------------------------------------------
def _cmd_modes(args: argparse.Namespace) -> int:
    from harness.analysis.linear import modes
    from harness.sources import Source, matrices_of

    table = modes(matrices_of(Source.parse(args.source), model_from_args(args)))
    if Format(args.format) is Format.JSON:
        print(json.dumps(table.to_json(), indent=1))
        return 0
    print(f"{'mode':>4} {'f_n [Hz]':>10} {'f_d [Hz]':>10} {'zeta [-]':>9}  shape "
          f"({' '.join(table.coordinates)})")
    for k, mode in enumerate(table.modes, 1):
        shape = " ".join(f"{v:+.3f}" for v in mode.shape)
        print(f"{k:>4} {mode.frequency_hz:10.4f} {mode.damped_frequency_hz:10.4f} "
              f"{mode.damping_ratio:9.4f}  {shape}")
    return 0


# -- audit --------------------------------------------------------------------------------
def _cmd_audit(args: argparse.Namespace) -> int:
    from harness.equations.paper import audit

    findings = audit()
    if Format(args.format) is Format.JSON:
        print(json.dumps([f.to_json() for f in findings], indent=1))
        return 0
    for f in findings:
        cell = f" {f.matrix}[{f.row},{f.col}]" if f.matrix else ""
        print(f"{f.where}{cell}\n  printed: {f.printed}\n  derived: {f.derived}")
        if f.note:
            print(f"  note:    {f.note}")
    print(f"{len(findings)} disagreement(s) between the printed text and the derivation")
    return 0


# -- derive -------------------------------------------------------------------------------
def _cmd_derive(args: argparse.Namespace) -> int:
    from harness.equations.classical import Method, compare_methods, derive
    from harness.model.description import chain_model

    if not args.compare_methods:
        closed = derive(model_from_args(args), Method(args.method))
        print("\n".join(f"{name} = {closed.matrix(name)}" for name in MATRIX_NAMES))
        return 0
    sizes = [n for n in (1, 2, 4, 8, 16, 32, 64) if n <= args.max_dof]
    models = [load_vehicle(DEFAULT_VEHICLE)] + [chain_model(n) for n in sizes]
    costs = compare_methods(models, repeat=args.repeat)
    if Format(args.format) is Format.JSON:
        print(json.dumps([{"model": c.model, "dof": c.dof, "method": c.method.value,
                           "seconds": c.seconds, "operations": c.operations} for c in costs],
                         indent=1))
        return 0
    print(f"{'model':<10} {'dof':>4} {'method':<12} {'seconds':>10} {'sympy ops':>10}")
    for c in costs:
        print(f"{c.model:<10} {c.dof:>4} {c.method.value:<12} {c.seconds:10.5f} "
              f"{c.operations:>10}")
    return 0


# -- scenarios and responses --------------------------------------------------------------
def _cmd_scenarios(args: argparse.Namespace) -> int:
    from harness.inputs.scenarios import get_scenario, scenario_names

    items = [get_scenario(n) for n in scenario_names()]
    if Format(args.format) is Format.JSON:
        print(json.dumps([s.to_json() for s in items], indent=1))
        return 0
    print(f"{'name':<16} {'speed [m/s]':>11} {'duration [s]':>12} {'dt [s]':>8} {'input':>6}  "
          "description")
    for s in items:
        print(f"{s.name:<16} {s.speed:11.1f} {s.duration:12.1f} {s.dt:8.0e} "
              f"{s.smoothness.name:>6}  {s.description}")
    return 0


def _scenario_response(args: argparse.Namespace):
    from harness.inputs.scenarios import get_scenario
    from harness.sources import Source, respond

    model = model_from_args(args)
    scenario = get_scenario(args.scenario)
    if args.seed is not None:
        scenario = scenario.with_seed(args.seed)
    dt = args.dt if args.dt is not None else scenario.dt
    response = respond(Source.parse(args.source), model, scenario.excitation(model),
                       t_end=scenario.duration, dt=dt, integrator=args.integrator)
    return model, scenario, response


def _cmd_response(args: argparse.Namespace) -> int:
    from harness.analysis.outputs import derived_outputs

    model, scenario, response = _scenario_response(args)
    derived = derived_outputs(model, response)
    u_names = [f"{u}" for u in response.inputs] + [f"{u}d" for u in response.inputs]
    head = ["t", *u_names, *response.coordinates, *derived.names]
    table = np.column_stack([response.t, response.u, response.ud, response.q, derived.values])
    if Format(args.format) is Format.JSON:
        print(json.dumps({"scenario": scenario.to_json(), "source": response.source,
                          "integrator": response.integrator, "dt": response.dt,
                          "columns": head, "units": _units(model, response, derived),
                          "data": {h: table[:, k].tolist() for k, h in enumerate(head)}}))
        return 0
    out = sys.stdout
    out.write(",".join(head) + "\n")
    np.savetxt(out, table, delimiter=",", fmt="%.10g")
    return 0


def _units(model: Model, response, derived) -> dict[str, str]:
    units = {"t": "s"}
    for u in response.inputs:
        units[u], units[f"{u}d"] = "m", "m/s"
    for c in model.coordinates:
        units[c.name] = c.unit
    units.update(zip(derived.names, derived.units, strict=True))
    return units


def _response_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", required=True, help="a name from 'crosscheck scenarios'")
    p.add_argument("--source", default="linear", help="linear, mujoco or exudyn")
    p.add_argument("--integrator", default=None, help="the engine's integrator by name")
    p.add_argument("--dt", type=float, default=None, help="step [s] (default: the scenario's)")
    p.add_argument("--seed", type=int, default=None, help="seed of a random road")
    _model_options(p)


# -- benchmarks ---------------------------------------------------------------------------
def _cmd_bench(args: argparse.Namespace) -> int:
    from harness.benchmarks import run_benchmarks

    results = run_benchmarks(args.only or None)
    if Format(args.format) is Format.JSON:
        print(json.dumps({b.name: b.to_json() for b in results}, indent=1))
        return 0
    print(f"{'benchmark':<18} {'seconds':>12} {'baseline [s]':>12} {'ratio':>7} {'target':>7}")
    for b in results:
        print(f"{b.name:<18} {b.seconds:12.4e} {b.baseline_seconds:12.4e} {b.ratio:7.2f} "
              f"{b.target_ratio:7.1f}  {'met' if b.met else 'NOT MET'}  {b.note}")
    return 0


# -- tolerances ---------------------------------------------------------------------------
def _progress(message: str) -> None:
    print(f"  {message}", file=sys.stderr, flush=True)


def _cmd_tolerances(args: argparse.Namespace) -> int:
    from harness.check import calibration

    model = model_from_args(args)
    names = args.scenarios or None
    as_json = Format(args.format) is Format.JSON
    sources = args.engines or None
    if args.fit:
        orders = calibration.measure_orders(model, _progress, sources)
        coefficients, geometric = calibration.fit(
            calibration.observe(model, _progress, names, sources), orders)
        print(json.dumps({"orders": {f"{s} {i}": {c.name: dataclasses.asdict(v)
                                                  for c, v in by.items()}
                                     for (s, i), by in coefficients.items()},
                          "geometric_coefficient": geometric}, indent=1) if as_json
              else calibration.fit_text(coefficients, geometric))
        return 0
    rows = calibration.ratio_table(model, _progress, names, sources)
    print(json.dumps([r.to_json() for r in rows], indent=1) if as_json
          else calibration.ratio_text(rows))
    return 0


# -- export -------------------------------------------------------------------------------
def _cmd_export(args: argparse.Namespace) -> int:
    if args.engine != "mujoco":
        raise BadInput(f"--engine {args.engine}: only mujoco has a model file to export (MJCF)")
    from harness.engines.mujoco import export_xml

    text = export_xml(model_from_args(args))
    if args.out is None:
        sys.stdout.write(text)
    else:
        try:
            with open(args.out, "w", encoding="utf-8") as handle:
                handle.write(text)
        except OSError as exc:
            raise BadInput(f"--out {args.out}: cannot write it ({exc.strerror})") from None
    return 0


# -- the nightly job ----------------------------------------------------------------------
def _config(args: argparse.Namespace, **extra):
    from harness.nightly.pipeline import RunConfig
    from harness.sources import ENGINES, Source

    engines = ENGINES if args.engines is None else tuple(Source.parse(e) for e in args.engines)
    for e in engines:
        if e not in ENGINES:
            raise BadInput(f"--engines {e.value}: not an engine "
                           f"(engines: {' '.join(x.value for x in ENGINES)})")
    if getattr(args, "jobs", 1) < 1:
        raise BadInput(f"--jobs {args.jobs}: must be at least 1")
    return RunConfig(engines=engines, vehicle=args.vehicle or DEFAULT_VEHICLE,
                     model_file=args.model, overrides=parse_overrides(args.set), **extra)


def _cmd_run(args: argparse.Namespace) -> int:
    from harness.nightly.job import job

    config = _config(args, scenarios=tuple(args.scenarios or ()), seed=args.seed,
                     jobs=args.jobs, convergence=not args.no_convergence)
    config.model()  # bad input stops here, before anything is computed
    return job(config, out=args.out, record=not args.no_record, history=args.history)


def _cmd_record(args: argparse.Namespace) -> int:
    from harness.nightly.job import record_one

    config = _config(args, scenarios=(args.scenario,), convergence=False)
    return record_one(config, out=args.out)


def _cmd_screenshot(args: argparse.Namespace) -> int:
    from harness.nightly.record.screenshot import screenshot

    try:
        shots = screenshot(args.file, args.out, time_s=args.time, only=args.tab)
    except RuntimeError as exc:
        print(f"crosscheck: screenshot failed: {exc} (see {args.out}/viewer.log)",
              file=sys.stderr)
        return 1
    for shot in shots:
        print(f"{shot.path}: {shot.tab}")
    return 0

def _cmd_sensitivity(args: argparse.Namespace) -> int:
    from harness.check.sensitivity import SensitivityConfig, run

    if args.seeds < 0:
        raise BadInput(f"--seeds {args.seeds}: must be 0 or more")
    config = SensitivityConfig(engines=tuple(args.engines or SensitivityConfig.engines),
                               faults=tuple(args.faults or ()),
                               seeds=tuple(range(1, args.seeds + 1)),
                               bisection=not args.no_bisection)
    report = run(config, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(json.dumps(report.to_json(), indent=2) if args.format == "json" else report.table())
    return 0 if report.targets.met else 1

# -- population sweeps -------------------------------------------------------------------
def _cmd_sweep(args: argparse.Namespace) -> int:
    from harness.sweep.job import SweepOptions, sweep_job

    options = SweepOptions(args.vehicle, args.model, args.population, tuple(args.vary),
                           args.ranges, args.seed, tuple(args.scenarios or ()),
                           tuple(args.engines or ()), tuple(args.integrators or ()),
                           tuple(args.dt or ()))
    return sweep_job(options, out=args.out, resume=args.resume, scheduler=args.scheduler,
                     workers=args.workers, progress=not args.no_progress)


def _sweep_options(p: argparse.ArgumentParser) -> None:
    group = p.add_mutually_exclusive_group()
    group.add_argument("--vehicle", default=None, help=f"base vehicle (default {DEFAULT_VEHICLE})")
    group.add_argument("--model", default=None, help="base vehicle from a TOML parameter file")
    p.add_argument("--population", type=int, default=None, metavar="SIZE",
                   help="number of vehicles (default 10, or 1 if nothing is varied)")
    p.add_argument("--vary", action="append", default=[], metavar="NAME=LO:HI[:log]",
                   help="a parameter range [SI], uniform or log-uniform; repeatable")
    p.add_argument("--ranges", default=None, metavar="FILE", help="TOML file of [vary.NAME]")
    p.add_argument("--seed", type=int, default=None, help="Latin hypercube seed (default 0)")
    p.add_argument("--scenarios", nargs="+", default=None, help="default: bump-10")
    p.add_argument("--engines", nargs="+", default=None, help="default: every engine")
    p.add_argument("--integrators", nargs="+", default=None, metavar="[ENGINE:]NAME",
                   help="default: each engine's own")
    p.add_argument("--dt", nargs="+", type=float, default=None, metavar="DT",
                   help="steps [s] (default: each scenario's)")
    p.add_argument("--out", required=True, help="the sweep's folder (rows, summary)")
    p.add_argument("--resume", action="store_true", help="continue the sweep in --out")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a running Dask scheduler (default: a local cluster)")
    p.add_argument("--workers", type=int, default=None,
                   help="local worker processes (default: one per core)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


# -- parser -------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="crosscheck", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("matrices", help="print M, K, S, G, H of one source")
    p.add_argument("--source", default="deformation",
                   help="deformation, newton, lagrange, mujoco, exudyn or drake")
    p.add_argument("--symbolic", action="store_true", help="closed form (sympy)")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON, Format.LATEX))
    p.set_defaults(func=_cmd_matrices)

    p = sub.add_parser("modes", help="print the modal table")
    p.add_argument("--source", default="deformation")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_modes)

    p = sub.add_parser("audit", help="where the paper's printed formulas disagree")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_audit)

    p = sub.add_parser("derive", help="closed form by one method, or compare the methods")
    p.add_argument("--method", default="deformation", choices=["deformation", "newton",
                                                                "lagrange"])
    p.add_argument("--compare-methods", action="store_true",
                   help="time and sympy operation count of the three methods as models grow")
    p.add_argument("--max-dof", type=int, default=32, help="largest chain for --compare-methods")
    p.add_argument("--repeat", type=int, default=3, help="timing repetitions (best is kept)")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_derive)

    p = sub.add_parser("scenarios", help="list the named road scenarios")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("response", help="time response of one source to one scenario")
    _response_options(p)
    _format_option(p, (Format.CSV, Format.JSON))
    p.set_defaults(func=_cmd_response)

    p = sub.add_parser("bench", help="benchmarks: harness against baselines, one run each")
    p.add_argument("--only", action="append", default=[], metavar="NAME",
                   help="run only this benchmark (repeatable)")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("tolerances", help="tolerance / observed error of every scenario, "
                       "engine and integrator; --fit refits the error model")
    p.add_argument("--fit", action="store_true",
                   help="measure orders and errors and print the fitted constants")
    p.add_argument("--scenarios", nargs="+", default=None, help="default: all")
    p.add_argument("--engines", nargs="+", default=None, help="default: every engine")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_tolerances)

    p = sub.add_parser("export", help="write an engine's model of a vehicle (MJCF for mujoco)")
    p.add_argument("--engine", default="mujoco", help="the engine (mujoco)")
    p.add_argument("--out", default=None, help="the file to write (default: stdout)")
    _model_options(p)
    p.set_defaults(func=_cmd_export)

    p = sub.add_parser("run", help="the nightly cross-check: report, recordings, history")
    p.add_argument("--out", default=None, help="report folder (default reports/<run-id>)")
    p.add_argument("--history", default=None, metavar="FILE",
                   help="the history of runs drift is checked against and appended to "
                        "(default: history.jsonl beside the report folder)")
    p.add_argument("--engines", nargs="+", default=None,
                   help="mujoco exudyn drake (default: all)")
    p.add_argument("--scenarios", nargs="+", default=None, help="default: all")
    p.add_argument("--seed", type=int, default=None, help="seed of the random roads")
    p.add_argument("--jobs", type=int, default=1, help="processes for the scenarios")
    p.add_argument("--no-convergence", action="store_true", help="skip the convergence study")
    p.add_argument("--no-record", action="store_true", help="write no rerun recordings")
    _model_options(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("record", help="write one rerun recording of one scenario")
    p.add_argument("--scenario", required=True)
    p.add_argument("--out", default=None, help="the .rrd file (default <scenario>.rrd)")
    p.add_argument("--engines", nargs="+", default=None)
    _model_options(p)
    p.set_defaults(func=_cmd_record)

    p = sub.add_parser("screenshot", help="one PNG per tab of a recording, in rerun's viewer")
    p.add_argument("file", help="the .rrd file")
    p.add_argument("--out", default="screenshots", help="folder for the PNGs")
    p.add_argument("--time", type=float, default=None, help="time cursor [s] (default: end)")
    p.add_argument("--tab", action="append", default=None, metavar="NAME",
                   help="only tabs whose name contains NAME (repeatable)")
    p.set_defaults(func=_cmd_screenshot)

    p = sub.add_parser("sensitivity", help="fault catalogue: what each check detects, from what "
                       "size (exit 1 if a detection target is missed)")
    p.add_argument("--engines", nargs="+", default=None, help="default: mujoco exudyn")
    p.add_argument("--faults", nargs="+", default=None, metavar="NAME", help="default: all")
    p.add_argument("--seeds", type=int, default=20, help="random-road seeds of the control")
    p.add_argument("--no-bisection", action="store_true", help="nominal sizes only")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=_cmd_sensitivity)

    p = sub.add_parser("sweep", help="a population sweep on Dask: where the engines disagree")
    _sweep_options(p)
    p.set_defaults(func=_cmd_sweep)
    return parser


#: Integer options and their sensible ranges, checked before any work: option -> (low, high).
INTEGER_RANGES = {
    "repeat": (1, 100),        # timing repetitions of derive --compare-methods
    "max_dof": (1, 64),        # the largest chain of --compare-methods (B takes 18 s at 64)
    "seed": (0, 2**32 - 1),    # numpy's seed range for the random roads and hypercubes
    "jobs": (1, 64),           # worker processes
    "seeds": (0, 1000),        # false-alarm roads of the sensitivity study
}


def check_ranges(args: argparse.Namespace) -> None:
    """BadInput naming the first integer option outside ``INTEGER_RANGES``."""
    for name, (low, high) in INTEGER_RANGES.items():
        value = getattr(args, name, None)
        if value is not None and not low <= value <= high:
            option = "--" + name.replace("_", "-")
            raise BadInput(f"{option} {value}: must be from {low} to {high}")


def main(argv: list[str] | None = None) -> int:
    """Run the command; return its exit status."""
    try:
        args = build_parser().parse_args(argv)
        check_ranges(args)
        return args.func(args)
    except BadInput as exc:
        print(f"crosscheck: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except KeyboardInterrupt:
        print("crosscheck: interrupted", file=sys.stderr)
        return 130
