"""Gradient-based design of the hover vehicle for a given mass, its brute-force check and the Pareto
front of payload vs flight time (beyond Pohly et al. 2021, which left optimisation to later work).

Problems (``build_design_problem``), both on a one-design HoverVehicle:

* ``objective='specific_power'``: choose AR and k (optionally the tip Mach number) to minimise the
  mean specific power <P*> = <P>/m (eq. 19);
* ``objective='flight_time'``: choose AR, k and the battery fraction mu (optionally M_max) to
  maximise the hover flight time t_f = S_b mu m eps / <P> (eq. 21) with the payload (1 - mu) m at
  least ``payload`` (kg).  ``flexible=True`` uses the idealised flexible-wing power instead.

Tip speed (``free_mach=True``): the paper applies its limit M_tip = 0.1 (eq. 8) as an equality.  At a
fixed mass and AR, Re and <CL> do not depend on the tip speed (L = mu^2 Re^2 AR <CL> / (2 rho) from
eq. 1, 10-12), only the wing size (c, R ~ 1/U_tip) and the frequency (f ~ U_tip^2) do, so a slower tip
lowers the power; the limit then becomes the upper bound of the design variable ``mach_max`` in
[``mach_bounds`` low (:data:`MACH_MIN_DEFAULT`), ``mach_max``] and what stops the slowing down is a
constraint the designer states: the span ``max_span`` (packaging), a ``frequency_range`` (actuator).

Constraints: the insect regime Re <= ``re_max`` (10 000, section 3.1 of the paper), Phi <= ``phi_max_deg``
(90 deg: eq. 13 with a stroke of at most 180 deg), optionally the cycle-maximum local Mach number over the
wing (flap and pitch velocity, ``local_mach_max`` of the vehicle) <= ``max_local_mach`` (eq. 8 bounds
only the tip's flap speed), the wing span R <= ``max_span`` (m), the flapping frequency f within
``frequency_range`` (Hz), and the surrogates' training domain (AR and k bounds of
the design variables, Re within the domain's Re range).  :func:`active_constraints` (in every
:func:`run_design` result as ``binding``) names the constraints and bounds active at the optimum,
within :data:`ACTIVE_RTOL`.  The driver is OpenMDAO's
ScipyOptimizeDriver (SLSQP) with the analytic total derivatives through the Newton-solved sizing
(OpenMDAO's adjoint/direct solve; no finite differences), or ``driver='IPOPT'``, IPOPT through
casadi (:class:`marsflap.explore.ipopt_driver.CasadiIpoptDriver`).

``brute_force`` evaluates the same model on a grid (one vectorised solve) and returns the best
feasible point; the optimum must agree with it to within the grid spacing.
"""

import dataclasses
import itertools
import math
import time

import numpy as np
import openmdao.api as om

from ..groups.problem import set_inputs
from ..surrogate import registry
from .doe import vehicle_problem

OBJECTIVES = ("specific_power", "flight_time")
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
GOLDEN = 0.5 * (1.0 + math.sqrt(5.0))


def training_domain(surrogate="default", k_convention="paper"):
    """The (AR, k, Re) box the <CL> network was trained on, k in the sizing form ``k_convention``."""
    return registry.training_domain(surrogate, "CL", k_convention)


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


def _check(mass, objective, payload, re_max, phi_max_deg, mach_bounds):
    if not (np.isfinite(mass) and mass > 0):
        raise ValueError(f"mass = {mass!r} kg must be positive")
    if objective not in OBJECTIVES:
        raise ValueError(f"objective = {objective!r} is unknown; allowed: {', '.join(OBJECTIVES)}")
    if objective == "flight_time":
        if payload is None or not (0.0 <= payload < mass):
            raise ValueError(f"payload = {payload!r} kg must be given for objective 'flight_time' and lie "
                             f"in [0, mass = {mass:g} kg)")
    if not re_max > 0:
        raise ValueError(f"re_max = {re_max!r} must be positive")
    if not 0 < phi_max_deg <= 90:
        raise ValueError(f"phi_max_deg = {phi_max_deg!r} must lie in (0, 90]")
    lo, hi = mach_bounds
    if not 0 < lo < hi < 1:
        raise ValueError(f"mach_bounds = {mach_bounds!r} must satisfy 0 < low < high < 1")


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


