"""The one runner of a batch of Navier-Stokes cases, with a serial, MPI or Dask executor.

A batch is a list of :class:`Case` (case id, :class:`~marsflap.cfd.design.FlappingDesign`,
campaign coordinates).  :func:`run_batch` keeps one schema-2 record per case in ``records_dir``
(:mod:`.records`) and is resumable:

* a case whose record exists with the same run settings is read back, not rerun (also when its
  case directory is gone: another machine, a clean clone); a failed one is rerun only with
  ``retry_failed``;
* every other case is written (:func:`marsflap.cfd.case.write_case`) and run
  (:func:`marsflap.cfd.runner.run_case`, which itself reads a finished case directory back);
  a failed case is recorded with its error and the batch goes on;
* ``stop_at`` (a ``time.time()``, serial executor only: Dask and MPI get every case at once):
  cases not started by then get no record and are counted as not run; ``limit``: at most that
  many cases are run this call.

Executors (:func:`make_executor`): ``'serial'`` (in this process, one case after the other),
``'dask'`` (a ``distributed`` LocalCluster of ``n_workers`` single-threaded processes, a running
scheduler's address, or a ``distributed.Client``; the cases directory must be on a file system the
workers share) and ``'mpi'`` (``mpi4py.futures.MPIPoolExecutor``: run under
``mpiexec -n N python -m mpi4py.futures script.py``, or with a spawning MPI; mpi4py is optional).
Each case may itself use ``n_procs`` MPI ranks of OpenFOAM; size workers x n_procs to the cores.
Every executor has ``map_unordered(fn, args_list)``, yielding ``(index, value)`` as cases finish.

Why no OpenMDAO DOEDriver here: an NS case has no derivatives and nothing to optimise, the DOE's
SqliteRecorder duplicated the per-case records, and a DOEDriver cannot hand its cases to Dask
(its parallel mode needs mpi4py *and* petsc4py).  A plain loop over designs, with the records as
the one store, is the honest shape; the NS check inside an OpenMDAO model stays available as
:class:`~marsflap.components.navier_stokes_verification.NavierStokesVerification`.
"""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path

from . import records as rec_mod

EXECUTORS = ("serial", "dask", "mpi")
_DASK_HINT = "install the cluster extra: pip install 'marsflap[cluster]' (dask[distributed])"
_MPI_HINT = "install the ns-mpi extra: pip install 'marsflap[ns-mpi]' (mpi4py)"


@dataclasses.dataclass
class Case:
    """One NS case of a batch: its record name, its design and the campaign's coordinates."""
    case_id: str
    design: object                    #: marsflap.cfd.design.FlappingDesign
    point: dict = dataclasses.field(default_factory=dict)


def ns_case_task(design_dict, settings_dict, case_dir, n_procs=1, wall_time_limit=3600.0):
    """Write and run one case (on whatever process the executor picks); never raises for a failed
    case.  Returns {results (None when it failed), error, solver_version, start, end, worker_pid}."""
    from marsflap.cfd.case import write_case
    from marsflap.cfd.settings import RunSettings
    from marsflap.cfd.design import FlappingDesign
    from marsflap.cfd.runner import run_case
    out = {"results": None, "error": None, "solver_version": "", "start": time.time(),
           "worker_pid": os.getpid()}
    try:
        write_case(FlappingDesign.from_dict(design_dict), case_dir, RunSettings(**settings_dict),
                   n_procs=n_procs)
        res = run_case(case_dir, n_procs=n_procs, wall_time_limit=wall_time_limit)
        out["results"] = {k: v for k, v in res.items() if k != "log"}
        out["solver_version"] = rec_mod.solver_version(case_dir)
    except Exception as exc:      # recorded, not raised: the batch goes on
        out["error"] = f"{type(exc).__name__}: {exc}"
    out["end"] = time.time()
    return out


class SerialExecutor:
    """Runs the cases one after the other in this process."""
    name = "serial"

    def map_unordered(self, fn, args_list, stop=None):
        for i, args in enumerate(args_list):
            if stop is not None and stop():
                return
            yield i, fn(*args)

    def close(self):
        pass


class DaskExecutor:
    """Cases as tasks of a ``distributed`` cluster (:mod:`distributed`, optional)."""
    name = "dask"

    def __init__(self, client=None, scheduler=None, n_workers=2):
        try:
            from distributed import Client, LocalCluster
        except ImportError as exc:
            raise ImportError(f"the 'dask' executor needs dask.distributed: {_DASK_HINT}") from exc
        if int(n_workers) < 1:
            raise ValueError(f"n_workers = {n_workers!r} must be at least 1")
        self._own_cluster = self._own_client = None
        if client is None:
            if scheduler is not None:
                client = self._own_client = Client(scheduler)
            else:
                self._own_cluster = LocalCluster(n_workers=int(n_workers), threads_per_worker=1,
                                                 processes=True, dashboard_address=None)
                client = self._own_client = Client(self._own_cluster)
        self.client = client

    def map_unordered(self, fn, args_list, stop=None):
        from distributed import as_completed
        futures = {self.client.submit(fn, *args, key=f"ns-{i}-{Path(args[2]).name}", pure=False): i
                   for i, args in enumerate(args_list)}
        for fut in as_completed(list(futures)):
            try:
                value = fut.result()
            except Exception as exc:       # the worker itself died
                value = {"results": None, "error": f"worker lost: {type(exc).__name__}: {exc}"}
            yield futures[fut], value

    def close(self):
        if self._own_client is not None:
            self._own_client.close()
        if self._own_cluster is not None:
            self._own_cluster.close()


