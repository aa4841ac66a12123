"""Spiral herding of a disk (section 6): critical radius, b_inf, schedules, the primitive, figures."""
import math

import numpy as np
import pytest
import shapely

from primitives.contract import Belief, Status
from primitives.disk.herding import (
    SpiralHerd,
    approach_exponent,
    critical_beta,
    critical_distance,
    critical_radius,
    eq32,
    herding_radii,
    limiting_radius,
    revolutions_to,
    spiral_gap,
)
from primitives.disk.rates import sketch_rates
from primitives.errors import InputError
from primitives.geometry import Disk

HALF = math.pi / 2


def test_eq32_closed_form():
    assert eq32(0.25, 1.0) == 1.25
    assert eq32(1.0, 2.0) == 4.0
    assert eq32(3.0, 1.0) == 2.0


@pytest.mark.parametrize("bad", [dict(radius=0.0), dict(radius=-1.0), dict(mu_c=-0.5), dict(mu_c=float("nan")),
                                 dict(start_radius=2.0, final_radius=3.0), dict(start_radius=float("nan")),
                                 dict(final_radius=0.0), dict(kind="optimal")])
def test_herding_radii_bad_input(bad):
    args = dict(mu_c=0.25, radius=1.0, start_radius=20.0, final_radius=3.0, kind="too_slow")
    args.update(bad)
    with pytest.raises(InputError):
        herding_radii(**args)


def test_primitive_bad_input():
    with pytest.raises(InputError):
        SpiralHerd((0, 0), 2.0, 3.0, 0.25)
    with pytest.raises(InputError):
        SpiralHerd((0, 0), -2.0, 1.0, 0.25)
    with pytest.raises(InputError):
        SpiralHerd((0, float("nan")), 5.0, 2.0, 0.25)
    with pytest.raises(InputError):
        SpiralHerd((0, 0), 5.0, 2.0, -0.25)


@pytest.mark.parametrize("mu", [0.1, 0.25, 0.5, 1.0, 2.0])
def test_limiting_radius_matches_eq32(mu):
    b = limiting_radius(mu, 1.0)
    assert abs(b - eq32(mu, 1.0)) < 1e-6, (mu, b)
    assert abs(limiting_radius(mu, 3.0) - 3 * b) < 1e-9


@pytest.mark.parametrize("mu", [0.1, 0.25, 1.0])
def test_critical_radius_is_distance_to_lower_sticking_end(mu):
    betas = np.array([0.05, 0.3, 0.8, 1.2, 1.5, HALF - 1e-4])
    r = critical_radius(betas, mu, 1.0)
    for b, rv in zip(betas, r):
        rates = sketch_rates(float(b), 0.0, mu)
        assert abs(rv - (math.sin(b) - rates.stick_low)) < 1e-6
        assert rv >= eq32(mu, 1.0) - 1e-9


@pytest.mark.parametrize("mu", [0.1, 1.0])
def test_critical_radius_monotone_and_inverse_conservative(mu):
    betas = np.linspace(0.02, HALF - 1e-3, 40)
    r = critical_radius(betas, mu, 1.0)
    assert np.all(np.diff(r) < 0), "r*(beta) should decrease with beta"
    # the inverse is conservative: r*(beta*(rho)) <= rho, and tight
    # dense, independent of the d* table: r* evaluated from the sketch at the returned beta*
    rho = np.geomspace(1.001, 80.0, 60) * limiting_radius(mu, 1.0)
    bs = critical_beta(rho, mu, 1.0)
    back = critical_radius(np.minimum(bs, HALF - 1e-7), mu, 1.0)
    assert np.all(back <= rho + 1e-9)
    # tightness of the conservative interpolated inverse (worst near the slope kink of r*, where the lower
    # sticking end crosses the support circle, r* = 2a sin(beta))
    print(f"\n mu={mu}: max relative slack of r*(beta*(rho)) below rho: {np.max(1 - back / rho):.2e}")
    # measured: median slack 0.05 %, worst about 1.4 % (near the slope kinks of r*)
    assert np.all(back >= rho * (1 - 2e-2))
    assert np.median(1 - back / rho) < 2e-3
    d = critical_distance(rho, mu, 1.0)
    assert np.all(np.diff(d) > 0) and np.all(d < 1.0)


