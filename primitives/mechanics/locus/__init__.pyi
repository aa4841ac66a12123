from .base import CORLocus, LocusExtreme
from .certificate import support_for_lp
from .disk import DiskLocus, disk_locus_margin, radial_distance
from .factory import cor_locus
from .force_interval import ForceInterval, force_interval_lp
from .membership import LPSettings, lp_columns, lp_contains, lp_contains_many
from .polygon import LocusBoundary, PolygonLocus
