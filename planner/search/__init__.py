"""Best-first search over beliefs that composes guaranteed primitives through their contract.

* :mod:`.problem`: the problem (start, :class:`Goal`, families, :class:`SearchSettings`), apart from the solver;
* :mod:`.astar`: :func:`astar_beliefs`, A* with lazy previews and replay;
* :mod:`.keys`: belief keys and the dominance index;
* :mod:`.graph`: the explored graph; :mod:`.result`: the result object.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
