"""The five-input NS campaign over (AR, k, Re, A, delta) (issue 22, item 1), resumable step by step:
the commands of ``runs/ns_kinematics_campaign.py`` (which gives the locations and the git commits).

Steps (``marsflap.campaign.kinematics_plan``, ``.kinematics_fit``, ``.adaptive_sampling``):

* ``plan``: write ``runs/results/ns_kinematics/plan.json``: 64 scrambled-Sobol start cases, 24 held-out cases
  inside the design limits, and the two mesh-correction ladders (medium/baseline/fine at the box centre with
  (A, delta) = (30 deg, 1) and (60 deg, 3)).  Refused when a plan exists (``--force`` with no records yet).
* ``run``: the pending cases through ``run_batch`` at the v3 settings (the default ``RunSettings``: medium mesh,
  4 periods, maxCo 1), one committed record per case (``--commit``) under ``cases/``, then the ladders under
  ``ladders/<study>/cases/`` and, once they are complete, ``correction_transfer.{json,md}``.
* ``fit``: the five-input ensembles on the finished cases (+ the 125 v2 grid records as the A = 45 deg,
  delta = 2 slice unless ``--no-v2-slice``), medium x the v3 mesh correction r(AR, k, Re) as the v3 data, in
  mode ``ns`` and, for the multi-fidelity comparison, ``qs-ratio`` (NS / quasi-steady); held-out eq. 7 errors
  into ``learning_curve.{json,csv}``; models under ``out/ns_kinematics/models``.
* ``phase``: the five-input phase model (POD of the C_L, C_M histories + score networks, A in rad) on the same
  records and split, its held-out history metrics into ``phase_fit.json`` (``auto`` runs it once the stopping
  test is met), so that eq. 16-18 works with the new inputs.
* ``export``: the latest ``ns`` fit and the phase model as a model directory with A in rad
  (:mod:`.kinematics_export`), usable by path as ``surrogate=`` of sizing and power; ``--install`` registers
  it as 'navier-stokes-kinematics', refused until the stopping test is met.
* ``next``: the next batch into the plan, half adaptive (ensemble disagreement x relevance), half
  space-filling inside the design limits (``--space-filling``), a minimum distance between all.
* ``status``: budget, cases, machine hours, the learning curve, the stopping test, the transfer check.
* ``cv``: K-fold cross-validation of the networks' size and weight decay on the training cases (held-out
  cases excluded) into ``cv.json``; the fits after it use the best settings per output.
* ``auto``: plan (if none) -> run -> fit -> (ns meets the stop test, or budget spent? stop) -> next -> run
  ..., the one resumable command of the campaign.

Usage: python runs/ns_kinematics_campaign.py auto --commit --stop-at HH:MM [--n-procs 2] [--batch-size 16]
       python runs/ns_kinematics_campaign.py {plan,run,fit,cv,phase,export,next,status} [options]
"""

import argparse
import json
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

from marsflap.campaign import adaptive_sampling as ads
from marsflap.campaign import kinematics_export as kx
from marsflap.campaign import kinematics_fit as kf
from marsflap.campaign import kinematics_plan as kp
from marsflap.campaign import records as rec_mod
from marsflap.campaign.batch import parse_stop_at, run_batch


@dataclass
class Locations:
    """Where the campaign keeps its records (committed), its case directories and models (not), the v2
    records (the A 45 deg / delta 2 slice), the v3 mesh correction and the reference ladders."""
    results: Path
    out: Path
    v2_records: Path
    correction: Path
    reference_ladders: Path


#: the modes whose fit ``export --install`` registers (the registered models carry no quasi-steady factor),
#: so the ones whose stopping test ends ``auto``
INSTALLABLE_MODES = ("ns", "ns-gp")


def paths(where):
    """The campaign's files and folders under ``where`` (:class:`Locations`)."""
    w = where
    return {"plan": w.results / "plan.json", "cases": w.results / "cases", "ladders": w.results / "ladders",
            "curve": w.results / "learning_curve.json", "fit": w.results / "fit_summary.json", "cv": w.results / "cv.json",
            "transfer": w.results / "correction_transfer.json", "phase_fit": w.results / "phase_fit.json",
            "models": w.out / "models", "runs": w.out / "cases"}


def _commit(a, items, msg):
    if a.commit and a.commit_fn is not None:
        a.commit_fn(items, msg)


