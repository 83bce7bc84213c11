"""Training on tiny inputs (the full 125-case training is runs/build_quasi_steady_surrogate.py)."""

import json

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials

pytest.importorskip("torch")

from marsflap.cli import main
from marsflap.surrogate import quasi_steady_source
from marsflap.surrogate.openmdao_model import NeuralNetSurrogate
from marsflap.surrogate.network import Ensemble
from marsflap.surrogate.training import eq7_errors, train_ensemble, train_member


@pytest.fixture(scope="module")
def tiny_dataset():
    return quasi_steady_source.generate(levels=3)      # 27 cases, 5 held out


def test_eq7_errors():
    e = eq7_errors([1.0, 2.0], [1.1, 2.0])
    assert e["max_percent"] == pytest.approx(10.0) and e["min_percent"] == 0.0 and e["mean_percent"] == pytest.approx(5.0)


def test_ensemble_trains_and_reports_held_out_errors(tiny_dataset):
    ens = train_ensemble(tiny_dataset, "CL", n_members=2, adam_steps=300, lbfgs_steps=100)
    m = ens.manifest["metrics"]["test_eq7"]
    assert m["n_cases"] == 5
    assert m["mean_percent"] < 5.0
    assert ens.manifest["trained_on"]["data_hash"] == tiny_dataset.manifest()["data_hash"]
    # two members from different seeds differ, so the spread is informative
    assert not np.allclose(ens.members[0].weights[0], ens.members[1].weights[0])


def test_same_seed_reproduces_the_weights(tiny_dataset):
    a = train_ensemble(tiny_dataset, "CL", n_members=1, adam_steps=100, lbfgs_steps=20)
    b = train_ensemble(tiny_dataset, "CL", n_members=1, adam_steps=100, lbfgs_steps=20)
    np.testing.assert_array_equal(a.members[0].weights[1], b.members[0].weights[1])


def test_log_output_member_stays_positive_with_exact_derivatives(tiny_dataset, tmp_path):
    """C_P networks fit ln C_P: predictions positive, Jacobian = complex step, saved flag read back."""
    train, test = tiny_dataset.train_test()
    names = ["aspect_ratio", "reduced_frequency", "Re"]
    y = train.outputs["CP_aero_pitch"]
    ens = train_ensemble(tiny_dataset, "CP_aero_pitch", n_members=1, adam_steps=200, lbfgs_steps=50,
                         log_output=True)
    assert ens.members[0].log_output and ens.manifest["hyperparameters"]["log_output"] is True
    x = test.input_matrix(names)
    val, jac = ens.members[0].predict(x, jacobian=True)
    assert np.all(val > 0) and ens.manifest["metrics"]["test_eq7"]["mean_percent"] < 10.0
    h = 1e-30
    for j in range(3):
        xc = x.astype(complex)
        xc[:, j] += 1j * h * np.abs(x[:, j])
        np.testing.assert_allclose(jac[:, j], ens.members[0].predict(xc).imag / (h * np.abs(x[:, j])),
                                   rtol=1e-10)
    ens.save(tmp_path / "CP")
    back = Ensemble.load(tmp_path / "CP")
    assert back.members[0].log_output
    np.testing.assert_allclose(back.predict(x)[0], ens.predict(x)[0], rtol=1e-14)
    with pytest.raises(ValueError, match="positive targets"):
        train_member(x, -np.ones(len(x)), 0, adam_steps=1, lbfgs_steps=1, log_output=True)
    assert y.min() > 0


def test_cli_dataset_and_train_write_a_usable_model(tmp_path, capsys):
    assert main(["dataset", "quasi-steady", "--out", str(tmp_path / "data"), "--levels", "3"]) == 0
    out = tmp_path / "model"
    assert main(["train", "--dataset", str(tmp_path / "data" / "quasi_steady.csv"), "--out", str(out),
                 "--outputs", "CL,CP_aero_flap,CP_aero_pitch", "--members", "1", "--adam-steps", "200"]) == 0
    assert "held-out eq. 7 error" in capsys.readouterr().out
    assert json.loads((out / "metrics.json").read_text())["CL"]["test_eq7"]["n_cases"] == 5
    # the new model sizes a vehicle
    assert main(["size", "--surrogate", str(out), "--json"]) == 0


