"""Linear extremes of the polygon-support COR sketch, node after node along a push.

The footprint fence bound (:func:`primitives.fence.alignment.fence_alignment`
with ``support="footprint"``) integrates, over the collision angle β, the
largest and smallest advance rate over the COR sketch whose support region is
the part's own footprint: extremes of ``w · r`` over the sketch, part by part
(:data:`PARTS`). :class:`primitives.mechanics.sketch.polygon.PolygonCORSketch`
answers that for one sketch by searching it afresh; :class:`FootprintSketch`
answers it for a sequence of nearby sketches, each warm-started from the last:
the sketch changes continuously with β, so do its extremal CORs and the
supports of the LPs that prove them.

Same frame, consistency rule and LP as :mod:`primitives.mechanics.sketch.polygon`
(read its module docstring). A COR ``r`` of sense ``s`` and mode ``m`` is in
the sketch iff the interval ``[lo(r), hi(r)]`` of force directions that make
it a COR (:func:`primitives.lp.small.interval`, the support polygon priced
exactly along its edges) meets the admissible arc ``[A0, A1]`` of its mode:
``h1 = hi - A0 >= 0`` and ``h2 = A1 - lo >= 0``. Each LP solve gives both
ends with their gradients in ``r`` (envelope theorem), so a boundary point
comes with its normal.

Method
------
* **Sticking ends** (``x = c_x``): the outermost member along the line,
  searched from the disk sketch's end inward (the footprint's sketch lies in
  the disk's, :class:`primitives.mechanics.sketch.disk.CORSketch`), by Newton
  steps on the active constraint (:func:`_outermost`), started at the end found
  for the previous node.
* **Slipping extremes**: rays from the CM, whose outermost member
  (:meth:`FootprintSketch._ray`) is a boundary point with its normal; the
  polar angle of the extreme is bracketed by the sign of the derivative of
  ``w · r`` along the boundary, and the bracket shrunk by the **sandwich**
  rule: the next ray passes through the intersection of the boundary tangents
  at the bracket's ends, whose value ``U`` bounds the extreme where the boundary
  is convex between them. The extreme of a rectangle's slipping locus is often
  the sharp tip of the locus of an end of the friction interval (where ``h1``
  and the interval's width vanish together); the tangents of its two sides
  meet there, so the same rule converges on it.
* **Seeds**: the angle of the extreme at the previous node, and the angle of
  the disk sketch's extreme of the same part.

Error and its direction
-----------------------
Every reported value is attained by a proven COR (a member by an LP solution
with real support points: a maximum can only be under-reported). Its
``error`` adds the root brackets, the sandwich gap ``U - L`` and the LP's
stopping tolerance carried to the boundary (``_ANGLE_TOL / |grad h|``). The
sandwich gap is a bound only where the boundary is convex between the
bracket's rays, so the direction is ``UNKNOWN``, as for the polygon sketch;
the fence bound also caps every value by the disk sketch's. What the tracker
cannot settle (an unbounded part, a translation, an extreme that is not on
the outer boundary, an LP failure, no convergence) raises :class:`TrackFailure`,
and the caller evaluates that node with :class:`PolygonCORSketch`.
"""
from __future__ import annotations

import math

import numpy as np

from ...lp.small import SmallLPFailure
from ...lp.small import compiled as _compiled
from ...lp.small import interval as _interval
from ..support import _polygon_samples

__all__ = ["FootprintSketch", "TrackFailure", "PARTS"]

_LPFailure = RuntimeError if _compiled is None else _compiled.LPFailure

PARTS = ("stick", "slip_up", "slip_down")

_TWO_PI = 2.0 * math.pi
_ANGLE_TOL = 2e-6
"""Angle (radians) by which an interval end may fall short of the true one (the LP's stall rule,
1e-6 relative in ``tan``, and its pricing): carried to the boundary by the constraint's gradient."""
_RTOL = 1e-9
"""Root brackets, relative to the support's circumradius."""
_ACCEPT = 1e-7
"""A sticking end is accepted from a member whose Newton step to the boundary is this short (relative to
the circumradius): the step, a bound on the gap where the margin is a crossing, pads the value."""
_VTOL = 1e-8
"""Sandwich gap at which a slipping extreme stops, relative to the circumradius."""
_MAX_RAYS = 72
_MAX_ROOT = 40
_COMPILED_SEARCH = True
"""Search along a line (:func:`_outermost` with the margin of :meth:`FootprintSketch._along`) in one call of
the compiled :meth:`primitives.lp._tableau.PolygonLP.outermost` where it is built; the Python search is the
reference (``SENSORLESS_NO_EXT=1``, and where the compiled solve fails), compared by the tests."""


class TrackFailure(RuntimeError):
    """The tracker cannot settle a node (the caller falls back to the single-sketch search)."""


def _wrap(x: float) -> float:
    return (x + math.pi) % _TWO_PI - math.pi


def _inside(V: np.ndarray, x: float, y: float) -> bool:
    """Point in (or on) the polygon ``V`` (crossing number; small polygons)."""
    n = len(V)
    inside = False
    xs, ys = V[:, 0].tolist(), V[:, 1].tolist()
    j = n - 1
    for i in range(n):
        xi, yi, xj, yj = xs[i], ys[i], xs[j], ys[j]
        if (yi > y) != (yj > y):
            xc = xi + (y - yi) * (xj - xi) / (yj - yi)
            if x < xc:
                inside = not inside
            elif x == xc:
                return True
        j = i
    return inside


class _Probe:
    """The force interval at one COR: ends ``lo, hi`` (absolute angles on the branch of ``mid``) and
    their gradients (None for an open end)."""

    __slots__ = ("r", "mid", "lo", "hi", "glo", "ghi")

    def __init__(self, r, mid, lo, hi, glo, ghi):
        self.r, self.mid, self.lo, self.hi, self.glo, self.ghi = r, mid, lo, hi, glo, ghi

    def constraints(self, arc):
        """``(h1, grad h1), (h2, grad h2)`` for the admissible arc ``(A0, A1)`` (grad None: open end)."""
        a0, a1 = arc
        ac = self.mid + _wrap(0.5 * (a0 + a1) - self.mid)
        hw = 0.5 * (a1 - a0)
        return (self.hi - (ac - hw), self.ghi), ((ac + hw) - self.lo, None if self.glo is None else -self.glo)


