"""Aerodynamic power, vehicle power totals and battery endurance (Pohly et al. 2021, section 3.4).

Plain numpy functions (complex-step safe) that :class:`~marsflap.components.flapping_power.FlappingPower`
and :class:`~marsflap.components.battery_endurance.BatteryEndurance` wrap.  The inertial terms are in
:mod:`marsflap.physics.inertial_power`.

Decomposition of the rigid-wing power (Fig. 9)
----------------------------------------------
Eq. 15 writes each axis' power as p_i = i_dot (I_i i_ddot - M_i^aero); eq. 16-17 keep its positive
part and eq. 18 sums the axes.  Fig. 9 reports the four components inertial / aerodynamic x flap / pitch
separately, and the sizing model only knows the aerodynamic part as a cycle mean (a surrogate of
<Xi(p_aero)>), so marsflap takes the positive part of each of the four terms and sums them:
<P> = <Xi(p_in,flap)> + <Xi(p_in,pitch)> + <Xi(p_aero,flap)> + <Xi(p_aero,pitch)>.  Since
Xi(a + b) <= Xi(a) + Xi(b), this is an upper bound of eq. 16-18 applied to the summed axis power;
the aerodynamic terms are an order of magnitude below the inertial ones in the paper's cases
(section 3.4), so the two readings differ little.

Idealised flexible wing (section 3.4, text before eq. 21): chordwise flexibility removes the inertial
pitch power and a resonant root spring the inertial flap power, so only the aerodynamic power is left.

Values and derivatives
----------------------
The ``*_partials`` functions and :func:`flapping_power` return ``(values, partials)`` as
:mod:`marsflap.physics.atmosphere` does, with ``partials[output][input]`` (elementwise arrays), names
those of the marsflap variables; their values come from the value functions below (one formula each).
"""

import numpy as np

from . import axis_power
from . import inertial_power as ip
from . import waveforms


#: wing-mass fraction of the vehicle for both wings together (section 3.4, from insect data [56,57])
WING_MASS_FRACTION_DEFAULT = 0.027
#: specific energy of a lithium-polymer battery (section 3.4, [64]), J/kg
BATTERY_SPECIFIC_ENERGY_DEFAULT = 500e3
#: electrical-to-mechanical efficiency of actuator and power electronics (eq. 21; the paper takes 1)
EFFICIENCY_DEFAULT = 1.0
#: number of wings of the vehicle (section 2)
N_WINGS = 2


def wing_mass(mass, wing_mass_fraction=WING_MASS_FRACTION_DEFAULT):
    """Mass of ONE wing, m_w = fraction m / 2, the fraction being that of both wings (section 3.4)."""
    return wing_mass_fraction * mass / N_WINGS


def wing_mass_partials(mass, wing_mass_fraction=WING_MASS_FRACTION_DEFAULT):
    """:func:`wing_mass` with its partials: ``({"m_w": m_w}, {"m_w": {"mass", "wing_mass_fraction"}})``."""
    return ({"m_w": wing_mass(mass, wing_mass_fraction)},
            {"m_w": {"mass": wing_mass_fraction / N_WINGS, "wing_mass_fraction": mass / N_WINGS}})


def aero_power(CP, rho, U_ref, S):
    """Dimensional cycle-mean positive aerodynamic power of one wing and axis (W):
    <Xi(p_aero)> = C_P 0.5 rho U_ref^3 S (the normalisation of the C_P surrogates, eq. 15-17)."""
    return CP * 0.5 * rho * U_ref ** 3 * S


