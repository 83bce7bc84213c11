"""The one versioned NS case record (campaign.records, schema 2): round trip of the solver's results,
validation with the file named, NaN-free JSON, the legacy formats read on the fly, and the
committed records migrated without losing a bit (the data sets rebuild byte for byte, the shipped
surrogate's data hash unchanged)."""

import json
import math
import tempfile
from pathlib import Path

import pytest

from marsflap.campaign import records
from marsflap.campaign.database import dataset_from_records, load_records, write_dataset
from marsflap.campaign.designs import grid_design
from marsflap.cfd.settings import RunSettings
from marsflap.surrogate.dataset import Dataset
from marsflap.surrogate.registry import model_directory

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "runs" / "results"
RESULTS_KEYS = {"CL_mean": 1.2, "L_mean": 0.3, "lift_to_weight": 1.1, "CL_per_period": [1.5, 1.2],
                "CL_first_two_periods": 1.35, "cycle_change_CL": None, "M_flap_mean": -1e-9,
                "CP_aero_flap": 2.0, "CP_aero_pitch": 0.5, "CP_aero": 2.5,
                "averaging_window_s": [0.1, 0.2], "n_periods": 2, "period_s": 0.1, "Re": 100.0,
                "cells": 1000, "n_procs": 1, "n_steps": 200, "steps_per_period": 100.0, "wall_s": 3.0,
                "results_check": "verified", "something_new": {"a": 1}}


def _record(results=RESULTS_KEYS):
    d = grid_design(4.0, 0.2, 100.0)
    return records.make_record("AR2_k0_Re0", d, RunSettings(level="tiny", n_periods=2),
                               "/x/" + d.case_name(), results, point={"aspect_ratio": 4.0},
                               solver_ver="v1912")


def test_make_record_round_trips_the_solver_results(tmp_path):
    rec = _record()
    assert rec["schema_version"] == 2 and rec["status"] == "done" and rec["error"] is None
    assert rec["means"]["periods-2-n"]["CL"] == 1.2 and rec["means"]["first-two-periods"] == {"CL": 1.35}
    assert rec["per_period"] == {"CL": [1.5, 1.2]}
    assert rec["windows_s"] == {"periods-2-n": [0.1, 0.2], "first-two-periods": [0.0, 0.2]}
    assert rec["cost"]["cells"] == 1000 and rec["extra"]["something_new"] == {"a": 1}
    assert records.flat_results(rec) == RESULTS_KEYS
    path = records.write_record(tmp_path / "a.json", rec)
    assert records.read_record(path) == rec
    failed = records.make_record("b", grid_design(4.0, 0.2, 100.0), RunSettings(), "", None, "boom")
    assert failed["status"] == "failed" and failed["error"] == "boom" and records.flat_results(failed) == {}


def test_read_record_validates_and_names_the_file(tmp_path):
    bad = _record()
    bad["status"] = "maybe"
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(bad))
    with pytest.raises(records.RecordError, match=r"bad.json: status = 'maybe'; allowed: done, failed, not_run"):
        records.read_record(p)
    p.write_text("{not json")
    with pytest.raises(records.RecordError, match="bad.json: Expecting property name"):
        records.read_record(p)
    p.write_text(json.dumps({"schema_version": 3}))
    with pytest.raises(records.RecordError, match="bad.json: record lacks"):
        records.read_record(p)
    p.write_text(json.dumps({"hello": 1}))
    with pytest.raises(records.RecordError, match="none of the legacy formats"):
        records.read_record(p)
    nan = _record({**RESULTS_KEYS, "CP_aero": math.nan})
    with pytest.raises(records.RecordError, match=r"nan.json: record.means.periods-2-n.CP_aero = nan is not finite"):
        records.write_record(tmp_path / "nan.json", nan)
    assert not (tmp_path / "nan.json").exists()
    no_cl = _record({k: v for k, v in RESULTS_KEYS.items() if k != "CL_mean"})
    with pytest.raises(records.RecordError, match=r"a done case needs means\['periods-2-n'\]\['CL'\]"):
        records.write_record(tmp_path / "x.json", no_cl)


