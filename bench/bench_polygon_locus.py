"""Benchmarks of the polygon-support COR locus and the LP oracle (primitives.mechanics.locus.polygon, primitives.mechanics.locus.membership)."""
from __future__ import annotations

from bench._harness import Benchmark

_SQUARE = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
_C, _F = (-0.5, -0.5), (0.0, 1.0)


def _boundary_128():
    from primitives.mechanics.locus.polygon import _boundary_cached

    _boundary_cached.cache_clear()  # time the computation, not the cache
    from primitives.mechanics.locus.polygon import PolygonLocus

    return PolygonLocus(_C, _F, _SQUARE, n_rays=128).boundary_data()


def _membership_dense():
    from primitives.mechanics.locus.membership import _contains_cached, lp_contains

    _contains_cached.cache_clear()
    return lp_contains(_C, _F, _SQUARE, (1.2, 0.3))


def _interval_cg():
    from primitives.mechanics.locus.force_interval import force_interval_lp

    return force_interval_lp(_C, _SQUARE, (1.2, 0.3), sense=-1)


def _certificate():
    from primitives.mechanics.locus.certificate import support_for_lp

    return support_for_lp((_C, _F, _SQUARE), (1.2, 0.3))


def benchmarks():
    return [
        Benchmark("polygon locus boundary, 128 pts (square)", _boundary_128, target_s=0.1, repeat=3,
                  note="radial Newton on the force-interval margin (five-row simplex, CG fallback); vertices proven, "
                       "error <= 1e-4 a (+ chord error)"),
        Benchmark("LP membership test (dense, 96+96 samples)", _membership_dense, target_s=None, repeat=20),
        Benchmark("force interval, both ends (column generation)", _interval_cg, target_s=None, repeat=10),
        Benchmark("support certificate, polished", _certificate, target_s=None, repeat=10),
    ]
