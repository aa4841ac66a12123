"""Parts from CAD files and fence layouts to the shop floor (``planner.cad``).

The outlines are written here, with ezdxf and as plain SVG text; their true
boundaries, areas and centroids are computed here independently (circular
segments in closed form), not with the module under test.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon

from primitives.errors import InputError

ezdxf = pytest.importorskip("ezdxf")
pytest.importorskip("svgelements")

from planner.api import load_scenario, plan  # noqa: E402
from planner.cad.curves import Bezier, EllipticArc, Loop, Segment  # noqa: E402
from planner.cad.layout import check_layout_path, fence_segments, plan_layout, write_layout  # noqa: E402
from planner.cad.outline import read_outline  # noqa: E402
from planner.cli import main as cli  # noqa: E402
from planner.families import get_family  # noqa: E402
from planner.result import Plan  # noqa: E402


# --------------------------------------------------------------------------- independent geometry
def arc_of_bulge(p0, p1, bulge):
    """Centre, radius, signed included angle of a DXF bulge arc (inscribed-angle construction)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    theta = 4 * math.atan(bulge)
    L = float(np.hypot(*(p1 - p0)))
    r = L / (2 * abs(math.sin(theta / 2)))
    mid = 0.5 * (p0 + p1)
    left = np.array([-(p1 - p0)[1], (p1 - p0)[0]]) / L
    h = math.sqrt(max(r * r - L * L / 4, 0.0))
    # a counter-clockwise arc of less than half a turn has its centre on the left of the chord
    side = 1.0 if (theta > 0) == (abs(theta) < math.pi) else -1.0
    return mid + side * h * left, r, theta


def bulge_boundary(rows, n=400):
    """Dense points on the true boundary of a closed polyline given as (x, y, bulge) rows."""
    out = []
    for i, (x0, y0, b) in enumerate(rows):
        x1, y1, _ = rows[(i + 1) % len(rows)]
        if b == 0:
            s = np.linspace(0, 1, n, endpoint=False)[:, None]
            out.append((1 - s) * [x0, y0] + s * [x1, y1])
            continue
        c, r, th = arc_of_bulge((x0, y0), (x1, y1), b)
        a0 = math.atan2(y0 - c[1], x0 - c[0])
        t = a0 + th * np.linspace(0, 1, n, endpoint=False)
        out.append(np.column_stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)]))
    return np.vstack(out)


