"""The exact motion's leading departure from the linear one, by perturbation.

Write the exact equations (``equations``) as ``R(x) = M(q) q'' - F(q, q', r) = 0`` with
``x = (q, q', q'', r)`` and ``r = (u, u', w)``. At the reference pose ``R(0) = 0`` (the free
lengths of ``statics``), and on the pitch axes its Jacobian there is the deformation method's
``M q'' + K q' + S q - G u' - H u - F w`` exactly (``linearise``). A road ``e r1`` drives
``q = e q1 + e^2 q2 + e^3 q3 + O(e^4)``: ``q1`` is the linear response, and each further
order the response of the same linear system, from rest, to a forcing made of the lower ones,

    M q2'' + K q2' + S q2 = -1/2 D2R[x1, x1],
    M q3'' + K q3' + S q3 = -D2R[x1, x2] - 1/6 D3R[x1, x1, x1],

with ``x_k = (q_k, q_k', q_k'', r_k)``, ``r_2 = r_3 = 0`` and ``DkR`` the k-th derivative of
``R`` at rest. On the pitch axes ``D2R[x1, x1]`` vanishes: a point moves horizontally by
``a (1 - cos theta)``, second order, which enters an element's length only at fourth order,
and every vertical force's arm shrinks as ``cos theta``, so the ``theta^2`` term of a pitch
equation is ``-theta^2 / 2`` times that equation's residual at rest, which the statics' free
lengths make zero (with every free length 1 mm off, ``q2`` is 5e-8 of the peak instead of
4e-18: ``tests/nonlinear/test_perturbation.py``). So ``q2 = 0`` there, and the leading
departure is ``q3``: cubic in the road, its peak-normalised size the ``theta^2`` that the fitted
floor ``G theta^2`` described. The distance of the exact motion from the linear one is
``q2 + q3`` to leading order, with a remainder of relative order ``theta`` (measured:
``REMAINDER_COEFFICIENT``).

``DkR`` along a direction is ``d^k/de^k R(e d)`` at ``e = 0``, ``k!`` times the Taylor
coefficient of ``R(e d)`` (``taylor``), derived once per derivation in symbols (kept like the
other caches, ``cache.CheckedCache``, checked on first reuse against central differences of
the compiled equations) and evaluated along the linear motion at every
sample of its grid. Each forcing is held first-order between those samples; the hold errs by
O(dt^2) on a smooth road and by up to one step's share of a jump where the road's rate jumps
(a C0 road), so its error is estimated by doing it all again on every other sample:
``|q(dt) - q(2 dt)|`` bounds the error of ``q(dt)`` for any order of at least one
(Richardson with p = 1).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import sympy

from harness.analysis.linear import StateSpace, state_space
from harness.analysis.response import Response
from harness.analysis.transition import output_step
from harness.arrays import frozen
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.model.description import Model
from harness.nonlinear.cache import CheckedCache
from harness.nonlinear.compiled import Compiled, _plain, compiled, evaluation_point
from harness.nonlinear.equations import Equations, derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import statics
from harness.nonlinear.taylor import coefficients

__all__ = ["DERIVATIVE_FD_RTOL", "REMAINDER_COEFFICIENT", "Derivatives", "Perturbation",
           "derivatives", "perturbation"]

#: How far the compiled directional derivatives may be from central differences of the
#: compiled ``R`` along the same direction, relative to the first derivative along it (the
#: linear force the direction makes, against which the perturbation's forces count; the second
#: derivative vanishes on the pitch axes, so its own size is no scale) [-]. The fourth-order
#: stencils at a step of ``_FD_STEP`` agree with them to 6e-12 (the half car with and without
#: driver, the quarter car), 3e-10 (three_axle) and 1.1e-8 (the tractor's third; truncation
#: ``h^4`` above the step, round-off ``eps / h^k`` below it); 1e-7 is nine times the worst,
#: while a derivative of other equations, or one term of it dropped, is off by more (at the
#: test state the half car's second and third derivatives are 1.2e-5 and 2.9e-4 of the first,
#: the tractor's 8.7e-5 and 3e-3).
DERIVATIVE_FD_RTOL = 1e-7
#: The differences' step, relative to the direction's largest entry [-] (see above).
_FD_STEP = 3e-2
#: The allowance for the higher orders [1/rad]: the remainder ``(q_nl - q_lin) - (q2 + q3)``,
#: peak-normalised, is at most this times the peak pitch times the departure ``q2 + q3``. On
#: the half car it is relative order ``theta`` (a ladder of amplitudes keeps the ratio
#: remainder / (departure theta) within 1.36 .. 1.90: bump-10 1.47 .. 1.61 at 1x .. 8x,
#: smooth-bump-10 1.63 .. 1.66 at 0.5x .. 4x, pothole-15 1.36 .. 1.38 at 1x .. 4x, cleat-10
#: 1.88 .. 1.90 at 1x and 4x, iso-b-20 1.51, iso-d-10 0.52; the exact motion by DOP853, the
#: linear one at 2048 input samples per step on the C0 roads, 256 and 64 on the C1 and C2 ones,
#: so that its own hold error stays below 2 % of the remainder). The largest, 1.90, rounded up.
REMAINDER_COEFFICIENT = 2.0


@dataclasses.dataclass(frozen=True)
class Derivatives:
    """``D2R[d, d]`` and ``D3R[d, d, d]`` at rest, compiled.

    Parameters
    ----------
    size : int
        ``N = 3 n + nr``: the entries of a direction ``d = (q, q', q'', u, u', w)``.
    second, third : callable
        ``(d, p) -> ndarray (nt, n)`` for ``d`` of shape (nt, N) [SI of ``x``] and ``p`` the
        constants (``Statics.constants``) [SI]: the generalised forces [N, N m].
    """

    size: int
    second: Callable[[np.ndarray, np.ndarray], np.ndarray]
    third: Callable[[np.ndarray, np.ndarray], np.ndarray]


def _residual(equations: Equations) -> tuple[sympy.Matrix, tuple]:
    """``R`` in plain symbols, and its variables ``x = (q, q', q'', r)``."""
    q, qd, r, replace = _plain(equations)
    qdd = tuple(sympy.Dummy(f"qdd{j}") for j in range(len(q)))
    mass = equations.mass_matrix.xreplace(replace)
    forcing = equations.forcing.xreplace(replace).reshape(len(q), 1)
    return mass * sympy.Matrix(qdd) - forcing, (*q, *qd, *qdd, *r)


def _vectorised(args: list, expressions: list, n: int) -> Callable[..., np.ndarray]:
    """``lambdify`` of ``n`` expressions of a direction's entries (arrays over time) and the
    constants, each broadcast to the direction's samples (a constant entry stays a scalar)."""
    function = sympy.lambdify(args, expressions, modules="numpy", cse=True)

    def call(d: np.ndarray, p: np.ndarray) -> np.ndarray:
        d = np.atleast_2d(np.asarray(d, dtype=float))
        values = function(list(d.T), np.asarray(p, dtype=float))
        return np.column_stack([np.broadcast_to(np.asarray(v, dtype=float), (len(d),))
                                for v in values]).reshape(len(d), n)
    return call


def _derivatives(equations: Equations) -> Derivatives:
    residual, x = _residual(equations)
    d = [sympy.Dummy(f"d{j}") for j in range(len(x))]
    series = coefficients(list(residual), dict(zip(x, d, strict=True)), 3)
    args, n = [d, equations.constants], len(equations.q)
    return Derivatives(len(x), _vectorised(args, [2 * t[2] for t in series], n),
                       _vectorised(args, [6 * t[3] for t in series], n))


def _residual_at(functions: Compiled, x: np.ndarray, n: int, p: np.ndarray) -> np.ndarray:
    q, qd, qdd, r = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:]
    return functions.mass(q, p) @ qdd - functions.forcing(q, qd, r, p).ravel()


