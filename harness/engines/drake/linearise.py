"""M, K, S, G, H from Drake's own linearisation, two routes; modes; the equilibrium.

At the reference pose (the static equilibrium, gravity on and springs preloaded, see
``build``) the plant's continuous state ``x = [q; v]`` obeys ``x' = A x`` to first order, with
``A = [[0, I], [A21, A22]]`` over every joint, roads included. ``CalcMassMatrix`` gives the mass
matrix ``M_d`` there, and ``M_d A21`` and ``M_d A22`` are the generalized forces per unit position
and velocity; in paper coordinates (``CoordinateMap.block``, rows the free coordinates)::

    S = -(M_d A21)[q, q]   H = (M_d A21)[q, u]   K = -(M_d A22)[q, q]   G = (M_d A22)[q, u]

F, the loads' generalized forces per unit of their time histories, is ``J_z^T`` of each load's
point times its magnitude (Drake's translational Jacobian). The road bodies sit on their own
kinematic trees, so ``M_d`` has no vehicle-road entries and
the road mass never enters these rows. ``A`` comes from one of two routes (``Route``):

``autodiff``
    ``FirstOrderTaylorApproximation`` of the plant: Drake's forward dynamics in
    ``AutoDiffXd``, exact derivatives to round-off.
``central-differences``
    Central differences of ``CalcTimeDerivatives`` in double, one position or velocity at a
    time, with the step ``FD_STEP`` (relative, made exact in floating point).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Mapping

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import InputPortSelection, OutputPortSelection
from pydrake.systems.primitives import FirstOrderTaylorApproximation

from harness.arrays import frozen, relative_error
from harness.equations.matrices import LOAD_MATRIX, MATRIX_NAMES, Matrices
from harness.errors import BadInput, parse_enum
from harness.model.description import Model

from .build import DrakeVehicle, Gravity, build, point_frame

__all__ = ["FD_STEP", "Equilibrium", "Modes", "Route", "equilibrium", "matrices", "modes",
           "state_matrix"]

SOURCE = "drake"
#: Central-difference step [m, rad, m/s, rad/s]: truncation (sin of the pitch) ~h^2 / 6 and
#: round-off ~eps |x'| / h balance near 1e-5 (measured by ``step_errors`` in the tests).
FD_STEP = 1e-5


class Route(enum.Enum):
    """How ``A`` is obtained from Drake."""

    AUTODIFF = "autodiff"
    CENTRAL_DIFFERENCES = "central-differences"


def _representable(x: float, step: float) -> float:
    h = step * max(1.0, abs(x))
    return (x + h) - x


def _central_differences(vehicle: DrakeVehicle, step: float) -> np.ndarray:
    plant = vehicle.plant
    context = vehicle.context()
    x0 = plant.GetPositionsAndVelocities(context).copy()
    derivatives = plant.AllocateTimeDerivatives()
    columns = []
    for index in range(len(x0)):
        h = _representable(x0[index], step)
        sides = []
        for direction in (1.0, -1.0):
            x = x0.copy()
            x[index] += direction * h
            plant.SetPositionsAndVelocities(context, x)
            plant.CalcTimeDerivatives(context, derivatives)
            sides.append(derivatives.CopyToVector())
        columns.append((sides[0] - sides[1]) / (2.0 * h))
    return np.column_stack(columns)


def state_matrix(vehicle: DrakeVehicle, *, route: Route = Route.AUTODIFF,
                 step: float = FD_STEP) -> np.ndarray:
    """Drake's ``A`` (2 nv, 2 nv) at the reference pose, all joints, Drake's order and signs.

    Parameters
    ----------
    vehicle : DrakeVehicle
    route : Route
    step : float
        Central-difference step [m, rad, m/s, rad/s] (``CENTRAL_DIFFERENCES`` only).
    """
    if route is Route.AUTODIFF:
        linear = FirstOrderTaylorApproximation(
            vehicle.plant, vehicle.context(), input_port_index=InputPortSelection.kNoInput,
            output_port_index=OutputPortSelection.kNoOutput)
        return np.array(linear.A())
    return _central_differences(vehicle, step)


def _check_step(step: float) -> float:
    if isinstance(step, bool) or not (isinstance(step, float | int) and 0.0 < step < 1.0):
        raise BadInput(f"drake: finite-difference step must be in (0, 1), got {step!r}")
    return float(step)


def vehicle_matrices(vehicle: DrakeVehicle, model: Model, *, route: Route = Route.AUTODIFF,
                     step: float = FD_STEP) -> Matrices:
    """M, K, S, G, H of a built plant (see the module docstring) in paper coordinates."""
    a = state_matrix(vehicle, route=route, step=_check_step(step))
    nq = vehicle.cmap.nq
    mass = vehicle.plant.CalcMassMatrix(vehicle.context())
    per_position, per_velocity = mass @ a[nq:, :nq], mass @ a[nq:, nq:]
    block = vehicle.cmap.block
    return Matrices(source=SOURCE, coordinates=model.coordinate_names,
                    inputs=model.input_names, M=block(mass, "q", "q"),
                    K=-block(per_velocity, "q", "q"), S=-block(per_position, "q", "q"),
                    G=block(per_velocity, "q", "u"), H=block(per_position, "q", "u"),
                    parameters=model.values, loads=tuple(ld.name for ld in model.loads),
                    F=load_matrix(vehicle, model), pose=vehicle.pose)


def load_matrix(vehicle: DrakeVehicle, model: Model) -> np.ndarray:
    """F (n, n_loads) [N, N m per unit w]: each load's magnitude, upwards at its point,
    as generalized forces ``J_z^T f`` from Drake's translational Jacobian of the point."""
    plant, cmap = vehicle.plant, vehicle.cmap
    context = vehicle.context()
    world = plant.world_frame()
    columns = []
    for load in model.loads:
        frame, position = point_frame(model, plant, load.point)
        jacobian = plant.CalcJacobianTranslationalVelocity(
            context, JacobianWrtVariable.kV, frame, position, world, world)
        magnitude = float(model.evaluate(load.magnitude, model.values))
        columns.append(cmap.paper_v(jacobian[2]) * magnitude)
    return np.column_stack(columns) if columns else np.zeros((len(cmap.coordinates), 0))


