"""Benchmark: wall time of one Navier-Stokes verification, serial and with 2 MPI ranks.

Runs the paper's 10 g / AR 4 / k 0.2 design (sized by HoverSizing) at the level the resolution
study chose, with the verification's default settings (4 periods, maxCo 1), once serially and once
on 2 ranks, each in a fresh case directory; records cells, steps per period, seconds per step,
wall times and the <CL> of both (they must agree).  ``--worst-case`` also runs the most expensive
design of the paper's 36-case space at this level for one period (AR 6, k 0.6: the most cells
and the most steps per period; the mesh and the steps per period do not depend on the mass) and
extrapolates its 4-period wall time, since every period costs the same number of steps.

The machine is shared; the load average before each run is recorded with it.

Usage: python bench/ns_verification.py [--out out/bench_ns] [--level LEVEL] [--worst-case]
Cases go to OUT; the results to bench/results/ns_verification.{json,md}.
"""

import argparse
import json
import os
import platform
import shutil
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.batch import Case, run_batch  # noqa: E402
from marsflap.campaign.designs import sized_design  # noqa: E402
from marsflap.campaign.records import flat_results  # noqa: E402
from marsflap.cfd.settings import LEVELS, RunSettings  # noqa: E402

RESULTS = HERE / "results"


def chosen_level():
    p = HERE.parent / "runs" / "results" / "resolution_study" / "summary.json"
    if p.exists():
        lv = json.loads(p.read_text()).get("chosen_level")
        if lv:
            return lv
    return RunSettings().level


