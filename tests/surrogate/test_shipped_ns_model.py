"""The shipped default networks, trained on marsflap's own 125-case Navier-Stokes set (HIGH
FIDELITY): the default, its provenance (the committed data set, the fixed 100/25 split), the held-out
errors recorded beside the paper's, golden values, and retraining from the committed data
reproducing the shipped metrics."""

import json
from pathlib import Path

import numpy as np
import pytest

from marsflap.campaign import database as ns_source
from marsflap.surrogate import grid
from marsflap.surrogate.dataset import Dataset
from marsflap.surrogate.registry import DEFAULT_MODEL, describe, load_ensemble, model_directory

ROOT = Path(__file__).resolve().parents[2]
NS_DATA = ROOT / "runs" / "results" / "ns_database" / "navier_stokes.csv"
RECORDED_METRICS = ROOT / "runs" / "results" / "ns_surrogate" / "metrics.json"
NAMES = ["aspect_ratio", "reduced_frequency", "Re"]


def test_the_medium_model_stays_selectable_and_labelled():
    """The default until the v2 model (issue 13): selectable by name, labelled medium mesh, high fidelity."""
    assert DEFAULT_MODEL == "navier-stokes-v3"
    assert model_directory("navier-stokes") != model_directory("default")
    for output in ns_source.OUTPUTS:
        man = load_ensemble("navier-stokes", output).manifest
        assert man["fidelity"] == "high" and "high fidelity" in man["label"] and "medium mesh" in man["label"]
        assert man["architecture"] == "3-64-64-1" and man["weights_per_member"] == 4481
    assert "high fidelity" in describe("navier-stokes") and "navier_stokes" in describe("navier-stokes")
    # the quasi-steady model stays selectable by name
    assert load_ensemble("quasi-steady", "CL").manifest["fidelity"] == "low"


def test_the_medium_model_has_phase_networks_from_the_v2_records():
    """runs/train_ns_surrogate.py --phase-only --install: the medium model's phase networks, trained on the
    uncorrected v2 records (whose means are the v1 records' to round-off), so power_model='eq16-18' works
    with it; their cycle mean follows the medium <CL> network, not the corrected one."""
    from marsflap.surrogate.phase_model import load_phase_model
    phase = load_phase_model("navier-stokes")
    assert "mesh correction" not in phase.manifest["label"]
    x = np.array([[4.0, 0.2, 853.47], [2.0, 0.6, 12000.0], [6.0, 0.4, 200.0]])
    a0 = phase.predict(x)[0][:, 0, 0]
    np.testing.assert_allclose(a0, GOLDEN["CL"], rtol=0.03)
    assert phase.manifest["metrics"]["test"]["CL_mean_eq7"]["max_percent"] < 3.0


def test_trained_on_the_committed_125_case_set_with_the_fixed_split():
    committed = Dataset.load(NS_DATA)
    shipped_copy = Dataset.load(model_directory("navier-stokes") / "navier_stokes.csv")
    assert committed.n_cases == 125 == ns_source.grid.LEVELS ** 3
    assert committed.manifest()["data_hash"] == shipped_copy.manifest()["data_hash"]
    held_out = ns_source.full_grid_split()
    for output in ns_source.OUTPUTS:
        t = load_ensemble("navier-stokes", output).manifest["trained_on"]
        assert t["data_hash"] == committed.manifest()["data_hash"]
        assert (t["n_train"], t["n_test"]) == (100, 25) and t["split_seed"] == grid.SPLIT_SEED
        assert sorted(t["test_case_ids"]) == sorted(held_out)
    # every case carries its provenance: solver and version, mesh, steps, periods, cycle change, time
    prov = committed.provenance
    assert set(prov["status"]) == {"done"} and set(prov["level"]) == {"medium"}
    assert all(v.startswith("v") for v in prov["solver_version"])
    for col in ("cells", "time_steps", "periods_averaged", "cycle_change_CL", "wall_s"):
        assert all(str(v) != "" for v in prov[col]), col


