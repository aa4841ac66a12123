"""Whole plans replayed in sampled worlds: ``simulator.replay.verify_plan`` and ``sensorless verify``.

Backends (serial, process pool, Dask ``LocalCluster``) must give identical
results for the same seed; a plan whose guaranteed belief is doctored (made
smaller than the truth) must be caught, with a world that replays.
"""
from __future__ import annotations

import json
import math
from functools import cache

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
                              message=out.message, travel=out.cost))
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
                    message=out.message, travel=out.cost)
    plan = Plan(success=True, status="success", message="", steps=[step], cost=1.0,
                travel=out.cost, initial=(b0,), final=(out.belief,))
    return plan.to_json()


def _strip(rep):
    return [(r["trial"], [(s["cm"], s["theta"]) for s in r["steps"]], len(r["violations"]))
            for r in rep.detail["trial_results"]]


@pytest.mark.slow
def test_push_aside_plan_verifies_and_backends_agree():
    text = push_aside_plan_json()
    serial = verify_plan(text, trials=30, seed=4)
    assert serial.success and serial.unsimulated == 0
    assert serial.steps == 2 and serial.per_step[0]["contact_length_max"] > 0
    pool = verify_plan(text, trials=30, seed=4, workers=2)
    assert pool.backend.startswith("process-pool")
    assert _strip(pool) == _strip(serial)
    # another seed gives other worlds
    other = verify_plan(text, trials=30, seed=5)
    assert _strip(other) != _strip(serial)


@pytest.mark.slow
def test_dask_backend_gives_identical_results():
    distributed = pytest.importorskip("dask.distributed")
    text = push_aside_plan_json()
    serial = verify_plan(text, trials=12, seed=9)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        rep = verify_plan(text, trials=12, seed=9, scheduler=cluster.scheduler_address)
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
    assert not rep.success
    v = rep.violations[0]
    assert v["step"] == 0 and "position" in v["reason"]
    again = replay_trial(text, v["world"]["seed"], v["world"]["trial"])
    assert again["violations"] and again["violations"][0]["cm"] == pytest.approx(v["cm"])


def test_fence_plan_verifies():
    text = fence_plan_json()
    if text is None:
        pytest.skip("the fence push is not guaranteed for this belief")
    rep = verify_plan(text, trials=25, seed=1)
    assert rep.success, rep.violations[:2]
    row = rep.per_step[0]
    assert row["family"] == "fence_push" and 0 < row["tightness"] <= 1 + 1e-4


# ------------------------------------------------------------------------------------------- CLI
@pytest.mark.slow
def test_cli_verify_exit_codes(tmp_path, capsys):
    plan = tmp_path / "plan.json"
    plan.write_text(push_aside_plan_json())
    assert main(["verify", str(plan), "--trials", "6", "--seed", "1", "--workers", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["trials"] == 6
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
