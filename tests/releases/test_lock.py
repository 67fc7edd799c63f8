"""The lock: CI installs exactly it, and a run names every engine that differs from it."""

from __future__ import annotations

import os

import pytest

from harness.errors import BadInput
from harness.releases.lock import (
    LOCK_PATH,
    engine_family,
    engine_lock_warning,
    installed_versions,
    lock_differences,
    read_lock,
)

#: Set in the environment of the oldest supported engines, which differs from the lock.
OLDEST = os.environ.get("CROSSCHECK_OLDEST_ENGINES") == "1"


@pytest.mark.skipif(OLDEST, reason="the oldest engines' environment is not the lock's")
def test_the_installed_versions_are_the_locks():
    lock = read_lock()
    assert lock.pins, LOCK_PATH
    assert lock_differences(lock, installed_versions(lock.pins)) == []
    assert engine_lock_warning() == ""


def test_a_version_other_than_the_locks_is_named(tmp_path):
    """Negative control: the lock with mujoco moved names mujoco, and only it."""
    lock = read_lock()
    family = engine_family("mujoco", lock.pins)
    assert "mujoco" in family and "numpy" not in family
    moved = dict(lock.pins, mujoco="0.0.1")
    path = tmp_path / "constraints.txt"
    path.write_text("".join(f"{k}=={v}\n" for k, v in moved.items()))
    installed = installed_versions(["mujoco"])
    assert lock_differences(read_lock(path), installed) == [
        f"mujoco {installed['mujoco']} (lock 0.0.1)"]
    warning = engine_lock_warning(path)
    assert "\n" not in warning and "mujoco" in warning and "lock 0.0.1" in warning


def test_a_malformed_lock_is_one_line_naming_the_line(tmp_path):
    path = tmp_path / "constraints.txt"
    path.write_text("# ok\nnumpy==2.0\nmujoco>=3\n")
    with pytest.raises(BadInput, match=r"line 3: 'mujoco>=3' is not NAME==VERSION"):
        read_lock(path)
    assert "cannot be read" in engine_lock_warning(tmp_path / "none.txt")
