"""Attacks: simulated worlds thrown at each guaranteed number, built to approach it.

Each attack combines three kinds of worlds:

* **sampled** -- support distributions from :mod:`simulator.sampling` (uniform,
  clustered, near the extreme distributions), frictions from the stated
  interval with its two ends always included;
* **hill-climbed** -- the sampled worlds that came closest to a bound, perturbed
  (points jittered, loads re-weighted, friction moved within the interval) and
  simulated again, a few rounds;
* **worst-case policies** (:mod:`simulator.policy`) -- a support distribution
  and friction chosen afresh at every instant, by the simulator's own search
  over the extreme distributions of the COR locus, to maximise (or minimise)
  the rate the bound integrates. The guarantees hold for every distribution at
  every instant, so these worlds are admissible; they reach a bound that a
  fixed distribution can only approach.

Whether a world breaks a claim is decided by the simulator's own arithmetic
on the simulated motion and the claimed numbers (a distance against a bound,
a COR against the sketch's reported sticking interval and support values),
never by the primitive's own membership code.

The report carries the tightness reached (worst observed / bound for maxima,
bound / least observed for minima; 1 means attained) and every violation
with its full world, so it can be replayed
(:func:`simulator.replay.replay_world`).

Numerical tolerance
-------------------
A simulated quantity counts as a violation only when it passes the bound by
more than ``SIM_RTOL`` (1e-4) relative (plus ``SIM_ATOL`` times the part's
radius). Fence pushes are integrated by adaptive Gauss-Kronrod quadrature
(relative error ~1e-8 or better); point pushes by Dormand-Prince stepping
with local tolerance 1e-7, whose global error was measured at <= 2e-5
relative on encounter lengths (tests compare against tolerance 1e-10 and
against closed forms).

The bounds themselves are computed by the caller (with :mod:`primitives`) and
passed in as plain result objects (``bound=``, ``sketch=``, ``herd=``); the
simulator imports no mechanics from :mod:`primitives`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .integrate import simulate_point
from .quasistatic import Mode, solve_motion
from .sampling import _outside, balance, region, sample_supports

__all__ = ["SIM_RTOL", "SIM_ATOL", "Violation", "AttackReport", "attack_fence", "attack_push_aside",
           "attack_push_aside_outcome", "attack_herding", "attack_cor_sketch", "sample_mu", "perturb_worlds",
           "world_dict", "sample_in_region", "sketch_worlds", "herding_step_claims"]

SIM_RTOL = 1e-4
SIM_ATOL = 1e-7


@dataclass(frozen=True)
class Violation:
    """One world that broke a bound."""

    quantity: str
    observed: float
    bound: float
    world: dict[str, Any]

    def to_dict(self) -> dict:
        return {"quantity": self.quantity, "observed": self.observed, "bound": self.bound, "world": self.world}


@dataclass(frozen=True)
class AttackReport:
    """Outcome of an attack (scipy-style: ``success`` means no violation).

    Attributes
    ----------
    name : str
    n_worlds : int
        Worlds simulated (including refinement rounds).
    observed : dict
        Extreme observed values, e.g. ``{"distance_max": ..., "distance_min": ...}``.
    bounds : dict
        The bounds attacked.
    tightness : dict
        ``worst observed / bound`` for maxima and ``bound / worst observed`` for minima
        (1 means the bound is attained, > 1 would be a violation).
    violations : list of Violation
    tolerance : dict
        ``{"rtol": SIM_RTOL, "atol": ...}``.
    detail : dict
    """

    name: str
    n_worlds: int
    observed: dict[str, float]
    bounds: dict[str, float]
    tightness: dict[str, float]
    violations: list[Violation]
    tolerance: dict[str, float]
    detail: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return not self.violations

    def to_dict(self) -> dict:
        return {"name": self.name, "n_worlds": self.n_worlds, "observed": self.observed, "bounds": self.bounds,
                "tightness": self.tightness, "violations": [v.to_dict() for v in self.violations],
                "tolerance": self.tolerance, "success": self.success, "detail": self.detail}


def _mu_interval(mu_c):
    """``m`` -> ``(0, m)``; ``(lo, hi)`` kept; validated (InputError naming ``mu_c``)."""
    from primitives.errors import InputError

    if np.ndim(mu_c) == 0:
        lo, hi = 0.0, float(mu_c)
    else:
        if len(mu_c) != 2:
            raise InputError("mu_c", f"must be a number or an interval (mu_min, mu_max), got {mu_c!r}")
        lo, hi = float(mu_c[0]), float(mu_c[1])
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo < 0 or lo > hi:
        raise InputError("mu_c", f"must be a non-negative interval, got {(lo, hi)}")
    return (lo, hi)


def _need(obj, name):
    from primitives.errors import InputError

    if obj is None:
        raise InputError(name, "the bound to attack must be given (the simulator computes no bounds itself)")
    return obj


def world_dict(W, P, mu, **extra) -> dict:
    """A JSON-friendly description of one world (enough to replay it)."""
    keep = np.asarray(P) > 0
    d = {"supports": np.asarray(W)[keep].tolist(), "loads": np.asarray(P)[keep].tolist(), "mu": float(mu)}
    for k, v in extra.items():
        d[k] = v.tolist() if isinstance(v, np.ndarray) else v
    return d


def sample_mu(rng, mu_c, n: int) -> np.ndarray:
    """Frictions in ``[mu_min, mu_max]``: the two ends first, then a quarter at each end and half uniform."""
    lo, hi = mu_c
    m = rng.uniform(lo, hi, n)
    u = rng.uniform(0, 1, n)
    m = np.where(u < 0.25, lo, np.where(u < 0.5, hi, m))   # extremes often sit at an end
    m[: min(n, 2)] = [lo, hi][: min(n, 2)]
    return m


def perturb_worlds(rng, reg, W, P, mu, mu_c, scale: float):
    """Random neighbours of worlds: jittered points (kept in the region), re-weighted loads, moved friction."""
    reg = region(reg) if not hasattr(reg, "radius") else reg
    n, k, _ = W.shape
    W2 = W[:, :-1] + rng.normal(0, scale * reg.radius, (n, k - 1, 2))
    flat = W2.reshape(-1, 2)
    for _ in range(40):
        bad = _outside(reg, flat)
        if not bad.any():
            break
        flat[bad] *= 0.97
    W2 = flat.reshape(n, k - 1, 2)
    q = P[:, :-1] * np.exp(rng.normal(0, 3 * scale, (n, k - 1)))
    q = np.maximum(q, 0)
    q = np.where(q.sum(axis=1, keepdims=True) > 0, q, 1.0)
    W3, P3 = balance(rng, reg, W2, q, 0.5, 0.999)
    lo, hi = mu_c
    mu2 = np.clip(mu + rng.normal(0, scale * max(hi - lo, 1e-12), n), lo, hi) if hi > lo else mu.copy()
    return W3, P3, mu2


def _tight_max(obs, bound):
    return float(obs / bound) if bound > 0 and math.isfinite(bound) else float("nan")


def _tight_min(obs, bound):
    return float(bound / obs) if obs > 0 and math.isfinite(obs) else float("nan")




def _fence_run(shape, orientation, fence_angle, W, P, mu, a, policy=None, travel=None):
    """First-flush distances of a fence push on an unbounded fence (the quantity fence_alignment bounds)."""
    from .fence import FenceSpec, simulate_fence_push

    n = len(mu)
    V = shape.hull @ np.array([[math.cos(orientation), math.sin(orientation)],
                               [-math.sin(orientation), math.cos(orientation)]])
    nh = np.array([math.sin(fence_angle), -math.cos(fence_angle)])
    h0 = float((V @ nh).min()) - 1e-3 * a
    T = float(travel if travel is not None else 400.0 * a)
    f = FenceSpec(float(fence_angle), h0, -math.inf, math.inf, T)
    r = simulate_fence_push(shape, np.zeros((n, 2)), orientation, f, W, P, mu, support_policy=policy)
    d = np.where(r.status == 0, r.first_flush, np.nan)
    rot = np.where(np.isfinite(d), r.final_theta - orientation, np.nan)
    return d, rot


# =============================================================================== fence
def attack_fence(part, orientation: float, fence_angle: float, mu_c, n: int = 500, seed: int = 0, k: int = 8,
                 support: str = "disk", kind: str = "mixed", refine_rounds: int = 2, refine_keep: int = 16,
                 refine_size: int = 8, bound=None, tol: float = 1e-10, policies: bool = True,
                 effort: int = 1) -> AttackReport:
    """Attack :func:`primitives.fence.alignment.fence_alignment` with simulated fence pushes.

    Parameters
    ----------
    part : (m, 2) array_like
        Polygon in the frame the bound was computed in. The worlds are simulated about the bound's
        own CM (``bound.cm``, the area centroid unless the caller of ``fence_alignment`` gave one):
        the part is shifted so that this CM is the origin, as ``fence_alignment`` does.
    orientation, fence_angle : float
        As in ``fence_alignment`` (fence frame, fence moving along +x).
    mu_c : float or (float, float)
        Friction interval (a number ``m`` means ``[0, m]``).
    n : int
        Sampled worlds in the first round.
    support : {"disk", "footprint"}
        Support region of the worlds: the circumscribed disk (attacks ``exact_max``/``exact_min``)
        or the part's footprint (attacks ``footprint_max``/``footprint_min``).
    refine_rounds, refine_keep, refine_size : int
        Hill-climbing rounds, worlds kept per round, neighbours per kept world.
    policies : bool
        Add the worst-case policy worlds (largest and least advance per unit rotation at every
        orientation, :class:`simulator.policy.FencePolicy`).
    effort : int
        Scales the policies' search.

    Returns
    -------
    AttackReport
        ``observed``: ``distance_max``, ``distance_min`` (advance from first contact to the first
        flush edge); ``tightness``: ``max`` = distance_max / bound_max and ``min`` = bound_min / distance_min.
    """
    from primitives.errors import InputError

    from .policy import FencePolicy, cached_policy
    from .shape import part_shape

    mu_c = _mu_interval(mu_c)
    part = np.asarray(part, dtype=float)
    bound = _need(bound, "bound")
    cm = np.asarray(getattr(bound, "cm", (0.0, 0.0)), dtype=float)
    if cm.shape != (2,) or not np.all(np.isfinite(cm)):
        raise InputError("bound.cm", f"must be a finite point, got {getattr(bound, 'cm', None)!r}")
    part = part - cm
    shape = part_shape(part)
    a = shape.radius
    if support == "disk":
        reg = region(a)
        bmax, bmin = float(bound.exact_max), float(bound.exact_min)
    elif support == "footprint":
        reg = region(part)
        bmax, bmin = float(bound.footprint_max), float(bound.footprint_min)
    else:
        raise InputError("support", f"must be 'disk' or 'footprint', got {support!r}")
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    W, P = sample_supports(rng, reg, n, k, kind)
    mu = sample_mu(rng, mu_c, n)
    rec = {"W": [], "P": [], "mu": [], "d": [], "rot": [], "src": []}
    travel = 4 * bmax if math.isfinite(bmax) and bmax > 0 else None

    def run(W, P, mu):
        d, rot = _fence_run(shape, orientation, fence_angle, W, P, mu, a, travel=travel)
        rec["W"].append(W); rec["P"].append(P); rec["mu"].append(mu); rec["d"].append(d); rec["rot"].append(rot)
        rec["src"].append(np.full(len(mu), "sampled", dtype=object))
        return np.where(np.isfinite(d), d, np.inf)

    d = run(W, P, mu)
    cW, cP, cmu, cd = W, P, mu, d
    for rd in range(refine_rounds):
        fin = np.isfinite(cd)
        top = np.argsort(np.where(fin, -cd, np.inf))[:refine_keep]
        bot = np.argsort(np.where(fin, cd, np.inf))[:refine_keep // 2]
        pick = np.concatenate([np.repeat(top, refine_size), np.repeat(bot, refine_size)])
        W2, P2, mu2 = perturb_worlds(rng, reg, cW[pick], cP[pick], cmu[pick], mu_c, 0.05 / (rd + 1))
        d2 = run(W2, P2, mu2)
        cW = np.concatenate([cW[top], cW[bot], W2]); cP = np.concatenate([cP[top], cP[bot], P2])
        cmu = np.concatenate([cmu[top], cmu[bot], mu2]); cd = np.concatenate([cd[top], cd[bot], d2])
    pol_obs = {}
    if policies:
        for obj in ("max", "min"):
            pol = cached_policy(FencePolicy, shape, float(fence_angle), reg, mu_c, obj, effort=effort)
            dp, rp = _fence_run(shape, orientation, fence_angle, np.zeros((1, 3, 2)), np.ones((1, 3)),
                                np.zeros(1), a, policy=pol, travel=travel)
            pol_obs[obj] = float(dp[0])
            rec["W"].append(np.zeros((1, k, 2))); rec["P"].append(np.zeros((1, k))); rec["mu"].append(np.zeros(1))
            rec["d"].append(dp); rec["rot"].append(rp); rec["src"].append(np.array([f"policy-{obj}"], dtype=object))
    kmax = max(x.shape[1] for x in rec["W"])
    Wa = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]), (0, 0))) for x in rec["W"]])
    Pa = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]))) for x in rec["P"]])
    mua = np.concatenate(rec["mu"])
    da = np.concatenate(rec["d"])
    rota = np.concatenate(rec["rot"])
    src = np.concatenate(rec["src"])
    ala = np.isfinite(da)
    slack = SIM_RTOL * (abs(bmax) if math.isfinite(bmax) else 0.0) + SIM_ATOL * a
    viol = []
    guaranteed = bool(getattr(bound, "guaranteed", True))

    def wd(i):
        return world_dict(Wa[i], Pa[i], mua[i], seed=seed, index=int(i), part=part.tolist(),
                          orientation=float(orientation), fence_angle=float(fence_angle), kind="fence",
                          source=str(src[i]))

    if guaranteed and math.isfinite(bmax):
        for i in np.nonzero(~(np.where(ala, da, np.inf) <= bmax + slack))[0][:20]:
            viol.append(Violation("distance_max", float(da[i]), bmax, wd(i)))
        slack_min = SIM_RTOL * abs(bmin) + SIM_ATOL * a
        for i in np.nonzero(ala & (da < bmin - slack_min))[0][:20]:
            viol.append(Violation("distance_min", float(da[i]), bmin, wd(i)))
    dmax = float(np.max(np.where(ala, da, -np.inf))) if ala.any() else float("nan")
    dmin = float(np.min(da[ala])) if ala.any() else float("nan")
    rot_target = float(bound.beta_final - bound.beta_initial) if hasattr(bound, "beta_final") else float("nan")
    best = int(np.argmax(np.where(ala, da, -np.inf))) if ala.any() else None
    return AttackReport(
        name="fence_alignment", n_worlds=int(len(da)),
        observed={"distance_max": dmax, "distance_min": dmin,
                  "rotation_abs_max": float(np.nanmax(np.abs(rota))) if ala.any() else float("nan"),
                  "unaligned": int(np.sum(~ala)), "policy_max": pol_obs.get("max", float("nan")),
                  "policy_min": pol_obs.get("min", float("nan"))},
        bounds={"max": bmax, "min": bmin, "rotation": rot_target},
        tightness={"max": _tight_max(dmax, bmax), "min": _tight_min(dmin, bmin)},
        violations=viol, tolerance={"rtol": SIM_RTOL, "atol": SIM_ATOL * a},
        detail={"support": support, "mu_c": list(mu_c), "guaranteed": guaranteed,
                "argmax_world": wd(best) if best is not None else None})


# =============================================================================== push-aside
def _pa_bounds(bound):
    """The four push-aside numbers from a ``PushAsideBound``-like object, a mapping, or ``encounter_range``'s tuple."""
    if isinstance(bound, tuple):
        vals = [float(np.asarray(v).reshape(-1)[0]) for v in bound]
        keys = ("encounter_min", "encounter_max", "rotation_min", "rotation_max")
        return dict(zip(keys, vals))
    get = bound.get if isinstance(bound, dict) else (lambda k, d=None: getattr(bound, k, d))
    out = {k: float(get(k)) for k in ("encounter_max", "encounter_min")}
    for k in ("rotation_max", "rotation_min"):
        v = get(k, None)
        if v is not None:
            out[k] = float(v)
    return out


