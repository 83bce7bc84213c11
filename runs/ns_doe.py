"""A Navier-Stokes DOE: size the cases with HoverSizing, run their OpenFOAM verification cases
concurrently through Dask (marsflap.campaign.batch, executor 'dask'), and plot the lift-to-weight ratio
2<L>_NS/W against mass like Pohly et al. (2021), Fig. 6 (the +-10 % band drawn).

Cases: --cases table3 (the 36 designs of Table 3), masses (1, 10, 100, 1000 g at AR 4, k 0.2, the
default) or --reduced (10 g and 1 g at AR 4, k 0.2 on the 'tiny' mesh, 2 periods: a smoke test).

On one machine the script starts a Dask LocalCluster of --n-workers processes, each case on
--n-procs MPI ranks.  On a cluster, start a Dask scheduler and workers that share the case folder
(or use dask-jobqueue) and pass --scheduler tcp://HOST:8786 (docs/scale_out.md).

Writes results.csv, summary.json and lift_to_weight.png under OUT, the cases under OUT/cases.
"""

import argparse
import os
import sys
import time

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.batch import Case, max_concurrency, run_batch  # noqa: E402
from marsflap.campaign.designs import designs_from_cases  # noqa: E402
from marsflap.campaign.fig6_report import MASSES_KG, case_list as table3_designs  # noqa: E402
from marsflap.campaign.records import flat_results  # noqa: E402
from marsflap.campaign.run_outputs import machine_info, output_dir, write_csv, write_json  # noqa: E402
from marsflap.campaign.study_plots import plot_ns_doe  # noqa: E402
from marsflap.cfd.settings import LEVELS, RunSettings  # noqa: E402


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--cases", choices=("masses", "table3"), default="masses")
    p.add_argument("--level", choices=list(LEVELS), default="medium", help="mesh level (default medium)")
    p.add_argument("--periods", type=int, default=4, help="flapping periods per case (>= 2)")
    p.add_argument("--n-workers", type=int, default=2, help="concurrent cases of the LocalCluster")
    p.add_argument("--n-procs", type=int, default=1, help="MPI ranks per case")
    p.add_argument("--wall-time-limit", type=float, default=3600.0, help="seconds per case")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (cluster)")
    p.add_argument("--reduced", action="store_true", help="2 cases, tiny mesh, 2 periods (smoke test)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    if a.reduced:
        a.level, a.periods = "tiny", 2
    if a.periods < 2:
        p.error(f"--periods = {a.periods} must be at least 2 (means are over periods 2..n)")
    if a.n_workers < 1 or a.n_procs < 1:
        p.error("--n-workers and --n-procs must be at least 1")
    return a


def case_list(a):
    """The cases: two (--reduced), Table 3's 36, or its four masses at AR 4, k 0.2."""
    designs = table3_designs() if a.cases == "table3" and not a.reduced else [
        (m, 4.0, 0.2) for m in ((1e-2, 1e-3) if a.reduced else MASSES_KG)]
    return [{"mass": m, "aspect_ratio": ar, "reduced_frequency": k} for m, ar, k in designs]


def main(argv=None):
    a = parse_args(argv)
    out = output_dir("ns_doe", a.out)
    cases = case_list(a)
    designs = designs_from_cases(cases)
    settings = RunSettings(level=a.level, n_periods=a.periods)
    t0 = time.perf_counter()
    batch = [Case(f"case{i:02d}_m{c['mass'] * 1e3:g}g_AR{c['aspect_ratio']:g}_k{c['reduced_frequency']:g}", d,
                  dict(c)) for i, (c, d) in enumerate(zip(cases, designs))]
    by_id, _ = run_batch(batch, settings, out / "cases", out / "records", executor="dask", n_procs=a.n_procs,
                         wall_time_limit=a.wall_time_limit, progress=not a.no_progress,
                         scheduler=a.scheduler, n_workers=a.n_workers)
    wall = time.perf_counter() - t0
    recs = [by_id[b.case_id] for b in batch]
    rows = []
    for c, d, r in zip(cases, designs, recs):
        res = flat_results(r)
        rows.append({"mass_g": c["mass"] * 1e3, "aspect_ratio": c["aspect_ratio"], "k": c["reduced_frequency"],
                     "Re": d.Re, "ok": r["status"] == "done", "CL_NS": res.get("CL_mean", np.nan),
                     "lift_to_weight_NS": res.get("lift_to_weight", np.nan), "cells": res.get("cells", np.nan),
                     "case_wall_s": (r["cost"].get("ended") or 0.0) - (r["cost"].get("started") or 0.0),
                     "case_dir": r["case_dir"], "error": r["error"] or ""})
    write_csv(out / "results.csv", {k: [row[k] for row in rows] for k in rows[0]})
    busy = sum(row["case_wall_s"] for row in rows)
    n_ok = sum(row["ok"] for row in rows)
    write_json(out / "summary.json", {
        "cases": len(cases), "succeeded": n_ok, "level": a.level, "periods": a.periods,
        "n_workers": a.n_workers, "n_procs": a.n_procs, "scheduler": a.scheduler, "batch_wall_s": wall,
        "sum_of_case_wall_s": busy, "mean_concurrency": busy / wall if wall > 0 else 0.0,
        "max_concurrency": max_concurrency([(r["cost"].get("started"), r["cost"].get("ended")) for r in recs]),
        "machine": machine_info()})
    plot_ns_doe(rows, out / "lift_to_weight.png")
    print(f"{n_ok}/{len(cases)} NS cases done in {wall:.1f} s "
          f"(sum of case times {busy:.1f} s: {busy / wall:.2f} cases at a time); results under {out}")
    return 0 if n_ok == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
