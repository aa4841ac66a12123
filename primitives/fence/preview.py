"""Cheap, exact orientation previews of fence pushes, for lazy search.

The orientation map of a fence (:func:`primitives.fence.push_map.fence_push_map`)
is fast; the guaranteed travel (integrals over COR sketches) is not. A
preview (:meth:`primitives.fence.push.FencePush.preview`) is the exact
orientation outcome of a fence push (conveyor or table), nothing else: its
orientations are those ``apply`` returns (same map, same exclusion of
unstable equilibria), its positions are the input's (unknown until the
planner replays the step with ``apply``). Previews carry
``detail["preview"] = True`` and ``detail["positions"] = "input"`` and are
never guarantees.

A belief whose orientations are finitely many points (every belief after the
first conveyor fence) is mapped point by point through per-fence memo tables
(:func:`_point_preview`); the result is identical to the general path
(:func:`_fence_preview_general`), which handles every other case.
"""
from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..arcs import TWO_PI, ArcSet
from ..contract import Belief, Outcome, Status

__all__ = ["fence_preview", "clear_caches", "FenceFrameMap", "Pointwise", "frame_map"]


def _split_equilibria(fmap, A_f, exclude: float):
    """``(equilibria, remainder)``: the isolated starts without a finite guarantee (unstable
    equilibria, fence frame) inside the orientation set ``A_f``, and ``A_f`` without the open
    ``exclude``-neighbourhood of each.

    ``None`` when there are none, when the translating set has positive measure (a friction
    *interval* on a slanted fence: the effective push angle φ* sweeps a range), or when the
    remainder would be empty. With friction known exactly (or on a fence at 90°) φ* is one
    angle and the equilibria are isolated, as at μ = 0.
    """

    U = fmap.unbounded_set()
    if U.measure > 1e-12 or exclude <= 0.0:
        return None
    # only arcs of positive length lose a neighbourhood: an isolated orientation of the belief is a
    # possible state of its own (e.g. a flush edge left by an earlier fence), and dropping it would
    # remove a whole state while reporting an excluded measure of 0 -- it stays, and a push from an
    # equilibrium stays unbounded
    wide = ArcSet(tuple((s, m) for s, m in A_f.arcs if m > 0.0))
    if wide.is_empty:
        return None
    eq = [float(s) for s, _ in U.arcs if bool(wide.expand(exclude).contains(s, tol=1e-12))]
    if not eq:
        return None
    rem = [(s, s) for s, m in A_f.arcs if m <= 0.0]
    for s, e in wide.intervals():
        # every copy p + 2πk of an equilibrium whose neighbourhood meets [s, e] (an arc may end at 2π,
        # or be the full circle, so the copies at both ends count)
        cuts = sorted(p + k * TWO_PI for p in eq for k in (-1, 0, 1, 2)
                      if s - exclude < p + k * TWO_PI < e + exclude)
        lo = s
        for p in cuts:
            if p - exclude > lo:
                rem.append((lo, p - exclude))
            lo = max(lo, p + exclude)
        if e >= lo:
            rem.append((lo, e))
    rem = [(a, b) for a, b in rem if b >= a]
    if not rem:
        return None
    return eq, ArcSet.from_arcs(rem)


class _MapEntry:
    """A cached fence map with the memo tables of :func:`fence_preview`'s pointwise fast path."""

    __slots__ = ("shape", "fmap", "points", "images", "general", "frames", "_tables")

    def __init__(self, shape, fmap):
        self.shape = shape
        self.fmap = fmap
        self.points: dict[float, dict[float, Any]] = {}   # direction -> world θ -> (θ_f, finals) or False
        self.images: dict[tuple, Any] = {}                # (direction, ids of finals) -> (world ArcSet, outcomes)
        self.general: dict[tuple, Any] = {}               # (direction, exclude, arcs) -> general preview result
        self.frames: dict[float, Any] = {}                # exclude -> FenceFrameMap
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


def _point_image(fmap, A_f):
    """Image of a finite set of orientations (all arcs degenerate), pointwise and vectorised.

    Returns ``None`` (use :meth:`FencePushMap.image`) unless every point is more
    than 1e-8 from every breakpoint and bounded, where the pointwise map and
    ``image`` (which widens by 1e-9 at breakpoints) agree.
    """

    if not A_f.arcs or any(m > 0.0 for _, m in A_f.arcs):
        return None
    th = np.array([s for s, _ in A_f.arcs], dtype=float)
    b = np.asarray(fmap.breakpoints, dtype=float)
    d = np.abs(np.mod(th[:, None] - b[None, :] + np.pi, 2 * np.pi) - np.pi)
    if d.size and float(d.min()) <= 1e-8:
        return None
    if np.any(fmap.is_unbounded(th)) or fmap.diverges(A_f):
        return None
    finals = fmap(th)
    pts = sorted({float(t) for tup in finals for t in tup})
    return ArcSet.from_arcs([(t, t) for t in pts])


