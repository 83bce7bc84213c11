"""The aerodynamic moment coefficient of one wing as a function of the phase: its Fourier series up to
harmonic H,

    C_M,i(tau) = a_0 + sum_{n=1..H} (a_n cos 2 pi n tau + b_n sin 2 pi n tau),   tau = t f,
    M_i^aero(t) = C_M,i(tau) 0.5 rho U_ref^2 S c

(moments of the air on ONE wing, about the flap axis and the pitch axis (leading edge), normalised like
the recorded NS histories, :func:`marsflap.cfd.reader.coefficient_histories`, and the quasi-steady
model's, :func:`marsflap.physics.quasi_steady.time_history`; c the mean chord).  Coefficient vectors
are ordered ``[a_0, a_1 .. a_H, b_1 .. b_H]`` (length 2 H + 1, :func:`n_coefficients`).

Phase-binned histories to harmonics
-----------------------------------
The NS records hold phase-bin averages (n_bins equal bins of one period, :data:`marsflap.cfd.reader.N_PHASE_BINS`).
A bin average of cos 2 pi n tau over a bin of width h = 1/n_bins centred on tau_b is
cos(2 pi n tau_b) sinc(n h), sinc(x) = sin(pi x)/(pi x) (and the same for sin), so the discrete
Fourier coefficients of the bin averages are those of the signal times sinc(n / n_bins):
:func:`harmonics_from_bins` divides by it (valid for H < n_bins / 2).

The series of the quasi-steady model (low fidelity) come from point samples of one period
(:func:`quasi_steady_moment_harmonics`).
"""

import numpy as np

from . import quasi_steady as qs

#: harmonics of the aerodynamic moment series (<= 31 for 64 bins).  Measured on the NS extra-fine
#: histories at AR 4 / k 0.4 / Re 1225 and AR 6 / k 0.6 / Re 100 (2026-12-17): H = 16 reconstructs
#: C_L, C_M,flap and C_M,pitch to 0.6-1.8 % of their amplitude (max over the bins; H = 8: 7-19 %) and the
#: positive-part power means from the series equal the recorded ones to 0.03 %
#: (tests/campaign/test_phase_histories.py)
N_HARMONICS_DEFAULT = 16


def n_coefficients(n_harmonics):
    """Length 2 H + 1 of a coefficient vector ``[a_0, a_1 .. a_H, b_1 .. b_H]``."""
    return 2 * int(n_harmonics) + 1


def _check_harmonics(n_harmonics, n_bins=None):
    if not (isinstance(n_harmonics, (int, np.integer)) and n_harmonics >= 0):
        raise ValueError(f"n_harmonics = {n_harmonics!r} must be an integer >= 0")
    if n_bins is not None and not 2 * n_harmonics < n_bins:
        raise ValueError(f"n_harmonics = {n_harmonics} must be below n_bins/2 = {n_bins / 2:g} "
                         "(higher harmonics alias in the bins)")


def basis(tau, n_harmonics):
    """Fourier basis (2 H + 1, len(tau)) at phases ``tau`` = t f: rows 1, cos 2 pi n tau, sin 2 pi n tau."""
    _check_harmonics(n_harmonics)
    tau = np.asarray(tau, dtype=float).ravel()
    n = np.arange(1, n_harmonics + 1)[:, None]
    return np.vstack([np.ones((1, tau.size)), np.cos(2 * np.pi * n * tau), np.sin(2 * np.pi * n * tau)])


def evaluate(coefficients, tau):
    """The series at phases ``tau``: coefficients (..., 2 H + 1) -> values (..., len(tau))."""
    c = np.asarray(coefficients, dtype=float)
    h = (c.shape[-1] - 1) // 2
    if c.shape[-1] != n_coefficients(h):
        raise ValueError(f"coefficient vectors must have odd length 2 H + 1; got {c.shape[-1]}")
    return c @ basis(tau, h)


