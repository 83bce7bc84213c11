"""The hover-sizing loop of Pohly et al. (2021), section 2.4.2, as one OpenMDAO group.

Data flow (vectorised over ``num_nodes`` designs)::

    Atmosphere -> TipSpeed (eq. 8-9) -> [ MeanLiftCoefficient (eq. 6) -> LiftWeightBalance (eq. 1 with
    eq. 10-12, state Re) ]_Newton -> WingGeometry (eq. 10-11) -> WingLift (eq. 12) -> Kinematics
    (eq. 13-14) -> SurrogateDomainCheck

The bracketed loop is solved by OpenMDAO's NewtonSolver, which replaces the paper's Re iteration
and root finder; its tolerance (1e-10 on the weight-normalised residual) is far tighter than the
paper's 0.01 %.  The loop holds only what Re feeds back into: <CL> and the balance, which computes the
wing area from Re itself (3 unknowns per design); the wing size and the lift are computed once after
it, on the converged Re.  With the wing geometry and the lift inside the loop (9 unknowns per design)
the solve cost 1.34x the bare numpy Newton on the same networks, against 1.13x for this loop (10^4
designs, further solves interleaved in one process on the loaded machine, 2026-12-21; the idle benchmark
is bench/results/sizing.json).
"""

import re
import warnings

import numpy as np
import openmdao.api as om
from openmdao.utils.om_warnings import OpenMDAOWarning

from .._openmdao_compat import BlockDiagonalDirectSolver, solver_system
from ..components.atmosphere import Atmosphere
from ..components.kinematic_inputs import declare_kinematics_option
from ..components.kinematics import K_CONVENTIONS, Kinematics
from ..components.lift_weight_balance import LiftWeightBalance
from ..components.mean_lift_coefficient import MeanLiftCoefficient
from ..components.surrogate_coefficients import DOMAIN_CHECK_MODES
from ..components.surrogate_domain_check import SurrogateDomainCheck
from ..components.tip_speed import TipSpeed
from ..components.wing_geometry import WingGeometry
from ..components.waveform_options import declare_waveform_options
from ..components.wing_lift import WingLift
from ..physics.atmosphere import PRESETS, check_preset
from ..physics.wing import refine_reynolds_guess
from ..surrogate.registry import DEFAULT_MODEL, KINEMATIC_INPUTS, MODELS
from ..variables import VARIABLES


class NamedFailureNewtonSolver(om.NewtonSolver):
    """NewtonSolver whose failure message names the nodes that did not converge: those whose
    residual of :attr:`STATE` is above :meth:`tolerance`, each described by :meth:`describe_node`
    (at most five, then a count).  Subclasses set ``STATE``, ``HEADER`` and ``describe_node``."""

    # keep the parent's name: N2's JavaScript looks every SOLVER up in a fixed style table, and an
    # unknown name breaks the whole page ("Cannot read properties of undefined (reading 'nl')", 3.45.1)
    SOLVER = "NL: Newton"
    STATE = None
    HEADER = "Nodes not converged"

    def tolerance(self):
        return 1e-8

    def node_values(self, system):
        """Values the node descriptions need, read once per failure."""
        return {}

    def describe_node(self, values, i, res):
        raise NotImplementedError

    def report_failure(self, msg):
        try:
            system = solver_system(self)
            res = np.abs(np.real(system.get_val(self.STATE, kind="residual")))
            bad = np.flatnonzero(~(res <= self.tolerance()))
            bad = bad if len(bad) else np.arange(len(res))
            values = self.node_values(system)
            nodes = "; ".join(self.describe_node(values, i, res) for i in bad[:5])
            more = f" and {len(bad) - 5} more" if len(bad) > 5 else ""
            msg = f"{msg} {self.HEADER}: {nodes}{more}."
        except Exception:      # the original message is still useful if the lookup fails
            pass
        super().report_failure(msg)


