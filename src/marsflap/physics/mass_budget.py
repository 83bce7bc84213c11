"""Vehicle mass budget: actuator loads from the wing time histories, actuator, battery, structure masses.

Plain numpy functions (complex-step safe) that the mass-budget components wrap
(:mod:`marsflap.components.actuator_loads`, ``actuator_mass``, ``battery_sizing``, ``structure_mass``,
``wing_mass``, ``mass_budget``) and that :class:`~marsflap.groups.mission_sizing.MissionSizing` closes
with a Newton loop on the gross mass.  Each function returns values and, where a component needs
them, their partial derivatives.

Actuator loads per wing and axis (flap phi, pitch alpha)
--------------------------------------------------------
The inertial histories are those of :mod:`marsflap.physics.inertial_power` (eq. 3-4, 15):
M_in(t) = I phi_ddot, p_in(t) = phi_dot I phi_ddot with I_phi = m_w R^2/4, I_alpha = m_w c_root^2/4.
For the waveforms of eq. 3-4 every peak and mean is a monomial in the kinematic parameters times a
shape constant that depends on (kappa, delta, A) only::

    max|M_in,flap| = I_phi Phi f^2 C_M      max|p_in,flap| = I_phi Phi^2 f^3 C_P
    max|phi_dot|   = Phi f C_V              <Xi(-p_in,flap)> = I_phi Phi^2 f^3 C_N

(the pitch axis the same with Phi -> 1, the amplitude A being part of the pitch shape).  The shape
constants are taken from the casadi histories on the same sample grid as the power means
(:func:`waveform_factors`); the peaks are sample maxima (O(N^-2) below the true peak, < 1e-5 at 1000
samples per period).

Aerodynamic part (an ESTIMATE): the sizing model knows the aerodynamic power only as the cycle mean of
its positive part, <Xi(p_aero)> = C_P 0.5 rho U_ref^3 S (the C_P surrogates).  Its time history is
taken as quasi-steady: drag-like moment M_aero ~ |phi_dot| phi_dot (Ellington 1984, Sane & Dickinson
2002 quasi-steady translational force, proportional to the square of the wing speed), so
p_aero = C |phi_dot|^3 >= 0, whose peak is <p_aero> / C_3 with C_3 = <|phi_dot|^3>/max|phi_dot|^3 of
the same waveform, and whose peak moment is that peak power over max|phi_dot|.

Peak actuator load: the inertial peak lies at stroke reversal and the aerodynamic one at mid-stroke,
so the sum of the two peaks bounds the peak of the sum from above (a conservative sizing value):
M_peak = (1 - eta) max|M_in| + max|M_aero|,  P_peak = (1 - eta) max|p_in| + max|p_aero|.

Partially elastic wing: an elastic element in parallel with the actuator (a wing-root spring for the
flap axis, chordwise/hinge compliance for the pitch axis) carries the fraction eta of the inertial
torque history, eta = k_spring/(I omega^2) for a linear spring on a harmonic stroke.  The actuator then
supplies (1 - eta) M_in(t), and per cycle the element returns eta <Xi(-p_in)> of the negative inertial
work instead of the actuator absorbing it.  The mean positive shaft power per axis is

    P_shaft = <Xi(p_in)> - eta <Xi(-p_in)> + <Xi(p_aero)>,

with <Xi(-p_in)> = <Xi(p_in)> for a periodic motion (the kinetic energy returns to its start value;
:func:`waveform_factors` checks it on the histories).  eta = 0 is the paper's rigid wing (P_total,
eq. 18) and eta = 1 its idealised flexible wing (P_flexible, section 3.4).

Battery (eq. 21 inverted for a required flight time t): m_b = (P_shaft/eps + P_avionics) t /(S_b DoD).
"""

from functools import lru_cache

import numpy as np

from . import inertial_power as ip
from . import waveforms
from .power import BATTERY_SPECIFIC_ENERGY_DEFAULT, N_WINGS, wing_mass_partials

