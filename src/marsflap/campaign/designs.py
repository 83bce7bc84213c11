"""Grid and sized designs of an NS campaign: (AR, k, Re) or (mass, AR, k) -> FlappingDesign.

* :func:`grid_design_values` maps a training-grid point (AR, k, Re) to the dimensional NS design
  with the sizing loop's own physics functions (``marsflap.physics``: the ``mars-paper`` atmosphere,
  section 1 of Pohly et al. 2021; eq. 8-9 :func:`marsflap.physics.wing.tip_speed` with
  M_max = 0.1; eq. 10-11 :func:`~marsflap.physics.wing.wing_geometry`; eq. 13
  :func:`~marsflap.physics.wing.flap_amplitude`; eq. 14 :func:`~marsflap.physics.wing.flap_frequency`),
  so nothing of eq. 8-14 is written twice.  The case is run dimensional on Mars; since the flow is
  incompressible and laminar, the coefficients depend only on (AR, Phi, k_actual, Re).  The
  vehicle mass of a grid case is a nominal one, m = rho U_ref^2 S / g (two wings at <CL> = 1
  carry it, eq. 1), so that its ``lift_to_weight`` equals ``CL`` -- it has no other meaning.
* :func:`interleaved_order` / :func:`ordered_grid_cases`: the order in which a grid campaign runs.
* :func:`designs_from_cases`: (mass, AR, k) cases sized by HoverSizing (one vectorised solve);
  :func:`sized_design`: one (mass, AR, k) design, by HoverSizing or at a fixed <CL> (the studies).
"""

from __future__ import annotations

import numpy as np

from marsflap.physics import atmosphere, wing
from marsflap.cfd.design import design_from_sized_dict, design_from_sizing
from marsflap.surrogate import grid

from .batch import Case

MACH_MAX = 0.1            # eq. 8, the paper's tip Mach number limit
N_GRID = grid.LEVELS ** 3


def grid_design_values(aspect_ratio, k, Re, k_convention="paper", mach_max=MACH_MAX):
    """Dimensional design (SI units) of one (AR, k, Re) grid point, mapped as the sizing loop maps
    it (module docstring; eq. 8-11, 13-14 of Pohly et al. 2021, mars-paper atmosphere)."""
    for name, v in (("aspect_ratio", aspect_ratio), ("reduced_frequency", k), ("Re", Re)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} = {v!r} must be a positive finite number")
    o, _ = atmosphere.mars_paper(0.0)
    rho, mu, a, g = (float(np.real(o[n])) for n in ("rho", "mu", "a", "g"))
    _, u_ref = wing.tip_speed(mach_max, a)                              # eq. 8-9
    geo = wing.wing_geometry(Re, mu, rho, u_ref, aspect_ratio)          # eq. 10-11
    Phi = wing.flap_amplitude(k, aspect_ratio, k_convention)            # eq. 13
    f = wing.flap_frequency(u_ref, Phi, geo["R2"])                      # eq. 14
    mass = rho * u_ref ** 2 * geo["S"] / g                              # nominal: 2<L> = W at <CL> = 1
    return {"c": float(geo["c"]), "R": float(geo["R"]), "f": float(f), "Phi": float(Phi),
            "rho": rho, "mu": mu, "U_ref": float(u_ref), "mass": float(mass), "g": g}


def grid_design(aspect_ratio, k, Re, k_convention="paper", label=""):
    """The :class:`~marsflap.cfd.design.FlappingDesign` of a grid point (paper kinematics)."""
    return design_from_sized_dict(grid_design_values(aspect_ratio, k, Re, k_convention), label=label)


def interleaved_order(levels=grid.LEVELS):
    """Indices of :func:`marsflap.surrogate.grid.grid_cases` in an order whose every prefix spans
    the domain: greedy farthest-point (maximin) on the integer level indices, starting from the
    centre; ties go to the lowest grid index.  The first 9 are the centre and the 8 corners."""
    idx = np.array([(i, j, m) for i in range(levels) for j in range(levels) for m in range(levels)],
                   dtype=float)
    c = (levels - 1) / 2.0
    chosen = [int(np.argmin(np.sum((idx - c) ** 2, axis=1)))]
    d2 = np.sum((idx - idx[chosen[0]]) ** 2, axis=1)
    while len(chosen) < len(idx):
        d2m = d2.copy()
        d2m[chosen] = -1.0
        nxt = int(np.argmax(d2m))           # first maximum: lowest grid index wins ties
        chosen.append(nxt)
        d2 = np.minimum(d2, np.sum((idx - idx[nxt]) ** 2, axis=1))
    return chosen


def ordered_grid_cases(order="interleaved", levels=grid.LEVELS):
    """Grid cases (case_id, AR, k, Re) in ``order``: 'interleaved' or 'grid'."""
    cases = grid.grid_cases(levels)
    if order == "grid":
        return cases
    if order == "interleaved":
        return [cases[i] for i in interleaved_order(levels)]
    raise ValueError(f"case order {order!r} is unknown; allowed: 'interleaved', 'grid'")


