"""Part outlines from CAD files: DXF (ezdxf) and SVG (svgelements), flattened conservatively, in real units.

:func:`read_outline` finds the closed outlines in a file (DXF: LWPOLYLINE and
POLYLINE with bulges, CIRCLE, closed ELLIPSE and SPLINE, chains of LINE, ARC,
open polylines, elliptic arcs and splines; SVG: paths, polygons, rects,
circles, ellipses, closed polylines), picks the part (the one outermost
outline, or the one named by ``layer``/``id``), takes the closed outlines
inside it as its holes, converts everything to the scenario's length unit and
returns an :class:`Outline`.

Which way the flattening errs
-----------------------------
Curves are flattened with the chord tolerance ``tol`` as described in
:mod:`planner.cad.curves`: the true region ``S`` lies between an *inner*
polygon and an *outer* polygon, both within ``tol`` of ``S``'s boundary.

* **The polygon the planner pushes is the outer one** (``Outline.polygon``,
  holes ignored). Everything that must contain the part then does: the
  occupancy and clearance checks (the circumradius about the CM is never
  under-reported), the swept regions, and the support region of the push
  distances — a support region containing the true footprint gives a COR
  locus containing the true one (paper, section 1.2: "any support
  distribution on the square could also be a support distribution on the
  disk"), so the maximum push distance (eq. 4 integrated) is never
  under-reported.
* **Fence contact uses the convex hull.** The true hull lies between the
  hulls of the inner and outer polygons. Where they coincide
  (``Outline.hull_exact``: straight hull edges, curves only inside
  concavities, e.g. inner fillets) the outer polygon's hull *is* the true
  hull, and the fence's orientation map, its contact heights and the
  first-contact travel are exact. Where a curve lies on the hull, the outer
  polygon's facets there are tangent to it (or, for Bézier pieces, within
  ``tol``): the fence mechanics then hold for that polygon and only
  approximately for the curve (a facet stands for a continuum of contact
  points, and first contact may come up to ``tol/sin α`` of travel later).
  This is not rounded into a guarantee: :meth:`Outline.assumptions` states
  it, and the plan lists it as an assumption.
* **The centre of mass** (the default ``cm``) is the centroid of the true
  area *with its holes*, from exact integrals over the curves
  (:meth:`planner.cad.curves.Loop.moments`), not from either polygon.
* Holes are ignored for pushing: the support region is the outer exterior,
  which contains the true footprint.

Units
-----
DXF: ``$INSUNITS``. SVG: the root's ``width``/``height`` in an absolute unit
(mm, cm, in, pt, pc, Q) together with its ``viewBox`` (a file in px or
without units is ambiguous: tools disagree on the size of a pixel). A file
without units needs ``file_units`` (the unit of its coordinates: DXF
drawing units, SVG user units). The result is in ``units``; SVG's y axis,
which points down, is flipped so that the part frame is counter-clockwise.

Examples
--------
>>> import ezdxf, tempfile, pathlib
>>> doc = ezdxf.new(); doc.units = 4                           # $INSUNITS 4: millimetres
>>> _ = doc.modelspace().add_lwpolyline([(0, 0), (40, 0), (40, 20), (0, 20)], close=True)
>>> p = pathlib.Path(tempfile.mkdtemp()) / "plate.dxf"; doc.saveas(p)
>>> o = read_outline(p, units="cm")
>>> o.polygon.bounds, o.centroid, o.area
((0.0, 0.0, 4.0, 2.0), (2.0, 1.0), 8.0)
"""
from __future__ import annotations

import importlib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.validation import explain_validity

from primitives.errors import InputError

from .curves import Bezier, EllipticArc, Loop, Segment, bulge_arc
from .units import DXF_UNITS, MM_PER_UNIT, length_unit

__all__ = ["Outline", "read_outline", "scenario_outline", "require_cad", "CAD_EXTRA_HINT",
           "DEFAULT_RELATIVE_TOLERANCE"]

CAD_EXTRA_HINT = "pip install 'sensorless[cad]'"
#: default chord tolerance, relative to the diagonal of the part's bounding box
DEFAULT_RELATIVE_TOLERANCE = 1e-3
_SNAP = 1e-6        # endpoints closer than this (relative to the drawing's extent) are joined


