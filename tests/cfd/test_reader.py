"""Reader: means, moments, power and checks on a synthetic force history (no OpenFOAM needed)."""


import numpy as np
import pytest

from marsflap.cfd.case import write_case
from marsflap.cfd.settings import RunSettings
from marsflap.cfd.reader import ResultsError, read_force_history, summarise
from marsflap.cfd.case import read_case_meta

from test_case_writer import paper_like


def _write_history(case, t, F, M, start="0"):
    d = case / "postProcessing" / "forces" / start
    d.mkdir(parents=True, exist_ok=True)
    for name, V in (("force.dat", F), ("moment.dat", M)):
        rows = ["# Force", "# CofR : (0 0 0)", "#", "# Time (total_x total_y total_z) (p) (v)"]
        rows += [f"{ti:.12e}\t({a:.12e} {b:.12e} {c:.12e})\t(0 0 0)\t(0 0 0)"
                 for ti, (a, b, c) in zip(t, V)]
        (d / name).write_text("\n".join(rows) + "\n")


@pytest.fixture
def synthetic(tmp_path):
    d = paper_like()
    case = tmp_path / "case"
    write_case(d, case, RunSettings(level="tiny", n_periods=3))
    T = d.period
    t = np.linspace(0, 3 * T, 3 * 400 + 1)[1:]
    q = 0.5 * d.rho * d.U_ref ** 2 * d.S
    CL = 1.2 + 0.8 * np.cos(4 * np.pi * t / T)           # mean 1.2, twice per period
    CL[t < T] += 0.5                                      # start-up transient in period 1
    phi, dphi, alpha, dalpha = d.kinematics.angles(t)
    th = phi - d.kinematics.phi0()
    e_span = np.stack([np.zeros_like(t), np.cos(th), np.sin(th)], 1)
    M_flap = -0.002 * np.sign(dphi) * np.abs(dphi) / np.abs(dphi).max()
    M_pitch = -0.0003 * dalpha / np.abs(dalpha).max()
    M = np.zeros((len(t), 3))
    M[:, 0] = M_flap
    M += M_pitch[:, None] * e_span
    F = np.zeros((len(t), 3))
    F[:, 0] = CL * q
    F[:, 2] = 0.3 * np.sin(2 * np.pi * t / T)
    _write_history(case, t, F, M)
    return d, case, t, q, M_flap, M_pitch, dphi, dalpha


def test_means_power_and_lift_to_weight(synthetic):
    d, case, t, q, M_flap, M_pitch, dphi, dalpha = synthetic
    res = summarise(case, read_case_meta(case))
    assert res["CL_mean"] == pytest.approx(1.2, rel=1e-4)
    assert res["CL_per_period"][0] == pytest.approx(1.7, rel=1e-3)
    assert res["cycle_change_CL"] == pytest.approx(0.0, abs=1e-4)
    assert res["lift_to_weight"] == pytest.approx(2 * 1.2 * q / (d.mass * d.g), rel=1e-4)
    late = t > d.period
    pf = np.maximum(-M_flap * dphi, 0)[late].mean()
    pp = np.maximum(-M_pitch * dalpha, 0)[late].mean()
    qp = 0.5 * d.rho * d.U_ref ** 3 * d.S
    assert res["CP_aero_flap"] == pytest.approx(pf / qp, rel=2e-3)
    assert res["CP_aero_pitch"] == pytest.approx(pp / qp, rel=2e-3)
    assert res["CP_aero"] == pytest.approx(res["CP_aero_flap"] + res["CP_aero_pitch"])
    # the moments were built to oppose the motion: both powers are positive
    assert res["CP_aero_flap"] > 0 and res["CP_aero_pitch"] > 0
    # per-period and first-two-period power coefficients (issue 13, item 3): periodic moments give the
    # same value in every period, and the per-period means average to the periods-2-n mean
    for axis, p in (("flap", np.maximum(-M_flap * dphi, 0)), ("pitch", np.maximum(-M_pitch * dalpha, 0))):
        per = res[f"CP_aero_{axis}_per_period"]
        assert len(per) == 3
        assert np.mean(per[1:]) == pytest.approx(res[f"CP_aero_{axis}"], rel=1e-9)
        assert per[0] == pytest.approx(per[2], rel=1e-2)         # sampled sign(dphi) moments: 0.5 %
        assert res[f"CP_aero_{axis}_first_two_periods"] == pytest.approx(p[t < 2 * d.period].mean() / qp, rel=1e-2)


