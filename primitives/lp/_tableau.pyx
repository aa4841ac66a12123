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

from libc.math cimport fabs, hypot, atan, atan2, cos, sin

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

CONSTANTS = {"PIV_TOL": PIV_TOL, "PIV_REL": PIV_REL, "REFACTOR": REFACTOR, "FEAS_TOL": FEAS_TOL,
             "RES_TOL": RES_TOL, "MAX_IT": MAX_IT, "STALL_REL": STALL_REL,
             "FAN": [FAN[i] for i in range(N_FAN)]}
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


cdef class Tableau:
    """Revised simplex over ``[artificials | b+ | b- | friction | pool]`` (see the module docstring)."""

    cdef object A_np, U_np, fr_np
    cdef double[:, ::1] A
    cdef double[:, ::1] U
    cdef unsigned char[::1] isfr
    cdef double[:, ::1] Binv
    cdef double[::1] rhs, cost, beq, red, work
    cdef Py_ssize_t[::1] basis
    cdef double[:, ::1] W
    cdef public int n, n0, cap, pivots, i_w0
    cdef public bint infeasible
    cdef bint inside, phase1_needed
    cdef double cx, cy, rx, ry, s, scale
    cdef dict hint_cols

    def __init__(self, c, r, int s, w, bint inside, warm=None, sides=(-1, 1), int extra=16 * N_FAN):
        """``extra``: room for generated friction columns before the arrays grow (tests shrink it)."""
        from .columns import assemble  # the reference's LP, column for column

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
        self.scale = max(1.0, float(np.max(np.abs(W))) if len(W) else 1.0, abs(r[0]), abs(r[1]))
        self.pivots = 0
        self.phase1_needed = True
        self.basis = np.arange(5, dtype=np.intp)
        if len(self.hint_cols.get(sides[0], range(6))) <= 5:
            if self._try_basis(self.hint_cols[sides[0]], sides[0], True):
                self.phase1_needed = False
        if self.phase1_needed:
            self.Binv = np.diag(D)
            for i in range(5):
                self.rhs[i] = abs(beq[i])
            self.basis = np.arange(5, dtype=np.intp)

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
        cand = self.hint_cols.get(side)
        if cand is None or len(cand) > 5:
            return False
        return self._try_basis(cand, side, True)

    cdef bint _try_basis(self, list cand, int which, bint repair) except *:
        cdef double B[5][5]
        cdef double Bi[5][5]
        cdef Py_ssize_t bas[5]
        cdef int i, j, m = len(cand)
        cdef double rmax, rsum, imax, tol, v
        cdef double xb[5]
        cdef bint feas = True
        for i in range(m):
            bas[i] = cand[i]
        j = m
        for i in range(5):
            if j >= 5:
                break
            if i not in cand:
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
        saved_B = np.asarray(self.Binv).copy()
        saved_r = np.asarray(self.rhs).copy()
        saved_b = np.asarray(self.basis).copy()
        saved_p = self.pivots
        for i in range(5):
            for j in range(5):
                self.Binv[i, j] = Bi[i][j]
            self.rhs[i] = xb[i]
            self.basis[i] = bas[i]
        if self._dual(which, 5):
            return True
        for i in range(5):
            for j in range(5):
                self.Binv[i, j] = saved_B[i, j]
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
        cdef double ymax, thr, dq, g0, g1, ng, rf, th0, ux, uy, ptol, tmax, bnow, gain, v
        cdef bint gen, b5, b6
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
            if self.inside:
                g0 = y[2] + y[4] * (-ry)
                g1 = y[3] + y[4] * rx
                ng = hypot(g0, g1)
                rf = -(y[0] * rx + y[1] * ry) - ng
                if rf < thr and ng > 0 and dq >= thr:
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
                    if 0.0 < gain < STALL_REL * max(1.0, fabs(hist_b[nh - 1])):
                        return OPTIMAL
        raise LPFailure("iteration limit")

    def feasible(self):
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

    def solve(self, int which, dr=None):
        cdef int st = self._run(2, which)
        cdef Py_ssize_t n = self.n, j
        cdef int i, k
        cdef double B[5][5]
        cdef double Bi[5][5]
        cdef double bq[5]
        cdef double xb[5]
        cdef double err = 0.0, v, bval
        cdef double[::1] x
        for i in range(5):
            bq[i] = self.beq[i]
            for k in range(5):
                B[i][k] = self.A[i, self.basis[k]]
        if not _inv5(&B[0][0], &Bi[0][0]):
            raise LPFailure("singular final basis")
        for i in range(5):
            v = 0.0
            for k in range(5):
                v += Bi[i][k] * bq[k]
            xb[i] = v
        for k in range(5):
            if xb[k] < -FEAS_TOL * self.scale:
                raise LPFailure("final basis infeasible")
        x_np = np.zeros(n)
        x = x_np
        for k in range(5):
            x[self.basis[k]] = xb[k] if xb[k] > 0.0 else 0.0
        # verify the primal solution (the only thing a caller relies on)
        for i in range(5):
            v = -self.beq[i]
            for k in range(5):
                j = self.basis[k]
                if j >= 5:
                    v += self.A[i, j] * x[j]
            err = max(err, fabs(v))
        if not (err <= RES_TOL * self.scale):
            raise LPFailure(f"residual {err:.3g}")
        bval = x[5] - x[6]
        basis = np.asarray(self.basis)
        isb = (basis >= self.i_w0) & (basis < self.n0)
        fr = np.asarray(self.isfr)
        info = {"w": np.asarray(self.W)[basis[isb] - self.i_w0],
                "u": np.asarray(self.U)[basis[fr[basis] == 1]].reshape(-1, 2).copy(),
                "neg": bval < 0, "b": bval, "pivots": self.pivots, "x": x_np}
        if st == UNBOUNDED:
            return which * math.pi / 2, info
        if dr is not None:
            info["deriv"] = self._derivative(which, x, bval, float(dr[0]), float(dr[1]))
        return atan(bval), info

    cdef double _derivative(self, int which, double[::1] x, double b, double drx, double dry):
        """``d atan(b*) / dt`` for ``r(t) = r + t dr`` by the envelope theorem (see the reference)."""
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
            xj = x[j]
            if j < 7 or xj <= 0.0:
                continue
            if self.isfr[j]:
                u0 = self.U[j, 0]
                u1 = self.U[j, 1]
                dAx[0] += xj * drx
                dAx[1] += xj * dry
                dAx[4] += xj * (drx * u1 - dry * u0)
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

