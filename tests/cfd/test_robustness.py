"""Robustness of the NS case handling (issue 11, items 6, 8, 9, 10, 12): foreign directories are
never deleted, one writer per case, signals stop the solver, results are checked on read, no NaN
in any JSON file, the wall-time limit, the CLI defaults and the progress lines."""

import io
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from marsflap.cfd.case import CASE_FILE, read_case_meta, write_case
from marsflap.cfd.json_files import write_json_atomic
from marsflap.cfd.locks import LOCK_FILE, CaseBusyError, case_lock
from marsflap.cfd.settings import RunSettings
from marsflap.cfd.cli import main as ns_main
from marsflap.cfd.reader import summarise
from marsflap.cfd.integrity import RESULTS_FILE, check_results, finished_results, write_results
from marsflap.cfd.processes import process_group_members
from marsflap.cfd.progress import Progress
from marsflap.cfd.runner import case_state, run_case
from marsflap.cfd.status import STATUS_FILE, read_status
from marsflap.cfd.testing import require_openfoam

from test_case_writer import paper_like
from test_reader import _write_history

ROOT = Path(__file__).resolve().parents[2]
TINY = RunSettings(level="tiny", n_periods=2)
DESIGN_ARGS = ["--c", "0.06", "--R", "0.24", "--f", "26", "--Phi", "35.8", "--rho", "0.0174",
               "--mu", "1.485e-5", "--U-ref", "12.25", "--level", "tiny", "--n-periods", "2"]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env["OPENMDAO_REPORTS"] = "0"
    return env


def _no_nan_json(path):
    def reject(token):
        raise AssertionError(f"{path} holds {token}")
    return json.loads(Path(path).read_text(), parse_constant=reject)


def _wait_for(pred, timeout=60.0, proc=None):
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        v = pred()
        if v:
            return v
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"process ended early (rc {proc.returncode}): "
                                 f"{proc.stderr.read() if proc.stderr else ''}")
        time.sleep(0.05)
    raise AssertionError("timed out waiting")


def _solving(case):
    st = read_status(case) or {}
    return st if st.get("state") == "solving" and st.get("tool") == "pimpleFoam" else None


# ------------------------------------------------------------------------------------------
# item 6: never delete what marsflap did not create
# ------------------------------------------------------------------------------------------
def test_write_refuses_a_foreign_non_empty_directory(tmp_path):
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("years of work")
    (foreign / "system").mkdir()                       # even one that looks like an OpenFOAM case
    with pytest.raises(FileExistsError, match=f"{foreign} is not empty and is not a marsflap case"):
        write_case(paper_like(), foreign, TINY)
    assert (foreign / "thesis.tex").read_text() == "years of work"
    assert sorted(p.name for p in foreign.iterdir()) == ["system", "thesis.tex"]


def test_ns_write_dot_in_a_foreign_directory_exits_with_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("keep me")
    assert ns_main(["write", "."] + DESIGN_ARGS) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is not empty and is not a marsflap case" in err
    assert (tmp_path / "notes.txt").read_text() == "keep me"
    assert not (tmp_path / CASE_FILE).exists()


