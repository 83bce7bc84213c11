"""Surrogate C_L(t) against NS phase bins of the Table 3 records (``marsflap.campaign.lift_histories``;
the figure: runs/fig7a_lift_histories.py)."""

import json
from pathlib import Path

import numpy as np
import pytest

from marsflap.campaign import lift_histories as lh
from marsflap.physics import moment_harmonics as mh

from script_loader import load_script


def test_histories_against_a_matching_record_and_pending_ones(tmp_path):
    rows, label = lh.histories("quasi-steady", tmp_path, masses=(0.01, 0.1))
    assert all(r["ns"] is None for r in rows) and "low fidelity" in label
    # an NS record of the 10 g design whose bins are the quasi-steady history itself: distance ~ 0
    cf, cp, h = mh.quasi_steady_moment_harmonics(4.0, 0.2, rows[0]["Re"], 16)
    cl = mh.harmonics_from_samples(h["CL"], 16)
    bins = mh.bin_means_of(cl, 64)
    R, c = 0.3, 0.075                                  # AR 4; Phi from eq. 13 as printed, k 0.2
    rec = {"status": "done", "point": {"mass": 0.01, "R": R, "c": c, "Phi": 1.0 / (2 * 0.2 * 4.0)},
           "histories": {"phase_binned": {"phase": ((np.arange(64) + 0.5) / 64).tolist(), "CL": bins.tolist()}}}
    (tmp_path / "a.json").write_text(json.dumps(rec))
    rows, _ = lh.histories("quasi-steady", tmp_path, masses=(0.01, 0.1))
    assert rows[0]["ns"]["record"] == "a.json" and rows[1]["ns"] is None
    assert rows[0]["CL_mean_ns"] == np.mean(bins)
    assert rows[0]["rms_over_amplitude"] < 0.02          # the phase model's error against its own data
    out = tmp_path / "out"
    out.mkdir()
    load_script("fig7a_lift_histories").plot(rows, label, out / "f.png")
    lh.write_tables(rows, label, out)
    assert (out / "f.png").stat().st_size > 10000
    md = (out / "fig7a_lift_histories.md").read_text()
    assert "| 100 |" in md and "pending" in md
    # with the mesh correction the NS bins are scaled by r_CL of the design (the v2 training histories were)
    from marsflap.campaign.mesh_correction import load_correction
    corr = Path(__file__).resolve().parents[2] / "runs/results/mesh_correction/correction.json"
    scaled, _ = lh.histories("quasi-steady", tmp_path, masses=(0.01,), mesh_correction=corr)
    r = float(np.ravel(load_correction(corr)[0]["CL"].evaluate(4.0, 0.2, rows[0]["Re"]))[0])
    assert r != 1.0 and scaled[0]["CL_mean_ns"] == pytest.approx(r * np.mean(bins), rel=1e-12)
