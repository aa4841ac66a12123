"""Transit motions of the pusher among obstacles, planned with OMPL.

Between guaranteed primitives the pusher moves freely across the table. The
*problem* (state space, bounds, validity) is a :class:`TransitProblem`
(:mod:`planner.transit.problem`); this module holds the *planner* side:
:func:`plan_transit` picks an OMPL planner, seeds it, solves, simplifies and
validates, and returns a :class:`TransitResult`.

Pipeline of :func:`plan_transit`
--------------------------------
1. Start and goal are checked exactly; an invalid one gives status
   ``"start_invalid"`` / ``"goal_invalid"`` with the reason.
2. The straight segment is tried first; if it is exactly free it is returned
   without calling OMPL (``planner="straight"``).
3. If start and goal provably lie in different connected components of a
   superset of the free space (:meth:`TransitProblem.proved_disconnected`),
   the result is ``"no_path"`` at once, with a message saying it is proved.
4. Otherwise OMPL's ``RRTConnect`` (stops at its first solution) or
   ``BITstar`` (asked to stop at its first solution too, so the result is
   reproducible) runs for at most ``time_limit`` seconds. Only exact
   solutions are accepted; an approximate one is ``"no_path"``.
5. ``simplify=True``: OMPL's ``PathSimplifier.reduceVertices`` and then a
   deterministic greedy shortcut (from each kept vertex, jump to the furthest
   later vertex whose segment is exactly free).
6. Every segment of the returned path is checked again, independently of
   OMPL, with the exact segment test; if a check failed (it cannot, since
   OMPL's motion validator is the same exact test, but the final check does
   not trust that), the un-simplified path is checked instead, and if that
   fails too the result is ``"no_path"`` with the reason.

Corner clipping
---------------
OMPL's default ``DiscreteMotionValidator`` samples each motion at a fixed
resolution and can cut through a thin obstacle or a corner between samples.
Here the motion validator itself is exact (GEOS segment distance against the
unbuffered obstacles, pusher radius added analytically), **and** the final
path is re-checked segment by segment; a returned path is therefore
collision-free up to the stated :attr:`TransitProblem.tolerance`, padded in
the safe direction.

Determinism
-----------
OMPL's global seed is set (``ompl.util.RNG.setSeed(seed + 1)``; OMPL rejects
0) right before the planner and the simplifier are created, so the same
problem and seed give the same path in any process. A run that ends because
the time limit was hit is not reproducible in general (the wall clock decides
where it stops), but it then ends in ``"no_path"``.

Examples
--------
>>> from shapely.geometry import box
>>> wall = (box(4, 0, 6, 4), box(4, 6, 6, 10))          # a wall with a gap 4 < y < 6
>>> prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=wall, pusher_radius=0.5)
>>> res = plan_transit(prob, (1, 1), (9, 1), seed=3)
>>> res.status.value, res.success, res.planner
('ok', True, 'RRTConnect')
>>> prob.path_valid(res.path)
True
>>> plan_transit(prob, (1, 1), (1, 9)).planner        # the straight segment is free
'straight'
>>> plan_transit(prob, (5, 1), (9, 1)).status.value
'start_invalid'

References
----------
.. [1] J. J. Kuffner, S. M. LaValle, "RRT-Connect: An efficient approach to
   single-query path planning", ICRA 2000.
.. [2] J. D. Gammell, S. S. Srinivasa, T. D. Barfoot, "Batch Informed Trees
   (BIT*)", ICRA 2015.
.. [3] I. A. Sucan, M. Moll, L. E. Kavraki, "The Open Motion Planning
   Library", IEEE Robotics & Automation Magazine 19(4), 2012.
"""
from __future__ import annotations

import enum
import math
import operator
import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from shapely.geometry import LineString

from primitives.errors import InputError
from primitives.geometry import check_finite, check_point

from .problem import TransitProblem

__all__ = ["TransitProblem", "TransitResult", "TransitStatus", "plan_transit", "PLANNERS", "STATUSES"]

#: Planners accepted by :func:`plan_transit`.
PLANNERS = ("RRTConnect", "BITstar")


