"""Benchmarks: each compares the harness's way with a baseline, both measured in one run."""

from __future__ import annotations

import dataclasses

__all__ = ["Benchmark"]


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
        return {"seconds": self.seconds, "baseline_seconds": self.baseline_seconds,
                "ratio": self.ratio, "target_ratio": self.target_ratio, "met": self.met,
                "note": self.note}