@dataclasses.dataclass
class DesignProblem:
    """A set-up design Problem (``problem``; run it with :func:`run_design`) and the settings it was
    built with: the vehicle ``mass`` (kg), ``objective``, ``payload`` (kg or None), ``flexible``,
    ``free_mach``, ``re_max``, ``phi_max_deg``, ``max_local_mach`` (None: no constraint), the
    ``bounds`` {design variable: (low, high)} that :func:`run_design` restarts inside, and the
    ``constraints`` {output: (low or None, high or None, units)} as added to the model (what
    :func:`active_constraints` checks)."""

    problem: om.Problem
    mass: float
    objective: str
    payload: float | None
    flexible: bool
    free_mach: bool
    re_max: float
    phi_max_deg: float
    bounds: dict
    max_local_mach: float | None
    constraints: dict = dataclasses.field(default_factory=dict)
    max_span: float | None = None
    frequency_range: tuple | None = None


def build_design_problem(mass, objective="specific_power", payload=None, free_mach=False, flexible=False,
                         re_max=RE_MAX_DEFAULT, phi_max_deg=PHI_MAX_DEG_DEFAULT, mach_bounds=None,
                         mach_max=MACH_LIMIT_DEFAULT, driver="SLSQP", x0=None, surrogate="default", tol=1e-9,
                         maxiter=100, k_convention="paper", name=None, max_local_mach=None, inertia="paper",
                         max_span=None, frequency_range=None):
    """A :class:`DesignProblem`: the set-up Problem that sizes the vehicle of ``mass`` (kg) for the
    objective, and its settings; run it with :func:`run_design` (or ``.problem.run_driver()``).

    ``mach_max``: the tip Mach number (eq. 8) of a fixed-Mach problem (the paper's equality), or with
    ``free_mach=True`` the upper bound of the design variable ``mach_max``, whose bounds are
    ``mach_bounds`` (default (:data:`MACH_MIN_DEFAULT`, ``mach_max``)).
    ``x0``: starting point {'aspect_ratio', 'reduced_frequency', 'mach_max', 'battery_fraction'}
    (default: the middle of the box, M_max = ``mach_max``, mu halfway to its limit).
    ``max_local_mach``: upper bound on ``local_mach_max`` (None: no constraint); ``max_span``: upper
    bound on the wing span R (m, one wing root to tip; None: none); ``frequency_range``: (low, high)
    bounds on the flapping frequency f (Hz; either None).  ``inertia``: the inertial power model of the
    vehicle ('paper' or 'rigid-body').
    """
    if free_mach:
        mach_bounds = mach_design_bounds(mach_max, mach_bounds)
    else:
        mach_bounds = mach_bounds or (MACH_MIN_DEFAULT, MACH_LIMIT_DEFAULT)
    _check(mass, objective, payload, re_max, phi_max_deg, mach_bounds)
    _check_max_local_mach(max_local_mach)
    _check_span_frequency(max_span, frequency_range)
    dom = training_domain(surrogate, k_convention)
    prob = vehicle_problem(1, model="vehicle", domain_check="ignore", surrogate=surrogate,
                           k_convention=k_convention, name=name, inertia=inertia)
    m = prob.model
    m.add_design_var("aspect_ratio", lower=dom["aspect_ratio"][0], upper=dom["aspect_ratio"][1], ref=4.0)
    m.add_design_var("reduced_frequency", lower=dom["reduced_frequency"][0], upper=dom["reduced_frequency"][1],
                     ref=0.4)
    if free_mach:
        m.add_design_var("mach_max", lower=mach_bounds[0], upper=mach_bounds[1], ref=0.1)
    cons = design_constraints(dom, re_max, phi_max_deg, max_local_mach, max_span, frequency_range)
    add_constraints(m, cons)
    if objective == "specific_power":
        m.add_objective("P_flexible_specific" if flexible else "P_specific", ref=100.0)
    else:
        m.add_design_var("battery_fraction", lower=0.0, upper=1.0, ref=1.0)
        m.add_constraint("payload", lower=payload, units="kg", ref=max(mass, 1e-12))
        cons["payload"] = (payload, None, "kg")
        m.add_objective("flight_time_flexible" if flexible else "flight_time", units="min", ref=-10.0)
    if driver == "SLSQP":
        prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=tol, maxiter=maxiter, disp=False)
    elif driver == "IPOPT":
        from .ipopt_driver import CasadiIpoptDriver
        prob.driver = CasadiIpoptDriver(tol=tol, maxiter=maxiter)
    else:
        raise ValueError(f"driver = {driver!r} is unknown; allowed: 'SLSQP', 'IPOPT'")
    prob.setup()
    prob.set_val("mass", mass, units="kg")
    x0 = dict(x0 or {})
    prob.set_val("aspect_ratio", x0.get("aspect_ratio", 0.5 * sum(dom["aspect_ratio"])))
    prob.set_val("reduced_frequency", x0.get("reduced_frequency", 0.5 * sum(dom["reduced_frequency"])))
    prob.set_val("mach_max", x0.get("mach_max", mach_max))    # a free M_max starts at its limit
    if objective == "flight_time":
        prob.set_val("battery_fraction", x0.get("battery_fraction", 0.5 * (1.0 - payload / mass)))
    bounds = {"aspect_ratio": dom["aspect_ratio"], "reduced_frequency": dom["reduced_frequency"]}
    if free_mach:
        bounds["mach_max"] = tuple(mach_bounds)
    if objective == "flight_time":
        bounds["battery_fraction"] = (0.0, 1.0)
    return DesignProblem(problem=prob, mass=mass, objective=objective, payload=payload, flexible=flexible,
                         free_mach=free_mach, re_max=re_max, phi_max_deg=phi_max_deg, bounds=bounds,
                         max_local_mach=max_local_mach, constraints=cons, max_span=max_span,
                         frequency_range=None if frequency_range is None else tuple(frequency_range))


