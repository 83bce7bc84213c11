"""The Li & Nabawy (2022) validation (marsflap.campaign.validation_li_nabawy, and the script that runs
it): the case it builds, its reference numbers and their
sources, the read-back of their plotted histories, the GCI, bad arguments, --estimate-only, and the
whole chain on the tiny mesh (records written and read back)."""

import json
import math

import numpy as np
import pytest

from marsflap.campaign import validation_li_nabawy as lib
from marsflap.campaign.case_cost import estimated_cells
from marsflap.cfd.settings import LEVELS
from marsflap.cfd.testing import require_openfoam

from script_loader import load_script


@pytest.fixture(scope="module")
def mod():
    return load_script("validate_li_nabawy")


def test_case_has_their_parameters(mod):
    d = lib.design()
    kin, ref = d.kinematics, lib.REFERENCE
    assert d.Re == pytest.approx(100.0) and d.aspect_ratio == pytest.approx(3.0)
    assert d.R == pytest.approx(0.18) and d.f == 1.0
    assert math.degrees(kin.Phi) == pytest.approx(160.0) and math.degrees(kin.alpha_m) == pytest.approx(45.0)
    assert kin.rotation_fraction == 0.25 and kin.stroke_ramp_fraction == 0.25
    # their wplanform_data_re100.csv: U = 0.5622503 m/s, nu = 3.3735e-4 m^2/s at AR 3, r1h 0.5
    assert d.U_ref == pytest.approx(0.5622503432269854, rel=1e-9)
    assert d.nu == pytest.approx(0.0003373502059361912, rel=1e-3)
    assert d.planform.pitch_axis_fraction == 0.25
    d6 = lib.design("AR6_Re100")
    assert d6.aspect_ratio == pytest.approx(6.0) and d6.Re == pytest.approx(100.0)


def test_references_name_their_files(mod):
    pts = lib.REFERENCE["points"]
    main = pts[lib.MAIN_POINT]
    assert main["CL_mean"] == pytest.approx(1.460, abs=5e-4) and main["CL_mean_fine"] == pytest.approx(1.471, abs=5e-4)
    assert main["CD_mean"] == pytest.approx(2.05, abs=0.01)
    for p in pts.values():
        assert ".dat" in p["where"] and p["CL_mean"] > 0 and p["CD_mean"] > 0
    assert lib.REFERENCE["experimental_anchor"] is None
    assert lib.REFERENCE["experimental_anchor_status"].startswith("NOT usable")


def test_stored_reference_histories_match_their_means(mod):
    """The read-back 5th-cycle curves average to their recorded cycle means within 0.5 %."""
    hist = mod.reference_histories()
    assert hist is not None and "transient_AR.svg" in hist["source"]
    for p, c in hist["curves"].items():
        assert lib.cycle_mean(c["t"]["CL"], c["CL"]) == pytest.approx(lib.REFERENCE["points"][p]["CL_mean"], rel=5e-3)
        assert lib.cycle_mean(c["t"]["CD"], c["CD"]) == pytest.approx(lib.REFERENCE["points"][p]["CD_mean"], rel=5e-3)


def test_svg_histories_on_a_tiny_figure(mod):
    """Two axes, one clipped data line each: pixel paths map back to data coordinates."""
    def axes(i, x0, x1, line):
        return (f'<g id="axes_{i}">\n <g id="patch_{2 * i}">\n  <path d="M {x0} 100 \nL {x1} 100 \nL {x1} 0 \n'
                f'L {x0} 0 \nz\n" style="fill:#ffffff;"/>\n </g>\n <g id="line2d_{i}">\n'
                f'  <path clip-path="url(#p1)" d="{line}" style="fill:none;stroke:#ff7f0e;"/>\n </g>\n</g>\n')
    svg = axes(1, 0, 100, "M 0 100 L 50 50 L 100 0") + axes(2, 200, 300, "M 200 50 L 300 50")
    out = lib.svg_histories(svg, t_range=(4.0, 5.0), ylims=((0.0, 2.0), (-1.0, 1.0)), n_curves=1)
    assert out[0][0]["t"] == pytest.approx([4.0, 4.5, 5.0]) and out[0][0]["y"] == pytest.approx([0.0, 1.0, 2.0])
    assert out[1][0]["y"] == pytest.approx([0.0, 0.0]) and out[0][0]["color"] == "#ff7f0e"
    with pytest.raises(ValueError, match="expected 3 axes"):
        lib.svg_histories(svg, ylims=((0, 1),) * 3)