class SizingNewtonSolver(NamedFailureNewtonSolver):
    """NewtonSolver whose failure message names the designs (mass, AR, k) that did not converge."""

    STATE = "Re"
    HEADER = "Designs not converged"

    def tolerance(self):
        return max(self.options["atol"], 1e-8)

    def node_values(self, system):
        return {"mass": np.real(system.get_val("mass", units="kg")), "AR": np.real(system.get_val("aspect_ratio")),
                "k": np.real(system.get_val("reduced_frequency")), "Re": np.real(system.get_val("Re"))}

    def describe_node(self, v, i, res):
        return (f"node {i}: mass = {v['mass'][i] * 1e3:.6g} g, AR = {v['AR'][i]:g}, k = {v['k'][i]:g} "
                f"(last Re = {v['Re'][i]:.6g}, |2L/W - 1| = {res[i]:.3g})")


#: the start of the warning OpenMDAO (3.45.1, utils/relevance.py) issues at the final set-up of every
#: problem with design variables and responses, for each group whose nonlinear solver computes
#: gradients; the groups' paths follow, one a line
ATOMIC_GROUP_WARNING = ("The following groups have a nonlinear solver that computes gradients and will be "
                        "treated as atomic")
_NEWTON_LOOP_PATHS = set()          # pathnames of every LiftBalanceLoop set up in this process


def hide_expected_atomic_warning(pathname):
    """Hide OpenMDAO's "groups ... will be treated as atomic" warning when it names only our
    Newton-solved loops.

    The warning is expected for ``lift_balance`` (Newton must see the whole loop; treating it as
    atomic is what we want) and would print on every run and optimiser set-up.  One targeted
    ``ignore`` filter: category ``OpenMDAOWarning``, message = the warning's text followed by a list
    of paths that are all LiftBalanceLoop paths (``pathname`` and those of earlier set-ups).  The
    warning still shows when it names any other group (a user's own Newton-solved group), and every
    other warning is untouched.  Re-installed at each set-up (so it survives ``catch_warnings``
    blocks such as pytest's); it replaces its previous version, so the filter list does not grow.
    """
    if pathname:                    # a loop that is the model itself gets OpenMDAO's other, top-level warning
        _NEWTON_LOOP_PATHS.add(pathname)
    if not _NEWTON_LOOP_PATHS:
        return
    paths = "|".join(re.escape(p) for p in sorted(_NEWTON_LOOP_PATHS, key=len, reverse=True))
    head = re.escape(ATOMIC_GROUP_WARNING)
    pattern = rf"{head}[^\n]*\n(?:(?:{paths})\n)+\Z"
    warnings.filters[:] = [f for f in warnings.filters
                           if not (f[1] is not None and f[1].pattern.startswith(head) and f[2] is OpenMDAOWarning)]
    warnings.filterwarnings("ignore", message=pattern, category=OpenMDAOWarning)


def declare_sizing_options(options):
    """Declare the options HoverSizing shares with the groups that contain it (HoverVehicle)."""
    options.declare("num_nodes", default=1, types=int, lower=1, desc="number of designs")
    options.declare("atmosphere", default="mars-paper", values=PRESETS, desc="atmosphere preset")
    options.declare("k_convention", default="paper", values=K_CONVENTIONS,
                    desc="form of eq. 13: the paper's, or the consistent one")
    options.declare("surrogate", default="default", types=str,
                    desc=f"surrogate models (<CL>, C_P): a registered name ({', '.join(sorted(MODELS))}; "
                         f"{DEFAULT_MODEL!r} by default) or a model directory")
    options.declare("domain_check", default="raise", values=DOMAIN_CHECK_MODES,
                    desc="converged designs outside the surrogates' training domain: raise/warn/ignore")
    options.declare("maxiter", default=20, types=int, desc="Newton iteration limit of the sizing")


def kinematics_options(options):
    """The waveform options (kappa, delta, pitch_amplitude) and ``kinematics_inputs`` of a group, to pass
    on to a component or group that declares them."""
    return {k: options[k] for k in ("kappa", "delta", "pitch_amplitude", "kinematics_inputs")}


