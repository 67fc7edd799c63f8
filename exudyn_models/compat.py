"""What differs between the Exudyn releases the adapter supports, in one place.

Beside the parts (it imports Exudyn and nothing of the harness), so that ``exudyn_models``
can use it as well as the adapter (``harness.engines.exudyn``):

- ``mass_parameters``: the inertia parameters of ``ObjectMassPoint2D`` / ``ObjectRigidBody2D``
  are ``mass`` and ``inertia`` in newer releases, ``physicsMass`` and ``physicsInertia``
  before (the newer ones still take the old names, deprecated);
- ``set_console_output``: ``exudyn.config.printToConsole`` (readable) in newer releases; before,
  only ``exudyn.SetWriteToConsole``, with no getter (the state is then tracked here);
- ``set_setting``: ``SimulationSettings`` grouped the solution and display options anew
  (``solution.file.write``, ``solution.sensors.*``, ``show.*``,
  ``timeIntegration.realtime.active``); older releases have only the flat names
  (``solutionSettings.writeSolutionToFile``, ``displayStatistics``, ...), which the newer ones
  keep as deprecated aliases;
- ``symbolic_offset``: whether a ``CoordinateConstraint``'s offset function can be a symbolic
  user function. ``offsetUserFunction`` can in every supported release;
  ``offsetUserFunction_t`` only from 1.13 on (1.9.0 and 1.11.0 refuse it: "not available as
  symbolic user function"), so before, the road rate is prescribed by a Python function.
"""

from __future__ import annotations

import inspect
import re

import exudyn as exu
import exudyn.itemInterface as eii

__all__ = ["VERSION", "mass_parameters", "set_console_output", "set_setting",
           "symbolic_offset"]


def _version(text: str) -> tuple[int, ...]:
    """``"3.2.4"`` -> (3, 2, 4); suffixes such as ``rc1`` or ``.dev0`` are ignored."""
    return tuple(int(part) for part in re.findall(r"\d+", text)[:3])


#: The installed Exudyn release, e.g. (1, 13, 6).
VERSION = _version(exu.__version__)

_SHORT_NAMES = "mass" in inspect.signature(eii.ObjectMassPoint2D.__init__).parameters


def mass_parameters(mass: float, inertia: float | None = None) -> dict[str, float]:
    """Keyword arguments of a planar body's mass [kg] (and inertia [kg m^2]) for this release."""
    if _SHORT_NAMES:
        out = {"mass": mass}
        if inertia is not None:
            out["inertia"] = inertia
    else:
        out = {"physicsMass": mass}
        if inertia is not None:
            out["physicsInertia"] = inertia
    return out


#: What ``set_console_output`` last set, where Exudyn cannot be asked (its default: on).
_console = [True]


def set_console_output(on: bool) -> bool:
    """Switch Exudyn's console output on or off; returns whether it was on before."""
    config = getattr(exu, "config", None)
    if config is not None and hasattr(config, "printToConsole"):
        before = bool(config.printToConsole)
        config.printToConsole = on
        return before
    before, _console[0] = _console[0], bool(on)
    exu.SetWriteToConsole(bool(on))
    return before


#: The flat name, in the releases before the regrouping, of each regrouped setting.
_FLAT_SETTINGS = {
    "solution.file.write": "solutionSettings.writeSolutionToFile",
    "solution.sensors.active": "solutionSettings.sensorsStoreAndWriteFiles",
    "solution.sensors.writePeriod": "solutionSettings.sensorsWritePeriod",
    "show.computationTime": "displayComputationTime",
    "show.statistics": "displayStatistics",
    "show.globalTimers": "displayGlobalTimers",
    "timeIntegration.realtime.active": "timeIntegration.simulateInRealtime",
}


def _has_path(item, path: list[str]) -> bool:
    for name in path:
        if not hasattr(item, name):
            return False
        item = getattr(item, name)
    return True


def set_setting(settings: exu.SimulationSettings, path: str, value) -> None:
    """Set the option ``path`` (the newer dotted name, e.g. ``"show.statistics"``)."""
    names = path.split(".")
    if not _has_path(settings, names) and path in _FLAT_SETTINGS:
        names = _FLAT_SETTINGS[path].split(".")
    target = settings
    for name in names[:-1]:
        target = getattr(target, name)
    setattr(target, names[-1], value)


def symbolic_offset(field: str) -> bool:
    """Whether ``CoordinateConstraint.<field>`` takes a symbolic user function here."""
    return field != "offsetUserFunction_t" or VERSION >= (1, 13)
