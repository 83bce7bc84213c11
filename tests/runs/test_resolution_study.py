"""The resolution-study run script (Appendix A analogue): per-design results folder, bad levels, a run
on the tiny mesh and its read-back, summaries of committed records.  The library it runs
(``marsflap.campaign.resolution_study``) is tested in tests/campaign/test_resolution_study.py."""

import csv
import json
from pathlib import Path

import pytest

from marsflap.cfd.testing import require_openfoam

from marsflap.campaign import resolution_study as rs
from marsflap.campaign.designs import sized_design

from script_loader import load_script


def read_rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_bad_level_is_refused(capsys):
    mod = load_script("resolution_study")
    with pytest.raises(SystemExit):
        mod.main(["--levels", "medium,superfine"])
    assert "'superfine' is not a mesh level" in capsys.readouterr().err


def test_another_design_records_in_its_own_folder(tmp_path, capsys):
    """Without finished cases a read-back records nothing and says so; the folder is named by design."""
    mod = load_script("resolution_study")
    rc = mod.main(["--summarise-only", "--mass", "0.5", "--aspect-ratio", "3", "--k", "0.3",
                   "--out", str(tmp_path / "o")])
    out = capsys.readouterr().out
    assert rc == 1 and "nothing recorded" in out
    assert str(mod.RESULTS / "m500g_AR3_k0.3") in out
    assert not (mod.RESULTS / "m500g_AR3_k0.3").exists()


def test_tiny_mesh_case_runs_and_reads_back(tmp_path):
    require_openfoam()
    mod = load_script("resolution_study")
    args = ["--parts", "mesh", "--levels", "tiny", "--n-procs", "1", "--out", str(tmp_path / "o"),
            "--results", str(tmp_path / "rec")]
    assert mod.main(args) == 0
    # a second run with the finished case directory in place reads it back (it used to raise
    # UnboundLocalError on finished_results, which stopped every later pass of the box study)
    assert mod.main(args) == 0
    first = json.loads((tmp_path / "rec" / "summary.json").read_text())
    assert first["design"]["mass"] == 0.01 and first["design"]["Re"] == pytest.approx(857.1, abs=0.1)
    rows = read_rows(tmp_path / "rec" / "results.csv")
    assert len(rows) == 1 and rows[0]["status"] == "done" and rows[0]["level"] == "tiny"
    cl = float(rows[0]["CL_mean"])
    assert 0.5 < cl < 2.0          # tiny mesh: coarse, but the right size (1.0 at medium)
    assert (tmp_path / "rec" / "resolution_study.png").stat().st_size > 0
    # the one-page index of the mesh checks lists the study (a single level: no change to report)
    from marsflap.campaign.resolution_report import write_checks_index
    index = write_checks_index(tmp_path / "rec").read_text()
    assert "| 10 g | 4 | 0.2 | 35.8 | 857 |" in index and "none of those run" in index
    # a summary of the recorded case reproduces the recorded <CL> without running OpenFOAM
    (tmp_path / "rec" / "results.csv").unlink()
    assert mod.main(args + ["--summarise-only"]) == 0
    assert float(read_rows(tmp_path / "rec" / "results.csv")[0]["CL_mean"]) == cl
    # a read-back from an out folder without the case directories reads the per-case records
    before = read_rows(tmp_path / "rec" / "results.csv")
    assert mod.main(args[:-2] + ["--results", str(tmp_path / "rec"), "--out", str(tmp_path / "empty"),
                                 "--summarise-only"]) == 0
    assert read_rows(tmp_path / "rec" / "results.csv")[0]["CL_mean"] == before[0]["CL_mean"]
    # without the records too, the recorded results are kept as they are
    import shutil
    shutil.rmtree(tmp_path / "rec" / "cases")
    before = (tmp_path / "rec" / "results.csv").read_text()
    assert mod.main(args[:-2] + ["--results", str(tmp_path / "rec"), "--out", str(tmp_path / "empty"),
                                 "--summarise-only"]) == 1
    assert (tmp_path / "rec" / "results.csv").read_text() == before


def test_study_resumes_from_its_records_without_case_directories(tmp_path, capsys):
    """A new clone has the committed records but not the case directories: nothing is rerun."""
    require_openfoam()
    import shutil
    mod = load_script("resolution_study")
    args = ["--parts", "mesh", "--levels", "tiny", "--n-procs", "1", "--out", str(tmp_path / "o"),
            "--results", str(tmp_path / "rec")]
    assert mod.main(args) == 0
    from marsflap.campaign import records
    raw = records.read_record(next((tmp_path / "rec" / "cases").glob("mesh_tiny_*.json")))
    assert raw["schema_version"] == 2 and raw["design"]["derived"]["aspect_ratio"] == pytest.approx(4.0)
    assert raw["settings"]["level"] == "tiny" and raw["solver"]["version"].startswith("v")
    rec = records.flat_results(raw)
    assert {"CL_mean", "CP_aero_flap", "CP_aero_pitch", "CL_first_two_periods"} <= set(rec)
    assert "log" not in rec
    # phase-resolved C_L, C_D, C_M over the averaged period (issue 13): 64 bins, their mean the window mean
    hist = raw["histories"]["phase_binned"]
    assert hist["n_bins"] == 64 and {"CL", "CD", "CM_flap", "CM_pitch"} <= set(hist)
    assert sum(hist["CL"]) / 64 == pytest.approx(rec["CL_mean"], rel=1e-3)
    assert min(hist["CD"]) > -0.5 * max(hist["CD"])           # drag opposes the motion most of the cycle
    shutil.rmtree(tmp_path / "o")
    capsys.readouterr()
    assert mod.main(args) == 0
    assert "read back from its record" in capsys.readouterr().out
    assert not (tmp_path / "o" / "cases").exists() or not any((tmp_path / "o" / "cases").iterdir())
    row = read_rows(tmp_path / "rec" / "results.csv")[0]
    assert float(row["CL_mean"]) == pytest.approx(rec["CL_mean"], rel=1e-12)
    assert float(row["CP_aero_flap"]) == pytest.approx(rec["CP_aero_flap"], rel=1e-12)


