from .bodies import TransitPlanner
from .ompl import PLANNERS, STATUSES, TransitResult, TransitStatus, plan_transit
from .problem import TransitProblem
