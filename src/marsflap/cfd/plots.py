"""Pictures of a finished case: the lift history and a chordwise flow slice (paper Fig. 6-7 style).

The flow slice is taken in the wing frame: the mesh moves rigidly with the wing, so a cell's
position at t = 0 (``postProcess -func writeCellCentres -time 0``) is its position in the wing
frame at every time, and a global vector v is brought into the wing frame by R(t)^T v with
R = Rx(phi - phi0) Ry(alpha) (the composition of tabulated6DoFMotion, see ``case.py``).
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np


def _mpl():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_lift_history(case_dir, path, title="", cl_reference=None):
    """C_L(t) over t/T with the period means; writes a PNG to ``path``."""
    from marsflap.cfd.reader import load_histories
    from marsflap.cfd.integrity import finished_results

    plt = _mpl()
    h = load_histories(case_dir)
    res = finished_results(case_dir)
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(h["t_over_T"], h["CL"], lw=1, label=r"$C_L(t)$, OpenFOAM")
    if res:
        a, b = res["averaging_window_s"]
        T = res["period_s"]
        ax.hlines(res["CL_mean"], a / T, b / T, colors="C1",
                  label=rf"$\langle C_L\rangle_{{NS}}$ = {res['CL_mean']:.3f}")
    if cl_reference is not None:
        ax.axhline(cl_reference, color="C2", ls="--",
                   label=rf"$\langle C_L\rangle$ surrogate = {cl_reference:.3f}")
    ax.set_xlabel("t / T")
    ax.set_ylabel(r"$C_L = L / (\frac{1}{2}\rho U_{ref}^2 S)$")
    lo, hi = np.percentile(h["CL"], [1, 99])
    ax.set_ylim(min(lo, 0) - 0.2, hi + 0.5)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def _cell_data(case_dir):
    """Cell centres and volumes of the undeformed mesh (wing frame)."""
    from foamlib import FoamFieldFile

    from marsflap.cfd.openfoam_env import foam_environment

    case_dir = Path(case_dir)
    if not (case_dir / "0" / "C").exists() or not (case_dir / "0" / "V").exists():
        for func in ("writeCellCentres", "writeCellVolumes"):
            with open(case_dir / f"log.postProcess.{func}", "w") as fh:
                subprocess.run(["postProcess", "-func", func, "-time", "0"], cwd=case_dir,
                               env=foam_environment(), stdout=fh, stderr=subprocess.STDOUT,
                               check=True)
    C = np.asarray(FoamFieldFile(case_dir / "0" / "C").internal_field)
    V = np.asarray(FoamFieldFile(case_dir / "0" / "V").internal_field)
    return C, V


def plot_flow_slice(case_dir, path, time_name=None, span_fraction=0.5):
    """Spanwise vorticity and Q in the chordwise plane y = span_fraction R (wing frame) at the
    written time ``time_name`` (default: the first write in the last period at a quarter period,
    i.e. mid-stroke, else the last write).  Writes a PNG to ``path``; returns the time used."""
    from foamlib import FoamFieldFile
    from scipy.interpolate import griddata

    from marsflap.cfd.case import read_case_meta
    from marsflap.cfd.design import FlappingDesign

    plt = _mpl()
    case_dir = Path(case_dir)
    meta = read_case_meta(case_dir)
    design = FlappingDesign.from_dict(meta["design"])
    times = _written_times(case_dir)
    if not times and (case_dir / "processor0").is_dir():
        _reconstruct(case_dir)
        times = _written_times(case_dir)
    if not times:
        raise FileNotFoundError(f"no written vorticity field in {case_dir}")
    if time_name is None:
        T = design.period
        n = meta["settings"]["n_periods"]
        target = (n - 1 + 0.25) * T
        time_name = min(times, key=lambda s: abs(float(s) - target))
    t = float(time_name)
    C, V = _cell_data(case_dir)
    size = np.cbrt(V)
    # the slice plane sits a quarter of the finest cell off the grid planes, so that exactly one
    # layer of cells of every refinement level is cut
    y0 = span_fraction * design.R + 0.25 * meta["layout"]["h"]
    sel = np.abs(C[:, 1] - y0) < 0.5 * size
    w = np.asarray(FoamFieldFile(case_dir / time_name / "vorticity").internal_field)[sel]
    Q = np.asarray(FoamFieldFile(case_dir / time_name / "Q").internal_field)[sel]
    kin = design.kinematics
    phi, _, alpha, _ = kin.angles(np.array([t]))
    th, al = float(phi[0] - kin.phi0()), float(alpha[0])
    Rx = np.array([[1, 0, 0], [0, math.cos(th), -math.sin(th)], [0, math.sin(th), math.cos(th)]])
    Ry = np.array([[math.cos(al), 0, math.sin(al)], [0, 1, 0], [-math.sin(al), 0, math.cos(al)]])
    Rm = Rx @ Ry
    w_wing = w @ Rm          # rows: (R^T w)^T = w^T R
    c = design.c
    x, z = C[sel, 0] / c, C[sel, 2] / c
    ext = 2.5
    gx, gz = np.meshgrid(np.linspace(-ext - 1.3, ext, 320), np.linspace(-ext, ext, 300))
    wy = griddata((x, z), w_wing[:, 1] * c / design.U_ref, (gx, gz), method="linear")
    qq = griddata((x, z), Q * (c / design.U_ref) ** 2, (gx, gz), method="linear")
    chord = design.c_root * math.sqrt(max(0.0, 1 - span_fraction ** 2)) / c
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.4))
    wmax = float(np.nanpercentile(np.abs(wy), 99.5)) or 1.0
    im = ax[0].pcolormesh(gx, gz, wy, cmap="RdBu_r", vmin=-wmax, vmax=wmax, shading="auto")
    fig.colorbar(im, ax=ax[0], label=r"$\omega_{span}\, c / U_{ref}$")
    qmax = float(np.nanpercentile(qq, 99.5))
    qmax = qmax if qmax > 0 else 1.0
    im2 = ax[1].pcolormesh(gx, gz, np.clip(qq, 0.0, None), cmap="magma", vmin=0, vmax=qmax,
                           shading="auto")
    fig.colorbar(im2, ax=ax[1], label=r"$Q\, c^2/U_{ref}^2$ (Q > 0: vortex cores)")
    for a, col in zip(ax, ("k", "w")):
        a.plot([-chord, 0], [0, 0], "-", color=col, lw=3)
        a.set_aspect("equal")
        a.set_xlabel("x / c (up, wing frame; leading edge at 0)")
        a.set_ylabel("z / c (wing frame)")
    fig.suptitle(f"chordwise slice at y = {span_fraction:g} R, t/T = {t / design.period:.3f}, "
                 f"phi = {math.degrees(float(phi[0])):.1f} deg, alpha = {math.degrees(al):.1f} deg",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return time_name


def _written_times(case_dir):
    return sorted((p.name for p in Path(case_dir).iterdir()
                   if p.is_dir() and _is_float(p.name) and float(p.name) > 0
                   and (p / "vorticity").exists()), key=float)


def _reconstruct(case_dir):
    """reconstructPar a parallel run's written fields (log in log.reconstructPar)."""
    from marsflap.cfd.openfoam_env import foam_environment

    with open(Path(case_dir) / "log.reconstructPar", "w") as fh:
        subprocess.run(["reconstructPar"], cwd=case_dir, env=foam_environment(), stdout=fh,
                       stderr=subprocess.STDOUT, check=True)


def _is_float(s):
    try:
        float(s)
        return True
    except ValueError:
        return False
