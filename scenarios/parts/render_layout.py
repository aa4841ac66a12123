"""Plan ``scenarios/bracket_table.toml`` and draw its fence layout for the README (PNG, matplotlib Agg).

Run ``python scenarios/parts/render_layout.py [OUT.png]`` (default ``docs/bracket_layout.png``); any
suffix that ``sensorless plan --layout`` takes works (``.png``, ``.svg``, ``.dxf``).
``tests/planner/test_cad.py`` runs it.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "bracket_table.toml"


def main(out=ROOT / "docs" / "bracket_layout.png"):
    """Plan the example and write its layout to ``out``; return the plan."""
    from planner.api import load_scenario, plan
    from planner.cad.layout import plan_layout, write_layout

    result = plan(load_scenario(SCENARIO))
    if not result.success:
        raise SystemExit(f"{SCENARIO.name}: no plan: {result.message}")
    write_layout(plan_layout(result), out)
    return result


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "bracket_layout.png"
    main(target)
    print(f"wrote {target}")
