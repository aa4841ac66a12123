"""The orientation map of a straight fence push, with contact friction (paper section 4).

For every initial orientation θ of a polygonal part (fence frame, see
:mod:`primitives.fence.geometry`) the map gives the set of orientations in
which the part can end up — lying flush on one of its convex-hull edges — and
a guaranteed maximum fence travel, for **every** support distribution and
**every** pusher–part friction μ in ``[mu_min, mu_max]``.

Mechanics (derivations)
-----------------------
*Rotation sense at a vertex contact.* Mason's voting theorem: the pushing
direction (+x, at angle ``γ0 = π/2 − α`` from the fence normal n̂) and the two
friction-cone edges (at ``±ν`` from n̂, ``ν = atan μ``, eq. 3) each vote for
the sense of the moment they would exert about the CM; the majority wins,
whatever the support distribution. With ψ the angle from n̂ to the line
contact → CM, the votes are ``sign(ψ − γ0)``, ``sign(ψ − ν)``, ``sign(ψ + ν)``,
so the part turns counter-clockwise iff ``ψ > φ*``, clockwise iff ``ψ < φ*``,
and can translate only when ``ψ = φ*``, where ``φ* = clip(γ0, −ν, ν)``
(:func:`~primitives.fence.geometry.force_angle_range`). This is the same
partition as the COR sketch's ``rotation_sense``: the sketch is empty on one
side (its CORs all have one sense) except where the sticking/slipping force
line passes through the CM. A clockwise turn decreases ψ (it moves away from
φ*), so the sense never reverses while one vertex touches the fence.

*Stability of a flush edge.* With edge ``j`` (hull vertices ``a → b``) flush,
the part can move by translation only (pure translation: the table's friction
is one force through the CM, opposite the velocity, for any support
distribution). Quasi-static balance then needs the resultant contact force
through the CM and parallel to the velocity, and the fence fixes the
velocity's normal component. If the part sticks, the velocity is the fence's
(+x) and the force is along +x, admissible iff ``|γ0| ≤ ν``; if it slides,
the force is the cone edge opposing the slip, and the slip direction works out
consistent only for the edge at ``sign(γ0)·ν`` when ``|γ0| > ν``. Either way
the resultant must point along ``φ*`` from n̂ and pass through the CM, so it
meets the fence line at one point, which must lie on the edge:
``ψ_a ≤ φ* ≤ ψ_b`` (``psi_a``, ``psi_b`` of :class:`FenceGeometry`). If
``φ* < ψ_a`` the voting theorem at vertex a gives counter-clockwise
rotation, which lifts b: the part pivots about ``a`` onto edge ``j − 1``; if
``φ* > ψ_b`` it pivots clockwise about ``b`` onto edge ``j + 1``; otherwise
both pivots are inconsistent and the part translates. **At μ = 0** (and for
every μ when α = π/2, since then γ0 = 0) ``φ* = 0``: an edge is stable iff
the foot of the perpendicular from the CM lies on it, the classical condition
(the radius function has a local minimum there).

*The map for one μ* is therefore deterministic: from vertex k turn in the
sense given by ``sign(ψ − φ*)`` and stop at the first edge in that sense that
is stable for φ*; the part may never stop (it rolls) if no edge is stable.
The friction coefficient is a constant of the part and fence, unknown but
fixed during a push; the map is the union over μ ∈ ``[mu_min, mu_max]``
(φ* sweeps ``[phi_lo, phi_hi]``). Where ``ψ`` can equal φ* for some μ the
part can translate without turning: there the push is **not guaranteed to
terminate** (``unbounded``), and the final set (both candidate edges) is the
outcome *if* it terminates.

*Breakpoints* are exact: where the contact vertex changes (an edge parallel
to the fence, θ = α + π/2 − ν_j), and where ψ crosses ``phi_lo``, ``phi_hi``
or a stability threshold ``psi_a``/``psi_b`` of some edge (these change which
edges the union over μ reaches). Pieces with identical outcomes are merged.

*Push distance.* Per piece the guaranteed travel is the sum, over the vertex
phases of the longest chain the piece can follow, of
``fence_alignment(...).exact_max`` (or ``footprint_max``) for the friction
sub-range that leads into that chain. That bound is an integral of the
largest advance rate over β ∈ [β_start, β_final] with a non-negative
integrand, so it grows with the rotation still to go: within a piece the
start farthest from the final edge (the piece's far end) is the worst, and a
sub-range of starts is bounded by its own farthest point. Distances are
computed lazily and cached; they are NaN when :mod:`primitives.fence.alignment`
is unavailable, and ``inf`` on unbounded pieces.

Examples
--------
>>> import math
>>> m = fence_push_map([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], math.pi / 2, 0.0)
>>> sorted(round(math.degrees(t)) for t in m.final_orientations)   # every edge of a rectangle is stable
[0, 90, 180, 270]
>>> from primitives.arcs import ArcSet
>>> [round(math.degrees(s)) for s, _ in m.image(ArcSet.from_arcs([(0.1, 0.2)])).arcs]
[0]

References
----------
Peshkin & Sanderson (1986), Part 2, sections 3.2-3.4 and 4.
M. T. Mason, "Mechanics and planning of manipulator pushing operations",
IJRR 5(3), 1986 (voting theorem).
K. Y. Goldberg, "Orienting polygonal parts without sensors", Algorithmica 10,
1993 (radius function and push function at μ = 0).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..arcs import TWO_PI, ArcSet
from ..errors import InputError
from ..geometry import check_mu
from .alignment import fence_alignment
from .divergence import chain_divergence
from .geometry import FenceGeometry, check_fence_angle, fence_geometry, flush_orientation, force_angle_range

__all__ = ["FencePushMap", "fence_push_map", "SUPPORTS"]

SUPPORTS = ("disk", "footprint")
_TOL = 1e-12


# ------------------------------------------------------------------- chains
def _cw_tables(g: FenceGeometry):
    """For each start vertex k: thresholds t_i = ψ_b of edges k, k+1, ... and prefix maxima P_i."""
    n = g.n
    idx = (np.arange(n)[:, None] + np.arange(n)[None, :]) % n
    t = g.psi_b[idx]
    p = np.concatenate([np.full((n, 1), -np.inf), np.maximum.accumulate(t, axis=1)[:, :-1]], axis=1)
    return idx, t, p


def _ccw_tables(g: FenceGeometry):
    """For each start vertex k: thresholds s_i = ψ_a of edges k−1, k−2, ... and prefix minima Q_i."""
    n = g.n
    idx = (np.arange(n)[:, None] - 1 - np.arange(n)[None, :]) % n
    s = g.psi_a[idx]
    q = np.concatenate([np.full((n, 1), np.inf), np.minimum.accumulate(s, axis=1)[:, :-1]], axis=1)
    return idx, s, q


def _vertex_outcomes(k, psi, lo, hi, cw_tab, ccw_tab):
    """Outcomes of vertex contacts (vectorised over entries of ``k`` and ``psi``).

    Returns boolean masks over edges ``(m, n)`` for cw and ccw finals, and
    flags ``cw``, ``ccw`` (sense possible), ``trans`` (translation possible),
    ``cw_roll``, ``ccw_roll`` (no stable edge in that sense for some μ: the
    part may roll for ever), and the
    number of vertex phases of the longest chain in each sense.
    """
    k = np.asarray(k)
    psi = np.asarray(psi, dtype=float)
    cw_idx, T, P = cw_tab
    ccw_idx, S, Q = ccw_tab
    n = T.shape[1]
    m = len(k)
    # ---- clockwise: φ ∈ (ψ, hi] if ψ ≥ lo, else [lo, hi]
    cw = psi < hi
    closed = psi < lo
    L = np.where(closed, lo, psi)[:, None]
    Tk, Pk = T[k], P[k]
    hit = (np.maximum(Pk, L) < np.minimum(Tk, hi)) | (closed[:, None] & (Pk < L) & (L <= Tk) & (L <= hi))
    hit &= cw[:, None]
    cw_roll = cw & (hi > Tk.max(axis=1))
    cw_fin = np.zeros((m, n), dtype=bool)
    np.put_along_axis(cw_fin, cw_idx[k], hit, axis=1)
    cw_len = np.where(hit.any(axis=1), n - np.argmax(hit[:, ::-1], axis=1), 0)
    cw_len = np.where(cw_roll, n, cw_len)
    # ---- counter-clockwise: φ ∈ [lo, ψ) if ψ ≤ hi, else [lo, hi]
    ccw = psi > lo
    closed = psi > hi
    U = np.where(closed, hi, psi)[:, None]
    Sk, Qk = S[k], Q[k]
    hit = (np.maximum(Sk, lo) < np.minimum(Qk, U)) | (closed[:, None] & (U < Qk) & (U >= Sk) & (U >= lo))
    hit &= ccw[:, None]
    ccw_roll = ccw & (lo < Sk.min(axis=1))
    ccw_fin = np.zeros((m, n), dtype=bool)
    np.put_along_axis(ccw_fin, ccw_idx[k], hit, axis=1)
    ccw_len = np.where(hit.any(axis=1), n - np.argmax(hit[:, ::-1], axis=1), 0)
    ccw_len = np.where(ccw_roll, n, ccw_len)
    trans = (psi >= lo) & (psi <= hi)
    return cw_fin, ccw_fin, cw, ccw, trans, cw_roll, ccw_roll, cw_len, ccw_len


def _flush_contacts(j, g: FenceGeometry):
    """Outcomes when hull edge ``j`` is already flush come from the vertex contacts it continues from:
    clockwise from vertex j+1 (its ψ is ψ_b of edge j), counter-clockwise from vertex j (ψ_a). Returns
    ``(k, psi)`` of both, concatenated, for :func:`_vertex_outcomes` (see :func:`_flush_from`)."""
    return np.concatenate([(j + 1) % g.n, j]), np.concatenate([g.psi_b[j], g.psi_a[j]])


def _flush_from(j, lo, hi, g: FenceGeometry, a, b):
    """Finals and roll flags of flush edges ``j`` from the outcomes ``a`` (clockwise) and ``b``
    (counter-clockwise) of their :func:`_flush_contacts`."""
    pa, pb = g.psi_a[j], g.psi_b[j]
    stable = (np.maximum(pa, lo) <= np.minimum(pb, hi))
    fin = np.zeros((len(j), g.n), dtype=bool)
    fin[np.arange(len(j)), j] = stable
    fin |= a[0] | b[1]
    roll = a[5] | b[6]
    return fin, roll


# ---------------------------------------------------------------- the map
@dataclass(frozen=True, eq=False)
class FencePushMap:
    """Piecewise orientation map of a fence push (frozen; distances computed lazily).

    Orientations are in the fence frame (world orientation minus the world
    angle of the fence's motion), radians in [0, 2π).

    Attributes
    ----------
    geometry : FenceGeometry
        The part's hull data about its CM.
    fence_angle : float
        α ∈ (0, π).
    mu_c : (float, float)
        Friction interval.
    support : str
        ``"disk"`` (circumscribed disk support, the paper's bound) or ``"footprint"``.
    breakpoints : ndarray (B,)
        Sorted piece boundaries in [0, 2π). Piece ``i`` is the **open** arc
        from ``breakpoints[i]`` to ``breakpoints[i+1]`` (the last wraps).
    piece_contact : ndarray (B,) of int
        Hull vertex touching the fence on each piece.
    piece_finals : tuple of tuple of int
        Hull edges that can end flush, per piece.
    piece_cw, piece_ccw : ndarray of bool
        Whether the part can turn clockwise / counter-clockwise on the piece.
    piece_unbounded : ndarray of bool
        True where termination is not guaranteed (a translation or endless
        rolling is possible for some μ in the interval).
    point_finals, point_unbounded
        The same at each breakpoint itself (a superset: the union of the
        adjacent pieces and the exact value there).
    edge_orientations : ndarray (n,)
        Orientation at which hull edge ``j`` lies flush.
    phi_range : (float, float)
        Range of the effective push-force angle φ* over the friction interval.
    """

    geometry: FenceGeometry
    fence_angle: float
    mu_c: tuple[float, float]
    support: str
    breakpoints: np.ndarray
    piece_contact: np.ndarray
    piece_finals: tuple[tuple[int, ...], ...]
    piece_cw: np.ndarray
    piece_ccw: np.ndarray
    piece_translation: np.ndarray
    piece_unbounded: np.ndarray
    piece_cw_phases: np.ndarray
    piece_ccw_phases: np.ndarray
    point_finals: tuple[tuple[int, ...], ...]
    point_unbounded: np.ndarray
    edge_orientations: np.ndarray
    phi_range: tuple[float, float]
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # ------------------------------------------------------------ helpers
    @property
    def n_pieces(self) -> int:
        return len(self.breakpoints)

    @property
    def piece_ends(self) -> np.ndarray:
        """Unwrapped end of each piece (``> breakpoints[i]``)."""
        b = self.breakpoints
        return np.append(b[1:], b[0] + TWO_PI)

    @property
    def final_orientations(self) -> np.ndarray:
        """Every orientation any start can end in (sorted)."""
        edges = sorted(set(e for f in self.piece_finals + self.point_finals for e in f))
        return np.sort(self.edge_orientations[edges])

    def _locate(self, theta):
        """Piece index of each θ and whether θ sits on a breakpoint."""
        th = np.mod(np.asarray(theta, dtype=float), TWO_PI)
        b = self.breakpoints
        i = np.searchsorted(b, th, side="right") - 1  # -1 → last piece (wraps)
        i = np.mod(i, len(b))
        d_left = np.abs(np.mod(th - b[i] + math.pi, TWO_PI) - math.pi)
        nxt = (i + 1) % len(b)
        d_right = np.abs(np.mod(th - b[nxt] + math.pi, TWO_PI) - math.pi)
        on = np.where(d_left <= 1e-12, i, np.where(d_right <= 1e-12, nxt, -1))
        return i, on

    def __call__(self, theta):
        """Final orientations for each θ (vectorised): an object array of tuples of angles."""
        th = np.asarray(theta, dtype=float)
        i, on = self._locate(th.reshape(-1))
        out = np.empty(len(i), dtype=object)
        eo = self.edge_orientations
        for m, (ii, oo) in enumerate(zip(i, on)):
            f = self.point_finals[oo] if oo >= 0 else self.piece_finals[ii]
            out[m] = tuple(sorted(float(eo[e]) for e in f))
        return out.reshape(th.shape) if th.shape else out[0]

    def is_unbounded(self, theta) -> np.ndarray:
        """True where the push from θ is not guaranteed to terminate (vectorised)."""
        th = np.asarray(theta, dtype=float)
        i, on = self._locate(th.reshape(-1))
        r = np.where(on >= 0, self.point_unbounded[np.maximum(on, 0)], self.piece_unbounded[i])
        return r.reshape(th.shape)

    def _overlap(self, arcset: ArcSet, tol: float = 1e-9):
        """Which pieces and breakpoints the closed arcs of ``arcset`` meet.

        Returns ``(piece_mask, breakpoint_mask, lo, hi)`` where ``[lo, hi]`` is
        the covered part of each met piece in its unwrapped coordinates
        ``[breakpoints[i], piece_ends[i]]``. Arcs within ``tol`` of a piece
        count as meeting it (a superset, so images stay sound under rounding).
        """
        b = self.breakpoints
        e = self.piece_ends
        plen = e - b
        nb = len(b)
        if arcset.is_full:
            return np.ones(nb, bool), np.ones(nb, bool), b.copy(), e.copy()
        if not arcset.arcs:
            return np.zeros(nb, bool), np.zeros(nb, bool), np.full(nb, np.inf), np.full(nb, -np.inf)
        # every arc against every piece at once (rows: arcs)
        s = np.array([a for a, _ in arcset.arcs])[:, None]
        length = np.array([m for _, m in arcset.arcs])[:, None]
        pb = np.mod(b - s, TWO_PI)                # piece start, relative to the arc start
        pb = np.where(pb > TWO_PI - tol, pb - TWO_PI, pb)   # a start just before s counts as at s
        pe = pb + plen
        bm = np.any(pb <= length + tol, axis=0)
        # the piece's copy at pb: meets [0, L] iff pb < L + tol
        m1 = pb < length + tol
        c1lo = b + np.maximum(0.0, -pb)
        c1hi = b + np.minimum(plen, length - pb)
        # the piece's copy at pb - 2π (pieces running past the arc start): meets iff pe - 2π > -tol
        m2 = pe - TWO_PI > -tol
        c2lo = b + (TWO_PI - pb)
        c2hi = b + np.minimum(plen, length + TWO_PI - pb)
        lo = np.full(nb, np.inf)
        hi = np.full(nb, -np.inf)
        for m, clo, chi in ((m1, c1lo, c1hi), (m2, c2lo, c2hi)):
            clo = np.clip(clo, b, e)
            chi = np.clip(np.maximum(chi, clo), b, e)
            lo = np.minimum(lo, np.min(np.where(m, clo, np.inf), axis=0))
            hi = np.maximum(hi, np.max(np.where(m, chi, -np.inf), axis=0))
        pm = np.any(m1 | m2, axis=0)
        return pm, bm, lo, hi

    # -------------------------------------------------------- public API
    def image(self, arcset: ArcSet) -> ArcSet:
        """Orientation image of a set of initial orientations: a finite set of
        points (degenerate arcs), the flush orientations that can be reached.

        Arcs that straddle breakpoints collect every piece they meet and every
        breakpoint they contain. The image assumes the push terminates; check
        :meth:`bounded` (or :meth:`max_push_distance`) for that.
        """
        if not isinstance(arcset, ArcSet):
            raise InputError("orientations", "must be an ArcSet")
        pm, bm, _, _ = self._overlap(arcset)
        edges = set()
        for i in np.flatnonzero(pm):
            edges.update(self.piece_finals[i])
        for i in np.flatnonzero(bm):
            edges.update(self.point_finals[i])
        return ArcSet.from_arcs([(float(self.edge_orientations[e]),) * 2 for e in sorted(edges)])

    def final_edges(self, arcset: ArcSet) -> tuple[int, ...]:
        """Hull edges that can end flush from the given orientations."""
        pm, bm, _, _ = self._overlap(arcset)
        edges = set()
        for i in np.flatnonzero(pm):
            edges.update(self.piece_finals[i])
        for i in np.flatnonzero(bm):
            edges.update(self.point_finals[i])
        return tuple(sorted(edges))

    def bounded(self, arcset: ArcSet) -> bool:
        """True if the push terminates for every start in ``arcset``, every support and μ."""
        pm, bm, _, _ = self._overlap(arcset)
        return not (np.any(self.piece_unbounded[pm]) or np.any(self.point_unbounded[bm]))

    def unbounded_set(self) -> ArcSet:
        """Closed set of orientations from which termination is not guaranteed."""
        b, e = self.breakpoints, self.piece_ends
        arcs = [(b[i], e[i]) for i in np.flatnonzero(self.piece_unbounded)]
        arcs += [(b[i], b[i]) for i in np.flatnonzero(self.point_unbounded)]
        return ArcSet.from_arcs(arcs)

    def pieces(self, distances: bool = True) -> list[dict]:
        """The map as a list of JSON-friendly rows (one per piece).

        ``distances=False`` skips the (lazy, possibly slow) push distances.
        """
        e = self.piece_ends
        d = self.max_push_distances if distances else np.full(self.n_pieces, np.nan)
        return [dict(start=float(self.breakpoints[i]), end=float(e[i]), contact=int(self.piece_contact[i]),
                     finals=[float(self.edge_orientations[j]) for j in self.piece_finals[i]],
                     cw=bool(self.piece_cw[i]), ccw=bool(self.piece_ccw[i]),
                     unbounded=bool(self.piece_unbounded[i]), max_push_distance=float(d[i]))
                for i in range(self.n_pieces)]

    # ----------------------------------------------------------- distances
    @property
    def max_push_distances(self) -> np.ndarray:
        """Guaranteed maximum fence travel per piece (worst start = the piece's far end; lazy)."""
        if "piece_d" not in self._cache:
            b, e = self.breakpoints, self.piece_ends
            self._cache["piece_d"] = np.array([self._piece_distance(i, b[i], e[i]) for i in range(self.n_pieces)])
        return self._cache["piece_d"]

    @property
    def piece_diverges(self) -> np.ndarray:
        """Per piece: the guaranteed maximum push distance is infinite from **every** start in it,
        decided in closed form (every piece; :meth:`piece_diverges_at` for some).

        A phase after the first of a piece's longest chain (either sense the piece allows) in which
        a pure translation is possible for some friction of the phase's interval, or whose rotation
        sense is not determined (:func:`primitives.fence.divergence.chain_divergence` with
        ``first=False``): those phases start at the flush orientation of the edge just passed, the
        same for every start of the piece, and the distance is a sum over the phases. Exactly the
        phases :meth:`max_push_distance`'s quadrature would call infinite for these reasons, found
        without integrating. False on unbounded pieces (they are ``piece_unbounded``).
        """
        return self.piece_diverges_at(np.arange(self.n_pieces))

    def piece_diverges_at(self, idx) -> np.ndarray:
        """:attr:`piece_diverges` of the pieces ``idx`` (an integer array), each tested once (lazy)."""
        idx = np.asarray(idx, dtype=np.int64).reshape(-1)
        known = self._cache.get("piece_div")
        if known is None:
            known = self._cache["piece_div"] = np.full(self.n_pieces, -1, dtype=np.int8)
        todo = np.unique(idx[known[idx] < 0])
        for i in todo.tolist():
            known[i] = self._diverges_piece(i)
        return known[idx] > 0

    def _diverges_piece(self, i: int) -> bool:
        if self.piece_unbounded[i]:
            return False
        b = float(self.breakpoints[i])
        try:
            return any(chain_divergence(self, i, b, sense, first=False) is not None
                       for ok, sense in ((self.piece_cw[i], -1), (self.piece_ccw[i], +1)) if ok)
        except InputError:   # a phase the geometry rejects: no claim (the quadrature reports it)
            return False

    @property
    def point_diverges(self) -> np.ndarray:
        """Per breakpoint: :attr:`piece_diverges` of either adjacent piece (a start at a breakpoint is
        bounded by both pieces' starts nearest it, :meth:`max_push_distance`)."""
        return self.point_diverges_at(np.arange(self.n_pieces))

    def point_diverges_at(self, idx) -> np.ndarray:
        """:attr:`point_diverges` of the breakpoints ``idx`` (breakpoint ``i`` starts piece ``i``)."""
        idx = np.asarray(idx, dtype=np.int64).reshape(-1)
        return self.piece_diverges_at(idx) | self.piece_diverges_at((idx - 1) % self.n_pieces)

    def diverges(self, arcset: ArcSet) -> bool:
        """True if some start in ``arcset`` meets a piece (or breakpoint) of :attr:`piece_diverges`:
        the guaranteed maximum push distance is then infinite (closed form, no quadrature)."""
        pm, bm, _, _ = self._overlap(arcset)
        return self._diverges_met(pm, bm)

    def _diverges_met(self, pm: np.ndarray, bm: np.ndarray) -> bool:
        return bool(np.any(self.piece_diverges_at(np.flatnonzero(pm)))
                    or np.any(self.point_diverges_at(np.flatnonzero(bm))))

    def distance_terms(self, arcset: ArcSet) -> list[tuple[int, float, float]] | None:
        """The terms whose piece distances :meth:`max_push_distance` maximises over the starts ``arcset``.

        Each term is ``(piece, lo, hi)``: a met piece over its covered range (unwrapped coordinates
        ``[breakpoints[i], piece_ends[i]]``), and for an isolated breakpoint ``b`` (a start on it,
        covering no piece) both adjacent pieces at ``(b, b)``: such a start is bounded by the starts
        of both pieces nearest it. None where a met piece or breakpoint is unbounded (the maximum is
        infinite). :mod:`primitives.fence.refine` refines them by branch and bound.

        Examples
        --------
        >>> import math
        >>> m = fence_push_map([(0, 0), (2, 0), (2, 2), (0, 2)], math.pi / 2, 0.1)
        >>> [(i, round(lo, 6), round(hi, 6)) for i, lo, hi in m.distance_terms(ArcSet.from_arcs([(0.3, 0.5)]))]
        [(0, 0.3, 0.5)]
        >>> m.distance_terms(ArcSet.full()) is None     # the full circle holds unstable equilibria
        True
        """
        pm, bm, lo, hi = self._overlap(arcset)
        if np.any(self.piece_unbounded[pm]) or np.any(self.point_unbounded[bm]):
            return None
        terms = [(int(i), float(lo[i]), float(hi[i])) for i in np.flatnonzero(pm)]
        n = self.n_pieces
        for i in np.flatnonzero(bm & ~pm):
            b = float(self.breakpoints[i])
            terms += [(int(j), b, b) for j in ((i - 1) % n, int(i))]
        return terms

    def max_push_distance(self, arcset: ArcSet) -> float:
        """Guaranteed maximum fence travel (after first contact) over the given starts: the largest
        piece distance over :meth:`distance_terms`.

        ``inf`` if some start may never terminate, NaN if the distance is not
        available (no :mod:`primitives.fence.alignment`).
        """
        terms = self.distance_terms(arcset)
        if terms is None:
            return math.inf
        # a later vertex phase of a met piece diverges (closed form): infinite whatever the start,
        # before any quadrature of the other pieces
        pm, bm, _, _ = self._overlap(arcset)
        if self._diverges_met(pm, bm):
            return math.inf
        best = 0.0
        for term in terms:
            d = self._piece_distance(*term)
            if math.isnan(d) or d == math.inf:   # no number, or the maximum already: the other terms change nothing
                return d
            best = max(best, d)
        return best

    def min_push_distance(self, arcset: ArcSet) -> float:
        """Guaranteed minimum fence travel (after first contact) over the given starts: a lower bound.

        A start's configuration against the fence depends on its orientation only, and within a
        piece the part turns one way, so a start farther from the piece's final edge passes through
        every nearer one: the minimum over the covered starts of a piece is at least the exact
        minimum (:func:`primitives.fence.alignment.fence_alignment`'s ``exact_min``, disk support, the
        map's whole friction interval, first vertex phase only) from the covered start nearest the
        final edge. 0 where a covered start is flush or at a breakpoint, where the sense is not
        unique, or where the distance is not available.
        """
        pm, bm, lo, hi = self._overlap(arcset)
        if np.any(bm & ~pm):
            return 0.0
        b, e = self.breakpoints, self.piece_ends
        g = self.geometry
        best = math.inf
        for i in np.flatnonzero(pm):
            cw, ccw = bool(self.piece_cw[i]), bool(self.piece_ccw[i])
            if cw == ccw or self.piece_translation[i] or self.piece_unbounded[i]:
                return 0.0
            start = float(lo[i] if cw else hi[i])                 # the covered start nearest the final edge
            if (start <= b[i] + 1e-12) if cw else (start >= e[i] - 1e-12):
                return 0.0
            key = ("dmin", int(i), round(start, 12))
            if key not in self._cache:
                r = fence_alignment(g.vertices + np.array(g.cm), start, self.fence_angle, self.mu_c[1],
                                    mu_min=self.mu_c[0], cm=g.cm, contact_vertex=int(self.piece_contact[i]))
                v = float(r.exact_min)
                self._cache[key] = v if math.isfinite(v) and v > 0 else 0.0
            best = min(best, self._cache[key])
        return best if math.isfinite(best) else 0.0

    @staticmethod
    def _distance_key(i: int, lo: float, hi: float, rtol: float | None = None) -> tuple:
        key = ("d", int(i), round(float(lo), 12), round(float(hi), 12))
        return key if rtol is None else ("dc", float(rtol)) + key[1:]

    def _cache_distance(self, i: int, lo: float, hi: float, value: float, rtol: float | None = None) -> None:
        """Remember a :meth:`_piece_distance` computed elsewhere (by a forked process) for the same term (not
        a NaN: :meth:`_piece_distance` does not cache those either)."""
        if not math.isnan(value):
            self._cache.setdefault(self._distance_key(i, lo, hi, rtol), float(value))

    def _piece_distance(self, i: int, lo: float, hi: float, rtol: float | None = None) -> float:
        """Bound on the travel for starts in [lo, hi] within piece ``i`` (unwrapped coordinates).

        ``rtol``: the relative tolerance of the footprint quadratures (default: that of
        :func:`~primitives.fence.alignment.fence_alignment`). A coarser one gives a sound but looser
        bound, sooner (the pruning test of :mod:`primitives.fence.refine`); cached apart.
        """
        if self.piece_unbounded[i]:
            return math.inf
        key = self._distance_key(i, lo, hi, rtol)
        if key in self._cache:
            return self._cache[key]
        total = 0.0
        # the worst start is the covered point farthest from the final edge, up to the piece's end,
        # where two vertices touch the fence: the bound names the piece's contact vertex there
        b, e = self.breakpoints[i], self.piece_ends[i]
        # a worst start at which a translation is possible (the end of the piece touching the
        # translation band) makes the bound diverge (the COR at infinity is in the sketch): inf
        g = self.geometry
        k = int(self.piece_contact[i])
        th_k = self.edge_orientations[k]
        psi_of = lambda th: g.psi_a[k] + float(np.mod(th - th_k + 1e-15, TWO_PI))  # noqa: E731
        p_lo, p_hi = self.phi_range
        if self.piece_cw[i] and psi_of(min(hi, e)) >= p_lo - 1e-12 and min(hi, e) >= e - 1e-12 \
                and psi_of(e) <= p_hi + 1e-12:
            self._cache[key] = math.inf
            return math.inf
        if self.piece_ccw[i] and max(lo, b) <= b + 1e-12 and p_lo - 1e-12 <= psi_of(b) <= p_hi + 1e-12:
            self._cache[key] = math.inf
            return math.inf
        # the closed-form divergence test of every phase of both chains before any quadrature: a
        # translation or an undetermined sense in a later phase makes the whole bound infinite, and
        # the quadratures of the phases before it would be wasted
        try:
            if self.piece_diverges_at([i])[0] or any(
                    chain_divergence(self, i, st, sense) is not None
                    for ok, st, sense in ((self.piece_cw[i], min(hi, e), -1), (self.piece_ccw[i], max(lo, b), +1))
                    if ok):
                self._cache[key] = math.inf
                return math.inf
            if self.piece_cw[i]:
                total = max(total, self._chain_distance(i, min(hi, e), -1, rtol))
            if self.piece_ccw[i]:
                total = max(total, self._chain_distance(i, max(lo, b), +1, rtol))
        except ImportError:  # the COR sketch machinery is not installed
            return math.nan
        except InputError as exc:  # a support the sketch does not handle: no number, not a guess
            self._cache["distance_error"] = str(exc)
            return math.nan
        self._cache[key] = total
        return total

    def _mu_range(self, phi_a: float, phi_b: float) -> tuple[float, float]:
        """Friction sub-interval whose φ* lies in [phi_a, phi_b] (a superset)."""
        mlo, mhi = self.mu_c
        g0 = math.pi / 2 - self.fence_angle
        if g0 == 0.0:
            return (mlo, mhi)
        a, b = sorted((abs(phi_a), abs(phi_b)))
        def mu_of(x, upper):
            if x >= abs(g0) - 1e-15:
                return mhi if upper else math.tan(abs(g0))
            return math.tan(x)
        lo = max(mlo, mu_of(a, False))
        hi = min(mhi, mu_of(b, True))
        if lo > hi:
            lo = hi = min(max(lo, mlo), mhi)
        return (lo, hi)

    def chain_phases(self, i: int, start: float, sense: int):
        """The vertex phases of the longest chain of piece ``i`` from ``start`` in ``sense``.

        Parameters
        ----------
        i : int
            Piece index.
        start : float
            Orientation at first contact (fence frame, radians).
        sense : int
            -1 for clockwise rotation (the contact vertex advances ``k, k+1, ...``), +1 for
            counter-clockwise (``k, k-1, ...``).

        Yields
        ------
        step, vertex, theta, mu : int, int, float, (float, float)
            The phase's index in the chain, its contact vertex, the orientation at which it starts
            (``start`` for the first phase, the flush orientation of the edge just passed after that)
            and the friction sub-interval ``(mu_min, mu_max)`` of the force angles φ* it can see
            (the φ* range of the whole piece for the first phase: a superset for every start in it).
        """
        g = self.geometry
        n = g.n
        k = int(self.piece_contact[i])
        phases = int(self.piece_cw_phases[i] if sense < 0 else self.piece_ccw_phases[i])
        lo, hi = self.phi_range
        b, e = self.breakpoints[i], self.piece_ends[i]
        th_k = self.edge_orientations[k]
        psi_lo = g.psi_a[k] + np.mod(b - th_k, TWO_PI)
        psi_hi = psi_lo + (e - b)
        theta = float(start)
        for step in range(phases):
            if sense < 0:
                vk = (k + step) % n
                p_a = lo if step == 0 and psi_lo < lo else (psi_lo if step == 0 else max(lo, float(np.max(g.psi_b[[(k + s) % n for s in range(step)]]))))
                p_b = hi
                if step > 0:
                    theta = float(self.edge_orientations[(vk - 1) % n])    # edge vk-1 flush: turn about vk
            else:
                vk = (k - step) % n
                p_b = hi if step == 0 and psi_hi > hi else (psi_hi if step == 0 else min(hi, float(np.min(g.psi_a[[(k - 1 - s) % n for s in range(step)]]))))
                p_a = lo
                if step > 0:
                    theta = float(self.edge_orientations[vk])              # edge vk flush: turn about vk
            yield step, vk, theta, self._mu_range(p_a, p_b)

    def _chain_distance(self, i: int, start: float, sense: int, rtol: float | None = None) -> float:
        """Sum of vertex-phase bounds from ``start`` along the longest chain in ``sense``
        (:meth:`chain_phases`), each phase's quadrature to ``rtol`` (None: the default)."""
        g = self.geometry
        total = 0.0
        tol = {} if rtol is None else {"rtol": float(rtol)}
        for _, vk, theta, mu in self.chain_phases(i, start, sense):
            r = fence_alignment(g.vertices + np.array(g.cm), theta, self.fence_angle, mu[1], support=self.support,
                                mu_min=mu[0], cm=g.cm, contact_vertex=vk, need_min=False, **tol)
            val = r.footprint_max if self.support == "footprint" else r.exact_max
            if val is None or not getattr(r, "guaranteed", True):
                return math.inf
            val = float(val)
            if math.isnan(val):
                return math.nan
            total += val
        return total


# --------------------------------------------------------------- builder
@functools.lru_cache(maxsize=1024)
def _cached_map(g: FenceGeometry, alpha: float, mu: tuple[float, float], support: str) -> FencePushMap:
    n = g.n
    lo, hi = force_angle_range(alpha, mu)
    th_edge = flush_orientation(g, np.arange(n), alpha)              # θ_j: edge j flush
    width = np.diff(np.append(g.normal_angles, g.normal_angles[0] + TWO_PI))  # ν_{k+1} − ν_k
    w = np.roll(width, 1)                                            # vertex k spans (θ_k, θ_k + w_k)
    cw_tab, ccw_tab = _cw_tables(g), _ccw_tables(g)
    # candidate cut values of ψ inside each vertex interval: pieces (k, [a, b)) in vertex order
    X = np.unique(np.concatenate([[lo, hi], g.psi_a, g.psi_b]))
    off = X[None, :] - g.psi_a[:, None]                              # θ − θ_k at ψ = x
    valid = (off > _TOL) & (off < w[:, None] - _TOL)
    n_cut = valid.sum(axis=1)
    # cut offsets of each vertex, sorted (X is sorted, so off[k] is too): edges 0, cuts..., w_k
    cut_k = np.repeat(np.arange(n), n_cut)
    cut_off = off[valid]
    m_k = n_cut + 1                                                  # pieces of vertex k
    contact = np.repeat(np.arange(n), m_k)
    first = np.concatenate([[0], np.cumsum(m_k)[:-1]])               # index of each vertex's first piece
    is_flush = np.zeros(len(contact), dtype=bool)
    is_flush[first] = True
    a_ = np.zeros(len(contact))
    a_[~is_flush] = cut_off
    b_ = np.empty(len(contact))
    b_[:-1] = a_[1:]
    last = first + n_cut                                             # each vertex's last piece ends at w_k
    b_[last] = w
    starts = th_edge[contact] + a_
    psis_mid = g.psi_a[contact] + 0.5 * (a_ + b_)
    # one vectorised evaluation: the pieces, the interior cuts, and the contacts of the flush edges
    fk, fpsi = _flush_contacts(np.arange(n), g)
    npc, nct = len(contact), len(cut_k)
    out = _vertex_outcomes(np.concatenate([contact, cut_k, fk]),
                           np.concatenate([psis_mid, g.psi_a[cut_k] + cut_off, fpsi]), lo, hi, cw_tab, ccw_tab)
    cwf, ccwf, cw, ccw, trans, cwr, ccwr, cwl, ccwl = (o[:npc] for o in out)
    c = [o[npc:npc + nct] for o in out]
    fin = cwf | ccwf
    unb = trans | cwr | ccwr
    # point values: flush edges (start of each vertex interval) and interior cuts
    pf_flush, pr_flush = _flush_from(np.arange(n), lo, hi, g, [o[npc + nct:npc + nct + n] for o in out],
                                     [o[npc + nct + n:] for o in out])
    pfin = np.empty_like(fin)
    punb = np.empty(len(contact), dtype=bool)
    pfin[is_flush], punb[is_flush] = pf_flush, pr_flush
    if nct:
        pfin[~is_flush], punb[~is_flush] = c[0] | c[1], c[4] | c[5] | c[6]
    # merge a cut piece into the previous one when nothing changes across the cut (finals, bounds,
    # senses, and the cut's point value equal to the piece's); runs of merged pieces keep their first
    # start and the longest chains
    same = np.zeros(len(contact), dtype=bool)
    same[1:] = (~is_flush[1:] & np.all(fin[1:] == fin[:-1], axis=1) & (unb[1:] == unb[:-1])
                & (cw[1:] == cw[:-1]) & (ccw[1:] == ccw[:-1]) & np.all(pfin[1:] == fin[1:], axis=1)
                & (punb[1:] == unb[1:]))
    keep = np.flatnonzero(~same)
    cwl_m, ccwl_m = np.maximum.reduceat(cwl, keep), np.maximum.reduceat(ccwl, keep)
    order = np.argsort(np.mod(starts[keep], TWO_PI), kind="stable")
    rows = keep[order]
    fin_m, unb_m = fin[rows], unb[rows]
    # point values are at least the union of the two adjacent pieces
    pfin_m = pfin[rows] | np.roll(fin_m, 1, axis=0) | fin_m
    punb_m = punb[rows] | np.roll(unb_m, 1) | unb_m
    bp = np.mod(starts[rows], TWO_PI)

    def finals(M):
        """Row by row, the indices of the True entries (the edge sets), as tuples of ints."""
        r, c = np.nonzero(M)
        return tuple(tuple(x.tolist()) for x in np.split(c, np.searchsorted(r, np.arange(1, len(M)))))

    result = FencePushMap(
        geometry=g, fence_angle=alpha, mu_c=mu, support=support, breakpoints=bp,
        piece_contact=contact[rows].astype(int), piece_finals=finals(fin_m),
        piece_cw=cw[rows].astype(bool), piece_ccw=ccw[rows].astype(bool),
        piece_translation=trans[rows].astype(bool), piece_unbounded=unb_m.astype(bool),
        piece_cw_phases=cwl_m[order].astype(int), piece_ccw_phases=ccwl_m[order].astype(int),
        point_finals=finals(pfin_m), point_unbounded=punb_m.astype(bool),
        edge_orientations=th_edge, phi_range=(lo, hi),
    )
    for a in (result.breakpoints, result.piece_contact, result.piece_cw, result.piece_ccw, result.piece_translation,
              result.piece_unbounded, result.piece_cw_phases, result.piece_ccw_phases, result.point_unbounded,
              result.edge_orientations):
        a.setflags(write=False)
    return result


def fence_push_map(part, fence_angle, mu_c, cm=None, support: str = "disk") -> FencePushMap:
    """Orientation map of a straight fence push over all initial orientations.

    Parameters
    ----------
    part : shapely Polygon, (n, 2) array or FenceGeometry
        The part in its own frame.
    fence_angle : float
        α ∈ (0, π): the fence's front edge relative to its motion (radians).
    mu_c : float or (float, float)
        Pusher–part friction: ``m`` means ``[0, m]``.
    cm : (float, float), optional
        Centre of mass (default: area centroid).
    support : {"disk", "footprint"}
        Support region used for the push distances (the orientation map itself
        holds for every support distribution).

    Returns
    -------
    FencePushMap

    Raises
    ------
    InputError
        Bad polygon, CM outside the part, α outside (0, π), bad friction, unknown support.

    Examples
    --------
    >>> import math
    >>> m = fence_push_map([(0, 0), (3, 0), (0, 1)], math.pi / 2, 0.2)
    >>> len(m.final_orientations) >= 1
    True
    """
    g = fence_geometry(part, cm)
    alpha = check_fence_angle(fence_angle)
    mu = check_mu(mu_c)
    if support not in SUPPORTS:
        raise InputError("support", f"must be one of {SUPPORTS}, got {support!r}")
    return _cached_map(g, alpha, mu, support)
