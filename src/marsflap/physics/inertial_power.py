"""Kinematic time histories and cycle-mean positive inertial power, built symbolically in casadi.

Pohly et al. (2021):

* eq. 3, flap angle      phi(t)   = Phi arcsin(kappa cos 2 pi f t) / arcsin(kappa)
* eq. 4, pitch angle     alpha(t) = A tanh(delta sin 2 pi f t) / tanh(delta)
* eq. 15, inertial terms p_phi = phi_dot I_phi phi_ddot,  p_alpha = alpha_dot I_alpha alpha_ddot,
  with I_phi = m_w R^2 / 4 and I_alpha = m_w c_root^2 / 4 (uniform quarter-elliptic lamina, section 3.4)
* eq. 16-17, positive part per axis  P_i = Xi(p_i),  Xi(x) = x if x > 0 else 0
* eq. 2, cycle mean over the first two periods  <X> = 1/(2T) int_0^2T X dt

Inertia models (``inertia=``)
-----------------------------
``'paper'`` (the default) is eq. 15 with the paper's two moments of inertia, as above.

``'rigid-body'`` is the rigid-body Lagrangian of the same uniform quarter-elliptic lamina (mass m_w,
areal density sigma = m_w/S, S = pi c_root R/4), flapping by phi about the vertical axis e_z through
the root and pitching by alpha about its straight leading edge (the span axis e_r).  A point at span y
and chordwise distance x behind the LE is at r = y e_r + x d with d = sin(alpha) e_t - cos(alpha) e_z
(alpha from the vertical, e_t = e_z x e_r the direction of increasing phi; with eq. 3-4 as printed,
sin(alpha) phi_dot <= 0, so the leading edge leads in every half stroke, as it must; it is also the
orientation of the OpenFOAM case, whose mesh moves as x = Rx(phi) Ry(alpha) x0 with the TE at
x0 = (-c, y, 0), :mod:`marsflap.cfd.case`), and moves at

    |v|^2 = y^2 phi_dot^2 + 2 x y cos(alpha) phi_dot alpha_dot + x^2 (alpha_dot^2 + sin^2(alpha) phi_dot^2)

(derivation in :mod:`marsflap.physics.local_mach`).  The kinetic energy T = 1/2 int sigma |v|^2 dA is

    T = 1/2 [(I_yy + I_xx sin^2 alpha) phi_dot^2 + 2 I_xy cos(alpha) phi_dot alpha_dot + I_xx alpha_dot^2]

with the planform integrals (c(y) = c_root sqrt(1 - y^2/R^2); int_0^1 sqrt(1-e^2) e^2 de = pi/16,
int_0^1 (1-e^2)^(3/2) de = 3 pi/16, int_0^1 e (1-e^2) de = 1/4)

    I_yy = sigma int y^2 c dy        = m_w R^2 / 4            (the paper's I_phi)
    I_xx = sigma int c^3/3 dy        = m_w c_root^2 / 4       (the paper's I_alpha)
    I_xy = sigma int y c^2/2 dy      = m_w c_root R / (2 pi)  (flap-pitch product of inertia)

The chordwise offset of the mass centre from the pitch axis, x_cg = sigma int c^2/2 dy / m_w =
4 c_root / (3 pi), is what makes the product I_xy non-zero and the flap inertia depend on alpha
(I_yy + I_xx sin^2 alpha: pitching moves mass away from the flap axis).  Gravity is left out, as in the
paper (the inertial power is the power "in a vacuum", section 3.4).  Lagrange's equations give the
moments the drive must apply (no potential, dT/dphi = 0):

    Q_phi   = d/dt dT/dphi_dot - dT/dphi
            = (I_yy + I_xx sin^2 alpha) phi_ddot + 2 I_xx sin(alpha) cos(alpha) alpha_dot phi_dot
              + I_xy (cos(alpha) alpha_ddot - sin(alpha) alpha_dot^2)
    Q_alpha = d/dt dT/dalpha_dot - dT/dalpha
            = I_xx alpha_ddot + I_xy cos(alpha) phi_ddot - I_xx sin(alpha) cos(alpha) phi_dot^2

and the inertial powers p_phi = phi_dot Q_phi, p_alpha = alpha_dot Q_alpha (their sum is dT/dt), taken
positive per axis (eq. 16-17) and averaged (eq. 2) like the paper's.  The terms beyond the paper's are
the alpha-dependent flap inertia, the product of inertia (flap-pitch coupling of the moments) and
the centrifugal pitch moment.  ``tests/physics/test_inertial_power.py`` checks Q and the powers
against an independent numpy computation (quadrature over the planform, finite differences of the
Lagrangian).  With I_xy and I_xx sin^2 alpha positive on average, the rigid-body inertial power is
above the paper's (5-20 % on the 36 designs of Table 3; largest at low AR, where c_root/R is large).
With the rigid-body model the set of positive samples depends on the parameters (the terms compete),
so the discrete mean is continuous and piecewise smooth, with O(1/N) kinks where a sample's power
changes sign; casadi's Jacobian is the exact one of each smooth piece.  The sample count of the paper's
model holds for it too: against 32768 samples per period, 1000 samples are within 8e-6 (flap) and
8e-5 (pitch) relative for 10 g / AR 4 / k 0.2 and a large-amplitude case (measured 2026-12-15;
500 samples: 3.8e-4), so :data:`SAMPLES_PER_PERIOD` stays 1000.

The time derivatives phi_dot, phi_ddot, ... are taken by casadi's automatic differentiation of the
symbolic eq. 3-4 with respect to t (they match the hand-written derivatives of
:mod:`marsflap.physics.waveforms` to round-off; ``tests/physics/test_inertial_power.py`` checks it).

Cycle mean and its derivatives
------------------------------
The mean of eq. 2 is the average over ``2 N`` uniform samples t_j = j / (N f), j = 0 .. 2N-1 (end
point excluded: the trapezoidal rule of a periodic integrand).  The samples are fixed in normalised
time t f, so the discrete mean is an explicit function of the parameters
``(f, Phi, R, c_root, m_w, kappa, delta, A)`` and casadi gives its exact Jacobian.  ``Xi`` is applied
exactly on every sample (``if_else(p > 0, p, 0)``), whose derivative is the exact piecewise one.
Because the zeros of phi_dot, phi_ddot and alpha_dot sit at quarter periods, which are grid points
when N is a multiple of 4, and the zeros of alpha_ddot depend on delta only, the set of samples with
positive power does not change with f, Phi, R, c_root, m_w or A: the discrete mean is smooth in those
parameters (in kappa and delta it is smooth between the rare sample crossings).

Sample count (convergence check)
--------------------------------
Xi has a kink where p changes sign, so the trapezoidal rule converges as O(N^-2), not spectrally.
Relative error of the mean against N = 2^17 samples per period, paper waveforms (kappa = 0.01,
delta = 2, A = 45 deg), :func:`sample_convergence` (recorded 2026-12-13)::

    N per period   flap          pitch
        100        1.32e-03      5.95e-03
        200        3.29e-04      1.48e-03
        400        8.22e-05      3.70e-04
        500        5.26e-05      2.37e-04
        800        2.06e-05      9.26e-05
       1000        1.32e-05      5.92e-05
       2000        3.29e-06      1.48e-05

:data:`SAMPLES_PER_PERIOD` = 1000 is the smallest round count that keeps both axes within 1e-4
(0.01 %, the paper's own tolerance on the lift balance); 500 does not.  The test suite re-runs this
check.  One evaluation of the mean and its Jacobian for 36 designs takes a few milliseconds.
"""

