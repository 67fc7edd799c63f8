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

import mujoco

from harness.analysis.response import Response
from harness.engines.mujoco.anchor import COORDINATES, INPUTS, MJCF_PATH, mjcf_file
from harness.engines.mujoco.blueprint import Gravity
from harness.engines.mujoco.compiler import build, compiled, export_xml
from harness.engines.mujoco.coordinates import Axis, CoordinateMap
from harness.engines.mujoco.integrate import Integrator, simulate
from harness.engines.mujoco.linearise import FD_STEP, matrices
from harness.equations.matrices import Matrices
from harness.inputs.excitation import Excitation
from harness.model.description import Model

__all__ = ["COORDINATES", "ENGINE", "FD_STEP", "INPUTS", "MJCF_PATH", "Axis", "CoordinateMap",
           "Gravity", "Integrator", "MujocoEngine", "build", "compiled", "export_xml", "matrices",
           "mjcf_file", "simulate"]


class MujocoEngine:
    """MuJoCo as an ``Engine``: build, matrices and simulate of this package."""

    name = "mujoco"
    Integrator = Integrator
    default_integrator = Integrator.RK4

    def build(self, model: Model) -> mujoco.MjModel:
        """The compiled MuJoCo model of ``model`` at its static equilibrium."""
        return build(model)

    def matrices(self, model: Model) -> Matrices:
        """M, K, S, G, H in the paper's coordinates from MuJoCo's inverse dynamics."""
        return matrices(model)

    def simulate(self, model: Model, excitation: Excitation, *, t_end: float, dt: float,
                 integrator: Integrator | str | None = None) -> Response:
        """The response on the grid ``t = k dt`` [s] up to ``t_end`` [s]."""
        return simulate(model, excitation, t_end=t_end, dt=dt,
                        integrator=self.default_integrator if integrator is None else integrator)


ENGINE = MujocoEngine()
