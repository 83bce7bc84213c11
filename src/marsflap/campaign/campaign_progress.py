"""The progress of a multi-stage NS campaign in numbers, from its committed per-case records: cases
done / failed / planned per stage, machine hours spent (the cases' wall times), the median case and
the hours left (cases left x the median case so far).  ``runs/ns_v2_campaign.py`` writes it for the
v2 database (stages tuning, grid, box, table3)."""

from __future__ import annotations

import json
import statistics
from pathlib import Path

from .resolution_study import BOX_CENTRE, BOX_POINTS


def stage_records(directory, pattern="*.json"):
    """The JSON records of a folder (unreadable files left out), sorted by name."""
    out = []
    for p in sorted(Path(directory).glob(pattern)):
        try:
            out.append(json.loads(p.read_text()))
        except (OSError, ValueError):
            continue
    return out


def box_records(studies):
    """The box study's records of the v2 stage (extra-fine at every box point, the time pass and the
    periods run at the centre) under ``studies`` (runs/results/resolution_study), and how many it plans."""
    recs = []
    for ar, k, re in BOX_POINTS:
        cases = Path(studies) / f"AR{ar:g}_k{k:g}_Re{re:g}" / "cases"
        recs += stage_records(cases, "mesh_extra-fine_*.json")
        if (ar, k, re) == BOX_CENTRE:
            recs += stage_records(cases, "time_*.json") + stage_records(cases, "periods_*.json")
    return recs, len(BOX_POINTS) + 4


def tuning_records(studies):
    """The solver-settings records at the box centre, and how many the stage plans (4)."""
    ar, k, re = BOX_CENTRE
    return stage_records(Path(studies) / f"AR{ar:g}_k{k:g}_Re{re:g}" / "cases", "solver_*.json"), 4


def stage_progress(recs, planned):
    """{done, failed, planned, hours, median_case_s, hours_left} of one stage's records."""
    done = [r for r in recs if r.get("status") == "done"]
    walls = [float(r["cost"]["wall_s"]) for r in done if (r.get("cost") or {}).get("wall_s")]
    median = statistics.median(walls) if walls else None
    left = max(planned - len(done), 0)
    return {"done": len(done), "failed": sum(r.get("status") == "failed" for r in recs),
            "planned": planned, "hours": sum(walls) / 3600.0, "median_case_s": median,
            "hours_left": (left * median / 3600.0) if median else None}


def progress_markdown(rows, stamp, script):
    """The progress table (markdown) of {stage: :func:`stage_progress`}."""
    lines = ["# NS database v2: campaign progress", "",
             f"Updated {stamp} by `{script}` from the committed per-case records (machine hours "
             "are the cases' wall times on the shared 2-core machine; hours left = cases left x the median "
             "case so far).", "",
             "| stage | done | failed | planned | hours spent | median case | hours left (estimate) |",
             "|---|---|---|---|---|---|---|"]
    for stage, r in rows.items():
        med = f"{r['median_case_s']:.0f} s" if r["median_case_s"] else "-"
        left = f"{r['hours_left']:.1f}" if r["hours_left"] is not None else "unknown"
        lines.append(f"| {stage} | {r['done']} | {r['failed']} | {r['planned']} | {r['hours']:.2f} | {med} | {left} |")
    total = sum(r["hours"] for r in rows.values())
    lines += ["", f"Total so far: {total:.2f} machine hours."]
    return "\n".join(lines) + "\n"
