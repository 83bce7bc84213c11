"""Shared machinery of the components that evaluate trained coefficient networks.

Not a component itself: :class:`MeanLiftCoefficient` and :class:`AeroPowerCoefficients` subclass it.
The networks take (AR, k, Re) and were trained on the data set named in their manifest; the
component reports an ensemble spread (``<name>_std``) and a training-domain flag.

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
from ..surrogate.registry import k_to_model_factor, load_ensemble

INPUTS = ("aspect_ratio", "reduced_frequency", "Re")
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
            reasons.setdefault(int(i), []).append(f"{key} = {v[i]:.6g} outside [{lo:g}, {hi:g}]")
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


class SurrogateCoefficientsBase(om.ExplicitComponent):
    """Evaluate one trained ensemble per output over num_nodes designs (mean, spread, domain flag)."""

    #: output name -> description; set by subclasses
    OUTPUTS = {}
    #: table inputs whose range this component checks where the value enters the model (the <CL>
    #: network is the first to read reduced_frequency in the sizing loop)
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

    def setup(self):
        n = self.options["num_nodes"]
        self._ensembles = {o: load_ensemble(self.options["surrogate"], o) for o in self.OUTPUTS}
        #: k_network = factor * k_input, per output (same motion, eq. 13)
        self._k_factor = {o: k_to_model_factor(e, self.options["k_convention"]) for o, e in self._ensembles.items()}
        first_name, first = next(iter(self._ensembles.items()))
        f0 = self._k_factor[first_name]
        self._domain = domain_in_input_convention(first.domain, f0)
        self._label = first.manifest.get("label", "?")
        add_design_inputs(self, n)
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
            self.declare_partials([name, f"{name}_std"], list(INPUTS), rows=ar, cols=ar)

    def _x(self, inputs):
        check_entering(self, inputs)
        for key in INPUTS:
            check_finite(key, inputs[key], om.AnalysisError)
        if np.any(np.real(inputs["Re"]) <= 0.0):
            i = int(np.flatnonzero(np.real(inputs["Re"]) <= 0.0)[0])
            raise om.AnalysisError(f"Re = {np.real(inputs['Re'][i]):g} (node {i}) must be > 0")
        return np.column_stack([inputs[k] for k in INPUTS])

    def _predict(self, x):
        """{output: (mean, std, dmean, dstd)} at x, from a one-entry cache when x is unchanged.

        Inside a Newton solve the same x reaches compute (solve_subsystems, the residual evaluation,
        the line search) and compute_partials several times per iteration; evaluating the networks
        once per x, with their Jacobian, makes the OpenMDAO solve cost about what a bare Newton on
        the same networks costs (bench/results/sizing.json).  Complex inputs (complex step) bypass
        the cache."""
        if np.iscomplexobj(x):
            return {n: self._predict_one(n, x) for n in self._ensembles}
        cached = getattr(self, "_cache", None)
        if cached is not None and cached[0].shape == x.shape and np.array_equal(cached[0], x):
            return cached[1]
        out = {n: self._predict_one(n, x) for n in self._ensembles}
        self._cache = (x.copy(), out)
        return out

    def _predict_one(self, name, x):
        """(mean, std, dmean/dx, dstd/dx) of one output at sizing inputs x: k mapped onto the
        network's convention (k_net = F k), so d/dk = F d/dk_net."""
        f = self._k_factor[name]
        if f == 1.0:
            return self._ensembles[name].predict(x, jacobian=True)
        xm = x.copy()
        xm[:, 1] = xm[:, 1] * f
        mean, std, dmean, dstd = self._ensembles[name].predict(xm, jacobian=True)
        dmean, dstd = dmean.copy(), dstd.copy()
        dmean[:, 1] *= f
        dstd[:, 1] *= f
        return mean, std, dmean, dstd

    def estimate(self, name, aspect_ratio, reduced_frequency, Re):
        """A cheap estimate of the mean of output ``name`` for initial guesses: the first ensemble
        member only, values only (about 1/7 of a full evaluation; it differs from the ensemble mean
        by about the ensemble spread).  Inputs in this component's k convention; no checks."""
        x = np.column_stack([np.real(aspect_ratio), np.real(reduced_frequency) * self._k_factor[name],
                             np.real(Re)])
        return self._ensembles[name].members[0].predict(x)

    def compute(self, inputs, outputs):
        x = self._x(inputs)
        outputs["out_of_domain"] = enforce_domain(
            self.options["domain_check"], self._domain, {k: inputs[k] for k in INPUTS}, self.pathname or "surrogate")
        for name, (mean, std, _, _) in self._predict(x).items():
            outputs[name] = mean
            outputs[f"{name}_std"] = std

    def compute_partials(self, inputs, partials):
        x = self._x(inputs)
        for name, (_, _, dmean, dstd) in self._predict(x).items():
            for j, key in enumerate(INPUTS):
                partials[name, key] = dmean[:, j]
                partials[f"{name}_std", key] = dstd[:, j]
