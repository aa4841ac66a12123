# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled inner loops of the disk COR locus (elementwise versions of numpy code).

Each function here has a numpy reference that stays the definition:

* :func:`radial_distance` -- :func:`primitives.locus._radial_distance_numpy`
  (boundary distance of the disk locus along rays, eqs. 1-2 generalised; the
  same cubics and the same monotone Newton iteration from an upper bound);
* :func:`slip_points` -- :meth:`primitives.sketch_batch._SlipFamily._points_numpy`
  (boundary points of the cone-edge loci by (nu, polar angle) and their
  kinematic consistency).

The loops do per element what the vectorised code does per array; the only
difference is that an element's Newton iteration stops when its own step is
below 4 ulp instead of when every element's is (a few ulp).
``tests/test_kernels.py`` compares each with its reference on random and edge
inputs. The modules fall back to the references when this extension is not
built.
"""
from libc.math cimport cos, sin, fabs, cbrt, isfinite, NAN, INFINITY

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


cdef inline double _radial(double S, double d, double a) noexcept nogil:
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
        return _newton_desc(C2, a * C2, k1, -a * d * d, ub if ub < a else a)
    if -S * a >= d and d > 0.0:
        ss = -S
        h_at_a = ss * C2 * a * a * a + ss * d * d * a - a * a * d
        ub1 = a * a / (d * ss)
        ub2 = cbrt(a * a * d / (ss * C2)) if C2 > 0.0 else INFINITY
        rw = _newton_desc(ss * C2, 0.0, ss * d * d, -a * a * d, ub1 if ub1 < ub2 else ub2)
        if h_at_a <= 0.0:
            return rw if rw > a else a
        return a
    return a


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


def slip_points(const double[::1] nu, const double[::1] off, const Py_ssize_t[::1] b, const double[:, ::1] C,
                const double[::1] want, const double[::1] scale, double phi0, double ahx, double ahy, double a,
                double[::1] X, double[::1] Y, unsigned char[::1] V):
    """Boundary points ``(X, Y)`` of the cone-edge loci at ``nu`` along polar angles ``off`` from each
    locus's tip, for rows ``b``, and their kinematic consistency ``V`` (see module)."""
    cdef Py_ssize_t i, n = nu.shape[0]
    cdef Py_ssize_t bi
    cdef double phi, fx, fy, cx, cy, mm, sg, nx, ny, d, sense, co, so, ux, uy, R, x, y, pr, s, mode, w
    with nogil:
        for i in range(n):
            bi = b[i]
            w = want[bi]
            phi = phi0 - w * nu[i]
            fx = cos(phi)
            fy = sin(phi)
            cx = C[bi, 0]
            cy = C[bi, 1]
            mm = fx * cy - fy * cx
            sg = 1.0 if mm >= 0.0 else -1.0
            nx = -fy * sg
            ny = fx * sg
            d = fabs(mm)
            sense = -sg
            co = cos(off[i])
            so = sin(off[i])
            # unit ray direction: the tip direction -n turned by off
            ux = -nx * co + ny * so
            uy = -ny * co - nx * so
            R = _radial(nx * ux + ny * uy, d, a)
            x = R * ux
            y = R * uy
            X[i] = x
            Y[i] = y
            pr = (cx - x) * ahx + (cy - y) * ahy
            s = -_sign(pr)
            if fabs(pr) <= 1e-14 * scale[bi]:
                s = 0.0
            mode = -s * _sign(x - cx)
            V[i] = (d > 1e-13 * scale[bi]) and s == sense and s != 0.0 and mode == w
