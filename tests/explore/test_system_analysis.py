"""System analysis: Sobol sampling, failures recorded with their reason, the Pareto filter, the flight
time / payload of a design against a closed MissionSizing solve, and the Dask path against serial."""

import numpy as np
import pytest

from marsflap.explore import system_analysis as sa
from marsflap.explore.mission import solve_mission


def test_sobol_sample_spans_the_ranges_and_fixes_equal_bounds():
    ranges = {**sa.SAMPLE_RANGES, "eta": (1.0, 1.0, "linear")}
    d = sa.sample_designs(256, ranges, seed=2)
    assert set(d) == set(sa.SAMPLE_RANGES) and all(len(v) == 256 for v in d.values())
    assert np.all(d["eta"] == 1.0)
    for k in ("aspect_ratio", "reduced_frequency", "mach_max", "battery_fraction"):
        lo, hi, _ = ranges[k]
        assert lo <= d[k].min() and d[k].max() <= hi
        # a scrambled Sobol sample fills each quarter of the range (exactly a quarter each for 2^8 points)
        counts = np.histogram(d[k], bins=np.linspace(lo, hi, 5))[0]
        assert np.all(counts == 64)
    logm = np.log(d["mass"])
    assert np.all(np.histogram(logm, bins=np.linspace(np.log(1e-3), np.log(0.1), 5))[0] == 64)
    assert not np.allclose(sa.sample_designs(8, seed=3)["mass"], sa.sample_designs(8, seed=4)["mass"])
    with pytest.raises(ValueError, match="range of mass"):
        sa.sample_designs(4, {**sa.SAMPLE_RANGES, "mass": (0.0, 1.0, "log")})


def test_pareto_front_of_a_hand_made_set():
    t = np.array([1.0, 2.0, 3.0, 2.0, 0.5, 3.0, np.nan, 1.0])
    p = np.array([5.0, 4.0, 1.0, 3.0, 6.0, 0.5, 9.0, 5.0])
    front = sa.pareto_front(t, p)
    # (3, 1) beats (3, 0.5); (2, 4) beats (2, 3); (1, 5) is kept once; NaN never enters
    assert sorted(front.tolist()) in ([0, 1, 2, 4], [1, 2, 4, 7])
    assert list(t[front]) == sorted(t[front])
    assert sa.pareto_front([], []).size == 0


@pytest.fixture(scope="module")
def designs():
    # two good designs, one far too light for the surrogate domain, one with no battery, one all battery
    return {"mass": np.array([0.02, 1e-6, 0.05, 0.01]), "aspect_ratio": np.array([2.0, 4.0, 4.0, 3.0]),
            "reduced_frequency": np.array([0.2, 0.2, 0.3, 0.25]), "mach_max": np.array([0.1, 0.1, 0.05, 0.08]),
            "eta": np.array([1.0, 1.0, 0.5, 0.0]), "battery_fraction": np.array([0.4, 0.5, 0.0, 1.0])}


def test_failures_are_recorded_with_their_reason(designs):
    r = sa.run_system_analysis(designs, "ideal", chunk_size=3)
    st = list(r["status"])
    assert st[0] == "ok" and st[2] == "ok"
    assert st[1] == "failed: outside the surrogate training domain"
    assert st[3].startswith("infeasible: payload < 0 (largest item: battery)")
    assert sum(r["counts"].values()) == 4 and r["chunks"] == 2
    assert r["results"]["flight_time_s"][2] == 0.0                      # no battery, no flight
    # a Newton that cannot converge: every design failed, each with the solver's message (chunks split)
    bad = sa.run_system_analysis(designs, "ideal", chunk_size=4, options={"maxiter": 1})
    assert all(s.startswith("failed: sizing not converged:") and "failed to converge" in s for s in bad["status"])
    assert np.all(np.isnan(bad["results"]["payload_kg"]))


def test_flight_time_and_payload_are_a_closed_mission(designs):
    # what-if actuator, flexible wing: the design's payload flown for its flight time closes at its mass
    r = sa.run_system_analysis({k: v[:1] for k, v in designs.items()}, "what-if")
    if r["status"][0] != "ok":
        pytest.fail(f"the test design should be feasible: {r['status'][0]}")
    t, p = r["results"]["flight_time_s"][0], r["results"]["payload_kg"][0]
    prob = solve_mission(p, t, 2.0, 0.2, 1.0, **sa.INPUT_SETS["what-if"], options={"scan_points": 100})
    assert prob.get_val("mass", units="kg")[0] == pytest.approx(designs["mass"][0], rel=1e-6)


def test_dask_path_equals_serial(designs):
    pytest.importorskip("distributed")
    serial = sa.run_system_analysis(designs, "ideal", chunk_size=2)
    dask = sa.run_system_analysis(designs, "ideal", chunk_size=2, executor="dask", n_workers=1)
    assert dask["executor"] == "dask"
    assert list(dask["status"]) == list(serial["status"])
    for k in sa.RESULT_COLUMNS:
        np.testing.assert_allclose(dask["results"][k], serial["results"][k], rtol=1e-12, equal_nan=True)


def test_extremes_use_only_feasible_designs(designs):
    r = sa.run_system_analysis(designs, "ideal", chunk_size=4)
    e = sa.extremes(r, min_flight_time=60.0)
    ok = np.flatnonzero(r["status"] == "ok")
    assert e["i_flight_time"] in ok and e["max_flight_time_s"] == r["results"]["flight_time_s"][ok].max()
    assert e["max_payload_kg"] <= r["results"]["payload_kg"][ok].max()
    none = sa.extremes(r, mask=np.zeros(len(r["status"]), bool))      # nothing closes: NaN, not a 0 that reads as data
    assert np.isnan(none["max_flight_time_s"]) and np.isnan(none["max_payload_kg"]) and none["i_flight_time"] == -1
