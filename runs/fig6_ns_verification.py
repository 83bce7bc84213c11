"""The paper's Fig. 6 with marsflap's own Navier-Stokes solver: size the 36 designs of Table 3
(m = 1, 10, 100, 1000 g; AR 2, 4, 6; k 0.2, 0.4, 0.6) with a surrogate, verify each with OpenFOAM
(``marsflap.campaign.fig6.verify_designs``: the one NS batch runner, marsflap.campaign.batch) and
plot 2<L>_NS/W against m with the +-10 % band (Pohly et al. 2021, section 3.2, Fig. 6).

Since the sizing balances 2<L> = W with the surrogate's <CL>, 2<L>_NS/W = <CL>_NS/<CL>_surrogate:
a design outside the band is one where the surrogate misses NS by more than 10 % (eq. 7); the
table says why where the reason is known (outside the training domain, Re above the grid, a
low-fidelity or partial surrogate, a failed NS case).

``--close-loop`` (issue item 5): append the verified designs to the training set (``--train-dataset``,
default the NS database), retrain, re-size the 36 designs with the new model, verify them again and
report whether the spread max|2<L>_NS/W - 1| shrinks.

``--mesh-correction FILE``: the NS <CL> of each design times the mesh correction r_CL(AR, k, Re)
(``runs/mesh_correction.py``), the v2 settings (Fig. 6 at the new settings, issue 13 item 7); a design
outside the correction's fitted box is reported as not verified, never extrapolated.

``--quick``: two designs (10 g and 1 g, AR 2, k 0.6) on the 'tiny' mesh, 2 periods, 1 rank, a
one-member network with few steps: the whole chain in seconds, for tests.

Resumable: each design's NS record is written to ``<record>/cases/<case>.json`` (or
``<out>/records``) as it lands, ``--commit`` commits it, and a rerun takes recorded designs from
there instead of solving them again; ``--stop-at HH:MM`` starts no new case after that time (the
closing-the-loop round then waits for a rerun).
"""

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from _common import commit_or_warn  # noqa: E402
from marsflap.campaign.batch import parse_stop_at  # noqa: E402
from marsflap.campaign.run_outputs import relative_path  # noqa: E402
from marsflap.cfd.settings import LEVELS  # noqa: E402
from marsflap.surrogate import registry  # noqa: E402
from marsflap.surrogate.build import train_model  # noqa: E402
from marsflap.campaign.fig6 import (apply_mesh_correction, training_set_with_verified, verify_designs,  # noqa: E402
                                    was_not_run)
from marsflap.campaign.fig6_report import (case_list, loop_changes, plot, report_lines, rows_of,  # noqa: E402
                                           size, spread, write_table)

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
NS_DATASET = HERE / "results" / "ns_database" / "navier_stokes.csv"


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--surrogate", default="default", help="model name or path that sizes the designs")
    p.add_argument("--level", choices=list(LEVELS), default="medium")
    p.add_argument("--n-periods", type=int, default=4)
    p.add_argument("--n-procs", type=int, default=2)
    p.add_argument("--close-loop", action="store_true", help="append, retrain, re-size, re-verify")
    p.add_argument("--train-dataset", default=None,
                   help="training set the verified designs are appended to (default: the NS database; "
                        "--quick: the shipped quasi-steady set)")
    p.add_argument("--members", type=int, default=5)
    p.add_argument("--adam-steps", type=int, default=1500)
    p.add_argument("--lbfgs-steps", type=int, default=300)
    p.add_argument("--quick", action="store_true", help="2 designs, tiny mesh, 2 periods (tests)")
    p.add_argument("--out", default="out/fig6_ns", help="cases, models, and the outputs")
    p.add_argument("--record", default=None, help="also copy table/plot/summary here (runs/results/fig6_ns)")
    p.add_argument("--commit", action="store_true",
                   help="git-commit each design's NS record as it lands (needs --record)")
    p.add_argument("--stop-at", default=None, help="HH:MM UTC after which no new NS case starts")
    p.add_argument("--retry-failed", action="store_true", help="rerun designs recorded as failed")
    p.add_argument("--mesh-correction", default=None,
                   help="correction.json of runs/mesh_correction.py: scale the NS <CL> by r_CL(AR, k, Re) "
                        "(the v2 settings: medium level, corrected)")
    p.add_argument("--run-first", default=None, metavar="AR,K",
                   help="start the designs with this aspect ratio and reduced frequency first, e.g. '4,0.2' "
                        "(the Fig. 7a designs), so that a batch stopped early has them")
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    if a.run_first is not None:
        try:
            ar, k = (float(v) for v in a.run_first.split(","))
        except ValueError:
            p.error(f"--run-first = {a.run_first!r}: give the aspect ratio and reduced frequency as 'AR,K', "
                    "e.g. '4,0.2'")
        a.run_first = (ar, k)
    if a.commit and not a.record:
        p.error("--commit needs --record (the records are committed from there)")
    try:
        parse_stop_at(a.stop_at)
    except ValueError as exc:
        p.error(str(exc))
    if a.quick:
        a.level, a.n_periods, a.n_procs = "tiny", 2, 1
        a.members, a.adam_steps, a.lbfgs_steps = 1, 100, 30
        if a.train_dataset is None:
            a.train_dataset = str(registry.MODELS["quasi-steady"] / "quasi_steady.csv")
    if a.train_dataset is None:
        a.train_dataset = str(NS_DATASET)
    return a


