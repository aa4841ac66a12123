"""``sensorless plan | validate | show | schema``: plan from scenario files, inspect plans.

Imports of the planner, the mechanics and matplotlib happen inside the
commands, so that the CLI starts fast.

Exit codes: 0 a plan (or a valid file), 1 no plan within the limits (the
reason and the best belief reached are printed), 2 bad input (also a plan
file that fails :func:`planner.plan_check.check_plan`, and an output path that
cannot be written: both are checked before any work), 3 an internal failure.
"""
from __future__ import annotations

import sys
from pathlib import Path

import typer

__all__ = ["register"]

MAX_SEED = 2**62
MAX_WORKERS = 256


def _exit(code: int):
    # typer.Exit is swallowed by click when the app runs with standalone_mode=False
    # (planner.cli.main); SystemExit carries the code through.
    raise SystemExit(code)


class _Progress:
    """Progress lines on stderr, at most one a second: rewritten in place on a terminal."""

    def __init__(self, enabled: bool = True):
        import time

        self._time = time.perf_counter
        self.enabled = enabled
        self.last = self._time()
        self.tty = sys.stderr.isatty()
        self.dirty = False

    def line(self, text: str, force: bool = False):
        if not self.enabled:
            return
        now = self._time()
        if not force and now - self.last < 1.0:
            return
        self.last = now
        if self.tty:
            sys.stderr.write("\r\x1b[K" + text)
            self.dirty = True
        else:
            sys.stderr.write(text + "\n")
        sys.stderr.flush()

    def done(self):
        if self.dirty:
            sys.stderr.write("\n")
            sys.stderr.flush()
            self.dirty = False

    def steps(self, what: str):
        def report(i: int, n: int):
            self.line(f"  {what}: step {i + 1} of {n} ...")

        return report

    def search(self, info: dict):
        self.line(f"  searching: {info.get('expanded', 0)} beliefs expanded, {info.get('generated', 0)} generated, "
                  f"{info.get('open', 0)} open, {info.get('elapsed', 0.0):.0f} s")


def _check_outputs(out: Path | None, plot: Path | None, inputs=()):
    """Every output path is checked before any work (and written atomically afterwards)."""
    from planner.io import check_output_path
    from primitives.errors import InputError

    if out is not None:
        check_output_path(out, "--out", (".json",), inputs=inputs)
    if plot is not None:
        check_output_path(plot, "--plot", (".png", ".svg"), inputs=inputs)
    if out is not None and plot is not None and Path(out).resolve() == Path(plot).resolve():
        raise InputError("--plot", "is the same file as --out", str(plot))


def _workers(workers: int | None) -> int:
    from primitives.numerics.parallel import available_workers

    return available_workers() if not workers else int(workers)


def _run_plan(query, seed, workers, progress: _Progress):
    """The search, then the report analyses, each with its progress line."""
    from dataclasses import replace

    from planner.api import plan
    from planner.reports import run_reports

    progress.line(f"planning {query.name or query.source or 'the scenario'}: searching ...", force=True)
    result = plan(replace(query, report={}), seed=seed, progress=progress.search, workers=workers)
    progress.done()
    if query.report:
        progress.line(f"  analyses: {', '.join(query.report)} ...", force=True)
        result.report = run_reports(query, workers=workers)
    result.query = replace(result.query, report=query.report)
    return result


def _self_check(result, progress: _Progress):
    """The plan made, checked like a plan file (:func:`planner.plan_check.check_plan`): a plan that
    fails its own check is an internal failure, never printed as a guarantee."""
    from planner.plan_check import check_plan
    from primitives.errors import InputError

    try:
        _, checks = check_plan(result.to_dict(), "(the plan made)", progress=progress.steps("checking"))
    except InputError as exc:
        raise RuntimeError(f"the plan made fails its own check: {exc}") from None
    progress.done()
    return checks


def _draw_plan(result, checks, plot) -> str:
    """The plan's figure; the file written."""
    from planner.plots.plan import plot_plan

    return str(plot_plan(result, plot, checks))


