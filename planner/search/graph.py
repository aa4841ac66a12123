"""The explored belief graph of a search, as plain data (networkx only when it is read)."""
from __future__ import annotations

from typing import TYPE_CHECKING

from primitives.contract import Belief

if TYPE_CHECKING:
    from .result import Step

__all__ = ["GraphLog", "as_networkx"]


class GraphLog:
    """The explored belief graph as plain data, turned into a ``networkx.DiGraph`` on demand
    (so that planning does not import networkx).

    ``nodes`` maps node id to its attribute dict, ``edges`` lists ``(u, v, attrs)``. A node
    added with ``belief=`` gets the belief's ``positions`` / ``orientations`` text, an edge
    added with ``step=`` the step's ``family``, ``params``, ``cost`` and ``transit_length``,
    both computed only when the graph is built.
    """

    __slots__ = ("nodes", "edges", "_beliefs")

    def __init__(self):
        self.nodes: dict[int, dict] = {}
        self.edges: list[tuple] = []
        self._beliefs: dict[int, Belief] = {}

    def add_node(self, nid, belief: Belief | None = None, **attrs) -> None:
        if belief is not None:
            attrs["positions"] = attrs["orientations"] = None  # placeholders keep the attribute order
            self._beliefs[nid] = belief
        self.nodes[nid] = attrs

    def add_edge(self, u, v, step: Step | None = None, **attrs) -> None:
        self.edges.append((u, v, step, attrs))

    def to_networkx(self):
        import networkx as nx

        G = nx.DiGraph()
        for n, a in self.nodes.items():
            a = dict(a)
            b = self._beliefs.get(n)
            if b is not None:
                a.update(_summary(b))
            G.add_node(n, **a)
        for u, v, st, a in self.edges:
            if st is not None:
                a = dict(family=st.family, params=str(st.params), cost=float(st.cost),
                         transit_length=float(st.transit_length), **a)
            G.add_edge(u, v, **a)
        return G


def as_networkx(graph):
    """``graph`` as a ``networkx.DiGraph`` (a :class:`GraphLog` is converted)."""
    return graph.to_networkx() if isinstance(graph, GraphLog) else graph


def _summary(b: Belief) -> dict:
    return {
        "positions": b.positions.wkt,
        "orientations": str(b.orientations.to_list()) if not b.is_disk else "any",
    }
