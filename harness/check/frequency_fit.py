"""Fitting the line error model once, and the table that shows how tight it is.

``crosscheck tolerances --fit-frequency`` runs this, on one vehicle (the default, the half
car): for every engine and integrator of ``error_model.ORDERS`` it runs the multisine
(``harness.check.frequency``) on the road at ``frequency.ROAD_SPEED`` on the grids in
``LADDER`` and on the first input alone; the order is the median of ``log2(e(2 dt) / e(dt))``
over the gain and phase errors of the lines at and above ``ORDER_LINES_HZ``; the geometric
coefficient comes from the exact nonlinear motion's lines against the exact transfer's on the
same drives (``harness.nonlinear.integrate.exact_motion``); each coefficient is then the
tightest envelope: the largest ``(|error| - floor) / (kappa (omega h)^p)`` over every line
judged. The fitted values are written down in ``harness.check.frequency_model`` by hand, with
this command beside them. ``crosscheck tolerances --frequency`` prints, per engine and
integrator and drive, the bound over the observed error at the tightest line (target 1 .. 10,
as the time bounds).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable

import numpy as np

from harness.check.error_model import ORDERS, input_scale
from harness.check.frequency import (
    PERIOD,
    ROAD_SPEED,
    Multisine,
    check_frequency,
    exact_parts,
    motion_scale,
    multisine,
    read_lines,
    settle_time,
)
from harness.check.frequency_check import FrequencyCheck
from harness.check.frequency_model import LineCoefficients
from harness.inputs.profiles import Smoothness
from harness.model.description import Model
from harness.sources import Source, engine_of, reference_matrices

__all__ = ["LADDER", "ORDER_LINES_HZ", "LineFit", "LineRatio", "fit_lines", "fit_text",
           "geometric_coefficient", "line_ratios", "ratio_text"]

#: The grids of the order's ladder [s]: the engine's own step (dt / k) halves with them. At
#: 1e-3 s, the nightly's grid, every error of the fit is also measured.
LADDER = (2e-3, 1e-3)
#: The order is read from the lines at and above this [Hz]: there the step's error is above the
#: geometry's for every integrator on the half car (the smallest, MuJoCo RK4 on the road at
#: 10.1 Hz, 2e-8 .. 3.5e-7 against the exact motion's 6e-11 .. 3e-9, and growing as f^4 above),
#: and the median over those lines' gain and phase errors shrugs off the few near the floor.
ORDER_LINES_HZ = 10.0

Progress = Callable[[str], None]


def _drives(model: Model) -> dict[str, Multisine]:
    """The fit's drives: the road at ``ROAD_SPEED`` (the nightly's) and the first input alone
    (``crosscheck frf``'s default)."""
    return {f"road at {ROAD_SPEED:g} m/s": multisine(model, speed=ROAD_SPEED),
            model.input_names[0]: multisine(model, driven=(0,))}


def geometric_coefficient(model: Model, progress: Progress) -> float:
    """The largest ``|exact motion's line - exact transfer's line| / (theta^2 peak)`` over
    both drives' lines and coordinates [1/rad^2], ``peak`` the largest of the coordinate's
    kind: the geometry's share of the motion.

    The lines are the transfer's (``frequency.exact_parts``), as the check's: the exact
    linear response on the grid (``analysis.linear.exact_response``, for the peak and the
    pitch only) holds the input between samples, which moves its lines by up to 3e-3 at 30 Hz
    on the 1e-3 s grid, far more than the geometry."""
    from harness.analysis.linear import exact_response
    from harness.nonlinear.integrate import exact_motion

    matrices, dt, out = reference_matrices(model), LADDER[-1], 0.0
    for label, drive in _drives(model).items():
        progress(f"exact motion, {label}")
        excitation = drive.excitation(model)
        settle = settle_time(matrices, dt, delay=float(np.max(drive.delay[list(drive.driven)])))
        linear = exact_response(matrices, excitation, t_end=settle + PERIOD, dt=dt)
        motion = exact_motion(model, excitation, linear.t)
        exact = exact_parts(model, matrices, drive, None).sum(axis=2)
        gap = np.abs(read_lines(motion.t, motion.q, drive.frequency_hz) - exact)
        peak = motion_scale(model, None, np.abs(linear.q[linear.t >= settle]).max(axis=0))
        pitch = input_scale(model, excitation, linear, Smoothness.C2).pitch
        ratio = gap / (pitch ** 2 * peak[None, :])
        progress(f"  largest at {drive.frequency_hz[np.argmax(ratio.max(axis=1))]:g} Hz: "
                 f"{ratio.max():.3g}")
        out = max(out, float(ratio.max()))
    return out


@dataclasses.dataclass(frozen=True)
class LineFit:
    """One engine and integrator's fitted line error model."""

    source: str
    integrator: str
    coefficients: LineCoefficients


def _measure(model: Model, source: str, integrator: str, progress: Progress
             ) -> tuple[FrequencyCheck, FrequencyCheck, list[FrequencyCheck]]:
    """The road on the ladder's coarse and fine grids, and every drive on the fine one."""
    engine = engine_of(Source(source))
    drives = _drives(model)
    road = next(iter(drives))
    progress(f"{source} {integrator}")
    fine = {label: check_frequency(engine, model, d, label=label, integrator=integrator,
                                   dt=LADDER[-1]) for label, d in drives.items()}
    coarse = check_frequency(engine, model, drives[road], label=road, integrator=integrator,
                             dt=LADDER[0])
    return coarse, fine[road], [coarse, *fine.values()]


def _order(coarse: FrequencyCheck, fine: FrequencyCheck) -> float:
    """The median of ``log(e_coarse / e_fine) / log(h_coarse / h_fine)`` over the gain and
    phase errors of the judged lines at and above ``ORDER_LINES_HZ``."""
    top = (fine.frequency_hz >= ORDER_LINES_HZ)[:, None] & ~fine.near_zero
    rates = []
    for quantity in ("gain_error", "phase_error"):
        a, b = np.abs(getattr(coarse, quantity)), np.abs(getattr(fine, quantity))
        ok = top & (a > 0) & (b > 0)
        rates += list(np.log(a[ok] / b[ok]) / math.log(coarse.step / fine.step))
    return float(np.median(rates))


def _envelope(checks: list[FrequencyCheck], order: float, quantity: str,
              geometric: float) -> float:
    """The smallest c with ``kappa c (omega h)^p + G theta^2 peak / |line| + read-out >=
    |error|`` at every judged line (G = ``geometric``; the read-out floor ``transient``)."""
    worst = 0.0
    for c in checks:
        x = c.cancellation * ((c.omega * c.step) ** order)[:, None]
        read_out = 0.0 if c.transient is None else c.transient
        excess = np.abs(getattr(c, quantity)) - geometric * c.geometry - read_out
        judged = ~c.near_zero & (x > 0)
        if np.any(judged):
            worst = max(worst, float(np.max(np.where(judged, excess, 0.0) / np.where(
                judged, x, 1.0))))
    return worst


def fit_lines(model: Model, progress: Progress, geometric: float,
              sources: Iterable[str] | None = None) -> list[LineFit]:
    """Every engine and integrator of ``ORDERS`` (of ``sources`` only, None: all): its order
    and coefficients, with the geometric floor ``geometric theta^2 peak / |line|``."""
    wanted = None if sources is None else set(sources)
    out = []
    for source, integrator in ORDERS:
        if wanted is not None and source not in wanted:
            continue
        coarse, fine, checks = _measure(model, source, integrator, progress)
        order = _order(coarse, fine)
        out.append(LineFit(source, integrator, LineCoefficients(
            order, _envelope(checks, order, "gain_error", geometric),
            _envelope(checks, order, "phase_error", geometric))))
    return out


def fit_text(fits: list[LineFit], geometric: float) -> str:
    """The fitted constants as lines to write into ``harness.check.frequency_model``."""
    lines = [f'("{f.source}", "{f.integrator}"): _L({f.coefficients.order:.2f}, '
             f'{f.coefficients.c_gain:.3g}, {f.coefficients.c_phase:.3g}),' for f in fits]
    lines.append(f"GEOMETRIC_LINE_COEFFICIENT = {geometric:.3g}")
    return "\n".join(lines)


@dataclasses.dataclass(frozen=True)
class LineRatio:
    """Bound over observed error at the tightest judged line of one check: of the gain, of
    the phase, and of the amplitude (Parseval's bound)."""

    source: str
    integrator: str
    drive: str
    step: float
    gain: float
    phase: float
    amplitude: float
    verdict: str

    def to_json(self) -> dict:
        return dataclasses.asdict(self)


def _tightest(ratio: np.ndarray) -> float:
    """``1 / max(ratio)``: bound over error at the line where they are closest."""
    worst = float(np.max(ratio))
    return math.inf if worst == 0 else 1.0 / worst


def line_ratios(model: Model, progress: Progress, sources: Iterable[str] | None = None
                ) -> list[LineRatio]:
    """Every engine and integrator of ``ORDERS`` on both fit drives at the nightly's grid,
    judged with the constants as written down in ``harness.check.frequency_model``."""
    wanted = None if sources is None else set(sources)
    out = []
    for source, integrator in ORDERS:
        if wanted is not None and source not in wanted:
            continue
        for label, drive in _drives(model).items():
            progress(f"{source} {integrator} {label}")
            c = check_frequency(engine_of(Source(source)), model, drive, label=label,
                                integrator=integrator, dt=LADDER[-1])
            out.append(LineRatio(source, integrator, label, c.step, _tightest(c.gain_ratio),
                                 _tightest(c.phase_ratio), _tightest(c.ratio),
                                 c.verdict.value))
    return out


def ratio_text(rows: list[LineRatio]) -> str:
    """The ratio table as ``crosscheck tolerances --frequency`` prints it."""
    lines = [f"{'source':<7} {'integrator':<18} {'drive':<15} {'step [s]':>9} {'gain':>8} "
             f"{'phase':>8} {'amplitude':>9}  verdict"]
    lines += [f"{r.source:<7} {r.integrator:<18} {r.drive:<15} {r.step:9.3g} {r.gain:8.2f} "
              f"{r.phase:8.2f} {r.amplitude:9.2f}  {r.verdict}" for r in rows]
    relative = [v for r in rows for v in (r.gain, r.phase)]
    lines.append(f"bound / observed at the tightest line, gain and phase: min "
                 f"{min(relative):.2f}, max {max(relative):.2f} (target 1 .. 10)")
    return "\n".join(lines)