from functools import lru_cache

import casadi as ca
import numpy as np

from . import waveforms
from .validation import check_range

#: parameter order of every casadi Function of this module
PARAMS = ("f", "Phi", "R", "c_root", "m_w", "kappa", "delta", "A")

#: samples per period of the cycle means, from the convergence check in the module docstring
SAMPLES_PER_PERIOD = 1000
#: eq. 2: means over the first two periods
N_PERIODS = 2
#: relative accuracy the sample count was chosen for
SAMPLE_TOLERANCE = 1e-4

#: allowed ranges (low, high, low_inclusive, high_inclusive, units) of the parameters
PARAM_RANGES = {
    "f": (0.0, None, False, True, "Hz"),
    "Phi": (0.0, np.pi, False, True, "rad"),
    "R": (0.0, None, False, True, "m"),
    "c_root": (0.0, None, False, True, "m"),
    "m_w": (0.0, None, False, True, "kg"),
    "kappa": (0.0, 1.0, False, False, ""),
    "delta": (0.0, None, False, True, ""),
    "A": (0.0, 0.5 * np.pi, False, True, "rad"),
}


#: inertia models of the inertial power (module docstring): the paper's, or the rigid-body Lagrangian
INERTIA_MODELS = ("paper", "rigid-body")


def check_inertia(inertia, error=ValueError):
    """Raise ``error`` naming the value and the allowed ones unless ``inertia`` is a known model."""
    if not (isinstance(inertia, str) and inertia in INERTIA_MODELS):
        raise error(f"inertia = {inertia!r} is unknown; allowed: "
                    + ", ".join(repr(m) for m in INERTIA_MODELS))


