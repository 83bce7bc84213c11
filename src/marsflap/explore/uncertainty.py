"""Bands on the numbers of a sized design: the data's stated precision and the ensemble spread of the
surrogate coefficients (<CL>, C_P,flap, C_P,pitch), propagated through the Newton-solved model.

The bands are **precision** bands: they hold the NS data's distance to marsflap's own finer meshes,
not the distance of the NS set-up to an independent reference.  That accuracy (against Li & Nabawy
2022, :func:`marsflap.surrogate.registry.validation`) is named in every band's source
(:data:`NOT_IN_BAND`) but not added: it is measured at three points of their sweep only (+13 % at
AR 3 / Re 100, +20 % at AR 1.5 / Re 100, +7 % at AR 3 / Re 1000), a gap that shrinks with Re and is
not explained.

Inputs, per coefficient q (:data:`QUANTITIES`), as relative errors:

* the **data precision** e_data,q that the model's training data state: the ``combined_error`` of the
  mesh-corrected data (leave-one-out and target uncertainty, an rms relative error,
  :func:`marsflap.campaign.mesh_correction.combined_error`), read from the manifest of the model's
  <CL> network, where :func:`marsflap.surrogate.registry.describe` reads it (:func:`stated_precision`).
  An rms error is taken here as the half-width of the band (a one-sigma band, not a bound); a model
  whose data state no such number (e.g. 'navier-stokes', 'quasi-steady') has e_data = 0 and its bands
  say so.
* the **ensemble spread** e_spread,q, the disagreement of the networks of the ensemble (the std of
  their predictions) relative to the mean, at the design (:func:`ensemble_spread`).  It is the
  networks' own scatter, not an accuracy: the band names it separately.

They are combined root-sum-square per coefficient, e_q = sqrt(e_data,q^2 + e_spread,q^2) (taken as
independent), and propagated **linearised** with OpenMDAO's analytic total derivatives
(``Problem.compute_totals``, through the sizing Newton loop and, for a mission, the gross-mass Newton
loop around it) of every reported output y with respect to the multiplicative error factors of the
model: ``CL_factor`` (:class:`~marsflap.components.wing_lift.WingLift`, where <CL> enters the lift
balance, so Re, c, R, f move with it) and ``CP_aero_flap_factor``, ``CP_aero_pitch_factor``
(:class:`~marsflap.components.flapping_power.FlappingPower`, the aerodynamic power of each axis).
With the elasticity s_y,q = (dy/df_q) f_q / y at the solved point, the relative half-width is

    r_y = sqrt( sum_q (s_y,q e_q)^2 )            (the three coefficients' errors taken as independent)

and the band is y (1 -/+ r_y).  The linearisation is checked against direct re-solves at
f_q = 1 -/+ e_q (tests/explore/test_uncertainty.py).

A lift margin M (:func:`lift_margin_factor`) sizes with ``CL_factor`` = 1/M, i.e. the lift at the
surrogate's <CL> is M times the weight; 'band' sets M = 1/(1 - e_CL), the vehicle then hovers at the
lower end of the <CL> band (e_CL as above, its spread at the design sized without margin).
"""

import math
import warnings

import numpy as np

from ..surrogate import registry

#: the coefficients whose errors are propagated: name -> (error-factor input of the model, label)
QUANTITIES = {"CL": ("CL_factor", "<CL>"), "CP_aero_flap": ("CP_aero_flap_factor", "C_P,flap"),
              "CP_aero_pitch": ("CP_aero_pitch_factor", "C_P,pitch")}

#: what the bands leave out (the precision/accuracy split of issue 19), in every band's method
NOT_IN_BAND = ("a precision band: the NS set-up's accuracy against a published computation (Li & Nabawy "
               "2022, at Re 100 and 1000; the model's description states it) is not in it")
#: what "data precision" is, in the method texts
DATA_PRECISION = ("data precision (the error the model's data state: for mesh-corrected NS data their combined "
                  "rms error against finer meshes, for the low-fidelity quasi-steady models their rms difference "
                  "to the NS data; taken as the band half-width)")
