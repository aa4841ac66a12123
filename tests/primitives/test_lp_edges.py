"""Exact boundary pricing of the five-row simplex (primitives.lp.small with ``edges``).

With the support polygon given, the boundary is priced over its continuum of points
(primitives.lp.columns.price_edges), so the interval is that of the continuous LP up to the stall
rule. Checks: (1) never narrower than the dense pool (4096 samples, itself an inward
approximation) by more than the stall tolerance, and wider where the pool misses the optimum;
(2) every end it reports is achievable (an independent certificate, support_for_lp); (3) the
gradients match finite differences; (4) the compiled port agrees with the Python reference; (5)
the pricing itself finds the least reduced cost found by brute force over the boundary.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from shapely.geometry import Polygon

from primitives.lp import columns as lp_columns
from primitives.lp import small as lp_small
from primitives.lp.small import SmallLPFailure, interval
from primitives.mechanics.locus.certificate import support_for_lp
from primitives.mechanics.support import boundary_samples, inside_support

RECT = [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)]
HEPT = [(math.cos(t) * (1.0 + 0.25 * math.sin(3 * t)), math.sin(t) * (1.0 + 0.25 * math.sin(3 * t)))
        for t in [2 * math.pi * k / 7 for k in range(7)]]
STALL_RAD = 2e-6    # the stall rule (1e-6 relative in b over three pivots) leaves up to ~1.1e-6 rad here


# The Python reference runs in the fast tier where it is the only tableau (CI's tier built without the
# extension, SENSORLESS_NO_EXT=1); beside the compiled one it runs with the slow tests (the full suite).
_PYTHON = "python" if lp_small.compiled is None else pytest.param("python", marks=pytest.mark.slow)


@pytest.fixture(autouse=True, params=["compiled", _PYTHON])
def impl(request, monkeypatch):
    if request.param == "python":
        monkeypatch.setattr(lp_small, "compiled", None)
    elif lp_small.compiled is None:  # pragma: no cover - built without the extension
        pytest.skip("primitives.lp._tableau is not built")
    return request.param


@pytest.fixture(scope="module", params=[("rect", 0.3), ("hept", 1.1)])
def setup(request):
    name, th = request.param
    R = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
    V = np.asarray(RECT if name == "rect" else HEPT) @ R.T
    P = Polygon(V)
    c = V[np.argmin(V[:, 0])]
    return c, V, P


def _points(rng, n):
    return np.vstack([rng.uniform(-3.0, 3.0, (n, 2)), rng.uniform(-0.9, 0.9, (n // 2, 2))])


def _mid(c, r, s):
    d = c - r
    return math.atan2(s * d[0], -s * d[1])


def test_never_narrower_than_the_dense_pool_and_certified(setup):
    c, V, P = setup
    rng = np.random.default_rng(7)
    wider = n_cert = 0
    for r in _points(rng, 16):
        if np.hypot(*(c - r)) < 1e-3:
            continue
        inside = inside_support(P, r)
        for s in (1, -1):
            try:
                v, _ = interval(c, r, s, V, inside, edges=V)
            except SmallLPFailure:  # pragma: no cover - the callers fall back
                continue
            ref, _ = interval(c, r, s, boundary_samples(P, r, 4096), inside)
            if v[1] is None:
                assert ref[1] is None or ref[1] - ref[-1] <= 1e-6
                continue
            if ref[1] is not None:
                for k in (-1, 1):
                    assert k * (v[k] - ref[k]) >= -STALL_RAD, (r, s, k, v[k], ref[k])
                    wider += k * (v[k] - ref[k]) > 1e-9
            for k in (-1, 1):
                if abs(v[k]) >= math.pi / 2 - 1e-9 or v[1] - v[-1] < 1e-5:
                    continue
                ang = _mid(c, r, s) + v[k] - k * 1e-6
                cert = support_for_lp((c, (math.cos(ang), math.sin(ang)), P), r)
                assert cert.residual <= 1e-9 and cert.sense == s
                n_cert += 1
    assert n_cert >= 20
    assert wider >= 5          # the continuum reaches beyond the pool's samples


def test_gradient_matches_finite_differences(setup):
    c, V, P = setup
    rng = np.random.default_rng(3)
    checked = 0
    for r in _points(rng, 60):
        if np.hypot(*(c - r)) < 0.05 or inside_support(P, r):
            continue
        s = 1 if rng.uniform() < 0.5 else -1
        v0, i0 = interval(c, r, s, V, False, dr="grad", edges=V)
        if v0[1] is None:
            continue
        h = 2e-4        # the stall rule's noise (~1e-7 rad) over 2h stays below the tolerance
        for axis in (0, 1):
            e = np.zeros(2)
            e[axis] = h
            vp, _ = interval(c, r + e, s, V, False, edges=V)
            vm, _ = interval(c, r - e, s, V, False, edges=V)
            for k in (-1, 1):
                if "grad" not in i0[k] or vp[k] is None or vm[k] is None or abs(v0[k]) > 1.4:
                    continue
                fd = (vp[k] - vm[k]) / (2 * h)
                # a kink of the LP's value (a change of support) between r - h and r + h breaks the
                # finite difference, not the gradient: tolerate a few
                if abs(i0[k]["grad"][axis] - fd) <= 5e-3 * max(1.0, abs(fd)):
                    checked += 1
                else:
                    checked -= 2
    assert checked >= 12


class TestCompiledPort:
    """The compiled port against the Python reference: once, not under both implementations."""

    @pytest.fixture(autouse=True)
    def impl(self):
        if lp_small.compiled is None:  # pragma: no cover - built without the extension
            pytest.skip("primitives.lp._tableau is not built")
        return "compiled"

    def test_compiled_equals_reference(self, setup):
        c, V, P = setup
        rng = np.random.default_rng(11)
        n = 0
        for r in _points(rng, 16):
            if np.hypot(*(c - r)) < 1e-3:
                continue
            inside = inside_support(P, r)
            for s in (1, -1):
                try:
                    ref, _ = lp_small.interval_reference(c, r, s, V, inside, edges=V)
                    got, _ = lp_small.interval(c, r, s, V, inside, edges=V)
                except SmallLPFailure:  # pragma: no cover
                    continue
                for k in (-1, 1):
                    assert (ref[k] is None) == (got[k] is None)
                    if ref[k] is not None:
                        assert abs(ref[k] - got[k]) <= 10 * STALL_RAD, (r, s, k)
                        n += 1
        assert n >= 24


def test_pricing_finds_the_least_reduced_cost():
    """price_edges against brute force (1e5 boundary points) for random duals."""
    rng = np.random.default_rng(5)
    V = np.asarray(HEPT)
    for _ in range(40):
        r = rng.uniform(-2.0, 2.0, 2)
        y = rng.normal(size=5)
        s = 1 if rng.uniform() < 0.5 else -1
        rc, pts, costs, fan = lp_columns.price_edges(y, r, s, V)
        E = np.roll(V, -1, axis=0) - V
        t = np.linspace(0.0, 1.0, 20001)
        W = (V[:, None, :] + t[None, :, None] * E[:, None, :]).reshape(-1, 2)
        brute = float(np.min(lp_columns.boundary_reduced_costs(y, r, s, W)))
        assert rc <= brute + 1e-6 * max(1.0, abs(brute))
        assert np.all(costs[:-1] <= costs[1:])
        assert pts.shape[1] == 2 and len(fan) == len(lp_columns._EDGE_FAN)
        # every point offered is on the boundary
        for w in np.vstack([pts, fan]):
            q = w - V
            d = np.min(np.abs(E[:, 0] * q[:, 1] - E[:, 1] * q[:, 0]) / np.hypot(E[:, 0], E[:, 1]))
            assert d <= 1e-12