def require_cad(module: str, what: str, field: str = "part.outline"):
    """Import ``module`` (ezdxf, svgelements) or raise an InputError naming the ``cad`` extra."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise InputError(field, f"{what} needs the optional 'cad' extra ({module} is not installed): "
                                f"{CAD_EXTRA_HINT}") from None


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class Outline:
    """A part outline read from a CAD file, in the scenario's units, in the file's frame (y up).

    Attributes
    ----------
    polygon : shapely Polygon
        The **outer** flattening of the exterior (contains the true outline, within ``tolerance`` of
        it): the polygon the planner pushes. Holes are not in it.
    inner : shapely Polygon
        The inner flattening of the exterior (inside the true outline, within ``tolerance`` of it).
    holes : tuple of Polygon
        The holes, flattened by chords (for drawing; they do not enter the mechanics).
    area : float
        The true area, holes subtracted (exact integrals over the curves).
    centroid : (float, float)
        Centroid of that area: the default centre of mass.
    exterior_area : float
        The true area inside the exterior, holes included.
    tolerance : float
        The chord tolerance, in ``units``.
    units, file_units : str
        The unit of every length here, and the unit of the file's coordinates.
    scale : float
        ``units`` per file unit.
    source, selected : str
        The file, and which outline of it is the part.
    n_curved : int
        Curved pieces (arcs, ellipses, Bézier curves, splines) of the exterior.
    hull_exact : bool
        True when the hulls of the inner and outer flattenings coincide: the outer polygon's hull is then
        the true hull (fence contact exact).
    hull_gap : float
        Hausdorff distance between those two hulls (0 when exact, at most twice ``tolerance``).
    ignored : tuple of str
        What in the file was not used (open chains, outlines inside holes).
    """

    polygon: Polygon
    inner: Polygon
    holes: tuple[Polygon, ...]
    area: float
    centroid: tuple[float, float]
    exterior_area: float
    tolerance: float
    units: str
    file_units: str
    scale: float
    source: str
    selected: str
    n_curved: int = 0
    hull_exact: bool = True
    hull_gap: float = 0.0
    ignored: tuple[str, ...] = field(default_factory=tuple)

    def notes(self, cm_given: bool = False) -> list[str]:
        """What the output says about the outline: source, units, flattening, holes, CM."""
        out = [f"part outline from {Path(self.source).name} ({self.selected}); file units {self.file_units}"
               + (f", converted to {self.units} (×{self.scale:g})" if self.scale != 1.0 else f" = {self.units}")]
        fl = f"{self.n_curved} curved piece(s) flattened outward within {self.tolerance:.3g} {self.units}"
        if self.n_curved:
            fl += (" (the pushed polygon contains the true outline); convex hull exact" if self.hull_exact
                   else f" (the pushed polygon contains the true outline); curves on the convex hull, "
                        f"hulls of the inner and outer flattenings up to {self.hull_gap:.3g} {self.units} apart")
        out.append(fl)
        if self.holes:
            out.append(f"{len(self.holes)} hole(s) ignored for pushing (the support region is the whole exterior)"
                       + ("" if cm_given else "; the centre of mass is the centroid of the true area with its holes"))
        if not cm_given:
            out.append(f"area {self.area:.6g} {self.units}²; centre of mass ({self.centroid[0]:.6g}, "
                       f"{self.centroid[1]:.6g}) {self.units} in the file's frame")
        out.extend(self.ignored)
        return out

    def assumptions(self) -> list[str]:
        """Conditions the plan's fence steps rest on beyond the file (empty when the hull is exact)."""
        if self.hull_exact:
            return []
        return [f"part outline: curved pieces lie on the convex hull; fence contact is computed on their outward "
                f"flattening (facets within {self.tolerance:.3g} {self.units}, hulls of the inner and outer "
                f"flattenings up to {self.hull_gap:.3g} {self.units} apart): fence orientations, push distances and "
                f"travel hold for that polygon, not exactly for the curved outline"]

    def to_dict(self, cm=None) -> dict:
        """A JSON-able record (holes in the part frame, CM at the origin, when ``cm`` is given)."""
        cx, cy = (0.0, 0.0) if cm is None else (float(cm[0]), float(cm[1]))

        def ring(p):
            return [[float(x) - cx, float(y) - cy] for x, y in list(p.exterior.coords)[:-1]]

        return {
            "file": str(self.source), "selected": self.selected, "file_units": self.file_units,
            "units": self.units, "scale": self.scale, "chord_tolerance": self.tolerance,
            "flattening": "outer (contains the true outline)", "curved_pieces": self.n_curved,
            "hull_exact": self.hull_exact, "hull_gap": self.hull_gap,
            "area": self.area, "exterior_area": self.exterior_area,
            "centroid": [self.centroid[0] - cx, self.centroid[1] - cy],
            "holes": [ring(h) for h in self.holes],
            "notes": self.notes(cm_given=cm is not None and (abs(cm[0] - self.centroid[0]) > 0
                                                              or abs(cm[1] - self.centroid[1]) > 0)),
            "assumptions": self.assumptions(),
        }


# --------------------------------------------------------------------------- tagged loops
@dataclass(frozen=True)
class _Found:
    """What a reader found: closed loops (with layer names and ids), open-chain count, the coordinates' unit."""

    loops: list                  # list of (Loop, layers: frozenset[str], ids: frozenset[str])
    open_chains: list             # the layer names of each open chain
    unit: str | None             # the unit the file states, None when it does not
    unit_note: str               # how the unit was found (or why not)
    flip_y: bool = False
    layers: tuple[str, ...] = ()
    scale_mm: tuple[float, float] | None = None  # mm per coordinate (x, y), when it is not one ``unit``


