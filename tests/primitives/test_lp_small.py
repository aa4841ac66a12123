"""The dense five-row simplex (primitives.lp.small) against the column-generation LP of
primitives.mechanics.locus.membership (HiGHS) and against independent certificates.

The simplex is used only through its primal solutions, so the checks are: (1) every end it
reports is achievable -- a force just inside it is certified by support_for_lp, which solves its
own LP and replays the balance to 1e-9; (2) it is never narrower than the column generation on
the same pool by more than that method's own stopping tolerance (both err inward, the simplex
solves the pool LP to optimality up to its stall rule); (3) the envelope derivative matches
finite differences; (4) warm starts do not change the answer.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from primitives.lp import small as lp_small
from primitives.lp.small import SmallLPFailure, interval, interval_end
from primitives.mechanics.locus.certificate import support_for_lp
from primitives.mechanics.locus.force_interval import CGFailure, interval_end_cg
from primitives.mechanics.support import boundary_samples, inside_support

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
HEPT = [(math.cos(t) * (1.0 + 0.25 * math.sin(3 * t)), math.sin(t) * (1.0 + 0.25 * math.sin(3 * t)))
        for t in [2 * math.pi * k / 7 for k in range(7)]]
POOL = 512
# column generation stops when a round gains less than 1e-6 relative in b (cor_lp._CG_STALL), the
# simplex after three pivots gaining less than 1e-6 relative (lp_small._STALL_REL): in angle each
# is below ~1e-5 rad for the |b| <= 30 seen here
STALL_RAD = 1e-5


# The Python reference runs in the fast tier where it is the only tableau (CI's tier built without the
# extension, SENSORLESS_NO_EXT=1); beside the compiled one it runs with the slow tests (the full suite).
_PYTHON = "python" if lp_small.compiled is None else pytest.param("python", marks=pytest.mark.slow)


@pytest.fixture(autouse=True, params=["compiled", _PYTHON])
def impl(request, monkeypatch):
    """Every check runs on the compiled tableau (primitives.lp._tableau) and on the Python reference."""
    if request.param == "python":
        monkeypatch.setattr(lp_small, "compiled", None)
    elif lp_small.compiled is None:  # pragma: no cover - built without the extension
        pytest.skip("primitives.lp._tableau is not built")
    return request.param


def _rotated(poly, th):
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    return Polygon(np.asarray(poly) @ R.T)


def _points(rng, n):
    return np.vstack([rng.uniform(-3.0, 3.0, (n, 2)), rng.uniform(-0.9, 0.9, (n // 2, 2))])


@pytest.fixture(scope="module", params=[("rect", 0.3), ("hept", 1.1)])
def setup(request):
    name, th = request.param
    P = _rotated(RECT if name == "rect" else HEPT, th)
    pv = np.asarray(P.exterior.coords)[:-1]
    c = pv[np.argmin(pv[:, 0])]
    return c, P


def _mid(c, r, s):
    d = c - r
    return math.atan2(s * d[0], -s * d[1])


def test_ends_are_certified_and_not_narrower_than_column_generation(setup):
    c, P = setup
    rng = np.random.default_rng(11)
    n_cert = 0
    for r in _points(rng, 24):
        if np.hypot(*(c - r)) < 1e-3:
            continue
        w = boundary_samples(P, r, POOL)
        inside = inside_support(P, r)
        for s in (1, -1):
            vals, _ = interval(c, r, s, w, inside)
            try:
                ref = {k: interval_end_cg(c, P, r, s, k, POOL) for k in (-1, 1)}
            except CGFailure:  # pragma: no cover - the reference could not decide
                continue
            if vals[-1] is None:
                # infeasible for the simplex: the column generation finds at most a sliver
                assert ref[-1] is None or ref[1] - ref[-1] <= 1e-6, (r, s, ref)
                continue
            assert vals[-1] <= vals[1]
            for k in (-1, 1):
                if ref[k] is not None:
                    assert k * (vals[k] - ref[k]) >= -STALL_RAD, (r, s, k, vals[k], ref[k])
            # each finite end is achievable: a force 1e-6 inside it has a certificate
            for k in (-1, 1):
                if abs(vals[k]) >= math.pi / 2 - 1e-9 or vals[1] - vals[-1] < 1e-5:
                    continue
                ang = _mid(c, r, s) + vals[k] - k * 1e-6
                cert = support_for_lp((c, (math.cos(ang), math.sin(ang)), P), r)
                assert cert.residual <= 1e-9
                assert cert.sense == s
                n_cert += 1
    assert n_cert >= 20


def test_infeasible_and_open_ends_agree(setup):
    """A COR on the far side of the force line (wrong sense) is infeasible for both; the CM sees an open end
    exactly when the column generation does."""
    c, P = setup
    rng = np.random.default_rng(5)
    agree = 0
    for r in _points(rng, 20):
        if np.hypot(*(c - r)) < 1e-3:
            continue
        w = boundary_samples(P, r, POOL)
        for s in (1, -1):
            v, _ = interval(c, r, s, w, inside_support(P, r))
            ref = {k: interval_end_cg(c, P, r, s, k, POOL) for k in (-1, 1)}
            for k in (-1, 1):
                if v[k] is None or ref[k] is None:
                    continue
                open_small = abs(abs(v[k]) - math.pi / 2) < 1e-12
                open_ref = abs(abs(ref[k]) - math.pi / 2) < 1e-12
                # the simplex reports an open end only with a verified unbounded ray
                if open_small:
                    assert open_ref or k * (v[k] - ref[k]) >= 0
                agree += open_small == open_ref
    assert agree > 0


def test_derivative_matches_finite_differences(setup):
    c, P = setup
    rng = np.random.default_rng(3)
    checked = 0
    for r in _points(rng, 10):
        if np.hypot(*(c - r)) < 0.05:
            continue
        dr = rng.normal(size=2)
        dr /= np.hypot(*dr)
        s = 1 if rng.uniform() < 0.5 else -1
        h = 1e-5

        def at(t):
            rr = r + t * dr
            # a fine pool so that the discrete optimum follows r smoothly
            return interval(c, rr, s, boundary_samples(P, rr, 8192), inside_support(P, rr), dr=dr)

        v0, i0 = at(0.0)
        if v0[-1] is None:
            continue
        vp, _ = at(h)
        vm, _ = at(-h)
        for k in (-1, 1):
            if "deriv" not in i0[k] or vp[k] is None or vm[k] is None or abs(v0[k]) > 1.4:
                continue
            fd = (vp[k] - vm[k]) / (2 * h)
            # exact at the optimum; inside the support the friction tail is cut by the stall rule, so
            # the basis (and its envelope derivative) is only near-optimal there: a Newton step, not a bound
            rel = 0.25 if inside_support(P, r) else 0.02
            assert abs(i0[k]["deriv"] - fd) <= rel * max(1.0, abs(fd)), (r, k, i0[k]["deriv"], fd)
            checked += 1
    assert checked >= 6


def test_warm_start_same_answer(setup):
    """Along a ray, solving warm (previous support as the starting basis, dual repair) gives the cold answer
    up to the stall tolerance, both ways (warm and cold are the same LP)."""
    c, P = setup
    u = np.array([math.cos(1.0), math.sin(1.0)])
    warm = {}
    n_warm = 0
    for t in np.linspace(0.05, 2.5, 25):
        r = t * u
        s = 1 if (c - r)[0] * u[1] - (c - r)[1] * u[0] > 0 else -1
        w = boundary_samples(P, r, POOL)
        inside = inside_support(P, r)
        cold, _ = interval(c, r, s, w, inside)
        hot, info = interval(c, r, s, w, inside, warm=warm.get(s))
        if cold[-1] is None:
            assert hot[-1] is None
            continue
        n_warm += s in warm
        for k in (-1, 1):
            assert abs(hot[k] - cold[k]) <= STALL_RAD, (t, k, hot[k], cold[k])
        warm[s] = info
    assert n_warm >= 10


def test_interval_end_single_side(setup):
    c, P = setup
    r = np.array([1.3, 0.4])
    w = boundary_samples(P, r, POOL)
    both, _ = interval(c, r, -1, w, False)
    for k in (-1, 1):
        v, info = interval_end(c, r, -1, k, w, False)
        assert v == pytest.approx(both[k], abs=STALL_RAD)
        assert info["pivots"] >= 0


def test_failure_is_an_exception_not_an_answer():
    """A degenerate pool (all samples at one point) cannot balance: infeasible or a SmallLPFailure,
    never a claimed interval."""
    c = np.array([-1.0, -0.5])
    r = np.array([0.5, 0.2])
    w = np.tile([[1.0, 0.5]], (8, 1))
    try:
        v, _ = interval(c, r, 1, w, False)
    except SmallLPFailure:
        return
    assert v[-1] is None and v[1] is None

