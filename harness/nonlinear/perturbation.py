"""The exact motion's departure from the linear one, by perturbation to fourth order.

Write the exact equations (``equations``) as ``R(x) = M(q) q'' - F(q, q', r) = 0`` with
``x = (q, q', q'', r)`` and ``r = (u, u', w)``. At the reference pose ``R(0) = 0`` (the free
lengths of ``statics``), and on the pitch axes its Jacobian there is the deformation method's
``M q'' + K q' + S q - G u' - H u - F w`` exactly (``linearise``). A road ``e r1`` drives
``q = e q1 + e^2 q2 + e^3 q3 + e^4 q4 + O(e^5)``: ``q1`` is the linear response, and each
further order the response of the same linear system, from rest, to a forcing made of the
lower ones (the coefficient of ``e^k`` in ``R``'s Taylor series along ``sum e^j x_j``),

    M q2'' + K q2' + S q2 = -1/2 D2R[x1, x1],
    M q3'' + K q3' + S q3 = -D2R[x1, x2] - 1/6 D3R[x1, x1, x1],
    M q4'' + K q4' + S q4 = -D2R[x1, x3] - 1/2 D2R[x2, x2] - 1/2 D3R[x1, x1, x2]
                            - 1/24 D4R[x1, x1, x1, x1],

with ``x_k = (q_k, q_k', q_k'', r_k)``, ``r_k = 0`` beyond the first and ``DkR`` the k-th
derivative of ``R`` at rest. On the pitch axes ``D2R`` vanishes: a point moves horizontally
by ``a (1 - cos theta)``, second order, which enters an element's length only at fourth
order, and every vertical force's arm shrinks as ``cos theta``, so the ``theta^2`` term of a
pitch equation is ``-theta^2 / 2`` times that equation's residual at rest, which the statics'
free lengths make zero (with every free length 1 mm off, ``q2`` is 5e-8 of the peak instead
of 4e-18: ``tests/nonlinear/test_perturbation.py``). So ``q2 = 0`` there: the leading
departure is ``q3``, cubic in the road, its peak-normalised size the ``theta^2`` that the
fitted floor ``G theta^2`` described, and ``q4`` its first correction, of relative order
``theta`` (1.6 % of ``q3`` on the half car's bump-10, 11 % on the tractor's: the series is
carried to the fourth order because the third alone left the tractor's pothole 3 % below the
exact departure). The orders beyond are allowed for by ``REMAINDER_FACTOR`` times ``q4``.

``DkR`` along a direction is ``d^k/de^k R(e d)`` at ``e = 0``, ``k!`` times the Taylor
coefficient of ``R(e d)`` (``taylor``), derived once per derivation in symbols (kept like the
other caches, ``cache.CheckedCache``, checked on first reuse against central differences of
the compiled equations) and evaluated along the motion at every sample of its grid; a mixed
derivative by polarisation (``D2R[a, b] = (D2R[a+b] - D2R[a-b]) / 4``, ``D3R[a, a, b] =
(D3R[a+b] - D3R[a-b] - 2 D3R[b]) / 6``). Each forcing is held first-order between those
samples; the hold errs by O(dt^2) on a smooth road and by up to one step's share of a jump
where the road's rate jumps (a C0 road), so its error is estimated by doing it all again on
every other sample: ``|q(dt) - q(2 dt)|`` bounds the error of ``q(dt)`` for any order of at
least one (Richardson with p = 1).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from math import factorial

import numpy as np
import sympy

from harness.analysis.linear import StateSpace, state_space
from harness.analysis.response import Response
from harness.analysis.transition import output_step
from harness.arrays import frozen
from harness.equations.matrices import Matrices
from harness.errors import BadInput
from harness.inputs.excitation import Excitation
from harness.model.description import Model
from harness.nonlinear.cache import CheckedCache
from harness.nonlinear.compiled import Compiled, _plain, compiled, evaluation_point
from harness.nonlinear.equations import Equations, derive
from harness.nonlinear.integrate import STANDARD_GRAVITY
from harness.nonlinear.statics import statics
from harness.nonlinear.taylor import coefficients

__all__ = ["DERIVATIVE_FD_RTOL", "REMAINDER_FACTOR", "Derivatives", "Perturbation",
           "derivatives", "perturbation"]

#: How far the compiled directional derivatives may be from central differences of the
#: compiled ``R`` along the same direction, relative to the first derivative along it (the
#: linear force the direction makes, against which the perturbation's forces count; the second
#: derivative vanishes on the pitch axes, so its own size is no scale) [-]. The fourth-order
#: stencils at a step of ``_FD_STEP`` agree with them to 6e-12 .. 7e-10 (the half car with
#: and without driver, the quarter car), 1.1e-9 (three_axle) and 2.3e-8 (the tractor's fourth;
#: truncation ``h^4`` above the step, round-off ``eps / h^k`` below it); 1e-7 is four times
#: the worst, while a derivative of other equations, or one term of it dropped, is off by more
#: (at the test state the half car's second, third and fourth derivatives are 1.2e-5, 2.9e-4
#: and 1.6e-4 of the first, the tractor's 8.7e-5, 3e-3 and 2.1e-4).
DERIVATIVE_FD_RTOL = 1e-7
#: The differences' step, relative to the direction's largest entry [-] (see above).
_FD_STEP = 3e-2
#: The allowance for the orders beyond the fourth, per unit of ``q4`` (both peak-normalised
#: over the whole history) [-]: the last term computed bounds the rest. Measured over the zoo
#: (``python -m harness.check.geometry VEHICLE``; the README's table): what the exact motion's
#: departure leaves beyond ``q2 + q3 + q4`` is 0.02 .. 0.25 of ``q4`` on the bumps and the
#: pothole at twice their amplitude (where the linear response's own hold error no longer
#: poses as a remainder), at most 0.86 of it on the random roads (iso-b-20 on the half car:
#: 3.7e-8 of the peak, at the references' own errors); so 1.
REMAINDER_FACTOR = 1.0


@dataclasses.dataclass(frozen=True)
class Derivatives:
    """``DkR[d, ..., d]`` at rest for k = 2, 3, 4, compiled.

    Parameters
    ----------
    size : int
        ``N = 3 n + nr``: the entries of a direction ``d = (q, q', q'', u, u', w)``.
    second, third, fourth : callable
        ``(d, p) -> ndarray (nt, n)`` for ``d`` of shape (nt, N) [SI of ``x``] and ``p`` the
        constants (``Statics.constants``) [SI]: ``DkR[d, ..., d]``, generalised forces
        [N, N m].
    """

    size: int
    second: Callable[[np.ndarray, np.ndarray], np.ndarray]
    third: Callable[[np.ndarray, np.ndarray], np.ndarray]
    fourth: Callable[[np.ndarray, np.ndarray], np.ndarray]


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
    series = coefficients(list(residual), dict(zip(x, d, strict=True)), 4)
    args, n = [d, equations.constants], len(equations.q)
    return Derivatives(len(x), *(_vectorised(args, [factorial(k) * t[k] for t in series], n)
                                 for k in (2, 3, 4)))


def _residual_at(functions: Compiled, x: np.ndarray, n: int, p: np.ndarray) -> np.ndarray:
    q, qd, qdd, r = x[:n], x[n:2 * n], x[2 * n:3 * n], x[3 * n:]
    return functions.mass(q, p) @ qdd - functions.forcing(q, qd, r, p).ravel()


def central_differences(functions: Compiled, direction: np.ndarray, n: int,
                        p: np.ndarray) -> tuple[np.ndarray, ...]:
    """``DkR`` along ``d`` (shape (N,)) for k = 1 .. 4 by central differences of the compiled
    ``R``, fourth-order stencils at a step of ``_FD_STEP`` over its largest entry."""
    h = _FD_STEP / float(np.max(np.abs(direction)))
    at = {k: _residual_at(functions, k * h * direction, n, p) for k in range(-3, 4)}
    first = (-at[2] + 8 * at[1] - 8 * at[-1] + at[-2]) / (12 * h)
    second = (-at[2] + 16 * at[1] - 30 * at[0] + 16 * at[-1] - at[-2]) / (12 * h ** 2)
    third = (-at[3] + 8 * at[2] - 13 * at[1] + 13 * at[-1] - 8 * at[-2] + at[-3]) / (8 * h ** 3)
    fourth = (-(at[3] + at[-3]) + 12 * (at[2] + at[-2]) - 39 * (at[1] + at[-1])
              + 56 * at[0]) / (6 * h ** 4)
    return first, second, third, fourth


def _same_derivatives(kept: Derivatives, equations: Equations) -> str:
    """"" if ``kept`` along a test direction equals central differences of the compiled ``R``
    along it (at the constants of ``evaluation_point``), else which differs and by how much."""
    at = evaluation_point(equations)
    n = len(equations.q)
    direction = np.concatenate([at["q"], at["qd"], at["qd"][::-1], at["r"]])
    first, *want = central_differences(compiled(equations), direction, n, at["p"])
    for name, function, plain in zip(("second", "third", "fourth"),
                                     (kept.second, kept.third, kept.fourth), want, strict=True):
        got = function(direction[None], at["p"])[0]
        gap = float(np.max(np.abs(got - plain))) / max(float(np.max(np.abs(first))), 1e-300)
        if not gap <= DERIVATIVE_FD_RTOL:
            return f"its {name} derivative is {gap:.1e} from the compiled equations' differences"
    return ""


#: Each derivation's directional derivatives, checked on first reuse by central differences.
_DERIVATIVES: CheckedCache[Derivatives] = CheckedCache("perturbation", _derivatives,
                                                       _same_derivatives)


def derivatives(equations: Equations) -> Derivatives:
    """The second to fourth directional derivatives at rest of ``equations``, once per
    derivation (checked on first reuse: ``cache.CheckedCache``)."""
    return _DERIVATIVES.get(equations, equations, owner=equations.model)


@dataclasses.dataclass(frozen=True)
class Perturbation:
    """The second- to fourth-order responses to one road and the geometric floor they give.

    Parameters
    ----------
    t : ndarray, shape (nt,)
        The linear response's grid [s] (read-only, as the arrays below).
    second, third, fourth : ndarray, shape (nt, n)
        ``q2``, ``q3`` and ``q4`` [m, rad].
    departure : float
        ``max_j max_t |q2_j + q3_j + q4_j| / max_t |q1_j + q2_j + q3_j + q4_j|`` [-]: the exact
        motion's distance from the linear one, normalised as ``compare_responses`` normalises
        the linear response against the exact motion (the sum standing for it).
    error_estimate : float
        The hold error of the forcings, normalised alike [-] (see the module).
    remainder : float
        The allowance for the higher orders [-]: ``REMAINDER_FACTOR`` times ``q4``, normalised
        alike.
    """

    t: np.ndarray
    second: np.ndarray
    third: np.ndarray
    fourth: np.ndarray
    departure: float
    error_estimate: float
    remainder: float

    @property
    def difference(self) -> np.ndarray:
        """``q2 + q3 + q4`` [m, rad], shape (nt, n): the exact motion less the linear one."""
        return self.second + self.third + self.fourth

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
            dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``q2``, ``q3`` and ``q4`` along the linear motion ``x1`` sampled ``dt`` [s] apart; the
    mixed derivatives by polarisation of ``DkR[d, ..., d]``."""
    n_inputs, n = found.size - 3 * forced.n, forced.n

    def second(a, b):  # D2R[a, b]
        return (found.second(a + b, p) - found.second(a - b, p)) / 4

    def third(a, b):  # D3R[a, a, b]
        return (found.third(a + b, p) - found.third(a - b, p) - 2 * found.third(b, p)) / 6
    x2 = forced.motion(-0.5 * found.second(x1, p), dt, n_inputs)
    x3 = forced.motion(-second(x1, x2) - found.third(x1, p) / 6, dt, n_inputs)
    x4 = forced.motion(-second(x1, x3) - found.second(x2, p) / 2 - third(x1, x2) / 2
                       - found.fourth(x1, p) / 24, dt, n_inputs)
    return x2[:, :n], x3[:, :n], x4[:, :n]


