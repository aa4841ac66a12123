"""The batched linear extremes of disk COR sketches against the single-sketch reference.

``primitives.mechanics.sketch.batch.linear_extremes`` is the fence bound's integrand; every
number it returns is checked here against :class:`primitives.mechanics.sketch.disk.CORSketch`
(its own exact membership, sticking ends and sampled extremes), computed
independently one sketch at a time.
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from primitives import Disk
from primitives.errors import InputError
from primitives.mechanics.sketch.batch import PARTS, linear_extremes, unanimous_sense
from primitives.mechanics.sketch.disk import arc_feasible
from primitives.mechanics.sketch.factory import cor_sketch


def _random_batch(rng, K=4):
    al = rng.uniform(0.3, math.pi - 0.3)
    a = rng.uniform(0.8, 1.5)
    lo = float(rng.choice([0.0, rng.uniform(0.0, 0.3)]))
    hi = lo + float(rng.choice([0.0, rng.uniform(0.0, 0.6)]))
    r = a * rng.uniform(0.5, 1.0, K)
    th = rng.uniform(0.0, 2 * math.pi, K)
    return np.stack([r * np.cos(th), r * np.sin(th)], 1), al, (lo, hi), a


@pytest.mark.parametrize("seed", range(8))
def test_batch_matches_single_sketches(seed):
    """Per sketch: same rotation sense, sticking ends to 1e-9, whole-sketch extremes of ``α̂ · r`` that
    fall short of the single-sketch search by no more than the two stated errors, and every reported
    extreme attained by its reported COR, which the sketch's exact membership accepts (nudged inward by
    at most 1e-5 of its distance: boundary points are in the sketch only up to rounding)."""
    rng = np.random.default_rng(100 + seed)
    checked = 0
    for _ in range(8):
        C, al, mu, a = _random_batch(rng)
        w = np.array([math.cos(al), math.sin(al)])
        b = linear_extremes(C, al, mu, a, w)
        for i in range(len(C)):
            sk = cor_sketch(C[i], al, mu, Disk(a))
            if sk.translation_possible:
                assert not b.ok[i]
                continue
            if not b.ok[i]:
                continue
            checked += 1
            assert b.rotation_sense[i] == sk.rotation_sense
            st_ = sk.stick
            if st_ is None:
                assert np.all(np.isnan(b.stick[i]))
            else:
                assert b.stick[i] == pytest.approx(st_, rel=1e-9, abs=1e-9 * a)
            for maximize in (True, False):
                ref = sk.extreme_linear(w, maximize)
                v, e, j = b.extreme(maximize)
                sgn = 1.0 if maximize else -1.0
                short = sgn * (ref.value - v[i])          # > 0: the batch is less extreme
                assert short <= ref.error + e[i] + 1e-12 * max(1.0, abs(ref.value)), (i, maximize, short)
            for vals, pts in ((b.vmax, b.pmax), (b.vmin, b.pmin)):
                for j, part in enumerate(PARTS):
                    if not np.isfinite(vals[i, j]):
                        continue
                    P = pts[i, j]
                    assert float(P @ w) == pytest.approx(vals[i, j], rel=1e-12, abs=1e-12)
                    if part == "stick":
                        mid = 0.5 * (b.stick[i, 0] + b.stick[i, 1])
                        inner = [np.array([P[0], P[1] + t * (mid - P[1])]) for t in (1e-9, 1e-7, 1e-5)]
                        assert any(sk.contains(q, line_tol=1e-12) for q in inner), (i, part, P)
                    else:
                        assert any(sk.contains(P * (1.0 - t)) for t in (0.0, 1e-9, 1e-7, 1e-5)), (i, part, P)
    assert checked >= 15


def test_parts_are_consistent():
    """The per-part extremes bracket each other: vmin <= vmax, and an empty part is -inf/+inf in both."""
    rng = np.random.default_rng(7)
    C, al, mu, a = _random_batch(rng, K=12)
    b = linear_extremes(C, al, mu, a, (math.cos(al), math.sin(al)))
    for i in np.flatnonzero(b.ok):
        for j, part in enumerate(PARTS):
            if np.isfinite(b.vmax[i, j]):
                assert b.vmin[i, j] <= b.vmax[i, j] + 1e-12
            else:
                assert b.vmax[i, j] == -np.inf and b.vmin[i, j] == np.inf, part
        assert np.all(b.emax[i] >= 0) and np.all(b.emin[i] >= 0)


def test_batch_is_independent_of_its_companions():
    """A sketch's row does not depend on which other sketches share the batch."""
    rng = np.random.default_rng(3)
    C, al, mu, a = _random_batch(rng, K=6)
    w = (math.cos(al), math.sin(al))
    whole = linear_extremes(C, al, mu, a, w)
    for i in range(len(C)):
        one = linear_extremes(C[i:i + 1], al, mu, a, w)
        assert one.ok[0] == whole.ok[i]
        if one.ok[0]:
            np.testing.assert_allclose(one.vmax[0], whole.vmax[i], rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(one.vmin[0], whole.vmin[i], rtol=1e-12, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.2, 2.9), st.floats(0.3, 1.0), st.floats(0.0, 6.28), st.floats(0.0, 1.5))
def test_unanimous_sense_agrees_with_the_sketch(alpha, r, th, mu):
    c = (r * math.cos(th), r * math.sin(th))
    s = unanimous_sense(c, alpha, mu)
    if s is not None:
        assert s == cor_sketch(c, alpha, mu).rotation_sense


def test_arc_feasible_accepts_one_contact_per_point():
    rng = np.random.default_rng(5)
    n = 200
    P = rng.uniform(-3, 3, (n, 2))
    C = rng.uniform(-1, 1, (n, 2))
    s = rng.choice([-1.0, 1.0], n)
    lo = rng.uniform(-math.pi, math.pi, n)
    hi = lo + rng.uniform(0.0, 1.0, n)
    many = arc_feasible(P, s, lo, hi, C, 1.2)
    one = np.array([arc_feasible(P[i:i + 1], s[i:i + 1], lo[i:i + 1], hi[i:i + 1], C[i], 1.2)[0]
                    for i in range(n)])
    np.testing.assert_array_equal(many, one)
    assert 0 < many.sum() < n       # the sample exercises both answers


def test_translation_is_left_to_the_single_sketch():
    # a 90-degree fence pushing straight at the CM: the frictionless force passes through it
    b = linear_extremes([(-1.0, 0.0), (-0.8, 0.5)], math.pi / 2, 0.3, 1.0, (0.0, 1.0))
    assert not b.ok[0] and b.rotation_sense[0] == ""
    assert np.all(np.isnan(b.vmax[0]))
    assert b.ok[1]


@pytest.mark.parametrize("bad, field", [
    (dict(contacts=[(np.nan, 0.3)]), "contacts"),
    (dict(contacts=[(0.0, 0.0)]), "contacts"),
    (dict(edge_angle=0.0), "edge_angle"),
    (dict(mu_c=-0.1), "mu_c"),
    (dict(radius=-1.0), "radius"),
])
def test_bad_input(bad, field):
    args = dict(contacts=[(-0.8, 0.5)], edge_angle=1.0, mu_c=0.2, radius=1.0, w=(0.5, 0.8))
    args.update(bad)
    with pytest.raises(InputError) as ei:
        linear_extremes(**args)
    assert ei.value.field == field
