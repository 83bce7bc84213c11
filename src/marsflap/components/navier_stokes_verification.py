"""NavierStokesVerification: the 3D Navier-Stokes check of a sized design (Pohly et al. 2021,
section 2.3 and Fig. 6), OpenFOAM wrapped as an OpenMDAO ExternalCodeComp.

For every node the component writes one OpenFOAM case, in a directory named from the design and
the numerical settings (so designs of a DOE never share a case), runs ``python -m marsflap.cfd run
CASE_DIR`` (the same command as ``marsflap ns run``) as its external code and reads back the
results file, which the runner writes only for a finished, checked run; a case already finished is
read back, not rerun.  Writing, reading back and running are the one write-then-run step of every NS
study, :func:`marsflap.cfd.write_and_run.write_and_run` (the NS batch runner's too).  A failed case (design outside what the mesh generator supports,
OpenFOAM missing, solver crash or divergence, timeout) raises ``om.AnalysisError`` naming the cause,
the case directory and the log (``fail_hard`` is False), so that a DOE records it and goes on.

Outputs (per wing unless stated), ``marsflap.cfd.reader``:

* CL_NS = <L>/(0.5 rho U_ref^2 S), eq. 1/12, mean over the periods after the first;
* L_NS, lift_to_weight_NS = 2<L>/(m g) (eq. 1, two wings);
* CP_aero_flap_NS, CP_aero_pitch_NS, CP_aero_NS = <max(p, 0)>/(0.5 rho U_ref^3 S), eq. 15-18;
* cycle_change_CL_NS = |<CL>_last - <CL>_previous| / |<CL>_last| (convergence in periods);
* CL_diff_pct = (CL_NS - CL)/CL_NS x 100 against the surrogate's CL (eq. 7).

It checks a converged design; it stays outside the Newton loop and declares no partials.
"""

import math
import os
import signal
import subprocess
import sys
from functools import partial
from pathlib import Path

import numpy as np
import openmdao.api as om
from openmdao.utils.om_warnings import issue_warning

from marsflap.physics import waveforms
from marsflap.cfd.locks import CaseBusyError
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.cfd.design import design_from_sizing
from marsflap.cfd.integrity import RESULTS_FILE, finished_results
from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError
from marsflap.cfd.runner import check_wall_time_limit
from marsflap.cfd.signals import _Signalled, signals_raise
from marsflap.cfd.status import CaseInterruptedError, read_status
from marsflap.cfd.write_and_run import write_and_run
from marsflap.variables import add_input, add_output

#: the outputs (the variable table's ``*_NS`` rows and CL_diff_pct)
NS_OUTPUTS = ("CL_NS", "L_NS", "lift_to_weight_NS", "CP_aero_flap_NS", "CP_aero_pitch_NS", "CP_aero_NS",
              "P_aero_NS", "cycle_change_CL_NS", "CL_diff_pct")


def _check_wall_time_limit(name, value):
    """Option check (a module-level function, so that recorders can pickle the options)."""
    check_wall_time_limit(value, name)


