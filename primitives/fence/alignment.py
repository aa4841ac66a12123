"""Guaranteed fence-alignment distance for one corner contact (paper section 4).

A straight fence whose front edge makes angle α with its line of motion (+x)
advances into a polygonal part and touches one of its corners. The part
turns about the contact until the adjacent (convex-hull) edge on the side of
rotation lies flush against the fence. :func:`fence_alignment` computes how
far the fence must advance before alignment is certain, for **every** support
distribution and **every** pusher-part friction μ in ``[mu_min, mu_max]``.

Frames and the canonical (clockwise) problem
--------------------------------------------
The sketch frame is the paper's: the CM is the origin and the fence moves
along +x. The part's polygon (own frame) is moved so the CM is the origin and
rotated counter-clockwise by ``orientation``. If the COR sketch at first
contact says the part turns counter-clockwise, the whole problem is mirrored
about the x axis (y → −y, α → π − α), which maps it onto the clockwise
problem without changing any push distance. In the clockwise problem the
contact is ``c = |c|·(−cos β, sin β)`` (β is the angle between the line of
motion and the line from the contact to the CM, figure 4-1), a clockwise
rotation by dθ increases β by exactly dθ, and the part is aligned when the
edge leaving the contact downwards along the fence, at angle ψ, has turned to
the fence direction α − π: ``β_final = β_initial + ((ψ − α + π) mod 2π)``.

Kinematics (derivation of the advance rate)
-------------------------------------------
A fence constrains only the **normal** velocity of the contact. The fence
line moving by dx along +x moves by ``dx·sin α`` along its unit normal
``n = (sin α, −cos α)`` (pointing into the part). A rotation dθ (ccw
positive) about the COR ``r`` moves the contact by ``dθ·perp(c − r)``, and
``n·perp(v) = −α̂·v`` with ``α̂ = (cos α, sin α)``. Keeping the corner on the
fence therefore needs ``dx·sin α = −dθ·α̂·(c − r)``, i.e. ::

    dx = −dθ·((c − r)·α̂)/sin α,      and for dθ = −dβ (clockwise)
    dx/dβ = ((c − r)·α̂)/sin α.                              (rate)

Sign check: with the COR below the contact (the usual case) and α = 90° the
rate is ``c_y − r_y > 0``. The paper's eq. 4, ``dx = y dβ`` with ``y`` the
distance from the line of motion (the horizontal through ``c``) to the COR,
is the same expression **only** when ``r`` is on the sticking line
(``r_x = c_x``: then ``(c − r)·α̂ = (c_y − r_y) sin α``) or when α = 90°.
For slipping CORs on a slanted fence eq. 4 is inexact; the exact bounds below
use (rate). The rate is linear in ``r``, so its extremes over the COR sketch
are :meth:`CORSketch.extreme_linear` with ``w = α̂``.

Results
-------
See :class:`AlignmentBound`. The guarantee is ``exact_max`` (disk support of
radius ``a`` = the part's circumradius about the CM), or ``footprint_max``
(the part's own footprint as support region) when ``support="footprint"``.
The paper's tip-line approximation (eqs. 5-10) and its corrected bound
(eqs. 11-15) are reported beside it, with their signed error.

Findings recorded by the tests (``tests/primitives/test_fence_alignment.py``)
------------------------------------------------------------------
* Kinematics: the normal-velocity rate agrees with a finite rotation of the
  contact (to 1e-4) and with eq. 4 exactly on the sticking line and for
  α = 90°; for slipping CORs on slanted fences eq. 4 is off (e.g. 2×1
  rectangle, 60° fence, β = 45°, μ = 0: the slowest COR advances 5.3 per
  radian, eq. 4 would say 4.5).
* Eq. 5's inequality is reversed as printed (for β < 90°): the tip of
  {COR}_{α±ν} lies on the CM side of the sticking line when the left side is
  **greater** than the right side. Eq. 6's roots are right: they match the
  β where the exact tip (``cor_locus(...).tip``) crosses the sticking line
  to 1e-8 rad.
* Eq. 6 marks where a tip crosses the sticking line, not where the COR
  maximising the advance rate changes; the exact bound integrates the
  pointwise maximum and splits its quadrature where the extremal part of the
  sketch changes (found from the sketch, not from eq. 6). Figure 4-1's
  setting (1×√3 rectangle, α = 70°, β 45° → 80°, μ ∈ [0, 0.25]): eq. 6 with
  c = a = 1 has no root in the range, yet the slowest COR leaves the
  sticking locus for the down-slipping locus at β = 69.24° (the paper quotes
  a transition at 69.4°); with μ = 0.25 known it stays on the sticking
  locus past 71°. Exact max 1.4609 (interval), 1.4522 (μ = 0.25); eqs.
  8 + 10: 1.4119 (−3.4 %), eqs. 11-15: 1.4703.
* Not monotone in μ: the notes' 2×1 rectangle on a 60° fence, β 45° → 56.6°,
  gives ``exact_max`` = 0.757·a at μ = 0 but 0.535·a at μ = 0.25; the bound
  over [0, 0.25] is 0.757·a (the paper's eqs. at μ = 0.25: 0.523·a).
* Eqs. 8 + 10 are not bounds. On the test grid (known μ = 0.3; rectangles,
  square, triangle, 7-gon; α = 60°, 90°, 115°) they are **below** the exact
  maximum in every case, by 0.2 % to 24 %: under 0.5 % for α = 90°, 1.4-5 %
  for slanted fences with β in 25°-100°, and 11-24 % on slanted fences when
  the push starts with the contact nearly level with the CM (β_initial
  between −8° and 3°), outside the paper's figures. The notes' "2-11 %" is
  confirmed for the paper's kind of configuration only.
* Eqs. 11-15 (with eq. 12's ``s = a⁴/r³``, the largest of the three
  curvature forms; eq. 2 as printed and the measured ``a⁴/(2r³)`` are
  smaller, so they add even less) are not bounds either: from −24 % to
  +1.8 % of the exact maximum on the same grid.

  ====================  =========  ==========  =========  ==========
  case (μ = 0.3)        β range    exact_max   eqs. 8+10  eqs. 11-15
  ====================  =========  ==========  =========  ==========
  2×1, θ=−0.32, 60°     45°-57°    0.5986      −2.3 %     +1.0 %
  2×1, θ=−0.32, 90°     8°-27°     2.6913      −0.3 %     −0.1 %
  2×1, θ=−0.32, 115°    −8°-38°    7.3312      −11.3 %    −11.3 %
  3×1, θ=2.0, 60°       47°-102°   3.4349      −4.8 %     −2.0 %
  triangle, θ=2.4, 60°  63°-98°    1.5926      −5.2 %     −2.9 %
  7-gon, θ=0.4, 60°     −3°-20°    1.9583      −24.1 %    −24.1 %
  7-gon, θ=0.4, 115°    3°-27°     1.9737      −17.3 %    −17.3 %
  ====================  =========  ==========  =========  ==========

* Independent check: quasi-static simulations (``simulator.quasistatic``)
  of concrete worlds — random supports inside the part and antipodal pairs
  on the circumscribed rim — never exceed ``exact_max`` nor undercut
  ``exact_min``; the rim pairs come within 0.1-5 % of ``exact_max``.
* The interval sketch's own extreme can miss an end of the slipping sweep
  (witness: 7-gon, θ = 2.0, α = 75°, μ ∈ [0.1, 0.4], β ≈ 14°-18°: 14.3 vs
  17.6). The single-sketch integrand therefore also takes the extremes of the
  sketches at μ_min and μ_max (the interval's sketch is the union of those
  over the interval). The batched integrand used for the disk support
  (:mod:`primitives.mechanics.sketch.batch`) refines both ends of the interval itself,
  besides the best interior ν's.

Evaluation
----------
For the disk support all nodes of a quadrature piece are evaluated in one
vectorised pass (:func:`primitives.mechanics.sketch.batch.linear_extremes`), a narrow piece
cut at a change of part (at most an eighth of its parent) by G3-K7 instead of G7-K15, and a
change of part is located by batches of nodes around the branch gap's secant root, then by
multisection where the gap is far from linear (:meth:`_Integrand._kink_batched`); sketches
with a consistent translation, and the footprint support, go one at a time
through :class:`primitives.mechanics.sketch.disk.CORSketch` / the polygon sketch.
Next to a translation the footprint's extremal CORs go to infinity and its
tracker cannot follow them: the head of the range there is the disk
support's integral (:func:`_pole_head`; the disk's sketch contains the
footprint's), the rest the footprint's. The sense
at first contact comes from the friction cone when it decides it
(:func:`primitives.mechanics.sketch.batch.unanimous_sense`).

Numerical error and its direction
---------------------------------
``exact_max`` = K15 quadrature + the summed |K15 − G7| estimate + the
integrated error the sketch states for each extreme (its extreme is attained
by a possible COR, so it can only be under-reported, by at most that
error). ``exact_min`` is padded downwards the same way. The quadrature
refines until its estimate is below ``rtol`` or below the sketch's stated
error, whichever is larger. Near a β where a translation is possible the
rate grows like 1/(β − β*); the quadrature then runs in ``log(β − β*)``.
Where a part of the sketch appears or vanishes the extremal rate can jump;
the bracket left around the change (1/8⁶ of a node spacing) is charged to
the error as |jump| times its width.
"""
from __future__ import annotations

import bisect
import functools
import math
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon

from ..contract import Bound, ErrorDirection, Guarantee
from ..errors import InputError
from ..geometry import Disk, check_finite, check_mu
from ..mechanics.sketch.batch import PARTS, linear_extremes, unanimous_sense
from ..mechanics.sketch.factory import cor_sketch
from ..mechanics.sketch.footprint import FootprintSketch, TrackFailure
from ..numerics.parallel import fork_map
from ..numerics.quadrature import RULES
from .geometry import fence_geometry, flush_edges
from .paper import paper_distance, paper_rate, transition_betas

__all__ = [
    "AlignmentBound",
    "fence_alignment",
    "advance_rate",
    "advance_rate_eq4",
    "translation_betas",
    "rate_profile",
]

_TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------- kinematics
def advance_rate(contact, cor, edge_angle):
    """Fence advance per unit clockwise rotation, dx/dβ, for any COR (vectorised).

    ``dx/dβ = ((c − r)·α̂)/sin α`` with ``α̂ = (cos α, sin α)`` — derived in
    the module docstring from the fence's normal-velocity constraint. It
    equals eq. 4 (``dx = y dβ``) only for CORs on the sticking line
    ``r_x = c_x`` or for α = 90°.

    Parameters
    ----------
    contact : (2,) array_like
        Contact ``c`` relative to the CM (sketch frame).
    cor : (..., 2) array_like
        Centre(s) of rotation ``r``.
    edge_angle : float
        Fence angle α in (0, π).

    Returns
    -------
    ndarray
        The advance rate, shape ``cor.shape[:-1]``.

    Example
    -------
    >>> float(advance_rate((-0.5, 0.5), (-0.5, -2.0), math.pi / 3))  # on the sticking line
    2.5
    """
    c = np.asarray(contact, dtype=float)
    r = np.asarray(cor, dtype=float)
    ah = np.array([math.cos(edge_angle), math.sin(edge_angle)])
    return ((c - r) @ ah) / math.sin(edge_angle)


def advance_rate_eq4(contact, cor):
    """The paper's eq. 4 rate ``dx/dβ = y``: distance from the line of motion to the COR."""
    c = np.asarray(contact, dtype=float)
    r = np.asarray(cor, dtype=float)
    return c[..., 1] - r[..., 1]


