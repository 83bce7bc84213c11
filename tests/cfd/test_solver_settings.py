"""RunSettings' solver settings (issue 13 item 2: throughput): written into the case, part of the
identity only when not the defaults, checked."""

import re
import sys
from pathlib import Path

import pytest

from marsflap.cfd.case import write_case
from marsflap.cfd.settings import SOLVER_DEFAULTS, RunSettings
from marsflap.campaign.records import same_settings

sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_case_writer import paper_like  # noqa: E402


def test_defaults_keep_every_earlier_identity():
    st = RunSettings(level="medium", n_periods=4)
    assert not set(SOLVER_DEFAULTS) & set(st.identity())
    assert st.solver_suffix() == ""
    # a record written before the fields existed matches the default settings
    old = {k: v for k, v in st.to_dict().items() if k not in SOLVER_DEFAULTS}
    assert same_settings(old, st)
    tuned = RunSettings(level="medium", n_periods=4, p_tolerance=1e-5, n_correctors=1, decomposition="scotch")
    assert tuned.identity()["p_tolerance"] == 1e-5 and tuned.identity()["decomposition"] == "scotch"
    assert tuned.solver_suffix() == "_ptol1e-05_ncorr1_scotch"
    assert not same_settings(old, tuned)
    assert paper_like().case_name(tuned.identity()) != paper_like().case_name(st.identity())


def test_the_settings_reach_fvsolution_and_decomposepardict(tmp_path):
    st = RunSettings(level="tiny", n_periods=2, p_tolerance=1e-5, p_rel_tol=0.1, n_correctors=3,
                     decomposition="scotch")
    write_case(paper_like(), tmp_path / "c", st, n_procs=2)
    fv = (tmp_path / "c" / "system" / "fvSolution").read_text()
    assert re.search(r"tolerance\s+1e-05", fv) and re.search(r"relTol\s+0.1", fv)
    assert re.search(r"nCorrectors\s+3", fv)
    dec = (tmp_path / "c" / "system" / "decomposeParDict").read_text()
    assert re.search(r"method\s+scotch", dec) and "simpleCoeffs" not in dec
    write_case(paper_like(), tmp_path / "d", RunSettings(level="tiny", n_periods=2), n_procs=2)
    assert re.search(r"method\s+simple", (tmp_path / "d" / "system" / "decomposeParDict").read_text())
    assert re.search(r"tolerance\s+1e-06", (tmp_path / "d" / "system" / "fvSolution").read_text())


def test_reference_schemes_and_outer_correctors_reach_the_case(tmp_path):
    """The set-up differences of the Li & Nabawy validation (issue 19): their schemes and a PIMPLE
    outer loop with residual control; the defaults keep ours (linearUpwind, PISO mode)."""
    st = RunSettings(level="tiny", n_periods=2, schemes="li-nabawy", n_outer_correctors=3, n_correctors=4)
    assert st.solver_suffix() == "_ncorr4_nouter3_li-nabawy"
    write_case(paper_like(), tmp_path / "c", st, n_procs=1)
    sch = (tmp_path / "c" / "system" / "fvSchemes").read_text()
    assert re.search(r"div\(phi,U\)\s+Gauss limitedLinearV 1", sch)
    assert re.search(r"gradSchemes\s*\{\s*default\s+cellLimited Gauss linear 1", sch)
    fv = (tmp_path / "c" / "system" / "fvSolution").read_text()
    assert re.search(r"nOuterCorrectors\s+3", fv) and "residualControl" in fv
    write_case(paper_like(), tmp_path / "d", RunSettings(level="tiny", n_periods=2), n_procs=1)
    sch = (tmp_path / "d" / "system" / "fvSchemes").read_text()
    assert re.search(r"div\(phi,U\)\s+Gauss linearUpwind grad\(U\)", sch)
    fv = (tmp_path / "d" / "system" / "fvSolution").read_text()
    assert re.search(r"nOuterCorrectors\s+1", fv) and "residualControl" not in fv


@pytest.mark.parametrize("field, value, match", [
    ("p_tolerance", 0.1, r"p_tolerance = 0.1 is outside the allowed range \[1e-10, 1e-3\]"),
    ("p_rel_tol", 1.0, r"p_rel_tol = 1.0 is outside the allowed range \[0, 1\)"),
    ("n_correctors", 0, r"n_correctors = 0 is outside the allowed range \[1, 5\]"),
    ("decomposition", "metis", r"decomposition = 'metis' is unknown; allowed: simple, scotch"),
    ("n_outer_correctors", 0, r"n_outer_correctors = 0 is outside the allowed range \[1, 20\]"),
    ("schemes", "upwind", r"schemes = 'upwind' is unknown; allowed: marsflap, li-nabawy"),
])
def test_bad_solver_settings_are_named(field, value, match):
    with pytest.raises(ValueError, match=match):
        RunSettings(**{field: value}).check()