def vehicle_power(P_inertial_flap, P_inertial_pitch, P_aero_flap, P_aero_pitch, mass):
    """Eq. 18-19 for the vehicle from the per-wing positive-part means (W) of the four components.

    Returns a dict of vehicle powers (two wings, W): the four components, ``P_inertial``,
    ``P_aero``, ``P_total`` (rigid, eq. 18), ``P_flexible`` (idealised flexible wing: aerodynamic
    only), and the specific powers ``P_specific`` = P_total/m, ``P_flexible_specific`` (eq. 19, W/kg).
    """
    out = {
        "P_inertial_flap": N_WINGS * P_inertial_flap,
        "P_inertial_pitch": N_WINGS * P_inertial_pitch,
        "P_aero_flap": N_WINGS * P_aero_flap,
        "P_aero_pitch": N_WINGS * P_aero_pitch,
    }
    out["P_inertial"] = out["P_inertial_flap"] + out["P_inertial_pitch"]
    out["P_aero"] = out["P_aero_flap"] + out["P_aero_pitch"]
    out["P_total"] = out["P_inertial"] + out["P_aero"]
    out["P_flexible"] = out["P_aero"]
    out["P_specific"] = out["P_total"] / mass
    out["P_flexible_specific"] = out["P_flexible"] / mass
    return out


def aero_power_partials(CP, rho, U_ref, S):
    """:func:`aero_power` with its partials: ``({"P": P}, {"P": {"CP", "rho", "U_ref", "S"}})``."""
    P = aero_power(CP, rho, U_ref, S)
    return {"P": P}, {"P": {"CP": 0.5 * rho * U_ref ** 3 * S, "rho": P / rho, "U_ref": 3.0 * P / U_ref,
                            "S": P / S}}


#: vehicle outputs of :func:`vehicle_power`: (per-wing components summed, divided by the mass?)
VEHICLE_TERMS = {
    "P_inertial_flap": (("P_inertial_flap",), False),
    "P_inertial_pitch": (("P_inertial_pitch",), False),
    "P_aero_flap": (("P_aero_flap",), False),
    "P_aero_pitch": (("P_aero_pitch",), False),
    "P_inertial": (("P_inertial_flap", "P_inertial_pitch"), False),
    "P_aero": (("P_aero_flap", "P_aero_pitch"), False),
    "P_total": (("P_inertial_flap", "P_inertial_pitch", "P_aero_flap", "P_aero_pitch"), False),
    "P_flexible": (("P_aero_flap", "P_aero_pitch"), False),
    "P_specific": (("P_inertial_flap", "P_inertial_pitch", "P_aero_flap", "P_aero_pitch"), True),
    "P_flexible_specific": (("P_aero_flap", "P_aero_pitch"), True),
}


def vehicle_power_partials(P_inertial_flap, P_inertial_pitch, P_aero_flap, P_aero_pitch, mass):
    """Eq. 18-19 with derivatives: the values of :func:`vehicle_power` and their partials with respect
    to the four per-wing components and the mass (:data:`VEHICLE_TERMS`: each output is N_WINGS times
    a sum of components, divided by the mass for the specific powers)."""
    values = vehicle_power(P_inertial_flap, P_inertial_pitch, P_aero_flap, P_aero_pitch, mass)
    one = np.ones(np.shape(mass))
    partials = {}
    for out, (terms, specific) in VEHICLE_TERMS.items():
        scale = N_WINGS / mass if specific else N_WINGS * one
        partials[out] = {t: scale for t in terms}
        if specific:
            partials[out]["mass"] = -values[out] / mass
    return values, partials


#: per-wing outputs of :func:`flapping_power` and the inertial/aerodynamic term each is
WING_TERMS = {"P_inertial_flap_wing": "P_inertial_flap", "P_inertial_pitch_wing": "P_inertial_pitch",
              "P_aero_flap_wing": "P_aero_flap", "P_aero_pitch_wing": "P_aero_pitch"}
#: the waveform inputs of :func:`flapping_power` and the casadi parameter each is (inertial_power.PARAMS)
_CASADI_NAME = {"f": "f", "Phi": "Phi", "R": "R", "c_root": "c_root", "kappa": "kappa", "delta": "delta",
                "pitch_amplitude": "A"}


