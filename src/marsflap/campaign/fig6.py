"""NS verification of sized (dimensional) designs: Pohly et al. (2021), Fig. 6, and closing the loop.

:func:`verify_designs` runs the NS cases of sized designs through the one batch runner
(:func:`marsflap.campaign.batch.run_batch`) with schema-2 records named after the case directory
(``<results_dir>/<case_dir>.json``) and returns one verification row per design (the surrogate's
<CL> against the NS one, eq. 7); :func:`dataset_from_verified` turns verified designs into NS data
points to append to the training set.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from marsflap.cfd.settings import RunSettings
from marsflap.cfd.design import design_from_sized_dict as sized_design
from marsflap.surrogate import grid
from marsflap.surrogate.dataset import Dataset

from .batch import Case, run_batch

#: the inputs of a sized design (its sizing outputs, SI units); ``CL`` is the surrogate's (eq. 7)
DESIGN_INPUTS = {"c": "m", "R": "m", "f": "Hz", "Phi": "rad", "rho": "kg/m**3", "mu": "Pa*s",
                 "U_ref": "m/s", "mass": "kg", "g": "m/s**2", "CL": None}
#: ``error`` of a design that ``verify_designs`` did not start (``stop_at`` passed)
NOT_RUN = "not run (stopped before it started)"


def was_not_run(row):
    """True for a :func:`verify_designs` row of a design that was never started."""
    return row.get("error") == NOT_RUN


def verified_case_name(design, settings):
    """Case directory name of a sized design at ``settings``: it names the design and the run
    settings, so a re-sized design gets a new case."""
    return sized_design(design).case_name(settings.identity())


def verification_row(design, record):
    """One design's Fig. 6 row from its schema-2 record: ``ok``, ``CL_NS``, ``lift_to_weight_NS``,
    ``CP_aero_flap_NS``, ``CP_aero_pitch_NS``, ``cycle_change_CL``, ``CL_diff_pct`` (eq. 7:
    (CL_NS - CL)/CL_NS x 100 with the surrogate's CL), ``wall_s``, ``cells``, ``steps_per_period``,
    ``Re_NS``, ``reduced_frequency_actual``, ``case_dir``, or ``error``."""
    row = {"case_dir": record["case_dir"], "ok": record["status"] == "done"}
    if not row["ok"]:
        row["error"] = record["error"]
        return row
    m, flow, cost = record["means"]["periods-2-n"], record["flow"], record["cost"]
    row.update(CL_NS=m["CL"], lift_to_weight_NS=m["lift_to_weight"],
               CP_aero_flap_NS=m["CP_aero_flap"], CP_aero_pitch_NS=m["CP_aero_pitch"],
               cycle_change_CL=flow.get("cycle_change_CL"), wall_s=cost.get("wall_s"),
               cells=cost.get("cells"), steps_per_period=cost.get("steps_per_period"),
               CL_diff_pct=(m["CL"] - float(design["CL"])) / m["CL"] * 100.0,
               Re_NS=flow.get("Re"), reduced_frequency_actual=flow.get("reduced_frequency_actual"))
    return row


def verify_designs(designs, cases_dir, level="medium", n_periods=4, n_procs=2,
                   wall_time_limit=3600.0, on_case=None, progress=True, stop_at=None,
                   results_dir=None, retry_failed=False, executor="serial", run_first=(), **executor_options):
    """NS check of sized designs; returns one :func:`verification_row` per design, in order.

    ``designs``: list of dicts with the :data:`DESIGN_INPUTS` in those units.  ``results_dir``:
    where the records are kept (default ``<cases_dir>/records``); a design whose record is there
    is taken from it, not rerun, also when its case directory is gone; a failed one is rerun only
    with ``retry_failed``.  Designs not started before ``stop_at`` (``time.time()``) get ``ok``
    False and ``error`` :data:`NOT_RUN`.  ``on_case(index, row)`` is called after each case that ran.
    ``run_first``: indices of designs to start before the others (e.g. the ones a figure needs, so that
    a batch stopped early has them); the returned rows keep the order of ``designs``."""
    if not designs:
        raise ValueError("no designs to verify")
    missing = [k for k in DESIGN_INPUTS if any(k not in d for d in designs)]
    if missing:
        raise ValueError(f"designs lack {missing}; each needs {list(DESIGN_INPUTS)}")
    settings = RunSettings(level=level, n_periods=n_periods)
    settings.check()
    names = [verified_case_name(d, settings) for d in designs]
    index = {}
    cases = []
    for i, (d, name) in enumerate(zip(designs, names)):
        if name in index:
            continue                      # the same design twice: one case
        index[name] = i
        cases.append(Case(name, sized_design(d), {k: float(d[k]) for k in DESIGN_INPUTS}))
    bad = [i for i in run_first if not 0 <= int(i) < len(designs)]
    if bad:
        raise ValueError(f"run_first = {bad[0]!r} is not a design index (0 .. {len(designs) - 1})")
    first = {names[int(i)] for i in run_first}
    cases.sort(key=lambda c: c.case_id not in first)          # stable: the rest keep their order
    results_dir = Path(results_dir) if results_dir is not None else Path(cases_dir) / "records"

    def after(case_id, rec):
        if on_case is not None:
            i = index[case_id]
            on_case(i, verification_row(designs[i], rec))

    recs, _ = run_batch(cases, settings, cases_dir, results_dir, executor=executor, n_procs=n_procs,
                        wall_time_limit=wall_time_limit, retry_failed=retry_failed,
                        stop_at=stop_at, on_record=after, progress=progress,
                        desc=f"NS verification ({level})", **executor_options)
    return [verification_row(d, recs[n]) if n in recs else {"ok": False, "error": NOT_RUN,
                                                            "case_dir": n}
            for d, n in zip(designs, names)]


def dataset_from_verified(designs, rows, name="fig6_verified", prefix="verified"):
    """Verified designs as NS data points (AR, k, Re of the sized design -> NS coefficients), in
    the format of the training set, to append to it (closing the loop).  ``designs`` need
    ``aspect_ratio``, ``reduced_frequency``, ``Re`` and ``mass``; failed rows are left out."""
    from .database import _fmt
    pairs = [(d, r) for d, r in zip(designs, rows) if r.get("ok")]
    if not pairs:
        raise ValueError("no verified design to add to the training set")
    ids = [f"{prefix}_m{d['mass'] * 1e3:g}g_AR{d['aspect_ratio']:g}_k{d['reduced_frequency']:g}"
           for d, _ in pairs]
    return Dataset(
        name=name,
        inputs={n: np.array([float(d[n]) for d, _ in pairs]) for n in grid.INPUT_NAMES},
        outputs={"CL": np.array([r["CL_NS"] for _, r in pairs]),
                 "CP_aero_flap": np.array([r["CP_aero_flap_NS"] for _, r in pairs]),
                 "CP_aero_pitch": np.array([r["CP_aero_pitch_NS"] for _, r in pairs])},
        case_ids=ids, source={"kind": "NS verification of sized designs"},
        provenance={"status": ["done"] * len(pairs),
                    "cycle_change_CL": [_fmt(r.get("cycle_change_CL")) for _, r in pairs],
                    "wall_s": [_fmt(r.get("wall_s")) for _, r in pairs],
                    "case_dir": [r["case_dir"] for _, r in pairs]})


def apply_mesh_correction(designs, rows, correction_path):
    """The verification rows with the NS <CL> and lift-to-weight times the mesh correction
    r_CL(AR, k, Re) of each design (:mod:`marsflap.campaign.mesh_correction`; the v2 settings are the
    medium level corrected so).  A design outside the box the correction was fitted over gets
    ``ok`` False and the reason as ``error`` (no extrapolation); each corrected row keeps ``r_CL``."""
    from .mesh_correction import load_correction

    model = load_correction(correction_path)[0]["CL"]
    out = []
    for d, row in zip(designs, rows):
        row = dict(row)
        if row.get("ok"):
            try:
                r = float(model.evaluate(d["aspect_ratio"], d["reduced_frequency"], d["Re"])[0])
            except ValueError as exc:
                row.update(ok=False, error=f"mesh correction not applied: {exc}")
            else:
                row.update(r_CL=r, CL_NS=row["CL_NS"] * r, lift_to_weight_NS=row["lift_to_weight_NS"] * r,
                           CL_diff_pct=(row["CL_NS"] * r - float(d["CL"])) / (row["CL_NS"] * r) * 100.0)
        out.append(row)
    return out


def training_set_with_verified(train_dataset, designs, records):
    """(base, new, merged) for closing the loop: the training set at ``train_dataset``, the verified
    designs as data points (:func:`dataset_from_verified`, with the base's outputs, NaN where NS gave
    none) and the two appended: the verified designs train, the base's held-out cases stay held out."""
    base = Dataset.load(train_dataset)
    new = dataset_from_verified(designs, records)
    new.outputs = {o: new.outputs[o] for o in base.outputs if o in new.outputs} | {
        o: np.full(new.n_cases, np.nan) for o in base.outputs if o not in new.outputs}
    merged = base.append(new)
    merged.name = base.name + "_plus_verified"
    merged.split = dict(base.split)
    merged.source = {**base.source, "appended": f"{new.n_cases} NS-verified Fig. 6 designs"}
    return base, new, merged