def test_gci_and_distances(mod):
    def row(lv, cl, cd):
        return {"level": lv, "cells_per_chord": LEVELS[lv].cells_per_chord, "CL_last_period": cl,
                "CD_last_period": cd}
    g = lib.gci([row("medium", 1.30, 2.3), row("baseline", 1.36, 2.2), row("fine", 1.39, 2.15)])
    assert g["levels"] == ["fine", "baseline", "medium"]
    assert g["CL_last_period"]["converges"] == "monotone" and g["CL_last_period"]["phi_ext"] > 1.39
    assert lib.gci([row("medium", 1.3, 2.3)]) is None
    assert lib.distance_pct(1.5, 1.471) == pytest.approx(100 * 0.029 / 1.471)


def test_bad_arguments(mod, capsys):
    with pytest.raises(SystemExit):
        mod.main(["--levels", "medium,huge"])
    assert "'huge' is not a mesh level" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--point", "AR9_Re5"])
    assert "'AR9_Re5' is not a point of their sweep" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--variant", "bigger"])
    assert "--variant: 'bigger' is unknown; allowed: domain2, dt1000" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        mod.main(["--n-periods", "1"])
    assert "--n-periods = 1 must be in [2, 50]" in capsys.readouterr().err


def test_estimate_only_prints_cells_cost_and_theirs(mod, capsys):
    assert mod.main(["--estimate-only", "--point", "AR6_Re100"]) == 0
    out = capsys.readouterr().out
    for word in ("AR3_Re100   medium", "AR3_Re100   fine", "AR6_Re100   baseline", "total ~",
                 "theirs: <CL> 1.4605"):
        assert word in out


def test_recorded_comparison(mod, tmp_path):
    ref = lib.REFERENCE["points"][lib.MAIN_POINT]
    res = {"cells": 10, "steps_per_period": 300.0, "n_periods": 5, "wall_s": 1.0, "n_procs": 2,
           "CL_per_period": [1.8, 1.5, 1.45, 1.44, 1.43], "CD_per_period": [2.5, 2.1, 2.0, 2.0, 2.0],
           "CL_mean": 1.455,
           "last_period_histories": {"phase": [0.25, 0.75], "CL": [1.4, 1.46], "CD": [2.0, 2.0]}}
    rows = {lib.MAIN_POINT: [lib.row_of(lib.MAIN_POINT, "medium", res, ref)]}
    s = mod.write_outputs(rows, tmp_path, hist=mod.reference_histories())
    v = s["points"][lib.MAIN_POINT]["verdict"]
    assert v["within_target"] and v["CL_diff_pct"] == pytest.approx(100 * (1.43 - ref["CL_mean"]) / ref["CL_mean"])
    md = (tmp_path / "li_nabawy.md").read_text()
    assert "thickness: ours zero thickness" in md and "NOT usable" in md
    assert (tmp_path / "li_nabawy.png").exists()


@pytest.mark.openfoam
def test_tiny_mesh_chain_runs_records_and_resumes(mod, tmp_path, capsys):
    require_openfoam()
    rec = tmp_path / "rec"
    args = ["--levels", "tiny", "--n-procs", "1", "--n-periods", "2", "--out", str(tmp_path / "o"),
            "--results", str(rec)]
    assert mod.main(args) == 0
    s = json.loads((rec / "li_nabawy.json").read_text())
    row = s["points"][lib.MAIN_POINT]["rows"][0]
    assert row["level"] == "tiny" and row["cells"] == estimated_cells(lib.design(), "tiny")
    # tiny mesh: coarse, but a lift and a drag of the right size (theirs 1.46 and 2.05)
    assert 0.5 < row["CL_last_period"] < 3.0 and 0.8 < row["CD_last_period"] < 4.0
    assert len(row["CL_per_period"]) == 2 and len(row["CD_per_period"]) == 2
    assert len(row["last_period_histories"]["CL"]) == 64
    assert (rec / "li_nabawy.md").exists() and (rec / "li_nabawy.png").exists()
    assert (rec / "cases" / "li_nabawy_AR3_Re100_tiny_Co1_P2.json").exists()
    capsys.readouterr()
    assert mod.main(args[:-3] + [str(tmp_path / "elsewhere"), "--results", str(rec)]) == 0
    assert "read back from its record" in capsys.readouterr().out
    again = json.loads((rec / "li_nabawy.json").read_text())
    assert again["points"][lib.MAIN_POINT]["rows"][0]["CL_last_period"] == pytest.approx(row["CL_last_period"])
