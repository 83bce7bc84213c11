"""The one runner of a batch of Navier-Stokes cases, with a serial, MPI or Dask executor.

A batch (a study: resolution ladders, validations, the training grid, Fig. 6) is a plan, a list of
:class:`Case` (case id, :class:`~marsflap.cfd.design.FlappingDesign`, run settings -- the batch's
unless the case has its own -- and campaign coordinates).  :func:`run_batch` keeps one schema-2
record per case in ``records_dir`` (:mod:`.records`) and is resumable:

* a case whose record exists with the same run settings (``match='settings'``) or the same case
  directory name, i.e. the same design and settings (``match='case_dir'``), is read back, not rerun
  (also when its case directory is gone: another machine, a clean clone); a failed one is rerun only
  with ``retry_failed``;
* every other case goes through the one write-then-run step,
  :func:`marsflap.cfd.write_and_run.case_task` (written, a finished case directory read back, else
  run), ``extras(case_dir)`` (a module-level function, for Dask and MPI) adds results of its own
  (kept in the record's ``extra``), non-finite values are left out (a record is strict JSON: a
  case without a vehicle weight has no lift-to-weight); a failed case is recorded with its error
  and the batch goes on;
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
import datetime
import time
from pathlib import Path

from marsflap.cfd.write_and_run import case_task as ns_case_task

from . import records as rec_mod

EXECUTORS = ("serial", "dask", "mpi")
_DASK_HINT = "install the cluster extra: pip install 'marsflap[cluster]' (dask[distributed])"
_MPI_HINT = "install the ns-mpi extra: pip install 'marsflap[ns-mpi]' (mpi4py)"


@dataclasses.dataclass
class Case:
    """One NS case of a batch: its record name, its design, the campaign's coordinates and its run
    settings (None: the batch's)."""
    case_id: str
    design: object                    #: marsflap.cfd.design.FlappingDesign
    point: dict = dataclasses.field(default_factory=dict)
    settings: object = None           #: marsflap.cfd.settings.RunSettings, or None

    def case_dir(self, cases_dir, settings=None):
        """The case directory under ``cases_dir`` (named from the design and the settings)."""
        st = self.settings if self.settings is not None else settings
        return Path(cases_dir) / self.design.case_name(st.identity())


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


MATCHES = ("settings", "case_dir")


def _is_current(old, case, settings, match):
    """Whether a recorded case answers for ``case`` at ``settings`` (see the module docstring)."""
    if old is None or old["status"] == "not_run":
        return False
    if match == "case_dir":
        return old["case_dir"] == case.case_dir(".", settings).name
    return rec_mod.same_settings(old["settings"], settings)


def recorded(cases, settings, records_dir, match="settings"):
    """{case_id: record} of the cases whose record in ``records_dir`` answers for them (what
    :func:`run_batch` would read back, failed ones included), in plan order; creates nothing."""
    out = {}
    for c in cases:
        path = record_path(records_dir, c.case_id)
        old = rec_mod.read_record(path) if path.exists() else None
        if _is_current(old, c, c.settings if c.settings is not None else settings, match):
            out[c.case_id] = old
    return out


def run_batch(cases, settings, cases_dir, records_dir, executor="serial", n_procs=1,
              wall_time_limit=3600.0, retry_failed=False, limit=None, stop_at=None,
              on_record=None, progress=True, desc="NS cases", match="settings", extras=None,
              on_update=None, **executor_options):
    """Run (or resume) NS cases; returns ``(records, summary)``: ``records`` {case_id: record} of
    every case that has one (in plan order), ``summary`` counts (read_back, ran, succeeded, failed,
    not_run, skipped_failed, pending) and ``ran_ids`` (the cases run this call).
    ``settings``: the run settings of every case without its own (None when each has them).
    ``on_record(case_id, record)`` is called after each case that ran, after its record is written
    (data sets, commits); ``on_update(records)`` then too, with every record so far (summaries)."""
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
    if match not in MATCHES:
        raise ValueError(f"match = {match!r} is unknown; allowed: {', '.join(MATCHES)}")
    if settings is None and any(c.settings is None for c in cases):
        raise ValueError("settings = None needs every case to carry its own settings")
    for st in {id(s): s for s in [settings, *(c.settings for c in cases)] if s is not None}.values():
        st.check()
    cases_dir, records_dir = Path(cases_dir).resolve(), Path(records_dir).resolve()
    cases_dir.mkdir(parents=True, exist_ok=True)
    records_dir.mkdir(parents=True, exist_ok=True)
    out, to_run, summary = {}, [], {"read_back": 0, "ran": 0, "succeeded": 0, "failed": 0,
                                     "not_run": 0, "skipped_failed": []}
    ran_ids = []
    for c in cases:
        st = c.settings if c.settings is not None else settings
        path = record_path(records_dir, c.case_id)
        old = rec_mod.read_record(path) if path.exists() else None
        if _is_current(old, c, st, match):
            if old["status"] == "done" or not retry_failed:
                out[c.case_id] = old
                summary["read_back"] += old["status"] == "done"
                if old["status"] == "failed":
                    summary["skipped_failed"].append(c.case_id)
                continue
        to_run.append(c)
    summary["pending"] = len(to_run)
    summary["ran_ids"] = ran_ids
    if limit is not None:
        to_run = to_run[:limit]
    if not to_run:
        return out, summary
    order = {c.case_id: i for i, c in enumerate(cases)}
    sett = [c.settings if c.settings is not None else settings for c in to_run]
    args = [(c.design.to_dict(), st.to_dict(), str(c.case_dir(cases_dir, st)), n_procs,
             float(wall_time_limit), extras) for c, st in zip(to_run, sett)]
    stop = (lambda: time.time() > stop_at) if stop_at is not None else None
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(to_run), desc=desc, unit="case", smoothing=0.0)
    ex = make_executor(executor, **executor_options)
    try:
        for i, value in ex.map_unordered(ns_case_task, args, stop):
            c = to_run[i]
            rec = rec_mod.make_record(c.case_id, c.design, sett[i], args[i][2], value["results"],
                                      value["error"], point=c.point,
                                      solver_ver=value.get("solver_version", ""))
            rec["cost"].update(started=value.get("start"), ended=value.get("end"),
                               worker_pid=value.get("worker_pid"))
            rec_mod.write_record(record_path(records_dir, c.case_id), rec)
            out[c.case_id] = rec
            out = dict(sorted(out.items(), key=lambda kv: order[kv[0]]))
            ran_ids.append(c.case_id)
            summary["ran"] += 1
            summary["succeeded" if rec["status"] == "done" else "failed"] += 1
            if bar is not None:
                means = rec["means"]["periods-2-n"]
                bar.set_postfix_str(f"{c.case_id}: " + (f"CL {means['CL']:.3f}"
                                                        if rec["status"] == "done" else "FAILED"))
                bar.update(1)
            if on_record is not None:
                on_record(c.case_id, rec)
            if on_update is not None:
                on_update(out)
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


def parse_stop_at(text):
    """'HH:MM' (UTC, today) -> epoch seconds, the ``stop_at`` of a batch; None stays None."""
    if text is None:
        return None
    try:
        hh, mm = (int(x) for x in text.split(":"))
        if not (0 <= hh < 24 and 0 <= mm < 60):
            raise ValueError
    except ValueError:
        raise ValueError(f"stop-at = {text!r} must be a time of day HH:MM (UTC), 00:00 to 23:59") from None
    now = datetime.datetime.now(datetime.timezone.utc)
    return now.replace(hour=hh, minute=mm, second=0, microsecond=0).timestamp()
