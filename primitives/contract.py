"""The primitive contract: belief in, guaranteed outcome out.

Every guaranteed primitive (fence push, push-aside, spiral herd, ...) is an
immutable, parameterised value object with one method::

    outcome = primitive.apply(belief)

and a class-level candidate generator that proposes instances for a belief::

    for p in FencePush.candidates(belief, **family_params): ...

The planner composes primitives **only** through this contract, so a new
primitive family needs no change to the search. Besides the required
members (:class:`Primitive`), a family may implement optional hooks; the
planner reads them through the functions below, which supply the defaults:

===========================================  ==========================  ==========================================
hook                                         read by                     default
===========================================  ==========================  ==========================================
``preview(belief)``                          :func:`preview_of`          None: no cheap preview, use ``apply``
``retreat(belief)``                          :func:`retreat_of`          None: no declared safe back-out
``needs_transit``                            :func:`needs_transit`       True (False: the belt, not the pusher,
                                                                         carries the part to the next primitive)
``context(previous)``                        :func:`context_of`          no context
``orientation_map(belief)``                  :func:`orientation_map_of`  None: the orientation outcome is known
                                                                         only through ``preview``/``apply``
``goal_candidates(belief, goal, **params)``  :func:`goal_candidates_of`  no candidates solved for a goal
``explain(failures)``                        :func:`explain_failures`    one line per status and message
===========================================  ==========================  ==========================================

* ``preview(belief)`` returns an ``Outcome`` whose orientations are exactly
  those of ``apply`` and which is cheap; it carries ``detail["preview"] =
  True`` and is never a guarantee: the planner replays every step of a plan
  found on previews with ``apply``. Its positions are either the input's
  (``detail["positions"] = "input"``: the family does not bound them
  cheaply, e.g. a conveyor fence in the belt frame) or a region containing
  the positions ``apply`` returns (``"superset"``).
* ``retreat(belief)``: after the primitive, a straight motion
  ``(unit direction, length)`` along which the pusher body moves away from
  every possible part (the planner still checks it against everything else).
* ``context(previous)`` (a classmethod): extra keyword arguments for
  ``candidates`` that depend on the previous primitive of the plan (of any
  family, or None at the start); conveyor fences alternate sides with it.
* ``orientation_map(belief)``: the primitive's exact **set-valued orientation
  map** for the belief's part and friction interval, as an
  :class:`OrientationMap` (a direction-free map ``base`` and the angle
  ``shift`` of the primitive's frame), or None. ``map.image(A)`` is exactly
  the orientation set ``apply`` returns from orientations ``A`` (None where
  ``apply`` would not be ``OK`` for every position: a push that may not end),
  and it does not depend on the belief's positions. Searches over
  orientation sets alone (:mod:`planner.search.orienting`) compose these
  maps; primitives of one family that share ``base`` differ only by a
  rotation, which lets the search compute a map once and shift it.
* ``goal_candidates(belief, goal, **params)`` (a classmethod): extra
  candidates whose continuous parameters (a travel, a stroke offset, a
  spiral's centre and radius) are solved so that the outcome's positions
  lie in, or move towards, the region ``goal`` (a shapely geometry). The
  planner offers them beside ``candidates`` when the goal has a position part.
* ``explain(failures)`` (a classmethod): given ``(primitive, outcome)`` pairs
  of candidates that failed, lines saying per reason what happened and what
  would help (for the planner's no-plan message).

Frames and units
----------------
Beliefs live in the **world frame** (the table, or the conveyor belt). Lengths
are in the part's own units; angles are radians, counter-clockwise positive.
A part's orientation θ rotates its polygon (given in its own frame, CM at the
origin) counter-clockwise by θ.
"""
from __future__ import annotations

import enum
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from shapely.geometry.base import BaseGeometry

from .arcs import ArcSet
from .errors import InputError
from .geometry import Disk, as_polygon, check_mu

__all__ = [
    "Guarantee",
    "ErrorDirection",
    "Bound",
    "Status",
    "Belief",
    "Outcome",
    "Primitive",
    "part_radius",
    "preview_of",
    "retreat_of",
    "needs_transit",
    "context_of",
    "OrientationMap",
    "orientation_map_of",
    "goal_candidates_of",
    "explain_failures",
]


