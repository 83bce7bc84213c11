"""Actuator mass from the peak power and peak torque per axis, for a chosen actuator class."""

import numpy as np
import openmdao.api as om

from ..physics.mass_budget import ACTUATOR_CLASSES, AXES, N_WINGS, actuator_class, actuator_mass, vehicle_actuator_mass
from ..physics.validation import check_range
from ..variables import add_input, check_entering


class ActuatorMass(om.ExplicitComponent):
    """m_axis = max(P_peak/specific_power, M_peak/torque_density) per wing and axis; the vehicle's
    ``m_actuators`` = 2 (m_flap + m_pitch) (m_pitch only with ``pitch_actuated``).

    Passive pitch (``pitch_actuated=False``): the pitch rotation is then driven through the wing-hinge
    compliance by the flap motion (Pohly et al. 2021 section 3.4: chordwise flexible wings deform passively
    under aerodynamic, inertial and elastic loads), so its power still has to come from the one actuator
    there is: the flap actuator is sized for P_peak_flap + P_peak_pitch (the sum of the two peaks, a
    conservative bound as in :mod:`marsflap.physics.mass_budget`), while its torque requirement stays the
    flap-axis torque M_peak_flap (the pitch moment acts about the other axis and is reacted by the hinge).
    The battery carries the pitch power in either case (``P_shaft``).

    ``specific_power`` (W/kg) and ``torque_density`` (N m/kg) are inputs whose defaults are those of the
    option ``actuator`` (:data:`marsflap.physics.mass_budget.ACTUATOR_CLASSES`, each value with its
    source or the statement that it is not sourced).  ``power_limited_*`` says which requirement governs
    (1: power, 0: torque); the partials are those of the governing branch.
    """

    #: table inputs whose range this component checks where the value enters the model
    checked_inputs = ("specific_power", "torque_density")

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
        self.options.declare("actuator", default="bldc-gearbox", values=tuple(ACTUATOR_CLASSES),
                             desc="actuator class whose specific power and torque density are the defaults")
        self.options.declare("pitch_actuated", default=True, types=bool,
                             desc="the pitch axis has its own actuator (False: passive pitch)")

    def _axes(self):
        return AXES if self.options["pitch_actuated"] else ("flap",)

    def setup(self):
        n = self.options["num_nodes"]
        cls = actuator_class(self.options["actuator"])
        v = np.ones(n)
        for axis in self._axes():
            self.add_input(f"P_peak_{axis}", val=v, units="W", desc=f"peak mechanical power, {axis} actuator of one wing")
            self.add_input(f"M_peak_{axis}", val=1e-3 * v, units="N*m", desc=f"peak torque, {axis} actuator of one wing")
            self.add_output(f"m_actuator_{axis}", val=1e-3 * v, units="kg", desc=f"mass of the {axis} actuator of one wing")
            self.add_output(f"power_limited_{axis}", val=v, units=None,
                            desc=f"1 if peak power (not torque) sizes the {axis} actuator")
        if not self.options["pitch_actuated"]:
            self.add_input("P_peak_pitch", val=v, units="W",
                           desc="peak pitch power of one wing, delivered by the flap actuator (passive pitch)")
        for name in ("specific_power", "torque_density"):     # the actuator class's values
            add_input(self, name, n, cls[name], desc_suffix=cls["label"])
        self.add_output("m_actuators", val=4e-3 * v, units="kg", desc="mass of all actuators (both wings)")

    def setup_partials(self):
        ar = np.arange(self.options["num_nodes"])
        for axis in self._axes():
            self.declare_partials(f"m_actuator_{axis}", [f"P_peak_{axis}", f"M_peak_{axis}", "specific_power",
                                                         "torque_density"], rows=ar, cols=ar)
            self.declare_partials("m_actuators", [f"P_peak_{axis}", f"M_peak_{axis}"], rows=ar, cols=ar)
        if not self.options["pitch_actuated"]:
            self.declare_partials(["m_actuator_flap", "m_actuators"], "P_peak_pitch", rows=ar, cols=ar)
        self.declare_partials("m_actuators", ["specific_power", "torque_density"], rows=ar, cols=ar)

    def _all(self, inputs):
        err = om.AnalysisError
        check_entering(self, inputs)
        res = {}
        passive = not self.options["pitch_actuated"]
        if passive:
            check_range("P_peak_pitch", inputs["P_peak_pitch"], 0.0, None, error=err, units="W")
        for axis in self._axes():
            check_range(f"P_peak_{axis}", inputs[f"P_peak_{axis}"], 0.0, None, error=err, units="W")
            check_range(f"M_peak_{axis}", inputs[f"M_peak_{axis}"], 0.0, None, error=err, units="N*m")
            P = inputs[f"P_peak_{axis}"] + (inputs["P_peak_pitch"] if passive else 0.0)
            res[axis] = actuator_mass(P, inputs[f"M_peak_{axis}"], inputs["specific_power"], inputs["torque_density"])
        return res

    def compute(self, inputs, outputs):
        res = self._all(inputs)
        for axis, (m, _, lim) in res.items():
            outputs[f"m_actuator_{axis}"] = m
            outputs[f"power_limited_{axis}"] = lim.astype(float)
        outputs["m_actuators"] = vehicle_actuator_mass({a: r[0] for a, r in res.items()},
                                                       {a: r[1] for a, r in res.items()})[0]

    def compute_partials(self, inputs, partials):
        res = self._all(inputs)
        sp = td = 0.0
        for axis, (_, d, _) in res.items():
            partials[f"m_actuator_{axis}", f"P_peak_{axis}"] = d["P_peak"]
            partials[f"m_actuator_{axis}", f"M_peak_{axis}"] = d["M_peak"]
            partials[f"m_actuator_{axis}", "specific_power"] = d["specific_power"]
            partials[f"m_actuator_{axis}", "torque_density"] = d["torque_density"]
            partials["m_actuators", f"P_peak_{axis}"] = N_WINGS * d["P_peak"]
            partials["m_actuators", f"M_peak_{axis}"] = N_WINGS * d["M_peak"]
            sp = sp + d["specific_power"]
            td = td + d["torque_density"]
        if not self.options["pitch_actuated"]:
            d = res["flap"][1]
            partials["m_actuator_flap", "P_peak_pitch"] = d["P_peak"]
            partials["m_actuators", "P_peak_pitch"] = N_WINGS * d["P_peak"]
        partials["m_actuators", "specific_power"] = N_WINGS * sp
        partials["m_actuators", "torque_density"] = N_WINGS * td
