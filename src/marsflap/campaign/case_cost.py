"""What an NS case will cost before it runs: its cells (the mesh layout, exact) and its steps per
period and seconds, scaled from a recorded resolution-study case of the same level.

The validations (``runs/validate_flapping_wing.py``, ``runs/validate_li_nabawy.py``) print it with
``--estimate-only``.  The scaling: steps per period go with T u_max / h at a fixed maxCo (u_max from
:func:`courant_speed`, h the near-wing cell size c / cells per chord), seconds with cells x steps at
the reference case's cell-steps per second, times the parallel speed-up of 2 ranks on a 2-core
machine (1.8-1.95 x serial, docs/openfoam.md).
"""

from __future__ import annotations

import csv

import numpy as np

from marsflap.cfd.mesh_layout import mesh_layout
from marsflap.cfd.settings import LEVELS

#: parallel speed-up of 2 or more ranks on the 2-core machine the reference cases ran on
SPEEDUP_2_RANKS = 1.9


def estimated_cells(design, level):
    """Cells of the case at ``level`` (the mesh layout's count, which matches checkMesh exactly on the
    recorded study)."""
    return mesh_layout(design, LEVELS[level]).cells


def courant_speed(design, n=4000):
    """Largest speed of the finest box relative to the fluid at rest: flap rate times the box's
    outer radius plus pitch rate times the box's chordwise reach (an upper bound)."""
    kin = design.kinematics
    t = np.linspace(0.0, kin.period, n + 1)
    _, dphi, _, dalpha = kin.angles(t)
    return float(np.max(np.abs(dphi)) * (design.R + 0.5 * design.c)
                 + np.max(np.abs(dalpha)) * (design.c_root + 0.5 * design.c))


def _speedup(n_procs):
    """Parallel speed-up on the 2-core machine; more ranks than cores gain nothing."""
    return 1.0 if n_procs <= 1 else SPEEDUP_2_RANKS


def cost_estimate(design, levels, n_periods, study_csv, n_procs=2):
    """Cells, steps per period and seconds per level of ``design``, scaled from the recorded
    resolution-study case of the same level (``study_csv``: the Appendix A study's results.csv, mesh
    part, maxCo 1) on its own design (:data:`marsflap.campaign.resolution_study.DEFAULT_DESIGN`)."""
    from .designs import sized_design
    from .resolution_study import DEFAULT_DESIGN, STUDY_CL

    with open(study_csv, newline="") as fh:
        rows = {r["level"]: r for r in csv.DictReader(fh)
                if r["study"] == "mesh" and r["status"] == "done" and float(r["max_courant"]) == 1.0}
    ref_design, _ = sized_design(*DEFAULT_DESIGN, fixed_cl=STUDY_CL)
    out = []
    for lv in levels:
        r = rows.get(lv)
        if r is None:
            raise ValueError(f"level {lv!r}: no recorded resolution-study case in {study_csv} to scale "
                             f"the cost from; recorded: {', '.join(rows)}")
        h, h_ref = design.c / LEVELS[lv].cells_per_chord, ref_design.c / LEVELS[lv].cells_per_chord
        ratio = ((design.period * courant_speed(design) / h)
                 / (ref_design.period * courant_speed(ref_design) / h_ref))
        steps = float(r["steps_per_period"]) * ratio
        cells = estimated_cells(design, lv)
        rate = float(r["cells"]) * float(r["steps_per_period"]) * int(r["n_periods"]) / float(r["wall_s"])
        rate *= _speedup(n_procs) / _speedup(int(r["n_procs"]))
        seconds = cells * steps * n_periods / rate
        out.append({"level": lv, "cells_per_chord": LEVELS[lv].cells_per_chord, "cells": cells,
                    "steps_per_period": round(steps), "n_periods": n_periods,
                    "cell_steps_per_s": rate, "seconds": seconds,
                    "scaled_from": f"resolution_study {lv}: {r['cells']} cells, "
                                   f"{float(r['steps_per_period']):.0f} steps/period, {float(r['wall_s']):.0f} s"})
    return out


def estimate_lines(label, estimates, n_procs):
    """The ``--estimate-only`` lines of a list of :func:`cost_estimate` entries."""
    return [f"{label}{e['level']:9s} {e['cells']:8d} cells, ~{e['steps_per_period']} steps/period, "
            f"{e['n_periods']} periods: ~{e['seconds'] / 60:.0f} min on {n_procs} rank(s) "
            f"(scaled from {e['scaled_from']})" for e in estimates]
