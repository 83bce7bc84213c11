"""The benchmark scripts run at their quick size and write their results with the machine info.
No timing is asserted (benchmarks are not timed tests); the solvers must agree."""

import json

import numpy as np
import pytest

from script_loader import load_script

from marsflap.physics.power import POWER_MODEL_DEFAULT
from marsflap.surrogate.registry import describe


def load(name):
    return load_script(name, "bench")


def assert_context(result):
    """Every result says which surrogate and default power model produced it, when, and at which commit."""
    c = result["context"]
    assert c["surrogate"] == "default" and c["surrogate_label"] == describe("default")
    assert c["power_model_default"] == POWER_MODEL_DEFAULT
    assert len(c["date_utc"]) == 16 and c["git_commit"]


def test_bench_sizing_quick(tmp_path):
    assert load("bench_sizing").main(["--quick", "--repeat", "1", "--out", str(tmp_path)]) == 0
    r = json.loads((tmp_path / "sizing.json").read_text())
    assert r["n_designs"] == 200 and "cpu_count" in r["machine"]
    assert_context(r)
    assert r["agreement"]["max_rel_diff_Re_openmdao_vs_newton"] < 1e-8
    assert r["agreement"]["max_rel_diff_Re_loop_vs_newton"] < 1e-8
    assert sum(r["numpy_newton"]["iterations_histogram"].values()) == 200
    shares = r["openmdao"]["profile"]["shares"]         # where a profiled solve spends its time
    assert set(shares) == {"ensemble", "linear_algebra", "rest"} and abs(sum(shares.values()) - 1.0) < 1e-12
    assert shares["ensemble"] > 0.0 and shares["linear_algebra"] > 0.0 and shares["rest"] > 0.0


def test_bench_newton_iterations_quick(tmp_path):
    assert load("bench_newton_iterations").main(["--quick", "--out", str(tmp_path), "--no-progress"]) == 0
    r = json.loads((tmp_path / "newton_iterations.json").read_text())
    assert r["designs"] == 27 and sum(r["iterations_histogram"].values()) == 27
    assert_context(r)
    assert r["iterations_max"] == max(int(k) for k in r["iterations_histogram"])


def test_bench_doe_quick(tmp_path):
    assert load("bench_doe").main(["--quick", "--out", str(tmp_path)]) == 0
    r = json.loads((tmp_path / "doe.json").read_text())
    assert r["cases"] == 6
    assert_context(r)
    assert all(t["max_relative_difference"] < 1e-5 for t in r["total_derivatives"])


def test_bench_vehicle_quick(tmp_path):
    assert load("bench_vehicle").main(["--quick", "--out", str(tmp_path)]) == 0
    r = json.loads((tmp_path / "vehicle.json").read_text())
    assert_context(r)
    assert r["power_model"] == r["power_model_default"] == POWER_MODEL_DEFAULT
    assert r["power_eq16_18"]["max_rel_diff_numpy_vs_casadi"] < 1e-12
    assert {(row["n"], row["mode"]) for row in r["power_scaling"]} == {
        (n, mode) for n in (200, 400) for mode in ("values", "partials", "preallocated")}
    assert all(row["partials"] == (row["mode"] != "values") for row in r["power_scaling"])
    assert "power_cost_per_design_max_over_min_preallocated" in r["ratios"]
    assert all(row["peak_rss_GB"] > 0 for row in r["power_scaling"])
    for row in r["power_scaling"]:         # per size: the median over the 2 rounds of each round's median call
        assert len(row["rounds_us_per_design"]) == 2 and len(row["calls_us_per_design"]) == 2
        assert row["us_per_design"] == pytest.approx(float(np.median(row["rounds_us_per_design"])))
        assert row["best_us_per_design"] == min(min(calls) for calls in row["calls_us_per_design"])
        assert row["best_us_per_design"] <= row["us_per_design"]
    assert r["mission"]["designs"] == 4 and "load_average_1min_start" in r["load"]
