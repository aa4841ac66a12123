"""The five-row revised simplex of :mod:`primitives.lp.small`, in Python.

This is the reference implementation: :mod:`primitives.lp._tableau` is its
compiled port (same pivots, same tolerances), and every test of the small LP
runs on both. It is also the fallback when the extension is not built.
"""
from __future__ import annotations

import math

import numpy as np

from .columns import (
    _EDGE_FAN,
    _EDGE_MULTI,
    _EDGE_STALL_RC,
    _EDGE_STALL_REL,
    _FAN,
    _FEAS_TOL,
    _MAX_IT,
    _PIV_REL,
    _PIV_TOL,
    _REFACTOR,
    _RES_TOL,
    _STALL_REL,
    SmallLPFailure,
    _cols_boundary,
    _cols_friction,
    _dunit_perp,
    assemble,
    price_edges,
)

__all__ = ["Tableau"]


class Tableau:
    """Revised simplex over the columns ``[artificials | b+ | b- | friction | pool]`` of the force-interval
    LP, with the explicit 5x5 basis inverse ``Binv`` (pricing is one 5 x N product per pivot)."""

    def __init__(self, c, r, s, w, inside, warm=None, sides=(-1, 1), edges=None):
        """``edges``: the support polygon's vertices ((n, 2), counter-clockwise) for exact boundary
        pricing (:func:`primitives.lp.columns.price_edges`); None prices the pool only."""
        c, r = np.asarray(c, dtype=float), np.asarray(r, dtype=float)
        A, beq, D, W, U0, hint_cols = assemble(c, r, s, w, inside, warm, sides)
        n_fr0 = len(U0)
        self.hint_cols = hint_cols  # side -> (b column, friction indices, boundary indices) of its warm columns
        n0 = A.shape[1]
        cap = n0 + 160
        self.A = np.empty((5, cap))
        self.A[:, :n0] = A
        self.Binv = np.diag(D)
        self.rhs = np.empty(5)
        self.cost = np.zeros(cap)
        self.n = self.n0 = n0
        self.cap = cap
        self.D, self.beq, self.r, self.inside = D, beq, r, inside
        self.c, self.s = c, s
        self.pr = np.array([-r[1], r[0]])
        self.W = W
        self.fr = {7 + k: U0[k] for k in range(n_fr0)}
        self.gw = {}                 # generated boundary columns: index -> point
        self.V = None if edges is None else np.asarray(edges, dtype=float).reshape(-1, 2)
        self.i_w0 = 7 + n_fr0
        self.scale = max(1.0, float(np.max(np.abs(W))) if len(W) else 1.0, abs(r[0]), abs(r[1]))
        self.pivots = 0
        self.phase1_needed = True
        self.basis = np.arange(5)
        if len(self.hint_cols.get(sides[0], range(6))) <= 5:
            if self._try_basis(self.hint_cols[sides[0]], sides[0]):
                self.phase1_needed = False
        if self.phase1_needed:
            self.Binv = np.diag(D)
            self.rhs[:] = np.abs(beq)
            self.basis = np.arange(5)

    def _grow(self):
        cap = self.cap + 256
        A = np.empty((5, cap))
        A[:, :self.n] = self.A[:, :self.n]
        self.A = A
        cost = np.zeros(cap)
        cost[:self.n] = self.cost[:self.n]
        self.cost = cost
        self.cap = cap

    def warm_basis(self, side) -> bool:
        """Switch to the warm basis of ``side`` if it is primal feasible here (or repaired by dual pivots)."""
        cand = self.hint_cols.get(side)
        if cand is None or len(cand) > 5:
            return False
        return self._try_basis(cand, side)

    def _try_basis(self, cand, which=None) -> bool:
        """Make ``cand`` (padded with artificials) the basis if it is nonsingular and primal feasible
        here; with ``which``, a primal-infeasible basis is repaired by dual simplex pivots (the
        previous optimum at a nearby ``r`` is nearly dual feasible). On failure the state is kept."""
        A = self.A
        bas = np.array(list(cand) + [k for k in range(5) if k not in cand][: 5 - len(cand)])
        B = A[:, bas]
        try:
            Binv = np.linalg.inv(B)
        except np.linalg.LinAlgError:
            return False
        # condition number in the infinity norm (cheap; the final solve re-checks the residual anyway)
        if not np.abs(B).sum(axis=1).max() * np.abs(Binv).sum(axis=1).max() < 1e10:
            return False
        xb = Binv @ self.beq
        tol = _FEAS_TOL * self.scale
        art = bas < 5
        if np.any(np.abs(xb[art]) > tol):
            return False
        if np.all(xb >= -tol):
            self.Binv = Binv
            self.rhs[:] = np.maximum(xb, 0.0)
            self.basis = bas
            return True
        if which is None:
            return False
        saved = (self.Binv, self.rhs.copy(), self.basis, self.pivots)
        self.Binv = Binv
        self.rhs[:] = xb
        self.basis = bas
        if self._dual(which):
            return True
        self.Binv, r0, self.basis, self.pivots = saved
        self.rhs[:] = r0
        return False

    def _reduced(self, xb):
        """The final basis's solution on its loaded columns alone (``xb > FEAS_TOL``, least squares by
        the normal equations), or None unless it is non-negative and solves the equalities to
        ``RES_TOL`` (a degenerate basis whose exact solution ``xb`` is slightly negative)."""
        tol = _FEAS_TOL * self.scale
        keep = xb > tol
        if not np.any(keep):
            return None
        Bk = self.A[:, self.basis[keep]]
        try:
            M = Bk.T @ Bk
            xk = np.linalg.solve(M, Bk.T @ self.beq)
            for _ in range(2):  # iterative refinement (the normal equations square the condition)
                xk = xk + np.linalg.solve(M, Bk.T @ (self.beq - Bk @ xk))
        except np.linalg.LinAlgError:
            return None
        if np.any(xk < -tol):
            return None
        xk = np.maximum(xk, 0.0)
        if not float(np.max(np.abs(Bk @ xk - self.beq))) <= _RES_TOL * self.scale:
            return None
        out = np.zeros(5)
        out[keep] = xk
        return out

    def _refactor(self, clip=True):
        """Recompute the inverse from the basis columns (limits the growth of rounding errors); a basis the
        pivots made singular is a failure of this solve (:class:`SmallLPFailure`), as a singular final basis is."""
        try:
            self.Binv = np.linalg.inv(self.A[:, self.basis])
        except np.linalg.LinAlgError:
            raise SmallLPFailure("singular basis at refactorisation") from None
        xb = self.Binv @ self.beq
        self.rhs[:] = np.maximum(xb, 0.0) if clip else xb

    def _pivot(self, p, col):
        """Replace the basic variable of row ``p`` by the column whose ``Binv a`` is ``col``."""
        Binv, rhs = self.Binv, self.rhs
        piv = col[p]
        rowp = Binv[p] / piv
        rp = rhs[p] / piv
        colq = col.copy()
        colq[p] = 0.0
        Binv -= colq[:, None] * rowp[None, :]
        Binv[p] = rowp
        rhs -= colq * rp
        rhs[p] = rp
        self.pivots += 1

    def _check_ray(self, q, col, which):
        """An unbounded ray must be a real one: ``A d = 0``, ``d >= 0``, ``which * b`` increasing."""
        n = self.n
        dvec = np.zeros(n)
        dvec[q] = 1.0
        dvec[self.basis] -= col
        dvec[np.abs(dvec) < 1e-14] = 0.0
        res = float(np.max(np.abs(self.A[:, 5:n] @ dvec[5:n])))
        ok = res <= _RES_TOL * max(1.0, float(np.max(np.abs(dvec)))) and not np.any(dvec[5:n] < 0) \
            and np.all(dvec[:5] == 0.0) and which * (dvec[5] - dvec[6]) > 0
        if not ok:
            raise SmallLPFailure("unverified unbounded ray")

    def _dual(self, which, max_it: int = 5) -> bool:
        """Dual simplex pivots (phase-2 costs, artificials barred) until the basis is primal feasible;
        False when that fails within ``max_it`` pivots or the row test finds no entering column."""
        rhs, cost, A = self.rhs, self.cost, self.A
        cost[:] = 0.0
        cost[5] = -which
        cost[6] = which
        tol = _FEAS_TOL * self.scale
        n = self.n
        for it in range(max_it + 1):
            p = int(np.argmin(rhs))
            if rhs[p] >= -tol:
                np.maximum(rhs, 0.0, out=rhs)
                return True
            if it == max_it:
                return False
            basis = self.basis
            y = cost[basis] @ self.Binv
            row = self.Binv[p] @ A[:, :n]
            red = cost[:n] - y @ A[:, :n]
            cand = row < -_PIV_TOL
            cand[:5] = False
            bl = basis.tolist()
            if 5 in bl:
                cand[6] = False
            if 6 in bl:
                cand[5] = False
            idx = np.nonzero(cand)[0]
            if not len(idx):
                return False
            dn = np.maximum(red[idx], 0.0)
            ar = -row[idx]
            ok = ar > _PIV_REL * float(np.max(ar))
            idx, dn, ar = idx[ok], dn[ok], ar[ok]
            # Harris: the largest pivot among the near-minimal ratios
            tmax = float(np.min((dn + 1e-12) / ar))
            near = dn <= tmax * ar
            q = int(idx[int(np.argmax(np.where(near, ar, -np.inf)))])
            self._pivot(p, self.Binv @ A[:, q])
            basis[p] = q
            if self.pivots % _REFACTOR == 0:
                self._refactor(clip=False)
        return False

    def _run(self, phase, which):
        A, rhs, basis, cost = self.A, self.rhs, self.basis, self.cost
        cost[:] = 0.0
        if phase == 1:
            cost[:5] = 1.0
        else:
            cost[5] = -which
            cost[6] = which
        hist = []
        ftol = _FEAS_TOL * self.scale
        for _ in range(_MAX_IT):
            n = self.n
            bl = basis.tolist()
            y = cost[basis] @ self.Binv
            red = cost[:n] - y @ A[:, :n]
            if phase == 2:
                red[:5] = 0.0
            # b = x5 - x6: the partner of a basic half never enters (the basis would be singular)
            if 5 in bl:
                red[6] = 0.0
            if 6 in bl:
                red[5] = 0.0
            y0, y1, y2, y3, y4 = y.tolist()
            ymax = max(1.0, abs(y0), abs(y1), abs(y2), abs(y3), abs(y4))
            thr = -1e-9 * ymax
            q = int(red.argmin())
            dq = float(red[q])
            gen = False
            if dq >= thr:
                got = self._generate(y, bl, thr)
                if got is None:
                    return "optimal"
                if got is not False:
                    q, dq = got
                    A, cost = self.A, self.cost
                    n = self.n
                    gen = True
            if dq >= thr:
                return "optimal"
            col = self.Binv @ A[:, q]
            cl = col.tolist()
            rl = rhs.tolist()
            ptol = _PIV_REL * max(1.0, max(abs(v) for v in cl))
            # a basic artificial (phase 2, at zero) leaves at its first nonzero entry
            p = -1
            if phase == 2:
                for k in range(5):
                    if bl[k] < 5 and abs(cl[k]) > ptol:
                        p = k
                        break
            if p < 0:
                # Harris' two-pass ratio test: the largest pivot among the near-minimal ratios
                ok = [k for k in range(5) if cl[k] > ptol and (phase == 1 or bl[k] >= 5)]
                if not ok:
                    self._check_ray(q, col, which)
                    return "unbounded"
                tmax = min((rl[k] + ftol) / cl[k] for k in ok)
                cand = [k for k in ok if rl[k] <= tmax * cl[k]]
                if not cand:
                    raise SmallLPFailure("no pivot row (non-finite column)")
                p = max(cand, key=lambda k: cl[k])
            self._pivot(p, col)
            np.maximum(rhs, 0.0, out=rhs)
            basis[p] = q
            if self.pivots % _REFACTOR == 0:
                self._refactor()
            if phase == 2:
                # the tail (friction cutting planes on the circle, neighbouring pool samples) converges
                # linearly, about 2x per pivot: stop when the last three pivots, one of them a generated
                # friction column, moved b by less than _STALL_REL relative (the rule of the column
                # generation's _CG_STALL; stopping early only narrows the interval: inward)
                bl = basis.tolist()
                bnow = (rhs[bl.index(5)] if 5 in bl else 0.0) - (rhs[bl.index(6)] if 6 in bl else 0.0)
                hist.append((float(bnow), gen))
                if len(hist) >= 4 and (hist[-1][1] or hist[-2][1] or hist[-3][1]):
                    gain = which * (hist[-1][0] - hist[-4][0])
                    stall = _STALL_REL if self.V is None else _EDGE_STALL_REL
                    # with exact boundary pricing a small gain can be a degenerate step, not the tail:
                    # the stall counts only once the entering reduced cost is small as well
                    tail = self.V is None or dq > -_EDGE_STALL_RC * ymax
                    if 0.0 < gain < stall * max(1.0, abs(hist[-1][0])) and tail:
                        return "optimal"
        raise SmallLPFailure("iteration limit")

    def _generate(self, y, bl, thr):
        """No pool column prices out: the exact best COR-mass friction direction or boundary point enters
        with a fan around it (a round of cutting planes). Returns its ``(column, reduced cost)``, False
        when nothing prices out, None when the only candidates are at the COR (optimal)."""
        r, pr = self.r, self.pr
        y0, y1, y2, y3, y4 = y.tolist()
        rf = rb = math.inf
        if self.inside:
            g0 = y2 + y4 * pr[0]
            g1 = y3 + y4 * pr[1]
            ng = math.hypot(g0, g1)
            if ng > 0:
                rf = -(y0 * r[0] + y1 * r[1]) - ng
        if self.V is not None:
            hb = [self.gw[j] if j in self.gw else self.W[j - self.i_w0] for j in bl
                  if j in self.gw or self.i_w0 <= j < self.n0]
            rb, wb, cb, fan = price_edges(y, r, self.s, self.V, hb)
        if not min(rf, rb) < thr:
            return False
        n = self.n
        if n + len(_FAN) + len(_EDGE_FAN) + _EDGE_MULTI > self.cap:
            self._grow()
        A = self.A
        if rf <= rb:
            th = math.atan2(g1, g0) + _FAN
            U = np.column_stack([np.cos(th), np.sin(th)])
            k = len(U)
            A[:, n:n + k] = _cols_friction(r, U)
            for j in range(k):
                self.fr[n + j] = U[j]
            self.n = n + k
            return n, rf
        # never a point at the COR (its column is undefined)
        tiny = 1e-12 * max(1.0, abs(float(r[0])), abs(float(r[1])))
        best = wb[cb < thr]
        best = best[np.hypot(best[:, 0] - r[0], best[:, 1] - r[1]) > tiny]
        if not len(best):
            return None
        fan = fan[np.hypot(fan[:, 0] - r[0], fan[:, 1] - r[1]) > tiny]
        Wn = np.vstack([best, fan])
        k = len(Wn)
        A[:, n:n + k] = _cols_boundary(Wn, r, self.s)
        for j in range(k):
            self.gw[n + j] = Wn[j]
        self.n = n + k
        return n, rb

    def feasible(self) -> bool:
        if self.phase1_needed:
            st = self._run(1, 0)
            if st != "optimal":  # pragma: no cover - phase 1 is bounded below by 0
                raise SmallLPFailure("phase 1 " + st)
            self.phase1_needed = False
            self.infeasible = float(np.sum(self.rhs[self.basis < 5])) > 1e-10 * self.scale
        else:
            self.infeasible = False
        return not self.infeasible

    def solve(self, which, dr=None):
        st = self._run(2, which)
        n, basis = self.n, self.basis
        # final values from the basis columns themselves (not the updated tableau)
        try:
            xb = np.linalg.solve(self.A[:, basis], self.beq)
        except np.linalg.LinAlgError:
            raise SmallLPFailure("singular final basis") from None
        if np.any(xb < -_FEAS_TOL * self.scale):
            # with exact boundary pricing the optimum can be degenerate and ill-conditioned (a support
            # point and its fan neighbours at zero load): the basic columns that carry load alone
            xb = self._reduced(xb) if self.V is not None else None
            if xb is None:
                raise SmallLPFailure("final basis infeasible")
        x = np.zeros(n)
        x[basis] = np.maximum(xb, 0.0)
        # verify the primal solution (the only thing a caller relies on)
        res = self.A[:, 5:n] @ x[5:n] - self.beq
        err = float(np.max(np.abs(res)))
        if not (err <= _RES_TOL * self.scale) or np.any(x[5:n] < 0):
            raise SmallLPFailure(f"residual {err:.3g}")
        bval = float(x[5] - x[6])
        isb = (basis >= self.i_w0) & (basis < self.n0)
        wsup = [self.W[j - self.i_w0] for j in basis[isb]] + [self.gw[j] for j in basis if j in self.gw]
        info = {"w": np.array(wsup, dtype=float).reshape(-1, 2),
                "u": np.array([self.fr[j] for j in basis if j in self.fr]).reshape(-1, 2),
                "neg": bval < 0, "b": bval, "pivots": self.pivots, "x": x}
        if st == "unbounded":
            return which * math.pi / 2, info
        if isinstance(dr, str) and dr == "grad":
            info["grad"] = (self._derivative(which, x, bval, np.array([1.0, 0.0])),
                            self._derivative(which, x, bval, np.array([0.0, 1.0])))
        elif dr is not None:
            info["deriv"] = self._derivative(which, x, bval, np.asarray(dr, dtype=float))
        return math.atan(bval), info

    def _derivative(self, which, x, b, dr) -> float:
        """``d atan(b*) / dt`` for ``r(t) = r + t dr`` by the envelope theorem: ``dz = y . (d beq - dA x)``
        with the optimal duals ``y`` and the basic columns held (``z = -which b``)."""
        c, r, s = self.c, self.r, self.s
        y = self.cost[self.basis] @ self.Binv
        d = c - r
        de1 = s * _dunit_perp(d, -dr)
        de2 = np.array([-de1[1], de1[0]])
        dbeq = np.array([0.0, 0.0, de1[0], de1[1], c[0] * de1[1] - c[1] * de1[0]])
        dAx = -b * np.array([0.0, 0.0, de2[0], de2[1], c[0] * de2[1] - c[1] * de2[0]])
        for j in self.basis:
            xj = x[j]
            if j < 7 or xj <= 0.0:
                continue
            if j in self.fr:
                u = self.fr[j]
                dAx += xj * np.array([dr[0], dr[1], 0.0, 0.0, dr[0] * u[1] - dr[1] * u[0]])
            else:
                wj = self.gw[j] if j in self.gw else self.W[j - self.i_w0]
                dv = s * _dunit_perp(wj - r, -dr)
                dAx += xj * np.array([0.0, 0.0, dv[0], dv[1], wj[0] * dv[1] - wj[1] * dv[0]])
        dz = float(y @ (dbeq - dAx))
        return -which * dz / (1.0 + b * b)
