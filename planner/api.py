"""The plan-query API: ``load_scenario(path) -> PlanQuery`` and ``plan(query) -> Plan``.

A :class:`~planner.query.PlanQuery` is everything the planner needs, already validated and
in internal units (radians, shapely geometry, :class:`~primitives.contract.Belief`).
:func:`plan` runs a search (:mod:`planner.search`, chosen by :func:`solve`) for every
object of the query and returns a :class:`~planner.result.Plan`, whose steps' composed
guaranteed outcome lies in the goal for every support distribution and every
friction in ``mu_c`` — or, when there is none within the limits, the reason
and the best belief reached.

Which search
------------
When the goal has no position part (orienting: one orientation, or given arcs),
the search is over orientation sets alone (:mod:`planner.search.orienting`):
breadth-first under the families' exact set-valued orientation maps, the
fewest steps in milliseconds; its plan is replayed with the full guaranteed
outcomes (push distances, positions, transits). If replays keep failing for
reasons of position (the workspace, obstacles, a transit), A* over full beliefs
(:mod:`planner.search.astar`) takes over; it is also the search for goals with a
position part, with the orientation problem's exact distances as its heuristic
and continuous parameters solved for the goal.

Several objects
---------------
A query may describe several objects of the same part (``[[initial]]`` in a
scenario, e.g. disks to clear from a lane). They are planned **in sequence**:
while object *i* is planned, the regions the other objects may occupy (their
final guaranteed beliefs for objects already planned, their initial beliefs
for the rest) are keep-out regions for object *i*'s swept region, for the
pusher and for its transits. So no step disturbs another object, and each
object's guarantee survives the rest of the plan. This is sound but not
optimal across objects (the order is the file's order).

Examples
--------
>>> from planner import load_scenario, plan
>>> q = load_scenario("scenarios/fence_orient_rectangle.toml")
>>> p = plan(q)
>>> p.success, len(p.steps)
(True, 2)
"""
from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable

import shapely

from primitives.contract import needs_transit
from primitives.errors import InputError
from primitives.numerics.parallel import use_workers

from .query import PlanQuery, load_scenario, query_from_scenario
from .reports import run_reports
from .result import Plan, PlanStatus, PlanStep
from .search.astar import astar_beliefs
from .search.orienting import orient_beliefs, orienting_applicable
from .search.problem import SearchProblem
from .search.result import SearchResult, SearchStatus

__all__ = ["plan", "solve", "load_scenario", "query_from_scenario", "PlanQuery", "Plan", "PlanStep"]


def solve(problem: SearchProblem, progress: Callable[[dict], None] | None = None) -> SearchResult:
    """Search one object's problem with the algorithm its settings choose (``SearchSettings.algorithm``).

    ``"auto"``: the orientation-set search (:func:`~planner.search.orienting.orient_beliefs`) when
    :func:`~planner.search.orienting.orienting_applicable` allows it; if its plans keep failing
    their replay (a position-dependent check: the workspace, a transit) A* over full beliefs
    (:func:`~planner.search.astar.astar_beliefs`) takes over, with the counters of both; not when
    every failure was a push that may not end (A*, which applies every candidate, would meet
    the same ones).
    Else A*.

    Raises
    ------
    InputError
        For an unknown algorithm, or ``"orienting"`` on a problem it cannot solve.
    """
    algo = problem.settings.algorithm
    if algo not in ("auto", "astar", "orienting"):
        raise InputError("search.algorithm", f"must be 'auto', 'astar' or 'orienting', got {algo!r}")
    why = orienting_applicable(problem) if algo != "astar" else "A* was asked for"
    if algo == "orienting" and why is not None:
        raise InputError("search.algorithm", f"the orientation search cannot solve this problem: {why}")
    if why is None:
        res = orient_beliefs(problem, progress=progress)
        res.stats.algorithm = "orienting"
        if res.success or algo == "orienting" or res.status is not SearchStatus.REPLAN_LIMIT or \
                not (res.stats.orienting or {}).get("fallback", True):
            return res
        first = res.stats
        res = astar_beliefs(problem, progress=progress, positions_matter=True)
        res.stats.algorithm = "orienting, then astar"
        res.stats.orienting = first.orienting
        res.stats.replans += first.replans
        res.stats.verified_steps += first.verified_steps
        res.stats.applied += first.applied
        res.stats.discarded.update(first.discarded)
        res.stats.time += first.time
        return res
    return astar_beliefs(problem, progress=progress)


