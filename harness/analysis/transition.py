"""The exact first-order-hold discretisation of ``x' = A x + B w`` and its recursion, run at the
output step however finely the input is sampled.

With ``h`` the input's sampling step, ``x[i+1] = Phi x[i] + Gamma0 w[i] + Gamma1 w[i+1]`` is
exact when ``w`` is linear between samples. In the modal coordinates of ``Phi`` (eigenvalues
``lam``, ``z = V^-1 x``) each mode is one first-order recursion; over ``s`` samples per output
step it is ``z[k+1] = lam^s z[k] + sum_j C_j w[k s + j]`` with ``C_j = lam^(s-1-j) V^-1 Gamma0 +
lam^(s-j) V^-1 Gamma1`` (each term where its exponent is >= 0). So the input goes straight to
modal coordinates, O(nw) per sample per mode, in real products; the recursion runs once per
output step, O(1) per mode, as a blocked scan (a rescaled cumulative sum within each block,
``_rescaled_scan``; recursive doubling for modes too stiff for it); and the states come back
at the output step only, O(nx) per mode. One mode stands for each conjugate pair (the input
and the start are real, so the partner's coordinate is the conjugate):
``x = sum_real v z + 2 Re sum_upper v z``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import scipy.linalg

__all__ = ["MODAL_RECURSION_MAX_COND", "OutputStep", "Transition", "output_step",
           "phi_functions"]

#: Largest (1-norm) condition number of Phi's eigenvector basis for the modal recursion: its
#: round-off is cond * eps (1e-8 at most), far below any integrator error it is compared with.
MODAL_RECURSION_MAX_COND = 1e8
#: Output steps per block of the doubling scan (``_doubling_scan``), a power of two: log2 of
#: it vector passes per block, and one vector operation to chain each block to the next.
_SCAN_BLOCK = 64
#: Longest block of the rescaled scan (``_rescaled_scan``): its round-off grows as the block
#: (``B eps``, 2.3e-13 at 1024, relative to the sum of the absolute contributions), its block
#: chain as steps / B (10 blocks for 10 s at 1 ms).
_RESCALED_BLOCK_MAX = 1024
#: ``ln`` of the largest ``|f|^-B`` (and ``|f|^B``) of a rescaled block: e^460 = 1e200 keeps
#: the terms ``f^-(i+1) d_i`` and their sums finite for drives up to 1e100 (x 1024 terms) and
#: the powers ``f^j`` far above the smallest normal number (1e-308): no overflow, no
#: underflow, so the round-off stays ``O(B eps)`` (see ``_rescaled_scan``).
_RESCALE_LOG_BOUND = 460.0


@dataclasses.dataclass(frozen=True)
class Transition:
    """Exact discretisation with first-order hold on the inputs, prepared once per step.

    ``x[k+1] = Phi x[k] + Gamma0 w[k] + Gamma1 w[k+1]`` is exact when ``w`` is linear
    between samples.

    Parameters
    ----------
    dt : float
        The sampling step [s].
    Phi, Gamma0, Gamma1 : ndarray
        Shapes (nx, nx), (nx, nw), (nx, nw).
    """

    dt: float
    Phi: np.ndarray
    Gamma0: np.ndarray
    Gamma1: np.ndarray

    @classmethod
    def first_order_hold(cls, system, dt: float) -> Transition:
        """From one matrix exponential of the augmented system ``[[A, B, 0], [0, 0, I/dt]]``.

        ``system`` has the arrays ``A`` (nx, nx) and ``B`` (nx, nw); ``dt`` is in s.
        """
        nx, nw = system.B.shape
        big = np.zeros((nx + 2 * nw, nx + 2 * nw))
        big[:nx, :nx] = system.A * dt
        big[:nx, nx:nx + nw] = system.B * dt
        big[nx:nx + nw, nx + nw:] = np.eye(nw)
        e = scipy.linalg.expm(big)
        phi, g1, g2 = e[:nx, :nx], e[:nx, nx:nx + nw], e[:nx, nx + nw:]
        return cls(dt, phi, g1 - g2, g2)

    def run(self, x0: np.ndarray, w: np.ndarray) -> np.ndarray:
        """States at every sample, shape (nt, nx), for inputs ``w`` of shape (nt, nw)."""
        step = self.output_step(1)
        return step.states(x0, step.drive(w))

    def output_step(self, substeps: int) -> OutputStep:
        """The recursion over ``substeps`` samples per output step, in modal coordinates of
        ``Phi`` when its eigenvectors are well conditioned, else in the states."""
        lam, vec = np.linalg.eig(self.Phi)
        try:
            inverse = np.linalg.inv(vec)
        except np.linalg.LinAlgError:
            inverse = None
        if inverse is not None and _cond_1(vec, inverse) < MODAL_RECURSION_MAX_COND:
            keep = lam.imag >= 0.0  # LAPACK gives real eigenvalues an exact zero imaginary
            lam, inverse = lam[keep], inverse[keep]
            back = vec[:, keep] * np.where(lam.imag > 0.0, 2.0, 1.0)
            kernel = _kernel(lam, inverse @ self.Gamma0, inverse @ self.Gamma1, substeps)
            return OutputStep(substeps, lam**substeps, kernel, back, inverse)
        # the states themselves: the same kernel with Phi for lam (a product per power)
        powers = [np.eye(len(self.Phi))]
        for _ in range(substeps):
            powers.append(self.Phi @ powers[-1])
        kernel = np.stack([(powers[substeps - 1 - j] @ self.Gamma0 if j < substeps else 0.0)
                           + (powers[substeps - j] @ self.Gamma1 if j > 0 else 0.0)
                           for j in range(substeps + 1)])
        return OutputStep(substeps, powers[substeps], kernel, None, None)

    def _run_loop(self, x0, drive) -> np.ndarray:
        """The plain state loop ``x[k+1] = Phi x[k] + drive[k]`` (a reference for tests)."""
        return _loop(self.Phi, x0, drive)


def output_step(system, dt: float, substeps: int) -> OutputStep:
    """The recursion over ``substeps`` samples of ``dt`` [s] per output step, from ``A``'s own
    eigendecomposition where its eigenvectors are well conditioned.

    ``Phi = V e^(lam dt) V^-1`` shares ``A``'s eigenvectors, and in modal coordinates the
    hold's input matrices are diagonal scalings of ``V^-1 B``: ``Gamma0 = dt (phi1 - phi2)``,
    ``Gamma1 = dt phi2`` with ``phi1(mu) = (e^mu - 1) / mu`` and ``phi2(mu) = (e^mu - 1 -
    mu) / mu^2`` at ``mu = lam dt`` (``phi_functions``). That saves the augmented ``expm`` of
    ``Transition.first_order_hold`` (0.13 s of 1.6 for a 256-mass chain). Otherwise the
    states' recursion of ``Transition.output_step``.

    ``system`` has the arrays ``A`` (nx, nx) and ``B`` (nx, nw).
    """
    lam, vec = np.linalg.eig(system.A)
    try:
        inverse = np.linalg.inv(vec)
    except np.linalg.LinAlgError:
        inverse = None
    if inverse is None or _cond_1(vec, inverse) >= MODAL_RECURSION_MAX_COND:
        return Transition.first_order_hold(system, dt).output_step(substeps)
    keep = lam.imag >= 0.0  # LAPACK gives real eigenvalues an exact zero imaginary part
    lam, inverse = lam[keep], inverse[keep]
    back = vec[:, keep] * np.where(lam.imag > 0.0, 2.0, 1.0)
    factor, phi1, phi2 = phi_functions(lam * dt)
    modal_b = inverse @ system.B
    kernel = _kernel(factor, dt * (phi1 - phi2)[:, None] * modal_b,
                     dt * phi2[:, None] * modal_b, substeps)
    return OutputStep(substeps, factor**substeps, kernel, back, inverse)


#: Below this ``|mu|`` the phi functions are summed as their Taylor series, whose terms after
#: ``_PHI_TERMS`` are below 0.5^20 / 20! = 4e-25 of the first; above it the closed forms lose
#: at most a few eps / |mu|^2 <= 4 x a few eps to cancellation.
_PHI_SERIES_BELOW = 0.5
_PHI_TERMS = 20
#: The series' coefficients: columns 1 / (k + 1)! (phi1) and 1 / (k + 2)! (phi2).
_PHI_SERIES = 1.0 / np.array([[math.factorial(k + 1), math.factorial(k + 2)]
                              for k in range(_PHI_TERMS)], dtype=float)


def phi_functions(mu: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``e^mu``, ``phi1 = (e^mu - 1) / mu`` and ``phi2 = (e^mu - 1 - mu) / mu^2`` per entry
    (complex), without the cancellation of the closed forms at small ``mu``."""
    mu = np.asarray(mu, dtype=complex)
    e = np.exp(mu)
    small = np.abs(mu) < _PHI_SERIES_BELOW
    safe = np.where(small, 1.0, mu)
    phi1 = np.where(small, 0.0, (e - 1.0) / safe)
    phi2 = np.where(small, 0.0, (e - 1.0 - mu) / safe**2)
    if small.any():  # sum_k mu^k / (k + 1)! and / (k + 2)!, the largest term first
        powers = np.vander(mu[small], _PHI_TERMS, increasing=True)
        phi1[small], phi2[small] = (powers @ _PHI_SERIES).T
    return e, phi1, phi2


