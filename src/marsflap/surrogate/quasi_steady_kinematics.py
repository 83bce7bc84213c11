"""LOW FIDELITY five-input model: the quasi-steady blade-element model over (AR, k, Re, A, delta).

Issue 22 makes the pitch amplitude A and the rotation shape delta of eq. 4 (Pohly et al. 2021,
alpha(t) = A tanh(delta sin 2 pi f t)/tanh(delta)) model inputs.  No five-input Navier-Stokes model
exists yet; this one builds and tests the path with a real, cheap source: the quasi-steady model of
:mod:`marsflap.physics.quasi_steady` evaluated at any A and delta (its kinematics are eq. 3-4 with
those parameters), sampled on a scrambled Sobol sequence (Owen scrambling; scipy.stats.qmc) over the
issue's box A in [25, 65] deg, delta in [0.5, 5] and the paper's (AR, k, Re) training box (Re
log-uniform).  It trains, with the existing code (:func:`marsflap.surrogate.build.train_model`,
:func:`marsflap.surrogate.phase_model.train_phase_model`), small ensembles of the <CL> and C_P networks
and of the phase model (POD + networks), all with inputs (aspect_ratio, reduced_frequency, Re,
pitch_amplitude [rad], delta), shipped as the registered model 'quasi-steady-kinematics'.  Every label
says "low fidelity"; its stated error is the held-out eq. 7 error of its manifests.

Rebuild: ``python -m marsflap.surrogate.quasi_steady_kinematics --out src/marsflap/surrogate/data/quasi_steady_kinematics``
(needs torch; about a minute on one core).
"""

import argparse
import json
from pathlib import Path

import numpy as np

from ..physics import moment_harmonics as mh
from ..physics import quasi_steady
from . import grid
from .dataset import Dataset

#: the networks' inputs, in this order (names and units of the variable table: pitch_amplitude in rad)
INPUT_NAMES = grid.INPUT_NAMES + ("pitch_amplitude", "delta")
#: the sampled box: the paper's (AR, k, Re) and issue 22's A, delta
DOMAIN = {**grid.TRAINING_DOMAIN, "pitch_amplitude": (float(np.radians(25.0)), float(np.radians(65.0))),
          "delta": (0.5, 5.0)}
#: inputs normalised in log10 (Re, as for the three-input networks)
LOG_INPUTS = (False, False, True, False, False)
OUTPUTS = ("CL", "CP_aero_flap", "CP_aero_pitch")
LABEL = quasi_steady.FIDELITY_LABEL + ", five inputs (AR, k, Re, pitch amplitude A, delta of eq. 4)"
#: the size of the shipped model: Sobol cases (plus the 32 corners), held-out cases, and per part (the
#: cycle-mean networks; the phase model's score networks) members, hidden layers, Adam and L-BFGS steps;
#: the phase model's modes and harmonics.  The POD of the phase data decays slowly over the five inputs
#: (12 modes leave 1.4e-4 of the variance, 6 leave 4e-3): 12 small score networks, not 6 larger ones
BUILD = {"n_cases": 256, "n_test": 40, "seed": 22,
         "means": {"n_members": 3, "hidden": (32, 32), "adam_steps": 800, "lbfgs_steps": 300},
         "phase": {"n_members": 2, "hidden": (24, 24), "adam_steps": 300, "lbfgs_steps": 150},
         "max_modes": 12, "n_harmonics": 8}
SAMPLES_PER_PERIOD = 400
N_SPAN = 24


def sample(n_cases, seed=BUILD["seed"]):
    """(32 + n_cases, 5) inputs in :data:`INPUT_NAMES` order: the 2^5 corners of :data:`DOMAIN` (so that
    the training domain of the manifests is the whole box and its edges are not extrapolated) followed
    by a scrambled Sobol sequence of ``n_cases`` points mapped onto it (Re log-uniform)."""
    import itertools

    from scipy.stats import qmc
    corners = np.array(list(itertools.product((0.0, 1.0), repeat=len(INPUT_NAMES))))
    u = np.vstack([corners, qmc.Sobol(d=len(INPUT_NAMES), scramble=True, seed=seed).random(n_cases)])
    x = np.empty_like(u)
    for j, name in enumerate(INPUT_NAMES):
        lo, hi = DOMAIN[name]
        x[:, j] = np.exp(np.log(lo) + u[:, j] * np.log(hi / lo)) if LOG_INPUTS[j] else lo + u[:, j] * (hi - lo)
    return x