def _chain(pieces: list, snap: float):
    """Join open pieces (each tagged ``(piece, layer, id)``) into closed loops by their end points.

    Returns ``(loops, layers of each open chain)``; end points closer than ``snap`` are joined by a bridging segment
    (the pieces themselves are not moved)."""
    if not pieces:
        return [], []
    ends = np.array([[p.start, p.end] for p, _, _ in pieces]).reshape(-1, 2)
    node = -np.ones(len(ends), dtype=int)
    n_nodes = 0
    from scipy.spatial import cKDTree

    tree = cKDTree(ends)
    for i in range(len(ends)):
        if node[i] >= 0:
            continue
        group = [j for j in tree.query_ball_point(ends[i], snap) if node[j] < 0]
        node[group] = n_nodes
        n_nodes += 1
    adj: dict[int, list[tuple[int, int]]] = {}
    for k in range(len(pieces)):
        a, b = node[2 * k], node[2 * k + 1]
        adj.setdefault(a, []).append((k, 0))
        adj.setdefault(b, []).append((k, 1))
    used = [False] * len(pieces)
    loops, n_open = [], []
    for k0 in range(len(pieces)):
        if used[k0]:
            continue
        # collect the component
        comp, stack = set(), [k0]
        while stack:
            k = stack.pop()
            if k in comp:
                continue
            comp.add(k)
            for nd in (node[2 * k], node[2 * k + 1]):
                stack.extend(kk for kk, _ in adj[nd] if kk not in comp)
        for k in comp:
            used[k] = True
        nodes = {node[2 * k] for k in comp} | {node[2 * k + 1] for k in comp}
        if any(len(adj[nd]) != 2 for nd in nodes):
            n_open.append(frozenset(pieces[k][1] for k in comp))
            continue
        # walk the cycle
        seq, k, at = [], k0, node[2 * k0 + 1]
        piece = pieces[k0][0]
        seq.append(piece)
        visited = {k0}
        while True:
            nxt = [(kk, side) for kk, side in adj[at] if kk not in visited]
            if not nxt:
                break
            kk, side = nxt[0]
            p = pieces[kk][0]
            p = p if side == 0 else p.reversed()
            seq.append(p)
            visited.add(kk)
            at = node[2 * kk + (1 if side == 0 else 0)]
        out = []
        for i, p in enumerate(seq):
            out.append(p)
            q = seq[(i + 1) % len(seq)]
            if float(np.hypot(*(p.end - q.start))) > 1e-6 * snap:   # more than rounding apart: bridge
                out.append(Segment(tuple(p.end), tuple(q.start)))
        layers = frozenset(pieces[k][1] for k in comp)
        ids = frozenset(pieces[k][2] for k in comp)
        loops.append((Loop(tuple(out), "chain of " + ", ".join(sorted({type(pieces[k][0]).__name__ for k in comp}))
                           + f" ({len(comp)} entities)"), layers, ids))
    return loops, n_open


def _closed(pieces) -> bool:
    return len(pieces) > 0 and float(np.hypot(*(pieces[0].start - pieces[-1].end))) == 0.0


# --------------------------------------------------------------------------- DXF
def _ocs_affine(e, field):
    """2-D affine map (A, b) from an entity's OCS to the WCS, for entities parallel to the XY plane."""
    ex = e.dxf.get("extrusion", (0.0, 0.0, 1.0))
    ez = tuple(float(v) for v in ex)
    if abs(ez[0]) > 1e-9 or abs(ez[1]) > 1e-9:
        raise InputError(field, f"{e.dxftype()} #{e.dxf.handle} is not parallel to the XY plane (extrusion {ez})")
    if ez[2] > 0:
        return np.eye(2), np.zeros(2)
    ocs = e.ocs()
    o = np.array(ocs.to_wcs((0.0, 0.0, 0.0)))[:2]
    ax = np.array(ocs.to_wcs((1.0, 0.0, 0.0)))[:2] - o
    ay = np.array(ocs.to_wcs((0.0, 1.0, 0.0)))[:2] - o
    return np.column_stack([ax, ay]), o


def _bulge_pieces(pts, closed):
    """Pieces of a 2-D polyline given as (x, y, bulge) rows (OCS)."""
    out = []
    n = len(pts)
    m = n if closed else n - 1
    for i in range(m):
        x0, y0, b = pts[i]
        x1, y1, _ = pts[(i + 1) % n]
        p = bulge_arc((x0, y0), (x1, y1), float(b))
        if p is not None:
            out.append(p)
    return out


def _arc_sweep(start_deg: float, end_deg: float) -> tuple[float, float]:
    a0 = math.radians(start_deg)
    a1 = math.radians(end_deg)
    while a1 <= a0:
        a1 += 2 * math.pi
    return a0, a1


