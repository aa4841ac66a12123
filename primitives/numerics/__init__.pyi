from .parallel import available_workers, default_workers, fork_map, use_workers
from .quadrature import RULES, quad_smooth
