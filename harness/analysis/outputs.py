"""Derived outputs of a response: accelerations at points, element travel and forces."""

from __future__ import annotations

import dataclasses

import numpy as np

from harness.analysis.response import Response
from harness.model.description import BodyKind, Model
from harness.model.kinematics import body_point_motion

__all__ = ["DerivedOutputs", "derived_outputs"]


@dataclasses.dataclass(frozen=True)
class DerivedOutputs:
    """Named signals on the response's time grid.

    ``names`` and ``units`` give each column of ``values`` (shape (nt, k)):

    - ``acc_<body>_cg`` [m/s^2]: vertical acceleration of a rigid body's centre of mass;
    - ``acc_<point>`` [m/s^2]: vertical acceleration of each attachment point on a rigid body;
    - ``travel_<element>`` [m]: deformation of an element between two bodies (suspension
      travel, positive when extended);
    - ``force_<element>`` [N]: dynamic force of an element attached to a road input (tyre),
      positive in compression (the load change on the road).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    values: np.ndarray


def _motion(model: Model, response: Response, body: str, x: float, field: str) -> np.ndarray:
    data = getattr(response, field)  # real for a response, complex for a transfer
    return np.asarray(body_point_motion(model, body, x, lambda j: data[:, j]))


def _point(model: Model, response: Response, name: str, field: str) -> np.ndarray:
    point = model.point(name)
    if point.input is not None:
        k = model.input_names.index(point.input)
        return (response.u if field == "q" else response.ud)[:, k]
    return _motion(model, response, point.body, model.evaluate(point.x, model.values), field)


def derived_outputs(model: Model, response: Response) -> DerivedOutputs:
    """Accelerations, suspension travel and dynamic tyre forces of a response."""
    names, units, cols = [], [], []
    values = model.values
    for body in model.bodies:
        if body.kind is not BodyKind.RIGID:
            continue
        names.append(f"acc_{body.name}_cg")
        units.append("m/s^2")
        cols.append(_motion(model, response, body.name, model.evaluate(body.cg, values), "qdd"))
        for p in model.points:
            if p.body == body.name:
                names.append(f"acc_{p.name}")
                units.append("m/s^2")
                cols.append(_motion(model, response, body.name, model.evaluate(p.x, values),
                                    "qdd"))
    for e in model.elements:
        a, b = model.point(e.a), model.point(e.b)
        stretch = _point(model, response, e.b, "q") - _point(model, response, e.a, "q")
        if a.input is None and b.input is None:
            names.append(f"travel_{e.name}")
            units.append("m")
            cols.append(stretch)
            continue
        rate = _point(model, response, e.b, "qd") - _point(model, response, e.a, "qd")
        tension = np.zeros_like(stretch)
        if e.stiffness is not None:
            tension += model.evaluate(e.stiffness, values) * stretch
        if e.damping is not None:
            tension += model.evaluate(e.damping, values) * rate
        names.append(f"force_{e.name}")
        units.append("N")
        cols.append(-tension)
    return DerivedOutputs(tuple(names), tuple(units), np.column_stack(cols) if cols
                          else np.zeros((len(response.t), 0)))
