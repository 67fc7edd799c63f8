"""Simulation engines behind one interface, held by a registry.

Every engine is an object satisfying ``Engine``: it builds its own model from the vehicle's
description (bodies, points, elements; parameter values only), gives the linear matrices in the
paper's coordinates from its own Jacobians, and simulates a road input with one of its own
integrators (an ``enum.Enum`` per engine). Adapters import the model description, the
excitation and the result types only: nothing downstream of them (no comparison, no linear
analysis, no report), so a wrong reference can never leak into an engine.

Every engine package's ``ENGINE`` is one ``EngineAdapter`` (``harness.engines.adapter``) of
its own functions; the protocol is what callers rely on, so a wrapper such as
``harness.check.faults.FaultyEngine`` is an engine too. The registry maps a name to a
factory; an engine whose library cannot be imported is reported as ``EngineUnavailable``
(bad input for the CLI, a failure of that engine for the nightly job).
"""

from __future__ import annotations

import enum
import importlib
from collections.abc import Callable
from typing import Protocol, runtime_checkable

from harness.analysis.response import Response
from harness.engines.adapter import EngineAdapter
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["Engine", "EngineAdapter", "EngineUnavailable", "engine", "engine_names",
           "refuse_load_histories", "register"]


class EngineUnavailable(BadInput):
    """An engine's adapter or library cannot be imported."""


@runtime_checkable
class Engine(Protocol):
    """What every simulation engine offers.

    Attributes
    ----------
    name : str
        The engine's name in reports and on the command line (``"mujoco"``).
    Integrator : type[enum.Enum]
        The engine's integrators; ``default_integrator`` is one of them.
    """

    name: str
    Integrator: type[enum.Enum]
    default_integrator: enum.Enum

    def build(self, model: Model):
        """The engine's own model of the vehicle, from its geometry; BadInput if it cannot."""
        ...

    def matrices(self, model: Model) -> Matrices:
        """M, K, S, G, H in the paper's coordinates, from the engine's own linearisation."""
        ...

    def simulate(self, model: Model, excitation: Excitation, *, t_end: float, dt: float,
                 integrator: enum.Enum | str | None = None) -> Response:
        """The response on the grid ``t = k dt`` [s] up to ``t_end`` [s]."""
        ...


def refuse_load_histories(engine_name: str, excitation: Excitation, w) -> None:
    """BadInput if the excitation drives loads: the engines apply the road only.

    Parameters
    ----------
    engine_name : str
        For the message.
    excitation : Excitation
        The input, whose ``loads`` name the load histories it carries.
    w : ndarray or None, shape (nt, n_loads)
        Those histories on the engine's grid [-].
    """
    if excitation.loads and w is not None and bool((w != 0).any()):
        raise BadInput(f"--source {engine_name}: the excitation drives the loads "
                       f"{', '.join(excitation.loads)}; this engine applies road inputs only "
                       "(loads act in the linear source)")


#: name -> "module:attribute" of the engine object; imported on first use, since each engine
#: library is a heavy optional import for the commands that need none.
_FACTORIES: dict[str, str] = {
    "mujoco": "harness.engines.mujoco:ENGINE",
    "exudyn": "harness.engines.exudyn:ENGINE",
    "drake": "harness.engines.drake:ENGINE",
}
_LOADED: dict[str, Engine] = {}


def register(name: str, target: str | Callable[[], Engine]) -> None:
    """Add an engine: ``target`` is ``"module:attribute"`` or a factory returning the engine."""
    _FACTORIES[name] = target
    _LOADED.pop(name, None)


def engine_names() -> tuple[str, ...]:
    """The registered engines, in the order reports list them."""
    return tuple(_FACTORIES)


def engine(name: str) -> Engine:
    """The engine registered as ``name``.

    Raises
    ------
    BadInput
        For a name nobody registered.
    EngineUnavailable
        When the engine's library cannot be imported.
    """
    if name in _LOADED:
        return _LOADED[name]
    if name not in _FACTORIES:
        raise BadInput(f"engine {name!r}: unknown (known: {', '.join(_FACTORIES)})")
    target = _FACTORIES[name]
    try:
        if callable(target):
            obj = target()
        else:
            module, attribute = target.split(":")
            obj = getattr(importlib.import_module(module), attribute)
    except ImportError as exc:
        raise EngineUnavailable(f"engine {name} is not available: {exc}") from None
    _LOADED[name] = obj
    return obj
