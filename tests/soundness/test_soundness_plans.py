"""Whole plans replayed in sampled worlds: ``simulator.replay.verify_plan`` and ``sensorless verify``.

Backends (serial, process pool, Dask ``LocalCluster``) must give identical
results for the same seed; a plan whose guaranteed belief is doctored (made
smaller than the truth) must be caught, with a world that replays.
"""
from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import shapely

from planner.cli import main
from simulator.replay import replay_trial, verify_plan


@cache
def push_aside_plan_json() -> str:
    """Two push-aside strokes on a disk, built through the primitive contract (no search)."""
    from planner.result import Plan, PlanStep
    from primitives.contract import Belief
    from primitives.disk.push_aside import PushAside
    from primitives.geometry import Disk

    b0 = Belief.make(Disk(1.0), shapely.box(-0.5, 0.3, 0.5, 0.7), mu_c=0.25)
    steps, b = [], b0
    for prim in (PushAside((-4.0, 0.0), 0.0, 10.0), PushAside((9.0, 1.4), math.pi, 18.0)):
        out = prim.apply(b)
        assert out.success, out.message
        steps.append(PlanStep(object=0, family=prim.family, params=prim.params(), pusher_path=out.pusher_path,
                              transit=None, transit_length=0.0, cost=1.0, belief=out.belief, bounds=out.bounds,
                              message=out.message, travel=out.cost, detail=dict(out.detail)))
        b = out.belief
    plan = Plan(success=True, status="success", message="", steps=steps, cost=2.0,
                travel=sum(s.travel for s in steps), initial=(b0,), final=(b,))
    return plan.to_json()


@cache
def fence_plan_json():
    from planner.result import Plan, PlanStep
    from primitives.arcs import ArcSet
    from primitives.contract import Belief
    from primitives.fence.push import FencePush

    tri = np.array([(-1.0, -0.6), (1.2, -0.4), (-0.2, 1.0)])
    tri = tri - tri.mean(axis=0)
    b0 = Belief.make(tri, shapely.box(0, 0, 1, 0.5), ArcSet.from_arcs([(0.2, 0.5)]), mu_c=0.2)
    prim = FencePush(direction=0.3, angle=math.pi / 2)
    out = prim.apply(b0)
    if not out.success:
        return None
    step = PlanStep(object=0, family=prim.family, params=prim.params(), pusher_path=out.pusher_path,
                    transit=None, transit_length=0.0, cost=1.0, belief=out.belief, bounds=out.bounds,
                    message=out.message, travel=out.cost, detail=dict(out.detail))
    plan = Plan(success=True, status="success", message="", steps=[step], cost=1.0,
                travel=out.cost, initial=(b0,), final=(out.belief,))
    return plan.to_json()


def _strip(rep):
    return [(r["trial"], [(s["cm"], s["theta"]) for s in r["steps"]], len(r["violations"]))
            for r in rep.detail["trial_results"]]


@pytest.mark.slow
def test_push_aside_plan_verifies_and_backends_agree():
    text = push_aside_plan_json()
    serial = verify_plan(text, trials=12, seed=4)
    assert serial.success and not serial.not_verified
    assert serial.steps == 2 and serial.per_step[0]["bounds"]["encounter_max_used"]["observed"] > 0
    pool = verify_plan(text, trials=12, seed=4, workers=2)
    assert pool.backend.startswith("process-pool")
    assert _strip(pool) == _strip(serial)          # adversarial trials included: their tables are deterministic
    # another seed gives other worlds
    other = verify_plan(text, trials=12, seed=5, adversarial=False)
    assert _strip(other) != _strip(verify_plan(text, trials=12, seed=4, adversarial=False))


