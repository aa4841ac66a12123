"""The plan-query API: ``load_scenario(path) -> PlanQuery`` and ``plan(query) -> Plan``.

A :class:`PlanQuery` is everything the planner needs, already validated and
in internal units (radians, shapely geometry, :class:`~primitives.contract.Belief`).
:func:`plan` runs the belief-space search (:mod:`planner.search`) for every
object of the query and returns a :class:`Plan`, whose steps' composed
guaranteed outcome lies in the goal for every support distribution and every
friction in ``mu_c`` — or, when there is none within the limits, the reason
and the best belief reached.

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
>>> q = load_scenario("scenarios/fence_orient_rectangle.toml")  # doctest: +SKIP
>>> p = plan(q)                                                   # doctest: +SKIP
>>> p.success, len(p.steps)                                       # doctest: +SKIP
(True, 2)
"""
from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from primitives.arcs import ArcSet
from primitives.contract import Belief, Bound, ErrorDirection, Guarantee
from primitives.errors import InputError
from primitives.geometry import Disk, as_polygon

from .search import SearchLimits, Workspace

__all__ = ["PlanQuery", "Plan", "PlanStep", "load_scenario", "query_from_scenario", "plan",
           "detect_symmetry", "PLAN_SCHEMA_VERSION"]

PLAN_SCHEMA_VERSION = 1
_CIRCLE_SEGMENTS = 64  # polygonal circles: circumscribed for initial regions, inscribed for goals


# --------------------------------------------------------------------------- query
@dataclass(frozen=True)
class PlanQuery:
    """A validated planning problem (internal units: radians, shapely geometry).

    Attributes
    ----------
    objects : tuple of Belief
        Initial belief of each object (one for most scenarios).
    goal_positions : geometry or None
        Region the CM must end in (None: any position).
    goal_orientations : ArcSet or None
        Orientations the part must end in, modulo its symmetry (None: any).
    families : tuple of (name, tuple of (key, value))
        Allowed primitive families with their ``candidates`` keyword arguments.
    objective : "steps" or "travel"
    workspace : planner.search.Workspace
    pusher_radius, pusher_start
    limits : planner.search.SearchLimits
    seed : int
    report : mapping
        Extra analyses (``[report]`` of the scenario), parameters converted.
    """

    objects: tuple[Belief, ...]
    goal_positions: BaseGeometry | None = None
    goal_orientations: ArcSet | None = None
    goal_unique_orientation: float | None = None
    families: tuple[tuple[str, tuple[tuple[str, Any], ...]], ...] = ()
    objective: str = "steps"
    workspace: Workspace = Workspace()
    pusher_radius: float = 0.0
    pusher_start: tuple[float, float] | None = None
    limits: SearchLimits = SearchLimits()
    seed: int = 0
    transit_time: float = 0.5
    report: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    name: str = ""
    description: str = ""
    units: str = "unit"
    source: str | None = None

    @property
    def part(self):
        return self.objects[0].shape

    @property
    def mu_c(self) -> tuple[float, float]:
        return self.objects[0].mu_c


def detect_symmetry(poly: Polygon, tol: float = 1e-7) -> int:
    """Rotational symmetry order of ``poly`` about the origin (its CM).

    The largest ``k`` such that rotating by ``2π/k`` maps the polygon onto
    itself (tested on the vertices, collinear ones removed, and confirmed on
    the area of the symmetric difference).

    Examples
    --------
    >>> detect_symmetry(box(-2, -1, 2, 1)), detect_symmetry(box(-1, -1, 1, 1))
    (2, 4)
    """
    from shapely import affinity

    p = shapely.simplify(poly, 0.0)
    pts = np.asarray(p.exterior.coords)[:-1]
    n = len(pts)
    scale = max(float(np.max(np.hypot(pts[:, 0], pts[:, 1]))), 1e-12)
    for k in range(n, 1, -1):
        if n % k:
            continue
        th = 2 * math.pi / k
        c, s = math.cos(th), math.sin(th)
        rot = pts @ np.array([[c, s], [-s, c]])
        d = np.min(np.hypot(rot[:, None, 0] - pts[None, :, 0], rot[:, None, 1] - pts[None, :, 1]), axis=1)
        if np.all(d <= tol * scale):
            q = affinity.rotate(p, th, origin=(0, 0), use_radians=True)
            if p.symmetric_difference(q).area <= 1e-9 * p.area:
                return k
    return 1


