"""The one table of marsflap's public variables (Aviary's variable metadata is the model).

Each :class:`Variable` holds a promoted name, the units the model declares it in (None:
dimensionless), its description, the default of an input left unset (None for a computed
quantity, whose component gives its own initial guess), the allowed range of an input, the units
it is reported in (``size_design``, the DOE columns, the CLI) and the key of the ``marsflap size``
JSON record.  Everything that names one of these variables reads it here:

* the components declare them with :func:`add_input` / :func:`add_output` (units, description,
  default; ``tests/components/test_variable_table.py`` checks every component against the table);
* :data:`marsflap.explore.sizing.SIZING_OUTPUTS`, ``explore.doe.SIZING_COLUMNS``/``POWER_COLUMNS``,
  ``groups.hover_vehicle.POWER_REPORT_KEYS``, ``cli_size.SIZE_KEYS``, ``problems.INPUT_UNITS`` and
  ``groups.mission_budget.MISSION_INPUTS`` are built with :func:`report_units` / :func:`report_keys`
  / :func:`units_of`;
* the range checks: :func:`check` (a value against its variable's range) and
  :func:`check_entering` (in a component: each value once, where it enters the model).

Each range is checked once, where the value enters: a component lists the table inputs it checks
(``checked_inputs``) and :func:`check_entering` checks one of them only if the component is the first
such component, in execution order, that reads the value (the same source): in a HoverVehicle the
mass is checked by LiftWeightBalance, not again by FlappingPower and BatteryEndurance, while each of
them used alone still checks it.  A group that checks values itself before its components run lists
them in its own ``checked_inputs`` and its components leave them alone (MissionSizing checks the
mission inputs where they enter, in the feasibility scan that starts its solve).  A bad value raises :class:`InputRangeError`, an
``om.AnalysisError`` (inside a run: a DOE records the case as failed) that is also a ``ValueError``
(what set-up code and :func:`marsflap.explore.sizing.size_design` callers catch).
"""

from dataclasses import dataclass

import numpy as np
import openmdao.api as om

from ._openmdao_compat import check_cache, input_sources, root_model
from .physics.mass_budget import (AVIONICS_MASS_DEFAULT, AVIONICS_POWER_DEFAULT, DEPTH_OF_DISCHARGE_DEFAULT,
                                  STRUCTURE_FRACTION_DEFAULT, WING_AREAL_DENSITY_DEFAULT)
from .physics.power import BATTERY_SPECIFIC_ENERGY_DEFAULT, EFFICIENCY_DEFAULT, WING_MASS_FRACTION_DEFAULT
from .physics.validation import INCLUSIVE_BOUND_RTOL, check_range

_SAME = object()


class InputRangeError(om.AnalysisError, ValueError):
    """A value outside its variable's allowed range (or not finite); the message names the
    variable, the value, the node and the allowed range.

    ``str()`` is that message alone: OpenMDAO prefixes an error raised in a component's ``compute``
    with the component's path (in ``args[0]``, kept there), which names model internals, not what
    the user gave."""

    def __init__(self, message):
        super().__init__(message)
        self.message = message

    def __str__(self):
        return self.message


@dataclass(frozen=True)
class Variable:
    """One row of the table (see the module docstring)."""

    name: str
    units: object
    desc: str
    default: object = None
    low: object = None
    high: object = None
    low_inclusive: bool = True
    high_inclusive: bool = True
    report: object = _SAME
    key: object = None

    @property
    def report_units(self):
        """Units in which size_design, the DOE and the CLI report the variable (None: dimensionless)."""
        return self.units if self.report is _SAME else self.report

    @property
    def has_range(self):
        return self.low is not None or self.high is not None

    def contains(self, value):
        """Boolean array: where ``value`` is finite and inside the range (what :meth:`check` accepts)."""
        v = np.real(np.atleast_1d(np.asarray(value)))
        ok = np.isfinite(v)
        if self.low is not None:
            ok &= (v >= self.low - INCLUSIVE_BOUND_RTOL * abs(self.low)) if self.low_inclusive else (v > self.low)
        if self.high is not None:
            ok &= (v <= self.high + INCLUSIVE_BOUND_RTOL * abs(self.high)) if self.high_inclusive else (v < self.high)
        return ok

    def check(self, value, error=InputRangeError):
        """Raise ``error`` unless every entry of ``value`` (in :attr:`units`) is finite and in range."""
        check_range(self.name, value, self.low, self.high, self.low_inclusive, self.high_inclusive,
                    error=error, units=self.units or "")


