"""The one versioned record of a Navier-Stokes case (schema version 2), and its reader.

Every NS batch (training grid, Fig. 6 verification, Dask DOE, resolution study) keeps one small
JSON per case in this schema, written by :func:`write_record` (atomic, strict JSON without NaN)
and read by :func:`read_record`, which validates it and names the file in any error.  Fields:

* ``schema_version`` (2), ``case_id`` (the record's name), ``status`` ('done', 'failed',
  'not_run'), ``error`` (None when done), ``case_dir`` (name of the OpenFOAM case directory);
* ``design``: :meth:`marsflap.cfd.design.FlappingDesign.to_dict` of the case (None only for a
  record migrated from a resolution-study record, which did not keep it); ``point``: the campaign's
  coordinates of the case (grid: aspect_ratio, reduced_frequency, Re; sized design: its inputs and
  the surrogate's CL) -- free-form numbers;
* ``settings``: :meth:`marsflap.cfd.settings.RunSettings.to_dict`;
* ``solver``: {name, version} provenance (OpenFOAM version from the pimpleFoam log);
* ``means``: cycle means per averaging window (:data:`WINDOWS`): 'periods-2-n' (periods 2..n,
  marsflap's window) and 'first-two-periods' (the paper's eq. 2, start-up included; <CL>, and since
  session 5 also the two C_P, records written before hold only <CL> there); ``windows_s``: the averaging window [t0, t1] in s of each (the solver's for
  'periods-2-n', [0, min(2, n) T] for 'first-two-periods');
* ``per_period``: per-period means ({'CL': [...]}, and 'CP_aero_flap', 'CP_aero_pitch' in newer records);
* ``flow``: case quantities (Re, aspect_ratio, reduced_frequency_actual, n_periods, period_s,
  cycle_change_CL, meshed_area_over_S, ...); ``cost``: wall_s, mesh_s, solve_s, cells, n_procs,
  n_steps, steps_per_period; ``extra``: any other solver result (kept, not interpreted);
* ``resolution`` (optional): the grid convergence of the case's (AR, k, Re) point where a resolution
  study ran it at three or more mesh levels: {'source': the study folder, 'note', 'triples': [{levels,
  quantity, values (finest first), p_observed, converges, phi_ext, GCI_fine}]} (``runs/box_convergence.py
  --attach-to``);
* ``recorded`` (UTC time), ``migrated_from`` (legacy format name, only for migrated records).

:func:`flat_results` gives back the solver's flat results dict
(:func:`marsflap.cfd.reader.summarise` keys) exactly, so a record loses nothing.  The legacy
formats (schema version 0: the NS database's ``cases/<id>.json``, Fig. 6's ``<case_dir>.json`` and the
resolution study's ``cases/<study>_<level>_...json``) are read too and converted on the fly
(:func:`from_legacy`); ``runs/migrate_ns_records.py`` rewrites them on disk.
"""

from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

from marsflap.cfd.design import design_from_sized_dict
from marsflap.cfd.reader import solver_version

