"""Write a complete OpenFOAM (v1912, OpenFOAM.com) case for a rigid flapping quarter-elliptic wing.

Set-up (after ``docs/openfoam.md``, measured on Debian's v1912):

* Frame: global x is the vertical (flap) axis, y the span (pitch) axis through the straight leading
  edge, z the stroke direction at t = 0.  The wing lies in the plane z = 0, root at the origin:
  0 <= y <= R, -c(y) <= x <= 0 with c(y) = c_root sqrt(1 - (y/R)^2) (Pohly et al. 2021, sec. 2.2).
  The leading edge is up, so the lift is the +x force.
* Mesh: a uniform background block (blockMesh), three nested refinement boxes laid out in mean
  chords around the planform (topoSet boxToCell + refineMesh, each halving the cell size), and the
  zero-thickness wing as the faces of the plane z = 0 inside the planform (a staircase at the finest
  cell size, strip chords chosen to keep the planform area) split by createBaffles into the wall
  patches ``wingUpper``/``wingLower``.  The domain is scaled with the span and the chord.
* Motion: the whole mesh moves as a rigid body (dynamicMotionSolverFvMesh, solidBody,
  tabulated6DoFMotion).  v1912 composes x = Rx(rx) Ry(ry) Rz(rz) x0, so the table holds
  (phi(t) - phi(0), alpha(t), 0) in degrees: flapping about the vertical x axis after pitching
  about the span axis, identity at t = 0 (a stroke centred at -Phi, equivalent by symmetry).
* Flow: laminar incompressible pimpleFoam, 1 outer / 2 pressure correctors, backward in time;
  far field U inletOutlet (inlet value 0), p fixedValue 0; wing U movingWallVelocity,
  p zeroGradient.  ``forces`` about the origin (on both rotation axes) writes the force and moment;
  ``Q`` and ``vorticity`` are written with the fields for the flow pictures.

Dictionaries are written with foamlib (``foamlib.FoamFile``), which writes v1912-readable files;
the motion table, a plain list without a header, is written directly.
"""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import fcntl
import json
import math
import os
import re
import shutil
import time
from pathlib import Path

import numpy as np

from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.processes import process_alive


def _foamlib():
    """foamlib.FoamFile, imported when a case is written (the 'foam' extra), so that marsflap and
    its CLI import without it."""
    try:
        from foamlib import FoamFile
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError("writing OpenFOAM cases needs foamlib: pip install 'marsflap[foam]'"
                          ) from exc
    return FoamFile

#: metadata file that identifies a case (design + settings); written last by :func:`write_case`
CASE_FILE = "marsflap_case.json"

#: lock file of a case directory: held (``fcntl.flock``) by the one process that writes or runs the
#: case, and holding that process's PID.  marsflap creates it first, before any other file, so it
#: also marks a directory whose writing was interrupted (no CASE_FILE yet) as marsflap's own.
LOCK_FILE = "marsflap.lock"

#: names marsflap creates in a case directory (the case, the mesh, the solver's output, the logs,
#: the status and results files).  Rewriting a case removes only these: anything else a user put
#: in the directory stays.
_OWNED_NAMES = re.compile(r"^(system|constant|0\.orig|postProcessing|dynamicCode|processor\d+|"
                          r"log\..+|marsflap_[a-z_]+\.json(\.tmp)?)$")


class CaseBusyError(RuntimeError):
    """Another process holds the case directory's lock (it is writing or running that case)."""

    def __init__(self, message, case_dir=None, pid=None):
        super().__init__(message)
        self.case_dir = case_dir
        self.pid = pid


def _pid_in(lock_path):
    try:
        text = Path(lock_path).read_text().strip()
        return int(text.split()[0]) if text else None
    except (OSError, ValueError, IndexError):
        return None


#: how long (s) a refused process waits for the lock's holder to have written its PID.  The holder
#: writes it microseconds after taking the lock; the bound only covers a holder descheduled in that
#: gap on a loaded machine, and is kept well under a second so a refusal stays prompt.
HOLDER_PID_WAIT = 0.5


