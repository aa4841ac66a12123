"""What a search returns: the steps of a plan, counters, and the explored graph (scipy-style result)."""
from __future__ import annotations

import enum
from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from shapely.geometry import LineString

from primitives.contract import Belief, Outcome

from .graph import GraphLog

__all__ = ["SearchStatus", "Step", "SearchStats", "SearchResult"]


class SearchStatus(str, enum.Enum):
    """How a search ended (the ``status`` of :class:`SearchResult`, and of a plan)."""

    SUCCESS = "success"
    NO_PLAN = "no_plan"            # every reachable belief was explored
    NODE_LIMIT = "node_limit"
    TIME_LIMIT = "time_limit"
    DEPTH_LIMIT = "depth_limit"
    REPLAN_LIMIT = "replan_limit"  # every plan found on previews failed its replay


@dataclass(frozen=True)
class Step:
    """One primitive of a plan with its guaranteed outcome and the transit before it."""

    family: str
    primitive: Any
    outcome: Outcome
    transit: LineString | None
    transit_length: float
    cost: float  # edge cost under the query's objective
    preview: bool = False  # the outcome is a family preview, not yet the guaranteed outcome

    @property
    def params(self) -> dict:
        return self.primitive.params()

    @property
    def belief(self) -> Belief:
        return self.outcome.belief


@dataclass
class SearchStats:
    """Counters of one search (in the spirit of scipy's ``nit``/``nfev``)."""

    expanded: int = 0
    generated: int = 0
    pruned: int = 0
    duplicates: int = 0
    applied: int = 0
    discarded: Counter = field(default_factory=Counter)
    time: float = 0.0
    max_depth_reached: int = 0
    previews: int = 0
    replans: int = 0
    verified_steps: int = 0
    algorithm: str = "astar"
    orienting: dict | None = None   # counters of the orientation search (planner.search.orienting)
    heuristic: str | None = None    # which A* heuristic ran

    def to_dict(self) -> dict:
        extra = {"algorithm": self.algorithm}
        if self.heuristic is not None:
            extra["heuristic"] = self.heuristic
        if self.orienting is not None:
            extra["orienting"] = dict(self.orienting)
        return extra | {
            "expanded": self.expanded,
            "generated": self.generated,
            "pruned": self.pruned,
            "duplicates": self.duplicates,
            "applied": self.applied,
            "discarded": dict(sorted(self.discarded.items())),
            "time": self.time,
            "max_depth_reached": self.max_depth_reached,
            "previews": self.previews,
            "replans": self.replans,
            "verified_steps": self.verified_steps,
        }


@dataclass
class SearchResult:
    """Result of :func:`astar_beliefs` (scipy-style: value, status, message).

    ``graph`` is the ``networkx.DiGraph`` of the explored beliefs, built on
    first access from ``graph_log``.
    """

    success: bool
    status: SearchStatus
    message: str
    steps: list[Step]
    cost: float
    best_belief: Belief
    best_measure: tuple[float, ...]
    stats: SearchStats
    graph_log: Any = field(repr=False)  # GraphLog (or networkx.DiGraph) of the explored beliefs
    plan_nodes: list[int] = field(default_factory=list)

    @property
    def graph(self):
        """The explored beliefs as a ``networkx.DiGraph`` (built once, on first access)."""
        if isinstance(self.graph_log, GraphLog):
            self.graph_log = self.graph_log.to_networkx()
        return self.graph_log

    @graph.setter
    def graph(self, value) -> None:
        self.graph_log = value