class Guarantee(str, enum.Enum):
    """How a reported number was obtained."""

    EXACT_NUMERIC = "exact-numeric"
    """Computed numerically from the exact mechanics, with a stated error whose
    direction keeps the bound sound (a maximum is never under-reported)."""
    PAPER_BOUND = "paper-bound"
    """A bound from the paper's construction (e.g. eqs. 11-15). Trusted only
    where tests show it sound; see ``Bound.guaranteed``."""
    APPROXIMATION = "approximation"
    """An approximation (e.g. the tip line, eqs. 7-10, 23). Not a bound."""


class ErrorDirection(str, enum.Enum):
    """Direction of the numerical error of a reported value."""

    CONSERVATIVE = "conservative"  # a max is over-reported / a min under-reported, never the reverse
    EXACT = "exact"                # closed form, rounding only
    UNKNOWN = "unknown"            # either sign possible


@dataclass(frozen=True)
class Bound:
    """A named number with its provenance.

    Attributes
    ----------
    value : float
        The number (``inf`` for an unbounded maximum).
    guarantee : Guarantee
        How it was obtained.
    guaranteed : bool
        True only if the number is a sound bound for every support distribution
        and every friction in the stated range.
    error : float
        Stated magnitude of numerical error (0 for closed forms).
    direction : ErrorDirection
        Which way that error can go.
    note : str
        Free text: equation numbers, regime, signed error against the exact value.
    """

    value: float
    guarantee: Guarantee
    guaranteed: bool
    error: float = 0.0
    direction: ErrorDirection = ErrorDirection.EXACT
    note: str = ""

    def to_dict(self) -> dict:
        v = self.value
        return {
            "value": v if math.isfinite(v) else str(v),
            "guarantee": self.guarantee.value,
            "guaranteed": self.guaranteed,
            "error": self.error,
            "direction": self.direction.value,
            "note": self.note,
        }

    @staticmethod
    def from_dict(d: Mapping) -> Bound:
        v = d["value"]
        v = float(v)
        return Bound(v, Guarantee(d["guarantee"]), bool(d["guaranteed"]), float(d.get("error", 0.0)),
                     ErrorDirection(d.get("direction", "exact")), d.get("note", ""))


class Status(str, enum.Enum):
    """Result status of :meth:`Primitive.apply` (in the spirit of scipy.optimize)."""

    OK = "ok"
    INFEASIBLE = "infeasible"  # the primitive cannot act on this belief (e.g. the path misses it)
    UNBOUNDED = "unbounded"    # no finite guarantee exists (e.g. a COR at infinity is possible)


def part_radius(shape) -> float:
    """Distance from the CM to the farthest point of the part."""
    if isinstance(shape, Disk):
        return shape.radius
    c = np.asarray(shape.exterior.coords)
    return float(np.max(np.hypot(c[:, 0], c[:, 1])))


@dataclass(frozen=True)
class Belief:
    """What is known about one part. Immutable.

    Attributes
    ----------
    shape : shapely Polygon or Disk
        The part in its own frame, **CM at the origin**.
    positions : shapely geometry
        Possible CM positions, world frame (a Point when the position is known).
    orientations : ArcSet
        Possible orientations (radians). Ignored for disks (always full).
    mu_c : (float, float)
        Pusher-part friction interval ``(mu_min, mu_max)``.
    symmetry : int
        Rotational symmetry order of the part (orientations equal modulo 2π/symmetry).

    Examples
    --------
    >>> import shapely
    >>> b = Belief.make(Disk(1.0), shapely.Point(0, 0).buffer(5), mu_c=0.25)
    >>> b.mu_c
    (0.0, 0.25)
    >>> b.is_disk
    True
    """

    shape: Polygon | Disk
    positions: BaseGeometry
    orientations: ArcSet
    mu_c: tuple[float, float]
    symmetry: int = 1

    @staticmethod
    def make(shape, positions, orientations: ArcSet | None = None, mu_c=0.0, symmetry: int = 1) -> Belief:
        """Validating constructor (the dataclass constructor does not validate)."""
        if not isinstance(shape, Disk):
            shape = as_polygon(shape, "part")
            if not shape.covers(shapely.Point(0, 0)):
                raise InputError("part", "the centre of mass (origin of the part frame) lies outside the part")
        if not isinstance(positions, BaseGeometry) or positions.is_empty:
            raise InputError("positions", "must be a non-empty shapely geometry")
        if not positions.is_valid:
            raise InputError("positions", "geometry is not valid")
        if orientations is None or isinstance(shape, Disk):
            orientations = ArcSet.full()
        if orientations.is_empty:
            raise InputError("orientations", "must not be empty")
        return Belief(shape, positions, orientations, check_mu(mu_c), int(symmetry))

    # -------------------------------------------------------------- helpers
    @property
    def is_disk(self) -> bool:
        return isinstance(self.shape, Disk)

    @property
    def radius(self) -> float:
        """Distance from the CM to the part's farthest point (the circumscribed disk's radius)."""
        return part_radius(self.shape)

    def with_(self, **changes) -> Belief:
        """A copy with some fields changed."""
        return replace(self, **changes)

    def occupancy(self) -> BaseGeometry:
        """A world-frame region guaranteed to contain the whole part (not just its CM).

        Uses the circumscribed disk when the orientation is uncertain.
        """
        return self.positions.buffer(self.radius)

    def contained_in(self, goal_positions: BaseGeometry | None, goal_orientations: ArcSet | None = None,
                     tol: float = 1e-9) -> bool:
        """Goal test: positions inside the goal region and orientations inside the goal arcs
        (modulo the part's symmetry)."""
        if goal_positions is not None and not goal_positions.buffer(tol).covers(self.positions):
            return False
        if goal_orientations is not None and not self.is_disk:
            goal = goal_orientations.modulo(2 * math.pi / self.symmetry) if self.symmetry > 1 else goal_orientations
            if not goal.covers(self.orientations, tol=max(tol, 1e-9)):
                return False
        return True

    def covers(self, other: Belief, tol: float = 1e-9) -> bool:
        """Dominance: every state of ``other`` is a state of ``self``."""
        return self.positions.buffer(tol).covers(other.positions) and (
            self.is_disk or self.orientations.covers(other.orientations, tol))


