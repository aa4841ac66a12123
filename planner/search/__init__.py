"""Searches over beliefs that compose guaranteed primitives through their contract.

* :mod:`.problem`: the problem (start, :class:`Goal`, families, :class:`SearchSettings`), apart from the solver;
* :mod:`.astar`: :func:`astar_beliefs`, A* with lazy previews and replay;
* :mod:`.orienting`: :func:`orient_search`, breadth-first search over orientation sets under the
  families' exact set-valued maps (the fast path when positions do not matter, and A*'s heuristic);
* :mod:`.replay`: the replay of a plan with the full guaranteed outcomes; :mod:`.failures`: why
  candidates were discarded, for the no-plan message;
* :mod:`.keys`: belief keys and the dominance index;
* :mod:`.graph`: the explored graph; :mod:`.result`: the result object.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
