from .parallel import available_workers, fork_map
from .quadrature import RULES, quad_smooth
