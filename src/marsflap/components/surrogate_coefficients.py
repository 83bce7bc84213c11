"""Shared machinery of the components that evaluate trained coefficient networks.

Not a component itself: :class:`MeanLiftCoefficient` and :class:`AeroPowerCoefficients` subclass it.
The networks take (AR, k, Re) (and, for a five-input model, A and delta) and were trained on the data set named in their manifest; the
component reports an ensemble spread (``<name>_std``) and a training-domain flag.

Networks whose manifest lists ``pitch_amplitude`` and ``delta`` (A and delta of eq. 4) among their
inputs (:data:`marsflap.surrogate.registry.KINEMATIC_INPUTS`, e.g. the LOW FIDELITY
'quasi-steady-kinematics') are fed them: from the inputs of the same names with
``kinematics_inputs=True``, else from the options ``pitch_amplitude`` and ``delta`` (the paper's values by
default); each network gets its inputs in the order of its manifest.  A three-input network refuses
other values of A and delta (:func:`marsflap.components.kinematic_inputs.check_paper_kinematics`: at
set-up for the options, in the run for the inputs), and every network refuses a kappa other than the
paper's (none was trained at another); the domain check of a five-input network covers its A and delta
training ranges.

The component's ``reduced_frequency`` input is the sizing loop's k, in the form of eq. 13 given by
the ``k_convention`` option.  Each network is queried in the convention it was trained in (its
manifest's ``k_convention``): the same flapping amplitude Phi = 1/(2 k AR) = 1/(2 k' AR r2) means
k_network = F k with F = 1 (same form), r2 ('consistent' sizing on a 'paper' network) or 1/r2
(``marsflap.physics.wing.k_convention_factor``); d/dk picks up the same constant F.  The training
domain is reported in the sizing convention.
"""

import warnings

import numpy as np
import openmdao.api as om

from ..physics.validation import check_finite
from ..variables import VARIABLES, add_input, add_output, check_entering
from ..surrogate.registry import KINEMATIC_INPUTS, k_to_model_factor, load_ensemble, takes_kinematics
from .kinematic_inputs import (add_kinematic_inputs, check_paper_kappa, check_paper_kinematics,
                               declare_kinematics_option, kinematic_values)
from .waveform_options import declare_waveform_options

INPUTS = ("aspect_ratio", "reduced_frequency", "Re")
#: every input a network may take: (AR, k, Re) and A, delta of eq. 4
MODEL_INPUTS = INPUTS + KINEMATIC_INPUTS
DOMAIN_CHECK_MODES = ("raise", "warn", "ignore")


class SurrogateDomainWarning(UserWarning):
    """A design lies outside the training domain of a surrogate (domain_check='warn')."""


def outside_domain(domain, values):
    """Boolean mask (n,) of designs outside ``domain`` ({input: (lo, hi)}) and the reasons
    ({node: [description, ...]} for the nodes outside)."""
    n = len(next(iter(values.values())))
    mask = np.zeros(n, dtype=bool)
    reasons = {}      # node -> list of reasons, only for the nodes outside (cheap for 10^4 designs)
    for key, (lo, hi) in domain.items():
        v = np.real(values[key])
        bad = (v < lo * (1 - 1e-9)) | (v > hi * (1 + 1e-9))
        for i in np.flatnonzero(bad):
            if key == "pitch_amplitude":          # rad in the model, deg for the reader
                text = f"{key} = {np.degrees(v[i]):.6g} deg outside [{np.degrees(lo):.4g}, {np.degrees(hi):.4g}] deg"
            else:
                text = f"{key} = {v[i]:.6g} outside [{lo:g}, {hi:g}]"
            reasons.setdefault(int(i), []).append(text)
        mask |= bad
    return mask, reasons


def enforce_domain(mode, domain, values, what):
    """Apply a domain-check mode; returns the 0/1 flag array."""
    mask, reasons = outside_domain(domain, values)
    if mask.any() and mode != "ignore":
        i = int(np.flatnonzero(mask)[0])
        msg = (f"{what}: {int(mask.sum())} design(s) outside the surrogate's training domain, "
               f"e.g. node {i}: {'; '.join(reasons[i])}.  The network would extrapolate.")
        if mode == "raise":
            raise om.AnalysisError(msg + "  Set domain_check='warn' to accept extrapolation.")
        warnings.warn(msg, SurrogateDomainWarning, stacklevel=3)
    return mask.astype(float)


def domain_in_input_convention(domain, k_factor):
    """A model's training domain {input: (lo, hi)} with the reduced-frequency bounds divided by
    ``k_factor`` (k_model = k_factor * k_input, eq. 13), i.e. in the k convention of the inputs."""
    return {key: (tuple(v / k_factor for v in lim) if key == "reduced_frequency" else lim)
            for key, lim in domain.items()}


