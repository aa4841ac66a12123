"""planner.wkt: the geometry text of plan files reads back to the same coordinates, bit for bit."""
from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import given
from hypothesis import strategies as st

from planner.wkt import exact_wkt

# every finite double, with extra weight near the boundaries of GEOS's fixed notation (1e-4 and 1e17)
# and on values of the sizes plan files hold (lengths in part units, sines and cosines)
COORD = st.one_of(
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(min_value=1e-5, max_value=1e-3), st.floats(min_value=-1e-3, max_value=-1e-5),
    st.floats(min_value=1e16, max_value=1e18),
    st.floats(min_value=-10.0, max_value=10.0),
)


@given(st.lists(st.tuples(COORD, COORD), min_size=1, max_size=12))
def test_points_and_lines_read_back_exactly(pts):
    xy = np.array(pts, dtype=float)
    for g in (shapely.multipoints(xy), shapely.linestrings(np.vstack([xy, xy[:1] + 1.0]))):
        back = shapely.get_coordinates(shapely.from_wkt(exact_wkt(g)))
        assert np.array_equal(back, shapely.get_coordinates(g)), exact_wkt(g)


def test_a_polygon_with_a_hole_and_a_collection_read_back_exactly():
    rng = np.random.default_rng(5)
    outer = shapely.Point(0.1, 1 / 3).buffer(2.0 / 3.0)                 # coordinates with 17 significant digits
    hole = shapely.Point(0.1, 1 / 3).buffer(0.1 * math.pi)
    poly = outer.difference(hole)
    coll = shapely.GeometryCollection([poly, shapely.LineString(rng.uniform(-1e-3, 1e-3, (5, 2))),
                                       shapely.Point(np.nextafter(0.1, 1.0), -np.nextafter(1e-4, 0.0))])
    for g in (poly, coll):
        back = shapely.from_wkt(exact_wkt(g))
        assert shapely.equals_exact(back, g, tolerance=0.0)
        assert np.array_equal(shapely.get_coordinates(back), shapely.get_coordinates(g))


def test_sixteen_decimals_would_lose_the_last_bit():
    """The reason for the module: GEOS's ``rounding_precision=-1`` (16 decimals) is not exact below 0.1."""
    x = 0.10490011715303971
    assert shapely.from_wkt(shapely.to_wkt(shapely.Point(x, 0), rounding_precision=-1, trim=True)).x != x
    assert shapely.from_wkt(exact_wkt(shapely.Point(x, 0))).x == x