#: the model spread in the method texts (a Gaussian process's is its posterior std, registry.SPREAD_LABELS)
SPREAD = "ensemble spread (network disagreement; a Gaussian process's posterior std)"
#: how the bands are computed, for tables and JSON
METHOD = ("linearised: OpenMDAO analytic total derivatives through the Newton loop(s) of each number with "
          "respect to multiplicative error factors on <CL> (in the lift balance) and on the aerodynamic power "
          "of each axis; coefficient errors = " + DATA_PRECISION + " and " + SPREAD + ", root-sum-square; the three coefficients' "
          "errors combined root-sum-square; " + NOT_IN_BAND)

#: outputs of the sizing loop that carry a band: size_design key -> (promoted name, units)
SIZING_BAND_OUTPUTS = {"Re": ("Re", None), "c": ("c", "m"), "R": ("R", "m"), "S": ("S", "m**2"),
                       "c_root": ("c_root", "m"), "f": ("f", "Hz"), "Phi": ("Phi", "deg")}
#: outputs of the vehicle (power and endurance) that carry a band: power_report key -> (promoted, units)
POWER_BAND_OUTPUTS = {"P_inertial_W": ("P_inertial", "W"), "P_aero_W": ("P_aero", "W"),
                      "P_total_W": ("P_total", "W"), "P_specific_W_per_kg": ("P_specific", "W/kg"),
                      "P_flexible_W": ("P_flexible", "W"), "flight_time_min": ("flight_time", "min"),
                      "flight_time_flexible_min": ("flight_time_flexible", "min")}
#: outputs of a mission that carry a band: mission_report key -> (promoted name, units)
MISSION_BAND_OUTPUTS = {"gross_mass_kg": ("mass", "kg"), "battery_kg": ("m_battery", "kg"),
                        "actuators_kg": ("m_actuators", "kg"), "Re": ("Re", None), "R_m": ("R", "m"),
                        "f_Hz": ("f", "Hz"), "Phi_deg": ("Phi", "deg"), "P_shaft_W": ("P_shaft", "W"),
                        "P_electric_W": ("P_electric", "W")}


def stated_precision(surrogate="default"):
    """{quantity: relative error} stated by the training data of model ``surrogate`` (a name or
    directory): :func:`marsflap.surrogate.registry.stated_precision` (the ``combined_error`` of its
    mesh-corrected data, an rms relative error, the value ``describe`` prints).  0.0 for a quantity the
    data state nothing for (and :func:`precision_stated` then says False)."""
    errors = registry.stated_precision(surrogate)
    return {q: float(errors.get(q, 0.0)) for q in QUANTITIES}


def precision_stated(surrogate="default"):
    """{quantity: basis}: what the stated error of model ``surrogate`` for the quantity measures
    (:func:`marsflap.surrogate.registry.precision_basis`, a phrase), False where nothing is stated."""
    errors = registry.stated_precision(surrogate)
    basis = registry.precision_basis(surrogate)
    return {q: (basis if q in errors else False) for q in QUANTITIES}


def _get(prob, name):
    """A promoted variable's real value (model units) or None where the model has none."""
    try:
        return np.real(np.asarray(prob.get_val(name), dtype=complex))
    except KeyError:
        return None


def ensemble_spread(prob):
    """{quantity: relative ensemble spread per design} of a run Problem's surrogates: std / |mean| of
    <CL> (``CL_std``/``CL``) and of the C_P networks (``CP_aero_*_std``), or, with the eq. 16-18 power
    model, of the aerodynamic moment series: the rms over the cycle of the spread of the history over
    the rms of the history (Parseval on the Fourier coefficients [a0, a1..aH, b1..bH], weights 1 for a0
    and 1/2 for the others; the coefficients' spreads taken as independent).  Quantities the model
    does not compute are left out."""
    out = {}
    cl, cl_std = _get(prob, "CL"), _get(prob, "CL_std")
    if cl is not None:
        out["CL"] = np.abs(cl_std) / np.abs(cl)
    for q in ("CP_aero_flap", "CP_aero_pitch"):
        mean, std = _get(prob, q), _get(prob, f"{q}_std")
        if mean is not None and std is not None:
            out[q] = np.abs(std) / np.abs(mean)
            continue
        axis = q.split("_")[-1]
        h, h_std = _get(prob, f"CM_{axis}_harmonics"), _get(prob, f"CM_{axis}_harmonics_std")
        if h is not None and h_std is not None:
            w = np.full(h.shape[-1], 0.5)
            w[0] = 1.0
            out[q] = np.sqrt(np.sum(w * h_std ** 2, axis=-1) / np.sum(w * h ** 2, axis=-1))
    return out


