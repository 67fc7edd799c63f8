"""The ``crosscheck`` sub-commands: each takes the parsed arguments and returns an exit status.

``harness.cli`` parses and maps errors to exit codes; the commands here call into the packages
and print. Heavy imports stay inside each command, so ``crosscheck matrices`` does not import
the engines or rerun.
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
from harness.model.description import Model
from harness.model.toml import load_model, parse_overrides
from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle


class Format(enum.Enum):
    """Output formats."""

    TEXT = "text"
    JSON = "json"
    LATEX = "latex"
    CSV = "csv"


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


def cmd_matrices(args: argparse.Namespace) -> int:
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
    if source is not Source.NONLINEAR:
        print(json.dumps(mat.to_json(), indent=1) if fmt is Format.JSON else _matrices_text(mat))
        return 0
    from harness.nonlinear.linearise import paper_gap_entries

    gap = paper_gap_entries(model, mat)
    if fmt is Format.JSON:
        print(json.dumps({**mat.to_json(), "paper_gap": [g.to_json() for g in gap]}, indent=1))
        return 0
    print(_matrices_text(mat))
    print("the deformation method's gap (exact linearisation minus the paper's matrices): "
          + ("none" if not gap else ""))
    for g in gap:
        print(f"  {g.matrix}[{g.row},{g.column}] = {g.value:+.6g}  ({g.relative:.2e} of "
              f"max|{g.matrix}|): {g.term}")
    return 0


# -- modes --------------------------------------------------------------------------------
def cmd_modes(args: argparse.Namespace) -> int:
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


# -- frf ----------------------------------------------------------------------------------
def cmd_frf(args: argparse.Namespace) -> int:
    from harness.check.compare import Verdict
    from harness.check.frequency import frf

    for name in args.sources:
        if name not in ("mujoco", "exudyn", "drake"):
            raise BadInput(f"--sources {name}: not an engine (mujoco, exudyn, drake)")
    checks, lines = frf(model_from_args(args), tuple(args.sources), output=args.output,
                        speed=args.speed)
    if args.plot:
        from harness.nightly.plots import frequency_errors

        frequency_errors(checks, args.plot)
    if Format(args.format) is Format.JSON:
        print(json.dumps([c.to_json() for c in checks], indent=1))
    else:
        print("\n".join(lines))
    return int(any(c.verdict is not Verdict.PASS for c in checks))


# -- audit --------------------------------------------------------------------------------
def cmd_audit(args: argparse.Namespace) -> int:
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
def cmd_derive(args: argparse.Namespace) -> int:
    from harness.equations.classical import Method, compare_methods, derive
    from harness.model.zoo import chain_model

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
def cmd_scenarios(args: argparse.Namespace) -> int:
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
    from harness.nonlinear.kinks import kink_times

    dt = args.dt if args.dt is not None else scenario.dt
    response = respond(Source.parse(args.source), model, scenario.excitation(model),
                       t_end=scenario.duration, dt=dt, integrator=args.integrator,
                       kinks=kink_times(scenario, model))
    return model, scenario, response


def cmd_response(args: argparse.Namespace) -> int:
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


# -- benchmarks ---------------------------------------------------------------------------
def cmd_bench(args: argparse.Namespace) -> int:
    from harness.benchmarks import run_benchmarks

    results = run_benchmarks(args.only or None)
    if Format(args.format) is Format.JSON:
        print(json.dumps({b.name: b.to_json() for b in results}, indent=1))
        return 0
    print(f"{'benchmark':<18} {'seconds':>12} {'baseline [s]':>12} {'ratio':>7} {'target':>7}")
    for b in results:
        print(f"{b.name:<18} {b.seconds:12.4e} {b.baseline_seconds:12.4e} {b.ratio:7.4g} "
              f"{b.target_ratio:7.3g}  {'met' if b.met else 'NOT MET'}  {b.note}")
    return 0


# -- tolerances ---------------------------------------------------------------------------
def _progress(message: str) -> None:
    print(f"  {message}", file=sys.stderr, flush=True)


def cmd_tolerances(args: argparse.Namespace) -> int:
    from harness.check import calibration

    model = model_from_args(args)
    names = args.scenarios or None
    as_json = Format(args.format) is Format.JSON
    sources = args.engines or None
    if args.fit_frequency or args.frequency:
        return _frequency_tolerances(model, sources, fit=args.fit_frequency, as_json=as_json)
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


def _frequency_tolerances(model, sources, *, fit: bool, as_json: bool) -> int:
    """``crosscheck tolerances --fit-frequency`` / ``--frequency``."""
    from harness.check import frequency_fit

    if fit:
        geometric = frequency_fit.geometric_coefficient(model, _progress)
        fits = frequency_fit.fit_lines(model, _progress, geometric, sources)
        print(json.dumps({"lines": {f"{f.source} {f.integrator}":
                                    dataclasses.asdict(f.coefficients) for f in fits},
                          "geometric_line_coefficient": geometric}, indent=1) if as_json
              else frequency_fit.fit_text(fits, geometric))
        return 0
    rows = frequency_fit.line_ratios(model, _progress, sources)
    print(json.dumps([r.to_json() for r in rows], indent=1) if as_json
          else frequency_fit.ratio_text(rows))
    return 0


# -- export -------------------------------------------------------------------------------
def cmd_export(args: argparse.Namespace) -> int:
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
    from harness.nightly.config import RunConfig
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


def cmd_run(args: argparse.Namespace) -> int:
    from harness.nightly import zoo
    from harness.nightly.job import job

    _warn_unlocked()
    names, many = args.vehicle, zoo.is_zoo(args.vehicle)
    args = argparse.Namespace(**{**vars(args), "vehicle": None if many else (names or [None])[0]})
    config = _config(args, scenarios=tuple(args.scenarios or ()), seed=args.seed,
                     jobs=args.jobs, convergence=not args.no_convergence,
                     sensitivity=not args.no_sensitivity, frequency=not args.no_frequency)
    if many:
        return zoo.zoo_job(zoo.zoo_configs(config, names), out=args.out,
                           record=not args.no_record, history=args.history)
    config.model()  # bad input stops here, before anything is computed
    return job(config, out=args.out, record=not args.no_record, history=args.history)


def _warn_unlocked() -> None:
    """One line on stderr when the installed engines are not the lock's."""
    from harness.releases.lock import engine_lock_warning

    warning = engine_lock_warning()
    if warning:
        print(warning, file=sys.stderr)