def _circle(center, r, outer: bool) -> Polygon:
    """A polygonal circle: circumscribed (``outer``, contains the disk) or inscribed."""
    rr = r / math.cos(math.pi / _CIRCLE_SEGMENTS) * (1 + 1e-9) if outer else r
    return Point(center).buffer(rr, quad_segs=_CIRCLE_SEGMENTS // 4)


def _region(spec, field: str, outer: bool) -> BaseGeometry:
    if spec.point is not None:
        return Point(spec.point)
    if spec.circle is not None:
        return _circle(spec.circle.center, spec.circle.radius, outer)
    if spec.polygon is not None:
        return as_polygon(spec.polygon, field + ".polygon")
    x0, y0, x1, y1 = spec.box
    if not (x0 < x1 and y0 < y1):
        raise InputError(field + ".box", f"need xmin < xmax and ymin < ymax, got {list(spec.box)}")
    return box(x0, y0, x1, y1)


def _arcs(value, field: str) -> ArcSet | None:
    if value is None or value == "any":
        return None if value is None else ArcSet.full()
    try:
        return ArcSet.from_arcs([(math.radians(a), math.radians(b)) for a, b in value])
    except InputError as exc:
        raise InputError(field, exc.reason) from None


def _check_family_params(name: str, kwargs: dict[str, Any]) -> None:
    """Check the keyword names against the family's ``candidates`` signature."""
    import inspect

    from .families import get_family

    cls = get_family(name)
    try:
        sig = inspect.signature(cls.candidates)
    except (TypeError, ValueError):
        return
    params = list(sig.parameters.values())
    # ``**kwargs`` accepts anything; ``**_ignored`` (leading underscore) silently drops
    # unknown keys, which in a scenario file would hide a typo: check those too.
    if any(p.kind is p.VAR_KEYWORD and not p.name.startswith("_") for p in params):
        return
    allowed = {p.name for p in params[1:] if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}
    for k in kwargs:
        if k not in allowed:
            raise InputError(f"primitives.{name}.{k}",
                             f"unknown parameter of family {name!r}; it takes {sorted(allowed)}")


def query_from_scenario(sc, source: str | None = None) -> PlanQuery:
    """Build a :class:`PlanQuery` from a validated :class:`planner.scenario.Scenario`.

    Checks the geometry: the part is a simple polygon with its CM inside; the
    initial regions lie in the workspace and not inside obstacles; the goal
    region is not empty, not outside the workspace and not inside an obstacle.

    Raises
    ------
    InputError
        Naming ``source``, the field path and the reason.
    """
    from .families import convert_params

    try:
        return _build(sc, source, convert_params)
    except InputError as exc:
        raise (exc.with_source(source) if source and not exc.source else exc) from None


def _build(sc, source, convert_params) -> PlanQuery:
    # ---- part
    if sc.part.radius is not None:
        shape = Disk(float(sc.part.radius))
        symmetry = 1
    else:
        poly = as_polygon(sc.part.polygon, "part.polygon")
        cm = Point(sc.part.cm) if sc.part.cm is not None else poly.centroid
        if not poly.covers(cm):
            raise InputError("part.cm", f"the centre of mass {list(cm.coords[0])} lies outside the part")
        from shapely import affinity

        shape = affinity.translate(poly, -cm.x, -cm.y)
        symmetry = sc.part.symmetry if sc.part.symmetry is not None else detect_symmetry(shape)
    mu = sc.mu_c
    # ---- workspace
    ws_spec = sc.workspace
    obstacles = tuple(as_polygon(o, f"workspace.obstacles[{i}]") for i, o in enumerate(ws_spec.obstacles))
    bounds = tuple(float(v) for v in ws_spec.bounds) if ws_spec.bounds is not None else None
    belt = None
    if ws_spec.belt is not None:
        from shapely import affinity

        L = 1e4 if bounds is None else 4 * max(bounds[2] - bounds[0], bounds[3] - bounds[1])
        strip = box(-L, ws_spec.belt.y - ws_spec.belt.width / 2, L, ws_spec.belt.y + ws_spec.belt.width / 2)
        belt = affinity.rotate(strip, ws_spec.belt.direction, origin=(0, 0))
        if bounds is not None:
            belt = belt.intersection(box(*bounds))
    workspace = Workspace(bounds, obstacles, belt)
    free = None
    if bounds is not None:
        free = box(*bounds)
        if obstacles:
            free = free.difference(shapely.union_all(list(obstacles)))
    # ---- objects
    objects = []
    multi = isinstance(sc.initial, list)
    for i, ini in enumerate(sc.objects):
        fld = f"initial[{i}]" if multi else "initial"
        pos = _region(ini.positions, fld + ".positions", outer=True)
        if bounds is not None and not box(*bounds).buffer(1e-9).covers(pos):
            raise InputError(fld + ".positions", f"the initial region lies (partly) outside the workspace bounds {list(bounds)}")
        if obstacles and shapely.union_all(list(obstacles)).buffer(1e-9).covers(pos):
            raise InputError(fld + ".positions", "the initial region lies inside an obstacle")
        orient = _arcs(ini.orientations, fld + ".orientations")
        try:
            b = Belief.make(shape, pos, orient, mu_c=mu if not isinstance(mu, tuple) else tuple(mu), symmetry=symmetry)
        except InputError as exc:
            raise (exc.under(fld) if exc.field != "mu_c" else exc) from None
        objects.append(b)
    # ---- goal
    g = sc.goal
    goal_pos = None
    if g.positions is not None:
        goal_pos = _region(g.positions, "goal.positions", outer=False)
        gfield = "goal.positions"
    elif g.point is not None:
        goal_pos = _circle(g.point, g.tolerance, outer=False)
        gfield = "goal.point"
    elif g.outside is not None:
        gfield = "goal.outside"
        lanes = [as_polygon(o, f"goal.outside[{i}]") for i, o in enumerate(g.outside)]
        rad = objects[0].radius
        if bounds is not None:
            outer = box(*bounds)
        else:
            env = shapely.union_all(lanes + [b.occupancy() for b in objects]).envelope
            outer = env.buffer(100 * rad + 100)
        # the whole part must be outside: the CM at least the part's radius away from every lane
        goal_pos = outer.difference(shapely.union_all(lanes).buffer(rad))
    if goal_pos is not None:
        if goal_pos.is_empty:
            raise InputError(gfield, "the goal region is empty")
        if bounds is not None and goal_pos.intersection(box(*bounds)).is_empty:
            raise InputError(gfield, "the goal region lies outside the workspace bounds")
        if free is not None and goal_pos.intersection(free).area <= 0 and goal_pos.area > 0:
            raise InputError(gfield, "the goal region lies inside an obstacle")
        if obstacles and goal_pos.area == 0 and shapely.union_all(list(obstacles)).covers(goal_pos):
            raise InputError(gfield, "the goal lies inside an obstacle")
    unique = None
    if g.orientations == "unique":
        goal_or = None
        unique = math.radians(float(g.orientation_tolerance))
    else:
        goal_or = _arcs(g.orientations, "goal.orientations")
    if goal_or is not None and goal_or.is_full:
        goal_or = None
    # ---- families
    if not sc.primitives:
        raise InputError("primitives", "no primitive family is allowed; add a [primitives.<family>] table")
    fams = []
    for name, table in sc.primitives.items():
        kwargs = convert_params(name, table)
        _check_family_params(name, kwargs)
        fams.append((name, tuple(kwargs.items())))
    # ---- report
    report = {}
    if sc.report is not None:
        for key in ("fence_alignment", "push_aside", "spiral_herding"):
            val = getattr(sc.report, key)
            if val is not None:
                report[key] = dict(val)
    s = sc.search
    return PlanQuery(
        objects=tuple(objects), goal_positions=goal_pos, goal_orientations=goal_or,
        goal_unique_orientation=unique, families=tuple(fams),
        objective=s.objective, workspace=workspace, pusher_radius=float(sc.pusher.radius),
        pusher_start=tuple(sc.pusher.start) if sc.pusher.start is not None else None,
        limits=SearchLimits(s.max_nodes, float(s.max_time), s.max_depth), seed=int(sc.seed),
        transit_time=float(s.transit_time), report=report, name=sc.name, description=sc.description,
        units=sc.units, source=source)


def load_scenario(path) -> PlanQuery:
    """Read, validate and convert a scenario file.

    Parameters
    ----------
    path : str or Path
        A TOML scenario (schema in ``scenarios/README.md``).

    Returns
    -------
    PlanQuery

    Raises
    ------
    InputError
        For unknown keys, wrong types, NaN, impossible geometry..., naming
        the file, the field path and the reason.

    Examples
    --------
    >>> q = load_scenario("scenarios/fence_orient_rectangle.toml")  # doctest: +SKIP
    >>> q.objects[0].symmetry                                         # doctest: +SKIP
    2
    """
    from .scenario import read_scenario

    src = str(path)
    sc = read_scenario(src)
    return query_from_scenario(sc, src)


# --------------------------------------------------------------------------- plan
@dataclass(frozen=True)
class PlanStep:
    """One primitive of a plan.

    Attributes
    ----------
    object : int
        Index of the object it acts on.
    family : str
    params : dict
        The primitive's ``params()`` (enough to rebuild it).
    pusher_path : LineString or None
    transit : LineString or None
        Free pusher motion before the step (None: none needed or unknown start).
    transit_length : float
    cost : float
        Edge cost under the query's objective.
    belief : Belief
        Guaranteed belief after the step.
    bounds : mapping of str to Bound
        Named numbers with their provenance.
    message : str
    travel : float
        The primitive's own pusher travel (``Outcome.cost``).
    """

    object: int
    family: str
    params: Mapping[str, Any]
    pusher_path: LineString | None
    transit: LineString | None
    transit_length: float
    cost: float
    belief: Belief
    bounds: Mapping[str, Bound]
    message: str = ""
    travel: float = 0.0


@dataclass
class Plan:
    """Result of :func:`plan` (scipy-style: ``success``, ``status``, ``message``).

    Attributes
    ----------
    success : bool
    status : str
        ``"success"``, ``"no_plan"``, ``"node_limit"``, ``"time_limit"``, ``"depth_limit"``.
    message : str
    steps : list of PlanStep
    cost : float
        Total cost under ``objective`` (``inf`` without a plan).
    objective : str
    travel : float
        Total pusher travel (primitives + transits), whatever the objective.
    initial : tuple of Belief
    final : tuple of Belief
        The guaranteed final beliefs (with a plan), or the best beliefs
        reached (without one; see :func:`planner.search.belief_measure`).
    best_measure : list
        Remaining-uncertainty measure of the best belief (no plan only).
    stats : dict
        Search statistics (nodes expanded/generated/pruned, discarded
        outcomes by status, time), summed over objects, plus ``per_object``.
    goal_positions, goal_orientations, workspace
        Copied from the query (for display).
    report : dict
        Results of the scenario's extra analyses.
    assumptions : list of str
        Conditions the guarantee rests on beyond the query, from steps' bounds
        named ``excluded_*`` with ``guaranteed=False`` (e.g. starts within a
        stated angle of a fence's unstable equilibria, which no finite fence
        can guarantee; opt-in via ``exclude_equilibria``). Empty: the plan is
        guaranteed for the whole initial belief.
    search_graphs : list of networkx.DiGraph
        The explored belief graph of each object's search (not serialised;
        built on first access from ``graph_logs``, so planning does not
        import networkx).
    """

    success: bool
    status: str
    message: str
    steps: list[PlanStep]
    cost: float
    objective: str
    travel: float
    initial: tuple[Belief, ...]
    final: tuple[Belief, ...]
    best_measure: list[Any] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    goal_positions: BaseGeometry | None = None
    goal_orientations: ArcSet | None = None
    goal_unique_orientation: float | None = None
    workspace: Workspace = Workspace()
    pusher_radius: float = 0.0
    seed: int = 0
    name: str = ""
    units: str = "unit"
    report: dict[str, Any] = field(default_factory=dict)
    assumptions: list[str] = field(default_factory=list)
    graph_logs: list[Any] = field(default_factory=list, repr=False, compare=False)  # planner.search.GraphLog

    @property
    def search_graphs(self) -> list[Any]:
        from .search import as_networkx

        self.graph_logs[:] = [as_networkx(g) for g in self.graph_logs]
        return self.graph_logs

    @property
    def transits(self) -> list[LineString | None]:
        """The transit path before each step (None where none)."""
        return [s.transit for s in self.steps]

    @property
    def search_graph(self):
        """The explored belief graph (networkx.DiGraph); with several objects,
        node ``(i, n)`` is node ``n`` of object ``i``'s search."""
        import networkx as nx

        if len(self.search_graphs) == 1:
            return self.search_graphs[0]
        G = nx.DiGraph()
        for i, g in enumerate(self.search_graphs):
            G.update(nx.relabel_nodes(g, {n: f"{i}:{n}" for n in g.nodes}))
        return G

    def plan_graph(self):
        """The plan as a path graph: nodes are beliefs (0 = initial), edges are steps."""
        import networkx as nx

        G = nx.DiGraph()
        G.add_node(0, positions=self.initial[0].positions.wkt if self.initial else "", object=0)
        for i, s in enumerate(self.steps, start=1):
            G.add_node(i, positions=s.belief.positions.wkt,
                       orientations="any" if s.belief.is_disk else str(s.belief.orientations.to_list()),
                       object=s.object)
            G.add_edge(i - 1, i, family=s.family, params=str(dict(s.params)), cost=float(s.cost))
        return G

    def export_search_graph(self, path) -> None:
        """Write the explored belief graph as GraphML (``.graphml``) or node-link JSON (other suffixes)."""
        import json

        import networkx as nx

        from .serialize import atomic_write

        G = self.search_graph
        if str(path).endswith(".graphml"):
            import io

            buf = io.BytesIO()
            nx.write_graphml(G, buf)
            atomic_write(path, buf.getvalue())
        else:
            atomic_write(path, json.dumps(nx.node_link_data(G, edges="edges"), default=str, indent=1))

    def to_json(self, indent: int | None = None) -> str:
        """A versioned JSON document (see :mod:`planner.serialize`)."""
        from .serialize import plan_to_json

        return plan_to_json(self, indent=indent)

    @staticmethod
    def from_json(text: str) -> Plan:
        from .serialize import plan_from_json

        return plan_from_json(text)

    def summary(self) -> str:
        """A human-readable summary: steps, their bounds and provenance, total cost."""
        from .serialize import format_plan

        return format_plan(self)


def _resolve_families(query: PlanQuery):
    from .families import FAMILIES, get_family
    from .search import ActionFamily

    out = []
    for name, params in query.families:
        spec = FAMILIES[name]
        out.append(ActionFamily(name, get_family(name), params, spec.context, spec.transit, spec.preview,
                                spec.retreat))
    return tuple(out)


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
        Processes for the costly report analyses (the footprint bound's quadrature
        nodes, see :func:`primitives.fence.alignment.fence_alignment`); the plan and every
        number are the same for any value. Default 1.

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
    from collections import Counter

    from .families import needs_transit
    from .search import SearchProblem, astar_beliefs

    seed = query.seed if seed is None else int(seed)
    fams = _resolve_families(query)
    current = list(query.objects)
    pusher = query.pusher_start
    steps: list[PlanStep] = []
    totals = Counter()
    discarded = Counter()
    per_object = []
    graphs = []
    cost = 0.0
    travel = 0.0
    success, status, message, best = True, "success", "", []
    for i, start in enumerate(query.objects):
        others = [current[j].occupancy() for j in range(len(current)) if j != i]
        keep = shapely.union_all(others) if others else None
        prob = SearchProblem(
            start=start, goal_positions=query.goal_positions, goal_orientations=query.goal_orientations,
            goal_unique_orientation=query.goal_unique_orientation, families=fams, objective=query.objective, workspace=query.workspace,
            pusher_radius=query.pusher_radius, pusher_start=pusher, limits=query.limits,
            seed=seed * 1000 + i, keep_out=keep, transit_time_limit=query.transit_time)
        res = astar_beliefs(prob, progress=progress)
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
                                  oc.message, float(oc.cost)))
            travel += float(oc.cost) + float(st.transit_length)
            if needs_transit(st.primitive, oc):
                pusher = tuple(oc.pusher_path.coords[-1][:2])  # else (a conveyor fence) the pusher did not move
        cost += res.cost
        if res.steps:
            current[i] = res.steps[-1].outcome.belief
    assumptions = []
    for k, st in enumerate(steps, start=1):
        for name, bd in st.bounds.items():
            if name.startswith("excluded") and not bd.guaranteed:
                assumptions.append(f"step {k} ({st.family}): {name} = {bd.value:.3g} — {bd.note}")
    if success:
        n = len(steps)
        what = "step" + ("s" if n != 1 else "")
        message = (f"plan found: {n} {what}, total {query.objective} cost {cost:g}"
                   + (f" over {len(query.objects)} objects" if len(query.objects) > 1 else ""))
    stats = dict(totals)
    stats["discarded"] = dict(sorted(discarded.items()))
    stats["per_object"] = per_object
    result = Plan(
        success=success, status=status, message=message, steps=steps, cost=cost if success else math.inf,
        objective=query.objective, travel=travel if success else math.inf, initial=tuple(query.objects),
        final=tuple(current), best_measure=best, stats=stats, goal_positions=query.goal_positions,
        goal_orientations=query.goal_orientations, goal_unique_orientation=query.goal_unique_orientation,
        workspace=query.workspace,
        pusher_radius=query.pusher_radius, seed=seed, name=query.name, units=query.units,
        assumptions=assumptions, graph_logs=graphs)
    if query.report:
        result.report = run_reports(query, workers=workers)
    return result


