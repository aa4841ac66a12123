"""``sensorless sketch`` and ``sensorless locus``: outputs, pictures, and one-line errors with exit code 2."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from planner.cli import main

SKETCH = ["sketch", "--edge-angle", "110", "--contact", "-0.6", "0.6", "--mu-c", "0.3"]
LOCUS = ["locus", "--force-angle", "90", "--contact", "-0.5", "-0.5"]


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_sketch_json(capsys):
    code, out, err = run(SKETCH + ["--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["kind"] in list("ABCDEFGHI")
    assert set(d["modes"]) == {"stick", "slip_up", "slip_down"}
    assert d["rotation_sense"] in ("cw", "ccw", "either")
    # friction cone: alpha -+ nu - pi/2 (eq. 3), nu = atan(0.3); given in degrees on the command line
    nu = math.atan(0.3)
    al = math.radians(110)
    assert d["friction_cone"] == pytest.approx([al - nu - math.pi / 2, al + nu - math.pi / 2], abs=1e-12)
    assert d["edge_angle"] == pytest.approx(al, abs=1e-15)
    st = d["sticking_locus"]
    assert st is None or (len(st["exact"]) == 2 and "tipline_low" in st)
    for key in ("alpha_minus_nu", "alpha_plus_nu"):
        loc = d["loci"][key]
        assert len(loc["boundary"]) > 16 and loc["r_tip"] > 0
    assert isinstance(d["slip_up"], list) and isinstance(d["slip_down"], list)


def test_sketch_mu_interval_and_text(capsys):
    code, out, err = run(SKETCH + ["--mu-min", "0.1"], capsys)
    assert code == 0, err
    assert out.startswith("kind ")
    code, out, _ = run(SKETCH + ["--mu-min", "0.1", "--json"], capsys)
    assert json.loads(out)["mu_c"] == [0.1, 0.3]


def test_locus_json_disk(capsys):
    code, out, err = run(LOCUS + ["--radius", "1", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    # force line x = -0.5, d = 0.5 <= a: tip at a^2/d = 2 on the far side (eq. 1)
    assert d["r_tip"] == pytest.approx(2.0, rel=1e-9)
    assert d["tip"] == pytest.approx([2.0, 0.0], abs=1e-9)
    assert d["sense"] == -1
    b = np.asarray(d["boundary"])
    assert b.shape[1] == 2 and len(b) >= 64


def test_locus_polygon_file_json_and_toml(tmp_path, capsys):
    j = tmp_path / "sq.json"
    j.write_text(json.dumps({"vertices": [[0, 0], [2, 0], [2, 2], [0, 2]], "cm": [1, 1]}))
    t = tmp_path / "sq.toml"
    t.write_text("vertices = [[-1, -1], [1, -1], [1, 1], [-1, 1]]\n")
    outs = []
    for f in (j, t):
        code, out, err = run(LOCUS + ["--polygon", str(f), "--json"], capsys)
        assert code == 0, err
        outs.append(json.loads(out))
    assert outs[0]["support"]["type"] == "polygon"
    assert outs[0]["r_tip"] == pytest.approx(outs[1]["r_tip"], rel=1e-9)
    # a square of circumradius sqrt(2): tip no farther than the circumscribed disk's a^2/d = 2/0.5 = 4
    assert 1.0 < outs[0]["r_tip"] <= 4.0
    assert outs[0]["error"] >= 0


def test_plots_written_atomically(tmp_path, capsys):
    png = tmp_path / "sketch.png"
    svg = tmp_path / "locus.svg"
    assert run(SKETCH + ["--plot", str(png)], capsys)[0] == 0
    assert run(LOCUS + ["--plot", str(svg)], capsys)[0] == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    assert b"<svg" in svg.read_bytes()[:2000]
    assert sorted(os.listdir(tmp_path)) == ["locus.svg", "sketch.png"]  # no temporary files left


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["sketch", "--edge-angle", "110", "--contact", "-0.6", "0.6", "--mu-c", "-0.3"], "non-negative"),
        (["sketch", "--edge-angle", "110", "--contact", "0", "0", "--mu-c", "0.3"], "contact"),
        (["sketch", "--edge-angle", "nan", "--contact", "-0.6", "0.6", "--mu-c", "0.3"], "edge-angle"),
        (["sketch", "--edge-angle", "110", "--contact", "nan", "0.6", "--mu-c", "0.3"], "contact"),
        (["sketch", "--edge-angle", "200", "--contact", "-0.6", "0.6", "--mu-c", "0.3"], "edge_angle"),
        (["sketch", "--edge-angle", "110", "--contact", "-0.6", "0.6", "--mu-c", "0.3", "--mu-min", "0.5"],
         "reversed"),
        (["sketch", "--edge-angle", "110", "--contact", "-0.6", "0.6", "--mu-c", "0.3", "--radius", "-1"], "radius"),
        (["locus", "--force-angle", "90", "--contact", "0", "0"], "contact"),
        (["locus", "--force-angle", "inf", "--contact", "1", "0"], "force-angle"),
        (["locus", "--force-angle", "90", "--contact", "1", "0", "--plot", "x.pdf"], "--plot"),
        (["locus", "--force-angle", "90", "--contact", "1", "0", "--polygon", "/nonexistent/p.json"], "no such file"),
    ],
)
def test_bad_arguments_exit_2_one_line(argv, needle, capsys):
    code, out, err = run(argv, capsys)
    assert code == 2
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert needle in lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "content, needle",
    [
        ('{"vertices": [[0, 0], [2, 2], [2, 0], [0, 2]], "cm": [1, 0.5]}', "not simple"),  # bow tie
        ('{"vertices": [[1, 1], [2, 1], [2, 2], [1, 2]]}', "outside"),                       # CM outside
        ('{"vertices": [[0, 0], [1, 0]]}', "at least 3"),
        ('{"vertices": [[0, 0], [1, "a"], [0, 1]]}', "vertices"),
        ('{"corners": [[0, 0], [1, 0], [0, 1]]}', "vertices"),
        ('{"vertices": [[-1, -1], [1, -1], [1, 1], [-1, 1]], "cm": [0, NaN]}', "cm"),
        ("{not json", "invalid JSON"),
    ],
)
def test_bad_polygon_files(tmp_path, content, needle, capsys):
    f = tmp_path / "p.json"
    f.write_text(content)
    code, out, err = run(LOCUS[:1] + ["--force-angle", "90", "--contact", "1", "0", "--polygon", str(f)], capsys)
    assert code == 2, (out, err)
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0], err
    assert str(f) in lines[0]  # names the file


@pytest.mark.slow
def test_sketch_polygon_uses_circumscribed_disk(tmp_path, capsys):
    f = tmp_path / "p.toml"
    f.write_text("vertices = [[-1, -1], [1, -1], [1, 1], [-1, 1]]\n")
    code, out, err = run(SKETCH + ["--polygon", str(f), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    if "note" in d:  # the sketch engine takes disks only: a sound superset on the circumscribed disk
        assert d["support"] == {"type": "disk", "radius": pytest.approx(math.sqrt(2))}
        assert d["part_support"]["type"] == "polygon"
    png = tmp_path / "s.png"
    assert run(SKETCH + ["--polygon", str(f), "--plot", str(png)], capsys)[0] == 0
    assert png.stat().st_size > 20_000


def test_unbounded_locus(tmp_path, capsys):
    f = tmp_path / "p.toml"
    f.write_text("vertices = [[-1, -1], [1, -1], [1, 1], [-1, 1]]\n")
    for extra in ([], ["--polygon", str(f)]):
        code, out, err = run(["locus", "--force-angle", "45", "--contact", "1", "1", "--json"] + extra, capsys)
        assert code == 0, err
        d = json.loads(out)
        assert d["unbounded"] is True and d["r_tip"] == "inf" and d["sense"] == 0


def test_both_supports_rejected(tmp_path, capsys):
    f = tmp_path / "p.toml"
    f.write_text("vertices = [[-1, -1], [1, -1], [1, 1], [-1, 1]]\n")
    code, _, err = run(LOCUS + ["--radius", "1", "--polygon", str(f)], capsys)
    assert code == 2 and "not both" in err


@pytest.mark.slow
def test_subprocess_entry_point(tmp_path):
    exe = Path(sys.executable).with_name("sensorless")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "planner.cli"]
    ok = subprocess.run(cmd + SKETCH + ["--json"], capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["kind"] in list("ABCDEFGHI")
    bad = subprocess.run(cmd + ["sketch", "--edge-angle", "110", "--contact", "-0.6", "0.6", "--mu-c", "-1"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert bad.stderr.strip().count("\n") == 0 and "Traceback" not in bad.stderr
