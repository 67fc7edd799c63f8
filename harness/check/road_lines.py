"""Each engine's ride statistics on the harness's own ISO 8608 road, against the exact lines.

The harness's random road (``harness.inputs.iso8608.IsoRandomRoad``) is a sum of cosines with
fixed amplitudes ``a_i`` and random phases ``phi_i``. Once a linear vehicle has settled, its
response is a line spectrum: output ``y`` carries at each line ``w_i = 2 pi n_i v`` the exact
complex amplitude ``Y_i = s a_i e^{j phi_i} H_sum(j w_i)`` (``harness.analysis.spectra``: the
summed transfer over the wheels' delays; ``s`` the road's scale), the line power ``|Y_i|^2 / 2``
and the RMS ``sqrt(sum |Y_i|^2 / 2)``. No confidence interval: the phases are known.

**Drive.** The road of one class at one speed, faded in over ``FADE`` seconds and scaled so that
its largest displacement over the run is ``AMPLITUDE``, the multisine's (so the engines stay
linear). Scaled to one amplitude, every class is the same input (ISO 8608 classes differ only by
``Gd(n0)``, the waviness is 2 for all): a class's run is another class's times a constant, and
so are its exact lines. The road has ``ROAD_LINES`` lines, not the scenarios' 256, so that the
window ``WINDOW`` resolves every one of them (below).

**Read-out.** The engine runs ``settle_time`` (the fade, the last wheel's delay and
``SETTLE_DECADES`` of the slowest decay, as the multisine's) and then the window. Over the
window, the lines' amplitudes are read by least squares onto the known frequencies (cosine and
sine of each line: the road's lines are not on a common period, so no DFT bin holds them).
Least squares recovers the exact lines exactly, so the read-out error is the engine's error
``e(t)`` mapped through the fit, ``E_i = P_i e`` with ``P_i`` the line's two rows of the
pseudo-inverse: ``|E_i| <= ||P_i||_2 ||e||_2 <= ||P_i||_2 sqrt(N) tol peak`` where the error
model (``harness.check.error_model``, at the engine's step, C2 input) bounds ``|e| <= tol peak``
of the output. For lines a window resolves ``||P_i||_2 sqrt(N)`` is ``sqrt(2)`` (Bessel's
inequality: the frequency check's bound); it grows as lines crowd within ``1 / window``.

**RMS.** The engine's RMS is read from its lines, ``sqrt(sum |Yhat_i|^2 / 2)``, and differs from
the exact one by at most ``sqrt(sum |E_i|^2 / 2) <= ||e||_2 / (sqrt(2) sigma_min)``, with
``sigma_min`` the smallest singular value of the window's basis: ``tol peak`` for an
orthogonal one. Each output's lines and RMS are judged against these bounds.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from harness.analysis.linear import modes
from harness.analysis.spectra import summed, transfer
from harness.check.compare import Verdict
from harness.check.error_model import InputScale, response_tolerance
from harness.check.frequency import AMPLITUDE, FADE, _columns, settle_time
from harness.check.substeps import simulate, steps_of
from harness.equations.deformation import assemble
from harness.errors import BadInput, positive_number
from harness.inputs.excitation import Excitation
from harness.inputs.iso8608 import IsoClass, IsoRandomRoad
from harness.inputs.profiles import Smoothness
from harness.inputs.road import FadeIn, excitation, wheel_lags
from harness.model.description import Model

__all__ = ["CLASSES", "ROAD_LINES", "ROAD_SEED", "SPEEDS", "WINDOW", "RideCheck", "RoadDrive",
           "check_road", "check_roads", "road_drive"]

#: Lines of the check's road [-]: log-spaced over the road band 0.01 .. 5 cycles/m, one per
#: ratio 1.10 (about 7 per octave, 3 within the body modes' half-power band). With ``WINDOW``
#: the lowest pair is 1.2 cycles of the window apart, so the window resolves every line: the
#: read-out bound ``||P_i|| sqrt(N)`` is within 1.000 .. 1.062 of the orthogonal ``sqrt(2)``
#: and the RMS bound 1.25 ``tol peak`` (measured at 15 and 30 m/s). The scenarios' 256 lines
#: would leave every line below 1.2 Hz at 15 m/s unresolved in a window under 270 s.
ROAD_LINES = 64
#: The road's seed: the scenarios' (``harness.inputs.scenarios.DEFAULT_SEED``).
ROAD_SEED = 8608
#: The read-out window, as road length [m]: 1200 m is 80 s at 15 m/s and 40 s at 30 m/s, and
#: 12 periods of the longest wavelength (100 m).
WINDOW = 1200.0
#: The speeds and classes the check covers [m/s, -]: town and motorway, smooth to poor roads.
SPEEDS = (15.0, 30.0)
CLASSES = (IsoClass.A, IsoClass.B, IsoClass.C, IsoClass.D, IsoClass.E)
#: Read-out grid [s]: the engines' judged grid. The top line at 30 m/s (150 Hz) has 6.7
#: samples per period.
GRID = 1e-3
#: The most the RMS bound may exceed an orthogonal read-out's (``tol peak``) [-]: a window that
#: does not resolve the lines (the Gram matrix near singular) is refused rather than judged
#: with a bound it cannot compute. 1200 m gives 1.25.
RESOLVED_WITHIN = 2.0
#: Rows of the basis built at once [-]: bounds its memory to 4096 x 2 lines float64.
_CHUNK = 4096


@dataclasses.dataclass(frozen=True)
class RoadDrive:
    """The check's road at one speed: its excitation and its exact lines.

    Parameters
    ----------
    road : IsoClass
        The class the road was drawn as (every class is the same input at ``AMPLITUDE``).
    speed : float
        [m/s].
    frequency_hz : ndarray, shape (lines,)
        ``n_i v`` [Hz].
    amplitude : ndarray, shape (lines,), complex
        The leading wheel's complex amplitude per line, ``s a_i e^{j phi_i}`` [m].
    scale : float
        ``s``: the road's scale from its class amplitude to ``AMPLITUDE`` peak [-].
    excitation : Excitation
    """

    road: IsoClass
    speed: float
    frequency_hz: np.ndarray
    amplitude: np.ndarray
    scale: float
    excitation: Excitation


def road_drive(model: Model, road: IsoClass, speed: float, *, t_end: float) -> RoadDrive:
    """The check's road of class ``road`` at ``speed`` [m/s], faded in over ``FADE`` and
    scaled so that its peak over ``0 .. t_end`` [s] on the grid is ``AMPLITUDE``."""
    v = positive_number("speed", speed, "m/s")
    profile = IsoRandomRoad(road, seed=ROAD_SEED, n_lines=ROAD_LINES)
    faded = FadeIn(profile, 0.0, FADE * v)
    raw = excitation(faded, model, v)
    t = np.arange(0.0, t_end + GRID / 2, GRID)
    scale = AMPLITUDE / float(np.abs(raw(t).u).max())

    def function(t):
        s = raw(t)
        return dataclasses.replace(s, u=scale * s.u, ud=scale * s.ud, udd=scale * s.udd)

    drive = Excitation(raw.inputs, function, f"{raw.description} x {scale:.3g}", raw.loads)
    lines = profile.lines
    return RoadDrive(road, v, lines.n * v, scale * lines.amplitude * np.exp(1j * lines.phase),
                     scale, drive)


def _basis(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """cos and sin of every line at ``t``, shape (nt, 2 lines): ``y = B [Re Y; -Im Y]``."""
    phase = 2 * np.pi * np.multiply.outer(t, f)
    return np.hstack([np.cos(phase), np.sin(phase)])


@dataclasses.dataclass(frozen=True)
class _Fit:
    """The window's least-squares read-out: Gram inverse and its two norms."""

    gram_inverse: np.ndarray  # (2 lines, 2 lines)
    line_norm: np.ndarray  # ||P_i||_2 sqrt(N) per line [-]
    rms_norm: float  # sqrt(N) / (sqrt(2) sigma_min) [-]
    samples: int