def cmd_versions(args: argparse.Namespace) -> int:
    from harness.releases.versions import versions

    return versions(args.engine, args.out, releases=args.releases, span=args.span,
                    bisect=args.bisect, metric=args.metric, vehicle=args.vehicle)


def cmd_record(args: argparse.Namespace) -> int:
    from harness.nightly.job import record_one

    config = _config(args, scenarios=(args.scenario,), convergence=False, sensitivity=False,
                     frequency=False)
    return record_one(config, out=args.out)


def cmd_screenshot(args: argparse.Namespace) -> int:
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

def cmd_sensitivity(args: argparse.Namespace) -> int:
    from harness.check.sensitivity import SensitivityConfig, run

    if args.seeds < 0:
        raise BadInput(f"--seeds {args.seeds}: must be 0 or more")
    config = SensitivityConfig(engines=tuple(args.engines or SensitivityConfig.engines),
                               faults=tuple(args.faults or ()),
                               seeds=tuple(range(1, args.seeds + 1)),
                               bisection=not args.no_bisection,
                               frequency=not args.no_frequency)
    report = run(config, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(json.dumps(report.to_json(), indent=2) if args.format == "json" else report.table())
    return 0 if report.targets.met else 1

# -- population sweeps -------------------------------------------------------------------
def cmd_sweep(args: argparse.Namespace) -> int:
    from harness.sweep.job import SweepOptions, sweep_job

    options = SweepOptions(args.vehicle, args.model, args.population, tuple(args.vary),
                           args.ranges, args.seed, tuple(args.scenarios or ()),
                           tuple(args.engines or ()), tuple(args.integrators or ()),
                           tuple(args.dt or ()))
    return sweep_job(options, out=args.out, resume=args.resume, scheduler=args.scheduler,
                     workers=args.workers, progress=not args.no_progress)