#: the mission design defaults, shared by ``explore.mission`` (solve_mission), ``explore.mission_optimise``
#: (minimise_gross_mass) and ``marsflap mission`` (one table, so they cannot disagree): the paper's showcase
#: wing (AR 4, k 0.2, section 3) and full elastic recovery of the negative inertial power (eta = 1, eq. 18)
MISSION_DEFAULTS = {"aspect_ratio": 4.0, "reduced_frequency": 0.2, "eta": 1.0, "actuator": "bldc-gearbox"}

#: axes with an actuator per wing
AXES = ("flap", "pitch")

# ---- defaults and their sources ------------------------------------------------------------------
#: usable depth of discharge of a lithium-polymer cell: Li-polymer cell makers rate cycle life at 100 %
#: DoD and state that in practice cells are recharged after using 70-80 % of their capacity
#: (Bestech Power, "Li-Polymer Battery Knowledge", https://www.bestechpower.com/News/lipolymerknowledge.html);
#: 0.8 is the upper end of that range.
DEPTH_OF_DISCHARGE_DEFAULT = 0.8
#: structure/fuselage mass as a fraction of the gross mass.  NOT SOURCED: no published mass breakdown of
#: a flapping-wing vehicle was reachable from this project (searched: mass breakdowns of the Nano
#: Hummingbird (Keennon et al. 2012), KUBeetle-S (Phan et al. 2019), DelFly Nimble (Karasek et al. 2018),
#: the Purdue hummingbird robot (Tu, Fei, Deng), COLIBRI (Roshanbin et al.); only their total masses, 19 g,
#: ~16-18 g, 28.2 g, 12 g, were found, not the frame's share).  Searched again (session 5; the stored copies
#: of web pages expose only their first part): R. J. Wood, "The first takeoff of a biologically inspired
#: at-scale robotic insect", IEEE T-RO 24(2), 2008 (abstract: "a 60 mg robotic insect"; the airframe,
#: actuator, transmission and airfoils are named but their masses are not in the readable part); the Nano
#: Hummingbird (only "a weight of 19 grams", Science 335:1433, 2012); DelFly Nimble; Ellington 1999, "The
#: novel aerodynamics of insect flight: applications to micro-air vehicles" (not found).  The seed paper
#: itself gives no value: Pohly et al. 2021 section 2.1 "make no consideration for the actuator dynamics,
#: vehicle structures, or their imposed masses" and count structures in the non-battery "payload" (section
#: 3.4).  0.15 is an engineering placeholder and an input: set it from a real design.
STRUCTURE_FRACTION_DEFAULT = 0.15
#: avionics (flight computer, IMU, radio) fixed mass, kg: the Lisa/S autopilot of the TU Delft MAV Lab,
#: 1.9 g on a 2 x 2 cm board, "everything required to fly a micro aerial vehicle without human interaction"
#: (B. Remes in Techworld, "Researchers create world's smallest open source drone autopilot",
#: https://www.techworld.com/news/apps-wearables/researchers-create-worlds-smallest-open-source-drone-3466394/).
#: For comparison BOLT's processor + radio + accelerometer package is 1 g (K. Peterson and R. S. Fearing,
#: "Experimental dynamics of wing assisted running for a bipedal ornithopter", IEEE/RSJ IROS 2011, abstract).
AVIONICS_MASS_DEFAULT = 0.0019
#: avionics electrical power, W (0: not modelled by default, an input)
AVIONICS_POWER_DEFAULT = 0.0
#: PET (Mylar) film density, kg/m^3: DuPont Teijin Films Mylar MDA data sheet (MatWeb), 1.39 g/cc,
#: ASTM D1505; the Mylar "Physical-Thermal Properties" bulletin gives 1.390 g/cm^3.
MYLAR_DENSITY = 1390.0
#: thickness of 200-gauge Mylar MDA film, m (same data sheet: 50.8 microns)
MYLAR_200_GAUGE_THICKNESS = 50.8e-6
#: wing areal density (mass per planform area of ONE wing), kg/m^2, for wing_mass_model='areal':
#: a 200-gauge Mylar membrane, 1390 kg/m^3 x 50.8e-6 m = 0.0706 kg/m^2.  PARTLY SOURCED: the film density
#: and gauge are data-sheet values, but the choice of gauge is this project's and the spars/veins are not
#: included (a lower bound for a real wing); the default wing model is the paper's 2.7 % fraction.
WING_AREAL_DENSITY_DEFAULT = MYLAR_DENSITY * MYLAR_200_GAUGE_THICKNESS

