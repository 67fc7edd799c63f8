"""Linear analysis of assembled matrices: state space, modes, frequency and time response.

State ``x = [q, q']`` (2n) and input ``w = [u, u']`` (2m)::

    x' = A x + B w,   A = [[0, I], [-M^-1 S, -M^-1 K]],   B = [[0, 0], [M^-1 H, M^-1 G]]
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg

from harness.analysis.response import Response, step_count
from harness.analysis.transition import MODAL_RECURSION_MAX_COND, Transition, output_step
from harness.equations.matrices import Matrices, singular_inertia
from harness.errors import BadInput
from harness.inputs.excitation import Excitation

__all__ = [
    "MODAL_RECURSION_MAX_COND",
    "FrequencyResponse",
    "ModalTable",
    "Mode",
    "StateSpace",
    "Transition",
    "exact_response",
    "frequency_response",
    "modes",
    "state_space",
]


#: Input samples evaluated at once by ``exact_response``: a fine reference never holds its
#: whole input grid.
_CHUNK_SAMPLES = 1 << 16
#: Nonzero fraction of ``A``'s lower rows (``-M^-1 S``, ``-M^-1 K``) below which ``q''`` is
#: computed as a sparse (CSR) product: below the density where sparse and dense cost the same
#: on the chain vehicles (the README's "Speed thresholds" gives the timings).
_SPARSE_DENSITY = 0.02


@dataclasses.dataclass(frozen=True)
class StateSpace:
    """First-order form ``x' = A x + B w`` with ``x = [q, q']`` and ``w = [u, u']``.

    Parameters
    ----------
    A : ndarray, shape (2n, 2n)
    B : ndarray, shape (2n, 2m)
    """

    A: np.ndarray
    B: np.ndarray


def state_space(matrices: Matrices) -> StateSpace:
    """The first-order form of ``M q'' + K q' + S q = G u' + H u``."""
    n, m = len(matrices.coordinates), len(matrices.inputs)
    problem = singular_inertia(matrices.coordinates, matrices.M)
    if problem:
        raise BadInput(f"{matrices.source}: {problem}")
    solved = np.linalg.solve(matrices.M, np.hstack([matrices.S, matrices.K, matrices.H,
                                                    matrices.G]))  # one factorisation of M
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:] = -solved[:, :2 * n]  # [-M^-1 S, -M^-1 K]
    b = np.zeros((2 * n, 2 * m))
    b[n:] = solved[:, 2 * n:]  # [M^-1 H, M^-1 G]
    return StateSpace(a, b)


@dataclasses.dataclass(frozen=True)
class Mode:
    """One mode of vibration.

    Parameters
    ----------
    frequency_hz : float
        ``|lambda| / 2 pi`` of the damped mode [Hz]: its natural frequency in the one-DOF sense
        (``omega_n`` with ``lambda = -zeta omega_n +- i omega_n sqrt(1 - zeta^2)``). With
        non-proportional damping it is not the undamped frequency of ``S v = omega^2 M v``
        (``ModalTable.undamped_frequencies_hz``); on the half car they differ by about 2 %.
    damped_frequency_hz : float
        ``Im(lambda) / 2 pi`` [Hz]; 0 for an overdamped mode.
    damping_ratio : float
        ``-Re(lambda) / |lambda|`` [-].
    shape : ndarray, shape (n,)
        Displacement part of the eigenvector, turned so that its largest entry is real and
        positive, scaled to 1 there; real part [-].
    eigenvalue : complex
        [1/s].
    """

    frequency_hz: float
    damped_frequency_hz: float
    damping_ratio: float
    shape: np.ndarray
    eigenvalue: complex

    def to_json(self) -> dict:
        return {"frequency_hz": self.frequency_hz,
                "damped_frequency_hz": self.damped_frequency_hz,
                "damping_ratio": self.damping_ratio, "shape": self.shape.tolist()}


@dataclasses.dataclass(frozen=True)
class ModalTable:
    """The modes of one source, sorted by ``|lambda| / 2 pi``.

    Parameters
    ----------
    source : str
    coordinates : tuple of str
    modes : tuple of Mode
        The damped modes.
    undamped_frequencies_hz : tuple of float
        ``sqrt(eig(S, M)) / 2 pi`` of the undamped system, ascending [Hz].
    """

    source: str
    coordinates: tuple[str, ...]
    modes: tuple[Mode, ...]
    undamped_frequencies_hz: tuple[float, ...] = ()

    def to_json(self) -> dict:
        return {"source": self.source, "coordinates": list(self.coordinates),
                "modes": [m.to_json() for m in self.modes],
                "undamped_frequencies_hz": list(self.undamped_frequencies_hz)}


def modes(matrices: Matrices) -> ModalTable:
    """Eigenvalues, frequencies, damping ratios and mode shapes of the damped system.

    Complex eigenvalues come in conjugate pairs: one mode per pair (the one with positive
    imaginary part). Real eigenvalues (overdamped motion) are paired in order of size.
    """
    n = len(matrices.coordinates)
    values, vectors = np.linalg.eig(state_space(matrices).A)
    found: list[Mode] = []
    upper = [k for k in range(2 * n) if values[k].imag > 0]
    for k in upper:
        found.append(_mode(values[k], vectors[:n, k]))
    real = sorted((k for k in range(2 * n) if values[k].imag == 0), key=lambda k: values[k].real)
    for k1, k2 in zip(real[0::2], real[1::2], strict=False):
        lam1, lam2 = values[k1].real, values[k2].real
        omega = np.sqrt(lam1 * lam2) if lam1 * lam2 > 0 else abs(lam1)
        found.append(Mode(omega / (2 * np.pi), 0.0, -(lam1 + lam2) / (2 * omega),
                          _normalise(vectors[:n, k2]), complex(lam2)))
    found.sort(key=lambda mode: mode.frequency_hz)
    return ModalTable(matrices.source, matrices.coordinates, tuple(found),
                      undamped_frequencies_hz(matrices))


def undamped_frequencies_hz(matrices: Matrices) -> tuple[float, ...]:
    """``sqrt(eig(S, M)) / 2 pi`` [Hz], ascending: the frequencies with the damping K removed.

    A rigid-body mode (an eigenvalue of S at or below round-off) has frequency 0.
    """
    omega_squared = scipy.linalg.eigh(matrices.S, matrices.M, eigvals_only=True)
    return tuple(float(np.sqrt(max(w, 0.0)) / (2 * np.pi)) for w in omega_squared)


def _mode(eigenvalue: complex, vector: np.ndarray) -> Mode:
    omega = abs(eigenvalue)
    return Mode(omega / (2 * np.pi), eigenvalue.imag / (2 * np.pi), -eigenvalue.real / omega,
                _normalise(vector), complex(eigenvalue))


def _normalise(vector: np.ndarray) -> np.ndarray:
    k = int(np.argmax(np.abs(vector)))
    return np.real(vector / vector[k])


@dataclasses.dataclass(frozen=True)
class FrequencyResponse:
    """Steady-state response to harmonic road inputs.

    Parameters
    ----------
    frequency_hz : ndarray, shape (nf,)
    displacement : ndarray, shape (nf, n, m), complex
        Coordinate amplitude per unit input amplitude [m/m, rad/m].
    acceleration : ndarray, shape (nf, n, m), complex
        Coordinate acceleration per unit input amplitude [1/s^2, rad/(m s^2)].
    """

    frequency_hz: np.ndarray
    displacement: np.ndarray
    acceleration: np.ndarray


def frequency_response(matrices: Matrices, frequency_hz: np.ndarray) -> FrequencyResponse:
    """``(-w^2 M + i w K + S)^-1 (i w G + H)`` at each frequency."""
    frequency_hz = np.asarray(frequency_hz, dtype=float)
    omega = 2 * np.pi * frequency_hz
    out = np.empty((len(omega), len(matrices.coordinates), len(matrices.inputs)), complex)
    for k, w in enumerate(omega):
        dyn = -w**2 * matrices.M + 1j * w * matrices.K + matrices.S
        out[k] = np.linalg.solve(dyn, 1j * w * matrices.G + matrices.H)
    return FrequencyResponse(frequency_hz, out, -(omega**2)[:, None, None] * out)


def _load_histories(matrices: Matrices, excitation: Excitation, sample) -> np.ndarray:
    """The loads' ``w`` in the order of F's columns, shape (nt, n_loads); zero where absent."""
    w = np.zeros((len(sample.u), len(matrices.loads)))
    given = dict(zip(excitation.loads, np.asarray(sample.w).T, strict=True)) \
        if excitation.loads else {}
    for j, name in enumerate(matrices.loads):
        if name in given:
            w[:, j] = given[name]
    return w


def _joined(parts: list[np.ndarray]) -> np.ndarray:
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b``, as a sparse product where ``a`` is mostly zeros (a long chain's couplings)."""
    if np.count_nonzero(a) < _SPARSE_DENSITY * a.size:
        import scipy.sparse

        return scipy.sparse.csr_array(a) @ b
    return a @ b


def exact_response(matrices: Matrices, excitation: Excitation, *, t_end: float, dt: float,
                   substeps: int = 1) -> Response:
    """The response from rest, exact for inputs linear between samples (first-order hold).

    The road drives it through G and H, the loads' time histories (``excitation.loads``)
    through F: ``f(t) = F w(t)``.

    Parameters
    ----------
    matrices : Matrices
    excitation : Excitation
    t_end : float
        Duration [s].
    dt : float
        Output step [s].
    substeps : int
        Samples of the input per output step: the hold error shrinks as ``(dt/substeps)^2``.

    Returns
    -------
    Response
        Source ``"linear"``, on the grid ``t = k dt``.
    """
    n = len(matrices.coordinates)
    steps = step_count("linear", t_end, dt)
    h = dt / substeps
    system = state_space(matrices)
    with_loads = bool(set(excitation.loads) & set(matrices.loads))
    if with_loads:  # the loads drive it as further inputs, B_f = [0; M^-1 F]
        b_loads = np.vstack([np.zeros_like(matrices.F), np.linalg.solve(matrices.M, matrices.F)])
        system = StateSpace(system.A, np.hstack([system.B, b_loads]))
    step = output_step(system, h, substeps)
    chunk = max(1, _CHUNK_SAMPLES // substeps)  # output steps whose input is sampled at once
    drives, kept = [], ([], [], [])  # the drives; w, u and u' at the output steps
    for k0 in range(0, steps, chunk):
        k1 = min(steps, k0 + chunk)
        sample = excitation(np.arange(k0 * substeps, k1 * substeps + 1) * h)
        w = np.hstack([sample.u, sample.ud, _load_histories(matrices, excitation, sample)]
                      if with_loads else [sample.u, sample.ud])
        drives.append(step.drive(w))
        last = None if k1 == steps else -1  # a chunk's end starts the next
        for part, full in zip(kept, (w, sample.u, sample.ud), strict=True):
            part.append(full[:last:substeps])
    x = step.states(np.zeros(2 * n), _joined(drives))
    w, u, ud = (_joined(part) for part in kept)
    qdd = (_product(system.A[n:], x.T) + system.B[n:] @ w.T).T  # x' = A x + B w, lower half
    q, qd = x[:, :n], x[:, n:]
    t = (np.arange(steps + 1) * substeps) * h
    return Response("linear", matrices.coordinates, matrices.inputs, t, q, qd, qdd,
                    u, ud, f"foh-exact/{substeps}", h)
