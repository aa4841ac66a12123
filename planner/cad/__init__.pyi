from .layout import (
    FenceSegment,
    Layout,
    PartPose,
    check_layout_path,
    fence_segments,
    layout_dict,
    layout_summary,
    plan_layout,
    write_layout,
)
from .outline import CAD_EXTRA_HINT, Outline, read_outline, require_cad, scenario_outline
from .units import DXF_UNITS, MM_PER_UNIT, dxf_unit_code, is_length_unit, length_unit, unit_scale
