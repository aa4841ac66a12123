"""``sensorless plan | validate | show | schema``: plan from scenario files, inspect plans.

Imports of the planner, the mechanics and matplotlib happen inside the
commands, so that the CLI starts fast.

Exit codes: 0 a plan (or a valid file), 1 no plan within the limits (the
reason and the best belief reached are printed), 2 bad input.
"""
from __future__ import annotations

import sys
from pathlib import Path

import typer

__all__ = ["register"]


def _exit(code: int):
    # typer.Exit is swallowed by click when the app runs with standalone_mode=False
    # (planner.cli.main); SystemExit carries the code through.
    raise SystemExit(code)


def _progress_printer():
    import time

    state = {"last": 0.0}

    def progress(info: dict):
        now = time.perf_counter()
        if now - state["last"] < 1.0:
            return
        state["last"] = now
        print(f"  searching: {info.get('expanded', 0)} expanded, {info.get('generated', 0)} generated, "
              f"{info.get('pruned', 0)} pruned, {info.get('open', 0)} open, {info.get('elapsed', 0.0):.1f} s",
              file=sys.stderr, flush=True)

    return progress


def _suffixed(path: Path, tag: str) -> Path:
    return path.with_name(f"{path.stem}.{tag}{path.suffix}")


def _check_plot_path(plot: Path | None):
    from primitives.errors import InputError

    if plot is not None and plot.suffix.lower() not in (".png", ".svg"):
        raise InputError("--plot", f"must end in .png or .svg, got {plot.name!r}")


def plan_cmd(
    scenario: Path = typer.Argument(..., help="scenario file (TOML)"),
    json_out: bool = typer.Option(False, "--json", help="print the plan as JSON instead of the summary"),
    out: Path | None = typer.Option(None, "--out", help="write the plan as JSON to this file"),
    plot: Path | None = typer.Option(None, "--plot", help="draw the plan (PNG or SVG)"),
    seed: int | None = typer.Option(None, "--seed", help="override the scenario's seed"),
    workers: int | None = typer.Option(
        None, "--workers", min=1,
        help="processes for costly report analyses (the footprint bound); default: the CPUs available; "
             "the results are the same for any value"),
    layout: Path | None = typer.Option(
        None, "--layout", help="draw the fence layout in the scenario's units (DXF, SVG or PNG)"),
):
    """Plan a guaranteed sequence of primitives for SCENARIO."""
    from planner.api import load_scenario, plan
    from primitives.numerics.parallel import available_workers

    _check_plot_path(plot)
    if layout is not None:
        from planner.cad.layout import check_layout_path

        check_layout_path(layout)
    query = load_scenario(scenario)
    result = plan(query, seed=seed, progress=_progress_printer(),
                  workers=available_workers() if workers is None else workers)
    text = result.to_json(indent=2)
    if out is not None:
        from planner.io import atomic_write

        atomic_write(out, text + "\n")
    if json_out:
        typer.echo(text)
    else:
        typer.echo(result.summary())
    if plot is not None:
        from planner.plots.plan import plot_plan
        from planner.plots.reports import plot_reports

        plot_plan(result, plot)
        written = [str(plot)]
        written += [str(p) for p in plot_reports(query, result, plot)]
        print("wrote " + ", ".join(written), file=sys.stderr)
    if out is not None:
        print(f"wrote {out}", file=sys.stderr)
    if layout is not None:
        from planner.cad.layout import plan_layout, write_layout

        if result.success and any(s.family == "fence_push" for s in result.steps):
            write_layout(plan_layout(result), layout)
            print(f"wrote {layout}", file=sys.stderr)
        else:
            print(f"no layout written to {layout}: " + ("no plan" if not result.success else "the plan has no fence"),
                  file=sys.stderr)
    if not result.success:
        print(f"no plan: {result.message}", file=sys.stderr)
        _exit(1)
    _exit(0)


def validate_cmd(scenario: Path = typer.Argument(..., help="scenario file (TOML)")):
    """Check SCENARIO against the schema and its geometry; print a one-line summary."""
    from planner.api import load_scenario

    q = load_scenario(scenario)
    fams = ", ".join(f.name for f in q.families)
    shape = "disk" if q.objects[0].is_disk else f"{len(q.part.exterior.coords) - 1}-gon"
    typer.echo(f"{scenario}: valid ({shape} part, {len(q.objects)} object(s), mu_c in "
               f"[{q.mu_c[0]:g}, {q.mu_c[1]:g}], families: {fams}, objective: {q.settings.objective})")
    for n in (q.part_outline or {}).get("notes") or []:
        typer.echo(f"  {n}")
    _exit(0)


def schema_cmd():
    """Print the scenario schema as JSON Schema."""
    import json

    from planner.scenario import json_schema

    typer.echo(json.dumps(json_schema(), indent=2))
    _exit(0)


def show_cmd(
    plan_file: Path = typer.Argument(..., help="a plan written by 'sensorless plan --out'"),
    plot: Path | None = typer.Option(None, "--plot", help="draw the plan (PNG or SVG)"),
):
    """Print a saved plan's summary and optionally draw it."""
    from planner.result import read_plan

    _check_plot_path(plot)
    p = read_plan(plan_file)
    typer.echo(p.summary())
    if plot is not None:
        from planner.plots.plan import plot_plan

        plot_plan(p, plot)
        print(f"wrote {plot}", file=sys.stderr)
    _exit(0 if p.success else 1)


def register(app: typer.Typer) -> None:
    """Add the plan commands to the ``sensorless`` app."""
    app.command("plan")(plan_cmd)
    app.command("validate")(validate_cmd)
    app.command("schema")(schema_cmd)
    app.command("show")(show_cmd)
