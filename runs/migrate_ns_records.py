"""Rewrite the committed NS case records in the versioned schema (marsflap.campaign.records,
schema_version 2) without rerunning any NS case: every value is carried over exactly
(``records.from_legacy``; ``records.flat_results`` of a migrated record equals the legacy results).

Migrated: runs/results/ns_database/cases/, runs/results/ns_database_ar2_baseline/cases/,
runs/results/fig6_ns/cases/ and runs/results/resolution_study/**/cases/.  Records already in
schema 2 are left as they are, so the script can be rerun after new legacy records land.  After
migrating a training-set directory it rebuilds its data set and checks that the CSV is unchanged
byte for byte (it exits non-zero, keeping the old CSV, if not).
"""

import argparse
import sys
from pathlib import Path

from marsflap.campaign import records
from marsflap.campaign.records_migration import check_dataset, migrate_dir

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"
TRAINING_SETS = ("ns_database", "ns_database_ar2_baseline")


def record_dirs():
    dirs = [RESULTS / n / "cases" for n in TRAINING_SETS] + [RESULTS / "fig6_ns" / "cases"]
    dirs += sorted(p for p in (RESULTS / "resolution_study").glob("**/cases") if p.is_dir())
    return [d for d in dirs if d.is_dir()]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="*", help="record directories (default: all committed ones)")
    ap.add_argument("--check", action="store_true", help="report only, write nothing")
    a = ap.parse_args(argv)
    dirs = [Path(d) for d in a.dirs] or record_dirs()
    ok = True
    for d in dirs:
        try:
            counts = migrate_dir(d, write=not a.check)
        except (ValueError, records.RecordError) as exc:
            print(f"error: {d}: {exc}", file=sys.stderr)
            return 1
        line = f"{d.relative_to(ROOT) if d.is_relative_to(ROOT) else d}: " + ", ".join(
            f"{n} {k}" for k, n in sorted(counts.items()))
        if (d.parent / "navier_stokes.csv").exists():
            same = check_dataset(d.parent)
            ok &= same
            line += "; data set " + ("unchanged (byte for byte)" if same else "CHANGED")
        print(line)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
