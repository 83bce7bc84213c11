"""Every use marsflap makes of OpenMDAO's private internals, in one place.

OpenMDAO has no public API for the few things below; each wrapper says why it is needed and what
it touches.  All were checked against OpenMDAO :data:`OPENMDAO_CHECKED` (3.45.1); a new OpenMDAO
release that renames one of them fails ``tests/test_openmdao_compat.py``, which tests every wrapper
against that behaviour and greps ``src/marsflap`` for private OpenMDAO names used anywhere else.

Private uses replaced by public API (so not wrapped here), as of 3.45.1:

* a balance's residual: ``System.get_val(name, kind='residual')`` (was ``balance._residuals[name]``);
* a subsystem by path: ``System.system_iter`` and ``pathname`` (was ``model._get_subsystem``);
* the driver's autoscaler: the ``Driver.autoscaler`` property (was ``driver._autoscaler``);
* the names and sizes of a driver's design variables, constraints and objectives: the public
  ``get_design_var_values``/``get_constraint_values``/``get_objective_values`` (was ``_designvars``,
  ``_cons``, ``_objs``), and the design-variable sources ``System.get_design_vars()`` gives;
* a driver's options: declared after ``Driver.__init__`` (was an override of ``_declare_options``);
* the variable names of the model's vectors: ``Vector.keys()`` (was ``_abs_iter()``);
* a design problem's settings: a :class:`~marsflap.explore.optimise.DesignProblem` object next to
  the Problem (was an attribute ``_marsflap_design`` set on the Problem).

This module sits below every other marsflap layer (it imports only OpenMDAO, scipy and
:mod:`marsflap.block_lu`, plain numpy/scipy), so physics, components, groups, explore and the CLI may
all use it.
"""

import numpy as np
import openmdao.api as om
from scipy.sparse import csc_matrix

from . import block_lu

#: the OpenMDAO version every wrapper was checked against
OPENMDAO_CHECKED = "3.45.1"

#: the private OpenMDAO names this module touches (tests/test_openmdao_compat.py greps the rest of
#: src/marsflap for these and for every other private name of OpenMDAO's classes)
PRIVATE_NAMES = ("_iter_count", "_system", "_outputs", "_inputs", "_problem", "_vectors", "_set_design_vars",
                 "_run_solve_nonlinear", "_compute_totals", "_read_only", "_run_case",
                 "_get_recorder_metadata", "_metadata", "_problem_meta", "_linearize", "_get_assembled_jac",
                 "_lu")


# ---- solvers ------------------------------------------------------------------------------------
def solver_iterations(solver):
    """Iterations of the last solve of a nonlinear solver (``solver._iter_count``).

    Why private: OpenMDAO 3.45.1 counts a solver's iterations only in ``_iter_count`` (reset at the
    start of every solve); the public route, a ``SolverRecorder`` on the solver, writes a case per
    iteration to a file.  Used for ``newton_iterations`` of ``size_design`` and the benches."""
    return int(solver._iter_count)


def solver_system(solver):
    """The system a solver is assigned to (``solver._system()``, a weakref call).

    Why private: a Solver keeps its system only as the private weakref ``_system`` (3.45.1); the
    failure messages of the sizing and mission Newton solvers (``report_failure``) need it to name
    the designs that did not converge."""
    return solver._system()


class BlockDiagonalDirectSolver(om.DirectSolver):
    """``om.DirectSolver`` (assembled CSC Jacobian) that factorises a Jacobian made of many small
    independent blocks (a vectorised loop: one block per design) block by block
    (:mod:`marsflap.block_lu`: elimination over the blocks' common pattern, vectorised over the
    blocks), instead of scipy's sparse LU of the whole matrix; the same solution to round-off
    (tests/test_block_lu.py).  Anything else (a block
    over :data:`marsflap.block_lu.MAX_BLOCK_SIZE` unknowns, a singular block, no assembled CSC matrix,
    MPI) takes DirectSolver's own path, with its errors.  Declare it with ``assemble_jac=True``.

    Why private: DirectSolver's factorisation is its private ``_linearize`` (3.45.1), which reads the
    matrix from the private ``system._get_assembled_jac()`` and keeps the factors in ``self._lu``, whose
    ``solve(b, trans)`` the public ``solve`` calls; a factorisation of another kind can only be put
    there."""

    def _linearize(self):
        system = self._system()
        jac = system._get_assembled_jac() if system.comm.size == 1 else None
        matrix = jac.get_dr_do_matrix() if jac is not None else None
        if isinstance(matrix, csc_matrix):
            try:
                lu, self.block_structure = block_lu.factor(matrix, getattr(self, "block_structure", None))
            except np.linalg.LinAlgError:
                lu = None
            if lu is not None:
                self._lu = lu
                return
        super()._linearize()


# ---- models -------------------------------------------------------------------------------------
def model_vectors(model):
    """``(outputs, inputs)``: the nonlinear output and input vectors of a set-up model
    (``model._outputs``, ``model._inputs``).

    Why private: a driver's recorder reads the model's vectors directly, and to record a failed DOE
    case with NaN (:class:`~marsflap.explore.doe.RecordingDOEDriver`) every output and input must be
    set at once and restored afterwards; the public ``set_val`` works one promoted name at a time and
    cannot reach a connected input before the next transfer.  The vectors' own methods (``keys``,
    ``asarray``, ``set_var``, ``set_val``) are public."""
    return model._outputs, model._inputs


