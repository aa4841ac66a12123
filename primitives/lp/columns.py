"""The force-interval LP of :mod:`primitives.lp.small`: its columns, tolerances and driver.

Shared, column for column, by the Python reference tableau
(:mod:`primitives.lp.tableau`) and its compiled port
(:mod:`primitives.lp._tableau`), so the two solve the same LP.

Exact boundary pricing
----------------------
With the support polygon's vertices (``edges``) the boundary is priced over
the continuum of its points, not only over the pool: when no pool column
prices out, :func:`price_edges` finds the boundary point of least reduced
cost (samples uniform in the angle seen from ``r``, the best cells refined by
safeguarded Newton steps on the closed-form derivatives), and it enters with a fan of neighbours on its edge -- the
cutting planes the friction circle gets. Every column is a real boundary
point, so a solution is still a real support distribution; a pricing that
misses the true minimum only stops the simplex early, which narrows the
interval (inward, as the pool's discretisation does).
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

_EDGE_M = 64
"""Pricing samples of the boundary per full turn of the angle seen from ``r`` (at least 2 per edge)."""

_EDGE_ITERS = 10
"""Safeguarded Newton steps on a bracket (:func:`edge_minimum`)."""

_EDGE_FAN = np.array([sg * 0.25 ** k for k in range(1, 6) for sg in (-1, 1)])
"""Offsets of the fan around a generated boundary point, in units of half its bracket (edge parameter)."""

_EDGE_STALL_REL = 1e-8
"""The stall rule with exact boundary pricing (whose tail is short): three pivots gaining less."""

_EDGE_STALL_RC = 1e-7
"""... and only once the entering reduced cost is above ``-_EDGE_STALL_RC`` times the largest dual (a small
gain with a large reduced cost is a degenerate step)."""

_EDGE_LOCAL = 3
"""Local minima of an edge's samples refined in each pricing round (the best ones)."""

_EDGE_MULTI = 8
"""Refined boundary points that may enter the pool in one pricing round (multiple pricing)."""

_FRIC0 = np.column_stack([np.cos(np.arange(_N_FRIC0) * (2 * math.pi / _N_FRIC0)),
                          np.sin(np.arange(_N_FRIC0) * (2 * math.pi / _N_FRIC0))])


CONSTANTS = {"PIV_TOL": _PIV_TOL, "PIV_REL": _PIV_REL, "REFACTOR": _REFACTOR, "FEAS_TOL": _FEAS_TOL,
             "RES_TOL": _RES_TOL, "MAX_IT": _MAX_IT, "STALL_REL": _STALL_REL, "FAN": _FAN.tolist(),
             "EDGE_M": _EDGE_M, "EDGE_ITERS": _EDGE_ITERS, "EDGE_FAN": _EDGE_FAN.tolist(),
             "EDGE_MULTI": _EDGE_MULTI, "EDGE_LOCAL": _EDGE_LOCAL,
             "EDGE_STALL_REL": _EDGE_STALL_REL, "EDGE_STALL_RC": _EDGE_STALL_RC}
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


def boundary_reduced_costs(y, r, s, w) -> np.ndarray:
    """Reduced costs ``-y . a_j`` of boundary columns at points ``w`` ((k, 2); +inf where ``w = r``)."""
    w = np.asarray(w, dtype=float).reshape(-1, 2)
    dx, dy = w[:, 0] - r[0], w[:, 1] - r[1]
    nd = np.hypot(dx, dy)
    with np.errstate(divide="ignore", invalid="ignore"):
        rc = -(y[0] * w[:, 0] + y[1] * w[:, 1]) - s * (-y[2] * dy + y[3] * dx
                                                      + y[4] * (w[:, 0] * dx + w[:, 1] * dy)) / nd
    return np.where(nd > 1e-12 * max(1.0, float(np.max(np.abs(r)))), rc, np.inf)


def _edge_frames(r, V):
    """Per edge of ``V``: start vertex, edge vector, angle of the start seen from ``r`` and the signed
    angle the edge subtends (in (-pi, pi])."""
    A = V
    E = np.roll(V, -1, axis=0) - V
    pa = np.arctan2(A[:, 1] - r[1], A[:, 0] - r[0])
    pb = np.arctan2(A[:, 1] + E[:, 1] - r[1], A[:, 0] + E[:, 0] - r[0])
    dpsi = (pb - pa + math.pi) % (2 * math.pi) - math.pi
    return A, E, pa, dpsi