def central_differences(functions: Compiled, direction: np.ndarray, n: int,
                        p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``DkR`` along ``d`` (shape (N,)) for k = 1, 2, 3 by central differences of the compiled
    ``R``, fourth-order stencils at a step of ``_FD_STEP`` over its largest entry."""
    h = _FD_STEP / float(np.max(np.abs(direction)))
    at = {k: _residual_at(functions, k * h * direction, n, p) for k in range(-3, 4)}
    first = (-at[2] + 8 * at[1] - 8 * at[-1] + at[-2]) / (12 * h)
    second = (-at[2] + 16 * at[1] - 30 * at[0] + 16 * at[-1] - at[-2]) / (12 * h ** 2)
    third = (-at[3] + 8 * at[2] - 13 * at[1] + 13 * at[-1] - 8 * at[-2] + at[-3]) / (8 * h ** 3)
    return first, second, third


def _same_derivatives(kept: Derivatives, equations: Equations) -> str:
    """"" if ``kept`` along a test direction equals central differences of the compiled ``R``
    along it (at the constants of ``evaluation_point``), else which differs and by how much."""
    at = evaluation_point(equations)
    n = len(equations.q)
    direction = np.concatenate([at["q"], at["qd"], at["qd"][::-1], at["r"]])
    first, *want = central_differences(compiled(equations), direction, n, at["p"])
    for name, function, plain in (("second", kept.second, want[0]),
                                  ("third", kept.third, want[1])):
        got = function(direction[None], at["p"])[0]
        gap = float(np.max(np.abs(got - plain))) / max(float(np.max(np.abs(first))), 1e-300)
        if not gap <= DERIVATIVE_FD_RTOL:
            return f"its {name} derivative is {gap:.1e} from the compiled equations' differences"
    return ""


#: Each derivation's directional derivatives, checked on first reuse by central differences.
_DERIVATIVES: CheckedCache[Derivatives] = CheckedCache("perturbation", _derivatives,
                                                       _same_derivatives)


def derivatives(equations: Equations) -> Derivatives:
    """The second and third directional derivatives at rest of ``equations``, once per
    derivation (checked on first reuse: ``cache.CheckedCache``)."""
    return _DERIVATIVES.get(equations, equations, owner=equations.model)


@dataclasses.dataclass(frozen=True)
class Perturbation:
    """The second- and third-order responses to one road and the geometric floor they give.

    Parameters
    ----------
    t : ndarray, shape (nt,)
        The linear response's grid [s] (read-only, as the arrays below).
    second, third : ndarray, shape (nt, n)
        ``q2`` and ``q3`` [m, rad].
    departure : float
        ``max_j max_t |q2_j + q3_j| / max_t |q1_j + q2_j + q3_j|`` [-]: the exact motion's
        distance from the linear one to leading order, normalised as ``compare_responses``
        normalises the linear response against the exact motion (``q1 + q2 + q3`` standing
        for it).
    error_estimate : float
        The hold error of the forcings, normalised alike [-] (see the module).
    remainder : float
        The allowance for the higher orders [-]: ``REMAINDER_COEFFICIENT`` times the peak pitch
        times ``departure``.
    """

    t: np.ndarray
    second: np.ndarray
    third: np.ndarray
    departure: float
    error_estimate: float
    remainder: float

    @property
    def difference(self) -> np.ndarray:
        """``q2 + q3`` [m, rad], shape (nt, n): the exact motion less the linear one."""
        return self.second + self.third

    @property
    def floor(self) -> float:
        """The geometric floor [-]: ``departure + error_estimate + remainder``."""
        return self.departure + self.error_estimate + self.remainder


def _linear_motion(model: Model, linear: Response, excitation: Excitation) -> np.ndarray:
    """``x1 = (q1, q1', q1'', u, u', w)`` at each sample, shape (nt, N) (the loads' histories
    in the description's order, as ``integrate`` gives them to the exact equations)."""
    nt = len(linear.t)
    w = (np.asarray(excitation(linear.t).w, dtype=float).reshape(nt, len(model.loads))
         if model.loads else np.zeros((nt, 0)))
    return np.hstack([linear.q, linear.qd, linear.qdd, linear.u, linear.ud, w])


class _Forced:
    """``M q'' + K q' + S q = f`` from rest with ``f`` held first-order between samples."""

    def __init__(self, matrices: Matrices) -> None:
        n = len(matrices.coordinates)
        self.n, self.matrices = n, matrices
        self.system = StateSpace(state_space(matrices).A,
                                 np.vstack([np.zeros((n, n)), np.linalg.inv(matrices.M)]))

    def motion(self, forcing: np.ndarray, dt: float, n_inputs: int) -> np.ndarray:
        """``x = (q, q', q'', 0)`` at each sample ``dt`` [s] apart, shape (nt, N)."""
        step = output_step(self.system, dt, 1)
        state = step.states(np.zeros(2 * self.n), step.drive(forcing))
        q, qd, m = state[:, :self.n], state[:, self.n:], self.matrices
        qdd = np.linalg.solve(m.M, (forcing - qd @ m.K.T - q @ m.S.T).T).T
        return np.hstack([q, qd, qdd, np.zeros((len(q), n_inputs))])


def _orders(forced: _Forced, found: Derivatives, x1: np.ndarray, p: np.ndarray,
            dt: float) -> tuple[np.ndarray, np.ndarray]:
    """``q2`` and ``q3`` along the linear motion ``x1`` sampled ``dt`` [s] apart."""
    n_inputs, n = found.size - 3 * forced.n, forced.n
    x2 = forced.motion(-0.5 * found.second(x1, p), dt, n_inputs)
    mixed = (found.second(x1 + x2, p) - found.second(x1 - x2, p)) / 4  # D2R[x1, x2]
    x3 = forced.motion(-mixed - found.third(x1, p) / 6, dt, n_inputs)
    return x2[:, :n], x3[:, :n]


def _normalised(gap: np.ndarray, motion: np.ndarray) -> float:
    """``max_j max_t |gap_j| / max_t |motion_j|`` [-] (a coordinate at rest counts 0)."""
    peak, size = np.max(np.abs(motion), axis=0), np.max(np.abs(gap), axis=0)
    return float(np.max(np.divide(size, peak, out=np.zeros_like(size), where=peak > 0),
                        initial=0.0))


def perturbation(model: Model, matrices: Matrices, excitation: Excitation,
                 linear: Response, *, gravity: float = STANDARD_GRAVITY) -> Perturbation:
    """``q2`` and ``q3`` of ``model`` driven by ``excitation``, and the floor they give.

    Parameters
    ----------
    model : Model
        A vehicle on the pitch axes (where the exact equations' linearisation is ``matrices``).
    matrices : Matrices
        The deformation method's, at ``model``'s values.
    excitation : Excitation
    linear : Response
        The exact linear response to ``excitation`` from rest on a grid of fixed step
        (``analysis.linear.exact_response``), as accurate as the floor needs (a percent of it).
    gravity : float
        [m/s^2]; the free lengths hold the described pose against it.
    """
    equations = derive(model)
    p = statics(model, equations, compiled(equations), gravity).constants
    found, forced = derivatives(equations), _Forced(matrices)
    x1 = _linear_motion(model, linear, excitation)
    dt = float(linear.t[1] - linear.t[0])
    second, third = _orders(forced, found, x1, p, dt)
    coarse = sum(_orders(forced, found, x1[::2], p, 2 * dt))
    exact = linear.q + second + third
    rotations = [j for j, c in enumerate(model.coordinates) if c.unit == "rad"]
    pitch = float(np.max(np.abs(linear.q[:, rotations]), initial=0.0))
    departure = _normalised(second + third, exact)
    return Perturbation(frozen(linear.t), frozen(second), frozen(third), departure,
                        _normalised((second + third)[::2] - coarse, exact),
                        REMAINDER_COEFFICIENT * pitch * departure)
