"""Benchmark: the 36-case design space (Pohly et al. 2021, Table 3) through DOEDriver on the full
vehicle model (HoverVehicle, no NS), against a plain loop of run_model on the same one-design
problem and one vectorised solve.  The driver's per-case overhead is (DOE - loop) / 36: the case
generator, setting the design variables, and recording every case with SqliteRecorder.

Also the total-derivative cost: one compute_totals of the flight time w.r.t. (AR, k) through the
Newton-solved sizing vs central finite differences of the same model (time and agreement).

Usage: python bench/bench_doe.py [--repeat 3] [--out bench/results] [--quick]
Writes doe.json under OUT.
"""

import argparse
import itertools
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.explore.doe import read_doe, run_doe, solve_vectorised, vehicle_problem  # noqa: E402
from marsflap.explore.optimise import build_design_problem, finite_difference_check  # noqa: E402
from marsflap.campaign.run_outputs import machine_info, write_json  # noqa: E402
from _common import run_context  # noqa: E402

HERE = Path(__file__).resolve().parent
CASES = [{"mass": m, "aspect_ratio": ar, "reduced_frequency": k}
         for m, ar, k in itertools.product((1e-3, 1e-2, 1e-1, 1.0), (2.0, 4.0, 6.0), (0.2, 0.4, 0.6))]


def plain_loop(cases):
    prob = vehicle_problem(1)
    prob.setup()
    t0 = time.perf_counter()
    for c in cases:
        prob.set_val("mass", c["mass"], units="kg")
        prob.set_val("aspect_ratio", c["aspect_ratio"])
        prob.set_val("reduced_frequency", c["reduced_frequency"])
        prob.run_model()
    return time.perf_counter() - t0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=3, help="repetitions (median reported)")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--quick", action="store_true", help="one repetition, 6 cases (tests)")
    a = p.parse_args(argv)
    cases = CASES[:6] if a.quick else CASES
    if a.quick:
        a.repeat = 1
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    doe, loop, vec = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(a.repeat):
            rec, wall, _ = run_doe(cases, Path(tmp) / f"doe{r}.sqlite", progress=False, name=f"bench{r}")
            doe.append(wall)
            assert read_doe(rec)["success"].all()
            loop.append(plain_loop(cases))
            vec.append(solve_vectorised(cases)[1])
    n = len(cases)
    t_doe, t_loop, t_vec = (statistics.median(x) for x in (doe, loop, vec))
    totals = []
    for mass in (0.01, 1.0):
        prob = build_design_problem(mass, "flight_time", payload=0.3 * mass).problem
        prob.set_val("aspect_ratio", 4.0)
        prob.set_val("reduced_frequency", 0.3)
        chk = finite_difference_check(prob)
        chk.update(mass_kg=mass, aspect_ratio=4.0, reduced_frequency=0.3, battery_fraction=0.35)
        totals.append(chk)
    res = {"cases": n, "repeat": a.repeat, "model": "HoverVehicle(num_nodes=1), mars-paper, no NS",
           "doe_wall_s": t_doe, "doe_ms_per_case": 1e3 * t_doe / n,
           "plain_loop_wall_s": t_loop, "plain_loop_ms_per_case": 1e3 * t_loop / n,
           "driver_overhead_ms_per_case": 1e3 * (t_doe - t_loop) / n,
           "vectorised_wall_s (setup + run)": t_vec, "all_runs": {"doe": doe, "loop": loop, "vectorised": vec},
           "total_derivatives": totals, "context": run_context(), "machine": machine_info()}
    write_json(out / "doe.json", res)
    print(f"{n}-case DOE: {t_doe:.2f} s ({res['doe_ms_per_case']:.1f} ms/case); plain run_model loop {t_loop:.2f} s; "
          f"driver + recorder overhead {res['driver_overhead_ms_per_case']:.1f} ms/case; vectorised {t_vec:.2f} s")
    for c in totals:
        print(f"compute_totals d t_f/d(AR, k) at m = {c['mass_kg']:g} kg: {1e3 * c['analytic_s']:.1f} ms analytic vs "
              f"{1e3 * c['central_fd_s']:.1f} ms central FD ({c['fd_over_analytic_time']:.1f}x), "
              f"difference {c['max_relative_difference']:.1e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
