"""The COR sketch with contact friction (paper section 3): every COR consistent with a push.

:func:`cor_sketch` returns a :class:`CORSketch` for a disk support and a
:class:`PolygonCORSketch` (LP-based, inside the disk's) for a polygonal
footprint. :func:`linear_extremes` evaluates the extremes of many disk
sketches at once (the fence bound's integrand).
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
