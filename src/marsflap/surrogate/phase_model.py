"""Phase-resolved surrogate: C_L(tau), C_M,flap(tau), C_M,pitch(tau) of one wing over (AR, k, Re).

Each history is held as its Fourier series up to harmonic H (:mod:`marsflap.physics.moment_harmonics`:
``[a_0, a_1 .. a_H, b_1 .. b_H]``, tau = t f).  The 3 (2 H + 1) coefficients of a case are reduced to
a few principal components (proper orthogonal decomposition of the training cases' coefficients,
each quantity scaled by its rms so that none dominates), and one network ensemble of the existing kind
(:func:`marsflap.surrogate.training.train_ensemble`, 3-64-64-1, tanh) is trained per component score:
the POD + neural-network reduced model of Hesthaven & Ubbiali (2018), "Non-intrusive reduced order
modeling of nonlinear problems using neural networks", J. Comput. Phys. 363:55-78.

Prediction: coefficients = mean + sum_k s_k(x) mode_k (times the quantity scales); their derivatives
with respect to (AR, k, Re) from the networks' exact Jacobians (the map is linear in the scores); the
ensemble spread of each score gives std = sqrt(sum_k (std_k mode_k)^2) per coefficient (scores
treated as independent).  <C_L> is a_0 of C_L, the cycle mean of eq. 2 over the window the data
were averaged over.

A phase model lives in a model directory (:mod:`marsflap.surrogate.registry`) beside the scalar
networks: ``phase.json`` (modes, mean, scales, harmonics, metrics, data hash) and ``phase_pc<k>.npz/.json``
(one ensemble per score).  Data: NS records with phase-binned histories
(:func:`records_phase_dataset`, bin means converted by :func:`marsflap.physics.moment_harmonics.harmonics_from_bins`)
or, LOW FIDELITY, the quasi-steady model (:func:`quasi_steady_phase_dataset`).
"""

import functools
import hashlib
import json
from pathlib import Path

import numpy as np

from ..physics import moment_harmonics as mh
from ..physics import waveforms
from ..physics.wing import R2_HAT, flap_amplitude, flap_frequency
from . import grid
from .dataset import Dataset
from .network import Ensemble, ModelFileError
from .registry import file_stamp, model_directory

#: the phase-resolved quantities, in the order of the coefficient blocks
QUANTITIES = ("CL", "CM_flap", "CM_pitch")
#: the file of a phase model's modes and metrics inside a model directory
MANIFEST = "phase.json"
FORMAT = "marsflap-phase-model/1"


def coefficient_columns(n_harmonics):
    """Data-set column names of the coefficients: CL_a0, CL_a1 .. CL_aH, CL_b1 .. CM_pitch_bH."""
    names = []
    for q in QUANTITIES:
        names += [f"{q}_a0"] + [f"{q}_a{n}" for n in range(1, n_harmonics + 1)] \
                 + [f"{q}_b{n}" for n in range(1, n_harmonics + 1)]
    return names


def coefficient_matrix(dataset, n_harmonics):
    """(n_cases, 3, 2 H + 1) coefficients of a phase data set."""
    cols = coefficient_columns(n_harmonics)
    missing = [c for c in cols if c not in dataset.outputs]
    if missing:
        raise ValueError(f"data set {dataset.name!r} has no phase coefficients for H = {n_harmonics} "
                         f"(missing {missing[0]} ...)")
    flat = np.column_stack([dataset.outputs[c] for c in cols])
    return flat.reshape(dataset.n_cases, len(QUANTITIES), mh.n_coefficients(n_harmonics))


