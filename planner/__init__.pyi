from .api import plan
from .query import PlanQuery, load_scenario, query_from_scenario
from .result import Plan, PlanStatus, PlanStep, read_plan
from .search import Goal, SearchSettings
