"""Mesh correction (marsflap.campaign.mesh_correction): the converged-value rule on ladders with known
answers, the fit and its partials, leave-one-out by hand, bad input, and the committed study records."""

import dataclasses
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from marsflap.campaign import mesh_correction as mc
from marsflap.campaign import mesh_ladders as ml

ROOT = Path(__file__).resolve().parents[2]
STUDIES = ROOT / "runs" / "results" / "resolution_study"
CPC = (6.0, 8.0, 10.0, 13.0)          # coarse, medium, baseline, fine


# ------------------------------------------------------------------------- converged-value rule

def test_exact_second_order_ladder_extrapolates_to_phi0():
    """phi_h = phi0 + C h^2 exactly (h = 1/cells per chord): p = 2 and phi_ext = phi0; the coarsest
    level, outside the finest triple, is ignored even when it is off the power law."""
    phi0, C = 1.7, -3.0
    vals = [phi0 + C / c ** 2 for c in CPC]
    vals[0] = 5.0                                   # not part of the finest triple
    est = ml.best_estimate(CPC, vals)
    assert est["method"] == "richardson" and est["converges"] == "monotone"
    assert est["p_observed"] == pytest.approx(2.0, rel=1e-9)
    assert est["value"] == pytest.approx(phi0, rel=1e-12)
    fine = vals[-1]
    assert est["finest"] == fine
    # U = GCI_fine |phi1| = 1.25 |phi_ext - phi1| for the exact power law
    assert est["uncertainty"] == pytest.approx(1.25 * abs(phi0 - fine), rel=1e-9)
    assert est["cells_per_chord"] == [13.0, 10.0, 8.0]


def test_oscillatory_ladder_is_not_extrapolated():
    """e21 and e32 of opposite signs: the finest value, U = Fs x half the range of the three."""
    est = ml.best_estimate(CPC[1:], [1.00, 1.10, 1.05])
    assert est["converges"] == "oscillatory" and est["method"] == "finest"
    assert est["value"] == 1.05
    assert est["uncertainty"] == pytest.approx(3.0 * 0.10 / 2)
    assert ml.best_estimate(CPC[1:], [1.00, 1.10, 1.05], fs_non_asymptotic=1.25)["uncertainty"] == \
        pytest.approx(1.25 * 0.05)


def test_diverging_and_unchanged_ladders_use_the_finest_value():
    est = ml.best_estimate(CPC[1:], [1.00, 1.01, 1.05])        # changes grow: 0.01 then 0.04
    assert est["converges"] == "diverging" and est["method"] == "finest"
    assert est["value"] == 1.05 and est["uncertainty"] == pytest.approx(3.0 * 0.05 / 2)
    est = ml.best_estimate(CPC[1:], [2.0, 2.0, 2.0])
    assert est["converges"] == "none" and est["value"] == 2.0 and est["uncertainty"] == 0.0


def test_best_estimate_bad_input():
    with pytest.raises(ValueError, match="at least three levels"):
        ml.best_estimate([8, 10], [1, 2])
    with pytest.raises(ValueError, match="increasing"):
        ml.best_estimate([8, 13, 10], [1, 2, 3])
    with pytest.raises(ValueError, match="fs_non_asymptotic = 0.5 is outside"):
        ml.best_estimate([8, 10, 13], [1, 2, 3], fs_non_asymptotic=0.5)


# ------------------------------------------------------------------------------------- the fit

def _points(fn, u=0.01, extra=((4.0, 0.4, 1224.7), (3.0, 0.5, 500.0), (5.0, 0.3, 4000.0))):
    """Synthetic correction points: the 8 corners of the box and ``extra``, r = fn(AR, k, Re)."""
    xs = [(a, k, re) for a in (2.0, 6.0) for k in (0.2, 0.6) for re in (100.0, 15000.0)] + list(extra)
    return [{"study": f"p{i}", "aspect_ratio": a, "k": k, "Re": re, "r": fn(a, k, re), "u_r": u,
             "reference": 1.0, "target": fn(a, k, re), "u_target": u} for i, (a, k, re) in enumerate(xs)]


def _linear(a, k, re):
    return 1.0 + 0.01 * a + 0.2 * k + 0.01 * math.log(re)