def phase_dataset(name, inputs, coefficients, case_ids, source, n_harmonics):
    """A :class:`Dataset` whose outputs are the coefficients (n, 3, 2 H + 1) and the cycle mean CL = a_0."""
    c = np.asarray(coefficients, dtype=float)
    if c.shape[1:] != (len(QUANTITIES), mh.n_coefficients(n_harmonics)):
        raise ValueError(f"coefficients must have shape (n, {len(QUANTITIES)}, {mh.n_coefficients(n_harmonics)}); "
                         f"got {c.shape}")
    flat = c.reshape(c.shape[0], -1)
    outputs = {col: flat[:, j] for j, col in enumerate(coefficient_columns(n_harmonics))}
    outputs["CL"] = c[:, 0, 0]
    src = dict(source)
    src["phase"] = {"n_harmonics": int(n_harmonics), "quantities": list(QUANTITIES),
                    "normalisation": "C_L on 0.5 rho U_ref^2 S, C_M on 0.5 rho U_ref^2 S c (air on one wing)",
                    "coefficients": "[a0, a1..aH, b1..bH] of x(tau) = a0 + sum a_n cos 2 pi n tau + b_n sin 2 pi n tau"}
    return Dataset(name=name, inputs={k: np.asarray(v, dtype=float) for k, v in inputs.items()},
                   outputs=outputs, case_ids=list(case_ids), source=src)


def quasi_steady_phase_dataset(levels=grid.LEVELS, n_harmonics=mh.N_HARMONICS_DEFAULT, k_convention="paper",
                               seed=grid.SPLIT_SEED, n_test=None):
    """LOW FIDELITY: the quasi-steady model's histories on the training grid as a phase data set."""
    from ..physics import quasi_steady

    cases = grid.grid_cases(levels)
    coeffs = []
    for _, ar, k, re in cases:
        cm_f, cm_p, h = mh.quasi_steady_moment_harmonics(ar, k, re, n_harmonics, k_convention=k_convention)
        coeffs.append([mh.harmonics_from_samples(h["CL"], n_harmonics), cm_f, cm_p])
    ds = phase_dataset("quasi_steady_phase", {n: [c[i + 1] for c in cases] for i, n in enumerate(grid.INPUT_NAMES)},
                       np.array(coeffs), [c[0] for c in cases],
                       {"kind": "quasi-steady blade-element model", "fidelity": "low",
                        "label": quasi_steady.FIDELITY_LABEL, "solver": "marsflap.physics.quasi_steady",
                        "kinematics": {"k_convention": k_convention},
                        "averaging": "one period of point samples (the model is periodic from the start)"},
                       n_harmonics)
    ds.make_split(n_test if n_test is not None else max(1, round(len(cases) * grid.N_TEST / 125)), seed)
    return ds


def records_phase_dataset(records, name, n_harmonics=mh.N_HARMONICS_DEFAULT, source=None, split_seed=grid.SPLIT_SEED,
                          n_test=None, input_names=grid.INPUT_NAMES, point=None, test_case_ids=None):
    """A phase data set from campaign records (:mod:`marsflap.campaign.records` dicts, schema 2) that
    hold ``histories.phase_binned``; records without histories are skipped.  Inputs ``input_names`` from
    each record's ``point`` (the sizing inputs of the case), or from ``point(record)`` where given (the
    five-input campaign: :func:`marsflap.campaign.records.point_with_kinematics`).  The split: the
    ``test_case_ids`` present, or a seeded random one of ``n_test`` cases."""
    rows, ids = [], []
    for rec in records:
        binned = (rec.get("histories") or {}).get("phase_binned")
        if not binned or rec.get("status") != "done":
            continue
        pt = point(rec) if point is not None else rec["point"]
        c = [mh.harmonics_from_bins(np.asarray(binned[q]), n_harmonics, phase=binned["phase"]) for q in QUANTITIES]
        rows.append(([float(pt[n]) for n in input_names], c))
        ids.append(rec["case_id"])
    if not rows:
        raise ValueError(f"none of the {len(records)} records holds phase-binned histories")
    x = np.array([r[0] for r in rows])
    ds = phase_dataset(name, {n: x[:, i] for i, n in enumerate(input_names)}, np.array([r[1] for r in rows]),
                       ids, source or {}, n_harmonics)
    if test_case_ids is not None:
        ds.split = {"seed": None, "test_case_ids": [c for c in test_case_ids if c in set(ids)],
                    "rule": "the given held-out cases that hold histories"}
    else:
        ds.make_split(n_test if n_test is not None else max(1, round(len(ids) * grid.N_TEST / 125)), split_seed)
    return ds


def _scales(c):
    """rms of each quantity's coefficients over the cases (n, 3, nc) -> (3,)."""
    s = np.sqrt(np.mean(c ** 2, axis=(0, 2)))
    return np.where(s > 0, s, 1.0)


