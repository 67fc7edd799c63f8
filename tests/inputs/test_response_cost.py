"""The road table of the response-cost benchmark: its own samples at its own grid, exactly what
interpolation gives there; interpolation anywhere else."""

from __future__ import annotations

import numpy as np
import pytest

from harness.analysis.benchmark import _table
from harness.inputs.scenarios import get_scenario
from harness.model.zoo import load_vehicle


@pytest.fixture(scope="module")
def road():
    return get_scenario("iso-d-10").excitation(load_vehicle())


def _interpolated(road, grid, times):
    sample = road(grid)
    return np.stack([np.interp(times, grid, c) for c in sample.u.T], axis=1)


def test_table_at_its_grid_gives_what_interpolation_gives(road):
    grid = np.arange(2_001) * 1e-3
    table = _table(road, grid)
    np.testing.assert_array_equal(table(grid.copy()).u, _interpolated(road, grid, grid))


def test_table_off_its_grid_interpolates(road):
    """Negative control of the shortcut: half a step off the grid is no sample of it."""
    grid = np.arange(2_001) * 1e-3
    table, off = _table(road, grid), grid[:-1] + 5e-4
    np.testing.assert_array_equal(table(off).u, _interpolated(road, grid, off))
    assert not np.array_equal(table(off).u, road(grid).u[:-1])
