"""Shared fixtures: the model zoo the tests reuse."""

import pytest

from harness.model.zoo import chain_model, load_vehicle, vehicle_names


def zoo():
    """Every shipped vehicle plus degenerate chains (one DOF; no damping)."""
    return [load_vehicle(n) for n in vehicle_names()] + [chain_model(1),
                                                         chain_model(3, damping=False)]


@pytest.fixture(params=[m.name for m in zoo()])
def any_model(request):
    return {m.name: m for m in zoo()}[request.param]


@pytest.fixture
def half_car():
    return load_vehicle("half_car")
