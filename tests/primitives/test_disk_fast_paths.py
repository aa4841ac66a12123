"""The fast paths of the exact disk bound against today's reference paths, on seeded cases.

Each fast path of ``primitives.mechanics.sketch.batch`` and ``primitives.fence.alignment`` keeps its
reference callable (the numpy zoom ``_zoom_reference``); here both run on the same inputs and the
fast one must agree within its stated error and never be less sound: a maximum at least the
reference's minus the stated error, a minimum at most the reference's plus it (a bound 5% unsound
falls outside these errors, which are below 1e-2 of the values).
"""
import math

import numpy as np
import pytest

from primitives.mechanics import kernels
from primitives.mechanics.sketch import batch as sketch_batch

needs_stick_kernel = pytest.mark.skipif(kernels.compiled is None or not hasattr(kernels.compiled, "stick_refine"),
                                        reason="compiled kernels not built")
needs_zoom_kernel = pytest.mark.skipif(kernels.compiled is None or not hasattr(kernels.compiled, "slip_zoom"),
                                       reason="compiled kernels not built")

_FRICTION = [(0.0, 0.0), (0.3, 0.3), (0.1, 0.1), (0.0, 0.25), (0.1, 0.4), (0.0, 0.6)]


def _cases(n_batches: int, seed: int):
    """Seeded batches of sketches: fence angles in (0.3, π − 0.3), known friction (μ = 0 included) and
    intervals, contacts at 0.2-1 of the radius in any direction."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_batches):
        al = float(rng.uniform(0.3, math.pi - 0.3))
        a = float(rng.uniform(0.5, 2.0))
        r = rng.uniform(0.2, 1.0, 8) * a
        th = rng.uniform(0.0, 2 * math.pi, 8)
        out.append((np.stack([r * np.cos(th), r * np.sin(th)], 1), al, _FRICTION[i % len(_FRICTION)], a,
                    np.array([math.cos(al), math.sin(al)])))
    return out


def _assert_as_sound(new, ref):
    """``new`` (fast) against ``ref`` (reference) extremes of one batch; returns the rows compared."""
    assert np.array_equal(new.ok, ref.ok)
    assert np.array_equal(new.rotation_sense, ref.rotation_sense)
    ok = new.ok
    for v_new, v_ref, e_new, sign in ((new.vmax, ref.vmax, new.emax, 1.0), (new.vmin, ref.vmin, new.emin, -1.0)):
        vn, vr, en = v_new[ok], v_ref[ok], e_new[ok]
        assert np.array_equal(np.isfinite(vn), np.isfinite(vr))
        fin = np.isfinite(vr)
        # sign * (ref - new) is how much the fast path is less sound: within its stated error
        short = sign * (vr[fin] - vn[fin])
        assert np.all(short <= en[fin] + 1e-12 * np.maximum(1.0, np.abs(vr[fin]))), float(np.max(short - en[fin]))
        assert np.all(en[fin] >= 0)
    return int(ok.sum())


@needs_zoom_kernel
def test_compiled_zoom_is_as_sound_as_the_reference(monkeypatch):
    """The compiled zoom (each seed stopping on its own, inside the fused slipping search) against the numpy
    zoom and the numpy steps between the kernels, on 40 batches of 8
    sketches (320 sketches, 2 slip modes each): every part's extremes agree within the stated error,
    never less sound, with the same applicability and rotation senses."""
    cases = _cases(40, 2024)
    fast = [sketch_batch.linear_extremes(*c) for c in cases]
    slip = sketch_batch._slip_extremes
    monkeypatch.setattr(sketch_batch, "_slip_extremes", lambda *x, **k: slip(*x, **k, fused=False))
    monkeypatch.setattr(sketch_batch, "_zoom", sketch_batch._zoom_reference)
    ref = [sketch_batch.linear_extremes(*c) for c in cases]
    rows = sum(_assert_as_sound(n, r) for n, r in zip(fast, ref))
    assert rows >= 200


@needs_zoom_kernel
def test_compiled_zoom_moves_like_the_reference():
    """One seed alone (where the reference's batch-wide stop is the seed's own): the same incumbent, COR,
    (ν, angle) and last gain to rounding, for both slip modes, with a sheared (ν, angle) stencil."""
    al, a = math.radians(70), 1.2
    w = np.array([math.cos(al), math.sin(al)])
    rng = np.random.default_rng(7)
    ang = np.linspace(-math.pi, math.pi, 64)
    checked = 0
    for _ in range(40):
        c = a * rng.uniform(0.3, 1.0) * np.array([-abs(math.cos(t := rng.uniform(-1.4, 1.4))), math.sin(t)])
        for up in (True, False):
            fam = sketch_batch.SlipFamily(c[None, :], al, np.array([up]), a, np.array([max(a, float(np.hypot(*c)))]))
            X, Y, V = fam.points(np.full(64, 0.1), ang, np.zeros(64, dtype=np.intp))
            if not V.any():
                continue
            j = int(np.argmax(np.where(V, X * w[0] + Y * w[1], -np.inf)))
            for sg in (1.0, -1.0):
                start = (np.array([[sg * (X[j] * w[0] + Y[j] * w[1])]]),
                         np.array([[0.1]]), np.array([[ang[j]]]), np.array([[X[j]]]), np.array([[Y[j]]]),
                         np.array([[0.05]]), np.array([[0.1]]), w, 0.0, 0.4)
                kw = dict(iters=10, shrink=3.0, m_nu=3, m_ang=5, slope=np.array([[0.5]]))
                got = sketch_batch._zoom(fam, np.array([sg]), *start, **kw)
                ref = sketch_batch._zoom_reference(fam, np.array([sg]), *start, **kw)
                for g, r in zip(got[:5], ref[:5]):
                    assert np.allclose(g, r, rtol=1e-12, atol=1e-14)
                # the last gain is a difference of two incumbents: equal to their rounding (the compiled
                # stencil rows take their directions' cosines by the addition formulas, a few ulp apart)
                assert np.allclose(got[5], ref[5], rtol=0.0, atol=1e-12 * max(1.0, float(np.max(np.abs(ref[0])))))
                checked += 1
    assert checked >= 20


@needs_stick_kernel
def test_compiled_sticking_ends_equal_the_reference(monkeypatch):
    """The compiled sticking search (``kernels.stick_ends``, one call) and its compiled steps (``stick_grid``,
    ``stick_refine``) make the reference's cuts: on 60 batches of 8 sketches (known friction, μ = 0 and
    intervals) the same empty ends and the same ends to 1e-12 of the part's scale (the cut points are
    computed in C instead of numpy: an ulp apart)."""
    from types import SimpleNamespace

    k = kernels.compiled
    steps = SimpleNamespace(**{n: getattr(k, n) for n in dir(k) if not n.startswith("_") and n != "stick_ends"})
    rng = np.random.default_rng(31)
    compared = 0
    for i in range(60):
        al, a = float(rng.uniform(0.3, math.pi - 0.3)), float(rng.uniform(0.5, 2.0))
        mu = _FRICTION[i % len(_FRICTION)]
        r, th = rng.uniform(0.2, 1.0, 8) * a, rng.uniform(0.0, 2 * math.pi, 8)
        cx, cy = r * np.cos(th), r * np.sin(th)
        scale = np.maximum(a, np.hypot(cx, cy))
        phi0, nhi = al - math.pi / 2, math.atan(mu[1])
        args = (cx, cy, scale, np.full(8, 30.0 * a), math.sin(al), (np.full(8, phi0 - nhi), np.full(8, phi0 + nhi)), a)
        got = sketch_batch._stick_ends(*args)
        with monkeypatch.context() as m:
            m.setattr(sketch_batch, "_kernels", steps)
            by_steps = sketch_batch._stick_ends(*args)
        ref = sketch_batch._stick_ends(*args, reference=True)
        fin = np.isfinite(ref)
        for g in (got, by_steps):
            assert np.array_equal(np.isnan(g), np.isnan(ref))
            assert np.all(np.abs(g[fin] - ref[fin]) <= 1e-12 * np.broadcast_to(scale[:, None], ref.shape)[fin])
        compared += int(fin.sum())
    assert compared >= 200


def _reference_kernels(monkeypatch):
    """The reference path: the compiled point kernels, the numpy zoom and sticking rounds, the single sketch's
    rotation sense at first contact, and the denser slipping search of before (65 first samples per locus,
    5-point zoom stencils, 4 polishing steps)."""
    from types import SimpleNamespace

    from primitives.fence import alignment as fa

    k = kernels.compiled
    if k is not None:
        monkeypatch.setattr(sketch_batch, "_kernels", SimpleNamespace(
            radial_distance=k.radial_distance, slip_points=k.slip_points, arc_feasible=k.arc_feasible))
    slip = sketch_batch._slip_extremes
    monkeypatch.setattr(sketch_batch, "_slip_extremes",
                        lambda *x, **kw: slip(*x, **{"n_ang": 65, "n_st": 5, "polish": 4, **kw}))
    monkeypatch.setattr(fa, "_disk_sense", lambda c, alpha, mu, a: getattr(
        fa._sketch(np.array(c), alpha, mu, fa.Disk(a)), "rotation_sense", "cw"))


_PARTS = {
    "2x1 rectangle": [(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)],
    "triangle": [(0.0, 0.0), (1.0, 0.0), (0.2, 0.7)],
    "L-bracket": [(0, 0), (3, 0), (3, 0.8), (0.8, 0.8), (0.8, 2), (0, 2)],
}


@needs_zoom_kernel
@pytest.mark.parametrize("part", sorted(_PARTS))
def test_exact_disk_bound_as_sound_as_the_reference(monkeypatch, part):
    """``fence_alignment(..., support="disk")`` with the fast paths against the reference path on 70
    seeded starts per part (210 in all: orientations, fence angles 45°-135°, known μ incl. 0, intervals): the same
    guarantee and aligned edge; the maximum never below the reference's minus the stated error, the
    minimum never above the reference's plus it, and the two within both stated errors."""
    from primitives.fence import alignment as fa

    rng = np.random.default_rng(sorted(_PARTS).index(part))
    cases = [(float(rng.uniform(0, 2 * math.pi)), math.radians(float(rng.choice([45, 60, 75, 90, 110, 135]))),
              _FRICTION[i % len(_FRICTION)]) for i in range(70)]

    def run():
        out = []
        for th, al, mu in cases:
            fa._exact_disk.cache_clear()
            out.append(fa.fence_alignment(_PARTS[part], th, al, mu[1], mu_min=mu[0]))
        return out

    fast = run()
    with monkeypatch.context() as m:
        _reference_kernels(m)
        ref = run()
    finite = 0
    for f, r in zip(fast, ref):
        assert f.guaranteed == r.guaranteed and f.aligned_edge == r.aligned_edge
        for key, sign in (("exact_max", 1.0), ("exact_min", -1.0)):
            bf, br = f.bounds[key], r.bounds[key]
            if not (math.isfinite(bf.value) and math.isfinite(br.value)):
                assert math.isfinite(bf.value) == math.isfinite(br.value)
                continue
            finite += 1
            assert sign * (br.value - bf.value) <= bf.error + 1e-12 * abs(br.value)
            assert abs(br.value - bf.value) <= bf.error + br.error + 1e-12 * abs(br.value)
    assert finite >= 70


