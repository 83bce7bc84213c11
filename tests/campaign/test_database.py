"""The NS campaign: the (AR, k, Re) -> design mapping against the sizing loop (campaign.designs), the
interleaved order, the data set built from per-case records (split, provenance, partial sets;
campaign.database), and the resumable grid campaign on the tiny mesh (run, read back, failed case
recorded and skipped)."""

import json
import math

import numpy as np
import pytest

from marsflap.api import size_design
from marsflap.cfd.testing import require_openfoam
from marsflap.campaign import database
from marsflap.campaign import designs, records
from marsflap.surrogate import grid
from marsflap.surrogate.dataset import Dataset


def test_grid_mapping_is_the_sizing_mapping():
    """A sized design's (AR, k, Re) maps back to the same chord, span, frequency and amplitude."""
    for mass, ar, k in ((0.01, 4.0, 0.2), (0.1, 2.0, 0.6), (0.001, 6.0, 0.4)):
        r = size_design(mass, ar, k)
        v = designs.grid_design_values(ar, k, float(r["Re"][0]))
        for name in ("c", "R", "f", "U_ref", "rho", "mu", "g"):
            assert v[name] == pytest.approx(float(r[name][0]), rel=1e-9), name
        assert math.degrees(v["Phi"]) == pytest.approx(float(r["Phi"][0]), rel=1e-12)
        d = designs.grid_design(ar, k, float(r["Re"][0]))
        assert d.Re == pytest.approx(float(r["Re"][0]), rel=1e-12)
        assert d.aspect_ratio == pytest.approx(ar, rel=1e-12)
        # nominal mass: two wings at <CL> = 1 carry the weight (eq. 1)
        assert 2 * 0.5 * v["rho"] * v["U_ref"] ** 2 * d.S == pytest.approx(v["mass"] * v["g"])


def test_grid_corners_are_supported_by_the_mesh_generator():
    for _, ar, k, re in grid.grid_cases():
        designs.grid_design(ar, k, re).check_supported()


def test_grid_design_rejects_nonpositive_inputs():
    with pytest.raises(ValueError, match="Re = -5.0 must be a positive finite number"):
        designs.grid_design_values(4.0, 0.2, -5.0)
    with pytest.raises(ValueError, match="aspect_ratio = nan"):
        designs.grid_design(float("nan"), 0.2, 100.0)


def test_interleaved_order_spans_the_domain_early():
    order = designs.interleaved_order()
    assert sorted(order) == list(range(125))
    cases = grid.grid_cases()
    first = [cases[i] for i in order[:9]]
    assert first[0][0] == "AR2_k2_Re2"                         # the centre
    assert {c[0] for c in first[1:]} == {f"AR{i}_k{j}_Re{m}" for i in (0, 4) for j in (0, 4)
                                         for m in (0, 4)}      # the 8 corners
    levels = grid.grid_levels()
    # the first 27 cases hold every level of every input
    first27 = [cases[i] for i in order[:27]]
    for col, name in enumerate(grid.INPUT_NAMES, start=1):
        assert set(np.round(levels[name], 9)) == {round(c[col], 9) for c in first27}, name
    assert designs.ordered_grid_cases("grid") == cases
    with pytest.raises(ValueError, match="unknown"):
        designs.ordered_grid_cases("random")


def _fake_record(cid, ar, k, re, status="done", cl=1.0):
    d = designs.grid_design(ar, k, re)
    from marsflap.cfd.settings import RunSettings
    rec = {"case_id": cid, "aspect_ratio": ar, "reduced_frequency": k, "Re": re, "status": status,
           "design": d.to_dict(), "settings": RunSettings(level="tiny", n_periods=2).to_dict(),
           "case_dir": d.case_name()}
    if status == "done":
        rec.update(solver="OpenFOAM", solver_version="v1912",
                   results={"CL_mean": cl, "CP_aero_flap": 2 * cl, "CP_aero_pitch": 0.5 * cl,
                            "cells": 100, "n_steps": 200, "steps_per_period": 100.0,
                            "n_periods": 2, "cycle_change_CL": 0.01, "wall_s": 3.0,
                            "CL_first_two_periods": cl, "n_procs": 1})
    else:
        rec["error"] = "boom"
    return rec


