"""runs/ns_kinematics_campaign.py (marsflap.campaign.kinematics_campaign): plan, run (resumable), fit, next, status and the one-command loop
on tiny inputs with the fake solver of tests/kinematics_fake.py (no OpenFOAM, no git)."""

import json
from pathlib import Path
from types import SimpleNamespace

import pytest
from kinematics_fake import fake_ns_case_task
from script_loader import load_script

from marsflap.campaign import batch, records
from marsflap.campaign import kinematics_campaign as kc
from marsflap.campaign import kinematics_fit as kf
from marsflap.campaign import kinematics_plan as kp

TINY_FIT = ["--members", "2", "--adam-steps", "30", "--lbfgs-steps", "5"]


@pytest.fixture
def campaign(tmp_path, monkeypatch):
    """The script's commands at tmp_path locations (the script itself only adds its paths and git)."""
    script = load_script("ns_kinematics_campaign")
    assert script.WHERE.results.name == "ns_kinematics"
    where = kc.Locations(results=tmp_path / "results", out=tmp_path / "out", v2_records=script.WHERE.v2_records,
                         correction=script.WHERE.correction, reference_ladders=tmp_path / "reference")
    calls = []

    def counting(*args):
        calls.append(args[2])
        return fake_ns_case_task(*args)
    monkeypatch.setattr(batch, "ns_case_task", counting)
    return SimpleNamespace(main=lambda argv: kc.main(argv, where), parse_args=kc.parse_args, calls=calls)


def test_plan_run_resume_fit_next_status(campaign, tmp_path, capsys):
    campaign.main(["plan", "--n-start", "16", "--n-test", "6"])
    plan_path = tmp_path / "results" / "plan.json"
    first = plan_path.read_text()
    campaign.main(["plan", "--n-start", "8"])                      # an existing plan is kept
    assert plan_path.read_text() == first and "resumes from it" in capsys.readouterr().out
    campaign.main(["run", "--roles", "train,test", "--no-progress", "--limit", "10"])
    assert len(campaign.calls) == 10
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    assert len(campaign.calls) == 22                               # the 10 finished ones were read back
    recs = records.read_records(tmp_path / "results" / "cases")
    assert len(recs) == 22 and all("delta" in r["point"] and "pitch_amplitude" in r["point"] for r in recs.values())
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    assert len(campaign.calls) == 22
    campaign.main(["fit", "--no-v2-slice", *TINY_FIT])
    curve = json.loads((tmp_path / "results" / "learning_curve.json").read_text())["rows"]
    assert {(r["mode"], r["n_campaign_train"], r["n_test"], r["n_slice"]) for r in curve} == {
        ("ns", 16, 6, 0), ("qs-ratio", 16, 6, 0), ("ns-gp", 16, 6, 0)}
    assert (tmp_path / "results" / "learning_curve.csv").exists()
    assert (tmp_path / "results" / "dataset" / "ns_kinematics_corrected.csv").exists()   # v3: medium x r
    out = capsys.readouterr().out
    assert "fit ns: 16 training cases (0 of the v2 slice), 6 held out" in out
    campaign.main(["next", "--batch-size", "4", "--n-candidates", "128", "--no-v2-slice", *TINY_FIT])
    plan = kp.read_plan(plan_path)
    new = [c for c in plan["cases"] if c["batch"] == 1]
    assert len(new) == 4 and sorted(c["why"].split(":")[0] for c in new) == ["adaptive"] * 2 + ["space-filling"] * 2
    assert "refitting" not in capsys.readouterr().out             # the fit's model matched the data
    s = campaign.main(["status"])
    assert s == 0
    out = capsys.readouterr().out
    assert "budget: 32 of 250 NS cases planned" in out and "train: 16 done, 0 failed, 20 planned" in out


def test_cv_step_chooses_the_settings_the_next_fit_uses(campaign, tmp_path, capsys):
    campaign.main(["plan", "--n-start", "8", "--n-test", "4"])
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    campaign.main(["fit", "--modes", "ns", "--no-v2-slice", *TINY_FIT])
    fit = json.loads((tmp_path / "results" / "fit_summary.json").read_text())["modes"]["ns"]
    assert fit["settings_from"] == "defaults" and fit["settings"]["CL"] == {"hidden": [64, 64], "weight_decay": 1e-6}
    campaign.main(["cv", "--modes", "ns", "--no-v2-slice", "--cv-folds", "2", "--cv-members", "1", "--no-progress",
                   *TINY_FIT])
    cv = json.loads((tmp_path / "results" / "cv.json").read_text())
    r = cv["modes"]["ns"]
    assert r["n_cases"] == 8 and r["n_folds"] == 2 and len(r["results"]) == len(kf.CV_GRID)
    assert "cv ns: best per output" in capsys.readouterr().out
    campaign.main(["fit", "--modes", "ns", "--no-v2-slice", *TINY_FIT])
    fit = json.loads((tmp_path / "results" / "fit_summary.json").read_text())["modes"]["ns"]
    assert fit["settings_from"] == "cross-validation (cv.json)" and fit["settings"] == r["best"]