class _LP:
    """The force-interval LP of one sense on one polygon, warm-started from its previous solve (the compiled
    :class:`primitives.lp._tableau.PolygonLP` when it is built, else :func:`primitives.lp.small.interval`)."""

    __slots__ = ("c", "V", "s", "tiny", "_warm", "n", "failures", "fast")

    def __init__(self, c, V, s, warm=None):
        self.c, self.V, self.s = c, V, int(s)
        self.tiny = 1e-12 * max(1.0, float(np.max(np.abs(V))))
        self._warm = warm
        self.n = 0
        self.failures = 0
        self.fast = None if _compiled is None else _compiled.PolygonLP(c, V, self.s, warm)

    def _pool(self, r):
        """The support's vertices that are not at ``r`` (the reference path's boundary points)."""
        V = self.V
        keep = np.hypot(V[:, 0] - r[0], V[:, 1] - r[1]) > self.tiny
        return V if keep.all() else V[keep]

    @property
    def warm(self):
        return self._warm if self.fast is None else self.fast.warm

    def _solve_fast(self, r, inside):
        got = self.fast.at(float(r[0]), float(r[1]), bool(inside))
        if got is None:
            return None
        lo, hi, glo, ghi = got
        return {-1: lo, 1: hi}, (glo, ghi)

    def _solve(self, c, r, s, w, inside, warm):
        vals, infos = _interval(c, r, s, w, inside, (-1, 1), warm, "grad", self.V)
        if vals[1] is None or vals[-1] is None:
            return None
        self._warm = infos
        if self.fast is not None:
            self.fast.warm = infos
        return vals, (infos[-1].get("grad"), infos[1].get("grad"))

    def outermost(self, p0, d, arc, t_top, t_guess, tol, t_bottom=0.0, accept=0.0, guard=None, fallback=None):
        """:func:`_outermost` on the line ``p0 + t d`` with the margin of the admissible arc ``arc`` by the compiled
        solver (every solve of the search in one call), or None where it is not built (the caller then searches
        on the reference path). ``guard``: ``(sense, y, tol)``, no member where ``sense (r_y - y) <= tol``;
        ``fallback(t)``: the margin at a point whose compiled solve fails (the reference path's recovery).
        Returns ``(res,)`` with ``res`` as :func:`_outermost`'s."""
        if self.fast is None or not _COMPILED_SEARCH:
            return None
        n0 = self.fast.calls
        gs, gy, gt = (0, 0.0, 0.0) if guard is None else guard
        try:
            got = self.fast.outermost(float(p0[0]), float(p0[1]), float(d[0]), float(d[1]), float(arc[0]),
                                      float(arc[1]), float(t_top), float(t_guess), float(tol), float(t_bottom),
                                      float(accept), _MAX_ROOT, int(gs), float(gy), float(gt), fallback)
        finally:
            self.n += self.fast.calls - n0
        if got is None:
            return (None,)
        t_in, t_out, m_in, dm_in, kind, g = got
        return ((t_in, t_out, m_in, dm_in, (kind, g)),)

    def at(self, r, recover: bool = False) -> _Probe | None:
        """The interval at ``r`` (None: no force makes ``r`` a COR of this sense, or ``r`` is the contact).
        ``recover``: the compiled solve at ``r`` has failed (and been counted); the recovery solves alone."""
        c, s = self.c, self.s
        d0, d1 = c[0] - r[0], c[1] - r[1]
        nd2 = d0 * d0 + d1 * d1
        if nd2 <= (1e3 * self.tiny) ** 2:
            return None
        mid = math.atan2(s * d0, -s * d1)
        V = self.V
        inside = _inside(V, float(r[0]), float(r[1]))
        self.n += 0 if recover else 1
        w = None
        try:
            if recover:
                raise SmallLPFailure("the compiled solve failed")
            if self.fast is not None:
                got = self._solve_fast(r, inside)
            else:
                w = self._pool(r)
                got = self._solve(c, r, s, w, inside, self._warm)
        except (SmallLPFailure, _LPFailure):
            if w is None:
                w = self._pool(r)
            # degenerate and ill-conditioned next to a fold: a cold start, then the boundary pool alone
            # (its own inward error); a point no solver settles counts as outside
            self.failures += 1
            try:
                got = self._solve(c, r, s, w, inside, None)
            except SmallLPFailure:
                try:
                    pool = np.vstack([w, _polygon_samples(V, np.asarray(r, dtype=float), 512)])
                    pool = pool[np.hypot(pool[:, 0] - r[0], pool[:, 1] - r[1]) > self.tiny]
                    vals, infos = _interval(c, r, s, pool, inside, (-1, 1), None, "grad")
                    got = None if vals[1] is None or vals[-1] is None else \
                        (vals, (infos[-1].get("grad"), infos[1].get("grad")))
                except SmallLPFailure:
                    return None
        if got is None:
            return None
        vals, (g_lo, g_hi) = got
        gm = np.array([d1, -d0]) / nd2
        glo = None if g_lo is None else gm + np.asarray(g_lo)
        ghi = None if g_hi is None else gm + np.asarray(g_hi)
        return _Probe(np.array(r, dtype=float), mid, mid + vals[-1], mid + vals[1], glo, ghi)


def _outermost(ev, t_top: float, t_guess: float, tol: float, t_bottom: float = 0.0, accept: float = 0.0):
    """The largest ``t`` in ``[t_bottom, t_top]`` whose point is a member, from a guess.

    ``ev(t) -> (m, dm, info)``: a margin (``>= 0`` member; ``-inf`` when nothing is known,
    e.g. the LP is infeasible) and its derivative in ``t`` (None if unknown). Members are assumed
    to form one interval ending at the answer. Newton steps on the margin from the outermost
    member found, bisection on the bracket when they fail. Returns ``(t_in, t_out, m_in, dm_in,
    info_in)`` with ``t_in`` a member and ``t_out`` a non-member or the linear model's root
    (``t_out - t_in <= tol``), or None when no member is found.
    """
    t_in = m_in = dm_in = info_in = None
    t_out = None
    t = min(max(t_guess, t_bottom), t_top)
    step = max(0.02 * (t_top - t_bottom), 64 * tol)
    fails = 0
    power = 1.0          # m ~ (t* - t)^power near the root: 1 for a crossing, 1/2 at a fold
    last = None          # (t, Newton distance) of the previous member
    for _ in range(_MAX_ROOT):
        m, dm, info = ev(t)
        if m >= 0:
            if t_in is None or t > t_in:
                if dm is not None and dm < 0:
                    dist = m / -dm
                    if last is not None and last[1] > dist > 0 and t > last[0]:
                        power = min(max((t - last[0]) / (last[1] - dist), 0.3), 1.5)
                    last = (t, dist)
                t_in, m_in, dm_in, info_in = t, m, dm, info
            if t >= t_top:
                return t_top, t_top, m, dm, info
            fails = 0
        else:
            if t_out is None or t < t_out:
                t_out = t
            if t_in is not None:
                fails += 1
        if t_in is not None:
            pred = t_in + power * m_in / -dm_in if dm_in is not None and dm_in < 0 else math.inf
            if t_out is not None and t_out - t_in <= tol:
                return t_in, t_out, m_in, dm_in, info_in
            if pred - t_in <= max(0.5 * tol, accept) and power >= 0.9:
                return t_in, min(max(pred, t_in + tol), t_out if t_out is not None else math.inf, t_top), \
                    m_in, dm_in, info_in
            hi = t_out if t_out is not None else t_top
            if fails == 0 and pred < hi:
                t_new = max(pred - 0.25 * tol, t_in + 0.25 * tol)
            elif fails <= 1 and t_out is not None:
                t_new = t_in + 0.9 * (t_out - t_in)
            elif t_out is not None:
                t_new = 0.5 * (t_in + t_out)
            else:
                t_new = min(t_in + step, t_top)
                step *= 2
        else:
            # nothing proven yet: Newton inward where the margin is informative, else step inward
            if math.isfinite(m) and dm is not None and dm < 0:
                t_new = min(t + m / -dm - 0.25 * tol, t - 0.25 * tol)
            else:
                t_new = t - step
                step *= 2
            if t <= t_bottom:
                return None
            t_new = max(t_new, t_bottom)
        t = t_new
    if t_in is None:
        return None
    return t_in, t_out if t_out is not None else t_in, m_in, dm_in, info_in


