"""Where the mesh of a case puts its cells: the background block, the nested refinement boxes and
the edge levels laid out in mean chords around the planform, the staircase planform of the wing,
and the cell count of the finished mesh (:func:`mesh_layout`), before any tool runs."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from marsflap.cfd.design import FlappingDesign
from marsflap.cfd.settings import REFINEMENTS, ResolutionLevel

#: number of nested refinement levels around the wing (each halves the cell size)
N_REFINE = 3


#: half-width (in mean chords, in-plane and normal to the wing) of the region each extra edge level
#: refines, around the leading edge and around the trailing-edge/tip outline.  0.25 c holds the
#: leading-edge shear layer and the forming LEV core and the tip- and trailing-edge vortices while
#: they form; 0.125 c the separating shear layers only.  Boxes are snapped outward to the grid of
#: the cells they refine, so the region is this half-width or up to one cell more.
EDGE_HALF_WIDTH = (0.25, 0.125)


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
