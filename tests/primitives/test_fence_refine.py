"""The footprint push distance by branch and bound on the disk bounds (primitives.fence.refine).

The reference is the footprint map's own maximum over every term
(:meth:`primitives.fence.push_map.FencePushMap.max_push_distance`): the branch and bound must give the
same number while refining fewer terms.
"""
from __future__ import annotations

import math

import numpy as np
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


# ------------------------------------------------- pruning and processes against every term
def _every_term(fp, disk, starts):
    """The reference: every term's disk, coarse and fine bounds, and the largest of their minima."""
    vals = []
    for t in fp.distance_terms(starts):
        v = [disk._piece_distance(*t), fp._piece_distance(*t, rtol=refine.COARSE_RTOL), fp._piece_distance(*t)]
        vals.append(min(x for x in v if not math.isnan(x)))
    return max(vals), vals


def _seeded_part(seed):
    """A convex pentagon with jittered radii and angles (seeded): asymmetric, so no two terms are equal."""
    rng = np.random.default_rng(seed)
    ang = np.linspace(0, 2 * math.pi, 5, endpoint=False) + 0.3 * rng.uniform(-1, 1, 5)
    r = rng.uniform(0.8, 1.2, 5)
    return [(float(ri * math.cos(a)), float(ri * math.sin(a))) for ri, a in zip(r, ang)]


def _cold():
    """Every cache a push distance reads: the maps' and the alignment integrals' (a forked process then
    computes its terms itself)."""
    from primitives.fence import alignment as fa

    clear_caches()
    for name in ("_FOOTPRINT_CACHE", "_exact_disk"):
        c = getattr(fa, name, None)
        if c is not None:
            c.cache_clear()


CASES = [(1, 90.0, 0.1), pytest.param(2, 75.0, 0.0, marks=pytest.mark.slow),
         pytest.param(3, 90.0, (0.05, 0.15), marks=pytest.mark.slow)]


@pytest.mark.parametrize("seed,alpha,mu", CASES)
def test_pruning_and_processes_give_the_maximum_of_every_term(seed, alpha, mu):
    """Seeded pentagons: the branch and bound, on one process and on two, equals the largest least bound
    over every term (disk, coarse and fine footprint all computed), and every term it left unrefined
    has an outer bound at most the result."""
    part = _seeded_part(seed)
    _cold()
    fp = fence_push_map(part, math.radians(alpha), mu, support="footprint")
    disk = fence_push_map(part, math.radians(alpha), mu)
    # starts: three arcs, each inside one bounded piece (a piece's end may be an unstable equilibrium)
    ok = [i for i in range(fp.n_pieces) if not fp.piece_unbounded[i]]
    arcs = [(float(fp.breakpoints[i]) + 0.2 * (fp.piece_ends[i] - fp.breakpoints[i]),
             float(fp.breakpoints[i]) + 0.8 * (fp.piece_ends[i] - fp.breakpoints[i])) for i in ok[:3]]
    starts = ArcSet.from_arcs(arcs)
    s1 = refine.RefineStats()
    d1 = refine.max_push_distance(fp, starts, workers=1, stats=s1)
    _cold()
    fp2 = fence_push_map(part, math.radians(alpha), mu, support="footprint")
    assert fp2 is not fp                                          # nothing cached from the first run
    s2 = refine.RefineStats()
    d2 = refine.max_push_distance(fp2, starts, workers=2, stats=s2)
    assert d2 == d1                                               # the same number for any workers
    ref, vals = _every_term(fp2, disk, starts)
    assert d1 == ref
    assert 0 < d1 <= max(v["disk"] for v in s1.values.values())
    for st in (s1, s2):
        for k, v in st.values.items():
            if k not in st.fine:                                  # left unrefined: bounded by the result
                assert min(v.values()) <= d1


def test_a_wrongly_skipped_term_is_caught():
    """The check above can fail: a pruning bound 5 % too low (unsound) skips the rectangle's worst term
    (its footprint value 4.456 against 4.424 of the first one refined, module test above) and the result
    falls below the maximum over every term."""
    fp, disk = _maps()
    starts = ArcSet.from_arcs([(0.1, 0.4), (0.6, 1.2), (1.7, 2.5)])
    ref, _ = _every_term(fp, disk, starts)
    clear_caches()
    fp, disk = _maps()
    real = type(fp)._piece_distance

    def low(self, i, lo, hi, rtol=None):
        v = real(self, i, lo, hi, rtol)
        return 0.95 * v if rtol is not None else v

    try:
        type(fp)._piece_distance = low
        st = refine.RefineStats()
        d = refine.max_push_distance(fp, starts, stats=st)
    finally:
        type(fp)._piece_distance = real
    assert d < ref and len(st.fine) == 1


def test_the_default_processes_come_from_use_workers():
    from primitives.numerics.parallel import use_workers

    _cold()
    fp, _ = _maps()
    starts = ArcSet.from_arcs([(0.1, 0.4), (0.6, 1.2), (1.7, 2.5)])
    st = refine.RefineStats()
    with use_workers(3):
        d = refine.max_push_distance(fp, starts, stats=st)
    # three terms live at once: the first round refines all three (one fine, two coarse)
    assert st.rounds >= 1 and sorted(st.coarse[:2] + st.fine[:1]) == [0, 1, 2]
    assert d == fp.max_push_distance(starts)          # the full maximum (module test above)


def test_turns_of_a_term_by_the_parts_symmetry_are_bounded_once():
    """The rectangle's push from θ + π is its push from θ: two start arcs half a turn apart are one term,
    refined once (the representative: the piece of least index), and its bound holds for both."""
    _cold()
    fp, disk = _maps()
    assert refine.symmetry_order(fp.geometry) == 2
    starts = ArcSet.from_arcs([(0.6, 1.2), (0.6 + math.pi, 1.2 + math.pi)])
    terms = fp.distance_terms(starts)
    assert len(terms) == 2 and terms[0][0] != terms[1][0]
    st = refine.RefineStats()
    d = refine.max_push_distance(fp, starts, stats=st)
    assert st.terms == 1 and len(st.fine) == 1
    each = [fp._piece_distance(*t) for t in terms]                # both, each with its own quadratures
    # the same problem turned: each bound is sound for both; the adaptive quadratures of the two agree
    # within their tolerance (1e-4 relative for the footprint), not to rounding
    assert d in each and d == each[0]
    assert each[0] == pytest.approx(each[1], rel=1e-4)
    # an asymmetric part keeps every term
    lb = fence_push_map([(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)], math.pi / 2, 0.0,
                        support="footprint")
    assert refine.symmetry_order(lb.geometry) == 1
    t = lb.distance_terms(ArcSet.from_arcs([(0.2, 0.3)]))[0]
    assert refine.canonical_term(lb, t) == t
