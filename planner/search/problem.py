"""The search problem: a start belief, a goal, the allowed families and the setting (apart from the solver)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shapely.geometry.base import BaseGeometry

from primitives.arcs import ArcSet
from primitives.contract import Belief

from ..beliefs import orientation_spread
from ..workspace import Workspace

__all__ = ["SearchLimits", "ActionFamily", "Goal", "SearchSettings", "SearchProblem"]


@dataclass(frozen=True)
class SearchLimits:
    """Node, time and depth limits (``None`` = no limit for time)."""

    max_nodes: int = 20000       # expansions
    max_time: float | None = 30.0
    max_depth: int = 12


@dataclass(frozen=True)
class ActionFamily:
    """A primitive family and the keyword arguments for its ``candidates``.

    The search talks to ``cls`` only through :mod:`primitives.contract` (``candidates``,
    ``apply`` and the optional hooks).
    """

    name: str
    cls: Any
    params: tuple[tuple[str, Any], ...] = ()

    @property
    def kwargs(self) -> dict[str, Any]:
        return dict(self.params)


@dataclass(frozen=True)
class Goal:
    """Where the beliefs must end: a position region, an orientation set, or "one orientation".

    Attributes
    ----------
    positions : geometry or None
        Region the CM must end in (None: any position).
    orientations : ArcSet or None
        Orientations the part must end in, modulo its symmetry (None: any).
    unique_orientation : float or None
        If set, the orientations must also fit in one arc of this width (radians)
        modulo the symmetry: "one known orientation", whichever it is.

    Examples
    --------
    >>> import shapely
    >>> g = Goal(positions=shapely.box(0, 0, 1, 1))
    >>> b = Belief.make(shapely.box(-1, -1, 1, 1), shapely.Point(0.5, 0.5))
    >>> g.contains(b), Goal().contains(b.with_(positions=shapely.Point(5, 5)))
    (True, True)
    """

    positions: BaseGeometry | None = None
    orientations: ArcSet | None = None
    unique_orientation: float | None = None

    def contains(self, b: Belief) -> bool:
        """The goal test: every state of ``b`` is in the goal."""
        if not b.contained_in(self.positions, self.orientations):
            return False
        if self.unique_orientation is not None and not b.is_disk:
            return orientation_spread(b.orientations, b.symmetry) <= self.unique_orientation + 1e-9
        return True


@dataclass(frozen=True)
class SearchSettings:
    """What a planning query fixes for the search of every object.

    Attributes
    ----------
    objective : "steps" or "travel"
    workspace : Workspace
    pusher_radius : float
    limits : SearchLimits
    transit_time_limit : float
        Seconds per OMPL transit query, when a straight transit is blocked.
    algorithm : {"auto", "astar", "orienting"}
        The search algorithm. ``"auto"`` (default): the breadth-first search over orientation
        sets (:mod:`planner.search.orienting`) when the problem allows it (see
        :func:`~planner.search.orienting.orienting_applicable`), falling back to A* over full
        beliefs (:mod:`planner.search.astar`) when its plans keep failing their replay;
        ``"astar"``: always A*; ``"orienting"``: the orientation search only.
    """

    objective: str = "steps"
    workspace: Workspace = Workspace()
    pusher_radius: float = 0.0
    limits: SearchLimits = SearchLimits()
    transit_time_limit: float = 0.5
    algorithm: str = "auto"


@dataclass(frozen=True)
class SearchProblem:
    """Everything the search needs for one object: the query's goal, families and settings
    (shared values, not copies) and what is particular to this object.

    Attributes
    ----------
    start : Belief
    goal : Goal
    families : sequence of ActionFamily
    settings : SearchSettings
    pusher_start : (x, y) or None
        Where the pusher is (None: unknown, the first transit is free).
    keep_out : geometry or None
        Regions of other objects (their occupancies) that neither this part's
        swept region nor the pusher may enter.
    seed : int
        Seed of the transit planner.
    lazy : bool
        With the ``"steps"`` objective, use the families' cheap previews
        (:func:`primitives.contract.preview_of`) during the search and replay the
        plan with the full ``apply`` afterwards (see :func:`~planner.search.astar.astar_beliefs`).
    replay : bool
        Replay a plan found on previews (default). ``False`` returns the
        preview plan as is — for testing the search alone; such steps are
        marked ``preview=True`` and are not guarantees.
    """

    start: Belief
    goal: Goal = Goal()
    families: tuple[ActionFamily, ...] = ()
    settings: SearchSettings = SearchSettings()
    pusher_start: tuple[float, float] | None = None
    keep_out: BaseGeometry | None = None
    seed: int = 0
    lazy: bool = True
    replay: bool = True

    @property
    def objective(self) -> str:
        return self.settings.objective

    @property
    def workspace(self) -> Workspace:
        return self.settings.workspace

    @property
    def limits(self) -> SearchLimits:
        return self.settings.limits

    def is_goal(self, b: Belief) -> bool:
        return self.goal.contains(b)
