"""The footprint bound's tracked integrand (primitives.mechanics.sketch.footprint) against the slow
reference it replaced (tests/oracles/footprint_reference.py: PolygonCORSketch searched afresh at
each node, over the friction interval and at both its ends).

At a node the fast path reports the extreme advance rates with their errors (outward). It is
"never less sound" when its upper bound of the maximum reaches every rate the reference proved
(and its lower bound of the minimum stays below), up to the reference's outward rounding of its
sticking ends (1e-6 of the circumradius). Where the two disagree beyond both stated errors, the
fast path is the more conservative one, and its extreme COR is checked to be a member by an
independent LP (column generation through HiGHS, 4096 boundary samples, which errs inward): the
reference's ray search missed that part of the sketch (docs/findings.md, "Footprint sketch").
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from oracles.footprint_reference import fast_rates, node_setup, reference_footprint, reference_rates
from shapely.geometry import Polygon

from primitives.fence import alignment as fa
from primitives.mechanics.locus.force_interval import force_interval_lp
from primitives.mechanics.sketch import footprint as fp

PARTS = {
    "rect": [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)],
    "rect3": [(-1.5, -0.5), (1.5, -0.5), (1.5, 0.5), (-1.5, 0.5)],
    "square": [(-1, -1), (1, -1), (1, 1), (-1, 1)],
    "tri": [(0.0, 0.0), (2.0, 0.0), (0.6, 1.2)],
    "hept": [(math.cos(t) * (1.0 + 0.25 * math.sin(3 * t)), math.sin(t) * (1.0 + 0.25 * math.sin(3 * t)))
             for t in [2 * math.pi * k / 7 for k in range(7)]],
    "L": [(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)],
    "bench": [(-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)],
}
REF_ROUND = 1e-6      # the reference rounds its sticking ends outward by tol * a (PolygonCORSketch.tol)


def seeded_cases(n: int, seed: int):
    """``n`` random fence pushes (part, orientation, fence angle, friction) and a node of each."""
    rng = np.random.default_rng(seed)
    names = sorted(PARTS)
    out = []
    while len(out) < n:
        name = names[int(rng.integers(len(names)))]
        th = float(rng.uniform(0.0, 2 * math.pi))
        al = math.radians(float(rng.uniform(40.0, 140.0)))
        lo = float(rng.choice([0.0, 0.0, 0.1]))
        hi = lo + float(rng.choice([0.0, 0.1, 0.25, 0.5]))
        node = node_setup(PARTS[name], th, al, (lo, hi))
        if node is None:
            continue
        out.append((name, node, float(rng.uniform(node.beta0, node.beta1))))
    return out


def seeded_pole_cases(n: int, seed: int):
    """``n`` random fence pushes at a known friction of 0 whose vertex phase has a translation angle (a pole of
    the rate, :func:`primitives.fence.alignment._nearby_pole`) below it, and a node of each at
    ``β = pole + (β_final - pole) 10^-U(0, 4)``: from the phase's end down to 10⁻⁴ of it from the pole, where
    the extremal CORs lie up to 10⁴ circumradii out (the node may precede the phase's start: the sketch at
    it is as well defined)."""
    rng = np.random.default_rng(seed)
    names = sorted(PARTS)
    out = []
    while len(out) < n:
        name = names[int(rng.integers(len(names)))]
        al = math.radians(float(rng.uniform(40.0, 140.0)))
        th = float(rng.uniform(0.0, 2 * math.pi))
        node = node_setup(PARTS[name], th, al, (0.0, 0.0))
        if node is None:
            continue
        pole = fa._nearby_pole(node.beta0, node.beta1, node.alpha, node.mu)
        if pole is None:
            continue
        beta = pole + (node.beta1 - pole) * 10.0 ** -float(rng.uniform(0.0, 4.0))
        if beta < node.beta1:
            out.append((name, node, beta))
    return out


def _member(node, beta, point, part) -> bool:
    """Independent membership of a COR in a part of the sketch, 1e-5 (else 1e-4) of its distance inside it
    (towards the CM: the LPs stop short of the optimum by about 1e-6 rad): the interval of force directions
    found by column generation through HiGHS (4096 boundary samples; it errs inward) meets the part's arc."""
    c = np.array([-node.cnorm * math.cos(beta), node.cnorm * math.sin(beta)])
    P = Polygon(node.polygon(beta))
    phi0 = node.alpha - math.pi / 2
    nlo, nhi = math.atan(node.mu[0]), math.atan(node.mu[1])
    a0, a1 = {"stick": (phi0 - nhi, phi0 + nhi), "slip_up": (phi0 - nhi, phi0 - nlo),
              "slip_down": (phi0 + nlo, phi0 + nhi)}[part]
    for inward in (1e-5, 1e-4):
        q = (1.0 - inward) * np.asarray(point, dtype=float)
        fi = force_interval_lp(c, P, q, sense=-1, n_pool=4096)
        if fi.feasible and fi.hi >= a0 and fi.lo <= a1:
            return True
    return False