def _edge_t(r, A, E, pa, dpsi, e, f):
    """Edge parameters ``t`` (point ``A + t E``) of edges ``e`` seen from ``r`` at fractions ``f`` of
    their angular span (the ends exact)."""
    psi = pa[e] + dpsi[e] * f
    ux, uy = np.cos(psi), np.sin(psi)
    Ex, Ey = E[e, 0], E[e, 1]
    den = Ex * uy - Ey * ux
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((r[0] - A[e, 0]) * uy - (r[1] - A[e, 1]) * ux) / den
    t = np.clip(np.where(np.isfinite(t), t, f), 0.0, 1.0)
    return np.where(f <= 0.0, 0.0, np.where(f >= 1.0, 1.0, t))


def _edge_xy(A, E, e, t):
    return np.column_stack([A[e, 0] + t * E[e, 0], A[e, 1] + t * E[e, 1]])


def edge_minimum(y, r, s, A, E, lo: float, hi: float):
    """Least reduced cost of the boundary columns on the edge ``A + t E``, ``t`` in ``[lo, hi]``: ``(t, rc)``.

    Along an edge the reduced cost is ``l0 + l1 t - s N(t) / sqrt(Q(t))`` with ``N`` and ``Q = |A + t E - r|^2``
    quadratics, so its first two derivatives are closed forms. Where the derivative changes sign from
    ``-`` to ``+`` over the bracket its root is found by Newton steps safeguarded by bisection
    (``_EDGE_ITERS`` at most); otherwise, and whenever an end is lower, the minimum is an end.
    """
    y0, y1, y2, y3, y4 = float(y[0]), float(y[1]), float(y[2]), float(y[3]), float(y[4])
    ax, ay, ex, ey = float(A[0]), float(A[1]), float(E[0]), float(E[1])
    dx0, dy0 = ax - float(r[0]), ay - float(r[1])
    n0 = -y2 * dy0 + y3 * dx0 + y4 * (ax * dx0 + ay * dy0)
    n1 = -y2 * ey + y3 * ex + y4 * (ax * ex + ex * dx0 + ay * ey + ey * dy0)
    n2 = y4 * (ex * ex + ey * ey)
    q0, q1, q2 = dx0 * dx0 + dy0 * dy0, 2.0 * (dx0 * ex + dy0 * ey), ex * ex + ey * ey
    l0, l1 = -(y0 * ax + y1 * ay), -(y0 * ex + y1 * ey)
    tiny2 = (1e-12 * max(1.0, abs(float(r[0])), abs(float(r[1])))) ** 2

    def at(t):
        Q = q0 + t * (q1 + t * q2)
        if not Q > tiny2:
            return math.inf, 0.0, 0.0
        N = n0 + t * (n1 + t * n2)
        dN, ddN = n1 + 2.0 * n2 * t, 2.0 * n2
        dQ, ddQ = q1 + 2.0 * q2 * t, 2.0 * q2
        iq = 1.0 / math.sqrt(Q)
        iq3 = iq / Q
        f = N * iq
        df = dN * iq - 0.5 * N * dQ * iq3
        ddf = ddN * iq - dN * dQ * iq3 - 0.5 * N * ddQ * iq3 + 0.75 * N * dQ * dQ * iq3 / Q
        return l0 + l1 * t - s * f, l1 - s * df, -s * ddf

    vlo, glo, _ = at(lo)
    vhi, ghi, _ = at(hi)
    best_t, best_v = (lo, vlo) if vlo <= vhi else (hi, vhi)
    if glo < 0.0 < ghi:
        a, b = lo, hi
        t = lo - glo * (hi - lo) / (ghi - glo)
        for _ in range(_EDGE_ITERS):
            v, g, h = at(t)
            if v < best_v:
                best_t, best_v = t, v
            if g < 0.0:
                a = t
            else:
                b = t
            tn = t - g / h if h > 0.0 else 0.5 * (a + b)
            if not (a < tn < b):
                tn = 0.5 * (a + b)
            if abs(tn - t) <= 1e-13 * max(1.0, abs(t)) or b - a <= 1e-13:
                break
            t = tn
    return best_t, best_v


