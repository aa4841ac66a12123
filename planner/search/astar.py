"""Best-first (A*) search over beliefs, composing guaranteed primitives.

A node is a :class:`primitives.contract.Belief` (plus, for the ``"travel"``
objective, the pusher's position); an edge is a primitive instance together
with its guaranteed :class:`~primitives.contract.Outcome`. Only ``Status.OK``
outcomes become edges: ``UNBOUNDED`` and ``INFEASIBLE`` outcomes, primitives
whose pusher or part would leave the workspace or hit an obstacle, and
primitives the pusher cannot reach by a collision-free transit are discarded
and counted in :attr:`SearchStats.discarded`.

Transits carry the pusher's body: a point pusher is the query's pusher disk;
a primitive whose outcome has a ``pusher_body`` (a fence's front segment) is
left and approached by straight motions at its orientation, and in between
the fence moves as the disk that covers it at every orientation (radius: its
half length plus the pusher radius), every motion checked exactly against the
workspace, the obstacles, the other objects and the part's possible region
(:class:`planner.transit.bodies.TransitPlanner`).

Objective
---------
``"steps"``
    The number of primitives. The heuristic is ``h = 0`` on goal beliefs and
    elsewhere at least 1 (one more primitive is needed); when the goal states
    orientations and every family has orientation maps, it is the exact number
    of steps the orientation problem alone still needs from the belief's
    orientations (:class:`~planner.search.orienting.OrientationHeuristic`):
    every plan maps orientation sets as that problem does, so this is a lower
    bound, and it is consistent (one step lowers it by at most one). It is
    switched off (the search restarts with ``h = 1``) if a candidate turns up
    whose orientation map the orientation problem does not have. A* returns a
    plan with the fewest steps.
``"travel"``
    Pusher travel: every primitive's own ``Outcome.cost`` plus the transit
    from the previous pusher position to the primitive's start. The heuristic
    is ``h = 0`` (honest: no useful lower bound on the travel of an unknown
    remaining plan is available from the contract), so A* is uniform-cost
    search and optimal for the transit lengths the transit planner returns.
    The first transit, from an unknown pusher start, is free.

Termination and optimality
--------------------------
Goals are detected when generated and kept as an *incumbent*; the search
stops when the smallest ``f = g + h`` on the open list is no smaller than the
incumbent's cost. With an admissible heuristic every cheaper plan would have a
node with smaller ``f`` still open, so the incumbent is optimal.

Pruning of dominated beliefs
----------------------------
A new belief ``B`` is pruned when it **contains** (``B.covers(A)``, a
superset of) a belief ``A`` already reached at lower or equal cost (and, for
``"travel"``, with the same pusher position). Guaranteed primitives are
monotone — applied to a smaller belief their guaranteed result is no larger —
so any continuation of ``B`` also works from ``A`` at no greater cost, and
``B`` can do no better. The converse reading ("prune ``B`` when it is
contained in an ``A`` already reached") would discard the *better* node and
is wrong. Equal beliefs are the special case of mutual containment. Reached
beliefs are indexed by the start of their first orientation arc, so that a
belief with finitely many orientations is tested only against the reached
beliefs it can contain (:class:`~planner.search.keys.Reached`; the same answer as a full scan).

Determinism
-----------
Candidates are generated in the families' order and each family's own
(deterministic) order; ties on ``f`` are broken by larger ``g`` and then by
generation order; transits are planned with a seed derived from the query's
seed. The same query and seed give the same plan.

References
----------
P. E. Hart, N. J. Nilsson, B. Raphael, "A Formal Basis for the Heuristic
Determination of Minimum Cost Paths", IEEE Trans. SSC 4(2), 1968.
M. A. Peshkin, A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986.
K. Y. Goldberg, "Orienting polygonal parts without sensors", Algorithmica 10, 1993.
"""
from __future__ import annotations

import heapq
import math
import time
from collections.abc import Callable

from primitives.contract import Belief, Outcome, Status, context_of, goal_candidates_of, needs_transit, preview_of
from primitives.errors import InputError

from ..beliefs import belief_key, belief_measure, round_key
from ..transit.bodies import TransitPlanner, path_endpoints
from .failures import FailureLog
from .graph import GraphLog
from .keys import BeliefKeys, Reached, translated
from .orienting import OrientationHeuristic
from .problem import SearchProblem
from .replay import edge_ok, replay_plan
from .result import SearchResult, SearchStats, SearchStatus, Step

