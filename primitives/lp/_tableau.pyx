# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled five-row simplex of :mod:`primitives.lp.small` (the same algorithm, typed loops).

:class:`Tableau` is a line-by-line port of :class:`primitives.lp.tableau.Tableau`
(read that module's docstring: the LP, the pricing, Harris' ratio test, the
friction cutting planes, the stall rule, the dual repair of warm bases, the
primal verification, the envelope derivative). The 5 x 5 inverses (also
for the final solve) use Gauss-Jordan elimination with partial pivoting instead of
LAPACK; the result is used only through the verified primal solution, so the
guarantee (an end is achievable; errors are inward) is the reference's.
Failures raise :class:`LPFailure`, which :mod:`primitives.lp.small` turns into
its ``SmallLPFailure``; the LP's columns (``lp_small.assemble``) and the driver of
the two ends (``lp_small.drive``) are the reference's own. ``tests/primitives/test_lp_small.py`` runs its checks on both
implementations and compares them.
"""
import math

import numpy as np

from libc.math cimport ceil, fabs, fmod, hypot, atan, atan2, cos, sin, sqrt

cdef double _PI = 3.141592653589793
cdef double _INF = float("inf")
cdef double _NAN = float("nan")

cdef double PIV_TOL = 1e-11
cdef double PIV_REL = 1e-9
cdef int REFACTOR = 16
cdef double FEAS_TOL = 1e-10
cdef double RES_TOL = 1e-9
cdef int MAX_IT = 150
cdef double STALL_REL = 1e-6
cdef int N_FAN = 13
cdef double FAN[13]
FAN[0] = 0.0
cdef int _k
for _k in range(6):
    FAN[1 + 2 * _k] = -math.pi / 4.0 ** (_k + 3)
    FAN[2 + 2 * _k] = math.pi / 4.0 ** (_k + 3)
cdef int EDGE_M = 64
cdef int EDGE_ITERS = 10
cdef int EDGE_MULTI = 8
cdef int EDGE_LOCAL = 3
cdef double EDGE_STALL_REL = 1e-8
cdef double EDGE_STALL_RC = 1e-7
cdef int N_EDGE_FAN = 10
cdef double EDGE_FAN[10]
for _k in range(5):
    EDGE_FAN[2 * _k] = -0.25 ** (_k + 1)
    EDGE_FAN[2 * _k + 1] = 0.25 ** (_k + 1)
cdef int MAX_BRACKETS = 256

CONSTANTS = {"PIV_TOL": PIV_TOL, "PIV_REL": PIV_REL, "REFACTOR": REFACTOR, "FEAS_TOL": FEAS_TOL,
             "RES_TOL": RES_TOL, "MAX_IT": MAX_IT, "STALL_REL": STALL_REL,
             "FAN": [FAN[i] for i in range(N_FAN)], "EDGE_M": EDGE_M, "EDGE_ITERS": EDGE_ITERS,
             "EDGE_FAN": [EDGE_FAN[i] for i in range(N_EDGE_FAN)], "EDGE_MULTI": EDGE_MULTI,
             "EDGE_LOCAL": EDGE_LOCAL, "EDGE_STALL_REL": EDGE_STALL_REL,
             "EDGE_STALL_RC": EDGE_STALL_RC}
"""The tolerances, compared with :data:`primitives.lp.columns.CONSTANTS` by the tests."""

cdef int OPTIMAL = 0
cdef int UNBOUNDED = 1


class LPFailure(RuntimeError):
    """No verified answer (iteration limit, singular basis, residual, unverified ray)."""


cdef bint _inv5(const double* B, double* out) noexcept:
    """``out = B^-1`` (row-major 5 x 5) by Gauss-Jordan with partial pivoting; False if a pivot is zero."""
    cdef double M[5][10]
    cdef int i, j, k, p
    cdef double best, v, f
    for i in range(5):
        for j in range(5):
            M[i][j] = B[5 * i + j]
            M[i][5 + j] = 1.0 if i == j else 0.0
    for k in range(5):
        p = k
        best = fabs(M[k][k])
        for i in range(k + 1, 5):
            if fabs(M[i][k]) > best:
                best = fabs(M[i][k])
                p = i
        if best == 0.0 or best != best:
            return False
        if p != k:
            for j in range(10):
                v = M[k][j]
                M[k][j] = M[p][j]
                M[p][j] = v
        f = 1.0 / M[k][k]
        for j in range(10):
            M[k][j] *= f
        for i in range(5):
            if i != k and M[i][k] != 0.0:
                f = M[i][k]
                for j in range(10):
                    M[i][j] -= f * M[k][j]
    for i in range(5):
        for j in range(5):
            out[5 * i + j] = M[i][5 + j]
    return True


cdef inline void _dunit_perp(double d0, double d1, double dd0, double dd1, double* o0, double* o1) noexcept:
    cdef double n = hypot(d0, d1)
    cdef double k = (d0 * dd0 + d1 * dd1) / (n * n * n)
    o0[0] = -dd1 / n + d1 * k
    o1[0] = dd0 / n - d0 * k


cdef inline double _rc_boundary(const double* y, double rx, double ry, double s, double wx, double wy,
                                double tiny) noexcept:
    """Reduced cost ``-y . a(w)`` of the boundary column at ``w`` (``+inf`` at ``w = r``)."""
    cdef double dx = wx - rx, dy = wy - ry
    cdef double nd = hypot(dx, dy)
    if not nd > tiny:
        return 1e300
    return -(y[0] * wx + y[1] * wy) - s * (-y[2] * dy + y[3] * dx + y[4] * (wx * dx + wy * dy)) / nd


cdef void _edge_minimum(const double* y, double rx, double ry, double s, double ax, double ay, double ex,
                        double ey, double lo, double hi, double* t_out, double* v_out) noexcept:
    """:func:`primitives.lp.columns.edge_minimum`: the least reduced cost on ``a + t e``, ``t`` in ``[lo, hi]``."""
    cdef double dx0 = ax - rx, dy0 = ay - ry
    cdef double n0 = -y[2] * dy0 + y[3] * dx0 + y[4] * (ax * dx0 + ay * dy0)
    cdef double n1 = -y[2] * ey + y[3] * ex + y[4] * (ax * ex + ex * dx0 + ay * ey + ey * dy0)
    cdef double n2 = y[4] * (ex * ex + ey * ey)
    cdef double q0 = dx0 * dx0 + dy0 * dy0, q1 = 2.0 * (dx0 * ex + dy0 * ey), q2 = ex * ex + ey * ey
    cdef double l0 = -(y[0] * ax + y[1] * ay), l1 = -(y[0] * ex + y[1] * ey)
    cdef double tiny = 1e-12 * max(1.0, max(fabs(rx), fabs(ry)))
    cdef double tiny2 = tiny * tiny
    cdef double vlo, glo, hlo, vhi, ghi, hhi, v, g, h, t, tn, a, b, best_t, best_v
    cdef int it
    _edge_at3(lo, n0, n1, n2, q0, q1, q2, l0, l1, s, tiny2, &vlo, &glo, &hlo)
    _edge_at3(hi, n0, n1, n2, q0, q1, q2, l0, l1, s, tiny2, &vhi, &ghi, &hhi)
    if vlo <= vhi:
        best_t, best_v = lo, vlo
    else:
        best_t, best_v = hi, vhi
    if glo < 0.0 < ghi:
        a = lo
        b = hi
        t = lo - glo * (hi - lo) / (ghi - glo)
        for it in range(EDGE_ITERS):
            _edge_at3(t, n0, n1, n2, q0, q1, q2, l0, l1, s, tiny2, &v, &g, &h)
            if v < best_v:
                best_t, best_v = t, v
            if g < 0.0:
                a = t
            else:
                b = t
            tn = t - g / h if h > 0.0 else 0.5 * (a + b)
            if not (a < tn < b):
                tn = 0.5 * (a + b)
            if fabs(tn - t) <= 1e-13 * max(1.0, fabs(t)) or b - a <= 1e-13:
                break
            t = tn
    t_out[0] = best_t
    v_out[0] = best_v


cdef inline void _edge_at3(double t, double n0, double n1, double n2, double q0, double q1, double q2,
                           double l0, double l1, double s, double tiny2, double* v, double* g,
                           double* h) noexcept:
    cdef double Q = q0 + t * (q1 + t * q2)
    cdef double N, dN, ddN, dQ, ddQ, iq, iq3, f, df, ddf
    if not Q > tiny2:
        v[0] = 1e300
        g[0] = 0.0
        h[0] = 0.0
        return
    N = n0 + t * (n1 + t * n2)
    dN = n1 + 2.0 * n2 * t
    ddN = 2.0 * n2
    dQ = q1 + 2.0 * q2 * t
    ddQ = 2.0 * q2
    iq = 1.0 / sqrt(Q)
    iq3 = iq / Q
    f = N * iq
    df = dN * iq - 0.5 * N * dQ * iq3
    ddf = ddN * iq - dN * dQ * iq3 - 0.5 * N * ddQ * iq3 + 0.75 * N * dQ * dQ * iq3 / Q
    v[0] = l0 + l1 * t - s * f
    g[0] = l1 - s * df
    h[0] = -s * ddf


cdef inline double _edge_t(double rx, double ry, double ax, double ay, double ex, double ey, double pa,
                          double dpsi, double f) noexcept:
    """The parameter ``t`` of the edge ``a + t e`` seen from ``r`` at the fraction ``f`` of its angular span
    (ends exact)."""
    cdef double t, psi, ux, uy, den
    if f <= 0.0:
        return 0.0
    if f >= 1.0:
        return 1.0
    psi = pa + dpsi * f
    ux = cos(psi)
    uy = sin(psi)
    den = ex * uy - ey * ux
    t = ((rx - ax) * uy - (ry - ay) * ux) / den
    if not (t == t) or t > 1e300 or t < -1e300:
        t = f
    return 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)


cdef double[:, ::1] _FRIC0_V = np.column_stack([np.cos(np.arange(64) * (2 * math.pi / 64)),
                                                 np.sin(np.arange(64) * (2 * math.pi / 64))])


def assemble(c, r, int s, w, bint inside, warm, sides):
    """:func:`primitives.lp.columns.assemble` with typed loops: the same columns in the same order
    (the tests compare the two)."""
    cdef double cx = c[0], cy = c[1], rx = r[0], ry = r[1]
    cdef double d0 = cx - rx, d1 = cy - ry
    cdef double nd = hypot(d0, d1)
    cdef double e1x = s * (-d1) / nd, e1y = s * d0 / nd
    cdef double e2x = -e1y, e2y = e1x
    cdef double tol_h = 1e-9 * max(1.0, nd)
    cdef Py_ssize_t i, j, k, nw, nu, n0, col
    cdef double wx, wy, dx, dy, ndw, vx, vy, ux, uy
    hints = []
    parts_w = []
    parts_u = []
    cdef int iu = 0, iw = 0
    for sd in sides:
        h = None if warm is None else warm.get(sd)
        if not h or ("w" not in h and "u" not in h):
            continue
        hw = np.asarray(h.get("w", np.zeros((0, 2))), dtype=float).reshape(-1, 2)
        if len(hw):
            hw = hw[np.hypot(hw[:, 0] - rx, hw[:, 1] - ry) > tol_h]
        hu = np.asarray(h.get("u", np.zeros((0, 2))), dtype=float).reshape(-1, 2) if inside else np.zeros((0, 2))
        hints.append((sd, bool(h.get("neg")), iu, len(hu), iw, len(hw)))
        iu += len(hu)
        iw += len(hw)
        parts_w.append(hw)
        parts_u.append(hu)
    parts_w.append(np.asarray(w, dtype=float).reshape(-1, 2))
    W_np = np.ascontiguousarray(np.vstack(parts_w) if len(parts_w) > 1 else parts_w[0])
    cdef double[:, ::1] Wv = W_np
    nw = W_np.shape[0]
    if inside:
        U_np = np.ascontiguousarray(np.vstack(parts_u + [np.zeros((1, 2)), np.asarray(_FRIC0_V)]))
    else:
        U_np = np.zeros((0, 2))
    cdef double[:, ::1] Uv = U_np
    nu = U_np.shape[0]
    beq_np = np.array([0.0, 0.0, e1x, e1y, cx * e1y - cy * e1x])
    cdef double[::1] beq = beq_np
    D_np = np.where(beq_np < 0, -1.0, 1.0)
    n0 = 7 + nu + nw
    A_np = np.zeros((5, n0))
    cdef double[:, ::1] A = A_np
    for i in range(5):
        A[i, i] = D_np[i]
    A[2, 5] = -e2x
    A[3, 5] = -e2y
    A[4, 5] = -(cx * e2y - cy * e2x)
    A[2, 6] = e2x
    A[3, 6] = e2y
    A[4, 6] = cx * e2y - cy * e2x
    for k in range(nu):
        col = 7 + k
        ux = Uv[k, 0]
        uy = Uv[k, 1]
        A[0, col] = rx
        A[1, col] = ry
        A[2, col] = ux
        A[3, col] = uy
        A[4, col] = rx * uy - ry * ux
    for k in range(nw):
        col = 7 + nu + k
        wx = Wv[k, 0]
        wy = Wv[k, 1]
        dx = wx - rx
        dy = wy - ry
        ndw = hypot(dx, dy)
        vx = -s * dy / ndw
        vy = s * dx / ndw
        A[0, col] = wx
        A[1, col] = wy
        A[2, col] = vx
        A[3, col] = vy
        A[4, col] = wx * vy - wy * vx
    i_w0 = 7 + nu
    hint_cols = {sd: [6 if neg else 5] + list(range(7 + a, 7 + a + ka)) + list(range(i_w0 + b, i_w0 + b + kb))
                 for sd, neg, a, ka, b, kb in hints}
    return A_np, beq_np, D_np, W_np, U_np, hint_cols


cdef class Tableau:
    """Revised simplex over ``[artificials | b+ | b- | friction | pool]`` (see the module docstring)."""

    cdef object A_np, U_np, fr_np, V_np, W_np
    cdef double[:, ::1] A
    cdef double[:, ::1] U           # friction direction (kind 1) or generated boundary point (kind 2)
    cdef unsigned char[::1] isfr    # column kind: 0 pool/other, 1 friction, 2 generated boundary
    cdef double[:, ::1] V           # support polygon for exact boundary pricing (n_edges = 0: none)
    cdef int n_edges
    cdef double[:, ::1] Binv
    cdef double[::1] rhs, cost, beq, red, work
    # the pricing's samples along the edges, which depend on r alone (kept for every pricing at this r):
    # per edge its sample count, angle and span; per sample (t, w_x, w_y, w_x - r_x, w_y - r_y, |w - r|)
    cdef bint samp_ok
    cdef object samp_np
    cdef double[:, ::1] samp
    cdef int samp_m[64]
    cdef double samp_pa[64]
    cdef double samp_dp[64]
    cdef Py_ssize_t[::1] basis
    cdef double[:, ::1] W
    cdef public int n, n0, cap, pivots, i_w0
    cdef public bint infeasible
    cdef bint inside, phase1_needed
    cdef double cx, cy, rx, ry, s, scale
    cdef dict hint_cols             # the hint columns of each side (None: in hc/nhc, set by _load)
    cdef Py_ssize_t hc[2][17]
    cdef int nhc[2]

    def __init__(self, c, r, int s, w, bint inside, warm=None, sides=(-1, 1), int extra=16 * N_FAN,
                 edges=None):
        """``extra``: room for generated columns before the arrays grow (tests shrink it); ``edges``:
        the support polygon's vertices for exact boundary pricing (see the reference)."""
        c = np.asarray(c, dtype=float)
        r = np.asarray(r, dtype=float)
        A0, beq, D, W, U0, hint_cols = assemble(c, r, s, w, inside, warm, sides)
        n_fr0 = len(U0)
        self.hint_cols = hint_cols
        n0 = A0.shape[1]
        cap = n0 + max(int(extra), 0)
        self.A_np = np.zeros((5, cap))
        self.A_np[:, :n0] = A0
        self.A = self.A_np
        self.U_np = np.zeros((cap, 2))
        self.U_np[7:7 + n_fr0] = U0
        self.U = self.U_np
        self.fr_np = np.zeros(cap, dtype=np.uint8)
        self.fr_np[7:7 + n_fr0] = 1
        self.isfr = self.fr_np
        self.Binv = np.diag(D)
        self.rhs = np.zeros(5)
        self.cost = np.zeros(cap)
        self.red = np.zeros(cap)
        self.work = np.zeros(cap)
        self.beq = beq
        self.n = self.n0 = n0
        self.cap = cap
        self.inside = inside
        self.cx, self.cy, self.rx, self.ry, self.s = c[0], c[1], r[0], r[1], s
        self.W = W
        self.i_w0 = 7 + n_fr0
        if edges is None:
            self.V_np = np.zeros((1, 2))
            self.n_edges = 0
        else:
            self.V_np = np.ascontiguousarray(edges, dtype=float).reshape(-1, 2)
            self.n_edges = self.V_np.shape[0]
        self.V = self.V_np
        self.samp_ok = False
        self.scale = max(1.0, float(np.max(np.abs(W))) if len(W) else 1.0, abs(r[0]), abs(r[1]))
        self.pivots = 0
        self.phase1_needed = True
        self.basis = np.arange(5, dtype=np.intp)
        if len(self.hint_cols.get(sides[0], range(6))) <= 5:
            if self._try_list(self.hint_cols[sides[0]], sides[0], True):
                self.phase1_needed = False
        if self.phase1_needed:
            self.Binv = np.diag(D)
            for i in range(5):
                self.rhs[i] = abs(beq[i])
            self.basis = np.arange(5, dtype=np.intp)

    cdef bint _set_boundary(self, Py_ssize_t j, double wx, double wy) noexcept:
        """Column ``j`` := the boundary column at ``w`` (a generated point, kind 2); False (nothing set)
        for a point at the COR."""
        cdef double dx = wx - self.rx, dy = wy - self.ry
        cdef double nd = hypot(dx, dy)
        if not nd > 1e-12 * max(1.0, max(fabs(self.rx), fabs(self.ry))):
            return False
        cdef double vx = -self.s * dy / nd, vy = self.s * dx / nd
        self.A[0, j] = wx
        self.A[1, j] = wy
        self.A[2, j] = vx
        self.A[3, j] = vy
        self.A[4, j] = wx * vy - wy * vx
        self.U[j, 0] = wx
        self.U[j, 1] = wy
        self.isfr[j] = 2
        return True

    cdef bint _boundary_point(self, Py_ssize_t j, double* wx, double* wy) noexcept:
        """The boundary point of column ``j`` (pool or generated); False for other columns."""
        if self.isfr[j] == 2:
            wx[0] = self.U[j, 0]
            wy[0] = self.U[j, 1]
            return True
        if self.i_w0 <= j < self.n0:
            wx[0] = self.W[j - self.i_w0, 0]
            wy[0] = self.W[j - self.i_w0, 1]
            return True
        return False

    cdef void _samples(self, double rx, double ry, double tiny) except *:
        """The pricing's samples of every edge at ``r`` (:meth:`_price_edges`; they do not depend on the duals)."""
        cdef int ne = self.n_edges, e, k, m, i = 0
        cdef double ax, ay, ex, ey, pa, pb, dpsi, t, wx, wy
        if self.samp_np is None:
            self.samp_np = np.zeros((64 * 34, 6))
            self.samp = self.samp_np
        for e in range(ne):
            ax = self.V[e, 0]
            ay = self.V[e, 1]
            ex = self.V[(e + 1) % ne, 0] - ax
            ey = self.V[(e + 1) % ne, 1] - ay
            pa = atan2(ay - ry, ax - rx)
            pb = atan2(ay + ey - ry, ax + ex - rx)
            dpsi = pb - pa
            while dpsi > _PI:
                dpsi -= 2.0 * _PI
            while dpsi < -_PI:
                dpsi += 2.0 * _PI
            m = <int>ceil(EDGE_M * fabs(dpsi) / (2.0 * _PI))
            if m < 2:
                m = 2
            self.samp_m[e] = m
            self.samp_pa[e] = pa
            self.samp_dp[e] = dpsi
            for k in range(m + 1):
                t = _edge_t(rx, ry, ax, ay, ex, ey, pa, dpsi, (<double>k) / m)
                wx = ax + t * ex
                wy = ay + t * ey
                self.samp[i, 0] = t
                self.samp[i, 1] = wx
                self.samp[i, 2] = wy
                self.samp[i, 3] = wx - rx
                self.samp[i, 4] = wy - ry
                self.samp[i, 5] = hypot(wx - rx, wy - ry)
                i += 1
        self.samp_ok = True

    cdef double _price_edges(self, double* y, double* pts, double* costs, double* fan, int* n_out) except? -1e300:
        """:func:`primitives.lp.columns.price_edges` on the support polygon: the least reduced cost, the
        best refined points (at most EDGE_MULTI, best first, into ``pts``/``costs``, their number into
        ``n_out``) and the fan around the best (``fan``)."""
        cdef int ne = self.n_edges, e, k, m, it, nbk = 0, i, j, kbest, hb, q
        cdef double rx = self.rx, ry = self.ry, s = self.s
        cdef double tiny = 1e-12 * max(1.0, max(fabs(rx), fabs(ry)))
        cdef double ax, ay, ex, ey, pa, pb, dpsi, f, v, best_s, fbest
        cdef double lo, hi, x1, x2, f1, f2, ph, fh, a, b, l2, t, px, py, dd, dmin, fs_best = 1e300
        cdef double fs_x = 0.0, fs_w = 0.0, t_prev, t_cur, t_km1 = 0.0, t_kp1 = 0.0, ta, th, tb
        cdef int fs_e = -1
        cdef double br_lo[256]
        cdef double br_hi[256]
        cdef int br_e[256]
        cdef double res_x[256]
        cdef double res_f[256]
        cdef double res_w[256]
        cdef unsigned char used[256]
        cdef int ms[64]
        cdef double pas[64]
        cdef double dps[64]
        cdef double ts[130]
        cdef double rcs[130]
        cdef bint islo[130]
        if ne > 64:
            raise LPFailure("too many polygon edges for exact pricing")
        if not self.samp_ok:
            self._samples(rx, ry, tiny)
        i = 0
        for e in range(ne):
            m = self.samp_m[e]
            ms[e] = m
            pas[e] = self.samp_pa[e]
            dps[e] = self.samp_dp[e]
            for k in range(m + 1):
                t = self.samp[i, 0]
                ts[k] = t
                # _rc_boundary at the sample, its distance from r kept
                if not self.samp[i, 5] > tiny:
                    rcs[k] = 1e300
                else:
                    rcs[k] = -(y[0] * self.samp[i, 1] + y[1] * self.samp[i, 2]) - s * (
                        -y[2] * self.samp[i, 4] + y[3] * self.samp[i, 3]
                        + y[4] * (self.samp[i, 1] * self.samp[i, 3] + self.samp[i, 2] * self.samp[i, 4])) \
                        / self.samp[i, 5]
                i += 1
                if rcs[k] < fs_best:
                    fs_best = rcs[k]
                    fs_x = t
                    fs_e = e
                    fs_w = 1.0 / m
            # the best EDGE_LOCAL discrete local minima of the samples (ties: the first)
            for k in range(m + 1):
                islo[k] = rcs[k] < 1e300 and (k == 0 or rcs[k] <= rcs[k - 1]) and (k == m or rcs[k] <= rcs[k + 1])
            for q in range(EDGE_LOCAL):
                kbest = -1
                for k in range(m + 1):
                    if islo[k] and (kbest < 0 or rcs[k] < rcs[kbest]):
                        kbest = k
                if kbest < 0:
                    break
                islo[kbest] = False
                if nbk < MAX_BRACKETS:
                    a = ts[kbest - 1 if kbest > 0 else 0]
                    b = ts[kbest + 1 if kbest < m else m]
                    br_lo[nbk] = min(a, b)
                    br_hi[nbk] = max(a, b)
                    br_e[nbk] = e
                    nbk += 1
        # brackets on both sides of the basic boundary points
        for i in range(5):
            j = self.basis[i]
            if not self._boundary_point(j, &px, &py):
                continue
            hb = -1
            dmin = 1e300
            for e in range(ne):
                ax = self.V[e, 0]
                ay = self.V[e, 1]
                ex = self.V[(e + 1) % ne, 0] - ax
                ey = self.V[(e + 1) % ne, 1] - ay
                l2 = ex * ex + ey * ey
                t = ((px - ax) * ex + (py - ay) * ey) / l2 if l2 > 0 else 0.0
                t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
                dd = hypot(ax + t * ex - px, ay + t * ey - py)
                if dd < dmin:
                    dmin = dd
                    hb = e
            if hb < 0 or dps[hb] == 0.0:
                continue
            ax = self.V[hb, 0]
            ay = self.V[hb, 1]
            ex = self.V[(hb + 1) % ne, 0] - ax
            ey = self.V[(hb + 1) % ne, 1] - ay
            ph = atan2(py - ry, px - rx)
            v = ph - pas[hb]
            while v > _PI:
                v -= 2.0 * _PI
            while v < -_PI:
                v += 2.0 * _PI
            fh = v / dps[hb]
            fh = 0.0 if fh < 0.0 else (1.0 if fh > 1.0 else fh)
            ta = _edge_t(rx, ry, ax, ay, ex, ey, pas[hb], dps[hb], max(fh - 1.0 / ms[hb], 0.0))
            th = _edge_t(rx, ry, ax, ay, ex, ey, pas[hb], dps[hb], fh)
            tb = _edge_t(rx, ry, ax, ay, ex, ey, pas[hb], dps[hb], min(fh + 1.0 / ms[hb], 1.0))
            for k in range(2):
                a = min(ta, th) if k == 0 else min(th, tb)
                b = max(ta, th) if k == 0 else max(th, tb)
                if b > a and nbk < MAX_BRACKETS:
                    br_lo[nbk] = a
                    br_hi[nbk] = b
                    br_e[nbk] = hb
                    nbk += 1
        n_out[0] = 0
        if nbk == 0:
            return 1e300
        # safeguarded Newton in the edge parameter on every bracket
        for i in range(nbk):
            e = br_e[i]
            ax = self.V[e, 0]
            ay = self.V[e, 1]
            ex = self.V[(e + 1) % ne, 0] - ax
            ey = self.V[(e + 1) % ne, 1] - ay
            res_w[i] = br_hi[i] - br_lo[i]
            _edge_minimum(y, rx, ry, s, ax, ay, ex, ey, br_lo[i], br_hi[i], &res_x[i], &res_f[i])
        # a sample can beat the refinements (the ends of an edge)
        kbest = 0
        for i in range(1, nbk):
            if res_f[i] < res_f[kbest]:
                kbest = i
        if fs_best < res_f[kbest] and nbk < MAX_BRACKETS:
            res_x[nbk] = fs_x
            res_f[nbk] = fs_best
            br_e[nbk] = fs_e
            res_w[nbk] = fs_w
            kbest = nbk
            nbk += 1
        fbest = res_f[kbest]
        if not fbest < 1e300:
            return 1e300
        # the best EDGE_MULTI refined points, best first (selection by repeated minimum, stable)
        for i in range(nbk):
            used[i] = 0
        for k in range(EDGE_MULTI):
            j = -1
            for i in range(nbk):
                if not used[i] and (j < 0 or res_f[i] < res_f[j]):
                    j = i
            if j < 0:
                break
            used[j] = 1
            e = br_e[j]
            ax = self.V[e, 0]
            ay = self.V[e, 1]
            ex = self.V[(e + 1) % ne, 0] - ax
            ey = self.V[(e + 1) % ne, 1] - ay
            pts[2 * k] = ax + res_x[j] * ex
            pts[2 * k + 1] = ay + res_x[j] * ey
            costs[k] = res_f[j]
            n_out[0] = k + 1
        e = br_e[kbest]
        ax = self.V[e, 0]
        ay = self.V[e, 1]
        ex = self.V[(e + 1) % ne, 0] - ax
        ey = self.V[(e + 1) % ne, 1] - ay
        for k in range(N_EDGE_FAN):
            t = res_x[kbest] + EDGE_FAN[k] * (0.5 * res_w[kbest])
            t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
            fan[2 * k] = ax + t * ex
            fan[2 * k + 1] = ay + t * ey
        return fbest

    cdef void _buffers(self, int cap):
        """Arrays for ``cap`` columns, kept when they are large enough (zeroed where the LP reads them)."""
        cdef Py_ssize_t j
        if self.A_np is None or self.A_np.shape[1] < cap:
            cap = max(cap, 2 * (0 if self.A_np is None else self.A_np.shape[1]))
            self.A_np = np.zeros((5, cap))
            self.U_np = np.zeros((cap, 2))
            self.fr_np = np.zeros(cap, dtype=np.uint8)
            self.A, self.U, self.isfr = self.A_np, self.U_np, self.fr_np
            self.cost = np.zeros(cap)
            self.red = np.zeros(cap)
            self.work = np.zeros(cap)
            self.Binv = np.zeros((5, 5))
            self.rhs = np.zeros(5)
            self.beq = np.zeros(5)
            self.basis = np.arange(5, dtype=np.intp)
        else:
            cap = self.A_np.shape[1]
            for j in range(cap):
                self.isfr[j] = 0
        self.cap = cap

    cdef void _load(self, double cx, double cy, double rx, double ry, int s, bint inside, double[:, ::1] V,
                    const double* rw, const int* rnw, const double* ru, const int* rnu, const bint* rneg,
                    const bint* rhas) except *:
        """The LP of ``Tableau(c, r, s, w, inside, warm, (-1, 1), edges=V)`` with ``w`` the vertices of ``V``
        that are not at ``r``, assembled into this object's buffers (the same columns, in the same order,
        as :func:`assemble`)."""
        cdef double d0 = cx - rx, d1 = cy - ry
        cdef double nd = hypot(d0, d1)
        cdef double e1x = s * (-d1) / nd, e1y = s * d0 / nd
        cdef double e2x = -e1y, e2y = e1x
        cdef double tol_h = 1e-9 * max(1.0, nd)
        cdef double vmax = 0.0, wx, wy, dx, dy, ndw, vx, vy, ux, uy
        cdef int nv = V.shape[0], i, k, sd_i, nu = 0, nw = 0, col, n0, iu, iw, ku, kw
        cdef double hw[2][8][2]
        cdef double hu[2][8][2]
        cdef int nhw[2]
        cdef int nhu[2]
        cdef bint neg[2]
        cdef bint has[2]
        for i in range(nv):
            vmax = max(vmax, max(fabs(V[i, 0]), fabs(V[i, 1])))
        cdef double tiny_v = 1e-12 * max(1.0, vmax)
        # warm hints per side (-1, then +1), as assemble reads them (parsed by the PolygonLP.warm setter: at
        # most 8 boundary points and 8 friction directions a side)
        for sd_i in range(2):
            has[sd_i] = rhas[sd_i]
            nhw[sd_i] = 0
            nhu[sd_i] = 0
            neg[sd_i] = rneg[sd_i] if rhas[sd_i] else False
            if not has[sd_i]:
                continue
            for k in range(rnw[sd_i]):
                wx = rw[(sd_i * 8 + k) * 2]
                wy = rw[(sd_i * 8 + k) * 2 + 1]
                if hypot(wx - rx, wy - ry) > tol_h:
                    hw[sd_i][nhw[sd_i]][0] = wx
                    hw[sd_i][nhw[sd_i]][1] = wy
                    nhw[sd_i] += 1
            if inside:
                for k in range(rnu[sd_i]):
                    hu[sd_i][nhu[sd_i]][0] = ru[(sd_i * 8 + k) * 2]
                    hu[sd_i][nhu[sd_i]][1] = ru[(sd_i * 8 + k) * 2 + 1]
                    nhu[sd_i] += 1
        nu = (nhu[0] + nhu[1] + 1 + 64) if inside else 0
        nw = nhw[0] + nhw[1]
        for i in range(nv):
            if hypot(V[i, 0] - rx, V[i, 1] - ry) > tiny_v:
                nw += 1
        n0 = 7 + nu + nw
        self._buffers(n0 + 16 * N_FAN)
        if self.W_np is None or self.W_np.shape[0] < nw:
            self.W_np = np.zeros((max(nw, 16), 2))
        self.W = self.W_np
        self.beq[0] = 0.0
        self.beq[1] = 0.0
        self.beq[2] = e1x
        self.beq[3] = e1y
        self.beq[4] = cx * e1y - cy * e1x
        for i in range(5):
            for k in range(5):
                self.A[i, k] = 0.0
                self.Binv[i, k] = 0.0
            self.A[i, i] = -1.0 if self.beq[i] < 0 else 1.0
        self.A[0, 5] = 0.0
        self.A[1, 5] = 0.0
        self.A[2, 5] = -e2x
        self.A[3, 5] = -e2y
        self.A[4, 5] = -(cx * e2y - cy * e2x)
        self.A[0, 6] = 0.0
        self.A[1, 6] = 0.0
        self.A[2, 6] = e2x
        self.A[3, 6] = e2y
        self.A[4, 6] = cx * e2y - cy * e2x
        col = 7
        if inside:
            for sd_i in range(2):
                for k in range(nhu[sd_i]):
                    self._set_friction(col, rx, ry, hu[sd_i][k][0], hu[sd_i][k][1])
                    col += 1
            self._set_friction(col, rx, ry, 0.0, 0.0)
            col += 1
            for k in range(64):
                self._set_friction(col, rx, ry, _FRIC0_V[k, 0], _FRIC0_V[k, 1])
                col += 1
        self.i_w0 = col
        k = 0
        for sd_i in range(2):
            for i in range(nhw[sd_i]):
                self.W[k, 0] = hw[sd_i][i][0]
                self.W[k, 1] = hw[sd_i][i][1]
                k += 1
        for i in range(nv):
            if hypot(V[i, 0] - rx, V[i, 1] - ry) > tiny_v:
                self.W[k, 0] = V[i, 0]
                self.W[k, 1] = V[i, 1]
                k += 1
        for k in range(nw):
            wx = self.W[k, 0]
            wy = self.W[k, 1]
            dx = wx - rx
            dy = wy - ry
            ndw = hypot(dx, dy)
            vx = -s * dy / ndw
            vy = s * dx / ndw
            self.A[0, col] = wx
            self.A[1, col] = wy
            self.A[2, col] = vx
            self.A[3, col] = vy
            self.A[4, col] = wx * vy - wy * vx
            self.isfr[col] = 0
            col += 1
        self.n = self.n0 = n0
        self.inside = inside
        self.cx, self.cy, self.rx, self.ry, self.s = cx, cy, rx, ry, s
        self.V = V
        self.n_edges = nv
        self.samp_ok = False
        self.scale = max(1.0, max(fabs(rx), fabs(ry)))
        for k in range(nw):
            self.scale = max(self.scale, max(fabs(self.W[k, 0]), fabs(self.W[k, 1])))
        self.pivots = 0
        self.phase1_needed = True
        # hint columns of each side: [b column] + friction + boundary (assemble's layout)
        self.hint_cols = None
        self.nhc[0] = self.nhc[1] = -1
        iu = 7
        iw = self.i_w0
        for sd_i in range(2):
            if not has[sd_i]:
                continue
            ku = nhu[sd_i] if inside else 0
            kw = nhw[sd_i]
            self.nhc[sd_i] = 1 + ku + kw
            self.hc[sd_i][0] = 6 if neg[sd_i] else 5
            for k in range(ku):
                self.hc[sd_i][1 + k] = iu + k
            for k in range(kw):
                self.hc[sd_i][1 + ku + k] = iw + k
            iu += ku
            iw += kw
        for i in range(5):
            self.basis[i] = i
        if 0 <= self.nhc[0] <= 5 and self._try_basis(self.hc[0], self.nhc[0], -1, True):
            self.phase1_needed = False
        if self.phase1_needed:
            for i in range(5):
                for k in range(5):
                    self.Binv[i, k] = self.A[i, k] if i == k else 0.0
                self.rhs[i] = fabs(self.beq[i])
                self.basis[i] = i

    cdef void _set_friction(self, Py_ssize_t j, double rx, double ry, double ux, double uy) noexcept:
        self.A[0, j] = rx
        self.A[1, j] = ry
        self.A[2, j] = ux
        self.A[3, j] = uy
        self.A[4, j] = rx * uy - ry * ux
        self.U[j, 0] = ux
        self.U[j, 1] = uy
        self.isfr[j] = 1

    cdef void _grow(self):
        cdef int cap = self.cap + 256
        A = np.zeros((5, cap))
        A[:, :self.n] = self.A_np[:, :self.n]
        U = np.zeros((cap, 2))
        U[:self.n] = self.U_np[:self.n]
        fr = np.zeros(cap, dtype=np.uint8)
        fr[:self.n] = self.fr_np[:self.n]
        cost = np.zeros(cap)
        cost[:self.n] = np.asarray(self.cost)[:self.n]
        self.A_np, self.U_np, self.fr_np = A, U, fr
        self.A, self.U, self.isfr = A, U, fr
        self.cost = cost
        self.red = np.zeros(cap)
        self.work = np.zeros(cap)
        self.cap = cap

    def warm_basis(self, side):
        """Switch to the warm basis of ``side`` if it is primal feasible here (or repaired by dual pivots)."""
        if self.hint_cols is None:
            return self._warm_c(side)
        cand = self.hint_cols.get(side)
        if cand is None or len(cand) > 5:
            return False
        return self._try_list(cand, side, True)

    cdef bint _warm_c(self, int side) except *:
        """:meth:`warm_basis` with the hint columns of :meth:`_load`."""
        cdef int k = 0 if side == -1 else 1
        if not 0 <= self.nhc[k] <= 5:
            return False
        return self._try_basis(self.hc[k], self.nhc[k], side, True)

    cdef bint _try_list(self, list cand, int which, bint repair) except *:
        cdef Py_ssize_t c[5]
        cdef int i
        for i in range(len(cand)):
            c[i] = cand[i]
        return self._try_basis(c, len(cand), which, repair)

    cdef bint _try_basis(self, const Py_ssize_t* cand, int m, int which, bint repair) except *:
        cdef double B[5][5]
        cdef double Bi[5][5]
        cdef double saved_B[5][5]
        cdef double saved_r[5]
        cdef Py_ssize_t saved_b[5]
        cdef Py_ssize_t bas[5]
        cdef int i, j, k
        cdef double rmax, rsum, imax, tol, v
        cdef double xb[5]
        cdef bint feas = True, isin
        for i in range(m):
            bas[i] = cand[i]
        j = m
        for i in range(5):
            if j >= 5:
                break
            isin = False
            for k in range(m):
                if cand[k] == i:
                    isin = True
            if not isin:
                bas[j] = i
                j += 1
        for i in range(5):
            for j in range(5):
                B[i][j] = self.A[i, bas[j]]
        if not _inv5(&B[0][0], &Bi[0][0]):
            return False
        rmax = 0.0
        imax = 0.0
        for i in range(5):
            rsum = 0.0
            v = 0.0
            for j in range(5):
                rsum += fabs(B[i][j])
                v += fabs(Bi[i][j])
            rmax = max(rmax, rsum)
            imax = max(imax, v)
        if not rmax * imax < 1e10:
            return False
        for i in range(5):
            v = 0.0
            for j in range(5):
                v += Bi[i][j] * self.beq[j]
            xb[i] = v
        tol = FEAS_TOL * self.scale
        for i in range(5):
            if bas[i] < 5 and fabs(xb[i]) > tol:
                return False
        for i in range(5):
            if xb[i] < -tol:
                feas = False
        if feas:
            for i in range(5):
                for j in range(5):
                    self.Binv[i, j] = Bi[i][j]
                self.rhs[i] = xb[i] if xb[i] > 0.0 else 0.0
                self.basis[i] = bas[i]
            return True
        if not repair:
            return False
        for i in range(5):
            for j in range(5):
                saved_B[i][j] = self.Binv[i, j]
            saved_r[i] = self.rhs[i]
            saved_b[i] = self.basis[i]
        cdef int saved_p = self.pivots
        for i in range(5):
            for j in range(5):
                self.Binv[i, j] = Bi[i][j]
            self.rhs[i] = xb[i]
            self.basis[i] = bas[i]
        if self._dual(which, 5):
            return True
        for i in range(5):
            for j in range(5):
                self.Binv[i, j] = saved_B[i][j]
            self.rhs[i] = saved_r[i]
            self.basis[i] = saved_b[i]
        self.pivots = saved_p
        return False

    cdef void _refactor(self, bint clip) except *:
        cdef double B[5][5]
        cdef double Bi[5][5]
        cdef int i, j
        cdef double v
        for i in range(5):
            for j in range(5):
                B[i][j] = self.A[i, self.basis[j]]
        if not _inv5(&B[0][0], &Bi[0][0]):
            raise LPFailure("singular basis at refactorisation")
        for i in range(5):
            for j in range(5):
                self.Binv[i, j] = Bi[i][j]
        for i in range(5):
            v = 0.0
            for j in range(5):
                v += self.Binv[i, j] * self.beq[j]
            self.rhs[i] = (v if v > 0.0 else 0.0) if clip else v

    cdef void _pivot(self, int p, double* col) noexcept:
        cdef double piv = col[p]
        cdef double rowp[5]
        cdef double rp = self.rhs[p] / piv
        cdef int i, j
        for j in range(5):
            rowp[j] = self.Binv[p, j] / piv
        for i in range(5):
            if i == p:
                continue
            for j in range(5):
                self.Binv[i, j] -= col[i] * rowp[j]
            self.rhs[i] -= col[i] * rp
        for j in range(5):
            self.Binv[p, j] = rowp[j]
        self.rhs[p] = rp
        self.pivots += 1

    cdef void _column(self, Py_ssize_t q, double* col) noexcept:
        """``col = Binv A[:, q]``."""
        cdef int i, k
        cdef double v
        for i in range(5):
            v = 0.0
            for k in range(5):
                v += self.Binv[i, k] * self.A[k, q]
            col[i] = v

    cdef void _halves(self, bint* b5, bint* b6) noexcept:
        """Whether ``b+`` (column 5) and ``b-`` (column 6) are basic (the partner of a basic half never enters)."""
        cdef int k
        b5[0] = False
        b6[0] = False
        for k in range(5):
            if self.basis[k] == 5:
                b5[0] = True
            if self.basis[k] == 6:
                b6[0] = True

    cdef void _duals(self, double* y) noexcept:
        """``y = cost[basis] Binv``."""
        cdef int i, k
        cdef double v
        for i in range(5):
            v = 0.0
            for k in range(5):
                v += self.cost[self.basis[k]] * self.Binv[k, i]
            y[i] = v

    cdef void _check_ray(self, Py_ssize_t q, double* col, int which) except *:
        cdef Py_ssize_t n = self.n, j
        cdef int i, k
        cdef double[::1] dv = self.work
        cdef double res = 0.0, v, dmax = 0.0
        cdef bint ok = True
        for j in range(n):
            dv[j] = 0.0
        dv[q] = 1.0
        for k in range(5):
            dv[self.basis[k]] -= col[k]
        for j in range(n):
            if fabs(dv[j]) < 1e-14:
                dv[j] = 0.0
            dmax = max(dmax, fabs(dv[j]))
        for i in range(5):
            v = 0.0
            for j in range(5, n):
                if dv[j] != 0.0:
                    v += self.A[i, j] * dv[j]
            res = max(res, fabs(v))
        for j in range(5, n):
            if dv[j] < 0.0:
                ok = False
        for j in range(5):
            if dv[j] != 0.0:
                ok = False
        if not (res <= RES_TOL * max(1.0, dmax) and ok and which * (dv[5] - dv[6]) > 0):
            raise LPFailure("unverified unbounded ray")

    cdef bint _dual(self, int which, int max_it) except *:
        cdef Py_ssize_t n = self.n, j, q, p
        cdef int it, i, k
        cdef double tol = FEAS_TOL * self.scale
        cdef double y[5]
        cdef double col[5]
        cdef double[::1] row = self.work
        cdef double[::1] red = self.red
        cdef double v, armax, tmax, dn, ar, best
        cdef bint b5, b6
        for j in range(self.cap):
            self.cost[j] = 0.0
        self.cost[5] = -which
        self.cost[6] = which
        for it in range(max_it + 1):
            p = 0
            for i in range(1, 5):
                if self.rhs[i] < self.rhs[p]:
                    p = i
            if self.rhs[p] >= -tol:
                for i in range(5):
                    if self.rhs[i] < 0.0:
                        self.rhs[i] = 0.0
                return True
            if it == max_it:
                return False
            self._duals(y)
            self._halves(&b5, &b6)
            armax = 0.0
            for j in range(5, n):
                v = 0.0
                for i in range(5):
                    v += self.Binv[p, i] * self.A[i, j]
                row[j] = v
                v = self.cost[j]
                for i in range(5):
                    v -= y[i] * self.A[i, j]
                red[j] = v
                if row[j] < -PIV_TOL and not (j == 6 and b5) and not (j == 5 and b6):
                    armax = max(armax, -row[j])
            if armax <= 0.0:
                return False
            # Harris: the largest pivot among the near-minimal ratios
            tmax = 1e300
            for j in range(5, n):
                if row[j] < -PIV_TOL and not (j == 6 and b5) and not (j == 5 and b6):
                    ar = -row[j]
                    if ar > PIV_REL * armax:
                        dn = red[j] if red[j] > 0.0 else 0.0
                        tmax = min(tmax, (dn + 1e-12) / ar)
            q = -1
            best = -1.0
            for j in range(5, n):
                if row[j] < -PIV_TOL and not (j == 6 and b5) and not (j == 5 and b6):
                    ar = -row[j]
                    if ar > PIV_REL * armax:
                        dn = red[j] if red[j] > 0.0 else 0.0
                        if dn <= tmax * ar and ar > best:
                            best = ar
                            q = j
            if q < 0:
                return False
            self._column(q, col)
            self._pivot(p, col)
            self.basis[p] = q
            if self.pivots % REFACTOR == 0:
                self._refactor(False)
        return False

    cdef int _run(self, int phase, int which) except -1:
        cdef Py_ssize_t n, j, q
        cdef int it, i, k, p, nh = 0
        cdef double y[5]
        cdef double col[5]
        cdef double ftol = FEAS_TOL * self.scale
        cdef double ymax, thr, dq, g0, g1, ng, rf, rb, th0, ux, uy, ptol, tmax, bnow, gain, v
        cdef bint gen, b5, b6
        cdef double nb_pts[16]
        cdef double nb_cost[8]
        cdef double fan_pts[20]
        cdef int nb = 0, kk
        cdef double hist_b[160]
        cdef bint hist_g[160]
        cdef double rx = self.rx, ry = self.ry
        for j in range(self.cap):
            self.cost[j] = 0.0
        if phase == 1:
            for j in range(5):
                self.cost[j] = 1.0
        else:
            self.cost[5] = -which
            self.cost[6] = which
        for it in range(MAX_IT):
            n = self.n
            self._duals(y)
            self._halves(&b5, &b6)
            q = 0
            dq = 1e300
            for j in range(n):
                if (phase == 2 and j < 5) or (j == 6 and b5) or (j == 5 and b6):
                    v = 0.0
                else:
                    v = self.cost[j] - (y[0] * self.A[0, j] + y[1] * self.A[1, j] + y[2] * self.A[2, j]
                                        + y[3] * self.A[3, j] + y[4] * self.A[4, j])
                if v < dq:
                    dq = v
                    q = j
            ymax = 1.0
            for i in range(5):
                ymax = max(ymax, fabs(y[i]))
            thr = -1e-9 * ymax
            gen = False
            rf = 1e300
            rb = 1e300
            g0 = g1 = 0.0
            if self.inside and dq >= thr:
                g0 = y[2] + y[4] * (-ry)
                g1 = y[3] + y[4] * rx
                ng = hypot(g0, g1)
                if ng > 0:
                    rf = -(y[0] * rx + y[1] * ry) - ng
            if self.n_edges > 0 and dq >= thr:
                rb = self._price_edges(y, nb_pts, nb_cost, fan_pts, &nb)
            if rf < thr and rf <= rb:
                # no pool column improves: the exact best direction enters, with a fan around it
                if n + N_FAN > self.cap:
                    self._grow()
                th0 = atan2(g1, g0)
                for k in range(N_FAN):
                    ux = cos(th0 + FAN[k])
                    uy = sin(th0 + FAN[k])
                    self.A[0, n + k] = rx
                    self.A[1, n + k] = ry
                    self.A[2, n + k] = ux
                    self.A[3, n + k] = uy
                    self.A[4, n + k] = rx * uy - ry * ux
                    self.U[n + k, 0] = ux
                    self.U[n + k, 1] = uy
                    self.isfr[n + k] = 1
                q = n
                dq = rf
                self.n = n = n + N_FAN
                gen = True
            elif rb < thr:
                # the best boundary point (and every refined one that prices out) with its fan
                while n + nb + N_EDGE_FAN > self.cap:
                    self._grow()
                kk = 0
                for k in range(nb):
                    if nb_cost[k] < thr and self._set_boundary(n + kk, nb_pts[2 * k], nb_pts[2 * k + 1]):
                        kk += 1
                if kk == 0:
                    return OPTIMAL          # nothing that can enter (the points are at the COR)
                for k in range(N_EDGE_FAN):
                    if self._set_boundary(n + kk, fan_pts[2 * k], fan_pts[2 * k + 1]):
                        kk += 1
                q = n
                dq = rb
                self.n = n = n + kk
                gen = True
            if dq >= thr:
                return OPTIMAL
            self._column(q, col)
            v = 1.0
            for i in range(5):
                v = max(v, fabs(col[i]))
            ptol = PIV_REL * v
            p = -1
            if phase == 2:
                for k in range(5):
                    if self.basis[k] < 5 and fabs(col[k]) > ptol:
                        p = k
                        break
            if p < 0:
                tmax = 1e300
                for k in range(5):
                    if col[k] > ptol and (phase == 1 or self.basis[k] >= 5):
                        tmax = min(tmax, (self.rhs[k] + ftol) / col[k])
                if tmax == 1e300:
                    self._check_ray(q, col, which)
                    return UNBOUNDED
                v = -1.0
                for k in range(5):
                    if col[k] > ptol and (phase == 1 or self.basis[k] >= 5):
                        if self.rhs[k] <= tmax * col[k] and col[k] > v:
                            v = col[k]
                            p = k
            if p < 0:
                raise LPFailure("no pivot row (non-finite column)")
            self._pivot(p, col)
            for i in range(5):
                if self.rhs[i] < 0.0:
                    self.rhs[i] = 0.0
            self.basis[p] = q
            if self.pivots % REFACTOR == 0:
                self._refactor(True)
            if phase == 2:
                bnow = 0.0
                for k in range(5):
                    if self.basis[k] == 5:
                        bnow += self.rhs[k]
                    elif self.basis[k] == 6:
                        bnow -= self.rhs[k]
                hist_b[nh] = bnow
                hist_g[nh] = gen
                nh += 1
                if nh >= 4 and (hist_g[nh - 1] or hist_g[nh - 2] or hist_g[nh - 3]):
                    gain = which * (hist_b[nh - 1] - hist_b[nh - 4])
                    if 0.0 < gain < (STALL_REL if self.n_edges == 0 else EDGE_STALL_REL) * \
                            max(1.0, fabs(hist_b[nh - 1])) and \
                            (self.n_edges == 0 or dq > -EDGE_STALL_RC * ymax):
                        return OPTIMAL
        raise LPFailure("iteration limit")

    cdef bint _reduced(self, double* xb) except *:
        """The reference's ``_reduced``: on success ``xb`` holds the solution on the loaded columns."""
        cdef double tol = FEAS_TOL * self.scale
        cdef int keep[5]
        cdef int nk = 0, i, j, k
        cdef double M[5][5]
        cdef double Mi[5][5]
        cdef double rhs[5]
        cdef double xk[5]
        cdef double v, err = 0.0
        for k in range(5):
            if xb[k] > tol:
                keep[nk] = k
                nk += 1
        if nk == 0:
            return False
        # normal equations (Bk^T Bk) xk = Bk^T beq, padded to 5 x 5 with the identity
        for i in range(5):
            rhs[i] = 0.0
            for j in range(5):
                M[i][j] = 1.0 if i == j else 0.0
        for i in range(nk):
            v = 0.0
            for k in range(5):
                v += self.A[k, self.basis[keep[i]]] * self.beq[k]
            rhs[i] = v
            for j in range(nk):
                v = 0.0
                for k in range(5):
                    v += self.A[k, self.basis[keep[i]]] * self.A[k, self.basis[keep[j]]]
                M[i][j] = v
        if not _inv5(&M[0][0], &Mi[0][0]):
            return False
        cdef double res5[5]
        cdef double corr[5]
        cdef int it
        for i in range(nk):
            v = 0.0
            for j in range(nk):
                v += Mi[i][j] * rhs[j]
            xk[i] = v
        for it in range(2):  # iterative refinement (the normal equations square the condition)
            for k in range(5):
                v = self.beq[k]
                for i in range(nk):
                    v -= self.A[k, self.basis[keep[i]]] * xk[i]
                res5[k] = v
            for i in range(nk):
                v = 0.0
                for k in range(5):
                    v += self.A[k, self.basis[keep[i]]] * res5[k]
                corr[i] = v
            for i in range(nk):
                v = 0.0
                for j in range(nk):
                    v += Mi[i][j] * corr[j]
                xk[i] += v
        for i in range(nk):
            if xk[i] < -tol:
                return False
            if xk[i] < 0.0:
                xk[i] = 0.0
        for k in range(5):
            v = -self.beq[k]
            for i in range(nk):
                v += self.A[k, self.basis[keep[i]]] * xk[i]
            err = max(err, fabs(v))
        if not (err <= RES_TOL * self.scale):
            return False
        for k in range(5):
            xb[k] = 0.0
        for i in range(nk):
            xb[keep[i]] = xk[i]
        return True

    def feasible(self):
        return self._feasible()

    cdef bint _feasible(self) except *:
        cdef double v = 0.0
        cdef int k
        if self.phase1_needed:
            if self._run(1, 0) != OPTIMAL:  # pragma: no cover - phase 1 is bounded below by 0
                raise LPFailure("phase 1 unbounded")
            self.phase1_needed = False
            for k in range(5):
                if self.basis[k] < 5:
                    v += self.rhs[k]
            self.infeasible = v > 1e-10 * self.scale
        else:
            self.infeasible = False
        return not self.infeasible

    cdef int _final(self, int which, double* xb) except -1:
        """The verified basic solution of the final basis into ``xb`` (aligned with ``basis``)."""
        cdef Py_ssize_t j
        cdef int i, k
        cdef double B[5][5]
        cdef double Bi[5][5]
        cdef double err = 0.0, v
        cdef bint bad = False
        for i in range(5):
            for k in range(5):
                B[i][k] = self.A[i, self.basis[k]]
        if not _inv5(&B[0][0], &Bi[0][0]):
            raise LPFailure("singular final basis")
        for i in range(5):
            v = 0.0
            for k in range(5):
                v += Bi[i][k] * self.beq[k]
            xb[i] = v
        for k in range(5):
            if xb[k] < -FEAS_TOL * self.scale:
                bad = True
        if bad:
            # with exact boundary pricing the optimum can be degenerate and ill-conditioned (a support
            # point and its fan neighbours at zero load): the basic columns that carry load alone
            if self.n_edges == 0 or not self._reduced(xb):
                raise LPFailure("final basis infeasible")
        for k in range(5):
            if xb[k] < 0.0:
                xb[k] = 0.0
        # verify the primal solution (the only thing a caller relies on)
        for i in range(5):
            v = -self.beq[i]
            for k in range(5):
                j = self.basis[k]
                if j >= 5:
                    v += self.A[i, j] * xb[k]
            err = max(err, fabs(v))
        if not (err <= RES_TOL * self.scale):
            raise LPFailure(f"residual {err:.3g}")
        return 0

    cdef double _bval(self, double* xb) noexcept:
        cdef int k
        cdef double b = 0.0
        for k in range(5):
            if self.basis[k] == 5:
                b += xb[k]
            elif self.basis[k] == 6:
                b -= xb[k]
        return b

    cdef dict _support(self, double bval):
        """The support of the final basis (pool boundary points, then generated ones, each in basis
        order; friction directions) as :meth:`solve`'s info, without ``x``."""
        cdef int k
        cdef Py_ssize_t j
        wl = []
        ul = []
        for k in range(5):
            j = self.basis[k]
            if self.isfr[j] == 1:
                ul.append((self.U[j, 0], self.U[j, 1]))
            elif self.isfr[j] != 2 and self.i_w0 <= j < self.n0:
                wl.append((self.W[j - self.i_w0, 0], self.W[j - self.i_w0, 1]))
        for k in range(5):
            j = self.basis[k]
            if self.isfr[j] == 2:
                wl.append((self.U[j, 0], self.U[j, 1]))
        return {"w": np.array(wl, dtype=float).reshape(-1, 2), "u": np.array(ul, dtype=float).reshape(-1, 2),
                "neg": bval < 0, "b": bval, "pivots": self.pivots}

    def solve(self, int which, dr=None):
        cdef int st = self._run(2, which)
        cdef Py_ssize_t n = self.n, j
        cdef int k
        cdef double xb[5]
        cdef double bval
        self._final(which, xb)
        x_np = np.zeros(n)
        cdef double[::1] x = x_np
        for k in range(5):
            x[self.basis[k]] = xb[k]
        bval = self._bval(xb)
        # the support of the solution (pool boundary points, then generated ones, each in basis order)
        wl = []
        ul = []
        for k in range(5):
            j = self.basis[k]
            if self.isfr[j] == 1:
                ul.append((self.U[j, 0], self.U[j, 1]))
            elif self.isfr[j] != 2 and self.i_w0 <= j < self.n0:
                wl.append((self.W[j - self.i_w0, 0], self.W[j - self.i_w0, 1]))
        for k in range(5):
            j = self.basis[k]
            if self.isfr[j] == 2:
                wl.append((self.U[j, 0], self.U[j, 1]))
        info = {"w": np.array(wl, dtype=float).reshape(-1, 2),
                "u": np.array(ul, dtype=float).reshape(-1, 2),
                "neg": bval < 0, "b": bval, "pivots": self.pivots, "x": x_np}
        if st == UNBOUNDED:
            return which * math.pi / 2, info
        if isinstance(dr, str):
            if dr != "grad":
                raise ValueError(f"dr must be a direction or 'grad', got {dr!r}")
            info["grad"] = (self._deriv5(which, xb, bval, 1.0, 0.0), self._deriv5(which, xb, bval, 0.0, 1.0))
        elif dr is not None:
            info["deriv"] = self._deriv5(which, xb, bval, float(dr[0]), float(dr[1]))
        return atan(bval), info

    cdef double _deriv5(self, int which, double* xb, double b, double drx, double dry) noexcept:
        """``d atan(b*) / dt`` for ``r(t) = r + t dr`` by the envelope theorem (see the reference);
        ``xb`` the basic values, aligned with ``basis``."""
        cdef double y[5]
        cdef double dbeq[5]
        cdef double dAx[5]
        cdef double d0 = self.cx - self.rx, d1 = self.cy - self.ry
        cdef double e0, e1, f0, f1, xj, u0, u1, w0, w1, v0, v1, dz = 0.0
        cdef int k, i
        cdef Py_ssize_t j
        self._duals(y)
        _dunit_perp(d0, d1, -drx, -dry, &e0, &e1)
        e0 *= self.s
        e1 *= self.s
        f0, f1 = -e1, e0
        dbeq[0] = 0.0
        dbeq[1] = 0.0
        dbeq[2] = e0
        dbeq[3] = e1
        dbeq[4] = self.cx * e1 - self.cy * e0
        dAx[0] = 0.0
        dAx[1] = 0.0
        dAx[2] = -b * f0
        dAx[3] = -b * f1
        dAx[4] = -b * (self.cx * f1 - self.cy * f0)
        for k in range(5):
            j = self.basis[k]
            xj = xb[k]
            if j < 7 or xj <= 0.0:
                continue
            if self.isfr[j] == 1:
                u0 = self.U[j, 0]
                u1 = self.U[j, 1]
                dAx[0] += xj * drx
                dAx[1] += xj * dry
                dAx[4] += xj * (drx * u1 - dry * u0)
            else:
                if self.isfr[j] == 2:
                    w0 = self.U[j, 0]
                    w1 = self.U[j, 1]
                else:
                    w0 = self.W[j - self.i_w0, 0]
                    w1 = self.W[j - self.i_w0, 1]
                _dunit_perp(w0 - self.rx, w1 - self.ry, -drx, -dry, &v0, &v1)
                v0 *= self.s
                v1 *= self.s
                dAx[2] += xj * v0
                dAx[3] += xj * v1
                dAx[4] += xj * (w0 * v1 - w1 * v0)
        for i in range(5):
            dz += y[i] * (dbeq[i] - dAx[i])
        return -which * dz / (1.0 + b * b)