def _try_lock(fh, path, case_dir):
    """Take the lock on ``fh`` without blocking, or raise CaseBusyError naming the holder's PID.

    The holder writes its PID only after ``flock`` succeeds, and empties the file just before it
    unlocks; a process killed while holding leaves its (dead) PID behind for the next holder to
    overwrite.  So a refused process can see an empty file or a dead PID for a moment: it waits,
    at most HOLDER_PID_WAIT, for a live PID, re-trying the lock on every look, so that a holder
    that has just let go is not reported at all."""
    deadline = time.monotonic() + HOLDER_PID_WAIT
    while True:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            return
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise
        pid = _pid_in(path)
        if pid is not None and not process_alive(pid):
            pid = None          # a dead holder's PID, left for the next holder to overwrite
        if pid is not None or time.monotonic() >= deadline:
            raise CaseBusyError(f"case {case_dir} is in use by another marsflap process "
                                f"(PID {pid if pid is not None else 'unknown'}, lock {path}): "
                                f"wait for it to finish or stop that process", str(case_dir), pid)
        time.sleep(0.005)


@contextlib.contextmanager
def case_lock(case_dir):
    """Hold the exclusive lock of ``case_dir`` (``fcntl.flock`` on its LOCK_FILE, which then holds
    this process's PID) for the duration of the block; CaseBusyError naming the directory and the
    holder's PID when another process holds it (:func:`_try_lock` waits briefly for a holder that
    has taken the lock but not yet written its PID).  The lock is released when the block ends or
    the process dies (also by SIGKILL), so a dead holder never blocks the next run.  Tools a run
    starts do not inherit the lock (``subprocess`` closes file descriptors)."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    path = case_dir / LOCK_FILE
    fh = open(path, "a+")
    try:
        _try_lock(fh, path, case_dir)
        fh.seek(0)
        fh.truncate()
        fh.write(f"{os.getpid()}\n")
        fh.flush()
        try:
            yield path
        finally:
            fh.seek(0)
            fh.truncate()
            fh.flush()
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)
    finally:
        fh.close()


def _clear_owned(case_dir):
    """Remove what marsflap wrote in ``case_dir`` (names matching _OWNED_NAMES), nothing else."""
    for p in Path(case_dir).iterdir():
        owned = _OWNED_NAMES.match(p.name) or (p.is_dir() and _is_number(p.name))  # time dirs
        if p.name == LOCK_FILE or not owned:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


def _is_number(name):
    try:
        float(name)
        return True
    except ValueError:
        return False


#: number of nested refinement levels around the wing (each halves the cell size)
N_REFINE = 3

#: local refinement options (``RunSettings.refinement``): how many further levels, each halving the
#: cell size, refine only thin regions around the wing's edges (leading edge, trailing edge, tip)
#: inside the finest box.  'uniform' (none) is every case run before this option existed.
REFINEMENTS = {"uniform": 0, "edges": 1, "edges2": 2}
#: domain decompositions of decomposeParDict: 'simple' (the default: a box split) or 'scotch' (graph)
DECOMPOSITIONS = ("simple", "scotch")
#: the solver settings of RunSettings and their defaults (left out of the identity when default)
SOLVER_DEFAULTS = {"p_tolerance": 1e-6, "p_rel_tol": 0.05, "n_correctors": 2, "decomposition": "simple"}

#: half-width (in mean chords, in-plane and normal to the wing) of the region each extra edge level
#: refines, around the leading edge and around the trailing-edge/tip outline.  0.25 c holds the
#: leading-edge shear layer and the forming LEV core and the tip- and trailing-edge vortices while
#: they form; 0.125 c the separating shear layers only.  Boxes are snapped outward to the grid of
#: the cells they refine, so the region is this half-width or up to one cell more.
EDGE_HALF_WIDTH = (0.25, 0.125)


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
        short = {"p_tolerance": "ptol", "p_rel_tol": "prel", "n_correctors": "ncorr", "decomposition": ""}
        return "".join(f"_{short[n]}{getattr(self, n):g}" if n != "decomposition" else f"_{self.decomposition}"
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


# ------------------------------------------------------------------------------------------
# mesh layout
# ------------------------------------------------------------------------------------------
@dataclasses.dataclass
class MeshLayout:
    h: float                  #: finest cell size (m)
    h0: float                 #: background cell size (m)
    domain: tuple             #: ((x0, y0, z0), (x1, y1, z1)) (m)
    n_cells: tuple            #: background cells per direction
    boxes: list               #: refinement boxes, coarse to fine, each ((x0,y0,z0),(x1,y1,z1))
    strips: list              #: wing staircase: (y0, y1, chord) per spanwise strip of width h
    meshed_area: float        #: area of the staircase planform (m^2)
    #: edge refinement: per extra level (coarse to fine) the boxes whose cells it refines
    edge_boxes: list = dataclasses.field(default_factory=list)
    h_min: float = 0.0        #: smallest cell size (m): h / 2**len(edge_boxes)
    #: cells each extra edge level refines (each becomes 8), counted on the grid (edge_refinement)
    edge_refined: list = dataclasses.field(default_factory=list)
    cells: int = 0            #: cell count of the finished mesh (cell_count)
    wing_faces_per_side: int = 0   #: faces of each wing patch after the edge levels
    #: leading-edge x of each strip (a multiple of h): empty for a straight leading edge at x = 0
    #: (the quarter ellipse); a planform with its pitch axis behind the leading edge sets it
    strip_x_le: list = dataclasses.field(default_factory=list)


def _snap_out(value, step, direction):
    """Round ``value`` away from the wing to a multiple of ``step``."""
    return (math.floor(value / step) if direction < 0 else math.ceil(value / step)) * step


def mesh_layout(design: FlappingDesign, level: ResolutionLevel,
                refinement: str = "uniform", domain_scale: float = 1.0) -> MeshLayout:
    """Background block and refinement boxes, laid out in mean chords c around the planform.

    Margins around the wing's bounding box [-c_root, 0] x [0, R] x [0, 0]: finest box 0.5 c, then
    1.5 c, 3.5 c; the domain 8 c or 2 R, whichever is larger, times ``domain_scale``.  Every bound is a multiple of the
    background cell size, so that x = 0, y = 0, z = 0 are grid planes at every level.
    ``refinement`` (REFINEMENTS) adds the edge levels of :func:`edge_boxes` inside the finest box.
    """
    if refinement not in REFINEMENTS:
        raise ValueError(f"refinement = {refinement!r} is unknown; allowed: {', '.join(REFINEMENTS)}")
    c, R, c_root = design.c, design.R, design.c_root
    h = c / level.cells_per_chord
    h0 = h * 2 ** N_REFINE
    if design.planform is None:     # the quarter ellipse: exactly as every earlier case
        wing_lo = np.array([-c_root, 0.0, 0.0])
        wing_hi = np.array([0.0, R, 0.0])
    else:
        if refinement != "uniform":
            raise ValueError(f"refinement = {refinement!r} supports the quarter-elliptic planform only "
                             f"(its edge boxes follow the straight leading edge and the ellipse); "
                             f"planform {design.planform.name!r} allows 'uniform' only")
        x_lo, x_hi = design.chord_extent
        wing_lo = np.array([x_lo, 0.0, 0.0])
        wing_hi = np.array([x_hi, R, 0.0])

    def box(margin, step):
        lo = [_snap_out(v - margin, step, -1) for v in wing_lo]
        hi = [_snap_out(v + margin, step, +1) for v in wing_hi]
        return tuple(lo), tuple(hi)

    dom = box(domain_scale * max(8.0 * c, 2.0 * R), h0)
    n_cells = tuple(int(round((dom[1][i] - dom[0][i]) / h0)) for i in range(3))
    # refinement boxes, snapped to the cell size of the level they sit in
    boxes = [box(3.5 * c, h0), box(1.5 * c, h0 / 2), box(0.5 * c, h0 / 4)]

    # staircase planform: strips of width h; n cells per strip so that n h = strip-mean chord
    n_strips = int(round(R / h))
    strips, area, x_le = [], 0.0, []
    edges = np.linspace(0.0, n_strips * h, n_strips + 1)
    a = design.pitch_axis_fraction
    for y0, y1 in zip(edges[:-1], edges[1:]):
        eta = np.linspace(min(y0, R), min(y1, R), 41) / R
        if design.planform is None:
            chord_mean = c_root * np.trapezoid(np.sqrt(np.clip(1.0 - eta ** 2, 0.0, None)),
                                               eta * R) / h if y1 <= R + 1e-12 else 0.0
        else:       # the planform's chord distribution (its pitch axis a chord behind the LE)
            chord_mean = (np.trapezoid(design.chord(eta), eta * R) / h if y1 <= R + 1e-12 else 0.0)
        n = int(round(chord_mean / h))
        if n > 0:
            strips.append((float(y0), float(y1), n * h))
            area += n * h * h
            if design.planform is not None:
                x_le.append(float(round(a * n) * h))
    n_edge = REFINEMENTS[refinement]
    e_boxes = [edge_boxes(design, EDGE_HALF_WIDTH[i] * c, h / 2 ** i) for i in range(n_edge)]
    layout = MeshLayout(h=h, h0=h0, domain=dom, n_cells=n_cells, boxes=boxes, strips=strips,
                        meshed_area=area, edge_boxes=e_boxes, h_min=h / 2 ** n_edge,
                        strip_x_le=x_le)
    layout.edge_refined, layout.wing_faces_per_side = edge_refinement(layout)
    layout.cells = cell_count(layout)
    return layout


def edge_boxes(design: FlappingDesign, half_width, step):
    """Boxes covering the cells within ``half_width`` (Chebyshev distance, in the wing plane and
    normal to it) of the wing's edges: one box along the straight leading edge x = 0 (root to tip)
    and boxes centred on points of the trailing-edge/tip outline x = -c_root cos(t), y = R sin(t)
    (the quarter ellipse of Pohly et al. 2021, sec. 2.2) no farther apart than ``half_width``
    along it, so that their union is a tube around the outline.  Bounds are snapped outward to
    multiples of ``step`` (the size of the cells the level refines), so that no cell centre lies on
    a bound and the selection (boxToCell: cell centre inside a box) is exact.

    The whole mesh moves rigidly with the wing, pitch included (tabulated6DoFMotion), so the edges
    are fixed in the mesh frame: no swept volume of the pitching wing needs covering.
    """
    d = float(half_width)
    c_root, R = design.c_root, design.R

    def snapped(lo, hi):
        return (tuple(_snap_out(v, step, -1) for v in lo), tuple(_snap_out(v, step, +1) for v in hi))

    out = [snapped((-d, -d, -d), (d, R + d, d))]            # leading edge, root to tip
    t = np.linspace(0.0, 0.5 * math.pi, 2001)
    x, y = -c_root * np.cos(t), R * np.sin(t)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    n = int(math.ceil(s[-1] / d)) + 1
    for si in np.linspace(0.0, s[-1], n):
        xi, yi = np.interp(si, s, x), np.interp(si, s, y)
        out.append(snapped((xi - d, yi - d, -d), (xi + d, yi + d, d)))
    return out


def _in_boxes(points, boxes):
    inside = np.zeros(len(points), dtype=bool)
    for lo, hi in boxes:
        inside |= np.all((points >= np.array(lo)) & (points <= np.array(hi)), axis=1)
    return inside


def _grid_centres(lo, hi, step):
    axes = [np.arange(a + 0.5 * step, b, step) for a, b in zip(lo, hi)]
    return np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)


def edge_refinement(layout: MeshLayout):
    """(cells refined by each edge level, faces per wing side), counted on the grid as topoSet
    (boxToCell: cell centre inside a box) and refineMesh (a refined hexahedron becomes 8, its faces
    4 each) do it.  Level 1 refines cells of size h of the finest box, level i+1 the children of
    level i's cells that it selects; a wing face (a face of the staircase, plane z = 0) is split
    with the cells on both sides of it (the boxes are symmetric in z)."""
    h = layout.h
    cells = _grid_centres(*layout.boxes[-1], h)
    x_le = layout.strip_x_le or [0.0] * len(layout.strips)
    faces = np.array([[xl - (j + 0.5) * h, y0 + 0.5 * h, 0.0]
                      for (y0, _, chord), xl in zip(layout.strips, x_le)
                      for j in range(int(round(chord / h)))]).reshape(-1, 3)
    refined, size = [], h
    offsets = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * 0.25
    f_off = np.array([[i, j, 0] for i in (-1, 1) for j in (-1, 1)]) * 0.25
    for boxes in layout.edge_boxes:
        sel = _in_boxes(cells, boxes)
        refined.append(int(sel.sum()))
        # a wing face splits when the cell above it (centre z = +size/2) is refined
        fsel = _in_boxes(faces + [0.0, 0.0, 0.5 * size], boxes)
        faces = np.concatenate([faces[~fsel]] + [faces[fsel] + o * size for o in f_off])
        cells = (cells[sel][:, None, :] + offsets[None] * size).reshape(-1, 3)
        size /= 2
    return refined, len(faces)


def cell_count(layout: MeshLayout):
    """Cells of the finished mesh: the background block, 7 more for every cell each nested box and
    each edge level refines (a hexahedron split into 8); the baffles add none.  Every box bound is
    a grid plane of the cells it refines, so a box of size L refines prod(L / step) cells."""
    n = int(np.prod(layout.n_cells))
    step = layout.h0
    for lo, hi in layout.boxes:
        n += 7 * int(np.prod([round((b - a) / step) for a, b in zip(lo, hi)]))
        step /= 2
    return n + 7 * sum(layout.edge_refined)


# ------------------------------------------------------------------------------------------
# writers
# ------------------------------------------------------------------------------------------
def _header(obj, cls="dictionary", location=None):
    h = {"version": 2.0, "format": "ascii", "class": cls, "object": obj}
    if location:
        h["location"] = location
    return h


def write_dict(path, obj, content, cls="dictionary"):
    """Write one OpenFOAM dictionary with foamlib (header first, then the entries)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists():
        path.unlink()
    f = _foamlib()(path)
    with f:
        f["FoamFile"] = _header(obj, cls)
        for k, v in content.items():
            f[k] = v


