"""A declared symmetry is verified, never trusted; detection uses the same tolerance.

The false guarantee of issue 15: the 3 x 1 rectangle declared ``symmetry = 4`` got a one-fence
"unique orientation" plan although two orientations 90° apart remain.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Polygon, box

from planner.cli import main
from planner.query import load_scenario
from primitives.errors import InputError
from primitives.geometry import (
    MAX_SYMMETRY,
    SYMMETRY_TOLERANCE,
    check_symmetry,
    detect_symmetry,
    symmetry_defect,
)

ROOT = Path(__file__).resolve().parents[2]
RECT = (ROOT / "scenarios" / "fence_orient_rectangle.toml").read_text()


def _with_symmetry(tmp_path, value: str, text: str = RECT) -> Path:
    p = tmp_path / "s.toml"
    p.write_text(text.replace("polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]",
                              f"polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]\nsymmetry = {value}"))
    return p


@pytest.mark.parametrize("k", ["4", "3", "7", "64"])
def test_rectangle_with_a_false_symmetry_gets_no_plan(tmp_path, capsys, k):
    s = _with_symmetry(tmp_path, k)
    out = tmp_path / "plan.json"
    assert main(["plan", str(s), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(s) in err[0] and "part.symmetry" in err[0]
    assert f"does not have {k}-fold symmetry" in err[0] and "% of the part's radius" in err[0]
    assert not out.exists()


@pytest.mark.parametrize("k, reason", [("1000000", "less than or equal to 64"), ("0", "greater than or equal to 1"),
                                       ("4.0", "valid integer"), ('"4"', "valid integer"), ("true", "valid integer")])
def test_symmetry_out_of_range_or_not_an_integer(tmp_path, capsys, k, reason):
    assert main(["validate", str(_with_symmetry(tmp_path, k))]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "part.symmetry" in err[0] and reason in err[0]


@pytest.mark.parametrize("k", [1, 2])
def test_true_symmetries_are_accepted(tmp_path, k):
    q = load_scenario(_with_symmetry(tmp_path, str(k)))
    assert q.objects[0].symmetry == k


def test_undeclared_rectangle_is_detected_2_fold():
    assert load_scenario(ROOT / "scenarios" / "fence_orient_rectangle.toml").objects[0].symmetry == 2


def test_symmetry_is_about_the_declared_cm(tmp_path):
    square = RECT.replace("polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]",
                          "polygon = [[0, 0], [2, 0], [2, 2], [0, 2]]\nsymmetry = 4\ncm = [1.2, 1.0]")
    p = tmp_path / "sq.toml"
    p.write_text(square)
    with pytest.raises(InputError, match="part.symmetry: the part does not have 4-fold"):
        load_scenario(p)
    p.write_text(square.replace("cm = [1.2, 1.0]", "cm = [1.0, 1.0]"))
    assert load_scenario(p).objects[0].symmetry == 4
    p.write_text(square.replace("symmetry = 4\n", "").replace("cm = [1.2, 1.0]", "cm = [2.0, 1.0]"))
    with pytest.raises(InputError, match="part.cm: .* on the part's outline"):
        load_scenario(p)


def _regular(k: int, r: float = 1.0, phase: float = 0.0, decimals: int | None = None) -> Polygon:
    pts = [(r * math.cos(phase + 2 * math.pi * i / k), r * math.sin(phase + 2 * math.pi * i / k)) for i in range(k)]
    if decimals is not None:
        pts = [(round(x, decimals), round(y, decimals)) for x, y in pts]
    p = Polygon(pts)
    return affinity.translate(p, -p.centroid.x, -p.centroid.y)


def test_rounded_hexagon_is_6_fold_and_a_near_hexagon_gets_a_note(tmp_path):
    assert detect_symmetry(_regular(6, decimals=3))[0] == 6
    assert detect_symmetry(_regular(6, decimals=4))[0] == 6
    near = Polygon([(1.004, 0)] + list(_regular(6).exterior.coords)[1:-1])
    near = affinity.translate(near, -near.centroid.x, -near.centroid.y)
    order, miss = detect_symmetry(near)
    assert order == 1 and miss is not None and miss.order == 6
    assert SYMMETRY_TOLERANCE < miss.relative < 10 * SYMMETRY_TOLERANCE
    text = RECT.replace("polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]",
                        "polygon = " + str([list(c) for c in near.exterior.coords[:-1]]))
    p = tmp_path / "near.toml"
    p.write_text(text)
    q = load_scenario(p)
    assert q.objects[0].symmetry == 1
    assert len(q.notes) == 1 and "not 6-fold" in q.notes[0] and "0.1%" in q.notes[0]


_DENSIFY = 0.02


def _independent_defect(poly: Polygon, k: int) -> tuple[float, float]:
    """Bounds on the Hausdorff distance between the outline and its rotation, by GEOS on densified
    outlines (distances from the densified points to the other outline: at most the true distance,
    and at least it less half a densified spacing)."""
    r = affinity.rotate(poly, 360.0 / k, origin=(0, 0))
    d = shapely.hausdorff_distance(poly.exterior, r.exterior, densify=_DENSIFY)
    seg = np.diff(np.asarray(poly.exterior.coords), axis=0)
    return d, d + _DENSIFY * float(np.max(np.hypot(seg[:, 0], seg[:, 1]))) / 2


_POLYGONS = dict(k=st.integers(3, 12), phase=st.floats(0, 2 * math.pi), scale=st.floats(0.01, 1000),
                 decimals=st.integers(4, 8), stretch=st.floats(1.0, 1.3))


@pytest.mark.slow
@settings(max_examples=25)
@given(**_POLYGONS)
def test_detection_and_check_agree_with_an_independent_hausdorff(k, phase, scale, decimals, stretch):
    _detection_and_check_agree(k, phase, scale, decimals, stretch)


@pytest.mark.quick
@settings(max_examples=8)
@given(**_POLYGONS)
def test_detection_and_check_agree_with_an_independent_hausdorff_quick(k, phase, scale, decimals, stretch):
    """The fast tier's copy of the test above, on fewer polygons."""
    _detection_and_check_agree(k, phase, scale, decimals, stretch)