def test_a_possible_translation_without_the_minimum_needs_no_quadrature():
    """A chain phase of a push map on a conveyor fence (polygon 0 of the random-polygon bench, edge 4
    flush, 155° fence, μ in [0.0966, 0.2]): its collision range starts at the end of the translation
    band (:func:`translation_betas`), so the maximum is infinite. With ``need_min=False`` that is
    decided before any quadrature (one sketch: the first contact's sense), with the same maximum and
    guarantee, and the trivial minimum 0 (a lower bound of the computed one)."""
    from primitives.fence import alignment as fa

    part = [(-0.04185110533193327, 1.164157332429571), (-0.6037641529829562, -0.13525365467277822),
            (0.12282187052328193, -0.8159963851989238), (0.3606604271204721, -0.7563498940768911),
            (0.595896543527321, -0.5716607079938977)]
    args = (part, 5.601135055856966, 2.705260340591211, 0.2)
    kw = dict(mu_min=0.09662075231301838, cm=(0.0, 0.0), contact_vertex=3)
    fa._exact_disk.cache_clear()
    full = fa.fence_alignment(*args, **kw)
    fa._exact_disk.cache_clear()
    fast = fa.fence_alignment(*args, **kw, need_min=False)
    assert "translation" in full.bounds["exact_max"].note
    assert full.exact_max == fast.exact_max == math.inf
    assert not full.guaranteed and not fast.guaranteed
    assert fast.aligned_edge == full.aligned_edge
    assert fast.exact_min == 0.0 <= full.exact_min
    assert fast.n_sketches <= 1 < 50 < full.n_sketches


