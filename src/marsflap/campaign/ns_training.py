"""Training of the NS surrogates from the campaign's data set and records (the logic of
``runs/train_ns_surrogate.py``): the networks of the means (Pohly et al. 2021, section 2.4.1), optionally
times the mesh correction, and the phase-resolved model (:mod:`marsflap.surrogate.phase_model`)."""

from pathlib import Path

from marsflap.campaign.database import dataset_from_records, load_records
from marsflap.campaign.designs import N_GRID
from marsflap.campaign.mesh_correction import corrected_dataset
from marsflap.campaign.run_outputs import relative_path
from marsflap.campaign.training_report import PAPER, metrics_markdown, phase_metrics_markdown
from marsflap.surrogate.build import train_model
from marsflap.surrogate.dataset import Dataset
from marsflap.surrogate.phase_model import records_phase_dataset, train_phase_model
from marsflap.surrogate.registry import MODELS, OPTIONAL_MODELS

#: registered model each averaging window installs as
INSTALL_AS = {"periods-2-n": "navier-stokes", "first-two-periods": "navier-stokes-first-two-periods"}


def train_ns_surrogate(a, root):
    """Train (and with ``a.install`` install) the NS model the options ``a`` of
    ``runs/train_ns_surrogate.py`` describe (see its docstring); paths in the summary are relative to
    ``root``.  Returns (model directory, summary, metrics markdown, file stem); a refused combination
    raises ValueError with the reason."""
    ds = Dataset.load(a.dataset)
    if a.averaging != "periods-2-n":
        records = load_records(Path(a.dataset).parent)
        if not records:
            raise ValueError(f"{Path(a.dataset).parent / 'cases'}: no per-case records to take the "
                             f"{a.averaging} means from")
        ds = dataset_from_records(records, name=f"{ds.name}_{a.averaging.replace('-', '_')}",
                                  averaging=a.averaging)
    if not ds.split or not ds.split.get("test_case_ids"):
        raise ValueError(f"{a.dataset}: the data set has no held-out cases (split); rebuild it with "
                         f"marsflap.campaign.database.write_dataset")
    a.phase = a.phase or a.phase_only
    if a.phase_only and a.averaging != "periods-2-n":
        raise ValueError("--phase-only: the phase model is trained on the periods-2-n histories")
    if a.install and not a.phase_only and bool(a.mesh_correction) != bool(a.phase):
        raise ValueError("--install installs the uncorrected medium model, or with both --mesh-correction and "
                         "--phase the v2 model ('navier-stokes-v2'); one of the two alone goes to --out")
    if a.install and ds.n_cases != N_GRID:
        raise ValueError(f"--install refused: {a.dataset} holds {ds.n_cases} of the {N_GRID} grid "
                         f"cases; the NS model ships only from the complete set (train into --out "
                         f"and select it by path meanwhile)")
    medium_source = dict(ds.source)           # the phase data set is corrected from the medium records once
    if a.mesh_correction:
        ds = corrected_dataset(ds, a.mesh_correction)
    v2 = a.install and a.mesh_correction and a.phase
    if v2 and a.averaging != "periods-2-n":
        raise ValueError("the v2 model is trained on the periods-2-n means")
    out = ((OPTIONAL_MODELS[a.install_as] if v2 else MODELS[INSTALL_AS[a.averaging]]) if a.install
           else Path(a.out).resolve())
    if a.phase_only:
        if not (out / "CL.json").exists():
            raise ValueError(f"--phase-only: {out} has no networks of the means (CL.json) to add the phase "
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
            raise ValueError(f"--install refused: {phase_ds.n_cases} of the {N_GRID} grid records hold "
                             "phase-binned histories; the v2 model ships only from all of them")
        if a.mesh_correction:
            phase_ds = corrected_dataset(phase_ds, a.mesh_correction, histories=True)
        model = train_phase_model(phase_ds, out, n_members=a.members, progress=not a.no_progress,
                                  adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps)
        phase_metrics = model.manifest["metrics"]
    else:
        phase_metrics = None
    summary = {"dataset": relative_path(a.dataset, root), "n_cases": ds.n_cases,
               "complete": ds.n_cases == N_GRID, "model_dir": relative_path(out, root),
               "installed": bool(a.install), "members": a.members, "averaging": a.averaging,
               "adam_steps": a.adam_steps, "lbfgs_steps": a.lbfgs_steps,
               "split": ds.split, "paper_test_eq7": PAPER,
               "metrics": metrics}
    summary["phase_metrics"] = phase_metrics
    md = (metrics_markdown(metrics, ds) if metrics else
          f"# Phase-resolved model added to {relative_path(out, root)}\n\nFrom `{a.dataset}` "
          f"({ds.n_cases} cases, {ds.source.get('label', '')}); the networks of the means are unchanged.\n")
    if phase_metrics:
        md += phase_metrics_markdown(phase_metrics["test"])
    stem = "phase_" if a.phase_only else ""        # a phase-only run keeps the means' summary and metrics
    return out, summary, md, stem
