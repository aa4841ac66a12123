"""``sensorless verify``: run a plan (or a scenario, planned first) in many simulated worlds.

Each trial samples a concrete world -- initial pose inside the plan's initial
belief, support distribution, pusher-part friction inside the stated
interval -- executes every step with the independent quasi-static simulator
(:mod:`simulator`) and checks that the state after each step lies in the
step's guaranteed belief.

Exit codes: 0 no violation, 1 at least one violation, 2 bad input.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

__all__ = ["register", "verify_cmd"]


def _load(target: Path, seed: int):
    """Plan JSON text from a plan file or a scenario (planned first)."""
    from primitives.errors import InputError

    if not target.exists():
        raise InputError("(file)", "no such file", str(target))
    text = target.read_text(encoding="utf-8")
    if target.suffix.lower() == ".json":
        from planner.result import Plan

        plan = Plan.from_json(text, str(target))
        return plan, plan.to_json()
    from planner.api import load_scenario
    from planner.api import plan as make_plan

    query = load_scenario(target)
    result = make_plan(query)
    if not result.success:
        typer.echo(f"error: {target}: no plan to verify ({result.status}: {result.message})", err=True)
        raise SystemExit(1)
    return result, result.to_json()


def _bar():
    import time

    state = {"t0": time.perf_counter(), "last": -1.0}

    def progress(done: int, total: int):
        now = time.perf_counter()
        if done < total and now - state["last"] < 0.2:
            return
        state["last"] = now
        w = 30
        k = int(w * done / max(total, 1))
        sys.stderr.write(f"\r  verifying [{'#' * k}{'.' * (w - k)}] {done}/{total} trials, "
                         f"{now - state['t0']:.1f} s")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return progress


def verify_cmd(
    target: Path = typer.Argument(..., help="plan JSON (from 'sensorless plan --out') or a scenario TOML"),
    trials: int = typer.Option(100, "--trials", help="number of simulated trials"),
    seed: int = typer.Option(0, "--seed", help="seed of the trials (trial i uses SeedSequence(seed).spawn(...)[i])"),
    workers: int = typer.Option(0, "--workers", help="worker processes (0: one per CPU, 1: in this process)"),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address (needs the [cluster] extra)"),
    json_out: bool = typer.Option(False, "--json", help="print the report as JSON"),
    animate: Path | None = typer.Option(None, "--animate", help="render one execution to a .gif or .mp4"),
    replay: int | None = typer.Option(None, "--replay", help="re-run only this trial (from a violation report)"),
):
    """Verify a plan's guarantees against the quasi-static simulator; exit 1 on any violation."""
    import os

    from primitives.errors import InputError

    if trials < 1:
        raise InputError("--trials", f"must be at least 1, got {trials}")
    if workers < 0:
        raise InputError("--workers", f"must be non-negative, got {workers}")
    if animate is not None and animate.suffix.lower() not in (".gif", ".mp4"):
        raise InputError("--animate", f"must end in .gif or .mp4, got {animate.name!r}")
    if animate is not None and animate.suffix.lower() == ".mp4":
        from simulator.animate import check_writer

        check_writer(animate)
    from planner.plan_check import check_verify_request

    check_verify_request(target, trials=trials, replay=replay, seed=seed)  # limits, the file, the plan: exit 2
    plan, text = _load(target, seed)
    from simulator.replay import replay_trial, verify_plan

    if replay is not None:
        res = replay_trial(text, seed, replay)
        typer.echo(json.dumps(res, indent=2, default=float))
        raise SystemExit(1 if res["violations"] else 0)
    nw = workers if workers > 0 else (os.cpu_count() or 1)
    rep = verify_plan(text, trials=trials, seed=seed, workers=nw if scheduler is None else 0,
                      scheduler=scheduler, progress=_bar())
    out = rep.to_dict()
    out.pop("detail", None)
    if json_out:
        typer.echo(json.dumps(out, indent=2, default=float))
    else:
        typer.echo(f"verified {rep.trials} trials x {rep.steps} steps (seed {rep.seed}, {rep.backend}): "
                   f"{'no violation' if rep.success else f'{len(rep.violations)} VIOLATION(S)'}")
        for row in rep.per_step:
            extra = ", ".join(f"{k}={v:.6g}" for k, v in row.items() if isinstance(v, float))
            typer.echo(f"  step {row['step']} {row['family']}: {extra}")
        if rep.unsimulated:
            typer.echo(f"  not simulated (outside the simulator's model, not counted): {rep.unsimulated}")
        for v in rep.violations[:10]:
            w = v["world"]
            typer.echo(f"  VIOLATION step {v['step']} ({v['family']}): {v['reason']}; replay with "
                       f"--seed {w['seed']} --replay {w['trial']}")
    if animate is not None:
        from simulator.animate import animate_plan

        trial = rep.violations[0]["world"]["trial"] if rep.violations else 0
        animate_plan(text, seed, trial, animate)
        typer.echo(f"wrote {animate}")
    raise SystemExit(0 if rep.success else 1)


def register(app: typer.Typer) -> None:
    """Add ``verify`` to the ``sensorless`` app."""
    app.command("verify")(verify_cmd)