def test_fit_recovers_a_linear_ratio_field():
    pts = _points(_linear)
    model, loo = mc.fit_correction(pts, "CL")
    assert model.basis == "linear"                  # exact: no need of more terms (one-SE rule)
    assert loo["linear"]["rms"] < 1e-12
    assert loo["constant"]["rms"] > 1e-3
    AR, k, Re = np.array([2.5, 4.0, 5.9]), np.array([0.25, 0.4, 0.55]), np.array([150.0, 2000.0, 14000.0])
    r, parts = model.evaluate(AR, k, Re)
    assert r == pytest.approx([_linear(*x) for x in zip(AR, k, Re)], rel=1e-12)
    assert parts["aspect_ratio"] == pytest.approx(0.01, rel=1e-9)
    assert parts["k"] == pytest.approx(0.2, rel=1e-9)
    assert parts["Re"] == pytest.approx(0.01 / Re, rel=1e-9)
    # the model survives a JSON round trip
    again = mc.CorrectionModel.from_dict(json.loads(json.dumps(model.to_dict())))
    assert again.evaluate(AR, k, Re)[0] == pytest.approx(r, rel=1e-15)


def test_partials_match_finite_differences():
    rng = np.random.default_rng(3)
    pts = _points(lambda a, k, re: 1.0 + 0.1 * rng.standard_normal())
    model = mc._fit(pts, "CL", "bilinear", weighted=True)
    x0 = np.array([3.1, 0.47, 2500.0])
    r0, parts = model.evaluate(*x0)
    for i, name in enumerate(mc.VARIABLES):
        h = 1e-6 * x0[i]
        xp, xm = x0.copy(), x0.copy()
        xp[i] += h
        xm[i] -= h
        fd = (model.evaluate(*xp)[0] - model.evaluate(*xm)[0]) / (2 * h)
        assert parts[name] == pytest.approx(fd, rel=1e-6, abs=1e-12), name


def test_leave_one_out_by_hand():
    """Constant basis, four points: each prediction is the (weighted) mean of the other three."""
    r = [1.0, 1.1, 1.2, 1.3]
    pts = [{"study": f"p{i}", "aspect_ratio": 2.0 + i, "k": 0.2 + 0.1 * i, "Re": 100.0 * 3 ** i, "r": ri,
            "u_r": u, "reference": 1.0, "target": ri, "u_target": u}
           for i, (ri, u) in enumerate(zip(r, (0.1, 0.1, 0.2, 0.2)))]
    loo = mc.leave_one_out(pts, "CL", "constant", weighted=False)
    expected = [(sum(r) - ri) / 3 / ri - 1 for ri in r]
    assert loo["errors"] == pytest.approx(expected, rel=1e-12)
    assert loo["rms"] == pytest.approx(math.sqrt(np.mean(np.square(expected))), rel=1e-12)
    w = [100.0, 100.0, 25.0, 25.0]                  # 1/u^2
    loo_w = mc.leave_one_out(pts, "CL", "constant", weighted=True)
    for i in range(4):
        num = sum(w[j] * r[j] for j in range(4) if j != i)
        den = sum(w[j] for j in range(4) if j != i)
        assert loo_w["r_hat"][i] == pytest.approx(num / den, rel=1e-12)
    # four points allow at most two terms: the linear basis (four) is not assessable
    assert mc.leave_one_out(pts, "CL", "linear") is None
    model, loo_all = mc.fit_correction(pts, "CL")
    assert model.basis == "constant" and loo_all["bilinear"] is None


def test_combined_error_adds_in_quadrature():
    pts = [{"target": 2.0, "u_target": 0.06}, {"target": 1.0, "u_target": 0.04}]
    comb, u_rms = mc.combined_error(0.03, pts)
    assert u_rms == pytest.approx(math.sqrt((0.03 ** 2 + 0.04 ** 2) / 2))
    assert comb == pytest.approx(math.sqrt(0.03 ** 2 + u_rms ** 2))