def test_frictionless_twin_loci_sampled_once_change_nothing(monkeypatch):
    """At μ = 0 slip up and slip down share one locus, sampled once (``twins``): on 30 seeded batches
    of 12 sketches every extreme, error, sticking end and sense equals the separate sampling's."""
    rng = np.random.default_rng(55)
    cases = []
    for _ in range(30):
        al, a = float(rng.uniform(0.3, math.pi - 0.3)), float(rng.uniform(0.5, 2.0))
        r, th = rng.uniform(0.2, 1.0, 12) * a, rng.uniform(0.0, 2 * math.pi, 12)
        cases.append((np.stack([r * np.cos(th), r * np.sin(th)], 1), al, 0.0, a, (math.cos(al), math.sin(al))))
    once = [sketch_batch.linear_extremes(*c) for c in cases]
    slip = sketch_batch._slip_extremes
    monkeypatch.setattr(sketch_batch, "_slip_extremes", lambda *x, twins=False, **k: slip(*x, **k))
    apart = [sketch_batch.linear_extremes(*c) for c in cases]
    for p, q in zip(once, apart):
        assert np.array_equal(p.rotation_sense, q.rotation_sense)
        for name in ("vmax", "vmin", "emax", "emin", "stick", "pmax", "pmin"):
            assert np.array_equal(getattr(p, name), getattr(q, name), equal_nan=True), name


