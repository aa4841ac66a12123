"""A whole fence push: a finite fence advancing its full travel, through every contact change.

Frames and the fence
--------------------
Everything is in the **fence frame**: the fence moves along +x at unit speed
(the independent variable ``s`` is its advance), its front edge makes the
angle ``α`` with the motion, ``n̂ = (sin α, −cos α)`` is the front line's
normal pointing into the parts and ``α̂ = (cos α, sin α)`` runs along it. At
advance ``s`` the front edge is the segment of the line ``n̂·p = h0 + s sin α``
with tangential coordinates ``α̂·p`` in ``[t_lo + s cos α, t_hi + s cos α]``
(``t_lo = -inf``, ``t_hi = inf`` for an unbounded line). *Fence-attached*
coordinates of a point ``p`` are ``u = α̂·p − s cos α`` (along the front
edge, fixed to the fence) and ``w = n̂·p − s sin α − h0`` (ahead of it).

Contact phases (quasi-static, one support distribution and friction per world)
-------------------------------------------------------------------------------
* **free** -- no contact; the part rests. The first contact of the moving
  segment with the part is computed exactly (a hull vertex meeting the front
  edge, or an end of the fence meeting a hull edge).
* **vertex** -- a hull vertex on the front edge: the instantaneous motion is
  :func:`simulator.quasistatic.solve_motion` with the contact normal ``n̂``
  and the pusher velocity ``x̂``; integrated (:mod:`simulator.ode`) until a
  neighbouring vertex comes down to the line (an edge flush), the contact
  vertex reaches an end of the fence, or the travel ends.
* **flush** -- a hull edge on the line. The part translates with the fence iff
  the translation is consistent: a translating part's table friction is
  ``−μ_s v̂`` through the CM (the support's centroid), so the fence's force is
  along ``v̂`` through the CM, inside the friction cone (stick when the motion
  ``x̂`` is inside it, else on the cone's edge at ``φ = clip(π/2 − α, −ν, ν)``
  from ``n̂``, with ``v·n̂ = sin α``), and its line must meet the contact
  segment (the edge's part on the fence). Otherwise the part rotates off the
  edge about the contact segment's end nearest that line (a vertex: rolling
  over onto the next vertex; a fence end: sliding off), and the rotation sense
  must lift the rest of the edge -- checked against the instantaneous solve.
  A stable translation lasts until the travel ends or an end of the fence
  passes the force line (then the part tips over that end).
* **end** -- an end of the fence on the interior of a hull edge: a point
  pusher with the edge's inward normal, integrated until the contact reaches a
  vertex, the edge comes flush, or the end stops pushing (separation: the
  part rests and the fence moves on).
* **corner** -- an end of the fence at a hull vertex: every continuation
  (vertex on the front edge, end on either adjacent edge, separation) is
  probed over a short advance; the unique one that closes no penetration and
  keeps its contact is taken.

Disks have the phases free, vertex (the rim on the front edge), end (a fence
end on the rim) and corner (the rim at a fence end).

What is not modelled, and reported as *not verified* with the reason: a
fence end inside a concavity of a non-convex part (beneath a hull edge that
bridges it), both fence ends touching the part, a corner with no unique
continuation, an instantaneous solve that does not converge, and more than
``max_phases`` contact changes.

Numbers reported
----------------
``push_distance`` is the advance from first contact to the start of the final
stable flush translation (``nan`` when the push does not end flush);
``contact_span`` the range of ``u`` (fence-attached) over which the part
touched the fence, i.e. the part of the fence that was used; ``slid_off``
whether the contact ever reached an end of the fence.

Only :mod:`simulator.quasistatic`, :mod:`simulator.ode` and
:mod:`simulator.shape` are used; nothing of :mod:`primitives` mechanics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import ode
from .ode import _GW, _KW, _KX
from .quasistatic import check_world, solve_prepared
from .shape import PartShape, part_shape

__all__ = ["FenceSpec", "FencePushRun", "simulate_fence_push", "STATUS_OK", "STATUS_NOT_VERIFIED"]

STATUS_OK = 0
STATUS_NOT_VERIFIED = 1

FREE, VERT, FLUSH, END, CORNER, DONE, FAIL = range(7)
_MODE_NAMES = ("free", "vertex", "flush", "end", "corner", "done", "fail")

R_CONCAVE = "a fence end lies beneath a hull edge bridging a concavity of the part (not modelled)"
R_TWO_ENDS = "both ends of the fence touch the part (not modelled)"
R_CORNER = "a fence end at a vertex of the part has no unique quasi-static continuation"
R_CORNER_NONE = "a fence end at a vertex of the part has no consistent quasi-static continuation"
R_FLUSH = "a flush edge has no consistent quasi-static motion (neither translation nor rotation off it)"
R_SOLVE = "the instantaneous quasi-static motion did not converge"
R_STEPS = "the integration step limit was reached"
R_PHASES = "too many contact changes"
R_OVERLAP = "the part overlaps the fence at the start of the push"


@dataclass(frozen=True)
class FenceSpec:
    """A straight fence in its own frame (see the module docstring).

    Attributes
    ----------
    angle : float
        ``α`` in ``(0, π)``, radians.
    h0 : float
        Front line offset ``n̂·p`` at the start.
    t_lo, t_hi : float
        Tangential extent of the front edge at the start (``±inf``: unbounded).
    travel : float
        Advance of the fence (>= 0).
    """

    angle: float
    h0: float
    t_lo: float
    t_hi: float
    travel: float

    def __post_init__(self):
        from primitives.errors import InputError

        if not (0.0 < float(self.angle) < math.pi):
            raise InputError("fence.angle", f"must lie in (0, pi), got {self.angle}")
        for name in ("h0", "travel"):
            if not math.isfinite(float(getattr(self, name))):
                raise InputError(f"fence.{name}", "must be finite")
        if float(self.travel) < 0:
            raise InputError("fence.travel", f"must be non-negative, got {self.travel}")
        if math.isnan(self.t_lo) or math.isnan(self.t_hi) or not self.t_lo < self.t_hi:
            raise InputError("fence.t_lo", f"the fence's extent must satisfy t_lo < t_hi, got {self.t_lo}, {self.t_hi}")

    @property
    def normal(self) -> np.ndarray:
        return np.array([math.sin(self.angle), -math.cos(self.angle)])

    @property
    def tangent(self) -> np.ndarray:
        return np.array([math.cos(self.angle), math.sin(self.angle)])

    @property
    def length(self) -> float:
        return float(self.t_hi - self.t_lo)


@dataclass(frozen=True)
class FencePushRun:
    """Result of :func:`simulate_fence_push` (one entry per world).

    Attributes
    ----------
    final_cm : (N, 2) ndarray
        CM at the end of the travel (fence frame).
    final_theta : (N,) ndarray
        Orientation at the end (fence frame).
    status : (N,) int ndarray
        :data:`STATUS_OK` (simulated to the end of the travel) or
        :data:`STATUS_NOT_VERIFIED` (stopped: see ``reason``).
    reason : tuple of str
        Why a world was not simulated to the end ("" when it was).
    first_contact : (N,) ndarray
        Advance at the first contact (``nan``: never touched).
    push_distance : (N,) ndarray
        Advance from first contact to the start of the final stable flush (``nan`` if not aligned).
    first_flush : (N,) ndarray
        Advance from first contact until an edge first lies flush, stable or not (``nan`` if none):
        the distance of one vertex phase, which :func:`simulator.integrate.simulate_fence` measures.
    aligned : (N,) bool ndarray
        The push ended in a stable flush translation.
    flush_edge : (N,) int ndarray
        Hull edge flush at the end (-1 if none).
    slid_off : (N,) bool ndarray
        The contact reached an end of the fence at some point.
    contact_span : (N, 2) ndarray
        Smallest and largest fence-attached ``u`` of a contact point (``nan`` if never touched).
    phases : (N,) int ndarray
        Contact phases traversed.
    modes : (N,) int ndarray
        Bit mask of the instantaneous contact modes seen (``1 << Mode``).
    trace : dict or None
        For the recorded worlds: ``s``, ``cm``, ``theta``, ``phase`` arrays.
    """

    final_cm: np.ndarray
    final_theta: np.ndarray
    status: np.ndarray
    reason: tuple
    first_contact: np.ndarray
    push_distance: np.ndarray
    first_flush: np.ndarray
    aligned: np.ndarray
    flush_edge: np.ndarray
    slid_off: np.ndarray
    contact_span: np.ndarray
    phases: np.ndarray
    modes: np.ndarray
    trace: dict | None = field(default=None)




def _d(x, v):
    """``x @ v`` for vectors of length 2, elementwise: a row's rounding never depends on the batch."""
    return x[..., 0] * v[0] + x[..., 1] * v[1]


