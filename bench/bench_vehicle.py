"""Benchmark: the whole vehicle at sizing speed (issue 20 item 1), in ONE run so that the ratios share
the machine's load.

1. ``HoverSizing(num_nodes=N)`` against ``HoverVehicle(num_nodes=N)`` at the current defaults (power
   model :data:`marsflap.physics.power.POWER_MODEL_DEFAULT`, the default surrogate), the same N random
   designs (bench_sizing's box), alternating, a solve after the first (best of ``--repeat``); target:
   the vehicle within 3x the sizing.  Beside it, the eq. 16-18 power (``flapping_power_eq18``) alone
   on the vehicle's designs, and the casadi graph it replaced (``mean_axis_power_function`` by
   ``map``) on a subset, per design.
2. Cost per design of the eq. 16-18 power from 10^3 to 10^6 designs (the vehicle's designs tiled),
   values alone (a ``run_model``), values + partials into fresh arrays (a first linearisation) and
   values + partials into preallocated arrays (``partials_out``: every later linearisation, which
   FlappingPower writes into OpenMDAO's Jacobian), each size in its own process so that its peak
   memory (VmHWM) is its own, the sizes interleaved over ``--rounds`` rounds, the median call per size
   (:func:`scaling`); targets: flat within 1.3x (values, and the preallocated linearisation a solver
   repeats), 10^6 designs under 8 GB.
3. A mission solve (MissionSizing) of ``--mission-n`` designs, set up and solved once.  The default
   actuator data refuse every mission (issue 20 item 2), so it runs at stated assumptions:
   tip Mach 0.05, 2000 W/kg, 100 N m/kg, eta 1, payload 0.3-3 g, 30-120 s.

The machine is shared (NS batches, test runs): the 1-min load average is recorded at the start and
the end, with ``--load-note`` saying what else ran; compare ratios within one run, not absolute times.

Usage: python bench/bench_vehicle.py [--n 10000] [--repeat 3] [--sizes 1000,10000,100000,1000000]
       [--mission-n 1000] [--load-note TEXT] [--out bench/results] [--quick]
Writes vehicle.json under OUT.
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import numpy as np  # noqa: E402

HERE = Path(__file__).resolve().parent
from marsflap.campaign.run_outputs import machine_info, write_json  # noqa: E402
from _common import run_context  # noqa: E402
from marsflap.explore.design_box import design_box  # noqa: E402

POWER_INPUTS = ("mass", "wing_mass_fraction", "f", "Phi", "R", "c_root", "rho", "U_ref", "S", "c",
                "CM_flap_harmonics", "CM_pitch_harmonics")


def _load():
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def solve_timed(model, mass, AR, k, repeat):
    """Set-up, first and best further run_model times of one marsflap Problem; returns (prob, record)."""
    from marsflap.problems import build_problem, set_inputs
    prob = build_problem(model, len(mass))
    t0 = time.perf_counter()
    prob.setup()
    set_inputs(prob, {"mass": mass, "aspect_ratio": AR, "reduced_frequency": k})
    prob.final_setup()
    t_setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    prob.run_model()
    t_first = time.perf_counter() - t0
    runs, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        prob.run_model()
        runs.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return prob, {"setup_s": t_setup, "first_run_model_s": t_first, "run_model_s": min(runs), "all_runs_s": runs,
                  "cpu_s": min(cpus), "us_per_design": 1e6 * min(runs) / len(mass)}


def power_inputs(prob):
    from marsflap.components.flapping_power import FlappingPower
    comp = next(s for s in prob.model.system_iter(recurse=True, typ=FlappingPower))
    return {k: np.real(prob.get_val(f"{comp.pathname}.{k}")).copy() for k in POWER_INPUTS}, comp.options["power_model"]


def time_power(inp, partials, repeat=3, cpu=False):
    """Best wall time (and, with ``cpu``, best process CPU time) of the eq. 16-18 power over ``repeat``."""
    runs = time_power_runs(inp, partials, repeat)
    best = min(w for w, _ in runs)
    return (best, min(c for _, c in runs)) if cpu else best


def time_power_runs(inp, partials, repeat, preallocated=False):
    """(wall, CPU) seconds of each of ``repeat`` calls of the eq. 16-18 power; ``preallocated``: the
    partials of an untimed first call are the arrays every timed call writes its partials into."""
    from marsflap.physics.power import flapping_power_eq18
    into = flapping_power_eq18(**inp, partials=True, shape_partials=False)[1] if preallocated else None
    runs = []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        flapping_power_eq18(**inp, partials=partials, shape_partials=False, partials_out=into)
        runs.append((time.perf_counter() - t0, time.process_time() - c0))
    return runs


def time_casadi_reference(inp, n_sub):
    """The replaced evaluation: the casadi graph with one symbolic Jacobian per design, by map."""
    from marsflap.physics import axis_power as ap
    from marsflap.physics import inertial_power as ip
    from marsflap.physics.power import wing_mass_partials
    sub = {k: v[:n_sub] for k, v in inp.items()}
    m_w = wing_mass_partials(sub["mass"], sub["wing_mass_fraction"])[0]["m_w"]
    nc = sub["CM_flap_harmonics"].shape[1]
    P = ip._stack(sub["f"], sub["Phi"], sub["R"], sub["c_root"], m_w, 0.01, 2.0, np.pi / 4)
    Mr = ap.moment_reference(sub["rho"], sub["U_ref"], sub["S"], sub["c"])
    fun = ap.mean_axis_power_function((nc - 1) // 2, ip.SAMPLES_PER_PERIOD, "paper")
    fun.map(2)(P[:, :2], Mr[None, :2], sub["CM_flap_harmonics"][:2].T, sub["CM_pitch_harmonics"][:2].T)  # build
    t0 = time.perf_counter()
    res = fun.map(n_sub)(P, Mr[None, :], sub["CM_flap_harmonics"].T, sub["CM_pitch_harmonics"].T)
    t = time.perf_counter() - t0
    v, _ = ap.mean_axis_power(f=sub["f"], Phi=sub["Phi"], R=sub["R"], c_root=sub["c_root"], m_w=m_w,
                              rho=sub["rho"], U_ref=sub["U_ref"], S=sub["S"], c=sub["c"],
                              cm_flap=sub["CM_flap_harmonics"], cm_pitch=sub["CM_pitch_harmonics"], partials=False)
    diff = max(float(np.max(np.abs(np.asarray(res[i]).ravel() / v[o] - 1.0))) for i, o in enumerate(ap.OUTPUTS))
    return t, diff


def scaling_child(path, n, mode):
    """One size of part 2 (run in a child process): prints a JSON line with the median and best of its
    timed calls.  A warm-up call on up to 8192 designs first (imports, the shape rows, the chunk workspaces at
    their full size), so that one-time costs do not land on the small sizes' few designs.  ``mode``: one of
    :data:`SCALING_MODES`."""
    from marsflap.physics.power import EQ18_CHUNK_DESIGNS
    with np.load(path) as z:
        base = {k: z[k] for k in z.files}
    reps = -(-n // len(base["mass"]))
    inp = {k: np.concatenate([v] * reps)[:n] for k, v in base.items()}
    warm = min(n, 2 * EQ18_CHUNK_DESIGNS)
    partials, preallocated = mode != "values", mode == "preallocated"
    time_power_runs({k: v[:warm] for k, v in inp.items()}, partials, 1, preallocated)
    runs = time_power_runs(inp, partials, 5 if n <= 100000 else 1, preallocated)
    wall, cpu = float(np.median([w for w, _ in runs])), float(np.median([c for _, c in runs]))
    print(json.dumps({"n": n, "mode": mode, "partials": partials, "preallocated": preallocated, "wall_s": wall,
                      "us_per_design": 1e6 * wall / n,
                      "cpu_s": cpu, "cpu_us_per_design": 1e6 * cpu / n,
                      "runs_us_per_design": [1e6 * w / n for w, _ in runs], "peak_rss_GB": _peak_rss_GB()}))


def _peak_rss_GB():
    """This process's peak resident set (VmHWM; ru_maxrss would carry the parent's over fork/exec)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 2 ** 20
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20


