"""Which time integrator an engine really runs: its response at a large step against the
declared scheme applied by the harness to the assembler's linear matrices.

At the nightly steps (omega_max dt = 0.07) Exudyn's generalized-alpha and its trapezoidal rule
are both second order and their errors differ by about 1 % (``faults.BLIND_SPOTS`` had the
numbers): no bound on the error against the exact response can tell them apart. They differ in
kind at a large step: generalized-alpha damps high frequencies (spectral radius -> rho_inf as
omega h -> inf), the trapezoidal rule does not. So the check runs the engine once at
``SCHEME_STEP`` (omega_max h = 1.46 on the half car) over a small cleat (``SCHEME_INPUT``), and
runs the declared scheme itself, a plain implementation on M q'' + K q' + S q = G u' + H u with
the same road samples, at the same step. A linear engine running the declared scheme agrees
with it to round-off plus its geometric nonlinearity (the engine rotates, the matrices do not);
another scheme differs by its discretisation difference, which at this step is of the order of
the response itself.

The scheme is generalized-alpha in the form of Arnold and Bruels (the equation of motion holds
at t_{n+1}; an algorithmic acceleration ``a`` carries the alpha weights), of which Newmark is
the case alpha_m = alpha_f = 0. The roads enter as Exudyn's road nodes do: with index-3
constraints the road node's position is prescribed and its velocity follows from the scheme's
own update.
"""

from __future__ import annotations

import dataclasses
import enum
import math

import numpy as np

from harness.analysis.response import Response
from harness.check.compare import Verdict, compare_responses
from harness.check.error_model import SAFETY_FACTOR, input_scale
from harness.check.tolerances import (
    SCHEME_ABSOLUTE_FLOOR,
    SCHEME_GEOMETRIC_COEFFICIENT,
    Tolerance,
)
from harness.equations.matrices import Matrices
from harness.inputs.profiles import Cleat, Profile
from harness.inputs.road import excitation as road_excitation
from harness.model.description import Model

__all__ = ["SCHEME_INPUT", "SCHEME_SPEED", "SCHEME_STEP", "SCHEME_T_END", "Scheme",
           "SchemeCheck", "check_scheme", "declared_scheme", "scheme_response",
           "scheme_tolerance", "spectral_radius"]

#: The large step of the check [s]: omega_max h = 1.46 on the half car (wheel hop 11.7 Hz),
#: where generalized-alpha (rho_inf 0.9) has spectral radius 0.99979 and the trapezoidal rule 1;
#: the responses differ there by 4.6e-3 of their peak (the schemes' weights and the road nodes'
#: velocities differ), the engine and its own scheme by 1e-10.
SCHEME_STEP = 0.02
#: Duration [s]: the cleat passes both wheels by 0.4 s; 30 steps, a few ms per run.
SCHEME_T_END = 0.6
#: The road: a 0.1 mm cleat, 0.4 m long with 0.2 m edges, 1 m ahead of the front wheel: small,
#: so that the engine's geometric nonlinearity (G theta^2) stays far below the schemes' gap.
SCHEME_INPUT = Cleat(1e-4, 0.4, 0.2, 1.0)
#: Forward speed over the cleat [m/s].
SCHEME_SPEED = 10.0


@dataclasses.dataclass(frozen=True)
class Scheme:
    """Generalized-alpha (Arnold-Bruels form) parameters; Newmark has alpha_m = alpha_f = 0.

    Parameters
    ----------
    name : str
    alpha_m, alpha_f, gamma, beta : float
        The scheme's weights [-].
    """

    name: str
    alpha_m: float
    alpha_f: float
    gamma: float
    beta: float

    @classmethod
    def generalized_alpha(cls, rho_inf: float) -> Scheme:
        """Chung-Hulbert's optimal weights for the spectral radius ``rho_inf`` at omega h ->
        inf [-]."""
        am, af = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0), rho_inf / (rho_inf + 1.0)
        gamma = 0.5 + af - am
        return cls(f"generalized-alpha rho_inf {rho_inf:g}", am, af, gamma,
                   0.25 * (gamma + 0.5) ** 2)

    @classmethod
    def newmark(cls, beta: float, gamma: float) -> Scheme:
        """Newmark's scheme with weights ``beta``, ``gamma`` [-]."""
        return cls(f"newmark beta {beta:g} gamma {gamma:g}", 0.0, 0.0, gamma, beta)