def _check(name, node, beta):
    """Compare one node; returns 1 if the fast path is the more conservative one there."""
    ref = reference_rates(node, beta)
    rows, f = fast_rates(node, [beta])
    fast = rows[0]
    # the reference's sticking ends are rounded outward along search lines up to 1e3 times the part
    # long (its push-out steps are 1e-6 of the line): relative 1e-5 where a sticking end decides
    tol_max = REF_ROUND * node.radius * 4.0 / math.sin(node.alpha) + \
        (1e-5 if ref[4][0].startswith("stick") else 1e-9) * abs(ref[0])
    tol_min = REF_ROUND * node.radius * 4.0 / math.sin(node.alpha) + \
        (1e-5 if ref[4][1].startswith("stick") else 1e-9) * abs(ref[1])
    # never less sound: the fast bounds contain every rate the reference proved
    assert fast[0] + fast[2] >= ref[0] - tol_max, (name, beta, fast, ref)
    assert fast[1] - fast[3] <= ref[1] + tol_min, (name, beta, fast, ref)
    wider = 0
    for which, sg in ((0, 1.0), (1, -1.0)):
        gap = sg * (fast[which] - ref[which]) - (fast[2 + which] + ref[2 + which]) - (tol_max if which == 0
                                                                                   else tol_min)
        if gap <= 0:
            continue
        # beyond both errors: the fast path found more of the sketch; its extreme must be a member
        wider += 1
        sk = f._sk.get(beta)
        if sk is None:
            # a node the tracker left to the disk sketch: its bound contains the footprint's
            assert fast[4][which].endswith("|disk")
            continue
        part = fast[4][which].partition("|")[0]
        v, e, p = sk.results[(part, which == 1)]
        assert _member(node, beta, p, part), (name, beta, part, p)
    return wider, f.fallbacks


@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=pytest.mark.slow)])
def test_fast_nodes_against_the_reference(seed):
    """10 seeded nodes a seed (a quick tier of the 240 below: the fast tier runs three times in CI, with seed 0)."""
    got = [_check(*case) for case in seeded_cases(10, 100 + seed)]
    assert sum(fb for _, fb in got) <= 1          # nodes left to the disk sketch are rare


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(8))
def test_fast_nodes_against_the_reference_many(seed):
    """240 seeded nodes: parts, orientations, fence angles 40-140 degrees, friction known or an interval."""
    got = [_check(*case) for case in seeded_cases(30, seed)]
    assert sum(fb for _, fb in got) <= 3


@pytest.mark.heavy_reference   # no-kernel tier: the Python tableau at length; its paths are covered there by test_fast_nodes_against_the_reference
def test_fast_nodes_next_to_a_translation():
    """8 seeded nodes at a known friction of 0 next to a translation (the shipped conveyor scenarios' case)."""
    got = [_check(*case) for case in seeded_pole_cases(8, 11)]
    assert len(got) == 8


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(1, 5))
def test_fast_nodes_next_to_a_translation_many(seed):
    """80 seeded nodes at a known friction of 0 next to a translation, down to 10⁻⁴ of the phase from the
    pole (seed 0 holds the node of the test below)."""
    got = [_check(*case) for case in seeded_pole_cases(20, seed)]
    assert len(got) == 20


