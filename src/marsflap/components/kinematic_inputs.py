"""The pitch amplitude A and the rotation shape delta of eq. 4 (Pohly et al. 2021) as per-node model
inputs (issue 22): the option that makes them inputs, their declaration from the variable table, and
the refusal of a model trained only at the paper's kinematics.

Eq. 4, alpha(t) = A tanh(delta sin 2 pi f t)/tanh(delta): the paper fixes A = 45 deg and delta = 2
(section 2.2) and trains its <CL> network there (section 2.4.1), so a network whose inputs are only
(AR, k, Re) knows nothing of other values.  A component that evaluates such a network refuses any
other A or delta (:func:`check_paper_kinematics`) instead of extrapolating silently; a network whose
manifest lists ``pitch_amplitude`` and ``delta`` among its inputs
(:data:`marsflap.surrogate.registry.KINEMATIC_INPUTS`) is fed them.
"""

import numpy as np
import openmdao.api as om

from ..physics import waveforms
from ..surrogate.registry import DEFAULT_MODEL, KINEMATIC_INPUTS, kinematic_models, load_ensemble
from ..variables import add_input

#: the paper's values (section 2.2): the only ones a three-input model was trained at
PAPER_KINEMATICS = {"pitch_amplitude": waveforms.PITCH_AMPLITUDE_DEFAULT, "delta": waveforms.DELTA_DEFAULT}
#: how close (absolute, rad and dimensionless) a value must be to the paper's for a three-input model
PAPER_TOLERANCE = 1e-9


def declare_kinematics_option(options):
    """Declare ``kinematics_inputs`` on an OptionsDictionary."""
    options.declare("kinematics_inputs", default=False, types=bool,
                    desc="make pitch_amplitude (A, rad) and delta of eq. 4 per-node inputs instead of the options "
                         "pitch_amplitude and delta (the paper's values by default either way)")


def add_kinematic_inputs(comp, n):
    """Declare the inputs ``pitch_amplitude`` and ``delta`` (n,) with the variable table's units,
    description and default (the paper's 45 deg and 2)."""
    for name in KINEMATIC_INPUTS:
        add_input(comp, name, n)


def kinematic_values(comp, inputs):
    """{pitch_amplitude, delta}: per node, from the inputs with ``kinematics_inputs``, else the options."""
    o = comp.options
    n = o["num_nodes"]
    if o["kinematics_inputs"]:
        return {k: inputs[k] for k in KINEMATIC_INPUTS}
    return {k: np.full(n, o[k]) for k in KINEMATIC_INPUTS}


def _text(name, value):
    v = float(np.real(value))
    return f"{name} = {np.degrees(v):.6g} deg" if name == "pitch_amplitude" else f"{name} = {v:.6g}"


def other_models_text():
    """'models that accept other values: ...' (the registered five-input models with their label)."""
    names = kinematic_models()
    if not names:
        return "no registered model accepts other values yet (train one with pitch_amplitude and delta among its inputs)"
    labels = []
    for n in names:
        try:
            labels.append(f"{n!r} ({load_ensemble(n, 'CL').manifest.get('label', '?')})")
        except ValueError:
            labels.append(repr(n))
    return "models that accept other values: " + ", ".join(labels)


def refusal_message(name, value, node, model, output):
    """The message for a value of A or delta other than the paper's fed to a three-input model."""
    where = f" (node {node})" if node is not None else ""
    model = DEFAULT_MODEL if model in (None, "default") else model
    return (f"{_text(name, value)}{where}: surrogate model {model!r} ({output} network, inputs aspect_ratio, "
            f"reduced_frequency, Re) was trained only at the paper's kinematics, pitch_amplitude A = 45 deg and "
            f"delta = 2, and would extrapolate; {other_models_text()}")


def check_paper_kinematics(values, model, output, error=om.AnalysisError):
    """Raise ``error`` (:func:`refusal_message`) where ``values`` ({pitch_amplitude, delta}: arrays)
    differ from the paper's by more than :data:`PAPER_TOLERANCE`."""
    for name in KINEMATIC_INPUTS:
        v = np.real(np.atleast_1d(values[name]))
        bad = ~(np.abs(v - PAPER_KINEMATICS[name]) <= PAPER_TOLERANCE)
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            raise error(refusal_message(name, v[i], i if v.size > 1 else None, model, output))


def check_paper_kappa(kappa, model, error=ValueError):
    """Raise ``error`` unless the flap shape kappa (eq. 3) is the paper's 0.01: every surrogate model was
    trained at it (none takes kappa as an input)."""
    model = DEFAULT_MODEL if model in (None, "default") else model
    if abs(float(kappa) - waveforms.KAPPA_DEFAULT) > PAPER_TOLERANCE:
        raise error(f"kappa = {float(kappa):g}: surrogate model {model!r} was trained only at the paper's flap shape "
                    f"kappa = {waveforms.KAPPA_DEFAULT:g} (no model takes kappa as an input) and would extrapolate")