def cmd_plan(a):
    p = paths(a.where)
    if p["plan"].exists() and not a.force:
        print(f"{p['plan']} exists: the campaign resumes from it (--force rewrites it while no case has run)")
        return kp.read_plan(p["plan"])
    if a.force and rec_mod.read_records(p["cases"]):
        raise SystemExit(f"--force refused: {p['cases']} already holds records of this plan")
    plan = kp.make_plan(n_start=a.n_start, n_test=a.n_test, seed=a.seed)
    kp.write_plan(p["plan"], plan)
    print(f"plan: {a.n_start} start + {a.n_test} held-out cases + {len(plan['ladders'])} ladders; "
          f"{kp.budget_used(plan)} of {ads.BUDGET} NS cases")
    _commit(a, [p["plan"]], f"NS kinematics campaign: plan ({kp.budget_used(plan)} of {ads.BUDGET} cases)")
    return plan


def cmd_run(a, plan=None):
    p = paths(a.where)
    plan = plan or kp.read_plan(p["plan"])
    settings = kp.run_settings(plan)
    stop_at = parse_stop_at(a.stop_at)
    roles = a.roles.split(",")
    summaries = {}

    def on_record(where):
        def after(case_id, rec):
            cl = rec["means"]["periods-2-n"].get("CL")
            msg = (f"NS kinematics: {where} {case_id} ({rec['status']}"
                   + (f", CL {cl:.4f}, {rec['cost'].get('wall_s', 0):.0f} s" if rec["status"] == "done" else "") + ")")
            print(msg, flush=True)
            _commit(a, [p["cases"] if where == "case" else p["ladders"]], msg)
        return after

    cases = kp.plan_cases(plan, [r for r in roles if r in kp.ROLES])
    if cases:
        _, summaries["cases"] = run_batch(cases, settings, p["runs"], p["cases"], n_procs=a.n_procs,
                                          limit=a.limit, stop_at=stop_at, retry_failed=a.retry_failed,
                                          on_record=on_record("case"), progress=not a.no_progress,
                                          desc="NS kinematics cases")
    if "ladder" in roles:
        for study, lcases in kp.ladder_batches(plan):
            _, summaries[study] = run_batch(lcases, None, p["runs"], p["ladders"] / study / "cases",
                                            n_procs=a.n_procs, stop_at=stop_at, retry_failed=a.retry_failed,
                                            on_record=on_record("ladder"), progress=not a.no_progress,
                                            desc=f"ladder {study}")
        write_transfer(a, plan)
    return summaries


def write_transfer(a, plan):
    p = paths(a.where)
    try:
        out = kf.correction_transfer(p["ladders"], a.where.reference_ladders, kp.LADDER_REFERENCE,
                                     levels=tuple(plan["ladders"][0]["levels"]) if plan["ladders"] else (),
                                     correction=a.where.correction if a.where.correction.exists() else None)
    except (ValueError, OSError) as exc:
        print(f"correction transfer not assessed: {exc}")
        return None
    if not out["ladders"]:
        return None
    p["transfer"].write_text(json.dumps(out, indent=1) + "\n")
    p["transfer"].with_suffix(".md").write_text(kf.correction_transfer_markdown(out))
    _commit(a, [p["transfer"], p["transfer"].with_suffix(".md")], "NS kinematics: mesh-correction transfer check")
    return out


def _fit_inputs(a, plan):
    """The records a fit uses (the campaign's cases, and the v2 slice unless ``--no-v2-slice``), the number
    of v2 slice records, the held-out case ids and the mesh correction (a path or None)."""
    records = rec_mod.read_records(paths(a.where)["cases"])
    if getattr(a, "upto_batch", None) is not None:   # the cases planned up to that batch: a past curve point
        batch = {c["case_id"]: c["batch"] for c in plan["cases"]}
        records = {k: r for k, r in records.items() if batch.get(k, 0) <= a.upto_batch}
    n_slice = 0
    v2 = a.where.v2_records
    if not a.no_v2_slice and v2.is_dir():
        slice_recs = rec_mod.read_records(v2)
        n_slice = sum(r["status"] == "done" for r in slice_recs.values())
        records = {**slice_recs, **records}
    test_ids = [c["case_id"] for c in plan["cases"] if c["role"] == "test"]
    correction = (None if a.correction == "none" else
                  Path(a.correction) if a.correction else a.where.correction)
    return records, n_slice, test_ids, correction


