"""The transit *problem*: where the pusher may move freely across the table.

Between guaranteed pushing primitives the pusher travels without touching
anything. This module describes that motion problem the way OMPL does, as a
state space with bounds and a validity test, kept apart from the planner that
solves it (:mod:`planner.transit`).

State and free space
--------------------
The state is the pusher's reference point ``(x, y)`` in the **world frame**.
The pusher is a disk of radius ``r = pusher_radius``. A state is *free* when

* it lies in the workspace box shrunk by ``r`` (closed), and
* its distance to the *blocked set* ``B = obstacles ∪ keep_out`` exceeds
  ``r + tol``.

``keep_out`` is the part's current belief occupancy, already inflated by the
part radius by the caller; the pusher radius is added here. ``tol`` is a
padding in the safe direction for floating-point error (see
:attr:`TransitProblem.tolerance`).

A straight segment is free when both end points are in the shrunk box (the box
is convex) and the segment's distance to ``B`` exceeds ``r + tol``. The
distance is computed exactly by GEOS (segment-to-segment distances, no
sampling), so this is equivalent to "the segment buffered by ``r`` is disjoint
from ``B``" without the polygonal approximation error of a buffer. This exact
test is what OMPL's motion validator calls (:meth:`TransitProblem.space_information`),
so no planner edge can clip a corner between two sampled points.

Two polygonal approximations of the forbidden region are precomputed once
(``unary_union`` + ``buffer``) and prepared:

* :attr:`TransitProblem.forbidden_inner` lies inside the true forbidden region
  (buffer vertices lie on the circle of radius slightly below ``r``, chords
  cut inside). A point inside it is certainly not free; it is used as a fast
  vectorised ``shapely.contains_xy`` reject and to *prove* that two points lie
  in different connected components of the free space.
* :attr:`TransitProblem.forbidden` contains the true forbidden region (buffer
  radius ``r / cos(pi / (4 quad_segs))`` so the chords stay outside the
  circle of radius ``r``); for drawing and for callers wanting a conservative
  vectorised test.

References
----------
.. [1] I. A. Sucan, M. Moll, L. E. Kavraki, "The Open Motion Planning
   Library", IEEE Robotics & Automation Magazine 19(4), 2012.
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box
from shapely.geometry.base import BaseGeometry
from shapely.validation import explain_validity

from primitives.errors import InputError
from primitives.geometry import as_polygon, check_finite, check_point

__all__ = ["TransitProblem"]

#: Segments per quarter circle of the precomputed buffers.
QUAD_SEGS = 16
#: Relative shrink of the inner buffer radius (keeps it strictly inside the true one).
_INNER_SHRINK = 1e-6


@dataclass(frozen=True, eq=True)
class TransitProblem:
    """Free motion of a disk-shaped pusher among polygonal obstacles (immutable).

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
        The workspace box (world frame). The pusher disk must stay inside it,
        so its reference point stays in the box shrunk by ``pusher_radius``.
    obstacles : sequence of Polygon or (n, 2) vertex arrays
        Fixed obstacles (fences, walls). Each must be a simple polygon.
    keep_out : shapely geometry, optional
        Region the pusher must not touch, typically the part's belief
        occupancy already inflated by the part radius. Any valid geometry.
    pusher_radius : float, default 0
        Radius of the pusher disk (``>= 0``). A point pusher has radius 0.

    Raises
    ------
    InputError
        For non-finite or empty bounds, a non-simple obstacle, an invalid
        ``keep_out``, a negative radius, or a radius too large for the box.

    Notes
    -----
    The OMPL :class:`ompl.base.SpaceInformation` is built lazily on first use
    and cached on the instance; it is not meant to be shared between threads.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> p = TransitProblem(bounds=(0, 0, 10, 10), obstacles=(box(4, 0, 6, 8),), pusher_radius=0.5)
    >>> bool(p.is_valid_xy(1.0, 1.0)), bool(p.is_valid_xy(3.8, 1.0))
    (True, False)
    >>> bool(p.segment_valid((1, 9), (9, 9))), bool(p.segment_valid((1, 1), (9, 1)))
    (True, False)
    """

    bounds: tuple[float, float, float, float]
    obstacles: tuple[Polygon, ...] = ()
    keep_out: BaseGeometry | None = None
    pusher_radius: float = 0.0
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self):
        try:
            b = tuple(self.bounds)
        except TypeError:
            raise InputError("bounds", f"must be (xmin, ymin, xmax, ymax), got {self.bounds!r}") from None
        if len(b) != 4:
            raise InputError("bounds", f"must have 4 numbers (xmin, ymin, xmax, ymax), got {len(b)}")
        names = ("xmin", "ymin", "xmax", "ymax")
        b = tuple(check_finite(v, f"bounds.{n}") for v, n in zip(b, names))
        if not (b[0] < b[2] and b[1] < b[3]):
            raise InputError("bounds", f"need xmin < xmax and ymin < ymax, got {b}")
        r = check_finite(self.pusher_radius, "pusher_radius")
        if r < 0.0:
            raise InputError("pusher_radius", f"must be non-negative, got {r}")
        if 2.0 * r >= min(b[2] - b[0], b[3] - b[1]):
            raise InputError("pusher_radius", f"pusher of radius {r} does not fit in the workspace {b}")
        obstacles = self.obstacles
        if isinstance(obstacles, (Polygon, BaseGeometry)):
            obstacles = (obstacles,)
        try:
            obstacles = tuple(obstacles)
        except TypeError:
            raise InputError("obstacles", "must be a sequence of polygons") from None
        obstacles = tuple(as_polygon(o, f"obstacles[{i}]") for i, o in enumerate(obstacles))
        keep_out = self.keep_out
        if keep_out is not None:
            if not isinstance(keep_out, BaseGeometry):
                raise InputError("keep_out", f"must be a shapely geometry or None, got {type(keep_out).__name__}")
            if keep_out.is_empty:
                keep_out = None
            elif not keep_out.is_valid:
                raise InputError("keep_out", f"geometry is invalid ({explain_validity(keep_out)})")
            elif not np.all(np.isfinite(shapely.get_coordinates(keep_out))):
                raise InputError("keep_out", "geometry has non-finite coordinates")
        object.__setattr__(self, "bounds", b)
        object.__setattr__(self, "obstacles", obstacles)
        object.__setattr__(self, "keep_out", keep_out)
        object.__setattr__(self, "pusher_radius", r)

    # Pickling keeps only the defining fields: the prepared geometries and the
    # OMPL objects are caches, rebuilt lazily on the other side.
    _FIELDS = ("bounds", "obstacles", "keep_out", "pusher_radius")

    def __getstate__(self):
        return {k: self.__dict__[k] for k in self._FIELDS}

    def __setstate__(self, state):
        for k in self._FIELDS:
            object.__setattr__(self, k, state[k])
        object.__setattr__(self, "_cache", {})

    # ------------------------------------------------------------------ geometry
    @property
    def free_bounds(self) -> tuple[float, float, float, float]:
        """The box the pusher's reference point must stay in (``bounds`` shrunk by the radius)."""
        r = self.pusher_radius
        x0, y0, x1, y1 = self.bounds
        return (x0 + r, y0 + r, x1 - r, y1 - r)

    @property
    def tolerance(self) -> float:
        """Clearance padding in the safe direction: ``1e-9 * max(1, |coordinates|)``.

        GEOS distances are accurate to a few ulps of the coordinates; a state or
        segment is declared free only if its clearance exceeds
        ``pusher_radius + tolerance``.
        """
        return 1e-9 * max(1.0, max(abs(v) for v in self.bounds))

    @cached_property
    def blocked(self) -> BaseGeometry | None:
        """``unary_union(obstacles + keep_out)`` (exact, not inflated), prepared; ``None`` if empty."""
        parts = list(self.obstacles) + ([self.keep_out] if self.keep_out is not None else [])
        if not parts:
            return None
        u = shapely.unary_union(parts)
        shapely.prepare(u)
        return u

    def _buffered(self, radius: float) -> BaseGeometry | None:
        if self.blocked is None:
            return None
        g = self.blocked.buffer(radius, quad_segs=QUAD_SEGS) if radius > 0 else shapely.unary_union(
            [self.blocked])
        shapely.prepare(g)
        return g

    @cached_property
    def forbidden_inner(self) -> BaseGeometry | None:
        """An inner approximation of the forbidden set (inside the true one), prepared."""
        return self._buffered(self.pusher_radius * (1.0 - _INNER_SHRINK))

    @cached_property
    def forbidden(self) -> BaseGeometry | None:
        """An outer approximation of the forbidden set (contains the true one), prepared."""
        r = self.pusher_radius
        if r == 0.0:
            return self._buffered(0.0)
        return self._buffered((r + self.tolerance) / math.cos(math.pi / (4 * QUAD_SEGS)) * (1 + 1e-9))

    @cached_property
    def _free_components(self):
        """Connected components of ``free box - forbidden_inner`` (a superset of the free space)."""
        region = box(*self.free_bounds)
        if self.forbidden_inner is not None:
            region = region.difference(self.forbidden_inner)
        parts = shapely.get_parts(region)
        parts = parts[~shapely.is_empty(parts)] if len(parts) else parts
        for p in parts:
            shapely.prepare(p)
        return parts

    # ------------------------------------------------------------------ exact tests
    def in_box_xy(self, x, y):
        """Vectorised: is the reference point inside the shrunk box (closed)?"""
        x0, y0, x1, y1 = self.free_bounds
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        return (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)

    def is_valid_xy(self, x, y):
        """Vectorised exact state validity (see the module docstring). Returns a bool array."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        ok = self.in_box_xy(x, y) & np.isfinite(x) & np.isfinite(y)
        if self.blocked is None:
            return ok
        inner = self.forbidden_inner
        if inner is not None and not inner.is_empty:
            ok = ok & ~shapely.contains_xy(inner, x, y)  # certainly forbidden: fast reject
        if np.any(ok):
            pts = shapely.points(x, y)
            exact = ~shapely.dwithin(self.blocked, pts, self.pusher_radius + self.tolerance)
            ok = ok & exact
        return ok

    def segments_valid(self, p, q):
        """Vectorised exact segment validity for segments ``p[i] -> q[i]`` ((n, 2) arrays).

        A segment is valid iff both end points are in the shrunk box and its
        GEOS distance to :attr:`blocked` exceeds ``pusher_radius + tolerance``.
        """
        p = np.atleast_2d(np.asarray(p, dtype=float))
        q = np.atleast_2d(np.asarray(q, dtype=float))
        ok = (self.in_box_xy(p[:, 0], p[:, 1]) & self.in_box_xy(q[:, 0], q[:, 1])
              & np.all(np.isfinite(p), axis=1) & np.all(np.isfinite(q), axis=1))
        if self.blocked is None or not np.any(ok):
            return ok
        # A zero-length segment is tested as a point: GEOS's prepared dwithin answers
        # False for a degenerate LineString lying near (not inside) a polygon
        # (seen with shapely 2.2.0 / GEOS 3.14.1), which would be unsound.
        degenerate = np.all(p == q, axis=1)
        geoms = shapely.points(p)
        moving = ~degenerate
        if np.any(moving):
            geoms[moving] = shapely.linestrings(np.stack([p[moving], q[moving]], axis=1))
        return ok & ~shapely.dwithin(self.blocked, geoms, self.pusher_radius + self.tolerance)

    def segment_valid(self, p, q) -> bool:
        """Exact validity of the single segment ``p -> q`` (same test as :meth:`segments_valid`)."""
        return self._segment_free(float(p[0]), float(p[1]), float(q[0]), float(q[1]))

    # Scalar fast paths for OMPL's callbacks (they hold the GIL: keep them cheap).
    # They implement exactly the tests of is_valid_xy / segments_valid.
    @cached_property
    def _scalar(self):
        x0, y0, x1, y1 = self.free_bounds
        inner = self.forbidden_inner
        if inner is not None and inner.is_empty:
            inner = None
        return x0, y0, x1, y1, self.blocked, inner, self.pusher_radius + self.tolerance

    def _state_free(self, x: float, y: float) -> bool:
        x0, y0, x1, y1, blocked, inner, clear = self._scalar
        if not (x0 <= x <= x1 and y0 <= y <= y1):  # also False for NaN
            return False
        if blocked is None:
            return True
        if inner is not None and shapely.contains_xy(inner, x, y):
            return False
        return not shapely.dwithin(blocked, shapely.Point(x, y), clear)

    def _segment_free(self, ax: float, ay: float, bx: float, by: float) -> bool:
        x0, y0, x1, y1, blocked, _, clear = self._scalar
        if not (x0 <= ax <= x1 and y0 <= ay <= y1 and x0 <= bx <= x1 and y0 <= by <= y1):
            return False
        if blocked is None:
            return True
        if ax == bx and ay == by:  # degenerate segment: test the point (see segments_valid)
            return not shapely.dwithin(blocked, shapely.Point(ax, ay), clear)
        return not shapely.dwithin(blocked, shapely.LineString([(ax, ay), (bx, by)]), clear)

    def path_valid(self, path) -> bool:
        """Every segment of ``path`` (LineString or (n, 2) coordinates) is exactly valid."""
        c = np.asarray(path.coords if isinstance(path, LineString) else path, dtype=float)
        if c.ndim != 2 or c.shape[0] < 1:
            return False
        if c.shape[0] == 1:
            return bool(self.is_valid_xy(c[0, 0], c[0, 1]))
        return bool(np.all(self.segments_valid(c[:-1], c[1:])))

    def clearance(self, x, y):
        """Vectorised distance from the pusher's *disk* to the blocked set (``inf`` if none)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if self.blocked is None:
            return np.full(np.broadcast(x, y).shape, np.inf)
        return shapely.distance(self.blocked, shapely.points(x, y)) - self.pusher_radius

    def why_invalid(self, point, name: str = "point") -> str | None:
        """A human-readable reason why ``point`` is not a free state, or ``None`` if it is."""
        p = check_point(point, name)
        if bool(self.is_valid_xy(p[0], p[1])):
            return None
        r = self.pusher_radius
        fb = tuple(round(v, 12) for v in self.free_bounds)
        where = f"{name} ({p[0]:g}, {p[1]:g})"
        if not bool(self.in_box_xy(p[0], p[1])):
            return (f"{where} is outside the workspace bounds {self.bounds} shrunk by the pusher "
                    f"radius {r:g} (allowed box {fb})")
        pt = shapely.Point(p)
        for i, o in enumerate(self.obstacles):
            d = o.distance(pt)
            if d <= r + self.tolerance:
                inside = "is inside" if d == 0.0 else f"is {d:g} from"
                return f"{where} {inside} obstacles[{i}] (pusher radius {r:g})"
        d = self.keep_out.distance(pt) if self.keep_out is not None else math.inf
        inside = "is inside" if d == 0.0 else f"is {d:g} from"
        return f"{where} {inside} keep_out (pusher radius {r:g})"

    def proved_disconnected(self, start, goal) -> bool:
        """``True`` only if ``start`` and ``goal`` provably lie in different free components.

        The components are those of the shrunk box minus :attr:`forbidden_inner`,
        a superset of the free space; two free points in different components of
        a superset cannot be joined by a free path. ``False`` means "not proved",
        not "connected".
        """
        comps = self._free_components
        if len(comps) <= 1:
            return False
        a = shapely.intersects(comps, shapely.Point(start))
        b = shapely.intersects(comps, shapely.Point(goal))
        if not a.any() or not b.any():
            return False  # a free point outside the superset would be a rounding artefact
        return not bool(np.any(a & b))

    # ------------------------------------------------------------------ OMPL
    def space_information(self):
        """The OMPL ``SpaceInformation`` for this problem (built once, then cached).

        ``RealVectorStateSpace(2)`` bounded by :attr:`free_bounds`; the state
        validity checker is :meth:`is_valid_xy` and the motion validator is the
        exact :meth:`segment_valid` (an :class:`ompl.base.MotionValidator`
        subclass), so the resolution-based ``DiscreteMotionValidator`` is not
        used at all.
        """
        si = self._cache.get("si")
        if si is None:
            si = _build_space_information(self)
            self._cache["si"] = si
        return si


