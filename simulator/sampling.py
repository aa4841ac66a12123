"""Sampling of concrete worlds: support distributions and frictions.

A support distribution is ``k`` points inside the support region with
non-negative loads summing to one whose centroid is the CM (the origin).
Three families are sampled, all deterministic for a given generator:

* ``uniform`` -- points uniform in the region, Dirichlet loads;
* ``clustered`` -- points in a few tight clusters (uneven, lumpy supports);
* ``adversarial`` -- near the extreme distributions of the COR locus
  (``cor-locus-notes.md``, "Exact reduction"): two boundary points on a line
  through the CM (the witch part of the locus), or a point mass at an interior
  point plus one or two boundary points on the far side (the COR point-mass
  part), blurred by a little load on extra points.

The centroid condition is met exactly by a *balancing point*: after drawing
``k - 1`` points with loads ``q`` (centroid ``g``), one more point is placed on
the ray from the CM opposite to ``g``, at a random fraction of the distance to
the region's boundary, with the load that cancels ``g``.

Regions are a disk ``("disk", a)`` or a convex/simple polygon given by its
vertices (CM at the origin, strictly inside the polygon: with the CM on the
boundary, as for a part given in a frame with a corner at the origin, the
boundary distances from the CM vanish and the adversarial families' loads are
0/0; :func:`region` refuses such a polygon). A sample that is not finite
raises :class:`SamplingError` instead of reaching the simulator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Region", "region", "sample_supports", "boundary_distance", "balance", "KINDS", "SamplingError"]

KINDS = ("uniform", "clustered", "adversarial", "mixed")


class SamplingError(RuntimeError):
    """The sampler produced support points or loads that are not finite (a degenerate region)."""


@dataclass(frozen=True)
class Region:
    """A support region: disk of ``radius`` (``vertices is None``) or a polygon."""

    radius: float
    vertices: np.ndarray | None = None

    @property
    def is_disk(self) -> bool:
        return self.vertices is None


def region(value) -> Region:
    """Build a :class:`Region` from a radius (disk) or an (n, 2) vertex array (polygon)."""
    from primitives.errors import InputError

    if np.ndim(value) == 0:
        a = float(value)
        if not (a > 0 and math.isfinite(a)):
            raise InputError("region", f"disk radius must be positive, got {value!r}")
        return Region(a)
    v = np.asarray(value, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3 or not np.all(np.isfinite(v)):
        raise InputError("region", "must be a disk radius or an (n, 2) array of polygon vertices")
    if not _inside_poly(v, np.zeros((1, 2)))[0]:
        raise InputError("region", "the CM (origin) lies outside the support polygon")
    a = float(np.max(np.hypot(v[:, 0], v[:, 1])))
    if _edge_distance(v, np.zeros((1, 2)))[0] <= 1e-9 * a:
        raise InputError("region", "the CM (origin) lies on the boundary of the support polygon; give the "
                                   "polygon in its CM frame (only a point mass there has its centroid at the CM)")
    return Region(a, v)


def _inside_poly(v, pts):
    """Even-odd point-in-polygon test, vectorised over points (boundary counts as inside)."""
    x, y = pts[:, 0:1], pts[:, 1:2]
    x0, y0 = v[:, 0][None], v[:, 1][None]
    x1, y1 = np.roll(v[:, 0], -1)[None], np.roll(v[:, 1], -1)[None]
    cond = (y0 > y) != (y1 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xi = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
    crossing = cond & (x < xi)
    inside = (np.sum(crossing, axis=1) % 2) == 1
    return inside | (_edge_distance(v, pts) <= 1e-12 * (1 + np.abs(v).max()))   # on an edge


def _edge_distance(v, pts):
    """Distance from each point to the polygon's boundary (vectorised over points)."""
    x, y = pts[:, 0:1], pts[:, 1:2]
    x0, y0 = v[:, 0][None], v[:, 1][None]
    ex, ey = np.roll(v[:, 0], -1)[None] - x0, np.roll(v[:, 1], -1)[None] - y0
    t = ((x - x0) * ex + (y - y0) * ey) / np.maximum(ex * ex + ey * ey, 1e-300)
    t = np.clip(t, 0, 1)
    return np.hypot(x0 + t * ex - x, y0 + t * ey - y).min(axis=1)


