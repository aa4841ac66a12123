"""The orientation-set search (planner.search.orienting) against the independent breadth-first oracle.

The oracle (``tests/oracles/orienting.py``) composes a frictionless push function built from
first principles; it shares no code with the fence mechanics or the search. Plan lengths must be
equal on seeded random parts (convex and not) in table mode (free directions) and conveyor mode
(alternating sides), and the planner's plans, replayed through the oracle's own push function,
must leave one orientation.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from oracles.orienting import bfs_orienting, push_function, stable_flush_orientations

from planner.families import get_family
from planner.query import detect_symmetry
from planner.search import ActionFamily, Goal, SearchLimits, SearchProblem, SearchSettings
from planner.search.orienting import OrientationHeuristic, OrientationSpace, orient_search, orienting_applicable
from primitives import ArcSet, Belief

TWO_PI = 2 * math.pi
EXCLUDE = math.radians(1e-4)


def random_part(seed: int, n_max: int = 8):
    """A seeded random polygon with 3..n_max vertices, CM at the origin: convex (points on an ellipse)
    or star-shaped and not convex (random radii)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, n_max + 1))
    convex = bool(rng.integers(0, 2)) or n == 3
    for _ in range(200):
        t = np.sort(rng.uniform(0, TWO_PI, n))
        if np.diff(np.append(t, t[0] + TWO_PI)).min() < 0.2 * TWO_PI / n:
            continue
        r = np.ones(n) if convex else rng.uniform(0.4, 1.0, n)
        sx = rng.uniform(0.5, 1.5) if convex else 1.0
        p = shapely.Polygon(np.c_[sx * r * np.cos(t), r * np.sin(t)])
        if not p.is_valid or p.area < 0.2:
            continue
        if not convex and p.convex_hull.area - p.area < 0.02:
            continue
        c = p.centroid
        p = shapely.affinity.translate(p, -c.x, -c.y)
        if p.covers(shapely.Point(0, 0)):
            return p
    raise AssertionError("no part")  # pragma: no cover


def table_problem(part, n_dirs: int, mu=0.0, depth: int = 16):
    dirs = [TWO_PI * i / n_dirs for i in range(n_dirs)]
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("directions", dirs), ("fence_angles", [math.pi / 2]), ("exclude_equilibria", EXCLUDE)))
    b = Belief.make(part, shapely.Point(0, 0), ArcSet.full(), mu_c=mu, symmetry=detect_symmetry(part))
    return SearchProblem(b, Goal(unique_orientation=math.radians(1e-6)), (fam,),
                         settings=SearchSettings(limits=SearchLimits(max_nodes=10 ** 6, max_time=120,
                                                                     max_depth=depth)))


def conveyor_problem(part, angles, mu=0.0, depth: int = 16):
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("angles", list(angles)), ("alternate", True), ("exclude_equilibria", EXCLUDE)))
    b = Belief.make(part, shapely.Point(0, 0), ArcSet.full(), mu_c=mu, symmetry=detect_symmetry(part))
    return SearchProblem(b, Goal(unique_orientation=math.radians(1e-6)), (fam,),
                         settings=SearchSettings(limits=SearchLimits(max_nodes=10 ** 6, max_time=120,
                                                                     max_depth=depth)))


def fence_normal(p) -> float:
    """World angle of a fence's front normal (pointing into the part), from FencePush's documented
    frame: the fence frame is the world rotated by ``direction``, ``n = (sin α, −cos α)`` there."""
    a, d = p.angle, p.direction
    return math.atan2(-math.cos(a), math.sin(a)) + d


def conveyor_actions(angles):
    acts = []
    for g in angles:
        for side, alpha in (("left", math.pi - g), ("right", g)):
            acts.append((math.atan2(-math.cos(alpha), math.sin(alpha)) + math.pi, side))
    return acts


