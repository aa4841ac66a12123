"""Instantaneous quasi-static motion of a pushed part, batched over many worlds.

This module is the simulator's mechanics. It is derived here from first
principles and shares no code with :mod:`primitives` (the bounds it attacks).

Model
-----
A rigid part slides on a table. Its weight rests on ``k`` support points
``w_i`` (part frame, CM at the origin, axes aligned with the world) with loads
``p_i >= 0``. Coulomb friction with the table opposes the sliding direction at
every support point: a point moving with velocity ``v_i`` receives the force
``-mu_s p_i v_i/|v_i|`` (eq. set of Peshkin & Sanderson, section 2). A pusher
touches the part at the contact point ``c`` with inward normal ``n`` (the
direction in which the pusher can push) and moves with velocity ``v_p``; the
contact has Coulomb friction ``mu`` (``nu = atan(mu)``, eq. 3).

Write the twist by the velocity ``v_c`` of the part's material point at ``c``
and its angular velocity ``omega``: ``v_i = v_c + omega perp(w_i - c)``. The
table's dissipation ``D(v_c, omega) = sum_i p_i |v_i|`` is convex and positively
homogeneous, and quasi-static balance with an applied force ``F`` at ``c`` is the
optimality condition of a dissipation minimum (maximum dissipation):

* the force balance is ``F = mu_s sum_i p_i v_i/|v_i|`` (the gradient of ``D``
  with respect to ``v_c``), and
* the moment balance about ``c`` is ``0 = dD/domega = sum_i p_i perp(w_i - c)
  . v_i/|v_i|``.

Let ``h(v_c) = min_omega D(v_c, omega)``: it is convex (a partial minimum of a
convex function over an affine fibre) and homogeneous, so it is the support
function of a symmetric convex set ``K`` of contact forces, and ``F(v_c) =
grad h`` is the point of ``K`` whose outward normal is ``v_c``. As the
direction of ``v_c`` turns counter-clockwise the polar angle of ``F(v_c)``
turns counter-clockwise too (monotone), so the contact mode is unique:

* **stick** (``v_c = v_p``): valid when the angle between ``F(v_p)`` and ``n``
  lies in ``[-nu, nu]`` (the friction cone of section 3.2);
* otherwise **slip**: the force lies on the violated edge of the cone, at
  angle ``+nu`` or ``-nu`` from ``n`` (section 3.4), and the twist is the
  minimiser of ``D`` subject to ``F . v_c = 1`` rescaled so that the normal
  velocity of the contact equals the pusher's, ``n . v_c = n . v_p``.
  Monotonicity makes the contact slip against the friction force.

The stick problem is one-dimensional and convex in ``omega``; it is solved by a
safeguarded Newton iteration inside a bracket (bisection when Newton leaves
it), so kinks of ``D`` (the COR at a support point) are handled exactly. The
slip problem is two-dimensional and convex; it is solved by iteratively
re-weighted least squares (a majorise-minimise scheme, monotone) polished by
Newton steps, and the only non-smooth minimisers -- the COR exactly at a
support point ``w_j``, where static friction at ``w_j`` takes any value of norm
``<= p_j`` (see ``cor-locus-notes.md``) -- are detected by an exact
sub-gradient test.

Contact modes follow the paper's sketch frame (pusher moving along +x): the
part *slips up* when its contact point moves to the left of the pusher's
motion relative to the pusher (``cross(v_p, v_c - v_p) > 0``), *slips down*
otherwise.
"""
from __future__ import annotations

import enum
import os
from dataclasses import dataclass

import numpy as np

__all__ = ["Mode", "Motion", "solve_motion", "solve_prepared", "check_world", "cor_of_twist", "use_compiled"]

try:  # the compiled per-world port (built with the package; SENSORLESS_NO_EXT=1 skips it, at build or run time)
    if os.environ.get("SENSORLESS_NO_EXT"):
        raise ImportError("SENSORLESS_NO_EXT is set")
    from . import _quasistatic as _compiled
except ImportError:  # pragma: no cover - no compiler at install time
    _compiled = None
_kernel = _compiled


def use_compiled(flag: bool) -> bool:
    """Switch between the compiled solve and the numpy reference (returns the previous setting).

    Both implement the same algorithm; the tests compare them. Without the compiled module the numpy
    version is always used.
    """
    global _kernel
    prev = _kernel is not None
    _kernel = _compiled if flag else None
    return prev