# --------------------------------------------------------------------------- reports
def run_reports(query: PlanQuery, workers: int = 1) -> dict[str, Any]:
    """Run the scenario's extra analyses (``[report]``) and return JSON-able results.

    ``fence_alignment``: the five alignment numbers of
    :func:`primitives.fence.alignment.fence_alignment` (paper approximation,
    paper bound, exact max over the disk support, footprint max, exact min),
    each a :class:`~primitives.contract.Bound` dict with its provenance.
    """
    out: dict[str, Any] = {}
    for name, params in query.report.items():
        fn = _REPORTS.get(name)
        if fn is None:
            raise InputError(f"report.{name}", "unknown analysis")
        out[name] = fn(query, dict(params), workers)
    return out


def _report_params(name: str, params: dict, allowed: dict[str, Any]) -> dict:
    out = dict(allowed)
    for k, v in params.items():
        if k not in allowed:
            raise InputError(f"report.{name}.{k}", f"unknown parameter; allowed: {sorted(allowed)}")
        out[k] = v
    return out


_ALIGNMENTS: dict[tuple, Any] = {}


def _alignment(part_wkb: bytes, orientation: float, fence_angle: float, mu: tuple[float, float], support: str,
               rtol: float, workers: int = 1):
    """fence_alignment, memoised on everything but ``workers`` (the report and its plot share it)."""
    from primitives.fence.alignment import fence_alignment

    key = (part_wkb, orientation, fence_angle, mu, support, rtol)
    if key not in _ALIGNMENTS:
        if len(_ALIGNMENTS) >= 16:
            _ALIGNMENTS.clear()
        part = shapely.from_wkb(part_wkb)
        _ALIGNMENTS[key] = fence_alignment(part, orientation, fence_angle, mu, support=support, cm=(0.0, 0.0),
                                           rtol=rtol, workers=workers)
    return _ALIGNMENTS[key]