class FootprintSketch:
    """Linear extremes of one polygon-support COR sketch, warm-started from a nearby one.

    Parameters
    ----------
    contact : (2,) array_like
        Contact point relative to the CM (sketch frame, pusher along +x).
    edge_angle : float
        ``alpha`` in ``(0, pi)``.
    nu : (float, float)
        Friction-angle interval (eq. 3).
    polygon : (n, 2) ndarray
        The support polygon (counter-clockwise, CM at the origin).
    w : (2,) array_like
        The linear function ``w · r`` whose extremes are wanted.
    sense : {-1, +1}
        Rotation sense of the CORs considered (the sketch's unanimous sense).
    disk : dict
        The disk sketch's results at the same contact: ``stick`` ``(y_low, y_high)`` and, per part,
        the points of its extremes ``pmin``/``pmax`` ((3, 2) arrays; NaN where empty). They bound and
        seed the searches.
    warm : FootprintSketch, optional
        The sketch of a nearby node: its solutions and LP supports start the searches.

    Notes
    -----
    :meth:`extreme` computes one part's extreme on first use and keeps it (with its search state
    for the next node). ``n_lp`` counts the interval solves.
    """

    def __init__(self, contact, edge_angle, nu, polygon, w, sense, disk, warm=None, beta=None):
        self.beta = None if beta is None else float(beta)
        self.c = np.asarray(contact, dtype=float)
        self.alpha = float(edge_angle)
        self.nu = (float(nu[0]), float(nu[1]))
        self.V = np.ascontiguousarray(polygon, dtype=float)
        x, y = self.V[:, 0], self.V[:, 1]
        nxt = np.concatenate((self.V[1:], self.V[:1]))
        self.ccw = float(np.dot(x, nxt[:, 1]) - np.dot(y, nxt[:, 0])) > 0
        self._E = nxt - self.V          # the edges, vertex e to e + 1 (for _snap)
        self.w = np.asarray(w, dtype=float)
        self.s = int(sense)
        self.disk = disk
        self.a = float(np.max(np.hypot(self.V[:, 0], self.V[:, 1])))
        self.ah = np.array([math.cos(self.alpha), math.sin(self.alpha)])
        phi0 = self.alpha - 0.5 * math.pi
        lo, hi = self.nu
        self.arcs = {"stick": (phi0 - hi, phi0 + hi), "slip_up": (phi0 - hi, phi0 - lo),
                     "slip_down": (phi0 + lo, phi0 + hi)}
        # the loci of the ends of the friction interval, within the slipping zones ("<part>@0", "@1")
        for part in ("slip_up", "slip_down"):
            a0, a1 = self.arcs[part]
            self.arcs[part + "@0"] = (a0, a0)
            self.arcs[part + "@1"] = (a1, a1)
        self.warm = warm
        self.results = {}        # (part, maximize) -> (value, error, point)
        self._cut = {}           # (part, maximize) -> the cutoff its result was found under
        self.state = {}          # (part, maximize) -> search state for the next node
        self.lps = {}            # (part, maximize) -> _LP
        self.n_lp = 0

    # ------------------------------------------------------------ plumbing
    def _lp(self, key) -> _LP:
        lp = self.lps.get(key)
        if lp is None:
            w0 = None
            if self.warm is not None:
                prev = self.warm.lps.get(key)
                if prev is not None and prev.warm is not None:
                    w0 = self._transfer(prev.warm)
            lp = self.lps[key] = _LP(self.c, self.V, self.s, w0)
        return lp

    def _transfer(self, infos):
        """The previous node's LP supports carried onto this node's polygon (the same polygon turned
        about the CM): its boundary points turned with it and snapped onto the boundary (a warm start
        must only offer real support points); the COR-mass friction directions as they are."""
        V0 = self.warm.V
        ang = math.atan2(self.V[0, 1], self.V[0, 0]) - math.atan2(V0[0, 1], V0[0, 0])
        cs, sn = math.cos(ang), math.sin(ang)
        R = np.array([[cs, -sn], [sn, cs]])
        out = {}
        for side, info in infos.items():
            if not isinstance(info, dict):
                continue
            d = dict(info)
            if "w" in info and len(info["w"]):
                d["w"] = _snap(self.V, np.asarray(info["w"], dtype=float).reshape(-1, 2) @ R.T, self._E)
            out[side] = d
        return out

    def _prev(self, key):
        return None if self.warm is None else self.warm.state.get(key)

    def _predict(self, key):
        """The previous node's extreme of ``key`` carried to this node: extrapolated linearly in β from
        the last two nodes that have it (the point only), else the last one's."""
        prev = self._prev(key)
        if prev is None or "p" not in prev:
            return None
        p = np.asarray(prev["p"], dtype=float)
        pp = prev.get("prev")
        if pp is not None and self.beta is not None and prev.get("beta") is not None and \
                pp.get("beta") is not None and prev["beta"] != pp["beta"]:
            f = (self.beta - prev["beta"]) / (prev["beta"] - pp["beta"])
            if abs(f) <= 4.0:
                p = p + f * (p - np.asarray(pp["p"], dtype=float))
        return p

    def _remember(self, key, p, corner=None, shift=0.0):
        prev = self._prev(key)
        keep = None if prev is None else {k: prev[k] for k in ("p", "beta") if k in prev}
        self.state[key] = {"theta": math.atan2(p[1], p[0]), "t": float(np.hypot(*p)), "p": np.array(p),
                           "corner": corner, "shift": shift, "beta": self.beta, "prev": keep}

    def _zones(self, part):
        """Linear zone constraints ``(n, b)`` meaning ``n · r + b > 0`` (sense, and slip direction)."""
        part = part.partition("@")[0]
        s, c, ah = self.s, self.c, self.ah
        out = [(s * ah, -s * float(c @ ah))]                      # s (r - c) . alpha_hat > 0
        if part == "slip_up":
            out.append((np.array([-s, 0.0]), s * float(c[0])))     # -s (r_x - c_x) > 0
        elif part == "slip_down":
            out.append((np.array([s, 0.0]), -s * float(c[0])))     # s (r_x - c_x) > 0
        return out

    def _constraints(self, lp: _LP, part: str, r, recover: bool = False):
        """The LP constraints of ``part`` at ``r``: ``[(h, grad, kind), ...]`` (all ``>= 0``: a member;
        ``grad`` None at an open interval end), or None when no force of the LP's sense makes ``r`` a
        COR. ``h3 = hi - lo`` (the interval's width) vanishes where the interval closes up."""
        p = lp.at(r, recover)
        if p is None:
            return None
        (h1, g1), (h2, g2) = p.constraints(self.arcs[part])
        g3 = None if (p.ghi is None or p.glo is None) else p.ghi - p.glo
        return [(h1, g1, "h1"), (h2, g2, "h2"), (p.hi - p.lo, g3, "h3")]

    @staticmethod
    def _along(cons, d):
        """Margin along the direction ``d`` for :func:`_outermost`: the constraint predicted to fail first
        (smallest ``h / -dh``), or the smallest ``h`` when it is violated; ``(m, dm, (kind, grad))``."""
        if cons is None:
            return -math.inf, None, None
        worst = min(cons, key=lambda q: q[0])
        if worst[0] < 0:
            g = worst[1]
            return worst[0], (None if g is None else float(g @ d)), (worst[2], g)
        best = None
        for h, g, kind in cons:
            if g is None:
                continue
            dh = float(g @ d)
            if dh < 0:
                tcross = h / -dh
                if best is None or tcross < best[0]:
                    best = (tcross, h, dh, kind, g)
        if best is None:
            return worst[0], None, (worst[2], worst[1])
        return best[1], best[2], (best[3], best[4])

    # ------------------------------------------------------------ sticking ends
    def _stick_end(self, low: bool, other: bool = True):
        """``(y, error, point)`` of the lower (``low``) or upper end of the sticking locus, or None if empty.

        Searched from the far end of the disk's sticking locus inward; where that scan steps over a
        short locus, a member found from the other end bounds the search (``other``)."""
        key = ("stick", low)
        ds = self.disk["stick"]
        if ds is None or not (math.isfinite(ds[0]) and math.isfinite(ds[1])):
            raise TrackFailure("the disk sketch's sticking locus is empty or unbounded")
        y_lo_d, y_hi_d = float(ds[0]), float(ds[1])
        cx = float(self.c[0])
        if low:
            y0, dy = y_hi_d, y_lo_d - y_hi_d
        else:
            y0, dy = y_lo_d, y_hi_d - y_lo_d
        if dy == 0.0:
            raise TrackFailure("degenerate disk sticking locus")
        lp = self._lp(key)
        prev = self._prev(key)
        t_guess = 0.999 if prev is None else min(max((prev["y"] - y0) / dy, 0.0), 1.0)
        cy, s = float(self.c[1]), self.s

        dvec = np.array([0.0, dy])

        def ev(t):
            y = y0 + t * dy
            if s * (y - cy) <= 1e-12 * self.a:          # wrong sense: the contact side of the line
                return -math.inf, None, None
            return self._along(self._constraints(lp, "stick", (cx, y)), dvec)

        def search(t_b=0.0):
            tol, acc = _RTOL * self.a / abs(dy), _ACCEPT * self.a / abs(dy)
            got = lp.outermost((cx, y0), (0.0, dy), self.arcs["stick"], 1.0, t_guess, tol, t_b, acc,
                               guard=(s, cy, 1e-12 * self.a), fallback=lambda t: self._along(
                                   self._constraints(lp, "stick", (cx, y0 + t * dy), True), dvec))
            return got[0] if got is not None else _outermost(ev, 1.0, t_guess, tol, t_bottom=t_b, accept=acc)

        res = search()
        if res is None and other:
            far = self._stick_end(not low, other=False)
            if far is not None:
                res = search(min(max((far[0] - y0) / dy, 0.0), 1.0))
        if res is None:
            return None
        t_in, t_out, m_in, dm_in, info = res
        y_in, y_out = y0 + t_in * dy, y0 + t_out * dy
        g = info[1] if info is not None else None
        pad = abs(y_out - y_in)
        if g is not None and abs(g[1]) > 0:
            pad += _ANGLE_TOL / abs(float(g[1]))
        else:
            pad += _RTOL * self.a
        # never beyond the disk's end
        if low:
            pad = min(pad, max(y_in - y_lo_d, 0.0))
        else:
            pad = min(pad, max(y_hi_d - y_in, 0.0))
        self.state[key] = {"y": y_in}
        return y_in, pad, np.array([cx, y_in])

    # ------------------------------------------------------------ rays
    def _ray(self, lp: _LP, part: str, theta: float, t_guess: float, t_top: float, above=None):
        """Outermost member of ``part`` on the ray at ``theta`` from the CM: ``(t_in, pad_t, normal, kind)``
        with the inward normal of the active constraint; when the ray has no member, the zone line
        where it enters the part's zone (``"zone_sense"``, ``"zone_slip"``, or ``"origin"``). ``above``
        ``(gw, c)``: only whether the ray has a member where ``gw · r > c`` (``"member"`` or as above)."""
        u = np.array([math.cos(theta), math.sin(theta)])
        # the zones along the ray: an interval of t
        t_zlo, t_zhi = 0.0, t_top
        zones = self._zones(part)
        zn = zkind = None
        entry = "origin"
        for (n, b), zk in zip(zones, ("zone_sense", "zone_slip")):
            k = float(n @ u)
            if k > 0:
                if -b / k > t_zlo:
                    t_zlo, entry = -b / k, zk
            elif k < 0:
                if -b / k < t_zhi:
                    t_zhi, zn, zkind = -b / k, n, zk
            elif b <= 0:
                return entry
        if above is not None:
            # the part of the ray where gw . r > c
            k = float(above[0] @ u)
            if k > 0:
                t_zlo = max(t_zlo, above[1] / k)
            elif k < 0:
                t_zhi = min(t_zhi, above[1] / k)
            elif above[1] >= 0:
                return entry
        eps = 1e-12 * self.a
        t_zlo += eps
        t_zhi -= eps
        if t_zhi <= t_zlo:
            return entry

        def ev(t):
            return self._along(self._constraints(lp, part, t * u), u)

        t0 = min(max(t_guess, t_zlo), t_zhi)
        got = lp.outermost((0.0, 0.0), u, self.arcs[part], t_zhi, t0, _RTOL * self.a, t_zlo,
                           fallback=lambda t: self._along(self._constraints(lp, part, t * u, True), u))
        res = got[0] if got is not None else _outermost(ev, t_zhi, t0, _RTOL * self.a, t_bottom=t_zlo)
        if res is None:
            return entry
        if above is not None:
            return "member"
        t_in, t_out, m_in, dm_in, info = res
        kind, g = info
        if t_in >= t_zhi and zn is not None and m_in >= 0:
            # the ray leaves the zone first: the zone line is the boundary here
            return t_in, 0.0, zn / np.hypot(*zn), zkind
        if t_out > t_in:
            e = self._edge_between(t_in * u, t_out * u)
            if e is not None:
                # the part ends where the COR leaves the support: inside, a load at the COR itself may
                # take any friction; just outside only the loads next to it, sliding along the edge
                return t_in, (t_out - t_in), self.edge_normal(e), f"edge:{e}"
        if g is None:
            raise TrackFailure("open interval end at a boundary point")
        ng = float(np.hypot(*g))
        if ng == 0.0:
            raise TrackFailure("zero gradient at a boundary point")
        # the LP's angular tolerance carried to the boundary, along the normal (measured along the ray)
        pad = (t_out - t_in) + _ANGLE_TOL / ng / max(abs(float(g @ u)) / ng, 1e-3)
        return t_in, pad, g / ng, kind

    # ------------------------------------------------------------ slipping extremes
    def _slip_extreme(self, part: str, maximize: bool, cutoff: float = -math.inf):
        """``(value, error, point)`` of the extreme of ``w . r`` over a slipping part, or None if it is empty.

        The part is the union over the friction interval of the loci of its cone edge. Its extreme is
        on the locus of an end of the interval or on the envelope of the loci between them, and the
        loci of the two ends can each give a local extreme of the union (two lobes). So besides the
        search over the union, each end's locus is searched (:class:`_SlipSearch`, each tracked from
        node to node), and the best is taken. A search whose extreme is where the part meets the
        sticking line (a point of the sticking locus: a limit of slipping CORs with admissible forces)
        is bounded by the sticking part's extreme and reported as that. ``cutoff`` (in the sense of the
        extreme, ``±(w . r)``): a search stops refining once its sandwich bound is below it (see
        :meth:`extreme`)."""
        best = None
        bound = -math.inf
        sg = 1.0 if maximize else -1.0
        first = _SlipSearch(self, part, maximize, cutoff=cutoff)
        found = [first.run()]
        if self.nu[0] < self.nu[1] and found[0] is not None and not found[0][3]:
            # the loci of the interval's two ends can each give a local extreme (a lobe of the union):
            # the other one, found by rays past the first (or tracked from the previous node)
            found.append(_SlipSearch(self, part, maximize, lobe=first, cutoff=cutoff).run())
        for got in found:
            if got is None:
                continue
            v, err, p, dominated = got
            if dominated:
                if self.nu[1] == 0.0:
                    # without friction the slipping part was seen to reach past its corner with the
                    # sticking line (the 2 x 2 square on a 67 deg fence at mu = 0, docs/findings.md)
                    raise TrackFailure("a slipping extreme at the sticking line, friction 0")
                vs, es, ps = self.extreme("stick", maximize)
                if not math.isfinite(vs):
                    raise TrackFailure("a slipping part meets an empty sticking locus")
                v, err, p = vs, es, ps
            bound = max(bound, sg * v + err)
            if best is None or sg * v > sg * best[0]:
                best = (v, err, p)
        if best is None:
            return None
        v, _, p = best
        return v, max(bound - sg * v, 0.0), p

    def _corner_from(self, lp: _LP, part: str, x, kinds, gw):
        """:meth:`_vertex` from a point that may lie outside the part: pulled towards the CM until it is a
        member (a few tries), then the corner's Newton iteration."""
        x = np.asarray(x, dtype=float)
        zones = self._zones(part)
        for f in (1.0, 0.999, 0.99, 0.95):
            y = f * x
            if not all(float(n @ y) + b > 0 for n, b in zones):
                continue
            cons = self._constraints(lp, part, y)
            if cons is not None and min(q[0] for q in cons) >= 0:
                return self._vertex(lp, part, y, kinds, gw)
        return None

    def edge_normal(self, e: int) -> np.ndarray:
        """Inward unit normal of the support's edge ``e`` (from vertex ``e`` to ``e + 1``)."""
        E = self.V[(e + 1) % len(self.V)] - self.V[e]
        n = np.array([-E[1], E[0]]) / float(np.hypot(*E))
        return n if self.ccw else -n

    def _edge_between(self, p, q):
        """The support edge the segment ``p``-``q`` crosses where ``p`` is in the support and ``q`` is not."""
        V = self.V
        if not (_inside(V, float(p[0]), float(p[1])) and not _inside(V, float(q[0]), float(q[1]))):
            return None
        d = q - p
        best = None
        for e in range(len(V)):
            a, b = V[e], V[(e + 1) % len(V)]
            E = b - a
            den = d[0] * E[1] - d[1] * E[0]
            if den == 0.0:
                continue
            w = a - p
            t = (w[0] * E[1] - w[1] * E[0]) / den
            u = (w[0] * d[1] - w[1] * d[0]) / den
            if -1e-9 <= t <= 1.0 + 1e-9 and -1e-9 <= u <= 1.0 + 1e-9 and (best is None or t < best[0]):
                best = (t, e)
        return None if best is None else best[1]

    def _linear(self, kind: str):
        """``(n, b)`` of a linear constraint ``n · r + b >= 0``: a support edge ``edge:e``, or None."""
        if kind.startswith("edge:"):
            e = int(kind[5:])
            n = self.edge_normal(e)
            return n, -float(n @ self.V[e])
        return None

    def _vertex(self, lp: _LP, part: str, start, kinds, gw):
        """The corner where the constraints ``kinds`` (two of h1, h2, h3) vanish together, if it is a local
        maximum of ``gw . r`` over the part: ``(point, value, pad)`` with the point a proven member next
        to the corner, or None.

        Damped Newton on the two constraints from the member ``start``, aimed a little inside
        (``h = _RTOL a |grad h|``) so that every iterate can be proven; then the KKT condition
        ``gw = -(m1 grad h1 + m2 grad h2)`` with ``m1, m2 >= 0``. ``pad`` is ``gw`` at the linear
        model's corner (``h = 0``) minus the value, plus the LP tolerance carried to the corner."""
        x = np.asarray(start, dtype=float)
        tol = _RTOL * self.a
        zones = self._zones(part)
        cons = None
        last = None
        for _ in range(16):
            cons = self._constraints(lp, part, x)
            if cons is None:
                return None
            cd = {k: (h, g) for h, g, k in cons}
            for k in kinds:
                lin = self._linear(k)
                if lin is not None:
                    cd[k] = (float(lin[0] @ x) + lin[1], lin[0])
            (h1, g1), (h2, g2) = cd[kinds[0]], cd[kinds[1]]
            if g1 is None or g2 is None:
                return None
            J = np.array([g1, g2])
            if abs(np.linalg.det(J)) < 1e-12 * float(np.hypot(*g1) * np.hypot(*g2)):
                return None
            e1, e2 = tol * float(np.hypot(*g1)), tol * float(np.hypot(*g2))
            d = np.linalg.solve(J, np.array([e1 - h1, e2 - h2]))
            last = (x, np.linalg.solve(J, np.array([-h1, -h2])), J, cd)
            if float(np.hypot(*d)) <= tol:
                break
            for _ in range(10):
                y = x + d
                if all(float(n @ y) + b > 0 for n, b in zones + [lin for lin in map(self._linear, kinds) if lin]):
                    cy = self._constraints(lp, part, y)
                    if cy is not None and min(q[0] for q in cy) >= 0:
                        x = y
                        break
                d = 0.5 * d
            else:
                return None
        else:
            return None
        x, d0, J, cd = last
        # KKT at the corner: gw + m1 g1 + m2 g2 = 0, m >= 0
        mult = np.linalg.solve(J.T, -gw)
        if np.any(mult < -1e-9 * float(np.hypot(*gw))):
            return None
        v = float(gw @ x)
        pad = max(float(gw @ d0), 0.0)
        for k in kinds:
            if self._linear(k) is not None:
                continue
            g = cd[k][1]
            pad += _ANGLE_TOL / float(np.hypot(*g)) * abs(float(gw @ g)) / float(np.hypot(*g))
        return x, v, pad

    # ------------------------------------------------------------ public
    def extreme(self, part: str, maximize: bool, cutoff: float = -math.inf):
        """``(value, error, point)`` of the max (or min) of ``w · r`` over one part; ``value`` is
        ``-inf`` (``+inf`` for a minimum) when the part is empty. ``error`` is outward.

        ``cutoff``: a value in the sense of the extreme (``w · r`` for a maximum, ``-w · r`` for a minimum)
        that another part already attains. A slipping part's search stops refining once the sandwich bound
        of its extreme is below it: the part cannot decide the sketch's extreme, and ``value + error``
        still bounds the part (only less tightly). A result found under a cutoff serves later calls with
        the same or a higher one; a lower one searches again."""
        key = (part, maximize)
        got = self.results.get(key)
        if got is not None and self._cut.get(key, -math.inf) <= cutoff:
            return got
        if part == "stick":
            # min of w . r over the sticking line is at y_low if w_y > 0 (sin(alpha) > 0 for w = alpha_hat)
            low = (self.w[1] > 0) != maximize
            r = self._stick_end(low)
            if r is not None:
                y, pad, p = r
                r = (float(self.w @ p), pad * abs(float(self.w[1])), p)
        else:
            r = self._slip_extreme(part, maximize, cutoff)
        if r is None:
            r = (-math.inf if maximize else math.inf, 0.0, np.array([math.nan, math.nan]))
        self.results[key] = r
        self._cut[key] = cutoff if part != "stick" else -math.inf
        return r

    @property
    def lp_count(self) -> int:
        return sum(lp.n for lp in self.lps.values())