def test_too_slow_step_never_exceeds_dstar_during_revolution():
    mu = 0.25
    b = herding_radii(mu, 1.0, 100.0, 1.05 * limiting_radius(mu, 1.0), kind="too_slow")
    g = -np.diff(b)                  # g[k] = b_k - b_{k+1}: the gap on revolution k+2 (1-based)
    assert np.all(np.diff(g) <= 1e-15), "steps must shrink"
    # gap on revolution n is g_n = b_{n-1} - b_n; radii during revolution n are >= b_{n+1}.
    # Independent check with the sketch itself (no interpolation): r*(beta(g_n)) <= b_{n+1}
    idx = np.unique(np.r_[np.linspace(0, len(g) - 2, 25).astype(int), len(g) - 2])
    for k in idx:
        gn, b_next = g[k], b[k + 2]
        beta = math.asin(1.0 - gn)
        assert critical_radius(beta, mu, 1.0) <= b_next + 1e-9, (k, gn, b_next)


def test_too_fast_is_not_guaranteed():
    mu = 0.25
    b = herding_radii(mu, 1.0, 100.0, 1.05 * limiting_radius(mu, 1.0), kind="too_fast")
    g = -np.diff(b)
    viol = 0
    for k in range(0, len(g) - 1, max(1, len(g) // 30)):
        beta = math.asin(1.0 - g[k])
        if critical_radius(beta, mu, 1.0) > b[k + 2] + 1e-9:
            viol += 1
    assert viol > 0


def test_paper_claims_spiral_performance():
    """Figure 6-7 claims, measured (a = 1, mu_c = 0.25, b_1 = 100a; recorded in primitives/herding.py):

    * at large radius the spiral shrinks by almost a per revolution (first step 0.98a);
    * too-slow and too-fast bracket tightly: 382 vs 372 revolutions to 1.01 b_inf (ratio 1.027);
    * the exponent p of b_n - b_inf ~ n^p depends on the window: about -1.8 over n in [30, 100],
      -1.25 over [300, 1000] and -1.02 over [1000, 27675] (down to 1.0001 b_inf): the far tail is 1/n, as
      expected from r* - b_inf being linear in pi/2 - beta; n^-1.6 is a fit over an intermediate window.
    """
    mu = 0.25
    binf = limiting_radius(mu, 1.0)
    slow = herding_radii(mu, 1.0, 100.0, 1.01 * binf, kind="too_slow")
    fast = herding_radii(mu, 1.0, 100.0, 1.01 * binf, kind="too_fast")
    assert 0.97 < slow[0] - slow[1] < 1.0
    target = 1.01 * binf
    # the schedules stop at the first radius at or below the target
    assert slow[-1] <= target < slow[-2] and fast[-1] <= target < fast[-2]
    assert len(fast) <= len(slow)
    deep = herding_radii(mu, 1.0, 100.0, 1.0001 * binf, kind="too_slow")
    # the recursion does not depend on where it stops: the deeper schedule starts with the shallower one,
    # so the revolutions to the target can be read off it (independently of the calls being tested)
    n_slow = int(np.argmax(deep <= target)) + 1
    assert np.allclose(deep[: len(slow) - 1], slow[:-1], rtol=0, atol=1e-9)
    gap = spiral_gap(mu, 1.0, 100.0, target)
    assert gap["too_slow"] == n_slow and revolutions_to(target, mu, 1.0, 100.0) == n_slow
    assert gap["too_fast"] == len(fast) < n_slow and gap["ratio"] == pytest.approx(n_slow / len(fast))
    assert gap["ratio"] < 1.05
    # each sampled too-slow step satisfies its defining equation g = d*(b_prev - 2 g) (lookahead 0), checked
    # with the critical radius from the sketch rather than the schedule's interpolated d*
    g = -np.diff(slow)
    for k in (0, len(g) // 3, len(g) // 2, len(g) - 2):
        rstar = critical_radius(math.asin(1.0 - g[k]), mu, 1.0)
        assert rstar <= slow[k] - 2 * g[k] + 1e-6
        assert rstar >= slow[k] - 2 * g[k] - 2e-3 * (slow[k] - binf)     # and the step is not needlessly small
    exps = {w: approach_exponent(deep, binf, w) for w in [(30, 100), (300, 1000), (1000, len(deep))]}
    print(f"\n revolutions to 1.01 b_inf: too-slow {len(slow)}, too-fast {len(fast)}, ratio {gap['ratio']:.4f}; "
          f"to 1.0001 b_inf: {len(deep)}")
    for w, e in exps.items():
        print(f" exponent of (b_n - b_inf) over n in {w}: {e:+.3f}")
    assert -2.3 < exps[(30, 100)] < -1.3
    assert -1.1 < exps[(1000, len(deep))] < -0.9    # far tail ~ 1/n


def test_final_radius_at_or_below_binf_is_error():
    binf = limiting_radius(0.25, 1.0)
    with pytest.raises(InputError, match="b_inf"):
        herding_radii(0.25, 1.0, 10.0, binf)
    h = SpiralHerd((0, 0), 10.0, 0.99 * binf, 0.25)
    bel = Belief.make(Disk(1.0), shapely.Point(0, 0).buffer(3.0), mu_c=0.25)
    with pytest.raises(InputError, match="b_inf"):
        h.apply(bel)


def test_spiral_herd_primitive():
    bel = Belief.make(Disk(1.0), shapely.Point(1.0, 0.5).buffer(4.0), mu_c=0.25)
    h = SpiralHerd((1.0, 0.5), 5.5, 2.0, 0.25)
    out = h.apply(bel)
    assert out.status is Status.OK, out.message
    fin = out.belief.positions
    assert fin.covers(shapely.Point(1.0, 0.5).buffer(0.999))
    assert not fin.covers(shapely.Point(1.0, 0.5).buffer(1.01))
    assert abs(out.cost - out.pusher_path.length) < 1e-9
    c = np.asarray(out.pusher_path.coords) - np.array([1.0, 0.5])
    rad = np.hypot(c[:, 0], c[:, 1])
    assert rad[0] == pytest.approx(5.5) and rad.min() == pytest.approx(2.0)
    assert np.all(np.diff(rad) <= 1e-12)
    assert out.detail["max_step_over_dstar"] <= 1.0
    # outside the start circle -> infeasible with a reason
    far = Belief.make(Disk(1.0), shapely.Point(10, 0).buffer(1.0), mu_c=0.25)
    o2 = h.apply(far)
    assert o2.status is Status.INFEASIBLE and "start circle" in o2.message
    # friction beyond the design interval -> infeasible
    o3 = h.apply(bel.with_(mu_c=(0.0, 0.5)))
    assert o3.status is Status.INFEASIBLE


def test_candidates():
    bel = Belief.make(Disk(1.0), shapely.box(0, 0, 4, 3), mu_c=0.25)
    cands = list(SpiralHerd.candidates(bel))
    assert cands
    out = cands[0].apply(bel)
    assert out.status is Status.OK, out.message


def test_figures(tmp_path):
    from planner.plots.herding import plot_critical_radius, plot_push_aside, plot_spiral_path, plot_spiral_performance
    from primitives.disk.push_aside import PushAside

    p1 = plot_critical_radius(tmp_path / "fig64.png", mu_values=(0.25, 1.0), n=12)
    p2 = plot_spiral_performance(tmp_path / "fig67.png")
    bel = Belief.make(Disk(1.0), shapely.Point(0, 0).buffer(2.0), mu_c=0.25)
    p3 = plot_spiral_path(SpiralHerd((0, 0), 3.5, 1.6, 0.25), bel, tmp_path / "spiral.svg")
    bel2 = Belief.make(Disk(1.0), shapely.box(1, 0.2, 2.5, 1.6), mu_c=0.25)
    res = PushAside((-2.0, 0.0), 0.0, 30.0).apply(bel2)
    p4 = plot_push_aside(res, bel2, tmp_path / "aside.png")
    for p in (p1, p2, p3, p4):
        assert p.exists() and p.stat().st_size > 1000
    with pytest.raises(InputError):
        plot_critical_radius(tmp_path / "x.jpg")