def nondimensional_rates(aspect_ratio, k, n_samples, k_convention="paper",
                         pitch_amplitude=waveforms.PITCH_AMPLITUDE_DEFAULT, delta=waveforms.DELTA_DEFAULT):
    """Flap and pitch rates (rad per unit c/U_ref) of the eq. 3-4 kinematics (the paper's A and delta by
    default) over one period, tau_j = j/N, on the wing of unit mean chord and U_ref (as the coefficients
    are normalised): for the positive-part power coefficients C_P,i = <Xi(-i_dot C_M,i)> (eq. 15-17 on
    0.5 rho U_ref^3 S)."""
    Phi = flap_amplitude(k, aspect_ratio, k_convention)
    f = flap_frequency(1.0, Phi, R2_HAT * aspect_ratio)
    t = np.arange(n_samples) / (n_samples * f)
    _, dphi, _ = waveforms.flap_angle(t, f, Phi)
    _, dalpha, _ = waveforms.pitch_angle(t, f, pitch_amplitude, delta)
    return dphi, dalpha


def history_metrics(true_c, pred_c, x, n_bins=64, k_convention="paper", input_names=grid.INPUT_NAMES):
    """Held-out errors of a phase model: eq. 7 percent errors of <CL> (a_0) and of the positive-part
    power coefficients computed from the histories, and the rms error of each reconstructed history
    over n_bins bins on its amplitude (max - min)/2.  ``x`` (n, len(input_names)): the cases' inputs;
    where they include ``pitch_amplitude`` and ``delta`` the rates are those of each case's eq. 4."""
    from .training import eq7_errors

    out = {"CL_mean_eq7": eq7_errors(true_c[:, 0, 0], pred_c[:, 0, 0])}
    tau = (np.arange(n_bins) + 0.5) / n_bins
    for j, q in enumerate(QUANTITIES):
        t_h, p_h = mh.evaluate(true_c[:, j], tau), mh.evaluate(pred_c[:, j], tau)
        amp = 0.5 * (t_h.max(axis=1) - t_h.min(axis=1))
        rel = np.sqrt(np.mean((p_h - t_h) ** 2, axis=1)) / np.where(amp > 0, amp, 1.0)
        out[f"{q}_history_rms_over_amplitude"] = {"max": float(rel.max()), "mean": float(rel.mean())}
    n = 400
    tau_s = np.arange(n) / n
    cp_true, cp_pred = {"flap": [], "pitch": []}, {"flap": [], "pitch": []}
    col = {name: j for j, name in enumerate(input_names)}
    for i in range(len(x)):
        kin = {k: x[i, col[k]] for k in ("pitch_amplitude", "delta") if k in col}
        rates = dict(zip(("flap", "pitch"), nondimensional_rates(x[i, col["aspect_ratio"]],
                                                                  x[i, col["reduced_frequency"]], n, k_convention,
                                                                  **kin)))
        for j, axis in ((1, "flap"), (2, "pitch")):
            cp_true[axis].append(np.mean(np.maximum(-rates[axis] * mh.evaluate(true_c[i, j], tau_s), 0.0)))
            cp_pred[axis].append(np.mean(np.maximum(-rates[axis] * mh.evaluate(pred_c[i, j], tau_s), 0.0)))
    for axis in ("flap", "pitch"):
        out[f"CP_aero_{axis}_from_histories_eq7"] = eq7_errors(np.array(cp_true[axis]), np.array(cp_pred[axis]))
    return out


