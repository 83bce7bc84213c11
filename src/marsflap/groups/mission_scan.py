"""The feasibility scan of the mass spiral: the start of :class:`~marsflap.groups.mission_sizing.MissionSizing`'s
outer Newton (its ``guess_nonlinear``) and of the mission studies in :mod:`marsflap.explore.mission`.

The mass spiral of a mission is the open loop m -> m_required(m) of
:class:`~marsflap.groups.mission_budget.MissionBudget`; a closed design is a fixed point
m_required(m) = m.  Near the fixed masses (payload + avionics) m_required > m; the wing, structure,
actuator and battery fractions then decide whether the budget closes: if their sum stays below one
long enough there is a (lighter, stable) fixed point, else none.  :func:`find_fixed_point` scans the
open loop over log-spaced masses (one vectorised HoverVehicle run), returns the lighter fixed point as
the outer Newton's start, or raises :class:`~marsflap.groups.mission_budget.InfeasibleMissionError`
naming the binding limit.
"""

import numpy as np
import openmdao.api as om

from .mission_budget import InfeasibleMissionError, MissionBudget, check_mission_inputs, mission_checked
from .subproblem import new_problem, set_inputs

_BUDGET_PROBLEMS = {}

#: outputs read from the open-loop scan (kg)
SPIRAL_OUTPUTS = ("mass_required", "m_wings", "m_actuators", "m_structure", "m_battery")


class _ScanBudget(MissionBudget):
    """The scan's open-loop budget: its mission inputs were checked where they entered the scan
    (:func:`mass_spiral`, :func:`find_fixed_point`), so its components leave them alone."""

    @property
    def checked_inputs(self):
        return mission_checked(self.options["wing_mass_model"])


def _budget_problem(options, n):
    key = (tuple(sorted(options.items())), n)
    if key not in _BUDGET_PROBLEMS:
        if len(_BUDGET_PROBLEMS) > 8:
            _BUDGET_PROBLEMS.clear()
        prob = new_problem(_ScanBudget(num_nodes=n, domain_check="ignore", **options), "budget")
        prob.setup()
        _BUDGET_PROBLEMS[key] = prob
    return _BUDGET_PROBLEMS[key]


def mass_spiral(values, options, masses):
    """Evaluate the open-loop budget of N missions at P masses each.

    ``values``: {promoted input: array (N,)} in the units of
    :data:`~marsflap.groups.mission_budget.MISSION_INPUTS` (plus ``wing_mass_fraction`` or
    ``wing_areal_density``); ``options``: MissionBudget options; ``masses``: array (N, P) in kg.
    Returns {name: array (N, P)} for ``mass`` and :data:`SPIRAL_OUTPUTS` (kg) and ``out_of_domain``
    (bool: outside the surrogates' training domain).  The values are range-checked here, where they
    enter (:func:`~marsflap.groups.mission_budget.check_mission_inputs`)."""
    check_mission_inputs(values)
    return _spiral(values, options, masses)


def _spiral(values, options, masses):
    """:func:`mass_spiral` of values already checked."""
    masses = np.atleast_2d(np.asarray(masses, float))
    N, P = masses.shape
    prob = _budget_problem(options, N * P)
    set_inputs(prob, {name: np.repeat(np.broadcast_to(np.asarray(v, float), (N,)), P) for name, v in values.items()})
    prob.set_val("mass", masses.ravel(), units="kg")
    try:
        prob.run_model()
    except om.AnalysisError as err:
        raise om.AnalysisError(f"feasibility scan of the mass spiral failed: {err}") from None
    out = {"mass": masses}
    for name in SPIRAL_OUTPUTS:
        out[name] = prob.get_val(name, units="kg").reshape(N, P).copy()
    ood = np.asarray(prob.get_val("out_of_domain"), bool) | np.asarray(prob.get_val("aero_out_of_domain"), bool)
    out["out_of_domain"] = ood.reshape(N, P)
    out["P_electric"] = prob.get_val("P_electric", units="W").reshape(N, P).copy()
    return out


def light_root(masses, closure, valid):
    """Lighter fixed point of one spiral on a grid: the first sign change of ``closure`` =
    m_required/m - 1 from + to - between two valid neighbours, interpolated linearly in ln m.
    Returns the mass or None."""
    for i in range(len(masses) - 1):
        if not (valid[i] and valid[i + 1]):
            continue
        g0, g1 = closure[i], closure[i + 1]
        if g0 > 0 >= g1:
            x0, x1 = np.log(masses[i]), np.log(masses[i + 1])
            return float(np.exp(x0 + (x1 - x0) * g0 / (g0 - g1)))
    if valid[0] and closure[0] <= 0:
        return float(masses[0])
    return None