def flapping_power(mass, wing_mass_fraction, f, Phi, R, c_root, rho, U_ref, S, CP_aero_flap, CP_aero_pitch,
                   kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                   pitch_amplitude=waveforms.PITCH_AMPLITUDE_DEFAULT,
                   samples_per_period=ip.SAMPLES_PER_PERIOD, inertia="paper", partials=True, error=ValueError):
    """Eq. 15-19: the power of a two-winged flapping vehicle with its derivatives.

    Values: ``m_w`` (one wing, :func:`wing_mass`); per wing the cycle-mean positive inertial flap and
    pitch power (eq. 2, 15-17, :func:`marsflap.physics.inertial_power.mean_positive_inertial_power_with_partials`
    under the ``inertia`` model) and aerodynamic flap and pitch power (:func:`aero_power` of
    CP_aero_flap, CP_aero_pitch), named as :data:`WING_TERMS`; and the vehicle powers of
    :func:`vehicle_power` (eq. 18-19).  ``partials[output][input]`` by the chain rule over those
    functions' partials (inputs named as the arguments), or None with ``partials=False`` (complex inputs
    are still continued to first order, see the casadi function).  Out-of-range kinematic parameters
    raise ``error``."""
    mw_val, mw_d = wing_mass_partials(mass, wing_mass_fraction)
    m_w = mw_val["m_w"]
    kin = {"f": f, "Phi": Phi, "R": R, "c_root": c_root, "kappa": kappa, "delta": delta,
           "pitch_amplitude": pitch_amplitude}
    inert, inert_d = ip.mean_positive_inertial_power_with_partials(
        m_w=m_w, **{_CASADI_NAME[k]: v for k, v in kin.items()}, samples_per_period=samples_per_period,
        error=error, inertia=inertia, partials=partials)
    aero = {axis: aero_power_partials(cp, rho, U_ref, S)
            for axis, cp in (("flap", CP_aero_flap), ("pitch", CP_aero_pitch))}
    wing = {"P_inertial_flap_wing": inert["P_flap"], "P_inertial_pitch_wing": inert["P_pitch"],
            "P_aero_flap_wing": aero["flap"][0]["P"], "P_aero_pitch_wing": aero["pitch"][0]["P"]}
    veh, veh_d = vehicle_power_partials(*(wing[k] for k in WING_TERMS), mass)
    values = {**mw_val, **wing, **veh}
    if not partials:
        return values, None

    d = dict(mw_d)
    casadi_to_input = {v: k for k, v in _CASADI_NAME.items()}
    for name, out in (("P_inertial_flap_wing", "P_flap"), ("P_inertial_pitch_wing", "P_pitch")):
        dd = {}
        for param, val in inert_d[out].items():
            if param == "m_w":                                  # through m_w = fraction m / 2
                for x, dmw in mw_d["m_w"].items():
                    dd[x] = dd.get(x, 0.0) + val * dmw
            else:
                dd[casadi_to_input[param]] = val
        d[name] = dd
    for name, axis, cp in (("P_aero_flap_wing", "flap", "CP_aero_flap"),
                           ("P_aero_pitch_wing", "pitch", "CP_aero_pitch")):
        d[name] = {(cp if x == "CP" else x): v for x, v in aero[axis][1]["P"].items()}
    term_of = {t: w for w, t in WING_TERMS.items()}
    for out, dv in veh_d.items():
        acc = {}
        for t, dvt in dv.items():
            if t == "mass":
                acc["mass"] = acc.get("mass", 0.0) + dvt
                continue
            for x, val in d[term_of[t]].items():
                acc[x] = acc.get(x, 0.0) + dvt * val
        d[out] = acc
    return values, d


def flapping_power_dependencies(inertia="paper"):
    """{output: sorted inputs} of the non-zero partials of :func:`flapping_power` under ``inertia``
    (the sparsity a component declares), from the same dependency tables as its chain rule."""
    ip.check_inertia(inertia)
    casadi_to_input = {v: k for k, v in _CASADI_NAME.items()}
    mw = {"mass", "wing_mass_fraction"}
    inert = {out: {x for p in params for x in (mw if p == "m_w" else {casadi_to_input[p]})}
             for out, params in ip.INERTIAL_DEPENDENCIES[inertia].items()}
    wing = {"P_inertial_flap_wing": inert["P_flap"], "P_inertial_pitch_wing": inert["P_pitch"],
            "P_aero_flap_wing": {"CP_aero_flap", "rho", "U_ref", "S"},
            "P_aero_pitch_wing": {"CP_aero_pitch", "rho", "U_ref", "S"}}
    term_of = {t: w for w, t in WING_TERMS.items()}
    deps = {"m_w": mw, **wing}
    for out, (terms, specific) in VEHICLE_TERMS.items():
        deps[out] = set().union(*(wing[term_of[t]] for t in terms)) | ({"mass"} if specific else set())
    return {out: sorted(v) for out, v in deps.items()}