def oracle_replay(part, prims, symmetry) -> set:
    """The orientation classes the plan leaves, by the oracle's own push function."""
    period = TWO_PI / symmetry
    state = None
    for p in prims:
        n = fence_normal(p)
        if state is None:
            state = set(stable_flush_orientations(part, n))
        else:
            state = {push_function(part, t, n) for t in state}
            assert None not in state
    return {round(t % period, 6) % round(period, 6) for t in state}


SEEDS = list(range(8))
# the fast tier plans four random parts against the oracle; the slow tier all eight
TABLE_SEEDS = [s if s < 4 else pytest.param(s, marks=pytest.mark.slow) for s in SEEDS]


@pytest.mark.parametrize("seed", TABLE_SEEDS)
def test_table_plan_lengths_equal_the_breadth_first_oracle(seed):
    part = random_part(seed)
    prob = table_problem(part, 24)
    r = orient_search(prob)
    sym = prob.start.symmetry
    want = bfs_orienting(part, [(TWO_PI * i / 24, None) for i in range(24)], symmetry=sym, max_depth=16)
    assert want is not None
    assert r.success, r.message
    assert len(r.actions) == want
    assert len(oracle_replay(part, [p for _, p in r.actions], sym)) == 1


@pytest.mark.parametrize("seed", SEEDS)
def test_conveyor_plan_lengths_equal_the_breadth_first_oracle(seed):
    part = random_part(seed)
    angles = [math.radians(a) for a in (15, 30, 45, 60, 75, 90)]
    prob = conveyor_problem(part, angles)
    r = orient_search(prob)
    sym = prob.start.symmetry
    want = bfs_orienting(part, conveyor_actions(angles), symmetry=sym, alternate=True, max_depth=16)
    assert r.success == (want is not None), r.message
    if want is None:
        return
    assert len(r.actions) == want
    sides = [p.side for _, p in r.actions]
    assert all(a != b for a, b in zip(sides, sides[1:]))
    assert len(oracle_replay(part, [p for _, p in r.actions], sym)) == 1


@pytest.mark.parametrize("seed", [0, 3, 5])
def test_rotation_keys_keep_the_optimum(seed):
    """Identifying states up to rotation by the direction step (72 directions) gives the same plan
    length as the plain search, and as the oracle with its own identification (gap sequences)."""
    part = random_part(seed, n_max=6)
    prob = table_problem(part, 72)
    a = orient_search(prob)
    sp = OrientationSpace(prob, reduce=False)
    b = orient_search(prob, space=sp)
    assert sp.delta is None and a.space.delta == pytest.approx(TWO_PI / 72)
    assert a.success and b.success
    assert len(a.actions) == len(b.actions)
    sym = prob.start.symmetry
    want = bfs_orienting(part, [(TWO_PI * i / 72, None) for i in range(72)], symmetry=sym, max_depth=16,
                         rotation=TWO_PI / 72)
    assert len(a.actions) == want
    assert b.nodes > a.nodes   # the identification does save states


def test_oracle_rotation_identification_equals_the_plain_oracle():
    for seed in (1, 2, 4):
        part = random_part(seed, n_max=6)
        acts = [(TWO_PI * i / 12, None) for i in range(12)]
        sym = detect_symmetry(part)
        assert bfs_orienting(part, acts, sym, rotation=TWO_PI / 12) == bfs_orienting(part, acts, sym)


def test_a_symmetric_part_needs_fewer_pushes_and_the_keys_fold_the_symmetry():
    sq = shapely.box(-1, -1, 1, 1)
    prob = table_problem(sq, 72)
    assert prob.start.symmetry == 4
    r = orient_search(prob)
    assert r.success and len(r.actions) == 1   # every stable edge of a square is the same class


def test_friction_interval_on_90_degree_fences_gives_the_frictionless_plan():
    """At α = 90° the effective push angle φ* is 0 for every μ, so the orientation map is the
    frictionless one: the same optimal plan length, and the unstable equilibria stay isolated."""
    for seed in (1, 6):
        part = random_part(seed)
        a = orient_search(table_problem(part, 24, mu=0.0))
        b = orient_search(table_problem(part, 24, mu=(0.0, 0.2)))
        assert a.success and b.success
        assert len(a.actions) == len(b.actions)