def plan_cmd(
    scenario: Path = typer.Argument(..., help="scenario file (TOML)", show_default=False),
    json_out: bool = typer.Option(False, "--json", help="print the plan as JSON instead of the summary"),
    out: Path | None = typer.Option(None, "--out", help="write the plan as JSON to this file (checked before the search)"),
    plot: Path | None = typer.Option(None, "--plot", help="draw the plan (PNG or SVG; checked before the search)"),
    seed: int | None = typer.Option(None, "--seed", min=0, max=MAX_SEED,
                                    help="override the scenario's seed (of the transit planner)"),
    workers: int | None = typer.Option(
        None, "--workers", min=0, max=MAX_WORKERS,
        help="processes for costly report analyses (the footprint bound); 0 or default: the CPUs available; "
             "the results are the same for any value"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="no progress lines on stderr"),
    layout: Path | None = typer.Option(
        None, "--layout", help="draw the fence layout in the scenario's units (DXF, SVG or PNG)"),
):
    """Plan a guaranteed sequence of primitives for SCENARIO."""
    from planner.api import load_scenario

    _check_outputs(out, plot, inputs=(scenario,))
    if layout is not None:
        from planner.cad.layout import check_layout_path
        from planner.io import check_output_path

        check_layout_path(layout)
        check_output_path(layout, "--layout", inputs=(scenario,))
    from planner.commands.drawing import Drawer

    with Drawer(enabled=plot is not None) as drawer:   # matplotlib is imported beside the planning
        query = load_scenario(scenario)
        progress = _Progress(enabled=not quiet)
        result = _run_plan(query, seed, _workers(workers), progress)
        checks = _self_check(result, progress) if result.success else None
        text = result.to_json(indent=2)
        written = []
        if out is not None:
            from planner.io import atomic_write

            atomic_write(out, text + "\n")
            written.append(str(out))
        if plot is not None:
            from planner.plots.reports import plot_reports

            progress.line("  drawing ...", force=True)
            drawer.start(_draw_plan, result, checks, plot)
            # the report analyses' figures here, beside the plan's: they reuse the analyses memoised above
            reports = [str(p) for p in plot_reports(query, result, plot)]
            written += [drawer.result()] + reports
    from planner.summary import format_plan

    typer.echo(text if json_out else format_plan(result, checks))
    if written:
        print("wrote " + ", ".join(written), file=sys.stderr)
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


def validate_cmd(scenario: Path = typer.Argument(..., help="scenario file (TOML)", show_default=False)):
    """Check SCENARIO against the schema and its geometry; print a one-line summary."""
    from planner.api import load_scenario
    from planner.summary import format_symmetry

    q = load_scenario(scenario)
    fams = ", ".join(f.name for f in q.families)
    b = q.objects[0]
    shape = "disk" if b.is_disk else f"{len(q.part.exterior.coords) - 1}-gon"
    sym = "" if b.is_disk else f", {format_symmetry(b.symmetry)}"
    typer.echo(f"{scenario}: valid ({shape} part{sym}, {len(q.objects)} object(s), mu_c in "
               f"[{q.mu_c[0]:g}, {q.mu_c[1]:g}], families: {fams}, objective: {q.settings.objective})")
    for n in (q.part_outline or {}).get("notes") or []:
        typer.echo(f"  {n}")
    for note in q.notes:
        typer.echo(f"  note: {note}")
    _exit(0)


def schema_cmd(
    plan: bool = typer.Option(False, "--plan", help="the plan file's schema (frames and conventions in its "
                                                    "description; docs/plan-schema.md) instead of the scenario's"),
):
    """Print the scenario schema (or with --plan the plan file's) as JSON Schema."""
    import json

    if plan:
        from planner.plan_schema import plan_json_schema

        typer.echo(json.dumps(plan_json_schema(), indent=2))
        _exit(0)
    from planner.scenario import json_schema

    typer.echo(json.dumps(json_schema(), indent=2))
    _exit(0)


def show_cmd(
    plan_file: Path = typer.Argument(..., help="a plan written by 'sensorless plan --out'", show_default=False),
    plot: Path | None = typer.Option(None, "--plot", help="draw the plan (PNG or SVG)"),
):
    """Check a saved plan (schema, families, numbers, geometry, beliefs), print its summary, optionally draw it."""
    from planner.commands.drawing import Drawer
    from planner.plan_check import read_checked_plan
    from planner.summary import format_plan

    _check_outputs(None, plot, inputs=(plan_file,))
    progress = _Progress()
    with Drawer(enabled=plot is not None) as drawer:   # matplotlib is imported beside the checks
        p, checks = read_checked_plan(plan_file, with_checks=True, progress=progress.steps("checking"))
        progress.done()
        typer.echo(format_plan(p, checks))
        if plot is not None:
            drawer.run(_draw_plan, p, checks, plot)
            print(f"wrote {plot}", file=sys.stderr)
    _exit(0 if p.success else 1)


def register(app: typer.Typer) -> None:
    """Add the plan commands to the ``sensorless`` app."""
    app.command("plan")(plan_cmd)
    app.command("validate")(validate_cmd)
    app.command("schema")(schema_cmd)
    app.command("show")(show_cmd)