def translation_betas(edge_angle: float, nu: tuple[float, float]):
    """Collision angles β at which a pure translation is a consistent motion (clockwise problem).

    A pure translation needs the pusher force through the CM (the table's
    friction on a translating part acts through its CM), i.e. along
    ``−c = |c|(cos β, −sin β)``. Writing that force as
    ``n cos δ + α̂ sin δ`` gives ``δ = π/2 − α − β``. The fence's normal
    constraint fixes the translation speed and leaves the tangential relative
    velocity ``−dx·cos(α + δ)/cos δ = −dx·sin β/cos δ``. Coulomb friction at
    the contact then allows the translation iff the force is the cone edge
    opposing that sliding for some ν in the interval (``δ = +ν`` when
    ``sin β > 0``, ``δ = −ν`` when ``sin β < 0``), or the sliding vanishes
    (β = 0) with the force inside the widest cone.

    Parameters
    ----------
    edge_angle : float
        α.
    nu : (float, float)
        Friction-angle interval (eq. 3).

    Returns
    -------
    list of (float, float)
        Closed β intervals (radians, within (−π, π]); degenerate ones are points.
    """
    a = edge_angle
    lo, hi = nu
    out = []
    # sin β > 0: δ = π/2 − α − β ∈ [ν_lo, ν_hi]
    b0, b1 = math.pi / 2 - a - hi, math.pi / 2 - a - lo
    b0, b1 = max(b0, 0.0), min(b1, math.pi)
    if b0 <= b1:
        out.append((b0, b1))
    # sin β < 0: δ ∈ [−ν_hi, −ν_lo]
    b0, b1 = math.pi / 2 - a + lo, math.pi / 2 - a + hi
    b0, b1 = max(b0, -math.pi), min(b1, 0.0)
    if b0 <= b1:
        out.append((b0, b1))
    if abs(math.pi / 2 - a) <= hi:
        out.append((0.0, 0.0))
    return out


def _intervals_meet(b_lo: float, b_hi: float, intervals, tol: float = 1e-12) -> bool:
    """Does [b_lo, b_hi] meet one of the β intervals (mod 2π)? Within ``tol`` counts as meeting.

    β from a vertex's coordinates and a band edge from the angles differ by rounding where they
    coincide in exact arithmetic (a start exactly at the edge of a translation band, whose bound
    is infinite); the tolerance errs towards "translation possible", the safe side.
    """
    for t0, t1 in intervals:
        for k in (-1, 0, 1, 2):
            s0, s1 = t0 + k * _TWO_PI, t1 + k * _TWO_PI
            if s0 <= b_hi + tol and s1 >= b_lo - tol:
                return True
    return False


# --------------------------------------------------------------------------- geometry
def _check_alpha(edge_angle) -> float:
    alpha = check_finite(edge_angle, "fence_angle")
    if not (0.0 < alpha < math.pi):
        raise InputError("fence_angle", f"must lie in (0, π) radians, got {alpha}")
    return alpha


# --------------------------------------------------------------------------- the paper's formulas (section 4)


# --------------------------------------------------------------------------- adaptive Gauss-Kronrod


@dataclass(frozen=True)
class _Quad:
    values: tuple[float, ...]     # one integral per integrand component
    errors: tuple[float, ...]     # Gauss-Kronrod error estimate |K15 − G7| summed over pieces
    n_eval: int
    converged: bool
    samples: tuple[tuple[float, tuple[float, ...]], ...]   # (β, f(β)) at every node (for plots/tests)


# --------------------------------------------------------------------------- the sketch-based integrands
def _sketch(contact, alpha, mu, support):
    return cor_sketch(contact, alpha, mu, support)


def _ext_value(ext) -> tuple[float, float]:
    v = float(ext.value if hasattr(ext, "value") else ext[0])
    err = float(getattr(ext, "error", 0.0) or 0.0)
    return v, err


_SLIP_MODES = ("slip_up", "slip_down")


class _Integrand:
    """dx/dβ extremes over the COR sketch along the clockwise problem, one sketch per β.

    ``__call__(β)`` gives ``(max rate, min rate, error of max, error of min)``
    from :meth:`CORSketch.extreme_linear` and records which part of the sketch
    (``stick``, ``slip_up``, ``slip_down``) attains each. :meth:`branch` gives
    the extreme over one part only, so that a change of the extremal part (a
    kink of the integrand) can be located by root finding on the difference
    of two smooth branches. Where a part appears or vanishes the rate can jump;
    the bracket left around such a change is charged to the error (``jump_pad``).

    With a disk support (``disk_radius``) :meth:`many` evaluates all the nodes
    of a quadrature piece in one pass of :func:`primitives.mechanics.sketch.batch.linear_extremes`,
    whose rows carry every part's extremes (so branches cost nothing more); a
    sketch it does not handle (a consistent translation) goes through the
    single-sketch path above.
    """

    def __init__(self, cnorm, alpha, mu, support_fn, disk_radius: float | None = None, workers: int = 1):
        self.cnorm, self.alpha, self.mu = cnorm, alpha, mu
        self.workers = int(workers)         # processes for the nodes of a piece (non-disk supports)
        self._rows = {}                     # β -> row of the nodes evaluated by the workers
        self.support_fn = support_fn
        self.disk_radius = disk_radius      # a disk support of this radius at every β: batched sketches
        # where a part of the sketch appears or vanishes the extremal rate can jump: the bracket
        # [x0, x1] of such a change contributes at most |jump| (x1 - x0) of error to each integral
        self.jump_pad = [0.0, 0.0]
        self._batch = {}                    # β -> (SketchBatchExtremes, row) for the batched nodes
        self._batch_rows = {}               # β -> (rates, flag, modes) of the batched nodes (:meth:`_rows_of`)
        self.ah = np.array([math.cos(alpha), math.sin(alpha)])
        self.sa = math.sin(alpha)
        self.flags = set()
        self.ext_err = 0.0
        self.count = 0
        self.modes = {}
        self._cache = {}

    winner_bisections = 12
    """Bisections on the winning part where the branch gap gives no root (the bracket left is charged)."""
    kink_rounds = 4
    """Batches of the batched kink search (:meth:`_kink_batched`): the first around the secant root, the
    others multisections of the bracket left, until it is a quarter of the first stencil's spacing."""

    def contact(self, beta):
        return np.array([-self.cnorm * math.cos(beta), self.cnorm * math.sin(beta)])

    def sketch(self, beta, src: str = "int"):
        """The sketch at β over the friction interval (``src="int"``) or at one of its ends ("lo", "hi")."""
        key = (beta, src)
        sk = self._cache.get(key)
        if sk is None:
            if len(self._cache) > 512:
                self._cache.clear()
            mu = self.mu if src == "int" else ((self.mu[0],) * 2 if src == "lo" else (self.mu[1],) * 2)
            sk = _sketch(self.contact(beta), self.alpha, mu, self.support_fn(beta))
            self.count += 1
            self._cache[key] = sk
        return sk

    @property
    def sources(self):
        return ("int",) if self.mu[0] == self.mu[1] else ("int", "lo", "hi")

    def many(self, betas):
        """Rows of :meth:`__call__` at several β, the disk sketches of the batch evaluated together.

        With a disk support (``disk_radius``) the linear extremes of all the sketches come from
        :func:`primitives.mechanics.sketch.batch.linear_extremes` at once; a sketch that method does not
        handle (a force line of the cone through the CM) is evaluated alone.
        """
        betas = [float(b) for b in betas]
        if self.disk_radius is None:
            need = [b for b in dict.fromkeys(betas) if b not in self.modes]
            if self.workers > 1 and len(need) > 1:
                for b, (row, modes, flags, ext_err, count) in zip(need, fork_map(self._node, need, self.workers)):
                    self._rows[b] = row
                    self.modes[b] = modes
                    self.flags |= flags
                    self.ext_err = max(self.ext_err, ext_err)
                    self.count += count
            return [self._rows[b] if b in self._rows else self(b) for b in betas]
        need = [b for b in dict.fromkeys(betas) if b not in self._batch and b not in self.modes]
        if need:
            C = np.array([self.contact(b) for b in need])
            ext = linear_extremes(C, self.alpha, self.mu, self.disk_radius, self.ah)
            rows = self._rows_of(ext, C @ self.ah)
            for i, b in enumerate(need):
                if ext.ok[i]:
                    self._batch[b] = (ext, i)
                    self._batch_rows[b] = rows[i]
                    self.count += 1
        rows = []
        for b in betas:
            if b in self._batch:
                rows.append(self._batch_row(b))
            else:
                rows.append(self(b))
        return rows

    def _node(self, beta):
        """One node evaluated for :func:`primitives.numerics.parallel.fork_map`: its row and what it recorded."""
        flags0, count0, err0 = set(self.flags), self.count, self.ext_err
        self.ext_err = 0.0
        row = self(beta)
        out = (row, self.modes[beta], self.flags - flags0, self.ext_err, self.count - count0)
        self.ext_err = max(err0, self.ext_err)
        return out

    def _rows_of(self, ext, ca):
        """What :meth:`_batch_row` reports for each sketch of a batch (``ca``: the contacts' ``c · α̂``), in one
        pass over the batch: ``(row, flag, modes)`` with the rates ``(max, min, error of max, error of min)``,
        the flag to record (or None) and the extremal parts."""
        with np.errstate(invalid="ignore"):
            jmax, jmin = np.argmin(ext.vmin, axis=1), np.argmax(ext.vmax, axis=1)
        r = np.arange(len(jmax))
        lo, hi = ext.vmin[r, jmax], ext.vmax[r, jmin]
        rmax, rmin = ((ca - lo) / self.sa).tolist(), ((ca - hi) / self.sa).tolist()
        emax, emin = (ext.emin[r, jmax] / self.sa).tolist(), (ext.emax[r, jmin] / self.sa).tolist()
        fin = (np.isfinite(lo) & np.isfinite(hi)).tolist()
        out = []
        for i, (sense, f) in enumerate(zip(ext.rotation_sense.tolist(), fin)):
            if sense != "cw" or not f:
                out.append(((math.inf, 0.0, 0.0, 0.0), f"sense:{sense if sense != 'cw' else 'none'}",
                            ("none", "none")))
            else:
                out.append(((rmax[i], rmin[i], emax[i], emin[i]), None,
                            (PARTS[jmax[i]] + "|int", PARTS[jmin[i]] + "|int")))
        return out

    def _batch_row(self, beta):
        row, flag, modes = self._batch_rows[beta]
        self.modes[beta] = modes
        if flag is not None:
            self.flags.add(flag)
        else:
            self.ext_err = max(self.ext_err, row[2], row[3])
        return row

    def __call__(self, beta):
        if beta in self._batch:
            return self._batch_row(beta)
        sk = self.sketch(beta)
        c = self.contact(beta)
        rmax, rmin, err, flag, modes = _rates_from_sketch(sk, c, self.alpha)
        if flag:
            self.flags.add(flag)
        emax, emin = err
        mmax, mmin = modes[0] + "|int", modes[1] + "|int"
        if not flag and len(self.sources) > 1:
            # The sketch of an interval is the union of the sketches over it, so its extremes are at
            # least those of the sketches at the interval's ends: take those too (a safeguard against an
            # interval extreme that misses an end of the ν sweep).
            for src in self.sources[1:]:
                sk_e = self.sketch(beta, src)
                if getattr(sk_e, "accepts_slip_beyond", False):
                    # only slipping CORs beating the interval's extremes matter (its sticking part
                    # contains the end's): the polygon sketch skips the rest
                    ca = float(c @ self.ah)
                    e_lo = sk_e.extreme_linear(self.ah, maximize=False, slip_beyond=ca - rmax * self.sa)
                    e_hi = sk_e.extreme_linear(self.ah, maximize=True, slip_beyond=ca - rmin * self.sa)
                else:
                    e_lo = sk_e.extreme_linear(self.ah, maximize=False)
                    e_hi = sk_e.extreme_linear(self.ah, maximize=True)
                v_lo, err_lo = _ext_value(e_lo)
                v_hi, err_hi = _ext_value(e_hi)
                r1 = (float(c @ self.ah) - v_lo) / self.sa
                r2 = (float(c @ self.ah) - v_hi) / self.sa
                # only the slipping loci can be missed (the interval's sticking locus contains the ends')
                tie = 1e-9 * max(1.0, abs(rmax), abs(rmin))
                if e_lo.mode in _SLIP_MODES and r1 > rmax + tie:
                    rmax, emax, mmax = r1, err_lo / self.sa, f"{e_lo.mode}|{src}"
                if e_hi.mode in _SLIP_MODES and r2 < rmin - tie:
                    rmin, emin, mmin = r2, err_hi / self.sa, f"{e_hi.mode}|{src}"
        self.ext_err = max(self.ext_err, emax, emin)
        self.modes[beta] = (mmax, mmin)
        return (rmax, rmin, emax, emin)

    def branch(self, beta, mode: str, which: int) -> float:
        """Max (``which=0``) or min (``which=1``) advance rate over one part of one sketch (±inf if empty).

        ``mode`` is ``"<part>|<source>"`` with part ``stick``/``slip_up``/``slip_down`` and source
        ``int`` (the interval's sketch) or ``lo``/``hi`` (the sketch at that end of the interval).
        """
        part, _, src = mode.partition("|")
        if self.disk_radius is not None and (src or "int") == "int":
            self.many([beta])
            if beta in self._batch:
                if part not in PARTS:
                    return math.nan
                ext, i = self._batch[beta]
                j = PARTS.index(part)
                v = float(ext.vmin[i, j] if which == 0 else ext.vmax[i, j])
                if not math.isfinite(v):
                    return -math.inf if which == 0 else math.inf
                return (float(self.contact(beta) @ self.ah) - v) / self.sa
        sk = self.sketch(beta, src or "int")
        c = self.contact(beta)
        empty = -math.inf if which == 0 else math.inf
        if part == "stick":
            st = sk.stick
            if st is None:
                return empty
            y = st[0] if which == 0 else st[1]
            if not math.isfinite(y):
                return -empty
            v = c[0] * self.ah[0] + y * self.ah[1]
        elif part in _SLIP_MODES:
            cx = c[0]
            ah = self.ah
            up = part == "slip_up"

            def fn(P, sgn=(-1.0 if which == 0 else 1.0)):
                P = np.asarray(P, dtype=float).reshape(-1, 2)
                side = P[:, 0] > cx if up else P[:, 0] < cx
                return np.where(side, sgn * (P @ ah), -np.inf)

            e = sk.extreme(fn, maximize=True)
            v = float(e.value)
            if not math.isfinite(v):
                return empty
            v = -v if which == 0 else v
        else:
            return math.nan
        return (float(c @ self.ah) - v) / self.sa

    def winner(self, beta, which: int) -> str:
        if beta not in self.modes:
            self.many([beta])
        return self.modes[beta][which]

    def _kink_batched(self, x0: float, x1: float, m0: str, m1: str, which: int, xtol: float,
                      m: int = 7) -> float:
        """:meth:`kink` with batched sketches (disk support): one batch of ``m`` nodes around the secant root.

        Every batched node carries the extremes of all three parts, so the branch gap is known at both
        ends of the bracket: its secant root, refined by one batch of ``m`` nodes within an eighth of the
        bracket around it and a last secant step. Where the gap is far from linear (the sign change falls
        outside that stencil, or the gap at one end is below 1e-3 of the other's: e.g. a slipping extreme
        that leaves the end of the sticking locus, the two parts equal to the search's error on one side)
        the bracket left is cut by batches of ``m`` nodes (at most :attr:`kink_rounds` in all) until it is
        as narrow as the first stencil's spacing.
        A kink misplaced by δ costs O(δ²) in the quadrature and shows in its error estimate; a piece whose
        nodes still change part is split again by :func:`_integrate`, at the cost of two pieces.
        """
        def gap(x):
            return self.branch(x, m0, which) - self.branch(x, m1, which)

        g0, g1 = gap(x0), gap(x1)
        if math.isfinite(g0) and math.isfinite(g1) and g0 * g1 < 0:
            a, b, ga, gb = x0, x1, g0, g1
            fine = (x1 - x0) / (4.0 * (m + 1))     # a bracket this narrow ends the search (its secant root)
            # a gap a thousand times smaller at one end than at the other: the two parts meet there to
            # the search's error (a slipping extreme leaving the sticking locus's end), the secant root
            # would sit next to that end whatever the kink's place: multisection from the start
            secant = min(abs(g0), abs(g1)) >= 1e-3 * max(abs(g0), abs(g1))
            for _ in range(self.kink_rounds):
                if secant:
                    xe = a - ga * (b - a) / (gb - ga)
                    q = 0.125 * (b - a)
                    lo, hi = max(a, xe - q), min(b, xe + q)
                else:
                    lo, hi = a, b
                xs = [lo + (hi - lo) * (i + 1) / (m + 1) for i in range(m)]
                self.many(xs)
                pts, vals = [a] + xs + [b], [ga] + [gap(x) for x in xs] + [gb]
                if not all(math.isfinite(v) for v in vals):
                    x0, x1 = a, b                  # a part vanishes in the bracket: the fallback below
                    break
                i = next(i for i in range(len(pts) - 1) if vals[i] == 0.0 or vals[i] * vals[i + 1] < 0)
                if vals[i] == 0.0:
                    return pts[i]
                a, b, ga, gb = pts[i], pts[i + 1], vals[i], vals[i + 1]
                if b - a <= fine:
                    break
                # the secant root was off by more than the stencil: the gap is far from linear over the
                # bracket (e.g. a slipping extreme leaving the sticking locus's end, where the two parts
                # agree on one side to the search's error): multisection of the bracket left
                secant = False
            else:
                return a - ga * (b - a) / (gb - ga)
            if b - a <= fine:
                return a - ga * (b - a) / (gb - ga)
        # no usable branch gap (a part appears or vanishes: the rate may jump): locate the change of the
        # winning part by multisection and charge the bracket's possible jump to the error
        for _ in range(6):
            if x1 - x0 <= xtol:
                break
            xs = [x0 + (x1 - x0) * (i + 1) / (m + 1) for i in range(m)]
            self.many(xs)
            win = [self.winner(x, which) == m0 for x in xs]
            j = next((i for i in range(m) if not win[i]), m)
            x0, x1 = (xs[j - 1] if j > 0 else x0), (xs[j] if j < m else x1)
        self._charge_jump(x0, x1, which)
        return 0.5 * (x0 + x1)

    def _charge_jump(self, x0: float, x1: float, which: int) -> None:
        r0, r1 = self.many([x0, x1])
        jump = abs(r1[which] - r0[which])
        self.jump_pad[which] += (jump if math.isfinite(jump) else math.inf) * (x1 - x0)

    def kink(self, x0: float, x1: float, m0: str, m1: str, which: int, xtol: float) -> float | None:
        """β in (x0, x1) where the extremal part changes from ``m0`` to ``m1`` (Illinois on the branch gap)."""
        parts = ("stick",) + _SLIP_MODES
        if m0.partition("|")[0] not in parts or m1.partition("|")[0] not in parts:
            return None
        if self.disk_radius is not None and m0.endswith("|int") and m1.endswith("|int"):
            return self._kink_batched(x0, x1, m0, m1, which, xtol)

        def d(b):
            return self.branch(b, m0, which) - self.branch(b, m1, which)

        f0, f1 = d(x0), d(x1)
        if math.isfinite(f0) and math.isfinite(f1) and f0 * f1 < 0:
            a, fa, b, fb = x0, f0, x1, f1
            side, prev = 0, math.nan
            for _ in range(16):
                xm = (a * fb - b * fa) / (fb - fa)
                if not (min(a, b) < xm < max(a, b)):
                    xm = 0.5 * (a + b)
                fm = d(xm)
                if not math.isfinite(fm) or fm == 0.0:
                    return xm
                if fm * fb > 0:
                    b, fb = xm, fm
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a, fa = xm, fm
                    if side == 1:
                        fb *= 0.5
                    side = 1
                if abs(b - a) <= xtol or abs(xm - prev) <= xtol:
                    return xm
                prev = xm
            return 0.5 * (a + b)
        # no usable sign change of the branch gap: bisect on which part wins (the rate may jump there)
        for _ in range(self.winner_bisections):
            xm = 0.5 * (x0 + x1)
            if self.winner(xm, which) == m0:
                x0 = xm
            else:
                x1 = xm
        self._charge_jump(x0, x1, which)
        return 0.5 * (x0 + x1)


