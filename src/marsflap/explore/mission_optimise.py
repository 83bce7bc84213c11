"""Mission optimisation: the lightest vehicle for a payload and a flight time over AR and k
(:func:`minimise_gross_mass`, SLSQP or IPOPT on analytic totals from the lightest point of a 3 x 3
grid), with the tip Mach number chosen by a bounded 1-D search around it
(:func:`minimise_gross_mass_tip_speed`), and the actuator class as a discrete choice
(:func:`actuator_doe`).  The mission problem, its report and grids are :mod:`marsflap.explore.mission`.
"""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import ACTUATOR_CLASSES, MISSION_DEFAULTS, actuator_class
from .mission import gross_mass_grid, mission_problem, mission_report, set_mission

_D = MISSION_DEFAULTS     # one table with ``marsflap mission`` (physics.mass_budget)

AR_BOUNDS = (2.0, 6.0)
K_BOUNDS = (0.2, 0.6)


def minimise_gross_mass(payload, flight_time, eta=_D["eta"], actuator=_D["actuator"], start=None,
                        options=None, tol=1e-8, maxiter=50, free_mach=False, mach_max=0.1, max_span=None,
                        frequency_range=None, max_local_mach=None, driver=None, free_kinematics=False, **inputs):
    """Minimum gross mass over AR in [2, 6] and k in [0.2, 0.6] (the paper's design space) for one
    mission: ScipyOptimizeDriver SLSQP, or ``driver='IPOPT'`` (:class:`~marsflap.explore.ipopt_driver.
    CasadiIpoptDriver`, which backs off from a design whose budget does not close, where SLSQP stops
    with the error), with analytic total derivatives through both Newton loops.  ``driver`` None:
    SLSQP with a fixed tip Mach number, IPOPT with a free one (a slower tip needs more torque, so the
    lightest vehicle can lie next to designs that do not close).  For a free tip Mach number
    :func:`minimise_gross_mass_tip_speed` (a 1-D search around this fixed-M solve) is faster and
    robust; ``free_mach=True`` here is the all-at-once formulation (slow: minutes).

    ``free_mach``: the tip Mach number is a design variable in (MACH_MIN_DEFAULT, ``mach_max``), the
    user's limit as its upper bound; else it is ``mach_max`` (the paper's equality).  Constraints
    (:func:`marsflap.explore.design_limits.design_constraints`): Re in the training domain, Phi <= 90 deg,
    and where given the span R <= ``max_span`` (m), f within ``frequency_range`` (Hz), local Mach
    number <= ``max_local_mach``.

    ``start`` (AR, k) or (AR, k, M); None: the lightest point of a 3 x 3 grid (x 3 tip Mach numbers when
    free; :func:`gross_mass_grid`) that meets the span and frequency limits, which also raises
    InfeasibleMissionError (the message of the grid's centre) when no grid point closes.
    ``free_kinematics`` (issue 22): the pitch amplitude A and rotation shape delta of eq. 4 are design
    variables too, started at ``inputs``' (or the paper's 45 deg and 2) and bounded by
    :func:`~marsflap.explore.design_limits.kinematics_design_bounds` of the surrogate (``options``, with
    ``kinematics_inputs``); the grid start is at the starting kinematics.
    Returns a dict (aspect_ratio, reduced_frequency, mach_max, gross_mass_kg, success, iterations,
    binding (the active limits, :func:`marsflap.explore.design_limits.active_limits`), report)."""
    from .design_limits import MACH_MIN_DEFAULT
    if free_mach and not MACH_MIN_DEFAULT < mach_max < 1.0:
        raise ValueError(f"mach_max = {mach_max!r} (the tip Mach limit) must lie in ({MACH_MIN_DEFAULT:g}, 1)")
    cons = _mission_constraints(options, max_span, frequency_range, max_local_mach)
    machs = (tuple(np.geomspace(MACH_MIN_DEFAULT, mach_max, 3)[::-1]) if free_mach else (mach_max,))
    if start is None:
        start = _grid_start(payload, flight_time, machs, cons, eta, actuator, options, **inputs)[0]
    start = tuple(start) + (() if len(start) == 3 else (mach_max,))
    return _minimise_at(payload, flight_time, start, cons, eta, actuator, options, tol, maxiter,
                        free_mach=free_mach, mach_max=mach_max, driver=driver, free_kinematics=free_kinematics,
                        **inputs)[0]


