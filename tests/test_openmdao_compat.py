"""marsflap/_openmdao_compat.py: each wrapper of an OpenMDAO private against OpenMDAO 3.45.1's
behaviour (checked through public API where there is one), the public replacements of the former
private uses, and a grep that keeps OpenMDAO private names out of the rest of src/marsflap."""

import re
import warnings
from pathlib import Path

import numpy as np
import openmdao
import openmdao.api as om
import pytest

from marsflap import _openmdao_compat as compat

SRC = Path(__file__).resolve().parents[1] / "src" / "marsflap"


class _Square(om.ImplicitComponent):
    """Residual x**2 - a of the state x."""

    def setup(self):
        self.add_input("a", 2.0)
        self.add_output("x", 1.0)
        self.declare_partials("x", ["a", "x"])

    def apply_nonlinear(self, inputs, outputs, residuals):
        residuals["x"] = outputs["x"] ** 2 - inputs["a"]

    def linearize(self, inputs, outputs, partials):
        partials["x", "x"] = 2.0 * outputs["x"]
        partials["x", "a"] = -1.0


def _newton_problem(maxiter=20):
    """x**2 = a solved by a NewtonSolver on group 'loop' (a = 2: root sqrt(2)), from x = 1."""
    p = om.Problem(reports=False)
    g = p.model.add_subsystem("loop", om.Group(), promotes=["*"])
    g.add_subsystem("b", _Square(), promotes=["*"])
    g.nonlinear_solver = om.NewtonSolver(solve_subsystems=False, iprint=-1, maxiter=maxiter,
                                         err_on_non_converge=False)
    g.linear_solver = om.DirectSolver()
    return p, g


def _opt_problem(driver):
    """min (x - 3)**2 + (y + 1)**2 subject to c = x + y <= 10, with scaled design variables."""
    p = om.Problem(reports=False)
    p.model.add_subsystem("f", om.ExecComp("f = (x - 3.0)**2 + (y + 1.0)**2", x={"units": "m"}, y={"units": "m"}),
                          promotes=["*"])
    p.model.add_subsystem("g", om.ExecComp("c = x + y", x={"units": "m"}, y={"units": "m"}), promotes=["*"])
    p.model.add_design_var("x", lower=-10.0, upper=10.0, ref=4.0, units="cm")
    p.model.add_design_var("y", lower=-10.0, upper=10.0, ref0=1.0, ref=3.0)
    p.model.add_constraint("c", upper=10.0, ref=5.0)
    p.model.add_objective("f", ref=2.0)
    p.driver = driver
    p.setup()
    p.set_val("x", 1.0, units="m")
    p.set_val("y", 2.0, units="m")
    return p


def test_checked_against_the_installed_openmdao():
    assert openmdao.__version__ == compat.OPENMDAO_CHECKED


def test_solver_iterations_counts_the_iterations_of_the_last_solve(tmp_path):
    p, g = _newton_problem()
    path = str(tmp_path / "solver.sql")
    g.nonlinear_solver.add_recorder(om.SqliteRecorder(path))
    p.setup()
    p.set_val("a", 2.0)
    p.run_model()
    assert p.get_val("x")[0] == pytest.approx(np.sqrt(2.0), rel=1e-10)
    n = compat.solver_iterations(g.nonlinear_solver)
    # the public route: a solver recorder writes the initial residual and then one case per iteration
    cases = om.CaseReader(path).list_cases("root.loop.nonlinear_solver", out_stream=None)
    assert n == len(cases) - 1 >= 3
    # the count is of the last solve, not a running total: a second solve from the root needs none
    p.run_model()
    assert compat.solver_iterations(g.nonlinear_solver) == 0
    # and it stops at maxiter
    p2, g2 = _newton_problem(maxiter=2)
    p2.setup()
    p2.set_val("a", 2.0)
    p2.run_model()
    assert compat.solver_iterations(g2.nonlinear_solver) == 2


def test_input_sources_are_every_components_inputs_in_execution_order_with_their_source():
    p = _opt_problem(om.ScipyOptimizeDriver())
    got = [(c.pathname, rel, src) for c, rel, src in compat.input_sources(p.model.g)]
    assert got == [("f", "x", "_auto_ivc.v0"), ("f", "y", "_auto_ivc.v1"),
                   ("g", "x", "_auto_ivc.v0"), ("g", "y", "_auto_ivc.v1")]
    assert [p.model.get_source(f"{c}.{rel}") for c, rel, _ in got] == [src for *_, src in got]
    assert compat.root_model(p.model.g) is p.model and compat.root_model(p.model) is p.model