@pytest.mark.slow
def test_dask_backend_gives_identical_results():
    distributed = pytest.importorskip("dask.distributed")
    text = push_aside_plan_json()
    serial = verify_plan(text, trials=8, seed=9, adversarial=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        rep = verify_plan(text, trials=8, seed=9, scheduler=cluster.scheduler_address, adversarial=False)
    assert rep.backend.startswith("dask:")
    assert _strip(rep) == _strip(serial)


def test_doctored_plan_is_caught_and_replays():
    """Shrink a guaranteed belief: the verifier must report violations with replayable worlds."""
    data = json.loads(push_aside_plan_json())
    g = shapely.from_wkt(data["steps"][0]["belief"]["positions"])
    x0, y0, x1, y1 = g.bounds
    data["steps"][0]["belief"]["positions"] = shapely.box(x0, y0 - 1e-3, 0.5 * (x0 + x1), y1 + 1e-3).wkt
    text = json.dumps(data)
    rep = verify_plan(text, trials=20, seed=2)
    assert not rep.success and rep.status == "violation"
    v = rep.violations[0]
    assert v["step"] == 0 and "position outside" in v["reason"]
    assert not v["checks"]["position"]["ok"] and v["checks"]["position"]["excess"] > 0
    again = replay_trial(text, v["world"]["seed"], v["world"]["trial"])
    assert again["violations"] and again["violations"][0]["cm"] == pytest.approx(v["cm"])


def test_fence_plan_verifies():
    text = fence_plan_json()
    if text is None:
        pytest.skip("the fence push is not guaranteed for this belief")
    rep = verify_plan(text, trials=25, seed=1)
    assert rep.success, (rep.violations[:2], rep.not_verified[:2])
    row = rep.per_step[0]
    assert row["family"] == "fence_push" and row["fence"]["stated"]
    t = row["bounds"]["max_push_distance"]["tightness"]
    assert 0.9 < t <= 1 + 1e-4          # adversarial trials approach the bound


# ------------------------------------------------------------------------------------------- CLI
@pytest.mark.slow
def test_cli_verify_exit_codes(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    plan.write_text(push_aside_plan_json())
    copy = tmp_path / "verified.json"
    assert main(["verify", str(plan), "--trials", "6", "--seed", "1", "--workers", "1", "--json",
                 "--out", str(copy)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["trials"] == 6
    assert json.loads(copy.read_text()) == json.loads(plan.read_text())     # --out: the plan verified
    assert main(["verify", str(plan), "--trials", "2", "--out", str(tmp_path / "x.txt")]) == 2
    assert "--out" in capsys.readouterr().err
    # bad input: exit 2 with one line naming the field
    assert main(["verify", str(tmp_path / "missing.json"), "--trials", "3"]) == 2
    assert main(["verify", str(plan), "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err
    assert main(["verify", str(plan), "--trials", "2", "--animate", str(tmp_path / "x.avi")]) == 2
    # a tampered plan (a step's belief moved away) is bad input for the CLI, not a verification result
    # (issue 15): exit 2, one line naming the step
    data = json.loads(push_aside_plan_json())
    data["steps"][1]["belief"]["positions"] = shapely.Point(100, 100).buffer(0.1).wkt
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["verify", str(bad), "--trials", "4", "--seed", "3", "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "steps[1].belief" in err[0]
    # the simulator itself still finds the violation in that plan, and the reported trial replays
    rep = verify_plan(json.dumps(data), trials=4, seed=3, workers=1)
    assert not rep.success and rep.violations
    assert replay_trial(json.dumps(data), 3, rep.violations[0]["world"]["trial"])["violations"]


@pytest.mark.slow
def test_cli_verify_animation(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    plan.write_text(push_aside_plan_json())
    gif = tmp_path / "run.gif"
    assert main(["verify", str(plan), "--trials", "2", "--workers", "1", "--animate", str(gif)]) == 0
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames > 10
    import shutil

    if shutil.which("ffmpeg") is None:
        assert main(["verify", str(plan), "--trials", "2", "--animate", str(tmp_path / "run.mp4")]) == 2
        assert "ffmpeg" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------- shipped plans
SCENARIOS = sorted((Path(__file__).resolve().parents[2] / "scenarios").glob("*.toml"))
TRIALS = 12          # per form: 24 seeded trials per scenario, half of them adversarial


def _json_run(capsys, argv):
    code = main(argv)
    out = capsys.readouterr().out
    return code, json.loads(out)


def _clean(rep, n):
    """A report of ``n`` trials with no violation and every trial verified through every step."""
    assert rep["success"] and rep["status"] == "verified", (rep["violations"][:2], rep["not_verified"][:2])
    assert rep["trials"] == n and not rep["violations"] and not rep["not_verified"]
    assert sum(r["adversarial_trials"] for r in rep["per_step"]) == n // 2
    assert all(r["verified"] == r["trials"] for r in rep["per_step"])


@pytest.mark.slow
@pytest.mark.parametrize("scenario", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_shipped_scenario_verifies(scenario, tmp_path, capsys):
    """Each shipped scenario's plan: no violation and every trial verified, as ``verify SCENARIO`` (which
    plans, and writes the plan it verified with ``--out``) and as ``verify PLAN.json`` of that file with
    other seeds (random and adversarial trials). The plan file also validates against the plan schema."""
    plan = tmp_path / "plan.json"
    code, rep = _json_run(capsys, ["verify", str(scenario), "--trials", str(TRIALS), "--seed", "11", "--workers", "1",
                                   "--json", "--out", str(plan)])
    assert code == 0
    _clean(rep, TRIALS)
    doc = json.loads(plan.read_text())
    jsonschema = pytest.importorskip("jsonschema")
    from planner.plan_schema import plan_json_schema

    jsonschema.validate(doc, plan_json_schema())
    code, rep2 = _json_run(capsys, ["verify", str(plan), "--trials", str(TRIALS), "--seed", "12", "--workers", "1",
                                    "--json"])
    assert code == 0
    _clean(rep2, TRIALS)
    assert rep2["steps"] == len(doc["steps"]) == rep["steps"]
    # every fence step is read from its own record, nothing reconstructed
    assert not [n for n in rep2["detail"]["notes"] if "reconstructed" in n]


def _planned(name, tmp_path):
    plan = tmp_path / f"{name}.json"
    src = Path(__file__).resolve().parents[2] / "scenarios" / f"{name}.toml"
    assert main(["plan", str(src), "--out", str(plan)]) == 0
    return json.loads(plan.read_text())


def _orientation_chains(text, trials, seed):
    """Every trial's orientation after each step (degrees in [0, 360)), random trials only."""
    rep = verify_plan(text, trials=trials, seed=seed, workers=1, adversarial=False)
    assert rep.success, (rep.violations[:2], rep.not_verified[:2])
    return [[math.degrees(s["theta"]) % 360.0 for s in r["steps"]] for r in rep.detail["trial_results"]]


def _near(a, b, tol=0.5):
    return abs(math.remainder(a - b, 360.0)) <= tol


def _with_fences(data, angles):
    """The plan ``data`` with its fence steps' angles replaced, every step re-applied through the primitive
    contract from the plan's initial belief (its guaranteed outcomes, not the file's)."""
    import dataclasses

    from planner.result import Plan
    from primitives.fence.push import FencePush

    plan = Plan.from_json(json.dumps(data))
    belief, steps = plan.initial[0], []
    for st, angle in zip(plan.steps, angles, strict=True):
        prim = FencePush(**dict(st.params, angle=angle))
        out = prim.apply(belief)
        assert out.success, out.message
        steps.append(dataclasses.replace(st, params=prim.params(), pusher_path=out.pusher_path, belief=out.belief,
                                         bounds=out.bounds, message=out.message, travel=out.cost,
                                         detail=dict(out.detail)))
        belief = out.belief
    assert len(belief.orientations.arcs) == 1      # the replayed plan orients the part
    plan = dataclasses.replace(plan, steps=steps, final=(belief,), travel=sum(s.travel for s in steps))
    return json.loads(plan.to_json())


def test_the_lbracket_and_rectangle_plans_replay_to_the_independent_orientations(tmp_path, capsys):
    """The L-bracket: an independent physics engine replaying the shipped plan took every world along the chain
    268.6 -> 328.6 -> 30 -> 90 degrees from the starts that first settle at 268.6 (issue 12), and every world to
    90 degrees. The rectangle (2-fold): every world ends at one orientation modulo 180 degrees (the goal is a
    unique orientation) on an edge flush with the last fence."""
    lb = _planned("fence_orient_lbracket", tmp_path)
    capsys.readouterr()
    fences = [(round(math.degrees(s["params"]["direction"]), 6), round(math.degrees(s["params"]["angle"]), 6))
              for s in lb["steps"]]
    replayed = [(180.0, 60.0), (180.0, 120.0), (180.0, 30.0), (180.0, 90.0)]
    if fences != replayed:                 # the search now prefers another plan: the replayed one, step by step
        lb = _with_fences(lb, [math.radians(a) for _, a in replayed])
    chains = _orientation_chains(json.dumps(lb), 24, 3)
    assert all(_near(c[-1], 90.0) for c in chains), chains
    through = [c for c in chains if _near(c[0], 268.6)]
    assert through, chains                 # the seed's starts include that basin
    for c in through:
        assert all(_near(a, b) for a, b in zip(c, (268.6, 328.6, 30.0, 90.0), strict=True)), c
    rect = _planned("fence_orient_rectangle", tmp_path)
    capsys.readouterr()
    ends = [c[-1] % 180.0 for c in _orientation_chains(json.dumps(rect), 16, 3)]
    final = [math.degrees(a) % 180.0 for a, _ in rect["final"][0]["orientations"]]
    assert all(any(_near(e, f) for f in final) for e in ends) and max(ends) - min(ends) < 0.5, (ends, final)


def test_a_plan_with_a_belief_shrunk_below_the_truth_is_caught(tmp_path, capsys):
    """The L-bracket's second fence with its guaranteed position pieces cut to their middle hundredths
    (the parts end spread over a few tenths along each piece)."""
    data = _planned("fence_orient_lbracket", tmp_path)
    capsys.readouterr()
    st = data["steps"][1]["belief"]

    def middle(wkt):
        g = shapely.from_wkt(wkt)
        parts = list(getattr(g, "geoms", [g]))
        cut = [shapely.LineString([p.interpolate(0.495, normalized=True), p.interpolate(0.505, normalized=True)])
               for p in parts]
        return shapely.MultiLineString(cut).wkt if len(cut) > 1 else cut[0].wkt

    st["positions"] = middle(st["positions"])
    for p in st.get("pieces") or []:
        p["positions"] = middle(p["positions"])
    rep = verify_plan(json.dumps(data), trials=16, seed=3, adversarial=False)
    assert not rep.success
    assert any(v["step"] == 1 and not v["checks"]["position"]["ok"] for v in rep.violations)
    v = next(v for v in rep.violations if v["step"] == 1)
    # both checks are reported, with their excess
    assert {"position", "orientation"} <= set(v["checks"]) and v["checks"]["orientation"]["ok"]
    again = replay_trial(json.dumps(data), v["world"]["seed"], v["world"]["trial"], adversarial=False)
    assert any(w["step"] == 1 for w in again["violations"])


def test_symmetry_is_taken_from_the_shape_not_the_plan(tmp_path, capsys):
    """A rectangle declared 4-fold: the first fence's four final orientations collapse to one class mod 90°
    and the plan claims one orientation. The shape is 2-fold, so the verifier catches it."""
    data = _planned("fence_orient_rectangle", tmp_path)
    capsys.readouterr()
    data["symmetry"] = 4
    st = data["steps"][0]
    keep = st["belief"]["orientations"][0][0]
    st["belief"]["orientations"] = [[keep, keep], [keep + math.pi, keep + math.pi]]
    st["belief"]["pieces"] = [p for p in st["belief"]["pieces"]
                              if abs(math.remainder(p["orientation"] - keep, math.pi)) < 1e-9]
    data["steps"] = data["steps"][:1]
    rep = verify_plan(json.dumps(data), trials=16, seed=5, adversarial=False)
    assert rep.symmetry == 2 and not rep.success
    assert any(not v["checks"]["orientation"]["ok"] for v in rep.violations if "orientation" in v["checks"])


def test_a_step_of_an_unknown_family_makes_the_file_invalid(tmp_path, capsys):
    data = json.loads(push_aside_plan_json())
    for s in data["steps"]:
        s["family"] = "teleport"
    bad = tmp_path / "teleport.json"
    bad.write_text(json.dumps(data))
    assert main(["verify", str(bad), "--trials", "3", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "steps[0].family" in err and "teleport" in err


def test_a_fence_shorter_than_the_plan_needs_is_caught(tmp_path, capsys):
    """The box's first fence cut to 40% of its required length: contacts leave the fence."""
    data = _planned("box_align", tmp_path)
    capsys.readouterr()
    rec = data["steps"][0]["fence"]
    a, b = np.asarray(rec["front_start"]), np.asarray(rec["front_end"])
    mid_a, mid_b = a.mean(axis=0), b.mean(axis=0)
    t = np.asarray(rec["tangent"])
    half = 0.2 * rec["required_length"]
    rec["front_start"] = [(mid_a - half * t).tolist(), (mid_a + half * t).tolist()]
    rec["front_end"] = [(mid_b - half * t).tolist(), (mid_b + half * t).tolist()]
    rec["length"] = 2 * half
    rep = verify_plan(json.dumps(data), trials=16, seed=6, adversarial=False)
    assert not rep.success
    off = [v for v in rep.violations if v["step"] == 0 and "contact_on_fence" in v["checks"]
           and not v["checks"]["contact_on_fence"]["ok"]]
    assert off or rep.not_verified


def test_success_needs_every_trial_verified():
    """A report with a trial that could not be simulated is not a success, even without violations."""
    from simulator.replay import VerifyReport

    rep = VerifyReport(trials=3, seed=0, steps=1, violations=[], not_verified=[{"trial": 1, "step": 0,
                       "family": "fence_push", "reason": "x"}], per_step=[], tightness={}, backend="serial")
    assert not rep.success and rep.status == "not_verified"
    assert VerifyReport(trials=3, seed=0, steps=1, violations=[], not_verified=[], per_step=[], tightness={},
                        backend="serial").success


def test_a_successful_plan_is_held_to_its_goal(tmp_path, capsys):
    """The goal is checked on the final states: the push-aside plan with its goal region moved away from the
    washer's reachable positions, and the rectangle cut after its first fence (two orientations modulo 180
    degrees remain, 90 degrees apart, against the goal's claim of one) are both caught."""
    data = _planned("push_aside", tmp_path)
    capsys.readouterr()
    data["goal"]["positions"] = shapely.box(50, 50, 51, 51).wkt
    rep = verify_plan(json.dumps(data), trials=6, seed=1, workers=1, adversarial=False)
    goal = [v for v in rep.violations if v["family"] == "goal"]
    assert not rep.success and len(goal) == 6 and all(not v["checks"]["goal_position"]["ok"] for v in goal)
    assert all(v["checks"]["goal_position"]["distance"] > 40 for v in goal)
    rect = _planned("fence_orient_rectangle", tmp_path)
    capsys.readouterr()
    assert rect["goal"]["unique_orientation"] is not None
    rect["steps"] = rect["steps"][:1]
    rect["final"] = [rect["steps"][0]["belief"]]
    rep = verify_plan(json.dumps(rect), trials=16, seed=2, workers=1, adversarial=False)
    assert not rep.success
    assert [v for v in rep.violations if "goal_unique_orientation" in v["checks"]]
    rect["success"] = False          # an unsuccessful plan claims no goal
    assert verify_plan(json.dumps(rect), trials=16, seed=2, workers=1, adversarial=False).success
