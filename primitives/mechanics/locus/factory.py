"""The frictionless COR locus of a push, for a disk or a polygonal support region."""
from __future__ import annotations

import numpy as np

from ...errors import InputError
from ...geometry import Disk, as_support, check_point
from .base import CORLocus
from .disk import DiskLocus
from .polygon import PolygonLocus

__all__ = ["cor_locus"]


def cor_locus(contact, force_dir, support=Disk(1.0)) -> CORLocus:
    """The frictionless COR locus {COR}_f of a push at ``contact`` along ``force_dir``.

    Parameters
    ----------
    contact : (2,) array_like
        Contact point ``c`` relative to the CM (finite, not the CM).
    force_dir : (2,) array_like
        Force direction ``f`` (normalised; zero raises).
    support : Disk, shapely Polygon or (n, 2) array_like
        Support region containing the CM. A disk gives the exact closed form
        (:class:`DiskLocus`); a polygon dispatches to
        :class:`~primitives.mechanics.locus.polygon.PolygonLocus`.

    Returns
    -------
    CORLocus

    Raises
    ------
    InputError
        Non-finite contact or direction, zero direction, contact at the CM,
        invalid support or CM outside the support.

    Examples
    --------
    >>> loc = cor_locus((0.5, 0.3), (0.0, -1.0), Disk(1.0))  # force line x = 0.5
    >>> round(float(np.hypot(*loc.tip)), 12)                 # a^2/d = 1/0.5 (eq. 1)
    2.0
    >>> loc.sense                                            # clockwise
    -1
    """
    c = check_point(contact, "contact")
    f = check_point(force_dir, "force_dir")
    if not np.any(f):
        raise InputError("force_dir", "must be non-zero")
    sup = as_support(support, "support")
    if not np.any(c):
        raise InputError("contact", "the contact point must not be at the centre of mass")
    if isinstance(sup, Disk):
        return DiskLocus(c, f, sup)
    return PolygonLocus(c, f, sup)
