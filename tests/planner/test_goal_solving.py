"""Goals wherever the physics can reach: continuous parameters solved for the goal, previews for
every family, every returned step guaranteed, and no-plan messages that name their reasons."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.api import load_scenario, plan, solve
from planner.beliefs import orientation_spread
from planner.search import ActionFamily, Goal, SearchProblem
from primitives import ArcSet, Belief, Disk
from primitives.disk.herding import SpiralHerd
from primitives.disk.push_aside import PushAside
from primitives.fence.push import FencePush

SCEN = Path(__file__).resolve().parents[2] / "scenarios"


def _goal_point(q, xy, tol=0.05):
    return dataclasses.replace(q, goal=Goal(shapely.Point(xy).buffer(tol, quad_segs=16), q.goal.orientations,
                                            q.goal.unique_orientation))


def test_box_align_reaches_a_goal_point_no_least_travel_push_stops_at():
    q = load_scenario(SCEN / "box_align.toml")
    p = plan(q)
    assert p.success, p.message
    goal = shapely.Point(-6.0, 9.0)
    final = p.final[0]
    assert goal.buffer(0.05).covers(final.positions)
    assert orientation_spread(final.orientations, final.symmetry) <= 1e-6
    # the steps that place the box travel beyond their least guaranteed travel by more than the
    # tolerance: a push with the least travel would stop more than 0.05 short of the goal
    beyond = [s.params["travel"] - s.bounds["required_travel"].value for s in p.steps if s.params["travel"] is not None]
    assert len(beyond) >= 2 and min(beyond) > 0.05


@pytest.mark.parametrize("xy", [(8.0, 8.0), (12.0, -3.0), (1.5, 1.5)])
def test_box_reaches_goal_points_around_the_table(xy):
    q = _goal_point(load_scenario(SCEN / "box_align.toml"), xy)
    p = plan(q)
    assert p.success, p.message
    assert shapely.Point(xy).buffer(0.05 + 1e-9).covers(p.final[0].positions)


def test_washer_among_boxes_is_brought_to_the_goal():
    q = load_scenario(SCEN / "washer_boxes.toml")
    p = plan(q)
    assert p.success, p.message
    assert shapely.Point(9, -6).buffer(0.1).covers(p.final[0].positions)
    for s in p.steps:
        if s.family == "fence_push":
            assert s.travel >= s.bounds["required_travel"].value


def test_every_step_of_a_plan_carries_its_guaranteed_outcome():
    q = load_scenario(SCEN / "box_align.toml")
    prob = SearchProblem(q.objects[0], q.goal, q.families, q.settings)
    res = solve(prob)
    assert res.success
    for i, s in enumerate(res.steps):
        assert not s.preview and not s.outcome.detail.get("preview")
        assert s.outcome.success and s.outcome.pusher_path is not None
        assert (s.transit is not None) == (i > 0)   # the pusher starts anywhere: the first transit is free
        assert s.outcome.bounds["max_push_distance"].guaranteed
        assert math.isfinite(s.outcome.bounds["max_push_distance"].value)


# ------------------------------------------------------------------ the families' goal solving
def test_fence_travel_solved_for_a_disk_goal():
    b = Belief.make(Disk(1.0), shapely.box(0, 0, 2, 1), mu_c=0.3)
    goal = shapely.Point(7.3, 0.5).buffer(0.2)
    cands = FencePush.goal_candidates(b, goal, directions=[0.0, math.pi])
    assert len(cands) == 1   # the goal lies beyond the least travel along +x only
    out = cands[0].apply(b)
    xs = shapely.get_coordinates(out.belief.positions)[:, 0]
    assert np.allclose(xs, 7.3)   # a 90° fence leaves a disk at exactly its final line plus its radius
    assert FencePush.goal_candidates(b, goal, directions=[0.0], travel=3.0) == []   # a fixed travel stays


def test_spiral_solved_for_the_goal():
    b = Belief.make(Disk(1.0), shapely.Point(0, 0).buffer(12), mu_c=0.25)
    goal = shapely.Point(3, -2).buffer(0.8, quad_segs=16)
    (s,) = SpiralHerd.goal_candidates(b, goal)
    out = s.apply(b)
    assert out.success and goal.covers(out.belief.positions)
    # a goal smaller than the limiting radius allows is out of a spiral's reach
    assert SpiralHerd.goal_candidates(b, shapely.Point(3, -2).buffer(0.1)) == []
    pv = s.preview(b)
    assert pv.detail["positions"] == "superset" and pv.belief.positions.equals(out.belief.positions)
    assert pv.swept_region.equals(out.swept_region)


def test_push_aside_offset_solved_for_the_goal():
    b = Belief.make(Disk(1.0), shapely.box(-0.5, 0.3, 0.5, 0.7), mu_c=0.25)
    goal = shapely.Point(3.0, 1.0).buffer(0.3)
    cands = PushAside.goal_candidates(b, goal, directions=[0.0, math.pi])
    assert cands
    for p in cands:
        out = p.apply(b)
        assert out.success
        ys = shapely.get_coordinates(out.belief.positions)[:, 1]
        assert np.all(np.abs(ys - 1.0) < 1e-6)   # tangent to the stroke at the goal's lateral middle


@settings(max_examples=25, deadline=None)
@given(x0=st.floats(-3, 3), y0=st.floats(0.08, 0.6), w=st.floats(0.05, 1.5), h=st.floats(0.01, 0.3),
       d=st.sampled_from([0.0, math.pi, 1.0, -2.0]), mu=st.sampled_from([0.1, 0.25, 0.5]))
def test_push_aside_preview_contains_apply(x0, y0, w, h, d, mu):
    """The coarse-strip preview's final region contains apply's (the per-strip bounds only loosen)."""
    box = shapely.affinity.rotate(shapely.box(x0, y0, x0 + w, y0 + h), d, origin=(0, 0), use_radians=True)
    b = Belief.make(Disk(1.0), box, mu_c=mu)
    for p in PushAside.candidates(b, directions=[d]):
        out = p.apply(b)
        pv = p.preview(b)
        if pv is None:
            continue
        assert out.success
        assert pv.belief.positions.buffer(1e-9).covers(out.belief.positions)


# ------------------------------------------------------------------ no-plan messages
def test_no_plan_message_names_jamming_fences_and_what_helps(tmp_path):
    text = """