def coefficient_errors(accuracy, spread):
    """{quantity: e_q} = sqrt(e_data^2 + e_spread^2) per design, root-sum-square of the data precision
    (``accuracy``: {q: float}) and the ensemble spread (``spread``: {q: array}) of every quantity in
    ``spread``."""
    return {q: np.sqrt(accuracy.get(q, 0.0) ** 2 + np.asarray(s) ** 2) for q, s in spread.items()}


def error_sources(accuracy, spread, stated=None, i=0, spread_label=registry.SPREAD_LABELS["network"]):
    """{quantity: {'data_precision', 'ensemble_spread', 'combined', 'precision_stated'}} of design ``i``,
    relative errors, and a text per quantity (:func:`source_text`)."""
    out = {}
    for q, s in spread.items():
        e_d, e_s = float(accuracy.get(q, 0.0)), float(np.ravel(s)[i])
        basis = (stated or {}).get(q, e_d > 0)
        out[q] = {"data_precision": e_d, "ensemble_spread": e_s, "spread_label": spread_label,
                  "combined": math.hypot(e_d, e_s),
                  "precision_stated": bool(basis),
                  "precision_basis": basis if isinstance(basis, str) else (registry.CORRECTED_NS_BASIS if basis else None)}
    return out


def source_text(q, src):
    """'<CL>: data precision 9.3 % (stated rms error, as half-width) + ensemble spread (network
    disagreement) 0.06 %, root-sum-square 9.3 %' for one quantity's entry of :func:`error_sources`."""
    label = QUANTITIES[q][1]
    basis = src.get("precision_basis") or registry.CORRECTED_NS_BASIS
    data = (f"data precision {100 * src['data_precision']:.1f} % ({basis})" if src["precision_stated"]
            else "no data precision stated by the model")
    spread = src.get("spread_label", registry.SPREAD_LABELS["network"])
    return (f"{label}: {data} + {spread} {100 * src['ensemble_spread']:.2g} % "
            f"-> {100 * src['combined']:.3g} % (root-sum-square)")


def propagate(prob, outputs, errors):
    """Linearised bands of ``outputs`` ({key: (promoted name, units)}) of a run Problem.

    ``errors``: {quantity: relative error per design} (:func:`coefficient_errors`); only quantities
    whose error factor is an input of the model are used.  Total derivatives of every output with
    respect to the factors come from ``prob.compute_totals`` (analytic, through the Newton loops);
    per design the diagonal is taken (the designs are independent).  Returns {key: {'relative':
    r_y (n,), 'elasticity': {q: s_y,q (n,)}, 'contribution': {q: s_y,q e_q (n,)}}}; the band is
    y (1 -/+ r_y) in any units (the relative width does not depend on them)."""
    factors = {q: QUANTITIES[q][0] for q in errors if _get(prob, QUANTITIES[q][0]) is not None}
    names = sorted({name for name, _ in outputs.values()})
    from openmdao.utils.om_warnings import OpenMDAOWarning
    from ..groups.hover_sizing import ATOMIC_GROUP_WARNING
    with warnings.catch_warnings():     # the Newton groups are atomic for these totals: that is the intent
        warnings.filterwarnings("ignore", message=ATOMIC_GROUP_WARNING, category=OpenMDAOWarning)
        J = prob.compute_totals(of=names, wrt=list(factors.values()), return_format="flat_dict",
                                driver_scaling=False)
    out = {}
    for key, (name, _) in outputs.items():
        y = _get(prob, name)
        n = y.size
        el, contrib = {}, {}
        for q, fname in factors.items():
            f0 = _get(prob, fname)
            dydf = np.diag(np.asarray(J[name, fname]).reshape(n, n)) if n > 1 else np.ravel(J[name, fname])
            with np.errstate(divide="ignore", invalid="ignore"):
                el[q] = np.where(y != 0, dydf * f0 / y, 0.0)
            contrib[q] = el[q] * np.asarray(errors[q])
        r = np.sqrt(sum(c ** 2 for c in contrib.values())) if contrib else np.zeros(n)
        out[key] = {"relative": r, "elasticity": el, "contribution": contrib}
    return out