def motion_table(design: FlappingDesign, settings: RunSettings):
    """Rows (t, phi - phi(0), alpha) in (s, deg, deg) sampled over the run plus one period."""
    kin = design.kinematics
    periods = max(settings.n_periods, settings.extend_to or 0) + 1
    n = settings.table_samples_per_period * periods
    t = np.linspace(0.0, periods * kin.period, n + 1)
    phi, _, alpha, _ = kin.angles(t)
    return t, np.degrees(phi - kin.phi0()), np.degrees(alpha)


def write_motion_table(path, t, rx_deg, ry_deg):
    """tabulated6DoFMotion table: N ( (t ((tx ty tz) (rx ry rz))) ... )."""
    lines = [f"{len(t)}", "("]
    lines += [f"({ti:.10e} ((0 0 0) ({a:.10f} {b:.10f} 0)))" for ti, a, b in zip(t, rx_deg, ry_deg)]
    lines.append(")")
    Path(path).write_text("\n".join(lines) + "\n")


def _block_mesh(layout: MeshLayout):
    (x0, y0, z0), (x1, y1, z1) = layout.domain
    verts = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
             [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]]
    faces = [[0, 4, 7, 3], [1, 2, 6, 5], [0, 1, 5, 4], [3, 7, 6, 2], [0, 3, 2, 1], [4, 5, 6, 7]]
    return {
        "scale": 1.0,
        "vertices": np.array(verts, dtype=float),
        "blocks": ["hex", list(range(8)), list(layout.n_cells), "simpleGrading", [1, 1, 1]],
        "edges": [],
        "boundary": [("farField", {"type": "patch", "faces": faces})],
        "mergePatchPairs": [],
    }