class PhaseModel:
    """POD modes + one score ensemble per mode (module docstring)."""

    def __init__(self, mean, modes, scales, ensembles, n_harmonics, manifest):
        self.mean = np.asarray(mean, dtype=float)            # (3 nc,)
        self.modes = np.asarray(modes, dtype=float)          # (K, 3 nc)
        self.scales = np.asarray(scales, dtype=float)        # (3,)
        self.ensembles = list(ensembles)
        self.n_harmonics = int(n_harmonics)
        self.manifest = dict(manifest)

    @property
    def nc(self):
        return mh.n_coefficients(self.n_harmonics)

    @property
    def k_convention(self):
        return self.ensembles[0].k_convention

    @property
    def domain(self):
        return self.ensembles[0].domain

    def _unscale(self, flat):
        return (flat.reshape(*flat.shape[:-1], len(QUANTITIES), self.nc) * self.scales[:, None])

    def predict(self, x, jacobian=False):
        """Coefficients (n, 3, nc) and their std at inputs x (n, n_in: the score networks' inputs in their
        manifests' order, (AR, k, Re) or with A and delta too); with ``jacobian`` also the derivatives of
        the coefficients and of the std, each (n, 3, nc, n_in)."""
        x = np.atleast_2d(x)
        res = [e.predict(x, jacobian=jacobian) for e in self.ensembles]
        s = np.column_stack([r[0] for r in res])                         # (n, K)
        sd = np.column_stack([r[1] for r in res])
        coeffs = self._unscale(self.mean + s @ self.modes)
        std = self._unscale(np.sqrt((sd ** 2) @ (self.modes ** 2)))
        if not jacobian:
            return coeffs, std
        shape = (x.shape[0], len(QUANTITIES), self.nc, x.shape[1])
        ds = np.stack([r[2] for r in res], axis=1)                       # (n, K, 3)
        d = np.einsum("nki,kc->nci", ds, self.modes).reshape(shape) * self.scales[None, :, None, None]
        # std_c = sqrt(sum_k sd_k^2 m_kc^2): d std_c = sum_k sd_k dsd_k m_kc^2 / std_c (0 where std_c = 0)
        dsd = np.stack([r[3] for r in res], axis=1)                      # (n, K, 3)
        var = (sd ** 2) @ (self.modes ** 2)                              # (n, 3 nc), scaled units
        root = np.sqrt(var)
        safe = np.where(np.real(root) > 0, root, 1.0)
        dstd = np.einsum("nk,nki,kc->nci", sd, dsd, self.modes ** 2) / safe[:, :, None]
        dstd = np.where((np.real(root) > 0)[:, :, None], dstd, 0.0).reshape(shape) * self.scales[None, :, None, None]
        return coeffs, std, d, dstd

    @classmethod
    def load(cls, directory):
        """Read ``phase.json`` and the score ensembles of a model directory (hash-checked)."""
        directory = Path(directory)
        path = directory / MANIFEST
        try:
            man = json.loads(path.read_text())
        except FileNotFoundError:
            raise ModelFileError(f"{path}: the model has no phase-resolved networks (no {MANIFEST})") from None
        except (OSError, ValueError) as err:
            raise ModelFileError(f"{path}: not readable JSON ({type(err).__name__}: {err})") from None
        if man.get("format") != FORMAT:
            raise ModelFileError(f"{path}: format {man.get('format')!r} is not {FORMAT!r}")
        arrays = {k: np.asarray(man[k]) for k in ("mean", "modes", "scales")}
        if _array_hash(arrays) != man.get("arrays_hash"):
            raise ModelFileError(f"{path}: modes/mean/scales do not match their arrays_hash (edited or corrupt)")
        ens = [Ensemble.load(directory / name) for name in man["score_networks"]]
        return cls(arrays["mean"], arrays["modes"], arrays["scales"], ens, man["n_harmonics"], man)


@functools.lru_cache(maxsize=8)
def _load_cached(directory, stamp):
    return PhaseModel.load(directory)


def has_phase_model(name="default"):
    """True when model ``name`` holds phase-resolved networks (its ``phase.json``)."""
    return (model_directory(name) / MANIFEST).exists()


def load_phase_model(name="default"):
    """The :class:`PhaseModel` of model ``name`` (a registered name, 'default' or a directory), read once
    per file version of its manifest (a model retrained in the same process is read again), so that the
    components and groups that need it share one copy."""
    directory = model_directory(name)
    return _load_cached(str(directory), file_stamp(directory / Path(MANIFEST).stem))


def _array_hash(arrays):
    h = hashlib.sha256()
    for k in ("mean", "modes", "scales"):
        h.update(np.ascontiguousarray(np.asarray(arrays[k], dtype=float)).tobytes())
    return h.hexdigest()


