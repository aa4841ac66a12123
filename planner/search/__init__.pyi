from .astar import astar_beliefs
from .graph import GraphLog, as_networkx
from .problem import ActionFamily, Goal, SearchLimits, SearchProblem, SearchSettings
from .result import SearchResult, SearchStats, SearchStatus, Step
