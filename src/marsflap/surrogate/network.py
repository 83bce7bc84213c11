"""Numpy inference for the paper's mean-lift network and its ensemble (no torch at run time).

Architecture (Pohly et al. 2021, section 2.4.1, Fig. 3a): 3 inputs (AR, k, Re), two dense hidden
layers of 64 units, one output: 3*64 + 64 + 64*64 + 64 + 64 + 1 = 4481 weights.  Departures from the
paper, for derivative-based solvers: the activation is tanh (smooth, so Newton and optimisers see
continuous derivatives; the paper's Keras model does not state its activation), and the inputs are
normalised, with log10(Re) in place of Re.  Optionally (``log_output``, marsflap's choice for the
aerodynamic power coefficients, which span a factor of ~40 over the grid, roughly as k^3) the network
predicts ln(y) and the member returns exp of it, so a positive coefficient stays positive and the
relative (eq. 7) error is what the fit balances.  An ensemble of independently initialised members gives a
mean prediction and a spread (standard deviation) used as an uncertainty estimate.

All functions accept complex inputs (complex-step safe).
"""

import hashlib
import json
import zipfile
import zlib
from pathlib import Path

import numpy as np

#: the manifest keys Ensemble.load needs
REQUIRED_MANIFEST_KEYS = ("n_members", "n_layers", "activation", "input_names", "output_name", "weights_hash")
K_CONVENTIONS = ("paper", "consistent")


class ModelFileError(ValueError):
    """A surrogate model file is missing, unreadable, corrupt, truncated or does not match its
    manifest (weights_hash, k_convention).  The message names the file; the CLI reports it in one line."""


def weights_fingerprint(members):
    """SHA-256 over the weights and biases of ``members`` (in order), as recorded in a manifest's
    ``weights_hash`` and verified by :meth:`Ensemble.load`."""
    h = hashlib.sha256()
    for m in members:
        for w in m.weights + m.biases:
            h.update(np.ascontiguousarray(np.asarray(w, dtype=float)).tobytes())
    return "sha256:" + h.hexdigest()


def manifest_k_convention(manifest):
    """The k convention (form of eq. 13: 'paper' or 'consistent') the network's reduced-frequency
    input was trained in: the manifest's ``k_convention``, else that of its training data set
    (``trained_on.source.kinematics.k_convention``); None if neither says."""
    conv = manifest.get("k_convention")
    if conv is None:
        conv = (((manifest.get("trained_on") or {}).get("source") or {}).get("kinematics") or {}).get("k_convention")
    return conv

#: below this many elements np.tanh is used: the four in-place calls cost more than they save
_FAST_TANH_MIN_SIZE = 4096


def _tanh_of_half(z2):
    """tanh(z2 / 2) for a real array z2 = 2 z, as 1 - 2/(1 + exp(2 z)) in place (four calls): numpy's
    float64 exp is vectorised (SIMD) and its tanh is not, so this is ~2x faster than np.tanh on the
    (designs x 64) hidden layers that dominate sizing (the factor 2 is folded into the layer's weights,
    :meth:`MLP.predict`); exp(2 z) = inf for z > 355 gives exactly 1, exp -> 0 gives -1.  It agrees
    with np.tanh to 4e-16 (absolute; ``tests/surrogate/test_training.py``).  ``z2`` is overwritten."""
    with np.errstate(over="ignore"):
        np.exp(z2, out=z2)
    z2 += 1.0
    np.divide(2.0, z2, out=z2)
    return np.subtract(1.0, z2, out=z2)


def _tanh(z):
    """tanh(z): :func:`_tanh_of_half` of 2 z for real arrays of at least :data:`_FAST_TANH_MIN_SIZE`
    elements, else np.tanh (small arrays: one call beats four; complex inputs, complex step)."""
    if np.iscomplexobj(z) or z.size < _FAST_TANH_MIN_SIZE:
        return np.tanh(z)
    return _tanh_of_half(2.0 * z)


ACTIVATIONS = {
    "tanh": (_tanh, lambda z, a: 1.0 - a ** 2),
}


def input_features(x, log_inputs, x_shift, x_scale):
    """The models' input map: (feature (n, d), d feature / dx (n, d)) with feature = (g(x) - shift) / scale,
    g = log10 on the ``log_inputs`` columns, the identity on the others."""
    x = np.asarray(x)
    feat = np.where(log_inputs, np.log10(np.where(log_inputs, x, 1.0)), x)
    dfeat = np.where(log_inputs, 1.0 / (np.where(log_inputs, x, 1.0) * np.log(10.0)), 1.0)
    return (feat - x_shift) / x_scale, dfeat / x_scale


