"""Run scripts of the NS database: batch script (options, per-path git commit), training on a
partial set (install refused, model selectable by path), quasi-steady vs NS comparison, and the
Fig. 6 verification with the closing-the-loop round on the tiny mesh."""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from marsflap.cfd.settings import RunSettings
from marsflap.cfd.testing import require_openfoam
from marsflap.campaign import database, designs
from marsflap.campaign.ns_comparisons import compare_mesh_levels
from marsflap.surrogate import grid, registry
from marsflap.surrogate.dataset import Dataset

from script_loader import load_script  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


load = load_script


def synthetic_ns_results(path, case_ids, fn, level="tiny"):
    """A results directory of finished records whose outputs are fn(case_id, AR, k, Re) (no OpenFOAM)."""
    (path / "cases").mkdir(parents=True)
    by_id = {c[0]: c for c in grid.grid_cases()}
    for cid in case_ids:
        _, ar, k, re = by_id[cid]
        d = designs.grid_design(ar, k, re)
        cl, cpf, cpp = fn(cid, ar, k, re)
        rec = {"case_id": cid, "aspect_ratio": ar, "reduced_frequency": k, "Re": re, "status": "done",
               "design": d.to_dict(), "settings": RunSettings(level=level, n_periods=2).to_dict(),
               "case_dir": d.case_name(), "solver": "synthetic", "solver_version": "test",
               "results": {"CL_mean": cl, "CP_aero_flap": cpf, "CP_aero_pitch": cpp, "cells": 1,
                           "n_steps": 1, "steps_per_period": 1.0, "n_periods": 2,
                           "cycle_change_CL": 0.0, "wall_s": 0.0, "n_procs": 1}}
        (path / "cases" / f"{cid}.json").write_text(json.dumps(rec))
    return database.write_dataset(path)


def test_ns_database_cli_checks_options():
    mod = load("ns_database")
    with pytest.raises(SystemExit):
        mod.parse_args(["--n-periods", "1"])
    with pytest.raises(SystemExit):
        mod.parse_args(["--level", "enormous"])
    assert mod.chosen_level() == json.loads(
        (ROOT / "runs/results/resolution_study/summary.json").read_text())["chosen_level"]


def test_git_commit_commits_only_the_results_directory(tmp_path):
    mod = load("ns_database")
    git = lambda *a: subprocess.run(["git", *a], cwd=tmp_path, check=True, capture_output=True,  # noqa: E731
                                    text=True).stdout
    git("init", "-q")
    git("config", "user.email", "t@t")
    git("config", "user.name", "t")
    (tmp_path / "other.txt").write_text("someone else's work")
    git("add", "other.txt")                      # staged by another engineer, not to be committed
    res = tmp_path / "results"
    res.mkdir()
    (res / "a.json").write_text("{}")
    assert mod.git_commit([res], "case a", cwd=tmp_path) is True
    assert git("show", "--name-only", "--format=", "HEAD").split() == ["results/a.json"]
    assert "other.txt" in git("diff", "--cached", "--name-only")
    assert mod.git_commit([res], "nothing new", cwd=tmp_path) is False


def test_train_on_partial_set_refuses_install_and_selects_by_path(tmp_path):
    ids = [c[0] for c in designs.ordered_grid_cases("interleaved")[:30]]
    synthetic_ns_results(tmp_path / "res", ids,
                         lambda cid, ar, k, re: (0.8 + 0.05 * ar + 0.1 * np.log10(re) / 4, 1.0 + k, 0.3 + 0.1 * ar))
    ds = Dataset.load(tmp_path / "res" / "navier_stokes.csv")
    assert ds.n_cases == 30 and len(ds.split["test_case_ids"]) >= 1
    mod = load("train_ns_surrogate")
    shipped = registry.NS_MODEL_DIR / "CL.npz"
    stamp = shipped.stat().st_mtime_ns if shipped.exists() else None
    with pytest.raises(SystemExit, match="refused"):
        mod.main(["--dataset", str(tmp_path / "res" / "navier_stokes.csv"), "--install"])
    assert (shipped.stat().st_mtime_ns if shipped.exists() else None) == stamp    # nothing written
    out = tmp_path / "model"
    assert mod.main(["--dataset", str(tmp_path / "res" / "navier_stokes.csv"), "--out", str(out),
                     "--members", "1", "--adam-steps", "300", "--lbfgs-steps", "100",
                     "--no-progress", "--record", str(tmp_path / "rec")]) == 0
    summary = json.loads((tmp_path / "rec" / "metrics.json").read_text())
    assert summary["complete"] is False and summary["installed"] is False
    m = summary["metrics"]["CL"]
    assert m["test_eq7"]["n_cases"] == len(ds.split["test_case_ids"])
    assert m["test_eq7"]["mean_percent"] < 5.0          # a smooth function is learnt
    assert "| paper <CL>" in (tmp_path / "rec" / "metrics.md").read_text()
    ens = registry.load_ensemble(str(out), "CL")
    assert ens.manifest["trained_on"]["dataset"] == "navier_stokes"
    assert ens.manifest["fidelity"] == "high"