def test_empty_directory_and_dot_are_accepted(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert ns_main(["write", "."] + DESIGN_ARGS) == 0
    assert (tmp_path / CASE_FILE).is_file() and (tmp_path / LOCK_FILE).is_file()


def test_rewriting_a_marsflap_case_removes_only_what_marsflap_wrote(tmp_path):
    case = tmp_path / "case"
    first = write_case(paper_like(), case, TINY)
    (case / "my_notes.md").write_text("observations")
    (case / "log.pimpleFoam").write_text("old log")
    (case / "0.25").mkdir()                            # a time directory of the old run
    second = write_case(paper_like(), case, RunSettings(level="tiny", n_periods=3), overwrite=True)
    assert second["identity"] != first["identity"]
    assert read_case_meta(case)["identity"] == second["identity"]
    assert (case / "my_notes.md").read_text() == "observations"
    assert not (case / "log.pimpleFoam").exists() and not (case / "0.25").exists()


def test_an_interrupted_write_is_written_again(tmp_path):
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    (case / CASE_FILE).unlink()                        # metadata is written last: incomplete
    write_case(paper_like(), case, TINY)
    assert (case / CASE_FILE).is_file()


# ------------------------------------------------------------------------------------------
# item 9: one writer per case directory
# ------------------------------------------------------------------------------------------
def test_second_writer_is_refused_naming_directory_and_pid(tmp_path):
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time\nfrom marsflap.cfd.case import case_lock\n"
         "with case_lock(sys.argv[1]):\n    print('locked', flush=True)\n    time.sleep(60)\n",
         str(case)], stdout=subprocess.PIPE, text=True, env=_env())
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(CaseBusyError) as info:
            run_case(case, wall_time_limit=60)
        msg = str(info.value)
        assert f"case {case} is in use by another marsflap process (PID {holder.pid}" in msg
        assert info.value.pid == holder.pid and "\n" not in msg
        with pytest.raises(CaseBusyError, match=f"PID {holder.pid}"):
            write_case(paper_like(), case, RunSettings(level="tiny", n_periods=3), overwrite=True)
        assert read_status(case) is None               # the loser touched nothing
    finally:
        holder.kill()
        holder.wait()
    # the lock dies with its holder (even by SIGKILL)
    write_case(paper_like(), case, RunSettings(level="tiny", n_periods=3), overwrite=True)


# A holder that has taken the flock but not yet written its PID (issue 23): it pauses between the
# two steps, with a dead PID from an earlier SIGKILLed holder (or nothing) still in the file.
_SLOW_HOLDER = """import fcntl, os, sys, time
path, stale = sys.argv[1], sys.argv[2]
fh = open(path, "a+")
fh.seek(0); fh.truncate(); fh.write(stale); fh.flush()
fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
print("locked", flush=True)
time.sleep(0.2)
fh.seek(0); fh.truncate(); fh.write(f"{os.getpid()}\\n"); fh.flush()
time.sleep(60)
"""


@pytest.mark.parametrize("stale", ["", "dead"])
def test_refusal_names_a_holder_that_has_not_yet_written_its_pid(tmp_path, monkeypatch, stale):
    case = tmp_path / "case"
    case.mkdir()
    if stale == "dead":
        gone = subprocess.Popen([sys.executable, "-c", "pass"])
        gone.wait()
        stale = f"{gone.pid}\n"
    # a generous bound, so that the test checks the wait and not the machine's load
    monkeypatch.setattr("marsflap.cfd.locks.HOLDER_PID_WAIT", 10.0, raising=False)
    holder = subprocess.Popen([sys.executable, "-c", _SLOW_HOLDER, str(case / LOCK_FILE), stale],
                              stdout=subprocess.PIPE, text=True, env=_env())
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(CaseBusyError) as info:
            with case_lock(case):
                pass
        assert info.value.pid == holder.pid
        assert f"(PID {holder.pid}, lock " in str(info.value)
    finally:
        holder.kill()
        holder.wait()
    with case_lock(case):                              # and it dies with its holder
        assert (case / LOCK_FILE).read_text().strip() == str(os.getpid())


# A holder on its way out: it empties the file (as case_lock does before unlocking), pauses, unlocks.
_LEAVING_HOLDER = """import fcntl, os, sys, time
fh = open(sys.argv[1], "a+")
fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
fh.seek(0); fh.truncate(); fh.write(f"{os.getpid()}\\n"); fh.flush()
sys.stdin.readline()
fh.seek(0); fh.truncate(); fh.flush()
print("emptied", flush=True)
time.sleep(0.2)
fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
time.sleep(60)
"""


def test_a_holder_that_is_letting_go_hands_over_the_lock(tmp_path, monkeypatch):
    """Between emptying the file and unlocking, the holder is not reported: the lock is taken."""
    case = tmp_path / "case"
    case.mkdir()
    monkeypatch.setattr("marsflap.cfd.locks.HOLDER_PID_WAIT", 10.0, raising=False)
    holder = subprocess.Popen([sys.executable, "-c", _LEAVING_HOLDER, str(case / LOCK_FILE)],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=_env())
    try:
        holder.stdin.write("go\n")
        holder.stdin.flush()
        assert holder.stdout.readline().strip() == "emptied"
        with case_lock(case):
            assert (case / LOCK_FILE).read_text().strip() == str(os.getpid())
    finally:
        holder.kill()
        holder.wait()