def harmonics_from_samples(values, n_harmonics=N_HARMONICS_DEFAULT):
    """Fourier coefficients (..., 2 H + 1) of point samples (..., N) at tau_j = j / N of one period."""
    v = np.asarray(values, dtype=float)
    N = v.shape[-1]
    _check_harmonics(n_harmonics, N)
    F = np.fft.rfft(v, axis=-1) / N
    a = 2.0 * F[..., 1:n_harmonics + 1].real
    b = -2.0 * F[..., 1:n_harmonics + 1].imag
    return np.concatenate([F[..., :1].real, a, b], axis=-1)


def _bin_factor(n_harmonics, n_bins):
    n = np.arange(1, n_harmonics + 1)
    return np.sinc(n / n_bins)


def harmonics_from_bins(bin_means, n_harmonics=N_HARMONICS_DEFAULT, phase=None):
    """Fourier coefficients (..., 2 H + 1) of the periodic signal whose averages over n_bins equal
    bins of one period are ``bin_means`` (..., n_bins): the DFT of the bin means divided by the bin
    transfer factor sinc(n / n_bins) (module docstring).  ``phase`` (bin centres, t/T), if given, is
    checked to be the uniform centres (j + 1/2)/n_bins the records hold."""
    v = np.asarray(bin_means, dtype=float)
    n_bins = v.shape[-1]
    _check_harmonics(n_harmonics, n_bins)
    centres = (np.arange(n_bins) + 0.5) / n_bins
    if phase is not None and not np.allclose(phase, centres, atol=1e-9):
        raise ValueError("phase must hold the uniform bin centres (j + 1/2)/n_bins of one period")
    # samples at the bin centres: a shift of half a bin relative to tau_j = j / n_bins
    F = np.fft.rfft(v, axis=-1) / n_bins
    n = np.arange(1, n_harmonics + 1)
    F_n = F[..., 1:n_harmonics + 1] * np.exp(-1j * np.pi * n / n_bins) / _bin_factor(n_harmonics, n_bins)
    return np.concatenate([F[..., :1].real, 2.0 * F_n.real, -2.0 * F_n.imag], axis=-1)


def bin_means_of(coefficients, n_bins):
    """The bin averages (..., n_bins) of the series (the inverse of :func:`harmonics_from_bins` for
    H < n_bins / 2): each harmonic's value at the bin centre times sinc(n / n_bins)."""
    c = np.asarray(coefficients, dtype=float)
    h = (c.shape[-1] - 1) // 2
    _check_harmonics(h, n_bins)
    k = np.concatenate([[1.0], _bin_factor(h, n_bins), _bin_factor(h, n_bins)])
    return (c * k) @ basis((np.arange(n_bins) + 0.5) / n_bins, h)


def reconstruction_error(bin_means, n_harmonics=N_HARMONICS_DEFAULT):
    """How well H harmonics hold a recorded history: (max, rms) over the bins of |bin means of the
    truncated series - bin means|, each divided by the history's amplitude (max - min)/2."""
    v = np.asarray(bin_means, dtype=float)
    r = bin_means_of(harmonics_from_bins(v, n_harmonics), v.shape[-1]) - v
    amp = 0.5 * (v.max(axis=-1) - v.min(axis=-1))
    amp = np.where(amp > 0, amp, 1.0)
    return np.max(np.abs(r), axis=-1) / amp, np.sqrt(np.mean(r ** 2, axis=-1)) / amp


def quasi_steady_moment_harmonics(aspect_ratio, k, Re, n_harmonics=N_HARMONICS_DEFAULT, k_convention="paper",
                                  samples_per_period=1000, **kwargs):
    """LOW FIDELITY: Fourier coefficients of the aerodynamic flap and pitch moment coefficients of the
    quasi-steady model (:func:`marsflap.physics.quasi_steady.time_history`, blade element with
    rotational circulation and added mass; on 0.5 rho U_ref^2 S c like the NS records) from point
    samples of one period.  Returns ``(cm_flap, cm_pitch, history)``."""
    h = qs.time_history(aspect_ratio, k, Re, k_convention=k_convention, n_periods=1,
                        samples_per_period=samples_per_period, **kwargs)
    return (harmonics_from_samples(h["CM_flap"], n_harmonics), harmonics_from_samples(h["CM_pitch"], n_harmonics), h)
