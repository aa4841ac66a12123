# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled inner loops of the disk COR locus (elementwise versions of numpy code).

Each function here has a numpy reference that stays the definition:

* :func:`radial_distance` -- :func:`primitives.mechanics.locus.radial_distance_reference`
  (boundary distance of the disk locus along rays, eqs. 1-2 generalised; the
  same cubics and the same monotone Newton iteration from an upper bound);
* :func:`slip_points` -- :meth:`primitives.mechanics.sketch.batch.SlipFamily.points_reference`
  (boundary points of the cone-edge loci by (nu, polar angle) and their
  kinematic consistency);
* :func:`slip_zoom` -- :func:`primitives.mechanics.sketch.batch._zoom_reference` (the zoom search
  for the extremes of a linear function on the slipping loci, seed by seed: each seed stops on its
  own quiet steps, the reference when all seeds of the batch are quiet);
* :func:`stick_refine` -- the multisection of :func:`primitives.mechanics.sketch.batch._stick_ends`
  with ``reference=True`` (the sticking locus's ends, bracket by bracket);
* :func:`stick_grid` -- the grid membership of the same function with ``reference=True``;
* :func:`slip_grid` -- :func:`primitives.mechanics.sketch.batch._slip_grid_reference` (the first
  samples of the slipping loci: points, tips, the best sample of each locus and objective, senses);
* :func:`slip_zone` -- :func:`primitives.mechanics.sketch.batch._slip_zone_reference` (the CORs
  next to the zone edge where the angular velocity goes to infinity);
* :func:`slip_extremes` -- :func:`primitives.mechanics.sketch.batch._slip_extremes` with ``fused=False``
  (the whole slipping search of a batch: the values of ν, :func:`slip_grid`, :func:`slip_zoom`,
  :func:`slip_zone` and the numpy steps between them, as one call);
* :func:`stick_ends` -- :func:`primitives.mechanics.sketch.batch._stick_ends` with ``reference=True``
  (grid, memberships and multisection of the sticking ends as one call);
* :func:`arc_feasible` -- :func:`primitives.mechanics.sketch.arc_feasible_reference` (exact
  membership of a COR in the disk locus of some force in an arc: a cubic's
  minimum over an interval, in closed form).

The loops do per element what the vectorised code does per array, with what
depends on a row alone (a locus's force-line frame, the arc part of a membership
test, the cosines of a shared grid of angles) computed once per row; the only
differences are that an element's Newton iteration stops when its own step is
below 4 ulp instead of when every element's is (a few ulp), the C
library's ``tan`` against numpy's (an ulp, which can flip a membership test
only for a COR within rounding of the locus boundary), and two in the zoom
search: its radial Newton iterations start next to the previous ray's distance
where the cubic is already above its root (the same root to 4 ulp), and the
directions of a (ν, angle) stencil's rows come from the addition formulas
(a few ulp: near a sharp locus tip ~1e-13 of the COR's distance).
``tests/primitives/test_kernels.py`` compares each with its reference on random and edge
inputs. The modules fall back to the references when this extension is not
built.
"""
import numpy as np

from libc.math cimport cos, sin, tan, fabs, cbrt, sqrt, hypot, atan2, fmod, copysign, isfinite, pow, NAN, INFINITY
from libc.stdlib cimport qsort

cdef double _EPS4 = 4.0 * 2.220446049250313e-16


cdef inline double _newton_desc(double c3, double c2, double c1, double c0, double x) noexcept nogil:
    """Newton on the cubic c3 x^3 + c2 x^2 + c1 x + c0 (convex, increasing for x > 0) from above."""
    cdef double h, dh, step
    cdef int it
    for it in range(80):
        h = c3 * x * x * x + c2 * x * x + c1 * x + c0
        dh = 3.0 * c3 * x * x + 2.0 * c2 * x + c1
        step = h / dh
        if not isfinite(step):
            step = 0.0
        x -= step
        if fabs(step) <= _EPS4 * fabs(x) + 1e-300:
            break
    return x


cdef inline double _start(double c3, double c2, double c1, double c0, double ub, double hint) noexcept nogil:
    """Newton's start for the convex cubic of :func:`_radial` (negative at 0, one positive root): ``ub``, or
    the first of ``hint * (1 + 1e-7, 1 + 1e-3, 1 + 3e-2)`` below it where the cubic is >= 0 (so above the
    root too: from there the iterates decrease to the same root). ``hint`` NaN: ``ub``."""
    cdef double x
    cdef int k
    if not (hint > 0.0):
        return ub
    for k in range(3):
        x = hint * (1.0 + 1e-7 if k == 0 else (1.0 + 1e-3 if k == 1 else 1.0 + 3e-2))
        if x < ub and ((c3 * x + c2) * x + c1) * x + c0 >= 0.0:
            return x
    return ub


cdef inline double _radial_h(double S, double d, double a, double hint) noexcept nogil:
    """:func:`_radial` with Newton started next to ``hint`` (a nearby ray's distance) where that is above the
    root (see :func:`_start`): the same root, to the iteration's 4 ulp."""
    cdef double C2, k1, h_a, ub, ss, h_at_a, ub1, ub2, rw
    if not (S == S and d == d):
        return a
    if S < -1.0:
        S = -1.0
    elif S > 1.0:
        S = 1.0
    C2 = 1.0 - S * S
    if C2 < 0.0:
        C2 = 0.0
    k1 = d * d + 2.0 * S * a * d
    h_a = 2.0 * C2 * a * a * a + k1 * a - a * d * d
    if h_a > 0.0:
        ub = a * d * d / k1 if k1 > 0.0 else a
        ub = ub if ub < a else a
        return _newton_desc(C2, a * C2, k1, -a * d * d, _start(C2, a * C2, k1, -a * d * d, ub, hint))
    if -S * a >= d and d > 0.0:
        ss = -S
        h_at_a = ss * C2 * a * a * a + ss * d * d * a - a * a * d
        ub1 = a * a / (d * ss)
        ub2 = cbrt(a * a * d / (ss * C2)) if C2 > 0.0 else INFINITY
        ub = ub1 if ub1 < ub2 else ub2
        rw = _newton_desc(ss * C2, 0.0, ss * d * d, -a * a * d, _start(ss * C2, 0.0, ss * d * d, -a * a * d, ub, hint))
        if h_at_a <= 0.0:
            return rw if rw > a else a
        return a
    return a


cdef inline double _radial(double S, double d, double a) noexcept nogil:
    return _radial_h(S, d, a, NAN)


def radial_distance(const double[::1] S, const double[::1] d, double a, double[::1] out):
    """``out[i]`` = boundary distance of the disk locus along the ray with ``S[i] = u . n`` (see module)."""
    cdef Py_ssize_t i, n = S.shape[0]
    with nogil:
        for i in range(n):
            out[i] = _radial(S[i], d[i], a)


cdef inline double _sign(double x) noexcept nogil:
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    if x == 0.0:
        return 0.0
    return NAN


cdef struct _Frame:
    double nx, ny, d, sense, cx, cy, w, scale


cdef inline void _slip_frame(double nu, Py_ssize_t bi, const double[:, ::1] C, const double[::1] want,
                             const double[::1] scale, double phi0, _Frame* F) noexcept nogil:
    """The force-line frame of the cone-edge locus of row ``bi`` at ``nu`` (``SlipFamily.frame``)."""
    cdef double phi, fx, fy, mm, sg
    F.w = want[bi]
    phi = phi0 - F.w * nu
    fx = cos(phi)
    fy = sin(phi)
    F.cx = C[bi, 0]
    F.cy = C[bi, 1]
    mm = fx * F.cy - fy * F.cx
    sg = 1.0 if mm >= 0.0 else -1.0
    F.nx = -fy * sg
    F.ny = fx * sg
    F.d = fabs(mm)
    F.sense = -sg
    F.scale = scale[bi]


cdef inline bint _slip_at(const _Frame* F, double off, double ahx, double ahy, double a,
                          double* X, double* Y, double* hint=NULL) noexcept nogil:
    """The boundary point of the locus of frame ``F`` at polar angle ``off`` from its tip, and its
    kinematic consistency (see :func:`slip_points`). ``hint``: a nearby ray's distance, to start the
    radial Newton iteration from (:func:`_radial_h`), replaced by this ray's."""
    return _slip_cs(F, cos(off), sin(off), ahx, ahy, a, X, Y, hint)


cdef inline bint _slip_cs(const _Frame* F, double co, double so, double ahx, double ahy, double a,
                          double* X, double* Y, double* hint=NULL) noexcept nogil:
    """:func:`_slip_at` from the cosine and sine of the polar angle."""
    cdef double ux, uy, R, x, y, pr, s, mode
    # unit ray direction: the tip direction -n turned by off
    ux = -F.nx * co + F.ny * so
    uy = -F.ny * co - F.nx * so
    if hint == NULL:
        R = _radial(F.nx * ux + F.ny * uy, F.d, a)
    else:
        R = _radial_h(F.nx * ux + F.ny * uy, F.d, a, hint[0])
        hint[0] = R
    x = R * ux
    y = R * uy
    X[0] = x
    Y[0] = y
    pr = (F.cx - x) * ahx + (F.cy - y) * ahy
    s = -_sign(pr)
    if fabs(pr) <= 1e-14 * F.scale:
        s = 0.0
    mode = -s * _sign(x - F.cx)
    return (F.d > 1e-13 * F.scale) and s == F.sense and s != 0.0 and mode == F.w


cdef inline bint _slip_point(double nu, double off, Py_ssize_t bi, const double[:, ::1] C, const double[::1] want,
                             const double[::1] scale, double phi0, double ahx, double ahy, double a,
                             double* X, double* Y) noexcept nogil:
    """One boundary point of the cone-edge locus of row ``bi`` at ``nu``, polar angle ``off`` from its tip;
    returns its kinematic consistency (see :func:`slip_points`)."""
    cdef _Frame F
    _slip_frame(nu, bi, C, want, scale, phi0, &F)
    return _slip_at(&F, off, ahx, ahy, a, X, Y)


def slip_points(const double[::1] nu, const double[::1] off, const Py_ssize_t[::1] b, const double[:, ::1] C,
                const double[::1] want, const double[::1] scale, double phi0, double ahx, double ahy, double a,
                double[::1] X, double[::1] Y, unsigned char[::1] V):
    """Boundary points ``(X, Y)`` of the cone-edge loci at ``nu`` along polar angles ``off`` from each
    locus's tip, for rows ``b``, and their kinematic consistency ``V`` (see module)."""
    cdef Py_ssize_t i, n = nu.shape[0]
    cdef double x, y
    cdef _Frame F
    with nogil:
        for i in range(n):
            # consecutive points of one locus (same row and nu) share its frame: the same numbers
            if i == 0 or nu[i] != nu[i - 1] or b[i] != b[i - 1]:
                _slip_frame(nu[i], b[i], C, want, scale, phi0, &F)
            V[i] = _slip_at(&F, off[i], ahx, ahy, a, &x, &y)
            X[i] = x
            Y[i] = y


def slip_zoom(double[:, ::1] inc, double[:, ::1] x_nu, double[:, ::1] x_ang, double[:, ::1] px,
              double[:, ::1] py, const double[:, ::1] h_nu0, const double[:, ::1] h_ang0,
              const double[:, ::1] slope, const double[:, ::1] sg, double[:, ::1] gain,
              const double[:, ::1] C, const double[::1] want, const double[::1] scale, double phi0,
              double ahx, double ahy, double a, double w0, double w1, double nu_lo, double nu_hi,
              int iters, double shrink, int m_nu, int m_ang):
    """The zoom search of :func:`primitives.mechanics.sketch.batch._zoom_reference`, seed by seed, in place.

    Row ``b`` of the (B, S) arrays holds S seeds of the slipping loci of row ``b`` of the family
    (``C``, ``want``, ``scale``); each seed's iteration stops on its own quiet steps (the reference
    stops when every seed of the batch is quiet: a seed there may take a few more, gainless, steps).
    """
    cdef Py_ssize_t B = inc.shape[0], S = inc.shape[1], bi, si
    cdef int it, i, j, quiet, jb
    cdef double hn, ha, cur, best, bnu, bang, bx, by, nu, ang, x, y, v, g, sn, sa, sl, xn, xa, rel, rh, base, cb, sb
    cdef double cd[16]
    cdef double sd[16]
    cdef bint ok, rot = m_nu > 1 and m_ang <= 16     # several stencil rows share the offsets ha sa_j
    cdef _Frame F
    with nogil:
        for bi in range(B):
            for si in range(S):
                gain[bi, si] = 0.0
                cur = inc[bi, si]
                if not isfinite(cur):
                    continue
                hn = h_nu0[bi, si]
                ha = h_ang0[bi, si]
                sl = slope[bi, si]
                xn = x_nu[bi, si]
                xa = x_ang[bi, si]
                quiet = 0
                for it in range(iters):
                    best = -INFINITY
                    bnu = bang = bx = by = 0.0
                    if rot:
                        # the angles of a stencil row are base + ha sa_j: cos and sin by the addition formulas
                        for j in range(m_ang):
                            sa = (-1.0 + j * (2.0 / (m_ang - 1))) if m_ang > 1 else -1.0
                            cd[j] = cos(ha * sa)
                            sd[j] = sin(ha * sa)
                    for i in range(m_nu):
                        sn = (-1.0 + i * (2.0 / (m_nu - 1))) if m_nu > 1 else 0.0
                        nu = xn + hn * sn
                        if nu < nu_lo:
                            nu = nu_lo
                        elif nu > nu_hi:
                            nu = nu_hi
                        _slip_frame(nu, bi, C, want, scale, phi0, &F)   # one frame per row of the stencil
                        rh = hypot(px[bi, si], py[bi, si])               # the incumbent's distance, then the row's
                        if rot:
                            base = xa + sl * (nu - xn)
                            cb = cos(base)
                            sb = sin(base)
                        for j in range(m_ang):
                            sa = (-1.0 + j * (2.0 / (m_ang - 1))) if m_ang > 1 else -1.0   # np.linspace(-1, 1, m)
                            ang = xa + ha * sa + sl * (nu - xn)
                            if rot:
                                ok = _slip_cs(&F, cb * cd[j] - sb * sd[j], sb * cd[j] + cb * sd[j], ahx, ahy, a,
                                              &x, &y, &rh)
                            else:
                                ok = _slip_at(&F, ang, ahx, ahy, a, &x, &y, &rh)
                            if ok:
                                v = sg[bi, si] * (x * w0 + y * w1)
                                if v > best:
                                    best, bnu, bang, bx, by = v, nu, ang, x, y
                    g = 0.0
                    if best > cur:
                        g = best - cur
                        cur = best
                        xn, xa = bnu, bang
                        px[bi, si] = bx
                        py[bi, si] = by
                    gain[bi, si] = g
                    hn = hn / shrink
                    ha = ha / shrink
                    rel = g / (fabs(cur) if fabs(cur) > 1.0 else 1.0)
                    if rel <= 1e-14 and ha <= 1e-7:
                        quiet += 1
                    else:
                        quiet = 0
                    if quiet >= 2:
                        break
                inc[bi, si] = cur
                x_nu[bi, si] = xn
                x_ang[bi, si] = xa


cdef double _HALF_PI = 1.5707963267948966
cdef double _PI = 3.141592653589793
cdef double _TWO_PI = 6.283185307179586


cdef inline double _cubic(double c0, double c1, double c2, double c3, double t) noexcept nogil:
    return ((c3 * t + c2) * t + c1) * t + c0


cdef bint _poly_min_le0(double c0, double c1, double c2, double c3, double T1, double T2) noexcept nogil:
    """Does ``c0 + c1 T + c2 T^2 + c3 T^3 <= 0`` for some ``T`` in ``[T1, T2]`` (see the numpy reference)."""
    cdef bint ok, quad, real, odd, deg0
    cdef double T1f, T2f, A, B, C, disc, sq, qq, r1, r2, lead, r
    cdef int k
    if not (T1 <= T2):
        return False
    T1f = T1 if isfinite(T1) else 0.0
    T2f = T2 if isfinite(T2) else 0.0
    ok = (isfinite(T1) and _cubic(c0, c1, c2, c3, T1f) <= 0.0) or (isfinite(T2) and _cubic(c0, c1, c2, c3, T2f) <= 0.0)
    if ok:
        return True
    # critical points: 3 c3 T^2 + 2 c2 T + c1 = 0
    A = 3.0 * c3
    B = 2.0 * c2
    C = c1
    disc = B * B - 4.0 * A * C
    sq = sqrt(fabs(disc))
    qq = -0.5 * (B + copysign(sq, B))
    quad = A != 0.0
    if quad:
        r1 = qq / A
        r2 = C / qq if qq != 0.0 else NAN
    else:
        r1 = -C / B if B != 0.0 else NAN
        r2 = NAN
    real = (not quad) or disc >= 0.0
    if real:
        for k in range(2):
            r = r1 if k == 0 else r2
            if r >= T1 and r <= T2 and _cubic(c0, c1, c2, c3, r) <= 0.0:
                return True
    # infinite ends: sign of the leading coefficient
    if c3 != 0.0:
        lead = c3
    elif c2 != 0.0:
        lead = c2
    elif c1 != 0.0:
        lead = c1
    else:
        lead = c0
    odd = (c3 != 0.0) or (c2 == 0.0 and c1 != 0.0)
    deg0 = c3 == 0.0 and c2 == 0.0 and c1 == 0.0
    if T2 == INFINITY and (lead < 0.0 or (deg0 and c0 <= 0.0)):
        return True
    if T1 == -INFINITY and (((lead > 0.0) if odd else (lead < 0.0)) or (deg0 and c0 <= 0.0)):
        return True
    return False


cdef inline double _wrap(double x) noexcept nogil:
    cdef double m = fmod(x + _PI, _TWO_PI)
    if m != 0.0 and m < 0.0:
        m += _TWO_PI
    return m - _PI


cdef struct _Arc:
    double cn, ux, uy, T1, T2
    bint nan


cdef inline void _arc_pre(double s, double lo, double hi, double cx, double cy, _Arc* A) noexcept nogil:
    """What :func:`_arc_feasible` computes from the contact, the sense and the arc alone (not the COR)."""
    cdef double thc, psa, ln, lo1, hi1, lo2, hi2, plo, phi
    A.nan = not (s == s and lo == lo and hi == hi and cx == cx and cy == cy)
    if A.nan:
        return
    A.cn = hypot(cx, cy)
    thc = atan2(cy, cx)
    A.ux = cx / A.cn
    A.uy = cy / A.cn
    # psi interval
    psa = _wrap(lo - s * _HALF_PI - thc)
    ln = hi - lo
    lo1 = psa if psa > -_HALF_PI else -_HALF_PI
    hi1 = psa + ln if psa + ln < _HALF_PI else _HALF_PI
    lo2 = psa - 2.0 * _PI if psa - 2.0 * _PI > -_HALF_PI else -_HALF_PI
    hi2 = psa + ln - 2.0 * _PI if psa + ln - 2.0 * _PI < _HALF_PI else _HALF_PI
    if lo1 > hi1 and lo2 <= hi2:
        plo, phi = lo2, hi2
    else:
        plo, phi = lo1, hi1
    A.T1 = -INFINITY if plo <= -_HALF_PI else tan(plo)
    A.T2 = INFINITY if phi >= _HALF_PI else tan(phi)
    if plo > phi:
        A.T1, A.T2 = INFINITY, -INFINITY


cdef bint _arc_test(double rx, double ry, const _Arc* A, double a) noexcept nogil:
    """:func:`_arc_feasible` of the COR ``(rx, ry)`` from the precomputed part ``A`` (:func:`_arc_pre`)."""
    cdef double p, q, rho, cn, T1, T2
    cdef double k, i0, i1, i2, e0, e1, e2, a2c, o0, o1, o2, o3, tl, t1o, t2o
    if A.nan or not (rx == rx and ry == ry):
        return False
    cn = A.cn
    T1 = A.T1
    T2 = A.T2
    p = rx * A.ux + ry * A.uy
    q = ry * A.ux - rx * A.uy
    rho = hypot(rx, ry)
    if rho <= a:
        # inside the disk: quadratic in T
        k = a + rho
        i0 = (q * q + cn * cn) * k - 2.0 * a * cn * (cn - p)
        i1 = -2.0 * p * q * k + 2.0 * a * cn * q
        i2 = p * p * k
        return _poly_min_le0(i0, i1, i2, 0.0, T1, T2)
    # outside: cubic in T, with the linear constraint p + q T + |c| <= 0
    e2 = p * p
    e1 = -2.0 * p * q
    e0 = q * q + cn * cn
    a2c = a * a * cn
    o0 = -(p * e0) - a2c
    o1 = -(p * e1 + q * e0)
    o2 = -(p * e2 + q * e1) - a2c
    o3 = -(q * e2)
    t1o, t2o = T1, T2
    if q > 0.0:
        tl = (-cn - p) / q
        t2o = T2 if T2 < tl else tl
    elif q < 0.0:
        tl = (-cn - p) / q
        t1o = T1 if T1 > tl else tl
    elif p + cn > 0.0:
        t1o, t2o = INFINITY, -INFINITY
    return _poly_min_le0(o0, o1, o2, o3, t1o, t2o)


cdef bint _arc_feasible(double rx, double ry, double s, double lo, double hi, double cx, double cy,
                        double a) noexcept nogil:
    cdef _Arc A
    _arc_pre(s, lo, hi, cx, cy, &A)
    return _arc_test(rx, ry, &A, a)


def arc_feasible(const double[:, ::1] r, const double[::1] s, const double[::1] lo, const double[::1] hi,
                 const double[:, ::1] c, double a, unsigned char[::1] out):
    """``out[i]``: is ``r[i]`` in {COR}_f of the disk for some force angle in ``[lo[i], hi[i]]`` whose
    locus has rotation sense ``s[i]`` (:func:`primitives.mechanics.sketch.arc_feasible_reference`); ``c`` has one
    row per point or a single row for all."""
    cdef Py_ssize_t i, n = r.shape[0]
    cdef bint one = c.shape[0] == 1
    with nogil:
        for i in range(n):
            out[i] = _arc_feasible(r[i, 0], r[i, 1], s[i], lo[i], hi[i], c[0 if one else i, 0],
                                   c[0 if one else i, 1], a)


cdef inline bint _stick_in(double cx, double cy, double y, double sin_al, double scale, const _Arc* up,
                           const _Arc* down, double a) noexcept nogil:
    """Exact sticking membership of ``(cx, y)`` (as ``inside`` in :func:`primitives.mechanics.sketch.batch._stick_ends`:
    :func:`_arc_feasible` with sense ``sign(y - c_y)``), the arcs of both senses precomputed (``up``: s = +1,
    ``down``: s = -1)."""
    cdef double dy = y - cy
    if fabs(dy) * sin_al <= 1e-14 * scale:
        return False
    if dy > 0.0:
        return _arc_test(cx, y, up, a)
    if dy < 0.0:
        return _arc_test(cx, y, down, a)
    return False


cdef inline double _stick_multisect(double cx, double cy, double sin_al, double scale, const _Arc* up,
                                    const _Arc* down, double a, double* y_in, double yo, int m, int rounds,
                                    double rtol) noexcept nogil:
    """One bracket of the sticking ends' multisection: ``*y_in`` inside the sticking locus, ``yo`` outside, cut
    into ``m + 1`` parts per round from the outside towards the inside until it is below ``rtol`` (relative to
    ``max(scale, |y_in|)``); ``*y_in`` is updated, the outside end returned."""
    cdef int r, j, first
    cdef double yi = y_in[0], y = yo, prev
    for r in range(rounds):
        if not (fabs(yi - yo) > rtol * (scale if scale > fabs(yi) else fabs(yi))):
            break
        first = -1
        prev = yo
        for j in range(m):
            y = yo + (yi - yo) * ((j + 1.0) / (m + 1.0))
            if _stick_in(cx, cy, y, sin_al, scale, up, down, a):
                first = j
                break
            prev = y
        if first >= 0:
            yi = y
        yo = prev
    y_in[0] = yi
    return yo


def stick_refine(const double[::1] cx, const double[::1] cy, const double[::1] scale, const double[::1] lo,
                 const double[::1] hi, double sin_al, double a, double[::1] y_in, double[::1] y_out,
                 const unsigned char[::1] active, int m, int rounds, double rtol):
    """The multisection of :func:`primitives.mechanics.sketch.batch._stick_ends` (``reference=True``), bracket by bracket,
    in place: each bracket (``y_in`` inside the sticking locus of row ``i``, ``y_out`` outside) is cut into
    ``m + 1`` parts per round, from the outside towards the inside, until it is below ``rtol``."""
    cdef Py_ssize_t i, n = cx.shape[0]
    cdef int r, j, first
    cdef double yi, yo, y, prev
    cdef _Arc up, down
    with nogil:
        for i in range(n):
            if not active[i]:
                continue
            _arc_pre(1.0, lo[i], hi[i], cx[i], cy[i], &up)
            _arc_pre(-1.0, lo[i], hi[i], cx[i], cy[i], &down)
            yi = y_in[i]
            y_out[i] = _stick_multisect(cx[i], cy[i], sin_al, scale[i], &up, &down, a, &yi, y_out[i], m, rounds,
                                        rtol)
            y_in[i] = yi


cdef inline bint _slip_valid(const _Frame* F, double w, double x, double y, double ahx, double ahy) noexcept nogil:
    """Kinematic consistency of the COR ``(x, y)`` on the locus of frame ``F`` for slip mode ``w``
    (``SlipFamily.valid``; :func:`_slip_at` with ``w = F.w``)."""
    cdef double pr, s, mode
    pr = (F.cx - x) * ahx + (F.cy - y) * ahy
    s = -_sign(pr)
    if fabs(pr) <= 1e-14 * F.scale:
        s = 0.0
    mode = -s * _sign(x - F.cx)
    return (F.d > 1e-13 * F.scale) and s == F.sense and s != 0.0 and mode == w


def slip_grid(const double[:, ::1] NU, const double[::1] off, const double[:, ::1] C, const double[::1] want,
              const double[::1] scale, double phi0, double ahx, double ahy, double a, double w0, double w1,
              Py_ssize_t half, double[:, ::1] inc, double[:, ::1] ang, double[:, ::1] px, double[:, ::1] py,
              Py_ssize_t[:, ::1] idx, unsigned char[::1] cw, unsigned char[::1] ccw):
    """The first samples of the slipping loci in :func:`primitives.mechanics.sketch.batch._slip_extremes`:
    for every row ``b`` and column ``j`` (the locus at ``NU[b, j]``) the boundary points at the polar
    angles ``off`` from its tip and the tip itself (eq. 1: ``a^2/d``, or ``a`` when ``d >= a``), and of
    the consistent ones the largest ``w . r`` (column ``j`` of the (B, 2J) outputs) and the largest
    ``-w . r`` (column ``J + j``): value (``-inf`` if none), polar angle (0 for the tip), COR and sample
    index (the first of equal values, as ``np.argmax``); ``cw``/``ccw``: a consistent sample of that sense.

    ``half > 0``: rows ``b`` and ``b + half`` have the same contact and ``NU = 0`` (slip up and slip down
    without friction share one locus): its points are computed once and checked for both modes.
    """
    cdef Py_ssize_t B = NU.shape[0], J = NU.shape[1], n = off.shape[0], b, j, i, r, nr, rows[2]
    cdef double x, y, v, tipd
    cdef bint ok
    cdef _Frame F
    cdef double[::1] co = np.empty(n), so = np.empty(n)     # the angles are the same for every locus
    nr = half if half > 0 else B
    with nogil:
        for i in range(n):
            co[i] = cos(off[i])
            so[i] = sin(off[i])
        for b in range(B):
            cw[b] = 0
            ccw[b] = 0
        for b in range(nr):
            rows[0] = b
            rows[1] = b + half
            for j in range(J):
                _slip_frame(NU[b, j], b, C, want, scale, phi0, &F)
                for r in range(2 if half > 0 else 1):
                    inc[rows[r], j] = -INFINITY
                    inc[rows[r], J + j] = -INFINITY
                for i in range(n + 1):
                    if i < n:
                        _slip_cs(&F, co[i], so[i], ahx, ahy, a, &x, &y)
                    else:
                        tipd = a * a / (F.d if F.d > 0.0 else 1.0) if F.d < a else a
                        x = -F.nx * tipd
                        y = -F.ny * tipd
                    for r in range(2 if half > 0 else 1):
                        if i == 0:
                            ang[rows[r], j] = ang[rows[r], J + j] = off[0]
                            px[rows[r], j] = px[rows[r], J + j] = x
                            py[rows[r], j] = py[rows[r], J + j] = y
                            idx[rows[r], j] = idx[rows[r], J + j] = 0
                        ok = _slip_valid(&F, want[rows[r]], x, y, ahx, ahy)
                        if not ok:
                            continue
                        if F.sense < 0.0:
                            cw[rows[r]] = 1
                        elif F.sense > 0.0:
                            ccw[rows[r]] = 1
                        v = x * w0 + y * w1
                        if v > inc[rows[r], j]:
                            inc[rows[r], j] = v
                            ang[rows[r], j] = off[i] if i < n else 0.0
                            px[rows[r], j] = x
                            py[rows[r], j] = y
                            idx[rows[r], j] = i
                        if -v > inc[rows[r], J + j]:
                            inc[rows[r], J + j] = -v
                            ang[rows[r], J + j] = off[i] if i < n else 0.0
                            px[rows[r], J + j] = x
                            py[rows[r], J + j] = y
                            idx[rows[r], J + j] = i


def stick_grid(const double[::1] cx, const double[::1] cy, const double[::1] scale, const double[::1] lo,
               const double[::1] hi, double sin_al, double a, const double[:, ::1] ys, unsigned char[:, ::1] out):
    """``out[i, j]``: exact sticking membership of ``(cx[i], ys[i, j])`` (``inside`` in
    :func:`primitives.mechanics.sketch.batch._stick_ends`: :func:`arc_feasible` on the sticking line,
    rotation sense ``sign(y - c_y)``, nothing within rounding of the contact)."""
    cdef Py_ssize_t i, j, K = ys.shape[0], n = ys.shape[1]
    cdef _Arc up, down
    with nogil:
        for i in range(K):
            _arc_pre(1.0, lo[i], hi[i], cx[i], cy[i], &up)
            _arc_pre(-1.0, lo[i], hi[i], cx[i], cy[i], &down)
            for j in range(n):
                out[i, j] = _stick_in(cx[i], cy[i], ys[i, j], sin_al, scale[i], &up, &down, a)


cdef inline double _nmax(double x, double y) noexcept nogil:
    """``np.maximum``: NaN if either is NaN."""
    if x != x or y != y:
        return NAN
    return x if x >= y else y


cdef inline double _nmin(double x, double y) noexcept nogil:
    """``np.minimum``: NaN if either is NaN."""
    if x != x or y != y:
        return NAN
    return x if x <= y else y


def slip_zone(const double[::1] lam, const double[:, ::1] C, const double[::1] want, const double[::1] scale,
              const double[:, ::1] fx, const double[:, ::1] fy, const double[:, ::1] nx, const double[:, ::1] ny,
              const double[:, ::1] d, const double[:, ::1] sense, double ahx, double ahy, double a, double w0,
              double w1, double[:, ::1] best, double[:, ::1] qx, double[:, ::1] qy, unsigned char[::1] cw,
              unsigned char[::1] ccw):
    """The CORs next to the zone edge where ``omega -> inf`` in :func:`primitives.mechanics.sketch.batch._slip_extremes`
    (its numpy reference ``_slip_zone_reference``): for every row ``b`` and locus ``j`` (frame ``fx .. sense``),
    the points ``c + lam * (ah_y, -ah_x) + 1e-9 scale sense ah`` inside the locus (the disk closed form's
    margin, :func:`primitives.mechanics.locus.disk.disk_locus_margin`) and kinematically consistent; per row
    the largest ``w . r`` (``best[b, 0]``) and ``-w . r`` (``best[b, 1]``) among them (``-inf`` if none, the
    first of equal values in the order (j, lam)), their CORs, and whether one of each sense was found."""
    cdef Py_ssize_t B = fx.shape[0], J = fx.shape[1], L = lam.shape[0], b, j, l, k
    cdef double eps, nh0 = ahy, nh1 = -ahx, X, Y, x, y, dd, rho, x2d2, g_in, m_in, t, m_out, v, pr, s, mode
    with nogil:
        for b in range(B):
            best[b, 0] = best[b, 1] = -INFINITY
            qx[b, 0] = qx[b, 1] = C[b, 0] + lam[0] * nh0 + (1e-9 * scale[b] * sense[b, 0]) * ahx
            qy[b, 0] = qy[b, 1] = C[b, 1] + lam[0] * nh1 + (1e-9 * scale[b] * sense[b, 0]) * ahy
            cw[b] = 0
            ccw[b] = 0
            for j in range(J):
                eps = 1e-9 * scale[b] * sense[b, j]
                dd = d[b, j]
                for l in range(L):
                    X = C[b, 0] + lam[l] * nh0 + eps * ahx
                    Y = C[b, 1] + lam[l] * nh1 + eps * ahy
                    x = X * fx[b, j] + Y * fy[b, j]
                    y = X * nx[b, j] + Y * ny[b, j]
                    rho = hypot(x, y)
                    x2d2 = x * x + dd * dd
                    g_in = x2d2 * (a + rho) - 2.0 * a * dd * (dd - y)
                    m_in = _nmax(g_in, a * a * (rho - a))
                    t = -y
                    m_out = _nmax(_nmax(a * a * (a - rho), a * a * (dd - t)), t * x2d2 - a * a * dd)
                    if not (_nmin(m_in, m_out) <= 0.0):
                        continue
                    # kinematic consistency (SlipFamily.valid)
                    pr = (C[b, 0] - X) * ahx + (C[b, 1] - Y) * ahy
                    s = -_sign(pr)
                    if fabs(pr) <= 1e-14 * scale[b]:
                        s = 0.0
                    mode = -s * _sign(X - C[b, 0])
                    if not ((dd > 1e-13 * scale[b]) and s == sense[b, j] and s != 0.0 and mode == want[b]):
                        continue
                    if sense[b, j] < 0.0:
                        cw[b] = 1
                    elif sense[b, j] > 0.0:
                        ccw[b] = 1
                    v = X * w0 + Y * w1
                    for k in range(2):
                        if (v if k == 0 else -v) > best[b, k]:
                            best[b, k] = v if k == 0 else -v
                            qx[b, k] = X
                            qy[b, k] = Y


cdef inline void _top2(const double[:, ::1] inc, Py_ssize_t b, Py_ssize_t j0, Py_ssize_t J,
                       Py_ssize_t* first, Py_ssize_t* second) noexcept nogil:
    """The two largest of ``inc[b, j0:j0 + J]`` (``-inf`` for a non-finite value) as a stable descending
    ``np.argsort`` orders them (of equal values the first): their column offsets from ``j0``."""
    cdef Py_ssize_t j
    cdef double v, v1 = -INFINITY, v2 = -INFINITY
    first[0] = -1
    for j in range(J):
        v = inc[b, j0 + j] if isfinite(inc[b, j0 + j]) else -INFINITY
        if first[0] < 0 or v > v1:
            first[0], v1 = j, v
    second[0] = -1
    for j in range(J):
        if j == first[0]:
            continue
        v = inc[b, j0 + j] if isfinite(inc[b, j0 + j]) else -INFINITY
        if second[0] < 0 or v > v2:
            second[0], v2 = j, v
    if second[0] < 0:
        second[0] = first[0]


def slip_extremes(const double[:, ::1] C, const double[::1] want, const double[::1] scale, double phi0,
                  double ahx, double ahy, double a, double w0, double w1, double nu_lo, double nu_hi,
                  const double[::1] uni, const double[::1] fine, const double[::1] tgrid, const double[::1] off,
                  const double[::1] h_off, const double[::1] lam, Py_ssize_t half, int iters, double shrink,
                  int n_st, int polish, double err_floor, double[:, ::1] val, double[:, ::1] err, double[:, ::1] qx,
                  double[:, ::1] qy, unsigned char[::1] cw, unsigned char[::1] ccw):
    """:func:`primitives.mechanics.sketch.batch._slip_extremes` in one call (its reference is that function with
    ``fused=False``): the values of ν (``uni``, and uniform in the tip distance from the ``fine`` table where
    that is monotone), the first samples (:func:`slip_grid`), the polish of every column and the zooms from
    the two best columns and the ends of the friction interval (:func:`slip_zoom`), the ridge slopes, the
    zone-edge CORs (:func:`slip_zone`) and the choice of the extremes with their stated errors, row by row
    without numpy between the steps.

    ``uni`` has the ``n_nu`` uniform values of ν (one value, ``nu_lo``, when the friction is known), ``fine``
    65 and ``tgrid`` ``n_nu`` (``np.linspace(0, 1, n_nu)``) for the tip-distance values, ``off``/``h_off``
    the polar angles of the first samples and their spacings (``h_off`` one longer: the tip's), ``lam`` the
    zone-edge offsets. Column 0 of the (B, 2) outputs is the largest ``w . r`` (``-inf`` if none), column 1
    the smallest (``+inf``), with stated errors ``err`` and CORs ``(qx, qy)`` (NaN if none); ``cw``/``ccw``:
    a possible COR of that sense was sampled. ``iters <= 0``: the senses alone (no zoom; the values NaN).
    """
    cdef Py_ssize_t B = C.shape[0], n_nu = uni.shape[0], nf = fine.shape[0], b, i, j, k, s, o, jj, lo_i, J, S1, S2, S
    cdef Py_ssize_t f1, f2
    cdef double phi, fxv, fyv, mm, sg_, dd, span, t, x0, h_nu0, best, pot, v, sgn, bx, by
    cdef bint up, dn
    cdef bint interval = nu_hi > nu_lo
    J = 2 * n_nu if interval else 1
    S1 = 4 if J > 1 else 2
    S2 = 4 if J > 1 else 0
    NU_a = np.empty((B, J))
    fr = np.empty((6, B, J))
    cdef double[:, ::1] NU = NU_a
    cdef double[:, :, ::1] F = fr
    cdef double[::1] inv = np.empty(nf), tmp_nu = np.empty(nf), sl = np.empty(max(J, 2)), xs = np.empty(J)
    cdef double[::1] ys = np.empty(J)
    cdef Py_ssize_t[::1] by_nu = np.empty(J, dtype=np.intp)
    h_nu0 = (nu_hi - nu_lo) / (n_nu - 1) if interval else 0.0
    with nogil:
        for b in range(B):
            for j in range(n_nu if interval else 1):
                NU[b, j] = uni[j]
            if not interval:
                continue
            # values of nu uniform in the tip distance a^2/d, where 1/d is monotone in nu over the interval
            for i in range(nf):
                phi = phi0 - want[b] * fine[i]
                dd = fabs(cos(phi) * C[b, 1] - sin(phi) * C[b, 0])
                inv[i] = 1.0 / (dd if dd > 1e-12 * scale[b] else 1e-12 * scale[b])
            up = True
            dn = True
            for i in range(nf - 1):
                if not (inv[i + 1] - inv[i] >= 0.0):
                    up = False
                if not (inv[i + 1] - inv[i] <= 0.0):
                    dn = False
            if not (up or dn):
                for j in range(n_nu):
                    NU[b, n_nu + j] = uni[j]
                continue
            if not up:                                   # decreasing: the table reversed (sorted by 1/d)
                for i in range(nf):
                    tmp_nu[i] = inv[nf - 1 - i]
                for i in range(nf):
                    inv[i] = tmp_nu[i]
                for i in range(nf):
                    tmp_nu[i] = fine[nf - 1 - i]
            else:
                for i in range(nf):
                    tmp_nu[i] = fine[i]
            span = inv[nf - 1] - inv[0]
            if not (span > 1e-300):
                span = 1e-300
            lo_i = 0
            for j in range(n_nu):
                x0 = inv[0] + (inv[nf - 1] - inv[0]) * tgrid[j]
                t = (x0 - inv[0]) / span
                t = 0.0 if t < 0.0 else (1.0 if t > 1.0 else t)
                # np.interp on the normalised table
                if t >= (inv[nf - 1] - inv[0]) / span:
                    NU[b, n_nu + j] = tmp_nu[nf - 1]
                    continue
                while lo_i < nf - 2 and (inv[lo_i + 1] - inv[0]) / span <= t:
                    lo_i += 1
                x0 = (inv[lo_i] - inv[0]) / span
                v = (inv[lo_i + 1] - inv[0]) / span
                if v > x0:
                    NU[b, n_nu + j] = (tmp_nu[lo_i + 1] - tmp_nu[lo_i]) / (v - x0) * (t - x0) + tmp_nu[lo_i]
                else:
                    NU[b, n_nu + j] = tmp_nu[lo_i]
        # the force-line frames of every locus (SlipFamily.frame)
        for b in range(B):
            for j in range(J):
                phi = phi0 - want[b] * NU[b, j]
                fxv = cos(phi)
                fyv = sin(phi)
                mm = fxv * C[b, 1] - fyv * C[b, 0]
                sg_ = 1.0 if mm >= 0.0 else -1.0
                F[0, b, j] = fxv
                F[1, b, j] = fyv
                F[2, b, j] = -fyv * sg_
                F[3, b, j] = fxv * sg_
                F[4, b, j] = fabs(mm)
                F[5, b, j] = -sg_
    # 0. the first samples
    inc_a, ang_a, px_a, py_a = (np.empty((B, 2 * J)) for _ in range(4))
    aa_a = np.empty((B, 2 * J), dtype=np.intp)
    cw1, ccw1 = np.empty(B, dtype=np.uint8), np.empty(B, dtype=np.uint8)
    slip_grid(NU, off, C, want, scale, phi0, ahx, ahy, a, w0, w1, half, inc_a, ang_a, px_a, py_a, aa_a, cw1, ccw1)
    xnu_a = np.empty((B, 2 * J))
    h0_a = np.empty((B, 2 * J))
    sgc_a = np.empty((B, 2 * J))
    cdef double[:, ::1] inc = inc_a, ang = ang_a, px = px_a, py = py_a, xnu = xnu_a, h0 = h0_a, sgc = sgc_a
    cdef Py_ssize_t[:, ::1] aa = aa_a
    with nogil:
        for b in range(B):
            for s in range(2 * J):
                xnu[b, s] = NU[b, s % J]
                h0[b, s] = h_off[aa[b, s]] if h_off[aa[b, s]] > 1e-6 else 1e-6
                sgc[b, s] = 1.0 if s < J else -1.0
    # the zone edge where omega -> inf
    zb_a, zx_a, zy_a = np.empty((B, 2)), np.empty((B, 2)), np.empty((B, 2))
    cw2, ccw2 = np.empty(B, dtype=np.uint8), np.empty(B, dtype=np.uint8)
    slip_zone(lam, C, want, scale, fr[0], fr[1], fr[2], fr[3], fr[4], fr[5], ahx, ahy, a, w0, w1, zb_a, zx_a, zy_a,
              cw2, ccw2)
    cdef double[:, ::1] zb = zb_a, zx = zx_a, zy = zy_a
    cdef unsigned char[::1] c1 = cw1, cc1 = ccw1, c2 = cw2, cc2 = ccw2
    if iters <= 0:                      # the senses alone (they come from the first samples and the zone edge)
        for b in range(B):
            cw[b] = c1[b] | c2[b]
            ccw[b] = cc1[b] | cc2[b]
            for k in range(2):
                val[b, k] = err[b, k] = qx[b, k] = qy[b, k] = NAN
        return
    # 1. polish every column by a zoom in the polar angle alone
    zeros = np.zeros((B, 2 * J))
    slip_zoom(inc, xnu, ang, px, py, zeros, h0, zeros, sgc, np.empty((B, 2 * J)), C, want, scale, phi0, ahx, ahy,
              a, w0, w1, nu_lo, nu_hi, polish, shrink, 1, n_st)
    # 2. the ridge slopes and the seeds of the zooms in (nu, angle) and at the ends of the interval
    S = S1 + S2
    gi, gn, ga, gx, gy, ghn, gha, gsl, gsg, gg = (np.empty((B, S)) for _ in range(10))
    cdef double[:, ::1] Ginc = gi, Gnu = gn, Gang = ga, Gx = gx, Gy = gy, Ghn = ghn, Gha = gha, Gsl = gsl, Gsg = gsg
    cdef double[:, ::1] slope = np.zeros((B, 2 * J))
    cdef Py_ssize_t[:, ::1] seed = np.empty((B, S), dtype=np.intp)
    cdef double sh1 = shrink, sh4 = shrink ** polish
    with nogil:
        for b in range(B):
            for o in range(2):
                _top2(inc, b, o * J, J, &f1, &f2)
                if J > 1:
                    seed[b, 2 * o] = o * J + f1
                    seed[b, 2 * o + 1] = o * J + f2
                else:
                    seed[b, o] = o * J + f1
                if J == 1:
                    continue
                # stable argsort of the columns' nu (insertion sort)
                for j in range(J):
                    k = j
                    while k > 0 and xnu[b, o * J + by_nu[k - 1]] > xnu[b, o * J + j]:
                        by_nu[k] = by_nu[k - 1]
                        k -= 1
                    by_nu[k] = j
                for j in range(J):
                    xs[j] = xnu[b, o * J + by_nu[j]]
                    ys[j] = ang[b, o * J + by_nu[j]] if isfinite(inc[b, o * J + by_nu[j]]) else 0.0
                for j in range(J - 1):
                    dd = xs[j + 1] - xs[j]
                    sl[j] = _wrap(ys[j + 1] - ys[j]) / dd if dd > 1e-12 else 0.0
                for j in range(J):
                    if j == 0:
                        v = sl[0]
                    elif j == J - 1:
                        v = sl[J - 2]
                    else:
                        v = 0.5 * (sl[j] + sl[j - 1])
                    slope[b, o * J + by_nu[j]] = v
            if J > 1:
                seed[b, 4] = 0
                seed[b, 5] = n_nu - 1
                seed[b, 6] = J
                seed[b, 7] = J + n_nu - 1
            for s in range(S):
                jj = seed[b, s]
                Ginc[b, s] = inc[b, jj]
                Gnu[b, s] = xnu[b, jj]
                Gang[b, s] = ang[b, jj]
                Gx[b, s] = px[b, jj]
                Gy[b, s] = py[b, jj]
                Gsl[b, s] = slope[b, jj]
                Gsg[b, s] = sgc[b, jj]
                Ghn[b, s] = h_nu0 if s < S1 else 0.0
                Gha[b, s] = h0[b, jj] / (sh1 if s < S1 else sh4)
    g1 = [np.ascontiguousarray(x[:, :S1]) for x in (gi, gn, ga, gx, gy, ghn, gha, gsl, gsg, gg)]
    slip_zoom(g1[0], g1[1], g1[2], g1[3], g1[4], g1[5], g1[6], g1[7], g1[8], g1[9], C, want, scale, phi0, ahx,
              ahy, a, w0, w1, nu_lo, nu_hi, iters, shrink, n_st if J > 1 else 1, n_st)
    gi[:, :S1], gx[:, :S1], gy[:, :S1], gg[:, :S1] = g1[0], g1[3], g1[4], g1[9]
    if S2:
        g2 = [np.ascontiguousarray(x[:, S1:]) for x in (gi, gn, ga, gx, gy, ghn, gha, gsl, gsg, gg)]
        slip_zoom(g2[0], g2[1], g2[2], g2[3], g2[4], g2[5], g2[6], g2[7], g2[8], g2[9], C, want, scale, phi0, ahx,
                  ahy, a, w0, w1, nu_lo, nu_hi, iters - (polish - 1), shrink, 1, n_st)
        gi[:, S1:], gx[:, S1:], gy[:, S1:], gg[:, S1:] = g2[0], g2[3], g2[4], g2[9]
    cdef double[:, ::1] Gg = gg
    # 4. the extremes: the best seed of each objective or a zone-edge COR, the error from the seeds' last gains
    with nogil:
        for b in range(B):
            for k in range(2):
                sgn = 1.0 if k == 0 else -1.0
                best = -INFINITY
                bx = Gx[b, 0]
                by = Gy[b, 0]
                pot = -INFINITY
                for s in range(S):
                    if not (isfinite(Ginc[b, s]) and Gsg[b, s] == sgn):
                        continue
                    if Ginc[b, s] > best:
                        best, bx, by = Ginc[b, s], Gx[b, s], Gy[b, s]
                    v = Ginc[b, s] + 10.0 * Gg[b, s]
                    if v > pot:
                        pot = v
                if zb[b, k] > best:
                    best, bx, by = zb[b, k], zx[b, k], zy[b, k]
                if isfinite(best):
                    v = err_floor * (fabs(best) if fabs(best) > 1.0 else 1.0)
                    err[b, k] = pot - best if pot - best > v else v
                    qx[b, k] = bx
                    qy[b, k] = by
                else:
                    err[b, k] = 0.0
                    qx[b, k] = NAN
                    qy[b, k] = NAN
                val[b, k] = sgn * best
            cw[b] = c1[b] | c2[b]
            ccw[b] = cc1[b] | cc2[b]


cdef int _cmp_double(const void* x, const void* y) noexcept nogil:
    cdef double u = (<const double*> x)[0], v = (<const double*> y)[0]
    return -1 if u < v else (1 if u > v else 0)


def stick_ends(const double[::1] cx, const double[::1] cy, const double[::1] scale, const double[::1] rm,
               const double[::1] lo, const double[::1] hi, double sin_al, double a, const double[::1] u,
               const double[::1] lg, int m, int rounds, double rtol, double[:, ::1] ends):
    """:func:`primitives.mechanics.sketch.batch._stick_ends` in one call (its reference is that function with
    ``reference=True``; :func:`stick_grid` and :func:`stick_refine` are its steps): per row the grid of
    ordinates (``c_y + rm u``, ``c_y -/+ g`` with ``g`` geometric from ``1e-9 scale`` to ``rm`` over ``lg``, the
    tip line), sorted, its sticking memberships, and the multisection of the brackets of the first and the last
    member; ``ends[i]`` the outside ends of the two brackets (NaN where no grid point sticks)."""
    cdef Py_ssize_t K = cx.shape[0], nu = u.shape[0], ng = lg.shape[0], n = nu + 2 * ng + 1, i, j, i0, i1, e, jj
    cdef double s9, cn, tl, yi, yo, y, prev
    cdef int r, first
    cdef _Arc up, down
    cdef double[::1] ys = np.empty(n)
    with nogil:
        for i in range(K):
            s9 = 1e-9 * scale[i]
            for j in range(nu):
                ys[j] = cy[i] + rm[i] * u[j]
            for j in range(ng):
                y = s9 * pow(rm[i] / s9, lg[j])
                ys[nu + j] = cy[i] - y
                ys[nu + ng + j] = cy[i] + y
            cn = hypot(cx[i], cy[i])
            tl = (-a * a / cn - cx[i] * (cx[i] / cn)) / (cy[i] / cn)
            if not (isfinite(tl) and fabs(tl - cy[i]) < rm[i]):
                tl = cy[i] + rm[i]
            ys[n - 1] = tl
            qsort(&ys[0], n, sizeof(double), _cmp_double)
            _arc_pre(1.0, lo[i], hi[i], cx[i], cy[i], &up)
            _arc_pre(-1.0, lo[i], hi[i], cx[i], cy[i], &down)
            i0 = -1
            i1 = -1
            for j in range(n):
                if _stick_in(cx[i], cy[i], ys[j], sin_al, scale[i], &up, &down, a):
                    if i0 < 0:
                        i0 = j
                    i1 = j
            if i0 < 0:
                ends[i, 0] = NAN
                ends[i, 1] = NAN
                continue
            for e in range(2):
                jj = i0 if e == 0 else i1
                yi = ys[jj]
                if (e == 0 and jj == 0) or (e == 1 and jj == n - 1):
                    ends[i, e] = yi
                    continue
                yo = ys[jj - 1] if e == 0 else ys[jj + 1]
                ends[i, e] = _stick_multisect(cx[i], cy[i], sin_al, scale[i], &up, &down, a, &yi, yo, m, rounds,
                                              rtol)
