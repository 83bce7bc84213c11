"""The sampling logic of the five-input NS campaign (campaign.adaptive_sampling): box and scaling,
scrambled Sobol start set, relevance to real designs, batch selection, stopping test, learning curve."""

import json
import math

import numpy as np
import pytest

from marsflap.campaign import adaptive_sampling as ads
from marsflap.surrogate import grid

PAPER_CENTRE = [4.0, 0.4, 1225.0, 45.0, 2.0]


def test_box_takes_the_database_domain_and_the_issue_ranges():
    for n in grid.INPUT_NAMES:
        assert ads.BOX[n] == tuple(grid.TRAINING_DOMAIN[n])
    assert ads.BOX["pitch_amplitude"] == (25.0, 65.0) and ads.BOX["delta"] == (0.5, 5.0)


def test_unit_scaling_is_linear_in_ar_k_a_and_logarithmic_in_re_delta():
    lo = [ads.BOX[n][0] for n in ads.INPUT_NAMES]
    hi = [ads.BOX[n][1] for n in ads.INPUT_NAMES]
    mid = [4.0, 0.4, math.sqrt(100 * 15000), 45.0, math.sqrt(0.5 * 5.0)]
    u = ads.to_unit([lo, hi, mid])
    assert np.allclose(u[0], 0) and np.allclose(u[1], 1) and np.allclose(u[2], 0.5)
    assert np.allclose(ads.from_unit(u), [lo, hi, mid])
    with pytest.raises(ValueError, match=r"pitch_amplitude = 70.0 is outside the campaign box \[25, 65\]"):
        ads.to_unit([[4.0, 0.4, 1000.0, 70.0, 2.0]])


def test_scrambled_sobol_start_set_is_stratified_and_seeded():
    x = ads.sobol_points(64, seed=3)
    assert x.shape == (64, 5)
    u = ads.to_unit(x)
    for j in range(5):          # a scrambled Sobol net: one point in each 1/64 of every axis
        assert np.array_equal(np.sort(np.floor(u[:, j] * 64).astype(int)), np.arange(64))
    assert np.array_equal(x, ads.sobol_points(64, seed=3))
    assert not np.allclose(x, ads.sobol_points(64, seed=4))
    # a skipped stream continues the same sequence
    assert np.allclose(ads.sobol_points(8, seed=3, skip=8), ads.sobol_points(16, seed=3)[8:])


def test_trailing_edge_mach_is_the_exact_local_maximum_for_the_paper_waveforms():
    pts = np.array([[4.0, 0.6, 1000.0, 45.0, 2.0], [2.0, 0.2, 300.0, 45.0, 2.0], [6.0, 0.4, 5000.0, 60.0, 3.0]])
    q = ads.design_quantities(pts)
    # the docstring's number: ~0.25 at k 0.6 with the paper's waveforms
    assert q["trailing_edge_mach"][0] == pytest.approx(8 * 0.6 * (math.pi / 4) * 2 / (math.pi * math.tanh(2)) * 0.1)
    assert q["trailing_edge_mach"][0] == pytest.approx(0.249, abs=0.002)
    assert np.all(q["local_mach"] >= q["trailing_edge_mach"] * (1 - 1e-3))
    assert np.allclose(q["local_mach"], q["trailing_edge_mach"], rtol=0.02)
    assert np.allclose(q["Phi_deg"], np.degrees(1.0 / (2 * pts[:, 1] * pts[:, 0])))      # eq. 13


def test_relevance_is_one_inside_the_limits_and_decays_outside():
    inside = [4.0, 0.2, 5000.0, 25.0, 0.5]
    re_edge = [4.0, 0.2, 15000.0, 25.0, 0.5]            # Re 1.5 x the limit: weight 1/e
    fast = [4.0, 0.6, 1000.0, 65.0, 5.0]                # local Mach ~0.87: at the floor
    w = ads.relevance([inside, re_edge, fast])
    assert w[0] == 1.0
    assert w[1] == pytest.approx(math.exp(-1.0), rel=1e-9)
    assert w[2] == ads.RELEVANCE_FLOOR
    # a stricter user limit on the local Mach number lowers the weight of a point that met the default
    mid = [4.0, 0.4, 1000.0, 45.0, 2.0]
    q = ads.design_quantities([mid])
    assert 0.1 < q["local_mach"][0] < 0.3 and ads.relevance([mid])[0] == 1.0
    strict = ads.relevance([mid], limits={"local_mach": 0.1})[0]
    assert strict == pytest.approx(max(ads.RELEVANCE_FLOOR, math.exp(-((q["local_mach"][0] - 0.1) / 0.05) ** 2)))
    with pytest.raises(ValueError, match="unknown limits"):
        ads.relevance([mid], limits={"span": 1.0})


def test_disagreement_is_relative_spread_over_each_target():
    pred = {"CL": (np.array([1.0, 2.0]), np.array([0.03, 0.03])),
            "CP_aero_pitch": (np.array([0.1, 0.1]), np.array([0.001, 0.01]))}
    s = ads.disagreement(pred)
    assert s == pytest.approx([1.0, 2.0])       # CL 3 %/3 % = 1; C_P,pitch 10 %/5 % = 2
    with pytest.raises(ValueError, match="no target"):
        ads.disagreement({"CD": (np.ones(2), np.ones(2))})


