"""``crosscheck versions`` on two real MuJoCo releases, in their cached environments.

The environments live in their own cache (``TEST_CACHE``), apart from a user's, and stay
there between runs, so a warm machine downloads nothing. The deliberately altered engine is a
``.pth`` file in one release's environment alone that scales the first tendon's stiffness of
every model MuJoCo compiles by 1 + 1e-3; it is removed after the test, and before it in case
an earlier run was stopped.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.cli import main
from harness.releases.environment import CACHE_VARIABLE, environment
from harness.releases.lock import read_lock

#: Kept between runs: a warm cache makes these tests download nothing.
TEST_CACHE = Path.home() / ".cache" / "crosscheck" / "test-envs"
#: Three real releases: the lock's and the two before it.
RELEASES = ("4.0.1", "4.1.0", "4.2.0")
#: Alters mujoco when (and only when) a process imports it: a meta-path hook, so that the
#: interpreters other packages start (glfw probes its library in child interpreters) stay
#: untouched and the hook costs nothing where mujoco is not imported.
ALTERATION = """\
import importlib.abc
import importlib.util
import sys


def _alter(mujoco):
    compile_ = mujoco.MjSpec.compile

    def compile(self, *args, **kwargs):
        model = compile_(self, *args, **kwargs)
        if model.ntendon:
            model.tendon_stiffness[0] *= 1.0 + 1e-3
        return model
    mujoco.MjSpec.compile = compile


class _Hook(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name != "mujoco":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        run = spec.loader.exec_module

        def exec_module(module):
            run(module)
            _alter(module)
        spec.loader.exec_module = exec_module
        return spec


sys.meta_path.insert(0, _Hook())
"""
FILES = ("crosscheck_alteration.py", "crosscheck-alteration.pth")


def _site(env) -> Path:
    return next(env.path.glob("lib/python3*/site-packages"))


def _remove(site: Path) -> None:
    for name in FILES:
        (site / name).unlink(missing_ok=True)


@pytest.fixture(scope="module")
def environments():
    """The releases' environments in the test cache, none altered."""
    envs = {r: environment("mujoco", r, read_lock(), cache=TEST_CACHE) for r in RELEASES}
    for env in envs.values():
        _remove(_site(env))
    return envs


@pytest.fixture
def altered(environments):
    """4.2.0's environment with its engine altered; given back unaltered afterwards."""
    site = _site(environments["4.2.0"])
    (site / FILES[0]).write_text(ALTERATION)
    (site / FILES[1]).write_text("import crosscheck_alteration\n")
    yield "4.2.0"
    _remove(site)


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


@pytest.mark.slow
def test_versions_flags_an_altered_engine_and_the_bisect_finds_it(
        environments, altered, tmp_path, monkeypatch, capsys):
    monkeypatch.setenv(CACHE_VARIABLE, str(TEST_CACHE))
    out = tmp_path / "flagged"
    assert main(["versions", "--engine", "mujoco", "--releases", "4.1.0", altered,
                 "--out", str(out)]) == 1
    flags = _summary(out)["flags"]
    assert {f["after_release"] for f in flags} == {"4.2.0"}
    assert "matrices/mujoco" in {f["metric"] for f in flags}
    assert {p.name for p in out.iterdir()} >= {"summary.md", "versions.rrd",
                                                "versions-matrices.png"}
    capsys.readouterr()
    assert main(["versions", "--engine", "mujoco", "--bisect", "4.0.1", altered,
                 "--metric", "matrices/mujoco", "--out", str(tmp_path / "bisect")]) == 1
    printed = capsys.readouterr().out
    assert "first release where matrices/mujoco moved: 4.2.0" in printed
    assert "last release where matrices/mujoco has not moved: 4.1.0" in printed
    assert printed.count("reproduce: crosscheck versions --engine mujoco --releases") == 2


@pytest.mark.slow
def test_the_same_releases_unaltered_are_not_flagged_and_a_bad_release_is_its_own_verdict(
        environments, tmp_path, monkeypatch):
    """Negative control of the flag; and an uninstallable release does not stop the others."""
    monkeypatch.setenv(CACHE_VARIABLE, str(TEST_CACHE))
    out = tmp_path / "same"
    assert main(["versions", "--engine", "mujoco", "--releases", "4.1.0", "4.2.0", "0.0.1",
                 "--out", str(out)]) == 1
    summary = _summary(out)
    assert summary["flags"] == []
    outcomes = {r["release"]: r["outcome"] for r in summary["releases"]}
    assert outcomes == {"0.0.1": "install failed", "4.1.0": "ok", "4.2.0": "ok"}
    assert summary["table"]["matrices/mujoco"].keys() == {"4.1.0", "4.2.0"}
