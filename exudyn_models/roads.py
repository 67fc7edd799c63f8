"""Road inputs of an Exudyn model: sampled tables prescribed through user functions.

Road inputs come as samples on a uniform time grid (``RoadTable``), interpolated linearly, and
prescribe the offset (and offset rate) of the ``CoordinateConstraint`` that holds each road
node's vertical coordinate. With Exudyn's symbolic user functions the table's breakpoints become
an expression tree (a balanced search over the intervals), evaluated in C++ with no Python in
the step loop; Python user functions doing the same look-up are the alternative, cheaper for
long tables whose recording would cost more than it saves (``RoadFunctions.AUTO`` picks).
"""

from __future__ import annotations

import dataclasses
import enum
from collections.abc import Callable

import exudyn as exu
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction

from exudyn_models import compat

__all__ = ["BREAKPOINT_RTOL", "SYMBOLIC_BREAKPOINTS_PER_STEP", "RoadFunctions", "RoadTable",
           "breakpoints", "drive_road"]


class RoadFunctions(enum.Enum):
    """How the road constraints evaluate their prescribed offsets."""

    #: Exudyn's symbolic user functions: expression trees evaluated in C++.
    SYMBOLIC = "symbolic"
    #: Python user functions, called from the step loop.
    PYTHON = "python"
    #: Whichever costs less for the table (see ``SYMBOLIC_BREAKPOINTS_PER_STEP``).
    AUTO = "auto"


