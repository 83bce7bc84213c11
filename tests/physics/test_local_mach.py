"""Cycle-maximum local Mach number over the wing (physics/local_mach.py) against an independent
brute-force numpy computation over a span x chord x time grid (explicit positions, central
differences in time)."""

import numpy as np
import pytest

from marsflap.physics import local_mach as lm
from marsflap.physics import waveforms


def brute_force_mach(f, Phi, R, c_root, a, kappa=0.01, delta=2.0, A=np.pi / 4, nt=240, ny=61, nx=31):
    t = np.arange(nt) / (nt * f)
    eta = np.linspace(0.0, 1.0, ny)
    y = R * eta
    xs = (c_root * np.sqrt(1.0 - eta ** 2))[:, None] * np.linspace(0.0, 1.0, nx)[None, :]
    Y = np.broadcast_to(y[:, None], xs.shape)

    def positions(tt):
        phi = waveforms.flap_angle(tt, f, Phi, kappa)[0][:, None, None, None]
        al = waveforms.pitch_angle(tt, f, A, delta)[0][:, None, None, None]
        er = np.concatenate([np.cos(phi), np.sin(phi), 0 * phi], -1)
        et = np.concatenate([-np.sin(phi), np.cos(phi), 0 * phi], -1)
        d = np.sin(al) * et - np.cos(al) * np.array([0.0, 0.0, 1.0])
        return Y[None, ..., None] * er + xs[None, ..., None] * d

    h = 1e-6 / f
    v = (positions(t + h) - positions(t - h)) / (2 * h)
    speed = np.sqrt(np.sum(v ** 2, axis=-1))
    return speed.max() / a


CASES = [
    (26.2, 0.625, 0.238, 0.0757, 175.0, 0.01, 2.0, np.pi / 4),     # tip-dominated (10 g, AR 4, k 0.2)
    (80.7, 0.3, 0.077, 0.0246, 175.0, 0.01, 2.0, np.pi / 4),       # root trailing edge at reversal
    (40.0, 0.9, 0.1, 0.064, 175.0, 0.01, 2.0, np.pi / 4),          # AR 2-like, root trailing edge
    (12.0, 0.6, 0.3, 0.12, 240.0, 0.99, 1.0, 0.8),                 # near-triangle flap: coupled maximum
    (12.0, 0.5, 0.3, 0.12, 240.0, 0.4, 1.0, 0.6),                  # other waveforms
]


@pytest.mark.parametrize("case", CASES)
def test_local_mach_matches_brute_force_grid(case):
    res = lm.local_mach_max(*case)
    brute = brute_force_mach(*case)
    # the grid can only miss the maximum (it is a subset): below, and close
    assert brute <= res["mach"][0] * (1 + 1e-7)
    assert brute >= res["mach"][0] * (1 - 3e-3)
    assert res["mach"][0] >= res["mach_tip_flap"][0] * (1 - 1e-12)    # never below eq. 8's tip value


def test_brute_force_with_the_refined_time_reproduces_the_maximum_to_grid_accuracy():
    """At the refined time, a fine span x chord grid gives the same speed (the planform maximum)."""
    f, Phi, R, c_root, a, kappa, delta, A = CASES[3]
    res = lm.local_mach_max(*CASES[3])
    t = np.array([res["tau"][0] / f])
    _, dphi, _ = waveforms.flap_angle(t, f, Phi, kappa)
    al, dal, _ = waveforms.pitch_angle(t, f, A, delta)
    th = np.linspace(0.0, 0.5 * np.pi, 20001)
    sp = lm.pointwise_speed(R * np.cos(th), c_root * np.sin(th), dphi, al, dal)
    np.testing.assert_allclose(sp.max() / a, res["mach"][0], rtol=1e-8)
    assert 0.0 < res["tau"][0] % 0.25 < 0.25             # peaks between reversal and mid-stroke, off the grid