def plan(query: PlanQuery, seed: int | None = None, progress: Callable[[dict], None] | None = None,
         workers: int = 1) -> Plan:
    """Plan a sequence of guaranteed primitives taking every object into the goal.

    Parameters
    ----------
    query : PlanQuery
    seed : int, optional
        Overrides ``query.seed`` (the transit planner's seed).
    progress : callable, optional
        Receives a dict of search counters about twice a second.
    workers : int
        Processes for the costly analyses: the terms of a footprint push distance refined at once
        in the replay (:func:`primitives.fence.refine.max_push_distance`, through
        :func:`primitives.numerics.parallel.use_workers`) and the report analyses (the footprint
        bound's quadrature nodes, see :func:`primitives.fence.alignment.fence_alignment`); the plan
        and every number are the same for any value. Default 1.

    Returns
    -------
    Plan
        ``success=True`` with the steps, or ``success=False`` with the
        reason and the best belief reached.

    Raises
    ------
    InputError
        If a family rejects its parameters.
    """
    seed = query.seed if seed is None else int(seed)
    current = list(query.objects)
    pusher = query.pusher_start
    steps: list[PlanStep] = []
    totals = Counter()
    discarded = Counter()
    per_object = []
    graphs = []
    cost = 0.0
    travel = 0.0
    success, status, message, best = True, PlanStatus.SUCCESS, "", []
    for i, start in enumerate(query.objects):
        others = [current[j].occupancy() for j in range(len(current)) if j != i]
        keep = shapely.union_all(others) if others else None
        prob = SearchProblem(start=start, goal=query.goal, families=query.families, settings=query.settings,
                             pusher_start=pusher, keep_out=keep, seed=seed * 1000 + i)
        with use_workers(workers):
            res = solve(prob, progress=progress)
        graphs.append(res.graph_log)
        sd = res.stats.to_dict()
        per_object.append(sd)
        for k in ("expanded", "generated", "pruned", "duplicates", "applied", "previews", "replans", "verified_steps"):
            totals[k] += sd[k]
        totals["time"] += sd["time"]
        discarded.update(sd["discarded"])
        if not res.success:
            success, status = False, res.status
            who = f"object {i}: " if len(query.objects) > 1 else ""
            message = who + res.message
            current[i] = res.best_belief
            best = list(res.best_measure)
            break
        for st in res.steps:
            oc = st.outcome
            steps.append(PlanStep(i, st.family, dict(st.primitive.params()), oc.pusher_path, st.transit,
                                  float(st.transit_length), float(st.cost), oc.belief, dict(oc.bounds),
                                  oc.message, float(oc.cost), dict(oc.detail or {})))
            travel += float(oc.cost) + float(st.transit_length)
            if needs_transit(st.primitive, oc):
                pusher = tuple(oc.pusher_path.coords[-1][:2])  # else (a conveyor fence) the pusher did not move
        cost += res.cost
        if res.steps:
            current[i] = res.steps[-1].outcome.belief
    assumptions = list((query.part_outline or {}).get("assumptions") or [])  # planner.cad.Outline.assumptions
    for k, st in enumerate(steps, start=1):
        for name, bd in st.bounds.items():
            if name.startswith("excluded") and not bd.guaranteed:
                assumptions.append(f"step {k} ({st.family}): {name} = {bd.value:.3g} — {bd.note}")
    if success:
        n = len(steps)
        what = "step" + ("s" if n != 1 else "")
        message = (f"plan found: {n} {what}, total {query.settings.objective} cost {cost:g}"
                   + (f" over {len(query.objects)} objects" if len(query.objects) > 1 else ""))
    stats = dict(totals)
    stats["discarded"] = dict(sorted(discarded.items()))
    stats["per_object"] = per_object
    result = Plan(
        success=success, status=status, message=message, steps=steps, cost=cost if success else math.inf,
        travel=travel if success else math.inf, initial=tuple(query.objects), final=tuple(current), query=query,
        seed=seed, best_measure=best, stats=stats, assumptions=assumptions, graph_logs=graphs)
    if query.report:
        result.report = run_reports(query, workers=workers)
    return result
