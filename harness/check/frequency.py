"""Each engine's frequency response through its integrator, against the exact transfer.

The drive is a multisine road: ``LINES`` logarithmically spaced lines from 0.5 to 30 Hz, each
on the grid ``k / PERIOD`` (so the whole drive repeats every ``PERIOD``), Schroeder phases for a
low crest factor, a small amplitude (``AMPLITUDE`` peak at most: the engines' geometry stays
linear), faded in over ``FADE`` with a C2 smoothstep so that it starts from rest. An engine
runs it at its own step (``harness.check.substeps``) for ``settle_time + PERIOD`` (the
fade and then ``SETTLE_DECADES`` of the slowest mode's decay); over the last
``PERIOD``, an integer number of every line's periods, the Fourier coefficient at each line is
read without a window. Drive one input at a time (the others at zero) for the transfer per
input, or all of them with the wheelbase delays at a speed for the summed transfer.

Two bounds, both must hold. The amplitude error, absolute: where the engine's error ``e(t)``
on a coordinate is within ``tol * peak`` (``harness.check.error_model``, at the engine's
step, for this C2 input), Parseval over the window gives, for the complex amplitude at every
line, ``|E_i| <= sqrt(2) rms(e) <= sqrt(2) tol peak``; it also holds at a zero of the summed
transfer. And each line's gain and phase error, relative, against ``SAFETY_FACTOR`` times the
line error model (``harness.check.frequency_model``: ``kappa c (omega h)^p`` for the step
plus the geometric floor), at every line not near a zero of the summed transfer
(``harness.check.frequency_check.FrequencyCheck`` holds the lines and judges them).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from harness.analysis.linear import exact_response, modes, state_space
from harness.analysis.outputs import derived_outputs
from harness.analysis.spectra import delays, transfer
from harness.check.compare import Verdict
from harness.check.error_model import input_scale, response_tolerance
from harness.check.frequency_check import FrequencyCheck
from harness.check.frequency_model import (
    cancellation,
    geometric_scale,
    line_coefficients,
    transient_scale,
)
from harness.check.substeps import simulate, steps_of
from harness.errors import BadInput
from harness.inputs.excitation import Excitation, InputSample
from harness.inputs.profiles import Smoothness
from harness.model.description import Model
from harness.sources import paper_exact, reference_matrices

__all__ = ["AMPLITUDE", "FADE", "LINES", "PERIOD", "ROAD_SPEED", "SETTLE_DECADES",
           "Multisine", "check_frequency", "exact_parts", "frf", "motion_scale",
           "multisine", "read_lines"]

#: Lines of the multisine [-], log-spaced from 0.5 to 30 Hz.
LINES = 16
#: Its period [s]: lines on a 0.1 Hz grid; 10 s of 1e-3 s steps is 10,000 samples.
PERIOD = 10.0
#: Decades the start's transient must decay before the read-out window [-]: it begins at most
#: about the response's peak (3e-2 of it measured on the tractor after the fade), so 7 decades
#: leave it far below the tightest line bound (MuJoCo RK4: sqrt(2) 1e-6 of the peak). An
#: 8 s settle, fixed, left 1e-4 of the peak on the tractor (slowest mode decaying at 0.96 /s)
#: and failed every engine alike there.
SETTLE_DECADES = 7.0
#: The fade-in [s].
FADE = 2.0
#: The speed of the nightly's road drive [m/s]: 72 km/h, every wheel at its delay.
ROAD_SPEED = 20.0
#: The largest road displacement of the drive [m]: 1 mm, where the engines' rotations stay
#: below 1e-3 rad and their geometric nonlinearity below 1e-6 of the response.
AMPLITUDE = 1e-3


@dataclasses.dataclass(frozen=True)
class Multisine:
    """The drive: frequencies [Hz], complex amplitudes [m] (``u = Re sum A_i e^{j w_i t}``
    once faded in), the inputs it drives with their delays [s], and the speed [m/s] those
    delays come from (None: one input, undelayed)."""

    frequency_hz: np.ndarray
    amplitude: np.ndarray
    driven: tuple[int, ...]
    delay: np.ndarray
    speed: float | None = None

    def excitation(self, model: Model) -> Excitation:
        w = 2 * np.pi * self.frequency_hz

        def sample(t: np.ndarray) -> InputSample:
            m = len(model.inputs)
            u, ud, udd = (np.zeros((len(t), m)) for _ in range(3))
            for k in self.driven:
                s = t - self.delay[k]
                phasor = self.amplitude[None, :] * np.exp(1j * w[None, :] * s[:, None])
                y = np.real(phasor.sum(1))
                yd = np.real((1j * w * phasor).sum(1))
                ydd = np.real((-(w**2) * phasor).sum(1))
                f, fd, fdd = _fade(s)
                u[:, k], ud[:, k] = f * y, fd * y + f * yd
                udd[:, k] = fdd * y + 2 * fd * yd + f * ydd
            return InputSample(u, ud, udd)

        return Excitation(model.input_names, sample, "multisine")


def _fade(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The C2 smoothstep ``10x^3 - 15x^4 + 6x^5`` over ``FADE`` and its two derivatives."""
    x = np.clip(s / FADE, 0.0, 1.0)
    inside = (s > 0) & (s < FADE)
    f = x**3 * (10 - 15 * x + 6 * x**2)
    fd = np.where(inside, 30 * x**2 * (1 - x) ** 2 / FADE, 0.0)
    fdd = np.where(inside, 60 * x * (1 - x) * (1 - 2 * x) / FADE**2, 0.0)
    return f, fd, fdd


