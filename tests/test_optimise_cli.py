"""`marsflap optimise` and the new limits of `marsflap mission` (issue 20 items 2 and 4): flags with units,
the binding-constraint report in the table and the JSON, a refusal naming the flag that closes it."""

import argparse
import json

import pytest

from marsflap.cli import main, parse_frequency, parse_length


@pytest.mark.parametrize("text, value", [("30cm", 0.3), ("0.3 m", 0.3), ("250mm", 0.25)])
def test_parse_length(text, value):
    assert parse_length(text) == pytest.approx(value)


@pytest.mark.parametrize("text, match", [("30", "length 30: give a unit, e.g. 30cm or 30m"),
                                         ("3 ft", "unit 'ft'"), ("-1cm", "positive")])
def test_parse_length_errors(text, match):
    with pytest.raises(argparse.ArgumentTypeError, match=match):
        parse_length(text)


def test_parse_frequency():
    assert parse_frequency("5Hz") == pytest.approx(5.0)
    with pytest.raises(argparse.ArgumentTypeError, match="frequency 5: give a unit, e.g. 5Hz"):
        parse_frequency("5")


def test_optimise_span_limit_binds_json(capsys):
    assert main(["optimise", "--mass", "10g", "--max-span", "30cm", "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["success"] and rec["R_m"] == pytest.approx(0.3, rel=1e-5)
    span = [b for b in rec["binding"] if b["name"] == "R"]
    assert span and span[0]["side"] == "upper" and span[0]["flag"] == "--max-span" and span[0]["units"] == "m"
    assert rec["mach_max"] < 0.1 and rec["constraints"]["R"]["upper"] == pytest.approx(0.3)
    assert "accuracy" in rec["surrogate"]


def test_optimise_table_fixed_mach_and_frequency_limit(capsys):
    assert main(["optimise", "--mass", "10g", "--fixed-mach"]) == 0
    out = capsys.readouterr().out
    assert "0.1 (fixed (the paper's equality))" in out and "binding" in out and "<CL> model" in out
    assert main(["optimise", "--mass", "10g", "--min-frequency", "10Hz", "--max-frequency", "1kHz"]) == 0
    out = capsys.readouterr().out
    assert "flapping frequency at its lower limit: f = 10 Hz (moved by --min-frequency)" in out


def test_optimise_flight_time_needs_a_payload(capsys):
    assert main(["optimise", "--objective", "flight-time"]) == 2
    assert "--objective flight-time needs --payload" in capsys.readouterr().err


def test_optimise_bad_span_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["optimise", "--max-span", "30"])
    assert exc.value.code == 2
    assert "length 30: give a unit, e.g. 30cm or 30m" in capsys.readouterr().err


def test_refused_mission_names_the_limit_the_flag_and_the_value(capsys):
    assert main(["mission", "--payload", "0.1g", "--flight-time", "30s"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("marsflap mission: error: infeasible mission: actuator mass")
    assert "the mission closes at AR 4, k 0.2, M_max 0.1" in err and "--specific-power " in err
    value = float(err.split("--specific-power ")[1].split()[0].rstrip(","))
    assert value > 200.0                                   # the sourced class has 200 W/kg
    assert main(["mission", "--payload", "0.1g", "--flight-time", "30s", "--specific-power", f"{1.05 * value:g}",
                 "--json"]) == 0


def test_mission_optimise_span_limit_is_reported(capsys):
    argv = ["mission", "--payload", "5g", "--flight-time", "5min", "--eta", "1", "--specific-power", "1000",
            "--efficiency", "0.63", "--avionics-mass", "2g", "--optimise", "--max-span", "22cm", "--json"]
    assert main(argv) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["R_m"] == pytest.approx(0.22, rel=1e-4)
    span = [b for b in rec["binding"] if b["name"] == "R"]
    assert span and span[0]["flag"] == "--max-span"
