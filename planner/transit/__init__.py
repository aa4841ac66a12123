"""Pusher transits between primitives: the motion-planning problem, OMPL, and pusher bodies.

* :mod:`.problem`: :class:`TransitProblem`, the free space of a disk pusher with exact validity checks;
* :mod:`.ompl`: :func:`plan_transit`, a straight line or an OMPL path (RRT-Connect, BIT*);
* :mod:`.bodies`: :class:`TransitPlanner`, the transits of a plan, carrying pusher bodies (fences).
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
