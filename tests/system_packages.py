"""System packages a test needs: present, or a one-line skip (a failure under ``CI=true``).

A fresh machine has only what the project installs; ``.ci/run`` installs the system packages
the tests need. Where one is absent outside CI the test says which in one line and skips; on
CI (``CI=true``) an absent package is a failure, so CI always runs the test.
"""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

__all__ = ["missing_packages", "require_packages"]


def missing_packages(packages: tuple[str, ...]) -> list[str]:
    """The Debian packages of ``packages`` that are not installed (all, without dpkg)."""
    if shutil.which("dpkg-query") is None:
        return list(packages)
    missing = []
    for package in packages:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Status}", package],
                             capture_output=True, text=True, check=False)
        if "ok installed" not in out.stdout:
            missing.append(package)
    return missing


def require_packages(*packages: str, ci: str | None = None) -> None:
    """Skip the calling test when a package is absent, or fail it when ``CI`` is ``true``.

    Parameters
    ----------
    *packages : str
        Debian package names.
    ci : str, optional
        The value of ``CI`` to act on (default: the environment's).
    """
    missing = missing_packages(packages)
    if not missing:
        return
    message = (f"needs the system packages {' '.join(missing)} (absent here; "
               f"`.ci/run` installs them)")
    ci = os.environ.get("CI", "") if ci is None else ci
    if ci.lower() == "true":
        pytest.fail(f"CI=true: {message}", pytrace=False)
    pytest.skip(message)
