"""The resolution study as a plan run by the batch runner (``marsflap.campaign.resolution_study``):
the plan and its record names, the results folders, the read-back of committed records and the grid
convergence of recorded rows; no OpenFOAM."""

import shutil
from pathlib import Path

import pytest

from marsflap.campaign import resolution_report as report
from marsflap.campaign import resolution_study as rs
from marsflap.campaign.designs import mass_for_reynolds, sized_design

STUDIES = Path(__file__).resolve().parents[2] / "runs" / "results" / "resolution_study"


def test_plan_restricts_the_mesh_levels():
    full = rs.plan(["mesh", "time", "periods"], "medium")
    assert [st.level for s, st in full if s == "mesh"] == ["tiny", "coarse", "medium", "baseline", "fine"]
    only = rs.plan(["mesh"], "medium", levels=["coarse", "fine"])
    assert [(s, st.level) for s, st in only] == [("mesh", "coarse"), ("mesh", "fine")]
    assert [st.level for s, st in rs.plan(["mesh", "extra"], "medium", levels=["extra-fine"])] == ["extra-fine"]


def test_solver_part_plans_the_defaults_beside_each_variant_with_distinct_records():
    cases = rs.plan(["solver"], "baseline", solver_level="medium")
    assert [s for s, _ in cases] == ["solver"] * 4 and {st.level for _, st in cases} == {"medium"}
    names = [rs.record_name(s, st) for s, st in cases]
    assert names[0] == "solver_medium_Co1_P2.json" and len(set(names)) == 4
    assert names[1:] == ["solver_medium_Co1_P2_ptol1e-05.json", "solver_medium_Co1_P2_ncorr1.json",
                         "solver_medium_Co1_P2_scotch.json"]
    # the mesh part's records keep their names (no suffix for the default settings)
    assert rs.record_name("mesh", rs.plan(["mesh"], "medium", levels=["medium"])[0][1]) == "mesh_medium_Co1_P2.json"
    # the batch's case ids are the record names' stems, each case with its own settings
    design, _ = sized_design(0.01, 4.0, 0.2, fixed_cl=rs.STUDY_CL)
    batch = rs.study_cases(design, cases)
    assert [c.case_id + ".json" for c in batch] == names and [c.settings for c in batch] == [st for _, st in cases]


def test_design_by_reynolds_number():
    m = mass_for_reynolds(15000.0, 2.0, 0.6)
    _, info = sized_design(m, 2.0, 0.6, fixed_cl=rs.STUDY_CL)
    assert info["Re"] == pytest.approx(15000.0, rel=1e-9)
    with pytest.raises(ValueError, match="Re = -1.0 must be a positive finite"):
        mass_for_reynolds(-1.0, 2.0, 0.6)


def test_results_folders_of_the_committed_layout(tmp_path):
    assert rs.results_folder(tmp_path, *rs.DEFAULT_DESIGN) == tmp_path
    assert rs.results_folder(tmp_path, 0.5, 3.0, 0.3) == tmp_path / "m500g_AR3_k0.3"
    assert rs.results_folder(tmp_path, 1.0, 4.0, 0.4, Re=1225.0) == tmp_path / "AR4_k0.4_Re1225"
    assert rs.results_folder(tmp_path, *rs.DEFAULT_DESIGN, refinement="edges") == tmp_path / "m10g_AR4_k0.2_edges"
    assert rs.results_folder(tmp_path, 1.0, 2.0, 0.6, Re=100.0, refinement="edges2") == tmp_path / "AR2_k0.6_Re100_edges2"


def test_grid_convergence_of_recorded_rows():
    rows = [{"level": lv, "cells_per_chord": n, "CL_mean": 2 - 3 / n ** 2, "CP_aero_flap": 1 + 1 / n,
             "CP_aero_pitch": None} for lv, n in (("coarse", 6.0), ("medium", 8.0), ("baseline", 10.0))]
    (g,) = rs.grid_convergence(rows)
    assert g["levels"] == ["baseline", "medium", "coarse"]
    assert g["CL_mean"]["p_observed"] == pytest.approx(2.0, rel=1e-6)
    assert g["CL_mean"]["phi_ext"] == pytest.approx(2.0, rel=1e-9)
    assert g["CP_aero_flap"]["p_observed"] == pytest.approx(1.0, rel=1e-6)
    assert "CP_aero_pitch" not in g


def test_committed_records_read_back_without_running_or_writing(tmp_path):
    """The committed centre study: every planned case of its mesh ladder is read back from its record
    (the case directories are gone), nothing is created, and the summary holds the recorded numbers."""
    shutil.copytree(STUDIES / "AR4_k0.4_Re1225" / "cases", tmp_path / "rec" / "cases")
    before = {p.name: p.read_bytes() for p in (tmp_path / "rec" / "cases").glob("*.json")}
    design, info = sized_design(mass_for_reynolds(1225.0, 4.0, 0.4), 4.0, 0.4, fixed_cl=rs.STUDY_CL)
    planned = rs.plan(["mesh", "extra"], "medium", levels=["coarse", "medium", "baseline", "fine", "extra-fine"])
    rows, read_back, ran = rs.run_study(design, planned, tmp_path / "rec", tmp_path / "o" / "cases",
                                        summarise_only=True)
    assert ran == [] and read_back == [c.case_id for c in rs.study_cases(design, planned)]
    assert [r["level"] for r in rows] == ["coarse", "medium", "baseline", "fine", "extra-fine"]
    assert all(r["status"] == "done" for r in rows) and not (tmp_path / "o").exists()
    summary = report.summarise(rows, info, "medium", tmp_path / "rec")
    assert [g["levels"][0] for g in summary["grid_convergence"]] == ["baseline", "fine", "extra-fine"]
    assert {p.name: p.read_bytes() for p in (tmp_path / "rec" / "cases").glob("*.json")} == before
    # another design's plan finds none of these records (the case directory name differs)
    other, _ = sized_design(0.01, 4.0, 0.4, fixed_cl=rs.STUDY_CL)
    assert rs.run_study(other, planned, tmp_path / "rec", tmp_path / "o" / "cases", summarise_only=True)[0] == []


def test_plan_covers_the_box_in_passes():
    steps = rs.box_plan()
    mesh = [argv for name, argv in steps if name == "mesh"]
    points = {(float(a[a.index("--aspect-ratio") + 1]), float(a[a.index("--k") + 1]), float(a[a.index("--Re") + 1]))
              for a in mesh}
    assert points == {(ar, k, re) for ar in (2.0, 6.0) for k in (0.2, 0.6) for re in (100.0, 15000.0)} | {(4.0, 0.4, 1225.0)}
    assert [name for name, _ in steps] == sorted((name for name, _ in steps), key=rs.BOX_PASSES.index)
    assert sum(name == "extra" for name, _ in steps) == 9 and sum(name == "edges" for name, _ in steps) == 2
    assert [a for name, a in steps if name == "time"][0][-2:] == ["--time-level", "baseline"]


    with pytest.raises(ValueError, match="pass 'superfine' is unknown"):
        rs.box_plan(["mesh", "superfine"])
