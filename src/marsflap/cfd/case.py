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

The settings are :mod:`.settings`', the mesh layout :mod:`.mesh_layout`'s, the dictionaries and the
motion table :mod:`.dictionaries`' and the lock :mod:`.locks`'.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np

from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.dictionaries import (_block_mesh, _control_dict, _fields, _foamlib, _fv_schemes,
                                       _fv_solution, _simple_split, motion_table, write_dict,
                                       write_motion_table)
from marsflap.cfd.json_files import read_json, write_json_atomic
from marsflap.cfd.locks import LOCK_FILE, case_lock
from marsflap.cfd.mesh_layout import N_REFINE, mesh_layout
from marsflap.cfd.settings import LEVELS, RunSettings

#: metadata file that identifies a case (design + settings); written last by :func:`write_case`
CASE_FILE = "marsflap_case.json"


#: names marsflap creates in a case directory (the case, the mesh, the solver's output, the logs,
#: the status and results files).  Rewriting a case removes only these: anything else a user put
#: in the directory stays.
_OWNED_NAMES = re.compile(r"^(system|constant|0\.orig|postProcessing|dynamicCode|processor\d+|"
                          r"log\..+|marsflap_[a-z_]+\.json(\.tmp)?)$")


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
    write_dict(sysd / "fvSchemes", "fvSchemes", _fv_schemes(settings))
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


def read_case_meta(case_dir):
    """The metadata of a written case, or a FileNotFoundError naming the directory (a ValueError
    naming the file when it is not valid JSON)."""
    path = Path(case_dir) / CASE_FILE
    if not path.exists():
        raise FileNotFoundError(f"{case_dir} is not a marsflap case (no {CASE_FILE}); "
                                f"write it first (marsflap ns write or write_case)")
    return read_json(path)
