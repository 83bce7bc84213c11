"""Read the force and moment history of a finished case and reduce it to the verification results.

Quantities (frame of :mod:`marsflap.cfd.case`: x vertical/flap axis, y span/pitch axis at t=0):

* lift L(t) = F_x, the aerodynamic force on the wing along the vertical; per wing.
* lift coefficient C_L(t) = L / (0.5 rho U_ref^2 S) (Pohly et al. 2021, eq. 1 and 12, normalised
  on the sizing's U_ref and S exactly as the sizing does).
* flap moment M_phi = M . e_x about the fixed vertical axis through the root (the forces function
  object's moment about the origin); pitch moment M_alpha = M . e_span(t) about the moving span
  axis e_span = Rx(phi - phi0) e_y.
* aerodynamic power (eq. 15): p_phi = -M_phi dphi/dt, p_alpha = -M_alpha dalpha/dt, with the angle
  rates from the same kinematics functions that wrote the motion table; positive parts (eq. 16-17)
  P_i = max(p_i, 0), total P = P_phi + P_alpha (eq. 18).
* power coefficient C_P = <P> / (0.5 rho U_ref^3 S) per wing.
* means: time averages (trapezoidal, eq. 2) over the periods after the first ("cycle means");
  also the paper's eq. 2 window (the first two periods) for comparison with its surrogate.
* cycle-to-cycle change: |<C_L>_last - <C_L>_previous| / |<C_L>_last| over the last two periods.
* lift-to-weight: 2 <L> / (m g), two wings (eq. 1); null when the design has no mass or g.
* cycle-to-cycle change: null for a one-period run (or a last-period <C_L> of exactly 0).

No result is ever NaN: the results file is strict JSON (``marsflap.cfd.json_files.json_text``).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from marsflap.cfd.design import FlappingDesign

_VEC = re.compile(r"\(([^()]*)\)")


class ResultsError(RuntimeError):
    """The force history is missing, incomplete or not finite."""


def _read_dat(path):
    """Rows of (time, total xyz) from a v1912 forces ``force.dat`` / ``moment.dat``."""
    times, vals = [], []
    with open(path) as fh:
        for line in fh:
            if line.startswith("#") or not line.strip():
                continue
            t = line.split(None, 1)
            vec = _VEC.findall(t[1])
            if not vec:
                continue
            times.append(float(t[0]))
            vals.append([float(v) for v in vec[0].split()])
    return np.array(times), np.array(vals).reshape(-1, 3)


def read_force_history(case_dir):
    """Time (s), force (N) and moment about the origin (N m) from every forces output directory
    (a restarted run writes one per start time; later starts override earlier rows)."""
    root = Path(case_dir) / "postProcessing" / "forces"
    if not root.is_dir():
        raise ResultsError(f"no force output in {root} (the solver wrote none)")
    starts = sorted((p for p in root.iterdir() if p.is_dir()), key=lambda p: float(p.name))
    t_all, f_all, m_all = [], [], []
    for start in starts:
        fp, mp = start / "force.dat", start / "moment.dat"
        if not fp.exists() or not mp.exists():
            raise ResultsError(f"force.dat or moment.dat missing in {start}")
        tf, F = _read_dat(fp)
        tm, M = _read_dat(mp)
        n = min(len(tf), len(tm))
        if n == 0:
            continue
        if t_all:
            keep = t_all[-1] < float(start.name) + 1e-15
            t_all[-1], f_all[-1], m_all[-1] = t_all[-1][keep], f_all[-1][keep], m_all[-1][keep]
        t_all.append(tf[:n]); f_all.append(F[:n]); m_all.append(M[:n])
    if not t_all:
        raise ResultsError(f"force output in {root} is empty")
    return np.concatenate(t_all), np.concatenate(f_all), np.concatenate(m_all)


def _rx(theta):
    c, s = np.cos(theta), np.sin(theta)
    return c, s


def _interval_mean(t, y, t0, t1):
    """Trapezoidal time average of y over [t0, t1] (y interpolated at the ends)."""
    mask = (t > t0) & (t < t1)
    tt = np.concatenate([[t0], t[mask], [t1]])
    yy = np.concatenate([[np.interp(t0, t, y)], y[mask], [np.interp(t1, t, y)]])
    return float(np.trapezoid(yy, tt) / (t1 - t0))


def histories(design: FlappingDesign, t, F, M):
    """Time histories (dict of arrays) of lift, C_L, moments and aerodynamic power."""
    kin = design.kinematics
    phi, dphi, alpha, dalpha = kin.angles(t)
    c, s = _rx(phi - kin.phi0())
    e_span = np.stack([np.zeros_like(c), c, s], axis=1)     # Rx(theta) e_y
    q = 0.5 * design.rho * design.U_ref ** 2 * design.S
    M_flap = M[:, 0]
    M_pitch = np.einsum("ij,ij->i", M, e_span)
    p_flap = -M_flap * dphi
    p_pitch = -M_pitch * dalpha
    return {
        "t": t, "t_over_T": t / kin.period, "L": F[:, 0], "CL": F[:, 0] / q,
        "M_flap": M_flap, "M_pitch": M_pitch, "p_flap": p_flap, "p_pitch": p_pitch,
        "P_flap": np.maximum(p_flap, 0.0), "P_pitch": np.maximum(p_pitch, 0.0),
    }


#: phase bins of the recorded histories (issue 13: at least 64 per period)
N_PHASE_BINS = 64


def phase_binned(t, h, period, t0, t1, n_bins=N_PHASE_BINS):
    """Phase-averaged histories over the whole periods in [t0, t1]: each quantity of ``h`` averaged
    over bin b = [b, b+1) T/n_bins of every period (trapezoidal means, :func:`_interval_mean`), then over
    the periods.  Returns {'n_bins', 'phase' (bin centres, t/T), 'window_s', name: [n_bins values]}."""
    n_per = int(round((t1 - t0) / period))
    if n_per < 1:
        raise ResultsError(f"no whole period in the window [{t0:.6g}, {t1:.6g}] s to phase-average")
    edges = np.linspace(0.0, period, n_bins + 1)
    out = {"n_bins": n_bins, "phase": ((edges[:-1] + edges[1:]) / (2 * period)).tolist(),
           "window_s": [t0, t0 + n_per * period]}
    for name, y in h.items():
        vals = np.zeros(n_bins)
        for i in range(n_per):
            base = t0 + i * period
            vals += [_interval_mean(t, y, base + edges[b], base + edges[b + 1]) for b in range(n_bins)]
        out[name] = (vals / n_per).tolist()
    return out


def coefficient_histories(design: FlappingDesign, t, F, M):
    """C_L, C_D and the aerodynamic flap and pitch moment coefficients over time (on 0.5 rho U_ref^2 S,
    moments also on the mean chord c).  Drag is the force component against the wing's motion in the
    stroke plane: e_t = d(e_span)/d(theta) = (0, -sin theta, cos theta), D = -sign(dphi) F.e_t."""
    h = histories(design, t, F, M)
    kin = design.kinematics
    phi, dphi, _, _ = kin.angles(t)
    c, s = _rx(phi - kin.phi0())
    e_t = np.stack([np.zeros_like(c), -s, c], axis=1)
    q = 0.5 * design.rho * design.U_ref ** 2 * design.S
    drag = -np.sign(dphi) * np.einsum("ij,ij->i", F, e_t)
    return {"CL": h["CL"], "CD": drag / q, "CM_flap": h["M_flap"] / (q * design.c),
            "CM_pitch": h["M_pitch"] / (q * design.c)}


def summarise(case_dir, meta, n_periods=None):
    """The verification results of a finished case (a JSON-able dict) over ``n_periods``
    (default: the case's ``n_periods``; an extended run passes the periods it reached).

    Raises ResultsError when the history does not reach the end time (a half-written run) or holds
    non-finite values.
    """
    design = FlappingDesign.from_dict(meta["design"])
    n_periods = int(n_periods or meta["settings"]["n_periods"])
    T = design.period
    t, F, M = read_force_history(case_dir)
    t_end = n_periods * T
    if t[-1] < t_end * (1.0 - 1e-6):
        raise ResultsError(f"force history in {case_dir} ends at t = {t[-1]:.6g} s before the "
                           f"end time {t_end:.6g} s: the run did not finish")
    if not (np.all(np.isfinite(F)) and np.all(np.isfinite(M))):
        raise ResultsError(f"force history in {case_dir} holds NaN or infinite values")
    h = histories(design, t, F, M)
    q = 0.5 * design.rho * design.U_ref ** 2 * design.S
    qp = 0.5 * design.rho * design.U_ref ** 3 * design.S
    start = T if n_periods > 1 else 0.0
    means = {k: _interval_mean(t, h[k], start, t_end)
             for k in ("L", "CL", "M_flap", "M_pitch", "P_flap", "P_pitch")}
    per_period = [_interval_mean(t, h["CL"], i * T, (i + 1) * T) for i in range(n_periods)]
    per_period_P = {k: [_interval_mean(t, h[k], i * T, (i + 1) * T) / qp for i in range(n_periods)]
                    for k in ("P_flap", "P_pitch")}
    # None (JSON null), never NaN: no change with one period; no ratio without a weight
    change = (abs(per_period[-1] - per_period[-2]) / abs(per_period[-1])
              if n_periods >= 2 and per_period[-1] != 0 else None)
    weight = design.weight
    l_over_w = (2.0 * means["L"] / weight
                if math.isfinite(weight) and weight > 0 else None)
    two = min(2, n_periods)
    res = {
        "CL_mean": means["CL"],
        "L_mean": means["L"],
        "lift_to_weight": l_over_w,
        "CL_per_period": per_period,
        "CL_first_two_periods": _interval_mean(t, h["CL"], 0.0, two * T),
        # the paper's window (eq. 2) and the per-period means for the power coefficients too (issue 13)
        "CP_aero_flap_first_two_periods": _interval_mean(t, h["P_flap"], 0.0, two * T) / qp,
        "CP_aero_pitch_first_two_periods": _interval_mean(t, h["P_pitch"], 0.0, two * T) / qp,
        "CP_aero_flap_per_period": per_period_P["P_flap"],
        "CP_aero_pitch_per_period": per_period_P["P_pitch"],
        "cycle_change_CL": change,
        "M_flap_mean": means["M_flap"],
        "M_pitch_mean": means["M_pitch"],
        "P_aero_flap_mean": means["P_flap"],
        "P_aero_pitch_mean": means["P_pitch"],
        "P_aero_mean": means["P_flap"] + means["P_pitch"],
        "CP_aero_flap": means["P_flap"] / qp,
        "CP_aero_pitch": means["P_pitch"] / qp,
        "CP_aero": (means["P_flap"] + means["P_pitch"]) / qp,
        "averaging_window_s": [start, t_end],
        "n_periods": n_periods,
        "period_s": T,
        "dynamic_pressure_area": q,
        "meshed_area_over_S": meta["layout"]["meshed_area"] / design.S,
        "Re": design.Re,
        "aspect_ratio": design.aspect_ratio,
        "reduced_frequency_actual": design.reduced_frequency_actual,
        # phase-resolved C_L, C_D, C_M over the averaged periods (2..n; the only one for a 1-period run)
        "phase_histories": phase_binned(t, coefficient_histories(design, t, F, M), T, start, t_end),
    }
    for k, v in res.items():
        if isinstance(v, float) and not math.isfinite(v):
            raise ResultsError(f"result {k} is not finite in {case_dir}")
    return res


def load_histories(case_dir):
    """Time histories of a case (for plots)."""
    from marsflap.cfd.case import read_case_meta
    meta = read_case_meta(case_dir)
    design = FlappingDesign.from_dict(meta["design"])
    t, F, M = read_force_history(case_dir)
    return histories(design, t, F, M)


def solver_version(case_dir):
    """OpenFOAM version from the pimpleFoam log header (e.g. 'v1912 (patch 200626)'), or ''."""
    try:
        with open(Path(case_dir) / "log.pimpleFoam", errors="replace") as fh:
            head = fh.read(4000)
    except OSError:
        return ""
    m = re.search(r"^Build\s*:\s*OPENFOAM=(\d+)(?:\s+patch=(\d+))?", head, re.M)
    if m:
        return f"v{m.group(1)}" + (f" (patch {m.group(2)})" if m.group(2) else "")
    m = re.search(r"Version:\s*([\w.]+)", head)
    return m.group(1) if m else ""
