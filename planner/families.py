"""Registry of primitive families the planner may compose.

A *family* is a class implementing :class:`primitives.contract.Primitive`:
a frozen dataclass with ``family``, ``apply(belief)``, ``params()`` and the
classmethod ``candidates(belief, **family_params)``. The search only ever
talks to a family through that contract, so adding a family is one entry in
:data:`FAMILIES` (or one call to :func:`register_family`).

Each entry is a :class:`FamilySpec`:

* ``target`` — ``"module:ClassName"``, imported lazily the first time the
  family is used (so ``sensorless validate`` does not import mechanics);
* ``angle_params`` — the ``[primitives.<family>]`` keys whose values are given
  in **degrees** in scenario files; they are converted to radians (scalars or
  lists, elementwise) before being passed to ``candidates``;
* ``point_params`` — keys whose values are points ``[x, y]`` (lists of points
  are accepted too); they are checked finite;
* ``geometry_params`` — keys whose values are polygons (lists of vertices);
  they are converted to shapely Polygons.

Transit
-------
Between two primitives the pusher moves freely (``planner.transit``). A
primitive says it needs **no transit** (a conveyor fence: the belt, not the
pusher, carries the part from one fence to the next) by either of

* a false ``transit`` attribute (class attribute or field),
* a registry predicate ``FamilySpec.transit(primitive)`` returning False
  (``fence_push``: conveyor fences, those with a ``side``), or
* an outcome whose ``pusher_path`` is ``None``.

Family state
------------
Some families' candidates depend on the previous step (conveyor fences
alternate sides). ``FamilySpec.context(previous_primitive)`` returns extra
keyword arguments for ``candidates`` (``fence_push``: ``last_side``); the
search keeps them in the node's state, so beliefs reached with different
contexts are not merged.

Such a step costs only its own ``Outcome.cost`` and leaves the pusher where
it was.

Examples
--------
>>> spec = FAMILIES["fence_push"]
>>> spec.target
'planner.families:ConveyorFencePush'
>>> convert_params("fence_push", {"angles": [90.0]})["angles"]  # degrees -> radians
[1.5707963267948966]
"""
from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from primitives.errors import InputError

__all__ = ["FamilySpec", "FAMILIES", "register_family", "get_family", "convert_params", "needs_transit"]


@dataclass(frozen=True)
class FamilySpec:
    """How to find a family's class and how to convert its scenario parameters."""

    name: str
    target: Any  # "module:Class" or the class itself
    angle_params: frozenset[str] = frozenset()
    point_params: frozenset[str] = frozenset()
    geometry_params: frozenset[str] = frozenset()
    description: str = ""
    context: Callable[[Any], dict[str, Any]] | None = None
    transit: Callable[[Any], bool] | None = None
    preview: Callable[[Any, Any], Any] | None = None
    retreat: Callable[[Any, Any], Any] | None = None

    def load(self):
        """Import and return the family's class."""
        if not isinstance(self.target, str):
            return self.target
        mod, _, cls = self.target.partition(":")
        try:
            module = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name and mod.startswith(exc.name):
                raise InputError(f"primitives.{self.name}",
                                 f"primitive family {self.name!r} is not available in this build ({mod} missing)") from None
            raise
        try:
            return getattr(module, cls)
        except AttributeError:
            raise InputError(f"primitives.{self.name}",
                             f"primitive family {self.name!r} is not available ({self.target} missing)") from None


def _fence_context(previous) -> dict[str, Any]:
    """Conveyor fences alternate sides: tell ``candidates`` the side of the previous fence."""
    side = getattr(previous, "side", None) if getattr(previous, "family", None) == "fence_push" else None
    return {"last_side": side}


def _fence_retreat(primitive, belief):
    """After a fence push every part lies ahead of the fence's front line (``n̂·x ≥ h_final``),
    and the fence's motion ``d`` has ``d·n̂ = sin α > 0``: backing the fence out along ``−d`` by
    ``(R + ε)/sin α`` (``R`` the part's circumradius) moves it away from every part. The belief's
    occupancy (positions × orientations, unpaired) may straddle the front line; this is the
    physical fact that lets the pusher leave."""
    import math

    d = float(primitive.direction)
    s = math.sin(float(primitive.angle))
    if s <= 1e-9:
        return None
    return (-math.cos(d), -math.sin(d)), belief.radius / s


