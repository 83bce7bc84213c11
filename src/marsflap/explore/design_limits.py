"""The limits of a design: the defaults of the insect regime, the stroke and the tip Mach number, the
surrogate's training domain, the designer's constraints (Re, Phi, the local Mach number, the span, the
flapping frequency) as added to a model, and which of them bind at a point (:func:`active_limits`,
described by :data:`LIMIT_LABELS`).

Used by the design optimisation (:mod:`marsflap.explore.optimise`), its grid check
(:mod:`marsflap.explore.grid_check`) and the mission optimisation (:mod:`marsflap.explore.mission_optimise`).
"""

import numpy as np

from ..surrogate import registry

#: insect-regime upper limit of Re (Pohly et al. 2021, section 3.1: insects fly below ~10^4)
RE_MAX_DEFAULT = 1.0e4
PHI_MAX_DEG_DEFAULT = 90.0
#: the paper's tip Mach limit (eq. 8): its equality, and the default upper bound of a free tip Mach number
MACH_LIMIT_DEFAULT = 0.1
#: lower bound of a free tip Mach number (a numerical floor, no physical limit: with no span or frequency
#: limit the power keeps falling with the tip speed and the optimum sits here, reported as binding)
MACH_MIN_DEFAULT = 0.02
#: a constraint or bound counts as active (binding) within this fraction of its limit (of the range for
#: a design variable's bounds)
ACTIVE_RTOL = 1e-4


def training_domain(surrogate="default", k_convention="paper"):
    """The (AR, k, Re) box the <CL> network was trained on, k in the sizing form ``k_convention``."""
    return registry.training_domain(surrogate, "CL", k_convention)


#: the kinematic design variables of eq. 4 (issue 22): the pitch amplitude A (rad) and the rotation shape delta
KINEMATIC_DESIGN_VARIABLES = ("pitch_amplitude", "delta")


def kinematics_design_bounds(surrogate="default"):
    """The bounds {pitch_amplitude (rad), delta} of free kinematics: the variable table's ranges (A in
    [25, 65] deg, delta in [0.5, 5]; issue 22) intersected with the training domain of the <CL> network of
    ``surrogate``.  A model whose networks take only (AR, k, Re) is refused (:func:`check_kinematic_surrogate`)."""
    from ..variables import VARIABLES
    check_kinematic_surrogate(surrogate)
    dom = registry.training_domain(surrogate, "CL")
    out = {}
    for name in KINEMATIC_DESIGN_VARIABLES:
        v = VARIABLES[name]
        lo, hi = max(v.low, dom[name][0]), min(v.high, dom[name][1])
        if not lo < hi:
            raise ValueError(f"the {name} range of the variable table [{v.low:g}, {v.high:g}] and the training domain "
                             f"of surrogate {surrogate!r} [{dom[name][0]:g}, {dom[name][1]:g}] do not overlap")
        out[name] = (float(lo), float(hi))
    return out


def check_kinematic_surrogate(surrogate="default"):
    """Raise ValueError unless the <CL> network of ``surrogate`` takes the pitch amplitude and delta of eq. 4
    (a five-input model); the message names the registered five-input models and their fidelity."""
    if registry.takes_kinematics(registry.load_ensemble(surrogate, "CL")):
        return
    five = registry.kinematic_models()
    names = ", ".join(f"{n!r} ({'LOW FIDELITY, quasi-steady' if 'quasi' in n else 'Navier-Stokes'})" for n in five)
    raise ValueError(f"surrogate = {surrogate!r} takes only (AR, k, Re): it cannot choose the pitch amplitude A and "
                     f"delta of eq. 4 (free kinematics need a five-input model: {names or 'none is registered'}; "
                     "the five-input NS model does not exist yet)")


def _check_max_local_mach(max_local_mach):
    if max_local_mach is not None and not (np.isfinite(max_local_mach) and 0.0 < max_local_mach < 1.0):
        raise ValueError(f"max_local_mach = {max_local_mach!r} must be a finite number in (0, 1), or None for "
                         "no constraint")