def _local(idx, *fns):
    """Wrap callbacks of :func:`simulator.ode.integrate` (called with positions in ``idx``) to take world indices."""
    def wrap(f):
        return lambda ii, s, y: f(idx[ii], s, y)

    return tuple(wrap(f) for f in fns)


def _rotate(P, th):
    """Rotate body points ``P`` ((k,2) or (n,k,2)) by per-world angles ``th`` (n,) -> (n,k,2)."""
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    x, y = (P[..., 0], P[..., 1])
    if P.ndim == 2:
        x, y = x[None], y[None]
    return np.stack([c * x - s * y, s * x + c * y], -1)


def _rotate1(p, th):
    """Rotate one body vector per world: p (n,2), th (n,) -> (n,2)."""
    c, s = np.cos(th), np.sin(th)
    return np.stack([c * p[:, 0] - s * p[:, 1], s * p[:, 0] + c * p[:, 1]], -1)


class _Sim:
    """State of a batch of worlds pushed by one fence (see :func:`simulate_fence_push`)."""

    def __init__(self, shape, X0, th0, fence: FenceSpec, W, P, mu, tol, max_phases, record, support_policy):
        self.disk = not isinstance(shape, PartShape)
        self.shape = shape
        self.a = float(shape) if self.disk else shape.radius
        self.f = fence
        al = float(fence.angle)
        self.sa, self.ca = math.sin(al), math.cos(al)
        self.nh, self.ah = fence.normal, fence.tangent
        self.xh = np.array([1.0, 0.0])
        self.h0, self.tlo, self.thi, self.T = float(fence.h0), float(fence.t_lo), float(fence.t_hi), float(fence.travel)
        self.N = N = len(X0)
        self.X = np.array(X0, dtype=float)
        self.th = np.array(th0, dtype=float)
        self.s = np.zeros(N)
        self.W, self.P, self.mu = W, P, mu
        self.policy = support_policy
        self.tol = tol
        self.gtol = 1e-9 * self.a
        self.max_phases = max_phases
        self.mode = np.full(N, FREE)
        self.vi = np.zeros(N, dtype=np.int64)
        self.ej = np.zeros(N, dtype=np.int64)
        self.ek = np.zeros(N, dtype=np.int64)         # 0: the end at t_lo, 1: the end at t_hi
        self.first = np.full(N, np.nan)
        self.aligned_since = np.full(N, np.nan)
        self.first_flush = np.full(N, np.nan)
        self.slid = np.zeros(N, dtype=bool)
        self.span = np.full((N, 2), np.nan)
        self.phases = np.zeros(N, dtype=np.int64)
        self.modes = np.zeros(N, dtype=np.int64)
        self.reason = [""] * N
        self.rec = {int(i): {"s": [0.0], "cm": [self.X[i].copy()], "theta": [float(self.th[i])], "phase": [FREE]}
                    for i in (record or [])}

    # ------------------------------------------------------------------ small geometry
    def end_u(self, k):
        return np.where(k == 1, self.thi, self.tlo)

    def end_point(self, k, s):
        """Fence-frame position of end ``k`` at advance ``s``."""
        t = self.end_u(k) + s * self.ca
        h = self.h0 + s * self.sa
        return h[..., None] * self.nh + t[..., None] * self.ah

    def uw(self, p, s):
        """Fence-attached coordinates of fence-frame points ``p`` (..., 2) at advance ``s`` (broadcast)."""
        u = p[..., 0] * self.ah[0] + p[..., 1] * self.ah[1] - s * self.ca
        w = p[..., 0] * self.nh[0] + p[..., 1] * self.nh[1] - s * self.sa - self.h0
        return u, w

    def verts(self, X, th):
        return X[:, None, :] + _rotate(self.shape.hull, th)

    def widen(self, idx, lo, hi):
        sp = self.span[idx]
        self.span[idx, 0] = np.fmin(sp[:, 0], lo)
        self.span[idx, 1] = np.fmax(sp[:, 1], hi)

    def fail(self, idx, why):
        idx = np.atleast_1d(idx)
        self.mode[idx] = FAIL
        for i in idx.tolist():
            if not self.reason[i]:
                self.reason[i] = why

    def record(self, idx):
        for i in np.atleast_1d(idx).tolist():
            t = self.rec.get(int(i))
            if t is not None:
                t["s"].append(float(self.s[i]))
                t["cm"].append(self.X[i].copy())
                t["theta"].append(float(self.th[i]))
                t["phase"].append(int(self.mode[i]))

    def enter(self, idx, mode):
        idx = np.atleast_1d(idx)
        self.mode[idx] = mode
        if mode == FLUSH:
            self.first_flush[idx] = np.where(np.isnan(self.first_flush[idx]), self.s[idx], self.first_flush[idx])
        self.phases[idx] += 1
        over = idx[self.phases[idx] > self.max_phases]
        if over.size:
            self.fail(over, R_PHASES)
        self.record(idx)

    def motion(self, idx, X, th, c, nrm):
        """Instantaneous motion of worlds ``idx`` at pose (X, th) with the contact ``c`` (relative to the CM)."""
        if self.policy is not None:
            Wr, Pk, mu = self.policy(idx, X, th, c, nrm)
        else:
            Wr, Pk, mu = _rotate(self.W[idx], th), self.P[idx], self.mu[idx]
        n = len(idx)
        m = solve_prepared(Wr, Pk, c, nrm, np.broadcast_to(self.xh, (n, 2)), mu)
        np.bitwise_or.at(self.modes, idx, 1 << m.mode)
        return m

    def force_angle(self, idx):
        """Angle ``φ`` of a translating part's contact force from ``n̂`` (towards ``x̂``)."""
        mu = self.mu[idx] if self.policy is None else self.policy.mu_at(self.th[idx])
        nu = np.arctan(mu)
        return np.clip(math.pi / 2 - float(self.f.angle), -nu, nu)

    # ------------------------------------------------------------------ free
    def free(self, idx):
        s = self.s[idx]
        if self.disk:
            self._free_disk(idx, s)
            return
        V = self.verts(self.X[idx], self.th[idx])                 # (n,M,2)
        u, w = self.uw(V, s[:, None])
        n, M = u.shape
        # overlap now: the fence's front edge cuts into the hull
        overlap = self._cut_depths(V, self.th[idx], s) > self.gtol
        sig_v = np.where(w >= -self.gtol, np.maximum(w, 0.0) / self.sa, np.inf)
        u_hit = u - sig_v * self.ca
        ok_v = (u_hit >= self.tlo - self.gtol) & (u_hit <= self.thi + self.gtol)
        sig_v = np.where(ok_v, sig_v, np.inf)
        # the fence ends: rays (t_k, 0) + sigma (cos a, sin a) against the hull edges (fence-attached coords)
        sig_e = np.full((n, 2), np.inf)
        lam_e = np.full((n, 2), np.nan)
        edge_e = np.full((n, 2), -1)
        ua, wa = u, w
        ub, wb = np.roll(u, -1, axis=1), np.roll(w, -1, axis=1)
        du, dw = ub - ua, wb - wa
        for k, tk in ((0, self.tlo), (1, self.thi)):
            if not math.isfinite(tk):
                continue
            # solve (tk + sig ca, sig sa) = (ua + lam du, wa + lam dw)
            det = self.ca * (-dw) - (-du) * self.sa
            ru, rw = ua - tk, wa
            with np.errstate(divide="ignore", invalid="ignore"):
                sig = (ru * (-dw) - (-du) * rw) / det
                lam = (self.ca * rw - self.sa * ru) / det
            good = (np.abs(det) > 1e-15) & (sig >= -self.gtol) & (lam >= -1e-12) & (lam <= 1 + 1e-12)
            sig = np.where(good, np.maximum(sig, 0.0), np.inf)
            j = np.argmin(sig, axis=1)
            r = np.arange(n)
            sig_e[:, k] = sig[r, j]
            lam_e[:, k] = lam[r, j]
            edge_e[:, k] = j
        if overlap.any():
            self.fail(idx[overlap], R_OVERLAP)
        sv = np.min(sig_v, axis=1)
        se = np.min(sig_e, axis=1)
        sig = np.minimum(sv, se)
        rest = self.T - s
        none = ~overlap & ~(sig <= rest)
        if none.any():
            jj = idx[none]
            self.s[jj] = self.T
            self.mode[jj] = DONE
            self.record(jj)
        hit = ~overlap & (sig <= rest)
        if not hit.any():
            return
        r = np.nonzero(hit)[0]
        jj = idx[r]
        sg = sig[r]
        # move the fence: the part rests, so only s changes
        self.s[jj] = s[r] + sg
        self.first[jj] = np.where(np.isnan(self.first[jj]), self.s[jj], self.first[jj])
        near_v = sig_v[r] <= sg[:, None] + self.gtol / self.sa
        uh = u_hit[r]
        nv = near_v.sum(axis=1)
        at_end_v = near_v & ((np.abs(uh - self.tlo) <= self.gtol) | (np.abs(uh - self.thi) <= self.gtol))
        end_first = se[r] <= sv[r] + self.gtol / self.sa
        for q, i in enumerate(jj.tolist()):
            vs = np.nonzero(near_v[q])[0]
            if end_first[q]:
                k = int(np.argmin(sig_e[r[q]]))
                lam = lam_e[r[q], k]
                e = int(edge_e[r[q], k])
                eps = 1e-9
                if lam <= eps or lam >= 1 - eps:
                    self.vi[i] = e if lam <= eps else (e + 1) % M
                    self.ek[i] = k
                    self.enter(np.array([i]), CORNER)
                elif not self.shape.real_edge[e]:
                    self.fail(np.array([i]), R_CONCAVE)
                else:
                    self.ej[i], self.ek[i] = e, k
                    self.slid[i] = True
                    self.enter(np.array([i]), END)
                continue
            if nv[q] >= 2:
                # an edge arrives flush (two adjacent vertices at once)
                a_, b_ = vs[0], vs[-1]
                e = a_ if (a_ + 1) % M == b_ else b_
                self.ej[i] = e
                self.enter(np.array([i]), FLUSH)
                continue
            v = int(vs[0])
            if at_end_v[q, v]:
                self.vi[i] = v
                self.ek[i] = 1 if abs(uh[q, v] - self.thi) <= self.gtol else 0
                self.enter(np.array([i]), CORNER)
            else:
                self.vi[i] = v
                self.enter(np.array([i]), VERT)

    def _segment(self, s):
        """End points (n,2) of the front edge at advances ``s`` (n,), unbounded ends cut at 1e6 radii."""
        big = 1e6 * self.a
        lo = self.tlo if math.isfinite(self.tlo) else -big
        hi = self.thi if math.isfinite(self.thi) else big
        h = (self.h0 + s * self.sa)[:, None] * self.nh
        return h + (lo + s * self.ca)[:, None] * self.ah, h + (hi + s * self.ca)[:, None] * self.ah

    def _cut_depths(self, V, th, s):
        """Largest depth inside each hull (vertices ``V`` (n,M,2), fence frame) of a point of the front edge.

        ``depth(λ) = min_m n_m·(p(λ) − V_m)`` along the edge ``p(λ)``, ``λ ∈ [0, 1]``, is concave and
        piecewise linear: its maximum is at an end or where two of the lines cross.
        """
        nrm = _rotate(self.shape.normals, th)
        p0, p1 = self._segment(s)
        a = np.einsum("nmi,nmi->nm", nrm, p0[:, None, :] - V)
        b = np.einsum("nmi,ni->nm", nrm, p1 - p0)
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = (a[:, :, None] - a[:, None, :]) / (b[:, None, :] - b[:, :, None])
        lam = np.where(np.isfinite(lam) & (lam > 0) & (lam < 1), lam, 0.0).reshape(len(a), -1)
        cand = np.concatenate([np.zeros((len(a), 1)), np.ones((len(a), 1)), lam], axis=1)
        depth = np.min(a[:, None, :] + cand[:, :, None] * b[:, None, :], axis=2)
        return np.max(depth, axis=1)

    def _free_disk(self, idx, s):
        a = self.a
        X = self.X[idx]
        u, w = self.uw(X, s)
        n = len(idx)
        # overlap now: the front edge passes within the disk (distance from the centre to the segment)
        uc = np.clip(u, self.tlo, self.thi)
        overlap = np.hypot(u - uc, w) < a - self.gtol
        if overlap.any():
            self.fail(idx[overlap], R_OVERLAP)
        sig_v = np.where(w >= a - self.gtol, np.maximum(w - a, 0.0) / self.sa, np.inf)
        u_hit = u - sig_v * self.ca
        ok_v = (u_hit >= self.tlo - self.gtol) & (u_hit <= self.thi + self.gtol)
        sig_v = np.where(ok_v, sig_v, np.inf)
        sig_e = np.full((n, 2), np.inf)
        for k, tk in ((0, self.tlo), (1, self.thi)):
            if not math.isfinite(tk):
                continue
            # |(tk + sig ca - u, sig sa - w)| = a, first root
            bu, bw = tk - u, -w
            B = bu * self.ca + bw * self.sa
            C = bu * bu + bw * bw - a * a
            disc = B * B - C
            root = -B - np.sqrt(np.maximum(disc, 0.0))
            sig_e[:, k] = np.where((disc >= 0) & (root >= -self.gtol), np.maximum(root, 0.0), np.inf)
        sv = sig_v
        se = np.min(sig_e, axis=1)
        sig = np.minimum(sv, se)
        rest = self.T - s
        none = ~overlap & ~(sig <= rest)
        if none.any():
            jj = idx[none]
            self.s[jj] = self.T
            self.mode[jj] = DONE
            self.record(jj)
        hit = ~overlap & (sig <= rest)
        if not hit.any():
            return
        r = np.nonzero(hit)[0]
        jj = idx[r]
        self.s[jj] = s[r] + sig[r]
        self.first[jj] = np.where(np.isnan(self.first[jj]), self.s[jj], self.first[jj])
        for q, i in enumerate(jj.tolist()):
            if sv[r[q]] <= se[r[q]] + self.gtol / self.sa:
                uh = u_hit[r[q]]
                if abs(uh - self.tlo) <= self.gtol or abs(uh - self.thi) <= self.gtol:
                    self.ek[i] = 1 if abs(uh - self.thi) <= self.gtol else 0
                    self.enter(np.array([i]), CORNER)
                else:
                    self.enter(np.array([i]), VERT)
            else:
                self.ek[i] = int(np.argmin(sig_e[r[q]]))
                self.slid[i] = True
                self.enter(np.array([i]), END)

    # ------------------------------------------------------------------ vertex on the front edge
    def _vert_geom(self, idx, s, y):
        X, th = y[:, :2], y[:, 2]
        if self.disk:
            c = np.broadcast_to(-self.a * self.nh, (len(idx), 2)).copy()
        else:
            c = _rotate1(self.shape.hull[self.vi[idx]], th)
        return X, th, c

    def vert(self, idx):
        M = None if self.disk else len(self.shape.hull)

        def rhs(ii, s, y):
            X, th, c = self._vert_geom(ii, s, y)
            m = self.motion(ii, X, th, c, np.broadcast_to(self.nh, c.shape))
            return m.twist, m.converged

        def project(ii, s, y):
            X, th, c = self._vert_geom(ii, s, y)
            gap = _d(X + c, self.nh) - (self.h0 + s * self.sa)
            y = y.copy()
            y[:, :2] -= gap[:, None] * self.nh
            return y

        def events(ii, s, y):
            X, th, c = self._vert_geom(ii, s, y)
            uc, _ = self.uw(X + c, s)
            g = [self.thi - uc, uc - self.tlo]
            if not self.disk:
                H = self.shape.hull
                vi = self.vi[ii]
                for nb in ((vi + 1) % M, (vi - 1) % M):
                    phi = self._phi(th, H[nb] - H[vi])
                    g += [-phi, phi + math.pi]
            return np.stack(g, -1)

        def on_step(ii, s, y):
            X, th, c = self._vert_geom(ii, s, y)
            uc, _ = self.uw(X + c, s)
            self.widen(ii, uc, uc)

        if not self.disk and not self.rec:
            quick = self._vert_quadrature(idx)
            idx = idx[~quick]
            if idx.size == 0:
                return
        y0 = np.concatenate([self.X[idx], self.th[idx, None]], axis=1)
        on_step(idx, self.s[idx], y0)
        sc = np.array([1 / self.a, 1 / self.a, 1.0])
        y, s, ev, _ = ode.integrate(y0, self.s[idx], np.full(len(idx), self.T), *_local(idx, rhs, events, project),
                                    scale=sc, tol=self.tol, event_tol=1e-11, h_max=self.a,
                                    on_step=_local(idx, self._tracer(on_step))[0])
        self.X[idx], self.th[idx], self.s[idx] = y[:, :2], y[:, 2], s
        self._after_vert(idx, ev)

    def _vert_quadrature(self, idx, panels: int = 4, rounds: int = 48):
        """Vertex phases that end flush within the travel, integrated in θ (returns which were done).

        The motion depends on θ alone, so the advance is ``s = ∫ dθ/|ω|`` and the CM displacement
        ``∫ v/|ω| dθ`` from θ to the flush orientation (known exactly), by adaptive Gauss-Kronrod
        (G7-K15, panels bisected until ``|K15 - G7|`` of the advance and of the displacement is below
        their share of ``max(tol, 1e-8)`` times the radius, or below 1% of it). A world is left to the stepping
        integrator when the rotation sense changes or stalls (``|ω|`` below 1e-9 per unit advance) at a
        node, the travel ends before flush, or the contact might reach an end of the fence (its position
        at the panels' ends, widened within each panel by half the returning part of its absolute
        motion, reaches an end).
        """
        H, M = self.shape.hull, len(self.shape.hull)
        th0, X0, s0 = self.th[idx], self.X[idx], self.s[idx]
        vi = self.vi[idx]
        n = len(idx)
        c0 = _rotate1(H[vi], th0)
        m0 = self.motion(idx, X0, th0, c0, np.broadcast_to(self.nh, c0.shape))
        sense = np.sign(m0.twist[:, 2])
        nb_a, nb_b = (vi + 1) % M, (vi - 1) % M
        pa, pb = self._phi(th0, H[nb_a] - H[vi]), self._phi(th0, H[nb_b] - H[vi])
        rem_ccw = np.minimum(np.maximum(-pa, 0.0), np.maximum(-pb, 0.0))
        rem_cw = np.minimum(np.maximum(pa + math.pi, 0.0), np.maximum(pb + math.pi, 0.0))
        # a neighbour that has just lifted (0 remaining) is not the target
        rem_ccw = np.where(rem_ccw <= 1e-11, np.minimum(np.where(-pa > 1e-11, -pa, np.inf),
                                                        np.where(-pb > 1e-11, -pb, np.inf)), rem_ccw)
        rem_cw = np.where(rem_cw <= 1e-11, np.minimum(np.where(pa + math.pi > 1e-11, pa + math.pi, np.inf),
                                                      np.where(pb + math.pi > 1e-11, pb + math.pi, np.inf)), rem_cw)
        span = np.where(sense > 0, rem_ccw, rem_cw)
        target = np.where(sense > 0, np.where(np.abs(-pa - span) <= np.abs(-pb - span), nb_a, nb_b),
                          np.where(np.abs(pa + math.pi - span) <= np.abs(pb + math.pi - span), nb_a, nb_b))
        ok = m0.converged & (np.abs(m0.twist[:, 2]) > 1e-9) & np.isfinite(span) & (span > 0)
        uc0, _ = self.uw(X0 + c0, s0)
        dist, disp = np.zeros(n), np.zeros((n, 2))
        du_net = np.zeros(n)
        acc_w, acc_a, acc_u, acc_abs = [], [], [], []
        work = np.nonzero(ok)[0]
        pw = np.repeat(work, panels)
        width = np.repeat(span[work] / panels, panels)
        pa_ = np.tile(np.arange(panels), work.size) * width
        pb_ = pa_ + width
        bad = ~ok
        tol_abs = max(self.tol, 1e-8) * self.a
        for rd in range(rounds + 1):
            if pw.size == 0:
                break
            half = 0.5 * (pb_ - pa_)
            mid = 0.5 * (pa_ + pb_)
            uu = mid[:, None] + half[:, None] * _KX[None]
            th = th0[pw][:, None] + sense[pw][:, None] * uu
            wi = np.repeat(pw, 15)
            thf = th.reshape(-1)
            cc = _rotate1(H[vi[wi]], thf)
            mo = self.motion(idx[wi], np.zeros((len(wi), 2)), thf, cc, np.broadcast_to(self.nh, cc.shape))
            om = mo.twist[:, 2].reshape(-1, 15)
            v = mo.twist[:, :2].reshape(-1, 15, 2)
            vc = (mo.twist[:, :2] + mo.twist[:, 2:3] * np.stack([-cc[:, 1], cc[:, 0]], -1)).reshape(-1, 15, 2)
            wrong = (np.any(np.sign(om) != sense[pw][:, None], axis=1) | np.any(np.abs(om) <= 1e-9, axis=1)
                     | ~np.all(mo.converged.reshape(-1, 15), axis=1))
            bad[pw[wrong]] = True
            inv = 1.0 / np.where(np.abs(om) > 0, np.abs(om), np.inf)
            rate_u = (_d(vc, self.ah) - self.ca) * inv
            K = half * np.sum(inv * _KW, axis=1)
            G = half * np.sum(inv * _GW, axis=1)
            KX = half[:, None] * np.einsum("pj,pjk->pk", inv * _KW, v)
            GX = half[:, None] * np.einsum("pj,pjk->pk", inv * _GW, v)
            Ku = half * np.sum(rate_u * _KW, axis=1)
            Kabs = half * np.sum(np.abs(rate_u) * _KW, axis=1)
            share = np.maximum((pb_ - pa_) / np.maximum(span[pw], 1e-300), 1e-12)
            err = np.maximum(np.abs(K - G), np.max(np.abs(KX - GX), axis=1))
            # the error budget is shared by width; a panel at a kink of ω(θ) (a stick-slip switch, where the
            # rule converges only quadratically) is accepted once its error is below 1% of the whole budget
            met = (err <= tol_abs * share) | (err <= 0.01 * tol_abs)
            okp = met | (rd == rounds) | (half <= 1e-13) | bad[pw]
            # a panel accepted at the last round without meeting the tolerance is not trusted
            bad[pw[(rd == rounds) & ~met]] = True
            np.add.at(dist, pw[okp], K[okp])
            np.add.at(disp, pw[okp], KX[okp])
            np.add.at(du_net, pw[okp], Ku[okp])
            acc_w.append(pw[okp]); acc_a.append(pa_[okp]); acc_u.append(Ku[okp]); acc_abs.append(Kabs[okp])
            r_ = ~okp
            pw = np.repeat(pw[r_], 2)
            na, nb = pa_[r_], pb_[r_]
            nm = 0.5 * (na + nb)
            pa_ = np.stack([na, nm], 1).reshape(-1)
            pb_ = np.stack([nm, nb], 1).reshape(-1)
        # the contact's tangential track: its position at every accepted panel's start (the panels in
        # order), widened inside each panel by half the part of its absolute motion that returns
        u_lo, u_hi = uc0.copy(), uc0.copy()
        if acc_w:
            w_, a_, du_, ab_ = (np.concatenate(x) for x in (acc_w, acc_a, acc_u, acc_abs))
            order = np.lexsort((a_, w_))
            w_, du_, ab_ = w_[order], du_[order], ab_[order]
            csum = np.cumsum(du_)
            first = np.r_[True, w_[1:] != w_[:-1]]
            base = np.maximum.accumulate(np.where(first, np.arange(len(w_)), 0))
            before = csum - du_ - np.where(base > 0, csum[base - 1], 0.0) * (base > 0)
            u_s = uc0[w_] + before
            u_e = u_s + du_
            wig = 0.5 * np.maximum(ab_ - np.abs(du_), 0.0)
            np.minimum.at(u_lo, w_, np.minimum(u_s, u_e) - wig)
            np.maximum.at(u_hi, w_, np.maximum(u_s, u_e) + wig)
        good = ~bad & (s0 + dist <= self.T)
        margin = 1e-6 * self.a
        good &= (u_hi <= self.thi - margin) & (u_lo >= self.tlo + margin)
        if not good.any():
            return good
        g = np.nonzero(good)[0]
        jj = idx[g]
        th1 = th0[g] + sense[g] * span[g]
        X1 = X0[g] + disp[g]
        s1 = s0[g] + dist[g]
        c1 = _rotate1(H[vi[g]], th1)
        gap = _d(X1 + c1, self.nh) - (self.h0 + s1 * self.sa)
        X1 = X1 - gap[:, None] * self.nh
        self.th[jj], self.X[jj], self.s[jj] = th1, X1, s1
        self.widen(jj, u_lo[g], u_hi[g])
        t = target[g]
        self.ej[jj] = np.where(t == nb_a[g], vi[g], t)
        self.enter(jj, FLUSH)
        return good

    def _tracer(self, inner):
        if not self.rec:
            return inner

        def f(ii, s, y):
            inner(ii, s, y)
            for q, i in enumerate(ii.tolist()):
                t = self.rec.get(int(i))
                if t is not None:
                    t["s"].append(float(s[q]))
                    t["cm"].append(y[q, :2].copy())
                    t["theta"].append(float(y[q, 2]))
                    t["phase"].append(int(self.mode[i]))
        return f

    def _phi(self, th, e_body):
        """Angle from α̂ (ccw positive) of the rotated hull vectors ``e_body`` (n,2), in (-3π/2, π/2].

        A neighbour of the contact vertex lies ahead of the line at an angle in [-π, 0]; rotating the part
        ccw raises the angle (flush at 0), cw lowers it (flush at -π).
        """
        e = _rotate1(e_body, th)
        ah = self.ah
        ph = np.arctan2(ah[0] * e[:, 1] - ah[1] * e[:, 0], _d(e, ah))
        # wrap into (-3π/2, π/2]: continuous through both flush angles, so an overshoot shows as a sign change
        return np.where(ph > math.pi / 2, ph - 2 * math.pi, ph)

    def _after_vert(self, idx, ev):
        done = ev == ode.REACHED_END
        self.mode[idx[done]] = DONE
        self.record(idx[done])
        self.fail(idx[ev == ode.FAILED], R_SOLVE)
        self.fail(idx[ev == ode.STEP_LIMIT], R_STEPS)
        # contact at an end of the fence
        for code, k in ((0, 1), (1, 0)):
            jj = idx[ev == code]
            if jj.size:
                self.ek[jj] = k
                self.enter(jj, CORNER)
        if self.disk:
            return
        M = len(self.shape.hull)
        for code in (2, 3, 4, 5):
            sel = ev == code
            if not sel.any():
                continue
            jj = idx[sel]
            vi = self.vi[jj]
            nb = (vi + 1) % M if code in (2, 3) else (vi - 1) % M
            # snap the orientation exactly flush and close the contact
            phi = self._phi(self.th[jj], self.shape.hull[nb] - self.shape.hull[vi])
            corr = -phi if code in (2, 4) else -(phi + math.pi)
            self.th[jj] = self.th[jj] + corr
            c = _rotate1(self.shape.hull[vi], self.th[jj])
            gap = _d(self.X[jj] + c, self.nh) - (self.h0 + self.s[jj] * self.sa)
            self.X[jj] -= gap[:, None] * self.nh
            self.ej[jj] = np.where(code in (2, 3), vi, nb)
            self.enter(jj, FLUSH)

    # ------------------------------------------------------------------ flush edge
    def flush(self, idx):
        H, M = self.shape.hull, len(self.shape.hull)
        j = self.ej[idx]
        j1 = (j + 1) % M
        th, X, s = self.th[idx], self.X[idx], self.s[idx]
        # snap exactly flush: the edge direction parallel to the line, the part ahead (inward normal = n̂)
        nr = _rotate1(self.shape.normals[j], th)
        err = np.arctan2(self.nh[0] * nr[:, 1] - self.nh[1] * nr[:, 0], _d(nr, self.nh))   # angle of nr from n̂
        th = th - err
        pa, pb = X + _rotate1(H[j], th), X + _rotate1(H[j1], th)
        gap = 0.5 * _d(pa + pb, self.nh) - (self.h0 + s * self.sa)
        X = X - gap[:, None] * self.nh
        self.th[idx], self.X[idx] = th, X
        pa, pb = X + _rotate1(H[j], th), X + _rotate1(H[j1], th)
        ua, _ = self.uw(pa, s)
        ub, _ = self.uw(pb, s)
        lo_is_a = ua <= ub
        ulo, uhi = np.minimum(ua, ub), np.maximum(ua, ub)
        vlo, vhi = np.where(lo_is_a, j, j1), np.where(lo_is_a, j1, j)
        real = self.shape.real_edge[j]
        out_lo, out_hi = ulo < self.tlo - self.gtol, uhi > self.thi + self.gtol
        bad = ~real & (out_lo | out_hi)
        if bad.any():
            self.fail(idx[bad], R_CONCAVE)
        seg_lo, seg_hi = np.maximum(ulo, self.tlo), np.minimum(uhi, self.thi)
        phi = self.force_angle(idx)
        F = np.cos(phi)[:, None] * self.nh + np.sin(phi)[:, None] * self.ah
        wX = _d(X, self.nh) - s * self.sa - self.h0
        tau = -wX / np.cos(phi)
        uhit, _ = self.uw(X + tau[:, None] * F, s)
        st = 1e-9 * self.a
        stable = ~bad & (uhit >= seg_lo - st) & (uhit <= seg_hi + st)
        self.widen(idx[~bad], seg_lo[~bad], seg_hi[~bad])
        if stable.any():
            self._translate(idx[stable], phi[stable], uhit[stable], real[stable], ulo[stable], uhi[stable],
                            vlo[stable], vhi[stable])
        piv = ~bad & ~stable
        if piv.any():
            self._pivot(idx[piv], uhit[piv], seg_lo[piv], seg_hi[piv], ulo[piv], uhi[piv], vlo[piv], vhi[piv])

    def _translate(self, idx, phi, uhit, real, ulo, uhi, vlo, vhi):
        s = self.s[idx]
        v = self.sa * (self.nh[None, :] + np.tan(phi)[:, None] * self.ah[None, :])
        ud = self.sa * np.tan(phi) - self.ca               # tangential drift relative to the fence
        with np.errstate(divide="ignore", invalid="ignore"):
            # stability ends when the fence end passes the force line (real edge) or a vertex leaves the fence
            # (bridge edge: the end would then lie beneath the concavity)
            ref_hi = np.where(real, uhit, uhi)
            ref_lo = np.where(real, uhit, ulo)
            sig_e = np.where(ud > 1e-15, (self.thi - ref_hi) / ud,
                             np.where(ud < -1e-15, (ref_lo - self.tlo) / -ud, np.inf))
        sig_e = np.maximum(sig_e, 0.0)
        rest = self.T - s
        sig = np.minimum(rest, sig_e)
        self.aligned_since[idx] = np.where(np.isnan(self.aligned_since[idx]), s, self.aligned_since[idx])
        self.X[idx] += sig[:, None] * v
        self.s[idx] = s + sig
        self.widen(idx, np.maximum(ulo + ud * sig, self.tlo), np.minimum(uhi + ud * sig, self.thi))
        fin = sig_e >= rest
        self.mode[idx[fin]] = DONE
        self.record(idx[fin])
        off = ~fin
        if off.any():
            jj = idx[off]
            self.aligned_since[jj] = np.nan
            br = ~real[off]
            if br.any():
                self.fail(jj[br], R_CONCAVE)
            rr = jj[~br]
            if rr.size:
                # tip over the fence end: the end on the flush edge, rotating off it
                k = np.where(ud[off][~br] > 0, 1, 0)
                self.ek[rr] = k
                self.slid[rr] = True
                self.enter(rr, END)

    def _pivot(self, idx, uhit, seg_lo, seg_hi, ulo, uhi, vlo, vhi):
        """Rotate off an unstable flush edge about the contact segment's end nearest the force line."""
        at_hi = uhit > seg_hi
        end_piv = np.where(at_hi, seg_hi < uhi - self.gtol, seg_lo > ulo + self.gtol)   # the pivot is a fence end
        # rotation sense that lifts the rest of the edge: ccw about the high end, cw about the low end
        want = np.where(at_hi, 1.0, -1.0)
        vp = idx[~end_piv]
        if vp.size:
            v = np.where(at_hi, vhi, vlo)[~end_piv]
            self.vi[vp] = v
            c = _rotate1(self.shape.hull[v], self.th[vp])
            m = self.motion(vp, self.X[vp], self.th[vp], c, np.broadcast_to(self.nh, c.shape))
            ok = m.converged & (np.sign(m.twist[:, 2]) == want[~end_piv])
            self.fail(vp[~m.converged], R_SOLVE)
            self.fail(vp[m.converged & ~ok], R_FLUSH)
            if ok.any():
                self.enter(vp[ok], VERT)
        ep = idx[end_piv]
        if ep.size:
            k = np.where(at_hi, 1, 0)[end_piv]
            self.ek[ep] = k
            e = self.end_point(k, self.s[ep])
            c = e - self.X[ep]
            m = self.motion(ep, self.X[ep], self.th[ep], c, np.broadcast_to(self.nh, c.shape))
            ok = m.converged & (np.sign(m.twist[:, 2]) == want[end_piv])
            self.fail(ep[~m.converged], R_SOLVE)
            self.fail(ep[m.converged & ~ok], R_FLUSH)
            if ok.any():
                self.slid[ep[ok]] = True
                self.enter(ep[ok], END)

    # ------------------------------------------------------------------ an end of the fence on an edge
    def _end_geom(self, idx, s, y):
        X, th = y[:, :2], y[:, 2]
        e = self.end_point(self.ek[idx], s)
        c = e - X
        if self.disk:
            d = np.hypot(c[:, 0], c[:, 1])
            nr = -c / np.maximum(d, 1e-300)[:, None]
        else:
            nr = _rotate1(self.shape.normals[self.ej[idx]], th)
        return X, th, e, c, nr

    def end(self, idx):
        H = None if self.disk else self.shape.hull
        M = None if self.disk else len(H)
        if not self.disk:
            bad = ~self.shape.real_edge[self.ej[idx]]
            if bad.any():
                self.fail(idx[bad], R_CONCAVE)
                idx = idx[~bad]
            if idx.size == 0:
                return
        other_finite = math.isfinite(self.tlo) and math.isfinite(self.thi)

        def rhs(ii, s, y):
            X, th, e, c, nr = self._end_geom(ii, s, y)
            m = self.motion(ii, X, th, c, nr)
            return m.twist, m.converged

        def project(ii, s, y):
            X, th, e, c, nr = self._end_geom(ii, s, y)
            y = y.copy()
            if self.disk:
                d = np.hypot(c[:, 0], c[:, 1])
                y[:, :2] = e - c * (self.a / d)[:, None]
            else:
                pj = X + _rotate1(H[self.ej[ii]], th)
                gap = np.einsum("ni,ni->n", nr, e - pj)
                y[:, :2] = X + gap[:, None] * nr
            return y

        def events(ii, s, y):
            X, th, e, c, nr = self._end_geom(ii, s, y)
            k = self.ek[ii]
            sgn = np.where(k == 1, 1.0, -1.0)
            g_push = _d(nr, self.xh)
            if self.disk:
                g_line = sgn * _d(nr, self.ah)          # > 0 while the centre is beyond the end
                g = [g_line, g_push]
            else:
                g_flush = sgn * _d(nr, self.ah)
                pj = X + _rotate1(H[self.ej[ii]], th)
                ed = _rotate1(H[(self.ej[ii] + 1) % M] - H[self.ej[ii]], th)
                lam = np.einsum("ni,ni->n", e - pj, ed) / np.einsum("ni,ni->n", ed, ed)
                g = [g_flush, lam, 1.0 - lam, g_push]
            if other_finite and self.disk:
                # (a polygon lies on the inner side of the pushed edge's line and the fence on its outer
                # side, so the other end cannot touch it; a disk can reach around a short fence)
                oe = self.end_point(1 - k, s)
                g.append(np.hypot(*(oe - X).T) - self.a)
            return np.stack(g, -1)

        def on_step(ii, s, y):
            k = self.ek[ii]
            uk = self.end_u(k)
            self.widen(ii, uk, uk)

        if not self.disk and not self.rec:
            quick = self._vert_quadrature(idx)
            idx = idx[~quick]
            if idx.size == 0:
                return
        y0 = np.concatenate([self.X[idx], self.th[idx, None]], axis=1)
        on_step(idx, self.s[idx], y0)
        sc = np.array([1 / self.a, 1 / self.a, 1.0])
        y, s, ev, _ = ode.integrate(y0, self.s[idx], np.full(len(idx), self.T), *_local(idx, rhs, events, project),
                                    scale=sc, tol=self.tol, event_tol=1e-11, h_max=self.a,
                                    on_step=_local(idx, self._tracer(on_step))[0])
        self.X[idx], self.th[idx], self.s[idx] = y[:, :2], y[:, 2], s
        done = ev == ode.REACHED_END
        self.mode[idx[done]] = DONE
        self.record(idx[done])
        self.fail(idx[ev == ode.FAILED], R_SOLVE)
        self.fail(idx[ev == ode.STEP_LIMIT], R_STEPS)
        if self.disk:
            back = idx[ev == 0]
            if back.size:
                self.enter(back, CORNER)
            sep = idx[ev == 1]
            if sep.size:
                self.enter(sep, FREE)
            self.fail(idx[ev == 2], R_TWO_ENDS)
            return
        fl = idx[ev == 0]
        if fl.size:
            self.enter(fl, FLUSH)
        for code, off in ((1, 0), (2, 1)):
            jj = idx[ev == code]
            if jj.size:
                self.vi[jj] = (self.ej[jj] + off) % M
                self.enter(jj, CORNER)
        sep = idx[ev == 3]
        if sep.size:
            self.enter(sep, FREE)

    # ------------------------------------------------------------------ an end of the fence at a vertex
    def corner(self, idx):
        """Probe every continuation over a short advance and keep the unique consistent one."""
        for i in idx.tolist():
            self._corner_one(i)

    def _corner_one(self, i):
        one = np.array([i])
        k = int(self.ek[i])
        s = float(self.s[i])
        X, th = self.X[i].copy(), float(self.th[i])
        delta = min(1e-6 * self.a, max(self.T - s, 0.0))
        if delta <= 0:
            self.mode[i] = DONE
            self.record(one)
            return
        e = self.end_point(np.array([k]), np.array([s]))[0]
        cands = []
        if self.disk:
            c = e - X
            m = self.motion(one, X[None], np.array([th]), c[None], self.nh[None])
            if not m.converged[0]:
                self.fail(one, R_SOLVE)
                return
            vc = m.twist[0, :2]
            ud = vc @ self.ah - self.ca
            inward = ud <= 0 if k == 1 else ud >= 0
            self.enter(one, VERT if inward else END)
            if not inward:
                self.slid[i] = True
            return
        H, M = self.shape.hull, len(self.shape.hull)
        v = int(self.vi[i])
        c = _rotate1(H[v][None], np.array([th]))[0]
        # the vertex may ride the front edge only if the part is ahead of the line on both sides of it
        Vb = _rotate(H, np.array([th]))[0]
        rel = (Vb[[(v - 1) % M, (v + 1) % M]] - Vb[v]) @ self.nh
        options = [("vert", v, self.nh)] if np.all(rel >= -self.gtol) else []
        for j in ((v - 1) % M, v):
            options.append(("end", j, _rotate1(self.shape.normals[j][None], np.array([th]))[0]))
        for kind, j, nr in options:
            if kind == "end" and (nr @ self.xh <= 1e-12):
                continue
            m = self.motion(one, X[None], np.array([th]), c[None], nr[None])
            if not m.converged[0]:
                continue
            tw = m.twist[0]
            X1, th1 = X + delta * tw[:2], th + delta * tw[2]
            if self._probe_ok(kind, j, v, k, X1, th1, s + delta):
                cands.append((kind, j))
        if self._probe_ok("free", -1, v, k, X, th, s + delta):
            cands.append(("free", -1))
        if not cands:
            self.fail(one, R_CORNER_NONE)
            return
        if len(cands) > 1:
            self.fail(one, R_CORNER)
            return
        kind, j = cands[0]
        if kind == "vert":
            self.enter(one, VERT)
        elif kind == "end":
            if not self.shape.real_edge[j]:
                self.fail(one, R_CONCAVE)
                return
            self.ej[i] = j
            self.slid[i] = True
            self.enter(one, END)
        else:
            # the part rests; the fence moves on past the vertex
            self.s[i] = s + delta
            self.enter(one, FREE)

    def _probe_ok(self, kind, j, v, k, X1, th1, s1):
        """After a probe advance: the fence does not cut into the part, and the contact keeps its form."""
        H = self.shape.hull
        V = X1[None] + _rotate(H, np.array([th1]))[0]
        d = 1e-6 * self.a
        tolp = 1e-3 * d + 1e-12 * self.a
        if self._cut_depths(V[None], np.array([th1]), np.array([s1]))[0] > tolp:
            return False
        if kind == "vert":
            u, w = self.uw(V[v], s1)
            return bool(self.tlo - tolp <= u <= self.thi + tolp) and abs(w) <= tolp
        if kind == "end":
            ep = self.end_point(np.array([k]), np.array([s1]))[0]
            pj, pk = V[j], V[(j + 1) % len(H)]
            ed = pk - pj
            lam = float((ep - pj) @ ed / (ed @ ed))
            into = lam > 0 if j == v else lam < 1
            return bool(-tolp <= lam <= 1 + tolp and into)
        return True

    # ------------------------------------------------------------------ driver
    def run(self):
        handlers = {FREE: self.free, VERT: self.vert, FLUSH: self.flush, END: self.end, CORNER: self.corner}
        for _ in range(4 * self.max_phases + 8):
            busy = False
            for mode, fn in handlers.items():
                idx = np.nonzero(self.mode == mode)[0]
                if idx.size:
                    busy = True
                    fn(idx)
            if not busy:
                break
        left = np.nonzero(self.mode < DONE)[0]
        if left.size:
            self.fail(left, R_PHASES)