def flight_time(power, mass, battery_fraction, specific_energy=BATTERY_SPECIFIC_ENERGY_DEFAULT,
                efficiency=EFFICIENCY_DEFAULT):
    """Eq. 21: t_f = S_b m_b / (<P>/eps) (s), with the battery mass m_b = mu m.

    The paper's text defines mu = m_b/m_p but then states m = m_p at mu = 0 and m = m_b at mu = 1,
    which is mu = m_b/m; marsflap uses mu = m_b/m (so t_f is linear in mu and zero at mu = 0)."""
    return specific_energy * battery_fraction * mass * efficiency / power


def flight_time_partials(power, mass, battery_fraction, specific_energy=BATTERY_SPECIFIC_ENERGY_DEFAULT,
                         efficiency=EFFICIENCY_DEFAULT):
    """Eq. 21 with derivatives: ``({"flight_time": t_f}, {"flight_time": {input: dt_f/dinput}})`` for
    t_f of :func:`flight_time`, inputs power, mass, battery_fraction, specific_energy, efficiency."""
    t = flight_time(power, mass, battery_fraction, specific_energy, efficiency)
    Sb, mu, m, eps, P = specific_energy, battery_fraction, mass, efficiency, power
    return ({"flight_time": t},
            {"flight_time": {"mass": Sb * mu * eps / P, "battery_fraction": Sb * m * eps / P,
                             "specific_energy": mu * m * eps / P, "efficiency": Sb * mu * m / P,
                             "power": -Sb * mu * m * eps / P ** 2}})


def payload(mass, battery_fraction):
    """Payload m_p = (1 - mu) m (section 3.4: everything that is not the battery), kg."""
    return (1.0 - battery_fraction) * mass


def battery_payload_split(mass, battery_fraction):
    """Section 3.4 with eq. 21's mu = m_b/m: battery mass m_b = mu m and payload m_p = (1 - mu) m
    (:func:`payload`), kg, with their partials: ``(values, partials[output][input])``, outputs
    battery_mass and payload, inputs mass and battery_fraction."""
    return ({"battery_mass": battery_fraction * mass, "payload": payload(mass, battery_fraction)},
            {"battery_mass": {"mass": battery_fraction, "battery_fraction": mass},
             "payload": {"mass": 1.0 - battery_fraction, "battery_fraction": -mass}})


#: power models of the rigid wing: the four positive parts summed (an upper bound), or eq. 16-18
#: on the summed axis power from phase-resolved aerodynamic moments (:mod:`marsflap.physics.axis_power`)
POWER_MODELS = ("upper-bound", "eq16-18")
#: the power model of a sized vehicle when none is named (HoverVehicle, MissionSizing, size_design, the
#: CLI); the FlappingPower component itself defaults to 'upper-bound', whose inputs are the cycle-mean C_P
POWER_MODEL_DEFAULT = "eq16-18"

#: per-wing outputs of :func:`flapping_power_eq18` beyond :data:`WING_TERMS`: the positive part of the
#: summed (inertial + aerodynamic) power of each axis, eq. 15-17
AXIS_TERMS = {"P_flap_wing": "P_flap", "P_pitch_wing": "P_pitch"}

#: vehicle outputs of :func:`flapping_power_eq18`: (per-wing terms summed, divided by the mass?); the
#: four-term sum stays available as P_total_upper_bound
VEHICLE_TERMS_EQ18 = {
    **{k: v for k, v in VEHICLE_TERMS.items() if k not in ("P_total", "P_specific")},
    "P_total": (("P_flap_wing", "P_pitch_wing"), False),
    "P_specific": (("P_flap_wing", "P_pitch_wing"), True),
    "P_total_upper_bound": (("P_inertial_flap", "P_inertial_pitch", "P_aero_flap", "P_aero_pitch"), False),
}