def test_dataset_from_records_partial_split_and_provenance(tmp_path):
    cases = grid.grid_cases()
    full_test = database.full_grid_split()
    assert len(full_test) == 25
    # the quasi-steady set uses the same split rule on the same ids
    from marsflap.surrogate.registry import MODELS
    qs = Dataset.load(MODELS["quasi-steady"] / "quasi_steady.csv")
    assert qs.split["test_case_ids"] == full_test

    by_id = {c[0]: c for c in cases}
    chosen = [full_test[0], full_test[1]] + [c[0] for c in cases if c[0] not in full_test][:5]
    recs = {cid: _fake_record(*by_id[cid], cl=1.0 + 0.01 * i) for i, cid in enumerate(chosen)}
    recs["AR4_k4_Re4"] = _fake_record(*by_id["AR4_k4_Re4"], status="failed")
    recs = {cid: records.parse_record(r, cid) for cid, r in recs.items()}    # legacy -> schema 2
    ds = database.dataset_from_records(recs)
    assert ds.n_cases == 7 and "AR4_k4_Re4" not in ds.case_ids
    assert ds.split["test_case_ids"] == sorted(full_test[:2], key=[c[0] for c in cases].index)
    assert ds.source["complete"] is False and ds.source["fidelity"] == "high"
    assert set(database.PROVENANCE_COLUMNS) <= set(ds.provenance)
    assert ds.provenance["level"] == ["tiny"] * 7 and ds.provenance["periods_averaged"][0] == "2-2"
    i = ds.case_ids.index(chosen[3])
    assert ds.outputs["CL"][i] == pytest.approx(1.03)
    assert ds.outputs["CP_aero_flap"][i] == pytest.approx(2.06)
    # none of the full grid's held-out cases present: hold out some of its own
    own = {cid: recs[cid] for cid in chosen[2:]}
    ds2 = database.dataset_from_records(own)
    assert len(ds2.split["test_case_ids"]) == 1 and "partial" in ds2.split["rule"]
    train, test = ds2.train_test()
    assert train.n_cases == 4 and test.n_cases == 1
    # written and read back (status.json counts the failed case)
    (tmp_path / "cases").mkdir()
    for cid, r in recs.items():
        records.write_record(tmp_path / "cases" / f"{cid}.json", r)
    database.write_dataset(tmp_path)
    back = Dataset.load(tmp_path / "navier_stokes.csv")
    assert back.case_ids == ds.case_ids and back.split["test_case_ids"] == ds.split["test_case_ids"]
    status = json.loads((tmp_path / "status.json").read_text())
    assert status["n_done"] == 7 and status["n_failed"] == 1 and "AR4_k4_Re4" in status["failed"]
    with pytest.raises(ValueError, match="no finished"):
        database.dataset_from_records({"x": recs["AR4_k4_Re4"]})


def test_run_ns_database_rejects_bad_options(tmp_path):
    with pytest.raises(ValueError, match="level"):
        database.run_ns_database(tmp_path / "r", tmp_path / "c", level="huge")
    with pytest.raises(ValueError, match="not on the"):
        database.run_ns_database(tmp_path / "r", tmp_path / "c", level="tiny", case_ids=["AR9_k0_Re0"])