def test_half_written_history_is_refused(synthetic, tmp_path):
    d, case, t, *_ = synthetic
    fp = case / "postProcessing" / "forces" / "0" / "force.dat"
    lines = fp.read_text().splitlines()
    fp.write_text("\n".join(lines[: len(lines) // 2]) + "\n")
    with pytest.raises(ResultsError, match="did not finish"):
        summarise(case, read_case_meta(case))


def test_nan_history_is_refused(synthetic):
    d, case, *_ = synthetic
    fp = case / "postProcessing" / "forces" / "0" / "force.dat"
    text = fp.read_text().splitlines()
    text[10] = text[10].split("\t")[0] + "\t(nan 0 0)\t(0 0 0)\t(0 0 0)"
    fp.write_text("\n".join(text) + "\n")
    with pytest.raises(ResultsError, match="NaN"):
        summarise(case, read_case_meta(case))


def test_restarted_history_is_merged(tmp_path):
    t1 = np.array([0.1, 0.2, 0.3])
    t2 = np.array([0.25, 0.35])
    F = np.ones((3, 3))
    _write_history(tmp_path, t1, F, F)
    _write_history(tmp_path, t2, 2 * F[:2], 2 * F[:2], start="0.25")
    t, Fr, _ = read_force_history(tmp_path)
    assert np.allclose(t, [0.1, 0.2, 0.25, 0.35])
    assert np.allclose(Fr[:, 0], [1, 1, 2, 2])


def test_missing_output(tmp_path):
    with pytest.raises(ResultsError, match="no force output"):
        read_force_history(tmp_path)


def test_lift_history_plot(synthetic, tmp_path):
    from marsflap.cfd.plots import plot_lift_history

    _, case, *_ = synthetic
    out = plot_lift_history(case, tmp_path / "lift.png", cl_reference=1.0)
    assert out.stat().st_size > 10_000


def test_phase_binned_histories_of_known_signals():
    """Bin means of y = 1 + sin(2 pi t/T) + 0.5 t/T-free cos over 3 periods: exact bin averages, and the
    mean of the bins is the window mean (issue 13: >= 64 phase bins per record)."""
    import numpy as np

    from marsflap.cfd.reader import N_PHASE_BINS, phase_binned
    T = 0.02
    t = np.linspace(0.0, 4 * T, 40001)
    y = 1.0 + np.sin(2 * np.pi * t / T) + 0.5 * np.cos(4 * np.pi * t / T)
    out = phase_binned(t, {"CL": y}, T, T, 4 * T)
    assert out["n_bins"] == N_PHASE_BINS >= 64 and len(out["CL"]) == N_PHASE_BINS
    assert out["window_s"] == pytest.approx([T, 4 * T])
    edges = np.linspace(0, 1, N_PHASE_BINS + 1)
    exact = [1.0 + (np.cos(2 * np.pi * a) - np.cos(2 * np.pi * b)) / (2 * np.pi * (b - a))
             + 0.5 * (np.sin(4 * np.pi * b) - np.sin(4 * np.pi * a)) / (4 * np.pi * (b - a))
             for a, b in zip(edges[:-1], edges[1:])]
    assert np.allclose(out["CL"], exact, atol=1e-6)
    assert np.mean(out["CL"]) == pytest.approx(1.0, abs=1e-6)
    assert out["phase"][0] == pytest.approx(0.5 / N_PHASE_BINS)
    with pytest.raises(Exception, match="no whole period"):
        phase_binned(t, {"CL": y}, T, 0.0, 0.5 * T)