def _chain_vehicle(wing, d_wing, table, mass):
    """Vehicle outputs N_WINGS * sum(per-wing terms) (/ mass where the table says so) with their partials
    by the chain rule; per-wing terms keyed by their :data:`WING_TERMS` / :data:`AXIS_TERMS` names or
    the wing output names, partials d_wing[wing output][input] (arrays (n,) or (n, m))."""
    alias = {**WING_TERMS, **{k: k for k in AXIS_TERMS}}
    by_term = {alias[k]: k for k in wing}
    values, partials = {}, {}
    for out, (terms, specific) in table.items():
        total = N_WINGS * sum(wing[by_term[t]] for t in terms)
        values[out] = total / mass if specific else total
        scale = N_WINGS / mass if specific else N_WINGS * np.ones(np.shape(mass))
        acc = {}
        for t in terms:
            for x, val in d_wing[by_term[t]].items():
                s = scale if np.ndim(val) < 2 else scale[:, None]
                acc[x] = acc.get(x, 0.0) + s * val
        if specific:
            acc["mass"] = acc.get("mass", 0.0) - values[out] / mass
        partials[out] = acc
    return values, partials


#: designs per pass of :func:`flapping_power_eq18`: its partials' temporaries, about 7 kB per design
#: (22 of them per series coefficient), then stay in the cache (32 MB L3) instead of streaming through
#: memory, which made a design with partials 1.6x dearer at 10^6 designs than at 10^3 (bench/results)
EQ18_CHUNK_DESIGNS = 4096


def _in_design_chunks(function, args, options, chunk, out=None):
    """``function(**args, **options)`` over slices of ``chunk`` designs, written into whole-length
    values and partials (an input whose first axis is not the designs', e.g. a scalar, goes whole to
    every slice), the partials into ``out[output][input]`` where given; ``None`` when there are no
    more than ``chunk`` designs."""
    n = max((np.shape(v)[0] for v in args.values() if np.ndim(v) >= 1), default=1)
    if n <= chunk:
        return None
    values, partials = None, None
    for start in range(0, n, chunk):
        sl = slice(start, min(n, start + chunk))
        v, d = function(**{k: x[sl] if np.ndim(x) >= 1 and np.shape(x)[0] == n else x for k, x in args.items()},
                        **options)
        if values is None:
            # complex when any input is (a chunk of zero imaginary parts comes back real)
            dtype = np.result_type(*v.values(), *(np.asarray(a).dtype for a in args.values()))
            values = {o: np.empty((n,) + np.shape(x)[1:], dtype=dtype) for o, x in v.items()}
            partials = None if d is None else {o: {x: _buffer(out, o, x, (n,) + np.shape(a)[1:]) for x, a in dd.items()}
                                               for o, dd in d.items()}
        for o, x in v.items():
            values[o][sl] = x
        for o, dd in (d or {}).items():
            for x, a in dd.items():
                partials[o][x][sl] = a
    return values, partials


def _buffer(out, output, wrt, shape):
    """``out[output][wrt]`` where given, else a fresh array of ``shape``."""
    given = (out or {}).get(output, {}).get(wrt)
    return np.empty(shape) if given is None else given


def _written_into(partials, out):
    """``partials`` with each array that ``out[output][input]`` gives copied into it and replaced by it."""
    for o, dd in (out or {}).items():
        for x, target in dd.items():
            if x in partials.get(o, {}):
                np.copyto(target, partials[o][x])
                partials[o][x] = target
    return partials