def add_design_inputs(component, n):
    """Declare the surrogate inputs :data:`INPUTS` (AR, k, Re over ``n`` designs) on ``component``."""
    add_input(component, "aspect_ratio", n)
    add_input(component, "reduced_frequency", n)
    add_input(component, "Re", n, 1000.0)


def model_columns(ensemble, what):
    """The inputs of a network in its manifest's order, each one of :data:`MODEL_INPUTS` (a
    ValueError naming the network and the input otherwise), and whether it takes A and delta."""
    names = list(ensemble.input_names)
    unknown = [k for k in names if k not in MODEL_INPUTS]
    if unknown or not all(k in names for k in INPUTS):
        raise ValueError(f"{what}: network {ensemble.output_name!r} has inputs {names}; marsflap feeds "
                         f"{', '.join(INPUTS)} and optionally {', '.join(KINEMATIC_INPUTS)}")
    return names, takes_kinematics(ensemble)


def declare_model_options(options):
    """The options every surrogate-evaluating component shares: the waveform of eq. 3-4 (kappa,
    delta, pitch_amplitude) and ``kinematics_inputs``."""
    declare_waveform_options(options)
    declare_kinematics_option(options)


def check_kinematics_setup(comp, model, takes, what):
    """Set-up check of a network's kinematics: kappa must be the paper's; without
    ``kinematics_inputs`` a three-input network (``takes`` False) needs the paper's A and delta."""
    o = comp.options
    check_paper_kappa(o["kappa"], model, ValueError)
    if not takes and not o["kinematics_inputs"]:
        check_paper_kinematics({k: o[k] for k in KINEMATIC_INPUTS}, model, what, ValueError)


def design_values(comp, inputs):
    """{name: (n,)} of :data:`MODEL_INPUTS` for a surrogate component, after the checks: a three-input
    network refuses A, delta other than the paper's (first, so that its message says why), then the
    variable table's ranges where the value enters (:func:`marsflap.variables.check_entering`), finite
    values and Re > 0."""
    if comp.options["kinematics_inputs"]:
        for what, takes in comp._takes_kinematics.items():
            if not takes:
                check_paper_kinematics({k: inputs[k] for k in KINEMATIC_INPUTS}, comp.options["surrogate"], what)
    check_entering(comp, inputs)
    for key in INPUTS:
        check_finite(key, inputs[key], om.AnalysisError)
    if np.any(np.real(inputs["Re"]) <= 0.0):
        i = int(np.flatnonzero(np.real(inputs["Re"]) <= 0.0)[0])
        raise om.AnalysisError(f"Re = {np.real(inputs['Re'][i]):g} (node {i}) must be > 0")
    values = {k: inputs[k] for k in INPUTS}
    values.update(kinematic_values(comp, inputs))
    return values


def wrt_inputs(comp, takes):
    """The inputs a network's outputs have partials with respect to: (AR, k, Re), and A, delta where
    they are inputs and the network takes them."""
    return list(INPUTS) + (list(KINEMATIC_INPUTS) if takes and comp.options["kinematics_inputs"] else [])


