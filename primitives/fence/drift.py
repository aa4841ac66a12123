"""Guaranteed tangential drift of a part pushed by a fence, over its rotation (vertex) phases.

A fence push (:class:`primitives.fence.push.FencePush`) moves a polygonal part in two kinds of
phase: *vertex phases*, in which the part turns about a hull vertex touching the fence until an
edge lies flush (the push distance of :func:`primitives.fence.alignment.fence_alignment`), and the
*flush phase*, in which it translates with the fence. This module bounds the displacement of the
part's centre of mass (CM) **along the fence direction** ``α̂`` over the vertex phases of every
start of a belief, for every support distribution inside the circumscribed disk and every friction
in the interval, the same way the push distance is bounded. The displacement is the one
:class:`~primitives.fence.push.FencePush` adds to the belief's tangential coordinates (its
"tangential drift"): in the frame in which the fence moves along +x (the table's frame turned by the
push direction), not in the moving fence's frame; the fence's own tangential motion ``T cos α``
is added separately to the fence length.

Derivation (the clockwise problem of :mod:`primitives.fence.alignment`)
------------------------------------------------------------------------
Sketch frame: the CM is the origin, the fence moves along **+x**, its front edge has direction
``α̂ = (cos α, sin α)`` and unit normal ``n = (sin α, −cos α)`` into the part; the contact is
``c = |c|(−cos β, sin β)`` and the part turns clockwise, ``dθ = −dβ`` (counter-clockwise starts
are mirrored, which reverses the sign along ``α̂``). During a vertex phase the instantaneous
motion is a rotation about a COR ``r`` of the COR sketch of the contact (Part 2, section 3: the
sticking locus on the sticking line ``x = c_x``, the up- and down-slipping loci, figures 3-2 to
3-6), the support inside the disk of radius ``a`` (eq. 1 bounds its loci). A rotation ``dθ`` about
``r`` moves the CM by ``dθ·perp(0 − r) = dβ·perp(r)`` (``perp(v) = (−v_y, v_x)``), so per unit
``β`` the CM moves along ``α̂`` by ``perp(r)·α̂ = n·r``::

    dt/dβ = n·r = n·c + n·(r − c),                                      (drift rate)

linear in the COR, like the advance rate ``((c − r)·α̂)/sin α`` (which is eq. 4 on the sticking
line). The first term is the rotation of the CM about the contact, ``n·c = −|c| sin(α + β)``,
integrated in closed form: ``|c| [cos(α + β₁) − cos(α + β₀)]``. The second is the contact's own
motion along ``α̂``: with a sticking COR the contact moves with the fence, ``cos α`` times the
advance rate; with a slipping one it slides up or down the fence (both directions are covered, as
the extremes are over the whole sketch). Over a phase from ``β₀`` to ``β₁``, for every support
and friction::

    C + ∫ min_r n·(r − c) dβ  ≤  Δt  ≤  C + ∫ max_r n·(r − c) dβ,     C = |c| [cos(α+β₁) − cos(α+β₀)],

the extremes taken over the exact sketch of the whole friction interval. They are those of the
linear functional ``w·r`` with ``w = n``, computed by
:func:`primitives.mechanics.sketch.batch.linear_extremes` and integrated by the quadrature of
:func:`primitives.fence.alignment._integrate` (the same adaptive Gauss-Kronrod rule, splitting at
changes of the extremal part, translation poles in a log variable), padded by its error estimate
and the sketches' stated extreme errors.

Starts, chains and the flush phase
----------------------------------
A start farther from its final edge passes through every nearer one (within a piece of the push
map the part turns one way, and the configuration depends on the orientation only). For the
covered starts ``β_s ∈ [β₀, β₀ + Δ]`` of a piece, ``C`` is bounded by its exact extremes over
``β_s``, and the contact term from ``β_s`` differs from the one from ``β₀`` by
``∫_{β₀}^{β_s} n·(r − c)``, whose extremes are at least those of a sticking COR, ``cos α`` times a
non-negative advance rate (a sticking COR lies below the contact in the clockwise problem); the
advance over ``[β₀, β_s]`` is at most the phase's guaranteed push distance ``D``. So the upper
bound gains ``max(0, κ − cos α)·D`` and the lower bound loses ``max(0, cos α − κ)·D`` when
``Δ > 0`` (nothing for a single start; ``κ`` is the flush phase's share, see :func:`phase_drift`
and :func:`fence_drift`). This needs a sticking locus at every ``β``: it is checked at every node,
and a sketch without one (μ = 0, or some contacts nearly level with the CM) makes the bound for a
range of starts unavailable. Later vertex phases of a chain
(the part rolls over an edge onto the next vertex, as in
:meth:`~primitives.fence.push_map.FencePushMap.max_push_distance`) start at a flush orientation and
add their own intervals. The flush phase (translation at ``tan φ*`` per unit normal advance) is
added by the caller. The disk support contains every footprint support, so the bound holds for
the footprint too.

References
----------
Peshkin, M. A. and Sanderson, A. C., *The Motion of a Pushed, Sliding Object, Part 2: Contact
Friction*, 1986, section 3 (the COR sketch, figures 3-2 to 3-6), section 4 (eq. 4, the push
distance), eq. 1 (the disk support's loci).
"""
from __future__ import annotations