def _dxf_entity(e, field):  # noqa: C901 - one branch per DXF entity type
    """``(pieces, closed)`` of one modelspace entity in WCS (x, y), or None when it is not an outline."""
    t = e.dxftype()
    if t == "LWPOLYLINE":
        pts = [tuple(map(float, p)) for p in e.get_points("xyb")]
        closed = bool(e.closed)
        pieces = _bulge_pieces(pts, closed)
        A, b = _ocs_affine(e, field)
        pieces = [p.transformed(A, b) for p in pieces]
        return pieces, closed or _closed(pieces)
    if t == "POLYLINE":
        if not (e.is_2d_polyline or e.is_3d_polyline):
            return None
        pts = [(float(v.dxf.location.x), float(v.dxf.location.y), float(v.dxf.get("bulge", 0.0)) if e.is_2d_polyline
                else 0.0) for v in e.vertices]
        if e.is_3d_polyline:
            zs = [float(v.dxf.location.z) for v in e.vertices]
            if zs and max(zs) - min(zs) > 1e-9 * (1 + max(abs(z) for z in zs)):
                raise InputError(field, f"POLYLINE #{e.dxf.handle} is not planar")
        closed = bool(e.is_closed)
        pieces = _bulge_pieces(pts, closed)
        if e.is_2d_polyline:
            A, b = _ocs_affine(e, field)
            pieces = [p.transformed(A, b) for p in pieces]
        return pieces, closed or _closed(pieces)
    if t == "LINE":
        s, en = e.dxf.start, e.dxf.end
        return [Segment((float(s.x), float(s.y)), (float(en.x), float(en.y)))], False
    if t in ("ARC", "CIRCLE"):
        c = e.dxf.center
        r = float(e.dxf.radius)
        a0, a1 = (0.0, 2 * math.pi) if t == "CIRCLE" else _arc_sweep(e.dxf.start_angle, e.dxf.end_angle)
        A, b = _ocs_affine(e, field)
        p = EllipticArc((float(c.x), float(c.y)), (r, 0.0), (0.0, r), a0, a1).transformed(A, b)
        return [p], t == "CIRCLE"
    if t == "ELLIPSE":
        c, maj, mnr = e.dxf.center, e.dxf.major_axis, e.minor_axis
        if abs(float(maj.z)) > 1e-9 * (1 + abs(float(maj.x)) + abs(float(maj.y))) or abs(float(mnr.z)) > 1e-9 * (
                1 + abs(float(mnr.x)) + abs(float(mnr.y))):
            raise InputError(field, f"ELLIPSE #{e.dxf.handle} is not parallel to the XY plane")
        t0, t1 = float(e.dxf.start_param), float(e.dxf.end_param)
        full = abs((t1 - t0) % (2 * math.pi)) < 1e-12 or abs(abs(t1 - t0) - 2 * math.pi) < 1e-12
        if full:
            t1 = t0 + 2 * math.pi
        while t1 <= t0:
            t1 += 2 * math.pi
        p = EllipticArc((float(c.x), float(c.y)), (float(maj.x), float(maj.y)), (float(mnr.x), float(mnr.y)), t0, t1)
        return [p], full
    if t == "SPLINE":
        bs = e.construction_tool()
        if bs.is_rational:
            raise InputError(field, f"SPLINE #{e.dxf.handle} is rational (has weights); convert it to a polyline "
                                    "or a non-rational spline")
        pieces = []
        for ctrl in bs.bezier_decomposition():
            zs = [float(v.z) for v in ctrl]
            if max(zs) - min(zs) > 1e-9 * (1 + max(abs(z) for z in zs)):
                raise InputError(field, f"SPLINE #{e.dxf.handle} is not planar")
            pieces.append(Bezier(tuple((float(v.x), float(v.y)) for v in ctrl)))
        return pieces, bool(e.closed) or _closed(pieces)
    return None