__all__ = ["astar_beliefs"]

_MISS = object()


def astar_beliefs(problem: SearchProblem, progress: Callable[[dict], None] | None = None,
                  max_replans: int = 32, heuristic=None, positions_matter: bool | None = None) -> SearchResult:
    """Find a cheapest sequence of primitives taking ``problem.start`` into the goal.

    Parameters
    ----------
    problem : SearchProblem
        Start belief, goal, allowed families, objective, workspace and limits.
    progress : callable, optional
        Called with a dict of counters about every 0.5 s of search.
    max_replans : int
        How many times a plan found on previews may fail its replay before the search gives up.
    heuristic : OrientationHeuristic or False, optional
        The orientation heuristic to use (default: built when the problem allows it; False: none).
    positions_matter : bool, optional
        Use no preview that keeps the input's positions (``detail["positions"] == "input"``).
        Default: when the goal has a position part. The planner also sets it when a plan on
        orientations alone failed its replay for a reason of positions (the workspace, a transit).

    Returns
    -------
    SearchResult
        ``success`` and the steps of an optimal plan, or ``success=False``
        with the reason (limit reached, or search space exhausted) and the
        best belief reached by :func:`~planner.beliefs.belief_measure`.

    Raises
    ------
    InputError
        If a family rejects its parameters, or the objective is unknown.

    Notes
    -----
    *Lazy evaluation.* With the ``"steps"`` objective and ``problem.lazy``,
    a family with a ``preview`` hook is expanded with previews (fences: the
    exact orientation map without the costly push-distance integrals, the
    positions left as they were; push-aside: coarser strips, a superset of the
    positions; spiral herding: the exact regions without the path), and no
    transit is planned during the search. Previews that keep the input's
    positions are not used where positions matter (a position goal, or
    ``positions_matter``). A plan found that way is then **replayed** with
    every primitive's full ``apply`` from the start belief: each step must be
    ``OK`` and pass the workspace checks, each transit must exist, and the
    replayed final belief must pass the goal test. If a replayed step fails,
    that edge (parent belief, primitive) is banned and the search runs again
    (at most ``max_replans`` times). The returned steps always carry the full
    guaranteed outcomes. Optimality is with respect to the previews, which for
    fences give exactly the orientations ``apply`` gives; a replay failure (a
    fence too short, an unbounded push distance, no transit) only removes
    edges. A search on previews with a superset of the positions that ends
    without a plan looks again with ``apply`` (a superset may hide a goal).

    *Goal solving.* With a position goal, the families' ``goal_candidates``
    (:func:`primitives.contract.goal_candidates_of`) are offered beside their
    candidates: travels, stroke offsets and spirals solved for the goal region.

    *No plan.* The message says, per family and reason, why candidates were
    discarded and what would help (:class:`~planner.search.failures.FailureLog`).

    Examples
    --------
    A toy family that halves the orientation arc it is given:

    >>> import math
    >>> from dataclasses import dataclass
    >>> import shapely
    >>> from primitives import ArcSet, Belief, Outcome, Status
    >>> from planner.search import ActionFamily, Goal, SearchProblem
    >>> @dataclass(frozen=True)
    ... class Halve:
    ...     family = "halve"
    ...     needs_transit = False
    ...     def apply(self, b):
    ...         s, m = b.orientations.arcs[0]
    ...         return Outcome(Status.OK, belief=b.with_(orientations=ArcSet(((s, m / 2),))), cost=1.0)
    ...     def params(self):
    ...         return {}
    ...     @classmethod
    ...     def candidates(cls, belief):
    ...         yield cls()
    >>> sq = shapely.box(-1, -1, 1, 1)
    >>> b0 = Belief.make(sq, shapely.Point(0, 0), ArcSet(((0.0, 1.0),)))
    >>> prob = SearchProblem(b0, Goal(orientations=ArcSet(((0.0, 0.3),))), families=(ActionFamily("halve", Halve),))
    >>> res = astar_beliefs(prob)
    >>> res.success, len(res.steps)  # 1 -> 0.5 -> 0.25
    (True, 2)
    """
    if problem.objective not in ("steps", "travel"):
        raise InputError("search.objective", f"must be 'steps' or 'travel', got {problem.objective!r}")
    t0 = time.perf_counter()
    stats = SearchStats()
    banned: set = set()
    st = problem.settings
    transit = TransitPlanner(st.workspace, st.pusher_radius, problem.keep_out, problem.seed, st.transit_time_limit)
    apply_cache: dict[tuple, Outcome] = {}
    preview_cache: dict = {}
    failures = FailureLog()
    heuristic = _orientation_heuristic(problem) if heuristic is None else (heuristic or None)
    previews = True
    while True:
        search = _Search(problem, progress, banned, stats, transit, apply_cache, time.perf_counter(), heuristic,
                         previews, problem.goal.positions is not None if positions_matter is None else positions_matter)
        search.preview_cache = preview_cache
        search.failures = failures
        try:
            res = search.run()
        except _Uncovered:
            # a candidate the orientation heuristic does not know: its values might overestimate
            heuristic = None
            stats.heuristic = "off (a candidate outside the orientation problem)"
            continue
        if not res.success and search.coarse and previews and res.status is SearchStatus.NO_PLAN:
            # previews with a superset of the positions may have hidden a plan: look again with apply
            previews = False
            stats.heuristic = (stats.heuristic or "") + "; searched again without coarse previews"
            continue
        if not res.success or not any(s.preview for s in res.steps):
            break
        if not problem.replay:
            res.message += " (on previews; NOT replayed: the steps carry no guaranteed outcomes)"
            break
        ok, steps, failed, why = replay_plan(problem, [(st.family, st.primitive) for st in res.steps], stats,
                                             transit, apply_cache)
        if ok:
            res.steps = steps
            res.best_belief = steps[-1].outcome.belief if steps else problem.start
            res.cost = sum(s.cost for s in steps)
            res.message += " (replayed with the full guaranteed outcomes)"
            break
        parent = res.steps[failed - 1].outcome.belief if failed > 0 else problem.start
        banned.add((belief_key(parent), res.steps[failed].primitive))
        failures.add_replay(res.steps[failed].family, res.steps[failed].primitive, why)
        stats.replans += 1
        if stats.replans > max_replans:
            res = SearchResult(False, SearchStatus.REPLAN_LIMIT, f"every plan found on previews failed its replay "
                               f"({max_replans} re-plans)", [], math.inf, problem.start, res.best_measure, stats,
                               res.graph_log, [])
            break
    if not res.success:
        why = failures.explain(problem)
        if why:
            res.message += "; why: " + " ".join(why)
    stats.time = time.perf_counter() - t0
    stats.heuristic = stats.heuristic or ("orientation distances" if heuristic is not None else "1 off the goal")
    res.stats = stats
    return res