def _mission_constraints(options, max_span, frequency_range, max_local_mach):
    """The design constraints of a mission optimisation (:func:`marsflap.explore.design_limits.design_constraints`
    in the training domain of the mission's surrogate and k convention)."""
    from .design_limits import design_constraints, training_domain
    opts = dict(options or {})
    dom = training_domain(opts.get("surrogate", "default"), opts.get("k_convention", "paper"))
    return design_constraints(dom, re_max=dom["Re"][1], max_local_mach=max_local_mach, max_span=max_span,
                              frequency_range=frequency_range)


def _grid_start(payload, flight_time, machs, cons, eta, actuator, options, raise_infeasible=True, **inputs):
    """The lightest closed point (AR, k, M) of the 3 x 3 AR x k grid at each tip Mach number of ``machs``
    (:func:`gross_mass_grid`) that meets the span, frequency and local-Mach limits of ``cons``.  Returns
    (start, {M: lightest grid mass or NaN}); no closed point: InfeasibleMissionError with the message
    of the grid's centre (``raise_infeasible``), else start None."""
    from ..groups.mission_sizing import InfeasibleMissionError
    ARs, ks = np.linspace(*AR_BOUNDS, 3), np.linspace(*K_BOUNDS, 3)
    best, centre, per_mach = None, None, {}
    for M in machs:
        grid, messages, rec = gross_mass_grid(payload, flight_time, ARs, ks, eta=eta, actuator=actuator,
                                              options=options, details=True, mach_max=M, **inputs)
        centre = centre or messages[1, 1]
        ok = np.isfinite(grid) & _within(rec, cons)
        per_mach[float(M)] = float(np.min(grid[ok])) if np.any(ok) else np.nan
        if np.any(ok):
            i, j = np.unravel_index(np.argmin(np.where(ok, grid, np.inf)), grid.shape)
            if best is None or grid[i, j] < best[0]:
                best = (grid[i, j], (float(ARs[i]), float(ks[j]), float(M)))
    if best is None:
        if not raise_infeasible:
            return None, per_mach
        levels = f" x M_tip {[round(float(M), 4) for M in machs]}" if len(machs) > 1 else ""
        raise InfeasibleMissionError(f"{centre} (and at every point of the AR x k grid "
                                     f"{[float(a) for a in ARs]} x {[float(k) for k in ks]}{levels}"
                                     + (" that meets the span and frequency limits)" if len(cons) > 2 else ")"))
    return best[1], per_mach


def _minimise_at(payload, flight_time, start, cons, eta, actuator, options, tol=1e-8, maxiter=50,
                 free_mach=False, mach_max=0.1, driver=None, free_kinematics=False, **inputs):
    """One optimisation of the gross mass from ``start`` (AR, k, M); the tip Mach number held at
    start[2] unless ``free_mach``.  Returns (result dict of :func:`minimise_gross_mass`, the run Problem,
    the design-variable bounds)."""
    from .design_limits import MACH_MIN_DEFAULT, active_limits, add_constraints, make_driver
    prob = mission_problem(1, actuator=actuator, **dict(options or {}))
    bounds = {"aspect_ratio": AR_BOUNDS, "reduced_frequency": K_BOUNDS}
    prob.model.add_design_var("aspect_ratio", lower=AR_BOUNDS[0], upper=AR_BOUNDS[1])
    prob.model.add_design_var("reduced_frequency", lower=K_BOUNDS[0], upper=K_BOUNDS[1])
    if free_mach:
        bounds["mach_max"] = (MACH_MIN_DEFAULT, mach_max)
        prob.model.add_design_var("mach_max", lower=MACH_MIN_DEFAULT, upper=mach_max, ref=0.1)
    if free_kinematics:
        from .design_limits import kinematics_design_bounds
        opts = dict(options or {})
        if not opts.get("kinematics_inputs"):
            raise ValueError("free_kinematics needs options={'kinematics_inputs': True, 'surrogate': <five-input>}")
        for key, (lo, hi) in kinematics_design_bounds(opts.get("surrogate", "default")).items():
            bounds[key] = (lo, hi)
            prob.model.add_design_var(key, lower=lo, upper=hi, ref=1.0 if key == "pitch_amplitude" else 2.0)
    add_constraints(prob.model, cons)
    prob.model.add_objective("mass", units="kg", scaler=1.0 / max(payload, 1e-3))
    driver = driver or ("IPOPT" if free_mach else "SLSQP")
    prob.driver = make_driver(driver, tol, maxiter)
    prob.setup()
    set_mission(prob, payload, flight_time, start[0], start[1], eta, mach_max=start[2], **inputs)
    result = prob.run_driver()
    success = bool(result.success) if hasattr(result, "success") else not result
    rec = mission_report(prob)
    binding = active_limits(prob, bounds, cons)
    rec["binding"] = binding
    res = {"aspect_ratio": rec["aspect_ratio"], "reduced_frequency": rec["reduced_frequency"],
           "mach_max": rec["mach_max"], "gross_mass_kg": rec["gross_mass_kg"], "success": success,
           "iterations": int(prob.driver.iter_count), "binding": binding, "driver": driver,
           **{k: rec[k] for k in ("pitch_amplitude_deg", "delta") if k in rec},
           "constraints": {k: {"lower": lo, "upper": hi, "units": u} for k, (lo, hi, u) in cons.items()},
           "report": rec}
    return res, prob, bounds