def _fence_transit(primitive) -> bool:
    """A conveyor fence (``side`` set) needs no pusher transit: the belt carries the part."""
    return getattr(primitive, "side", None) is None


FAMILIES: dict[str, FamilySpec] = {
    "fence_push": FamilySpec(
        "fence_push", "planner.families:ConveyorFencePush",
        angle_params=frozenset({"angles", "directions", "fence_angles", "exclude_equilibria"}),
        description="a straight fence (conveyor or table) aligns an edge of the part (section 4)",
        context=_fence_context, transit=_fence_transit, preview=lambda p, b: fence_preview(p, b),
        retreat=_fence_retreat),
    "push_aside": FamilySpec(
        "push_aside", "primitives.disk.push_aside:PushAside",
        angle_params=frozenset({"directions", "direction"}),
        point_params=frozenset({"starts", "start"}),
        geometry_params=frozenset({"corridor"}),
        description="a point pusher moving along a line pushes a disk aside (section 5)"),
    "spiral_herd": FamilySpec(
        "spiral_herd", "primitives.disk.herding:SpiralHerd",
        point_params=frozenset({"center", "centers", "goal"}),
        description="a point pusher spirals in and herds a disk towards the centre (section 6)"),
}


def register_family(spec: FamilySpec) -> None:
    """Add (or replace) a family in the registry."""
    FAMILIES[spec.name] = spec


def get_family(name: str):
    """The class of family ``name`` (imported lazily).

    Raises
    ------
    InputError
        If ``name`` is not registered or its module is missing.
    """
    spec = FAMILIES.get(name)
    if spec is None:
        raise InputError(f"primitives.{name}", f"unknown primitive family; known: {sorted(FAMILIES)}")
    return spec.load()


