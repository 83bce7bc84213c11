"""The surrogate data-set format: a CSV table of cases plus a JSON manifest.

The core of the format is source-neutral, so that quasi-steady, Navier-Stokes or experimental
results all fit it:

``<name>.csv``
    one row per case: a ``case_id`` column, the input columns, the output columns (blank where a
    source does not give an output), and optionally per-case provenance columns.
``<name>.json`` (the manifest)
    ``format`` (``"marsflap-dataset/1"``), ``name``, ``inputs`` and ``outputs`` (lists of
    ``{"name", "units", "description"}``), ``provenance_columns`` (names of the per-case extra
    columns), ``source`` (a free dictionary that describes where the numbers come from: kind,
    fidelity, solver and version, resolution, the kinematic mapping... -- everything
    source-specific lives here), ``split`` (``{"seed", "test_case_ids"}``) and ``data_hash``
    (SHA-256 of the CSV bytes).
"""

import csv
import dataclasses
import hashlib
import io
import json
from pathlib import Path

import numpy as np

FORMAT_VERSION = "marsflap-dataset/1"

#: the standard variables of marsflap data sets (name -> units, description)
STANDARD_VARIABLES = {
    "aspect_ratio": (None, "single-wing aspect ratio AR = R^2/S (Table 1)"),
    "reduced_frequency": (None, "reduced frequency k as the sizing loop means it (input of eq. 13)"),
    "Re": (None, "Reynolds number U_ref c / nu at R2 (Table 1)"),
    "pitch_amplitude": ("deg", "pitch amplitude A of eq. 4 (the paper fixes it at 45 deg)"),
    "delta": (None, "rotation shape delta of eq. 4, square wave as delta -> inf (the paper fixes it at 2)"),
    "CL": (None, "cycle-mean lift coefficient of one wing on 0.5 rho U_ref^2 S (eq. 1-2)"),
    "CD": (None, "cycle-mean coefficient of the horizontal force opposing the motion, on 0.5 rho U_ref^2 S"),
    "CP_aero_flap": (None, "cycle-mean positive aerodynamic flap power on 0.5 rho U_ref^3 S (eq. 15-17)"),
    "CP_aero_pitch": (None, "cycle-mean positive aerodynamic pitch power on 0.5 rho U_ref^3 S (eq. 15-17)"),
}


def _variable(name, units=None, description=None):
    std_units, std_desc = STANDARD_VARIABLES.get(name, (None, ""))
    return {"name": name, "units": units if units is not None else std_units,
            "description": description or std_desc}