class NavierStokesVerification(om.ExternalCodeComp):
    """OpenFOAM verification of sized designs (one case directory per design)."""

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1,
                             desc="number of designs (each runs its own case, one after another)")
        self.options.declare("level", default="medium", values=list(LEVELS),
                             desc="mesh resolution level; 'medium' is the level the resolution "
                                  "study chose (runs/results/resolution_study/)")
        self.options.declare("n_periods", default=4, types=int, lower=2,
                             desc="flapping periods simulated; means are over periods 2..n (4: "
                                  "the last period changes <CL> by < 1 %, resolution study)")
        self.options.declare("extend_to", default=None, types=(int, type(None)),
                             desc="if set, extend the run one period at a time up to this many "
                                  "periods until the last period changes <CL> by less than "
                                  "cycle_tolerance")
        self.options.declare("cycle_tolerance", default=0.01, types=float,
                             desc="relative change of the period-mean <CL> that ends an "
                                  "extended run")
        self.options.declare("max_courant", default=1.0, types=float,
                             desc="Courant limit of the adjustable time step")
        self.options.declare("steps_per_period", default=None, types=(int, type(None)),
                             desc="fixed time steps per period (overrides max_courant)")
        self.options.declare("write_fraction", default=1.0, types=float,
                             desc="field write interval in periods (flow pictures; does not "
                                  "change the results or the case directory)")
        self.options.declare("n_procs", default=1, types=int, lower=1, desc="MPI ranks")
        self.options.declare("wall_time_limit", default=3600.0, types=float,
                             check_valid=_check_wall_time_limit,
                             desc="seconds one case may run before it is stopped (positive, "
                                  "finite)")
        self.options.declare("cases_dir", default="ns_cases", types=(str, os.PathLike),
                             desc="directory the case directories are written in")
        self.options.declare("pitch_amplitude", default=waveforms.PITCH_AMPLITUDE_DEFAULT,
                             types=float, desc="A of eq. 4 (rad)")
        self.options.declare("delta", default=waveforms.DELTA_DEFAULT, types=float,
                             desc="pitch waveform shape of eq. 4")
        self.options.declare("kappa", default=waveforms.KAPPA_DEFAULT, types=float,
                             desc="flap waveform shape of eq. 3")
        self.options["fail_hard"] = False
        # the command every case runs; compute() appends the case directory and the settings
        self.options["command"] = [sys.executable, "-m", "marsflap.cfd", "run"]

    def setup(self):
        n = self.options["num_nodes"]
        for name in ("c", "R", "f", "Phi", "rho", "mu", "U_ref", "g"):
            add_input(self, name, n, 1.0)
        add_input(self, "mass", n)
        add_input(self, "CL", n, 1.0, desc_suffix="the sizing's (surrogate), for eq. 7")
        for name in NS_OUTPUTS:
            add_output(self, name, n, 0.0)

    def _settings(self):
        o = self.options
        return RunSettings(level=o["level"], n_periods=o["n_periods"],
                           max_courant=float(o["max_courant"]),
                           steps_per_period=o["steps_per_period"],
                           extend_to=o["extend_to"], cycle_tolerance=float(o["cycle_tolerance"]),
                           write_fraction=float(o["write_fraction"]))

    def _design(self, inputs, i):
        o = self.options
        v = {k: float(np.real(inputs[k][i])) for k in
             ("c", "R", "f", "Phi", "rho", "mu", "U_ref", "mass", "g")}
        return design_from_sizing(v["c"], v["R"], v["f"], v["Phi"], v["rho"], v["mu"],
                                  v["U_ref"], v["mass"], v["g"], A=o["pitch_amplitude"],
                                  delta=o["delta"], kappa=o["kappa"],
                                  label=f"{self.pathname} node {i}")

    def case_dir(self, inputs, i):
        """The case directory of node ``i`` (named from the design and the settings)."""
        st = self._settings()
        return Path(self.options["cases_dir"]).resolve() / self._design(inputs, i).case_name(
            st.identity())

    def compute(self, inputs, outputs):
        o = self.options
        st = self._settings()
        for i in range(o["num_nodes"]):
            design = self._design(inputs, i)
            if not (math.isfinite(design.weight) and design.weight > 0):
                raise om.AnalysisError(f"{self.pathname}: node {i}: mass * g = {design.weight!r} N "
                                       f"must be positive and finite (lift_to_weight_NS)")
            case = self.case_dir(inputs, i)
            try:
                res = write_and_run(design, case, st, n_procs=o["n_procs"], run=partial(self._run_case, i=i))
            except (ValueError, FileExistsError, CaseBusyError, OpenFOAMNotFoundError) as exc:
                raise om.AnalysisError(f"{self.pathname}: node {i}: {exc}") from None
            if res.get("results_check") == "unverified-legacy":
                issue_warning(f"node {i}: the results of case {case} were written before "
                              f"marsflap stored hashes and its force history is gone: they "
                              f"cannot be verified (rerun with force to check them)",
                              prefix=self.msginfo, category=om.OpenMDAOWarning)
            outputs["CL_NS"][i] = res["CL_mean"]
            outputs["L_NS"][i] = res["L_mean"]
            outputs["lift_to_weight_NS"][i] = res["lift_to_weight"]
            outputs["CP_aero_flap_NS"][i] = res["CP_aero_flap"]
            outputs["CP_aero_pitch_NS"][i] = res["CP_aero_pitch"]
            outputs["CP_aero_NS"][i] = res["CP_aero"]
            outputs["P_aero_NS"][i] = res["P_aero_mean"]
            change = res["cycle_change_CL"]
            outputs["cycle_change_CL_NS"][i] = change if change is not None else math.nan
            cl = float(np.real(inputs["CL"][i]))
            outputs["CL_diff_pct"][i] = (res["CL_mean"] - cl) / res["CL_mean"] * 100.0

    def _run_case(self, case, i):
        o = self.options
        self.options["command"] = [sys.executable, "-m", "marsflap.cfd", "run", str(case),
                                   "--n-procs", str(o["n_procs"]),
                                   "--wall-time-limit", str(o["wall_time_limit"])]
        self.options["external_output_files"] = [str(case / RESULTS_FILE)]
        self.options["timeout"] = float(o["wall_time_limit"]) + 120.0
        self.stdout = str(case / "log.marsflap")
        self.stderr = str(case / "log.marsflap.err")
        child = []

        def forward(signum):
            # the runner (our child, in its own session) forwards it on to the OpenFOAM tool
            proc = getattr(self, "_process", None)
            if proc is not None:
                child.append(proc)
                try:
                    os.killpg(proc.pid, signum)
                except (ProcessLookupError, PermissionError):
                    pass

        try:
            with signals_raise(forward):
                super().compute(None, None)
        except _Signalled as sig:
            for proc in child[:1]:
                try:
                    subprocess.Popen.wait(proc, timeout=30)   # it marks the case interrupted
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
            status = read_status(case) or {}
            raise CaseInterruptedError(
                f"{self.pathname}: node {i}: interrupted by {signal.Signals(sig.signum).name}: "
                f"{status.get('message') or 'runner stopped'} [case {case}]", str(case),
                sig.signum) from None
        except om.AnalysisError as exc:
            status = read_status(case) or {}
            cause = status.get("message") or str(exc)
            try:        # the runner's own one-line error (e.g. a case held by another run)
                first = next((ln[len("error: "):] for ln in Path(self.stderr).read_text(
                    errors="replace").splitlines() if ln.startswith("error: ")), None)
            except OSError:
                first = None
            if first and "is in use by another marsflap process" in first:
                status, cause = {"cause": "busy"}, first
            raise om.AnalysisError(f"{self.pathname}: node {i}: Navier-Stokes case failed "
                                   f"({status.get('cause', 'see log')}): {cause} "
                                   f"[case {case}, log {status.get('log') or self.stderr}]") from None
        res = finished_results(case)
        if res is None:
            raise om.AnalysisError(f"{self.pathname}: node {i}: case {case} finished without a valid "
                                   f"results file")
        return res