def test_slipping_part_past_the_sticking_end_at_zero_friction():
    """Seed 0's first node next to a translation: the square on a 67 deg fence at mu = 0. The tracker's search
    ended the slipping part's minimum at its corner with the sticking line (rate 2.96165), while the
    reference's slipping COR, a member by the independent LP, reaches 2.96196 (1e-4 of the rate more, beyond
    both stated errors). Without friction such a node is now left to the disk sketch: sound."""
    name, node, beta = seeded_pole_cases(1, 0)[0]
    assert name == "square"
    _check(name, node, beta)
    (row,), f = fast_rates(node, [beta])
    assert row[4][0].endswith("|disk")
    assert row[0] >= reference_rates(node, beta)[0]


@pytest.mark.parametrize("name,th,al,mu", [
    ("bench", math.radians(108.45), math.radians(60), (0.0, 0.25)),
    pytest.param("hept", 1.3, math.radians(75), (0.1, 0.4), marks=pytest.mark.slow),   # an interval from 0: bench
    pytest.param("L", 0.7, math.radians(100), (0.0, 0.0), marks=pytest.mark.heavy_reference),  # no-kernel: bench
], ids=["bench", "hept", "L"])
def test_warm_starts_agree_with_cold_ones(name, th, al, mu):
    """Nodes evaluated in sequence (each warm-started from the last) agree with the same nodes evaluated
    alone, within their stated errors, where both are tracked; a node the tracker leaves to the disk
    sketch is only less tight, never less sound."""
    node = node_setup(PARTS[name], th, al, mu)
    betas = np.linspace(node.beta0, node.beta1, 14)[1:-1]
    seq, fw = fast_rates(node, betas)
    for b, row in zip(betas, seq):
        (cold,), fc = fast_rates(node, [b])
        for which, sg in ((0, 1.0), (1, -1.0)):
            tol = row[2 + which] + cold[2 + which] + 1e-9 * abs(cold[which])
            if b in fw._sk and b in fc._sk:
                assert abs(row[which] - cold[which]) <= tol, (name, b, which, row, cold)
            elif b in fw._sk:        # cold went to the disk sketch, whose bound contains the footprint's
                assert sg * (cold[which] - row[which]) >= -tol, (name, b, which, row, cold)
            elif b in fc._sk:
                assert sg * (row[which] - cold[which]) >= -tol, (name, b, which, row, cold)


def test_spike_tip_beyond_the_reference():
    """The finding recorded in docs/findings.md: on the bench rectangle the extreme of the slipping part is
    the sharp tip of the locus of an end of the friction interval; the reference's rays stop short of it
    by more than its stated error, the tracked corner reaches it, and it is a member."""
    node = node_setup(PARTS["bench"], math.radians(108.45), math.radians(60), (0.0, 0.25))
    beta = math.radians(44.98)
    ref = reference_rates(node, beta)
    (fast,), f = fast_rates(node, [beta])
    assert fast[4][0] == "slip_down|int"
    assert fast[0] > ref[0] + ref[2]              # beyond the reference's stated error
    v, e, p = f._sk[beta].results[("slip_down", False)]
    assert _member(node, beta, p, "slip_down")


@pytest.mark.slow
def test_footprint_bound_next_to_a_translation_against_the_reference():
    """The shipped L-bracket scenario's slowest push (a known friction of 0, a 90 deg fence, the start 1e-4 deg
    past an unstable equilibrium, a translation at the phase's start): the footprint maximum is at least
    the reference's integral and at most the disk bound, and tighter than it by more than 10 % (18.13
    against 21.72 when recorded); the minimum at most the reference's."""
    th, al = math.radians(176.39567946082425), math.pi / 2
    node = node_setup(PARTS["L"], th, al, (0.0, 0.0))
    assert fa._nearby_pole(node.beta0, node.beta1, node.alpha, node.mu) is not None
    r = fa.fence_alignment(PARTS["L"], th, al, 0.0, support="footprint")
    vmax, vmin, emax, emin, _ = reference_footprint(node)
    assert r.footprint_max >= vmax - 1e-4 * vmax
    assert r.footprint_min <= vmin + emin + 1e-4 * vmin
    assert r.exact_min <= r.footprint_min and r.footprint_max <= 0.9 * r.exact_max
    assert r.bounds["footprint_max"].guaranteed


