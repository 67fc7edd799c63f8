"""The key metrics of a run: the few numbers the history follows from run to run.

Read from the comparison results (never recomputed): the worst error of every check and the
observed order of every convergence study, each with the tolerance its check judged it by.
"""

from __future__ import annotations

from harness.check.tolerances import MODAL_TOLERANCES
from harness.nightly.pipeline import RunResult

__all__ = ["ORDER_PREFIX", "key_metrics", "key_tolerances"]

#: Key metrics under this prefix are observed orders, not errors: drift does not follow them.
ORDER_PREFIX = "order/"


def key_metrics(result: RunResult) -> dict[str, float]:
    """``{"matrices/<source>": worst, "modes/<source>/frequency": ..,
    "response/<scenario>/<source>": worst, "order/<source>/<integrator>": order}``."""
    out: dict[str, float] = {}
    for c in result.matrix_checks:
        out[f"matrices/{c.source}"] = c.worst
    for c in result.modal_checks:
        out[f"modes/{c.source}/frequency"] = max(c.frequency_errors)
    for s in result.scenarios:
        for c in s.comparisons:
            out[f"response/{s.name}/{c.source}"] = c.worst
    for c in result.convergence:
        out[f"{ORDER_PREFIX}{c.source}/{c.integrator}"] = c.order
    return out


def key_tolerances(result: RunResult) -> dict[str, float | None]:
    """How far each key metric may move, by the tolerance its own check uses.

    An error's tolerance is its check's (an informative comparison has none: None). An
    observed order's is the half-width of the range its integrator must show: a change by
    more than that carries an order from one end of its accepted range past the other.
    """
    out: dict[str, float | None] = {}
    for c in result.matrix_checks:
        out[f"matrices/{c.source}"] = c.tolerance.value
    for c in result.modal_checks:
        out[f"modes/{c.source}/frequency"] = MODAL_TOLERANCES["frequency"].value
    for s in result.scenarios:
        for c in s.comparisons:
            out[f"response/{s.name}/{c.source}"] = c.tolerance.value if c.tolerance else None
    for c in result.convergence_checks:
        out[f"{ORDER_PREFIX}{c.source}/{c.integrator}"] = (c.expected.high
                                                            - c.expected.low) / 2.0
    return out