class Mode(enum.IntEnum):
    """Contact mode at the pusher."""

    STICK = 0
    SLIP_UP = 1
    SLIP_DOWN = 2
    SEPARATE = 3


@dataclass(frozen=True)
class Motion:
    """Result of :func:`solve_motion` (one row per world).

    Attributes
    ----------
    twist : (N, 3) ndarray
        ``(vx, vy, omega)``: velocity of the CM and angular velocity, per unit
        of pusher speed. Zero rows where the pusher separates.
    v_contact : (N, 2) ndarray
        Velocity of the part's material point at the contact.
    mode : (N,) int ndarray of :class:`Mode`
    cor : (N, 2) ndarray
        Centre of rotation relative to the CM (``inf`` for pure translation).
    force : (N, 2) ndarray
        Force of the pusher on the part, in units of ``mu_s`` times the weight.
    converged : (N,) bool ndarray
        False where the iteration did not reach its tolerance.
    residual : (N,) ndarray
        Optimality residual (relative; around 1e-12 when converged).
    """

    twist: np.ndarray
    v_contact: np.ndarray
    mode: np.ndarray
    cor: np.ndarray
    force: np.ndarray
    converged: np.ndarray
    residual: np.ndarray


def _norm(v):
    """Euclidean norm over the last axis (of length 2); the same rounding as ``np.linalg.norm``, cheaper."""
    x, y = v[..., 0], v[..., 1]
    return np.sqrt(x * x + y * y)


