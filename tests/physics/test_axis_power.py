"""Eq. 15-18 on the summed axis power from phase-resolved aerodynamic moments (physics.axis_power)."""

import numpy as np
import pytest

from marsflap.physics import axis_power as ap
from marsflap.physics import moment_harmonics as mh
from marsflap.physics import inertial_power as ip
from marsflap.physics import quasi_steady as qs

KIN = dict(f=30.0, Phi=1.0, R=0.2, c_root=0.08, m_w=1e-3)
FLOW = dict(rho=0.017, U_ref=12.0, S=0.014, c=0.07)


def _coefficients(seed=0, h=8, scale=0.4):
    rng = np.random.default_rng(seed)
    return scale * rng.normal(size=mh.n_coefficients(h)), scale * rng.normal(size=mh.n_coefficients(h))


def test_bin_means_and_harmonics_are_inverse_and_recover_point_values():
    c, _ = _coefficients(h=12)
    np.testing.assert_allclose(mh.harmonics_from_bins(mh.bin_means_of(c, 64), 12), c, atol=1e-13)
    # bin averages of a smooth periodic signal, taken on a fine grid: the series returns POINT values
    fine = (np.arange(64 * 256) + 0.5) / (64 * 256)
    signal = np.exp(np.sin(2 * np.pi * fine)) + 0.3 * np.cos(6 * np.pi * fine)
    bins = signal.reshape(64, 256).mean(axis=1)
    series = mh.evaluate(mh.harmonics_from_bins(bins, 16), fine)
    assert np.max(np.abs(series - signal)) < 1e-7
    # without the sinc correction the same series is off by the bin averaging (~1e-3 here)
    naive = mh.harmonics_from_samples(bins, 16)
    assert np.max(np.abs(mh.evaluate(naive, fine - 0.5 / 64) - signal)) > 1e-4
    err_max, err_rms = mh.reconstruction_error(bins, 16)
    assert err_max < 1e-8 and err_rms <= err_max


def test_harmonic_order_is_checked():
    with pytest.raises(ValueError, match="n_harmonics = 32 must be below n_bins/2 = 32"):
        mh.harmonics_from_bins(np.zeros(64), 32)
    with pytest.raises(ValueError, match="phase must hold the uniform bin centres"):
        mh.harmonics_from_bins(np.zeros(8), 2, phase=np.arange(8) / 8)


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_axis_power_matches_an_independent_numpy_mean(inertia):
    cf, cp = _coefficients(1)
    v, _ = ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf, cm_pitch=cp, inertia=inertia, partials=False)
    h = ip.inertial_time_history(**KIN, samples_per_period=ip.SAMPLES_PER_PERIOD, n_periods=1, inertia=inertia)
    M_ref = 0.5 * FLOW["rho"] * FLOW["U_ref"] ** 2 * FLOW["S"] * FLOW["c"]
    Mf, Mp = M_ref * mh.evaluate(cf, h["tau"]), M_ref * mh.evaluate(cp, h["tau"])
    expect = {"P_flap": h["phi_dot"] * (h["M_flap"] - Mf), "P_pitch": h["alpha_dot"] * (h["M_pitch"] - Mp),
              "P_aero_flap": -h["phi_dot"] * Mf, "P_aero_pitch": -h["alpha_dot"] * Mp}
    for name, p in expect.items():
        np.testing.assert_allclose(v[name], np.mean(np.maximum(p, 0.0)), rtol=1e-12)


def test_axis_power_bounds_and_limits():
    cf, cp = _coefficients(2)
    v, _ = ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf, cm_pitch=cp, partials=False)
    inert = ip.mean_positive_inertial_power(**KIN)
    # Xi(a + b) <= Xi(a) + Xi(b): the positive part of the sum is below the four-term upper bound
    assert v["P_flap"][0] < inert[0][0] + v["P_aero_flap"][0]
    assert v["P_pitch"][0] < inert[1][0] + v["P_aero_pitch"][0]
    # no air: the inertial means of inertial_power (two periods there, one here: periodic)
    z = np.zeros_like(cf)
    v0, _ = ap.mean_axis_power(**KIN, **FLOW, cm_flap=z, cm_pitch=z, partials=False)
    np.testing.assert_allclose([v0["P_flap"][0], v0["P_pitch"][0]], [inert[0][0], inert[1][0]], rtol=1e-12)
    assert v0["P_aero_flap"][0] == 0.0 and v0["P_aero_pitch"][0] == 0.0