def _fence_alignment_result(query: PlanQuery, params: dict, workers: int = 1):
    from primitives.geometry import check_finite

    p = _report_params("fence_alignment", params, {"orientation": None, "fence_angle": 90.0,
                                                   "support": "footprint", "rtol": 1e-6})
    if p["orientation"] is None:
        raise InputError("report.fence_alignment.orientation", "required: the part's orientation (degrees) "
                         "in the fence frame at first contact")
    if query.objects[0].is_disk:
        raise InputError("report.fence_alignment", "needs a polygonal part")
    th = math.radians(check_finite(p["orientation"], "report.fence_alignment.orientation"))
    al = math.radians(check_finite(p["fence_angle"], "report.fence_alignment.fence_angle"))
    if p["support"] not in ("disk", "footprint"):
        raise InputError("report.fence_alignment.support", f"must be 'disk' or 'footprint', got {p['support']!r}")
    note = ""
    try:
        r = _alignment(shapely.to_wkb(query.part), th, al, query.mu_c, p["support"], float(p["rtol"]), workers)
    except (InputError, NotImplementedError) as exc:
        if p["support"] != "footprint":
            raise
        note = f"footprint support unavailable ({exc}); disk support only"
        r = _alignment(shapely.to_wkb(query.part), th, al, query.mu_c, "disk", float(p["rtol"]))
    return r, note