@dataclasses.dataclass
class Dataset:
    """Cases of (inputs -> outputs) with provenance; see the module docstring for the file format."""

    name: str
    inputs: dict            # name -> 1D array (n_cases)
    outputs: dict           # name -> 1D array (NaN where the source has no value)
    case_ids: list
    source: dict
    provenance: dict = dataclasses.field(default_factory=dict)   # name -> list (per case)
    split: dict = dataclasses.field(default_factory=dict)
    variables: dict = dataclasses.field(default_factory=dict)    # name -> {"units", "description"}

    def __post_init__(self):
        n = len(self.case_ids)
        if len(set(self.case_ids)) != n:
            raise ValueError(f"data set {self.name!r}: case_id values must be unique")
        for group in (self.inputs, self.outputs):
            for key, value in group.items():
                group[key] = np.asarray(value, dtype=float)
                if group[key].shape != (n,):
                    raise ValueError(f"data set {self.name!r}: column {key!r} has shape "
                                     f"{group[key].shape}, expected ({n},)")
        for key, value in self.provenance.items():
            if len(value) != n:
                raise ValueError(f"data set {self.name!r}: provenance column {key!r} has "
                                 f"{len(value)} entries, expected {n}")

    @property
    def n_cases(self):
        return len(self.case_ids)

    def input_matrix(self, names=None):
        names = list(self.inputs) if names is None else names
        return np.column_stack([self.inputs[k] for k in names])

    def subset(self, case_ids):
        """A new data set with only the given cases (in that order)."""
        index = {cid: i for i, cid in enumerate(self.case_ids)}
        rows = [index[c] for c in case_ids]
        return Dataset(self.name, {k: v[rows] for k, v in self.inputs.items()},
                       {k: v[rows] for k, v in self.outputs.items()}, list(case_ids),
                       dict(self.source), {k: [v[i] for i in rows] for k, v in self.provenance.items()},
                       dict(self.split), dict(self.variables))

    def matched_cases(self, other):
        """(case_id, index here, index in ``other``) of every case of ``other`` also in this set, in
        ``other``'s order; raises ValueError where a shared case id has different inputs (the two sets
        are on different grids), so point-by-point comparisons cannot pair unlike cases."""
        here = {c: i for i, c in enumerate(self.case_ids)}
        pairs = []
        for j, cid in enumerate(other.case_ids):
            if cid not in here:
                continue
            i = here[cid]
            for n in self.inputs:
                if n in other.inputs and not np.isclose(self.inputs[n][i], other.inputs[n][j], rtol=1e-9):
                    raise ValueError(f"case {cid}: {n} is {self.inputs[n][i]} in data set {self.name!r} but "
                                     f"{other.inputs[n][j]} in {other.name!r}: the grids differ")
            pairs.append((cid, i, j))
        return pairs

    def append(self, other):
        """Cases of ``self`` followed by those of ``other`` (same input and output columns)."""
        if set(other.inputs) != set(self.inputs) or set(other.outputs) != set(self.outputs):
            raise ValueError("data sets to append must have the same input and output columns")
        prov_keys = set(self.provenance) | set(other.provenance)
        prov = {k: list(self.provenance.get(k, [""] * self.n_cases))
                + list(other.provenance.get(k, [""] * other.n_cases)) for k in prov_keys}
        return Dataset(self.name, {k: np.concatenate([self.inputs[k], other.inputs[k]]) for k in self.inputs},
                       {k: np.concatenate([self.outputs[k], other.outputs[k]]) for k in self.outputs},
                       list(self.case_ids) + list(other.case_ids), dict(self.source), prov,
                       {}, {**other.variables, **self.variables})

    def make_split(self, n_test, seed):
        """Choose ``n_test`` held-out cases at random with a fixed seed (the paper's 100/25 split)."""
        rng = np.random.default_rng(seed)
        test = sorted(rng.choice(self.n_cases, size=n_test, replace=False).tolist())
        self.split = {"seed": int(seed), "test_case_ids": [self.case_ids[i] for i in test]}
        return self.split

    def train_test(self):
        """(train, test) data sets from the recorded split."""
        if not self.split:
            raise ValueError(f"data set {self.name!r} has no split; call make_split first")
        test_ids = list(self.split["test_case_ids"])
        test_set = set(test_ids)
        train_ids = [c for c in self.case_ids if c not in test_set]
        return self.subset(train_ids), self.subset(test_ids)

    # ---- files -------------------------------------------------------------------------------
    def _csv_text(self):
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        cols = list(self.inputs) + list(self.outputs)
        prov = list(self.provenance)
        writer.writerow(["case_id"] + cols + prov)
        for i, cid in enumerate(self.case_ids):
            vals = []
            for k in cols:
                v = (self.inputs.get(k) if k in self.inputs else self.outputs[k])[i]
                vals.append("" if not np.isfinite(v) else repr(float(v)))
            writer.writerow([cid] + vals + [self.provenance[k][i] for k in prov])
        return buf.getvalue()

    def manifest(self):
        text = self._csv_text()
        var = lambda k: _variable(k, **{kk: vv for kk, vv in self.variables.get(k, {}).items()
                                       if kk in ("units", "description")})
        return {
            "format": FORMAT_VERSION,
            "name": self.name,
            "n_cases": self.n_cases,
            "inputs": [var(k) for k in self.inputs],
            "outputs": [var(k) for k in self.outputs],
            "provenance_columns": list(self.provenance),
            "source": self.source,
            "split": self.split,
            "data_hash": "sha256:" + hashlib.sha256(text.encode()).hexdigest(),
        }

    def save(self, directory):
        """Write ``<name>.csv`` and ``<name>.json`` into ``directory``; returns the CSV path."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        csv_path = directory / f"{self.name}.csv"
        tmp = csv_path.with_suffix(".csv.tmp")
        tmp.write_text(self._csv_text())
        tmp.replace(csv_path)
        (directory / f"{self.name}.json").write_text(json.dumps(self.manifest(), indent=2) + "\n")
        return csv_path

    @classmethod
    def load(cls, path):
        """Read a data set from its CSV or JSON path (the other file must sit beside it)."""
        path = Path(path)
        csv_path, json_path = path.with_suffix(".csv"), path.with_suffix(".json")
        for p in (csv_path, json_path):
            if not p.exists():
                raise FileNotFoundError(f"data set file {p} is missing (a data set is a CSV plus a JSON manifest)")
        manifest = json.loads(json_path.read_text())
        if manifest.get("format") != FORMAT_VERSION:
            raise ValueError(f"{json_path}: format {manifest.get('format')!r} is not {FORMAT_VERSION!r}")
        text = csv_path.read_text()
        digest = "sha256:" + hashlib.sha256(text.encode()).hexdigest()
        if manifest.get("data_hash") not in (None, digest):
            raise ValueError(f"{csv_path}: contents do not match the manifest's data_hash "
                             f"({manifest['data_hash']} vs {digest}); the data set was edited by hand?")
        rows = list(csv.DictReader(io.StringIO(text)))
        in_names = [v["name"] for v in manifest["inputs"]]
        out_names = [v["name"] for v in manifest["outputs"]]
        num = lambda k: np.array([float(r[k]) if r[k] != "" else np.nan for r in rows])
        variables = {v["name"]: {"units": v["units"], "description": v["description"]}
                     for v in manifest["inputs"] + manifest["outputs"]}
        return cls(manifest["name"], {k: num(k) for k in in_names}, {k: num(k) for k in out_names},
                   [r["case_id"] for r in rows], manifest.get("source", {}),
                   {k: [r[k] for r in rows] for k in manifest.get("provenance_columns", [])},
                   manifest.get("split", {}), variables)
