from .locus import CORLocus, DiskLocus, PolygonLocus, cor_locus, force_interval_lp, support_for_lp
from .paper import TipLine, friction_angle, r_tip, r_tip_exact, tip_curvature, tip_line
from .sketch import CORSketch, PolygonCORSketch, SketchExtreme, cor_sketch
from .support import SupportCertificate
