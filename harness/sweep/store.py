"""The sweep's folder: its specification and a Parquet dataset of rows, written in chunks.

``OUT/sweep.json`` holds the specification; ``OUT/rows/part-NNNNN.parquet`` the rows, one file
per chunk, each written to a temporary name and renamed, so a sweep stopped at any moment
leaves only whole chunks. A resumed sweep reads the task ids already there and skips them.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Iterable
from pathlib import Path

import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

from harness.errors import BadInput
from harness.sweep.compute import Row
from harness.sweep.plan import SweepSpec

__all__ = ["SCHEMA", "ResultStore"]

#: Arrow types of the ``Row`` field annotations (strings, under postponed evaluation).
_TYPES = {"int": pa.int64(), "float": pa.float64(), "str": pa.string()}
#: One column per ``Row`` field, in its order.
SCHEMA = pa.schema([(f.name, _TYPES[str(f.type)]) for f in dataclasses.fields(Row)])


@dataclasses.dataclass(frozen=True)
class ResultStore:
    """The folder of one sweep.

    Parameters
    ----------
    out : Path
        The folder [path]; created on ``start``.
    """

    out: Path

    @property
    def rows_dir(self) -> Path:
        return self.out / "rows"

    @property
    def spec_path(self) -> Path:
        return self.out / "sweep.json"

    def start(self, spec: SweepSpec, *, resume: bool) -> None:
        """Create the folder for ``spec``, or check that it holds ``spec`` when resuming.

        Raises
        ------
        BadInput
            Resuming a folder without a sweep or with another specification; starting in a
            folder that already holds rows.
        """
        if resume:
            if self.spec() != spec:
                raise BadInput(f"--resume: {self.out} holds another sweep (options differ "
                               "from its sweep.json)")
            return
        if self.rows_dir.exists() and any(self.rows_dir.glob("*.parquet")):
            raise BadInput(f"--out {self.out}: already holds a sweep (use --resume or "
                           "another folder)")
        self.rows_dir.mkdir(parents=True, exist_ok=True)
        self.spec_path.write_text(json.dumps(spec.to_json(), indent=1) + "\n", encoding="utf-8")

    def spec(self) -> SweepSpec:
        """The specification the folder holds."""
        if not self.spec_path.exists():
            raise BadInput(f"{self.out}: holds no sweep (no sweep.json)")
        try:
            return SweepSpec.from_json(json.loads(self.spec_path.read_text(encoding="utf-8")))
        except (ValueError, KeyError, TypeError) as exc:
            raise BadInput(f"{self.spec_path}: not a sweep specification ({exc})") from None

    def _parts(self) -> list[Path]:
        return sorted(self.rows_dir.glob("part-*.parquet"))

    def append(self, rows: Iterable[Row]) -> int:
        """Write one chunk; return the number of rows written."""
        records = [r.to_record() for r in rows]
        if not records:
            return 0
        table = pa.Table.from_pylist(records, schema=SCHEMA)
        parts = self._parts()
        number = int(parts[-1].stem.split("-")[1]) + 1 if parts else 0
        final = self.rows_dir / f"part-{number:05d}.parquet"
        temporary = final.with_suffix(".tmp")
        pq.write_table(table, temporary)
        os.replace(temporary, final)
        return len(records)

    def table(self) -> pa.Table:
        """Every row written so far (an empty table of ``SCHEMA`` if none)."""
        parts = self._parts()
        if not parts:
            return SCHEMA.empty_table()
        return ds.dataset([str(p) for p in parts], schema=SCHEMA, format="parquet").to_table()

    def done_ids(self) -> set[str]:
        """The task ids with a row."""
        return set(self.table().column("task_id").to_pylist())