def test_refusal_of_a_holder_that_never_writes_a_pid_is_prompt(tmp_path):
    """A foreign flock holder (no PID ever written) is refused within HOLDER_PID_WAIT, as unknown."""
    from marsflap.cfd.locks import HOLDER_PID_WAIT
    case = tmp_path / "case"
    case.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import fcntl, sys, time\nfh = open(sys.argv[1], 'a+')\n"
         "fcntl.flock(fh.fileno(), fcntl.LOCK_EX)\nprint('locked', flush=True)\ntime.sleep(60)\n",
         str(case / LOCK_FILE)], stdout=subprocess.PIPE, text=True, env=_env())
    try:
        assert holder.stdout.readline().strip() == "locked"
        t0 = time.monotonic()
        with pytest.raises(CaseBusyError, match=r"\(PID unknown, lock ") as info:
            with case_lock(case):
                pass
        waited = time.monotonic() - t0
        assert info.value.pid is None
        assert waited >= HOLDER_PID_WAIT and waited < HOLDER_PID_WAIT + 30   # bounded, not blocking
    finally:
        holder.kill()
        holder.wait()


@pytest.fixture(scope="module")
def raced(tmp_path_factory):
    """Two ``ns run`` of one case started together: one runs, the other is refused."""
    require_openfoam()
    case = tmp_path_factory.mktemp("race") / "tiny"
    write_case(paper_like(), case, TINY)
    cmd = [sys.executable, "-m", "marsflap.cfd", "run", str(case), "--wall-time-limit", "120"]
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=_env()) for _ in range(2)]
    outs = [p.communicate(timeout=180) for p in procs]
    return case, [(p.returncode, o, e) for p, (o, e) in zip(procs, outs)]


def test_two_runs_into_one_case_one_is_refused(raced):
    case, outcomes = raced
    codes = sorted(rc for rc, _, _ in outcomes)
    assert codes == [0, 1]
    _, _, err = next(o for o in outcomes if o[0] == 1)
    assert err.count("\n") == 1
    assert re.match(rf"python -m marsflap.cfd: error: case {re.escape(str(case))} is in use by another marsflap process "
                    rf"\(PID \d+, lock ", err)
    st = _no_nan_json(case / STATUS_FILE)
    assert st["state"] == "done" and not st.get("message")     # the winner's status, not the loser's
    assert finished_results(case)["results_check"] == "verified"


def test_ns_run_prints_progress_lines_when_not_a_tty(raced):
    _, outcomes = raced
    _, out, err = next(o for o in outcomes if o[0] == 0)
    assert "meshing: blockMesh" in err
    assert re.search(r"solving: period 1/2 simulated \(t = \S+ s\), \d+ s elapsed, ETA \d+ s", err)
    assert "period 2/2 simulated" in err
    assert json.loads(out)["results_check"] == "verified"     # stdout stays the JSON result


def test_progress_one_line_per_period():
    buf = io.StringIO()
    p = Progress("/x/case", period=0.04, n_periods=3, stream=buf)
    p.tool("blockMesh", "log.blockMesh")
    p.tool("pimpleFoam", "log.pimpleFoam")
    for t in np.arange(0.001, 0.121, 0.001):
        p.log_text(f"Courant Number mean: 0.1 max: 0.5\nTime = {t:.4f}\n")
    lines = buf.getvalue().splitlines()
    assert lines[0] == "[case] meshing: blockMesh (log.blockMesh)"
    per = [ln for ln in lines if "simulated" in ln]
    assert [re.search(r"period (\d)/3", ln).group(1) for ln in per] == ["1", "2", "3"]
    assert all("ETA" in ln for ln in per)