def attack_push_aside(beta: float, mu_c, radius: float = 1.0, n: int = 500, seed: int = 0, k: int = 8,
                      kind: str = "mixed", refine_rounds: int = 2, refine_keep: int = 12, refine_size: int = 8,
                      bound=None, tol: float = 1e-7, policies: bool = True, effort: int = 1) -> AttackReport:
    """Attack the push-aside bounds of one encounter with simulated encounters (section 5).

    The sketch frame of section 5: the disk's CM at the origin, the pusher on the
    line ``y = a sin(beta)`` moving along +x; the encounter is simulated until the
    pusher grazes the disk.

    Parameters
    ----------
    bound : PushAsideBound, mapping, or tuple
        From :func:`primitives.disk.push_aside.push_aside_bounds` (attributes or keys
        ``encounter_max``, ``encounter_min``, ``rotation_max``, ``rotation_min``) or the tuple
        ``encounter_range(beta, mu, a, rotation=True)`` returns ``(x_min, x_max, rot_min, rot_max)``
        (the path :class:`~primitives.disk.push_aside.PushAside` uses).
    policies : bool or tuple of str
        Add worst-case policy worlds for each of the four numbers (:class:`simulator.policy.PointPolicy`),
        or for the objectives listed (``"max"``, ``"min"``, ``"rotation_max"``, ``"rotation_min"``).

    Returns
    -------
    AttackReport
        ``observed``: ``encounter_max/min`` (pusher advance in contact) and
        ``rotation_max/min`` (magnitude of the disk's rotation, radians).
    """
    from .policy import PointPolicy, cached_policy

    mu_c = _mu_interval(mu_c)
    a = float(radius)
    b = _pa_bounds(_need(bound, "bound"))
    y = a * math.sin(beta)
    x0 = -a * math.cos(beta)
    path = np.array([[x0 - 2 * a, y], [x0 + max(8 * a, 2.5 * b["encounter_max"]), y]])
    reg = region(a)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    W, P = sample_supports(rng, reg, n, k, kind)
    mu = sample_mu(rng, mu_c, n)
    rec = {"W": [], "P": [], "mu": [], "len": [], "rot": [], "done": [], "src": []}

    def run(W, P, mu, policy=None, src="sampled"):
        r = simulate_point(a, path, np.zeros((len(mu), 2)), 0.0, W, P, mu, tol=tol, stop_after_first=True,
                           support_policy=policy)
        rec["W"].append(W); rec["P"].append(P); rec["mu"].append(mu)
        rec["len"].append(r.first_encounter_length); rec["rot"].append(np.abs(r.first_encounter_rotation))
        rec["done"].append(r.first_encounter_done & r.converged); rec["src"].append(np.full(len(mu), src, dtype=object))
        return r.first_encounter_length, np.abs(r.first_encounter_rotation)

    L, R = run(W, P, mu)
    cW, cP, cmu, cL, cR = W, P, mu, L, R
    for rd in range(refine_rounds):
        picks = [np.argsort(-cL)[:refine_keep], np.argsort(cL)[:refine_keep],
                 np.argsort(-cR)[:refine_keep], np.argsort(cR)[:refine_keep]]
        sel = np.unique(np.concatenate(picks))
        pick = np.repeat(sel, refine_size)
        W2, P2, mu2 = perturb_worlds(rng, reg, cW[pick], cP[pick], cmu[pick], mu_c, 0.05 / (rd + 1))
        L2, R2 = run(W2, P2, mu2)
        cW = np.concatenate([cW[sel], W2]); cP = np.concatenate([cP[sel], P2]); cmu = np.concatenate([cmu[sel], mu2])
        cL = np.concatenate([cL[sel], L2]); cR = np.concatenate([cR[sel], R2])
    if policies:
        objs = ("max", "min", "rotation_max", "rotation_min") if policies is True else tuple(policies)
        for obj in objs:
            pol = cached_policy(PointPolicy, a, mu_c, obj, effort=effort)
            run(np.zeros((1, 3, 2)), np.ones((1, 3)), np.zeros(1), policy=pol, src=f"policy-{obj}")
    kmax = max(x.shape[1] for x in rec["W"])
    Wa = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]), (0, 0))) for x in rec["W"]])
    Pa = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]))) for x in rec["P"]])
    mua = np.concatenate(rec["mu"])
    La, Ra, Da = np.concatenate(rec["len"]), np.concatenate(rec["rot"]), np.concatenate(rec["done"])
    src = np.concatenate(rec["src"])
    viol = []

    def wd(i):
        return world_dict(Wa[i], Pa[i], mua[i], seed=seed, index=int(i), beta=float(beta), radius=a,
                          kind="push_aside", source=str(src[i]))

    sl = SIM_RTOL * b["encounter_max"] + SIM_ATOL * a
    for i in np.nonzero(~(La <= b["encounter_max"] + sl) | ~Da)[0][:20]:
        viol.append(Violation("encounter_max", float(La[i]), b["encounter_max"], wd(i)))
    for i in np.nonzero(La < b["encounter_min"] - SIM_RTOL * b["encounter_min"] - SIM_ATOL * a)[0][:20]:
        viol.append(Violation("encounter_min", float(La[i]), b["encounter_min"], wd(i)))
    if "rotation_max" in b:
        rtol_r = SIM_RTOL * max(b["rotation_max"], 1e-3) + 1e-7
        for i in np.nonzero(Ra > b["rotation_max"] + rtol_r)[0][:20]:
            viol.append(Violation("rotation_max", float(Ra[i]), b["rotation_max"], wd(i)))
        for i in np.nonzero(Ra < b["rotation_min"] - rtol_r)[0][:20]:
            viol.append(Violation("rotation_min", float(Ra[i]), b["rotation_min"], wd(i)))
    obs = {"encounter_max": float(La.max()), "encounter_min": float(La.min()),
           "rotation_max": float(Ra.max()), "rotation_min": float(Ra.min())}
    tight = {"encounter_max": _tight_max(obs["encounter_max"], b["encounter_max"]),
             "encounter_min": _tight_min(obs["encounter_min"], b["encounter_min"])}
    if "rotation_max" in b:
        tight["rotation_max"] = _tight_max(obs["rotation_max"], b["rotation_max"])
        tight["rotation_min"] = _tight_min(obs["rotation_min"], b["rotation_min"])
    return AttackReport(
        name="push_aside", n_worlds=int(len(La)), observed=obs, bounds=b, tightness=tight,
        violations=viol, tolerance={"rtol": SIM_RTOL, "atol": SIM_ATOL * a},
        detail={"beta": float(beta), "mu_c": list(mu_c), "radius": a, "unfinished": int(np.sum(~Da))})


