"""The results file of a case, ``marsflap_results.json``, and how far it can be trusted.

It is written (atomically, strict JSON without NaN) only after the solver reached the end time and
the force history was read and checked, and holds the sha256 of the force and moment files and of
its own content; every read re-checks them (:func:`check_results`), and a mismatch makes the case
stale.
"""

import hashlib
import json
from pathlib import Path

from marsflap.cfd.case import CASE_FILE, read_case_meta
from marsflap.cfd.json_files import json_text, read_json, write_json_atomic
from marsflap.cfd.status import read_status

RESULTS_FILE = "marsflap_results.json"

#: how a results file was checked on read (``results_check`` in what finished_results returns)
VERIFIED = "verified"                    #: the stored hashes match the files
VERIFIED_LEGACY = "verified-legacy"      #: no hashes (written before they existed); recomputed
                                         #: from the force history and equal to it
UNVERIFIED_LEGACY = "unverified-legacy"  #: no hashes and no force history to recompute from

#: results keys a legacy file is checked on (recomputed from the force history)
_LEGACY_KEYS = ("CL_mean", "L_mean", "CL_per_period", "CL_first_two_periods", "M_flap_mean",
                "M_pitch_mean", "P_aero_flap_mean", "P_aero_pitch_mean", "CP_aero_flap",
                "CP_aero_pitch", "CP_aero")


def _force_files(case_dir):
    """The force and moment files the reader reads, relative to ``case_dir``, sorted."""
    case_dir = Path(case_dir)
    root = case_dir / "postProcessing" / "forces"
    if not root.is_dir():
        return []
    return sorted(str(p.relative_to(case_dir)) for p in root.glob("*/*.dat")
                  if p.name in ("force.dat", "moment.dat"))


def _sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _results_digest(res):
    """sha256 of the results content (everything but the ``integrity`` block), canonical JSON."""
    body = {k: v for k, v in res.items() if k not in ("integrity", "results_check")}
    canon = json.dumps(json.loads(json_text(body)), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canon.encode()).hexdigest()


def _integrity(case_dir, res):
    files = _force_files(case_dir)
    return {"algorithm": "sha256",
            "force_files": {f: _sha256_file(Path(case_dir) / f) for f in files},
            "results": _results_digest(res)}


def write_results(case_dir, res):
    """Write the results file of ``case_dir`` (strict JSON, atomically) with its ``integrity``
    block: the sha256 of every force and moment file and of the results content, which
    :func:`check_results` re-checks on every read."""
    res["integrity"] = _integrity(case_dir, res)
    write_json_atomic(Path(case_dir) / RESULTS_FILE, res)
    return res


def _same(a, b, rel=1e-9):
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y, rel) for x, y in zip(a, b))
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b or abs(a - b) <= rel * max(abs(a), abs(b))
    return a == b


def check_results(case_dir):
    """How far the results of ``case_dir`` can be trusted: ``(state, results, message)``.

    ``state`` is ``none`` (no results file), ``stale`` (results is None; ``message`` says why:
    the force or moment file changed or is missing, the results file was edited, or it belongs
    to another case identity), or one of :data:`VERIFIED`, :data:`VERIFIED_LEGACY`,
    :data:`UNVERIFIED_LEGACY` with the results (which then carry ``results_check``).

    Results written before marsflap stored hashes are re-derived from the force history; they are
    trusted only when they match it (``verified-legacy``).  A legacy file whose force history is
    gone cannot be checked either way: it is read as ``unverified-legacy``, not as stale, so that
    finished NS runs of hours are not redone (their per-case records are committed), and its
    state says so.  A file written with hashes whose force history is gone is stale.
    """
    case_dir = Path(case_dir)
    rp = case_dir / RESULTS_FILE
    if not rp.exists() or not (case_dir / CASE_FILE).exists():
        return "none", None, f"{case_dir} holds no results file"
    try:
        res = read_json(rp)
    except ValueError as exc:
        return "stale", None, f"results of case {case_dir} are stale: {exc}"
    meta = read_case_meta(case_dir)
    if res.get("identity") != meta.get("identity"):
        return "stale", None, (f"results of case {case_dir} are stale: they belong to case "
                               f"identity {res.get('identity')}, not {meta.get('identity')}")
    integ = res.get("integrity")
    if integ is not None:
        stored = integ.get("force_files") or {}
        now = _force_files(case_dir)
        for f in sorted(set(stored) | set(now)):
            if f not in now:
                why = f"{f} is missing"
            elif f not in stored:
                why = f"{f} was added after the results were written"
            elif _sha256_file(case_dir / f) != stored[f]:
                why = f"{f} changed after the results were written (sha256 mismatch)"
            else:
                continue
            return "stale", None, f"results of case {case_dir} are stale: {why}"
        if not stored:
            return "stale", None, f"results of case {case_dir} are stale: no force files hashed"
        if _results_digest(res) != integ.get("results"):
            return "stale", None, (f"results of case {case_dir} are stale: {rp} was edited after "
                                   f"it was written (sha256 mismatch)")
        res["results_check"] = VERIFIED
        return VERIFIED, res, "results match the stored hashes"
    # legacy: written before the hashes existed
    if (read_status(case_dir) or {}).get("results_sha256"):
        return "stale", None, (f"results of case {case_dir} are stale: {rp} has no integrity "
                               f"block but its run stored hashed results")
    from marsflap.cfd.reader import ResultsError, summarise
    try:
        again = summarise(case_dir, meta, res.get("n_periods"))
    except ResultsError as exc:
        if _force_files(case_dir):
            return "stale", None, f"results of case {case_dir} are stale: {exc}"
        res["results_check"] = UNVERIFIED_LEGACY
        return UNVERIFIED_LEGACY, res, (f"results of case {case_dir} were written before marsflap "
                                        f"stored hashes and its force history is gone: not "
                                        f"verified")
    for k in _LEGACY_KEYS:
        if k in res and not _same(res[k], again[k]):
            return "stale", None, (f"results of case {case_dir} are stale: {k} = {res[k]!r} in "
                                   f"{rp} but {again[k]!r} from the force history")
    res["results_check"] = VERIFIED_LEGACY
    return VERIFIED_LEGACY, res, "legacy results (no hashes) match the force history"


def finished_results(case_dir):
    """The results of a finished case whose identity matches its metadata and whose force history
    and results file pass :func:`check_results`, else None (no results, or stale ones)."""
    state, res, _ = check_results(case_dir)
    return res if state in (VERIFIED, VERIFIED_LEGACY, UNVERIFIED_LEGACY) else None
