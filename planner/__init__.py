"""Sensorless plans: a search over beliefs that composes guaranteed primitives.

Public entry points (imported on first use)::

    from planner import load_scenario, plan
    query = load_scenario("scenarios/fence_orient_rectangle.toml")
    result = plan(query)

Layers, each importing only those below it (``docs/architecture.md``):

* front ends: :mod:`planner.cli` and :mod:`planner.commands`, :mod:`planner.plots`;
* the API: :mod:`planner.api` (``plan``), :mod:`planner.reports`, :mod:`planner.result`
  (``Plan``), :mod:`planner.serialize` and :mod:`planner.summary`;
* the query: :mod:`planner.query` (``PlanQuery``), :mod:`planner.scenario` (the file schema),
  :mod:`planner.families` (the registry of primitive families);
* the search: :mod:`planner.search` (A* over beliefs), :mod:`planner.transit` (pusher motions);
* foundations: :mod:`planner.workspace`, :mod:`planner.beliefs`, :mod:`planner.io`.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
