"""The ``crosscheck`` command: argument parsing, output formats and exit codes only.

Exit status: 0 success (and, for ``run``, everything within tolerance), 1 a cross-check
failed, 2 bad input (one line on stderr naming the culprit).
"""

from __future__ import annotations

import argparse
import enum
import json
import sys
from collections.abc import Callable

import numpy as np
import sympy

from harness.errors import BadInput
from harness.matrices import MATRIX_NAMES, Matrices
from harness.model import DEFAULT_VEHICLE, Model, load_model, load_vehicle, parse_overrides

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
    return "\n".join(lines)


def _cmd_matrices(args: argparse.Namespace) -> int:
    from harness.derive import Method
    from harness.sources import Source, matrices_of, symbolic_text

    model = model_from_args(args)
    source = Source.parse(args.source)
    fmt = Format(args.format)
    if args.symbolic or fmt is Format.LATEX:
        if source not in (Source.DEFORMATION, Source.NEWTON, Source.LAGRANGE):
            raise BadInput(f"--symbolic: source {source.value} has no closed form")
        closed = symbolic_text(model, Method(source.value))
        if fmt is Format.LATEX:
            print("\n".join(f"{name} = {sympy.latex(closed[name])}" for name in MATRIX_NAMES))
        elif fmt is Format.JSON:
            print(json.dumps({"source": source.value, "coordinates": list(model.coordinate_names),
                              "inputs": list(model.input_names),
                              "matrices": {k: [[str(e) for e in closed[k].row(i)]
                                               for i in range(closed[k].rows)]
                                           for k in MATRIX_NAMES}}, indent=1))
        else:
            print("\n".join(f"{name} = {closed[name]}" for name in MATRIX_NAMES))
        return 0
    mat = matrices_of(source, model)
    print(json.dumps(mat.to_json(), indent=1) if fmt is Format.JSON else _matrices_text(mat))
    return 0


# -- modes --------------------------------------------------------------------------------
def _cmd_modes(args: argparse.Namespace) -> int:
    from harness.linear import modes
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
    from harness.paper import audit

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
    from harness.derive import Method, compare_methods, derive
    from harness.model import chain_model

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


# -- parser -------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="crosscheck", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("matrices", help="print M, K, S, G, H of one source")
    p.add_argument("--source", default="deformation",
                   help="deformation, newton, lagrange, mujoco or exudyn")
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

    for register in _EXTENSIONS:
        register(sub)
    return parser


#: Further sub-commands, registered by ``register(subparsers)`` functions.
_EXTENSIONS: list[Callable] = []


def main(argv: list[str] | None = None) -> int:
    """Run the command; return its exit status."""
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except BadInput as exc:
        print(f"crosscheck: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
