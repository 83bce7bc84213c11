"""The local-Mach constraint of the design optimisation (explore/optimise.py, explore/grid_check.py, runs/optimise_design.py)."""

import json

import numpy as np
import pytest
from script_loader import load_script

from marsflap.explore.grid_check import brute_force
from marsflap.explore.optimise import build_design_problem, run_design


def test_local_mach_constraint_is_registered_and_respected():
    design = build_design_problem(0.01, "specific_power", max_local_mach=0.2,
                                  x0={"aspect_ratio": 4.0, "reduced_frequency": 0.6})
    prob = design.problem
    prob.run_model()
    cons = prob.model.get_constraints()
    assert cons["local_mach_max"]["upper"] == pytest.approx(0.2)
    assert prob.get_val("local_mach_max")[0] > 0.24                          # the start violates it
    res = run_design(design)
    assert res["success"] and res["local_mach_max"] <= 0.2 + 1e-9
    # the minimum-power design sits at the lowest k, where the tip (eq. 8) is the wing's fastest point
    assert res["local_mach_max"] == pytest.approx(0.1, rel=1e-4)


def test_brute_force_feasibility_includes_the_local_mach_limit():
    best, grid, _ = brute_force(0.01, "specific_power", n_ar=3, n_k=5, max_local_mach=0.15)
    assert np.array_equal(grid["feasible"] & (grid["local_mach_max"] > 0.15), np.zeros(len(grid["Re"]), bool))
    assert np.any(grid["local_mach_max"] > 0.15)          # some points were excluded by it
    free, grid_free, _ = brute_force(0.01, "specific_power", n_ar=3, n_k=5)
    assert grid_free["feasible"].sum() > grid["feasible"].sum()


def test_bad_max_local_mach():
    with pytest.raises(ValueError, match=r"max_local_mach = 1.5 must be a finite number in \(0, 1\), or None"):
        build_design_problem(0.01, max_local_mach=1.5)


def test_optimise_design_script_takes_max_local_mach(tmp_path, capsys):
    mod = load_script("optimise_design")
    with pytest.raises(SystemExit):
        mod.parse_args(["--max-local-mach", "0"])
    assert "--max-local-mach = 0 must be a finite number in (0, 1)" in capsys.readouterr().err
    a = mod.parse_args(["--max-local-mach", "0.2", "--inertia", "rigid-body"])
    assert a.max_local_mach == 0.2 and a.inertia == "rigid-body"
