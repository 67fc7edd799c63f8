"""The one adapter class: an engine's name, integrators and its three functions.

Every engine package builds one ``EngineAdapter`` from its own ``build``, ``matrices`` and
``simulate`` functions; the class only forwards to them and supplies the default integrator,
so the forwarding is written once for all engines. The functions are fields of the object,
not looked up in the engine's module at call time: a test that breaks an engine replaces a
field of the object the registry hands out (``monkeypatch.setattr(engine("mujoco"),
"simulate_fn", broken)``), and every caller, the worker processes forked from this one included,
sees the broken engine.
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Callable

__all__ = ["EngineAdapter"]


@dataclasses.dataclass(eq=False)
class EngineAdapter:
    """An engine behind the ``harness.engines.Engine`` protocol.

    Not frozen on purpose: tests replace its functions on the one object the registry holds.

    Parameters
    ----------
    name : str
        The engine's name in reports and on the command line (``"mujoco"``).
    Integrator : type[enum.Enum]
        The engine's integrators.
    default_integrator : enum.Enum
        The member of ``Integrator`` that ``simulate`` uses when given none.
    build_fn : callable
        ``build_fn(model)``: the engine's own model of the vehicle; BadInput if it cannot.
    matrices_fn : callable
        ``matrices_fn(model) -> Matrices`` in the paper's coordinates.
    simulate_fn : callable
        ``simulate_fn(model, excitation, *, t_end, dt, integrator) -> Response``.
    """

    name: str
    Integrator: type[enum.Enum]
    default_integrator: enum.Enum
    build_fn: Callable
    matrices_fn: Callable
    simulate_fn: Callable

    def __post_init__(self) -> None:
        if self.default_integrator not in self.Integrator:
            raise ValueError(f"{self.name}: default integrator {self.default_integrator!r} "
                             f"is not one of {self.Integrator.__name__}")

    def __repr__(self) -> str:
        return f"EngineAdapter({self.name!r})"

    def build(self, model):
        """The engine's own model of the vehicle, from its geometry; BadInput if it cannot."""
        return self.build_fn(model)

    def matrices(self, model):
        """M, K, S, G, H in the paper's coordinates, from the engine's own linearisation."""
        return self.matrices_fn(model)

    def simulate(self, model, excitation, *, t_end: float, dt: float,
                 integrator: enum.Enum | str | None = None):
        """The response on the grid ``t = k dt`` [s] up to ``t_end`` [s]; the default
        integrator when ``integrator`` is None."""
        chosen = self.default_integrator if integrator is None else integrator
        return self.simulate_fn(model, excitation, t_end=t_end, dt=dt, integrator=chosen)