def _fit(t: np.ndarray, f: np.ndarray) -> _Fit:
    gram = np.zeros((2 * len(f), 2 * len(f)))
    for i in range(0, len(t), _CHUNK):
        b = _basis(t[i:i + _CHUNK], f)
        gram += b.T @ b
    eigen = np.linalg.eigvalsh(gram)
    rms_norm = math.sqrt(len(t) / 2 / eigen[0]) if eigen[0] > 0 else math.inf
    if not rms_norm <= RESOLVED_WITHIN:
        raise BadInput(f"read-out window of {t[-1] - t[0]:.3g} s: does not resolve the road's "
                       f"{len(f)} lines (RMS bound {rms_norm:.3g} > {RESOLVED_WITHIN:g} of an "
                       "orthogonal read-out's)")
    inverse = np.linalg.inv(gram)
    m = len(f)
    blocks = np.array([[[inverse[i, i], inverse[i, i + m]], [inverse[i + m, i],
                                                               inverse[i + m, i + m]]]
                       for i in range(m)])
    line = np.sqrt(np.linalg.eigvalsh(blocks)[:, -1] * len(t))
    return _Fit(inverse, line, rms_norm, len(t))


def _read(fit: _Fit, t: np.ndarray, f: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Complex line amplitudes of ``y`` (nt, k) over ``t``, shape (lines, k)."""
    rhs = np.zeros((2 * len(f), y.shape[1]))
    for i in range(0, len(t), _CHUNK):
        rhs += _basis(t[i:i + _CHUNK], f).T @ y[i:i + _CHUNK]
    c = fit.gram_inverse @ rhs
    m = len(f)
    return c[:m] - 1j * c[m:]


@dataclasses.dataclass(frozen=True)
class RideCheck:
    """One engine over the check's road at one speed, line by line and in RMS.

    Parameters
    ----------
    source, integrator : str
    road : str
        The class (all classes are this input at ``AMPLITUDE``).
    speed : float
        [m/s].
    outputs : tuple of str
    frequency_hz : ndarray, shape (lines,)
    measured, exact : ndarray, shape (lines, outputs), complex
        Each output's complex amplitude per line [its unit].
    line_bound : ndarray, shape (lines, outputs)
        The read-out's bound on ``|measured - exact|`` per line [its unit].
    rms_bound : ndarray, shape (outputs,)
        The bound on the RMS difference [its unit].
    tolerance : float
        The error model's ``tol`` at the engine's step [-].
    scale : float
        The road's scale to ``AMPLITUDE`` [-]: divide by it for the class's real amplitude.
    """

    source: str
    integrator: str
    road: str
    speed: float
    outputs: tuple[str, ...]
    frequency_hz: np.ndarray
    measured: np.ndarray
    exact: np.ndarray
    line_bound: np.ndarray
    rms_bound: np.ndarray
    tolerance: float
    scale: float

    @property
    def exact_rms(self) -> np.ndarray:
        return np.sqrt(0.5 * np.sum(np.abs(self.exact) ** 2, axis=0))

    @property
    def measured_rms(self) -> np.ndarray:
        return np.sqrt(0.5 * np.sum(np.abs(self.measured) ** 2, axis=0))

    @property
    def line_ratio(self) -> np.ndarray:
        """Each line's amplitude error over its bound, (lines, outputs)."""
        return np.abs(self.measured - self.exact) / self.line_bound

    @property
    def rms_ratio(self) -> np.ndarray:
        """Each output's RMS error over its bound, (outputs,)."""
        return np.abs(self.measured_rms - self.exact_rms) / self.rms_bound

    @property
    def verdict(self) -> Verdict:
        ok = np.all(self.line_ratio <= 1.0) and np.all(self.rms_ratio <= 1.0)
        return Verdict.PASS if ok else Verdict.FAIL

    def for_class(self, road: IsoClass) -> RideCheck:
        """The same check read as class ``road``: at ``AMPLITUDE`` every class is this input,
        so only the scale to the class's real amplitude differs (``1 / sqrt(Gd(n0))``)."""
        ratio = math.sqrt(IsoClass[self.road].gd_n0 / road.gd_n0)
        return dataclasses.replace(self, road=road.name, scale=self.scale * ratio)

    def to_json(self) -> dict:
        """Per output: exact and measured RMS (at the class's real amplitude), their error
        over its bound, and the worst line's."""
        return {"source": self.source, "integrator": self.integrator, "road": self.road,
                "speed_m_s": self.speed, "verdict": self.verdict.value,
                "tolerance": self.tolerance, "lines": len(self.frequency_hz),
                "outputs": [{"output": o, "exact_rms": float(self.exact_rms[k] / self.scale),
                             "rms": float(self.measured_rms[k] / self.scale),
                             "rms_ratio": float(self.rms_ratio[k]),
                             "worst_line_ratio": float(self.line_ratio[:, k].max())}
                            for k, o in enumerate(self.outputs)]}


def check_road(engine, model: Model, road: IsoClass, speed: float, *,
               outputs: tuple[str, ...] | None = None, integrator=None) -> RideCheck:
    """``engine`` (any ``harness.engines.Engine``) over the check's road of class ``road`` at
    ``speed`` [m/s], at its own step on the grid ``GRID``, against the exact lines of
    ``model``'s assembled matrices, on ``outputs`` (names of ``spectra.Transfer.outputs``;
    default every output)."""
    matrices = assemble(model)
    v = positive_number("speed", speed, "m/s")
    settle = settle_time(matrices, GRID, delay=float(wheel_lags(model).max()) / v)
    t_end = settle + math.ceil(WINDOW / v / GRID) * GRID
    drive = road_drive(model, road, v, t_end=t_end)
    h = transfer(model, matrices, drive.frequency_hz)
    names = tuple(outputs) if outputs else h.outputs
    unknown = [o for o in names if o not in h.outputs]
    if unknown:
        raise BadInput(f"output {unknown[0]!r}: unknown (known: {' '.join(h.outputs)})")
    chosen = [h.outputs.index(o) for o in names]
    exact = summed(h, model, v)[:, chosen] * drive.amplitude[:, None]
    response = simulate(engine, model, drive.excitation, t_end=t_end, dt=GRID,
                        steps=steps_of(model), integrator=integrator)
    window = response.t >= settle - GRID / 2
    t = response.t[window]
    fit = _fit(t, drive.frequency_hz)
    measured = _read(fit, t, drive.frequency_hz, _columns(model, response, names)[window])
    peak = _peak(t, drive.frequency_hz, exact)
    pitch = [h.outputs.index(c.name) for c in model.coordinates if c.unit == "rad"]
    theta = float(_peak(t, drive.frequency_hz, summed(h, model, v)[:, pitch]
                        * drive.amplitude[:, None]).max()) if pitch else 0.0
    sample = drive.excitation(t)
    scale = InputScale(Smoothness.C2, math.sqrt(float(np.abs(sample.udd).max())
                                                / float(np.abs(sample.u).max())), theta)
    omega_max = 2 * math.pi * max(m.frequency_hz for m in modes(matrices).modes)
    tol = response_tolerance(engine.name, response.integrator, response.dt, Smoothness.C2,
                             omega_max, omega_input=scale.frequency, pitch=scale.pitch).value
    error = tol * peak  # the error model's bound on |e(t)| per output
    return RideCheck(engine.name, response.integrator, road.name, v, names,
                     drive.frequency_hz, measured, exact,
                     fit.line_norm[:, None] * error[None, :], fit.rms_norm * error, tol,
                     drive.scale)


def check_roads(model: Model, sources: tuple[str, ...], *,
                classes: tuple[IsoClass, ...] = CLASSES,
                speeds: tuple[float, ...] = SPEEDS) -> list[RideCheck]:
    """Every source's default integrator over every class at every speed [m/s]: one run per
    source and speed (the classes share it, ``RideCheck.for_class``), in that order."""
    from harness.engines import engine

    if not classes:
        raise BadInput("road classes: none given")
    out = []
    for name in sources:
        for v in speeds:
            run = check_road(engine(name), model, classes[0], v)
            out += [run.for_class(c) for c in classes]
    return out


def _peak(t: np.ndarray, f: np.ndarray, lines: np.ndarray) -> np.ndarray:
    """max |y(t)| over ``t`` of the line sums ``y = Re sum Y_i e^{j w_i t}``, per column."""
    coefficients = np.vstack([lines.real, -lines.imag])
    peak = np.zeros(lines.shape[1])
    for i in range(0, len(t), _CHUNK):
        peak = np.maximum(peak, np.abs(_basis(t[i:i + _CHUNK], f) @ coefficients).max(axis=0))
    return peak