def bulge_area_centroid(rows, holes=()):
    """Exact area and centroid: the vertex polygon plus signed circular segments, minus circular holes."""
    xy = np.array([r[:2] for r in rows], float)
    x, y = xy[:, 0], xy[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    A = 0.5 * cross.sum()
    Sx = ((x + np.roll(x, -1)) * cross).sum() / 6
    Sy = ((y + np.roll(y, -1)) * cross).sum() / 6
    for i, (x0, y0, b) in enumerate(rows):
        if b == 0:
            continue
        x1, y1, _ = rows[(i + 1) % len(rows)]
        c, r, th = arc_of_bulge((x0, y0), (x1, y1), b)
        t = abs(th)
        seg = 0.5 * r * r * (t - math.sin(t))
        d = 4 * r * math.sin(t / 2) ** 3 / (3 * (t - math.sin(t)))      # segment centroid from the centre
        mid = 0.5 * (np.array([x0, y0]) + np.array([x1, y1]))
        u = (mid - c) / (np.hypot(*(mid - c)) or 1.0)
        if t > math.pi:
            u = -u
        g = c + d * u
        sgn = 1.0 if b > 0 else -1.0          # on a counter-clockwise outline a positive bulge adds area
        A += sgn * seg
        Sx += sgn * seg * g[0]
        Sy += sgn * seg * g[1]
    for (cx, cy), r in holes:
        a = math.pi * r * r
        A -= a
        Sx -= a * cx
        Sy -= a * cy
    return A, (Sx / A, Sy / A)


# a bracket: 60 x 40, legs 12 wide, a concave fillet R5 in the inner corner, a convex R4 corner, two holes
Q = math.tan(math.radians(90) / 4)   # bulge of a quarter circle
BRACKET = [(0, 0, 0), (56, 0, Q), (60, 4, 0), (60, 12, 0), (17, 12, -Q), (12, 17, 0), (12, 40, 0), (0, 40, 0)]
HOLES = [((6.0, 34.0), 2.5), ((50.0, 6.0), 3.0)]


def write_dxf(path, rows=BRACKET, holes=HOLES, insunits=4, scale=1.0, layer="PART"):
    doc = ezdxf.new("R2010")
    doc.header["$INSUNITS"] = insunits
    msp = doc.modelspace()
    msp.add_lwpolyline([(x * scale, y * scale, b) for x, y, b in rows], format="xyb", close=True,
                       dxfattribs={"layer": layer})
    for (cx, cy), r in holes:
        msp.add_circle((cx * scale, cy * scale), r * scale, dxfattribs={"layer": layer})
    doc.saveas(path)
    return path


def svg_path_d(rows, k=1.0, flip_h=None):
    """SVG path data of a bulge polyline, scaled by k, with y mirrored about flip_h (SVG's y points down)."""
    def P(x, y):
        return k * x, (k * (flip_h - y) if flip_h is not None else k * y)

    x0, y0 = P(*rows[0][:2])
    d = [f"M {x0:.12g} {y0:.12g}"]
    for i, (x, y, b) in enumerate(rows):
        nx, ny, _ = rows[(i + 1) % len(rows)]
        X, Y = P(nx, ny)
        if b == 0:
            d.append(f"L {X:.12g} {Y:.12g}")
        else:
            _, r, th = arc_of_bulge((x, y), (nx, ny), b)
            large = 1 if abs(th) > math.pi else 0
            sweep = 0 if th > 0 else 1          # mirrored: counter-clockwise becomes clockwise on screen
            d.append(f"A {k * r:.12g} {k * r:.12g} 0 {large} {sweep} {X:.12g} {Y:.12g}")
    d.append("Z")
    return " ".join(d)


def bracket_svg(k=10.0, width="60mm", height="40mm"):
    """The bracket as an SVG laser-cut file: viewBox in tenths of a millimetre, size in mm."""
    H = 40
    holes = []
    for (cx, cy), r in HOLES:
        holes.append(f'<circle id="hole{len(holes)}" cx="{k * cx:.12g}" cy="{k * (H - cy):.12g}" r="{k * r:.12g}"/>')
    size = (f'width="{width}" height="{height}" ' if width else "")
    return (f'<svg xmlns="http://www.w3.org/2000/svg" {size}viewBox="0 0 {60 * k:g} {40 * k:g}">'
            f'<g id="cut"><path id="bracket" d="{svg_path_d(BRACKET, k, H)}"/>{"".join(holes)}</g></svg>')


def check_between(o, boundary, tol):
    """The true boundary lies between the inner and the outer flattening, and both within tol of it."""
    pts = shapely.points(boundary)
    dist_out = shapely.distance(o.polygon.exterior, pts)
    assert np.all(o.polygon.buffer(1e-9 * tol).covers(pts))
    assert not np.any(o.inner.buffer(-1e-9 * tol).contains(pts))
    true_line = LineString(np.vstack([boundary, boundary[:1]]))
    assert float(dist_out.max()) <= tol * (1 + 1e-9)
    assert o.polygon.exterior.hausdorff_distance(true_line) <= tol * (1 + 1e-6)
    assert o.inner.exterior.hausdorff_distance(true_line) <= tol * (1 + 1e-6)


# --------------------------------------------------------------------------- round trips
def test_dxf_round_trip_within_tolerance_in_declared_units(tmp_path):
    # drawn in inches (INSUNITS 1), read in millimetres
    p = write_dxf(tmp_path / "bracket.dxf", insunits=1, scale=1 / 25.4)
    tol = 0.02
    o = read_outline(p, units="mm", tolerance=tol)
    assert (o.units, o.file_units) == ("mm", "in") and o.scale == pytest.approx(25.4)
    check_between(o, bulge_boundary(BRACKET), tol)
    # straight vertices come back exactly (to rounding of the unit conversion)
    for x, y in [(0, 0), (60, 12), (12, 40), (0, 40)]:
        assert min(math.hypot(x - a, y - b) for a, b in o.polygon.exterior.coords) < 1e-9
    A, c = bulge_area_centroid(BRACKET, HOLES)
    assert o.area == pytest.approx(A, rel=1e-12)
    assert o.centroid == pytest.approx(c, rel=1e-12, abs=1e-12)
    assert len(o.holes) == 2 and o.n_curved == 2
    # the convex R4 corner is on the hull: not exact, and said so
    assert not o.hull_exact and 0 < o.hull_gap <= 2 * tol
    assert o.assumptions() and "not exactly for the curved outline" in o.assumptions()[0]


def test_svg_round_trip_within_tolerance_in_declared_units(tmp_path):
    p = tmp_path / "bracket.svg"
    p.write_text(bracket_svg())
    tol = 0.01
    o = read_outline(p, units="cm", tolerance=tol)
    assert (o.units, o.file_units) == ("cm", "mm")
    # SVG y points down: the file's y = 40 - y_part, read back as -y_svg, i.e. y_part - 40 (in cm: / 10)
    true = bulge_boundary(BRACKET) / 10.0 - [0.0, 4.0]
    check_between(o, true, tol)
    A, c = bulge_area_centroid(BRACKET, HOLES)
    assert o.area == pytest.approx(A / 100, rel=1e-12)
    assert o.centroid == pytest.approx((c[0] / 10, c[1] / 10 - 4.0), rel=1e-12)
    assert len(o.holes) == 2


def test_svg_and_dxf_agree(tmp_path):
    d = read_outline(write_dxf(tmp_path / "b.dxf"), tolerance=0.01)
    (tmp_path / "b.svg").write_text(bracket_svg())
    s = read_outline(tmp_path / "b.svg", tolerance=0.01)
    moved = shapely.affinity.translate(s.polygon, 0, 40)
    assert moved.symmetric_difference(d.polygon).area < 1e-9 * d.polygon.area
    assert s.centroid[0] == pytest.approx(d.centroid[0], rel=1e-12)
    assert s.centroid[1] + 40 == pytest.approx(d.centroid[1], rel=1e-12)


def test_concave_curves_only_keep_the_hull_exact(tmp_path):
    rows = [(0, 0, 0), (60, 0, 0), (60, 12, 0), (17, 12, -Q), (12, 17, 0), (12, 40, 0), (0, 40, 0)]
    o = read_outline(write_dxf(tmp_path / "b.dxf", rows=rows), tolerance=0.05)
    assert o.hull_exact and o.hull_gap == 0.0 and o.assumptions() == []
    hull = Polygon([(0, 0), (60, 0), (60, 12), (12, 40), (0, 40)])
    assert o.polygon.convex_hull.symmetric_difference(hull).area < 1e-9
    assert o.polygon.contains(o.inner.buffer(-1e-9))
    assert any("centroid of the true area with its holes" in n for n in o.notes())


# --------------------------------------------------------------------------- flattening, any curve
@given(cx=st.floats(-50, 50), cy=st.floats(-50, 50), r=st.floats(0.5, 200), a0=st.floats(-7, 7),
       sweep=st.floats(0.05, 2 * math.pi), ccw=st.booleans(), ecc=st.floats(0.2, 1.0), rot=st.floats(0, 3.2),
       rel_tol=st.floats(1e-4, 0.05))
def test_arc_containers_hold_the_curve(cx, cy, r, a0, sweep, ccw, ecc, rot, rel_tol):
    c, s = math.cos(rot), math.sin(rot)
    u, v = (r * c, r * s), (-r * ecc * s, r * ecc * c)
    arc = EllipticArc((cx, cy), u, v, a0, a0 + (sweep if ccw else -sweep))
    tol = rel_tol * r
    pts, conts = arc.flatten(tol)
    t = np.linspace(arc.t0, arc.t1, 2001)
    curve = np.column_stack([cx + u[0] * np.cos(t) + v[0] * np.sin(t), cy + u[1] * np.cos(t) + v[1] * np.sin(t)])
    C = shapely.union_all([Polygon(q) for q in conts])
    assert np.all(C.buffer(1e-9 * r).covers(shapely.points(curve)))
    chord = LineString(np.vstack([arc.start, pts]))
    sampling = r * (sweep / 2000) ** 2 / 8 + 1e-9 * r     # the sampled curve's own chord error
    assert chord.hausdorff_distance(LineString(curve)) <= tol + sampling
    assert C.boundary.hausdorff_distance(LineString(curve)) <= tol + sampling


@given(ctrl=st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=3, max_size=4),
       rel_tol=st.floats(1e-3, 0.1))
