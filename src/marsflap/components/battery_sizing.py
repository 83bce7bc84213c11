"""Battery mass for a required hover time (Pohly et al. 2021 eq. 21, inverted, with depth of discharge)."""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import battery_mass
from ..physics.validation import check_range
from ..variables import add_input, check_entering


class BatterySizing(om.ExplicitComponent):
    """P_el = P_shaft/efficiency + P_avionics, E = P_el t_req, m_battery = E/(S_b DoD).

    Eq. 21 of the paper (t_f = S_b m_b eps/<P>) solved for m_b at a required flight time, with a usable
    depth of discharge DoD (0.8 by default; source in :mod:`marsflap.physics.mass_budget`) and the
    paper's S_b = 500 kJ/kg.  ``efficiency`` is the electrical-to-mechanical efficiency of actuator,
    transmission and drive electronics (default: the actuator class's typical value, set by
    MissionSizing).
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("efficiency", "P_avionics", "flight_time_required", "specific_energy", "depth_of_discharge")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")

    def setup(self):
        n = self.options["num_nodes"]
        v = np.ones(n)
        self.add_input("P_shaft", val=v, units="W", desc="mean actuator shaft power of the vehicle")
        for name in self.checked_inputs:
            add_input(self, name, n)
        self.add_output("P_electric", val=v, units="W", desc="electrical power drawn from the battery")
        self.add_output("battery_energy", val=600.0 * v, units="J", desc="energy used in the flight")
        self.add_output("m_battery", val=1e-3 * v, units="kg", desc="battery mass")

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        self.declare_partials("P_electric", ["P_shaft", "efficiency", "P_avionics"], rows=ar, cols=ar)
        self.declare_partials("battery_energy", ["P_shaft", "efficiency", "P_avionics", "flight_time_required"],
                              rows=ar, cols=ar)
        self.declare_partials("m_battery", ["P_shaft", "efficiency", "P_avionics", "flight_time_required",
                                            "specific_energy", "depth_of_discharge"], rows=ar, cols=ar)

    def _eval(self, inputs):
        err = om.AnalysisError
        check_range("P_shaft", inputs["P_shaft"], 0.0, None, error=err, units="W")
        check_entering(self, inputs)
        return battery_mass(inputs["P_shaft"], inputs["efficiency"], inputs["P_avionics"],
                            inputs["flight_time_required"], inputs["specific_energy"], inputs["depth_of_discharge"])

    def compute(self, inputs, outputs):
        outputs["P_electric"], outputs["battery_energy"], outputs["m_battery"], _ = self._eval(inputs)

    def compute_partials(self, inputs, partials):
        *_, d = self._eval(inputs)
        arg = {"flight_time": "flight_time_required"}
        for out, dd in d.items():
            for k, v in dd.items():
                partials[out, arg.get(k, k)] = v
