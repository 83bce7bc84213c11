import json
import subprocess
import sys

import argparse
import pytest

from marsflap.cli import main
from marsflap.cli_arguments import parse_mass


@pytest.mark.parametrize("text, kg", [("10g", 0.01), ("0.5 kg", 0.5), ("250mg", 2.5e-4), ("1E1G", 0.01)])
def test_parse_mass_units(text, kg):
    assert parse_mass(text) == pytest.approx(kg)


@pytest.mark.parametrize("text, match", [("10lb", "unit 'lb'"), ("abc", "not a number"),
                                         ("nang", "not a number|finite"),
                                         ("2", "mass 2: give a unit, e.g. 2g or 2kg")])
def test_parse_mass_errors(text, match):
    with pytest.raises(argparse.ArgumentTypeError, match=match):
        parse_mass(text)


def test_parse_mass_leaves_the_range_to_the_model(capsys):
    """The parser reads a mass; its range is checked once, where it enters the model (the variable
    table's [1 mg, 1 t]), so a negative or zero mass gets the same one line as a too large one."""
    assert parse_mass("-1g") == pytest.approx(-1e-3)
    assert main(["size", "--mass=-1g"]) == 2
    assert capsys.readouterr().err.strip() == ("marsflap size: error: mass = -0.001 kg (node 0) is outside the "
                                               "allowed range [1e-06, 1000] kg")


def test_size_json_has_unit_named_keys(capsys):
    assert main(["size", "--mass", "10g", "--aspect-ratio", "4", "--reduced-frequency", "0.2", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    for key in ("Re", "CL", "R_m", "c_m", "S_m2", "f_Hz", "Phi_deg", "U_ref_m_s", "U_tip_m_s"):
        assert key in rec
    assert rec["Phi_deg"] == pytest.approx(35.8, abs=0.05)
    assert rec["lift_to_weight"] == pytest.approx(1.0, abs=1e-4)
    assert "high fidelity" in rec["surrogate"] and "navier_stokes" in rec["surrogate"]


def test_no_arguments_sizes_the_showcase_vehicle(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "10 g" in out and "35.81 deg" in out and "high fidelity" in out


def test_bad_input_exits_with_a_message(capsys):
    assert main(["size", "--reduced-frequency", "0.05", "--aspect-ratio", "2"]) == 2
    assert "at most 90 deg" in capsys.readouterr().err


def test_console_script_runs():
    out = subprocess.run([sys.executable, "-m", "marsflap.cli", "size", "--mass", "0.1kg", "--json"],
                         capture_output=True, text=True, check=True).stdout
    assert json.loads(out)["mass_kg"] == 0.1


def test_n2_and_ns_subcommands_are_wired(tmp_path, capsys):
    out = tmp_path / "n2.html"
    assert main(["n2", "--out", str(out), "--model", "sizing"]) == 0
    assert out.exists() and "N2 diagram: marsflap sizing" in out.read_text()   # content: tests/explore
    from marsflap.cli import build_parser
    args = build_parser().parse_args(["ns", "run", "some_case"])
    assert args.case_dir == "some_case"


def test_size_with_the_eq18_power_model(capsys):
    """--power-model eq16-18: eq. 16-18 per axis from the quasi-steady phase model; the four-term sum
    on the same histories is reported beside it and is larger."""
    assert main(["size", "--mass", "10g", "--power-model", "eq16-18", "--phase-surrogate", "quasi-steady",
                 "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["power_model"] == "eq16-18" and "low fidelity" in rec["phase_surrogate"]
    assert 1.05 < rec["P_total_upper_bound_W"] / rec["P_total_W"] < 1.2     # 11 % at 10 g / AR 4 / k 0.2
    assert "power_surrogate" not in rec                                      # the C_P networks are not used
    assert main(["size", "--mass", "10g", "--power-model", "eq16-18", "--phase-surrogate", "quasi-steady"]) == 0
    out = capsys.readouterr().out
    assert "eq. 16-18 per axis" in out and "upper bound" in out


def test_size_json_keys_are_in_the_units_they_name():
    """SIZE_KEYS' units are applied (they were declared and ignored, issue 21): a key in cm gets the
    size_design value converted, a unit mismatch in kind is an error."""
    import numpy as np

    from marsflap.cli_size import SIZE_KEYS, size_key_value
    from marsflap.explore.sizing import SIZING_OUTPUTS
    res = {"R": np.array([0.23]), "Re": np.array([850.0])}
    assert size_key_value(res, "R", "cm") == pytest.approx(23.0)
    assert size_key_value(res, "R", "m") == 0.23 and size_key_value(res, "Re", None) == 850.0
    with pytest.raises(ValueError, match="SIZE_KEYS: Re is None in size_design but 'm'"):
        size_key_value(res, "Re", "m")
    for key, (name, unit) in SIZE_KEYS.items():
        assert (unit is None) == (SIZING_OUTPUTS[name] is None), key
