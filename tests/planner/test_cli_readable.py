"""The command line for people: summaries in the user's terms, help text intact, one error path with exit codes."""
from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import pytest

from planner.cli import EXIT_INPUT, EXIT_INTERNAL, main
from planner.families import FAMILIES, FamilySpec, register_family
from primitives import Outcome, Status

ROOT = Path(__file__).resolve().parents[2]

# raw floats (7+ digits), radians, Python reprs: none of these belong in a summary
_UNREADABLE = [re.compile(p) for p in (r"\d\.\d{6,}", r"\brad\b", r"radians", r"\{\}", r"multilinestring",
                                       r"fence_push\(", r"[A-Z][a-z]+\(", r"\binf\b", r"\bnan\b")]


def _summary(capsys, argv):
    code = main(argv)
    cap = capsys.readouterr()
    return code, cap.out, cap.err


@pytest.mark.parametrize("name", ["fence_orient_rectangle", "fence_orient_lbracket", "fence_align", "push_aside"])
def test_shipped_summaries_read_in_the_users_terms(capsys, tmp_path, name):
    code, out, err = _summary(capsys, ["plan", str(ROOT / "scenarios" / f"{name}.toml"), "--quiet",
                                       "--plot", str(tmp_path / "p.png")])
    assert code == 0, err
    for pat in _UNREADABLE:
        bad = [line for line in out.splitlines() if pat.search(line) and "report" not in line]
        assert not bad, f"{pat.pattern}: {bad[:3]}"
    assert "guaranteed" in out.splitlines()[0]
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"
    if name.startswith("fence_orient"):
        assert re.search(r"step 1: fence 1: (left|right) side of the belt, \d+° to the belt, length ≥ [\d.]+ cm "
                         r"\([\d.]+ as planned\); the part travels [\d.]+ cm", out), out
        # each orientation once modulo the symmetry
        for line in out.splitlines():
            m = re.search(r"orientation ([^;]*) \(mod (\d+)°\)", line)
            if m:
                vals = [v.strip() for v in m.group(1).split(",")]
                assert len(vals) == len(set(vals))
                assert all(float(v.rstrip("°").split(" to ")[0]) < float(m.group(2)) for v in vals)


def test_help_keeps_bracketed_text_and_there_is_a_version(capsys):
    assert main(["verify", "--help"]) == 0
    assert "[cluster]" in capsys.readouterr().out
    assert main(["sketch", "--help"]) == 0
    assert "vertices = [[x, y], ...]" in " ".join(capsys.readouterr().out.split())
    assert main(["--version"]) == 0
    assert re.match(r"sensorless \d+\.\d+", capsys.readouterr().out)
    assert main([]) in (0, 2)  # no command: the help
    capsys.readouterr()


@dataclass(frozen=True)
class _Broken:
    """A family whose apply fails inside (an internal failure, not bad input)."""

    family: ClassVar[str] = "broken"
    needs_transit: ClassVar[bool] = False

    def apply(self, b):
        warnings.warn("overflow encountered in something", RuntimeWarning, stacklevel=1)
        raise ZeroDivisionError("division by zero deep inside")

    def params(self):
        return {}

    @classmethod
    def candidates(cls, belief):
        yield cls()


@dataclass(frozen=True)
class _Noisy:
    family: ClassVar[str] = "noisy"
    needs_transit: ClassVar[bool] = False

    def apply(self, b):
        warnings.warn("invalid value encountered in divide", RuntimeWarning, stacklevel=1)
        return Outcome(Status.INFEASIBLE, "never")

    def params(self):
        return {}

    @classmethod
    def candidates(cls, belief):
        yield cls()


@pytest.fixture
def _fake_families():
    saved = dict(FAMILIES)
    register_family(FamilySpec("broken", _Broken))
    register_family(FamilySpec("noisy", _Noisy))
    yield
    FAMILIES.clear()
    FAMILIES.update(saved)


def _scenario(tmp_path, family: str) -> Path:
    s = tmp_path / f"{family}.toml"
    s.write_text(f"""
schema_version = 1
mu_c = 0.0
[part]
polygon = [[0, 0], [3, 0], [3, 1], [0, 1]]
[initial]
positions = {{ point = [0, 0] }}
[goal]
orientations = "unique"
[primitives.{family}]
[search]
max_depth = 1
""")
    return s


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
def test_internal_failure_is_exit_3_in_one_line_and_debug_gives_the_traceback(tmp_path, capsys, _fake_families):
    s = _scenario(tmp_path, "broken")
    out = tmp_path / "plan.json"
    assert main(["plan", str(s), "--quiet", "--out", str(out)]) == EXIT_INTERNAL
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("internal error: ZeroDivisionError") and "--debug" in err[0]
    assert not out.exists()
    assert main(["plan", str(s), "--quiet", "--debug"]) == EXIT_INTERNAL
    err = capsys.readouterr().err
    assert "Traceback" in err and "division by zero deep inside" in err


def test_warnings_do_not_leak_unless_debug(tmp_path, capsys, _fake_families):
    s = _scenario(tmp_path, "noisy")
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert main(["plan", str(s), "--quiet"]) == 1  # no plan
    assert not [w for w in seen if issubclass(w.category, RuntimeWarning)]
    assert "RuntimeWarning" not in capsys.readouterr().err
    with pytest.warns(RuntimeWarning, match="invalid value"):
        assert main(["--debug", "plan", str(s), "--quiet"]) == 1


def test_validate_states_the_symmetry_and_a_note(tmp_path, capsys):
    hexagon = tmp_path / "hex.toml"
    hexagon.write_text("""
schema_version = 1
mu_c = 0.0
[part]
polygon = [[1.004, 0], [0.5, 0.866], [-0.5, 0.866], [-1, 0], [-0.5, -0.866], [0.5, -0.866]]
[initial]
positions = { point = [0, 0] }
[goal]
orientations = "unique"
[primitives.fence_push]
angles = [30, 60]
""")
    assert main(["validate", str(hexagon)]) == 0
    out = capsys.readouterr().out
    assert "no rotational symmetry" in out and "note:" in out and "not 6-fold" in out
    hexagon.write_text(hexagon.read_text().replace("1.004", "1"))
    assert main(["validate", str(hexagon)]) == 0
    assert "6-fold symmetric (orientations modulo 60°)" in capsys.readouterr().out


def test_output_path_is_checked_before_the_search(tmp_path, capsys, _fake_families):
    # the broken family would fail the search: an unwritable --out must be found first (exit 2, not 3)
    s = _scenario(tmp_path, "broken")
    (tmp_path / "file").write_text("x")
    assert main(["plan", str(s), "--out", str(tmp_path / "file" / "plan.json")]) == EXIT_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out" in err[0]