def _diagnose(sp, j, values):
    """The message of an infeasible mission (node j of a spiral)."""
    m = sp["mass"][j]
    valid = ~sp["out_of_domain"][j]
    fixed = values["m_payload"][j] + values["m_avionics"][j]
    t_min = values["flight_time_required"][j] / 60.0
    g = lambda x: f"{x * 1e3:.4g} g"  # noqa: E731
    if not np.any(valid):
        return (f"infeasible mission: no vehicle between {g(m[0])} and {g(m[-1])} lies inside the surrogate "
                f"training domain (AR = {values['aspect_ratio'][j]:g}, k = {values['reduced_frequency'][j]:g})")
    fb = sp["m_battery"][j] / m
    fa = sp["m_actuators"][j] / m
    fw = sp["m_wings"][j] / m
    fs = sp["m_structure"][j] / m
    cap = (1.0 - fb - fa - fw - fs) * m
    mv = m[valid]
    if np.all(fb[valid] >= 1.0):
        i = int(np.argmin(np.where(valid, fb, np.inf)))
        return (f"infeasible mission: battery fraction needed > 1: for {t_min:.4g} min the battery alone "
                f"outweighs the vehicle at every gross mass from {g(mv[0])} to {g(mv[-1])} (least "
                f"m_battery/m = {fb[i]:.3g} at {g(m[i])}, electrical power {sp['P_electric'][j][i] / m[i]:.4g} W/kg, "
                f"specific energy {values['specific_energy'][j] / 1e3:g} kJ/kg x depth of discharge "
                f"{values['depth_of_discharge'][j]:g})")
    if np.all(fa[valid] >= 1.0):
        i = int(np.argmin(np.where(valid, fa, np.inf)))
        grows = fa[valid][-1] > fa[valid][0]
        limit = "actuator mass grows faster than lift" if grows else "actuator mass exceeds what the lift carries"
        return (f"infeasible mission: {limit}: the actuators alone outweigh the "
                f"vehicle at every gross mass from {g(mv[0])} to {g(mv[-1])} (least m_actuators/m = {fa[i]:.3g} "
                f"at {g(m[i])}, specific power {values['specific_power'][j]:g} W/kg, torque density "
                f"{values['torque_density'][j]:g} N m/kg)")
    i = int(np.argmax(np.where(valid, cap, -np.inf)))
    share = (f"battery {fb[i]:.1%}, actuators {fa[i]:.1%}, wings {fw[i]:.1%}, structure {fs[i]:.1%} of the "
             f"gross mass")
    last_valid = int(np.flatnonzero(valid)[-1])
    if i == last_valid:
        where = ("the surrogate training domain ends" if last_valid < len(m) - 1
                 else "the scan ends (scan_max_mass)")
        return (f"infeasible mission: no fixed point of the mass spiral inside the surrogate training domain: "
                f"payload + avionics = {g(fixed)}, the carrying capacity still grows at {g(m[i])} where {where} "
                f"({share})")
    k = min(i + 1, len(m) - 1)
    dfa, dfb = fa[k] - fa[i], fb[k] - fb[i]
    if dfa >= dfb or fa[i] + fw[i] + fs[i] >= 1.0:
        limit = "actuator mass grows faster than lift"
    else:
        limit = f"battery fraction needed > {1.0 - fa[i] - fw[i] - fs[i]:.3g} (what wings, structure and actuators leave)"
    return (f"infeasible mission: {limit}: payload + avionics = {g(fixed)} but this design carries at most "
            f"{g(max(cap[i], 0.0))} for {t_min:.4g} min, at a gross mass of {g(m[i])} ({share})")


def find_fixed_point(values, options, n_points=25, max_mass=5.0, raise_errors=True):
    """Lighter fixed point of the mass spiral of each mission (kg, array (N,)), from a scan of the
    open loop over ``n_points`` log-spaced masses from 1.02 (payload + avionics) to ``max_mass``.

    Raises :class:`~marsflap.groups.mission_budget.InfeasibleMissionError` naming the binding limit
    (or, with ``raise_errors=False``, returns NaN there and the messages as a second value)."""
    values = {k: np.atleast_1d(np.asarray(v, float)) for k, v in values.items()}
    check_mission_inputs(values)              # the one range check of a mission solve's inputs
    N = max(len(v) for v in values.values())
    values = {k: np.broadcast_to(v, (N,)).copy() for k, v in values.items()}
    fixed = values["m_payload"] + values["m_avionics"]
    for j in range(N):
        if not fixed[j] > 0:
            raise ValueError(f"m_payload + m_avionics = {fixed[j]:g} kg (node {j}) must be > 0: a mission "
                             "needs a fixed mass to size the vehicle around")
        if not 1.02 * fixed[j] < max_mass:
            msg = (f"infeasible mission: payload + avionics = {fixed[j] * 1e3:.4g} g reach the largest vehicle "
                   f"considered (scan_max_mass = {max_mass * 1e3:.4g} g)")
            if raise_errors:
                raise InfeasibleMissionError(msg)
    lo = np.maximum(1.02 * fixed, 1e-4)
    masses = np.exp(np.linspace(np.log(lo), np.log(np.maximum(max_mass, 1.1 * lo)), n_points).T)  # (N, P)
    sp = _spiral(values, options, masses)
    closure = sp["mass_required"] / sp["mass"] - 1.0
    out = np.full(N, np.nan)
    messages = [None] * N
    roots = [light_root(masses[j], closure[j], ~sp["out_of_domain"][j]) for j in range(N)]
    # a narrow feasible window can fall between scan points: rescan around the best closure, twice
    window = {j: (masses[j], closure[j], ~sp["out_of_domain"][j]) for j in range(N) if roots[j] is None}
    for _ in range(2):
        todo = [j for j in window if roots[j] is None and np.any(window[j][2])]
        if not todo:
            break
        rows = []
        for j in todo:
            m, c, ok = window[j]
            i = int(np.argmin(np.where(ok, c, np.inf)))
            rows.append(np.exp(np.linspace(np.log(m[max(i - 1, 0)]), np.log(m[min(i + 1, len(m) - 1)]), n_points)))
        sub = {k: v[todo] for k, v in values.items()}
        fine = _spiral(sub, options, np.array(rows))
        fc = fine["mass_required"] / fine["mass"] - 1.0
        for r, j in enumerate(todo):
            window[j] = (fine["mass"][r], fc[r], ~fine["out_of_domain"][r])
            roots[j] = light_root(*window[j])
    for j in range(N):
        root = roots[j]
        if root is None:
            messages[j] = _diagnose(sp, j, values)
            if raise_errors:
                raise InfeasibleMissionError(messages[j] + (f" (node {j})" if N > 1 else ""))
        else:
            out[j] = root
    return out if raise_errors else (out, messages)