def test_check_cache_lives_as_long_as_one_setup():
    p = _opt_problem(om.ScipyOptimizeDriver())
    cache = compat.check_cache(p.model.f)
    cache["x"] = 1
    assert compat.check_cache(p.model.g) is cache            # one per Problem set-up, shared by its systems
    p.setup()
    assert compat.check_cache(p.model.f) == {}               # a new set-up starts a new one
    assert [c.pathname for c, *_ in compat.input_sources(p.model.f)] == ["f", "f", "g", "g"]


def test_solver_system_is_the_group_the_solver_runs_on():
    p, g = _newton_problem()
    p.setup()
    p.final_setup()
    assert compat.solver_system(g.nonlinear_solver) is g
    assert compat.solver_system(g.linear_solver) is g


def test_residual_through_public_get_val_is_the_balance_residual():
    """The former ``balance._residuals[name]`` of the sizing and mission Newton failure messages."""
    p, g = _newton_problem(maxiter=1)
    p.setup()
    p.set_val("a", 2.0)
    p.run_model()
    public = g.get_val("x", kind="residual")
    x = p.get_val("x")[0]
    assert x == pytest.approx(1.5)                    # one Newton step from x = 1
    assert public[0] == g.b._residuals["x"][0] == pytest.approx(x ** 2 - 2.0, rel=1e-12)


def test_model_vectors_are_the_vectors_behind_get_val_and_set_val():
    p, g = _newton_problem()
    p.setup()
    p.set_val("a", 2.0)
    p.run_model()
    outputs, inputs = compat.model_vectors(p.model)
    names = list(outputs.keys())
    # Vector.keys() at the root gives the absolute names (the former private _abs_iter())
    assert names == list(outputs._abs_iter()) and "loop.b.x" in names
    assert outputs["loop.b.x"][0] == p.get_val("x")[0]
    assert inputs["loop.b.a"][0] == 2.0
    saved = outputs.asarray(copy=True)
    outputs.set_var("loop.b.x", np.nan)
    assert np.isnan(p.get_val("x")[0])
    outputs.set_val(saved)
    assert p.get_val("x")[0] == pytest.approx(np.sqrt(2.0))


def test_driver_problem_is_the_problem():
    p = _opt_problem(om.ScipyOptimizeDriver(optimizer="SLSQP"))
    assert compat.driver_problem(p.driver) is p


def test_set_scaled_design_vector_unscales_and_sets_every_design_variable():
    p = _opt_problem(om.ScipyOptimizeDriver(optimizer="SLSQP"))
    p.final_setup()
    # scaled value = (physical - ref0) / (ref - ref0): x in cm with ref 4 cm, y in m with ref0 1, ref 3
    compat.set_scaled_design_vector(p.driver, [2.0, 0.5])
    assert p.get_val("x", units="cm")[0] == pytest.approx(8.0)
    assert p.get_val("y", units="m")[0] == pytest.approx(2.0)
    dv = p.driver.get_design_var_values()
    assert dv["x"][0] == pytest.approx(2.0) and dv["y"][0] == pytest.approx(0.5)


def test_counted_model_runs_and_totals_are_counted_in_the_driver_result():
    p = _opt_problem(om.ScipyOptimizeDriver(optimizer="SLSQP"))
    p.final_setup()
    d = p.driver
    evals, derivs = d.result.model_evals, d.result.deriv_evals
    compat.run_model_counted(d)
    assert p.get_val("f")[0] == pytest.approx(4.0 + 9.0)
    J = compat.compute_totals_counted(d, of=["f", "c"], wrt=["x", "y"])
    assert (d.result.model_evals, d.result.deriv_evals) == (evals + 1, derivs + 1)
    # the public compute_totals in driver scaling gives the same numbers (but counts nothing)
    ref = p.compute_totals(of=["f", "c"], wrt=["x", "y"], return_format="array", driver_scaling=True)
    assert np.allclose(J, ref, rtol=1e-10)
    assert d.result.deriv_evals == derivs + 1


def test_freeze_supports_makes_supports_read_only():
    from openmdao.core.driver import Driver

    from marsflap.explore.ipopt_driver import CasadiIpoptDriver
    d = Driver()
    d.supports["gradients"] = True                  # writable until frozen
    compat.freeze_supports(d)
    with pytest.raises(KeyError, match="read-only option 'gradients'"):
        d.supports["gradients"] = False
    assert d.supports["gradients"]
    drv = CasadiIpoptDriver(tol=1e-6)               # freezes its own after declaring them
    assert drv.supports["equality_constraints"] and drv.options["tol"] == 1e-6
    with pytest.raises(KeyError, match="read-only"):
        drv.supports["gradients"] = False