def _fv_schemes():
    return {
        "ddtSchemes": {"default": "backward"},
        "gradSchemes": {"default": ("Gauss", "linear")},
        "divSchemes": {"default": "none",
                       "div(phi,U)": ("Gauss", "linearUpwind", "grad(U)"),
                       "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear")},
        "laplacianSchemes": {"default": ("Gauss", "linear", "limited", "corrected", 0.5)},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": ("limited", "corrected", 0.5)},
    }


def _fv_solution(settings=None):
    settings = settings or RunSettings()
    return {
        "solvers": {
            "p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": settings.p_tolerance,
                  "relTol": settings.p_rel_tol},
            "pFinal": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": settings.p_tolerance,
                       "relTol": 0.0},
            '"(U|UFinal)"': {"solver": "smoothSolver", "smoother": "symGaussSeidel",
                             "tolerance": 1e-7, "relTol": 0.0},
        },
        "PIMPLE": {"nOuterCorrectors": 1, "nCorrectors": int(settings.n_correctors), "nNonOrthogonalCorrectors": 0,
                   "correctPhi": False, "checkMeshCourantNo": False,
                   "moveMeshOuterCorrectors": False},
    }


def _control_dict(design: FlappingDesign, settings: RunSettings, layout: MeshLayout):
    T = design.period
    end = settings.n_periods * T
    if settings.steps_per_period is not None:
        dt = T / settings.steps_per_period
        step = {"deltaT": dt, "adjustTimeStep": False}
    else:
        # first step: the wing starts from rest; a small, Courant-safe step
        u_max = 2.0 * math.pi * design.f * design.R * 4.0
        step = {"deltaT": min(T / 2000.0, 0.1 * settings.max_courant * (layout.h_min or layout.h)
                              / max(u_max, 1e-30)),
                "adjustTimeStep": True, "maxCo": settings.max_courant, "maxDeltaT": T / 50.0}
    functions = {
        "forces": {"type": "forces", "libs": ['"libforces.so"'],
                   "patches": ["wingUpper", "wingLower"], "rho": "rhoInf",
                   "rhoInf": design.rho, "CofR": [0, 0, 0], "writeControl": "timeStep",
                   "writeInterval": 1, "log": False},
    }
    if settings.write_fields:
        functions["Q"] = {"type": "Q", "libs": ['"libfieldFunctionObjects.so"'],
                          "writeControl": "writeTime", "log": False}
        functions["vorticity"] = {"type": "vorticity", "libs": ['"libfieldFunctionObjects.so"'],
                                  "writeControl": "writeTime", "log": False}
    d = {
        "application": "pimpleFoam",
        "startFrom": "startTime", "startTime": 0, "stopAt": "endTime", "endTime": end,
        **step,
        "writeControl": "adjustableRunTime" if settings.steps_per_period is None else "runTime",
        # an extendable run must write at every period end to restart from it
        "writeInterval": (T * settings.write_fraction if settings.write_fields
                          else T if settings.extend_to else end),
        "purgeWrite": 0, "writeFormat": "ascii", "writePrecision": 8,
        "writeCompression": False, "timeFormat": "general", "timePrecision": 10,
        "runTimeModifiable": False,
        "functions": functions,
    }
    return d


