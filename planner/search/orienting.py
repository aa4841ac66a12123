"""Complete sensorless orienting: breadth-first search over orientation sets under exact set-valued maps.

When the goal has no position part, only the part's orientation matters to the
goal, and every family of the query says exactly what its primitives do to an
orientation set (the contract's ``orientation_map`` hook,
:class:`primitives.contract.OrientationMap`), the planning problem is a search
over *orientation sets* under set-valued maps (Goldberg 1993; with a friction
interval the maps are the exact unions over every friction in it). This module
solves that problem exactly and fast, and then hands the plan to the replay
(:func:`~planner.search.replay.replay_plan`), which computes every step's full
guaranteed outcome (push distances, positions, transits).

The search
----------
A state is the set of possible orientations, folded modulo the part's symmetry
period ``P = 2π/symmetry``, together with the families' context (the side of the
last conveyor fence). Breadth-first search from the start set, testing goals
when states are generated, returns a plan with the fewest steps over the given
finite set of actions: BFS expands every state of depth ``d`` before any of
depth ``d + 1``, and every edge costs one step. Of several shortest plans it
returns the first it meets, trying actions by their ``OrientationMap.weight``
(fences: ``1/sin α``, their travel per unit advance, so steeper fences first)
and then in candidate order. The map of every action is
exact (the orientations ``apply`` returns, with the same exclusion of unstable
equilibria), so a plan found here is a plan of the real problem unless a
check the map does not make fails on replay: one of position (the workspace,
a transit, a fence too short), or a push distance that is not finite (its
bound diverges for a start near an unstable equilibrium). Then that edge is
banned and the search runs again (:func:`orient_beliefs`). A push that may not
end (a jam, an infinite push distance) fails from every orientation set that
contains the one it failed from, so it is banned from all of them and the
search stays exact; when replays keep failing for a reason that may depend on
positions, the planner falls back to the search over full beliefs
(:mod:`planner.search.astar`), which applies every candidate it meets.

Speed
-----
* *A finite universe of orientations.* After the first step every
  orientation the part can have is a flush orientation of some base map
  (one part, fence angle and friction), shifted by some action's direction:
  a finite set, numbered as it is met. For every action and every such
  orientation the outcome is computed once, from the map's pieces
  (``FenceFrameMap.pointwise``): the bitmask of final edges, or "may not
  end" (no guaranteed end, or a push distance that diverges in closed form
  from every start of the piece: a translation possible, or the sense not
  determined, in a vertex phase after the first,
  :mod:`primitives.fence.divergence`; asked only for the pieces the
  orientations meet), or "decide exactly" for an orientation within ``1e-8`` of a
  breakpoint (those, and sets with arcs of positive length, go through the
  map's exact ``image``).
* *Whole levels at once.* The search is level by level; the images of every
  state of a level under every action are an OR of table entries over the
  state's orientations (one numpy expression), and the children are
  deduplicated by (action's base, final-edge mask) before any key is formed.
* *Subset dominance.* The maps are monotone (the image of a subset is a
  subset of the image) and the goal is inherited by subsets, so a state that
  contains a state of the same context expanded at the same or a lower depth
  is not expanded: it is never needed for a shortest plan (bit sets of the
  quantised orientations, smaller sets first within a level).
* *Rotations.* When every context's actions are invariant under rotation by
  ``Δ`` (table fences at directions every ``Δ``: a direction ``d`` and its
  base map ``M`` act as ``θ ↦ d + M(θ − d)``) and the goal is too (one
  orientation, whichever), a state and its rotation by ``Δ`` have the same
  optimal remaining plan, so they are one node. Folded modulo ``P`` the states
  are then equal up to rotations by multiples of ``g = 2π/lcm(2π/Δ, symmetry)``;
  the key of a state is the smallest of its rotations that put one of its
  points in ``[0, g)`` (quantised to 1e-8 rad). A state reached from a base by
  a set of final edges then has a key that depends on the edges only.

Used as a heuristic
-------------------
:class:`OrientationHeuristic` explores the whole reachable graph of the
orientation problem once and computes, by a backward breadth-first search, the
exact number of steps each orientation state needs. Any plan of the full
problem maps orientation sets as the orientation problem does (the maps do not
depend on the positions), so this is a lower bound on the remaining steps of
every belief with those orientations — an admissible and consistent A*
heuristic — provided the A* search offers no action the orientation problem
lacks (checked as it goes: ``covers``).

References
----------
K. Y. Goldberg, "Orienting polygonal parts without sensors", Algorithmica 10, 1993.
M. A. Erdmann, M. T. Mason, "An exploration of sensorless manipulation", IEEE J. Robotics
and Automation 4(4), 1988.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import reduce

import numpy as np

from primitives.arcs import TWO_PI, ArcSet
from primitives.contract import Belief, Outcome, Status, context_of, orientation_map_of
from primitives.errors import InputError

from ..beliefs import belief_measure
from ..transit.bodies import TransitPlanner
from .failures import FailureLog
from .graph import GraphLog
from .problem import Goal, SearchLimits, SearchProblem
from .replay import replay_plan
from .result import SearchResult, SearchStats, SearchStatus, Step

__all__ = ["OrientationSpace", "OrientationHeuristic", "OrientingResult", "orienting_applicable", "orient_search",
           "orient_beliefs"]

_Q = 1e-8          # key quantum (radians)
_LOOSE = 1e-6      # cell boundaries of the rotation key sit 1e-6 g past multiples of g


def orienting_applicable(problem: SearchProblem) -> str | None:
    """``None`` if :func:`orient_beliefs` can solve ``problem``, else why not.

    It can when the part is a polygon, the goal has no position part and states an orientation
    goal, the objective is ``"steps"``, and every candidate of every family at the start has an
    orientation map (:func:`primitives.contract.orientation_map_of`).
    """
    if problem.start.is_disk:
        return "the part is a disk"
    g = problem.goal
    if g.positions is not None:
        return "the goal has a position part"
    if g.orientations is None and g.unique_orientation is None:
        return "the goal says nothing about orientations"
    if problem.objective != "steps":
        return "the objective is not 'steps'"
    try:
        space = OrientationSpace(problem)
    except _NoMap as exc:
        return str(exc)
    _LAST_SPACE[:] = [problem, space]   # orient_beliefs(problem) starts from it
    return None


_LAST_SPACE: list = []


class _NoMap(Exception):
    pass


class _Restart(Exception):
    pass


_OK, _UNSURE, _UNBOUNDED = 0, 1, 2


class OrientationSpace:
    """The orientation-only problem of a :class:`~planner.search.problem.SearchProblem`.

    Parameters
    ----------
    problem : SearchProblem
        Its start belief gives the part, friction and symmetry; its families' candidates at the
        start belief (per context) are the actions; its goal's orientation part is the goal.
    reduce : bool
        Use rotation keys where the actions and the goal allow them.

    Raises
    ------
    InputError
        If a family rejects its parameters.

    Notes
    -----
    Candidates are drawn at the start belief for every context (the families' candidates and
    their orientation maps must not depend on the belief's positions: true of fence pushes).
    """

    def __init__(self, problem: SearchProblem, reduce: bool = True):
        self.problem = problem
        b = problem.start
        self.belief = b
        self.sym = max(int(b.symmetry), 1)
        self.period = TWO_PI / self.sym
        g = problem.goal
        self.goal = Goal(None, g.orientations, g.unique_orientation)  # the orientation part of the goal
        self.with_context = [f for f in problem.families if hasattr(f.cls, "context")]
        self.ctx_ids: dict[tuple, int] = {}
        self.ctx_values: list[tuple] = []
        self.root_ctx = self._ctx_id(tuple((f.name, tuple(sorted(context_of(f.cls, None).items()))) for f in
                                          self.with_context))
        self.reduce = bool(reduce) and self.goal.orientations is None
        self.delta: float | None = None   # rotation step of the action set (None: no rotation keys)
        self.g = self.period              # rotation step of keys
        self.images = 0
        # actions: one row per distinct primitive, in order of discovery
        self._aid: dict = {}
        self.act_items: list[tuple] = []        # (family name, primitive)
        self.act_base: list[int] = []
        self.act_shift: list[float] = []
        self.act_ctx: list[int] = []            # context after the action
        self.act_weight: list[float] = []       # OrientationMap.weight (ties between equally short plans)
        self.bases: list = []
        self._base_idx: dict[int, int] = {}
        self._ctx_acts: dict[int, np.ndarray] = {}
        self._prim_ctx: dict[int, tuple] = {}
        # the universe of finite orientations (index 0: padding, no orientation)
        self.u_vals: list[float] = [math.nan]
        self._uv = np.full(64, math.nan)         # the same values as an array
        self._amc: dict[tuple, tuple] = {}       # (action, mask) -> (key, universe ids) (no rotation keys)
        self._act_edges: dict[int, tuple] = {}   # action -> (universe id, quantised value) of each final edge
        self._u_index: dict[int, int] = {}
        self._mask = np.zeros((8, 64), dtype=np.int64)
        self._flag = np.zeros((8, 64), dtype=np.int8)
        self._filled = (0, 1)                   # (actions, orientations) the tables hold
        self._children: dict[tuple, tuple] = {}  # (action, mask) -> (universe ids, key)
        self._goal_memo: dict[tuple, bool] = {}
        self._goal_arcs = None
        self._images: dict[tuple, ArcSet | None] = {}   # (base, arcs in its frame) -> exact image
        self.actions(self.root_ctx)

    # ------------------------------------------------------------------ contexts and actions
    def _ctx_id(self, ctx: tuple) -> int:
        i = self.ctx_ids.get(ctx)
        if i is None:
            i = self.ctx_ids[ctx] = len(self.ctx_values)
            self.ctx_values.append(ctx)
        return i

    def _ctx_after(self, prim) -> int:
        hit = self._prim_ctx.get(id(prim))
        if hit is None or hit[0] is not prim:
            ctx = tuple((f.name, tuple(sorted(context_of(f.cls, prim).items()))) for f in self.with_context)
            hit = self._prim_ctx[id(prim)] = (prim, self._ctx_id(ctx))
        return hit[1]

    def _candidates(self, fam, ctx: dict) -> list:
        kwargs = fam.kwargs
        if hasattr(fam.cls, "context"):
            kwargs.update(dict(ctx.get(fam.name, ())) if fam.name in ctx else context_of(fam.cls, None))
        try:
            return list(fam.cls.candidates(self.belief, **kwargs))
        except InputError as exc:
            if exc.field.startswith("primitives."):
                raise
            raise InputError(f"primitives.{fam.name}.{exc.field}", exc.reason, exc.source) from None
        except TypeError as exc:
            raise InputError(f"primitives.{fam.name}", f"bad parameters for this family: {exc}") from None

    def actions(self, ctx_id: int) -> np.ndarray:
        """Ids of the actions available in context ``ctx_id``: by ``OrientationMap.weight``, then in candidate order."""
        hit = self._ctx_acts.get(ctx_id)
        if hit is not None:
            return hit
        ctx = dict(self.ctx_values[ctx_id])
        ids, weights = [], []
        for fam in self.problem.families:
            for prim in self._candidates(fam, ctx):
                try:
                    k = ("h", prim)
                    hash(k)
                except TypeError:
                    k = ("id", id(prim))
                a = self._aid.get(k)
                if a is None:
                    om = orientation_map_of(prim, self.belief)
                    if om is None:
                        raise _NoMap(f"family {fam.name!r} gives no orientation map for this part")
                    bi = self._base_idx.get(id(om.base))
                    if bi is None:
                        bi = self._base_idx[id(om.base)] = len(self.bases)
                        self.bases.append(om.base)
                    a = self._aid[k] = len(self.act_items)
                    self.act_items.append((fam.name, prim))
                    self.act_base.append(bi)
                    self.act_shift.append(float(om.shift))
                    self.act_ctx.append(self._ctx_after(prim))
                    self.act_weight.append(float(getattr(om, "weight", 0.0)))
                ids.append(a)
                weights.append(self.act_weight[a])
        # cheaper actions first (OrientationMap.weight), else in candidate order: of several shortest
        # plans the search returns the first it meets
        order = sorted(range(len(ids)), key=lambda i: (weights[i], i))
        arr = np.array([ids[i] for i in order], dtype=np.int64)
        self._ctx_acts[ctx_id] = arr
        self._check_rotation(ctx_id, arr)
        return arr

    def _check_rotation(self, ctx_id: int, acts: np.ndarray) -> None:
        """Find (at the root context) or check (at later ones) the rotation step ``Δ`` under which the
        action set is invariant; a later context that breaks it raises :class:`_Restart`."""
        if not self.reduce:
            return
        by_base: dict[int, list] = {}
        for a in acts.tolist():
            by_base.setdefault(self.act_base[a], []).append(self.act_shift[a])
        steps = [_invariant_step(np.array(v)) for v in by_base.values()]
        k = reduce(math.gcd, [int(round(TWO_PI / s)) for s in steps]) if steps else 1
        if ctx_id == self.root_ctx:
            if k > 1:
                self.delta = TWO_PI / k
                self.g = TWO_PI / (k * self.sym // math.gcd(k, self.sym))
            return
        if self.delta is not None and k % int(round(TWO_PI / self.delta)):
            raise _Restart()

    # ------------------------------------------------------------------ the universe and its tables
    def u_ids(self, pts: np.ndarray) -> np.ndarray:
        """Universe ids of world orientations (new ones are added; their table entries are filled
        before the next level)."""
        out = np.empty(len(pts), dtype=np.int64)
        for j, x in enumerate(pts.tolist()):
            q = int(round(x * 1e12))
            i = self._u_index.get(q)
            if i is None:
                i = self._u_index[q] = len(self.u_vals)
                self.u_vals.append(float(x))
                if i >= len(self._uv):
                    self._uv = np.concatenate([self._uv, np.full(max(len(self._uv), 64), math.nan)])
                self._uv[i] = x
            out[j] = i
        return out

    def _tables(self):
        """The outcome tables, with every registered action and orientation filled in."""
        na, nu = len(self.act_items), len(self.u_vals)
        fa, fu = self._filled
        if (na, nu) == (fa, fu):
            return self._mask, self._flag
        ca, cu = self._mask.shape
        if na > ca or nu > cu:
            ca2, cu2 = max(ca, 2 * na), max(cu, 2 * nu)
            m2 = np.zeros((ca2, cu2), dtype=np.int64)
            f2 = np.zeros((ca2, cu2), dtype=np.int8)
            m2[:ca, :cu], f2[:ca, :cu] = self._mask, self._flag
            self._mask, self._flag = m2, f2
        if na > fa:
            self._fill(np.arange(fa, na), np.arange(1, nu))
        if nu > fu and fa:
            self._fill(np.arange(0, fa), np.arange(fu, nu))
        self._filled = (na, nu)
        return self._mask, self._flag

    def _fill(self, acts: np.ndarray, us: np.ndarray) -> None:
        if not len(acts) or not len(us):
            return
        V = self._uv[us]
        base_of = np.array(self.act_base, dtype=np.int64)[acts]
        shifts = np.array(self.act_shift, dtype=float)[acts]
        for bi in np.unique(base_of).tolist():
            rows = acts[base_of == bi]
            D = shifts[base_of == bi]
            pw = getattr(self.bases[bi], "pointwise", None)
            pw = pw() if pw is not None else None
            if pw is None:
                self._flag[np.ix_(rows, us)] = _UNSURE
                continue
            bp = pw.breakpoints
            nb = len(bp)
            rel = np.mod(V[None, :] + (-D)[:, None], TWO_PI)   # ArcSet.shift(-d)'s operation
            i = (np.searchsorted(bp, rel, side="right") - 1) % nb
            ip = (i + 1) % nb
            dl = np.abs(np.mod(rel - bp[i] + math.pi, TWO_PI) - math.pi)
            dr = np.abs(np.mod(rel - bp[ip] + math.pi, TWO_PI) - math.pi)
            at_l, at_r = dl <= pw.on, dr <= pw.on
            unsure = ((dl > pw.on) & (dl <= pw.near)) | ((dr > pw.on) & (dr <= pw.near)) | (at_l & at_r)
            mask = np.where(at_l, pw.point_masks[i], np.where(at_r, pw.point_masks[ip], pw.piece_masks[i]))
            unb = np.where(at_l, pw.point_unbounded[i], np.where(at_r, pw.point_unbounded[ip],
                                                                  pw.piece_unbounded[i]))
            if pw.piece_diverges is not None:
                # a push distance that diverges in closed form from every start of the piece (or at the
                # breakpoint): "may not end", decided here instead of on replay; asked only for the
                # pieces and breakpoints these orientations meet
                ii = np.where(at_l, i, np.where(at_r, ip, i))
                pt = (at_l | at_r) & ~unsure
                pc = ~(at_l | at_r) & ~unsure
                div = np.zeros(ii.shape, dtype=bool)
                if pc.any():
                    div[pc] = pw.piece_diverges(ii[pc])
                if pt.any():
                    div[pt] = pw.point_diverges(ii[pt])
                unb = unb | div
            self._mask[np.ix_(rows, us)] = np.where(unsure, 0, mask)
            self._flag[np.ix_(rows, us)] = np.where(unsure, _UNSURE, np.where(unb, _UNBOUNDED, _OK))

    # ------------------------------------------------------------------ keys and goals
    def key_points(self, pts: np.ndarray) -> tuple:
        """Canonical key of a finite orientation set (world radians): folded modulo the symmetry,
        quantised, and with rotation keys the smallest of its rotations."""
        P, g = self.period, self.g
        x = np.mod(pts, P)
        qp = int(round(P / _Q))
        if self.delta is None:
            return tuple(sorted(set((np.round(x / _Q).astype(np.int64) % qp).tolist())))
        best = None
        for c in np.unique(np.floor(x / g + _LOOSE)) * g:
            y = tuple(sorted(set((np.round(np.mod(x - c, P) / _Q).astype(np.int64) % qp).tolist())))
            if best is None or y < best:
                best = y
        return best

    def key_arcs(self, arcs: ArcSet) -> tuple:
        folded = arcs.modulo(self.period) if self.sym > 1 else arcs
        return ("arcs",) + tuple((round(s, 9), round(m, 9)) for s, m in folded.arcs)

    def state(self, arcs: ArcSet) -> tuple[tuple, np.ndarray | None]:
        """``(orientation key, universe ids or None)`` of an orientation set (None: it has arcs of
        positive length)."""
        if arcs.arcs and all(m == 0.0 for _, m in arcs.arcs):
            pts = np.array([s for s, _ in arcs.arcs], dtype=float)
            return self.key_points(pts), self.u_ids(pts)
        return self.key_arcs(arcs), None

    def is_goal(self, node_arcs: ArcSet) -> bool:
        """The goal test of :class:`~planner.search.problem.Goal` on the orientations alone."""
        b = self.belief
        return self.goal.contains(Belief(b.shape, b.positions, node_arcs, b.mu_c, b.symmetry))

    def is_goal_points(self, pts: np.ndarray) -> bool:
        """:meth:`is_goal` of a finite orientation set, the same tests without building an ArcSet:
        every point inside the goal arcs (modulo the symmetry, ``ArcSet.covers`` with its
        tolerance 1e-9) and the spread (``orientation_spread``: the period minus the largest
        cyclic gap of the folded points) within ``unique_orientation`` + 1e-9."""
        g = self.goal
        if g.orientations is not None:
            arcs = self._goal_arcs
            if arcs is None:
                arcs = self._goal_arcs = (g.orientations.modulo(self.period) if self.sym > 1 else g.orientations)
            if not arcs.is_full:
                tol = 1e-9
                ok = np.zeros(len(pts), dtype=bool)
                for t, m in arcs.arcs:
                    ok |= np.mod(pts - t + tol, TWO_PI) <= m + 2 * tol
                if not ok.all():
                    return False
        if g.unique_orientation is not None:
            k = self.sym
            x = np.sort(np.mod(k * pts, TWO_PI))
            gaps = np.diff(np.append(x, x[0] + TWO_PI))
            spread = max(TWO_PI - float(gaps.max()), 0.0) / k
            return spread <= g.unique_orientation + 1e-9
        return True

    def goal_of(self, key: tuple, u: np.ndarray | None, arcs: ArcSet | None) -> bool:
        """The goal test, memoised on the orientation key (a function of it: the goal is a test of
        the folded set, and with rotation keys it is rotation-invariant).

        For "one orientation" goals the quantised values of a point key decide when they are
        clear (each value is within half a quantum of its point, so the spread differs from the
        quantised one by at most one quantum); else the points are tested."""
        hit = self._goal_memo.get(key)
        if hit is None and u is not None and self.goal.orientations is None and key and key[0] != "arcs":
            w = self.goal.unique_orientation
            qs = key
            if len(qs) == 1:
                sq = 0
            else:
                qp = int(round(self.period / _Q))
                gaps = [b - a for a, b in zip(qs, qs[1:])] + [qs[0] + qp - qs[-1]]
                sq = qp - max(gaps)
            if (sq + 1) * _Q <= w + 1e-9:
                hit = True
            elif (sq - 1) * _Q > w + 1e-9:
                hit = False
            if hit is not None:
                self._goal_memo[key] = hit
        if hit is None:
            if u is not None:
                hit = self.is_goal_points(self._uv[u])
            else:
                hit = self.is_goal(arcs)
            self._goal_memo[key] = hit
        return hit

    # ------------------------------------------------------------------ images
    def exact_child(self, a: int, arcs: ArcSet):
        """``(key, universe ids or None, world arcs)`` of action ``a`` on ``arcs``, by the base's exact
        ``image``; None where the action may not end."""
        bi, d = self.act_base[a], self.act_shift[a]
        rel = arcs.shift(-d)
        mk = (bi, rel.arcs)   # the same input in the base's frame has the same image (the full circle: every action)
        if mk in self._images:
            img = self._images[mk]
        else:
            self.images += 1
            img = self._images[mk] = self.bases[bi].image(rel)
        if img is None:
            return None
        w = img.shift(d)
        if w.is_empty:
            return None
        key, u = self.state(w)
        return key, u, w

    def same_input(self, prim, arcs: ArcSet) -> list:
        """The primitives of the actions that share ``prim``'s base map and see ``arcs`` (world frame) as
        the same orientations in their own frame (for ``prim`` itself: at least it)."""
        om = orientation_map_of(prim, self.belief)
        if om is None:
            return [prim]
        ref = arcs.shift(-float(om.shift)).arcs
        bi = self._base_idx.get(id(om.base))
        out = [prim]
        for a, (_, p) in enumerate(self.act_items):
            if p is prim or self.act_base[a] != bi:
                continue
            rel = arcs.shift(-self.act_shift[a]).arcs
            if len(rel) == len(ref) and all(abs(x - y) <= 1e-12 and abs(m - n) <= 1e-12
                                            for (x, m), (y, n) in zip(rel, ref)):
                out.append(p)
        return out

    def child_key(self, a: int, m: int) -> tuple:
        """Orientation key of the state of final-edge mask ``m`` of action ``a``'s base (with rotation
        keys a function of the base and the mask only)."""
        if self.delta is None:
            return self._child_am(a, m)[0]
        ck = (self.act_base[a], m)
        hit = self._children.get(ck)
        if hit is None:
            hit = self._children[ck] = self.key_points(self.child_points(a, m))
        return hit

    def child_u(self, a: int, m: int) -> np.ndarray:
        """Universe ids of the state of final-edge mask ``m`` of action ``a``."""
        if self.delta is None:
            return self._child_am(a, m)[1]
        return self.u_ids(self.child_points(a, m))

    def _child_am(self, a: int, m: int) -> tuple:
        """``(key, universe ids)`` of action ``a``'s state of mask ``m``, without rotation keys: from
        per-action arrays of each final edge's universe id and quantised folded value (the key is
        :meth:`key_points`' sorted set of those values)."""
        hit = self._amc.get((a, m))
        if hit is None:
            tab = self._act_edges.get(a)
            if tab is None:
                eo = self.bases[self.act_base[a]].pointwise().edge_orientations
                pts = np.mod(eo + self.act_shift[a], TWO_PI)
                qp = int(round(self.period / _Q))
                tab = self._act_edges[a] = (self.u_ids(pts), (np.round(np.mod(pts, self.period) / _Q)
                                                               .astype(np.int64) % qp).tolist())
            edges = _EDGES.get(m)
            if edges is None:
                if len(_EDGES) > 65536:
                    _EDGES.clear()
                edges = _EDGES[m] = _edges_of(m)
            q = tab[1]
            hit = self._amc[(a, m)] = (tuple(sorted({q[e] for e in edges})), tab[0][edges])
        return hit

    def child_points(self, a: int, m: int) -> np.ndarray:
        """World orientations of final-edge mask ``m`` of action ``a`` (as ``apply`` computes them)."""
        eo = self.bases[self.act_base[a]].pointwise().edge_orientations
        return np.sort(np.mod(eo[_edges_of(m)] + self.act_shift[a], TWO_PI))

    def points_of(self, u: np.ndarray) -> np.ndarray:
        return self._uv[u]