def multisine(model: Model, *, driven: tuple[int, ...] | None = None,
              speed: float | None = None) -> Multisine:
    """The drive of one input (``driven``, the others held at zero) or, with ``speed`` [m/s],
    of every input over one road, each wheel at its delay."""
    k = np.unique(np.round(np.geomspace(0.5, 30.0, LINES) * PERIOD).astype(int))
    f = k / PERIOD
    n = len(k)
    phase = -np.pi * np.arange(n) * (np.arange(n) - 1) / n  # Schroeder
    drive = np.exp(1j * phase)
    peak = np.abs(np.real(drive[None, :] * np.exp(
        2j * np.pi * f[None, :] * np.arange(0, PERIOD, 1e-3)[:, None])).sum(1)).max()
    inputs = tuple(range(len(model.inputs))) if driven is None else tuple(driven)
    lag = delays(model, speed) if speed is not None else np.zeros(len(model.inputs))
    return Multisine(f, AMPLITUDE / peak * drive, inputs, lag, speed)


def read_lines(t: np.ndarray, y: np.ndarray, frequency_hz: np.ndarray) -> np.ndarray:
    """Complex amplitudes of ``y`` (nt, k) at ``frequency_hz`` over the last ``PERIOD`` of
    ``t`` (whole periods of every line: no window), shape (lines, k)."""
    dt = t[1] - t[0]
    n = int(round(PERIOD / dt))
    tail, ys = t[-n - 1:-1], y[-n - 1:-1]
    basis = np.exp(-2j * np.pi * frequency_hz[:, None] * tail[None, :])
    return 2.0 / n * basis @ ys


def _columns(model: Model, response, outputs: tuple[str, ...] | None) -> np.ndarray:
    """The coordinates (None) or the named outputs of ``response``, shape (nt, k): ``q<j>``,
    ``acc_q<j>`` and the derived outputs, by the definitions ``spectra.transfer`` uses."""
    if outputs is None:
        return response.q
    names = model.coordinate_names
    derived = derived_outputs(model, response)
    table = {**{c: response.q[:, j] for j, c in enumerate(names)},
             **{f"acc_{c}": response.qdd[:, j] for j, c in enumerate(names)},
             **{n: derived.values[:, k] for k, n in enumerate(derived.names)}}
    unknown = [o for o in outputs if o not in table]
    if unknown:
        raise BadInput(f"output {unknown[0]!r}: unknown (known: {' '.join(table)})")
    return np.column_stack([table[o] for o in outputs])