def _report_fence_alignment(query: PlanQuery, params: dict, workers: int = 1) -> dict:
    """The five alignment numbers of section 4 with their provenance."""
    r, note = _fence_alignment_result(query, params, workers)
    out: dict[str, Any] = {}
    for key in ("paper_approx", "paper_bound", "exact_max", "footprint_max", "exact_min"):
        b = r.bounds.get(key)
        if b is None:
            b = Bound(math.nan, Guarantee.EXACT_NUMERIC, False, note="not computed" + (f": {note}" if note else ""))
        out[key] = b.to_dict()
    out["beta_initial_deg"] = math.degrees(r.beta_initial)
    out["beta_final_deg"] = math.degrees(r.beta_final)
    out["rotation_sense"] = r.rotation_sense
    out["guaranteed"] = bool(r.guaranteed)
    if note:
        out["note"] = note
    return out


def _report_spiral_herding(query: PlanQuery, params: dict, workers: int = 1) -> dict:
    """Limiting radius (exact beside eq. 32) and the revolutions of the sound too-slow spiral."""
    from primitives.disk.herding import eq32, herding_radii, limiting_radius

    p = _report_params("spiral_herding", params, {"start_radius": 100.0, "final_factor": 1.01,
                                                  "mu_values": [0.1, 0.25, 0.5, 1.0]})
    b0 = query.objects[0]
    if not b0.is_disk:
        raise InputError("report.spiral_herding", "needs a disk part")
    a = b0.radius
    binf = limiting_radius(b0.mu_c, a)
    slow = herding_radii(b0.mu_c, a, float(p["start_radius"]) * a, float(p["final_factor"]) * binf, kind="too_slow")
    fast = herding_radii(b0.mu_c, a, float(p["start_radius"]) * a, float(p["final_factor"]) * binf, kind="too_fast")
    return {
        "limiting_radius": Bound(binf, Guarantee.EXACT_NUMERIC, True, 1e-9 * a, ErrorDirection.UNKNOWN,
                                 "b_inf from the COR sketch at beta -> pi/2 over the friction interval").to_dict(),
        "limiting_radius_eq32": Bound(eq32(b0.mu_c, a), Guarantee.PAPER_BOUND, False, note="eq. 32").to_dict(),
        "revolutions_too_slow": len(slow),
        "revolutions_too_fast": len(fast),
        "start_radius": float(p["start_radius"]) * a,
        "final_radius": float(p["final_factor"]) * binf,
    }