def test_bad_input_errors(tmp_path):
    with pytest.raises(ValueError, match="no resolution-study records"):
        ml.read_ladders(tmp_path)
    model, _ = mc.fit_correction(_points(_linear), "CL")
    with pytest.raises(ValueError, match=r"aspect_ratio = 7 is outside the range \[2, 6\]"):
        model.evaluate(7.0, 0.4, 1000.0)
    with pytest.raises(ValueError, match=r"k = 0.1 is outside the range \[0.2, 0.6\]"):
        model.evaluate(4.0, 0.1, 1000.0)
    with pytest.raises(ValueError, match=r"Re = 20000 is outside the range \[100, 15000\]"):
        model.evaluate(4.0, np.array([0.3, 0.4]), np.array([1000.0, 20000.0]))
    with pytest.raises(ValueError, match="positive finite ratio uncertainty"):
        mc.fit_correction(_points(_linear, u=0.0), "CL")
    with pytest.raises(ValueError, match="no correction points"):
        mc.fit_correction([], "CL")
    with pytest.raises(ValueError, match="quantity 'CD' is unknown"):
        ml.correction_points([], "CD")
    lad = ml.Ladder("AR2_k0.2_Re100", "uniform", 2.0, 0.2, 100.0, ("coarse", "baseline", "fine"),
                    (6.0, 10.0, 13.0), {"CL": (1.0, 1.1, 1.12)}, ("a", "b", "c"))
    with pytest.raises(ValueError, match="has no 'medium' level of CL; it has coarse, baseline, fine"):
        ml.correction_points([lad], "CL")


def _copy_study(src, dst_root, name=None):
    dst = Path(dst_root) / (name or src.name)
    shutil.copytree(src, dst)
    return dst


def test_reader_families_settings_and_missing_medium(tmp_path):
    _copy_study(STUDIES / "AR4_k0.4_Re1225", tmp_path)
    _copy_study(STUDIES / "AR4_k0.4_Re1225_edges", tmp_path)
    ladders = ml.read_ladders(tmp_path)
    assert {(l.study, l.family) for l in ladders} == {("AR4_k0.4_Re1225", "uniform"),
                                                      ("AR4_k0.4_Re1225_edges", "edges")}
    points, excluded = ml.correction_points(ladders, "CL")
    assert [p["study"] for p in points] == ["AR4_k0.4_Re1225"]
    assert excluded == [("AR4_k0.4_Re1225_edges", "edges refinement: another ladder family")]
    assert [l.study for l in ml.read_ladders(tmp_path, families=("edges",))] == ["AR4_k0.4_Re1225_edges"]
    # a uniform ladder without its medium level is bad input for a medium correction
    other = _copy_study(STUDIES / "AR2_k0.2_Re100", tmp_path)
    (other / "cases" / "mesh_medium_Co1_P2.json").unlink()
    with pytest.raises(ValueError, match="'AR2_k0.2_Re100'.*no 'medium' level"):
        ml.correction_points(ml.read_ladders(tmp_path), "CL")
    # a record whose settings contradict its name
    path = other / "cases" / "mesh_fine_Co1_P2.json"
    rec = json.loads(path.read_text())
    rec["settings"]["level"] = "baseline"
    path.write_text(json.dumps(rec))
    with pytest.raises(ValueError, match="settings level = 'baseline' but the record name says 'fine'"):
        ml.read_ladders(tmp_path)


# -------------------------------------------------------------------------- committed records

def _upto_fine(ladder):
    """The ladder cut at the 'fine' level, so that the test reads the records committed with it even
    after the extra-fine pass adds a level."""
    keep = [i for i, lv in enumerate(ladder.levels) if lv in ("coarse", "medium", "baseline", "fine")]
    return dataclasses.replace(ladder, levels=tuple(ladder.levels[i] for i in keep),
                               cells_per_chord=tuple(ladder.cells_per_chord[i] for i in keep),
                               values={q: tuple(v[i] for i in keep) for q, v in ladder.values.items()},
                               files=tuple(ladder.files[i] for i in keep))


def _raw(study, level, q):
    rec = json.loads((STUDIES / study / "cases" / f"mesh_{level}_Co1_P2.json").read_text())
    return rec["means"]["periods-2-n"][q]


def test_committed_centre_point_follows_the_rule():
    ladders = {l.study: l for l in ml.read_ladders(STUDIES)}
    centre = ladders["AR4_k0.4_Re1225"]
    assert (centre.aspect_ratio, centre.k, centre.Re) == (4.0, 0.4, 1225.0)
    # coarse..fine: the <CL> changes grow (medium 1.765, baseline 1.800, fine 1.852): a diverging triple,
    # so the target is the fine value with 3 x half the medium-fine range
    (pt,), _ = ml.correction_points([_upto_fine(centre)], "CL")
    fine, medium = _raw("AR4_k0.4_Re1225", "fine", "CL"), _raw("AR4_k0.4_Re1225", "medium", "CL")
    assert pt["converges"] == "diverging" and pt["method"] == "finest"
    assert pt["target"] == fine and pt["reference"] == medium
    assert pt["u_target"] == pytest.approx(3.0 * (fine - medium) / 2)
    assert pt["r"] == pytest.approx(fine / medium) and 1.04 < pt["r"] < 1.06
    # whatever levels are recorded now: Richardson targets lie between the finest value and
    # finest x (1 + GCI) on the side the ladder moves to; otherwise the target is the finest value
    (now,), _ = ml.correction_points([centre], "CL")
    if now["method"] == "richardson":
        side = math.copysign(1.0, now["finest"] - now["values"][-2])
        lo, hi = sorted((now["finest"], now["finest"] * (1 + side * now["GCI_fine"])))
        assert lo <= now["target"] <= hi
    else:
        assert now["target"] == now["finest"]


