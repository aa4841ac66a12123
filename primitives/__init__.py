"""Guaranteed pushing primitives and the mechanics they rest on.

The mechanics follow Peshkin & Sanderson, *The Motion of a Pushed, Sliding
Object, Part 2: Contact Friction* (1986); equation numbers in docstrings refer
to that paper. This package knows nothing of :mod:`planner`.

Layers, each importing only those before it (``docs/architecture.md``):

* :mod:`primitives.errors`, :mod:`primitives.arcs`, :mod:`primitives.geometry`,
  :mod:`primitives.numerics`: validation, orientation sets, plane geometry,
  quadrature and the parallel map;
* :mod:`primitives.lp`: the LP solvers (HiGHS, and the five-row simplex);
* :mod:`primitives.mechanics`: the COR locus, the COR sketch, the paper's closed
  forms, support regions and their certificates;
* :mod:`primitives.contract`: belief in, guaranteed outcome out;
* :mod:`primitives.fence`, :mod:`primitives.disk`: the guaranteed primitives.

The public names are listed in ``__init__.pyi`` and imported on first use, so
``import primitives`` stays cheap.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