def test_fit_joins_the_v2_slice_at_the_paper_kinematics(campaign, tmp_path, capsys):
    campaign.main(["plan", "--n-start", "8", "--n-test", "4"])
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    campaign.main(["fit", "--modes", "ns", *TINY_FIT])
    row = json.loads((tmp_path / "results" / "learning_curve.json").read_text())["rows"][0]
    assert row["n_slice"] == 125 and row["n_campaign_train"] == 8 and row["n_train"] == 133
    assert row["CL_vs_3input_mean"] <= row["CL_vs_3input_max"]           # against navier-stokes-v3 at 45 deg / 2
    assert "at A 45 deg / delta 2 against navier-stokes-v3: CL max" in capsys.readouterr().out
    csv = (tmp_path / "results" / "dataset" / "ns_kinematics_corrected.csv").read_text().splitlines()
    slice_rows = [line for line in csv if line.startswith("AR")]
    assert len(slice_rows) == 125 and all(",45.0,2.0," in line for line in slice_rows)


def test_phase_model_on_the_campaign_cases_with_A_in_radians(campaign, tmp_path, capsys):
    campaign.main(["plan", "--n-start", "12", "--n-test", "4"])
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    campaign.main(["phase", "--no-v2-slice", "--members", "2", "--adam-steps", "40", "--lbfgs-steps", "5"])
    out = json.loads((tmp_path / "results" / "phase_fit.json").read_text())
    assert out["n_cases"] == 16 and out["n_test"] == 4 and out["n_slice"] == 0 and out["modes"] >= 1
    assert {"CL_mean_eq7", "CP_aero_flap_from_histories_eq7", "CP_aero_pitch_from_histories_eq7"} <= set(out["metrics_test"])
    phase = json.loads((tmp_path / "out" / "models" / "phase" / "phase.json").read_text())
    assert "phase model on 12 cases (0 of the v2 slice), 4 held out" in capsys.readouterr().out
    from marsflap.surrogate.phase_model import PhaseModel
    model = PhaseModel.load(tmp_path / "out" / "models" / "phase")
    assert list(model.ensembles[0].input_names) == ["aspect_ratio", "reduced_frequency", "Re", "pitch_amplitude", "delta"]
    lo, hi = model.domain["pitch_amplitude"]
    assert 0.4 < lo < hi < 1.2                                     # radians (25-65 deg), as the variable table
    assert phase


def test_ladders_run_and_the_transfer_check_is_written(campaign, tmp_path):
    # a reference ladder at the paper's kinematics, from the same fake solver
    ref = dict(kp.LADDER_CENTRE, pitch_amplitude=45.0, delta=2.0)
    plan = kp.make_plan(n_start=2, n_test=1, ladders=(("AR4_k0.4_Re1225", ref),))
    for study, cases in kp.ladder_batches(plan):
        batch.run_batch(cases, None, tmp_path / "refcases", tmp_path / "reference" / study / "cases", progress=False)
    campaign.main(["plan", "--n-start", "2", "--n-test", "1"])
    campaign.main(["run", "--roles", "ladder", "--no-progress"])
    lad = sorted(p.name for p in (tmp_path / "results" / "ladders").iterdir())
    assert lad == ["AR4_k0.4_Re1225_A30_d1", "AR4_k0.4_Re1225_A60_d3"]
    out = json.loads((tmp_path / "results" / "correction_transfer.json").read_text())
    # the fake solver's mesh factors do not depend on A or delta: the correction transfers
    assert [r["transfers"] for r in out["ladders"]] == [True, True]
    assert "| **transfers** | True |" in (tmp_path / "results" / "correction_transfer.md").read_text()