def kinematic_promotes(options):
    """The kinematic inputs to promote: pitch_amplitude and delta with ``kinematics_inputs``, else none."""
    return list(KINEMATIC_INPUTS) if options["kinematics_inputs"] else []


def set_kinematic_defaults(group, n):
    """With ``kinematics_inputs``: the variable table's defaults (the paper's 45 deg and 2) of the
    promoted inputs pitch_amplitude and delta."""
    if group.options["kinematics_inputs"]:
        for name in KINEMATIC_INPUTS:
            group.set_input_defaults(name, np.full(n, VARIABLES[name].default), units=VARIABLES[name].units)


class LiftBalanceLoop(om.Group):
    """The Newton-solved part of the sizing: Re -> <CL> -> balance residual (eq. 1 with the wing of
    eq. 10-12 at this Re)."""

    def initialize(self):
        self.options.declare("num_nodes", default=1, types=int, lower=1)
        self.options.declare("surrogate", default="default", types=str)
        self.options.declare("cl_guess", default=1.0, types=float)
        self.options.declare("maxiter", default=20, types=int)
        self.options.declare("k_convention", default="paper", values=K_CONVENTIONS,
                             desc="form of eq. 13 of reduced_frequency (mapped onto the <CL> network's)")
        self.options.declare("guess_steps", default=2, types=int, lower=0,
                             desc="fixed-point steps that refine the explicit Re guess with one <CL> "
                                  "ensemble member (0: the explicit guess with cl_guess only)")
        declare_waveform_options(self.options)
        declare_kinematics_option(self.options)

    def setup(self):
        hide_expected_atomic_warning(self.pathname)
        n = self.options["num_nodes"]
        self.add_subsystem("lift_coefficient",
                           MeanLiftCoefficient(num_nodes=n, surrogate=self.options["surrogate"],
                                               domain_check="ignore", k_convention=self.options["k_convention"],
                                               **kinematics_options(self.options)),
                           promotes_inputs=["aspect_ratio", "reduced_frequency", "Re"] + kinematic_promotes(self.options),
                           promotes_outputs=["CL", "CL_std"])
        self.add_subsystem("balance", LiftWeightBalance(num_nodes=n, cl_guess=self.options["cl_guess"]),
                           promotes=["*"])

        newton = self.nonlinear_solver = SizingNewtonSolver()
        # Run the explicit components after the guess and after every step: without it the first
        # residual uses the lift of the previous run (stale in a DOE or optimiser loop) and Newton can
        # jump to another root or diverge (seen: 1 kg/AR 2/k 0.6 then 1 g/AR 4/k 0.2 failed to converge).
        newton.options["solve_subsystems"] = True
        newton.options["max_sub_solves"] = 1000
        newton.options["maxiter"] = self.options["maxiter"]
        newton.options["atol"] = 1e-10                  # on 2L/W - 1: far below the paper's 1e-4
        newton.options["rtol"] = 1e-12
        newton.options["iprint"] = -1
        newton.options["err_on_non_converge"] = True
        # bounds on Re (lower=1e-3 on the state) keep it positive through every step
        newton.linesearch = om.BoundsEnforceLS(bound_enforcement="scalar", iprint=-1)
        # the assembled Jacobian is block-diagonal over designs (3 unknowns each: Re, CL, CL_std), factorised
        # block by block over all designs at once, ~10x cheaper than a sparse LU of the whole matrix at 10^4
        self.linear_solver = BlockDiagonalDirectSolver(assemble_jac=True)
        self.options["assembled_jac_type"] = "csc"

    def guess_nonlinear(self, inputs, outputs, residuals):
        """After the balance's explicit guess (eq. 1 with <CL> = cl_guess), refine Re by
        :func:`marsflap.physics.wing.refine_reynolds_guess` with one member of the <CL> ensemble: the
        Newton solve then starts within ~0.1 % of the root and needs 2 iterations instead of 4-5
        (bench/results/newton_iterations.json), each of which evaluates the whole ensemble."""
        steps = self.options["guess_steps"]
        # under complex step (check_partials/check_totals, method='cs') keep the explicit guess: the
        # imaginary part of the state converges one Newton step behind the real part, and a refined
        # guess lets Newton stop (real residual below atol) before it has (seen: 1e-7 in cs totals)
        if steps == 0 or self.under_complex_step:
            return
        names = ["aspect_ratio", "reduced_frequency"] + kinematic_promotes(self.options)
        values = {k: np.real(inputs[f"lift_coefficient.{k}"]) for k in names}
        if not all(np.all(np.isfinite(v)) for v in [*values.values(), outputs["Re"]]):
            return                          # the components' own checks name the bad input
        cl_model = self.lift_coefficient             # the subsystem (OpenMDAO attribute access)
        outputs["Re"] = refine_reynolds_guess(np.real(outputs["Re"]),
                                              lambda Re: cl_model.estimate("CL", {**values, "Re": Re}),
                                              self.options["cl_guess"], steps=steps)