needs_grid_kernel = pytest.mark.skipif(kernels.compiled is None or not hasattr(kernels.compiled, "slip_grid"),
                                       reason="compiled kernels not built")


@needs_grid_kernel
def test_compiled_first_samples_equal_the_reference(monkeypatch):
    """The compiled first samples of the slipping loci (``kernels.slip_grid``: boundary points, tips, best
    sample per locus and objective, senses), the CORs next to the zone edge (``kernels.slip_zone``) and
    the compiled sticking grid (``kernels.stick_grid``) make the numpy reference's choices: on 40 seeded batches of 8 sketches (known friction, μ = 0, intervals)
    every extreme, error, COR, sticking end and sense is the same number."""
    cases = _cases(40, 77)
    slip, stick = sketch_batch._slip_extremes, sketch_batch._stick_ends
    with monkeypatch.context() as m:           # the numpy steps between the kernels (not the fused search)
        m.setattr(sketch_batch, "_slip_extremes", lambda *x, **k: slip(*x, **k, grid="compiled"))
        fast = [sketch_batch.linear_extremes(*c) for c in cases]
    monkeypatch.setattr(sketch_batch, "_slip_extremes", lambda *x, **k: slip(*x, **k, grid="reference"))
    monkeypatch.setattr(sketch_batch, "_stick_ends", lambda *x, **k: stick(*x, **k, reference=True))
    ref = [sketch_batch.linear_extremes(*c) for c in cases]
    rows = 0
    for p, q in zip(fast, ref):
        assert np.array_equal(p.ok, q.ok)
        assert np.array_equal(p.rotation_sense, q.rotation_sense)
        for name in ("vmax", "vmin", "emax", "emin", "pmax", "pmin"):
            # the slipping parts (columns 1, 2): the same numbers
            assert np.array_equal(getattr(p, name)[:, 1:], getattr(q, name)[:, 1:], equal_nan=True), name
        # the sticking part: the multisection's cut points are computed in C (an ulp from numpy's)
        for name in ("stick", "vmax", "vmin", "pmax", "pmin"):
            g, r = getattr(p, name), getattr(q, name)
            g, r = (g, r) if name == "stick" else (g[:, 0], r[:, 0])
            fin = np.isfinite(r)
            assert np.array_equal(fin, np.isfinite(g)), name
            assert np.allclose(g[fin], r[fin], rtol=1e-12, atol=1e-12), name
        rows += int(p.ok.sum())
    assert rows >= 200