@pytest.mark.parametrize("k,Re", [(0.2, 844.0), (0.6, 484.0)])
def test_quasi_steady_series_keep_the_positive_part_means_of_the_model(k, Re):
    """The aerodynamic-only means of the quasi-steady moment series equal quasi_steady.evaluate's
    positive-part power coefficients (nondimensional wing: c = U_ref = rho = 1, S = R = AR)."""
    cf, cp, h = mh.quasi_steady_moment_harmonics(4.0, k, Re, n_harmonics=31)
    ev = qs.evaluate(4.0, k, Re)
    v, _ = ap.mean_axis_power(f=h["f"], Phi=h["Phi"], R=4.0, c_root=4.0 / np.pi, m_w=1e-9, rho=1.0,
                              U_ref=1.0, S=4.0, c=1.0, cm_flap=cf, cm_pitch=cp, partials=False)
    q = 0.5 * 4.0                                  # 0.5 rho U_ref^3 S
    np.testing.assert_allclose(v["P_aero_flap"][0] / q, ev["CP_aero_flap"], rtol=2e-3)
    np.testing.assert_allclose(v["P_aero_pitch"][0] / q, ev["CP_aero_pitch"], rtol=2e-3)


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_axis_power_partials_match_central_differences(inertia):
    cf, cp = _coefficients(3, h=4)
    args = {**KIN, **FLOW}
    v, d = ap.mean_axis_power(**args, cm_flap=cf, cm_pitch=cp, inertia=inertia)
    for name, x in args.items():
        step = 1e-6 * x
        hi, _ = ap.mean_axis_power(**{**args, name: x + step}, cm_flap=cf, cm_pitch=cp, inertia=inertia,
                                   partials=False)
        lo, _ = ap.mean_axis_power(**{**args, name: x - step}, cm_flap=cf, cm_pitch=cp, inertia=inertia,
                                   partials=False)
        for o in ap.OUTPUTS:
            fd = (hi[o][0] - lo[o][0]) / (2 * step)
            np.testing.assert_allclose(d[o][name][0], fd, rtol=2e-5, atol=1e-9 * abs(v[o][0]) / x,
                                       err_msg=f"d{o}/d{name}")
    for j in (0, 2, 5):
        for key, base in (("cm_flap", cf), ("cm_pitch", cp)):
            e = np.zeros_like(base)
            e[j] = 1e-6
            kw = {"cm_flap": cf, "cm_pitch": cp}
            hi, _ = ap.mean_axis_power(**args, **{**kw, key: base + e}, inertia=inertia, partials=False)
            lo, _ = ap.mean_axis_power(**args, **{**kw, key: base - e}, inertia=inertia, partials=False)
            for o in ap.OUTPUTS:
                fd = (hi[o][0] - lo[o][0]) / 2e-6
                np.testing.assert_allclose(d[o][key][0, j], fd, rtol=2e-5, atol=1e-9 * max(abs(v[o][0]), 1.0),
                                           err_msg=f"d{o}/d{key}[{j}]")


def test_bad_input_names_the_variable():
    cf, cp = _coefficients(4)
    with pytest.raises(ValueError, match="rho"):
        ap.mean_axis_power(**{**KIN, **FLOW, "rho": -1.0}, cm_flap=cf, cm_pitch=cp)
    with pytest.raises(ValueError, match="cm_flap .* and cm_pitch .* must have the same shape"):
        ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf, cm_pitch=cp[:5])
    with pytest.raises(ValueError, match="odd length"):
        ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf[:4], cm_pitch=cp[:4])
    bad = cf.copy()
    bad[1] = np.nan
    with pytest.raises(ValueError, match="cm_flap must be finite"):
        ap.mean_axis_power(**KIN, **FLOW, cm_flap=bad, cm_pitch=cp)


