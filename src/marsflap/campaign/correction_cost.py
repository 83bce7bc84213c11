"""Cost against error of the mesh-corrected NS data (issue 19, item 3): what each choice of the
database's mesh level buys.

For each candidate database level L (coarse, medium, baseline), every uniform resolution-study ladder
gives the level's value and the ladder's converged estimate (the target of
:func:`marsflap.campaign.mesh_ladders.correction_points`, from the ladder's finest three levels).
Per L and quantity this module reports

* ``uncorrected_rms``: rms of value_L / target - 1 (the data at L used as they are);
* ``loo_rms``: the leave-one-out rms error of the correction r(AR, k, Re) refitted with L as the
  reference level (:func:`marsflap.campaign.mesh_correction.fit_correction`, the same basis choice);
* ``combined_error``: sqrt(loo_rms^2 + u_target_rms^2) (:func:`~.mesh_correction.combined_error`), the
  stated error of data at L after the correction;
* ``u_target_rms``: the targets' own uncertainty, the same for every L: the floor of the combined
  error that no choice of L removes (only finer ladders do);

and the cost of one database case at L: the work ``cells x time steps`` per period (deterministic,
from the records; the cost of a CFD case is close to proportional to it) and the recorded wall time
per period on the ranks used (measured on a shared machine, so only indicative).  A level that is
also in the target's triple (baseline) is not independent of its target: its errors are optimistic
and are flagged (``in_target``).

Plain numpy on recorded numbers; no NS run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .mesh_correction import combined_error, fit_correction
from .mesh_ladders import CORRECTION_FAMILY, QUANTITIES, best_estimate, correction_points
from . import records as rec_mod

#: the database levels the curve compares (each needs the ladders to have it)
CANDIDATE_LEVELS = ("coarse", "medium", "baseline")


def _level_cost(ladders, root, level):
    """Median over the ladders of (cells x steps per period, wall s per period, ranks) at ``level``."""
    work, wall, procs = [], [], set()
    for lad in ladders:
        if level not in lad.levels:
            continue
        rec = rec_mod.read_record(root / lad.files[lad.levels.index(level)])
        cost = rec.get("cost") or {}
        n_periods = (rec.get("settings") or {}).get("n_periods")
        if not (cost.get("cells") and cost.get("steps_per_period") and cost.get("wall_s") and n_periods):
            continue
        work.append(cost["cells"] * cost["steps_per_period"])
        wall.append(cost["wall_s"] / n_periods)
        procs.add(cost.get("n_procs"))
    if not work:
        return None
    return {"cell_steps_per_period": float(np.median(work)), "wall_s_per_period": float(np.median(wall)),
            "n_ladders_costed": len(work), "n_procs": sorted(p for p in procs if p)}


def cost_error_curve(ladders, root, levels=CANDIDATE_LEVELS, quantities=tuple(QUANTITIES)):
    """{'levels': [{level, cost, quantities: {q: {...}}}], 'u_target_rms': {q}} for the uniform
    ``ladders`` read from results ``root`` (:func:`marsflap.campaign.mesh_ladders.read_ladders`).

    Per level: only ladders that have it enter (``n_points``); a level no ladder has (or with too few
    points for a leave-one-out fit) is reported with ``error`` instead of numbers."""
    root = Path(root)
    uniform = [lad for lad in ladders if lad.family == CORRECTION_FAMILY]
    out, floor = [], {}
    for level in levels:
        have = [lad for lad in uniform if level in lad.levels]
        row = {"level": level, "cost": _level_cost(have, root, level), "quantities": {}}
        for q in quantities:
            try:
                points, _ = correction_points(have, q, reference=level)
                model, loo = fit_correction(points, q)
            except ValueError as exc:
                row["quantities"][q] = {"error": str(exc)}
                continue
            loo_rms = loo[model.basis]["rms"]
            comb, u_rms = combined_error(loo_rms, points)
            unc = float(np.sqrt(np.mean([(p["reference"] / p["target"] - 1) ** 2 for p in points])))
            in_target = sum(level in p["levels"][-3:] for p in points)
            row["quantities"][q] = {"n_points": len(points), "basis": model.basis, "uncorrected_rms": unc,
                                    "loo_rms": float(loo_rms), "combined_error": comb, "u_target_rms": u_rms,
                                    "in_target": in_target}
            if level == "medium" or q not in floor:
                floor[q] = u_rms
        out.append(row)
    return {"levels": out, "u_target_rms": floor}


def floor_by_finest_level(ladders, root, quantities=tuple(QUANTITIES)):
    """How the targets' uncertainty (the floor of the combined error) moves with the finest level of
    the ladders: for the uniform ladders that reach 'extra-fine', the rms relative uncertainty of the
    target from the triple ending at 'fine' against the triple ending at 'extra-fine', with the cost
    of the finest level of each (:func:`_level_cost`).  {'n_ladders', 'studies', 'rows': [{finest,
    cost, u_target_rms: {q}, target_shift_rms: {q}}]}; target_shift_rms: rms of the relative change of
    the target from the 'fine' triple's (0 for that row)."""
    root = Path(root)
    have = [lad for lad in ladders if lad.family == CORRECTION_FAMILY and "extra-fine" in lad.levels]
    rows = []
    base = {}
    for finest in ("fine", "extra-fine"):
        row = {"finest": finest, "cost": _level_cost(have, root, finest), "u_target_rms": {},
               "target_shift_rms": {}}
        for q in quantities:
            u, shift = [], []
            for lad in have:
                cpc, vals = lad.series(q)
                levels = [lv for lv, v in zip(lad.levels, lad.values[q]) if v is not None]
                if finest not in levels:
                    continue
                n = levels.index(finest) + 1
                est = best_estimate(cpc[:n], vals[:n])
                u.append(est["uncertainty"] / abs(est["value"]))
                base.setdefault((lad.study, q), est["value"])
                shift.append(est["value"] / base[(lad.study, q)] - 1)
            row["u_target_rms"][q] = float(np.sqrt(np.mean(np.square(u)))) if u else None
            row["target_shift_rms"][q] = float(np.sqrt(np.mean(np.square(shift)))) if shift else None
        rows.append(row)
    return {"n_ladders": len(have), "studies": [lad.study for lad in have], "rows": rows}


