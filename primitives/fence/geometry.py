"""Pure geometry of a polygonal part against an advancing straight fence.

Frame (the fence frame, paper section 4)
----------------------------------------
The part's centre of mass (CM) is the origin and the fence moves along
**+x**. The fence's front edge makes the angle ``alpha`` ∈ (0, π) with its
line of motion; ``α̂ = (cos α, sin α)`` runs along the front edge and the
front line's unit normal ``n̂ = (sin α, -cos α)`` (at angle ``α - π/2``)
points from the fence *into* the part. The fence meets the part first at the
vertex that minimises ``n̂ · v``. For ``α = π/2`` the fence is perpendicular to
its motion and ``n̂ = +x``.

A part at orientation ``θ`` is its own polygon (CM at the origin of the part
frame) rotated counter-clockwise by ``θ``; ``θ`` is measured in the fence
frame, i.e. the world orientation minus the world angle of the fence motion.

Only the convex hull of the part can touch a straight fence, so contacts and
edges are indices into the **hull** (counter-clockwise, collinear vertices
removed). Hull edge ``j`` runs from hull vertex ``j`` to ``j + 1``; its outward
normal angle in the part frame is ``normal_angles[j]`` (strictly increasing).

Angles
------
``beta`` (the paper's β, figure 4-1) is the angle between the line of motion
(+x) and the line from the contact ``c`` to the CM, measured **clockwise**:
``β = atan2(c_y, -c_x)``. A clockwise rotation of the part by ``dφ`` about
any point increases β by ``dφ`` (``dβ = -dθ``), as the paper notes ("a one
degree rotation ... will produce a one degree change in β").

``psi`` is the counter-clockwise angle from ``n̂`` to the line from the
contact to the CM, ``ψ = π/2 - α - β``; it lies in [-π/2, π/2] because the CM
is on the part's side of the fence line. A counter-clockwise rotation
increases ψ one for one.

Rotation onto an edge: a **clockwise** rotation makes the hull edge that
*starts* at the contact (edge ``k``) flush; a **counter-clockwise** rotation
makes the edge that *ends* there (edge ``k - 1``) flush.

Everything here is vectorised over orientations ``theta`` (any shape).

References
----------
Peshkin & Sanderson (1986), Part 2, section 4 and figures 4-1, 4-2.
K. Y. Goldberg, "Orienting polygonal parts without sensors", Algorithmica 10
(1993) — the radius function and push function.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..errors import InputError
from ..geometry import as_polygon, check_finite, check_mu, check_point

TWO_PI = 2.0 * math.pi

__all__ = [
    "FenceGeometry",
    "FlushEdges",
    "fence_geometry",
    "part_cm",
    "part_radius",
    "fence_normal",
    "fence_tangent",
    "check_fence_angle",
    "vertices_at",
    "hull_at",
    "contact_index",
    "contact_point",
    "beta",
    "psi",
    "fence_offset",
    "adjacent_edges",
    "flush_orientation",
    "flush_edges",
    "contact_breakpoints",
    "force_angle_range",
    "voting_sense",
]


# --------------------------------------------------------------------- basics
def check_fence_angle(alpha, field: str = "fence_angle") -> float:
    """Validate a fence front-edge angle α ∈ (0, π) (radians)."""
    a = check_finite(alpha, field)
    if not (0.0 < a < math.pi):
        raise InputError(field, f"must lie strictly between 0 and π radians, got {a}")
    return a


def fence_normal(alpha) -> np.ndarray:
    """Unit normal ``n̂ = (sin α, -cos α)`` of the fence front line, pointing into the part."""
    alpha = np.asarray(alpha, dtype=float)
    return np.stack([np.sin(alpha), -np.cos(alpha)], axis=-1)


def fence_tangent(alpha) -> np.ndarray:
    """Unit vector ``α̂ = (cos α, sin α)`` along the fence front edge."""
    alpha = np.asarray(alpha, dtype=float)
    return np.stack([np.cos(alpha), np.sin(alpha)], axis=-1)


def part_cm(part) -> np.ndarray:
    """Default centre of mass of a polygonal part: its area centroid.

    Examples
    --------
    >>> part_cm([(0, 0), (2, 0), (2, 1), (0, 1)]).tolist()
    [1.0, 0.5]
    """
    poly = as_polygon(part, "part") if not isinstance(part, FenceGeometry) else None
    if poly is None:
        return np.array(part.cm, dtype=float)
    c = poly.centroid
    return np.array([c.x, c.y], dtype=float)


def part_radius(part, cm=None) -> float:
    """Radius of the disk centred on the CM that circumscribes the part.

    Examples
    --------
    >>> round(part_radius([(-1, -1), (1, -1), (1, 1), (-1, 1)]), 12)
    1.414213562373
    """
    return fence_geometry(part, cm).radius


# ------------------------------------------------------------ cached geometry
@dataclass(frozen=True)
class FenceGeometry:
    """The hull data of a part that fence computations need (immutable, cached).

    Attributes
    ----------
    vertices : ndarray (m, 2)
        The part's polygon vertices relative to the CM (counter-clockwise).
    hull : ndarray (n, 2)
        Convex-hull vertices relative to the CM, counter-clockwise, no
        collinear vertices.
    cm : (float, float)
        The CM in the part's input frame.
    normal_angles : ndarray (n,)
        Outward normal angle of hull edge ``j`` (from vertex j to j+1) in the
        part frame, strictly increasing, ``normal_angles[0] ∈ [0, 2π)``.
    heights : ndarray (n,)
        Distance from the CM to the line of hull edge ``j`` (the radius
        function at that edge's flush orientation).
    lengths : ndarray (n,)
        Hull edge lengths.
    psi_a, psi_b : ndarray (n,)
        For hull edge ``j`` lying flush on the fence: ψ (see :func:`psi`) of its
        first vertex (``psi_a``) and of its last vertex (``psi_b``), i.e. the
        angle from the edge's outward normal to the vertex; ``psi_a < psi_b``. The foot of the
        perpendicular from the CM lies inside the edge iff ``psi_a ≤ 0 ≤ psi_b``.
    radius : float
        Circumscribed radius about the CM.
    """

    vertices: np.ndarray
    hull: np.ndarray
    cm: tuple[float, float]
    normal_angles: np.ndarray
    heights: np.ndarray
    lengths: np.ndarray
    psi_a: np.ndarray
    psi_b: np.ndarray
    radius: float

    @property
    def n(self) -> int:
        return len(self.hull)

    def __hash__(self):
        return hash((self.hull.tobytes(), self.cm))

    def __eq__(self, other):
        return isinstance(other, FenceGeometry) and self.cm == other.cm and np.array_equal(self.hull, other.hull) \
            and np.array_equal(self.vertices, other.vertices)


@functools.lru_cache(maxsize=256)
def _build(coords: tuple[tuple[float, float], ...], cm: tuple[float, float] | None) -> FenceGeometry:
    poly = as_polygon(np.array(coords, dtype=float), "part")
    if cm is None:
        c = poly.centroid
        cm = (float(c.x), float(c.y))
    if not poly.buffer(1e-9 * max(1.0, math.sqrt(poly.area))).covers(shapely.Point(cm)):
        raise InputError("cm", f"the centre of mass {cm} lies outside the part")
    cmv = np.array(cm, dtype=float)
    verts = np.asarray(poly.exterior.coords, dtype=float)[:-1] - cmv
    hull_poly = shapely.geometry.polygon.orient(poly.convex_hull, 1.0)
    h = np.asarray(hull_poly.exterior.coords, dtype=float)[:-1] - cmv
    # remove collinear (and duplicate) hull vertices
    scale = float(np.max(np.abs(h))) or 1.0
    changed = True
    while changed and len(h) > 3:
        changed = False
        prev = np.roll(h, 1, axis=0)
        nxt = np.roll(h, -1, axis=0)
        cr = (h[:, 0] - prev[:, 0]) * (nxt[:, 1] - h[:, 1]) - (h[:, 1] - prev[:, 1]) * (nxt[:, 0] - h[:, 0])
        bad = np.abs(cr) <= 1e-12 * scale * scale
        if bad.any():
            h = h[~bad]
            changed = True
    # start the hull at the vertex whose following edge has the smallest normal angle in [0, 2π)
    t = np.roll(h, -1, axis=0) - h
    nu = np.mod(np.arctan2(t[:, 1], t[:, 0]) - math.pi / 2, TWO_PI)
    start = int(np.argmin(nu))
    h = np.roll(h, -start, axis=0)
    t = np.roll(h, -1, axis=0) - h
    nu = np.arctan2(t[:, 1], t[:, 0]) - math.pi / 2
    nu = nu[0] % TWO_PI + np.concatenate([[0.0], np.cumsum(np.mod(np.diff(nu), TWO_PI))])
    lengths = np.hypot(t[:, 0], t[:, 1])
    normals = np.stack([np.cos(nu), np.sin(nu)], axis=-1)
    heights = np.einsum("ij,ij->i", h, normals)
    # ψ of an edge endpoint when that edge is flush: angle from the edge's outward normal N_j
    # to the endpoint v (ψ is rotation invariant: n̂ = -R N_j and the contact-to-CM line is -R v).
    nxt = np.roll(h, -1, axis=0)
    psi_a = np.arctan2(normals[:, 0] * h[:, 1] - normals[:, 1] * h[:, 0], np.einsum("ij,ij->i", normals, h))
    psi_b = np.arctan2(normals[:, 0] * nxt[:, 1] - normals[:, 1] * nxt[:, 0], np.einsum("ij,ij->i", normals, nxt))
    radius = float(np.max(np.hypot(verts[:, 0], verts[:, 1])))
    for arr in (verts, h, nu, heights, lengths, psi_a, psi_b):
        arr.setflags(write=False)
    return FenceGeometry(verts, h, (float(cm[0]), float(cm[1])), nu, heights, lengths, psi_a, psi_b, radius)


def fence_geometry(part, cm=None) -> FenceGeometry:
    """Hull data of ``part`` about its CM (cached on the coordinates).

    Parameters
    ----------
    part : shapely Polygon, (n, 2) array, or FenceGeometry
        The part in its own frame.
    cm : (float, float), optional
        Centre of mass in the part's frame; default the area centroid.

    Returns
    -------
    FenceGeometry

    Raises
    ------
    InputError
        For an invalid polygon or a CM outside the part.

    Examples
    --------
    >>> g = fence_geometry([(0, 0), (2, 0), (2, 1), (0, 1)])
    >>> g.n, g.cm
    (4, (1.0, 0.5))
    >>> g.heights.round(12).tolist()
    [1.0, 0.5, 1.0, 0.5]
    """
    if isinstance(part, FenceGeometry):
        if cm is not None and tuple(map(float, cm)) != part.cm:
            raise InputError("cm", "a FenceGeometry already fixes the CM")
        return part
    if isinstance(part, Polygon):
        coords = np.asarray(part.exterior.coords, dtype=float)[:-1]
    else:
        try:
            coords = np.asarray(part, dtype=float)
        except (TypeError, ValueError):
            raise InputError("part", "must be a polygon or an (n, 2) array of vertices") from None
        if coords.ndim != 2 or coords.shape[1] != 2:
            raise InputError("part", f"must be an (n, 2) array of vertices, got shape {coords.shape}")
    key = tuple((float(x), float(y)) for x, y in coords)
    cmk = None if cm is None else tuple(float(v) for v in check_point(cm, "cm"))
    return _build(key, cmk)


# ---------------------------------------------------------------- orientation
def _rot(theta):
    theta = np.asarray(theta, dtype=float)
    c, s = np.cos(theta), np.sin(theta)
    return c, s


def vertices_at(part, theta, cm=None) -> np.ndarray:
    """The part's polygon vertices (CM at the origin) at orientation(s) ``theta``.

    Returns an array of shape ``theta.shape + (m, 2)``.
    """
    g = fence_geometry(part, cm)
    return _rotate(g.vertices, theta)


def hull_at(part, theta, cm=None) -> np.ndarray:
    """Convex-hull vertices at orientation(s) ``theta``: shape ``theta.shape + (n, 2)``."""
    g = fence_geometry(part, cm)
    return _rotate(g.hull, theta)


def _rotate(pts, theta):
    c, s = _rot(theta)
    c = c[..., None]
    s = s[..., None]
    x = c * pts[:, 0] - s * pts[:, 1]
    y = s * pts[:, 0] + c * pts[:, 1]
    return np.stack([x, y], axis=-1)


def contact_index(part, theta, alpha, cm=None) -> np.ndarray:
    """Index (into the hull) of the first vertex an advancing fence meets.

    Closed form: the contact is the hull vertex whose normal cone contains the
    direction ``-n̂`` expressed in the part frame, at angle ``α + π/2 - θ``.
    When hull edge ``j`` is exactly flush (``θ`` on a breakpoint) its first
    vertex, hull vertex ``j``, is returned.
    """
    g = fence_geometry(part, cm)
    alpha = check_fence_angle(alpha)
    d = alpha + math.pi / 2 - np.asarray(theta, dtype=float)
    nu = g.normal_angles
    d = nu[0] + np.mod(d - nu[0], TWO_PI)
    i = np.searchsorted(nu, d, side="left")
    return np.mod(i, g.n)


def contact_point(part, theta, alpha, cm=None) -> np.ndarray:
    """``c`` = contact − CM in the fence frame, shape ``theta.shape + (2,)``."""
    g = fence_geometry(part, cm)
    k = contact_index(g, theta, alpha)
    v = g.hull[k]
    c, s = _rot(theta)
    return np.stack([c * v[..., 0] - s * v[..., 1], s * v[..., 0] + c * v[..., 1]], axis=-1)


def beta(part, theta, alpha, cm=None) -> np.ndarray:
    """β = atan2(c_y, −c_x): clockwise angle from +x to the line contact → CM (figure 4-1)."""
    c = contact_point(part, theta, alpha, cm)
    return np.arctan2(c[..., 1], -c[..., 0])


def psi(part, theta, alpha, cm=None) -> np.ndarray:
    """ψ: counter-clockwise angle from the fence normal n̂ to the line contact → CM (= π/2 − α − β)."""
    alpha = check_fence_angle(alpha)
    c = contact_point(part, theta, alpha, cm)
    n = fence_normal(alpha)
    m = -c
    return np.arctan2(n[0] * m[..., 1] - n[1] * m[..., 0], n[0] * m[..., 0] + n[1] * m[..., 1])


def fence_offset(part, theta, alpha, cm=None) -> np.ndarray:
    """Distance from the CM to the fence front line when the fence touches the part
    (the radius function of the part in the direction −n̂).
    """
    c = contact_point(part, theta, alpha, cm)
    n = fence_normal(check_fence_angle(alpha))
    return -(c[..., 0] * n[0] + c[..., 1] * n[1])


def adjacent_edges(part, theta, alpha, cm=None) -> tuple[np.ndarray, np.ndarray]:
    """The two hull edges at the contact: ``(ccw_edge, cw_edge)`` = edges ``k − 1`` and ``k``.

    A counter-clockwise rotation makes ``ccw_edge`` flush, a clockwise one ``cw_edge``.
    """
    g = fence_geometry(part, cm)
    k = contact_index(g, theta, alpha)
    return np.mod(k - 1, g.n), k


def flush_orientation(part, edge, alpha, cm=None) -> np.ndarray:
    """Orientation θ ∈ [0, 2π) at which hull edge ``edge`` lies flush on the fence.

    Edge ``j`` is flush when its outward normal points along ``-n̂``, i.e.
    ``θ = α + π/2 − normal_angles[j]``.
    """
    g = fence_geometry(part, cm)
    alpha = check_fence_angle(alpha)
    return np.mod(alpha + math.pi / 2 - g.normal_angles[np.asarray(edge)], TWO_PI)


def contact_breakpoints(part, alpha, cm=None) -> np.ndarray:
    """Sorted orientations in [0, 2π) where the contact vertex changes (an edge parallel to the fence)."""
    g = fence_geometry(part, cm)
    return np.sort(flush_orientation(g, np.arange(g.n), alpha))


@dataclass(frozen=True)
class FlushEdges:
    """For each orientation: the contact and, per rotation sense, the edge that becomes flush.

    All arrays have the shape of ``theta``. ``cw_rotation``/``ccw_rotation``
    are the (non-negative) rotations needed; ``*_theta`` the flush
    orientations (in [0, 2π)); ``*_beta_final`` β when the edge arrives,
    computed with the same contact (``β_final = β ± rotation``).
    """

    contact: np.ndarray
    beta: np.ndarray
    psi: np.ndarray
    cw_edge: np.ndarray
    cw_rotation: np.ndarray
    cw_theta: np.ndarray
    cw_beta_final: np.ndarray
    ccw_edge: np.ndarray
    ccw_rotation: np.ndarray
    ccw_theta: np.ndarray
    ccw_beta_final: np.ndarray


def flush_edges(part, theta, alpha, cm=None, contact=None) -> FlushEdges:
    """Contact vertex, β, and for each rotation sense which edge becomes flush, where and at which β.

    ``contact`` (a hull vertex index, scalar ``theta`` only) names the contact vertex instead of
    :func:`contact_index`: at an orientation where two vertices touch the fence (an edge flush)
    either may be the one the part turns about. It must touch the fence there (to 1e-9 of the
    part's size), else InputError.

    Examples
    --------
    >>> import math
    >>> f = flush_edges([(-1, -1), (1, -1), (1, 1), (-1, 1)], math.radians(30), math.pi / 2)
    >>> round(math.degrees(float(f.beta)), 9), round(math.degrees(float(f.cw_rotation)), 9)
    (15.0, 30.0)
    >>> round(math.degrees(float(f.cw_beta_final)), 9), round(math.degrees(float(f.ccw_beta_final)), 9)
    (45.0, -45.0)
    """
    g = fence_geometry(part, cm)
    alpha = check_fence_angle(alpha)
    theta = np.asarray(theta, dtype=float)
    if contact is None:
        k = contact_index(g, theta, alpha)
        b = beta(g, theta, alpha)
    else:
        if (theta.ndim != 0 or isinstance(contact, bool) or not isinstance(contact, (int, np.integer))
                or not (0 <= int(contact) < g.n)):
            raise InputError("contact", f"must be a hull vertex index (an integer in [0, {g.n})) with a scalar "
                                        f"theta, got {contact!r}")
        k = np.asarray(int(contact))
        cs, sn = math.cos(float(theta)), math.sin(float(theta))
        v = g.hull[int(k)]
        c = np.array([cs * v[0] - sn * v[1], sn * v[0] + cs * v[1]])
        n_hat = fence_normal(alpha)
        if abs(float(-c @ n_hat) - float(fence_offset(g, theta, alpha))) > 1e-9 * g.radius:
            raise InputError("contact", f"hull vertex {int(k)} does not touch the fence at theta={float(theta)}")
        b = np.asarray(math.atan2(c[1], -c[0]))
    p = math.pi / 2 - alpha - b
    p = np.arctan2(np.sin(p), np.cos(p))
    phi_f = alpha + math.pi / 2
    kp = np.mod(k - 1, g.n)
    nu_k = g.normal_angles[k]
    nu_p = g.normal_angles[kp]
    cw_rot = np.mod(nu_k + theta - phi_f, TWO_PI)
    ccw_rot = np.mod(phi_f - nu_p - theta, TWO_PI)
    # at an exact breakpoint the contact is vertex k of flush edge k: cw rotation 0 (not 2π); a
    # named contact at the other end of a flush edge (k - 1) has ccw rotation 0
    cw_rot = np.where(cw_rot > TWO_PI - 1e-12, 0.0, cw_rot)
    ccw_rot = np.where(ccw_rot > TWO_PI - 1e-12, 0.0, ccw_rot)
    return FlushEdges(
        contact=k, beta=b, psi=p,
        cw_edge=k, cw_rotation=cw_rot, cw_theta=np.mod(theta - cw_rot, TWO_PI), cw_beta_final=b + cw_rot,
        ccw_edge=kp, ccw_rotation=ccw_rot, ccw_theta=np.mod(theta + ccw_rot, TWO_PI), ccw_beta_final=b - ccw_rot,
    )


# ---------------------------------------------------------- rotation sense
def force_angle_range(alpha, mu_c) -> tuple[float, float]:
    """Range of the effective push angle φ* (from n̂, counter-clockwise) over the friction interval.

    By Mason's voting theorem (three votes: the pushing direction +x, at
    angle ``γ0 = π/2 − α`` from n̂, and the two friction-cone edges at ``±ν``,
    ``ν = atan μ`` (eq. 3)), a part touching the fence at one vertex rotates
    counter-clockwise iff ψ > φ*, clockwise iff ψ < φ*, and can translate
    only if ψ = φ*, where ``φ* = clip(γ0, −ν, ν)`` is the median of the three
    vote angles — for *every* support distribution. ``|φ*| = min(|γ0|, ν)``
    grows with μ, so over ``[μ_min, μ_max]`` it sweeps the closed interval
    returned here.

    Returns
    -------
    (phi_lo, phi_hi) : floats, ``phi_lo ≤ phi_hi``.

    Examples
    --------
    >>> import math
    >>> force_angle_range(math.pi / 2, 0.5)
    (0.0, 0.0)
    >>> lo, hi = force_angle_range(math.radians(60), 0.25)
    >>> lo, round(hi, 12) == round(math.atan(0.25), 12)
    (0.0, True)
    """
    alpha = check_fence_angle(alpha)
    lo, hi = check_mu(mu_c)
    g0 = math.pi / 2 - alpha
    a = min(abs(g0), math.atan(lo))
    b = min(abs(g0), math.atan(hi))
    if g0 >= 0:
        return (a, b)
    return (-b, -a)


def voting_sense(psi_value, alpha, mu_c) -> np.ndarray:
    """Rotation sense of a part pushed at one vertex: +1 ccw, −1 cw, 0 either (translation possible).

    ``psi_value`` is ψ (see :func:`psi`); the sense holds for every support
    distribution and every μ in ``mu_c`` (Mason's voting theorem, see
    :func:`force_angle_range`).
    """
    lo, hi = force_angle_range(alpha, mu_c)
    p = np.asarray(psi_value, dtype=float)
    return np.where(p > hi, 1, np.where(p < lo, -1, 0))
