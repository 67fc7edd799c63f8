"""The key metrics of a run: the few numbers the history follows from run to run.

Read from the comparison results (never recomputed): the worst error of every check and the
observed order of every convergence study.
"""

from __future__ import annotations

from harness.nightly.pipeline import RunResult

__all__ = ["ORDER_PREFIX", "key_metrics"]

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
