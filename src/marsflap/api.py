"""The names a marsflap problem script imports (re-exports only: each name lives in the module that
does its job).

    import openmdao.api as om
    from marsflap.api import HoverSizing

    prob = om.Problem()
    prob.model.add_subsystem("sizing", HoverSizing(num_nodes=1), promotes=["*"])
    prob.setup()
    prob.set_val("mass", 10.0, units="g")
    prob.run_model()
    print(prob.get_val("R", units="cm"), prob.get_val("f", units="Hz"))

Where each equation of Pohly et al. (2021) lives:

======  =====================================================  =========================================
eq.     what                                                   names
======  =====================================================  =========================================
1       lift-weight balance 2<L> = W (the Newton loop's        :class:`LiftWeightBalance` (state Re),
        residual; the paper iterates Re instead)               :class:`HoverSizing`, :class:`SizingNewtonSolver`
2       cycle mean over the first two periods                  ``surrogate='navier-stokes-first-two-periods'``;
                                                               the default model averages periods 2..n
3-4     flap and pitch waveforms phi(t), alpha(t)              ``physics.waveforms``; options kappa, delta,
                                                               pitch_amplitude, or (``kinematics_inputs``)
                                                               inputs delta, pitch_amplitude of
                                                               :class:`HoverSizing`, :class:`HoverVehicle`
5       incompressible Navier-Stokes equations                 :class:`NavierStokesVerification` (OpenFOAM)
6       <CL> = CL(AR, k, Re, A, M)                             :class:`MeanLiftCoefficient`,
                                                               :class:`NeuralNetSurrogate`
7       <CL> difference NS against network (%)                 :class:`NavierStokesVerification` (CL_diff_pct)
8       tip speed U_tip = 2 pi f Phi R = M_max a               :class:`TipSpeed` (with :class:`Atmosphere`)
9       reference speed U_ref = r2 U_tip                       :class:`TipSpeed`
10-11   chord c = mu Re/(rho U_ref), span R = c AR, S = c R    :class:`WingGeometry`
12      mean lift of one wing <L> = rho U_ref^2 S <CL>/2       :class:`WingLift`
13      flapping amplitude Phi = 1/(2 k AR)                    :class:`Kinematics`
14      frequency f = U_ref/(2 pi Phi R2)                      :class:`Kinematics`
15      inertial and aerodynamic power of each axis            :class:`FlappingPower`,
                                                               :class:`AeroPowerCoefficients`
16-17   positive part Xi of each power component               :class:`FlappingPower` (``power_model``)
18      total power P = P_phi + P_alpha                        :class:`FlappingPower`, :class:`HoverVehicle`
19      specific power P/m                                     :class:`FlappingPower`
20      harmonic inertial flap power (the scaling argument)    ``physics.inertial_power.harmonic_flap_power``
21      flight time t_f = S_b m_b eps/<P>, payload             :class:`BatteryEndurance`; solved for the
                                                               battery mass in :class:`BatterySizing`
                                                               (:class:`MissionSizing`)
======  =====================================================  =========================================

Every public variable (name, units, description, default, allowed range) is in one table,
:data:`VARIABLES` (:mod:`marsflap.variables`); a value outside its range raises
:class:`InputRangeError` (an ``om.AnalysisError`` and a ``ValueError``), checked once, where the value
enters the model.

Beyond the paper: :class:`LocalMach` (the cycle-maximum Mach number over the wing),
:class:`SurrogateDomainCheck` (the networks' training domain), :class:`AeroMomentHarmonics` (the
phase-resolved moments of eq. 16-18 per axis), :class:`MissionSizing` and :class:`MissionBudget`
(payload and flight time in, gross mass out) with their components :class:`WingMass`,
:class:`ActuatorLoads`, :class:`ActuatorMass`, :class:`BatterySizing`, :class:`StructureMass`,
:class:`MassBudget` and :class:`GrossMassBalance`, :func:`size_design` (size without writing a
Problem), :func:`solve_problem` and :func:`solve_hover_vehicle` (:mod:`marsflap.problems`, the one
problem builder), :class:`RecordingDOEDriver` (a DOE that records failed cases as failed) and
:class:`CasadiIpoptDriver` (IPOPT through casadi).
"""

from .components.actuator_loads import ActuatorLoads
from .components.actuator_mass import ActuatorMass
from .components.aero_moment_harmonics import AeroMomentHarmonics
from .components.aero_power_coefficients import AeroPowerCoefficients
from .components.atmosphere import Atmosphere
from .components.battery_endurance import BatteryEndurance
from .components.battery_sizing import BatterySizing
from .components.flapping_power import FlappingPower
from .components.gross_mass_balance import GrossMassBalance
from .components.kinematics import Kinematics
from .components.lift_weight_balance import LiftWeightBalance
from .components.local_mach import LocalMach
from .components.mass_budget import MassBudget
from .components.mean_lift_coefficient import MeanLiftCoefficient
from .components.navier_stokes_verification import NavierStokesVerification
from .components.surrogate_coefficients import SurrogateDomainWarning
from .components.surrogate_domain_check import SurrogateDomainCheck
from .components.structure_mass import StructureMass
from .components.tip_speed import TipSpeed
from .components.wing_geometry import WingGeometry
from .components.wing_lift import WingLift
from .components.wing_mass import WingMass
from .explore.doe import RecordingDOEDriver
from .explore.ipopt_driver import CasadiIpoptDriver
from .explore.sizing import SIZING_OUTPUTS, size_design, validate_design_inputs
from .groups.hover_sizing import HoverSizing, SizingNewtonSolver
from .groups.hover_vehicle import HoverVehicle, inertia_report, power_report
from .groups.mission_budget import InfeasibleMissionError, MissionBudget
from .groups.mission_sizing import MissionSizing
from .problems import newton_iterations, solve_hover_vehicle, solve_problem
from .physics.atmosphere import USES_ALTITUDE, check_preset
from .physics.local_mach import LOCAL_MACH_LIMIT_DEFAULT, check_local_mach_limit
from .physics.power import POWER_MODEL_DEFAULT, POWER_MODELS
from .surrogate.network import ModelFileError
from .surrogate.openmdao_model import NeuralNetSurrogate
from .variables import VARIABLES, InputRangeError

__all__ = [
    # components and groups
    "AeroPowerCoefficients", "AeroMomentHarmonics", "Atmosphere", "BatteryEndurance", "FlappingPower",
    "Kinematics", "LiftWeightBalance", "LocalMach", "MeanLiftCoefficient", "NavierStokesVerification",
    "SurrogateDomainCheck", "TipSpeed", "WingGeometry", "WingLift", "HoverSizing", "HoverVehicle",
    "MissionSizing", "MissionBudget", "NeuralNetSurrogate",
    # the mission components (the mass budget around HoverVehicle)
    "WingMass", "ActuatorLoads", "ActuatorMass", "BatterySizing", "StructureMass", "MassBudget",
    "GrossMassBalance",
    # solvers and drivers
    "SizingNewtonSolver", "RecordingDOEDriver", "CasadiIpoptDriver",
    # functions
    "size_design", "validate_design_inputs", "solve_problem", "solve_hover_vehicle", "newton_iterations",
    "power_report",
    "inertia_report", "check_preset", "check_local_mach_limit",
    # tables and defaults
    "VARIABLES", "SIZING_OUTPUTS", "USES_ALTITUDE", "LOCAL_MACH_LIMIT_DEFAULT", "POWER_MODEL_DEFAULT",
    "POWER_MODELS",
    # errors and warnings
    "InputRangeError", "InfeasibleMissionError", "ModelFileError", "SurrogateDomainWarning",
]