def matrices(model: Model, *, route: Route | str = Route.AUTODIFF,
             gravity: Gravity = Gravity.ON, step: float = FD_STEP) -> Matrices:
    """M, K, S, G, H of the Drake plant of ``model`` by Drake's own linearisation.

    Parameters
    ----------
    model : Model
        Any description the plant can represent [SI].
    route : Route or str
        ``autodiff`` (default) or ``central-differences``.
    gravity : Gravity
        Linearise the gravity-loaded, preloaded plant (default) or the gravity-free one.
    step : float
        Central-difference step [m, rad, m/s, rad/s], relative to ``max(1, |x|)``.

    Returns
    -------
    Matrices
        Source ``"drake"``, in the paper's coordinates and SI units.
    """
    route = parse_enum(Route, route, "drake: --route")
    return vehicle_matrices(build(model, gravity=gravity), model, route=route, step=step)


@dataclasses.dataclass(frozen=True)
class Modes:
    """Eigenvalues of the vehicle's own linearisation (roads held).

    Parameters
    ----------
    eigenvalues : ndarray of complex, shape (2n,)
        Of ``[[0, I], [A21, A22]]`` restricted to the free coordinates [1/s], sorted by
        magnitude, then imaginary part.
    """

    eigenvalues: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "eigenvalues", frozen(self.eigenvalues, dtype=complex))

    @property
    def frequency_hz(self) -> np.ndarray:
        """Undamped natural frequencies ``|lambda| / 2 pi`` [Hz]."""
        return np.abs(self.eigenvalues) / (2.0 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        """``-Re(lambda) / |lambda|`` [-]."""
        return -self.eigenvalues.real / np.abs(self.eigenvalues)


def modes(model: Model, *, route: Route | str = Route.AUTODIFF) -> Modes:
    """The vehicle's eigenvalues from Drake's ``A`` (no assembler matrix involved)."""
    vehicle = build(model)
    a = state_matrix(vehicle, route=parse_enum(Route, route, "drake: --route"))
    cmap, nq = vehicle.cmap, vehicle.cmap.nq
    n = len(cmap.coordinates)
    veh = np.block([[np.zeros((n, n)), np.eye(n)],
                    [cmap.block(a[nq:, :nq], "q", "q"), cmap.block(a[nq:, nq:], "q", "q")]])
    values = np.linalg.eigvals(veh)
    return Modes(values[np.lexsort((values.imag, np.abs(values)))])


@dataclasses.dataclass(frozen=True)
class Equilibrium:
    """The reference pose as the static equilibrium of the gravity-loaded plant.

    Parameters
    ----------
    qdd : ndarray, shape (n,)
        Accelerations of the free coordinates at rest there [m/s^2, rad/s^2].
    tensions : mapping of str to float
        Static force in each element [N], positive in tension (``c (L - L0)``).
    gravity_free : mapping of str to float
        Relative difference of each matrix, gravity-loaded against gravity-free [-].
    """

    qdd: np.ndarray
    tensions: Mapping[str, float]
    gravity_free: Mapping[str, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "qdd", frozen(self.qdd))


def equilibrium(model: Model, *, route: Route | str = Route.AUTODIFF) -> Equilibrium:
    """The reference pose is the equilibrium; gravity leaves the linearisation alone."""
    route = parse_enum(Route, route, "drake: --route")
    loaded = build(model, gravity=Gravity.ON)
    derivatives = loaded.plant.AllocateTimeDerivatives()
    loaded.plant.CalcTimeDerivatives(loaded.context(), derivatives)
    vdot = derivatives.CopyToVector()[loaded.cmap.nq:]
    tensions = {s.name: s.stiffness * (s.length - s.free_length) for s in loaded.springs}
    with_gravity = vehicle_matrices(loaded, model, route=route)
    without = matrices(model, route=route, gravity=Gravity.OFF)
    errors = {k: relative_error(with_gravity.matrix(k), without.matrix(k))
              for k in (*MATRIX_NAMES, LOAD_MATRIX)}
    return Equilibrium(loaded.cmap.paper_v(vdot), tensions, errors)
