"""Linear-programming oracle for the frictionless COR locus {COR}_f.

This module decides, for a single centre of rotation ``r``, whether some
support distribution on the support region ``S`` makes ``r`` the COR of a
part pushed with a force of direction ``f`` at the contact ``c``. It is the
independent test oracle for the closed-form disk locus and the engine of the
polygon-support locus (:mod:`primitives.polygon_locus`).

Exact reduction (see ``cor-locus-notes.md``, "Exact reduction")
---------------------------------------------------------------
A rotation about ``r`` with sense ``s`` slides the support point ``w`` along
``v(w) = s perp(w - r)/|w - r|``; quasi-static balance (Part 2, section 2,
the frictionless locus used for eq. 1) reads

    (f, c x f) = lam * sum_w p(w) (v(w), w x v(w)),     sum_w p(w) w = 0,

with loads ``p >= 0`` and ``lam > 0``. Taking moments about ``r`` forces
``s = sign((c - r) x f)``. Along a ray from ``r`` the map
``w -> (w, v(w), w x v(w))`` is affine in the distance, so the load of any
point of ``S`` splits exactly onto the two ends of its chord. The ends are
boundary points of ``S`` or -- when ``r`` lies in ``S`` -- the COR itself,
where a point mass ``q`` does not move and its static friction ``phi`` may
point anywhere with ``|phi| <= q``. Membership is therefore the LP
feasibility problem

    A x = (0, 0, f, c x f),  x >= 0,

whose columns are ``(w_i; v_i; w_i x v_i)`` for boundary samples ``w_i`` and
``(r; u_k; r x u_k)`` for ``u_k`` on a regular polygon inscribed in the unit
circle plus ``u = 0`` (``lam`` is absorbed into ``x``).

Error direction
---------------
Both discretisations (finitely many boundary samples, an inscribed friction
polygon) shrink the cone of achievable wrenches, so the LP's feasible set is a
*subset* of the true one: a feasible LP **proves** membership (the polished
certificate of :func:`support_for_lp` replays it to 1e-9), an infeasible LP
only says that ``r`` is outside or within the discretisation error of the
boundary. The error is ``O(N^-2)`` in the sample spacing; samples are
concentrated where the columns vary fastest, near the point of ``dS`` closest
to ``r`` (uniform in the angle seen from ``r``), and a sample never sits
*at* ``r`` (singular).

Two solvers
-----------
* **dense** (:func:`lp_contains`, ``method="dense"``): one ``linprog``/HiGHS
  LP over ``n_boundary`` samples per family and an inscribed
  ``n_friction``-gon. Simple and independent: the test oracle.
* **column generation** (:func:`force_interval_lp` by default, the polygon
  locus, and certificates the dense LP cannot find): the LP sees only a few
  columns; boundary columns are priced over a pool of ``n_pool`` samples per
  family, the COR-mass friction column is priced exactly over the unit circle
  (its reduced cost is linear in the direction), and HiGHS re-solves warm
  after each round. Stopping early (``_CG_STALL``) only shrinks the feasible
  set, so the error stays inward. Uses scipy's bundled HiGHS bindings
  (``scipy.optimize._highspy``); without them everything falls back to the
  dense LP.

References
----------
M. A. Peshkin and A. C. Sanderson, "The Motion of a Pushed, Sliding Object,
Part 2: Contact Friction", CMU-RI-TR-86-7, 1986 (sections 2 and 3).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Optional, Sequence

import numpy as np

from .errors import InputError
from .geometry import Disk, as_support, check_point, circumradius, cross, perp

__all__ = [
    "LPSettings",
    "lp_columns",
    "lp_contains",
    "lp_contains_many",
    "support_for_lp",
    "force_interval_lp",
    "ForceInterval",
    "support_key",
]

DEFAULT_N_BOUNDARY = 96
"""Boundary samples per family (uniform arc length + uniform angle seen from r)."""
DEFAULT_N_FRICTION = 96
"""Sides of the polygon inscribed in the unit circle for the COR point mass's friction
(relative inward error ``1 - cos(pi/96) = 5.4e-4`` on the friction magnitude)."""


@dataclass(frozen=True)
class LPSettings:
    """Discretisation of the membership LP.

    Attributes
    ----------
    n_boundary : int
        Samples of the support boundary in each of the two families (uniform
        arc length, and uniform in the angle seen from ``r``).
    n_friction : int
        Sides of the inscribed polygon of COR-mass friction directions.
    n_pool : int
        Candidates per family for column generation (friction then priced exactly).
    """

    n_boundary: int = DEFAULT_N_BOUNDARY
    n_friction: int = DEFAULT_N_FRICTION
    n_pool: int = 512

    def doubled(self) -> "LPSettings":
        return LPSettings(2 * self.n_boundary, 2 * self.n_friction, 2 * self.n_pool)


# -------------------------------------------------------------- LP backend
@lru_cache(maxsize=None)
def _highs():
    """HiGHS through scipy's bundled bindings (about half the overhead of ``linprog``), or None.

    Imported on first use: ``scipy.optimize`` costs about 0.3 s of import, and the fast
    paths (:mod:`primitives.lp_small`) need it only to fall back.
    """
    try:
        from scipy.optimize._highspy import _core
    except Exception:  # pragma: no cover - other scipy builds
        return None
    return _core if hasattr(_core, "_Highs") else None


def _have_highs() -> bool:
    return _highs() is not None


@dataclass(frozen=True)
class _LPResult:
    status: int  # 0 optimal, 2 infeasible, 3 unbounded, 4 other (as scipy.optimize.linprog)
    x: Optional[np.ndarray]
    message: str = ""


def _lp(cost, A, b, free_last: bool = False) -> _LPResult:
    """min cost.x s.t. A x = b, x >= 0 (the last variable free if ``free_last``), by HiGHS."""
    m, n = A.shape
    if _have_highs():
        try:
            return _lp_highs(cost, A, b, free_last)
        except Exception:  # pragma: no cover - binding mismatch: use the public API
            pass
    bounds = [(0, None)] * (n - 1) + [(None, None) if free_last else (0, None)]
    from scipy.optimize import linprog

    res = linprog(cost, A_eq=A, b_eq=b, bounds=bounds, method="highs")
    return _LPResult(int(res.status) if res.status in (0, 2, 3) else 4, res.x, str(res.message))


def _lp_highs(cost, A, b, free_last):
    m, n = A.shape
    h = _highs()._Highs()
    h.setOptionValue("output_flag", False)
    lp = _highs().HighsLp()
    lp.num_col_ = n
    lp.num_row_ = m
    inf = _highs().kHighsInf
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lo = np.zeros(n)
    if free_last:
        lo[-1] = -inf
    lp.col_lower_ = lo
    lp.col_upper_ = np.full(n, inf)
    lp.row_lower_ = np.asarray(b, dtype=float)
    lp.row_upper_ = np.asarray(b, dtype=float)
    lp.a_matrix_.format_ = _highs().MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, m * n + 1, m, dtype=np.int32)
    lp.a_matrix_.index_ = np.tile(np.arange(m, dtype=np.int32), n)
    lp.a_matrix_.value_ = np.ascontiguousarray(A.T).reshape(-1)
    h.passModel(lp)
    h.run()
    st = h.getModelStatus()
    S = _highs().HighsModelStatus
    if st == S.kUnboundedOrInfeasible:
        h.setOptionValue("presolve", "off")
        h.run()
        st = h.getModelStatus()
    if st == S.kOptimal:
        return _LPResult(0, np.array(h.getSolution().col_value))
    if st == S.kInfeasible:
        return _LPResult(2, None)
    if st == S.kUnbounded:
        return _LPResult(3, None)
    return _LPResult(4, None, h.modelStatusToString(st))


# ----------------------------------------------------------------- supports
def support_key(support) -> tuple:
    """A hashable key for a validated support (used for caching)."""
    if isinstance(support, Disk):
        return ("disk", float(support.radius))
    coords = np.asarray(support.exterior.coords, dtype=float)[:-1]
    return ("polygon",) + tuple(map(tuple, np.round(coords, 15).tolist()))


@lru_cache(maxsize=512)
def _support_from_key(key):
    if key[0] == "disk":
        return Disk(key[1])
    from shapely.geometry import Polygon

    return Polygon(key[1:])


def _inside_support(support, r: np.ndarray) -> bool:
    if isinstance(support, Disk):
        return float(np.hypot(*r)) <= support.radius
    import shapely

    return bool(shapely.intersects_xy(support, float(r[0]), float(r[1])))


def _disk_samples(a: float, r: np.ndarray, n: int) -> np.ndarray:
    psi = (np.arange(n) + 0.5) * (2 * math.pi / n)
    pts = [a * np.column_stack([np.cos(psi), np.sin(psi)])]
    rho = float(np.hypot(*r))
    if rho < a:
        th = np.arange(n) * (2 * math.pi / n) + math.atan2(-r[1], -r[0])
        u = np.column_stack([np.cos(th), np.sin(th)])
        ru = u @ r
        t = -ru + np.sqrt(np.maximum(ru * ru - rho * rho + a * a, 0.0))
        pts.append(r + t[:, None] * u)
    elif rho > 0:
        half = math.asin(min(1.0, a / rho))
        base = math.atan2(-r[1], -r[0])
        th = base + half * (np.arange(n) + 0.5 - n / 2) / (n / 2)
        u = np.column_stack([np.cos(th), np.sin(th)])
        ru = u @ r
        disc = np.sqrt(np.maximum(ru * ru - rho * rho + a * a, 0.0))
        pts.append(r + (-ru - disc)[:, None] * u)
        pts.append(r + (-ru + disc)[:, None] * u)
    return np.vstack(pts)


class _PolyData:
    """Per-polygon constants (vertices, edges, circumradius), cached by coordinate bytes."""

    __slots__ = ("A", "E", "scale", "arc")

    def __init__(self, A):
        self.A = A
        self.E = np.roll(A, -1, axis=0) - A
        self.scale = float(np.max(np.hypot(A[:, 0], A[:, 1])))
        self.arc = {}


_POLY_CACHE: dict = {}


def _polydata(coords: np.ndarray) -> _PolyData:
    key = coords.tobytes()
    pd = _POLY_CACHE.get(key)
    if pd is None:
        if len(_POLY_CACHE) > 512:
            _POLY_CACHE.clear()
        pd = _POLY_CACHE[key] = _PolyData(np.array(coords, dtype=float))
    return pd


def _ranks(k: np.ndarray) -> np.ndarray:
    """``concatenate([arange(1, m + 1) / (m + 1) for m in k])``, vectorised."""
    tot = int(k.sum())
    start = np.repeat(np.cumsum(k) - k, k)
    j = np.arange(tot) - start + 1
    return j / np.repeat(k + 1, k)


@lru_cache(maxsize=256)
def _arc_samples(key: tuple, n: int) -> np.ndarray:
    """Vertices plus about ``n`` points uniform in arc length (independent of r: cached)."""
    A = np.asarray(key, dtype=float)
    E = np.roll(A, -1, axis=0) - A
    L = np.hypot(E[:, 0], E[:, 1])
    k = np.maximum(0, np.ceil(n * L / L.sum()).astype(int) - 1)
    e = np.repeat(np.arange(len(A)), k)
    j = _ranks(k)
    out = np.vstack([A, A[e] + j[:, None] * E[e]])
    out.setflags(write=False)
    return out


def _polygon_samples(coords: np.ndarray, r: np.ndarray, n: int) -> np.ndarray:
    pd = _polydata(coords)
    A, E = pd.A, pd.E
    base = pd.arc.get(n)
    if base is None:
        base = pd.arc[n] = _arc_samples(tuple(map(tuple, A.tolist())), n)
    # uniform in the angle seen from r (vectorised over all edges)
    da = A - r
    db = da + E
    dth = np.arctan2(da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0], np.einsum("ij,ij->i", da, db))
    th0 = np.arctan2(da[:, 1], da[:, 0])
    k = np.maximum(0, np.ceil(n * np.abs(dth) / (2 * math.pi)).astype(int) - 1)
    if not k.sum():
        return np.array(base)
    e = np.repeat(np.arange(len(A)), k)
    th = th0[e] + dth[e] * _ranks(k)
    ux, uy = np.cos(th), np.sin(th)
    # r + t u = A + s E; crossing with u gives s = ((r - A) x u) / (E x u)
    Ee = E[e]
    den = Ee[:, 0] * uy - Ee[:, 1] * ux
    ok = np.abs(den) > 1e-300
    ra = r - A[e]
    sv = np.clip((ra[:, 0] * uy - ra[:, 1] * ux)[ok] / den[ok], 0.0, 1.0)
    return np.vstack([base, A[e[ok]] + sv[:, None] * Ee[ok]])


def _scale_of(support) -> float:
    if isinstance(support, Disk):
        return support.radius
    return _polydata(np.asarray(support.exterior.coords, dtype=float)[:-1]).scale


def boundary_samples(support, r, n: int) -> np.ndarray:
    """Sample points of ``dS`` for the LP at COR ``r`` (never within 1e-12 of ``r``)."""
    r = np.asarray(r, dtype=float)
    if isinstance(support, Disk):
        pts = _disk_samples(support.radius, r, n)
        scale = support.radius
    else:
        coords = np.asarray(support.exterior.coords, dtype=float)[:-1]
        pts = _polygon_samples(coords, r, n)
        scale = _polydata(coords).scale
    d = np.hypot(pts[:, 0] - r[0], pts[:, 1] - r[1])
    return pts[d > 1e-12 * scale]


def _friction_dirs(k: int) -> np.ndarray:
    th = np.arange(k) * (2 * math.pi / k)
    return np.vstack([np.column_stack([np.cos(th), np.sin(th)]), [[0.0, 0.0]]])


def lp_columns(support, r, sense: int, settings: LPSettings = LPSettings()):
    """The LP matrix at COR ``r`` with rotation sense ``sense``.

    Returns
    -------
    A : (5, m) ndarray
        Rows: centroid x, centroid y, force x, force y, moment about the CM.
    points : (m, 2) ndarray
        Support point of each column (``r`` for COR-mass columns).
    fric : (m, 2) ndarray
        Friction direction ``u_k`` of COR-mass columns, NaN for boundary columns.
    """
    r = np.asarray(r, dtype=float)
    w = boundary_samples(support, r, settings.n_boundary)
    d = w - r
    nd = np.hypot(d[:, 0], d[:, 1])
    v = sense * perp(d) / nd[:, None]
    mom = cross(w, v)
    cols = [np.column_stack([w, v, mom])]
    pts = [w]
    fric = [np.full_like(w, np.nan)]
    if _inside_support(support, r):
        u = _friction_dirs(settings.n_friction)
        cols.append(np.column_stack([np.tile(r, (len(u), 1)), u, cross(np.tile(r, (len(u), 1)), u)]))
        pts.append(np.tile(r, (len(u), 1)))
        fric.append(u)
    return np.vstack(cols).T, np.vstack(pts), np.vstack(fric)


def _validate(contact, force_dir, support):
    c = check_point(contact, "contact")
    f = check_point(force_dir, "force_dir")
    nf = float(np.hypot(*f))
    if nf == 0.0:
        raise InputError("force_dir", "must be a non-zero vector")
    support = as_support(support, "support")
    scale = circumradius(support)
    if float(np.hypot(*c)) <= 1e-12 * scale:
        raise InputError("contact", "the contact point must not be at the centre of mass")
    return c, f / nf, support


def _sense(c, f, r) -> int:
    m = float(cross(c - r, f))
    return 0 if m == 0.0 else (1 if m > 0 else -1)


def _solve_membership(c, f, support, r, settings):
    s = _sense(c, f, r)
    if s == 0:
        return None, s, None
    A, pts, fric = lp_columns(support, r, s, settings)
    b = np.array([0.0, 0.0, f[0], f[1], float(cross(c, f))])
    res = _lp(np.zeros(A.shape[1]), A, b)
    if res.status != 0:
        return None, s, None
    return res.x, s, (A, b, pts, fric)


@lru_cache(maxsize=65536)
def _contains_cached(c, f, skey, r, settings) -> bool:
    x, _, _ = _solve_membership(np.array(c), np.array(f), _support_from_key(skey), np.array(r), settings)
    return x is not None


def lp_contains(contact, force_dir, support, r, n_boundary: int = DEFAULT_N_BOUNDARY,
                n_friction: int = DEFAULT_N_FRICTION) -> bool:
    """Whether the discretised LP proves ``r`` in {COR}_f.

    Parameters
    ----------
    contact : (2,) array_like
        Contact point ``c`` relative to the CM.
    force_dir : (2,) array_like
        Direction of the pushing force (normalised here).
    support : Disk or polygon
        Support region containing the CM.
    r : (2,) array_like
        Candidate COR.
    n_boundary, n_friction : int
        Discretisation (see :class:`LPSettings`).

    Returns
    -------
    bool
        True only if a support distribution was found (exact up to the LP's
        1e-9 feasibility tolerance, see :func:`support_for_lp`). The error is
        inward only: False may be returned for points within the
        discretisation error inside the boundary.

    Raises
    ------
    InputError
        Non-finite input, zero force, contact at the CM, CM outside support.

    Example
    -------
    >>> from primitives.geometry import Disk
    >>> lp_contains((-0.5, -0.5), (0.0, 1.0), Disk(1.0), (0.0, 0.0))
    True
    >>> lp_contains((-0.5, -0.5), (0.0, 1.0), Disk(1.0), (5.0, 0.0))
    False
    """
    c, f, support = _validate(contact, force_dir, support)
    r = check_point(r, "r")
    return _contains_cached(tuple(c), tuple(f), support_key(support), tuple(r),
                            LPSettings(int(n_boundary), int(n_friction)))


def lp_contains_many(contact, force_dir, support, points, n_boundary: int = DEFAULT_N_BOUNDARY,
                     n_friction: int = DEFAULT_N_FRICTION) -> np.ndarray:
    """Vectorised :func:`lp_contains` over an (n, 2) array of CORs (one LP each)."""
    c, f, support = _validate(contact, force_dir, support)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(pts)):
        raise InputError("points", "must be finite")
    settings = LPSettings(int(n_boundary), int(n_friction))
    key = support_key(support)
    return np.array([_contains_cached(tuple(c), tuple(f), key, tuple(p), settings) for p in pts], dtype=bool)


# ------------------------------------------------------------ certificates
def _certificate_class():
    from .locus import SupportCertificate  # the one certificate type (lazy: locus imports this module lazily)

    return SupportCertificate


def _balance_residual(c, f, r, s, pts, loads, q, phi, lam) -> float:
    d = pts - r
    v = s * perp(d) / np.hypot(d[:, 0], d[:, 1])[:, None]
    force = loads @ v + phi
    mom = float(loads @ cross(pts, v)) + float(cross(r, phi))
    cen = loads @ pts + q * r
    F = np.array([f[0], f[1], float(cross(c, f))])
    return float(max(np.max(np.abs(cen)), np.max(np.abs(lam * np.append(force, mom) - F))))


def _polish(A, b, x):
    """Re-solve the equalities on the active columns by non-negative least squares."""
    tol = 1e-10 * max(1.0, float(np.max(x)))
    act = np.nonzero(x > tol)[0]
    best = x
    for thr in (tol, 0.0):
        act = np.nonzero(x > thr)[0] if thr > 0 else np.argsort(-x)[: max(len(act), 5)]
        from scipy.optimize import nnls

        sol, _ = nnls(A[:, act], b, maxiter=50 * len(act) + 50)
        y = np.zeros_like(x)
        y[act] = sol
        if np.max(np.abs(A @ y - b)) <= np.max(np.abs(A @ best - b)):
            best = y
        if np.max(np.abs(A @ best - b)) < 1e-13:
            break
    return best


def _membership_cg(c, f, support, r, s, n_pool=None):
    """Membership by column generation (exactly priced friction); returns (x, (A, b, pts, fric)) or (None, None)."""
    d = c - r
    e1 = s * perp(d) / float(np.hypot(*d))
    e2 = perp(e1)
    n_pool = 4 * DEFAULT_N_POOL if n_pool is None else n_pool
    bf = float(f @ e2) / float(f @ e1)  # f is parallel to e1 + bf e2 (f @ e1 > 0 by the sense)
    hint = None
    for _ in range(4):  # refine around the best support found so far (boundary and friction fans)
        sol = {}
        out = []
        try:
            val = _interval_cg(c, support, r, s, 1, n_pool, fix_b=bf, solution=sol, hint=hint, out=out)
        except _CGFailure:
            return None, None
        if val is not None and sol:
            break
        if len(out) < 2:
            return None, None
        hint = (out[0], out[1])
    if val is None or not sol:
        return None, None
    A = sol["A"][:, 11:]
    x = sol["x"][11:] / math.hypot(1.0, bf)  # rescale to the unit force f
    cm = sol["colmap"][11:]
    pts = np.where((cm >= 0)[:, None], sol["w"][np.maximum(cm, 0)], r[None, :])
    fric = np.where((cm >= 0)[:, None], np.nan, A[2:4].T)
    b = np.array([0.0, 0.0, f[0], f[1], float(cross(c, f))])
    return x, (A, b, pts, fric)


def support_for_lp(locus_or_params, r, n_boundary: int = DEFAULT_N_BOUNDARY,
                   n_friction: int = DEFAULT_N_FRICTION):
    """A polished support distribution making ``r`` the COR of {COR}_f.

    Parameters
    ----------
    locus_or_params : CORLocus or tuple
        A locus (anything with ``contact``, ``force_dir``, ``support``) or a
        tuple ``(contact, force_dir, support)``.
    r : (2,) array_like
        The COR to certify.
    n_boundary, n_friction : int
        Initial discretisation; it is refined (x4, twice) before giving up.

    Returns
    -------
    SupportCertificate
        ``points (k, 2)`` on ``dS``, ``loads (k,)``, ``cor_mass``,
        ``cor_friction (2,)`` (``|cor_friction| <= cor_mass``), ``sense``,
        ``lam`` and ``residual`` (<= 1e-9 after polishing: the LP solution's
        active columns are re-solved by non-negative least squares).

    Raises
    ------
    InputError
        If ``r`` is not proven to be in the locus (outside, on the force line,
        or within the discretisation error of the boundary), or if the
        balance cannot be polished to 1e-9.

    Example
    -------
    >>> from primitives.geometry import Disk
    >>> cert = support_for_lp(((-0.5, -0.5), (0.0, 1.0), Disk(1.0)), (0.3, -0.2))
    >>> bool(cert.residual <= 1e-9 and abs(cert.loads.sum() + cert.cor_mass - 1) < 1e-12)
    True
    """
    if isinstance(locus_or_params, tuple):
        contact, force_dir, support = locus_or_params
    else:
        contact, force_dir, support = locus_or_params.contact, locus_or_params.force_dir, locus_or_params.support
    c, f, support = _validate(contact, force_dir, support)
    r = check_point(r, "r")
    settings = LPSettings(int(n_boundary), int(n_friction))
    for _ in range(3):
        x, s, data = _solve_membership(c, f, support, r, settings)
        if x is not None:
            break
        settings = LPSettings(4 * settings.n_boundary, 4 * settings.n_friction)
    if x is None and s != 0 and _have_highs():
        x, data = _membership_cg(c, f, support, r, s)
    if x is None:
        why = "it lies on the force line" if s == 0 else "no support distribution found"
        raise InputError("r", f"{r.tolist()} is not in the COR locus ({why})")
    A, b, pts, fric = data
    x = _polish(A, b, x)
    keep = x > 0
    is_cor = ~np.isnan(fric[:, 0])
    lam = float(x.sum())
    xb = x[keep & ~is_cor] / lam
    q = float(x[keep & is_cor].sum()) / lam
    phi = (x[keep & is_cor] @ fric[keep & is_cor]) / lam if np.any(keep & is_cor) else np.zeros(2)
    P = pts[keep & ~is_cor]
    res = _balance_residual(c, f, r, s, P, xb, q, phi, lam)
    if not res <= 1e-9:
        raise InputError("r", f"{r.tolist()}: certificate balances only to {res:.3g} (> 1e-9); "
                              "the COR is too close to the locus boundary")
    cls = _certificate_class()
    return cls(points=P, loads=xb, cor_mass=q, cor_friction=np.asarray(phi, dtype=float), sense=s, lam=lam,
               residual=res)


# ------------------------------------------------- column generation (fast path)
DEFAULT_N_POOL = 512
_CG_STALL = 1e-6
"""Column generation stops when a round improves ``b`` by less than this (relative): the
interval then errs inward by about that much (1e-6 rad in angle, far below the radial tolerance)."""
"""Boundary candidates per family for column generation (the LP sees only a few)."""


def _col_block(A):
    m, n = A.shape
    return (np.arange(0, m * n, m, dtype=np.int32), np.tile(np.arange(m, dtype=np.int32), n),
            np.ascontiguousarray(A.T).reshape(-1))


_SOLVER = None
_PRESOLVE = "off"  # tiny LPs re-solved warm after adding columns: presolve only costs time


def _solver():
    """One reusable HiGHS instance (its options set once; each solve passes a new model).

    Not thread-safe: use processes for parallel work (as pytest-xdist does)."""
    global _SOLVER
    if _SOLVER is None:
        h = _highs()._Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("dual_feasibility_tolerance", 1e-9)
        h.setOptionValue("primal_feasibility_tolerance", 1e-9)
        _SOLVER = h
    h = _SOLVER
    h.setOptionValue("presolve", _PRESOLVE)
    return h


def _dunit_perp(d, dd):
    """Derivative of ``perp(d)/|d|`` when ``d`` moves with velocity ``dd``."""
    n = float(np.hypot(*d))
    return perp(dd) / n - perp(d) * float(d @ dd) / n ** 3


def _envelope(c, r, s, dr, A, colmap, w, x, y, which):
    """d atan(b*) / dt for ``r(t) = r + t dr`` (see :func:`_interval_cg`)."""
    d = c - r
    de1 = s * _dunit_perp(d, -dr)
    de2 = perp(de1)
    dbeq = np.array([0.0, 0.0, de1[0], de1[1], float(cross(c, de1))])
    dAx = np.zeros(5)
    b = x[0]
    dAx -= b * np.array([0.0, 0.0, de2[0], de2[1], float(cross(c, de2))])  # the b column is -wrench(e2)
    act = np.nonzero(x > 0)[0]
    for j in act:
        if j < 11:
            continue
        k = colmap[j]
        if k >= 0:
            wj = w[k]
            dv = s * _dunit_perp(wj - r, -dr)
            dAx += x[j] * np.array([0.0, 0.0, dv[0], dv[1], float(cross(wj, dv))])
        else:  # COR-mass column (r; u; r x u)
            u = A[2:4, j]
            dAx += x[j] * np.array([dr[0], dr[1], 0.0, 0.0, float(cross(dr, u))])
    dV = float(y @ (dbeq - dAx))
    db = -which * dV  # the objective is -which * b
    return db / (1.0 + b * b)


def _boundary_fan(support, pts, ks=range(5, 14)) -> np.ndarray:
    """Points of ``dS`` near each of ``pts`` (on ``dS``) at geometric offsets along the boundary
    (``+-2^-k`` of the perimeter for ``k`` in ``ks``)."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    if not len(pts):
        return pts
    offs = np.array([sg * 0.5 ** k for k in ks for sg in (-1, 1)])  # fractions of the perimeter
    if isinstance(support, Disk):
        a = support.radius
        ang = np.arctan2(pts[:, 1], pts[:, 0])[:, None] + 2 * math.pi * offs[None, :]
        return a * np.column_stack([np.cos(ang).ravel(), np.sin(ang).ravel()])
    V = np.asarray(support.exterior.coords, dtype=float)
    E = np.diff(V, axis=0)
    L = np.hypot(E[:, 0], E[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(L)])
    per = cum[-1]
    # arc-length coordinate of each point: projection on its nearest edge
    rel = pts[:, None, :] - V[None, :-1, :]
    tt = np.clip(np.einsum("pei,ei->pe", rel, E) / (L * L)[None, :], 0.0, 1.0)
    proj = V[None, :-1, :] + tt[..., None] * E[None, :, :]
    dist = np.hypot(*(proj - pts[:, None, :]).transpose(2, 0, 1))
    e = np.argmin(dist, axis=1)
    s0 = cum[e] + tt[np.arange(len(pts)), e] * L[e]
    sq = np.mod(s0[:, None] + per * offs[None, :], per).ravel()
    k = np.clip(np.searchsorted(cum, sq, side="right") - 1, 0, len(L) - 1)
    return V[k] + ((sq - cum[k]) / L[k])[:, None] * E[k]


