from .arcs import ArcSet
from .contract import Belief, Bound, ErrorDirection, Guarantee, OrientationMap, Outcome, Primitive, Status
from .disk import (
    PushAside,
    PushAsideBound,
    SpiralHerd,
    critical_radius,
    herding_radii,
    limiting_radius,
    push_aside_bounds,
)
from .errors import InputError
from .fence import AlignmentBound, FencePush, FencePushMap, fence_alignment, fence_push_map
from .geometry import Disk
from .mechanics import CORLocus, CORSketch, cor_locus, cor_sketch, r_tip, tip_curvature, tip_line
