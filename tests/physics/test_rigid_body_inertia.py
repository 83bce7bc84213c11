"""inertia='rigid-body' (inertial_power) against an independent numpy computation: quadrature over
the quarter-elliptic planform, explicit rotation matrices, finite differences of the Lagrangian; and
eq. 20 with its sign corrected."""

import numpy as np
import pytest

from marsflap.physics import inertial_power as ip
from marsflap.physics import waveforms

DESIGN = dict(f=26.2, Phi=0.625, R=0.238, c_root=0.0757, m_w=1.35e-4)


def _planform_points(R, c_root, m_w, n=24):
    """Gauss-Legendre points and masses of the uniform quarter-elliptic lamina (x behind the LE, y span)."""
    g, w = np.polynomial.legendre.leggauss(n)
    u, wu = 0.5 * (g + 1.0), 0.5 * w                          # on [0, 1]
    eta = 0.5 * (1.0 - np.cos(np.pi * u))                     # cluster at the tip, where c -> 0
    deta = 0.5 * np.pi * np.sin(np.pi * u)
    y = R * eta
    c = c_root * np.sqrt(1.0 - eta ** 2)
    Y, X = y[:, None] * np.ones(n), c[:, None] * u[None, :]
    dA = (R * deta * wu)[:, None] * (c[:, None] * wu[None, :])
    S = np.pi * c_root * R / 4.0
    assert abs(dA.sum() / S - 1.0) < 1e-6                    # the quadrature integrates the area
    return Y.ravel(), X.ravel(), (m_w / S) * dA.ravel()


def _positions(q, Y, X):
    """Points of the wing at q = (phi, alpha): Rz(phi) [y, x sin alpha, -x cos alpha] (LE = span axis)."""
    phi, alpha = q[..., 0:1], q[..., 1:2]
    body = np.stack([Y + 0 * phi, X * np.sin(alpha), -X * np.cos(alpha)], axis=-1)
    cp, sp = np.cos(phi)[..., None], np.sin(phi)[..., None]
    return np.stack([cp[..., 0] * body[..., 0] - sp[..., 0] * body[..., 1],
                     sp[..., 0] * body[..., 0] + cp[..., 0] * body[..., 1], body[..., 2]], axis=-1)


def _kinetic_energy(q, qd, Y, X, m, h=1e-6):
    """T = 1/2 sum m |dr/dq qd|^2 with dr/dq by central differences of the positions."""
    v = 0.0
    for j in range(2):
        e = np.zeros(2)
        e[j] = h
        v = v + (_positions(q + e, Y, X) - _positions(q - e, Y, X)) / (2 * h) * qd[..., j:j + 1, None]
    return 0.5 * np.sum(m * np.sum(v ** 2, axis=-1), axis=-1)


def _generalised_forces(t, f, Phi, R, c_root, m_w, kappa, delta, A):
    Y, X, m = _planform_points(R, c_root, m_w)

    def state(tt):
        phi, dphi, _ = waveforms.flap_angle(tt, f, Phi, kappa)
        alpha, dalpha, _ = waveforms.pitch_angle(tt, f, A, delta)
        return np.stack([phi, dphi * 0 + alpha], -1), np.stack([dphi, dalpha], -1)

    def dT(q, qd, wrt_velocity, j, h):
        e = np.zeros(2)
        e[j] = h
        if wrt_velocity:
            return (_kinetic_energy(q, qd + e, Y, X, m) - _kinetic_energy(q, qd - e, Y, X, m)) / (2 * h)
        return (_kinetic_energy(q + e, qd, Y, X, m) - _kinetic_energy(q - e, qd, Y, X, m)) / (2 * h)

    ht = 1e-5 / f
    Q = []
    for j, hv in ((0, 1e-3 * 2 * np.pi * f * Phi), (1, 1e-3 * 2 * np.pi * f * A)):
        qp, qdp = state(t + ht)
        qm, qdm = state(t - ht)
        ddt = (dT(qp, qdp, True, j, hv) - dT(qm, qdm, True, j, hv)) / (2 * ht)  # d/dt dT/dqd
        q0, qd0 = state(t)
        Q.append(ddt - dT(q0, qd0, False, j, 1e-5))
    return Q[0], Q[1], state(t)[1]


@pytest.mark.parametrize("case", [dict(DESIGN, kappa=0.01, delta=2.0, A=np.pi / 4),
                                  dict(f=80.7, Phi=0.3, R=0.077, c_root=0.049, m_w=1.35e-5, kappa=0.3,
                                       delta=1.0, A=0.6)])
def test_rigid_body_moments_and_power_match_a_numpy_lagrangian(case):
    spp = 64
    h = ip.inertial_time_history(**case, samples_per_period=spp, n_periods=1, inertia="rigid-body")
    Q_phi, Q_alpha, qd = _generalised_forces(h["t"], **case)
    for cas, ref in ((h["M_flap"], Q_phi), (h["M_pitch"], Q_alpha)):
        np.testing.assert_allclose(cas, ref, rtol=0, atol=2e-5 * np.max(np.abs(ref)))
    np.testing.assert_allclose(h["p_flap"], qd[:, 0] * Q_phi, atol=2e-5 * np.max(np.abs(qd[:, 0] * Q_phi)))
    # the paper's model differs by a visible amount (the test can fail)
    hp = ip.inertial_time_history(**case, samples_per_period=spp, n_periods=1)
    assert np.max(np.abs(hp["M_flap"] - Q_phi)) > 0.05 * np.max(np.abs(Q_phi))