def test_bezier_containers_hold_the_curve(ctrl, rel_tol):
    b = Bezier(tuple(ctrl))
    tol = rel_tol * 10
    pts, conts = b.flatten(tol)
    curve = b.point(np.linspace(0, 1, 2001))
    if conts:
        C = shapely.union_all([shapely.convex_hull(shapely.multipoints(q)).buffer(1e-9) for q in conts])
        chord = LineString(np.vstack([b.start, pts]))
        assert np.all(C.union(chord.buffer(1e-9)).covers(shapely.points(curve)))
    chord = LineString(np.vstack([b.start, pts]))
    assert chord.hausdorff_distance(LineString(curve)) <= tol * (1 + 1e-6) + 1e-9


def test_moments_are_exact_for_a_disk_a_sector_and_a_cubic():
    disk = Loop((EllipticArc((3.0, -2.0), (2.0, 0.0), (0.0, 2.0), 0.0, 2 * math.pi),))
    a, mx, my = disk.moments()
    assert a == pytest.approx(4 * math.pi, rel=1e-14)
    assert (mx / a, my / a) == pytest.approx((3.0, -2.0), rel=1e-13)
    # an ellipse of semi-axes 3 and 1, rotated: area 3π
    e = Loop((EllipticArc((0.0, 0.0), (3 * 0.6, 3 * 0.8), (-0.8, 0.6), 1.0, 1.0 + 2 * math.pi),))
    assert e.moments()[0] == pytest.approx(3 * math.pi, rel=1e-14)
    # a unit square's top edge replaced by a cubic through the same ends: area 1 + ∫ bump
    sq = Loop((Segment((0.0, 0.0), (1.0, 0.0)), Segment((1.0, 0.0), (1.0, 1.0)),
               Bezier(((1.0, 1.0), (2 / 3, 1.6), (1 / 3, 1.6), (0.0, 1.0))), Segment((0.0, 1.0), (0.0, 0.0))))
    # y(t) - 1 = 1.8 t (1 - t) (Bernstein), x(t) = 1 - t: the bump's area is ∫0^1 1.8 t(1-t) dt = 0.3
    assert sq.moments()[0] == pytest.approx(1.3, rel=1e-14)


