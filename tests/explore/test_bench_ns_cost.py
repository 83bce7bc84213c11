"""bench/ns_cost.py tabulates the per-case cost from resolution-study records."""

import importlib.util
import json
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench" / "ns_cost.py"


def test_cost_rows_from_records(tmp_path):
    spec = importlib.util.spec_from_file_location("ns_cost", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cases = tmp_path / "AR4_k0.6_Re100" / "cases"
    cases.mkdir(parents=True)
    rec = {"aspect_ratio": 4.0, "reduced_frequency_actual": 1.2, "Re": 100.0, "cells": 20000, "n_steps": 400,
           "steps_per_period": 200.0, "n_periods": 2, "n_procs": 2, "mesh_s": 3.0, "solve_s": 40.0, "wall_s": 45.0}
    from marsflap.campaign.designs import sized_design
    from marsflap.campaign.records import make_record
    design = sized_design(0.01, 4.0, 0.6, fixed_cl=1.0)[0]
    for level, res in (("medium", rec), ("fine", {**rec, "solve_s": 0})):        # no timing: skipped
        r = make_record(f"mesh_{level}_Co1_P2", design, {"level": level}, "", results={"CL_mean": 1.0, **res},
                        solver_ver="test")
        (cases / f"mesh_{level}_Co1_P2.json").write_text(json.dumps(r))
    rows = mod.cost_rows(tmp_path)
    assert len(rows) == 1 and rows[0]["level"] == "medium" and rows[0]["study"] == "mesh"
    assert rows[0]["cell_steps_per_s"] == pytest.approx(20000 * 400 / 40.0)


def test_solver_variants_against_the_defaults(tmp_path):
    spec = importlib.util.spec_from_file_location("ns_cost", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    rows = [{"study_dir": "c", "study": "solver", "variant": "default", "cell_steps_per_s": 2e5, "CL": 1.0},
            {"study_dir": "c", "study": "solver", "variant": "ptol1e-05", "cell_steps_per_s": 3e5, "CL": 1.001},
            {"study_dir": "c", "study": "mesh", "variant": "default", "cell_steps_per_s": 1e5, "CL": 0.9}]
    (d, v, c, ratio, dcl), = mod.solver_variants(rows)
    assert (d, v, c) == ("c", "ptol1e-05", 3e5)
    assert ratio == pytest.approx(1.5) and dcl == pytest.approx(0.1)
    assert mod.solver_variants(rows[1:]) == []           # no defaults rerun: nothing to compare
    assert mod.database_rows(tmp_path) == {}
