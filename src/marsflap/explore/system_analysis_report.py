"""The tables of a system analysis at scale (``runs/system_analysis.py``, issue 20 item 5): the Pareto
fronts of flight time against payload of each sample (:func:`front_table`), the status counts
(:func:`count_table`), the comparison with Dunne et al. 2020 next to the idealised bracket of
``runs/mission_feasibility.py`` (:func:`dunne_table`) and the summary (:func:`summary_markdown`).
``main_runs``: {input set: :func:`.system_analysis.run_system_analysis` result} of the random designs;
``dunne_runs``: {(input set, wing): result} of the Dunne-class samples (tip Mach 0.1).
"""

from __future__ import annotations

import numpy as np

from . import system_analysis as sa

#: Dunne et al. 2020, abstract (PMC8780952): max flight time and max payload, rigid -> flexible
DUNNE = {"rigid": {"flight_time_min": 53.0, "payload_g": 28.0}, "flexible": {"flight_time_min": 114.0, "payload_g": 61.0}}
MIN_FLIGHT_MIN = 1.0          # the max payload is that of designs flying at least this long (as the bracket)


def front_indices(r):
    """Indices of the non-dominated feasible designs of a run (flight time against payload)."""
    ok = sa.feasible(r)
    idx = np.flatnonzero(ok)
    f = sa.pareto_front(r["results"]["flight_time_s"][idx], r["results"]["payload_kg"][idx])
    return idx[f]


def _summarise_counts(counts):
    """Collapse the 'infeasible: ... (largest item: X)' kinds to their reason (a short table)."""
    return dict(sorted(counts.items(), key=lambda kv: -kv[1]))


def front_table(main_runs, dunne_runs):
    """Columns of the non-dominated designs of every sample (panel a: the main runs, b: Dunne's class)."""
    cols = {k: [] for k in ("input_set", "panel", "flight_time_min", "payload_g", *sa.SAMPLE_RANGES, "m_actuators_g")}
    for (panel, key), r in [(("a", n), r) for n, r in main_runs.items()] + [(("b", f"{n}, {w}"), r)
                                                                            for (n, w), r in dunne_runs.items()]:
        for i in front_indices(r):
            cols["input_set"].append(key)
            cols["panel"].append(panel)
            cols["flight_time_min"].append(r["results"]["flight_time_s"][i] / 60)
            cols["payload_g"].append(r["results"]["payload_kg"][i] * 1e3)
            for k in sa.SAMPLE_RANGES:
                cols[k].append(r["designs"][k][i])
            cols["m_actuators_g"].append(r["results"]["m_actuators_kg"][i] * 1e3)
    return cols


def count_table(main_runs, dunne_runs):
    """Columns of the designs per status and sample."""
    count_rows = {"input_set": [], "sample": [], "status": [], "designs": []}
    for key, r in [((n, "a"), r) for n, r in main_runs.items()] + [((f"{n}, {w}", "b"), r)
                                                                   for (n, w), r in dunne_runs.items()]:
        for st, c in _summarise_counts(r["counts"]).items():
            count_rows["input_set"].append(key[0])
            count_rows["sample"].append(key[1])
            count_rows["status"].append(st)
            count_rows["designs"].append(c)
    return count_rows


def dunne_table(main_runs, dunne_runs, bracket):
    """Columns of the comparison with Dunne et al. 2020 (and the idealised bracket, when given)."""
    cmp = {k: [] for k in ("source", "wing", "max_flight_time_min", "max_payload_g", "design_of_max_flight_time",
                           "design_of_max_payload")}

    def design(r, i):
        if i < 0:
            return ""
        d = r["designs"]
        return (f"m {d['mass'][i] * 1e3:.3g} g, AR {d['aspect_ratio'][i]:.2f}, k {d['reduced_frequency'][i]:.2f}, "
                f"M {d['mach_max'][i]:.3f}, eta {d['eta'][i]:.2f}, mu {d['battery_fraction'][i]:.2f}")
    def add_sample_row(source, wing, r, mask=None):
        e = sa.extremes(r, mask, min_flight_time=60.0 * MIN_FLIGHT_MIN)
        cmp["source"].append(source)
        cmp["wing"].append(wing)
        cmp["max_flight_time_min"].append(e["max_flight_time_s"] / 60)
        cmp["max_payload_g"].append(e["max_payload_kg"] * 1e3)
        cmp["design_of_max_flight_time"].append(design(r, e["i_flight_time"]))
        cmp["design_of_max_payload"].append(design(r, e["i_payload"]))

    for (name, wing), r in dunne_runs.items():
        add_sample_row(f"marsflap sample, {name} (tip Mach 0.1)", wing, r)
    for name in ("what-if", "ideal"):
        r = main_runs[name]
        for wing, mask in (("rigid", r["designs"]["eta"] <= 0.1), ("flexible", r["designs"]["eta"] >= 0.9)):
            add_sample_row(f"marsflap sample, {name} (tip Mach 0.03-0.1, eta {'<= 0.1' if wing == 'rigid' else '>= 0.9'})",
                           wing, r, mask)
    for wing in ("rigid", "flexible"):
        if bracket:
            cmp["source"].append("existing idealised bracket (comparison.csv)")
            cmp["wing"].append(wing)
            cmp["max_flight_time_min"].append(bracket[(wing, "flight_time_min")])
            cmp["max_payload_g"].append(bracket[(wing, "payload_g")])
            cmp["design_of_max_flight_time"].append("AR x k grid, tip Mach 0.1, <= 100 g")
            cmp["design_of_max_payload"].append("AR x k grid, tip Mach 0.1, <= 100 g")
        cmp["source"].append("Dunne et al. 2020 (abstract)")
        cmp["wing"].append(wing)
        cmp["max_flight_time_min"].append(DUNNE[wing]["flight_time_min"])
        cmp["max_payload_g"].append(DUNNE[wing]["payload_g"])
        cmp["design_of_max_flight_time"].append("not published in the readable abstract")
        cmp["design_of_max_payload"].append("not published in the readable abstract")
    return cmp


def summary_markdown(main_runs, dunne_runs, cmp, total, seconds, executor, label):
    """summary.md of a system analysis."""
    lines = [f"# System analysis: {total} designs in {seconds:.0f} s ({1e3 * seconds / total:.2f} ms per design, "
             f"{executor})", "", f"Surrogate: {label}", "", "| input set | designs | close | failed | infeasible |",
             "|---|---|---|---|---|"]
    for k, r in [(n, r) for n, r in main_runs.items()] + [(f"{n}, {w} (Mach 0.1)", r) for (n, w), r in dunne_runs.items()]:
        st = r["status"]
        lines.append(f"| {k} | {len(st)} | {int(np.sum(st == 'ok'))} | {int(np.sum(np.char.startswith(st, 'failed')))} | "
                     f"{int(np.sum(np.char.startswith(st, 'infeasible')))} |")
    lines += ["", "| source | wing | max flight time (min) | max payload at >= 1 min (g) |", "|---|---|---|---|"]
    for i in range(len(cmp["source"])):
        shown = [f"{v:.4g}" if np.isfinite(v) else "none closes"
                 for v in (cmp["max_flight_time_min"][i], cmp["max_payload_g"][i])]
        lines.append(f"| {cmp['source'][i]} | {cmp['wing'][i]} | {shown[0]} | {shown[1]} |")
    return "\n".join(lines) + "\n"