class TransitStatus(str, enum.Enum):
    """How a transit query ended (the ``status`` of :class:`TransitResult`)."""

    OK = "ok"
    START_INVALID = "start_invalid"
    GOAL_INVALID = "goal_invalid"
    NO_PATH = "no_path"


#: Every status a :class:`TransitResult` can carry (the values of :class:`TransitStatus`).
STATUSES = tuple(s.value for s in TransitStatus)


@dataclass(frozen=True)
class TransitResult:
    """Outcome of :func:`plan_transit` (like a ``scipy.optimize.OptimizeResult``).

    Attributes
    ----------
    status : TransitStatus
        ``OK``, ``START_INVALID``, ``GOAL_INVALID`` or ``NO_PATH`` (a ``str`` enum: it compares
        equal to ``"ok"`` etc.).
    path : LineString or None
        The pusher reference point's path in the world frame, from start to
        goal; every segment is exactly collision-free. ``None`` unless ok.
    length : float
        Length of ``path``; ``inf`` if there is none.
    message : str
        Why (reason for an invalid input, how the path was found, or why none was).
    planner : str
        ``"straight"`` if the straight segment was returned, else the OMPL
        planner name; ``"none"`` if no planner ran.
    time : float
        Wall-clock seconds spent in :func:`plan_transit`.
    """

    status: TransitStatus
    path: LineString | None
    length: float
    message: str
    planner: str
    time: float

    @property
    def success(self) -> bool:
        """``True`` iff ``status`` is ``OK``."""
        return self.status is TransitStatus.OK


@contextmanager
def _quiet_ompl():
    from ompl import util as ou

    previous = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        yield
    finally:
        ou.setLogLevel(previous)


def _check_seed(seed) -> int:
    try:
        s = operator.index(seed)
    except TypeError:
        raise InputError("seed", f"must be a non-negative integer, got {seed!r}") from None
    if s < 0:
        raise InputError("seed", f"must be a non-negative integer, got {s}")
    return s


def _states_to_array(path) -> np.ndarray:
    n = path.getStateCount()
    out = np.empty((n, 2))
    for i in range(n):
        s = path.getState(i)
        out[i, 0] = s[0]
        out[i, 1] = s[1]
    return out


def _greedy_shortcut(problem: TransitProblem, pts: np.ndarray) -> np.ndarray:
    """From each kept vertex, jump to the furthest later vertex with an exactly free segment."""
    keep = [0]
    i, n = 0, len(pts)
    while i < n - 1:
        later = pts[i + 1:]
        ok = problem.segments_valid(np.repeat(pts[i:i + 1], len(later), axis=0), later)
        valid = np.flatnonzero(ok)
        # the next vertex is always reachable in a valid path; fall back to it defensively
        j = i + 1 + (int(valid[-1]) if len(valid) else 0)
        keep.append(j)
        i = j
    out = pts[keep]
    # drop repeated vertices (zero-length segments)
    if len(out) > 2:
        d = np.linalg.norm(np.diff(out, axis=0), axis=1)
        mask = np.concatenate([[True], d > 0.0])
        mask[-1] = True
        out = out[mask]
    return out


