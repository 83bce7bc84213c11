"""Design-of-experiments helpers over (mass, AR, k) on the full vehicle model.

* :func:`run_doe` runs an OpenMDAO ``DOEDriver`` with a ``ListGenerator`` of cases on a one-design
  :class:`~marsflap.groups.hover_vehicle.HoverVehicle` (or :class:`HoverSizing`), records every case
  with ``SqliteRecorder``; a case that fails (``AnalysisError``: Newton not converged, design outside
  the training domain with ``domain_check='raise'``, bad input) is recorded with ``success = 0`` and
  the DOE goes on (OpenMDAO's DOEDriver behaviour; :class:`RecordingDOEDriver` makes the recorded
  flag say so and records NaN, not the previous case's values, for its outputs).
* :func:`read_doe` reads a recorder file back with ``CaseReader`` into numpy columns (NaN where a
  case failed) plus ``success`` and ``msg``.
* :func:`solve_vectorised` solves the same cases as one ``num_nodes = N`` problem.

The family of solutions of Pohly et al. (2021), Fig. 5, is :func:`family_cases`.
"""

import itertools
import os
import time

import numpy as np
import openmdao.api as om

from .._openmdao_compat import DOEDriverHooks, driver_problem, model_vectors
from ..variables import report_units

#: outputs a DOE records and reads back: promoted name -> units (None for dimensionless), the variable
#: table's report units
SIZING_COLUMNS = report_units(("Re", "CL", "c", "R", "S", "c_root", "f", "Phi", "U_ref", "U_tip", "k_actual", "rho",
                               "mu", "g", "out_of_domain"))
POWER_COLUMNS = report_units(("P_inertial", "P_aero", "P_total", "P_specific", "P_flexible", "P_flexible_specific",
                              "flight_time", "flight_time_flexible", "payload"))
#: design inputs of a case: promoted name -> units
INPUT_COLUMNS = report_units(("mass", "aspect_ratio", "reduced_frequency"))
FAMILY_OUTPUTS = {**SIZING_COLUMNS, **POWER_COLUMNS}


class RecordingDOEDriver(DOEDriverHooks):
    """``DOEDriver`` whose recorded cases carry the case's success flag and error message, and whose
    failed cases carry no stale values.

    OpenMDAO 3.45.1's DOEDriver catches a failing case and keeps ``success = 0`` and the traceback
    (in private metadata), but the metadata it records always says ``success = 1``, and it records
    the model's vectors as they are: a failed case would read back as a success holding the previous
    case's outputs.  This driver records a failed case with ``success = 0``, the error in ``msg``, its
    own design-variable values, and NaN for every other recorded output and input (nothing was
    computed for it; the model's vectors themselves are left as they are).  The private DOEDriver
    methods it needs are wrapped by :class:`marsflap._openmdao_compat.DOEDriverHooks`.  Checked by
    tests/explore/test_doe.py and the plain problem script of tests/explore/test_recording_doe_driver.py.
    """

    #: ``case_hook(index, metadata)``, called after each case is run and recorded (per-case records,
    #: progress bars, commits); ``metadata`` holds the case's ``success`` and ``msg``.  None: no hook.
    case_hook = None

    def after_case(self, index, metadata):
        if self.case_hook is not None:
            self.case_hook(index, metadata)

    def recorder_metadata(self, meta, case_metadata):
        if case_metadata:
            meta["success"] = case_metadata.get("success", meta["success"])
            meta["msg"] = case_metadata.get("msg", meta["msg"])
        return meta

    def record_iteration(self):
        case_meta = self.case_metadata()
        if not case_meta or case_meta.get("success", 1):
            return super().record_iteration()
        model = driver_problem(self).model
        outputs, inputs = model_vectors(model)
        keep = {meta["source"] for meta in model.get_design_vars().values()}
        saved_out, saved_in = outputs.asarray(copy=True), inputs.asarray(copy=True)
        try:
            for name in outputs.keys():
                if name not in keep:
                    outputs.set_var(name, np.nan)
            inputs.set_val(np.nan)
            super().record_iteration()
        finally:
            outputs.set_val(saved_out)
            inputs.set_val(saved_in)


def family_cases(n_mass=30, aspect_ratios=(2.0, 4.0, 6.0), reduced_frequencies=(0.2, 0.6),
                 mass_range=(1e-3, 1.0)):
    """The case list of Fig. 5 (Pohly et al. 2021): ``n_mass`` log-spaced masses (kg) x AR x k.

    Returns a list of dicts {mass (kg), aspect_ratio, reduced_frequency}, mass the fastest index.
    """
    if int(n_mass) < 1:
        raise ValueError(f"n_mass = {n_mass!r} must be a positive integer")
    lo, hi = mass_range
    if not (0 < lo <= hi):
        raise ValueError(f"mass_range = {mass_range!r} must satisfy 0 < low <= high (kg)")
    masses = np.geomspace(lo, hi, int(n_mass))
    return [{"mass": float(m), "aspect_ratio": float(ar), "reduced_frequency": float(k)}
            for ar, k, m in itertools.product(aspect_ratios, reduced_frequencies, masses)]


def _check_cases(cases):
    if len(cases) == 0:
        raise ValueError("the case list is empty")
    for i, c in enumerate(cases):
        missing = [k for k in INPUT_COLUMNS if k not in c]
        if missing:
            raise ValueError(f"case {i} lacks {missing}; each case needs {list(INPUT_COLUMNS)}")