def _dot(a, b):
    """Dot product over the last axis (of length 2), broadcasting; the rounding of a two-term einsum."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _perp(v):
    return np.stack([-v[..., 1], v[..., 0]], axis=-1)


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def cor_of_twist(twist: np.ndarray) -> np.ndarray:
    """COR (relative to the CM) of CM twists ``(vx, vy, omega)``; ``inf`` for translations.

    The velocity of the point ``r`` is ``v + omega perp(r)``; it vanishes at
    ``r = perp(v)/omega``.
    """
    twist = np.asarray(twist, dtype=float)
    v = twist[..., :2]
    w = twist[..., 2:3]
    with np.errstate(divide="ignore", invalid="ignore"):
        r = _perp(v) / w
    r = np.where(np.abs(w) > 1e-300, r, np.inf)
    return r


# ---------------------------------------------------------------------------------- stick
def _stick(W, P, c, vp, tol=1e-13, maxit=200):
    """Minimise ``sum p_i |vp + omega u_i|`` over omega, ``u_i = perp(w_i - c)``.

    Returns omega, the friction force sum, the moment residual and a kink index
    (or -1). Bracketed Newton on the monotone derivative.
    """
    U = _perp(W - c[:, None, :])                      # (N,k,2)
    a = np.einsum("nki,nki->nk", U, U)                # |u|^2
    b = np.einsum("nki,ni->nk", U, vp)                # u.vp
    vv = np.einsum("ni,ni->n", vp, vp)[:, None]       # |vp|^2
    q = np.abs(_cross(U, vp[:, None, :]))             # |u x vp|
    scale = np.sqrt(np.max(a, axis=1))                # largest |w - c|
    N = len(c)

    def deriv(om):
        om = om[:, None]
        s2 = np.maximum(vv + 2 * om * b + om * om * a, 0.0)
        s = np.sqrt(s2)
        num = b + om * a
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.where(s > 0, num / s, 0.0)
            h = np.where(s > 0, q * q / (s * s2), 0.0)
        return (P * g).sum(axis=1), (P * h).sum(axis=1)

    # bracket: D'(omega) -> +/- sum p|u| as omega -> +/- inf
    speed = np.sqrt(vv[:, 0])
    lo = -4.0 * speed / scale
    hi = 4.0 * speed / scale
    for _ in range(60):
        glo, _ = deriv(lo)
        ghi, _ = deriv(hi)
        bad_lo = glo > 0
        bad_hi = ghi < 0
        if not (bad_lo.any() or bad_hi.any()):
            break
        lo = np.where(bad_lo, lo * 8, lo)
        hi = np.where(bad_hi, hi * 8, hi)
    om = np.zeros(N)
    active = np.ones(N, dtype=bool)
    pu = (P * np.sqrt(a)).sum(axis=1)
    # the unconverged worlds' data, compacted only when some world finishes (per-world arithmetic as is)
    ia = np.arange(N)
    Pa, aa, ba, va, qa = P, a, b, vv, q
    o, l0, u0, dxo = om.copy(), lo, hi, hi - lo
    tola, wida = tol * pu, speed / scale
    for _ in range(maxit):
        if ia.size == 0:
            break
        s2 = np.maximum(va + 2 * o[:, None] * ba + (o * o)[:, None] * aa, 0.0)
        sq = np.sqrt(s2)
        with np.errstate(divide="ignore", invalid="ignore"):
            gg = np.where(sq > 0, (ba + o[:, None] * aa) / sq, 0.0)
            hh = np.where(sq > 0, qa * qa / (sq * s2), 0.0)
            g = (Pa * gg).sum(axis=1)
            h = (Pa * hh).sum(axis=1)
            l = np.where(g < 0, o, l0)
            u = np.where(g > 0, o, u0)
            step = np.where(h > 0, -g / h, np.nan)
        new = o + step
        # rtsafe rule: bisect when Newton leaves the bracket or does not halve the step
        out = ~np.isfinite(new) | (new <= l) | (new >= u) | (np.abs(step) > 0.5 * np.abs(dxo))
        new = np.where(out, 0.5 * (l + u), new)
        dxo = np.where(out, 0.5 * (u - l), step)
        done = (np.abs(g) <= tola) | ((u - l) <= 4e-16 * (np.abs(o) + wida))
        om[ia] = np.where(done, o, new)
        if done.any():
            active[ia[done]] = False
            keep = ~done
            ia, Pa, aa, ba, va, qa = ia[keep], Pa[keep], aa[keep], ba[keep], va[keep], qa[keep]
            o, l0, u0, dxo, tola, wida = new[keep], l[keep], u[keep], dxo[keep], tola[keep], wida[keep]
        else:
            o, l0, u0 = new, l, u
    # force, with the static friction of a support point the COR sits on (a kink)
    Vi = vp[:, None, :] + om[:, None, None] * U
    s = _norm(Vi)
    kink_tol = 1e-9 * speed[:, None]
    at = s <= kink_tol
    with np.errstate(divide="ignore", invalid="ignore"):
        vhat = np.where(at[..., None], 0.0, Vi / s[..., None])
    F = np.einsum("nk,nki->ni", P, vhat)
    mres = np.einsum("nk,nki,nki->n", P, U, vhat)   # moment residual without the kink point
    kink = np.where(at.any(axis=1), np.argmax(at, axis=1), -1)
    return om, F, mres, kink, U, scale, active


# ---------------------------------------------------------------------------------- slip
def _sym2_eig(H):
    """Eigen-decomposition of symmetric 2x2 matrices (N,2,2) -> (vals (N,2), vecs (N,2,2) columns)."""
    a, b, d = H[:, 0, 0], H[:, 0, 1], H[:, 1, 1]
    m = 0.5 * (a + d)
    r = np.hypot(0.5 * (a - d), b)
    vals = np.stack([m - r, m + r], axis=1)
    th = 0.5 * np.arctan2(2 * b, a - d)          # angle of the eigenvector of the larger value
    c, s = np.cos(th), np.sin(th)
    vecs = np.empty_like(H)
    vecs[:, 0, 1], vecs[:, 1, 1] = c, s          # larger
    vecs[:, 0, 0], vecs[:, 1, 0] = -s, c         # smaller
    return vals, vecs


def _inv2(M):
    det = M[:, 0, 0] * M[:, 1, 1] - M[:, 0, 1] * M[:, 1, 0]
    inv = np.empty_like(M)
    inv[:, 0, 0] = M[:, 1, 1]
    inv[:, 1, 1] = M[:, 0, 0]
    inv[:, 0, 1] = -M[:, 0, 1]
    inv[:, 1, 0] = -M[:, 1, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        return inv / det[:, None, None], det


def _slip(W, P, c, f, iters_irls=6, iters_newton=40, tol=1e-12):
    """Minimise ``D(z) = sum p_i |f + tau g + omega u_i|`` over ``z = (tau, omega)``; ``g = perp(f)``.

    IRLS start, then Newton steps in which the term of the support point nearest
    to rest (the candidate kink ``j``) is kept exact: with ``y = v_j`` the model
    ``p_j |y| + b.y + y^T H y / 2`` is minimised exactly (``y = 0`` when
    ``|b| <= p_j``, else ``y = -(H + lambda I)^-1 b`` with ``lambda |y| = p_j``,
    a monotone scalar equation), followed by a backtracking line search on the
    true ``D``. This converges quadratically both to smooth minimisers and to
    minimisers at (or arbitrarily near) a support point.

    Returns ``v_c = f + tau g``, ``omega``, the friction sum, a convergence flag
    and the final relative optimality residual.
    """
    N, k, _ = W.shape
    g = _perp(f)
    U = _perp(W - c[:, None, :])                     # (N,k,2)
    un = _norm(U)
    pscale = np.maximum((P * un).sum(axis=1), 1e-300)
    gu = np.einsum("ni,nki->nk", g, U)               # g.u_i
    fu = np.einsum("ni,nki->nk", f, U)               # f.u_i
    uu = un * un
    idx = np.arange(N)

    def vel(tau, om):
        return f[:, None, :] + tau[:, None, None] * g[:, None, :] + om[:, None, None] * U

    def dval(tau, om):
        return (P * _norm(vel(tau, om))).sum(axis=1)

    tau = np.zeros(N)
    om = np.zeros(N)
    for _ in range(iters_irls):
        s = _norm(vel(tau, om))
        wgt = P / np.maximum(s, 1e-9)
        # normal equations of  sum w |f + tau g + om u|^2 ; g.f = 0, |g| = 1
        m11 = (wgt).sum(axis=1)
        m12 = (wgt * gu).sum(axis=1)
        m22 = (wgt * uu).sum(axis=1)
        r1 = np.zeros(N)
        r2 = -(wgt * fu).sum(axis=1)
        det = m11 * m22 - m12 * m12
        det = np.where(np.abs(det) > 1e-300, det, 1e-300)
        tau = (m22 * r1 - m12 * r2) / det
        om = (m11 * r2 - m12 * r1) / det
    D = dval(tau, om)
    conv = np.zeros(N, dtype=bool)
    res = np.full(N, np.inf)
    stuck = np.zeros(N, dtype=bool)
    act = np.ones(N, dtype=bool)
    # the active worlds' data, compacted only when some world finishes (per-world arithmetic as is)
    ia = idx
    Pa, Ua, fa, ga = P, U, f, g
    una, psa = un.max(axis=1), pscale
    ta, oa, Da = tau.copy(), om.copy(), D.copy()
    for _ in range(iters_newton):
        if ia.size == 0:
            break
        Vi = fa[:, None, :] + ta[:, None, None] * ga[:, None, :] + oa[:, None, None] * Ua
        s = _norm(Vi)
        sw = np.where(Pa > 0, s, np.inf)
        j = np.argmin(sw, axis=1)
        na = ia.size
        ra = np.arange(na)
        mask = np.ones(Pa.shape, dtype=bool)
        mask[ra, j] = False
        sm = np.where(mask, np.maximum(s, 1e-300), 1.0)
        vh = Vi / sm[..., None]
        eh = _perp(vh)
        gb = ga[:, None, :]
        q = np.stack([_dot(gb, eh), _dot(Ua, eh)], axis=-1)
        gv = np.stack([_dot(gb, vh), _dot(Ua, vh)], axis=-1)
        wm = np.where(mask, Pa / sm, 0.0)
        gR = np.einsum("nk,nka->na", np.where(mask, Pa, 0.0), gv)
        HR = np.einsum("nk,nka,nkb->nab", wm, q, q)
        # kink term in y = v_j = f + B_j z, B_j = [g, u_j]
        Bj = np.stack([ga, Ua[ra, j]], axis=-1)        # (na,2,2), columns g, u_j
        Binv, det = _inv2(Bj)
        okB = np.abs(det) > 1e-10 * una
        Binv = np.where(okB[:, None, None], Binv, 0.0)
        yk = Vi[ra, j]
        pj = Pa[ra, j]
        BiT = np.swapaxes(Binv, 1, 2)
        gt = np.einsum("nab,nb->na", BiT, gR)
        Ht = np.einsum("nab,nbc,ncd->nad", BiT, HR, Binv)
        bb = gt - np.einsum("nab,nb->na", Ht, yk)
        bn = _norm(bb)
        vals, vecs = _sym2_eig(Ht)
        vals = np.maximum(vals, 0.0)
        bp = np.einsum("nab,na->nb", vecs, bb)
        zero = bn <= pj
        # secular equation for rho = |y|: sum_m b_m^2/(h_m rho + p)^2 = 1. The function
        # psi(rho) = (sum_m b_m^2/(h_m rho + p)^2)^(-1/2) - 1 is increasing and concave (a power
        # mean of exponent -2 of affine functions), so Newton from rho = 0 converges monotonically.
        # Each world stops at its own convergence, so its result does not depend on the other worlds
        # of the batch (verification results are then independent of how trials are batched).
        rho = np.zeros(na)
        pjs = np.maximum(pj, 1e-300)
        live = ~zero
        for _ in range(30):
            den = vals * rho[:, None] + pjs[:, None]
            S = (bp * bp / den ** 2).sum(axis=1)
            dS = -2.0 * (bp * bp * vals / den ** 3).sum(axis=1)
            psi = S ** -0.5 - 1.0
            dpsi = -0.5 * S ** -1.5 * dS
            with np.errstate(divide="ignore", invalid="ignore"):
                stp = np.where(dpsi > 0, -psi / dpsi, np.inf)
            stp = np.where(live, stp, 0.0)
            rho = rho + np.minimum(stp, 1e6 * (1.0 + rho))
            live &= np.abs(stp) > 1e-14 * (1.0 + rho)
            if not live.any():
                break
        yp = -bp * rho[:, None] / (vals * rho[:, None] + pjs[:, None])
        ynew = np.einsum("nab,nb->na", vecs, yp)
        ynew = np.where(zero[:, None], 0.0, ynew)
        dz_k = np.einsum("nab,nb->na", Binv, ynew - yk)
        # plain Newton where the kink parametrisation is singular (w_j on the force line; rare)
        dz = dz_k
        if not okB.all():
            sing = np.nonzero(~okB)[0]
            Vs = Vi[sing]
            sfull = np.maximum(s[sing], 1e-300)
            vhf = Vs / sfull[..., None]
            ehf = _perp(vhf)
            Us = Ua[sing]
            gs = ga[sing]
            qf = np.stack([np.einsum("ni,nki->nk", gs, ehf), np.einsum("nki,nki->nk", Us, ehf)], axis=-1)
            gf = np.einsum("nk,nka->na", Pa[sing], np.stack([np.einsum("ni,nki->nk", gs, vhf),
                                                             np.einsum("nki,nki->nk", Us, vhf)], axis=-1))
            Hf = np.einsum("nk,nka,nkb->nab", Pa[sing] / sfull, qf, qf)
            Hf = Hf + (1e-14 * (Hf[:, 0, 0] + Hf[:, 1, 1]) + 1e-300)[:, None, None] * np.eye(2)
            Hinv, _ = _inv2(Hf)
            dz = dz.copy()
            dz[sing] = -np.einsum("nab,nb->na", Hinv, gf)
        # optimality residual at the current point
        gsub = gR + np.einsum("nba,nb->na", Bj, np.where((_norm(yk) > 0)[:, None],
                                                         pj[:, None] * yk / np.maximum(_norm(yk), 1e-300)[:, None], 0.0))
        r_smooth = _norm(gsub) / psa
        is_stuck_now = okB & zero & (_norm(yk) <= 1e-14)
        r = np.where(is_stuck_now, 0.0, r_smooth)
        done = r <= tol
        # line search on the true dissipation
        t = np.ones(na)
        for _ in range(40):
            tn = ta + t * dz[:, 0]
            on = oa + t * dz[:, 1]
            Dn = (Pa * _norm(fa[:, None, :] + tn[:, None, None] * ga[:, None, :]
                                            + on[:, None, None] * Ua)).sum(axis=1)
            worse = (Dn > Da * (1 + 1e-15)) & ~done
            if not worse.any():
                break
            t = np.where(worse, 0.5 * t, t)
        acc = ~done & (Dn <= Da * (1 + 1e-15))
        ta = np.where(acc, tn, ta)
        oa = np.where(acc, on, oa)
        Da = np.where(acc, Dn, Da)
        tau[ia], om[ia], D[ia] = ta, oa, Da
        # converged: optimal now, or the step no longer moves anything
        stall = ~done & ((t < 1e-12) | (_norm(t[:, None] * dz) <= 1e-16 * (1 + np.abs(oa) * una + np.abs(ta))))
        res[ia] = r
        conv[ia] = done
        # a step that landed exactly on the kink is recognised on the next pass
        keep = ~(done | stall)
        act[ia] = keep
        if not keep.all():
            ia, Pa, Ua, fa, ga, una, psa, ta, oa, Da = (x[keep] for x in (ia, Pa, Ua, fa, ga, una, psa, ta, oa, Da))
    # exact sub-gradient test at the nearest support point
    Vi = vel(tau, om)
    s = _norm(Vi)
    j = np.argmin(np.where(P > 0, s, np.inf), axis=1)
    Bj = np.stack([g, U[idx, j]], axis=-1)
    Binv, det = _inv2(Bj)
    okB = np.abs(det) > 1e-10 * un.max(axis=1)
    Binv = np.where(okB[:, None, None], Binv, 0.0)
    zj = -np.einsum("nab,nb->na", Binv, f)
    Vj = vel(zj[:, 0], zj[:, 1])
    sj = _norm(Vj)
    mask = np.ones((N, k), dtype=bool)
    mask[idx, j] = False
    with np.errstate(divide="ignore", invalid="ignore"):
        vhj = np.where((mask & (sj > 0))[..., None], Vj / sj[..., None], 0.0)
    gothers = np.stack([np.einsum("nk,nk->n", P, np.einsum("ni,nki->nk", g, vhj)),
                        np.einsum("nk,nk->n", P, np.einsum("nki,nki->nk", U, vhj))], axis=-1)
    pj = P[idx, j]
    # B_j^T phi = -g_others  ->  phi = -B_j^{-T} g_others (the static friction at w_j)
    phi = -np.einsum("nba,nb->na", Binv, gothers)
    stuck = okB & (_norm(phi) <= pj * (1 + 1e-12)) & (pj > 0)
    tau = np.where(stuck, zj[:, 0], tau)
    om = np.where(stuck, zj[:, 1], om)
    res = np.where(stuck, 0.0, res)
    # a Newton iteration that stalls at round-off level is converged
    conv = conv | stuck | (res <= 1e-9)
    Vi = vel(tau, om)
    s = _norm(Vi)
    with np.errstate(divide="ignore", invalid="ignore"):
        vh = np.where((s > 0)[..., None], Vi / s[..., None], 0.0)
    vh[idx[stuck], j[stuck]] = phi[stuck] / pj[stuck, None]
    F = np.einsum("nk,nki->ni", P, vh)
    v_c = f + tau[:, None] * g
    return v_c, om, F, conv, res


# ---------------------------------------------------------------------------------- driver
def check_world(W, P, mu):
    """Validated support points (N,k,2), loads normalised to sum 1 (N,k) and frictions (N,) of N worlds.

    Raises
    ------
    primitives.errors.InputError
        On mismatched shapes, non-finite values, negative loads or friction, or a zero total load.
    """
    from primitives.errors import InputError

    W = np.asarray(W, dtype=float)
    P = np.asarray(P, dtype=float)
    mu = np.asarray(mu, dtype=float)
    if W.ndim != 3 or P.ndim != 2 or W.shape[:2] != P.shape or W.shape[2] != 2:
        raise InputError("supports", f"shape {W.shape} does not match loads {P.shape}")
    for name, arr in (("supports", W), ("loads", P), ("mu", mu)):
        if not np.all(np.isfinite(arr)):
            raise InputError(name, "must be finite")
    if np.any(P < 0):
        raise InputError("loads", "must be non-negative")
    tot = P.sum(axis=1)
    if np.any(tot <= 0):
        raise InputError("loads", "total load must be positive")
    if np.any(mu < 0):
        raise InputError("mu", "must be non-negative")
    return W, P / tot[:, None], mu


def solve_prepared(W, P, c, n, vp, mu) -> Motion:
    """:func:`solve_motion` without its checks, for the simulator's inner loops.

    ``W`` (N,k,2), ``P`` (N,k) with rows summing to 1, ``c``, ``n`` (unit), ``vp`` (N,2) and ``mu`` (N,)
    float arrays; ``mu_s = 1``. Used where the inputs were validated once (the integrators).
    """
    if _kernel is not None and len(P):
        N = len(P)
        vn = n[:, 0] * vp[:, 0] + n[:, 1] * vp[:, 1]
        push = vn > 1e-14 * _norm(vp)
        tw, vc, md, fo, cv, rs = _kernel.solve_batch(np.ascontiguousarray(W, dtype=float),
                                                     np.ascontiguousarray(P, dtype=float),
                                                     np.ascontiguousarray(c, dtype=float),
                                                     np.ascontiguousarray(n, dtype=float),
                                                     np.ascontiguousarray(vp, dtype=float),
                                                     np.ascontiguousarray(mu, dtype=float), _ONES(N))
        cor = cor_of_twist(tw)
        cor[~push] = np.nan
        return Motion(twist=tw, v_contact=vc, mode=md, cor=cor, force=fo, converged=cv, residual=rs)
    return solve_motion(W, P, c, n, vp, mu)


_ONES_CACHE: dict = {}


def _ONES(N):
    a = _ONES_CACHE.get(N)
    if a is None:
        if len(_ONES_CACHE) > 64:
            _ONES_CACHE.clear()
        a = _ONES_CACHE[N] = np.ones(N)
    return a


def solve_motion(support_points, loads, contact, normal, pusher_velocity, mu, mu_s=1.0) -> Motion:
    """Quasi-static instantaneous motion of N pushed parts (vectorised).

    Parameters
    ----------
    support_points : (N, k, 2) array_like
        Support points relative to the CM, world-aligned axes.
    loads : (N, k) array_like
        Non-negative loads (normalised here to sum 1 per world).
    contact : (N, 2) array_like
        Contact point relative to the CM.
    normal : (N, 2) array_like
        Unit inward contact normal (direction the pusher can push).
    pusher_velocity : (N, 2) array_like
        Velocity of the pusher's contact point.
    mu : (N,) array_like or float
        Pusher-part friction coefficient.
    mu_s : float or (N,) array_like
        Table friction; scales the reported force only.

    Returns
    -------
    Motion

    Raises
    ------
    primitives.errors.InputError
        On inconsistent shapes, negative loads or friction, or zero total load.

    Examples
    --------
    A symmetric two-point support pushed through its CM translates:

    >>> import numpy as np
    >>> m = solve_motion([[[-1, 0], [1, 0]]], [[0.5, 0.5]], [[0, -1]], [[0, 1]], [[0, 1]], 0.0)
    >>> np.allclose(m.twist, [[0, 1, 0]])
    True
    """
    from primitives.errors import InputError

    W = np.asarray(support_points, dtype=float)
    P = np.asarray(loads, dtype=float)
    if W.ndim == 2:
        W = W[None]
    if P.ndim == 1:
        P = P[None]
    N, k = P.shape
    if W.shape != (N, k, 2):
        raise InputError("support_points", f"must have shape (N, k, 2) matching loads {P.shape}, got {W.shape}")
    c = np.broadcast_to(np.asarray(contact, dtype=float), (N, 2)).copy()
    n = np.broadcast_to(np.asarray(normal, dtype=float), (N, 2)).copy()
    vp = np.broadcast_to(np.asarray(pusher_velocity, dtype=float), (N, 2)).copy()
    mu = np.broadcast_to(np.asarray(mu, dtype=float), (N,)).copy()
    mu_s = np.broadcast_to(np.asarray(mu_s, dtype=float), (N,))
    for name, arr in (("support_points", W), ("loads", P), ("contact", c), ("normal", n),
                      ("pusher_velocity", vp), ("mu", mu), ("mu_s", mu_s)):
        if not np.all(np.isfinite(arr)):
            raise InputError(name, "must be finite")
    if np.any(P < 0):
        raise InputError("loads", "must be non-negative")
    tot = P.sum(axis=1)
    if np.any(tot <= 0):
        raise InputError("loads", "total load must be positive")
    if np.any(mu < 0):
        raise InputError("mu", "must be non-negative")
    P = P / tot[:, None]
    nn = _norm(n)
    if np.any(nn <= 0):
        raise InputError("normal", "must be non-zero")
    n = n / nn[:, None]

    vn = np.einsum("ni,ni->n", n, vp)
    push = vn > 1e-14 * _norm(vp)
    if _kernel is not None and N:
        tw, vc, md, fo, cv, rs = _kernel.solve_batch(np.ascontiguousarray(W), np.ascontiguousarray(P), c, n, vp,
                                                     mu, np.ascontiguousarray(mu_s, dtype=float))
        cor = cor_of_twist(tw)
        cor[~push] = np.nan
        return Motion(twist=tw, v_contact=vc, mode=md, cor=cor, force=fo, converged=cv, residual=rs)
    twist = np.zeros((N, 3))
    vc_out = np.zeros((N, 2))
    force = np.zeros((N, 2))
    mode = np.full(N, int(Mode.SEPARATE))
    conv = np.ones(N, dtype=bool)
    res = np.zeros(N)
    if push.any():
        ii = np.nonzero(push)[0]
        Wi, Pi, ci, ni, vpi, mui = W[ii], P[ii], c[ii], n[ii], vp[ii], mu[ii]
        om, F, mres, kink, U, scale, act = _stick(Wi, Pi, ci, vpi)
        ti = _perp(ni)
        # static friction at a kink point: the moment fixes its component along u_j; the
        # component across u_j (along v_p) is free within the disk of radius p_j.
        has_k = kink >= 0
        if has_k.any():
            kk = np.nonzero(has_k)[0]
            uj = U[kk, kink[kk]]
            pj = Pi[kk, kink[kk]]
            uu = np.einsum("ni,ni->n", uj, uj)
            along = -mres[kk] / uu                       # phi . u_j / |u_j|^2 ... phi = along*u_j + beta*e
            base = along[:, None] * uj
            e = _perp(uj) / np.sqrt(uu)[:, None]
            room2 = pj ** 2 - np.einsum("ni,ni->n", base, base)
            room = np.sqrt(np.maximum(room2, 0.0))
            # choose beta in [-room, room] to bring F's angle closest to the normal
            Fb = F[kk] + base
            fn = np.einsum("ni,ni->n", Fb, ni[kk])
            en = np.einsum("ni,ni->n", e, ni[kk])
            ft = np.einsum("ni,ni->n", Fb, ti[kk])
            et = np.einsum("ni,ni->n", e, ti[kk])
            with np.errstate(divide="ignore", invalid="ignore"):
                beta = np.where(np.abs(et) > 0, -ft / et, 0.0)
            beta = np.clip(beta, -room, room)
            F[kk] = Fb + beta[:, None] * e
            del fn, en
        # angle of F from n, measured through v_p (no wrap-around: both steps < 90 deg)
        ang = np.arctan2(_cross(vpi, F), np.einsum("ni,ni->n", vpi, F)) + \
            np.arctan2(_cross(ni, vpi), np.einsum("ni,ni->n", ni, vpi))
        nu = np.arctan(mui)
        stick = np.abs(ang) <= nu * (1 + 1e-12) + 1e-13
        sv = vpi.copy()
        som = om.copy()
        sF = F.copy()
        smode = np.full(len(ii), int(Mode.STICK))
        sconv = ~act
        sres = np.zeros(len(ii))
        slip = ~stick
        if slip.any():
            jj = np.nonzero(slip)[0]
            sgn = np.sign(ang[jj])
            phi = sgn * nu[jj]
            nj, tj = ni[jj], ti[jj]
            fdir = np.cos(phi)[:, None] * nj + np.sin(phi)[:, None] * tj
            vcs, oms, Fs, cv, gn = _slip(Wi[jj], Pi[jj], ci[jj], fdir)
            nvc = np.einsum("ni,ni->n", nj, vcs)
            with np.errstate(divide="ignore", invalid="ignore"):
                sc = vn[ii][jj] / nvc
            okn = nvc > 0
            sc = np.where(okn, sc, 0.0)
            sv[jj] = vcs * sc[:, None]
            som[jj] = oms * sc
            sF[jj] = Fs
            rel = _cross(vpi[jj], sv[jj] - vpi[jj])
            smode[jj] = np.where(rel > 0, int(Mode.SLIP_UP), int(Mode.SLIP_DOWN))
            # consistency: friction (sign of phi along t) must oppose the relative slip along t
            relt = np.einsum("ni,ni->n", sv[jj] - vpi[jj], tj)
            consistent = okn & (relt * sgn <= 1e-9 * _norm(vpi[jj]))
            sconv[jj] = cv & consistent
            sres[jj] = gn
        vc_out[ii] = sv
        twist[ii, :2] = sv - som[:, None] * _perp(ci)
        twist[ii, 2] = som
        # scale force: magnitude mu_s * |sum p vhat|
        force[ii] = sF * mu_s[ii, None]
        mode[ii] = smode
        conv[ii] = sconv
        res[ii] = sres
    cor = cor_of_twist(twist)
    cor[~push] = np.nan
    return Motion(twist=twist, v_contact=vc_out, mode=mode, cor=cor, force=force, converged=conv, residual=res)