def rigid_body_inertia(m_w, R, c_root):
    """Second moments of the uniform quarter-elliptic lamina about its LE-root frame (module docstring):
    (I_yy, I_xx, I_xy) = (m_w R^2/4, m_w c_root^2/4, m_w c_root R/(2 pi)), kg m^2.  Works on numbers,
    numpy arrays and casadi expressions."""
    return m_w * R ** 2 / 4.0, m_w * c_root ** 2 / 4.0, m_w * c_root * R / (2.0 * np.pi)


def check_parameters(error=ValueError, **values):
    """Raise ``error`` naming the parameter, its value and the allowed range if one is out of range."""
    for name, value in values.items():
        lo, hi, lo_inc, hi_inc, units = PARAM_RANGES[name]
        check_range(name, value, lo, hi, lo_inc, hi_inc, error=error, units=units)


@lru_cache(maxsize=None)
def waveform_function():
    """casadi Function ``waveforms(t, f, Phi, kappa, delta, A) -> (phi, phi_dot, phi_ddot, alpha,
    alpha_dot, alpha_ddot)``: eq. 3-4 and their first two time derivatives by casadi AD (rad, rad/s,
    rad/s^2).  Scalar in t; use ``.map(n)`` for many samples."""
    t, f, Phi, kappa, delta, A = (ca.SX.sym(s) for s in ("t", "f", "Phi", "kappa", "delta", "A"))
    w = 2.0 * np.pi * f
    phi = Phi * ca.asin(kappa * ca.cos(w * t)) / ca.asin(kappa)          # eq. 3
    alpha = A * ca.tanh(delta * ca.sin(w * t)) / ca.tanh(delta)          # eq. 4
    dphi = ca.jacobian(phi, t)
    ddphi = ca.jacobian(dphi, t)
    dalpha = ca.jacobian(alpha, t)
    ddalpha = ca.jacobian(dalpha, t)
    return ca.Function("waveforms", [t, f, Phi, kappa, delta, A],
                       [phi, dphi, ddphi, alpha, dalpha, ddalpha],
                       ["t", "f", "Phi", "kappa", "delta", "A"],
                       ["phi", "phi_dot", "phi_ddot", "alpha", "alpha_dot", "alpha_ddot"])


def _positive(x):
    """Eq. 17: Xi(x) = x if x > 0 else 0 (exact; derivative 1 or 0)."""
    return ca.if_else(x > 0, x, 0.0)


def _inertial_power_expressions(p, tau, inertia="paper"):
    """Per-sample inertial powers (eq. 15) at normalised times ``tau`` for parameter vector ``p``:
    the first ten values of :func:`_inertial_moment_power_expressions` (the original return)."""
    return _inertial_moment_power_expressions(p, tau, inertia)[:10]