@dataclass(frozen=True)
class Outcome:
    """Result of :meth:`Primitive.apply` (value, status and message, as in scipy.optimize).

    An ``OK`` outcome is a guarantee: its belief contains every reachable final
    state, for every support distribution and every friction in ``belief.mu_c``.
    Whatever a primitive cannot guarantee it reports as ``UNBOUNDED`` or
    ``INFEASIBLE`` with a reason; it never returns an approximate belief as OK.
    Numbers in ``bounds`` that are not guarantees (paper approximations shown
    for comparison) carry ``guaranteed=False``.

    Attributes
    ----------
    status : Status
    message : str
        Why the outcome is infeasible/unbounded, or a short summary.
    belief : Belief or None
        A guaranteed superset of every reachable final state (None unless OK).
    pusher_path : LineString or None
        Commanded pusher (or fence reference point) motion, world frame.
    cost : float
        Pusher travel, in length units.
    bounds : mapping of str to Bound
        Named numbers, e.g. ``max_push_distance``.
    swept_region : shapely geometry or None
        A world-frame region guaranteed to contain the part during the whole
        primitive (for collision checks by the planner).
    pusher_swept : shapely geometry or None
        Region swept by the pusher or fence body.
    detail : mapping
        Primitive-specific extras (JSON-serialisable), e.g. the offending band.
    pusher_body : (geometry, geometry) or None
        The pusher's body (world frame) where ``pusher_path`` starts and where it ends,
        for pushers larger than the query's pusher disk (a fence: its front segment);
        ``None`` for a point pusher (the pusher disk at the path's ends). The planner's
        transits carry it (:mod:`planner.search`).
    """

    status: Status
    message: str = ""
    belief: Belief | None = None
    pusher_path: LineString | None = None
    cost: float = 0.0
    bounds: Mapping[str, Bound] = field(default_factory=dict)
    swept_region: BaseGeometry | None = None
    pusher_swept: BaseGeometry | None = None
    detail: Mapping[str, Any] = field(default_factory=dict)
    pusher_body: tuple[BaseGeometry, BaseGeometry] | None = None

    @property
    def success(self) -> bool:
        return self.status is Status.OK

    @staticmethod
    def fail(status: Status, message: str, **detail) -> Outcome:
        return Outcome(status=status, message=message, detail=detail)


@runtime_checkable
class Primitive(Protocol):
    """The contract every guaranteed primitive implements.

    A primitive is a frozen dataclass whose fields are its parameters. The
    class attribute ``family`` names the primitive family (``"fence_push"``,
    ``"push_aside"``, ``"spiral_herd"``, ...).
    """

    family: ClassVar[str]

    def apply(self, belief: Belief) -> Outcome:
        """Return the guaranteed outcome of executing this primitive on ``belief``."""
        ...

    def params(self) -> dict:
        """JSON-serialisable parameters (enough to rebuild the primitive)."""
        ...

    @classmethod
    def candidates(cls, belief: Belief, **family_params) -> Iterable[Primitive]:
        """Candidate instances for ``belief``, from the family's parameter ranges."""
        ...