# ------------------------------------------------------------------------------------------
# item 8: signals stop the solver; a stale PID is detected on the next run
# ------------------------------------------------------------------------------------------
ENTRY_POINTS = {
    "marsflap ns run": lambda case: [sys.executable, "-m", "marsflap.cli", "ns", "run", str(case),
                                     "--wall-time-limit", "120"],
    "run_case": lambda case: [sys.executable, "-c",
                              "import sys\nfrom marsflap.cfd.runner import run_case\n"
                              "run_case(sys.argv[1], wall_time_limit=120)\n", str(case)],
    "NavierStokesVerification": lambda case: [
        sys.executable, "-c",
        "import sys, json, openmdao.api as om\n"
        "from marsflap.components.navier_stokes_verification import NavierStokesVerification\n"
        "d = json.loads(sys.argv[2])\n"
        "p = om.Problem(reports=False)\n"
        "p.model.add_subsystem('ns', NavierStokesVerification(level='tiny', n_periods=2, "
        "cases_dir=sys.argv[1], wall_time_limit=120.0), promotes=['*'])\n"
        "p.setup()\n"
        "for k, v in d.items(): p.set_val(k, v)\n"
        "p.run_model()\n", str(case.parent), json.dumps(_component_design())],
}


def _component_design():
    d = paper_like()
    return {"c": d.c, "R": d.R, "f": d.f, "Phi": d.kinematics.Phi, "rho": d.rho, "mu": d.mu,
            "U_ref": d.U_ref, "mass": d.mass, "g": d.g, "CL": 1.0}


@pytest.mark.parametrize("entry, sig", [("marsflap ns run", signal.SIGTERM),
                                        ("marsflap ns run", signal.SIGINT),
                                        ("run_case", signal.SIGTERM),
                                        ("NavierStokesVerification", signal.SIGTERM)])
def test_signal_stops_pimplefoam_and_marks_interrupted(tmp_path, entry, sig):
    require_openfoam()
    if entry == "NavierStokesVerification":
        cases = tmp_path / "cases"
        d = paper_like()
        case = cases / d.case_name(TINY.identity())
        cmd = ENTRY_POINTS[entry](cases / "x")
    else:
        case = tmp_path / "case"
        write_case(paper_like(), case, TINY)
        cmd = ENTRY_POINTS[entry](case)
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=_env(), cwd=tmp_path)
    try:
        st = _wait_for(lambda: case.is_dir() and _solving(case), proc=proc)
        tool = st["tool_pid"]
        assert process_group_members(tool)                   # pimpleFoam runs, in its own group
        proc.send_signal(sig)
        rc = proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    err = proc.stderr.read()
    assert rc != 0
    assert process_group_members(tool) == []                 # nothing of pimpleFoam survives
    st = _no_nan_json(case / STATUS_FILE)
    assert st["state"] == "interrupted", (st, err)
    assert f"interrupted by {sig.name}: stopped pimpleFoam (PID {tool})" in st["message"]
    assert not (case / RESULTS_FILE).exists()
    if entry == "marsflap ns run":
        assert rc == 128 + sig.value
        assert err.strip().splitlines()[-1] == (
            f"marsflap ns: error: run of case {case} interrupted by {sig.name}: stopped pimpleFoam (PID {tool}) "
            f"and its process group; status 'interrupted'")
    assert case_state(case)[0] == "interrupted"


def test_stale_pid_is_detected_and_its_orphan_stopped(tmp_path):
    require_openfoam()
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    proc = subprocess.Popen(ENTRY_POINTS["run_case"](case), stderr=subprocess.PIPE, text=True,
                            env=_env())
    st = _wait_for(lambda: _solving(case), proc=proc)
    proc.kill()                                              # SIGKILL: no clean-up possible
    proc.wait()
    tool = st["tool_pid"]
    try:
        assert process_group_members(tool)                   # the orphaned solver runs on
        state, msg = case_state(case)
        assert state == "interrupted" and f"its run (PID {proc.pid}) is gone (stale PID)" in msg
        buf = io.StringIO()
        res = run_case(case, wall_time_limit=120,
                       progress=Progress(case, paper_like().period, 2, stream=buf))
    finally:
        if process_group_members(tool):
            os.killpg(tool, signal.SIGKILL)
    assert process_group_members(tool) == []
    assert (f"previous run: the run by PID {proc.pid} ended without finishing (status 'solving' "
            f"with a dead PID: stale); stopped its orphaned pimpleFoam (PID {tool})") in buf.getvalue()
    assert res["results_check"] == "verified" and read_status(case)["state"] == "done"


