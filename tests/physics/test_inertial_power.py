"""Kinematics and mean positive inertial power of physics.inertial_power (eq. 2-4, 15-17, 20)."""

import numpy as np
import pytest

from marsflap.physics import inertial_power as ip
from marsflap.physics import waveforms

PARAMS = dict(f=26.2, Phi=0.625, R=0.238, c_root=0.0757, m_w=1.35e-4)


@pytest.mark.parametrize("kappa,delta,A", [(0.01, 2.0, np.pi / 4), (0.7, 0.5, 0.3), (0.3, 5.0, 1.2)])
def test_casadi_waveforms_match_numpy_waveforms(kappa, delta, A):
    f, Phi = 7.3, 0.9
    t = np.linspace(0.0, 2.0 / f, 157)
    fun = ip.waveform_function().map(len(t))
    one = np.ones((1, len(t)))
    cas = [np.asarray(v).ravel() for v in fun(t[None, :], f * one, Phi * one, kappa * one, delta * one, A * one)]
    ref = list(waveforms.flap_angle(t, f, Phi, kappa)) + list(waveforms.pitch_angle(t, f, A, delta))
    for c, r in zip(cas, ref):
        np.testing.assert_allclose(c, r, rtol=1e-11, atol=1e-11 * np.max(np.abs(r)))


def test_eq20_harmonic_closed_form_within_a_fraction_of_a_percent():
    """kappa = 0.01 is nearly harmonic: <Xi(p_phi)> = m_w pi^2 f^3 R^2 Phi^2 per wing (eq. 20)."""
    f = np.array([80.7, 26.2, 5.3, 1.7])
    Phi = np.array([0.625, 0.625, 1.25, 0.3])
    R = np.array([0.077, 0.238, 0.59, 1.86])
    m_w = np.array([1.35e-5, 1.35e-4, 1.35e-3, 1.35e-2])
    P_flap, _ = ip.mean_positive_inertial_power(f, Phi, R, 0.1, m_w)
    exact = ip.harmonic_mean_flap_power(m_w, f, R, Phi)
    rel = np.abs(P_flap / exact - 1.0)
    assert np.all(rel < 1e-3), rel            # a fraction of a percent (in fact ~5e-5)
    # and with kappa -> 0 the agreement is limited by the sampling only
    P0, _ = ip.mean_positive_inertial_power(f, Phi, R, 0.1, m_w, kappa=1e-6)
    assert np.all(np.abs(P0 / exact - 1.0) < 2e-5)


def test_sample_count_is_justified_by_the_convergence_check():
    rows = {n: (ef, ep) for n, ef, ep in ip.sample_convergence(counts=(500, ip.SAMPLES_PER_PERIOD),
                                                               reference=2 ** 16)}
    assert max(rows[ip.SAMPLES_PER_PERIOD]) < ip.SAMPLE_TOLERANCE
    assert max(rows[500]) > ip.SAMPLE_TOLERANCE     # half the samples would not do
    assert ip.SAMPLES_PER_PERIOD % 4 == 0


def test_mean_matches_numpy_positive_part_mean():
    t = waveforms.time_grid(PARAMS["f"], 2, ip.SAMPLES_PER_PERIOD)
    _, dp, ddp = waveforms.flap_angle(t, PARAMS["f"], PARAMS["Phi"])
    _, da, dda = waveforms.pitch_angle(t, PARAMS["f"])
    I_phi = PARAMS["m_w"] * PARAMS["R"] ** 2 / 4
    I_alpha = PARAMS["m_w"] * PARAMS["c_root"] ** 2 / 4
    P_flap, P_pitch = ip.mean_positive_inertial_power(**PARAMS)
    np.testing.assert_allclose(P_flap, np.mean(np.maximum(dp * I_phi * ddp, 0)), rtol=1e-10)
    np.testing.assert_allclose(P_pitch, np.mean(np.maximum(da * I_alpha * dda, 0)), rtol=1e-10)


@pytest.mark.parametrize("kappa,delta,A", [(0.01, 2.0, np.pi / 4), (0.4, 1.0, 0.6)])
def test_jacobian_matches_central_differences(kappa, delta, A):
    base = dict(PARAMS, kappa=kappa, delta=delta, A=A)
    J_flap, J_pitch = ip.mean_positive_inertial_power_partials(**base)
    for name in ip.PARAMS:
        h = 1e-6 * base[name]
        hi = dict(base, **{name: base[name] + h})
        lo = dict(base, **{name: base[name] - h})
        Pf_hi, Pp_hi = ip.mean_positive_inertial_power(**hi)
        Pf_lo, Pp_lo = ip.mean_positive_inertial_power(**lo)
        for J, d, ref in ((J_flap, (Pf_hi - Pf_lo) / (2 * h), Pf_hi), (J_pitch, (Pp_hi - Pp_lo) / (2 * h), Pp_hi)):
            scale = abs(ref[0]) / base[name]
            assert abs(J[name][0] - d[0]) <= 1e-5 * scale + 1e-12, (name, J[name][0], d[0])


def test_vectorised_evaluation_equals_scalar_evaluation():
    f = np.array([10.0, 20.0, 40.0])
    P = ip.mean_positive_inertial_power(f, 0.5, 0.2, 0.06, 1e-4)
    for i, fi in enumerate(f):
        Pi = ip.mean_positive_inertial_power(fi, 0.5, 0.2, 0.06, 1e-4)
        assert P[0][i] == pytest.approx(Pi[0][0], rel=1e-14)
        assert P[1][i] == pytest.approx(Pi[1][0], rel=1e-14)
    # scaling of eq. 20: P_flap ~ f^3, P_pitch ~ f^3
    np.testing.assert_allclose(P[0][1:] / P[0][:-1], 8.0, rtol=1e-12)
    np.testing.assert_allclose(P[1][1:] / P[1][:-1], 8.0, rtol=1e-12)


def test_time_history_positive_part_and_moments():
    h = ip.inertial_time_history(**PARAMS, samples_per_period=100)
    assert len(h["t"]) == 200 and h["t"][-1] < 2.0 / PARAMS["f"]
    I_phi = PARAMS["m_w"] * PARAMS["R"] ** 2 / 4
    np.testing.assert_allclose(h["M_flap"], I_phi * h["phi_ddot"], rtol=1e-12)
    np.testing.assert_allclose(h["p_flap"], h["phi_dot"] * h["M_flap"], rtol=1e-12, atol=1e-18)
    assert np.all(h["P_flap"] >= 0) and np.min(h["p_flap"]) < 0
    np.testing.assert_allclose(h["phi"].max(), PARAMS["Phi"], rtol=1e-12)


@pytest.mark.parametrize("name,value,match", [
    ("f", 0.0, r"f = 0 Hz .*\(0, inf\]"),
    ("m_w", -1e-3, r"m_w = -0.001 kg"),
    ("kappa", 1.0, r"kappa = 1 .*\(0, 1\)"),
    ("A", 2.0, r"A = 2 rad"),
    ("R", np.nan, r"R must be finite"),
])
def test_bad_parameters_raise_clear_errors(name, value, match):
    with pytest.raises(ValueError, match=match):
        ip.mean_positive_inertial_power(**dict(PARAMS, **{name: value}))
