"""The Navier-Stokes (OpenFOAM) training data set on the paper's 5 x 5 x 5 grid (HIGH FIDELITY).

Pohly et al. (2021), section 2.4.1 and Table 2, trained their <CL> network on 125 3D NS solutions
over (AR, k, Re).  marsflap regenerates such a set with its own verification solver:

* **Designs**: :func:`marsflap.campaign.designs.grid_batch` (eq. 8-11, 13-14 through the sizing
  physics functions, mars-paper atmosphere, M_max 0.1, paper kinematics A = 45 deg, delta = 2,
  kappa = 0.01).
* **Cases**: :func:`marsflap.campaign.batch.run_batch` (serial, MPI or Dask executor): resumable,
  a finished record is read back, a failed case is recorded (``status: failed``) and the batch goes on.
* **Records**: one schema-2 JSON per case (:mod:`marsflap.campaign.records`) in
  ``<results>/cases/<case_id>.json``, committed as cases land.
* **Data set**: ``navier_stokes.csv`` + ``.json`` (:class:`marsflap.surrogate.dataset.Dataset`),
  rebuilt from the records after every case (:func:`write_dataset`); partial sets hold only the
  finished cases.

Outputs: CL = <L>/(0.5 rho U_ref^2 S) (eq. 1, 12), CP_aero_flap, CP_aero_pitch = <max(p, 0)>/
(0.5 rho U_ref^3 S) (eq. 15-17), means over periods 2..n (``marsflap.cfd.reader``).  CD is not
available: the verification solver does not reduce the in-stroke force to a drag coefficient.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from marsflap.physics import waveforms
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.surrogate import grid
from marsflap.surrogate.dataset import Dataset

from . import records as rec_mod
from .batch import run_batch
from .designs import N_GRID, grid_batch

DATASET_NAME = "navier_stokes"
OUTPUTS = ("CL", "CP_aero_flap", "CP_aero_pitch")
#: results key (flat solver results, ``marsflap.cfd.reader.summarise``) of each data-set output
RESULT_KEYS = {"CL": "CL_mean", "CP_aero_flap": "CP_aero_flap", "CP_aero_pitch": "CP_aero_pitch"}
PROVENANCE_COLUMNS = ("status", "solver", "solver_version", "level", "cells", "time_steps",
                      "steps_per_period", "n_periods", "periods_averaged", "cycle_change_CL",
                      "CL_first_two_periods", "reduced_frequency_actual", "meshed_area_over_S",
                      "n_procs", "wall_s", "case_dir")
#: averaging windows of the data set: name -> (results key of each output (None: not recorded
#: for this window), description); the windows are those of :data:`marsflap.campaign.records.WINDOWS`
AVERAGING = {
    "periods-2-n": ({"CL": "CL_mean", "CP_aero_flap": "CP_aero_flap", "CP_aero_pitch": "CP_aero_pitch"},
                    rec_mod.WINDOWS["periods-2-n"]),
    "first-two-periods": ({"CL": "CL_first_two_periods", "CP_aero_flap": None, "CP_aero_pitch": None},
                          rec_mod.WINDOWS["first-two-periods"]),
}


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    return str(v)


def load_records(results_dir):
    """Schema-2 records of a results directory (``<results_dir>/cases/*.json``, any known version
    on disk): {case_id: record}."""
    return rec_mod.read_records(Path(results_dir) / "cases")


def full_grid_split(levels=grid.LEVELS, n_test=grid.N_TEST, seed=grid.SPLIT_SEED):
    """Held-out case ids of the full grid with the fixed seed (same rule as the quasi-steady set,
    ``Dataset.make_split`` on the grid-ordered case ids)."""
    ids = [c[0] for c in grid.grid_cases(levels)]
    tmp = Dataset("split", {"x": np.zeros(len(ids))}, {}, ids, {})
    return tmp.make_split(n_test, seed)["test_case_ids"]


def dataset_from_records(records, name=DATASET_NAME, levels=grid.LEVELS, averaging="periods-2-n"):
    """A :class:`Dataset` of the finished cases among ``records`` ({case_id: schema-2 record};
    failed ones left out), in grid order, with per-case provenance and the 100/25 split by case.

    ``averaging``: the window of the means (:data:`AVERAGING`): 'periods-2-n' (the default, every
    output) or 'first-two-periods' (the paper's eq. 2; <CL>, and the power coefficients where every
    case recorded them for that window: records since session 5 do).

    Split: the full grid's held-out cases (fixed seed :data:`grid.SPLIT_SEED`) that are present; a
    partial set without any of them holds out round(n/5) (at least 1) of its own cases with the
    same seed, and says so in ``split['rule']``."""
    order = {c[0]: i for i, c in enumerate(grid.grid_cases(levels))}
    done = sorted((r for r in records.values() if r.get("status") == "done"),
                  key=lambda r: order.get(r["case_id"], len(order)))
    if not done:
        raise ValueError("no finished Navier-Stokes cases to build a data set from")
    if averaging not in AVERAGING:
        raise ValueError(f"averaging = {averaging!r} is unknown; allowed: {', '.join(AVERAGING)}")
    keys, averaging_text = AVERAGING[averaging]
    res = [rec_mod.flat_results(r) for r in done]
    # the power coefficients of the paper's window: recorded since session 5 (cfd.reader.summarise);
    # used when every finished case has them
    keys = {o: (k if k or not all(isinstance(x.get(f"{o}_{averaging.replace('-', '_')}"), (int, float))
                                  for x in res) else f"{o}_{averaging.replace('-', '_')}")
            for o, k in keys.items()}
    for r, x in zip(done, res):
        for o, key in keys.items():
            v = x.get(key) if key else 0.0
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"NS case {r['case_id']}: results has no finite {key} = {v!r}, needed for "
                                 f"{o} with averaging = {averaging!r}")
        missing = [n for n in grid.INPUT_NAMES if n not in r["point"]]
        if missing:
            raise ValueError(f"NS case {r['case_id']}: its point lacks {missing} (not a grid record)")
    ids = [r["case_id"] for r in done]
    prov = {
        "status": ["done"] * len(done),
        "solver": [r["solver"].get("name", "") for r in done],
        "solver_version": [r["solver"].get("version", "") for r in done],
        "level": [r["settings"]["level"] for r in done],
        "cells": [_fmt(x.get("cells")) for x in res],
        "time_steps": [_fmt(x.get("n_steps")) for x in res],
        "steps_per_period": [_fmt(x.get("steps_per_period")) for x in res],
        "n_periods": [_fmt(x.get("n_periods")) for x in res],
        "periods_averaged": [f"2-{x.get('n_periods')}" if averaging == "periods-2-n" else "1-2" for x in res],
        "cycle_change_CL": [_fmt(x.get("cycle_change_CL")) for x in res],
        "CL_first_two_periods": [_fmt(x.get("CL_first_two_periods")) for x in res],
        "reduced_frequency_actual": [_fmt(x.get("reduced_frequency_actual")) for x in res],
        "meshed_area_over_S": [_fmt(x.get("meshed_area_over_S")) for x in res],
        "n_procs": [_fmt(x.get("n_procs")) for x in res],
        "wall_s": [_fmt(x.get("wall_s")) for x in res],
        "case_dir": [r.get("case_dir", "") for r in done],
    }
    levels_used = sorted({p for p in prov["level"]})
    settings = done[0]["settings"]
    ds = Dataset(
        name=name,
        inputs={n: np.array([float(r["point"][n]) for r in done]) for n in grid.INPUT_NAMES},
        outputs={o: np.array([float(x[keys[o]]) for x in res]) for o in OUTPUTS if keys[o]},
        case_ids=ids,
        source={
            "kind": "3D incompressible laminar Navier-Stokes (OpenFOAM pimpleFoam, moving mesh)",
            "fidelity": "high",
            "label": f"Navier-Stokes (OpenFOAM, {'/'.join(levels_used)} mesh; high fidelity)"
                     + ("" if averaging == "periods-2-n" else f" [{averaging} means]"),
            "solver": "OpenFOAM " + (prov["solver_version"][0] or "(version unknown)") + " pimpleFoam via marsflap.solver",
            "resolution": {"levels": levels_used, "n_periods": settings["n_periods"],
                           "max_courant": settings["max_courant"],
                           "steps_per_period": settings["steps_per_period"],
                           "chosen_by": "runs/results/resolution_study/summary.json"},
            "kinematics": {"k_convention": "paper", "kappa": waveforms.KAPPA_DEFAULT,
                           "delta": waveforms.DELTA_DEFAULT,
                           "pitch_amplitude_deg": math.degrees(waveforms.PITCH_AMPLITUDE_DEFAULT),
                           "mapping": "eq. 8-11, 13-14 of Pohly et al. 2021 (mars-paper atmosphere, "
                                      "M_max 0.1), marsflap.campaign.designs.grid_design_values"},
            "averaging": averaging_text,
            "averaging_window": averaging,
            "grid": {"levels": levels, "domain": grid.TRAINING_DOMAIN},
            "complete": len(done) == levels ** 3,
            "n_grid_cases": levels ** 3,
            "not_available": {"CD": "the verification solver does not reduce the in-stroke force "
                                    "to a drag coefficient",
                              **{o: f"not recorded for the {averaging} window" for o in OUTPUTS if not keys[o]}},
        },
        provenance=prov,
    )
    full_test = full_grid_split(levels)
    present = [c for c in full_test if c in set(ids)]
    if present:
        ds.split = {"seed": grid.SPLIT_SEED, "test_case_ids": present,
                    "rule": "held-out cases of the full 5x5x5 grid (fixed seed) that are present"}
    else:
        n_test = max(1, round(len(ids) * grid.N_TEST / N_GRID))
        ds.make_split(n_test, grid.SPLIT_SEED)
        ds.split["rule"] = ("partial set holds none of the full grid's held-out cases: "
                            f"{n_test} of its own cases held out with the same seed")
    return ds


def write_dataset(results_dir, levels=grid.LEVELS):
    """Rebuild ``navier_stokes.csv/.json`` and ``status.json`` in ``results_dir`` from its per-case
    records; returns the data set (None while no case has finished)."""
    results_dir = Path(results_dir)
    records = load_records(results_dir)
    failed = {k: v.get("error") or "" for k, v in records.items() if v["status"] != "done"}
    done = [v for v in records.values() if v["status"] == "done"]
    status = {"n_grid_cases": levels ** 3, "n_done": len(done), "n_failed": len(failed),
              "failed": failed,
              "case_wall_s": {v["case_id"]: v["cost"].get("wall_s") for v in done},
              "updated": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    results_dir.mkdir(parents=True, exist_ok=True)
    (results_dir / "status.json").write_text(json.dumps(status, indent=1) + "\n")
    if not done:
        return None
    ds = dataset_from_records(records, levels=levels)
    ds.save(results_dir)
    return ds


def run_ns_database(results_dir, cases_dir, level="medium", n_periods=4, n_procs=2,
                    limit=None, order="interleaved", levels=grid.LEVELS, retry_failed=False,
                    wall_time_limit=3600.0, stop_at=None, on_case=None, progress=True,
                    case_ids=None, executor="serial", **executor_options):
    """Run (or resume) the NS training campaign; returns a summary dict.

    ``results_dir``: the committed per-case records and data set; ``cases_dir``: the OpenFOAM case
    directories (big; keep out of git).  ``limit``: at most that many cases to *run* this call
    (finished ones are read back and do not count).  ``stop_at``: a ``time.time()`` after which no
    new case is started.  ``on_case(record)``: called after each case that ran (e.g. git commit).
    ``case_ids``: restrict to these grid cases (tests).  Failed cases are not retried unless
    ``retry_failed``.  ``executor``: 'serial', 'mpi' or 'dask' (:func:`.batch.make_executor`)."""
    if level not in LEVELS:
        raise ValueError(f"level {level!r} is unknown; allowed: {', '.join(LEVELS)}")
    settings = RunSettings(level=level, n_periods=n_periods)
    settings.check()
    results_dir = Path(results_dir).resolve()
    batch = grid_batch(order, levels, case_ids)

    def after(case_id, rec):
        write_dataset(results_dir, levels)
        if on_case is not None:
            on_case(rec)

    _, s = run_batch(batch, settings, cases_dir, results_dir / "cases", executor=executor,
                     n_procs=n_procs, wall_time_limit=wall_time_limit, retry_failed=retry_failed,
                     limit=limit, stop_at=stop_at, on_record=after, progress=progress,
                     desc=f"NS cases ({level})", **executor_options)
    if s["ran"] == 0:
        write_dataset(results_dir, levels)
    summary = {**s, "to_run": s["pending"] if limit is None else min(limit, s["pending"]),
               "level": level, "n_periods": n_periods}
    summary["dataset_cases"] = sum(r["status"] == "done" for r in load_records(results_dir).values())
    return summary