def test_orienting_with_friction_on_slanted_fences_equals_astar():
    """With a friction interval the maps are set-valued and slanted fences have starts that may
    translate: the orientation search and A* over full beliefs (on previews) agree."""
    from planner.search import astar_beliefs

    part = random_part(2, n_max=6)
    angles = [math.radians(a) for a in (30, 60, 90)]
    prob = conveyor_problem(part, angles, mu=(0.0, 0.3), depth=10)
    r = orient_search(prob)
    prob2 = SearchProblem(prob.start, prob.goal, prob.families, replay=False, settings=prob.settings)
    a = astar_beliefs(prob2)
    assert r.success == a.success
    if r.success:
        assert len(r.actions) == len(a.steps)


def test_applicability():
    part = random_part(1)
    prob = table_problem(part, 12)
    assert orienting_applicable(prob) is None
    from primitives.geometry import Disk

    disk = SearchProblem(Belief.make(Disk(1.0), shapely.Point(0, 0)), prob.goal, prob.families)
    assert "disk" in orienting_applicable(disk)
    pos = SearchProblem(prob.start, Goal(positions=shapely.box(0, 0, 1, 1), unique_orientation=1e-8), prob.families)
    assert "position" in orienting_applicable(pos)


def test_banned_edges_are_avoided():
    part = random_part(1)
    prob = table_problem(part, 24)
    r = orient_search(prob)
    banned = {(r.keys[0], r.actions[0][1])}
    r2 = orient_search(prob, banned=banned)
    assert r2.success and r2.actions[0][1] != r.actions[0][1]
    assert len(r2.actions) >= len(r.actions)


def test_heuristic_is_the_exact_orientation_distance():
    part = random_part(3)
    prob = table_problem(part, 24)
    h = OrientationHeuristic(prob)
    assert h.ok
    r = orient_search(prob)
    ctx = h.space.ctx_values[h.space.root_ctx]
    b = prob.start
    # along the optimal plan the distance drops by one per step, to 0 at the end
    assert h(b, ctx) == len(r.actions)
    for i, arcs in enumerate(r.beliefs, start=1):
        assert h(b.with_(orientations=arcs), ctx) == len(r.actions) - i
    assert all(h.covers(p, b) for _, p in r.actions)
    from primitives.fence.push import FencePush

    assert not h.covers(FencePush(0.1234, math.pi / 2, exclude=EXCLUDE), b)   # a direction not in the set


# ------------------------------------------------------------------ A* over full beliefs, for comparison
def test_astar_in_table_mode_prunes_and_agrees_with_the_orientation_search():
    """Table-fence previews keep the input's positions, so beliefs reached by different directions
    are compared by their orientations and dominance prunes, as on the conveyor; the orientation
    heuristic only cuts the work, never the optimum."""
    from planner.search import astar_beliefs

    part = random_part(4)
    prob = table_problem(part, 12)
    flat = SearchProblem(prob.start, prob.goal, prob.families, replay=False, settings=prob.settings)
    with_h = astar_beliefs(flat)
    without = astar_beliefs(flat, heuristic=False)
    r = orient_search(prob)
    assert with_h.success and without.success
    assert len(with_h.steps) == len(without.steps) == len(r.actions)
    assert without.stats.pruned > 0
    assert with_h.stats.heuristic == "orientation distances" and without.stats.heuristic == "1 off the goal"
    assert with_h.stats.expanded <= without.stats.expanded