#: Orbray (formerly Namiki Precision Jewel) BMS10-1003 brushless DC motor, 10 mm, Hall sensors, data sheet
#: (https://orbray.com/en/product/dccorelessmotor/brushless_ca_bms10-10.html): rated voltage 4 V, no-load
#: speed 35 500 rpm, stall torque 0.94 mNm, output power 0.9 W, max. efficiency 39 %, weight 4.5 g.
#: Check of the output power: tau_stall omega_0 / 4 = 0.94e-3 N m x 3717.6 rad/s / 4 = 0.874 W ~ 0.9 W.
ORBRAY_BMS10_1003 = {"output_power_W": 0.9, "mass_kg": 4.5e-3, "stall_torque_Nm": 0.94e-3,
                     "no_load_rpm": 35500.0, "max_efficiency": 0.39}
#: efficiency of one planetary gear stage: Citizen Micro, "Gearheads" technical note
#: (https://mic.citizen.co.jp/cms/micro/web/english/tec06.html): "for each meshing of one stage, an
#: efficiency of 81 % for planetary gears and 90 % for spur gears is used in calculation".
PLANETARY_STAGE_EFFICIENCY = 0.81

#: PZT bimorph energy density, J/kg: (1/2) F_blocked delta_free / mass at 1.67 V/um ('A streamlined
#: fabrication process for high energy density piezoelectric bending actuators', 2021).  For comparison
#: R. J. Wood, E. Steltz and R. S. Fearing, "Optimal energy density piezoelectric bending actuators", Sens.
#: Actuators A 119 (2005) 476-488, abstract: "we have fabricated 12 mg PZT bimorph actuators with greater
#: than 2 J kg-1 energy density", so 1.2 J/kg is on the conservative side of the published values.
PZT_BIMORPH_ENERGY_DENSITY = 1.2
#: flapping frequency (Hz) and stroke amplitude (rad) at which the piezo class's power and torque are quoted
PZT_REFERENCE_FREQUENCY = 20.0
PZT_REFERENCE_STROKE = 0.5

