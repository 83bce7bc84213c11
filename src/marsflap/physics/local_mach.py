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
period (for designs sharing a waveform shape, the phase functions once times per-design coefficients,
:func:`sampled_speed_squared_one_shape`); every sampled local maximum within :data:`CANDIDATE_MARGIN` of
the best sample is refined by safeguarded Newton steps on d lambda/dt = 0 (casadi derivatives in t),
from the vertex of the parabola through the peak sample and its neighbours (starting at the sample
itself, a stationary point at t = 0 held 0.24 % of near-triangular flaps, kappa = 0.99, 6.5e-6 below
the maximum), and the largest refined value is taken.  The result is the maximum to round-off (``tests/physics/test_local_mach.py`` compares it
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
#: at most this many Newton iterations of the refinement, which starts at the vertex of the sampled
#: parabola; the bracket guards each step, and a peak stops iterating once converged (STEP_TOLERANCE),
#: so most peaks take two or three.  Measured on 10^4 random designs for each of five waveform shapes
#: (kappa 0.01-0.99, delta 0.5-2, A 0.5-1.5 rad) against 60 iterations: values to 9e-16, partials to
#: 3e-12 (relative); 4 iterations left up to 1.2e-7 and 1e-3
NEWTON_ITERATIONS = 8
#: a peak whose Newton step (in t f) is below this is converged (the next step would be ~its square,
#: below round-off); the iterations stop for it
STEP_TOLERANCE = 1e-12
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


@lru_cache(maxsize=64)
def _shape_rows(tau_key, kappa, delta, A):
    """The phase functions of |v|^2 for one waveform shape at the normalised times ``tau_key`` (a tuple)
    with f = Phi = 1: rows (4, len(tau)) of G'^2, a'^2, G'^2 sin^2(alpha), G' a' cos(alpha), where
    phi_dot = f Phi G'(tau), alpha = alpha(tau), alpha_dot = f a'(tau) (eq. 3-4; read-only, cached)."""
    t = np.asarray(tau_key, dtype=float)
    _, g1, _ = waveforms.flap_angle(t, 1.0, 1.0, kappa)
    alpha, a1, _ = waveforms.pitch_angle(t, 1.0, A, delta)
    rows = np.array([g1 ** 2, a1 ** 2, g1 ** 2 * np.sin(alpha) ** 2, g1 * a1 * np.cos(alpha)])
    rows.setflags(write=False)
    return rows


def sampled_speed_squared_one_shape(P, tau):
    """:func:`sampled_speed_squared` for designs that share the waveform shape (kappa, delta, A of the
    first column): the phase functions once (:func:`_shape_rows`) times per-design coefficients,
    a = f^2 R^2 Phi^2 G'^2, d = f^2 c_root^2 (a'^2 + Phi^2 G'^2 sin^2 alpha), b = f^2 R c_root Phi G' a' cos alpha,
    so no transcendental function per sample but the one sqrt (the same values to round-off)."""
    f, Phi, R, c_root = (np.asarray(P[i], dtype=float)[:, None] for i in range(4))
    rows = _shape_rows(tuple(np.asarray(tau, dtype=float)), *(float(P[i][0]) for i in (5, 6, 7)))
    f2 = f ** 2
    a_ = (f2 * (R * Phi) ** 2) * rows[0]
    d_ = (f2 * c_root ** 2) * rows[1]
    d_ += (f2 * (c_root * Phi) ** 2) * rows[2]
    b_ = (f2 * R * c_root * Phi) * rows[3]
    out = a_ - d_
    out *= 0.5
    np.square(out, out=out)
    np.square(b_, out=b_)
    out += b_
    np.sqrt(out, out=out)
    a_ += d_
    a_ *= 0.5
    out += a_
    return out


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
    one_shape = bool(np.all(P[5:8] == P[5:8, :1]))
    Vs = (sampled_speed_squared_one_shape if one_shape else sampled_speed_squared)(P, tau_s)   # n x N/2
    # 2) every sampled local maximum within CANDIDATE_MARGIN of the best sample is refined
    is_peak = (Vs >= np.roll(Vs, 1, axis=1)) & (Vs >= np.roll(Vs, -1, axis=1))
    is_peak &= Vs >= (1.0 - CANDIDATE_MARGIN) * Vs.max(axis=1, keepdims=True)
    node, j = np.nonzero(is_peak)
    h = 1.0 / N
    lo, hi = tau_s[j] - h, tau_s[j] + h
    # start at the vertex of the parabola through the peak sample and its neighbours (within h of the
    # maximum to O(h^3)), so that one or two Newton steps reach round-off
    vm, v0, vp = Vs[node, j - 1], Vs[node, j], Vs[node, (j + 1) % (N // 2)]
    curv = vm - 2.0 * v0 + vp
    t = tau_s[j] + np.where(curv < 0, np.clip(0.5 * h * (vm - vp) / np.where(curv < 0, curv, -1.0), -h, h), 0.0)
    Pn = P[:, node]
    active = np.arange(len(t))
    for _ in range(NEWTON_ITERATIONS):
        if not len(active):
            break
        ta = t[active]
        dV, ddV = (np.asarray(v).ravel() for v in refine_function().map(len(active))(ta[None, :], Pn[:, active]))
        # bracket of the maximum: dV > 0 left of it
        lo[active] = np.where(dV > 0, ta, lo[active])
        hi[active] = np.where(dV < 0, ta, hi[active])
        step = np.where(ddV < 0, -dV / np.where(ddV < 0, ddV, -1.0), 0.0)
        t_new = ta + step
        outside = (t_new < lo[active]) | (t_new > hi[active]) | (ddV >= 0)
        t[active] = np.where(outside, 0.5 * (lo[active] + hi[active]), t_new)
        # converged: a Newton step inside the bracket below STEP_TOLERANCE (the next one would be ~its square)
        active = active[outside | (np.abs(step) > STEP_TOLERANCE)]
    refine = speed_function().map(len(t))
    V, _, _, J = refine(t[None, :], Pn)
    V = np.asarray(V).ravel()
    dVdp = _jac_rows(J, len(t))                             # (peaks) x 8
    # 3) the best refined peak of each design (never below the best sample)
    # (every design has a peak: its best sample is one); per design the largest V, the first peak on ties
    idx = np.arange(len(t))
    order = np.lexsort((-idx, V, node))
    arg = order[np.searchsorted(node[order], np.arange(n), side="right") - 1]
    best = V[arg]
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
    return {"mach": mach, "speed": speed, "tau": _time_on_the_wing(P, t[arg]),
            "d_mach": {k: dM[:, i] for i, k in enumerate(PARAMS)}, "mach_tip_flap": tip}


def _time_on_the_wing(P, tau):
    """The time of the maximum (t f in [0, 1)) at which the planform reaches it: lambda(t) = lambda(-t), and
    where the coupling b = R c_root phi_dot alpha_dot cos(alpha) < 0 the speed is reached at -t (module
    docstring), so such a t is mirrored."""
    f, Phi, _, _, _, kappa, delta, A = P
    _, dphi, _ = waveforms.flap_angle(tau / f, f, Phi, kappa)
    alpha, dalpha, _ = waveforms.pitch_angle(tau / f, f, A, delta)
    return np.mod(np.where(dphi * dalpha * np.cos(alpha) < 0.0, -tau, tau), 1.0)


def _jac_rows(J, m):
    """casadi's mapped 1 x 8 Jacobian (1 x 8m, blocks per evaluation) -> m x 8 array."""
    return np.asarray(J).reshape(m, len(PARAMS))


def tip_flap_mach(P):
    """Eq. 8's quantity for the given designs: the tip flap speed R max|phi_dot| over a (eq. 3 has its
    largest rate at mid-stroke: 2 pi f Phi kappa / arcsin(kappa)))."""
    f, Phi, R, _, a, kappa = P[:6]
    return 2.0 * np.pi * f * Phi * R * kappa / np.arcsin(kappa) / a