def _check_span_frequency(max_span, frequency_range):
    if max_span is not None and not (np.isfinite(max_span) and max_span > 0):
        raise ValueError(f"max_span = {max_span!r} m must be a positive finite length, or None for no limit")
    if frequency_range is not None:
        try:
            lo, hi = frequency_range
        except (TypeError, ValueError):
            raise ValueError(f"frequency_range = {frequency_range!r} must be (low, high) in Hz, either None") from None
        ok = all(v is None or (np.isfinite(v) and v > 0) for v in (lo, hi))
        if not ok or (lo is not None and hi is not None and not lo < hi) or (lo is None and hi is None):
            raise ValueError(f"frequency_range = {frequency_range!r} Hz must be (low, high) with 0 < low < high "
                             "(one of them None for a one-sided limit)")


def mach_design_bounds(mach_max=MACH_LIMIT_DEFAULT, mach_bounds=None):
    """The bounds of a free tip Mach number: ``mach_bounds`` if given, else
    (:data:`MACH_MIN_DEFAULT`, ``mach_max``), the user's limit as the upper bound."""
    if mach_bounds is None:
        if not (np.isfinite(mach_max) and MACH_MIN_DEFAULT < mach_max < 1.0):
            raise ValueError(f"mach_max = {mach_max!r} (the tip Mach limit) must lie in ({MACH_MIN_DEFAULT:g}, 1): "
                             f"a free tip Mach number ranges from {MACH_MIN_DEFAULT:g} up to it")
        return (MACH_MIN_DEFAULT, float(mach_max))
    return tuple(float(v) for v in mach_bounds)



def design_constraints(domain, re_max=RE_MAX_DEFAULT, phi_max_deg=PHI_MAX_DEG_DEFAULT, max_local_mach=None,
                       max_span=None, frequency_range=None):
    """The designer's constraints {output: (low or None, high or None, units)}: Re within the training
    ``domain`` and <= ``re_max`` (one two-sided constraint), Phi <= ``phi_max_deg``, and where given
    local_mach_max <= ``max_local_mach``, R <= ``max_span`` (m), f within ``frequency_range`` (Hz)."""
    _check_max_local_mach(max_local_mach)
    _check_span_frequency(max_span, frequency_range)
    cons = {"Re": (domain["Re"][0], min(re_max, domain["Re"][1]), None), "Phi": (None, phi_max_deg, "deg")}
    if max_local_mach is not None:
        cons["local_mach_max"] = (None, float(max_local_mach), None)
    if max_span is not None:
        cons["R"] = (None, float(max_span), "m")
    if frequency_range is not None:
        cons["f"] = tuple(None if v is None else float(v) for v in frequency_range) + ("Hz",)
    return cons


def add_constraints(model, constraints):
    """Add each of ``constraints`` ({output: (low, high, units)}) to ``model``, scaled by its limit."""
    for key, (lo, hi, units) in constraints.items():
        ref = max(abs(v) for v in (lo, hi) if v is not None)
        model.add_constraint(key, lower=lo, upper=hi, units=units, ref=ref)



#: IPOPT's acceptable-level stop for the problems with free kinematics (issue 22): with A and delta free its
#: scaled dual infeasibility stalls near 5e-5 while the objective has stopped changing (seen at 10 g: 8.8619668
#: from iteration ~14 on, then 'Maximum_Iterations_Exceeded' after hundreds more; probably kinks of the
#: positive-part power means at the time samples), so it stops once the objective changes by less than 1e-9
#: (relative) for 5 iterations with the dual infeasibility below 1e-3 ('Solved_To_Acceptable_Level')
IPOPT_ACCEPTABLE = {"acceptable_tol": 1e-3, "acceptable_obj_change_tol": 1e-9, "acceptable_iter": 5}


def make_driver(driver="SLSQP", tol=1e-8, maxiter=200, ipopt_options=None):
    """The optimisation driver by name: OpenMDAO's ScipyOptimizeDriver with SLSQP, or IPOPT through casadi
    (:class:`marsflap.explore.ipopt_driver.CasadiIpoptDriver`, with ``ipopt_options``); an unknown name is an
    error naming both."""
    import openmdao.api as om
    if driver == "SLSQP":
        return om.ScipyOptimizeDriver(optimizer="SLSQP", tol=tol, maxiter=maxiter, disp=False)
    if driver == "IPOPT":
        from .ipopt_driver import CasadiIpoptDriver
        return CasadiIpoptDriver(tol=tol, maxiter=maxiter, ipopt_options=dict(ipopt_options or {}))
    raise ValueError(f"driver = {driver!r} is unknown; allowed: 'SLSQP', 'IPOPT'")


