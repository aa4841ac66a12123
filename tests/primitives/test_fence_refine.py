"""The footprint push distance by branch and bound on the disk bounds (primitives.fence.refine).

The reference is the footprint map's own maximum over every term
(:meth:`primitives.fence.push_map.FencePushMap.max_push_distance`): the branch and bound must give the
same number while refining fewer terms.
"""
from __future__ import annotations

import math

import pytest

from primitives.arcs import ArcSet
from primitives.fence import refine
from primitives.fence.push import clear_caches
from primitives.fence.push_map import fence_push_map

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]


def _maps():
    clear_caches()
    return (fence_push_map(RECT, math.pi / 2, 0.2, support="footprint"), fence_push_map(RECT, math.pi / 2, 0.2))


def _refined(fmap) -> int:
    return sum(1 for k in fmap._cache if k[0] == "d")


@pytest.mark.heavy_reference   # no-kernel tier: the Python tableau at length; its paths are covered there by the disk cases here and the footprint node tests
def test_branch_and_bound_equals_the_full_maximum_and_skips_a_term():
    """Three pieces of the 2 x 1 rectangle on a 90 deg fence, mu <= 0.2. The piece with the largest disk bound
    (4.691) is not the footprint's worst (4.424 against 4.456 of the next one, disk 4.477): stopping after
    the first refined term would under-report by 0.7 %. The third (disk 4.093) is below the best footprint
    value and is not refined."""
    fp, disk = _maps()
    starts = ArcSet.from_arcs([(0.1, 0.4), (0.6, 1.2), (1.7, 2.5)])
    terms = refine.distance_terms(fp, starts)
    assert len(terms) == 3
    d = refine.max_push_distance(fp, starts)
    assert _refined(fp) == 2
    assert d == pytest.approx(fp.max_push_distance(starts), rel=0, abs=0)    # the full maximum, every term
    assert _refined(fp) == 3
    each = [fp._piece_distance(*t) for t in terms]
    bounds = [disk._piece_distance(*t) for t in terms]
    assert d == max(each) and d < max(bounds)
    # the worst footprint term is not the worst disk term: the order of refinement matters
    assert max(range(3), key=lambda k: each[k]) != max(range(3), key=lambda k: bounds[k])


def test_other_supports_and_unbounded_starts_answer_directly():
    fp, disk = _maps()
    starts = ArcSet.from_arcs([(0.6, 1.2)])
    assert refine.max_push_distance(disk, starts) == disk.max_push_distance(starts)
    assert refine.distance_terms(fp, ArcSet.full()) is None          # unstable equilibria in the full circle
    assert refine.max_push_distance(fp, ArcSet.full()) == math.inf
