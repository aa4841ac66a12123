"""Embedded Gauss-Kronrod rules and an adaptive quadrature of smooth integrands.

``RULES[15]`` is the G7-K15 pair and ``RULES[7]`` the G3-K7 pair, each as
``(nodes, weights, gauss_index, gauss_weights)`` on [-1, 1] with the Gauss
nodes a subset of the Kronrod nodes, so ``|K - G|`` estimates the error of a
piece at no extra cost. :func:`quad_smooth` is a plain adaptive bisection with
them (the fence bound drives its own, event-aware subdivision).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["RULES", "quad_smooth"]


_XGK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                 0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                 0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                 0.207784955007898467600689403773245, 0.0])

_WGK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                 0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                 0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                 0.204432940075298892414161999234649, 0.209482141084727828012999174891714])

_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])

_X15 = np.concatenate([-_XGK[:-1], _XGK[::-1]])           # 15 nodes, ascending

_W15 = np.concatenate([_WGK[:-1], _WGK[::-1]])

_G7_IDX = np.array([1, 3, 5, 7, 9, 11, 13])                 # Gauss nodes inside the Kronrod set

_W7 = np.concatenate([_WG[:-1], _WG[::-1]])

# the G3-K7 pair (Kronrod 1965: exact to degree 11 and 5), for integrands whose nodes are costly
_X7 = np.array([-0.960491268708020283423507092629080, -0.774596669241483377035853079956480,
                -0.434243749346802558002071502844628, 0.0, 0.434243749346802558002071502844628,
                0.774596669241483377035853079956480, 0.960491268708020283423507092629080])

_W7K = np.array([0.104656226026467265193823857192073, 0.268488089868333440728569280666710,
                 0.401397414775962222905051818618432, 0.450916538658474142345110087045571,
                 0.401397414775962222905051818618432, 0.268488089868333440728569280666710,
                 0.104656226026467265193823857192073])

_G3_IDX = np.array([1, 3, 5])

_W3 = np.array([5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0])

RULES = {15: (_X15, _W15, _G7_IDX, _W7), 7: (_X7, _W7K, _G3_IDX, _W3)}


def quad_smooth(fn, b0: float, b1: float, epsabs: float = 1e-13, epsrel: float = 1e-11,
                 max_pieces: int = 200) -> float:
    """Adaptive G7-K15 of a vectorised smooth ``fn`` over [b0, b1] (the paper's correction integrals).

    Bisects the piece with the largest |K15 - G7| until the summed estimate is below
    ``max(epsabs, epsrel * |total|)`` or ``max_pieces`` pieces are in use. Only for the
    paper's comparison numbers (eqs. 13-15), which are not guarantees.
    """
    def piece(a, b):
        h = 0.5 * (b - a)
        y = np.asarray(fn(0.5 * (a + b) + h * _X15), dtype=float)
        k = h * float(_W15 @ y)
        return [abs(k - h * float(_W7 @ y[_G7_IDX])), a, b, k]

    pieces = [piece(b0, b1)]
    while len(pieces) < max_pieces:
        tot = sum(p[3] for p in pieces)
        err = sum(p[0] for p in pieces)
        if not math.isfinite(tot) or err <= max(epsabs, epsrel * abs(tot)):
            break
        pieces.sort(key=lambda p: p[0])
        _, a, b, _ = pieces.pop()
        m = 0.5 * (a + b)
        pieces += [piece(a, m), piece(m, b)]
    return float(sum(p[3] for p in pieces))
