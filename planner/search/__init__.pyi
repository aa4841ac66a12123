from .astar import astar_beliefs
from .failures import FailureLog
from .graph import GraphLog, as_networkx
from .orienting import OrientationHeuristic, OrientationSpace, orient_beliefs, orient_search, orienting_applicable
from .problem import ActionFamily, Goal, SearchLimits, SearchProblem, SearchSettings
from .result import SearchResult, SearchStats, SearchStatus, Step
