import math

import numpy as np
import pytest
import shapely

from primitives import ArcSet, Belief, Disk, InputError
from primitives.geometry import as_polygon, as_support, check_mu


def test_arcset_merge_wrap_and_contains():
    a = ArcSet.from_arcs([(6.0, 7.0), (0.5, 0.6)])  # 6..7 wraps past 2π
    assert len(a.arcs) == 1  # 6..7 wraps to 0.717, swallowing 0.5..0.6
    assert a.contains(0.55) and a.contains(6.2) and not a.contains(3.0)
    assert math.isclose(a.measure, 1.0)


def test_arcset_covers_and_modulo():
    a = ArcSet.from_arcs([(0.1, 0.2)])
    assert ArcSet.full().covers(a)
    assert not a.covers(ArcSet.from_arcs([(0.15, 0.25)]))
    m = a.modulo(math.pi / 2)
    assert len(m.arcs) == 4 and m.contains(0.15 + 3 * math.pi / 2)


def test_check_mu_interval_and_errors():
    assert check_mu(0.3) == (0.0, 0.3)
    with pytest.raises(InputError, match="mu_c"):
        check_mu(-0.1)
    with pytest.raises(InputError, match="finite"):
        check_mu(float("nan"))


def test_polygon_validation():
    with pytest.raises(InputError, match="not simple"):
        as_polygon([(0, 0), (1, 1), (1, 0), (0, 1)])  # bow-tie
    with pytest.raises(InputError, match="zero area"):
        as_polygon([(0, 0), (1, 0), (2, 0)])
    with pytest.raises(InputError, match="outside"):
        as_support([(1, 1), (2, 1), (2, 2)])
    p = as_polygon([(0, 0), (0, 1), (1, 0)])  # clockwise in, ccw out
    assert p.exterior.is_ccw


def test_belief_goal_test():
    b = Belief.make(Disk(1.0), shapely.Point(0, 0).buffer(0.5), mu_c=0.2)
    assert b.contained_in(shapely.Point(0, 0).buffer(1.0))
    assert not b.contained_in(shapely.Point(2, 0).buffer(1.0))
    sq = np.array([(-1, -1), (1, -1), (1, 1), (-1, 1)], float)
    b2 = Belief.make(sq, shapely.Point(0, 0), ArcSet.point(0.1), mu_c=0.0, symmetry=4)
    assert b2.contained_in(None, ArcSet.from_arcs([(0.1 + math.pi / 2 - 0.01, 0.1 + math.pi / 2 + 0.01)]))


def test_public_names_are_the_functions_whatever_the_import_order():
    # Submodules are named differently from the functions they export, so importing a
    # submodule first must not shadow the package attribute with a module.
    import subprocess
    import sys

    code = ("import primitives.mechanics.locus, primitives.mechanics.sketch, primitives.fence.alignment, primitives.fence\n"
            "import primitives\n"
            "from primitives import cor_locus, cor_sketch, fence_alignment\n"
            "assert all(callable(f) and not isinstance(f, type(primitives)) for f in "
            "(cor_locus, cor_sketch, fence_alignment, primitives.cor_locus))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