def test_public_driver_values_match_the_driver_metadata():
    """The former ``_designvars``/``_cons``/``_objs`` of CasadiIpoptDriver and RecordingDOEDriver: the
    public get_*_values have the same names, order and sizes, and the model's get_design_vars the same
    sources."""
    p = _opt_problem(om.ScipyOptimizeDriver(optimizer="SLSQP"))
    p.final_setup()
    p.run_model()
    d = p.driver
    for values, meta in ((d.get_design_var_values(), d._designvars), (d.get_constraint_values(), d._cons),
                         (d.get_objective_values(), d._objs)):
        assert list(values) == list(meta)
        assert [np.size(v) for v in values.values()] == [m["size"] for m in meta.values()]
    assert ({m["source"] for m in p.model.get_design_vars().values()}
            == {m["source"] for m in d._designvars.values()})
    assert p.driver.autoscaler is d._autoscaler


class _HookedDriver(compat.DOEDriverHooks):
    def initialize_log(self):
        self.log, self.recorded = [], []

    def after_case(self, index, metadata):
        self.log.append((index, metadata))

    def recorder_metadata(self, meta, case_metadata):
        self.recorded.append((meta["success"], dict(case_metadata)))
        return meta


def test_doe_driver_hooks_see_every_case_and_its_metadata(tmp_path):
    p = om.Problem(reports=False)
    p.model.add_subsystem("c", om.ExecComp("y = 2.0 * x"), promotes=["*"])

    class FailAtOne(om.ExplicitComponent):
        def setup(self):
            self.add_input("y")
            self.add_output("z")
            self.declare_partials("z", "y", val=3.0)

        def compute(self, inputs, outputs):
            if inputs["y"][0] == 2.0:
                raise om.AnalysisError("y = 2 is not allowed")
            outputs["z"] = 3.0 * inputs["y"]

    p.model.add_subsystem("f", FailAtOne(), promotes=["*"])
    p.model.add_design_var("x", lower=-10.0, upper=10.0)
    p.model.add_objective("z")
    d = p.driver = _HookedDriver(om.ListGenerator([[("x", 2.0)], [("x", 1.0)], [("x", 3.0)]]))
    d.initialize_log()
    d.add_recorder(om.SqliteRecorder(str(tmp_path / "doe.sql")))
    p.setup()
    assert d.case_metadata() == {}
    p.run_driver()
    assert [i for i, _ in d.log] == [0, 1, 2]
    assert [m["success"] for _, m in d.log] == [1, 0, 1]
    assert "y = 2 is not allowed" in d.log[1][1]["msg"] and d.log[0][1]["msg"] == ""
    # OpenMDAO's own recorder metadata says success = 1 for every case; the hook sees the case's own
    assert [s for s, _ in d.recorded] == [1, 1, 1]
    assert [m["success"] for _, m in d.recorded] == [1, 0, 1]
    # hooks left at their defaults: a plain DOEDriver's behaviour
    q = om.Problem(reports=False)
    q.model.add_subsystem("c", om.ExecComp("y = 2.0 * x"), promotes=["*"])
    q.model.add_design_var("x")
    q.model.add_objective("y")
    q.driver = compat.DOEDriverHooks(om.ListGenerator([[("x", 2.0)]]))
    q.setup()
    q.run_driver()
    assert q.get_val("y")[0] == 4.0 and q.driver.case_metadata() == {"success": 1, "msg": ""}


# ---- no OpenMDAO private outside the compat module -------------------------------------------------
#: files that still use OpenMDAO privates until another part of issue 12 lands: path -> names allowed
#: (none left: surrogate/ns_source.py and its CaseHookDOEDriver went with the NS-pipeline rework)
PENDING = {}


def _openmdao_private_names():
    """Every private attribute name of OpenMDAO's classes (dir) and of the instances of a run
    problem with a DOE driver, a Newton and a linear solver, and recorded cases (vars), plus the
    names the compat module wraps."""
    from openmdao.core.component import Component
    from openmdao.core.driver import Driver
    from openmdao.core.system import System
    from openmdao.solvers.solver import Solver
    from openmdao.vectors.vector import Vector
    classes = (om.Problem, System, om.Group, Component, om.ExplicitComponent, om.ImplicitComponent, Driver,
               om.DOEDriver, om.ScipyOptimizeDriver, Solver, om.NewtonSolver, om.DirectSolver, om.BoundsEnforceLS,
               Vector, om.ListGenerator, om.SqliteRecorder, om.OptionsDictionary)
    names = {n for cls in classes for n in dir(cls)}
    p, g = _newton_problem()
    g.nonlinear_solver.linesearch = om.BoundsEnforceLS()
    p.model.add_design_var("a", lower=1.0, upper=3.0)
    p.model.add_objective("x")
    p.driver = om.DOEDriver(om.ListGenerator([[("a", 2.0)]]))
    with warnings.catch_warnings():          # OpenMDAO's "treated as atomic" note on the Newton group
        warnings.simplefilter("ignore")
        p.setup()
        p.run_driver()
    objs = [p, p.driver, p.driver.options, p.driver.supports, p.driver.recording_options, g.nonlinear_solver,
            g.linear_solver, g.nonlinear_solver.linesearch, *compat.model_vectors(p.model),
            *p.model.system_iter(recurse=True, include_self=True)]
    for o in objs:
        names |= set(vars(o))
    names |= set(compat.PRIVATE_NAMES)
    return {n for n in names if n.startswith("_") and not n.startswith("__")}


