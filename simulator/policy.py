"""State-dependent worst-case supports ("policies") for adversarial worlds.

The bounds on a push integrate, over the course of the push, the extreme of
an instantaneous rate over *every* support distribution (the COR sketch).
A rigid part with one fixed pressure distribution meets that extreme only
where its distribution happens to be the extreme one, so fixed supports stay
below such a bound. The guarantees hold for every distribution at every
instant -- a part whose pressure distribution changes as it moves (an uneven
table) is covered too -- so an attack may choose the distribution, and the
friction inside its interval, afresh at every instant. A *policy* does that:
at each state it hands the simulator the support that, by the simulator's
own search, extremises the step's rate there.

Search (no code of :mod:`primitives`)
-------------------------------------
The candidates are the extreme distributions of the COR locus
(``cor-locus-notes.md``, "Exact reduction"): two boundary points of the
support region on a line through the CM (loads fixed by the centroid), and a
point mass at an interior point with the boundary point opposite it. For a
state ``q`` (a fence's orientation, a point pusher's collision parameter)
every candidate is simulated on a grid of its parameters and of the friction
(both ends and interior points), the best are refined by deterministic
random perturbation, and the winner is kept. States are tabulated lazily on a
fixed grid (``step`` apart) and the policy interpolates the winners'
parameters between grid points, so the support changes continuously. Each
grid point's search is seeded by its index: a table's values never depend on
the order in which trials asked for them.

Rates
-----
* fence (vertex phase, fence frame): advance per unit rotation ``1/|ω|`` at
  the lowest hull vertex, the rotation sense fixed (``max``: the push distance;
  ``min``: the least push distance); ``drift_max``/``drift_min``: the CM's velocity along the
  fence direction per unit rotation (the tangential drift);
* point pusher on a disk (sketch frame: CM at the origin, pusher along +x on
  the line ``y = a sin β``): ``dx/dβ = -a cos β / v_y`` (``sin β = (y_pusher -
  y_cm)/a``), the pusher's advance per unit collision parameter -- the
  encounter length's rate (``max``/``min``) and, against a pusher on a circle of
  radius ``ρ``, the disk is pushed inwards iff ``ρ > dx/dβ`` (herding);
* ``rotation``: ``|ω| dx/dβ``, the disk's rotation per unit collision parameter.
"""
from __future__ import annotations

import math

import numpy as np

from .quasistatic import Mode, solve_prepared
from .sampling import Region, boundary_distance

__all__ = ["support_family", "search_best", "FencePolicy", "PointPolicy", "point_rate", "cached_policy"]

_CACHE: dict = {}


def cached_policy(cls, *args, **kwargs):
    """One policy per process for the same arguments (tables are deterministic, so sharing them is exact)."""
    key = (cls.__name__,) + tuple(_key(a) for a in args) + tuple(sorted((k, _key(v)) for k, v in kwargs.items()))
    pol = _CACHE.get(key)
    if pol is None:
        if len(_CACHE) > 64:
            _CACHE.clear()
        pol = _CACHE[key] = cls(*args, **kwargs)
    return pol


def _key(v):
    if isinstance(v, np.ndarray):
        return (v.shape, v.tobytes())
    if hasattr(v, "hull"):
        return ("shape", v.hull.tobytes())
    if isinstance(v, Region):
        return ("region", v.radius, None if v.vertices is None else v.vertices.tobytes())
    if isinstance(v, (list, tuple)):
        return tuple(_key(x) for x in v)
    return v

_HALF_DEGREE = math.pi / 360
_N_PSI1, _N_R, _N_PSI2 = 96, 12, 48      # candidates: boundary pairs; point masses (radial x angular)


