"""Training of the mean-lift (and power-coefficient) networks with torch (the ``train`` extra).

Reproduces section 2.4.1 of Pohly et al. (2021): 100 of the 125 cases train a 3-64-64-1 network,
the other 25 test it with the paper's eq. 7 error, |y_true - y_pred| / |y_true| x 100 (paper: max
8.8 %, min 0.14 %, mean 2.5 % on NS data).  Inputs are normalised (log10 Re), activation tanh
(see :mod:`marsflap.surrogate.network`).  Each member starts from its own seed; the optimiser is
Adam followed by full-batch L-BFGS on the mean-squared error of the normalised output, with a small
L2 weight penalty.  Only this module imports torch; inference is numpy.
"""

import datetime
import numpy as np

from .. import __version__
from . import network
from .network import MLP, Ensemble


#: inputs normalised on a log scale: Re (log-spaced grid) and the rotation shape delta (sampled in log,
#: :mod:`marsflap.campaign.adaptive_sampling`); for the three inputs this is (False, False, True) as before
LOG_INPUTS = ("Re", "delta")


def _require_torch():
    try:
        import torch
    except ImportError as err:       # pragma: no cover - exercised where torch is missing
        raise ImportError("training needs torch: pip install 'marsflap[train]' "
                          "(CPU wheel: pip install torch --index-url https://download.pytorch.org/whl/cpu)") from err
    return torch


def eq7_errors(y_true, y_pred):
    """The paper's eq. 7 percent differences and their max / min / mean."""
    diff = np.abs(np.asarray(y_true) - np.asarray(y_pred)) / np.abs(np.asarray(y_true)) * 100.0
    return {"max_percent": float(diff.max()), "min_percent": float(diff.min()),
            "mean_percent": float(diff.mean()), "n_cases": int(diff.size)}


def train_member(x, y, seed, hidden=(64, 64), log_inputs=(False, False, True), adam_steps=1500,
                 lbfgs_steps=300, weight_decay=1e-6, threads=1, log_output=False):
    """Fit one MLP to inputs x (n, 3) and targets y (n,); returns a numpy :class:`MLP`.
    ``log_output``: fit ln(y) (y must be positive; see :mod:`marsflap.surrogate.network`).

    ``threads=1`` because these tiny full-batch problems run slower with more threads on a shared
    2-core machine (measured: ~4 s per member with one thread, minutes with contention)."""
    torch = _require_torch()
    torch.set_num_threads(threads)
    torch.manual_seed(seed)
    z, t, x_shift, x_scale, y_shift, y_scale = network.normalised_training_data(x, y, log_inputs, log_output)
    log_inputs = np.asarray(log_inputs, dtype=bool)
    X = torch.tensor(z, dtype=torch.float64)
    Y = torch.tensor(t[:, None], dtype=torch.float64)

    sizes = [x.shape[1], *hidden, 1]
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]).double())
        if i < len(sizes) - 2:
            layers.append(torch.nn.Tanh())
    model = torch.nn.Sequential(*layers)
    params = list(model.parameters())

    def loss_fn():
        mse = torch.mean((model(X) - Y) ** 2)
        l2 = sum(torch.sum(p ** 2) for n, p in model.named_parameters() if n.endswith("weight"))
        return mse + weight_decay * l2

    opt = torch.optim.Adam(params, lr=3e-3)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, adam_steps)
    for _ in range(adam_steps):
        opt.zero_grad()
        loss = loss_fn()
        loss.backward()
        opt.step()
        sched.step()
    lbfgs = torch.optim.LBFGS(params, lr=1.0, max_iter=lbfgs_steps, tolerance_grad=1e-12,
                              tolerance_change=1e-15, history_size=50, line_search_fn="strong_wolfe")

    def closure():
        lbfgs.zero_grad()
        loss = loss_fn()
        loss.backward()
        return loss

    lbfgs.step(closure)
    linear = [m for m in model if isinstance(m, torch.nn.Linear)]
    weights = [m.weight.detach().numpy().T.copy() for m in linear]
    biases = [m.bias.detach().numpy().copy() for m in linear]
    return MLP(weights, biases, x_shift, x_scale, log_inputs, y_shift, y_scale, "tanh", log_output)


def _check_inputs(dataset, input_names, k_convention, log_inputs):
    """(k convention, log-input flags) of a fit of ``dataset`` over ``input_names`` (see :func:`train_ensemble`)."""
    if k_convention is None:
        k_convention = (dataset.source.get("kinematics") or {}).get("k_convention")
    if "reduced_frequency" in input_names and k_convention not in network.K_CONVENTIONS:
        raise ValueError(f"data set {dataset.name!r} does not say in which form of eq. 13 its reduced_frequency "
                         f"is given (k_convention = {k_convention!r}; allowed: 'paper', 'consistent'); set "
                         f"source['kinematics']['k_convention'] in its JSON manifest or pass k_convention")
    if log_inputs is None:                         # Re (and delta) on a log scale, whatever the inputs
        log_inputs = tuple(n in LOG_INPUTS for n in input_names)
    if len(log_inputs) != len(input_names):
        raise ValueError(f"log_inputs = {log_inputs!r} needs one flag per input ({', '.join(input_names)})")
    return k_convention, tuple(log_inputs)


