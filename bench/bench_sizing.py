"""Benchmark: sizing N designs (default 10 000) over the design box three ways, side by side.

1. a per-design loop of ``scipy.optimize.brentq`` on the lift-weight residual 2<L>/W - 1 = 0
   (eq. 1, 10-12) with the numpy surrogate evaluated one design at a time;
2. a bare numpy Newton over all designs at once on the same residual with the same analytic
   derivatives (d<CL>/dRe from the network's Jacobian), from the same initial guess as HoverSizing
   (eq. 1 solved for Re with <CL> = 1, ``marsflap.physics.wing.explicit_reynolds``, refined by two
   fixed-point steps with the first ensemble member, ``refine_reynolds_guess``);
3. OpenMDAO: HoverSizing(num_nodes=N) solved by its NewtonSolver (solve_subsystems, the assembled
   Jacobian factorised per design block, ``BlockDiagonalDirectSolver``).  Timed twice: the first run_model after set-up (which also
   builds the assembled Jacobian's sparse structure, once) and further solves of one problem from
   the default guess (the cost of every further solve of a DOE or an optimiser), interleaved with
   the bare Newton; the ratios use the further solves, the first is recorded beside them; one more solve is profiled (cProfile) for where the time goes.

All three solve to |2<L>/W - 1| <= 1e-10 and must agree on Re.  The bare Newton also gives the
distribution of Newton iterations per design from the default guess.  Targets (issue 6): the
vectorised solve >= 30x faster than the loop, and the OpenMDAO solve within 2x of the bare Newton.

Usage: python bench/bench_sizing.py [--n 10000] [--out bench/results] [--quick]
Writes sizing.json under OUT.
"""

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")
# one BLAS thread: a per-core comparison (the loop is single-threaded) that other jobs on a shared
# machine disturb less; CPU (process) times are recorded beside the wall times
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

from marsflap.campaign.run_outputs import machine_info, write_json  # noqa: E402
from _common import run_context  # noqa: E402
from marsflap.explore.design_box import design_box  # noqa: E402
from marsflap.physics import atmosphere as atm  # noqa: E402
from marsflap.physics.wing import (explicit_reynolds, refine_reynolds_guess, tip_speed,  # noqa: E402
                                   wing_geometry, wing_lift)
from marsflap.surrogate.registry import load_ensemble  # noqa: E402

TOL = 1e-10          # on 2<L>/W - 1, as HoverSizing's Newton (atol)
HERE = Path(__file__).resolve().parent


def mars():
    o, _ = atm.atmosphere("mars-paper", 0.0)
    rho, mu, a, g = (float(np.real(o[k])) for k in ("rho", "mu", "a", "g"))
    _, u_ref = tip_speed(0.1, a)                   # eq. 8-9, M_max = 0.1
    return rho, mu, u_ref, g


def residual(Re, mass, AR, k, cl, consts):
    """2<L>/(m g) - 1 (eq. 1) with the wing of eq. 10-11 and <CL> from the surrogate."""
    rho, mu, u_ref, g = consts
    geo = wing_geometry(Re, mu, rho, u_ref, AR)
    return 2.0 * wing_lift(rho, u_ref, geo["S"], cl) / (mass * g) - 1.0


def brentq_loop(mass, AR, k, ens, consts):
    from scipy.optimize import brentq
    rho, mu, u_ref, g = consts
    out = np.empty(len(mass))
    evals = 0
    for i in range(len(mass)):
        m, ar, kk = mass[i], AR[i], k[i]

        def f(Re):
            nonlocal evals
            evals += 1
            cl = ens.predict(np.array([[ar, kk, Re]]))[0][0]
            return residual(Re, m, ar, kk, cl, consts)
        re0 = explicit_reynolds(m, g, rho, mu, u_ref, ar, 1.0)
        lo, hi = re0 / 3.0, re0 * 3.0
        while f(lo) > 0:
            lo /= 2.0
        while f(hi) < 0:
            hi *= 2.0
        # brentq's xtol/rtol on Re; |r| <= 1e-10 follows (r ~ 2 dRe/Re)
        out[i] = brentq(f, lo, hi, xtol=1e-12, rtol=1e-13, maxiter=100)
    return out, evals


