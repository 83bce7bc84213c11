"""The dimensional design a Navier-Stokes case is written for, and the wing kinematics it runs.

A :class:`FlappingDesign` holds exactly what the sizing loop computed (Pohly et al. 2021, section
2.4.2, eq. 8-14): mean chord c, span R, flapping frequency f, flapping amplitude Phi, the fluid
(rho, mu) and the reference speed U_ref that the coefficients are normalised on, plus the vehicle
mass and gravity for the lift-to-weight ratio.  The geometry follows section 2.2: quarter-elliptic
planform with a straight leading edge, S = c R, c_root = 4c/pi, R2 = R/2
(``marsflap.physics.wing``).

Kinematics objects give phi(t), alpha(t) and their rates.  :class:`PaperKinematics` calls the same
eq. 3-4 functions the sizing and power models call (``marsflap.physics.waveforms``), so the motion
table of the OpenFOAM case and the sizing cannot drift apart.  :class:`RevolvingKinematics` is the
constant-angle revolving wing used for the validation against Dickinson, Lehmann & Sane (1999);
:class:`InsectKinematics` the model fruit-fly flapping of Sun & Tang (2002) and Wu & Sun (2004)
used for the flapping-wing validation; :class:`LiNabawyKinematics` its variant with the trapezoidal
stroke-speed profile of Li & Nabawy (2022).  A :class:`BetaPlanform` replaces the default
quarter ellipse by Ellington's beta-function chord distribution (Li & Nabawy's wings).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math

import numpy as np

from marsflap.physics import waveforms
from marsflap.physics.validation import check_range
from marsflap.physics.wing import (R2_HAT, ROOT_TO_MEAN_CHORD, beta_chord_distribution,
                                   beta_planform_parameters, chord_distribution)

#: Ranges the mesh generator of :mod:`marsflap.cfd.case` supports (see ``docs/openfoam.md``).
#: AR: the refinement boxes are laid out in chords and the cell count grows with AR; below 1.5
#: the planform staircase has too few spanwise cells at the tiny level.  Phi: the whole mesh
#: rotates, so any amplitude is representable, but a stroke of more than 180 deg sweeps through
#: the wing's own position.  Re (on U_ref and c): laminar solver; the range covers the paper's
#: 36-case design space (Re up to ~13 400 at 1 kg, AR 2), but the resolution study was run at
#: Re ~ 850 only: above a few thousand the levels under-resolve the boundary layer and a study at
#: that Re (runs/resolution_study.py) should pick the level.
SUPPORTED_RANGES = {
    "aspect_ratio": (1.5, 8.0),
    "Phi": (math.radians(2.0), math.radians(90.0)),
    "Re": (10.0, 15000.0),
}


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


#: the planforms a FlappingDesign can carry besides the default quarter ellipse (``planform=None``)
@dataclasses.dataclass(frozen=True)
class BetaPlanform:
    """Ellington's (1984) beta-function planform, as Li & Nabawy (2022) built their wings: chord
    c(eta R) = c beta(eta; r1_hat, r2_hat) (``marsflap.physics.wing.beta_chord_distribution``, with
    its sources), pitch axis at ``pitch_axis_fraction`` of the local chord behind the leading edge.

    Li & Nabawy's AR 3, r1_hat 0.5 wing (lhooz/threeD_insectWings, ``wing_geometry/
    ar3.0_ofs0.0_r1h0.5.STL``: R = 180 mm, 3 mm thick, leading edge at 0.25 c(r) ahead of the span
    axis) has r2_hat 0.5593 (their ``wplanform_data_re100.csv``; 0.559 in the paper's text).
    """

    r1_hat: float = 0.5                 #: radius of the first moment of area / R (-)
    r2_hat: float = 0.559               #: radius of the second moment of area / R (-)
    pitch_axis_fraction: float = 0.25   #: pitch (span) axis behind the leading edge / local chord
    name: str = "beta"

    def __post_init__(self):
        beta_planform_parameters(self.r1_hat, self.r2_hat)     # raises for a non-beta pair
        check_range("BetaPlanform pitch_axis_fraction", self.pitch_axis_fraction, 0.0, 1.0)

    def chord(self, eta, c):
        """Local chord (m) at span fraction eta for mean chord c (m)."""
        return c * beta_chord_distribution(eta, self.r1_hat, self.r2_hat)

    def max_chord(self, c):
        """Largest local chord (m): at eta = (p - 1)/(p + q - 2) (the mode of the distribution)."""
        p, q = beta_planform_parameters(self.r1_hat, self.r2_hat)
        eta = (p - 1.0) / (p + q - 2.0) if p > 1 and q > 1 else 0.5
        return float(self.chord(np.array([eta]), c)[0])


PLANFORMS = {"beta": BetaPlanform}


@dataclasses.dataclass(frozen=True)
class FlappingDesign:
    """A sized wing and its motion, in SI units (the case is run dimensional, exactly as sized)."""

    c: float            #: mean chord (m), eq. 10
    R: float            #: single-wing span (m), eq. 11
    rho: float          #: fluid density (kg/m^3)
    mu: float           #: dynamic viscosity (Pa s)
    U_ref: float        #: reference speed the coefficients are normalised on (m/s), eq. 9
    kinematics: object  #: PaperKinematics, RevolvingKinematics or InsectKinematics
    mass: float = float("nan")   #: vehicle mass (kg), for 2<L>/W
    g: float = float("nan")      #: gravitational acceleration (m/s^2)
    label: str = ""              #: free text kept in the case metadata
    #: None: the quarter ellipse with a straight leading edge (section 2.2, every design before this
    #: option; left out of the identity, so their case names stay); else a BetaPlanform
    planform: object = None

    # --- geometry (section 2.2) -------------------------------------------------------------
    @property
    def aspect_ratio(self):
        """Single-wing AR = R/c (Table 1)."""
        return self.R / self.c

    @property
    def S(self):
        """Planform area of one wing, S = c R (eq. 11)."""
        return self.c * self.R

    @property
    def c_root(self):
        """Root chord of the quarter ellipse, c_root = 4c/pi (with a BetaPlanform: its largest
        chord, the chordwise extent the mesh boxes are laid out on)."""
        if self.planform is not None:
            return self.planform.max_chord(self.c)
        return ROOT_TO_MEAN_CHORD * self.c

    @property
    def R2(self):
        """Radius of the second moment of area, R2 = r2 R with r2 = 1/2 (a BetaPlanform's r2_hat)."""
        if self.planform is not None:
            return self.planform.r2_hat * self.R
        return R2_HAT * self.R

    @property
    def pitch_axis_fraction(self):
        """Pitch axis behind the leading edge / local chord: 0 (straight leading edge) by default."""
        return 0.0 if self.planform is None else self.planform.pitch_axis_fraction

    def chord(self, eta):
        """Local chord (m) at span fraction eta = y/R of this design's planform."""
        if self.planform is not None:
            return self.planform.chord(eta, self.c)
        return chord_distribution(np.asarray(eta, dtype=float), self.c_root)

    @property
    def chord_extent(self):
        """(x_min, x_max) of the planform in the wing frame (x up, span axis at x = 0): (-c_root, 0)
        for the quarter ellipse, (-(1 - a) c_max, a c_max) with the pitch axis at a of the chord."""
        a = self.pitch_axis_fraction
        if a == 0.0:
            return -self.c_root, 0.0
        return -(1.0 - a) * self.c_root, a * self.c_root

    @property
    def nu(self):
        """Kinematic viscosity nu = mu/rho (m^2/s)."""
        return self.mu / self.rho

    @property
    def Re(self):
        """Re = rho U_ref c / mu (eq. 10)."""
        return self.rho * self.U_ref * self.c / self.mu

    @property
    def f(self):
        return self.kinematics.f

    @property
    def period(self):
        return self.kinematics.period

    @property
    def weight(self):
        return self.mass * self.g

    @property
    def reduced_frequency_actual(self):
        """k = pi f c / U_ref (Table 1), the reduced frequency the design actually has."""
        return math.pi * self.f * self.c / self.U_ref

    def check_supported(self, error=ValueError):
        """Raise ``error`` naming the variable, its value and the supported range."""
        check_range("aspect_ratio (R/c)", self.aspect_ratio, *SUPPORTED_RANGES["aspect_ratio"],
                    error=error)
        check_range("Re (rho U_ref c / mu)", self.Re, *SUPPORTED_RANGES["Re"], error=error)
        for name in ("c", "R", "rho", "mu", "U_ref"):
            check_range(name, getattr(self, name), 0.0, None, low_inclusive=False, error=error)
        if isinstance(self.kinematics, PaperKinematics):
            lo, hi = SUPPORTED_RANGES["Phi"]
            check_range("Phi", self.kinematics.Phi, lo, hi, error=error, units="rad")
            check_range("f", self.kinematics.f, 0.0, None, low_inclusive=False, error=error,
                        units="Hz")

    # --- identity --------------------------------------------------------------------------
    def to_dict(self):
        """The design as strict JSON data: a mass or g not given (NaN) is written as null."""
        d = self._raw_dict()
        for k in ("mass", "g"):
            if not math.isfinite(d[k]):
                d[k] = None
        return d

    def _raw_dict(self):
        d = {k: getattr(self, k) for k in ("c", "R", "rho", "mu", "U_ref", "mass", "g", "label")}
        d["kinematics"] = dataclasses.asdict(self.kinematics)
        if self.planform is not None:     # the quarter ellipse stays out: earlier keys unchanged
            d["planform"] = dataclasses.asdict(self.planform)
        d["derived"] = {"aspect_ratio": self.aspect_ratio, "Re": self.Re, "S": self.S,
                        "c_root": self.c_root, "R2": self.R2, "nu": self.nu, "f": self.f,
                        "period": self.period,
                        "reduced_frequency_actual": self.reduced_frequency_actual}
        return d

    @classmethod
    def from_dict(cls, d):
        kin = dict(d["kinematics"])
        kcls = {"paper": PaperKinematics, "revolving": RevolvingKinematics,
                "insect": InsectKinematics, "li-nabawy": LiNabawyKinematics}[kin["name"]]
        kw = {k: d[k] for k in ("c", "R", "rho", "mu", "U_ref", "mass", "g", "label")}
        if d.get("planform") is not None:
            pl = dict(d["planform"])
            kw["planform"] = PLANFORMS[pl["name"]](**pl)
        for k in ("mass", "g"):        # null: not given
            kw[k] = float("nan") if kw[k] is None else kw[k]
        return cls(kinematics=kcls(**kin), **kw)

    def key(self, settings=None):
        """Short hash of the design (and run settings): equal designs share a case directory."""
        # from the raw values (a mass not given hashes as NaN, as it always has: case names stay)
        payload = {"design": {k: v for k, v in self._raw_dict().items() if k not in ("label", "derived")},
                   "settings": settings or {}}
        blob = json.dumps(payload, sort_keys=True, default=float)
        return hashlib.sha1(blob.encode()).hexdigest()[:10]

    def case_name(self, settings=None):
        """Human-readable, unique directory name, e.g. ``AR4.00_Re857.1_Phi35.81_f26.11_<hash>``."""
        kin = self.kinematics
        amp = (f"Phi{math.degrees(kin.Phi):.2f}" if isinstance(kin, (PaperKinematics, InsectKinematics))
               else f"rev{math.degrees(kin.alpha):.0f}")
        return (f"AR{self.aspect_ratio:.2f}_Re{self.Re:.1f}_{amp}_f{self.f:.4g}_"
                f"{self.key(settings)}")


def design_from_sizing(c, R, f, Phi, rho, mu, U_ref, mass=float("nan"), g=float("nan"),
                       A=waveforms.PITCH_AMPLITUDE_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                       kappa=waveforms.KAPPA_DEFAULT, label=""):
    """A design with the paper's eq. 3-4 kinematics from the sizing outputs (SI units)."""
    kin = PaperKinematics(f=float(f), Phi=float(Phi), A=float(A), delta=float(delta),
                          kappa=float(kappa))
    return FlappingDesign(c=float(c), R=float(R), rho=float(rho), mu=float(mu),
                          U_ref=float(U_ref), kinematics=kin, mass=float(mass), g=float(g),
                          label=label)


#: the keys of a sized design dict (an explore/campaign design row) that fix its FlappingDesign
SIZED_DESIGN_KEYS = ("c", "R", "f", "Phi", "rho", "mu", "U_ref")


def design_from_sized_dict(d, label=""):
    """The FlappingDesign (paper eq. 3-4 kinematics) of a sized design dict: ``SIZED_DESIGN_KEYS``
    plus ``mass`` and ``g`` (SI units), as the campaign's design rows and Fig. 6 records hold them."""
    return design_from_sizing(*(float(d[k]) for k in SIZED_DESIGN_KEYS),
                              mass=float(d["mass"]), g=float(d["g"]), label=label)