import functools
import math

import numpy as np

from ..arcs import ArcSet
from ..errors import InputError
from ..geometry import Disk
from .alignment import _ext_value, _Integrand, _integrate, _nearby_pole, fence_alignment
from .push_map import FencePushMap

__all__ = ["fence_drift", "phase_drift", "rotation_drift"]

class _DriftIntegrand(_Integrand):
    """Extremes of ``w·(c − r)/sin α`` with ``w = n + κ α̂/sin α`` over the disk COR sketch.

    The parent's machinery with another linear functional: its rows ``(w·c − min w·r)/sin α`` and
    ``(w·c − max w·r)/sin α``. With ``κ = 0`` they are ``−min n·(r − c)/sin α`` and
    ``−max n·(r − c)/sin α`` (the contact term of the drift rate); with ``κ ≠ 0`` the advance rate
    ``κ·α̂·(c − r)/sin α`` is subtracted from the drift rate (the flush phase's share, see
    :func:`phase_drift`). Records ``"nostick"`` in :attr:`flags` where a sketch has no sticking locus
    (the start-range argument of the module needs one).
    """

    def __init__(self, cnorm, alpha, mu, a, kappa: float = 0.0):
        super().__init__(cnorm, alpha, mu, lambda b: Disk(a), disk_radius=a)
        sa = math.sin(alpha)
        self.ah = np.array([sa, -math.cos(alpha)]) + kappa / sa * np.array([math.cos(alpha), sa])

    def _batch_row(self, beta):
        ext, i = self._batch[beta]
        if not np.all(np.isfinite(ext.stick[i])):
            self.flags.add("nostick")
        return super()._batch_row(beta)

    def __call__(self, beta):
        if beta in self._batch:
            return self._batch_row(beta)
        sk = self.sketch(beta)
        if getattr(sk, "translation_possible", False):
            self.flags.add("translation")
            self.modes[beta] = ("translation", "translation")
            return (math.inf, 0.0, 0.0, 0.0)
        sense = getattr(sk, "rotation_sense", "cw")
        if sense != "cw":
            self.flags.add(f"sense:{sense}")
            self.modes[beta] = ("none", "none")
            return (math.inf, 0.0, 0.0, 0.0)
        st = getattr(sk, "stick", None)
        if st is None or not np.all(np.isfinite(st)):
            self.flags.add("nostick")
        ca = float(self.contact(beta) @ self.ah)
        best = None
        for src in self.sources:
            s = sk if src == "int" else self.sketch(beta, src)
            e_lo, e_hi = s.extreme_linear(self.ah, maximize=False), s.extreme_linear(self.ah, maximize=True)
            (lo, elo), (hi, ehi) = _ext_value(e_lo), _ext_value(e_hi)
            row = ((ca - lo) / self.sa, (ca - hi) / self.sa, elo / self.sa, ehi / self.sa,
                   getattr(e_lo, "mode", "?") + "|" + src, getattr(e_hi, "mode", "?") + "|" + src)
            if best is None:
                best = list(row)
            else:
                if row[0] > best[0]:
                    best[0], best[2], best[4] = row[0], row[2], row[4]
                if row[1] < best[1]:
                    best[1], best[3], best[5] = row[1], row[3], row[5]
        self.ext_err = max(self.ext_err, best[2], best[3])
        self.modes[beta] = (best[4], best[5])
        return tuple(best[:4])