def _inertial_moment_power_expressions(p, tau, inertia="paper"):
    """Per-sample inertial powers (eq. 15) at normalised times ``tau`` for parameter vector ``p``.

    ``inertia='paper'``: I_phi phi_ddot and I_alpha alpha_ddot (section 3.4); ``'rigid-body'``: the
    generalised forces Q_phi, Q_alpha of the rigid-body Lagrangian (:func:`rigid_body_inertia`).
    Returns the angles and rates, the two effective inertias (the paper's I_phi, I_alpha either way),
    the inertial moments and the powers."""
    check_inertia(inertia)
    f, Phi, R, c_root, m_w, kappa, delta, A = (p[i] for i in range(len(PARAMS)))
    n = len(tau)
    wf = waveform_function().map(n)
    t = ca.DM(tau).T / f                                   # 1 x n, sample times in s
    ones = ca.DM.ones(1, n)
    phi, dphi, ddphi, alpha, dalpha, ddalpha = wf(t, f * ones, Phi * ones, kappa * ones,
                                                  delta * ones, A * ones)
    I_phi = m_w * R ** 2 / 4.0                             # section 3.4
    I_alpha = m_w * c_root ** 2 / 4.0
    if inertia == "paper":
        M_phi = I_phi * ddphi
        M_alpha = I_alpha * ddalpha
    else:
        I_yy, I_xx, I_xy = rigid_body_inertia(m_w, R, c_root)
        s, c = ca.sin(alpha), ca.cos(alpha)
        M_phi = ((I_yy + I_xx * s ** 2) * ddphi + 2.0 * I_xx * s * c * dalpha * dphi
                 + I_xy * (c * ddalpha - s * dalpha ** 2))
        M_alpha = I_xx * ddalpha + I_xy * c * ddphi - I_xx * s * c * dphi ** 2
    p_phi = dphi * M_phi                                   # eq. 15, inertial terms
    p_alpha = dalpha * M_alpha
    return phi, dphi, ddphi, alpha, dalpha, ddalpha, I_phi, I_alpha, p_phi, p_alpha, M_phi, M_alpha


def _tau(samples_per_period, n_periods):
    return np.arange(int(samples_per_period) * int(n_periods)) / float(samples_per_period)


@lru_cache(maxsize=None)
def mean_inertial_power_function(samples_per_period=SAMPLES_PER_PERIOD, n_periods=N_PERIODS,
                                 inertia="paper"):
    """casadi Function ``mean_inertial_power(p) -> (P_flap, P_pitch)``, p = :data:`PARAMS` (8 x 1).

    Cycle means (eq. 2) of the positive parts (eq. 16-17) of the inertial flap and pitch power of ONE
    wing (eq. 15), in W, under the ``inertia`` model (:data:`INERTIA_MODELS`).  Built in SX with all
    samples expanded, so evaluation is fast."""
    p = ca.SX.sym("p", len(PARAMS))
    tau = _tau(samples_per_period, n_periods)
    p_phi, p_alpha = _inertial_moment_power_expressions(p, tau, inertia)[8:10]
    P_flap = ca.sum2(_positive(p_phi)) / len(tau)
    P_pitch = ca.sum2(_positive(p_alpha)) / len(tau)
    return ca.Function("mean_inertial_power", [p], [P_flap, P_pitch], ["p"], ["P_flap", "P_pitch"])


@lru_cache(maxsize=None)
def mean_inertial_power_value_jacobian_function(samples_per_period=SAMPLES_PER_PERIOD, n_periods=N_PERIODS,
                                                inertia="paper"):
    """casadi Function ``mean_inertial_power_value_jac(p) -> (P_flap, P_pitch, dP_flap/dp, dP_pitch/dp)``:
    the values of :func:`mean_inertial_power_function` and their exact Jacobian (casadi AD) from one
    evaluation."""
    fun = mean_inertial_power_function(samples_per_period, n_periods, inertia)
    p = ca.SX.sym("p", len(PARAMS))
    P_flap, P_pitch = fun(p)
    return ca.Function("mean_inertial_power_value_jac", [p],
                       [P_flap, P_pitch, ca.jacobian(P_flap, p), ca.jacobian(P_pitch, p)],
                       ["p"], ["P_flap", "P_pitch", "dP_flap_dp", "dP_pitch_dp"])


