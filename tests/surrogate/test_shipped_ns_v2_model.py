"""The shipped v2 model ('navier-stokes-v2', the default until v3, HIGH FIDELITY, issue 13): trained on the complete v2
database (125 medium-mesh cases with phase-binned histories) times the mesh correction learned from the
resolution studies, with the phase-resolved networks that power_model='eq16-18' needs.  Its
provenance, the held-out errors recorded beside the paper's, the stated accuracy (the corrected data's
combined error against finer meshes), golden values, and the medium models staying selectable."""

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
RECORDED_METRICS = {"navier-stokes-v2": ROOT / "runs" / "results" / "ns_surrogate_v2" / "metrics.json",
                    "navier-stokes-v3": ROOT / "runs" / "results" / "ns_surrogate_v3" / "metrics.json"}
CORRECTION = ROOT / "runs" / "results" / "mesh_correction" / "correction.json"
X = np.array([[4.0, 0.2, 853.47], [2.0, 0.6, 12000.0], [6.0, 0.4, 200.0]])


def test_v2_and_the_medium_models_stay_selectable():
    assert DEFAULT_MODEL == "navier-stokes-v3"
    assert model_directory("default") != model_directory("navier-stokes-v2")
    for output in ns_source.OUTPUTS:
        man = load_ensemble("navier-stokes-v2", output).manifest
        assert man["fidelity"].startswith("high") and "mesh correction" in man["label"]
    for medium in ("navier-stokes", "navier-stokes-first-two-periods"):
        assert medium in MODELS and "mesh correction" not in load_ensemble(medium, "CL").manifest["label"]
    text = describe("navier-stokes-v2")
    assert "precision (against marsflap's own finer meshes): mesh-corrected medium data, combined error" in text
    assert "CL 9.3 %" in text
    assert "below the fine mesh" in describe("navier-stokes")          # the medium label keeps its accuracy


def test_trained_on_the_complete_v2_database_times_the_committed_correction():
    committed = Dataset.load(V2_DATA)
    assert committed.n_cases == 125 and set(committed.provenance["level"]) == {"medium"}
    correction = json.loads(CORRECTION.read_text())
    held_out = ns_source.full_grid_split()
    for output in ns_source.OUTPUTS:
        t = load_ensemble("navier-stokes-v2", output).manifest["trained_on"]
        assert (t["n_train"], t["n_test"]) == (100, 25) and t["split_seed"] == grid.SPLIT_SEED
        assert sorted(t["test_case_ids"]) == sorted(held_out)
        mc = t["source"]["mesh_correction"]
        assert mc["combined_error"] == pytest.approx(
            {q: correction["quantities"][q]["combined_error"] for q in mc["combined_error"]}, rel=1e-12)
    # the corrected outputs are the committed medium outputs times r > 0, not the medium values
    shipped = Dataset.load(model_directory("navier-stokes-v2") / "navier_stokes_corrected.csv")
    ratio = shipped.outputs["CL"] / committed.outputs["CL"]
    assert np.all(ratio > 0.9) and np.all(ratio < 1.3) and np.ptp(ratio) > 1e-3


@pytest.mark.parametrize("model", ["navier-stokes-v2", "navier-stokes-v3"])
def test_held_out_errors_of_the_means_and_histories_are_recorded(model):
    rec = json.loads(RECORDED_METRICS[model].read_text())
    assert rec["complete"] and rec["installed"] and rec["n_cases"] == 125
    for output in ns_source.OUTPUTS:
        shipped = load_ensemble(model, output).manifest["metrics"]["test_eq7"]
        assert rec["metrics"][output]["test_eq7"] == pytest.approx(shipped, rel=1e-12)
    assert rec["metrics"]["CL"]["test_eq7"]["max_percent"] < 8.8       # the paper's network: 8.8 %
    phase = load_phase_model(model)
    assert phase.manifest["metrics"]["test"] == rec["phase_metrics"]["test"]
    t = phase.manifest["metrics"]["test"]
    assert t["CL_mean_eq7"]["max_percent"] < 3.0
    assert t["CP_aero_flap_from_histories_eq7"]["max_percent"] < 5.0
    assert t["CL_history_rms_over_amplitude"]["max"] < 0.05


@pytest.mark.parametrize("model", ["navier-stokes-v2", "navier-stokes-v3"])
def test_golden_predictions_pin_the_shipped_weights(model):
    golden, golden_phase_a0 = GOLDEN[model]
    for output, values in golden.items():
        mean, std = load_ensemble(model, output).predict(X)
        np.testing.assert_allclose(mean, values, rtol=1e-10, err_msg=output)
        assert np.all(std < 0.05 * np.abs(mean))
    coeffs, std = load_phase_model(model).predict(X)[:2]
    np.testing.assert_allclose(coeffs[:, 0, 0], golden_phase_a0, rtol=1e-10)
    # the phase model's cycle mean and the <CL> network are trained on the same corrected means
    np.testing.assert_allclose(coeffs[:, 0, 0], golden["CL"], rtol=0.03)


# pinned from the shipped weights: v2 from runs/train_ns_surrogate.py --mesh-correction
# runs/results/mesh_correction/correction.json --phase --install; v3 from --dataset
# runs/results/ns_database_v2/navier_stokes.csv --mesh-correction runs/results/mesh_correction_v3/correction.json
# --phase --install --install-as navier-stokes-v3 (regenerate and update when a model is retrained)
GOLDEN = {
    "navier-stokes-v2": ({
        "CL": [1.0747850489635125, 3.037401563230067, 1.8027000468104089],
        "CP_aero_flap": [1.0872860877343957, 2.0880314149682957, 1.5293460207843197],
        "CP_aero_pitch": [0.4258841376030375, 10.62092333460553, 3.941693424375763],
    }, [1.0748290694982072, 3.0468099059507825, 1.800907409769522]),
    "navier-stokes-v3": ({
        "CL": [1.0624799521490165, 3.0253276427250397, 1.7959257427002786],
        "CP_aero_flap": [1.0762310060826095, 2.3791978006639294, 1.5266321726481966],
        "CP_aero_pitch": [0.41210049347123084, 10.713130741383644, 3.9366747443854857],
    }, [1.0635850648060945, 3.037805753176872, 1.7939171028215393]),
}
