"""Replaying whole plans step by step in sampled concrete worlds, and checking every claim.

Trials
------
Trial ``i`` draws its world from its own seed (``SeedSequence(seed,
spawn_key=(i,))``, see :func:`trial_seed`), so it can be re-run alone
(:func:`replay_trial`) with identical results:

* even trials (and every trial with ``adversarial=False``) are **random**: each
  object's initial pose is uniform in the plan's initial belief (orientations
  outside the neighbourhoods the plan excludes), its support distribution
  ``k`` points inside the part's footprint (uniform, clustered or near the
  extreme distributions, :mod:`simulator.sampling`), its pusher-part friction
  an end of the interval (40%) or uniform in it; the plan is executed from
  its first step;
* odd trials are **adversarial** for step ``(i // 2) mod steps``: they start
  there, from a state of the belief the plan guarantees before that step
  chosen to approach the step's bounds (see :mod:`simulator.adversary`), with
  a support and friction chosen for the same purpose, and go on through the
  remaining steps.

Execution
---------
* ``fence_push`` -- the fence of the step's ``fence`` record (front edge at the
  start, length, travel) pushing over its whole travel,
  :func:`simulator.fence.simulate_fence_push`;
* ``push_aside``, ``spiral_herd`` -- a point pusher along the step's pusher
  path, :func:`simulator.integrate.simulate_point`.

Where the simulation cannot follow a case (see the simulators' reasons) the
trial stops at that step and is counted **not verified** with the reason; its
state is not carried on. :attr:`VerifyReport.success` requires every trial to
be simulated through every step it takes and no violation.

Checks after every step
-----------------------
* **position**: the CM lies in the step's guaranteed positions (distance at most
  ``POS_TOL`` times the part's radius);
* **orientation** (polygons): the orientation lies in the guaranteed arcs, up to
  the rotational symmetry of the part *computed from its shape*
  (:func:`simulator.shape.rotational_symmetry`), within ``ANG_TOL``;
* **pair** (when the plan ties final orientations to position pieces): some piece
  holds both;
* the step's guaranteed numbers the simulation observes: a fence's push distance
  (``max_push_distance``, ``min_push_distance``), tangential drift, rotation, the
  contact staying on a fence whose length the plan states; a push-aside
  encounter's length (``encounter_max_used``, ``encounter_min_used``); a herd's
  final distance from its centre (``final_radius``). A number passes its bound
  only by more than ``SIM_RTOL`` relative plus ``SIM_ATOL`` times the radius.

* the **goal** of a successful plan: every object's final position and orientation
  inside it, and for a goal of one orientation, every trial's final orientation the
  same up to the shape's symmetry.

Every violation carries all checks of its step (inside or not, distance and
excess) and the full world, so it replays. Per step the report gives the
tightness reached (observed extreme / bound for maxima, bound / observed for
minima).

Batches and backends
--------------------
Trials are simulated in batches, vectorised over the trials; batches run in
this process, in a ``ProcessPoolExecutor`` or on a Dask cluster, with
identical results (every world is integrated with its own steps). Progress
is reported per step of every batch (and within long point-pusher steps).
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .plan_data import PlanSpec, load_plan_data, read_plan_data
from .sampling import region, sample_supports
from .shape import rotational_symmetry

__all__ = ["MAX_BATCH", "POS_TOL", "ANG_TOL", "SIM_RTOL", "SIM_ATOL", "TrialResult", "trial_seed", "VerifyReport",
           "load_plan_data", "run_batch", "verify_plan", "replay_trial", "replay_world", "angle_distance"]

MAX_BATCH = 200     # trials per batch at most
POS_TOL = 1e-6      # relative to the part's radius: slack for membership of positions
ANG_TOL = 1e-6      # radians
SIM_RTOL = 1e-4     # relative slack on a guaranteed number
SIM_ATOL = 1e-7     # absolute slack, times the part's radius

TrialResult = dict


@dataclass
class VerifyReport:
    """Result of :func:`verify_plan` (scipy style: ``success``, ``status``, ``message``).

    Attributes
    ----------
    trials, seed, steps : int
    violations : list of dict
        One per (trial, step) whose simulated state or observed number breaks a claim of the plan.
    not_verified : list of dict
        Trials stopped where the simulation cannot follow the case: ``{trial, step, reason}``.
    per_step : list of dict
        Per step: trials simulated, verified, violations, and every checked bound with the observed
        extreme and the tightness.
    tightness : dict
        ``"step<i>:<family>:<bound>" -> tightness``.
    backend : str
    symmetry : int
        The part's rotational symmetry computed from its shape (the plan's declaration is in ``detail``).
    detail : dict
        ``trial_results`` (every trial's record), notes on how the file was read, tolerances.
    """

    trials: int
    seed: int
    steps: int
    violations: list
    not_verified: list
    per_step: list
    tightness: dict
    backend: str
    symmetry: int = 1
    detail: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.trials > 0 and not self.violations and not self.not_verified

    @property
    def status(self) -> str:
        if self.violations:
            return "violation"
        if self.not_verified:
            return "not_verified"
        return "verified"

    @property
    def message(self) -> str:
        if self.success:
            return f"{self.trials} trials verified through every step, no violation"
        parts = []
        if self.violations:
            parts.append(f"{len(self.violations)} violation(s)")
        if self.not_verified:
            parts.append(f"{len(self.not_verified)} trial(s) not verified")
        return ", ".join(parts)

    @property
    def unsimulated(self) -> int:
        """Trials not verified (kept for old callers)."""
        return len(self.not_verified)

    def to_dict(self) -> dict:
        return {"success": self.success, "status": self.status, "message": self.message, "trials": self.trials,
                "seed": self.seed, "steps": self.steps, "symmetry": self.symmetry, "violations": self.violations,
                "not_verified": self.not_verified, "per_step": self.per_step, "tightness": self.tightness,
                "backend": self.backend, "detail": self.detail}


def trial_seed(seed: int, trial: int) -> np.random.SeedSequence:
    """The seed of trial ``trial``: ``SeedSequence(seed).spawn(n)[trial]`` for any ``n > trial``."""
    return np.random.SeedSequence(int(seed), spawn_key=(int(trial),))


# ------------------------------------------------------------------------------------------ geometry
def _wrap(x):
    return np.mod(x, 2 * math.pi)


def angle_distance(theta, arcs, symmetry: int = 1) -> np.ndarray:
    """Angular distance (radians) from each ``theta`` to the nearest arc ``(start, end)``, modulo ``2π/symmetry``.

    Examples
    --------
    >>> float(angle_distance(0.5, [(0.0, 0.4)])[0]).__round__(9)
    0.1
    >>> float(angle_distance(math.pi + 0.2, [(0.0, 0.4)], symmetry=2)[0])
    0.0
    """
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    best = np.full(th.shape, np.inf)
    period = 2 * math.pi / max(int(symmetry), 1)
    for j in range(max(int(symmetry), 1)):
        t = th + j * period
        for s, e in arcs:
            L = max(e - s, 0.0)
            d = _wrap(t - s)
            dist = np.where(d <= L, 0.0, np.minimum(d - L, 2 * math.pi - d))
            best = np.minimum(best, dist)
    return best


def _distances(geom, X):
    import shapely

    return np.asarray(shapely.distance(geom, shapely.points(X)), dtype=float) if len(X) else np.zeros(0)


def sample_geometry(rng, geom, n: int) -> np.ndarray:
    """Uniform points in a shapely geometry (area: inside; lines: along them; points: one of them)."""
    import shapely

    if n <= 0:
        return np.zeros((0, 2))
    if geom.area > 0:
        x0, y0, x1, y1 = geom.bounds
        out = np.empty((0, 2))
        while len(out) < n:
            c = rng.uniform([x0, y0], [x1, y1], (max(64, 2 * (n - len(out))), 2))
            out = np.vstack([out, c[shapely.contains_xy(geom, c[:, 0], c[:, 1])]])
        return out[:n]
    parts = list(getattr(geom, "geoms", [geom]))
    lines = [p for p in parts if p.length > 0]
    if lines:
        L = np.array([p.length for p in lines])
        j = rng.choice(len(lines), size=n, p=L / L.sum())
        t = rng.uniform(0, 1, n)
        return np.array([lines[jj].interpolate(tt, normalized=True).coords[0] for jj, tt in zip(j, t)])
    pts = np.asarray(shapely.get_coordinates(geom))
    return pts[rng.integers(len(pts), size=n)]


def _sample_orientations(rng, arcs, n, excluded=()):
    """Uniform orientations in the arcs, outside the excluded arcs (rejection, bounded)."""
    lens = np.array([max(e - s, 0.0) for s, e in arcs])
    out = np.empty(0)
    for _ in range(64):
        m = n - len(out)
        if m <= 0:
            break
        if lens.sum() <= 0:
            th = np.array([arcs[int(j)][0] for j in rng.integers(len(arcs), size=m)])
        else:
            j = rng.choice(len(arcs), size=m, p=lens / lens.sum())
            th = np.array([arcs[jj][0] for jj in j]) + rng.uniform(0, 1, m) * lens[j]
        if excluded:
            th = th[angle_distance(th, excluded) > 0]
        out = np.concatenate([out, th])
    return out[:n]


# ------------------------------------------------------------------------------------------ worlds
def _support_region(spec: PlanSpec):
    return region(spec.radius) if spec.is_disk else region(spec.polygon)


def _sample_world(rng, spec: PlanSpec, k: int, reg, kind=None):
    """Support points, loads and friction of one object (random kind unless given)."""
    kind = kind or ("uniform", "clustered", "adversarial")[int(rng.integers(3))]
    W, P = sample_supports(rng, reg, 1, k, kind)
    lo, hi = spec.mu_c
    u = rng.uniform()
    mu = lo if u < 0.2 else hi if u < 0.4 else float(rng.uniform(lo, hi))
    return W[0], P[0], float(mu), kind


def _beliefs_before(spec: PlanSpec):
    """``before[i][o]``: the belief of object ``o`` just before step ``i``."""
    cur = list(spec.initial)
    out = []
    for st in spec.steps:
        out.append(tuple(cur))
        cur[st.object] = st.belief
    return out


def _sample_state(rng, spec: PlanSpec, belief, excluded=()):
    """A pose uniform in a belief (a position piece and its orientation together when the plan ties them)."""
    if spec.is_disk:
        return sample_geometry(rng, belief.positions, 1)[0], 0.0
    if belief.pieces:
        ok = [p for p in belief.pieces if not excluded or angle_distance(p[0], excluded)[0] > 0]
        if ok:
            th, g = ok[int(rng.integers(len(ok)))]
            return sample_geometry(rng, g, 1)[0], float(th)
    th = _sample_orientations(rng, belief.orientations, 1, excluded)
    if len(th) == 0:
        th = np.array([belief.orientations[0][0]])
    return sample_geometry(rng, belief.positions, 1)[0], float(th[0])


@dataclass
class _Trial:
    id: int
    kind: str            # "random" or "adversarial"
    start: int           # first step executed
    objects: list        # per object: dict(X, theta, W, P, mu, support)
    attack: dict | None = None


def _make_trials(spec: PlanSpec, ids, seed: int, k: int, adversarial: bool, adv_cache=None) -> list:
    from . import adversary

    reg = _support_region(spec)
    before = _beliefs_before(spec)
    n_steps = len(spec.steps)
    out = []
    for t in ids:
        rng = np.random.default_rng(trial_seed(seed, t))
        adv = adversarial and (int(t) % 2 == 1)
        start = (int(t) // 2) % n_steps if adv else 0
        objs = []
        beliefs = before[start]
        first = spec.steps[start]
        for o in range(len(spec.initial)):
            excl = first.excluded if first.object == o else ()
            X, th = _sample_state(rng, spec, beliefs[o], excl)
            W, P, mu, kind = _sample_world(rng, spec, k, reg)
            objs.append({"X": np.asarray(X, float), "theta": float(th), "W": W, "P": P, "mu": mu, "support": kind})
        attack = None
        if adv:
            attack = adversary.choose(rng, spec, start, beliefs, objs, k, reg, adv_cache)
        out.append(_Trial(int(t), "adversarial" if adv else "random", start, objs, attack))
    return out


# ------------------------------------------------------------------------------------------ steps
def _rot(d):
    c, s = math.cos(d), math.sin(d)
    return np.array([[c, -s], [s, c]])


def _fence_step(spec: PlanSpec, shape, step, X, th, W, P, mu, policy=None):
    from .fence import FenceSpec, simulate_fence_push

    rec = step.fence
    h0, tlo, thi = rec.fence_frame()
    fs = FenceSpec(rec.angle, h0, tlo, thi, rec.travel)
    R = _rot(rec.direction)
    Xf = X @ R                      # world -> fence frame (rotate by -direction)
    run = simulate_fence_push(shape, Xf, th - rec.direction, fs, W, P, mu, support_policy=policy)
    Xw = run.final_cm @ R.T
    ah = fs.tangent
    drift = (run.final_cm - Xf) @ ah
    info = {"status": run.status, "reason": run.reason, "push_distance": run.push_distance,
            "aligned": run.aligned, "slid_off": run.slid_off, "drift": drift,
            "rotation": run.final_theta - (th - rec.direction),
            "span_lo": run.contact_span[:, 0], "span_hi": run.contact_span[:, 1], "t_lo": tlo, "t_hi": thi,
            "first_contact": run.first_contact}
    return Xw, run.final_theta + rec.direction, info


def _point_step(spec: PlanSpec, step, X, th, W, P, mu, progress=None, policy=None):
    from .integrate import simulate_point

    origin = (0.0, 0.0)
    if step.family == "spiral_herd" and "center" in step.params:
        origin = tuple(float(v) for v in step.params["center"])
    r = simulate_point(spec.radius, step.pusher_path, X, th, W, P, mu, origin=origin, progress=progress,
                       support_policy=policy)
    ok = r.converged & r.finished
    reason = tuple("" if o else ("the instantaneous quasi-static motion did not converge" if not c else
                                 "the integration step limit was reached")
                   for o, c in zip(ok, r.converged))
    info = {"status": np.where(ok, 0, 1), "reason": reason, "contact_length": r.contact_length,
            "encounters": r.encounters, "first_encounter_length": r.first_encounter_length,
            "first_encounter_done": r.first_encounter_done, "max_dist": r.max_dist,
            "rotation": r.rotation}
    if step.family == "spiral_herd":
        C = np.asarray(origin, dtype=float)
        info["final_dist"] = np.hypot(*(r.final_cm - C).T)
    return r.final_cm, r.final_theta, info


# bound checks: (name in the plan's bounds, observed key in the step info, "max" | "min", condition)
_CHECKS = {
    "fence_push": (("max_push_distance", "push_distance", "max"), ("min_push_distance", "push_distance", "min"),
                   ("tangential_drift", "abs_drift", "max"), ("max_rotation", "abs_rotation", "max")),
    "push_aside": (("encounter_max_used", "first_encounter_length", "max"),
                   ("encounter_min_used", "met_encounter_length", "min")),
    "spiral_herd": (("final_radius", "final_dist", "max"),),
}


def _observed(step, info):
    if step.family == "fence_push":
        info["abs_drift"] = np.abs(info["drift"])
        info["abs_rotation"] = np.abs(info["rotation"])
    if step.family == "push_aside":
        met = (info["encounters"] >= 1) & info["first_encounter_done"]
        info["met_encounter_length"] = np.where(met, info["first_encounter_length"], np.nan)
        info["first_encounter_length"] = np.where(info["encounters"] >= 1, info["first_encounter_length"], np.nan)
    return info


def _check_step(spec: PlanSpec, sym: int, step, X, th, info, a: float):
    """All checks of one step for N simulated states: (per-trial check dicts, per-trial ok flags)."""
    N = len(X)
    b = step.belief
    dp = _distances(b.positions, X)
    tolp = POS_TOL * a
    checks = [{} for _ in range(N)]
    ok = np.ones(N, dtype=bool)
    pos_ok = dp <= tolp
    for i in range(N):
        checks[i]["position"] = {"ok": bool(pos_ok[i]), "distance": float(dp[i]),
                                 "excess": float(max(dp[i] - tolp, 0.0))}
    ok &= pos_ok
    if not spec.is_disk and b.orientations is not None:
        da = angle_distance(th, b.orientations, sym)
        ori_ok = da <= ANG_TOL
        for i in range(N):
            checks[i]["orientation"] = {"ok": bool(ori_ok[i]), "distance": float(da[i]),
                                        "excess": float(max(da[i] - ANG_TOL, 0.0))}
        ok &= ori_ok
        if b.pieces:
            best = np.full(N, np.inf)
            for thp, g in b.pieces:
                match = angle_distance(th, [(thp, thp)], sym) <= ANG_TOL
                if match.any():
                    best = np.where(match, np.minimum(best, _distances(g, X)), best)
            pair_ok = best <= tolp
            for i in range(N):
                checks[i]["pair"] = {"ok": bool(pair_ok[i]), "distance": float(best[i]),
                                     "excess": float(max(best[i] - tolp, 0.0)) if math.isfinite(best[i]) else math.inf}
            ok &= pair_ok
    for name, key, kind in _CHECKS.get(step.family, ()):
        bound = step.bounds.get(name)
        if bound is None or not math.isfinite(bound) or key not in info:
            continue
        obs = np.asarray(info[key], dtype=float)
        slack = SIM_RTOL * abs(bound) + SIM_ATOL * a
        fin = np.isfinite(obs)
        bad = fin & ((obs > bound + slack) if kind == "max" else (obs < bound - slack))
        for i in range(N):
            if fin[i]:
                checks[i][name] = {"ok": not bool(bad[i]), "observed": float(obs[i]), "bound": float(bound),
                                   "kind": kind, "excess": float(max((obs[i] - bound) if kind == "max"
                                                                     else (bound - obs[i]), 0.0))}
        ok &= ~bad
    if step.family == "fence_push" and step.fence.stated and math.isfinite(step.fence.length):
        slid = np.asarray(info["slid_off"], dtype=bool)
        for i in range(N):
            checks[i]["contact_on_fence"] = {"ok": not bool(slid[i]), "slid_off": bool(slid[i])}
        ok &= ~slid
    return checks, ok


def _reason(checks):
    bad = [k for k, v in checks.items() if not v.get("ok", True)]
    good = [k for k, v in checks.items() if v.get("ok", True) and k in ("position", "orientation", "pair")]
    txt = "; ".join(f"{k} outside the guarantee (excess {checks[k].get('excess', 0):.3g})" if k in
                    ("position", "orientation", "pair") else f"{k} exceeded (observed {checks[k].get('observed')})"
                    if k != "contact_on_fence" else "the contact left the fence" for k in bad)
    if good:
        txt += "; " + ", ".join(good) + " inside"
    return txt


# ------------------------------------------------------------------------------------------ batches
def _run_trials(spec: PlanSpec, trial_ids: Sequence[int], seed: int, k: int, adversarial: bool = True,
                report: Callable | None = None, adv_cache=None) -> list:
    from .shape import part_shape

    shape = spec.radius if spec.is_disk else part_shape(spec.polygon)
    sym = 1 if spec.is_disk else shape.symmetry
    a = spec.radius
    trials = _make_trials(spec, trial_ids, seed, k, adversarial, adv_cache)
    N = len(trials)
    nobj = len(spec.initial)
    results = [{"trial": t.id, "kind": t.kind, "start_step": t.start, "steps": [], "violations": [],
                "not_verified": None, "attack": None if t.attack is None else t.attack.get("describe")}
               for t in trials]
    X = {o: np.array([t.objects[o]["X"] for t in trials]).reshape(N, 2) for o in range(nobj)}
    TH = {o: np.array([t.objects[o]["theta"] for t in trials], dtype=float) for o in range(nobj)}
    W = {o: np.array([t.objects[o]["W"] for t in trials]).reshape(N, k, 2) for o in range(nobj)}
    P = {o: np.array([t.objects[o]["P"] for t in trials]).reshape(N, k) for o in range(nobj)}
    MU = {o: np.array([t.objects[o]["mu"] for t in trials], dtype=float) for o in range(nobj)}
    alive = np.ones(N, dtype=bool)
    starts = np.array([t.start for t in trials])
    for si, step in enumerate(spec.steps):
        o = step.object
        run = np.nonzero(alive & (starts <= si))[0]
        if report:
            report(si, 0.0)
        if run.size == 0:
            continue
        # adversarial policies (state-dependent supports) of the trials attacking this step
        pol = [trials[i].attack.get("policy") if trials[i].attack and trials[i].start == si else None for i in run]
        groups = [(None, run[[p is None for p in pol]])]
        for pid in sorted({id(p) for p in pol if p is not None}):
            members = run[[p is not None and id(p) == pid for p in pol]]
            groups.append((next(p for p in pol if p is not None and id(p) == pid), members))
        for policy, idx in groups:
            if idx.size == 0:
                continue
            Xs, ths = X[o][idx], TH[o][idx]
            Ws, Ps, mus = W[o][idx], P[o][idx], MU[o][idx]
            if step.family == "fence_push":
                Xn, thn, info = _fence_step(spec, shape, step, Xs, ths, Ws, Ps, mus, policy=policy)
            else:
                frac = None
                if report:
                    def frac(f, si=si):
                        report(si, f)
                Xn, thn, info = _point_step(spec, step, Xs, ths, Ws, Ps, mus, frac, policy=policy)
            info = _observed(step, info)
            status = np.asarray(info["status"])
            checks, ok = _check_step(spec, sym, step, Xn, thn, info, a)
            for q, i in enumerate(idx):
                rec = {"step": si, "family": step.family, "object": int(o), "cm": Xn[q].tolist(), "theta": float(thn[q])}
                for key in ("push_distance", "drift", "rotation", "contact_length", "first_encounter_length",
                            "encounters", "final_dist", "slid_off", "span_lo", "span_hi"):
                    if key in info and np.ndim(info[key]) > 0:
                        v = info[key][q]
                        rec[key] = bool(v) if isinstance(v, (bool, np.bool_)) else float(v)
                res = results[i]
                if status[q] != 0:
                    res["not_verified"] = {"step": si, "family": step.family, "reason": info["reason"][q]}
                    rec["not_verified"] = info["reason"][q]
                    res["steps"].append(rec)
                    alive[i] = False
                    continue
                rec["checks"] = checks[q]
                res["steps"].append(rec)
                if not ok[q]:
                    t = trials[i]
                    w = t.objects[o]
                    res["violations"].append({
                        "step": si, "family": step.family, "object": int(o), "trial": int(t.id), "kind": t.kind,
                        "reason": _reason(checks[q]), "checks": checks[q], "cm": Xn[q].tolist(), "theta": float(thn[q]),
                        "world": {"seed": int(seed), "trial": int(t.id), "object": int(o), "kind": t.kind,
                                  "start_step": int(t.start), "center0": np.asarray(w["X"]).tolist(),
                                  "theta0": float(w["theta"]), "supports": np.asarray(w["W"]).tolist(),
                                  "loads": np.asarray(w["P"]).tolist(), "mu": float(w["mu"]),
                                  "support_kind": w["support"], "policy": None if policy is None else policy.name,
                                  "attack": results[i]["attack"]}})
            X[o][idx], TH[o][idx] = Xn, thn
        if report:
            report(si, 1.0)
    _check_goal(spec, sym, trials, results, X, TH, alive, seed)
    return results


def _check_goal(spec: PlanSpec, sym: int, trials, results, X, TH, alive, seed):
    """A successful plan claims its goal: every object's final position (and orientation) inside it."""
    g = spec.goal
    if not spec.success or (g.positions is None and g.orientations is None):
        return
    tolp = POS_TOL * spec.radius
    for o in X:
        run = np.nonzero(alive)[0]
        if run.size == 0:
            return
        checks = {}
        ok = np.ones(run.size, dtype=bool)
        if g.positions is not None:
            d = _distances(g.positions, X[o][run])
            checks["goal_position"] = d
            ok &= d <= tolp
        if g.orientations is not None and not spec.is_disk:
            da = angle_distance(TH[o][run], g.orientations, sym)
            checks["goal_orientation"] = da
            ok &= da <= ANG_TOL
        for q in np.nonzero(~ok)[0]:
            i = run[q]
            c = {k: {"ok": bool(v[q] <= (tolp if k == "goal_position" else ANG_TOL)), "distance": float(v[q])}
                 for k, v in checks.items()}
            results[i]["violations"].append({
                "step": len(spec.steps) - 1, "family": "goal", "object": int(o), "trial": int(trials[i].id),
                "kind": trials[i].kind, "reason": "final state outside the plan's goal: " + ", ".join(
                    f"{k} {'inside' if v['ok'] else 'outside'} (distance {v['distance']:.3g})" for k, v in c.items()),
                "checks": c, "cm": X[o][i].tolist(), "theta": float(TH[o][i]),
                "world": {"seed": int(seed), "trial": int(trials[i].id), "object": int(o), "kind": trials[i].kind}})


def _unique_orientation(spec: PlanSpec, sym: int, flat) -> list:
    """A goal of one orientation (up to the shape's symmetry): the final orientations of all trials agree."""
    tol = spec.goal.unique
    if not spec.success or tol is None or spec.is_disk:
        return []
    out = []
    last = len(spec.steps) - 1
    o = spec.steps[-1].object
    finals = [(r["trial"], s["theta"]) for r in flat for s in r["steps"]
              if s["step"] == last and s["object"] == o and "checks" in s]
    if len(finals) < 2:
        return out
    t0, th0 = finals[0]
    for t, th in finals[1:]:
        d = float(angle_distance(th, [(th0, th0)], sym)[0])
        if d > tol + ANG_TOL:
            out.append({"step": last, "family": "goal", "object": int(o), "trial": int(t), "kind": "",
                        "reason": f"the goal is one orientation up to the part's symmetry ({sym}), but trial {t} ends "
                                  f"{d:.6g} rad from trial {t0}",
                        "checks": {"goal_unique_orientation": {"ok": False, "distance": d, "tolerance": tol}},
                        "cm": None, "theta": float(th), "world": {"trial": int(t), "other_trial": int(t0)}})
            break
    return out


def run_batch(data: dict, trial_ids: Sequence[int], seed: int, k: int = 8, adversarial: bool = True) -> list:
    """Simulate the trials ``trial_ids`` of a plan (plain data in and out; runs in any process)."""
    return _run_trials(read_plan_data(data), trial_ids, seed, k, adversarial)


def _batches(trials: int, parts: int = 1):
    """Trial ranges ``(start, stop)``: a multiple of ``parts`` batches of near-equal size, each at most
    :data:`MAX_BATCH` trials (fewer batches than ``parts`` only when there are fewer trials)."""
    parts = max(1, min(int(parts), trials))
    n = parts * -(-trials // (parts * MAX_BATCH))
    n = min(n, trials)
    cuts = [trials * i // n for i in range(n + 1)]
    return [(cuts[i], cuts[i + 1]) for i in range(n)]


def _step_batches(trials: int, workers: int, n_steps: int, adversarial: bool):
    """Trial-id lists for ``workers`` processes that keep each step's adversarial trials together.

    An adversarial trial ``t`` (odd) attacks step ``(t // 2) % n_steps``, and each worker process
    builds the worst-case policies of the steps it attacks; with at least as many steps as workers,
    the steps are dealt to the workers (step ``s`` to group ``s % workers``, a random trial ``t`` to
    group ``(t // 2) % workers``) so that no policy is built twice. Otherwise (or with more trials
    than fit a batch) the contiguous ranges of :func:`_batches` are returned as lists. The results do
    not depend on the grouping: every trial is seeded by its id alone.
    """
    parts = _batches(trials, workers)
    if not adversarial or workers < 2 or n_steps < workers or len(parts) != workers:
        return [list(range(a, b)) for a, b in parts]
    groups = [[] for _ in range(workers)]
    for t in range(trials):
        g = ((t // 2) % n_steps) % workers if t % 2 == 1 else (t // 2) % workers
        groups[g].append(t)
    return [g for g in groups if g]


def _batch_size(b) -> int:
    return len(b) if isinstance(b, list) else b[1] - b[0]


_WORKER: dict = {}


def _init_worker(data: dict, queue=None):
    """Process-pool initializer: the plan is received and read once per worker process."""
    _WORKER["spec"] = read_plan_data(data)
    _WORKER["queue"] = queue


def _worker_batch(b: int, ids: list, seed: int, k: int, adversarial: bool) -> list:
    q = _WORKER.get("queue")
    last = [0.0]

    def report(step, frac):
        now = time.monotonic()
        if q is not None and (frac in (0.0, 1.0) or now - last[0] > 0.5):
            last[0] = now
            q.put((b, step, frac))

    return _run_trials(_WORKER["spec"], ids, seed, k, adversarial, report)


class _Progress:
    """Per-batch progress (step index and fraction within it), folded into one callback."""

    def __init__(self, callback, batches, n_steps, trials):
        self.cb = callback
        self.batches = batches
        self.n_steps = n_steps
        self.trials = trials
        self.state = {b: (0, 0.0) for b in range(len(batches))}
        self.done = set()

    def update(self, b, step, frac):
        self.state[b] = (step, frac)
        self.emit()

    def finish(self, b):
        self.done.add(b)
        self.state[b] = (self.n_steps, 1.0)
        self.emit()

    def emit(self):
        if self.cb is None:
            return
        sizes = [_batch_size(b) for b in self.batches]
        work = sum(sz * (min(st, self.n_steps) + (fr if st < self.n_steps else 0.0))
                   for sz, (st, fr) in zip(sizes, self.state.values()))
        finished = sum(sizes[b] for b in self.done)
        running = [(b, st) for b, (st, fr) in self.state.items() if b not in self.done]
        step = min((st for _, st in running), default=self.n_steps)
        info = {"trials_done": finished, "trials": self.trials, "fraction": work / max(self.trials * self.n_steps, 1),
                "step": int(step), "steps": self.n_steps, "batches_done": len(self.done),
                "batches": len(self.batches)}
        try:
            self.cb(info)
        except TypeError:                      # an old-style callback(done, total)
            self.cb(finished, self.trials)


def verify_plan(plan, trials: int = 100, seed: int = 0, workers: int = 0, scheduler: str | None = None,
                progress: Callable | None = None, k: int = 8, adversarial: bool = True) -> VerifyReport:
    """Run a plan's steps in ``trials`` sampled worlds and check every claim it makes.

    Parameters
    ----------
    plan : plan object, JSON text or dict
    trials, seed : int
        Trial ``i`` draws its world from :func:`trial_seed` ``(seed, i)``.
    workers : int
        Processes (``ProcessPoolExecutor``); 0 or 1 runs in this process.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``); overrides ``workers``.
    progress : callable, optional
        Called with a dict ``{trials_done, trials, fraction, step, steps, batches_done, batches}`` after
        every step of every batch and during long point-pusher steps.
    k : int
        Support points per world.
    adversarial : bool
        Odd trials attack one step each (default); False makes every trial random.

    Returns
    -------
    VerifyReport

    Raises
    ------
    primitives.errors.InputError
        For a document that is not a valid plan (e.g. a step of an unknown family).

    Examples
    --------
    >>> # verify_plan(plan, trials=1000, seed=1, workers=2).success
    """
    from primitives.errors import InputError

    if int(trials) < 1:
        raise InputError("trials", f"must be at least 1, got {trials}")
    if int(k) < 2 or int(k) > 64:
        raise InputError("k", f"support points must number 2 to 64, got {k}")
    data = load_plan_data(plan)
    spec = read_plan_data(data)
    trials = int(trials)
    n_steps = len(spec.steps)
    t0 = time.perf_counter()
    c0 = time.process_time()
    backend = "serial"
    if scheduler:
        try:
            from dask.distributed import Client
        except ImportError:  # pragma: no cover
            raise InputError("scheduler", "dask[distributed] is not installed (pip install 'sensorless[cluster]')") from None
        backend = f"dask:{scheduler}"
        with Client(scheduler, set_as_default=False) as client:
            slots = sum(client.nthreads().values()) or 1
            batches = _batches(trials, slots)
            prog = _Progress(progress, batches, n_steps, trials)
            shared = client.scatter(data, broadcast=True)
            futs = [client.submit(run_batch, shared, list(range(*b)), seed, k, adversarial, pure=False)
                    for b in batches]
            results = [None] * len(batches)
            for i, f in enumerate(futs):
                results[i] = f.result()
                prog.finish(i)
    elif workers and workers > 1:
        import concurrent.futures as cf
        import multiprocessing as mp
        import queue as queue_mod

        backend = f"process-pool:{workers}"
        batches = _step_batches(trials, workers, n_steps, adversarial)
        prog = _Progress(progress, batches, n_steps, trials)
        ctx = mp.get_context("spawn")
        results = [None] * len(batches)
        q = ctx.Queue()
        with cf.ProcessPoolExecutor(max_workers=min(workers, len(batches)), mp_context=ctx,
                                    initializer=_init_worker, initargs=(data, q)) as ex:
            futs = {ex.submit(_worker_batch, i, b, seed, k, adversarial): i for i, b in enumerate(batches)}
            pending = set(futs)
            while pending:
                done, pending = cf.wait(pending, timeout=0.25, return_when=cf.FIRST_COMPLETED)
                while True:
                    try:
                        bi, st, fr = q.get_nowait()
                    except queue_mod.Empty:
                        break
                    prog.update(bi, st, fr)
                for f in done:
                    i = futs[f]
                    results[i] = f.result()
                    prog.finish(i)
    else:
        batches = _batches(trials)
        prog = _Progress(progress, batches, n_steps, trials)
        results = []
        for i, b in enumerate(batches):
            def report(step, frac, i=i):
                prog.update(i, step, frac)
            results.append(_run_trials(spec, range(*b), seed, k, adversarial, report))
            prog.finish(i)
    flat = sorted((r for batch in results for r in batch), key=lambda r: r["trial"])
    violations = [v for r in flat for v in r["violations"]]
    not_verified = [{"trial": r["trial"], **r["not_verified"]} for r in flat if r["not_verified"]]
    per_step, tight = _tightness(spec, flat)
    sym = 1 if spec.is_disk else rotational_symmetry(spec.polygon)
    violations += _unique_orientation(spec, sym, flat)
    detail = {"trial_results": flat, "notes": list(spec.notes), "declared_symmetry": spec.declared_symmetry,
              "tolerances": {"position": POS_TOL, "orientation": ANG_TOL, "bound_rtol": SIM_RTOL,
                             "bound_atol": SIM_ATOL},
              "wall_time": time.perf_counter() - t0, "cpu_time_main": time.process_time() - c0,
              "adversarial": bool(adversarial), "support_points": int(k)}
    if not spec.is_disk and sym != spec.declared_symmetry:
        detail["notes"].append(f"the plan declares symmetry {spec.declared_symmetry}; the shape's is {sym} "
                               "(orientations were checked with the shape's)")
    return VerifyReport(trials=trials, seed=int(seed), steps=n_steps, violations=violations,
                        not_verified=not_verified, per_step=per_step, tightness=tight, backend=backend,
                        symmetry=sym, detail=detail)


def _tightness(spec: PlanSpec, flat):
    """Per step: counts and, for every checked bound, the observed extreme and the tightness."""
    per_step, tight = [], {}
    for si, st in enumerate(spec.steps):
        recs = [s for r in flat for s in r["steps"] if s["step"] == si]
        ver = [s for s in recs if "checks" in s]
        row = {"step": si, "family": st.family, "trials": len(recs), "verified": len(ver),
               "not_verified": len(recs) - len(ver),
               "violations": sum(1 for r in flat for v in r["violations"] if v["step"] == si),
               "adversarial_trials": sum(1 for r in flat if r["kind"] == "adversarial" and r["start_step"] == si),
               "bounds": {}}
        for name, _key, kind in _CHECKS.get(st.family, ()):
            vals = [s["checks"][name]["observed"] for s in ver if name in s["checks"]]
            bound = st.bounds.get(name)
            if not vals or bound is None or not math.isfinite(bound):
                continue
            obs = max(vals) if kind == "max" else min(vals)
            slack = SIM_RTOL * abs(bound) + SIM_ATOL * spec.radius
            if kind == "max":
                # a zero maximum met to within the slack is attained
                t = obs / bound if bound > slack else (1.0 if obs <= bound + slack else math.inf)
            elif bound <= 0:
                t = math.nan          # a trivial lower bound: nothing to approach
            else:
                t = bound / obs if obs > 0 else math.inf
            row["bounds"][name] = {"bound": bound, "observed": obs, "kind": kind, "tightness": t}
            if not math.isnan(t):
                tight[f"step{si}:{st.family}:{name}"] = t
        if st.family == "fence_push" and st.fence is not None and math.isfinite(st.fence.length):
            lo = [s["span_lo"] for s in ver if "span_lo" in s and math.isfinite(s["span_lo"])]
            hi = [s["span_hi"] for s in ver if "span_hi" in s and math.isfinite(s["span_hi"])]
            if lo and hi:
                used = max(hi) - min(lo)
                row["fence"] = {"length": st.fence.length, "used": used, "used_fraction": used / st.fence.length,
                                "stated": st.fence.stated}
        per_step.append(row)
    return per_step, tight


def replay_trial(plan, seed: int, trial: int, k: int = 8, adversarial: bool = True) -> TrialResult:
    """Re-run one trial of :func:`verify_plan` (its world is rebuilt from ``seed`` and ``trial``)."""
    data = load_plan_data(plan)
    return _run_trials(read_plan_data(data), [int(trial)], int(seed), k, adversarial)[0]


def replay_world(world: dict) -> dict:
    """Re-simulate a violation world reported by :mod:`simulator.attack` (by its ``kind``)."""
    from .integrate import simulate_fence, simulate_point

    kind = world.get("kind")
    W = np.asarray(world["supports"], dtype=float)[None]
    P = np.asarray(world["loads"], dtype=float)[None]
    mu = float(world["mu"])
    if kind == "fence":
        r = simulate_fence(np.asarray(world["part"]), world["orientation"], world["fence_angle"], W, P, mu)
        return {"distance": float(r.distance[0]), "aligned": bool(r.aligned[0]), "rotation": float(r.rotation[0])}
    if kind == "push_aside":
        a = float(world["radius"])
        b = float(world["beta"])
        y = a * math.sin(b)
        x0 = -a * math.cos(b)
        r = simulate_point(a, [(x0 - 2 * a, y), (x0 + 50 * a, y)], np.zeros((1, 2)), 0.0, W, P, mu,
                           stop_after_first=True)
        return {"encounter": float(r.first_encounter_length[0]), "rotation": float(abs(r.first_encounter_rotation[0]))}
    if kind == "cor_sketch":
        from .attack import sketch_worlds

        m = sketch_worlds(world["contact"], world["edge_angle"], np.array([mu]), W, P)
        return {"cor": m.cor[0].tolist(), "mode": int(m.mode[0])}
    if kind == "spiral_herd":
        a = float(world["radius"])
        C = np.asarray(world["center"], dtype=float)
        r = simulate_point(a, np.asarray(world["path"], dtype=float), np.asarray(world["center0"])[None],
                           world["theta0"], W, P, mu, origin=C)
        return {"final_dist": float(np.linalg.norm(r.final_cm[0] - C))}
    from primitives.errors import InputError

    raise InputError("world.kind", f"unknown world kind {kind!r}")