def settle_time(matrices, dt: float, *, delay: float = 0.0) -> float:
    """The last wheel's fade (``delay`` [s] after the first's) and then ``SETTLE_DECADES`` of
    the slowest decay ``min(-Re lambda)`` of the state matrix (an overdamped pair decays at
    its slower root, not at the mean that ``zeta omega_n`` gives) [s], on the grid ``dt``."""
    rate = float(np.min(-np.linalg.eigvals(state_space(matrices).A).real))
    if not rate > 0:
        raise BadInput("frequency check: a mode without damping never settles")
    return math.ceil((delay + FADE + SETTLE_DECADES * math.log(10) / rate) / dt) * dt


def check_frequency(engine, model: Model, drive: Multisine, *, label: str,
                    integrator=None, dt: float = 1e-3,
                    outputs: tuple[str, ...] | None = None) -> FrequencyCheck:
    """``engine`` (any ``harness.engines.Engine``) over ``drive``, at its own step on the grid
    ``dt`` [s], against the exact transfer of ``model``'s matrices (for a vehicle whose
    points leave the pitch axes, against the lines of its exact nonlinear motion, judged by
    the step's error alone); on the coordinates, or on ``outputs`` (names of
    ``harness.analysis.spectra.Transfer.outputs``).
    """
    matrices = reference_matrices(model)
    excitation = drive.excitation(model)
    settle = settle_time(matrices, dt, delay=float(np.max(drive.delay[list(drive.driven)])))
    t_end = settle + PERIOD
    response = simulate(engine, model, excitation, t_end=t_end, dt=dt, steps=steps_of(model),
                        integrator=integrator)
    measured = read_lines(response.t, _columns(model, response, outputs), drive.frequency_hz)
    parts = exact_parts(model, matrices, drive, outputs)
    if paper_exact(model):
        exact = parts.sum(axis=2)
        reference, geometry = exact_response(matrices, excitation, t_end=t_end, dt=dt), None
    else:  # the lines of the exact motion, whose geometry leaves the linear one at first order
        from harness.nonlinear.integrate import exact_motion

        reference, geometry = exact_motion(model, excitation, response.t), 0.0
        exact = read_lines(reference.t, _columns(model, reference, outputs),
                           drive.frequency_hz)
    omega_max = 2 * math.pi * max(m.frequency_hz for m in modes(matrices).modes)
    scale = input_scale(model, excitation, reference, Smoothness.C2)
    tol = response_tolerance(engine.name, response.integrator, response.dt, Smoothness.C2,
                             omega_max, omega_input=scale.frequency, pitch=scale.pitch,
                             geometry=geometry).value
    window = reference.t >= settle
    peak = np.abs(_columns(model, reference, outputs)[window]).max(axis=0)
    motion = motion_scale(model, outputs, peak)
    scale_of_geometry = (geometric_scale(exact, motion, scale.pitch)
                         if geometry is None else np.zeros(exact.shape))
    return FrequencyCheck(engine.name, response.integrator, label, drive.frequency_hz,
                          measured, exact, math.sqrt(2) * tol * peak, tol, drive.amplitude,
                          response.dt, cancellation(parts, parts.sum(axis=2)),
                          scale_of_geometry,
                          line_coefficients(engine.name, response.integrator),
                          transient_scale(exact, motion, SETTLE_DECADES))


def motion_scale(model: Model, outputs, peak: np.ndarray) -> np.ndarray:
    """Each output's scale of motion for the geometric floor: on the coordinates, the largest
    peak of its kind (translations [m], rotations [rad]), since the cubic terms couple every
    coordinate to the others (an axle the drive leaves nearly at rest still moves with the
    body's geometry: u1's rear axle on the half car peaks at 4e-3 of the front's, and its
    geometric error is set by the front's); a named output its own peak."""
    if outputs is not None:
        return peak
    units = np.array([c.unit for c in model.coordinates])
    return np.array([peak[units == u].max() for u in units])


