"""runs/migrate_ns_records.py: legacy (version 0) NS records rewritten in schema 2 with every value
kept, the data set rebuilt byte for byte, idempotent, --check writes nothing, a bad file named."""

import json

from marsflap.campaign import records
from marsflap.campaign.database import write_dataset
from marsflap.campaign.designs import grid_design
from marsflap.cfd.settings import RunSettings
from marsflap.surrogate import grid

from script_loader import load_script


def _legacy_database(path):
    (path / "cases").mkdir(parents=True)
    by_id = {c[0]: c for c in grid.grid_cases()}
    for i, cid in enumerate(("AR0_k0_Re0", "AR2_k2_Re2", "AR4_k4_Re4")):
        _, ar, k, re = by_id[cid]
        d = grid_design(ar, k, re)
        rec = {"case_id": cid, "aspect_ratio": ar, "reduced_frequency": k, "Re": re, "status": "done",
               "design": d.to_dict(), "settings": RunSettings(level="tiny", n_periods=2).to_dict(),
               "case_dir": d.case_name(), "solver": "OpenFOAM", "solver_version": "v1912",
               "results": {"CL_mean": 1.0 / 3.0 + i, "CP_aero_flap": 0.1 + i / 7.0, "CP_aero_pitch": 2.0 ** -i,
                           "CL_first_two_periods": 0.7, "CL_per_period": [0.9, 1.0 / 3.0 + i],
                           "cells": 10, "n_steps": 5, "steps_per_period": 2.5, "n_periods": 2,
                           "cycle_change_CL": None, "wall_s": 1.25, "n_procs": 1, "results_check": None}}
        (path / "cases" / f"{cid}.json").write_text(json.dumps(rec))
    write_dataset(path)
    return path


def test_migration_keeps_every_value_and_the_data_set(tmp_path, capsys):
    mod = load_script("migrate_ns_records")
    db = _legacy_database(tmp_path / "db")
    old = {p.name: json.loads(p.read_text()) for p in (db / "cases").glob("*.json")}
    csv_before = (db / "navier_stokes.csv").read_bytes()
    assert mod.main(["--check", str(db / "cases")]) == 0
    assert {p.name: json.loads(p.read_text()) for p in (db / "cases").glob("*.json")} == old   # untouched
    assert mod.main([str(db / "cases")]) == 0
    out = capsys.readouterr().out
    assert "3 ns_database-v0" in out and "data set unchanged (byte for byte)" in out
    for name, legacy in old.items():
        new = json.loads((db / "cases" / name).read_text())
        assert new["schema_version"] == 2 and new["migrated_from"] == "ns_database-v0"
        assert records.flat_results(new) == legacy["results"]
        assert new["design"] == legacy["design"] and new["settings"] == legacy["settings"]
        assert new["solver"] == {"name": "OpenFOAM", "version": "v1912"}
        assert new["recorded"] == legacy.get("recorded", new["recorded"])
    write_dataset(db)
    assert (db / "navier_stokes.csv").read_bytes() == csv_before
    assert mod.main([str(db / "cases")]) == 0                   # idempotent
    assert "3 schema-2" in capsys.readouterr().out
    # a resolution-study record and a file that is no record
    rs = tmp_path / "rs" / "cases"
    rs.mkdir(parents=True)
    (rs / "mesh_tiny_Co1_P2.json").write_text(json.dumps({"case": "X", "CL_mean": 1.5, "wall_s": 2.0}))
    assert mod.main([str(rs)]) == 0
    assert records.flat_results(records.read_record(rs / "mesh_tiny_Co1_P2.json")) == {"CL_mean": 1.5, "wall_s": 2.0}
    (rs / "junk.json").write_text(json.dumps({"hello": 1}))
    assert mod.main([str(rs)]) == 1
    err = capsys.readouterr().err
    assert "junk.json: not a schema-2 record and none of the legacy formats" in err
