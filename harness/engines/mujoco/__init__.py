"""The vehicle in MuJoCo, behind the ``Engine`` interface.

- ``coordinates``: the one mapping between MuJoCo's joints and the paper's coordinates;
- ``parts``: the MuJoCo spec of any vehicle description, part by part (``MjSpec``);
- ``anchor``: the hand-written half car, the independent check of ``parts``;
- ``compiler``: either compiled at its static equilibrium (MuJoCo's own statics), MJCF export;
- ``linearise``: M, K, S, G, H by central differences of MuJoCo's inverse dynamics;
- ``integrate``: the response to a prescribed road with one of MuJoCo's integrators;
- ``diagnostics``: MuJoCo's own derivatives (``mjd_inverseFD``, ``qacc``) for the tests.

``ENGINE`` is the object the registry in ``harness.engines`` hands out.
"""

from __future__ import annotations

from harness.engines.adapter import EngineAdapter
from harness.engines.axis import Axis
from harness.engines.mujoco.anchor import COORDINATES, INPUTS, MJCF_PATH, mjcf_file
from harness.engines.mujoco.blueprint import Gravity
from harness.engines.mujoco.compiler import build, compiled, export_xml
from harness.engines.mujoco.coordinates import CoordinateMap
from harness.engines.mujoco.integrate import Integrator, simulate
from harness.engines.mujoco.linearise import FD_STEP, matrices

__all__ = ["COORDINATES", "ENGINE", "FD_STEP", "INPUTS", "MJCF_PATH", "Axis", "CoordinateMap",
           "Gravity", "Integrator", "build", "compiled", "export_xml", "matrices",
           "mjcf_file", "simulate"]


ENGINE = EngineAdapter("mujoco", Integrator, Integrator.RK4, build, matrices, simulate)
