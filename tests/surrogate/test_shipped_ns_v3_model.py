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
from marsflap.surrogate.registry import DEFAULT_MODEL, MODELS, describe, load_ensemble, model_directory

ROOT = Path(__file__).resolve().parents[2]
V2_DATA = ROOT / "runs" / "results" / "ns_database_v2" / "navier_stokes.csv"
CORRECTION = ROOT / "runs" / "results" / "mesh_correction_v3" / "correction.json"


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

# the held-out errors and the golden values of v3 are tested beside v2's (test_shipped_ns_v2_model.py)
