"""Guaranteed fence pushes (paper section 4).

* :mod:`.geometry`: a polygonal part against an advancing straight fence;
* :mod:`.alignment`: the guaranteed alignment distance of one corner contact
  (:func:`fence_alignment`), the exact bound beside the paper's;
* :mod:`.paper`: the paper's eqs. 5-15, for comparison;
* :mod:`.push_map`: the set-valued orientation map of a fence push;
* :mod:`.push`: the :class:`FencePush` primitive.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
