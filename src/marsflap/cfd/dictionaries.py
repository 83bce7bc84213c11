"""The OpenFOAM dictionaries of a case (mesh, refinement, solver, schemes, fields, decomposition),
written with foamlib (``foamlib.FoamFile``, which writes v1912-readable files), and its motion
table, a plain list without a header written directly."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.mesh_layout import MeshLayout
from marsflap.cfd.settings import RunSettings

def _foamlib():
    """foamlib.FoamFile, imported when a case is written (the 'foam' extra), so that marsflap and
    its CLI import without it."""
    try:
        from foamlib import FoamFile
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError("writing OpenFOAM cases needs foamlib: pip install 'marsflap[foam]'"
                          ) from exc
    return FoamFile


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


def _fv_schemes(settings=None):
    """fvSchemes of ``settings.schemes`` (settings.SCHEMES; 'li-nabawy': their case template's)."""
    settings = settings or RunSettings()
    if settings.schemes == "li-nabawy":
        return {
            "ddtSchemes": {"default": "backward"},
            "gradSchemes": {"default": ("cellLimited", "Gauss", "linear", 1.0)},
            "divSchemes": {"default": "none",
                           "div(phi,U)": ("Gauss", "limitedLinearV", 1.0),
                           "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear")},
            "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
            "interpolationSchemes": {"default": "linear"},
            "snGradSchemes": {"default": "corrected"},
        }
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
        "PIMPLE": {"nOuterCorrectors": int(settings.n_outer_correctors),
                   "nCorrectors": int(settings.n_correctors), "nNonOrthogonalCorrectors": 0,
                   "correctPhi": False, "checkMeshCourantNo": False,
                   "moveMeshOuterCorrectors": False,
                   # outer loop left once U and p are converged, as Li & Nabawy's template
                   **({"residualControl": {"U": {"tolerance": 1e-5, "relTol": 0},
                                           "p": {"tolerance": 1e-5, "relTol": 0}}}
                      if settings.n_outer_correctors > 1 else {})},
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