def _build_space_information(problem: TransitProblem):
    from ompl import base as ob

    space = ob.RealVectorStateSpace(2)
    x0, y0, x1, y1 = problem.free_bounds
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, x0)
    bounds.setHigh(0, x1)
    bounds.setLow(1, y0)
    bounds.setHigh(1, y1)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    # The callbacks hold the problem weakly: the problem owns the cached
    # SpaceInformation, and a strong reference back would be a cycle through
    # C++ that Python's garbage collector cannot see. A dead reference makes
    # every state and motion invalid (the safe answer).
    ref = weakref.ref(problem)

    def state_valid(state) -> bool:
        prob = ref()
        try:
            return prob is not None and prob._state_free(state[0], state[1])
        except Exception:  # never let an exception cross into C++
            return False

    si.setStateValidityChecker(state_valid)
    si.setMotionValidator(_exact_motion_validator(ob, si, ref))
    si.setup()
    return si


def _exact_motion_validator(ob, si, ref):
    class ExactMotionValidator(ob.MotionValidator):
        """OMPL motion validator that tests the whole segment exactly (no resolution)."""

        def checkMotion(self, s1, s2, *last_valid):  # noqa: N802 (OMPL's name)
            prob = ref()
            try:
                return prob is not None and prob._segment_free(s1[0], s1[1], s2[0], s2[1])
            except Exception:
                return False

    return ExactMotionValidator(si)