def _dyadic(x0: float, x1: float, levels: int) -> list[float]:
    """The midpoints that ``levels`` bisections of ``[x0, x1]`` may visit, computed as the bisection does."""
    if levels <= 0:
        return []
    xm = 0.5 * (x0 + x1)
    return [xm] + _dyadic(x0, xm, levels - 1) + _dyadic(xm, x1, levels - 1)


def _rates_from_sketch(sk, c, alpha: float):
    """(max rate, min rate, (errors), flag, (modes)) of dx/dβ over one sketch; flag != "" means unusable."""
    sense = getattr(sk, "rotation_sense", "cw")
    if getattr(sk, "translation_possible", False):
        return math.inf, 0.0, (0.0, 0.0), "translation", ("translation", "translation")
    if sense != "cw":
        return math.inf, 0.0, (0.0, 0.0), f"sense:{sense}", ("none", "none")
    ah = np.array([math.cos(alpha), math.sin(alpha)])
    e_lo_ = sk.extreme_linear(ah, maximize=False)
    e_hi_ = sk.extreme_linear(ah, maximize=True)
    lo, e_lo = _ext_value(e_lo_)
    hi, e_hi = _ext_value(e_hi_)
    ca = float(np.dot(c, ah))
    sa = math.sin(alpha)
    return (ca - lo) / sa, (ca - hi) / sa, (e_lo / sa, e_hi / sa), "", \
        (getattr(e_lo_, "mode", "?"), getattr(e_hi_, "mode", "?"))