def _cos_range(x0: float, x1: float) -> tuple[float, float]:
    """Exact (min, max) of ``cos`` over ``[x0, x1]``."""
    vals = [math.cos(x0), math.cos(x1)]
    k = math.ceil(x0 / math.pi)
    while k * math.pi <= x1:
        vals.append(1.0 if k % 2 == 0 else -1.0)
        k += 1
    return min(vals), max(vals)


@functools.lru_cache(maxsize=4096)
def _contact_integral(cnorm: float, b0: float, b1: float, alpha: float, mu: tuple[float, float], a: float,
                      rtol: float, kappa: float):
    """``(upper, lower, nostick)``: guaranteed bounds on ``∫ [n·(r − c) − κ·α̂·(c − r)/sin α] dβ`` over
    ``[b0, b1]`` (every COR path in the sketches) and whether a node's sketch had no sticking locus, or
    None where the quadrature gives none."""
    f = _DriftIntegrand(cnorm, alpha, mu, a, kappa)
    q = _integrate(f, b0, b1, rtol, 1e-12 * a, 2000, _nearby_pole(b0, b1, alpha, mu), comps=(0, 1), nodes=15)
    nostick = "nostick" in f.flags
    if (f.flags - {"nostick"}) or not q.converged or not (math.isfinite(q.values[0]) and math.isfinite(q.values[1])):
        return None
    eps = 4 * np.finfo(float).eps
    # component 0 integrates -min(...)/sin a (its error pads it up), component 1 -max(...)/sin a
    e0 = q.errors[0] + abs(q.values[2]) + q.errors[2] + eps * abs(q.values[0])
    e1 = q.errors[1] + abs(q.values[3]) + q.errors[3] + eps * abs(q.values[1])
    if not (math.isfinite(e0) and math.isfinite(e1)):
        return None
    sa = math.sin(alpha)
    return float(-sa * (q.values[1] - e1)), float(-sa * (q.values[0] + e0)), nostick


def phase_drift(r, spread: float = 0.0, kappa: float = 0.0, rtol: float = 1e-6) -> tuple[float, float] | None:
    """Guaranteed ``(lo, hi)`` of ``Δt − κ·x`` over one vertex phase: the CM's displacement ``Δt`` along
    ``α̂`` less ``κ`` times the fence's advance ``x`` during the phase.

    ``κ = 0`` bounds the drift itself. With ``κ`` the flush phase's drift rate per unit travel
    (:func:`fence_drift`), ``κ·T + (Δt − κ·x)`` bounds the whole push's drift: both terms are linear in
    the COR, so their sum is extremised over the sketch at each ``β`` together (tighter than adding
    the extremes of each).

    Parameters
    ----------
    r : AlignmentBound
        The phase as :func:`primitives.fence.alignment.fence_alignment` computed it (its contact,
        β range, canonical fence angle, friction, disk radius, mirroring and push distance).
    spread : float
        Width (radians, ``≥ 0``) of the range of starts: every start whose β lies in
        ``[r.beta_initial, r.beta_initial + spread]`` of the (possibly mirrored) clockwise problem.
    kappa : float
        The weight of the advance (a length per length).
    rtol : float
        Relative tolerance of the quadrature.

    Returns
    -------
    (float, float) or None
        Lower and upper bounds, along ``α̂ = (cos α, sin α)`` of the frame in which the fence moves
        along +x (lengths in the part's units), or None where no bound is available (no guaranteed
        push distance, a sketch without a sticking locus, a possible translation, a quadrature
        that does not converge).

    Examples
    --------
    >>> import math
    >>> from primitives.fence.alignment import fence_alignment
    >>> r = fence_alignment([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], 0.3, math.pi / 2, (0.1, 0.3))
    >>> lo, hi = phase_drift(r)
    >>> lo <= hi
    True

    References
    ----------
    Peshkin & Sanderson (1986), Part 2, sections 3-4 (eq. 4); the derivation is in the module docstring.
    """
    if spread < 0 or not math.isfinite(spread):
        raise InputError("spread", f"must be a finite non-negative angle, got {spread}")
    if not math.isfinite(kappa):
        raise InputError("kappa", f"must be finite, got {kappa}")
    if not r.guaranteed or not math.isfinite(r.exact_max):
        return None
    b0, b1 = float(r.beta_initial), float(r.beta_final)
    if b1 - b0 <= 0.0:
        return (0.0, 0.0)
    if r.mu[1] <= 0.0 and spread > 0.0:
        return None                        # no sticking locus at μ = 0: the start-range argument needs one
    cnorm, al = r.contact_norm, r.alpha_canonical
    k = -kappa if r.mirrored else kappa   # the mirror reverses the drift, not the advance
    ci = _contact_integral(cnorm, b0, b1, al, tuple(float(m) for m in r.mu), float(r.radius), float(rtol),
                           float(k))
    if ci is None:
        return None
    s_hi, s_lo, nostick = ci
    if nostick and spread > 0.0:
        return None
    spread = min(spread, b1 - b0)
    c_lo, c_hi = _cos_range(al + b0, al + b0 + spread)
    hi = cnorm * (math.cos(al + b1) - c_lo) + s_hi
    lo = cnorm * (math.cos(al + b1) - c_hi) + s_lo
    if spread > 0.0:
        # a sticking COR's term is (cos a - k) times a non-negative advance rate, whose integral over
        # [b0, b_s] is at most the phase's push distance
        ca, D = math.cos(al), float(r.exact_max)
        hi += max(0.0, k - ca) * D
        lo -= max(0.0, ca - k) * D
    pad = 1e-12 * max(1.0, cnorm)
    lo, hi = lo - pad, hi + pad
    return (-hi, -lo) if r.mirrored else (lo, hi)