@dataclasses.dataclass(frozen=True)
class OutputStep:
    """``x`` at every output step from inputs sampled ``substeps`` times per step.

    Parameters
    ----------
    substeps : int
        Input samples per output step [-].
    factor : ndarray
        Modal: ``lam^substeps`` per mode, shape (modes,). States: ``Phi^substeps`` (nx, nx).
    kernel : ndarray, shape (substeps + 1, modes or nx, nw)
        ``C_j``: what the input sample ``j`` of a step adds at its end.
    back, inverse : ndarray or None
        Modal: ``V`` of the kept modes (doubled for a conjugate pair), shape (nx, modes), and
        the kept rows of ``V^-1``, shape (modes, nx). None in the states.

    The products are prepared once, in real arithmetic: a complex (..., modes) array is the
    real (..., 2 modes) array of its (re, im) pairs (numpy's ``view``), so the drive is one
    real product per kernel part and the states one real product of the modal coordinates.
    """

    substeps: int
    factor: np.ndarray
    kernel: np.ndarray
    back: np.ndarray | None
    inverse: np.ndarray | None
    _body: np.ndarray = dataclasses.field(init=False, repr=False)
    _last: np.ndarray = dataclasses.field(init=False, repr=False)
    _back: np.ndarray | None = dataclasses.field(init=False, repr=False)

    def __post_init__(self) -> None:
        s, (size, nw) = self.substeps, self.kernel.shape[1:]
        body = np.ascontiguousarray(self.kernel[:s].transpose(0, 2, 1).reshape(s * nw, size))
        last = np.ascontiguousarray(self.kernel[s].T)
        back = None
        if np.iscomplexobj(self.kernel):  # columns (Re C, Im C) per mode: a real input
            body, last = body.view(float), last.view(float)  # gives (Re, Im) of the drive
        if self.back is not None:  # Re(V z) = Re V Re z - Im V Im z: rows (Re V, -Im V)
            back = np.stack([self.back.real.T, -self.back.imag.T], axis=1)
            back = back.reshape(-1, self.back.shape[0])
        object.__setattr__(self, "_body", body)
        object.__setattr__(self, "_last", last)
        object.__setattr__(self, "_back", back)

    def drive(self, w: np.ndarray) -> np.ndarray:
        """Each step's input term ``sum_j C_j w[k s + j]``, shape (K, modes or nx), for ``w``
        of shape (K s + 1, nw): the samples of K output steps, both ends included."""
        s, nw = self.substeps, self.kernel.shape[2]
        steps = (len(w) - 1) // s
        out = np.matmul(w[:-1].reshape(steps, s * nw), self._body)
        out += w[s::s] @ self._last  # the real input times real (re, im) columns
        return out.view(complex) if np.iscomplexobj(self.kernel) else out

    def states(self, x0: np.ndarray, drive: np.ndarray) -> np.ndarray:
        """States at every output step from ``x0``, shape (K + 1, nx)."""
        if self.back is None:
            return _loop(self.factor, x0, drive)
        z = _scan(self.factor, drive, self.inverse @ x0.astype(complex)).view(float)
        x = np.empty((len(self._back[0]), len(z)))  # transposed: each state's history
        half = len(x) // 2  # in one block of memory (the result is in Fortran order)
        for rows in (slice(0, half), slice(half, None)):  # positions, then velocities
            np.matmul(self._back[:, rows].T, z.T, out=x[rows])  # Re(V z) in real products
        return x.T


