"""The one NS batch runner (campaign.batch): executor selection (serial, Dask, MPI; mpi4py optional),
resumability and failure recording with the serial executor, and two tiny-mesh cases run
concurrently through a Dask LocalCluster while an unsupported design is recorded as failed."""

import builtins
import dataclasses

import pytest

from marsflap.api import size_design
from marsflap.campaign import batch, records
from marsflap.campaign.batch import Case, make_executor, max_concurrency, run_batch
from marsflap.campaign.designs import designs_from_cases
from marsflap.cfd.settings import RunSettings
from marsflap.cfd.testing import require_openfoam

CASES = [{"mass": 0.01, "aspect_ratio": 4.0, "reduced_frequency": 0.2},
         {"mass": 0.001, "aspect_ratio": 4.0, "reduced_frequency": 0.2}]
TINY = RunSettings(level="tiny", n_periods=2)


def test_designs_from_cases_are_the_sized_designs():
    d10, d1 = designs_from_cases(CASES)
    # the sizing's 10 g design (default surrogate): same Re, Phi = 1/(2 k AR) (paper's eq. 13), AR = R/c
    sized = size_design(0.01, 4.0, 0.2)
    assert d10.Re == pytest.approx(float(sized["Re"][0]), rel=1e-6)
    assert d10.R == pytest.approx(float(sized["R"][0]), rel=1e-9)
    assert d10.aspect_ratio == pytest.approx(4.0, rel=1e-9)
    assert d10.kinematics.Phi == pytest.approx(1 / 1.6, rel=1e-9)
    assert d10.mass == 0.01 and d1.R < d10.R


def test_max_concurrency():
    assert max_concurrency([(0.0, 2.0), (1.0, 3.0), (3.0, 4.0), (None, None)]) == 2
    assert max_concurrency([(0.0, 1.0), (1.0, 2.0)]) == 1


def _hide(monkeypatch, *names):
    real = builtins.__import__

    def fake(name, *a, **k):
        if name.split(".")[0] in names:
            raise ImportError(f"No module named {name!r}")
        return real(name, *a, **k)
    monkeypatch.setattr(builtins, "__import__", fake)


def test_executor_selection_and_missing_optional_dependencies(monkeypatch):
    assert make_executor("serial").name == "serial"
    ex = batch.SerialExecutor()
    assert make_executor(ex) is ex
    with pytest.raises(ValueError, match="executor = 'threads' is unknown; allowed: serial, dask, mpi"):
        make_executor("threads")
    with pytest.raises(ValueError, match="n_workers = 0 must be at least 1"):
        make_executor("dask", n_workers=0)
    _hide(monkeypatch, "mpi4py", "distributed")
    with pytest.raises(ImportError, match=r"'mpi' executor needs mpi4py: install the ns-mpi extra"):
        make_executor("mpi")
    with pytest.raises(ImportError, match=r"'dask' executor needs dask.distributed"):
        make_executor("dask")
    assert make_executor("serial").name == "serial"      # the serial path needs neither


def test_mpi_executor_uses_mpi4py_futures(monkeypatch):
    """Without mpi4py installed, a stand-in ``mpi4py.futures`` (a thread pool) checks that the MPI
    executor submits every case to MPIPoolExecutor and yields them as they finish."""
    import concurrent.futures
    import sys
    import types
    made = []

    class FakePool(concurrent.futures.ThreadPoolExecutor):
        def __init__(self, max_workers=None):
            made.append(max_workers)
            super().__init__(max_workers=max_workers or 2)
    mod = types.ModuleType("mpi4py.futures")
    mod.MPIPoolExecutor = FakePool
    monkeypatch.setitem(sys.modules, "mpi4py", types.ModuleType("mpi4py"))
    monkeypatch.setitem(sys.modules, "mpi4py.futures", mod)
    ex = make_executor("mpi", max_workers=3)
    got = dict(ex.map_unordered(lambda a, b: a * b, [(1, 2), (3, 4), (5, 6)]))
    ex.close()
    assert made == [3] and got == {0: 2, 1: 12, 2: 30}


def test_bad_batch_input(tmp_path):
    d = designs_from_cases(CASES[:1])[0]
    with pytest.raises(ValueError, match="no NS cases"):
        run_batch([], TINY, tmp_path / "c", tmp_path / "r")
    with pytest.raises(ValueError, match="not unique"):
        run_batch([Case("a", d), Case("a", d)], TINY, tmp_path / "c", tmp_path / "r")
    with pytest.raises(ValueError, match="n_procs = 0"):
        run_batch([Case("a", d)], TINY, tmp_path / "c", tmp_path / "r", n_procs=0)


