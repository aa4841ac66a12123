"""The plan: the result of :func:`planner.api.plan` (scipy-style: ``success``, ``status``, ``message``)."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from shapely.geometry import LineString

from primitives.contract import Belief, Bound

from .io import atomic_write
from .query import PlanQuery
from .search.graph import as_networkx
from .search.result import SearchStatus
from .serialize import plan_from_dict, plan_from_json, plan_to_dict, plan_to_json, read_plan_file
from .summary import format_plan

__all__ = ["Plan", "PlanStep", "PlanStatus", "read_plan"]

PlanStatus = SearchStatus
"""How planning ended: ``SUCCESS``, or the search status of the object that got no plan."""


@dataclass(frozen=True)
class PlanStep:
    """One primitive of a plan.

    Attributes
    ----------
    object : int
        Index of the object it acts on.
    family : str
    params : dict
        The primitive's ``params()`` (enough to rebuild it).
    pusher_path : LineString or None
    transit : LineString or None
        Free pusher motion before the step (None: none needed or unknown start).
    transit_length : float
    cost : float
        Edge cost under the query's objective.
    belief : Belief
        Guaranteed belief after the step.
    bounds : mapping of str to Bound
        Named numbers with their provenance.
    message : str
    travel : float
        The primitive's own pusher travel (``Outcome.cost``).
    detail : mapping
        The primitive's ``Outcome.detail``; a plan file keeps its ``fence`` record, ``pieces`` (final
        orientations tied to their positions) and ``excluded_orientations`` (``docs/plan-schema.md``).
    """

    object: int
    family: str
    params: Mapping[str, Any]
    pusher_path: LineString | None
    transit: LineString | None
    transit_length: float
    cost: float
    belief: Belief
    bounds: Mapping[str, Bound]
    message: str = ""
    travel: float = 0.0
    detail: Mapping[str, Any] = field(default_factory=dict)


@dataclass
class Plan:
    """Result of :func:`planner.api.plan` (scipy-style: ``success``, ``status``, ``message``).

    Attributes
    ----------
    success : bool
    status : PlanStatus
        ``SUCCESS``, or why there is no plan (``NO_PLAN``, ``NODE_LIMIT``, ``TIME_LIMIT``,
        ``DEPTH_LIMIT``, ``REPLAN_LIMIT``); a ``str`` enum (it compares equal to ``"success"`` etc.).
    message : str
    steps : list of PlanStep
    cost : float
        Total cost under the objective (``inf`` without a plan).
    travel : float
        Total pusher travel (primitives + transits), whatever the objective.
    initial : tuple of Belief
    final : tuple of Belief
        The guaranteed final beliefs (with a plan), or the best beliefs
        reached (without one; see :func:`planner.beliefs.belief_measure`).
    query : PlanQuery
        The query planned (its goal, settings and metadata; a plan read from a file
        carries the parts of it the file records). Default: a query of the initial
        beliefs with every other field at its default.
    seed : int
        The transit planner's seed used.
    best_measure : list
        Remaining-uncertainty measure of the best belief (no plan only).
    stats : dict
        Search statistics (nodes expanded/generated/pruned, discarded
        outcomes by status, time), summed over objects, plus ``per_object``.
    report : dict
        Results of the scenario's extra analyses.
    assumptions : list of str
        Conditions the guarantee rests on beyond the query, from steps' bounds
        named ``excluded_*`` with ``guaranteed=False`` (e.g. starts within a
        stated angle of a fence's unstable equilibria, which no finite fence
        can guarantee; opt-in via ``exclude_equilibria``). Empty: the plan is
        guaranteed for the whole initial belief.
    search_graphs : list of networkx.DiGraph
        The explored belief graph of each object's search (not serialised;
        built on first access from ``graph_logs``, so planning does not
        import networkx).
    """

    success: bool
    status: PlanStatus
    message: str
    steps: list[PlanStep]
    cost: float
    travel: float
    initial: tuple[Belief, ...]
    final: tuple[Belief, ...]
    query: PlanQuery | None = None
    seed: int = 0
    best_measure: list[Any] = field(default_factory=list)
    stats: dict[str, Any] = field(default_factory=dict)
    report: dict[str, Any] = field(default_factory=dict)
    assumptions: list[str] = field(default_factory=list)
    graph_logs: list[Any] = field(default_factory=list, repr=False, compare=False)  # planner.search.GraphLog

    def __post_init__(self):
        if self.query is None:
            self.query = PlanQuery(objects=tuple(self.initial))

    # the query's goal, settings and labels, as plain names
    @property
    def goal(self):
        return self.query.goal

    @property
    def objective(self) -> str:
        return self.query.settings.objective

    @property
    def workspace(self):
        return self.query.settings.workspace

    @property
    def pusher_radius(self) -> float:
        return self.query.settings.pusher_radius

    @property
    def name(self) -> str:
        return self.query.name

    @property
    def units(self) -> str:
        return self.query.units

    @property
    def search_graphs(self) -> list[Any]:
        self.graph_logs[:] = [as_networkx(g) for g in self.graph_logs]
        return self.graph_logs

    @property
    def transits(self) -> list[LineString | None]:
        """The transit path before each step (None where none)."""
        return [s.transit for s in self.steps]

    @property
    def search_graph(self):
        """The explored belief graph (networkx.DiGraph); with several objects,
        node ``(i, n)`` is node ``n`` of object ``i``'s search."""
        import networkx as nx

        if len(self.search_graphs) == 1:
            return self.search_graphs[0]
        G = nx.DiGraph()
        for i, g in enumerate(self.search_graphs):
            G.update(nx.relabel_nodes(g, {n: f"{i}:{n}" for n in g.nodes}))
        return G

    def plan_graph(self):
        """The plan as a path graph: nodes are beliefs (0 = initial), edges are steps."""
        import networkx as nx

        G = nx.DiGraph()
        G.add_node(0, positions=self.initial[0].positions.wkt if self.initial else "", object=0)
        for i, s in enumerate(self.steps, start=1):
            G.add_node(i, positions=s.belief.positions.wkt,
                       orientations="any" if s.belief.is_disk else str(s.belief.orientations.to_list()),
                       object=s.object)
            G.add_edge(i - 1, i, family=s.family, params=str(dict(s.params)), cost=float(s.cost))
        return G

    def export_search_graph(self, path) -> None:
        """Write the explored belief graph as GraphML (``.graphml``) or node-link JSON (other suffixes)."""
        import json

        import networkx as nx

        G = self.search_graph
        if str(path).endswith(".graphml"):
            import io

            buf = io.BytesIO()
            nx.write_graphml(G, buf)
            atomic_write(path, buf.getvalue())
        else:
            atomic_write(path, json.dumps(nx.node_link_data(G, edges="edges"), default=str, indent=1))

    def to_json(self, indent: int | None = None) -> str:
        """A versioned JSON document (see :mod:`planner.serialize`)."""
        return plan_to_json(self, indent=indent)

    def to_dict(self) -> dict:
        """The JSON document as a dict (see :mod:`planner.serialize`)."""
        return plan_to_dict(self)

    @classmethod
    def from_dict(cls, d: dict, source: str | None = None) -> Plan:
        """The plan of a document written by :meth:`to_json` (:func:`planner.serialize.plan_from_dict`)."""
        return cls._build(plan_from_dict(d, source))

    @classmethod
    def from_json(cls, text: str, source: str | None = None) -> Plan:
        return cls._build(plan_from_json(text, source))

    @classmethod
    def read(cls, path) -> Plan:
        """Read a plan file written by ``sensorless plan --out``."""
        return cls._build(read_plan_file(path))

    @classmethod
    def _build(cls, fields_: dict) -> Plan:
        fields_ = dict(fields_)
        fields_["steps"] = [PlanStep(**s) for s in fields_["steps"]]
        return cls(**fields_)

    def summary(self) -> str:
        """A human-readable summary: steps, their bounds and provenance, total cost."""
        return format_plan(self)


def read_plan(path) -> Plan:
    """Read a plan file written by ``sensorless plan --out`` (:meth:`Plan.read`)."""
    return Plan.read(path)