def band_record(value, band, sources, i=0, threshold=1e-9):
    """The JSON band of one number (design ``i``): {'low', 'high', 'plus_minus', 'relative', 'from',
    'contributions', 'source'}.  ``value`` in the number's units; ``band`` an entry of
    :func:`propagate`; ``sources`` from :func:`error_sources`.  'from' lists the coefficients that move
    the number (|elasticity| above ``threshold``); 'contributions' the signed relative change of the
    number for each coefficient at +e_q."""
    r = float(np.ravel(band["relative"])[i])
    contributions = {q: float(np.ravel(c)[i]) for q, c in band["contribution"].items()}
    moving = [q for q, s in band["elasticity"].items() if abs(float(np.ravel(s)[i])) > threshold]
    pm = abs(value) * r
    text = "; ".join(source_text(q, sources[q]) for q in moving) if moving else \
        "independent of the coefficients' errors (exact for this model)"
    return {"low": value - pm, "high": value + pm, "plus_minus": pm, "relative": r,
            "from": [QUANTITIES[q][1] for q in moving], "contributions": contributions,
            "source": text + ("; " + METHOD if moving else "")}


def coefficient_band(value, src):
    """The band of a coefficient itself (<CL> at the design): +- its combined error (no propagation)."""
    pm = abs(value) * src["combined"]
    short = (f"data precision {100 * src['data_precision']:.1f} % + " if src["precision_stated"] else "") + \
        f"{src.get('spread_label', 'ensemble spread').split(' (')[0]} {100 * src['ensemble_spread']:.2g} %"
    return {"low": value - pm, "high": value + pm, "plus_minus": pm, "relative": src["combined"],
            "from": [short], "contributions": {}, "source": source_text("CL", src)}


