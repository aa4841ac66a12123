"""The footprint push distance of a belief, refined only where it decides the maximum.

A fence push needs the guaranteed maximum push distance over the belief's starts: a maximum over the
terms of the orientation map (:meth:`primitives.fence.push_map.FencePushMap.distance_terms`: a piece
over its covered starts, or an isolated breakpoint's adjacent piece), each term's value the sum of its
vertex phases' bounds from its worst start. With the footprint support (``support="footprint"``) each
phase is a tracked quadrature of LP-based sketches (:func:`primitives.fence.alignment.fence_alignment`,
the integral of the advance rate of eq. 4 over the sketch of section 3), tenths of a second to
seconds; with the circumscribed disk (``support="disk"``) milliseconds, and the disk's bound holds
for the footprint too (the footprint lies inside the circumscribed disk, so its COR sketch inside the
disk's, eq. 1).

:func:`max_push_distance` is therefore a branch and bound over three sound outer bounds of each
term ``k``, each at least as tight as the one before and dearer:

* ``D_k``, the disk bound (every term, first);
* ``C_k``, the footprint bound on a coarse quadrature (relative tolerance :data:`COARSE_RTOL`,
  padded by its own error estimate like every quadrature of :func:`fence_alignment`): used only to
  prune, never reported;
* ``F_k``, the footprint bound at the default tolerance, the reported value.

A term's value is the least of the bounds computed for it (each is sound, so is their minimum), and
the reported maximum ``best`` is the largest value among the terms refined to ``F``. In rounds, the
terms whose outer bound still exceeds ``best`` are taken in decreasing order of it, and each gets
its next bound: ``F`` for the first term of all (the likely maximum), else ``C`` then ``F``. A term
whose outer bound falls to ``best`` or below is left as it is. The search ends when no outer bound
exceeds ``best``.

Sound, and the same number as refining every term to ``F`` (and computing its ``C``): a term left
unrefined has an outer bound ``O_k <= best``, and its value would be at most ``O_k``; ``best``
itself only grows. So the result is ``max_k min(D_k, C_k, F_k)`` over **every** term, whatever the
order of refinement, and therefore the same for any number of processes: with ``workers > 1`` each
round refines the first ``workers`` terms at once (:func:`primitives.numerics.parallel.fork_map`;
each term's bounds depend only on the term).

A part with a rotational symmetry of order ``m`` (its polygon about the CM onto itself under a turn
of ``2π/m``, vertex for vertex within ``1e-12`` of its radius: :func:`symmetry_order`) has the same
push from ``θ`` as from ``θ + 2π/m`` (the same footprint, CM, supports and fence), and its push map
repeats with that period: terms that are turns of one another are one term
(:func:`canonical_term`), bounded once; the representative's bound is sound for every turn of it
(the same physical push). Refined apart, the adaptive quadratures of two turned terms agree within
their tolerance, not to the last digit (the rectangle: 4.424003 and 4.424030), so with a symmetry the
result equals the maximum over the representatives, each a sound bound of its turns.

The values are cached in the footprint map (keyed by piece, start range relative to the fence and
tolerance), and the maps by part, fence angle, friction interval and support (``_cached_map``), so
the steps of a plan, its check and the directions of a search reuse them.

References
----------
Peshkin & Sanderson (1986), Part 2, section 4 (eq. 4, the push distance) and eq. 1 (the support
inside the circumscribed disk).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..arcs import TWO_PI, ArcSet
from ..numerics.parallel import default_workers, fork_map
from .geometry import FenceGeometry
from .push_map import FencePushMap, _cached_map

__all__ = ["max_push_distance", "distance_terms", "RefineStats", "COARSE_RTOL", "symmetry_order",
           "canonical_term"]

_SYM_TOL = 1e-12
"""Vertex match of a symmetry, relative to the part's radius (and to 1)."""
_BREAK_TOL = 1e-10
"""Match of a turned breakpoint and piece length (radians): far below the quadratures' padding (a
start moved by this much changes a bound by about its derivative times 1e-10)."""

COARSE_RTOL = 1e-2
"""Relative tolerance of the coarse footprint quadrature of the pruning test (the reported bound uses
:func:`~primitives.fence.alignment.fence_alignment`'s default). On the L-bracket's first fence it
costs about half of a fine one and is within 0.3 % of it."""


