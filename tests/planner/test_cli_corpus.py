"""The hostile-input corpus (:mod:`hostile_corpus`): every case exits 2 with one line, no traceback, no output.

The command line runs in-process (``planner.cli.main``); a case that runs past its
limit is stopped by an alarm and fails as a hang (a guard, not a timing assertion).
"""
from __future__ import annotations

import signal
from contextlib import contextmanager
from pathlib import Path

import pytest
from hostile_corpus import ROOT, plan_cases, scenario_corpus, verify_option_cases

from planner.cli import main

SCENARIO_CASES = scenario_corpus()
_PLAN_TEXT: dict[str, str] = {}


def _plan_text() -> str:
    """A real plan of a small scenario (made once per process)."""
    if "text" not in _PLAN_TEXT:
        from planner.api import load_scenario, plan

        p = plan(load_scenario(ROOT / "scenarios" / "fence_orient_rectangle.toml"))
        assert p.success
        _PLAN_TEXT["text"] = p.to_json(indent=1)
    return _PLAN_TEXT["text"]


PLAN_CASES = plan_cases(_plan_text, commands=("show", "verify")) + verify_option_cases(_plan_text)


class _Hang(Exception):
    pass


@contextmanager
def _limit(seconds: float):
    def alarm(signum, frame):
        raise _Hang(f"still running after {seconds:g} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _files(d: Path) -> set[str]:
    return {str(p.relative_to(d)) for p in d.rglob("*")}


def _run(case, tmp_path, capsys):
    work = tmp_path / "w"
    work.mkdir()
    argv = case.make(work)
    before = _files(work)
    capsys.readouterr()
    with _limit(case.limit):
        code = main(argv)
    cap = capsys.readouterr()
    err = [line for line in cap.err.splitlines() if line.strip()]
    assert code == 2, f"{case.name}: exit {code}; stderr {cap.err!r}; stdout {cap.out[:300]!r}"
    assert len(err) == 1, f"{case.name}: {len(err)} lines on stderr: {cap.err!r}"
    assert err[0].startswith("error: "), err[0]
    assert "Traceback" not in cap.err + cap.out
    assert case.expect in err[0], f"{case.name}: {err[0]!r} lacks {case.expect!r}"
    after = _files(work)
    assert after == before, f"{case.name}: files appeared: {sorted(after - before)}"
    return err[0]


def test_the_corpus_is_large_and_covers_the_categories():
    cases = SCENARIO_CASES + PLAN_CASES
    assert len(cases) >= 100
    assert len({c.name for c in cases}) == len(cases)
    cats = {c.category for c in cases}
    assert {"file", "schema", "declared-symmetry", "declared-cm", "geometry", "family", "report", "options",
            "outputs", "limits", "plan-file"} <= cats


@pytest.mark.parametrize("case", SCENARIO_CASES, ids=[c.name for c in SCENARIO_CASES])
def test_hostile_scenario_or_option(case, tmp_path, capsys):
    _run(case, tmp_path, capsys)


@pytest.mark.parametrize("case", PLAN_CASES, ids=[c.name for c in PLAN_CASES])
def test_tampered_plan_file(case, tmp_path, capsys):
    _run(case, tmp_path, capsys)
