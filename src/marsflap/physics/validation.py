"""Input checks shared by the physics functions and components.

Every check names the variable, the offending value and the allowed range (DESIGN.md,
"Bad input gets a clear error").  The ranges of marsflap's public variables are in the variable
table, :mod:`marsflap.variables`.  Components call them with ``error=om.AnalysisError`` inside
a run; set-up code lets them raise ``ValueError``.
"""

import numpy as np


#: An inclusive bound also accepts values this far beyond it, relative to the bound's size: OpenMDAO's
#: finite-difference probes (``check_partials``, ``openmdao check -c sparsity``) step an input that sits on
#: its bound (efficiency = 1, battery_fraction = 1) outward by a random 1e-9 relative perturbation plus an
#: absolute 1e-6 step, and must be able to evaluate there.  A bound of 0 gets no slack, and bad input
#: from a user is far outside it.
INCLUSIVE_BOUND_RTOL = 1e-5


def format_value(x):
    """``x`` as an error message shows it: unrounded (the shortest text that reads back as the same
    float, so an out-of-range value never looks in range), without numpy's type wrapper, and without
    a trailing ``.0``: 2000, 1e-320, 1.0000000000000002, nan."""
    x = np.real(x)
    try:
        text = repr(float(x))
    except (TypeError, ValueError):
        return str(x)
    return text[:-2] if text.endswith(".0") else text


def _range_text(low, high, low_inclusive, high_inclusive):
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    return f"{'[' if low_inclusive else '('}{lo}, {hi}{']' if high_inclusive else ')'}"


def check_finite(name, value, error=ValueError, allowed=None):
    """Raise ``error`` if any entry of ``value`` is NaN or infinite (``allowed``: the allowed range's
    text, for the message)."""
    real = np.atleast_1d(np.real(np.asarray(value)))
    bad = ~np.isfinite(real)
    if np.any(bad):
        i = int(np.flatnonzero(bad.ravel())[0])
        where = f"; the allowed range is {allowed}" if allowed else ""
        raise error(f"{name} must be finite; got {format_value(real.ravel()[i])} at node {i}{where}")


def check_range(name, value, low=None, high=None, low_inclusive=True, high_inclusive=True,
                error=ValueError, units=""):
    """Raise ``error`` unless ``low <= value <= high`` (bounds optional, inclusivity selectable; an
    inclusive bound has the slack :data:`INCLUSIVE_BOUND_RTOL`).  The message names the variable, its
    value (:func:`format_value`), the node and the allowed range."""
    u = f" {units}" if units else ""
    allowed = _range_text(low, high, low_inclusive, high_inclusive) + u
    check_finite(name, value, error, allowed=allowed)
    v = np.real(np.atleast_1d(np.asarray(value, dtype=complex if np.iscomplexobj(value) else float)))
    bad = np.zeros(v.shape, dtype=bool)
    if low is not None:
        bad |= (v < low - INCLUSIVE_BOUND_RTOL * abs(low)) if low_inclusive else (v <= low)
    if high is not None:
        bad |= (v > high + INCLUSIVE_BOUND_RTOL * abs(high)) if high_inclusive else (v >= high)
    if np.any(bad):
        i = int(np.flatnonzero(bad.ravel())[0])
        raise error(f"{name} = {format_value(v.ravel()[i])}{u} (node {i}) is outside the allowed range "
                    f"{allowed}")