def test_stale_status_of_a_dead_pid_without_tool(tmp_path, monkeypatch):
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    write_json_atomic(case / STATUS_FILE, {"state": "solving", "pid": dead.pid})
    assert case_state(case)[0] == "interrupted"
    monkeypatch.setenv("PATH", str(tmp_path))                # stops run_case after the check
    monkeypatch.delenv("MARSFLAP_OPENFOAM_BIN", raising=False)
    with pytest.raises(Exception, match="cannot run case"):
        run_case(case)
    st = read_status(case)
    assert st["state"] == "interrupted" and st["cause"] == "stale PID"


def test_status_of_a_live_pid_without_lock_is_busy(tmp_path):
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        write_json_atomic(case / STATUS_FILE, {"state": "solving", "pid": other.pid})
        with pytest.raises(CaseBusyError, match=f"is being run by PID {other.pid}"):
            run_case(case)
    finally:
        other.kill()
        other.wait()


# ------------------------------------------------------------------------------------------
# item 10: results are checked on read; no NaN in JSON
# ------------------------------------------------------------------------------------------
@pytest.fixture
def finished(tmp_path):
    """A case with a (synthetic) force history and results written as the runner writes them."""
    import test_reader
    d = paper_like()
    case = tmp_path / "case"
    write_case(d, case, RunSettings(level="tiny", n_periods=3))
    T = d.period
    t = np.linspace(0, 3 * T, 1201)[1:]
    q = 0.5 * d.rho * d.U_ref ** 2 * d.S
    F = np.zeros((len(t), 3))
    F[:, 0] = (1.2 + 0.8 * np.cos(4 * np.pi * t / T)) * q
    M = np.zeros((len(t), 3))
    M[:, 0] = -1e-3 * np.sin(2 * np.pi * t / T)
    test_reader._write_history(case, t, F, M)
    meta = read_case_meta(case)
    res = summarise(case, meta)
    res.update(identity=meta["identity"], cells=1000, wall_s=1.0)
    write_results(case, res)
    return case


def _edit_results(case, **changes):
    p = case / RESULTS_FILE
    data = json.loads(p.read_text())
    data.update(changes)
    p.write_text(json.dumps(data))


def test_results_verified_on_read(finished):
    res = finished_results(finished)
    assert res["results_check"] == "verified" and res["CL_mean"] == pytest.approx(1.2, rel=1e-4)
    integ = _no_nan_json(finished / RESULTS_FILE)["integrity"]
    assert sorted(integ["force_files"]) == ["postProcessing/forces/0/force.dat",
                                            "postProcessing/forces/0/moment.dat"]


def test_edited_results_file_is_stale(finished):
    _edit_results(finished, CL_mean=5.0)
    assert finished_results(finished) is None
    state, res, msg = check_results(finished)
    assert state == "stale" and res is None
    assert msg == (f"results of case {finished} are stale: {finished / RESULTS_FILE} was edited "
                   f"after it was written (sha256 mismatch)")
    assert case_state(finished) == ("stale", msg)


def test_edited_force_file_is_stale(finished):
    f = finished / "postProcessing" / "forces" / "0" / "force.dat"
    lines = f.read_text().splitlines()
    lines[10] = lines[10].replace("e", "1e", 1)
    f.write_text("\n".join(lines) + "\n")
    state, _, msg = check_results(finished)
    assert state == "stale" and msg.endswith("postProcessing/forces/0/force.dat changed after the "
                                             "results were written (sha256 mismatch)")


def test_deleted_force_history_is_stale(finished):
    shutil.rmtree(finished / "postProcessing")
    state, _, msg = check_results(finished)
    assert state == "stale" and "postProcessing/forces/0/force.dat is missing" in msg
    assert finished_results(finished) is None