def main(argv=None):
    a = parse_args(argv)
    out = Path(a.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    cases = case_list(a.quick)
    fidelity = registry.load_ensemble(a.surrogate, "CL").manifest.get("fidelity", "unknown")
    print(f"Fig. 6: {len(cases)} designs sized with surrogate {registry.describe(a.surrogate)}; "
          f"NS at level {a.level}, {a.n_periods} periods; outputs in {out}", flush=True)
    records_dir = (Path(a.record) if a.record else out / "records").resolve() / "cases"

    def on_case(round_name, designs):
        def commit(index, rec):
            d = designs[index]
            msg = (f"Fig. 6 NS ({round_name}): m {d['mass'] * 1e3:g} g AR {d['aspect_ratio']:g} "
                   f"k {d['reduced_frequency']:g}: " + (f"2<L>_NS/W {rec['lift_to_weight_NS']:.3f} (this level, "
                                                        f"before any mesh correction), "
                                                        f"{rec['wall_s']:.0f} s" if rec["ok"] else "FAILED"))
            print(msg, flush=True)
            if a.commit:                # a failed commit must not stop the DOE: a warning
                commit_or_warn([records_dir], msg, ROOT)
        return commit

    kw = dict(level=a.level, n_periods=a.n_periods, n_procs=a.n_procs, progress=not a.no_progress,
              results_dir=records_dir, retry_failed=a.retry_failed, stop_at=parse_stop_at(a.stop_at))
    designs = size(cases, a.surrogate)
    first = [i for i, (_, ar, k) in enumerate(cases) if a.run_first and (ar, k) == a.run_first]
    recs = verify_designs(designs, out / "cases", on_case=on_case("sized", designs), run_first=first, **kw)
    if a.mesh_correction:
        recs = apply_mesh_correction(designs, recs, a.mesh_correction)
    rows = rows_of(designs, recs, fidelity, "sized")
    rounds = [("sized", rows)]
    summary = {"surrogate": a.surrogate, "surrogate_label": registry.describe(a.surrogate),
               "level": a.level, "n_periods": a.n_periods, "n_designs": len(cases),
               "spread": spread(recs)}
    n_not_run = sum(map(was_not_run, recs))
    summary["n_not_run"] = n_not_run
    if a.close_loop and n_not_run:
        print(f"{n_not_run} designs not verified yet (stopped at {a.stop_at}): the closing-the-loop "
              f"round waits for a rerun", flush=True)
        summary["closed_loop"] = {"pending": f"{n_not_run} first-round designs not verified yet"}
    elif a.close_loop:
        base, new, merged = training_set_with_verified(a.train_dataset, designs, recs)
        model_dir = out / "model_closed_loop"
        metrics = train_model(merged, model_dir, outputs=("CL", "CP_aero_flap", "CP_aero_pitch"),
                              n_members=a.members, progress=not a.no_progress,
                              adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps)
        designs2 = size(cases, str(model_dir))
        recs2 = verify_designs(designs2, out / "cases", on_case=on_case("closed loop", designs2), **kw)
        if a.mesh_correction:
            recs2 = apply_mesh_correction(designs2, recs2, a.mesh_correction)
        rows2 = rows_of(designs2, recs2, fidelity, "closed loop")
        rounds.append(("closed loop", rows2))
        rows = rows + rows2
        summary["closed_loop"] = {"train_dataset": relative_path(a.train_dataset, ROOT), "n_base": base.n_cases,
                                  "n_appended": new.n_cases, "model_dir": relative_path(model_dir, ROOT),
                                  "metrics": metrics, "spread": spread(recs2),
                                  "n_not_run": sum(map(was_not_run, recs2))}
        summary["closed_loop"]["changes"] = loop_changes(rows[:len(cases)], rows2)
        s0, s1 = summary["spread"], summary["closed_loop"]["spread"]
        if s0.get("n") and s1.get("n"):
            summary["closed_loop"]["spread_shrinks"] = s1["max_abs_dev"] < s0["max_abs_dev"]
    title = (f"2<L>_NS/W of {len(cases)} designs, sized with {a.surrogate} "
             f"({fidelity} fidelity), NS {a.level} mesh" + (" x mesh correction" if a.mesh_correction else ""))
    summary["mesh_correction"] = a.mesh_correction
    write_table(rows, out / "fig6.csv", out / "fig6.md", title)
    plot(rounds, out / "fig6.png", title)
    summary["rows"] = rows
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    if a.record:
        rec = Path(a.record)
        rec.mkdir(parents=True, exist_ok=True)
        for n in ("fig6.csv", "fig6.md", "fig6.png", "summary.json"):
            (rec / n).write_bytes((out / n).read_bytes())
    print("\n".join(report_lines(rows, summary)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
