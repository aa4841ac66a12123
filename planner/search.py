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
(:meth:`_Transit._with_bodies`).

Objective
---------
``"steps"``
    The number of primitives. The heuristic is ``h = 0`` on goal beliefs and
    ``h = 1`` elsewhere: at least one more primitive is needed, so it is
    admissible and consistent, and A* returns a plan with the fewest steps.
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
beliefs it can contain (``_Reached``; the same answer as a full scan).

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
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import shapely
import shapely.ops
from shapely import affinity
from shapely.geometry import LineString, Point, box
from shapely.geometry.base import BaseGeometry

from primitives.arcs import TWO_PI, ArcSet
from primitives.contract import Belief, Outcome, Status
from primitives.errors import InputError

from .families import needs_transit

__all__ = [
    "Workspace",
    "SearchLimits",
    "ActionFamily",
    "SearchProblem",
    "Step",
    "SearchStats",
    "SearchResult",
    "GraphLog",
    "as_networkx",
    "astar_beliefs",
    "belief_key",
    "belief_measure",
    "orientation_spread",
]


# --------------------------------------------------------------------------- problem
@dataclass(frozen=True)
class Workspace:
    """Where the part and the pusher may be.

    Attributes
    ----------
    bounds : (xmin, ymin, xmax, ymax) or None
        The table (or belt) rectangle; ``None`` means unbounded.
    obstacles : tuple of Polygon
        Fixed obstacles the part and the pusher must not touch.
    belt : Polygon or None
        The conveyor belt region (drawn; conveyor fences use it).
    """

    bounds: tuple[float, float, float, float] | None = None
    obstacles: tuple[BaseGeometry, ...] = ()
    belt: BaseGeometry | None = None

    @property
    def region(self) -> BaseGeometry | None:
        return None if self.bounds is None else box(*self.bounds)

    @property
    def obstacle_union(self) -> BaseGeometry | None:
        return shapely.union_all(list(self.obstacles)) if self.obstacles else None

    def admits(self, geom: BaseGeometry | None, extra: BaseGeometry | None = None) -> str | None:
        """``None`` if ``geom`` lies in the workspace and misses every obstacle, else the reason."""
        if geom is None or geom.is_empty:
            return None
        reg = self.region
        if reg is not None and not reg.buffer(1e-9).covers(geom):
            return "leaves the workspace bounds"
        obs = self.obstacle_union
        if obs is not None and _overlaps(geom, obs):
            return "hits an obstacle"
        if extra is not None and not extra.is_empty and _overlaps(geom, extra):
            return "hits another object's region"
        return None


def _overlaps(a: BaseGeometry, b: BaseGeometry, tol: float = 1e-9) -> bool:
    """True if ``a`` and ``b`` share more than boundary contact."""
    if not a.intersects(b):
        return False
    inter = a.intersection(b)
    if inter.is_empty:
        return False
    if inter.area > tol * max(1.0, a.area, b.area) * 1e-3:
        return True
    # lower-dimensional contact: a line/point pusher path crossing a region's interior
    if a.area == 0.0 or b.area == 0.0:
        return inter.length > tol or (a.area == 0 and b.area > 0 and b.buffer(-tol).intersects(a))
    return False


@dataclass(frozen=True)
class SearchLimits:
    """Node, time and depth limits (``None`` = no limit for time)."""

    max_nodes: int = 20000       # expansions
    max_time: float | None = 30.0
    max_depth: int = 12


@dataclass(frozen=True)
class ActionFamily:
    """A primitive family and the keyword arguments for its ``candidates``."""

    name: str
    cls: Any
    params: tuple[tuple[str, Any], ...] = ()
    context: Callable[[Any], dict[str, Any]] | None = None  # previous primitive -> extra candidates kwargs
    transit: Callable[[Any], bool] | None = None            # primitive -> needs a pusher transit?
    preview: Callable[[Any, Belief], Outcome | None] | None = None  # cheap outcome for lazy search
    retreat: Callable[[Any, Belief], tuple[tuple[float, float], float] | None] | None = None
    # (primitive, belief after it) -> (unit direction, length) of a safe straight back-out of the pusher

    @property
    def kwargs(self) -> dict[str, Any]:
        return dict(self.params)


@dataclass(frozen=True)
class SearchProblem:
    """Everything the search needs for one object.

    Attributes
    ----------
    start : Belief
    goal_positions : geometry or None
    goal_orientations : ArcSet or None
    goal_unique_orientation : float or None
        If set, the goal also requires the orientations to fit in one arc of
        this width (radians) modulo the symmetry: "one known orientation",
        whichever it is.
    families : sequence of ActionFamily
    objective : "steps" or "travel"
    workspace : Workspace
    pusher_radius : float
    pusher_start : (x, y) or None
    limits : SearchLimits
    seed : int
    keep_out : geometry or None
        Regions of other objects (their occupancies) that neither this part's
        swept region nor the pusher may enter.
    transit_time_limit : float
        Seconds per OMPL transit query, when a straight transit is blocked.
    lazy : bool
        With the ``"steps"`` objective, use the families' cheap previews
        (``ActionFamily.preview``) during the search and replay the plan with
        the full ``apply`` afterwards (see :func:`astar_beliefs`).
    replay : bool
        Replay a plan found on previews (default). ``False`` returns the
        preview plan as is — for testing the search alone; such steps are
        marked ``preview=True`` and are not guarantees.
    """

    start: Belief
    goal_positions: BaseGeometry | None = None
    goal_orientations: ArcSet | None = None
    families: tuple[ActionFamily, ...] = ()
    objective: str = "steps"
    workspace: Workspace = Workspace()
    pusher_radius: float = 0.0
    pusher_start: tuple[float, float] | None = None
    limits: SearchLimits = SearchLimits()
    seed: int = 0
    keep_out: BaseGeometry | None = None
    transit_time_limit: float = 0.5
    goal_unique_orientation: float | None = None
    lazy: bool = True
    replay: bool = True

    def is_goal(self, b: Belief) -> bool:
        if not b.contained_in(self.goal_positions, self.goal_orientations):
            return False
        if self.goal_unique_orientation is not None and not b.is_disk:
            return orientation_spread(b.orientations, b.symmetry) <= self.goal_unique_orientation + 1e-9
        return True


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class Step:
    """One primitive of a plan with its guaranteed outcome and the transit before it."""

    family: str
    primitive: Any
    outcome: Outcome
    transit: LineString | None
    transit_length: float
    cost: float  # edge cost under the query's objective
    preview: bool = False  # the outcome is a family preview, not yet the guaranteed outcome

    @property
    def params(self) -> dict:
        return self.primitive.params()

    @property
    def belief(self) -> Belief:
        return self.outcome.belief