def support_family(reg: Region, fam, psi, r):
    """Support points (n, 3, 2) and loads (n, 3) of the extreme families, in the region's frame.

    ``fam = 0``: boundary points at angles ``psi`` and ``psi + π`` (loads by the centroid);
    ``fam = 1``: a point mass at ``r`` times the boundary distance along ``psi`` and the
    boundary point along ``psi + π``. The third point carries no load.
    """
    fam = np.asarray(fam)
    psi = np.asarray(psi, dtype=float)
    r = np.clip(np.asarray(r, dtype=float), 0.0, 1.0)
    u = np.stack([np.cos(psi), np.sin(psi)], -1)
    d1 = boundary_distance(reg, u) * (1.0 - 1e-9)
    d2 = boundary_distance(reg, -u) * (1.0 - 1e-9)
    rr = np.where(fam == 0, 1.0, r)
    w1 = (rr * d1)[:, None] * u
    w2 = -d2[:, None] * u
    n1, n2 = rr * d1, d2
    tot = np.maximum(n1 + n2, 1e-300)
    W = np.zeros((len(psi), 3, 2))
    P = np.zeros((len(psi), 3))
    W[:, 0], W[:, 1] = w1, w2
    P[:, 0], P[:, 1] = n2 / tot, n1 / tot
    P[:, 2] = np.where(n1 + n2 > 0, 0.0, 1.0)
    P[:, 0] = np.where(n1 + n2 > 0, P[:, 0], 0.0)
    return W, P


def _candidates(n1=_N_PSI1, nr=_N_R, n2=_N_PSI2):
    psi1 = np.linspace(0, 2 * math.pi, n1, endpoint=False)
    rr = np.linspace(0.05, 0.98, nr)          # (a point mass at the CM alone is degenerate)
    psi2 = np.linspace(0, 2 * math.pi, n2, endpoint=False)
    R, S = np.meshgrid(rr, psi2, indexing="ij")
    fam = np.concatenate([np.zeros(n1, int), np.ones(R.size, int)])
    psi = np.concatenate([psi1, S.ravel()])
    r = np.concatenate([np.ones(n1), R.ravel()])
    return fam, psi, r


def _mu_grid(mu_c):
    lo, hi = mu_c
    if hi <= lo:
        return np.array([lo])
    return np.unique(np.array([lo, hi, lo + 0.25 * (hi - lo), lo + 0.5 * (hi - lo), lo + 0.75 * (hi - lo)]))


def search_best(rate, states, keys, mu_c, reg, refine_rounds: int = 3, keep: int = 4, per: int = 16,
                grid=(_N_PSI1, _N_R, _N_PSI2)):
    """For each state, the extreme-family support and friction maximising ``rate``.

    Parameters
    ----------
    rate : callable ``(state_index (n,), W (n,3,2), P (n,3), mu (n,)) -> (n,)``
        The value to maximise (``nan`` or ``-inf``: inadmissible), supports in the region's frame.
    states : (m,) array
        The states (passed to ``rate`` by index).
    keys : (m,) int array
        Grid indices of the states (seed the refinement, so a state's result is its own).
    mu_c : (float, float)
    reg : Region

    Returns
    -------
    fam, psi, r, mu, value : (m,) arrays
    """
    fam0, psi0, r0 = _candidates(*grid)
    mus = _mu_grid(mu_c)
    m = len(states)
    nc = len(fam0) * len(mus)
    F = np.tile(np.repeat(fam0, len(mus)), m)
    S = np.tile(np.repeat(psi0, len(mus)), m)
    Rr = np.tile(np.repeat(r0, len(mus)), m)
    M = np.tile(np.tile(mus, len(fam0)), m)
    st = np.repeat(np.arange(m), nc)
    W, P = support_family(reg, F, S, Rr)
    val = np.asarray(rate(st, W, P, M), dtype=float)
    val = np.where(np.isfinite(val), val, -np.inf)
    V = val.reshape(m, nc)
    order = np.argsort(-V, axis=1)[:, :keep]
    rows = np.arange(m)[:, None]
    bf, bs, br, bm, bv = (F.reshape(m, nc)[rows, order], S.reshape(m, nc)[rows, order],
                          Rr.reshape(m, nc)[rows, order], M.reshape(m, nc)[rows, order], V[rows, order])
    lo, hi = mu_c
    for rd in range(refine_rounds):
        scale = 0.08 / (rd + 1)
        cf, cs, cr, cm, ci = [], [], [], [], []
        for i in range(m):
            g = np.random.default_rng(np.random.SeedSequence(int(keys[i]) + 7919 * (rd + 1)))
            pf = np.repeat(bf[i], per)
            ps = np.repeat(bs[i], per) + g.normal(0, scale, keep * per)
            pr = np.clip(np.repeat(br[i], per) + g.normal(0, scale, keep * per), 0.02, 0.995)
            pm = np.clip(np.repeat(bm[i], per) + g.normal(0, scale * max(hi - lo, 0.0), keep * per), lo, hi)
            cf.append(pf); cs.append(ps); cr.append(pr); cm.append(pm); ci.append(np.full(keep * per, i))
        cf, cs, cr, cm, ci = (np.concatenate(x) for x in (cf, cs, cr, cm, ci))
        W, P = support_family(reg, cf, cs, cr)
        v = np.asarray(rate(ci, W, P, cm), dtype=float)
        v = np.where(np.isfinite(v), v, -np.inf).reshape(m, keep * per)
        allf = np.concatenate([bf, cf.reshape(m, -1)], axis=1)
        alls = np.concatenate([bs, cs.reshape(m, -1)], axis=1)
        allr = np.concatenate([br, cr.reshape(m, -1)], axis=1)
        allm = np.concatenate([bm, cm.reshape(m, -1)], axis=1)
        allv = np.concatenate([bv, v], axis=1)
        o = np.argsort(-allv, axis=1)[:, :keep]
        bf, bs, br, bm, bv = (allf[rows, o], alls[rows, o], allr[rows, o], allm[rows, o], allv[rows, o])
    return bf[:, 0], bs[:, 0], br[:, 0], bm[:, 0], bv[:, 0]


