"""The kinds of things a model is made of, and the units that go with them."""

from __future__ import annotations

import enum

__all__ = ["MOTION_UNITS", "ROLE_ASSUMPTIONS", "ROLE_UNITS", "BodyKind", "Motion"]


class BodyKind(enum.Enum):
    """What a body is: a point mass (heave only) or a rigid body (heave and pitch)."""

    POINT_MASS = "point_mass"
    RIGID = "rigid"


class Motion(enum.Enum):
    """The motion a free coordinate measures."""

    HEAVE = "heave"
    PITCH = "pitch"


#: The unit of each role a parameter can play; a parameter file must state exactly these.
ROLE_UNITS = {
    "mass": "kg",
    "inertia": "kg m^2",
    "stiffness": "N/m",
    "damping": "N s/m",
    "length": "m",
    "force": "N",
}
#: What is true of a parameter of each role, declared on its sympy symbol (and
#: checked on its value): a stiffness or damping may be zero (an absent spring or damper).
ROLE_ASSUMPTIONS = {
    "mass": {"positive": True},
    "inertia": {"positive": True},
    "stiffness": {"nonnegative": True},
    "damping": {"nonnegative": True},
    "length": {"real": True},
    "force": {"real": True},
}
#: The unit of a free coordinate measuring each motion.
MOTION_UNITS = {Motion.HEAVE: "m", Motion.PITCH: "rad"}