def _chain_drift(fmap: FencePushMap, i: int, start: float, sense: int, spread: float, kappa: float):
    """Sum of the vertex-phase intervals (:func:`phase_drift`) along the chain of
    :meth:`FencePushMap.chain_phases` (the chain of the push distance)."""
    g = fmap.geometry
    tot_lo = tot_hi = 0.0
    for step, vk, theta, mu in fmap.chain_phases(i, start, sense):
        # need_min=False: the drift reads the maximum only, and the push map's own call is reused
        r = fence_alignment(g.vertices + np.array(g.cm), theta, fmap.fence_angle, mu[1], mu_min=mu[0], cm=g.cm,
                            contact_vertex=vk, need_min=False)
        d = phase_drift(r, spread if step == 0 else 0.0, kappa)
        if d is None:
            return None
        tot_lo, tot_hi = tot_lo + d[0], tot_hi + d[1]
    return tot_lo, tot_hi


def rotation_drift(fmap: FencePushMap, arcs: ArcSet, kappa: float = 0.0) -> tuple[float, float] | None:
    """Guaranteed ``(lo, hi)`` of ``Δt − κ·x`` over the vertex phases of every start in ``arcs``.

    ``Δt`` is the CM's displacement along ``α̂ = (cos α, sin α)`` (the frame in which the fence moves
    along +x), ``x`` the fence's advance during the vertex phases; ``κ = 0`` bounds the drift of the
    vertex phases. The chains of :meth:`FencePushMap.max_push_distance` (the same pieces, senses,
    vertex phases and friction sub-intervals), each phase bounded by :func:`phase_drift`; the first
    phase of a piece covers all its covered starts. Lengths in the part's units. None where a
    bound is not available.

    Examples
    --------
    >>> import math
    >>> from primitives.arcs import ArcSet
    >>> from primitives.fence.push_map import fence_push_map
    >>> m = fence_push_map([(-1, -0.5), (1, -0.5), (1, 0.5), (-1, 0.5)], math.pi / 2, (0.1, 0.3))
    >>> lo, hi = rotation_drift(m, ArcSet([(0.2, 0.2)]))
    >>> lo <= hi
    True
    """
    pm, bm, lo, hi = fmap._overlap(arcs)
    if np.any(fmap.piece_unbounded[pm]) or np.any(fmap.point_unbounded[bm]):
        return None
    out_lo, out_hi = math.inf, -math.inf
    jobs = []
    for i in np.flatnonzero(pm):
        jobs.append((int(i), float(lo[i]), float(hi[i])))
    for i in np.flatnonzero(bm & ~pm):
        # an isolated breakpoint: the end of the piece before it and the start of its own
        j = (i - 1) % fmap.n_pieces
        e_j, b_i = float(fmap.piece_ends[j]), float(fmap.breakpoints[i])
        jobs += [(int(j), e_j, e_j), (int(i), b_i, b_i)]
    for i, l_, h_ in jobs:
        b, e = fmap.breakpoints[i], fmap.piece_ends[i]
        spread = max(0.0, min(h_, e) - max(l_, b)) if h_ > l_ else 0.0
        senses = [(s, st) for s, st in ((-1, min(h_, e)), (+1, max(l_, b)))
                  if (fmap.piece_cw[i] if s < 0 else fmap.piece_ccw[i])]
        if not senses:                      # no vertex phase (flush and stable): nothing moves
            out_lo, out_hi = min(out_lo, 0.0), max(out_hi, 0.0)
        for sense, start in senses:
            d = _chain_drift(fmap, i, start, sense, spread, kappa)
            if d is None:
                return None
            out_lo, out_hi = min(out_lo, d[0]), max(out_hi, d[1])
    if not math.isfinite(out_lo):
        return 0.0, 0.0
    return out_lo, out_hi