class HoverSizing(om.Group):
    """Size a flapping-wing vehicle to hover (Pohly et al. 2021, section 2.4.2, steps 1-3).

    Inputs (promoted): ``mass`` (kg), ``aspect_ratio``, ``reduced_frequency``, ``mach_max`` (0.1),
    and ``altitude`` (m) for the presets that use it; with ``kinematics_inputs=True`` also
    ``pitch_amplitude`` (A of eq. 4, rad, default 45 deg) and ``delta`` (default 2), which feed a <CL>
    network that takes them (e.g. 'quasi-steady-kinematics', low fidelity) and are refused by a
    three-input one at any value but the paper's.  Without it the options ``pitch_amplitude`` and
    ``delta`` (the paper's by default) say which waveform the model is at.  Kinematics (eq. 13-14)
    does not depend on A or delta.  Outputs: ``Re``, ``CL``, ``CL_std``, ``c``,
    ``R``, ``S``, ``c_root``, ``R2``, ``lift`` (one wing), ``f``, ``Phi``, ``k_actual``, ``U_ref``,
    ``U_tip``, ``rho``, ``mu``, ``a``, ``g``, ``out_of_domain``.
    """

    def initialize(self):
        declare_sizing_options(self.options)
        self.options.declare("cl_guess", default=1.0, types=float, desc="<CL> of the initial Re guess")
        declare_waveform_options(self.options)
        declare_kinematics_option(self.options)

    def setup(self):
        check_preset(self.options["atmosphere"])
        n = self.options["num_nodes"]
        self.add_subsystem("atmosphere", Atmosphere(num_nodes=n, preset=self.options["atmosphere"]),
                           promotes=["*"])
        self.add_subsystem("tip_speed", TipSpeed(num_nodes=n), promotes=["*"])
        self.add_subsystem("lift_balance",
                           LiftBalanceLoop(num_nodes=n, surrogate=self.options["surrogate"],
                                           cl_guess=self.options["cl_guess"], maxiter=self.options["maxiter"],
                                           k_convention=self.options["k_convention"],
                                           **kinematics_options(self.options)),
                           promotes=["*"])
        self.add_subsystem("geometry", WingGeometry(num_nodes=n), promotes=["*"])
        self.add_subsystem("lift", WingLift(num_nodes=n), promotes=["*"])
        self.add_subsystem("kinematics", Kinematics(num_nodes=n, k_convention=self.options["k_convention"]),
                           promotes=["*"])
        self.add_subsystem("domain_check",
                           SurrogateDomainCheck(num_nodes=n, surrogate=self.options["surrogate"],
                                                mode=self.options["domain_check"],
                                                k_convention=self.options["k_convention"],
                                                **kinematics_options(self.options)),
                           promotes=["*"])
        for name in ("mass", "aspect_ratio", "reduced_frequency", "mach_max"):   # the variable table's defaults
            self.set_input_defaults(name, np.full(n, VARIABLES[name].default), units=VARIABLES[name].units)
        set_kinematic_defaults(self, n)
