"""Certificates: an explicit support distribution that makes a given point the COR of a push.

:func:`support_for_lp` solves the membership LP of :mod:`.membership` (dense,
or by the column generation of :mod:`.force_interval` where the dense LP's
discretisation is too coarse), polishes the loads, and replays the balance
equations, so every certificate it returns is checked to 1e-9.
"""
from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from ...geometry import check_point, cross, perp
from ...lp import highs
from ..support import SupportCertificate
from .force_interval import DEFAULT_N_POOL, CGFailure, interval_end_cg
from .membership import DEFAULT_N_BOUNDARY, DEFAULT_N_FRICTION, LPSettings, _solve_membership, _validate

__all__ = ["support_for_lp"]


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
            val = interval_end_cg(c, support, r, s, 1, n_pool, fix_b=bf, solution=sol, hint=hint, out=out)
        except CGFailure:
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
    if x is None and s != 0 and highs.available():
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
    return SupportCertificate(points=P, loads=xb, cor_mass=q, cor_friction=np.asarray(phi, dtype=float), sense=s, lam=lam,
               residual=res)