def _v(name, units, desc, default=None, range_=None, report=_SAME, key=None):
    """A Variable; ``range_``: (low, high) or (low, high, low inclusive, high inclusive)."""
    low, high, lo_inc, hi_inc = (tuple(range_) + (True, True))[:4] if range_ else (None, None, True, True)
    return Variable(name, units, desc, default, low, high, lo_inc, hi_inc, report, key)


_OPEN, _CLOSED_OPEN, _OPEN_CLOSED = (False, False), (True, False), (False, True)
_POSITIVE, _NON_NEGATIVE = (0.0, None, *_OPEN_CLOSED), (0.0, None)

#: the table: promoted name -> Variable
VARIABLES = {v.name: v for v in (
    # ---- design inputs ----------------------------------------------------------------------------
    # mass: 1 mg to 1 t.  At M_max 0.1, AR 4, k 0.2 on Mars that is Re ~ 10 to ~ 2.6e5 (R 2.7 mm to
    # 74 m); below ~ 1 mg the continuum, Re >= 10 flapping-wing regime the model describes is left, and
    # far below it the sizing solve breaks down numerically (1e-12 kg: the NS-trained model's Newton
    # solve does not converge; 1e-320 kg: m g underflows and the Jacobian is singular).  The
    # surrogates' training domain (Re 100-15 000, about 0.1 g-3 kg) is narrower and is checked
    # separately (``domain_check``).  aspect_ratio in (0, 20] and reduced_frequency in (0, 5] are the
    # physical ranges of a single flapping wing (Pohly et al. 2021 study AR 2-6, k 0.2-0.6).
    _v("mass", "kg", "gross vehicle mass m", 0.01, (1e-6, 1e3), key="mass_kg"),
    _v("aspect_ratio", None, "single-wing aspect ratio R^2/S", 4.0, (0.0, 20.0, *_OPEN_CLOSED)),
    _v("reduced_frequency", None, "reduced frequency k (the sizing input of eq. 13)", 0.2,
       (0.0, 5.0, *_OPEN_CLOSED)),
    _v("mach_max", None, "wing-tip Mach number limit of eq. 8 (0.1: insects fly well below compressibility)",
       0.1, (0.0, 1.0, *_OPEN)),
    _v("altitude", "m", "geometric altitude above the datum", 0.0),
    # pitch amplitude A and rotation shape delta of eq. 4 as inputs (issue 22; options kinematics_inputs):
    # the paper's 45 deg and 2 by default; the ranges are the five-input campaign box (A 25-65 deg,
    # delta 0.5-5), beyond which no surrogate is to be trained
    _v("pitch_amplitude", "rad", "pitch amplitude A of eq. 4 (the paper's 45 deg)", np.pi / 4.0,
       (np.radians(25.0), np.radians(65.0)), report="deg", key="pitch_amplitude_deg"),
    _v("delta", None, "pitch rotation shape delta of eq. 4 (0: sinusoid, large: square wave; the paper's 2)", 2.0,
       (0.5, 5.0), key="delta"),
    _v("battery_fraction", None, "battery mass fraction mu = m_b/m", 0.5, (0.0, 1.0), key="battery_fraction"),
    _v("specific_energy", "J/kg", "battery specific energy S_b", BATTERY_SPECIFIC_ENERGY_DEFAULT, _POSITIVE),
    _v("efficiency", None, "electrical-to-mechanical efficiency eps of actuators, transmission and drive",
       EFFICIENCY_DEFAULT, (0.0, 1.0, *_OPEN_CLOSED)),
    _v("wing_mass_fraction", None, "mass of both wings over the vehicle mass", WING_MASS_FRACTION_DEFAULT,
       (0.0, 1.0, *_OPEN)),
    _v("wing_areal_density", "kg/m**2", "wing mass per planform area", WING_AREAL_DENSITY_DEFAULT, _POSITIVE),
    # ---- mission inputs ---------------------------------------------------------------------------
    _v("m_payload", "kg", "payload mass", 1e-3, _NON_NEGATIVE),
    _v("m_avionics", "kg", "avionics mass (fixed)", AVIONICS_MASS_DEFAULT, _NON_NEGATIVE),
    _v("flight_time_required", "s", "required hover flight time", 600.0, _POSITIVE),
    _v("eta_flap", None, "fraction of the inertial flap torque carried by an elastic element (0 rigid, 1 the "
                         "paper's idealised flexible wing)", 0.0, (0.0, 1.0)),
    _v("eta_pitch", None, "fraction of the inertial pitch torque carried by an elastic element (0 rigid, 1 the "
                          "paper's idealised flexible wing)", 0.0, (0.0, 1.0)),
    _v("specific_power", "W/kg", "actuator peak specific power", None, _POSITIVE),
    _v("torque_density", "N*m/kg", "actuator torque per mass at the wing root", None, _POSITIVE),
    _v("depth_of_discharge", None, "usable fraction of the battery's rated energy", DEPTH_OF_DISCHARGE_DEFAULT,
       (0.0, 1.0, *_OPEN_CLOSED)),
    _v("structure_fraction", None, "structure and fuselage mass over the gross mass", STRUCTURE_FRACTION_DEFAULT,
       (0.0, 1.0, *_CLOSED_OPEN)),
    _v("P_avionics", "W", "avionics electrical power", AVIONICS_POWER_DEFAULT, _NON_NEGATIVE),
    # ---- sizing outputs (eq. 1, 8-14) -------------------------------------------------------------
    _v("Re", None, "Reynolds number U_ref c / nu", key="Re"),
    _v("CL", None, "cycle-mean lift coefficient of one wing on 0.5 rho U_ref^2 S", key="CL"),
    _v("CL_std", None, "ensemble spread (std) of CL, an uncertainty estimate", key="CL_std"),
    _v("c", "m", "mean chord S/R", key="c_m"),
    _v("R", "m", "single-wing span (root to tip)", key="R_m"),
    _v("S", "m**2", "planform area of one wing", key="S_m2"),
    _v("c_root", "m", "root chord of the quarter ellipse", key="c_root_m"),
    _v("R2", "m", "radius of the second moment of area"),
    _v("f", "Hz", "flapping frequency (eq. 14)", key="f_Hz"),
    _v("Phi", "rad", "flapping amplitude, half peak-to-peak (eq. 13)", report="deg", key="Phi_deg"),
    _v("U_ref", "m/s", "reference speed at R2 (eq. 9)", key="U_ref_m_s"),
    _v("U_tip", "m/s", "peak wing-tip speed (eq. 8)", key="U_tip_m_s"),
    _v("k_actual", None, "reduced frequency pi f c / U_ref of the sized design", key="k_actual"),
    _v("lift", "N", "cycle-mean lift of one wing at <CL> x CL_factor", key="lift_per_wing_N"),
    _v("rho", "kg/m**3", "air density", key="rho_kg_m3"),
    _v("mu", "Pa*s", "dynamic viscosity", key="mu_Pa_s"),
    _v("a", "m/s", "speed of sound"),
    _v("g", "m/s**2", "gravitational acceleration", key="g_m_s2"),
    _v("out_of_domain", None, "1 where the design lies outside the training domain of the surrogate model"),
    # ---- power and endurance (eq. 15-21) ----------------------------------------------------------
    _v("P_inertial", "W", "inertial power (flap + pitch), both wings", key="P_inertial_W"),
    _v("P_aero", "W", "aerodynamic power (flap + pitch), both wings", key="P_aero_W"),
    _v("P_total", "W", "mean power of the rigid-wing vehicle, both wings (eq. 16-18; the option power_model "
                       "says how the positive parts are taken)", key="P_total_W"),
    _v("P_specific", "W/kg", "specific power P_total/m of the rigid wing, eq. 19", key="P_specific_W_per_kg"),
    _v("P_flexible", "W", "mean power of the idealised flexible-wing vehicle (no inertial power, section 3.4)",
       key="P_flexible_W"),
    _v("P_flexible_specific", "W/kg", "specific power P_flexible/m of the idealised flexible wing, eq. 19",
       key="P_flexible_specific_W_per_kg"),
    _v("P_total_upper_bound", "W", "the four positive parts summed on the same histories, both wings",
       key="P_total_upper_bound_W"),
    _v("flight_time", "s", "hover flight time t_f, rigid wings (eq. 21)", report="min", key="flight_time_min"),
    _v("flight_time_flexible", "s", "hover flight time t_f, idealised flexible wings (eq. 21)", report="min",
       key="flight_time_flexible_min"),
    _v("payload", "kg", "payload m_p = (1 - mu) m: everything but the battery", key="payload_kg"),
    _v("battery_mass", "kg", "battery mass m_b = mu m"),
    _v("local_mach_max", None, "cycle-maximum Mach number of any wing point, flap and pitch velocity together",
       key="local_mach_max"),
    # ---- Navier-Stokes verification (section 2.3, Fig. 6) -------------------------------------------
    _v("CL_NS", None, "NS mean lift coefficient <L>/(0.5 rho U_ref^2 S), periods 2..n"),
    _v("L_NS", "N", "NS mean lift of one wing"),
    _v("lift_to_weight_NS", None, "NS lift-to-weight ratio 2<L>_NS/(m g)"),
    _v("CP_aero_flap_NS", None, "NS aerodynamic flap power coefficient <max(-M_phi dphi/dt,0)>/(0.5 rho U_ref^3 S), "
                                "one wing"),
    _v("CP_aero_pitch_NS", None, "NS aerodynamic pitch power coefficient <max(-M_alpha dalpha/dt,0)>/"
                                 "(0.5 rho U_ref^3 S), one wing"),
    _v("CP_aero_NS", None, "sum of the positive flap and pitch power coefficients (eq. 18)"),
    _v("P_aero_NS", "W", "NS mean positive aerodynamic power of one wing (eq. 16-18)"),
    _v("cycle_change_CL_NS", None, "relative change of the period-mean CL from the last period but one to the last "
                                   "(convergence measure)"),
    _v("CL_diff_pct", None, "(CL_NS - CL)/CL_NS x 100, the paper's eq. 7"),
)}