#: parameters each cycle-mean inertial power depends on, per inertia model (the others have exact zero
#: partials: with the paper's inertias each axis sees only its own kinematics)
INERTIAL_DEPENDENCIES = {
    "paper": {"P_flap": ("f", "Phi", "R", "m_w", "kappa"), "P_pitch": ("f", "c_root", "m_w", "delta", "A")},
    "rigid-body": {"P_flap": PARAMS, "P_pitch": PARAMS},
}


@lru_cache(maxsize=None)
def time_history_function(samples_per_period=200, n_periods=N_PERIODS, inertia="paper"):
    """casadi Function ``inertial_time_history(p) -> (tau, phi, phi_dot, phi_ddot, alpha, alpha_dot,
    alpha_ddot, M_flap, M_pitch, p_flap, p_pitch)`` over ``n_periods`` (rows of length
    samples_per_period * n_periods; tau = t f).  M are the inertial moments (N m): I phi_ddot,
    I alpha_ddot with ``inertia='paper'``, the generalised forces Q_phi, Q_alpha with ``'rigid-body'``;
    p the inertial powers of eq. 15 (W), one wing, before the positive part."""
    p = ca.SX.sym("p", len(PARAMS))
    tau = _tau(samples_per_period, n_periods)
    phi, dphi, ddphi, alpha, dalpha, ddalpha, _, _, p_phi, p_alpha, M_phi, M_alpha = \
        _inertial_moment_power_expressions(p, tau, inertia)
    outs = [ca.DM(tau).T, phi, dphi, ddphi, alpha, dalpha, ddalpha, M_phi, M_alpha,
            p_phi, p_alpha]
    names = ["tau", "phi", "phi_dot", "phi_ddot", "alpha", "alpha_dot", "alpha_ddot",
             "M_flap", "M_pitch", "p_flap", "p_pitch"]
    return ca.Function("inertial_time_history", [p], outs, ["p"], names)


def _stack(f, Phi, R, c_root, m_w, kappa, delta, A):
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (f, Phi, R, c_root, m_w,
                                                                        kappa, delta, A)))
    return np.vstack([np.atleast_1d(a).ravel() for a in arrays])            # 8 x n


def mean_positive_inertial_power(f, Phi, R, c_root, m_w, kappa=waveforms.KAPPA_DEFAULT,
                                 delta=waveforms.DELTA_DEFAULT, A=waveforms.PITCH_AMPLITUDE_DEFAULT,
                                 samples_per_period=SAMPLES_PER_PERIOD, error=ValueError, inertia="paper"):
    """Eq. 2, 15-17: cycle-mean positive inertial flap and pitch power of one wing (W), vectorised,
    under the ``inertia`` model ('paper', the default, or 'rigid-body', :data:`INERTIA_MODELS`).

    Returns ``(P_flap, P_pitch)`` as arrays of the broadcast shape (flattened to 1-D)."""
    check_inertia(inertia, error)
    check_parameters(error, f=f, Phi=Phi, R=R, c_root=c_root, m_w=m_w, kappa=kappa, delta=delta, A=A)
    P = _stack(f, Phi, R, c_root, m_w, kappa, delta, A)
    fun = mean_inertial_power_function(int(samples_per_period), N_PERIODS, inertia).map(P.shape[1])
    P_flap, P_pitch = fun(P)
    return np.asarray(P_flap).ravel(), np.asarray(P_pitch).ravel()