def _fields():
    FoamFile = _foamlib()
    # foamlib writes field values as "uniform <value>" itself
    far_u = {"type": "inletOutlet", "inletValue": [0.0, 0.0, 0.0], "value": [0.0, 0.0, 0.0]}
    U = {"dimensions": FoamFile.DimensionSet(length=1, time=-1), "internalField": [0.0, 0.0, 0.0],
         "boundaryField": {"farField": far_u,
                           '"wing.*"': {"type": "movingWallVelocity", "value": [0.0, 0.0, 0.0]}}}
    p = {"dimensions": FoamFile.DimensionSet(length=2, time=-2), "internalField": 0.0,
         "boundaryField": {"farField": {"type": "fixedValue", "value": 0.0},
                           '"wing.*"': {"type": "zeroGradient"}}}
    return U, p


def write_case(design: FlappingDesign, case_dir, settings: RunSettings | None = None,
               n_procs: int = 1, overwrite: bool = False):
    """Write the case for ``design`` into ``case_dir``; return the case metadata.

    Raises ValueError (naming variable, value, range and the case directory) for designs outside
    what the mesh generator supports.  An existing case with the same identity is left alone (it
    may hold finished results); a different one is refused unless ``overwrite``.
    """
    settings = settings or RunSettings()
    settings.check()
    case_dir = Path(case_dir)
    try:
        design.check_supported()
    except ValueError as exc:
        raise ValueError(f"design not supported by the mesh generator (case {case_dir}): {exc}") from None
    if not (isinstance(n_procs, (int, np.integer)) and 1 <= n_procs <= 64):
        raise ValueError(f"n_procs = {n_procs!r} is outside the allowed range [1, 64]")

    level = LEVELS[settings.level]
    layout = mesh_layout(design, level, settings.refinement, settings.domain_scale)
    meta = {
        "marsflap_case_version": 1,
        "design": design.to_dict(),
        "settings": settings.to_dict(),
        "identity": design.key(settings.identity()),
        "n_procs": int(n_procs),
        "layout": {"h": layout.h, "h0": layout.h0, "domain": layout.domain,
                   "background_cells": layout.n_cells, "boxes": layout.boxes,
                   "meshed_area": layout.meshed_area, "design_area": design.S,
                   "n_strips": len(layout.strips)},
    }
    if layout.edge_boxes:         # uniform cases keep their metadata exactly as before
        meta["layout"].update(edge_levels=len(layout.edge_boxes), h_min=layout.h_min,
                              edge_boxes=layout.edge_boxes, edge_refined=layout.edge_refined,
                              predicted_cells=layout.cells,
                              wing_faces_per_side=layout.wing_faces_per_side)
    meta_path = case_dir / CASE_FILE
    if meta_path.exists():
        old = read_case_meta(case_dir)
        if old.get("identity") == meta["identity"] and not overwrite:
            return old
        if not overwrite:
            raise FileExistsError(f"case directory {case_dir} holds a different case "
                                  f"(identity {old.get('identity')} != {meta['identity']}); "
                                  f"choose another directory or pass overwrite=True")
    elif case_dir.exists():
        if not case_dir.is_dir():
            raise FileExistsError(f"{case_dir} exists and is not a directory: refusing to write "
                                  f"a case there")
        if any(case_dir.iterdir()) and not (case_dir / LOCK_FILE).exists():
            # never delete (or write into) a directory marsflap did not create
            raise FileExistsError(f"{case_dir} is not empty and is not a marsflap case (no "
                                  f"{CASE_FILE}): refusing to write a case into it; choose a "
                                  f"new or empty directory")
    with case_lock(case_dir):
        # a marsflap case (another identity, overwrite) or an interrupted write: remove only what
        # marsflap wrote
        _clear_owned(case_dir)
        _write_case_files(design, case_dir, settings, n_procs, layout, meta)
    return meta


