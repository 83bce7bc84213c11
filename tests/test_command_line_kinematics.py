"""``marsflap size --pitch-amplitude ANGLE --delta D`` (issue 22, item 2): the flags need a unit (the
angle) or a positive number (delta), reach the model, and a three-input surrogate refuses them."""

import argparse
import json
import math
import re

import pytest

from marsflap.cli import main
from marsflap.cli_arguments import parse_angle


def test_parse_angle_needs_a_unit():
    assert parse_angle("40deg") == pytest.approx(math.radians(40.0))
    assert parse_angle("0.7 rad") == 0.7
    with pytest.raises(argparse.ArgumentTypeError, match="angle 40: give a unit, e.g. 40deg or 40rad"):
        parse_angle("40")
    with pytest.raises(argparse.ArgumentTypeError, match="angle unit 'grad' is unknown; allowed: deg, rad"):
        parse_angle("40grad")


def test_size_at_another_pitch_amplitude_and_delta(capsys):
    assert main(["size", "--pitch-amplitude", "40deg", "--delta", "1.5", "--surrogate", "quasi-steady-kinematics",
                 "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert rec["pitch_amplitude_deg"] == pytest.approx(40.0) and rec["delta"] == 1.5
    assert rec["lift_to_weight"] == pytest.approx(1.0, abs=1e-6)
    assert "low fidelity" in rec["surrogate"] and "quasi_steady_kinematics" in rec["surrogate"]
    assert "low fidelity" in rec["phase_surrogate"]
    assert main(["size", "--surrogate", "quasi-steady-kinematics", "--json"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert paper["pitch_amplitude_deg"] == pytest.approx(45.0) and paper["delta"] == 2.0
    assert abs(rec["R_m"] / paper["R_m"] - 1.0) > 1e-3 and rec["P_total_W"] != pytest.approx(paper["P_total_W"])
    assert main(["size", "--pitch-amplitude", "40deg", "--delta", "1.5", "--surrogate",
                 "quasi-steady-kinematics"]) == 0
    assert re.search(r"pitch amplitude A, rotation shape delta \(eq\. 4\) +40 deg, 1\.5\n", capsys.readouterr().out)


def test_a_three_input_model_refuses_the_flags(capsys):
    assert main(["size", "--pitch-amplitude", "40deg"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("marsflap size: error: pitch_amplitude = 40 deg")
    assert "'navier-stokes-v3'" in err and "trained only at the paper's kinematics, pitch_amplitude A = 45 deg and " \
                                           "delta = 2" in err
    assert "models that accept other values: 'quasi-steady-kinematics'" in err and "\n" not in err
    assert main(["size", "--delta", "1.5", "--surrogate", "quasi-steady"]) == 2
    assert "delta = 1.5" in capsys.readouterr().err
    for flags, text in ((["--pitch-amplitude", "40"], "angle 40: give a unit, e.g. 40deg or 40rad"),
                        (["--delta", "-1"], "delta = -1 is outside the allowed range (0, inf)")):
        with pytest.raises(SystemExit) as stop:         # a usage error: argparse's exit status 2
            main(["size", *flags])
        assert stop.value.code == 2 and text in capsys.readouterr().err
