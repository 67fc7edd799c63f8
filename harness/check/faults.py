"""The fault catalogue: deliberate mistakes applied inside one engine, the reference left true.

A ``Fault`` names one mistake an adapter could make; ``FaultyEngine`` wraps a real engine (any
object satisfying ``harness.engines.Engine``) and makes that mistake, while the assembler and the
exact linear response keep computing the true vehicle. What each kind does:

``PARAMETER``
    One parameter of the model description scaled by ``1 + size``: the engine is handed a
    mutated copy of the description, nothing else changes.
``POINT``
    One attachment point on a rigid body moved by ``size`` metres along x (its offset
    expression becomes ``(x) + size``). Points on point masses are left out: a point mass only
    heaves, so where on it an element attaches does not enter a vertical model. The engines
    place the element's line at the moved point (its pitching end, ``engines.geometry``), so
    the fault is a wrong lever arm the matrices check sees.
``HEIGHT``
    One attachment point on a rigid body raised by ``size`` metres (its height expression
    becomes ``(z) + size``). Not in the catalogue: a height moves the engine's motion at second
    order in the road's amplitude and through the preloads' geometric stiffness, so the
    shipped small roads judged against the linear reference do not see it; the large roads
    against the exact nonlinear motion do (``tests/check/test_large_roads.py``).
``SIGN``
    One coordinate's sign flipped in the wrapper's output (matrices ``P A P``, ``P G``; the
    response's column): a wrong sign in an adapter's coordinate map.
``SWAP``
    Two coordinates exchanged in the output: a wrong permutation in the coordinate map.
``ROADS_SWAPPED``
    The front road drives the rear tyre and the other way round (matrices: G, H columns
    exchanged; response: the engine is simulated under the exchanged excitation).
``ROAD_INVERTED``
    The road applied upside down (G, H negated; the excitation negated).
``ROAD_DELAY``
    The road reaches the engine ``size`` steps late (``u(t - size dt)``, flat road before);
    matrices do not see a delay.
``DAMPER_DROPPED``
    One element's damping parameter set to zero.
``INTEGRATOR``
    The engine integrates with another of its own integrators than the one asked for (the
    first other member of its ``Integrator`` enum: MuJoCo's Euler for RK4, Exudyn's
    trapezoidal rule for generalized-alpha) and labels the response with the one asked for.
``STEP``
    The engine integrates with the step ``dt (1 + size)`` and reports the declared ``dt``.

Not in the catalogue: a missing preload and the wrong gravity. The ``Engine`` protocol has no
gravity or preload option, and what the adapters offer outside it does not make a fault:
Exudyn's ``gravity=`` and MuJoCo's ``Gravity.OFF`` recompute the spring preloads for the
gravity they set, so the vehicle stays at its equilibrium and its motion about it is unchanged
(vertical springs). The fault that matters, gravity and preload disagreeing, needs an engine
option that sets them apart (see ``UNSUPPORTED``).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping

import numpy as np

from harness.analysis.response import Response
from harness.equations.matrices import Matrices
from harness.errors import BadInput, finite_number
from harness.inputs.excitation import Excitation, InputSample
from harness.model.description import BodyKind, Model

__all__ = [
    "BLIND_SPOTS",
    "OUTSIDE_CATALOGUE",
    "UNSUPPORTED",
    "Fault",
    "FaultKind",
    "FaultyEngine",
    "catalogue",
    "find_fault",
]


class FaultKind(enum.Enum):
    """What kind of mistake a fault is (see the module docstring)."""

    PARAMETER = "parameter"
    POINT = "point"
    HEIGHT = "height"
    SIGN = "sign"
    SWAP = "swap"
    ROADS_SWAPPED = "roads-swapped"
    ROAD_INVERTED = "road-inverted"
    ROAD_DELAY = "road-delay"
    DAMPER_DROPPED = "damper-dropped"
    INTEGRATOR = "integrator"
    STEP = "step"


#: Kinds ``catalogue`` leaves out, each made by a test that names it: a raised point moves the
#: motion at second order in the road's amplitude, which the shipped small roads against the
#: linear reference do not see; it is the large roads' control (``HEIGHT`` above).
OUTSIDE_CATALOGUE = frozenset({FaultKind.HEIGHT})
#: Kinds with a continuous size, and the largest size bisection tries, with its unit:
#: relative parameter error, metres of point offset, steps of road delay, relative step error.
SIZE_RANGE: Mapping[FaultKind, tuple[float, str]] = {
    FaultKind.PARAMETER: (1e-1, "relative"),
    FaultKind.POINT: (1e-1, "m"),
    FaultKind.HEIGHT: (1e-1, "m"),
    FaultKind.ROAD_DELAY: (1e1, "steps"),
    FaultKind.STEP: (1e0, "relative"),
}
#: The smallest size bisection tries (any kind): below round-off of every check.
SMALLEST_SIZE = 1e-9

#: Faults the issue names that the Engine protocol cannot express, and why.
UNSUPPORTED: Mapping[str, str] = {
    "preload-missing": "the Engine protocol has no preload option; the adapters always preload "
                       "the springs for the gravity they simulate",
    "gravity-wrong": "the adapters' gravity options recompute the preloads, so the motion about "
                     "the equilibrium is unchanged: no fault; gravity apart from the preload "
                     "needs an engine option",
}

#: Faults of the catalogue that no check can honestly see on one engine, with the numbers that
#: say why: the study shows them (``harness.check.sensitivity``), uncaught, as blind spots and
#: not as misses of the target "every fault caught". None left: Exudyn's trapezoidal rule run
#: for generalized-alpha, whose errors at the nightly steps differ by 0.5 .. 1.3 % (below what
#: the error model resolves), is caught by the scheme check at a large step
#: (``harness.check.dissipation``).
BLIND_SPOTS: Mapping[tuple[str, str], str] = {}


@dataclasses.dataclass(frozen=True)
class Fault:
    """One deliberate mistake.

    Parameters
    ----------
    name : str
        Unique in the catalogue (``"c3"``, ``"sign-q4"``, ``"road-delay"``).
    kind : FaultKind
    size : float
        How big [the unit of ``SIZE_RANGE[kind]``]; 1 for kinds without a size.
    description : str
        One line.
    target : tuple of str
        What it acts on: a parameter, a point, one or two coordinates, an element.
    """

    name: str
    kind: FaultKind
    size: float
    description: str
    target: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        size = finite_number(f"fault {self.name}: size", self.size, self.unit)
        if self.continuous and not 0.0 < size <= SIZE_RANGE[self.kind][0]:
            raise BadInput(f"fault {self.name}: size must be in (0, "
                           f"{SIZE_RANGE[self.kind][0]:g}] [{self.unit}], got {size!r}")
        object.__setattr__(self, "size", size)

    @property
    def continuous(self) -> bool:
        """Whether the size can vary (and bisection can look for a threshold)."""
        return self.kind in SIZE_RANGE

    @property
    def unit(self) -> str:
        return SIZE_RANGE[self.kind][1] if self.continuous else "1"

    def with_size(self, size: float) -> Fault:
        """The same fault at another size (BadInput for a fault without one)."""
        if not self.continuous:
            raise BadInput(f"fault {self.name}: has no size to change")
        return dataclasses.replace(self, size=size)

    def to_json(self) -> dict:
        return {"name": self.name, "kind": self.kind.value, "size": self.size,
                "unit": self.unit, "description": self.description,
                "target": list(self.target)}


def catalogue(model: Model, *, parameter_size: float = 1e-3, point_size: float = 1e-3,
              delay_steps: float = 1.0, step_size: float = 1.0) -> tuple[Fault, ...]:
    """Every fault for ``model``, at the given nominal sizes.

    Parameters
    ----------
    model : Model
    parameter_size : float
        Relative parameter error [-].
    point_size : float
        Point offset [m].
    delay_steps : float
        Road delay [steps].
    step_size : float
        Relative step error [-] (1: twice the step).
    """
    faults = [Fault(name, FaultKind.PARAMETER, parameter_size,
                    f"{name} ({p.description}) x (1 + size)", (name,))
              for name, p in model.parameters.items()]
    rigid = {b.name for b in model.bodies if b.kind is BodyKind.RIGID}
    faults += [Fault(f"point-{p.name}", FaultKind.POINT, point_size,
                     f"attachment point {p.name} moved by size metres", (p.name,))
               for p in model.points if p.body in rigid]
    coords = model.coordinate_names
    faults += [Fault(f"sign-{c}", FaultKind.SIGN, 1.0, f"{c} reported with the wrong sign", (c,))
               for c in coords]
    faults += [Fault(f"swap-{a}-{b}", FaultKind.SWAP, 1.0, f"{a} and {b} exchanged", (a, b))
               for a, b in zip(coords[0::2], coords[1::2], strict=False)]
    if len(model.inputs) == 2:
        faults.append(Fault("roads-swapped", FaultKind.ROADS_SWAPPED, 1.0,
                            "front and rear roads exchanged", model.input_names))
    faults += [
        Fault("road-inverted", FaultKind.ROAD_INVERTED, 1.0, "road applied upside down",
              model.input_names),
        Fault("road-delay", FaultKind.ROAD_DELAY, delay_steps, "road reaches the engine size "
              "steps late", model.input_names),
    ]
    faults += [Fault(f"no-damper-{e.name}", FaultKind.DAMPER_DROPPED, 1.0,
                     f"damping of {e.name} ({e.damping}) set to zero", (e.name,))
               for e in model.elements if e.damping is not None]
    faults += [
        Fault("integrator", FaultKind.INTEGRATOR, 1.0, "another integrator than declared"),
        Fault("step", FaultKind.STEP, step_size, "step dt (1 + size) instead of the declared dt"),
    ]
    return tuple(faults)


def find_fault(faults: tuple[Fault, ...], name: str) -> Fault:
    """The fault called ``name`` (BadInput naming the known ones)."""
    for fault in faults:
        if fault.name == name:
            return fault
    if name in UNSUPPORTED:
        raise BadInput(f"--faults {name}: not supported: {UNSUPPORTED[name]}")
    raise BadInput(f"--faults {name}: unknown fault (known: {' '.join(f.name for f in faults)})")


# -- applying a fault ----------------------------------------------------------------------
def _mutated(model: Model, fault: Fault) -> Model:
    """The description the faulty engine is handed."""
    match fault.kind:
        case FaultKind.PARAMETER:
            (name,) = fault.target
            return model.with_values({name: model.values[name] * (1.0 + fault.size)})
        case FaultKind.POINT:
            points = tuple(dataclasses.replace(p, x=f"({p.x}) + {fault.size!r}")
                           if p.name == fault.target[0] else p for p in model.points)
            return dataclasses.replace(model, points=points)
        case FaultKind.HEIGHT:
            points = tuple(dataclasses.replace(p, z=f"({p.z}) + {fault.size!r}")
                           if p.name == fault.target[0] else p for p in model.points)
            return dataclasses.replace(model, points=points)
        case FaultKind.DAMPER_DROPPED:
            element = next(e for e in model.elements if e.name == fault.target[0])
            names = {str(s) for s in model.expression(element.damping).free_symbols}
            return model.with_values(dict.fromkeys(names, 0.0))
    return model


def _output_map(coordinates: tuple[str, ...], fault: Fault) -> np.ndarray:
    """The signed permutation P with ``q_reported = P q_engine``."""
    index = {c: k for k, c in enumerate(coordinates)}
    p = np.eye(len(coordinates))
    if fault.kind is FaultKind.SIGN:
        k = index[fault.target[0]]
        p[k, k] = -1.0
    elif fault.kind is FaultKind.SWAP:
        i, j = index[fault.target[0]], index[fault.target[1]]
        p[[i, j]] = p[[j, i]]
    return p


def _input_map(inputs: tuple[str, ...], fault: Fault) -> np.ndarray:
    """The matrix R with ``u_engine = R u_declared``."""
    r = np.eye(len(inputs))
    if fault.kind is FaultKind.ROADS_SWAPPED:
        r = r[::-1].copy()
    elif fault.kind is FaultKind.ROAD_INVERTED:
        r = -r
    return r


def _faulty_excitation(excitation: Excitation, fault: Fault, dt: float) -> Excitation:
    r = _input_map(tuple(excitation.inputs), fault)
    delay = fault.size * dt if fault.kind is FaultKind.ROAD_DELAY else 0.0

    def function(t: np.ndarray) -> InputSample:
        late = np.maximum(t - delay, 0.0)
        s = excitation(late)
        before = (t < delay)[:, None]  # flat road at rest until the delayed start
        return InputSample(*(np.where(before, 0.0, a) @ r.T for a in (s.u, s.ud, s.udd)))

    return dataclasses.replace(excitation, function=function,
                               description=f"{excitation.description} [{fault.name}]")


class FaultyEngine:
    """An engine that makes one fault; satisfies ``harness.engines.Engine``.

    It keeps the wrapped engine's name (so that the engine's own tolerances and expected
    orders judge it) and its integrators.

    Parameters
    ----------
    inner : Engine
        The real engine.
    fault : Fault
    """

    def __init__(self, inner, fault: Fault) -> None:
        self.inner, self.fault = inner, fault
        self.name = inner.name
        self.Integrator = inner.Integrator
        self.default_integrator = inner.default_integrator

    def __repr__(self) -> str:
        return f"FaultyEngine({self.name}, {self.fault.name}, size={self.fault.size:g})"

    def build(self, model: Model):
        return self.inner.build(_mutated(model, self.fault))

    def matrices(self, model: Model) -> Matrices:
        m = self.inner.matrices(_mutated(model, self.fault))
        p = _output_map(m.coordinates, self.fault)
        r = _input_map(m.inputs, self.fault)
        return dataclasses.replace(m, M=p @ m.M @ p.T, K=p @ m.K @ p.T, S=p @ m.S @ p.T,
                                   G=p @ m.G @ r, H=p @ m.H @ r)

    def _integrator(self, integrator) -> enum.Enum:
        if integrator is None:
            return self.default_integrator
        if isinstance(integrator, self.Integrator):
            return integrator
        for member in self.Integrator:
            if member.value == str(integrator).strip().lower():
                return member
        known = ", ".join(m.value for m in self.Integrator)
        raise BadInput(f"--integrator {integrator}: not a {self.name} integrator "
                       f"(known: {known})")

    def simulate(self, model: Model, excitation: Excitation, *, t_end: float, dt: float,
                 integrator=None) -> Response:
        declared = self._integrator(integrator)
        used, step = declared, dt
        if self.fault.kind is FaultKind.INTEGRATOR:
            used = next(m for m in self.Integrator if m is not declared)
        if self.fault.kind is FaultKind.STEP:
            step = dt * (1.0 + self.fault.size)
        response = self.inner.simulate(_mutated(model, self.fault),
                                       _faulty_excitation(excitation, self.fault, dt),
                                       t_end=t_end, dt=step, integrator=used)
        p = _output_map(response.coordinates, self.fault)
        given = excitation(response.t)
        return dataclasses.replace(
            response, q=response.q @ p.T, qd=response.qd @ p.T, qdd=response.qdd @ p.T,
            u=given.u, ud=given.ud, integrator=declared.value, dt=dt)
