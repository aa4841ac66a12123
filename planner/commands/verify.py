"""``sensorless verify``: run a plan (or a scenario, planned first) in many simulated worlds.

Each trial samples a concrete world -- initial pose inside the plan's
belief, support distribution, pusher-part friction inside the stated
interval -- executes the steps with the independent quasi-static simulator
(:mod:`simulator`) and checks everything the plan claims after each step.
Half the trials are adversarial: each attacks one step, starting from the
belief the plan guarantees before it, with a world chosen to approach that
step's bounds. See :mod:`simulator.replay`.

Exit codes: 0 every trial verified through every step and no violation;
1 a violation or a trial that could not be verified (or no plan for a
scenario); 2 bad input, including a plan file with a step the simulator
does not execute.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import typer

__all__ = ["register", "verify_cmd"]


def _load(target: Path):
    """Plan JSON text from a plan file or a scenario (planned first)."""
    from primitives.errors import InputError

    if not target.exists():
        raise InputError("(file)", "no such file", str(target))
    if target.suffix.lower() == ".json":
        text = target.read_text(encoding="utf-8")
        from simulator.plan_data import load_plan_data, read_plan_data

        try:
            read_plan_data(load_plan_data(text))
        except InputError as exc:
            raise exc.with_source(str(target)) from None
        return text
    from dataclasses import replace

    from planner.api import load_scenario
    from planner.api import plan as make_plan

    query = load_scenario(target)
    result = make_plan(replace(query, report={}))       # the report analyses are not part of the plan verified
    if not result.success:
        typer.echo(f"error: {target}: no plan to verify ({result.status}: {result.message})", err=True)
        raise SystemExit(1)
    return result.to_json()


def _bar(n_steps: int):
    """A progress line on stderr: trials finished, the step the slowest batch is in, elapsed time."""
    import time

    state = {"t0": time.perf_counter(), "last": -1.0}

    def progress(info):
        now = time.perf_counter()
        done = info["trials_done"] >= info["trials"]
        if not done and now - state["last"] < 0.25:
            return
        state["last"] = now
        w = 30
        k = int(w * info["fraction"])
        step = min(info["step"] + 1, info["steps"])
        sys.stderr.write(f"\r  verifying [{'#' * k}{'.' * (w - k)}] {100 * info['fraction']:5.1f}%  "
                         f"{info['trials_done']}/{info['trials']} trials done, step {step}/{info['steps']}, "
                         f"batches {info['batches_done']}/{info['batches']}, {now - state['t0']:.1f} s ")
        if done:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return progress


def _fmt(v):
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def _print_report(rep):
    typer.echo(f"verified {rep.trials} trials x {rep.steps} steps (seed {rep.seed}, {rep.backend}, part symmetry "
               f"{rep.symmetry} from its shape): {rep.message}")
    for note in rep.detail.get("notes", []):
        typer.echo(f"  note: {note}")
    for row in rep.per_step:
        typer.echo(f"  step {row['step']} {row['family']}: {row['verified']}/{row['trials']} trials verified "
                   f"({row['adversarial_trials']} adversarial), {row['violations']} violation(s)")
        for name, b in row["bounds"].items():
            word = "worst" if b["kind"] == "max" else "least"
            typer.echo(f"      {name}: {word} observed {_fmt(b['observed'])} vs bound {_fmt(b['bound'])} "
                       f"(tightness {b['tightness']:.4f})")
        if "fence" in row:
            f = row["fence"]
            typer.echo(f"      fence: contact used {_fmt(f['used'])} of its length {_fmt(f['length'])}")
    for nv in rep.not_verified[:10]:
        typer.echo(f"  NOT VERIFIED trial {nv['trial']} at step {nv['step']} ({nv['family']}): {nv['reason']}")
    if len(rep.not_verified) > 10:
        typer.echo(f"  ... and {len(rep.not_verified) - 10} more not verified")
    for v in rep.violations[:10]:
        w = v["world"]
        typer.echo(f"  VIOLATION step {v['step']} ({v['family']}, {v['kind']} trial {v['trial']}): {v['reason']}; "
                   f"replay with --seed {w['seed']} --replay {w['trial']}")
    if len(rep.violations) > 10:
        typer.echo(f"  ... and {len(rep.violations) - 10} more violations")


def verify_cmd(
    target: Path = typer.Argument(..., help="plan JSON (from 'sensorless plan --out') or a scenario TOML"),
    trials: int = typer.Option(100, "--trials", help="number of simulated trials"),
    seed: int = typer.Option(0, "--seed", help="seed of the trials (trial i uses SeedSequence(seed, spawn_key=(i,)))"),
    workers: int = typer.Option(0, "--workers", help="worker processes (0: one per CPU, 1: in this process)"),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Dask scheduler address (needs the [cluster] extra)"),
    adversarial: bool = typer.Option(True, "--adversarial/--random-only",
                                     help="odd trials attack one step each (default) or every trial is random"),
    json_out: bool = typer.Option(False, "--json", help="print the report as JSON"),
    animate: Path | None = typer.Option(None, "--animate", help="render one execution to a .gif or .mp4"),
    replay: int | None = typer.Option(None, "--replay", help="re-run only this trial (from a violation report)"),
    out: Path | None = typer.Option(None, "--out", help="write the plan verified (a scenario's: the plan made) to "
                                                        "this JSON file, before the trials"),
):
    """Verify a plan's guarantees against the quasi-static simulator; exit 1 unless every trial is verified."""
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
    if out is not None:
        from planner.io import check_output_path

        check_output_path(out, "--out", (".json",), inputs=(target,))
    text = _load(target)
    if out is not None:
        from planner.io import atomic_write

        atomic_write(out, text if text.endswith("\n") else text + "\n")
        print(f"wrote {out}", file=sys.stderr)
    from simulator.replay import replay_trial, verify_plan

    if replay is not None:
        res = replay_trial(text, seed, replay, adversarial=adversarial)
        typer.echo(json.dumps(res, indent=2, default=float))
        raise SystemExit(1 if (res["violations"] or res["not_verified"]) else 0)
    nw = workers if workers > 0 else (os.cpu_count() or 1)
    from simulator.plan_data import read_plan_data

    n_steps = len(read_plan_data(text).steps)
    rep = verify_plan(text, trials=trials, seed=seed, workers=nw if scheduler is None else 0, scheduler=scheduler,
                      progress=_bar(n_steps), adversarial=adversarial)
    out = rep.to_dict()
    out["detail"] = {k: v for k, v in out["detail"].items() if k != "trial_results"}
    if json_out:
        typer.echo(json.dumps(out, indent=2, default=float))
    else:
        _print_report(rep)
    if animate is not None:
        from simulator.animate import animate_plan

        trial = rep.violations[0]["world"]["trial"] if rep.violations else 0
        animate_plan(text, seed, trial, animate)
        typer.echo(f"wrote {animate}")
    raise SystemExit(0 if rep.success else 1)


def register(app: typer.Typer) -> None:
    """Add ``verify`` to the ``sensorless`` app."""
    app.command("verify")(verify_cmd)