@dataclass
class SearchStats:
    """Counters of one search (in the spirit of scipy's ``nit``/``nfev``)."""

    expanded: int = 0
    generated: int = 0
    pruned: int = 0
    duplicates: int = 0
    applied: int = 0
    discarded: Counter = field(default_factory=Counter)
    time: float = 0.0
    max_depth_reached: int = 0
    previews: int = 0
    replans: int = 0
    verified_steps: int = 0

    def to_dict(self) -> dict:
        return {
            "expanded": self.expanded,
            "generated": self.generated,
            "pruned": self.pruned,
            "duplicates": self.duplicates,
            "applied": self.applied,
            "discarded": dict(sorted(self.discarded.items())),
            "time": self.time,
            "max_depth_reached": self.max_depth_reached,
            "previews": self.previews,
            "replans": self.replans,
            "verified_steps": self.verified_steps,
        }


class GraphLog:
    """The explored belief graph as plain data, turned into a ``networkx.DiGraph`` on demand
    (so that planning does not import networkx).

    ``nodes`` maps node id to its attribute dict, ``edges`` lists ``(u, v, attrs)``. A node
    added with ``belief=`` gets the belief's ``positions`` / ``orientations`` text, an edge
    added with ``step=`` the step's ``family``, ``params``, ``cost`` and ``transit_length``,
    both computed only when the graph is built.
    """

    __slots__ = ("nodes", "edges", "_beliefs")

    def __init__(self):
        self.nodes: dict[int, dict] = {}
        self.edges: list[tuple] = []
        self._beliefs: dict[int, Belief] = {}

    def add_node(self, nid, belief: Belief | None = None, **attrs) -> None:
        if belief is not None:
            attrs["positions"] = attrs["orientations"] = None  # placeholders keep the attribute order
            self._beliefs[nid] = belief
        self.nodes[nid] = attrs

    def add_edge(self, u, v, step: Step | None = None, **attrs) -> None:
        self.edges.append((u, v, step, attrs))

    def to_networkx(self):
        import networkx as nx

        G = nx.DiGraph()
        for n, a in self.nodes.items():
            a = dict(a)
            b = self._beliefs.get(n)
            if b is not None:
                a.update(_summary(b))
            G.add_node(n, **a)
        for u, v, st, a in self.edges:
            if st is not None:
                a = dict(family=st.family, params=str(st.params), cost=float(st.cost),
                         transit_length=float(st.transit_length), **a)
            G.add_edge(u, v, **a)
        return G


def as_networkx(graph):
    """``graph`` as a ``networkx.DiGraph`` (a :class:`GraphLog` is converted)."""
    return graph.to_networkx() if isinstance(graph, GraphLog) else graph


@dataclass
class SearchResult:
    """Result of :func:`astar_beliefs` (scipy-style: value, status, message).

    ``graph`` is the ``networkx.DiGraph`` of the explored beliefs, built on
    first access from ``graph_log``.
    """

    success: bool
    status: str          # "success" | "no_plan" | "node_limit" | "time_limit" | "depth_limit"
    message: str
    steps: list[Step]
    cost: float
    best_belief: Belief
    best_measure: tuple[float, ...]
    stats: SearchStats
    graph_log: Any = field(repr=False)  # GraphLog (or networkx.DiGraph) of the explored beliefs
    plan_nodes: list[int] = field(default_factory=list)

    @property
    def graph(self):
        """The explored beliefs as a ``networkx.DiGraph`` (built once, on first access)."""
        if isinstance(self.graph_log, GraphLog):
            self.graph_log = self.graph_log.to_networkx()
        return self.graph_log

    @graph.setter
    def graph(self, value) -> None:
        self.graph_log = value


# --------------------------------------------------------------------------- helpers
def _round(x: float, nd: int = 9) -> float:
    v = round(float(x), nd)
    return 0.0 if v == 0 else v


def belief_key(b: Belief) -> tuple:
    """A hashable canonical key: equal keys mean equal beliefs (up to 1e-9 rounding)."""
    pos = shapely.normalize(shapely.set_precision(b.positions, 1e-9))
    arcs = () if b.is_disk else tuple((_round(s), _round(m)) for s, m in b.orientations.arcs)
    return (shapely.to_wkb(pos), arcs, b.mu_c, b.symmetry)


def orientation_spread(arcs: ArcSet, symmetry: int = 1) -> float:
    """Width of the smallest arc containing ``arcs`` modulo ``2π/symmetry`` (radians).

    Scaling angles by ``symmetry`` maps one period onto the full circle; the
    smallest covering arc is the circle minus the largest gap between arcs.

    Examples
    --------
    >>> import math
    >>> round(orientation_spread(ArcSet.from_arcs([(0.1, 0.1), (0.1 + math.pi, 0.1 + math.pi)]), 2), 12)
    0.0
    >>> round(orientation_spread(ArcSet.from_arcs([(0.0, 0.2), (6.2, 6.2)]), 1), 6)
    0.283185
    """
    if arcs.is_empty:
        return 0.0
    k = max(int(symmetry), 1)
    scaled = ArcSet.from_arcs([(k * s, k * (s + m)) for s, m in arcs.arcs])
    if scaled.is_full:
        return TWO_PI / k
    iv = scaled.intervals()
    gaps = [((iv[(i + 1) % len(iv)][0] - iv[i][1]) % TWO_PI) for i in range(len(iv))]
    if len(iv) == 1:
        gaps = [TWO_PI - iv[0][1] + iv[0][0]]
    return max(TWO_PI - max(gaps), 0.0) / k


def _fold(b: Belief) -> ArcSet:
    """Orientations folded onto one symmetry period (for measures)."""
    if b.symmetry > 1:
        return b.orientations.modulo(TWO_PI / b.symmetry)
    return b.orientations


def belief_measure(b: Belief, goal_positions=None, goal_orientations=None) -> tuple[float, float, float]:
    """Remaining uncertainty of a belief, smaller is better (used for the best belief reached).

    The tuple, compared lexicographically, is

    1. the orientation measure (radians, modulo symmetry) outside the goal
       arcs — or, when the belief's orientations are a finite set of points,
       the number of them outside the goal, as a small fraction (1e-3 per
       orientation) so that fewer orientations rank better;
    2. the area of the position region outside the goal region;
    3. the largest distance from a vertex of the (densified) position region
       to the goal region (0 when no position goal is set).
    """
    if b.is_disk:
        om = 0.0
    else:
        orient = _fold(b)
        goal = None
        if goal_orientations is not None:
            goal = goal_orientations.modulo(TWO_PI / b.symmetry) if b.symmetry > 1 else goal_orientations
        om = 0.0
        for s, m in orient.arcs:
            sub = ArcSet(((s, m),))
            if goal is not None and goal.covers(sub):
                continue
            om += m if m > 1e-9 else 1e-3
        if goal is None:
            om = orient.measure + 1e-3 * len(orient.arcs) if len(orient.arcs) > 1 or orient.measure > 1e-9 else 0.0
    if goal_positions is None:
        return (om, 0.0, 0.0)
    out = b.positions.difference(goal_positions.buffer(1e-9))
    area = float(out.area)
    geom = shapely.segmentize(b.positions, max(b.positions.length / 64.0, 1e-6)) if b.positions.length > 0 else b.positions
    coords = shapely.get_coordinates(geom)
    dist = float(max(goal_positions.distance(Point(x, y)) for x, y in coords)) if len(coords) else 0.0
    return (_round(om, 12), _round(area, 12), _round(dist, 12))