def attack_push_aside_outcome(stroke_path, radius: float, positions, final_positions, mu_c, n: int = 60,
                              seed: int = 0, k: int = 8, policies: bool = True, tol_pos: float = 1e-6,
                              effort: int = 1) -> AttackReport:
    """Attack a push-aside stroke's guaranteed final positions (the ``encounter_range`` path of ``PushAside``).

    Worlds start in ``positions`` -- sampled, and at every vertex of the possible positions (the
    extremes of where along the stroke the first contact happens) -- with sampled supports and with
    the worst-case policies for the encounter's length; every final centre must lie in
    ``final_positions`` (within ``tol_pos`` times the radius).

    Parameters
    ----------
    stroke_path : (M, 2) array_like
        The stroke (world frame).
    positions, final_positions : shapely geometry
        The belief's positions before the stroke and the guaranteed positions after it.
    """
    import shapely

    from .policy import PointPolicy, cached_policy

    mu_c = _mu_interval(mu_c)
    a = float(radius)
    path = np.asarray(stroke_path, dtype=float)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    X0 = sample_in_region(rng, positions, n)
    V = np.asarray(shapely.get_coordinates(positions), dtype=float)
    u = (path[-1] - path[0]) / np.hypot(*(path[-1] - path[0]))
    h = np.abs((V[:, 0] - path[0, 0]) * u[1] - (V[:, 1] - path[0, 1]) * u[0])
    near, far = V[int(np.argmin(h))], V[int(np.argmax(h))]
    W, P = sample_supports(rng, region(a), n, k, "mixed")
    mu = sample_mu(rng, mu_c, n)
    r = simulate_point(a, path, X0, 0.0, W, P, mu)
    finals, starts, srcs = [r.final_cm], [X0], [np.full(n, "sampled", dtype=object)]
    if policies:
        # every vertex of the possible positions (the extremes of the first contact's place along the
        # stroke), with the longest and the shortest encounters
        Vs = np.unique(np.round(np.vstack([V, near[None], far[None]]), 12), axis=0)
        m = len(Vs)
        for obj in ("max", "min"):
            pol = cached_policy(PointPolicy, a, mu_c, obj, effort=effort)
            rp = simulate_point(a, path, Vs, 0.0, np.zeros((m, 3, 2)), np.ones((m, 3)), np.zeros(m),
                                support_policy=pol)
            finals.append(rp.final_cm); starts.append(Vs); srcs.append(np.full(m, f"policy-{obj}", dtype=object))
    F = np.concatenate(finals)
    S = np.concatenate(starts)
    src = np.concatenate(srcs)
    dist = np.asarray(shapely.distance(final_positions, shapely.points(F)), dtype=float)
    viol = [Violation("final_position", float(dist[i]), 0.0,
                      {"start": S[i].tolist(), "final": F[i].tolist(), "source": str(src[i]), "kind": "push_aside_outcome"})
            for i in np.nonzero(dist > tol_pos * a)[0][:20]]
    # how far along the stroke the guaranteed region reaches, against the farthest simulated centre
    s_fin = (F - path[0]) @ u
    G = np.asarray(shapely.get_coordinates(final_positions), dtype=float)
    s_bnd = (G - path[0]) @ u
    obs = {"final_along_max": float(s_fin.max()), "final_along_min": float(s_fin.min())}
    bnd = {"final_along_max": float(s_bnd.max()), "final_along_min": float(s_bnd.min())}
    span = max(bnd["final_along_max"] - (path[0] @ u - path[0] @ u), 1e-300)
    return AttackReport(name="push_aside_outcome", n_worlds=int(len(F)), observed=obs, bounds=bnd,
                        tightness={"final_along_max": float(s_fin.max() / span) if span > 0 else float("nan")},
                        violations=viol, tolerance={"position": tol_pos * a}, detail={"mu_c": list(mu_c)})


