"""`marsflap mission`: the mass-budget table, --json, unit parsing and one-line errors; plugin entry points."""

import argparse
import json
import tomllib
from importlib import import_module
from pathlib import Path

import pytest

from marsflap.cli import main
from marsflap.cli_arguments import parse_time


@pytest.mark.parametrize("text, s", [("30min", 1800.0), ("90 s", 90.0), ("1.5h", 5400.0)])
def test_parse_time_units(text, s):
    assert parse_time(text) == pytest.approx(s)


@pytest.mark.parametrize("text, match", [("3 days", "unit 'days'"), ("-5min", "positive"), ("abc", "not a number"),
                                         ("120", "flight time 120: give a unit, e.g. 120s or 120min")])
def test_parse_time_errors(text, match):
    with pytest.raises(argparse.ArgumentTypeError, match=match):
        parse_time(text)


def test_mission_table(capsys):
    assert main(["mission", "--payload", "5g", "--flight-time", "5min", "--aspect-ratio", "3",
                 "--reduced-frequency", "0.25", "--eta", "0.9", "--specific-power", "1000", "--efficiency", "0.63", "--avionics-mass", "2g"]) == 0
    out = capsys.readouterr().out
    for label in ("payload", "avionics", "battery", "actuators", "structure / fuselage", "wings (both)",
                  "gross mass", "peak flap torque"):
        assert label in out
    assert "5 g" in out and "100.0%" in out
    assert "tip Mach number M_tip" in out and "  0.1\n" in out       # held at --mach-max without --optimise
    # the overridden actuator values are named as such, the class's own as the class's (issue 20)
    assert "bldc-gearbox, overridden: specific power, efficiency" in out
    assert "1000 W/kg (set by --specific-power)" in out and "(bldc-gearbox class)" in out
    assert "efficiency 0.63, set by --efficiency" in out
    # the <CL> surrogate and its measured accuracy
    from marsflap.surrogate.registry import describe
    assert "<CL> surrogate" in out and describe() in out and "accuracy" in describe()


def test_mission_json_closes(capsys):
    assert main(["mission", "--payload", "5g", "--flight-time", "300s", "--aspect-ratio", "3",
                 "--reduced-frequency", "0.25", "--eta", "0.9", "--json", "--specific-power", "1000", "--efficiency", "0.63", "--avionics-mass", "2g"]) == 0
    rec = json.loads(capsys.readouterr().out)
    parts = sum(rec[k] for k in ("payload_kg", "avionics_kg", "battery_kg", "actuators_kg", "structure_kg",
                                 "wings_kg"))
    assert parts == pytest.approx(rec["gross_mass_kg"], rel=1e-10)
    assert rec["flight_time_min"] == pytest.approx(5.0)
    assert rec["actuator"] == "bldc-gearbox"
    assert rec["actuator_overrides"] == {"specific_power": 1000.0, "efficiency": 0.63}
    assert rec["specific_power_W_kg"] == pytest.approx(1000.0) and rec["efficiency"] == pytest.approx(0.63)
    assert "accuracy" in rec["surrogate"]