def variable(name):
    """The :class:`Variable` ``name`` (a KeyError naming the table otherwise)."""
    try:
        return VARIABLES[name]
    except KeyError:
        raise KeyError(f"{name!r} is not in the variable table (marsflap.variables.VARIABLES)") from None


def units_of(names):
    """{name: units the model declares} of ``names``, in their order."""
    return {n: variable(n).units for n in names}


def report_units(names):
    """{name: report units} of ``names``, in their order."""
    return {n: variable(n).report_units for n in names}


def report_keys(names):
    """{record key: (name, report units)} of ``names``, in their order (each must have a key)."""
    return {variable(n).key: (n, variable(n).report_units) for n in names}


def _declare(method, comp, name, n, val, desc_suffix, kwargs):
    var = variable(name)
    if val is None:
        if var.default is None:
            raise ValueError(f"{name} has no default in the variable table: give {type(comp).__name__} a val")
        val = var.default
    desc = var.desc + (f" [{desc_suffix}]" if desc_suffix else "")
    shape = kwargs.pop("shape", None)
    value = np.asarray(val, float) * np.ones(shape if shape is not None else n)
    getattr(comp, method)(name, val=value, units=var.units, desc=desc, **kwargs)


def add_input(comp, name, n, val=None, desc_suffix=None, **kwargs):
    """``comp.add_input(name, ...)`` with the table's units and description, of size ``n`` (or
    ``shape``), valued ``val`` (default: the table's default)."""
    _declare("add_input", comp, name, n, val, desc_suffix, kwargs)


