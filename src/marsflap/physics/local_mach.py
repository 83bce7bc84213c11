"""Cycle-maximum local Mach number over the flapping and pitching wing (beyond Pohly et al. 2021,
whose eq. 8 bounds only the flap speed of the wing tip, U_tip = 2 pi f Phi R = M_max a).

Geometry and speed of a wing point
----------------------------------
The wing is the quarter ellipse of section 2.2 with a straight leading edge, which is the pitch
axis: a point is at span y (0 <= y <= R, along the LE from the root) and at chordwise distance x
behind the LE (0 <= x <= c(y) = c_root sqrt(1 - (y/R)^2)).  The LE rotates about the vertical axis
e_z through the root by the flap angle phi (eq. 3); the chord rotates about the LE by the pitch angle
alpha (eq. 4), which marsflap measures from the vertical (``waveforms``).  With the rotating unit
vectors e_r (along the LE) and e_t = e_z x e_r (direction of increasing phi), the point is at

    r = y e_r + x d,    d = sin(alpha) e_t - cos(alpha) e_z      (LE -> TE direction of the chord),

and with d e_r/dt = phi_dot e_t, d e_t/dt = -phi_dot e_r its velocity is

    v = (y phi_dot + x alpha_dot cos alpha) e_t + x alpha_dot sin(alpha) e_z - x phi_dot sin(alpha) e_r,

    |v|^2 = y^2 phi_dot^2 + 2 x y phi_dot alpha_dot cos(alpha) + x^2 (alpha_dot^2 + phi_dot^2 sin^2 alpha).

The last term is the flap speed of a point that pitching has moved a distance x sin(alpha) off the LE,
so the flap part is the rotation about e_z at the true distance sqrt(y^2 + x^2 sin^2 alpha) from the
axis; the middle term couples the two rotations.  (The handedness of alpha does not matter here:
flipping it flips the sign of the coupling term, which is the same as t -> -t, and phi is even, alpha
odd in t, so the cycle maximum is unchanged.  The sign of the vertical component of d does not enter.)

Maximum over the planform
-------------------------
At fixed t, |v|^2 is a positive semi-definite quadratic form in (y, x) (its determinant is
phi_dot^2 sin^2(alpha) (alpha_dot^2 + phi_dot^2) >= 0), so it is convex and its maximum over the
convex planform lies at an extreme point: the root LE corner (speed 0) or on the elliptic trailing
edge y = R cos(theta), x = c_root sin(theta), 0 <= theta <= pi/2 (whose ends are the tip y = R and the
root TE x = c_root).  There |v|^2 = a cos^2 theta + 2 b sin theta cos theta + d sin^2 theta with

    a = R^2 phi_dot^2,  b = R c_root phi_dot alpha_dot cos(alpha),  d = c_root^2 (alpha_dot^2 + phi_dot^2 sin^2 alpha),

whose maximum over all theta is the largest eigenvalue (a + d)/2 + sqrt(((a - d)/2)^2 + b^2), reached at
2 theta = atan2(b, (a - d)/2), inside [0, pi/2] when b >= 0.  When b < 0 the maximum over the arc is the
end value max(a, d), smaller; but b(-t) = -b(t) with a and d even in t (phi even, alpha odd for eq. 3-4),
so the eigenvalue at t is reached on the wing at -t.  Hence the cycle maximum over the whole wing is

    |v|max^2 = max over t of lambda_max(t),       local Mach max = |v|max / a_sound.

Maximum over the cycle: the analytic maximum, not a smooth max
--------------------------------------------------------------
lambda_max(t) has period T/2; it is sampled (numpy) at :data:`SAMPLES` points per period over half a
period; every sampled local maximum within :data:`CANDIDATE_MARGIN` of the best sample is refined
by safeguarded Newton steps on d lambda/dt = 0 (casadi derivatives in t), and the largest refined value
is taken.  The result is the maximum to round-off (``tests/physics/test_local_mach.py`` compares it
with a brute-force span x chord x time grid in numpy).  Its derivatives with respect to the
parameters are exact by the envelope theorem: at an interior maximum d lambda/dt = 0, so
d(max)/dp = d lambda/dp at t*.  The maximum is not differentiable where two different local maxima
(e.g. the tip at mid-stroke and the trailing edge near stroke reversal) exchange the lead; a smooth
max (log-sum-exp over samples) would hide that kink but bias the value by ~ln(N)/beta, which is why
the exact maximum was chosen.  The sqrt of lambda is smooth wherever the wing moves (|v|max > 0).

Where the maximum sits: for the paper's waveforms (kappa = 0.01, delta = 2) it is either the tip at
mid-stroke (alpha_dot = 0, the eq. 8 value) or the root trailing edge at stroke reversal (phi_dot = 0,
speed c_root max|alpha_dot|), whichever is faster; the coupling term moves the maximum between
reversal and mid-stroke only for other waveforms (e.g. a near-triangular flap, kappa = 0.99, which the
tests use).

Order of magnitude: the root trailing edge moves at c_root alpha_dot_max = c_root A 2 pi f delta/tanh(delta),
which is 2.07 k_actual U_tip for the paper's waveforms; with the paper's eq. 13 (k_actual = 2 k) that is
about 4 k U_tip, so a design sized at M_tip = 0.1 reaches a local Mach number of ~0.25 at k = 0.6.
"""