def build_dataset(a, plan):
    records, n_slice, test_ids, correction = _fit_inputs(a, plan)
    ds = kf.campaign_dataset(records, test_ids, correction=correction)
    return ds, n_slice, sum(r["status"] == "done" for r in records.values()) - n_slice


def cmd_phase(a, plan=None):
    """The five-input phase model on the finished cases (the means' inputs and split; A in rad), its held-out
    history metrics into ``phase_fit.json``."""
    p = paths(a.where)
    plan = plan or kp.read_plan(p["plan"])
    records, n_slice, test_ids, correction = _fit_inputs(a, plan)
    ds = kf.campaign_phase_dataset(records, test_ids, correction=correction)
    t0 = time.time()
    model, metrics = kf.fit_phase(ds, p["models"] / "phase", n_members=a.members, adam_steps=a.adam_steps,
                                  lbfgs_steps=a.lbfgs_steps)
    n_test = len(ds.split["test_case_ids"])
    out = {"n_cases": ds.n_cases, "n_slice": n_slice, "n_test": n_test, "modes": int(model.modes.shape[0]),
           "fit_s": time.time() - t0, "metrics_test": metrics,
           "recorded": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    p["phase_fit"].write_text(json.dumps(out, indent=1) + "\n")
    cl, cpf, cpp = (metrics["CL_mean_eq7"], metrics["CP_aero_flap_from_histories_eq7"],
                    metrics["CP_aero_pitch_from_histories_eq7"])
    msg = (f"NS kinematics: phase model on {ds.n_cases - n_test} cases ({n_slice} of the v2 slice), {n_test} held out, "
           f"{out['modes']} modes: <CL> max {cl['max_percent']:.2f} %, C_P,flap max {cpf['max_percent']:.2f} %, "
           f"C_P,pitch max {cpp['max_percent']:.2f} % (from the histories)")
    print(msg, flush=True)
    _commit(a, [p["phase_fit"]], msg)
    return out


def cmd_fit(a, plan=None):
    p = paths(a.where)
    plan = plan or kp.read_plan(p["plan"])
    ds, n_slice, n_run = build_dataset(a, plan)
    if a.upto_batch is None:
        ds.save(a.where.results / "dataset")
    n_test = len(ds.split["test_case_ids"])
    results = {}
    chosen = fit_settings(p["cv"])
    for mode in a.modes.split(","):
        t0 = time.time()
        model = kf.fit(ds, mode, n_members=a.members, seed=0, adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps,
                       settings=chosen.get(mode))
        if a.upto_batch is None:
            model.save(p["models"])
        metrics, test_std = kf.evaluate(model, ds)
        met, reasons = ads.stop_test(metrics)
        slice_check = kf.paper_slice_check(model)
        row = ads.learning_curve_row(mode, ds.n_cases - n_test - n_slice, n_slice, n_test, n_run, metrics, test_std,
                                     time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), slice_check)
        ads.write_learning_curve(p["curve"], row)
        results[mode] = {"metrics": metrics, "stop_met": met, "not_met": reasons, "fit_s": time.time() - t0,
                         "data_hash": model.info["data_hash"], "paper_slice": slice_check,
                         "settings": model.info["settings"],
                         "settings_from": "cross-validation (cv.json)" if chosen.get(mode) else "defaults"}
        print(f"fit {mode}: {ds.n_cases - n_test} training cases ({n_slice} of the v2 slice), {n_test} held out: "
              + ", ".join(f"{o} max {m['max_percent']:.2f} % mean {m['mean_percent']:.2f} %" for o, m in metrics.items())
              + ("  -> STOP test met" if met else f"  ({'; '.join(reasons)})"), flush=True)
        print(f"  at A 45 deg / delta 2 against {slice_check['reference']}: " + ", ".join(
            f"{o} max {c['max_percent']:.2f} % mean {c['mean_percent']:.2f} %" for o, c in slice_check["outputs"].items()),
            flush=True)
    if a.upto_batch is None:
        p["fit"].write_text(json.dumps({"n_cases": ds.n_cases, "n_slice": n_slice, "modes": results}, indent=1) + "\n")
    _commit(a, [p["curve"], p["curve"].with_suffix(".csv"), p["fit"], a.where.results / "dataset"],
            f"NS kinematics: fit on {ds.n_cases - n_test} cases, " + ", ".join(
                f"{m} CL max {r['metrics']['CL']['max_percent']:.2f} %" for m, r in results.items()))
    return results


