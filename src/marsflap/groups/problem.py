"""Deprecated alias of :mod:`marsflap.problems` (the problem builder, a layer above the groups):
``runs/`` and ``bench/`` scripts still import it from here.  Import from :mod:`marsflap.problems`
or :mod:`marsflap.api` instead; this module goes when no script imports it."""

from ..problems import (INPUT_UNITS, MODELS, build_problem, newton_iterations, set_inputs,  # noqa: F401
                        solve_hover_vehicle, solve_problem)
