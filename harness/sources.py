"""Every source of the vehicle's behaviour behind one interface.

A source answers ``matrices(model) -> Matrices`` and, where it simulates,
``respond(model, excitation, ...) -> Response``. The comparison, the report and the recorder
hold sources by this enum only; adding an engine means one adapter and one line here.

This module imports the assembler, the derivations and the linear analysis (scipy) only where
a function needs them, so that a command that only names a source (parsing ``--source``)
does not load them.
"""

from __future__ import annotations

import enum
from typing import TYPE_CHECKING

import numpy as np

from harness.analysis.response import Response
from harness.engines import Engine, EngineUnavailable, engine
from harness.equations.matrices import MATRIX_NAMES, Matrices
from harness.errors import BadInput, positive_number
from harness.inputs.excitation import Excitation
from harness.model.description import Model

if TYPE_CHECKING:
    import sympy

    from harness.equations.classical import Method

__all__ = ["ENGINES", "EngineUnavailable", "Source", "engine_of", "matrices_of",
           "on_pitch_axes", "paper_exact", "reference_matrices", "respond"]


class Source(enum.Enum):
    """Who produces matrices or responses."""

    DEFORMATION = "deformation"
    NEWTON = "newton"
    LAGRANGE = "lagrange"
    LINEAR = "linear"
    NONLINEAR = "nonlinear"
    MUJOCO = "mujoco"
    EXUDYN = "exudyn"
    DRAKE = "drake"

    @classmethod
    def parse(cls, text: str) -> Source:
        try:
            return cls(text)
        except ValueError:
            known = ", ".join(s.value for s in cls)
            raise BadInput(f"--source {text}: unknown source (known: {known})") from None


#: The simulation engines, in the order reports list them.
ENGINES = (Source.MUJOCO, Source.EXUDYN, Source.DRAKE)


def engine_of(source: Source) -> Engine:
    """The registered engine of an engine source (``EngineUnavailable`` if it cannot load)."""
    if source not in ENGINES:
        raise BadInput(f"--source {source.value}: not a simulation engine")
    return engine(source.value)


def _from_method(model: Model, method: Method) -> Matrices:
    from harness.equations.classical import derive
    from harness.equations.deformation import check_rest_position

    closed = derive(model, method)
    subs = {model.symbols[k]: v for k, v in model.values.items()}
    arrays = {name: np.array(closed.matrix(name).xreplace(subs).evalf(), dtype=float)
              .reshape(closed.matrix(name).shape) for name in (*MATRIX_NAMES, "F")}
    check_rest_position(model, arrays["S"])
    return Matrices(method.value, model.coordinate_names, model.input_names,
                    parameters=model.values, loads=tuple(ld.name for ld in model.loads),
                    **arrays)


def matrices_of(source: Source, model: Model) -> Matrices:
    """M, K, S, G, H of a model from one source, in the paper's coordinates."""
    from harness.equations.classical import Method
    from harness.equations.deformation import assemble

    if source in (Source.DEFORMATION, Source.LINEAR):
        return assemble(model)
    if source is Source.NEWTON:
        return _from_method(model, Method.NEWTON)
    if source is Source.LAGRANGE:
        return _from_method(model, Method.LAGRANGE)
    if source is Source.NONLINEAR:
        from harness.nonlinear.linearise import linearise

        return linearise(model)
    return engine_of(source).matrices(model)


def on_pitch_axes(model: Model) -> bool:
    """Whether every point and centre of mass sits at its body's pitch-axis height (the
    paper's assumption)."""
    return (all(model.parsed(p.z, f"points.{p.name}.z").is_zero for p in model.points)
            and all(model.parsed(b.cg_z, f"bodies.{b.name}.cg_z").is_zero
                    for b in model.bodies))


def paper_exact(model: Model) -> bool:
    """Whether the deformation method's matrices are the exact equations' linearisation: every
    point and centre of mass on its body's pitch axis (``on_pitch_axes``) and the described
    pose the static equilibrium (no free lengths given: with them the vehicle settles
    elsewhere, and the paper's method, which knows the described pose only, linearises at the
    wrong one)."""
    return on_pitch_axes(model) and not model.free_lengths_given


def reference_matrices(model: Model) -> Matrices:
    """The matrices the engines are judged against: the deformation method's when they are
    exact (``paper_exact``: there they equal the exact equations' linearisation, a symbolic
    test), else the exact equations' linearisation (``Source.NONLINEAR``), since off the axis
    the preloads and gravity add a stiffness the paper's method leaves out, and with given
    free lengths the equilibrium is another pose than the described one."""
    from harness.equations.deformation import assemble

    if paper_exact(model):
        return assemble(model)
    return matrices_of(Source.NONLINEAR, model)


def respond(source: Source, model: Model, excitation: Excitation, *, t_end: float, dt: float,
            integrator: str | None = None, kinks: tuple[float, ...] = ()) -> Response:
    """The time response of a model to a road input from one source.

    Parameters
    ----------
    source : Source
        ``LINEAR`` (exact response of the assembled matrices) or an engine.
    t_end : float
        Duration [s].
    dt : float
        Step [s]; the response is on the grid ``t = k dt``.
    integrator : str, optional
        The engine's integrator by name (its default if None).
    kinks : tuple of float
        Times [s] where the road input or a derivative jumps: the nonlinear reference
        restarts its integrators there (``harness.nonlinear.kinks``).
    """
    dt = positive_number("--dt", dt, "s")
    if source is Source.LINEAR:
        if integrator not in (None, "foh-exact"):
            raise BadInput(f"--integrator {integrator}: the linear source is exact (foh-exact)")
        from harness.analysis.linear import exact_response
        from harness.equations.deformation import assemble

        return exact_response(assemble(model), excitation, t_end=t_end, dt=dt)
    if source is Source.NONLINEAR:
        if integrator not in (None, "dop853"):
            raise BadInput(f"--integrator {integrator}: the nonlinear source integrates by "
                           "DOP853, checked by Radau (dop853)")
        from harness.nonlinear.integrate import respond as nonlinear

        return nonlinear(model, excitation, t_end=t_end, dt=dt, kinks=kinks).response
    if source not in ENGINES:
        raise BadInput(f"--source {source.value}: gives matrices only, no time response")
    return engine_of(source).simulate(model, excitation, t_end=t_end, dt=dt,
                                      integrator=integrator)


def symbolic_text(model: Model, method: Method) -> dict[str, sympy.Matrix]:
    """The closed-form matrices by one method, as sympy matrices by letter."""
    from harness.equations.classical import derive

    closed = derive(model, method)
    return {name: closed.matrix(name) for name in MATRIX_NAMES}
