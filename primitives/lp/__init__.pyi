from . import highs
from .columns import SmallLPFailure
from .small import interval, interval_end
from .tableau import Tableau