#: Actuator classes: specific power (W/kg, peak mechanical output per actuator mass), torque density
#: (N m/kg at the wing root, after the class's transmission), drive efficiency (electrical to mechanical).
#: Every number carries its source; where none was found in the references this project could consult,
#: the entry says NOT SOURCED and what was searched (see README "Mission sizing").
ACTUATOR_CLASSES = {
    "bldc-gearbox": {
        "label": "brushless DC motor (Orbray BMS10-1003) + one planetary stage + crank",
        "specific_power": ORBRAY_BMS10_1003["output_power_W"] / ORBRAY_BMS10_1003["mass_kg"],   # 200 W/kg
        "torque_density": 10.0,
        "efficiency": ORBRAY_BMS10_1003["max_efficiency"] * PLANETARY_STAGE_EFFICIENCY,       # 0.316
        "sources": {
            "specific_power": "Orbray BMS10-1003 brushless motor data sheet: output power 0.9 W (= tau_stall "
                              "omega_0/4 = 0.874 W from its 0.94 mNm and 35 500 rpm), weight 4.5 g -> "
                              "0.9/0.0045 = 200 W/kg.  Motor alone: a gearhead adds mass and loses 19 % per "
                              "planetary stage, so this is an UPPER bound for motor + gearhead",
            "torque_density": "NOT SOURCED: 10 N m/kg placeholder at the wing root after a gearhead.  The motor "
                              "shaft gives 0.94 mNm / 4.5 g = 0.21 N m/kg at stall; the gearhead mass that a "
                              "ratio of ~50 needs was not found (searched: Orbray SPG10/SSG10, maxon GP 4 C / "
                              "GP 13, Faulhaber 06/1 gearhead data; maxon GP 4 C gives 0.002-0.015 N m output, "
                              "its mass not available here; session 5: the stored maxon catalogues 2012/13 to "
                              "2018/19 expose only their contents pages, which list 'GP 4 C 4 mm, 0.002-0.015 "
                              "Nm' without a mass, and no Orbray gearhead page was found)",
            "efficiency": "Orbray BMS10-1003 max. efficiency 39 % x one planetary stage 81 % (Citizen Micro "
                          "gearhead note) = 0.316 at the motor's best point.  For scale: the larger maxon EC 13 "
                          "(13 mm, 6 W, order no. 305190) data sheet gives max. efficiency 63 %",
        },
    },
    "brushed-dc-gearmotor": {
        "label": "brushed DC micro gearmotor, off the shelf (Pololu micro metal gearmotor)",
        "specific_power": 116.0,
        "torque_density": 9.8,
        "efficiency": 0.33,
        "sources": {
            "specific_power": "Pololu 75:1 Micro Metal Gearmotor HPCB 12V (pololu.com/product/5215): no-load "
                              "450 rpm, extrapolated stall torque 1.0 kg cm; approximate weight 10 g (Pololu "
                              "Micro Metal Gearmotors data sheet, Rev 4.1, 2019).  Peak power of a DC motor "
                              "tau_stall omega_0/4 = 1.16 W -> 116 W/kg",
            "torque_density": "same gearmotor: stall torque 1.0 kg cm = 0.098 N m over 10 g -> 9.8 N m/kg",
            "efficiency": "Pololu data sheet, LP 6V 29.86:1 at maximum efficiency: 0.22 W out of 6 V x 0.11 A "
                          "-> 33 %",
        },
    },
    "piezo-bimorph": {
        "label": "PZT bimorph with flexure transmission (RoboBee/MFI type)",
        "specific_power": 2.0 * PZT_REFERENCE_FREQUENCY * PZT_BIMORPH_ENERGY_DENSITY,          # 48 W/kg
        "torque_density": 2.0 * PZT_BIMORPH_ENERGY_DENSITY / PZT_REFERENCE_STROKE,            # 4.8 N m/kg
        "efficiency": 0.3,
        "sources": {
            "energy_density": "PZT bimorphs: energy density ~1.2 J/kg = (1/2) F_blocked delta_free / mass at "
                              "1.67 V/um ('A streamlined fabrication process for high energy density "
                              "piezoelectric bending actuators', 2021); Wood, Steltz & Fearing 2005 (Sens. "
                              "Actuators A 119:476-488, abstract) report 'greater than 2 J kg-1' for 12 mg "
                              "PZT bimorphs, so 1.2 J/kg is conservative",
            "specific_power": "from that energy density E_d: two strokes per cycle, P/m ~ 2 f E_d = 48 W/kg at "
                              "f = 20 Hz (the Mars designs flap at 15-70 Hz: 36-170 W/kg)",
            "torque_density": "from E_d with a transmission matched to the stroke (Phi = T delta_free, "
                              "M_blocked = F_blocked/T): M/m = 2 E_d/Phi = 4.8 N m/kg at Phi = 0.5 rad",
            "efficiency": "NOT SOURCED: 30 % placeholder for actuator, flexure and high-voltage drive together.  "
                          "Only the drive part was found: a 345 mg flyback + half-bridge piezo driver for "
                          "FWMAVs reaches a maximum conversion efficiency of 64.5 % at up to 500 mW "
                          "(Int. J. Adv. Robotic Systems 2019, doi:10.1177/1729881419851710, abstract), so "
                          "0.3 implies 47 % for actuator + flexure; searched: Karpelson, Wei & Wood 2008 "
                          "(ICRA, 'A review of actuation and power electronics options for flapping-wing "
                          "robotic insects'; not found in the stored pages) and 2012 (Sens. Actuators A "
                          "176:78-89, 'Driving high voltage piezoelectric actuators in microrobotic "
                          "applications'; its abstract gives no number); Karpelson, Wei & Wood, "
                          "'Milligram-scale high-voltage power electronics for piezoelectric microrobots' "
                          "(abstract: piezo actuators 'can achieve high efficiency and power density', but "
                          "'a low electromechanical coupling factor ... necessitates the recovery of unused "
                          "electrical energy'; no number); Steltz et al., 'Power electronics design choice "
                          "for piezoelectric microrobots' (abstract, no number); Jafferis et al. 2016, "
                          "multilayer piezo bending actuators for 'optimum power density and efficiency' "
                          "(not found)",
        },
    },
    "em-resonant": {
        "label": "electromagnetic resonant (voice-coil) direct drive",
        "specific_power": 200.0,
        "torque_density": 2.0,
        "efficiency": 0.5,
        "sources": {
            "efficiency": "NOT SOURCED: 50 % placeholder (Energies 2020, 13(5), 1075, 'Energy efficiency "
                          "of linear electromagnetic actuators for flapping wing micro aerial vehicles', "
                          "abstract: tuning the natural frequency cut the input power to 13 % of the untuned "
                          "value; no absolute efficiency given there)",
            "specific_power": "NOT SOURCED: 200 W/kg placeholder (searched: Roll, Cheng & Deng, IEEE T-RO, "
                              "electromagnetic actuator for high-frequency FWMAVs; Campolo et al., 'Can DC "
                              "motors directly drive flapping wings at high frequency and large wing strokes?'; "
                              "Aerospace 2023, 10(3), 259, self-lifting EM actuators of 3.07 g combined, no "
                              "power given in its abstract; session 5, not found in the stored pages: Roll, Cheng "
                              "& Deng, 'Design, fabrication, and experiments of an electromagnetic actuator for "
                              "flapping wing micro air vehicles'; Bolsman, Goosen & van Keulen 2009, resonant "
                              "wing actuation; Baek & Fearing, 'Efficient resonant drive of flapping-wing "
                              "robots')",
            "torque_density": "NOT SOURCED: 2 N m/kg placeholder (same searches)",
        },
    },
}


