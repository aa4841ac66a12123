"""Results shared by the COR sketches of a disk and of a polygonal support region."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...contract import ErrorDirection

__all__ = ["SketchExtreme"]


@dataclass(frozen=True)
class SketchExtreme:
    """Extreme of a function over the COR sketch.

    Attributes
    ----------
    value : float
        The extreme value (``+-inf`` when the sketch is unbounded in that direction).
    point : (2,) ndarray
        A possible COR attaining ``value`` (inf-valued for a COR at infinity).
    mode : str
        ``"stick"``, ``"slip_up"``, ``"slip_down"`` or ``"translation"``.
    error : float
        Estimated numerical error of ``value``: the true extreme lies within
        ``error`` of ``value``, on the side given by ``direction``.
    direction : ErrorDirection
        ``UNKNOWN`` for refined samples of a general function (the reported
        value is attained by a possible COR, so a maximum can only be
        *under*-reported, by at most ``error`` as estimated); ``EXACT`` for
        closed-form linear extremes on the sticking locus.
    """

    value: float
    point: np.ndarray
    mode: str
    error: float = 0.0
    direction: ErrorDirection = ErrorDirection.UNKNOWN

    @property
    def bound(self) -> float:
        """``value`` padded by ``error`` in the safe direction for a maximum (use ``-(-f).bound`` for minima)."""
        return self.value + self.error
