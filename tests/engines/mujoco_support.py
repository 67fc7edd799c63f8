"""Shared by the MuJoCo tests: named tolerances, the half-car fixtures, the matrix
assertion and a smooth road.

Not a test module; ``tests/test_mujoco_*.py`` import from it.
"""

from __future__ import annotations

import numpy as np
import pytest

from harness.check.compare import Tolerance
from harness.equations.deformation import assemble
from harness.inputs.excitation import Excitation, InputSample
from harness.model.zoo import load_vehicle
from harness.testing import assert_close

MASS = Tolerance("MASS_RTOL", 1e-14, "M is read from mj_fullM, no differencing: the same "
                 "float64 sums as the assembler (measured 0)")
MATRIX = Tolerance("MATRIX_RTOL", 1e-8, "central differences at FD_STEP: truncation (sin of "
                   "the pitch) ~4e-11, round-off of the kN preloads over the step ~1e-11 "
                   "(measured 3.5e-11 worst, S); the ceiling the issue allows")
EXPORTED_QACC = Tolerance("EXPORTED_QACC_ATOL", 1e-2, "MjSpec.to_xml writes springlengths to "
                          "6 digits: up to 5e-7 m times c / m = 2e5 / 40 s^-2 gives 2.5e-3 "
                          "m/s^2 (measured 2.9e-3 worst, tractor_semitrailer)")
EXACT = Tolerance("EXACT", 0.0, "a copy or a map of the same numbers: no arithmetic")


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("half_car")


@pytest.fixture(scope="module")
def reference(vehicle):
    return assemble(vehicle)



def assert_matrices(ours, reference, label: str) -> None:
    assert_close(f"{label} M", ours.M, reference.M, MASS)
    for name in ("K", "S", "G", "H"):
        assert_close(f"{label} {name}", ours.matrix(name), reference.matrix(name), MATRIX)


#: The frequency of ``smooth_road``'s (1 - cos)^2 [rad/s]: 2 Hz.
SMOOTH_ROAD_OMEGA = 2.0 * np.pi * 2.0


def smooth_road(amplitude: float, inputs=("u1", "u2"), delay: float = 0.25) -> Excitation:
    """A C-infinity-at-start road: amplitude (1 - cos)^2 / 4 at 2 Hz, each wheel ``delay`` [s]
    after the one before it [m]."""
    omega = SMOOTH_ROAD_OMEGA

    def function(t: np.ndarray) -> InputSample:
        phase = omega * (t[:, None] - delay * np.arange(len(inputs)))
        on = phase > 0.0
        c, s = np.cos(phase), np.sin(phase)
        u = amplitude * (1.0 - c) ** 2 / 4.0
        ud = amplitude * omega * (1.0 - c) * s / 2.0
        udd = amplitude * omega**2 * (s * s + (1.0 - c) * c) / 2.0
        return InputSample(*(np.where(on, x, 0.0) for x in (u, ud, udd)))
    return Excitation(tuple(inputs), function, f"smooth {amplitude} m")