def add_output(comp, name, n, val, desc_suffix=None, **kwargs):
    """``comp.add_output(name, ...)`` with the table's units and description; ``val`` is the initial
    value (an output has no default in the table); ``desc_suffix``: e.g. the surrogate model's label."""
    _declare("add_output", comp, name, n, val, desc_suffix, kwargs)


def check(name, value, error=InputRangeError):
    """Raise ``error`` unless ``value`` (in the table's units) is finite and in ``name``'s range."""
    variable(name).check(value, error)


def check_values(values, error=InputRangeError):
    """:func:`check` every entry of {name: value} that the table gives a range (in the table's order)."""
    for name, var in VARIABLES.items():
        if name in values and var.has_range:
            var.check(values[name], error)


def check_entering(comp, inputs):
    """Check the inputs ``comp.checked_inputs`` of a set-up component: each one against its range in
    the table, but only where ``comp`` is the first component (in execution order) with that input in
    its ``checked_inputs`` that reads the value (the same source).  Call at the start of ``compute``,
    ``apply_nonlinear`` and ``guess_nonlinear``."""
    for name in _own_checks(comp):
        VARIABLES[name].check(inputs[name])


def _own_checks(comp):
    cache = check_cache(comp)
    if "owners" not in cache:
        owners, claims = {}, {}
        # a group that checks values itself before its components run (MissionSizing, in
        # guess_nonlinear) lists them in its checked_inputs: its own components leave them alone
        for g in root_model(comp).system_iter(recurse=True, include_self=True, typ=om.Group):
            for name in getattr(g, "checked_inputs", ()):
                claims.setdefault(g.get_source(name), []).append(g.pathname + "." if g.pathname else "")
        for c, rel_name, source in input_sources(comp):
            if rel_name in getattr(c, "checked_inputs", ()) and source not in owners:
                if not any(c.pathname.startswith(prefix) for prefix in claims.get(source, ())):
                    owners[source] = (c.pathname, rel_name)
        cache["owners"] = owners
    if comp.pathname not in cache:
        own = set(cache["owners"].values())
        cache[comp.pathname] = tuple(n for n in getattr(comp, "checked_inputs", ()) if (comp.pathname, n) in own)
    return cache[comp.pathname]
