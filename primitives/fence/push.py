"""The ``FencePush`` primitive: a straight fence sweeps a belief and aligns (or localizes) the part.

Frames
------
World frame: the table (or the conveyor belt). The **fence frame** is the
world rotated by ``-direction``: the fence moves along its +x, its front edge
makes the angle ``angle`` (α) with that motion, ``n̂ = (sin α, −cos α)`` is
the front line's normal pointing into the parts and ``α̂ = (cos α, sin α)``
runs along it (see :mod:`primitives.fence.geometry`). A part's world
orientation θ_w and its fence-frame orientation differ by ``direction``:
``θ_fence = θ_w − direction``.

Semantics of :meth:`FencePush.apply`
------------------------------------
The fence starts with its front line just behind the belief's occupancy (the
positions grown by the part's circumradius ``R``) and advances ``travel``
along ``direction``. Let ``h`` denote the front line's offset ``n̂·p``; it
grows by ``sin α`` per unit of travel.

* **Orientation.** The belief's orientation arcs go through the fence's
  orientation map (:func:`primitives.fence.push_map.fence_push_map`); the result
  is the finite set of flush orientations that can be reached.
* **Required travel.** A part with CM offset ``n̂·cm`` and fence offset
  (radius function) ``r(θ)`` is first touched after
  ``(n̂·cm − r(θ) − h0)/sin α``; it is aligned at most
  ``max_push_distance`` later. ``travel=None`` uses the least travel that
  guarantees both for every state of the belief.
* **Normal coordinate.** At the end every part lies flush on one of the
  possible edges ``e`` against the final front line, so
  ``n̂·cm = h_final + height_e`` exactly: a finite set of lines.
* **Tangential coordinate** (along α̂). Bounded by three facts, derived here:

  1. *The CM never outruns the fence.* Quasi-static power balance: the
     table dissipates ``P = μ_s ∫ p |v(w)| ≥ μ_s |∫ p v(w)| = μ_s |v_cm|``
     (the support's centroid is the CM), and ``P = f·v_c ≤ f·v_fence ≤
     |f| |v_fence|`` (contact friction opposes the slip, so ``f·(v_c −
     v_fence) ≤ 0``), with ``|f| ≤ μ_s`` (the table's friction force is at
     most ``μ_s`` times the weight). Hence ``|v_cm| ≤ |v_fence|`` for every
     support distribution and every μ: the CM moves at most the fence travel.
  2. *Flush phase.* An aligned part translates; its velocity is parallel to
     the contact force, at angle φ* from n̂ (see :mod:`primitives.fence.push_map`),
     with normal speed ``sin α`` per unit travel, so it drifts
     ``sin α·tan φ*`` per unit travel along α̂: between 0 (frictionless
     sliding) and ``cos α`` (sticking), over φ* ∈ [phi_lo, phi_hi].
  3. *Rotation phase.* Per unit rotation the CM moves ``−(n̂·r) dθ`` along
     α̂ (r the COR); this is linear in r (the sketch's ``extreme_linear``
     with ``w = n̂``). Without integrating sketches we bound it in closed
     form: for any COR of a force f (unit f̂, at angle |φ| ≤ ν from n̂) and
     support inside the circumscribed disk, ``r·f̂`` is a positively weighted
     mean of the support points' ``w·f̂`` (balance of the force component
     normal to f), so ``|r·f̂| ≤ a``; writing the fence advance rate as
     ``A = ((c − r)·α̂)/sin α ≥ 0`` gives
     ``|n̂·r| ≤ a/cos ν + tan ν·(a + A sin α)``. Integrating,
     ``|Δt_rot| ≤ a(1/cos ν + tan ν)·Δβ + tan ν·sin α·D`` with Δβ the total
     rotation and D the advance during it, and never more than ``D`` (fact 1).
     This analytic bound is kept as a cross-check; the reported drift is the
     exact one of :mod:`primitives.fence.drift` where it is available (the
     integral over β of the extremes of ``n̂·r`` over the COR sketch, phase by
     phase along the push map's chains, with the flush phase's share
     ``sin α tan φ*`` of the travel the vertex phases leave), intersected with
     the analytic one (both are sound).

  At μ = 0 (and for every μ when α = 90°) the flush drift vanishes; at μ = 0
  the rotation term is ``a·Δβ``.
* **Disks** (``belief.is_disk``): the contact normal passes through the
  centre, so ``n̂·v_cm = n̂·v_contact = sin α`` per unit travel; with fact 1,
  ``|v_t| ≤ sqrt(1 − sin²α) = |cos α|``. For α = 90° the tangential
  coordinate is therefore **unchanged for every μ** (in agreement with the
  sketch: the sticking line x = c_x only touches the disk at the contact, so
  the sticking locus reduces to the translation at infinity); for slanted
  fences it drifts by at most ``travel·|cos α|`` (and exactly 0 at μ = 0,
  when the force is along n̂ through the centre and the disk translates
  along n̂). The normal coordinate ends at ``h_final + a``.

Failures: a belief containing starts from which a pure translation (or
endless rolling) is possible gives ``Status.UNBOUNDED``; a given ``travel``
below the guaranteed travel, or a ``fence_length`` too short to keep every
contact on the fence, gives ``Status.INFEASIBLE``. A push distance that
cannot be computed (the COR sketch machinery missing) gives ``UNBOUNDED``.

Conveyor convention (:meth:`FencePush.candidates`)
--------------------------------------------------
The belt moves along world +x; in the belt's frame a fixed fence moves along
−x, so ``direction = π``. A fence at angle γ ∈ (0, π/2] to the belt,
anchored on the **left** side (+y) and slanting downstream towards the
right, has ``angle = π − γ``; its mirror image anchored on the **right**
side (−y) has ``angle = γ``. (With ``direction = π`` the fence frame is the
belt frame turned half a turn; its front normal ``n̂`` is, in the belt
frame, ``(−sin γ, −cos γ)`` for a left fence and ``(−sin γ, cos γ)`` for a
right fence: facing upstream and towards the belt's centre line.)

References
----------
Peshkin & Sanderson (1986), Part 2, section 4; Goldberg (1993) for the
conveyor/fence orienting strategies.
"""
from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, fields, replace
from typing import ClassVar

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, MultiLineString, MultiPoint, Point, Polygon

