"""Conveyor orienting with a friction interval where 90° fences suffice (issue 13, "Done when").

On a conveyor every 90° fence (left or right) is the same push, and at 90° the effective push
angle is φ* = 0 for every μ, so its orientation map does not depend on the friction and its
unstable equilibria are isolated (``exclude_equilibria`` applies). A planar part has at least two
stable edges; they are one orientation class when the part's rotational symmetry maps them onto
each other. For such a part one 90° push orients it, and the plan must be found with
μ_c = [0, 0.2] as at μ_c = 0 -- whatever the slanted fences do (they may jam for some μ).
"""
import math

import numpy as np
import pytest
import shapely

from planner.api import PlanQuery, plan
from planner.families import get_family
from planner.query import detect_symmetry
from planner.search import ActionFamily, Goal, SearchLimits, SearchSettings
from planner.workspace import Workspace
from primitives import ArcSet, Belief
from primitives.fence import clear_caches, fence_push_map


def symmetric_star(seed: int, k: int):
    """A seeded star polygon with k-fold symmetry: two vertices per sector at random angles and radii
    in [0.5, 1], CM (the centroid, at the symmetry centre) at the origin."""
    rng = np.random.default_rng(seed)
    base = np.sort(rng.uniform(0, 2 * math.pi / k, 2))
    r = rng.uniform(0.5, 1.0, 2)
    ang = (base[None, :] + 2 * math.pi * np.arange(k)[:, None] / k).ravel()
    p = shapely.Polygon(np.c_[np.tile(r, k) * np.cos(ang), np.tile(r, k) * np.sin(ang)])
    c = p.centroid
    return shapely.affinity.translate(p, -c.x, -c.y)


@pytest.mark.parametrize("seed, k", [(3, 3), (4, 5)])
def test_ninety_degree_fences_suffice_with_a_friction_interval(seed, k):
    part = symmetric_star(seed, k)
    sym = detect_symmetry(part)
    assert sym == k and part.is_valid
    period = 2 * math.pi / sym
    m = fence_push_map(part, math.pi / 2, (0.0, 0.2), cm=(0.0, 0.0))
    classes = {round(float(t) % period, 9) % round(period, 9) for t in m.final_orientations}
    assert len(classes) == 1     # the 90° map orients the part up to its symmetry
    clear_caches()
    b = Belief.make(part, shapely.Point(0, 0), ArcSet.full(), mu_c=(0.0, 0.2), symmetry=sym)
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("angles", [math.radians(15.0 * (i + 1)) for i in range(6)]), ("alternate", True),
                        ("exclude_equilibria", math.radians(1e-3))))
    settings = SearchSettings(workspace=Workspace(), limits=SearchLimits(max_time=60.0, max_depth=8))
    p = plan(PlanQuery(objects=(b,), goal=Goal(unique_orientation=math.radians(1e-6)), families=(fam,),
                       settings=settings, name="symmetric star"))
    assert p.success, p.message
    # one push suffices (the start is not a goal), so the breadth-first optimum is one step
    assert len(p.steps) == 1
    assert p.assumptions and "excluded_orientations" in p.assumptions[0]