def flapping_power_eq18(mass, wing_mass_fraction, f, Phi, R, c_root, rho, U_ref, S, c, CM_flap_harmonics,
                        CM_pitch_harmonics, kappa=waveforms.KAPPA_DEFAULT, delta=waveforms.DELTA_DEFAULT,
                        pitch_amplitude=waveforms.PITCH_AMPLITUDE_DEFAULT,
                        samples_per_period=ip.SAMPLES_PER_PERIOD, inertia="paper", partials=True, shape_partials=True,
                        error=ValueError, partials_out=None):
    """Eq. 15-19 with the positive part taken of the summed axis power (``power_model='eq16-18'``).

    Per wing: ``P_flap_wing``, ``P_pitch_wing`` = <Xi(i_dot (M_in,i - M_aero,i))> from the Fourier
    series of the aerodynamic moment coefficients (:func:`marsflap.physics.axis_power.mean_axis_power`;
    ``CM_*_harmonics`` (n, 2 H + 1) on 0.5 rho U_ref^2 S c, c the mean chord); the inertial terms alone
    (<Xi(p_in)>, for the report, from the same casadi call) and the aerodynamic terms alone from the same
    histories (<Xi(p_aero)>: the idealised flexible wing per axis, section 3.4).  Vehicle
    (:data:`VEHICLE_TERMS_EQ18`): ``P_total`` = eq. 18 over the two axis terms, ``P_total_upper_bound``
    the four-term sum of ``power_model='upper-bound'`` on the same histories, ``P_flexible`` the
    aerodynamic terms, specific powers eq. 19.  Returns ``(values, partials[output][input])``.

    The means are evaluated in bulk (numpy, exact partials, :mod:`marsflap.physics.axis_power`);
    ``shape_partials=False`` leaves out the partials with respect to kappa, delta and pitch_amplitude
    (a fixed waveform).

    Complex step: the means are real-valued functions, so complex inputs are continued to first order
    with the exact Jacobian, X(x + i h) = X(x) + i h X'(x), as in :func:`flapping_power`.

    More than :data:`EQ18_CHUNK_DESIGNS` designs are taken in chunks of that many (:func:`_in_design_chunks`).
    ``partials_out`` ({output: {input: array shaped as that partial}}, any subset) receives those partials
    in place: a linearisation that is repeated (FlappingPower's, into OpenMDAO's Jacobian) then writes
    memory it has touched before instead of fresh pages, which cost about 1.3 s per GB on first touch on
    this VM, 9 us per design (``bench/bench_vehicle.py``, ``preallocated``)."""
    args = dict(mass=mass, wing_mass_fraction=wing_mass_fraction, f=f, Phi=Phi, R=R, c_root=c_root, rho=rho,
                U_ref=U_ref, S=S, c=c, CM_flap_harmonics=CM_flap_harmonics, CM_pitch_harmonics=CM_pitch_harmonics,
                kappa=kappa, delta=delta, pitch_amplitude=pitch_amplitude)
    options = dict(samples_per_period=samples_per_period, inertia=inertia, partials=partials,
                   shape_partials=shape_partials, error=error)
    chunked = _in_design_chunks(flapping_power_eq18, args, options, EQ18_CHUNK_DESIGNS,
                                out=partials_out if partials else None)
    if chunked is not None:
        return chunked
    if partials and partials_out:
        values, d = flapping_power_eq18(**args, **options)
        return values, _written_into(d, partials_out)
    if any(np.iscomplexobj(v) and np.any(np.imag(v) != 0) for v in args.values()):
        real = {k: np.real(v) for k, v in args.items()}
        values, d = flapping_power_eq18(**real, samples_per_period=samples_per_period, inertia=inertia,
                                        partials=True, shape_partials=shape_partials, error=error)
        for out, dd in d.items():
            step = 0.0
            for x, val in dd.items():
                im = np.imag(np.asarray(args[x]))
                step = step + (np.sum(val * im, axis=-1) if np.ndim(val) == 2 else val * im)
            values[out] = values[out] + 1j * step
        return values, (d if partials else None)
    if any(np.iscomplexobj(v) for v in args.values()):   # zero imaginary parts (a complex-step vector)
        return flapping_power_eq18(**{k: np.real(v) for k, v in args.items()}, **options)
    mw_val, mw_d = wing_mass_partials(mass, wing_mass_fraction)
    m_w = mw_val["m_w"]
    kin = {"f": f, "Phi": Phi, "R": R, "c_root": c_root, "kappa": kappa, "delta": delta,
           "pitch_amplitude": pitch_amplitude}
    cas = {_CASADI_NAME[k]: v for k, v in kin.items()}
    ax, ax_d = axis_power.mean_axis_power(
        m_w=m_w, **cas, rho=rho, U_ref=U_ref, S=S, c=c, cm_flap=CM_flap_harmonics, cm_pitch=CM_pitch_harmonics,
        samples_per_period=samples_per_period, inertia=inertia, partials=partials, shape_partials=shape_partials,
        error=error)
    wing = {"P_inertial_flap_wing": ax["P_inertial_flap"], "P_inertial_pitch_wing": ax["P_inertial_pitch"],
            "P_aero_flap_wing": ax["P_aero_flap"], "P_aero_pitch_wing": ax["P_aero_pitch"],
            "P_flap_wing": ax["P_flap"], "P_pitch_wing": ax["P_pitch"]}
    if not partials:
        veh, _ = _chain_vehicle(wing, {k: {} for k in wing}, VEHICLE_TERMS_EQ18, mass)
        return {**mw_val, **wing, **veh}, None
    casadi_to_input = {v: k for k, v in _CASADI_NAME.items()}
    rename = {"cm_flap": "CM_flap_harmonics", "cm_pitch": "CM_pitch_harmonics"}

    def to_inputs(dd):
        out = {}
        for param, val in dd.items():
            if np.ndim(val) == 2 and not np.any(np.asarray(val).strides):
                continue                                        # an identically zero series partial (a view)
            if param == "m_w":                                  # through m_w = fraction m / 2
                for x, dmw in mw_d["m_w"].items():
                    out[x] = out.get(x, 0.0) + val * dmw
            else:
                out[casadi_to_input.get(param, rename.get(param, param))] = val
        return out

    d = {"m_w": mw_d["m_w"],
         "P_inertial_flap_wing": to_inputs(ax_d["P_inertial_flap"]),
         "P_inertial_pitch_wing": to_inputs(ax_d["P_inertial_pitch"]),
         "P_aero_flap_wing": to_inputs(ax_d["P_aero_flap"]), "P_aero_pitch_wing": to_inputs(ax_d["P_aero_pitch"]),
         "P_flap_wing": to_inputs(ax_d["P_flap"]), "P_pitch_wing": to_inputs(ax_d["P_pitch"])}
    veh, veh_d = _chain_vehicle(wing, d, VEHICLE_TERMS_EQ18, mass)
    return {**mw_val, **wing, **veh}, {**d, **veh_d}