def _source(kind):
    return {"kind": "quasi-steady blade-element model", "fidelity": "low", "label": LABEL,
            "solver": "marsflap.physics.quasi_steady",
            "resolution": {"samples_per_period": SAMPLES_PER_PERIOD, "span_stations": N_SPAN},
            "kinematics": {"k_convention": "paper", "kappa": 0.01, "inputs": "pitch_amplitude (rad) and delta vary",
                           "mapping": "eq. 3-4 and 13-14 of Pohly et al. 2021"},
            "design": {"kind": "scrambled Sobol sequence (scipy.stats.qmc.Sobol)", "domain": DOMAIN,
                       "log_inputs": [n for n, lg in zip(INPUT_NAMES, LOG_INPUTS) if lg]},
            "averaging": ("cycle means over the first two periods (eq. 2); the quasi-steady model has no "
                          "start-up" if kind == "means" else "one period of point samples (periodic from the start)")}


def generate(n_cases=BUILD["n_cases"], n_test=BUILD["n_test"], seed=BUILD["seed"],
             n_harmonics=BUILD["n_harmonics"]):
    """The scalar data set (<CL>, C_P flap and pitch; eq. 2, 15-17) and the phase data set (Fourier
    coefficients of C_L, C_M,flap, C_M,pitch) of the quasi-steady model at the :func:`sample` points
    (corners and Sobol points), with the same held-out split of ``n_test`` cases.  Returns
    ``(means, phase)``."""
    from .phase_model import phase_dataset
    x = sample(n_cases, seed)
    ids = [f"qsk{i:03d}" for i in range(len(x))]
    rows, coeffs = [], []
    for ar, k, re, A, delta in x:
        kin = dict(pitch_amplitude=A, delta=delta)
        rows.append(quasi_steady.evaluate(ar, k, re, samples_per_period=SAMPLES_PER_PERIOD, n_span=N_SPAN, **kin))
        cm_f, cm_p, h = mh.quasi_steady_moment_harmonics(ar, k, re, n_harmonics, n_span=N_SPAN, **kin)
        coeffs.append([mh.harmonics_from_samples(h["CL"], n_harmonics), cm_f, cm_p])
    inputs = {n: x[:, j] for j, n in enumerate(INPUT_NAMES)}
    means = Dataset(name="quasi_steady_kinematics", inputs=inputs,
                    outputs={o: np.array([r[o] for r in rows]) for o in OUTPUTS}, case_ids=ids,
                    source=_source("means"))
    means.make_split(n_test, seed)
    phase = phase_dataset("quasi_steady_kinematics_phase", inputs, np.array(coeffs), ids, _source("phase"),
                          n_harmonics)
    phase.split = dict(means.split)
    return means, phase


def build_model(out_dir, parts=("means", "phase"), **overrides):
    """Generate the data (:func:`generate`) and train the model into ``out_dir`` with the existing
    training code at the size of :data:`BUILD` (``overrides`` change it): ``parts`` 'means' (the <CL> and
    C_P networks) and 'phase' (the phase model).  Returns {output: held-out eq. 7 errors} and
    {'phase': the phase model's held-out metrics} of the parts trained."""
    from .build import train_model
    from .phase_model import train_phase_model
    b = dict(BUILD, **overrides)
    means, phase = generate(b["n_cases"], b["n_test"], b["seed"], b["n_harmonics"])
    metrics = {}
    for part in parts:
        p = dict(b[part])
        member = dict(input_names=INPUT_NAMES, log_inputs=LOG_INPUTS, hidden=tuple(p["hidden"]),
                      adam_steps=p["adam_steps"], lbfgs_steps=p["lbfgs_steps"])
        if part == "means":
            m = train_model(means, out_dir, outputs=OUTPUTS, n_members=p["n_members"], seed=b["seed"],
                            progress=False, **member)
            metrics.update({o: v["test_eq7"] for o, v in m.items()})
        else:
            model = train_phase_model(phase, out_dir, n_harmonics=b["n_harmonics"], max_modes=b["max_modes"],
                                      n_members=p["n_members"], seed=b["seed"], **member)
            metrics["phase"] = model.manifest["metrics"]["test"]
    return metrics


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="model directory to write")
    parser.add_argument("--parts", default="means,phase", help="comma-separated: means, phase (default both)")
    args = parser.parse_args(argv)
    print(json.dumps(build_model(Path(args.out), parts=tuple(args.parts.split(","))), indent=1))


if __name__ == "__main__":
    main()