class _CGFailure(RuntimeError):
    """The warm-started solver returned a non-definitive status (the caller falls back to the dense LP)."""


def _interval_cg(c, support, r, s, which, n_pool=DEFAULT_N_POOL, max_rounds=40, hint=None, out=None,
                 fix_b=None, solution=None, dr=None, deriv=None):
    """One end of the force interval by column generation over a dense candidate pool.

    Boundary columns are priced over ``boundary_samples(support, r, n_pool)``;
    the COR-mass friction column is priced **exactly** over the unit circle
    (the reduced cost is linear in ``u``, so the best ``u`` is a normalised
    vector). Two phases (artificials, then the objective), each re-solved
    with HiGHS warm starts after adding the improving columns. Returns
    ``atan(b)`` of the extreme ``b``, ``+-pi/2`` if unbounded, None if infeasible.

    ``hint``: (k, 2) boundary points (e.g. the support of a nearby solution)
    added to the pool and to the initial working set; if ``out`` is a list, the
    support points of the solution are appended to it. ``fix_b``: solve the
    feasibility problem for the single force ``e1 + fix_b e2`` instead (phase 1
    only); then ``solution`` (a dict) receives the working columns and values.
    ``dr``: a direction of motion of ``r``; ``deriv`` (a list) then receives the
    derivative of the returned ``atan(b)`` along ``dr``, by the envelope theorem
    (``dV = y . (d beq - dA x)`` with the optimal duals ``y``, the working
    columns held fixed).
    """
    inf = _highs().kHighsInf
    d = c - r
    e1 = s * perp(d) / float(np.hypot(*d))
    e2 = perp(e1)
    w = boundary_samples(support, r, n_pool)
    nh = 0
    hint_u = None
    if isinstance(hint, tuple):
        hint, hint_u = hint
    if hint is not None and len(hint):
        hw = np.asarray(hint, dtype=float).reshape(-1, 2)
        hw = np.vstack([hw, _boundary_fan(support, hw)])
        hw = hw[np.hypot(hw[:, 0] - r[0], hw[:, 1] - r[1]) > 1e-9 * _scale_of(support)]
        nh = len(hw)
        w = np.vstack([hw, w])
    dw = w - r
    v = s * perp(dw) / np.hypot(dw[:, 0], dw[:, 1])[:, None]
    pool = np.column_stack([w, v, cross(w, v)]).T  # (5, M)
    inside = _inside_support(support, r)
    beq = np.array([0.0, 0.0, e1[0], e1[1], float(cross(c, e1))])
    colb = -np.array([0.0, 0.0, e2[0], e2[1], float(cross(c, e2))])
    pr = perp(r)
    fan_done = False
    # initial working set: b, 10 artificials, a coarse subset of the pool, some friction columns
    step = max(1, pool.shape[1] // (12 if nh else 24))
    chosen = np.zeros(pool.shape[1], dtype=bool)
    chosen[nh::step] = True
    chosen[:nh] = True
    cols = [colb[:, None], np.hstack([np.eye(5), -np.eye(5)]), pool[:, chosen]]
    colmap = [-1] * 11 + list(np.nonzero(chosen)[0])
    if inside:
        u = _friction_dirs(16)
        if hint_u is not None and len(hint_u):
            hu = np.asarray(hint_u, float).reshape(-1, 2)
            hu = hu[np.hypot(hu[:, 0], hu[:, 1]) > 0.5]
            th = np.arctan2(hu[:, 1], hu[:, 0])[:, None] + np.array(
                [0.0] + [sg * math.pi / 4 ** k for k in range(3, 9) for sg in (-1, 1)])[None, :]
            u = np.vstack([np.column_stack([np.cos(th).ravel(), np.sin(th).ravel()]), u])
            fan_done = True
        cols.append(np.vstack([np.tile(r[:, None], (1, len(u))), u.T, (u @ pr)[None, :]]))
        colmap += [-1] * len(u)
    A0 = np.hstack(cols)
    n0 = A0.shape[1]
    h = _solver()
    h.clearModel()
    cost = np.zeros(n0)
    cost[1:11] = 1.0
    lo = np.zeros(n0)
    up = np.full(n0, inf)
    lo[0] = -inf if fix_b is None else float(fix_b)
    up[0] = inf if fix_b is None else float(fix_b)
    h.addRows(5, beq, beq, 0, np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0))
    st, ix, val = _col_block(A0)
    h.addCols(n0, cost, lo, up, A0.size, st, ix, val)
    S = _highs().HighsModelStatus
    scale = max(1.0, float(np.max(np.abs(pool[:2]))))

    allcols = [A0]

    def add(Anew):
        allcols.append(Anew)
        k = Anew.shape[1]
        st, ix, val = _col_block(Anew)
        h.addCols(k, np.zeros(k), np.zeros(k), np.full(k, inf), Anew.size, st, ix, val)

    art = np.arange(1, 11, dtype=np.int32)

    def set_phase(phase):
        if phase == 2:
            h.changeColsBounds(10, art, np.zeros(10), np.zeros(10))
            h.changeColsCost(11, np.arange(0, 11, dtype=np.int32), np.append(-float(which), np.zeros(10)))
        else:
            h.changeColsBounds(10, art, np.zeros(10), np.full(10, inf))
            h.changeColsCost(11, np.arange(0, 11, dtype=np.int32), np.append(0.0, np.ones(10)))

    # with a hint from a nearby solve the working set is usually feasible already: try the
    # objective first and fall back to the artificial phase only if the solver says infeasible
    phases = (1, 2)
    solved = False
    if nh and fix_b is None:
        set_phase(2)
        h.run()
        if h.getModelStatus() in (S.kInfeasible, S.kUnboundedOrInfeasible):
            set_phase(1)
        else:
            phases = (2,)
            solved = True
    for phase in phases:
        last_obj = None
        if phase == 2 and phases == (1, 2):
            set_phase(2)
        for _ in range(max_rounds):
            if not solved:
                h.run()
            solved = False
            ms = h.getModelStatus()
            if ms == S.kUnboundedOrInfeasible:
                h.setOptionValue("presolve", "off")
                h.run()
                ms = h.getModelStatus()
            if ms == S.kUnbounded:
                return which * math.pi / 2 if phase == 2 else None
            if ms == S.kInfeasible:
                return None
            if ms != S.kOptimal:
                raise _CGFailure(h.modelStatusToString(ms))
            y = np.array(h.getSolution().row_dual)
            red = -(y @ pool)
            red[chosen] = 0.0
            thr = -1e-8 * max(1.0, float(np.max(np.abs(y))))
            obj = h.getInfo().objective_function_value
            if last_obj is not None and obj >= last_obj - _CG_STALL * max(1.0, abs(obj)) and phase == 2:
                # the tail of column generation: stopping early only shrinks the interval (inward),
                # by about the last improvement (< _CG_STALL relative in b)
                break
            last_obj = obj
            new = []
            bad = np.nonzero(red < thr)[0]
            if len(bad):
                # the most negative reduced cost of each of 12 stretches of the pool (spread the new columns)
                chunk = bad * 12 // pool.shape[1]
                order = np.lexsort((red[bad], chunk))
                first = np.ones(len(order), dtype=bool)
                first[1:] = chunk[order][1:] != chunk[order][:-1]
                k = bad[order[first]]
                k = k[np.argsort(red[k])[:12]]
                chosen[k] = True
                new.append(pool[:, k])
                colmap += list(k)
            if inside:
                g = y[2:4] + y[4] * pr
                ng = float(np.hypot(*g))
                base = -float(y[:2] @ r)
                if base - ng < thr and ng > 0:
                    # a fan of directions around the best one: the cutting-plane tail on the
                    # circle would otherwise take many rounds (error shrinks ~4x per round)
                    thg = math.atan2(g[1], g[0])
                    fan = thg + np.array([0.0] + [sg * math.pi / 4 ** k for k in range(3, 9) for sg in (-1, 1)])
                    if fan_done:
                        fan = fan[:1]
                    fan_done = True
                    uu = np.column_stack([np.cos(fan), np.sin(fan)])
                    new.append(np.vstack([np.tile(r[:, None], (1, len(uu))), uu.T, (uu @ pr)[None, :]]))
                    colmap += [-1] * len(uu)
                elif base < thr:
                    new.append(np.array([[r[0]], [r[1]], [0.0], [0.0], [0.0]]))
                    colmap.append(-1)
            if not new:
                break
            add(np.hstack(new))
        if phase == 1 and h.getInfo().objective_function_value > 1e-10 * scale:
            if out is not None:  # the closest the working set came: hints for a refined retry
                x = np.array(h.getSolution().col_value)
                cm = np.asarray(colmap)
                act = (cm >= 0) & (x > 0)
                out.append(w[cm[act]])
                fr = (cm < 0) & (x > 0)
                fr[:11] = False
                out.append(np.hstack(allcols)[2:4, fr].T.copy())
            return None
        if fix_b is not None:
            if solution is not None:
                solution["A"] = np.hstack(allcols)
                solution["x"] = np.array(h.getSolution().col_value)
                solution["colmap"] = np.asarray(colmap)
                solution["w"] = w
            return math.atan(float(fix_b))
    x = np.array(h.getSolution().col_value)
    if dr is not None and deriv is not None:
        y = np.array(h.getSolution().row_dual)
        deriv.append(_envelope(c, r, s, np.asarray(dr, float), np.hstack(allcols), np.asarray(colmap), w, x, y,
                               which))
    if out is not None:
        cm = np.asarray(colmap)
        act = (cm >= 0) & (x > 0)
        out.append(w[cm[act]])
        fr = (cm < 0) & (x > 0)
        fr[:11] = False
        Aall = np.hstack(allcols)
        out.append(Aall[2:4, fr].T.copy())
    return math.atan(x[0])


