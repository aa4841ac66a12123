"""WKT that reads back bit for bit: the geometry text of plan files and layouts.

GEOS's WKT writer (GEOS >= 3.12, as shapely 2.1's wheels ship it) writes the
shortest round-trip digits of each coordinate, cut to ``rounding_precision``
decimals, in fixed notation for ``1e-4 <= |x| < 1e17`` and in scientific
notation otherwise. ``rounding_precision=-1`` cuts at 16 decimals, which loses
the last bit of most coordinates below 0.1 (``0.10490011715303971`` is written
``0.1049001171530397``). A double's shortest round-trip form has at most 17
significant digits; in the fixed range the first of them is at most 4 decimals
down, so 20 decimals keep every digit and the round trip is exact.
"""
from __future__ import annotations

import shapely

__all__ = ["WKT_DECIMALS", "exact_wkt"]

WKT_DECIMALS = 20


def exact_wkt(geometry) -> str | None:
    """The WKT of ``geometry`` whose coordinates read back exactly.

    Parameters
    ----------
    geometry : shapely geometry or None
        Any geometry, in whatever frame its caller states.

    Returns
    -------
    str or None
        WKT with every coordinate in its shortest round-trip form (trailing
        zeros trimmed); ``None`` for ``None``.

    Examples
    --------
    >>> import shapely
    >>> p = shapely.Point(0.10490011715303971, 1e-17)
    >>> exact_wkt(p)
    'POINT (0.10490011715303971 1e-17)'
    >>> shapely.from_wkt(exact_wkt(p)).x == p.x
    True
    >>> exact_wkt(None) is None
    True

    References
    ----------
    .. [1] shapely 2 documentation, ``shapely.to_wkt`` (``rounding_precision``, ``trim``).
    """
    if geometry is None:
        return None
    return shapely.to_wkt(geometry, rounding_precision=WKT_DECIMALS, trim=True)