def test_rigid_body_powers_sum_to_the_rate_of_kinetic_energy():
    h = ip.inertial_time_history(**DESIGN, samples_per_period=2000, n_periods=1, inertia="rigid-body")
    I_yy, I_xx, I_xy = ip.rigid_body_inertia(DESIGN["m_w"], DESIGN["R"], DESIGN["c_root"])
    s, c = np.sin(h["alpha"]), np.cos(h["alpha"])
    T = 0.5 * ((I_yy + I_xx * s ** 2) * h["phi_dot"] ** 2 + 2 * I_xy * c * h["phi_dot"] * h["alpha_dot"]
               + I_xx * h["alpha_dot"] ** 2)
    dTdt = np.gradient(T, h["t"], edge_order=2)
    np.testing.assert_allclose((h["p_flap"] + h["p_pitch"])[2:-2], dTdt[2:-2], atol=1e-4 * np.max(np.abs(dTdt)))


def test_planform_integrals_of_the_rigid_body_inertia():
    R, c_root, m_w = 0.3, 0.11, 2e-4
    Y, X, m = _planform_points(R, c_root, m_w, n=40)
    I_yy, I_xx, I_xy = ip.rigid_body_inertia(m_w, R, c_root)
    np.testing.assert_allclose([np.sum(m * Y ** 2), np.sum(m * X ** 2), np.sum(m * X * Y)],
                               [I_yy, I_xx, I_xy], rtol=1e-6)
    np.testing.assert_allclose(np.sum(m * X) / m_w, 4 * c_root / (3 * np.pi), rtol=1e-6)   # x_cg


def test_rigid_body_mean_power_and_exact_partials():
    args = dict(f=np.array([26.2, 80.7]), Phi=np.array([0.625, 0.3]), R=np.array([0.238, 0.077]),
                c_root=np.array([0.0757, 0.0246]), m_w=np.array([1.35e-4, 1.35e-5]))
    P = ip.mean_positive_inertial_power(**args, inertia="rigid-body")
    P_paper = ip.mean_positive_inertial_power(**args)
    assert np.all(P[0] + P[1] > P_paper[0] + P_paper[1])
    J = ip.mean_positive_inertial_power_partials(**args, inertia="rigid-body")
    for name in ("f", "Phi", "R", "c_root", "m_w"):
        h = 1e-6 * args[name]
        up = ip.mean_positive_inertial_power(**dict(args, **{name: args[name] + h}), inertia="rigid-body")
        dn = ip.mean_positive_inertial_power(**dict(args, **{name: args[name] - h}), inertia="rigid-body")
        for axis in range(2):
            np.testing.assert_allclose(J[axis][name], (up[axis] - dn[axis]) / (2 * h), rtol=1e-5,
                                       atol=1e-9 * np.max(np.abs(P[axis])) / np.max(args[name]))


def test_unknown_inertia_model_is_named():
    with pytest.raises(ValueError, match=r"inertia = 'rigid' is unknown; allowed: 'paper', 'rigid-body'"):
        ip.mean_positive_inertial_power(**DESIGN, inertia="rigid")


def test_eq20_sign_corrected():
    """Eq. 20: phi = Phi sin 2 pi f t gives p = -m_w pi^3 f^3 R^2 Phi^2 sin 4 pi f t (the paper drops the
    minus).  Checked against phi_dot I_phi phi_ddot in numpy and against the casadi time history."""
    f, Phi, R, m_w = DESIGN["f"], DESIGN["Phi"], DESIGN["R"], DESIGN["m_w"]
    t = np.linspace(0.0, 1.0 / f, 101)
    w = 2 * np.pi * f
    direct = (w * Phi * np.cos(w * t)) * (m_w * R ** 2 / 4) * (-w ** 2 * Phi * np.sin(w * t))
    p = ip.harmonic_flap_power(t, m_w, f, R, Phi)
    np.testing.assert_allclose(p, direct, atol=1e-12 * np.max(np.abs(direct)))
    assert p[10] < 0 < p[30]                # decelerating toward the stroke end (t < T/4): negative
    # eq. 3 with kappa -> 0 is Phi cos(2 pi f t) = Phi sin(2 pi f (t + T/4))
    h = ip.inertial_time_history(**DESIGN, kappa=1e-6, samples_per_period=100, n_periods=1)
    np.testing.assert_allclose(h["p_flap"], ip.harmonic_flap_power(h["t"] + 0.25 / f, m_w, f, R, Phi),
                               atol=1e-6 * np.max(np.abs(h["p_flap"])))
    assert "-m_w pi^3 f^3 R^2 Phi^2 sin 4 pi f t" in ip.harmonic_mean_flap_power.__doc__


def test_rigid_body_mean_is_converged_at_the_default_sample_count():
    args = dict(f=[26.2, 40.0], Phi=[0.625, 1.25], R=[0.238, 0.1], c_root=[0.0757, 0.064], m_w=[1.35e-4, 1e-4])
    ref = ip.mean_positive_inertial_power(**args, inertia="rigid-body", samples_per_period=8192)
    P = ip.mean_positive_inertial_power(**args, inertia="rigid-body")
    for axis in range(2):
        assert np.all(np.abs(P[axis] / ref[axis] - 1.0) < ip.SAMPLE_TOLERANCE)


def test_pitch_handedness_keeps_the_leading_edge_leading():
    """The rigid-body model's chord direction d = sin(alpha) e_t - cos(alpha) e_z: with eq. 3-4 as printed
    the trailing edge is displaced against the flap motion (sin(alpha) phi_dot <= 0) all cycle long."""
    t = np.linspace(0.0, 2.0, 4001)
    _, dphi, _ = waveforms.flap_angle(t, 1.0, 0.6)
    alpha, _, _ = waveforms.pitch_angle(t, 1.0)
    assert np.all(np.sin(alpha) * dphi <= 1e-12)
    assert np.min(np.sin(alpha) * dphi) < -0.1
