"""Replay of a plan found on previews: every step's full guaranteed outcome, workspace checks and transits.

A search that expands on previews (:mod:`planner.search.astar`) or on orientation
sets alone (:mod:`planner.search.orienting`) finds a sequence of primitives
whose steps carry no guarantee. :func:`replay_plan` applies them in order from
the start belief with each primitive's ``apply``, checks every outcome
against the workspace, plans the transits and tests the final belief against
the goal. The steps it returns carry the guaranteed outcomes (``preview`` is
False on every one); when a step fails it says which, so that the search can
ban that edge and look again.
"""
from __future__ import annotations

from collections.abc import Sequence

from primitives.contract import Outcome, Status, needs_transit

from ..beliefs import belief_key
from ..transit.bodies import TransitPlanner, path_endpoints
from .problem import SearchProblem
from .result import SearchStats, Step

__all__ = ["edge_ok", "replay_plan"]


def edge_ok(problem: SearchProblem, outcome: Outcome) -> str | None:
    """Workspace checks of an outcome: ``None`` if fine, else the reason."""
    return problem.workspace.admits(outcome.pusher_swept, problem.keep_out) or \
        problem.workspace.admits(outcome.swept_region if outcome.swept_region is not None
                                 else outcome.belief.occupancy(), problem.keep_out)


def _apply(prim, b, stats: SearchStats, apply_cache: dict) -> Outcome:
    key = (prim, belief_key(b))
    try:
        hash(key)
    except TypeError:
        key = None
    outcome = apply_cache.get(key) if key is not None else None
    if outcome is None:
        stats.applied += 1
        outcome = prim.apply(b)
        if key is not None:
            apply_cache[key] = outcome
    return outcome


def replay_plan(problem: SearchProblem, plan: Sequence[tuple[str, object]], stats: SearchStats,
                transit: TransitPlanner, apply_cache: dict, log=None) -> tuple[bool, list[Step], int | None, str]:
    """Apply ``plan`` (``(family name, primitive)`` pairs) from ``problem.start`` with the full outcomes.

    Returns
    -------
    ok : bool
    steps : list of Step
        The guaranteed steps (empty unless ``ok``).
    failed : int or None
        Index of the step that failed (its outcome is not ``OK``, fails a workspace check or
        has no transit; for a final belief outside the goal, the last step), None if ``ok``.
    reason : str
        Why, for the counters (``"replay_<status>"``, ``"replay_collision"``,
        ``"replay_transit"``, ``"replay_goal"``); empty if ``ok``.

    A :class:`~planner.search.failures.FailureLog` ``log`` receives the failed outcome of a step
    that is not ``OK`` (for the no-plan message).
    """
    fams = {f.name: f for f in problem.families}
    b = problem.start
    pos = problem.pusher_start
    out_steps: list[Step] = []
    for i, (family, prim) in enumerate(plan):
        outcome = _apply(prim, b, stats, apply_cache)
        if outcome.status is not Status.OK or outcome.belief is None:
            why = "replay_" + getattr(outcome.status, "value", str(outcome.status))
            stats.discarded[why] += 1
            if log is not None and family in fams:
                log.add(fams[family], prim, outcome)
            return False, [], i, why
        if edge_ok(problem, outcome):
            stats.discarded["replay_collision"] += 1
            return False, [], i, "replay_collision"
        path, tlen = None, 0.0
        if needs_transit(prim, outcome):
            s0, e0 = path_endpoints(outcome)
            prev = out_steps[-1] if out_steps else None
            path, tlen, _ = transit(pos, s0, b, transit.retreat(prev.primitive if prev else None, b),
                                    prev.outcome if prev else None, outcome)
            if path is None and pos is not None:
                stats.discarded["replay_transit"] += 1
                return False, [], i, "replay_transit"
            pos = e0
        edge = 1.0 if problem.objective == "steps" else float(outcome.cost) + tlen
        out_steps.append(Step(family, prim, outcome, path, tlen, edge, False))
        stats.verified_steps += 1
        b = outcome.belief
    if not problem.is_goal(b):
        stats.discarded["replay_goal"] += 1
        return False, [], max(len(plan) - 1, 0), "replay_goal"
    return True, out_steps, None, ""
