"""The technology plane (least specific power / torque density that closes a mission) and the tornado
of the gross mass over unsourced inputs, against closed-loop MissionSizing solves."""

import numpy as np
import pytest

from marsflap.explore import mission_technology as mt
from marsflap.explore.mission import solve_mission
from marsflap.groups.mission_scan import light_root, mass_spiral
from marsflap.groups.mission_sizing import InfeasibleMissionError

PAYLOAD, TIME, AR, K, ETA = 0.005, 600.0, 2.0, 0.2, 1.0
#: the what-if actuator of the mission study (closes the missions here; unsourced placeholders)
WHAT_IF = dict(specific_power=1000.0, efficiency=0.63, m_avionics=0.002)


@pytest.fixture(scope="module")
def loads():
    return mt.design_loads(AR, K, ETA, np.geomspace(2e-3, 0.4, 120))


def test_light_roots_is_light_root_row_by_row():
    rng = np.random.default_rng(3)
    m = np.geomspace(1e-3, 1.0, 15)
    closure = rng.normal(size=(40, 15))
    closure[:5, 0] = -0.5                                  # rows whose first point already closes
    valid = rng.random((40, 15)) > 0.2
    got = mt.light_roots(m, closure, valid)
    for j in range(40):
        ref = light_root(m, closure[j], valid[j])
        assert (np.isnan(got[j]) if ref is None else got[j] == pytest.approx(ref, rel=1e-12))
    assert np.isnan(got).any() and np.isfinite(got).any()


def test_required_mass_is_the_mission_budget(loads):
    # the technology-plane assembly equals MissionBudget's own mass_required at non-default inputs
    inputs = dict(specific_power=700.0, torque_density=4.0, efficiency=0.5, structure_fraction=0.1,
                  m_avionics=0.003, P_avionics=0.05, specific_energy=4e5, depth_of_discharge=0.7)
    i = [10, 60, 110]
    req = mt.required_mass(loads, PAYLOAD, TIME, **inputs)[0, i]
    vals = {"m_payload": PAYLOAD, "flight_time_required": TIME, "aspect_ratio": AR, "reduced_frequency": K,
            "mach_max": 0.1, "eta_flap": ETA, "eta_pitch": ETA, "wing_mass_fraction": 0.027, **inputs}
    sp = mass_spiral({k: np.full(3, v) for k, v in vals.items()}, mt.BUDGET_OPTIONS, loads["mass"][0, i][:, None])
    assert req == pytest.approx(sp["mass_required"][:, 0], rel=1e-9)


def test_least_specific_power_closes_and_a_lower_one_does_not(loads):
    rtol = 1e-3
    eff = 0.63
    sp = float(mt.least_specific_power(loads, PAYLOAD, TIME, 10.0, eff, rtol=rtol)[0])
    assert 100.0 < sp < 1e4
    # on the mass grid: sp closes, sp / (1 + rtol) does not
    m_map = mt.gross_mass(loads, PAYLOAD, TIME, sp, 10.0, eff)[0]
    assert np.isfinite(m_map) and np.isnan(mt.gross_mass(loads, PAYLOAD, TIME, sp / (1 + rtol), 10.0, eff)[0])
    # closed loop (MissionSizing, fine scan): 2 % above closes at the map's mass, 2 % below is infeasible
    opts = {"scan_points": 200}
    prob = solve_mission(PAYLOAD, TIME, AR, K, ETA, specific_power=1.02 * sp, efficiency=eff, options=opts)
    closed = prob.get_val("mass", units="kg")[0]
    assert abs(prob.get_val("mass_closure")[0]) < 1e-8
    assert closed == pytest.approx(mt.gross_mass(loads, PAYLOAD, TIME, 1.02 * sp, 10.0, eff)[0], rel=0.01)
    with pytest.raises(InfeasibleMissionError, match="infeasible mission"):
        solve_mission(PAYLOAD, TIME, AR, K, ETA, specific_power=sp / 1.02, efficiency=eff, options=opts)


def test_least_torque_density_and_the_map_agree(loads):
    eff = 0.63
    td = float(mt.least_torque_density(loads, PAYLOAD, TIME, 5000.0, eff, rtol=1e-3)[0])
    SP, TD = np.array([5000.0]), np.array([td / 1.01, td * 1.01])
    M, best = mt.technology_map(loads, PAYLOAD, TIME, SP, TD, eff)
    assert np.isnan(M[0, 0]) and np.isfinite(M[0, 1]) and best[0, 0] == -1 and best[0, 1] == 0
    # more specific power or torque density never makes the vehicle heavier
    M2, _ = mt.technology_map(loads, PAYLOAD, TIME, [2000.0, 5000.0, 20000.0], [2 * td, 4 * td], eff)
    assert np.all(np.diff(M2, axis=0) <= 1e-12) and np.all(np.diff(M2, axis=1) <= 1e-12)


def test_tornado_orders_bars_by_swing_and_re_solves_each_end():
    ranges = {"P_avionics": (0.0, 0.05, "W", "test"), "structure_fraction": (0.05, 0.25, "", "test")}
    base, bars = mt.tornado(PAYLOAD, 300.0, WHAT_IF, ranges, aspect_ratio=AR, reduced_frequency=K, eta=ETA)
    assert [b["name"] for b in bars] == ["structure_fraction", "P_avionics"]
    assert bars[0]["swing_kg"] > bars[1]["swing_kg"] > 0
    assert bars[0]["mass_low_kg"] < base < bars[0]["mass_high_kg"]
    # an end is the closed-loop gross mass with that one input changed
    again = solve_mission(PAYLOAD, 300.0, AR, K, ETA, **{**WHAT_IF, "structure_fraction": 0.25})
    assert bars[0]["mass_high_kg"] == pytest.approx(again.get_val("mass", units="kg")[0], rel=1e-9)
    assert bars[1]["mass_low_kg"] == pytest.approx(base, rel=1e-9)       # P_avionics' low end is the baseline


def test_tornado_records_an_infeasible_end_with_its_message():
    base, bars = mt.tornado(PAYLOAD, 300.0, WHAT_IF, {"specific_power": (100.0, 1000.0, "W/kg", "test")},
                            aspect_ratio=AR, reduced_frequency=K, eta=ETA)
    (bar,) = bars
    assert np.isnan(bar["mass_low_kg"]) and bar["message_low"].startswith("infeasible mission")
    assert bar["swing_kg"] == np.inf and bar["mass_high_kg"] == pytest.approx(base, rel=1e-9)