def _kernel(lam, p0, p1, substeps: int) -> np.ndarray:
    """``C_j = lam^(s-1-j) P0 + lam^(s-j) P1`` (terms with a negative exponent left out)."""
    power = lam[None, :] ** np.arange(substeps + 1)[:, None]  # (s + 1, modes)
    kernel = np.zeros((substeps + 1, *p0.shape), complex)
    kernel[:substeps] += power[substeps - 1::-1][:, :, None] * p0[None]
    kernel[1:] += power[substeps - 1::-1][:, :, None] * p1[None]
    return kernel


def _scan(factor: np.ndarray, drive: np.ndarray, start: np.ndarray) -> np.ndarray:
    """``z[0] = start``, ``z[k+1] = factor z[k] + drive[k]`` per mode, shape (K + 1, modes).

    Each mode goes by the rescaled scan (``_rescaled_scan``) in the longest block its factor
    allows (``_block_lengths``), the modes too stiff for a block of ``_SCAN_BLOCK`` by the
    doubling scan (``_doubling_scan``).
    """
    lengths = _block_lengths(factor, len(drive))
    kinds = sorted(set(lengths.tolist()))
    if len(kinds) == 1:
        return _scan_one(kinds[0], factor, drive, start)
    out = np.empty((len(drive) + 1, len(factor)), complex)
    for length in kinds:
        modes = np.flatnonzero(lengths == length)
        out[:, modes] = _scan_one(length, factor[modes], drive[:, modes], start[modes])
    return out