SCHEMA_VERSION = 2
STATUSES = ("done", "failed", "not_run")
SOLVER_NAME = "OpenFOAM pimpleFoam (laminar, moving mesh), marsflap.solver"
#: averaging windows: name -> description
WINDOWS = {
    "periods-2-n": "cycle means over periods 2..n (the first period carries the start-up)",
    "first-two-periods": "cycle means over the first two periods, start-up included "
                         "(Pohly et al. 2021, eq. 2)",
}
#: flat solver result key -> (section, name) in a record
_LAYOUT = {
    "CL_mean": ("means/periods-2-n", "CL"), "L_mean": ("means/periods-2-n", "L"),
    "lift_to_weight": ("means/periods-2-n", "lift_to_weight"),
    "M_flap_mean": ("means/periods-2-n", "M_flap"), "M_pitch_mean": ("means/periods-2-n", "M_pitch"),
    "P_aero_flap_mean": ("means/periods-2-n", "P_aero_flap"),
    "P_aero_pitch_mean": ("means/periods-2-n", "P_aero_pitch"),
    "P_aero_mean": ("means/periods-2-n", "P_aero"),
    "CP_aero_flap": ("means/periods-2-n", "CP_aero_flap"),
    "CP_aero_pitch": ("means/periods-2-n", "CP_aero_pitch"),
    "CP_aero": ("means/periods-2-n", "CP_aero"),
    "CL_first_two_periods": ("means/first-two-periods", "CL"),
    "CP_aero_flap_first_two_periods": ("means/first-two-periods", "CP_aero_flap"),
    "CP_aero_pitch_first_two_periods": ("means/first-two-periods", "CP_aero_pitch"),
    "CP_aero_flap_per_period": ("per_period", "CP_aero_flap"),
    "CP_aero_pitch_per_period": ("per_period", "CP_aero_pitch"),
    "averaging_window_s": ("windows_s", "periods-2-n"),
    "CL_per_period": ("per_period", "CL"),
    **{k: ("flow", k) for k in ("Re", "aspect_ratio", "reduced_frequency_actual", "n_periods",
                                "period_s", "cycle_change_CL", "meshed_area_over_S",
                                "dynamic_pressure_area", "periods_converged", "identity")},
    **{k: ("cost", k) for k in ("wall_s", "mesh_s", "solve_s", "cells", "n_procs", "n_steps",
                                "steps_per_period")},
    # phase-binned C_L, C_D, C_M_flap, C_M_pitch over the averaged periods (cfd.reader.phase_binned);
    # an optional section: records written before it existed have none
    "phase_histories": ("histories", "phase_binned"),
}
_SECTIONS = ("means", "windows_s", "per_period", "flow", "cost", "extra")
REQUIRED = ("schema_version", "case_id", "status", "error", "case_dir", "design", "point",
            "settings", "solver", "means", "windows_s", "per_period", "flow", "cost", "extra",
            "recorded")


class RecordError(ValueError):
    """A case record that is not valid; the message names the file."""


def _now():
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


def make_record(case_id, design, settings, case_dir, results=None, error=None, status=None,
                point=None, solver_ver=None, recorded=None):
    """A schema-2 record of one case.  ``design``: FlappingDesign or its dict (or None, migration
    only); ``settings``: RunSettings or its dict; ``results``: the solver's flat results dict
    (None for a failed or not-run case, then ``error`` says why)."""
    if status is None:
        status = "done" if results is not None else "failed"
    rec = {"schema_version": SCHEMA_VERSION, "case_id": str(case_id), "status": status,
           "error": None if status == "done" else (error or "unknown failure"),
           "case_dir": Path(case_dir).name if case_dir else "",
           "design": design.to_dict() if hasattr(design, "to_dict") else design,
           "point": dict(point or {}),
           "settings": settings.to_dict() if hasattr(settings, "to_dict") else dict(settings or {}),
           "solver": {"name": SOLVER_NAME if results is not None else "",
                      "version": (solver_ver if solver_ver is not None
                                  else (solver_version(case_dir) if results is not None and case_dir
                                        else ""))},
           "means": {w: {} for w in WINDOWS}, "windows_s": {}, "per_period": {}, "flow": {},
           "cost": {}, "extra": {}, "histories": {}, "recorded": recorded or _now()}
    for key, value in (results or {}).items():
        if key == "log":
            continue
        section, name = _LAYOUT.get(key, ("extra", key))
        if section.startswith("means/"):
            rec["means"][section.split("/", 1)[1]][name] = value
        else:
            rec[section][name] = value
    T, n = rec["flow"].get("period_s"), rec["flow"].get("n_periods")
    if isinstance(T, (int, float)) and isinstance(n, int):
        # the window of CL_first_two_periods (marsflap.cfd.reader.summarise: 0 to min(2, n) T)
        rec["windows_s"]["first-two-periods"] = [0.0, min(2, n) * T]
    return rec


def flat_results(record):
    """The solver's flat results dict of a record (inverse of :func:`make_record`); {} when the
    case did not finish."""
    out = {}
    for key, (section, name) in _LAYOUT.items():
        if section.startswith("means/"):
            block = record["means"].get(section.split("/", 1)[1], {})
        else:
            block = record.get(section, {})
        if name in block:
            out[key] = block[name]
    out.update(record["extra"])
    return out