def test_serial_batch_records_a_failure_goes_on_and_resumes(tmp_path, monkeypatch):
    """An unsupported design fails before OpenFOAM is needed: it is recorded (schema 2, with the
    error), the batch goes on; a second call reads the record back and runs nothing; retry_failed
    runs it again; a case not started before stop_at gets no record."""
    good = designs_from_cases(CASES[:1])[0]
    bad = dataclasses.replace(good, c=good.c * 100, label="unsupported")        # AR 0.04
    calls = []
    real = batch.ns_case_task

    def counting(*args):
        calls.append(args[2])
        return real(*args)
    monkeypatch.setattr(batch, "ns_case_task", counting)
    seen = []
    recs, s = run_batch([Case("bad", bad, {"x": 1.0})], TINY, tmp_path / "c", tmp_path / "r",
                        on_record=lambda cid, r: seen.append(cid), progress=False)
    assert s["ran"] == 1 and s["failed"] == 1 and seen == ["bad"] and len(calls) == 1
    on_disk = records.read_record(tmp_path / "r" / "bad.json")
    assert on_disk == recs["bad"] and on_disk["status"] == "failed"
    assert "aspect_ratio" in on_disk["error"] and on_disk["point"] == {"x": 1.0}
    assert on_disk["design"]["c"] == bad.c and on_disk["settings"]["level"] == "tiny"
    recs2, s2 = run_batch([Case("bad", bad)], TINY, tmp_path / "c", tmp_path / "r", progress=False)
    assert s2["ran"] == 0 and s2["skipped_failed"] == ["bad"] and len(calls) == 1
    _, s3 = run_batch([Case("bad", bad)], TINY, tmp_path / "c", tmp_path / "r", retry_failed=True,
                      progress=False)
    assert s3["ran"] == 1 and len(calls) == 2
    # other settings: the record does not count
    _, s4 = run_batch([Case("bad", bad)], RunSettings(level="coarse", n_periods=2), tmp_path / "c",
                      tmp_path / "r", limit=0, progress=False)
    assert s4["pending"] == 1 and s4["ran"] == 0
    # stop_at in the past: nothing starts, nothing is recorded
    _, s5 = run_batch([Case("late", bad)], TINY, tmp_path / "c", tmp_path / "r", stop_at=0.0,
                      progress=False)
    assert s5["ran"] == 0 and s5["not_run"] == 1 and not (tmp_path / "r" / "late.json").exists()


def test_two_ns_smoke_cases_run_concurrently_through_dask(tmp_path):
    require_openfoam()
    designs = designs_from_cases(CASES)
    bad = dataclasses.replace(designs[0], c=designs[0].c * 100, label="unsupported")   # AR 0.04
    cases = [Case("m10", designs[0]), Case("bad", bad), Case("m1", designs[1])]
    recs, s = run_batch(cases, TINY, tmp_path / "cases", tmp_path / "records", executor="dask",
                        wall_time_limit=300, n_workers=2, progress=False)
    ok = [recs["m10"], recs["m1"]]
    assert s["succeeded"] == 2 and s["failed"] == 1, [r["error"] for r in recs.values()]
    assert recs["bad"]["status"] == "failed" and "aspect_ratio" in recs["bad"]["error"]
    # concurrent: two worker processes, and each case started before the other finished
    assert ok[0]["cost"]["worker_pid"] != ok[1]["cost"]["worker_pid"]
    spans = [(r["cost"]["started"], r["cost"]["ended"]) for r in ok]
    assert max_concurrency(spans) == 2
    for r in ok:
        m = r["means"]["periods-2-n"]
        assert 0.5 < m["CL"] < 2.0 and 0.5 < m["lift_to_weight"] < 1.5      # tiny mesh: of order one
        assert records.read_record(tmp_path / "records" / f"{r['case_id']}.json") == r


MPI_SCRIPT = '''
import dataclasses, json, sys
from marsflap.campaign.batch import Case, run_batch
from marsflap.campaign.designs import designs_from_cases
from marsflap.cfd.case import RunSettings

if __name__ == "__main__":
    out = sys.argv[1]
    d = designs_from_cases([{"mass": 0.01, "aspect_ratio": 4.0, "reduced_frequency": 0.2}])[0]
    bad = [Case(f"bad{i}", dataclasses.replace(d, c=d.c * (100 + i), label="unsupported")) for i in range(3)]
    recs, s = run_batch(bad, RunSettings(level="tiny", n_periods=2), out + "/cases", out + "/records",
                        executor="mpi", max_workers=2, progress=False)
    print(json.dumps({"summary": s, "errors": {k: r["error"] for k, r in recs.items()}}))
'''


def test_mpi_executor_with_real_mpi_ranks(tmp_path):
    """The 'mpi' executor under mpiexec with real mpi4py (the ns-mpi extra): three cases, each an
    unsupported design that fails before OpenFOAM is needed, go to two worker ranks and come back
    as failed records with their errors; the batch summary counts them."""
    import json
    import os
    import shutil
    import subprocess
    import sys
    pytest.importorskip("mpi4py")
    mpiexec = shutil.which("mpiexec")
    if mpiexec is None:
        pytest.skip("mpiexec is not installed")
    script = tmp_path / "mpi_batch.py"
    script.write_text(MPI_SCRIPT)
    # without the MPI singleton variables of this process (another test may have initialised MPI here)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OMPI_", "PMIX_", "OPAL_"))}
    proc = subprocess.run([mpiexec, "--allow-run-as-root", "--oversubscribe", "-n", "3", sys.executable, "-m",
                           "mpi4py.futures", str(script), str(tmp_path)], capture_output=True, text=True,
                          timeout=180, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["summary"]["failed"] == 3 and out["summary"]["ran"] == 3
    assert all("aspect_ratio (R/c)" in e for e in out["errors"].values()), out["errors"]
    for i in range(3):
        rec = records.read_record(tmp_path / "records" / f"bad{i}.json")
        assert rec["status"] == "failed" and rec["error"]