def test_compare_qs_ns_table(tmp_path):
    qs = Dataset.load(registry.MODELS["quasi-steady"] / "quasi_steady.csv")
    qi = {c: i for i, c in enumerate(qs.case_ids)}
    ids = ["AR0_k0_Re0", "AR2_k2_Re2", "AR4_k4_Re4"]
    # NS = 1.25 x quasi-steady: eq. 7 difference (NS - QS)/NS = 20 %
    synthetic_ns_results(tmp_path / "res", ids, lambda cid, ar, k, re: tuple(
        1.25 * qs.outputs[q][qi[cid]] for q in ("CL", "CP_aero_flap", "CP_aero_pitch")))
    mod = load("compare_qs_ns")
    out = tmp_path / "cmp"
    assert mod.main(["--ns", str(tmp_path / "res" / "navier_stokes.csv"), "--out", str(out)]) == 0
    rows = list(__import__("csv").DictReader((out / "compare_qs_ns.csv").open()))
    assert [r["case_id"] for r in rows] == ids
    assert all(float(r["CL_diff_pct"]) == pytest.approx(20.0) for r in rows)
    assert all(r["CL_verdict"] == "quasi-steady off by more than 10 %" for r in rows)
    s = json.loads((out / "summary.json").read_text())
    assert s["by_quantity"]["CP_aero_pitch"]["max_abs_pct"] == pytest.approx(20.0)
    assert set(s["by_level"]["aspect_ratio"]) == {"2", "4", "6"}
    assert (out / "compare_qs_ns.png").stat().st_size > 0