class _LazyTable:
    """Best parameters on the grid ``q = step * i``, computed on demand in batches."""

    def __init__(self, step, solve):
        self.step = float(step)
        self.solve = solve                      # (states, keys) -> (fam, psi, r, mu, value)
        self.rows: dict[int, tuple] = {}
        self._keys = np.zeros(0, dtype=np.int64)
        self._vals = np.zeros((0, 5))

    def need(self, keys):
        u = np.unique(np.asarray(keys, dtype=np.int64))
        miss = u[~np.isin(u, self._keys)]
        if miss.size:
            out = self.solve(miss * self.step, miss)
            for j, k in enumerate(miss.tolist()):
                self.rows[k] = tuple(float(x[j]) for x in out)
            ks = np.array(sorted(self.rows), dtype=np.int64)
            self._keys = ks
            self._vals = np.array([self.rows[int(k)] for k in ks])

    def _lookup(self, keys):
        return self._vals[np.searchsorted(self._keys, keys)]

    def params(self, q):
        """Interpolated (fam, psi, r, mu) at states ``q`` (linear within a family, else the nearest)."""
        q = np.asarray(q, dtype=float)
        x = q / self.step
        k0 = np.floor(x).astype(np.int64)
        self.need(np.concatenate([k0, k0 + 1]))
        t = x - k0
        a = self._lookup(k0)
        b = self._lookup(k0 + 1)
        same = a[:, 0] == b[:, 0]
        dpsi = np.angle(np.exp(1j * (b[:, 1] - a[:, 1])))
        smooth = same & (np.abs(dpsi) < 0.5)
        near = np.where((t < 0.5)[:, None], a, b)
        fam = near[:, 0]
        psi = np.where(smooth, a[:, 1] + t * dpsi, near[:, 1])
        r = np.where(smooth, a[:, 2] + t * (b[:, 2] - a[:, 2]), near[:, 2])
        mu = np.where(smooth, a[:, 3] + t * (b[:, 3] - a[:, 3]), near[:, 3])
        return fam.astype(int), psi, r, mu

    def value(self, q):
        k = np.round(np.asarray(q) / self.step).astype(np.int64)
        self.need(k)
        return self._lookup(k)[:, 4]


def _rotate(W, th):
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    return np.stack([c * W[..., 0] - s * W[..., 1], s * W[..., 0] + c * W[..., 1]], -1)


