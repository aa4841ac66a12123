"""The compiled kernels (primitives.mechanics._kernels, primitives.lp._tableau) against their Python references.

Each kernel is an elementwise loop of vectorised numpy code that stays the
definition; the only intended difference is the Newton stopping rule (per
element instead of per array), worth a few ulp.
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_lp_small import HEPT, POOL, RECT, STALL_RAD, _points, _rotated

from primitives.lp import columns as lp_columns
from primitives.lp import small as lp_small
from primitives.lp.small import SmallLPFailure
from primitives.mechanics import kernels as mechanics_kernels
from primitives.mechanics.locus import disk as locus
from primitives.mechanics.sketch import batch as sketch_batch
from primitives.mechanics.support import boundary_samples, inside_support

kernels = mechanics_kernels.compiled
needs_ext = pytest.mark.skipif(kernels is None, reason="primitives.mechanics._kernels is not built (SENSORLESS_NO_EXT)")
needs_lp_ext = pytest.mark.skipif(lp_small.compiled is None, reason="primitives.lp._tableau is not built")


def test_extension_is_built_unless_opted_out():
    # CI builds it (pip install -e .): a silent fallback to numpy would hide a broken build
    if os.environ.get("SENSORLESS_NO_EXT"):
        # opted out (at build or run time): every caller must be on its Python reference
        from simulator import quasistatic
        assert kernels is None and lp_small.compiled is None and quasistatic._compiled is None
        return
    assert kernels is not None, "primitives.mechanics._kernels failed to build or import"
    assert sketch_batch._kernels is kernels
    assert lp_small.compiled is not None, "primitives.lp._tableau failed to build or import"


def _rel(x, y):
    x, y = np.asarray(x), np.asarray(y)
    same = (x == y) | (np.isnan(x) & np.isnan(y))
    with np.errstate(invalid="ignore"):
        d = np.abs(x - y) / np.maximum(np.abs(y), 1e-300)
    return np.where(same, 0.0, d)


@needs_ext
def test_radial_distance_matches_numpy_on_random_rays():
    rng = np.random.default_rng(7)
    S = rng.uniform(-1.0, 1.0, 20000)
    d = np.exp(rng.uniform(math.log(1e-6), math.log(1e3), S.shape))
    for a in (1e-3, 0.7, 1.0, 25.0):
        ref = locus.radial_distance_reference(S, d * a, a)
        got = locus.radial_distance(S, d * a, a)
        assert got.shape == ref.shape
        assert float(np.max(_rel(got, ref))) < 1e-13


@needs_ext
def test_radial_distance_edge_values():
    a = 1.3
    S = np.array([-1.0, 1.0, 0.0, -1.0, 1.0, -0.999999999, 1.5, -2.0, np.nan, 0.3, -0.5, -1.0])
    d = np.array([1e-12, 1e-12, 5.0, 2.0, 0.0, 1e4, 0.5, 0.5, 1.0, np.nan, 0.0, 1e-300])
    with np.errstate(over="ignore"):
        ref = locus.radial_distance_reference(S, d, a)
    got = locus.radial_distance(S, d, a)
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    assert float(np.max(_rel(got, ref))) < 1e-13
    # broadcasting of a scalar d, and (n, m) shapes, as the callers use it
    S2 = np.linspace(-1, 1, 12).reshape(3, 4)
    assert np.allclose(locus.radial_distance(S2, 0.4, a), locus.radial_distance_reference(S2, 0.4, a), rtol=1e-13)


@needs_ext
@settings(max_examples=200, deadline=None)
@given(S=st.floats(-1.0, 1.0), d=st.floats(1e-9, 1e3), a=st.floats(1e-3, 1e2))
def test_radial_distance_matches_numpy_on_drawn_rays(S, d, a):
    R = float(locus.radial_distance(np.array([S]), np.array([d]), a)[0])
    ref = float(locus.radial_distance_reference(np.array([S]), np.array([d]), a)[0])
    assert R == pytest.approx(ref, rel=1e-12, abs=1e-300)


def _family(rng, B, alpha):
    C = np.column_stack([-rng.uniform(0.1, 2.0, B), rng.uniform(0.05, 2.0, B)])
    up = rng.uniform(size=B) < 0.5
    scale = np.hypot(C[:, 0], C[:, 1]) + 1.0
    return sketch_batch.SlipFamily(C, alpha, up, 1.1, scale)


@needs_ext
@pytest.mark.parametrize("alpha", [0.4, math.pi / 2, 2.2])
def test_slip_points_match_numpy(alpha):
    rng = np.random.default_rng(11)
    B = 40
    fam = _family(rng, B, alpha)
    shape = (B, 3, 5, 5)
    nu = rng.uniform(0.0, 0.6, shape)
    off = rng.uniform(-math.pi, math.pi, shape)
    b = np.broadcast_to(np.arange(B)[:, None, None, None], shape)
    X0, Y0, V0 = fam.points_reference(nu, off, b)
    X1, Y1, V1 = fam.points(nu, off, b)
    assert X1.shape == shape and V1.dtype == bool
    assert float(np.max(_rel(X1, X0))) < 1e-12 and float(np.max(_rel(Y1, Y0))) < 1e-12
    assert np.array_equal(V1, V0)
    assert 0 < int(V0.sum()) < V0.size    # both consistent and inconsistent CORs were exercised


@needs_ext
def test_linear_extremes_unchanged_by_the_kernels(monkeypatch):
    """The batched sketch extremes with and without the compiled kernels agree to rounding."""
    C = np.array([[-0.8, 0.5], [-1.0, 0.3], [-0.4, 0.9], [-1.2, 0.2]])
    alpha = math.radians(70)
    ah = np.array([math.cos(alpha), math.sin(alpha)])
    got = sketch_batch.linear_extremes(C, alpha, (0.0, 0.25), 1.2, ah)
    monkeypatch.setattr(sketch_batch, "_kernels", None)
    monkeypatch.setattr(locus, "_kernels", None)
    ref = sketch_batch.linear_extremes(C, alpha, (0.0, 0.25), 1.2, ah)
    assert np.array_equal(got.ok, ref.ok)
    for name in ("vmax", "vmin", "stick"):
        g, r = getattr(got, name), getattr(ref, name)
        fin = np.isfinite(r)
        assert np.array_equal(fin, np.isfinite(g))
        assert np.allclose(g[fin], r[fin], rtol=1e-9, atol=1e-12)


@needs_lp_ext
def test_compiled_tableau_matches_the_python_reference():
    """Same LP, same pivoting rules: the ends agree up to the stall tolerance, feasibility exactly, the
    envelope derivatives closely (a tie between bases may differ), and the compiled constants are the
    reference's."""
    from primitives.lp import _tableau as _lp_kernel

    assert _lp_kernel.CONSTANTS.keys() == lp_columns.CONSTANTS.keys()
    for name, v in _lp_kernel.CONSTANTS.items():
        assert np.allclose(lp_columns.CONSTANTS[name], v, rtol=0, atol=0), name
    rng = np.random.default_rng(21)
    n_cmp = n_inside = 0
    for poly, th in ((RECT, 0.3), (HEPT, 1.1), (RECT, 2.0)):
        P = _rotated(poly, th)
        pv = np.asarray(P.exterior.coords)[:-1]
        c = pv[np.argmin(pv[:, 0])]
        for r in np.vstack([_points(rng, 30), rng.normal(scale=1e-3, size=(6, 2))]):
            if np.hypot(*(c - r)) < 1e-3:
                continue
            w = boundary_samples(P, r, POOL)
            inside = inside_support(P, r)
            dr = rng.normal(size=2)
            for s in (1, -1):
                try:
                    ref, iref = lp_small.interval_reference(c, r, s, w, inside, dr=dr)
                except SmallLPFailure:  # pragma: no cover - the reference fell back
                    continue
                got, igot = lp_small.interval(c, r, s, w, inside, dr=dr)
                assert (got[-1] is None) == (ref[-1] is None), (r, s)
                if ref[-1] is None:
                    continue
                for k in (-1, 1):
                    assert abs(got[k] - ref[k]) <= STALL_RAD, (r, s, k, got[k], ref[k])
                    if "deriv" in iref[k] and "deriv" in igot[k] and abs(ref[k]) < 1.4:
                        assert igot[k]["deriv"] == pytest.approx(iref[k]["deriv"], rel=0.05, abs=1e-6)
                # a warm start from the compiled solution is accepted by the reference and vice versa
                again, _ = lp_small.interval_reference(c, r, s, w, inside, warm=igot)
                assert abs(again[-1] - ref[-1]) <= STALL_RAD and abs(again[1] - ref[1]) <= STALL_RAD
                n_cmp += 1
                n_inside += inside
    assert n_cmp >= 100 and n_inside >= 10


