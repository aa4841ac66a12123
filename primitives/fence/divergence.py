"""Closed-form divergence test of a vertex phase's guaranteed push distance (paper section 4).

:func:`primitives.fence.alignment.fence_alignment` reports an infinite maximum push distance
for a vertex phase in two cases it decides before any quadrature:

* the rotation sense at first contact is not determined (the COR sketch of the friction
  interval holds CORs of both senses, or none): either neighbouring edge may end flush;
* a pure translation is a consistent motion for some collision angle β of the phase's range
  and some friction in its interval (:func:`primitives.fence.alignment.translation_betas`):
  the centre of rotation is at infinity there, the advance rate ``dx/dβ`` has a pole and its
  integral diverges (the module notes of :mod:`primitives.fence.alignment`, "Near a β where a
  translation is possible the rate grows like 1/(β − β*)").

:func:`phase_divergence` makes the same two decisions with the same formulas (the voting
theorem's sense, else the disk sketch's; ``translation_betas`` on the canonical β range), and
nothing else, so it never calls a phase infinite that the reference calls finite, and agrees
with it on every phase the reference calls infinite for these reasons (tested against
``fence_alignment`` on seeded phases in ``tests/primitives/test_fence_divergence.py``). A phase
whose quadrature does not converge is not predicted (that needs the integral).

A push from one start runs through a chain of vertex phases
(:meth:`primitives.fence.push_map.FencePushMap.chain_phases`); every phase after the first
starts at the flush orientation of the edge just passed, whatever the start, so a divergence
there holds for every start of the map's piece: :func:`chain_divergence` tests a chain,
``FencePushMap.piece_diverges`` every piece.

References
----------
Peshkin & Sanderson (1986), Part 2, section 4 (the advance rate, eq. 4 and figure 4-1).
M. T. Mason, "Mechanics and planning of manipulator pushing operations", IJRR 5(3), 1986 (voting theorem).
"""
from __future__ import annotations

import math

from ..mechanics.sketch.batch import unanimous_sense
from .alignment import _disk_sense, _intervals_meet, translation_betas
from .geometry import FenceGeometry, flush_edges

__all__ = ["phase_divergence", "chain_divergence"]


def phase_divergence(g: FenceGeometry, theta: float, alpha: float, mu: tuple[float, float],
                     contact_vertex: int) -> str | None:
    """Why the guaranteed maximum push distance of one vertex phase is infinite, or None.

    The decisions :func:`~primitives.fence.alignment.fence_alignment` (``need_min=False``) makes
    before its quadrature, with the same formulas: ``"sense"`` where the rotation sense at first
    contact is neither clockwise nor counter-clockwise (the voting theorem, else the disk sketch:
    :func:`primitives.mechanics.sketch.batch.unanimous_sense`), ``"translation"`` where a pure
    translation is possible for some β between first contact and alignment and some friction
    ``μ ∈ [mu[0], mu[1]]`` (:func:`~primitives.fence.alignment.translation_betas`, on the canonical
    clockwise problem), None otherwise (the distance is then the quadrature's: finite, or
    infinite only where it does not converge). An edge already flush towards the sense of
    rotation is None (distance 0).

    Parameters
    ----------
    g : FenceGeometry
        The part's hull about its CM.
    theta : float
        Orientation at first contact (fence frame, radians).
    alpha : float
        Fence angle α ∈ (0, π) (radians).
    mu : (float, float)
        Friction interval of the phase.
    contact_vertex : int
        Hull vertex touching the fence (it must touch it at ``theta``).

    Returns
    -------
    str or None

    Examples
    --------
    >>> import math
    >>> from primitives.fence.geometry import contact_index, fence_geometry
    >>> g = fence_geometry([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)])
    >>> a = math.pi / 2
    >>> phase_divergence(g, 0.3, a, (0.0, 0.2), int(contact_index(g, 0.3, a))) is None   # turns onto an edge
    True
    >>> a = math.radians(60)                 # at first contact the friction cone straddles the CM
    >>> phase_divergence(g, 0.0, a, (0.0, 0.2), int(contact_index(g, 0.0, a)))
    'sense'
    >>> phase_divergence(g, 0.0, a, (0.0, 0.0), int(contact_index(g, 0.0, a))) is None   # without friction
    True

    References
    ----------
    Peshkin & Sanderson (1986), Part 2, section 4.
    """
    k = int(contact_vertex)
    fe = flush_edges(g, float(theta), alpha, contact=k)
    beta0 = float(fe.beta)
    ct, st = math.cos(theta), math.sin(theta)
    hv = g.hull[k]
    c = (float(ct * hv[0] - st * hv[1]), float(st * hv[0] + ct * hv[1]))
    flush_cw, flush_ccw = float(fe.cw_rotation) <= 1e-12, float(fe.ccw_rotation) <= 1e-12
    sense = unanimous_sense(c, alpha, mu)
    if sense is None:
        sense = _disk_sense(c, alpha, mu, g.radius)
    if (sense == "cw" and flush_cw) or (sense == "ccw" and flush_ccw):
        return None
    if sense not in ("cw", "ccw"):
        return "sense"
    if sense == "ccw":
        alpha_c = math.pi - alpha
        b0, b1 = -beta0, -beta0 + float(fe.ccw_rotation)
    else:
        alpha_c = alpha
        b0, b1 = beta0, float(fe.cw_beta_final)
    nu = (math.atan(mu[0]), math.atan(mu[1]))
    if _intervals_meet(b0, b1, translation_betas(alpha_c, nu)):
        return "translation"
    return None


def chain_divergence(fmap, i: int, start: float, sense: int, first: bool = True) -> str | None:
    """The first diverging phase of piece ``i``'s longest chain in ``sense`` from ``start``, or None.

    Parameters
    ----------
    fmap : FencePushMap
    i : int
        Piece index.
    start : float
        Orientation at first contact (fence frame, radians; used by the first phase only).
    sense : int
        -1 clockwise, +1 counter-clockwise (:meth:`~primitives.fence.push_map.FencePushMap.chain_phases`).
    first : bool
        Test the first phase too (False: only the phases after it, which do not depend on ``start``).

    Returns
    -------
    str or None
        ``"phase <step>: <reason>"`` (reasons of :func:`phase_divergence`).

    Examples
    --------
    >>> import math
    >>> from primitives.fence.push_map import fence_push_map
    >>> m = fence_push_map([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], math.pi / 2, 0.0)
    >>> chain_divergence(m, 0, float(m.breakpoints[0]) + 0.1, -1) is None
    True
    """
    g = fmap.geometry
    memo = fmap._cache.setdefault("phase_div", {})   # later phases recur across pieces: one test each
    for step, vk, theta, mu in fmap.chain_phases(i, start, sense):
        if step == 0 and not first:
            continue
        key = (int(vk), float(theta), mu)
        why = memo.get(key, memo)
        if why is memo:
            why = memo[key] = phase_divergence(g, float(theta), fmap.fence_angle, mu, int(vk))
        if why is not None:
            return f"phase {step}: {why}"
    return None