def _value(prob, name, units=None):
    return float(np.real(prob.get_val(name, units=units) if units else prob.get_val(name))[0])



#: what an active constraint or bound means: (name, side) -> description
LIMIT_LABELS = {
    ("mach_max", "upper"): "tip Mach number at its limit (eq. 8)",
    ("mach_max", "lower"): "tip Mach number at its lower bound (no span or frequency limit stops it)",
    ("R", "upper"): "wing span R at its limit (packaging)",
    ("f", "lower"): "flapping frequency at its lower limit",
    ("f", "upper"): "flapping frequency at its upper limit",
    ("Phi", "upper"): "stroke amplitude Phi at its limit",
    ("local_mach_max", "upper"): "cycle-maximum local Mach number over the wing at its limit",
    ("Re", "upper"): "Re at its upper limit (insect regime / training domain)",
    ("Re", "lower"): "Re at the training domain's lower end",
    ("aspect_ratio", "lower"): "AR at the training domain's lower end",
    ("aspect_ratio", "upper"): "AR at the training domain's upper end",
    ("reduced_frequency", "lower"): "k at the training domain's lower end",
    ("reduced_frequency", "upper"): "k at the training domain's upper end",
    ("pitch_amplitude", "lower"): "pitch amplitude A at its lower bound (table range / training domain)",
    ("pitch_amplitude", "upper"): "pitch amplitude A at its upper bound (table range / training domain)",
    ("delta", "lower"): "rotation shape delta at its lower bound (table range / training domain)",
    ("delta", "upper"): "rotation shape delta at its upper bound (table range / training domain)",
    ("battery_fraction", "upper"): "battery fraction at 1",
    ("battery_fraction", "lower"): "battery fraction at 0",
    ("payload", "lower"): "payload at its requirement",
}


def active_constraints(design, rtol=ACTIVE_RTOL):
    """The constraints and design-variable bounds active (binding) at the current point of a
    :class:`~marsflap.explore.optimise.DesignProblem` (:func:`active_limits` of its bounds and
    constraints)."""
    return active_limits(design.problem, design.bounds, design.constraints, rtol)


def active_limits(prob, bounds, constraints, rtol=ACTIVE_RTOL):
    """The constraints and design-variable bounds active (binding) at the current point of ``prob``: a
    constraint ({output: (low or None, high or None, units)}) whose value lies within ``rtol`` x |limit|
    of a limit, a design variable ({name: (low, high)}) within ``rtol`` x (its range) of a bound.
    Returns a list of dicts {name, kind ('constraint' or 'bound'), side ('lower' or 'upper'), value,
    limit, units, description}."""
    out = []

    def add(name, kind, side, value, limit, units):
        out.append({"name": name, "kind": kind, "side": side, "value": value, "limit": float(limit),
                    "units": units, "description": LIMIT_LABELS.get((name, side), f"{name} at its {side} limit")})

    for name, (lo, hi) in bounds.items():
        x = _value(prob, name)
        tol = rtol * (hi - lo)
        for side, b in (("lower", lo), ("upper", hi)):
            if abs(x - b) <= tol:
                add(name, "bound", side, x, b, None)
    for name, (lo, hi, units) in constraints.items():
        x = _value(prob, name, units)
        for side, b in (("lower", lo), ("upper", hi)):
            if b is not None and abs(x - b) <= rtol * max(abs(b), 1e-300):
                add(name, "constraint", side, x, b, units)
    return out



def format_binding(binding):
    """One line per active limit of :func:`active_constraints` (for tables), or 'none (interior optimum)'."""
    if not binding:
        return "none (interior optimum)"
    return "; ".join(f"{b['description']}: {b['name']} = {b['value']:.6g}{' ' + b['units'] if b['units'] else ''}"
                     for b in binding)