from functools import lru_cache

import casadi as ca
import numpy as np

from . import waveforms
from .validation import check_range

#: default limit on the cycle-maximum local Mach number above which a design is flagged.  0.3 is the
#: usual bound of incompressible flow: the isentropic density change (1 + 0.2 M^2)^2.5 - 1 is 4.6 % at
#: M = 0.3 (0.5 % at 0.1).  The NS model and the surrogates are incompressible (eq. 5), so above it their
#: forces and moments lose their basis.  The paper's 0.1 (eq. 8) is the design value of the tip's flap
#: Mach number, which every sized wing reaches exactly; as a limit on the whole wing it would flag
#: every design, so it cannot separate good designs from bad ones.
LOCAL_MACH_LIMIT_DEFAULT = 0.3


def check_local_mach_limit(limit, error=ValueError):
    """Raise ``error`` naming the value unless the limit is a finite number in (0, 1)."""
    try:
        value = float(limit)
    except (TypeError, ValueError):
        raise error(f"local_mach_limit = {limit!r} must be a number in (0, 1)") from None
    if not (np.isfinite(value) and 0.0 < value < 1.0):
        raise error(f"local_mach_limit = {value:g} must be a finite number in (0, 1) (default "
                    f"{LOCAL_MACH_LIMIT_DEFAULT:g}, the incompressibility bound)")
    return value


#: parameter order of the casadi Functions of this module
PARAMS = ("f", "Phi", "R", "c_root", "a", "kappa", "delta", "A")
#: samples of one period before the Newton refinement of each sampled local maximum
SAMPLES = 256
#: Newton iterations of the refinement (quadratic convergence from within one sample spacing, 1/256 of
#: a period: ~1e-5, 1e-10, then round-off; the bracket guards each step)
NEWTON_ITERATIONS = 4
#: sampled local maxima within this fraction of the best sample are refined (the sampling error of a
#: peak is far below it: ~ (pi/SAMPLES)^2 V''/V, < 1e-3 for the paper's waveforms)
CANDIDATE_MARGIN = 0.05

#: allowed ranges (low, high, low_inclusive, high_inclusive, units)
PARAM_RANGES = {
    "f": (0.0, None, False, True, "Hz"),
    "Phi": (0.0, np.pi, False, True, "rad"),
    "R": (0.0, None, False, True, "m"),
    "c_root": (0.0, None, False, True, "m"),
    "a": (0.0, None, False, True, "m/s"),
    "kappa": (0.0, 1.0, False, False, ""),
    "delta": (0.0, None, False, True, ""),
    "A": (0.0, 0.5 * np.pi, True, True, "rad"),
}


def check_parameters(error=ValueError, **values):
    """Raise ``error`` naming the parameter, its value and the allowed range if one is out of range."""
    for name, value in values.items():
        lo, hi, lo_inc, hi_inc, units = PARAM_RANGES[name]
        check_range(name, value, lo, hi, lo_inc, hi_inc, error=error, units=units)