# =========================================================================== fence
class FencePolicy:
    """Worst-case supports for a fence's vertex phases (see the module docstring).

    Parameters
    ----------
    shape : simulator.shape.PartShape
    alpha : float
        The fence's angle (fence frame, pusher along +x).
    reg : Region
        Support region in the part frame (the circumscribed disk or the footprint).
    mu_c : (float, float)
    objective : {"max", "min", "drift_max", "drift_min"}
        Maximise or minimise the advance per unit rotation, or the CM's motion along the fence
        direction ``(cos α, sin α)`` per unit rotation less the flush phase's motion over the same
        advance (the tangential drift of the whole push; the flush phases get the friction interval's
        end that makes their drift largest or smallest).
    step : float
        Grid spacing of the orientation table (radians).
    effort : int
        Scales the search (candidates per parameter and refinement rounds).
    """

    def __init__(self, shape, alpha, reg, mu_c, objective="max", step=_HALF_DEGREE, effort: int = 1):
        self.shape, self.alpha, self.reg, self.mu_c = shape, float(alpha), reg, tuple(mu_c)
        self.objective = objective
        self.effort = int(effort)
        self.nh = np.array([math.sin(alpha), -math.cos(alpha)])
        self.ah = np.array([math.cos(alpha), math.sin(alpha)])
        # flush phase: the part moves at φ = clip(π/2 − α, ±atan μ) from n̂, sin α tan φ along α̂ per unit
        # travel; the drift objectives take the friction end that makes it largest (smallest)
        up = (math.pi / 2 - self.alpha >= 0) == (objective == "drift_max")
        self.flush_mu = self.mu_c[1] if up else self.mu_c[0]
        nu = math.atan(self.flush_mu)
        self.flush_rate = math.sin(alpha) * math.tan(min(max(math.pi / 2 - self.alpha, -nu), nu))
        self.table = _LazyTable(step, self._solve)
        self.name = f"fence-{objective}"

    def _contact(self, th):
        V = _rotate(np.broadcast_to(self.shape.hull, (len(th),) + self.shape.hull.shape), th)
        w = V[..., 0] * self.nh[0] + V[..., 1] * self.nh[1]
        return V[np.arange(len(th)), np.argmin(w, axis=1)]

    def _solve(self, states, keys):
        th_s = np.asarray(states, dtype=float)
        c_s = self._contact(th_s)
        # the rotation sense at each state from a symmetric reference support (the same for every candidate)
        Wref, Pref = support_family(self.reg, np.zeros(1, int), np.zeros(1), np.ones(1))
        n = len(th_s)
        ref = solve_prepared(_rotate(np.repeat(Wref, n, 0), th_s), np.repeat(Pref, n, 0), c_s,
                             np.tile(self.nh, (n, 1)), np.tile([1.0, 0.0], (n, 1)), np.full(n, self.mu_c[0]))
        sense = np.sign(ref.twist[:, 2])

        def rate(si, W, P, mu):
            th = th_s[si]
            m = solve_prepared(_rotate(W, th), P, c_s[si], np.tile(self.nh, (len(si), 1)),
                               np.tile([1.0, 0.0], (len(si), 1)), mu)
            om = m.twist[:, 2]
            ok = m.converged & (np.sign(om) == sense[si]) & (np.abs(om) > 1e-12)
            with np.errstate(divide="ignore", invalid="ignore"):
                if self.objective in ("drift_max", "drift_min"):
                    # the CM's motion along the fence direction per unit rotation (its integral over the
                    # rotation, fixed by the geometry, is the drift of the vertex phases), less the flush
                    # phase's drift over the same advance (the flush phase gets what the vertex phases
                    # leave of the travel)
                    v = (m.twist[:, :2] @ self.ah - self.flush_rate) / np.abs(om)
                    v = v if self.objective == "drift_max" else -v
                else:
                    v = 1.0 / np.abs(om) if self.objective == "max" else np.abs(om)
            return np.where(ok, v, -np.inf)

        e = self.effort
        return search_best(rate, th_s, keys, self.mu_c, self.reg, refine_rounds=3 * e, keep=4 * e,
                           grid=(96 * e, 12 * e, 48 * e))

    def __call__(self, idx, X, th, c, nrm):
        th = np.asarray(th, dtype=float)
        fam, psi, r, mu = self.table.params(np.mod(th, 2 * math.pi))
        W, P = support_family(self.reg, fam, psi, r)
        return _rotate(W, th), P, mu

    def mu_at(self, th):
        if self.objective in ("drift_max", "drift_min"):
            # flush: the part slides along the fence at tan φ per unit normal advance: an interval end
            return np.full(np.shape(th), self.flush_mu)
        return self.table.params(np.mod(np.asarray(th, dtype=float), 2 * math.pi))[3]


