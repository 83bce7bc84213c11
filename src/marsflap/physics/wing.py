"""Quarter-elliptic wing geometry and the scaling relations of the sizing loop.

The planform (Pohly et al. 2021, section 2.2 and Fig. 1) has a straight leading edge (the pitch
axis) and chord c(y) = c_root sqrt(1 - (y/R)^2).  Hence

* S = pi c_root R / 4, mean chord c = S/R, so c_root = 4 c / pi;
* single-wing aspect ratio AR = R/c = R^2/S (Table 1);
* the radius of the second moment of area, r2 = sqrt(int c y^2 dy / (S R^2)) = 1/2 exactly
  (the integral of sqrt(1-eta^2) eta^2 over [0, 1] is pi/16, of sqrt(1-eta^2) is pi/4).

Values and derivatives
----------------------
The ``*_partials`` functions (and :func:`flapping_kinematics`) return ``(values, partials)`` like
:mod:`marsflap.physics.atmosphere`: ``values[output]`` and ``partials[output][input]`` (arrays, one
per design; every relation is elementwise), outputs and inputs named as the marsflap variables the
components wire them to.  Their values come from the value functions of this module (one formula
each), so a component's compute and compute_partials call the same function.  All are complex-step
safe.
"""

import numpy as np

#: dimensionless radius of the second moment of area of the quarter ellipse (section 2.4)
R2_HAT = 0.5

#: c_root / c for the quarter ellipse (S = pi c_root R / 4 = c R)
ROOT_TO_MEAN_CHORD = 4.0 / np.pi


def chord_distribution(eta, c_root):
    """Local chord c(eta R) = c_root sqrt(1 - eta^2) of the quarter ellipse (section 2.2)."""
    return c_root * np.sqrt(np.clip(1.0 - eta ** 2, 0.0, None))


def beta_planform_parameters(r1_hat, r2_hat):
    """Exponents (p, q) of Ellington's beta-function chord distribution for given r1_hat, r2_hat.

    Source: C. P. Ellington (1984), "The aerodynamics of hovering insect flight. II. Morphological
    parameters", Phil. Trans. R. Soc. Lond. B 305:17-40 (the beta-distribution fit of insect wing
    planforms), as used by Li & Nabawy (2022), "Wing planform effect on the aerodynamics of insect
    wings", Insects 13(5):459 (their planforms; tables in lhooz/flapping_wing_motion_scripts,
    ``wplanform_data_re100.csv``):

        p = r1 (r1 (1 - r1) / (r2^2 - r1^2) - 1),   q = (1 - r1) (r1 (1 - r1) / (r2^2 - r1^2) - 1)

    so that the beta distribution on [0, 1] has mean r1_hat and second moment r2_hat^2.  r1_hat 0.5,
    r2_hat = sqrt(5/16) = 0.559 give p = q = 3/2, c ~ sqrt(eta (1 - eta)): a symmetric ellipse.
    Raises ValueError naming the value when r1_hat is not in (0, 1) or r2_hat^2 not in
    (r1_hat^2, r1_hat) (a beta distribution needs 0 < variance < r1 (1 - r1)).
    """
    r1, r2 = float(r1_hat), float(r2_hat)
    if not 0.0 < r1 < 1.0:
        raise ValueError(f"r1_hat = {r1!r} is outside the allowed range (0, 1)")
    if not r1 ** 2 < r2 ** 2 < r1:
        raise ValueError(f"r2_hat = {r2!r} is outside the allowed range (r1_hat, sqrt(r1_hat)) = "
                         f"({r1:g}, {r1 ** 0.5:.6g}) for r1_hat = {r1:g}")
    k = r1 * (1.0 - r1) / (r2 ** 2 - r1 ** 2) - 1.0
    return r1 * k, (1.0 - r1) * k