def _kinematics(tau, p):
    """phi_dot, alpha, alpha_dot (eq. 3-4) at normalised time tau = t f, symbolic in (tau, p)."""
    f, Phi, _, _, _, kappa, delta, A = (p[i] for i in range(len(PARAMS)))
    w = 2.0 * np.pi * f
    phi = Phi * ca.asin(kappa * ca.cos(2.0 * np.pi * tau)) / ca.asin(kappa)     # eq. 3
    alpha = A * ca.tanh(delta * ca.sin(2.0 * np.pi * tau)) / ca.tanh(delta)     # eq. 4
    # d/dt = f d/dtau
    return f * ca.jacobian(phi, tau), alpha, f * ca.jacobian(alpha, tau), w


def _speed_squared_expression(tau, p):
    """Largest |v|^2 over the wing at time tau (the eigenvalue of the module docstring)."""
    R, c_root = p[2], p[3]
    dphi, alpha, dalpha, _ = _kinematics(tau, p)
    a_ = (R * dphi) ** 2
    d_ = c_root ** 2 * (dalpha ** 2 + dphi ** 2 * ca.sin(alpha) ** 2)
    b_ = R * c_root * dphi * dalpha * ca.cos(alpha)
    return 0.5 * (a_ + d_) + ca.sqrt(0.25 * (a_ - d_) ** 2 + b_ ** 2)


@lru_cache(maxsize=None)
def speed_function():
    """casadi Function ``wing_speed2(tau, p) -> (V, dV/dtau, d2V/dtau2, dV/dp)``: V the largest squared
    speed over the planform at tau = t f (m^2/s^2), p = :data:`PARAMS` (8 x 1); scalar in tau."""
    tau = ca.SX.sym("tau")
    p = ca.SX.sym("p", len(PARAMS))
    V = _speed_squared_expression(tau, p)
    dV = ca.jacobian(V, tau)
    ddV = ca.jacobian(dV, tau)
    return ca.Function("wing_speed2", [tau, p], [V, dV, ddV, ca.jacobian(V, p)],
                       ["tau", "p"], ["V", "dV_dtau", "d2V_dtau2", "dV_dp"])


@lru_cache(maxsize=None)
def refine_function():
    """casadi Function ``wing_speed2_dtau(tau, p) -> (dV/dtau, d2V/dtau2)`` for the Newton refinement."""
    tau = ca.SX.sym("tau")
    p = ca.SX.sym("p", len(PARAMS))
    dV = ca.jacobian(_speed_squared_expression(tau, p), tau)
    return ca.Function("wing_speed2_dtau", [tau, p], [dV, ca.jacobian(dV, tau)], ["tau", "p"],
                       ["dV_dtau", "d2V_dtau2"])


def sampled_speed_squared(P, tau):
    """The largest |v|^2 over the planform (module docstring) for designs P (8 x n, :data:`PARAMS`) at
    normalised times tau (1-D), in numpy with the waveforms of :mod:`marsflap.physics.waveforms`;
    returns n x len(tau).  The same expression as :func:`speed_function`, which the tests compare."""
    f, Phi, R, c_root, _, kappa, delta, A = (np.asarray(P[i], dtype=float)[:, None] for i in range(len(PARAMS)))
    t = np.asarray(tau, dtype=float)[None, :] / f
    _, dphi, _ = waveforms.flap_angle(t, f, Phi, kappa)
    alpha, dalpha, _ = waveforms.pitch_angle(t, f, A, delta)
    a_ = (R * dphi) ** 2
    d_ = c_root ** 2 * (dalpha ** 2 + dphi ** 2 * np.sin(alpha) ** 2)
    b_ = R * c_root * dphi * dalpha * np.cos(alpha)
    return 0.5 * (a_ + d_) + np.sqrt(0.25 * (a_ - d_) ** 2 + b_ ** 2)


def pointwise_speed(y, x, phi_dot, alpha, alpha_dot):
    """|v| of the wing point at span y and chordwise distance x behind the LE (module docstring)."""
    return np.sqrt((y * phi_dot + x * alpha_dot * np.cos(alpha)) ** 2
                   + (x * alpha_dot * np.sin(alpha)) ** 2 + (x * phi_dot * np.sin(alpha)) ** 2)


def _stack(**values):
    arrays = np.broadcast_arrays(*(np.asarray(values[k], dtype=float) for k in PARAMS))
    return np.vstack([np.atleast_1d(a).ravel() for a in arrays])            # 8 x n


