"""``crosscheck --version`` and ``--help``: what the command is and what it runs on."""

from __future__ import annotations

from importlib.metadata import version

import pytest

from harness.cli import main


def test_version_names_crosscheck_and_every_engine_release(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    out = capsys.readouterr().out.strip()
    for name in ("crosscheck", "mujoco", "exudyn", "drake", "rerun-sdk"):
        assert f"{name} {version(name)}" in out


def test_version_says_when_an_engine_is_missing(monkeypatch, capsys):
    """Negative control: a distribution that is not installed is named as such."""
    import harness.cli as cli

    monkeypatch.setattr(cli, "VERSION_PACKAGES", ("crosscheck", "no-such-engine"))
    with pytest.raises(SystemExit):
        main(["--version"])
    assert "no-such-engine not installed" in capsys.readouterr().out


def test_help_opens_with_what_the_tool_checks(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    first = out.split("\n\n")[1]
    assert "MuJoCo, Exudyn, Drake" in first and "argument parsing" not in out
