"""The one rule for how a point on a body moves: heave plus offset times pitch.

A point at offset ``x`` [m] along the body from its reference point moves vertically by
``z + x * theta`` for heave ``z`` [m] and pitch ``theta`` [rad] (positive pitch raises points at
positive x: the paper's ``y1 = q3 - b1 q4`` with the front axle at ``x = -b1``). The same rule
holds for rates and accelerations, and for numbers, numpy arrays and sympy expressions alike.
A point mass has no pitch (``pitch=None``).
"""

from __future__ import annotations

from collections.abc import Callable

from harness.model.kinds import Motion

__all__ = ["body_point_motion", "point_motion"]


def point_motion(heave, x, pitch=None):
    """Vertical motion of the point at offset ``x`` of a body.

    Parameters
    ----------
    heave : float, array or sympy expression
        The body's heave (or its rate or acceleration) [m, m/s, m/s^2].
    x : float or sympy expression
        The point's offset along the body from the body's reference point [m].
    pitch : float, array or sympy expression, optional
        The body's pitch (or its rate or acceleration) [rad, rad/s, rad/s^2]; None for a point
        mass, which cannot pitch.

    Returns
    -------
    The vertical motion [m, m/s, m/s^2], of the type of the inputs.
    """
    if pitch is None:
        return heave
    return heave + x * pitch


def body_point_motion(model, body: str, x, coordinate: Callable[[int], object]):
    """Vertical motion of the point at offset ``x`` [m] of ``body`` of ``model``.

    Parameters
    ----------
    model : harness.model.description.Model
        The description; it says which coordinates move the body.
    body : str
        The body's name.
    x : float or sympy expression
        The point's offset from the body's reference point [m].
    coordinate : callable
        ``coordinate(j)``: the motion of free coordinate ``j`` (a number, an array column or an
        expression) [m or rad, and their rates].
    """
    pitch = model.coordinate_index(body, Motion.PITCH)
    return point_motion(coordinate(model.coordinate_index(body, Motion.HEAVE)), x,
                        None if pitch is None else coordinate(pitch))