# =============================================================================== herding
def herding_step_claims(path, center, radius: float, lookahead: int = 1):
    """Per revolution of a spiral pusher path: the depth at which it meets a disk left tangent inside
    the previous revolution, and the smallest pusher radius during it and the next ``lookahead``.

    Read from the path's geometry alone (its vertices and chords), not from the schedule that made it.

    Returns
    -------
    dict of arrays
        ``rev`` (1, 2, ...), ``depth`` (largest drop of the pusher radius from one revolution to the
        next at the same angle, plus the chord sag of the later revolution), ``rho_min`` (least
        distance of a chord of revolutions ``n .. n + lookahead`` from the centre), ``length``.
    """
    p = np.asarray(path, dtype=float)
    C = np.asarray(center, dtype=float)
    q = p - C
    rho = np.hypot(q[:, 0], q[:, 1])
    phi = np.unwrap(np.arctan2(q[:, 1], q[:, 0]))
    phi = np.abs(phi - phi[0])
    rev = np.floor(phi / (2 * math.pi)).astype(int)
    # chord distances from the centre
    A, B = q[:-1], q[1:]
    d = B - A
    L2 = np.maximum((d * d).sum(axis=1), 1e-300)
    t = np.clip(-(A * d).sum(axis=1) / L2, 0.0, 1.0)
    closest = A + t[:, None] * d
    chord = np.hypot(closest[:, 0], closest[:, 1])
    seg_rev = rev[:-1]
    seglen = np.sqrt(L2)
    sag = np.maximum(0.5 * (rho[:-1] + rho[1:]) - chord, 0.0)
    nrev = int(rev.max()) + 1
    out = {"rev": [], "depth": [], "rho_min": [], "length": []}
    for n in range(1, nrev):
        sel = rev == n
        if not sel.any():
            continue
        prev_rho = np.interp(phi[sel] - 2 * math.pi, phi, rho)
        depth = float(np.max(prev_rho - rho[sel])) + float(np.max(sag[seg_rev == n], initial=0.0))
        span = (seg_rev >= n) & (seg_rev <= n + lookahead)
        out["rev"].append(n)
        out["depth"].append(max(depth, 0.0))
        out["rho_min"].append(float(chord[span].min()))
        out["length"].append(float(seglen[seg_rev == n].sum()))
    return {k: np.asarray(v) for k, v in out.items()}


