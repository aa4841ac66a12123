# cython: boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Compiled per-world port of :func:`simulator.quasistatic.solve_motion` (same algorithm, scalar loops).

Each world is solved on its own (a world's result never depends on its batch). The numpy
implementation in :mod:`simulator.quasistatic` is the reference; the tests compare both on
random worlds, kinks (CORs at support points) and grazing contacts.
"""
from libc.math cimport atan, atan2, cos, fabs, fmax, fmin, hypot, sin, sqrt, INFINITY, NAN

import numpy as np

cdef int STICK = 0
cdef int SLIP_UP = 1
cdef int SLIP_DOWN = 2
cdef int SEPARATE = 3


cdef inline double _sign(double x) nogil:
    if x > 0:
        return 1.0
    if x < 0:
        return -1.0
    return 0.0


cdef struct StickOut:
    double om
    double Fx, Fy
    double mres
    int kink
    bint unconverged


cdef StickOut _stick(int k, const double[:, ::1] W, const double[::1] P, double cx, double cy, double vx, double vy,
                     double[::1] ux, double[::1] uy, double[::1] aa, double[::1] bb, double[::1] qq) nogil:
    cdef StickOut out
    cdef int i, it
    cdef double vv = vx * vx + vy * vy
    cdef double scale = 0.0, speed = sqrt(vv), pu = 0.0
    for i in range(k):
        ux[i] = -(W[i, 1] - cy)
        uy[i] = W[i, 0] - cx
        aa[i] = ux[i] * ux[i] + uy[i] * uy[i]
        bb[i] = ux[i] * vx + uy[i] * vy
        qq[i] = fabs(ux[i] * vy - uy[i] * vx)
        if aa[i] > scale:
            scale = aa[i]
        pu += P[i] * sqrt(aa[i])
    scale = sqrt(scale)
    cdef double lo = -4.0 * speed / scale, hi = 4.0 * speed / scale
    cdef double g, h, s2, s, num, glo, ghi
    cdef bint bad_lo, bad_hi
    for it in range(60):
        glo = 0.0
        ghi = 0.0
        for i in range(k):
            s2 = fmax(vv + 2 * lo * bb[i] + lo * lo * aa[i], 0.0)
            s = sqrt(s2)
            if s > 0:
                glo += P[i] * (bb[i] + lo * aa[i]) / s
            s2 = fmax(vv + 2 * hi * bb[i] + hi * hi * aa[i], 0.0)
            s = sqrt(s2)
            if s > 0:
                ghi += P[i] * (bb[i] + hi * aa[i]) / s
        bad_lo = glo > 0
        bad_hi = ghi < 0
        if not (bad_lo or bad_hi):
            break
        if bad_lo:
            lo = lo * 8
        if bad_hi:
            hi = hi * 8
    cdef double o = 0.0, l0 = lo, u0 = hi, dxo = hi - lo
    cdef double tola = 1e-13 * pu, wida = speed / scale
    cdef double l, u, step, new
    cdef bint done = False, outb
    out.unconverged = True
    for it in range(200):
        g = 0.0
        h = 0.0
        for i in range(k):
            s2 = fmax(vv + 2 * o * bb[i] + o * o * aa[i], 0.0)
            s = sqrt(s2)
            if s > 0:
                g += P[i] * (bb[i] + o * aa[i]) / s
                h += P[i] * qq[i] * qq[i] / (s * s2)
        l = o if g < 0 else l0
        u = o if g > 0 else u0
        if h > 0:
            step = -g / h
        else:
            step = NAN
        new = o + step
        outb = (not (new == new)) or new <= l or new >= u or fabs(step) > 0.5 * fabs(dxo)
        if step != step:
            outb = True
        if outb:
            new = 0.5 * (l + u)
            dxo = 0.5 * (u - l)
        else:
            dxo = step
        done = (fabs(g) <= tola) or ((u - l) <= 4e-16 * (fabs(o) + wida))
        if done:
            out.unconverged = False
            break
        o = new
        l0 = l
        u0 = u
    out.om = o
    # force and kink
    cdef double Vx, Vy, sv, kink_tol = 1e-9 * speed
    out.Fx = 0.0
    out.Fy = 0.0
    out.mres = 0.0
    out.kink = -1
    for i in range(k):
        Vx = vx + o * ux[i]
        Vy = vy + o * uy[i]
        sv = hypot(Vx, Vy)
        if sv <= kink_tol:
            if out.kink < 0:
                out.kink = i
            continue
        out.Fx += P[i] * Vx / sv
        out.Fy += P[i] * Vy / sv
        out.mres += P[i] * (ux[i] * Vx + uy[i] * Vy) / sv
    return out


cdef inline double _dval(int k, const double[::1] P, double fx, double fy, double gx, double gy, double tau, double om,
                         double[::1] ux, double[::1] uy) nogil:
    cdef double D = 0.0, Vx, Vy
    cdef int i
    for i in range(k):
        Vx = fx + tau * gx + om * ux[i]
        Vy = fy + tau * gy + om * uy[i]
        D += P[i] * hypot(Vx, Vy)
    return D


cdef struct SlipOut:
    double vcx, vcy, om, Fx, Fy, res
    bint conv


cdef inline void _eig2(double a, double b, double d, double* v0, double* v1, double* e0x, double* e0y,
                       double* e1x, double* e1y) nogil:
    cdef double m = 0.5 * (a + d), r = hypot(0.5 * (a - d), b)
    v0[0] = m - r
    v1[0] = m + r
    cdef double th = 0.5 * atan2(2 * b, a - d)
    cdef double c = cos(th), s = sin(th)
    e1x[0] = c
    e1y[0] = s
    e0x[0] = -s
    e0y[0] = c


cdef SlipOut _slip(int k, const double[::1] P, double fx, double fy, double[::1] ux, double[::1] uy,
                   double[::1] sbuf) nogil:
    cdef SlipOut out
    cdef double gx = -fy, gy = fx
    cdef int i, it, j, inner
    cdef double una = 0.0, psa = 0.0, un
    for i in range(k):
        un = hypot(ux[i], uy[i])
        if un > una:
            una = un
        psa += P[i] * un
    psa = fmax(psa, 1e-300)
    cdef double tau = 0.0, om = 0.0, Vx, Vy, s, wgt
    cdef double m11, m12, m22, r1, r2, det, gu, fu
    for it in range(6):
        m11 = 0.0
        m12 = 0.0
        m22 = 0.0
        r2 = 0.0
        for i in range(k):
            Vx = fx + tau * gx + om * ux[i]
            Vy = fy + tau * gy + om * uy[i]
            s = hypot(Vx, Vy)
            wgt = P[i] / fmax(s, 1e-9)
            gu = gx * ux[i] + gy * uy[i]
            fu = fx * ux[i] + fy * uy[i]
            m11 += wgt
            m12 += wgt * gu
            m22 += wgt * (ux[i] * ux[i] + uy[i] * uy[i])
            r2 -= wgt * fu
        r1 = 0.0
        det = m11 * m22 - m12 * m12
        if not (fabs(det) > 1e-300):
            det = 1e-300
        tau = (m22 * r1 - m12 * r2) / det
        om = (m11 * r2 - m12 * r1) / det
    cdef double D = _dval(k, P, fx, fy, gx, gy, tau, om, ux, uy)
    cdef bint conv = False, stall, okB, zero, live, done
    cdef double res = INFINITY
    cdef double smin, sm, vhx, vhy, ehx, ehy, q0, q1, gv0, gv1, wm
    cdef double gR0, gR1, H00, H01, H11
    cdef double B00, B01, B10, B11, Bd, I00, I01, I10, I11
    cdef double ykx, yky, pj, gt0, gt1, T00, T01, T10, T11, Ht00, Ht01, Ht11, bb0, bb1, bn
    cdef double ev0, ev1, e0x, e0y, e1x, e1y, bp0, bp1, rho, pjs, den0, den1, S, dS, psi, dpsi, stp
    cdef double yp0, yp1, yn0, yn1, dz0, dz1, gs0, gs1, ykn, r, t, tn, on, Dn
    cdef double sf, Hf00, Hf01, Hf11, gf0, gf1, reg, hd
    for it in range(40):
        smin = INFINITY
        j = -1
        for i in range(k):
            Vx = fx + tau * gx + om * ux[i]
            Vy = fy + tau * gy + om * uy[i]
            s = hypot(Vx, Vy)
            sbuf[i] = s
            if P[i] > 0 and s < smin:
                smin = s
                j = i
        if j < 0:
            j = 0
        gR0 = 0.0
        gR1 = 0.0
        H00 = 0.0
        H01 = 0.0
        H11 = 0.0
        for i in range(k):
            if i == j:
                continue
            Vx = fx + tau * gx + om * ux[i]
            Vy = fy + tau * gy + om * uy[i]
            sm = fmax(sbuf[i], 1e-300)
            vhx = Vx / sm
            vhy = Vy / sm
            ehx = -vhy
            ehy = vhx
            q0 = gx * ehx + gy * ehy
            q1 = ux[i] * ehx + uy[i] * ehy
            gv0 = gx * vhx + gy * vhy
            gv1 = ux[i] * vhx + uy[i] * vhy
            wm = P[i] / sm
            gR0 += P[i] * gv0
            gR1 += P[i] * gv1
            H00 += wm * q0 * q0
            H01 += wm * q0 * q1
            H11 += wm * q1 * q1
        # kink term in y = v_j = f + B z, B = [g, u_j]
        B00 = gx
        B10 = gy
        B01 = ux[j]
        B11 = uy[j]
        Bd = B00 * B11 - B01 * B10
        okB = fabs(Bd) > 1e-10 * una
        if okB:
            I00 = B11 / Bd
            I11 = B00 / Bd
            I01 = -B01 / Bd
            I10 = -B10 / Bd
        else:
            I00 = 0.0
            I01 = 0.0
            I10 = 0.0
            I11 = 0.0
        ykx = fx + tau * gx + om * ux[j]
        yky = fy + tau * gy + om * uy[j]
        pj = P[j]
        # gt = B^-T gR ; Ht = B^-T HR B^-1
        gt0 = I00 * gR0 + I10 * gR1
        gt1 = I01 * gR0 + I11 * gR1
        T00 = H00 * I00 + H01 * I10
        T01 = H00 * I01 + H01 * I11
        T10 = H01 * I00 + H11 * I10
        T11 = H01 * I01 + H11 * I11
        Ht00 = I00 * T00 + I10 * T10
        Ht01 = I00 * T01 + I10 * T11
        Ht11 = I01 * T01 + I11 * T11
        bb0 = gt0 - (Ht00 * ykx + Ht01 * yky)
        bb1 = gt1 - (Ht01 * ykx + Ht11 * yky)
        bn = hypot(bb0, bb1)
        _eig2(Ht00, Ht01, Ht11, &ev0, &ev1, &e0x, &e0y, &e1x, &e1y)
        ev0 = fmax(ev0, 0.0)
        ev1 = fmax(ev1, 0.0)
        bp0 = e0x * bb0 + e0y * bb1
        bp1 = e1x * bb0 + e1y * bb1
        zero = bn <= pj
        rho = 0.0
        pjs = fmax(pj, 1e-300)
        live = not zero
        for inner in range(30):
            if not live:
                break
            den0 = ev0 * rho + pjs
            den1 = ev1 * rho + pjs
            S = bp0 * bp0 / (den0 * den0) + bp1 * bp1 / (den1 * den1)
            dS = -2.0 * (bp0 * bp0 * ev0 / (den0 * den0 * den0) + bp1 * bp1 * ev1 / (den1 * den1 * den1))
            psi = S ** -0.5 - 1.0
            dpsi = -0.5 * S ** -1.5 * dS
            if dpsi > 0:
                stp = -psi / dpsi
            else:
                stp = INFINITY
            rho = rho + fmin(stp, 1e6 * (1.0 + rho))
            live = fabs(stp) > 1e-14 * (1.0 + rho)
        if zero:
            yn0 = 0.0
            yn1 = 0.0
        else:
            yp0 = -bp0 * rho / (ev0 * rho + pjs)
            yp1 = -bp1 * rho / (ev1 * rho + pjs)
            yn0 = e0x * yp0 + e1x * yp1
            yn1 = e0y * yp0 + e1y * yp1
        dz0 = I00 * (yn0 - ykx) + I01 * (yn1 - yky)
        dz1 = I10 * (yn0 - ykx) + I11 * (yn1 - yky)
        if not okB:
            # plain Newton on the full dissipation
            gf0 = 0.0
            gf1 = 0.0
            Hf00 = 0.0
            Hf01 = 0.0
            Hf11 = 0.0
            for i in range(k):
                Vx = fx + tau * gx + om * ux[i]
                Vy = fy + tau * gy + om * uy[i]
                sf = fmax(sbuf[i], 1e-300)
                vhx = Vx / sf
                vhy = Vy / sf
                ehx = -vhy
                ehy = vhx
                q0 = gx * ehx + gy * ehy
                q1 = ux[i] * ehx + uy[i] * ehy
                gf0 += P[i] * (gx * vhx + gy * vhy)
                gf1 += P[i] * (ux[i] * vhx + uy[i] * vhy)
                Hf00 += P[i] / sf * q0 * q0
                Hf01 += P[i] / sf * q0 * q1
                Hf11 += P[i] / sf * q1 * q1
            reg = 1e-14 * (Hf00 + Hf11) + 1e-300
            Hf00 += reg
            Hf11 += reg
            hd = Hf00 * Hf11 - Hf01 * Hf01
            dz0 = -(Hf11 * gf0 - Hf01 * gf1) / hd
            dz1 = -(-Hf01 * gf0 + Hf00 * gf1) / hd
        # optimality residual
        ykn = hypot(ykx, yky)
        if ykn > 0:
            gs0 = gR0 + B00 * pj * ykx / fmax(ykn, 1e-300) + B10 * pj * yky / fmax(ykn, 1e-300)
            gs1 = gR1 + B01 * pj * ykx / fmax(ykn, 1e-300) + B11 * pj * yky / fmax(ykn, 1e-300)
        else:
            gs0 = gR0
            gs1 = gR1
        r = hypot(gs0, gs1) / psa
        if okB and zero and ykn <= 1e-14:
            r = 0.0
        done = r <= 1e-12
        res = r
        if done:
            conv = True
            break
        t = 1.0
        Dn = D
        tn = tau
        on = om
        for inner in range(40):
            tn = tau + t * dz0
            on = om + t * dz1
            Dn = _dval(k, P, fx, fy, gx, gy, tn, on, ux, uy)
            if not (Dn > D * (1 + 1e-15)):
                break
            t = 0.5 * t
        if Dn <= D * (1 + 1e-15):
            tau = tn
            om = on
            D = Dn
        stall = (t < 1e-12) or (hypot(t * dz0, t * dz1) <= 1e-16 * (1 + fabs(om) * una + fabs(tau)))
        if stall:
            break
    # exact sub-gradient test at the nearest support point
    smin = INFINITY
    j = -1
    for i in range(k):
        Vx = fx + tau * gx + om * ux[i]
        Vy = fy + tau * gy + om * uy[i]
        s = hypot(Vx, Vy)
        if P[i] > 0 and s < smin:
            smin = s
            j = i
    if j < 0:
        j = 0
    B01 = ux[j]
    B11 = uy[j]
    Bd = gx * B11 - B01 * gy
    okB = fabs(Bd) > 1e-10 * una
    cdef double zj0 = 0.0, zj1 = 0.0, go0 = 0.0, go1 = 0.0, ph0 = 0.0, ph1 = 0.0, sj
    cdef bint stuck = False
    if okB:
        I00 = B11 / Bd
        I11 = gx / Bd
        I01 = -B01 / Bd
        I10 = -gy / Bd
        zj0 = -(I00 * fx + I01 * fy)
        zj1 = -(I10 * fx + I11 * fy)
        for i in range(k):
            if i == j:
                continue
            Vx = fx + zj0 * gx + zj1 * ux[i]
            Vy = fy + zj0 * gy + zj1 * uy[i]
            sj = hypot(Vx, Vy)
            if sj > 0:
                go0 += P[i] * (gx * Vx + gy * Vy) / sj
                go1 += P[i] * (ux[i] * Vx + uy[i] * Vy) / sj
        ph0 = -(I00 * go0 + I10 * go1)
        ph1 = -(I01 * go0 + I11 * go1)
        stuck = (hypot(ph0, ph1) <= P[j] * (1 + 1e-12)) and P[j] > 0
    if stuck:
        tau = zj0
        om = zj1
        res = 0.0
    out.conv = conv or stuck or (res <= 1e-9)
    out.res = res
    out.Fx = 0.0
    out.Fy = 0.0
    for i in range(k):
        if stuck and i == j:
            out.Fx += ph0
            out.Fy += ph1
            continue
        Vx = fx + tau * gx + om * ux[i]
        Vy = fy + tau * gy + om * uy[i]
        s = hypot(Vx, Vy)
        if s > 0:
            out.Fx += P[i] * Vx / s
            out.Fy += P[i] * Vy / s
    out.vcx = fx + tau * gx
    out.vcy = fy + tau * gy
    out.om = om
    return out


def solve_batch(const double[:, :, ::1] W, const double[:, ::1] P, const double[:, ::1] C,
                const double[:, ::1] Nrm, const double[:, ::1] VP, const double[::1] MU, const double[::1] MUS):
    """Solve every world (loads already normalised, normals unit). Returns the arrays of ``Motion``."""
    cdef Py_ssize_t N = P.shape[0], k = P.shape[1], n
    twist_a = np.zeros((N, 3))
    vc_a = np.zeros((N, 2))
    force_a = np.zeros((N, 2))
    mode_a = np.full(N, SEPARATE, dtype=np.int64)
    conv_a = np.ones(N, dtype=bool)
    res_a = np.zeros(N)
    cdef double[:, ::1] twist = twist_a
    cdef double[:, ::1] vcv = vc_a
    cdef double[:, ::1] force = force_a
    cdef long long[::1] mode = mode_a
    cdef unsigned char[::1] convv = conv_a.view(np.uint8)
    cdef double[::1] resv = res_a
    ux_a = np.empty(k)
    uy_a = np.empty(k)
    aa_a = np.empty(k)
    bb_a = np.empty(k)
    qq_a = np.empty(k)
    sb_a = np.empty(k)
    cdef double[::1] ux = ux_a, uy = uy_a, aa = aa_a, bb = bb_a, qq = qq_a, sb = sb_a
    cdef double cx, cy, nx, ny, vx, vy, vn, tx, ty, uu, along, basex, basey, ex, ey, room, Fbx, Fby, ft, et, beta
    cdef double ang, nu, sgn, phi, fdx, fdy, nvc, sc, rel, relt, ujx, ujy, pjv
    cdef StickOut so
    cdef SlipOut sl
    cdef double vcx, vcy, om, Fx, Fy
    cdef bint stick, consistent
    cdef int md
    with nogil:
        for n in range(N):
            cx = C[n, 0]
            cy = C[n, 1]
            nx = Nrm[n, 0]
            ny = Nrm[n, 1]
            vx = VP[n, 0]
            vy = VP[n, 1]
            vn = nx * vx + ny * vy
            if not (vn > 1e-14 * hypot(vx, vy)):
                continue
            so = _stick(k, W[n], P[n], cx, cy, vx, vy, ux, uy, aa, bb, qq)
            tx = -ny
            ty = nx
            Fx = so.Fx
            Fy = so.Fy
            if so.kink >= 0:
                ujx = ux[so.kink]
                ujy = uy[so.kink]
                pjv = P[n, so.kink]
                uu = ujx * ujx + ujy * ujy
                along = -so.mres / uu
                basex = along * ujx
                basey = along * ujy
                ex = -ujy / sqrt(uu)
                ey = ujx / sqrt(uu)
                room = sqrt(fmax(pjv * pjv - (basex * basex + basey * basey), 0.0))
                Fbx = Fx + basex
                Fby = Fy + basey
                ft = Fbx * tx + Fby * ty
                et = ex * tx + ey * ty
                if fabs(et) > 0:
                    beta = -ft / et
                else:
                    beta = 0.0
                beta = fmin(fmax(beta, -room), room)
                Fx = Fbx + beta * ex
                Fy = Fby + beta * ey
            ang = atan2(vx * Fy - vy * Fx, vx * Fx + vy * Fy) + atan2(nx * vy - ny * vx, nx * vx + ny * vy)
            nu = atan(MU[n])
            stick = fabs(ang) <= nu * (1 + 1e-12) + 1e-13
            if stick:
                vcx = vx
                vcy = vy
                om = so.om
                md = STICK
                convv[n] = not so.unconverged
                resv[n] = 0.0
            else:
                sgn = _sign(ang)
                phi = sgn * nu
                fdx = cos(phi) * nx + sin(phi) * tx
                fdy = cos(phi) * ny + sin(phi) * ty
                sl = _slip(k, P[n], fdx, fdy, ux, uy, sb)
                Fx = sl.Fx
                Fy = sl.Fy
                nvc = nx * sl.vcx + ny * sl.vcy
                if nvc > 0:
                    sc = vn / nvc
                else:
                    sc = 0.0
                vcx = sl.vcx * sc
                vcy = sl.vcy * sc
                om = sl.om * sc
                rel = vx * (vcy - vy) - vy * (vcx - vx)
                md = SLIP_UP if rel > 0 else SLIP_DOWN
                relt = (vcx - vx) * tx + (vcy - vy) * ty
                consistent = (nvc > 0) and (relt * sgn <= 1e-9 * hypot(vx, vy))
                convv[n] = sl.conv and consistent
                resv[n] = sl.res
            vcv[n, 0] = vcx
            vcv[n, 1] = vcy
            twist[n, 0] = vcx - om * (-cy)
            twist[n, 1] = vcy - om * cx
            twist[n, 2] = om
            force[n, 0] = Fx * MUS[n]
            force[n, 1] = Fy * MUS[n]
            mode[n] = md
    return twist_a, vc_a, mode_a, force_a, conv_a, res_a