@pytest.mark.slow
@pytest.mark.parametrize("name,th,al,mu", [
    ("bench", 108.45, 60.0, (0.0, 0.25)),
    ("rect", 17.0, 90.0, (0.0, 0.2)),
    ("hept", 75.0, 75.0, (0.1, 0.4)),
    ("tri", 140.0, 60.0, (0.0, 0.3)),
])
def test_footprint_bound_against_the_reference(name, th, al, mu):
    """Whole bounds: the fast footprint maximum is at least the reference's integral (it may be tighter:
    the reference's padding is larger), its minimum at most the reference's, both within the disk bounds."""
    th, al = math.radians(th), math.radians(al)
    node = node_setup(PARTS[name], th, al, mu)
    r = fa.fence_alignment(PARTS[name], th, al, mu, support="footprint")
    vmax, vmin, emax, emin, _ = reference_footprint(node)
    assert r.footprint_max >= vmax - 1e-4 * vmax
    assert r.footprint_min <= vmin + emin + 1e-4 * vmin
    assert r.footprint_max <= r.exact_max and r.footprint_min >= r.exact_min
    # agreement: within the reference's padding
    assert r.footprint_max <= vmax + emax + 1e-4 * vmax


def _canonical(part, theta, alpha, mu, vertex):
    """The canonical problem of a vertex phase with a named contact vertex (an edge flush at ``theta``)."""
    from oracles.footprint_reference import Node

    from primitives.fence.geometry import fence_geometry

    r = fa.fence_alignment(part, theta, alpha, mu, contact_vertex=vertex)
    g = fence_geometry(part, None)
    ct, st = math.cos(theta), math.sin(theta)
    pv = g.vertices @ np.array([[ct, -st], [st, ct]]).T
    if r.mirrored:
        pv = pv * np.array([1.0, -1.0])
    return Node(r.contact_norm, r.alpha_canonical, r.mu, pv, r.beta_initial, r.beta_final, r.radius), r


def test_maximum_only_nodes_against_the_reference():
    """need_min=False searches the largest rate alone. On the L-bracket plan's 135 deg fence (vertex 0 from
    the flush orientation 3 pi / 2, a known friction of 0, a translation below the phase) the full tracker
    left these nodes to the disk sketch (its search of the smallest rate failed there); the maximum alone is
    tracked, contains the reference's rate, and is more than 10 % below the disk's."""
    node, r = _canonical(PARTS["L"], 3 * math.pi / 2, 3 * math.pi / 4, (0.0, 0.0), 0)
    pole = fa._nearby_pole(node.beta0, node.beta1, node.alpha, node.mu)
    assert pole is not None
    f = fa._FootprintIntegrand(node.cnorm, node.alpha, node.mu, node.poly0, node.beta0, node.radius,
                               comps=(0,))
    for beta in (pole + 0.8528, pole + 0.9307):
        fast = f.many([beta])[0]
        ref = reference_rates(node, beta)
        assert f.modes[beta][0].endswith("|int") and f.modes[beta][1] == "none"
        assert fast[1] == 0.0 and fast[3] == 0.0
        assert fast[0] + fast[2] >= ref[0] - ref[2] - 1e-9 * ref[0], (beta, fast, ref)
        f._disk_rows([beta])
        disk_rate = (float(f.contact(beta) @ f.ah) - float(np.min(f._disk[beta]["vmin"]))) / f.sa
        assert fast[0] < 0.9 * disk_rate


