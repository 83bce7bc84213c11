"""A bounded 1-D minimiser from function values alone (:func:`bounded_scalar_search`): bracketing, then
parabolic and golden-section steps; used for the tip Mach number of a mission
(:func:`marsflap.explore.mission_optimise.minimise_gross_mass_tip_speed`)."""

import math

import numpy as np

GOLDEN = 0.5 * (1.0 + math.sqrt(5.0))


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

