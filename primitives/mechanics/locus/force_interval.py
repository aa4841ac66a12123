"""The interval of force directions that make a given point a COR (two linear-fractional LPs).

For a fixed COR ``r`` and rotation sense ``s`` the wrenches that some support
distribution on ``S`` can balance form a convex cone; the unit forces at the
contact ``c`` whose wrench lies in it form an angular interval. Its two ends
are LPs (:func:`force_interval_lp`), solved by column generation through
HiGHS (:mod:`primitives.lp.highs`) or by the five-row simplex of
:mod:`primitives.lp.small`; the dense LP of :mod:`.membership` is the
fallback. Every discretisation shrinks the cone, so the interval errs inward.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...geometry import Disk, check_point, circumradius, cross, perp
from ...lp import highs
from ..support import _scale_of, boundary_samples, inside_support
from .membership import DEFAULT_N_BOUNDARY, DEFAULT_N_FRICTION, LPSettings, _friction_dirs, _validate, lp_columns

__all__ = ["ForceInterval", "force_interval_lp", "DEFAULT_N_POOL", "interval_end_cg", "CGFailure"]


DEFAULT_N_POOL = 512

_CG_STALL = 1e-6
"""Column generation stops when a round improves ``b`` by less than this (relative): the
interval then errs inward by about that much (1e-6 rad in angle, far below the radial tolerance)."""
"""Boundary candidates per family for column generation (the LP sees only a few)."""


def _dunit_perp(d, dd):
    """Derivative of ``perp(d)/|d|`` when ``d`` moves with velocity ``dd``."""
    n = float(np.hypot(*d))
    return perp(dd) / n - perp(d) * float(d @ dd) / n ** 3


def _envelope(c, r, s, dr, A, colmap, w, x, y, which):
    """d atan(b*) / dt for ``r(t) = r + t dr`` (see :func:`interval_end_cg`)."""
    d = c - r
    de1 = s * _dunit_perp(d, -dr)
    de2 = perp(de1)
    dbeq = np.array([0.0, 0.0, de1[0], de1[1], float(cross(c, de1))])
    dAx = np.zeros(5)
    b = x[0]
    dAx -= b * np.array([0.0, 0.0, de2[0], de2[1], float(cross(c, de2))])  # the b column is -wrench(e2)
    act = np.nonzero(x > 0)[0]
    for j in act:
        if j < 11:
            continue
        k = colmap[j]
        if k >= 0:
            wj = w[k]
            dv = s * _dunit_perp(wj - r, -dr)
            dAx += x[j] * np.array([0.0, 0.0, dv[0], dv[1], float(cross(wj, dv))])
        else:  # COR-mass column (r; u; r x u)
            u = A[2:4, j]
            dAx += x[j] * np.array([dr[0], dr[1], 0.0, 0.0, float(cross(dr, u))])
    dV = float(y @ (dbeq - dAx))
    db = -which * dV  # the objective is -which * b
    return db / (1.0 + b * b)


def _boundary_fan(support, pts, ks=range(5, 14)) -> np.ndarray:
    """Points of ``dS`` near each of ``pts`` (on ``dS``) at geometric offsets along the boundary
    (``+-2^-k`` of the perimeter for ``k`` in ``ks``)."""
    pts = np.asarray(pts, dtype=float).reshape(-1, 2)
    if not len(pts):
        return pts
    offs = np.array([sg * 0.5 ** k for k in ks for sg in (-1, 1)])  # fractions of the perimeter
    if isinstance(support, Disk):
        a = support.radius
        ang = np.arctan2(pts[:, 1], pts[:, 0])[:, None] + 2 * math.pi * offs[None, :]
        return a * np.column_stack([np.cos(ang).ravel(), np.sin(ang).ravel()])
    V = np.asarray(support.exterior.coords, dtype=float)
    E = np.diff(V, axis=0)
    L = np.hypot(E[:, 0], E[:, 1])
    cum = np.concatenate([[0.0], np.cumsum(L)])
    per = cum[-1]
    # arc-length coordinate of each point: projection on its nearest edge
    rel = pts[:, None, :] - V[None, :-1, :]
    tt = np.clip(np.einsum("pei,ei->pe", rel, E) / (L * L)[None, :], 0.0, 1.0)
    proj = V[None, :-1, :] + tt[..., None] * E[None, :, :]
    dist = np.hypot(*(proj - pts[:, None, :]).transpose(2, 0, 1))
    e = np.argmin(dist, axis=1)
    s0 = cum[e] + tt[np.arange(len(pts)), e] * L[e]
    sq = np.mod(s0[:, None] + per * offs[None, :], per).ravel()
    k = np.clip(np.searchsorted(cum, sq, side="right") - 1, 0, len(L) - 1)
    return V[k] + ((sq - cum[k]) / L[k])[:, None] * E[k]


class CGFailure(RuntimeError):
    """The warm-started solver returned a non-definitive status (the caller falls back to the dense LP)."""


def interval_end_cg(c, support, r, s, which, n_pool=DEFAULT_N_POOL, max_rounds=40, hint=None, out=None,
                 fix_b=None, solution=None, dr=None, deriv=None):
    """One end of the force interval by column generation over a dense candidate pool.

    Boundary columns are priced over ``boundary_samples(support, r, n_pool)``;
    the COR-mass friction column is priced **exactly** over the unit circle
    (the reduced cost is linear in ``u``, so the best ``u`` is a normalised
    vector). Two phases (artificials, then the objective), each re-solved
    with HiGHS warm starts after adding the improving columns. Returns
    ``atan(b)`` of the extreme ``b``, ``+-pi/2`` if unbounded, None if infeasible.

    ``hint``: (k, 2) boundary points (e.g. the support of a nearby solution)
    added to the pool and to the initial working set; if ``out`` is a list, the
    support points of the solution are appended to it. ``fix_b``: solve the
    feasibility problem for the single force ``e1 + fix_b e2`` instead (phase 1
    only); then ``solution`` (a dict) receives the working columns and values.
    ``dr``: a direction of motion of ``r``; ``deriv`` (a list) then receives the
    derivative of the returned ``atan(b)`` along ``dr``, by the envelope theorem
    (``dV = y . (d beq - dA x)`` with the optimal duals ``y``, the working
    columns held fixed).
    """
    inf = highs.api().kHighsInf
    d = c - r
    e1 = s * perp(d) / float(np.hypot(*d))
    e2 = perp(e1)
    hint_u = None
    if isinstance(hint, tuple):
        hint, hint_u = hint
    w, nh = _candidate_pool(support, r, n_pool, hint)
    dw = w - r
    v = s * perp(dw) / np.hypot(dw[:, 0], dw[:, 1])[:, None]
    pool = np.column_stack([w, v, cross(w, v)]).T  # (5, M)
    inside = inside_support(support, r)
    beq = np.array([0.0, 0.0, e1[0], e1[1], float(cross(c, e1))])
    colb = -np.array([0.0, 0.0, e2[0], e2[1], float(cross(c, e2))])
    pr = perp(r)
    fan_done = False
    # initial working set: b, 10 artificials, a coarse subset of the pool, some friction columns
    step = max(1, pool.shape[1] // (12 if nh else 24))
    chosen = np.zeros(pool.shape[1], dtype=bool)
    chosen[nh::step] = True
    chosen[:nh] = True
    cols = [colb[:, None], np.hstack([np.eye(5), -np.eye(5)]), pool[:, chosen]]
    colmap = [-1] * 11 + list(np.nonzero(chosen)[0])
    if inside:
        u, fan_done = _initial_friction(hint_u)
        cols.append(np.vstack([np.tile(r[:, None], (1, len(u))), u.T, (u @ pr)[None, :]]))
        colmap += [-1] * len(u)
    A0 = np.hstack(cols)
    n0 = A0.shape[1]
    h = highs.shared_solver()
    h.clearModel()
    cost = np.zeros(n0)
    cost[1:11] = 1.0
    lo = np.zeros(n0)
    up = np.full(n0, inf)
    lo[0] = -inf if fix_b is None else float(fix_b)
    up[0] = inf if fix_b is None else float(fix_b)
    h.addRows(5, beq, beq, 0, np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0))
    st, ix, val = highs.column_block(A0)
    h.addCols(n0, cost, lo, up, A0.size, st, ix, val)
    S = highs.api().HighsModelStatus
    scale = max(1.0, float(np.max(np.abs(pool[:2]))))

    allcols = [A0]

    def add(Anew):
        allcols.append(Anew)
        k = Anew.shape[1]
        st, ix, val = highs.column_block(Anew)
        h.addCols(k, np.zeros(k), np.zeros(k), np.full(k, inf), Anew.size, st, ix, val)

    art = np.arange(1, 11, dtype=np.int32)

    def set_phase(phase):
        if phase == 2:
            h.changeColsBounds(10, art, np.zeros(10), np.zeros(10))
            h.changeColsCost(11, np.arange(0, 11, dtype=np.int32), np.append(-float(which), np.zeros(10)))
        else:
            h.changeColsBounds(10, art, np.zeros(10), np.full(10, inf))
            h.changeColsCost(11, np.arange(0, 11, dtype=np.int32), np.append(0.0, np.ones(10)))

    # with a hint from a nearby solve the working set is usually feasible already: try the
    # objective first and fall back to the artificial phase only if the solver says infeasible
    phases = (1, 2)
    solved = False
    if nh and fix_b is None:
        set_phase(2)
        h.run()
        if h.getModelStatus() in (S.kInfeasible, S.kUnboundedOrInfeasible):
            set_phase(1)
        else:
            phases = (2,)
            solved = True
    for phase in phases:
        last_obj = None
        if phase == 2 and phases == (1, 2):
            set_phase(2)
        for _ in range(max_rounds):
            if not solved:
                h.run()
            solved = False
            ms = h.getModelStatus()
            if ms == S.kUnboundedOrInfeasible:
                h.setOptionValue("presolve", "off")
                h.run()
                ms = h.getModelStatus()
            if ms == S.kUnbounded:
                return which * math.pi / 2 if phase == 2 else None
            if ms == S.kInfeasible:
                return None
            if ms != S.kOptimal:
                raise CGFailure(h.modelStatusToString(ms))
            y = np.array(h.getSolution().row_dual)
            red = -(y @ pool)
            red[chosen] = 0.0
            thr = -1e-8 * max(1.0, float(np.max(np.abs(y))))
            obj = h.getInfo().objective_function_value
            if last_obj is not None and obj >= last_obj - _CG_STALL * max(1.0, abs(obj)) and phase == 2:
                # the tail of column generation: stopping early only shrinks the interval (inward),
                # by about the last improvement (< _CG_STALL relative in b)
                break
            last_obj = obj
            new = _price_boundary(red, thr, pool, chosen, colmap)
            if inside:
                fan_done = _price_friction(y, thr, r, pr, fan_done, new, colmap)
            if not new:
                break
            add(np.hstack(new))
        if phase == 1 and h.getInfo().objective_function_value > 1e-10 * scale:
            if out is not None:  # the closest the working set came: hints for a refined retry
                out.extend(_support_of(np.array(h.getSolution().col_value), colmap, w, allcols))
            return None
        if fix_b is not None:
            if solution is not None:
                solution["A"] = np.hstack(allcols)
                solution["x"] = np.array(h.getSolution().col_value)
                solution["colmap"] = np.asarray(colmap)
                solution["w"] = w
            return math.atan(float(fix_b))
    x = np.array(h.getSolution().col_value)
    if dr is not None and deriv is not None:
        y = np.array(h.getSolution().row_dual)
        deriv.append(_envelope(c, r, s, np.asarray(dr, float), np.hstack(allcols), np.asarray(colmap), w, x, y,
                               which))
    if out is not None:
        out.extend(_support_of(x, colmap, w, allcols))
    return math.atan(x[0])


def _candidate_pool(support, r, n_pool, hint):
    """Boundary candidates of :func:`interval_end_cg`: the hint's points and a fan around each, then the
    pool samples. Returns ``(w, number of hint points first)``."""
    w = boundary_samples(support, r, n_pool)
    if hint is None or not len(hint):
        return w, 0
    hw = np.asarray(hint, dtype=float).reshape(-1, 2)
    hw = np.vstack([hw, _boundary_fan(support, hw)])
    hw = hw[np.hypot(hw[:, 0] - r[0], hw[:, 1] - r[1]) > 1e-9 * _scale_of(support)]
    return np.vstack([hw, w]), len(hw)


def _initial_friction(hint_u):
    """COR-mass friction directions of :func:`interval_end_cg`'s first working set (16 regular ones, and a
    fan around each hinted direction first). Returns ``(directions, fan_done)``."""
    u = _friction_dirs(16)
    if hint_u is None or not len(hint_u):
        return u, False
    hu = np.asarray(hint_u, float).reshape(-1, 2)
    hu = hu[np.hypot(hu[:, 0], hu[:, 1]) > 0.5]
    th = np.arctan2(hu[:, 1], hu[:, 0])[:, None] + np.array(
        [0.0] + [sg * math.pi / 4 ** k for k in range(3, 9) for sg in (-1, 1)])[None, :]
    return np.vstack([np.column_stack([np.cos(th).ravel(), np.sin(th).ravel()]), u]), True


def _price_boundary(red, thr, pool, chosen, colmap) -> list:
    """New boundary columns of :func:`interval_end_cg`: the most negative reduced cost of each of 12
    stretches of the pool (spreading the new columns), at most 12; marks them ``chosen``."""
    new = []
    bad = np.nonzero(red < thr)[0]
    if len(bad):
        chunk = bad * 12 // pool.shape[1]
        order = np.lexsort((red[bad], chunk))
        first = np.ones(len(order), dtype=bool)
        first[1:] = chunk[order][1:] != chunk[order][:-1]
        k = bad[order[first]]
        k = k[np.argsort(red[k])[:12]]
        chosen[k] = True
        new.append(pool[:, k])
        colmap += list(k)
    return new


def _price_friction(y, thr, r, pr, fan_done, new, colmap) -> bool:
    """The COR-mass friction column priced exactly over the unit disk (appended to ``new``).

    The reduced cost is linear in the direction ``u``, so the best ``u`` is a normalised vector;
    the first time, a fan of directions around it is added too (the cutting-plane tail on the
    circle would otherwise take many rounds, its error shrinking about 4x per round). Returns
    the new ``fan_done``."""
    g = y[2:4] + y[4] * pr
    ng = float(np.hypot(*g))
    base = -float(y[:2] @ r)
    if base - ng < thr and ng > 0:
        thg = math.atan2(g[1], g[0])
        fan = thg + np.array([0.0] + [sg * math.pi / 4 ** k for k in range(3, 9) for sg in (-1, 1)])
        if fan_done:
            fan = fan[:1]
        uu = np.column_stack([np.cos(fan), np.sin(fan)])
        new.append(np.vstack([np.tile(r[:, None], (1, len(uu))), uu.T, (uu @ pr)[None, :]]))
        colmap += [-1] * len(uu)
        return True
    if base < thr:
        new.append(np.array([[r[0]], [r[1]], [0.0], [0.0], [0.0]]))
        colmap.append(-1)
    return fan_done


def _support_of(x, colmap, w, allcols):
    """The support of a solution of :func:`interval_end_cg`: its boundary points and COR-mass friction vectors."""
    cm = np.asarray(colmap)
    act = (cm >= 0) & (x > 0)
    fr = (cm < 0) & (x > 0)
    fr[:11] = False
    return [w[cm[act]], np.hstack(allcols)[2:4, fr].T.copy()]


@dataclass(frozen=True)
class ForceInterval:
    """Force directions ``f`` (angles, radians) for which ``r`` is in {COR}_f with sense ``sense``.

    The set is the closed angular interval ``[lo, hi]`` (``hi - lo < pi``),
    contained in the open half-plane ``sense * (c - r) x f > 0``. Endpoints at
    ``mid -/+ pi/2`` are open (the force line would pass through ``r``). The
    set for the opposite sense is the antipodal interval ``[lo + pi, hi + pi]``
    (reversing every load's sliding direction negates every wrench).

    Attributes
    ----------
    r : (2,) ndarray
    sense : int
    lo, hi : float
        Interval ends (``hi >= lo``), NaN when empty.
    feasible : bool
        False when no force direction makes ``r`` a COR of this sense.
    mid : float
        Angle of the reference direction ``sense * perp(c - r)`` (inside the half-plane).
    message : str
    """

    r: np.ndarray
    sense: int
    lo: float
    hi: float
    feasible: bool
    mid: float
    message: str = ""

    def margin(self, phi: float) -> float:
        """Signed angular distance of ``phi`` inside the interval (negative outside)."""
        if not self.feasible:
            return -math.pi
        d = (phi - self.mid + math.pi) % (2 * math.pi) - math.pi
        return min(d - (self.lo - self.mid), (self.hi - self.mid) - d)

    def contains(self, phi: float, tol: float = 0.0) -> bool:
        return self.margin(phi) >= -tol


def _interval_lp(c, support, r, s, settings, which):
    """One side of the force interval: min (which=-1) or max (+1) of b with f = e1 + b e2."""
    d = c - r
    nd = float(np.hypot(*d))
    e1 = s * perp(d) / nd
    e2 = perp(e1)
    A, pts, fric = lp_columns(support, r, s, settings)
    col_b = -np.array([0.0, 0.0, e2[0], e2[1], float(cross(c, e2))])
    Aeq = np.column_stack([A, col_b])
    beq = np.array([0.0, 0.0, e1[0], e1[1], float(cross(c, e1))])
    cost = np.zeros(Aeq.shape[1])
    cost[-1] = -which
    res = highs.solve(cost, Aeq, beq, free_last=True)
    mid = math.atan2(e1[1], e1[0])
    if res.status == 2:
        return None, mid
    if res.status == 3:  # unbounded: the interval reaches the force line through r (open end)
        return which * math.pi / 2, mid
    if res.status != 0:
        raise RuntimeError(f"force interval LP failed: {res.message}")
    return math.atan(res.x[-1]), mid


def force_interval_lp(contact, support, r, sense: int | None = None,
                      n_boundary: int = DEFAULT_N_BOUNDARY, n_friction: int = DEFAULT_N_FRICTION,
                      sides: Sequence[int] = (-1, 1), method: str = "auto",
                      n_pool: int = DEFAULT_N_POOL) -> ForceInterval:
    """The interval of force directions for which ``r`` is a COR (two linear-fractional LPs).

    For fixed ``r`` and sense ``s`` the achievable wrenches form a convex cone
    ``K``; the wrenches of a unit force at ``c`` form the plane
    ``{(f, c x f)}``, and ``r`` is in {COR}_f iff ``(f, c x f)`` lies in ``K``.
    Writing ``f = e1 + b e2`` with ``e1 = s perp(c - r)/|c - r|`` and
    ``e2 = perp(e1)`` (every such ``f`` has ``s (c - r) x f = |c - r| > 0``),
    the angle ``atan2(e1) + atan(b)`` is a monotone function of ``b``, and the
    extremes of ``b`` are two LPs (the Charnes-Cooper form of the
    linear-fractional angle parametrisation).

    Parameters
    ----------
    contact : (2,) array_like
    support : Disk or polygon
    r : (2,) array_like
    sense : {+1, -1}, optional
        Rotation sense; default +1 (counter-clockwise). The interval for the
        other sense is antipodal.
    n_boundary, n_friction : int
        Discretisation; the interval errs inward (it is a subset of the true one).
    sides : sequence of {-1, +1}
        Which ends to compute (both by default); an end not computed is reported
        as the open limit ``mid -/+ pi/2``.
    method : {"auto", "cg", "dense"}
        ``"dense"``: one LP over ``n_boundary`` samples per family and an
        inscribed ``n_friction``-gon. ``"cg"``: column generation over
        ``n_pool`` candidates per family with the COR-mass friction priced
        exactly (much smaller discretisation error; needs scipy's bundled
        HiGHS bindings). ``"auto"``: ``"cg"`` when available.
    n_pool : int
        Candidate pool of the column generation.

    Returns
    -------
    ForceInterval

    Raises
    ------
    InputError
        Bad input, contact at the CM, or ``r`` at the contact.

    Example
    -------
    >>> import math
    >>> from primitives.geometry import Disk
    >>> fi = force_interval_lp((-0.5, -0.5), Disk(1.0), (0.0, 0.0), sense=-1)
    >>> fi.contains(math.pi / 2)   # pushing along +y at (-0.5, -0.5) turns the disk clockwise
    True
    """
    c, _, support = _validate(contact, (1.0, 0.0), support)
    r = check_point(r, "r")
    s = 1 if sense is None else int(sense)
    if s not in (1, -1):
        raise InputError("sense", f"must be +1 or -1, got {sense!r}")
    if float(np.hypot(*(c - r))) <= 1e-12 * circumradius(support):
        raise InputError("r", "the COR must not be at the contact point")
    settings = LPSettings(int(n_boundary), int(n_friction))
    if method not in ("auto", "cg", "dense"):
        raise InputError("method", f"must be 'auto', 'cg' or 'dense', got {method!r}")
    use_cg = highs.available() and method != "dense"
    if method == "cg" and not highs.available():  # pragma: no cover
        raise InputError("method", "column generation needs scipy's bundled HiGHS bindings")
    return _force_interval(c, support, r, s, settings, tuple(sides), use_cg, int(n_pool))


def _force_interval(c, support, r, s, settings, sides, use_cg, n_pool) -> ForceInterval:
    """Unvalidated core of :func:`force_interval_lp`."""
    d = c - r
    mid = math.atan2(*(s * perp(d))[::-1])
    ends = {}
    for which in (-1, 1):
        if which not in sides:
            ends[which] = which * math.pi / 2
            continue
        if use_cg:
            try:
                val = interval_end_cg(c, support, r, s, which, n_pool)
            except CGFailure:
                val, _ = _interval_lp(c, support, r, s, settings.doubled().doubled(), which)
        else:
            val, _ = _interval_lp(c, support, r, s, settings, which)
        if val is None:
            return ForceInterval(r, s, math.nan, math.nan, False, mid, "no force direction makes r a COR")
        ends[which] = val
    return ForceInterval(r, s, mid + ends[-1], mid + ends[1], True, mid, "")