def _deg(value, field: str):
    if isinstance(value, (list, tuple)):
        return [_deg(v, f"{field}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, f"must be an angle in degrees (a number), got {value!r}")
    if not math.isfinite(value):
        raise InputError(field, f"must be finite, got {value}")
    return math.radians(float(value))


def _point(value, field: str):
    from primitives.geometry import check_point

    if isinstance(value, (list, tuple)) and value and isinstance(value[0], (list, tuple)):
        return [tuple(check_point(v, f"{field}[{i}]").tolist()) for i, v in enumerate(value)]
    return tuple(check_point(value, field).tolist())


def _geometry(value, field: str):
    from primitives.geometry import as_polygon

    if hasattr(value, "geom_type"):
        return value
    return as_polygon(value, field)


def convert_params(name: str, params: Mapping[str, Any]) -> dict[str, Any]:
    """Convert a scenario's ``[primitives.<name>]`` table to ``candidates`` keyword arguments.

    Degrees become radians for the family's ``angle_params``; points and
    polygons are validated. Other values pass through unchanged (the family's
    own ``candidates`` validates them).

    Raises
    ------
    InputError
        Naming ``primitives.<name>.<key>`` and the reason.
    """
    spec = FAMILIES.get(name)
    if spec is None:
        raise InputError(f"primitives.{name}", f"unknown primitive family; known: {sorted(FAMILIES)}")
    out: dict[str, Any] = {}
    for key, value in params.items():
        fld = f"primitives.{name}.{key}"
        if key in spec.angle_params and value is not None:
            out[key] = _deg(value, fld)
        elif key in spec.point_params and value is not None:
            out[key] = _point(value, fld)
        elif key in spec.geometry_params and value is not None:
            out[key] = _geometry(value, fld)
        else:
            out[key] = value
    return out


def needs_transit(primitive, outcome=None, spec: FamilySpec | None = None) -> bool:
    """Whether the pusher must transit to this primitive's start (see module docstring)."""
    if spec is None:
        spec = FAMILIES.get(getattr(primitive, "family", None))
    if spec is not None and spec.transit is not None and not spec.transit(primitive):
        return False
    if not getattr(primitive, "transit", True):
        return False
    if outcome is not None and outcome.pusher_path is None:
        return False
    return True


# --------------------------------------------------------------------------- fence adapter
def _split_equilibria(fmap, A_f, exclude: float):
    """``(equilibria, remainder)``: the isolated starts without a finite guarantee (unstable
    equilibria, fence frame) inside the orientation set ``A_f``, and ``A_f`` without the open
    ``exclude``-neighbourhood of each.

    ``None`` when there are none, when the translating set has positive measure (a friction
    *interval* on a slanted fence: the effective push angle φ* sweeps a range), or when the
    remainder would be empty. With friction known exactly (or on a fence at 90°) φ* is one
    angle and the equilibria are isolated, as at μ = 0.
    """
    import numpy as np

    from primitives.arcs import ArcSet

    U = fmap.unbounded_set()
    if U.measure > 1e-12 or exclude <= 0.0:
        return None
    eq = [float(s) for s, _ in U.arcs if bool(A_f.expand(exclude).contains(s, tol=1e-12))]
    if not eq:
        return None
    rem = []
    for s, e in A_f.intervals():
        cuts = sorted(((p - s + exclude) % (2 * np.pi)) + s - exclude for p in eq
                      if ((p - s + exclude) % (2 * np.pi)) <= e - s + 2 * exclude)
        lo = s
        for p in cuts:
            if p - exclude > lo:
                rem.append((lo, p - exclude))
            lo = max(lo, p + exclude)
        if e >= lo:
            rem.append((lo, e))
    if not rem:
        return None
    return eq, ArcSet.from_arcs(rem)


class _MapEntry:
    """A cached fence map with the memo tables of :func:`fence_preview`'s pointwise fast path."""

    __slots__ = ("shape", "fmap", "points", "images", "general", "_tables")

    def __init__(self, shape, fmap):
        self.shape = shape
        self.fmap = fmap
        self.points: dict[float, dict[float, Any]] = {}   # direction -> world θ -> (θ_f, finals) or False
        self.images: dict[tuple, Any] = {}                # (direction, ids of finals) -> (world ArcSet, outcomes)
        self.general: dict[tuple, Any] = {}               # (direction, exclude, arcs) -> general preview result
        self._tables = None

    def tables(self):
        """The map as plain Python lists (breakpoints, finals as sorted angles, unbounded flags)."""
        if self._tables is None:
            m = self.fmap
            eo = m.edge_orientations
            self._tables = (
                [float(x) for x in m.breakpoints],
                [tuple(sorted(float(eo[e]) for e in f)) for f in m.piece_finals],
                [tuple(sorted(float(eo[e]) for e in f)) for f in m.point_finals],
                [bool(x) for x in m.piece_unbounded],
                [bool(x) for x in m.point_unbounded],
            )
        return self._tables


_MAPS: dict[tuple, _MapEntry] = {}


def _map_entry(primitive, belief) -> _MapEntry:
    key = (id(belief.shape), float(primitive.angle), belief.mu_c, primitive.support)
    hit = _MAPS.get(key)
    if hit is not None and hit.shape is belief.shape:
        return hit
    if len(_MAPS) > 4096:
        _MAPS.clear()
    entry = _MapEntry(belief.shape, primitive.fence_map(belief))
    _MAPS[key] = entry
    return entry


def _fence_map(primitive, belief):
    """The fence's orientation map for this part, cached per (part object, angle, friction, support)."""
    return _map_entry(primitive, belief).fmap


def _point_image(fmap, A_f):
    """Image of a finite set of orientations (all arcs degenerate), pointwise and vectorised.

    Returns ``None`` (use :meth:`FencePushMap.image`) unless every point is more
    than 1e-8 from every breakpoint and bounded, where the pointwise map and
    ``image`` (which widens by 1e-9 at breakpoints) agree.
    """
    import numpy as np

    from primitives.arcs import ArcSet

    if not A_f.arcs or any(m > 0.0 for _, m in A_f.arcs):
        return None
    th = np.array([s for s, _ in A_f.arcs], dtype=float)
    b = np.asarray(fmap.breakpoints, dtype=float)
    d = np.abs(np.mod(th[:, None] - b[None, :] + np.pi, 2 * np.pi) - np.pi)
    if d.size and float(d.min()) <= 1e-8:
        return None
    if np.any(fmap.is_unbounded(th)):
        return None
    finals = fmap(th)
    pts = sorted({float(t) for tup in finals for t in tup})
    return ArcSet.from_arcs([(t, t) for t in pts])


def fence_preview(primitive, belief):
    """Cheap preview of a **conveyor** fence push: the exact orientation outcome, nothing else.

    The orientation map (:func:`primitives.fence.push_map.fence_push_map`) is fast;
    the guaranteed travel (integrals over COR sketches) is not. For a
    conveyor fence under the ``"steps"`` objective only the orientations
    matter to the search, so the search runs on previews and then replays
    the plan's steps with the full :meth:`ConveyorFencePush.apply`
    (:func:`planner.search.astar_beliefs` re-plans if a replayed step
    fails). Returns ``None`` (no preview: use ``apply``) for table fences and
    disks. The preview's orientations are those ``apply`` returns (same map,
    same exclusion); its positions are the input's (unknown until replay).

    A belief whose orientations are finitely many points (every belief after
    the first conveyor fence) is mapped point by point through per-fence memo
    tables (:func:`_point_preview`); the result is identical to the general
    path (:func:`_fence_preview_general`), which handles every other case.
    """
    shape = belief.shape
    hit = _PRIMS.get(id(primitive))
    if hit is not None and hit[0] is primitive and hit[1] is shape and hit[2] == belief.mu_c:
        entry, table = hit[3], hit[4]  # what _map_entry would return (same part object, angle, friction, support)
    else:
        if belief.is_disk or getattr(primitive, "side", None) is None:
            return None
        entry = _map_entry(primitive, belief)
        table = entry.points.setdefault(float(primitive.direction), {})
        if len(_PRIMS) > 65536:
            _PRIMS.clear()
        _PRIMS[id(primitive)] = (primitive, shape, belief.mu_c, entry, table)
    fast = _point_preview(entry, primitive, belief, table)
    if fast is not None:
        return fast
    if not _MEMO_GENERAL:
        return _fence_preview_general(entry.fmap, primitive, belief)
    # the general path (arcs of positive length: the first fence from "any orientation", ~1 ms) is a
    # function of the map, the direction, the exclusion and the orientations: memoised on them
    key = (float(primitive.direction), float(getattr(primitive, "exclude", 0.0)), belief.orientations.arcs)
    res = entry.general.get(key)
    if res is None:
        out = _fence_preview_general(entry.fmap, primitive, belief)
        res = (out, None, None) if out.belief is None else (None, out.belief.orientations, out.message)
        if len(entry.general) > 4096:
            entry.general.clear()
        entry.general[key] = res
        return out
    if res[0] is not None:
        return res[0]  # a failed preview does not depend on the belief's positions
    return _preview_outcome(belief, res[1], res[2])


# id(primitive) -> (primitive, part, mu_c, _MapEntry, its table for the fence's direction): skips _map_entry's key
_PRIMS: dict[int, tuple] = {}


_MEMO_GENERAL = True  # tests switch the memo of the general path off to compare against it


def clear_caches() -> None:
    """Empty the fence maps, preview memo tables and memoised candidates of this module."""
    _MAPS.clear()
    _PRIMS.clear()
    _CANDIDATES.clear()
    _SEPARATED.clear()


_PREVIEW_NOTE = "preview: orientation map only"


_CONTRACT: list = []


def _contract():
    """``(Belief, Outcome, Status.OK)``, imported on first use."""
    if not _CONTRACT:
        from primitives.contract import Belief, Outcome, Status

        _CONTRACT.extend((Belief, Outcome, Status.OK))
    return _CONTRACT


def _preview_outcome(belief, orientations, note: str = _PREVIEW_NOTE):
    Belief, Outcome, ok = _contract()
    if type(belief) is Belief:  # the same value as belief.with_(orientations=...), without dataclasses.replace
        nb = Belief(belief.shape, belief.positions, orientations, belief.mu_c, belief.symmetry)
    else:
        nb = belief.with_(orientations=orientations)
    return Outcome(ok, note, nb, None, 0.0, {}, None, None, {"preview": True})


def _fence_preview_general(fmap, primitive, belief):
    """:func:`fence_preview` for any belief: shift to the fence frame, map, shift back."""
    from primitives.contract import Outcome, Status

    A_f = belief.orientations.shift(-primitive.direction)
    note = _PREVIEW_NOTE
    fast = _point_image(fmap, A_f)
    if fast is not None:
        img = fast
    elif fmap.bounded(A_f):
        img = fmap.image(A_f)
    else:
        split = _split_equilibria(fmap, A_f, getattr(primitive, "exclude", 0.0))
        if split is None:
            return Outcome.fail(Status.UNBOUNDED, "a pure translation along the fence is possible (preview)")
        eq, rem = split
        if not fmap.bounded(rem):
            return Outcome.fail(Status.UNBOUNDED, "a pure translation along the fence is possible (preview)")
        img = fmap.image(rem)
        note += f"; {len(eq)} equilibrium neighbourhood(s) excluded"
    return _preview_outcome(belief, img.shift(primitive.direction), note)


def _point_final(entry: _MapEntry, th_f: float):
    """``(θ_f, finals)`` for one fence-frame orientation ``θ_f ∈ [0, 2π)``, or ``False`` where
    :func:`_point_image` would decline (within 1e-8 of a breakpoint, or unbounded).

    Scalar Python, the same floating-point operations as ``FencePushMap._locate``
    (``bisect_right`` is ``searchsorted(side="right")``; Python's float ``%`` and
    ``np.mod`` are both the floored ``fmod``). Only the two breakpoints bounding
    ``θ_f``'s piece can be nearest to it; when either is within 1e-6 the exact
    vectorised test (:func:`_point_final_numpy`) decides instead.
    """
    import bisect

    b, piece_f, point_f, piece_u, point_u = entry.tables()
    nb = len(b)
    if nb == 0:
        return _point_final_numpy(entry.fmap, th_f)
    i = (bisect.bisect_right(b, th_f) - 1) % nb
    nxt = (i + 1) % nb
    d_left = abs((th_f - b[i] + math.pi) % _TWO_PI - math.pi)
    d_right = abs((th_f - b[nxt] + math.pi) % _TWO_PI - math.pi)
    if min(d_left, d_right) <= 1e-6:
        return _point_final_numpy(entry.fmap, th_f)
    # more than 1e-6 from every breakpoint: not on one (``_locate``'s 1e-12), not within 1e-8
    if piece_u[i]:
        return False
    return th_f, piece_f[i]


_TWO_PI = 2.0 * math.pi


def _point_final_numpy(fmap, th_f: float):
    """:func:`_point_final` by the elementwise numpy operations of :func:`_point_image` on a
    one-element array."""
    import numpy as np

    th = np.array([th_f], dtype=float)
    b = np.asarray(fmap.breakpoints, dtype=float)
    d = np.abs(np.mod(th[:, None] - b[None, :] + np.pi, 2 * np.pi) - np.pi)
    if d.size and float(d.min()) <= 1e-8:
        return False
    if np.any(fmap.is_unbounded(th)):
        return False
    return th_f, tuple(fmap(th)[0])


_SEPARATED: dict[tuple, bool] = {}


def _well_separated(arcs) -> bool:
    """True if the points ``arcs`` (sorted starts in [0, 2π), lengths 0) are more than 4e-12 apart
    cyclically. A rotation moves every point by the same angle up to one rounding (< 1e-15), so
    their images then stay more than 1e-12 apart (no merge) and no two of them lie within 1e-12 on
    both sides of 0 (no join across 2π, which needs a cyclic gap of at most 2e-12)."""
    hit = _SEPARATED.get(arcs)
    if hit is None:
        st = [s for s, _ in arcs]
        gaps = [b - a for a, b in zip(st, st[1:])] + [st[0] + _TWO_PI - st[-1]]
        hit = min(gaps) > 4e-12
        if len(_SEPARATED) > 65536:
            _SEPARATED.clear()
        _SEPARATED[arcs] = hit
    return hit


def _point_preview(entry: _MapEntry, primitive, belief, table=None):
    """:func:`fence_preview` for finitely many orientations, from memo tables; ``None`` to decline.

    Equal to :func:`_fence_preview_general` whenever it answers:

    * ``ArcSet.shift(-d)`` sends each point ``s`` to ``float((s + (-d)) % 2π)``
      (computed here the same way) and, as the points stay more than 1e-12
      apart and are not joined across 0, keeps them as separate points — the
      fast path checks exactly the merge conditions of ``ArcSet._normalise``
      and declines otherwise;
    * :func:`_point_image` is elementwise in the points (breakpoint distance,
      boundedness, finals), so its per-point values can be memoised, and it
      declines iff some point declines;
    * the image is then ``ArcSet.from_arcs`` of the sorted union of the
      finals, shifted by ``d``: memoised per (direction, per-point finals),
      the finals named by the identity of their tuples in ``entry.points``
      (which live as long as the entry).
    """
    arcs = belief.orientations.arcs
    if not arcs:
        return None
    d = float(primitive.direction)
    if table is None:
        table = entry.points.setdefault(d, {})
    if len(arcs) == 1:
        s, m = arcs[0]
        if m != 0.0:
            return None
        r = table.get(s)
        if r is None:
            r = table[s] = _point_final(entry, float((s + -d) % _TWO_PI))
        if r is False:
            return None
        fin = r[1]
        key = (d, id(fin))
    else:
        nd = -d
        key = [d]
        rs = []
        for s, m in arcs:
            if m != 0.0:
                return None
            r = table.get(s)
            if r is None:
                r = table[s] = _point_final(entry, float((s + nd) % _TWO_PI))
            if r is False:
                return None
            rs.append(r)
            key.append(id(r[1]))
        if not _well_separated(arcs):
            ths = sorted(r[0] for r in rs)
            for a, b in zip(ths, ths[1:]):
                if b <= a + 1e-12:
                    return None   # ArcSet._normalise would merge them
            if ths[0] <= 1e-12 and ths[-1] >= _TWO_PI - 1e-12:
                return None       # ... or join them across 2π
        key = tuple(key)          # the per-point finals in order (a finer key than their union)
        fin = None
    hit = entry.images.get(key)
    if hit is None:
        from primitives.arcs import ArcSet

        if fin is None:
            fin = sorted({t for r in rs for t in r[1]})
        img = ArcSet.from_arcs([(t, t) for t in fin]).shift(primitive.direction)
        hit = entry.images[key] = (img, {})
    # the outcome depends on the belief only through its positions and symmetry (the shape and
    # friction are the map's): memoised per position geometry object (held, so its id stays unique)
    img, outs = hit
    if type(belief) is not (_CONTRACT[0] if _CONTRACT else _contract()[0]):
        return _preview_outcome(belief, img)
    bk = (id(belief.positions), belief.symmetry)
    got = outs.get(bk)
    if got is not None and got[0] is belief.positions:
        return got[1]
    if len(outs) > 64:
        outs.clear()
    out = _preview_outcome(belief, img)
    outs[bk] = (belief.positions, out)
    return out


_CANDIDATES: dict[tuple, tuple] = {}


def _frozen(v):
    """A hashable, type-faithful copy of a keyword value (lists become tagged tuples)."""
    if isinstance(v, (list, tuple)):
        if all(type(x) is float for x in v):
            return (type(v).__name__, "float") + tuple(v)
        return (type(v).__name__,) + tuple(_frozen(x) for x in v)
    hash(v)
    return (type(v).__name__, v)


def _candidates_key(cls, exclude, kwargs):
    try:
        return (cls, _frozen(exclude)) + tuple(sorted((k, _frozen(v)) for k, v in kwargs.items()))
    except TypeError:  # an unhashable value: no memo
        return None


def _make_conveyor_fence_push():
    """Build :class:`ConveyorFencePush` (imports the fence mechanics only when first used)."""
    from dataclasses import dataclass, fields, replace

    from primitives.contract import Bound, ErrorDirection, Guarantee, Outcome, Status
    from primitives.fence.push import FencePush

    @dataclass(frozen=True)
    class ConveyorFencePush(FencePush):
        """:class:`primitives.fence.FencePush` with an explicit, opt-in exclusion of unstable equilibria.

        From an orientation arc containing an unstable equilibrium (the line of
        force through the contact vertex passes through the CM) no finite fence
        guarantees alignment: at the equilibrium the part may translate without
        turning, and next to it the guaranteed push distance grows without
        bound (about logarithmically in the distance to it). So a fence push
        from "any orientation" is ``UNBOUNDED`` — at μ = 0 because of isolated
        points, at μ > 0 because of whole arcs.

        ``exclude`` (radians, default 0 = off) makes the assumption explicit:
        where the starts without a finite guarantee are isolated points (μ = 0,
        a friction known exactly, or a fence at 90°: φ* is one angle) the open
        ``exclude``-neighbourhood of every such equilibrium in the belief is
        removed, and the result is
        ``FencePush.apply`` on the rest — a guarantee **for every start outside
        the excluded set**, whose measure is reported as the bound
        ``excluded_orientations`` with ``guaranteed=False`` (those starts are
        not covered), and listed in ``detail["excluded_orientations"]``. The
        planner reports such a plan's assumption in :attr:`planner.api.Plan.assumptions`.
        With a friction interval on a slanted fence nothing is excluded (the
        translating set has positive measure) and ``UNBOUNDED`` stands.

        Everything else (family name, other parameters) is ``FencePush``'s;
        ``candidates`` takes one more keyword, ``exclude_equilibria`` (radians).
        """

        exclude: float = 0.0

        def __hash__(self):
            # the dataclass hash (of the tuple of every field), computed once per instance: the
            # search hashes each memoised candidate many times. Not pickled (string hashes are
            # salted per process).
            h = self.__dict__.get("_hash")
            if h is None:
                h = hash(tuple(getattr(self, f.name) for f in fields(self)))
                object.__setattr__(self, "_hash", h)
            return h

        def __getstate__(self):
            state = dict(self.__dict__)
            state.pop("_hash", None)
            return state

        @classmethod
        def candidates(cls, belief, exclude_equilibria: float = 0.0, **kwargs):
            # FencePush.candidates does not look at the belief (conveyor and table fences alike):
            # the list depends on the keyword arguments only and is memoised on them
            key = _candidates_key(cls, exclude_equilibria, kwargs)
            hit = _CANDIDATES.get(key) if key is not None else None
            if hit is not None:
                return list(hit)
            ex = float(exclude_equilibria)
            if not (ex >= 0.0) or ex != ex or ex > 0.1:
                from primitives.errors import InputError

                raise InputError("exclude_equilibria", f"must lie in [0, 0.1] rad, got {exclude_equilibria!r}")
            base = FencePush.candidates.__func__(cls, belief, **kwargs)
            out = [replace(p, exclude=ex) for p in base] if ex > 0 else list(base)
            if key is not None:
                if len(_CANDIDATES) > 1024:
                    _CANDIDATES.clear()
                _CANDIDATES[key] = tuple(out)
            return out

        def apply(self, belief):
            out = FencePush.apply(self, belief)
            if out.status is not Status.UNBOUNDED or belief.is_disk or self.exclude <= 0:
                return out
            fmap = self.fence_map(belief)
            A_f = belief.orientations.shift(-self.direction)
            split = _split_equilibria(fmap, A_f, self.exclude)
            if split is None:
                return out
            eq, rem_f = split
            res = FencePush.apply(self, belief.with_(orientations=rem_f.shift(self.direction)))
            if res.status is not Status.OK:
                return res
            excluded = max(belief.orientations.measure - rem_f.measure, 0.0)
            bounds = dict(res.bounds)
            bounds["excluded_orientations"] = Bound(
                excluded, Guarantee.EXACT_NUMERIC, False, 0.0, ErrorDirection.EXACT,
                f"NOT covered: starts within {self.exclude:.3g} rad of {len(eq)} unstable equilibria "
                "(no finite fence guarantees them); measure in radians")
            detail = dict(res.detail)
            detail["excluded_orientations"] = [[p + self.direction - self.exclude, p + self.direction + self.exclude]
                                               for p in eq]
            return Outcome(Status.OK, res.message + f"; excluded {len(eq)} equilibrium neighbourhood(s)",
                           res.belief, res.pusher_path, res.cost, bounds, res.swept_region, res.pusher_swept, detail,
                           res.pusher_body)

    # advertise FencePush's keywords plus ours, so scenario keys are checked against both
    import inspect

    base = list(inspect.signature(FencePush.candidates.__func__).parameters.values())
    var = [p for p in base if p.kind is p.VAR_KEYWORD]
    named = [p for p in base if p.kind is not p.VAR_KEYWORD]
    extra = inspect.Parameter("exclude_equilibria", inspect.Parameter.KEYWORD_ONLY, default=0.0)
    ConveyorFencePush.candidates.__func__.__signature__ = inspect.Signature(named + [extra] + var)
    ConveyorFencePush.__module__ = __name__
    ConveyorFencePush.__qualname__ = "ConveyorFencePush"
    return ConveyorFencePush


def __getattr__(name):
    if name == "ConveyorFencePush":
        cls = _make_conveyor_fence_push()
        globals()[name] = cls
        return cls
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
