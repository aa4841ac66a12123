"""The polygon-support COR sketch's first search: the test reference for the shipped fast path.

:class:`LegacyPolygonCORSketch` is :class:`primitives.mechanics.sketch.polygon.PolygonCORSketch`
with the method of that module's docstring ("Method and error direction", the first part): force
intervals from the column-generation LP
(:func:`primitives.mechanics.locus.force_interval.force_interval_lp`) instead of the warm-started
five-row simplex; sticking ends by a scan of ``n_stick`` points from the disk sketch's end inward,
then bisection; slipping extremes from the ``n_rays`` best of 48 polar-angle bins of the disk
sketch's boundary samples, each ray scanned from outside (8 points) and bisected, then ``n_refine``
rounds of two rays half-way to the best ray's nearest neighbours. The same outward rounding (the
4x-pool step, rounded to the first unproven step) and the same disk cap. About 200-700 membership
LPs a sketch: only the tests use it (``tests/primitives/test_cor_sketch_polygon.py``), to check
that the fast path's padded extremes reach every value this search proves.

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object, Part 2: Contact
Friction", CMU-RI-TR-86-7, 1986, sections 2-3 (eqs. 1-3), figures 3-2 to 3-6.
"""
from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from primitives.mechanics.locus.force_interval import force_interval_lp
from primitives.mechanics.sketch import polygon as _poly
from primitives.mechanics.sketch.polygon import PolygonCORSketch

__all__ = ["LegacyPolygonCORSketch"]

_TWO_PI = 2.0 * math.pi
_N_BINS = 48      # polar-angle bins of the disk sketch's slipping boundary samples
_N_SCAN = 8       # scan points of a ray