def _integrate(f: _Integrand, b0: float, b1: float, rtol: float, atol: float, max_sketches: int,
               pole: float | None = None, comps: tuple[int, ...] = (0, 1), nodes: int = 15,
               small_nodes: int | None = None) -> _Quad:
    """Adaptive G7-K15 over [b0, b1] that splits at kinks of the integrand.

    ``pole`` (< b0) is a nearby β where a pure translation is possible: there
    the rate grows like 1/(β − pole), and the integral is taken in
    ``u = log(β − pole)`` (``dβ = (β − pole) du``), which makes it smooth.

    A piece is split where the extremal part of the sketch changes between two
    of its nodes or between a node and an end of the piece (located by
    :meth:`_Integrand.kink`; a misplaced kink by δ costs O(δ²) and shows in the
    error estimate), whatever its error estimate says: the |K15 − G7| estimate
    of a piece with a kink inside can be far too small (``docs/findings.md``,
    "A change of part next to the end of the range"). The ends of the range are
    evaluated for that (the ends of a bisected piece are nodes of its parent; a
    cut at a kink is not checked); a piece narrower than 1e-9 of the range is
    not split for a change of part alone. A piece without such a change that misses the
    tolerance is split at its centre. The error estimate is the summed
    |K15 − G7| of the first two components (max and min rate); a piece is
    accepted when it is below ``rtol`` or below the integrated stated error of
    the sketch extremes (components 2 and 3), both of which pad the bound.
    ``comps`` names the components (0: max rate, 1: min rate) whose error is
    controlled: (1,) when the maximum is known to be infinite (a translation).
    ``nodes`` picks the rule: 15 (G7-K15) or 7 (G3-K7, for costly nodes at a
    coarse tolerance). ``small_nodes`` (default: ``nodes``) is the rule of a piece cut at a kink that
    is at most an eighth of the piece it was cut from (a narrow piece between a kink and an end or another
    kink: its share of the integral and of the error is small), and of the halves of such a piece.
    """
    samples = []
    if pole is not None:
        to_b = lambda u: pole + math.exp(u)  # noqa: E731
        to_u = lambda b: math.log(b - pole)  # noqa: E731
        jac = lambda u: math.exp(u)  # noqa: E731
    else:
        to_b = to_u = lambda x: x  # noqa: E731
        jac = lambda u: 1.0  # noqa: E731
    node_b = {}
    X, WK, G_IDX, WG = RULES[nodes]
    cs = list(comps)
    # a piece narrower than this (in u) is no longer split for a change of part alone
    floor = 1e-9 * abs(to_u(b1) - to_u(b0))

    def piece(a, b, ends, rule=nodes):
        X, WK, G_IDX, WG = RULES[rule]
        xs = 0.5 * (a + b) + 0.5 * (b - a) * X
        rows = []
        bxs = [to_b(float(x)) for x in xs]
        for x, bx, row in zip(xs, bxs, f.many(bxs)):
            node_b[float(x)] = bx
            samples.append((bx, tuple(float(v) for v in row)))
            rows.append([v * jac(float(x)) for v in row])
        fx = np.array(rows, dtype=float)
        h = 0.5 * (b - a)
        k = h * (WK @ fx)
        g = h * (WG @ fx[G_IDX])
        with np.errstate(invalid="ignore"):
            e = np.abs(k - g)
        if not np.all(np.isfinite(fx)):
            okc = np.all(np.isfinite(fx), axis=0)
            k = np.where(okc, k, np.inf)
            e = np.where(okc, e, np.inf)
        # ends: the β of the ends whose part is compared with the nodes' (None: a cut at a kink)
        return [a, b, k, e, [float(x) for x in xs], ends, rule]

    def changes(p, which):
        """Consecutive points of a piece (its checked ends, its nodes) where the winning part changes."""
        if p[1] - p[0] <= floor:
            return []
        pts = [node_b[x] for x in p[4]]
        pts = [y for y in [p[5][0]] + pts + [p[5][1]] if y is not None]
        ms = [f.modes.get(y, ("?", "?"))[which] for y in pts]
        return [(pts[i], pts[i + 1], ms[i], ms[i + 1]) for i in range(len(ms) - 1) if ms[i] != ms[i + 1]]

    f.many([b0, b1] + [to_b(float(x)) for x in 0.5 * (to_u(b0) + to_u(b1)) + 0.5 * (to_u(b1) - to_u(b0)) * X])
    pieces = [piece(to_u(b0), to_u(b1), (b0, b1))]
    while True:
        tot = np.sum([p[2] for p in pieces], axis=0)
        err = np.sum([p[3] for p in pieces], axis=0)
        if not np.all(np.isfinite(tot[cs])):
            return _Quad(tuple(tot), tuple(err), f.count, False, tuple(samples))
        # the integrand is only known to within the sketch's stated extreme error (integrated in
        # components 2 and 3, and added to the padding); refining below it buys nothing
        tol = np.full(2, np.inf)
        tol[cs] = np.maximum(np.maximum(rtol * np.abs(tot[cs]), atol), np.abs(tot[2:4][cs]))
        # the error of jump brackets (see _Integrand.jump_pad) is not reduced by splitting: it pads
        # the reported error without entering the convergence test
        padded = err.copy()
        padded[:2] += np.asarray(f.jump_pad)
        kinked = [i for i, p in enumerate(pieces) if any(changes(p, w) for w in cs)]
        if not kinked and np.all(err[cs] <= tol[cs]):
            return _Quad(tuple(tot), tuple(padded), f.count, True, tuple(samples))
        if f.count + nodes > max_sketches:
            return _Quad(tuple(tot), tuple(padded), f.count, False, tuple(samples))
        if kinked:
            j = max(kinked, key=lambda i: pieces[i][1] - pieces[i][0])
        else:
            j = int(np.argmax([np.max(p[3][cs] / tol[cs]) for p in pieces]))
        a, b, _, _, xs, (end_a, end_b), rule = pieces[j]
        cuts = set()
        for which in cs:
            for y0, y1, m0, m1 in changes(pieces[j], which):
                k = f.kink(y0, y1, m0, m1, which, 1e-7 * (y1 - y0))
                k = None if k is None else to_u(k)
                if k is not None and a + 1e-7 * (b - a) < k < b - 1e-7 * (b - a):
                    cuts.add(k)
        # the ends of the new pieces: those of the piece, a kink unchecked, the centre (a node) checked
        ends = {a: end_a, b: end_b}
        at_kink = bool(cuts)
        if not cuts:
            mid = 0.5 * (a + b)
            cuts, ends[mid] = {mid}, node_b.get(mid, to_b(mid))
        edges = [a] + sorted(cuts) + [b]
        spans = [(x0, x1) for x0, x1 in zip(edges[:-1], edges[1:]) if x1 > x0]
        rules = [small_nodes if small_nodes is not None and (rule == small_nodes or (
            at_kink and x1 - x0 <= 0.125 * (b - a))) else nodes for x0, x1 in spans]
        # the nodes of all the new pieces in one batch (one pass of the batched sketches, or one
        # round of the worker processes), then the pieces from them
        f.many([to_b(float(x)) for (x0, x1), r in zip(spans, rules) for x in 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * RULES[r][0]])
        pieces[j:j + 1] = [piece(x0, x1, (ends.get(x0), ends.get(x1)), r) for (x0, x1), r in zip(spans, rules)]


def _nearby_pole(beta0: float, beta1: float, alpha: float, mu) -> float | None:
    """The closest translation angle below ``beta0`` (see :func:`translation_betas`) if it is within the range length."""
    nu = (math.atan(mu[0]), math.atan(mu[1]))
    best = None
    for _t0, t1 in translation_betas(alpha, nu):
        for k in (-1, 0, 1):
            t = t1 + k * _TWO_PI
            if t < beta0 and (best is None or t > best):
                best = t
    if best is not None and beta0 - best < (beta1 - beta0):
        return best
    return None


def _disk_sense(c, alpha: float, mu, a: float) -> str:
    """Rotation sense of the disk-support sketch at contact ``c``: from the batched sketch
    (:func:`primitives.mechanics.sketch.batch.linear_extremes`, whose senses equal the single sketch's,
    ``tests/primitives/test_sketch_batch.py``), or from the single sketch where the batch does not apply
    (a consistent translation)."""
    ext = linear_extremes(np.asarray(c, dtype=float).reshape(1, 2), alpha, mu, a, (math.cos(alpha), math.sin(alpha)),
                          senses_only=True)
    if ext.ok[0]:
        return str(ext.rotation_sense[0])
    return getattr(_sketch(np.array(c), alpha, mu, Disk(a)), "rotation_sense", "cw")


@functools.lru_cache(maxsize=4096)
def _exact_disk(cnorm: float, beta0: float, beta1: float, alpha: float, mu: tuple[float, float],
                a: float, rtol: float, only_min: bool = False, only_max: bool = False):
    """The disk support's quadrature; ``only_min`` / ``only_max`` control the error of that rate's integral
    alone (the other's value is not a bound)."""
    f = _Integrand(cnorm, alpha, mu, lambda b: Disk(a), disk_radius=a)
    comps = (1,) if only_min else ((0,) if only_max else (0, 1))
    q = _integrate(f, beta0, beta1, rtol, 1e-12 * a, 2000, _nearby_pole(beta0, beta1, alpha, mu),
                   comps=comps, nodes=_DISK_NODES, small_nodes=_DISK_SMALL_NODES)
    return q, frozenset(f.flags), f.ext_err, f.count


_DISK_NODES = 15
"""G7-K15 for the disk bound."""
_DISK_SMALL_NODES = 7
"""G3-K7 for a narrow piece of the disk bound cut at a kink (see :func:`_integrate`)."""
_FOOTPRINT_NODES = 7
"""G3-K7 for the footprint bound (a tracked node costs many interval solves; its tolerance is coarser)."""
_FOOTPRINT_RTOL = 1e-4
"""Smallest relative tolerance of the footprint bound's quadrature."""
_FOOTPRINT_MAX_NODES = 600
_FAR = 1e3
"""Circumradii from the CM beyond which a node's extremal COR (of the disk sketch) is left to the disk sketch:
the tracked rays agree with the reference out to 10⁴ circumradii on the seeded nodes next to a translation
(``tests/primitives/test_footprint_sketch.py``) and stopped short once at 1.8·10⁴."""