def minimise_gross_mass_tip_speed(payload, flight_time, eta=_D["eta"], actuator=_D["actuator"], options=None,
                                  mach_max=0.1, mach_min=None, max_span=None, frequency_range=None,
                                  max_local_mach=None, start=None, tol=1e-8, maxiter=50, xtol=0.04,
                                  max_solves=10, free_kinematics=False, **inputs):
    """Minimum gross mass of a mission with the tip Mach number chosen in [``mach_min``, ``mach_max``]
    (default lower end :data:`marsflap.explore.design_limits.MACH_MIN_DEFAULT`; ``mach_max`` the user's limit,
    eq. 8 as an upper bound): a bounded 1-D search over ln M
    (:func:`marsflap.explore.scalar_search.bounded_scalar_search`) around the fixed-M optimisation over AR
    and k (:func:`minimise_gross_mass`, SLSQP on analytic totals).

    Why not one optimisation over (AR, k, M): a slower tip needs more torque (about P/f ~ 1/M), so the
    torque-sized actuators grow and the lightest vehicle lies next to tip speeds at which the budget does
    not close: SLSQP stops with the error when it steps there, IPOPT backs off but takes minutes.  And
    the minimum mass g(M) has kinks (the actuator is sized by max(P/p_s, M/tau_s); the optimum over AR
    sits on the switch), so the search uses values, not slopes.

    The first solve is at ``mach_max`` from the lightest closed point of the 3 x 3 AR x k grid there
    (the grid at three lower tip Mach numbers, geometric down to ``mach_min``, where none closes at the
    limit: the search then starts at the lightest of them; InfeasibleMissionError with the grid centre's
    message where none closes at any).  A tip Mach number whose fixed-M optimisation does not close
    (or stops with an analysis error) counts as infinitely heavy and is recorded with its message.
    Each solve starts from the optimum at the nearest solved tip Mach number.  g is taken to have one
    minimum in the interval (less aerodynamic power against more torque as the tip slows down).
    ``xtol``: width in ln M of the final bracket (0.04: M to about +-2 %); ``max_solves``: most
    fixed-M solves.  ``start`` (AR, k): skip the grid and start at ``mach_max`` there.

    Returns the result dict of :func:`minimise_gross_mass` at the lightest closed point, its
    ``binding`` with the tip Mach number's bound where that point is on it ('tip Mach number at its
    limit'), and ``tip_mach``: {mode 'free', limit, lower, chosen, at_limit, gross_mass_at_limit_kg
    (None where the limit does not close or was not solved), solves, stopped (why), wall_s,
    evaluations: [{mach_max, gross_mass_kg (None: not closed), aspect_ratio, reduced_frequency,
    success, message}] in the order solved}."""
    import math
    import time
    from ..groups.mission_sizing import InfeasibleMissionError
    from .design_limits import LIMIT_LABELS, MACH_MIN_DEFAULT
    from .scalar_search import bounded_scalar_search
    lo_M = MACH_MIN_DEFAULT if mach_min is None else float(mach_min)
    if not (np.isfinite(mach_max) and 0.0 < lo_M < mach_max < 1.0):
        raise ValueError(f"mach_max = {mach_max!r} (the tip Mach limit) must lie in ({lo_M:g}, 1) for a chosen "
                         f"tip speed (its lower end mach_min = {lo_M:g})")
    if not (xtol > 0 and int(max_solves) >= 1):
        raise ValueError(f"xtol = {xtol!r} and max_solves = {max_solves!r} must be positive")
    t0 = time.perf_counter()
    cons = _mission_constraints(options, max_span, frequency_range, max_local_mach)
    if start is not None:
        start = (float(start[0]), float(start[1]), float(mach_max))
    else:
        start, _ = _grid_start(payload, flight_time, (mach_max,), cons, eta, actuator, options,
                               raise_infeasible=False, **inputs)
        if start is None:
            lower = tuple(float(M) for M in np.geomspace(lo_M, mach_max, 4)[:-1][::-1])
            start, _ = _grid_start(payload, flight_time, (float(mach_max),) + lower, cons, eta, actuator,
                                   options, **inputs)
    u_lo, u_hi = math.log(lo_M), math.log(mach_max)
    exact = {u_lo: lo_M, u_hi: float(mach_max), math.log(start[2]): start[2]}
    solved = {}           # ln M -> evaluation (with '_res' where closed)
    evaluations = []

    def nearest_design(u):
        closed = [(abs(v - u), e) for v, e in solved.items() if "_res" in e]
        if not closed:
            return start[:2]
        e = min(closed, key=lambda t: t[0])[1]
        return (e["aspect_ratio"], e["reduced_frequency"])

    def mass_at(u):
        M = exact.get(u, math.exp(u))
        entry = {"mach_max": M, "gross_mass_kg": None, "aspect_ratio": None, "reduced_frequency": None,
                 "success": False, "message": ""}
        design = nearest_design(u)
        try:
            res, _, _ = _minimise_at(payload, flight_time, (design[0], design[1], M), cons, eta, actuator,
                                     options, tol, maxiter, free_kinematics=free_kinematics, **inputs)
            entry.update(gross_mass_kg=res["gross_mass_kg"], aspect_ratio=res["aspect_ratio"],
                         reduced_frequency=res["reduced_frequency"], success=res["success"])
            entry["_res"] = res
        except (InfeasibleMissionError, om.AnalysisError) as err:
            entry["message"] = str(err).splitlines()[0] if str(err) else type(err).__name__
        solved[u] = entry
        evaluations.append(entry)
        return np.inf if entry["gross_mass_kg"] is None else entry["gross_mass_kg"]

    u, m, info = bounded_scalar_search(mass_at, u_lo, u_hi, math.log(start[2]), xtol=xtol, max_evals=max_solves)
    if not np.isfinite(m):
        raise InfeasibleMissionError(f"{evaluations[0]['message']} (and the optimisation over AR and k closes "
                                     f"at none of the tip Mach numbers {[round(e['mach_max'], 4) for e in evaluations]})")
    res = dict(solved[u]["_res"])
    binding = list(res["binding"])
    for side, u_b, bound in (("upper", u_hi, mach_max), ("lower", u_lo, lo_M)):
        if u == u_b:
            binding.append({"name": "mach_max", "kind": "bound", "side": side, "value": res["mach_max"],
                            "limit": float(bound), "units": None,
                            "description": LIMIT_LABELS.get(("mach_max", side), f"tip Mach number at its {side} bound")})
    res["binding"] = binding
    res["report"] = dict(res["report"], binding=binding)
    at_limit = solved.get(u_hi)
    res["tip_mach"] = {
        "mode": "free", "limit": float(mach_max), "lower": lo_M, "chosen": res["mach_max"], "at_limit": u == u_hi,
        "gross_mass_at_limit_kg": None if at_limit is None else at_limit["gross_mass_kg"],
        "solves": len(evaluations), "stopped": info["stopped"], "wall_s": time.perf_counter() - t0,
        "evaluations": [{k: v for k, v in e.items() if not k.startswith("_")} for e in evaluations]}
    return res