from ..arcs import TWO_PI, ArcSet
from ..contract import Belief, Bound, ErrorDirection, Guarantee, OrientationMap, Outcome, Status
from ..errors import InputError
from ..geometry import check_finite, check_positive
from . import drift as _drift
from . import preview as _preview
from . import refine as _refine
from .geometry import check_fence_angle, fence_normal, fence_tangent
from .push_map import SUPPORTS, FencePushMap, _cached_map, fence_push_map

__all__ = ["FencePush", "conveyor_fence", "clear_caches"]

_SIDES = ("left", "right")


def conveyor_fence(gamma: float, side: str):
    """``(direction, angle)`` of a conveyor fence at angle γ to the belt on ``side``.

    Examples
    --------
    >>> import math
    >>> d, a = conveyor_fence(math.radians(30), "right")
    >>> d == math.pi, round(math.degrees(a), 9)
    (True, 30.0)
    >>> round(math.degrees(conveyor_fence(math.radians(30), "left")[1]), 9)
    150.0
    """
    g = check_finite(gamma, "angles")
    if not (0.0 < g <= math.pi / 2):
        raise InputError("angles", f"a conveyor fence angle to the belt must lie in (0, π/2], got {g}")
    if side not in _SIDES:
        raise InputError("sides", f"must be 'left' or 'right', got {side!r}")
    return math.pi, (math.pi - g if side == "left" else g)


def _to_fence(geom, direction):
    return affinity.rotate(geom, -direction, origin=(0.0, 0.0), use_radians=True)


def _to_world(geom, direction):
    return affinity.rotate(geom, direction, origin=(0.0, 0.0), use_radians=True)


def _proj(coords, u):
    return coords[:, 0] * u[0] + coords[:, 1] * u[1]


def _radius_function_min(fmap: FencePushMap, arcs: ArcSet) -> float:
    """Least fence offset r(θ) over the arcs. Each piece of r is |v| cos ψ with |ψ| ≤ π/2,
    concave, so the minimum lies at an arc end or at a flush orientation inside an arc."""
    g = fmap.geometry
    n = fence_normal(fmap.fence_angle)
    cand = []
    for s, e in arcs.intervals():
        cand += [s, e]
    inside = arcs.contains(fmap.edge_orientations, tol=1e-12)
    cand += list(fmap.edge_orientations[inside])
    th = np.array(cand, dtype=float)
    c, si = np.cos(th)[:, None], np.sin(th)[:, None]
    x = c * g.hull[:, 0] - si * g.hull[:, 1]
    y = si * g.hull[:, 0] + c * g.hull[:, 1]
    return float(np.min(np.max(-(x * n[0] + y * n[1]), axis=1)))


def _max_rotation(fmap: FencePushMap, arcs: ArcSet) -> float:
    """Upper bound on the total rotation from a start in ``arcs`` to its final edge."""
    pm, bm, lo, hi = fmap._overlap(arcs)
    eo = fmap.edge_orientations
    best = 0.0
    for i in np.flatnonzero(pm | bm):
        fins = set(fmap.piece_finals[i]) | (set(fmap.point_finals[i]) if bm[i] else set())
        l_, h_ = (lo[i], hi[i]) if pm[i] else (fmap.breakpoints[i], fmap.breakpoints[i])
        for f in fins:
            if fmap.piece_cw[i] or bm[i]:
                best = max(best, float(np.mod(h_ - eo[f] + 1e-12, TWO_PI)))
            if fmap.piece_ccw[i] or bm[i]:
                best = max(best, float(np.mod(eo[f] - l_ + 1e-12, TWO_PI)))
    return best


_CANDIDATES: dict[tuple, tuple] = {}


def _frozen(v):
    """A hashable, type-faithful copy of a keyword value (lists become tagged tuples)."""
    if isinstance(v, (list, tuple)):
        if all(type(x) is float for x in v):
            return (type(v).__name__, "float") + tuple(v)
        return (type(v).__name__,) + tuple(_frozen(x) for x in v)
    hash(v)
    return (type(v).__name__, v)


def _candidates_key(cls, exclude, kwargs):
    try:
        return (cls, _frozen(exclude)) + tuple(sorted((k, _frozen(v)) for k, v in kwargs.items()))
    except TypeError:  # an unhashable value: no memo
        return None


def _friction_of_angles(phi_a: float, phi_b: float, g0: float, mu: tuple[float, float]) -> tuple[float, float] | None:
    """The frictions μ in ``mu`` whose effective push angle φ*(μ) = clip(γ0, −atan μ, atan μ) lies in
    ``[phi_a, phi_b]`` (an interval: φ* is monotone in μ), or None."""
    lo, hi = mu
    if abs(g0) <= 1e-15:
        return (lo, hi) if phi_a <= 1e-12 and phi_b >= -1e-12 else None
    sgn = 1.0 if g0 > 0 else -1.0
    a, b = sorted((sgn * phi_a, sgn * phi_b))      # in terms of |φ*| = min(|γ0|, atan μ) ∈ [0, |γ0|]
    G = abs(g0)
    if b < 0.0 or a > G:
        return None
    m_lo = math.tan(max(a, 0.0)) if a < G else math.tan(G)
    m_hi = math.inf if b >= G - 1e-15 else math.tan(b)
    m_lo, m_hi = max(m_lo, lo), min(m_hi, hi)
    if m_lo > m_hi + 1e-12:
        return None
    return (0.0 if m_lo < 1e-12 else m_lo, max(m_hi, m_lo))


