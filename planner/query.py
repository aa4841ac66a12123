"""The plan query: a validated planning problem, and how it is built from a scenario file.

A :class:`PlanQuery` is everything the planner needs, already validated and in
internal units (radians, shapely geometry, :class:`~primitives.contract.Belief`):
the objects' initial beliefs, the :class:`~planner.search.Goal`, the allowed
families and the :class:`~planner.search.SearchSettings`, shared by the search
of every object (OMPL's style: the problem, apart from the solver).
"""
from __future__ import annotations

import inspect
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from primitives.arcs import ArcSet
from primitives.contract import Belief
from primitives.errors import InputError
from primitives.geometry import Disk, as_polygon

from .families import convert_params, get_family
from .scenario import read_scenario
from .search.problem import ActionFamily, Goal, SearchLimits, SearchSettings
from .workspace import Workspace

__all__ = ["PlanQuery", "load_scenario", "query_from_scenario", "detect_symmetry"]


_CIRCLE_SEGMENTS = 64  # polygonal circles: circumscribed for initial regions, inscribed for goals


@dataclass(frozen=True)
class PlanQuery:
    """A validated planning problem (internal units: radians, shapely geometry).

    Attributes
    ----------
    objects : tuple of Belief
        Initial belief of each object (one for most scenarios).
    goal : planner.search.Goal
        Where every object must end.
    families : tuple of planner.search.ActionFamily
        Allowed primitive families with their ``candidates`` keyword arguments.
    settings : planner.search.SearchSettings
        Objective, workspace, pusher radius, limits and transit time, shared by
        the search of every object.
    pusher_start : (x, y) or None
        Where the pusher starts (None: unknown; the first transit is free).
    seed : int
        Seed of the transit planner.
    report : mapping
        Extra analyses (``[report]`` of the scenario), parameters converted.
    name, description, units, source : str
        From the scenario file (``units`` labels the part's length unit).
    part_outline : mapping or None
        Where the part came from when it is an outline file (:meth:`planner.cad.Outline.to_dict`: file,
        units, flattening, holes in the part frame, notes and assumptions).
    """

    objects: tuple[Belief, ...]
    goal: Goal = Goal()
    families: tuple[ActionFamily, ...] = ()
    settings: SearchSettings = SearchSettings()
    pusher_start: tuple[float, float] | None = None
    seed: int = 0
    report: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    name: str = ""
    description: str = ""
    units: str = "unit"
    source: str | None = None
    part_outline: Mapping[str, Any] | None = None

    @property
    def part(self):
        """The part's shape (CM at the origin of its frame)."""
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
    try:
        return _build(sc, source)
    except InputError as exc:
        raise (exc.with_source(source) if source and not exc.source else exc) from None


def _build(sc, source) -> PlanQuery:
    shape, symmetry, outline = _part(sc.part, source, sc.units)
    workspace = _workspace(sc.workspace)
    objects = _objects(sc, shape, symmetry, workspace)
    s = sc.search
    settings = SearchSettings(objective=s.objective, workspace=workspace, pusher_radius=float(sc.pusher.radius),
                              limits=SearchLimits(s.max_nodes, float(s.max_time), s.max_depth),
                              transit_time_limit=float(s.transit_time))
    report = {}
    if sc.report is not None:
        for key in ("fence_alignment", "push_aside", "spiral_herding"):
            val = getattr(sc.report, key)
            if val is not None:
                report[key] = dict(val)
    return PlanQuery(
        objects=tuple(objects), goal=_goal(sc.goal, objects, workspace), families=_families(sc.primitives),
        settings=settings, pusher_start=tuple(sc.pusher.start) if sc.pusher.start is not None else None,
        seed=int(sc.seed), report=report, name=sc.name, description=sc.description,
        units=outline["units"] if outline else sc.units, source=source, part_outline=outline)