def mission_band_ends(prob, outputs, errors):
    """Band ends of a mission by direct re-solves: the MissionSizing of run Problem ``prob`` (one node)
    is solved again, in one vectorised Problem, at each coefficient's factor f_q0 (1 -/+ e_q) (``errors``:
    {q: e_q}, :func:`coefficient_errors`, first design).  The gross-mass spiral makes a mission far from
    linear in <CL> (a lower <CL> grows the wing, the actuators and the battery, and they the mass), so
    its band is taken from these solves, not from the linearisation: per output y and coefficient q,
    d+_q = the larger increase of y at either end, d-_q the larger decrease, and
    low = y - sqrt(sum_q d-_q^2), high = y + sqrt(sum_q d+_q^2) (independent coefficients).  A band end
    at which the mission does not close is reported as None (the band reaches an infeasible mission).
    Returns {key: {'low', 'high', 'ends': {q: [y(-), y(+)]}}} in the units of ``outputs``."""
    import openmdao.api as om
    from ..groups.mission_sizing import MissionSizing
    from ..problems import build_problem, set_inputs
    sub = next(prob.model.system_iter(recurse=True, typ=MissionSizing))
    opts = {k: sub.options[k] for k in ("atmosphere", "k_convention", "surrogate", "domain_check", "maxiter",
                                        "actuator", "pitch_actuated", "wing_mass_model", "samples_per_period",
                                        "power_model", "mission_maxiter", "scan_points", "scan_max_mass",
                                        "kinematics_inputs")}
    vals = {k: np.ravel(v)[:1] for k, v in sub.mission_inputs().items()}
    f0 = {q: float(np.ravel(_get(prob, QUANTITIES[q][0]))[0]) for q in errors}
    cases = [(q, s) for q in errors for s in (-1.0, 1.0)]

    def solve(chosen):
        p = build_problem("mission", len(chosen), **opts)
        p.setup()
        set_inputs(p, {k: np.repeat(v, len(chosen)) for k, v in vals.items()})
        for q in errors:
            fac = np.array([f0[q] * (1.0 + s * float(np.ravel(errors[q])[0])) if q == cq else f0[q]
                            for cq, s in chosen])
            p.set_val(QUANTITIES[q][0], fac)
        p.run_model()
        return {key: np.real(p.get_val(name, units=units) if units else p.get_val(name))
                for key, (name, units) in outputs.items()}

    try:
        res = solve(cases)
        got = {key: list(v) for key, v in res.items()}
    except om.AnalysisError:             # one end does not close: solve them one by one
        got = {key: [] for key in outputs}
        for case in cases:
            try:
                r = solve([case])
                for key in outputs:
                    got[key].append(float(r[key][0]))
            except om.AnalysisError:
                for key in outputs:
                    got[key].append(None)
    out = {}
    for key, (name, units) in outputs.items():
        y0 = float(np.real(prob.get_val(name, units=units) if units else prob.get_val(name))[0])
        ends, up, down, infeasible = {}, [], [], False
        for j, q in enumerate(errors):
            lo, hi = got[key][2 * j], got[key][2 * j + 1]
            ends[q] = [None if v is None else float(v) for v in (lo, hi)]
            if lo is None or hi is None:
                infeasible = True
                continue
            up.append(max(lo - y0, hi - y0, 0.0))
            down.append(max(y0 - lo, y0 - hi, 0.0))
        out[key] = {"low": None if infeasible else y0 - math.sqrt(sum(d * d for d in down)),
                    "high": None if infeasible else y0 + math.sqrt(sum(d * d for d in up)), "ends": ends}
    return out


def check_lift_margin(margin):
    """``margin`` as given: a float >= 1 (finite) or the text 'band'; raises ValueError naming the
    value and what is allowed."""
    if isinstance(margin, str):
        if margin.strip().lower() == "band":
            return "band"
        try:
            margin = float(margin)
        except ValueError:
            raise ValueError(f"lift_margin = {margin!r} is neither a number >= 1 nor 'band'") from None
    m = np.asarray(margin, dtype=float)
    if not np.all(np.isfinite(m)) or np.any(m < 1.0):
        bad = np.ravel(m)[np.flatnonzero(~(np.isfinite(np.ravel(m)) & (np.ravel(m) >= 1.0)))[0]]
        raise ValueError(f"lift_margin = {bad:g} is outside the allowed range [1, inf) (or 'band': hover at the "
                         "lower end of the <CL> band)")
    return m


def lift_margin_factor(margin, cl_error=None):
    """(M, CL_factor = 1/M) for a lift margin: a number M >= 1 (the lift at the surrogate's <CL> is M times
    the weight: the sizing's lift requirement is multiplied by M, equivalently <CL> divided by M), or
    'band': M = 1/(1 - e_CL), ``cl_error`` the combined relative <CL> error (:func:`coefficient_errors`),
    so that the vehicle still hovers with <CL> at the lower end of its band, <CL>(1 - e_CL)."""
    margin = check_lift_margin(margin)
    if isinstance(margin, str):
        if cl_error is None:
            raise ValueError("lift_margin = 'band' needs the <CL> error of the design (cl_error)")
        e = np.asarray(cl_error, dtype=float)
        if np.any(e >= 1.0):
            raise ValueError(f"lift_margin = 'band': the <CL> error {float(np.max(e)):g} is >= 100 %")
        margin = 1.0 / (1.0 - e)
    return margin, 1.0 / margin


