"""The sweep's accuracy maps draw each row against the tolerance its own verdict used."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np

from harness.check.compare import response_tolerance
from harness.inputs.profiles import Smoothness
from harness.sweep import plots
from harness.sweep.analysis import AccuracyMap, Stability, judged


def _map() -> AccuracyMap:
    """Rows like map-mujoco-rk4.png's: passing errors of 1e-4 .. 3e-3 against their own
    tolerances (1.5e-3 .. 4.4e-3: each road's input and geometry terms in it), one failure, one
    diverged row."""
    error = np.array([1e-4, 1.56e-3, 3e-3, 5e-3, math.inf])
    tolerance = np.array([1.5e-3, 4.4e-3, 3.5e-3, 4e-3, 4e-3])
    return AccuracyMap("mujoco", "rk4", np.array([0.05, 0.1, 0.2, 0.3, 3.0]), error,
                       tolerance, ("pass", "pass", "pass", "fail", "error"),
                       tuple(f"t{k}" for k in range(5)),
                       Stability(0.3, 3.0, 1))


def _drawn(monkeypatch, m: AccuracyMap, tmp_path) -> dict[str, np.ndarray]:
    """The y of every point the PNG draws, by legend label, and the horizontal lines."""
    figures = []
    real = plt.subplots
    monkeypatch.setattr(plots.plt, "subplots", lambda *a, **k: figures.append(real(*a, **k))
                        or figures[-1])
    monkeypatch.setattr(plots.plt, "close", lambda fig: None)
    plots._map(m, tmp_path / "map.png")
    ax = figures[0][1]
    points = {c.get_label(): c.get_offsets()[:, 1] for c in ax.collections}
    lines = [line.get_ydata()[0] for line in ax.lines if len(set(line.get_ydata())) == 1]
    return {**points, "lines": np.array(lines)}


def test_every_pass_point_sits_below_the_line_it_was_judged_by(monkeypatch, tmp_path):
    m = _map()
    drawn = _drawn(monkeypatch, m, tmp_path)
    assert (tmp_path / "map.png").stat().st_size > 0
    assert 1.0 in drawn["lines"]
    passed = next(v for k, v in drawn.items() if k.startswith("pass"))
    failed = next(v for k, v in drawn.items() if k.startswith("fail ("))
    assert len(passed) == 3 and np.all(passed <= 1.0) and np.all(failed > 1.0)
    ratio, drawable = judged(m)
    assert list(drawable) == [True, True, True, True, False]  # the diverged row: a cross


def test_one_bound_for_all_rows_would_put_passing_points_beyond_it():
    """Negative control, the old map: the integrator term of the bound alone, drawn for every
    row, lies below these passing errors; their own tolerances do not."""
    m = _map()
    integrator_only = np.array([response_tolerance("mujoco", "rk4", 1.0, Smoothness.C2,
                                                   float(x)).value for x in m.omega_dt])
    passed = np.array([v == "pass" for v in m.verdict])
    assert np.any(m.error[passed] > integrator_only[passed])
    assert np.all(judged(m)[0][passed] <= 1.0)
