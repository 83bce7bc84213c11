"""Shape constants of the pitch axis with their derivatives in the pitch amplitude A and delta of eq. 4
(Pohly et al. 2021, alpha(t) = A tanh(delta sin 2 pi f t)/tanh(delta)), per design: what the actuator
loads (:func:`marsflap.physics.mass_budget.actuator_loads`) need when A and delta are model inputs.

The constants are those of :func:`marsflap.physics.mass_budget.waveform_factors` for the pitch axis
(f = 1, the given A), from the same N samples of one period:

    C_M = max|alpha_ddot|,  C_P = max|p|,  C_V = max|alpha_dot|,  C_N = <Xi(-p)>,  C_Ppos = <Xi(p)>,
    C_3 = <|alpha_dot|^3> / C_V^3,   p = alpha_dot alpha_ddot.

Derivatives: alpha is linear in A, so C_M, C_V scale as A, C_P, C_N, C_Ppos as A^2 and C_3 not at all
(d/dA = power x C / A).  In delta, the sample derivatives d alpha_dot/d delta, d alpha_ddot/d delta come
from casadi AD of eq. 4 (:func:`marsflap.physics.inertial_power.waveform_function`); a sample maximum's
derivative is that of its arg-max sample times its sign (the derivative of the discrete maximum, exact
where the arg-max is unique), a positive-part mean's the mean of the derivatives over the samples in its
positive set (exact between sample crossings, as for the power means).

:func:`pitch_shape_partials` chains them through the pitch-axis loads of ``actuator_loads``:
M_in = I f^2 C_M, Pk_in = I f^3 C_P, P_neg = I f^3 C_N (I = m_w c_root^2/4), Pk_ae = P_ae/C_3 and
M_ae = Pk_ae/(f C_V), combined as M = (1 - eta) M_in + M_ae, P = (1 - eta) Pk_in + Pk_ae,
P_shaft = P_in - eta P_neg + P_ae, P_recovered = eta P_neg (module docstring of ``mass_budget``).
"""

from functools import lru_cache

import casadi as ca
import numpy as np

from . import inertial_power as ip
from . import waveforms
from .power import N_WINGS

#: the pitch constants and how each scales with A (the power of A)
A_POWER = {"C_M": 1, "C_P": 2, "C_V": 1, "C_N": 2, "C_Ppos": 2, "C_3": 0}
PARAMS = ("delta", "pitch_amplitude")


@lru_cache(maxsize=None)
def _rates_function():
    """casadi Function (tau, delta, A) -> (alpha_dot, alpha_ddot, d alpha_dot/d delta, d alpha_ddot/d delta)
    at f = 1 (eq. 4 by AD)."""
    tau, delta, A = (ca.SX.sym(s) for s in ("tau", "delta", "A"))
    out = ip.waveform_function()(tau, 1.0, 1.0, waveforms.KAPPA_DEFAULT, delta, A)
    v, a = out[4], out[5]
    return ca.Function("pitch_rates", [tau, delta, A], [v, a, ca.jacobian(v, delta), ca.jacobian(a, delta)])


@lru_cache(maxsize=256)
def _one(delta, A, samples_per_period):
    """Constants and their derivatives for one (delta, A): ({name: value}, {name: {param: value}})."""
    n = int(samples_per_period)
    tau = np.arange(n) / n
    ones = np.ones((1, n))
    v, a, dv, da = (np.asarray(x).ravel() for x in _rates_function().map(n)(tau[None, :], delta * ones, A * ones))
    p = v * a
    dp = dv * a + v * da
    jm, jp, jv = (int(np.argmax(np.abs(x))) for x in (a, p, v))
    vmax = abs(v[jv])
    neg, pos = p < 0.0, p > 0.0
    m3 = np.mean(np.abs(v) ** 3)
    dvmax = np.sign(v[jv]) * dv[jv]
    values = {"C_M": abs(a[jm]), "C_P": abs(p[jp]), "C_V": vmax, "C_N": float(np.mean(np.maximum(-p, 0.0))),
              "C_Ppos": float(np.mean(np.maximum(p, 0.0))), "C_3": m3 / vmax ** 3}
    d_delta = {"C_M": np.sign(a[jm]) * da[jm], "C_P": np.sign(p[jp]) * dp[jp], "C_V": dvmax,
               "C_N": -np.sum(dp[neg]) / n, "C_Ppos": np.sum(dp[pos]) / n,
               "C_3": (np.mean(3.0 * v * np.abs(v) * dv) - 3.0 * m3 * dvmax / vmax) / vmax ** 3}
    partials = {k: {"delta": float(d_delta[k]), "pitch_amplitude": A_POWER[k] * values[k] / A} for k in values}
    return {k: float(v_) for k, v_ in values.items()}, partials


def pitch_factors(delta, pitch_amplitude, samples_per_period=ip.SAMPLES_PER_PERIOD):
    """The pitch constants (module docstring) per design: ``(values, partials)`` with values[name] (n,)
    and partials[name][param] (n,), params delta and pitch_amplitude (rad); real inputs."""
    delta, A = np.broadcast_arrays(np.atleast_1d(np.asarray(delta, float)),
                                   np.atleast_1d(np.asarray(pitch_amplitude, float)))
    rows = [_one(float(d), float(a), int(samples_per_period)) for d, a in zip(delta, A)]
    values = {k: np.array([r[0][k] for r in rows]) for k in A_POWER}
    partials = {k: {p: np.array([r[1][k][p] for r in rows]) for p in PARAMS} for k in A_POWER}
    return values, partials


def pitch_shape_partials(m_w, c_root, f, P_aero_pitch, eta_pitch, factors, d_factors):
    """Partials of the pitch-axis outputs of ``actuator_loads`` and of the vehicle totals P_shaft,
    P_recovered with respect to delta and pitch_amplitude, through the pitch constants ``factors``
    ({name: (n,)}) and their partials ``d_factors`` ({name: {param: (n,)}}) (module docstring).
    Returns {output: {param: (n,)}}."""
    c = factors
    I = m_w * c_root ** 2 / 4.0
    M_in, Pk_in, P_neg = I * f ** 2 * c["C_M"], I * f ** 3 * c["C_P"], I * f ** 3 * c["C_N"]
    Pk_ae = P_aero_pitch / c["C_3"]
    M_ae = Pk_ae / (f * c["C_V"])
    e = eta_pitch
    out = {}
    for p in PARAMS:
        d = {k: d_factors[k][p] for k in c}
        dM = (1.0 - e) * M_in * d["C_M"] / c["C_M"] - M_ae * (d["C_3"] / c["C_3"] + d["C_V"] / c["C_V"])
        dP = (1.0 - e) * Pk_in * d["C_P"] / c["C_P"] - Pk_ae * d["C_3"] / c["C_3"]
        dS = -e * P_neg * d["C_N"] / c["C_N"]
        dR = e * P_neg * d["C_N"] / c["C_N"]
        for name, val in (("M_peak_pitch", dM), ("P_peak_pitch", dP), ("P_shaft_pitch", dS),
                          ("P_recovered_pitch", dR), ("P_shaft", N_WINGS * dS), ("P_recovered", N_WINGS * dR)):
            out.setdefault(name, {})[p] = val
    return out