def _summary(b: Belief) -> dict:
    return {
        "positions": b.positions.wkt,
        "orientations": str(b.orientations.to_list()) if not b.is_disk else "any",
    }


def tight_occupancy(b: Belief) -> BaseGeometry:
    """A region guaranteed to contain the whole part, tighter than ``Belief.occupancy`` when possible.

    With finitely many orientations (at most 64) and a position set made of
    points and segments, the part's possible region is the union, over the
    orientations and the segments, of the convex hull of the (convex hull of
    the) rotated part placed at both ends of the segment — the exact
    Minkowski sum for a convex part, a superset otherwise. Else
    ``Belief.occupancy()`` (the circumscribed disk swept over the positions).
    """
    if b.is_disk or any(m > 0 for _, m in b.orientations.arcs) or len(b.orientations.arcs) > 64:
        return b.occupancy()
    parts = []
    for g in getattr(b.positions, "geoms", [b.positions]):
        if g.geom_type not in ("Point", "LineString"):
            return b.occupancy()
        parts.append(np_coords(g))

    hull = b.shape.convex_hull
    out = []
    for th, _ in b.orientations.arcs:
        rot = affinity.rotate(hull, th, origin=(0.0, 0.0), use_radians=True)
        for pts in parts:
            out.append(shapely.union_all([affinity.translate(rot, x, y) for x, y in pts]).convex_hull
                       if len(pts) == 2 else shapely.union_all([affinity.translate(rot, x, y) for x, y in pts]))
    return shapely.union_all(out)


def np_coords(g):
    return [tuple(c[:2]) for c in g.coords]


