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
    """--fixed-mach: the previous mission --optimise (the tip Mach number held at --mach-max)."""
    argv = ["mission", "--payload", "5g", "--flight-time", "5min", "--eta", "1", "--specific-power", "1000",
            "--efficiency", "0.63", "--avionics-mass", "2g", "--optimise", "--fixed-mach", "--max-span", "22cm",
            "--json"]
    assert main(argv) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["R_m"] == pytest.approx(0.22, rel=1e-4)
    span = [b for b in rec["binding"] if b["name"] == "R"]
    assert span and span[0]["flag"] == "--max-span"
    assert rec["M_tip"] == 0.1 and rec["tip_mach"]["mode"] == "fixed"
    assert "mach_max" not in {b["name"] for b in rec["binding"]}


def test_mission_optimise_chooses_the_tip_speed_table_and_json(capsys):
    """5 g for 10 min, what-if actuator: below M ~ 0.07 a slower tip closes heavier, so with --mach-max
    0.06 the chosen tip Mach number is the limit, reported as binding with its flag."""
    argv = ["mission", "--payload", "5g", "--flight-time", "10min", "--specific-power", "1000", "--efficiency",
            "0.63", "--optimise", "--mach-max", "0.06"]
    assert main(argv + ["--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    tip = rec["tip_mach"]
    assert tip["mode"] == "free" and tip["at_limit"] and rec["M_tip"] == 0.06 and tip["limit"] == 0.06
    assert all(e["gross_mass_kg"] is None or e["gross_mass_kg"] >= rec["gross_mass_kg"] for e in tip["evaluations"])
    assert len(tip["evaluations"]) == tip["solves"] >= 2
    upper = [b for b in rec["binding"] if (b["name"], b["side"]) == ("mach_max", "upper")]
    assert upper and upper[0]["flag"] == "--mach-max"
    assert rec["bands"]["gross_mass_kg"]["from"]                       # the bands re-solve at the chosen M
    # the table's rows of the same record (the CLI prints them after the budget)
    from marsflap.cli_mission import _tip_mach_rows
    from marsflap.cli_optimise import _binding_rows
    out = "\n".join(f"{a:<22}{b}" for a, b in _tip_mach_rows(tip) + _binding_rows(rec["binding"]))
    assert "tip Mach M_tip        0.06 (chosen in [0.02, 0.06]" in out
    assert "tip Mach number at its limit (eq. 8): mach_max = 0.06 (moved by --mach-max)" in out


def test_mission_optimise_closing_at_no_tip_speed_is_refused(capsys):
    """100 h: the battery outweighs the vehicle at every tip Mach number of the start grid."""
    assert main(["mission", "--payload", "5g", "--flight-time", "100h", "--specific-power", "1000",
                 "--efficiency", "0.63", "--optimise"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith("marsflap mission: error: infeasible mission: battery fraction")
    assert "x M_tip [0.1, 0.0585, 0.0342, 0.02]" in err                # every tip Mach level was tried
    assert "the mission closes at AR 4, k 0.2, M_max 0.1" in err and "--flight-time " in err
