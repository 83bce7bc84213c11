"""Train the <CL> and aerodynamic power networks on the Navier-Stokes data set (Pohly et al. 2021,
section 2.4.1: 3-64-64-1, 100/25 split by case with a fixed seed) and report the eq. 7 errors on
the held-out cases next to the paper's (8.8 % max, 0.14 % min, 2.5 % mean).

The split is the full grid's (``marsflap.campaign.database.dataset_from_records``): a partial set
keeps the held-out cases it has.  ``--install`` writes the model into the package
(``src/marsflap/surrogate/data/navier_stokes``, registered as 'navier-stokes') and is refused
unless the data set is complete (125 cases); otherwise the model goes to ``--out`` and can be
selected by its path (``HoverSizing(surrogate='out/ns_surrogate')``).  The shipped default is not
switched here.

``--averaging`` picks the window of the means: 'periods-2-n' (default: the data set CSV as given,
periods 2..n, the periodic state; installs as 'navier-stokes') or 'first-two-periods' (the paper's
eq. 2: the data set is rebuilt from the per-case records beside the CSV, ``cases/*.json``, with
their ``CL_first_two_periods``; <CL> only, the power coefficients were not recorded for that window;
installs as 'navier-stokes-first-two-periods').

``--mesh-correction FILE`` (issue 13, the multi-fidelity route): every output is multiplied by the
mesh correction r(AR, k, Re) of ``runs/mesh_correction.py`` (``correction.json``) before training,
and the model is labelled so.  ``--phase`` also trains the phase-resolved model (C_L, C_M,flap,
C_M,pitch over the cycle, :mod:`marsflap.surrogate.phase_model`) from the per-case records beside the
data set that hold phase-binned histories (the v2 records), corrected the same way with
``--mesh-correction``; it is what ``power_model='eq16-18'`` needs.  ``--install`` with both installs
the v2 model ('navier-stokes-v2', ``src/marsflap/surrogate/data/navier_stokes_v2``; from the complete
v2 database only), or with ``--install-as navier-stokes-v3`` the v3 model (the same database times the
correction refit with the interior ladders of issue 19, ``src/marsflap/surrogate/data/navier_stokes_v3``).

``--phase-only`` adds the phase-resolved model to a directory that already has the networks of the
means (their files stay untouched): with ``--install`` and no correction, to the medium model
'navier-stokes', trained from the v2 records (whose means reproduce the v1 medium records to
round-off), so that ``power_model='eq16-18'`` works with the medium model too.
"""

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENMDAO_REPORTS", "0")

from marsflap.campaign.run_outputs import relative_path  # noqa: E402
from marsflap.surrogate.build import train_model  # noqa: E402
from marsflap.surrogate.dataset import Dataset  # noqa: E402
from marsflap.campaign.database import AVERAGING, dataset_from_records, load_records  # noqa: E402
from marsflap.campaign.designs import N_GRID  # noqa: E402
from marsflap.campaign.training_report import PAPER, metrics_markdown, phase_metrics_markdown  # noqa: E402
from marsflap.surrogate.registry import MODELS, OPTIONAL_MODELS  # noqa: E402
from marsflap.campaign.mesh_correction import corrected_dataset  # noqa: E402
from marsflap.surrogate.phase_model import records_phase_dataset, train_phase_model  # noqa: E402

HERE = Path(__file__).resolve().parent
DATASET = HERE / "results" / "ns_database" / "navier_stokes.csv"
#: registered model each averaging window installs as
INSTALL_AS = {"periods-2-n": "navier-stokes", "first-two-periods": "navier-stokes-first-two-periods"}


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dataset", default=str(DATASET), help="NS data set CSV (or JSON)")
    p.add_argument("--out", default="out/ns_surrogate", help="model directory (without --install)")
    p.add_argument("--install", action="store_true",
                   help="write into the package as 'navier-stokes' (complete data set only)")
    p.add_argument("--members", type=int, default=5, help="ensemble members per output")
    p.add_argument("--adam-steps", type=int, default=1500)
    p.add_argument("--lbfgs-steps", type=int, default=300)
    p.add_argument("--record", default=None, help="also write metrics.json/.md here")
    p.add_argument("--averaging", default="periods-2-n", choices=sorted(AVERAGING),
                   help="window of the means (default periods-2-n; first-two-periods: the paper's eq. 2)")
    p.add_argument("--mesh-correction", default=None, help="correction.json of runs/mesh_correction.py")
    p.add_argument("--phase", action="store_true", help="also train the phase-resolved model from the records")
    p.add_argument("--install-as", default="navier-stokes-v2", choices=sorted(OPTIONAL_MODELS),
                   help="registered name a corrected model (--mesh-correction --phase --install) installs as "
                        "(default navier-stokes-v2; navier-stokes-v3: the correction refit with the interior ladders)")
    p.add_argument("--phase-only", action="store_true",
                   help="train only the phase-resolved model (implies --phase) and add it to the model directory, "
                        "keeping its networks of the means; with --install and without --mesh-correction: the "
                        "medium model 'navier-stokes' (its means equal the v2 records' to round-off)")
    p.add_argument("--no-progress", action="store_true")
    return p.parse_args(argv)


