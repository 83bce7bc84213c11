"""The numerical settings of a case (:class:`RunSettings`: resolution level, periods, time step,
refinement, solver settings, domain size) and the identity they give it; the resolution levels
(:data:`LEVELS`)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

#: local refinement options (``RunSettings.refinement``): how many further levels, each halving the
#: cell size, refine only thin regions around the wing's edges (leading edge, trailing edge, tip)
#: inside the finest box.  'uniform' (none) is every case run before this option existed.
REFINEMENTS = {"uniform": 0, "edges": 1, "edges2": 2}
#: domain decompositions of decomposeParDict: 'simple' (the default: a box split) or 'scotch' (graph)
DECOMPOSITIONS = ("simple", "scotch")
#: the solver settings of RunSettings and their defaults (left out of the identity when default)
SOLVER_DEFAULTS = {"p_tolerance": 1e-6, "p_rel_tol": 0.05, "n_correctors": 2, "decomposition": "simple",
                   "n_outer_correctors": 1, "schemes": "marsflap"}
#: discretisation schemes (``RunSettings.schemes``): 'marsflap' (Gauss linear gradients,
#: linearUpwind convection, limited-corrected Laplacian) or 'li-nabawy', the schemes of Li & Nabawy
#: (2022)'s case template (lhooz/threeD_insectWings templates/case_template/backGround/system/
#: fvSchemes: cellLimited Gauss linear 1 gradients, limitedLinearV 1 convection, corrected Laplacian)
SCHEMES = ("marsflap", "li-nabawy")


@dataclasses.dataclass(frozen=True)
class ResolutionLevel:
    """A mesh level named like Table A1 of Pohly et al. (2021): cells per mean chord at the wing."""

    name: str
    cells_per_chord: float   #: c / h at the finest refinement level (-)


#: Levels of this mesh generator (cells per mean chord, ratio ~1.3 between levels).  The paper's
#: Table A1 uses 10/15/23/34 cells per chord (ratio 1.5) on body-fitted grids at Re = 10 000; these
#: Cartesian levels are scaled to what a shared 2-core machine can run in the time it had (see
#: runs/results/resolution_study/).  'tiny' is for tests only; 'extra-fine' was not run.
LEVELS = {
    "tiny": ResolutionLevel("tiny", 4.0),
    "coarse": ResolutionLevel("coarse", 6.0),
    "medium": ResolutionLevel("medium", 8.0),
    "baseline": ResolutionLevel("baseline", 10.0),
    "fine": ResolutionLevel("fine", 13.0),
    "extra-fine": ResolutionLevel("extra-fine", 17.0),
}


@dataclasses.dataclass(frozen=True)
class RunSettings:
    """Numerical settings of a case.  Exactly one of ``max_courant`` (adjustable time step) and
    ``steps_per_period`` (fixed time step T/N) is used: ``steps_per_period`` wins when given."""

    #: defaults from runs/results/resolution_study/: 'medium' is the coarsest level within 2 % of
    #: the next finer; after 4 periods the last period's <CL> changes by < 1 % from the one before
    level: str = "medium"
    n_periods: int = 4
    max_courant: float = 1.0
    steps_per_period: int | None = None
    table_samples_per_period: int = 400
    #: extend the run one period at a time, up to this many periods, until the last period's <CL>
    #: changes by less than ``cycle_tolerance`` from the one before (None: exactly n_periods)
    extend_to: int | None = None
    cycle_tolerance: float = 0.01
    write_fields: bool = True     #: write U, p, Q, vorticity at the end of every period
    write_fraction: float = 1.0   #: field write interval in periods (0.25: every quarter period)
    #: 'uniform' (the nested boxes only), 'edges' or 'edges2': one or two further levels around the
    #: leading edge, trailing edge and tip (REFINEMENTS, EDGE_HALF_WIDTH); part of the identity
    #: only when not 'uniform', so every earlier case keeps its name
    refinement: str = "uniform"
    #: pressure solver (GAMG) absolute tolerance and relative tolerance of the non-final correctors,
    #: PISO pressure correctors per time step, and the domain decomposition ('simple' or 'scotch'):
    #: the throughput settings of issue 13, item 2; part of the identity only when not the defaults
    #: (SOLVER_DEFAULTS), so every earlier case keeps its name
    p_tolerance: float = 1e-6
    p_rel_tol: float = 0.05
    n_correctors: int = 2
    decomposition: str = "simple"
    #: PIMPLE outer correctors per time step (1: PISO mode; Li & Nabawy 2022 use up to 10 with
    #: residual control) and the discretisation schemes (SCHEMES): the set-up differences of the
    #: issue 19 validation; part of the identity only when not the defaults
    n_outer_correctors: int = 1
    schemes: str = "marsflap"
    #: far-field distance as a multiple of the default (8 c or 2 R beyond the wing's bounding box,
    #: whichever is larger; the background cell size is kept, so the cell count grows with it):
    #: the domain-size sensitivity of issue 19; part of the identity only when not 1, so every
    #: earlier case keeps its name
    domain_scale: float = 1.0

    def check(self):
        if self.level not in LEVELS:
            raise ValueError(f"resolution level {self.level!r} is unknown; allowed: "
                             f"{', '.join(LEVELS)}")
        if self.refinement not in REFINEMENTS:
            raise ValueError(f"refinement = {self.refinement!r} is unknown; allowed: "
                             f"{', '.join(REFINEMENTS)}")
        if not 1e-10 <= self.p_tolerance <= 1e-3:
            raise ValueError(f"p_tolerance = {self.p_tolerance!r} is outside the allowed range [1e-10, 1e-3]")
        if not 0.0 <= self.p_rel_tol < 1.0:
            raise ValueError(f"p_rel_tol = {self.p_rel_tol!r} is outside the allowed range [0, 1)")
        if not (isinstance(self.n_correctors, (int, np.integer)) and 1 <= self.n_correctors <= 5):
            raise ValueError(f"n_correctors = {self.n_correctors!r} is outside the allowed range [1, 5]")
        if not (isinstance(self.n_outer_correctors, (int, np.integer)) and 1 <= self.n_outer_correctors <= 20):
            raise ValueError(f"n_outer_correctors = {self.n_outer_correctors!r} is outside the allowed range [1, 20]")
        if self.schemes not in SCHEMES:
            raise ValueError(f"schemes = {self.schemes!r} is unknown; allowed: {', '.join(SCHEMES)}")
        if not 1.0 <= self.domain_scale <= 8.0:
            raise ValueError(f"domain_scale = {self.domain_scale!r} is outside the allowed range [1, 8]")
        if self.decomposition not in DECOMPOSITIONS:
            raise ValueError(f"decomposition = {self.decomposition!r} is unknown; allowed: "
                             f"{', '.join(DECOMPOSITIONS)}")
        if not (isinstance(self.n_periods, (int, np.integer)) and 1 <= self.n_periods <= 50):
            raise ValueError(f"n_periods = {self.n_periods!r} is outside the allowed range [1, 50]")
        if self.extend_to is not None:
            if not (isinstance(self.extend_to, (int, np.integer))
                    and self.n_periods <= self.extend_to <= 50 and self.n_periods >= 2):
                raise ValueError(f"extend_to = {self.extend_to!r} must be an integer in "
                                 f"[n_periods, 50] with n_periods >= 2")
            if not 0.0 < self.cycle_tolerance < 1.0:
                raise ValueError(f"cycle_tolerance = {self.cycle_tolerance:g} is outside the "
                                 f"allowed range (0, 1)")
        if self.steps_per_period is None:
            if not 0.05 <= self.max_courant <= 20.0:
                raise ValueError(f"max_courant = {self.max_courant:g} is outside the allowed "
                                 f"range [0.05, 20]")
        elif not 20 <= self.steps_per_period <= 20000:
            raise ValueError(f"steps_per_period = {self.steps_per_period} is outside the allowed "
                             f"range [20, 20000]")

    def to_dict(self):
        return dataclasses.asdict(self)

    def identity(self):
        """The settings that change the result (and so the case directory name)."""
        d = self.to_dict()
        d.pop("write_fields")
        d.pop("write_fraction")
        if d["extend_to"] is None:      # keeps the identity of fixed-length runs unchanged
            d.pop("extend_to")
            d.pop("cycle_tolerance")
        if d["steps_per_period"] is not None:
            d.pop("max_courant")
        if d["refinement"] == "uniform":  # keeps the identity of every earlier case unchanged
            d.pop("refinement")
        if d["domain_scale"] == 1.0:
            d.pop("domain_scale")
        for name, default in SOLVER_DEFAULTS.items():
            if d[name] == default:
                d.pop(name)
        return d

    def solver_suffix(self):
        """'' for the default solver settings, else e.g. '_ptol1e-05_ncorr1_scotch' (record names)."""
        short = {"p_tolerance": "ptol", "p_rel_tol": "prel", "n_correctors": "ncorr", "n_outer_correctors": "nouter"}
        return "".join(f"_{short[n]}{getattr(self, n):g}" if n in short else f"_{getattr(self, n)}"
                       for n, default in SOLVER_DEFAULTS.items() if getattr(self, n) != default)


def recorded_level(summary_path):
    """The ``chosen_level`` a resolution study recorded in its ``summary.json`` (the run scripts
    read runs/results/resolution_study/), or :class:`RunSettings`' default when there is none."""
    p = Path(summary_path)
    if p.exists():
        level = json.loads(p.read_text()).get("chosen_level")
        if level:
            if level not in LEVELS:
                raise ValueError(f"{p}: chosen_level {level!r} is unknown; allowed: {', '.join(LEVELS)}")
            return level
    return RunSettings().level
