"""The footprint bound as it was computed before the tracker: the test reference for the fast path.

At every quadrature node the polygon-support COR sketch is searched afresh
(:class:`primitives.mechanics.sketch.polygon.PolygonCORSketch`) over the friction interval and
at its two ends (``primitives.fence.alignment._Integrand`` with a polygon support), and the
integral is the G3-K7 quadrature at ``rtol = 1e-4`` with at most 90 sketches (the settings of
the package before the footprint integrand was tracked, ``_FootprintIntegrand``). Slow: 0.1-0.3 s
a node, 5-16 s a bound.

:func:`reference_rates` gives one node's row ``(max rate, min rate, error of max, error of min)``
and :func:`fast_rates` the same row from the package's integrand, for the same node.
"""
from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon

from primitives.fence import alignment as fa
from primitives.fence.geometry import fence_geometry, flush_edges

__all__ = ["Node", "node_setup", "reference_rates", "fast_rates", "reference_footprint"]


class Node:
    """The canonical (clockwise) problem of one fence push: ``cnorm``, ``alpha``, ``mu``, ``poly0`` (the
    part at first contact in the sketch frame, mirrored if needed), ``beta0``, ``beta1``, ``radius``."""

    def __init__(self, cnorm, alpha, mu, poly0, beta0, beta1, radius):
        self.cnorm, self.alpha, self.mu = float(cnorm), float(alpha), (float(mu[0]), float(mu[1]))
        self.poly0 = np.asarray(poly0, dtype=float)
        self.beta0, self.beta1, self.radius = float(beta0), float(beta1), float(radius)

    def polygon(self, beta):
        d = -(beta - self.beta0)
        cs, sn = math.cos(d), math.sin(d)
        return self.poly0 @ np.array([[cs, -sn], [sn, cs]]).T


def node_setup(part, orientation, fence_angle, mu) -> Node | None:
    """The canonical problem of ``fence_alignment(part, orientation, fence_angle, mu)`` (None when the
    rotation sense is not unique or the part is already aligned)."""
    r = fa.fence_alignment(part, orientation, fence_angle, mu)
    if not r.guaranteed or r.rotation_sense not in ("cw", "ccw") or r.beta_final == r.beta_initial:
        return None
    g = fence_geometry(part, None)
    ct, st = math.cos(orientation), math.sin(orientation)
    pv = g.vertices @ np.array([[ct, -st], [st, ct]]).T
    if r.mirrored:
        pv = pv * np.array([1.0, -1.0])
    flush_edges(g, orientation, fence_angle)
    return Node(r.contact_norm, r.alpha_canonical, r.mu, pv, r.beta_initial, r.beta_final, r.radius)


def reference_rates(node: Node, beta: float):
    """The old integrand's row at ``beta``: ``(max rate, min rate, error of max, error of min, modes)``."""
    f = fa._Integrand(node.cnorm, node.alpha, node.mu, lambda b: Polygon(node.polygon(b)))
    row = f(float(beta))
    return row + (f.modes[float(beta)],)


def fast_rates(node: Node, betas):
    """The package's footprint integrand at ``betas`` (in this order, each warm-started from the nearest
    one before it): rows ``(max rate, min rate, error of max, error of min, modes)`` and the integrand."""
    f = fa._FootprintIntegrand(node.cnorm, node.alpha, node.mu, node.poly0, node.beta0, node.radius)
    rows = []
    for b in betas:
        row = f.many([float(b)])[0]
        rows.append(row + (f.modes[float(b)],))
    return rows, f


def reference_footprint(node: Node, rtol: float = 1e-4, max_eval: int = 90):
    """The old footprint integral over ``[beta0, beta1]``: ``(value of max, value of min, error of max,
    error of min, sketches)`` with the errors padded as the package pads them."""
    f = fa._Integrand(node.cnorm, node.alpha, node.mu, lambda b: Polygon(node.polygon(b)))
    q = fa._integrate(f, node.beta0, node.beta1, rtol, 1e-9 * node.radius, max_eval,
                      fa._nearby_pole(node.beta0, node.beta1, node.alpha, node.mu), nodes=7)
    e1 = q.errors[0] + fa._pad(q.values[2], q.errors[2])
    e2 = q.errors[1] + fa._pad(q.values[3], q.errors[3])
    return q.values[0], q.values[1], e1, e2, f.count