def test_local_mach_derivatives_are_exact():
    args = dict(f=np.array([26.2, 80.7, 40.0]), Phi=np.array([0.625, 0.3, 0.9]), R=np.array([0.238, 0.077, 0.1]),
                c_root=np.array([0.0757, 0.0246, 0.064]), a=np.array([175.0, 175.0, 175.0]))
    res = lm.local_mach_max(**args)
    for name in args:
        h = 1e-6 * args[name]
        up = lm.local_mach_max(**dict(args, **{name: args[name] + h}))["mach"]
        dn = lm.local_mach_max(**dict(args, **{name: args[name] - h}))["mach"]
        np.testing.assert_allclose(res["d_mach"][name], (up - dn) / (2 * h), rtol=1e-6, atol=1e-12)


def test_local_mach_bad_input_names_the_variable():
    with pytest.raises(ValueError, match=r"c_root = -1 m \(node 0\) is outside the allowed range \(0, inf\] m"):
        lm.local_mach_max(26.2, 0.6, 0.2, -1.0, 175.0)
    with pytest.raises(ValueError, match=r"a = nan|a must be finite"):
        lm.local_mach_max(26.2, 0.6, 0.2, 0.07, np.nan)


def test_numpy_samples_match_the_casadi_expression_and_the_sample_count_is_converged():
    P = lm._stack(f=12.0, Phi=0.6, R=0.3, c_root=0.12, a=240.0, kappa=0.99, delta=1.0, A=0.8)
    tau = np.linspace(0.0, 1.0, 37)
    V = lm.sampled_speed_squared(P, tau)[0]
    fun = lm.speed_function()
    np.testing.assert_allclose(V, [float(fun(t, P[:, 0])[0]) for t in tau], rtol=1e-12)
    np.testing.assert_allclose(lm.sampled_speed_squared(P, tau + 0.5)[0], V, rtol=1e-10)   # period T/2
    for case in CASES:
        np.testing.assert_allclose(lm.local_mach_max(*case)["mach"], lm.local_mach_max(*case, samples=4096)["mach"],
                                   rtol=1e-12)
    with pytest.raises(ValueError, match="samples = 7 must be an even number >= 16"):
        lm.local_mach_max(*CASES[0], samples=7)


def test_a_stationary_point_at_reversal_is_not_taken_for_the_maximum():
    """Near-triangular flap (kappa 0.99): lambda is stationary at t = 0 but peaks at t f = +-0.0021; the
    refinement (from the sampled parabola's vertex) finds the peak that a dense scan finds.  Before, this
    design returned the t = 0 value, 6.5e-6 low."""
    p = dict(f=21.750982157594912, Phi=0.8954959929553954, R=0.1944366092689977, c_root=0.17349994831731688,
             a=240.0, kappa=0.99, delta=2.0, A=np.pi / 4)
    res = lm.local_mach_max(**p)
    P = lm._stack(**p)
    tau = np.linspace(-0.01, 0.01, 200001)
    dense = np.sqrt(lm.sampled_speed_squared(P, tau).max()) / p["a"]
    np.testing.assert_allclose(res["mach"][0], dense, rtol=1e-11)
    assert 0.001 < min(res["tau"][0], 1.0 - res["tau"][0]) < 0.004


def test_one_shape_sampling_equals_the_per_design_waveforms():
    rng = np.random.default_rng(4)
    n = 50
    P = lm._stack(f=rng.uniform(10, 100, n), Phi=rng.uniform(0.3, 2.5, n), R=rng.uniform(0.02, 0.3, n),
                  c_root=rng.uniform(0.005, 0.3, n), a=240.0, kappa=0.4, delta=1.3, A=0.7)
    tau = np.arange(128) / 256
    np.testing.assert_allclose(lm.sampled_speed_squared_one_shape(P, tau), lm.sampled_speed_squared(P, tau),
                               rtol=1e-12)
