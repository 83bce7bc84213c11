"""The shipped v3 default ('navier-stokes-v3', HIGH FIDELITY, issue 19): the complete v2 database (125
medium-mesh cases with phase-binned histories) times the mesh correction refit with the 13 uniform
ladders, the interior ones included (runs/results/mesh_correction_v3/).  Its provenance, held-out
errors, the stated precision and accuracy, golden values, and v2 staying selectable."""

import json
from pathlib import Path

import numpy as np
import pytest

from marsflap.campaign import database as ns_source
from marsflap.surrogate import grid
from marsflap.surrogate.dataset import Dataset
from marsflap.surrogate.phase_model import load_phase_model
from marsflap.surrogate.registry import DEFAULT_MODEL, MODELS, describe, load_ensemble, model_directory

ROOT = Path(__file__).resolve().parents[2]
V2_DATA = ROOT / "runs" / "results" / "ns_database_v2" / "navier_stokes.csv"
RECORDED_METRICS = ROOT / "runs" / "results" / "ns_surrogate_v3" / "metrics.json"
CORRECTION = ROOT / "runs" / "results" / "mesh_correction_v3" / "correction.json"
X = np.array([[4.0, 0.2, 853.47], [2.0, 0.6, 12000.0], [6.0, 0.4, 200.0]])


def test_v3_is_the_default_and_v2_stays_selectable():
    assert DEFAULT_MODEL == "navier-stokes-v3"
    assert model_directory("default") == model_directory("navier-stokes-v3")
    assert "navier-stokes-v2" in MODELS
    for output in ns_source.OUTPUTS:
        man = load_ensemble("default", output).manifest
        assert man["fidelity"].startswith("high") and "mesh correction from 13 ladders" in man["label"]
    text = describe()
    assert "precision (against marsflap's own finer meshes)" in text and "CL 10.5 %" in text
    assert "accuracy (validation of the NS set-up" in text and "Li & Nabawy" in text
    assert "CL 9.3 %" in describe("navier-stokes-v2")            # v2 keeps its own stated numbers


def test_trained_on_the_v2_database_times_the_refit_correction():
    committed = Dataset.load(V2_DATA)
    assert committed.n_cases == 125 and set(committed.provenance["level"]) == {"medium"}
    correction = json.loads(CORRECTION.read_text())
    assert len(correction["ladders"]) >= 13
    held_out = ns_source.full_grid_split()
    for output in ns_source.OUTPUTS:
        t = load_ensemble("navier-stokes-v3", output).manifest["trained_on"]
        assert (t["n_train"], t["n_test"]) == (100, 25) and t["split_seed"] == grid.SPLIT_SEED
        assert sorted(t["test_case_ids"]) == sorted(held_out)
        mc = t["source"]["mesh_correction"]
        assert mc["combined_error"] == pytest.approx(
            {q: correction["quantities"][q]["combined_error"] for q in mc["combined_error"]}, rel=1e-12)
    # corrected by the v3 correction, which differs from v2's
    v3 = Dataset.load(model_directory("navier-stokes-v3") / "navier_stokes_corrected.csv")
    v2 = Dataset.load(model_directory("navier-stokes-v2") / "navier_stokes_corrected.csv")
    ratio = v3.outputs["CL"] / committed.outputs["CL"]
    assert np.all(ratio > 0.9) and np.all(ratio < 1.4)
    assert np.max(np.abs(v3.outputs["CL"] / v2.outputs["CL"] - 1)) > 1e-3


def test_held_out_errors_of_the_means_and_histories_are_recorded():
    rec = json.loads(RECORDED_METRICS.read_text())
    assert rec["complete"] and rec["installed"] and rec["n_cases"] == 125
    for output in ns_source.OUTPUTS:
        shipped = load_ensemble("navier-stokes-v3", output).manifest["metrics"]["test_eq7"]
        assert rec["metrics"][output]["test_eq7"] == pytest.approx(shipped, rel=1e-12)
    assert rec["metrics"]["CL"]["test_eq7"]["max_percent"] < 8.8       # the paper's network: 8.8 %
    phase = load_phase_model("navier-stokes-v3")
    assert phase.manifest["metrics"]["test"] == rec["phase_metrics"]["test"]
    t = phase.manifest["metrics"]["test"]
    assert t["CL_mean_eq7"]["max_percent"] < 3.0
    assert t["CP_aero_flap_from_histories_eq7"]["max_percent"] < 5.0
    assert t["CL_history_rms_over_amplitude"]["max"] < 0.05


def test_golden_predictions_pin_the_shipped_weights():
    for output, golden in GOLDEN.items():
        mean, std = load_ensemble("navier-stokes-v3", output).predict(X)
        np.testing.assert_allclose(mean, golden, rtol=1e-10, err_msg=output)
        assert np.all(std < 0.05 * np.abs(mean))
    coeffs, std = load_phase_model("navier-stokes-v3").predict(X)[:2]
    np.testing.assert_allclose(coeffs[:, 0, 0], GOLDEN_PHASE_CL_A0, rtol=1e-10)
    np.testing.assert_allclose(coeffs[:, 0, 0], GOLDEN["CL"], rtol=0.03)


# pinned from the shipped weights (runs/train_ns_surrogate.py --dataset runs/results/ns_database_v2/
# navier_stokes.csv --mesh-correction runs/results/mesh_correction_v3/correction.json --phase --install
# --install-as navier-stokes-v3)
GOLDEN = {
    "CL": [1.0624799521490165, 3.0253276427250397, 1.7959257427002786],
    "CP_aero_flap": [1.0762310060826095, 2.3791978006639294, 1.5266321726481966],
    "CP_aero_pitch": [0.41210049347123084, 10.713130741383644, 3.9366747443854857],
}
GOLDEN_PHASE_CL_A0 = [1.0635850648060945, 3.037805753176872, 1.7939171028215393]
