"""Attacks: many concrete simulated worlds thrown at each guaranteed bound.

Each attack samples worlds (support distributions from
:mod:`simulator.sampling`, frictions from the stated interval, its two ends
always included), simulates them with :mod:`simulator.integrate`, compares
the outcome with the bound, then *refines*: the worlds that came closest to
the bound are perturbed (points jittered, loads re-weighted, friction moved
within the interval) and simulated again, a few rounds of random hill
climbing. The report carries the tightness ratio (worst observed / bound)
and every violation with the full world, so it can be replayed
(:func:`simulator.replay.replay_world`).

Numerical tolerance
-------------------
A simulated quantity counts as a violation only when it passes the bound by
more than ``SIM_RTOL`` (1e-4) relative (plus ``SIM_ATOL`` times the part's
radius). Fence pushes are integrated by adaptive Gauss-Kronrod quadrature
(relative error ~1e-7 against a 1e-10 reference); point pushes by
Dormand-Prince stepping with local tolerance 1e-7, whose global error was
measured at <= 2e-5 relative on encounter lengths (tests compare against
tolerance 1e-10 and against closed forms).

The bounds themselves are computed by the caller (with :mod:`primitives`) and
passed in as plain result objects (``bound=``, ``sketch=``, ``herd=``); the
simulator imports no mechanics from :mod:`primitives`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .integrate import convex_hull_ccw, simulate_fence, simulate_point
from .quasistatic import Mode, solve_motion
from .sampling import _outside, balance, region, sample_supports

__all__ = ["SIM_RTOL", "SIM_ATOL", "Violation", "AttackReport", "attack_fence", "attack_push_aside",
           "attack_herding", "attack_cor_sketch", "sample_mu", "perturb_worlds", "world_dict"]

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


# =============================================================================== fence
def attack_fence(part, orientation: float, fence_angle: float, mu_c, n: int = 500, seed: int = 0, k: int = 8,
                 support: str = "disk", kind: str = "mixed", refine_rounds: int = 2, refine_keep: int = 16,
                 refine_size: int = 8, bound=None, tol: float = 1e-6) -> AttackReport:
    """Attack :func:`primitives.fence.alignment.fence_alignment` with simulated fence pushes.

    Parameters
    ----------
    part : (m, 2) array_like
        Polygon, CM at the origin of its frame.
    orientation, fence_angle : float
        As in ``fence_alignment`` (fence frame, fence moving along +x).
    mu_c : float or (float, float)
        Friction interval (a number ``m`` means ``[0, m]``).
    n : int
        Worlds in the first round.
    support : {"disk", "footprint"}
        Support region sampled: the circumscribed disk (attacks ``exact_max``/``exact_min``)
        or the part's footprint (attacks ``footprint_max``/``footprint_min`` and also the disk bounds).
    refine_rounds, refine_keep, refine_size : int
        Hill-climbing rounds, worlds kept per round, neighbours per kept world.

    Returns
    -------
    AttackReport
        ``observed``: ``distance_max``, ``distance_min``; ``tightness``: ``max`` =
        distance_max / bound_max and ``min`` = bound_min / distance_min.
    """
    from primitives.errors import InputError

    mu_c = _mu_interval(mu_c)
    part = np.asarray(part, dtype=float)
    bound = _need(bound, "bound")
    hull = convex_hull_ccw(part)
    a = float(np.max(np.hypot(hull[:, 0], hull[:, 1])))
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
    allW, allP, allmu, dist, aligned, rot = [], [], [], [], [], []

    def run(W, P, mu):
        r = simulate_fence(part, orientation, fence_angle, W, P, mu, tol=tol, max_advance=max(4 * bmax, 50 * a)
                           if math.isfinite(bmax) else 200 * a)
        allW.append(W); allP.append(P); allmu.append(mu)
        dist.append(np.where(r.aligned, r.distance, np.inf)); aligned.append(r.aligned); rot.append(r.rotation)
        return np.where(r.aligned, r.distance, np.inf)

    d = run(W, P, mu)
    cW, cP, cmu, cd = W, P, mu, d
    for rd in range(refine_rounds):
        # hill-climb towards the maximum and towards the minimum
        fin = np.isfinite(cd)
        order = np.argsort(np.where(fin, -cd, np.inf))
        top = order[:refine_keep]
        order_min = np.argsort(np.where(fin, cd, np.inf))
        bot = order_min[:refine_keep // 2]
        pick = np.concatenate([np.repeat(top, refine_size), np.repeat(bot, refine_size)])
        scale = 0.05 / (rd + 1)
        W2, P2, mu2 = perturb_worlds(rng, reg, cW[pick], cP[pick], cmu[pick], mu_c, scale)
        d2 = run(W2, P2, mu2)
        cW = np.concatenate([cW[top], cW[bot], W2]); cP = np.concatenate([cP[top], cP[bot], P2])
        cmu = np.concatenate([cmu[top], cmu[bot], mu2]); cd = np.concatenate([cd[top], cd[bot], d2])
    kmax = max(x.shape[1] for x in allW)
    Wa = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]), (0, 0))) for x in allW])
    Pa = np.concatenate([np.pad(x, ((0, 0), (0, kmax - x.shape[1]))) for x in allP])
    mua = np.concatenate(allmu)
    da = np.concatenate(dist)
    ala = np.concatenate(aligned)
    rota = np.concatenate(rot)
    slack = SIM_RTOL * (abs(bmax) if math.isfinite(bmax) else 0.0) + SIM_ATOL * a
    viol = []
    guaranteed = bool(getattr(bound, "guaranteed", True))
    if guaranteed and math.isfinite(bmax):
        for i in np.nonzero(~(da <= bmax + slack))[0][:20]:
            viol.append(Violation("distance_max", float(da[i]), bmax,
                                  world_dict(Wa[i], Pa[i], mua[i], seed=seed, index=int(i), part=part.tolist(),
                                             orientation=float(orientation), fence_angle=float(fence_angle),
                                             kind="fence")))
        slack_min = SIM_RTOL * abs(bmin) + SIM_ATOL * a
        for i in np.nonzero(ala & (da < bmin - slack_min))[0][:20]:
            viol.append(Violation("distance_min", float(da[i]), bmin,
                                  world_dict(Wa[i], Pa[i], mua[i], seed=seed, index=int(i), part=part.tolist(),
                                             orientation=float(orientation), fence_angle=float(fence_angle),
                                             kind="fence")))
    fin = np.isfinite(da)
    dmax = float(np.max(da)) if len(da) else float("nan")
    dmin = float(np.min(da[fin])) if fin.any() else float("nan")
    rot_target = float(bound.beta_final - bound.beta_initial) if hasattr(bound, "beta_final") else float("nan")
    return AttackReport(
        name="fence_alignment", n_worlds=int(len(da)),
        observed={"distance_max": dmax, "distance_min": dmin,
                  "rotation_abs_max": float(np.max(np.abs(rota[ala]))) if ala.any() else float("nan"),
                  "unaligned": int(np.sum(~ala))},
        bounds={"max": bmax, "min": bmin, "rotation": rot_target},
        tightness={"max": _tight_max(dmax, bmax), "min": _tight_min(dmin, bmin)},
        violations=viol, tolerance={"rtol": SIM_RTOL, "atol": SIM_ATOL * a},
        detail={"support": support, "mu_c": list(mu_c), "guaranteed": guaranteed,
                "argmax_world": world_dict(Wa[int(np.argmax(np.where(fin, da, -np.inf)))],
                                           Pa[int(np.argmax(np.where(fin, da, -np.inf)))],
                                           mua[int(np.argmax(np.where(fin, da, -np.inf)))]) if fin.any() else None})


# =============================================================================== push-aside
def attack_push_aside(beta: float, mu_c, radius: float = 1.0, n: int = 500, seed: int = 0, k: int = 8,
                      kind: str = "mixed", refine_rounds: int = 2, refine_keep: int = 12, refine_size: int = 8,
                      bound=None, tol: float = 1e-7) -> AttackReport:
    """Attack :func:`primitives.disk.push_aside.push_aside_bounds` with simulated encounters.

    The sketch frame of section 5: the disk's CM at the origin, the pusher on the
    line ``y = a sin(beta)`` moving along +x from ``x = -3a``; the encounter is
    simulated until the pusher grazes the disk.

    Returns
    -------
    AttackReport
        ``observed``: ``encounter_max/min`` (pusher advance in contact) and
        ``rotation_max/min`` (magnitude of the disk's rotation, radians).
    """
    mu_c = _mu_interval(mu_c)
    a = float(radius)
    bound = _need(bound, "bound")
    y = a * math.sin(beta)
    x0 = -a * math.cos(beta)
    path = np.array([[x0 - 2 * a, y], [x0 + max(8 * a, 2.5 * float(bound.encounter_max)), y]])
    reg = region(a)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    W, P = sample_supports(rng, reg, n, k, kind)
    mu = sample_mu(rng, mu_c, n)
    rec = {"W": [], "P": [], "mu": [], "len": [], "rot": [], "done": []}

    def run(W, P, mu):
        r = simulate_point(a, path, np.zeros((len(P), 2)), 0.0, W, P, mu, tol=tol, stop_after_first=True)
        rec["W"].append(W); rec["P"].append(P); rec["mu"].append(mu)
        rec["len"].append(r.first_encounter_length); rec["rot"].append(np.abs(r.first_encounter_rotation))
        rec["done"].append(r.first_encounter_done)
        return r.first_encounter_length, np.abs(r.first_encounter_rotation)

    L, R = run(W, P, mu)
    cW, cP, cmu = W, P, mu
    cL, cR = L, R
    for rd in range(refine_rounds):
        picks = [np.argsort(-cL)[:refine_keep], np.argsort(cL)[:refine_keep],
                 np.argsort(-cR)[:refine_keep], np.argsort(cR)[:refine_keep]]
        sel = np.unique(np.concatenate(picks))
        pick = np.repeat(sel, refine_size)
        W2, P2, mu2 = perturb_worlds(rng, reg, cW[pick], cP[pick], cmu[pick], mu_c, 0.05 / (rd + 1))
        L2, R2 = run(W2, P2, mu2)
        cW = np.concatenate([cW[sel], W2]); cP = np.concatenate([cP[sel], P2]); cmu = np.concatenate([cmu[sel], mu2])
        cL = np.concatenate([cL[sel], L2]); cR = np.concatenate([cR[sel], R2])
    Wa = np.concatenate(rec["W"]); Pa = np.concatenate(rec["P"]); mua = np.concatenate(rec["mu"])
    La = np.concatenate(rec["len"]); Ra = np.concatenate(rec["rot"]); Da = np.concatenate(rec["done"])
    b = {"encounter_max": float(bound.encounter_max), "encounter_min": float(bound.encounter_min),
         "rotation_max": float(bound.rotation_max), "rotation_min": float(bound.rotation_min)}
    viol = []

    def wd(i):
        return world_dict(Wa[i], Pa[i], mua[i], seed=seed, index=int(i), beta=float(beta), radius=a, kind="push_aside")

    sl = SIM_RTOL * b["encounter_max"] + SIM_ATOL * a
    for i in np.nonzero(~(La <= b["encounter_max"] + sl) | ~Da)[0][:20]:
        viol.append(Violation("encounter_max", float(La[i]), b["encounter_max"], wd(i)))
    for i in np.nonzero(La < b["encounter_min"] - SIM_RTOL * b["encounter_min"] - SIM_ATOL * a)[0][:20]:
        viol.append(Violation("encounter_min", float(La[i]), b["encounter_min"], wd(i)))
    rtol_r = SIM_RTOL * max(b["rotation_max"], 1e-3) + 1e-7
    for i in np.nonzero(Ra > b["rotation_max"] + rtol_r)[0][:20]:
        viol.append(Violation("rotation_max", float(Ra[i]), b["rotation_max"], wd(i)))
    for i in np.nonzero(Ra < b["rotation_min"] - rtol_r)[0][:20]:
        viol.append(Violation("rotation_min", float(Ra[i]), b["rotation_min"], wd(i)))
    obs = {"encounter_max": float(La.max()), "encounter_min": float(La.min()),
           "rotation_max": float(Ra.max()), "rotation_min": float(Ra.min())}
    return AttackReport(
        name="push_aside", n_worlds=int(len(La)), observed=obs, bounds=b,
        tightness={"encounter_max": _tight_max(obs["encounter_max"], b["encounter_max"]),
                   "encounter_min": _tight_min(obs["encounter_min"], b["encounter_min"]),
                   "rotation_max": _tight_max(obs["rotation_max"], b["rotation_max"]),
                   "rotation_min": _tight_min(obs["rotation_min"], b["rotation_min"])},
        violations=viol, tolerance={"rtol": SIM_RTOL, "atol": SIM_ATOL * a},
        detail={"beta": float(beta), "mu_c": list(mu_c), "radius": a, "unfinished": int(np.sum(~Da))})


# =============================================================================== herding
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


def attack_herding(herd, radius: float, positions, mu_c=None, n: int = 200, seed: int = 0, k: int = 8,
                   kind: str = "mixed", tol: float = 1e-7) -> AttackReport:
    """Attack a :class:`primitives.disk.herding.SpiralHerd`: the disk is never lost and ends inside the final radius.

    Parameters
    ----------
    herd : SpiralHerd
    radius : float
        Disk radius ``a``.
    positions : shapely geometry
        Possible initial centres (must lie inside the start circle).
    mu_c : (float, float), optional
        Friction interval of the worlds (default: the spiral's design interval).

    Returns
    -------
    AttackReport
        ``observed``: ``final_dist_max`` (largest final distance of the centre from
        the spiral centre), ``max_dist`` (largest distance seen during the run);
        bound ``final = final_radius - a``.
    """
    a = float(radius)
    mu_c = _mu_interval(herd.mu_c if mu_c is None else mu_c)
    path = np.asarray(herd.pusher_path_for(a).coords)
    C = np.asarray(herd.center, dtype=float)
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    X0 = sample_in_region(rng, positions, n)
    W, P = sample_supports(rng, region(a), n, k, kind)
    mu = sample_mu(rng, mu_c, n)
    th0 = rng.uniform(0, 2 * math.pi, n)
    r = simulate_point(a, path, X0, th0, W, P, mu, origin=C, tol=tol)
    fd = np.linalg.norm(r.final_cm - C, axis=1)
    bound = float(herd.final_radius - a)
    sl = SIM_RTOL * bound + SIM_ATOL * a
    viol = []
    for i in np.nonzero(fd > bound + sl)[0][:20]:
        viol.append(Violation("final_radius", float(fd[i]), bound,
                              world_dict(W[i], P[i], mu[i], seed=seed, index=int(i), center0=X0[i],
                                         theta0=float(th0[i]), radius=a, kind="spiral_herd",
                                         herd=herd.params(), path=path, center=C)))
    return AttackReport(
        name="spiral_herd", n_worlds=n,
        observed={"final_dist_max": float(fd.max()), "final_dist_min": float(fd.min()),
                  "max_dist": float(r.max_dist.max()), "encounters_max": int(r.encounters.max()),
                  "encounters_mean": float(r.encounters.mean())},
        bounds={"final": bound, "start": float(herd.start_radius - a)},
        tightness={"final": _tight_max(float(fd.max()), bound)},
        violations=viol, tolerance={"rtol": SIM_RTOL, "atol": SIM_ATOL * a},
        detail={"mu_c": list(mu_c), "converged": bool(r.converged.all()), "path_points": int(len(path))})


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
                      refine_keep: int = 32, refine_size: int = 16) -> AttackReport:
    """Attack :func:`primitives.mechanics.sketch.cor_sketch`: every simulated COR lies in the sketch.

    ``tol`` is the distance (in units of ``radius``) by which a simulated COR may
    lie outside the sketch's ``contains`` test before it counts as a violation
    (the simulator's CORs are accurate to ~1e-10 relative; the sketch's own
    stated tolerance is added when it has one).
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
    # hill-climb towards both ends of the sticking locus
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
    # CORs beyond 1e9 a are translations up to round-off of omega
    far = ~np.all(np.isfinite(cor), axis=1) | (np.hypot(cor[:, 0], cor[:, 1]) > 1e9 * a)
    fin = ~far
    inside = np.zeros(N, dtype=bool)
    if fin.any():
        inside[fin] = _contains(sketch, cor[fin], tol * a)
    trans_ok = bool(getattr(sketch, "translation_possible", False))
    inside[far] = trans_ok
    viol = []
    for i in np.nonzero(~inside)[0][:20]:
        viol.append(Violation("cor_outside_sketch", float("nan"), float("nan"),
                              world_dict(W[i], P[i], mu[i], seed=seed, index=int(i), cor=cor[i],
                                         mode=int(mode[i]), contact=list(map(float, contact)),
                                         edge_angle=float(edge_angle), kind="cor_sketch")))
    stick = (mode == Mode.STICK) & fin
    obs = {"outside": int(np.sum(~inside)), "translations": int(np.sum(far)),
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
                        detail={"cor": cor, "mode": mode, "mu": mu})


def _contains(sketch, pts, dist_tol):
    """Membership with a distance tolerance: a point counts as inside if it or a nearby probe is inside."""
    pts = np.asarray(pts, dtype=float)
    try:
        ins = np.asarray(sketch.contains(pts, line_tol=dist_tol), dtype=bool)
    except TypeError:
        ins = np.asarray(sketch.contains(pts), dtype=bool)
    if True:
        if dist_tol > 0 and not ins.all():
            bad = np.nonzero(~ins)[0]
            ang = np.linspace(0, 2 * math.pi, 16, endpoint=False)
            probes = pts[bad, None, :] + dist_tol * np.stack([np.cos(ang), np.sin(ang)], -1)[None]
            pin = np.asarray(sketch.contains(probes.reshape(-1, 2)), dtype=bool).reshape(len(bad), -1)
            ins[bad] = pin.any(axis=1)
    return ins