def test_tiny_database_runs_resumes_and_records_failures(tmp_path):
    require_openfoam()
    results, cases_dir = tmp_path / "results", tmp_path / "cases"
    a, b = "AR0_k4_Re0", "AR2_k4_Re2"          # k 0.6: the cheapest tiny cases
    kw = dict(level="tiny", n_periods=2, n_procs=1, progress=False)
    # 1) a case stopped by its wall-time limit is recorded as failed, the DOE goes on
    seen = []
    s1 = database.run_ns_database(results, cases_dir, case_ids=[a], wall_time_limit=0.2,
                                   on_case=seen.append, **kw)
    assert s1["failed"] == 1 and s1["succeeded"] == 0 and seen[0]["status"] == "failed"
    assert "wall-time" in seen[0]["error"] or "timeout" in seen[0]["error"]
    assert not (results / "navier_stokes.csv").exists()
    # 2) resumed: the failed case is skipped, the other one runs
    s2 = database.run_ns_database(results, cases_dir, case_ids=[a, b], on_case=seen.append, **kw)
    assert s2["skipped_failed"] == [a] and s2["ran"] == 1 and s2["succeeded"] == 1
    rec = records.read_record(results / "cases" / f"{b}.json")
    assert rec["schema_version"] == 2 and rec["status"] == "done"
    assert 0.3 < rec["means"]["periods-2-n"]["CL"] < 4.0
    assert rec["solver"]["version"].startswith("v") and rec["point"]["aspect_ratio"] == 4.0
    ds = Dataset.load(results / "navier_stokes.csv")
    assert ds.case_ids == [b] and ds.provenance["level"] == ["tiny"]
    assert int(ds.provenance["cells"][0]) > 1000 and int(ds.provenance["time_steps"][0]) > 20
    # 3) nothing left to run: finished cases are not rerun
    s3 = database.run_ns_database(results, cases_dir, case_ids=[a, b], **kw)
    assert s3["ran"] == 0 and s3["to_run"] == 0
    # 4) results dir lost but case dirs kept: read back, not rerun
    rec_b_mtime = (cases_dir / rec["case_dir"] / "marsflap_results.json").stat().st_mtime
    (results / "cases" / f"{b}.json").unlink()
    s4 = database.run_ns_database(results, cases_dir, case_ids=[b], **kw)
    assert s4["ran"] == 1 and s4["succeeded"] == 1       # the case directory is read back, not rerun
    assert rec_b_mtime == (cases_dir / rec["case_dir"] / "marsflap_results.json").stat().st_mtime
    assert records.read_record(results / "cases" / f"{b}.json")["means"]["periods-2-n"]["CL"] == \
        rec["means"]["periods-2-n"]["CL"]
    # 5) --retry-failed runs the failed case again
    s5 = database.run_ns_database(results, cases_dir, case_ids=[a, b], retry_failed=True, **kw)
    assert s5["ran"] == 1 and s5["succeeded"] == 1
    assert Dataset.load(results / "navier_stokes.csv").case_ids == [a, b]


def test_resume_from_committed_records_without_case_dirs(tmp_path):
    """Another machine: the committed records say done (settings written before RunSettings grew
    fields), no case directories: nothing is rerun; a failed record is skipped, not retried."""
    by_id = {c[0]: c for c in grid.grid_cases()}
    (tmp_path / "r" / "cases").mkdir(parents=True)
    for cid, status in (("AR0_k0_Re0", "done"), ("AR2_k2_Re2", "done"), ("AR1_k1_Re1", "failed")):
        rec = _fake_record(*by_id[cid], status=status)
        rec["settings"] = {k: v for k, v in rec["settings"].items()
                           if k not in ("extend_to", "cycle_tolerance")}
        (tmp_path / "r" / "cases" / f"{cid}.json").write_text(json.dumps(rec))
    s = database.run_ns_database(tmp_path / "r", tmp_path / "c", level="tiny", n_periods=2,
                                  case_ids=["AR0_k0_Re0", "AR2_k2_Re2", "AR1_k1_Re1"])
    assert s["pending"] == 0 and s["read_back"] == 2 and s["skipped_failed"] == ["AR1_k1_Re1"]
    assert s["dataset_cases"] == 2
    # other settings (another level) do not count as done
    s2 = database.run_ns_database(tmp_path / "r", tmp_path / "c", level="coarse", n_periods=2,
                                   case_ids=["AR0_k0_Re0"], limit=0)
    assert s2["pending"] == 1 and s2["to_run"] == 0 and s2["skipped_failed"] == []
    from marsflap.cfd.settings import RunSettings
    assert not records.same_settings(RunSettings(level="coarse").to_dict(), RunSettings())


def test_first_two_period_data_set_needs_the_recorded_means():
    """issue 11, item 4: a record without CL_first_two_periods is named, not a TypeError."""
    from pathlib import Path
    recs = database.load_records(Path(__file__).resolve().parents[2] / "runs" / "results" / "ns_database")
    one = dict(list(recs.items())[:3])
    ds = database.dataset_from_records(one, averaging="first-two-periods")
    assert list(ds.outputs) == ["CL"] and "eq. 2" in ds.source["averaging"]
    assert "CP_aero_flap" in ds.source["not_available"]
    cid = next(iter(one))
    broken = {k: json.loads(json.dumps(v)) for k, v in one.items()}
    del broken[cid]["means"]["first-two-periods"]["CL"]
    with pytest.raises(ValueError, match=f"NS case {cid}: results has no finite CL_first_two_periods"):
        database.dataset_from_records(broken, averaging="first-two-periods")
    with pytest.raises(ValueError, match="averaging = 'last' is unknown"):
        database.dataset_from_records(one, averaging="last")