class LegacyPolygonCORSketch(PolygonCORSketch):
    """:class:`PolygonCORSketch` searched by the first (slow) method; same parameters, and ``n_stick``.

    Parameters
    ----------
    contact, edge_angle, mu_c, support, n_rays, tol, n_pool, n_refine
        As :class:`PolygonCORSketch` (here all ``n_rays`` best bins are searched, and ``n_refine``
        rounds of two rays each, the angular step halved each round).
    n_stick : int
        Scan points per sticking endpoint.
    """

    def __init__(self, contact, edge_angle, mu_c, support, n_rays: int = 10, n_stick: int = 12,
                 tol: float = 1e-6, n_pool: int = _poly.DEFAULT_N_POOL, n_refine: int = 6):
        super().__init__(contact, edge_angle, mu_c, support, n_rays=n_rays, tol=tol, n_pool=n_pool,
                         n_refine=n_refine)
        object.__setattr__(self, "n_stick", int(n_stick))

    # ------------------------------------------------------------ the shipped class's hooks
    def _margin_interval(self, r: np.ndarray, s: int, n_pool: int):
        return force_interval_lp(self.contact, self.support, r, sense=s, n_pool=n_pool)

    def _stick_end(self, at, p0: np.ndarray, d: np.ndarray):
        return self._outermost(at, 1.0, self.n_stick, want=0)

    def _slip_candidates(self, g: Callable, linear: bool, cands: list, floor0: float) -> None:
        for up in (True, False):
            r = self._slip_extreme(g, up, linear)
            if r is not None:
                cands.append((r[0], r[1], "slip_up" if up else "slip_down", r[2]))

    # ------------------------------------------------------------ the search
    def _outermost(self, point_at, t_top: float, n_scan: int, want: int | None = None):
        """Largest ``t`` in ``(0, t_top]`` with ``point_at(t)`` in the sketch (scan from outside, then bisect).

        Returns ``(t_in, t_out)`` with ``t_in`` proven inside and the outward-rounded
        ``t_out`` (``t_out >= t_in``; ``t_out`` not proven outside by the 4x pool), or None.
        """
        ts = t_top * np.linspace(1.0, 1.0 / n_scan, n_scan)
        t_in = None
        t_prev = None
        m_in = m_prev = -math.pi
        for t in ts:
            m = self.margin(point_at(t), want=want)
            if m >= 0:
                t_in, m_in = float(t), m
                break
            t_prev, m_prev = float(t), m
        if t_in is None:
            return None
        if t_prev is None:
            return t_in, t_in
        t_out, m_out = t_prev, m_prev
        t_in, t_out = self._illinois(point_at, want, t_in, m_in, t_out, m_out)
        # the LP errs inward: step outward while a 4x column pool still proves membership
        return self._push_out(point_at, t_in, t_out, t_top, want=want, beyond=False)

    def _slip_extreme(self, g: Callable, up: bool, linear: bool = False):
        """(value, point, pad) of the max of ``g`` over the polygon's slipping locus, or None."""
        got = self._disk_slip_values(g, up)
        if got is None:
            return None
        pts, v = got
        ang = np.arctan2(pts[:, 1], pts[:, 0])
        nb = _N_BINS
        b = np.floor((ang + math.pi) / _TWO_PI * nb).astype(int) % nb
        best = {}
        for i in np.nonzero(np.isfinite(v))[0]:
            k = int(b[i])
            if k not in best or v[i] > v[best[k]]:
                best[k] = i
        order = sorted(best.values(), key=lambda i: -v[i])[: self.n_rays]
        found = []
        for i in order:
            p = pts[i]
            # for g linear along the ray (g(t p) = t g(p)) the ray cannot beat the incumbent: skip it
            if linear and found and max(v[i], 0.0) <= max(t[0] for t in found):
                continue
            res = self._outermost(lambda t, p=p: t * p, 1.0, _N_SCAN, want=1 if up else -1)
            if res is None:
                continue
            q_in, q_out = res[0] * p, res[1] * p
            gi = float(g(q_in[None, :])[0])
            go = float(g(q_out[None, :])[0])
            if not math.isfinite(gi):
                continue
            found.append((gi, q_in, abs(go - gi) if math.isfinite(go) else 0.0, float(ang[i])))
        if not found:
            return None
        found.sort(key=lambda t: -t[0])
        # refinement rounds: rays half-way between the best ray and its nearest evaluated neighbours
        th = found[0][3]
        h = min([abs(_poly._wrap(t[3] - th)) for t in found[1:]] + [_TWO_PI / nb])
        rmax = 1.05 * float(np.max(np.hypot(pts[:, 0], pts[:, 1])))
        for _ in range(self.n_refine):
            h *= 0.5
            for dth in (-h, h):
                r = self._ray(th + dth, up, rmax, g)
                if r is not None:
                    found.append(r)
            found.sort(key=lambda t: -t[0])
            th = found[0][3]
        val, q, pad_b, th = found[0]
        return val, q, pad_b + _poly._angular_drop(found, th, val, ang, v, nb)

    def _ray(self, theta: float, up: bool, rmax: float, g: Callable):
        """Outermost polygon-sketch COR of the wanted slip mode on the ray at ``theta`` from the CM:
        ``(g value, point, bracket pad, theta)`` or None. The scan starts just beyond the disk
        sketch's outermost point on the ray (the polygon's sketch is inside the disk's)."""
        u = np.array([math.cos(theta), math.sin(theta)])
        want = 1 if up else -1
        ts = np.linspace(rmax / 400, rmax, 400)
        P = ts[:, None] * u[None, :]
        _, km = self.kinematics(P)
        ind = np.nonzero(self.disk.contains(P) & (km == want))[0]
        if len(ind) == 0:
            return None
        t_top = float(ts[min(ind[-1] + 1, len(ts) - 1)])
        res = self._outermost(lambda t: t * u, t_top, _N_SCAN, want=want)
        if res is None:
            return None
        gi = float(g((res[0] * u)[None, :])[0])
        go = float(g((res[1] * u)[None, :])[0])
        if not math.isfinite(gi):
            return None
        return gi, res[0] * u, abs(go - gi) if math.isfinite(go) else 0.0, float(theta)