def _value(prob, name, units=None):
    return float(np.real(prob.get_val(name, units=units) if units else prob.get_val(name))[0])


def _nudge_inside(design, fraction=0.01):
    """Move every design variable of a :class:`DesignProblem` at least ``fraction`` of its range
    inside its bounds."""
    prob = design.problem
    for name, (lo, hi) in design.bounds.items():
        x = float(np.real(prob.get_val(name))[0])
        margin = fraction * (hi - lo)
        prob.set_val(name, min(max(x, lo + margin), hi - margin))


def design_summary(prob):
    """The design point of a run design problem: variables, objective, constraints."""
    out = {k: _value(prob, k) for k in ("aspect_ratio", "reduced_frequency", "mach_max", "battery_fraction",
                                         "Re", "CL")}
    out.update(mass_kg=_value(prob, "mass", "kg"), Phi_deg=_value(prob, "Phi", "deg"), R_m=_value(prob, "R", "m"),
               f_Hz=_value(prob, "f", "Hz"), P_total_W=_value(prob, "P_total", "W"),
               P_specific_W_per_kg=_value(prob, "P_specific", "W/kg"),
               P_flexible_specific_W_per_kg=_value(prob, "P_flexible_specific", "W/kg"),
               flight_time_min=_value(prob, "flight_time", "min"),
               flight_time_flexible_min=_value(prob, "flight_time_flexible", "min"),
               payload_kg=_value(prob, "payload", "kg"), local_mach_max=_value(prob, "local_mach_max"))
    return out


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
    ("battery_fraction", "upper"): "battery fraction at 1",
    ("battery_fraction", "lower"): "battery fraction at 0",
    ("payload", "lower"): "payload at its requirement",
}


