"""The exact first-order-hold discretisation of ``x' = A x + B w`` and its recursion, run at the
output step however finely the input is sampled.

With ``h`` the input's sampling step, ``x[i+1] = Phi x[i] + Gamma0 w[i] + Gamma1 w[i+1]`` is
exact when ``w`` is linear between samples. In the modal coordinates of ``Phi`` (eigenvalues
``lam``, ``z = V^-1 x``) each mode is one first-order recursion; over ``s`` samples per output
step it is ``z[k+1] = lam^s z[k] + sum_j C_j w[k s + j]`` with ``C_j = lam^(s-1-j) V^-1 Gamma0 +
lam^(s-j) V^-1 Gamma1`` (each term where its exponent is >= 0). So the input goes straight to
modal coordinates, O(nw) per sample per mode, in real products; the recursion runs once per
output step, O(1) per mode, as a blocked scan; and the states come back at the output step
only, O(nx) per mode. One mode stands for each conjugate pair (the input and the start are
real, so the partner's coordinate is the conjugate): ``x = sum_real v z + 2 Re sum_upper v z``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.linalg

__all__ = ["MODAL_RECURSION_MAX_COND", "OutputStep", "Transition"]

#: Largest (1-norm) condition number of Phi's eigenvector basis for the modal recursion: its
#: round-off is cond * eps (1e-8 at most), far below any integrator error it is compared with.
MODAL_RECURSION_MAX_COND = 1e8
#: Output steps per block of the scan (``_scan``), a power of two: log2 of it vector passes
#: per block, and one vector operation to chain each block to the next.
_SCAN_BLOCK = 64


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
    """

    substeps: int
    factor: np.ndarray
    kernel: np.ndarray
    back: np.ndarray | None
    inverse: np.ndarray | None

    def drive(self, w: np.ndarray) -> np.ndarray:
        """Each step's input term ``sum_j C_j w[k s + j]``, shape (K, modes or nx), for ``w``
        of shape (K s + 1, nw): the samples of K output steps, both ends included."""
        s, (size, nw) = self.substeps, self.kernel.shape[1:]
        steps = (len(w) - 1) // s
        body = w[:-1].reshape(steps, s * nw)
        flat = self.kernel[:s].transpose(0, 2, 1).reshape(s * nw, size)
        last = self.kernel[s].T
        if np.iscomplexobj(self.kernel):  # real products: the input is real
            real = body @ flat.real + w[s::s] @ last.real
            return real + 1j * (body @ flat.imag + w[s::s] @ last.imag)
        return body @ flat + w[s::s] @ last

    def states(self, x0: np.ndarray, drive: np.ndarray) -> np.ndarray:
        """States at every output step from ``x0``, shape (K + 1, nx)."""
        if self.back is None:
            return _loop(self.factor, x0, drive)
        z = _scan(self.factor, drive, self.inverse @ x0.astype(complex))
        return z.real @ self.back.real.T - z.imag @ self.back.imag.T  # Re(V z), real products


def _kernel(lam, p0, p1, substeps: int) -> np.ndarray:
    """``C_j = lam^(s-1-j) P0 + lam^(s-j) P1`` (terms with a negative exponent left out)."""
    power = lam[None, :] ** np.arange(substeps + 1)[:, None]  # (s + 1, modes)
    kernel = np.zeros((substeps + 1, *p0.shape), complex)
    kernel[:substeps] += power[substeps - 1::-1][:, :, None] * p0[None]
    kernel[1:] += power[substeps - 1::-1][:, :, None] * p1[None]
    return kernel


def _scan(factor: np.ndarray, drive: np.ndarray, start: np.ndarray) -> np.ndarray:
    """``z[0] = start``, ``z[k+1] = factor z[k] + drive[k]`` per mode, shape (K + 1, modes).

    In blocks of ``_SCAN_BLOCK`` steps: within every block at once by recursive doubling
    (after the pass with shift ``d`` each entry holds the sum over its last ``2 d`` drives,
    ``log2`` of the block passes), then each block's start carried into the next.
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