def _ompl_solve(problem: TransitProblem, start, goal, seed: int, time_limit: float, planner: str,
                simplify: bool):
    """Run OMPL; return ``(raw, simplified, status_string)`` (arrays or None)."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    si = problem.space_information()
    space = si.getStateSpace()
    with _quiet_ompl():
        ou.RNG.setSeed(seed % (2**32 - 1) + 1)
        pdef = ob.ProblemDefinition(si)
        s = space.allocState()
        s[0], s[1] = float(start[0]), float(start[1])
        g = space.allocState()
        g[0], g[1] = float(goal[0]), float(goal[1])
        pdef.setStartAndGoalStates(s, g)
        if planner == "RRTConnect":
            p = og.RRTConnect(si)
        else:
            pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
            p = og.BITstar(si, "BITstar")
            p.setStopOnSolnImprovement(True)
        p.setProblemDefinition(pdef)
        p.setup()
        status = p.solve(float(time_limit))
        if not pdef.hasExactSolution():
            return None, None, str(status)
        path = pdef.getSolutionPath()
        raw = _states_to_array(path)
        simplified = None
        if simplify:
            og.PathSimplifier(si).reduceVertices(path)
            simplified = _greedy_shortcut(problem, _states_to_array(path))
        return raw, simplified, str(status)


def plan_transit(problem: TransitProblem, start, goal, seed: int = 0, time_limit: float = 1.0,
                 planner: str = "RRTConnect", simplify: bool = True) -> TransitResult:
    """Plan a collision-free move of the pusher from ``start`` to ``goal``.

    Parameters
    ----------
    problem : TransitProblem
        Workspace bounds, obstacles, keep-out region and pusher radius.
    start, goal : (2,) array-like
        Reference point of the pusher, world frame.
    seed : int, default 0
        Seed of OMPL's random number generators (non-negative).
    time_limit : float, default 1.0
        Seconds OMPL may spend solving (the straight-line and disconnection
        checks run before and are not counted against it).
    planner : {"RRTConnect", "BITstar"}
        OMPL planner used when the straight segment is blocked.
    simplify : bool, default True
        Shorten the planner's path (vertex reduction, then greedy shortcuts).

    Returns
    -------
    TransitResult
        ``status="ok"`` with a path whose every segment is exactly free, or a
        status saying why not. Invalid start/goal do **not** raise.

    Raises
    ------
    InputError
        Non-finite or malformed ``start``/``goal`` (field ``"start"`` /
        ``"goal"``), a bad ``seed``, ``time_limit`` or ``planner``, or a
        ``problem`` that is not a :class:`TransitProblem`.

    Examples
    --------
    >>> from shapely.geometry import box
    >>> prob = TransitProblem(bounds=(0, 0, 10, 10), obstacles=(box(4, 1, 6, 9),))
    >>> r = plan_transit(prob, (1, 5), (9, 5), seed=1)
    >>> r.success and 12.0 <= r.length < 13.0   # shortest: 5 + 2 + 5 over the top
    True
    """
    t0 = time.perf_counter()
    if not isinstance(problem, TransitProblem):
        raise InputError("problem", f"must be a TransitProblem, got {type(problem).__name__}")
    start = check_point(start, "start")
    goal = check_point(goal, "goal")
    seed = _check_seed(seed)
    time_limit = check_finite(time_limit, "time_limit")
    if time_limit <= 0.0:
        raise InputError("time_limit", f"must be positive, got {time_limit}")
    if planner not in PLANNERS:
        raise InputError("planner", f"must be one of {', '.join(PLANNERS)}, got {planner!r}")
    simplify = bool(simplify)

    def done(status, path=None, message="", used="none"):
        length = float(path.length) if path is not None else math.inf
        return TransitResult(TransitStatus(status), path, length, message, used, time.perf_counter() - t0)

    why = problem.why_invalid(start, "start")
    if why is not None:
        return done("start_invalid", message=why)
    why = problem.why_invalid(goal, "goal")
    if why is not None:
        return done("goal_invalid", message=why)

    if problem.segment_valid(start, goal):
        return done("ok", LineString([start, goal]),
                    "straight segment is collision-free (exact check); OMPL not called", "straight")

    if problem.proved_disconnected(start, goal):
        return done("no_path", message=("goal is not reachable: start and goal lie in different "
                                        "connected components of the free space (proved by an "
                                        "inner approximation of the forbidden region); OMPL not called"))

    raw, simplified, ompl_status = _ompl_solve(problem, start, goal, seed, time_limit, planner, simplify)
    if raw is None:
        return done("no_path", message=(f"{planner} found no exact path within {time_limit:g} s "
                                        f"(OMPL status: {ompl_status}); the goal may be unreachable "
                                        "or need more time"), used=planner)
    for pts, what in ((simplified, "simplified"), (raw, "planner's")):
        if pts is None:
            continue
        pts = pts.copy()
        pts[0], pts[-1] = start, goal
        if problem.path_valid(pts):
            return done("ok", LineString(pts),
                        f"{planner} path ({what}, {len(pts) - 1} segments), every segment checked exactly",
                        planner)
    return done("no_path", message=(f"{planner} returned a path that failed the final exact segment "
                                    "check; no path is reported"), used=planner)