def declared_scheme(source: str, integrator: str) -> Scheme | None:
    """The scheme ``source`` declares for ``integrator`` (None: no scheme known here).

    Exudyn's trapezoidal-index2 (velocity-level road constraints, another solver) is not
    covered: the road rate prescribed at t_{n+1} does not reproduce it (measured difference 1.0
    of the peak). MuJoCo's and Drake's integrators (Euler, Runge-Kutta steps with the road in
    their sub-stages) are not covered either.
    """
    if source != "exudyn":
        return None
    from harness.engines.exudyn.integrate import SPECTRAL_RADIUS

    return {"generalized-alpha": Scheme.generalized_alpha(SPECTRAL_RADIUS),
            "trapezoidal": Scheme.newmark(0.25, 0.5)}.get(integrator)


def _road_rates(scheme: Scheme, u: np.ndarray, h: float) -> np.ndarray:
    """Road-node velocities [m/s] whose positions follow ``u`` under the scheme's update."""
    v, a = np.zeros_like(u), np.zeros(u.shape[1])
    b, g = scheme.beta, scheme.gamma
    for k in range(len(u) - 1):
        new = (u[k + 1] - u[k] - h * v[k] - h * h * (0.5 - b) * a) / (h * h * b)
        v[k + 1] = v[k] + h * ((1.0 - g) * a + g * new)
        a = new
    return v


def _integrate(m: Matrices, scheme: Scheme, force: np.ndarray, h: float):
    """q, q', q'' of the scheme from rest under ``force`` (nt, n) [N, N m] on the grid."""
    am, af, g, b = scheme.alpha_m, scheme.alpha_f, scheme.gamma, scheme.beta
    n, nt = m.M.shape[0], len(force)
    q, v, acc = (np.zeros((nt, n)) for _ in range(3))
    acc[0] = np.linalg.solve(m.M, force[0])
    a = acc[0].copy()
    c = (1.0 - af) / (1.0 - am)
    lhs = m.M + c * (g * h * m.K + b * h * h * m.S)
    for k in range(nt - 1):
        base = (af * acc[k] - am * a) / (1.0 - am)
        qp = q[k] + h * v[k] + h * h * ((0.5 - b) * a + b * base)
        vp = v[k] + h * ((1.0 - g) * a + g * base)
        acc[k + 1] = np.linalg.solve(lhs, force[k + 1] - m.K @ vp - m.S @ qp)
        q[k + 1] = qp + c * b * h * h * acc[k + 1]
        v[k + 1] = vp + c * g * h * acc[k + 1]
        a = base + c * acc[k + 1]
    return q, v, acc


def scheme_response(m: Matrices, scheme: Scheme, t: np.ndarray, u: np.ndarray, *,
                    integrator: str = "") -> Response:
    """The scheme's response of the linear system ``m`` to road samples on the grid ``t``.

    Parameters
    ----------
    m : Matrices
    scheme : Scheme
    t : ndarray, shape (nt,)
        The uniform grid [s], t[0] = 0, the system at rest there.
    u : ndarray, shape (nt, inputs)
        Road positions [m]; the road nodes' rates follow from the scheme (index-3).
    integrator : str
        The label of the response.
    """
    h = float(t[1] - t[0])
    rates = _road_rates(scheme, u, h)
    q, v, acc = _integrate(m, scheme, u @ m.H.T + rates @ m.G.T, h)
    return Response("scheme", m.coordinates, m.inputs, t, q=q, qd=v, qdd=acc, u=u, ud=rates,
                    integrator=integrator or scheme.name, dt=h)


def spectral_radius(scheme: Scheme, omega_h: float) -> float:
    """The scheme's spectral radius on the undamped oscillator at ``omega h`` [rad] [-].

    The amplification matrix of one step on the state (q, q', a), in units of the step
    (h = 1, omega = omega h); q'' = -omega^2 q follows from the equation at each step.
    """
    columns = [_one_step(scheme, omega_h ** 2, *state) for state in np.eye(3)]
    return float(max(abs(np.linalg.eigvals(np.array(columns).T))))