def local_mach_max(f, Phi, R, c_root, a, kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                   A=waveforms.PITCH_AMPLITUDE_DEFAULT, samples=SAMPLES, error=ValueError):
    """Cycle-maximum local Mach number over the wing from flap and pitch motion together (vectorised).

    Returns a dict of 1-D arrays: ``mach`` (|v|max / a), ``speed`` (m/s), ``tau`` (t f of the maximum,
    in [0, 1)), ``d_mach`` (dict {parameter: dM/dparameter} over :data:`PARAMS`, exact by the
    envelope theorem) and ``mach_tip_flap`` (the eq. 8 tip value R max|phi_dot| / a, for comparison).
    """
    check_parameters(error, f=f, Phi=Phi, R=R, c_root=c_root, a=a, kappa=kappa, delta=delta, A=A)
    P = _stack(f=f, Phi=Phi, R=R, c_root=c_root, a=a, kappa=kappa, delta=delta, A=A)
    n = P.shape[1]
    N = int(samples)
    if N < 16 or N % 2:
        raise error(f"samples = {samples!r} must be an even number >= 16")
    # 1) samples of half a period (V has period 1/2: phi_dot, alpha_dot and alpha change sign together
    #    after T/2), all designs at once, in numpy
    tau_s = np.arange(N // 2) / N
    Vs = sampled_speed_squared(P, tau_s)                     # n x N/2
    # 2) every sampled local maximum within CANDIDATE_MARGIN of the best sample is refined
    is_peak = (Vs >= np.roll(Vs, 1, axis=1)) & (Vs >= np.roll(Vs, -1, axis=1))
    is_peak &= Vs >= (1.0 - CANDIDATE_MARGIN) * Vs.max(axis=1, keepdims=True)
    node, j = np.nonzero(is_peak)
    t = tau_s[j].copy()
    lo, hi = t - 1.0 / N, t + 1.0 / N
    Pn = P[:, node]
    refine = refine_function().map(len(t))
    for _ in range(NEWTON_ITERATIONS):
        dV, ddV = (np.asarray(v).ravel() for v in refine(t[None, :], Pn))
        # bracket of the maximum: dV > 0 left of it
        lo = np.where(dV > 0, t, lo)
        hi = np.where(dV < 0, t, hi)
        step = np.where(ddV < 0, -dV / np.where(ddV < 0, ddV, -1.0), 0.0)
        t_new = t + step
        outside = (t_new < lo) | (t_new > hi) | (ddV >= 0)
        t = np.where(outside, 0.5 * (lo + hi), t_new)
    refine = speed_function().map(len(t))
    V, _, _, J = refine(t[None, :], Pn)
    V = np.asarray(V).ravel()
    dVdp = _jac_rows(J, len(t))                             # (peaks) x 8
    # 3) the best refined peak of each design (never below the best sample)
    best = np.full(n, -np.inf)
    arg = np.zeros(n, dtype=int)
    for i in range(len(t)):
        if V[i] > best[node[i]]:
            best[node[i]], arg[node[i]] = V[i], i
    sample_best = Vs.max(axis=1)
    if np.any(best < sample_best * (1.0 - 1e-12)):
        i = int(np.flatnonzero(best < sample_best * (1.0 - 1e-12))[0])
        raise RuntimeError(f"local Mach maximum: refinement lost the sampled maximum at node {i}")
    speed = np.sqrt(best)
    sound = P[4]
    mach = speed / sound
    dV = dVdp[arg]                                          # n x 8
    dM = dV / (2.0 * speed[:, None] * sound[:, None])
    dM[:, PARAMS.index("a")] += -mach / sound
    tip = tip_flap_mach(P)
    return {"mach": mach, "speed": speed, "tau": np.mod(t[arg], 1.0),
            "d_mach": {k: dM[:, i] for i, k in enumerate(PARAMS)}, "mach_tip_flap": tip}


def _jac_rows(J, m):
    """casadi's mapped 1 x 8 Jacobian (1 x 8m, blocks per evaluation) -> m x 8 array."""
    return np.asarray(J).reshape(m, len(PARAMS))


def tip_flap_mach(P):
    """Eq. 8's quantity for the given designs: the tip flap speed R max|phi_dot| over a (eq. 3 has its
    largest rate at mid-stroke: 2 pi f Phi kappa / arcsin(kappa)))."""
    f, Phi, R, _, a, kappa = P[:6]
    return 2.0 * np.pi * f * Phi * R * kappa / np.arcsin(kappa) / a
