"""What a recording plots: the signals of a response and their colours.

A signal is a linear combination of one response's coordinates (a coordinate itself, or the
vertical acceleration ``heave'' + x pitch''`` at a point of a body). Each is shown in a display
unit (``harness.nightly.units``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence

import numpy as np
import rerun as rr

from harness.analysis.response import Response
from harness.model.description import BodyKind, Model, Motion

__all__ = ["REFERENCE_COLOUR", "Signal", "colour", "join", "signals"]

#: The reference's colour: a mid grey reads on the viewer's dark and light themes alike.
REFERENCE_COLOUR = (128, 128, 128)
#: Engines and other sources: saturated colours that read on both themes (matplotlib's
#: tab10, whose orange and blue are also what the PNG plots use).
_COLOURS = {"linear": REFERENCE_COLOUR, "deformation": REFERENCE_COLOUR,
            "mujoco": (255, 127, 14), "exudyn": (31, 119, 180), "drake": (44, 160, 44)}
_SPARE_COLOURS = ((214, 39, 40), (148, 103, 189), (140, 86, 75), (227, 119, 194),
                  (188, 189, 34), (23, 190, 207))


@dataclasses.dataclass(frozen=True)
class Signal:
    """A linear combination ``sum w_j x_j`` of one response's coordinates.

    Parameters
    ----------
    path : str
        Entity path under ``/timeseries`` (one child per source).
    label : str
        What it is, for view titles.
    unit : str
        SI unit of the signal.
    field : str
        ``"q"`` (displacements) or ``"qdd"`` (accelerations).
    weights : mapping of str to float
        Coordinate name -> weight [-, or m for a pitch].
    """

    path: str
    label: str
    unit: str
    field: str
    weights: Mapping[str, float]

    @property
    def coordinate(self) -> str | None:
        """The coordinate this signal is, if it is one coordinate itself."""
        if self.field == "q" and len(self.weights) == 1:
            (name, weight), = self.weights.items()
            return name if weight == 1.0 else None
        return None

    def of(self, response: Response) -> np.ndarray | None:
        """The signal of ``response``, shape (nt,); None if it lacks a coordinate."""
        index = {name: j for j, name in enumerate(response.coordinates)}
        if any(name not in index for name in self.weights):
            return None
        data = getattr(response, self.field)
        out = np.zeros(len(response.t))
        for name, w in self.weights.items():
            out = out + w * data[:, index[name]]
        return out


def join(*parts: str) -> str:
    """An entity path from its parts, each escaped."""
    return "/" + "/".join(rr.escape_entity_path_part(p) for p in parts)


def colour(source: str, order: Sequence[str]) -> tuple[int, int, int]:
    """One colour per source, the same in every view (``order``: every source recorded)."""
    if source in _COLOURS:
        return _COLOURS[source]
    spare = [s for s in order if s not in _COLOURS]
    return _SPARE_COLOURS[spare.index(source) % len(_SPARE_COLOURS)]


def signals(model: Model) -> tuple[Signal, ...]:
    """Every coordinate, then the vertical accelerations of each body.

    A rigid body has one at its centre of mass and one at each attachment point; a point
    mass only one (``heave''``).
    """
    out = [Signal(join("timeseries", c.name), f"{c.name} {c.description or c.name}",
                  c.unit, "q", {c.name: 1.0}) for c in model.coordinates]
    names = {(c.body, c.motion): c.name for c in model.coordinates}
    rigid_first = sorted(model.bodies, key=lambda b: b.kind is not BodyKind.RIGID)
    for body in rigid_first:
        heave = names[(body.name, Motion.HEAVE)]
        if body.kind is not BodyKind.RIGID:
            out.append(Signal(join("timeseries", "acceleration", body.name, "cg"),
                              f"{body.name} vertical acceleration", "m/s^2", "qdd",
                              {heave: 1.0}))
            continue
        pitch = names[(body.name, Motion.PITCH)]
        cg = model.evaluate(body.cg, model.values)
        places = [("cg", "its centre of mass", cg)]
        places += [(p.name, f"{p.name}, {_side(model.evaluate(p.x, model.values) - cg)}",
                    model.evaluate(p.x, model.values))
                   for p in model.points if p.body == body.name]
        for where, what, x in places:
            # point_motion's rule heave + x pitch, as weights of the two coordinates
            weights = {heave: 1.0} | ({pitch: x} if x != 0.0 else {})
            out.append(Signal(join("timeseries", "acceleration", body.name, where),
                              f"{body.name} vertical acceleration at {what}", "m/s^2", "qdd",
                              weights))
    return tuple(out)


def _side(x: float) -> str:
    """Where an offset from the centre of mass is, in words (model x is positive rearwards)."""
    return f"{abs(x):.2f} m {'behind' if x > 0 else 'ahead'}"