cdef inline double _wrap_pi(double x) noexcept:
    """``(x + pi) % (2 pi) - pi`` with Python's modulo (a result in ``[-pi, pi)``)."""
    cdef double t = 2.0 * _PI
    cdef double m = fmod(x + _PI, t)
    if m < 0.0:
        m += t
    return m - _PI


cdef class PolygonLP:
    """The force-interval LP of one sense on one support polygon, exact boundary pricing, warm-started from
    its own previous solve: ``interval(c, r, s, w, inside, warm, (-1, 1), "grad", V)`` of
    :mod:`primitives.lp.small` with ``w`` the vertices of ``V`` not at ``r`` (the reference path, which
    the tests compare), compiled end to end with the tableau's buffers reused between solves.

    :meth:`at` returns None (no force makes ``r`` a COR of this sense) or ``(lo, hi, glo, ghi)``: the
    ends ``atan(b)`` and their gradients in ``r`` (None at an open end); ``warm`` is the last solve's
    supports (the ``infos`` of :func:`primitives.lp.small.interval`, built when read). :meth:`outermost`
    is the footprint tracker's search along a line (``primitives.mechanics.sketch.footprint._outermost``
    with its margin), one call for all its solves. Raises :class:`LPFailure`. ``calls`` counts the solves.
    """

    cdef Tableau tab
    cdef double cx, cy, tiny
    cdef int s
    cdef object V_np
    cdef double[:, ::1] V
    cdef object _warm_obj
    cdef bint _dirty
    # the warm start, parsed: per side at most 8 boundary points and 8 friction directions
    cdef double rw[2][8][2]
    cdef double ru[2][8][2]
    cdef int rnw[2]
    cdef int rnu[2]
    cdef bint rneg[2]
    cdef bint rhas[2]
    cdef double rb[2]
    cdef int rpiv[2]
    # the supports of the solve under way (they replace the warm start once both ends are solved)
    cdef double sw[2][8][2]
    cdef double su[2][8][2]
    cdef int snw[2]
    cdef int snu[2]
    cdef public long calls

    def __init__(self, c, V, int s, warm=None):
        cdef int i
        cdef double vmax = 0.0
        self.cx = float(c[0])
        self.cy = float(c[1])
        self.s = s
        self.V_np = np.ascontiguousarray(V, dtype=float).reshape(-1, 2)
        self.V = self.V_np
        for i in range(self.V.shape[0]):
            vmax = max(vmax, max(fabs(self.V[i, 0]), fabs(self.V[i, 1])))
        self.tiny = 1e-12 * max(1.0, vmax)
        self.calls = 0
        self.warm = warm
        self.tab = Tableau.__new__(Tableau)
        self.tab.A_np = None
        self.tab.W_np = None

    @property
    def warm(self):
        """The last solve's supports per side (``{-1: info, 1: info}``), or the warm start it was given."""
        cdef int sd_i, k
        if self._dirty:
            out = {}
            for sd_i in range(2):
                if not self.rhas[sd_i]:
                    continue
                w = np.array([(self.rw[sd_i][k][0], self.rw[sd_i][k][1]) for k in range(self.rnw[sd_i])],
                             dtype=float).reshape(-1, 2)
                u = np.array([(self.ru[sd_i][k][0], self.ru[sd_i][k][1]) for k in range(self.rnu[sd_i])],
                             dtype=float).reshape(-1, 2)
                out[-1 if sd_i == 0 else 1] = {"w": w, "u": u, "neg": bool(self.rneg[sd_i]), "b": self.rb[sd_i],
                                               "pivots": self.rpiv[sd_i]}
            self._warm_obj = out
            self._dirty = False
        return self._warm_obj

    @warm.setter
    def warm(self, warm):
        cdef int sd_i, k
        cdef double[:, ::1] arr
        self._warm_obj = warm
        self._dirty = False
        for sd_i in range(2):
            self.rhas[sd_i] = False
            self.rnw[sd_i] = 0
            self.rnu[sd_i] = 0
            self.rneg[sd_i] = False
            h = None if warm is None else warm.get(-1 if sd_i == 0 else 1)
            if not h or ("w" not in h and "u" not in h):
                continue
            self.rhas[sd_i] = True
            self.rneg[sd_i] = bool(h.get("neg"))
            if "w" in h and len(h["w"]):
                arr = np.ascontiguousarray(h["w"], dtype=float).reshape(-1, 2)
                for k in range(min(arr.shape[0], 8)):
                    self.rw[sd_i][k][0] = arr[k, 0]
                    self.rw[sd_i][k][1] = arr[k, 1]
                self.rnw[sd_i] = min(arr.shape[0], 8)
            if "u" in h and len(h["u"]):
                arr = np.ascontiguousarray(h["u"], dtype=float).reshape(-1, 2)
                for k in range(min(arr.shape[0], 8)):
                    self.ru[sd_i][k][0] = arr[k, 0]
                    self.ru[sd_i][k][1] = arr[k, 1]
                self.rnu[sd_i] = min(arr.shape[0], 8)

    cdef void _keep(self, int sd_i) noexcept:
        """The support of the final basis, staged as the next warm start of side ``sd_i`` (pool boundary
        points, then generated ones, each in basis order; friction directions): :meth:`Tableau._support`."""
        cdef Tableau tab = self.tab
        cdef int k, nw = 0, nu = 0
        cdef Py_ssize_t j
        for k in range(5):
            j = tab.basis[k]
            if tab.isfr[j] == 1:
                self.su[sd_i][nu][0] = tab.U[j, 0]
                self.su[sd_i][nu][1] = tab.U[j, 1]
                nu += 1
            elif tab.isfr[j] != 2 and tab.i_w0 <= j < tab.n0:
                self.sw[sd_i][nw][0] = tab.W[j - tab.i_w0, 0]
                self.sw[sd_i][nw][1] = tab.W[j - tab.i_w0, 1]
                nw += 1
        for k in range(5):
            j = tab.basis[k]
            if tab.isfr[j] == 2:
                self.sw[sd_i][nw][0] = tab.U[j, 0]
                self.sw[sd_i][nw][1] = tab.U[j, 1]
                nw += 1
        self.snw[sd_i] = nw
        self.snu[sd_i] = nu

    cdef int _raw(self, double rx, double ry, bint inside, double* vals, double* g, bint* opened) except -1:
        """Both ends at ``r``: 0 where no force makes ``r`` a COR of this sense, else 1 with ``vals`` the ends
        ``atan(b)`` (relative to the COR's own direction), ``g`` their gradients (lo, then hi) and ``opened``
        which end is open. The warm start is updated only by a feasible solve (both ends)."""
        cdef Tableau tab = self.tab
        cdef double xb[5]
        cdef double b
        cdef double bs[2]
        cdef int pv[2]
        cdef int st, k, side
        self.calls += 1
        tab._load(self.cx, self.cy, rx, ry, self.s, inside, self.V, &self.rw[0][0][0], self.rnw,
                  &self.ru[0][0][0], self.rnu, self.rneg, self.rhas)
        if not tab._feasible():
            return 0
        for k in range(2):
            side = -1 if k == 0 else 1
            if k:
                tab._warm_c(1)
            st = tab._run(2, side)
            tab._final(side, xb)
            b = tab._bval(xb)
            opened[k] = st == UNBOUNDED
            vals[k] = side * _PI / 2 if opened[k] else atan(b)
            if not opened[k]:
                g[2 * k] = tab._deriv5(side, xb, b, 1.0, 0.0)
                g[2 * k + 1] = tab._deriv5(side, xb, b, 0.0, 1.0)
            else:
                g[2 * k] = 0.0
                g[2 * k + 1] = 0.0
            bs[k] = b
            pv[k] = tab.pivots
            self._keep(k)
        # both ends solved: they are the next warm start (as a feasible solve's infos replace the last)
        cdef int j
        for k in range(2):
            for j in range(self.snw[k]):
                self.rw[k][j][0] = self.sw[k][j][0]
                self.rw[k][j][1] = self.sw[k][j][1]
            for j in range(self.snu[k]):
                self.ru[k][j][0] = self.su[k][j][0]
                self.ru[k][j][1] = self.su[k][j][1]
            self.rnw[k] = self.snw[k]
            self.rnu[k] = self.snu[k]
            self.rneg[k] = bs[k] < 0
            self.rhas[k] = True
            self.rb[k] = bs[k]
            self.rpiv[k] = pv[k]
        self._dirty = True
        return 1

    def at(self, double rx, double ry, bint inside):
        cdef double vals[2]
        cdef double g[4]
        cdef bint opened[2]
        if not self._raw(rx, ry, inside, vals, g, opened):
            return None
        return (vals[0], vals[1], None if opened[0] else (g[0], g[1]), None if opened[1] else (g[2], g[3]))

    cdef bint _inside(self, double x, double y) noexcept:
        """Point in (or on) the polygon (crossing number), as ``footprint._inside``."""
        cdef int n = self.V.shape[0], i, j = self.V.shape[0] - 1
        cdef bint ins = False
        cdef double xi, yi, xj, yj, xc
        for i in range(n):
            xi = self.V[i, 0]
            yi = self.V[i, 1]
            xj = self.V[j, 0]
            yj = self.V[j, 1]
            if (yi > y) != (yj > y):
                xc = xi + (y - yi) * (xj - xi) / (yj - yi)
                if x < xc:
                    ins = not ins
                elif x == xc:
                    return True
            j = i
        return ins

    cdef int _cons(self, double rx, double ry, double a0, double a1, double* h, double* gh, bint* hg) except -1:
        """The constraints ``h1, h2, h3`` of the admissible arc ``[a0, a1]`` at ``r`` with their gradients
        (``hg``: known), as ``footprint._LP.at`` and ``_Probe.constraints``; 0 where there is no COR."""
        cdef double d0 = self.cx - rx, d1 = self.cy - ry
        cdef double nd2 = d0 * d0 + d1 * d1
        cdef double vals[2]
        cdef double g[4]
        cdef bint opened[2]
        cdef double mid, lo, hi, ac, hw, gm0, gm1, glo0, glo1, ghi0, ghi1
        if nd2 <= (1e3 * self.tiny) * (1e3 * self.tiny):
            return 0
        mid = atan2(self.s * d0, -self.s * d1)
        if not self._raw(rx, ry, self._inside(rx, ry), vals, g, opened):
            return 0
        gm0 = d1 / nd2
        gm1 = -d0 / nd2
        glo0 = gm0 + g[0]
        glo1 = gm1 + g[1]
        ghi0 = gm0 + g[2]
        ghi1 = gm1 + g[3]
        lo = mid + vals[0]
        hi = mid + vals[1]
        ac = mid + _wrap_pi(0.5 * (a0 + a1) - mid)
        hw = 0.5 * (a1 - a0)
        h[0] = hi - (ac - hw)
        gh[0] = ghi0
        gh[1] = ghi1
        hg[0] = not opened[1]
        h[1] = (ac + hw) - lo
        gh[2] = -glo0
        gh[3] = -glo1
        hg[1] = not opened[0]
        h[2] = hi - lo
        gh[4] = ghi0 - glo0
        gh[5] = ghi1 - glo1
        hg[2] = not (opened[0] or opened[1])
        return 1

    cdef void _margin(self, double rx, double ry, double dx, double dy, double a0, double a1, double* m,
                      double* dm, int* kind, double* gk) except *:
        """``FootprintSketch._along`` of the constraints at ``r`` along ``d``: the margin ``m``, its
        derivative ``dm`` (NaN: unknown), the constraint's ``kind`` (0-2: h1-h3; -1: no COR) and gradient
        ``gk`` (NaN: unknown)."""
        cdef double h[3]
        cdef double gh[6]
        cdef bint hg[3]
        cdef int i, w = 0, bi = -1
        cdef double dh, tc, best_t = 0.0, best_dh = 0.0
        if not self._cons(rx, ry, a0, a1, h, gh, hg):
            m[0] = -_INF
            dm[0] = _NAN
            kind[0] = -1
            gk[0] = gk[1] = _NAN
            return
        for i in range(1, 3):
            if h[i] < h[w]:
                w = i
        if h[w] < 0.0:
            m[0] = h[w]
            kind[0] = w
            if hg[w]:
                dm[0] = gh[2 * w] * dx + gh[2 * w + 1] * dy
                gk[0] = gh[2 * w]
                gk[1] = gh[2 * w + 1]
            else:
                dm[0] = _NAN
                gk[0] = gk[1] = _NAN
            return
        for i in range(3):
            if not hg[i]:
                continue
            dh = gh[2 * i] * dx + gh[2 * i + 1] * dy
            if dh < 0.0:
                tc = h[i] / -dh
                if bi < 0 or tc < best_t:
                    bi, best_t, best_dh = i, tc, dh
        if bi < 0:
            m[0] = h[w]
            dm[0] = _NAN
            kind[0] = w
            if hg[w]:
                gk[0] = gh[2 * w]
                gk[1] = gh[2 * w + 1]
            else:
                gk[0] = gk[1] = _NAN
            return
        m[0] = h[bi]
        dm[0] = best_dh
        kind[0] = bi
        gk[0] = gh[2 * bi]
        gk[1] = gh[2 * bi + 1]

    def outermost(self, double p0x, double p0y, double dx, double dy, double a0, double a1, double t_top,
                  double t_guess, double tol, double t_bottom=0.0, double accept=0.0, int max_root=40,
                  int guard=0, double guard_y=0.0, double guard_tol=0.0, fallback=None):
        """``footprint._outermost`` on the line ``r = p0 + t d`` with the margin of the arc ``[a0, a1]``
        (``FootprintSketch._along`` of ``_constraints``), compiled: the largest member ``t`` in
        ``[t_bottom, t_top]`` from the guess. With ``guard`` (+1 or -1), a point where
        ``guard (r_y - guard_y) <= guard_tol`` has no member (the sticking line's side of the contact).
        Returns None (no member found) or ``(t_in, t_out, m_in, dm_in, kind, grad)`` with ``kind`` one
        of ``"h1", "h2", "h3"`` and ``grad`` its gradient ((2,) array, None where unknown). Where a solve
        fails (:class:`LPFailure`), ``fallback(t) -> (m, dm, (kind, grad))`` (the reference path's margin at
        that point) answers for it, or without one the error is raised."""
        cdef double t_in = 0.0, m_in = 0.0, dm_in = _NAN, t_out = 0.0
        cdef bint has_in = False, has_out = False, has_last = False
        cdef int k_in = -1, fails = 0, it
        cdef double gi0 = _NAN, gi1 = _NAN
        cdef double t = min(max(t_guess, t_bottom), t_top)
        cdef double step = max(0.02 * (t_top - t_bottom), 64 * tol)
        cdef double power = 1.0, last_t = 0.0, last_d = 0.0, dist, pred, hi, t_new
        cdef double m, dm, rx, ry
        cdef double gk[2]
        cdef int kind
        for it in range(max_root):
            rx = p0x + t * dx
            ry = p0y + t * dy
            if guard != 0 and guard * (ry - guard_y) <= guard_tol:
                m = -_INF
                dm = _NAN
                kind = -1
                gk[0] = gk[1] = _NAN
            else:
                try:
                    self._margin(rx, ry, dx, dy, a0, a1, &m, &dm, &kind, gk)
                except LPFailure:
                    if fallback is None:
                        raise
                    m, dm, kind = self._from_py(fallback(t), gk)
            if m >= 0:
                if not has_in or t > t_in:
                    if dm < 0:
                        dist = m / -dm
                        if has_last and last_d > dist > 0 and t > last_t:
                            power = min(max((t - last_t) / (last_d - dist), 0.3), 1.5)
                        has_last = True
                        last_t, last_d = t, dist
                    has_in = True
                    t_in, m_in, dm_in, k_in, gi0, gi1 = t, m, dm, kind, gk[0], gk[1]
                if t >= t_top:
                    return self._res(t_top, t_top, m, dm, kind, gk[0], gk[1])
                fails = 0
            else:
                if not has_out or t < t_out:
                    t_out = t
                    has_out = True
                if has_in:
                    fails += 1
            if has_in:
                pred = t_in + power * m_in / -dm_in if dm_in < 0 else _INF
                if has_out and t_out - t_in <= tol:
                    return self._res(t_in, t_out, m_in, dm_in, k_in, gi0, gi1)
                if pred - t_in <= max(0.5 * tol, accept) and power >= 0.9:
                    return self._res(t_in, min(max(pred, t_in + tol), t_out if has_out else _INF, t_top),
                                     m_in, dm_in, k_in, gi0, gi1)
                hi = t_out if has_out else t_top
                if fails == 0 and pred < hi:
                    t_new = max(pred - 0.25 * tol, t_in + 0.25 * tol)
                elif fails <= 1 and has_out:
                    t_new = t_in + 0.9 * (t_out - t_in)
                elif has_out:
                    t_new = 0.5 * (t_in + t_out)
                else:
                    t_new = min(t_in + step, t_top)
                    step *= 2
            else:
                # nothing proven yet: Newton inward where the margin is informative, else step inward
                if m > -_INF and m < _INF and dm < 0:
                    t_new = min(t + m / -dm - 0.25 * tol, t - 0.25 * tol)
                else:
                    t_new = t - step
                    step *= 2
                if t <= t_bottom:
                    return None
                t_new = max(t_new, t_bottom)
            t = t_new
        if not has_in:
            return None
        return self._res(t_in, t_out if has_out else t_in, m_in, dm_in, k_in, gi0, gi1)

    cdef tuple _from_py(self, got, double* gk):
        """``(m, dm, kind)`` and ``gk`` from a Python margin ``(m, dm, (kind, grad) or None)``."""
        m, dm, info = got
        gk[0] = gk[1] = _NAN
        kind = -1
        if info is not None:
            kind = ("h1", "h2", "h3").index(info[0])
            if info[1] is not None:
                gk[0] = float(info[1][0])
                gk[1] = float(info[1][1])
        return float(m), (_NAN if dm is None else float(dm)), kind

    cdef object _res(self, double t_in, double t_out, double m_in, double dm_in, int kind, double g0, double g1):
        return (t_in, t_out, m_in, None if dm_in != dm_in else dm_in, ("h1", "h2", "h3")[kind],
                None if g0 != g0 else np.array([g0, g1]))
