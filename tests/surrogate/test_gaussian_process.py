"""marsflap.surrogate.gaussian_process: the fit recovers a smooth response, its Jacobians are exact (mean
and posterior std against central differences, complex step against the Jacobian), the files round-trip
and refuse damage, and load_surrogate tells a GP from a network ensemble."""

import numpy as np
import pytest

from marsflap.surrogate.gaussian_process import FAMILY, GaussianProcessModel, load_surrogate
from marsflap.surrogate.network import MLP, Ensemble, ModelFileError

NAMES = ["aspect_ratio", "reduced_frequency", "Re"]


def _box(n, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(2, 6, n), rng.uniform(0.2, 0.6, n), 10 ** rng.uniform(2, 4, n)])


def _response(x):
    return 1.0 + 0.1 * x[:, 0] + 0.8 * np.sin(3.0 * x[:, 1]) + 0.05 * np.log10(x[:, 2]) ** 2


@pytest.fixture(scope="module")
def gp():
    x = _box(60, 0)
    return GaussianProcessModel.fit(x, _response(x), NAMES, "CL", (False, False, True), log_output=True,
                                    manifest={"k_convention": "paper"})


def test_fit_recovers_a_smooth_response_and_is_surer_at_its_data(gp):
    xt = _box(40, 1)
    mean, std = gp.predict(xt)
    assert np.max(np.abs(mean / _response(xt) - 1.0)) < 2e-3
    _, std_train = gp.predict(_box(60, 0))
    assert np.all(std > 0) and np.median(std_train) < 0.5 * np.median(std)
    assert gp.log_inputs.tolist() == [False, False, True] and gp.length_scales.shape == (3,)
    np.testing.assert_allclose(gp.members[0].predict(xt), mean)      # the cheap estimate is the mean


def test_jacobians_of_mean_and_std_match_central_differences(gp):
    """Steps of 1e-3 relative: the differences' truncation error falls as h^2 down to there, below it the
    round-off of the posterior variance (s_f^2 - |L^-1 k|^2) takes over (measured 2026-12-21)."""
    xt = _box(8, 2)
    mean, std, dmean, dstd = gp.predict(xt, jacobian=True)
    for j in range(3):
        h = 1e-3 * xt[:, j]
        up, down = xt.copy(), xt.copy()
        up[:, j] += h
        down[:, j] -= h
        (mu, su), (md, sd) = gp.predict(up), gp.predict(down)
        np.testing.assert_allclose(dmean[:, j], (mu - md) / (2 * h), rtol=1e-5, atol=1e-9 * np.max(np.abs(dmean)))
        np.testing.assert_allclose(dstd[:, j], (su - sd) / (2 * h), rtol=1e-3, atol=1e-4 * np.max(np.abs(dstd)))


def test_complex_inputs_continue_with_the_jacobian_in_blocks(gp, monkeypatch):
    from marsflap.surrogate import gaussian_process
    xt = _box(7, 3)
    whole = gp.predict(xt)[0]
    monkeypatch.setattr(gaussian_process, "PREDICT_BLOCK", 3)              # 3 + 3 + 1 points
    mean, std, dmean, dstd = gp.predict(xt, jacobian=True)
    np.testing.assert_allclose(mean, whole, rtol=1e-9)                     # BLAS blocking round-off
    step = np.zeros_like(xt, dtype=complex)
    step[:, 1] = 1e-30j
    m_c, s_c = gp.predict(xt + step)
    np.testing.assert_allclose(np.imag(m_c) / 1e-30, dmean[:, 1], rtol=1e-12)
    np.testing.assert_allclose(np.imag(s_c) / 1e-30, dstd[:, 1], rtol=1e-12)


def test_files_round_trip_and_refuse_damage(gp, tmp_path):
    gp.save(tmp_path / "CL")
    again = load_surrogate(tmp_path / "CL")
    assert isinstance(again, GaussianProcessModel) and again.manifest["family"] == FAMILY
    xt = _box(5, 4)
    np.testing.assert_array_equal(again.predict(xt)[0], gp.predict(xt)[0])
    assert again.k_convention == "paper" and again.input_names == NAMES
    with np.load(tmp_path / "CL.npz") as z:
        arrays = {k: z[k] for k in z.files}
    arrays["alpha"] = arrays["alpha"] * 1.001
    np.savez(tmp_path / "CL.npz", **arrays)
    with pytest.raises(ModelFileError, match="weights_hash"):
        load_surrogate(tmp_path / "CL")
    (tmp_path / "CL.npz").unlink()
    with pytest.raises(ModelFileError, match="missing"):
        load_surrogate(tmp_path / "CL")


def test_load_surrogate_reads_a_network_ensemble_as_before(tmp_path):
    rng = np.random.default_rng(0)
    member = MLP([rng.normal(size=(3, 4)), rng.normal(size=(4, 1))], [np.zeros(4), np.zeros(1)], np.zeros(3),
                 np.ones(3), np.array([False, False, True]), 1.0, 0.1)
    Ensemble([member], NAMES, "CL", {"k_convention": "paper"}).save(tmp_path / "CL")
    assert type(load_surrogate(tmp_path / "CL")) is Ensemble


def test_log_output_needs_positive_targets():
    x = _box(5, 5)
    with pytest.raises(ValueError, match="positive targets"):
        GaussianProcessModel.fit(x, -_response(x), NAMES, "CL", (False, False, True), log_output=True)