def test_refinement_option_plans_edges_cases_in_a_suffixed_folder(tmp_path, capsys):
    """--refinement edges: every planned case carries it (a new identity), uniform plans keep the
    recorded case names, and the results folder gets the suffix only when not uniform."""
    mod = load_script("resolution_study")
    uniform = rs.plan(["mesh", "time", "periods"], "medium")
    edges = rs.plan(["mesh", "time", "periods"], "medium", refinement="edges")
    assert [(s, st.level, st.max_courant) for s, st in edges] == \
        [(s, st.level, st.max_courant) for s, st in uniform]
    assert {st.refinement for _, st in edges} == {"edges"}
    assert all("refinement" not in st.identity() for _, st in uniform)
    # the uniform plan names the recorded cases of the 10 g / AR 4 / k 0.6 study
    design, _ = sized_design(0.01, 4.0, 0.6, fixed_cl=rs.STUDY_CL)
    recorded = mod.RESULTS / "m10g_AR4_k0.6" / "cases"
    for s, st in rs.plan(["mesh"], "medium", levels=["coarse", "medium", "baseline", "fine"]):
        from marsflap.campaign.records import read_record
        rec = read_record(recorded / rs.record_name(s, st))
        assert design.case_name(st.identity()) == rec["case_dir"]
    for argv, folder in [(["--aspect-ratio", "3", "--k", "0.3", "--mass", "0.5"], "m500g_AR3_k0.3_edges"),
                         ([], "m10g_AR4_k0.2_edges"),
                         (["--Re", "200", "--aspect-ratio", "2", "--k", "0.6"], "AR2_k0.6_Re200_edges")]:   # a design no study runs
        rc = mod.main(["--summarise-only", "--refinement", "edges", "--out", str(tmp_path / "o"), *argv])
        out = capsys.readouterr().out
        assert rc == 1 and str(mod.RESULTS / folder) in out
        assert not (mod.RESULTS / folder).exists()
    with pytest.raises(SystemExit):
        mod.main(["--refinement", "boxes"])
    assert "invalid choice: 'boxes'" in capsys.readouterr().err


def test_a_run_of_one_part_summarises_the_whole_study_and_leaves_the_records(tmp_path):
    """The solver pass alone (box_study's tuning stage) once rewrote the centre's summary with its own
    cases only, which dropped the mesh ladder from box_gci.md; a summary now holds every recorded part,
    and a record only read back is not rewritten (committed centre records, no OpenFOAM)."""
    import shutil
    src = Path(__file__).resolve().parents[2] / "runs/results/resolution_study/AR4_k0.4_Re1225/cases"
    shutil.copytree(src, tmp_path / "rec" / "cases")
    before = {p.name: p.read_bytes() for p in (tmp_path / "rec" / "cases").glob("*.json")}
    mod = load_script("resolution_study")
    assert mod.main(["--Re", "1225", "--aspect-ratio", "4", "--k", "0.4", "--parts", "solver", "--summarise-only",
                     "--results", str(tmp_path / "rec"), "--out", str(tmp_path / "o")]) == 0
    summary = json.loads((tmp_path / "rec" / "summary.json").read_text())
    assert [g["levels"][0] for g in summary["grid_convergence"]] == ["baseline", "fine", "extra-fine"]
    studies = {r["study"] for r in read_rows(tmp_path / "rec" / "results.csv")}
    assert {"mesh", "solver", "solver_ncorr1"} <= studies
    assert {p.name: p.read_bytes() for p in (tmp_path / "rec" / "cases").glob("*.json")} == before


def test_time_step_table_holds_time_steps_only(tmp_path):
    """The solver-settings variants (also at maxCo 1 on the medium level) once appeared in the time-step
    table as 'maxCo 1 -> 1' rows; the table is the maxCo ladder 2 -> 1 -> 0.5 -> 0.25 alone (committed
    centre records, no OpenFOAM)."""
    import shutil
    src = Path(__file__).resolve().parents[2] / "runs/results/resolution_study/AR4_k0.4_Re1225/cases"
    shutil.copytree(src, tmp_path / "rec" / "cases")
    mod = load_script("resolution_study")
    assert mod.main(["--Re", "1225", "--aspect-ratio", "4", "--k", "0.4", "--parts", "time", "--summarise-only",
                     "--results", str(tmp_path / "rec"), "--out", str(tmp_path / "o")]) == 0
    summary = json.loads((tmp_path / "rec" / "summary.json").read_text())
    assert [(v["max_courant"], v["next_smaller"]) for v in summary["time_step"]] == [(2.0, 1.0), (1.0, 0.5),
                                                                                      (0.5, 0.25)]
    assert summary["time_step"][1]["rel_change"] == pytest.approx(1.0 - 1.7652 / 1.7958, abs=2e-4)  # vs the smaller step
