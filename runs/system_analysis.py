"""A system analysis at scale (issue 20 item 5): scrambled-Sobol random designs over gross mass, AR, k,
tip Mach, elastic fraction and battery fraction, their flight time and payload from the mission mass
budget, the Pareto front of flight time against payload, and the comparison with Dunne et al. 2020
(53 -> 114 min, 28 -> 61 g) next to the idealised bracket of runs/mission_feasibility.py.

Logic: :mod:`marsflap.explore.system_analysis` (chunked vectorised budget runs, each chunk a task of
the campaign executors: ``--executor serial`` in this process or ``--executor dask`` on a LocalCluster
of ``--workers`` processes).

Writes system_analysis.png, pareto_front.csv, counts.csv, dunne_comparison.csv, summary.json and
summary.md to OUT (``--timing``: timing.json only).
"""

import argparse
import csv
import os
import time
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import write_csv, write_json  # noqa: E402
from _common import run_context  # noqa: E402
from marsflap.explore import system_analysis as sa  # noqa: E402
from marsflap.explore import system_analysis_report as sr  # noqa: E402
from marsflap.explore.system_analysis_plots import plot  # noqa: E402
from marsflap.surrogate.registry import model_label  # noqa: E402

NAME = "system_analysis"
HERE = Path(__file__).resolve().parent
#: the existing idealised bracket (gross <= 100 g, AR x k grid, tip Mach 0.1)
BRACKET_CSV = HERE / "results" / "mission_feasibility" / "comparison.csv"
SET_LABELS = {"sourced": "sourced defaults (200 W/kg, 31.6 %, 15 % structure, 1.9 g avionics)",
              "what-if": "what-if actuator (1000 W/kg, 63 %, 2 g avionics)",
              "ideal": "idealised (Pohly et al. 2021 limits: eps = 1, DoD = 1, no structure, avionics, actuators)"}


def _bracket():
    """{(wing, quantity): value} of the idealised rows of the existing comparison.csv (None if absent)."""
    if not BRACKET_CSV.exists():
        return None
    out = {}
    with open(BRACKET_CSV) as fh:
        for row in csv.DictReader(fh):
            if row["case"].startswith("ideal"):
                key = "flight_time_min" if row["quantity"].startswith("max flight time") else "payload_g"
                out[(row["wing"], key)] = float(row["marsflap"])
    return out


def _run(designs, name, args):
    kw = {"n_workers": args.workers} if args.executor == "dask" else {}
    r = sa.run_system_analysis(designs, name, executor=args.executor, chunk_size=args.chunk, **kw)
    print(f"{name}: {len(designs['mass'])} designs in {r['seconds']:.1f} s ({args.executor}): {r['counts']}",
          flush=True)
    return r


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=f"runs/results/{NAME}")
    ap.add_argument("--n", type=int, default=16384, help="designs per input set (what-if, ideal); sourced: n/4")
    ap.add_argument("--n-dunne", type=int, default=4096, help="designs per input set and wing of panel (b)")
    ap.add_argument("--executor", default="serial", choices=("serial", "dask"))
    ap.add_argument("--workers", type=int, default=2, help="Dask LocalCluster workers")
    ap.add_argument("--chunk", type=int, default=sa.CHUNK_SIZE, help="designs per task")
    ap.add_argument("--timing", type=int, default=0, help="only time serial vs Dask on this many designs")
    ap.add_argument("--quick", action="store_true", help="tiny sets (tests)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.timing:
        res = sa.serial_vs_dask(args.timing, args.chunk, args.workers)
        write_json(out / "timing.json", res)
        print(res)
        return None
    if args.quick:
        args.n, args.n_dunne, args.chunk = 64, 32, 32
    t0 = time.time()
    designs = sa.sample_designs(args.n, seed=0)
    sizes = {"sourced": max(args.n // 4, 1), "what-if": args.n, "ideal": args.n}
    main_runs = {name: _run({k: v[:sizes[name]] for k, v in designs.items()}, name, args) for name in sizes}
    dunne_runs = {}
    for wing, eta in (("rigid", 0.0), ("flexible", 1.0)):
        ranges = {**sa.SAMPLE_RANGES, "mach_max": (0.1, 0.1, "linear"), "eta": (eta, eta, "linear")}
        d = sa.sample_designs(args.n_dunne, ranges, seed=1)
        for name in ("what-if", "ideal"):
            dunne_runs[(name, wing)] = _run(d, name, args)

    write_csv(out / "pareto_front.csv", sr.front_table(main_runs, dunne_runs))
    write_csv(out / "counts.csv", sr.count_table(main_runs, dunne_runs))
    bracket = _bracket()
    cmp = sr.dunne_table(main_runs, dunne_runs, bracket)
    write_csv(out / "dunne_comparison.csv", cmp)

    label = model_label("default", "CL")
    title = (f"Flight time against payload of random Mars flapping-wing designs (scrambled Sobol), mass budget of "
             f"MissionBudget;\nsurrogate: {label}\nunsourced mass-budget inputs (structure 15 %, torque density "
             f"10 N m/kg, avionics power 0 W, the what-if actuator) are assumptions; payload = gross - battery - "
             f"wings - structure - actuators - avionics")
    plot(main_runs, dunne_runs, bracket, out / f"{NAME}.png", title, args.n_dunne)
    total = sum(len(r["status"]) for r in main_runs.values()) + sum(len(r["status"]) for r in dunne_runs.values())
    seconds = sum(r["seconds"] for r in main_runs.values()) + sum(r["seconds"] for r in dunne_runs.values())
    summary = {"ranges": sa.SAMPLE_RANGES, "input_sets": {k: sa.budget_inputs(k) for k in sa.INPUT_SETS},
               "sizes": sizes, "n_dunne": args.n_dunne, "executor": args.executor, "chunk_size": args.chunk,
               "counts": {k: r["counts"] for k, r in main_runs.items()},
               "counts_dunne": {f"{n}, {w}": r["counts"] for (n, w), r in dunne_runs.items()},
               "designs_total": total, "solve_seconds": seconds, "ms_per_design": 1e3 * seconds / total,
               "runtime_s": time.time() - t0, "context": run_context()}
    write_json(out / "summary.json", summary)
    (out / "summary.md").write_text(sr.summary_markdown(main_runs, dunne_runs, cmp, total, seconds,
                                                         args.executor, label))
    print(f"wrote {out} in {time.time() - t0:.0f} s")
    return summary


if __name__ == "__main__":
    main()