def _finite(W, P, what: str):
    """``(W, P)``, or :class:`SamplingError` naming the first world with a non-finite point or load."""
    bad = ~(np.isfinite(W).all(axis=(1, 2)) & np.isfinite(P).all(axis=1))
    if bad.any():
        i = int(np.argmax(bad))
        raise SamplingError(f"{what}: {int(bad.sum())} of {len(bad)} sampled supports are not finite (first: "
                            f"world {i}, points {W[i].tolist()}, loads {P[i].tolist()})")
    return W, P


def boundary_distance(reg: Region, directions) -> np.ndarray:
    """Distance from the CM to the region's boundary along unit ``directions`` (..., 2)."""
    d = np.asarray(directions, dtype=float)
    if reg.is_disk:
        return np.full(d.shape[:-1], reg.radius)
    v = reg.vertices
    p0 = v
    e = np.roll(v, -1, axis=0) - v
    # solve t d = p0 + u e, t >= 0, 0 <= u <= 1
    dd = d.reshape(-1, 2)
    den = dd[:, None, 0] * e[None, :, 1] - dd[:, None, 1] * e[None, :, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (p0[None, :, 0] * e[None, :, 1] - p0[None, :, 1] * e[None, :, 0]) / den
        u = (p0[None, :, 0] * dd[:, None, 1] - p0[None, :, 1] * dd[:, None, 0]) / den
    ok = (np.abs(den) > 1e-300) & (t >= 0) & (u >= -1e-12) & (u <= 1 + 1e-12)
    t = np.where(ok, t, np.inf)
    return t.min(axis=1).reshape(d.shape[:-1])


def _uniform_points(rng, reg: Region, shape):
    n = int(np.prod(shape))
    if reg.is_disk:
        r = reg.radius * np.sqrt(rng.uniform(0, 1, n))
        t = rng.uniform(0, 2 * math.pi, n)
        return np.stack([r * np.cos(t), r * np.sin(t)], -1).reshape(*shape, 2)
    v = reg.vertices
    lo, hi = v.min(axis=0), v.max(axis=0)
    out = np.empty((0, 2))
    while len(out) < n:
        cand = rng.uniform(lo, hi, (max(2 * (n - len(out)), 16), 2))
        out = np.vstack([out, cand[_inside_poly(v, cand)]])
    return out[:n].reshape(*shape, 2)


def balance(rng, reg: Region, W, q, frac_lo: float = 0.3, frac_hi: float = 0.999):
    """Append a balancing point so the centroid is the CM; returns (N, k+1, 2) points and loads.

    The balancing point sits on the ray opposite to the centroid ``g`` of
    ``(W, q)`` at a random fraction of the boundary distance; its load ``e``
    solves ``(1 - e) g + e w = 0``.
    """
    q = q / q.sum(axis=1, keepdims=True)
    g = np.einsum("nk,nki->ni", q, W)
    gn = np.hypot(g[:, 0], g[:, 1])
    d = np.where(gn[:, None] > 0, -g / np.maximum(gn, 1e-300)[:, None], np.array([1.0, 0.0]))
    R = boundary_distance(reg, d) * rng.uniform(frac_lo, frac_hi, len(g))
    e = gn / (R + gn)
    wb = d * ((1 - e) * gn / np.maximum(e, 1e-300))[:, None]
    wb = np.where((gn > 0)[:, None], wb, 0.0)
    W2 = np.concatenate([W, wb[:, None, :]], axis=1)
    P2 = np.concatenate([q * (1 - e)[:, None], e[:, None]], axis=1)
    return _finite(W2, P2, "balance")


def sample_supports(rng, reg, n: int, k: int = 8, kind: str = "uniform"):
    """Sample ``n`` support distributions of ``k`` points (2 <= k <= 64) in region ``reg``.

    Parameters
    ----------
    rng : numpy.random.Generator
    reg : Region or radius or (m, 2) vertices
    n : int
        Number of worlds.
    k : int
        Points per world (the last is the balancing point).
    kind : {"uniform", "clustered", "adversarial", "mixed"}
        ``mixed`` draws each world's kind at random.

    Returns
    -------
    W : (n, k, 2) ndarray
        Support points (part frame).
    P : (n, k) ndarray
        Loads (sum 1, centroid exactly the CM up to round-off).

    Raises
    ------
    InputError
        Bad ``k`` or ``kind``, or a region refused by :func:`region` (the CM outside the polygon or
        on its boundary).
    SamplingError
        If a sampled support is not finite (never reaches the caller as NaN).

    Examples
    --------
    >>> import numpy as np
    >>> W, P = sample_supports(np.random.default_rng(0), 1.0, 5, k=8)
    >>> W.shape, bool(np.allclose(np.einsum("nk,nki->ni", P, W), 0))
    ((5, 8, 2), True)
    """
    from primitives.errors import InputError

    reg = reg if isinstance(reg, Region) else region(reg)
    k = int(k)
    if not 2 <= k <= 64:
        raise InputError("k", f"support points must number 2 to 64, got {k}")
    if kind not in KINDS:
        raise InputError("kind", f"must be one of {KINDS}, got {kind!r}")
    n = int(n)
    if kind == "mixed":
        which = rng.integers(0, 3, n)
        W = np.zeros((n, k, 2))
        P = np.zeros((n, k))
        for j, kd in enumerate(("uniform", "clustered", "adversarial")):
            sel = np.nonzero(which == j)[0]
            if sel.size:
                W[sel], P[sel] = sample_supports(rng, reg, sel.size, k, kd)
        return W, P
    if kind == "uniform":
        W = _uniform_points(rng, reg, (n, k - 1))
        q = rng.dirichlet(np.ones(k - 1), n) if k > 1 else np.ones((n, 1))
        return balance(rng, reg, W, q)
    if kind == "clustered":
        nc = rng.integers(1, 4, n)
        centres = _uniform_points(rng, reg, (n, 3))
        lab = (rng.uniform(0, 1, (n, k - 1)) * nc[:, None]).astype(int)
        base = centres[np.arange(n)[:, None], lab]
        spread = 0.05 * reg.radius
        W = base + rng.normal(0, spread, (n, k - 1, 2))
        # keep inside: pull points towards the CM until inside
        for _ in range(30):
            flat = W.reshape(-1, 2)
            bad = _outside(reg, flat)
            if not bad.any():
                break
            flat[bad] *= 0.9
            W = flat.reshape(n, k - 1, 2)
        q = rng.dirichlet(np.full(k - 1, 0.5), n)
        return balance(rng, reg, W, q, 0.2, 0.999)
    # adversarial
    mode = rng.integers(0, 3, n)
    W = np.zeros((n, k, 2))
    P = np.zeros((n, k))
    t = rng.uniform(0, 2 * math.pi, n)
    u = np.stack([np.cos(t), np.sin(t)], -1)
    Ru = boundary_distance(reg, u)
    Rm = boundary_distance(reg, -u)
    blur = rng.uniform(0.0, 0.02, n) * (rng.uniform(0, 1, n) < 0.7)
    # (a) two boundary points on a line through the CM: loads Rm/(Ru+Rm) at Ru u, Ru/(Ru+Rm) at -Rm u
    sa = mode == 0
    W[sa, 0] = (Ru[sa, None] * 0.9999) * u[sa]
    W[sa, 1] = -(Rm[sa, None] * 0.9999) * u[sa]
    P[sa, 0] = Rm[sa] / (Ru[sa] + Rm[sa])
    P[sa, 1] = Ru[sa] / (Ru[sa] + Rm[sa])
    # (b) a point mass at an interior point r plus the boundary point opposite
    sb = mode == 1
    sc = mode == 2
    rr = rng.uniform(0.0, 1.0, n) ** 0.5
    r = u * (rr * Ru)[:, None] * 0.999
    Rb = Rm * 0.9999
    qm = Rb / (np.hypot(r[:, 0], r[:, 1]) + Rb)
    W[sb, 0] = r[sb]
    W[sb, 1] = -u[sb] * Rb[sb, None]
    P[sb, 0] = qm[sb]
    P[sb, 1] = 1 - qm[sb]
    # (c) a point mass at r plus two boundary points on either side of the ray opposite to r
    if sc.any():
        j = np.nonzero(sc)[0]
        d = rng.uniform(0.05, 0.5 * math.pi, j.size) * rng.choice([-1, 1], j.size)
        e = rng.uniform(0.05, 0.5 * math.pi, j.size)
        base = np.arctan2(-r[j, 1], -r[j, 0])
        t1, t2 = base + d, base - np.sign(d) * e
        u1 = np.stack([np.cos(t1), np.sin(t1)], -1)
        u2 = np.stack([np.cos(t2), np.sin(t2)], -1)
        b1 = u1 * (boundary_distance(reg, u1) * 0.9999)[:, None]
        b2 = u2 * (boundary_distance(reg, u2) * 0.9999)[:, None]
        M = np.stack([b1, b2], -1)                       # columns b1, b2
        det = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
        rhs = -r[j]
        p1 = (rhs[:, 0] * M[:, 1, 1] - rhs[:, 1] * M[:, 0, 1]) / det
        p2 = (M[:, 0, 0] * rhs[:, 1] - M[:, 1, 0] * rhs[:, 0]) / det
        ok = (p1 >= 0) & (p2 >= 0) & np.isfinite(p1) & np.isfinite(p2)
        tot = 1 + np.where(ok, p1 + p2, 0)
        W[j, 0] = r[j]
        W[j, 1] = np.where(ok[:, None], b1, -u[j] * Rb[j, None])
        P[j, 0] = np.where(ok, 1 / tot, qm[j])
        P[j, 1] = np.where(ok, p1 / tot, 1 - qm[j])
        if k >= 3:
            W[j, 2] = np.where(ok[:, None], b2, 0.0)
            P[j, 2] = np.where(ok, p2 / tot, 0.0)
        else:
            # two points only: fall back to family (b)
            W[j, 1] = -u[j] * Rb[j, None]
            P[j, 0] = qm[j]
            P[j, 1] = 1 - qm[j]
    _finite(W, P, "adversarial supports")
    if k > 3:
        # a little load on extra points, then re-balance with the last point
        extra = _uniform_points(rng, reg, (n, k - 4))
        Wk = np.concatenate([W[:, :3], extra], axis=1)
        qk = np.concatenate([P[:, :3] * (1 - blur)[:, None],
                             blur[:, None] * rng.dirichlet(np.ones(k - 4), n) if k > 4 else np.zeros((n, 0))],
                            axis=1)
        if k == 4:
            qk = P[:, :3].copy()
        W, P = balance(rng, reg, Wk, qk, 0.5, 0.999)
    else:
        W, P = W[:, :k], P[:, :k]
        if k == 3:
            # families (a)/(b) use two points: give the third a vanishing load
            pass
        # with no blur the balancing load vanishes (up to round-off)
    return W, P


def _outside(reg: Region, pts):
    if reg.is_disk:
        return np.hypot(pts[:, 0], pts[:, 1]) > reg.radius
    return ~_inside_poly(reg.vertices, pts)