def numpy_newton(mass, AR, k, ens, consts, maxiter=30):
    """Vectorised Newton on Re with the analytic derivative; returns Re and iterations per design."""
    rho, mu, u_ref, g = consts
    member = ens.members[0]
    Re = refine_reynolds_guess(explicit_reynolds(mass, g, rho, mu, u_ref, AR, 1.0),
                               lambda R: member.predict(np.column_stack([AR, k, R])), 1.0, steps=2)
    iters = np.zeros(len(mass), dtype=int)
    active = np.ones(len(mass), dtype=bool)
    scale = rho * u_ref ** 2 * AR / (mass * g) * (mu / (rho * u_ref)) ** 2     # 2L/W = scale Re^2 CL
    for it in range(maxiter + 1):
        cl, _, dcl, _ = ens.predict(np.column_stack([AR, k, Re]), jacobian=True)
        r = scale * Re ** 2 * cl - 1.0
        conv = np.abs(r) <= TOL
        active &= ~conv
        if not active.any():
            break
        iters[active] += 1
        dr = scale * (2.0 * Re * cl + Re ** 2 * dcl[:, 2])
        step = np.where(active, r / dr, 0.0)
        Re = np.maximum(Re - step, 1e-3)          # as the Newton's bounds keep Re positive
    return Re, iters


def openmdao_solve(mass, AR, k):
    import openmdao.api as om

    from marsflap.problems import build_problem, newton_iterations, set_inputs
    prob = build_problem("sizing", len(mass))
    t0 = time.perf_counter()
    prob.setup()
    set_inputs(prob, {"mass": mass, "aspect_ratio": AR, "reduced_frequency": k})
    prob.final_setup()
    t_setup = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.process_time()
    prob.run_model()        # the first run also assembles the sparse Jacobian's structure (one-time)
    t_first, c_first = time.perf_counter() - t0, time.process_time() - c0
    # a second solve of the same designs from the default guess (guess_nonlinear resets Re): the
    # cost every further solve of a DOE or an optimiser pays
    t0, c0 = time.perf_counter(), time.process_time()
    prob.run_model()
    t_run, c_run = time.perf_counter() - t0, time.process_time() - c0
    return (np.real(prob.get_val("Re")).copy(), t_setup, t_run, newton_iterations(prob), c_run,
            t_first, c_first)


#: where a profiled HoverSizing solve spends its time: (share, what, predicate on a profile entry's
#: (file, line, function)); the rest is OpenMDAO's per-component bookkeeping and the other components
PROFILE_SHARES = (
    ("ensemble", "the <CL> networks' arithmetic (marsflap/surrogate/network.py)",
     lambda f, fn: f.endswith(os.path.join("surrogate", "network.py"))),
    ("linear_algebra", "factorising and solving the loop's Jacobian (marsflap/block_lu.py, numpy.linalg, "
     "scipy's SuperLU)",
     lambda f, fn: f.endswith("block_lu.py") or os.path.join("numpy", "linalg") in f
     or "superlu" in fn.lower() or "gstrf" in fn),
)


def build_sizing_problem(mass, AR, k):
    """HoverSizing(num_nodes=len(mass)) set up with the designs, not yet run."""
    from marsflap.problems import build_problem, set_inputs
    prob = build_problem("sizing", len(mass))
    prob.setup()
    set_inputs(prob, {"mass": mass, "aspect_ratio": AR, "reduced_frequency": k})
    return prob