def _detection_and_check_agree(k, phase, scale, decimals, stretch):
    # a regular k-gon (scaled, rounded relative to its size), possibly stretched along x
    base = _regular(k, 1.0, phase)
    p = affinity.scale(base, stretch * scale, scale, origin=(0, 0))
    p = Polygon(np.round(np.asarray(p.exterior.coords)[:-1] / scale, decimals) * scale)
    p = affinity.translate(p, -p.centroid.x, -p.centroid.y)
    size = float(np.max(np.hypot(*np.asarray(p.exterior.coords).T)))
    order, _ = detect_symmetry(p)
    assert 1 <= order <= MAX_SYMMETRY
    # soundness: an accepted order is within the tolerance by an independent measure
    assert order == 1 or _independent_defect(p, order)[0] <= SYMMETRY_TOLERANCE * size * (1 + 1e-6)
    for j in sorted({2, 3, 4, k, 2 * k}):
        c = symmetry_defect(p, j)
        low, high = _independent_defect(p, j)
        assert c.lower <= high * (1 + 1e-9) + 1e-12 * size
        assert low <= c.defect * (1 + 1e-9) + 1e-12 * size
    if stretch == 1.0:
        assert order % k == 0  # an unstretched rounded k-gon keeps its symmetry


def test_check_symmetry_rejects_non_integers_and_bounds():
    sq = box(-1, -1, 1, 1)
    for bad in (0, 65, 2.0, True, "4"):
        with pytest.raises(InputError, match="integer from 1 to 64"):
            check_symmetry(sq, bad)
    assert check_symmetry(sq, 4).accepted and check_symmetry(sq, 1).accepted


def test_a_near_circle_is_symmetric_up_to_the_cap():
    # a 2000-gon lies within 1.3e-6 of its circle: every order is within the tolerance, and the
    # detection stops at MAX_SYMMETRY (orientation sets are repeated k times)
    assert detect_symmetry(_regular(2000))[0] == MAX_SYMMETRY


def test_an_approximate_symmetry_is_stated(tmp_path):
    hexagon = [list(c) for c in _regular(6, decimals=3).exterior.coords[:-1]]
    p = tmp_path / "hex.toml"
    p.write_text(RECT.replace("polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]", f"polygon = {hexagon}"))
    q = load_scenario(p)
    assert q.objects[0].symmetry == 6
    assert len(q.notes) == 1 and "6-fold symmetric within the tolerance" in q.notes[0]
    # an exact symmetry needs no note
    assert load_scenario(ROOT / "scenarios" / "fence_orient_rectangle.toml").notes == ()