def distance_terms(fmap: FencePushMap, arcset: ArcSet):
    """The terms of :meth:`FencePushMap.max_push_distance`: :meth:`FencePushMap.distance_terms`.

    Examples
    --------
    >>> import math
    >>> from primitives.arcs import ArcSet
    >>> from primitives.fence.push_map import fence_push_map
    >>> m = fence_push_map([(0, 0), (2, 0), (2, 2), (0, 2)], math.pi / 2, 0.1)
    >>> [(i, round(lo, 6), round(hi, 6)) for i, lo, hi in distance_terms(m, ArcSet.from_arcs([(0.3, 0.5)]))]
    [(0, 0.3, 0.5)]
    """
    return fmap.distance_terms(arcset)


@functools.lru_cache(maxsize=256)
def symmetry_order(g: FenceGeometry) -> int:
    """The largest ``m`` such that a turn by ``2π/m`` about the CM maps the part's polygon onto itself,
    vertex ``k`` onto vertex ``k + s`` for one shift ``s`` (within ``1e-12`` of the radius); 1 if none.

    Examples
    --------
    >>> from primitives.fence.geometry import fence_geometry
    >>> symmetry_order(fence_geometry([(0, 0), (2, 0), (2, 1), (0, 1)]))
    2
    >>> symmetry_order(fence_geometry([(0, 0), (1, 0), (1, 1), (0, 1)]))
    4
    >>> symmetry_order(fence_geometry([(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)]))
    1
    """
    v = np.asarray(g.vertices, dtype=float)
    n = len(v)
    tol = _SYM_TOL * max(1.0, float(g.radius))
    for m in range(n, 1, -1):
        if n % m:
            continue
        c, sn = math.cos(TWO_PI / m), math.sin(TWO_PI / m)
        w = v @ np.array([[c, sn], [-sn, c]])          # each vertex turned by 2π/m
        s = int(np.argmin(np.hypot(*(v - w[0]).T)))
        if np.all(np.hypot(*(np.roll(v, -s, axis=0) - w).T) <= tol):
            return m
    return 1