def actuator_class(name):
    """The parameters of an actuator class; ValueError naming the allowed classes otherwise."""
    if name not in ACTUATOR_CLASSES:
        raise ValueError(f"actuator = {name!r} is unknown; allowed: {', '.join(ACTUATOR_CLASSES)}")
    return ACTUATOR_CLASSES[name]


# ---- mass items and the budget closure -----------------------------------------------------------
# Each returns (values, partials[output][input]), inputs named as the arguments (the marsflap variables).

def structure_mass(mass, structure_fraction):
    """Structure and fuselage mass m_structure = structure_fraction m (kg; the fraction is NOT sourced,
    see :data:`STRUCTURE_FRACTION_DEFAULT`), with its partials."""
    return ({"m_structure": structure_fraction * mass},
            {"m_structure": {"mass": structure_fraction, "structure_fraction": mass}})


def wings_mass_fraction(mass, wing_mass_fraction):
    """Mass of both wings as the paper's fraction of the vehicle mass (Pohly et al. 2021 section 3.4,
    2.7 % from insect data): m_wings = N_WINGS m_w = wing_mass_fraction m (kg), with its partials;
    the one-wing mass m_w is :func:`marsflap.physics.power.wing_mass`."""
    one, d_one = wing_mass_partials(mass, wing_mass_fraction)
    return ({"m_wings": N_WINGS * one["m_w"]},
            {"m_wings": {v: N_WINGS * d for v, d in d_one["m_w"].items()}})


