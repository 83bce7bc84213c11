"""Local edge refinement (RunSettings.refinement): identities of earlier cases unchanged, the
predicted cell and wing-face counts, and on the tiny mesh that the refined cells are where intended,
the mesh passes checkMesh and a serial run completes."""

import json
import math
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from marsflap.cfd.case import write_case
from marsflap.cfd.mesh_layout import EDGE_HALF_WIDTH, N_REFINE, cell_count, mesh_layout
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.cfd.testing import require_openfoam

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_case_writer import paper_like  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
RECORDED = ROOT / "runs" / "results" / "resolution_study" / "m10g_AR4_k0.6"


def recorded_design():
    from marsflap.campaign.designs import sized_design
    return sized_design(0.01, 4.0, 0.6, fixed_cl=1.0)[0]


def test_default_identity_and_cell_count_match_the_recorded_study():
    """Every recorded case of the 10 g / AR 4 / k 0.6 study keeps its name with the new field at
    its default, and the cell-count formula gives the cells that case's checkMesh counted."""
    d = recorded_design()
    records = sorted(RECORDED.glob("cases/mesh_*_Co1_P2.json"))
    assert len(records) == 4
    from marsflap.campaign.records import flat_results, read_record, same_settings
    for path in records:
        record = read_record(path)              # schema 2 or the legacy form the study wrote
        rec = {**flat_results(record), "case": record["case_dir"]}
        level = path.name.split("_")[1]
        st = RunSettings(level=level, n_periods=2, max_courant=1.0)
        assert "refinement" not in st.identity()
        assert d.case_name(st.identity()) == rec["case"], path.name
        assert d.case_name(RunSettings(level=level, n_periods=2, max_courant=1.0,
                                       refinement="uniform").identity()) == rec["case"]
        assert mesh_layout(d, LEVELS[level]).cells == rec["cells"], path.name
        # records written before the field existed (no 'refinement') still match their settings
        old = {k: v for k, v in st.to_dict().items() if k != "refinement"}
        assert same_settings(old, st)
        edges = RunSettings(level=level, n_periods=2, max_courant=1.0, refinement="edges")
        assert edges.identity()["refinement"] == "edges"
        assert d.case_name(edges.identity()) != rec["case"]


def test_uniform_case_metadata_unchanged(tmp_path):
    meta = write_case(paper_like(), tmp_path / "u", RunSettings(level="tiny", n_periods=2))
    assert set(meta["layout"]) == {"h", "h0", "domain", "background_cells", "boxes",
                                   "meshed_area", "design_area", "n_strips"}
    assert not (tmp_path / "u" / "system" / f"topoSetDict.refine{N_REFINE + 1}").exists()


def test_edge_boxes_cover_the_outline_nest_and_stay_in_the_finest_box():
    d = paper_like()
    lay = mesh_layout(d, LEVELS["coarse"], "edges2")
    assert len(lay.edge_boxes) == 2 and lay.h_min == pytest.approx(lay.h / 4)
    fine_lo, fine_hi = (np.array(v) for v in lay.boxes[-1])
    t = np.linspace(0, 0.5 * math.pi, 200)
    outline = np.concatenate([np.stack([-d.c_root * np.cos(t), d.R * np.sin(t), 0 * t], 1),
                              np.stack([0 * t, d.R * t / t[-1], 0 * t], 1)])
    for i, boxes in enumerate(lay.edge_boxes):
        lo, hi = (np.array([b[j] for b in boxes]) for j in (0, 1))
        assert np.all(lo >= fine_lo) and np.all(hi <= fine_hi)
        half = EDGE_HALF_WIDTH[i] * d.c
        # every point of the LE and the TE/tip outline lies half the half-width inside a box
        inside = np.all((outline[:, None] >= lo[None] + 0.5 * half)
                        & (outline[:, None] <= hi[None] - 0.5 * half), axis=2)
        assert inside.any(axis=1).all()
        # no box reaches farther than half-width plus one snapping step from the outline
        step = lay.h / 2 ** i
        centres = 0.5 * (lo + hi)
        assert np.all((hi - lo)[1:] <= 2 * half + 2 * step + 1e-12 * d.c)   # the TE/tip boxes
        le_lo, le_hi = lo[0], hi[0]                                          # the LE box
        assert np.all(le_hi - le_lo - np.array([2 * half, d.R + 2 * half, 2 * half])
                      <= 2 * step + 1e-12 * d.c)
        dist = np.min(np.max(np.abs(centres[:, None] - outline[None]), axis=2), axis=1)
        assert dist.max() <= 0.5 * step + 1e-12 * d.c
    # the second level's boxes lie inside the first level's
    for (lo2, hi2) in lay.edge_boxes[1]:
        assert any(np.all(np.array(lo2) >= lo1) and np.all(np.array(hi2) <= hi1)
                   for lo1, hi1 in lay.edge_boxes[0])
    assert lay.cells == cell_count(lay) > mesh_layout(d, LEVELS["coarse"], "edges").cells