class _Transit:
    """Collision-free pusher transits between primitives (straight line first, then OMPL)."""

    def __init__(self, problem: SearchProblem, stats: SearchStats):
        self.problem = problem
        self.stats = stats
        self.cache: dict[tuple, tuple[LineString | None, float, str]] = {}
        self.calls = 0

    def __call__(self, start, goal, belief: Belief, retreat=None, prev: Outcome | None = None,
                 nxt: Outcome | None = None) -> tuple[LineString | None, float, str]:
        """Transit from ``start`` to ``goal``; ``retreat = (u, L)`` first backs out straight along ``u``
        by ``L`` (declared safe by the previous primitive's family; still checked against the
        workspace, the obstacles and the other objects). ``prev`` and ``nxt``: the outcomes of the
        primitives before and after; when either has a ``pusher_body`` (a fence) the transit
        carries the bodies (:meth:`_with_bodies`)."""
        if start is None:
            return None, 0.0, ""
        body_s = prev.pusher_body[1] if prev is not None and prev.pusher_body is not None else None
        body_g = nxt.pusher_body[0] if nxt is not None and nxt.pusher_body is not None else None
        if body_s is not None or body_g is not None:
            return self._with_bodies(start, goal, belief, retreat, prev, nxt, body_s, body_g)
        if retreat is not None:
            (ux, uy), L = retreat
            p0 = (float(start[0]), float(start[1]))
            p1 = (p0[0] + L * ux, p0[1] + L * uy)
            back = LineString([p0, p1])
            why = self._clearance_why(back, max(self.problem.pusher_radius, 0.0))
            if why:
                return None, math.inf, f"back-out {why}"
            path, length, msg = self(p1, goal, belief)
            if path is None:
                return None, math.inf, msg
            return LineString([p0] + list(path.coords)), back.length + length, msg
        p = (float(start[0]), float(start[1]))
        q = (float(goal[0]), float(goal[1]))
        if math.hypot(p[0] - q[0], p[1] - q[1]) <= 1e-12:
            return LineString([p, q]), 0.0, ""
        key = (p, q, belief_key(belief))
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        res = self._plan(p, q, belief)
        self.cache[key] = res
        return res

    def _with_bodies(self, start, goal, belief: Belief, retreat, prev, nxt, body_s, body_g):
        """A transit carrying pusher bodies (fences), in three motions, each checked exactly:

        1. *leave*: the previous body backs out straight (along the family's ``retreat``, else
           against the last direction of the previous pusher path), at its orientation, until the
           disk of radius ``rho`` about the reference point is clear of the part's possible region,
           the obstacles, the other objects and the bounds; ``rho`` is the largest distance from the
           reference point to either body, plus the pusher radius, so that the disk covers the
           body at every orientation;
        2. *free*: that disk moves to the start of the approach (a straight line, else OMPL with
           radius ``rho``; the body may turn anywhere inside the disk);
        3. *arrive*: the next body comes in straight along the next pusher path's first direction,
           at its orientation, from the first point on that line behind the start where the disk
           is clear.

        The swept regions of 1 and 3 are the convex hulls of the body at both ends (exact for a
        translation of a convex body), buffered by the pusher radius; the region of the body
        where it starts (1) or ends (3) is allowed to touch the part, nothing more. A body-less
        side is the pusher disk. Returns the reference point's path and its length.
        """
        r = max(self.problem.pusher_radius, 0.0)
        p, q = (float(start[0]), float(start[1])), (float(goal[0]), float(goal[1]))
        rho = r
        for b, c in ((body_s, p), (body_g, q)):
            if b is not None:
                rho = max(rho, float(shapely.hausdorff_distance(Point(c), b)) + r)
        key = (p, q, belief_key(belief), "bodies", None if body_s is None else body_s.wkb,
               None if body_g is None else body_g.wkb, None if retreat is None else retreat)
        hit = self.cache.get(key)
        if hit is not None:
            return hit
        occ = tight_occupancy(belief)
        u, d0 = None, 0.0
        if retreat is not None:
            u, d0 = (float(retreat[0][0]), float(retreat[0][1])), float(retreat[1])
        else:
            # straight away from the convex hull of the part's possible region (the distance to a
            # convex set grows along the outward normal), else back along the previous path
            hull = occ.convex_hull
            if not hull.is_empty and hull.distance(Point(p)) > 1e-12:
                n0 = shapely.ops.nearest_points(hull, Point(p))[0]
                dx, dy = p[0] - n0.x, p[1] - n0.y
                nn = math.hypot(dx, dy)
                u = (dx / nn, dy / nn)
            elif prev is not None and prev.pusher_path is not None:
                u = _unit_from(prev.pusher_path, last=True, reverse=True)
        v = _unit_from(nxt.pusher_path, last=False, reverse=False) if nxt is not None and nxt.pusher_path is not None \
            else None
        res = None, math.inf, ""
        # a family's retreat is its guarantee that backing out along it moves away from every part
        # (a fence: every part lies ahead of its front line, which the belief's unpaired occupancy
        # may straddle): the leave motion is then checked against everything but the part
        a, why = self._clear_on_ray(p, u, d0, rho, occ, belief, body_s, check_part=retreat is None)
        if a is None:
            res = None, math.inf, f"leaving: {why}"
        else:
            c, why = self._clear_on_ray(q, None if v is None else (-v[0], -v[1]), 0.0, rho, occ, belief, body_g)
            if c is None:
                res = None, math.inf, f"arriving: {why}"
            else:
                mid, mlen, why = self._plan_cached((float(a[0]), float(a[1])), (float(c[0]), float(c[1])), belief,
                                                   rho, exempt_ends=False)
                if mid is None:
                    res = None, math.inf, why
                else:
                    pts = [p] + list(mid.coords) + [q]
                    pts = [pt for i, pt in enumerate(pts) if i == 0 or pt != pts[i - 1]]
                    path = LineString(pts) if len(pts) > 1 else LineString([p, q])
                    res = path, float(path.length), ""
        self.cache[key] = res
        return res

    def _clear_on_ray(self, p, u, d0: float, rho: float, occ, belief: Belief, body, check_part: bool = True):
        """``(x, "")``: the first point ``x = p + D u``, ``D >= d0``, where the disk of radius ``rho``
        is clear, the straight motion of ``body`` (the pusher disk if None) from ``p`` to ``x`` being
        admissible (against the part's possible region too unless ``check_part`` is False);
        ``(None, reason)`` when there is none (``u`` None: only ``D = 0``)."""
        r = max(self.problem.pusher_radius, 0.0)
        ws = self.problem.workspace
        extra = self.problem.keep_out
        bad = [occ] + list(ws.obstacles) + ([extra] if extra is not None and not extra.is_empty else [])

        def clear(x):
            pt = Point(x)
            if ws.bounds is not None:
                x0, y0, x1, y1 = ws.bounds
                if not (x0 + rho <= x[0] <= x1 - rho and y0 + rho <= x[1] <= y1 - rho):
                    return False
            return all(float(pt.distance(g)) >= rho * (1 + 1e-12) for g in bad)

        if u is None:
            D = 0.0
            if not clear(p):
                return None, "no clear disk at the pusher's position (no direction to back out along)"
        else:
            # bad region for the disk centre: the obstacles inflated by a polygon containing the disk
            # (chords outside the circle), then the exact distance test decides
            k = 16
            grow = rho / math.cos(math.pi / (4 * k))
            blocked = shapely.union_all([g.buffer(grow, quad_segs=k) for g in bad])
            span = 4.0 * (rho + d0 + float(belief.radius) + abs(p[0]) + abs(p[1]) + 1.0)
            if ws.bounds is not None:
                x0, y0, x1, y1 = ws.bounds
                span = max(span, 2.0 * math.hypot(x1 - x0, y1 - y0))
            s0 = (p[0] + d0 * u[0], p[1] + d0 * u[1])
            ray = LineString([s0, (p[0] + (d0 + span) * u[0], p[1] + (d0 + span) * u[1])])
            free = ray.difference(blocked)
            if ws.bounds is not None:
                x0, y0, x1, y1 = ws.bounds
                inner = box(x0 + rho, y0 + rho, x1 - rho, y1 - rho) if x1 - x0 > 2 * rho and y1 - y0 > 2 * rho \
                    else None
                free = free.intersection(inner) if inner is not None else LineString()
            D = None
            for g in getattr(free, "geoms", [free]):
                if g.is_empty or g.geom_type != "LineString":
                    continue
                t = min(ray.project(Point(xy)) for xy in g.coords)
                D = t if D is None else min(D, t)
            if D is None:
                return None, "no clear disk along the back-out line"
            D += d0
            for _ in range(8):   # the polygon inflation is a superset: the exact test passes at once
                if clear((p[0] + D * u[0], p[1] + D * u[1])):
                    break
                D += 1e-9 * max(1.0, rho) + 1e-3 * rho
            else:
                return None, "no clear disk along the back-out line"
        x = (p[0] + D * u[0], p[1] + D * u[1]) if u is not None else p
        b0 = body if body is not None else Point(p)
        moved = affinity.translate(b0, x[0] - p[0], x[1] - p[1])
        hull = shapely.union_all([b0, moved]).convex_hull
        why = self._clearance_why(hull, r)
        if why:
            return None, f"the straight motion {why}"
        if check_part:
            rest = _inflate(hull, r, outward=True).difference(_inflate(b0, r, outward=False))
            if rest.intersection(occ).area > 1e-9 * max(rho * rho, 1e-12) or \
                    (rest.area == 0.0 and rest.intersects(occ.buffer(-1e-9))):
                return None, "the straight motion crosses the part's possible region"
        return x, ""

    def _clearance_why(self, geom: BaseGeometry, r: float) -> str | None:
        """Exactly: does ``geom`` inflated by ``r`` stay in the bounds and off the obstacles and the other
        objects? ``None`` if so, else the reason. The bounds are a convex box, so the vertices decide;
        the rest are GEOS distances (no buffer's polygonal error); touching at distance ``r`` is a hit."""
        ws = self.problem.workspace
        if ws.bounds is not None:
            x0, y0, x1, y1 = ws.bounds
            c = shapely.get_coordinates(geom)
            if len(c) and not (float(c[:, 0].min()) >= x0 + r and float(c[:, 0].max()) <= x1 - r
                               and float(c[:, 1].min()) >= y0 + r and float(c[:, 1].max()) <= y1 - r):
                return "leaves the workspace bounds"
        for g, why in [(o, "hits an obstacle") for o in ws.obstacles] + \
                ([(self.problem.keep_out, "hits another object's region")]
                 if self.problem.keep_out is not None and not self.problem.keep_out.is_empty else []):
            if (float(shapely.distance(g, geom)) <= r) if r > 0 else _overlaps(geom, g):
                return why
        return None

    def _plan_cached(self, p, q, belief: Belief, radius: float, exempt_ends: bool = True):
        if math.hypot(p[0] - q[0], p[1] - q[1]) <= 1e-12:
            return LineString([p, q]), 0.0, ""
        key = (p, q, belief_key(belief), radius, exempt_ends)
        hit = self.cache.get(key)
        if hit is None:
            hit = self.cache[key] = self._plan(p, q, belief, radius, exempt_ends)
        return hit

    def _blocked(self, path: LineString, p, belief: Belief, radius: float | None = None,
                 exempt: bool = True) -> str | None:
        """Why ``path`` is not a safe pusher transit (``None`` if it is); ``exempt=False``: the disk at ``p``
        may not touch the part either.

        The part lies inside ``belief.occupancy()`` and (physically) does not
        overlap the pusher disk at ``p``, where the previous primitive left
        it; so the transit is safe when the region swept by the pusher,
        minus that disk, misses the occupancy, the obstacles and the other
        objects, and stays inside the bounds.
        """
        r = max(self.problem.pusher_radius if radius is None else radius, 0.0)
        why = self._clearance_why(path, r)
        if why:
            return why
        occ = tight_occupancy(belief)
        if not exempt and r > 0:
            return "crosses the part's possible region" if float(shapely.distance(occ, path)) <= r else None
        # the disk at p may touch the part: the swept region (inflated outward) minus that disk (inflated
        # inward) must miss it
        rest = _inflate(path, r, outward=True).difference(_inflate(Point(p), r, outward=False)) if r > 0 \
            else LineString(path.coords)
        if r > 0:
            if rest.intersection(occ).area > 1e-9 * max(r * r, 1e-12):
                return "crosses the part's possible region"
        else:
            # a point pusher: the open segment after p must not enter the occupancy's interior
            tail = shapely.line_interpolate_point(path, 1e-9, normalized=True)
            seg = LineString([tail] + list(path.coords)[1:]) if path.length > 0 else path
            if seg.intersects(occ.buffer(-1e-9)):
                return "crosses the part's possible region"
        return None

    def _plan(self, p, q, belief: Belief, radius: float | None = None, exempt_ends: bool = True):
        """A transit of the disk of ``radius`` (the pusher's by default) from ``p`` to ``q``: straight, else
        OMPL. ``exempt_ends``: the ends may touch the part (OMPL does not see it near them; the exact
        check of :meth:`_blocked` allows that contact and nothing more)."""
        straight = LineString([p, q])
        why = self._blocked(straight, p, belief, radius, exempt_ends)
        if why is None:
            return straight, straight.length, ""
        try:
            from . import transit as tr  # OMPL transit planner
        except ModuleNotFoundError:
            return None, math.inf, f"straight transit {why}; no transit planner available"
        ws = self.problem.workspace
        bounds = ws.bounds
        if bounds is None:
            occ = belief.occupancy()
            env = shapely.union_all([occ, Point(p), Point(q)] + list(ws.obstacles)).envelope
            bounds = tuple(env.buffer(10 * max(self.problem.pusher_radius, belief.radius, 1.0)).bounds)
        r = self.problem.pusher_radius if radius is None else radius
        keep = tight_occupancy(belief)
        # OMPL sees the keep-out without small balls at both ends (the previous primitive may leave
        # the pusher touching the part, the next may start touching it); the returned path is then
        # re-checked exactly by _blocked, which allows that contact and nothing more
        if exempt_ends:
            eps = max(2 * r, 1e-6 * max(1.0, belief.radius))
            keep = keep.difference(Point(p).buffer(eps)).difference(Point(q).buffer(eps))
        if self.problem.keep_out is not None:
            keep = keep.union(self.problem.keep_out)
        self.calls += 1
        try:
            prob = tr.TransitProblem(bounds=bounds, obstacles=list(ws.obstacles), keep_out=keep, pusher_radius=r)
            res = tr.plan_transit(prob, p, q, seed=self.problem.seed + self.calls,
                                  time_limit=self.problem.transit_time_limit)
        except InputError as exc:
            return None, math.inf, f"transit planner rejected the query: {exc}"
        path = getattr(res, "path", None)
        ok = str(getattr(res, "status", "")).lower()
        if path is None or not ("ok" in ok or "success" in ok or "exact" in ok):
            return None, math.inf, f"no transit found ({getattr(res, 'message', '')})"
        why2 = self._blocked(path, p, belief, radius, exempt_ends)
        if why2 is not None:
            return None, math.inf, f"transit path {why2}"
        return path, float(path.length), ""


