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
from hypothesis import given, settings
from hypothesis import strategies as st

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


# ------------------------------------------------------------------ a fuzzed corpus on the parsed documents
_HOSTILE = st.sampled_from([float("nan"), float("inf"), -1, 0, 1e308, -1e308, 10**30, "x", "", [], {}, True,
                            [[0, 0]], [float("nan"), 0], {"a": 1}, [1, 2, 3], 2**70, "any", "unique", [[1, 0]],
                            1e-300, 1e8, [[1e8, 1e8]], 1e10])


def _leaves(d, prefix=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaves(v, prefix + (k,))
    elif isinstance(d, list) and d and not all(isinstance(x, (int, float)) for x in d):
        for i, v in enumerate(d):
            yield from _leaves(v, prefix + (i,))
    yield prefix


def _bases():
    from hostile_corpus import ASIDE, DISK, RECT

    from planner.scenario import tomllib

    return [tomllib.loads(t) for t in (RECT, DISK, ASIDE)]


@settings(max_examples=80, deadline=None)
@given(data=st.data())
def test_any_mutated_document_is_accepted_or_refused_with_an_input_error(data):
    """Replace any leaf (or table) of a valid scenario with a hostile value: the scenario either builds or is
    refused with an InputError naming the field; nothing else escapes."""
    import copy

    from planner.query import query_from_scenario
    from planner.scenario import validate_dict
    from primitives.errors import InputError

    base = copy.deepcopy(data.draw(st.sampled_from(_bases())))
    paths = [p for p in _leaves(base) if p]
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        x = base
        try:
            for k in path[:-1]:
                x = x[k]
            x[path[-1]] = data.draw(_HOSTILE)
        except (KeyError, IndexError, TypeError):
            continue
    try:
        query_from_scenario(validate_dict(base, source="fuzz.toml"), "fuzz.toml")
    except InputError as exc:
        assert str(exc).startswith("fuzz.toml: ") and exc.field and exc.reason
        assert "\n" not in str(exc)


_HOSTILE_PLAN = st.sampled_from([float("nan"), float("inf"), -1, 0, 1e308, 10**30, "x", "", [], {}, True, None,
                                 [[0, 0]], [float("nan"), 0], {"a": 1}, [1, 2, 3], 2**70, [[1, 0]], 1e-300,
                                 "POINT (0 0)", "LINESTRING (0 0, 1 1)", [[0.0, 0.1]], "1.5 rad"])


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_any_mutated_plan_document_is_checked_or_refused_with_an_input_error(data):
    """Replace any part of a real plan document with a hostile value: check_plan refuses it with an InputError,
    or accepts it and the summary can be written; nothing else escapes (the structure checks, without
    re-applying the steps, which the corpus above covers)."""
    import json

    from planner.plan_check import check_plan
    from planner.summary import format_plan
    from primitives.errors import InputError

    d = json.loads(_plan_text())
    paths = [p for p in _leaves(d) if p]
    for _ in range(data.draw(st.integers(1, 2))):
        path = data.draw(st.sampled_from(paths))
        x = d
        try:
            for k in path[:-1]:
                x = x[k]
            x[path[-1]] = data.draw(_HOSTILE_PLAN)
        except (KeyError, IndexError, TypeError):
            continue
    try:
        plan, checks = check_plan(d, "fuzz.json", recompute=False)
    except InputError as exc:
        assert str(exc).startswith("fuzz.json: ") and "\n" not in str(exc)
        return
    assert format_plan(plan, checks)
