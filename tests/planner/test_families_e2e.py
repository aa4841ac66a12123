"""End to end with the real primitive families: conveyor orienting against the μ = 0 BFS oracle,
the oracle against the fence map, washer pushes, friction making orienting impossible, and every
shipped scenario planned end to end (about 10 s in all on two cores).
"""
from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
import shapely
from oracles.orienting import bfs_orienting, push_function

from planner.api import load_scenario, plan
from planner.beliefs import orientation_spread
from planner.search import SearchProblem, SearchSettings, astar_beliefs
from primitives import ArcSet

SCEN = Path(__file__).resolve().parents[2] / "scenarios"
ORIENT = ["rectangle", "lbracket", "7gon"]


def conveyor_actions(angles):
    """World normal angles of the conveyor fences, from FencePush's documented convention:
    direction π, angle π − γ (left) or γ (right), front normal (sin α, −cos α) in the fence frame."""
    acts = []
    for g in angles:
        for side, alpha in (("left", math.pi - g), ("right", g)):
            n = np.array([math.sin(alpha), -math.cos(alpha)])
            world = -n  # rotated by the direction π
            acts.append((math.atan2(world[1], world[0]), side))
    return acts


def search_only(q):
    prob = SearchProblem(q.objects[0], q.goal, q.families, replay=False,
                         settings=SearchSettings(limits=q.settings.limits))
    return astar_beliefs(prob)


@pytest.mark.slow
@pytest.mark.parametrize("name", ORIENT)
def test_conveyor_orienting_matches_bfs_oracle(name):
    q = load_scenario(SCEN / f"fence_orient_{name}.toml")
    res = search_only(q)
    angles = {f.name: f.kwargs for f in q.families}["fence_push"]["angles"]
    expect = bfs_orienting(q.part, conveyor_actions(angles), symmetry=q.objects[0].symmetry, alternate=True)
    assert expect is not None
    assert res.success, res.message
    assert len(res.steps) == expect
    sides = [s.primitive.side for s in res.steps]
    assert all(a != b for a, b in zip(sides, sides[1:]))  # alternating sides
    final = res.steps[-1].outcome.belief
    assert orientation_spread(final.orientations, final.symmetry) <= 1e-6
    # the oracle replays the plan with its own push function: one orientation class left
    period = 2 * math.pi / q.objects[0].symmetry
    state = None
    for s in res.steps:
        p = s.primitive
        normal = math.atan2(math.cos(p.angle), -math.sin(p.angle))
        if state is None:
            from oracles.orienting import stable_flush_orientations

            state = set(round(t % period, 7) % round(period, 7) for t in stable_flush_orientations(q.part, normal))
        else:
            state = set(round(push_function(q.part, t, normal) % period, 7) % round(period, 7) for t in state)
    assert len(state) == 1
    assert final.orientations.modulo(period).contains(next(iter(state)), tol=1e-6)


@pytest.mark.parametrize("name", ORIENT)
def test_push_function_oracle_agrees_with_fence_map(name):
    """Two independent constructions of the frictionless push function (α = 90°)."""
    from primitives.fence.push_map import fence_push_map

    q = load_scenario(SCEN / f"fence_orient_{name}.toml")
    m = fence_push_map(q.part, math.pi / 2, 0.0, cm=(0.0, 0.0))
    rng = np.random.default_rng(1)
    for th in rng.uniform(0, 2 * math.pi, 200):
        mine = push_function(q.part, th, 0.0)
        img = m.image(ArcSet.point(th))
        assert mine is not None and len(img.arcs) == 1 and bool(img.contains(mine, tol=1e-7))


def test_friction_makes_orienting_from_any_orientation_impossible(tmp_path):
    """A friction interval on slanted fences: the effective push angle φ* sweeps a range, so every
    fence has whole arcs of starts that may translate (no isolated equilibria to exclude)."""
    text = (SCEN / "fence_orient_rectangle.toml").read_text().replace("mu_c = 0.0", "mu_c = 0.2")
    text = text.replace("angles = [15, 30, 45, 60, 75, 90]", "angles = [15, 30, 45, 60, 75]")
    assert "angles = [15, 30, 45, 60, 75]" in text
    f = tmp_path / "r.toml"
    f.write_text(text)
    q = load_scenario(f)
    res = search_only(q)
    assert not res.success and res.status == "no_plan"
    assert res.stats.discarded["unbounded"] == res.stats.generated + res.stats.discarded["unbounded"] > 0


