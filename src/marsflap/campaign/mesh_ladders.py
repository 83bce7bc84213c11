"""The resolution-study ladders of the multi-fidelity mesh correction (:mod:`.mesh_correction`):
the recorded means of each study point, coarse to fine (:func:`read_ladders`), and the converged
value ("target") of each quantity with its uncertainty (:func:`best_estimate`), gathered into the
correction points of a quantity (:func:`correction_points`).

The rule for the target (:func:`best_estimate`), after Celik, Ghia, Roache, Freitas, Coleman & Raad,
"Procedure for estimation and reporting of uncertainty due to discretization in CFD applications",
J. Fluids Eng. 130 (2008) 078001, and Roache, "Verification and Validation in Computational Science
and Engineering", Hermosa (1998):

* Take the finest three levels h1 < h2 < h3 (h = 1 / cells per chord, as
  ``runs/resolution_study.py``) and compute the observed order p and the Richardson-extrapolated value
  with :func:`marsflap.campaign.grid_convergence.observed_order` (Celik eq. 3-7; the ratios of the
  levels, 1.25-1.33, are not constant, which Celik's q(p) term handles; p is bounded to [0.5, 2]).
* **Monotone convergence** (e21 and e32 of one sign and |e21| < |e32|): target = phi_ext, uncertainty
  U = GCI_fine |phi1| (Celik eq. 7, Fs = 1.25).  The band is centred on the finest value phi1 and holds
  phi_ext (|phi_ext - phi1| = U / 1.25), so keeping the whole band, not the 25 % margin, does not claim
  more than the three meshes show.
* **Oscillatory** (e21, e32 of opposite sign), **diverging** (|e21| >= |e32|) or **no change** (e21 or
  e32 = 0): no extrapolation (the triple is not in the asymptotic range, and Richardson's error model
  does not hold).  Target = phi1 (the finest value); uncertainty U = Fs * (max - min) / 2 over the
  three levels, with Fs = :data:`FS_NON_ASYMPTOTIC` = 3.  Half the range bounds an oscillating
  sequence (its limit lies between the extremes); the factor 3 is Roache's safety factor for a study
  whose observed order is not confirmed (Fs = 1.25 is meant only for a three-grid study in the
  asymptotic range).  Source read for the factor: P. J. Roache, "Discussion: Factors of Safety for
  Richardson Extrapolation", J. Fluids Eng. 133 (2011) 115501: "if pRE is unreasonable one at least
  reverts to using pth and FS = 3 rather than blindly applying FS = 1.25".  The half-range form for
  oscillatory convergence is the usual reading of Roache (1998) and Celik et al. (2008); their exact
  wording was NOT verified here.  For a diverging triple the finest value is biased (the sequence has
  not turned), and the band is an estimate, not a bound.

Only uniformly refined ladders (``refinement`` 'uniform') of Courant 1, 2-period mesh-part records
(``mesh_<level>_Co1_P2``) enter the correction; edge-refined studies (``<study>_edges``, refinement
'edges'/'edges2') are another ladder family: :func:`read_ladders` reads them, the correction leaves
them out.  The correction ratio is measured on 2-period runs (period 2) and applied to the database's
periods 2..n means: the assumption is that the mesh error is a property of the mesh, not of the
averaging window (checked where a study point coincides with a database point, see
``runs/mesh_correction.py``).

Everything here is plain numpy on recorded numbers; no NS run, no git.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np

from marsflap.cfd.settings import LEVELS

from . import records as rec_mod
from .grid_convergence import observed_order

#: quantities corrected: key in a record's means -> label
QUANTITIES = {"CL": "<CL>", "CP_aero_flap": "C_P,flap", "CP_aero_pitch": "C_P,pitch"}
#: averaging window of the means (:data:`marsflap.campaign.records.WINDOWS`)
WINDOW = "periods-2-n"
#: the level the database is run at, and the denominator of the ratio
REFERENCE_LEVEL = "medium"
#: the record settings of the ladders: maxCo and periods per case
LADDER_COURANT = 1.0
LADDER_PERIODS = 2
#: safety factor on the half range of a triple outside the asymptotic range (see the module docstring)
FS_NON_ASYMPTOTIC = 3.0
#: the family used by the correction
CORRECTION_FAMILY = "uniform"

_CASE_RE = re.compile(r"^mesh_(?P<level>[A-Za-z-]+)_Co(?P<co>[0-9.]+)_P(?P<n>[0-9]+)$")
_NAME_AR = re.compile(r"(?:^|_)AR([0-9.]+)(?:_|$)")
_NAME_K = re.compile(r"(?:^|_)k([0-9.]+)(?:_|$)")


# --------------------------------------------------------------------------------------- reading

@dataclasses.dataclass(frozen=True)
class Ladder:
    """The recorded means of one resolution study at one (AR, k, Re) point, coarse to fine."""

    study: str                  #: folder name under the results root
    family: str                 #: 'uniform', 'edges' or 'edges2' (marsflap.cfd.settings.REFINEMENTS)
    aspect_ratio: float
    k: float                    #: nominal reduced frequency (the grid's coordinate, paper eq. 13)
    Re: float
    levels: tuple               #: level names, coarse to fine
    cells_per_chord: tuple      #: of each level
    values: dict                #: quantity -> tuple of the means per level (None where not recorded)
    files: tuple                #: record file of each level (relative to the results root)

    def series(self, quantity):
        """(cells per chord, values) of the levels that recorded ``quantity``, coarse to fine."""
        pairs = [(c, v) for c, v in zip(self.cells_per_chord, self.values[quantity]) if v is not None]
        return [c for c, _ in pairs], [v for _, v in pairs]

    def value(self, level, quantity):
        if level not in self.levels:
            raise ValueError(f"study {self.study!r} has no {level!r} level; it has {', '.join(self.levels)}")
        return self.values[quantity][self.levels.index(level)]


def _family_from_name(study):
    m = re.search(r"_(edges2?)$", study)
    return m.group(1) if m else "uniform"


def _study_k(folder):
    """The nominal k of a study: its summary.json design (written by runs/resolution_study.py), else
    the folder name; both, when present, must agree."""
    from_name = None
    m = _NAME_K.search(folder.name)
    if m:
        from_name = float(m.group(1).rstrip("."))
    from_summary = None
    s = folder / "summary.json"
    if s.exists():
        from_summary = (json.loads(s.read_text()).get("design") or {}).get("k")
    if from_summary is not None and from_name is not None and abs(from_summary - from_name) > 1e-9:
        raise ValueError(f"{folder}: k = {from_summary} in summary.json but {from_name} in the folder name")
    k = from_summary if from_summary is not None else from_name
    if k is None:
        raise ValueError(f"{folder}: no reduced frequency k (no summary.json design and no _k<value> in "
                         "the folder name)")
    return float(k)


def read_ladders(root, families=None, courant=LADDER_COURANT, n_periods=LADDER_PERIODS,
                 window=WINDOW, quantities=tuple(QUANTITIES)):
    """Every resolution-study ladder under ``root`` (``<root>/<study>/cases/mesh_<level>_Co<c>_P<n>.json``,
    schema-2 or legacy records, :func:`marsflap.campaign.records.read_record`).

    Only finished ('done') mesh-part records with maxCo = ``courant`` and ``n_periods`` periods are
    used; the level, Courant number and periods come from the record name and, where the record keeps
    them, its ``settings`` (a disagreement raises).  The family is the settings' ``refinement``, or the
    folder's ``_edges``/``_edges2`` suffix for records that do not keep it.  ``families``: keep only
    these (None: all).  Studies with no such record (e.g. the legacy CSV-only studies) are not listed.
    Raises ValueError when ``root`` holds no record at all.
    """
    root = Path(root)
    ladders = []
    n_files = 0
    for cases in sorted(root.glob("*/cases")):
        folder = cases.parent
        rows = {}
        name_family = _family_from_name(folder.name)
        for path in sorted(cases.glob("mesh_*.json")):
            m = _CASE_RE.match(path.stem)
            if not m:
                continue
            n_files += 1
            rec = rec_mod.read_record(path)
            level, co, n = m.group("level"), float(m.group("co")), int(m.group("n"))
            st = rec.get("settings") or {}
            for key, want in (("level", level), ("max_courant", co), ("n_periods", n)):
                if st.get(key) is not None and st[key] != want:
                    raise ValueError(f"{path}: settings {key} = {st[key]!r} but the record name says {want!r}")
            family = st.get("refinement") or name_family
            if family != name_family:
                raise ValueError(f"{path}: settings refinement = {family!r} but the study folder "
                                 f"{folder.name!r} is a {name_family!r} study")
            if rec["status"] != "done" or co != courant or n != n_periods:
                continue
            if level not in LEVELS:
                raise ValueError(f"{path}: level {level!r} is unknown; allowed: {', '.join(LEVELS)}")
            means = rec["means"].get(window, {})
            rows[level] = (rec, means, path.relative_to(root).as_posix())
        if not rows or (families is not None and name_family not in families):
            continue
        levels = sorted(rows, key=lambda lv: LEVELS[lv].cells_per_chord)
        ar = {float(rows[lv][0]["flow"]["aspect_ratio"]) for lv in levels}
        re_ = [float(rows[lv][0]["flow"]["Re"]) for lv in levels]
        if max(ar) - min(ar) > 1e-9 * max(ar) or max(re_) - min(re_) > 1e-9 * max(re_):
            raise ValueError(f"{folder}: the records do not share one design (AR {sorted(ar)}, Re {re_})")
        m = _NAME_AR.search(folder.name)
        if m and abs(float(m.group(1).rstrip(".")) - min(ar)) > 1e-9:
            raise ValueError(f"{folder}: records have AR = {min(ar)} but the folder name says {m.group(1)}")
        values = {}
        for q in quantities:
            vals = []
            for lv in levels:
                v = rows[lv][1].get(q)
                vals.append(float(v) if isinstance(v, (int, float)) else None)
            values[q] = tuple(vals)
        ladders.append(Ladder(folder.name, name_family, min(ar), _study_k(folder), float(np.mean(re_)),
                              tuple(levels), tuple(LEVELS[lv].cells_per_chord for lv in levels), values,
                              tuple(rows[lv][2] for lv in levels)))
    if n_files == 0:
        raise ValueError(f"no resolution-study records (<study>/cases/mesh_<level>_Co<c>_P<n>.json) "
                         f"under {root}")
    return ladders


# ------------------------------------------------------------------------------ converged value

def best_estimate(cells_per_chord, values, fs_non_asymptotic=FS_NON_ASYMPTOTIC):
    """Best estimate of the converged value of a level ladder, from its finest three levels.

    ``cells_per_chord`` and ``values``: the levels, coarse to fine (at least three; h = 1/cells per
    chord).  The rule (module docstring; Celik et al. 2008, Roache 1998): a monotone triple gives the
    Richardson-extrapolated value with U = GCI_fine |phi1| ('richardson'); an oscillatory, diverging or
    unchanged triple gives the finest value with U = fs_non_asymptotic (max - min)/2 of the three
    ('finest').  Returns a dict: value, uncertainty (absolute), method, converges, finest (phi1),
    p_observed, p_used, GCI_fine (fraction), cells_per_chord and phi of the triple (fine first).
    """
    cpc = [float(c) for c in cells_per_chord]
    phi = [float(v) for v in values]
    if len(cpc) != len(phi):
        raise ValueError(f"cells_per_chord ({len(cpc)}) and values ({len(phi)}) differ in length")
    if len(phi) < 3:
        raise ValueError(f"a converged estimate needs at least three levels; got {len(phi)}")
    if not all(c > 0 and math.isfinite(c) for c in cpc) or any(b <= a for a, b in zip(cpc, cpc[1:])):
        raise ValueError(f"cells_per_chord must be positive and increasing (coarse to fine); got {cpc}")
    if not fs_non_asymptotic >= 1.0:
        raise ValueError(f"fs_non_asymptotic = {fs_non_asymptotic} is outside the allowed range [1, inf)")
    c3 = cpc[-3:][::-1]                    # fine, medium, coarse
    p3 = phi[-3:][::-1]
    g = observed_order([1.0 / c for c in c3], p3)
    out = {"finest": p3[0], "converges": g["converges"], "p_observed": g["p_observed"],
           "p_used": g["p_used"], "GCI_fine": g["GCI_fine"], "cells_per_chord": c3, "phi": p3}
    if g["converges"] == "monotone":
        out.update(value=g["phi_ext"], uncertainty=g["GCI_fine"] * abs(p3[0]), method="richardson")
    else:
        out.update(value=p3[0], uncertainty=fs_non_asymptotic * (max(p3) - min(p3)) / 2, method="finest")
    return out


def correction_points(ladders, quantity, reference=REFERENCE_LEVEL, family=CORRECTION_FAMILY,
                      fs_non_asymptotic=FS_NON_ASYMPTOTIC):
    """(points, excluded) of one quantity: per ladder of ``family`` with three or more levels, a dict
    with study, aspect_ratio, k, Re, levels, values, reference (the medium value), target,
    u_target, method, converges, p_observed, GCI_fine, r = target/reference, u_r = u_target/reference;
    ``excluded``: [(study, reason)] of the ladders left out (other family, fewer than three levels).
    A ladder that could be used but has no ``reference`` level raises ValueError."""
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity {quantity!r} is unknown; allowed: {', '.join(QUANTITIES)}")
    points, excluded = [], []
    for lad in ladders:
        if lad.family != family:
            excluded.append((lad.study, f"{lad.family} refinement: another ladder family"))
            continue
        cpc, vals = lad.series(quantity)
        levels = [lv for lv, v in zip(lad.levels, lad.values[quantity]) if v is not None]
        if len(vals) < 3:
            excluded.append((lad.study, f"{len(vals)} level(s) of {quantity}: three are needed"))
            continue
        if reference not in levels:
            raise ValueError(f"study {lad.study!r} (AR {lad.aspect_ratio:g}, k {lad.k:g}, Re {lad.Re:.0f}) "
                             f"has no {reference!r} level of {quantity}; it has {', '.join(levels)}")
        ref = vals[levels.index(reference)]
        if ref == 0:
            raise ValueError(f"study {lad.study!r}: {quantity} = 0 at the {reference} level; a ratio is undefined")
        est = best_estimate(cpc, vals, fs_non_asymptotic)
        points.append({"study": lad.study, "aspect_ratio": lad.aspect_ratio, "k": lad.k, "Re": lad.Re,
                       "levels": levels, "values": vals, "reference": ref, "target": est["value"],
                       "u_target": est["uncertainty"], "method": est["method"],
                       "converges": est["converges"], "p_observed": est["p_observed"],
                       "GCI_fine": est["GCI_fine"], "finest": est["finest"],
                       "r": est["value"] / ref, "u_r": est["uncertainty"] / abs(ref)})
    return points, excluded