def simulate_fence_push(part, X0, theta0, fence: FenceSpec, supports, loads, mu, *, tol: float = 1e-10,
                        max_phases: int = 64, record=None, support_policy=None) -> FencePushRun:
    """Push parts with a finite fence over its whole travel (vectorised over worlds).

    Parameters
    ----------
    part : (n, 2) array_like or float
        Polygon (part frame, CM at the origin) or a disk radius.
    X0 : (N, 2) array_like
        CM positions at the start, fence frame.
    theta0 : float or (N,) array_like
        Orientations at the start, fence frame.
    fence : FenceSpec
    supports : (N, k, 2) array_like
        Support points, part frame (ignored where ``support_policy`` is given).
    loads : (N, k) array_like
    mu : float or (N,) array_like
        Fence-part friction of each world.
    tol : float
        Local error tolerance per step (lengths in units of the part's radius, radians).
    max_phases : int
        Contact changes allowed per world.
    record : sequence of int, optional
        Worlds whose trajectories are returned in ``trace``.
    support_policy : callable, optional
        ``policy(idx, X, theta, contact, normal) -> (supports (n,k,2) world-aligned, loads, mu)``: a support
        distribution and friction that may change with the state (adversarial worlds,
        :mod:`simulator.policy`); it must also provide ``policy.mu_at(theta)``, the friction while an edge is
        flush at orientation ``theta``.

    Returns
    -------
    FencePushRun

    Examples
    --------
    A frictionless square on a long perpendicular fence turns flush and rides it:

    >>> sq = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    >>> W = [[(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]]
    >>> f = FenceSpec(math.pi / 2, -2.0, -10.0, 10.0, 5.0)
    >>> r = simulate_fence_push(sq, [(0.0, 0.0)], 0.3, f, W, [[0.25] * 4], 0.0)
    >>> bool(r.aligned[0]), round(float(r.final_theta[0]), 9) + 0.0, int(r.status[0])
    (True, 0.0, 0)
    """
    from primitives.errors import InputError

    if not isinstance(part, PartShape) and np.ndim(part) == 0:
        a = float(part)
        if not (a > 0 and math.isfinite(a)):
            raise InputError("part", f"disk radius must be positive, got {part!r}")
        shape = a
    else:
        shape = part if isinstance(part, PartShape) else part_shape(part)
    X0 = np.atleast_2d(np.asarray(X0, dtype=float))
    N = len(X0)
    if X0.shape != (N, 2) or not np.all(np.isfinite(X0)):
        raise InputError("X0", "must be an (N, 2) array of finite positions")
    th0 = np.broadcast_to(np.asarray(theta0, dtype=float), (N,)).copy()
    W = np.asarray(supports, dtype=float)
    if W.ndim == 2:
        W = W[None]
    P = np.asarray(loads, dtype=float)
    if P.ndim == 1:
        P = P[None]
    if support_policy is None:
        W = np.broadcast_to(W, (N,) + W.shape[1:])
        P = np.broadcast_to(P, (N,) + P.shape[1:])
        if W.shape[:2] != P.shape:
            raise InputError("supports", f"shape {W.shape} does not match loads {P.shape}")
    mu = np.broadcast_to(np.asarray(mu, dtype=float), (N,)).copy()
    if support_policy is None:
        W, P, mu = check_world(W, P, mu)
    elif np.any(mu < 0) or not np.all(np.isfinite(mu)):
        raise InputError("mu", "must be finite and non-negative")
    sim = _Sim(shape, X0, th0, fence, W, P, mu, float(tol), int(max_phases), record, support_policy)
    if N:
        sim.run()
    status = np.where(sim.mode == FAIL, STATUS_NOT_VERIFIED, STATUS_OK)
    aligned = (sim.mode == DONE) & np.isfinite(sim.aligned_since)
    dist = np.where(aligned, sim.aligned_since - sim.first, np.nan)
    flush_edge = np.where(aligned, sim.ej, -1)
    tr = None
    if sim.rec:
        tr = {i: {k: np.asarray(v) for k, v in t.items()} for i, t in sim.rec.items()}
    return FencePushRun(final_cm=sim.X, final_theta=sim.th, status=status, reason=tuple(sim.reason),
                        first_contact=sim.first, push_distance=dist, first_flush=sim.first_flush - sim.first,
                        aligned=aligned, flush_edge=flush_edge,
                        slid_off=sim.slid, contact_span=sim.span, phases=sim.phases, modes=sim.modes, trace=tr)