def _scan_one(length: int, factor, drive, start) -> np.ndarray:
    if length:
        return _rescaled_scan(factor, drive, start, length)
    return _doubling_scan(factor, drive, start)


def _block_lengths(factor: np.ndarray, steps: int) -> np.ndarray:
    """Per mode: the block of the rescaled scan, 0 for the doubling scan.

    The longest block ``B <= min(steps, _RESCALED_BLOCK_MAX)`` with ``|f|^-B`` and ``|f|^B``
    within ``e^_RESCALE_LOG_BOUND`` (shorter ones in powers of two), or 0 where that is
    shorter than ``_SCAN_BLOCK`` (the block chain would cost more than doubling). A factor
    of 0 counts as the smallest positive number (a decay by e^-745 per step).
    """
    full = min(steps, _RESCALED_BLOCK_MAX)
    rate = np.abs(np.log(np.maximum(np.abs(factor), np.finfo(float).smallest_subnormal)))
    limit = np.divide(_RESCALE_LOG_BOUND, rate, out=np.full(len(rate), np.inf), where=rate > 0)
    shorter = np.exp2(np.floor(np.log2(np.maximum(limit, 1.0))))
    return np.where(limit >= full, full, np.where(shorter >= _SCAN_BLOCK, shorter, 0)).astype(int)


