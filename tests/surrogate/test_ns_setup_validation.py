"""The NS set-up's distance to the published reference (issue 19) is shown with every NS-trained
model, and its numbers are those the validation run recorded."""

import json
from pathlib import Path

import pytest

from marsflap.surrogate import registry

RECORD = Path(__file__).resolve().parents[2] / "runs" / "results" / "validation" / "li_nabawy.json"


def test_stated_distances_are_the_recorded_ones():
    points = json.loads(RECORD.read_text())["points"]
    level = registry.NS_SETUP_VALIDATION["level"]
    for point, stated in registry.NS_SETUP_VALIDATION["CL_diff_pct"].items():
        row = next(r for r in points[point]["rows"] if r["level"] == level)
        assert row["CL_diff_pct"] == pytest.approx(stated, abs=0.05), point
    assert registry.NS_SETUP_VALIDATION["record"] == "runs/results/validation/li_nabawy.md"
    assert (RECORD.parent / "li_nabawy.md").exists()


@pytest.mark.parametrize("name", ["default", "navier-stokes", "navier-stokes-first-two-periods"])
def test_every_ns_model_names_its_validation_as_accuracy(name):
    text = registry.describe(name)
    assert "accuracy (validation of the NS set-up, medium mesh, against Li & Nabawy 2022" in text
    assert "+13 % at AR 3 / Re 100" in text and "+20 % at AR 1.5 / Re 100" in text
    assert "+7 % at AR 3 / Re 1000" in text
    assert registry.validation(name)["CL_diff_pct"] == registry.NS_SETUP_VALIDATION["CL_diff_pct"]


def test_the_low_fidelity_model_claims_no_ns_validation():
    assert registry.validation("quasi-steady") is None
    assert "Li & Nabawy" not in registry.describe("quasi-steady")


def test_low_fidelity_band_is_the_recorded_qs_ns_difference():
    """The quasi-steady models carry their rms difference to the NS data as their band (not the
    ensemble spread alone), and the numbers are those of the QS-vs-NS comparison."""
    import csv
    import math

    from marsflap.explore import uncertainty
    root = Path(__file__).resolve().parents[2]
    rows = list(csv.DictReader(open(root / registry.LOW_FIDELITY_ERROR["record"])))
    assert len(rows) == 125
    for q, stated in registry.LOW_FIDELITY_ERROR["rms_pct"].items():
        rms = math.sqrt(sum(float(r[f"{q}_diff_pct"]) ** 2 for r in rows) / len(rows))
        assert rms == pytest.approx(stated, abs=0.05), q
    for name in ("quasi-steady", "quasi-steady-kinematics"):
        assert registry.stated_precision(name)["CL"] == pytest.approx(0.447)
        basis = uncertainty.precision_stated(name)["CL"]
        assert basis.startswith("low-fidelity model: rms difference to marsflap's medium-mesh NS data")
        src = uncertainty.error_sources(uncertainty.stated_precision(name), {"CL": [0.001]},
                                        uncertainty.precision_stated(name))["CL"]
        assert "data precision 44.7 % (low-fidelity model" in uncertainty.source_text("CL", src)
        assert "accuracy: low-fidelity model: rms difference" in registry.describe(name)
    ns = uncertainty.error_sources(uncertainty.stated_precision("default"), {"CL": [0.001]},
                                   uncertainty.precision_stated("default"))["CL"]
    assert "(stated combined rms error against finer meshes, taken as half-width)" in uncertainty.source_text("CL", ns)


def test_medium_mesh_band_is_the_recorded_distance_to_the_finer_meshes():
    """MEDIUM_MESH_ERROR is the rms over the 13 ladders of (target - medium)/target, from the v3 correction's
    record, and it is the band of the uncorrected medium model."""
    import json
    import math
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    rec = json.loads((root / registry.MEDIUM_MESH_ERROR["record"]).read_text())
    for q, stated in registry.MEDIUM_MESH_ERROR["rms_pct"].items():
        e = [1.0 - 1.0 / p["r"] for p in rec["quantities"][q]["points"]]
        assert len(e) == 13
        assert stated == pytest.approx(100 * math.sqrt(sum(x * x for x in e) / len(e)), abs=0.05)
    assert registry.stated_precision("navier-stokes")["CL"] == pytest.approx(0.118)
    assert "13 resolution ladders" in registry.precision_basis("navier-stokes")
    assert "CL 11.8 %" in registry.describe("navier-stokes")