class _SlipSearch:
    """The extreme of ``gw · r`` (``gw = ±w``) over one slipping part of a :class:`FootprintSketch`.

    Rays from the CM give boundary points with their normals (:meth:`FootprintSketch._ray`). From
    the previous node's answer, in order: a corner (:meth:`FootprintSketch._vertex` from the
    predicted point); a part that ended at the sticking line or had vanished (checked by the rays
    through the predicted point and the disk's extreme); else the general search: seeds, a bracket
    ``(lo, mid, hi)`` in the polar angle with ``mid`` the best value, shrunk by the sandwich rule, a
    corner solve where ``mid``'s neighbour lies on another constraint, and half-way probes towards a
    side where the part ends.
    """

    def __init__(self, sk: FootprintSketch, part: str, maximize: bool, lobe=None, cutoff: float = -math.inf):
        self.sk, self.part = sk, part
        self.cutoff = float(cutoff)   # stop refining once the sandwich bound is below (FootprintSketch.extreme)
        self.lobe = lobe            # the search of the other lobe: the first search
        self.key = (part, maximize) if lobe is None else (part, maximize, 2)
        self.sg = 1.0 if maximize else -1.0
        self.gw = self.sg * sk.w
        self.lp = sk._lp(self.key)
        self.prev = sk._prev(self.key)
        self.pred = sk._predict(self.key)
        dp = sk.disk["pmax" if maximize else "pmin"][PARTS.index(part.partition("@")[0])]
        self.dp = dp if np.all(np.isfinite(dp)) else None
        self.rays = {}
        self.best_ray = None
        self.t_top = None
        self.side = 0.0          # where the extreme is at the sticking line: the sense of theta towards it

    # ------------------------------------------------------------ rays
    def ray(self, theta: float, t_guess: float):
        theta = float(theta)
        got = self.rays.get(theta)
        if got is not None:
            return got
        if len(self.rays) >= _MAX_RAYS:
            raise TrackFailure("slipping extreme: too many rays")
        res = self.sk._ray(self.lp, self.part, theta, t_guess, self.t_top)
        if isinstance(res, str):
            out = {"theta": theta, "empty": res, "val": -math.inf}
        else:
            t_in, pad_t, nrm, kind = res
            u = np.array([math.cos(theta), math.sin(theta)])
            up = np.array([-u[1], u[0]])
            p = t_in * u
            gw = self.gw
            nu_ = float(nrm @ u)
            if abs(nu_) < 1e-12:
                D = math.copysign(math.inf, float(gw @ up))
            else:
                D = float(gw @ (-t_in * float(nrm @ up) / nu_ * u + t_in * up))
            out = {"theta": theta, "t": t_in, "p": p, "val": float(gw @ p), "pad": pad_t * abs(float(gw @ u)),
                   "n": nrm, "D": D, "kind": kind}
        self.rays[theta] = out
        return out

    @staticmethod
    def member(q) -> bool:
        return q is not None and "empty" not in q

    def _seeds(self):
        seeds = []
        prev, pred = self.prev, self.pred
        if pred is not None:
            seeds.append((math.atan2(pred[1], pred[0]), float(np.hypot(*pred))))
        elif prev is not None and "theta" in prev:
            seeds.append((prev["theta"], prev["t"]))
        if self.dp is not None:
            seeds.append((math.atan2(self.dp[1], self.dp[0]), 0.98 * float(np.hypot(*self.dp))))
        return seeds

    # ------------------------------------------------------------ result
    def _finish(self, p, value, err, dominated=False, corner=None, empty=False, where=None):
        sk, prev = self.sk, self.prev
        if p is not None:
            th = math.atan2(p[1], p[0])
            near = [q for q in self.rays.values() if self.member(q)]
            self.best_ray = max(near, key=lambda q: q["val"]) if near else {"theta": th, "t": float(np.hypot(*p))}
        if empty:
            if where is None and prev is not None and "theta" in prev:
                where = (prev["theta"], prev["t"])
            sk.state[self.key] = {"empty": True}
            if where is not None:
                sk.state[self.key]["where"] = where
            return None
        theta = math.atan2(p[1], p[0])
        shift = 0.0 if prev is None or "theta" not in prev else _wrap(theta - prev["theta"])
        sk._remember(self.key, p, corner, shift)
        sk.state[self.key]["dominated"] = dominated
        sk.state[self.key]["side"] = self.side
        return self.sg * value, err, p, dominated

    # ------------------------------------------------------------ the search
    def _lobe_seed(self):
        """A ray on the other end's constraint past the first search's extreme (steps of 0.5 to 8 degrees
        both ways), the best one, or None."""
        first = self.lobe
        m = first.best_ray
        if m is None or m.get("kind") not in ("h1", "h2"):
            return None
        other = "h2" if m["kind"] == "h1" else "h1"
        best = None
        for d in np.radians([0.5, 1.0, 2.0, 4.0, 8.0]):
            for sgn in (-1.0, 1.0):
                q = self.ray(m["theta"] + sgn * d, m["t"])
                if self.member(q) and q["kind"] == other and (best is None or q["val"] > best["val"]):
                    best = q
        return best

    def run(self):
        sk = self.sk
        if self.lobe is not None:
            self.t_top = self.lobe.t_top
            if self.prev is not None and self.prev.get("absent") and self.pred is None:
                sk.state[self.key] = {"absent": True}
                return None
            seeds = self._seeds()[:1] if self.pred is not None else []
            if not seeds:
                q = self._lobe_seed()
                if q is None:
                    sk.state[self.key] = {"absent": True}
                    return None
                seeds = [(q["theta"], q["t"])]
            best = None
            for th, tg in seeds:
                q = self.ray(th, tg)
                if self.member(q) and (best is None or q["val"] > best["val"]):
                    best = q
            if best is None:
                sk.state[self.key] = {"absent": True}
                return None
            return self._refine(*self._bracket(best))
        seeds = self._seeds()
        if not seeds:
            return None
        t_seed = max(t for _, t in seeds)
        self.t_top = max(1.05 * float(np.hypot(*self.dp)) + 0.05 * sk.a if self.dp is not None
                         else 4.0 * max(sk.a, float(np.hypot(*sk.c))), 1.05 * t_seed)
        got = self._fast()
        if got is not None:
            return got
        best = None
        for th, tg in seeds:
            q = self.ray(th, tg)
            if self.member(q) and (best is None or q["val"] > best["val"]):
                best = q
        if best is None:
            # a member found by the checks of the fast path (around where the part vanished) starts the search
            best = max((q for q in self.rays.values() if self.member(q)), key=lambda q: q["val"], default=None)
        if best is None:
            best = self._scan(t_seed)
            if best is None:
                # as the single-sketch search concludes: no ray finds a member, the part is empty (a
                # part found at the previous node has vanished: it shrinks continuously with β)
                return self._finish(None, None, None, empty=True)
        return self._refine(*self._bracket(best))

    def _fast(self):
        """The previous node's kind of answer, checked here; None to search."""
        prev, pred, sk = self.prev, self.pred, self.sk
        if prev is None:
            return None
        if prev.get("corner") is not None and pred is not None:
            got = sk._corner_from(self.lp, self.part, pred, prev["corner"], self.gw)
            if got is not None and got[1] > 0.0:
                x, v, pad = got
                return self._finish(x, v, pad, corner=prev["corner"])
            return None
        checks = []
        if pred is not None:
            checks.append((math.atan2(pred[1], pred[0]), float(np.hypot(*pred))))
        if self.dp is not None:
            checks.append((math.atan2(self.dp[1], self.dp[0]), 0.98 * float(np.hypot(*self.dp))))
        if prev.get("empty"):
            # vanished at the previous node: still so if the rays around where it was, and through the
            # disk's extreme, find nothing
            if "where" in prev:
                checks.insert(0, prev["where"])
            offs = np.radians([-1.0, 0.0, 1.0])
            rays = [self.ray(th + d, t) for th, t in checks for d in offs]
            if checks and not any(self.member(q) for q in rays):
                return self._finish(None, None, None, empty=True, where=prev.get("where"))
            return None
        if prev.get("dominated") and pred is not None:
            # ended at the sticking line: still so if the boundary at the predicted point rises towards
            # it and the disk's extreme's ray does no better than the sticking part
            vs, es, ps = sk.extreme("stick", self.sg > 0)
            if not math.isfinite(vs):
                return None
            bound = self.sg * vs + es + _VTOL * sk.a
            th_c, t_c = checks[0]
            q0 = self.ray(th_c, t_c)
            if not self.member(q0) or q0["val"] > bound:
                return None
            # a bracket of the local extreme around the predicted angle, one end on the sticking line
            # (the zone's edge is the outer boundary there) or at the part's end next to it
            q1 = None
            for dth in (2e-3, 8e-3):
                q1 = self.ray(th_c + math.copysign(dth, q0["D"]), t_c)
                if not self.member(q1) or q1["D"] * q0["D"] < 0:
                    break
            if self.member(q1):
                if q1["val"] > bound or q1["D"] * q0["D"] >= 0 or "zone_slip" not in (q0["kind"], q1["kind"]):
                    return None
            elif q1["empty"] != "zone_slip":
                return None
            if len(checks) > 1:
                qd = self.ray(*checks[1])
                if self.member(qd) and qd["val"] > bound:
                    return None
            return self._finish(ps, vs * self.sg, es, dominated=True)
        return None

    def _scan(self, t_seed):
        """The seeds miss the part (it can be a sliver of the disk's): rays around the predicted angle, around
        the disk's extreme, then over the half-plane where ``gw · r > 0``; the best member or None. With a
        cutoff (:meth:`FootprintSketch.extreme`, else the sticking part's extreme where it is not empty) a
        ray is searched only where ``gw · r`` exceeds it, and
        searched whole where it has a member there: a part with no member above the cutoff is reported
        empty (it cannot decide the sketch's extreme)."""
        th_w = math.atan2(self.gw[1], self.gw[0])
        scan = []
        if self.pred is not None:
            scan += list(math.atan2(self.pred[1], self.pred[0]) + np.radians(np.linspace(-2.0, 2.0, 9)))
        if self.dp is not None:
            scan += list(math.atan2(self.dp[1], self.dp[0]) + np.radians(np.linspace(-10.0, 10.0, 21)))
        scan += list(th_w + np.linspace(-0.5 * math.pi, 0.5 * math.pi, 33)[1:-1])
        best = None
        cut = self.cutoff
        if not math.isfinite(cut) and self.lobe is None:
            # the sticking part's extreme (a few interval solves, needed by the caller anyway) is attained
            try:
                vs, _, _ = self.sk.extreme("stick", self.sg > 0)
                cut = self.sg * vs
            except TrackFailure:        # no sticking locus in the disk's sketch: no cutoff
                pass
        above = (self.gw, cut) if math.isfinite(cut) else None
        for th in scan:
            if above is not None and float(th) not in self.rays:
                if len(self.rays) >= _MAX_RAYS:
                    raise TrackFailure("slipping extreme: too many rays")
                if self.sk._ray(self.lp, self.part, float(th), t_seed, self.t_top, above) != "member":
                    continue
            q = self.ray(th, t_seed)
            if self.member(q) and (best is None or q["val"] > best["val"]):
                best = q
        return best

    def _bracket(self, best):
        """``(lo, mid, hi, theta_lo, theta_hi)`` with ``mid`` the best value, by steps from ``best``."""
        val = self._val
        prev = self.prev
        sh = 0.0 if prev is None else abs(prev.get("shift", 0.0))
        h = 0.01 if sh == 0.0 else min(max(0.3 * sh, 3e-4), 0.05)
        d = 1.0 if not (best["D"] < 0) else -1.0
        m_ = best
        x_ = self.ray(m_["theta"] + d * h, m_["t"])
        if val(x_) <= val(m_):
            y_ = self.ray(m_["theta"] - d * h, m_["t"])
            if val(y_) <= val(m_):
                trip = (y_, m_, x_, m_["theta"] - d * h, m_["theta"] + d * h)
                return trip if d > 0 else (x_, m_, y_, m_["theta"] + d * h, m_["theta"] - d * h)
            d, prev_, cur = -d, m_, y_
        else:
            prev_, cur = m_, x_
        for _ in range(16):
            h *= 2.0
            th_n = cur["theta"] + d * h
            nxt = self.ray(th_n, cur["t"])
            if val(nxt) <= val(cur):
                if d > 0:
                    return prev_, cur, nxt, prev_["theta"], th_n
                return nxt, cur, prev_, th_n, prev_["theta"]
            prev_, cur = cur, nxt
        raise TrackFailure("slipping extreme: no bracket")

    @staticmethod
    def _val(q):
        return -math.inf if q is None else q["val"]

    def _side_bound(self, q, thq, m_, side):
        """Sandwich bound of one side of the bracket: ``(U, side, next angle, lo, hi)``."""
        lo_t, hi_t = (thq, m_["theta"]) if side == 0 else (m_["theta"], thq)
        if not self.member(q):
            return math.inf, side, 0.5 * (lo_t + hi_t), lo_t, hi_t
        X = _tangent_meet(q["p"], q["n"], m_["p"], m_["n"])
        if X is None and float(q["n"] @ m_["n"]) > 0 and \
                abs(float(q["n"] @ (m_["p"] - q["p"]))) <= 1e-7 * float(np.hypot(*(m_["p"] - q["p"]))):
            # parallel tangents through both points: a straight piece, linear gw along it
            return max(q["val"], m_["val"]), side, 0.5 * (lo_t + hi_t), lo_t, hi_t
        if X is not None:
            thx = lo_t + _wrap(math.atan2(X[1], X[0]) - lo_t)
            if lo_t < thx < hi_t:
                return max(float(self.gw @ X), m_["val"]), side, thx, lo_t, hi_t
        return math.inf, side, 0.5 * (lo_t + hi_t), lo_t, hi_t

    def _refine(self, a_, m_, b_, tha, thb):
        sk = self.sk
        vtol = _VTOL * sk.a
        U = math.inf
        tried = set()
        rising = 0
        for _ in range(_MAX_RAYS):
            if m_["kind"] == "zone_slip":
                # at the sticking line: the sticking part bounds it
                self.side = 1.0 if m_["D"] > 0 else -1.0
                break
            if m_["kind"] == "zone_sense":
                raise TrackFailure("slipping extreme at the zone edge where the rotation rate diverges")
            ends = [(side, q, thq) for side, q, thq in ((0, a_, tha), (1, b_, thb))
                    if q is not None and "empty" in q and (thq - m_["theta"]) * m_["D"] > 0]
            if ends:
                # the boundary rises towards the side where the part ends: probe half-way there; where it
                # keeps rising twice, or the gap is closed, the extreme is the corner with the zone line
                side, q, thq = ends[0]
                if abs(thq - m_["theta"]) <= 1e-7 or rising >= 2:
                    if q["empty"] == "zone_slip":
                        m_ = dict(m_, kind="zone_slip")
                        self.side = math.copysign(1.0, thq - m_["theta"])
                        break
                    raise TrackFailure(f"slipping part ends at {q['empty']}")
                th_p = m_["theta"] + 0.5 * (thq - m_["theta"])
                nq = self.ray(th_p, m_["t"])
                if not self.member(nq):
                    tha, thb = (th_p, thb) if side == 0 else (tha, th_p)
                elif nq["val"] >= m_["val"]:
                    rising = rising + 1 if nq["D"] * m_["D"] > 0 else 0
                    if side == 0:
                        b_, thb, m_ = m_, m_["theta"], nq
                    else:
                        a_, tha, m_ = m_, m_["theta"], nq
                else:
                    rising = 0
                    if side == 0:
                        a_, tha = nq, th_p
                    else:
                        b_, thb = nq, th_p
                continue
            rising = 0
            # the boundary rises towards a neighbour on the sticking line (the zone's edge): the extreme
            # is the corner on that line, a point of the sticking locus
            if any(self.member(q) and q["kind"] == "zone_slip" and (thq - m_["theta"]) * m_["D"] > 0
                   for q, thq in ((a_, tha), (b_, thb))):
                m_ = dict(m_, kind="zone_slip")
                self.side = 1.0 if m_["D"] > 0 else -1.0
                break
            # a neighbour on another constraint: the extreme may be the corner where the two meet
            def cornerable(k):
                return k in ("h1", "h2", "h3") or k.startswith("edge:")

            others = [q for q in (a_, b_) if self.member(q) and q["kind"] != m_["kind"] and cornerable(q["kind"])]
            if others and cornerable(m_["kind"]):
                pair = tuple(sorted((m_["kind"], others[0]["kind"])))
                if pair not in tried:
                    tried.add(pair)
                    corner = sk._vertex(self.lp, self.part, m_["p"], pair, self.gw)
                    if corner is not None:
                        x, v, pad = corner
                        if v <= 0.0:
                            raise TrackFailure("slipping extreme not on the outer boundary")
                        return self._finish(x, v, pad, corner=pair)
            bounds = [self._side_bound(a_, tha, m_, 0), self._side_bound(b_, thb, m_, 1)]
            U = max(b[0] for b in bounds)
            if U - m_["val"] <= max(vtol, 2e-7 * abs(m_["val"])) or thb - tha <= 1e-9 or U < self.cutoff:
                break
            _, side, thx, lo_t, hi_t = max(bounds, key=lambda b: (b[0], b[4] - b[3]))
            wdt = hi_t - lo_t
            thx = min(max(thx, lo_t + 0.05 * wdt), hi_t - 0.05 * wdt)
            if float(thx) in self.rays or abs(thx - m_["theta"]) <= 1e-12:
                break                      # converged to the resolution of the angle
            nq = self.ray(thx, m_["t"])
            if self._val(nq) > m_["val"]:
                if side == 0:
                    b_, thb, m_ = m_, m_["theta"], nq
                else:
                    a_, tha, m_ = m_, m_["theta"], nq
            elif side == 0:
                a_, tha = nq, thx
            else:
                b_, thb = nq, thx
        else:
            raise TrackFailure("slipping extreme: the sandwich did not converge")
        dominated = m_["kind"] == "zone_slip"
        L = m_["val"]
        if L <= 0.0:
            raise TrackFailure("slipping extreme not on the outer boundary")
        if not math.isfinite(U) or dominated:
            U = L
        err = max(U - L, 0.0) + m_["pad"] + max(a_.get("pad", 0.0) if a_ is not None else 0.0,
                                                b_.get("pad", 0.0) if b_ is not None else 0.0)
        return self._finish(m_["p"], L, err, dominated=dominated)