_EDGES: dict[int, list[int]] = {}


def _edges_of(mask: int) -> list[int]:
    out = []
    e = 0
    while mask:
        if mask & 1:
            out.append(e)
        mask >>= 1
        e += 1
    return out


def _invariant_step(shifts: np.ndarray) -> float:
    """The smallest rotation ``r > 0`` (a divisor of 2π) with ``shifts + r == shifts`` modulo 2π."""
    s = np.sort(np.mod(shifts, TWO_PI))
    k = len(s)
    if k <= 1:
        return TWO_PI
    for m in range(1, k + 1):
        if k % m:
            continue
        r = TWO_PI * m / k
        t = np.sort(np.mod(s + r, TWO_PI))
        d = np.abs(np.mod(t - s + math.pi, TWO_PI) - math.pi)
        if float(d.max()) <= 1e-9:
            return r
    return TWO_PI


def _points_to_arcs(pts: np.ndarray) -> ArcSet:
    return ArcSet.from_arcs([(float(p), float(p)) for p in pts])


# ---------------------------------------------------------------------- the breadth-first search
@dataclass
class _Nodes:
    """The explored states, as parallel lists (node id = index)."""

    key: list
    u: list            # universe ids (np.ndarray) or None
    arcs: list         # ArcSet or None (built on demand from u)
    ctx: list
    depth: list
    parent: list
    action: list       # action id or -1


