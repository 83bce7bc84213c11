"""runs/optimise_design.py at reduced size: both drivers agree with the grid, Pareto front written."""

import csv
import json

from script_loader import load_script


def test_optimise_reduced(tmp_path, capsys, recwarn):
    mod = load_script("optimise_design")
    out = tmp_path / "opt"
    assert mod.main(["--reduced", "--mass", "100g", "--out", str(out), "--no-progress"]) == 0
    assert str(out) in capsys.readouterr().out
    # OpenMDAO's expected "treated as atomic" warning for our Newton loop is hidden (issue 11, item 14);
    # before, it came once per optimisation problem (7 times here)
    atomic = [str(w.message) for w in recwarn if "treated as atomic" in str(w.message)]
    assert not atomic, f"{len(atomic)} 'treated as atomic' warnings: {atomic[0]}"
    s = json.loads((out / "summary.json").read_text())
    assert s["all_agree"] and s["mass_kg"] == 0.1
    for problem in ("specific_power", "flight_time"):
        optima = s["problems"][problem]["optima"]
        assert set(optima) == {"SLSQP", "IPOPT"}
        a, b = optima["SLSQP"], optima["IPOPT"]
        assert abs(a["aspect_ratio"] - b["aspect_ratio"]) < 1e-3
    rows = list(csv.DictReader((out / "pareto.csv").open()))
    assert len(rows) == 3
    tf = [float(r["flight_time_min"]) for r in rows]
    assert tf == sorted(tf, reverse=True)          # more payload, less flight time
    for f in ("pareto.png", "landscape.png"):
        assert (out / f).stat().st_size > 0


def test_optimise_kinematics_one_mass(tmp_path):
    """--kinematics (issue 22 item 3) at one mass, one driver, a 3^4 grid: every problem converges, agrees
    with its grid, and the table and figure carry the LOW FIDELITY label of the quasi-steady model."""
    mod = load_script("optimise_design")
    out = tmp_path / "kin"
    assert mod.main(["--kinematics", "--masses", "10g", "--driver", "SLSQP", "--reduced", "--out", str(out),
                     "--no-progress"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert [r["problem"] for r in s["rows"]] == ["rigid_power", "flexible_power", "flight_time"]
    assert s["label"].startswith("LOW FIDELITY") and s["settings"]["surrogate"] == "quasi-steady-kinematics"
    rows = list(csv.DictReader((out / "table.csv").open()))
    assert len(rows) == 3 and all(r["fidelity"].startswith("LOW FIDELITY") for r in rows)
    assert (out / "kinematics_gains.png").stat().st_size > 0
