"""The ``crosscheck`` command: argument parsing, output formats and exit codes only.

Exit status: 0 success (and, for ``run``, everything within tolerance), 1 a cross-check
failed, 2 bad input (one line on stderr naming the culprit).
"""

from __future__ import annotations

import argparse
import sys

from harness import commands, commands_nonlinear, commands_ride
from harness.commands import Format
from harness.errors import BadInput
from harness.model.zoo import DEFAULT_VEHICLE

__all__ = ["build_parser", "main"]


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors exit with status 2 in one line."""

    def error(self, message: str) -> None:  # noqa: D102
        raise BadInput(f"{self.prog}: {message}")


#: What the command is, for a user (the first line of ``crosscheck --help``).
USER_SUMMARY = ("Cross-checks multibody engines (MuJoCo, Exudyn, Drake) against the exact "
                "linear equations of motion of a lumped road vehicle, assembled by the "
                "deformation method (Ferenczi, 1975): matrices, modes and time responses.")
#: The distributions ``--version`` names, crosscheck first.
VERSION_PACKAGES = ("crosscheck", "mujoco", "exudyn", "drake", "rerun-sdk")


def version_text() -> str:
    """Each distribution of ``VERSION_PACKAGES`` with its installed version (read from
    the package metadata; nothing is imported)."""
    from importlib.metadata import PackageNotFoundError, version

    def of(name: str) -> str:
        try:
            return version(name)
        except PackageNotFoundError:
            return "not installed"

    return ", ".join(f"{name} {of(name)}" for name in VERSION_PACKAGES)


def _model_options(parser: argparse.ArgumentParser, *, many: bool = False) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--vehicle", default=None, nargs="+" if many else None,
                       help=f"a shipped vehicle by name (default {DEFAULT_VEHICLE})"
                       + ("; several names or 'all': the zoo, a folder each" if many else ""))
    group.add_argument("--model", default=None, help="a TOML parameter file")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="override a parameter [SI units], repeatable")


def _engines_option(parser: argparse.ArgumentParser) -> None:
    """``--engines``: the engines to run against the exact nonlinear reference."""
    parser.add_argument("--engines", nargs="+", default=["mujoco", "exudyn", "drake"],
                        help="engines: mujoco, exudyn or drake (default all)")


def _format_option(parser: argparse.ArgumentParser, formats: tuple[Format, ...]) -> None:
    parser.add_argument("--format", default=formats[0].value,
                        choices=[f.value for f in formats])


def _response_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", required=True, help="a name from 'crosscheck scenarios'")
    p.add_argument("--source", default="linear",
                   help="linear, nonlinear (the exact equations), mujoco, exudyn or drake")
    p.add_argument("--integrator", default=None, help="the engine's integrator by name")
    p.add_argument("--dt", type=float, default=None, help="step [s] (default: the scenario's)")
    p.add_argument("--seed", type=int, default=None, help="seed of a random road")
    _model_options(p)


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
    parser = _Parser(prog="crosscheck", description=USER_SUMMARY)
    parser.add_argument("--version", action="version", version=version_text(),
                        help="crosscheck's version and the installed engines' releases")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("matrices", help="print M, K, S, G, H of one source")
    p.add_argument("--source", default="deformation",
                   help="deformation, newton, lagrange, nonlinear (the exact equations "
                   "linearised), mujoco, exudyn or drake")
    p.add_argument("--symbolic", action="store_true", help="closed form (sympy)")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON, Format.LATEX))
    p.set_defaults(func=commands.cmd_matrices)

    p = sub.add_parser("modes", help="print the modal table")
    p.add_argument("--source", default="deformation")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_modes)

    p = sub.add_parser("frf", help="each engine's frequency response through its integrator "
                       "against the exact transfer (multisine road)")
    _model_options(p)
    p.add_argument("--sources", nargs="+", default=["mujoco", "exudyn", "drake"],
                   help="engines: mujoco, exudyn or drake")
    p.add_argument("--output", default=None,
                   help="a response column (q1, acc_body_cg, travel_<element>, force_<tyre>); "
                   "default: every coordinate")
    p.add_argument("--speed", type=float, default=None,
                   help="drive the whole road at this speed [m/s] (default: the first input)")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="also plot gain and phase error against frequency")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_frf)

    p = sub.add_parser("ride", help="exact ride metrics on an ISO 8608 road: ISO 2631-1 a_w, "
                       "suspension travel, dynamic tyre load")
    _model_options(p)
    p.add_argument("--road", required=True, help="ISO 8608 class A..H")
    p.add_argument("--speed", type=float, required=True, help="forward speed [m/s]")
    p.add_argument("--engines", nargs="*", default=None, metavar="NAME",
                   help="also run these engines (mujoco, exudyn, drake; none named: all) on "
                   "the harness's ISO road and print their metrics beside the exact, with "
                   "error, bound and verdict")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands_ride.cmd_ride)

    p = sub.add_parser("validity", help="where the linear equations stop being good enough: "
                       "their error against the exact nonlinear motion over road amplitudes")
    _model_options(p, many=True)
    p.add_argument("--out", default=None, metavar="DIR",
                   help="also write validity.json, a plot per vehicle and summary.md (one "
                   "line per vehicle) there")
    p.add_argument("--roads", nargs="+", default=["bump", "iso"], metavar="ROAD",
                   help="the ladders: bump (1..150 mm), iso (class A/100 .. F) (default both)")
    p.add_argument("--plot", default=None, metavar="FILE.png",
                   help="also plot the error against the amplitude")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands_nonlinear.cmd_validity)

    p = sub.add_parser("large-roads", help="each engine on 100-150 mm obstacles and ISO D/E "
                       "roads against the exact nonlinear reference")
    _model_options(p)
    _engines_option(p)
    p.add_argument("--scenarios", nargs="+", default=None,
                   help="bump-100 pothole-100-15 kerb-150 iso-d-20 iso-e-10 (default all)")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands_nonlinear.cmd_large_roads)

    p = sub.add_parser("exact-detection", help="which parameter errors inside each engine "
                       "a response check against the exact nonlinear motion catches, and why "
                       "not where it does not")
    _model_options(p)
    p.add_argument("--scenario", default="iso-d-10",
                   help="a shipped scenario or a large road (default iso-d-10)")
    _engines_option(p)
    p.add_argument("--size", type=float, default=1e-3,
                   help="the relative parameter error made inside the engine (default 1e-3)")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands_nonlinear.cmd_exact_detection)

    p = sub.add_parser("energy", help="each engine's energy drift per integrator with the "
                       "dampers off after a bump, against its error model's bound")
    _model_options(p)
    _engines_option(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands_nonlinear.cmd_energy)

    p = sub.add_parser("audit", help="where the paper's printed formulas disagree")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_audit)

    p = sub.add_parser("derive", help="closed form by one method, or compare the methods")
    p.add_argument("--method", default="deformation", choices=["deformation", "newton",
                                                                "lagrange"])
    p.add_argument("--compare-methods", action="store_true",
                   help="time and sympy operation count of the three methods as models grow")
    p.add_argument("--max-dof", type=int, default=32, help="largest chain for --compare-methods")
    p.add_argument("--repeat", type=int, default=3, help="timing repetitions (best is kept)")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_derive)

    p = sub.add_parser("scenarios", help="list the named road scenarios")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_scenarios)

    p = sub.add_parser("response", help="time response of one source to one scenario")
    _response_options(p)
    _format_option(p, (Format.CSV, Format.JSON))
    p.set_defaults(func=commands.cmd_response)

    p = sub.add_parser("bench", help="benchmarks: harness against baselines, one run each")
    p.add_argument("--only", action="append", default=[], metavar="NAME",
                   help="run only this benchmark (repeatable)")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_bench)

    p = sub.add_parser("tolerances", help="tolerance / observed error of every scenario, "
                       "engine and integrator; --fit refits the error model")
    p.add_argument("--fit", action="store_true",
                   help="measure orders and errors and print the fitted constants")
    p.add_argument("--frequency", action="store_true",
                   help="bound / observed gain and phase error of every engine and "
                        "integrator on the multisine lines (harness.check.frequency_model)")
    p.add_argument("--fit-frequency", action="store_true",
                   help="measure the line errors' orders and print the fitted constants of "
                        "the line error model")
    p.add_argument("--scenarios", nargs="+", default=None, help="default: all")
    p.add_argument("--engines", nargs="+", default=None, help="default: every engine")
    _model_options(p)
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_tolerances)

    p = sub.add_parser("export", help="write an engine's model of a vehicle (MJCF for mujoco)")
    p.add_argument("--engine", default="mujoco", help="the engine (mujoco)")
    p.add_argument("--out", default=None, help="the file to write (default: stdout)")
    _model_options(p)
    p.set_defaults(func=commands.cmd_export)

    p = sub.add_parser("run", help="the nightly cross-check: report, recordings, history")
    p.add_argument("--out", default=None, help="report folder (default reports/<run-id>)")
    p.add_argument("--history", default=None, metavar="FILE",
                   help="the history of runs drift is checked against and appended to "
                        "(default: history.jsonl beside the report folder)")
    p.add_argument("--engines", nargs="+", default=None,
                   help="mujoco exudyn drake (default: all)")
    p.add_argument("--scenarios", nargs="+", default=None, help="default: all")
    p.add_argument("--seed", type=int, default=None, help="seed of the random roads")
    p.add_argument("--jobs", type=int, default=1,
                   help="worker processes for the job's units (engine runs, convergence "
                        "studies, judgements, recordings, plots), one BLAS thread each")
    p.add_argument("--no-convergence", action="store_true", help="skip the convergence study")
    p.add_argument("--no-sensitivity", action="store_true",
                   help="skip the detection study (the fault catalogue at nominal sizes)")
    p.add_argument("--no-frequency", action="store_true",
                   help="skip the engines' frequency responses (the multisine road)")
    p.add_argument("--no-record", action="store_true", help="write no rerun recordings")
    _model_options(p, many=True)
    p.set_defaults(func=commands.cmd_run)

    p = sub.add_parser("versions", help="the cross-check on several releases of one engine, "
                       "or the release that moved a metric (exit 1 on a flagged change)")
    p.add_argument("--engine", required=True, help="mujoco, exudyn or drake")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--releases", nargs="+", metavar="RELEASE",
                       help="releases by version, or 'lock' / 'newest'")
    which.add_argument("--range", dest="span", metavar="OLD:NEW",
                       help="the oldest, the newest and about five releases between")
    which.add_argument("--bisect", nargs=2, metavar=("GOOD", "BAD"),
                       help="the first release after GOOD at which --metric moves")
    p.add_argument("--metric", default=None, help="a key metric of summary.json (--bisect)")
    p.add_argument("--vehicle", default=DEFAULT_VEHICLE, help="a shipped vehicle")
    p.add_argument("--out", required=True, help="the report's folder")
    p.set_defaults(func=commands.cmd_versions)

    p = sub.add_parser("record", help="write one rerun recording of one scenario")
    p.add_argument("--scenario", required=True)
    p.add_argument("--out", default=None, help="the .rrd file (default <scenario>.rrd)")
    p.add_argument("--engines", nargs="+", default=None)
    _model_options(p)
    p.set_defaults(func=commands.cmd_record)

    p = sub.add_parser("screenshot", help="one PNG per tab of a recording, in rerun's viewer")
    p.add_argument("file", help="the .rrd file")
    p.add_argument("--out", default="screenshots", help="folder for the PNGs")
    p.add_argument("--time", type=float, default=None, help="time cursor [s] (default: end)")
    p.add_argument("--tab", action="append", default=None, metavar="NAME",
                   help="only tabs whose name contains NAME (repeatable)")
    p.set_defaults(func=commands.cmd_screenshot)

    p = sub.add_parser("sensitivity", help="fault catalogue: what each check detects, from what "
                       "size (exit 1 if a detection target is missed)")
    p.add_argument("--engines", nargs="+", default=None, help="default: mujoco exudyn drake")
    p.add_argument("--faults", nargs="+", default=None, metavar="NAME", help="default: all")
    p.add_argument("--seeds", type=int, default=20, help="random-road seeds of the control")
    p.add_argument("--no-bisection", action="store_true", help="nominal sizes only")
    p.add_argument("--no-frequency", action="store_true",
                   help="leave out the frequency check (the multisine road; at each fault's "
                   "nominal size only, never bisected)")
    _format_option(p, (Format.TEXT, Format.JSON))
    p.set_defaults(func=commands.cmd_sensitivity)

    p = sub.add_parser("sweep", help="a population sweep on Dask: where the engines disagree")
    _sweep_options(p)
    p.set_defaults(func=commands.cmd_sweep)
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