def test_translations_nothing_can_see_make_one_node():
    """Without bounds, obstacles or a position goal, beliefs that differ by a translation are one node:
    the full outcomes of fences pushed in different directions leave the part at different places,
    yet the search prunes them."""
    from planner.search import astar_beliefs
    from planner.workspace import Workspace

    rect = shapely.box(-1.5, -0.5, 1.5, 0.5)
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("directions", [0.0, math.pi / 2, math.pi, 1.5 * math.pi]), ("exclude_equilibria", EXCLUDE)))
    b = Belief.make(rect, shapely.Point(0, 0), ArcSet.full(), symmetry=2)

    def run(bounds):
        st = SearchSettings(workspace=Workspace(bounds=bounds), limits=SearchLimits(max_depth=2, max_time=120))
        return astar_beliefs(SearchProblem(b, Goal(unique_orientation=1e-8), (fam,), st, lazy=False), heuristic=False)

    free, boxed = run(None), run((-1e4, -1e4, 1e4, 1e4))
    assert free.stats.duplicates + free.stats.pruned > boxed.stats.duplicates + boxed.stats.pruned
    assert free.success == boxed.success


def test_rotation_keys_name_exactly_the_rotations_by_the_direction_step():
    part = shapely.box(-1.5, -0.5, 1.5, 0.5)          # symmetry 2: period π, keys modulo 5° and π
    sp = OrientationSpace(table_problem(part, 72))
    assert sp.delta == pytest.approx(TWO_PI / 72) and sp.g == pytest.approx(TWO_PI / 72)
    rng = np.random.default_rng(2)
    step = TWO_PI / 72
    for _ in range(50):
        pts = rng.uniform(0, TWO_PI, int(rng.integers(1, 6)))
        k0 = sp.key_points(pts)
        for k in rng.integers(-80, 80, 5):
            assert sp.key_points(pts + k * step) == k0
        assert sp.key_points(pts + math.pi) == k0        # the part's symmetry
        assert sp.key_points(pts + step / 2) != k0        # half a step is not a symmetry of the actions
        if len(pts) > 1:
            moved = pts.copy()
            moved[0] += 0.01
            assert sp.key_points(moved) != k0


@pytest.mark.parametrize("seed", [0, 5])
def test_outcome_tables_equal_the_exact_image(seed):
    """The orientation search's per-orientation tables (pieces located by searchsorted, breakpoint
    values within 1e-11, undecided between 1e-11 and 1e-8) against the map's exact ``image`` (the
    orientations ``apply`` returns), at random orientations and at, and next to, every breakpoint."""
    from primitives.fence.push import FencePush

    part = random_part(seed)
    checked = {0: 0, 1: 0, 2: 0}
    for mu in (0.0, (0.0, 0.3)):
        prob = conveyor_problem(part, [math.radians(a) for a in (20, 55, 90)], mu=mu)
        sp = OrientationSpace(prob)
        rng = np.random.default_rng(seed)
        pts = list(rng.uniform(0, TWO_PI, 60))
        for a in range(len(sp.act_items)):
            bp = sp.bases[sp.act_base[a]].pointwise().breakpoints
            for b in bp[:12]:
                for off in (0.0, 1e-13, -1e-13, 3e-10, 2e-8, -5e-7):
                    pts.append((b + off + sp.act_shift[a]) % TWO_PI)
        u = sp.u_ids(np.array(pts))
        mask, flag = sp._tables()
        for a, (_, prim) in enumerate(sp.act_items):
            assert isinstance(prim, FencePush)
            base, d = sp.bases[sp.act_base[a]], sp.act_shift[a]
            for j, x in zip(u.tolist(), pts):
                f = int(flag[a, j])
                checked[f] += 1
                if f == 1:
                    continue
                img = base.image(ArcSet(((float(x), 0.0),)).shift(-d))
                if f == 2:
                    assert img is None
                else:
                    assert img is not None
                    eo = base.pointwise().edge_orientations
                    want = sorted(round(float(t) % TWO_PI, 9) for t, _ in img.arcs)
                    got = sorted(round(float(eo[e]) % TWO_PI, 9) for e in range(len(eo)) if int(mask[a, j]) >> e & 1)
                    assert got == want
    assert checked[0] > 100 and checked[1] > 0 and checked[2] > 0


