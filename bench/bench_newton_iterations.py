"""Benchmark: Newton iterations of HoverSizing from its default initial guess across the design box
(mass 1 g-1 kg, AR 2-6, k 0.2-0.6), one design per solve (so each count is that design's own, not the
slowest node of a vectorised solve).  Target (issue 6): at most 6 iterations for every design.

One Problem is reused for all designs: the loop's guess_nonlinear restarts Re from eq. 1 with
<CL> = 1, refined by two fixed-point steps with one <CL> ensemble member, at every run, and solve_subsystems recomputes the lift before the first residual, so the
count does not depend on the design solved before (tests/explore/test_doe.py).

Usage: python bench/bench_newton_iterations.py [--masses 13] [--levels 9] [--out bench/results] [--quick]
Writes newton_iterations.json under OUT.
"""

import argparse
import itertools
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import machine_info, write_json  # noqa: E402
from _common import run_context  # noqa: E402
from marsflap.problems import build_problem, newton_iterations, set_inputs  # noqa: E402

HERE = Path(__file__).resolve().parent


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--masses", type=int, default=13, help="log-spaced masses 1 g-1 kg")
    p.add_argument("--levels", type=int, default=9, help="levels of AR and of k")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--quick", action="store_true", help="3 x 3 x 3 designs (tests)")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    if a.quick:
        a.masses, a.levels = 3, 3
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    designs = list(itertools.product(np.geomspace(1e-3, 1.0, a.masses), np.linspace(2, 6, a.levels),
                                     np.linspace(0.2, 0.6, a.levels)))
    prob = build_problem("sizing", 1)
    prob.setup()
    iters = np.zeros(len(designs), dtype=int)
    it = designs
    if not a.no_progress:
        from tqdm.auto import tqdm
        it = tqdm(designs, desc="Newton iterations", unit="design")
    t0 = time.perf_counter()
    for i, (m, ar, k) in enumerate(it):
        set_inputs(prob, {"mass": m, "aspect_ratio": ar, "reduced_frequency": k})
        prob.run_model()
        iters[i] = newton_iterations(prob)
    wall = time.perf_counter() - t0
    hist = {int(v): int(c) for v, c in zip(*np.unique(iters, return_counts=True))}
    worst = [dict(mass_kg=float(designs[i][0]), aspect_ratio=float(designs[i][1]), k=float(designs[i][2]),
                  iterations=int(iters[i])) for i in np.argsort(-iters)[:5]]
    res = {"designs": len(designs), "grid": f"{a.masses} masses x {a.levels} AR x {a.levels} k",
           "iterations_histogram": hist, "iterations_max": int(iters.max()), "iterations_mean": float(iters.mean()),
           "target_at_most_6": bool(iters.max() <= 6), "slowest_designs": worst,
           "wall_s": wall, "ms_per_design": 1e3 * wall / len(designs), "context": run_context(),
           "machine": machine_info()}
    write_json(out / "newton_iterations.json", res)
    print(f"{len(designs)} designs: iterations {hist}, max {iters.max()} (target <= 6: "
          f"{'met' if res['target_at_most_6'] else 'MISSED'}); {res['ms_per_design']:.1f} ms per design solve")
    return 0


if __name__ == "__main__":
    sys.exit(main())