def beta_chord_distribution(eta, r1_hat, r2_hat):
    """Local chord over the mean chord, c(eta R)/c = eta^(p-1) (1 - eta)^(q-1) / B(p, q), of
    Ellington's (1984) beta-function planform (:func:`beta_planform_parameters` gives p, q and the
    sources).  Its integral over eta in [0, 1] is 1 (S = c R) and its moments are r1_hat, r2_hat^2.
    Zero outside [0, 1]."""
    from scipy.special import beta as beta_fn

    p, q = beta_planform_parameters(r1_hat, r2_hat)
    eta = np.asarray(eta, dtype=float)
    e = np.clip(eta, 0.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        val = e ** (p - 1.0) * (1.0 - e) ** (q - 1.0) / beta_fn(p, q)
    return np.where((eta >= 0.0) & (eta <= 1.0) & np.isfinite(val), val, 0.0)


def tip_speed(mach_max, speed_of_sound, r2=R2_HAT):
    """Eq. 8-9: U_tip = M_max a and U_ref = r2 U_tip."""
    u_tip = mach_max * speed_of_sound
    return u_tip, r2 * u_tip


def tip_speed_partials(mach_max, a, r2=R2_HAT):
    """Eq. 8-9 with derivatives: values U_tip, U_ref of :func:`tip_speed` and their partials with
    respect to mach_max and a (module docstring)."""
    u_tip, u_ref = tip_speed(mach_max, a, r2)
    return ({"U_tip": u_tip, "U_ref": u_ref},
            {"U_tip": {"mach_max": a, "a": mach_max},
             "U_ref": {"mach_max": r2 * a, "a": r2 * mach_max}})


def wing_geometry(Re, mu, rho, u_ref, aspect_ratio, r2=R2_HAT):
    """Eq. 10-11: c = mu Re / (rho U_ref), R = c AR, S = c R; plus c_root = 4c/pi, R2 = r2 R."""
    c = mu * Re / (rho * u_ref)
    R = c * aspect_ratio
    S = c * R
    return {"c": c, "R": R, "S": S, "c_root": ROOT_TO_MEAN_CHORD * c, "R2": r2 * R}


def wing_geometry_partials(Re, mu, rho, U_ref, aspect_ratio, r2=R2_HAT):
    """Eq. 10-11 with derivatives: the values of :func:`wing_geometry` (c, R, S, c_root, R2) and their
    partials with respect to Re, mu, rho, U_ref and aspect_ratio (module docstring)."""
    values = wing_geometry(Re, mu, rho, U_ref, aspect_ratio, r2)
    c = values["c"]
    dc = {"Re": mu / (rho * U_ref), "mu": Re / (rho * U_ref), "rho": -c / rho, "U_ref": -c / U_ref}
    partials = {
        "c": dict(dc),
        "c_root": {k: ROOT_TO_MEAN_CHORD * v for k, v in dc.items()},
        "R": {**{k: aspect_ratio * v for k, v in dc.items()}, "aspect_ratio": c},
        "R2": {**{k: r2 * aspect_ratio * v for k, v in dc.items()}, "aspect_ratio": r2 * c},
        "S": {**{k: 2.0 * c * aspect_ratio * v for k, v in dc.items()}, "aspect_ratio": c ** 2},
    }
    return values, partials


def wing_lift(rho, u_ref, S, CL):
    """Eq. 12 (and eq. 1): mean lift of one wing <L> = rho U_ref^2 S <CL> / 2."""
    return 0.5 * rho * u_ref ** 2 * S * CL


def wing_lift_partials(rho, U_ref, S, CL):
    """Eq. 12 with derivatives: value ``lift`` of :func:`wing_lift` and its partials with respect to
    rho, U_ref, S and CL (module docstring)."""
    lift = wing_lift(rho, U_ref, S, CL)
    return ({"lift": lift},
            {"lift": {"rho": 0.5 * U_ref ** 2 * S * CL, "U_ref": rho * U_ref * S * CL,
                      "S": 0.5 * rho * U_ref ** 2 * CL, "CL": 0.5 * rho * U_ref ** 2 * S}})


def lift_weight_residual_partials(Re, CL, mass, g, rho, mu, U_ref, aspect_ratio, CL_factor=1.0, n_wings=2):
    """Eq. 1 as a residual normalised by the weight, n_wings <L>/(m g) - 1 (zero when lift balances
    weight), with the lift of one wing from eq. 10-12 at this Re: <L> = rho U_ref^2 S(Re) <CL> f_CL / 2
    (:func:`wing_geometry_partials`, :func:`wing_lift_partials`; f_CL = ``CL_factor``, the lift margin's
    factor), and the partials by the chain rule with respect to Re, CL, CL_factor, mass, g, rho, mu,
    U_ref and aspect_ratio.  Returns ``({"lift_balance": r}, {"lift_balance": {...}})``."""
    geo, dgeo = wing_geometry_partials(Re, mu, rho, U_ref, aspect_ratio)
    lift, dlift = wing_lift_partials(rho, U_ref, geo["S"], CL * CL_factor)
    scale = n_wings / (mass * g)
    r = scale * lift["lift"] - 1.0
    dL, dS = dlift["lift"], dgeo["S"]
    d = {"Re": scale * dL["S"] * dS["Re"], "mu": scale * dL["S"] * dS["mu"],
         "rho": scale * (dL["rho"] + dL["S"] * dS["rho"]), "U_ref": scale * (dL["U_ref"] + dL["S"] * dS["U_ref"]),
         "aspect_ratio": scale * dL["S"] * dS["aspect_ratio"],
         "CL": scale * dL["CL"] * CL_factor, "CL_factor": scale * dL["CL"] * CL,
         "mass": -(r + 1.0) / mass, "g": -(r + 1.0) / g}
    return {"lift_balance": r}, {"lift_balance": d}


def flap_amplitude(k, aspect_ratio, convention="paper", r2=R2_HAT):
    """Eq. 13, flapping amplitude Phi (rad).

    ``convention='paper'`` reproduces the paper's eq. 13, Phi = 1/(2 k AR).  That form does not follow
    from the paper's own definitions k = pi f c / U_ref and U_ref = 2 pi f Phi R2, which give
    Phi = 1/(2 k AR r2): ``convention='consistent'`` uses that form (DESIGN.md).
    """
    if convention == "paper":
        return 1.0 / (2.0 * k * aspect_ratio)
    if convention == "consistent":
        return 1.0 / (2.0 * k * aspect_ratio * r2)
    raise ValueError(f"k convention {convention!r} is unknown; allowed: 'paper', 'consistent'")


#: the largest flapping amplitude Phi of eq. 13 (rad): a half stroke of 90 deg (a stroke of more than
#: 180 deg is not a flapping wing)
PHI_MAX = 0.5 * np.pi


def check_flap_amplitude(k, aspect_ratio, Phi, convention="paper", r2=R2_HAT, error=ValueError):
    """Raise ``error`` at the first node where the amplitude ``Phi`` of eq. 13 exceeds :data:`PHI_MAX`,
    naming k, AR, Phi and the least k AR the form ``convention`` of eq. 13 allows."""
    bad = np.real(np.atleast_1d(Phi)) > PHI_MAX
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        k, AR, Phi = (np.real(np.broadcast_to(np.atleast_1d(v), bad.shape))[i] for v in (k, aspect_ratio, Phi))
        least = 1.0 / (2.0 * PHI_MAX * (r2 if convention == "consistent" else 1.0))
        raise error(f"reduced_frequency = {k:g} with aspect_ratio = {AR:g} gives a flapping amplitude Phi = "
                    f"{np.degrees(Phi):.1f} deg (node {i}); eq. 13 allows at most 90 deg (k AR >= {least:.3f})")


def k_convention_factor(from_convention, to_convention, r2=R2_HAT):
    """Factor F with k_to = F k_from for the same flapping amplitude (same motion) under two forms of
    eq. 13: Phi = 1/(2 k AR) ('paper') and Phi = 1/(2 k AR r2) ('consistent').  Equating the two
    amplitudes gives k_paper = r2 k_consistent, so F = r2 from 'consistent' to 'paper', 1/r2 back,
    1 for the same form."""
    scale = {"paper": 1.0, "consistent": r2}
    for c in (from_convention, to_convention):
        if c not in scale:
            raise ValueError(f"k convention {c!r} is unknown; allowed: 'paper', 'consistent'")
    return scale[from_convention] / scale[to_convention]


def flap_frequency(u_ref, Phi, R2):
    """Eq. 14: f = U_ref / (2 pi Phi R2)."""
    return u_ref / (2.0 * np.pi * Phi * R2)


def reduced_frequency(f, c, u_ref):
    """Table 1: the reduced frequency the design actually has, k = pi f c / U_ref."""
    return np.pi * f * c / u_ref


#: :func:`reduced_frequency` under a name that the argument of :func:`flapping_kinematics` does not hide
_design_reduced_frequency = reduced_frequency


def flapping_kinematics(reduced_frequency, aspect_ratio, U_ref, R2, c, k_convention="paper", r2=R2_HAT):
    """Eq. 13-14 and Table 1 with derivatives: Phi (:func:`flap_amplitude`, form ``k_convention``),
    f = U_ref/(2 pi Phi R2) (:func:`flap_frequency`) and the reduced frequency the design has,
    k_actual = pi f c/U_ref (:func:`reduced_frequency`), with their partials.

    Either form of eq. 13 is Phi proportional to 1/(k AR), so dPhi/dk = -Phi/k, dPhi/dAR = -Phi/AR;
    k_actual = c/(2 Phi R2) does not depend on U_ref.  Returns ``(values, partials)`` (module
    docstring), inputs named reduced_frequency, aspect_ratio, U_ref, R2, c."""
    k, AR = reduced_frequency, aspect_ratio
    Phi = flap_amplitude(k, AR, k_convention, r2)
    f = flap_frequency(U_ref, Phi, R2)
    k_actual = _design_reduced_frequency(f, c, U_ref)
    dPhi = {"reduced_frequency": -Phi / k, "aspect_ratio": -Phi / AR}
    df_dPhi = -f / Phi
    ka = c / (2.0 * Phi * R2)
    partials = {
        "Phi": dPhi,
        "f": {**{x: df_dPhi * v for x, v in dPhi.items()}, "U_ref": f / U_ref, "R2": -f / R2},
        "k_actual": {**{x: -ka / Phi * v for x, v in dPhi.items()}, "R2": -ka / R2, "c": ka / c},
    }
    return {"Phi": Phi, "f": f, "k_actual": k_actual}, partials


def explicit_reynolds(mass, g, rho, mu, u_ref, aspect_ratio, CL):
    """Re that balances 2<L> = m g for a given <CL> (eq. 1 with eq. 10-11 solved for Re).

    2 * rho U_ref^2 c^2 AR CL / 2 = m g with c = mu Re/(rho U_ref) gives
    Re = (rho U_ref / mu) sqrt(m g / (rho U_ref^2 AR CL)).  Used for the Newton initial guess.
    """
    return rho * u_ref / mu * np.sqrt(mass * g / (rho * u_ref ** 2 * aspect_ratio * CL))


def refine_reynolds_guess(Re0, cl_of_re, cl_assumed, steps=2, max_factor=4.0):
    """Improve the explicit guess ``Re0`` (:func:`explicit_reynolds` with <CL> = ``cl_assumed``) by
    ``steps`` fixed-point steps Re <- Re0 sqrt(cl_assumed / <CL>(Re)).

    At a fixed design, eq. 1 with eq. 10-11 gives Re proportional to <CL>^(-1/2), so the step is exact
    for a <CL> independent of Re; each step shrinks the error in ln Re by |d ln<CL>/d ln Re| / 2 (~0.05
    over the insect regime), against a first error of ln(<CL>/cl_assumed)/2 (up to ~0.25).  ``cl_of_re``
    (Re array -> <CL> array) may be a cheap estimate (e.g. one ensemble member, values only): the Newton
    solve that follows converges on the true model.  A non-finite or non-positive estimate keeps
    ``Re0``, and the factor on ``Re0`` is held within [1/max_factor, max_factor], so a guess is never
    worse than an order of magnitude wrong."""
    Re0 = np.asarray(Re0, dtype=float)
    Re = Re0.copy()
    for _ in range(int(steps)):
        with np.errstate(invalid="ignore", divide="ignore"):
            factor = np.sqrt(cl_assumed / np.asarray(cl_of_re(Re), dtype=float))
        factor = np.where(np.isfinite(factor), np.clip(factor, 1.0 / max_factor, max_factor), 1.0)
        Re = Re0 * factor
    return Re