def test_select_batch_takes_the_best_scores_at_a_minimum_distance():
    base = np.array(PAPER_CENTRE)
    cand = np.array([base, base, base, base])
    cand[:, 0] = [2.0, 2.1, 4.0, 6.0]               # unit distance 0, 0.025, 0.5, 1 along AR
    score = np.array([1.0, 0.9, 0.5, 0.1])
    assert ads.select_batch(cand, score, 3, min_distance=0.1) == [0, 2, 3]   # 1 is too close to 0
    assert ads.select_batch(cand, score, 2, min_distance=0.0) == [0, 1]
    # planned cases keep picks away too
    assert ads.select_batch(cand, score, 3, existing=[cand[2]], min_distance=0.1) == [0, 3]
    with pytest.raises(ValueError, match="one finite value per candidate"):
        ads.select_batch(cand, score[:2], 1)


def test_propose_batch_prefers_disagreement_where_designs_are_relevant():
    def predict(x):     # disagreement grows with k; the relevance cuts the fast-pitching corner
        return {"CL": (np.ones(len(x)), 0.03 * x[:, 1] / 0.6)}
    pts, why = ads.propose_batch(predict, np.zeros((0, 5)), 4, seed=7, n_candidates=256, space_filling=0.0)
    assert len(pts) == 4 and len(why) == 4 and "relevance" in why[0]
    w = ads.relevance(pts)
    assert np.all(pts[:, 1] > 0.4) and np.all(w > 0.5)
    u = ads.to_unit(pts)
    assert min(np.linalg.norm(u[i] - u[j]) for i in range(4) for j in range(i)) >= ads.MIN_DISTANCE


def test_mixed_batch_fills_the_relevant_interior_away_from_the_planned_cases():
    """Half a batch by score, half space-filling inside the limits: with the planned cases and the
    disagreement both at high k, the space-filling picks go to low k, all relevant, all apart."""
    def predict(x):
        return {"CL": (np.ones(len(x)), 0.03 * x[:, 1] / 0.6)}
    existing = ads.from_unit(np.column_stack([np.full(8, 0.5), np.linspace(0.8, 1.0, 8), np.full((8, 3), 0.5)]))
    pts, why = ads.propose_batch(predict, existing, 6, seed=7, n_candidates=512)
    assert len(pts) == 6 and sum(w.startswith("adaptive") for w in why) == 3
    fill = pts[[w.startswith("space-filling") for w in why]]
    assert len(fill) == 3 and np.all(ads.relevance(fill) == 1.0)
    assert np.mean(fill[:, 1]) < np.mean(pts[:3, 1])                # away from the high-k cluster and picks
    u, ue = ads.to_unit(pts), ads.to_unit(existing)
    assert min(np.linalg.norm(u[i] - u[j]) for i in range(6) for j in range(i)) >= ads.MIN_DISTANCE
    assert np.min(np.linalg.norm(u[:, None] - ue[None], axis=2)) >= ads.MIN_DISTANCE
    # the maximin rule: the first space-filling pick is the eligible candidate farthest from all planned
    cand = ads.sobol_points(512, 7)
    eligible = ads.relevance(cand) >= 1.0
    taken = np.concatenate([existing, pts[:3]])
    d = np.min(np.linalg.norm(ads.to_unit(cand)[:, None] - ads.to_unit(taken)[None], axis=2), axis=1)
    np.testing.assert_allclose(fill[0], cand[np.flatnonzero(eligible)[np.argmax(d[eligible])]])
    with pytest.raises(ValueError, match="space_filling"):
        ads.propose_batch(predict, existing, 2, seed=7, n_candidates=64, space_filling=1.5)


def test_stopping_test_of_eq7_targets():
    good = {"CL": {"max_percent": 2.9, "mean_percent": 0.9}, "CP_aero_flap": {"max_percent": 4.9, "mean_percent": 1},
            "CP_aero_pitch": {"max_percent": 1.0, "mean_percent": 0.5}}
    assert ads.stop_test(good) == (True, [])
    bad = {**good, "CL": {"max_percent": 2.0, "mean_percent": 1.0}}
    met, why = ads.stop_test(bad)
    assert not met and why == ["CL mean 1.00 % >= 1 %"]
    met, why = ads.stop_test({k: v for k, v in good.items() if k != "CP_aero_pitch"})
    assert not met and why == ["CP_aero_pitch: no held-out errors"]


def test_learning_curve_json_and_csv(tmp_path):
    m = {o: {"max_percent": 5.0, "mean_percent": 2.0} for o in ads.TARGETS}
    path = tmp_path / "curve.json"
    ads.write_learning_curve(path, ads.learning_curve_row("ns", 40, 125, 10, 50, m, 0.01))
    ads.write_learning_curve(path, ads.learning_curve_row("qs-ratio", 40, 125, 10, 50, m))
    m2 = {o: {"max_percent": 1.0, "mean_percent": 0.5} for o in ads.TARGETS}
    rows = ads.write_learning_curve(path, ads.learning_curve_row("ns", 40, 125, 10, 50, m2))   # refit: replaced
    assert [(r["mode"], r["CL_max"]) for r in rows] == [("ns", 1.0), ("qs-ratio", 5.0)]
    assert rows[0]["stop_met"] and not rows[1]["stop_met"] and rows[0]["n_train"] == 165
    data = json.loads(path.read_text())
    assert data["budget"] == 250 and data["targets_percent"]["CL"]["max_percent"] == 3.0
    lines = path.with_suffix(".csv").read_text().splitlines()
    assert lines[0].split(",")[:3] == ["mode", "n_campaign_train", "n_slice"] and len(lines) == 3