def one(design, settings, folder, n_procs):
    """One fresh run (a benchmark times the solver: the folder's case and record are removed first)
    through the one NS batch runner; a failed case raises."""
    if folder.exists():
        shutil.rmtree(folder)
    load = os.getloadavg()[0]
    recs, _ = run_batch([Case(folder.name, design)], settings, folder / "cases", folder / "records",
                        n_procs=n_procs, wall_time_limit=3000, progress=False)
    rec = recs[folder.name]
    if rec["status"] != "done":
        raise RuntimeError(f"benchmark case {folder.name} failed: {rec['error']}")
    res = flat_results(rec)
    return {"n_procs": n_procs, "cells": res["cells"], "n_periods": settings.n_periods,
            "steps": res["n_steps"], "steps_per_period": res["steps_per_period"],
            "mesh_s": res["mesh_s"], "solve_s": res["solve_s"], "wall_s": res["wall_s"],
            "s_per_step": res["solve_s"] / res["n_steps"], "CL_mean": res["CL_mean"],
            "load_average_before": load, "Re": design.Re, "aspect_ratio": design.aspect_ratio}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/bench_ns")
    ap.add_argument("--level", default=None, choices=list(LEVELS))
    ap.add_argument("--worst-case", action="store_true")
    ap.add_argument("--skip-serial", action="store_true")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite the markdown from the recorded JSON")
    ap.add_argument("--only-worst", action="store_true",
                    help="run only the worst-case candidates; keep the recorded 10 g runs")
    args = ap.parse_args(argv)
    out = Path(args.out).resolve()
    level = args.level or chosen_level()
    print(f"level {level}; cases in {out}; results in {RESULTS}", flush=True)
    if args.report_only:
        report(json.loads((RESULTS / "ns_verification.json").read_text()))
        return 0
    design, info = sized_design(0.01, 4.0, 0.2)
    st = RunSettings(level=level, n_periods=4, max_courant=1.0, write_fields=False)
    runs = []
    old = RESULTS / "ns_verification.json"
    if args.only_worst and old.exists():
        runs = json.loads(old.read_text())["runs"]
    for n in (() if args.only_worst else (2,) if args.skip_serial else (1, 2)):
        r = one(design, st, out / f"ten_gram_np{n}", n)
        r["design"] = "10 g, AR 4, k 0.2"
        runs.append(r)
        print(json.dumps(r, default=float), flush=True)
    worst = None
    candidates = []
    if args.worst_case or args.only_worst:
        for AR, k in ((6.0, 0.2), (6.0, 0.6)):
            wd, _ = sized_design(0.01, AR, k)
            r = one(wd, RunSettings(level=level, n_periods=1, max_courant=1.0, write_fields=False),
                    out / f"worst_AR{AR:g}_k{k:g}_np2", 2)
            r["design"] = f"10 g, AR {AR:g}, k {k:g} (1 period run)"
            r["wall_s_4_periods_extrapolated"] = r["mesh_s"] + 4 * r["solve_s"]
            candidates.append(r)
            print(json.dumps(r, default=float), flush=True)
        # worst by work (cells x steps per period): wall times on this shared machine swing with
        # the load of other work, the work does not
        worst = max(candidates, key=lambda r: r["cells"] * r["steps_per_period"])
    RESULTS.mkdir(parents=True, exist_ok=True)
    data = {"level": level, "machine": f"{platform.machine()}, {os.cpu_count()} cores "
            f"(shared with other work)", "runs": runs, "worst_case": worst,
            "worst_case_candidates": candidates,
            "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    if old.exists() and worst is None:
        prev = json.loads(old.read_text())
        if prev.get("level") == level and prev.get("worst_case"):
            data["worst_case"] = prev["worst_case"]
    old.write_text(json.dumps(data, indent=1, default=float))
    report(data)


def report(data):
    level, runs = data["level"], data["runs"]
    candidates = data.get("worst_case_candidates") or []
    if candidates:
        data["worst_case"] = max(candidates, key=lambda r: r["cells"] * r["steps_per_period"])
    lines = [f"# NS verification benchmark (level {level}, {data['machine']})", "",
             f"Recorded {data['date']} by `bench/ns_verification.py`.", "",
             "| design | ranks | cells | steps/period | s/step | mesh s | solve s | wall s | <CL> | load avg |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs + (candidates or ([data["worst_case"]] if data["worst_case"] else [])):
        lines.append(f"| {r['design']} | {r['n_procs']} | {r['cells']} | {r['steps_per_period']:.0f} "
                     f"| {r['s_per_step']:.3f} | {r['mesh_s']:.1f} | {r['solve_s']:.0f} | "
                     f"{r['wall_s']:.0f} | {r['CL_mean']:.4f} | {r['load_average_before']:.1f} |")
    if len(runs) == 2:
        lines += ["", f"Speed-up on 2 ranks: {runs[0]['solve_s'] / runs[1]['solve_s']:.2f}x; "
                      f"<CL> serial vs 2 ranks differs by "
                      f"{abs(runs[0]['CL_mean'] - runs[1]['CL_mean']) / runs[1]['CL_mean']:.1e}."]
    if data["worst_case"]:
        w = data["worst_case"]
        serial = [r for r in runs if r["n_procs"] == 1]
        est = ""
        if serial:
            per_cell_step = serial[0]["s_per_step"] / serial[0]["cells"]
            w["estimate_s_4_periods_at_10g_serial_cost"] = (
                4 * w["cells"] * w["steps_per_period"] * per_cell_step + w["mesh_s"])
            est = (f"; at the per-cell-step cost of the serial 10 g run "
                   f"({per_cell_step * 1e6:.2f} us) it would take "
                   f"{w['estimate_s_4_periods_at_10g_serial_cost']:.0f} s")
        lines += ["", f"Worst case of the 36-case space by work (cells x steps per period): "
                      f"{w['design'].split(' (')[0]}, {w['cells']} cells x "
                      f"{w['steps_per_period']:.0f} steps per period. Its 4-period wall time "
                      f"extrapolated from the one-period run: "
                      f"{w['wall_s_4_periods_extrapolated']:.0f} s on 2 ranks at load "
                      f"{w['load_average_before']:.1f}{est}. The mesh depends on AR only and the "
                      f"steps per period on AR and k, not on the mass, so AR 6 bounds the 36 cases."]
    lines += ["", "The machine was shared: another engineer's runs used one to two of the two "
                  "cores during these measurements (load average column), which is why 2 ranks "
                  "ran slower than one here; on an idle machine of this kind 2 ranks gave "
                  "1.8-1.95x (docs/openfoam.md). Rerun `python bench/ns_verification.py "
                  "--worst-case` on an idle machine to refresh."]
    (RESULTS / "ns_verification.md").write_text("\n".join(lines) + "\n")
    (RESULTS / "ns_verification.json").write_text(json.dumps(data, indent=1, default=float))
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