def _check_finite(obj, where):
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"{where} = {obj} is not finite")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _check_finite(v, f"{where}.{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _check_finite(v, f"{where}[{i}]")


def validate(record):
    """Raise ValueError (naming the field) unless ``record`` is a valid schema-2 record."""
    if not isinstance(record, dict):
        raise ValueError(f"a record is a JSON object, not {type(record).__name__}")
    missing = [k for k in REQUIRED if k not in record]
    if missing:
        raise ValueError(f"record lacks {missing}")
    if record["schema_version"] != SCHEMA_VERSION:
        raise ValueError(f"schema_version = {record['schema_version']!r}; this reader knows "
                         f"{SCHEMA_VERSION} (and the legacy formats without a version)")
    if record["status"] not in STATUSES:
        raise ValueError(f"status = {record['status']!r}; allowed: {', '.join(STATUSES)}")
    for sec in ("point", "settings", "solver", "means", *_SECTIONS):
        if not isinstance(record[sec], dict):
            raise ValueError(f"{sec} must be an object, not {type(record[sec]).__name__}")
    if record["design"] is None and "migrated_from" not in record:
        raise ValueError("design is null (allowed only in a migrated resolution-study record)")
    if record["status"] == "done":
        if record["error"] is not None:
            raise ValueError(f"a done case has error = {record['error']!r}")
        cl = record["means"].get("periods-2-n", {}).get("CL")
        if not isinstance(cl, (int, float)):
            raise ValueError(f"a done case needs means['periods-2-n']['CL']; got {cl!r}")
    elif not record["error"]:
        raise ValueError(f"a {record['status']} case needs an error message")
    hist = record.get("histories", {})
    if not isinstance(hist, dict):
        raise ValueError(f"histories must be an object, not {type(hist).__name__}")
    binned = hist.get("phase_binned")
    if binned is not None:
        n = binned.get("n_bins")
        bad = [k for k in ("phase", "CL", "CD", "CM_flap", "CM_pitch") if len(binned.get(k) or ()) != n]
        if not isinstance(n, int) or n < 1 or bad:
            raise ValueError(f"histories.phase_binned must hold n_bins values of phase, CL, CD, CM_flap and "
                             f"CM_pitch; n_bins = {n!r}, wrong or missing: {bad}")
    res = record.get("resolution")
    if res is not None:
        triples = res.get("triples") if isinstance(res, dict) else None
        if not isinstance(res, dict) or not isinstance(res.get("source"), str) or not isinstance(triples, list) \
                or not all(isinstance(t, dict) and {"levels", "quantity", "values", "GCI_fine"} <= set(t)
                           for t in triples):
            raise ValueError("resolution must be an object with 'source' (a study folder) and 'triples' (a list "
                             "of objects with levels, quantity, values and GCI_fine)")
    unknown = set(record["means"]) - set(WINDOWS)
    if unknown:
        raise ValueError(f"means has unknown windows {sorted(unknown)}; allowed: {', '.join(WINDOWS)}")
    _check_finite(record, "record")
    return record


def record_text(record):
    """Strict (NaN-free) JSON text of a validated record."""
    validate(record)
    return json.dumps(record, indent=1, allow_nan=False) + "\n"


def write_record(path, record):
    """Validate ``record`` and write it to ``path`` atomically (temporary file and rename)."""
    path = Path(path)
    try:
        text = record_text(record)
    except ValueError as exc:
        raise RecordError(f"{path}: {exc}") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return path


def legacy_kind(data):
    """Name of the legacy (version 0) format of a record dict, or None if it is none of them."""
    if "schema_version" in data:
        return None
    if "case_id" in data and "design" in data and "settings" in data:
        return "ns_database-v0"
    if "ok" in data and "case_dir" in data:
        return "fig6-v0"
    if "case" in data and ("CL_mean" in data or "CL_per_period" in data):
        return "resolution_study-v0"
    return None


#: fig6-v0 field -> flat solver results key
_FIG6_KEYS = {"CL_NS": "CL_mean", "lift_to_weight_NS": "lift_to_weight",
              "CP_aero_flap_NS": "CP_aero_flap", "CP_aero_pitch_NS": "CP_aero_pitch",
              "cycle_change_CL": "cycle_change_CL", "wall_s": "wall_s", "cells": "cells",
              "steps_per_period": "steps_per_period", "Re_NS": "Re",
              "reduced_frequency_actual": "reduced_frequency_actual"}
#: Fig. 6 records were written for designs that the batch did not start with this error
NOT_RUN_V0 = "not run (stopped before it started)"


def from_legacy(data, name):
    """Convert a legacy (version 0) record dict to schema 2 (values kept exactly); ``name``: the
    file's stem (the case id of Fig. 6 and resolution-study records)."""
    kind = legacy_kind(data)
    if kind == "ns_database-v0":
        point = {k: data[k] for k in ("aspect_ratio", "reduced_frequency", "Re")}
        results = data.get("results") if data["status"] == "done" else None
        sv = data.get("solver_version", "")
        rec = make_record(data["case_id"], data["design"], data["settings"], data.get("case_dir", ""),
                          results, data.get("error"), point=point, solver_ver=sv,
                          recorded=data.get("recorded"))
        rec["solver"]["name"] = data.get("solver", "")
    elif kind == "fig6-v0":
        design = data.get("design")
        results = ({r: data[f] for f, r in _FIG6_KEYS.items() if f in data} if data["ok"] else None)
        status = "done" if data["ok"] else ("not_run" if data.get("error") == NOT_RUN_V0 else "failed")
        rec = make_record(name, design_from_sized_dict(design) if design else None, data.get("settings", {}),
                          data["case_dir"], results, data.get("error"), status=status,
                          point=dict(design or {}), solver_ver=data.get("solver_version", ""),
                          recorded=data.get("recorded"))
        rec["solver"]["name"] = data.get("solver", "")
        if "CL_diff_pct" in data:
            rec["extra"]["CL_diff_pct"] = data["CL_diff_pct"]
    elif kind == "resolution_study-v0":
        results = {k: v for k, v in data.items() if k != "case"}
        rec = make_record(name, None, {}, data["case"], results, point={}, solver_ver="",
                          recorded=None)
        rec["solver"]["version"] = ""
        rec["recorded"] = ""
    else:
        raise ValueError("not a schema-2 record and none of the legacy formats "
                         "(ns_database-v0, fig6-v0, resolution_study-v0)")
    rec["migrated_from"] = kind
    return rec


def parse_record(data, name="<record>"):
    """A validated schema-2 record from a JSON object of any known version."""
    if isinstance(data, dict) and "schema_version" not in data:
        data = from_legacy(data, name)          # raises unless it is a known legacy format
    return validate(data)


def read_record(path):
    """Read and validate the record in ``path`` (schema 2 or a legacy format); a bad file raises
    :class:`RecordError` naming it."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
        return parse_record(data, path.stem)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise RecordError(f"{path}: {exc}") from None


def read_records(directory, pattern="*.json"):
    """{case_id: record} of every record file in ``directory`` (sorted by file name); {} if it
    does not exist."""
    d = Path(directory)
    if not d.is_dir():
        return {}
    out = {}
    for p in sorted(d.glob(pattern)):
        rec = read_record(p)
        out[rec["case_id"]] = rec
    return out


#: the paper's kinematics (Pohly et al. 2021, section 2.2): what a record without them in its point ran
PAPER_KINEMATICS_POINT = {"pitch_amplitude": 45.0, "delta": 2.0}


def point_with_kinematics(record):
    """The record's ``point`` with the pitch amplitude A (``pitch_amplitude``, deg) and the rotation shape
    ``delta`` filled in where it lacks them: from the design's kinematics (eq. 4: ``A`` in rad, ``delta``)
    where it has paper kinematics, else the paper's A = 45 deg, delta = 2.  So the three-input records (NS
    database v1/v2, Fig. 6) read as five-input points without being rewritten: their files and the
    data-set hashes built from them stay as they are.  A point that gives A or delta and disagrees with
    its design raises ValueError naming the case."""
    point = dict(record.get("point") or {})
    kin = (record.get("design") or {}).get("kinematics") or {}
    from_design = ({"pitch_amplitude": math.degrees(kin["A"]), "delta": float(kin["delta"])}
                   if kin.get("name") == "paper" and "A" in kin and "delta" in kin else {})
    for name, default in PAPER_KINEMATICS_POINT.items():
        value = from_design.get(name, default)
        if name in point and name in from_design and not math.isclose(point[name], value, rel_tol=1e-9):
            raise ValueError(f"record {record.get('case_id')!r}: point {name} = {point[name]!r} but its design "
                             f"runs {value!r}")
        point.setdefault(name, value)
    return point


def same_settings(recorded, settings):
    """True when a record's settings dict gives the same case identity as ``settings`` (fields
    added to RunSettings later, such as ``extend_to``, take their defaults)."""
    import dataclasses

    from marsflap.cfd.settings import RunSettings
    names = {f.name for f in dataclasses.fields(RunSettings)}
    try:
        old = RunSettings(**{k: v for k, v in (recorded or {}).items() if k in names})
    except TypeError:
        return False
    return old.identity() == settings.identity()