def _retreat(problem: SearchProblem, step, belief: Belief):
    """The back-out the previous step's family allows, with the pusher radius added to its length."""
    if step is None:
        return None
    for f in problem.families:
        if f.name == step.family and f.retreat is not None:
            r = f.retreat(step.primitive, belief)
            if r is None:
                return None
            u, L = r
            return u, L + 2 * max(problem.pusher_radius, 0.0) + 1e-6 * max(1.0, belief.radius)
    return None


_MISS = object()


def _inflate(g: BaseGeometry, r: float, outward: bool) -> BaseGeometry:
    """``g`` buffered by ``r`` as a polygon containing (``outward``) or contained in the true offset region:
    the chords of a buffer lie inside its circles, so the outward one uses ``r / cos(pi / 64)``."""
    if r <= 0:
        return g
    return g.buffer(r / math.cos(math.pi / 64) if outward else r, quad_segs=16)


def _unit_from(path: LineString, last: bool, reverse: bool):
    """Unit direction of the first (or ``last``) non-degenerate segment of ``path``, reversed if asked."""
    c = list(path.coords)
    pairs = list(zip(c[:-1], c[1:]))
    for a, b in (reversed(pairs) if last else pairs):
        dx, dy = b[0] - a[0], b[1] - a[1]
        n = math.hypot(dx, dy)
        if n > 1e-12:
            return (-dx / n, -dy / n) if reverse else (dx / n, dy / n)
    return None


def _path_endpoints(outcome: Outcome):
    pp = outcome.pusher_path
    if pp is None or pp.is_empty:
        return None, None
    coords = list(pp.coords)
    return coords[0][:2], coords[-1][:2]


