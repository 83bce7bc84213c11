"""`marsflap size` and `marsflap mission`: the bands beside the numbers, in the table and in JSON, and
--lift-margin."""

import json
import re

import pytest

from marsflap.cli import main
from marsflap.explore.uncertainty import stated_precision

MISSION = ["mission", "--payload", "5g", "--flight-time", "5min", "--aspect-ratio", "3", "--reduced-frequency",
           "0.25", "--eta", "0.9", "--specific-power", "1000", "--efficiency", "0.63", "--avionics-mass", "2g"]


def _size_json(capsys, *extra):
    assert main(["size", "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def test_size_json_carries_bands_and_keeps_its_keys(capsys):
    rec = _size_json(capsys)
    acc = stated_precision()
    for key in ("CL", "CL_std", "R_m", "c_m", "f_Hz", "Phi_deg", "P_total_W", "flight_time_min", "lift_to_weight"):
        assert key in rec                  # existing keys unchanged
    for key in ("R_m", "c_m", "S_m2", "f_Hz", "P_total_W", "flight_time_min", "CL", "Re"):
        b = rec["bands"][key]
        assert b["low"] < rec[key] < b["high"], key
        assert b["high"] - rec[key] == pytest.approx(b["plus_minus"]) and b["source"]
    assert rec["bands"]["CL"]["relative"] == pytest.approx(rec["band_errors"]["CL"]["combined"])
    assert rec["band_errors"]["CL"]["data_precision"] == acc["CL"]
    assert "C_P,flap" in rec["bands"]["P_total_W"]["from"] and rec["bands"]["R_m"]["from"] == ["<CL>"]
    assert f"data precision {100 * acc['CL']:.1f} %" in rec["bands"]["R_m"]["source"]
    assert "ensemble spread (network disagreement)" in rec["bands"]["R_m"]["source"]
    assert rec["bands"]["Phi_deg"]["plus_minus"] == 0.0 and rec["bands"]["Phi_deg"]["from"] == []
    assert rec["lift_margin"]["M"] == 1.0
    # the bands are precision bands, and say what they leave out (issue 19)
    assert "precision band" in rec["band_method"] and "Li & Nabawy" in rec["band_method"]


def test_size_table_shows_the_band_beside_each_number(capsys):
    assert main(["size"]) == 0
    out = capsys.readouterr().out
    acc = stated_precision()
    rows = {line[:55].strip(): line[55:] for line in out.splitlines()}
    for label in ("wing span R", "mean chord c", "flapping frequency f", "total power (rigid)",
                  "flight time (battery fraction 0.5)", "Reynolds number Re"):
        assert "+- " in rows[label] and "from <CL>" in rows[label], label
    assert f"data precision {100 * acc['CL']:.1f} %" in rows["mean lift coefficient <CL>"]
    assert re.fullmatch(r"\s*\d\.\de-0\d", rows["<CL> ensemble spread (network disagreement)"])  # spread, not accuracy
    assert "exact" in rows["flapping amplitude Phi"]
    assert "analytic total derivatives" in rows["bands (+-)"] and "lift margin (--lift-margin)" in rows


def test_lift_margin_sizes_a_larger_wing(capsys):
    base = _size_json(capsys)
    m = _size_json(capsys, "--lift-margin", "1.1")
    assert (m["S_m2"] * m["CL"]) / (base["S_m2"] * base["CL"]) == pytest.approx(1.1, rel=1e-8)
    assert m["S_m2"] > 1.05 * base["S_m2"]
    assert m["lift_margin"] == {"M": 1.1, "CL_factor": pytest.approx(1 / 1.1), "given": 1.1}
    assert m["lift_to_weight_at_surrogate_CL"] == pytest.approx(1.1, rel=1e-8)
    assert main(["size", "--lift-margin", "band"]) == 0
    out = capsys.readouterr().out
    assert "'band': hovers with <CL> at the lower end of its band" in out
    assert "lift / weight at the surrogate's <CL>" in out


@pytest.mark.parametrize("value, match", [("0.9", "lift-margin = 0.9 is outside the allowed range [1, inf)"),
                                          ("lots", "lift-margin = 'lots' is neither a number >= 1 nor 'band'")])
def test_bad_lift_margin_is_one_line(capsys, value, match):
    with pytest.raises(SystemExit) as exc:
        main(["size", "--lift-margin", value])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


def test_mission_json_and_table_carry_bands(capsys):
    assert main(MISSION + ["--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    for key in ("gross_mass_kg", "battery_kg"):
        b = rec["bands"][key]
        assert b["low"] < rec[key] < b["high"] and "<CL>" in b["from"], key
        assert "re-solves" in b["source"] and b["linearised_plus_minus"] > 0
    assert rec["lift_margin"]["M"] == 1.0 and "payload_kg" in rec            # existing keys kept
    # (a stronger actuator than MISSION's, so that the margin's band ends still close)
    stronger = [("1200" if a == "1000" else a) for a in MISSION]
    assert main(stronger + ["--lift-margin", "1.1"]) == 0
    out = capsys.readouterr().out
    gross = next(line for line in out.splitlines() if line.startswith("gross mass") and "+" in line)
    assert "from <CL>, C_P,flap, C_P,pitch" in gross
    assert "lift margin (--lift-margin)   1.1: the lift at the surrogate's <CL> is 1.1 x the weight" in out