def active_constraints(design, rtol=ACTIVE_RTOL):
    """The constraints and design-variable bounds active (binding) at the current point of a
    :class:`DesignProblem` (:func:`active_limits` of its bounds and constraints)."""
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


def bounded_scalar_search(f, lower, upper, start, step=0.35, xtol=0.04, ftol=None, max_evals=10):
    """Minimise a scalar function ``f(u)`` over [``lower``, ``upper``] from its values alone (``f`` may
    be non-smooth, e.g. at the switch of an actuator sized by max(P/p_s, M/tau_s), and returns inf where
    it has no value: a design that does not close).  Assumes one minimum in the interval.

    Bracketing: from ``start``, steps of ``step`` growing by the golden ratio while the value falls:
    from the upper end downwards, from the lower end upwards, from inside first upwards, then the other
    way if the first step did not lower it.  Refinement: the minimum of the parabola through the lightest point and its
    two neighbours, kept at least 10 % of the bracket from its ends and from the lightest point, or a
    golden-section step into the larger part of the bracket where the parabola fails (an infinite value,
    no minimum); where the lightest point is an end of the interval, the next point lies halfway
    way from it to its neighbour (at most 0.9 ``xtol``), and where the parabola's minimum lies within
    0.45 ``xtol`` of the lightest point, the next point lies 0.45 ``xtol`` from it in the larger part.
    Stops when the bracket around the lightest point is narrower than ``xtol``, when both its
    neighbours' values lie within ``ftol`` x |lightest value| of it (``ftol`` None: not used), or after
    ``max_evals`` values.

    Returns (u, f(u), {'evaluations': [(u, value)] in order, 'stopped': why})."""
    if not lower < upper or not lower <= start <= upper:
        raise ValueError(f"bounded_scalar_search: need lower < upper and start in [lower, upper]; got "
                         f"lower = {lower!r}, upper = {upper!r}, start = {start!r}")
    values, order = {}, []

    def ev(u):
        u = float(min(max(u, lower), upper))
        if u not in values:
            v = float(f(u))
            values[u] = v if np.isfinite(v) else np.inf
            order.append((u, values[u]))
        return values[u]

    def best():
        return min(values, key=lambda u: (values[u], u))

    ev(start)
    # ---- bracketing
    first = [-1.0] if start >= upper else [1.0] if start <= lower else [1.0, -1.0]
    for direction in first:
        u, h, moved = best(), step, False
        while len(order) < max_evals:
            nxt = float(min(max(u + direction * h, lower), upper))
            if nxt == u:
                break
            if ev(nxt) < values[u]:
                u, h, moved = nxt, h * GOLDEN, True
            else:
                break
        if moved:
            break
    # ---- refinement
    stopped = f"max_evals = {max_evals}"
    golden = 1.0 - 1.0 / GOLDEN           # 0.382
    while True:
        b = best()
        left = [u for u in values if u < b]
        right = [u for u in values if u > b]
        a = max(left) if left else None
        c = min(right) if right else None
        lo_end = a if a is not None else b
        hi_end = c if c is not None else b
        if hi_end - lo_end <= xtol:
            stopped = f"bracket {hi_end - lo_end:.3g} <= xtol {xtol:g}"
            break
        near = [values[u] for u in (a, c) if u is not None]
        if ftol is not None and np.isfinite(values[b]) and all(np.isfinite(near)) and \
                max(near) - values[b] <= ftol * abs(values[b]):
            stopped = f"neighbours within ftol {ftol:g} of the lightest value"
            break
        if len(order) >= max_evals or (a is None and c is None):
            break
        if a is None:           # the lightest point on the lower end, or nothing tried below it yet
            trial = b + (min(0.5 * (c - b), 0.9 * xtol) if b <= lower else -min(step, b - lower))
        elif c is None:         # the same at the upper end
            trial = b - (min(0.5 * (b - a), 0.9 * xtol) if b >= upper else -min(step, upper - b))
        else:
            fa, fb, fc = values[a], values[b], values[c]
            trial = None
            if np.isfinite(fa) and np.isfinite(fc):
                den = (b - a) * (fb - fc) - (b - c) * (fb - fa)
                if den != 0.0:
                    trial = b - 0.5 * ((b - a) ** 2 * (fb - fc) - (b - c) ** 2 * (fb - fa)) / den
            w, side = c - a, (1.0 if (c - b) > (b - a) else -1.0)
            if trial is not None and abs(trial - b) < 0.45 * xtol:
                trial = b + side * 0.45 * xtol    # the parabola's minimum is here: close the bracket around it
            elif trial is None or not a + 0.1 * w <= trial <= c - 0.1 * w:
                trial = b + side * golden * (c - b if side > 0 else b - a)
        if float(min(max(trial, lower), upper)) in values:
            stopped = "no new point to try"
            break
        ev(trial)
    b = best()
    return b, values[b], {"evaluations": order, "stopped": stopped}


