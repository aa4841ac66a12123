from .outline import CAD_EXTRA_HINT, Outline, read_outline, require_cad
from .units import DXF_UNITS, MM_PER_UNIT, dxf_unit_code, is_length_unit, length_unit, unit_scale