def test_every_step_of_an_orienting_plan_carries_its_guaranteed_outcome():
    """``solve`` takes the orientation search for a goal without positions; the plan it returns is the
    replay's: each step's outcome is its primitive's ``apply`` of the step before (no preview), with a
    finite guaranteed push distance, a pusher path, a transit between table pushes, and orientations
    equal to the orientation search's (the map is exact), ending in the goal."""
    from planner.api import solve
    from planner.beliefs import orientation_spread
    from planner.workspace import Workspace

    part = random_part(0)
    prob = table_problem(part, 24)
    prob = SearchProblem(prob.start, prob.goal, prob.families,
                         settings=SearchSettings(workspace=Workspace(bounds=(-100.0, -100.0, 100.0, 100.0)),
                                                 limits=prob.settings.limits))
    r = orient_search(prob)
    res = solve(prob)
    assert r.success and res.success, res.message
    assert res.stats.algorithm == "orienting"
    assert len(res.steps) == len(r.actions)
    b = prob.start
    for i, (s, arcs) in enumerate(zip(res.steps, r.beliefs)):
        assert not s.preview and not s.outcome.detail.get("preview")
        want = s.primitive.apply(b)
        assert want.belief.orientations == s.outcome.belief.orientations
        assert want.belief.positions.equals(s.outcome.belief.positions)
        assert s.outcome.belief.orientations.modulo(TWO_PI / b.symmetry) == arcs.modulo(TWO_PI / b.symmetry)
        d = s.outcome.bounds["max_push_distance"]
        assert d.guaranteed and math.isfinite(d.value) and d.value >= 0
        assert s.outcome.pusher_path is not None
        assert (s.transit is not None) == (i > 0)
        b = s.outcome.belief
    assert orientation_spread(b.orientations, b.symmetry) <= math.radians(1e-6) + 1e-9


@pytest.mark.parametrize("mode", ["table", "conveyor"])
def test_subset_dominance_keeps_the_optimum_and_prunes(mode):
    """Not expanding a state that contains one already expanded (the maps are monotone, the goal
    is inherited by subsets) keeps every plan length equal to the plain breadth-first search (the
    oracle tests above run with it on), and does prune: fewer states expanded in total."""
    angles = [math.radians(a) for a in (15, 30, 45, 60, 75, 90)]
    pruned, exp_on, exp_off = 0, 0, 0
    for seed in (1, 2, 6, 7):
        part = random_part(seed)
        prob = table_problem(part, 24) if mode == "table" else conveyor_problem(part, angles)
        a = orient_search(prob)
        b = orient_search(prob, dominance=False)
        assert a.success == b.success, (a.message, b.message)
        assert b.pruned == 0
        if not a.success:
            continue
        assert len(a.actions) == len(b.actions)
        assert len(oracle_replay(part, [p for _, p in a.actions], prob.start.symmetry)) == 1
        pruned += a.pruned
        exp_on += a.expanded
        exp_off += b.expanded
    assert pruned > 0 and exp_on < exp_off


def test_a_push_that_may_not_end_is_banned_from_every_superset():
    """An ``unbounded`` ban (the push may not end from these orientations: a jam or an infinite push
    distance, which hold for every set containing them) keeps the primitive off every state whose
    orientations contain the banned set, in any context, and the search with dominance still finds
    the shortest plan of the banned problem (the same length as without dominance)."""
    part = random_part(3)
    angles = [math.radians(a) for a in (15, 30, 45, 60, 75, 90)]
    prob = conveyor_problem(part, angles)
    r = orient_search(prob)
    assert r.success and len(r.actions) >= 2
    okey, prim = r.keys[1][0], r.actions[1][1]
    assert okey and okey[0] != "arcs"
    ban = {(okey, prim)}
    a = orient_search(prob, unbounded=ban)
    b = orient_search(prob, unbounded=ban, dominance=False)
    assert a.success == b.success
    if a.success:
        assert len(a.actions) == len(b.actions) >= len(r.actions)
        for k, (_, p) in zip(a.keys, a.actions):
            if k[0] and k[0][0] != "arcs" and set(okey) <= set(k[0]):
                assert p != prim
    assert [p for _, p in a.actions] != [p for _, p in r.actions]