def profile_openmdao(mass, AR, k):
    """Shares of the profiled time (cProfile's own time per function, summed by :data:`PROFILE_SHARES`)
    of one further HoverSizing solve; cProfile's per-call overhead inflates the Python-side shares."""
    import cProfile
    import pstats

    prob = build_sizing_problem(mass, AR, k)
    prob.run_model()
    prof = cProfile.Profile()
    prof.enable()
    prob.run_model()
    prof.disable()
    stats = pstats.Stats(prof).stats
    total = sum(tt for _, _, tt, _, _ in stats.values())
    shares = {name: 0.0 for name, _, _ in PROFILE_SHARES}
    for (file, _, func), (_, _, tt, _, _) in stats.items():
        for name, _, matches in PROFILE_SHARES:
            if matches(file, func):
                shares[name] += tt
                break
    shares = {name: v / total for name, v in shares.items()}
    shares["rest"] = 1.0 - sum(shares.values())
    return {"profiled_s": total, "shares": shares, "what": {name: what for name, what, _ in PROFILE_SHARES}}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=10000, help="number of designs")
    p.add_argument("--loop-n", type=int, default=None, help="designs in the brentq loop (default all)")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--repeat", type=int, default=9, help="repetitions of the vectorised solves (best taken)")
    p.add_argument("--quick", action="store_true", help="200 designs (tests)")
    a = p.parse_args(argv)
    if a.quick:
        a.n = 200
    if a.n < 1:
        p.error("--n must be positive")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    mass, AR, k = design_box(a.n)
    ens = load_ensemble("default", "CL")
    consts = mars()
    ens.predict(np.array([[4.0, 0.4, 1000.0]]), jacobian=True)          # warm-up
    nl = a.loop_n or a.n
    t0, c0 = time.perf_counter(), time.process_time()
    re_loop, evals = brentq_loop(mass[:nl], AR[:nl], k[:nl], ens, consts)
    t_loop, c_loop = time.perf_counter() - t0, time.process_time() - c0
    t_loop_all = t_loop * a.n / nl
    # the vectorised solves are short: best of --repeat (the machine is shared; the minimum is the
    # least disturbed), all repetitions recorded
    t_nps, t_oms, c_nps, c_oms, t_firsts, c_firsts, t_news = [], [], [], [], [], [], []
    # the ratio compares like with like: further solves of ONE problem, interleaved with the bare Newton
    # in the same process (a new problem's arrays are fresh memory, which the allocator faults in: its
    # second solve is recorded beside, as new_problem_runs_s)
    steady = build_sizing_problem(mass, AR, k)
    steady.run_model()
    for _ in range(a.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        re_np, iters = numpy_newton(mass, AR, k, ens, consts)
        t_nps.append(time.perf_counter() - t0)
        c_nps.append(time.process_time() - c0)
        t0, c0 = time.perf_counter(), time.process_time()
        steady.run_model()
        t_oms.append(time.perf_counter() - t0)
        c_oms.append(time.process_time() - c0)
        re_om, t_setup, t_new_i, om_iters, _, t_first_i, c_first_i = openmdao_solve(mass, AR, k)
        t_news.append(t_new_i)
        t_firsts.append(t_first_i)
        c_firsts.append(c_first_i)
    profile = profile_openmdao(mass, AR, k)
    t_np, t_om = min(t_nps), min(t_oms)
    c_np, c_om = min(c_nps), min(c_oms)
    t_first, c_first = min(t_firsts), min(c_firsts)
    diff_loop = float(np.max(np.abs(re_loop / re_np[:nl] - 1.0)))
    diff_om = float(np.max(np.abs(re_om / re_np - 1.0)))
    hist = {int(i): int(c) for i, c in zip(*np.unique(iters, return_counts=True))}
    context = run_context()
    res = {
        "n_designs": a.n, "design_box": "mass 1 g-1 kg log-uniform, AR 2-6, k 0.2-0.6 uniform; mars-paper, M_max 0.1",
        "surrogate": f"default <CL> ensemble ({context['surrogate_label']}), {len(ens.members)} members",
        "tolerance": "|2<L>/W - 1| <= 1e-10",
        "brentq_loop": {"designs_timed": nl, "wall_s": t_loop, "wall_s_for_all": t_loop_all,
                        "ms_per_design": 1e3 * t_loop / nl, "residual_evaluations": evals},
        "numpy_newton": {"wall_s": t_np, "all_runs_s": t_nps, "ms_per_design": 1e3 * t_np / a.n, "iterations_max": int(iters.max()),
                         "iterations_histogram": hist},
        "openmdao": {"setup_s": t_setup, "first_run_model_s": t_first, "first_run_model_cpu_s": c_first,
                     "first_runs_s": t_firsts, "run_model_s": t_om, "all_runs_s": t_oms, "ms_per_design": 1e3 * t_om / a.n,
                     "new_problem_runs_s": t_news,
                     "newton_iterations": int(om_iters), "profile": profile},
        "ratios": {"loop_over_numpy_newton": t_loop_all / t_np, "loop_over_openmdao": t_loop_all / t_om,
                   "openmdao_over_numpy_newton": t_om / t_np,
                   # each further solve over the bare Newton run just before it (the pair shares the load)
                   "openmdao_over_numpy_newton_paired": [o / b for o, b in zip(t_oms, t_nps)],
                   "openmdao_over_numpy_newton_paired_median": float(np.median([o / b for o, b in zip(t_oms, t_nps)])),
                   "loop_over_openmdao_first_run": t_loop_all / t_first,
                   "openmdao_first_run_over_numpy_newton": t_first / t_np},
        "cpu_s": {"brentq_loop_for_all": c_loop * a.n / nl, "numpy_newton": c_np, "openmdao": c_om},
        "cpu_ratios": {"loop_over_numpy_newton": c_loop * a.n / nl / c_np, "loop_over_openmdao": c_loop * a.n / nl / c_om,
                       "openmdao_over_numpy_newton": c_om / c_np,
                       "openmdao_over_numpy_newton_paired_median": float(np.median([o / b for o, b in zip(c_oms, c_nps)]))},
        "targets": {"vectorised_at_least_30x_faster_than_loop": bool(t_loop_all / t_om >= 30.0),
                    "openmdao_within_2x_of_numpy_newton": bool(t_om / t_np <= 2.0),
                    # issue 12's targets: on the best times and on the median of the paired runs
                    "vectorised_at_least_40x_faster_than_loop": bool(t_loop_all / t_om >= 40.0),
                    "openmdao_within_1.2x_of_numpy_newton": bool(t_om / t_np <= 1.2),
                    "openmdao_within_1.2x_of_numpy_newton_paired_median":
                        bool(np.median([o / b for o, b in zip(t_oms, t_nps)]) <= 1.2),
                    "newton_iterations_at_most_6": bool(iters.max() <= 6)},
        "agreement": {"max_rel_diff_Re_loop_vs_newton": diff_loop, "max_rel_diff_Re_openmdao_vs_newton": diff_om},
        "context": context,
        "machine": machine_info(),
    }
    write_json(out / "sizing.json", res)
    print(f"{a.n} designs: brentq loop {t_loop_all:.2f} s ({res['brentq_loop']['ms_per_design']:.3f} ms/design"
          f"{'' if nl == a.n else f', {nl} timed'}), numpy Newton {t_np:.3f} s, OpenMDAO run_model {t_om:.3f} s "
          f"(setup {t_setup:.2f} s, first run {t_first:.3f} s)")
    print(f"ratios: loop/numpy {t_loop_all / t_np:.1f}x, loop/OpenMDAO {t_loop_all / t_om:.1f}x, "
          f"OpenMDAO/numpy {t_om / t_np:.2f}x (paired runs: median "
          f"{res['ratios']['openmdao_over_numpy_newton_paired_median']:.2f}x, "
          f"{min(res['ratios']['openmdao_over_numpy_newton_paired']):.2f}-"
          f"{max(res['ratios']['openmdao_over_numpy_newton_paired']):.2f}x); Newton iterations per design {hist} "
          f"(OpenMDAO: {om_iters})")
    cr = res["cpu_ratios"]
    print(f"CPU-time ratios: loop/numpy {cr['loop_over_numpy_newton']:.1f}x, loop/OpenMDAO {cr['loop_over_openmdao']:.1f}x, "
          f"OpenMDAO/numpy {cr['openmdao_over_numpy_newton']:.2f}x")
    print("OpenMDAO solve, profiled: " + ", ".join(f"{k} {100 * v:.0f} %" for k, v in profile["shares"].items()))
    print(f"agreement on Re: loop {diff_loop:.1e}, OpenMDAO {diff_om:.1e}; wrote {out / 'sizing.json'}")
    return 0 if max(diff_loop, diff_om) < 1e-8 else 1


if __name__ == "__main__":
    sys.exit(main())
