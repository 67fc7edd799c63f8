"""One paper coordinate as one engine joint, shared by the engines' coordinate maps."""

from __future__ import annotations

import dataclasses

__all__ = ["Axis"]


@dataclasses.dataclass(frozen=True)
class Axis:
    """One paper coordinate (or road input) as one single-DOF engine joint.

    ``paper = sign * joint`` (MuJoCo: ``sign * (qpos - qpos0)``, from its reference pose),
    the same for positions, velocities, accelerations and generalized forces. Whoever builds
    an engine's model writes the axes down once; the engine's ``CoordinateMap`` resolves them
    to addresses.

    Parameters
    ----------
    paper : str
        The description's name (``q1`` .. ``q4``, ``u1``, ``u2``, ...).
    joint : str
        The engine's joint (a slide or prismatic joint [m], a hinge or revolute joint [rad]).
    sign : float
        +1 or -1 [-].
    """

    paper: str
    joint: str
    sign: float
