"""The COR sketch of a push with contact friction, for a disk or a polygonal support region."""
from __future__ import annotations

from ...geometry import Disk
from .disk import CORSketch
from .polygon import PolygonCORSketch

__all__ = ["cor_sketch"]


def cor_sketch(contact, edge_angle, mu_c, support=Disk(1.0)) -> CORSketch:
    """The COR sketch of a push with contact friction (section 3).

    Parameters
    ----------
    contact : (2,) array_like
        Contact point ``c`` relative to the CM, sketch frame (pusher along +x).
    edge_angle : float
        Angle ``alpha`` of the pushed edge with +x, in ``(0, pi)``.
    mu_c : float or (float, float)
        Pusher-part friction: ``m`` means ``[0, m]``; or ``(mu_min, mu_max)``.
    support : Disk or polygon
        Disk support region (radius ``a``), or a polygon (shapely or (n, 2)
        vertices) containing the CM: then a
        :class:`~primitives.mechanics.sketch.polygon.PolygonCORSketch`.

    Returns
    -------
    CORSketch or PolygonCORSketch

    Raises
    ------
    InputError
        Bad contact, edge angle outside ``(0, pi)``, bad friction, bad support (polygon not containing the CM).

    Examples
    --------
    A point pushing a unit disk at collision parameter ``beta = 1``
    (``c = (-cos beta, sin beta)``, the edge tangent, ``alpha = pi/2 - beta``):

    >>> import math
    >>> b = 1.0
    >>> sk = cor_sketch((-math.cos(b), math.sin(b)), math.pi / 2 - b, 0.3)
    >>> sk.kind, sk.modes["slip_up"], sk.rotation_sense
    ('I', 'impossible', 'cw')
    """
    if not isinstance(support, Disk):
        # polygon support: the LP-based sketch, capped by the circumscribed disk's
        return PolygonCORSketch(contact, edge_angle, mu_c, support)
    return CORSketch(contact, edge_angle, mu_c, support)