class _Keys:
    """:func:`belief_key` with memo tables for one search.

    Most beliefs a search meets share their position geometry with their
    parent (a conveyor fence's preview keeps it) and repeat a few orientation
    sets, so the position part of the key is memoised per geometry object
    (held, so its id is not reused) and the orientation part per arcs tuple.
    The keys are those of :func:`belief_key`.
    """

    __slots__ = ("pos", "arcs", "beliefs", "ids")

    def __init__(self):
        self.pos: dict[int, tuple[BaseGeometry, bytes]] = {}
        self.arcs: dict[tuple, tuple] = {}
        self.beliefs: dict[int, tuple] = {}  # families may return the same belief object again
        self.ids: dict[tuple, int] = {}      # key -> a small int, equal ints iff equal keys

    def __call__(self, b: Belief) -> tuple:
        return self.ident(b)[0]

    def ident(self, b: Belief) -> tuple[tuple, int]:
        """``(belief_key(b), its number)``."""
        hit = self.beliefs.get(id(b))
        if hit is not None and hit[0] is b:
            return hit[1], hit[2]
        k = self._key(b)
        kid = self.ids.setdefault(k, len(self.ids))
        self.beliefs[id(b)] = (b, k, kid)
        return k, kid

    def _key(self, b: Belief) -> tuple:
        g = b.positions
        hit = self.pos.get(id(g))
        if hit is None or hit[0] is not g:
            hit = (g, shapely.to_wkb(shapely.normalize(shapely.set_precision(g, 1e-9))))
            self.pos[id(g)] = hit
        if b.is_disk:
            arcs = ()
        else:
            raw = b.orientations.arcs
            arcs = self.arcs.get(raw)
            if arcs is None:
                arcs = self.arcs[raw] = tuple((_round(s), _round(m)) for s, m in raw)
        return (hit[1], arcs, b.mu_c, b.symmetry)


class _Reached:
    """The beliefs reached so far (per pusher key and family context), for the dominance test.

    ``dominated(B, g, ...)`` is true iff some reached belief ``A`` with
    ``g_A <= g + 1e-12`` passes the prefilters (position bounds, orientation
    measure) and is covered by ``B`` — the same test, on the same nodes, as a
    scan of every reached belief (``SCAN_ALL = True`` does that scan; the
    tests compare the two).

    Index: when ``B``'s orientations are finitely many points, ``B`` covers
    ``A`` only if ``A``'s first arc starts within the covering tolerance
    (1e-9, far below the bucket width ``h = 1e-3``) of one of ``B``'s points
    ``t``, modulo 2π (``ArcSet.covers``: ``(s - t + tol) mod 2π <= 2 tol``).
    So ``A`` is bucketed by ``int(s / h)`` and only the buckets of ``int(t / h)
    ± 1`` (cyclically, over ``N = int(2π / h) + 1`` buckets; the last bucket
    is 1.85e-4 wide, more than the tolerance) can hold such an ``A``. Disks,
    empty orientation sets and beliefs ``B`` with arcs of positive length use
    the full scan.
    """

    H = 1e-3
    NB = int(TWO_PI / H) + 1
    SCAN_ALL = False

    def __init__(self, nodes: list[dict]):
        self.nodes = nodes
        self.groups: dict[Any, tuple] = {}   # pk -> (all ids, {bucket: ids}, loose ids)

    def add(self, pk, nid: int, belief: Belief) -> None:
        grp = self.groups.get(pk)
        if grp is None:
            grp = self.groups[pk] = ([], {}, [])
        grp[0].append(nid)
        arcs = None if belief.is_disk else belief.orientations.arcs
        if not arcs:
            grp[2].append(nid)
        else:
            grp[1].setdefault(int(arcs[0][0] / self.H), []).append(nid)

    def _candidates(self, grp, belief: Belief):
        if self.SCAN_ALL or belief.is_disk:
            return grp[0]
        arcs = belief.orientations.arcs
        if not arcs or any(m != 0.0 for _, m in arcs):
            return grp[0]
        buckets = grp[1]
        nb = self.NB
        seen = set()
        out = []
        for t, _ in arcs:
            bt = int(t / self.H)
            for b in ((bt - 1) % nb, bt, (bt + 1) % nb):
                if b in seen:
                    continue
                seen.add(b)
                ids = buckets.get(b)
                if ids:
                    out.extend(ids)
        out.extend(grp[2])
        return out

    def dominated(self, belief: Belief, g: float, pk, k0) -> bool:
        grp = self.groups.get(pk)
        if grp is None:
            return False
        nodes = self.nodes
        bx = belief.positions.bounds
        buffered = None
        om = 0.0 if belief.is_disk else belief.orientations.measure
        for nid in self._candidates(grp, belief):
            rec = nodes[nid]
            if rec["g"] > g + 1e-12:
                continue
            ob = rec["bounds"]
            if not (bx[0] <= ob[0] + 1e-9 and bx[1] <= ob[1] + 1e-9 and bx[2] >= ob[2] - 1e-9 and bx[3] >= ob[3] - 1e-9):
                continue
            if om + 1e-9 < rec["omeasure"]:
                continue
            other = rec["belief"]
            # Belief.covers(other), with the buffered position region computed once
            if not (belief.is_disk or belief.orientations.covers(other.orientations)):
                continue
            if rec["key"][0][0] == k0[0]:
                return True
            if buffered is None:
                buffered = belief.positions.buffer(1e-9)
                shapely.prepare(buffered)
            if buffered.covers(other.positions):
                return True
        return False