def floor_markdown(floor):
    """:func:`floor_by_finest_level` as a Markdown table."""
    lines = [f"Ladders reaching extra-fine: {floor['n_ladders']} ({', '.join(floor['studies'])}).", "",
             "| finest level of the target's triple | cost: cells x steps / period | wall s / period | quantity | "
             "target uncertainty rms | target shift from the fine triple (rms) |", "|---|---|---|---|---|---|"]
    for row in floor["rows"]:
        c = row["cost"] or {}
        cost = f"{c['cell_steps_per_period']:.3g}" if c else "–"
        wall = f"{c['wall_s_per_period']:.0f}" if c else "–"
        for q, u in row["u_target_rms"].items():
            if u is None:
                continue
            lines.append(f"| {row['finest']} | {cost} | {wall} | {QUANTITIES[q]} | {100 * u:.1f} % | "
                         f"{100 * row['target_shift_rms'][q]:.1f} % |")
    return "\n".join(lines)


def curve_markdown(curve):
    """The curve as a Markdown table (one row per level and quantity)."""
    lines = ["| level | cost: cells x steps / period | wall s / period | quantity | points | uncorrected rms | "
             "corrected LOO rms | combined error | target uncertainty (floor) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in curve["levels"]:
        c = row["cost"] or {}
        cost = f"{c['cell_steps_per_period']:.3g}" if c else "–"
        wall = f"{c['wall_s_per_period']:.0f}" if c else "–"
        for q, v in row["quantities"].items():
            if "error" in v:
                lines.append(f"| {row['level']} | {cost} | {wall} | {QUANTITIES[q]} | – | {v['error']} | | | |")
                continue
            flag = (f" (in {v['in_target']} of {v['n_points']} targets' triples: optimistic)"
                    if v["in_target"] else "")
            lines.append(f"| {row['level']} | {cost} | {wall} | {QUANTITIES[q]} | {v['n_points']} | "
                         f"{100 * v['uncorrected_rms']:.1f} % | {100 * v['loo_rms']:.1f} %{flag} | "
                         f"{100 * v['combined_error']:.1f} % | {100 * v['u_target_rms']:.1f} % |")
    return "\n".join(lines)