def format_binding(binding):
    """One line per active limit of :func:`active_constraints` (for tables), or 'none (interior optimum)'."""
    if not binding:
        return "none (interior optimum)"
    return "; ".join(f"{b['description']}: {b['name']} = {b['value']:.6g}{' ' + b['units'] if b['units'] else ''}"
                     for b in binding)


def run_design(design, restarts=1):
    """Run the driver of a :class:`DesignProblem`; returns the design summary plus success, wall_s, iterations,
    objective evaluations and gradient evaluations (analytic totals), summed over the attempts.

    A run that ends unsuccessfully (seen: SLSQP's "positive directional derivative for linesearch" when
    started with k and M_max exactly on their lower bounds) is restarted from where it stopped, moved 1 %
    of each variable's range inside its bounds, up to ``restarts`` times; ``attempts`` says how many
    runs it took.  ``binding``: the active constraints and bounds (:func:`active_constraints`)."""
    prob = design.problem
    t0 = time.perf_counter()
    evals = derivs = iters = 0
    for attempt in range(1, restarts + 2):
        result = prob.run_driver()
        evals += int(result.model_evals)
        derivs += int(result.deriv_evals)
        iters += max(int(getattr(result, "iter_count", 0) or 0), 0)
        if result.success:
            break
        _nudge_inside(design)
    wall = time.perf_counter() - t0
    out = design_summary(prob)
    out["binding"] = active_constraints(design)
    out["constraints"] = {k: {"lower": lo, "upper": hi, "units": u} for k, (lo, hi, u) in design.constraints.items()}
    out["design_variable_bounds"] = {k: list(v) for k, v in design.bounds.items()}
    out.update(success=bool(result.success), wall_s=wall, iterations=iters, attempts=attempt,
               model_evals=evals, deriv_evals=derivs,
               driver=type(prob.driver).__name__, message=str(getattr(prob.driver, "fail_msg", "") or ""))
    return out


def objective_value(res, objective, flexible=False):
    """The objective (as minimised, in the units of the summary) of a summary/grid row."""
    if objective == "specific_power":
        return res["P_flexible_specific_W_per_kg" if flexible else "P_specific_W_per_kg"]
    return -res["flight_time_flexible_min" if flexible else "flight_time_min"]