def _jam_friction(fmap: FencePushMap, arcs_f: ArcSet) -> dict:
    """Why a push may not end, from the starts ``arcs_f`` (fence frame): the frictions for which a
    pure translation along the fence is possible (``jam_mu``, the hull of them, or None), whether
    those starts are isolated equilibria (``jam_isolated``: φ* is one angle, so
    ``exclude_equilibria`` applies), and whether the part may instead roll without end
    (``roll``: no stable edge for some μ)."""
    pm, bm, lo, hi = fmap._overlap(arcs_f)
    g = fmap.geometry
    g0 = math.pi / 2 - float(fmap.fence_angle)
    p_lo, p_hi = fmap.phi_range
    eo = fmap.edge_orientations
    mus, roll = [], False
    for i in np.flatnonzero((pm & fmap.piece_unbounded) | (bm & fmap.point_unbounded)).tolist():
        k = int(fmap.piece_contact[i])
        on_piece = bool(pm[i] and fmap.piece_unbounded[i])
        th0, th1 = (lo[i], hi[i]) if on_piece else (fmap.breakpoints[i], fmap.breakpoints[i])
        psi0 = float(g.psi_a[k] + np.mod(th0 - eo[k] + 1e-15, TWO_PI))
        psi1 = psi0 + float(th1 - th0)
        a, b = max(min(psi0, psi1), p_lo), min(max(psi0, psi1), p_hi)
        got = _friction_of_angles(a, b, g0, fmap.mu_c) if a <= b + 1e-12 else None
        if got is not None:
            mus.append(got)
        if not (on_piece and fmap.piece_translation[i]) and got is None:
            roll = True
    out: dict = {"roll": bool(roll)}
    if mus:
        out["jam_mu"] = [min(m[0] for m in mus), max(m[1] for m in mus)]
        out["jam_isolated"] = bool(p_hi - p_lo <= 1e-15)
    else:
        out["jam_mu"] = None
        out["jam_isolated"] = False
    return out


def _degrees_text(values: Sequence[float]) -> str:
    """Angles (radians) as a short degree text: "15°–75°" for an even run, else a list."""
    d = sorted({round(math.degrees(v) % 360.0, 6) for v in values})
    if not d:
        return ""
    if len(d) == 1:
        return f"{d[0]:g}°"
    steps = {round(b - a, 6) for a, b in zip(d, d[1:])}
    if len(steps) == 1:
        return f"{d[0]:g}°–{d[-1]:g}°" + (f" (every {steps.pop():g}°)" if len(d) > 2 else "")
    return ", ".join(f"{x:g}°" for x in d)


def _fences_text(prims) -> str:
    """The fences of ``prims`` in a few words: conveyor angles to the belt, or table directions."""
    gam = [p.gamma for p in prims if getattr(p, "gamma", None) is not None]
    if gam and len(gam) == len(prims):
        return f"{_degrees_text(gam)} to the belt"
    dirs = [p.direction for p in prims]
    angs = {round(math.degrees(p.angle), 6) for p in prims}
    return f"directions {_degrees_text(dirs)} (front edge at {', '.join(f'{x:g}°' for x in sorted(angs))})"


def _kind_of(out: Outcome) -> str:
    d = out.detail or {}
    if d.get("infinite_distance"):
        return "infinite"
    if "required_fence_length" in d:
        return "length"
    if "required_travel" in d:
        return "travel"
    if "sketch" in out.message or "not available" in out.message:
        return "distance"
    return "other"


def _rot(v, ang: float) -> np.ndarray:
    c, s = math.cos(ang), math.sin(ang)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


_APPLY_MEMO: dict[tuple, tuple] = {}


def clear_caches() -> None:
    """Empty every cache of the fence primitives: memoised candidates, preview tables and orientation maps."""
    _APPLY_MEMO.clear()
    _CANDIDATES.clear()
    _preview.clear_caches()
    _cached_map.cache_clear()


def _fence_record(prim, L, need, T, h0, t_lo, t_hi, seg0, seg1, ref0, ref1, n, t_hat) -> dict:
    """``Outcome.detail["fence"]``: the fence of a push in world coordinates (``docs/plan-schema.md``).

    ``front_start``/``front_end`` are the front segment when the push starts and ends, each from its
    low end to its high end along ``tangent``; the plan's ``pusher_path`` is the path of
    ``reference_start`` -> ``reference_end``, the segment's midpoint.
    """
    d = float(prim.direction)
    c, s = math.cos(d), math.sin(d)

    def w(p):
        p = np.asarray(p, dtype=float)
        return [float(c * p[0] - s * p[1]), float(s * p[0] + c * p[1])]

    return {
        "frame": "world",
        "direction": d,
        "angle": float(prim.angle),
        "length": float(L),
        "length_source": "fence_length" if prim.fence_length is not None else "required_length + circumradius/2",
        "required_length": float(need),
        "travel": float(T),
        "normal": w(n),
        "tangent": w(t_hat),
        "front_start": [w(seg0[0]), w(seg0[1])],
        "front_end": [w(seg1[0]), w(seg1[1])],
        "reference": "midpoint of the front segment",
        "reference_start": w(ref0),
        "reference_end": w(ref1),
        "fence_frame": {"h0": float(h0), "contact_t_range": [float(t_lo), float(t_hi)]},
    }