def train_phase_model(dataset, out_dir, n_harmonics=mh.N_HARMONICS_DEFAULT, energy=1.0 - 1e-5, max_modes=12,
                      n_members=5, seed=0, progress=False, input_names=grid.INPUT_NAMES, **member_kwargs):
    """Fit the POD on the training cases of a phase data set, train one ensemble per kept score, write
    them and ``phase.json`` into ``out_dir`` and return the :class:`PhaseModel`.  Modes are kept
    until they hold ``energy`` of the scaled coefficients' variance (at most ``max_modes``, at most
    the number of training cases less one).  Metrics (:func:`history_metrics`) on the held-out cases.
    ``input_names``: the networks' inputs (default (AR, k, Re); a five-input model adds
    ``pitch_amplitude`` and ``delta``, issue 22)."""
    from .training import train_ensemble, weights_fingerprint

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    train, test = dataset.train_test()
    c_tr = coefficient_matrix(train, n_harmonics)
    scales = _scales(c_tr)
    flat_tr = (c_tr / scales[None, :, None]).reshape(train.n_cases, -1)
    mean = flat_tr.mean(axis=0)
    _, sv, vt = np.linalg.svd(flat_tr - mean, full_matrices=False)
    frac = np.cumsum(sv ** 2) / np.sum(sv ** 2)
    k = int(min(np.searchsorted(frac, energy) + 1, max_modes, train.n_cases - 1))
    modes = vt[:k]
    # scores of every case (train and test) as outputs of a scalar data set, trained the usual way
    flat_all = (coefficient_matrix(dataset, n_harmonics) / scales[None, :, None]).reshape(dataset.n_cases, -1)
    scores = (flat_all - mean) @ modes.T
    score_ds = Dataset(dataset.name, dict(dataset.inputs), {f"phase_pc{i}": scores[:, i] for i in range(k)},
                       list(dataset.case_ids), dict(dataset.source), split=dict(dataset.split))
    names = []
    ensembles = []
    for i in range(k):
        ens = train_ensemble(score_ds, f"phase_pc{i}", input_names=tuple(input_names), n_members=n_members,
                             seed=seed + 100 * i, progress=progress, **member_kwargs)
        ens.manifest["weights_hash"] = weights_fingerprint(ens)
        ens.save(out_dir / f"phase_pc{i}")
        names.append(f"phase_pc{i}")
        ensembles.append(ens)
    arrays = {"mean": mean, "modes": modes, "scales": scales}
    model = PhaseModel(mean, modes, scales, ensembles, n_harmonics, {})
    x_te = test.input_matrix(list(input_names))
    c_te = coefficient_matrix(test, n_harmonics)
    pred_te, _ = model.predict(x_te)
    # the truncation alone (no network): the floor of the reconstruction error
    flat_te = (c_te / scales[None, :, None]).reshape(test.n_cases, -1)
    c_trunc = model._unscale(mean + (flat_te - mean) @ modes.T @ modes)
    kconv = (dataset.source.get("kinematics") or {}).get("k_convention", "paper")
    manifest = {
        "format": FORMAT, "n_harmonics": int(n_harmonics), "quantities": list(QUANTITIES),
        "n_modes": k, "energy_kept": float(frac[k - 1]), "score_networks": names,
        "trained_on": {"dataset": dataset.name, "data_hash": dataset.manifest()["data_hash"],
                       "n_train": train.n_cases, "n_test": test.n_cases, "test_case_ids": list(test.case_ids)},
        "fidelity": dataset.source.get("fidelity", "unknown"), "label": dataset.source.get("label", dataset.name),
        "k_convention": kconv,
        "metrics": {"test": history_metrics(c_te, pred_te, x_te, k_convention=kconv, input_names=input_names),
                    "test_truncation_only": history_metrics(c_te, c_trunc, x_te, k_convention=kconv,
                                                            input_names=input_names)},
        "reference": "POD + neural networks: Hesthaven & Ubbiali (2018), J. Comput. Phys. 363:55-78",
        **{k_: v.tolist() for k_, v in arrays.items()}, "arrays_hash": _array_hash(arrays),
    }
    (out_dir / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")
    model.manifest = manifest
    return model
