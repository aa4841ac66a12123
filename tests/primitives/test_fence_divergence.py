"""The closed-form divergence test of fence push distances (primitives/fence/divergence.py).

The reference is :func:`primitives.fence.alignment.fence_alignment` (``need_min=False``), which
decides "infinite" before its quadrature where a translation is possible or the rotation sense
is not determined. The test must agree with those decisions exactly (the reference's quadrature
is replaced by a finite stub to see which decision it makes without integrating), every phase it
flags must be infinite in the real reference, and a piece it flags must get an infinite distance
from the quadrature path of the push map too.
"""
import math

import numpy as np
import shapely

import primitives.fence.alignment as alignment
from primitives.arcs import ArcSet
from primitives.contract import Belief, Status
from primitives.fence.alignment import fence_alignment
from primitives.fence.divergence import chain_divergence, phase_divergence
from primitives.fence.preview import clear_caches, frame_map
from primitives.fence.push import FencePush
from primitives.fence.push_map import fence_push_map

D = math.radians


def seeded_polygon(seed: int):
    """A star-shaped polygon with 5-9 vertices at sorted random angles and radii in [0.4, 1], CM at the
    origin (seeded)."""
    rng = np.random.default_rng(seed)
    for _ in range(1000):
        n = int(rng.integers(5, 10))
        t = np.sort(rng.uniform(0, 2 * math.pi, n))
        if np.diff(np.append(t, t[0] + 2 * math.pi)).min() < 0.15 * 2 * math.pi / n:
            continue
        r = rng.uniform(0.4, 1.0, n)
        p = shapely.Polygon(np.c_[r * np.cos(t), r * np.sin(t)])
        if not p.is_valid or p.area < 0.2:
            continue
        c = p.centroid
        p = shapely.affinity.translate(p, -c.x, -c.y)
        if p.covers(shapely.Point(0, 0)):
            return p
    raise RuntimeError("no polygon")


CASES = [(seed, D(a), mu) for seed in (1, 2, 3) for a in (15, 70, 90, 125)
         for mu in ((0.0, 0.2), (0.1, 0.3))]


def _phases(m):
    """Every phase (step, vertex, θ, μ) of every piece's longest chains, from the piece's far end
    and from its middle (the first phase differs; the later ones recur)."""
    out = set()
    b, e = m.breakpoints, m.piece_ends
    for i in range(m.n_pieces):
        if m.piece_unbounded[i]:
            continue
        for ok, sense, far in ((m.piece_cw[i], -1, e[i]), (m.piece_ccw[i], +1, b[i])):
            if not ok:
                continue
            for start in (float(far), float(0.5 * (b[i] + e[i]))):
                for step, vk, theta, mu in m.chain_phases(i, start, sense):
                    out.add((step, int(vk), float(theta), mu))
    return sorted(out)