class _FootprintIntegrand(_Integrand):
    """dx/dβ extremes over the footprint-support sketch, node after node (the footprint bound's integrand).

    Each node is a :class:`primitives.mechanics.sketch.footprint.FootprintSketch` warm-started from
    the nearest node evaluated before it (nodes are taken in increasing β within a batch); the
    disk-support sketches of the same nodes (:func:`primitives.mechanics.sketch.batch.linear_extremes`,
    one batch) give the rotation sense, bound every part's extreme (the footprint lies inside the
    circumscribed disk, so its sketch inside the disk's) and decide which parts need a search: a
    slipping part whose disk extreme cannot beat a proven value of another part is skipped. A node
    the tracker cannot settle (:class:`primitives.mechanics.sketch.footprint.TrackFailure`) or finds
    no COR in (every part empty where the disk sketch has some) takes the disk sketch's extremes, and
    every node where the disk batch does not apply (a translation), goes through the single-sketch
    path of the parent class (:class:`primitives.mechanics.sketch.polygon.PolygonCORSketch` over the
    interval and at its two ends).

    ``comps`` names the rates searched at a node: 0 the largest advance rate (the smallest ``w · r``),
    1 the smallest. A rate not searched is reported as the trivial 0 with no error and no part ("none"),
    and only the searched ones may be integrated (``_integrate``'s ``comps``). The push map asks for the
    maximum only (``comps=(0,)``: the other extreme cost about four fifths of a node's LP solves on the
    L-bracket plan); with ``workers > 1`` the two are integrated in two processes.
    """

    def __init__(self, cnorm, alpha, mu, poly0, beta0, a, comps: tuple[int, ...] = (0, 1)):
        self.poly0 = np.asarray(poly0, dtype=float)
        if _signed_area(self.poly0) < 0:
            self.poly0 = self.poly0[::-1].copy()
        self.beta0 = float(beta0)
        super().__init__(cnorm, alpha, mu, self._shapely_support)
        self.a = float(a)
        self.nu = (math.atan(mu[0]), math.atan(mu[1]))
        self._sk = {}            # β -> FootprintSketch (tracked nodes)
        self._disk = {}          # β -> disk-sketch row (dict)
        self._tracked = []       # sorted β of the tracked nodes
        self._rows = {}
        self.fallbacks = 0
        self.failed = []         # β of the nodes left to the disk sketch, in evaluation order
        self.n_lp = 0
        self.comps = tuple(sorted(set(int(c) for c in comps)))
        if not self.comps or not set(self.comps) <= {0, 1}:
            raise ValueError(f"comps must name rates 0 and/or 1, got {comps!r}")

    def polygon(self, beta):
        d = -(beta - self.beta0)
        cs, sn = math.cos(d), math.sin(d)
        return self.poly0 @ np.array([[cs, -sn], [sn, cs]]).T

    def _shapely_support(self, beta):
        return Polygon(self.polygon(beta))

    def _disk_rows(self, betas):
        need = [b for b in betas if b not in self._disk]
        if not need:
            return
        ext = linear_extremes(np.array([self.contact(b) for b in need]), self.alpha, self.mu, self.a, self.ah)
        for i, b in enumerate(need):
            self._disk[b] = None if not ext.ok[i] else {
                "sense": ext.rotation_sense[i], "stick": ext.stick[i], "vmin": ext.vmin[i], "vmax": ext.vmax[i],
                "emin": ext.emin[i], "emax": ext.emax[i], "pmin": ext.pmin[i], "pmax": ext.pmax[i]}

    def _nearest(self, beta):
        if not self._tracked:
            return None
        i = bisect.bisect_left(self._tracked, beta)
        cand = [self._tracked[j] for j in (i - 1, i) if 0 <= j < len(self._tracked)]
        return self._sk[min(cand, key=lambda x: abs(x - beta))]

    def many(self, betas):
        betas = [float(b) for b in betas]
        need = sorted(b for b in dict.fromkeys(betas) if b not in self._rows)
        if need:
            self._disk_rows(need)
            for b in need:
                self._rows[b] = self._node(b)
        return [self._rows[b] for b in betas]

    def __call__(self, beta):
        return self.many([beta])[0]

    def _fallback(self, beta, row=None):
        """A node the tracker cannot settle: the disk sketch's extremes (the footprint's sketch lies inside
        the disk's, so they bound it; sound, only less tight), or where the disk batch does not apply
        (a translation is consistent) the single-sketch path, which reports it."""
        self.fallbacks += 1
        self.failed.append(beta)
        if row is None:
            return _Integrand.__call__(self, beta)
        ca = float(self.contact(beta) @ self.ah)
        jmax, jmin = int(np.argmin(row["vmin"])), int(np.argmax(row["vmax"]))
        lo = float(row["vmin"][jmax]) - float(row["emin"][jmax])
        hi = float(row["vmax"][jmin]) + float(row["emax"][jmin])
        if not (math.isfinite(lo) and math.isfinite(hi)):
            self.flags.add("sense:none")
            self.modes[beta] = ("none", "none")
            return (math.inf, 0.0, 0.0, 0.0)
        self.modes[beta] = (PARTS[jmax] + "|disk" if 0 in self.comps else "none",
                            PARTS[jmin] + "|disk" if 1 in self.comps else "none")
        return ((ca - lo) / self.sa if 0 in self.comps else 0.0, (ca - hi) / self.sa if 1 in self.comps else 0.0,
                0.0, 0.0)

    def _track(self, beta, row, warm):
        """The tracked sketch at β and its two extremes ``(sk, lo, hi)``, or None where the tracker fails
        or finds every part empty."""
        sk = FootprintSketch(self.contact(beta), self.alpha, self.nu, self.polygon(beta), self.ah, -1, row,
                             warm=warm, beta=beta)
        try:
            none = (float(self.contact(beta) @ self.ah), 0.0, "none")      # a rate of 0, not searched
            lo = self._extreme(sk, row, False) if 0 in self.comps else none
            hi = self._extreme(sk, row, True) if 1 in self.comps else none
        except TrackFailure:
            return None
        finally:
            self.n_lp += sk.lp_count
        if not (math.isfinite(lo[0]) and math.isfinite(hi[0])):
            return None
        return sk, lo, hi

    def far(self, beta) -> bool:
        """Does an extremal COR of the disk sketch at β lie beyond ``_FAR`` circumradii from the CM (next to a
        translation)? Such nodes are left to the disk sketch."""
        self._disk_rows([beta])
        row = self._disk[beta]
        if row is None:
            return False
        with np.errstate(invalid="ignore"):
            r = np.hypot(np.concatenate([row["pmin"][:, 0], row["pmax"][:, 0]]),
                         np.concatenate([row["pmin"][:, 1], row["pmax"][:, 1]]))
        r = r[np.isfinite(r)]
        return bool(r.size and float(np.max(r)) > _FAR * self.a)

    def _node(self, beta):
        row = self._disk[beta]
        if row is None:
            return self._fallback(beta)
        if row["sense"] != "cw":
            self.flags.add(f"sense:{row['sense']}")
            self.modes[beta] = ("none", "none")
            return (math.inf, 0.0, 0.0, 0.0)
        if self.far(beta):
            return self._fallback(beta, row)
        warm = self._nearest(beta)
        got = self._track(beta, row, warm)
        if got is None and warm is not None:
            # a warm start from a node far behind (the nodes between failed) can mislead the search
            # (a stale prediction, a part "vanished"): once more from the disk sketch alone
            got = self._track(beta, row, None)
        if got is None:
            # the tracker could not settle this node, or found no COR at it (every part it searched
            # empty, e.g. with a known friction of 0 next to a translation) where the disk sketch has
            # some: the footprint's sketch lies inside the disk's, so the disk's extremes bound it
            # (sound, only less tight)
            return self._fallback(beta, row)
        sk, (v_lo, e_lo, p_lo), (v_hi, e_hi, p_hi) = got
        self.count += 1
        self._sk[beta] = sk
        bisect.insort(self._tracked, beta)
        ca = float(self.contact(beta) @ self.ah)
        emax, emin = e_lo / self.sa, e_hi / self.sa
        self.ext_err = max(self.ext_err, emax, emin)
        self.modes[beta] = (p_lo + "|int" if 0 in self.comps else "none", p_hi + "|int" if 1 in self.comps else "none")
        return ((ca - v_lo) / self.sa, (ca - v_hi) / self.sa, emax, emin)

    @staticmethod
    def _extreme(sk, row, maximize: bool):
        """Extreme of ``w · r`` over the footprint's sketch: ``(value, error, part)``, the error outward and
        capped by the disk sketch's bound of each part."""
        vd = row["vmax"] if maximize else row["vmin"]
        ed = row["emax"] if maximize else row["emin"]
        sg = 1.0 if maximize else -1.0
        # parts by their disk bound, most promising first
        order = sorted(range(3), key=lambda j: -sg * vd[j])
        best_v, best_b, best_j = -math.inf, -math.inf, -1        # in the maximised sense sg * (w . r)
        for j in order:
            bd = sg * float(vd[j]) + float(ed[j])                  # the disk's bound of this part
            if not math.isfinite(bd) and bd < 0:
                continue                                           # the part is empty
            if bd <= best_v:
                continue                                           # it cannot beat a proven value
            # a part that cannot beat the best value so far is searched only until that is certain
            v, e, _ = sk.extreme(PARTS[j], maximize, cutoff=best_v)
            v = sg * v
            if not math.isfinite(v):
                continue
            b = min(v + e, bd)                                     # the footprint lies in the disk
            # ties (a slipping part meeting the sticking line where the sticking part ends) go to the
            # sticking part, so that the winning part does not flicker between nodes
            tie = 1e-9 * max(1.0, abs(v))
            if v > best_v + tie or (abs(v - best_v) <= tie and j == 0):
                best_v, best_j = v, j
            best_b = max(best_b, b)
        if best_j < 0:
            return (-sg * math.inf, 0.0, "none")
        return (sg * best_v, max(best_b - best_v, 0.0), PARTS[best_j])

    winner_bisections = 6

    def kink(self, x0: float, x1: float, m0: str, m1: str, which: int, xtol: float) -> float | None:
        """:meth:`_Integrand.kink` for the footprint: the branch gap's secant root from its values at the
        bracket's ends, refined on a batch of nodes around it (their disk rows in one batch), then Illinois
        to 1e-4 of the bracket where that batch does not bracket the root (a kink misplaced by δ costs
        O(δ²) in the quadrature, and shows in its error estimate); where a part appears or vanishes,
        6 bisections on the winner (the footprint's rate is continuous there: the bracket's charged jump
        is small), the disk rows of three levels in one batch."""
        xtol = max(xtol, 1e-4 * abs(x1 - x0))
        parts = ("stick",) + _SLIP_MODES
        if m0.partition("|")[0] not in parts or m1.partition("|")[0] not in parts:
            return None

        def d(b):
            return self.branch(b, m0, which) - self.branch(b, m1, which)

        f0, f1 = d(x0), d(x1)
        if math.isfinite(f0) and math.isfinite(f1) and f0 * f1 < 0:
            got = self._near_secant(x0, x1, f0, f1, d)
            if got is not None and not isinstance(got, tuple):
                return got
            if got is not None:
                x0, f0, x1, f1 = got
        if math.isfinite(f0) and math.isfinite(f1) and f0 * f1 < 0:
            # Illinois on the branch gap while both branches exist
            a, fa, b, fb = x0, f0, x1, f1
            side = 0
            for _ in range(16):
                xm = (a * fb - b * fa) / (fb - fa)
                if not (min(a, b) < xm < max(a, b)):
                    xm = 0.5 * (a + b)
                fm = d(xm)
                if fm == 0.0:
                    return xm
                if not math.isfinite(fm):
                    x0, x1 = a, b         # a part vanishes inside: bisect on the winner below
                    break
                if fm * fb > 0:
                    b, fb = xm, fm
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a, fa = xm, fm
                    if side == 1:
                        fb *= 0.5
                    side = 1
                if abs(b - a) <= xtol:
                    return 0.5 * (a + b)
            else:
                return 0.5 * (a + b)
        for i in range(self.winner_bisections):
            if i % 3 == 0:
                self._disk_rows(_dyadic(x0, x1, min(3, self.winner_bisections - i)))
            xm = 0.5 * (x0 + x1)
            if self.winner(xm, which) == m0:
                x0 = xm
            else:
                x1 = xm
        self._charge_jump(x0, x1, which)
        return 0.5 * (x0 + x1)

    def _near_secant(self, x0, x1, f0, f1, d, m: int = 5):
        """The root of the branch gap ``d`` (values ``f0``, ``f1`` of opposite signs at the ends): ``m`` nodes
        within an eighth of the bracket around the secant root, their disk rows in one batch, the gap
        evaluated from the two around that root outward until it changes sign, and the secant there.
        Returns the root, or ``(a, fa, b, fb)`` a narrower bracket where a step was too wide for the
        secant, or None where the gap is not finite (a part vanishes)."""
        xe = x0 - f0 * (x1 - x0) / (f1 - f0)
        q = 0.125 * (x1 - x0)
        lo, hi = max(x0, xe - q), min(x1, xe + q)
        xs = [lo + (hi - lo) * (i + 1) / (m + 1) for i in range(m)]
        self._disk_rows(xs)
        pts = [x0] + xs + [x1]
        vals = {0: f0, len(pts) - 1: f1}
        i = min(max(bisect.bisect_right(pts, xe) - 1, 0), len(pts) - 2)
        j = i + 1
        while True:
            for k in (i, j):
                if k not in vals:
                    vals[k] = d(pts[k])
                    if not math.isfinite(vals[k]):
                        return None
            if vals[i] == 0.0:
                return pts[i]
            if vals[j] == 0.0:
                return pts[j]
            if vals[i] * vals[j] < 0:
                break
            # same sign: the change is on the side of the end of the other sign
            if (vals[i] > 0) == (f0 > 0):
                i, j = j, j + 1
            else:
                i, j = i - 1, i
        a, b, fa, fb = pts[i], pts[j], vals[i], vals[j]
        if b - a > 1.01 * (hi - lo) / (m + 1):
            return (a, fa, b, fb)
        return a - fa * (b - a) / (fb - fa)

    def branch(self, beta, mode, which: int) -> float:
        """The rate of one part at β, for the kink search (which only places a cut): from the tracked
        sketch, else (a node, or a part, the tracker could not settle) the disk sketch's bound of that
        part, as the node's value is; the single-sketch path where the disk batch does not apply."""
        part, _, src = mode.partition("|")
        self.many([beta])
        sk = self._sk.get(beta)
        row = self._disk.get(beta)
        if row is None or part not in PARTS or src in ("lo", "hi"):
            return _Integrand.branch(self, beta, mode, which)
        v = None
        if sk is not None:
            try:
                # a part's value found under a cutoff (it lost at that node) places the cut as well
                got = sk.results.get((part, which == 1))
                v, _, _ = got if got is not None else sk.extreme(part, maximize=(which == 1))
            except TrackFailure:
                v = None
        if v is None:
            j = PARTS.index(part)
            v = float(row["vmin"][j]) - float(row["emin"][j]) if which == 0 else \
                float(row["vmax"][j]) + float(row["emax"][j])
        if not math.isfinite(v):
            return -math.inf if which == 0 else math.inf
        return (float(self.contact(beta) @ self.ah) - v) / self.sa


def _cells(b0: float, b1: float, cell: float | None):
    """``[(lo, hi), ...]`` covering ``[b0, b1]``: one piece, or the head ``[b0, g]`` and cells of width ``cell``
    on the grid ``b1 - k cell`` (canonical for the vertex phase, whatever the start)."""
    if cell is None or not (b1 - b0 > cell):
        return [(b0, b1)]
    # the grid on multiples of 1e-12 rad from β_final rounded up (β_final computed from another start
    # differs in its last digits): the pieces cover [b0, e], e - b1 < 1e-12 (see _sum_quads' caller)
    e = math.ceil(b1 * 1e12) / 1e12
    k = int(math.floor((e - b0) / cell - 1e-12))
    grid = [round(e - i * cell, 12) for i in range(k, -1, -1)]
    out = [(b0, grid[0])] if grid[0] > b0 else []
    out += list(zip(grid[:-1], grid[1:]))
    return out