def _write_case_files(design, case_dir, settings, n_procs, layout, meta):
    meta_path = case_dir / CASE_FILE
    (case_dir / "system").mkdir(parents=True)
    (case_dir / "constant").mkdir()

    sysd, const = case_dir / "system", case_dir / "constant"
    write_dict(sysd / "blockMeshDict", "blockMeshDict", _block_mesh(layout))
    for i, (lo, hi) in enumerate(layout.boxes, start=1):
        write_dict(sysd / f"topoSetDict.refine{i}", "topoSetDict", {"actions": [
            {"name": f"refine{i}", "type": "cellSet", "action": "new", "source": "boxToCell",
             "box": (list(lo), list(hi))}]})
        write_dict(sysd / f"refineMeshDict.refine{i}", "refineMeshDict", {
            "set": f"refine{i}", "coordinateSystem": "global",
            "globalCoeffs": {"tan1": [1, 0, 0], "tan2": [0, 1, 0]},
            "directions": ["tan1", "tan2", "normal"], "useHexTopology": True,
            "geometricCut": False, "writeMesh": False})
    for i, boxes in enumerate(layout.edge_boxes, start=N_REFINE + 1):
        write_dict(sysd / f"topoSetDict.refine{i}", "topoSetDict", {"actions": [
            {"name": f"refine{i}", "type": "cellSet", "action": "new", "source": "boxToCell",
             "boxes": [list(corner) for lo, hi in boxes for corner in (lo, hi)]}]})
        write_dict(sysd / f"refineMeshDict.refine{i}", "refineMeshDict", {
            "set": f"refine{i}", "coordinateSystem": "global",
            "globalCoeffs": {"tan1": [1, 0, 0], "tan2": [0, 1, 0]},
            "directions": ["tan1", "tan2", "normal"], "useHexTopology": True,
            "geometricCut": False, "writeMesh": False})
    # a quarter of the smallest wing face: refined faces' centres lie half of one from the strips'
    # bounds (h_min is h for uniform meshes: their files stay as they were)
    eps = 0.25 * (layout.h_min or layout.h)
    # boxToFace reads a flat list of corner pairs: ((min) (max) (min) (max) ...)
    if layout.strip_x_le:       # a planform with its leading edge ahead of the span axis
        boxes = [corner for (y0, y1, chord), xl in zip(layout.strips, layout.strip_x_le)
                 for corner in ([xl - chord + eps, y0 + eps, -eps], [xl - eps, y1 - eps, eps])]
    else:
        boxes = [corner for y0, y1, chord in layout.strips
                 for corner in ([-chord + eps, y0 + eps, -eps], [-eps, y1 - eps, eps])]
    write_dict(sysd / "topoSetDict.wing", "topoSetDict", {"actions": [
        {"name": "wingFaces", "type": "faceSet", "action": "new", "source": "boxToFace",
         "boxes": boxes},
        {"name": "wingZone", "type": "faceZoneSet", "action": "new", "source": "setToFaceZone",
         "faceSet": "wingFaces"}]})
    write_dict(sysd / "createBafflesDict", "createBafflesDict", {
        "internalFacesOnly": True,
        "baffles": {"wing": {"type": "faceZone", "zoneName": "wingZone", "patches": {
            "master": {"name": "wingUpper", "type": "wall"},
            "slave": {"name": "wingLower", "type": "wall"}}}}})
    decompose = {"numberOfSubdomains": int(n_procs), "method": settings.decomposition}
    if settings.decomposition == "simple":
        decompose["simpleCoeffs"] = {"n": _simple_split(n_procs, layout.n_cells), "delta": 0.001}
    write_dict(sysd / "decomposeParDict", "decomposeParDict", decompose)
    write_dict(sysd / "controlDict", "controlDict", _control_dict(design, settings, layout))
    write_dict(sysd / "fvSchemes", "fvSchemes", _fv_schemes())
    write_dict(sysd / "fvSolution", "fvSolution", _fv_solution(settings))

    t, rx, ry = motion_table(design, settings)
    write_motion_table(const / "motion.dat", t, rx, ry)
    write_dict(const / "dynamicMeshDict", "dynamicMeshDict", {
        "dynamicFvMesh": "dynamicMotionSolverFvMesh",
        "motionSolverLibs": ['"libfvMotionSolvers.so"'],
        "motionSolver": "solidBody",
        "solidBodyCoeffs": {"solidBodyMotionFunction": "tabulated6DoFMotion",
                            "tabulated6DoFMotionCoeffs": {
                                "CofG": [0, 0, 0],
                                "timeDataFileName": '"<constant>/motion.dat"'}}})
    FoamFile = _foamlib()
    write_dict(const / "transportProperties", "transportProperties", {
        "transportModel": "Newtonian",
        "nu": FoamFile.Dimensioned(design.nu, FoamFile.DimensionSet(length=2, time=-1), "nu")})
    write_dict(const / "turbulenceProperties", "turbulenceProperties",
               {"simulationType": "laminar"})
    U, p = _fields()
    write_dict(case_dir / "0.orig" / "U", "U", U, cls="volVectorField")
    write_dict(case_dir / "0.orig" / "p", "p", p, cls="volScalarField")
    # metadata last: a case directory without it is incomplete and is rewritten
    write_json_atomic(meta_path, meta)