def test_openmdao_surrogate_model_trains_inside_metamodel(tiny_dataset):
    train, _ = tiny_dataset.train_test()
    x = train.input_matrix(["aspect_ratio", "reduced_frequency", "Re"])
    y = train.outputs["CL"]
    mm = om.MetaModelUnStructuredComp(vec_size=2)
    for name in ("aspect_ratio", "reduced_frequency", "Re"):
        mm.add_input(name, np.ones(2))
    mm.add_output("CL", np.ones(2), surrogate=NeuralNetSurrogate(n_members=1, adam_steps=200))
    for j, name in enumerate(("aspect_ratio", "reduced_frequency", "Re")):
        mm.options[f"train_{name}"] = x[:, j]
    mm.options["train_CL"] = y
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("mm", mm)
    prob.setup(force_alloc_complex=True)
    for j, name in enumerate(("aspect_ratio", "reduced_frequency", "Re")):
        prob.set_val(f"mm.{name}", np.array([x[0, j], x[3, j]]))
    prob.run_model()
    np.testing.assert_allclose(prob.get_val("mm.CL"), y[[0, 3]], rtol=2e-2)
    data = prob.check_partials(method="fd", out_stream=None)
    assert_check_partials(data, atol=1e-4, rtol=1e-3)


def test_retraining_member_0_from_the_shipped_data_reproduces_the_shipped_network():
    """The shipped weights come from the committed data set and code: retraining the first member
    with its seed gives the same network (CPU float64, one thread) to within 1 %: L-BFGS with a line
    search follows a slightly different path on a CPU with other floating-point kernels (0.09 % on the
    2026-12-17 machine, bit-identical on the one that trained it)."""
    from marsflap.surrogate.dataset import Dataset
    from marsflap.surrogate.registry import load_ensemble, model_directory
    from marsflap.surrogate.training import train_member
    shipped = load_ensemble("quasi-steady", "CL")
    ds = Dataset.load(model_directory("quasi-steady") / "quasi_steady.csv")
    train, test = ds.train_test()
    names = ["aspect_ratio", "reduced_frequency", "Re"]
    member = train_member(train.input_matrix(names), train.outputs["CL"], shipped.manifest["member_seeds"][0])
    x = test.input_matrix(names)
    np.testing.assert_allclose(member.predict(x), shipped.members[0].predict(x), rtol=1e-2)


def test_fast_tanh_of_the_members_equals_numpy_tanh_and_stays_complex_step_safe():
    from marsflap.surrogate.network import _tanh
    z = np.concatenate([np.linspace(-800.0, 800.0, 20001), np.linspace(-1e-8, 1e-8, 101), [0.0, -0.0]])
    assert z.size >= 4096                                  # the in-place path, not np.tanh itself
    np.testing.assert_allclose(_tanh(z.copy()), np.tanh(z), rtol=0, atol=4e-16)
    zc = np.array([0.3 + 1e-30j])
    assert _tanh(zc).imag[0] == pytest.approx(1e-30 * (1 - np.tanh(0.3) ** 2), rel=1e-12)


def test_a_member_gives_the_same_on_its_fast_and_its_numpy_tanh_path():
    """Many designs take the in-place tanh of doubled weights, few take np.tanh: same values and Jacobian."""
    from marsflap.surrogate.network import _FAST_TANH_MIN_SIZE
    from marsflap.surrogate.registry import load_ensemble
    member = load_ensemble("default", "CL").members[0]
    n = 2 * _FAST_TANH_MIN_SIZE
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(2, 6, n), rng.uniform(0.2, 0.6, n), 10 ** rng.uniform(2, 4, n)])
    y, jac = member.predict(x, jacobian=True)                     # fast path
    small = [member.predict(x[i:i + 16], jacobian=True) for i in range(0, 256, 16)]   # np.tanh path
    np.testing.assert_allclose(y[:256], np.concatenate([s[0] for s in small]), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(jac[:256], np.concatenate([s[1] for s in small]), rtol=1e-12, atol=1e-14)