@pytest.mark.slow
@pytest.mark.parametrize("mu, fences", [("[0.3, 0.3]", None), ("0.2", "[15, 30, 45, 60, 75, 90]")])
def test_orienting_with_friction_where_the_equilibria_are_isolated(tmp_path, mu, fences):
    """With the friction known exactly, or with a fence at 90° (φ* = 0 for every μ), the starts that may
    translate are isolated again: orienting from any orientation works under the same stated
    assumption as at μ = 0, and simulated worlds stay inside every guaranteed belief."""
    from simulator.replay import verify_plan

    text = (SCEN / "fence_orient_rectangle.toml").read_text().replace("mu_c = 0.0", f"mu_c = {mu}")
    if fences is None:
        text = text.replace("angles = [15, 30, 45, 60, 75, 90]", "angles = [15, 30, 45, 60, 75]")
    f = tmp_path / "r.toml"
    f.write_text(text)
    p = plan(load_scenario(f))
    assert p.success, p.message
    assert p.assumptions and "excluded_orientations" in p.assumptions[0]
    assert orientation_spread(p.final[0].orientations, 2) <= 1e-6
    if fences is not None:          # only the 90° fence has isolated equilibria here: it comes first
        assert abs(p.steps[0].params["angle"] - math.pi / 2) < 1e-12
    rep = verify_plan(p.to_json(), trials=12, seed=3)
    assert rep.success, rep.violations[:2]


def test_without_exclusion_orienting_from_any_is_unbounded(tmp_path):
    text = (SCEN / "fence_orient_rectangle.toml").read_text().replace("exclude_equilibria = 1e-4\n", "")
    f = tmp_path / "r.toml"
    f.write_text(text)
    res = search_only(load_scenario(f))
    assert not res.success and res.stats.discarded["unbounded"] > 0


def test_rectangle_orienting_full_plan_with_guarantees(tmp_path):
    q = load_scenario(SCEN / "fence_orient_rectangle.toml")
    p = plan(q)
    assert p.success, p.message
    assert len(p.steps) == 2
    for s in p.steps:
        assert s.bounds["max_push_distance"].guaranteed and math.isfinite(s.bounds["max_push_distance"].value)
        assert s.travel >= s.bounds["max_push_distance"].value  # the fence goes at least that far
    assert p.assumptions and "excluded_orientations" in p.assumptions[0]
    assert orientation_spread(p.final[0].orientations, 2) <= 1e-6
    assert p.stats["verified_steps"] == 2
    j = p.to_json()
    from planner.result import Plan

    # exact: the geometry is written with every digit (planner.wkt), and the layout recomputed on reading
    # from the read geometry is the written one, bit for bit
    assert Plan.from_json(j).to_json() == j


WASHER_PUSHES = """
schema_version = 1
name = "washer pinned by two fences"
mu_c = [0.1, 0.4]
[part]
radius = 1.0
[initial]
positions = { box = [0, 0, 3, 2] }
[goal]
point = [3.0, 2.0]
tolerance = 0.01
[workspace]
bounds = [-10, -10, 10, 10]
[primitives.fence_push]
directions = [0, 90, 180, 270]
[search]
max_depth = 3
"""


def test_two_perpendicular_fences_pin_a_washer(tmp_path):
    f = tmp_path / "w.toml"
    f.write_text(textwrap.dedent(WASHER_PUSHES))
    p = plan(load_scenario(f))
    assert p.success, p.message
    assert len(p.steps) == 2
    dirs = sorted(round(math.degrees(s.params["direction"])) % 360 for s in p.steps)
    assert dirs == [0, 90]
    final = p.final[0].positions
    # a fence at 90° translates a disk exactly in its normal coordinate: x = max x, y = max y
    assert final.distance(shapely.Point(3.0, 2.0)) < 1e-9 and final.length < 1e-9


@pytest.mark.parametrize("name", ["fence_orient_lbracket", "fence_orient_7gon", "washer_localize", "clear_lane",
                                  "box_align", "fence_align", "push_aside", "spiral_herding",
                                  "washer_boxes"])
@pytest.mark.slow
def test_shipped_scenario_plans(name):
    p = plan(load_scenario(SCEN / f"{name}.toml"))
    assert p.success, p.message