@pytest.mark.parametrize("inertia", ["paper", "rigid-body"])
def test_inertial_means_equal_inertial_power(inertia):
    """The inertial-only means of the axis-power call (one period) are those of
    inertial_power.mean_positive_inertial_power (two periods of a periodic motion)."""
    cf, cp = _coefficients(4)
    v, _ = ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf, cm_pitch=cp, inertia=inertia, partials=False)
    P_flap, P_pitch = ip.mean_positive_inertial_power(**KIN, inertia=inertia)
    np.testing.assert_allclose(v["P_inertial_flap"], P_flap, rtol=1e-10)
    np.testing.assert_allclose(v["P_inertial_pitch"], P_pitch, rtol=1e-10)
    assert v["P_inertial_flap"][0] > 0 and v["P_inertial_pitch"][0] > 0


def _design_inputs():
    """36 designs (mass 1 g-1 kg x AR 2-6 x k 0.2-0.6) as HoverVehicle's FlappingPower sees them with the
    default NS phase networks: the moment series a user's vehicle is evaluated with (provenance in the file)."""
    from pathlib import Path
    with np.load(Path(__file__).parent / "data" / "axis_power_designs.npz") as z:
        return {k: z[k] for k in z.files if k != "provenance"}


def _max_sample_error(inp, n, inertia, reference=20000):
    from marsflap.physics.power import flapping_power_eq18
    outs = [f"{o}_wing" for o in ap.OUTPUTS] + ["P_total"]

    def means(N):
        v, _ = flapping_power_eq18(**inp, samples_per_period=N, inertia=inertia, partials=False)
        return np.array([v[o] for o in outs])
    return float(np.max(np.abs(means(n) / means(reference) - 1.0)))


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_samples_per_period_keeps_every_mean_within_its_tolerance(inertia):
    """The sample count of the means (ip.SAMPLES_PER_PERIOD = 1000, module docstring of axis_power):
    against 20000 samples per period, every one of the six means and P_total is within
    ip.SAMPLE_TOLERANCE = 1e-4 relative on the 36 designs (recorded: 5.9e-5 paper, 8.9e-5 rigid-body);
    500 samples are not (2.4e-4, 3.9e-4)."""
    inp = _design_inputs()
    assert _max_sample_error(inp, ip.SAMPLES_PER_PERIOD, inertia) <= ip.SAMPLE_TOLERANCE
    assert _max_sample_error(inp, 500, inertia) > ip.SAMPLE_TOLERANCE


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_numpy_means_and_jacobian_equal_the_casadi_graph(inertia):
    """The vectorised numpy means (mean_axis_power) and their analytic partials equal the casadi graph
    of the same discrete means (mean_axis_power_function, exact AD) to round-off, designs grouped by
    several waveform shapes (kappa, delta, A) and split into chunks."""
    rng = np.random.default_rng(7)
    n, h = 9, 4
    nc = mh.n_coefficients(h)
    kin = dict(f=rng.uniform(10, 50, n), Phi=rng.uniform(0.3, 1.2, n), R=rng.uniform(0.05, 0.3, n),
               c_root=rng.uniform(0.02, 0.1, n), m_w=rng.uniform(1e-4, 1e-3, n),
               kappa=np.repeat([0.01, 0.3, 0.01], 3), delta=np.repeat([2.0, 1.5, 1.5], 3), A=np.full(n, 0.7))
    flow = dict(rho=np.full(n, 0.017), U_ref=rng.uniform(8, 14, n), S=np.full(n, 0.014), c=np.full(n, 0.07))
    cf, cp = 0.4 * rng.normal(size=(n, nc)), 0.4 * rng.normal(size=(n, nc))
    old = ap.CHUNK_ELEMENTS
    try:
        ap.CHUNK_ELEMENTS = 2 * ip.SAMPLES_PER_PERIOD           # chunks of two designs
        v, d = ap.mean_axis_power(**kin, **flow, cm_flap=cf, cm_pitch=cp, inertia=inertia)
    finally:
        ap.CHUNK_ELEMENTS = old
    fun = ap.mean_axis_power_function(h, ip.SAMPLES_PER_PERIOD, inertia)
    Mr = ap.moment_reference(flow["rho"], flow["U_ref"], flow["S"], flow["c"])
    P = ip._stack(*(kin[k] for k in ip.PARAMS))
    for i in range(n):
        res = [np.asarray(r) for r in fun(P[:, i], Mr[i], cf[i], cp[i])]
        for j, o in enumerate(ap.OUTPUTS):
            np.testing.assert_allclose(v[o][i], res[j].item(), rtol=1e-13, err_msg=o)
            J = res[len(ap.OUTPUTS) + j].ravel()
            mine = np.concatenate([[d[o][k][i] for k in ip.PARAMS], d[o]["cm_flap"][i], d[o]["cm_pitch"][i]])
            ref = np.concatenate([J[:len(ip.PARAMS)], J[len(ip.PARAMS) + 1:]])
            np.testing.assert_allclose(mine, ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)), err_msg=f"d{o}")
            # M_ref enters through rho (M_ref = 0.5 rho U_ref^2 S c)
            np.testing.assert_allclose(d[o]["rho"][i], J[len(ip.PARAMS)] * Mr[i] / flow["rho"][i],
                                       rtol=1e-12, atol=1e-14 * np.max(np.abs(ref)), err_msg=f"d{o}/drho")


