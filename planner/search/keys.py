"""Belief keys and the dominance index of one search."""
from __future__ import annotations

from typing import Any

import shapely
from shapely.geometry.base import BaseGeometry

from primitives.arcs import TWO_PI
from primitives.contract import Belief

from ..beliefs import round_key

__all__ = ["BeliefKeys", "Reached"]


class BeliefKeys:
    """:func:`belief_key` with memo tables for one search.

    Most beliefs a search meets share their position geometry with their
    parent (a conveyor fence's preview keeps it) and repeat a few orientation
    sets, so the position part of the key is memoised per geometry object
    (held, so its id is not reused) and the orientation part per arcs tuple.
    The keys are those of :func:`belief_key`.
    """

    __slots__ = ("pos", "arcs", "beliefs", "ids", "translate")

    def __init__(self, translate: bool = False):
        self.translate = translate   # key positions up to a translation (see planner.search.astar)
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
            gg = translated(g) if self.translate else g
            hit = (g, shapely.to_wkb(shapely.normalize(shapely.set_precision(gg, 1e-9))))
            self.pos[id(g)] = hit
        if b.is_disk:
            arcs = ()
        else:
            raw = b.orientations.arcs
            arcs = self.arcs.get(raw)
            if arcs is None:
                arcs = self.arcs[raw] = tuple((round_key(s), round_key(m)) for s, m in raw)
        return (hit[1], arcs, b.mu_c, b.symmetry)


def translated(g: BaseGeometry) -> BaseGeometry:
    """``g`` moved so that its bounding box starts at the origin (a name of it up to translation)."""
    x0, y0 = g.bounds[:2]
    return shapely.transform(g, lambda c: c - (x0, y0)) if (x0, y0) != (0.0, 0.0) else g


class Reached:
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

    def __init__(self, nodes: list[dict], translate: bool = False):
        self.nodes = nodes
        self.translate = translate   # compare positions up to translation (node records hold "tpos")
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
        pos = translated(belief.positions) if self.translate else belief.positions
        bx = pos.bounds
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
                buffered = pos.buffer(1e-9)
                shapely.prepare(buffered)
            if buffered.covers(rec["tpos"] if self.translate else other.positions):
                return True
        return False
