"""Bands (marsflap.explore.uncertainty): the linearised propagation against direct re-solves, the
stated accuracy as the registry states it, the lift margin, and a mission's re-solved band ends."""

import re

import numpy as np
import pytest

from marsflap.explore import uncertainty as u
from marsflap.explore.sizing import size_design
from marsflap.problems import solve_problem
from marsflap.surrogate.registry import describe

DESIGN = dict(mass=np.array([0.01]), aspect_ratio=np.array([4.0]), reduced_frequency=np.array([0.2]),
              battery_fraction=np.array([0.5]))
CHECKED = {"R": ("R", "m"), "f": ("f", "Hz"), "P_total_W": ("P_total", "W"), "P_aero_W": ("P_aero", "W"),
           "flight_time_min": ("flight_time", "min")}
#: the linearised shift of each number at +e_q must match the central re-solve to this fraction of the band
TOLERANCE = 0.10


@pytest.fixture(scope="module")
def vehicle():
    prob = solve_problem("vehicle", DESIGN, 1)
    bands, sources = u.design_bands(prob, CHECKED)
    return prob, bands, sources[0]


def test_stated_precision_is_the_registry_s(vehicle):
    acc = u.stated_precision()
    text = describe()
    for q in u.QUANTITIES:       # the numbers describe() prints are the ones propagated
        assert f"{q} {100 * acc[q]:.1f} %" in text
    _, _, sources = vehicle
    assert sources["CL"]["data_precision"] == acc["CL"] and 0 < sources["CL"]["ensemble_spread"] < 0.05
    assert sources["CL"]["combined"] == pytest.approx(np.hypot(acc["CL"], sources["CL"]["ensemble_spread"]))


def test_a_model_without_stated_precision_has_only_the_spread(tmp_path):
    # every shipped model states a precision (tests/surrogate/test_ns_setup_validation.py); a model trained
    # on other data states none: here the medium NS networks relabelled as trained on 'my_data'
    import json
    import shutil

    from marsflap.surrogate.registry import model_directory
    own = tmp_path / "own_model"
    shutil.copytree(model_directory("navier-stokes"), own)
    for f in own.glob("*.json"):
        m = json.loads(f.read_text())
        if "trained_on" in m:
            m["trained_on"]["dataset"] = "my_data"
            f.write_text(json.dumps(m))
    acc, stated = u.stated_precision(str(own)), u.precision_stated(str(own))
    assert acc == {q: 0.0 for q in u.QUANTITIES} and not any(stated.values())
    text = u.source_text("CL", u.error_sources(acc, {"CL": np.array([0.01])}, stated)["CL"])
    assert "no data precision stated" in text and "ensemble spread (network disagreement) 1 %" in text


@pytest.mark.parametrize("q", list(u.QUANTITIES))
def test_linearised_band_matches_direct_re_solves(vehicle, q):
    prob, bands, sources = vehicle
    e = sources[q]["combined"]
    factor = u.QUANTITIES[q][0]
    ends = [solve_problem("vehicle", dict(DESIGN, **{factor: np.array([1.0 + s * e])}), 1) for s in (-1, 1)]
    moved = 0
    for key, (name, units) in CHECKED.items():
        y0 = float(prob.get_val(name, units=units)[0])
        lo, hi = (float(p.get_val(name, units=units)[0]) for p in ends)
        central = (hi - lo) / 2 / y0                       # relative shift at +e by re-solve
        lin = float(bands[key]["contribution"][q][0])      # relative shift at +e, linearised
        width = float(bands[key]["relative"][0])
        assert abs(lin - central) <= TOLERANCE * width, (key, lin, central, width)
        moved += abs(central) > 1e-6
    assert moved >= (4 if q == "CL" else 3)      # <CL> moves the wing and the power, C_P the power only


def test_the_flap_amplitude_has_no_band_and_the_wing_moves_with_cl():
    res = size_design(0.01, 4.0, 0.2, power=False, bands=True)
    assert float(res["bands"]["Phi"]["relative"][0]) == pytest.approx(0.0, abs=1e-12)     # eq. 13: k and AR only
    # lift ~ c^2 <CL>(Re): R, c move by about half the <CL> error, S by about all of it
    e = res["band_sources"][0]["CL"]["combined"]
    assert 0.3 * e < float(res["bands"]["R"]["relative"][0]) < 0.7 * e
    assert float(res["bands"]["S"]["relative"][0]) == pytest.approx(2 * float(res["bands"]["R"]["relative"][0]))


def test_lift_margin_multiplies_the_lift_requirement():
    base = size_design(0.01, 4.0, 0.2)
    m = size_design(0.01, 4.0, 0.2, lift_margin=1.1)
    # 2 <L> at the surrogate's <CL> = 1.1 W: S <CL>(Re) grows by exactly 1.1 (U_ref, rho fixed by the Mach limit)
    ratio = (m["S"] * m["CL"]) / (base["S"] * base["CL"])
    assert ratio[0] == pytest.approx(1.1, rel=1e-8)
    assert 1.05 < (m["S"] / base["S"])[0] < 1.15     # the wing itself: 1.1 up to the change of <CL> with Re
    assert m["lift_margin"][0] == 1.1 and m["CL_factor"][0] == pytest.approx(1 / 1.1)
    band = size_design(0.01, 4.0, 0.2, lift_margin="band", bands=True)
    e = np.hypot(u.stated_precision()["CL"], base["CL_std"][0] / base["CL"][0])
    assert band["lift_margin"][0] == pytest.approx(1 / (1 - e), rel=1e-12)


@pytest.mark.parametrize("value, match", [(0.9, "lift_margin = 0.9 is outside the allowed range [1, inf)"),
                                          (float("nan"), "lift_margin = nan"),
                                          ("lots", "lift_margin = 'lots' is neither a number >= 1 nor 'band'")])
def test_bad_lift_margin_is_refused(value, match):
    with pytest.raises(ValueError, match=re.escape(match)):
        size_design(0.01, 4.0, 0.2, lift_margin=value)


def test_mission_band_ends_are_re_solves():
    from marsflap.explore.mission import mission_report, solve_mission
    kw = dict(eta_flap=0.9, eta_pitch=0.9, specific_power=1000.0, efficiency=0.63, m_avionics=0.002)
    prob = solve_mission(0.005, 300.0, 3.0, 0.25, **kw)
    rec = mission_report(prob)
    out = u.mission_bands(prob, rec, {k: u.MISSION_BAND_OUTPUTS[k] for k in ("gross_mass_kg", "battery_kg")})
    b = out["bands"]["gross_mass_kg"]
    e = out["band_errors"]["CL"]["combined"]
    low_cl = solve_mission(0.005, 300.0, 3.0, 0.25, **kw, CL_factor=1.0 - e)       # one band end, directly
    assert b["ends"]["CL"][0] == pytest.approx(float(low_cl.get_val("mass", units="kg")[0]), rel=1e-7)
    assert b["ends"]["CL"][0] > rec["gross_mass_kg"] > b["ends"]["CL"][1]     # less lift, heavier vehicle
    assert b["low"] < rec["gross_mass_kg"] < b["high"] and b["plus"] > b["minus"] > 0   # the spiral: skewed up
    # the linearised band lies between the two sides of the re-solved one
    assert b["minus"] < b["linearised_plus_minus"] < b["plus"]
    acc = u.stated_precision()["CL"]
    assert f"data precision {100 * acc:.1f} %" in b["source"] and "re-solves" in b["source"]