def _part(spec, source=None, units="unit"):
    """``(shape, symmetry, outline record)``: a Disk, or the polygon moved so that its CM is the origin."""
    if spec.radius is not None:
        return Disk(float(spec.radius)), 1, None
    outline = None
    if spec.outline is not None:  # the outer flattening, the true centroid (planner.cad.outline)
        from .cad.outline import scenario_outline

        outline = scenario_outline(spec, source, units)
        poly, default_cm = as_polygon(outline.polygon, "part.outline"), Point(outline.centroid)
    else:
        poly = as_polygon(spec.polygon, "part.polygon")
        default_cm = poly.centroid
    cm = Point(spec.cm) if spec.cm is not None else default_cm
    if not poly.covers(cm):
        raise InputError("part.cm", f"the centre of mass {list(cm.coords[0])} lies outside the part")
    shape = affinity.translate(poly, -cm.x, -cm.y)
    record = None if outline is None else outline.to_dict((cm.x, cm.y))
    return shape, spec.symmetry if spec.symmetry is not None else detect_symmetry(shape), record


def _workspace(ws_spec) -> Workspace:
    obstacles = tuple(as_polygon(o, f"workspace.obstacles[{i}]") for i, o in enumerate(ws_spec.obstacles))
    bounds = tuple(float(v) for v in ws_spec.bounds) if ws_spec.bounds is not None else None
    belt = None
    if ws_spec.belt is not None:
        L = 1e4 if bounds is None else 4 * max(bounds[2] - bounds[0], bounds[3] - bounds[1])
        strip = box(-L, ws_spec.belt.y - ws_spec.belt.width / 2, L, ws_spec.belt.y + ws_spec.belt.width / 2)
        belt = affinity.rotate(strip, ws_spec.belt.direction, origin=(0, 0))
        if bounds is not None:
            belt = belt.intersection(box(*bounds))
    return Workspace(bounds, obstacles, belt)


def _objects(sc, shape, symmetry: int, workspace: Workspace) -> list[Belief]:
    bounds, obstacles = workspace.bounds, workspace.obstacles
    mu = sc.mu_c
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
    return objects


def _goal_positions(g, objects, bounds):
    """``(region, field)`` of the goal's position part (None: any position)."""
    if g.positions is not None:
        return _region(g.positions, "goal.positions", outer=False), "goal.positions"
    if g.point is not None:
        return _circle(g.point, g.tolerance, outer=False), "goal.point"
    if g.outside is None:
        return None, ""
    lanes = [as_polygon(o, f"goal.outside[{i}]") for i, o in enumerate(g.outside)]
    rad = objects[0].radius
    if bounds is not None:
        outer = box(*bounds)
    else:
        env = shapely.union_all(lanes + [b.occupancy() for b in objects]).envelope
        outer = env.buffer(100 * rad + 100)
    # the whole part must be outside: the CM at least the part's radius away from every lane
    return outer.difference(shapely.union_all(lanes).buffer(rad)), "goal.outside"


def _goal(g, objects, workspace: Workspace) -> Goal:
    bounds, obstacles = workspace.bounds, workspace.obstacles
    goal_pos, gfield = _goal_positions(g, objects, bounds)
    if goal_pos is not None:
        free = None
        if bounds is not None:
            free = box(*bounds)
            if obstacles:
                free = free.difference(shapely.union_all(list(obstacles)))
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
    return Goal(goal_pos, goal_or, unique)


def _families(tables) -> tuple[ActionFamily, ...]:
    if not tables:
        raise InputError("primitives", "no primitive family is allowed; add a [primitives.<family>] table")
    fams = []
    for name, table in tables.items():
        kwargs = convert_params(name, table)
        _check_family_params(name, kwargs)
        fams.append(ActionFamily(name, get_family(name), tuple(kwargs.items())))
    return tuple(fams)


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
    >>> q = load_scenario("scenarios/fence_orient_rectangle.toml")
    >>> q.objects[0].symmetry
    2
    """
    src = str(path)
    sc = read_scenario(src)
    return query_from_scenario(sc, src)