schema_version = 1
name = "hex nut"
mu_c = [0, 0.2]
[part]
polygon = [[1, 0], [0.5, 0.8660254037844386], [-0.5, 0.8660254037844386], [-1, 0], [-0.5, -0.8660254037844386],
           [0.5, -0.8660254037844386]]
[initial]
positions = { point = [0, 0] }
orientations = "any"
[goal]
orientations = "unique"
[primitives.fence_push]
angles = ANGLES
alternate = true
exclude_equilibria = 1e-3
[search]
max_depth = 8
"""
    f = tmp_path / "nut.toml"
    f.write_text(text.replace("ANGLES", "[15, 30, 45, 60, 75]"))
    p = plan(load_scenario(f))
    assert not p.success
    assert "may jam" in p.message and "15°–75°" in p.message and "μ in [0, 0.2]" in p.message
    assert "90° fence" in p.message
    # with the 90° fences the unstable equilibria are isolated for every μ: one fence orients the nut
    f.write_text(text.replace("ANGLES", "[15, 30, 45, 60, 75, 90]"))
    p = plan(load_scenario(f))
    assert p.success, p.message
    assert len(p.steps) == 1 and abs(p.steps[0].params["gamma"] - math.pi / 2) < 1e-12
    assert p.assumptions and "excluded_orientations" in p.assumptions[0]


def test_no_plan_message_names_collisions_and_transits():
    q = load_scenario(SCEN / "washer_boxes.toml")
    ws = dataclasses.replace(q.settings.workspace, bounds=(-9.5, -9.5, 9.5, 9.5))
    q2 = dataclasses.replace(q, settings=dataclasses.replace(q.settings, workspace=ws),
                             goal=Goal(shapely.Point(5, -5).buffer(0.1, quad_segs=16)))
    p = plan(q2)
    assert not p.success
    assert "why:" in p.message and ("swept region" in p.message or "transit" in p.message)
    assert "would help" in p.message


def test_orienting_no_plan_says_how_close_it_came():
    """A rectangle pushed only by fences 180° apart keeps both of its flush orientation classes (long
    and short side): the search explores everything and says so."""
    rect = shapely.box(-1.5, -0.5, 1.5, 0.5)
    b = Belief.make(rect, shapely.Point(0, 0), ArcSet.full(), symmetry=2)
    fam = ActionFamily("fence_push", FencePush, (("directions", [0.0, math.pi]), ("exclude_equilibria", 1e-6)))
    res = solve(SearchProblem(b, Goal(unique_orientation=1e-8), (fam,)))
    assert not res.success
    assert "cannot tell apart" in res.message and "2 orientation classes" in res.message


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(0.1, math.pi - 0.1), a=st.floats(-1.5, 1.5), w=st.floats(0.0, 0.8),
       lo=st.floats(0.0, 0.5), span=st.floats(0.0, 1.0))
def test_frictions_that_may_jam_equal_a_brute_force_scan(alpha, a, w, lo, span):
    """The frictions whose effective push angle φ*(μ) = clip(π/2 − α, −atan μ, atan μ) falls in an
    interval of angles, against a dense scan of μ (the explanation's "μ in [..]")."""
    from primitives.fence.push import _friction_of_angles

    mu = (lo, lo + span)
    g0 = math.pi / 2 - alpha
    got = _friction_of_angles(a, a + w, g0, mu)
    ms = np.linspace(mu[0], mu[1], 2001)
    phi = np.clip(g0, -np.arctan(ms), np.arctan(ms))
    inside = ms[(phi >= a - 1e-12) & (phi <= a + w + 1e-12)]
    if got is None:
        assert len(inside) == 0 or (inside.max() - inside.min()) < 2 * span / 2000 + 1e-9
    else:
        step = span / 2000 + 1e-9
        assert len(inside) == 0 or (got[0] <= inside.min() + step and got[1] >= inside.max() - step)
        # and nothing outside the scan's range: the ends are frictions that do reach the interval
        for m in got:
            p = float(np.clip(g0, -math.atan(m), math.atan(m)))
            assert a - 1e-9 <= p <= a + w + 1e-9


def test_fence_travel_solved_on_the_disk_support_is_the_footprints():
    """The travel that centres the final normal coordinates on the goal does not depend on the support
    (they are h0 + T sin α + height_e): solved on the disk's outcome it equals the one solved on the
    footprint's own outcome, and the footprint push with it succeeds and lies in the disk push's region."""
    b = Belief.make(shapely.box(-1, -0.5, 1, 0.5), shapely.box(0, 0, 1, 1), ArcSet.from_arcs([(0.6, 1.2)]),
                    mu_c=0.2)
    goal = shapely.box(9, -5, 10, 6)
    (c,) = FencePush.goal_candidates(b, goal, directions=[0.0], support="footprint")
    assert c.support == "footprint"
    own = FencePush(0.0, support="footprint").apply(b)
    pn = shapely.get_coordinates(own.belief.positions)[:, 0]          # the front normal is +x at 90°
    t_own = own.bounds["required_travel"].value + (9.5 - 0.5 * (pn.max() + pn.min()))
    assert c.travel == pytest.approx(t_own, rel=1e-12, abs=1e-12)
    out = c.apply(b)
    assert out.success and goal.covers(out.belief.positions)
    wide = dataclasses.replace(c, support="disk").apply(b)
    assert wide.belief.positions.buffer(1e-9).covers(out.belief.positions)
    assert out.bounds["required_travel"].value <= wide.bounds["required_travel"].value
