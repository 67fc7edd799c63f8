"""Shared fixtures (the model zoo the tests reuse) and the meaning of the ``crosscheck`` marker.

A test that compares an engine or a derivation with the assembler is marked
``@pytest.mark.crosscheck``, or carries ``crosscheck`` in its name; the hook below gives every
test named so the marker too, so that ``pytest -m crosscheck`` and ``pytest -k crosscheck``
select the same tests (a marker's name is one of its test's keywords). A test that is not a
cross-check must therefore not be named one.
"""

from pathlib import Path

import pytest

from harness.model.zoo import chain_model, load_vehicle, vehicle_names

#: The marker and the word that select the cross-checks.
CROSSCHECK = "crosscheck"
#: The marker of the engines' own tests (the files in ``tests/engines/``), which CI also runs
#: at the engines' oldest supported releases (``python -m harness.releases.oldest``).
ENGINE = "engine"
#: The folder of the engines' adapter tests.
ENGINE_FOLDER = Path(__file__).parent / "engines"


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """Mark every test whose own name says ``crosscheck`` (before -m and -k deselect)."""
    for item in items:
        named = any(CROSSCHECK in node.name.lower() for node in item.listchain()
                    if isinstance(node, pytest.Item | pytest.Class | pytest.Module))
        if named and item.get_closest_marker(CROSSCHECK) is None:
            item.add_marker(CROSSCHECK)
        if item.path.is_relative_to(ENGINE_FOLDER):
            item.add_marker(ENGINE)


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
