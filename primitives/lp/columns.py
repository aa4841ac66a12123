"""The force-interval LP of :mod:`primitives.lp.small`: its columns, tolerances and driver.

Shared, column for column, by the Python reference tableau
(:mod:`primitives.lp.tableau`) and its compiled port
(:mod:`primitives.lp._tableau`), so the two solve the same LP.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["SmallLPFailure", "CONSTANTS", "assemble", "drive"]


_PIV_TOL = 1e-11

_PIV_REL = 1e-9

_REFACTOR = 16

_FEAS_TOL = 1e-10

_RES_TOL = 1e-9

_MAX_IT = 150

_STALL_REL = 1e-6

_N_FRIC0 = 64

_FAN = np.array(  # offsets of the friction fan around a generated direction
    [0.0] + [sg * math.pi / 4 ** k for k in range(3, 9) for sg in (-1, 1)])

_FRIC0 = np.column_stack([np.cos(np.arange(_N_FRIC0) * (2 * math.pi / _N_FRIC0)),
                          np.sin(np.arange(_N_FRIC0) * (2 * math.pi / _N_FRIC0))])


CONSTANTS = {"PIV_TOL": _PIV_TOL, "PIV_REL": _PIV_REL, "REFACTOR": _REFACTOR, "FEAS_TOL": _FEAS_TOL,
             "RES_TOL": _RES_TOL, "MAX_IT": _MAX_IT, "STALL_REL": _STALL_REL, "FAN": _FAN.tolist()}
"""The tolerances of the simplex (the compiled port carries its own copy, compared by the tests)."""

def _dunit_perp(d, dd):
    """Derivative of ``perp(d)/|d|`` when ``d`` moves with velocity ``dd``."""
    n = math.hypot(d[0], d[1])
    k = (d[0] * dd[0] + d[1] * dd[1]) / n ** 3
    return np.array([-dd[1] / n + d[1] * k, dd[0] / n - d[0] * k])


class SmallLPFailure(RuntimeError):
    """The dense simplex did not reach a verified answer (the caller falls back)."""


def _cols_boundary(w, r, s):
    dw = w - r
    nd = np.hypot(dw[:, 0], dw[:, 1])
    vx = -s * dw[:, 1] / nd
    vy = s * dw[:, 0] / nd
    return np.vstack([w[:, 0], w[:, 1], vx, vy, w[:, 0] * vy - w[:, 1] * vx])


def _cols_friction(r, u):
    u = np.asarray(u, dtype=float).reshape(-1, 2)
    k = len(u)
    return np.vstack([np.full(k, r[0]), np.full(k, r[1]), u[:, 0], u[:, 1], r[0] * u[:, 1] - r[1] * u[:, 0]])


def assemble(c, r, s, w, inside, warm, sides):
    """The force-interval LP at ``r``: columns ``[artificials | b+ | b- | friction | pool]``.

    Returns ``(A, beq, D, W, U0, hint_cols)``: the (5, n0) column matrix, the right-hand side,
    the artificials' signs, the boundary pool (warm-start points first), the friction
    directions of the COR-mass columns 7.. (warm ones first), and for each side with a warm
    start the column indices of its previous basis (b column, friction, boundary). Shared
    by :class:`_Tableau` and the compiled :class:`primitives.lp._tableau.Tableau`.
    """
    c = np.asarray(c, dtype=float)
    r = np.asarray(r, dtype=float)
    d = c - r
    nd = math.hypot(d[0], d[1])
    e1 = s * np.array([-d[1], d[0]]) / nd
    e2 = np.array([-e1[1], e1[0]])
    beq = np.array([0.0, 0.0, e1[0], e1[1], c[0] * e1[1] - c[1] * e1[0]])
    colb = -np.array([0.0, 0.0, e2[0], e2[1], c[0] * e2[1] - c[1] * e2[0]])
    parts_w, parts_u = [], []
    hints = []
    for sd in sides:
        h = None if warm is None else warm.get(sd)
        if not h or ("w" not in h and "u" not in h):
            continue
        hw = np.asarray(h.get("w", np.zeros((0, 2))), dtype=float).reshape(-1, 2)
        hw = hw[np.hypot(hw[:, 0] - r[0], hw[:, 1] - r[1]) > 1e-9 * max(1.0, nd)]
        hu = np.asarray(h.get("u", np.zeros((0, 2))), dtype=float).reshape(-1, 2) if inside else np.zeros((0, 2))
        hints.append((sd, bool(h.get("neg")), sum(len(p) for p in parts_u), len(hu),
                      sum(len(p) for p in parts_w), len(hw)))
        parts_w.append(hw)
        parts_u.append(hu)
    parts_w.append(np.asarray(w, dtype=float).reshape(-1, 2))
    W = np.ascontiguousarray(np.vstack(parts_w) if len(parts_w) > 1 else parts_w[0])
    U0 = np.vstack(parts_u + [np.zeros((1, 2)), _FRIC0]) if inside else np.zeros((0, 2))
    D = np.where(beq < 0, -1.0, 1.0)
    blocks = [np.diag(D), colb[:, None], -colb[:, None]]
    if inside:
        blocks.append(_cols_friction(r, U0))
    blocks.append(_cols_boundary(W, r, s))
    i_w0 = 7 + len(U0)
    hint_cols = {sd: [6 if neg else 5] + list(range(7 + iu, 7 + iu + ku)) + list(range(i_w0 + iw, i_w0 + iw + kw))
                 for sd, neg, iu, ku, iw, kw in hints}
    return np.hstack(blocks), beq, D, W, U0, hint_cols


def drive(tableau, c, r, s, w, inside, sides, warm, dr):
    """Phase 1 once, then each side's end (its own warm basis when feasible), on a tableau class."""
    if warm is not None and not isinstance(warm.get(sides[0], None), dict):
        warm = {sides[0]: warm} if "w" in warm or "u" in warm else None
    lp = tableau(c, r, s, w, inside, warm, sides)
    vals, infos = {}, {}
    if not lp.feasible():
        for sd in sides:
            vals[sd], infos[sd] = None, {"pivots": lp.pivots}
        return vals, infos
    for k, sd in enumerate(sides):
        if k:
            lp.warm_basis(sd)
        vals[sd], infos[sd] = lp.solve(sd, dr)
    return vals, infos