def lowest_feasible_mach(grid, mach_bounds, max_span=None, frequency_range=None, max_local_mach=None):
    """The lowest tip Mach number in ``mach_bounds`` that meets the span, frequency and local-Mach limits
    at each point of a solved grid (``mach_max``, ``R_m``, ``f_Hz``, ``local_mach_max``); where none
    does, the upper bound (the point stays infeasible).

    At a fixed mass, AR and k the lift balance fixes Re and <CL> whatever the tip speed (L = mu^2 Re^2
    AR <CL> / (2 rho): U_ref cancels in eq. 1 with eq. 10-12) and Phi (eq. 13); the wing scales as
    c, R ~ 1/M (eq. 10-11), the frequency as f ~ M^2 (eq. 14 with c ~ 1/M) and the local Mach number as
    M, so each limit gives its Mach number in closed form.  Every power term rises with the tip speed
    (aerodynamic ~ rho U_ref^3 S ~ M, inertial ~ f^3 R^2 ~ M^4), so the lowest feasible M is the best."""
    M = np.asarray(grid["mach_max"], float)
    lo, hi = (float(v) for v in mach_bounds)
    need, cap = [np.full_like(M, lo)], [np.full_like(M, hi)]
    if max_span is not None:
        need.append(M * grid["R_m"] / max_span)
    if frequency_range is not None:
        f_lo, f_hi = frequency_range
        if f_lo is not None:
            need.append(M * np.sqrt(f_lo / grid["f_Hz"]))
        if f_hi is not None:
            cap.append(M * np.sqrt(f_hi / grid["f_Hz"]))
    if max_local_mach is not None:
        cap.append(M * max_local_mach / grid["local_mach_max"])
    best, top = np.max(need, axis=0), np.min(cap, axis=0)
    return np.where(best <= top * (1.0 + 1e-12), best, hi)


