"""The engines at the oldest releases the project supports, for CI's second test step.

``python -m harness.releases.oldest [PYTEST ARGS]`` makes (or reuses) one environment with
every engine at the lower bound pyproject.toml declares for it (``mujoco>=X``), the lock's
versions of everything else where those releases allow, and runs the tests that use an
engine there (``pytest -m crosscheck`` and the engines' own test files, or the arguments
given), with ``CROSSCHECK_OLDEST_ENGINES=1`` so that the lock test knows to step aside.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

from harness.errors import BadInput
from harness.releases.environment import (
    ROOT,
    ReleaseUnavailable,
    environment_of,
    project_dependencies,
    requirement_name,
)
from harness.releases.lock import ENGINE_DISTRIBUTIONS, canonical, read_lock

__all__ = ["OLDEST_TESTS", "oldest_releases"]

# Only the engines differ from the lock in this environment: every other distribution, numpy
# included, installs at the lock's version (measured at mujoco 3.2.4, exudyn 1.9.0, drake 1.31.0:
# no pin relaxed; MuJoCo 3's absl-py and etils are added, mujoco-core and -studio are 4's).
# numpy cannot go below 2 anyway (rerun-sdk 0.41 requires numpy>=2), which is why
# the engines' bounds are releases that work at numpy 2: drake before 1.31 does not import there,
# exudyn 1.8 returns wrong vectors there (the reasons are beside the bounds in pyproject.toml).

#: What runs at the oldest releases: every cross-check and the engines' own tests.
OLDEST_TESTS = ("-q", "-m", "(crosscheck or engine) and not slow", "tests")


def oldest_releases() -> dict[str, str]:
    """Each engine's lower bound in pyproject.toml (``mujoco>=3.3.0,<5`` gives 3.3.0).

    Raises
    ------
    BadInput
        When an engine's requirement declares no lower bound.
    """
    out = {}
    engines = {canonical(d): e for e, d in ENGINE_DISTRIBUTIONS.items()}
    for requirement in project_dependencies():
        name = requirement_name(requirement)
        if name in engines:
            bound = re.search(r">=\s*([0-9][0-9A-Za-z.]*)", requirement)
            if bound is None:
                raise BadInput(f"pyproject.toml: {requirement!r} declares no oldest release")
            out[engines[name]] = bound[1]
    return out


def main(argv: list[str]) -> int:
    """Make the environment, run the tests in it; pytest's exit status."""
    releases = oldest_releases()
    try:
        env = environment_of(releases, read_lock())
    except ReleaseUnavailable as exc:
        print(f"crosscheck: the oldest engines: {exc}", file=sys.stderr)
        return 1
    print("oldest engines: " + ", ".join(f"{e} {r}" for e, r in releases.items())
          + (f"; differs from the lock: {', '.join(env.differences(read_lock()))}"), flush=True)
    variables = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    variables["CROSSCHECK_OLDEST_ENGINES"] = "1"
    return subprocess.run([str(env.python), "-m", "pytest", "-p", "no:cacheprovider",
                           *(argv or OLDEST_TESTS)], cwd=ROOT, env=variables,
                          check=False).returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