def test_stale_results_are_not_returned_by_run_case(finished, monkeypatch):
    _edit_results(finished, CL_mean=5.0)
    monkeypatch.setenv("PATH", str(finished))                # OpenFOAM absent
    monkeypatch.delenv("MARSFLAP_OPENFOAM_BIN", raising=False)
    with pytest.raises(Exception, match="cannot run case"):
        run_case(finished)


def test_component_refuses_an_edited_results_file_without_openfoam(tmp_path, monkeypatch):
    import openmdao.api as om
    from marsflap.components.navier_stokes_verification import NavierStokesVerification
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("ns", NavierStokesVerification(
        level="tiny", n_periods=3, cases_dir=str(tmp_path / "cases")), promotes=["*"])
    prob.setup()
    for k, v in _component_design().items():
        prob.set_val(k, v)
    d = paper_like()
    case = tmp_path / "cases" / d.case_name(RunSettings(level="tiny", n_periods=3).identity())
    write_case(d, case, RunSettings(level="tiny", n_periods=3))
    T, q = d.period, 0.5 * d.rho * d.U_ref ** 2 * d.S
    t = np.linspace(0, 3 * T, 1201)[1:]
    F = np.zeros((len(t), 3))
    F[:, 0] = 1.2 * q
    _write_history(case, t, F, np.zeros((len(t), 3)))
    meta = read_case_meta(case)
    res = summarise(case, meta)
    res.update(identity=meta["identity"], cells=1000, wall_s=1.0)
    write_results(case, res)
    prob.run_model()
    assert prob.get_val("CL_NS")[0] == pytest.approx(1.2, rel=1e-6)     # verified: read back
    _edit_results(case, CL_mean=5.0)
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("MARSFLAP_OPENFOAM_BIN", raising=False)
    with pytest.raises(om.AnalysisError, match="its results are stale: .* was edited"):
        prob.run_model()


def test_legacy_results_are_recomputed_not_called_stale(finished):
    p = finished / RESULTS_FILE
    data = json.loads(p.read_text())
    data.pop("integrity")                                   # as written before hashes existed
    p.write_text(json.dumps(data))
    assert finished_results(finished)["results_check"] == "verified-legacy"
    _edit_results(finished, CL_mean=5.0)
    state, _, msg = check_results(finished)
    assert state == "stale" and "CL_mean = 5.0 in" in msg and "from the force history" in msg
    _edit_results(finished, CL_mean=data["CL_mean"])
    shutil.rmtree(finished / "postProcessing")
    res = finished_results(finished)
    assert res["results_check"] == "unverified-legacy" and res["CL_mean"] == data["CL_mean"]


def test_stripping_the_integrity_block_does_not_make_a_legacy_file(finished):
    from marsflap.cfd.status import _set_status
    _set_status(finished, "done", results_sha256=_no_nan_json(finished / RESULTS_FILE)[
        "integrity"]["results"])                             # as run_case records it
    p = finished / RESULTS_FILE
    data = json.loads(p.read_text())
    data.pop("integrity")
    data["CL_mean"] = 5.0
    p.write_text(json.dumps(data))
    shutil.rmtree(finished / "postProcessing")
    state, _, msg = check_results(finished)
    assert state == "stale" and "has no integrity block but its run stored hashed results" in msg


def test_committed_ns_records_still_read():
    from marsflap.campaign.database import load_records
    recs = load_records(ROOT / "runs" / "results" / "ns_database")
    assert recs and all(r["status"] in ("done", "failed") for r in recs.values())


def test_no_nan_in_results_of_a_one_period_run_without_mass(tmp_path):
    from marsflap.cfd.design import design_from_sizing
    d0 = paper_like()
    d = design_from_sizing(d0.c, d0.R, d0.f, d0.kinematics.Phi, d0.rho, d0.mu, d0.U_ref)
    case = tmp_path / "case"
    write_case(d, case, RunSettings(level="tiny", n_periods=1))
    meta = _no_nan_json(case / CASE_FILE)
    assert meta["design"]["mass"] is None and meta["design"]["g"] is None
    t = np.linspace(0, d.period, 401)[1:]
    F = np.ones((len(t), 3))
    _write_history(case, t, F, np.zeros((len(t), 3)))
    res = summarise(case, read_case_meta(case))
    assert res["lift_to_weight"] is None and res["cycle_change_CL"] is None
    res.update(identity=meta["identity"])
    write_results(case, res)
    assert _no_nan_json(case / RESULTS_FILE)["lift_to_weight"] is None
    assert finished_results(case)["results_check"] == "verified"


