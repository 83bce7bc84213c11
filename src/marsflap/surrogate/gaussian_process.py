"""Gaussian-process regression of a campaign output, a drop-in for the network ensembles (issue 22).

Why: with 270 NS cases over five inputs, the 5-64-64-1 ensembles matched their training cases to 0.4 %
and the held-out cases only to about 2 % (<CL> mean, eq. 7), and cross-validating their size and weight
decay did not close the gap (``docs/ns_database.md``).  A Gaussian process with one length scale per
input (automatic relevance determination) is the standard regression for a smooth response sampled at a
few hundred points (Rasmussen & Williams 2006, *Gaussian Processes for Machine Learning*, MIT Press,
ch. 2 and 5), and it gives a posterior standard deviation that the adaptive sampling can use as its
disagreement.

Model (Rasmussen & Williams 2006):

* inputs mapped as the networks' (:func:`marsflap.surrogate.network.input_features`: log10 where
  flagged, then affine to [-1, 1] over the training data), output t = (g(y) - shift) / scale with
  g = ln (``log_output``, positive coefficients: the fit then balances relative errors, eq. 7) or the
  identity;
* prior covariance Matern 5/2 with ARD (eq. 4.17): k(z, z') = s_f^2 (1 + s + s^2/3) exp(-s),
  s = sqrt(5) |(z - z') / l|, plus noise s_n^2 on the training cases;
* hyperparameters (l_1..l_d, s_f, s_n) maximise the log marginal likelihood (eq. 5.8) by L-BFGS-B
  from two starts (:func:`fit_hyperparameters`);
* posterior mean m(z) = k_*^T alpha, alpha = K^-1 t (eq. 2.25), variance v = s_f^2 - k_*^T K^-1 k_*
  (eq. 2.26, the latent function, without the noise; as s_f^2 - |L^-1 k_*|^2 with the Cholesky factor
  L of K, Algorithm 2.1), both with exact input derivatives
  (dk/dz = -(5/3) s_f^2 (1 + s) exp(-s) (z - z') / l^2);
* in the output's units: y = g^-1(shift + scale m) and std = scale sqrt(v) dy/dm (first order; for ln,
  y scale sqrt(v)).

:class:`GaussianProcessModel` has the interface of :class:`~marsflap.surrogate.network.Ensemble` that
sizing and power use (``predict(x, jacobian)`` -> mean, std[, dmean, dstd]; ``members[0].predict``;
``manifest``, ``domain``, ``k_convention``), so a model directory may hold either;
:func:`load_surrogate` reads whichever a file is.  Complex inputs are continued to first order with the
exact Jacobian (complex step stays exact).
"""

import hashlib
import json
import zipfile
import zlib
from pathlib import Path

import numpy as np
from scipy.linalg import cho_factor, cho_solve, solve_triangular
from scipy.optimize import minimize

from .network import (Ensemble, ModelFileError, input_features, manifest_k_convention, normalised_training_data,
                      read_manifest)

FAMILY = "gaussian-process"
#: predictions are made in blocks of this many points (the kernel derivatives are (block, n_train, d))
PREDICT_BLOCK = 2048
#: smallest posterior variance (standardised): below it the variance is round-off, its slope taken as 0
VARIANCE_FLOOR = 1e-30
#: bounds of the log hyperparameters (length scales on the [-1, 1] features, s_f and s_n on the
#: standardised output)
LOG_LENGTH_BOUNDS, LOG_SIGNAL_BOUNDS, LOG_NOISE_BOUNDS = (-4.0, 4.0), (-6.0, 4.0), (-12.0, 0.0)


def matern52(z1, z2, length_scales, signal_std):
    """Matern 5/2 ARD covariance (n1, n2) and, per pair, the factor -(5/3) s_f^2 (1 + s) exp(-s) of its
    gradient in z1 (times (z1 - z2) / l^2)."""
    d = (z1[:, None, :] - z2[None, :, :]) / length_scales
    s = np.sqrt(5.0 * np.sum(d * d, axis=2))
    e = signal_std ** 2 * np.exp(-s)
    return e * (1.0 + s + s * s / 3.0), -(5.0 / 3.0) * e * (1.0 + s)


def negative_log_marginal_likelihood(log_params, z, t):
    """-log p(t | z, theta) (Rasmussen & Williams eq. 5.8) at theta = exp(log_params) = (l_1..l_d, s_f, s_n)."""
    d = z.shape[1]
    ls, sf, sn = np.exp(log_params[:d]), np.exp(log_params[d]), np.exp(log_params[d + 1])
    K = matern52(z, z, ls, sf)[0] + (sn ** 2 + 1e-10) * np.eye(len(z))
    try:
        c = cho_factor(K, lower=True)
    except np.linalg.LinAlgError:
        return 1e10
    return float(0.5 * t @ cho_solve(c, t) + np.sum(np.log(np.diag(c[0]))) + 0.5 * len(t) * np.log(2 * np.pi))