def attack_herding(herd, radius: float, positions, mu_c=None, n: int = 40, seed: int = 0, k: int = 8,
                   kind: str = "mixed", tol: float = 1e-7, claims: bool = True, effort: int = 1,
                   bound_final: float | None = None, trajectories: bool = True) -> AttackReport:
    """Attack a :class:`primitives.disk.herding.SpiralHerd` as deployed: every step of its path and its final radius.

    Two attacks:

    * **steps** -- per revolution of the deployed pusher path (:func:`herding_step_claims`, from the
      path's geometry), a disk left tangent inside the previous revolution is met with collision
      parameter ``β0 >= asin(1 - depth/a)`` (eq. 31, conservative on a circle). It is pushed inwards
      while the pusher's radius ``ρ`` exceeds the pusher's advance per unit collision parameter
      ``dx/dβ`` (against a circle of radius ρ the disk's collision parameter grows iff
      ``ρ > -a cos β / v_y``, derived from the simulated motion). The attack finds, by the
      worst-case search of :class:`simulator.policy.PointPolicy`, the largest ``dx/dβ`` over
      ``β >= β0`` and compares it with the least pusher radius during the revolution and the
      ones an encounter can still reach: ``1 + floor(x_max / revolution length)``, where
      ``x_max`` (at least one revolution) is the longest encounter the same search integrates.
      So the deployed lookahead and margin are checked against what the encounters need, not
      taken from the schedule's own description.
    * **final radius** -- simulated worlds from possible positions farthest from the centre, with
      sampled and extreme supports, must end within ``final_radius - a`` (``bound_final`` if given)
      of the centre.

    Returns
    -------
    AttackReport
        ``observed``: ``final_dist_max``, ``step_ratio_max`` (largest ``sup dx/dβ / ρ_min`` over the
        revolutions; above 1 is a violation); ``tightness``: ``final`` and ``step``.
    """
    import shapely

    from .policy import PointPolicy, cached_policy

    a = float(radius)
    mu_c = _mu_interval(herd.mu_c if mu_c is None else mu_c)
    path = np.asarray(herd.pusher_path_for(a).coords)
    C = np.asarray(herd.center, dtype=float)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    viol = []
    obs, bnds, tight, detail = {}, {}, {}, {"mu_c": list(mu_c), "path_points": int(len(path))}
    if claims:
        pol = cached_policy(PointPolicy, a, mu_c, "max", effort=effort)
        cl0 = herding_step_claims(path, C, a, 1)
        beta0 = np.arcsin(np.clip(1.0 - cl0["depth"] / a, 0.0, 1.0))
        # (at grazing, beta = pi/2, the rate is 0/0: the grid stops a hair before it; the rate falls
        # towards its limit there, below every rate before it)
        grid = np.arange(max(int(np.floor(beta0.min() / pol.table.step)) - 1, 0),
                         int(np.floor((math.pi / 2 - 1e-3) / pol.table.step)) + 1)
        vals = pol.table.value(grid * pol.table.step)
        vals = np.where(np.isfinite(vals), vals, 0.0)
        sup_tail = np.maximum.accumulate(vals[::-1])[::-1]          # sup over beta' >= beta
        # longest encounter from each beta0: the integral of the largest rate
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (vals[1:] + vals[:-1]) * pol.table.step)])
        xmax_tail = cum[-1] - cum
        j0 = np.clip(np.searchsorted(grid * pol.table.step, beta0, side="right") - 1, 0, len(grid) - 1)
        x_max = float(np.max(xmax_tail[j0]))
        full = cl0["length"][:-1] if len(cl0["length"]) > 1 else cl0["length"]   # the last one is partial
        L_req = 1 + int(math.floor(x_max / max(float(full.min()), 1e-300)))
        cl = herding_step_claims(path, C, a, L_req)
        beta0 = np.arcsin(np.clip(1.0 - cl["depth"] / a, 0.0, 1.0))
        # the rate at beta0 itself (between grid points) and at every grid point beyond it
        j1 = np.clip(np.searchsorted(grid * pol.table.step, beta0, side="right"), 0, len(grid) - 1)
        rate_sup = np.maximum(sup_tail[j1], _exact_rate(pol, beta0, a, mu_c))
        ratio = rate_sup / cl["rho_min"]
        for i in np.nonzero(ratio > 1 + 1e-6)[0][:20]:
            viol.append(Violation("herding_step", float(rate_sup[i]), float(cl["rho_min"][i]),
                                  {"revolution": int(cl["rev"][i]), "depth": float(cl["depth"][i]),
                                   "beta0": float(beta0[i]), "rho_min": float(cl["rho_min"][i]),
                                   "lookahead_needed": L_req, "kind": "spiral_herd_step"}))
        obs["step_ratio_max"] = float(ratio.max())
        bnds["step_ratio"] = 1.0
        tight["step"] = float(ratio.max())
        detail.update({"revolutions": int(len(cl["rev"])), "lookahead_needed": L_req, "x_max": x_max,
                       "worst_revolution": int(cl["rev"][int(np.argmax(ratio))])})
    if trajectories:
        bound = float(herd.final_radius - a) if bound_final is None else float(bound_final)
        V = np.asarray(shapely.get_coordinates(positions), dtype=float)
        far = V[np.argsort(-np.hypot(*(V - C).T))[:4]]
        X0 = np.concatenate([sample_in_region(rng, positions, max(n - 2 * len(far), 1)), far, far])
        m = len(X0)
        W, P = sample_supports(rng, region(a), m, k, kind)
        W2, P2 = sample_supports(rng, region(a), 2 * len(far), k, "adversarial")
        W[-2 * len(far):], P[-2 * len(far):] = W2, P2
        mu = sample_mu(rng, mu_c, m)
        th0 = rng.uniform(0, 2 * math.pi, m)
        r = simulate_point(a, path, X0, th0, W, P, mu, origin=C, tol=tol)
        fd = np.hypot(*(r.final_cm - C).T)
        sl = SIM_RTOL * bound + SIM_ATOL * a
        for i in np.nonzero((fd > bound + sl) | ~r.converged)[0][:20]:
            viol.append(Violation("final_radius", float(fd[i]), bound,
                                  world_dict(W[i], P[i], mu[i], seed=seed, index=int(i), center0=X0[i],
                                             theta0=float(th0[i]), radius=a, kind="spiral_herd",
                                             herd=herd.params(), path=path, center=C)))
        obs.update({"final_dist_max": float(fd.max()), "final_dist_min": float(fd.min()),
                    "max_dist": float(r.max_dist.max()), "encounters_max": int(r.encounters.max()),
                    "encounters_mean": float(r.encounters.mean())})
        bnds.update({"final": bound, "start": float(herd.start_radius - a)})
        tight["final"] = _tight_max(float(fd.max()), bound)
        detail["converged"] = bool(r.converged.all())
    return AttackReport(name="spiral_herd", n_worlds=int(n), observed=obs, bounds=bnds, tightness=tight,
                        violations=viol, tolerance={"rtol": SIM_RTOL, "atol": SIM_ATOL * a}, detail=detail)


