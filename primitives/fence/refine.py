"""The footprint push distance of a belief, refined only where it decides the maximum.

A fence push needs the guaranteed maximum push distance over the belief's starts: a maximum over the
pieces of the orientation map (:class:`primitives.fence.push_map.FencePushMap`), each piece's value the
sum of its vertex phases' bounds from its worst start. With the footprint support
(``support="footprint"``) each phase is a tracked quadrature of LP-based sketches
(:func:`primitives.fence.alignment.fence_alignment`), tens to hundreds of milliseconds; with the
circumscribed disk (``support="disk"``) a few milliseconds, and the disk's bound holds for the
footprint too (the footprint lies inside the circumscribed disk, so its COR sketch inside the
disk's).

:func:`max_push_distance` is therefore a branch and bound: every term (a piece, or an isolated
breakpoint's adjacent piece) gets its disk bound ``D_i``; the terms are refined with the footprint in
decreasing order of ``D_i``, and refining stops at the first term whose disk bound does not exceed the
largest footprint value found so far. Sound: every term left unrefined has ``D_i <= best``, and
``D_i`` bounds its push distance for every support distribution in the disk, so the returned maximum
bounds it too. It is the same number as
:meth:`primitives.fence.push_map.FencePushMap.max_push_distance` of the footprint map whenever the
footprint value of the worst term is the maximum (always: a skipped term's footprint value is at most
its disk bound, which is at most ``best``).

The refined values are cached in the footprint map (its ``_piece_distance`` cache, keyed by piece and
start range relative to the fence), and the maps themselves by part, fence angle and friction interval
(``_cached_map``), so the steps of a plan and the directions of a search reuse them.
"""
from __future__ import annotations

import math

import numpy as np

from ..arcs import ArcSet
from .push_map import FencePushMap, _cached_map

__all__ = ["max_push_distance", "distance_terms"]


def distance_terms(fmap: FencePushMap, arcset: ArcSet):
    """The terms of :meth:`FencePushMap.max_push_distance`: ``(piece, lo, hi)`` whose piece distances
    it maximises (the met pieces over their covered ranges, and for an isolated breakpoint both
    adjacent pieces at the breakpoint), or None where a met piece or breakpoint is unbounded (the
    maximum is infinite).

    Examples
    --------
    >>> import math
    >>> from primitives.arcs import ArcSet
    >>> from primitives.fence.push_map import fence_push_map
    >>> m = fence_push_map([(0, 0), (2, 0), (2, 2), (0, 2)], math.pi / 2, 0.1)
    >>> [(i, round(lo, 6), round(hi, 6)) for i, lo, hi in distance_terms(m, ArcSet.from_arcs([(0.3, 0.5)]))]
    [(0, 0.3, 0.5)]
    >>> distance_terms(m, ArcSet.full()) is None     # the full circle holds unstable equilibria
    True
    """
    pm, bm, lo, hi = fmap._overlap(arcset)
    if np.any(fmap.piece_unbounded[pm]) or np.any(fmap.point_unbounded[bm]):
        return None
    terms = [(int(i), float(lo[i]), float(hi[i])) for i in np.flatnonzero(pm)]
    n = fmap.n_pieces
    for i in np.flatnonzero(bm & ~pm):
        b = float(fmap.breakpoints[i])
        terms += [(int(j), b, b) for j in ((i - 1) % n, int(i))]
    return terms


def max_push_distance(fmap: FencePushMap, arcset: ArcSet) -> float:
    """Guaranteed maximum fence travel (after first contact) over the starts ``arcset`` (fence frame).

    The footprint map's maximum by branch and bound on the disk map's terms (module docstring); any
    other support's map answers directly (:meth:`FencePushMap.max_push_distance`).

    Parameters
    ----------
    fmap : FencePushMap
        The orientation map with its support (``fmap.support``).
    arcset : ArcSet
        The starts, fence-frame orientations (radians).

    Returns
    -------
    float
        The bound (part length units): ``inf`` if some start may never terminate, NaN if the distance is
        not available. Never below the footprint map's own maximum's soundness: every skipped term is
        bounded by its disk bound, which is at most the returned value.

    Examples
    --------
    >>> import math
    >>> from primitives.arcs import ArcSet
    >>> from primitives.fence.push_map import fence_push_map
    >>> square = [(0, 0), (2, 0), (2, 2), (0, 2)]
    >>> fp = fence_push_map(square, math.pi / 2, 0.1, support="footprint")
    >>> disk = fence_push_map(square, math.pi / 2, 0.1)
    >>> starts = ArcSet.from_arcs([(0.3, 0.5)])
    >>> d = max_push_distance(fp, starts)
    >>> 0 < d <= max_push_distance(disk, starts)
    True
    """
    if fmap.support != "footprint":
        return fmap.max_push_distance(arcset)
    disk = _cached_map(fmap.geometry, fmap.fence_angle, fmap.mu_c, "disk")
    terms = distance_terms(fmap, arcset)
    if terms is None:
        return math.inf
    bounds = []
    for i, lo, hi in terms:
        d = disk._piece_distance(i, lo, hi)
        if math.isnan(d) or d == math.inf:
            # no number, or the maximum already (the footprint's bound is finite only where the disk's is)
            return d
        bounds.append(d)
    best = 0.0
    for k in sorted(range(len(terms)), key=lambda k: -bounds[k]):
        if bounds[k] <= best:
            break                    # this term and every later one are bounded by ``best`` already
        v = fmap._piece_distance(*terms[k])
        if math.isnan(v) or v == math.inf:
            return v
        best = max(best, min(v, bounds[k]))
    return best