def test_auto_runs_to_the_budget_and_resumes(campaign, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(kp.ads, "BUDGET", 8 + 4 + 6 + 3)
    argv = ["auto", "--n-start", "8", "--n-test", "4", "--batch-size", "3", "--n-candidates", "64",
            "--no-v2-slice", "--modes", "ns", *TINY_FIT]
    campaign.main(argv)
    plan = kp.read_plan(tmp_path / "results" / "plan.json")
    assert kp.budget_used(plan) <= 21
    out = capsys.readouterr().out
    n = len(campaign.calls)
    if "stopping test met" not in out:
        assert "no next batch" in out and n == 21
    campaign.main(argv)                                            # resumes: nothing is run again
    assert len(campaign.calls) == n


def test_auto_stops_only_when_the_installable_mode_meets_the_test(monkeypatch, capsys):
    """qs-ratio meeting the stopping test does not end auto (export installs the ns fit only); ns does."""
    fits = iter([{"qs-ratio": {"stop_met": True}, "ns": {"stop_met": False}},
                 {"qs-ratio": {"stop_met": False}, "ns": {"stop_met": True}}])
    steps = []
    monkeypatch.setattr(kc, "cmd_plan", lambda a: None)
    monkeypatch.setattr(kc.kp, "read_plan", lambda path: {})
    monkeypatch.setattr(kc, "cmd_run", lambda a, plan: {"train": {"not_run": 0}})
    monkeypatch.setattr(kc, "cmd_fit", lambda a, plan: next(fits))
    monkeypatch.setattr(kc, "cmd_next", lambda a, plan: steps.append("next") or ["case"])
    monkeypatch.setattr(kc, "cmd_phase", lambda a, plan: steps.append("phase"))
    a = kc.parse_args(["auto"])
    a.where = kc.Locations(results=Path("r"), out=Path("o"), v2_records=Path("v"), correction=Path("c"),
                           reference_ladders=Path("l"))
    assert kc.cmd_auto(a) == 0 and steps == ["next", "phase"]
    out = capsys.readouterr().out
    assert "met by qs-ratio, not by ns" in out and "stopping test met by ns" in out


def test_bad_options(campaign):
    with pytest.raises(SystemExit):
        campaign.parse_args(["fit", "--modes", "ns,nosuch"])
    with pytest.raises(SystemExit):
        campaign.parse_args(["run", "--stop-at", "25:00"])
    with pytest.raises(SystemExit):
        campaign.parse_args(["walk"])


def test_export_turns_A_into_radians_exactly_and_sizing_runs_on_the_directory(campaign, tmp_path, capsys):
    import numpy as np
    import openmdao.api as om

    from marsflap.campaign import kinematics_export as kx
    from marsflap.groups.hover_vehicle import HoverVehicle
    from marsflap.surrogate.network import Ensemble
    campaign.main(["plan", "--n-start", "12", "--n-test", "4"])
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    with pytest.raises(SystemExit, match="no 'ns' fit on record"):
        campaign.main(["export"])
    campaign.main(["fit", "--modes", "ns", *TINY_FIT])
    campaign.main(["phase", "--members", "2", "--adam-steps", "30", "--lbfgs-steps", "5"])
    with pytest.raises(SystemExit, match="install refused: the latest 'ns' fit has not met the stopping test"):
        campaign.main(["export", "--install"])
    campaign.main(["export"])
    model = tmp_path / "out" / "model"
    assert "stopping test NOT met" in capsys.readouterr().out
    deg = Ensemble.load(tmp_path / "out" / "models" / "ns" / "CL")
    rad = Ensemble.load(model / "CL")
    assert rad.manifest["input_units"] == {"pitch_amplitude": "rad"} and "stopping test NOT met" in rad.manifest["label"]
    rng = np.random.default_rng(0)
    x = np.column_stack([rng.uniform(2, 6, 50), rng.uniform(0.2, 0.6, 50), 10 ** rng.uniform(2, 4, 50),
                         rng.uniform(25, 65, 50), rng.uniform(0.5, 5, 50)])
    assert kx.predictions_agree(deg, rad, x) < 1e-12
    lo, hi = rad.domain["pitch_amplitude"]
    assert 0.4 < lo < hi < 1.2
    # the directory is a model: the whole vehicle (eq. 16-18 from its phase model) with A and delta as inputs
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("v", HoverVehicle(num_nodes=1, surrogate=str(model), kinematics_inputs=True,
                                               domain_check="ignore"), promotes=["*"])
    prob.setup()
    prob.set_val("mass", 0.01, units="kg")
    prob.set_val("aspect_ratio", 4.0)
    prob.set_val("reduced_frequency", 0.3)
    prob.set_val("pitch_amplitude", 40.0, units="deg")
    prob.set_val("delta", 1.5)
    prob.run_model()
    assert np.isfinite(prob.get_val("P_total")).all() and prob.get_val("CL")[0] > 0


def test_gaussian_process_fit_exports_and_sizes_with_exact_totals(campaign, tmp_path, capsys):
    """mode ns-gp: fitted, exported with A in rad exactly, and the directory sizes a vehicle whose totals
    through the Newton loop (d<CL>/dA, d/d delta from the GP's own Jacobian) match finite differences;
    qs-ratio cannot be exported."""
    import numpy as np
    import openmdao.api as om

    from marsflap.campaign import kinematics_export as kx
    from marsflap.groups.hover_sizing import HoverSizing
    from marsflap.surrogate.gaussian_process import GaussianProcessModel, load_surrogate
    campaign.main(["plan", "--n-start", "12", "--n-test", "4"])
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    campaign.main(["fit", "--modes", "ns-gp,qs-ratio", *TINY_FIT])
    with pytest.raises(SystemExit, match="--mode qs-ratio cannot be exported"):
        campaign.main(["export", "--mode", "qs-ratio"])
    campaign.main(["export", "--mode", "ns-gp"])
    model = tmp_path / "out" / "model"
    deg, rad = load_surrogate(tmp_path / "out" / "models" / "ns-gp" / "CL"), load_surrogate(model / "CL")
    assert isinstance(rad, GaussianProcessModel) and rad.manifest["input_units"] == {"pitch_amplitude": "rad"}
    assert json.loads((model / "export.json").read_text())["mode"] == "ns-gp"
    rng = np.random.default_rng(1)
    x = np.column_stack([rng.uniform(2, 6, 30), rng.uniform(0.2, 0.6, 30), 10 ** rng.uniform(2, 4, 30),
                         rng.uniform(25, 65, 30), rng.uniform(0.5, 5, 30)])
    assert kx.predictions_agree(deg, rad, x) < 1e-10     # round-off, amplified by the GP's weights
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("s", HoverSizing(num_nodes=2, surrogate=str(model), kinematics_inputs=True,
                                              domain_check="ignore"), promotes=["*"])
    prob.setup(force_alloc_complex=True)
    prob.set_val("mass", [0.01, 0.1], units="kg")
    prob.set_val("aspect_ratio", [4.0, 3.0])
    prob.set_val("reduced_frequency", [0.3, 0.4])
    prob.set_val("pitch_amplitude", [40.0, 50.0], units="deg")
    prob.set_val("delta", [1.5, 2.5])
    prob.run_model()
    assert np.all(prob.get_val("CL") > 0)
    data = prob.check_totals(of=["Re", "R", "f"], wrt=["aspect_ratio", "pitch_amplitude", "delta"], method="cs",
                             out_stream=None)
    for key, d in data.items():
        np.testing.assert_allclose(d["J_fwd"], d["J_fd"], rtol=1e-5, atol=1e-10, err_msg=str(key))   # Newton tolerance
    # the CLI names the GP's spread for what it is, in the table and in the bands' sources
    from marsflap.cli import main
    capsys.readouterr()
    assert main(["size", "--mass", "10g", "--surrogate", str(model), "--pitch-amplitude", "40deg", "--delta", "1.5",
                 "--power-model", "upper-bound", "--domain-check", "ignore", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["CL_spread_label"] == "posterior std (Gaussian process)"
    assert "posterior std (Gaussian process)" in rec["bands"]["R_m"]["source"]


def test_gp_picks_a_batch_and_past_curve_points_leave_the_models_alone(campaign, tmp_path):
    """next --mode ns-gp scores by the GP's posterior std; fit --upto-batch 0 adds the learning-curve point
    of the start set after the fact without touching the saved model, the data set or the fit summary."""
    campaign.main(["plan", "--n-start", "12", "--n-test", "4"])
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    campaign.main(["next", "--mode", "ns-gp", "--batch-size", "2", "--n-candidates", "64", "--no-v2-slice"])
    plan = kp.read_plan(tmp_path / "results" / "plan.json")
    assert sorted(c["why"].split(":")[0] for c in plan["cases"] if c["batch"] == 1) == ["adaptive", "space-filling"]
    campaign.main(["run", "--roles", "train,test", "--no-progress"])
    campaign.main(["fit", "--modes", "ns-gp", "--no-v2-slice"])
    saved = (tmp_path / "out" / "models" / "ns-gp" / "model.json").read_text()
    summary = (tmp_path / "results" / "fit_summary.json").read_text()
    data = {p.name: p.read_bytes() for p in (tmp_path / "results" / "dataset").iterdir()}
    campaign.main(["fit", "--modes", "ns-gp", "--no-v2-slice", "--upto-batch", "0"])
    rows = json.loads((tmp_path / "results" / "learning_curve.json").read_text())["rows"]
    assert sorted((r["n_campaign_train"], r["cases_run"]) for r in rows if r["mode"] == "ns-gp") == [(12, 16), (14, 18)]
    assert (tmp_path / "out" / "models" / "ns-gp" / "model.json").read_text() == saved
    assert (tmp_path / "results" / "fit_summary.json").read_text() == summary
    assert {p.name: p.read_bytes() for p in (tmp_path / "results" / "dataset").iterdir()} == data