def test_legacy_files_with_nan_still_read(tmp_path):
    """Cases written (and run) before strict JSON: a case without a mass held NaN in its
    metadata and results; they are read, and the case is still the same case."""
    from marsflap.cfd.design import design_from_sizing
    d0 = paper_like()
    d = design_from_sizing(d0.c, d0.R, d0.f, d0.kinematics.Phi, d0.rho, d0.mu, d0.U_ref)
    case = tmp_path / "case"
    meta = write_case(d, case, RunSettings(level="tiny", n_periods=2))
    old = json.loads((case / CASE_FILE).read_text())
    old["design"]["mass"] = old["design"]["g"] = math.nan          # as main wrote it
    (case / CASE_FILE).write_text(json.dumps(old))
    assert "NaN" in (case / CASE_FILE).read_text()
    assert read_case_meta(case)["identity"] == meta["identity"]
    assert write_case(d, case, RunSettings(level="tiny", n_periods=2))["identity"] == meta["identity"]
    t = np.linspace(0, 2 * d.period, 801)[1:]
    _write_history(case, t, np.ones((len(t), 3)), np.zeros((len(t), 3)))
    res = summarise(case, read_case_meta(case))
    res.update(identity=meta["identity"], lift_to_weight=math.nan)   # legacy: NaN, no hashes
    (case / RESULTS_FILE).write_text(json.dumps(res))
    assert finished_results(case)["results_check"] == "verified-legacy"


def test_json_writer_refuses_nan_naming_file_and_key(tmp_path):
    with pytest.raises(ValueError, match=r"CL_per_period\[1\] = nan is not finite: refusing to "
                                         r"write it to .*x\.json"):
        write_json_atomic(tmp_path / "x.json", {"CL_per_period": [1.0, math.nan]})
    assert not (tmp_path / "x.json").exists()


# ------------------------------------------------------------------------------------------
# item 12: wall-time limit, defaults
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("value", [math.nan, math.inf, 0.0, -5.0])
def test_wall_time_limit_must_be_positive_and_finite(tmp_path, monkeypatch, value):
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("MARSFLAP_OPENFOAM_BIN", raising=False)
    with pytest.raises(ValueError, match=rf"wall_time_limit = {value!r} s is not allowed: it must "
                                         r"be positive and finite"):
        run_case(case, wall_time_limit=value)


def test_wall_time_limit_cli_and_component(tmp_path, capsys):
    case = tmp_path / "case"
    write_case(paper_like(), case, TINY)
    assert ns_main(["run", str(case), "--wall-time-limit", "nan"]) == 2
    err = capsys.readouterr().err
    assert err == ("python -m marsflap.cfd: error: wall_time_limit = nan s is not allowed: it must be positive and "
                   "finite (seconds)\n")
    from marsflap.components.navier_stokes_verification import NavierStokesVerification
    with pytest.raises(ValueError, match="wall_time_limit = nan s is not allowed"):
        NavierStokesVerification(wall_time_limit=math.nan)


def test_ns_write_defaults_agree_with_run_settings_and_docs(tmp_path):
    import argparse

    from marsflap.cfd.cli import add_ns_parser
    parser = argparse.ArgumentParser()
    add_ns_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["ns", "write", str(tmp_path / "c")] + DESIGN_ARGS[:14])
    default = RunSettings()
    assert (args.level, args.n_periods, args.max_courant) == (
        default.level, default.n_periods, default.max_courant)
    doc = (ROOT / "docs" / "openfoam.md").read_text()
    m = re.search(r"Defaults[^:]*: level `(\w+)`.*?runs (\d+) periods", doc, re.S)
    assert m, "docs/openfoam.md states no defaults"
    assert (m.group(1), int(m.group(2))) == (default.level, default.n_periods)