def design_bands(prob, outputs, surrogate="default", power_surrogate=None):
    """Bands of ``outputs`` ({key: (promoted name, units)}) of a run Problem holding a marsflap model:
    the data precision of ``surrogate`` for <CL> and of ``power_surrogate`` (default: ``surrogate``) for
    the C_P, combined with the ensemble spread at the design (:func:`ensemble_spread`), propagated by
    :func:`propagate`.  Returns (bands, sources): sources[i] = :func:`error_sources` of design i."""
    acc = stated_precision(surrogate)
    stated = precision_stated(surrogate)
    if power_surrogate and power_surrogate != surrogate:
        try:
            p_acc, p_stated = stated_precision(power_surrogate), precision_stated(power_surrogate)
        except ValueError:                 # a phase-only model without a <CL> network: nothing stated
            p_acc, p_stated = {q: 0.0 for q in QUANTITIES}, {q: False for q in QUANTITIES}
        for q in ("CP_aero_flap", "CP_aero_pitch"):
            acc[q], stated[q] = p_acc[q], p_stated[q]
    spread = ensemble_spread(prob)
    errors = coefficient_errors(acc, spread)
    bands = propagate(prob, outputs, errors)
    n = len(np.ravel(next(iter(spread.values()))))
    label = registry.spread_label(surrogate)
    return bands, [error_sources(acc, spread, stated, i, label) for i in range(n)]


#: how mission bands are computed, for tables and JSON
MISSION_METHOD = ("band ends by direct re-solves of the mission (both Newton loops) at each coefficient's error "
                  "factor 1 -/+ e (the mass spiral is far from linear in <CL>), the coefficients' shifts combined "
                  "root-sum-square per side; coefficient errors = " + DATA_PRECISION + " and " + SPREAD + ", root-sum-square; "
                  "'linearised_plus_minus': the first-order band from OpenMDAO analytic totals, for comparison; "
                  + NOT_IN_BAND)


def mission_bands(prob, report, outputs=None):
    """{'bands': {report key: band}, 'band_errors', 'band_method'} of a run one-node mission Problem
    ``prob`` and its :func:`~marsflap.explore.mission.mission_report` ``report``: per key of ``outputs``
    (default :data:`MISSION_BAND_OUTPUTS`) the band of :func:`band_record` (linearised: its
    ``plus_minus`` is kept as ``linearised_plus_minus``) with ``low``/``high`` replaced by the re-solved
    band ends of :func:`mission_band_ends` and ``plus``/``minus`` their distances from the value
    (None where a band end does not close)."""
    outputs = {k: v for k, v in (outputs or MISSION_BAND_OUTPUTS).items() if k in report}
    acc, stated = stated_precision(_mission_surrogate(prob)), precision_stated(_mission_surrogate(prob))
    spread = ensemble_spread(prob)
    errors = coefficient_errors(acc, spread)
    sources = error_sources(acc, spread, stated, 0, registry.spread_label(_mission_surrogate(prob)))
    lin = propagate(prob, outputs, errors)
    ends = mission_band_ends(prob, outputs, {q: np.ravel(e)[:1] for q, e in errors.items()})
    bands = {}
    for key in outputs:
        y = float(report[key])
        b = band_record(y, lin[key], sources)
        b["linearised_plus_minus"] = b.pop("plus_minus")
        lo, hi = ends[key]["low"], ends[key]["high"]
        b.update(low=lo, high=hi, plus=None if hi is None else hi - y, minus=None if lo is None else y - lo,
                 relative=None if lo is None or hi is None else max(hi - y, y - lo) / abs(y) if y else 0.0,
                 ends=ends[key]["ends"])
        if b["from"]:
            b["source"] = b["source"].replace(METHOD, MISSION_METHOD)
        bands[key] = b
    return {"bands": bands, "band_errors": sources, "band_method": MISSION_METHOD}


def _mission_surrogate(prob):
    from ..groups.mission_sizing import MissionSizing
    return next(prob.model.system_iter(recurse=True, typ=MissionSizing)).options["surrogate"]