def test_legacy_resolution_study_record_reads(tmp_path):
    """The resolution study (running on main) still writes its old flat records: they read."""
    p = tmp_path / "mesh_tiny_Co1_P2.json"
    p.write_text(json.dumps({"case": "AR4.00_Re1225.0_x", **RESULTS_KEYS}))
    rec = records.read_record(p)
    assert rec["migrated_from"] == "resolution_study-v0" and rec["case_id"] == "mesh_tiny_Co1_P2"
    assert rec["case_dir"] == "AR4.00_Re1225.0_x" and records.flat_results(rec) == RESULTS_KEYS


def test_committed_records_are_schema_2():
    dirs = [RESULTS / "ns_database" / "cases", RESULTS / "ns_database_ar2_baseline" / "cases",
            RESULTS / "fig6_ns" / "cases", *sorted((RESULTS / "resolution_study").glob("**/cases"))]
    n = 0
    for d in dirs:
        for p in d.glob("*.json"):
            assert json.loads(p.read_text()).get("schema_version") == 2, p
            records.read_record(p)
            n += 1
    assert n >= 238


@pytest.mark.parametrize("name", ["ns_database", "ns_database_ar2_baseline"])
def test_migrated_records_rebuild_the_committed_data_set_byte_for_byte(name):
    results = RESULTS / name
    committed = results / "navier_stokes.csv"
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "cases").symlink_to(results / "cases")
        write_dataset(tmp)
        assert (tmp / "navier_stokes.csv").read_bytes() == committed.read_bytes()
    rebuilt = dataset_from_records(load_records(results))
    assert rebuilt.manifest()["data_hash"] == Dataset.load(committed).manifest()["data_hash"]
    if name == "ns_database":
        shipped = Dataset.load(model_directory("navier-stokes") / "navier_stokes.csv")
        assert rebuilt.manifest()["data_hash"] == shipped.manifest()["data_hash"]


def test_migrated_fig6_records_give_the_recorded_fig6_rows():
    """Each committed Fig. 6 row (summary.json, written from the old records) is reproduced exactly
    by verification_row of its migrated record."""
    from marsflap.campaign.fig6 import verification_row
    summary = json.loads((RESULTS / "fig6_ns" / "summary.json").read_text())
    recs = records.read_records(RESULTS / "fig6_ns" / "cases")
    assert len(summary["rows"]) == 72
    for row in summary["rows"]:
        rec = recs[row["case_dir"]]
        assert rec["migrated_from"] == "fig6-v0" and rec["point"]["CL"] == row["CL_surrogate"]
        got = verification_row(rec["point"], rec)
        assert got["ok"] is row["ok"] is True
        assert got["CL_NS"] == row["CL_NS"] and got["lift_to_weight_NS"] == row["lift_to_weight_NS"]
        assert got["CL_diff_pct"] == row["CL_diff_pct_eq7"] and got["wall_s"] == row["case_wall_s"]
        assert got["cycle_change_CL"] == row["cycle_change_CL"]
        # the design rebuilt from the sized inputs is the one the case directory names
        from marsflap.campaign.fig6 import sized_design
        assert sized_design(rec["point"]).case_name(RunSettings(**rec["settings"]).identity()) == row["case_dir"]


def test_phase_histories_round_trip_and_are_validated():
    from marsflap.campaign import records
    old = [p for p in sorted(Path(records.__file__).resolve().parents[3].glob(
        "runs/results/ns_database/cases/*.json"))][:1]
    base = records.read_record(old[0])
    assert "phase_histories" not in records.flat_results(base)      # older records have none
    res = records.flat_results(base)
    hist = {"n_bins": 2, "phase": [0.25, 0.75], "window_s": [0.1, 0.2], "CL": [1.0, 2.0], "CD": [1.0, 1.0],
            "CM_flap": [0.1, 0.2], "CM_pitch": [0.0, 0.1]}
    rec = records.make_record("x", base["design"], base["settings"], "", results={**res, "phase_histories": hist},
                              solver_ver="v1912")
    assert rec["histories"]["phase_binned"] == hist
    assert records.flat_results(records.validate(rec))["phase_histories"] == hist
    rec["histories"]["phase_binned"]["CD"] = [1.0]
    with pytest.raises(ValueError, match="histories.phase_binned must hold n_bins values"):
        records.validate(rec)