def wings_mass_areal(mass, S, wing_areal_density):
    """Mass of both wings from an areal density (:data:`WING_AREAL_DENSITY_DEFAULT`, NOT sourced):
    m_wings = N_WINGS areal_density S (kg) and its share of the vehicle mass,
    wing_mass_fraction_areal = m_wings/mass, with their partials."""
    mw = N_WINGS * wing_areal_density * S
    return ({"m_wings": mw, "wing_mass_fraction_areal": mw / mass},
            {"m_wings": {"S": N_WINGS * wing_areal_density, "wing_areal_density": N_WINGS * S},
             "wing_mass_fraction_areal": {"S": N_WINGS * wing_areal_density / mass,
                                          "wing_areal_density": N_WINGS * S / mass,
                                          "mass": -N_WINGS * wing_areal_density * S / mass ** 2}})


def mass_closure(mass_required, mass):
    """Closure of the mass budget (the mass spiral's fixed point), normalised by the gross mass like the
    lift balance of eq. 1: mass_closure = mass_required/mass - 1 (zero for a closed budget), with its
    partials."""
    return ({"mass_closure": mass_required / mass - 1.0},
            {"mass_closure": {"mass_required": 1.0 / mass, "mass": -mass_required / mass ** 2}})


# ---- shape constants of the waveforms -----------------------------------------------------------
@lru_cache(maxsize=None)
def waveform_factors(kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                     A=waveforms.PITCH_AMPLITUDE_DEFAULT, samples_per_period=ip.SAMPLES_PER_PERIOD):
    """Shape constants of the eq. 3-4 histories (see the module docstring), from casadi.

    Returns ``{axis: {"C_M", "C_P", "C_V", "C_N", "C_Ppos", "C_3"}}`` for axis flap and pitch:
    flap with f = Phi = 1 (so values scale with Phi f^2, Phi^2 f^3, Phi f), pitch with f = 1 and the
    given A.  C_N (mean negative part) and C_Ppos (mean positive part) of p/I are equal to round-off
    for periodic motion."""
    ip.check_parameters(ValueError, kappa=kappa, delta=delta, A=A)
    fun = ip.waveform_function()
    n = int(samples_per_period)
    tau = np.arange(n) / n                                     # one period, f = 1 Hz
    wf = fun.map(n)
    ones = np.ones((1, n))
    _, dphi, ddphi, _, dalpha, ddalpha = (np.asarray(x).ravel() for x in
                                          wf(tau[None, :], ones, ones, kappa * ones, delta * ones, A * ones))
    out = {}
    for axis, v, a in (("flap", dphi, ddphi), ("pitch", dalpha, ddalpha)):
        p = v * a
        vmax = np.max(np.abs(v))
        out[axis] = {"C_M": float(np.max(np.abs(a))), "C_P": float(np.max(np.abs(p))), "C_V": float(vmax),
                     "C_N": float(np.mean(np.maximum(-p, 0.0))), "C_Ppos": float(np.mean(np.maximum(p, 0.0))),
                     "C_3": float(np.mean(np.abs(v) ** 3) / vmax ** 3)}
    return out


# ---- actuator loads ---------------------------------------------------------------------------------
#: names of the per-wing, per-axis load outputs
LOAD_OUTPUTS = ("M_peak", "P_peak", "P_shaft", "P_recovered")