def price_edges(y, r, s, V, hints=None):
    """The boundary point of least reduced cost on the polygon ``V`` ((n, 2), counter-clockwise).

    Each edge is sampled uniformly in the angle seen from ``r`` (``_EDGE_M`` per turn, at least
    two cells per edge, the vertices included). :func:`edge_minimum` then refines the two cells
    around each of an edge's best ``_EDGE_LOCAL`` local minima among its samples and, on
    each side of every point of ``hints`` (the basic boundary points: at a non-optimal basis the
    improving points lie next to them), one cell.

    Returns ``(rc, points, costs, fan)``: the least reduced cost; the refined points, best first
    (at most ``_EDGE_MULTI``), and their reduced costs; ``len(_EDGE_FAN)`` neighbours of the best
    point on its edge (offsets in units of its cell's parameter length). ``(inf, None, None,
    None)`` when no point can be priced.
    """
    V = np.asarray(V, dtype=float)
    n = len(V)
    A, E, pa, dpsi = _edge_frames(r, V)
    m = np.maximum(2, np.ceil(_EDGE_M * np.abs(dpsi) / (2 * math.pi)).astype(int))
    first = np.concatenate([[0], np.cumsum(m + 1)[:-1]])
    e_s = np.repeat(np.arange(n), m + 1)
    k_s = np.arange(len(e_s)) - first[e_s]
    t_s = _edge_t(r, A, E, pa, dpsi, e_s, k_s / m[e_s])
    rc_s = boundary_reduced_costs(y, r, s, _edge_xy(A, E, e_s, t_s))
    lo_b, hi_b, e_b = [], [], []
    for e in range(n):
        seg = rc_s[first[e]:first[e] + m[e] + 1]
        # the discrete local minima of the edge's samples, the best _EDGE_LOCAL of them
        loc = [k for k in range(len(seg)) if math.isfinite(seg[k]) and (k == 0 or seg[k] <= seg[k - 1])
               and (k == len(seg) - 1 or seg[k] <= seg[k + 1])]
        for k in sorted(loc, key=lambda k: seg[k])[:_EDGE_LOCAL]:
            lo_b.append(t_s[first[e] + max(k - 1, 0)])
            hi_b.append(t_s[first[e] + min(k + 1, m[e])])
            e_b.append(e)
    if hints is not None and len(hints):
        H = np.asarray(hints, dtype=float).reshape(-1, 2)
        # the edge of each hint: the one nearest to it
        rel = H[:, None, :] - A[None, :, :]
        L2 = np.einsum("ij,ij->i", E, E)
        tt = np.clip(np.einsum("hei,ei->he", rel, E) / L2[None, :], 0.0, 1.0)
        proj = A[None, :, :] + tt[..., None] * E[None, :, :]
        eh = np.argmin(np.hypot(proj[..., 0] - H[:, None, 0], proj[..., 1] - H[:, None, 1]), axis=1)
        for h, e in zip(H, eh.tolist()):
            if dpsi[e] == 0.0:
                continue
            ph = math.atan2(h[1] - r[1], h[0] - r[0])
            fh = min(max(((ph - pa[e] + math.pi) % (2 * math.pi) - math.pi) / dpsi[e], 0.0), 1.0)
            ta, th, tb = _edge_t(r, A, E, pa, dpsi, np.full(3, e),
                                 np.array([max(fh - 1.0 / m[e], 0.0), fh, min(fh + 1.0 / m[e], 1.0)]))
            for a, b in ((min(ta, th), max(ta, th)), (min(th, tb), max(th, tb))):
                if b > a:
                    lo_b.append(a)
                    hi_b.append(b)
                    e_b.append(e)
    if not e_b:
        return math.inf, None, None, None
    lo = np.array(lo_b, dtype=float)
    hi = np.array(hi_b, dtype=float)
    eb = np.array(e_b)
    lo, hi = np.minimum(lo, hi), np.maximum(lo, hi)
    width = hi - lo

    got = [edge_minimum(y, r, s, A[e], E[e], float(a), float(b)) for e, a, b in zip(eb.tolist(), lo, hi)]
    xb = np.array([g[0] for g in got])
    fb = np.array([g[1] for g in got])
    # a sample can beat the refinements (the ends of an edge)
    ks = int(np.argmin(rc_s))
    if rc_s[ks] < np.min(fb):
        xb = np.append(xb, t_s[ks])
        fb = np.append(fb, rc_s[ks])
        eb = np.append(eb, e_s[ks])
        width = np.append(width, 1.0 / m[e_s[ks]])
    j = int(np.argmin(fb))
    if not math.isfinite(fb[j]):
        return math.inf, None, None, None
    e, x = int(eb[j]), float(xb[j])
    fan = _edge_xy(A, E, np.full(len(_EDGE_FAN), e), np.clip(x + _EDGE_FAN * (0.5 * width[j]), 0.0, 1.0))
    # every refined point that prices out enters the pool with the best (multiple pricing)
    order = np.argsort(fb, kind="stable")[:_EDGE_MULTI]
    return float(fb[j]), _edge_xy(A, E, eb[order], xb[order]), fb[order], fan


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


def drive(tableau, c, r, s, w, inside, sides, warm, dr, edges=None):
    """Phase 1 once, then each side's end (its own warm basis when feasible), on a tableau class.

    ``edges`` (the support polygon's vertices) turns on exact boundary pricing; ``dr="grad"``
    asks each side for the gradient of its end (``info["grad"]``)."""
    if warm is not None and not isinstance(warm.get(sides[0], None), dict):
        warm = {sides[0]: warm} if "w" in warm or "u" in warm else None
    lp = tableau(c, r, s, w, inside, warm, sides) if edges is None else \
        tableau(c, r, s, w, inside, warm, sides, edges=edges)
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
