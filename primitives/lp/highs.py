"""The HiGHS backend of the LPs: one-shot solves and a reusable warm-started solver.

HiGHS is reached through its public Python bindings, ``highspy``. Without
them :func:`solve` falls back to :func:`scipy.optimize.linprog` (whose
``method="highs"`` is the same solver) and :func:`available` is False, so the
callers that need a warm-started solver use their dense formulations instead.

Examples
--------
>>> import numpy as np
>>> res = solve(np.array([1.0, 2.0]), np.array([[1.0, 1.0]]), np.array([1.0]))
>>> res.status, res.x.tolist()
(0, [1.0, 0.0])
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

__all__ = ["api", "available", "LPResult", "solve", "column_block", "shared_solver", "PRESOLVE"]


@cache
def api():
    """The ``highspy`` module, or None when it is not installed (imported on first use)."""
    try:
        import highspy
    except ImportError:  # pragma: no cover - highspy is a dependency
        return None
    return highspy


def available() -> bool:
    """True when HiGHS's own bindings can be used (warm starts, column generation)."""
    return api() is not None


@dataclass(frozen=True)
class LPResult:
    """Outcome of :func:`solve`.

    Attributes
    ----------
    status : int
        0 optimal, 2 infeasible, 3 unbounded, 4 other (the codes of :func:`scipy.optimize.linprog`).
    x : ndarray or None
        The optimal point (None unless optimal).
    message : str
        The solver's status text when ``status == 4``.
    """

    status: int
    x: np.ndarray | None
    message: str = ""


def solve(cost, A, b, free_last: bool = False) -> LPResult:
    """min ``cost . x`` s.t. ``A x = b``, ``x >= 0`` (the last variable free if ``free_last``)."""
    m, n = A.shape
    if available():
        try:
            return _solve_highs(cost, A, b, free_last)
        except Exception:  # pragma: no cover - binding mismatch: use scipy's interface
            pass
    bounds = [(0, None)] * (n - 1) + [(None, None) if free_last else (0, None)]
    from scipy.optimize import linprog  # 0.3 s of import, needed only here

    res = linprog(cost, A_eq=A, b_eq=b, bounds=bounds, method="highs")
    return LPResult(int(res.status) if res.status in (0, 2, 3) else 4, res.x, str(res.message))


def _solve_highs(cost, A, b, free_last):
    hs = api()
    m, n = A.shape
    h = hs.Highs()
    h.setOptionValue("output_flag", False)
    lp = hs.HighsLp()
    lp.num_col_ = n
    lp.num_row_ = m
    inf = hs.kHighsInf
    lp.col_cost_ = np.asarray(cost, dtype=float)
    lo = np.zeros(n)
    if free_last:
        lo[-1] = -inf
    lp.col_lower_ = lo
    lp.col_upper_ = np.full(n, inf)
    lp.row_lower_ = np.asarray(b, dtype=float)
    lp.row_upper_ = np.asarray(b, dtype=float)
    lp.a_matrix_.format_ = hs.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, m * n + 1, m, dtype=np.int32)
    lp.a_matrix_.index_ = np.tile(np.arange(m, dtype=np.int32), n)
    lp.a_matrix_.value_ = np.ascontiguousarray(A.T).reshape(-1)
    h.passModel(lp)
    h.run()
    st = h.getModelStatus()
    S = hs.HighsModelStatus
    if st == S.kUnboundedOrInfeasible:
        h.setOptionValue("presolve", "off")
        h.run()
        st = h.getModelStatus()
    if st == S.kOptimal:
        return LPResult(0, np.array(h.getSolution().col_value))
    if st == S.kInfeasible:
        return LPResult(2, None)
    if st == S.kUnbounded:
        return LPResult(3, None)
    return LPResult(4, None, h.modelStatusToString(st))


def column_block(A):
    """``(starts, indices, values)`` of the dense matrix ``A`` in HiGHS's column-wise format."""
    m, n = A.shape
    return (np.arange(0, m * n, m, dtype=np.int32), np.tile(np.arange(m, dtype=np.int32), n),
            np.ascontiguousarray(A.T).reshape(-1))


_SOLVER = None

PRESOLVE = "off"
"""Presolve setting of :func:`shared_solver`: its tiny LPs are re-solved warm after adding
columns, where presolve only costs time."""


def shared_solver():
    """One reusable HiGHS instance (its options set once; each solve passes a new model).

    Not thread-safe: use processes for parallel work (as pytest-xdist does)."""
    global _SOLVER
    if _SOLVER is None:
        h = api().Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("dual_feasibility_tolerance", 1e-9)
        h.setOptionValue("primal_feasibility_tolerance", 1e-9)
        _SOLVER = h
    h = _SOLVER
    h.setOptionValue("presolve", PRESOLVE)
    return h
