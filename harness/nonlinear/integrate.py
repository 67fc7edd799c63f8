"""The nonlinear reference's time response: two independent integrators and their disagreement.

The exact equations are integrated by scipy's ``Radau`` (implicit, order 5, with the analytic
Jacobian of ``compiled``) and by ``DOP853`` (explicit, order 8), both at ``RTOL``, split at
the road's kinks (where u, u' or u'' jump a high-order method loses its order; each piece
starts again from the state at the kink). The response is DOP853's; the peak-normalised
largest difference of the two, per coordinate, is the reference's error bar.

Coordinates are measured from the reference pose, the static equilibrium ``Statics.pose``
(the described pose unless the description gives its free lengths): the integrators carry
``q - pose``, and the equations are evaluated at ``q``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import scipy.integrate

from harness.analysis.response import Response, step_count
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.model.description import Model
from harness.nonlinear.compiled import Compiled, compiled
from harness.nonlinear.equations import derive
from harness.nonlinear.statics import Statics, statics

__all__ = ["ATOL", "METHODS", "RTOL", "STANDARD_GRAVITY", "NonlinearResponse", "exact_motion",
           "respond", "trajectory"]

#: Relative tolerance of both integrators [-]: the issue's 1e-12, well above the 100 eps below
#: which scipy refuses, and two decades above the round-off of one step of these states.
RTOL = 1e-12
#: The absolute tolerance is ``RTOL`` times the motion's size [m, rad, m/s, rad/s]: the
#: largest road input or initial state (every coordinate moves about as much as the road does,
#: a pitch about that over a metre of wheelbase, a rate that times the modes' 1..100 rad/s),
#: and never below ``ATOL``. A fixed 1e-15 instead took twice the Radau steps on a 50 mm bump
#: (states crossing zero held to 1e-15 m) for no change in the error bar.
ATOL = 1e-15
#: The integrators, the first giving the response, the second its check.
METHODS = ("DOP853", "Radau")
#: Gravity [m/s^2], the engines' (they all build with 9.81).
STANDARD_GRAVITY = 9.81


@dataclasses.dataclass(frozen=True)
class NonlinearResponse:
    """The reference's response and its error bar.

    Parameters
    ----------
    response : Response
        By ``METHODS[0]`` (source ``"nonlinear"``).
    check : Response
        By ``METHODS[1]``.
    error_bar : ndarray, shape (n,)
        Largest ``|q_0 - q_1|`` over the grid, over the peak of ``|q_0|``, per coordinate [-].
    statics : Statics
        The free lengths and static tensions it used.
    """

    response: Response
    check: Response
    error_bar: np.ndarray
    statics: Statics

    @property
    def worst_error_bar(self) -> float:
        """The largest error bar of any coordinate [-]."""
        return float(np.max(self.error_bar, initial=0.0))


class _System:
    """``x' = f(t, x)`` for ``x = (q, q')`` of one description and parameter set."""

    def __init__(self, functions: Compiled, constants: np.ndarray, excitation: Excitation,
                 n: int, n_loads: int, pose: np.ndarray) -> None:
        self.f, self.p, self.excitation, self.n = functions, constants, excitation, n
        self.n_loads, self.pose = n_loads, pose

    def inputs(self, t: float) -> np.ndarray:
        s = self.excitation.function(np.array([t]))  # one time: the shapes are its own
        parts = [s.u[0], s.ud[0]]
        if self.n_loads:
            parts.append(s.w[0])
        return np.concatenate(parts)

    def acceleration(self, t: float, x: np.ndarray) -> np.ndarray:
        q, qd = x[:self.n] + self.pose, x[self.n:]
        return np.linalg.solve(self.f.mass(q, self.p),
                               self.f.forcing(q, qd, self.inputs(t), self.p).ravel())

    def rate(self, t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[self.n:], self.acceleration(t, x)])

    def jacobian(self, t: float, x: np.ndarray) -> np.ndarray:
        n, q, qd, r = self.n, x[:self.n] + self.pose, x[self.n:], self.inputs(t)
        mass = self.f.mass(q, self.p)
        a = np.linalg.solve(mass, self.f.forcing(q, qd, r, self.p).ravel())
        dq = self.f.forcing_q(q, qd, r, self.p) - self.f.mass_times_q(q, a, self.p)
        out = np.zeros((2 * n, 2 * n))
        out[:n, n:] = np.eye(n)
        out[n:, :n] = np.linalg.solve(mass, dq)
        out[n:, n:] = np.linalg.solve(mass, self.f.forcing_qd(q, qd, r, self.p))
        return out


def _pieces(t: np.ndarray, kinks: Sequence[float]) -> list[tuple[float, float]]:
    cuts = sorted({float(k) for k in kinks if t[0] < k < t[-1]})
    edges = [float(t[0]), *cuts, float(t[-1])]
    return list(zip(edges[:-1], edges[1:], strict=True))


def _integrate(system: _System, method: str, t: np.ndarray, kinks: Sequence[float],
               x0: np.ndarray) -> np.ndarray:
    """States at every ``t``, integrated piece by piece between the kinks."""
    states = np.empty((len(t), len(x0)))
    states[0], x = x0, x0
    extra = {"jac": system.jacobian} if method == "Radau" else {}
    size = max(float(np.max(np.abs(system.excitation(t).u), initial=0.0)),
               float(np.max(np.abs(x0), initial=0.0)))
    atol = max(RTOL * size, ATOL)
    for a, b in _pieces(t, kinks):
        inside = np.flatnonzero((t > a) & (t <= b))
        times = np.unique(np.concatenate([t[inside], [b]]))
        sol = scipy.integrate.solve_ivp(system.rate, (a, b), x, method=method, t_eval=times,
                                        rtol=RTOL, atol=atol, **extra)
        if sol.status != 0 or not np.all(np.isfinite(sol.y)):
            raise BadInput(f"nonlinear: {method} failed between t = {a:g} s and {b:g} s: "
                           f"{sol.message}")
        states[inside] = sol.y[:, np.searchsorted(times, t[inside])].T
        x = sol.y[:, -1]
    return states


def _response(system: _System, method: str, model: Model, t: np.ndarray,
              states: np.ndarray, dt: float) -> Response:
    n = system.n
    qdd = np.array([system.acceleration(tk, xk) for tk, xk in zip(t, states, strict=True)])
    sample = system.excitation(t)
    return Response("nonlinear", model.coordinate_names, model.input_names, t, states[:, :n],
                    states[:, n:], qdd, sample.u, sample.ud, method.lower(), dt)


def trajectory(model: Model, excitation: Excitation, t: np.ndarray, *, constants: np.ndarray,
               method: str, kinks: Sequence[float] = (),
               initial: np.ndarray | None = None,
               pose: np.ndarray | None = None) -> Response:
    """The exact equations of ``model`` integrated by one method, on the grid ``t`` [s].

    Parameters
    ----------
    constants : ndarray
        ``p``: parameter values, free lengths [m] and gravity [m/s^2] (``Statics.constants``).
    method : str
        One of ``METHODS``.
    kinks : sequence of float
        Times [s] where the input or a derivative jumps.
    initial : ndarray, shape (2 n,), optional
        ``(q, q')`` at ``t[0]`` [m, rad, m/s, rad/s]; default at rest in the reference pose.
    pose : ndarray, shape (n,), optional
        The reference pose the coordinates (``initial`` and the response's) are measured from,
        from the described pose [m, rad] (``Statics.pose``); default the described pose.
    """
    if method not in METHODS:
        raise BadInput(f"nonlinear: method {method!r}: unknown (known: {', '.join(METHODS)})")
    n = len(model.coordinates)
    system = _System(compiled(derive(model)), np.asarray(constants, dtype=float), excitation,
                     n, len(model.loads),
                     np.zeros(n) if pose is None else np.asarray(pose, dtype=float))
    x0 = np.zeros(2 * n) if initial is None else np.asarray(initial, dtype=float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    return _response(system, method, model, t, _integrate(system, method, t, kinks, x0), dt)


def exact_motion(model: Model, excitation: Excitation, t: np.ndarray, *,
                 kinks: Sequence[float] = (), gravity: float = STANDARD_GRAVITY) -> Response:
    """The exact motion from rest in the reference pose by ``METHODS[0]`` alone, on the grid
    ``t`` [s]: for a use that needs a few digits of it (a geometric floor, an order, a line's
    amplitude), where the check by ``METHODS[1]`` would cost minutes on a random road."""
    equations = derive(model)
    held = statics(model, equations, compiled(equations), gravity)
    return trajectory(model, excitation, t, constants=held.constants, method=METHODS[0],
                      kinks=kinks, pose=held.pose)


def respond(model: Model, excitation: Excitation, *, t_end: float, dt: float,
            kinks: Sequence[float] = (), gravity: float = STANDARD_GRAVITY) -> NonlinearResponse:
    """The exact nonlinear response of ``model`` to ``excitation`` on ``t = k dt``, from rest
    in the reference pose, by both ``METHODS``.

    Parameters
    ----------
    t_end, dt : float
        Duration and output step [s].
    kinks : sequence of float
        Times [s] where the input or a derivative jumps (``kink_times``).
    gravity : float
        [m/s^2]; the free lengths hold the described pose against it.
    """
    t = np.arange(step_count("nonlinear", t_end, dt) + 1) * dt
    equations = derive(model)
    held = statics(model, equations, compiled(equations), gravity)
    responses = [trajectory(model, excitation, t, constants=held.constants, method=m,
                            kinks=kinks, pose=held.pose) for m in METHODS]
    peak = np.max(np.abs(responses[0].q), axis=0)
    gap = np.max(np.abs(responses[0].q - responses[1].q), axis=0)
    bar = np.divide(gap, peak, out=np.where(gap > 0, np.inf, 0.0), where=peak > 0)
    return NonlinearResponse(responses[0], responses[1], bar, held)