def _key(x: float) -> float:
    """``x`` to 13 significant digits: a cache key that another start's rounding maps to the same value."""
    return float(f"{x:.13g}")


def _overhang(q: _Quad, b1: float, pieces) -> _Quad:
    """The pieces end up to 1e-12 past ``b1``: that sliver's share (the largest rate sampled times its width)
    is added to both errors (the minimum may count it, the maximum need not)."""
    extra = pieces[-1][1] - b1
    if extra <= 0 or not q.samples:
        return q
    peak = max((max(abs(v[0]), abs(v[1])) for _, v in q.samples if math.isfinite(v[0]) and math.isfinite(v[1])),
               default=0.0)
    errs = list(q.errors)
    errs[0] += extra * peak
    errs[1] += extra * peak
    return _Quad(q.values, tuple(errs), q.n_eval, q.converged, q.samples)


def _sum_quads(qs) -> _Quad:
    """The integral over consecutive pieces: values and errors added, converged if all are."""
    vals = tuple(float(sum(q.values[i] for q in qs)) for i in range(len(qs[0].values)))
    errs = tuple(float(sum(q.errors[i] for q in qs)) for i in range(len(qs[0].errors)))
    return _Quad(vals, errs, sum(q.n_eval for q in qs), all(q.converged for q in qs),
                 tuple(x for q in qs for x in q.samples))


def _exact_disk_cells(cnorm, b0, b1, alpha, mu, a, rtol, only_min, cell, only_max=False):
    """:func:`_exact_disk` over :func:`_cells` (each piece cached: a later start reuses the cells)."""
    if cell is None:
        return _exact_disk(cnorm, b0, b1, alpha, mu, a, rtol, only_min, only_max)
    pieces = _cells(b0, b1, cell)
    got = [_exact_disk(_key(cnorm), lo, hi, _key(alpha), mu, _key(a), rtol, only_min, only_max)
           for lo, hi in pieces]
    return (_overhang(_sum_quads([g[0] for g in got]), b1, pieces), frozenset().union(*(g[1] for g in got)),
            max(g[2] for g in got), sum(g[3] for g in got))


def _exact_footprint_cells(poly0, cnorm, b0, b1, alpha, mu, a, rtol, max_eval, cell, workers=1, need_min=True):
    """:func:`_exact_footprint` over :func:`_cells`, the part turned to each cell's start (coordinates rounded
    to 1e-13 so that the cache finds a cell again from another start)."""
    if cell is None:
        return _exact_footprint(poly0, cnorm, b0, b1, alpha, mu, a, rtol, max_eval, workers=workers,
                                need_min=need_min)
    p0 = np.asarray(poly0, dtype=float)
    got = []
    pieces = _cells(b0, b1, cell)
    for lo, hi in pieces:
        d = -(lo - b0)
        cs, sn = math.cos(d), math.sin(d)
        pl = tuple((_key(float(x)), _key(float(y))) for x, y in p0 @ np.array([[cs, -sn], [sn, cs]]).T)
        got.append(_exact_footprint(pl, _key(cnorm), lo, hi, _key(alpha), mu, _key(a), rtol, max_eval,
                                    workers=workers, need_min=need_min))
    return (_overhang(_sum_quads([g[0] for g in got]), b1, pieces), frozenset().union(*(g[1] for g in got)),
            max(g[2] for g in got), sum(g[3] for g in got))


def _signed_area(P) -> float:
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


class _Memo(OrderedDict):
    """A small LRU dict with ``cache_clear`` (like the lru caches the cold benchmarks clear)."""

    def __init__(self, maxsize: int):
        super().__init__()
        self.maxsize = maxsize

    def get_or(self, key, compute):
        if key in self:
            self.move_to_end(key)
            return self[key]
        val = self[key] = compute()
        if len(self) > self.maxsize:
            self.popitem(last=False)
        return val

    def cache_clear(self):
        self.clear()


_FOOTPRINT_CACHE = _Memo(512)
"""Footprint integrals by their arguments but ``workers`` (the result does not depend on it)."""


def _exact_footprint(poly0: tuple[tuple[float, float], ...], cnorm: float, beta0: float, beta1: float,
                     alpha: float, mu: tuple[float, float], a: float, rtol: float, max_eval: int,
                     nodes: int = _FOOTPRINT_NODES, workers: int = 1, need_min: bool = True):
    key = (poly0, cnorm, beta0, beta1, alpha, mu, a, rtol, max_eval, nodes, bool(need_min))
    other = _FOOTPRINT_CACHE.get(key[:-1] + (not need_min,))
    if not need_min and other is not None:
        return other            # a result with both integrals serves a call for the maximum alone
    return _FOOTPRINT_CACHE.get_or(key, lambda: _exact_footprint_compute(*key, workers=workers, max_part=other))


def _exact_footprint_compute(poly0, cnorm, beta0, beta1, alpha, mu, a, rtol, max_eval, nodes, need_min, workers,
                             max_part=None):
    """The footprint integrals over ``[beta0, beta1]``; next to a translation (a pole of the rate) the head
    ``[beta0, h]`` where the tracker cannot follow the sketch (:func:`_pole_head`) is the disk support's
    integral (sound: the footprint's sketch lies inside the disk's), the rest the footprint's. With
    ``need_min=False`` only the maximum's integral (component 0) is controlled; component 1 is 0. With
    both, the maximum and the minimum are integrated apart, each searching its own extreme at its own
    nodes (in two processes with ``workers > 1``, :func:`primitives.numerics.parallel.fork_map`; the same
    numbers for any ``workers``), and joined (:func:`_join_parts`): each integral is sound by itself. On
    the benchmark's nine cases the two apart cost 5.4 s of CPU against 5.7 s together (the quadrature of
    one rate no longer refines where only the other needs it). ``max_part``: the maximum's result already
    computed (a call with ``need_min=False``), reused."""
    args = (poly0, cnorm, beta0, beta1, alpha, mu, a, rtol, max_eval, nodes)
    if not need_min:
        return _footprint_part(*args, (0,))
    if max_part is not None:
        return _join_parts([max_part, _footprint_part(*args, (1,))])
    return _join_parts(fork_map(lambda comps: _footprint_part(*args, comps), [(0,), (1,)], min(int(workers), 2)))


def _join_parts(parts):
    """One result from :func:`_footprint_part` of the maximum (``comps=(0,)``) and of the minimum (``(1,)``)."""
    (q0, f0, e0, c0), (q1, f1, e1, c1) = parts
    vals = (q0.values[0], q1.values[1], q0.values[2], q1.values[3])
    errs = (q0.errors[0], q1.errors[1], q0.errors[2], q1.errors[3])
    return (_Quad(vals, errs, q0.n_eval + q1.n_eval, q0.converged and q1.converged, q0.samples + q1.samples),
            frozenset(f0 | f1), max(e0, e1), c0 + c1)


def _footprint_part(poly0, cnorm, beta0, beta1, alpha, mu, a, rtol, max_eval, nodes, comps):
    """:func:`_exact_footprint_compute` of the rates ``comps`` (see :class:`_FootprintIntegrand`)."""
    f = _FootprintIntegrand(cnorm, alpha, mu, poly0, beta0, a, comps=comps)
    pole = _nearby_pole(beta0, beta1, alpha, mu)
    head = beta0 if pole is None else _pole_head(f, beta0, beta1, pole)
    qs, flags, ext_err, count = [], set(), 0.0, 0
    while head < beta1:
        # where the quadrature does not converge for nodes the tracker leaves to the disk sketch next to
        # the head, the head moves past the highest of them (by the probes' ratio) and the integral is
        # taken again (the nodes evaluated so far are kept)
        n0 = len(f.failed)
        budget = max_eval if pole is None else min(max_eval, f.count + _POLE_BUDGET)
        q = _integrate(f, head, beta1, rtol, 1e-9 * a, budget, pole, comps=comps, nodes=nodes)
        failed = [b for b in f.failed[n0:] if b >= head]
        if q.converged or not failed or budget >= max_eval:
            qs.append(q)
            break
        head = min(pole + _POLE_RATIO * (max(failed) - pole), beta1)
        if head >= beta1:
            qd, fd, ed, cd = _exact_disk(cnorm, beta0, beta1, alpha, mu, a, rtol, False)
            return qd, frozenset(fd | f.flags), max(ed, f.ext_err), cd + f.count
    if head > beta0:
        qd, fd, ed, cd = _exact_disk(cnorm, beta0, head, alpha, mu, a, rtol, False)
        qs.insert(0, qd)
        flags |= fd
        ext_err = max(ext_err, ed)
        count += cd
    flags |= f.flags
    return _sum_quads(qs), frozenset(flags), max(ext_err, f.ext_err), count + f.count


_POLE_RATIO = 3.0
"""Probes of :func:`_pole_head` approach the pole by this factor in ``β - pole``."""
_POLE_BUDGET = 150
"""Sketches of one footprint quadrature next to a pole before its head is moved (see
:func:`_exact_footprint_compute`)."""