def _simple_split(n_procs, n_cells):
    """Split n_procs along the longest directions (simple decomposition)."""
    n = [1, 1, 1]
    remaining = int(n_procs)
    p = 2
    factors = []
    while remaining > 1:
        while remaining % p == 0:
            factors.append(p)
            remaining //= p
        p += 1
    for fct in sorted(factors, reverse=True):
        i = int(np.argmax([n_cells[j] / n[j] for j in range(3)]))
        n[i] *= fct
    return n


def read_case_meta(case_dir):
    """The metadata of a written case, or a FileNotFoundError naming the directory (a ValueError
    naming the file when it is not valid JSON)."""
    path = Path(case_dir) / CASE_FILE
    if not path.exists():
        raise FileNotFoundError(f"{case_dir} is not a marsflap case (no {CASE_FILE}); "
                                f"write it first (marsflap ns write or write_case)")
    return read_json(path)


def read_json(path):
    """A JSON file marsflap wrote; ValueError naming the file when it is not valid JSON.  NaN
    tokens are still read: files written before marsflap wrote strict JSON hold them (a case
    written without a mass, a one-period run), and they must stay readable."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except ValueError as exc:
        raise ValueError(f"{path} is not valid JSON ({exc})") from None


def _finite_or_fail(obj, path, where=""):
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"{where or 'a value'} = {obj} is not finite: refusing to write it to "
                         f"{path} (JSON has no NaN; store null and say why)")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite_or_fail(v, path, f"{where}.{k}" if where else str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _finite_or_fail(v, path, f"{where}[{i}]")


def json_text(data, path="<json>"):
    """``data`` as strict JSON (numpy scalars as numbers, tuples as lists); ValueError naming
    ``path`` and the entry when a value is NaN or infinite (standard JSON has no NaN)."""
    def default(o):
        return o.tolist() if hasattr(o, "tolist") else float(o)
    try:
        return json.dumps(data, indent=1, default=default, allow_nan=False)
    except ValueError:
        _finite_or_fail(json.loads(json.dumps(data, default=default)), path)
        raise


def write_json_atomic(path, data):
    """Write ``data`` as strict JSON (:func:`json_text`) via a temporary file and a rename."""
    path = Path(path)
    text = json_text(data, path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)