def main(argv=None):
    a = parse_args(argv)
    ds = Dataset.load(a.dataset)
    if a.averaging != "periods-2-n":
        records = load_records(Path(a.dataset).parent)
        if not records:
            raise SystemExit(f"{Path(a.dataset).parent / 'cases'}: no per-case records to take the "
                             f"{a.averaging} means from")
        ds = dataset_from_records(records, name=f"{ds.name}_{a.averaging.replace('-', '_')}",
                                  averaging=a.averaging)
    if not ds.split or not ds.split.get("test_case_ids"):
        raise SystemExit(f"{a.dataset}: the data set has no held-out cases (split); rebuild it with "
                         f"marsflap.campaign.database.write_dataset")
    a.phase = a.phase or a.phase_only
    if a.phase_only and a.averaging != "periods-2-n":
        raise SystemExit("--phase-only: the phase model is trained on the periods-2-n histories")
    if a.install and not a.phase_only and bool(a.mesh_correction) != bool(a.phase):
        raise SystemExit("--install installs the uncorrected medium model, or with both --mesh-correction and "
                         "--phase the v2 model ('navier-stokes-v2'); one of the two alone goes to --out")
    if a.install and ds.n_cases != N_GRID:
        raise SystemExit(f"--install refused: {a.dataset} holds {ds.n_cases} of the {N_GRID} grid "
                         f"cases; the NS model ships only from the complete set (train into --out "
                         f"and select it by path meanwhile)")
    medium_source = dict(ds.source)           # the phase data set is corrected from the medium records once
    if a.mesh_correction:
        ds = corrected_dataset(ds, a.mesh_correction)
    v2 = a.install and a.mesh_correction and a.phase
    if v2 and a.averaging != "periods-2-n":
        raise SystemExit("the v2 model is trained on the periods-2-n means")
    out = ((OPTIONAL_MODELS[a.install_as] if v2 else MODELS[INSTALL_AS[a.averaging]]) if a.install
           else Path(a.out).resolve())
    if a.phase_only:
        if not (out / "CL.json").exists():
            raise SystemExit(f"--phase-only: {out} has no networks of the means (CL.json) to add the phase "
                             "model to; train them first (without --phase-only)")
        metrics = {}
    else:
        metrics = train_model(ds, out, n_members=a.members, progress=not a.no_progress,
                              adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps)
    if a.phase:
        records = load_records(Path(a.dataset).parent)
        phase_ds = records_phase_dataset(list(records.values()), f"{ds.name}_phase",
                                         source={**medium_source, "kinematics": {"k_convention": "paper"}})
        if a.install and phase_ds.n_cases != N_GRID:
            raise SystemExit(f"--install refused: {phase_ds.n_cases} of the {N_GRID} grid records hold "
                             "phase-binned histories; the v2 model ships only from all of them")
        if a.mesh_correction:
            phase_ds = corrected_dataset(phase_ds, a.mesh_correction, histories=True)
        model = train_phase_model(phase_ds, out, n_members=a.members, progress=not a.no_progress,
                                  adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps)
        phase_metrics = model.manifest["metrics"]
    else:
        phase_metrics = None
    summary = {"dataset": relative_path(a.dataset, HERE.parent), "n_cases": ds.n_cases,
               "complete": ds.n_cases == N_GRID, "model_dir": relative_path(out, HERE.parent),
               "installed": bool(a.install), "members": a.members, "averaging": a.averaging,
               "adam_steps": a.adam_steps, "lbfgs_steps": a.lbfgs_steps,
               "split": ds.split, "paper_test_eq7": PAPER,
               "metrics": metrics}
    summary["phase_metrics"] = phase_metrics
    md = (metrics_markdown(metrics, ds) if metrics else
          f"# Phase-resolved model added to {relative_path(out, HERE.parent)}\n\nFrom `{a.dataset}` "
          f"({ds.n_cases} cases, {ds.source.get('label', '')}); the networks of the means are unchanged.\n")
    if phase_metrics:
        md += phase_metrics_markdown(phase_metrics["test"])
    stem = "phase_" if a.phase_only else ""        # a phase-only run keeps the means' summary and metrics
    (out / f"{stem}training_summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    (out / f"{stem}metrics.md").write_text(md)
    if a.record:
        rec = Path(a.record)
        rec.mkdir(parents=True, exist_ok=True)
        (rec / f"{stem}metrics.json").write_text(json.dumps(summary, indent=1) + "\n")
        (rec / f"{stem}metrics.md").write_text(md)
    print(md)
    print(f"model written to {out}" + ("" if a.install else
          f" (select it with surrogate='{out}'; not registered: the data set is "
          f"{'complete' if ds.n_cases == N_GRID else 'partial'})"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