def test_committed_medium_under_predicts_lift_and_flap_power_except_one_oscillating_corner():
    """At the fine-level records, the converged <CL> and C_P,flap exceed the medium level's at every
    uniform box point but AR 6 / k 0.2 / Re 100, where the ladder oscillates and the fine value is below
    medium (<CL> 0.914 vs 0.932; C_P,flap 1.082 vs 1.084)."""
    ladders = [_upto_fine(l) for l in ml.read_ladders(STUDIES, families=("uniform",))]
    for q in ("CL", "CP_aero_flap"):
        points, _ = ml.correction_points(ladders, q)
        assert len(points) >= 10
        below = {p["study"] for p in points if p["r"] <= 1.0}
        assert below == {"AR6_k0.2_Re100"}, q
        p = next(p for p in points if p["study"] == "AR6_k0.2_Re100")
        assert p["method"] == "finest" and p["converges"] == "oscillatory"
        assert _raw("AR6_k0.2_Re100", "fine", q) < _raw("AR6_k0.2_Re100", "medium", q)


def test_committed_correction_reduces_the_lift_error():
    """On the committed records the corrected medium <CL> (leave-one-out) is closer to the targets
    than the uncorrected medium value."""
    res = mc.build_correction(STUDIES, quantities=("CL",))["quantities"]["CL"]
    assert res["loo_rms"] < res["uncorrected_rms"]
    assert res["combined_error"] >= res["loo_rms"]


def test_an_extra_fine_record_moves_the_finest_triple_up(tmp_path):
    """A record of the extra-fine pass (17 cells per chord) joins its ladder on the next read: the
    target then comes from baseline/fine/extra-fine."""
    study = _copy_study(STUDIES / "AR2_k0.2_Re100", tmp_path)
    rec = json.loads((study / "cases" / "mesh_fine_Co1_P2.json").read_text())
    rec["case_id"] = "mesh_extra-fine_Co1_P2"
    rec["settings"]["level"] = "extra-fine"
    rec["means"]["periods-2-n"]["CL"] = 0.6870
    (study / "cases" / "mesh_extra-fine_Co1_P2.json").write_text(json.dumps(rec))
    (lad,) = ml.read_ladders(tmp_path)
    assert lad.levels[-1] == "extra-fine" and lad.cells_per_chord[-1] == 17.0
    (pt,), _ = ml.correction_points([lad], "CL")
    est = ml.best_estimate([10.0, 13.0, 17.0], [_raw("AR2_k0.2_Re100", "baseline", "CL"),
                                                _raw("AR2_k0.2_Re100", "fine", "CL"), 0.6870])
    assert pt["target"] == est["value"] and pt["finest"] == 0.6870
    assert pt["reference"] == _raw("AR2_k0.2_Re100", "medium", "CL")


