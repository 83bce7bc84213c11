"""The wing motions a Navier-Stokes case runs: each gives the flapping angle phi(t), the pitch
angle alpha(t) and their rates.  :class:`PaperKinematics` calls the same eq. 3-4 functions the
sizing and power models call (``marsflap.physics.waveforms``), so the motion table of the OpenFOAM
case and the sizing cannot drift apart.  :class:`RevolvingKinematics` is the constant-angle
revolving wing used for the validation against Dickinson, Lehmann & Sane (1999);
:class:`InsectKinematics` the model fruit-fly flapping of Sun & Tang (2002) and Wu & Sun (2004)
used for the flapping-wing validation; :class:`LiNabawyKinematics` its variant with the trapezoidal
stroke-speed profile of Li & Nabawy (2022).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from marsflap.physics import waveforms
from marsflap.physics.validation import check_range

@dataclasses.dataclass(frozen=True)
class PaperKinematics:
    """Eq. 3-4 of Pohly et al. (2021): phi = Phi asin(kappa cos 2 pi f t)/asin kappa,
    alpha = A tanh(delta sin 2 pi f t)/tanh delta (alpha is pitch from the vertical)."""

    f: float          #: flapping frequency (Hz)
    Phi: float        #: flapping amplitude (rad)
    A: float = waveforms.PITCH_AMPLITUDE_DEFAULT   #: pitch amplitude (rad)
    delta: float = waveforms.DELTA_DEFAULT          #: pitch waveform shape (-)
    kappa: float = waveforms.KAPPA_DEFAULT          #: flap waveform shape (-)
    name: str = "paper"

    @property
    def period(self):
        return 1.0 / self.f

    def angles(self, t):
        """phi, dphi/dt, alpha, dalpha/dt (rad, rad/s) at times t (s)."""
        phi, dphi, _ = waveforms.flap_angle(t, self.f, self.Phi, self.kappa)
        alpha, dalpha, _ = waveforms.pitch_angle(t, self.f, self.A, self.delta)
        return phi, dphi, alpha, dalpha

    def phi0(self):
        """Flap angle at t = 0: the mesh is written in this position (table identity at t = 0)."""
        return float(self.angles(np.array([0.0]))[0][0])


@dataclasses.dataclass(frozen=True)
class RevolvingKinematics:
    """A wing revolving at a fixed pitch angle (Dickinson, Lehmann & Sane 1999, Science 284:1954,
    translational force coefficients measured on a revolving robotic wing at constant angle).

    The motion table must be the identity at t = 0 (the mesh would jump otherwise), so the wing is
    first pitched in place from 0 to ``alpha`` over ``t_pitch`` with a (1 - cos) profile; it then
    starts from rest and reaches the constant rate Omega after ``t_acc`` with the smooth rate
    profile dphi/dt = Omega (1 - cos(pi s/t_acc))/2, s = t - t_pitch.  ``alpha`` is the pitch from
    the vertical (the angle of attack is pi/2 - |alpha|).  ``period`` is the time at which the wing
    has swept ``sweep`` (rad); ``f = 1/period`` only sets the output and averaging windows.
    """

    omega: float          #: revolving rate after the start (rad/s)
    alpha: float          #: pitch from the vertical (rad)
    t_acc: float          #: duration of the start-up acceleration (s)
    sweep: float          #: swept angle over the run (rad)
    t_pitch: float = 0.0  #: duration of the initial pitch-up in place (s)
    name: str = "revolving"

    @property
    def period(self):
        # phi(t_pitch + t_acc) = Omega t_acc / 2; afterwards phi grows at Omega
        return self.t_pitch + self.t_acc + (self.sweep - 0.5 * self.omega * self.t_acc) / self.omega

    @property
    def f(self):
        return 1.0 / self.period

    def angles(self, t):
        t = np.asarray(t, dtype=float)
        w, ta, tp = self.omega, self.t_acc, self.t_pitch
        s = np.clip(t - tp, 0.0, None)
        acc = s < ta
        dphi = np.where(acc, 0.5 * w * (1.0 - np.cos(np.pi * s / ta)), w)
        dphi = np.where(t < tp, 0.0, dphi)
        phi = np.where(acc, 0.5 * w * (s - ta / np.pi * np.sin(np.pi * s / ta)),
                       0.5 * w * ta + w * (s - ta))
        if tp > 0:
            ramp = t < tp
            alpha = np.where(ramp, 0.5 * self.alpha * (1.0 - np.cos(np.pi * t / tp)), self.alpha)
            dalpha = np.where(ramp, 0.5 * self.alpha * np.pi / tp * np.sin(np.pi * t / tp), 0.0)
        else:
            alpha = np.full_like(t, self.alpha)
            dalpha = np.zeros_like(t)
        return phi, dphi, alpha, dalpha

    def phi0(self):
        return 0.0


@dataclasses.dataclass(frozen=True)
class InsectKinematics:
    """Model-insect hovering kinematics of Sun & Tang (2002, J. Exp. Biol. 205:55) and Wu & Sun
    (2004, J. Exp. Biol. 207:1137): translation with the simple harmonic function (SHF) and a
    constant mid-stroke angle of attack, the wing flipped over a short interval centred on stroke
    reversal (symmetrical rotation).

    * translation (Wu & Sun 2004, SHF): phi = (Phi/2) cos(2 pi f t), so that the speed at R2 is
      u_t = (pi/2) U sin(2 pi f t) with U = 2 Phi f R2 the mean speed at R2 over a stroke
      (their reference velocity); ``Phi`` is the full stroke amplitude (peak to peak);
    * rotation (their eq. 2): the angular velocity of the flip is
      dalpha/dt = 0.5 omega0 (1 - cos(2 pi (t - t_r)/dt_r)) over the flip duration
      dt_r = ``rotation_fraction`` T, with omega0 = 2 (pi - 2 alpha_m)/dt_r so that the pitch goes
      from -(pi/2 - alpha_m) to +(pi/2 - alpha_m) (pitch from the vertical, this project's alpha);
      symmetrical rotation: each flip is centred on a stroke reversal (t = 0, T/2, ...), so that
      alpha(0) = 0 and the motion table is the identity at t = 0 (docs/openfoam.md).

    Signs follow :class:`PaperKinematics`: alpha > 0 while phi decreases (0 < t < T/2), so that the
    leading edge leads and the lift is +x in both half-strokes.
    """

    f: float                  #: flapping frequency (Hz)
    Phi: float                #: full stroke amplitude, peak to peak (rad)
    alpha_m: float            #: mid-stroke angle of attack (rad)
    rotation_fraction: float  #: flip duration as a fraction of the period (-)
    name: str = "insect"

    def __post_init__(self):
        check_range("InsectKinematics f", self.f, 0.0, None, low_inclusive=False, units="Hz")
        check_range("InsectKinematics Phi (full stroke amplitude)", self.Phi, 0.0, math.pi,
                    low_inclusive=False, units="rad")
        check_range("InsectKinematics alpha_m (mid-stroke angle of attack)", self.alpha_m, 0.0,
                    math.pi / 2, low_inclusive=False, units="rad")
        check_range("InsectKinematics rotation_fraction", self.rotation_fraction, 0.0, 0.5,
                    low_inclusive=False)

    @property
    def period(self):
        return 1.0 / self.f

    @property
    def pitch_amplitude(self):
        """|alpha| in mid-stroke: pi/2 - alpha_m (pitch from the vertical)."""
        return 0.5 * math.pi - self.alpha_m

    def angles(self, t):
        """phi, dphi/dt, alpha, dalpha/dt (rad, rad/s) at times t (s)."""
        t = np.asarray(t, dtype=float)
        w = 2.0 * math.pi * self.f
        half = 0.5 * self.Phi
        phi = half * np.cos(w * t)
        dphi = -half * w * np.sin(w * t)
        T, A = self.period, self.pitch_amplitude
        dt_r = self.rotation_fraction * T
        # time from the nearest stroke reversal (reversals at multiples of T/2), in [-T/4, T/4)
        s = np.mod(t + 0.25 * T, 0.5 * T) - 0.25 * T
        n = np.floor((t + 0.25 * T) / (0.5 * T))            # even: flip from -A to +A
        sign = np.where(np.mod(n, 2) == 0, 1.0, -1.0)
        x = np.clip(s / dt_r + 0.5, 0.0, 1.0)                # progress of the flip, 0..1
        g = x - np.sin(2.0 * math.pi * x) / (2.0 * math.pi)  # integral of (1 - cos 2 pi x)
        alpha = sign * A * (2.0 * g - 1.0)
        inside = (x > 0.0) & (x < 1.0)
        dalpha = np.where(inside, sign * 2.0 * A / dt_r * (1.0 - np.cos(2.0 * math.pi * x)), 0.0)
        return phi, dphi, alpha, dalpha

    def phi0(self):
        return 0.5 * self.Phi

    def reference_speed(self, R2):
        """U = 2 Phi f R2, the mean speed at R2 (Wu & Sun 2004's reference velocity)."""
        return 2.0 * self.Phi * self.f * R2


@dataclasses.dataclass(frozen=True)
class LiNabawyKinematics(InsectKinematics):
    """Hovering kinematics of Li & Nabawy (2022), "Wing planform effect on the aerodynamics of insect
    wings", Insects 13(5):459: :class:`InsectKinematics`' symmetrical raised-cosine flips with a
    trapezoidal stroke-speed profile with sinusoidal ramps instead of the simple harmonic stroke.

    Source of the exact functions: their kinematics generator, repository
    lhooz/flapping_wing_motion_scripts, ``kinematic_functions.py`` (``kf`` for the stroke rate,
    ``kf_continuous`` for the pitch rate, combined by ``sinu_continuous_kinematic_function``) with
    the parameters of ``flapping_benchmark_3d_wing_motions.py`` (flapping_acceleration_time_fraction
    0.25, pitching_time_fraction 0.25, no delays, 160 deg stroke, f = 1 Hz, 1501 table points per
    cycle); the tables it wrote are ``3dbm_kinematic_cases_re100/*.dat`` there.

    * stroke rate (their ``kf``): about each reversal the stroke speed passes through zero with a
      sine ramp, |dphi/dt| = Omega sin(pi s / (2 tau)) for the time s from (or to) the reversal
      below tau = ``stroke_ramp_fraction`` T / 2, and Omega in between (a plateau); the stroke
      accelerates and decelerates over ``stroke_ramp_fraction`` of the period around each
      reversal.  Omega follows from the stroke amplitude: Phi = Omega T (1/2 - a + 2a/pi),
      a = ``stroke_ramp_fraction`` (their 391.06 deg/s for 160 deg at 1 Hz, a = 0.25);
    * pitch (their ``kf_continuous``): dalpha/dt = (A_rate/2)(1 + cos(2 pi s / (a_r T / 2))) over
      |s| < a_r T / 4 about each reversal, 0 elsewhere: the same raised-cosine flip as
      :class:`InsectKinematics` with ``rotation_fraction`` a_r (their 0.25, so that the pitch
      rotation takes 25 % of the cycle, symmetric about reversal); alpha_m 45 deg: +-45 deg pitch;
    * phase: t = 0 is a stroke reversal in mid-flip (their tables start at phi = +Phi/2 minus
      their offset, alpha = 0, i.e. the wing vertical), phi decreases over the first half-stroke
      while alpha > 0, as in :class:`InsectKinematics`.

    The mean stroke speed at R2 over a half-stroke is 2 Phi f R2 (their reference velocity), as for
    the harmonic stroke (``reference_speed``).
    """

    stroke_ramp_fraction: float = 0.25   #: stroke acceleration + deceleration time / period (-)
    name: str = "li-nabawy"

    def __post_init__(self):
        super().__post_init__()
        check_range("LiNabawyKinematics stroke_ramp_fraction", self.stroke_ramp_fraction, 0.0, 0.5,
                    low_inclusive=False)

    @property
    def stroke_rate_amplitude(self):
        """Omega, the plateau flap rate (rad/s): Phi = Omega T (1/2 - a + 2a/pi)."""
        a = self.stroke_ramp_fraction
        return self.Phi / (self.period * (0.5 - a + 2.0 * a / math.pi))

    def angles(self, t):
        """phi, dphi/dt, alpha, dalpha/dt (rad, rad/s) at times t (s); vectorised."""
        t = np.asarray(t, dtype=float)
        _, _, alpha, dalpha = super().angles(t)
        T, W = self.period, self.stroke_rate_amplitude
        tau = 0.5 * self.stroke_ramp_fraction * T        # one ramp (reversal to full speed)
        half = 0.5 * T
        n = np.floor(t / half)                            # half-stroke index: even, phi decreasing
        s = t - n * half                                  # time since the last reversal, [0, T/2)
        sign = np.where(np.mod(n, 2) == 0, -1.0, 1.0)
        ramp = 2.0 * tau / math.pi                        # displacement of one ramp / Omega
        s_end = half - tau
        up, down = s < tau, s > s_end
        speed = np.where(up, np.sin(0.5 * math.pi * s / np.where(up, tau, 1.0)), 1.0)
        speed = np.where(down, np.sin(0.5 * math.pi * (half - s) / tau), speed)
        disp = np.where(up, ramp * (1.0 - np.cos(0.5 * math.pi * s / tau)),
                        ramp + (s - tau))
        disp = np.where(down, ramp + (s_end - tau) + ramp * np.sin(0.5 * math.pi * (s - s_end) / tau),
                        disp)
        phi = -sign * 0.5 * self.Phi + sign * W * disp
        dphi = sign * W * speed
        return phi, dphi, alpha, dalpha