def _pole_head(f: _FootprintIntegrand, b0: float, b1: float, pole: float) -> float:
    """Where the footprint tracker stops following the sketch towards a pole below ``b0``.

    Next to a β where a pure translation is possible the extremal CORs go to infinity (like
    ``1/(β - pole)``) and the footprint's sketch becomes a far, thin sliver of the disk's that the
    tracker's rays miss: nodes there fall back to the disk's extremes one by one, tracked and
    disk-bounded nodes alternate, and the quadrature spends its budget on the jumps between them. The
    probes ``pole + (b1 - pole) / 3^k`` (tracked, each warm-started from the one above it, and kept as
    nodes of the integrand) walk down towards the pole to ``b0``; the head ends two probes above the
    highest failing probe that has another failing one below it (tracked and failing nodes mix just
    above the failures): ``b0`` when fewer than two probes fail, ``b1`` at most. Where that is too
    low, :func:`_exact_footprint_compute` moves it up.

    The head also covers the far field (:meth:`_FootprintIntegrand.far`, located by a batched search
    in ``log(β - pole)`` on the disk sketch alone), where every node is left to the disk sketch: there the
    tracker's rays were seen to stop short of the extreme (by 0.4 % of the rate, 2·10⁴ circumradii out).
    """
    # the far field: located in log(β - pole) on the disk rows alone (no tracking), by three rounds of
    # 63 points each, every round's disk rows in one batch (the bracket shrinks 64-fold a round: 2^-18
    # of the log range; a floor a little high only leaves a little more to the disk sketch, which is
    # sound, and every node beyond 10^3 circumradii above it is left to the disk sketch anyway)
    floor = b0
    if f.far(b0):
        lo, hi = math.log(b0 - pole), math.log(b1 - pole)
        if f.far(b1):
            return b1
        for _ in range(3):
            us = [lo + (hi - lo) * k / 64 for k in range(1, 64)]
            xs = [pole + math.exp(u) for u in us]
            f._disk_rows(xs)
            j = next((k for k, x in enumerate(xs) if not f.far(x)), len(xs))
            lo, hi = (us[j - 1] if j > 0 else lo), (us[j] if j < len(us) else hi)
        floor = min(pole + math.exp(hi), b1)
    bad = []
    probes = []
    d = b1 - pole
    while True:
        d /= _POLE_RATIO
        x = pole + d
        if x <= floor:
            break
        probes.append(x)
    f._disk_rows(probes)                   # the probes' disk rows in one batch, then tracked in order
    for x in probes:
        f.many([x])
        if not all(f.modes[x][c].endswith("|int") for c in f.comps):
            bad.append(x)
    if len(bad) < 2:
        return floor
    # tracked and failing nodes mix just above the failures: a margin of two more probes
    return min(max(pole + _POLE_RATIO ** 2 * (bad[0] - pole), floor), b1)


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class AlignmentBound:
    """How far a fence must advance to align a part — exact bounds beside the paper's numbers.

    All distances are fence advance along its line of motion, in the part's
    length units, from first contact until the aligned edge is flush.

    Attributes
    ----------
    exact_max : float
        (3) Guaranteed maximum for the circumscribed-disk support (radius
        ``radius``): the integral over β of the maximal advance rate over the
        exact COR sketch of the whole friction interval, padded upward by the
        stated numerical error. ``inf`` when a pure translation is possible.
    exact_min : float
        (5) Guaranteed minimum (fastest possible alignment), disk support,
        padded downward.
    footprint_max, footprint_min : float
        (4) The same with the part's own footprint as support region
        (tighter); NaN unless ``support="footprint"``.
    paper_approx : float
        (1) Eqs. 5-10 (tip line, eq. 4 kinematics) at μ_c = μ_max, as the paper
        would compute it with a single known friction. An approximation.
    paper_bound : float
        (2) Eqs. 11-13 plus the eq. 15 dip (eq. 12's curvature radius
        ``a⁴/r³``, the largest of the three forms), at μ_c = μ_max.
    paper_approx_error, paper_bound_error : float
        Signed relative errors ``(paper − exact_max)/exact_max``.
    beta_initial, beta_final : float
        β at first contact and when aligned (radians; in the mirrored problem
        when ``mirrored``).
    beta_transitions : tuple of float
        Eq. 6 transition angles of {COR}_{α±ν_max} inside the range.
    contact_vertex : int
        Hull vertex touching the fence (numbering of
        :func:`primitives.fence.geometry.fence_geometry`).
    contact : (float, float)
        ``c`` (contact − CM) in the sketch frame.
    aligned_edge : int
        Hull edge that ends flush (−1 when the rotation sense is not determined).
    candidate_edges : tuple of int
        Edges that may end flush (both neighbours when the sense is "either").
    rotation_sense : str
        "cw", "ccw" or "either" (from the COR sketch at first contact).
    mirrored : bool
        The computation ran on the mirror image (counter-clockwise rotation).
    guaranteed : bool
        ``max_push_distance`` is a sound, finite bound on the push distance and
        ``aligned_edge`` is certain.
    bounds : mapping of str to Bound
        Every number with its provenance.
    """

    exact_max: float
    exact_min: float
    footprint_max: float
    footprint_min: float
    paper_approx: float
    paper_bound: float
    paper_approx_error: float
    paper_bound_error: float
    beta_initial: float
    beta_final: float
    beta_transitions: tuple[float, ...]
    contact_vertex: int
    contact: tuple[float, float]
    aligned_edge: int
    candidate_edges: tuple[int, ...]
    rotation_sense: str
    mirrored: bool
    guaranteed: bool
    support: str
    mu: tuple[float, float]
    fence_angle: float
    orientation: float
    radius: float
    cm: tuple[float, float]
    bounds: Mapping[str, Bound] = field(default_factory=dict)
    message: str = ""
    n_sketches: int = 0

    @property
    def max_push_distance(self) -> float:
        """The guaranteed maximum for the requested support."""
        return self.footprint_max if self.support == "footprint" else self.exact_max

    @property
    def min_push_distance(self) -> float:
        """The guaranteed minimum for the requested support."""
        return self.footprint_min if self.support == "footprint" else self.exact_min

    @property
    def alpha_canonical(self) -> float:
        """The fence angle in the clockwise (possibly mirrored) problem."""
        return math.pi - self.fence_angle if self.mirrored else self.fence_angle

    @property
    def contact_norm(self) -> float:
        return math.hypot(*self.contact)

    def to_dict(self) -> dict:
        """JSON-serialisable summary."""
        def num(v):
            return v if math.isfinite(v) else str(v)

        return {
            "exact_max": num(self.exact_max), "exact_min": num(self.exact_min),
            "footprint_max": num(self.footprint_max), "footprint_min": num(self.footprint_min),
            "paper_approx": num(self.paper_approx), "paper_bound": num(self.paper_bound),
            "beta_initial": self.beta_initial, "beta_final": self.beta_final,
            "contact_vertex": self.contact_vertex, "aligned_edge": self.aligned_edge,
            "candidate_edges": list(self.candidate_edges), "rotation_sense": self.rotation_sense,
            "guaranteed": self.guaranteed, "support": self.support, "mu": list(self.mu),
            "bounds": {k: b.to_dict() for k, b in self.bounds.items()}, "message": self.message,
        }


def _pad(integral: float, err: float) -> float:
    """Integrated pointwise extreme error (the sketch's stated error of each extreme, integrated over β)."""
    v = abs(integral) + err
    return v if math.isfinite(v) else math.inf


def _rel(x: float, ref: float) -> float:
    if not (math.isfinite(x) and math.isfinite(ref)) or ref == 0:
        return math.nan
    return (x - ref) / ref


def _friction_interval(mu_c, mu_min) -> tuple[float, float]:
    """``(mu_min, mu_max)`` from :func:`fence_alignment`'s ``mu_c`` and optional ``mu_min`` (validated)."""
    if mu_min is None:
        return check_mu(mu_c)
    if isinstance(mu_c, (tuple, list, np.ndarray)):
        raise InputError("mu_min", "give either an interval mu_c or a number mu_c with mu_min, not both")
    lo = check_finite(mu_min, "mu_min")
    if lo < 0:
        raise InputError("mu_min", f"friction must be non-negative, got {lo}")
    hi = check_finite(mu_c, "mu_c")
    if hi < lo:
        raise InputError("mu_min", f"mu_min={lo} exceeds mu_c={hi}")
    return (lo, hi)


def _footprint_bounds(poly0, cnorm, b0, b1, alpha_c, mu, a, rtol, workers, guaranteed, disk, cell=None,
                      need_min=True):
    """The footprint-support bounds of :func:`fence_alignment` in the canonical problem.

    ``poly0`` is the part in the clockwise sketch frame and ``disk`` the disk-support
    ``(exact_max, exact_min, err_max, err_min)``, which also hold for the footprint (it lies
    inside the circumscribed disk). Returns ``(fp_max, fp_min, (err_max, err_min), note, n_sketches)``.
    With ``need_min=False`` the footprint's minimum is not integrated: ``fp_min`` is the disk's
    ``exact_min`` (a lower bound for the footprint too) with its error.
    """
    exact_max, exact_min, err_max, err_min = disk
    try:
        fp = _exact_footprint_cells(poly0, cnorm, b0, b1, alpha_c, mu, a, max(float(rtol), _FOOTPRINT_RTOL),
                                    _FOOTPRINT_MAX_NODES, cell, workers=workers, need_min=need_min) \
            if guaranteed else None
    except InputError as exc:
        if exc.field != "support":
            raise
        fp = "unavailable"
    if fp == "unavailable":
        return (exact_max, exact_min, (err_max, err_min),
                "the COR sketch does not take polygon supports: reporting the disk-support bound", 0)
    if not guaranteed:
        return math.inf, exact_min, (math.nan, math.nan), "", 0
    qf, flf, exf, cf = fp
    if flf or not math.isfinite(qf.values[0]):
        return math.inf, 0.0, (math.nan, math.nan), "footprint sketch: " + ", ".join(sorted(flf)), cf
    fp_note = ""
    e1 = qf.errors[0] + _pad(qf.values[2], qf.errors[2])
    e2 = qf.errors[1] + _pad(qf.values[3], qf.errors[3])
    fp_max = qf.values[0] + e1
    fp_min = max(0.0, qf.values[1] - e2)
    if not qf.converged:
        fp_note = f"quadrature stopped at {qf.n_eval} sketches (error estimate {e1:.2e} added)"
    if fp_max > exact_max:
        fp_note += f"; capped by the disk bound (raw {fp_max:.6g})"
        fp_max = exact_max
    if not need_min:
        fp_note = "; ".join(x for x in (fp_note.strip("; "), "minimum: the disk support's (need_min=False)") if x)
        return fp_max, exact_min, (e1, err_min), fp_note, cf
    return fp_max, max(fp_min, exact_min), (e1, e2), fp_note, cf


