"""Design-space exploration of the hover vehicle: DOEs recorded with OpenMDAO's SqliteRecorder and
read back with CaseReader (:mod:`.doe`), gradient-based design and its brute-force check
(:mod:`.optimise`, :mod:`.ipopt_driver`), mission sizing (:mod:`.mission`).
Navier-Stokes batches run through :mod:`marsflap.campaign.batch`."""

from .doe import (FAMILY_OUTPUTS, family_cases, read_doe, run_doe, solve_vectorised, vehicle_problem)

__all__ = ["FAMILY_OUTPUTS", "family_cases", "read_doe", "run_doe", "solve_vectorised", "vehicle_problem"]
