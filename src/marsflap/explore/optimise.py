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
[``mach_bounds`` low (:data:`~marsflap.explore.design_limits.MACH_MIN_DEFAULT`), ``mach_max``] and
what stops the slowing down is a constraint the designer states: the span ``max_span`` (packaging), a
``frequency_range`` (actuator).

Constraints (:mod:`marsflap.explore.design_limits`): the insect regime Re <= ``re_max`` (10 000,
section 3.1 of the paper), Phi <= ``phi_max_deg`` (90 deg: eq. 13 with a stroke of at most 180 deg),
optionally the cycle-maximum local Mach number over the wing (flap and pitch velocity,
``local_mach_max`` of the vehicle) <= ``max_local_mach`` (eq. 8 bounds only the tip's flap speed), the
wing span R <= ``max_span`` (m), the flapping frequency f within ``frequency_range`` (Hz), and the
surrogates' training domain (AR and k bounds of the design variables, Re within the domain's Re
range).  :func:`~marsflap.explore.design_limits.active_constraints` (in every :func:`run_design`
result as ``binding``) names the constraints and bounds active at the optimum, within
:data:`~marsflap.explore.design_limits.ACTIVE_RTOL`.  The driver is OpenMDAO's
ScipyOptimizeDriver (SLSQP) with the analytic total derivatives through the Newton-solved sizing
(OpenMDAO's adjoint/direct solve; no finite differences), or ``driver='IPOPT'``, IPOPT through
casadi (:class:`marsflap.explore.ipopt_driver.CasadiIpoptDriver`).

:func:`marsflap.explore.grid_check.brute_force` evaluates the same model on a grid (one vectorised solve)
and returns the best feasible point; the optimum must agree with it to within the grid spacing.
"""

import dataclasses
import math
import time

import numpy as np
import openmdao.api as om

from .design_limits import (IPOPT_ACCEPTABLE, MACH_LIMIT_DEFAULT, MACH_MIN_DEFAULT, PHI_MAX_DEG_DEFAULT,
                            RE_MAX_DEFAULT, _check_max_local_mach, _check_span_frequency, _value, active_constraints, add_constraints,
                            design_constraints, kinematics_design_bounds, mach_design_bounds, make_driver,
                            training_domain)
from .doe import vehicle_problem

OBJECTIVES = ("specific_power", "flight_time")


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
    free_kinematics: bool = False


def build_design_problem(mass, objective="specific_power", payload=None, free_mach=False, flexible=False,
                         re_max=RE_MAX_DEFAULT, phi_max_deg=PHI_MAX_DEG_DEFAULT, mach_bounds=None,
                         mach_max=MACH_LIMIT_DEFAULT, driver="SLSQP", x0=None, surrogate="default", tol=1e-9,
                         maxiter=100, k_convention="paper", name=None, max_local_mach=None, inertia="paper",
                         max_span=None, frequency_range=None, free_kinematics=False):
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

    ``free_kinematics`` (issue 22): the pitch amplitude ``pitch_amplitude`` (A of eq. 4, rad) and the
    rotation shape ``delta`` are design variables too, bounded by the variable table's ranges intersected
    with the surrogate's training domain (:func:`~marsflap.explore.design_limits.kinematics_design_bounds`),
    started at the paper's 45 deg and 2 (or ``x0``); the vehicle is built with ``kinematics_inputs=True``
    (exact partials of A and delta through the networks and the power).  A three-input surrogate (every
    NS model so far) is refused with a ValueError naming the five-input models.
    """
    if free_mach:
        mach_bounds = mach_design_bounds(mach_max, mach_bounds)
    else:
        mach_bounds = mach_bounds or (MACH_MIN_DEFAULT, MACH_LIMIT_DEFAULT)
    _check(mass, objective, payload, re_max, phi_max_deg, mach_bounds)
    _check_max_local_mach(max_local_mach)
    _check_span_frequency(max_span, frequency_range)
    kin_bounds = kinematics_design_bounds(surrogate) if free_kinematics else {}
    dom = training_domain(surrogate, k_convention)
    prob = vehicle_problem(1, model="vehicle", domain_check="ignore", surrogate=surrogate,
                           k_convention=k_convention, name=name, inertia=inertia,
                           **({"kinematics_inputs": True} if free_kinematics else {}))
    m = prob.model
    m.add_design_var("aspect_ratio", lower=dom["aspect_ratio"][0], upper=dom["aspect_ratio"][1], ref=4.0)
    m.add_design_var("reduced_frequency", lower=dom["reduced_frequency"][0], upper=dom["reduced_frequency"][1],
                     ref=0.4)
    if free_mach:
        m.add_design_var("mach_max", lower=mach_bounds[0], upper=mach_bounds[1], ref=0.1)
    for key, (lo, hi) in kin_bounds.items():
        m.add_design_var(key, lower=lo, upper=hi, ref=1.0 if key == "pitch_amplitude" else 2.0)
    cons = design_constraints(dom, re_max, phi_max_deg, max_local_mach, max_span, frequency_range)
    add_constraints(m, cons)
    if objective == "specific_power":
        m.add_objective("P_flexible_specific" if flexible else "P_specific", ref=100.0)
    else:
        m.add_design_var("battery_fraction", lower=0.0, upper=1.0, ref=1.0)
        m.add_constraint("payload", lower=payload, units="kg", ref=max(mass, 1e-12))
        cons["payload"] = (payload, None, "kg")
        m.add_objective("flight_time_flexible" if flexible else "flight_time", units="min", ref=-10.0)
    prob.driver = make_driver(driver, tol, maxiter, IPOPT_ACCEPTABLE if free_kinematics else None)
    prob.setup()
    prob.set_val("mass", mass, units="kg")
    x0 = dict(x0 or {})
    prob.set_val("aspect_ratio", x0.get("aspect_ratio", 0.5 * sum(dom["aspect_ratio"])))
    prob.set_val("reduced_frequency", x0.get("reduced_frequency", 0.5 * sum(dom["reduced_frequency"])))
    prob.set_val("mach_max", x0.get("mach_max", mach_max))    # a free M_max starts at its limit
    if objective == "flight_time":
        prob.set_val("battery_fraction", x0.get("battery_fraction", 0.5 * (1.0 - payload / mass)))
    from ..variables import VARIABLES
    for key in kin_bounds:                          # the paper's A = 45 deg (rad) and delta = 2
        prob.set_val(key, x0.get(key, VARIABLES[key].default))
    bounds = {"aspect_ratio": dom["aspect_ratio"], "reduced_frequency": dom["reduced_frequency"]}
    if free_mach:
        bounds["mach_max"] = tuple(mach_bounds)
    bounds.update(kin_bounds)
    if objective == "flight_time":
        bounds["battery_fraction"] = (0.0, 1.0)
    return DesignProblem(problem=prob, mass=mass, objective=objective, payload=payload, flexible=flexible,
                         free_mach=free_mach, re_max=re_max, phi_max_deg=phi_max_deg, bounds=bounds,
                         max_local_mach=max_local_mach, constraints=cons, max_span=max_span,
                         frequency_range=None if frequency_range is None else tuple(frequency_range),
                         free_kinematics=bool(free_kinematics))



def _nudge_inside(design, fraction=0.01):
    """Move every design variable of a :class:`DesignProblem` at least ``fraction`` of its range
    inside its bounds."""
    prob = design.problem
    for name, (lo, hi) in design.bounds.items():
        x = float(np.real(prob.get_val(name))[0])
        margin = fraction * (hi - lo)
        prob.set_val(name, min(max(x, lo + margin), hi - margin))


def _kinematics(prob):
    """(A in deg, delta) of a run problem: its inputs with ``kinematics_inputs``, else the fixed waveform's
    (the paper's 45 deg and 2, the options HoverVehicle is built with by default)."""
    from ..variables import VARIABLES
    try:
        return _value(prob, "pitch_amplitude", "deg"), _value(prob, "delta")
    except KeyError:
        return math.degrees(VARIABLES["pitch_amplitude"].default), float(VARIABLES["delta"].default)


def design_summary(prob):
    """The design point of a run design problem: variables (A in deg, delta: the paper's where they are not
    inputs), objective, constraints."""
    out = {k: _value(prob, k) for k in ("aspect_ratio", "reduced_frequency", "mach_max", "battery_fraction",
                                         "Re", "CL")}
    out["pitch_amplitude_deg"], out["delta"] = _kinematics(prob)
    out.update(mass_kg=_value(prob, "mass", "kg"), Phi_deg=_value(prob, "Phi", "deg"), R_m=_value(prob, "R", "m"),
               f_Hz=_value(prob, "f", "Hz"), P_total_W=_value(prob, "P_total", "W"),
               P_specific_W_per_kg=_value(prob, "P_specific", "W/kg"),
               P_flexible_specific_W_per_kg=_value(prob, "P_flexible_specific", "W/kg"),
               flight_time_min=_value(prob, "flight_time", "min"),
               flight_time_flexible_min=_value(prob, "flight_time_flexible", "min"),
               payload_kg=_value(prob, "payload", "kg"), local_mach_max=_value(prob, "local_mach_max"))
    return out


def run_design(design, restarts=1):
    """Run the driver of a :class:`DesignProblem`; returns the design summary plus success, wall_s, iterations,
    objective evaluations and gradient evaluations (analytic totals), summed over the attempts.

    A run that ends unsuccessfully (seen: SLSQP's "positive directional derivative for linesearch" when
    started with k and M_max exactly on their lower bounds) is restarted from where it stopped, moved 1 %
    of each variable's range inside its bounds, up to ``restarts`` times (the last one is reported where it
    stopped); ``attempts`` says how many
    runs it took.  ``binding``: the active constraints and bounds (:func:`active_constraints`)."""
    prob = design.problem
    t0 = time.perf_counter()
    evals = derivs = iters = 0
    for attempt in range(1, restarts + 2):
        result = prob.run_driver()
        evals += int(result.model_evals)
        derivs += int(result.deriv_evals)
        iters += max(int(getattr(result, "iter_count", 0) or 0), 0)
        if result.success or attempt == restarts + 1:
            break
        _nudge_inside(design)       # not after the last attempt: the summary reports the point it stopped at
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