def actuator_loads(m_w, R, c_root, f, Phi, P_inertial_flap, P_inertial_pitch, P_aero_flap, P_aero_pitch,
                   eta_flap, eta_pitch, factors):
    """Peak torque, peak power, mean shaft power and recovered power of the flap and pitch actuator of
    ONE wing (module docstring).  ``P_*`` are the per-wing cycle-mean positive powers of
    :class:`~marsflap.components.flapping_power.FlappingPower` (W); ``factors`` from
    :func:`waveform_factors`.

    Returns ``(values, partials)``: values[f"{name}_{axis}"] for name in :data:`LOAD_OUTPUTS`, the
    vehicle totals (both wings, both axes) P_shaft = N_WINGS (P_shaft_flap + P_shaft_pitch) and
    P_recovered likewise, and partials[output][input] (arrays), inputs named as the arguments."""
    vals, d = {}, {}
    I = {"flap": m_w * R ** 2 / 4.0, "pitch": m_w * c_root ** 2 / 4.0}
    dI = {"flap": {"m_w": R ** 2 / 4.0, "R": m_w * R / 2.0},
          "pitch": {"m_w": c_root ** 2 / 4.0, "c_root": m_w * c_root / 2.0}}
    P_in = {"flap": P_inertial_flap, "pitch": P_inertial_pitch}
    P_ae = {"flap": P_aero_flap, "pitch": P_aero_pitch}
    eta = {"flap": eta_flap, "pitch": eta_pitch}
    one = np.ones_like(np.real(f))
    for axis in AXES:
        c = factors[axis]
        amp = Phi if axis == "flap" else one               # the pitch amplitude is in the shape
        d_amp = {"Phi": one} if axis == "flap" else {}
        # inertial peaks and mean negative power: monomials I amp^a f^b C
        M_in = I[axis] * amp * f ** 2 * c["C_M"]
        Pk_in = I[axis] * amp ** 2 * f ** 3 * c["C_P"]
        P_neg = I[axis] * amp ** 2 * f ** 3 * c["C_N"]
        dM_in = {k: v * amp * f ** 2 * c["C_M"] for k, v in dI[axis].items()}
        dPk_in = {k: v * amp ** 2 * f ** 3 * c["C_P"] for k, v in dI[axis].items()}
        dP_neg = {k: v * amp ** 2 * f ** 3 * c["C_N"] for k, v in dI[axis].items()}
        dM_in["f"] = 2.0 * M_in / f
        dPk_in["f"] = 3.0 * Pk_in / f
        dP_neg["f"] = 3.0 * P_neg / f
        for k in d_amp:
            dM_in[k] = M_in / amp
            dPk_in[k] = 2.0 * Pk_in / amp
            dP_neg[k] = 2.0 * P_neg / amp
        # aerodynamic peaks (quasi-steady estimate)
        pa = "P_aero_" + axis
        Pk_ae = P_ae[axis] / c["C_3"]
        w_pk = amp * f * c["C_V"]
        M_ae = Pk_ae / w_pk
        dPk_ae = {pa: one / c["C_3"]}
        dM_ae = {pa: one / (c["C_3"] * w_pk), "f": -M_ae / f}
        for k in d_amp:
            dM_ae[k] = -M_ae / amp
        e = eta[axis]
        en = "eta_" + axis
        # combined
        M = (1.0 - e) * M_in + M_ae
        P = (1.0 - e) * Pk_in + Pk_ae
        P_shaft = P_in[axis] - e * P_neg + P_ae[axis]
        P_rec = e * P_neg
        vals[f"M_peak_{axis}"], vals[f"P_peak_{axis}"] = M, P
        vals[f"P_shaft_{axis}"], vals[f"P_recovered_{axis}"] = P_shaft, P_rec
        dM = {k: (1.0 - e) * v for k, v in dM_in.items()}
        for k, v in dM_ae.items():
            dM[k] = dM.get(k, 0.0) + v
        dM[en] = -M_in
        dP = {k: (1.0 - e) * v for k, v in dPk_in.items()}
        for k, v in dPk_ae.items():
            dP[k] = dP.get(k, 0.0) + v
        dP[en] = -Pk_in
        dS = {k: -e * v for k, v in dP_neg.items()}
        dS["P_inertial_" + axis] = one
        dS[pa] = one
        dS[en] = -P_neg
        dR = {k: e * v for k, v in dP_neg.items()}
        dR[en] = P_neg
        d[f"M_peak_{axis}"], d[f"P_peak_{axis}"] = dM, dP
        d[f"P_shaft_{axis}"], d[f"P_recovered_{axis}"] = dS, dR
    for tot in ("P_shaft", "P_recovered"):
        flap, pitch = f"{tot}_flap", f"{tot}_pitch"
        vals[tot] = N_WINGS * (vals[flap] + vals[pitch])
        d[tot] = {k: N_WINGS * (d[flap].get(k, 0.0) + d[pitch].get(k, 0.0)) for k in {*d[flap], *d[pitch]}}
    return vals, d


