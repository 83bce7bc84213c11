"""Rewriting legacy (schema version 0) NS case records in the versioned schema 2 (:mod:`.records`)
without rerunning any case: every value is carried over exactly (:func:`.records.from_legacy`), and a
training set rebuilt from the rewritten records must give the same CSV byte for byte
(``runs/migrate_ns_records.py``)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

from . import records
from .database import write_dataset


def migrate_dir(directory, write=True):
    """Migrate every legacy record in ``directory``; returns {kind: count} (kind 'schema-2' for
    records already migrated)."""
    counts = {}
    for path in sorted(Path(directory).glob("*.json")):
        try:
            data = json.loads(path.read_text())
            kind = "schema-2" if "schema_version" in data else records.legacy_kind(data)
            if kind == "schema-2":
                records.validate(data)
            else:
                rec = records.from_legacy(data, path.stem)
        except (ValueError, KeyError, TypeError) as exc:
            raise records.RecordError(f"{path.name}: {exc}") from None
        counts[kind] = counts.get(kind, 0) + 1
        if kind == "schema-2":
            continue
        if write:
            records.write_record(path, rec)
    return counts


def check_dataset(results_dir):
    """Rebuild the data set of a training-set directory into a temporary folder; True when its CSV
    equals the committed one byte for byte."""
    committed = Path(results_dir) / "navier_stokes.csv"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "cases").symlink_to(Path(results_dir).resolve() / "cases")
        write_dataset(tmp)
        return (tmp / "navier_stokes.csv").read_bytes() == committed.read_bytes()