def _one_step(scheme: Scheme, w2: float, q0: float, v0: float, a0: float) -> np.ndarray:
    am, af, g, b = scheme.alpha_m, scheme.alpha_f, scheme.gamma, scheme.beta
    c = (1.0 - af) / (1.0 - am)
    base = (af * -w2 * q0 - am * a0) / (1.0 - am)
    qp = q0 + v0 + (0.5 - b) * a0 + b * base
    vp = v0 + (1.0 - g) * a0 + g * base
    acc = -w2 * qp / (1.0 + c * b * w2)
    return np.array([qp + c * b * acc, vp + c * g * acc, base + c * acc])


def scheme_tolerance(source: str, integrator: str, pitch: float, height: float) -> Tolerance:
    """The bound on the engine's peak-normalised difference from its declared scheme.

    ``SAFETY_FACTOR`` x (geometric floor ``G theta^2`` + absolute floor / height), both
    constants measured where each dominates (``harness.check.tolerances``).

    Parameters
    ----------
    source, integrator : str
    pitch : float
        Peak rotation of the scheme's response [rad].
    height : float
        The road's peak height [m].
    """
    g, f = SCHEME_GEOMETRIC_COEFFICIENT.value, SCHEME_ABSOLUTE_FLOOR.value
    return Tolerance(
        f"SCHEME_{source.upper()}_{integrator.upper().replace('-', '_')}",
        SAFETY_FACTOR * (g * pitch ** 2 + f / height),
        f"{SAFETY_FACTOR:g} x (geometry {g:.3g} theta^2 at theta = {pitch:.2e} rad, plus "
        f"absolute floor {f:.1e} m / height {height:.1e} m)", integrator, SCHEME_STEP)


@dataclasses.dataclass(frozen=True)
class SchemeCheck:
    """One engine's response at the large step against its declared scheme.

    Parameters
    ----------
    source, integrator : str
    scheme : str
        The declared scheme's name.
    omega_h : float
        omega_max h of the check [rad].
    radius : float
        The declared scheme's spectral radius there [-].
    pitch : float
        Peak rotation of the scheme's response [rad].
    height : float
        The road's peak height [m].
    difference : float
        Worst peak-normalised difference of q from the scheme's response [-].
    tolerance : Tolerance
    verdict : Verdict
    """

    source: str
    integrator: str
    scheme: str
    omega_h: float
    radius: float
    pitch: float
    height: float
    difference: float
    tolerance: Tolerance
    verdict: Verdict

    def to_json(self) -> dict:
        out = dataclasses.asdict(self)
        out.update(tolerance=self.tolerance.to_json(), verdict=self.verdict.value)
        return out


def check_scheme(engine, model: Model, reference: Matrices, *, omega_max: float,
                 integrator=None, profile: Profile = SCHEME_INPUT) -> SchemeCheck:
    """Run ``engine`` once at ``SCHEME_STEP`` and hold it to its declared scheme.

    Parameters
    ----------
    engine : Engine
    model : Model
    reference : Matrices
        The assembler's linear matrices of ``model`` (never the engine's).
    omega_max : float
        Highest natural frequency of ``reference`` [rad/s] (for the report).
    integrator : enum member or str, optional
        The engine's default if None.
    profile : Profile
        The road (the check's cleat unless measuring the floors at other heights).

    Raises
    ------
    ValueError
        If no scheme is known for the engine and integrator.
    """
    used = engine.default_integrator if integrator is None else integrator
    name = used.value if isinstance(used, enum.Enum) else str(used)
    scheme = declared_scheme(engine.name, name)
    if scheme is None:
        raise ValueError(f"no declared scheme known for {engine.name} {name}")
    road = road_excitation(profile, model, SCHEME_SPEED)
    response = engine.simulate(model, road, t_end=SCHEME_T_END, dt=SCHEME_STEP,
                               integrator=used)
    sample = road(response.t)
    want = scheme_response(reference, scheme, response.t, sample.u, integrator=name)
    pitch = input_scale(model, road, want, profile.smoothness).pitch
    height = float(np.abs(sample.u).max())
    tol = scheme_tolerance(engine.name, name, pitch, height)
    result = compare_responses("scheme", response, want, tol)
    omega_h = omega_max * SCHEME_STEP
    difference = result.worst if result.metrics else math.nan
    return SchemeCheck(engine.name, name, scheme.name, omega_h,
                       spectral_radius(scheme, omega_h), pitch, height, difference, tol,
                       result.verdict)
