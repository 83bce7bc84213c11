"""Navier-Stokes verification of a sized design with OpenFOAM (v1912): case writing
(:mod:`.case`), running (:mod:`.runner`), reading back (:mod:`.reader`) and the shell commands
(:mod:`.cli`).  See docs/openfoam.md for installing OpenFOAM and pointing marsflap at it."""

from marsflap.cfd.case import write_case
from marsflap.cfd.design import FlappingDesign, design_from_sizing
from marsflap.cfd.integrity import check_results, finished_results
from marsflap.cfd.locks import CaseBusyError
from marsflap.cfd.openfoam_env import OpenFOAMNotFoundError, openfoam_available
from marsflap.cfd.runner import case_state, run_case
from marsflap.cfd.settings import LEVELS, RunSettings
from marsflap.cfd.status import CaseFailedError, CaseInterruptedError
from marsflap.cfd.wing_kinematics import InsectKinematics, PaperKinematics, RevolvingKinematics

__all__ = ["LEVELS", "RunSettings", "write_case", "FlappingDesign", "PaperKinematics",
           "RevolvingKinematics", "InsectKinematics", "design_from_sizing", "CaseFailedError",
           "OpenFOAMNotFoundError", "finished_results", "openfoam_available", "run_case",
           "CaseBusyError", "CaseInterruptedError", "case_state", "check_results"]
