"""Tyre ride metrics from the exact spectra: static loads, dynamic load coefficient, lift share.

The static load of a tyre is its force when the vehicle, unstressed at the described pose,
settles under gravity on a level road: ``S q_s = f_g`` with ``f_g`` the generalised weights
(each body's ``-m g`` at its centre of mass, through the one kinematic rule of
``harness.model.kinematics``), and the tyre's force at ``q_s`` by the same definition the
time outputs use (``harness.analysis.outputs``). The dynamic load coefficient is the RMS of
the tyre's dynamic force over its static load; for a Gaussian road the share of time the
dynamic force unloads the tyre entirely (it would leave the road) is ``Phi(-1 / DLC)``.
"""

from __future__ import annotations

import dataclasses
import math
import types

import numpy as np

from harness.analysis.outputs import derived_outputs
from harness.analysis.spectra import ride_mean_square
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.inputs.iso8608 import IsoClass
from harness.model.description import Model
from harness.model.kinematics import body_point_motion

__all__ = ["GRAVITY", "RideMetric", "TyreRide", "lift_share", "ride_metrics", "static_loads",
           "tyre_ride"]

#: Gravity [m/s^2]: the value the engines' models use (MuJoCo, Exudyn and Drake builders).
GRAVITY = 9.81


def _weights(model: Model, gravity: float) -> np.ndarray:
    """Generalised gravity forces [N, N m]: ``-m g`` at each body's centre of mass."""
    n = len(model.coordinates)
    out = np.zeros(n)
    values = model.values
    for body in model.bodies:
        x = model.evaluate(body.cg, values)
        mass = model.evaluate(body.mass, values)
        for j in range(n):
            out[j] += -mass * gravity * float(body_point_motion(
                model, body.name, x, lambda k, j=j: 1.0 if k == j else 0.0))
    return out


def _tyres(model: Model) -> tuple[str, ...]:
    return tuple(e.name for e in model.elements
                 if model.point(e.a).input is not None or model.point(e.b).input is not None)


def static_loads(model: Model, matrices: Matrices, *, gravity: float = GRAVITY
                 ) -> dict[str, float]:
    """Each tyre's static load [N] (compression positive), by element name."""
    qs = np.linalg.solve(matrices.S, _weights(model, gravity))
    m = len(model.inputs)
    rest = types.SimpleNamespace(t=np.zeros(1), q=qs[None, :], qd=np.zeros((1, len(qs))),
                                 qdd=np.zeros((1, len(qs))), u=np.zeros((1, m)),
                                 ud=np.zeros((1, m)))
    derived = derived_outputs(model, rest)
    return {name: float(derived.values[0, derived.names.index(f"force_{name}")])
            for name in _tyres(model)}


def lift_share(dlc: float) -> float:
    """The share of time a Gaussian dynamic load of ``dlc`` times the static one unloads the
    tyre entirely: ``P(F_dyn < -F_static) = Phi(-1 / DLC)`` [-]."""
    return 0.5 * math.erfc(1.0 / (math.sqrt(2.0) * dlc)) if dlc > 0 else 0.0


@dataclasses.dataclass(frozen=True)
class TyreRide:
    """One tyre on one road: static load [N], dynamic load RMS [N], DLC and lift share [-]."""

    tyre: str
    static_load: float
    dynamic_rms: float

    @property
    def dlc(self) -> float:
        return self.dynamic_rms / self.static_load

    @property
    def lift_share(self) -> float:
        return lift_share(self.dlc)


def tyre_ride(model: Model, matrices: Matrices, road: IsoClass, *, speed: float,
              gravity: float = GRAVITY) -> tuple[TyreRide, ...]:
    """Every tyre's ride metrics on an ISO 8608 road at ``speed`` [m/s], from the exact
    spectra over the road model's band."""
    loads = static_loads(model, matrices, gravity=gravity)
    for name, load in loads.items():
        if not load > 0:
            raise BadInput(f"tyre {name}: carries no static load ({load:.3g} N): no DLC")
    return tuple(TyreRide(name, load, ride_mean_square(model, matrices, f"force_{name}", road,
                                                       speed=speed).rms)
                 for name, load in loads.items())


@dataclasses.dataclass(frozen=True)
class RideMetric:
    """One exact ride metric: what, of which output, its value and unit, and its quadrature
    error bound (same unit) where carried: a_w and travel RMS carry quad's; the tyre metrics
    report 0 (their quadrature is the same kind, its bound is not carried yet)."""

    metric: str
    output: str
    value: float
    unit: str
    error: float = 0.0

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def _sprung_point_mass_heaves(model: Model) -> tuple[str, ...]:
    """``acc_<coordinate>`` of each point mass no element ties to a road input (a quarter
    car's body, a seat): a rigid body's accelerations are outputs of their own."""
    unsprung = set()
    for e in model.elements:
        a, b = model.point(e.a), model.point(e.b)
        if a.input is not None and b.body is not None:
            unsprung.add(b.body)
        if b.input is not None and a.body is not None:
            unsprung.add(a.body)
    heaves = {c.body: c.name for c in model.coordinates if c.motion.value == "heave"}
    return tuple(f"acc_{heaves[b.name]}" for b in model.bodies
                 if b.kind.value == "point_mass" and b.name not in unsprung
                 and b.name in heaves)


def ride_metrics(model: Model, matrices: Matrices, road: IsoClass, *, speed: float
                 ) -> tuple[RideMetric, ...]:
    """The exact ride metrics on an ISO 8608 road at ``speed`` [m/s] over the road band:
    ISO 2631-1 a_w (Wk) of every vertical body acceleration and (We) of every pitch
    acceleration, the RMS of every suspension travel, and each tyre's dynamic load RMS, DLC and
    lift share."""
    from harness.analysis.comfort import Weighting, ride_aw
    from harness.analysis.spectra import transfer

    outputs = transfer(model, matrices, [1.0]).outputs
    sprung = set(_sprung_point_mass_heaves(model))
    coordinates = {f"acc_{c}" for c in model.coordinate_names}
    pitch = {f"acc_{c.name}" for c in model.coordinates if c.motion.value == "pitch"}
    out = []
    for name in outputs:
        if name.startswith("acc_") and (name not in coordinates or name in sprung):
            aw = ride_aw(model, matrices, name, road, speed=speed)
            out.append(RideMetric("a_w (Wk)", name, aw.rms, "m/s^2",
                                  aw.error / (2 * aw.rms) if aw.rms else 0.0))
        elif name in pitch:
            aw = ride_aw(model, matrices, name, road, speed=speed, weighting=Weighting.WE)
            out.append(RideMetric("a_w (We)", name, aw.rms, "rad/s^2",
                                  aw.error / (2 * aw.rms) if aw.rms else 0.0))
        elif name.startswith("travel_"):
            ms = ride_mean_square(model, matrices, name, road, speed=speed)
            out.append(RideMetric("RMS", name, ms.rms, "m",
                                  ms.error / (2 * ms.rms) if ms.rms else 0.0))
    for tyre in tyre_ride(model, matrices, road, speed=speed):
        out += [RideMetric("dynamic load RMS", f"force_{tyre.tyre}", tyre.dynamic_rms, "N"),
                RideMetric("static load", f"force_{tyre.tyre}", tyre.static_load, "N"),
                RideMetric("DLC", f"force_{tyre.tyre}", tyre.dlc, "-"),
                RideMetric("lift share", f"force_{tyre.tyre}", tyre.lift_share, "-")]
    return tuple(out)