def mean_positive_inertial_power_with_partials(f, Phi, R, c_root, m_w, kappa=waveforms.KAPPA_DEFAULT,
                                                delta=waveforms.DELTA_DEFAULT, A=waveforms.PITCH_AMPLITUDE_DEFAULT,
                                                samples_per_period=SAMPLES_PER_PERIOD, error=ValueError,
                                                inertia="paper", partials=True):
    """Eq. 2, 15-17 with derivatives: ``(values, partials)`` with values P_flap, P_pitch of
    :func:`mean_positive_inertial_power` (W, one wing, arrays (n,)) and partials[output][parameter]
    (casadi AD, exact) over the parameters in :data:`INERTIAL_DEPENDENCIES` of the ``inertia`` model.

    ``partials=False`` skips the Jacobian (partials is then None) unless an input is complex: casadi is
    real-valued, so complex inputs (complex step) are continued to first order with the exact Jacobian,
    P(x + i h) = P(x) + i h P'(x) + O(h^2), and take part in complex-step checks of the callers."""
    args = dict(zip(PARAMS, (f, Phi, R, c_root, m_w, kappa, delta, A)))
    real = {k: np.real(v) for k, v in args.items()}
    complex_run = any(np.iscomplexobj(v) and np.any(np.imag(v) != 0) for v in args.values())
    if not (partials or complex_run):
        P_flap, P_pitch = mean_positive_inertial_power(**real, samples_per_period=samples_per_period,
                                                       error=error, inertia=inertia)
        return {"P_flap": P_flap, "P_pitch": P_pitch}, None
    check_inertia(inertia, error)
    check_parameters(error, **real)
    P = _stack(*(real[k] for k in PARAMS))
    n = P.shape[1]
    fun = mean_inertial_power_value_jacobian_function(int(samples_per_period), N_PERIODS, inertia).map(n)
    P_flap, P_pitch, J_flap, J_pitch = (np.asarray(x) for x in fun(P))
    values = {"P_flap": P_flap.ravel(), "P_pitch": P_pitch.ravel()}
    J = {"P_flap": J_flap.reshape(n, len(PARAMS)), "P_pitch": J_pitch.reshape(n, len(PARAMS))}
    d = {out: {k: J[out][:, PARAMS.index(k)] for k in deps}
         for out, deps in INERTIAL_DEPENDENCIES[inertia].items()}
    if complex_run:
        values = {out: v + 1j * sum(d[out][k] * np.imag(args[k]) for k in d[out]) for out, v in values.items()}
    return values, (d if partials else None)


def mean_positive_inertial_power_partials(f, Phi, R, c_root, m_w, kappa=waveforms.KAPPA_DEFAULT,
                                          delta=waveforms.DELTA_DEFAULT,
                                          A=waveforms.PITCH_AMPLITUDE_DEFAULT,
                                          samples_per_period=SAMPLES_PER_PERIOD, error=ValueError,
                                          inertia="paper"):
    """Exact partials (casadi AD) of :func:`mean_positive_inertial_power`.

    Returns ``(dP_flap, dP_pitch)``, each a dict {parameter name: array (n,)} over :data:`PARAMS`."""
    check_inertia(inertia, error)
    check_parameters(error, f=f, Phi=Phi, R=R, c_root=c_root, m_w=m_w, kappa=kappa, delta=delta, A=A)
    P = _stack(f, Phi, R, c_root, m_w, kappa, delta, A)
    fun = mean_inertial_power_value_jacobian_function(int(samples_per_period), N_PERIODS, inertia).map(P.shape[1])
    J_flap, J_pitch = (np.asarray(J) for J in fun(P)[2:])                    # 1 x (8 n)
    n = P.shape[1]
    J_flap = J_flap.reshape(n, len(PARAMS))
    J_pitch = J_pitch.reshape(n, len(PARAMS))
    return ({k: J_flap[:, i] for i, k in enumerate(PARAMS)},
            {k: J_pitch[:, i] for i, k in enumerate(PARAMS)})


def inertial_time_history(f, Phi, R, c_root, m_w, kappa=waveforms.KAPPA_DEFAULT,
                          delta=waveforms.DELTA_DEFAULT, A=waveforms.PITCH_AMPLITUDE_DEFAULT,
                          samples_per_period=200, n_periods=N_PERIODS, inertia="paper"):
    """Time histories over the first ``n_periods`` of one wing (scalars in, dict of 1-D arrays out):
    t (s), tau = t/T, angles and rates (eq. 3-4), inertial moments (N m) and powers (W, eq. 15), and
    their positive parts (eq. 16-17), under the ``inertia`` model."""
    check_inertia(inertia)
    check_parameters(ValueError, f=f, Phi=Phi, R=R, c_root=c_root, m_w=m_w, kappa=kappa, delta=delta, A=A)
    fun = time_history_function(int(samples_per_period), int(n_periods), inertia)
    res = fun(p=_stack(f, Phi, R, c_root, m_w, kappa, delta, A)[:, 0])
    out = {k: np.asarray(v).ravel() for k, v in res.items()}
    out["t"] = out["tau"] / float(f)
    out["P_flap"] = np.maximum(out["p_flap"], 0.0)
    out["P_pitch"] = np.maximum(out["p_pitch"], 0.0)
    return out