def test_held_out_errors_are_recorded_beside_the_papers():
    rec = json.loads(RECORDED_METRICS.read_text())
    assert rec["complete"] and rec["installed"] and rec["n_cases"] == 125
    assert rec["paper_test_eq7"] == {"max_percent": 8.8, "min_percent": 0.14, "mean_percent": 2.5}
    for output in ns_source.OUTPUTS:
        shipped = load_ensemble("navier-stokes", output).manifest["metrics"]["test_eq7"]
        assert rec["metrics"][output]["test_eq7"] == pytest.approx(shipped, rel=1e-12)
        assert shipped["n_cases"] == 25
    cl = rec["metrics"]["CL"]["test_eq7"]
    assert cl["max_percent"] < 8.8 and cl["mean_percent"] < 2.5      # as good as the paper's or better
    md = (RECORDED_METRICS.parent / "metrics.md").read_text()
    assert "| paper <CL>" in md and "125 of 125 grid cases (complete)" in md


def test_golden_predictions_pin_the_shipped_weights():
    x = np.array([[4.0, 0.2, 853.47], [2.0, 0.6, 12000.0], [6.0, 0.4, 200.0]])
    for output, golden in GOLDEN.items():
        mean, std = load_ensemble("navier-stokes", output).predict(x)
        np.testing.assert_allclose(mean, golden, rtol=1e-10, err_msg=output)
        assert np.all(std < 0.05 * mean)


def test_retraining_from_the_committed_data_reproduces_the_shipped_metrics():
    """runs/train_ns_surrogate.py --install trained the shipped weights from the committed data set:
    retraining the <CL> ensemble with the recorded seeds and steps gives the same networks and so the
    same held-out errors; member 0 of each power network likewise (CPU float64, one thread).  To within
    1 % in the predictions and 0.1 percentage point in the errors: L-BFGS with a line search follows a
    slightly different path on a CPU with other floating-point kernels (on the 2026-12-17 machine the
    held-out max error is 0.856 % against the shipped 0.875 %; bit-identical on the machine that
    trained it)."""
    pytest.importorskip("torch")
    from marsflap.surrogate.build import LOG_OUTPUTS
    from marsflap.surrogate.training import train_ensemble, train_member
    ds = Dataset.load(NS_DATA)
    shipped = load_ensemble("navier-stokes", "CL")
    hp = shipped.manifest["hyperparameters"]
    again = train_ensemble(ds, "CL", n_members=len(shipped.members), seed=shipped.manifest["member_seeds"][0],
                           adam_steps=hp["adam_steps"], lbfgs_steps=hp["lbfgs_steps"], log_output=False)
    for key in ("max_percent", "min_percent", "mean_percent"):
        assert again.manifest["metrics"]["test_eq7"][key] == pytest.approx(
            shipped.manifest["metrics"]["test_eq7"][key], abs=0.1)
    train, test = ds.train_test()
    x = test.input_matrix(NAMES)
    np.testing.assert_allclose(again.predict(x)[0], shipped.predict(x)[0], rtol=1e-2)
    for output in ("CP_aero_flap", "CP_aero_pitch"):
        ens = load_ensemble("navier-stokes", output)
        assert ens.members[0].log_output == (output in LOG_OUTPUTS)
        member = train_member(train.input_matrix(NAMES), train.outputs[output], ens.manifest["member_seeds"][0],
                              adam_steps=hp["adam_steps"], lbfgs_steps=hp["lbfgs_steps"],
                              log_output=ens.members[0].log_output)
        np.testing.assert_allclose(member.predict(x), ens.members[0].predict(x), rtol=1e-2, err_msg=output)


# pinned from the shipped weights (regenerate with runs/train_ns_surrogate.py --install and update)
GOLDEN = {
    "CL": [1.032546689083523, 2.728171957784933, 1.657678141019852],
    "CP_aero_flap": [1.028677011453776, 1.9756698157518315, 1.4469816592548663],
    "CP_aero_pitch": [0.42725622456102164, 10.656397796595797, 3.954740141835381],
}


def test_the_label_states_the_measured_accuracy_against_a_finer_mesh():
    """A claim of fidelity names its independent reference and the distance to it (issue 13's study)."""
    from marsflap.surrogate.registry import describe
    text = describe("navier-stokes")
    assert "below the fine mesh at 8 of the 9 corners and centre" in text and "box_gci.md" in text
    # the low-fidelity model states its distance to the NS data as its accuracy, no finer-mesh claim
    qs = describe("quasi-steady")
    assert "accuracy: low-fidelity model: rms difference to marsflap's medium-mesh NS data" in qs
    assert "fine mesh" not in qs