def test_bad_refinement_is_refused():
    with pytest.raises(ValueError, match=r"refinement = 'box' is unknown; allowed: uniform, edges, edges2"):
        RunSettings(refinement="box").check()
    with pytest.raises(ValueError, match=r"refinement = 'x' is unknown"):
        mesh_layout(paper_like(), LEVELS["tiny"], "x")


def _field(path):
    text = Path(path).read_text()
    m = re.search(r"internalField\s+nonuniform\s+List<(scalar|vector)>\s*(\d+)\s*\(", text)
    n, body = int(m.group(2)), text[m.end():]
    if m.group(1) == "scalar":
        return np.array(body.split(None, n)[:n], dtype=float)
    vals = re.findall(r"\(([^()]+)\)", body)[:n]
    return np.array([v.split() for v in vals], dtype=float)


@pytest.fixture(scope="module")
def tiny_edges_mesh(tmp_path_factory):
    require_openfoam()
    from marsflap.cfd.openfoam_env import foam_environment
    from marsflap.cfd.runner import mesh_case
    case = tmp_path_factory.mktemp("edges") / "tiny_edges2"
    meta = write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2,
                                                      refinement="edges2"))
    env = foam_environment()
    info = mesh_case(case, env, time.monotonic() + 300)
    for func in ("writeCellVolumes", "writeCellCentres"):
        subprocess.run(["postProcess", "-func", func, "-time", "0"], cwd=case, env=env, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    return case, meta, info


def test_tiny_edges_mesh_checks_and_counts(tiny_edges_mesh):
    case, meta, info = tiny_edges_mesh
    assert "Mesh OK." in (case / "log.checkMesh").read_text()
    lay = meta["layout"]
    assert info["cells"] == lay["predicted_cells"]
    assert info["wing_faces_per_side"] == lay["wing_faces_per_side"] > round(
        lay["meshed_area"] / lay["h"] ** 2)
    # refineMesh read exactly the cells the layout predicts for each edge level
    for i, n in enumerate(lay["edge_refined"], start=N_REFINE + 1):
        log = (case / f"log.refineMesh.refine{i}").read_text()
        assert re.search(rf"Read {n} cells from cellSet", log), i


def test_tiny_edges_refined_cells_are_at_the_edges(tiny_edges_mesh):
    case, meta, _ = tiny_edges_mesh
    lay = meta["layout"]
    h = lay["h"]
    size = _field(case / "0" / "V") ** (1 / 3)
    centre = _field(case / "0" / "C")
    n1, n2 = lay["edge_refined"]
    half, quarter = np.isclose(size, h / 2, rtol=1e-6), np.isclose(size, h / 4, rtol=1e-6)
    assert half.sum() == 8 * n1 - n2 and quarter.sum() == 8 * n2
    assert size.min() == pytest.approx(h / 4, rel=1e-6)

    def in_boxes(p, boxes):
        return np.any([np.all((p >= np.array(lo)) & (p <= np.array(hi)), axis=1) for lo, hi in boxes],
                      axis=0)
    # every refined cell lies in its level's boxes; no cell of size h in the first level's boxes
    assert in_boxes(centre[half | quarter], lay["edge_boxes"][0]).all()
    assert in_boxes(centre[quarter], lay["edge_boxes"][1]).all()
    assert not in_boxes(centre[np.isclose(size, h, rtol=1e-6)], lay["edge_boxes"][0]).any()
    # the cells next to the leading edge at mid-span are the finest, those next to mid-chord at
    # mid-span (0.3 c from every edge) keep the finest box's size h
    d = paper_like()
    near = lambda p: np.argmin(np.linalg.norm(centre - np.array(p), axis=1))  # noqa: E731
    assert size[near([-h / 8, d.R / 2, h / 8])] == pytest.approx(h / 4, rel=1e-6)
    mid = near([-0.5 * d.c_root * math.sqrt(1 - 0.25), d.R / 2, h / 2])
    assert size[mid] == pytest.approx(h, rel=1e-6)


def test_tiny_edges_serial_run_completes(tmp_path):
    require_openfoam()
    from marsflap.cfd.runner import run_case
    d = paper_like()
    case = tmp_path / "tiny_edges"
    meta = write_case(d, case, RunSettings(level="tiny", n_periods=2, refinement="edges"))
    res = run_case(case, n_procs=1, wall_time_limit=300)
    assert res["cells"] == meta["layout"]["predicted_cells"]
    assert 0.5 < res["CL_mean"] < 2.0 and math.isfinite(res["CP_aero"])
    # the time step is Courant-limited by the smallest cells, h / 2 at the edges: about twice the
    # steps of the uniform tiny mesh (108 per period, measured)
    assert res["steps_per_period"] > 1.5 * 108
