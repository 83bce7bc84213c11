"""The five-input NS campaign's plan, records, data set, fit and correction-transfer check
(campaign.kinematics_plan, campaign.kinematics_fit, records.point_with_kinematics), with the fake
solver of tests/kinematics_fake.py (no OpenFOAM)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from kinematics_fake import fake_coefficients, fake_ns_case_task
from marsflap.campaign import adaptive_sampling as ads
from marsflap.campaign import batch, records
from marsflap.campaign import kinematics_fit as kf
from marsflap.campaign import kinematics_plan as kp
from marsflap.campaign.batch import run_batch
from marsflap.campaign.designs import grid_design
from marsflap.cfd.settings import RunSettings

ROOT = Path(__file__).resolve().parents[2]
V2_RECORD = ROOT / "runs" / "results" / "ns_database_v2" / "cases" / "AR2_k3_Re1.json"


def test_a_point_maps_to_the_grid_design_with_its_pitch_motion():
    p = {"aspect_ratio": 3.0, "reduced_frequency": 0.3, "Re": 800.0, "pitch_amplitude": 30.0, "delta": 1.0}
    d = kp.kinematics_design(p)
    ref = grid_design(3.0, 0.3, 800.0)
    assert d.kinematics.A == pytest.approx(math.radians(30.0)) and d.kinematics.delta == 1.0
    assert (d.c, d.R, d.kinematics.f, d.kinematics.Phi) == (ref.c, ref.R, ref.kinematics.f, ref.kinematics.Phi)
    assert d.case_name() != ref.case_name()
    # at the paper's kinematics the case is the database's (same identity, same case directory name)
    paper = kp.kinematics_design({**p, "pitch_amplitude": 45.0, "delta": 2.0})
    assert paper.case_name() == ref.case_name()
    with pytest.raises(ValueError, match="lacks"):
        kp.kinematics_design({"aspect_ratio": 3.0, "reduced_frequency": 0.3, "Re": 800.0})


def test_old_records_read_as_the_paper_kinematics_without_being_rewritten():
    before = V2_RECORD.read_bytes()
    rec = records.read_record(V2_RECORD)
    assert "pitch_amplitude" not in rec["point"]
    p = records.point_with_kinematics(rec)
    assert p["pitch_amplitude"] == pytest.approx(45.0) and p["delta"] == 2.0
    assert {k: p[k] for k in rec["point"]} == rec["point"] and V2_RECORD.read_bytes() == before
    # no design: the paper's values; a point that contradicts its design is an error
    assert records.point_with_kinematics({"point": {}, "design": None}) == records.PAPER_KINEMATICS_POINT
    bad = {**rec, "point": {**rec["point"], "delta": 3.0}}
    with pytest.raises(ValueError, match="point delta = 3.0 but its design runs 2.0"):
        records.point_with_kinematics(bad)


def test_plan_start_and_held_out_sets_ladders_and_budget():
    plan = kp.make_plan(n_start=16, n_test=6, seed=5)
    roles = [c["role"] for c in plan["cases"]]
    assert roles.count("train") == 16 and roles.count("test") == 6
    assert kp.budget_used(plan) == 16 + 6 + 2 * 3
    test = ads.point_matrix([c["point"] for c in plan["cases"] if c["role"] == "test"])
    assert np.all(ads.relevance(test) == 1.0)            # the held-out set lies inside the design limits
    ids = [c.case_id for c in kp.plan_cases(plan)]
    assert len(set(ids)) == 22 and ids[:4] == ["start_000", "start_001", "start_002", "test_000"]
    lad = kp.ladder_batches(plan)
    assert [s for s, _ in lad] == ["AR4_k0.4_Re1225_A30_d1", "AR4_k0.4_Re1225_A60_d3"]
    cases = lad[1][1]
    assert [c.case_id for c in cases] == ["mesh_medium_Co1_P2", "mesh_baseline_Co1_P2", "mesh_fine_Co1_P2"]
    assert cases[2].settings.level == "fine" and cases[2].settings.n_periods == 2
    assert math.degrees(cases[0].design.kinematics.A) == pytest.approx(60.0)
    # batches stop at the budget
    plan["budget"] = kp.budget_used(plan) + 2
    pts = ads.sobol_points(3, seed=9)
    with pytest.raises(ValueError, match="exceeds the budget left \\(2"):
        kp.add_batch(plan, pts, "x")
    assert kp.add_batch(plan, pts[:2], "x") == ["adapt01_00", "adapt01_01"]
    assert kp.plan_cases(plan)[-1].case_id == "adapt01_01"


def _run_fake(monkeypatch, tmp_path, plan):
    monkeypatch.setattr(batch, "ns_case_task", fake_ns_case_task)
    recs, s = run_batch(kp.plan_cases(plan), kp.run_settings(plan), tmp_path / "c", tmp_path / "r", progress=False)
    return recs, s


def test_records_carry_a_and_delta_and_the_dataset_and_fit_use_them(tmp_path, monkeypatch):
    plan = kp.make_plan(n_start=24, n_test=6, seed=1)
    recs, s = _run_fake(monkeypatch, tmp_path, plan)
    assert s["succeeded"] == 30
    r = recs["start_003"]
    pc = next(c for c in plan["cases"] if c["case_id"] == "start_003")
    assert r["point"]["pitch_amplitude"] == pc["point"]["pitch_amplitude"] and r["point"]["role"] == "train"
    assert math.degrees(r["design"]["kinematics"]["A"]) == pytest.approx(pc["point"]["pitch_amplitude"])
    assert r["settings"] == RunSettings().to_dict()              # the v3 settings: medium, 4 periods, maxCo 1
    test_ids = [c["case_id"] for c in plan["cases"] if c["role"] == "test"]
    ds = kf.campaign_dataset(recs, test_ids)
    assert list(ds.inputs) == list(ads.INPUT_NAMES) and ds.n_cases == 30
    i = ds.case_ids.index("start_003")
    p = pc["point"]
    want = fake_coefficients(p["aspect_ratio"], p["reduced_frequency"], p["Re"], p["pitch_amplitude"], p["delta"])
    assert ds.outputs["CL"][i] == pytest.approx(want[0], rel=1e-6)
    assert ds.split["test_case_ids"] == test_ids
    # the mesh correction multiplies by r(AR, k, Re), whatever A and delta
    corr = ROOT / "runs" / "results" / "mesh_correction_v3" / "correction.json"
    dc = kf.campaign_dataset(recs, test_ids, correction=corr)
    from marsflap.campaign.mesh_correction import load_correction
    m = load_correction(corr)[0]["CL"]
    r_cl = m.evaluate(ds.inputs["aspect_ratio"], ds.inputs["reduced_frequency"], ds.inputs["Re"])[0]
    assert np.allclose(dc.outputs["CL"], ds.outputs["CL"] * r_cl) and "mesh_correction" in dc.source
    # both fit modes on tiny training; held-out errors and a saved model that predicts the same
    models = {}
    for mode in kf.MODES:
        model = models[mode] = kf.fit(ds, mode, n_members=2, adam_steps=40, lbfgs_steps=5)
        metrics, spread = kf.evaluate(model, ds)
        assert set(metrics) == set(kf.OUTPUTS) and metrics["CL"]["n_cases"] == 6 and spread >= 0
        cl = model.ensembles["CL"]
        log_inputs = cl.log_inputs if mode == "ns-gp" else cl.members[0].log_inputs   # a GP holds its input map
        assert log_inputs.tolist() == [False, False, True, False, True]
        model.save(tmp_path / "m")
        again = kf.KinematicsModel.load(tmp_path / "m", mode)
        assert type(again.ensembles["CL"]) is type(cl)
        x = ds.input_matrix(list(ads.INPUT_NAMES))[:3]
        assert np.allclose(again.predict(x)["CL"][0], model.predict(x)["CL"][0])
    model = models["qs-ratio"]
    check = kf.paper_slice_check(model)
    assert check["reference"] == "navier-stokes-v3" and set(check["outputs"]) == set(kf.OUTPUTS)
    assert check["outputs"]["CL"]["stated_percent"] == pytest.approx(10.468, abs=0.01)   # v3's stated <CL> error
    assert 0 < check["outputs"]["CL"]["mean_percent"] <= check["outputs"]["CL"]["max_percent"]
    rel = model.predict(x, relative=True)["CL"]
    full = model.predict(x)["CL"]
    assert np.allclose(rel[1] / rel[0], full[1] / full[0])     # the QS factor leaves the relative spread
    with pytest.raises(ValueError, match="no finished held-out case"):
        kf.fit(kf.campaign_dataset(recs, []), "ns")


def test_cross_validation_keeps_the_held_out_cases_out_and_its_choice_reaches_the_fit(tmp_path, monkeypatch):
    """cross_validate folds the training cases only (every one predicted once, none of the held-out ones),
    picks per output the settings with the least mean error, and fit trains with them."""
    plan = kp.make_plan(n_start=24, n_test=6, seed=1)
    recs, _ = _run_fake(monkeypatch, tmp_path, plan)
    test_ids = [c["case_id"] for c in plan["cases"] if c["role"] == "test"]
    ds = kf.campaign_dataset(recs, test_ids)
    seen = []
    real_fit = kf.fit

    def spy(sub, mode, **kw):
        seen.append((set(sub.split["test_case_ids"]), kw["settings"]))
        return real_fit(sub, mode, **kw)
    monkeypatch.setattr(kf, "fit", spy)
    grid = ({"hidden": (8, 8), "weight_decay": 1e-6}, {"hidden": (4, 4), "weight_decay": 1e-2})
    cv = kf.cross_validate(ds, "ns", grid=grid, n_folds=3, n_members=1, adam_steps=20, lbfgs_steps=3)
    monkeypatch.setattr(kf, "fit", real_fit)
    assert cv["n_cases"] == 24 and len(seen) == 6                      # 2 settings x 3 folds
    folds = [held for held, _ in seen[:3]]
    assert set().union(*folds) == set(ds.case_ids) - set(test_ids)    # every training case held out once
    assert sum(len(f) for f in folds) == 24 and not set().union(*folds) & set(test_ids)
    for row in cv["results"]:
        assert all(row["metrics"][o]["n_cases"] == 24 for o in kf.OUTPUTS)
    for o in kf.OUTPUTS:
        best = min(cv["results"], key=lambda r: r["metrics"][o]["mean_percent"])
        assert cv["best"][o] == best["settings"]
    model = kf.fit(ds, "ns", n_members=1, adam_steps=20, lbfgs_steps=3, settings=cv["best"])
    for o in kf.OUTPUTS:
        assert [w.shape[1] for w in model.ensembles[o].members[0].weights[:-1]] == cv["best"][o]["hidden"]
        assert model.info["settings"][o] == cv["best"][o]


def test_quasi_steady_trend_depends_on_pitch_amplitude_and_delta():
    x = np.array([[4.0, 0.4, 1000.0, 30.0, 2.0], [4.0, 0.4, 1000.0, 60.0, 2.0], [4.0, 0.4, 1000.0, 45.0, 4.0]])
    qs = kf.quasi_steady_outputs(x)
    assert len(set(np.round(qs["CL"], 6))) == 3 and len(set(np.round(qs["CP_aero_pitch"], 6))) == 3


def _ladder_records(root, study, a_deg, delta, factors):
    p = {**kp.LADDER_CENTRE, "pitch_amplitude": a_deg, "delta": delta}
    d = kp.kinematics_design(p)
    for level, f in factors.items():
        st = RunSettings(level=level, n_periods=2)
        cl, cpf, cpp = fake_coefficients(4.0, 0.4, 1225.0, a_deg, delta)
        res = {"CL_mean": cl * f, "CP_aero_flap": cpf * f, "CP_aero_pitch": cpp * f, "aspect_ratio": d.aspect_ratio,
               "Re": d.Re, "n_periods": 2, "wall_s": 1.0}
        rec = records.make_record(f"mesh_{level}_Co1_P2", d, st, d.case_name(st.identity()), res, solver_ver="fake")
        records.write_record(root / study / "cases" / f"mesh_{level}_Co1_P2.json", rec)


def test_correction_transfer_compares_like_levels_with_the_reference_ladder(tmp_path):
    ref = {"coarse": 0.9, "medium": 1.0, "baseline": 1.05, "fine": 1.075}            # monotone, ratio 1/2
    _ladder_records(tmp_path / "ref", "AR4_k0.4_Re1225", 45.0, 2.0, {**ref, "extra-fine": 1.2})
    _ladder_records(tmp_path / "lad", "AR4_k0.4_Re1225_A30_d1", 30.0, 1.0, ref)
    _ladder_records(tmp_path / "lad", "AR4_k0.4_Re1225_A60_d3", 60.0, 3.0, {"medium": 1.0, "baseline": 1.15, "fine": 1.225})
    _ladder_records(tmp_path / "lad", "AR4_k0.4_Re1225_A25_d1", 25.0, 1.0, {"medium": 1.0, "baseline": 1.05})
    out = kf.correction_transfer(tmp_path / "lad", tmp_path / "ref", "AR4_k0.4_Re1225",
                                 correction=ROOT / "runs/results/mesh_correction_v3/correction.json")
    rows = {r["study"]: r for r in out["ladders"]}
    same = rows["AR4_k0.4_Re1225_A30_d1"]
    e = same["quantities"]["CL"]
    # the reference uses medium/baseline/fine too, not its extra-fine: identical ladders give identical r
    assert e["r"] == pytest.approx(e["r_reference"]) and e["r"] > e["fine_over_medium"] == pytest.approx(1.075)
    assert e["method"] == "richardson" and same["transfers"] is True and e["difference"] == pytest.approx(0.0)
    assert 0.9 < e["r_model"] < 1.4
    steep = rows["AR4_k0.4_Re1225_A60_d3"]
    s = steep["quantities"]["CL"]           # three times the reference's mesh changes: r differs beyond u
    assert s["r"] > 1.225 and s["difference"] > s["u_difference"] > 0 and steep["transfers"] is False
    assert rows["AR4_k0.4_Re1225_A25_d1"]["transfers"] is None
    assert rows["AR4_k0.4_Re1225_A25_d1"]["quantities"]["CL"] is None
    with pytest.raises(ValueError, match="no ladder 'nosuch'"):
        kf.correction_transfer(tmp_path / "lad", tmp_path / "ref", "nosuch")


def test_training_scales_re_and_delta_by_name_and_checks_the_flags():
    from marsflap.surrogate.training import LOG_INPUTS, train_ensemble
    assert LOG_INPUTS == ("Re", "delta")
    ds = kf.campaign_dataset({"a": records.read_record(V2_RECORD)}, ["a"])
    with pytest.raises(ValueError, match="needs one flag per input"):
        train_ensemble(ds, "CL", input_names=ads.INPUT_NAMES, log_inputs=(False, False, True))
