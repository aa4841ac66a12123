"""Dormand-Prince 5(4) integration with event location, vectorised over independent worlds.

Each world ``i`` integrates ``dy/ds = f(s, y)`` from ``s0[i]`` until
``s1[i]`` or until one of its event functions reaches zero, with its own step
sizes (local error per step below ``tol`` in the weighted max norm
``max_k |err_k| * scale_k``), so a world's result never depends on which
other worlds share the call. The derivative may fail (``ok = False``, e.g. an
instantaneous solve that did not converge): that world stops with
``event = FAILED``.

Events
------
``events(idx, s, y)`` returns ``(n, q)`` values that are positive while the
world is in its current phase. A component is *armed* once it has exceeded
``event_tol`` (so a phase may start exactly on an event it is leaving); an
armed component that a step would take below ``-event_tol`` makes the step
rejected and retried with the secant estimate of the crossing, until the
crossing is bracketed within ``event_tol`` (in the event's own units) or the
step falls below ``1e-14`` of the problem scale. The accepted state then lies
within ``event_tol`` of the event (on either side), and ``event[i]`` is the
component's index.

After every accepted step ``project(idx, s, y)`` may restore an algebraic
constraint (keeping a contact exactly closed); its correction is of the order
of the local error.
"""
from __future__ import annotations

import numpy as np

__all__ = ["integrate", "REACHED_END", "FAILED", "STEP_LIMIT"]

REACHED_END = -1
FAILED = -2
STEP_LIMIT = -3

