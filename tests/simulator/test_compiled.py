"""The compiled instantaneous solve (:mod:`simulator._quasistatic`) against the numpy reference."""
from __future__ import annotations

import numpy as np
import pytest

import simulator.quasistatic as Q
from simulator.sampling import sample_supports

pytestmark = pytest.mark.skipif(Q._compiled is None, reason="compiled simulator kernel not built")

RECT = np.array([(-1.0, -0.5), (1.0, -0.5), (1.0, 0.5), (-1.0, 0.5)])


def _worlds(seed, kind, reg, n=1500, heavy=False):
    rng = np.random.default_rng(seed)
    W, P = sample_supports(rng, reg, n, 8, kind)
    if heavy:                      # a heavy interior point: CORs at a support point (kinks)
        W[:, 0] = rng.uniform(-0.5, 0.5, (n, 2))
        P[:, 0] = 5.0
    b = rng.uniform(-1.5, 1.5, n)
    c = np.stack([-np.cos(b), np.sin(b)], 1) * rng.uniform(0.3, 1.5, (n, 1))
    ang = rng.uniform(-1.5, 1.5, n)
    nrm = np.stack([np.cos(ang), np.sin(ang)], 1)
    vp = np.tile([1.0, 0.0], (n, 1))
    mu = rng.uniform(0, 1.0, n)
    mu[: n // 8] = 0.0
    return W, P, c, nrm, vp, mu


@pytest.mark.parametrize("seed,kind,reg,heavy", [(0, "uniform", 1.0, False), (1, "clustered", RECT, False),
                                                 (2, "adversarial", 1.0, False), (3, "mixed", RECT, False),
                                                 (4, "mixed", 1.0, True)])
def test_compiled_solve_matches_the_numpy_reference(seed, kind, reg, heavy):
    args = _worlds(seed, kind, reg, heavy=heavy)
    prev = Q.use_compiled(False)
    try:
        ref = Q.solve_motion(*args)
    finally:
        Q.use_compiled(True)
    got = Q.solve_motion(*args)
    Q.use_compiled(prev)
    assert np.array_equal(ref.mode, got.mode)
    assert np.array_equal(ref.converged, got.converged)
    scale = 1.0 + np.abs(ref.twist).max(axis=1)
    assert np.max(np.abs(ref.twist - got.twist).max(axis=1) / scale) <= 1e-10
    assert np.max(np.abs(ref.force - got.force)) <= 1e-9
    # separation rows are zero in both
    sep = ref.mode == Q.Mode.SEPARATE
    assert np.all(got.twist[sep] == 0.0)
