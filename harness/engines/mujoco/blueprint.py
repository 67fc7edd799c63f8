"""What a MuJoCo vehicle is before it is compiled: the spec and its coordinate axes."""

from __future__ import annotations

import dataclasses
import enum

import mujoco
import numpy as np

from harness.engines.mujoco.coordinates import Axis

__all__ = ["ROAD_MASS", "Blueprint", "Gravity"]

#: Mass of each road body [kg]: heavy enough that the tyre forces deflect its prescribed
#: motion by nothing visible (1 kg deflects it visibly; 1e8 gives 4e-5 m/s^2 left alone), and
#: driven with its own acceleration inside the integrator's stages (see ``integrate``).
ROAD_MASS = 1e8


class Gravity(enum.Enum):
    """Whether the built model has gravity (with preloaded springs) or none (unloaded springs)."""

    ON = "on"
    OFF = "off"


@dataclasses.dataclass(frozen=True)
class Blueprint:
    """A MuJoCo spec of a vehicle with the joints of its coordinates and the road drives.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The model, parameter values set; its springs are preloaded by ``compiler`` before
        the model is compiled (``Compiled.blueprint`` holds the preloaded spec).
    coordinates : tuple of Axis
        The joint of each paper coordinate, in the description's order.
    inputs : tuple of Axis
        The road joint of each input, in the description's order.
    drives : tuple of str
        The integrator actuator that drives each road joint, in the order of ``inputs``.
    origin : str
        Where the spec comes from, for messages (``"generated from half_car"``, a file).
    rest : ndarray, shape (nq,), optional
        The static equilibrium ``qpos`` [m, rad] MuJoCo reaches when the description gives its
        free lengths (``compiler``), which the coordinate map measures from; None: the
        described pose ``qpos0``.
    """

    spec: mujoco.MjSpec
    coordinates: tuple[Axis, ...]
    inputs: tuple[Axis, ...]
    drives: tuple[str, ...]
    origin: str
    rest: np.ndarray | None = None
