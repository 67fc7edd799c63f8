"""The model zoo: the shipped vehicles (``harness/model/vehicles/*.toml``) and the chain."""

from __future__ import annotations

from collections.abc import Mapping
from importlib import resources

from harness.errors import BadInput
from harness.model.description import Body, Coordinate, Element, Input, Model, Parameter, Point
from harness.model.kinds import BodyKind, Motion
from harness.model.toml import load_model

__all__ = ["DEFAULT_VEHICLE", "chain_model", "load_vehicle", "vehicle_names"]


def vehicle_names() -> tuple[str, ...]:
    """Names of the shipped vehicles (``harness/model/vehicles/*.toml``)."""
    folder = resources.files("harness.model") / "vehicles"
    return tuple(sorted(p.name.removesuffix(".toml") for p in folder.iterdir()
                        if p.name.endswith(".toml")))


DEFAULT_VEHICLE = "half_car"


def load_vehicle(name: str = DEFAULT_VEHICLE,
                 overrides: Mapping[str, float] | None = None) -> Model:
    """Load a shipped vehicle by name (default: the seed's 4-DOF two-axle vehicle)."""
    if name not in vehicle_names():
        raise BadInput(f"--vehicle {name}: no such vehicle (known: {' '.join(vehicle_names())})")
    with resources.as_file(resources.files("harness.model") / "vehicles" / f"{name}.toml") as path:
        return load_model(path, overrides)


def chain_model(n: int, *, damping: bool = True) -> Model:
    """A chain of ``n`` point masses on springs (and dampers) above one road input.

    The model zoo's scalable member, used for the method-cost comparison and as a degenerate
    case (``n = 1``; ``damping=False``). Mass ``m{i}`` [kg], stiffness ``c{i}`` [N/m] and
    damping ``k{i}`` [N s/m] connect mass ``i`` to mass ``i - 1`` (mass 0 is the road).
    """
    if n < 1:
        raise BadInput(f"chain_model: n must be at least 1, got {n}")
    params = {}
    for i in range(1, n + 1):
        params[f"m{i}"] = Parameter(f"m{i}", 100.0 / i, "kg", "chain mass")
        params[f"c{i}"] = Parameter(f"c{i}", 1.0e4 * (1 + 0.1 * i), "N/m", "chain stiffness")
        if damping:
            params[f"k{i}"] = Parameter(f"k{i}", 50.0 * (1 + 0.05 * i), "N s/m", "chain damping")
    params["a"] = Parameter("a", 0.0, "m", "longitudinal position of the chain")
    bodies = tuple(Body(f"mass{i}", BodyKind.POINT_MASS, f"m{i}", None, "a")
                   for i in range(1, n + 1))
    coordinates = tuple(Coordinate(f"q{i}", f"mass{i}", Motion.HEAVE) for i in range(1, n + 1))
    points = (Point("road", None, "u1"),) + tuple(
        Point(f"p{i}", f"mass{i}", None) for i in range(1, n + 1))
    elements = tuple(
        Element(f"e{i}", "road" if i == 1 else f"p{i - 1}", f"p{i}", f"c{i}",
                f"k{i}" if damping else None)
        for i in range(1, n + 1))
    return Model(f"chain{n}", f"chain of {n} masses", params, bodies, coordinates,
                 (Input("u1", "a"),), points, elements, origin=f"chain_model({n})")