def fence_drift(fmap: FencePushMap, arcs: ArcSet, travel: float, analytic: float,
                min_push: float) -> tuple[float, float, str]:
    """Guaranteed ``(lo, hi)`` displacement of the CM along ``α̂`` over a whole fence push, and a note.

    Vertex phases, then the flush phase, whose drift per unit of travel lies in
    ``[κ_lo, κ_hi] = [sin α tan φ_lo, sin α tan φ_hi]`` (the flush part moves along the contact
    force, :mod:`primitives.fence.push`). The flush phase's travel is at most ``T − x`` (``x`` the
    world's advance during its vertex phases), so with ``κ⁺ = max(κ_hi, 0)`` and
    ``κ⁻ = min(κ_lo, 0)``::

        κ⁻ T + min (Δt − κ⁻ x)  ≤  drift  ≤  κ⁺ T + max (Δt − κ⁺ x)

    (:func:`rotation_drift` with ``κ = κ±``). Each side is intersected with the analytic bound of
    the vertex phases, ``|Δt| ≤ analytic``, plus the flush phase over at most ``T − min_push``; both
    are sound, so is the tighter. Where the exact bound is not available the analytic one is used.

    Parameters
    ----------
    fmap : FencePushMap
    arcs : ArcSet
        The starts (fence frame).
    travel : float
        The fence's travel ``T``.
    analytic : float
        The analytic bound on ``|Δt|`` over the vertex phases.
    min_push : float
        A guaranteed minimum of the vertex phases' advance (0 is always one).

    Returns
    -------
    (float, float, str)
    """
    al = float(fmap.fence_angle)
    sa = math.sin(al)
    phi_lo, phi_hi = fmap.phi_range
    k_hi, k_lo = max(0.0, sa * math.tan(phi_hi)), min(0.0, sa * math.tan(phi_lo))
    t_fl = max(travel - min_push, 0.0)
    old_lo, old_hi = k_lo * t_fl - analytic, k_hi * t_fl + analytic
    old = f"analytic a(1/cos ν + tan ν)Δβ + tan ν sin α D = {analytic:.4g} (total [{old_lo:.4g}, {old_hi:.4g}])"
    try:
        up = rotation_drift(fmap, arcs, k_hi)
        dn = up if k_lo == k_hi else rotation_drift(fmap, arcs, k_lo)
    except InputError:
        up = dn = None
    if up is None or dn is None:
        return old_lo, old_hi, old + "; the exact bound is not available here"
    ex_lo, ex_hi = k_lo * travel + dn[0], k_hi * travel + up[1]
    note = (f"exact: the CM's motion along the fence over the vertex phases, with the flush phase's share "
            f"(primitives.fence.drift), total [{ex_lo:.4g}, {ex_hi:.4g}]; cross-check: {old}")
    return max(ex_lo, old_lo), min(ex_hi, old_hi), note