def canonical_term(fmap: FencePushMap, term: tuple[int, float, float]) -> tuple[int, float, float]:
    """The representative of ``term`` among its turns by the part's symmetry (:func:`symmetry_order`):
    the same starts turned by a multiple of ``2π/m`` into the piece of least index that repeats the
    term's piece (same length, senses and chain lengths, the contact vertex turned). The term itself
    without a symmetry, or where the turned piece does not match within ``1e-10`` rad.

    Examples
    --------
    >>> import math
    >>> from primitives.fence.push_map import fence_push_map
    >>> m = fence_push_map([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], math.pi / 2, 0.2)
    >>> a, b = m.distance_terms(ArcSet.from_arcs([(0.6, 1.2), (0.6 + math.pi, 1.2 + math.pi)]))
    >>> canonical_term(m, a) == canonical_term(m, b) == a
    True
    """
    g = fmap.geometry
    m = symmetry_order(g)
    if m == 1:
        return term
    i, lo, hi = term
    b, e = fmap.breakpoints, fmap.piece_ends
    nh = g.n
    if nh % m:
        return term
    best = term
    for j in range(1, m):
        shift = j * TWO_PI / m
        target = math.fmod(float(b[i]) + shift, TWO_PI)
        d = np.abs(np.mod(b - target + math.pi, TWO_PI) - math.pi)
        k = int(np.argmin(d))
        if d[k] > _BREAK_TOL or abs((e[k] - b[k]) - (e[i] - b[i])) > _BREAK_TOL:
            return term
        turned = {(int(fmap.piece_contact[i]) + sgn * j * (nh // m)) % nh for sgn in (1, -1)}
        same = (fmap.piece_cw[k] == fmap.piece_cw[i] and fmap.piece_ccw[k] == fmap.piece_ccw[i]
                and fmap.piece_cw_phases[k] == fmap.piece_cw_phases[i]
                and fmap.piece_ccw_phases[k] == fmap.piece_ccw_phases[i]
                and fmap.piece_unbounded[k] == fmap.piece_unbounded[i]
                and int(fmap.piece_contact[k]) in turned)
        if not same:
            return term
        cand = (k, float(b[k]) + (lo - float(b[i])), min(float(b[k]) + (hi - float(b[i])), float(e[k])))
        if cand[0] < best[0]:
            best = cand
    return best


@dataclass
class RefineStats:
    """What one :func:`max_push_distance` computed (for tests and benchmarks).

    Attributes
    ----------
    terms : int
        Terms of the starts.
    coarse, fine : list of int
        The terms given a coarse / a fine footprint bound, in order.
    rounds : int
        Batches of refinements (each evaluated by up to ``workers`` processes).
    values : dict
        Per term index, ``{"disk": D, "coarse": C, "fine": F}`` of the bounds computed.
    """

    terms: int = 0
    coarse: list[int] = field(default_factory=list)
    fine: list[int] = field(default_factory=list)
    rounds: int = 0
    values: dict[int, dict[str, float]] = field(default_factory=dict)


def max_push_distance(fmap: FencePushMap, arcset: ArcSet, workers: int | None = None,
                      coarse_rtol: float | None = COARSE_RTOL, stats: RefineStats | None = None) -> float:
    """Guaranteed maximum fence travel (after first contact) over the starts ``arcset`` (fence frame).

    The footprint map's maximum by branch and bound on the disk, coarse-footprint and footprint bounds
    of its terms (module docstring); any other support's map answers directly
    (:meth:`FencePushMap.max_push_distance`).

    Parameters
    ----------
    fmap : FencePushMap
        The orientation map with its support (``fmap.support``).
    arcset : ArcSet
        The starts, fence-frame orientations (radians).
    workers : int, optional
        Processes for the terms refined in one round (default
        :func:`primitives.numerics.parallel.default_workers`). The result does not depend on it.
    coarse_rtol : float or None
        Tolerance of the pruning bound ``C`` (None: no coarse bound, the disk bound alone prunes).
        The result does not depend on it beyond the coarse bounds it computes (module docstring).
    stats : RefineStats, optional
        Filled with what was computed.

    Returns
    -------
    float
        The bound (part length units): ``inf`` if some start may never terminate, NaN if the distance is
        not available. Every term left unrefined has a sound outer bound (disk or coarse footprint) at
        most the returned value. A footprint bound that is not finite where the disk's is (a quadrature
        that did not converge) leaves the term its disk bound.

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
    workers = default_workers() if workers is None else int(workers)
    disk = _cached_map(fmap.geometry, fmap.fence_angle, fmap.mu_c, "disk")
    terms = fmap.distance_terms(arcset)
    if terms is None:
        return math.inf
    # turns of one term by the part's symmetry are one term
    reps: dict[tuple, tuple[int, float, float]] = {}
    for t in terms:
        c = canonical_term(fmap, t)
        reps.setdefault(fmap._distance_key(*c), c)
    terms = list(reps.values())
    st = stats if stats is not None else RefineStats()
    st.terms = len(terms)
    outer = []
    for k, (i, lo, hi) in enumerate(terms):
        d = disk._piece_distance(i, lo, hi)
        if math.isnan(d) or d == math.inf:
            # no number, or the maximum already (the footprint's bound is finite only where the disk's is)
            return d
        outer.append(d)
        st.values[k] = {"disk": d}
    level = [0] * len(terms)        # 0: disk bound, 1: coarse footprint too, 2: footprint (final)
    best, refined = 0.0, False
    while True:
        live = sorted((k for k in range(len(terms)) if level[k] < 2 and outer[k] > best),
                      key=lambda k: (-outer[k], k))
        if not live:
            return best
        batch = live[:max(1, workers)]
        # the first term of all goes straight to the footprint (it is the likely maximum); the others get
        # the coarse bound first, unless they have it (or there is none)
        jobs = [(k, None if (level[k] == 1 or coarse_rtol is None or (not refined and n == 0)) else coarse_rtol)
                for n, k in enumerate(batch)]
        values = fork_map(lambda job: fmap._piece_distance(*terms[job[0]], rtol=job[1]), jobs, workers)
        st.rounds += 1
        for (k, rtol), v in zip(jobs, values):
            fmap._cache_distance(*terms[k], v, rtol)      # a child's value, for the next call in this process
            if rtol is None:
                st.fine.append(k)
                st.values[k]["fine"] = v
                if math.isnan(v):
                    return v
                level[k] = 2
                outer[k] = min(outer[k], v)
                best, refined = max(best, outer[k]), True
            else:
                st.coarse.append(k)
                st.values[k]["coarse"] = v
                level[k] = 1
                if not math.isnan(v):   # no coarse number: the footprint decides
                    outer[k] = min(outer[k], v)