#: part 2's evaluations: values alone, values + partials into fresh arrays, into preallocated ones
SCALING_MODES = ("values", "partials", "preallocated")


def scaling(inp, sizes, rounds):
    """Part 2: every size in its own child process, the sizes interleaved over ``rounds`` rounds, so that a
    drift of the machine's speed during the run (seen: up to 1.7x between rounds) spreads over all sizes
    instead of aliasing into the cost per design.  Per size: the median over the rounds of each round's median
    call (``us_per_design``, the flatness target's statistic: a best-of would favour the small sizes, which time
    5 calls per round against the largest's 1) and the best call (``best_us_per_design``); every call's time is
    kept."""
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "inputs.npz"
        np.savez(path, **inp)
        for rnd in range(rounds):
            for mode in SCALING_MODES:
                for n in sizes:
                    r = subprocess.run([sys.executable, __file__, "--child", str(path), str(n), mode],
                                       capture_output=True, text=True)
                    if r.returncode != 0:
                        rows.setdefault((n, mode), []).append({"error": r.stderr.strip().splitlines()[-1:]})
                        continue
                    row = json.loads(r.stdout.strip().splitlines()[-1])
                    rows.setdefault((n, mode), []).append(row)
                    print(f"  round {rnd + 1}/{rounds}: power eq. 16-18, {n} designs, {mode}: "
                          f"{row['wall_s']:.3f} s, {row['us_per_design']:.1f} us/design "
                          f"(CPU {row['cpu_us_per_design']:.1f}), peak {row['peak_rss_GB']:.2f} GB", flush=True)
    out = []
    for mode in SCALING_MODES:
        for n in sizes:
            kind = {"mode": mode, "partials": mode != "values", "preallocated": mode == "preallocated"}
            done = [r for r in rows.get((n, mode), []) if "error" not in r]
            if not done:
                out.append({"n": n, **kind, "error": rows[(n, mode)][-1]["error"]})
                continue
            med = {k: float(np.median([r[k] for r in done])) for k in ("wall_s", "us_per_design", "cpu_s",
                                                                         "cpu_us_per_design")}
            out.append({"n": n, **kind, **med,
                        "best_us_per_design": min(min(r["runs_us_per_design"]) for r in done),
                        "rounds_us_per_design": [r["us_per_design"] for r in done],
                        "calls_us_per_design": [r["runs_us_per_design"] for r in done],
                        "peak_rss_GB": max(r["peak_rss_GB"] for r in done), "rounds_failed": len(rows[(n, mode)]) - len(done)})
    return out


