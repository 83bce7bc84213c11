"""FlappingPower (eq. 15-19) and BatteryEndurance (eq. 21): partials, physics, bad input."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials
from partials_helpers import check_component, run_component

from marsflap.components.battery_endurance import BatteryEndurance
from marsflap.components.flapping_power import FlappingPower
from marsflap.physics import inertial_power as ip

N = 3
POWER_INPUTS = {
    "mass": np.array([0.001, 0.01, 0.1]),
    "f": np.array([80.7, 26.2, 8.1]),
    "Phi": np.array([0.625, 0.625, 0.42]),
    "R": np.array([0.077, 0.238, 0.74]),
    "c_root": np.array([0.0246, 0.0757, 0.157]),
    "rho": np.full(N, 0.0174),
    "U_ref": np.full(N, 12.25),
    "S": np.array([0.0015, 0.0142, 0.091]),
    "CP_aero_flap": np.array([1.16, 1.12, 1.5]),
    "CP_aero_pitch": np.array([0.128, 0.127, 0.2]),
}


def _fd_check(comp, inputs, atol=1e-8):
    """Central differences check the casadi Jacobian independently of complex step."""
    prob = run_component(comp, inputs, complex_step=False)
    data = prob.check_partials(method="fd", form="central", step=1e-6, step_calc="rel_avg",
                               compact_print=True, out_stream=None)
    assert_check_partials(data, atol=atol, rtol=2e-6)
    assert data and all(len(v) > 0 for v in data.values())
    return prob


def test_flapping_power_partials_central_differences():
    _fd_check(FlappingPower(num_nodes=N), POWER_INPUTS)


def test_flapping_power_partials_complex_step():
    check_component(FlappingPower(num_nodes=N), POWER_INPUTS, method="cs", atol=1e-12, rtol=1e-10)


def test_flapping_power_partials_with_waveform_inputs():
    inputs = dict(POWER_INPUTS, kappa=np.array([0.01, 0.3, 0.6]), delta=np.array([2.0, 1.0, 4.0]),
                  pitch_amplitude=np.array([0.785, 0.5, 1.0]))
    _fd_check(FlappingPower(num_nodes=N, waveform_inputs=True), inputs)


def test_flapping_power_partials_are_diagonal():
    prob = run_component(FlappingPower(num_nodes=4), {})
    inputs = set(prob.model.comp._var_rel_names["input"])
    sub = {k: v for k, v in prob.model.comp._subjacs_info.items() if k[1].split(".")[-1] in inputs}
    assert len(sub) > 20
    for key, info in sub.items():
        assert info["rows"] is not None and len(info["rows"]) == 4, key
        np.testing.assert_array_equal(info["rows"], info["cols"])


def test_flapping_power_values_and_decomposition():
    prob = run_component(FlappingPower(num_nodes=N), POWER_INPUTS)
    g = prob.get_val
    m_w = 0.027 * POWER_INPUTS["mass"] / 2
    np.testing.assert_allclose(g("m_w"), m_w)
    # eq. 20 (kappa = 0.01 is nearly harmonic)
    eq20 = ip.harmonic_mean_flap_power(m_w, POWER_INPUTS["f"], POWER_INPUTS["R"], POWER_INPUTS["Phi"])
    np.testing.assert_allclose(g("P_inertial_flap_wing"), eq20, rtol=1e-3)
    q3S = 0.5 * POWER_INPUTS["rho"] * POWER_INPUTS["U_ref"] ** 3 * POWER_INPUTS["S"]
    np.testing.assert_allclose(g("P_aero_flap_wing"), POWER_INPUTS["CP_aero_flap"] * q3S, rtol=1e-14)
    np.testing.assert_allclose(g("P_aero_pitch"), 2 * POWER_INPUTS["CP_aero_pitch"] * q3S, rtol=1e-14)
    np.testing.assert_allclose(g("P_inertial_pitch"), 2 * g("P_inertial_pitch_wing"), rtol=1e-14)
    np.testing.assert_allclose(g("P_total"), g("P_inertial") + g("P_aero"), rtol=1e-14)
    np.testing.assert_allclose(g("P_flexible"), g("P_aero"), rtol=1e-14)
    np.testing.assert_allclose(g("P_specific"), g("P_total") / POWER_INPUTS["mass"], rtol=1e-14)
    assert np.all(g("P_flexible") < g("P_total"))


@pytest.mark.parametrize("name,value,match", [
    ("f", np.array([0.0, 26.2, 8.1]), r"f = 0 Hz \(node 0\).*\(0, inf\]"),
    ("mass", np.array([0.001, -0.01, 0.1]), r"mass = -0.01 kg \(node 1\)"),
    ("wing_mass_fraction", np.array([0.027, 0.027, 1.5]), r"wing_mass_fraction = 1.5 \(node 2\).*\(0, 1\)"),
    ("CP_aero_flap", np.array([1.0, -0.1, 1.0]), r"CP_aero_flap = -0.1"),
    ("S", np.array([np.inf, 1.0, 1.0]), r"S must be finite"),
])
def test_flapping_power_bad_input(name, value, match):
    with pytest.raises(om.AnalysisError, match=match):
        run_component(FlappingPower(num_nodes=N), dict(POWER_INPUTS, **{name: value}))


def test_flapping_power_bad_options_at_setup():
    with pytest.raises(ValueError, match="samples_per_period = 10"):
        run_component(FlappingPower(num_nodes=1, samples_per_period=10), {})
    with pytest.raises(ValueError, match=r"kappa = 1 .*\(0, 1\)"):
        run_component(FlappingPower(num_nodes=1, kappa=1.0), {})


ENDURANCE_INPUTS = {
    "mass": np.array([0.001, 0.01, 1.0]),
    "battery_fraction": np.array([0.0, 0.5, 1.0]),
    "P_total": np.array([0.6, 2.4, 78.0]),
    "P_flexible": np.array([0.06, 0.57, 67.0]),
}


def test_battery_endurance_partials():
    check_component(BatteryEndurance(num_nodes=N), ENDURANCE_INPUTS)
    check_component(BatteryEndurance(num_nodes=N, include_flexible=False),
                    {k: v for k, v in ENDURANCE_INPUTS.items() if k != "P_flexible"})


def test_flight_time_is_linear_in_battery_fraction_and_zero_without_battery():
    mu = np.linspace(0.0, 1.0, 11)
    n = len(mu)
    prob = run_component(BatteryEndurance(num_nodes=n), {
        "mass": np.full(n, 0.01), "battery_fraction": mu, "P_total": np.full(n, 2.4),
        "P_flexible": np.full(n, 0.57), "specific_energy": np.full(n, 5e5), "efficiency": np.full(n, 0.8)})
    t = prob.get_val("flight_time", units="s")
    assert t[0] == 0.0
    np.testing.assert_allclose(t, 5e5 * mu * 0.01 * 0.8 / 2.4, rtol=1e-14)
    np.testing.assert_allclose(np.diff(t, 2), 0.0, atol=1e-9 * t.max())
    np.testing.assert_allclose(prob.get_val("payload"), (1 - mu) * 0.01, rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(prob.get_val("payload") + prob.get_val("battery_mass"), 0.01, rtol=1e-14)
    assert np.all(prob.get_val("flight_time_flexible")[1:] > t[1:])


@pytest.mark.parametrize("name,value,match", [
    ("battery_fraction", 1.2, r"battery_fraction = 1.2 \(node 0\) .*\[0, 1\]"),
    ("battery_fraction", -0.1, r"battery_fraction = -0.1"),
    ("specific_energy", 0.0, r"specific_energy = 0 J/kg .*\(0, inf\]"),
    ("efficiency", 0.0, r"efficiency = 0 .*\(0, 1\]"),
    ("efficiency", 1.1, r"efficiency = 1.1"),
    ("P_total", 0.0, r"P_total = 0 W .*\(0, inf\]"),
    ("P_flexible", np.nan, r"P_flexible must be finite"),
    ("mass", 0.0, r"mass = 0 kg"),
])
def test_battery_endurance_bad_input_never_gives_inf_or_nan(name, value, match):
    inputs = {"mass": 0.01, "battery_fraction": 0.5, "P_total": 2.4, "P_flexible": 0.5, name: value}
    with pytest.raises(om.AnalysisError, match=match):
        run_component(BatteryEndurance(num_nodes=1), inputs)


def _eq18_inputs(seed=0, n_harmonics=4):
    from marsflap.physics import moment_harmonics as mh
    rng = np.random.default_rng(seed)
    nc = mh.n_coefficients(n_harmonics)
    inputs = {k: v for k, v in POWER_INPUTS.items() if not k.startswith("CP_")}
    inputs.update(c=np.array([0.0195, 0.0595, 0.123]),
                  CM_flap_harmonics=0.3 * rng.normal(size=(N, nc)),
                  CM_pitch_harmonics=0.3 * rng.normal(size=(N, nc)))
    return inputs


@pytest.mark.parametrize("inertia", ip.INERTIA_MODELS)
def test_eq18_power_model_partials_central_differences(inertia):
    # atol: entries of order 1e-6 (of Jacobians of order 1-10) where a step moves a sample across the
    # kink of Xi (the positive set depends on the moment series); complex step checks them exactly
    _fd_check(FlappingPower(num_nodes=N, power_model="eq16-18", n_harmonics=4, inertia=inertia), _eq18_inputs(),
              atol=1e-5)


def test_eq18_power_model_partials_complex_step():
    check_component(FlappingPower(num_nodes=N, power_model="eq16-18", n_harmonics=4), _eq18_inputs(1),
                    method="cs", atol=1e-12, rtol=1e-9)


def test_eq18_power_model_is_below_its_upper_bound_and_equals_it_without_competition():
    """eq. 16-18 <= the four-term sum; with the aerodynamic series equal to the upper-bound model's
    inputs on the same histories, the upper-bound output equals FlappingPower(upper-bound)."""
    from marsflap.physics import moment_harmonics as mh
    inputs = _eq18_inputs(2)
    prob = run_component(FlappingPower(num_nodes=N, power_model="eq16-18", n_harmonics=4), inputs,
                         complex_step=False)
    total, bound = prob.get_val("P_total"), prob.get_val("P_total_upper_bound")
    assert np.all(total <= bound) and np.all(total > 0)
    np.testing.assert_allclose(prob.get_val("P_total"), 2 * (prob.get_val("P_flap_wing") + prob.get_val("P_pitch_wing")))
    np.testing.assert_allclose(prob.get_val("P_flexible"),
                               2 * (prob.get_val("P_aero_flap_wing") + prob.get_val("P_aero_pitch_wing")))
    # the same aerodynamic means fed to the upper-bound model give its P_total = our P_total_upper_bound
    qp = 0.5 * inputs["rho"] * inputs["U_ref"] ** 3 * inputs["S"]
    ub_inputs = dict(POWER_INPUTS, CP_aero_flap=prob.get_val("P_aero_flap_wing") / qp,
                     CP_aero_pitch=prob.get_val("P_aero_pitch_wing") / qp)
    ub = run_component(FlappingPower(num_nodes=N), ub_inputs, complex_step=False)
    np.testing.assert_allclose(ub.get_val("P_total"), bound, rtol=1e-12)
    assert mh.n_coefficients(4) == prob.get_val("CM_flap_harmonics").shape[1]


def test_eq18_power_model_rejects_bad_input():
    inputs = _eq18_inputs(3)
    inputs["c"] = np.array([0.02, -0.06, 0.12])
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("comp", FlappingPower(num_nodes=N, power_model="eq16-18", n_harmonics=4),
                             promotes=["*"])
    prob.setup()
    for k, v in inputs.items():
        prob.set_val(k, v)
    with pytest.raises(om.AnalysisError, match=r"c must be in \(0, inf\]|c .*-0.06"):
        prob.run_model()


def test_eq18_power_model_writes_partials_into_the_jacobian_in_chunks(monkeypatch):
    """Over more designs than a chunk (7 designs in chunks of 3), with error factors other than 1, the
    eq. 16-18 partials go straight into the Jacobian's arrays (every sub-Jacobian but the factors') and
    still pass complex step: the factors' partials are taken before the scaled series' are scaled in place."""
    from marsflap.components import flapping_power as fp
    from marsflap.physics import power
    monkeypatch.setattr(power, "EQ18_CHUNK_DESIGNS", 3)
    seen = []

    def spy(*args, partials_out=None, **kwargs):
        if kwargs.get("partials"):
            seen.append(partials_out)
        return power.flapping_power_eq18(*args, partials_out=partials_out, **kwargs)
    monkeypatch.setattr(fp, "flapping_power_eq18", spy)
    n = 7
    inputs = {k: np.resize(v, (n,) + np.shape(v)[1:]) for k, v in _eq18_inputs(4).items()}
    inputs.update(CP_aero_flap_factor=np.linspace(0.8, 1.2, n), CP_aero_pitch_factor=np.linspace(1.3, 0.7, n))
    comp = FlappingPower(num_nodes=n, power_model="eq16-18", n_harmonics=4)
    check_component(comp, inputs, method="cs", atol=1e-12, rtol=1e-9)
    declared = sum(x not in fp.AERO_FACTORS for wrt in comp._wrt.values() for x in wrt)
    assert seen and all(sum(map(len, views.values())) == declared for views in seen)
