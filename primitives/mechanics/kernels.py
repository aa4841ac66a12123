"""The compiled kernels of the mechanics, if they were built.

:mod:`primitives.mechanics._kernels` (Cython, built by ``setup.py``) holds
elementwise versions of eight inner loops and two fused searches built from them. Each has exactly one Python
reference, which is also the fallback when the extension is not built
(``SENSORLESS_NO_EXT=1``), and ``tests/primitives/test_kernels.py`` compares
the two:

=====================  =====================================================================
compiled               Python reference
=====================  =====================================================================
``radial_distance``    :func:`primitives.mechanics.locus.disk.radial_distance_reference`
``arc_feasible``       :func:`primitives.mechanics.sketch.disk.arc_feasible_reference`
``slip_points``        :meth:`primitives.mechanics.sketch.batch.SlipFamily.points_reference`
``slip_zoom``          :func:`primitives.mechanics.sketch.batch._zoom_reference`
``stick_refine``       :func:`primitives.mechanics.sketch.batch._stick_ends` (``reference=True``)
``stick_grid``         :func:`primitives.mechanics.sketch.batch._stick_ends` (``reference=True``)
``slip_grid``          :func:`primitives.mechanics.sketch.batch._slip_grid_reference`
``slip_zone``          :func:`primitives.mechanics.sketch.batch._slip_zone_reference`
``slip_extremes``      :func:`primitives.mechanics.sketch.batch._slip_extremes` (``fused=False``)
``stick_ends``         :func:`primitives.mechanics.sketch.batch._stick_ends` (``reference=True``)
=====================  =====================================================================
"""
from __future__ import annotations

import os

try:  # SENSORLESS_NO_EXT=1 at run time ignores a built extension (the no-kernel test tier)
    if os.environ.get("SENSORLESS_NO_EXT"):
        raise ImportError("SENSORLESS_NO_EXT is set")
    from . import _kernels as compiled
except ImportError:  # pragma: no cover - the extension is not built
    compiled = None

__all__ = ["compiled"]