def fence_alignment(part, orientation, fence_angle, mu_c, support: str = "disk", mu_min=None, cm=None,
                    rtol: float = 1e-6, contact_vertex: int | None = None, workers: int = 1,
                    cell: float | None = None, need_min: bool = True) -> AlignmentBound:
    """Guaranteed fence advance to align a polygonal part pushed at one corner (section 4).

    Parameters
    ----------
    part : (n, 2) array_like or shapely Polygon
        The part in its own frame.
    orientation : float
        The part's ccw rotation (radians) in the frame where the fence moves along +x.
    fence_angle : float
        α ∈ (0, π): angle of the fence's front edge with its line of motion.
    mu_c : float or (float, float)
        Pusher-part friction: a number m means [0, m] (or [mu_min, m]), or an interval.
    support : {"disk", "footprint"}
        Support region for the headline bound ``max_push_distance``: the
        circumscribed disk (the paper's) or the part's own footprint
        (computed only when requested; its COR loci go through LPs).
    mu_min : float, optional
        Lower end of the friction interval when ``mu_c`` is a number.
    cm : (float, float), optional
        Centre of mass in the part frame (default: area centroid); must lie in the part.
    rtol : float
        Relative tolerance of the quadrature (the footprint bound uses
        ``max(rtol, 1e-4)``).
    contact_vertex : int, optional
        Hull vertex (index into the part's convex hull, counter-clockwise) that touches the
        fence, for an ``orientation`` where two vertices touch it (an edge flush) and the
        part turns about the given one. Default: the vertex the fence meets first.
    workers : int
        Processes for the quadrature nodes of a non-disk support searched one sketch at a time
        (:class:`_Integrand`, forked on Linux by :func:`primitives.numerics.parallel.fork_map`).
        The footprint bound's tracked integrand evaluates its nodes in order, each warm-started from
        the nearest one before it; its maximum and minimum are integrated apart, in two processes
        when ``workers > 1``. The result is the same for any value. Default 1 (no process is started).
    cell : float, optional
        Split the integrals at a grid of collision angles ``β_final - k cell`` (radians) that depends
        only on the part, the contact vertex, the fence angle and the friction, not on the start: the
        integral over each cell is cached, so another start in the same vertex phase (a search over
        push directions, the steps of a plan) computes only its head ``[β_initial, first grid point]``.
        The bound is the sum, each piece with its own error (no less sound, a little more padding).
        Default None: one integral.
    need_min : bool
        False when only the maximum is wanted: where a pure translation is possible from the start range
        (the maximum is infinite, decided in closed form by :func:`translation_betas` before any
        quadrature) the disk bound then returns at once; elsewhere only the maximum's integral is
        error-controlled. Either way ``exact_min`` is the trivial lower bound 0 instead of its integral
        (except with the footprint support next to a translation, where the disk's minimum is integrated
        for ``footprint_min``); the footprint bound (``support="footprint"``) searches only the largest advance
        rate at each node and reports the disk's minimum as ``footprint_min``. Default True.

    Returns
    -------
    AlignmentBound

    Raises
    ------
    InputError
        Bad polygon (``part``), CM outside the part (``cm``), NaN/inf
        ``orientation``, ``fence_angle`` outside (0, π), negative or reversed
        friction (``mu_c``/``mu_min``), unknown ``support``, bad ``rtol``, ``workers`` not a positive integer,
        ``cell`` not a positive number.

    Notes
    -----
    The exact maximum integrates, over β from first contact to alignment, the
    advance rate ``((c − r)·α̂)/sin α`` maximised over the exact COR sketch of
    the whole friction interval (:func:`primitives.mechanics.sketch.cor_sketch`
    with the interval), with adaptive Gauss-Kronrod quadrature (G7-K15, break
    points at the eq. 6 transitions) and padded by the summed |K15 − G7|
    error estimate plus the sketch's stated extreme error. Motion is not
    monotone in μ, so nothing is evaluated at μ_max alone.

    Example
    -------
    >>> import math
    >>> r = fence_alignment([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], 0.3, math.pi / 2, 0.2)
    >>> r.guaranteed, r.exact_min <= r.exact_max
    (True, True)

    References
    ----------
    Peshkin & Sanderson (1986), Part 2, section 4 (eqs. 4-15, figures 4-1 to 4-8).
    """
    if support not in ("disk", "footprint"):
        raise InputError("support", f"must be 'disk' or 'footprint', got {support!r}")
    rtol = check_finite(rtol, "rtol")
    if not (0 < rtol < 1):
        raise InputError("rtol", f"must lie in (0, 1), got {rtol}")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError("workers", f"must be a positive integer, got {workers!r}")
    if cell is not None:
        cell = check_finite(cell, "cell")
        if not cell > 0:
            raise InputError("cell", f"must be positive (radians), got {cell}")
    theta = check_finite(orientation, "orientation")
    alpha = _check_alpha(fence_angle)
    mu = _friction_interval(mu_c, mu_min)
    g = fence_geometry(part, cm)
    a = g.radius
    try:
        fe = flush_edges(g, theta, alpha, contact=contact_vertex)
    except InputError as exc:
        if exc.field != "contact":
            raise
        raise InputError("contact_vertex", exc.reason) from None
    k = int(fe.contact)
    beta0 = float(fe.beta)
    ct, st = math.cos(theta), math.sin(theta)
    hv = g.hull[k]
    c = (float(ct * hv[0] - st * hv[1]), float(st * hv[0] + ct * hv[1]))
    cnorm = math.hypot(*c)
    common = dict(contact_vertex=k, contact=c, support=support, mu=mu, fence_angle=alpha, orientation=theta,
                  radius=a, cm=g.cm)

    def aligned(edge):
        z = Bound(0.0, Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.EXACT, "an edge is already flush")
        return AlignmentBound(0.0, 0.0, 0.0 if support == "footprint" else math.nan,
                              0.0 if support == "footprint" else math.nan, 0.0, 0.0, math.nan, math.nan,
                              beta0, beta0, (), aligned_edge=edge, candidate_edges=(edge,), rotation_sense="cw",
                              mirrored=False, guaranteed=True, bounds={"exact_max": z, "exact_min": z,
                                                                       "max_push_distance": z},
                              message="already aligned", n_sketches=0, **common)

    # already flush: nothing to do (with a named contact vertex, only if the part turns towards the
    # flush edge -- it may turn about that vertex away from it)
    flush_cw, flush_ccw = float(fe.cw_rotation) <= 1e-12, float(fe.ccw_rotation) <= 1e-12
    if contact_vertex is None and (flush_cw or flush_ccw):
        return aligned(int(fe.cw_edge) if flush_cw else int(fe.ccw_edge))

    # the rotation sense at first contact: from the friction cone alone when it does not straddle the
    # CM (voting theorem), else from the sketch
    sense = unanimous_sense(c, alpha, mu)
    if sense is None:
        sense = _disk_sense(c, alpha, mu, a)
    if (sense == "cw" and flush_cw) or (sense == "ccw" and flush_ccw):
        return aligned(int(fe.cw_edge) if sense == "cw" else int(fe.ccw_edge))
    if sense not in ("cw", "ccw"):
        edges = (int(fe.cw_edge), int(fe.ccw_edge))
        inf = Bound(math.inf, Guarantee.EXACT_NUMERIC, False, 0.0, ErrorDirection.CONSERVATIVE,
                    "rotation sense not determined: either hull neighbour may end flush")
        zero = Bound(0.0, Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.CONSERVATIVE, "trivial lower bound")
        return AlignmentBound(math.inf, 0.0, math.inf if support == "footprint" else math.nan,
                              0.0 if support == "footprint" else math.nan, math.nan, math.nan, math.nan, math.nan,
                              beta0, math.nan, (), aligned_edge=-1, candidate_edges=edges, rotation_sense=sense,
                              mirrored=False, guaranteed=False,
                              bounds={"exact_max": inf, "exact_min": zero, "max_push_distance": inf},
                              message=f"rotation sense is {sense!r}: the aligned edge is not certain", n_sketches=1,
                              **common)

    mirrored = sense == "ccw"
    if mirrored:
        alpha_c = math.pi - alpha
        b0, b1 = -beta0, -beta0 + float(fe.ccw_rotation)
        edge = int(fe.ccw_edge)
    else:
        alpha_c = alpha
        b0, b1 = beta0, float(fe.cw_beta_final)
        edge = int(fe.cw_edge)
    nu = (math.atan(mu[0]), math.atan(mu[1]))
    trans = _intervals_meet(b0, b1, translation_betas(alpha_c, nu))

    # (3) and (5): exact, disk support
    # with a translation possible the maximum is infinite: only the minimum's integral is controlled
    if trans and not need_min and support == "disk":
        # the maximum is infinite (a translation is possible) and the minimum is not wanted: no quadrature
        q, flags, ext_err, count = _Quad((math.inf, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), 0, True, ()), \
            frozenset(), 0.0, 0
    else:
        # need_min=False without a translation: only the maximum's integral is controlled, so a minimum
        # whose extremal part keeps changing cannot exhaust the budget and void a converged maximum
        q, flags, ext_err, count = _exact_disk_cells(cnorm, b0, b1, alpha_c, mu, a, float(rtol), bool(trans),
                                                     cell, only_max=not (trans or need_min))
    n_sk = 1 + count
    notes = []
    if trans or flags or not q.converged or not math.isfinite(q.values[0]):
        exact_max = math.inf
        err_max = 0.0
        reason = "pure translation possible" if (trans or "translation" in flags) else \
            ("rotation sense changes during the push" if any(f.startswith("sense") for f in flags)
             else "advance-rate integral did not converge (diverges)")
        notes.append(reason)
    else:
        err_max = q.errors[0] + _pad(q.values[2], q.errors[2]) + 4 * np.finfo(float).eps * abs(q.values[0])
        exact_max = q.values[0] + err_max
    err_min = q.errors[1] + _pad(q.values[3], q.errors[3]) + 4 * np.finfo(float).eps * abs(q.values[1])
    exact_min = max(0.0, q.values[1] - err_min) if math.isfinite(q.values[1]) else 0.0
    if not (trans or need_min):
        exact_min, err_min = 0.0, 0.0          # not integrated to a bound (need_min=False): the trivial one
    exact_max, exact_min, err_max, err_min = float(exact_max), float(exact_min), float(err_max), float(err_min)
    guaranteed = math.isfinite(exact_max)

    # (4) footprint
    fp_max = fp_min = math.nan
    fp_err = (math.nan, math.nan)
    fp_note = ""
    if support == "footprint":
        ct0, st0 = math.cos(theta), math.sin(theta)
        pv = g.vertices @ np.array([[ct0, -st0], [st0, ct0]]).T
        if mirrored:
            pv = pv * np.array([1.0, -1.0])
        poly0 = tuple((float(x), float(y)) for x, y in pv)
        fp_max, fp_min, fp_err, fp_note, cf = _footprint_bounds(
            poly0, cnorm, b0, b1, alpha_c, mu, a, rtol, workers, guaranteed, (exact_max, exact_min, err_max, err_min),
            cell, need_min=need_min)
        n_sk += cf

    # (1) and (2): the paper's numbers at μ_c = μ_max
    pa, pieces = paper_distance(b0, b1, alpha_c, nu[1], cnorm, a, corrected=False)
    pb, _ = paper_distance(b0, b1, alpha_c, nu[1], cnorm, a, corrected=True, form="eq12")
    pa_lo, _ = paper_distance(b0, b1, alpha_c, nu[0], cnorm, a, corrected=False)
    trans_b = tuple(sorted(t for v in (nu[1],) for phi in (alpha_c + v, alpha_c - v)
                           for t in transition_betas(phi, cnorm, a) if b0 < t < b1))
    pa, pb, pa_lo, fp_max, fp_min = float(pa), float(pb), float(pa_lo), float(fp_max), float(fp_min)
    e_pa, e_pb = _rel(pa, exact_max), _rel(pb, exact_max)

    regimes = ", ".join(f"{math.degrees(x0):.2f}-{math.degrees(x1):.2f} deg {r}" for x0, x1, r in pieces)
    bounds = {
        "exact_max": Bound(exact_max, Guarantee.EXACT_NUMERIC, guaranteed, err_max, ErrorDirection.CONSERVATIVE,
                           "disk support; max of ((c-r).a)/sin a over the exact COR sketch of the friction "
                           f"interval, G7-K15 quadrature ({q.n_eval} sketches), padded up"
                           + (f"; {'; '.join(notes)}" if notes else "")),
        "exact_min": Bound(exact_min, Guarantee.EXACT_NUMERIC, True, err_min, ErrorDirection.CONSERVATIVE,
                           "disk support; min advance rate over the sketch, padded down" if need_min
                           or (trans and count) else "trivial lower bound: the minimum was not asked for "
                           "(need_min=False)"),
        "paper_approx": Bound(pa, Guarantee.APPROXIMATION, False, 0.0, ErrorDirection.UNKNOWN,
                              f"eqs. 5-10 at mu_c={mu[1]:g} (tip line, eq. 4); regimes: {regimes}; "
                              f"signed error vs exact_max {e_pa:+.4f}; at mu_c={mu[0]:g}: {pa_lo:.6g}"),
        "paper_bound": Bound(pb, Guarantee.PAPER_BOUND, False, 0.0, ErrorDirection.UNKNOWN,
                             f"eqs. 8+13 (slipping) and 10 + integral of eq. 15 (sticking), s = a^4/r^3 (eq. 12), "
                             f"mu_c={mu[1]:g}; signed error vs exact_max {e_pb:+.4f}"),
    }
    if support == "footprint":
        bounds["footprint_max"] = Bound(fp_max, Guarantee.EXACT_NUMERIC, guaranteed and math.isfinite(fp_max),
                                        fp_err[0], ErrorDirection.CONSERVATIVE,
                                        "footprint support (LP-based loci); " + fp_note)
        bounds["footprint_min"] = Bound(fp_min, Guarantee.EXACT_NUMERIC, True, fp_err[1],
                                        ErrorDirection.CONSERVATIVE, "footprint support, padded down" if need_min
                                        else "the disk support's minimum (need_min=False), a lower bound for "
                                        "the footprint too")
    bounds["max_push_distance"] = bounds["footprint_max" if support == "footprint" else "exact_max"]
    bounds["min_push_distance"] = bounds["footprint_min" if support == "footprint" else "exact_min"]
    msg = "; ".join(notes) if notes else "ok"
    return AlignmentBound(exact_max, exact_min, fp_max, fp_min, pa, pb, float(e_pa), float(e_pb), float(b0), float(b1),
                          trans_b,
                          aligned_edge=edge, candidate_edges=(edge,), rotation_sense=sense, mirrored=mirrored,
                          guaranteed=guaranteed, bounds=bounds, message=msg, n_sketches=n_sk, **common)


def rate_profile(result: AlignmentBound, betas=None, n: int = 121):
    """Advance rates along the push of ``result`` (for plots and tests).

    Returns a dict of arrays over β (clockwise problem): ``beta``, ``max``
    and ``min`` (exact, disk support, from the sketch), ``paper`` (eqs. 7/9)
    and ``paper_bound`` (eqs. 11/9+15), all at μ_max for the paper.
    """
    b0, b1 = result.beta_initial, result.beta_final
    if betas is None:
        betas = np.linspace(b0, b1, n)
    betas = np.asarray(betas, dtype=float)
    f = _Integrand(result.contact_norm, result.alpha_canonical, result.mu, lambda b: Disk(result.radius))
    vals = np.array([f(float(b)) for b in betas])
    nu = math.atan(result.mu[1])
    return {
        "beta": betas, "max": vals[:, 0], "min": vals[:, 1],
        "paper": paper_rate(betas, result.alpha_canonical, nu, result.contact_norm, result.radius),
        "paper_bound": paper_rate(betas, result.alpha_canonical, nu, result.contact_norm, result.radius,
                                  corrected=True),
    }