def test_the_maximum_alone_equals_the_full_bound_on_seeded_phases():
    """``need_min=False`` without a translation controls the maximum's integral alone: on seeded parts,
    orientations, fence angles and frictions (known, including μ = 0 where the minimum's extremal part
    keeps changing, or an interval) its maximum and guarantee equal the full call's within both stated
    errors, its minimum is the trivial lower bound 0, and it never takes more sketches."""
    from primitives.fence import alignment as fa

    rng = np.random.default_rng(77)
    cases = 0
    while cases < 24:
        n = int(rng.integers(3, 8))
        t = np.sort(rng.uniform(0, 2 * math.pi, n))
        if np.diff(np.append(t, t[0] + 2 * math.pi)).max() >= math.pi * 0.9:
            continue
        sx = float(rng.uniform(0.5, 1.5))
        part = np.c_[sx * np.cos(t), np.sin(t)]
        part -= part.mean(axis=0)
        mu = (0.0, 0.0) if cases % 3 == 0 else ((0.0, float(rng.uniform(0.05, 0.4))) if cases % 3 == 1
                                                 else (float(rng.uniform(0.0, 0.1)), float(rng.uniform(0.15, 0.4))))
        args = (part, float(rng.uniform(0, 2 * math.pi)), float(rng.uniform(0.4, math.pi - 0.4)), mu[1])
        kw = dict(mu_min=mu[0], cm=(0.0, 0.0))
        fa._exact_disk.cache_clear()
        full = fa.fence_alignment(*args, **kw)
        if "translation" in full.bounds["exact_max"].note:
            continue
        fa._exact_disk.cache_clear()
        fast = fa.fence_alignment(*args, **kw, need_min=False)
        cases += 1
        assert fast.guaranteed == full.guaranteed
        if full.guaranteed:
            e_full, e_fast = full.bounds["exact_max"].error, fast.bounds["exact_max"].error
            assert abs(fast.exact_max - full.exact_max) <= e_full + e_fast + 1e-12 * full.exact_max
        assert fast.exact_min == 0.0 <= full.exact_min
        assert "not asked for" in fast.bounds["exact_min"].note
        assert fast.n_sketches <= full.n_sketches
    # polygon 15 of the random-polygon bench (bench/bench_planner.py::random_polygon), contact vertex 0 on
    # a 30° fence at μ = 0: the minimum's extremal part alternates between the sticking locus and the
    # (coincident) slipping loci, so controlling it costs most of the full call's sketches
    part = [(0.20498996461121435, 0.42833992429135376), (0.3457947267802577, 0.9794845973039514),
            (0.04161388159028759, 0.8738134273566971), (-0.5254168181070948, 0.24346589392945622),
            (-0.730860340473933, -0.16242189994599357), (-0.27248612129023386, -0.5970052552001752),
            (-0.1593702233224943, -0.3901559855840667), (0.3062161488030566, -0.8234180267152116),
            (0.5536799665147251, -0.4423311176041337), (0.7572291233108032, -0.4499918918188882)]
    args = (part, 2.041564748309781, math.radians(30), 0.0)
    fa._exact_disk.cache_clear()
    full = fa.fence_alignment(*args, contact_vertex=0)
    fa._exact_disk.cache_clear()
    fast = fa.fence_alignment(*args, contact_vertex=0, need_min=False)
    assert full.guaranteed and fast.guaranteed
    assert abs(fast.exact_max - full.exact_max) <= (full.bounds["exact_max"].error + fast.bounds["exact_max"].error
                                                    + 1e-12 * full.exact_max)
    assert 2 * fast.n_sketches < full.n_sketches


