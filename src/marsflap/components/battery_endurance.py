"""Battery-limited hover endurance and payload (Pohly et al. 2021, eq. 21)."""

import numpy as np
import openmdao.api as om

from ..physics.power import battery_payload_split, flight_time_partials
from ..physics.validation import check_range
from ..variables import add_input, add_output, check_entering


class BatteryEndurance(om.ExplicitComponent):
    """Eq. 21: t_f = S_b m_b eps / <P> with m_b = mu m, and the payload m_p = (1 - mu) m.

    ``battery_fraction`` mu = m_b/m in [0, 1] (t_f = 0 at mu = 0, all payload; maximum at mu = 1, all
    battery), ``specific_energy`` S_b > 0 (500 kJ/kg, a lithium-polymer cell, by default),
    ``efficiency`` eps in (0, 1] (1 by default, as in the paper).  ``P_total`` is the rigid-wing power;
    with ``include_flexible=True`` (default) the idealised flexible-wing power ``P_flexible`` gives
    ``flight_time_flexible`` too (Fig. 11b).
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("mass", "battery_fraction", "specific_energy", "efficiency")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("include_flexible", default=True, types=bool,
                             desc="also compute the flight time of the idealised flexible wing")

    def _powers(self):
        return ("P_total", "P_flexible") if self.options["include_flexible"] else ("P_total",)

    def setup(self):
        n = self.options["num_nodes"]
        for name in ("mass", "battery_fraction", "specific_energy", "efficiency"):    # m = m_b + m_p
            add_input(self, name, n)
        add_input(self, "P_total", n, 1.0)
        add_output(self, "flight_time", n, 60.0)
        if self.options["include_flexible"]:
            add_input(self, "P_flexible", n, 0.1)
            add_output(self, "flight_time_flexible", n, 600.0)
        add_output(self, "battery_mass", n, 0.005)
        add_output(self, "payload", n, 0.005)

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        common = ["mass", "battery_fraction", "specific_energy", "efficiency"]
        self.declare_partials("flight_time", common + ["P_total"], rows=ar, cols=ar)
        if self.options["include_flexible"]:
            self.declare_partials("flight_time_flexible", common + ["P_flexible"], rows=ar, cols=ar)
        self.declare_partials(["battery_mass", "payload"], ["mass", "battery_fraction"], rows=ar, cols=ar)

    def _check(self, inputs):
        err = om.AnalysisError
        check_entering(self, inputs)
        for p in self._powers():
            check_range(p, inputs[p], 0.0, None, low_inclusive=False, error=err, units="W")

    def _evaluate(self, inputs):
        """{output: (value, {input: partial})} from :func:`marsflap.physics.power.flight_time_partials`
        (eq. 21, once per power) and :func:`~marsflap.physics.power.battery_payload_split`."""
        self._check(inputs)
        m, mu, Sb, eps = (inputs[x] for x in ("mass", "battery_fraction", "specific_energy", "efficiency"))
        out = {}
        for p, name in (("P_total", "flight_time"), ("P_flexible", "flight_time_flexible")):
            if p in self._powers():
                v, d = flight_time_partials(inputs[p], m, mu, Sb, eps)
                out[name] = (v["flight_time"], {(p if k == "power" else k): val for k, val in d["flight_time"].items()})
        v, d = battery_payload_split(m, mu)
        out.update({k: (v[k], d[k]) for k in v})
        return out

    def compute(self, inputs, outputs):
        for name, (val, _) in self._evaluate(inputs).items():
            outputs[name] = val

    def compute_partials(self, inputs, partials):
        for name, (_, d) in self._evaluate(inputs).items():
            for key, val in d.items():
                partials[name, key] = val