def flapping_power_eq18_dependencies(inertia="paper"):
    """{output: sorted inputs} of the non-zero partials of :func:`flapping_power_eq18` under ``inertia``
    (the sparsity a component declares): each axis term sees its own axis' inertial parameters (all of
    them with the rigid-body inertia), the flow (rho, U_ref, S, c) and its own moment series."""
    ip.check_inertia(inertia)
    casadi_to_input = {v: k for k, v in _CASADI_NAME.items()}
    mw = {"mass", "wing_mass_fraction"}
    flow = {"rho", "U_ref", "S", "c"}

    def inputs(params):
        return {x for p in params for x in (mw if p == "m_w" else {casadi_to_input[p]})}

    inert = {out: inputs(params) for out, params in ip.INERTIAL_DEPENDENCIES[inertia].items()}
    rate = {"flap": inputs(("f", "Phi", "kappa")), "pitch": inputs(("f", "delta", "A"))}
    wing = {"P_inertial_flap_wing": inert["P_flap"], "P_inertial_pitch_wing": inert["P_pitch"],
            "P_aero_flap_wing": rate["flap"] | flow | {"CM_flap_harmonics"},
            "P_aero_pitch_wing": rate["pitch"] | flow | {"CM_pitch_harmonics"}}
    wing["P_flap_wing"] = wing["P_inertial_flap_wing"] | wing["P_aero_flap_wing"]
    wing["P_pitch_wing"] = wing["P_inertial_pitch_wing"] | wing["P_aero_pitch_wing"]
    alias = {**WING_TERMS, **{k: k for k in AXIS_TERMS}}
    by_term = {alias[k]: k for k in wing}
    deps = {"m_w": mw, **wing}
    for out, (terms, specific) in VEHICLE_TERMS_EQ18.items():
        deps[out] = set().union(*(wing[by_term[t]] for t in terms)) | ({"mass"} if specific else set())
    return {out: sorted(v) for out, v in deps.items()}