def _training_cases(dataset, output, input_names):
    train, test = dataset.train_test()
    x_tr = train.input_matrix(list(input_names))
    y_tr = train.outputs[output]
    ok = np.isfinite(y_tr)
    if not ok.any():
        raise ValueError(f"data set {dataset.name!r} has no values of output {output!r} to train on")
    return train, test, x_tr[ok], y_tr[ok]


def _model_manifest(model, dataset, output, input_names, k_convention, architecture, x_tr, y_tr, test, extra):
    """The manifest of a fitted model (network ensemble or Gaussian process): data, metrics, domain, k
    convention and averaging window; ``extra`` adds family-specific keys."""
    mean_tr, _ = model.predict(x_tr)
    mean_te, std_te = model.predict(test.input_matrix(list(input_names)))
    y_te = test.outputs[output]
    manifest = dataset.manifest()
    return {
        "marsflap_version": __version__,
        "created": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "architecture": architecture,
        "trained_on": {"dataset": dataset.name, "data_hash": manifest["data_hash"],
                       "source": dataset.source, "n_train": int(len(y_tr)), "n_test": test.n_cases,
                       "split_seed": dataset.split.get("seed"),
                       "test_case_ids": list(test.case_ids)},
        "fidelity": dataset.source.get("fidelity", "unknown"),
        "k_convention": k_convention,
        "averaging": dataset.source.get("averaging", "not stated by the data set"),
        "label": dataset.source.get("label", dataset.name),
        "training_domain": {k: [float(np.min(dataset.inputs[k])), float(np.max(dataset.inputs[k]))]
                            for k in input_names},
        **extra,
        "metrics": {
            "test_eq7": eq7_errors(y_te, mean_te),
            "train_eq7": eq7_errors(y_tr, mean_tr),
            "test_mean_ensemble_std": float(np.mean(std_te)),
            "paper_test_eq7": {"max_percent": 8.8, "min_percent": 0.14, "mean_percent": 2.5,
                               "note": "Pohly et al. 2021, section 2.4.1, on their NS data"},
        },
    }


def train_ensemble(dataset, output="CL", input_names=("aspect_ratio", "reduced_frequency", "Re"),
                   n_members=5, seed=0, hidden=(64, 64), progress=False, k_convention=None, **member_kwargs):
    """Train an ensemble on the training cases of ``dataset`` for ``output``; test on its held-out
    cases.  Returns an :class:`Ensemble` whose manifest records data, metrics, domain, the k
    convention (form of eq. 13) of its reduced-frequency input and the averaging window of the data.

    ``k_convention``: 'paper' or 'consistent'; by default the data set's
    ``source['kinematics']['k_convention']``.  A data set with a reduced-frequency input that says
    neither is refused: the sizing loop maps its k onto the network's (same motion), so it must know."""
    k_convention, member_kwargs["log_inputs"] = _check_inputs(dataset, input_names, k_convention,
                                                              member_kwargs.get("log_inputs"))
    _, test, x_tr, y_tr = _training_cases(dataset, output, input_names)
    seeds = [seed + i for i in range(n_members)]
    iterator = seeds
    if progress:
        from tqdm import tqdm
        iterator = tqdm(seeds, desc=f"training {output}", unit="member")
    members = [train_member(x_tr, y_tr, s, hidden=hidden, **member_kwargs) for s in iterator]
    ens = Ensemble(members, input_names, output)
    ens.manifest = _model_manifest(
        ens, dataset, output, input_names, k_convention,
        f"{len(input_names)}-" + "-".join(map(str, hidden)) + "-1", x_tr, y_tr, test,
        {"member_seeds": seeds,
         "hyperparameters": {"hidden": list(hidden), "activation": "tanh",
                             **{k: v for k, v in member_kwargs.items() if k != "log_inputs"}}})
    return ens


def train_gaussian_process(dataset, output="CL", input_names=("aspect_ratio", "reduced_frequency", "Re"),
                           log_output=False, k_convention=None, log_inputs=None):
    """A :class:`~marsflap.surrogate.gaussian_process.GaussianProcessModel` of ``output`` on the training
    cases of ``dataset`` (hyperparameters by marginal likelihood; no torch), tested on its held-out cases,
    with the manifest of :func:`train_ensemble`."""
    from .gaussian_process import GaussianProcessModel
    k_convention, log_inputs = _check_inputs(dataset, input_names, k_convention, log_inputs)
    _, test, x_tr, y_tr = _training_cases(dataset, output, input_names)
    gp = GaussianProcessModel.fit(x_tr, y_tr, list(input_names), output, log_inputs, log_output)
    gp.manifest = _model_manifest(
        gp, dataset, output, input_names, k_convention, f"Gaussian process (Matern 5/2, ARD) on {len(y_tr)} cases",
        x_tr, y_tr, test,
        {"family": "gaussian-process",
         "hyperparameters": {"length_scales": gp.length_scales.tolist(), "signal_std": gp.signal_std,
                             "noise_std": gp.noise_std, "log_output": bool(log_output),
                             "log_inputs": list(map(bool, log_inputs))}})
    return gp


def weights_fingerprint(ensemble):
    """SHA-256 of the weights, to tell retrained networks apart (``network.weights_fingerprint``,
    which :meth:`Ensemble.load` verifies)."""
    return network.weights_fingerprint(ensemble.members)
