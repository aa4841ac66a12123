"""Integration of quasi-static pushes over pusher advance, batched over worlds.

Two commanded motions are simulated:

* :func:`simulate_fence` -- a straight fence (front edge at angle ``alpha`` with
  its line of motion, moving along +x) pushing a polygonal part at a corner,
  until an edge lies flush against the fence (or the advance budget runs out);
* :func:`simulate_point` -- a point pusher on a polyline pushing a disk, with
  any number of encounters (contact, push, separation at grazing, later
  contacts), as in push-aside (section 5) and spiral herding (section 6).

The independent variable is the pusher's arc length ``s`` (unit speed). Each
world carries its own step ``ds``; steps use the Dormand-Prince 5(4) pair
with the embedded error estimate of the Dormand-Prince 5(4) pair (step rejected and shrunk when the error of
the pose exceeds ``tol``) and never cross an event: the step is cut so the
remaining rotation to a flush edge, the end of a polyline segment or the
grazing point is not overshot, and events are located by repeated shortening
(secant on the event function) down to ``event_tol``. After each step the
contact constraint is restored exactly (the CM is moved along the contact
normal), so the pose never drifts off the pusher.

Everything here uses only :mod:`simulator.quasistatic`; nothing from
:mod:`primitives` mechanics.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .ode import _A, _B5, _C, _E5, _GW, _KW, _KX
from .quasistatic import Mode, check_world, solve_prepared

__all__ = ["FenceRun", "PointRun", "simulate_fence", "simulate_point", "convex_hull_ccw", "rot", "dot2", "apply2"]



def rot(theta):
    """Rotation matrices (..., 2, 2) for angles ``theta``."""
    t = np.asarray(theta, dtype=float)
    c, s = np.cos(t), np.sin(t)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def dot2(x, v):
    """``x @ v`` for vectors ``v`` of length 2, computed elementwise.

    Unlike a BLAS product, the rounding of a row never depends on how many rows
    there are, so a world's result does not depend on the batch it is in.
    """
    return x[..., 0] * v[0] + x[..., 1] * v[1]


def apply2(x, m):
    """``x @ m`` for a 2x2 matrix ``m``, elementwise (see :func:`dot2`)."""
    return np.stack([x[..., 0] * m[0, 0] + x[..., 1] * m[1, 0], x[..., 0] * m[0, 1] + x[..., 1] * m[1, 1]], -1)


def _rotate(points, theta):
    """Rotate points (N,k,2) by per-world angles (N,)."""
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    x, y = points[..., 0], points[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], -1)


def convex_hull_ccw(poly) -> np.ndarray:
    """Convex hull vertices (counter-clockwise, no repeated or collinear vertices)."""
    pts = np.asarray(poly, dtype=float)
    pts = np.unique(np.round(pts, 15), axis=0)
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]

    def half(points):
        h = []
        for p in points:
            while len(h) >= 2 and ((h[-1][0] - h[-2][0]) * (p[1] - h[-2][1]) -
                                   (h[-1][1] - h[-2][1]) * (p[0] - h[-2][0])) <= 1e-14:
                h.pop()
            h.append(p)
        return h

    lower = half(pts)
    upper = half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


# =========================================================================== fence
@dataclass(frozen=True)
class FenceRun:
    """Result of :func:`simulate_fence` (one entry per world).

    Attributes
    ----------
    distance : (N,) fence advance from first contact until flush (``nan`` if not aligned).
    aligned : (N,) bool.
    rotation : (N,) signed rotation of the part (ccw positive, radians).
    final_theta : (N,) orientation at the end.
    final_cm : (N, 2) CM at the end, fence frame (initial CM at the origin).
    flush_vertex : (N,) hull index of the vertex that came flush beside the contact (-1 if none).
    contact_vertex : (N,) hull index of the initial contact vertex.
    modes : (N,) bit mask of contact modes seen (``1 << Mode``).
    steps : (N,) accepted steps.
    converged : (N,) bool -- every instantaneous solve converged.
    trace : dict or None -- per-step arrays for the recorded worlds (``s``, ``cm``, ``theta``, ``cor``, ``mode``).
    """

    distance: np.ndarray
    aligned: np.ndarray
    rotation: np.ndarray
    final_theta: np.ndarray
    final_cm: np.ndarray
    flush_vertex: np.ndarray
    contact_vertex: np.ndarray
    modes: np.ndarray
    steps: np.ndarray
    converged: np.ndarray
    hull: np.ndarray
    trace: dict | None = None


def _fence_geometry(hull, theta, nh, ah):
    """Contact vertex index, contact point and remaining ccw / cw rotations to a flush edge."""
    Vw = np.einsum("nij,mj->nmi", rot(theta), hull)           # (N,m,2)
    off = dot2(Vw, nh)                                        # (N,m)
    m = np.argmin(off, axis=1)
    M = hull.shape[0]
    idx = np.arange(len(theta))
    c = Vw[idx, m]
    rem_ccw = np.full(len(theta), np.inf)
    rem_cw = np.full(len(theta), np.inf)
    nb_ccw = np.full(len(theta), -1)
    nb_cw = np.full(len(theta), -1)
    for d in (1, -1):
        nb = (m + d) % M
        e = Vw[idx, nb] - c
        phi = np.arctan2(ah[0] * e[:, 1] - ah[1] * e[:, 0], dot2(e, ah))   # in [-pi, 0] when the neighbour is behind
        phi = np.where(phi > 0, np.where(phi > math.pi / 2, phi - 2 * math.pi, 0.0), phi)
        r_ccw = -phi
        r_cw = phi + math.pi
        better = r_ccw < rem_ccw
        rem_ccw = np.where(better, r_ccw, rem_ccw)
        nb_ccw = np.where(better, nb, nb_ccw)
        better = r_cw < rem_cw
        rem_cw = np.where(better, r_cw, rem_cw)
        nb_cw = np.where(better, nb, nb_cw)
    return m, c, off[idx, m], rem_ccw, rem_cw, nb_ccw, nb_cw


def simulate_fence(polygon, orientation, fence_angle, supports, loads, mu, max_advance=None,
                   tol: float = 1e-6, event_tol: float = 1e-10, record=None, max_steps: int = 20000,
                   method: str = "auto") -> FenceRun:
    """Push polygonal parts with a straight fence until an edge is flush (vectorised over worlds).

    With a fence the contact geometry depends on the orientation alone, so the
    motion is the ODE ``dθ/ds = ω(θ)``, ``dX/ds = v(θ)``. ``method="stepping"``
    integrates it in the advance ``s`` (Dormand-Prince with event location);
    ``method="quadrature"`` integrates the inverse, ``s = ∫ dθ/|ω(θ)|`` and
    ``X = ∫ v/|ω| dθ``, from the initial orientation to the flush orientation
    (known exactly) by adaptive Gauss-Kronrod (G7-K15, panels bisected until
    ``|K15 - G7| <= tol`` relative), vectorised over all worlds and nodes in
    one solve per round. ``"auto"`` uses quadrature and falls back to stepping
    for the worlds where the rotation sense changes, the rotation stalls
    (``|ω|`` below ``1e-9`` per unit advance: a possible translation), the budget
    ``max_advance`` ends before alignment, or a trace is recorded.

    Parameters
    ----------
    polygon : (n, 2) array_like
        The part in its own frame, CM at the origin.
    orientation : float or (N,) array_like
        Part orientation(s) in the fence frame (fence moving along +x).
    fence_angle : float
        Angle ``alpha`` in (0, pi) of the fence's front edge with its line of
        motion; the inward normal is ``(sin alpha, -cos alpha)``.
    supports : (N, k, 2) array_like
        Support points in the part frame.
    loads : (N, k) array_like
        Loads (centroid at the CM).
    mu : float or (N,) array_like
        Pusher-part friction of each world.
    max_advance : float or (N,) array_like, optional
        Advance budget, one for all worlds or one per world (default ``200 x``
        the circumradius). Each world's run depends on its own budget only.
    tol : float
        Local error tolerance of a step (pose, in units of the circumradius and radians).
    event_tol : float
        A flush edge is declared when the remaining rotation is below this (radians).
    record : sequence of int, optional
        Worlds whose full trajectories are returned in ``trace``.

    Returns
    -------
    FenceRun

    Examples
    --------
    A square pushed by a frictionless fence at a corner turns flush:

    >>> sq = [(-1, -1), (1, -1), (1, 1), (-1, 1)]
    >>> W = [[(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]]
    >>> r = simulate_fence(sq, 0.3, math.pi / 2, W, [[0.25] * 4], 0.0)
    >>> bool(r.aligned[0]), round(float(r.rotation[0]) + 0.3, 6) in (0.0, -0.0)
    (True, True)
    """
    if method not in ("auto", "quadrature", "stepping"):
        from primitives.errors import InputError

        raise InputError("method", f"must be 'auto', 'quadrature' or 'stepping', got {method!r}")
    if method == "stepping" or record:
        return _fence_stepping(polygon, orientation, fence_angle, supports, loads, mu, max_advance,
                               min(tol, 1e-9), event_tol, record, max_steps)
    return _fence_quadrature(polygon, orientation, fence_angle, supports, loads, mu, max_advance, tol,
                             event_tol, max_steps)




def _fence_inputs(polygon, orientation, fence_angle, supports, loads, mu, max_advance):
    """Validated, broadcast inputs shared by the fence integrators.

    Returns ``(hull, a, W, P, N, theta0, mu, alpha, n_hat, alpha_hat, s_max)`` (``s_max`` per world).
    """
    from primitives.errors import InputError

    hull = convex_hull_ccw(polygon)
    a = float(np.max(np.hypot(hull[:, 0], hull[:, 1])))
    W = np.asarray(supports, dtype=float)
    if W.ndim == 2:
        W = W[None]
    P = np.asarray(loads, dtype=float)
    if P.ndim == 1:
        P = P[None]
    N = P.shape[0]
    if W.shape[:2] != P.shape:
        raise InputError("supports", f"shape {W.shape} does not match loads {P.shape}")
    theta0 = np.broadcast_to(np.asarray(orientation, dtype=float), (N,)).copy()
    mu = np.broadcast_to(np.asarray(mu, dtype=float), (N,)).copy()
    W = np.broadcast_to(W, (N,) + W.shape[1:])
    W, P, mu = check_world(W, P, mu)
    al = float(fence_angle)
    if not (0.0 < al < math.pi):
        raise InputError("fence_angle", f"must lie in (0, pi), got {al}")
    nh = np.array([math.sin(al), -math.cos(al)])
    ah = np.array([math.cos(al), math.sin(al)])
    if max_advance is None:
        smax = np.full(N, 200.0 * a)
    else:
        smax = np.broadcast_to(np.asarray(max_advance, dtype=float), (N,)).copy()
        if np.any(np.isnan(smax)):
            raise InputError("max_advance", "must not be nan")
    return hull, a, W, P, N, theta0, mu, al, nh, ah, smax


def _fence_quadrature(polygon, orientation, fence_angle, supports, loads, mu, max_advance, tol, event_tol,
                      max_steps, panels: int = 4, rounds: int = 12):
    hull, a, W, P, N, theta0, mu_, al, nh, ah, smax = _fence_inputs(
        polygon, orientation, fence_angle, supports, loads, mu, max_advance)

    def motion(idx, th):
        _, c, _, _, _, _, _ = _fence_geometry(hull, th, nh, ah)
        return solve_prepared(_rotate(W[idx], th), P[idx], c, np.broadcast_to(nh, c.shape),
                            np.broadcast_to(np.array([1.0, 0.0]), c.shape), mu_[idx])

    m0, c0, d0, rccw, rcw, nbccw, nbcw = _fence_geometry(hull, theta0, nh, ah)
    mo0 = motion(np.arange(N), theta0)
    om0 = mo0.twist[:, 2]
    sense = np.sign(om0)
    span = np.where(sense > 0, rccw, np.where(sense < 0, rcw, 0.0))
    flush_nb = np.where(sense > 0, nbccw, nbcw)
    fallback = (np.abs(om0) <= 1e-9) | ~mo0.converged
    already = (span <= event_tol) & ~fallback
    # panels: world index, start and width (in rotation magnitude from theta0)
    work = np.nonzero(~fallback & ~already)[0]
    pw = np.repeat(work, panels)
    pa = np.tile(np.arange(panels), work.size) * np.repeat(span[work] / panels, panels)
    pb = pa + np.repeat(span[work] / panels, panels)
    dist = np.zeros(N)
    disp = np.zeros((N, 2))
    modes = np.zeros(N, dtype=np.int64)
    modes |= (1 << mo0.mode)
    conv = mo0.converged.copy()
    bad = fallback.copy()
    calls = 0
    for rd in range(rounds + 1):
        if pw.size == 0:
            break
        half = 0.5 * (pb - pa)
        mid = 0.5 * (pa + pb)
        u = mid[:, None] + half[:, None] * _KX[None]          # rotation magnitude at the nodes
        th = theta0[pw][:, None] + sense[pw][:, None] * u
        idx = np.repeat(pw, 15)
        mo = motion(idx, th.reshape(-1))
        calls += 1
        om = mo.twist[:, 2].reshape(-1, 15)
        v = mo.twist[:, :2].reshape(-1, 15, 2)
        np.bitwise_or.at(modes, idx, (1 << mo.mode))
        np.logical_and.at(conv, idx, mo.converged)
        wrong = np.any(np.sign(om) != sense[pw][:, None], axis=1) | np.any(np.abs(om) <= 1e-9, axis=1)
        bad[pw[wrong]] = True
        inv = 1.0 / np.where(np.abs(om) > 0, np.abs(om), np.inf)
        K = half * np.einsum("pj,j->p", inv, _KW)
        G = half * np.einsum("pj,j->p", inv, _GW)
        KX = half[:, None] * np.einsum("pj,pjk->pk", inv * _KW, v)
        err = np.abs(K - G)
        # accept a panel when its error is small against its world's total (estimated from this round)
        tot = np.zeros(N)
        np.add.at(tot, pw, K)
        est = np.maximum(tot[pw], dist[pw] + 1e-300)
        share = np.maximum((pb - pa) / np.maximum(span[pw], 1e-300), 1e-12)
        okp = (err <= tol * share * np.maximum(est, 1e-12 * a)) | (rd == rounds) | (half <= 1e-13)
        okp |= bad[pw]
        np.add.at(dist, pw[okp], K[okp])
        np.add.at(disp, pw[okp], KX[okp])
        # bisect the rest
        r_ = ~okp
        pw = np.repeat(pw[r_], 2)
        na, nb = pa[r_], pb[r_]
        nm = 0.5 * (na + nb)
        pa = np.stack([na, nm], 1).reshape(-1)
        pb = np.stack([nm, nb], 1).reshape(-1)
    aligned = ~bad
    over = aligned & (dist > smax)
    redo = bad | over
    dist = np.where(aligned, dist, np.nan)
    final_theta = theta0 + np.where(aligned, sense * span, 0.0)
    final_cm = disp.copy()
    # restore the normal coordinate exactly: n.(X + c) = d0 + s sin(alpha)
    if aligned.any():
        _, cF, _, _, _, _, _ = _fence_geometry(hull, final_theta, nh, ah)
        gap = dot2(final_cm + cF, nh) - (d0 + np.nan_to_num(dist) * math.sin(al))
        final_cm = np.where(aligned[:, None], final_cm - gap[:, None] * nh, final_cm)
    run = FenceRun(distance=dist, aligned=aligned & ~over, rotation=final_theta - theta0, final_theta=final_theta,
                   final_cm=final_cm, flush_vertex=np.where(aligned, flush_nb, -1), contact_vertex=m0,
                   modes=modes, steps=np.full(N, calls), converged=conv, hull=hull, trace=None)
    if redo.any():
        j = np.nonzero(redo)[0]
        sub = _fence_stepping(polygon, theta0[j], fence_angle, W[j], P[j], mu_[j], smax[j], min(tol, 1e-9),
                              event_tol, None, max_steps)
        fields = {}
        for name in ("distance", "aligned", "rotation", "final_theta", "final_cm", "flush_vertex", "modes",
                     "steps", "converged"):
            arr = np.array(getattr(run, name), copy=True)
            arr[j] = getattr(sub, name)
            fields[name] = arr
        run = FenceRun(contact_vertex=m0, hull=hull, trace=None, **fields)
    return run


def _fence_stepping(polygon, orientation, fence_angle, supports, loads, mu, max_advance, tol, event_tol, record,
                    max_steps) -> FenceRun:
    hull, a, W, P, N, theta0, mu, al, nh, ah, smax = _fence_inputs(
        polygon, orientation, fence_angle, supports, loads, mu, max_advance)
    vp = np.array([1.0, 0.0])

    m0, c0, d0, _, _, _, _ = _fence_geometry(hull, theta0, nh, ah)
    theta = theta0.copy()
    X = np.zeros((N, 2))
    s = np.zeros(N)
    ds = np.full(N, 0.1 * a)
    active = np.ones(N, dtype=bool)
    aligned = np.zeros(N, dtype=bool)
    flush = np.full(N, -1)
    modes = np.zeros(N, dtype=np.int64)
    steps = np.zeros(N, dtype=np.int64)
    conv = np.ones(N, dtype=bool)
    rec = list(record) if record is not None else []
    trace = {int(i): {"s": [0.0], "cm": [X[i].copy()], "theta": [theta[i]], "cor": [], "mode": []} for i in rec}

    def rhs(ii, th):
        _, c, _, _, _, _, _ = _fence_geometry(hull, th, nh, ah)
        Wr = _rotate(W[ii], th)
        mo = solve_prepared(Wr, P[ii], c, np.broadcast_to(nh, c.shape), np.broadcast_to(vp, c.shape), mu[ii])
        return mo

    for _ in range(max_steps):
        ii = np.nonzero(active)[0]
        if ii.size == 0:
            break
        th = theta[ii]
        mo1 = rhs(ii, th)
        f1 = mo1.twist
        modes[ii] |= (1 << mo1.mode)
        conv[ii] &= mo1.converged
        _, _, _, rccw, rcw, nbccw, nbcw = _fence_geometry(hull, th, nh, ah)
        om1 = f1[:, 2]
        rem = np.where(om1 > 0, rccw, np.where(om1 < 0, rcw, np.inf))
        # already flush?
        now = rem <= event_tol
        h = np.minimum(ds[ii], smax[ii] - s[ii])
        with np.errstate(divide="ignore"):
            hev = np.where(np.abs(om1) > 0, rem / np.abs(om1), np.inf)
        h = np.minimum(h, np.maximum(hev, 1e-15 * a))
        # Dormand-Prince stages (theta only drives the geometry; the CM follows)
        ks = [f1]
        mos = []
        for st in range(1, 6):
            dth = h * sum(_A[st][j] * ks[j][:, 2] for j in range(st))
            mo = rhs(ii, th + dth)
            mos.append(mo)
            ks.append(mo.twist)
        incr = h[:, None] * sum(_B5[j] * ks[j] for j in range(6))
        thn = th + incr[:, 2]
        mo7 = rhs(ii, thn)
        mos.append(mo7)
        ks.append(mo7.twist)
        err = h[:, None] * sum(_E5[j] * ks[j] for j in range(7))
        stage_conv = np.logical_and.reduce([m_.converged for m_ in mos])
        en = np.maximum(np.hypot(err[:, 0], err[:, 1]) / a, np.abs(err[:, 2]))
        ok = (en <= tol) | (h <= 1e-12 * a)
        # do not overshoot the flush event: remaining rotation after the step
        _, _, _, rccw2, rcw2, _, _ = _fence_geometry(hull, thn, nh, ah)
        dth = incr[:, 2]
        over = ((om1 > 0) & (dth > rem + event_tol)) | ((om1 < 0) & (-dth > rem + event_tol))
        ok &= ~over | (h <= 1e-14 * a)
        ok &= ~now
        # accept
        acc = ii[ok]
        theta[acc] = thn[ok]
        s[acc] = s[acc] + h[ok]
        X[acc] = X[acc] + incr[ok, :2]
        steps[acc] += 1
        conv[acc] &= stage_conv[ok]
        # restore the contact constraint: n.(X + c) = d0 + s sin(alpha)
        if acc.size:
            _, cA, _, _, _, _, _ = _fence_geometry(hull, theta[acc], nh, ah)
            gap = dot2(X[acc] + cA, nh) - (d0[acc] + s[acc] * math.sin(al))
            X[acc] -= gap[:, None] * nh
        # step-size update (standard controller, order 5)
        fac = np.clip(0.9 * (tol / np.maximum(en, 1e-300)) ** 0.2, 0.2, 5.0)
        newds = np.where(ok, np.maximum(h, ds[ii]) * fac, h * np.minimum(fac, 0.5))
        newds = np.where(over & ~ok, 0.5 * h, newds)
        ds[ii] = np.clip(newds, 1e-14 * a, 1.0 * a)
        # events
        rem_after = np.where(om1 > 0, rccw2, rcw2)
        hit = now | (ok & (rem_after <= event_tol))
        nb = np.where(om1 > 0, nbccw, nbcw)
        aligned[ii[hit]] = True
        flush[ii[hit]] = nb[hit]
        out = s[ii] >= smax[ii] - 1e-12 * a
        active[ii[hit | out]] = False
        for i in rec:
            if i in set(acc.tolist()):
                t = trace[int(i)]
                j = int(np.nonzero(ii == i)[0][0])
                t["s"].append(float(s[i]))
                t["cm"].append(X[i].copy())
                t["theta"].append(float(theta[i]))
                t["cor"].append(mo1.cor[j].copy())
                t["mode"].append(int(mo1.mode[j]))
    dist = np.where(aligned, s, np.nan)
    tr = None
    if rec:
        tr = {i: {k: np.asarray(v) for k, v in t.items()} for i, t in trace.items()}
    return FenceRun(distance=dist, aligned=aligned, rotation=theta - theta0, final_theta=theta, final_cm=X,
                    flush_vertex=flush, contact_vertex=m0, modes=modes, steps=steps, converged=conv,
                    hull=hull, trace=tr)


# =========================================================================== point pusher / disk
@dataclass(frozen=True)
class PointRun:
    """Result of :func:`simulate_point` (one entry per world).

    Attributes
    ----------
    final_cm : (N, 2) disk centre at the end of the path (world frame).
    final_theta : (N,) disk orientation at the end.
    rotation : (N,) total signed rotation (ccw positive).
    encounters : (N,) number of contacts.
    contact_length : (N,) total pusher advance while in contact.
    first_encounter_length : (N,) pusher advance during the first encounter.
    first_encounter_rotation : (N,) signed rotation during the first encounter.
    first_encounter_done : (N,) bool -- the first encounter ended by separation.
    min_clearance : (N,) smallest ``|P - X| - a`` over the non-contact path samples (>= 0 if no penetration).
    max_dist : (N,) largest distance of the centre from ``origin`` seen (for herding).
    modes, steps, converged, trace : as in :class:`FenceRun`.
    finished : (N,) bool -- the world reached the end of the path (False: the step limit stopped it).
    """

    final_cm: np.ndarray
    final_theta: np.ndarray
    rotation: np.ndarray
    encounters: np.ndarray
    contact_length: np.ndarray
    first_encounter_length: np.ndarray
    first_encounter_rotation: np.ndarray
    first_encounter_done: np.ndarray
    max_dist: np.ndarray
    modes: np.ndarray
    steps: np.ndarray
    converged: np.ndarray
    finished: np.ndarray | None = None
    trace: dict | None = None


def _next_contact(path, cum, seg, s, X, a, eps, chunk: int = 256):
    """Next arc length >= s at which the pusher enters the disk (inf if none).

    The segments ahead of each world are tested in vectorised chunks (256 segments, doubling up to
    16384 while nothing is found); the test of one segment is elementwise, so a world's answer does
    not depend on the other worlds or on the chunking.
    """
    N = len(s)
    out = np.full(N, np.inf)
    segout = np.full(N, -1)
    nseg = len(path) - 1
    start = seg.copy()
    todo = start < nseg
    C = int(chunk)
    while todo.any():
        ii = np.nonzero(todo)[0]
        js = start[ii][:, None] + np.arange(C)[None, :]
        valid = js < nseg
        j = np.minimum(js, nseg - 1)
        A = path[j]
        d = path[j + 1] - A
        L = np.hypot(d[..., 0], d[..., 1])
        u = d / L[..., None]
        w = A - X[ii][:, None, :]
        b = w[..., 0] * u[..., 0] + w[..., 1] * u[..., 1]
        cc = w[..., 0] * w[..., 0] + w[..., 1] * w[..., 1] - a * a
        disc = b * b - cc
        root = np.sqrt(np.maximum(disc, 0.0))
        t_in = -b - root
        t_out = -b + root
        t0 = np.maximum(s[ii][:, None] - cum[j], 0.0)
        # entering root ahead of t0 (or already inside and moving inwards at t0)
        inside = (cc < 0) & (t0 < t_out - eps)
        tin = np.where(disc > 0, t_in, np.inf)
        cand = np.where(tin >= t0 - eps, np.maximum(tin, t0), np.where(inside & (tin < t0) & (t0 < -b), t0, np.inf))
        okc = valid & (disc > 0) & (cand <= L) & np.isfinite(cand)
        cf = np.where(np.isfinite(cand), cand, 0.0)
        Pc = A + cf[..., None] * u
        rel = X[ii][:, None, :] - Pc
        okc &= (rel[..., 0] * u[..., 0] + rel[..., 1] * u[..., 1]) > eps
        hit = okc.any(axis=1)
        first = np.argmax(okc, axis=1)
        r = np.nonzero(hit)[0]
        jh = j[r, first[r]]
        out[ii[r]] = cum[jh] + cand[r, first[r]]
        segout[ii[r]] = jh
        todo[ii[r]] = False
        miss = ii[~hit]
        start[miss] += C
        todo[miss] &= start[miss] < nseg
        C = min(2 * C, 16384)
    return out, segout


def simulate_point(radius, path, centers, orientations, supports, loads, mu, origin=(0.0, 0.0),
                   tol: float = 1e-7, event_tol: float = 1e-11, record=None, max_steps: int = 200000,
                   stop_after_first: bool = False, progress=None, support_policy=None) -> PointRun:
    """Push disks with a point moving along a polyline (vectorised over worlds).

    Parameters
    ----------
    radius : float
        Disk radius ``a``.
    path : (M, 2) array_like
        Pusher polyline, world frame, traversed at unit speed.
    centers : (N, 2) array_like
        Initial disk centres (CM), world frame.
    orientations : float or (N,) array_like
        Initial disk orientations.
    supports, loads : (N, k, 2), (N, k)
        Support points (disk frame) and loads of each world.
    mu : float or (N,) array_like
        Pusher-disk friction.
    origin : (2,)
        Point from which ``max_dist`` is measured (the spiral centre).
    stop_after_first : bool
        Stop each world when its first encounter ends.
    progress : callable, optional
        Called about every 0.5 s with the fraction of the path's length the worlds have covered (their mean).
    support_policy : callable, optional
        ``policy(idx, X, theta, contact, normal, pusher_direction) -> (supports, loads, mu)``: world-aligned
        supports and a friction that may change with the state (adversarial worlds, :mod:`simulator.policy`);
        ``supports``/``loads``/``mu`` are then ignored.

    Returns
    -------
    PointRun

    Examples
    --------
    A frictionless point grazing past a disk pushes it aside without turning it:

    >>> import numpy as np
    >>> W = [[(0.5, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.0, -0.5)]]
    >>> r = simulate_point(1.0, [(-3, 0.5), (3, 0.5)], [(0, 0)], 0.0, W, [[0.25] * 4], 0.0)
    >>> abs(float(r.rotation[0])) < 1e-9, abs(float(r.final_cm[0, 1]) + 0.5) < 1e-7
    (True, True)
    """
    from primitives.errors import InputError

    a = float(radius)
    path = np.asarray(path, dtype=float)
    if path.ndim != 2 or path.shape[1] != 2 or len(path) < 2:
        raise InputError("path", "must be an (M, 2) polyline with M >= 2")
    seglen = np.linalg.norm(np.diff(path, axis=0), axis=1)
    keep = np.concatenate([[True], seglen > 0])
    path = path[keep]
    seglen = np.linalg.norm(np.diff(path, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seglen)])
    Ltot = cum[-1]
    nseg = len(seglen)
    X = np.array(np.broadcast_to(np.asarray(centers, dtype=float), (len(np.atleast_2d(loads)), 2)))
    N = len(X)
    W = np.asarray(supports, dtype=float).reshape(N, -1, 2)
    P = np.asarray(loads, dtype=float).reshape(N, -1)
    theta = np.broadcast_to(np.asarray(orientations, dtype=float), (N,)).copy()
    theta0 = theta.copy()
    mu = np.broadcast_to(np.asarray(mu, dtype=float), (N,)).copy()
    W, P, mu = check_world(W, P, mu)
    origin = np.asarray(origin, dtype=float)

    s = np.zeros(N)
    seg = np.zeros(N, dtype=int)
    contact = np.zeros(N, dtype=bool)
    active = np.ones(N, dtype=bool)
    ds = np.full(N, 0.1 * a)
    enc = np.zeros(N, dtype=np.int64)
    clen = np.zeros(N)
    first_len = np.full(N, np.nan)
    first_rot = np.full(N, np.nan)
    first_done = np.zeros(N, dtype=bool)
    enc_s0 = np.zeros(N)
    enc_th0 = np.zeros(N)
    maxd = np.linalg.norm(X - origin, axis=1)
    modes = np.zeros(N, dtype=np.int64)
    steps = np.zeros(N, dtype=np.int64)
    conv = np.ones(N, dtype=bool)
    rec = [int(i) for i in (record or [])]
    trace = {i: {"s": [0.0], "cm": [X[i].copy()], "theta": [theta[i]], "pusher": [path[0].copy()],
                 "cor": [np.array([np.nan, np.nan])], "mode": [int(Mode.SEPARATE)]} for i in rec}
    eps = 1e-12 * a

    def pusher_at(ss, sg):
        u = (path[sg + 1] - path[sg]) / seglen[sg][:, None]
        return path[sg] + (ss - cum[sg])[:, None] * u, u

    def rhs(ii, Xc, th, ss, sg):
        Pp, u = pusher_at(ss, sg)
        c = Pp - Xc
        nn = -c / np.linalg.norm(c, axis=1)[:, None]
        if support_policy is not None:
            Wr, Pk, mk = support_policy(ii, Xc, th, c, nn, u)
            return solve_prepared(Wr, Pk, c, nn, u, mk), nn, u
        Wr = _rotate(W[ii], th)
        return solve_prepared(Wr, P[ii], c, nn, u, mu[ii]), nn, u

    # first-same-as-last: the motion at a world's current state, kept from its last step (the final
    # stage of an accepted step is evaluated at the accepted state; a rejected step keeps its state)
    # and invalid when the state changes otherwise (new contact, new segment).
    k_ok = np.zeros(N, dtype=bool)
    k_tw = np.zeros((N, 3))
    k_mode = np.zeros(N, dtype=np.int64)
    k_conv = np.ones(N, dtype=bool)
    k_cor = np.zeros((N, 2))
    k_nn = np.zeros((N, 2))
    k_u = np.zeros((N, 2))

    t_last = time.monotonic()
    for _ in range(max_steps):
        if progress is not None and time.monotonic() - t_last > 0.5:
            t_last = time.monotonic()
            progress(float(np.mean(np.where(active, s, Ltot))) / max(Ltot, 1e-300))
        # worlds out of contact: jump to the next contact
        free = active & ~contact
        if free.any():
            ii = np.nonzero(free)[0]
            snext, sgn = _next_contact(path, cum, seg[ii], s[ii], X[ii], a, eps)
            done = ~np.isfinite(snext)
            active[ii[done]] = False
            s[ii[done]] = Ltot
            go = ii[~done]
            s[go] = snext[~done]
            seg[go] = sgn[~done]
            contact[go] = True
            k_ok[go] = False
            enc[go] += 1
            enc_s0[go] = s[go]
            enc_th0[go] = theta[go]
            for i in rec:
                if i in set(go.tolist()):
                    t = trace[i]
                    Pp, _ = pusher_at(s[[i]], seg[[i]])
                    t["s"].append(float(s[i])); t["cm"].append(X[i].copy()); t["theta"].append(float(theta[i]))
                    t["pusher"].append(Pp[0].copy()); t["cor"].append(np.array([np.nan, np.nan]))
                    t["mode"].append(int(Mode.SEPARATE))
        ii = np.nonzero(active & contact)[0]
        if ii.size == 0:
            if not active.any():
                break
            continue
        Xc, th, ss, sg = X[ii], theta[ii], s[ii], seg[ii]
        new = ~k_ok[ii]
        if new.any():
            jn = ii[new]
            mo, nnj, uj = rhs(jn, Xc[new], th[new], ss[new], sg[new])
            k_tw[jn], k_mode[jn], k_conv[jn], k_cor[jn], k_nn[jn], k_u[jn] = (
                mo.twist, mo.mode, mo.converged, mo.cor, nnj, uj)
        f1, mode1, conv1, cor1, nn1, u1 = k_tw[ii], k_mode[ii], k_conv[ii], k_cor[ii], k_nn[ii], k_u[ii]
        modes[ii] |= (1 << mode1)
        conv[ii] &= conv1
        g1 = np.einsum("ni,ni->n", nn1, u1)       # normal approach speed, > 0 while pushing
        sep_now = g1 <= event_tol
        h = np.minimum(ds[ii], cum[sg + 1] - ss)
        h = np.maximum(h, 0.0)
        # Newton prediction of the grazing point: dg/ds = u . (w - n (n . w))/a with w = v_cm - u
        wrel = f1[:, :2] - u1
        dg = np.einsum("ni,ni->n", u1, wrel - nn1 * np.einsum("ni,ni->n", nn1, wrel)[:, None]) / a
        with np.errstate(divide="ignore", invalid="ignore"):
            hg = np.where(dg < 0, g1 / -dg * (1 + 1e-9) + 1e-12 * a, np.inf)
        h = np.minimum(h, hg)
        ks = [f1]
        stage_ok = conv1.copy()
        for st in range(1, 6):
            dX = h[:, None] * sum(_A[st][j] * ks[j] for j in range(st))
            mo, _, _ = rhs(ii, Xc + dX[:, :2], th + dX[:, 2], ss + _C[st] * h, sg)
            stage_ok &= mo.converged
            ks.append(mo.twist)
        incr = h[:, None] * sum(_B5[j] * ks[j] for j in range(6))
        Xn = Xc + incr[:, :2]
        thn = th + incr[:, 2]
        sn = ss + h
        # restore |P - X| = a along the normal
        Pn, un = pusher_at(sn, sg)
        dvec = Xn - Pn
        dist = np.linalg.norm(dvec, axis=1)
        Xn = Pn + dvec * (a / dist)[:, None]
        mo4, nn4, u4 = rhs(ii, Xn, thn, sn, sg)
        stage_ok &= mo4.converged
        ks.append(mo4.twist)
        err = h[:, None] * sum(_E5[j] * ks[j] for j in range(7))
        en = np.maximum(np.hypot(err[:, 0], err[:, 1]) / a, np.abs(err[:, 2]))
        g4 = np.einsum("ni,ni->n", nn4, un)
        # overshooting grazing: the normal speed would turn negative (beyond the event tolerance)
        over = g4 < -1e-9
        ok = ((en <= tol) | (h <= 1e-13 * a)) & ~sep_now & (~over | (h <= 1e-15 * a))
        acc = ii[ok]
        X[acc] = Xn[ok]
        theta[acc] = thn[ok]
        s[acc] = sn[ok]
        k_tw[acc], k_mode[acc], k_conv[acc], k_cor[acc], k_nn[acc], k_u[acc] = (
            mo4.twist[ok], mo4.mode[ok], mo4.converged[ok], mo4.cor[ok], nn4[ok], u4[ok])
        k_ok[ii] = True
        clen[acc] += h[ok]
        steps[acc] += 1
        conv[acc] &= stage_ok[ok]
        maxd[acc] = np.maximum(maxd[acc], np.linalg.norm(X[acc] - origin, axis=1))
        fac = np.clip(0.9 * (tol / np.maximum(en, 1e-300)) ** 0.2, 0.2, 5.0)
        newds = np.where(ok, np.maximum(h, ds[ii]) * fac, h * np.minimum(fac, 0.5))
        # secant towards the grazing point when overshooting
        with np.errstate(divide="ignore", invalid="ignore"):
            sec = h * g1 / (g1 - g4)
        newds = np.where(over & ~ok, np.clip(sec * (1 + 1e-10) + 1e-12 * a, 0.01 * h, h), newds)
        # approaching grazing: keep steps short relative to the remaining normal speed
        ds[ii] = np.clip(newds, 1e-15 * a, 1.0 * a)
        # segment end reached: move to the next segment (contact persists if still pushing)
        endseg = ok & (s[ii] >= cum[sg + 1] - 1e-14 * (1 + cum[sg + 1]))
        nxt = ii[endseg]
        seg[nxt] = np.minimum(seg[nxt] + 1, nseg)
        k_ok[nxt] = False
        finished = ii[endseg & (seg[ii] >= nseg)]
        # separation: grazing reached (or the pusher turned away)
        sep = sep_now | (ok & (g4 <= 1e-9) & ~endseg)
        # a segment change may turn the pusher away as well
        if nxt.size:
            live = nxt[seg[nxt] < nseg]
            if live.size:
                Pp, u = pusher_at(s[live], seg[live])
                gg = np.einsum("ni,ni->n", X[live] - Pp, u)
                turned = live[gg <= event_tol]
                sep_idx = turned
            else:
                sep_idx = np.zeros(0, dtype=int)
        else:
            sep_idx = np.zeros(0, dtype=int)
        sep_w = np.concatenate([ii[sep], sep_idx, finished])
        if sep_w.size:
            sep_w = np.unique(sep_w)
            firsts = sep_w[(enc[sep_w] == 1) & np.isnan(first_len[sep_w])]
            first_len[firsts] = s[firsts] - enc_s0[firsts]
            first_rot[firsts] = theta[firsts] - enc_th0[firsts]
            first_done[firsts] = np.isin(firsts, np.concatenate([ii[sep], sep_idx]))
            contact[sep_w] = False
            # step past the tangency so the next contact search does not find it again
            if stop_after_first:
                active[firsts] = False
        active[finished] = False
        for i in rec:
            if i in set(acc.tolist()):
                t = trace[i]
                j = int(np.nonzero(ii == i)[0][0])
                Pp, _ = pusher_at(s[[i]], np.minimum(seg[[i]], nseg - 1))
                t["s"].append(float(s[i])); t["cm"].append(X[i].copy()); t["theta"].append(float(theta[i]))
                t["pusher"].append(Pp[0].copy()); t["cor"].append(X[i] + cor1[j])
                t["mode"].append(int(mode1[j]))
    # worlds still in contact when the path ended
    open_ = np.isnan(first_len) & (enc >= 1)
    first_len[open_] = s[open_] - enc_s0[open_]
    first_rot[open_] = theta[open_] - enc_th0[open_]
    tr = None
    if rec:
        tr = {i: {k: np.asarray(v) for k, v in t.items()} for i, t in trace.items()}
    return PointRun(final_cm=X, final_theta=theta, rotation=theta - theta0, encounters=enc, contact_length=clen,
                    first_encounter_length=first_len, first_encounter_rotation=first_rot,
                    first_encounter_done=first_done, max_dist=maxd, modes=modes, steps=steps,
                    converged=conv, finished=~active, trace=tr)