def check_cache(system):
    """A dict that lives as long as one set-up of ``system``'s Problem (a new one at each
    ``Problem.setup``), for what :mod:`marsflap.variables` works out once per set-up: which component
    checks which value (``system._problem_meta``).

    Why private: a System reaches its Problem's set-up data only through the private
    ``_problem_meta`` dict (3.45.1).  OpenMDAO updates that dict in place at every ``setup`` (it is
    not a new one); its ``'solver_info'`` entry is a new object each time, which tells one set-up
    from the next."""
    meta = system._problem_meta
    token = meta["solver_info"]
    entry = meta.get("marsflap_variable_checks")
    if entry is None or entry[0] is not token:
        entry = meta["marsflap_variable_checks"] = (token, {})
    return entry[1]


def root_model(system):
    """The model (top group) of the set-up Problem that ``system`` belongs to.

    Why private: a system reaches the model it belongs to only through
    ``_problem_meta['model_ref']`` (3.45.1)."""
    return system._problem_meta["model_ref"]()


def input_sources(system):
    """(component, input name relative to it, absolute name of its source) of every input of every
    component of the model that ``system`` belongs to, in execution order.

    Private only through :func:`root_model`; the rest (``system_iter``, ``get_io_metadata``,
    ``get_source``) is public."""
    from openmdao.core.component import Component
    model = root_model(system)
    for comp in model.system_iter(recurse=True, include_self=True, typ=Component):
        for rel in comp.get_io_metadata(iotypes="input", return_rel_names=True):
            abs_name = f"{comp.pathname}.{rel}" if comp.pathname else rel
            yield comp, rel, model.get_source(abs_name)


# ---- drivers ------------------------------------------------------------------------------------
def driver_problem(driver):
    """The Problem a driver runs (``driver._problem()``, a weakref call).

    Why private: a Driver keeps its Problem only as the private weakref ``_problem`` (3.45.1)."""
    return driver._problem()


def set_scaled_design_vector(driver, x):
    """Set every design variable of ``driver``'s model from the driver-scaled vector ``x``, as
    ScipyOptimizeDriver does (``driver._vectors['design_var'].set_data``, ``driver._set_design_vars``).

    Why private: OpenMDAO 3.45.1 has no public way for a driver to set its design variables from its
    scaled design vector; the public ``Driver.set_design_var`` is deprecated (it expired in 3.45.0)
    and its deprecation message tells drivers to use ``_set_design_vars``."""
    import numpy as np
    driver._vectors["design_var"].set_data(np.asarray(x, float), driver_scaling=True)
    driver._set_design_vars(driver_scaling=True)


def run_model_counted(driver):
    """Run the driver's model once, counted in ``driver.result.model_evals``
    (``driver._run_solve_nonlinear()``).

    Why private: the public ``Problem.run_model`` is not counted in the driver's result (the counter
    is the ``DriverResult.track_stats`` decorator on this private method, 3.45.1), and
    :func:`marsflap.explore.optimise.run_design` reports those counts."""
    return driver._run_solve_nonlinear()


def compute_totals_counted(driver, of, wrt, return_format="array"):
    """Total derivatives in driver scaling, counted in ``driver.result.deriv_evals``
    (``driver._compute_totals``).

    Why private: as :func:`run_model_counted`; the public ``Problem.compute_totals`` is not counted
    in the driver's result."""
    return driver._compute_totals(of=of, wrt=wrt, return_format=return_format)


def freeze_supports(driver):
    """Make ``driver.supports`` read-only, as OpenMDAO's own drivers do after declaring what they
    support (``driver.supports._read_only = True``).

    Why private: OptionsDictionary has no public read-only switch (3.45.1)."""
    driver.supports._read_only = True


class DOEDriverHooks(om.DOEDriver):
    """``om.DOEDriver`` with public per-case hooks in place of its private methods.

    Not a driver of its own: the base of :class:`marsflap.explore.doe.RecordingDOEDriver` (the one
    DOE driver class), so that the overrides of private methods live here.

    * :meth:`after_case` ``(index, metadata)`` is called after each case is run and recorded;
    * :meth:`recorder_metadata` ``(meta, case_metadata)`` returns the metadata the recorder writes;
    * :meth:`case_metadata` is the current case's ``{'success': 0/1, 'msg': str}`` ({} before any).

    Why private: OpenMDAO 3.45.1's DOEDriver has no public per-case callback; ``_run_case`` is the one
    method that sees every case after it is recorded.  It keeps the case's success flag and traceback
    only in ``self._metadata``, and the recorder's metadata comes from ``_get_recorder_metadata``,
    which always says success = 1.
    """

    def case_metadata(self):
        """The current case's metadata (``self._metadata``): a new dict, {} before the first case."""
        return dict(getattr(self, "_metadata", None) or {})

    def after_case(self, index, metadata):
        """Called after case ``index`` (0-based) is run and recorded; does nothing here."""

    def recorder_metadata(self, meta, case_metadata):
        """The metadata the recorder writes for the current case; ``meta`` as OpenMDAO makes it."""
        return meta

    def _run_case(self, case):
        super()._run_case(case)
        self.after_case(self.iter_count, self.case_metadata())

    def _get_recorder_metadata(self, case_name):
        return self.recorder_metadata(super()._get_recorder_metadata(case_name), self.case_metadata())