def test_corrected_dataset_scales_means_and_histories_by_the_fitted_ratio(tmp_path):
    """corrected_dataset: each output times its r(AR, k, Re); a phase data set's coefficients by the r
    of their mean (shape unchanged); the source says so; a point outside the fitted box is an error."""
    import json
    from marsflap.campaign.mesh_correction import CorrectionModel, corrected_dataset
    from marsflap.surrogate.dataset import Dataset
    from marsflap.surrogate.phase_model import phase_dataset

    box = {"aspect_ratio": (2.0, 6.0), "k": (0.2, 0.6), "Re": (100.0, 15000.0)}
    models = {"CL": CorrectionModel("CL", "linear", ((0, 0, 0), (1, 0, 0)), (1.1, 0.05), box),
              "CP_aero_flap": CorrectionModel("CP_aero_flap", "constant", ((0, 0, 0),), (1.2,), box),
              "CP_aero_pitch": CorrectionModel("CP_aero_pitch", "constant", ((0, 0, 0),), (0.9,), box)}
    path = tmp_path / "correction.json"
    path.write_text(json.dumps({"quantities": {q: {"model": m.to_dict(), "combined_error": 0.05}
                                               for q, m in models.items()},
                                "ladders": [{"study": "AR2_k0.2_Re100", "family": "uniform"},
                                            {"study": "AR4_k0.4_Re1225", "family": "uniform"},
                                            {"study": "AR4_k0.4_Re1225_edges", "family": "edges"}]}))
    x = {"aspect_ratio": [2.0, 6.0], "reduced_frequency": [0.2, 0.6], "Re": [100.0, 15000.0]}
    ds = Dataset("ns", dict(x), {"CL": [1.0, 2.0], "CP_aero_flap": [1.0, 1.0], "CP_aero_pitch": [2.0, 2.0]},
                 ["a", "b"], {"label": "Navier-Stokes (OpenFOAM, medium mesh; high fidelity)"})
    c = corrected_dataset(ds, path)
    np.testing.assert_allclose(c.outputs["CL"], [1.0 * 1.05, 2.0 * 1.15])       # a = -1, +1
    np.testing.assert_allclose(c.outputs["CP_aero_flap"], [1.2, 1.2])
    np.testing.assert_allclose(c.outputs["CP_aero_pitch"], [1.8, 1.8])
    assert "mesh correction" in c.source["label"] and c.source["mesh_correction"]["combined_error"]["CL"] == 0.05
    assert "mesh correction from 2 ladders;" in c.source["label"]          # the uniform ladders it was fitted to
    assert c.source["mesh_correction"]["ladders"] == ["AR2_k0.2_Re100", "AR4_k0.4_Re1225"]
    coeffs = np.ones((2, 3, 5))
    ph = corrected_dataset(phase_dataset("ph", x, coeffs, ["a", "b"], {}, 2), path, histories=True)
    np.testing.assert_allclose(ph.outputs["CL_a0"], [1.05, 1.15])
    np.testing.assert_allclose(ph.outputs["CM_flap_b2"], [1.2, 1.2])
    np.testing.assert_allclose(ph.outputs["CM_pitch_a1"], [0.9, 0.9])
    np.testing.assert_allclose(ph.outputs["CL"], ph.outputs["CL_a0"])
    out = Dataset("ns", {**x, "Re": [50.0, 100.0]}, {"CL": [1.0, 1.0]}, ["a", "b"], {})
    with pytest.raises(ValueError, match="Re = 50 is outside the range"):
        corrected_dataset(out, path)
    with pytest.raises(ValueError, match="mesh correction file .* is missing"):
        corrected_dataset(ds, tmp_path / "none.json")


def test_fig6_rows_corrected_and_out_of_box_designs_not_extrapolated(tmp_path):
    import json
    from marsflap.campaign.fig6 import apply_mesh_correction
    from marsflap.campaign.mesh_correction import CorrectionModel

    box = {"aspect_ratio": (2.0, 6.0), "k": (0.2, 0.6), "Re": (100.0, 15000.0)}
    m = CorrectionModel("CL", "constant", ((0, 0, 0),), (1.1,), box)
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"quantities": {"CL": {"model": m.to_dict(), "combined_error": 0.08}}}))
    designs = [{"aspect_ratio": 4.0, "reduced_frequency": 0.2, "Re": 800.0, "CL": 1.0},
               {"aspect_ratio": 2.0, "reduced_frequency": 0.2, "Re": 20000.0, "CL": 1.4},
               {"aspect_ratio": 4.0, "reduced_frequency": 0.4, "Re": 900.0, "CL": 1.8}]
    rows = [{"ok": True, "CL_NS": 0.95, "lift_to_weight_NS": 0.95, "case_dir": "a"},
            {"ok": True, "CL_NS": 1.2, "lift_to_weight_NS": 0.857, "case_dir": "b"},
            {"ok": False, "error": "not run", "case_dir": "c"}]
    out = apply_mesh_correction(designs, rows, path)
    assert out[0]["CL_NS"] == pytest.approx(1.045) and out[0]["lift_to_weight_NS"] == pytest.approx(1.045)
    assert out[0]["r_CL"] == pytest.approx(1.1)
    assert out[0]["CL_diff_pct"] == pytest.approx((1.045 - 1.0) / 1.045 * 100)
    assert not out[1]["ok"] and "Re = 20000 is outside the range [100, 15000]" in out[1]["error"]
    assert out[2] == rows[2] and rows[0]["CL_NS"] == 0.95            # inputs untouched
