"""``sensorless plan | validate | show | schema``: exit codes 0/1/2, outputs, atomic files, one real process."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from test_api import ORIENT, FakeMap, PermMap, write

from planner.cli import main
from planner.families import FAMILIES, FamilySpec, register_family

ROOT = Path(__file__).resolve().parents[2]

# the fake map acts on 12 sampled orientations (multiples of 30°): start from those
ORIENT12 = ORIENT.replace('orientations = "any"', "orientations = " + str(
    [[30 * i, 30 * i] for i in range(12)]))


@pytest.fixture(autouse=True)
def _families():
    saved = dict(FAMILIES)
    register_family(FamilySpec("fake_map", FakeMap))
    register_family(FamilySpec("perm_map", PermMap))
    yield
    FAMILIES.clear()
    FAMILIES.update(saved)


@pytest.mark.slow
def test_plan_exit_0_summary_json_out_and_plot(tmp_path, capsys):
    s = write(tmp_path, ORIENT12)
    assert main(["plan", str(s)]) == 0
    out = capsys.readouterr().out
    assert "plan found" in out and "step 1: fake_map" in out and "GUARANTEED" in out
    o = tmp_path / "plan.json"
    png = tmp_path / "plan.png"
    assert main(["plan", str(s), "--json", "--out", str(o), "--plot", str(png), "--seed", "3"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["schema"] == "sensorless-plan" and printed["success"] and printed["seed"] == 3
    saved = json.loads(o.read_text())
    assert saved["steps"] == printed["steps"]
    assert png.read_bytes()[:4] == b"\x89PNG"
    # show re-reads the saved plan and draws it
    png2 = tmp_path / "show.svg"
    assert main(["show", str(o), "--plot", str(png2)]) == 0
    assert "plan found" in capsys.readouterr().out
    assert png2.read_text().lstrip().startswith("<?xml")


def test_plan_exit_1_no_plan(tmp_path, capsys):
    text = ORIENT12.replace("[primitives.fake_map]\nks = [0, 1, 2, 3, 4, 5]", "[primitives.perm_map]\nks = [0, 1]")
    s = write(tmp_path, text)
    o = tmp_path / "plan.json"
    assert main(["plan", str(s), "--out", str(o)]) == 1
    cap = capsys.readouterr()
    assert "no plan" in cap.err and "best belief reached" in cap.out
    assert json.loads(o.read_text())["success"] is False


def test_exit_2_bad_input_one_line_naming_file_and_field(tmp_path, capsys):
    s = write(tmp_path, ORIENT12.replace("mu_c = 0.0", "mu_c = -1.0"))
    for cmd in ("plan", "validate"):
        assert main([cmd, str(s)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and str(s) in err[0] and "mu_c" in err[0]
    assert main(["plan", str(tmp_path / "missing.toml")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["plan", str(write(tmp_path, ORIENT12)), "--plot", str(tmp_path / "x.gif")]) == 2
    assert main(["show", str(s)]) == 2  # a scenario is not a plan file
    assert main(["plan"]) == 2          # usage error


def test_failed_output_does_not_clobber_existing_file(tmp_path, capsys):
    o = tmp_path / "plan.json"
    o.write_text("precious")
    bad = write(tmp_path, ORIENT12.replace("mu_c = 0.0", "mu_c = nan"))
    assert main(["plan", str(bad), "--out", str(o)]) == 2
    assert o.read_text() == "precious"
    (tmp_path / "adir").mkdir()
    assert main(["plan", str(write(tmp_path, ORIENT12)), "--out", str(tmp_path / "adir")]) == 2  # a directory
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir", "plan.json", "s.toml"]
    assert list((tmp_path / "adir").iterdir()) == []  # no temporary file left behind


def test_output_directories_are_created(tmp_path):
    out = tmp_path / "new" / "deeper" / "p.json"
    assert main(["plan", str(write(tmp_path, ORIENT12)), "--out", str(out)]) == 0
    assert json.loads(out.read_text())["steps"]


def test_validate_and_schema(tmp_path, capsys):
    s = write(tmp_path, ORIENT12)
    assert main(["validate", str(s)]) == 0
    assert "valid" in capsys.readouterr().out
    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "sensorless scenario" and "part" in schema["properties"]


@pytest.mark.slow
def test_real_process_validate_and_schema(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "planner.cli", "schema"], capture_output=True, text=True, env=env,
                       cwd=ROOT, timeout=120)
    assert r.returncode == 0 and json.loads(r.stdout)["title"] == "sensorless scenario"
    bad = tmp_path / "bad.toml"
    bad.write_text("schema_version = 1\nflavour = 'x'\n")
    r = subprocess.run([sys.executable, "-m", "planner.cli", "validate", str(bad)], capture_output=True, text=True,
                       env=env, cwd=ROOT, timeout=120)
    assert r.returncode == 2 and "flavour" in r.stderr and str(bad) in r.stderr


def test_plan_workers_option(tmp_path, capsys):
    s = write(tmp_path, ORIENT12)
    assert main(["plan", str(s), "--workers", "2"]) == 0
    assert "plan found" in capsys.readouterr().out
    assert main(["plan", str(s), "--workers", "0"]) == 0   # 0: the CPUs available, as in verify
    capsys.readouterr()
    assert main(["plan", str(s), "--workers", "-1"]) == 2  # below the minimum: a usage error, one line
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--workers" in err[0]