def exact_parts(model: Model, matrices, drive: Multisine, outputs) -> np.ndarray:
    """Each driven input's contribution to each line from the exact transfer, at its delay,
    shape (lines, outputs, inputs); their sum is the exact line."""
    h = transfer(model, matrices, drive.frequency_hz)
    chosen = [h.outputs.index(o) for o in (outputs or model.coordinate_names)]
    driven = list(drive.driven)
    lag = np.exp(-2j * np.pi * drive.frequency_hz[:, None] * drive.delay[None, driven])
    return h.values[:, chosen, :][:, :, driven] * (lag * drive.amplitude[:, None])[:, None, :]


def frf(model: Model, sources: tuple[str, ...], *, output: str | None = None,
        speed: float | None = None) -> tuple[list[FrequencyCheck], list[str]]:
    """Every source's check over one drive (the first input, or the road at ``speed``
    [m/s]) on the coordinates or on ``output``, and its table (text lines: per line the exact
    and measured gain and phase, and the amplitude, gain and phase errors over their bounds)."""
    from harness.engines import engine

    drive = multisine(model, driven=None if speed is not None else (0,), speed=speed)
    label = f"road at {speed:g} m/s" if speed is not None else model.input_names[0]
    outputs = (output,) if output else None
    names = outputs or model.coordinate_names
    checks = [check_frequency(engine(s), model, drive, label=label, outputs=outputs)
              for s in sources]
    lines = []
    for c in checks:
        lines.append(f"# {c.source} {c.integrator}, {c.drive}: {c.verdict.value} (worst line "
                     f"{c.line_ratio.max():.3g} of its bounds: amplitude {c.ratio.max():.3g}, "
                     f"gain {c.gain_ratio.max():.3g}, phase {c.phase_ratio.max():.3g}; tol "
                     f"{c.tolerance:.2g}, step {c.step:.3g} s)")
        lines.append(f"{'f [Hz]':>7} {'output':<24} {'exact gain':>11} {'gain':>11} "
                     f"{'exact deg':>9} {'deg':>9} {'err/bound':>9} {'gain/bd':>9} "
                     f"{'phase/bd':>9}")
        for i, f in enumerate(c.frequency_hz):
            for j, name in enumerate(names):
                road = c.amplitude[i]  # gains per metre of road
                h, g = c.exact[i, j] / road, c.measured[i, j] / road
                lines.append(f"{f:7.2f} {name:<24} {abs(h):11.4g} {abs(g):11.4g} "
                             f"{np.degrees(np.angle(h)):9.2f} {np.degrees(np.angle(g)):9.2f} "
                             f"{c.ratio[i, j]:9.3g} {c.gain_ratio[i, j]:9.3g} "
                             f"{c.phase_ratio[i, j]:9.3g}")
    return checks, lines


def main(argv: list[str] | None = None) -> int:
    """``python -m harness.check.frequency [vehicle]``: every engine's default integrator over
    each drive (one input, then the road at 20 m/s), the worst line per check."""
    import sys

    from harness.engines import engine
    from harness.model.zoo import DEFAULT_VEHICLE, load_vehicle

    args = sys.argv[1:] if argv is None else argv
    model = load_vehicle(args[0] if args else DEFAULT_VEHICLE)
    drives = {"u1": multisine(model, driven=(0,)), "road at 20 m/s": multisine(model,
                                                                               speed=20.0)}
    failed = False
    for name in ("mujoco", "exudyn", "drake"):
        for label, drive in drives.items():
            c = check_frequency(engine(name), model, drive, label=label)
            failed |= c.verdict is not Verdict.PASS
            print(f"{name:<7} {c.integrator:<18} {label:<15} {c.verdict.value:<5} "
                  f"worst line {c.line_ratio.max():.3g} of its bounds (tol {c.tolerance:.2g}); "
                  f"gain error <= {np.nanmax(np.abs(c.gain_error)):.2g}, phase error <= "
                  f"{np.nanmax(np.abs(c.phase_error)):.2g} rad")
    return int(failed)


if __name__ == "__main__":
    raise SystemExit(main())