def fit_settings(cv_path):
    """{mode: {output: settings}} chosen by the last ``cv`` step (``cv.json``), or {} before one ran."""
    if not Path(cv_path).exists():
        return {}
    cv = json.loads(Path(cv_path).read_text())
    return {mode: r["best"] for mode, r in cv["modes"].items()}


def cmd_cv(a, plan=None):
    """K-fold cross-validation of the networks' settings on the training cases (held-out cases excluded;
    :func:`marsflap.campaign.kinematics_fit.cross_validate`) per mode, into ``cv.json``; later fits use the
    best settings per output."""
    p = paths(a.where)
    plan = plan or kp.read_plan(p["plan"])
    ds, n_slice, _ = build_dataset(a, plan)
    out = {"data_hash": ds.manifest()["data_hash"], "n_slice": n_slice, "modes": {}}
    for mode in [m for m in a.modes.split(",") if m != "ns-gp"]:     # a GP's settings are its likelihood's
        t0 = time.time()
        r = kf.cross_validate(ds, mode, n_folds=a.cv_folds, n_members=a.cv_members, adam_steps=a.adam_steps,
                              lbfgs_steps=a.lbfgs_steps, progress=None if a.no_progress else print)
        r["cv_s"] = time.time() - t0
        out["modes"][mode] = r
        for row in r["results"]:
            print(f"cv {mode} {row['settings']}: " + ", ".join(
                f"{o} mean {m['mean_percent']:.2f} % max {m['max_percent']:.2f} %" for o, m in row["metrics"].items()),
                flush=True)
        print(f"cv {mode}: best per output {r['best']} ({r['cv_s']:.0f} s)", flush=True)
    out["recorded"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    p["cv"].write_text(json.dumps(out, indent=1) + "\n")
    _commit(a, [p["cv"]], "NS kinematics: cross-validation of the network settings on "
            f"{next(iter(out['modes'].values()))['n_cases']} training cases")
    return out


def cmd_export(a):
    """The latest fit of ``--mode`` (ns or ns-gp) and the phase model as a model directory with A in rad (``--to``,
    default ``out/ns_kinematics/model``), or with ``--install`` as the registered 'navier-stokes-kinematics'
    (only once the stopping test is met)."""
    from marsflap.surrogate.registry import OPTIONAL_MODELS
    p = paths(a.where)
    if a.mode not in INSTALLABLE_MODES:
        raise SystemExit(f"export: --mode {a.mode} cannot be exported (a model directory carries no quasi-steady "
                         f"factor); allowed: {', '.join(INSTALLABLE_MODES)}")
    curve = [r for r in ads.read_learning_curve(p["curve"]) if r["mode"] == a.mode]
    if not curve:
        raise SystemExit(f"export: no '{a.mode}' fit on record yet; run the fit step first")
    latest = max(curve, key=lambda r: r["n_train"])
    to = OPTIONAL_MODELS["navier-stokes-kinematics"] if a.install else Path(a.to or a.where.out / "model")
    try:
        labels = kx.export_model(p["models"], to, latest, require_stop=a.install, mode=a.mode)
    except ValueError as exc:
        raise SystemExit(str(exc)) from None
    print(f"exported to {to}: {labels['CL']}")
    if a.install:
        _commit(a, [to], "NS kinematics: install navier-stokes-kinematics (" + labels["CL"] + ")")
    return to


def cmd_next(a, plan=None):
    p = paths(a.where)
    plan = plan or kp.read_plan(p["plan"])
    left = plan["budget"] - kp.budget_used(plan)
    if left <= 0:
        print(f"budget spent: {kp.budget_used(plan)} of {plan['budget']} NS cases planned; no next batch")
        return []
    ds, _, _ = build_dataset(a, plan)
    try:
        model = kf.KinematicsModel.load(p["models"], a.mode)
        if model.info.get("data_hash") != ds.manifest()["data_hash"]:
            raise ValueError("fitted on other cases")
    except (OSError, ValueError, KeyError) as exc:
        print(f"refitting mode {a.mode} ({exc})", flush=True)
        model = kf.fit(ds, a.mode, n_members=a.members, adam_steps=a.adam_steps, lbfgs_steps=a.lbfgs_steps)
        model.save(p["models"])
    existing = ads.point_matrix([c["point"] for c in plan["cases"]])
    batch = 1 + max(c["batch"] for c in plan["cases"])
    points, why = ads.propose_batch(lambda x: model.predict(x, relative=True), existing, min(a.batch_size, left),
                                    seed=plan["seed"] + 1000 + batch, n_candidates=a.n_candidates,
                                    min_distance=a.min_distance, limits=plan.get("limits"),
                                    space_filling=a.space_filling)
    ids = kp.add_batch(plan, points, why)
    kp.write_plan(p["plan"], plan)
    print(f"next: batch {batch}, {len(ids)} cases; {kp.budget_used(plan)} of {plan['budget']} planned")
    _commit(a, [p["plan"]], f"NS kinematics: adaptive batch {batch} ({len(ids)} cases)")
    return ids


def campaign_status(plan, where):
    p = paths(where)
    recs = rec_mod.read_records(p["cases"])
    ladder_recs = [r for d in sorted(p["ladders"].glob("*/cases")) for r in rec_mod.read_records(d).values()]
    roles = {}
    for c in plan["cases"]:
        r = recs.get(c["case_id"])
        row = roles.setdefault(c["role"], {"planned": 0, "done": 0, "failed": 0})
        row["planned"] += 1
        row["done"] += bool(r and r["status"] == "done")
        row["failed"] += bool(r and r["status"] == "failed")
    roles["ladder"] = {"planned": sum(len(lad["levels"]) for lad in plan["ladders"]),
                       "done": sum(r["status"] == "done" for r in ladder_recs),
                       "failed": sum(r["status"] == "failed" for r in ladder_recs)}
    walls = [r["cost"]["wall_s"] for r in [*recs.values(), *ladder_recs] if r["status"] == "done" and r["cost"].get("wall_s")]
    curve = ads.read_learning_curve(p["curve"])
    latest = {}
    for r in curve:                          # per mode, the fit on the most cases
        if r["mode"] not in latest or r["n_train"] >= latest[r["mode"]]["n_train"]:
            latest[r["mode"]] = r
    return {"budget": plan["budget"], "planned": kp.budget_used(plan), "roles": roles,
            "hours": sum(walls) / 3600.0, "median_case_s": statistics.median(walls) if walls else None,
            "learning_curve": curve, "latest": latest,
            "stop_met": any(latest.get(m, {}).get("stop_met") for m in INSTALLABLE_MODES),
            "transfer": json.loads(p["transfer"].read_text()) if p["transfer"].exists() else None}


def cmd_status(a):
    s = campaign_status(kp.read_plan(paths(a.where)["plan"]), a.where)
    print(f"budget: {s['planned']} of {s['budget']} NS cases planned; {s['hours']:.2f} machine hours, median case "
          + (f"{s['median_case_s']:.0f} s" if s["median_case_s"] else "-"))
    for role, r in s["roles"].items():
        print(f"  {role}: {r['done']} done, {r['failed']} failed, {r['planned']} planned")
    print("learning curve (held-out eq. 7 %, CL max/mean, C_P max):")
    for r in s["learning_curve"]:
        print(f"  {r['mode']:8s} n_train {r['n_train']:4d} (campaign {r['n_campaign_train']}) n_test {r['n_test']:3d}: "
              f"CL {r['CL_max']:.2f}/{r['CL_mean']:.2f}, CPf {r['CP_aero_flap_max']:.2f}, CPp {r['CP_aero_pitch_max']:.2f}"
              + ("  STOP met" if r["stop_met"] else ""))
    if s["transfer"]:
        print("correction transfer: " + ", ".join(f"{lad['study']}: {lad['transfers']}" for lad in s["transfer"]["ladders"]))
    return s


def cmd_auto(a):
    plan = cmd_plan(a)
    stop_at = parse_stop_at(a.stop_at)
    while True:
        plan = kp.read_plan(paths(a.where)["plan"])
        summaries = cmd_run(a, plan)
        if any(s["not_run"] for s in summaries.values()) or (stop_at and time.time() > stop_at):
            print("stop time reached: the campaign resumes from its records with the same command")
            return 0
        results = cmd_fit(a, plan)
        met = [m for m, r in results.items() if r["stop_met"]]
        if set(met) & set(INSTALLABLE_MODES):                   # only those fits can be exported
            print(f"stopping test met by {', '.join(met)}; the phase model follows")
            cmd_phase(a, plan)
            return 0
        if met:
            print(f"stopping test met by {', '.join(met)}, not by {' or '.join(INSTALLABLE_MODES)} (the ones "
                  "export installs): the campaign goes on")
        if not cmd_next(a, plan):
            print("no next batch (budget spent, or no candidate far enough from the planned cases) "
                  "without meeting the stopping test")
            return 0


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("step", choices=("plan", "run", "fit", "cv", "phase", "export", "next", "status", "auto"))
    ap.add_argument("--commit", action="store_true", help="git-commit records, plan and curve as they land")
    ap.add_argument("--n-start", type=int, default=kp.N_START)
    ap.add_argument("--n-test", type=int, default=kp.N_TEST)
    ap.add_argument("--seed", type=int, default=kp.SEED)
    ap.add_argument("--force", action="store_true", help="plan: rewrite the plan (only while no case has run)")
    ap.add_argument("--roles", default="train,test,ladder", help="run: which cases (train, test, ladder)")
    ap.add_argument("--n-procs", type=int, default=2)
    ap.add_argument("--limit", type=int, default=None, help="run: at most this many train/test cases this call")
    ap.add_argument("--stop-at", default=None, help="HH:MM (UTC): start no new case after it")
    ap.add_argument("--retry-failed", action="store_true")
    ap.add_argument("--modes", default=",".join(kf.MODES), help=f"fit: modes to fit ({', '.join(kf.MODES)})")
    ap.add_argument("--mode", default="ns", choices=kf.MODES,
                    help="next: whose disagreement picks the batch; export: whose fit (ns or ns-gp)")
    ap.add_argument("--members", type=int, default=5)
    ap.add_argument("--adam-steps", type=int, default=1500)
    ap.add_argument("--lbfgs-steps", type=int, default=300)
    ap.add_argument("--no-v2-slice", action="store_true", help="fit: leave out the 125 v2 records (A 45 deg, delta 2)")
    ap.add_argument("--correction", default=None, help="fit: mesh correction.json (default: the v3 one), or 'none'")
    ap.add_argument("--upto-batch", type=int, default=None, help="fit: only the cases of batches <= this (the "
                    "learning curve after the fact; no model or fit summary is written)")
    ap.add_argument("--cv-folds", type=int, default=4, help="cv: folds of the training cases")
    ap.add_argument("--cv-members", type=int, default=2, help="cv: ensemble members per fold fit")
    ap.add_argument("--batch-size", type=int, default=16)
    ap.add_argument("--n-candidates", type=int, default=4096)
    ap.add_argument("--min-distance", type=float, default=ads.MIN_DISTANCE)
    ap.add_argument("--space-filling", type=float, default=ads.SPACE_FILLING_FRACTION,
                    help="next: share of a batch picked space-filling inside the design limits (0-1)")
    ap.add_argument("--to", default=None, help="export: the model directory to write (default out/ns_kinematics/model)")
    ap.add_argument("--install", action="store_true",
                    help="export: install as the registered 'navier-stokes-kinematics' (stopping test met only)")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    bad = [m for m in a.modes.split(",") if m not in kf.MODES] + [r for r in a.roles.split(",")
                                                                  if r not in (*kp.ROLES, "ladder")]
    if bad:
        ap.error(f"unknown mode or role {bad[0]!r}; modes: {', '.join(kf.MODES)}; roles: train, test, ladder")
    if a.n_procs < 1 or a.batch_size < 1:
        ap.error("--n-procs and --batch-size must be at least 1")
    try:
        parse_stop_at(a.stop_at)
    except ValueError as exc:
        ap.error(str(exc))
    return a


def main(argv, where, commit=None):
    """Run one step (``argv`` as the script's command line) with the campaign at ``where``
    (:class:`Locations`); ``commit(items, message)`` commits records as they land (with ``--commit``)."""
    a = parse_args(argv)
    a.where, a.commit_fn = where, commit
    steps = {"plan": cmd_plan, "run": cmd_run, "fit": cmd_fit, "cv": cmd_cv, "phase": cmd_phase, "export": cmd_export,
             "next": cmd_next, "status": cmd_status, "auto": cmd_auto}
    steps[a.step](a)
    return 0