def _stub_quadrature(monkeypatch):
    """The reference with a finite stand-in for its quadrature: what it decides without integrating."""
    quad = alignment._Quad((1.0, 0.5, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 1, True, ())
    monkeypatch.setattr(alignment, "_exact_disk_cells", lambda *a, **k: (quad, frozenset(), 0.0, 1))


def test_phase_divergence_equals_the_reference_decision(monkeypatch):
    """On every phase of seeded maps (3 parts, 4 fence angles, 2 friction intervals) the closed-form test
    says infinite exactly where the reference decides infinite before its quadrature, and names its
    reason."""
    _stub_quadrature(monkeypatch)
    flagged = {"translation": 0, "sense": 0}
    finite = 0
    for seed, alpha, mu in CASES:
        part = seeded_polygon(seed)
        m = fence_push_map(part, alpha, mu, cm=(0.0, 0.0))
        g = m.geometry
        for step, vk, theta, mu_p in _phases(m):
            why = phase_divergence(g, theta, alpha, mu_p, vk)
            r = fence_alignment(g.vertices + np.array(g.cm), theta, alpha, mu_p[1], mu_min=mu_p[0], cm=g.cm,
                                contact_vertex=vk, need_min=False)
            assert (why is None) == math.isfinite(r.exact_max), (seed, alpha, mu, step, vk, theta, mu_p, why, r.message)
            if why is None:
                finite += 1
            else:
                flagged[why] += 1
                want = "pure translation possible" if why == "translation" else "rotation sense"
                assert r.message.startswith(want), (why, r.message)
    # not vacuous: both answers and the translation reason occur
    assert finite > 100 and flagged["translation"] > 10, (finite, flagged)


def test_flagged_phases_are_infinite_in_the_real_reference():
    """The unstubbed reference gives an infinite maximum on the phases the test flags (a sample: 40)."""
    seen = 0
    for seed, alpha, mu in CASES:
        m = fence_push_map(seeded_polygon(seed), alpha, mu, cm=(0.0, 0.0))
        g = m.geometry
        for _step, vk, theta, mu_p in _phases(m):
            if seen >= 40 or phase_divergence(g, theta, alpha, mu_p, vk) is None:
                continue
            r = fence_alignment(g.vertices + np.array(g.cm), theta, alpha, mu_p[1], mu_min=mu_p[0], cm=g.cm,
                                contact_vertex=vk, need_min=False)
            assert r.exact_max == math.inf and not r.guaranteed
            seen += 1
    assert seen == 40


def _flagged_map():
    """A seeded map with a piece whose later phase diverges and a piece whose quadrature is finite."""
    for seed, alpha, mu in CASES:
        m = fence_push_map(seeded_polygon(seed), alpha, mu, cm=(0.0, 0.0))
        d = m.piece_diverges
        if d.any() and not d.all():
            return m
    raise AssertionError("no seeded map with a diverging piece")  # pragma: no cover


def test_piece_diverges_agrees_with_the_quadrature_path():
    """A flagged piece: the push map's quadrature path (the chain's alignment bounds, summed, without
    the closed-form test) is infinite from its far end and its middle, and so is max_push_distance;
    an unflagged bounded piece whose chain has no diverging phase gets a finite distance (not vacuous)."""
    m = _flagged_map()
    b, e = m.breakpoints, m.piece_ends
    flagged = np.flatnonzero(m.piece_diverges)
    for i in flagged[:2].tolist():
        for ok, sense, far in ((m.piece_cw[i], -1, e[i]), (m.piece_ccw[i], +1, b[i])):
            if ok:
                assert chain_divergence(m, i, float(far), sense, first=False) is not None or \
                    m.piece_cw[i] and m.piece_ccw[i]
        dist = [m._chain_distance(i, float(s), sense)
                for ok, sense, s in ((m.piece_cw[i], -1, e[i]), (m.piece_ccw[i], +1, b[i])) if ok]
        assert max(dist) == math.inf
        mid = 0.5 * (b[i] + e[i])
        assert m.max_push_distance(ArcSet.point(float(mid))) == math.inf
        assert m.diverges(ArcSet.point(float(mid)))
    # a finite one
    for i in range(m.n_pieces):
        if m.piece_unbounded[i] or m.piece_diverges[i]:
            continue
        mid = float(0.5 * (b[i] + e[i]))
        if any(chain_divergence(m, i, mid, s) is not None for ok, s in ((m.piece_cw[i], -1), (m.piece_ccw[i], 1))
               if ok):
            continue
        d = m.max_push_distance(ArcSet.point(mid))
        if math.isfinite(d):
            assert d > 0 and not m.diverges(ArcSet.point(mid))
            return
    raise AssertionError("no finite piece")  # pragma: no cover


def test_apply_preview_and_pointwise_agree_on_a_diverging_piece():
    """From a start inside a flagged piece the fence push is UNBOUNDED (infinite push distance), its
    orientation map's image is None, and the pointwise tables mark the piece (the orientation search
    bans it without a replay)."""
    clear_caches()
    for seed, alpha, mu in CASES:
        part = seeded_polygon(seed)
        m = fence_push_map(part, alpha, mu, cm=(0.0, 0.0))
        d = m.piece_diverges
        if not d.any():
            continue
        i = int(np.flatnonzero(d)[0])
        th = float(0.5 * (m.breakpoints[i] + m.piece_ends[i]))
        b = Belief.make(part, shapely.Point(0, 0), ArcSet.point(th), mu_c=mu)
        push = FencePush(0.0, alpha)
        out = push.apply(b)
        assert out.status is Status.UNBOUNDED and out.detail.get("infinite_distance")
        fm = frame_map(push, b)
        assert fm.image(ArcSet.point(th)) is None
        assert push.preview(b).status is Status.UNBOUNDED
        pw = fm.pointwise()
        assert pw.piece_diverges(np.array([i]))[0] and not pw.piece_unbounded[i]
        return
    raise AssertionError("no diverging piece")  # pragma: no cover


def test_the_frictionless_ninety_degree_map_has_no_diverging_piece():
    """At μ = 0 on a 90° fence a later phase starts with the contact moving away from the CM's
    normal line (an unstable edge tips the part on), so no piece diverges (Goldberg's setting)."""
    for seed in (1, 2, 3):
        m = fence_push_map(seeded_polygon(seed), D(90), 0.0, cm=(0.0, 0.0))
        assert not m.piece_diverges.any()


def test_no_replay_for_diverging_pushes():
    """The orientation search on conveyor fences (20°, 45°, 70°, 90°, alternating) with μ_c = [0, 0.2]:
    a push whose distance diverges in closed form is banned by the tables, never found on replay (no
    re-plan for a push that may not end), and no plan exists. Without the flags this seed replays 9 such
    pushes (measured) to find the same."""
    from planner.families import get_family
    from planner.search import ActionFamily, Goal, SearchLimits, SearchProblem, SearchSettings
    from planner.search.orienting import orient_beliefs
    from planner.workspace import Workspace

    clear_caches()
    part = seeded_polygon(7)
    b = Belief.make(part, shapely.Point(0, 0), ArcSet.full(), mu_c=(0.0, 0.2))
    fam = ActionFamily("fence_push", get_family("fence_push"),
                       (("angles", [D(a) for a in (20, 45, 70, 90)]), ("alternate", True),
                        ("exclude_equilibria", D(1e-3))))
    prob = SearchProblem(b, Goal(unique_orientation=D(1e-6)), (fam,),
                         settings=SearchSettings(workspace=Workspace(), limits=SearchLimits(max_time=60.0)))
    r = orient_beliefs(prob)
    assert r.status.name == "NO_PLAN", r.message
    assert r.stats.orienting["unbounded"] == 0 and r.stats.replans == 0, r.message
    assert all(not s.outcome.detail.get("preview") for s in r.steps)