@dataclass(frozen=True)
class FencePush:
    """A straight fence pushed through a belief (paper section 4).

    Parameters
    ----------
    direction : float
        World angle (radians) of the fence's motion.
    angle : float
        α ∈ (0, π): the fence's front edge relative to its motion (π/2: perpendicular).
    travel : float, optional
        Fence advance beyond the first possible contact with the belief's
        occupancy. None: the least travel that guarantees alignment.
    support : {"disk", "footprint"}
        Support region for the push-distance bound (the circumscribed disk, as
        in the paper, or the part's own footprint: tighter, slower).
    fence_length : float, optional
        Length of the fence's front edge. None: long enough to keep every
        possible contact on the fence throughout (computed per belief).
    side : {"left", "right"}, optional
        Conveyor bookkeeping: which side of the belt the fence is on.
    gamma : float, optional
        Conveyor bookkeeping: the fence's angle to the belt.
    exclude : float
        Radians, default 0 (off): an explicit, opt-in exclusion of unstable
        equilibria. From an orientation arc containing an unstable equilibrium
        (the line of force through the contact vertex passes through the CM)
        no finite fence guarantees alignment: at the equilibrium the part may
        translate without turning, and next to it the guaranteed push distance
        grows without bound (about logarithmically in the distance to it). So a
        fence push from "any orientation" is ``UNBOUNDED`` — at μ = 0 because
        of isolated points, at μ > 0 on a slanted fence because of whole arcs.
        Where the starts without a finite guarantee are isolated points (μ = 0,
        a friction known exactly, or a fence at 90°: φ* is one angle) the open
        ``exclude``-neighbourhood of every such equilibrium in the belief is
        removed, and the result is the push of the rest — a guarantee **for
        every start outside the excluded set**, whose measure is reported as
        the bound ``excluded_orientations`` with ``guaranteed=False`` (those
        starts are not covered) and listed in ``detail["excluded_orientations"]``.
        With a friction interval on a slanted fence nothing is excluded (the
        translating set has positive measure) and ``UNBOUNDED`` stands.

    Examples
    --------
    >>> import math, shapely
    >>> from primitives.contract import Belief
    >>> from primitives.geometry import Disk
    >>> b = Belief.make(Disk(1.0), shapely.box(0, 0, 4, 2), mu_c=0.3)
    >>> out = FencePush(direction=0.0, angle=math.pi / 2).apply(b)
    >>> out.success, round(out.belief.positions.bounds[0], 9), round(out.belief.positions.bounds[2], 9)
    (True, 4.0, 4.0)
    >>> [round(v, 9) + 0.0 for v in out.belief.positions.bounds[1::2]]   # y unchanged for every μ at α = 90°
    [0.0, 2.0]
    """

    direction: float
    angle: float = math.pi / 2
    travel: float | None = None
    support: str = "disk"
    fence_length: float | None = None
    side: str | None = None
    gamma: float | None = None
    exclude: float = 0.0

    family: ClassVar[str] = "fence_push"

    def __hash__(self):
        # the dataclass hash (of the tuple of every field), computed once per instance: a search
        # hashes each memoised candidate many times. Not pickled (string hashes are salted per process).
        h = self.__dict__.get("_hash")
        if h is None:
            names = type(self).__dict__.get("_field_names")
            if names is None:   # dataclasses.fields() costs 30 µs a call: once per class
                names = tuple(f.name for f in fields(self))
                type(self)._field_names = names
            h = hash(tuple(getattr(self, n) for n in names))
            object.__setattr__(self, "_hash", h)
        return h

    def __getstate__(self):
        state = dict(self.__dict__)
        state.pop("_hash", None)
        return state

    def __post_init__(self):
        check_finite(self.direction, "direction")
        check_fence_angle(self.angle, "angle")
        if self.travel is not None:
            t = check_finite(self.travel, "travel")
            if t < 0:
                raise InputError("travel", f"must be non-negative, got {t}")
        if self.support not in SUPPORTS:
            raise InputError("support", f"must be one of {SUPPORTS}, got {self.support!r}")
        if self.fence_length is not None:
            check_positive(self.fence_length, "fence_length")
        if self.side is not None and self.side not in _SIDES:
            raise InputError("side", f"must be 'left', 'right' or None, got {self.side!r}")
        ex = check_finite(self.exclude, "exclude")
        if ex < 0:
            raise InputError("exclude", f"must be non-negative, got {ex}")

    # --------------------------------------------------------------- contract
    def params(self) -> dict:
        d = asdict(self)
        return {k: (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v) for k, v in d.items()}

    @classmethod
    def from_params(cls, params: dict) -> FencePush:
        return cls(**params)

    @classmethod
    def candidates(cls, belief: Belief, angles: Sequence[float] | None = None,
                   sides: Sequence[str] = _SIDES, alternate: bool = False, last_side: str | None = None,
                   directions: Sequence[float] | None = None, fence_angles: Sequence[float] = (math.pi / 2,),
                   support: str = "disk", travel: float | None = None, fence_length: float | None = None,
                   exclude_equilibria: float = 0.0, **_ignored) -> Iterable[FencePush]:
        """Candidate fence pushes.

        Conveyor mode (default, ``directions`` not given): the belt moves along
        world +x; for each γ in ``angles`` (radians to the belt, default
        20°, 30°, ..., 70°) and each side in ``sides`` a fence with
        ``direction = π`` and ``angle = π − γ`` (left) or ``γ`` (right), see
        :func:`conveyor_fence`. With ``alternate=True`` only the side opposite
        ``last_side`` is proposed (both when ``last_side`` is None).

        Table mode (``directions`` given): one fence per world direction and
        per front angle in ``fence_angles`` (default perpendicular).

        ``exclude_equilibria`` (radians, in [0, 0.1]) is every candidate's
        ``exclude``. The list does not depend on the belief, and is memoised
        on the keyword arguments.
        """
        kwargs = dict(angles=angles, sides=sides, alternate=alternate, last_side=last_side, directions=directions,
                      fence_angles=fence_angles, support=support, travel=travel, fence_length=fence_length)
        key = _candidates_key(cls, exclude_equilibria, kwargs)
        hit = _CANDIDATES.get(key) if key is not None else None
        if hit is not None:
            return list(hit)
        ex = float(exclude_equilibria)
        if not (ex >= 0.0) or ex != ex or ex > 0.1:
            raise InputError("exclude_equilibria", f"must lie in [0, 0.1] rad, got {exclude_equilibria!r}")
        base = cls._candidates(**kwargs)
        out = [replace(p, exclude=ex) for p in base] if ex > 0 else list(base)
        if key is not None:
            if len(_CANDIDATES) > 1024:
                _CANDIDATES.clear()
            _CANDIDATES[key] = tuple(out)
        return out

    @classmethod
    def _candidates(cls, angles, sides, alternate, last_side, directions, fence_angles, support, travel,
                    fence_length) -> list[FencePush]:
        out: list[FencePush] = []
        if directions is not None:
            for d in directions:
                for a in fence_angles:
                    out.append(cls(direction=float(check_finite(d, "directions")), angle=float(a), travel=travel,
                                   support=support, fence_length=fence_length))
            return out
        if angles is None:
            angles = [math.radians(x) for x in range(20, 71, 10)]
        sides = tuple(sides)
        for s in sides:
            if s not in _SIDES:
                raise InputError("sides", f"must be 'left' or 'right', got {s!r}")
        if alternate and last_side is not None:
            if last_side not in _SIDES:
                raise InputError("last_side", f"must be 'left' or 'right', got {last_side!r}")
            sides = tuple(s for s in sides if s != last_side)
        for g in angles:
            for s in sides:
                d, a = conveyor_fence(g, s)
                out.append(cls(direction=d, angle=a, travel=travel, support=support, fence_length=fence_length,
                               side=s, gamma=float(g)))
        return out

    # ------------------------------------------------------------------ apply
    def fence_map(self, belief: Belief) -> FencePushMap:
        """The orientation map for this fence and the belief's part and friction."""
        return fence_push_map(belief.shape, self.angle, belief.mu_c, cm=(0.0, 0.0), support=self.support)

    def apply(self, belief: Belief) -> Outcome:
        """Guaranteed outcome of the push (see the module docstring), with the opt-in exclusion of
        unstable equilibria (``exclude``)."""
        if not isinstance(belief, Belief):
            raise InputError("belief", "must be a Belief")
        out = self._push(belief)
        if out.status is not Status.UNBOUNDED or belief.is_disk or self.exclude <= 0:
            return out
        fmap = self.fence_map(belief)
        A_f = belief.orientations.shift(-self.direction)
        split = _preview._split_equilibria(fmap, A_f, self.exclude)
        if split is None:
            return out
        eq, rem_f = split
        res = self._push(belief.with_(orientations=rem_f.shift(self.direction)))
        if res.status is not Status.OK:
            return res
        excluded = max(belief.orientations.measure - rem_f.measure, 0.0)
        bounds = dict(res.bounds)
        bounds["excluded_orientations"] = Bound(
            excluded, Guarantee.EXACT_NUMERIC, False, 0.0, ErrorDirection.EXACT,
            f"NOT covered: starts within {self.exclude:.3g} rad of {len(eq)} unstable equilibria "
            "(no finite fence guarantees them); measure in radians")
        detail = dict(res.detail)
        detail["excluded_orientations"] = [[p + self.direction - self.exclude, p + self.direction + self.exclude]
                                           for p in eq]
        return Outcome(Status.OK, res.message + f"; excluded {len(eq)} equilibrium neighbourhood(s)",
                       res.belief, res.pusher_path, res.cost, bounds, res.swept_region, res.pusher_swept, detail,
                       res.pusher_body)

    # ----------------------------------------------------- optional contract hooks
    def preview(self, belief: Belief) -> Outcome | None:
        """The exact orientation outcome, cheaply (:func:`.preview.fence_preview`), with the input's
        positions (``detail["positions"] = "input"``: where the part ends needs the push distances);
        None for disks (their ``apply`` is closed-form)."""
        return _preview.fence_preview(self, belief)

    def orientation_map(self, belief: Belief) -> OrientationMap | None:
        """The exact set-valued orientation map of this push for the belief's part and friction
        (None for a disk): the fence-frame map (:class:`.preview.FenceFrameMap`, shared by every
        direction) shifted by ``direction``. Its image of an orientation set is exactly the
        orientations :meth:`apply` returns (with the same exclusion of unstable equilibria), and
        None where ``apply`` is ``UNBOUNDED``. At μ = 0 every fence angle shares the map of the
        90° fence, shifted by ``direction + angle − π/2`` (the force is along the front normal).
        Its ``weight``, ``1/sin α``, is the fence's travel per unit advance of its front: between
        equally short plans, steeper fences push less far (and their bounds are cheaper to compute)."""
        if belief.is_disk:
            return None
        alpha = float(self.angle)
        if belief.mu_c[1] == 0.0 and alpha != math.pi / 2:
            # frictionless: the contact force is along the front normal whatever the fence's motion, so
            # the map of a fence at α is the map of a fence at 90° turned by α − 90° (the same breakpoints
            # and final edges up to rounding, 2e-15 measured; the replay applies the fence itself): every
            # fence angle shares one base map
            proxy = FencePush(0.0, math.pi / 2, support=self.support, exclude=self.exclude)
            return OrientationMap(_preview.frame_map(proxy, belief), float(self.direction) + alpha - math.pi / 2,
                                  1.0 / math.sin(alpha))
        return OrientationMap(_preview.frame_map(self, belief), float(self.direction), 1.0 / math.sin(alpha))

    @classmethod
    def explain(cls, failures) -> list[str]:
        """What went wrong with failed fence pushes (``(primitive, outcome)`` pairs), per reason, and
        what would help (the contract's ``explain`` hook).

        Examples
        --------
        >>> import math, shapely
        >>> from primitives.contract import Belief
        >>> b = Belief.make(shapely.box(-1, -0.5, 1, 0.5), shapely.Point(0, 0), mu_c=0.2)
        >>> ps = FencePush.candidates(b, angles=[math.radians(a) for a in (15, 30, 45)], sides=["right"])
        >>> print(FencePush.explain([(p, p.apply(b)) for p in ps])[0])   # doctest: +NORMALIZE_WHITESPACE
        3 may jam: every fence at 15°–45° (every 15°) to the belt may jam (a translation along the fence
        is possible for μ in [0, 0.2] from these orientations); a 90° fence (φ* = 0 for every μ, so its
        unstable equilibria are isolated and exclude_equilibria applies) or a fence angle within
        atan(μ_min) of 90° would help
        """
        jam, isolated, roll, other = [], [], [], {}
        for prim, out in failures:
            d = out.detail or {}
            if out.status is Status.UNBOUNDED and d.get("jam_mu") is not None:
                (isolated if d.get("jam_isolated") else jam).append((prim, d["jam_mu"]))
            elif out.status is Status.UNBOUNDED and d.get("roll"):
                roll.append(prim)
            else:
                key = (getattr(out.status, "value", str(out.status)), _kind_of(out))
                other.setdefault(key, []).append((prim, out))
        lines = []
        if jam:
            lo = min(m[0] for _, m in jam)
            hi = max(m[1] for _, m in jam)
            lines.append(f"{len(jam)} may jam: every fence at {_fences_text([p for p, _ in jam])} may jam (a "
                         f"translation along the fence is possible for μ in [{lo:.3g}, {hi:.3g}] from these "
                         "orientations); a 90° fence (φ* = 0 for every μ, so its unstable equilibria are isolated "
                         "and exclude_equilibria applies)"
                         + (f", a fence angle within atan(μ_min) of 90°, or μ_max below {lo:.3g}" if lo > 0 else
                            " or a fence angle within atan(μ_min) of 90°") + " would help")
        if isolated:
            ex = [p for p, _ in isolated if getattr(p, "exclude", 0.0) > 0]
            what = (f"{len(isolated)} start at an unstable equilibrium: the fences at "
                    f"{_fences_text([p for p, _ in isolated])} can translate the part from isolated orientations "
                    "(its CM on the line of force through a corner)")
            if len(ex) < len(isolated):
                what += "; exclude_equilibria > 0 (degrees) excludes their neighbourhoods as a stated assumption"
            else:
                what += ("; those orientations are whole states of the belief (left by an earlier step) and are "
                         "never excluded: another fence direction or angle would help")
            lines.append(what)
        if roll:
            lines.append(f"{len(roll)} may roll without end: no hull edge of the part is stable against the fences "
                         f"at {_fences_text(roll)} for some μ in the interval; another fence angle would help")
        for (status, kind), items in other.items():
            msg = items[0][1].message
            hint = {"travel": "a larger travel (or none: the least guaranteed travel) would help",
                    "length": "a longer fence_length (or none: long enough for every contact) would help",
                    "distance": "the push-distance machinery (COR sketches) is needed",
                    "infinite": "the bound (an integral over the COR sketch of the friction interval) diverges "
                                "for a start too near an unstable equilibrium: a larger exclude_equilibria, or a "
                                "narrower friction interval, would help"}.get(kind, "")
            lines.append(f"{len(items)} {status}: {msg}" + (f"; {hint}" if hint else ""))
        return lines

    @classmethod
    def goal_candidates(cls, belief: Belief, goal, directions: Sequence[float] | None = None,
                        fence_angles: Sequence[float] = (math.pi / 2,), support: str = "disk",
                        travel: float | None = None, fence_length: float | None = None,
                        exclude_equilibria: float = 0.0, **_ignored) -> list[FencePush]:
        """Table fences whose travel is solved for the goal region ``goal`` (the contract's
        ``goal_candidates`` hook).

        Pushing further than the least guaranteed travel ``t_req`` moves every final position line
        along the front normal ``n̂`` by ``sin α`` per unit of travel (the part is flush and
        translates with the fence; at α = 90° exactly, the tangential extent does not grow). For
        each direction and fence angle, the travel ``t_req + s`` puts the middle of the final normal
        coordinates at the middle of the goal's extent along ``n̂``, when the belief's normal extent
        fits in the goal's and ``s > 0`` (a goal behind the least travel is not reachable along that
        normal). Conveyor fences (no ``directions``) and a user-fixed ``travel`` get none.

        The travel is solved on the disk support's outcome whatever ``support`` is: the final normal
        coordinates are ``h0 + T sin α + height_e`` for the travel ``T``, whatever the support, so
        ``T = t_req + s`` is the same number with either, and the footprint's least travel is at most
        the disk's (its push distance is the least of its bounds and the disk's,
        :mod:`primitives.fence.refine`), so a travel the disk admits the footprint admits too. Its
        tangential drift at a fixed travel is at most the disk's (:func:`.drift.fence_drift`: the
        same exact drift, intersected with an analytic bound that grows with the push distance).
        So the footprint is paid for only when a candidate is applied, not to propose it; a goal that
        only the footprint's shorter least travel reaches (``s <= 0`` on the disk) is not proposed.
        """
        if directions is None or travel is not None:
            return []
        gc = np.asarray(shapely.get_coordinates(goal), dtype=float)
        if not len(gc):
            return []
        ex = float(exclude_equilibria)
        out = []
        for d in directions:
            for a in fence_angles:
                p = cls(direction=float(d), angle=float(a), support=support, fence_length=fence_length, exclude=ex)
                o = (p if support == "disk" else replace(p, support="disk"))._apply_memo(belief)
                if o.status is not Status.OK or o.belief is None:
                    continue
                n_w = _rot(fence_normal(float(a)), float(d))
                pc = np.asarray(shapely.get_coordinates(o.belief.positions), dtype=float)
                pn, gn = pc @ n_w, gc @ n_w
                if pn.max() - pn.min() > gn.max() - gn.min():
                    continue
                shift = 0.5 * (gn.max() + gn.min()) - 0.5 * (pn.max() + pn.min())
                sa = math.sin(float(a))
                s = shift / sa
                if s <= 1e-9 * max(1.0, belief.radius):
                    continue
                T = float(o.bounds["required_travel"].value) + s
                out.append(replace(p, travel=T))
        return out

    def _apply_memo(self, belief: Belief) -> Outcome:
        """:meth:`apply`, remembered for the last few (primitive, belief object) pairs (goal solving asks
        for the outcome the search then asks for again)."""
        key = (self, id(belief))
        hit = _APPLY_MEMO.get(key)
        if hit is not None and hit[0] is belief:
            return hit[1]
        out = self.apply(belief)
        if len(_APPLY_MEMO) > 512:
            _APPLY_MEMO.clear()
        _APPLY_MEMO[key] = (belief, out)
        return out

    def retreat(self, belief: Belief) -> tuple[tuple[float, float], float] | None:
        """A straight back-out that moves the fence away from every part after the push.

        Every part lies ahead of the fence's front line (``n̂·x ≥ h_final``), and the fence's
        motion ``d`` has ``d·n̂ = sin α > 0``: backing out along ``−d`` by ``R / sin α`` (``R`` the
        part's circumradius) moves the fence away from every part. The belief's occupancy
        (positions × orientations, unpaired) may straddle the front line; this is the physical
        fact that lets the pusher leave.
        """
        d = float(self.direction)
        s = math.sin(float(self.angle))
        if s <= 1e-9:
            return None
        return (-math.cos(d), -math.sin(d)), belief.radius / s

    @property
    def needs_transit(self) -> bool:
        """A conveyor fence (``side`` set) needs no pusher transit: the belt carries the part."""
        return self.side is None

    @classmethod
    def context(cls, previous) -> dict:
        """Conveyor fences alternate sides: ``candidates`` learns the side of the previous fence."""
        side = getattr(previous, "side", None) if getattr(previous, "family", None) == "fence_push" else None
        return {"last_side": side}

    def _push(self, belief: Belief) -> Outcome:
        alpha = float(self.angle)
        sa, ca = math.sin(alpha), math.cos(alpha)
        n = fence_normal(alpha)
        t_hat = fence_tangent(alpha)
        R = belief.radius
        P_f = _to_fence(belief.positions, self.direction)
        coords = np.asarray(shapely.get_coordinates(P_f), dtype=float)
        pn = _proj(coords, n)
        pt = _proj(coords, t_hat)
        pn_lo, pn_hi = float(pn.min()), float(pn.max())
        pt_lo, pt_hi = float(pt.min()), float(pt.max())
        h0 = pn_lo - R                                  # first possible contact (occupancy's back)
        lo_mu, hi_mu = belief.mu_c
        nu_max = math.atan(hi_mu)
        bounds = {}
        detail = {"fence_frame": {"normal": n.tolist(), "tangent": t_hat.tolist(), "h0": h0}}

        if belief.is_disk:
            a = R
            t_req = (pn_hi - pn_lo) / sa                # every disk touched; no alignment phase
            T = t_req if self.travel is None else float(self.travel)
            if T < t_req - 1e-12 * max(1.0, t_req):
                return Outcome.fail(Status.INFEASIBLE, f"travel {T:.6g} is below the {t_req:.6g} needed to reach "
                                    "every possible position", required_travel=t_req)
            drift = 0.0 if hi_mu == 0.0 else abs(ca) * T
            if abs(ca) < 1e-15:
                drift = 0.0
            h_final = h0 + T * sa
            lines = [(h_final + a, pt_lo - drift, pt_hi + drift)]
            finals_world = None
            bounds["max_push_distance"] = Bound(0.0, Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.EXACT,
                                                "a disk needs no alignment: it rides the fence from first contact")
            note = ("|v_t| ≤ |cos α| per unit travel (power balance + normal contact velocity)"
                    if hi_mu > 0 else "μ = 0: the disk translates along n̂, no tangential motion")
            bounds["tangential_drift"] = Bound(drift, Guarantee.EXACT_NUMERIC, True, 0.0,
                                               ErrorDirection.CONSERVATIVE, note)
            rot_note = None
        else:
            fmap = self.fence_map(belief)
            arcs_f = belief.orientations.shift(-self.direction)
            if not fmap.bounded(arcs_f):
                bad = fmap.unbounded_set()
                bad_w = [[s + self.direction, e + self.direction] for s, e in bad.intervals()]
                jam = _jam_friction(fmap, arcs_f)
                return Outcome.fail(Status.UNBOUNDED, "a pure translation (or endless rolling) along the fence is "
                                    "possible for some start in the belief: alignment is not guaranteed",
                                    unbounded_orientations=bad_w, phi_range=list(fmap.phi_range), **jam)
            # the footprint refined only where it decides the maximum (the disk's bound covers the rest)
            D = _refine.max_push_distance(fmap, arcs_f)
            if math.isnan(D):
                return Outcome.fail(Status.UNBOUNDED, "the guaranteed push distance is not available "
                                    "(COR sketch machinery missing)")
            if not math.isfinite(D):
                return Outcome.fail(Status.UNBOUNDED, "the guaranteed push distance is infinite for some start",
                                    infinite_distance=True, exclude=float(self.exclude))
            r_min = _radius_function_min(fmap, arcs_f)
            t_req = (pn_hi - r_min - h0) / sa + D
            T = t_req if self.travel is None else float(self.travel)
            if T < t_req - 1e-12 * max(1.0, t_req):
                return Outcome.fail(Status.INFEASIBLE, f"travel {T:.6g} is below the guaranteed {t_req:.6g}",
                                    required_travel=t_req, max_push_distance=D)
            edges = fmap.final_edges(arcs_f)
            g = fmap.geometry
            h_final = h0 + T * sa
            phi_lo, phi_hi = fmap.phi_range
            dbeta = _max_rotation(fmap, arcs_f)
            rot = min(D, R * (1.0 / math.cos(nu_max) + math.tan(nu_max)) * dbeta + math.tan(nu_max) * sa * D)
            d_min = fmap.min_push_distance(arcs_f)
            d_lo, d_hi, drift_note = _drift.fence_drift(fmap, arcs_f, T, rot, d_min)
            d_lo, d_hi = max(d_lo, -T), min(d_hi, T)
            lines = [(h_final + float(g.heights[e]), pt_lo + d_lo, pt_hi + d_hi) for e in edges]
            finals_world = [float(fmap.edge_orientations[e] + self.direction) for e in edges]
            guar = Guarantee.EXACT_NUMERIC
            bounds["max_push_distance"] = Bound(D, guar, True, 0.0, ErrorDirection.CONSERVATIVE,
                                                f"fence_alignment exact bound ({self.support} support), summed over "
                                                "the vertex phases of the worst start"
                                                + ("; starts whose disk-support (or coarse footprint) bound is "
                                                   "below it are covered by that bound" if self.support == "footprint"
                                                   else ""))
            bounds["min_push_distance"] = Bound(d_min, guar, True, 0.0, ErrorDirection.CONSERVATIVE,
                                                "exact minimum (disk support) from the covered start nearest its "
                                                "final edge" if d_min > 0 else
                                                "trivial lower bound (a covered start may already be flush)")
            bounds["tangential_drift"] = Bound(max(-d_lo, d_hi), guar, True, 0.0, ErrorDirection.CONSERVATIVE,
                                               "vertex phases and flush phase (sin α·tan φ* per unit "
                                               "travel); " + drift_note + "; capped by |v_cm| ≤ |v_fence|")
            bounds["max_rotation"] = Bound(dbeta, Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.CONSERVATIVE,
                                           "largest rotation from a start to its final edge")
            detail["final_edges"] = list(edges)
            detail["phi_range"] = [phi_lo, phi_hi]
            rot_note = dbeta
        bounds["required_travel"] = Bound(t_req, Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.CONSERVATIVE,
                                          "advance to reach every possible state plus the alignment distance")

        # ---- fence geometry and the region it must cover
        t_need_lo = min(l for _, l, _ in lines) - R
        t_need_hi = max(h for _, _, h in lines) + R
        t_need_lo = min(t_need_lo, pt_lo - R)
        t_need_hi = max(t_need_hi, pt_hi + R)
        sweep = T * ca                                   # tangential motion of the fence itself
        need_len = (t_need_hi - t_need_lo) + abs(sweep)
        L = need_len + 0.5 * R if self.fence_length is None else float(self.fence_length)
        if L < need_len - 1e-9 * max(1.0, need_len):
            return Outcome.fail(Status.INFEASIBLE, f"fence length {L:.6g} is below the {need_len:.6g} needed to "
                                "keep every contact on the fence", required_fence_length=need_len)
        t_ref0 = 0.5 * (t_need_lo + t_need_hi) - 0.5 * sweep
        ref0 = h0 * n + t_ref0 * t_hat                    # fence frame
        ref1 = ref0 + np.array([T, 0.0])
        seg0 = [ref0 - 0.5 * L * t_hat, ref0 + 0.5 * L * t_hat]
        seg1 = [ref1 - 0.5 * L * t_hat, ref1 + 0.5 * L * t_hat]
        path_f = LineString([ref0, ref1]) if T > 0 else LineString([ref0, ref0 + 1e-12 * t_hat])
        pusher_f = Polygon([seg0[0], seg0[1], seg1[1], seg1[0]]) if T > 0 else LineString(seg0)

        # ---- final positions (fence frame), then world
        geoms = []
        for h, l, hgh in lines:
            p0 = h * n + l * t_hat
            p1 = h * n + hgh * t_hat
            geoms.append(LineString([p0, p1]) if hgh - l > 1e-12 else Point(p0))
        if all(isinstance(x, Point) for x in geoms):
            pos_f = geoms[0] if len(geoms) == 1 else MultiPoint(geoms)
        elif all(isinstance(x, LineString) for x in geoms):
            pos_f = geoms[0] if len(geoms) == 1 else MultiLineString(geoms)
        else:
            pos_f = shapely.GeometryCollection(geoms)
        positions = _to_world(pos_f, self.direction)
        # swept region: the CM moves at most T (|v_cm| ≤ |v_fence|), the part stays ahead of the start line
        big = 4.0 * (R + T + float(np.max(np.abs(coords))) + 1.0)
        ahead = Polygon([h0 * n - big * t_hat, h0 * n + big * t_hat, (h0 + big) * n + big * t_hat,
                         (h0 + big) * n - big * t_hat])
        swept_f = P_f.buffer(T + R).intersection(ahead)
        if belief.is_disk:
            new_orient = belief.orientations
        else:
            new_orient = ArcSet.from_arcs([(t, t) for t in finals_world])
        new_belief = belief.with_(positions=positions, orientations=new_orient)
        msg = f"fence push: travel {T:.4g}"
        if finals_world is not None:
            msg += f", {len(finals_world)} possible final orientation(s)"
        detail["fence_length"] = L
        if rot_note is not None:
            detail["max_rotation"] = rot_note
        bounds["required_fence_length"] = Bound(
            need_len, Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.CONSERVATIVE,
            "least front-edge length keeping every contact on the fence: the CM's possible tangential span "
            "during the push (the start span widened by the guaranteed drift) grown by the circumradius on "
            "both sides, plus the fence's own motion T|cos α| along its line")
        detail["fence"] = _fence_record(self, L, need_len, T, h0, t_need_lo, t_need_hi, seg0, seg1, ref0, ref1,
                                        n, t_hat)
        if finals_world is not None:
            detail["pieces"] = [{"orientation": th, "edge": int(e), "positions": _to_world(g, self.direction)}
                                for th, e, g in zip(finals_world, edges, geoms)]
        return Outcome(status=Status.OK, message=msg, belief=new_belief,
                       pusher_path=_to_world(path_f, self.direction), cost=float(T), bounds=bounds,
                       swept_region=_to_world(swept_f, self.direction),
                       pusher_swept=_to_world(pusher_f, self.direction), detail=detail,
                       pusher_body=(_to_world(LineString(seg0), self.direction),
                                    _to_world(LineString(seg1), self.direction)))