def test_compare_mesh_levels(tmp_path):
    """Point by point over the cases finished in both sets; the finer level is the reference."""
    ids = ["AR0_k0_Re0", "AR0_k2_Re4", "AR4_k4_Re4"]
    base = lambda cid, ar, k, re: (1.0 + k, 2.0 + ar / 10, 0.5)        # noqa: E731
    synthetic_ns_results(tmp_path / "tiny", ids, base, level="tiny")
    # the finer set has two of the three cases, <CL> 25 % and C_P,flap 20 % higher
    synthetic_ns_results(tmp_path / "coarse", ids[:2], lambda *a: (1.25 * base(*a)[0], 1.2 * base(*a)[1], 0.5),
                         level="coarse")
    mod = load("compare_mesh_levels")
    out = tmp_path / "cmp"
    assert mod.main(["--coarse", str(tmp_path / "tiny" / "navier_stokes.csv"),
                     "--fine", str(tmp_path / "coarse" / "navier_stokes.csv"), "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert (s["coarse_level"], s["fine_level"], s["n_cases"]) == ("tiny", "coarse", 2)
    assert s["by_quantity"]["CL"]["mean_pct"] == pytest.approx(20.0)            # (1.25 - 1)/1.25
    assert s["by_quantity"]["CP_aero_flap"]["max_pct"] == pytest.approx(100 * 0.2 / 1.2)
    assert s["by_quantity"]["CP_aero_pitch"]["max_pct"] == pytest.approx(0.0)
    rows = list(__import__("csv").DictReader((out / "compare_mesh_levels.csv").open()))
    assert [r["case_id"] for r in rows] == ids[:2] and float(rows[0]["CL_tiny"]) == pytest.approx(1.2)
    assert "| AR0_k0_Re0 | 2 | 0.2 | 100 |" in (out / "compare_mesh_levels.md").read_text()
    with pytest.raises(ValueError, match="both data sets are at level 'tiny'"):
        compare_mesh_levels(tmp_path / "tiny" / "navier_stokes.csv", tmp_path / "tiny" / "navier_stokes.csv", tmp_path)


def test_fig6_quick_with_closing_the_loop(tmp_path):
    require_openfoam()
    mod = load("fig6_ns_verification")
    out = tmp_path / "fig6"
    assert mod.main(["--quick", "--close-loop", "--out", str(out), "--no-progress",
                     "--record", str(tmp_path / "rec")]) == 0
    s = json.loads((tmp_path / "rec" / "summary.json").read_text())
    assert s["level"] == "tiny" and s["n_designs"] == 2 and s["spread"]["n"] == 2
    sized = [r for r in s["rows"] if r["round"] == "sized"]
    for r in sized:
        # sized with the default (NS-trained, medium mesh) surrogate, checked on the tiny mesh
        assert r["ok"] and 0.5 < r["lift_to_weight_NS"] < 2.0
        # the sizing balanced 2<L> = W with the surrogate: 2<L>_NS/W = <CL>_NS/<CL>_surrogate
        assert r["lift_to_weight_NS"] == pytest.approx(r["CL_NS"] / r["CL_surrogate"], rel=1e-9)
        if abs(r["lift_to_weight_NS"] - 1) > 0.1:
            assert "eq. 7" in r["why_outside_band"]
    cl = s["closed_loop"]
    assert cl["n_appended"] == 2 and cl["spread"]["n"] == 2
    assert cl["n_base"] == 125 and "spread_shrinks" in cl
    # design by design: what the retrained model changed, consistent with the two rounds' rows
    ch = cl["changes"]
    assert ch["n"] == 2 and len(ch["per_design"]) == 2 and 0 <= ch["n_closer_to_1"] <= 2
    after = [r for r in s["rows"] if r["round"] == "closed loop"]
    for c, a, b in zip(ch["per_design"], sized, after):
        assert c["CL_NS_change_pct"] == pytest.approx(100 * (b["CL_NS"] / a["CL_NS"] - 1))
        assert c["abs_dev_after"] == pytest.approx(abs(b["lift_to_weight_NS"] - 1))
    assert cl["model_dir"] == str((out / "model_closed_loop").resolve())     # outside the repository
    # the retrained model was trained on the base set plus the two verified designs
    ens = registry.load_ensemble(cl["model_dir"], "CL")
    assert ens.manifest["trained_on"]["n_train"] == 100 + 2
    assert (out / "fig6.png").stat().st_size > 0 and (tmp_path / "rec" / "fig6.md").exists()


def test_fig6_is_resumable_from_its_records(tmp_path):
    """A rerun takes each design from its recorded NS result (here a clean clone: no case dirs),
    and a stop time before the first case leaves the closing-the-loop round for later."""
    require_openfoam()
    mod = load("fig6_ns_verification")
    rec = tmp_path / "rec"
    assert mod.main(["--quick", "--out", str(tmp_path / "a"), "--no-progress", "--record", str(rec)]) == 0
    first = json.loads((rec / "summary.json").read_text())
    saved = sorted((rec / "cases").glob("*.json"))
    from marsflap.campaign.records import read_record
    assert len(saved) == 2 and all(read_record(p)["status"] == "done" for p in saved)
    assert all(read_record(p)["schema_version"] == 2 for p in saved)
    assert all(read_record(p)["solver"]["version"].startswith("v") for p in saved)
    # a fresh out dir (no OpenFOAM case directories) and a stop time in the past: nothing may run
    assert mod.main(["--quick", "--out", str(tmp_path / "b"), "--no-progress", "--record", str(rec),
                     "--stop-at", "00:00"]) == 0
    again = json.loads((rec / "summary.json").read_text())
    assert [r["lift_to_weight_NS"] for r in again["rows"]] == [r["lift_to_weight_NS"] for r in first["rows"]]
    assert again["n_not_run"] == 0
    assert not list((tmp_path / "b" / "cases").glob("*/system"))      # no case was written


def test_fig6_stopped_before_a_case_defers_the_loop(tmp_path):
    mod = load("fig6_ns_verification")
    with pytest.raises(SystemExit):
        mod.parse_args(["--commit"])                     # nothing to commit from
    with pytest.raises(SystemExit):
        mod.parse_args(["--stop-at", "25:00"])
    require_openfoam()
    assert mod.main(["--quick", "--close-loop", "--out", str(tmp_path / "o"), "--no-progress",
                     "--record", str(tmp_path / "rec"), "--stop-at", "00:00"]) == 0
    s = json.loads((tmp_path / "rec" / "summary.json").read_text())
    assert s["n_not_run"] == 2 and "pending" in s["closed_loop"]
    assert not list((tmp_path / "rec" / "cases").glob("*.json"))


def test_train_on_the_first_two_period_means(tmp_path):
    """--averaging first-two-periods (issue 11, item 4): the data set is rebuilt from the records'
    CL_first_two_periods, <CL> only, and the manifest says which window its means are over."""
    ids = [c[0] for c in designs.ordered_grid_cases("interleaved")[:30]]
    synthetic_ns_results(tmp_path / "res", ids,
                         lambda cid, ar, k, re: (0.8 + 0.05 * ar + 0.1 * np.log10(re) / 4, 1.0 + k, 0.3 + 0.1 * ar))
    for p in (tmp_path / "res" / "cases").glob("*.json"):
        rec = json.loads(p.read_text())
        rec["results"]["CL_first_two_periods"] = 1.1 * rec["results"]["CL_mean"]
        p.write_text(json.dumps(rec))
    mod = load("train_ns_surrogate")
    with pytest.raises(SystemExit, match="refused"):
        mod.main(["--dataset", str(tmp_path / "res" / "navier_stokes.csv"), "--install",
                  "--averaging", "first-two-periods"])
    out = tmp_path / "model"
    assert mod.main(["--dataset", str(tmp_path / "res" / "navier_stokes.csv"), "--out", str(out),
                     "--members", "1", "--adam-steps", "300", "--lbfgs-steps", "100", "--no-progress",
                     "--averaging", "first-two-periods"]) == 0
    assert registry.available_outputs(str(out)) == ["CL"]
    ds = Dataset.load(out / "navier_stokes_first_two_periods.csv")
    periodic = Dataset.load(tmp_path / "res" / "navier_stokes.csv")
    np.testing.assert_allclose(ds.outputs["CL"], 1.1 * periodic.outputs["CL"], rtol=1e-12)
    man = registry.load_ensemble(str(out), "CL").manifest
    assert "first two periods" in man["averaging"] and "eq. 2" in man["averaging"]
    assert man["k_convention"] == "paper"
    assert json.loads((out / "training_summary.json").read_text())["averaging"] == "first-two-periods"
    assert "Means: cycle means over the first two periods" in (out / "metrics.md").read_text()


def test_ns_database_script_runs_a_tiny_case_into_a_schema_2_record(tmp_path, capsys):
    require_openfoam()
    mod = load("ns_database")
    assert mod.parse_args(["--executor", "mpi"]).executor == "mpi"
    with pytest.raises(SystemExit):
        mod.parse_args(["--executor", "threads"])
    args = ["--level", "tiny", "--n-periods", "2", "--n-procs", "1", "--case-ids", "AR0_k4_Re0",
            "--results", str(tmp_path / "r"), "--cases", str(tmp_path / "c"), "--no-progress"]
    assert mod.main(args) == 0
    from marsflap.campaign.records import read_record
    rec = read_record(tmp_path / "r" / "cases" / "AR0_k4_Re0.json")
    cl = rec["means"]["periods-2-n"]["CL"]
    assert f"case AR0_k4_Re0 (done, CL {cl:.4f}" in capsys.readouterr().out
    assert Dataset.load(tmp_path / "r" / "navier_stokes.csv").outputs["CL"][0] == cl


def test_train_with_mesh_correction_and_phase_model(tmp_path):
    """--mesh-correction scales every output by the committed correction; --phase trains the phase
    model from the records' phase-binned histories (synthetic v2 records, no OpenFOAM)."""
    from marsflap.campaign import records as rec_mod
    from marsflap.campaign.mesh_correction import load_correction
    from marsflap.surrogate.phase_model import PhaseModel

    res = tmp_path / "res"
    (res / "cases").mkdir(parents=True)
    by_id = {c[0]: c for c in grid.grid_cases()}
    ids = [c[0] for c in designs.ordered_grid_cases("interleaved")[:20]]
    phase = ((np.arange(64) + 0.5) / 64).tolist()
    for cid in ids:
        _, ar, k, re = by_id[cid]
        d = designs.grid_design(ar, k, re)
        tau = np.asarray(phase)
        cl = 1.0 + 0.1 * ar + 0.5 * np.cos(4 * np.pi * tau)
        hist = {"n_bins": 64, "phase": phase, "window_s": [0.0, 1.0], "CL": cl.tolist(),
                "CD": np.zeros(64).tolist(), "CM_flap": (-0.5 * k * np.cos(2 * np.pi * tau)).tolist(),
                "CM_pitch": (0.1 * ar * np.sin(2 * np.pi * tau)).tolist()}
        results = {"CL_mean": float(cl.mean()), "CP_aero_flap": 1.0 + k, "CP_aero_pitch": 0.3 + 0.1 * ar,
                   "n_periods": 4, "period_s": 0.01, "phase_histories": hist, "wall_s": 1.0}
        rec = rec_mod.make_record(cid, d, RunSettings(level="tiny", n_periods=4), "", results,
                                  point={"aspect_ratio": ar, "reduced_frequency": k, "Re": re}, solver_ver="test")
        rec_mod.write_record(res / "cases" / f"{cid}.json", rec)
    database.write_dataset(res)
    mod = load("train_ns_surrogate")
    correction = ROOT / "runs/results/mesh_correction/correction.json"
    out = tmp_path / "model"
    assert mod.main(["--dataset", str(res / "navier_stokes.csv"), "--out", str(out), "--members", "1",
                     "--adam-steps", "200", "--lbfgs-steps", "50", "--no-progress", "--mesh-correction",
                     str(correction), "--phase", "--record", str(tmp_path / "rec")]) == 0
    ens = registry.load_ensemble(str(out), "CL")
    assert "mesh correction" in ens.manifest["label"]
    assert "precision (against marsflap's own finer meshes): mesh-corrected medium data, combined error" in registry.describe(str(out))
    models, _ = load_correction(correction)
    r_cl = models["CL"].evaluate(ens.manifest["training_domain"]["aspect_ratio"][0], 0.2, 100.0)[0]
    assert float(r_cl) != 1.0
    phase_model = PhaseModel.load(out)
    assert phase_model.manifest["label"].count("mesh correction") == 1      # corrected once, labelled once
    assert "Phase-resolved model" in (tmp_path / "rec" / "metrics.md").read_text()
    with pytest.raises(SystemExit, match="--install installs the uncorrected"):
        mod.main(["--dataset", str(res / "navier_stokes.csv"), "--install", "--phase"])
    # --phase-only adds (here: replaces) the phase model and leaves the networks of the means as they are
    before = {p.name: p.read_bytes() for p in out.glob("C*.npz")}
    metrics_md = (out / "metrics.md").read_text()
    assert mod.main(["--dataset", str(res / "navier_stokes.csv"), "--out", str(out), "--members", "1",
                     "--adam-steps", "200", "--lbfgs-steps", "50", "--no-progress", "--phase-only"]) == 0
    assert {p.name: p.read_bytes() for p in out.glob("C*.npz")} == before
    assert (out / "metrics.md").read_text() == metrics_md
    assert "Phase-resolved model added" in (out / "phase_metrics.md").read_text()
    assert "mesh correction" not in PhaseModel.load(out).manifest["label"]
    with pytest.raises(SystemExit, match="no networks of the means"):
        mod.main(["--dataset", str(res / "navier_stokes.csv"), "--out", str(tmp_path / "empty"), "--phase-only"])
    with pytest.raises(SystemExit, match="refused"):
        mod.main(["--dataset", str(res / "navier_stokes.csv"), "--install", "--phase-only"])