def test_svg_shapes_transforms_and_selectors(tmp_path):
    # in inches; a group rotated and scaled by 2 (areas x 4); rect with rounded corners, ellipse, a cubic path
    k = 2.0
    svg = f"""<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
      width="4in" height="3in" viewBox="0 0 400 300">
      <g id="layer1" inkscape:label="Cut" transform="translate(50 20) rotate(30) scale({k})">
        <rect id="plate" x="10" y="10" width="60" height="30" rx="5"/>
        <ellipse id="oval" cx="100" cy="80" rx="12" ry="7"/>
      </g>
      <g id="other"><path id="blob" d="M 300 200 C 330 170 370 230 340 260 L 300 260 Z"/>
        <polyline id="open" points="0,0 10,0 10,10"/></g>
    </svg>"""
    (tmp_path / "s.svg").write_text(svg)
    mm = 25.4 / 100      # a user unit is 4 in / 400 = 0.01 in
    with pytest.raises(InputError, match="3 candidate outlines"):
        read_outline(tmp_path / "s.svg")
    plate = read_outline(tmp_path / "s.svg", id="plate", units="mm", tolerance=0.005)
    assert plate.area == pytest.approx((60 * 30 - (4 - math.pi) * 25) * (k * mm) ** 2, rel=1e-12)
    assert plate.n_curved == 4 and plate.polygon.covers(plate.inner)
    oval = read_outline(tmp_path / "s.svg", id="oval", units="mm")
    assert oval.area == pytest.approx(math.pi * 12 * 7 * (k * mm) ** 2, rel=1e-12)
    with pytest.raises(InputError, match="2 candidate outlines"):
        read_outline(tmp_path / "s.svg", layer="Cut")
    blob = read_outline(tmp_path / "s.svg", layer="other", units="in", tolerance=1e-3)
    # the true area from a dense sampling of the cubic (chord error ~ 1e-9 of its size)
    t = np.linspace(0, 1, 20001)[:, None]
    P = np.array([[300, 200], [330, 170], [370, 230], [340, 260]], float)
    curve = ((1 - t) ** 3 * P[0] + 3 * (1 - t) ** 2 * t * P[1] + 3 * (1 - t) * t ** 2 * P[2] + t ** 3 * P[3])
    dense = Polygon(np.vstack([curve, [[300, 260]]]))
    assert blob.area == pytest.approx(dense.area * 0.01 ** 2, rel=1e-6)
    assert blob.polygon.buffer(1e-12).covers(shapely.affinity.scale(dense, 0.01, -0.01, origin=(0, 0)))
    assert any("open chain" in n for n in blob.notes())


# --------------------------------------------------------------------------- DXF entities
def test_line_arc_chain_in_any_order_and_direction(tmp_path):
    doc = ezdxf.new()
    doc.units = 4
    msp = doc.modelspace()
    # a 30 x 20 plate with R3 rounded corners, drawn as 4 LINEs and 4 ARCs, shuffled and some reversed
    ents = [("L", (3, 0), (27, 0)), ("A", (27, 3), 270, 360), ("L", (30, 17), (30, 3)), ("A", (27, 17), 0, 90),
            ("L", (3, 20), (27, 20)), ("A", (3, 17), 90, 180), ("L", (0, 3), (0, 17)), ("A", (3, 3), 180, 270)]
    for i in (5, 2, 7, 0, 4, 1, 6, 3):
        e = ents[i]
        if e[0] == "L":
            msp.add_line(e[1], e[2], dxfattribs={"layer": "CUT"})
        else:
            msp.add_arc(e[1], 3, e[2], e[3], dxfattribs={"layer": "CUT"})
    msp.add_line((-5, -5), (40, -5), dxfattribs={"layer": "DIMS"})
    doc.saveas(tmp_path / "plate.dxf")
    o = read_outline(tmp_path / "plate.dxf", tolerance=0.01)
    assert o.area == pytest.approx(30 * 20 - (4 - math.pi) * 9, rel=1e-12)
    assert o.centroid == pytest.approx((15, 10), rel=1e-12)
    assert o.n_curved == 4 and "1 open chain(s) ignored" in o.notes()[-1]
    assert o.polygon.bounds == pytest.approx((0, 0, 30, 20), abs=0.011)


def test_spline_ellipse_and_selection_by_layer_and_id(tmp_path):
    doc = ezdxf.new()
    doc.units = 6   # metres
    msp = doc.modelspace()
    el = msp.add_ellipse((0, 0), major_axis=(0.2, 0), ratio=0.5, dxfattribs={"layer": "A"})
    sp = msp.add_spline([(1, 0), (1.2, 0.3), (1.4, 0), (1.2, -0.2), (1, 0)], dxfattribs={"layer": "B"})
    sp.closed = False
    doc.saveas(tmp_path / "two.dxf")
    with pytest.raises(InputError, match="2 candidate outlines.*select one with part.layer or part.id"):
        read_outline(tmp_path / "two.dxf")
    o = read_outline(tmp_path / "two.dxf", layer="A", units="mm", tolerance=0.05)
    assert o.area == pytest.approx(math.pi * 200 * 100, rel=1e-12)
    assert o.polygon.contains(Polygon(o.inner.exterior).buffer(-1e-6))
    o2 = read_outline(tmp_path / "two.dxf", id=el.dxf.handle, units="mm")
    assert o2.area == pytest.approx(o.area, rel=1e-12)
    o3 = read_outline(tmp_path / "two.dxf", layer="B", units="mm", tolerance=0.05)
    assert o3.n_curved >= 1 and o3.polygon.covers(o3.inner)
    with pytest.raises(InputError, match="no closed outline on layer 'C'"):
        read_outline(tmp_path / "two.dxf", layer="C")


