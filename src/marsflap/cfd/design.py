"""The dimensional design a Navier-Stokes case is written for, and its planform.

A :class:`FlappingDesign` holds exactly what the sizing loop computed (Pohly et al. 2021, section
2.4.2, eq. 8-14): mean chord c, span R, flapping frequency f, flapping amplitude Phi, the fluid
(rho, mu) and the reference speed U_ref that the coefficients are normalised on, plus the vehicle
mass and gravity for the lift-to-weight ratio.  The geometry follows section 2.2: quarter-elliptic
planform with a straight leading edge, S = c R, c_root = 4c/pi, R2 = R/2
(``marsflap.physics.wing``).

The kinematics it runs (phi(t), alpha(t) and their rates) are :mod:`.wing_kinematics`'.  A
:class:`BetaPlanform` replaces the default quarter ellipse by Ellington's beta-function chord
distribution (Li & Nabawy's wings).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math

import numpy as np

from marsflap.cfd.wing_kinematics import (InsectKinematics, LiNabawyKinematics, PaperKinematics,
                                          RevolvingKinematics)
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
