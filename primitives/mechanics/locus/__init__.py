"""The frictionless COR locus {COR}_f (paper section 2, eqs. 1-2).

:func:`cor_locus` returns a :class:`DiskLocus` (exact closed form) for a disk
support and a :class:`PolygonLocus` (LP-based) for a polygonal footprint; both
implement :class:`CORLocus`. The LP oracle (:func:`lp_contains`), the force
interval (:func:`force_interval_lp`) and the certificates
(:func:`support_for_lp`) are the engine of the polygon locus and the
independent check of the closed form.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
