"""HoverVehicle: (mass, AR, k) -> power and endurance, total derivatives, design-space properties."""

import itertools

import numpy as np
import openmdao.api as om
import pytest
from conftest import PAPER_ASPECT_RATIOS, PAPER_MASSES_KG, PAPER_REDUCED_FREQUENCIES
from openmdao.utils.assert_utils import assert_check_totals

from marsflap.groups.hover_vehicle import POWER_REPORT_KEYS, HoverVehicle, power_report
from marsflap.physics import inertial_power as ip

OF = ["flight_time", "flight_time_flexible", "P_total", "P_specific"]
WRT = ["mass", "aspect_ratio", "reduced_frequency"]


def _vehicle(mass, AR, k, **options):
    n = len(mass)
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("vehicle", HoverVehicle(num_nodes=n, **options), promotes=["*"])
    prob.setup(force_alloc_complex=True)
    prob.set_val("mass", mass, units="kg")
    prob.set_val("aspect_ratio", AR)
    prob.set_val("reduced_frequency", k)
    prob.run_model()
    return prob


@pytest.fixture(scope="module")
def design_space():
    cases = np.array(list(itertools.product(PAPER_MASSES_KG, PAPER_ASPECT_RATIOS, PAPER_REDUCED_FREQUENCIES)))
    return cases, _vehicle(cases[:, 0], cases[:, 1], cases[:, 2])


def _max_rel(data):
    return max(np.max(np.abs(v["J_fwd"] - v["J_fd"])) / np.max(np.abs(v["J_fd"])) for v in data.values())


def test_check_totals_central_differences_to_1e6_relative():
    """Independent of the casadi Jacobian: central differences through the Newton-solved sizing."""
    prob = _vehicle(np.array([0.003, 0.03, 0.3]), np.array([3.0, 4.0, 5.0]), np.array([0.3, 0.4, 0.5]))
    data = prob.check_totals(of=OF, wrt=WRT, method="fd", form="central", step=1e-5, step_calc="rel_avg",
                             out_stream=None)
    assert _max_rel(data) < 1e-6
    assert_check_totals(data, atol=1e-30, rtol=1e-5)


def test_check_totals_complex_step():
    prob = _vehicle(np.array([0.001, 0.05]), np.array([2.5, 5.5]), np.array([0.25, 0.55]))
    data = prob.check_totals(of=OF, wrt=WRT, method="cs", out_stream=None)
    assert _max_rel(data) < 1e-7        # limited by the Newton tolerance
    assert_check_totals(data, atol=1e-30, rtol=1e-6)


def test_reference_design_10g_ar4_k02():
    """Fig. 8-9 reference design; regression values with the defaults (navier-stokes-v3, eq. 16-18)."""
    prob = _vehicle(np.array([0.01]), np.array([4.0]), np.array([0.2]))
    g = lambda name, units=None: float(prob.get_val(name, units=units)[0])  # noqa: E731
    m_w = 0.027 * 0.01 / 2
    assert g("m_w") == pytest.approx(m_w, rel=1e-14)
    # eq. 20 holds on the sized wing
    assert g("P_inertial_flap_wing") == pytest.approx(
        ip.harmonic_mean_flap_power(m_w, g("f"), g("R"), g("Phi")), rel=1e-3)
    assert g("P_inertial") == pytest.approx(1.841, rel=2e-3)
    assert g("P_aero") == pytest.approx(0.644, rel=2e-2)        # surrogate-dependent (quasi-steady: 0.566)
    # eq. 16-18 on the summed axis power lies below the four-term sum of the same histories
    assert g("P_total_upper_bound") == pytest.approx(g("P_inertial") + g("P_aero"), rel=1e-12)
    assert g("P_total") == pytest.approx(2.239, rel=2e-3) and g("P_total") < g("P_total_upper_bound")
    assert g("P_specific") == pytest.approx(g("P_total") / 0.01, rel=1e-14)
    assert g("P_inertial") > g("P_aero")                        # inertial power dominates (section 3.4)
    assert g("flight_time", "min") == pytest.approx(5e5 * 0.005 / g("P_total") / 60, rel=1e-12)


def test_flexible_below_rigid_over_the_36_case_design_space(design_space):
    cases, prob = design_space
    P_total, P_flex = prob.get_val("P_total"), prob.get_val("P_flexible")
    assert len(P_total) == 36 and np.all(np.isfinite(P_total))
    assert np.all(P_flex < P_total)
    assert np.all(prob.get_val("flight_time_flexible") > prob.get_val("flight_time"))


def test_design_space_trends_of_fig9(design_space):
    """Power rises with aspect ratio and with reduced frequency at fixed mass (section 3.4, Fig. 9)."""
    cases, prob = design_space
    P = prob.get_val("P_total").reshape(4, 3, 3)          # mass x AR x k
    assert np.all(np.diff(P, axis=2) > 0)                 # k
    P_in = prob.get_val("P_inertial").reshape(4, 3, 3)
    assert np.all(np.diff(P_in, axis=1) > 0)              # AR, inertial part
    assert np.all(np.diff(P, axis=0) > 0)                 # mass


def test_power_report_keys_and_units(design_space):
    cases, prob = design_space
    rows = power_report(prob)
    assert len(rows) == 36 and set(rows[0]) == set(POWER_REPORT_KEYS)
    i = 4
    assert rows[i]["P_total_W"] == pytest.approx(prob.get_val("P_total")[i])
    assert rows[i]["flight_time_min"] == pytest.approx(prob.get_val("flight_time")[i] / 60.0)
    assert rows[i]["payload_kg"] == pytest.approx(0.5 * cases[i, 0])
    assert rows[i]["battery_fraction"] == 0.5
    # a mapping works too
    one = power_report({name: prob.get_val(name, units=u) for name, u in POWER_REPORT_KEYS.values()})
    assert one[i] == pytest.approx(rows[i])


def test_battery_fraction_sweep_in_the_group():
    prob = _vehicle(np.full(3, 0.01), np.full(3, 2.0), np.full(3, 0.2))
    prob.set_val("battery_fraction", [0.0, 0.5, 1.0])
    prob.run_model()
    t = prob.get_val("flight_time_flexible", units="min")
    assert t[0] == 0.0 and t[2] == pytest.approx(2 * t[1], rel=1e-12)


def test_zero_battery_fraction_outside_range_is_an_analysis_error():
    prob = _vehicle(np.array([0.01]), np.array([4.0]), np.array([0.3]))
    prob.set_val("battery_fraction", 1.5)
    with pytest.raises(om.AnalysisError, match=r"battery_fraction = 1.5 .*\[0, 1\]"):
        prob.run_model()


def test_aero_power_coefficients_as_inputs():
    """aero_power_source='input': C_P comes from outside (e.g. the NS verification's CP_aero_*_NS)."""
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("vehicle", HoverVehicle(num_nodes=2, aero_power_source="input"), promotes=["*"])
    prob.setup()
    prob.set_val("mass", [0.01, 0.1])
    prob.set_val("CP_aero_flap", [2.0, 3.0])
    prob.set_val("CP_aero_pitch", [0.5, 0.25])
    prob.run_model()
    q3S = 0.5 * prob.get_val("rho") * prob.get_val("U_ref") ** 3 * prob.get_val("S")
    np.testing.assert_allclose(prob.get_val("P_aero"), 2 * np.array([2.5, 3.25]) * q3S, rtol=1e-14)
    assert "vehicle.aero_power_coefficients" not in [s.pathname for s in prob.model.system_iter()]