def fence_preview(primitive, belief):
    """Cheap preview of a fence push: the exact orientation outcome, nothing else.

    The orientation map (:func:`primitives.fence.push_map.fence_push_map`) is fast;
    the guaranteed travel (integrals over COR sketches) is not. Where only
    the orientations matter to a search it can run on previews and then replay
    the plan's steps with the full :meth:`~primitives.fence.push.FencePush.apply`.
    Returns ``None`` (no preview: use ``apply``) for disks. The preview's orientations are those ``apply`` returns (same map,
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
        if belief.is_disk:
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
    """Empty the fence maps and the preview memo tables of this module."""
    _MAPS.clear()
    _PRIMS.clear()
    _SEPARATED.clear()


_PREVIEW_NOTE = "preview: orientation map only"


def _preview_outcome(belief, orientations, note: str = _PREVIEW_NOTE):
    ok = Status.OK
    if type(belief) is Belief:  # the same value as belief.with_(orientations=...), without dataclasses.replace
        nb = Belief(belief.shape, belief.positions, orientations, belief.mu_c, belief.symmetry)
    else:
        nb = belief.with_(orientations=orientations)
    return Outcome(ok, note, nb, None, 0.0, {}, None, None, {"preview": True, "positions": "input"})


def _frame_image(fmap, A_f, exclude: float):
    """``(image, equilibria excluded)`` of the fence-frame orientations ``A_f``, exactly the
    orientations :meth:`~primitives.fence.push.FencePush.apply` returns (same map, same
    exclusion), or ``None`` where ``apply`` is ``UNBOUNDED``."""
    fast = _point_image(fmap, A_f)
    if fast is not None:
        return fast, 0
    if fmap.bounded(A_f) and not fmap.diverges(A_f):
        return fmap.image(A_f), 0
    # apply is UNBOUNDED here (no guaranteed end, or a push distance that diverges in closed form):
    # it retries without the equilibrium neighbourhoods, and so does the preview
    split = _split_equilibria(fmap, A_f, exclude)
    if split is None:
        return None
    eq, rem = split
    if not fmap.bounded(rem) or fmap.diverges(rem):
        return None
    return fmap.image(rem), len(eq)


def _fence_preview_general(fmap, primitive, belief):
    """:func:`fence_preview` for any belief: shift to the fence frame, map, shift back."""

    A_f = belief.orientations.shift(-primitive.direction)
    note = _PREVIEW_NOTE
    got = _frame_image(fmap, A_f, getattr(primitive, "exclude", 0.0))
    if got is None:
        return Outcome.fail(Status.UNBOUNDED, "a pure translation along the fence is possible (preview)")
    img, n_eq = got
    if n_eq:
        note += f"; {n_eq} equilibrium neighbourhood(s) excluded"
    return _preview_outcome(belief, img.shift(primitive.direction), note)


class FenceFrameMap:
    """The orientation map of a fence push in the fence frame: one part, fence angle, friction
    interval, support and exclusion, any direction (the ``base`` of the
    :class:`~primitives.contract.OrientationMap` that
    :meth:`~primitives.fence.push.FencePush.orientation_map` returns).

    :meth:`image` is exactly the orientation set ``apply`` returns from fence-frame orientations
    (``None`` where ``apply`` is ``UNBOUNDED``); :meth:`pointwise` gives the map's pieces as
    arrays (:class:`Pointwise`), for evaluating finite orientation sets under many directions
    at once.

    Examples
    --------
    >>> import math, shapely
    >>> from primitives.contract import Belief
    >>> from primitives.fence.push import FencePush
    >>> b = Belief.make(shapely.box(-1.5, -0.5, 1.5, 0.5), shapely.Point(0, 0), ArcSet.full())
    >>> m = FencePush(0.3, math.pi / 2, exclude=1e-6).orientation_map(b)
    >>> sorted(round(math.degrees(s)) for s, _ in m.image(ArcSet.full()).arcs)   # every edge flush
    [17, 107, 197, 287]
    >>> m.image(ArcSet.point(0.3 + math.atan(1 / 3)))   # a corner on the fence normal through the CM
    """

    __slots__ = ("entry", "exclude", "_memo", "_pointwise", "__weakref__")

    def __init__(self, entry: _MapEntry, exclude: float):
        self.entry = entry
        self.exclude = float(exclude)
        self._memo: dict[tuple, Any] = {}
        self._pointwise = None

    @property
    def fmap(self):
        return self.entry.fmap

    def image(self, arcs: ArcSet) -> ArcSet | None:
        """Fence-frame orientations reached from ``arcs`` (fence frame), or None (unbounded)."""
        hit = self._memo.get(arcs.arcs, _MISS)
        if hit is _MISS:
            got = _frame_image(self.entry.fmap, arcs, self.exclude)
            hit = None if got is None else got[0]
            if len(self._memo) > 8192:
                self._memo.clear()
            self._memo[arcs.arcs] = hit
        return hit

    def pointwise(self) -> Pointwise | None:
        """The map's pieces and breakpoints as arrays (:class:`Pointwise`), for evaluating finite
        orientation sets under many directions at once; None for parts with more than 62 hull
        edges (the final edges are bitmasks)."""
        if self._pointwise is None:
            m = self.entry.fmap
            eo = np.asarray(m.edge_orientations, dtype=float)
            if len(eo) > 62:
                self._pointwise = False
            else:
                def masks(finals):
                    return np.array([sum(1 << int(e) for e in f) for f in finals], dtype=np.int64)
                self._pointwise = Pointwise(np.asarray(m.breakpoints, dtype=float), masks(m.piece_finals),
                                            np.asarray(m.piece_unbounded, dtype=bool), masks(m.point_finals),
                                            np.asarray(m.point_unbounded, dtype=bool), eo,
                                            m.piece_diverges_at, m.point_diverges_at)
        return self._pointwise or None


@dataclass(frozen=True, eq=False)
class Pointwise:
    """A fence map's pieces as arrays (:meth:`FenceFrameMap.pointwise`), fence frame.

    A fence-frame orientation ``θ`` lies in piece ``i`` when ``breakpoints[i] ≤ θ <
    breakpoints[i + 1]`` (cyclically). Its outcome, exactly as :meth:`FenceFrameMap.image`
    (and ``apply``) gives it for a finite set of orientations, one orientation at a time:

    * more than ``near`` from both ends of its piece: the final hull edges of the bitmask
      ``piece_masks[i]`` (bit ``e`` for edge ``e``, flush at ``edge_orientations[e]``), or no
      guaranteed end if ``piece_unbounded[i]``;
    * within ``on`` of one end ``b`` and more than ``near`` from the other: the breakpoint's
      values ``point_masks[b]``, ``point_unbounded[b]`` (``FencePushMap.image`` meets both
      adjacent pieces and the breakpoint itself within its tolerance of 1e-9, and a
      breakpoint's values include both pieces');
    * otherwise (between ``on`` and ``near`` from an end, or within ``on`` of both): not
      decided here; use :meth:`FenceFrameMap.image`.

    Besides the map's "no guaranteed end", ``apply`` fails (``UNBOUNDED``, an infinite push
    distance) from every start of a piece where ``piece_diverges(i)`` (and at a breakpoint where
    ``point_diverges(i)``): :meth:`~primitives.fence.push_map.FencePushMap.piece_diverges_at`, a
    closed-form test evaluated lazily for the pieces asked about (it costs about a millisecond a
    piece with a friction interval).
    """

    breakpoints: np.ndarray
    piece_masks: np.ndarray
    piece_unbounded: np.ndarray
    point_masks: np.ndarray
    point_unbounded: np.ndarray
    edge_orientations: np.ndarray
    piece_diverges: Callable[[np.ndarray], np.ndarray] | None = None   # None: never
    point_diverges: Callable[[np.ndarray], np.ndarray] | None = None
    on: float = 1e-11
    near: float = 1e-8


_MISS = object()


def frame_map(primitive, belief) -> FenceFrameMap | None:
    """The :class:`FenceFrameMap` of ``primitive`` (a ``FencePush``) for ``belief``'s part and
    friction (memoised with the fence map), or None for a disk."""
    if belief.is_disk:
        return None
    entry = _map_entry(primitive, belief)
    ex = float(getattr(primitive, "exclude", 0.0))
    m = entry.frames.get(ex)
    if m is None:
        m = entry.frames[ex] = FenceFrameMap(entry, ex)
    return m


def _point_final(entry: _MapEntry, th_f: float):
    """``(θ_f, finals)`` for one fence-frame orientation ``θ_f ∈ [0, 2π)``, or ``False`` where
    :func:`_point_image` would decline (within 1e-8 of a breakpoint, or unbounded).

    Scalar Python, the same floating-point operations as ``FencePushMap._locate``
    (``bisect_right`` is ``searchsorted(side="right")``; Python's float ``%`` and
    ``np.mod`` are both the floored ``fmod``). Only the two breakpoints bounding
    ``θ_f``'s piece can be nearest to it; when either is within 1e-6 the exact
    vectorised test (:func:`_point_final_numpy`) decides instead.
    """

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
    if piece_u[i] or entry.fmap.piece_diverges_at([i])[0]:
        return False
    return th_f, piece_f[i]


_TWO_PI = 2.0 * math.pi


def _point_final_numpy(fmap, th_f: float):
    """:func:`_point_final` by the elementwise numpy operations of :func:`_point_image` on a
    one-element array."""

    th = np.array([th_f], dtype=float)
    b = np.asarray(fmap.breakpoints, dtype=float)
    d = np.abs(np.mod(th[:, None] - b[None, :] + np.pi, 2 * np.pi) - np.pi)
    if d.size and float(d.min()) <= 1e-8:
        return False
    if np.any(fmap.is_unbounded(th)) or fmap.diverges(ArcSet.point(th_f)):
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

        if fin is None:
            fin = sorted({t for r in rs for t in r[1]})
        img = ArcSet.from_arcs([(t, t) for t in fin]).shift(primitive.direction)
        hit = entry.images[key] = (img, {})
    # the outcome depends on the belief only through its positions and symmetry (the shape and
    # friction are the map's): memoised per position geometry object (held, so its id stays unique)
    img, outs = hit
    if type(belief) is not Belief:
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