@pytest.mark.heavy_reference   # no-kernel tier: the Python tableau at length; its paths are covered there by test_maximum_only_nodes_against_the_reference
def test_maximum_only_bound_agrees_with_the_full_one():
    """fence_alignment(..., need_min=False) with the footprint: the same maximum within both stated errors,
    the disk's minimum as the footprint's, never above the disk bound."""
    args = (PARTS["rect"], 0.3, math.pi / 2, 0.2)
    full = fa.fence_alignment(*args, support="footprint")
    fa._FOOTPRINT_CACHE.cache_clear()
    only = fa.fence_alignment(*args, support="footprint", need_min=False)
    e_full, e_only = full.bounds["footprint_max"].error, only.bounds["footprint_max"].error
    assert abs(only.footprint_max - full.footprint_max) <= e_full + e_only + 1e-12
    assert only.footprint_max <= only.exact_max
    assert only.footprint_min == only.exact_min <= full.footprint_min
    assert "need_min=False" in only.bounds["footprint_min"].note
    # the maximum and the minimum are integrated apart: a full result reuses the maximum alone, and the
    # other way round
    again = fa.fence_alignment(*args, support="footprint")
    assert again.footprint_max == only.footprint_max and again.footprint_min == full.footprint_min
    assert fa.fence_alignment(*args, support="footprint", need_min=False).footprint_max == full.footprint_max


needs_lp_ext = pytest.mark.skipif(fp._compiled is None, reason="primitives.lp._tableau is not built (SENSORLESS_NO_EXT)")


@needs_lp_ext
@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=pytest.mark.slow)])
def test_compiled_line_search_agrees_with_the_reference_path(seed, monkeypatch):
    """The tracker's search along a line in one compiled call (``PolygonLP.outermost``) against the Python
    search it ports (``_outermost`` with ``_along`` of ``_constraints``, one interval solve a probe): 24 seeded
    nodes a seed, each alone and then in one warm-started sequence, agree within their stated errors (the two
    differ only in rounding, e.g. a dot product), and the compiled path counts its solves (``lp_count``)."""
    cases = seeded_cases(24, 300 + seed)
    rows = {}
    for flag in (False, True):
        monkeypatch.setattr(fp, "_COMPILED_SEARCH", flag)
        out = []
        for _name, node, beta in cases:
            (row,), f = fast_rates(node, [beta])
            out.append((row, beta in f._sk, f.n_lp))
        rows[flag] = out
    tracked = 0
    for (name, _node, beta), (ref, ref_tr, n_ref), (got, got_tr, n_got) in zip(cases, rows[False], rows[True]):
        assert got_tr == ref_tr, (name, beta)
        if not ref_tr:
            continue
        tracked += 1
        assert n_got > 0 and abs(n_got - n_ref) <= 0.25 * n_ref + 4, (name, beta, n_got, n_ref)
        for which in (0, 1):
            tol = got[2 + which] + ref[2 + which] + 1e-9 * abs(ref[which])
            assert abs(got[which] - ref[which]) <= tol, (name, beta, which, got, ref)
    assert tracked >= 18


@needs_lp_ext
def test_compiled_line_search_matches_the_python_search_on_a_line():
    """One ray of the bench rectangle's slipping part: ``PolygonLP.outermost`` returns the Python search's
    member, bracket, margin and active constraint (the same probes, so to rounding), from the same warm start."""
    node = node_setup(PARTS["bench"], math.radians(108.45), math.radians(60), (0.0, 0.25))
    beta = 0.5 * (node.beta0 + node.beta1)
    (row,), f = fast_rates(node, [beta])
    sk = f._sk[beta]
    p = sk.results[("slip_up", False)][2] if ("slip_up", False) in sk.results else sk.results[("stick", False)][2]
    theta = math.atan2(p[1], p[0])
    u = np.array([math.cos(theta), math.sin(theta)])
    t_top = 2.0 * float(np.hypot(*p)) + sk.a
    part = "slip_up"
    lp_py = fp._LP(sk.c, sk.V, sk.s)
    lp_c = fp._LP(sk.c, sk.V, sk.s)

    def ev(t):
        return sk._along(sk._constraints(lp_py, part, t * u), u)

    ref = fp._outermost(ev, t_top, 0.5 * t_top, fp._RTOL * sk.a)
    (got,) = lp_c.outermost((0.0, 0.0), u, sk.arcs[part], t_top, 0.5 * t_top, fp._RTOL * sk.a)
    assert ref is not None and got is not None
    assert got[0] == pytest.approx(ref[0], rel=1e-12, abs=1e-15)
    assert got[1] == pytest.approx(ref[1], rel=1e-12, abs=1e-15)
    assert got[4][0] == ref[4][0]
    np.testing.assert_allclose(got[4][1], ref[4][1], rtol=1e-9)
    assert lp_c.n == lp_py.n
