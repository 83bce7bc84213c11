"""Runner: the whole chain on the tiny mesh, read-back of a finished case, failure detection."""

import json
import time

import pytest

from marsflap.cfd.case import write_case
from marsflap.cfd.settings import RunSettings
from marsflap.cfd.integrity import RESULTS_FILE
from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError, find_openfoam, foam_environment
from marsflap.cfd.runner import run_case
from marsflap.cfd.status import STATUS_FILE, CaseFailedError
from marsflap.cfd.tool_runs import courant_watch
from marsflap.cfd.testing import require_openfoam

from test_case_writer import paper_like


@pytest.fixture(scope="module")
def tiny_case(tmp_path_factory):
    require_openfoam()
    case = tmp_path_factory.mktemp("ns") / "tiny"
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2))
    t0 = time.monotonic()
    res = run_case(case, n_procs=1, wall_time_limit=120)
    return case, res, time.monotonic() - t0


def test_tiny_chain(tiny_case):
    case, res, wall = tiny_case
    assert wall < 60
    assert 2000 < res["cells"] < 10000
    assert res["n_steps"] > 100
    # tiny mesh: a hovering quarter-elliptic wing at 45 deg gives <CL> of order one
    assert 0.5 < res["CL_mean"] < 2.0
    assert res["lift_to_weight"] == pytest.approx(
        2 * res["L_mean"] / (0.01 * 3.7265), rel=1e-9)
    assert res["CP_aero"] > 0 and res["CP_aero_flap"] > 0
    assert json.loads((case / STATUS_FILE).read_text())["state"] == "done"
    for log in ("log.blockMesh", "log.refineMesh.refine3", "log.createBaffles", "log.pimpleFoam"):
        assert (case / log).is_file()


def test_finished_case_is_read_back(tiny_case):
    case, res, _ = tiny_case
    before = (case / RESULTS_FILE).stat().st_mtime_ns
    t0 = time.monotonic()
    again = run_case(case)
    assert time.monotonic() - t0 < 1.0
    assert again["CL_mean"] == res["CL_mean"]
    assert (case / RESULTS_FILE).stat().st_mtime_ns == before


def test_solver_crash_names_log_and_case(tmp_path):
    require_openfoam()
    case = tmp_path / "broken"
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2))
    p = case / "0.orig" / "p"
    p.write_text(p.read_text().replace("fixedValue", "noSuchBoundaryCondition"))
    with pytest.raises(CaseFailedError) as info:
        run_case(case, wall_time_limit=120)
    msg = str(info.value)
    assert str(case) in msg and "log.pimpleFoam" in msg
    assert not (case / RESULTS_FILE).exists()
    assert json.loads((case / STATUS_FILE).read_text())["state"] == "failed"


def test_wall_time_limit(tmp_path):
    require_openfoam()
    case = tmp_path / "slow"
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2))
    with pytest.raises(CaseFailedError, match="wall-time limit") as info:
        run_case(case, wall_time_limit=2.5)
    assert info.value.cause == "timeout" and str(case) in str(info.value)
    assert not (case / RESULTS_FILE).exists()


def test_runaway_courant_stops_the_solver(tmp_path, monkeypatch):
    require_openfoam()
    import marsflap.cfd.tool_runs as tool_runs

    # a real run, stopped by the log watcher: the runaway limit is lowered below what the
    # tiny case reaches, so the watcher must kill pimpleFoam and report the cause
    monkeypatch.setattr(tool_runs, "COURANT_RUNAWAY", 0.3)
    case = tmp_path / "runaway"
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2))
    t0 = time.monotonic()
    with pytest.raises(CaseFailedError, match="runaway Courant number") as info:
        run_case(case, wall_time_limit=120)
    assert info.value.cause == "courant"
    assert "log.pimpleFoam" in str(info.value) and str(case) in str(info.value)
    assert time.monotonic() - t0 < 30
    assert not (case / RESULTS_FILE).exists()


def test_courant_watch():
    w = courant_watch(1.0)
    assert w("Courant Number mean: 0.1 max: 0.9\n") is None
    assert w("Courant Number mean: 0.1 max: 0.9\nCourant Number mean: 3 max: 11\n")[0] == "courant"
    assert w("Courant Number mean: nan max: nan\n")[0] == "nan"


def test_missing_openfoam_is_reported(monkeypatch, tmp_path):
    env = {"PATH": str(tmp_path), "HOME": str(tmp_path)}
    with pytest.raises(OpenFOAMNotFoundError, match="apt-get install -y openfoam"):
        find_openfoam(1, foam_environment(env))


def test_other_installation_via_env(tmp_path):
    env = foam_environment({"PATH": "/usr/bin", "MARSFLAP_OPENFOAM_BIN": "/opt/of/bin",
                            "WM_PROJECT_DIR": "/opt/of"})
    assert env["PATH"].startswith("/opt/of/bin")
    assert env["WM_PROJECT_DIR"] == "/opt/of"          # a sourced installation is kept


def test_require_openfoam_fails_in_ci_and_skips_elsewhere(monkeypatch):
    import marsflap.cfd.testing as testing

    monkeypatch.setattr(testing, "openfoam_available", lambda: (False, "blockMesh not found"))
    monkeypatch.setenv("CI", "true")
    with pytest.raises(pytest.fail.Exception, match="required in CI"):
        testing.require_openfoam()
    monkeypatch.delenv("CI")
    with pytest.raises(pytest.skip.Exception, match="needs OpenFOAM: blockMesh not found"):
        testing.require_openfoam()


def test_run_without_openfoam_names_the_case(tmp_path, monkeypatch):
    case = tmp_path / "c"
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2))
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("MARSFLAP_OPENFOAM_BIN", raising=False)
    with pytest.raises(OpenFOAMNotFoundError, match=f"cannot run case {case}.*blockMesh"):
        run_case(case)


def test_run_extends_until_periods_converge(tiny_case, tmp_path):
    base_case, base, _ = tiny_case
    case = tmp_path / "extended"
    # a tolerance no run meets: the run is extended to extend_to and says it did not converge
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=2, extend_to=3,
                                               cycle_tolerance=1e-9))
    res = run_case(case, wall_time_limit=120)
    assert res["n_periods"] == 3 and len(res["CL_per_period"]) == 3
    assert res["periods_converged"] is False
    assert (case / "log.pimpleFoam.period3").is_file()
    assert len(list((case / "postProcessing" / "forces").iterdir())) == 2   # restart: 2 starts
    # the first two periods are the plain 2-period run
    assert res["CL_per_period"][:2] == pytest.approx(base["CL_per_period"], rel=1e-9)
    assert res["steps_per_period"] == pytest.approx(res["n_steps"] / 3)