def _snap(V: np.ndarray, pts: np.ndarray, E: np.ndarray | None = None) -> np.ndarray:
    """The nearest points of the polygon ``V``'s boundary to ``pts`` (``E``: its edges, ``V[e + 1] - V[e]``)."""
    if E is None:
        E = np.roll(V, -1, axis=0) - V
    rel = pts[:, None, :] - V[None, :, :]
    t = np.clip(np.einsum("pei,ei->pe", rel, E) / np.einsum("ei,ei->e", E, E)[None, :], 0.0, 1.0)
    proj = V[None, :, :] + t[..., None] * E[None, :, :]
    k = np.argmin(np.hypot(proj[..., 0] - pts[:, None, 0], proj[..., 1] - pts[:, None, 1]), axis=1)
    return proj[np.arange(len(pts)), k]


def _tangent_meet(p1, n1, p2, n2):
    """Intersection of the lines through ``p1``, ``p2`` normal to ``n1``, ``n2`` (None if parallel)."""
    det = n1[0] * n2[1] - n1[1] * n2[0]
    if abs(det) < 1e-9:
        return None
    b1 = float(n1 @ p1)
    b2 = float(n2 @ p2)
    return np.array([(b1 * n2[1] - b2 * n1[1]) / det, (n1[0] * b2 - n2[0] * b1) / det])
