"""Regenerate the pictures of the documentation: ``python docs/make_figures.py [OUT_DIR]``.

``docs/plan_lbracket.png`` (the README's picture) is the plan of
``scenarios/fence_orient_lbracket.toml`` as ``sensorless plan --plot`` draws it.
Without ``OUT_DIR`` the pictures are written into ``docs/``; a test runs this
script into a temporary directory.

Run it headless (``MPLBACKEND=Agg``).
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

FIGURES = {
    "plan_lbracket.png": ROOT / "scenarios" / "fence_orient_lbracket.toml",
}


def make_figures(out_dir: Path | str | None = None) -> list[Path]:
    """Plan each scenario of :data:`FIGURES` and draw it into ``out_dir`` (default ``docs/``)."""
    from planner.api import load_scenario, plan
    from planner.plan_check import check_plan
    from planner.plots.plan import plot_plan

    out = Path(out_dir) if out_dir is not None else ROOT / "docs"
    written = []
    for name, scenario in FIGURES.items():
        result = plan(load_scenario(scenario))
        if not result.success:
            raise RuntimeError(f"{scenario}: no plan ({result.message})")
        _, checks = check_plan(result.to_dict(), str(scenario))
        written.append(plot_plan(result, out / name, checks))
    return written


if __name__ == "__main__":
    for p in make_figures(sys.argv[1] if len(sys.argv) > 1 else None):
        print(f"wrote {p}")