class SurrogateCoefficientsBase(om.ExplicitComponent):
    """Evaluate one trained ensemble per output over num_nodes designs (mean, spread, domain flag)."""

    #: output name -> description; set by subclasses
    OUTPUTS = {}
    #: table inputs whose range this component checks where the value enters the model (the <CL>
    #: network is the first to read reduced_frequency in the sizing loop); with kinematics_inputs also
    #: pitch_amplitude and delta (set per instance)
    checked_inputs = ("aspect_ratio", "reduced_frequency")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("surrogate", default="default", types=str,
                             desc="name of a shipped model ('navier-stokes', 'quasi-steady') or a model directory")
        self.options.declare("domain_check", default="raise", values=DOMAIN_CHECK_MODES,
                             desc="what to do with designs outside the training domain")
        self.options.declare("k_convention", default="paper", values=("paper", "consistent"),
                             desc="form of eq. 13 of the reduced_frequency input (the sizing loop's); "
                                  "mapped onto each network's own training convention")
        declare_model_options(self.options)

    def setup(self):
        o = self.options
        n = o["num_nodes"]
        self._ensembles = {name: load_ensemble(o["surrogate"], name) for name in self.OUTPUTS}
        #: k_network = factor * k_input, per output (same motion, eq. 13)
        self._k_factor = {name: k_to_model_factor(e, o["k_convention"]) for name, e in self._ensembles.items()}
        self._columns, self._takes_kinematics = {}, {}
        for name, e in self._ensembles.items():
            self._columns[name], self._takes_kinematics[name] = model_columns(e, o["surrogate"])
            check_kinematics_setup(self, o["surrogate"], self._takes_kinematics[name], name)
        first_name, first = next(iter(self._ensembles.items()))
        f0 = self._k_factor[first_name]
        self._domain = domain_in_input_convention(first.domain, f0)
        self._label = first.manifest.get("label", "?")
        add_design_inputs(self, n)
        if o["kinematics_inputs"]:
            add_kinematic_inputs(self, n)
            self.checked_inputs = type(self).checked_inputs + KINEMATIC_INPUTS
        for name, desc in self.OUTPUTS.items():
            if name in VARIABLES:                       # <CL>: the table's description, the model's label
                add_output(self, name, n, 1.0, desc_suffix=self._label)
            else:
                self.add_output(name, val=np.ones(n), units=None, desc=f"{desc} [{self._label}]")
            if f"{name}_std" in VARIABLES:
                add_output(self, f"{name}_std", n, 0.0)
            else:
                self.add_output(f"{name}_std", val=np.zeros(n), units=None,
                                desc=f"ensemble spread (std) of {name}, an uncertainty estimate")
        add_output(self, "out_of_domain", n, 0.0)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        for name in self.OUTPUTS:
            self.declare_partials([name, f"{name}_std"], wrt_inputs(self, self._takes_kinematics[name]),
                                  rows=ar, cols=ar)

    def _x(self, inputs):
        """The design values {input: (n,)} after the checks (:func:`design_values`)."""
        return design_values(self, inputs)

    def _predict(self, values):
        """{output: (mean, std, dmean, dstd)} at the design ``values``, from a one-entry cache when they
        are unchanged (dmean, dstd: {input: (n,)}).

        Inside a Newton solve the same x reaches compute (solve_subsystems, the residual evaluation,
        the line search) and compute_partials several times per iteration; evaluating the networks
        once per x, with their Jacobian, makes the OpenMDAO solve cost about what a bare Newton on
        the same networks costs (bench/results/sizing.json).  Complex inputs (complex step) bypass
        the cache."""
        x = np.column_stack([np.asarray(values[k]) for k in MODEL_INPUTS])
        if np.iscomplexobj(x):
            return {n: self._predict_one(n, values) for n in self._ensembles}
        cached = getattr(self, "_cache", None)
        if cached is not None and cached[0].shape == x.shape and np.array_equal(cached[0], x):
            return cached[1]
        out = {n: self._predict_one(n, values) for n in self._ensembles}
        self._cache = (x.copy(), out)
        return out

    def _predict_one(self, name, values):
        """(mean, std, dmean/dx, dstd/dx) of one output at the design values, the network's inputs in its
        manifest's order, k mapped onto the network's convention (k_net = F k, so d/dk = F d/dk_net)."""
        cols = self._columns[name]
        x = self._network_inputs(name, values)
        mean, std, dmean, dstd = self._ensembles[name].predict(x, jacobian=True)
        scale = [self._k_factor[name] if k == "reduced_frequency" else 1.0 for k in cols]
        return (mean, std, {k: dmean[:, i] * scale[i] for i, k in enumerate(cols)},
                {k: dstd[:, i] * scale[i] for i, k in enumerate(cols)})

    def estimate(self, name, values):
        """A cheap estimate of the mean of output ``name`` for initial guesses: the first ensemble
        member only, values only (about 1/7 of a full evaluation; it differs from the ensemble mean
        by about the ensemble spread).  ``values``: {input: (n,)} in this component's k convention;
        A and delta not given come from the options; no checks."""
        x = self._network_inputs(name, {k: np.real(v) for k, v in values.items()}, fill_from_options=True)
        return self._ensembles[name].members[0].predict(x)

    def _network_inputs(self, name, values, fill_from_options=False):
        """The input matrix (n, inputs) of output ``name``'s network: its manifest's columns from ``values``
        (with ``fill_from_options``, A and delta not given from the options), k mapped onto the network's
        convention (k_net = F k, eq. 13)."""
        cols = self._columns[name]
        n = len(values["Re"])
        x = np.column_stack([np.asarray(values[k]) if k in values or not fill_from_options
                             else np.full(n, self.options[k]) for k in cols])
        f = self._k_factor[name]
        if f != 1.0:
            j = cols.index("reduced_frequency")
            x[:, j] = x[:, j] * f
        return x

    def compute(self, inputs, outputs):
        values = self._x(inputs)
        outputs["out_of_domain"] = enforce_domain(self.options["domain_check"], self._domain, values,
                                                  self.pathname or "surrogate")
        for name, (mean, std, _, _) in self._predict(values).items():
            outputs[name] = mean
            outputs[f"{name}_std"] = std

    def compute_partials(self, inputs, partials):
        values = self._x(inputs)
        for name, (_, _, dmean, dstd) in self._predict(values).items():
            for key in wrt_inputs(self, self._takes_kinematics[name]):
                partials[name, key] = dmean[key]
                partials[f"{name}_std", key] = dstd[key]