def brute_force(mass, objective="specific_power", payload=None, n_ar=41, n_k=41, mach_levels=(0.1,),
                flexible=False, re_max=RE_MAX_DEFAULT, phi_max_deg=PHI_MAX_DEG_DEFAULT, surrogate="default",
                k_convention="paper", max_local_mach=None, inertia="paper", max_span=None, frequency_range=None,
                mach_bounds=None):
    """Evaluate the same model on an AR x k (x M_max) grid in one vectorised solve.

    ``mach_bounds`` (low, high) instead of ``mach_levels``: the tip Mach number of each (AR, k) point is
    the lowest feasible one in the bounds (:func:`lowest_feasible_mach`; a second vectorised solve), the
    exact best of a free M_max at that point, since the power rises with the tip speed.

    For ``'flight_time'`` the battery fraction is set to its best value, 1 - payload/m (t_f grows with
    mu, the power does not depend on it at a fixed vehicle mass).  Returns (best row, grid dict with a
    ``feasible`` mask, wall_s).  ``max_local_mach``, ``max_span`` (m) and ``frequency_range`` (Hz)
    (None: none) add their constraints to the feasibility, as in :func:`build_design_problem`.  The
    best row's ``spacing`` has the grid spacing of AR, k and (several levels) M_max.
    """
    _check_max_local_mach(max_local_mach)
    _check_span_frequency(max_span, frequency_range)
    if mach_bounds is not None:
        _check(mass, objective, payload, re_max, phi_max_deg, tuple(mach_bounds))
    else:
        _check(mass, objective, payload, re_max, phi_max_deg, (min(mach_levels), max(mach_levels) + 1e-9)
               if len(mach_levels) > 1 else (0.5 * mach_levels[0], min(0.99, 1.5 * mach_levels[0])))
    dom = training_domain(surrogate, k_convention)
    ars = np.linspace(*dom["aspect_ratio"], n_ar)
    ks = np.linspace(*dom["reduced_frequency"], n_k)
    levels = (max(mach_bounds),) if mach_bounds is not None else tuple(mach_levels)
    pts = np.array(list(itertools.product(ars, ks, levels)))
    n = len(pts)
    mu = 0.5 if objective == "specific_power" else 1.0 - payload / mass
    prob = vehicle_problem(n, model="vehicle", domain_check="ignore", surrogate=surrogate, k_convention=k_convention,
                           inertia=inertia)
    t0 = time.perf_counter()
    prob.setup()

    def solve(mach):
        set_inputs(prob, {"mass": np.full(n, mass), "aspect_ratio": pts[:, 0], "reduced_frequency": pts[:, 1],
                          "mach_max": mach, "battery_fraction": np.full(n, mu)})
        prob.run_model()
        g = lambda k, u=None: np.real(prob.get_val(k, units=u) if u else prob.get_val(k)).copy()  # noqa: E731
        return {"aspect_ratio": pts[:, 0], "reduced_frequency": pts[:, 1], "mach_max": np.array(mach, float),
                "battery_fraction": np.full(n, mu), "Re": g("Re"), "CL": g("CL"), "Phi_deg": g("Phi", "deg"),
                "R_m": g("R", "m"), "f_Hz": g("f", "Hz"), "P_total_W": g("P_total", "W"),
                "P_specific_W_per_kg": g("P_specific", "W/kg"),
                "P_flexible_specific_W_per_kg": g("P_flexible_specific", "W/kg"),
                "flight_time_min": g("flight_time", "min"),
                "flight_time_flexible_min": g("flight_time_flexible", "min"),
                "payload_kg": g("payload", "kg"), "mass_kg": np.full(n, mass), "local_mach_max": g("local_mach_max")}

    grid = solve(pts[:, 2])
    if mach_bounds is not None:
        grid = solve(lowest_feasible_mach(grid, mach_bounds, max_span, frequency_range, max_local_mach))
    wall = time.perf_counter() - t0
    # limits met to the solver's tolerance (a design on its span limit by construction has R = limit)
    slack = 1.0 + 1e-7
    feasible = ((grid["Re"] <= min(re_max, dom["Re"][1])) & (grid["Re"] >= dom["Re"][0])
                & (grid["Phi_deg"] <= phi_max_deg))
    if max_local_mach is not None:
        feasible &= grid["local_mach_max"] <= max_local_mach * slack
    if max_span is not None:
        feasible &= grid["R_m"] <= max_span * slack
    if frequency_range is not None:
        lo, hi = frequency_range
        feasible &= (grid["f_Hz"] * slack >= (lo or 0.0)) & (grid["f_Hz"] <= (hi or np.inf) * slack)
    grid["feasible"] = feasible
    if not feasible.any():
        lm = "" if max_local_mach is None else f", local_mach_max <= {max_local_mach:g}"
        lm += "" if max_span is None else f", R <= {max_span:g} m"
        lm += "" if frequency_range is None else f", f in {tuple(frequency_range)} Hz"
        raise ValueError(f"no feasible grid point for mass = {mass:g} kg (Re <= {re_max:g}, Phi <= {phi_max_deg:g} deg"
                         f"{lm})")
    obj = np.where(feasible, objective_value(grid, objective, flexible), np.inf)
    i = int(np.argmin(obj))
    best = {k: (float(v[i]) if k != "feasible" else bool(v[i])) for k, v in grid.items()}
    best["index"] = i
    best["spacing"] = {"aspect_ratio": float(ars[1] - ars[0]) if n_ar > 1 else 0.0,
                       "reduced_frequency": float(ks[1] - ks[0]) if n_k > 1 else 0.0,
                       "mach_max": float(np.max(np.diff(np.sort(levels)))) if len(levels) > 1 else 0.0}
    return best, grid, wall


def compare_with_grid(opt, best, objective, flexible=False, cells=1.5):
    """Agreement of an optimum with the grid's best: the optimum is at least as good as the best grid
    point (to 1e-6 relative) and within ``cells`` grid spacings of it in AR, k and (a grid with several
    M_max levels) M_max.  Returns a dict with ``agree``."""
    fo, fg = objective_value(opt, objective, flexible), objective_value(best, objective, flexible)
    rel = (fo - fg) / abs(fg)
    dist = {k: abs(opt[k] - best[k]) / best["spacing"][k] if best["spacing"].get(k) else 0.0
            for k in ("aspect_ratio", "reduced_frequency", "mach_max")}
    agree = rel <= 1e-6 and all(d <= cells for d in dist.values())
    return {"objective_optimum": fo, "objective_grid": fg, "relative_difference": rel,
            "distance_in_grid_cells": dist, "agree": bool(agree)}