#: an attribute access ``X._name`` (X an expression ending in a name, a call or an index)
_ACCESS = re.compile(r"([\w\)\]]+)\.(_[A-Za-z]\w*)\b")


def _own_names(text):
    """Private names a marsflap file defines itself (methods, attributes set on self, module names)."""
    return (set(re.findall(r"def (_[A-Za-z]\w*)\(", text)) | set(re.findall(r"self\.(_[A-Za-z]\w*)\s*=(?!=)", text))
            | set(re.findall(r"^(_[A-Za-z]\w*)\s*=", text, re.M)))


def _private_accesses(text, names):
    """(line, name) of every access to an OpenMDAO private ``names`` in a source text: ``X._name``
    where X is not ``self`` using a name the file defines itself (its own method or attribute), and
    any ``._marsflap...`` attribute (marsflap's own data set on an OpenMDAO object)."""
    own = _own_names(text)
    hits = []
    for i, line in enumerate(text.splitlines(), 1):
        code = line.split("#", 1)[0]
        for m in _ACCESS.finditer(code):
            obj, name = m.groups()
            if name.startswith("_marsflap"):
                hits.append((i, name))
            elif name in names and not (obj in ("self", "cls") and name in own):
                hits.append((i, name))
    return hits


def _marsflap_modules():
    import importlib
    import pkgutil

    import marsflap
    mods = []
    for info in pkgutil.walk_packages(marsflap.__path__, "marsflap."):
        if info.name.endswith("__main__"):
            continue
        mods.append(importlib.import_module(info.name))
    return mods


def test_no_openmdao_private_is_used_outside_the_compat_module():
    names = _openmdao_private_names()
    assert {"_iter_count", "_residuals", "_vectors", "_designvars", "_get_subsystem", "_abs_iter"} <= names
    hits = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel == "_openmdao_compat.py":
            continue
        allowed = PENDING.get(rel, set())
        hits += [f"{rel}:{i}: .{n}" for i, n in _private_accesses(path.read_text(), names) if n not in allowed]
    assert not hits, "OpenMDAO privates outside marsflap/_openmdao_compat.py:\n" + "\n".join(hits)


def test_no_marsflap_class_overrides_an_openmdao_private_method():
    """A subclass of an OpenMDAO class that defines a private name of its OpenMDAO bases (an
    override of ``_run_case``, ``_declare_options``, ...) does so only in the compat module."""
    import inspect
    hits = []
    for mod in _marsflap_modules():
        rel = mod.__name__.removeprefix("marsflap.").replace(".", "/") + ".py"
        for cls in vars(mod).values():
            if not (inspect.isclass(cls) and cls.__module__ == mod.__name__) or mod.__name__ == compat.__name__:
                continue
            bases = [b for b in cls.__mro__ if b.__module__.startswith("openmdao")]
            for name in vars(cls):
                if (name.startswith("_") and not name.startswith("__") and any(hasattr(b, name) for b in bases)
                        and name not in PENDING.get(rel, set())):
                    hits.append(f"{cls.__module__}.{cls.__qualname__}.{name}")
    assert not hits, "overrides of OpenMDAO privates outside marsflap/_openmdao_compat.py: " + ", ".join(hits)


def test_the_checks_find_each_former_private_use():
    """The grep and the override check are not vacuous: each flags the uses this module replaced."""
    names = _openmdao_private_names()
    former = ["loop.nonlinear_solver._iter_count", 'np.real(system.balance._residuals["Re"])', "model._outputs",
              "self._vectors['design_var'].set_data(x)", "self._set_design_vars(driver_scaling=True)",
              "prob.model._get_subsystem(prefix)", "inner = driver._run_case", "self._designvars.values()",
              "outputs._abs_iter()", "self._autoscaler.get_bounds_scaling('x')", "prob._marsflap_design = {}",
              "super()._run_case(case)", "self._problem().model", "getattr(self, 'x') or self._metadata"]
    for snippet in former:
        assert _private_accesses(snippet, names), snippet
    # an own method of the same name is not flagged on self, but is on anything else
    own = "def _check(self):\n    pass\nself._check()\n"
    assert not _private_accesses(own, names) and "_check" in names
    assert _private_accesses(own + "prob._check\n", names) == [(4, "_check")]

    class Overrides(om.DOEDriver):
        def _run_case(self, case):
            pass
    assert any(hasattr(b, "_run_case") for b in Overrides.__mro__ if b.__module__.startswith("openmdao"))