def test_shape_partials_can_be_left_out():
    cf, cp = _coefficients(5, h=4)
    v, d = ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf, cm_pitch=cp, shape_partials=False)
    v2, d2 = ap.mean_axis_power(**KIN, **FLOW, cm_flap=cf, cm_pitch=cp)
    for o in ap.OUTPUTS:
        assert "kappa" not in d[o] and "kappa" in d2[o]
        for x, val in d[o].items():
            np.testing.assert_array_equal(val, d2[o][x])


def test_eq18_power_in_design_chunks_equals_one_pass(monkeypatch):
    """flapping_power_eq18 over more than EQ18_CHUNK_DESIGNS designs (here 36 in chunks of 5, a scalar
    kappa going whole to every chunk): the same values and partials as one pass to round-off (the
    matrix products block differently), complex step included."""
    from marsflap.physics import power
    inp = {**_design_inputs(), "kappa": 0.05}
    one, d_one = power.flapping_power_eq18(**inp, samples_per_period=200)
    monkeypatch.setattr(power, "EQ18_CHUNK_DESIGNS", 5)
    chunked, d_chunked = power.flapping_power_eq18(**inp, samples_per_period=200)
    assert set(chunked) == set(one) and set(d_chunked) == set(d_one)
    for o in one:
        np.testing.assert_allclose(chunked[o], one[o], rtol=1e-13)
        assert set(d_chunked[o]) == set(d_one[o])
        for x in d_one[o]:
            ref = np.broadcast_to(d_one[o][x], d_chunked[o][x].shape)     # round-off zeros: atol on the scale
            np.testing.assert_allclose(d_chunked[o][x], ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))
    h = 1e-30
    cs, _ = power.flapping_power_eq18(**{**inp, "f": inp["f"] + 1j * h}, samples_per_period=200, partials=False)
    np.testing.assert_allclose(np.imag(cs["P_total"]) / h, d_one["P_total"]["f"], rtol=1e-12)


@pytest.mark.parametrize("chunk", [None, 5])
def test_eq18_power_partials_into_preallocated_arrays(monkeypatch, chunk):
    """partials_out (one pass, and in chunks of 5 over 36 designs): the partials it names are written into
    the given arrays, returned as those very arrays, and equal the partials of a call without it; the
    others come back as before."""
    from marsflap.physics import power
    inp = _design_inputs()
    n, nc = inp["CM_flap_harmonics"].shape
    _, fresh = power.flapping_power_eq18(**inp, samples_per_period=200, shape_partials=False)
    if chunk:
        monkeypatch.setattr(power, "EQ18_CHUNK_DESIGNS", chunk)
    out = {"P_total": {"f": np.full(n, np.nan), "CM_flap_harmonics": np.full((n, nc), np.nan)},
           "P_pitch_wing": {"c_root": np.full(n, np.nan)}}
    _, d = power.flapping_power_eq18(**inp, samples_per_period=200, shape_partials=False, partials_out=out)
    assert set(d) == set(fresh)
    for o, dd in fresh.items():
        assert set(d[o]) == set(dd)
        for x, ref in dd.items():
            if x in out.get(o, {}):
                assert d[o][x] is out[o][x]
            ref = np.broadcast_to(ref, np.shape(d[o][x]))
            np.testing.assert_allclose(d[o][x], ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))