def _read_dxf(path: Path, field: str) -> _Found:
    ezdxf = require_cad("ezdxf", "reading a DXF outline", field)
    try:
        doc = ezdxf.readfile(str(path))
    except OSError as exc:
        raise InputError(field, f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    except ezdxf.DXFError as exc:
        raise InputError(field, f"{str(path)!r} is not a valid DXF file ({exc})") from None
    code = int(doc.header.get("$INSUNITS", 0) or 0)
    unit = DXF_UNITS.get(code)
    note = f"$INSUNITS = {code}" + (f" ({unit})" if unit else " (unitless)" if code == 0 else " (not a part's unit)")
    closed, open_pieces, skipped = [], [], {}
    for e in doc.modelspace():
        got = _dxf_entity(e, field)
        if got is None:
            skipped[e.dxftype()] = skipped.get(e.dxftype(), 0) + 1
            continue
        pieces, is_closed = got
        if not pieces:
            continue
        layer, handle = str(e.dxf.layer), str(e.dxf.handle)
        if is_closed:
            closed.append((Loop(tuple(pieces), f"{e.dxftype()} #{handle} on layer {layer}"),
                           frozenset([layer]), frozenset([handle])))
        else:
            open_pieces.extend((p, layer, handle) for p in pieces)
    ext = _extent([lp for lp, _, _ in closed] + [Loop((p,)) for p, _, _ in open_pieces])
    chains, n_open = _chain(open_pieces, _SNAP * ext)
    layers = tuple(sorted({str(layer.dxf.name) for layer in doc.layers}))
    found = _Found(closed + chains, n_open, unit, note, False, layers)
    if "INSERT" in skipped and not found.loops:
        raise InputError(field, f"no closed outline in the modelspace of {str(path)!r} ({skipped['INSERT']} block "
                                "reference(s) INSERT are not read: explode them)")
    return found


def _extent(loops) -> float:
    pts = [lp.extent() for lp in loops if lp.pieces]
    if not pts:
        return 1.0
    p = np.vstack(pts)
    return float(np.hypot(*(p.max(axis=0) - p.min(axis=0)))) or 1.0


# --------------------------------------------------------------------------- SVG
_ABS_UNITS = {"mm", "cm", "in", "pt", "pc", "q"}
_LEN = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*([a-zA-Z%]*)\s*$")


def _svg_length_unit(value) -> str | None:
    if value is None:
        return None
    m = _LEN.match(str(value))
    if not m:
        return None
    u = m.group(2).lower()
    return u if u in _ABS_UNITS else None


def _svg_arc(seg, se):
    """An svgelements Arc as ``c + u cos θ + v sin θ`` (u, v from its transformed radius points)."""
    c = np.array(seg.center, dtype=float)
    u = np.array(seg.prx, dtype=float) - c
    v = np.array(seg.pry, dtype=float) - c
    M = np.column_stack([u, v])
    start, end = np.array(seg.start, dtype=float), np.array(seg.end, dtype=float)
    if abs(np.linalg.det(M)) <= 1e-18 * (1 + float(np.sum(M * M))):
        return Segment(tuple(start), tuple(end))
    cs = np.linalg.solve(M, start - c)
    t0 = math.atan2(cs[1], cs[0])
    t1 = t0 + float(seg.sweep)
    arc = EllipticArc(tuple(c), tuple(u), tuple(v), t0, t1)
    scale = 1.0 + float(np.hypot(*u)) + float(np.hypot(*v))
    if float(np.hypot(*(arc.end - end))) > 1e-7 * scale:
        raise InputError("part.outline", f"cannot follow an SVG arc from {start.tolist()} to {end.tolist()}")
    return arc


def _svg_subpaths(shape, se, snap_rel=_SNAP):
    """``(closed loops as piece lists, number of open subpaths)`` of one svgelements shape (transformed)."""
    path = se.Path(shape)
    path.reify()
    loops, n_open = [], 0
    cur, closed = [], False

    def flush():
        nonlocal n_open
        if cur:
            if closed or _closed(cur):
                loops.append(list(cur))
            else:
                n_open += 1

    for seg in path.segments():
        if isinstance(seg, se.Move):
            flush()
            cur, closed = [], False
            continue
        if isinstance(seg, se.Close):
            if cur and float(np.hypot(*(cur[-1].end - cur[0].start))) > 0.0:
                cur.append(Segment(tuple(cur[-1].end), tuple(cur[0].start)))
            closed = True
            flush()
            cur, closed = [], False
            continue
        s0 = np.array(seg.start, dtype=float)
        s1 = np.array(seg.end, dtype=float)
        if isinstance(seg, se.Line):
            p = Segment(tuple(s0), tuple(s1))
        elif isinstance(seg, se.QuadraticBezier):
            p = Bezier((tuple(s0), tuple(np.array(seg.control, dtype=float)), tuple(s1)))
        elif isinstance(seg, se.CubicBezier):
            p = Bezier((tuple(s0), tuple(np.array(seg.control1, dtype=float)),
                        tuple(np.array(seg.control2, dtype=float)), tuple(s1)))
        elif isinstance(seg, se.Arc):
            p = _svg_arc(seg, se)
        else:
            continue
        if float(np.hypot(*(p.end - p.start))) == 0.0 and isinstance(p, Segment):
            continue
        cur.append(p)
    flush()
    return loops, n_open


def _svg_walk(node, se, groups):
    for ch in node:
        if isinstance(ch, se.Group):
            names = set(groups)
            if ch.id:
                names.add(str(ch.id))
            for k, v in ch.values.items():
                if str(k).endswith("}label") or k == "inkscape:label":
                    names.add(str(v))
            yield from _svg_walk(ch, se, frozenset(names))
        elif isinstance(ch, se.Shape):
            yield ch, groups


def _read_svg(path: Path, field: str) -> _Found:
    se = require_cad("svgelements", "reading an SVG outline", field)
    try:
        text = path.read_bytes()
    except OSError as exc:
        raise InputError(field, f"cannot read {str(path)!r}: {exc.strerror or exc}") from None
    import io

    try:
        doc = se.SVG.parse(io.BytesIO(text), reify=True, ppi=96.0)
    except Exception as exc:  # xml.etree ParseError and friends
        raise InputError(field, f"{str(path)!r} is not a valid SVG file ({type(exc).__name__}: {exc})") from None
    if doc is None or not hasattr(doc, "values"):
        raise InputError(field, f"{str(path)!r} is not an SVG document")
    w, h = doc.values.get("width"), doc.values.get("height")
    uw, uh = _svg_length_unit(w), _svg_length_unit(h)
    vb = getattr(doc, "viewbox", None)
    inverse = None
    if vb is not None:  # back from svgelements' px to the file's user units (its px use a rounded mm constant)
        m = se.Matrix(vb.transform(doc))
        A = np.array([[m.a, m.c], [m.b, m.d]], dtype=float)
        inverse = (np.linalg.inv(A), -np.linalg.inv(A) @ np.array([m.e, m.f], dtype=float))
    declared, scale_mm = None, None
    note = f"width={w!r} height={h!r}" + (f" viewBox={doc.values.get('viewBox')!r}" if vb is not None else "")
    if uw and uh:
        declared = uw
        W, H = float(_LEN.match(str(w)).group(1)) * MM_PER_UNIT[uw], float(_LEN.match(str(h)).group(1)) * MM_PER_UNIT[uh]
        if vb is None:
            scale_mm = (MM_PER_UNIT["px"], MM_PER_UNIT["px"])   # user units are CSS px (1/96 in)
        else:
            sx, sy = W / float(vb.width), H / float(vb.height)
            par = str(doc.values.get("preserveAspectRatio", "xMidYMid meet")).split()
            if par and par[0] == "none":
                scale_mm = (sx, sy)
            else:
                k = max(sx, sy) if par[-1] == "slice" else min(sx, sy)
                scale_mm = (k, k)
    else:
        note += ": no absolute unit (mm, cm, in, pt, pc, Q); px and unitless sizes are ambiguous"
    loops, n_open = [], []
    layer_names = set()
    for shape, groups in _svg_walk(doc, se, frozenset()):
        layer_names |= set(groups)
        got, no = _svg_subpaths(shape, se)
        n_open += [frozenset(groups)] * no
        sid = str(shape.id) if shape.id else ""
        for k, pieces in enumerate(got):
            lp = Loop(tuple(pieces), f"<{type(shape).__name__.lower()}"
                      + (f" id={sid!r}" if sid else "") + (f"> subpath {k + 1}" if len(got) > 1 else ">"))
            if inverse is not None:
                lp = lp.transformed(*inverse)
            loops.append((lp, frozenset(groups), frozenset([sid]) if sid else frozenset()))
    return _Found(loops, n_open, declared, note, True, tuple(sorted(layer_names)), scale_mm)


# --------------------------------------------------------------------------- selection
def _chord_polygon(lp: Loop, tol: float) -> Polygon:
    pts, _ = lp.flatten(tol)
    return Polygon(pts) if len(pts) >= 3 else Polygon()


def _check_simple(poly: Polygon, lp: Loop, field: str):
    if not poly.is_empty and not poly.is_valid:
        why = explain_validity(poly)
        raise InputError(field, f"the outline {lp.origin} is self-intersecting ({why})")
    if poly.is_empty or poly.area <= 0:
        raise InputError(field, f"the outline {lp.origin} has no area")


def _select(found: _Found, layer, ident, tol, field):
    """``(exterior loop, hole loops, ignored notes)`` from the found loops and the selectors."""
    loops = found.loops
    n_open = sum(1 for ly in found.open_chains if layer is None or layer in ly)
    if layer is not None:
        loops = [t for t in loops if layer in t[1]]
        if not loops:
            known = ", ".join(found.layers) or "none"
            raise InputError(field, f"no closed outline on layer {layer!r} (layers: {known})")
    if not loops:
        extra = f" ({n_open} open chain(s): check that their ends meet)" if n_open else ""
        raise InputError(field, f"no closed outline found{extra}")
    polys = [_chord_polygon(lp, tol) for lp, _, _ in loops]
    areas = [abs(p.area) if p.is_valid else 0.0 for p in polys]
    reps = [p.representative_point() if p.is_valid and not p.is_empty else None for p in polys]

    def inside(i, j):  # loop i inside loop j
        return i != j and reps[i] is not None and polys[j].is_valid and areas[j] > areas[i] and polys[j].contains(
            reps[i])

    depth = [sum(1 for j in range(len(loops)) if inside(i, j)) for i in range(len(loops))]
    if ident is not None:
        chosen = [i for i, (_, _, ids) in enumerate(loops) if ident in ids]
        if not chosen:
            raise InputError(field, f"no closed outline with id {ident!r}")
        top = [i for i in chosen if not any(inside(i, j) for j in chosen)]
    else:
        top = [i for i in range(len(loops)) if depth[i] == 0]
    if len(top) != 1:
        names = "; ".join(loops[i][0].origin for i in top[:6]) + ("; ..." if len(top) > 6 else "")
        sel = "part.id" if ident is not None else "part.layer or part.id"
        raise InputError(field, f"{len(top)} candidate outlines ({names}); select one with {sel}")
    ext = top[0]
    _check_simple(polys[ext], loops[ext][0], field)
    holes, ignored = [], []
    base = depth[ext]
    for i in range(len(loops)):
        if i == ext or not inside(i, ext):
            continue
        if depth[i] == base + 1:
            _check_simple(polys[i], loops[i][0], field)
            if polys[i].boundary.intersects(polys[ext].boundary):
                raise InputError(field, f"the hole {loops[i][0].origin} touches or crosses the outline "
                                        f"{loops[ext][0].origin}")
            holes.append(i)
    islands = sum(1 for i in range(len(loops)) if i != ext and inside(i, ext) and depth[i] > base + 1)
    if islands:
        ignored.append(f"{islands} closed outline(s) inside holes ignored")
    others = sum(1 for i in range(len(loops)) if i != ext and not inside(i, ext) and not inside(ext, i))
    if others:
        ignored.append(f"{others} other closed outline(s) in the file ignored")
    if n_open:
        ignored.append(f"{n_open} open chain(s) ignored")
    for a in range(len(holes)):
        for b in range(a + 1, len(holes)):
            if polys[holes[a]].intersects(polys[holes[b]]) and polys[holes[a]].intersection(polys[holes[b]]).area > 0:
                raise InputError(field, f"the holes {loops[holes[a]][0].origin} and {loops[holes[b]][0].origin} "
                                        "overlap")
    return loops[ext][0], [loops[i][0] for i in holes], ignored


def _flattenings(lp: Loop, tol: float, field: str):
    """Inner and outer polygons of one closed loop (see :mod:`planner.cad.curves`)."""
    # Where rounding keeps a container from merging with the chord polygon along their shared chord (the
    # union is not one simple polygon), the containers are grown by a hair (1e-9 of the part's size, outward:
    # the outer polygon only grows and the inner one only shrinks); the flattening then uses the tolerance
    # less that hair.
    eps = 1e-9 * _extent([lp])
    for grow in (0.0, eps):
        pts, conts = lp.flatten(tol if grow == 0.0 else max(tol - 6 * grow, 0.5 * tol))
        P = Polygon(pts)
        _check_simple(P, lp, field)
        P = shapely.orient_polygons(P) if hasattr(shapely, "orient_polygons") else shapely.geometry.polygon.orient(P)
        if not conts:
            return P, P
        hulls = [shapely.convex_hull(shapely.multipoints(c)) for c in conts]
        C = shapely.union_all([h.buffer(grow, join_style="mitre") if grow else h for h in hulls])
        outer, inner = P.union(C), P.difference(C)
        if all(g.geom_type == "Polygon" and not len(g.interiors) and g.is_valid for g in (outer, inner)):
            break
    for name, g in (("outer", outer), ("inner", inner)):
        if g.geom_type != "Polygon" or len(g.interiors) or not g.is_valid:
            raise InputError(field, f"the {name} flattening of {lp.origin} within the chord tolerance {tol:.3g} is "
                                    "not a simple polygon (the outline nearly touches itself); give a smaller "
                                    "part.chord_tolerance")
    outer = shapely.remove_repeated_points(outer, 0.0)
    inner = shapely.remove_repeated_points(inner, 0.0)
    orient = shapely.orient_polygons if hasattr(shapely, "orient_polygons") else shapely.geometry.polygon.orient
    return orient(inner), orient(outer)


def _oriented_moments(lp: Loop):
    a, mx, my = lp.moments()
    return (-a, -mx, -my) if a < 0 else (a, mx, my)


def read_outline(path, *, layer: str | None = None, id: str | None = None, units: str | None = None,
                 file_units: str | None = None, tolerance: float | None = None,
                 field: str = "part.outline") -> Outline:
    """Read a part outline from a DXF or SVG file.

    Parameters
    ----------
    path : str or Path
        ``.dxf`` or ``.svg``.
    layer : str, optional
        Only outlines on this layer (DXF layer; SVG group id or Inkscape layer label).
    id : str, optional
        The outline with this id (DXF entity handle; SVG element id). For an SVG path with several
        subpaths, its outermost subpath.
    units : str, optional
        The unit of the result (default: the file's unit).
    file_units : str, optional
        The unit of the file's coordinates when the file does not state it (DXF ``$INSUNITS = 0``, SVG
        without an absolute width/height). Must agree with the file when it does.
    tolerance : float, optional
        Chord tolerance in ``units`` (default ``1e-3`` × the diagonal of the outline's bounding box).
    field : str
        The field named in errors.

    Returns
    -------
    Outline

    Raises
    ------
    InputError
        No closed outline; several candidates and no selector; a self-intersecting outline; unknown
        units; an unreadable file; the ``cad`` extra missing.

    References
    ----------
    Peshkin & Sanderson (1986), Part 2, section 1.2 (a support region containing the part bounds its
    COR locus) and eq. 4 (the push distance, integrated over the support's CORs).
    """
    try:
        return _read_outline(Path(path), layer, id, units, file_units, tolerance, field)
    except InputError as exc:
        name = Path(path).name
        if name in exc.reason or exc.field != field:
            raise
        raise InputError(exc.field, f"{name}: {exc.reason}", exc.source) from None


def _read_outline(p: Path, layer, id, units, file_units, tolerance, field) -> Outline:
    suffix = p.suffix.lower()
    if suffix not in (".dxf", ".svg"):
        raise InputError(field, f"outline files must be .dxf or .svg, got {p.name!r}")
    if not p.is_file():
        raise InputError(field, f"no such file {str(p)!r}")
    found = _read_dxf(p, field) if suffix == ".dxf" else _read_svg(p, field)
    # ---- units
    prefix = field.rsplit(".", 1)[0] if "." in field else "part"
    declared = found.unit
    if file_units is not None:
        fu = length_unit(file_units, prefix + ".outline_units")
        if declared is not None and declared != fu:
            raise InputError(prefix + ".outline_units",
                             f"the file states its unit ({found.unit_note}), which is not {fu!r}")
        declared = fu
    elif declared is None:
        raise InputError(field, f"unknown units in {p.name} ({found.unit_note}); state them with "
                                f"{prefix}.outline_units")
    file_unit_name = declared
    out_units = length_unit(units, "units") if units is not None else file_unit_name
    kx, ky = found.scale_mm if found.scale_mm is not None else (MM_PER_UNIT[declared],) * 2
    kx, ky = kx / MM_PER_UNIT[out_units], ky / MM_PER_UNIT[out_units]
    A = np.diag([kx, -ky if found.flip_y else ky])
    loops = [(lp.transformed(A, np.zeros(2)), ly, ids) for lp, ly, ids in found.loops]
    found = _Found(loops, found.open_chains, out_units, found.unit_note, False, found.layers, None)
    # ---- selection (a provisional tolerance for nesting), then the exact tolerance
    ext_all = _extent([lp for lp, _, _ in loops]) if loops else 1.0
    ext_loop, hole_loops, ignored = _select(found, layer, id, DEFAULT_RELATIVE_TOLERANCE * ext_all, field)
    diag = _extent([ext_loop])
    if tolerance is None:
        tol = DEFAULT_RELATIVE_TOLERANCE * diag
    else:
        tol = float(tolerance)
        if not (math.isfinite(tol) and tol > 0):
            raise InputError(prefix + ".chord_tolerance", f"must be a positive number, got {tolerance!r}")
    inner, outer = _flattenings(ext_loop, tol, field)
    holes = []
    for h in hole_loops:
        hp = Polygon(h.flatten(tol)[0])
        _check_simple(hp, h, field)
        holes.append(hp)
    a, mx, my = _oriented_moments(ext_loop)
    area, sx, sy = a, mx, my
    for h in hole_loops:
        ha, hx, hy = _oriented_moments(h)
        area, sx, sy = area - ha, sx - hx, sy - hy
    if not area > 0:
        raise InputError(field, f"the outline {ext_loop.origin} has no area once its holes are removed")
    centroid = (sx / area, sy / area)
    hin, hout = inner.convex_hull, outer.convex_hull
    gap = float(hin.hausdorff_distance(hout))
    exact = gap <= 1e-9 * diag
    selected = ext_loop.origin + (f", {len(holes)} hole(s)" if holes else "")
    return Outline(outer, inner, tuple(holes), float(area), (float(centroid[0]), float(centroid[1])), float(a),
                   float(tol), out_units, file_unit_name, float(MM_PER_UNIT[file_unit_name] / MM_PER_UNIT[out_units]),
                   str(p), selected, ext_loop.n_curved, bool(exact), 0.0 if exact else gap, tuple(ignored))


def scenario_outline(spec, source: str | None = None, units: str | None = None) -> Outline:
    """The outline of a scenario's ``[part]`` table (``outline``, ``layer``, ``id``, ``outline_units``,
    ``chord_tolerance``), its path relative to the scenario file, converted to the scenario's ``units``
    (the file's own unit when ``units`` is left at its default label ``"unit"``)."""
    from .units import is_length_unit

    base = Path(source).parent if source else Path(".")
    p = Path(spec.outline).expanduser()
    if not p.is_absolute():
        p = base / p
    target = None
    if units not in (None, "", "unit"):
        if not is_length_unit(units):
            raise InputError("units", f"with part.outline, units must be a length unit (mm, cm, m, in, ft, ...), "
                                      f"got {units!r}")
        target = length_unit(units)
    return read_outline(p, layer=spec.layer, id=spec.id, units=target, file_units=spec.outline_units,
                        tolerance=spec.chord_tolerance)
