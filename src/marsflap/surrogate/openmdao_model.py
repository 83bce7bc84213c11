"""The mean-lift network as an OpenMDAO ``SurrogateModel`` (for ``MetaModelUnStructuredComp``).

``NeuralNetSurrogate`` trains the paper's 3-64-64-1 network ensemble with torch in ``train`` (or
starts from a shipped model with ``pretrained=<name>``, in which case ``train`` is not needed), and
predicts and linearises in numpy.  It handles one output per instance, as the paper's network does.

With ``pretrained`` and ``k_convention`` ('paper' or 'consistent': the form of eq. 13 of the
metamodel's reduced-frequency input, its second input), k is mapped onto the network's own
convention as the sizing components do (k_net = F k, d/dk = F d/dk_net,
:func:`marsflap.surrogate.registry.k_to_model_factor`); None (default) passes k as it is.

With ``pretrained``, tell the metamodel there is nothing to train after ``setup``::

    mm.add_output("CL", surrogate=NeuralNetSurrogate(pretrained="quasi-steady"))
    prob.setup()
    prob.model.mm.train = False
"""

import numpy as np
import openmdao.api as om

from .dataset import Dataset
from .registry import k_to_model_factor, load_ensemble


class NeuralNetSurrogate(om.SurrogateModel):
    """Ensemble of tanh MLPs (Pohly et al. 2021, section 2.4.1); see :mod:`marsflap.surrogate.network`."""

    def __init__(self, **kwargs):
        # SurrogateModel.__init__ (3.45.1) only declares its options and sets kwargs on them: declare
        # ours after it and set the keywords then (public API, no override of its _declare_options)
        super().__init__()
        self._declare_surrogate_options()
        self.options.update(kwargs)
        self._ensemble = None
        self._k_factor = 1.0
        pretrained = self.options["pretrained"]
        if pretrained is not None:
            self._ensemble = load_ensemble(pretrained, self.options["output"])
            if self.options["k_convention"] is not None:
                self._k_factor = k_to_model_factor(self._ensemble, self.options["k_convention"])
            self.trained = True
        elif self.options["k_convention"] is not None:
            raise ValueError("k_convention maps k onto a pretrained network's convention; it needs pretrained=...")

    def _declare_surrogate_options(self):
        self.options.declare("hidden_layers", default=(64, 64), desc="units of each hidden layer")
        self.options.declare("n_members", default=5, types=int, desc="ensemble size")
        self.options.declare("seed", default=0, types=int, desc="seed of the first member")
        self.options.declare("log_inputs", default=(False, False, True),
                             desc="which inputs are normalised in log10 (Re by default)")
        self.options.declare("adam_steps", default=1500, types=int, desc="Adam iterations per member")
        self.options.declare("pretrained", default=None, allow_none=True,
                             desc="name or directory of a shipped model to load instead of training")
        self.options.declare("output", default="CL", types=str,
                             desc="output network to load with 'pretrained'")
        self.options.declare("k_convention", default=None, values=(None, "paper", "consistent"),
                             desc="form of eq. 13 of the reduced-frequency input (second input), mapped onto "
                                  "the pretrained network's; None: passed as it is")

    def train(self, x, y):
        """Train on x (n, n_in) and y (n, 1) with torch; every case is used for training."""
        super().train(x, y)
        from .training import train_member
        from .network import Ensemble
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float).reshape(len(x), -1)
        if y.shape[1] != 1:
            raise ValueError(f"NeuralNetSurrogate fits one output; got {y.shape[1]} columns")
        log_inputs = tuple(self.options["log_inputs"])[: x.shape[1]]
        members = [train_member(x, y[:, 0], self.options["seed"] + i, hidden=tuple(self.options["hidden_layers"]),
                                log_inputs=log_inputs, adam_steps=self.options["adam_steps"])
                   for i in range(self.options["n_members"])]
        self._ensemble = Ensemble(members, [f"x{i}" for i in range(x.shape[1])], "y")

    def _check(self):
        if self._ensemble is None:
            raise RuntimeError("NeuralNetSurrogate has not been trained (call train, or set pretrained=...)")

    def predict(self, x):
        """Mean prediction at one point x (n_in,) or many (n, n_in); shape (1,) or (n, 1)."""
        super().predict(x)
        self._check()
        x = np.asarray(x)
        mean, _ = self._ensemble.predict(self._to_network(x))
        return mean.reshape(-1, 1) if x.ndim == 2 else mean.reshape(1)

    def _to_network(self, x):
        xm = np.array(np.atleast_2d(x), dtype=np.result_type(x, float))
        if self._k_factor != 1.0:
            j = self._k_column()
            xm[:, j] = xm[:, j] * self._k_factor
        return xm

    def _k_column(self):
        """Column of the reduced frequency among the network's inputs (the second for the paper's
        (AR, k, Re) and for the five-input models, which add pitch_amplitude and delta after them)."""
        names = list(self._ensemble.input_names)
        return names.index("reduced_frequency") if "reduced_frequency" in names else 1

    def linearize(self, x):
        """Jacobian (n_out, n_in) = (1, n_in) at one point."""
        self._check()
        _, _, dmean, _ = self._ensemble.predict(self._to_network(x), jacobian=True)
        dmean = dmean[:1].copy()
        dmean[:, self._k_column()] *= self._k_factor
        return dmean

    @classmethod
    def from_dataset(cls, dataset: Dataset, output="CL", **options):
        """Train on the training cases of a marsflap :class:`Dataset`."""
        sm = cls(**options)
        train, _ = dataset.train_test()
        sm.train(train.input_matrix(["aspect_ratio", "reduced_frequency", "Re"]),
                 train.outputs[output].reshape(-1, 1))
        return sm