# --------------------------------------------------------------------------- search
def astar_beliefs(problem: SearchProblem, progress: Callable[[dict], None] | None = None,
                  max_replans: int = 8) -> SearchResult:
    """Find a cheapest sequence of primitives taking ``problem.start`` into the goal.

    Parameters
    ----------
    problem : SearchProblem
        Start belief, goal, allowed families, objective, workspace and limits.
    progress : callable, optional
        Called with a dict of counters about every 0.5 s of search.

    Returns
    -------
    SearchResult
        ``success`` and the steps of an optimal plan, or ``success=False``
        with the reason (limit reached, or search space exhausted) and the
        best belief reached by :func:`belief_measure`.

    Raises
    ------
    InputError
        If a family rejects its parameters, or the objective is unknown.

    Notes
    -----
    *Lazy evaluation.* With the ``"steps"`` objective and ``problem.lazy``,
    a family with a ``preview`` (conveyor fences: the orientation map without
    the costly push-distance integrals) is expanded with previews. A plan
    found that way is then **replayed** with every primitive's full
    ``apply`` from the start belief: each step must be ``OK`` and pass the
    workspace checks, and the replayed final belief must pass the goal test.
    If a replayed step fails, that edge (parent belief, primitive) is banned
    and the search runs again (at most ``max_replans`` times). The returned
    steps always carry the full guaranteed outcomes. Optimality is with
    respect to the previews, which for conveyor fences give exactly the
    orientations ``apply`` gives; a replay failure (a fence too short, an
    unbounded push distance) only removes edges.

    Examples
    --------
    A toy family that halves the orientation arc it is given:

    >>> import math
    >>> from dataclasses import dataclass
    >>> import shapely
    >>> from primitives import ArcSet, Belief, Outcome, Status
    >>> @dataclass(frozen=True)
    ... class Halve:
    ...     family = "halve"
    ...     transit = False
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
    >>> prob = SearchProblem(b0, goal_orientations=ArcSet(((0.0, 0.3),)),
    ...                      families=(ActionFamily("halve", Halve),))
    >>> res = astar_beliefs(prob)
    >>> res.success, len(res.steps)  # 1 -> 0.5 -> 0.25
    (True, 2)
    """
    if problem.objective not in ("steps", "travel"):
        raise InputError("search.objective", f"must be 'steps' or 'travel', got {problem.objective!r}")
    t0 = time.perf_counter()
    stats = SearchStats()
    banned: set = set()
    transit = _Transit(problem, stats)
    apply_cache: dict[tuple, Outcome] = {}
    while True:
        res = _astar(problem, progress, banned, stats, transit, apply_cache, time.perf_counter())
        if not res.success or not any(st.preview for st in res.steps):
            break
        if not problem.replay:
            res.message += " (on previews; NOT replayed: the steps carry no guaranteed outcomes)"
            break
        ok, steps, bad = _replay(problem, res.steps, stats, transit, apply_cache)
        if ok:
            res.steps = steps
            res.best_belief = steps[-1].outcome.belief if steps else problem.start
            res.cost = sum(st.cost for st in steps)
            res.message += " (replayed with the full guaranteed outcomes)"
            break
        banned.add(bad)
        stats.replans += 1
        if stats.replans > max_replans:
            res = SearchResult(False, "replan_limit", f"every plan found on previews failed its replay "
                               f"({max_replans} re-plans)", [], math.inf, problem.start, res.best_measure, stats,
                               res.graph_log, [])
            break
    stats.time = time.perf_counter() - t0
    res.stats = stats
    return res


def _edge_ok(problem: SearchProblem, outcome: Outcome) -> str | None:
    """Workspace checks of an outcome: ``None`` if fine, else the reason."""
    return problem.workspace.admits(outcome.pusher_swept, problem.keep_out) or \
        problem.workspace.admits(outcome.swept_region if outcome.swept_region is not None
                                 else outcome.belief.occupancy(), problem.keep_out)


def _replay(problem: SearchProblem, steps: list[Step], stats: SearchStats, transit, apply_cache):
    """Re-apply a plan's primitives with their full outcomes; ``(ok, steps, banned_edge)``."""
    b = problem.start
    parent = problem.start
    pos = problem.pusher_start
    out_steps: list[Step] = []
    for st in steps:
        prim = st.primitive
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
        bad = (belief_key(parent), prim)
        if outcome.status is not Status.OK or outcome.belief is None:
            stats.discarded["replay_" + getattr(outcome.status, "value", str(outcome.status))] += 1
            return False, [], bad
        if _edge_ok(problem, outcome):
            stats.discarded["replay_collision"] += 1
            return False, [], bad
        path, tlen = None, 0.0
        if needs_transit(prim, outcome):
            s0, e0 = _path_endpoints(outcome)
            path, tlen, _ = transit(pos, s0, b, _retreat(problem, out_steps[-1] if out_steps else None, b),
                                    out_steps[-1].outcome if out_steps else None, outcome)
            if path is None and pos is not None:
                stats.discarded["replay_transit"] += 1
                return False, [], bad
            pos = e0
        edge = 1.0 if problem.objective == "steps" else float(outcome.cost) + tlen
        out_steps.append(Step(st.family, prim, outcome, path, tlen, edge, False))
        stats.verified_steps += 1
        b = outcome.belief
        parent = st.outcome.belief
    if not problem.is_goal(b):
        stats.discarded["replay_goal"] += 1
        last_parent = steps[-2].outcome.belief if len(steps) > 1 else problem.start
        return False, [], (belief_key(last_parent), steps[-1].primitive)
    return True, out_steps, None


