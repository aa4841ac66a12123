"""Linear extremes of many disk-support COR sketches at once (the fence bound's integrand).

The exact fence bound (:func:`primitives.fence.alignment.fence_alignment`) needs,
at every quadrature node β, the largest and smallest value of ``w · r`` over
the COR sketch of the whole friction interval (``w = α̂``: the advance rate is
``((c − r)·α̂)/sin α``, eq. 4 corrected). :meth:`primitives.mechanics.sketch.disk.CORSketch.extreme_linear`
answers that for one sketch; this module answers it for a batch of sketches
that share the edge angle, the friction interval and the disk radius and differ
in the contact point, with every step vectorised over the batch. The
single-sketch implementation stays the reference (``tests/primitives/test_sketch_batch.py``
compares the two).

Method (same frame and consistency rule as :mod:`primitives.mechanics.sketch`)
-------------------------------------------------------------------
* **Applicability.** The batch handles a sketch unless a pure translation is
  consistent (a force line through the CM in the cone with a matching slip
  mode, as :attr:`primitives.mechanics.sketch.disk.CORSketch.translation_mode`) or the
  reachable CORs exceed 1e8 times the part size; those sketches are flagged
  (``ok`` False) and left to the single-sketch path. The rotation senses of
  the possible CORs are collected from the sticking ends and the slipping samples.
* **Sticking locus** (``x = c_x``): exact membership (:func:`primitives.mechanics.sketch.disk.arc_feasible`)
  on a grid over every reachable COR, the outermost transitions refined by
  multisection to 1e-12 relative, reported ends rounded **outward**. For a
  linear function its extremes are at these ends (exact up to that rounding).
* **Slipping loci** (``{COR}_{α∓ν}`` inside their kinematic zones, ν over the
  interval): boundary samples along polar angles measured from each locus's
  tip (49 per locus, 257 when the friction is known), the tip itself in closed
  form (eq. 1), values of ν uniform in ν and in the tip distance ``a²/d``, and
  CORs next to the zone edge where ``ω → ∞``. The best sample of every ν is
  polished by 3 steps of a zoom in angle (4 points a step, 5 at a known
  friction), so that the ν's can be compared; then a 4 x 4 zoom in (ν, angle),
  sheared along the ridge of the polished extremes, runs from the two best ν's,
  and the zoom in angle goes on at both ends of the friction interval. The
  reported value is attained by a possible COR (a maximum can only be
  under-reported, reported with its COR); ``error`` estimates the shortfall
  (10x the last gain, at least 1e-7 relative), direction unknown — as for the
  single sketch, which on 3000 random sketches it never trailed by more than
  3e-9 relative (and beat by up to 3e-6). Against a denser search (257 samples
  per locus, 12 values of ν, 16 zoom steps) no whole-sketch extreme of 1600
  seeded sketches fell short by more than its stated error (at most 7e-8
  relative), and the bound computed with the denser search of before (65
  samples, 5-point stencils, 4 polishing steps) never exceeded this one's by
  more than its stated error on 420 seeded starts.

The boundary points of the slipping loci (:meth:`SlipFamily.points`), the
sticking membership (:func:`primitives.mechanics.sketch.disk.arc_feasible`) and the locus
distances run as compiled elementwise loops (:mod:`primitives.mechanics._kernels`) when
they are built, and so do the zoom searches (:func:`_zoom`, seed by seed), the multisection of
the sticking ends (bracket by bracket), the sticking grid, the first samples of the slipping loci
(:func:`_slip_grid_reference` is their numpy version) and the CORs next to the zone edge
(:func:`_slip_zone_reference`). The whole slipping search of a batch and the whole sticking search
are each one compiled call (:func:`_slip_extremes_fused`, and ``kernels.stick_ends`` in
:func:`_stick_ends`), so no numpy runs between their steps; their references are the same steps with
numpy between them (``fused=False``, ``reference=True``). What is left is the boundary points
themselves (about 3500 per sketch for an interval, 0.1 µs each) and about 0.3 ms of numpy per batch.

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986, section 3 (eq. 3, figures 3-2 to 3-6)
and section 4 (eq. 4).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...geometry import check_mu, check_positive
from ..kernels import compiled as _kernels
from ..locus.disk import disk_locus_margin, radial_distance
from .disk import arc_feasible

__all__ = ["SketchBatchExtremes", "SlipFamily", "linear_extremes", "unanimous_sense", "PARTS"]

_HALF_PI = 0.5 * math.pi
_TWO_PI = 2.0 * math.pi
_ERR_FLOOR = 1e-7  # smallest stated error of a refined slipping extreme, relative (the refinement's
                   # shortfall against the single-sketch search stayed below 3e-9 on ~3000 random sketches)

PARTS = ("stick", "slip_up", "slip_down")
"""The parts of a sketch, in the column order of :class:`SketchBatchExtremes`."""


@dataclass(frozen=True)
class SketchBatchExtremes:
    """Extremes of ``w · r`` over each sketch of a batch, part by part.

    Attributes
    ----------
    ok : (K,) bool ndarray
        The batch method applies (see the module docstring); rows where it is
        False carry NaN and must be computed one sketch at a time.
    rotation_sense : (K,) object ndarray
        As :attr:`primitives.mechanics.sketch.disk.CORSketch.rotation_sense`: ``"cw"``, ``"ccw"``, ``"either"``
        or ``"none"`` (``""`` where not ``ok``).
    stick : (K, 2) ndarray
        Sticking-locus ends ``(y_low, y_high)`` on ``x = c_x``, rounded outward (NaN if empty).
    vmax, vmin : (K, 3) ndarray
        Largest and smallest ``w · r`` over the parts :data:`PARTS` (``-inf``/``+inf`` when a part is empty).
    emax, emin : (K, 3) ndarray
        Estimated errors of ``vmax`` (the true maximum may be larger by this much) and
        ``vmin`` (the true minimum may be smaller).
    pmax, pmin : (K, 3, 2) ndarray
        CORs attaining ``vmax`` and ``vmin`` (NaN where a part is empty): a sticking end, a
        boundary point of a slipping locus, or a COR just inside the zone edge where ``ω → ∞``.
    """

    ok: np.ndarray
    rotation_sense: np.ndarray
    stick: np.ndarray
    vmax: np.ndarray
    vmin: np.ndarray
    emax: np.ndarray
    emin: np.ndarray
    pmax: np.ndarray
    pmin: np.ndarray

    def extreme(self, maximize: bool = True):
        """Whole-sketch extreme: ``(value, error, part index)`` arrays over the batch."""
        v, e = (self.vmax, self.emax) if maximize else (self.vmin, self.emin)
        with np.errstate(invalid="ignore"):
            j = np.argmax(v, axis=1) if maximize else np.argmin(v, axis=1)
        rows = np.arange(len(j))
        return v[rows, j], e[rows, j], j


@functools.lru_cache(maxsize=64)
def _grid(kind: str, n: int) -> np.ndarray:
    """Constant sample grids of the batch, built once (read-only): ``lin`` (``np.linspace(-1, 1, n)``),
    ``unit`` (``np.linspace(0, 1, n)``), ``inner`` (the ``n`` inner points of ``np.linspace(0, 1, n + 2)``)
    and ``zone`` (the ``2 n`` zone-edge offsets ``±geomspace(1e-6, 1e3, n)`` of :func:`_slip_extremes`)."""
    if kind == "lin":
        g = np.linspace(-1.0, 1.0, n)
    elif kind == "unit":
        g = np.linspace(0.0, 1.0, n)
    elif kind == "inner":
        g = np.linspace(0.0, 1.0, n + 2)[1:-1]
    else:
        g = np.concatenate([-np.geomspace(1e-6, 1e3, n)[::-1], np.geomspace(1e-6, 1e3, n)])
    g.flags.writeable = False
    return g


def _wrap(x):
    return (x + math.pi) % _TWO_PI - math.pi


def _row_interp(x, xp, fp):
    """``np.interp`` row by row for (K, m) targets on (K, n) increasing tables, in one call."""
    K = xp.shape[0]
    span = np.maximum(xp[:, -1] - xp[:, 0], 1e-300)
    off = (np.arange(K) * 3.0)[:, None]
    xn = (xp - xp[:, :1]) / span[:, None] + off
    tn = np.clip((x - xp[:, :1]) / span[:, None], 0.0, 1.0) + off
    return np.interp(tn.ravel(), xn.ravel(), fp.ravel()).reshape(x.shape)


# --------------------------------------------------------------------------- sticking locus
def _stick_ends(cx, cy, scale, rm, sin_al, cone, a, n_grid: int = 241, n_geo: int = 120, m: int = 48,
                rtol: float = 1e-12, reference: bool = False):
    """Outermost ends of the sticking locus of each sketch (outward-rounded; NaN where empty).

    The whole search is one compiled call (:func:`primitives.mechanics._kernels.stick_ends`: grid, memberships,
    multisection, row by row) when it is built, else the grid's membership is one compiled loop
    (:func:`primitives.mechanics._kernels.stick_grid`) and the multisection of the two end brackets another
    (:func:`primitives.mechanics._kernels.stick_refine`, each bracket on its own) when they are built, else
    (and with ``reference``) one vectorised pass and numpy rounds over the whole batch: the same memberships,
    the same cuts, the same ends.
    """
    K = len(cx)
    lo, hi = cone
    if not reference and _kernels is not None and hasattr(_kernels, "stick_ends"):
        ends = np.empty((K, 2))
        f64 = lambda v: np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (K,)))  # noqa: E731
        _kernels.stick_ends(f64(cx), f64(cy), f64(scale), f64(rm), f64(lo), f64(hi), float(sin_al), float(a),
                            _grid("lin", n_grid), _grid("unit", n_geo), int(m), 12, float(rtol), ends)
        return ends
    u = _grid("lin", n_grid)[None, :]
    lg = _grid("unit", n_geo)[None, :]
    g = (1e-9 * scale)[:, None] * (rm / (1e-9 * scale))[:, None] ** lg
    cn = np.hypot(cx, cy)
    ux, uy = cx / cn, cy / cn
    with np.errstate(divide="ignore", invalid="ignore"):
        tl = (-a * a / cn - cx * ux) / uy              # the tip line at x = c_x (a grid point, as for one sketch)
    tl = np.where(np.isfinite(tl) & (np.abs(tl - cy) < rm), tl, cy + rm)
    ys = np.concatenate([cy[:, None] + rm[:, None] * u, cy[:, None] - g, cy[:, None] + g, tl[:, None]], axis=1)
    ys = np.sort(ys, axis=1)

    def inside(Y, k):
        """Exact sticking membership of (cx[k_i], Y[i, j])."""
        sh = Y.shape
        ccx, ccy = np.broadcast_to(cx[k][:, None], sh), np.broadcast_to(cy[k][:, None], sh)
        dy = Y - ccy
        s = np.sign(dy)
        s = np.where(np.abs(dy) * sin_al <= 1e-14 * scale[k][:, None], 0.0, s)
        res = np.zeros(sh, dtype=bool)
        okm = s != 0
        if np.any(okm):
            C = np.stack([ccx[okm], ccy[okm]], 1)
            P = np.stack([ccx[okm], Y[okm]], 1)
            res[okm] = arc_feasible(P, s[okm], np.broadcast_to(lo[k][:, None], sh)[okm],
                                    np.broadcast_to(hi[k][:, None], sh)[okm], C, a)
        return res

    if not reference and _kernels is not None and hasattr(_kernels, "stick_grid"):
        ins = np.empty(ys.shape, dtype=np.uint8)
        _kernels.stick_grid(np.ascontiguousarray(cx, dtype=float), np.ascontiguousarray(cy, dtype=float),
                            np.ascontiguousarray(scale, dtype=float), np.ascontiguousarray(lo, dtype=float),
                            np.ascontiguousarray(hi, dtype=float), float(sin_al), float(a),
                            np.ascontiguousarray(ys, dtype=float), ins)
        ins = ins.view(bool)
    else:
        ins = inside(ys, np.arange(K))
    any_in = ins.any(axis=1)
    rows = np.arange(K)
    i0 = np.argmax(ins, axis=1)                                   # first inside
    i1 = ys.shape[1] - 1 - np.argmax(ins[:, ::-1], axis=1)        # last inside
    frac = _grid("inner", m)[None, :]
    n_y = ys.shape[1]
    # both ends of every sketch as one batch of brackets (inside point, outside neighbour)
    kk = np.concatenate([rows, rows])
    idx = np.concatenate([i0, i1])
    step = np.repeat([-1, 1], K)
    y_in = ys[kk, idx]
    at_edge = idx == np.where(step < 0, 0, n_y - 1)
    y_out = np.where(at_edge, y_in, ys[kk, np.clip(idx + step, 0, n_y - 1)])
    active = np.concatenate([any_in, any_in]) & ~at_edge
    if not reference and _kernels is not None and hasattr(_kernels, "stick_refine"):
        lo2, hi2 = np.ascontiguousarray(lo[kk], dtype=float), np.ascontiguousarray(hi[kk], dtype=float)
        y_in, y_out = np.ascontiguousarray(y_in, dtype=float), np.ascontiguousarray(y_out, dtype=float)
        _kernels.stick_refine(np.ascontiguousarray(cx[kk], dtype=float), np.ascontiguousarray(cy[kk], dtype=float),
                              np.ascontiguousarray(scale[kk], dtype=float), lo2, hi2, float(sin_al), float(a),
                              y_in, y_out, np.ascontiguousarray(active, dtype=np.uint8), int(m), 12, float(rtol))
        active[:] = False
    for _ in range(12):
        active &= np.abs(y_in - y_out) > rtol * np.maximum(scale[kk], np.abs(y_in))
        if not np.any(active):
            break
        j = np.flatnonzero(active)
        Y = y_out[j, None] + (y_in - y_out)[j, None] * frac       # from the outside towards the inside
        hit = inside(Y, kk[j])
        has = hit.any(axis=1)
        first = np.argmax(hit, axis=1)
        r = np.arange(len(j))
        y_in[j] = np.where(has, Y[r, first], y_in[j])
        y_out[j] = np.where(has, np.where(first > 0, Y[r, np.maximum(first - 1, 0)], y_out[j]), Y[:, -1])
    # outward: the outside end of each final bracket
    ends = np.stack([y_out[:K], y_out[K:]], axis=1)
    ends[~any_in] = np.nan
    return ends


# --------------------------------------------------------------------------- slipping loci
class SlipFamily:
    """The cone-edge loci of a batch of (sketch, slip mode) rows: boundary points by (ν, polar angle).

    Row ``b`` has contact ``C[b]`` and slip mode ``up[b]``: its loci are {COR}_{α−ν} (slip up) or
    {COR}_{α+ν} (slip down), for ν in the friction interval.
    """

    def __init__(self, C, alpha, up, a: float, scale):
        self.C = C
        self.a = a
        self.scale = scale
        self.phi0 = alpha - _HALF_PI
        self.ah = np.array([math.cos(alpha), math.sin(alpha)])
        self.want = np.where(up, 1.0, -1.0)            # +1 up: phi = phi0 - nu; -1 down: phi0 + nu
        self._C = np.ascontiguousarray(C, dtype=float)
        self._scale = np.ascontiguousarray(np.broadcast_to(np.asarray(scale, dtype=float), (len(C),)))

    def frame(self, nu, b):
        """Force-line frame of the loci at ``nu`` (array) for rows ``b`` (same shape)."""
        phi = self.phi0 - self.want[b] * nu
        fx, fy = np.cos(phi), np.sin(phi)
        cx, cy = self.C[b, 0], self.C[b, 1]
        mm = fx * cy - fy * cx
        sg = np.where(mm >= 0, 1.0, -1.0)
        return fx, fy, -fy * sg, fx * sg, np.abs(mm), -sg       # f, n (CM -> line), d, locus sense

    def valid(self, X, Y, b, sense, d):
        """Kinematic consistency (sense and slip mode) of CORs (X, Y) of rows ``b``."""
        cx, cy = self.C[b, 0], self.C[b, 1]
        pr = (cx - X) * self.ah[0] + (cy - Y) * self.ah[1]
        s = -np.sign(pr)
        s = np.where(np.abs(pr) <= 1e-14 * self.scale[b], 0.0, s)
        mode = -s * np.sign(X - cx)
        return (d > 1e-13 * self.scale[b]) & (s == sense) & (s != 0) & (mode == self.want[b])

    def points(self, nu, off, b):
        """Boundary points of the loci at ``nu`` along polar angles ``off`` from each locus's tip direction.

        The angle is measured from the tip (the direction ``-n``), which turns with ν: an extreme keeps
        nearly the same offset as ν changes, so a zoom in (ν, offset) follows it along an axis.
        """
        if _kernels is None:
            return self.points_reference(nu, off, b)
        nu_, off_, b_ = np.broadcast_arrays(np.asarray(nu, dtype=float), np.asarray(off, dtype=float),
                                            np.asarray(b, dtype=np.intp))
        X, Y = np.empty(nu_.shape), np.empty(nu_.shape)
        V = np.empty(nu_.shape, dtype=np.uint8)
        _kernels.slip_points(np.ascontiguousarray(nu_).reshape(-1), np.ascontiguousarray(off_).reshape(-1),
                             np.ascontiguousarray(b_).reshape(-1), self._C, self.want, self._scale,
                             self.phi0, float(self.ah[0]), float(self.ah[1]), float(self.a),
                             X.reshape(-1), Y.reshape(-1), V.reshape(-1))
        return X, Y, V.view(bool)

    def points_reference(self, nu, off, b):
        """:meth:`points` in numpy (the reference of the compiled :func:`primitives.mechanics._kernels.slip_points`)."""
        fx, fy, nx, ny, d, sense = self.frame(nu, b)
        c0, s0 = -nx, -ny                        # unit tip direction
        co, so = np.cos(off), np.sin(off)
        ux, uy = c0 * co - s0 * so, s0 * co + c0 * so
        R = radial_distance(nx * ux + ny * uy, d, self.a)
        X, Y = R * ux, R * uy
        return X, Y, self.valid(X, Y, b, sense, d)


def _zoom(fam, sg, inc, x_nu, x_ang, px, py, h_nu, h_ang, w, nu_lo, nu_hi, iters, shrink, m_nu, m_ang, slope=None):
    """:func:`_zoom_reference` as one compiled loop (:func:`primitives.mechanics._kernels.slip_zoom`), if built.

    Same stencils, same moves, same widths; each seed stops on its own quiet steps, where the reference
    stops when all seeds of the batch are quiet (one numpy pass per step for the whole batch: its cost
    is the number of steps, about 15 numpy calls each, not the points). The compiled loop evaluates
    each seed's stencil point by point with the compiled ``slip_points`` arithmetic.
    """
    if _kernels is None or not hasattr(_kernels, "slip_zoom"):
        return _zoom_reference(fam, sg, inc, x_nu, x_ang, px, py, h_nu, h_ang, w, nu_lo, nu_hi, iters, shrink,
                               m_nu, m_ang, slope)
    B, S = inc.shape

    def f64(v):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (B, S))).copy()

    inc, x_nu, x_ang, px, py = f64(inc), f64(x_nu), f64(x_ang), f64(px), f64(py)
    gain = np.zeros((B, S))
    _kernels.slip_zoom(inc, x_nu, x_ang, px, py, f64(h_nu), f64(h_ang), f64(0.0 if slope is None else slope),
                       f64(sg), gain, fam._C, fam.want, fam._scale, fam.phi0, float(fam.ah[0]), float(fam.ah[1]),
                       float(fam.a), float(w[0]), float(w[1]), float(nu_lo), float(nu_hi), int(iters),
                       float(shrink), int(m_nu), int(m_ang))
    return inc, x_nu, x_ang, px, py, gain


def _zoom_reference(fam, sg, inc, x_nu, x_ang, px, py, h_nu, h_ang, w, nu_lo, nu_hi, iters, shrink, m_nu, m_ang,
                    slope=None):
    """Vectorised zoom search for the largest ``sg * (w . r)`` on the slipping loci, from (B, S) seeds.

    Each step evaluates an ``m_nu x m_ang`` stencil of half-widths ``(h_nu, h_ang)`` around every
    incumbent, moves to the best valid point if it improves, and shrinks the widths by ``shrink``.
    With ``slope`` (d angle / d ν of the ridge of extremes) the stencil is sheared along the ridge,
    which an axis-aligned stencil cannot follow.
    Returns ``(inc, x_nu, x_ang, px, py, gain)``: incumbent values (``-inf`` if none), their (ν, angle),
    the CORs ``(px, py)`` attaining them, and the last step's gain.
    """
    B, S = inc.shape
    sn = np.linspace(-1.0, 1.0, m_nu) if m_nu > 1 else np.zeros(1)
    sa = np.linspace(-1.0, 1.0, m_ang)
    rows = np.broadcast_to(np.arange(B)[:, None, None, None], (B, S, len(sn), 1))
    sg4 = np.broadcast_to(sg, (B, S))[:, :, None, None]
    has = np.isfinite(inc)
    gain = np.zeros((B, S))
    quiet = 0
    for _ in range(iters):
        if not np.any(has):
            break
        nus = np.clip(x_nu[:, :, None, None] + h_nu[:, :, None, None] * sn[None, None, :, None], nu_lo, nu_hi)
        angs = x_ang[:, :, None, None] + h_ang[:, :, None, None] * sa[None, None, None, :]
        if slope is not None:
            angs = angs + slope[:, :, None, None] * (nus - x_nu[:, :, None, None])
        Xr, Yr, Vr = fam.points(nus, angs, rows)                     # (B, S, nu, angle)
        gr = np.where(Vr, sg4 * (Xr * w[0] + Yr * w[1]), -np.inf).reshape(B, S, -1)
        j = np.argmax(gr, axis=2)
        gv = np.take_along_axis(gr, j[:, :, None], 2)[:, :, 0]
        better = (gv > inc) & has
        with np.errstate(invalid="ignore"):
            gain = np.where(better, gv - inc, 0.0)
        inc = np.where(better, gv, inc)
        x_nu = np.where(better, np.take_along_axis(nus[:, :, :, 0], (j // m_ang)[:, :, None], 2)[:, :, 0], x_nu)
        x_ang = np.where(better, np.take_along_axis(angs.reshape(B, S, -1), j[:, :, None], 2)[:, :, 0], x_ang)
        px = np.where(better, np.take_along_axis(Xr.reshape(B, S, -1), j[:, :, None], 2)[:, :, 0], px)
        py = np.where(better, np.take_along_axis(Yr.reshape(B, S, -1), j[:, :, None], 2)[:, :, 0], py)
        h_nu, h_ang = h_nu / shrink, h_ang / shrink
        # stop once the stencil is fine and two steps gained nothing (not before: a narrow extreme
        # next to an incumbent, e.g. just off a sharp locus tip, shows only at its own scale)
        rel = np.max(np.where(has, gain / np.maximum(1.0, np.abs(np.where(has, inc, 0.0))), 0.0))
        quiet = quiet + 1 if (rel <= 1e-14 and np.max(h_ang) <= 1e-7) else 0
        if quiet >= 2:
            break
    return inc, x_nu, x_ang, px, py, gain


def _slip_grid_reference(fam: SlipFamily, NU, off, w, twin: bool, sense, d, nx, ny):
    """The first samples of :func:`_slip_extremes` in numpy (the reference of the compiled
    :func:`primitives.mechanics._kernels.slip_grid`).

    Per row ``b`` and column ``j`` (the locus at ``NU[b, j]``, frame ``sense, d, nx, ny``): the best
    consistent sample of ``w . r`` (columns ``:J``) and of ``-w . r`` (columns ``J:``) among the boundary
    points at the polar angles ``off`` from the locus's tip and the tip itself. Returns
    ``(inc, x_ang, px, py, index, cw, ccw)``: values (``-inf`` if none), polar angles, CORs, sample
    indices (the tip is ``len(off)``) and whether a consistent sample of each sense was found per row.
    """
    a = fam.a
    B, J = NU.shape
    n_ang = len(off)
    bs = np.arange(B)
    ANG = np.broadcast_to(off[None, None, :], (B, J, n_ang))          # offsets from each tip direction
    if twin:
        # frictionless: the loci of slip up and slip down are the same ({COR}_{α-0} = {COR}_{α+0}, the same
        # contact in rows b and b + B/2): one boundary sample, each half's kinematic consistency
        h = B // 2
        Xh, Yh, _ = fam.points(np.broadcast_to(NU[:h, :, None], (h, J, n_ang)), ANG[:h],
                               np.broadcast_to(bs[:h, None, None], (h, J, n_ang)))
        X, Y = np.concatenate([Xh, Xh]), np.concatenate([Yh, Yh])
        V = fam.valid(X, Y, np.broadcast_to(bs[:, None, None], ANG.shape), sense[:, :, None], d[:, :, None])
    else:
        X, Y, V = fam.points(np.broadcast_to(NU[:, :, None], ANG.shape), ANG,
                             np.broadcast_to(bs[:, None, None], ANG.shape))
    # each locus's tip in closed form (eq. 1: a^2/d, or a when d >= a): along its axis the witch is
    # so sharp (radius of curvature d^3/(2a^2)) that the ray solution loses digits there
    tipd = np.where(d < a, a * a / np.where(d > 0, d, 1.0), a)
    tx, ty = -nx * tipd, -ny * tipd
    tv = fam.valid(tx, ty, np.broadcast_to(bs[:, None], NU.shape), sense, d)
    X = np.concatenate([X, tx[:, :, None]], axis=2)
    Y = np.concatenate([Y, ty[:, :, None]], axis=2)
    V = np.concatenate([V, tv[:, :, None]], axis=2)
    ANG = np.concatenate([ANG, np.zeros((B, J, 1))], axis=2)
    n_a = n_ang + 1
    sv = np.broadcast_to(sense[:, :, None], (B, J, n_a)).reshape(B, -1)
    val = (X * w[0] + Y * w[1]).reshape(B, -1)
    V = V.reshape(B, -1)
    g = np.where(V, val, np.nan).reshape(B, J, n_a)
    gg = np.concatenate([np.where(np.isnan(g), -np.inf, g), np.where(np.isnan(g), -np.inf, -g)], axis=1)
    aa = np.argmax(gg, axis=2)                                           # (B, 2J)
    col = np.tile(np.arange(J), 2)
    inc = np.take_along_axis(gg, aa[:, :, None], 2)[:, :, 0]
    x_ang = np.take_along_axis(ANG[:, col, :], aa[:, :, None], 2)[:, :, 0]
    px = np.take_along_axis(X[:, col, :], aa[:, :, None], 2)[:, :, 0]
    py = np.take_along_axis(Y[:, col, :], aa[:, :, None], 2)[:, :, 0]
    return inc, x_ang, px, py, aa, np.any(V & (sv < 0), axis=1), np.any(V & (sv > 0), axis=1)


def _slip_zone_reference(fam: SlipFamily, lam, w, fx, fy, nx, ny, d, sense):
    """The CORs next to the zone edge in :func:`_slip_extremes`, in numpy (the reference of the compiled
    :func:`primitives.mechanics._kernels.slip_zone`).

    For every row ``b`` and locus ``j`` (frame ``fx .. sense``, (B, J) arrays) the points
    ``c + lam (α̂_y, −α̂_x) + 1e-9 scale sense α̂`` (next to the edge normal through the contact, where
    ``ω → ∞``, nudged into the zone) that are in the locus and kinematically consistent. Returns
    ``(best, qx, qy, cw, ccw)``: per row the largest ``w · r`` (``best[:, 0]``) and ``−w · r``
    (``best[:, 1]``) among them (``-inf`` if none), their CORs, and whether one of each sense was found.
    """
    C, a = fam.C, fam.a
    B, J = fx.shape
    bs = np.arange(B)
    eps = 1e-9 * fam.scale[:, None, None]
    nh = np.array([fam.ah[1], -fam.ah[0]])
    Qx = C[:, None, None, 0] + lam[None, None, :] * nh[0] + eps * sense[:, :, None] * fam.ah[0]
    Qy = C[:, None, None, 1] + lam[None, None, :] * nh[1] + eps * sense[:, :, None] * fam.ah[1]
    inL = disk_locus_margin(Qx * fx[:, :, None] + Qy * fy[:, :, None], Qx * nx[:, :, None] + Qy * ny[:, :, None],
                            d[:, :, None], a) <= 0
    inL &= fam.valid(Qx, Qy, np.broadcast_to(bs[:, None, None], Qx.shape),
                     np.broadcast_to(sense[:, :, None], Qx.shape), np.broadcast_to(d[:, :, None], Qx.shape))
    qv = (Qx * w[0] + Qy * w[1]).reshape(B, -1)
    inL = inL.reshape(B, -1)
    qx, qy = Qx.reshape(B, -1), Qy.reshape(B, -1)
    best, px, py = np.empty((B, 2)), np.empty((B, 2)), np.empty((B, 2))
    for k, sgn in enumerate((1.0, -1.0)):
        zq = np.where(inL, sgn * qv, -np.inf)
        jq = np.argmax(zq, axis=1)
        best[:, k], px[:, k], py[:, k] = zq[bs, jq], qx[bs, jq], qy[bs, jq]
    sz = np.broadcast_to(sense[:, :, None], (B, J, len(lam))).reshape(B, -1)
    return best, px, py, np.any(inL & (sz < 0), axis=1), np.any(inL & (sz > 0), axis=1)


@functools.lru_cache(maxsize=8)
def _angles(n: int):
    """The polar angles ``pi * linspace(-1, 1, n)`` of the first samples and their spacings (``np.gradient``,
    one more: the tip's, the smallest), as :func:`_slip_extremes` builds them (read-only)."""
    off = math.pi * _grid("lin", n)
    h = np.gradient(off)
    h = np.append(h, np.min(h))
    off.flags.writeable = False
    h.flags.writeable = False
    return off, h


def _slip_extremes_fused(fam: SlipFamily, B, nu_lo, nu_hi, w, n_ang, n_ang_one, n_nu, n_zone, iters, shrink, n_st,
                         n_st_one, twins, senses_only=False, polish=3):
    """:func:`_slip_extremes` as one compiled call (:func:`primitives.mechanics._kernels.slip_extremes`): the
    same steps, the same kernels, no numpy between them."""
    interval = nu_hi > nu_lo
    uni = np.linspace(nu_lo, nu_hi, n_nu) if interval else np.array([float(nu_lo)])
    fine = np.linspace(nu_lo, nu_hi, 65)
    off, h_off = _angles(n_ang if interval else n_ang_one)
    lam = _grid("zone", n_zone) * max(fam.a, 1.0)
    twin = twins and nu_lo == nu_hi == 0.0 and B % 2 == 0
    val, err, qx, qy = (np.empty((B, 2)) for _ in range(4))
    cw, ccw = np.empty(B, dtype=np.uint8), np.empty(B, dtype=np.uint8)
    _kernels.slip_extremes(fam._C, np.ascontiguousarray(fam.want, dtype=float), fam._scale, float(fam.phi0),
                           float(fam.ah[0]), float(fam.ah[1]), float(fam.a), float(w[0]), float(w[1]), float(nu_lo),
                           float(nu_hi), uni, fine, _grid("unit", n_nu), off, h_off, lam, B // 2 if twin else 0,
                           0 if senses_only else int(iters), float(shrink), int(n_st if interval else n_st_one),
                           int(polish), _ERR_FLOOR, val, err, qx, qy,
                           cw, ccw)
    return (val[:, 0], val[:, 1], err[:, 0], err[:, 1], np.stack([qx[:, 0], qy[:, 0]], axis=1),
            np.stack([qx[:, 1], qy[:, 1]], axis=1), cw.view(bool), ccw.view(bool))


def _slip_extremes(fam: SlipFamily, B, nu_lo, nu_hi, w, n_ang: int = 49, n_ang_one: int = 257, n_nu: int = 6,
                   n_zone: int = 16, iters: int = 10, shrink: float = 3.0, n_st: int = 4, n_st_one: int = 5,
                   twins: bool = False, grid: str | None = None, fused: bool | None = None,
                   senses_only: bool = False, polish: int = 3):
    """(vmax, vmin, emax, emin, pmax, pmin, cw, ccw) of ``w . r`` over the slipping part of every row.

    ``twins``: rows ``b`` and ``b + B/2`` have the same contact (slip up, slip down); at ν = 0 their
    loci coincide and are sampled once.

    ``grid``: ``"compiled"`` or ``"reference"`` for the first samples and the zone-edge CORs
    (:func:`primitives.mechanics._kernels.slip_grid` and ``slip_zone``, or their numpy references
    :func:`_slip_grid_reference` and :func:`_slip_zone_reference`: the same numbers); by default the
    compiled loops where they are built.

    ``fused``: the whole function as one compiled call (:func:`_slip_extremes_fused`; by default where it is
    built and ``grid`` is not given), or (False) the numpy steps between the compiled loops, its reference.
    ``polish``: the steps of the zoom in angle alone that polishes every column before the zooms from the best
    ones (the ends of the friction interval go on from there to the same final width).
    ``senses_only``: the fused search may skip the zooms (``cw``/``ccw`` come from the first samples and the
    zone edge alone; the values are then NaN).

    ``vmax``/``vmin`` are -inf/+inf where the part is empty, ``pmax``/``pmin`` (B, 2) the CORs attaining
    them (NaN where empty); ``cw``/``ccw`` tell whether a sampled possible COR of that sense was found.
    """
    if fused or (fused is None and grid is None and _kernels is not None and hasattr(_kernels, "slip_extremes")):
        return _slip_extremes_fused(fam, B, nu_lo, nu_hi, w, n_ang, n_ang_one, n_nu, n_zone, iters, shrink, n_st,
                                    n_st_one, twins, senses_only, polish)
    a = fam.a
    bs = np.arange(B)
    # values of nu: uniform, plus uniform in the tip distance a^2/d (as for one sketch)
    if nu_hi > nu_lo:
        uni = np.linspace(nu_lo, nu_hi, n_nu)
        fine = np.broadcast_to(np.linspace(nu_lo, nu_hi, 65), (B, 65))
        d_f = fam.frame(fine, np.broadcast_to(bs[:, None], (B, 65)))[4]
        inv = 1.0 / np.maximum(d_f, 1e-12 * fam.scale[:, None])
        dinv = np.diff(inv, axis=1)
        mono = np.all(dinv >= 0, axis=1) | np.all(dinv <= 0, axis=1)
        order = np.argsort(inv, axis=1)
        inv_s = np.take_along_axis(inv, order, 1)
        nu_s = np.take_along_axis(fine, order, 1)
        tgt = inv_s[:, :1] + (inv_s[:, -1:] - inv_s[:, :1]) * _grid("unit", n_nu)[None, :]
        extra = np.where(mono[:, None], _row_interp(tgt, inv_s, nu_s), uni[None, :])
        NU = np.concatenate([np.broadcast_to(uni, (B, n_nu)), extra], axis=1)
        h_nu0 = (nu_hi - nu_lo) / (n_nu - 1)
    else:
        NU = np.full((B, 1), nu_lo)
        h_nu0 = 0.0
    J = NU.shape[1]
    if J == 1:
        n_ang = n_ang_one              # one locus per row: sample it as densely as the single sketch does
        n_st = n_st_one
    # polar angles about the CM, starting at each locus's tip (the direction -n)
    fx, fy, nx, ny, d, sense = fam.frame(NU, np.broadcast_to(bs[:, None], NU.shape))
    t = _grid("lin", n_ang)
    off = math.pi * t                                   # uniform in angle, t = 0 at the tip
    h_off = np.gradient(off)
    h_off = np.append(h_off, np.min(h_off))
    SG = np.repeat([1.0, -1.0], J)                                       # (2J,) objective of each seed
    col = np.tile(np.arange(J), 2)
    x_nu = NU[:, col]
    twin = twins and nu_lo == nu_hi == 0.0 and B % 2 == 0
    if grid == "compiled" or (grid is None and _kernels is not None and hasattr(_kernels, "slip_grid")):
        inc, x_ang, px, py = (np.empty((B, 2 * J)) for _ in range(4))
        aa = np.empty((B, 2 * J), dtype=np.intp)
        cw8, ccw8 = np.empty(B, dtype=np.uint8), np.empty(B, dtype=np.uint8)
        _kernels.slip_grid(np.ascontiguousarray(NU, dtype=float), np.ascontiguousarray(off), fam._C, fam.want,
                           fam._scale, fam.phi0, float(fam.ah[0]), float(fam.ah[1]), float(a), float(w[0]),
                           float(w[1]), B // 2 if twin else 0, inc, x_ang, px, py, aa, cw8, ccw8)
        cw_grid, ccw_grid = cw8.view(bool), ccw8.view(bool)
    else:
        inc, x_ang, px, py, aa, cw_grid, ccw_grid = _slip_grid_reference(fam, NU, off, w, twin, sense, d, nx, ny)
    # 1. polish the best sample of every value of nu (both objectives) by a zoom in the polar angle alone,
    #    so that the values of the columns can be compared
    h_ang0 = np.maximum(h_off[aa], 1e-6)
    inc, x_nu, x_ang, px, py, _ = _zoom(fam, SG, inc, x_nu, x_ang, px, py, np.zeros_like(x_nu), h_ang0, w,
                                        nu_lo, nu_hi, iters=polish, shrink=shrink, m_nu=1, m_ang=n_st)
    # 2. zoom in (nu, angle) from the two best columns of each objective, the stencil sheared along the
    #    ridge of column extremes (d offset / d nu from the polished columns, sorted by nu); and go on
    #    polishing the two ends of the friction interval (kept there)
    slope = np.zeros((B, 2 * J))
    free = []
    for o in (0, 1):
        cols = slice(o * J, (o + 1) * J)
        order = np.argsort(-np.where(np.isfinite(inc[:, cols]), inc[:, cols], -np.inf), axis=1)
        free += [o * J + order[:, 0]] + ([o * J + order[:, 1]] if J > 1 else [])
        if J > 1:
            by_nu = np.argsort(x_nu[:, cols], axis=1, kind="stable")
            xs = np.take_along_axis(x_nu[:, cols], by_nu, 1)
            ys_ = np.take_along_axis(np.where(np.isfinite(inc[:, cols]), x_ang[:, cols], 0.0), by_nu, 1)
            dx = np.diff(xs, axis=1)
            dy = _wrap(np.diff(ys_, axis=1))                      # offsets are angles: the ridge may cross ±π
            sl = np.where(dx > 1e-12, dy / np.where(dx > 1e-12, dx, 1.0), 0.0)
            sl = np.concatenate([sl[:, :1], 0.5 * (sl[:, 1:] + sl[:, :-1]), sl[:, -1:]], axis=1)
            back = np.empty_like(by_nu)
            np.put_along_axis(back, by_nu, np.broadcast_to(np.arange(J), (B, J)).copy(), 1)
            slope[:, cols] = np.take_along_axis(sl, back, 1)
    # (free seeds restart at a third of the sample spacing, to follow the ridge in nu; the ends go on
    # from where their polish stopped, to the same final width)
    groups = [(np.stack(free, axis=1), h_nu0, n_st if J > 1 else 1, 1, iters)]
    if J > 1:
        groups.append((np.stack([np.zeros(B, dtype=int), np.full(B, n_nu - 1),
                                 np.full(B, J), np.full(B, J + n_nu - 1)], axis=1), 0.0, 1, polish,
                       iters - (polish - 1)))
    incs, gains, sgs, pxs, pys = [], [], [], [], []
    for idx, hn, m_nu, done, its in groups:
        sg = np.take(SG, idx)
        tk = lambda v, idx=idx: np.take_along_axis(v, idx, 1)  # noqa: E731
        i2, _, _, px2, py2, g2 = _zoom(fam, sg, tk(inc), tk(x_nu), tk(x_ang), tk(px), tk(py), np.full(idx.shape, hn),
                                       tk(h_ang0) / shrink ** done, w, nu_lo, nu_hi, iters=its, shrink=shrink,
                                       m_nu=m_nu, m_ang=n_st, slope=tk(slope))
        incs.append(i2)
        gains.append(g2)
        sgs.append(sg)
        pxs.append(px2)
        pys.append(py2)
    inc, gain, sg, px, py = (np.concatenate(x, axis=1) for x in (incs, gains, sgs, pxs, pys))
    has = np.isfinite(inc)
    # the zone edge where omega -> inf (CORs next to the edge normal through c, nudged into the zone)
    lam = _grid("zone", n_zone) * max(a, 1.0)
    if grid == "compiled" or (grid is None and _kernels is not None and hasattr(_kernels, "slip_zone")):
        zbest, zx, zy = np.empty((B, 2)), np.empty((B, 2)), np.empty((B, 2))
        cw8, ccw8 = np.empty(B, dtype=np.uint8), np.empty(B, dtype=np.uint8)
        f64 = lambda v: np.ascontiguousarray(v, dtype=float)  # noqa: E731
        _kernels.slip_zone(lam, fam._C, fam.want, fam._scale, f64(fx), f64(fy), f64(nx), f64(ny), f64(d), f64(sense),
                           float(fam.ah[0]), float(fam.ah[1]), float(a), float(w[0]), float(w[1]), zbest, zx, zy,
                           cw8, ccw8)
        cw_zone, ccw_zone = cw8.view(bool), ccw8.view(bool)
    else:
        zbest, zx, zy, cw_zone, ccw_zone = _slip_zone_reference(fam, lam, w, fx, fy, nx, ny, d, sense)
    out = []
    for sgn in (1.0, -1.0):
        mine = has & (sg == sgn)
        zi = np.where(mine, inc, -np.inf)
        j = np.argmax(zi, axis=1)
        best = zi[bs, j]
        pt = np.stack([px[bs, j], py[bs, j]], axis=1)
        k = 0 if sgn > 0 else 1
        use_q = zbest[:, k] > best
        best = np.where(use_q, zbest[:, k], best)
        pt = np.where(use_q[:, None], np.stack([zx[:, k], zy[:, k]], axis=1), pt)
        # a seed still gaining could end above the best value: by up to 10x its last gain
        pot = np.where(mine, inc + 10.0 * gain, -np.inf)
        fin = np.isfinite(best)
        err = np.where(fin, np.maximum(np.max(pot, axis=1) - np.where(fin, best, 0.0),
                                       _ERR_FLOOR * np.maximum(1.0, np.abs(np.where(fin, best, 0.0)))), 0.0)
        out.append((sgn * best, err, np.where(fin[:, None], pt, np.nan)))
    (vmax, emax, pmax), (vmin, emin, pmin) = out
    cw = cw_grid | cw_zone
    ccw = ccw_grid | ccw_zone
    return vmax, vmin, emax, emin, pmax, pmin, cw, ccw


# --------------------------------------------------------------------------- the batch
def unanimous_sense(contact, edge_angle: float, mu_c) -> str | None:
    """The rotation sense of every possible COR when the friction cone alone decides it, else None.

    Each force ``f`` of the cone gives a locus {COR}_f of sense ``sign(c × f)`` (primitives.mechanics.locus);
    when the cone does not contain the line through the contact and the CM, every force of it, and so
    every possible COR of the sketch (sticking or slipping), has the same sense (Mason's voting
    theorem). Closed form, no sampling; None when the cone straddles the CM.

    Examples
    --------
    >>> import math
    >>> unanimous_sense((-0.9, 0.9), math.radians(60), 0.25), unanimous_sense((-0.9, 0.2), math.radians(60), 0.25)
    ('cw', 'ccw')
    >>> unanimous_sense((-0.9, 0.6), math.radians(60), 0.25) is None   # a force of the cone hits the CM
    True
    """
    c = np.asarray(contact, dtype=float).reshape(2)
    mu = check_mu(mu_c)
    phi0 = float(edge_angle) - _HALF_PI
    nhi = math.atan(mu[1])
    thc = math.atan2(c[1], c[0])
    for tgt in (thc, thc + math.pi):
        if (tgt - (phi0 - nhi)) % _TWO_PI <= 2 * nhi:
            return None
    cn = math.hypot(c[0], c[1])
    # a cone edge within rounding of the CM counts as through it (the single sketch then decides)
    if cn * min(abs(math.sin(phi0 - nhi - thc)), abs(math.sin(phi0 + nhi - thc))) <= 1e-12 * cn:
        return None
    m = math.cos(phi0) * c[1] - math.sin(phi0) * c[0]
    return "cw" if m > 0 else "ccw"


def linear_extremes(contacts, edge_angle: float, mu_c, radius: float, w,
                    senses_only: bool = False) -> SketchBatchExtremes:
    """Extremes of ``w · r`` over the disk COR sketches of a batch of contact points.

    Parameters
    ----------
    contacts : (K, 2) array_like
        Contact points (sketch frame: CM at the origin, pusher along +x).
    edge_angle : float
        α ∈ (0, π), shared by the batch.
    mu_c : float or (float, float)
        Pusher–part friction interval (a number ``m`` means ``[0, m]``).
    radius : float
        Disk support radius ``a``.
    w : (2,) array_like
        The linear function's weights.
    senses_only : bool
        Only ``ok``, ``rotation_sense`` and ``stick`` are wanted: the slipping loci are sampled but not
        searched, and their columns of ``vmax`` .. ``pmin`` are NaN.

    Returns
    -------
    SketchBatchExtremes

    Raises
    ------
    InputError
        Bad edge angle, friction, radius or contacts (NaN, at the CM).

    Examples
    --------
    >>> import math
    >>> from primitives.mechanics.sketch import cor_sketch
    >>> al = math.radians(60); w = (math.cos(al), math.sin(al))
    >>> c = [(-0.9, 0.6), (-0.8, 0.7)]
    >>> b = linear_extremes(c, al, (0.0, 0.25), 1.12, w)
    >>> bool(b.ok.all()), b.rotation_sense.tolist()
    (True, ['cw', 'cw'])
    >>> one = cor_sketch(c[0], al, (0.0, 0.25), __import__("primitives").Disk(1.12)).extreme_linear(w, False)
    >>> abs(float(b.extreme(False)[0][0]) - one.value) < 1e-9
    True

    References
    ----------
    Peshkin & Sanderson (1986), Part 2, section 3 (figures 3-2 to 3-6), section 4 (eq. 4).
    """
    C = np.asarray(contacts, dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(C)):
        raise InputError("contacts", "must be finite")
    al = float(edge_angle)
    if not (0.0 < al < math.pi):
        raise InputError("edge_angle", f"must lie in (0, pi), got {al}")
    mu = check_mu(mu_c)
    a = check_positive(radius, "radius")
    w = np.asarray(w, dtype=float).reshape(2)
    K = len(C)
    cx, cy = C[:, 0], C[:, 1]
    cn = np.hypot(cx, cy)
    if np.any(cn <= 1e-15 * a):
        raise InputError("contacts", "a contact point must not be at the centre of mass")
    scale = np.maximum(a, cn)
    nlo, nhi = math.atan(mu[0]), math.atan(mu[1])
    phi0 = al - _HALF_PI
    lo, hi = phi0 - nhi, phi0 + nhi
    thc = np.arctan2(cy, cx)
    # a consistent pure translation (force through the CM, section 3; as CORSketch.translation_mode)
    translation = np.zeros(K, dtype=bool)
    through = np.zeros(K, dtype=bool)
    for phi in (thc + math.pi, thc):
        delta = _wrap(phi - phi0)
        inside = np.abs(delta) <= nhi
        through |= inside
        u = -np.cos(al + delta) / np.cos(delta)
        translation |= inside & ((np.abs(u) <= 1e-14) | ((u > 0) & (-nhi <= delta) & (delta <= -nlo))
                                 | ((u < 0) & (nlo <= delta) & (delta <= nhi)))
    dmin = np.where(through, 0.0, cn * np.minimum(np.abs(np.sin(lo - thc)), np.abs(np.sin(hi - thc))))
    with np.errstate(divide="ignore"):
        # every COR of a cone locus is within a^2/d_min (eq. 1) or a of the CM; with a central force in
        # the cone the needle-shaped loci still bound a sticking COR (see primitives.mechanics.sketch._stick_intervals)
        rm = np.where(dmin > 0, np.maximum(a, a * a / np.where(dmin > 0, dmin, 1.0)) + cn + a,
                      np.where(cy != 0, 2.0 * (cx * cx + 2 * a * a) / np.abs(np.where(cy != 0, cy, 1.0)), np.inf)
                      + 2 * a + cn)
    ok = ~translation & (rm <= 1e8 * scale)
    rot = np.full(K, "", dtype=object)
    vmax = np.full((K, 3), np.nan)
    vmin, emax, emin = vmax.copy(), vmax.copy(), vmax.copy()
    stick = np.full((K, 2), np.nan)
    pmax = np.full((K, 3, 2), np.nan)
    pmin = pmax.copy()
    k = np.flatnonzero(ok)
    if len(k):
        Ck = C[k]
        ends = _stick_ends(Ck[:, 0], Ck[:, 1], scale[k], rm[k], math.sin(al),
                           (np.full(len(k), lo), np.full(len(k), hi)), a)
        stick[k] = ends
        sv = Ck[:, :1] * w[0] + ends * w[1]
        has = np.all(np.isfinite(ends), axis=1)
        vmax[k, 0] = np.where(has, np.max(sv, axis=1), -np.inf)
        vmin[k, 0] = np.where(has, np.min(sv, axis=1), np.inf)
        ys_max = np.where(np.argmax(sv, axis=1) == 0, ends[:, 0], ends[:, 1])
        ys_min = np.where(np.argmin(sv, axis=1) == 0, ends[:, 0], ends[:, 1])
        pmax[k, 0] = np.where(has[:, None], np.stack([Ck[:, 0], ys_max], 1), np.nan)
        pmin[k, 0] = np.where(has[:, None], np.stack([Ck[:, 0], ys_min], 1), np.nan)
        e0 = 1e-12 * np.maximum(1.0, np.abs(np.where(has, np.max(np.abs(sv), axis=1), 0.0)))
        emax[k, 0] = emin[k, 0] = np.where(has, e0, 0.0)
        cw = has & (ends[:, 0] < Ck[:, 1])          # on the sticking line the sense is sign(y - c_y)
        ccw = has & (ends[:, 1] > Ck[:, 1])
        n = len(k)
        up = np.repeat([True, False], n)
        fam = SlipFamily(np.concatenate([Ck, Ck]), al, up, a, np.concatenate([scale[k], scale[k]]))
        v1, v2, e1, e2, p1, p2, s1, s2 = _slip_extremes(fam, 2 * n, nlo, nhi, w, twins=True,
                                                        **({"senses_only": True} if senses_only else {}))
        if senses_only:
            v1, v2, e1, e2, p1, p2 = (np.full_like(x, np.nan) for x in (v1, v2, e1, e2, p1, p2))
        for col, rows in ((1, slice(0, n)), (2, slice(n, 2 * n))):
            vmax[k, col], vmin[k, col], emax[k, col], emin[k, col] = v1[rows], v2[rows], e1[rows], e2[rows]
            pmax[k, col], pmin[k, col] = p1[rows], p2[rows]
            cw |= s1[rows]
            ccw |= s2[rows]
        rot[k] = np.where(cw & ccw, "either", np.where(cw, "cw", np.where(ccw, "ccw", "none")))
    return SketchBatchExtremes(ok, rot, stick, vmax, vmin, emax, emin, pmax, pmin)