def fit_hyperparameters(z, t, starts=(0.5, 2.0)):
    """(length scales, s_f, s_n) maximising the marginal likelihood of standardised targets ``t`` at
    features ``z``: L-BFGS-B from each start length scale (s_f 1, s_n 0.01), the best kept."""
    d = z.shape[1]
    bounds = [LOG_LENGTH_BOUNDS] * d + [LOG_SIGNAL_BOUNDS, LOG_NOISE_BOUNDS]
    best = None
    for ls0 in starts:
        p0 = np.r_[np.full(d, np.log(ls0)), 0.0, np.log(0.01)]
        r = minimize(negative_log_marginal_likelihood, p0, args=(z, t), method="L-BFGS-B", bounds=bounds)
        if best is None or r.fun < best.fun:
            best = r
    p = best.x
    return np.exp(p[:d]), float(np.exp(p[d])), float(np.exp(p[d + 1]))


class _MeanPredictor:
    """``members[0]`` of a GP model: the posterior mean alone (the cheap estimate sizing's guess uses)."""

    def __init__(self, model):
        self._model = model

    def predict(self, x):
        return self._model.predict(x)[0]


class GaussianProcessModel(Ensemble):
    """A fitted Gaussian process of one output (module docstring), with the Ensemble interface."""

    def __init__(self, arrays, input_names, output_name, manifest=None):
        self.arrays = {k: np.asarray(v) for k, v in arrays.items()}
        a = self.arrays
        self.log_inputs = a["log_inputs"].astype(bool)
        self.x_shift, self.x_scale = a["x_shift"].astype(float), a["x_scale"].astype(float)
        self.length_scales = a["length_scales"].astype(float)
        self.signal_std, self.noise_std, self.y_shift, self.y_scale = (float(v) for v in a["scalars"])
        self.log_output = bool(a["log_output"])
        super().__init__([_MeanPredictor(self)], input_names, output_name, manifest)

    @classmethod
    def fit(cls, x, y, input_names, output_name, log_inputs, log_output=False, manifest=None):
        """The GP of targets ``y`` (n,) at inputs ``x`` (n, d), hyperparameters by marginal likelihood."""
        z, t, x_shift, x_scale, y_shift, y_scale = normalised_training_data(x, y, log_inputs, log_output)
        log_inputs = np.asarray(log_inputs, dtype=bool)
        ls, sf, sn = fit_hyperparameters(z, t)
        K = matern52(z, z, ls, sf)[0] + (sn ** 2 + 1e-10) * np.eye(len(z))
        c = cho_factor(K, lower=True)
        arrays = {"z_train": z, "alpha": cho_solve(c, t), "L": np.tril(c[0]),
                  "length_scales": ls, "scalars": np.array([sf, sn, y_shift, y_scale]), "x_shift": x_shift,
                  "x_scale": x_scale, "log_inputs": log_inputs.astype(np.int8),
                  "log_output": np.array(int(log_output), dtype=np.int8)}
        return cls(arrays, input_names, output_name, manifest)

    def predict(self, x, jacobian=False):
        """Posterior mean and std (n,) at inputs x (n, d); with ``jacobian`` also d mean/dx and d std/dx
        (n, d).  Complex x: first-order continuation with the exact Jacobian."""
        x = np.atleast_2d(x)
        if np.iscomplexobj(x):
            mean, std, dmean, dstd = self.predict(np.real(x), jacobian=True)
            im = np.imag(x)
            mean, std = mean + 1j * np.sum(dmean * im, axis=1), std + 1j * np.sum(dstd * im, axis=1)
            return (mean, std, dmean, dstd) if jacobian else (mean, std)
        parts = [self._predict_block(x[i:i + PREDICT_BLOCK], jacobian) for i in range(0, len(x), PREDICT_BLOCK)]
        return tuple(np.concatenate(p) for p in zip(*parts))

    def _predict_block(self, x, jacobian):
        a = self.arrays
        z, dz_dx = input_features(x, self.log_inputs, self.x_shift, self.x_scale)
        k, g = matern52(z, a["z_train"], self.length_scales, self.signal_std)
        m = k @ a["alpha"]
        # v = s_f^2 - |L^-1 k_*|^2 (K = L L^T): better conditioned than k_*^T K^-1 k_* with K^-1 formed
        u = solve_triangular(a["L"], k.T, lower=True)
        var = self.signal_std ** 2 - np.sum(u * u, axis=0)
        floored = var <= VARIANCE_FLOOR                   # at a training point, to round-off
        sd = np.sqrt(np.maximum(var, VARIANCE_FLOOR))
        y = self.y_shift + self.y_scale * m
        mean = np.exp(y) if self.log_output else y
        dy_dm = self.y_scale * (mean if self.log_output else 1.0)
        std = dy_dm * sd
        if not jacobian:
            return mean, std
        diff = (z[:, None, :] - a["z_train"][None, :, :]) / self.length_scales ** 2
        dk_dz = g[:, :, None] * diff                          # (b, n_train, d)
        dm_dz = np.einsum("j,bjd->bd", a["alpha"], dk_dz)
        w = solve_triangular(a["L"], u, lower=True, trans="T").T          # K^-1 k_* per point
        dvar_dz = -2.0 * np.einsum("bj,bjd->bd", w, dk_dz)
        dmean = (dy_dm[:, None] if np.ndim(dy_dm) else dy_dm) * dm_dz * dz_dx
        dsd = np.where(floored[:, None], 0.0, dvar_dz / (2.0 * sd[:, None]) * dz_dx)
        if self.log_output:          # std = y_scale exp(y) sd: d/dx = y_scale (dmean sd + exp(y) dsd)
            dstd = self.y_scale * (dmean * sd[:, None] + mean[:, None] * dsd)
        else:
            dstd = self.y_scale * dsd
        return mean, std, dmean, dstd

    def with_input_map(self, x_shift, x_scale):
        """A copy reading its inputs with another affine map (an exact change of units, e.g. deg -> rad)."""
        return GaussianProcessModel({**self.arrays, "x_shift": np.asarray(x_shift, dtype=float),
                                     "x_scale": np.asarray(x_scale, dtype=float)},
                                    self.input_names, self.output_name, json.loads(json.dumps(self.manifest)))

    def fingerprint(self):
        """SHA-256 of the arrays that define the predictions but not the input map (which a unit change
        rewrites exactly): the ``weights_hash`` :meth:`load` verifies."""
        h = hashlib.sha256()
        for key in ("z_train", "alpha", "L", "length_scales", "scalars", "log_inputs", "log_output"):
            h.update(np.ascontiguousarray(self.arrays[key], dtype=float).tobytes())
        return "sha256:" + h.hexdigest()

    def save(self, path):
        """``<path>.npz`` (arrays) and ``<path>.json`` (manifest with family, names and weights_hash)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(path.with_suffix(".npz"), **self.arrays)
        self.manifest = {**self.manifest, "family": FAMILY, "input_names": self.input_names,
                         "output_name": self.output_name, "n_train": int(len(self.arrays["alpha"])),
                         "weights_hash": self.fingerprint()}
        path.with_suffix(".json").write_text(json.dumps(self.manifest, indent=2) + "\n")

    @classmethod
    def load(cls, path):
        """Read a saved GP; :class:`ModelFileError`, naming the file, when it is missing, corrupt or does not
        match its manifest's weights_hash."""
        path = Path(path)
        manifest = read_manifest(path.with_suffix(".json"))
        npz = path.with_suffix(".npz")
        try:
            with np.load(npz, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
            model = cls(arrays, manifest["input_names"], manifest["output_name"], manifest)
        except FileNotFoundError:
            raise ModelFileError(f"{npz}: model arrays file is missing") from None
        except (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError, KeyError, TypeError) as err:
            raise ModelFileError(f"{npz}: model arrays are corrupt or truncated ({type(err).__name__}: {err}); "
                                 "restore or refit the model") from None
        if model.fingerprint() != manifest.get("weights_hash"):
            raise ModelFileError(f"{npz}: arrays do not match the weights_hash of {path.with_suffix('.json').name}; "
                                 "restore or refit the model")
        if "reduced_frequency" in model.input_names and manifest_k_convention(manifest) not in ("paper", "consistent"):
            raise ModelFileError(f"{path.with_suffix('.json')}: the manifest does not say which form of eq. 13 "
                                 "its reduced_frequency was fitted in (k_convention)")
        return model


def load_surrogate(path):
    """The model saved at ``path`` (``<path>.json`` + ``.npz``): a :class:`GaussianProcessModel` where the
    manifest's family says so, else a network :class:`~marsflap.surrogate.network.Ensemble`."""
    path = Path(path)
    try:
        family = read_manifest(path.with_suffix(".json")).get("family")
    except ModelFileError:               # Ensemble.load names what is wrong with the file
        family = None
    return GaussianProcessModel.load(path) if family == FAMILY else Ensemble.load(path)