def _astar(problem: SearchProblem, progress, banned, stats: SearchStats, transit, apply_cache, t0) -> SearchResult:
    limits = problem.limits
    last_progress = t0
    travel = problem.objective == "travel"
    goal_pos, goal_or = problem.goal_positions, problem.goal_orientations
    lazy = problem.lazy and not travel
    preview_cache: dict[tuple, Outcome | None] = {}

    def h(b: Belief, goal: bool) -> float:
        if travel or goal:
            return 0.0
        return 1.0

    def pkey(pos):
        if not travel or pos is None:
            return None
        return (_round(pos[0], 7), _round(pos[1], 7))

    G = GraphLog()
    OK = Status.OK
    # node records: id -> dict(belief, g, depth, parent, step, pos, key, goal, alive)
    nodes: list[dict] = []
    # dominance index: (pusher key, context) -> node ids reached
    reached = _Reached(nodes)
    # (belief key, (pusher key, context)) -> latest node, with the belief key and the context
    # numbered (equal numbers iff equal values), so that the lookup hashes two ints and a pusher key
    by_key: dict[tuple, int] = {}
    keyof = _Keys()
    ctx_ids: dict[tuple, int] = {}
    ctx_memo: dict[int, tuple] = {}  # id(primitive) -> (primitive, context, its number); families reuse instances

    def context_of(prim) -> tuple[tuple, int]:
        hit = ctx_memo.get(id(prim))
        if hit is None or hit[0] is not prim:
            ctx = tuple((f.name, tuple(sorted(f.context(prim).items()))) for f in problem.families
                        if f.context is not None)
            hit = (prim, ctx, ctx_ids.setdefault(ctx, len(ctx_ids)))
            ctx_memo[id(prim)] = hit
        return hit[1], hit[2]

    def add_node(belief, g, depth, parent, step, pos, goal, ctx=()) -> int:
        nid = len(nodes)
        k0, kid = keyof.ident(belief)
        k = (k0, (pkey(pos), ctx))
        nodes.append(dict(belief=belief, g=g, depth=depth, parent=parent, step=step, pos=pos, ctx=ctx,
                          key=k, goal=goal, alive=True, bounds=belief.positions.bounds,
                          omeasure=0.0 if belief.is_disk else belief.orientations.measure))
        G.add_node(nid, belief, g=float(g), depth=int(depth), goal=bool(goal), state="open")
        if parent is not None:
            G.add_edge(parent, nid, step)
        reached.add(k[1], nid, belief)
        fk = (kid, k[1][0], ctx_ids.setdefault(ctx, len(ctx_ids)))
        old = by_key.get(fk)
        if old is not None:
            nodes[old]["alive"] = False  # superseded by a cheaper copy (the dominance test let this one through)
        by_key[fk] = nid
        return nid

    start = problem.start
    start_goal = problem.is_goal(start)
    root_ctx = tuple((f.name, tuple(sorted(f.context(None).items()))) for f in problem.families
                     if f.context is not None)
    root = add_node(start, 0.0, 0, None, None, problem.pusher_start, start_goal, root_ctx)
    best_id, best_meas = root, belief_measure(start, goal_pos, goal_or)
    incumbent: int | None = root if start_goal else None
    counter = 0
    open_heap: list[tuple] = [(h(start, start_goal), -0.0, counter, root)]
    status, message = None, ""
    depth_cut = False

    while open_heap:
        f, neg_g, _, nid = heapq.heappop(open_heap)
        rec = nodes[nid]
        if incumbent is not None and f >= nodes[incumbent]["g"] - 1e-12:
            break
        if not rec["alive"]:
            continue
        if rec["goal"]:
            continue  # goals are never expanded; the incumbent is the cheapest one
        if rec["depth"] >= limits.max_depth:
            depth_cut = True
            continue
        if stats.expanded >= limits.max_nodes:
            status, message = "node_limit", f"node limit reached ({limits.max_nodes} expansions)"
            break
        now = time.perf_counter()
        if limits.max_time is not None and now - t0 > limits.max_time:
            status, message = "time_limit", f"time limit reached ({limits.max_time:g} s)"
            break
        if progress is not None and now - last_progress > 0.5:
            last_progress = now
            progress(dict(stats.to_dict(), open=len(open_heap), best=best_meas, elapsed=now - t0))
        stats.expanded += 1
        G.nodes[nid]["state"] = "expanded"
        belief = rec["belief"]
        ctx_in = dict(rec["ctx"])
        for fam in problem.families:
            kwargs = fam.kwargs
            if fam.context is not None:
                kwargs.update(dict(ctx_in.get(fam.name, ())) if fam.name in ctx_in else fam.context(None))
            try:
                cands = fam.cls.candidates(belief, **kwargs)
                cands = list(cands)
            except InputError as exc:
                if exc.field.startswith("primitives."):
                    raise
                raise InputError(f"primitives.{fam.name}.{exc.field}", exc.reason, exc.source) from None
            except TypeError as exc:
                raise InputError(f"primitives.{fam.name}", f"bad parameters for this family: {exc}") from None
            bkey = rec["key"][0]
            rec_pos, rec_g, fam_transit = rec["pos"], rec["g"], fam.transit
            use_preview = lazy and fam.preview is not None
            # previews of this belief, by primitive: preview_cache[(prim, bkey)] in two levels
            previews = preview_cache.get(bkey)
            if previews is None:
                previews = preview_cache[bkey] = {}
            for prim in cands:
                try:
                    hit = previews.get(prim, _MISS)  # also checks that prim is hashable
                    ck = (prim, bkey)
                except TypeError:
                    ck, hit = None, _MISS
                if ck is not None and banned and (bkey, prim) in banned:
                    stats.discarded["banned"] += 1
                    continue
                outcome, is_preview = None, False
                if use_preview:
                    if hit is not _MISS:
                        outcome = hit
                    else:
                        outcome = fam.preview(prim, belief)
                        if ck is not None:
                            previews[prim] = outcome
                        stats.previews += outcome is not None
                    is_preview = outcome is not None
                if outcome is None:
                    outcome = apply_cache.get(ck) if ck is not None else None
                if outcome is None:
                    stats.applied += 1
                    outcome = prim.apply(belief)
                    if ck is not None:
                        apply_cache[ck] = outcome
                if outcome.status is not OK or outcome.belief is None:
                    stats.discarded[getattr(outcome.status, "value", str(outcome.status))] += 1
                    continue
                why = None if is_preview else _edge_ok(problem, outcome)
                if why:
                    stats.discarded["collision"] += 1
                    continue
                path, tlen = None, 0.0
                pos = rec_pos
                if (fam_transit is None or fam_transit(prim)) and needs_transit(prim, outcome):
                    start_pt, end_pt = _path_endpoints(outcome)
                    prev = rec["step"].outcome if rec["step"] is not None else None
                    path, tlen, why = transit(rec_pos, start_pt, belief, _retreat(problem, rec["step"], belief),
                                              prev, outcome)
                    if path is None and rec_pos is not None:
                        stats.discarded["transit"] += 1
                        continue
                    pos = end_pt
                edge = 1.0 if not travel else float(outcome.cost) + tlen
                g = rec_g + edge
                nb = outcome.belief
                stats.generated += 1
                ctx, ctx_id = context_of(prim)
                nk, nkid = keyof.ident(nb)
                # dominance: an equal belief (same pusher key and context) reached at no greater cost,
                # or one contained in nb
                pos_key = pkey(pos)
                old = by_key.get((nkid, pos_key, ctx_id))
                if old is not None and nodes[old]["g"] <= g + 1e-12:
                    stats.duplicates += 1
                    stats.pruned += 1
                    continue
                if reached.dominated(nb, g, (pos_key, ctx), nk):
                    stats.pruned += 1
                    continue
                goal = problem.is_goal(nb)
                step = Step(fam.name, prim, outcome, path, tlen, edge, is_preview)
                cid = add_node(nb, g, rec["depth"] + 1, nid, step, pos, goal, ctx)
                stats.max_depth_reached = max(stats.max_depth_reached, rec["depth"] + 1)
                meas = belief_measure(nb, goal_pos, goal_or)
                if meas < best_meas or (meas == best_meas and g < nodes[best_id]["g"]):
                    best_id, best_meas = cid, meas
                if goal:
                    G.nodes[cid]["state"] = "goal"
                    if incumbent is None or g < nodes[incumbent]["g"] - 1e-12:
                        incumbent = cid
                counter += 1
                heapq.heappush(open_heap, (g + h(nb, goal), -g, counter, cid))

    if incumbent is not None:
        chain = []
        n = incumbent
        while n is not None:
            chain.append(n)
            n = nodes[n]["parent"]
        chain.reverse()
        steps = [nodes[n]["step"] for n in chain[1:]]
        for n in chain:
            G.nodes[n]["plan"] = True
        cost = nodes[incumbent]["g"]
        what = "steps" if not travel else "travel"
        return SearchResult(True, "success", f"plan found: {len(steps)} step(s), {what} cost {cost:g}",
                            steps, cost, nodes[incumbent]["belief"], (0.0, 0.0, 0.0), stats, G, chain)
    if status is None:
        if depth_cut:
            status, message = "depth_limit", f"no plan within the depth limit ({limits.max_depth} steps)"
        else:
            status, message = "no_plan", "no plan exists with the allowed primitives (every reachable belief was explored)"
    return SearchResult(False, status, message, [], math.inf, nodes[best_id]["belief"], best_meas, stats, G,
                        [])