def _report_push_aside(query: PlanQuery, params: dict, workers: int = 1) -> dict:
    """Encounter-length bounds of section 5 at given collision parameters (degrees)."""
    from primitives.disk.push_aside import push_aside_bounds

    p = _report_params("push_aside", params, {"betas": [10.0, 30.0, 60.0]})
    b0 = query.objects[0]
    if not b0.is_disk:
        raise InputError("report.push_aside", "needs a disk part")
    out: dict[str, Any] = {}
    for beta in p["betas"]:
        r = push_aside_bounds(math.radians(float(beta)), b0.mu_c, b0.radius)
        out[f"beta={float(beta):g}deg"] = {k: v.to_dict() for k, v in getattr(r, "bounds", {}).items()} or str(r)
    return out


def _plot_fence_alignment(query, plan, path) -> list[Any]:
    from .plots.fence import plot_fence_alignment

    r, _ = _fence_alignment_result(query, dict(query.report["fence_alignment"]))
    out = path.with_name(f"{path.stem}.fence_alignment{path.suffix}")
    plot_fence_alignment(r, query.part, out)
    return [out]


def _plot_spiral_herding(query, plan, path) -> list[Any]:
    from .plots.herding import plot_critical_radius, plot_spiral_performance

    p = _report_params("spiral_herding", dict(query.report["spiral_herding"]),
                       {"start_radius": 100.0, "final_factor": 1.01, "mu_values": [0.1, 0.25, 0.5, 1.0]})
    b0 = query.objects[0]
    f64 = path.with_name(f"{path.stem}.fig6-4{path.suffix}")
    f67 = path.with_name(f"{path.stem}.fig6-7{path.suffix}")
    plot_critical_radius(f64, mu_values=tuple(p["mu_values"]), radius=b0.radius)
    plot_spiral_performance(f67, mu_c=b0.mu_c, radius=b0.radius, start=float(p["start_radius"]),
                            final_factor=float(p["final_factor"]))
    return [f64, f67]


def _plot_push_aside(query, plan, path) -> list[Any]:
    from .families import get_family
    from .plots.herding import plot_push_aside

    out = []
    cls = get_family("push_aside")
    belief = plan.initial[0]
    for k, s in enumerate(plan.steps):
        if s.family != "push_aside":
            continue
        prim = cls(**{kk: (tuple(v) if isinstance(v, list) else v) for kk, v in s.params.items()})
        f = path.with_name(f"{path.stem}.push_aside{k + 1}{path.suffix}")
        plot_push_aside(prim.apply(belief), belief, f)
        out.append(f)
        belief = s.belief
    return out


_REPORTS: dict[str, Callable[[PlanQuery, dict, int], Any]] = {  # (query, params, workers)
    "fence_alignment": _report_fence_alignment,
    "spiral_herding": _report_spiral_herding,
    "push_aside": _report_push_aside,
}

_REPORT_PLOTS: dict[str, Callable[[PlanQuery, Plan, Any], list[Any]]] = {
    "fence_alignment": _plot_fence_alignment,
    "spiral_herding": _plot_spiral_herding,
    "push_aside": _plot_push_aside,
}
