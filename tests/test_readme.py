"""Every repository path the README names exists.

The README points readers at modules, tests and data files by path (``harness/cli.py``,
``tests/engines/vehicles/van.toml``, ``.ci/run``, ``harness/nightly/record/``), and its
layout table names each package's modules by bare file name in the package's row. Code moves
faster than prose: a module removed or renamed leaves the README pointing at nothing. These
tests find every such name and check it in the working tree, relative to the repository root.

What counts as a path: a backticked token without spaces that starts with one of the
repository's top-level folders (``ROOTS``) or is a root file (``ROOT_FILES``); in a row of the
layout table, also a bare file name (``parts.py``, ``vehicles/*.toml``, ``generated/<vehicle>.xml``)
under that row's package, or under the root. ``<placeholder>`` and ``*`` match any name; a
trailing slash asks for a directory. Each finder has a negative control: a made-up path in a
sample text is reported missing.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
#: Top-level folders of the repository whose paths the README may name.
ROOTS = ("harness/", "tests/", "mjcf/", "exudyn_models/", ".ci/", ".github/")
#: Files at the repository's root the README may name.
ROOT_FILES = frozenset({"constraints.txt", "pyproject.toml", "README.md"})
#: A backticked token without spaces.
_TOKEN = re.compile(r"`([^`\s]+)`")
#: A bare file or folder name as a layout row names a module (``cli.py``, ``vehicles/*.toml``).
_BARE = re.compile(r"^[\w<>*.-]+(/[\w<>*.-]+)*(\.(py|toml|xml|md|txt)|/)$")
#: A layout table row: its package cell, then the rest.
_ROW = re.compile(r"^\| (`[^|]*`)[^|]*\|(.*)\|\s*$")


def named_paths(text: str) -> Iterator[str]:
    """The repository paths named in backticks in ``text``."""
    for token in _TOKEN.findall(text):
        if token.startswith(ROOTS) or token in ROOT_FILES:
            yield token


def exists(path: str, *bases: Path) -> bool:
    """Whether ``path`` (placeholders and ``*`` as wildcards) names something under a base."""
    pattern = re.sub(r"<[^>]*>", "*", path).rstrip("/")
    for base in bases or (ROOT,):
        found = list(base.glob(pattern)) if pattern else [base]
        if any(p.is_dir() or not path.endswith("/") for p in found):
            return True
    return False


def missing(text: str) -> list[str]:
    """The paths ``text`` names that do not exist, relative to the repository root."""
    return sorted({p for p in named_paths(text) if not exists(p)})


def missing_in_layout_rows(text: str) -> list[str]:
    """Bare file names in table rows that name a package first, missing from that package."""
    gone = set()
    for line in text.splitlines():
        row = _ROW.match(line)
        if row is None:
            continue
        package = _TOKEN.findall(row.group(1))[0]
        for token in _TOKEN.findall(row.group(2)):
            if _BARE.match(token) and not token.startswith(ROOTS):
                if not exists(token, ROOT / package, ROOT):
                    gone.add(f"{package} {token}")
    return sorted(gone)


def test_every_path_the_readme_names_exists():
    text = README.read_text(encoding="utf-8")
    assert len(list(named_paths(text))) > 50  # the finder sees the README's paths at all
    assert missing(text) == []


def test_every_module_of_the_layout_table_exists():
    text = README.read_text(encoding="utf-8")
    assert missing_in_layout_rows(text) == []


def test_a_made_up_path_is_reported():
    """Negative control: the finder flags what does not exist, and only that."""
    sample = ("The replay lived in `harness/engines/mujoco/replay.py`; the lock is "
              "`constraints.txt`, the recordings `harness/nightly/record/`, the MJCF "
              "`mjcf/generated/<vehicle>.xml`, the vanished folder `harness/footprint/`, and "
              "a metric `order/mujoco/implicitfast` is no path.")
    assert missing(sample) == ["harness/engines/mujoco/replay.py", "harness/footprint/"]


def test_a_made_up_module_in_a_layout_row_is_reported():
    """Negative control of the table's finder: a removed module under its package's row."""
    sample = ("| `harness/nightly/` | `job.py` (the job), `computation.py` (gone), "
              "`RunConfig`, `constraints.txt` |\n"
              "| `mjcf/` | `generated/<vehicle>.xml`, `half_car.xml` |")
    assert missing_in_layout_rows(sample) == ["harness/nightly/ computation.py"]