class MPIExecutor:
    """Cases on MPI ranks through ``mpi4py.futures.MPIPoolExecutor`` (mpi4py optional)."""
    name = "mpi"

    def __init__(self, max_workers=None):
        try:
            from mpi4py.futures import MPIPoolExecutor
        except ImportError as exc:
            raise ImportError(f"the 'mpi' executor needs mpi4py: {_MPI_HINT}") from exc
        self.pool = MPIPoolExecutor(max_workers=max_workers)

    def map_unordered(self, fn, args_list, stop=None):
        from concurrent.futures import as_completed
        futures = {self.pool.submit(fn, *args): i for i, args in enumerate(args_list)}
        for fut in as_completed(futures):
            try:
                value = fut.result()
            except Exception as exc:
                value = {"results": None, "error": f"rank lost: {type(exc).__name__}: {exc}"}
            yield futures[fut], value

    def close(self):
        self.pool.shutdown(wait=True)


def make_executor(executor="serial", **options):
    """An executor by name ('serial', 'dask', 'mpi'; options go to its constructor), or the given
    executor object itself.  A missing optional dependency raises ImportError naming the extra."""
    if hasattr(executor, "map_unordered"):
        return executor
    if executor == "serial":
        return SerialExecutor()
    if executor == "dask":
        return DaskExecutor(**options)
    if executor == "mpi":
        return MPIExecutor(**options)
    raise ValueError(f"executor = {executor!r} is unknown; allowed: {', '.join(EXECUTORS)}")


def record_path(records_dir, case_id):
    return Path(records_dir) / f"{case_id}.json"


def run_batch(cases, settings, cases_dir, records_dir, executor="serial", n_procs=1,
              wall_time_limit=3600.0, retry_failed=False, limit=None, stop_at=None,
              on_record=None, progress=True, desc="NS cases", **executor_options):
    """Run (or resume) NS cases; returns ``(records, summary)``: ``records`` {case_id: record} of
    every case that has one, ``summary`` counts (read_back, ran, succeeded, failed, not_run,
    skipped_failed, pending).  ``on_record(case_id, record)`` is called after each case that ran,
    after its record is written (data sets, commits)."""
    cases = list(cases)
    if not cases:
        raise ValueError("no NS cases to run")
    ids = [c.case_id for c in cases]
    if len(set(ids)) != len(ids):
        raise ValueError(f"case ids are not unique: {sorted({i for i in ids if ids.count(i) > 1})}")
    if not (isinstance(n_procs, int) and n_procs >= 1):
        raise ValueError(f"n_procs = {n_procs!r} must be an integer >= 1")
    if limit is not None and limit < 0:
        raise ValueError(f"limit = {limit} must be >= 0")
    settings.check()
    cases_dir, records_dir = Path(cases_dir).resolve(), Path(records_dir).resolve()
    cases_dir.mkdir(parents=True, exist_ok=True)
    records_dir.mkdir(parents=True, exist_ok=True)
    out, to_run, summary = {}, [], {"read_back": 0, "ran": 0, "succeeded": 0, "failed": 0,
                                     "not_run": 0, "skipped_failed": []}
    for c in cases:
        path = record_path(records_dir, c.case_id)
        old = rec_mod.read_record(path) if path.exists() else None
        if old is not None and old["status"] != "not_run" and rec_mod.same_settings(old["settings"],
                                                                                     settings):
            if old["status"] == "done" or not retry_failed:
                out[c.case_id] = old
                summary["read_back"] += old["status"] == "done"
                if old["status"] == "failed":
                    summary["skipped_failed"].append(c.case_id)
                continue
        to_run.append(c)
    summary["pending"] = len(to_run)
    if limit is not None:
        to_run = to_run[:limit]
    if not to_run:
        return out, summary
    args = [(c.design.to_dict(), settings.to_dict(),
             str(cases_dir / c.design.case_name(settings.identity())), n_procs,
             float(wall_time_limit)) for c in to_run]
    stop = (lambda: time.time() > stop_at) if stop_at is not None else None
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(to_run), desc=desc, unit="case", smoothing=0.0)
    ex = make_executor(executor, **executor_options)
    try:
        for i, value in ex.map_unordered(ns_case_task, args, stop):
            c = to_run[i]
            rec = rec_mod.make_record(c.case_id, c.design, settings, args[i][2], value["results"],
                                      value["error"], point=c.point,
                                      solver_ver=value.get("solver_version", ""))
            rec["cost"].update(started=value.get("start"), ended=value.get("end"),
                               worker_pid=value.get("worker_pid"))
            rec_mod.write_record(record_path(records_dir, c.case_id), rec)
            out[c.case_id] = rec
            summary["ran"] += 1
            summary["succeeded" if rec["status"] == "done" else "failed"] += 1
            if bar is not None:
                means = rec["means"]["periods-2-n"]
                bar.set_postfix_str(f"{c.case_id}: " + (f"CL {means['CL']:.3f}"
                                                        if rec["status"] == "done" else "FAILED"))
                bar.update(1)
            if on_record is not None:
                on_record(c.case_id, rec)
    finally:
        ex.close()
        if bar is not None:
            bar.close()
    summary["not_run"] = len(to_run) - summary["ran"]
    return out, summary


def max_concurrency(spans):
    """Largest number of cases that ran at the same moment, from (start, end) pairs."""
    events = []
    for s, e in spans:
        if s is not None and e is not None:
            events += [(s, 1), (e, -1)]
    running = best = 0
    for _, step in sorted(events):     # an end before a start at a tie
        running += step
        best = max(best, running)
    return best