def pareto_front(mass, payload_fractions, free_mach=False, flexible=False, driver="SLSQP", progress=True, **kw):
    """Maximum flight time at each required payload fraction (payload/m): the payload-flight time
    Pareto front of the vehicle of ``mass``.  Returns a list of design summaries."""
    fracs = [float(p) for p in payload_fractions]
    bad = [p for p in fracs if not 0.0 <= p < 1.0]
    if bad:
        raise ValueError(f"payload fractions {bad} are outside [0, 1)")
    it = fracs
    if progress:
        from tqdm.auto import tqdm
        it = tqdm(fracs, desc="Pareto front", unit="point")
    front, x0 = [], None
    for p in it:
        design = build_design_problem(mass, "flight_time", payload=p * mass, free_mach=free_mach, flexible=flexible,
                                      driver=driver, x0=x0, **kw)
        res = run_design(design)
        res["payload_fraction_required"] = p
        front.append(res)
        if res["success"]:
            x0 = {k: res[k] for k in ("aspect_ratio", "reduced_frequency", "mach_max")}
    return front


def non_dominated(payload, flight_time):
    """Mask of the points not dominated in (payload, flight time), both to be maximised."""
    payload, flight_time = np.asarray(payload), np.asarray(flight_time)
    mask = np.ones(len(payload), dtype=bool)
    for i in range(len(payload)):
        dominated = (payload >= payload[i]) & (flight_time >= flight_time[i]) & (
            (payload > payload[i]) | (flight_time > flight_time[i]))
        mask[i] = not dominated.any()
    return mask


def finite_difference_check(prob, of="flight_time", wrt=("aspect_ratio", "reduced_frequency"), step=1e-6):
    """Time one analytic ``compute_totals`` of ``of`` w.r.t. ``wrt`` against central finite differences of
    the same model (2 runs per variable); returns dict with both times (the analytic one after a first,
    separately timed call that sets up the derivative solve), both gradients and the largest
    difference relative to the gradient's size."""
    prob.run_model()
    t0 = time.perf_counter()
    prob.compute_totals(of=[of], wrt=list(wrt), return_format="flat_dict")
    t_first = time.perf_counter() - t0          # includes the one-time set-up of the derivative solve
    t0 = time.perf_counter()
    J = prob.compute_totals(of=[of], wrt=list(wrt), return_format="flat_dict")
    t_an = time.perf_counter() - t0
    analytic = np.array([float(J[(of, w)][0, 0]) for w in wrt])
    t0 = time.perf_counter()
    fd = []
    for w in wrt:
        x = float(prob.get_val(w)[0])
        h = step * max(abs(x), 1.0)
        vals = []
        for s in (+1, -1):
            prob.set_val(w, x + s * h)
            prob.run_model()
            vals.append(float(prob.get_val(of)[0]))
        prob.set_val(w, x)
        fd.append((vals[0] - vals[1]) / (2 * h))
    prob.run_model()
    t_fd = time.perf_counter() - t0
    fd = np.array(fd)
    # relative to the gradient's size (a component that is ~0 at an optimum has no relative accuracy)
    rel = float(np.max(np.abs(analytic - fd)) / max(float(np.max(np.abs(fd))), 1e-300))
    return {"of": of, "wrt": list(wrt), "analytic": analytic.tolist(), "central_fd": fd.tolist(),
            "analytic_s": t_an, "analytic_first_call_s": t_first, "central_fd_s": t_fd, "max_relative_difference": rel,
            "fd_over_analytic_time": t_fd / t_an if t_an > 0 else math.inf}
