"""What a benchmark returns, and how its times are taken: the leaf every benchmark imports.

Every benchmark compares the harness's way with a baseline measured in the same run and
returns a ``Benchmark`` with both times and the ratio it aims to stay under. Nothing here is a
timed test: the numbers are printed (``crosscheck bench``) and go in the README beside the
command that measured them.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

__all__ = ["Benchmark", "best", "interleaved"]


@dataclasses.dataclass(frozen=True)
class Benchmark:
    """One benchmark's result.

    Parameters
    ----------
    name : str
        ``"mujoco-step"``, ``"exudyn-step"``, ``"linear-response"``, ...
    seconds : float
        Time of the harness's way [s] (per step where the name says so).
    baseline_seconds : float
        Time of the baseline it is compared with, measured in the same run [s].
    target_ratio : float
        The ratio ``seconds / baseline_seconds`` the benchmark aims to stay under.
    note : str
        What was measured (model, steps, repetitions).
    """

    name: str
    seconds: float
    baseline_seconds: float
    target_ratio: float
    note: str = ""

    @property
    def ratio(self) -> float:
        return self.seconds / self.baseline_seconds

    @property
    def met(self) -> bool:
        return self.ratio <= self.target_ratio

    def to_json(self) -> dict:
        return {"name": self.name, "seconds": self.seconds,
                "baseline_seconds": self.baseline_seconds, "ratio": self.ratio,
                "target_ratio": self.target_ratio, "met": self.met, "note": self.note}

    @classmethod
    def from_json(cls, data: dict) -> Benchmark:
        return cls(data["name"], data["seconds"], data["baseline_seconds"],
                   data["target_ratio"], data.get("note", ""))


def best(action: Callable[[], object], repeat: int = 5) -> float:
    """The fastest of ``repeat`` runs of ``action`` [s]."""
    fastest = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        action()
        fastest = min(fastest, time.perf_counter() - start)
    return fastest


def interleaved(first: Callable[[], object], second: Callable[[], object],
                repeat: int) -> tuple[float, float]:
    """The fastest of ``repeat`` runs of each [s], alternating, so that drifts of a shared
    machine's load hit both alike."""
    best_first, best_second = math.inf, math.inf
    for _ in range(repeat):
        best_first = min(best_first, best(first, 1))
        best_second = min(best_second, best(second, 1))
    return best_first, best_second
