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
from primitives.geometry import Disk, as_polygon, check_symmetry, symmetry_defect
from primitives.geometry import detect_symmetry as _detect_symmetry

from .families import FAMILIES, convert_params, get_family
from .params import check_family_table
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
    notes : tuple of str
        Facts found while checking the scenario that a reader should know (how the part's
        symmetry was established, a near symmetry that was not accepted).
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
    notes: tuple[str, ...] = ()
    part_outline: Mapping[str, Any] | None = None

    @property
    def part(self):
        """The part's shape (CM at the origin of its frame)."""
        return self.objects[0].shape

    @property
    def mu_c(self) -> tuple[float, float]:
        return self.objects[0].mu_c


def detect_symmetry(poly: Polygon, tol: float | None = None) -> int:
    """Rotational symmetry order of ``poly`` about the origin (its CM), within a relative tolerance.

    The largest ``k`` (at most :data:`primitives.geometry.MAX_SYMMETRY`) such that the outline
    rotated by ``2π/k`` lies within ``tol`` (default
    :data:`primitives.geometry.SYMMETRY_TOLERANCE`) of the part's radius of itself; see
    :func:`primitives.geometry.detect_symmetry`, which also reports a near miss. A declared
    symmetry is checked with the same tolerance (:func:`primitives.geometry.check_symmetry`).

    Examples
    --------
    >>> detect_symmetry(box(-2, -1, 2, 1)), detect_symmetry(box(-1, -1, 1, 1))
    (2, 4)
    >>> hexagon = Polygon([(1, 0), (0.5, 0.866), (-0.5, 0.866), (-1, 0), (-0.5, -0.866), (0.5, -0.866)])
    >>> detect_symmetry(hexagon)  # vertices rounded to 3 decimals
    6
    """
    return _detect_symmetry(poly)[0] if tol is None else _detect_symmetry(poly, tol)[0]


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
    for i, (a, b) in enumerate(value):
        if b < a:
            raise InputError(f"{field}[{i}]", f"arc end {b:g}° precedes its start {a:g}° (arcs run counter-clockwise "
                                              f"from start to end; write [{a:g}, {b + 360:g}] to wrap past 360°)")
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
    shape, symmetry, outline, notes = _part(sc.part, source, sc.units)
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
                report[key] = val.model_dump(exclude_unset=True) if hasattr(val, "model_dump") else dict(val)
    return PlanQuery(
        objects=tuple(objects), goal=_goal(sc.goal, objects, workspace),
        families=_families(sc.primitives, workspace), settings=settings,
        pusher_start=tuple(sc.pusher.start) if sc.pusher.start is not None else None,
        seed=int(sc.seed), report=report, name=sc.name, description=sc.description,
        units=outline["units"] if outline else sc.units, source=source, part_outline=outline, notes=tuple(notes))


def _part(spec, source=None, units="unit"):
    """``(shape, symmetry, outline record, notes)``: a Disk, or the polygon moved so that its CM is the origin.

    A declared symmetry is verified (:func:`primitives.geometry.check_symmetry`), never trusted;
    otherwise it is detected with the same tolerance, and a near miss is noted.
    """
    if spec.radius is not None:
        return Disk(float(spec.radius)), 1, None, []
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
    if spec.cm is not None and not poly.contains(cm):
        raise InputError("part.cm", f"the centre of mass {list(cm.coords[0])} lies on the part's outline; "
                                    "it must lie inside")
    shape = affinity.translate(poly, -cm.x, -cm.y)
    record = None if outline is None else outline.to_dict((cm.x, cm.y))
    u = units if units and units != "unit" else ""
    if spec.symmetry is not None:
        c = check_symmetry(shape, spec.symmetry, "part.symmetry", units=u)
        return shape, int(spec.symmetry), record, _approximate(shape, c, u)
    order, miss = _detect_symmetry(shape)
    notes = _approximate(shape, symmetry_defect(shape, order), u) if order > 1 else []
    if miss is not None:
        as_ = f"{order}-fold symmetric" if order > 1 else "having no rotational symmetry"
        notes.append(f"the part is treated as {as_}, not {miss.order}-fold: {miss.describe(u)}")
    return shape, order, record, notes


def _approximate(shape, c, units: str) -> list[str]:
    """A note when an accepted symmetry is not exact (rounded vertices, say): the guarantee holds up to it.

    The vertices rotated by 360°/k, measured exactly against the outline, give a lower bound on the
    outline's displacement; the sampled check (``c``) gives the upper bound."""
    if c.order <= 1:
        return []
    pts = np.asarray(shape.exterior.coords)[:-1]
    low = 0.0
    for th in (2 * math.pi / c.order, -2 * math.pi / c.order):
        rot = shapely.points(pts @ np.array([[math.cos(th), math.sin(th)], [-math.sin(th), math.cos(th)]]))
        low = max(low, float(np.max(shapely.distance(rot, shape.exterior))))
    if low <= 1e-9 * c.size:
        return []
    u = f" {units}" if units else ""
    return [f"the part is treated as {c.order}-fold symmetric within the tolerance: rotated by {360 / c.order:.4g}° "
            f"about its centre of mass its outline moves by {low:.2g} to {c.defect:.2g}{u} (at most "
            f"{100 * c.relative:.2g}% of its radius; accepted up to {100 * c.tolerance:.2g}%), so orientations "
            f"{360 / c.order:.4g}° apart count as the same"]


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


def _families(tables, workspace: Workspace | None = None) -> tuple[ActionFamily, ...]:
    if not tables:
        raise InputError("primitives", "no primitive family is allowed; add a [primitives.<family>] table")
    fams = []
    for name, table in tables.items():
        table = check_family_table(name, table)
        _check_points_in_bounds(name, table, workspace)
        kwargs = convert_params(name, table)
        _check_family_params(name, kwargs)
        fams.append(ActionFamily(name, get_family(name), tuple(kwargs.items())))
    return tuple(fams)


def _check_points_in_bounds(name: str, table: Mapping[str, Any], workspace: Workspace | None) -> None:
    """A family's points (a spiral's centre, a stroke's start) must lie inside the workspace bounds."""
    spec = FAMILIES.get(name)
    if spec is None or workspace is None or workspace.bounds is None:
        return
    x0, y0, x1, y1 = workspace.bounds
    for key in sorted(spec.point_params & set(table)):
        v = table[key]
        pts = v if v and isinstance(v[0], (list, tuple)) else [v]
        for i, p in enumerate(pts):
            if len(p) == 2 and not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
                where = key if pts is not v else f"{key}[{i}]"
                raise InputError(f"primitives.{name}.{where}",
                                 f"{list(p)} lies outside the workspace bounds {list(workspace.bounds)}")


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