def _normalised(gap: np.ndarray, motion: np.ndarray) -> float:
    """``max_j max_t |gap_j| / max_t |motion_j|`` [-] (a coordinate at rest counts 0)."""
    peak, size = np.max(np.abs(motion), axis=0), np.max(np.abs(gap), axis=0)
    return float(np.max(np.divide(size, peak, out=np.zeros_like(size), where=peak > 0),
                        initial=0.0))


def perturbation(model: Model, matrices: Matrices, excitation: Excitation,
                 linear: Response, *, gravity: float = STANDARD_GRAVITY) -> Perturbation:
    """``q2``, ``q3`` and ``q4`` of ``model`` driven by ``excitation``, and their floor.

    Parameters
    ----------
    model : Model
        A vehicle on the pitch axes, its described pose the equilibrium (``sources.paper_exact``:
        there the exact equations' linearisation is ``matrices``).
    matrices : Matrices
        The deformation method's, at ``model``'s values.
    excitation : Excitation
    linear : Response
        The exact linear response to ``excitation`` from rest on a grid of fixed step
        (``analysis.linear.exact_response``), as accurate as the floor needs (a percent of it).
    gravity : float
        [m/s^2]; the free lengths hold the described pose against it.

    Raises
    ------
    BadInput
        One line, for a vehicle of given free lengths (it settles elsewhere).
    """
    equations = derive(model)
    held = statics(model, equations, compiled(equations), gravity)
    if np.any(held.pose):
        raise BadInput(f"perturbation: {model.name}: its free lengths are given and it settles "
                       "away from the described pose, about which the expansion is made")
    p = held.constants
    found, forced = derivatives(equations), _Forced(matrices)
    x1 = _linear_motion(model, linear, excitation)
    dt = float(linear.t[1] - linear.t[0])
    orders = _orders(forced, found, x1, p, dt)
    coarse = sum(_orders(forced, found, x1[::2], p, 2 * dt))
    difference = sum(orders)
    exact = linear.q + difference
    return Perturbation(frozen(linear.t), *(frozen(q) for q in orders),
                        _normalised(difference, exact),
                        _normalised(difference[::2] - coarse, exact),
                        REMAINDER_FACTOR * _normalised(orders[2], exact))