def test_infeasible_mission_one_line_error(capsys):
    assert main(["mission", "--payload", "50g", "--flight-time", "30min"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "Traceback" not in err
    assert err.startswith("marsflap mission: error: infeasible mission: ")


@pytest.mark.parametrize("argv, match", [
    (["--eta", "1.5"], "eta = 1.5 is outside the allowed range [0, 1]"),
    (["--specific-power", "0"], "specific-power = 0 is outside the allowed range (0, inf)"),
    (["--actuator", "hydraulic"], "actuator = 'hydraulic' is unknown; allowed: bldc-gearbox, brushed-dc-gearmotor, piezo-bimorph, em-resonant"),
])
def test_bad_mission_input_one_line(capsys, argv, match):
    try:
        rc = main(["mission", "--payload", "5g", "--flight-time", "5min"] + argv)
    except SystemExit as exc:       # argparse: usage + one error line, exit status 2
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err


def test_mission_sizing_registered_as_openmdao_group():
    meta = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    eps = meta["project"]["entry-points"]
    groups = {v.split(":")[1]: v for v in eps["openmdao_group"].values()}
    assert "MissionSizing" in groups
    for group in ("openmdao_group", "openmdao_component"):
        for value in eps[group].values():
            mod, name = value.split(":")
            assert getattr(import_module(mod), name).__name__ == name
    from marsflap import api
    assert api.MissionSizing.__name__ == "MissionSizing" and "MissionSizing" in api.__all__


def test_mission_defaults_of_the_api_and_the_cli_agree():
    """solve_mission, minimise_gross_mass and `marsflap mission` read one table (issue 20: the API
    defaulted to k 0.4 and eta 0 while the CLI used k 0.2 and eta 1)."""
    import inspect

    from marsflap.cli import build_parser
    from marsflap.explore.mission import solve_mission
    from marsflap.explore.mission_optimise import minimise_gross_mass
    from marsflap.physics.mass_budget import MISSION_DEFAULTS

    args = build_parser().parse_args(["mission", "--payload", "5g", "--flight-time", "10min"])
    api = inspect.signature(solve_mission).parameters
    opt = inspect.signature(minimise_gross_mass).parameters
    for name, value in MISSION_DEFAULTS.items():
        assert getattr(args, name) == value, name
        assert api[name].default == value, name
        if name in opt:
            assert opt[name].default == value, name
    assert MISSION_DEFAULTS["reduced_frequency"] == 0.2 and MISSION_DEFAULTS["eta"] == 1.0


def test_mission_with_another_surrogate(capsys):
    """--surrogate sizes the mission with that model: its description in the JSON, its stated precision in
    the bands, another gross mass than the default's."""
    from marsflap.surrogate.registry import describe
    args = ["mission", "--payload", "5g", "--flight-time", "300s", "--aspect-ratio", "3", "--reduced-frequency",
            "0.25", "--eta", "0.9", "--json", "--specific-power", "1000", "--efficiency", "0.63", "--avionics-mass", "2g"]
    assert main(args) == 0
    default = json.loads(capsys.readouterr().out)
    assert main(args + ["--surrogate", "navier-stokes-v2"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["surrogate"] == describe("navier-stokes-v2") != default["surrogate"]
    assert rec["gross_mass_kg"] != pytest.approx(default["gross_mass_kg"], rel=1e-6)
    assert rec["band_errors"]["CL"]["data_precision"] != default["band_errors"]["CL"]["data_precision"]
    assert main(args[:-1] + ["2g", "--surrogate", "no-such-model"]) == 2
    assert "no-such-model" in capsys.readouterr().err


def test_mission_kinematics_given_and_chosen(capsys):
    """--pitch-amplitude/--delta size the mission at those kinematics with a five-input surrogate; with
    --optimise --free-kinematics the optimiser chooses them inside the training domain and the mission is no
    heavier than at the paper's kinematics; a three-input surrogate and a lone --free-kinematics are refused."""
    base = ["mission", "--payload", "1g", "--flight-time", "60s", "--surrogate", "quasi-steady-kinematics",
            "--specific-power", "2000", "--torque-density", "100", "--mach-max", "0.05", "--eta", "1", "--json"]
    assert main(base + ["--pitch-amplitude", "40deg", "--delta", "1.5"]) == 0
    given = json.loads(capsys.readouterr().out)
    assert given["pitch_amplitude_deg"] == pytest.approx(40.0) and given["delta"] == pytest.approx(1.5)
    assert "gross_mass_kg" in given["bands"]
    assert main(base + ["--optimise", "--fixed-mach"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert "delta" not in paper
    assert main(base + ["--optimise", "--fixed-mach", "--free-kinematics"]) == 0
    free = json.loads(capsys.readouterr().out)
    assert free["optimised"]["success"] and 25.0 <= free["pitch_amplitude_deg"] <= 65.0 and 0.5 <= free["delta"] <= 5.0
    assert free["gross_mass_kg"] <= paper["gross_mass_kg"] * (1 + 1e-9)
    assert main(["mission", "--payload", "1g", "--flight-time", "60s", "--pitch-amplitude", "40deg"]) == 2
    assert "five-input" in capsys.readouterr().err
    assert main(base + ["--free-kinematics"]) == 2
    assert "--optimise" in capsys.readouterr().err