def grid_batch(order="interleaved", levels=grid.LEVELS, case_ids=None):
    """The batch (:class:`~.batch.Case` list) of the training grid, optionally restricted to
    ``case_ids``."""
    cases = ordered_grid_cases(order, levels)
    if case_ids is not None:
        unknown = set(case_ids) - {c[0] for c in cases}
        if unknown:
            raise ValueError(f"case ids {sorted(unknown)} are not on the {levels}^3 grid")
        cases = [c for c in cases if c[0] in set(case_ids)]
    return [Case(cid, grid_design(ar, k, re),
                 {"aspect_ratio": ar, "reduced_frequency": k, "Re": re}) for cid, ar, k, re in cases]


def designs_from_cases(cases, atmosphere="mars-paper", k_convention="paper"):
    """Size (mass, AR, k) cases with HoverSizing (one vectorised solve) and return the NS designs
    (``marsflap.cfd.design.FlappingDesign`` with the paper's kinematics, SI units)."""
    from marsflap.problems import solve_problem
    prob = solve_problem("sizing", {k: np.array([c[k] for c in cases], float)
                                    for k in ("mass", "aspect_ratio", "reduced_frequency")},
                         atmosphere=atmosphere, k_convention=k_convention)
    units = {"c": "m", "R": "m", "f": "Hz", "Phi": "rad", "rho": "kg/m**3", "mu": "Pa*s", "U_ref": "m/s",
             "g": "m/s**2"}
    v = {k: np.real(prob.get_val(k, units=u)) for k, u in units.items()}
    return [design_from_sizing(v["c"][i], v["R"][i], v["f"][i], v["Phi"][i], v["rho"][i], v["mu"][i],
                               v["U_ref"][i], mass=c["mass"], g=v["g"][i],
                               label=f"m={c['mass'] * 1e3:g} g AR={c['aspect_ratio']:g} k={c['reduced_frequency']:g}")
            for i, c in enumerate(cases)]


def sized_design(mass=0.01, aspect_ratio=4.0, k=0.2, fixed_cl=None, convention="paper"):
    """(design, info) of one (mass, AR, k) design: the dimensional NS design and a dict of the sizing
    outputs it was made from (Re, CL, c, R, S, f, Phi, U_ref, rho, mu, g, source, Phi_deg and the inputs).

    ``fixed_cl`` None: sized by the sizing group (surrogate <CL>, Newton-solved lift = weight);
    else sized with that <CL> through the same physics functions (eq. 8-14 of Pohly et al. 2021,
    ``mars-paper`` atmosphere, M_max = 0.1), so that a study can pin its design independently of the
    surrogate's current weights."""
    import math
    import os

    if fixed_cl is None:
        from marsflap.problems import solve_problem

        os.environ.setdefault("OPENMDAO_REPORTS", "0")
        prob = solve_problem("sizing", {"mass": mass, "aspect_ratio": aspect_ratio, "reduced_frequency": k})
        v = {n: float(prob.get_val(n)[0]) for n in
             ("Re", "CL", "c", "R", "S", "f", "Phi", "U_ref", "rho", "mu", "g")}
        v["source"] = "HoverSizing (surrogate)"
    else:
        o, _ = atmosphere.mars_paper(0.0)
        _, u_ref = wing.tip_speed(MACH_MAX, float(o["a"]))
        rho, mu, g = float(o["rho"]), float(o["mu"]), float(o["g"])
        Re = wing.explicit_reynolds(mass, g, rho, mu, u_ref, aspect_ratio, fixed_cl)
        geo = wing.wing_geometry(Re, mu, rho, u_ref, aspect_ratio)
        Phi = wing.flap_amplitude(k, aspect_ratio, convention)
        f = wing.flap_frequency(u_ref, Phi, geo["R2"])
        v = {"Re": float(Re), "CL": float(fixed_cl), "c": float(geo["c"]), "R": float(geo["R"]),
             "S": float(geo["S"]), "f": float(f), "Phi": float(Phi), "U_ref": u_ref,
             "rho": rho, "mu": mu, "g": g, "source": f"physics functions with fixed <CL> = {fixed_cl}"}
    v.update(mass=mass, aspect_ratio=aspect_ratio, k=k, Phi_deg=math.degrees(v["Phi"]))
    d = design_from_sizing(v["c"], v["R"], v["f"], v["Phi"], v["rho"], v["mu"], v["U_ref"],
                           mass=mass, g=v["g"],
                           label=f"m={mass} kg AR={aspect_ratio} k={k} ({v['source']})")
    return d, v


def mass_for_reynolds(reynolds, aspect_ratio, k, fixed_cl=1.0):
    """The mass whose fixed-<CL> design (:func:`sized_design`) has Reynolds number ``reynolds``
    (eq. 10-12: L = W gives Re proportional to sqrt(m) at fixed <CL>, density, viscosity and U_ref)."""
    if not (np.isfinite(reynolds) and reynolds > 0):
        raise ValueError(f"Re = {reynolds!r} must be a positive finite Reynolds number")
    _, ref = sized_design(0.01, aspect_ratio, k, fixed_cl=fixed_cl)
    return 0.01 * (reynolds / ref["Re"]) ** 2
