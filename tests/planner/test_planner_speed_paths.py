"""The planner's fast paths give the results of the general (slower) code they stand in for.

* ``fence_preview``'s pointwise memo path (``_point_preview``) against the
  general preview (``_fence_preview_general``: shift, ``_point_image`` /
  ``FencePushMap.image``, shift back) — equal outcomes, exactly;
* the scalar map lookup (``_point_final``) against the vectorised one;
* the dominance index (``_Reached``) against the scan of every reached belief;
* the memoised belief keys (``BeliefKeys``) against ``belief_key``;
* the memoised conveyor-fence candidates against a fresh construction;
* whole searches with every fast path on and off: the same plan, statistics
  and explored graph.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import shapely
from shapely.geometry import Point

from planner.beliefs import belief_key
from planner.families import get_family
from planner.search import ActionFamily, Goal, SearchLimits, SearchProblem, SearchSettings, astar_beliefs
from planner.search import keys as search_mod
from primitives import ArcSet, Belief, InputError
from primitives.fence import clear_caches, fence_preview
from primitives.fence import preview as fam_mod
from primitives.fence import push as push_mod

TWO_PI = 2 * math.pi


def _ngon(n: int, seed: int):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, TWO_PI, n, endpoint=False) + rng.uniform(-0.3, 0.3, n) * (math.pi / n)
    p = shapely.Polygon(np.c_[2.0 * np.cos(t), 1.0 * np.sin(t)])
    c = p.centroid
    return shapely.affinity.translate(p, -c.x, -c.y)


def _fences(n_angles: int, last_side=None):
    cls = get_family("fence_push")
    angles = [math.radians(90.0 * (i + 1) / n_angles) for i in range(n_angles)]
    return cls.candidates(None, angles=angles, alternate=True, last_side=last_side, exclude_equilibria=1e-6)


def _clear_caches():
    clear_caches()


def _same_outcome(a, b):
    assert (a is None) == (b is None)
    if a is None:
        return
    assert a.status is b.status and a.message == b.message
    assert (a.belief is None) == (b.belief is None)
    if a.belief is not None:
        assert a.belief.orientations.arcs == b.belief.orientations.arcs  # exactly, not approximately
        assert a.belief.positions is b.belief.positions
        assert a.belief.shape is b.belief.shape and a.belief.mu_c == b.belief.mu_c
        assert a.belief.symmetry == b.belief.symmetry
    assert (a.pusher_path, a.cost, dict(a.bounds), a.swept_region, a.pusher_swept) == \
        (b.pusher_path, b.cost, dict(b.bounds), b.swept_region, b.pusher_swept)
    assert dict(a.detail) == dict(b.detail)


def _orientation_sets(fmaps_and_dirs, rng, k: int):
    """Point sets that probe the fast path's edge cases: random points, points at and near
    (1e-13 .. 1e-5) world images of breakpoints, near 0 / 2π, pairs closer than 1e-12."""
    out = []
    for _ in range(k):
        kind = rng.integers(0, 6)
        npts = int(rng.integers(1, 5))
        pts = list(rng.uniform(0, TWO_PI, npts))
        if kind in (1, 2):
            fmap, d = fmaps_and_dirs[int(rng.integers(len(fmaps_and_dirs)))]
            b = float(fmap.breakpoints[int(rng.integers(len(fmap.breakpoints)))])
            off = [0.0, 1e-13, 3e-9, 2e-8, 5e-7, 2e-6, 1e-5][int(rng.integers(7))] * rng.choice([-1, 1])
            pts[0] = (b + d + off) % TWO_PI
        elif kind == 3:
            pts[0] = float(rng.choice([0.0, 1e-13, TWO_PI - 1e-13, 5e-13]))
        elif kind == 4 and npts > 1:
            pts[1] = pts[0] + float(rng.choice([0.0, 5e-13, 2e-12]))
        out.append(ArcSet.from_arcs([(p, p) for p in pts]))
    # and a few with arcs of positive length (the fast path declines)
    out.append(ArcSet.from_arcs([(0.3, 0.5)]))
    out.append(ArcSet.from_arcs([(0.3, 0.3), (1.0, 1.2)]))
    out.append(ArcSet.full())
    return out


@pytest.mark.parametrize("n,seed,mu", [(5, 1, 0.0), (12, 0, 0.0), (9, 4, 0.3)])
def test_point_preview_equals_the_general_preview(n, seed, mu):
    _clear_caches()
    part = _ngon(n, seed)
    fences = _fences(12, None)
    rng = np.random.default_rng(seed)
    pos = Point(0.0, 0.0)
    b0 = Belief.make(part, pos, ArcSet.full(), mu_c=mu)
    probe = [(fam_mod._map_entry(p, b0).fmap, float(p.direction)) for p in fences]
    answered = declined = 0
    for orients in _orientation_sets(probe, rng, 150):
        b = Belief(part, pos, orients, b0.mu_c, 1)
        for p in fences:
            entry = fam_mod._map_entry(p, b)
            fast = fam_mod._point_preview(entry, p, b)
            slow = fam_mod._fence_preview_general(entry.fmap, p, b)
            if fast is None:
                declined += 1
            else:
                answered += 1
                _same_outcome(fast, slow)
            _same_outcome(fence_preview(p, b), slow)
            # a second call (memo tables filled) answers the same
            _same_outcome(fence_preview(p, b), slow)
    assert answered > 0 and declined > 0  # both paths exercised


def test_scalar_map_lookup_equals_the_vectorised_one():
    _clear_caches()
    part = _ngon(12, 3)
    rng = np.random.default_rng(3)
    for p in _fences(6, "left"):
        for mu in (0.0, 0.25):
            b = Belief.make(part, Point(0, 0), ArcSet.full(), mu_c=mu)
            entry = fam_mod._map_entry(p, b)
            bps = np.asarray(entry.fmap.breakpoints, float)
            ths = list(rng.uniform(0, TWO_PI, 200))
            for bp in bps:
                ths += [bp, bp + 1e-13, bp - 1e-13, bp + 5e-9, bp - 2e-8, bp + 3e-7, bp - 2e-6]
            for th in ths:
                th = float(th % TWO_PI)
                assert fam_mod._point_final(entry, th) == fam_mod._point_final_numpy(entry.fmap, th)


def _random_belief(rng, shape, positions):
    kind = rng.integers(0, 4)
    if kind == 0:
        pts = rng.choice(np.arange(16) * (TWO_PI / 16), size=int(rng.integers(1, 5)), replace=False)
        arcs = ArcSet.from_arcs([(p, p) for p in pts])
    elif kind == 1:  # points near 0 / 2π and near each other (the index's wrap-around)
        base = float(rng.choice([0.0, TWO_PI - 4e-10, 3e-10, 1.0]))
        arcs = ArcSet.from_arcs([((base + rng.uniform(-8e-10, 8e-10)) % TWO_PI,) * 2, (2.0, 2.0)][: int(rng.integers(1, 3))])
    elif kind == 2:
        s = float(rng.uniform(0, TWO_PI))
        arcs = ArcSet.from_arcs([(s, s + float(rng.uniform(0, 1.5)))])
    else:
        arcs = ArcSet.full()
    return Belief(shape, positions[int(rng.integers(len(positions)))], arcs, (0.0, 0.0), 1)


def test_dominance_index_equals_the_full_scan():
    rng = np.random.default_rng(11)
    shape = shapely.box(-1, -0.5, 1, 0.5)
    positions = [Point(0, 0), Point(0, 0), shapely.box(-1, -1, 1, 1), shapely.box(-0.5, -0.5, 0.5, 0.5),
                 shapely.LineString([(0, 0), (1, 0)])]
    keys = search_mod.BeliefKeys()
    nodes = []
    fast, full = search_mod.Reached(nodes), search_mod.Reached(nodes)
    full.SCAN_ALL = True
    results = []
    for _ in range(600):
        b = _random_belief(rng, shape, positions)
        g = float(rng.integers(0, 4))
        k0 = keys(b)
        pk = (None, ())
        got = fast.dominated(b, g, pk, k0)
        want = full.dominated(b, g, pk, k0)
        assert got == want
        # and against Belief.covers directly, away from the 1e-9 rounding of the key shortcut
        brute = any(r["g"] <= g + 1e-12 and b.covers(r["belief"]) for r in nodes)
        if not any(abs(a - c) < 1e-8 for a, _ in b.orientations.arcs for r in nodes
                   for c, _ in r["belief"].orientations.arcs):
            assert got == brute
        results.append(got)
        if not got:
            nodes.append(dict(belief=b, g=g, key=(k0, pk), bounds=b.positions.bounds,
                              omeasure=b.orientations.measure))
            fast.add(pk, len(nodes) - 1, b)
            full.add(pk, len(nodes) - 1, b)
    assert 50 < sum(results) < 550  # both outcomes exercised


def test_memoised_keys_equal_belief_key():
    rng = np.random.default_rng(5)
    shape = shapely.box(-1, -0.5, 1, 0.5)
    positions = [Point(0, 0), shapely.box(-1, -1, 1, 1), Point(1e-10, 0)]
    keys = search_mod.BeliefKeys()
    for _ in range(300):
        b = _random_belief(rng, shape, positions)
        assert keys(b) == belief_key(b)
        assert keys(b) == belief_key(b)  # memo hit


def test_memoised_candidates_equal_a_fresh_construction():
    from primitives.fence.push import FencePush

    cls = get_family("fence_push")
    kw = dict(angles=[0.3, 0.7, 1.1], alternate=True, last_side="right", exclude_equilibria=1e-6)
    _clear_caches()
    first = cls.candidates(None, **kw)
    first.append("not a fence")  # callers may mutate the list they get
    again = cls.candidates(None, **kw)
    base = FencePush.candidates.__func__(cls, None, angles=[0.3, 0.7, 1.1], alternate=True, last_side="right")
    assert again == [dataclasses.replace(p, exclude=1e-6) for p in base] and len(again) == 3
    assert all(p.side == "left" and p.exclude == 1e-6 for p in again)
    assert cls.candidates(None, **dict(kw, last_side="left")) != again
    assert len(cls.candidates(None, **dict(kw, angles=(0.3, 0.7)))) == 2
    with pytest.raises(InputError):
        cls.candidates(None, **dict(kw, exclude_equilibria=0.5))
    with pytest.raises(InputError):  # a bad value is still rejected when a good one was memoised
        cls.candidates(None, **dict(kw, last_side="up"))


def _orient(n: int, n_angles: int, mu: float = 0.0, symmetry: int = 1, depth: int = 20):
    part = _ngon(n, 0)
    # with friction a fence from "any orientation" is unbounded: start from 24 known candidates
    start = ArcSet.full() if mu == 0.0 else ArcSet.from_arcs([(t, t) for t in np.arange(24) * (TWO_PI / 24) + 0.01])
    b0 = Belief.make(part, Point(0, 0), start, mu_c=mu, symmetry=symmetry)
    angles = [math.radians(90.0 * (i + 1) / n_angles) for i in range(n_angles)]
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("angles", angles), ("alternate", True), ("exclude_equilibria", 1e-6)))
    return SearchProblem(b0, goal=Goal(unique_orientation=1e-6), families=(fam,), replay=False, settings=SearchSettings(limits=SearchLimits(max_nodes=200000, max_time=None, max_depth=depth)))


def _signature(res):
    st = res.stats.to_dict()
    st.pop("time")
    return (res.success, res.status, [s.params for s in res.steps],
            [s.outcome.belief.orientations.arcs for s in res.steps], st,
            sorted(res.graph.nodes(data="orientations")), sorted(res.graph.edges()))


@pytest.mark.parametrize("n,k,mu", [(12, 12, 0.0), (6, 24, 0.0), (8, 9, 0.05), (32, 12, 0.0)])
def test_search_with_and_without_the_fast_paths(monkeypatch, n, k, mu):
    prob = _orient(n, k, mu)
    _clear_caches()
    fast = _signature(astar_beliefs(prob))
    fast_warm = _signature(astar_beliefs(prob))  # memo tables filled by the first search
    with monkeypatch.context() as m:
        m.setattr(fam_mod, "_point_preview", lambda *a: None)
        m.setattr(fam_mod, "_MEMO_GENERAL", False)
        m.setattr(search_mod.Reached, "SCAN_ALL", True)
        m.setattr(push_mod, "_candidates_key", lambda *a: None)
        _clear_caches()
        slow = _signature(astar_beliefs(prob))
    assert fast == slow == fast_warm
    assert fast[4]["generated"] > fast[4]["expanded"] > 1  # a real search, not a trivial one


def test_point_preview_declines_where_the_shift_would_merge_or_join_points():
    """Points more than 1e-12 apart in the world frame but not in the fence frame (rounding of the
    shift), or straddling the fence's direction (joined across 0 by ``ArcSet._normalise``): the
    fast path must decline, and the general path still answers."""
    _clear_caches()
    part = _ngon(12, 0)
    p = _fences(12, None)[5]
    d = float(p.direction)
    b0 = Belief.make(part, Point(0, 0), ArcSet.full())
    entry = fam_mod._map_entry(p, b0)
    # joined across 0 in the fence frame: world points at d - 0.7e-12 and d + 0.8e-12
    straddle = ArcSet.from_arcs([((d - 0.7e-12) % TWO_PI,) * 2, ((d + 0.8e-12) % TWO_PI,) * 2])
    assert len(straddle.arcs) == 2
    shifted = straddle.shift(-d)
    assert len(shifted.arcs) == 1 and shifted.arcs[0][1] > 0  # what the general path sees
    # merged by the shift's rounding: search a world gap just above 1e-12 that rounds below it
    merged = None
    s1 = 2.0
    for k in range(1, 4000):
        s2 = s1 + 1e-12 + k * 2.2e-16
        a = ArcSet.from_arcs([(s1, s1), (s2, s2)])
        if len(a.arcs) == 2 and len(a.shift(-d).arcs) == 1:
            merged = a
            break
    assert merged is not None
    checked = 0
    for orients in (straddle, merged):
        b = Belief(part, Point(0, 0), orients, b0.mu_c, 1)
        if all(fam_mod._point_final(entry, float((s - d) % TWO_PI)) is not False for s, _ in orients.arcs):
            assert fam_mod._point_preview(entry, p, b) is None  # declined for the merge, not a breakpoint
            checked += 1
        _same_outcome(fence_preview(p, b), fam_mod._fence_preview_general(entry.fmap, p, b))
    assert checked == 2


def test_planning_does_not_import_networkx_until_the_graph_is_asked_for():
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent('''
        import math, sys
        import shapely
        from planner.families import get_family
        from planner.search import ActionFamily, Goal, SearchProblem, astar_beliefs
        from primitives import ArcSet, Belief
        fam = ActionFamily("fence_push", get_family("fence_push"), (("angles", [0.5, 1.0]), ("alternate", True)))
        b0 = Belief.make(shapely.box(-1, -0.5, 1, 0.5), shapely.Point(0, 0), ArcSet.from_arcs([(0.1, 0.1), (1.2, 1.2)]))
        res = astar_beliefs(SearchProblem(b0, Goal(unique_orientation=1e-6), families=(fam,), replay=False))
        before = "networkx" in sys.modules
        n = res.graph.number_of_nodes()
        print(before, "networkx" in sys.modules, n == res.stats.generated - res.stats.pruned + 1)
    ''')
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True", "True"]
