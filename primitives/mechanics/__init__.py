"""The mechanics of a pushed, sliding part: COR locus, COR sketch, the paper's closed forms.

* :mod:`.locus`: the frictionless COR locus {COR}_f over every support
  distribution (closed form for a disk, LP-based for a polygonal footprint);
* :mod:`.sketch`: the COR sketch with contact friction (section 3);
* :mod:`.paper`: the paper's closed forms (eqs. 1-3);
* :mod:`.support`: support regions and support certificates.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