def vehicle_actuator_mass(m_actuator, d_actuator):
    """Mass of all actuators of the vehicle, N_WINGS times the sum over the actuated axes of the mass of
    one actuator, and its partials, from the per-axis ``{axis: mass}`` and ``{axis: partials}`` of
    :func:`actuator_mass` (whose inputs P_peak, M_peak are named f"P_peak_{axis}", f"M_peak_{axis}"
    here).  Returns ``(m_actuators, {input: partial})``."""
    total, d = 0.0, {}
    for axis, m in m_actuator.items():
        total = total + m
        for k, v in d_actuator[axis].items():
            key = f"{k}_{axis}" if k in ("P_peak", "M_peak") else k
            d[key] = d.get(key, 0.0) + N_WINGS * v
    return N_WINGS * total, d


def actuator_mass(P_peak, M_peak, specific_power, torque_density):
    """Mass of one actuator sized by its peak power and peak torque, m = max(P/p_s, M/tau_s) (kg),
    the larger requirement governing.  Returns (mass, partials, power_limited) with partials over
    P_peak, M_peak, specific_power, torque_density (the derivative of the governing branch)."""
    m_P = P_peak / specific_power
    m_M = M_peak / torque_density
    power_limited = np.real(m_P) >= np.real(m_M)
    mass = np.where(power_limited, m_P, m_M)
    z = np.zeros_like(np.real(m_P))
    d = {"P_peak": np.where(power_limited, 1.0 / specific_power, z),
         "specific_power": np.where(power_limited, -m_P / specific_power, z),
         "M_peak": np.where(power_limited, z, 1.0 / torque_density),
         "torque_density": np.where(power_limited, z, -m_M / torque_density)}
    return mass, d, power_limited


def battery_mass(P_shaft, efficiency, P_avionics, flight_time, specific_energy, depth_of_discharge):
    """Battery for a required hover time, eq. 21 inverted with a usable depth of discharge:
    P_el = P_shaft/eps + P_avionics, E = P_el t, m_b = E/(S_b DoD).  Returns (P_el, E, m_b, partials)."""
    P_el = P_shaft / efficiency + P_avionics
    E = P_el * flight_time
    denom = specific_energy * depth_of_discharge
    m_b = E / denom
    d = {
        "P_electric": {"P_shaft": 1.0 / efficiency, "efficiency": -P_shaft / efficiency ** 2,
                       "P_avionics": np.ones_like(np.real(P_el))},
        "battery_energy": {"P_shaft": flight_time / efficiency, "efficiency": -P_shaft * flight_time / efficiency ** 2,
                           "P_avionics": flight_time, "flight_time": P_el},
        "m_battery": {"P_shaft": flight_time / (efficiency * denom),
                      "efficiency": -P_shaft * flight_time / (efficiency ** 2 * denom),
                      "P_avionics": flight_time / denom, "flight_time": P_el / denom,
                      "specific_energy": -m_b / specific_energy,
                      "depth_of_discharge": -m_b / depth_of_discharge},
    }
    return P_el, E, m_b, d