# --------------------------------------------------------------------------- bad files
def test_bad_files_one_line_errors(tmp_path):
    doc = ezdxf.new()
    doc.units = 4
    doc.modelspace().add_line((0, 0), (1, 0))
    doc.modelspace().add_line((1, 0), (1, 1))
    doc.saveas(tmp_path / "open.dxf")
    with pytest.raises(InputError, match=r"part.outline: open.dxf: no closed outline found \(1 open chain"):
        read_outline(tmp_path / "open.dxf")
    doc = ezdxf.new()
    doc.units = 4
    doc.modelspace().add_lwpolyline([(0, 0), (2, 2), (2, 0), (0, 2)], close=True)
    doc.saveas(tmp_path / "bowtie.dxf")
    with pytest.raises(InputError, match="self-intersecting"):
        read_outline(tmp_path / "bowtie.dxf")
    write_dxf(tmp_path / "nounits.dxf", insunits=0)
    with pytest.raises(InputError, match=r"unknown units in nounits.dxf \(\$INSUNITS = 0 \(unitless\)\).*outline_units"):
        read_outline(tmp_path / "nounits.dxf")
    assert read_outline(tmp_path / "nounits.dxf", file_units="mm").file_units == "mm"
    with pytest.raises(InputError, match="outline_units: the file states its unit"):
        read_outline(write_dxf(tmp_path / "mm.dxf"), file_units="in")
    (tmp_path / "px.svg").write_text(bracket_svg(width="600", height="400"))
    with pytest.raises(InputError, match="unknown units in px.svg"):
        read_outline(tmp_path / "px.svg")
    # user units declared by the scenario: one per tenth of a millimetre here is not expressible; take mm
    o = read_outline(tmp_path / "px.svg", file_units="mm")
    assert o.polygon.bounds[2] == pytest.approx(600, abs=1)
    (tmp_path / "bad.svg").write_text("<svg><path d='M 0 0 L")
    with pytest.raises(InputError, match="bad.svg"):
        read_outline(tmp_path / "bad.svg")
    with pytest.raises(InputError, match="no such file"):
        read_outline(tmp_path / "missing.dxf")
    (tmp_path / "x.step").write_text("")
    with pytest.raises(InputError, match="must be .dxf or .svg"):
        read_outline(tmp_path / "x.step")
    (tmp_path / "junk.dxf").write_text("not a dxf\n")
    with pytest.raises(InputError, match="junk.dxf"):
        read_outline(tmp_path / "junk.dxf")


@pytest.mark.parametrize("module,suffix", [("ezdxf", "dxf"), ("svgelements", "svg")])
def test_missing_extra_names_it(tmp_path, monkeypatch, module, suffix):
    p = tmp_path / f"part.{suffix}"
    if suffix == "dxf":
        write_dxf(p)
    else:
        p.write_text(bracket_svg())
    monkeypatch.setitem(sys.modules, module, None)    # import now raises ImportError
    with pytest.raises(InputError) as err:
        read_outline(p)
    assert "pip install 'sensorless[cad]'" in str(err.value) and module in str(err.value)
    assert "\n" not in str(err.value)


def test_washer_cm_in_its_hole_and_the_pushed_disk_contains_it(tmp_path):
    doc = ezdxf.new()
    doc.units = 4
    doc.modelspace().add_circle((10, 5), 8)
    doc.modelspace().add_circle((10, 5), 3)
    doc.saveas(tmp_path / "washer.dxf")
    o = read_outline(tmp_path / "washer.dxf", tolerance=0.01)
    assert o.area == pytest.approx(math.pi * (64 - 9), rel=1e-13)
    assert o.centroid == pytest.approx((10, 5), rel=1e-13)
    assert len(o.holes) == 1 and o.polygon.contains(Point(o.centroid))
    assert o.polygon.covers(Point(10, 5).buffer(8, quad_segs=256))
    assert not o.hull_exact and o.assumptions()



# --------------------------------------------------------------------------- layouts from real plans
ROOT = Path(__file__).resolve().parents[2]