def _exact_rate(pol, beta, a, mu_c):
    """The policy's best ``dx/dβ`` at exactly ``beta`` (its interpolated support, simulated there)."""
    from .policy import point_rate, support_family

    fam, psi, r, mu = pol.table.params(beta)
    W, P = support_family(pol.reg, fam, psi, r)
    v = point_rate(W, P, mu, np.asarray(beta, dtype=float), a, "max")
    return np.where(np.isfinite(v), v, 0.0)


def sample_in_region(rng, geom, n: int) -> np.ndarray:
    """Uniform points in a shapely geometry (points/lines: on it)."""
    import shapely

    if geom.area <= 0:
        if geom.geom_type == "Point":
            return np.tile(np.asarray(geom.coords[0]), (n, 1))
        L = geom.length
        return np.array([geom.interpolate(t).coords[0] for t in rng.uniform(0, L, n)])
    x0, y0, x1, y1 = geom.bounds
    out = np.empty((0, 2))
    while len(out) < n:
        c = rng.uniform([x0, y0], [x1, y1], (max(64, 2 * (n - len(out))), 2))
        inside = shapely.contains_xy(geom, c[:, 0], c[:, 1])
        out = np.vstack([out, c[inside]])
    return out[:n]



# =============================================================================== COR sketch
def sketch_worlds(contact, edge_angle, mu, W, P):
    """Instantaneous CORs of worlds in the sketch frame (CM origin, pusher along +x, edge at ``edge_angle``)."""
    N = len(P)
    c = np.tile(np.asarray(contact, dtype=float), (N, 1))
    nrm = np.tile([math.sin(edge_angle), -math.cos(edge_angle)], (N, 1))
    vp = np.tile([1.0, 0.0], (N, 1))
    return solve_motion(W, P, c, nrm, vp, mu)