needs_fused_kernel = pytest.mark.skipif(kernels.compiled is None or not hasattr(kernels.compiled, "slip_extremes"),
                                        reason="compiled kernels not built")


@needs_fused_kernel
def test_fused_slipping_search_equals_its_steps(monkeypatch):
    """The slipping search as one compiled call (``kernels.slip_extremes``) against its reference, the numpy
    steps between the compiled grid, zoom and zone loops (``fused=False``), on 50 seeded batches of 8 sketches
    (known friction, μ = 0, intervals: 400 sketches, two slip modes each): the same applicability, senses and
    empty parts, and every extreme, COR and stated error equal to 1e-9 relative (the fused loop takes its
    cosines from the C library and interpolates the values of ν without numpy's row offsets: ulps apart,
    which the zoom may carry to ~1e-12), far inside the stated errors (at least 1e-7 relative)."""
    cases = _cases(50, 4242)
    fast = [sketch_batch.linear_extremes(*c) for c in cases]
    slip = sketch_batch._slip_extremes
    monkeypatch.setattr(sketch_batch, "_slip_extremes", lambda *x, **k: slip(*x, **k, fused=False))
    ref = [sketch_batch.linear_extremes(*c) for c in cases]
    rows = 0
    for p, q in zip(fast, ref):
        assert np.array_equal(p.ok, q.ok)
        assert np.array_equal(p.rotation_sense, q.rotation_sense)
        for name in ("vmax", "vmin", "emax", "emin", "pmax", "pmin", "stick"):
            g, r = getattr(p, name), getattr(q, name)
            fin = np.isfinite(r)
            assert np.array_equal(fin, np.isfinite(g)), name
            assert np.array_equal(g[~fin], r[~fin], equal_nan=True), name
            tol = 1e-9 * np.maximum(1.0, np.abs(r[fin]))
            if name in ("emax", "emin"):          # a difference of two incumbents, or the floor of the value
                tol = tol * 10.0
            assert np.all(np.abs(g[fin] - r[fin]) <= tol), (name, float(np.max(np.abs(g[fin] - r[fin]))))
        _assert_as_sound(p, q)
        rows += int(p.ok.sum())
    assert rows >= 200


def test_senses_alone_equal_the_full_search():
    """``senses_only`` (the rotation sense at first contact): on 40 seeded batches of 8 sketches (known
    friction, μ = 0, intervals) the same applicability, rotation senses, sticking ends and sticking extremes
    as the full search, and NaN for the slipping extremes that were not searched."""
    rows = 0
    for c in _cases(40, 99):
        full = sketch_batch.linear_extremes(*c)
        alone = sketch_batch.linear_extremes(*c, senses_only=True)
        assert np.array_equal(alone.ok, full.ok)
        assert np.array_equal(alone.rotation_sense, full.rotation_sense)
        assert np.array_equal(alone.stick, full.stick, equal_nan=True)
        for name in ("vmax", "vmin", "emax", "emin", "pmax", "pmin"):
            assert np.array_equal(getattr(alone, name)[:, 0], getattr(full, name)[:, 0], equal_nan=True), name
            assert np.all(np.isnan(getattr(alone, name)[alone.ok][:, 1:])), name
        rows += int(full.ok.sum())
    assert rows >= 200