def vehicle_problem(num_nodes=1, model="vehicle", atmosphere="mars-paper", domain_check="raise",
                    k_convention="paper", name=None, battery_fraction=0.5, **options):
    """A set-up-ready Problem with the vehicle (``model='vehicle'``: sizing + power + endurance) or the
    sizing alone (``'sizing'``) promoted to the top as subsystem ``vehicle``."""
    from ..problems import build_problem
    if model not in ("vehicle", "sizing"):
        raise ValueError(f"model = {model!r} is unknown; allowed: 'vehicle', 'sizing'")
    defaults = {"battery_fraction": np.full(num_nodes, float(battery_fraction))} if model == "vehicle" else None
    return build_problem(model, num_nodes, subsystem="vehicle", name=name, input_defaults=defaults,
                         atmosphere=atmosphere, domain_check=domain_check, k_convention=k_convention, **options)


def run_doe(cases, recorder_path, model="vehicle", domain_check="raise", progress=True,
            name="doe", **problem_options):
    """Run the cases through ``DOEDriver(ListGenerator)`` on a one-design model and record them.

    ``recorder_path``: the SQLite file to write (its folder is created).  Returns
    ``(recorder_path, wall_s, problem)``.  A failed case is recorded (success 0) and the DOE goes on.
    ``progress`` shows a tqdm bar with time left (one tick per case).
    """
    _check_cases(cases)
    recorder_path = os.fspath(recorder_path)
    os.makedirs(os.path.dirname(os.path.abspath(recorder_path)), exist_ok=True)
    prob = vehicle_problem(1, model=model, domain_check=domain_check, name=name, **problem_options)
    # bounds wide enough never to clip a case: DOEDriver only needs the variables declared
    for name, units in INPUT_COLUMNS.items():
        prob.model.add_design_var(name, lower=-1e30, upper=1e30, units=units)
    columns = SIZING_COLUMNS if model == "sizing" else FAMILY_OUTPUTS
    prob.model.add_objective("P_specific" if model == "vehicle" else "R")
    gen = om.ListGenerator([[("mass", c["mass"]), ("aspect_ratio", c["aspect_ratio"]),
                             ("reduced_frequency", c["reduced_frequency"])] for c in cases])
    prob.driver = RecordingDOEDriver(gen)
    rec = om.SqliteRecorder(recorder_path)
    prob.driver.add_recorder(rec)
    prob.driver.recording_options["includes"] = list(columns)
    prob.driver.recording_options["record_desvars"] = True
    prob.setup()
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=len(cases), desc=f"DOE {name}", unit="case")
        prob.driver.case_hook = lambda index, metadata: bar.update(1)
    t0 = time.perf_counter()
    try:
        prob.run_driver()
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    prob.cleanup()
    return recorder_path, wall, prob


def read_doe(recorder_path, columns=None):
    """Read a DOE recorder file with ``CaseReader``: dict of numpy columns in the units of
    :data:`FAMILY_OUTPUTS` (or ``columns``: name -> units), NaN where a case failed or a variable is
    missing, plus ``success`` (bool) and ``msg`` (str per case) and the inputs of
    :data:`INPUT_COLUMNS`."""
    cr = om.CaseReader(os.fspath(recorder_path))
    ids = cr.list_cases("driver", recurse=False, out_stream=None)
    columns = dict(FAMILY_OUTPUTS if columns is None else columns)
    out = {k: np.full(len(ids), np.nan) for k in (*INPUT_COLUMNS, *columns)}
    out["success"] = np.zeros(len(ids), dtype=bool)
    out["msg"] = [""] * len(ids)
    for i, cid in enumerate(ids):
        case = cr.get_case(cid)
        out["success"][i] = bool(case.success)
        out["msg"][i] = case.msg or ""
        for k, u in INPUT_COLUMNS.items():
            out[k][i] = float(case.get_val(k, units=u)[0]) if u else float(case.get_val(k)[0])
        if not case.success:
            continue
        for k, u in columns.items():
            try:
                v = case.get_val(k, units=u) if u else case.get_val(k)
            except KeyError:
                continue
            out[k][i] = float(np.real(v[0]))
    return out


def solve_vectorised(cases, model="vehicle", domain_check="raise", extra_inputs=None, **problem_options):
    """Solve the cases as one ``num_nodes = len(cases)`` problem.  Returns (columns dict, wall_s, prob);
    the columns are those of :func:`read_doe` (``success`` all True: one failing design fails the
    whole vectorised solve, unlike the DOE).  ``extra_inputs``: {promoted input: value in SI units}
    set after the cases (e.g. ``{'mach_max': 0.04}``)."""
    from ..problems import set_inputs
    _check_cases(cases)
    n = len(cases)
    prob = vehicle_problem(n, model=model, domain_check=domain_check, **problem_options)
    t0 = time.perf_counter()
    prob.setup()
    set_inputs(prob, {k: np.array([c[k] for c in cases], float) for k in INPUT_COLUMNS})
    for k, v in (extra_inputs or {}).items():
        prob.set_val(k, np.broadcast_to(np.asarray(v, float), (n,)).copy())
    prob.run_model()
    wall = time.perf_counter() - t0
    columns = SIZING_COLUMNS if model == "sizing" else FAMILY_OUTPUTS
    out = {k: np.real(prob.get_val(k, units=u) if u else prob.get_val(k)).astype(float).copy()
           for k, u in {**INPUT_COLUMNS, **columns}.items()}
    out["success"] = np.ones(n, dtype=bool)
    out["msg"] = [""] * n
    return out, wall, prob
