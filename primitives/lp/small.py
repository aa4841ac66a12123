"""A small simplex for the five-row force-interval LPs of :mod:`primitives.mechanics.locus.membership`.

The LP of one end of the force interval at a COR ``r`` (sense ``s``) is

    max  which * b   s.t.  sum_j x_j a_j - b e2w = e1w,   x >= 0,  b free,

with five rows (centroid x, y, force x, y, moment about the CM), a pool of
boundary columns ``a_j = (w_j; v_j; w_j x v_j)`` and, when ``r`` is inside
the support, COR-mass columns ``(r; u; r x u)`` for any ``|u| <= 1``
(:mod:`primitives.mechanics.locus.membership`, module docstring). With five rows a revised
simplex with the explicit 5 x 5 basis inverse prices the whole pool (about a
thousand columns) with one 5 x N product per pivot, far cheaper than a round
of column generation through a general LP solver's Python bindings; the
previous nearby solution's basis makes a warm start.

* Boundary columns: the whole pool is priced at every pivot (Dantzig's rule,
  Harris' two-pass ratio test, the inverse refactorised every 16 pivots).
* COR-mass friction: a 64-gon of unit directions is in the pool, and the
  exact best direction over the unit disk (the reduced cost is linear in
  ``u``) is added with a fan of directions around it, in rounds: when no
  column of the pool prices out (as :func:`primitives.mechanics.locus.force_interval.interval_end_cg`).
* Two phases (artificial variables, then the objective). A warm basis from
  the previous nearby solve skips phase 1: used directly when primal
  feasible, else repaired by a few dual simplex pivots, else discarded.
* The tail of the friction cutting planes converges linearly; the objective
  phase stops when three pivots (one of them a generated column) gained less
  than ``_STALL_REL`` relative in ``b`` -- the rule of the column
  generation's ``_CG_STALL``.
* With a direction ``dr`` the derivative of the end along it comes from the
  optimal duals (envelope theorem), for Newton steps of the callers.

Soundness
---------
The result is used only through its primal solution: every returned end
``b`` comes with loads ``x >= 0`` recomputed from the basis columns and
re-checked against the equalities (residual <= ``_RES_TOL`` relative); an
unbounded end (the open limit ``mid +- pi/2``) is returned only with a
verified ray (``A d = 0``, ``d >= 0``). Any failure (singular basis,
iteration limit, residual, unverified ray) raises :class:`SmallLPFailure`
so that the caller falls back to the column-generation LP. A premature
"optimal" (a tolerance, the stall rule, a degenerate stall) returns a
smaller ``which * b``, i.e. a *narrower* force interval: the error stays
inward, like the discretisation. Tested against the column generation and
against independent certificates in ``tests/primitives/test_lp_small.py``.

Compiled port
-------------
:func:`interval` runs :class:`primitives.compiled.Tableau`, a Cython port of
:class:`_Tableau` on the same columns (:func:`assemble`) and the same driver
(:func:`drive`), when the extension is built (about 0.3 ms a solve instead of
1.5-2 ms); :class:`_Tableau` stays the reference and the fallback. The tests
run every check on both and compare them.
"""
from __future__ import annotations

import os

from .columns import SmallLPFailure, drive
from .tableau import Tableau

try:  # the compiled port of the reference Tableau (setup.py); SENSORLESS_NO_EXT=1 at run time ignores it
    if os.environ.get("SENSORLESS_NO_EXT"):
        raise ImportError("SENSORLESS_NO_EXT is set")
    from . import _tableau as compiled
except ImportError:  # pragma: no cover - the extension is not built
    compiled = None

__all__ = ["SmallLPFailure", "interval", "interval_end", "interval_reference", "compiled"]


def interval_end(c, r, s, which, w, inside, warm=None, dr=None, edges=None) -> tuple[float | None, dict]:
    """One end of the force interval at ``r`` over the boundary pool ``w`` (dense simplex).

    Parameters
    ----------
    c, r : (2,) ndarray
        Contact and COR (CM frame).
    s : {+1, -1}
        Rotation sense.
    which : {-1, +1}
        Minimise (-1) or maximise (+1) ``b`` with ``f = e1 + b e2``.
    w : (M, 2) ndarray
        Boundary samples (never at ``r``).
    inside : bool
        Whether ``r`` lies in the support (COR-mass columns allowed).
    warm : dict, optional
        ``{"w": (k, 2) points, "u": (j, 2) friction vectors, "neg": bool}`` of a
        previous solve: their columns are added and tried as the initial basis.
    dr : (2,) array_like, optional
        A direction of motion of ``r``: ``info["deriv"]`` is then the derivative
        of the value along it (envelope theorem; absent when unbounded).
    edges : (n, 2) array_like, optional
        The support polygon's vertices: its boundary is priced exactly along the edges
        (:func:`primitives.lp.columns.price_edges`), so ``w`` needs only a few points.

    Returns
    -------
    (value, info)
        ``value``: ``atan(b*)``, ``which * pi/2`` when unbounded (the open end),
        None when infeasible. ``info``: ``{"w", "u", "neg", "b", "pivots"}``
        with the support of the solution (for the next warm start).

    Raises
    ------
    SmallLPFailure
        Iteration limit or a residual above tolerance.
    """
    vals, infos = interval(c, r, s, w, inside, (which,), warm, dr, edges)
    return vals[which], infos[which]




def interval(c, r, s, w, inside, sides=(-1, 1), warm=None, dr=None, edges=None):
    """Ends of the force interval at ``r`` (see :func:`interval_end`), phase 1 shared.

    ``warm``: one info dict (used for the first side) or a dict ``{side: info}``
    of a previous nearby solve. Returns ``(values, infos)``, dicts keyed by the
    side; when the LP is infeasible every value is None. Each side after the
    first starts from its own warm basis when that is primal feasible, else
    from the previous side's optimal basis. With ``dr`` (a direction of motion
    of ``r``) each info also has ``"deriv"``, the derivative of the returned
    ``atan(b)`` along ``dr`` (envelope theorem, the basis held; absent when unbounded).

    Runs :class:`primitives.compiled.Tableau` (the compiled port of :class:`_Tableau`,
    5 x 5 inverses by Gauss-Jordan instead of LAPACK) when it is built, else
    :func:`interval_reference`; both verify every primal solution the same way.
    """
    if compiled is not None:
        try:
            return drive(compiled.Tableau, c, r, int(s), w, bool(inside), sides, warm, dr, edges)
        except compiled.LPFailure as exc:
            raise SmallLPFailure(str(exc)) from None
    return interval_reference(c, r, s, w, inside, sides, warm, dr, edges)


def interval_reference(c, r, s, w, inside, sides=(-1, 1), warm=None, dr=None, edges=None):
    """:func:`interval` on :class:`_Tableau` (the reference implementation)."""
    return drive(Tableau, c, r, s, w, inside, sides, warm, dr, edges)