class _Uncovered(Exception):
    pass


def _orientation_heuristic(problem: SearchProblem):
    """The orientation problem's exact distances (:class:`~planner.search.orienting.OrientationHeuristic`)
    when the goal states orientations, the part is a polygon and every family has orientation
    maps; else None."""
    g = problem.goal
    if problem.objective != "steps" or problem.start.is_disk or (g.orientations is None and
                                                                  g.unique_orientation is None):
        return None
    try:
        h = OrientationHeuristic(problem)
    except InputError:
        raise
    return h if h.ok else None


_SKIP, _STOP, _EXPAND = 0, 1, 2


class _Search:
    """One A* run over beliefs (see the module docstring); :meth:`run` returns the :class:`SearchResult`."""

    def __init__(self, problem: SearchProblem, progress, banned, stats: SearchStats, transit: TransitPlanner,
                 apply_cache, t0: float, heuristic=None, previews: bool = True, positions_matter: bool = False):
        self.problem = problem
        self.progress = progress
        self.banned = banned
        self.stats = stats
        self.transit = transit
        self.apply_cache = apply_cache
        self.t0 = self.last_progress = t0
        self.limits = problem.limits
        self.travel = problem.objective == "travel"
        self.goal = problem.goal
        self.lazy = problem.lazy and not self.travel
        self.use_previews = self.lazy and previews
        self.positions_matter = positions_matter
        self.lazy_transit = self.lazy     # transits only for the steps of a plan (planned in the replay)
        self.preview_cache: dict[tuple, dict] = {}
        self.coarse = False               # a preview stood in with a superset of the positions
        self.G = GraphLog()
        # node records: id -> dict(belief, g, depth, parent, step, pos, key, goal, alive)
        self.nodes: list[dict] = []
        # dominance index: (pusher key, context) -> node ids reached
        # translations no bound, obstacle, other object or goal region can see: beliefs that differ by one
        # are one node (and dominance compares positions up to translation)
        ws = problem.workspace
        self.translate = (problem.goal.positions is None and ws.bounds is None and not ws.obstacles
                          and problem.keep_out is None and not self.travel)
        self.reached = Reached(self.nodes, self.translate)
        # (belief key, (pusher key, context)) -> latest node, with the belief key and the context
        # numbered (equal numbers iff equal values), so that the lookup hashes two ints and a pusher key
        self.by_key: dict[tuple, int] = {}
        self.keyof = BeliefKeys(self.translate)
        self.ctx_ids: dict[tuple, int] = {}
        self.ctx_memo: dict[int, tuple] = {}  # id(primitive) -> (primitive, context, its number)
        self.with_context = [f for f in problem.families if hasattr(f.cls, "context")]
        self.incumbent: int | None = None
        self.oh = heuristic
        self.failures = FailureLog()
        self.counter = 0
        self.open_heap: list[tuple] = []
        self.status, self.message = None, ""
        self.depth_cut = False
        self.best_id, self.best_meas = None, None

    # ----------------------------------------------------------------- helpers
    def h(self, goal: bool, belief: Belief | None = None, ctx: tuple = ()) -> float:
        """0 on goals and for the travel objective; else at least 1, and with the orientation
        heuristic the exact number of steps the orientation problem still needs (a lower bound:
        see :class:`~planner.search.orienting.OrientationHeuristic`)."""
        if self.travel or goal:
            return 0.0
        if self.oh is not None and belief is not None:
            d = self.oh(belief, ctx)
            if d is not None:
                return max(1.0, d)
        return 1.0

    def pkey(self, pos):
        if not self.travel or pos is None:
            return None
        return (round_key(pos[0], 7), round_key(pos[1], 7))

    def context_of(self, prim) -> tuple[tuple, int]:
        hit = self.ctx_memo.get(id(prim))
        if hit is None or hit[0] is not prim:
            ctx = tuple((f.name, tuple(sorted(context_of(f.cls, prim).items()))) for f in self.with_context)
            hit = (prim, ctx, self.ctx_ids.setdefault(ctx, len(self.ctx_ids)))
            self.ctx_memo[id(prim)] = hit
        return hit[1], hit[2]

    def add_node(self, belief, g, depth, parent, step, pos, goal, ctx=()) -> int:
        nid = len(self.nodes)
        k0, kid = self.keyof.ident(belief)
        k = (k0, (self.pkey(pos), ctx))
        self.nodes.append(dict(belief=belief, g=g, depth=depth, parent=parent, step=step, pos=pos, ctx=ctx,
                               key=k, goal=goal, alive=True, bounds=(translated(belief.positions).bounds
                                                                     if self.translate else belief.positions.bounds),
                               tpos=translated(belief.positions) if self.translate else None,
                               omeasure=0.0 if belief.is_disk else belief.orientations.measure))
        self.G.add_node(nid, belief, g=float(g), depth=int(depth), goal=bool(goal), state="open")
        if parent is not None:
            self.G.add_edge(parent, nid, step)
        self.reached.add(k[1], nid, belief)
        fk = (kid, k[1][0], self.ctx_ids.setdefault(ctx, len(self.ctx_ids)))
        old = self.by_key.get(fk)
        if old is not None:
            self.nodes[old]["alive"] = False  # superseded by a cheaper copy (the dominance test let this one through)
        self.by_key[fk] = nid
        return nid

    # ----------------------------------------------------------------- the loop
    def run(self) -> SearchResult:
        problem = self.problem
        start = problem.start
        start_goal = problem.is_goal(start)
        root_ctx = tuple((f.name, tuple(sorted(context_of(f.cls, None).items()))) for f in self.with_context)
        root = self.add_node(start, 0.0, 0, None, None, problem.pusher_start, start_goal, root_ctx)
        self.best_id, self.best_meas = root, belief_measure(start, self.goal.positions, self.goal.orientations)
        self.incumbent = root if start_goal else None
        self.open_heap = [(self.h(start_goal, start, root_ctx), -0.0, self.counter, root)]
        while self.open_heap:
            f, _, _, nid = heapq.heappop(self.open_heap)
            rec = self.nodes[nid]
            if self.incumbent is not None and f >= self.nodes[self.incumbent]["g"] - 1e-12:
                break
            verdict = self._admit(rec)
            if verdict == _STOP:
                break
            if verdict == _EXPAND:
                self._expand(nid, rec)
        return self._result()

    def _admit(self, rec) -> int:
        """Whether to expand the popped node, skip it, or stop the search (a limit)."""
        if not rec["alive"] or rec["goal"]:
            return _SKIP  # superseded, or a goal (goals are never expanded; the incumbent is the cheapest one)
        limits = self.limits
        if rec["depth"] >= limits.max_depth:
            self.depth_cut = True
            return _SKIP
        if self.stats.expanded >= limits.max_nodes:
            self.status, self.message = SearchStatus.NODE_LIMIT, f"node limit reached ({limits.max_nodes} expansions)"
            return _STOP
        now = time.perf_counter()
        if limits.max_time is not None and now - self.t0 > limits.max_time:
            self.status, self.message = SearchStatus.TIME_LIMIT, f"time limit reached ({limits.max_time:g} s)"
            return _STOP
        if self.progress is not None and now - self.last_progress > 0.5:
            self.last_progress = now
            self.progress(dict(self.stats.to_dict(), open=len(self.open_heap), best=self.best_meas,
                               elapsed=now - self.t0))
        return _EXPAND

    def _candidates(self, fam, belief: Belief, ctx_in: dict) -> list:
        kwargs = fam.kwargs
        if hasattr(fam.cls, "context"):
            kwargs.update(dict(ctx_in.get(fam.name, ())) if fam.name in ctx_in else context_of(fam.cls, None))
        try:
            out = list(fam.cls.candidates(belief, **kwargs))
            if self.goal.positions is not None:
                out += goal_candidates_of(fam.cls, belief, self.goal.positions, kwargs)
            return out
        except InputError as exc:
            if exc.field.startswith("primitives."):
                raise
            raise InputError(f"primitives.{fam.name}.{exc.field}", exc.reason, exc.source) from None
        except TypeError as exc:
            raise InputError(f"primitives.{fam.name}", f"bad parameters for this family: {exc}") from None

    def _expand(self, nid: int, rec: dict) -> None:
        self.stats.expanded += 1
        self.G.nodes[nid]["state"] = "expanded"
        belief = rec["belief"]
        ctx_in = dict(rec["ctx"])
        bkey = rec["key"][0]
        # previews of this belief, by primitive: preview_cache[(prim, bkey)] in two levels
        previews = self.preview_cache.get(bkey)
        if previews is None:
            previews = self.preview_cache[bkey] = {}
        for fam in self.problem.families:
            cands = self._candidates(fam, belief, ctx_in)
            if self.oh is not None and not all(self.oh.covers(p, belief) for p in cands):
                raise _Uncovered()
            use_preview = self.use_previews and hasattr(fam.cls, "preview")
            for prim in cands:
                self._try(fam, prim, nid, rec, bkey, previews, use_preview)

    def _outcome(self, prim, belief: Belief, ck, hit, previews, use_preview) -> tuple[Outcome, bool]:
        """The edge's outcome, a preview where the family has one (and the search is lazy), with memos."""
        stats = self.stats
        outcome, is_preview = None, False
        if use_preview:
            if hit is not _MISS:
                outcome = hit
            else:
                outcome = preview_of(prim, belief)
                if outcome is not None and self.positions_matter and \
                        outcome.detail.get("positions", "input") != "superset":
                    outcome = None   # the preview does not say where the part is, and the goal does ask
                if ck is not None:
                    previews[prim] = outcome
                stats.previews += outcome is not None
            is_preview = outcome is not None
            if is_preview and outcome.detail.get("positions") == "superset":
                self.coarse = True
        if outcome is None:
            outcome = self.apply_cache.get(ck) if ck is not None else None
        if outcome is None:
            stats.applied += 1
            outcome = prim.apply(belief)
            if ck is not None:
                self.apply_cache[ck] = outcome
        return outcome, is_preview

    def _try(self, fam, prim, nid: int, rec: dict, bkey, previews, use_preview) -> None:
        """Generate the child of node ``nid`` by ``prim`` unless it is banned, fails, or is dominated."""
        stats = self.stats
        try:
            hit = previews.get(prim, _MISS)  # also checks that prim is hashable
            ck = (prim, bkey)
        except TypeError:
            ck, hit = None, _MISS
        if ck is not None and self.banned and (bkey, prim) in self.banned:
            stats.discarded["banned"] += 1
            return
        belief = rec["belief"]
        outcome, is_preview = self._outcome(prim, belief, ck, hit, previews, use_preview)
        if outcome.status is not Status.OK or outcome.belief is None:
            stats.discarded[getattr(outcome.status, "value", str(outcome.status))] += 1
            self.failures.add(fam, prim, outcome, None, belief)
            return
        why = edge_ok(self.problem, outcome) if not is_preview or outcome.detail.get("swept") == "exact" else None
        if why:
            stats.discarded["collision"] += 1
            self.failures.add(fam, prim, "collision", why)
            return
        path, tlen = None, 0.0
        pos = rec["pos"]
        deferred = False
        if needs_transit(prim, outcome) and self.lazy_transit:
            deferred = True      # planned with the full outcome when the step is replayed
        elif needs_transit(prim, outcome):
            start_pt, end_pt = path_endpoints(outcome)
            step0 = rec["step"]
            prev = step0.outcome if step0 is not None else None
            path, tlen, why = self.transit(rec["pos"], start_pt, belief,
                                           self.transit.retreat(step0.primitive if step0 is not None else None,
                                                                belief), prev, outcome)
            if path is None and rec["pos"] is not None:
                stats.discarded["transit"] += 1
                self.failures.add(fam, prim, "transit", why)
                return
            pos = end_pt
        edge = 1.0 if not self.travel else float(outcome.cost) + tlen
        self._generate(fam, prim, nid, rec, outcome, is_preview, path, tlen, pos, edge, deferred)

    def _generate(self, fam, prim, nid, rec, outcome, is_preview, path, tlen, pos, edge, deferred=False) -> None:
        stats = self.stats
        g = rec["g"] + edge
        nb = outcome.belief
        stats.generated += 1
        ctx, ctx_id = self.context_of(prim)
        nk, nkid = self.keyof.ident(nb)
        # dominance: an equal belief (same pusher key and context) reached at no greater cost,
        # or one contained in nb
        pos_key = self.pkey(pos)
        old = self.by_key.get((nkid, pos_key, ctx_id))
        if old is not None and self.nodes[old]["g"] <= g + 1e-12:
            stats.duplicates += 1
            stats.pruned += 1
            return
        if self.reached.dominated(nb, g, (pos_key, ctx), nk):
            stats.pruned += 1
            return
        goal = self.problem.is_goal(nb)
        step = Step(fam.name, prim, outcome, path, tlen, edge, is_preview or deferred)
        cid = self.add_node(nb, g, rec["depth"] + 1, nid, step, pos, goal, ctx)
        stats.max_depth_reached = max(stats.max_depth_reached, rec["depth"] + 1)
        meas = belief_measure(nb, self.goal.positions, self.goal.orientations)
        if meas < self.best_meas or (meas == self.best_meas and g < self.nodes[self.best_id]["g"]):
            self.best_id, self.best_meas = cid, meas
        if goal:
            self.G.nodes[cid]["state"] = "goal"
            if self.incumbent is None or g < self.nodes[self.incumbent]["g"] - 1e-12:
                self.incumbent = cid
        self.counter += 1
        heapq.heappush(self.open_heap, (g + self.h(goal, nb, ctx), -g, self.counter, cid))

    def _result(self) -> SearchResult:
        nodes, G, stats = self.nodes, self.G, self.stats
        if self.incumbent is not None:
            chain = []
            n = self.incumbent
            while n is not None:
                chain.append(n)
                n = nodes[n]["parent"]
            chain.reverse()
            steps = [nodes[n]["step"] for n in chain[1:]]
            for n in chain:
                G.nodes[n]["plan"] = True
            cost = nodes[self.incumbent]["g"]
            what = "steps" if not self.travel else "travel"
            return SearchResult(True, SearchStatus.SUCCESS, f"plan found: {len(steps)} step(s), {what} cost {cost:g}",
                                steps, cost, nodes[self.incumbent]["belief"], (0.0, 0.0, 0.0), stats, G, chain)
        status, message = self.status, self.message
        if status is None:
            if self.depth_cut:
                status, message = SearchStatus.DEPTH_LIMIT, \
                    f"no plan within the depth limit ({self.limits.max_depth} steps)"
            else:
                status, message = SearchStatus.NO_PLAN, \
                    "no plan exists with the allowed primitives (every reachable belief was explored)"
        return SearchResult(False, status, message, [], math.inf, nodes[self.best_id]["belief"], self.best_meas,
                            stats, G, [])