_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0)
_A = ((),
      (1 / 5,),
      (3 / 40, 9 / 40),
      (44 / 45, -56 / 15, 32 / 9),
      (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
      (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656))
_B5 = (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84)
_E5 = (35 / 384 - 5179 / 57600, 0.0, 500 / 1113 - 7571 / 16695, 125 / 192 - 393 / 640,
       -2187 / 6784 + 92097 / 339200, 11 / 84 - 187 / 2100, -1 / 40)

# Gauss-Kronrod G7-K15 on [-1, 1] (the quadratures of simulator.fence and simulator.integrate):
# the 15 Kronrod nodes and the weights of both rules (the Gauss nodes are the odd-indexed ones)
_XK = np.array([0.991455371120812639, 0.949107912342758525, 0.864864423359769073, 0.741531185599394440,
                0.586087235467691130, 0.405845151377397167, 0.207784955007898468, 0.0])
_WK = np.array([0.022935322010529225, 0.063092092629978553, 0.104790010322250184, 0.140653259715525919,
                0.169004726639267903, 0.190350578064785410, 0.204432940075298892, 0.209482141084727828])
_WG = np.array([0.129484966168869693, 0.279705391489276668, 0.381830050505118945, 0.417959183673469388])
_KX = np.concatenate([-_XK[:-1], [0.0], _XK[:-1][::-1]])
_KW = np.concatenate([_WK[:-1], [_WK[-1]], _WK[:-1][::-1]])
_GW = np.zeros(15)
_GW[[1, 3, 5]] = _WG[:3]
_GW[7] = _WG[3]
_GW[[9, 11, 13]] = _WG[:3][::-1]


def integrate(y0, s0, s1, rhs, events=None, project=None, *, scale, tol: float = 1e-10,
              event_tol: float = 1e-11, h0=None, h_max=None, max_steps: int = 100000, on_step=None):
    """Integrate every world until its end or its first event.

    Parameters
    ----------
    y0 : (N, m) array_like
    s0, s1 : (N,) array_like
        Start and end of the independent variable per world (``s1 >= s0``).
    rhs : callable ``(idx, s, y) -> (f, ok)``
        Derivatives ``(n, m)`` and a success flag ``(n,)`` for the worlds ``idx``.
    events : callable ``(idx, s, y) -> (n, q)``, optional
    project : callable ``(idx, s, y) -> y``, optional
    scale : (m,) array_like
        Error weights of the state components.
    tol, event_tol : float
    h0, h_max : float or (N,) array_like, optional
        Initial and largest step (default ``0.01`` and ``1.0`` of ``1/max(scale)``).
    on_step : callable ``(idx, s, y)``, optional
        Called after every accepted step (traces).

    Returns
    -------
    y : (N, m) ndarray
    s : (N,) ndarray
    event : (N,) int ndarray
        Index of the event that stopped the world, :data:`REACHED_END`,
        :data:`FAILED` (derivative not available) or :data:`STEP_LIMIT`.
    steps : (N,) int ndarray
        Accepted steps.
    """
    y = np.array(y0, dtype=float, copy=True)
    N, m = y.shape
    s = np.array(np.broadcast_to(np.asarray(s0, dtype=float), (N,)), copy=True)
    s_end = np.broadcast_to(np.asarray(s1, dtype=float), (N,)).copy()
    sc = np.asarray(scale, dtype=float)
    L = 1.0 / float(np.max(sc))
    hmax = np.broadcast_to(np.asarray(L if h_max is None else h_max, dtype=float), (N,)).copy()
    h = np.broadcast_to(np.asarray(0.01 * L if h0 is None else h0, dtype=float), (N,)).copy()
    h = np.minimum(h, hmax)
    event = np.full(N, REACHED_END)
    steps = np.zeros(N, dtype=np.int64)
    active = s < s_end
    q = 0
    armed = None
    if events is not None and N:
        g = np.asarray(events(np.arange(N), s, y), dtype=float)
        q = g.shape[1]
        armed = g > event_tol
    k1 = np.zeros((N, m))
    k1_ok = np.zeros(N, dtype=bool)
    tiny = 1e-14 * L
    for _ in range(max_steps):
        ii = np.nonzero(active)[0]
        if ii.size == 0:
            break
        si, yi = s[ii], y[ii]
        need = ~k1_ok[ii]
        if need.any():
            jj = ii[need]
            f, ok = rhs(jj, s[jj], y[jj])
            k1[jj] = f
            bad = jj[~np.asarray(ok, dtype=bool)]
            if bad.size:
                event[bad] = FAILED
                active[bad] = False
            k1_ok[jj] = True
            keep = active[ii]
            ii, si, yi = ii[keep], si[keep], yi[keep]
            if ii.size == 0:
                continue
        hi = np.minimum(h[ii], s_end[ii] - si)
        ks = [k1[ii]]
        okst = np.ones(ii.size, dtype=bool)
        for st in range(1, 6):
            yst = yi + hi[:, None] * sum(_A[st][j] * ks[j] for j in range(st))
            f, ok = rhs(ii, si + _C[st] * hi, yst)
            okst &= np.asarray(ok, dtype=bool)
            ks.append(f)
        yn = yi + hi[:, None] * sum(_B5[j] * ks[j] for j in range(6))
        sn = np.where(hi >= s_end[ii] - si, s_end[ii], si + hi)
        f7, ok7 = rhs(ii, sn, yn)
        okst &= np.asarray(ok7, dtype=bool)
        ks.append(f7)
        err = hi[:, None] * sum(_E5[j] * ks[j] for j in range(7))
        en = np.max(np.abs(err) * sc[None, :], axis=1)
        en = np.where(np.isfinite(en), en, np.inf)
        good = (en <= tol) | (hi <= tiny)
        fail_now = ~okst & (hi <= tiny)
        # events at the trial state
        fire = np.zeros(ii.size, dtype=bool)
        over = np.zeros(ii.size, dtype=bool)
        which = np.full(ii.size, -1)
        shrink = np.ones(ii.size)
        if q:
            g0 = np.asarray(events(ii, si, yi), dtype=float)
            yp = project(ii, sn, yn) if project is not None else yn
            g1 = np.asarray(events(ii, sn, yp), dtype=float)
            arm = armed[ii]
            crossed = arm & (g1 <= event_tol)
            deep = arm & (g1 < -event_tol)
            over = deep.any(axis=1) & good & okst & (hi > tiny)
            if over.any():
                with np.errstate(divide="ignore", invalid="ignore"):
                    frac = np.where(deep, g0 / (g0 - g1), np.inf)
                fr = np.min(frac, axis=1)
                shrink = np.where(over, np.clip(fr * (1 + 1e-9), 0.01, 0.99), 1.0)
            fire = crossed.any(axis=1) & ~over
            gg = np.where(crossed, g1, np.inf)
            which = np.where(fire, np.argmin(gg, axis=1), -1)
        acc = good & okst & ~over
        ai = ii[acc]
        if ai.size:
            ynew = yn[acc]
            if project is not None:
                ynew = project(ai, sn[acc], ynew)
            y[ai] = ynew
            s[ai] = sn[acc]
            steps[ai] += 1
            k1[ai] = f7[acc]
            if project is not None:
                k1_ok[ai] = False     # the projected state needs its own derivative
            if q:
                g_acc = np.asarray(events(ai, s[ai], y[ai]), dtype=float)
                armed[ai] |= g_acc > event_tol
            if on_step is not None:
                on_step(ai, s[ai], y[ai])
        # step size control (order 5), event shrinking, failures
        fac = np.clip(0.9 * (tol / np.maximum(en, 1e-300)) ** 0.2, 0.2, 5.0)
        newh = np.where(acc, np.maximum(hi, np.minimum(h[ii], hmax[ii])) * fac, hi * np.minimum(fac, 0.5))
        newh = np.where(~okst & ~fail_now, 0.25 * hi, newh)
        newh = np.where(over, hi * shrink, newh)
        h[ii] = np.clip(newh, tiny, hmax[ii])
        if fail_now.any():
            event[ii[fail_now]] = FAILED
            active[ii[fail_now]] = False
        done_ev = acc & fire
        event[ii[done_ev]] = which[done_ev]
        active[ii[done_ev]] = False
        reached = acc & (s[ii] >= s_end[ii])
        active[ii[reached & ~done_ev]] = False
    event[active] = STEP_LIMIT
    return y, s, event, steps