@needs_ext
@pytest.mark.parametrize("per_point", [False, True])
def test_arc_feasible_matches_numpy(per_point):
    from primitives.mechanics.sketch import disk as sketch

    rng = np.random.default_rng(5)
    n = 40000
    a = 1.2
    r = np.vstack([rng.uniform(-4, 4, (n // 2, 2)), rng.normal(scale=0.8, size=(n // 2, 2))])
    sense = np.where(rng.uniform(size=n) < 0.5, 1.0, -1.0)
    lo = rng.uniform(-math.pi, math.pi, n)
    hi = lo + rng.uniform(0.0, 3.0, n) * (rng.uniform(size=n) < 0.9)      # some arcs of zero width
    if per_point:
        c = np.column_stack([-rng.uniform(0.2, 2.0, n), rng.uniform(-1.0, 2.0, n)])
    else:
        c = np.array([-0.9, 0.6])
    ref = sketch.arc_feasible_reference(r, sense, lo, hi, c, a)
    got = sketch.arc_feasible(r, sense, lo, hi, c, a)
    assert got.dtype == bool and got.shape == ref.shape
    assert 0.05 < ref.mean() < 0.95                       # both answers are common
    # an ulp of tan (C library against numpy) may flip a COR within rounding of the boundary only
    assert int(np.sum(got != ref)) <= 2


@needs_ext
def test_arc_feasible_edge_values():
    from primitives.mechanics.sketch import disk as sketch

    c = np.array([-1.0, 0.5])
    pts = np.array([[0.0, 0.0], [5.0, 5.0], [-1.0, 0.5], [0.3, -0.2], [np.nan, 0.0], [1e8, -1e8], [0.0, 1.2]])
    for lo, hi in ((-math.pi / 2, math.pi / 2), (0.3, 0.3), (-3.0, 3.0), (2.0, 1.0)):
        for s in (1.0, -1.0):
            ref = sketch.arc_feasible_reference(pts, s, lo, hi, c, 1.2)
            got = sketch.arc_feasible(pts, s, lo, hi, c, 1.2)
            assert np.array_equal(got, ref), (lo, hi, s, got, ref)


@needs_lp_ext
def test_compiled_tableau_growth_changes_nothing():
    """With no spare room every generated friction fan reallocates the tableau: the same answers."""
    from primitives.lp import _tableau as _lp_kernel

    rng = np.random.default_rng(4)
    P = _rotated(HEPT, 1.1)
    pv = np.asarray(P.exterior.coords)[:-1]
    c = pv[np.argmin(pv[:, 0])]
    n_cmp = n_realloc = 0
    for r in rng.uniform(-0.6, 0.6, (40, 2)):
        if not inside_support(P, r):
            continue
        w = boundary_samples(P, r, POOL)
        for s in (1, -1):
            try:
                ref, iref = lp_columns.drive(_lp_kernel.Tableau, c, r, s, w, True, (-1, 1), None, (1.0, 0.0))
            except _lp_kernel.LPFailure:  # pragma: no cover - fell back
                continue
            made = []

            def tight(*a, made=made):
                made.append(_lp_kernel.Tableau(*a, extra=0))
                return made[-1]

            got, igot = lp_columns.drive(tight, c, r, s, w, True, (-1, 1), None, (1.0, 0.0))
            n_realloc += made[0].cap > made[0].n0
            assert got == ref
            for k in (-1, 1):
                if ref[k] is not None:
                    assert igot[k]["b"] == iref[k]["b"] and igot[k].get("deriv") == iref[k].get("deriv")
                    assert np.array_equal(igot[k]["u"], iref[k]["u"])
            n_cmp += 1
    assert n_cmp >= 20 and n_realloc >= 10
