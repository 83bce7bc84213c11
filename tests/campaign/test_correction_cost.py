"""Cost against error of the mesh-corrected NS data (issue 19 item 3), on the committed ladders."""

from pathlib import Path

import pytest

from marsflap.campaign import correction_cost as cc
from marsflap.campaign import mesh_correction as mc
from marsflap.campaign import mesh_ladders as ml

STUDIES = Path(__file__).resolve().parents[2] / "runs" / "results" / "resolution_study"


@pytest.fixture(scope="module")
def ladders():
    return ml.read_ladders(STUDIES)


def test_medium_row_is_the_committed_correction(ladders):
    """At the medium level the curve refits exactly the correction build_correction makes."""
    curve = cc.cost_error_curve(ladders, STUDIES)
    ref = mc.build_correction(STUDIES)
    med = next(r for r in curve["levels"] if r["level"] == "medium")
    for q, res in ref["quantities"].items():
        row = med["quantities"][q]
        assert row["combined_error"] == pytest.approx(res["combined_error"])
        assert row["loo_rms"] == pytest.approx(res["loo_rms"])
        assert row["uncorrected_rms"] == pytest.approx(res["uncorrected_rms"])
        assert row["basis"] == res["chosen"]
        # the floor: no level's combined error goes below the targets' own uncertainty
        for r in curve["levels"]:
            assert r["quantities"][q]["combined_error"] >= curve["u_target_rms"][q] - 1e-12
    costs = [r["cost"]["cell_steps_per_period"] for r in curve["levels"]]
    assert costs == sorted(costs) and costs[0] > 0       # coarse < medium < baseline
    md = cc.curve_markdown(curve)
    assert all(f"| {lv} |" in md for lv in cc.CANDIDATE_LEVELS)


def test_floor_rows_use_the_triples_ending_at_each_level(ladders):
    floor = cc.floor_by_finest_level(ladders, STUDIES)
    assert floor["n_ladders"] >= 1 and [r["finest"] for r in floor["rows"]] == ["fine", "extra-fine"]
    lad = next(la for la in ladders if la.study == floor["studies"][0])
    cpc, vals = lad.series("CL")
    n = lad.levels.index("fine") + 1
    one = ml.best_estimate(cpc[:n], vals[:n])
    # with one ladder the rms is that ladder's relative uncertainty
    single = cc.floor_by_finest_level([lad], STUDIES)
    assert single["rows"][0]["u_target_rms"]["CL"] == pytest.approx(one["uncertainty"] / abs(one["value"]))
    assert single["rows"][0]["target_shift_rms"]["CL"] == 0.0
    assert floor["rows"][1]["cost"]["cell_steps_per_period"] > floor["rows"][0]["cost"]["cell_steps_per_period"]


def test_a_level_no_ladder_has_is_reported_not_raised(ladders):
    curve = cc.cost_error_curve(ladders, STUDIES, levels=("tiny",))
    row = curve["levels"][0]
    assert row["cost"] is None and all("error" in v for v in row["quantities"].values())