# =========================================================================== point pusher on a disk
def point_rate(W, P, mu, beta, a, kind="max"):
    """``dx/dβ`` (or the rotation per unit ``β``) of disks in the sketch frame at collision parameters ``beta``."""
    n = len(beta)
    c = a * np.stack([-np.cos(beta), np.sin(beta)], -1)
    m = solve_prepared(W, P, c, -c / a, np.tile([1.0, 0.0], (n, 1)), mu)
    vy = m.twist[:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        dxdb = -a * np.cos(beta) / vy
    ok = m.converged & (vy < 0) & (m.mode != Mode.SEPARATE)
    if kind == "rotation":
        with np.errstate(invalid="ignore"):
            return np.where(ok, np.abs(m.twist[:, 2]) * dxdb, np.nan)
    return np.where(ok, dxdb, np.nan)


class PointPolicy:
    """Worst-case supports for a point pusher on a disk, by the collision parameter β.

    ``objective``: ``"max"``/``"min"`` of ``dx/dβ`` (the encounter's length; herding's critical radius) or
    ``"rotation_max"``/``"rotation_min"`` of the rotation per unit β. Supports are placed in the sketch
    frame of the current contact (mirrored when the contact lies right of the pusher's motion).
    """

    def __init__(self, radius, mu_c, objective="max", step=_HALF_DEGREE, effort: int = 1):
        from .sampling import region

        self.effort = int(effort)
        self.a = float(radius)
        self.reg = region(self.a)
        self.mu_c = tuple(mu_c)
        self.objective = objective
        self.table = _LazyTable(step, self._solve)
        self.name = f"point-{objective}"

    def mu_at(self, th):  # pragma: no cover - a point pusher has no flush phase
        return np.full(np.shape(th), self.mu_c[1])

    def _solve(self, states, keys):
        beta = np.clip(np.asarray(states, dtype=float), 1e-6, math.pi / 2 - 1e-9)
        kind = "rotation" if self.objective.startswith("rotation") else "max"
        sign = -1.0 if self.objective.endswith("min") else 1.0

        def rate(si, W, P, mu):
            return sign * point_rate(W, P, mu, beta[si], self.a, kind)

        e = self.effort
        fam, psi, r, mu, v = search_best(rate, beta, keys, self.mu_c, self.reg, refine_rounds=4 * e, keep=4 * e,
                                         grid=(64 * e, 8 * e, 32 * e))
        return fam, psi, r, mu, sign * v

    def beta_of(self, c, u):
        """Collision parameter and side of contacts ``c`` (relative to the CM) for pusher directions ``u``."""
        cr = u[:, 0] * c[:, 1] - u[:, 1] * c[:, 0]
        side = np.where(cr >= 0, 1.0, -1.0)
        beta = np.arcsin(np.clip(np.abs(cr) / self.a, 0.0, 1.0))
        return beta, side

    def supports(self, c, u):
        """World-aligned supports, loads and frictions for contacts ``c`` and pusher directions ``u``."""
        beta, side = self.beta_of(c, u)
        fam, psi, r, mu = self.table.params(np.clip(beta, 0.0, math.pi / 2))
        W, P = support_family(self.reg, fam, psi, r)
        W = W.copy()
        W[..., 1] *= side[:, None]                     # mirror into the contact's side
        ang = np.arctan2(u[:, 1], u[:, 0])
        return _rotate(W, ang), P, mu

    def __call__(self, idx, X, th, c, nrm, u):
        return self.supports(c, u)
