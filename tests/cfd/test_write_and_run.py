"""The one write-then-run step of an NS case (cfd.write_and_run): a case is written, read back when it
is finished, refused with a clear message without OpenFOAM, else run by the given run; the batch
runner and the NavierStokesVerification component both go through it.  No OpenFOAM runs here: a
finished case is faked with a force history and its results (as tests/cfd/test_robustness.py does)."""

import ast
import json
from pathlib import Path

import numpy as np
import openmdao.api as om
import pytest

from marsflap.campaign import batch
from marsflap.campaign.batch import Case, run_batch
from marsflap.cfd import write_and_run as war
from marsflap.cfd.case import read_case_meta, write_case
from marsflap.cfd.integrity import RESULTS_FILE, finished_results, write_results
from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError
from marsflap.cfd.reader import summarise
from marsflap.cfd.settings import RunSettings

from test_case_writer import paper_like
from test_reader import _write_history

TINY = RunSettings(level="tiny", n_periods=2)
SRC = Path(__file__).resolve().parents[2] / "src" / "marsflap"


def _finish(case, design, settings=TINY, CL=1.2):
    """Make ``case`` a finished case: a force history of constant <CL> and its checked results."""
    T, q = design.period, 0.5 * design.rho * design.U_ref ** 2 * design.S
    t = np.linspace(0, settings.n_periods * T, 801)[1:]
    F = np.zeros((len(t), 3))
    F[:, 0] = CL * q
    _write_history(case, t, F, np.zeros((len(t), 3)))
    meta = read_case_meta(case)
    res = summarise(case, meta)
    res.update(identity=meta["identity"], cells=1000, wall_s=1.0)
    write_results(case, res)


def test_a_new_case_is_written_and_run_then_read_back(tmp_path, monkeypatch):
    monkeypatch.setattr(war, "openfoam_available", lambda: (True, ""))
    d, case, ran = paper_like(), tmp_path / "case", []

    def run(c):                   # stands for runner.run_case / the component's external run
        ran.append(c)
        _finish(c, d)
        return finished_results(c)
    res = war.write_and_run(d, case, TINY, run=run)
    assert ran == [case] and res["CL_mean"] == pytest.approx(1.2, rel=1e-6)
    assert war.write_and_run(d, case, TINY, run=run) == res and len(ran) == 1      # read back


def test_without_openfoam_a_stale_case_says_so(tmp_path, monkeypatch):
    monkeypatch.setattr(war, "openfoam_available", lambda: (False, "no OpenFOAM here"))
    d, case = paper_like(), tmp_path / "case"
    with pytest.raises(OpenFOAMNotFoundError, match=r"^cannot run case .*case: no OpenFOAM here$"):
        war.write_and_run(d, case, TINY, run=lambda c: pytest.fail("ran without OpenFOAM"))
    _finish(case, d)
    data = json.loads((case / RESULTS_FILE).read_text())
    (case / RESULTS_FILE).write_text(json.dumps({**data, "CL_mean": 5.0}))          # edited
    with pytest.raises(OpenFOAMNotFoundError, match=r"no OpenFOAM here \(and its results are stale: .*edited"):
        war.write_and_run(d, case, TINY)


def test_batch_and_component_read_back_the_same_finished_case(tmp_path, monkeypatch):
    """A finished case is read back through the one step by run_batch and by the component alike."""
    from marsflap.components.navier_stokes_verification import NavierStokesVerification
    monkeypatch.setattr(war, "openfoam_available", lambda: (False, "no OpenFOAM here"))
    d = paper_like()
    cases = tmp_path / "cases"
    case = Case("a", d).case_dir(cases, TINY)
    write_case(d, case, TINY)
    _finish(case, d)
    recs, s = run_batch([Case("a", d)], TINY, cases, tmp_path / "records", progress=False)
    assert s["ran"] == 1 and recs["a"]["status"] == "done"
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("ns", NavierStokesVerification(level="tiny", n_periods=2, cases_dir=str(cases)),
                             promotes=["*"])
    prob.setup()
    for k, v in {"c": d.c, "R": d.R, "f": d.f, "Phi": d.kinematics.Phi, "rho": d.rho, "mu": d.mu,
                 "U_ref": d.U_ref, "mass": d.mass, "g": d.g}.items():
        prob.set_val(k, v)
    prob.run_model()
    assert prob.get_val("CL_NS")[0] == pytest.approx(recs["a"]["means"]["periods-2-n"]["CL"], rel=1e-12)
    assert batch.ns_case_task is war.case_task


def test_write_case_is_called_only_by_the_one_step_and_ns_write():
    """One write-then-run loop: no other module of the library writes a case itself."""
    callers = set()
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "write_case":
                callers.add(path.relative_to(SRC).as_posix())
    assert callers == {"cfd/write_and_run.py", "cfd/cli.py"}
