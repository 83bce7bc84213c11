"""The box GCI table and figure from recorded studies (synthetic summaries: exact power laws)."""

import json

import pytest

from marsflap.campaign.designs import sized_design

from script_loader import load_script


def _study(root, name, cl):
    from marsflap.campaign import resolution_study as mod
    mesh = [{"level": lv, "cells_per_chord": n, "CL_mean": cl(n), "CP_aero_flap": 1.0 + 1.0 / n,
             "CP_aero_pitch": 2.0 + (-1) ** i / n} for i, (lv, n) in
            enumerate((("coarse", 6.0), ("medium", 8.0), ("baseline", 10.0), ("fine", 13.0)))]
    d = root / name
    (d / "cases").mkdir(parents=True)
    summary = {"design": {"aspect_ratio": 4.0, "k": 0.6, "Re": 857.0}, "grid_convergence": mod.grid_convergence(mesh)}
    (d / "summary.json").write_text(json.dumps(summary))
    from marsflap.campaign.records import make_record
    design = sized_design(0.01, 4.0, 0.6, fixed_cl=mod.STUDY_CL)[0]
    for r in mesh:
        res = {"CL_mean": r["CL_mean"], "cells": int(1000 * r["cells_per_chord"] ** 3), "n_steps": 100,
               "wall_s": r["cells_per_chord"]}
        rec = make_record(f"mesh_{r['level']}_Co1_P2", design, {"level": r["level"]}, "", results=res, solver_ver="test")
        (d / "cases" / f"mesh_{r['level']}_Co1_P2.json").write_text(json.dumps(rec))


def test_box_table_and_figure(tmp_path):
    mod = load_script("box_convergence")
    _study(tmp_path, "A", lambda n: 2.0 - 3.0 / n ** 2)        # second order: small GCI
    _study(tmp_path, "B", lambda n: 2.0 - 3.0 / n ** 0.5)      # slow: GCI far above 2 %
    assert mod.main([], root=tmp_path) == 0
    rows = mod.box_rows(tmp_path)
    assert len(rows) == 2 * 2 * 3                               # studies x triples x quantities
    a = [r for r in rows if r["study"] == "A" and r["quantity"] == "CL_mean"]
    assert a[-1]["levels"] == "fine/baseline/medium" and a[-1]["p_observed"] == pytest.approx(2.0, rel=1e-6)
    assert a[-1]["GCI_fine"] < 0.02 and a[-1]["cell_steps"] == 1000 * 13 ** 3 * 100
    b = [r for r in rows if r["study"] == "B" and r["quantity"] == "CL_mean"]
    assert b[-1]["GCI_fine"] > 0.02
    pitch = [r for r in rows if r["quantity"] == "CP_aero_pitch"]
    assert {r["converges"] for r in pitch} == {"oscillatory"}
    md = (tmp_path / "box_gci.md").read_text()
    assert "1 of 6 (study, quantity) pairs meet" in md       # only A's <CL> (C_P,flap is first order)
    assert (tmp_path / "box_gci.png").stat().st_size > 10_000


def test_no_studies_says_so(tmp_path, capsys):
    assert load_script("box_convergence").main([], root=tmp_path) == 1
    assert "no study" in capsys.readouterr().out


def test_attach_writes_the_grid_convergence_into_the_record_at_the_same_point(tmp_path):
    """--attach-to: the uniform study's triples go into the NS record at the same (AR, k, Re) (issue 13
    item 3), an '_edges' study and a record at another point are left alone; a rerun rewrites nothing."""
    from marsflap.campaign.records import make_record, read_record, write_record
    mod = load_script("box_convergence")
    studies = tmp_path / "studies"
    _study(studies, "A", lambda n: 2.0 - 3.0 / n ** 2)
    _study(studies, "A_edges", lambda n: 2.0 - 1.0 / n ** 2)
    db = tmp_path / "db" / "cases"
    db.mkdir(parents=True)
    design = sized_design(0.01, 4.0, 0.6, fixed_cl=1.0)[0]
    for cid, re in (("at_point", 857.3), ("elsewhere", 1224.7)):     # 857.3: within 0.1 % of the study's 857
        rec = make_record(cid, design, {"level": "medium"}, "", results={"CL_mean": 1.9}, solver_ver="test",
                          point={"aspect_ratio": 4.0, "reduced_frequency": 0.6, "Re": re})
        write_record(db / f"{cid}.json", rec)
    assert mod.main(["--attach-to", str(tmp_path / "db")], root=studies) == 0
    res = read_record(db / "at_point.json")["resolution"]
    assert res["source"].endswith("studies/A") and "Celik" in res["note"]
    cl = [t for t in res["triples"] if t["quantity"] == "CL_mean"]
    assert [t["levels"] for t in cl] == [["baseline", "medium", "coarse"], ["fine", "baseline", "medium"]]
    assert cl[-1]["values"][0] == pytest.approx(2.0 - 3.0 / 13 ** 2) and cl[-1]["GCI_fine"] < 0.02
    assert "resolution" not in read_record(db / "elsewhere.json")
    assert mod.attach(mod.box_rows(studies), tmp_path / "db", studies) == []
    with pytest.raises(ValueError, match="resolution must be an object"):
        write_record(db / "bad.json", {**read_record(db / "at_point.json"), "resolution": {"triples": []}})
