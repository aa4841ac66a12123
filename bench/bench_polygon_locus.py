"""Benchmarks of the polygon-support COR locus and the LP oracle (primitives.polygon_locus, primitives.cor_lp)."""
from __future__ import annotations

from bench._harness import Benchmark

_SQUARE = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
_C, _F = (-0.5, -0.5), (0.0, 1.0)


def _boundary_128():
    from primitives.polygon_locus import _boundary_cached

    _boundary_cached.cache_clear()  # time the computation, not the cache
    from primitives.polygon_locus import PolygonLocus

    return PolygonLocus(_C, _F, _SQUARE, n_rays=128).boundary_data()


def _membership_dense():
    from primitives.cor_lp import _contains_cached, lp_contains

    _contains_cached.cache_clear()
    return lp_contains(_C, _F, _SQUARE, (1.2, 0.3))


def _interval_cg():
    from primitives.cor_lp import force_interval_lp

    return force_interval_lp(_C, _SQUARE, (1.2, 0.3), sense=-1)


def _certificate():
    from primitives.cor_lp import support_for_lp

    return support_for_lp((_C, _F, _SQUARE), (1.2, 0.3))


def benchmarks():
    return [
        Benchmark("polygon locus boundary, 128 pts (square)", _boundary_128, target_s=1.0, repeat=1,
                  note="radial Newton on the force-interval margin (five-row simplex, CG fallback); vertices proven, "
                       "error <= 1e-4 a (+ chord error)"),
        Benchmark("LP membership test (dense, 96+96 samples)", _membership_dense, target_s=None, repeat=20),
        Benchmark("force interval, both ends (column generation)", _interval_cg, target_s=None, repeat=10),
        Benchmark("support certificate, polished", _certificate, target_s=None, repeat=10),
    ]
