from .alignment import AlignmentBound, advance_rate, advance_rate_eq4, fence_alignment, rate_profile, translation_betas
from .geometry import FenceGeometry, FlushEdges, check_fence_angle, fence_geometry, flush_edges, force_angle_range
from .paper import paper_distance, paper_rate, paper_regime
from .preview import fence_preview
from .push import FencePush, clear_caches, conveyor_fence
from .push_map import SUPPORTS, FencePushMap, fence_push_map