def preview_of(primitive, belief: Belief) -> Outcome | None:
    """The primitive's cheap preview of ``belief``'s outcome, or None (see the module docstring)."""
    hook = getattr(primitive, "preview", None)
    return None if hook is None else hook(belief)


def retreat_of(primitive, belief: Belief) -> tuple[tuple[float, float], float] | None:
    """The safe straight back-out ``(unit direction, length)`` after the primitive, or None."""
    hook = getattr(primitive, "retreat", None)
    return None if hook is None else hook(belief)


def needs_transit(primitive, outcome: Outcome | None = None) -> bool:
    """Whether the pusher must move to the primitive's start: not when the primitive says so
    (``needs_transit`` false) or when its outcome has no pusher path."""
    if not getattr(primitive, "needs_transit", True):
        return False
    return not (outcome is not None and outcome.pusher_path is None)


def context_of(cls, previous) -> dict[str, Any] | None:
    """The extra ``candidates`` keywords family ``cls`` derives from the ``previous`` primitive
    (None when the family keeps no context)."""
    hook = getattr(cls, "context", None)
    return None if hook is None else dict(hook(previous))


@dataclass(frozen=True, eq=False)
class OrientationMap:
    """A primitive's exact set-valued orientation map (the ``orientation_map`` hook).

    Attributes
    ----------
    base : object
        The map in the primitive's own frame, independent of its direction: ``base.image(A)``
        returns the orientation set reached from the orientations ``A`` (an :class:`ArcSet` in
        that frame), or None when the primitive may not end for some start in ``A``. Primitives
        that share ``base`` (one part, fence angle and friction interval; any direction) differ
        only by ``shift``. A base may also offer ``pointwise()`` (see
        :func:`primitives.fence.preview.FenceFrameMap.pointwise`) for vectorised evaluation on
        finite orientation sets.
    shift : float
        Radians: world orientation θ is ``θ - shift`` in the base's frame.
    weight : float
        Relative cost of the primitive, for choosing between equally short plans (smaller first;
        default 0): a fence says how far it travels per unit advance of its front, ``1/sin α``.

    Examples
    --------
    >>> class Halve:
    ...     def image(self, a):
    ...         return ArcSet(tuple((s, m / 2) for s, m in a.arcs))
    >>> m = OrientationMap(Halve(), 1.0)
    >>> [round(x, 9) for x in m.image(ArcSet(((1.0, 0.5),))).arcs[0]]
    [1.0, 0.25]
    """

    base: Any
    shift: float
    weight: float = 0.0

    def image(self, orientations: ArcSet) -> ArcSet | None:
        """World orientations reached from ``orientations`` (world frame), or None."""
        img = self.base.image(orientations.shift(-self.shift))
        return None if img is None else img.shift(self.shift)


def orientation_map_of(primitive, belief: Belief) -> OrientationMap | None:
    """The primitive's :class:`OrientationMap` for ``belief``'s part and friction, or None (no hook,
    or the family has none for this belief, e.g. a disk)."""
    hook = getattr(primitive, "orientation_map", None)
    return None if hook is None else hook(belief)


def goal_candidates_of(cls, belief: Belief, goal: BaseGeometry, params: Mapping[str, Any]) -> list:
    """Family ``cls``'s candidates solved for the goal region ``goal`` (empty without the hook)."""
    hook = getattr(cls, "goal_candidates", None)
    return [] if hook is None else list(hook(belief, goal, **dict(params)))


def explain_failures(cls, failures) -> list[str]:
    """Lines explaining why candidates of family ``cls`` failed: the family's ``explain`` hook, else
    one line per status and message with its count.

    Examples
    --------
    >>> explain_failures(object, [(None, Outcome.fail(Status.UNBOUNDED, "may not end"))] * 2)
    ['2 unbounded: may not end']
    """
    failures = list(failures)
    hook = getattr(cls, "explain", None)
    if hook is not None:
        lines = list(hook(failures))
        if lines:
            return lines
    groups: dict[tuple[str, str], int] = {}
    for _, out in failures:
        k = (getattr(out.status, "value", str(out.status)), out.message)
        groups[k] = groups.get(k, 0) + 1
    return [f"{n} {st}: {msg}" if msg else f"{n} {st}" for (st, msg), n in groups.items()]
