"""Guaranteed primitives on a disk pushed by a point (paper sections 5 and 6).

* :mod:`.rates`: the disk's advance and rotation rates, tabulated over the collision parameter;
* :mod:`.push_aside`: a point moving in a straight line pushes a disk aside (:class:`PushAside`);
* :mod:`.herding`: a spiral herds a disk towards its centre (:class:`SpiralHerd`).
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