@dataclasses.dataclass(frozen=True)
class RoadTable:
    """Road displacement and rate under each tyre, sampled at ``t = k * dt``, k = 0..nt-1.

    Parameters
    ----------
    dt : float
        Sample spacing [s].
    u : ndarray, shape (nt, m)
        Road displacement under each tyre [m] (positive up), one column per road input.
    ud : ndarray, shape (nt, m)
        Their rates [m/s].
    """

    dt: float
    u: np.ndarray
    ud: np.ndarray

    def __post_init__(self) -> None:
        for name in ("u", "ud"):
            value = np.array(getattr(self, name), dtype=float)
            if value.ndim != 2 or value.shape[1] < 1 or value.shape[0] < 2:
                raise ValueError(f"RoadTable.{name} must be (nt >= 2, m >= 1), got {value.shape}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if self.u.shape != self.ud.shape:
            raise ValueError(f"RoadTable: u {self.u.shape} and ud {self.ud.shape} differ")
        if not self.dt > 0.0:
            raise ValueError(f"RoadTable.dt must be positive, got {self.dt!r}")


# -- road functions -----------------------------------------------------------------------
#: Symbolic tables pay when the four tables together have fewer breakpoints than this
#: fraction of the steps: recording a table costs per breakpoint, Python offset functions
#: cost per step (the README's "Speed thresholds" gives the timings this follows from).
SYMBOLIC_BREAKPOINTS_PER_STEP = 0.25
#: A table is thinned to its breakpoints only if linear interpolation between them reproduces
#: every sample to this fraction of the table's largest magnitude (round-off only).
BREAKPOINT_RTOL = 1.0e-13


def breakpoints(samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The samples a piecewise-linear table needs: its ends and where its slope changes.

    Parameters
    ----------
    samples : ndarray, shape (nt,)
        Values at ``t = k dt`` [any unit].

    Returns
    -------
    index, value : ndarray, shape (nb,)
        The kept sample numbers ``k`` (ascending, first and last included) and their values;
        all samples if thinning would change any of them by more than ``BREAKPOINT_RTOL``.
    """
    samples = np.asarray(samples, dtype=float)
    k = np.arange(len(samples))
    scale = float(np.max(np.abs(samples), initial=0.0))
    bend = np.abs(np.diff(samples, 2)) > BREAKPOINT_RTOL * scale
    keep = np.concatenate([[0], 1 + np.flatnonzero(bend), [len(samples) - 1]])
    if np.max(np.abs(np.interp(k, keep, samples[keep]) - samples)) > BREAKPOINT_RTOL * scale:
        keep = k
    return keep, samples[keep]


def _resolve(how: RoadFunctions, road: RoadTable, columns) -> RoadFunctions:
    if how is not RoadFunctions.AUTO:
        return how
    count = sum(len(breakpoints(table[:, j])[0]) for table in (road.u, road.ud)
                for j in columns)
    steps = len(road.u) - 1
    return (RoadFunctions.SYMBOLIC if count <= SYMBOLIC_BREAKPOINTS_PER_STEP * steps
            else RoadFunctions.PYTHON)


def drive_road(mbs: exu.MainSystem, road: RoadTable, constraints, how: RoadFunctions,
               columns=None) -> tuple:
    """Prescribe each road constraint's offset and rate from one column of ``road``.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    road : RoadTable
    constraints : sequence of exudyn.ObjectIndex
        ``CoordinateConstraint`` items holding a road node's vertical coordinate.
    how : RoadFunctions
    columns : sequence of int, optional
        The table column of each constraint (default: 0, 1, ... in order).

    Returns
    -------
    tuple
        The symbolic user-function objects, which must live as long as ``mbs``.
    """
    columns = list(range(len(constraints))) if columns is None else list(columns)
    how = _resolve(how, road, sorted(set(columns)))
    keep = []
    for column, constraint in zip(columns, constraints, strict=True):
        for field, samples in (("offsetUserFunction", road.u[:, column]),
                               ("offsetUserFunction_t", road.ud[:, column])):
            if how is RoadFunctions.SYMBOLIC and compat.symbolic_offset(field):
                function = CreateSymbolicUserFunction(
                    mbs, _symbolic_table(road.dt, samples), field, constraint)
                keep.append(function)
            else:
                function = _python_table(road.dt, samples)
            mbs.SetObjectParameter(constraint, field, function)
    return tuple(keep)


def _python_table(dt: float, samples: np.ndarray) -> Callable:
    """A Python offset function: linear interpolation in ``samples`` spaced ``dt`` [s]."""
    values = [float(v) for v in samples]
    last = len(values) - 1
    rate = 1.0 / dt

    def offset(mbs, t, itemNumber, lOffset):  # noqa: N803 (Exudyn's argument names)
        s = t * rate
        i = int(s)
        if i >= last:
            return values[last]
        if i < 0:
            return values[0]
        return values[i] + (s - i) * (values[i + 1] - values[i])

    return offset


def _symbolic_table(dt: float, samples: np.ndarray) -> Callable:
    """A function to record as a symbolic offset: the look-up of ``_python_table``.

    The table's ``breakpoints`` become a balanced tree of ``IfThenElse`` over the intervals
    (Exudyn evaluates only the branch taken: about log2(nb) comparisons per call), a linear
    interpolant ``a + b s`` in each leaf (``s = t / dt``), the end values held outside.
    """
    esym = exu.symbolic
    index, value = breakpoints(samples)
    slope = np.diff(value) / np.diff(index)
    intercept = value[:-1] - slope * index[:-1]

    def tree(s, lo: int, hi: int):  # intervals lo..hi-1; interval j is [index[j], index[j+1])
        if hi - lo == 1:
            return esym.Real(float(intercept[lo])) + esym.Real(float(slope[lo])) * s
        mid = (lo + hi) // 2
        return esym.IfThenElse(s < esym.Real(float(index[mid])), tree(s, lo, mid),
                               tree(s, mid, hi))

    def offset(mbs, t, itemNumber, lOffset):  # noqa: N803 (Exudyn's argument names)
        s = t * esym.Real(1.0 / dt)
        inside = tree(s, 0, len(index) - 1)
        return esym.IfThenElse(s < esym.Real(0.0), esym.Real(float(value[0])),
                               esym.IfThenElse(s < esym.Real(float(index[-1])), inside,
                                               esym.Real(float(value[-1]))))

    return offset


