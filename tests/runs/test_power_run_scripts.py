"""The Fig. 8-11 run scripts run on a reduced size and write their PNG and CSV files."""

import csv

import numpy as np
import pytest

from script_loader import load_script


_load = load_script


def _read(path):
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    assert rows
    return rows


def _png(path):
    assert path.stat().st_size > 5000 and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_fig8_quick(tmp_path):
    out = _load("fig8_moments_power").main(["--quick", "--out", str(tmp_path / "f8")])
    _png(out / "fig8_moments_power.png")
    hist = _read(out / "fig8_time_history.csv")
    assert len(hist) == 80                                   # 2 periods x 40 samples
    means = {r["component"]: r for r in _read(out / "fig8_means.csv")}
    # inertial means of the coarse history agree with the converged component value to ~1 %
    # and so do the aerodynamic ones: the same phase-model series as HoverVehicle's eq. 16-18 terms
    for name in ("inertial flap", "inertial pitch", "aero flap", "aero pitch"):
        hist_mean = float(means[name]["mean_positive_power_from_this_history_W"])
        assert hist_mean == pytest.approx(float(means[name]["HoverVehicle_per_wing_W"]), rel=0.05), name
    p = np.array([float(r["p_inertial_flap_W"]) for r in hist])
    assert p.min() < 0 < p.max()


def test_fig9_quick(tmp_path, capsys):
    out = _load("fig9_power_components").main(["--quick", "--out", str(tmp_path / "f9")])
    _png(out / "fig9_power_components.png")
    rows = _read(out / "fig9_power_components.csv")
    assert len(rows) == 8
    for r in rows:
        total = sum(float(r[f"{c}_W"]) for c in ("P_inertial_flap", "P_inertial_pitch", "P_aero_flap", "P_aero_pitch"))
        # eq. 16-18 (the default) on the summed axis power is at most the four positive parts summed
        assert float(r["P_total_W"]) <= total * (1 + 1e-5) and float(r["P_total_W"]) > 0.5 * total
        assert float(r["P_flexible_W"]) < float(r["P_total_W"])
    assert "wrote" in capsys.readouterr().out


def test_fig10_quick(tmp_path):
    mod = _load("fig10_specific_power")
    out = mod.main(["--quick", "--out", str(tmp_path / "f10")])
    _png(out / "fig10_specific_power.png")
    rows = _read(out / "fig10_specific_power.csv")
    assert len(rows) == 12
    ref = _read(out / "fig10_reference_animals.csv")
    assert len(ref) == len(mod.REFERENCE_ANIMALS) and all(r["source"] for r in ref)
    # Mars vehicles need more specific power than the Earth insects (section 3.4)
    assert min(float(r["P_specific_W_per_kg"]) for r in rows) > max(float(r["specific_power_W_per_kg"]) for r in ref)


def test_fig11_quick(tmp_path):
    out = _load("fig11_flexible_endurance").main(["--quick", "--out", str(tmp_path / "f11")])
    _png(out / "fig11_flexible_endurance.png")
    a = _read(out / "fig11_specific_power.csv")
    assert all(float(r["P_specific_flexible_W_per_kg"]) < float(r["P_specific_rigid_W_per_kg"]) for r in a)
    b = _read(out / "fig11_flight_time_payload.csv")
    assert len(b) == 6
    for r in b:
        mu, m = float(r["battery_fraction"]), float(r["mass_kg"])
        assert float(r["payload_kg"]) == pytest.approx((1 - mu) * m, abs=1e-15)
        if mu == 0:
            assert float(r["flight_time_flexible_min"]) == 0.0


def test_power_model_comparison_on_two_designs(tmp_path):
    from marsflap.explore.model_comparisons import power_comparison_markdown, power_model_comparison
    cols = power_model_comparison("quasi-steady", cases=[(0.01, 4.0, 0.2), (0.1, 2.0, 0.2)])
    # the independent figures (quasi-steady histories): 11 % and 23 %
    np.testing.assert_allclose(cols["overstatement_same_percent"], [11.0, 23.0], atol=0.6)
    assert np.all(cols["P_eq18_W"] < cols["P_upper_same_W"])
    assert np.all(cols["P_flexible_histories_W"] < cols["P_eq18_W"])
    power_comparison_markdown(cols, tmp_path / "c.md", "t")
    assert "overstates eq. 16-18 by 11." in (tmp_path / "c.md").read_text()