# --------------------------------------------------------- force interval
@dataclass(frozen=True)
class ForceInterval:
    """Force directions ``f`` (angles, radians) for which ``r`` is in {COR}_f with sense ``sense``.

    The set is the closed angular interval ``[lo, hi]`` (``hi - lo < pi``),
    contained in the open half-plane ``sense * (c - r) x f > 0``. Endpoints at
    ``mid -/+ pi/2`` are open (the force line would pass through ``r``). The
    set for the opposite sense is the antipodal interval ``[lo + pi, hi + pi]``
    (reversing every load's sliding direction negates every wrench).

    Attributes
    ----------
    r : (2,) ndarray
    sense : int
    lo, hi : float
        Interval ends (``hi >= lo``), NaN when empty.
    feasible : bool
        False when no force direction makes ``r`` a COR of this sense.
    mid : float
        Angle of the reference direction ``sense * perp(c - r)`` (inside the half-plane).
    message : str
    """

    r: np.ndarray
    sense: int
    lo: float
    hi: float
    feasible: bool
    mid: float
    message: str = ""

    def margin(self, phi: float) -> float:
        """Signed angular distance of ``phi`` inside the interval (negative outside)."""
        if not self.feasible:
            return -math.pi
        d = (phi - self.mid + math.pi) % (2 * math.pi) - math.pi
        return min(d - (self.lo - self.mid), (self.hi - self.mid) - d)

    def contains(self, phi: float, tol: float = 0.0) -> bool:
        return self.margin(phi) >= -tol