def harmonic_flap_power(t, m_w, f, R, Phi):
    """Eq. 20 with its sign corrected: the inertial flap power of one wing (W) at time t (s) for purely
    harmonic flapping phi = Phi sin 2 pi f t and I_phi = m_w R^2/4 (section 3.4).

    With omega = 2 pi f, phi_dot = omega Phi cos(omega t) and phi_ddot = -omega^2 Phi sin(omega t), so

        p_phi = phi_dot I_phi phi_ddot = -I_phi omega^3 Phi^2 sin(omega t) cos(omega t)
              = -(m_w R^2/4) (8 pi^3 f^3) Phi^2 sin(4 pi f t)/2 = -m_w pi^3 f^3 R^2 Phi^2 sin(4 pi f t).

    The paper prints eq. 20 without the minus sign (m_w pi^3 f^3 R^2 Phi^2 sin 4 pi f t).  That cannot be
    right: for 0 < t < T/4 the wing goes from mid-stroke (t = 0, phi = 0, fastest) to the stroke end
    (phi = Phi, at rest), so phi_dot > 0 and phi_ddot < 0; its kinetic energy I_phi phi_dot^2/2 falls,
    and the power p = d/dt (I_phi phi_dot^2/2) is negative there, while the printed form is positive.
    The cycle mean of the positive part, :func:`harmonic_mean_flap_power`, is the same for either
    sign, which is why the error does not show in the paper's results."""
    return -m_w * np.pi ** 3 * f ** 3 * R ** 2 * Phi ** 2 * np.sin(4.0 * np.pi * f * t)


def harmonic_mean_flap_power(m_w, f, R, Phi):
    """Eq. 20 closed form: for phi = Phi sin 2 pi f t, p_phi = -m_w pi^3 f^3 R^2 Phi^2 sin 4 pi f t (the
    paper prints it without the minus sign; see :func:`harmonic_flap_power`), whose positive part
    averages (1/pi of the amplitude) to m_w pi^2 f^3 R^2 Phi^2 (W, one wing)."""
    return m_w * np.pi ** 2 * f ** 3 * R ** 2 * Phi ** 2


def sample_convergence(counts=(100, 200, 400, 500, 800, 1000, 2000), reference=2 ** 17,
                       kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                       A=waveforms.PITCH_AMPLITUDE_DEFAULT):
    """The convergence check behind :data:`SAMPLES_PER_PERIOD`.

    Relative error of the sampled mean positive inertial flap and pitch power (unit f, Phi, R, c_root,
    m_w: the error does not depend on them, they scale the integrand) against a ``reference``-sample
    mean computed with the numpy waveforms.  Returns a list of (N, err_flap, err_pitch)."""
    def numpy_mean(n):
        t = waveforms.time_grid(1.0, N_PERIODS, n)
        _, dp, ddp = waveforms.flap_angle(t, 1.0, 1.0, kappa)
        _, da, dda = waveforms.pitch_angle(t, 1.0, A, delta)
        return (np.mean(np.maximum(0.25 * dp * ddp, 0.0)), np.mean(np.maximum(0.25 * da * dda, 0.0)))

    ref_flap, ref_pitch = numpy_mean(reference)
    rows = []
    for n in counts:
        P_flap, P_pitch = mean_positive_inertial_power(1.0, 1.0, 1.0, 1.0, 1.0, kappa, delta, A,
                                                       samples_per_period=n)
        rows.append((int(n), abs(P_flap[0] / ref_flap - 1.0), abs(P_pitch[0] / ref_pitch - 1.0)))
    return rows
