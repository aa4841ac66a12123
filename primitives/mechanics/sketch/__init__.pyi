from .base import SketchExtreme
from .batch import PARTS, SketchBatchExtremes, linear_extremes, unanimous_sense
from .disk import KIND_MODES, CORSketch, arc_feasible
from .factory import cor_sketch
from .polygon import PolygonCORSketch