def _interval_lp(c, support, r, s, settings, which):
    """One side of the force interval: min (which=-1) or max (+1) of b with f = e1 + b e2."""
    d = c - r
    nd = float(np.hypot(*d))
    e1 = s * perp(d) / nd
    e2 = perp(e1)
    A, pts, fric = lp_columns(support, r, s, settings)
    col_b = -np.array([0.0, 0.0, e2[0], e2[1], float(cross(c, e2))])
    Aeq = np.column_stack([A, col_b])
    beq = np.array([0.0, 0.0, e1[0], e1[1], float(cross(c, e1))])
    cost = np.zeros(Aeq.shape[1])
    cost[-1] = -which
    res = _lp(cost, Aeq, beq, free_last=True)
    mid = math.atan2(e1[1], e1[0])
    if res.status == 2:
        return None, mid
    if res.status == 3:  # unbounded: the interval reaches the force line through r (open end)
        return which * math.pi / 2, mid
    if res.status != 0:
        raise RuntimeError(f"force interval LP failed: {res.message}")
    return math.atan(res.x[-1]), mid


def force_interval_lp(contact, support, r, sense: Optional[int] = None,
                      n_boundary: int = DEFAULT_N_BOUNDARY, n_friction: int = DEFAULT_N_FRICTION,
                      sides: Sequence[int] = (-1, 1), method: str = "auto",
                      n_pool: int = DEFAULT_N_POOL) -> ForceInterval:
    """The interval of force directions for which ``r`` is a COR (two linear-fractional LPs).

    For fixed ``r`` and sense ``s`` the achievable wrenches form a convex cone
    ``K``; the wrenches of a unit force at ``c`` form the plane
    ``{(f, c x f)}``, and ``r`` is in {COR}_f iff ``(f, c x f)`` lies in ``K``.
    Writing ``f = e1 + b e2`` with ``e1 = s perp(c - r)/|c - r|`` and
    ``e2 = perp(e1)`` (every such ``f`` has ``s (c - r) x f = |c - r| > 0``),
    the angle ``atan2(e1) + atan(b)`` is a monotone function of ``b``, and the
    extremes of ``b`` are two LPs (the Charnes-Cooper form of the
    linear-fractional angle parametrisation).

    Parameters
    ----------
    contact : (2,) array_like
    support : Disk or polygon
    r : (2,) array_like
    sense : {+1, -1}, optional
        Rotation sense; default +1 (counter-clockwise). The interval for the
        other sense is antipodal.
    n_boundary, n_friction : int
        Discretisation; the interval errs inward (it is a subset of the true one).
    sides : sequence of {-1, +1}
        Which ends to compute (both by default); an end not computed is reported
        as the open limit ``mid -/+ pi/2``.
    method : {"auto", "cg", "dense"}
        ``"dense"``: one LP over ``n_boundary`` samples per family and an
        inscribed ``n_friction``-gon. ``"cg"``: column generation over
        ``n_pool`` candidates per family with the COR-mass friction priced
        exactly (much smaller discretisation error; needs scipy's bundled
        HiGHS bindings). ``"auto"``: ``"cg"`` when available.
    n_pool : int
        Candidate pool of the column generation.

    Returns
    -------
    ForceInterval

    Raises
    ------
    InputError
        Bad input, contact at the CM, or ``r`` at the contact.

    Example
    -------
    >>> import math
    >>> from primitives.geometry import Disk
    >>> fi = force_interval_lp((-0.5, -0.5), Disk(1.0), (0.0, 0.0), sense=-1)
    >>> fi.contains(math.pi / 2)   # pushing along +y at (-0.5, -0.5) turns the disk clockwise
    True
    """
    c, _, support = _validate(contact, (1.0, 0.0), support)
    r = check_point(r, "r")
    s = 1 if sense is None else int(sense)
    if s not in (1, -1):
        raise InputError("sense", f"must be +1 or -1, got {sense!r}")
    if float(np.hypot(*(c - r))) <= 1e-12 * circumradius(support):
        raise InputError("r", "the COR must not be at the contact point")
    settings = LPSettings(int(n_boundary), int(n_friction))
    if method not in ("auto", "cg", "dense"):
        raise InputError("method", f"must be 'auto', 'cg' or 'dense', got {method!r}")
    use_cg = _have_highs() and method != "dense"
    if method == "cg" and not _have_highs():  # pragma: no cover
        raise InputError("method", "column generation needs scipy's bundled HiGHS bindings")
    return _force_interval(c, support, r, s, settings, tuple(sides), use_cg, int(n_pool))


def _force_interval(c, support, r, s, settings, sides, use_cg, n_pool) -> ForceInterval:
    """Unvalidated core of :func:`force_interval_lp`."""
    d = c - r
    mid = math.atan2(*(s * perp(d))[::-1])
    ends = {}
    for which in (-1, 1):
        if which not in sides:
            ends[which] = which * math.pi / 2
            continue
        if use_cg:
            try:
                val = _interval_cg(c, support, r, s, which, n_pool)
            except _CGFailure:
                val, _ = _interval_lp(c, support, r, s, settings.doubled().doubled(), which)
        else:
            val, _ = _interval_lp(c, support, r, s, settings, which)
        if val is None:
            return ForceInterval(r, s, math.nan, math.nan, False, mid, "no force direction makes r a COR")
        ends[which] = val
    return ForceInterval(r, s, mid + ends[-1], mid + ends[1], True, mid, "")