@dataclass
class OrientingResult:
    """The outcome of :func:`orient_search`: the plan's actions, or why there is none."""

    success: bool
    status: SearchStatus
    message: str
    actions: list[tuple[str, object]]
    beliefs: list[ArcSet]           # orientation set after each action
    nodes: int
    expanded: int
    time: float
    space: OrientationSpace
    keys: list | None = None        # search key of the state before each action
    failed: list | None = None      # ((family, primitive), orientations) of actions that may not end
    closest: int | None = None      # fewest orientation classes of a state reached (no plan)
    pruned: int = 0                 # states not expanded because they contain one that was (dominance)


class _Explorer:
    """Level-by-level breadth-first exploration of an :class:`OrientationSpace`.

    ``run(stop_at_goal=True)`` stops at the first goal generated; ``run(False)`` explores every
    reachable state (goals are not expanded) and records every edge, for distances to the goal.
    """

    CHUNK = 4096   # states of one level evaluated at once

    def __init__(self, space: OrientationSpace, start: ArcSet, limits, banned: set, t0: float,
                 dominance: bool = True, unbounded: set | None = None):
        self.sp = space
        self.use_dominance = dominance
        self.limits = limits
        self.t0 = t0
        self._bit: dict[int, int] = {}          # quantised folded orientation -> bit of the state sets
        self._nbits: dict[int, int | None] = {}  # node -> its bit set
        self.banned: dict[tuple, set] = {}
        for key, prim in banned:
            a = space._aid.get(("h", prim)) if _hashable(prim) else space._aid.get(("id", id(prim)))
            if a is not None:
                self.banned.setdefault(key, set()).add(a)
        # actions that may not end from an orientation set, and so from every set that contains it
        self.sup_bans: dict[int, list[int]] = {}   # action -> bit sets (finite states)
        self.arc_bans: dict[tuple, set] = {}       # orientation key of a state with arcs -> actions
        for okey, prim in unbounded or ():
            a = space._aid.get(("h", prim)) if _hashable(prim) else space._aid.get(("id", id(prim)))
            if a is None:
                continue
            b = self._bits_of(okey)
            if b is None:
                self.arc_bans.setdefault(okey, set()).add(a)
            else:
                self.sup_bans.setdefault(a, []).append(b)
        k0, u0 = space.state(start)
        key0 = (k0, space.root_ctx)
        self.N = _Nodes([key0], [u0], [start], [space.root_ctx], [0], [None], [-1])
        self.seen = {key0: 0}
        self.expanded = 0
        self._masks = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        self._n_masks = 0
        self._codes = (np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        self.edges: list[tuple[np.ndarray, np.ndarray]] = []
        self.goals: list[int] = []
        self.status = None
        self.failed: dict[int, int] = {}       # action -> first state from which it may not end
        self.n_failed = 0
        self.dominance = False                  # prune states that contain an expanded one (run(True))
        self.pruned = 0
        self._dom: dict[int, dict[int, list[int]]] = {}   # ctx -> lowest bit -> bit sets of kept states

    def is_goal(self, nid: int) -> bool:
        N = self.N
        return self.sp.goal_of(N.key[nid][0], N.u[nid], N.arcs[nid])

    def _new(self, key, u, arcs, ctx, depth, parent, action) -> tuple[int, bool]:
        nid = self.seen.get(key)
        if nid is not None:
            return nid, False
        N = self.N
        nid = len(N.key)
        self.seen[key] = nid
        N.key.append(key)
        N.u.append(u)
        N.arcs.append(arcs)
        N.ctx.append(ctx)
        N.depth.append(depth)
        N.parent.append(parent)
        N.action.append(action)
        return nid, True

    def run(self, stop_at_goal: bool = True) -> int | None:
        """Explore; return the first goal node (``stop_at_goal``) or None."""
        lim = self.limits
        if self.is_goal(0):
            self.goals.append(0)
            if stop_at_goal:
                return 0
            return None
        # dominance needs every edge of the larger state to be allowed from the smaller one: off with
        # banned edges (a failed replay's position), not with the bans of unbounded pushes (a superset
        # of a set a push may not end from is banned too)
        self.dominance = self.use_dominance and stop_at_goal and not self.banned
        level = self._undominated([0])
        depth = 0
        while level:
            if depth >= lim.max_depth:
                self.status = SearchStatus.DEPTH_LIMIT
                return None
            if self.expanded + len(level) > lim.max_nodes:
                self.status = SearchStatus.NODE_LIMIT
                return None
            if lim.max_time is not None and time.perf_counter() - self.t0 > lim.max_time:
                self.status = SearchStatus.TIME_LIMIT
                return None
            self.expanded += len(level)
            new = self._level(level, depth + 1, stop_at_goal)
            if isinstance(new, int):
                return new
            level = self._undominated(new)
            depth += 1
        return None

    def _level(self, level: list[int], depth: int, stop_at_goal: bool):
        """Expand ``level``; the new states (non-goal ones, in order), or the first goal's id."""
        N, sp = self.N, self.sp
        by_ctx: dict[int, list[int]] = {}
        arc_nodes = []
        for nid in level:
            if N.u[nid] is None:
                arc_nodes.append(nid)
            else:
                by_ctx.setdefault(N.ctx[nid], []).append(nid)
        fresh: list[tuple] = []   # (parent position, action position, child id) of the new states
        pos = {nid: i for i, nid in enumerate(level)}
        edges = not stop_at_goal
        for nid in arc_nodes:
            acts = sp.actions(N.ctx[nid])
            ban = self.banned.get(N.key[nid], set()) | self.arc_bans.get(N.key[nid][0], set())
            for j, a in enumerate(acts.tolist()):
                if a in ban:
                    continue
                got = sp.exact_child(a, N.arcs[nid])
                if got is None:
                    self._fail(a, nid)
                    continue
                key, u, w = got
                cid, new = self._new((key, sp.act_ctx[a]), u, w, sp.act_ctx[a], depth, nid, a)
                if new:
                    fresh.append((pos[nid], j, cid))
                if edges:
                    self.edges.append((np.array([nid]), np.array([cid])))
        for ctx, nodes in by_ctx.items():
            acts = sp.actions(ctx)
            for c0 in range(0, len(nodes), self.CHUNK):
                fresh.extend(self._points(nodes[c0:c0 + self.CHUNK], acts, depth, pos, edges))
        fresh.sort(key=lambda r: (r[0], r[1]))
        out = []
        for _, _, cid in fresh:
            if self.is_goal(cid):
                self.goals.append(cid)
                if stop_at_goal:
                    return cid
                continue
            out.append(cid)
        return out

    def _points(self, nodes: list[int], acts: np.ndarray, depth: int, pos: dict, edges: bool):
        N, sp = self.N, self.sp
        # universe ids of the states, padded with 0 (no orientation: mask 0, flag OK)
        kmax = max(len(N.u[n]) for n in nodes)
        S = np.zeros((len(nodes), kmax), dtype=np.int64)
        for r, n in enumerate(nodes):
            S[r, :len(N.u[n])] = N.u[n]
        mask, flag = sp._tables()
        Ma = mask[acts]          # (A, U)
        Fa = flag[acts]
        M = np.bitwise_or.reduce(Ma[:, S], axis=2).T       # (L, A)
        F = Fa[:, S].max(axis=2).T                          # (L, A)
        sp.images += M.size
        if self.banned or self.sup_bans:
            self._ban(nodes, acts, F)
        out = []
        rb, jb = np.nonzero(F == _UNBOUNDED)
        if len(rb):
            self.n_failed += len(rb)
            _, first = np.unique(jb, return_index=True)
            for q in first.tolist():
                a = int(acts[jb[q]])
                if a not in self.failed:
                    self.failed[a] = nodes[int(rb[q])]
        # exact path for the states with an orientation near a breakpoint of an action's map
        for r, j in zip(*np.nonzero(F == _UNSURE)):
            n, a = nodes[r], int(acts[j])
            if N.arcs[n] is None:
                N.arcs[n] = _points_to_arcs(sp.points_of(N.u[n]))
            got = sp.exact_child(a, N.arcs[n])
            if got is None:
                self._fail(a, n)
                continue
            key, u, w = got
            cid, new = self._new((key, sp.act_ctx[a]), u, w, sp.act_ctx[a], depth, n, a)
            if new:
                out.append((pos[n], int(j), cid))
            if edges:
                self.edges.append((np.array([n]), np.array([cid])))
        # table path: children named by a code of (action's base -- or the action --, mask, context after);
        # codes met before name their node already (one vectorised lookup), only new codes need a key
        rr, jj = np.nonzero(F == _OK)
        if not len(rr):
            return out
        act_arr = acts[jj]
        kb = np.array(sp.act_base, dtype=np.int64)[act_arr] if sp.delta is not None else act_arr
        kc = np.array(sp.act_ctx, dtype=np.int64)[act_arr]
        mm = M[rr, jj]
        um, minv = np.unique(mm, return_inverse=True)
        code = (self._mask_ids(um)[minv.reshape(-1)] << 30) + (kb << 10) + kc
        uc, first, inv = np.unique(code, return_index=True, return_inverse=True)
        ids = self._code_lookup(uc)
        unknown = np.flatnonzero(ids < 0)
        cut = self._goal_cut(mm, ids[inv.reshape(-1)]) if not edges else None
        if len(unknown):
            order = unknown[np.argsort(first[unknown], kind="stable")]
            if cut is not None:   # the entries after the first sure goal are never needed
                order = order[first[order] <= cut]
                unknown = order
            i0s = first[order]
            got = []
            seen = self.seen
            plain = sp.delta is None   # no rotation keys: key and universe ids from one memo entry
            for a, m, c, r0, j0 in zip(act_arr[i0s].tolist(), mm[i0s].tolist(), kc[i0s].tolist(),
                                       rr[i0s].tolist(), jj[i0s].tolist()):
                if plain:
                    k, u = sp._child_am(a, m)
                    key = (k, c)
                else:
                    key, u = (sp.child_key(a, m), c), None
                cid = seen.get(key)
                if cid is None:
                    n = nodes[r0]
                    cid, _ = self._new(key, u if plain else sp.child_u(a, m), None, c, depth, n, a)
                    out.append((pos[n], j0, cid))
                got.append(cid)
            ids[order] = got
            self._code_add(uc[unknown], ids[unknown])
        if edges:
            self.edges.append((np.asarray(nodes, dtype=np.int64)[rr], ids[inv.reshape(-1)]))
        return out

    def _ban(self, nodes: list[int], acts: np.ndarray, F: np.ndarray) -> None:
        """Mark the banned (state, action) entries of the flags ``F`` (in place): edges of failed
        replays, and actions that may not end from a subset of the state."""
        N = self.N
        al = acts.tolist()
        for r, n in enumerate(nodes):
            ban = self.banned.get(N.key[n])
            if ban:
                for j, a in enumerate(al):
                    if a in ban:
                        F[r, j] = _UNBOUNDED + 1
        for j, a in enumerate(al):
            fs = self.sup_bans.get(a)
            if not fs:
                continue
            for r, n in enumerate(nodes):
                b = self._bits(n)
                if b is not None and any(not f & ~b for f in fs):
                    F[r, j] = _UNBOUNDED + 1

    def _undominated(self, level: list[int]) -> list[int]:
        """``level`` without the states that contain a kept state of the same context (subset dominance).

        A kept state ``A`` (expanded at this or an earlier depth) and a state ``B ⊇ A`` of the same
        context: every action available from ``B`` is available from ``A`` (candidates depend on
        the context only), each map is monotone (``f(A) ⊆ f(B)``: images are unions of pointwise
        outcomes, and "may not end" is a union over the points too), the context after an action
        depends on the action only, and the goal is inherited by subsets (the spread of a subset is
        no larger, and a subset of a set within the goal arcs is within them). So a plan of ``k``
        steps from ``B`` is one of ``k`` steps from ``A``, reached at no greater depth: ``B`` is
        never needed for a shortest plan, and is not expanded (it stays ``seen``, so a later path
        to it is dropped too). Sets are compared by their key values (quantised, folded, and with
        rotation keys in their canonical rotation: ``A' ⊆ B'`` of two rotations still proves
        dominance, as rotations by multiples of ``g`` are symmetries of the problem). States with
        arcs of positive length are neither pruned nor used to prune.
        """
        if not self.dominance:
            return level
        N = self.N
        sets = []
        for i, nid in enumerate(level):
            b = self._bits(nid) if N.u[nid] is not None else None
            sets.append((-1 if b is None else b.bit_count(), i, nid, b))
        keep = []
        for _, i, nid, b in sorted(sets):   # smaller sets first: they prune larger ones
            if b is None:
                keep.append((i, nid))
                continue
            c = N.ctx[nid]
            if self._dominated(c, b):
                self.pruned += 1
                continue
            self._dom.setdefault(c, {}).setdefault((b & -b).bit_length() - 1, []).append(b)
            keep.append((i, nid))
        keep.sort()
        return [nid for _, nid in keep]

    def _bits(self, nid: int) -> int | None:
        """The state's set of quantised folded orientations as a bit set (None: it has arcs)."""
        hit = self._nbits.get(nid, self._nbits)
        if hit is self._nbits:
            hit = self._nbits[nid] = self._bits_of(self.N.key[nid][0])
        return hit

    def _bits_of(self, key: tuple) -> int | None:
        if not key or key[0] == "arcs":
            return None
        b = 0
        bit = self._bit
        for v in key:
            i = bit.get(v)
            if i is None:
                i = bit[v] = len(bit)
            b |= 1 << i
        return b

    def _dominated(self, ctx: int, b: int | None) -> bool:
        """Whether a kept state of context ``ctx`` is a subset of the bit set ``b``."""
        if b is None:
            return False
        dom = self._dom.get(ctx)
        if not dom:
            return False
        x = b
        while x:
            low = x & -x
            for a in dom.get(low.bit_length() - 1, ()):
                if not a & ~b:
                    return True
            x ^= low
        return False

    def _goal_cut(self, mm: np.ndarray, ids: np.ndarray) -> int | None:
        """Index of the first entry (in level order) that is surely a new goal state, or None.

        With a "one orientation" goal and no goal arcs, a child of one final edge is one
        orientation, a goal; it is new when its code names no node yet (a node met before is no
        goal: the search would have stopped there). Entries after it cannot hold an earlier goal,
        so their children need not be built (``run(True)`` only)."""
        g = self.sp.goal
        if g.orientations is not None or g.unique_orientation is None:
            return None
        sure = (mm > 0) & ((mm & (mm - 1)) == 0) & (ids < 0)
        if not sure.any():
            return None
        return int(np.argmax(sure))

    def _mask_ids(self, masks: np.ndarray) -> np.ndarray:
        """Small global numbers of final-edge masks (sorted unique ``masks`` in, numbers out)."""
        km, kid = self._masks
        p = np.searchsorted(km, masks)
        pc = np.minimum(p, max(len(km) - 1, 0))
        hit = (p < len(km)) & (km[pc] == masks) if len(km) else np.zeros(len(masks), dtype=bool)
        out = np.where(hit, kid[pc] if len(km) else 0, -1)
        new = np.flatnonzero(~hit)
        if len(new):
            nid = np.arange(self._n_masks, self._n_masks + len(new), dtype=np.int64)
            self._n_masks += len(new)
            out[new] = nid
            allm = np.concatenate([km, masks[new]])
            alli = np.concatenate([kid, nid])
            o = np.argsort(allm, kind="stable")
            self._masks = (allm[o], alli[o])
        return out

    def _code_lookup(self, codes: np.ndarray) -> np.ndarray:
        kc, ki = self._codes
        if not len(kc):
            return np.full(len(codes), -1, dtype=np.int64)
        p = np.searchsorted(kc, codes)
        pc = np.minimum(p, len(kc) - 1)
        hit = (p < len(kc)) & (kc[pc] == codes)
        return np.where(hit, ki[pc], -1)

    def _code_add(self, codes: np.ndarray, ids: np.ndarray) -> None:
        kc, ki = self._codes
        allc = np.concatenate([kc, codes])
        alli = np.concatenate([ki, ids])
        o = np.argsort(allc, kind="stable")
        self._codes = (allc[o], alli[o])

    def _fail(self, a: int, nid: int) -> None:
        self.n_failed += 1
        if a not in self.failed:
            self.failed[a] = nid

    def arcs_of(self, nid: int) -> ArcSet:
        N = self.N
        if N.arcs[nid] is None:
            N.arcs[nid] = _points_to_arcs(self.sp.points_of(N.u[nid]))
        return N.arcs[nid]

    def chain(self, nid: int) -> list[int]:
        out = []
        while nid is not None and self.N.parent[nid] is not None:
            out.append(nid)
            nid = self.N.parent[nid]
        out.reverse()
        return out


def _hashable(x) -> bool:
    try:
        hash(("h", x))
        return True
    except TypeError:
        return False


def orient_search(problem: SearchProblem, banned: set | None = None, space: OrientationSpace | None = None,
                  t0: float | None = None, dominance: bool = True, unbounded: set | None = None) -> OrientingResult:
    """Breadth-first search over orientation sets for the fewest steps into the goal's orientations.

    Parameters
    ----------
    problem : SearchProblem
        With an orientation goal and families that have orientation maps.
    banned : set, optional
        Edges ``(state key, primitive)`` not to take (failed replays).
    unbounded : set, optional
        ``(orientation key, primitive)``: the primitive may not end (``UNBOUNDED``) from that
        orientation set, so from no set that contains it (its guaranteed push distance is a maximum
        over the starts, and "may jam" is a union over them): it is not taken from any state whose
        orientations contain those (in any context).
    space : OrientationSpace, optional
        Reused between runs (its maps, tables and keys are memoised).
    dominance : bool
        Do not expand a state that contains a state of the same context expanded at the same or a
        lower depth (subset dominance, see ``_Explorer._undominated``; the plan length stays the
        breadth-first optimum). Off when edges are banned.

    Returns
    -------
    OrientingResult

    Examples
    --------
    >>> import math, shapely
    >>> from primitives import ArcSet, Belief
    >>> from planner.families import get_family
    >>> from planner.search import ActionFamily, Goal, SearchProblem
    >>> b = Belief.make(shapely.box(-1.5, -0.5, 1.5, 0.5), shapely.Point(0, 0), ArcSet.full(), symmetry=2)
    >>> fam = ActionFamily("fence_push", get_family("fence_push"),
    ...                    (("directions", [i * math.pi / 36 for i in range(72)]), ("exclude_equilibria", 1e-6)))
    >>> r = orient_search(SearchProblem(b, Goal(unique_orientation=1e-8), (fam,)))
    >>> r.success, len(r.actions)
    (True, 2)
    """
    t0 = time.perf_counter() if t0 is None else t0
    try:
        sp = space if space is not None else OrientationSpace(problem)
        return _search(problem, sp, banned or set(), t0, dominance, unbounded)
    except _Restart:   # a later context is not rotation-invariant: no rotation keys
        sp = OrientationSpace(problem, reduce=False)
        return _search(problem, sp, banned or set(), t0, dominance, unbounded)


def _search(problem: SearchProblem, sp: OrientationSpace, banned: set, t0: float,
            dominance: bool = True, unbounded: set | None = None) -> OrientingResult:
    ex = _Explorer(sp, problem.start.orientations, problem.limits, banned, t0, dominance, unbounded)
    goal = ex.run(stop_at_goal=True)
    N = ex.N
    if goal is None:
        lim = problem.limits
        status = ex.status or SearchStatus.NO_PLAN
        msg = {SearchStatus.DEPTH_LIMIT: f"no plan within the depth limit ({lim.max_depth} steps)",
               SearchStatus.NODE_LIMIT: f"node limit reached ({lim.max_nodes} expansions)",
               SearchStatus.TIME_LIMIT: f"time limit reached ({lim.max_time:g} s)"}.get(
            status, "no plan exists with the allowed primitives (every reachable orientation set was explored)")
        failed = [(sp.act_items[a], ex.arcs_of(nid)) for a, nid in list(ex.failed.items())[:64]]
        closest = min((len(k[0]) for k in N.key if k[0] and k[0][0] != "arcs"), default=None)
        return OrientingResult(False, status, msg, [], [], len(N.key), ex.expanded, time.perf_counter() - t0, sp,
                               failed=failed, closest=closest, pruned=ex.pruned)
    chain = ex.chain(goal)
    acts, arcs, keys = [], [], []
    for c in chain:
        acts.append(sp.act_items[N.action[c]])
        keys.append(N.key[N.parent[c]])
        if N.arcs[c] is None:
            N.arcs[c] = _points_to_arcs(sp.points_of(N.u[c]))
        arcs.append(N.arcs[c])
    return OrientingResult(True, SearchStatus.SUCCESS, f"orientation plan: {len(acts)} step(s)", acts, arcs,
                           len(N.key), ex.expanded, time.perf_counter() - t0, sp, keys, pruned=ex.pruned)


def orient_beliefs(problem: SearchProblem, progress: Callable[[dict], None] | None = None,
                   max_replans: int = 8, max_unbounded: int = 64) -> SearchResult:
    """Plan orienting by :func:`orient_search`, then replay the plan with the full guaranteed outcomes.

    Parameters
    ----------
    problem : SearchProblem
        See :func:`orienting_applicable`.
    progress : callable, optional
        Unused (the search reports nothing in between; it takes milliseconds).
    max_replans : int
        How many plans may fail their replay for a reason that may depend on positions (a
        collision, a transit, ...) before giving up (status ``REPLAN_LIMIT``: the planner then
        falls back to the search over full beliefs).
    max_unbounded : int
        How many plans may fail because a push may not end (``UNBOUNDED``: a jam, or a push
        distance that is infinite for some start). That depends on the orientations alone and
        holds for every superset, so it is banned from every state that contains them and the
        search stays exact: when it then finds no plan, none exists (no fallback to the search
        over full beliefs, which would meet the same failures). Beyond this count, or the time
        limit, the status is ``REPLAN_LIMIT`` too.

    Returns
    -------
    SearchResult
        As :func:`~planner.search.astar.astar_beliefs`; on success every step carries its full
        guaranteed outcome (``preview`` False). ``stats.orienting`` gives the search's counters.
    """
    t0 = time.perf_counter()
    stats = SearchStats()
    banned: set = set()
    st = problem.settings
    transit = TransitPlanner(st.workspace, st.pusher_radius, problem.keep_out, problem.seed, st.transit_time_limit)
    apply_cache: dict = {}
    replay_log = FailureLog()
    space = _LAST_SPACE[1] if _LAST_SPACE and _LAST_SPACE[0] is problem else None
    _LAST_SPACE.clear()
    G = GraphLog()
    orienting = {"expanded": 0, "nodes": 0, "images": 0, "time": 0.0, "runs": 0, "unbounded": 0}
    unbounded: set = set()
    n_positional = 0
    lim = problem.limits
    while True:
        r = orient_search(problem, banned, space, time.perf_counter(), unbounded=unbounded)
        space = r.space
        orienting["runs"] += 1
        orienting["expanded"] += r.expanded
        orienting["nodes"] += r.nodes
        orienting["time"] += r.time
        orienting["images"] = space.images
        stats.expanded += r.expanded
        stats.generated += max(r.nodes - 1, 0)
        stats.previews = space.images
        if not r.success:
            res = _failure(problem, r.status, r.message + _explain(problem, r, replay_log), stats, G)
            break
        if not problem.replay:
            steps = [Step(fam, prim, _preview_outcome(problem.start, arcs), None, 0.0, 1.0, True)
                     for (fam, prim), arcs in zip(r.actions, r.beliefs)]
            res = _success(problem, steps, r.message + " (NOT replayed: the steps carry no guaranteed outcomes)",
                           stats, G)
            break
        ok, steps, failed, why = replay_plan(problem, r.actions, stats, transit, apply_cache, replay_log)
        if ok:
            res = _success(problem, steps, r.message + " (replayed with the full guaranteed outcomes)", stats, G)
            break
        parent = problem.start.orientations if failed == 0 else r.beliefs[failed - 1]
        prims = [r.actions[failed][1]]
        stats.replans += 1
        if why == "replay_unbounded":
            # a push that may not end: its failure depends on the orientations alone (not on where the part
            # is), so every action of the same base map that sees the same orientations in its own frame fails
            # alike, and so does each of them from every orientation set that contains these
            for prim in space.same_input(r.actions[failed][1], parent):
                unbounded.add((r.keys[failed][0], prim))
            orienting["unbounded"] += 1
            over = orienting["unbounded"] > max_unbounded
        else:
            if why == "replay_infeasible" and all(m > 0 for _, m in parent.arcs):
                # likewise for an infeasible push from arcs (the full circle, for every direction)
                prims = space.same_input(r.actions[failed][1], parent)
            for prim in prims:
                banned.add((r.keys[failed], prim))
            n_positional += 1
            over = n_positional > max_replans
        timed_out = lim.max_time is not None and time.perf_counter() - t0 > lim.max_time
        if over or timed_out:
            # the search over full beliefs meets the same pushes that may not end (it applies every candidate):
            # it can help only where a failure may depend on positions
            orienting["fallback"] = n_positional > 0
            status = SearchStatus.TIME_LIMIT if timed_out and not n_positional else SearchStatus.REPLAN_LIMIT
            res = _failure(problem, status, f"every plan found on orientation sets failed its replay "
                           f"({stats.replans} re-plans: {orienting['unbounded']} pushes that may not end, "
                           f"{n_positional} other failures" + (f"; time limit {lim.max_time:g} s" if timed_out else "")
                           + ")" + _explain(problem, r, replay_log), stats, G)
            break
    stats.time = time.perf_counter() - t0
    stats.orienting = orienting
    res.stats = stats
    return res


def _explain(problem: SearchProblem, r: OrientingResult, log: FailureLog | None = None) -> str:
    """The reasons for no plan: the families' explanations of the actions that may not end (each
    applied to the first orientation set it failed from) and of the steps that failed their replay,
    and how close the search came."""
    fams = {f.name: f for f in problem.families}
    log = log if log is not None else FailureLog()
    for (fam, prim), arcs in r.failed or []:
        out = prim.apply(problem.start.with_(orientations=arcs))
        if out.status is not Status.OK:
            log.add(fams[fam], prim, out)
    lines = log.explain()
    if r.closest is not None and r.status is SearchStatus.NO_PLAN:
        lines.append(f"{r.nodes} orientation sets are reachable and the closest to the goal still has {r.closest} "
                     "orientation classes the allowed primitives cannot tell apart; more fence directions or "
                     "angles would help.")
    return ("; why: " + " ".join(lines)) if lines else ""


def _preview_outcome(start: Belief, arcs: ArcSet) -> Outcome:
    return Outcome(Status.OK, "orientation map only (not replayed)", start.with_(orientations=arcs),
                   detail={"preview": True, "positions": "input"})


def _success(problem: SearchProblem, steps: list[Step], message: str, stats: SearchStats, G: GraphLog):
    b = problem.start
    G.add_node(0, b, g=0.0, depth=0, goal=False, state="expanded", plan=True)
    for i, s in enumerate(steps, start=1):
        G.add_node(i, s.outcome.belief, g=float(i), depth=i, goal=i == len(steps), state="expanded", plan=True)
        G.add_edge(i - 1, i, s)
    final = steps[-1].outcome.belief if steps else b
    return SearchResult(True, SearchStatus.SUCCESS, f"plan found: {len(steps)} step(s), steps cost {len(steps):g}; "
                        + message, steps, float(len(steps)), final, (0.0, 0.0, 0.0), stats, G, list(range(len(steps) + 1)))


def _failure(problem: SearchProblem, status: SearchStatus, message: str, stats: SearchStats, G: GraphLog):
    b = problem.start
    G.add_node(0, b, g=0.0, depth=0, goal=False, state="expanded")
    return SearchResult(False, status, message, [], math.inf, b,
                        belief_measure(b, problem.goal.positions, problem.goal.orientations), stats, G, [])


class OrientationHeuristic:
    """Exact remaining steps of the orientation problem, as an admissible A* heuristic.

    The reachable graph of orientation states is explored once (breadth-first, every state up
    to ``max_nodes``) and the distance of every state to the goal computed by a backward
    breadth-first search over the recorded edges. :meth:`__call__` returns that distance for a
    belief's orientations and context, or None when the state was not reached or has no plan.

    Parameters
    ----------
    problem : SearchProblem
    max_nodes : int
        States explored at most; beyond, the heuristic is off (``ok`` False).
    max_time : float
        Seconds, likewise.
    """

    def __init__(self, problem: SearchProblem, max_nodes: int = 20000, max_time: float = 2.0):
        self.ok = False
        self.dist: dict[tuple, int] = {}
        self.acts: set = set()
        self.explored = 0
        t0 = time.perf_counter()
        lim = SearchLimits(max_nodes=max_nodes, max_time=max_time, max_depth=10 ** 6)
        try:
            try:
                self._build(problem, OrientationSpace(problem), lim, t0)
            except _Restart:
                self._build(problem, OrientationSpace(problem, reduce=False), lim, t0)
        except _NoMap:
            self.ok = False

    def _build(self, problem, sp, lim, t0):
        self.space = sp
        ex = _Explorer(sp, problem.start.orientations, lim, set(), t0)
        ex.run(stop_at_goal=False)
        self.explored = ex.expanded
        if ex.status is not None:       # a limit: no complete graph, no heuristic
            return
        n = len(ex.N.key)
        dist = np.full(n, -1, dtype=np.int64)
        dist[ex.goals] = 0
        if ex.edges:
            par = np.concatenate([e[0] for e in ex.edges])
            chi = np.concatenate([e[1] for e in ex.edges])
            d = 0
            while True:
                front = dist[chi] == d
                cand = par[front]
                cand = cand[dist[cand] < 0]
                if not len(cand):
                    break
                dist[np.unique(cand)] = d + 1
                d += 1
        self.dist = {ex.N.key[i]: int(dist[i]) for i in range(n) if dist[i] >= 0}
        for a in range(len(sp.act_items)):
            self.acts.add((id(sp.bases[sp.act_base[a]]), round(sp.act_shift[a], 12), sp.act_ctx[a]))
        self.ok = True

    def covers(self, prim, belief: Belief) -> bool:
        """Whether ``prim`` acts on orientations as one of the actions the heuristic accounts for (the
        same base map and shift, and the same context after it): then it adds no edge to the
        orientation problem."""
        om = orientation_map_of(prim, belief)
        if om is None:
            return False
        sp = self.space
        ctx = tuple((f.name, tuple(sorted(context_of(f.cls, prim).items()))) for f in sp.with_context)
        cid = sp.ctx_ids.get(ctx)
        return cid is not None and (id(om.base), round(float(om.shift), 12), cid) in self.acts

    def __call__(self, belief: Belief, ctx: tuple) -> float | None:
        """Remaining steps of the orientation problem from ``belief``'s orientations in the family
        context ``ctx`` (the tuple the A* search keys contexts by), or None when unknown."""
        if not self.ok or belief.is_disk:
            return None
        sp = self.space
        cid = sp.ctx_ids.get(ctx)
        if cid is None:
            return None
        arcs = belief.orientations
        if arcs.arcs and all(m == 0.0 for _, m in arcs.arcs):
            k = sp.key_points(np.array([s for s, _ in arcs.arcs], dtype=float))
        else:
            k = sp.key_arcs(arcs)
        d = self.dist.get((k, cid))
        return None if d is None else float(d)