def _within(rec, cons):
    """Mask of grid points that meet the span, frequency and local-Mach limits of ``cons`` (the start of
    :func:`minimise_gross_mass`; Re and Phi are left to the optimiser)."""
    ok = np.ones_like(rec["R_m"], dtype=bool)
    for name, key in (("R", "R_m"), ("f", "f_Hz"), ("local_mach_max", "local_mach_max")):
        if name in cons:
            lo, hi, _ = cons[name]
            v = rec[key]
            ok &= np.where(np.isfinite(v), (v >= (lo if lo is not None else -np.inf))
                           & (v <= (hi if hi is not None else np.inf)), False)
    return ok


def actuator_doe(payload, flight_time, eta=0.0, classes=None, options=None, **inputs):
    """The actuator class as a discrete choice: minimise the gross mass for every class (a DOE over the
    classes, each an SLSQP optimisation over AR and k) and rank them.  Returns a list of dicts sorted by
    gross mass; an infeasible class is recorded with its message and mass NaN."""
    from ..groups.mission_sizing import InfeasibleMissionError
    results = []
    for name in classes or ACTUATOR_CLASSES:
        actuator_class(name)
        try:
            res = minimise_gross_mass(payload, flight_time, eta=eta, actuator=name, options=options, **inputs)
            res["message"] = ""
        except InfeasibleMissionError as err:
            res = {"aspect_ratio": np.nan, "reduced_frequency": np.nan, "gross_mass_kg": np.nan,
                   "success": False, "iterations": 0, "message": str(err)}
        res["actuator"] = name
        results.append(res)
    return sorted(results, key=lambda r: (np.isnan(r["gross_mass_kg"]), r["gross_mass_kg"]))
