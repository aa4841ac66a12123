"""The documentation's pictures: ``docs/make_figures.py`` regenerates them (here into a temporary directory)."""
from __future__ import annotations

import runpy
from pathlib import Path

import matplotlib.image as mpimg

ROOT = Path(__file__).resolve().parents[2]


def test_make_figures_regenerates_the_readme_picture(tmp_path):
    mod = runpy.run_path(str(ROOT / "docs" / "make_figures.py"))
    written = mod["make_figures"](tmp_path)
    assert [p.name for p in written] == ["plan_lbracket.png"]
    new = mpimg.imread(written[0])
    committed = mpimg.imread(ROOT / "docs" / "plan_lbracket.png")
    # the committed picture is the script's output: same layout (size), and not blank
    assert new.shape == committed.shape
    assert new[..., :3].std() > 0.05
    assert "docs/plan_lbracket.png" in (ROOT / "README.md").read_text()