def _rescaled_scan(factor, drive, start, block: int) -> np.ndarray:
    """The scan in blocks of ``block`` steps, each by one cumulative sum.

    Within a block from ``z_0``: ``z_j = f^j (z_0 + sum_{i<j} f^-(i+1) d_i)``, the powers by
    cumulative products of ``1/f`` (``f^j`` their reciprocals, so ``f^-(i+1) f^j`` is
    ``f^(j-i-1)`` to ``O(j eps)``); the block starts by the same recursion over blocks
    (``_block_starts``). ``np.cumsum`` adds in order, so the rounding of ``z_j`` is ``O(j eps)``
    times ``sum_i |f^(j-1-i) d_i|``, whatever ``|f|``: the bound ``|f|^-B <= e^460`` only
    keeps the terms and the powers in range.
    """
    steps, size = drive.shape
    full, tail = divmod(steps, block)
    grow = np.cumprod(np.broadcast_to(1.0 / factor, (block, size)), axis=0)  # f^-(j+1)
    decay = 1.0 / grow  # f^(j+1)
    out = np.empty((steps + 1, size), complex)
    out[0] = start
    body = out[1:full * block + 1].reshape(full, block, size)
    np.multiply(drive[:full * block].reshape(full, block, size), grow, out=body)
    np.cumsum(body, axis=1, out=body)
    starts = _block_starts(decay[-1], body[:, -1], start)
    body += starts[:-1, None]
    body *= decay
    if tail:
        rest = out[full * block + 1:]
        np.multiply(drive[full * block:], grow[:tail], out=rest)
        np.cumsum(rest, axis=0, out=rest)
        rest += starts[-1]
        rest *= decay[:tail]
    return out


def _block_starts(power, sums, start) -> np.ndarray:
    """``s[0] = start``, ``s[k+1] = power (s[k] + sums[k])``: the scan over blocks, shape
    (blocks + 1, modes); step by step up to ``_SCAN_BLOCK`` blocks, else by ``_scan``."""
    if len(sums) > _SCAN_BLOCK:
        return _scan(power, power * sums, start)
    starts = np.empty((len(sums) + 1, len(start)), complex)
    starts[0] = start
    for k, total in enumerate(sums):
        starts[k + 1] = power * (starts[k] + total)
    return starts


def _doubling_scan(factor, drive, start) -> np.ndarray:
    """The scan in blocks of ``_SCAN_BLOCK`` steps: within every block at once by recursive
    doubling (after the pass with shift ``d`` each entry holds the sum over its last ``2 d``
    drives, ``log2`` of the block passes), then each block's start carried into the next.
    Robust for any ``|f|`` (powers only shrink or underflow to 0); it serves the stiff modes.
    """
    steps, size = drive.shape
    b = _SCAN_BLOCK
    blocks = -(-steps // b)
    local = np.zeros((blocks, b, size), complex)
    local.reshape(-1, size)[:steps] = drive
    power, shift = factor.astype(complex), 1
    while shift < b:
        local[:, shift:] += power * local[:, :-shift]
        power, shift = power * power, 2 * shift
    starts = np.empty((blocks + 1, size), complex)
    starts[0] = start
    for k in range(blocks):  # power is factor^b now
        starts[k + 1] = power * starts[k] + local[k, -1]
    local += (factor[None, :] ** np.arange(1, b + 1)[:, None])[None] * starts[:-1, None]
    out = np.empty((steps + 1, size), complex)
    out[0] = start
    out[1:] = local.reshape(-1, size)[:steps]
    return out


def _loop(phi: np.ndarray, x0: np.ndarray, drive: np.ndarray) -> np.ndarray:
    x = np.empty((drive.shape[0] + 1, len(x0)))
    x[0] = x0
    phi_t = phi.T
    for k in range(drive.shape[0]):
        x[k + 1] = x[k] @ phi_t + drive[k]
    return x


def _cond_1(matrix: np.ndarray, inverse: np.ndarray) -> float:
    """The 1-norm condition number from a matrix and its inverse, O(n^2)."""
    return float(np.abs(matrix).sum(axis=0).max() * np.abs(inverse).sum(axis=0).max())
