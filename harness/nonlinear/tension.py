"""The elements' tensions along an exact motion, and where a tyre would leave the road.

The reference's springs are bilateral, as the engines' are: a tyre pulled away from the road
keeps pulling. So a lift-off is reported, not modelled: an element with one end on a road
(a tyre) whose tension ``c (L - L0) + k L'`` turns positive would have left the road then.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.analysis.response import Response
from harness.model.description import Model
from harness.nonlinear.compiled import compiled
from harness.nonlinear.equations import derive
from harness.nonlinear.statics import Statics

__all__ = ["LiftOff", "lift_off", "tensions"]


def tensions(model: Model, response: Response, held: Statics) -> np.ndarray:
    """Each element's tension [N] (positive pulling its ends together) at every time of
    ``response``, shape (nt, n_elements): ``L'`` by the chain rule through q' and u'."""
    functions = compiled(derive(model))
    p, values = held.constants, model.values
    c = np.array([float(model.evaluate(e.stiffness, values)) if e.stiffness else 0.0
                  for e in model.elements])
    k = np.array([float(model.evaluate(e.damping, values)) if e.damping else 0.0
                  for e in model.elements])
    out = np.empty((len(response.t), len(model.elements)))
    for j in range(len(response.t)):
        q, u = response.q[j] + held.pose, response.u[j]
        length = functions.lengths(q, u, p).ravel()
        rate = (functions.lengths_q(q, u, p).reshape(len(c), -1) @ response.qd[j]
                + functions.lengths_u(q, u, p).reshape(len(c), -1) @ response.ud[j])
        out[j] = c * (length - held.free_lengths) + k * rate
    return out


@dataclasses.dataclass(frozen=True)
class LiftOff:
    """Where each tyre (an element with an end on a road) would have left the road.

    Parameters
    ----------
    share : dict of str to float
        Per tyre, the share of the time its tension was positive [-].
    first : dict of str to float or None
        Per tyre, the first time it was [s] (None: never).
    """

    share: dict[str, float]
    first: dict[str, float | None]

    @property
    def any(self) -> bool:
        return any(s > 0.0 for s in self.share.values())

    def to_json(self) -> dict:
        return {"share": self.share, "first_s": self.first}

    def describe(self) -> str:
        off = [f"{name} {100 * share:.1f} % of the time from {self.first[name]:.3f} s"
               for name, share in self.share.items() if share > 0.0]
        return ("tyres lift off (bilateral here: reported, not modelled): " + "; ".join(off)
                if off else "no tyre lifts off")


def lift_off(model: Model, response: Response, held: Statics) -> LiftOff:
    """The lift-off of every tyre along the exact ``response``."""
    tyres = [j for j, e in enumerate(model.elements)
             if model.point(e.a).input is not None or model.point(e.b).input is not None]
    tension = tensions(model, response, held)
    share, first = {}, {}
    for j in tyres:
        name, off = model.elements[j].name, tension[:, j] > 0.0
        share[name] = float(np.mean(off))
        first[name] = float(response.t[np.argmax(off)]) if off.any() else None
    return LiftOff(share, first)
