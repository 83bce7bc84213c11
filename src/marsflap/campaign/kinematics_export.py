"""The five-input campaign's fitted model as a marsflap model directory (issue 22): the ``ns`` ensembles of
:mod:`.kinematics_fit` with the pitch amplitude turned from degrees (the campaign's box) into radians (the
variable table's unit, which HoverSizing & co. feed a model), and the phase model beside them, so that sizing
and eq. 16-18 power run on it (``surrogate=<directory>``; registered as ``navier-stokes-kinematics`` once
installed).

The unit change is exact: a member's input map is feature = (x - shift) / scale on the (linear) A column, so
with x_deg = x_rad * 180/pi the same network reads radians with shift and scale times pi/180.  The weights,
and so the manifest's ``weights_hash``, are unchanged.

Every exported network says in its label whether the campaign's stopping test (eq. 7 on the held-out cases)
was met when it was exported, with the held-out errors; :func:`export_model` refuses ``require_stop=True``
(the install) unless it was.
"""

import json
import math
import shutil
from pathlib import Path

import numpy as np

from marsflap.surrogate.gaussian_process import GaussianProcessModel, load_surrogate
from marsflap.surrogate.network import Ensemble

from .kinematics_fit import OUTPUTS

#: the input the campaign keeps in degrees
ANGLE_INPUT = "pitch_amplitude"


def _in_radians(model, j):
    """(x_shift, x_scale) of ``model`` (a network member or a Gaussian process) reading column ``j`` in rad."""
    if model.log_inputs[j]:
        raise ValueError(f"model of {ANGLE_INPUT} on a log scale: no exact change of unit")
    shift, scale = model.x_shift.copy(), model.x_scale.copy()
    shift[j] *= math.pi / 180.0
    scale[j] *= math.pi / 180.0
    return shift, scale


def to_radians(ensemble):
    """A copy of ``ensemble`` (network ensemble or Gaussian process) whose ``pitch_amplitude`` input is in
    rad (module docstring: the input map is the same for both); the manifest's training domain follows."""
    j = ensemble.input_names.index(ANGLE_INPUT)
    if isinstance(ensemble, GaussianProcessModel):
        gp = ensemble.with_input_map(*_in_radians(ensemble, j))
        members, manifest = None, gp.manifest
    else:
        members = [type(m)(m.weights, m.biases, *_in_radians(m, j), m.log_inputs, m.y_shift, m.y_scale,
                           m.activation, m.log_output) for m in ensemble.members]
        manifest = json.loads(json.dumps(ensemble.manifest))
    dom = manifest.get("training_domain", {})
    if ANGLE_INPUT in dom:
        dom[ANGLE_INPUT] = [math.radians(v) for v in dom[ANGLE_INPUT]]
    manifest["input_units"] = {ANGLE_INPUT: "rad"}
    if members is None:
        gp.manifest = manifest
        return gp
    return Ensemble(members, ensemble.input_names, ensemble.output_name, manifest)


def export_model(models_dir, out_dir, latest, require_stop=False, mode="ns"):
    """Write the ``mode`` models ('ns' ensembles or 'ns-gp' Gaussian processes) under ``models_dir`` (and its
    ``phase`` model, if fitted) into ``out_dir`` as a model directory; ``latest``: the learning-curve row of
    that fit (its held-out eq. 7 errors and whether the stopping test was met).  Returns the labels written."""
    if require_stop and not latest.get("stop_met"):
        raise ValueError(f"install refused: the latest '{mode}' fit has not met the stopping test (eq. 7 on the "
                         "held-out cases); export it to a directory and select it by path meanwhile")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    status = ("stopping test met" if latest.get("stop_met") else
              "stopping test NOT met: use for trends, not for numbers")
    errors = (f"held-out eq. 7 on {latest['n_test']} cases: <CL> max {latest['CL_max']:.2f} % / mean "
              f"{latest['CL_mean']:.2f} %, C_P,flap max {latest['CP_aero_flap_max']:.2f} %, C_P,pitch max "
              f"{latest['CP_aero_pitch_max']:.2f} %")
    labels = {}
    for o in OUTPUTS:
        ens = to_radians(load_surrogate(Path(models_dir) / mode / o))
        base = ens.manifest.get("label") or (ens.manifest.get("trained_on", {}).get("source", {}).get("label", ""))
        ens.manifest["label"] = f"{base}; {status} ({errors}, {latest['n_train']} training cases)"
        ens.manifest["fidelity"] = "high"
        ens.manifest["campaign_fit"] = dict(latest)
        ens.save(out_dir / o)
        labels[o] = ens.manifest["label"]
    phase = Path(models_dir) / "phase"
    if (phase / "phase.json").exists():
        for f in phase.iterdir():
            if f.name == "phase.json" or f.name.startswith("phase_pc"):
                shutil.copy2(f, out_dir / f.name)
    (out_dir / "export.json").write_text(json.dumps({"status": status, "latest_fit": latest,
                                                     "mode": mode, "phase_model": (phase / "phase.json").exists(),
                                                     "input_units": {ANGLE_INPUT: "rad"}}, indent=1) + "\n")
    return labels


def predictions_agree(deg_ensemble, rad_ensemble, x_deg):
    """Largest relative difference of the two at box points ``x_deg`` (A in degrees for the first, converted
    for the second): the check that the change of unit is exact."""
    j = deg_ensemble.input_names.index(ANGLE_INPUT)
    x_rad = np.array(x_deg, dtype=float)
    x_rad[:, j] = np.radians(x_rad[:, j])
    a, b = deg_ensemble.predict(x_deg)[0], rad_ensemble.predict(x_rad)[0]
    return float(np.max(np.abs(b / a - 1.0)))
