"""PNG plots: a readable history (integer runs, drift highlighted, legend outside the data)."""

from __future__ import annotations

import types
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

from harness.nightly import plots

RUNS = [{"run_id": f"r{k}", "metrics": {"matrices/mujoco": 3e-11, "matrices/newton": 0.0,
                                         "response/bump-10/mujoco": 1e-3,
                                         "order/mujoco/rk4": 3.9}} for k in range(4)]
NOW = {"matrices/mujoco": 3e-11, "matrices/newton": 0.0, "response/bump-10/mujoco": 3.2e-3,
       "order/mujoco/rk4": 3.9}


@pytest.fixture
def figures(monkeypatch):
    """The figures the plots would save, kept open for the test to read."""
    kept = []
    monkeypatch.setattr(plots, "_save", lambda fig, out, name: kept.append(fig) or name)
    yield kept
    for fig in kept:
        plt.close(fig)


def _history(drifted):
    result = types.SimpleNamespace(run_id="now")
    return plots._history(result, RUNS, NOW, drifted, out=None)


def test_history_highlights_drift_with_integer_runs_and_an_outside_legend(figures):
    _history([{"metric": "response/bump-10/mujoco", "factor": 3.2}])
    fig = figures[0]
    ax = fig.axes[0]
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "DRIFT x3.2: response/bump-10/mujoco" in labels
    assert not any(name.startswith("order/") for name in labels)  # orders are not errors
    fig.canvas.draw()
    ticks = ax.get_xticks()
    assert all(float(t).is_integer() for t in ticks)
    legend = fig.legends[0].get_window_extent()
    assert legend.x0 >= ax.get_window_extent().x1  # beside the axes, not over the data
    newton = next(line for line in ax.lines if line.get_label() == "matrices/newton")
    assert min(newton.get_ydata()) == plots.HISTORY_FLOOR  # an exact 0 stays visible


def test_negative_control_no_drift_no_highlight(figures):
    _history([])
    labels = [t.get_text() for t in figures[0].legends[0].get_texts()]
    assert not any(label.startswith("DRIFT") for label in labels)


def test_a_failing_png_writer_leaves_no_file_under_either_name(tmp_path, monkeypatch):
    """A PNG whose writing fails (a full disk) leaves neither a partial file nor the real name;
    the control: a writer that succeeds leaves exactly the real name."""
    import errno

    fig = plt.figure()
    assert plots._write_png(fig, tmp_path, "ok.png") == "ok.png"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.png"]

    def full(self, path, **kwargs):
        Path(path).write_bytes(b"\x89PNG half")
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(type(fig), "savefig", full)
    with pytest.raises(OSError, match="No space"):
        plots._write_png(fig, tmp_path, "broken.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ok.png"]
    plt.close(fig)