def _script(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scenarios" / "parts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def readme_example(tmp_path_factory):
    """The README's example, planned by the script that draws the README's picture."""
    out = tmp_path_factory.mktemp("readme") / "bracket_layout.png"
    result = _script("render_layout").main(out)
    return result, out


def _replay(plan_):
    """Each fence step's primitive applied again to the belief before it: (step number, outcome, belief before)."""
    cls = get_family("fence_push")
    before = {i: b for i, b in enumerate(plan_.initial)}
    out = []
    for k, step in enumerate(plan_.steps, start=1):
        b = before[step.object]
        before[step.object] = step.belief
        if step.family == "fence_push":
            out.append((k, cls(**step.params).apply(b), b))
    return out


@pytest.mark.slow  # plans a shipped scenario (seconds)
def test_readme_example_plans_and_draws(readme_example):
    result, png = readme_example
    assert result.success and png.read_bytes()[:4] == b"\x89PNG"
    q = result.query
    assert q.units == "mm" and q.part_outline["file"].endswith("bracket.dxf")
    assert q.part_outline["hull_exact"] and len(q.part_outline["holes"]) == 3
    # holes are ignored for pushing but the CM is the true centroid with them: the pushed polygon's own centroid
    # is elsewhere (the holes are off-centre)
    assert shapely.Point(0, 0).distance(q.part.centroid) > 0.1
    assert not any("part outline" in a for a in result.assumptions)      # the hull is exact: nothing to assume
    text = result.summary()
    assert "3 hole(s) ignored for pushing" in text and "centroid of the true area with its holes" in text
    assert "fence layout (table frame" in text


def test_readme_commands_name_the_shipped_files():
    readme = (ROOT / "README.md").read_text()
    cmd = next(line for line in readme.splitlines() if "--layout out/fences.dxf" in line)
    assert "pip install -e '.[cad]'" in cmd
    scen = cmd.split("sensorless plan ", 1)[1].split()[0]
    assert (ROOT / scen).is_file() and "docs/bracket_layout.png" in readme and (ROOT / "docs/bracket_layout.png").is_file()


def test_the_shipped_bracket_is_what_its_script_draws(tmp_path):
    mod = _script("make_bracket")
    made = read_outline(mod.make(tmp_path / "b.dxf"), layer="BRACKET")
    shipped = read_outline(ROOT / "scenarios" / "parts" / "bracket.dxf", layer="BRACKET")
    assert made.polygon.equals_exact(shipped.polygon, 1e-12) and made.area == shipped.area
    A, c = bulge_area_centroid(mod.bracket_rows(), [(cc, r) for cc, r in mod.HOLES])
    slot = 16 * 6 + math.pi * 9                                           # the slot: a rectangle and two half disks
    (sx0, sy), (sx1, _), _ = mod.SLOT
    assert shipped.area == pytest.approx(A - slot, rel=1e-12)
    cx = (A * c[0] - slot * 0.5 * (sx0 + sx1)) / (A - slot)
    cy = (A * c[1] - slot * sy) / (A - slot)
    assert shipped.centroid == pytest.approx((cx, cy), rel=1e-12)


@pytest.mark.slow  # plans a shipped scenario (seconds)
def test_table_fences_are_where_the_fence_push_put_them(readme_example):
    result, _ = readme_example
    segs = fence_segments(result)
    replay = _replay(result)
    assert len(segs) == len(replay) == len(result.steps) and all(s.mode == "table" for s in segs)
    for s, (k, oc, _) in zip(segs, replay):
        assert s.step == k
        body0, body1 = (np.asarray(g.coords) for g in oc.pusher_body)
        assert s.length == pytest.approx(oc.detail["fence_length"], rel=1e-9)
        drawn = np.array([s.start, s.end])
        assert min(np.abs(drawn - body1).max(), np.abs(drawn - body1[::-1]).max()) < 1e-7
        start = np.array(s.start_of_push)
        assert min(np.abs(start - body0).max(), np.abs(start - body0[::-1]).max()) < 1e-7
        assert s.required_length <= s.length and s.length_source == "derived"
        # the line angle is the fence's front edge in the world: direction + angle (mod 180°)
        p = result.steps[k - 1].params
        # (math.remainder: a difference of -1e-14 is 0, not 180 as with % 180)
        assert math.remainder(s.line_angle_deg - math.degrees(p["direction"] + p["angle"]), 180) == \
            pytest.approx(0, abs=1e-9)


@pytest.mark.slow  # plans a shipped scenario (seconds)
def test_fences_read_from_the_plan_file_equal_the_recomputed_ones(readme_example):
    """The step's fence record and the recomputation for older plan files are two computations: they agree."""
    result, _ = readme_example
    assert all("fence" in st.detail for st in result.steps if st.family == "fence_push")
    old = dataclasses.replace(result, steps=[dataclasses.replace(st, detail={}) for st in result.steps])
    for a, b in zip(fence_segments(result), fence_segments(old), strict=True):
        assert a.length_source == b.length_source and a.required_length == pytest.approx(b.required_length, abs=1e-6)
        assert a.length == pytest.approx(b.length, abs=1e-6)
        for pa, pb in ((a.start, b.start), (a.end, b.end), *zip(a.start_of_push, b.start_of_push)):
            assert pa == pytest.approx(pb, abs=1e-6)


@pytest.mark.slow  # plans a shipped scenario (seconds)
def test_layout_dxf_reads_back_one_segment_per_fence_with_the_guaranteed_lengths(readme_example, tmp_path):
    result, _ = readme_example
    path = write_layout(plan_layout(result), tmp_path / "fences.dxf")
    doc = ezdxf.readfile(path)
    assert doc.header["$INSUNITS"] == 4                               # millimetres, the scenario's units
    lines = list(doc.modelspace().query('LINE[layer=="FENCES"]'))
    replay = _replay(result)
    assert len(lines) == len(replay)
    for e, (_, oc, _) in zip(lines, replay):
        assert (e.dxf.end - e.dxf.start).magnitude == pytest.approx(oc.detail["fence_length"], rel=1e-9)
    labels = [t.dxf.text for t in doc.modelspace().query('TEXT[layer=="FENCE_LABELS"]')]
    assert labels[0].startswith("1: ") and labels[0].endswith("°") and len(labels) == len(replay)
    parts = list(doc.modelspace().query('LWPOLYLINE[layer=="PART"]'))
    holes = list(doc.modelspace().query('LWPOLYLINE[layer=="PART_HOLES"]'))
    assert len(parts) == 1 and len(holes) == 3
    # the outline at its final pose lies flush against the last fence
    last = lines[-1]
    seg = LineString([tuple(last.dxf.start)[:2], tuple(last.dxf.end)[:2]])
    assert Polygon([p[:2] for p in parts[0].get_points("xy")]).distance(seg) < 1e-7


@pytest.mark.slow  # plans a shipped scenario (seconds)
def test_layout_svg_and_json(readme_example, tmp_path):
    result, _ = readme_example
    lay = plan_layout(result)
    svg = ET.parse(write_layout(lay, tmp_path / "fences.svg")).getroot()
    ns = "{http://www.w3.org/2000/svg}"
    assert svg.get("width").endswith("mm")
    fences = [e for e in svg.iter(f"{ns}line") if e.get("class") == "fence"]
    assert len(fences) == len(lay.fences)
    for e, f in zip(fences, lay.fences):   # SVG's y points down
        x1, y1, x2, y2 = (float(e.get(a)) for a in ("x1", "y1", "x2", "y2"))
        assert (x1, -y1, x2, -y2) == pytest.approx((*f.start, *f.end), rel=1e-8, abs=1e-6)
    doc = json.loads(result.to_json())
    assert [f["length"] for f in doc["layout"]["fences"]] == pytest.approx([f.length for f in lay.fences])
    assert doc["layout"]["units"] == "mm" and doc["part_outline"]["units"] == "mm"
    again = Plan.from_json(result.to_json())
    assert again.query.part_outline == json.loads(json.dumps(doc["part_outline"]))
    assert json.loads(again.to_json())["layout"] == doc["layout"]


@pytest.mark.slow  # plans a shipped scenario (seconds)
def test_conveyor_layout_floor_frame_belt_and_checks(tmp_path):
    text = (ROOT / "scenarios" / "fence_orient_rectangle.toml").read_text()
    text = text.replace("[primitives.fence_push]", "[workspace]\nbelt = { width = 80, y = -10 }\n\n"
                                                   "[primitives.fence_push]")
    s = tmp_path / "conveyor.toml"
    s.write_text(text)
    result = plan(load_scenario(s))
    assert result.success
    lay = plan_layout(result)
    assert lay.mode == "conveyor" and lay.belt_direction_deg == 0.0 and len(lay.belt_edges) == 2
    assert sorted({a[1] for a, _ in lay.belt_edges}) == pytest.approx([-50.0, 30.0])
    advance = 0.0
    for f, (k, oc, _) in zip(lay.fences, _replay(result)):
        # fixed on the floor: the belt-frame segment where the push starts, moved by the belt's advance so far
        body0 = np.asarray(oc.pusher_body[0].coords) + [advance, 0.0]
        drawn = np.array([f.start, f.end])
        assert min(np.abs(drawn - body0).max(), np.abs(drawn - body0[::-1]).max()) < 1e-7
        gamma = math.degrees(result.steps[k - 1].params["gamma"])
        assert f.belt_advance == pytest.approx(advance) and f.label.startswith(f"{k}: {gamma:.1f}° ")
        assert f.length == pytest.approx(oc.detail["fence_length"], rel=1e-9)
        advance += oc.cost
    # the final pose: the final belief moved by the whole advance
    fin = affinity_translate(result.final[0].positions, advance)
    assert lay.parts[0].positions.equals_exact(fin, 1e-9)
    assert any("acting alone" in n for n in lay.notes)
    doc = ezdxf.readfile(write_layout(lay, tmp_path / "c.dxf"))
    assert doc.header["$INSUNITS"] == 5                               # the scenario says cm
    assert len(list(doc.modelspace().query('LINE[layer=="FENCES"]'))) == len(lay.fences)
    assert len(list(doc.modelspace().query('LINE[layer=="BELT"]'))) == 2


def affinity_translate(g, dx):
    return shapely.affinity.translate(g, dx, 0.0)


# --------------------------------------------------------------------------- scenarios, CLI, the extra missing
BRACKET_SCENARIO = (ROOT / "scenarios" / "bracket_table.toml").read_text()


def _scenario(tmp_path, text, name="s.toml"):
    (tmp_path / "parts").mkdir(exist_ok=True)
    (tmp_path / "parts" / "bracket.dxf").write_bytes((ROOT / "scenarios" / "parts" / "bracket.dxf").read_bytes())
    p = tmp_path / name
    p.write_text(text)
    return p


def test_scenario_outline_fields_and_units(tmp_path):
    q = load_scenario(_scenario(tmp_path, BRACKET_SCENARIO.replace('units = "mm"', 'units = "cm"')
                                .replace("box = [0, 0, 40, 40]", "box = [0, 0, 4, 4]")
                                .replace("[-1500, -1500, 2500, 1500]", "[-150, -150, 250, 150]")))
    mm = load_scenario(_scenario(tmp_path, BRACKET_SCENARIO, "mm.toml"))
    assert q.units == "cm" and q.part.area == pytest.approx(mm.part.area / 100, rel=1e-8)  # flattened anew
    assert q.part_outline["scale"] == pytest.approx(0.1)
    # the default label "unit": the file's own unit
    d = load_scenario(_scenario(tmp_path, BRACKET_SCENARIO.replace('units = "mm"\n', ""), "d.toml"))
    assert d.units == "mm"
    bad = [("units = \"mm\"", 'units = "parts"', "units: with part.outline, units must be a length unit"),
           ('layer = "BRACKET"', 'layer = "BRACKET"\npolygon = [[0, 0], [1, 0], [0, 1]]',
            "give exactly one of polygon, radius, outline"),
           ('outline = "parts/bracket.dxf"\nlayer = "BRACKET"', 'polygon = [[0, 0], [1, 0], [0, 1]]\nlayer = "X"',
            "layer only go with outline"),
           ('outline = "parts/bracket.dxf"', 'outline = "parts/nope.dxf"', "part.outline: no such file"),
           ('layer = "BRACKET"', 'layer = "CENTER"', "no closed outline on layer 'CENTER'"),
           ('layer = "BRACKET"', 'layer = "BRACKET"\noutline_units = "in"', "outline_units: the file states")]
    for old, new, msg in bad:
        s = _scenario(tmp_path, BRACKET_SCENARIO.replace(old, new), "bad.toml")
        with pytest.raises(InputError, match=msg) as err:
            load_scenario(s)
        assert str(err.value).startswith(str(s))


def test_cli_layout_checked_before_planning_and_written(tmp_path, capsys):
    s = _scenario(tmp_path, BRACKET_SCENARIO)
    assert cli(["plan", str(tmp_path / "missing.toml"), "--layout", str(tmp_path / "x.pdf")]) == 2
    err = capsys.readouterr().err
    assert "--layout" in err and "x.pdf" in err and "missing.toml" not in err and err.count("\n") == 1
    (tmp_path / "adir.dxf").mkdir()
    assert cli(["plan", str(s), "--layout", str(tmp_path / "adir.dxf")]) == 2
    assert "is a directory" in capsys.readouterr().err
    assert cli(["validate", str(s)]) == 0
    assert "holes ignored for pushing" in capsys.readouterr().out.replace("hole(s)", "holes")
    out = tmp_path / "sub" / "fences.dxf"
    rect = ROOT / "scenarios" / "fence_orient_rectangle.toml"
    assert cli(["plan", str(rect), "--layout", str(out), "--out", str(tmp_path / "p.json")]) == 0
    assert f"wrote {out}" in capsys.readouterr().err
    n = len(json.loads((tmp_path / "p.json").read_text())["steps"])
    assert len(list(ezdxf.readfile(out).modelspace().query('LINE[layer=="FENCES"]'))) == n
    assert not [f for f in out.parent.iterdir() if f.name.startswith(".")]      # no temporary file left


def test_without_the_cad_extra(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ezdxf", None)
    monkeypatch.setitem(sys.modules, "svgelements", None)
    # polygon scenarios load, plan and carry a layout; SVG and PNG layouts need nothing more
    q = load_scenario(ROOT / "scenarios" / "fence_orient_rectangle.toml")
    p = plan(q)
    assert p.success and json.loads(p.to_json())["layout"]["mode"] == "conveyor"
    assert write_layout(plan_layout(p), tmp_path / "f.svg").read_text().startswith("<?xml")
    with pytest.raises(InputError, match=r"--layout: writing a DXF layout needs the optional 'cad' extra"):
        check_layout_path(tmp_path / "f.dxf")
    s = _scenario(tmp_path, BRACKET_SCENARIO)
    assert cli(["validate", str(s)]) == 2
    err = capsys.readouterr().err
    assert "pip install 'sensorless[cad]'" in err and "ezdxf" in err and err.count("\n") == 1
    assert cli(["plan", str(s), "--layout", str(tmp_path / "f.dxf")]) == 2
    assert "pip install 'sensorless[cad]'" in capsys.readouterr().err


def test_curves_on_the_hull_become_a_stated_assumption_of_the_plan(tmp_path):
    # legs 14 wide (the CM must lie in the part), a convex R4 corner on the hull
    rows = [(0, 0, 0), (56, 0, Q), (60, 4, 0), (60, 14, 0), (20, 14, -Q), (14, 20, 0), (14, 40, 0), (0, 40, 0)]
    write_dxf(tmp_path / "rounded.dxf", rows=rows, holes=())
    s = tmp_path / "r.toml"
    s.write_text('schema_version = 1\nunits = "mm"\nmu_c = 0.0\n[part]\noutline = "rounded.dxf"\n'
                 '[initial]\npositions = { point = [0, 0] }\n[goal]\norientations = "any"\n'
                 '[primitives.fence_push]\nangles = [45]\n')
    q = load_scenario(s)
    assert not q.part_outline["hull_exact"] and q.part_outline["assumptions"]
    p = plan(q)                                              # the goal holds already: no step
    assert p.success and not p.steps
    assert p.assumptions[0].startswith("part outline: curved pieces lie on the convex hull")
    assert "ASSUMPTION (not covered by the guarantee): part outline" in p.summary()