def normalised_training_data(x, y, log_inputs, log_output=False):
    """The models' training scaling: (z, t, x_shift, x_scale, y_shift, y_scale) with z the
    :func:`input_features` over the data's range ([-1, 1] per input) and t the standardised output
    (ln y first with ``log_output``; y must then be positive)."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if log_output:
        if np.any(~(y > 0)):
            raise ValueError(f"log_output needs positive targets; got min {np.min(y)!r}")
        y = np.log(y)
    log_inputs = np.asarray(log_inputs, dtype=bool)
    feat = np.where(log_inputs, np.log10(np.where(log_inputs, x, 1.0)), x)
    x_shift = 0.5 * (feat.max(axis=0) + feat.min(axis=0))
    x_scale = 0.5 * (feat.max(axis=0) - feat.min(axis=0))
    x_scale[x_scale == 0] = 1.0
    y_shift, y_scale = float(y.mean()), float(y.std() or 1.0)
    return (feat - x_shift) / x_scale, (y - y_shift) / y_scale, x_shift, x_scale, y_shift, y_scale


def read_manifest(json_path):
    """A model's JSON manifest (a dict); :class:`ModelFileError`, naming the file, when it is missing or
    not a readable JSON object."""
    try:
        manifest = json.loads(Path(json_path).read_text())
    except FileNotFoundError:
        raise ModelFileError(f"{json_path}: model manifest is missing") from None
    except (OSError, UnicodeDecodeError, ValueError) as err:
        raise ModelFileError(f"{json_path}: model manifest is not readable JSON "
                             f"({type(err).__name__}: {err}); restore or retrain the model") from None
    if not isinstance(manifest, dict):
        raise ModelFileError(f"{json_path}: model manifest is not a JSON object")
    return manifest


class MLP:
    """One trained member: affine input map, hidden tanh layers, linear output, output de-scaling
    (and exp of it when ``log_output``)."""

    def __init__(self, weights, biases, x_shift, x_scale, log_inputs, y_shift, y_scale, activation="tanh",
                 log_output=False):
        self.weights = [np.asarray(w, dtype=float) for w in weights]      # (n_in, n_out) each
        self.biases = [np.asarray(b, dtype=float) for b in biases]
        self.x_shift = np.asarray(x_shift, dtype=float)
        self.x_scale = np.asarray(x_scale, dtype=float)
        self.log_inputs = np.asarray(log_inputs, dtype=bool)
        self.y_shift = float(y_shift)
        self.y_scale = float(y_scale)
        self.activation = activation
        self.log_output = bool(log_output)
        #: the hidden layers' weights and biases times 2, for tanh(z) = _tanh_of_half(2 z) without the product
        self._doubled = [(2.0 * w, 2.0 * b) for w, b in zip(self.weights[:-1], self.biases[:-1])]

    @property
    def n_weights(self):
        return int(sum(w.size for w in self.weights) + sum(b.size for b in self.biases))

    def _features(self, x):
        return input_features(x, self.log_inputs, self.x_shift, self.x_scale)

    def predict(self, x, jacobian=False):
        """Prediction (n,) for inputs x (n, n_in); with ``jacobian`` also dy/dx (n, n_in)."""
        act, dact = ACTIVATIONS[self.activation]
        z, dz_dx = self._features(x)
        h = z
        derivs = []
        fast = self.activation == "tanh" and not np.iscomplexobj(z)
        for (w, b), (w2, b2) in zip(zip(self.weights[:-1], self.biases[:-1]), self._doubled):
            if fast and h.shape[0] * w.shape[1] >= _FAST_TANH_MIN_SIZE:
                pre = h @ w2                     # 2 z, so that tanh(z) takes four in-place calls
                pre += b2
                h = _tanh_of_half(pre)
            else:
                pre = h @ w
                pre += b
                h = act(pre)
            if jacobian:
                derivs.append(dact(None, h))
        y = (h @ self.weights[-1] + self.biases[-1])[:, 0]
        out = self.y_shift + self.y_scale * y
        if self.log_output:
            out = np.exp(out)
        if not jacobian:
            return out
        # back-propagate dy/dz for every sample: g (n, width)
        g = np.broadcast_to(self.weights[-1][:, 0], (z.shape[0], self.weights[-1].shape[0]))
        for w, d in zip(reversed(self.weights[:-1]), reversed(derivs)):
            g = (g * d) @ w.T
        jac = self.y_scale * g * dz_dx
        return out, (out[:, None] * jac if self.log_output else jac)

    def to_arrays(self, prefix):
        arrays = {f"{prefix}W{i}": w for i, w in enumerate(self.weights)}
        arrays.update({f"{prefix}b{i}": b for i, b in enumerate(self.biases)})
        arrays.update({f"{prefix}x_shift": self.x_shift, f"{prefix}x_scale": self.x_scale,
                       f"{prefix}log_inputs": self.log_inputs.astype(np.int8),
                       f"{prefix}y": np.array([self.y_shift, self.y_scale]),
                       f"{prefix}log_output": np.array(int(self.log_output), dtype=np.int8)})
        return arrays

    @classmethod
    def from_arrays(cls, arrays, prefix, n_layers, activation):
        w = [arrays[f"{prefix}W{i}"] for i in range(n_layers)]
        b = [arrays[f"{prefix}b{i}"] for i in range(n_layers)]
        y = arrays[f"{prefix}y"]
        log_output = bool(arrays[f"{prefix}log_output"]) if f"{prefix}log_output" in arrays else False
        return cls(w, b, arrays[f"{prefix}x_shift"], arrays[f"{prefix}x_scale"],
                   arrays[f"{prefix}log_inputs"].astype(bool), y[0], y[1], activation, log_output)


class Ensemble:
    """Members of the same architecture; the prediction is their mean, the spread their std."""

    def __init__(self, members, input_names, output_name, manifest=None):
        self.members = list(members)
        self.input_names = list(input_names)
        self.output_name = output_name
        self.manifest = manifest or {}

    @property
    def k_convention(self):
        """Form of eq. 13 the reduced-frequency input was trained in (see :func:`manifest_k_convention`)."""
        return manifest_k_convention(self.manifest)

    @property
    def domain(self):
        """Training domain {input: (low, high)} from the manifest (empty if unknown)."""
        return {k: tuple(v) for k, v in self.manifest.get("training_domain", {}).items()}

    def predict(self, x, jacobian=False):
        """Mean and std over members for inputs x (n, n_in); with ``jacobian`` also their
        derivatives d mean/dx and d std/dx, each (n, n_in)."""
        x = np.atleast_2d(x)
        if not jacobian:
            ys = np.array([m.predict(x) for m in self.members])
            mean = ys.mean(axis=0)
            return mean, np.sqrt(np.mean((ys - mean) ** 2, axis=0))
        res = [m.predict(x, jacobian=True) for m in self.members]
        ys = np.array([r[0] for r in res])
        js = np.array([r[1] for r in res])
        mean = ys.mean(axis=0)
        dmean = js.mean(axis=0)
        dev = ys - mean
        var = np.mean(dev ** 2, axis=0)
        std = np.sqrt(var)
        safe = np.where(np.real(std) > 1e-300, std, 1.0)
        dstd = np.where((np.real(std) > 1e-300)[:, None],
                        np.mean(dev[:, :, None] * (js - dmean), axis=0) / safe[:, None], 0.0)
        return mean, std, dmean, dstd

    def save(self, path):
        """Write ``<path>.npz`` (weights) and ``<path>.json`` (manifest, with the ``weights_hash``
        that :meth:`load` verifies)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {}
        for i, m in enumerate(self.members):
            arrays.update(m.to_arrays(f"m{i}_"))
        np.savez(path.with_suffix(".npz"), **arrays)
        manifest = dict(self.manifest)
        manifest.update({"n_members": len(self.members), "n_layers": len(self.members[0].weights),
                         "activation": self.members[0].activation, "input_names": self.input_names,
                         "output_name": self.output_name,
                         "weights_per_member": self.members[0].n_weights,
                         "weights_hash": weights_fingerprint(self.members)})
        self.manifest = manifest
        path.with_suffix(".json").write_text(json.dumps(manifest, indent=2) + "\n")

    @classmethod
    def load(cls, path):
        """Read ``<path>.json`` and ``<path>.npz``.  Raises :class:`ModelFileError`, naming the file,
        when either is missing, unreadable, corrupt or truncated, when the manifest lacks a needed
        key (``k_convention`` too, for a network with a reduced-frequency input), or when the
        weights do not match the manifest's ``weights_hash``."""
        path = Path(path)
        json_path, npz_path = path.with_suffix(".json"), path.with_suffix(".npz")
        manifest = read_manifest(json_path)
        missing = [k for k in REQUIRED_MANIFEST_KEYS if k not in manifest]
        if missing:
            raise ModelFileError(f"{json_path}: model manifest lacks {', '.join(missing)}; "
                                 f"retrain the model with marsflap train")
        if "reduced_frequency" in manifest["input_names"]:
            conv = manifest_k_convention(manifest)
            if conv not in K_CONVENTIONS:
                raise ModelFileError(
                    f"{json_path}: model manifest does not say which form of eq. 13 its reduced_frequency "
                    f"was trained in (k_convention = {conv!r}; allowed: 'paper', 'consistent'); "
                    f"add \"k_convention\" to the manifest or retrain the model")
        if npz_path.is_file() and not zipfile.is_zipfile(npz_path):
            raise ModelFileError(f"{npz_path}: model weights are corrupt or truncated (not an npz/zip archive); "
                                 f"restore or retrain the model")
        try:
            with np.load(npz_path, allow_pickle=False) as arrays:
                members = [MLP.from_arrays(arrays, f"m{i}_", manifest["n_layers"], manifest["activation"])
                           for i in range(manifest["n_members"])]
        except FileNotFoundError:
            raise ModelFileError(f"{npz_path}: model weights file is missing") from None
        except (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError, KeyError, TypeError) as err:
            raise ModelFileError(f"{npz_path}: model weights are corrupt or truncated "
                                 f"({type(err).__name__}: {err}); restore or retrain the model") from None
        digest = weights_fingerprint(members)
        if digest != manifest["weights_hash"]:
            raise ModelFileError(f"{npz_path}: weights do not match the weights_hash of {json_path.name} "
                                 f"(recorded {manifest['weights_hash'][:19]}..., file {digest[:19]}...); "
                                 f"the weights were edited or damaged: restore or retrain the model")
        return cls(members, manifest["input_names"], manifest["output_name"], manifest)
