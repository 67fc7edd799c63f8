"""Energy drift on a conservative variant: each engine's integrators against their error model.

With every damper off and the road still once the input has passed, the exact motion keeps
its mechanical energy ``E(q, q', u) = 1/2 q'^T M(q) q' + V_g(q) + sum 1/2 c (L(q, u) - L0)^2``
(``harness.nonlinear.energy.MechanicalEnergy``, from the nonlinear reference's own
symbolic objects). An engine's
integrator does not: the check runs each engine and each integrator of the error model at the
nightly's step (``substeps.steps_of`` of the described vehicle) over a bump followed by still
road (``ENERGY_SCENARIO``, ``ENERGY_T_END``), evaluates ``E`` on its sampled states, and
reports the drift

    max over t >= t0 of |E(t) - E(t0)| / (E(t0) - E_rest),

``t0`` the time the last wheel leaves the bump, ``E_rest`` the energy at rest in the
reference pose (the static equilibrium: the minimum of the potential). The denominator is the
motion's own energy, so the drift is relative to what there is to lose.

The bound (``drift_bound``), derived from the error model rather than fitted here:

1. After ``t0`` the motion is free: from the engine's own state at ``t0`` the exact motion
   keeps ``E(t0)``, so the drift is the energy error of the engine's integration of a free,
   smooth motion (the bump's errors are behind it, in ``E(t0)``, and cancel). The error model
   (``error_model.ORDERS``) bounds a peak-normalised state error by
   ``eps = c (omega_max h)^p``; on a free motion its smooth class holds (``FREE_MOTION``: each
   scheme's own order). The rates are taken to err by the same fraction of their peaks as the
   coordinates (a mode's amplitude and phase errors are the same in q and q'; the model bounds
   q only).
2. A one-step method's global error on an oscillation grows linearly with the time it rings
   (the phase and the amplitude error of every period add up): ``kappa omega t`` of the
   amplitude, for a ``kappa`` per radian. The model was fitted on the damped vehicles, where
   the highest mode, whose step error dominates, decays as ``exp(-zeta omega t)``: its error
   ``kappa omega t exp(-zeta omega t)`` peaks at ``kappa / (e zeta)``, the error of
   ``1 / (e zeta omega)`` of undamped ringing, and never more than the scenarios'
   ``FIT_HORIZON``: ``fitted_ringing``. Over the conservative
   variant's ``t_end - t0`` the state error is ``eps_T = eps max(1, (t_end - t0) /
   fitted_ringing)``. The premise is measured, not assumed: ``Drift.free_error`` is the
   engine's distance from the exact motion restarted from its own state at ``t0``, printed
   beside ``eps_T`` (its ratio is in the README).
3. Near rest ``E - E_rest = 1/2 x^T W x`` with ``x = (q, q')`` and ``W = diag(S, M)`` the
   stiffness and mass matrices of the linear equations. An error ``delta`` with
   ``|delta_i| <= eps_T P_i`` (``P_i`` the reference's peak of ``|x_i|`` after ``t0``)
   changes it by at most ``|x^T W delta| + 1/2 delta^T W delta``
   ``<= (2 eps_T a + eps_T^2 a^2) (E(t0) - E_rest)`` (Cauchy-Schwarz), with
   ``a = sqrt(P^T |W| P / (2 (E(t0) - E_rest)))``, computed from the reference's own motion.
   The bound is ``SAFETY_FACTOR`` (the error model's own factor) times that.

The state error bounds the energy error whatever its kind, phase included, to which the
energy is blind: for a scheme whose error is mostly phase (the trapezoidal rule, which keeps
the energy of a linear undamped system exactly) the bound lies far above the drift. A scheme
that dissipates or amplifies at a rate (RK4 and RK3 lose ``(omega h)^6 / 72`` and
``(omega h)^4 / 12`` of a mode's energy per step, RK2 gains ``(omega h)^4 / 4``,
generalized-alpha with rho_inf < 1 loses) drifts linearly in time, as step 2 says. Not judged
(``Drift.reason``): a bound at or above 1, which no loss of energy can exceed (MuJoCo's
first-order schemes at 1 ms: ``eps_T`` is above 1); and explicit Euler (``NOT_JUDGED``),
which multiplies an undamped mode's energy by ``1 + (omega h)^2`` per step, exponential
growth that no linear growth describes. The reference's own drift (``METHODS``) is reported
beside the engines' and must lie ``ERROR_BAR_MARGIN`` below the tightest bound.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence

import numpy as np

from harness.analysis.linear import modes
from harness.analysis.response import Response
from harness.check.compare import Verdict
from harness.check.error_model import ORDERS, SAFETY_FACTOR
from harness.check.large_roads import ERROR_BAR_MARGIN
from harness.check.substeps import Steps, simulate, steps_of
from harness.equations.deformation import assemble
from harness.errors import BadInput
from harness.inputs.profiles import Smoothness
from harness.inputs.scenarios import Scenario, get_scenario
from harness.model.description import Model
from harness.nonlinear.energy import MechanicalEnergy
from harness.nonlinear.integrate import METHODS, trajectory
from harness.nonlinear.kinks import kink_times

__all__ = ["ENERGY_SCENARIO", "ENERGY_T_END", "FIT_HORIZON", "NOT_JUDGED",
           "Drift", "EnergyCheck", "check_energy", "conservative",
           "drift", "drift_bound", "fitted_ringing"]

#: The road: the shipped ``bump-10`` (a 50 mm half-sine bump 1 m long at 10 m/s, flat before
#: and after), the input of the issue's "a bump that ends".
ENERGY_SCENARIO = "bump-10"
#: Duration [s]: the issue's 10 s.
ENERGY_T_END = 10.0
#: The horizon the error model's constants were fitted over [s]: the shipped scenarios'
#: duration (``error_model.ORDERS``: every scenario at dt = 1e-3 s, all 3 s long).
FIT_HORIZON = get_scenario(ENERGY_SCENARIO).duration
#: The smoothness class whose error model holds after the input: the road is still, every
#: derivative of u is zero, and the motion is free and smooth, so each scheme shows its own
#: order (RK4 4, not the 1.5 of the bump's kinks, which are behind it and in ``E(t0)``).
FREE_MOTION = Smoothness.C2
#: Integrators of the error model the check does not judge, and why.
NOT_JUDGED = {
    ("drake", "explicit-euler"): "explicit Euler multiplies an undamped mode's energy by "
    "1 + (omega h)^2 per step: "
    "exponential growth, which the error model's linear growth does not describe; its fit "
    "held only because the dampers stabilised it",
}


def conservative(model: Model) -> Model:
    """``model`` with every damper's coefficient zero: its parameters set to 0.

    The parameters are those of every element's damping expression (their role in the
    description is ``damping``); nothing else of the description changes, so the nonlinear
    reference's derivation is shared.

    Raises
    ------
    BadInput
        One line, when a damping cannot be zeroed through its parameters (a parameter it
        shares with another role, a constant term) or a damping term of the assembled K stays.
    """
    names = set()
    for element in model.elements:
        if element.damping is not None:
            names |= {str(s) for s in model.expression(element.damping).free_symbols}
    for field in model.expression_fields():
        shared = sorted(names & set(model.parsed(field.text, field.key).names))
        if field.role != "damping" and shared:
            raise BadInput(f"{model.name}: cannot be made conservative: {shared[0]} is a "
                           f"damping and also in {field.key}")
    variant = model.with_values(dict.fromkeys(sorted(names), 0.0))
    for element in variant.elements:
        if element.damping is not None and float(variant.evaluate(element.damping,
                                                                  variant.values)) != 0.0:
            raise BadInput(f"{model.name}: cannot be made conservative: the damping of "
                           f"{element.name} ({element.damping}) is not zero with its "
                           "parameters zero")
    if np.any(assemble(variant).K != 0.0):  # a sum of zero coefficients: exactly zero
        raise BadInput(f"{model.name}: cannot be made conservative: K of the variant is not "
                       "zero")
    return variant


def _first(t: np.ndarray, t0: float) -> int:
    """The first sample at or after ``t0`` [s] (``t0`` on the grid up to round-off)."""
    return int(np.searchsorted(t, t0 - 1e-9 * max(abs(t0), 1.0)))


def drift(energy: np.ndarray, t: np.ndarray, t0: float, rest: float) -> float:
    """``max over t >= t0 of |E(t) - E(t0)| / (E(t0) - rest)`` [-].

    Parameters
    ----------
    energy : ndarray, shape (nt,)
        [J] on the grid ``t`` [s].
    t0 : float
        The input's end [s] (the first sample at or after it is ``E(t0)``).
    rest : float
        The energy at rest on the still road [J].
    """
    after = energy[_first(t, t0):]
    if not np.all(np.isfinite(after)):
        return math.inf
    return float(np.max(np.abs(after - after[0])) / (after[0] - rest))


def drift_bound(epsilon: float, amplification: float, horizon: float, seen: float) -> float:
    """``SAFETY_FACTOR (2 e a + e^2 a^2)`` with ``e = epsilon max(1, horizon / seen)``.

    Parameters
    ----------
    epsilon : float
        The error model's peak-normalised state error [-], as fitted.
    amplification : float
        ``a`` of the module docstring [-].
    horizon : float
        How long the free motion is judged, ``t_end - t0`` [s].
    seen : float
        How long the fit saw the highest mode move (``fitted_ringing``) [s].
    """
    e = epsilon * max(1.0, horizon / seen) * amplification
    return SAFETY_FACTOR * (2.0 * e + e * e)


def fitted_ringing(model: Model) -> float:
    """How long an undamped ringing of the highest mode of ``model`` makes the error the fit
    saw [s]: ``min(FIT_HORIZON, 1 / (e zeta omega))`` (step 2 of the module docstring) of the
    described (damped) vehicle's mode of the highest natural frequency, ``zeta omega`` its
    decay rate (from the deformation method)."""
    top = max(modes(assemble(model)).modes, key=lambda m: m.frequency_hz)
    decay = -float(np.real(top.eigenvalue))
    return min(FIT_HORIZON, 1.0 / (math.e * decay)) if decay > 0 else FIT_HORIZON


@dataclasses.dataclass(frozen=True)
class Drift:
    """One engine and integrator's energy drift and its bound.

    Parameters
    ----------
    source, integrator : str
    dt : float
        The step it took [s].
    drift : float
        Relative to the motion's energy [-] (``drift``).
    bound : float
        ``drift_bound`` [-] (nan for ``NOT_JUDGED``).
    free_error : float
        Its largest peak-normalised q error after ``t0`` against the exact motion from its
        own state at ``t0`` [-] (nan: not judged): step 1's premise, measured.
    free_bound : float
        What the error model allows that error, ``SAFETY_FACTOR eps_T`` [-].
    reason : str
        Why it is not judged ("" if it is).
    """

    source: str
    integrator: str
    dt: float
    drift: float
    bound: float
    free_error: float
    free_bound: float
    reason: str = ""

    @property
    def ratio(self) -> float:
        """bound / drift [-]."""
        return self.bound / self.drift if self.drift > 0 else math.inf

    @property
    def verdict(self) -> Verdict | None:
        """PASS, FAIL, ERROR (non-finite), or None when not judged."""
        if self.reason:
            return None
        if not math.isfinite(self.drift):
            return Verdict.ERROR
        return Verdict.PASS if self.drift <= self.bound else Verdict.FAIL

    def to_json(self) -> dict:
        """Strict JSON: a bound or ratio that is not finite (not judged) is null."""
        verdict = self.verdict
        row = {**dataclasses.asdict(self), "ratio": self.ratio}
        return {**{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                   for k, v in row.items()},
                "verdict": "not judged" if verdict is None else verdict.value}


@dataclasses.dataclass(frozen=True)
class EnergyCheck:
    """Every engine and integrator on the conservative variant, beside the reference.

    Parameters
    ----------
    model : str
    t0, t_end : float
        The input's end and the run's end [s].
    seen : float
        ``fitted_ringing`` of the described vehicle [s].
    amplification : float
        ``a`` of the bound [-].
    reference : dict of str to float
        The reference's drift per method of ``METHODS`` [-].
    drifts : tuple of Drift
    """

    model: str
    t0: float
    t_end: float
    seen: float
    amplification: float
    reference: dict[str, float]
    drifts: tuple[Drift, ...]

    @property
    def reference_ok(self) -> bool:
        """Whether the reference drifts ``ERROR_BAR_MARGIN`` below every finite bound."""
        bounds = [d.bound for d in self.drifts if math.isfinite(d.bound)]
        worst = max(self.reference.values(), default=0.0)
        return bool(worst * ERROR_BAR_MARGIN <= min(bounds, default=math.inf))

    @property
    def verdict(self) -> Verdict:
        """ERROR if the reference is not good enough or no integrator could be judged (a
        check that judged nothing passes nothing), else the first failure, else PASS."""
        if not self.reference_ok or all(d.verdict is None for d in self.drifts):
            return Verdict.ERROR
        bad = [d.verdict for d in self.drifts if d.verdict not in (None, Verdict.PASS)]
        return bad[0] if bad else Verdict.PASS

    def to_json(self) -> dict:
        return {"model": self.model, "t0": self.t0, "t_end": self.t_end, "seen": self.seen,
                "amplification": self.amplification, "reference": self.reference,
                "reference_ok": self.reference_ok, "verdict": self.verdict.value,
                "drifts": [d.to_json() for d in self.drifts]}


def _amplification(model: Model, reference: Response, t0: float, energy: float) -> float:
    """``a = sqrt(P^T |W| P / (2 energy))`` with ``W = diag(S, M)``, the peaks ``P`` over
    ``t >= t0`` [-]. The bound's Cauchy-Schwarz step needs W semi-definite: M is, and the
    deformation method's ``S = sum c a a^T`` is, since a description's stiffnesses cannot be
    negative (``model.validation`` refuses them)."""
    m = assemble(model)
    w = np.block([[m.S, np.zeros_like(m.S)], [np.zeros_like(m.M), m.M]])
    after = slice(_first(reference.t, t0), None)
    peak = np.concatenate([np.max(np.abs(reference.q[after]), axis=0),
                           np.max(np.abs(reference.qd[after]), axis=0)])
    return math.sqrt(float(peak @ np.abs(w) @ peak) / (2.0 * energy))


@dataclasses.dataclass(frozen=True)
class _Run:
    """What every engine of one check shares: the variant, its road and its exact motion."""

    variant: Model
    scenario: Scenario
    energy: MechanicalEnergy
    t0: float
    rest: float
    seen: float
    amplification: float
    steps: Steps | None


def _free_error(run: _Run, response: Response) -> float:
    """The largest peak-normalised q error after ``t0`` of ``response`` against the exact
    motion from its own state at ``t0`` (step 1's premise, measured) [-]."""
    k = _first(response.t, run.t0)
    start = np.concatenate([response.q[k], response.qd[k]])
    if not (response.finite and np.all(np.isfinite(start))):
        return math.inf
    free = trajectory(run.variant, run.scenario.excitation(run.variant), response.t[k:],
                      constants=run.energy.constants, method=METHODS[0], initial=start,
                      pose=run.energy.statics.pose)
    peak = np.max(np.abs(free.q), axis=0)
    gap = np.max(np.abs(response.q[k:] - free.q), axis=0)
    return float(np.max(np.divide(gap, peak, out=np.zeros_like(gap), where=peak > 0)))


def _judge(engine, integrator: str, run: _Run) -> Drift:
    response = simulate(engine, run.variant, run.scenario.excitation(run.variant),
                        t_end=run.scenario.duration, dt=run.scenario.dt, steps=run.steps,
                        integrator=integrator)
    drifted = drift(run.energy.of(response), response.t, run.t0, run.rest)
    reason = NOT_JUDGED.get((engine.name, integrator), "")
    omega_max = 2 * math.pi * max(m.frequency_hz for m in modes(engine.matrices(run.variant)).modes)
    epsilon = ORDERS[engine.name, integrator][FREE_MOTION].error(omega_max, 0.0, response.dt)
    spans = max(1.0, (run.scenario.duration - run.t0) / run.seen)
    bound = drift_bound(epsilon, run.amplification, run.scenario.duration - run.t0, run.seen)
    if reason:
        bound = math.nan
    elif bound >= 1.0:
        reason = f"the bound {bound:.2g} is above the motion's energy: no loss can fail it"
    if reason:
        return Drift(engine.name, integrator, response.dt, drifted, bound, math.nan,
                     SAFETY_FACTOR * epsilon * spans, reason)
    return Drift(engine.name, integrator, response.dt, drifted, bound,
                 _free_error(run, response), SAFETY_FACTOR * epsilon * spans)


def check_energy(model: Model, engines: Iterable, *, t_end: float = ENERGY_T_END,
                 methods: Sequence[str] = METHODS, steps: Steps | None = None) -> EnergyCheck:
    """Each engine's every integrator of the error model on ``conservative(model)``.

    Parameters
    ----------
    model : Model
        The described vehicle (its dampers are switched off here).
    engines : iterable of Engine
    t_end : float
        Duration [s] (``ENERGY_T_END``; a test takes less).
    methods : sequence of str
        The reference's integrators whose drift is reported (``METHODS``; Radau takes
        about 160 s for the half car's 10 s, DOP853 6 s); the first gives the exact motion.
    steps : Steps, optional
        Each engine's k (``steps_of(model)``, the described vehicle's: the nightly's steps).
    """
    variant, engines = conservative(model), tuple(engines)
    scenario = dataclasses.replace(get_scenario(ENERGY_SCENARIO), duration=t_end)
    excitation = scenario.excitation(variant)
    kinks = kink_times(scenario, variant)
    t0 = max(kinks, default=0.0)
    if not kinks or t0 >= t_end:
        raise BadInput(f"energy: {model.name}: the road does not end before {t_end:g} s")
    t = scenario.times()
    loads = excitation(t[t >= t0]).w
    if loads is not None and np.any(loads != 0.0):
        raise BadInput(f"energy: {model.name}: a load acts after the road ends at {t0:g} s: "
                       "the motion is not conservative")
    energy = MechanicalEnergy(variant)
    references = {m: trajectory(variant, excitation, t, constants=energy.constants, method=m,
                                kinks=kinks, pose=energy.statics.pose) for m in methods}
    exact = references[methods[0]]
    rest = energy.rest(exact.u[-1])
    moving = float(energy.of(exact)[_first(t, t0)]) - rest
    run = _Run(variant, scenario, energy, t0, rest, fitted_ringing(model),
               _amplification(variant, exact, t0, moving),
               steps if steps is not None or not engines else steps_of(model))
    drifts = tuple(_judge(engine, integrator, run) for engine in engines
                   for source, integrator in ORDERS if source == engine.name)
    return EnergyCheck(model.name, t0, t_end, run.seen, run.amplification,
                       {m: drift(energy.of(r), r.t, t0, rest) for m, r in references.items()},
                       drifts)
