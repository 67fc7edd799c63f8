"""Recording properties: what produced a recording, as rerun properties and as markdown.

Each group (``crosscheck``, ``scenario``, ``recorder``) is one recording property. Its
top-level values are fields (the columns of the viewer's recording catalog); a nested mapping
is one field of JSON text (``model``: ``{"name": ..., "parameters": {...}}``), except the
releases (``COLUMN_MAPPINGS``), whose entries are fields of their own with dotted names
(``versions.mujoco``), so that recordings can be told apart by engine release at a glance.
Every field is a column of the file's footer schema, about 0.5 kB each whatever it holds: the
74 fields of a nightly recording flattened to the leaves cost 37 kB of every file.

rerun 0.41's viewer opens a local file through its catalog server, which turns every ``.`` of
a field name into ``_`` and merges the fields of all groups into one schema: two names that
become equal there (``versions.mujoco`` in one group, ``versions_mujoco`` in another) make the
file open as an empty viewer. ``catalog_clashes`` finds them, and the recorder refuses to
write such a file.
"""

from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np
import rerun as rr

__all__ = ["APPLICATION_ID", "COLUMN_MAPPINGS", "catalog_clashes", "flatten", "log_properties",
           "provenance_markdown"]

#: The application id of every recording (the viewer groups recordings by it).
APPLICATION_ID = "crosscheck"
#: The top-level mappings whose entries are fields of their own: the releases that produced a
#: recording (crosscheck's ``versions``, the recorder's ``engine_versions``).
COLUMN_MAPPINGS = frozenset({"versions", "engine_versions"})


def flatten(values: Mapping, prefix: str = "") -> dict[str, object]:
    """A group's fields: its top-level values, the entries of ``COLUMN_MAPPINGS`` under dotted
    names; other mappings, and values rerun cannot hold, become JSON text.

    None is left out (rerun fixes a field's type process-wide: None would clash with
    numbers), numbers become float (one numeric type per field name, for the same reason).
    """
    out: dict[str, object] = {}
    for key, value in values.items():
        name = f"{prefix}{key}"
        if isinstance(value, np.generic):
            value = value.item()
        if value is None:
            continue
        if isinstance(value, Mapping) and not prefix and key in COLUMN_MAPPINGS:
            out.update(flatten(value, f"{name}."))
        elif isinstance(value, Mapping):
            out[name] = json.dumps(value, default=str, sort_keys=True)
        elif isinstance(value, bool | str):
            out[name] = value
        elif isinstance(value, int | float):
            out[name] = float(value)
        elif (isinstance(value, list | tuple) and value
              and all(isinstance(v, str) for v in value)):
            out[name] = list(value)
        elif (isinstance(value, list | tuple) and value
              and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)):
            out[name] = [float(v) for v in value]
        else:
            out[name] = json.dumps(value, default=str)
    return out


def catalog_clashes(groups: Mapping[str, Mapping[str, object]]) -> list[str]:
    """Field names of flattened groups that the viewer's catalog would merge into one.

    Returns one line per catalog name that two different field names map to (``.`` -> ``_``),
    naming each ``group:field``; empty when the file opens.
    """
    seen: dict[str, set[str]] = {}
    where: dict[str, list[str]] = {}
    for group, fields in groups.items():
        for name in fields:
            key = name.replace(".", "_")
            seen.setdefault(key, set()).add(name)
            where.setdefault(key, []).append(f"{group}:{name}")
    return [f"{key}: {', '.join(where[key])}" for key in sorted(seen) if len(seen[key]) > 1]


def log_properties(rec: rr.RecordingStream, groups: Mapping[str, Mapping]) -> None:
    """Each group as one recording property of flattened fields.

    Raises
    ------
    ValueError
        If two field names clash in the viewer's catalog (see ``catalog_clashes``).
    """
    flat = {name: flatten(values) for name, values in groups.items()}
    clashes = catalog_clashes(flat)
    if clashes:
        raise ValueError("recording properties the viewer cannot open (its catalog maps '.' "
                         "to '_'): " + "; ".join(clashes))
    for name, fields in flat.items():
        if fields:
            rec.send_property(name, rr.AnyValues(**fields))


def provenance_markdown(groups: Mapping[str, Mapping]) -> str:
    """Every property group as one JSON block, for the Provenance view."""
    body = json.dumps(dict(groups), indent=2, default=str, sort_keys=True)
    return f"# What produced this recording\n\n```json\n{body}\n```\n"