def mission(n, seed=20261220):
    from marsflap.explore.mission import mission_problem, set_mission
    rng = np.random.default_rng(seed)
    prob = mission_problem(n)
    t0 = time.perf_counter()
    prob.setup()
    set_mission(prob, payload=10 ** rng.uniform(-3.5, -2.5, n), flight_time=rng.uniform(30.0, 120.0, n),
                aspect_ratio=rng.uniform(3.0, 5.0, n), reduced_frequency=0.2, eta=1.0, mach_max=0.05,
                specific_power=2000.0, torque_density=100.0)
    prob.final_setup()
    t_setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    try:
        prob.run_model()
        ok, msg = True, ""
    except Exception as e:                       # a refused mission is a result too
        ok, msg = False, str(e)[:300]
    t = time.perf_counter() - t0
    return {"designs": n, "setup_s": t_setup, "run_model_s": t, "us_per_design": 1e6 * t / n, "success": ok,
            "error": msg, "assumptions": "payload 0.3-3 g log-uniform, flight time 30-120 s, AR 3-5, k 0.2, "
                                         "eta 1, tip Mach 0.05, specific power 2000 W/kg, torque density 100 N m/kg"}


def main(argv=None):
    if argv is None and len(sys.argv) > 1 and sys.argv[1] == "--child":
        scaling_child(sys.argv[2], int(sys.argv[3]), sys.argv[4])
        return 0
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--n", type=int, default=10000, help="designs of the sizing / vehicle comparison")
    p.add_argument("--repeat", type=int, default=3, help="further solves of each (best taken)")
    p.add_argument("--sizes", default="1000,10000,100000,1000000", help="designs of the power scaling")
    p.add_argument("--rounds", type=int, default=3, help="rounds over the power-scaling sizes (median kept per size)")
    p.add_argument("--casadi-n", type=int, default=300, help="designs of the casadi reference timing")
    p.add_argument("--mission-n", type=int, default=1000, help="designs of the mission solve (0: skip)")
    p.add_argument("--load-note", default="", help="what else ran on the machine")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--quick", action="store_true", help="small sizes (tests)")
    a = p.parse_args(argv)
    if a.quick:
        a.n, a.repeat, a.sizes, a.casadi_n, a.mission_n, a.rounds = 200, 1, "200,400", 20, 4, 2
    sizes = [int(s) for s in a.sizes.split(",") if s]
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    from marsflap.physics.power import POWER_MODEL_DEFAULT
    load_start = _load()
    t_all = time.perf_counter()
    mass, AR, k = design_box(a.n)
    # alternate sizing and vehicle so that a change of the machine's load hits both
    _, siz = solve_timed("sizing", mass, AR, k, a.repeat)
    prob, veh = solve_timed("vehicle", mass, AR, k, a.repeat)
    _, siz2 = solve_timed("sizing", mass, AR, k, a.repeat)
    siz_best = min(siz["run_model_s"], siz2["run_model_s"])
    print(f"{a.n} designs: HoverSizing run_model {siz_best:.3f} s, HoverVehicle {veh['run_model_s']:.3f} s "
          f"(ratio {veh['run_model_s'] / siz_best:.2f}x)", flush=True)
    inp, power_model = power_inputs(prob)
    t_pow = time_power(inp, False)
    t_pow_d = time_power(inp, True)
    t_cas, diff_cas = time_casadi_reference(inp, min(a.casadi_n, a.n))
    print(f"eq. 16-18 power alone: {t_pow:.3f} s (values), {t_pow_d:.3f} s (with partials); casadi graph "
          f"{1e6 * t_cas / min(a.casadi_n, a.n):.0f} us/design vs {1e6 * t_pow_d / a.n:.1f}", flush=True)
    rows = scaling(inp, sizes, a.rounds)
    mis = mission(a.mission_n) if a.mission_n > 0 else None
    if mis:
        print(f"mission solve of {mis['designs']} designs: {mis['run_model_s']:.2f} s (success {mis['success']})")
    load_end = _load()

    def flat(mode, key="us_per_design"):
        us = [r[key] for r in rows if r["mode"] == mode and key in r]
        return max(us) / min(us) if us else float("nan")
    big = [r for r in rows if r["n"] == max(sizes) and "peak_rss_GB" in r]
    res = {
        "n_designs": a.n, "design_box": "mass 1 g-1 kg log-uniform, AR 2-6, k 0.2-0.6 uniform; mars-paper, M_max 0.1",
        "power_model": power_model, "power_model_default": POWER_MODEL_DEFAULT,
        "hover_sizing": {**siz, "run_model_s": siz_best, "second_series": siz2},
        "hover_vehicle": veh,
        "power_eq16_18": {"values_s": t_pow, "values_and_partials_s": t_pow_d,
                          "us_per_design_values": 1e6 * t_pow / a.n, "us_per_design_partials": 1e6 * t_pow_d / a.n,
                          "casadi_graph_us_per_design": 1e6 * t_cas / min(a.casadi_n, a.n),
                          "casadi_graph_designs_timed": min(a.casadi_n, a.n),
                          "max_rel_diff_numpy_vs_casadi": diff_cas},
        "power_scaling": rows, "power_scaling_rounds": a.rounds,
        "mission": mis,
        "ratios": {"vehicle_over_sizing": veh["run_model_s"] / siz_best,
                   "casadi_over_numpy_power_with_partials": (t_cas / min(a.casadi_n, a.n)) / (t_pow_d / a.n),
                   **{f"power_{stat}_per_design_max_over_min_{mode}": flat(mode, key) for mode in SCALING_MODES
                      for stat, key in (("cost", "us_per_design"), ("cpu", "cpu_us_per_design"),
                                        ("best_call", "best_us_per_design"))}},
        "targets": {"vehicle_within_3x_sizing": bool(veh["run_model_s"] / siz_best <= 3.0),
                    # a solver's repeated linearisation writes into the Jacobian it allocated once (preallocated);
                    # the fresh-array figure, a first linearisation's, is reported beside it
                    "power_cost_per_design_flat_within_1.3x": bool(max(flat("values"), flat("preallocated")) <= 1.3),
                    "power_cpu_per_design_flat_within_1.3x": bool(max(flat("values", "cpu_us_per_design"),
                                                                      flat("preallocated", "cpu_us_per_design")) <= 1.3),
                    f"power_{max(sizes)}_designs_under_8GB": bool(big and max(r["peak_rss_GB"] for r in big) < 8.0)},
        "load": {"load_average_1min_start": load_start, "load_average_1min_end": load_end, "note": a.load_note,
                 "wall_s_benchmark": time.perf_counter() - t_all},
        "context": run_context(),
        "machine": machine_info(),
    }
    write_json(out / "vehicle.json", res)
    print(f"ratios: {json.dumps(res['ratios'])}; targets {json.dumps(res['targets'])}; load {load_start:.2f} -> "
          f"{load_end:.2f}; wrote {out / 'vehicle.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
