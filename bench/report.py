"""Write bench/results/README.md from the JSON results of the benchmarks (run them first)."""

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent / "results"


def context_lines(*results):
    """When, at which commit and with which surrogate each benchmark ran (older results lack it)."""
    names = ("sizing", "Newton iterations", "DOE")
    rows = [f"- {name}: {c['date_utc']} UTC, commit {c.get('git_commit', '?')}, surrogate "
            f"'{c['surrogate']}' ({c['surrogate_label']}), default power model "
            f"{c.get('power_model_default', 'not recorded (before it was)')}"
            for name, c in ((nm, r.get("context")) for nm, r in zip(names, results)) if c]
    return ["Runs:", "", *rows, ""] if rows else []


def vehicle_lines(v):
    """The section of bench_vehicle.py: HoverVehicle against HoverSizing, the eq. 16-18 power's scaling."""
    r, t, ld, c, m = v["ratios"], v["targets"], v["load"], v["context"], v["machine"]
    s, h, pw = v["hover_sizing"], v["hover_vehicle"], v["power_eq16_18"]

    def met(ok):
        return "met" if ok else "missed"
    lines = [
        f"## The whole vehicle at sizing speed ({v['n_designs']} designs, power model '{v['power_model']}')",
        "",
        f"`python bench/bench_vehicle.py`, one run: {c['date_utc']} UTC, commit {c.get('git_commit', '?')}, "
        f"surrogate '{c['surrogate']}' ({c['surrogate_label']}); the power model is the current default of "
        f"HoverVehicle, '{v['power_model_default']}' (eq. 16-18 on the summed axis power).  Machine: "
        f"{m.get('cpu_model', m.get('processor'))}, {m.get('affinity_cores', m['cpu_count'])} cores, "
        + ("idle" if max(ld['load_average_1min_start'], ld['load_average_1min_end']) < 1.5 else "NOT idle")
        + f": 1-min load average {ld['load_average_1min_start']:.2f} at the start, "
        f"{ld['load_average_1min_end']:.2f} at the end ({ld['note']}).  The ratios compare runs interleaved in "
        f"the same process; absolute times vary by up to ~20 % between runs even on the idle machine.",
        "",
        "| | run_model (best of the solves after the first) | per design | first run_model | set-up |",
        "|---|---|---|---|---|",
        f"| HoverSizing | {s['run_model_s']:.3f} s | {s['us_per_design']:.1f} us | {s['first_run_model_s']:.3f} s | "
        f"{s['setup_s']:.2f} s |",
        f"| HoverVehicle | {h['run_model_s']:.3f} s | {h['us_per_design']:.1f} us | {h['first_run_model_s']:.3f} s | "
        f"{h['setup_s']:.2f} s |",
        "",
        f"HoverVehicle / HoverSizing = {r['vehicle_over_sizing']:.2f}x (target <= 3x: "
        f"{met(t['vehicle_within_3x_sizing'])}).  The eq. 16-18 power alone (`flapping_power_eq18`, numpy, "
        f"1000 samples per period): {pw['values_s']:.3f} s for the values, {pw['values_and_partials_s']:.3f} s "
        f"with the partials ({pw['us_per_design_partials']:.1f} us per design); the casadi graph it replaced, "
        f"{pw['casadi_graph_us_per_design']:.0f} us per design ({pw['casadi_graph_designs_timed']} designs timed): "
        f"{r['casadi_over_numpy_power_with_partials']:.0f}x; the two agree to {pw['max_rel_diff_numpy_vs_casadi']:.1e}.",
        "",
        "Cost per design of the eq. 16-18 power, each size in its own process (peak = its maximum resident set), "
        f"the sizes interleaved over {v.get('power_scaling_rounds', 1)} round(s), per size the median over the rounds "
        "of each round's median call (every call's cost per design is in vehicle.json: the machine's speed drifts "
        "during a run, up to 1.7x between rounds on 2026-12-21, and interleaving spreads that drift over all sizes):",
        "",
        "| designs | values | per design | peak | + partials, fresh arrays | per design | peak "
        "| + partials, preallocated | per design | peak |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    modes = ("values", "partials", "preallocated")

    def mode_of(row):                               # rows before 2026-12-21 carry partials only
        return row.get("mode", "partials" if row["partials"] else "values")
    by = {(row["n"], mode_of(row)): row for row in v["power_scaling"]}
    for n in sorted({row["n"] for row in v["power_scaling"]}):
        cells = []
        for mode in modes:
            row = by.get((n, mode), {})
            cells += ([f"{row['wall_s']:.3f} s", f"{row['us_per_design']:.1f} us", f"{row['peak_rss_GB']:.2f} GB"]
                      if "wall_s" in row else [f"failed: {row['error']}" if "error" in row else "not run", "", ""])
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    big = [k for k in t if k.endswith("under_8GB")]

    def ratio(stat, mode):
        return r.get(f"power_{stat}_per_design_max_over_min_{mode}", float("nan"))
    lines += [
        "",
        "Cost per design, largest over smallest: " + ", ".join(
            f"{ratio('cost', m):.2f}x ({label})" for m, label in
            (("values", "values"), ("partials", "with partials into fresh arrays, a first linearisation"),
             ("preallocated", "with partials into preallocated arrays, every later linearisation: FlappingPower "
                              "writes them into OpenMDAO's Jacobian"))) + "; best calls: "
        + ", ".join(f"{ratio('best_call', m):.2f}x" for m in modes)
        + f".  Target flat within 1.3x (values and the repeated linearisation): "
        f"{met(t['power_cost_per_design_flat_within_1.3x'])}; "
        + ", ".join(f"{k.replace('_', ' ')}: {met(t[k])}" for k in big) + ".  Fresh arrays pay the first touch "
        "of their pages, about 1.3 s per GB on this VM (about 7 kB of partials per design).",
        "",
    ]
    mis = v.get("mission")
    if mis:
        lines += [f"Mission solve (MissionSizing) of {mis['designs']} designs at {mis['assumptions']}: "
                  f"{mis['run_model_s']:.2f} s ({mis['us_per_design'] / 1e3:.2f} ms per design, set-up "
                  f"{mis['setup_s']:.2f} s), {'solved' if mis['success'] else 'failed: ' + mis['error']}.", ""]
    return lines


def main():
    s = json.loads((HERE / "sizing.json").read_text())
    n = json.loads((HERE / "newton_iterations.json").read_text())
    d = json.loads((HERE / "doe.json").read_text())
    m = s["machine"]
    r = s["ratios"]
    t = s["targets"]
    lines = [
        "# Benchmark results",
        "",
        "Written by `python bench/report.py` from the JSON files beside it; rerun the benchmarks with",
        "`python bench/bench_sizing.py`, `python bench/bench_newton_iterations.py`, `python bench/bench_doe.py`,",
        "`python bench/bench_vehicle.py` (the whole vehicle at the default power model).",
        "",
        f"Machine: {m.get('cpu_model', m.get('processor'))}, {m.get('affinity_cores', m['cpu_count'])} cores "
        f"(shared with other jobs: 1-min load average {m.get('load_average_1min', float('nan')):.2f} at the start), "
        f"{m.get('mem_total_kB', 0) / 2**20:.0f} GiB, {m['platform']}, Python {m['python']}, numpy {m['numpy']}, "
        f"scipy {m['scipy']}, OpenMDAO {m['openmdao']}.",
        "",
        *context_lines(s, n, d),
        f"## Sizing {s['n_designs']} designs ({s['design_box']})",
        "",
        f"Same equations (eq. 1, 8-12), same surrogate ({s['surrogate']}), same tolerance ({s['tolerance']}).",
        "",
        "| method | wall time | per design | ratio |",
        "|---|---|---|---|",
        f"| per-design `scipy.optimize.brentq` loop | {s['brentq_loop']['wall_s_for_all']:.2f} s | "
        f"{s['brentq_loop']['ms_per_design']:.3f} ms | 1 |",
        f"| bare numpy Newton, all designs at once | {s['numpy_newton']['wall_s']:.3f} s | "
        f"{s['numpy_newton']['ms_per_design'] * 1e3:.1f} us | loop / numpy = {r['loop_over_numpy_newton']:.1f}x |",
        f"| OpenMDAO HoverSizing(num_nodes={s['n_designs']}) `run_model`, further solves of one problem (interleaved "
        f"with the bare Newton; a new problem's second solve: best "
        f"{min(s['openmdao'].get('new_problem_runs_s') or [float('nan')]):.3f} s) | "
        f"{s['openmdao']['run_model_s']:.3f} s | {s['openmdao']['ms_per_design'] * 1e3:.1f} us | "
        f"loop / OpenMDAO = {r['loop_over_openmdao']:.1f}x; OpenMDAO / numpy = {r['openmdao_over_numpy_newton']:.2f}x |",
        f"| the first `run_model` after set-up (also builds the sparse Jacobian structure; set-up itself "
        f"{s['openmdao']['setup_s']:.2f} s) | {s['openmdao']['first_run_model_s']:.3f} s | | "
        f"loop / OpenMDAO = {r['loop_over_openmdao_first_run']:.1f}x; OpenMDAO / numpy = "
        f"{r['openmdao_first_run_over_numpy_newton']:.2f}x |",
        "",
        f"CPU (process) times, one BLAS thread: loop {s['cpu_s']['brentq_loop_for_all']:.2f} s, numpy Newton "
        f"{s['cpu_s']['numpy_newton']:.3f} s, OpenMDAO {s['cpu_s']['openmdao']:.3f} s: loop / numpy "
        f"{s['cpu_ratios']['loop_over_numpy_newton']:.1f}x, loop / OpenMDAO {s['cpu_ratios']['loop_over_openmdao']:.1f}x, "
        f"OpenMDAO / numpy {s['cpu_ratios']['openmdao_over_numpy_newton']:.2f}x.  The vectorised times are the best of "
        f"{len(s['openmdao']['all_runs_s'])} runs (all recorded in sizing.json); the machine is shared, so wall times "
        f"between runs of this benchmark have varied by up to 2x.",
        "",
        f"Targets (wall times): vectorised >= 30x faster than the loop: "
        f"{'met' if t['vectorised_at_least_30x_faster_than_loop'] else 'missed'} for OpenMDAO "
        f"({r['loop_over_openmdao']:.1f}x), {'met' if r['loop_over_numpy_newton'] >= 30 else 'missed'} for the "
        f"bare Newton ({r['loop_over_numpy_newton']:.1f}x); "
        f"OpenMDAO within 2x of the bare Newton: {'met' if t['openmdao_within_2x_of_numpy_newton'] else 'missed'} "
        f"({r['openmdao_over_numpy_newton']:.2f}x).  On CPU times: >= 30x "
        f"{'met' if s['cpu_ratios']['loop_over_openmdao'] >= 30 else 'missed'} "
        f"({s['cpu_ratios']['loop_over_openmdao']:.1f}x), within 2x "
        f"{'met' if s['cpu_ratios']['openmdao_over_numpy_newton'] <= 2 else 'missed'} "
        f"({s['cpu_ratios']['openmdao_over_numpy_newton']:.2f}x).  Issue 12's tighter targets: >= 40x faster "
        f"than the loop {'met' if r['loop_over_openmdao'] >= 40 else 'missed'} ({r['loop_over_openmdao']:.1f}x), "
        f"within 1.2x of the bare Newton {'met' if r['openmdao_over_numpy_newton'] <= 1.2 else 'missed'} "
        f"({r['openmdao_over_numpy_newton']:.2f}x"
        + (f"; each further solve over the bare Newton run just before it: median "
           f"{r['openmdao_over_numpy_newton_paired_median']:.2f}x, {min(r['openmdao_over_numpy_newton_paired']):.2f}-"
           f"{max(r['openmdao_over_numpy_newton_paired']):.2f}x; CPU times, paired median "
           f"{s['cpu_ratios']['openmdao_over_numpy_newton_paired_median']:.2f}x"
           if "openmdao_over_numpy_newton_paired" in r else "") + ").  Re agrees to "
        f"{max(s['agreement'].values()):.1e} between the three.",
        "",
        f"Where the time goes (cProfile of one further OpenMDAO solve, its own time per function; the profiler's "
        f"per-call overhead inflates the Python-side shares): "
        + "; ".join(f"{100 * v:.0f} % {s['openmdao']['profile']['what'].get(k, 'the rest: OpenMDAO bookkeeping and the other components')}"
                    for k, v in s["openmdao"]["profile"]["shares"].items())
        + f".  The <CL> ensemble (5 members of 3-64-64-1 tanh networks) is evaluated with its Jacobian once per "
        f"Newton iteration ({s['openmdao']['newton_iterations']} here, all designs at once) plus the first, as in the "
        f"bare Newton; the Newton starts from the explicit Re guess refined by two fixed-point steps with one "
        f"ensemble member (`physics.wing.refine_reynolds_guess`; 5 -> 3 iterations), and the bare Newton uses the "
        f"same guess.  So the OpenMDAO / bare-Newton ratio is set by the linear algebra and the bookkeeping over the "
        f"loop's unknowns per design (Re, <CL> and its spread; before 2026-12-21 also the wing geometry and the lift, 9 in all) against the bare Newton's one.  The loop's cost is ~15-20 single-row "
        f"ensemble evaluations per design, mostly Python call overhead.",
        "",
        "## Newton iterations from the default guess",
        "",
        f"HoverSizing, one design per solve, {n['grid']} = {n['designs']} designs over the box: histogram "
        f"{{iterations: designs}} = {n['iterations_histogram']}, max {n['iterations_max']}, mean "
        f"{n['iterations_mean']:.2f} (target <= 6: {'met' if n['target_at_most_6'] else 'missed'}); "
        f"{n['ms_per_design']:.1f} ms per one-design solve.  The bare numpy Newton over the "
        f"{s['n_designs']} random designs: {s['numpy_newton']['iterations_histogram']}.",
        "",
        f"## {d['cases']}-case design space through DOEDriver ({d['model']})",
        "",
        f"DOEDriver + SqliteRecorder: {d['doe_wall_s']:.2f} s ({d['doe_ms_per_case']:.1f} ms/case); a plain "
        f"`run_model` loop on the same problem: {d['plain_loop_wall_s']:.2f} s; driver and recorder overhead "
        f"{d['driver_overhead_ms_per_case']:.1f} ms per case; the same {d['cases']} cases as one vectorised problem "
        f"(set-up + run): {d['vectorised_wall_s (setup + run)']:.2f} s.  Median of {d['repeat']} repetitions.",
        "",
        "## Total derivatives",
        "",
        "| design | d t_f / d(AR, k) analytic | central FD (4 runs) | FD / analytic | difference |",
        "|---|---|---|---|---|",
    ]
    for c in d["total_derivatives"]:
        lines.append(f"| m = {c['mass_kg']:g} kg, AR {c['aspect_ratio']:g}, k {c['reduced_frequency']:g} | "
                     f"{c['analytic_s'] * 1e3:.1f} ms (first call {c['analytic_first_call_s'] * 1e3:.0f} ms) | "
                     f"{c['central_fd_s'] * 1e3:.1f} ms | {c['fd_over_analytic_time']:.1f}x | "
                     f"{c['max_relative_difference']:.1e} |")
    lines.append("")
    if (HERE / "vehicle.json").exists():
        lines += vehicle_lines(json.loads((HERE / "vehicle.json").read_text()))
    (HERE / "README.md").write_text("\n".join(lines))
    print(f"wrote {HERE / 'README.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
