"""Linear-programming oracle for the frictionless COR locus {COR}_f.

This module decides, for a single centre of rotation ``r``, whether some
support distribution on the support region ``S`` makes ``r`` the COR of a
part pushed with a force of direction ``f`` at the contact ``c``. It is the
independent test oracle for the closed-form disk locus and the engine of the
polygon-support locus (:mod:`primitives.mechanics.locus.polygon`).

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

import numpy as np

from ...errors import InputError
from ...geometry import as_support, check_point, circumradius, cross, perp
from ...lp import highs
from ..support import _support_from_key, boundary_samples, inside_support, support_key

__all__ = ["LPSettings", "lp_columns", "lp_contains", "lp_contains_many", "DEFAULT_N_BOUNDARY", "DEFAULT_N_FRICTION"]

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

    def doubled(self) -> LPSettings:
        return LPSettings(2 * self.n_boundary, 2 * self.n_friction, 2 * self.n_pool)


# -------------------------------------------------------------- LP backend


# ----------------------------------------------------------------- supports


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
    if inside_support(support, r):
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
    res = highs.solve(np.zeros(A.shape[1]), A, b)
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


# ------------------------------------------------- column generation (fast path)


# --------------------------------------------------------- force interval