def attack_cor_sketch(contact, edge_angle: float, mu_c, radius: float = 1.0, n: int = 10000, seed: int = 0,
                      k: int = 8, kind: str = "mixed", sketch=None, tol: float = 1e-7, refine_rounds: int = 3,
                      refine_keep: int = 32, refine_size: int = 16, directions: int = 12) -> AttackReport:
    """Attack :func:`primitives.mechanics.sketch.cor_sketch`: every simulated COR lies in the claimed sketch.

    The claim is read as numbers the bounds are built from, and every simulated COR is checked
    against them with the simulator's own arithmetic:

    * a COR of a sticking contact lies on the sticking line ``x = c_x`` within the sketch's
      sticking intervals (``sketch.stick_intervals``);
    * every COR ``r`` satisfies ``w·r <= max over the sketch of w·r`` (``sketch.extreme_linear``)
      for ``directions`` unit vectors ``w`` (the sketch's support values: what the rate bounds use);
    * a (numerically) translating world needs ``sketch.translation_possible``.

    ``tol`` is the distance (in units of ``radius``) a COR may pass a claim by (the simulator's
    CORs are accurate to ~1e-10 relative).
    """
    mu_c = _mu_interval(mu_c)
    a = float(radius)
    sketch = _need(sketch, "sketch")
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    reg = region(a)
    W, P = sample_supports(rng, reg, n, k, kind)
    mu = sample_mu(rng, mu_c, n)
    m = sketch_worlds(contact, edge_angle, mu, W, P)
    Ws, Ps, mus, cors, modes = [W], [P], [mu], [m.cor], [m.mode]
    conv = bool(m.converged.all())
    cW, cP, cmu, ccor, cmode = W, P, mu, m.cor, m.mode
    for rd in range(refine_rounds):
        st = (cmode == Mode.STICK) & np.all(np.isfinite(ccor), axis=1)
        if not st.any():
            break
        ids = np.nonzero(st)[0]
        y = ccor[ids, 1]
        sel = np.unique(np.concatenate([ids[np.argsort(y)[:refine_keep]], ids[np.argsort(-y)[:refine_keep]]]))
        pick = np.repeat(sel, refine_size)
        W2, P2, mu2 = perturb_worlds(rng, reg, cW[pick], cP[pick], cmu[pick], mu_c, 0.1 / (rd + 1))
        m2 = sketch_worlds(contact, edge_angle, mu2, W2, P2)
        conv &= bool(m2.converged.all())
        Ws.append(W2); Ps.append(P2); mus.append(mu2); cors.append(m2.cor); modes.append(m2.mode)
        cW = np.concatenate([cW[sel], W2]); cP = np.concatenate([cP[sel], P2]); cmu = np.concatenate([cmu[sel], mu2])
        ccor = np.concatenate([ccor[sel], m2.cor]); cmode = np.concatenate([cmode[sel], m2.mode])
    kmax = max(x.shape[1] for x in Ws)
    W = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]), (0, 0))) for x in Ws])
    P = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]))) for x in Ps])
    mu = np.concatenate(mus)
    cor = np.concatenate(cors)
    mode = np.concatenate(modes)
    N = len(mu)
    far = ~np.all(np.isfinite(cor), axis=1) | (np.hypot(cor[:, 0], cor[:, 1]) > 1e9 * a)
    fin = ~far
    ok = np.ones(N, dtype=bool)
    why = np.full(N, "", dtype=object)
    # sticking CORs against the sticking intervals
    cx = float(contact[0])
    stick = (mode == Mode.STICK) & fin
    ivs = list(getattr(sketch, "stick_intervals", ()) or ())
    if stick.any():
        on_line = np.abs(cor[:, 0] - cx) <= tol * a
        in_iv = np.zeros(N, dtype=bool)
        for lo, hi in ivs:
            in_iv |= (cor[:, 1] >= lo - tol * a) & (cor[:, 1] <= hi + tol * a)
        bad = stick & ~(on_line & in_iv)
        ok &= ~bad
        why[bad] = "sticking COR outside the sticking intervals"
    # every finite COR against the sketch's support values
    ang = np.linspace(0, 2 * math.pi, int(directions), endpoint=False)
    support = {}
    for t in ang:
        w = np.array([math.cos(t), math.sin(t)])
        h = float(sketch.extreme_linear(w).value)
        support[float(t)] = h
        if math.isfinite(h):
            bad = fin & (cor @ w > h + tol * a * (1 + abs(h)))
            ok &= ~bad
            why[bad & (why == "")] = f"COR beyond the sketch's support value in direction {math.degrees(t):.0f} deg"
    trans_ok = bool(getattr(sketch, "translation_possible", False))
    if not trans_ok:
        ok &= ~far
        why[far & (why == "")] = "translation, which the sketch excludes"
    viol = []
    for i in np.nonzero(~ok)[0][:20]:
        viol.append(Violation("cor_outside_sketch", float("nan"), float("nan"),
                              world_dict(W[i], P[i], mu[i], seed=seed, index=int(i), cor=cor[i],
                                         mode=int(mode[i]), contact=list(map(float, contact)),
                                         edge_angle=float(edge_angle), kind="cor_sketch", reason=str(why[i]))))
    obs = {"outside": int(np.sum(~ok)), "translations": int(np.sum(far)),
           "stick_y_min": float(np.min(cor[stick, 1])) if np.any(stick) else float("nan"),
           "stick_y_max": float(np.max(cor[stick, 1])) if np.any(stick) else float("nan"),
           "modes": np.bincount(mode, minlength=4).tolist(), "converged": conv}
    bounds, tight = {}, {}
    st_iv = getattr(sketch, "stick", None)
    if st_iv is not None and np.any(stick):
        bounds = {"stick_low": float(st_iv[0]), "stick_high": float(st_iv[1])}
        span = max(abs(st_iv[1] - st_iv[0]), 1e-300)
        tight = {"stick_low_gap": float((obs["stick_y_min"] - st_iv[0]) / max(abs(st_iv[0]), 1e-300)),
                 "stick_high_gap": float((st_iv[1] - obs["stick_y_max"]) / max(abs(st_iv[1]), 1e-300)),
                 "stick_span_covered": float((obs["stick_y_max"] - obs["stick_y_min"]) / span)}
    return AttackReport(name="cor_sketch", n_worlds=N, observed=obs, bounds=bounds, tightness=tight,
                        violations=viol, tolerance={"distance": tol * a},
                        detail={"cor": cor, "mode": mode, "mu": mu, "support_values": support})
