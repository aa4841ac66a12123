"""Replaying whole plans step by step in sampled concrete worlds.

A *trial* draws one concrete world for each object of a plan -- an initial
pose inside the plan's initial belief, a support distribution and a
pusher-part friction inside the belief's interval -- from its own seed
(``SeedSequence(seed).spawn(trials)[i]``), then executes every step of the
plan with the simulator and checks that the simulated state after the step
lies in the step's guaranteed belief.

Trials are grouped in batches, each batch simulated vectorised; batches run
serially, in a :class:`concurrent.futures.ProcessPoolExecutor`, or on a Dask
cluster. Every world is integrated with its own step sizes, iteration counts
and budgets, so a trial's result does not depend on which other trials share
its batch: batches are as large as the workers allow (one per worker, at most
:data:`MAX_BATCH` trials), and the results are identical for every backend,
worker count and batch layout.

Only plain data crosses process boundaries: the plan (sent once per worker
process) and integer trial ranges.

Commanded motions per family (all from the plan's parameters / paths):

* ``push_aside`` -- a point pusher on the step's straight stroke;
* ``spiral_herd`` -- a point pusher on the step's spiral polyline;
* ``fence_push`` -- a straight fence (``direction``, ``angle``) starting with
  its front line at the offset ``h0`` just behind the belief's occupancy and
  advancing ``travel`` (the step's ``required_travel`` when not given). The
  part turns about its contact vertex until flush; a flush part then
  translates with the fence (stick, or slip with the force on the cone edge)
  if the force line through its CM meets the flush edge, which is checked.
"""
from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .integrate import apply2, convex_hull_ccw, dot2, rot, simulate_fence, simulate_point
from .sampling import region, sample_supports

__all__ = ["MAX_BATCH", "TrialResult", "trial_seed", "VerifyReport", "load_plan_data", "run_batch", "verify_plan", "replay_trial",
           "replay_world"]

MAX_BATCH = 1000    # trials per batch at most (larger batches amortise the per-step overhead)
POS_TOL = 1e-6      # relative to the part's radius: slack for membership of positions
ANG_TOL = 1e-6      # radians


@dataclass
class VerifyReport:
    """Result of :func:`verify_plan` (``success``: no violation)."""

    trials: int
    seed: int
    steps: int
    violations: list[dict]
    tightness: dict[str, float]
    per_step: list[dict]
    backend: str
    unsimulated: int = 0
    detail: dict[str, Any] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return not self.violations

    def to_dict(self) -> dict:
        return {"success": self.success, "trials": self.trials, "seed": self.seed, "steps": self.steps,
                "violations": self.violations, "tightness": self.tightness, "per_step": self.per_step,
                "backend": self.backend, "unsimulated": self.unsimulated, "detail": self.detail}


TrialResult = dict


# ------------------------------------------------------------------------------------ plan data
def load_plan_data(plan) -> dict:
    """Plain-data view of a plan: a :class:`planner.result.Plan`, its JSON text, or the parsed dict."""
    if isinstance(plan, dict):
        return plan
    if isinstance(plan, str):
        return json.loads(plan)
    return json.loads(plan.to_json())


def _plan_objects(data):
    """Rebuild the plan (beliefs as objects) from plain data (inside a worker)."""
    from planner.result import Plan

    return Plan.from_dict(data)


def _sample_arcs(rng, arcs, n):
    """Uniform orientations in an ArcSet."""
    iv = arcs.intervals()
    lens = np.array([e - s for s, e in iv])
    if lens.sum() <= 0:
        return np.array([iv[int(rng.integers(len(iv)))][0] for _ in range(n)])
    j = rng.choice(len(iv), size=n, p=lens / lens.sum())
    u = rng.uniform(0, 1, n)
    return np.array([iv[jj][0] + uu * lens[jj] for jj, uu in zip(j, u)])


def _sample_trial(rng, belief, k: int):
    """(center, theta, supports, loads, mu) for one object."""
    from .attack import sample_in_region

    X = sample_in_region(rng, belief.positions, 1)[0]
    th = 0.0 if belief.is_disk else float(_sample_arcs(rng, belief.orientations, 1)[0])
    if belief.is_disk:
        reg = region(belief.shape.radius)
    else:
        reg = region(np.asarray(belief.shape.exterior.coords)[:-1])
    kind = ("uniform", "clustered", "adversarial")[int(rng.integers(3))]
    W, P = sample_supports(rng, reg, 1, k, kind)
    lo, hi = belief.mu_c
    u = rng.uniform()
    mu = lo if u < 0.2 else hi if u < 0.4 else float(rng.uniform(lo, hi))
    return X, th, W[0], P[0], mu, kind


# ------------------------------------------------------------------------------------ steps
def _contains(belief, X, th, a, sym):
    """Membership of simulated states (N,) in a guaranteed belief, with the stated tolerances."""
    import shapely

    reg = belief.positions.buffer(POS_TOL * a)
    # inside or on the boundary (distance 0), vectorised over the trials
    okp = shapely.intersects_xy(reg, X[:, 0], X[:, 1]) if len(X) else np.zeros(0, bool)
    if belief.is_disk:
        return okp, np.ones(len(X), bool)
    arcs = belief.orientations
    if sym > 1:
        arcs = arcs.modulo(2 * math.pi / sym)
    oko = np.asarray(arcs.contains(th, tol=ANG_TOL), dtype=bool)
    return okp, oko


def _point_step(path, a, X, th, W, P, mu):
    r = simulate_point(a, path, X, th, W, P, mu)
    return r.final_cm, r.final_theta, {"contact_length": r.contact_length, "encounters": r.encounters,
                                       "converged": r.converged}


def _fence_step(params, bounds, detail, shape, X, th, W, P, mu):
    """Fence push in the world: returns final CM, orientation and per-trial info."""
    d = float(params["direction"])
    al = float(params.get("angle", math.pi / 2))
    nh = np.array([math.sin(al), -math.cos(al)])
    ah = np.array([math.cos(al), math.sin(al)])
    Rd = rot(-d)
    Xf = apply2(X, Rd.T)              # fence frame (per-row arithmetic throughout: see dot2)
    thf = th - d
    h0 = float(detail["fence_frame"]["h0"])
    travel = params.get("travel")
    T = float(travel) if travel is not None else float(bounds["required_travel"]["value"])
    sa = math.sin(al)
    N = len(X)
    info = {"distance": np.full(N, np.nan), "aligned": np.zeros(N, bool), "stable": np.ones(N, bool),
            "converged": np.ones(N, bool)}
    if hasattr(shape, "radius"):       # disk against a fence: contact -a n, integrated in one go
        a = shape.radius
        c = np.tile(-a * nh, (N, 1))
        s_c = (dot2(Xf, nh) - a - h0) / sa
        remain = np.maximum(T - s_c, 0.0)
        Xn, thn = Xf.copy(), thf.copy()
        nsteps = 64
        from .integrate import _rotate
        from .quasistatic import solve_motion

        def f(t_):
            m = solve_motion(_rotate(W, t_), P, c, np.tile(nh, (N, 1)), np.tile([1.0, 0.0], (N, 1)), mu)
            info["converged"] &= m.converged
            return m.twist
        h = remain / nsteps
        for _ in range(nsteps):      # classical RK4 in the advance (smooth: fixed contact geometry)
            k1 = f(thn); k2 = f(thn + 0.5 * h * k1[:, 2]); k3 = f(thn + 0.5 * h * k2[:, 2]); k4 = f(thn + h * k3[:, 2])
            inc = h[:, None] * (k1 + 2 * k2 + 2 * k3 + k4) / 6
            Xn = Xn + inc[:, :2]
            thn = thn + inc[:, 2]
        # exact normal coordinate
        Xn = Xn + (h0 + np.maximum(T, s_c) * sa + a - dot2(Xn, nh))[:, None] * nh * (remain > 0)[:, None]
        return apply2(Xn, Rd), thn + d, info
    poly = np.asarray(shape.exterior.coords)[:-1]
    hull = convex_hull_ccw(poly)
    Vw = np.einsum("nij,mj->nmi", rot(thf), hull)
    rmin = dot2(Vw, nh).min(axis=1)
    s_c = (dot2(Xf, nh) + rmin - h0) / sa
    remain = T - s_c
    out_X = Xf.copy()
    out_th = thf.copy()
    touch = remain > 0
    if touch.any():
        ii = np.nonzero(touch)[0]
        # each world with its own budget: the travel left after its first contact
        r = simulate_fence(poly, thf[ii], al, W[ii], P[ii], mu[ii], max_advance=remain[ii])
        dist = np.where(r.aligned, r.distance, np.inf)
        fX = r.final_cm
        fth = r.final_theta
        info["distance"][ii] = dist
        info["aligned"][ii] = np.isfinite(dist)
        info["converged"][ii] = r.converged
        # flush phase: translation for the rest of the travel
        rest = np.where(np.isfinite(dist), remain[ii] - dist, 0.0)
        nu = np.arctan(mu[ii])
        phi = np.clip(math.pi / 2 - al, -nu, nu)
        fang = al - math.pi / 2 + phi
        F = np.stack([np.cos(fang), np.sin(fang)], 1)
        v = F * (sa / np.cos(phi))[:, None]
        # stability: the force line through the CM meets the flush edge
        Vf = np.einsum("nij,mj->nmi", rot(fth), hull)
        off = dot2(Vf, nh)
        lowest = off.min(axis=1, keepdims=True)
        on = off <= lowest + 1e-7 * np.abs(hull).max()
        tpos = dot2(Vf, ah)
        tmin = np.where(on, tpos, np.inf).min(axis=1)
        tmax = np.where(on, tpos, -np.inf).max(axis=1)
        # point where the line CM + t F meets the fence line n.(x) = lowest
        with np.errstate(divide="ignore", invalid="ignore"):
            tt = lowest[:, 0] / dot2(F, nh)
        hit = dot2(tt[:, None] * F, ah)
        stable = (hit >= tmin - 1e-9) & (hit <= tmax + 1e-9)
        info["stable"][ii] = stable | (rest <= 0)
        # initial CM at X (fence frame), contact at s_c
        out_X[ii] = Xf[ii] + fX + rest[:, None] * v
        out_th[ii] = fth
    return apply2(out_X, Rd), out_th + d, info


# ------------------------------------------------------------------------------------ batches
def trial_seed(seed: int, trial: int) -> np.random.SeedSequence:
    """The seed of trial ``trial``: ``SeedSequence(seed).spawn(n)[trial]`` for any ``n > trial``."""
    return np.random.SeedSequence(int(seed), spawn_key=(int(trial),))


def run_batch(data: dict, trial_ids: Sequence[int], seed: int, k: int = 8) -> list[TrialResult]:
    """Simulate the trials ``trial_ids`` of a plan (plain data in and out; runs in any process)."""
    return _run_trials(data, _plan_objects(data), trial_ids, seed, k)


def _run_trials(data: dict, plan, trial_ids: Sequence[int], seed: int, k: int) -> list[TrialResult]:
    nobj = len(plan.initial)
    worlds = []
    for t in trial_ids:
        rng = np.random.default_rng(trial_seed(seed, t))
        worlds.append([_sample_trial(rng, plan.initial[o], k) for o in range(nobj)])
    N = len(trial_ids)
    state_X = {o: np.array([worlds[i][o][0] for i in range(N)]) for o in range(nobj)}
    state_th = {o: np.array([worlds[i][o][1] for i in range(N)], dtype=float) for o in range(nobj)}
    Wk = {o: np.array([worlds[i][o][2] for i in range(N)]) for o in range(nobj)}
    Pk = {o: np.array([worlds[i][o][3] for i in range(N)]) for o in range(nobj)}
    muk = {o: np.array([worlds[i][o][4] for i in range(N)]) for o in range(nobj)}
    results = [{"trial": int(t), "violations": [], "steps": [], "unsimulated": 0} for t in trial_ids]
    for si, step in enumerate(plan.steps):
        o = step.object
        b0 = plan.initial[o]
        shape = b0.shape
        a = b0.radius
        X, th = state_X[o], state_th[o]
        fam = step.family
        raw = data["steps"][si]
        info = {}
        if fam in ("push_aside", "spiral_herd"):
            if step.pusher_path is None:
                raise ValueError(f"step {si}: no pusher path")
            path = np.asarray(step.pusher_path.coords)
            Xn, thn, info = _point_step(path, a, X, th, Wk[o], Pk[o], muk[o])
        elif fam == "fence_push":
            Xn, thn, info = _fence_step(step.params, raw.get("bounds", {}), raw.get("detail") or
                                        _fence_detail(step, b0_prev(plan, si)), shape, X, th, Wk[o], Pk[o], muk[o])
        else:
            for r in results:
                r["unsimulated"] += 1
            continue
        okp, oko = _contains(step.belief, Xn, thn, a, getattr(step.belief, "symmetry", 1))
        stable = info.get("stable", np.ones(N, bool))
        for i in range(N):
            rec = {"step": si, "family": fam, "cm": Xn[i].tolist(), "theta": float(thn[i])}
            if "distance" in info:
                rec["distance"] = float(info["distance"][i])
            if "contact_length" in info:
                rec["contact_length"] = float(info["contact_length"][i])
            results[i]["steps"].append(rec)
            if not stable[i]:
                results[i]["unsimulated"] += 1
                continue
            if not (okp[i] and oko[i]):
                wi = worlds[i][o]
                results[i]["violations"].append({
                    "step": si, "family": fam, "object": int(o),
                    "reason": ("position outside the guaranteed belief" if not okp[i] else
                               "orientation outside the guaranteed belief"),
                    "cm": Xn[i].tolist(), "theta": float(thn[i]),
                    "world": {"seed": int(seed), "trial": int(trial_ids[i]), "object": int(o),
                              "center0": wi[0].tolist(), "theta0": float(wi[1]), "supports": wi[2].tolist(),
                              "loads": wi[3].tolist(), "mu": float(wi[4]), "support_kind": wi[5]}})
        state_X[o], state_th[o] = Xn, thn
    return results


def b0_prev(plan, si):
    """Belief of the object before step ``si``."""
    o = plan.steps[si].object
    prev = plan.initial[o]
    for s in plan.steps[:si]:
        if s.object == o:
            prev = s.belief
    return prev


def _fence_detail(step, belief_before):
    """Recompute the fence frame offset ``h0`` of a step: the front line just behind the occupancy."""
    d = float(step.params["direction"])
    al = float(step.params.get("angle", math.pi / 2))
    nh = np.array([math.sin(al), -math.cos(al)])
    import shapely

    coords = np.asarray(shapely.get_coordinates(belief_before.positions))
    Xf = coords @ rot(-d).T
    return {"fence_frame": {"h0": float((Xf @ nh).min() - belief_before.radius)}}


def _batches(trials: int, parts: int = 1):
    """Trial ranges ``(start, stop)``: a multiple of ``parts`` batches of near-equal size, each at most
    :data:`MAX_BATCH` trials (fewer batches than ``parts`` only when there are fewer trials)."""
    parts = max(1, min(int(parts), trials))
    n = parts * -(-trials // (parts * MAX_BATCH))
    n = min(n, trials)
    cuts = [trials * i // n for i in range(n + 1)]
    return [(cuts[i], cuts[i + 1]) for i in range(n)]


_WORKER: dict = {}


def _init_worker(data: dict):
    """Process-pool initializer: the plan is received and rebuilt once per worker process."""
    _WORKER["data"] = data
    _WORKER["plan"] = _plan_objects(data)


def _worker_batch(start: int, stop: int, seed: int, k: int) -> list[TrialResult]:
    return _run_trials(_WORKER["data"], _WORKER["plan"], range(start, stop), seed, k)


def verify_plan(plan, trials: int = 100, seed: int = 0, workers: int = 0, scheduler: str | None = None,
                progress: Callable[[int, int], None] | None = None, k: int = 8) -> VerifyReport:
    """Run a plan's steps in ``trials`` sampled worlds and check every guaranteed belief.

    Parameters
    ----------
    plan : planner.result.Plan, JSON text or dict
    trials, seed : int
        Trial ``i`` draws its world from ``SeedSequence(seed).spawn(trials)[i]``.
    workers : int
        Processes (``ProcessPoolExecutor``); 0 or 1 runs in this process.
    scheduler : str, optional
        Address of a Dask distributed scheduler (``tcp://host:port``); overrides ``workers``.
    progress : callable(done, total), optional
    k : int
        Support points per world.

    Returns
    -------
    VerifyReport

    Examples
    --------
    >>> # verify_plan(plan, trials=1000, seed=1, workers=2).success
    """
    from primitives.errors import InputError

    if int(trials) < 1:
        raise InputError("trials", f"must be at least 1, got {trials}")
    data = load_plan_data(plan)
    if not data.get("steps"):
        raise InputError("plan", "the plan has no steps to verify")
    trials = int(trials)
    results: list[list[TrialResult]] = []
    done = 0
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
            results = [None] * len(batches)
            shared = client.scatter(data, broadcast=True)
            futs = [client.submit(run_batch, shared, list(range(*b)), seed, k, pure=False) for b in batches]
            for i, f in enumerate(futs):
                results[i] = f.result()
                done += batches[i][1] - batches[i][0]
                if progress:
                    progress(done, trials)
    elif workers and workers > 1:
        import concurrent.futures as cf
        import multiprocessing as mp

        backend = f"process-pool:{workers}"
        batches = _batches(trials, workers)
        results = [None] * len(batches)
        ctx = mp.get_context("spawn")
        with cf.ProcessPoolExecutor(max_workers=min(workers, len(batches)), mp_context=ctx,
                                    initializer=_init_worker, initargs=(data,)) as ex:
            futs = {ex.submit(_worker_batch, b[0], b[1], seed, k): i for i, b in enumerate(batches)}
            for f in cf.as_completed(futs):
                i = futs[f]
                results[i] = f.result()
                done += batches[i][1] - batches[i][0]
                if progress:
                    progress(done, trials)
    else:
        plan_obj = _plan_objects(data)
        for b in _batches(trials):
            results.append(_run_trials(data, plan_obj, range(*b), seed, k))
            done += b[1] - b[0]
            if progress:
                progress(done, trials)
    flat = [r for batch in results for r in batch]
    violations = [v for r in flat for v in r["violations"]]
    unsim = sum(r["unsimulated"] for r in flat)
    per_step, tight = _tightness(data, flat)
    return VerifyReport(trials=int(trials), seed=int(seed), steps=len(data["steps"]), violations=violations,
                        tightness=tight, per_step=per_step, backend=backend, unsimulated=unsim,
                        detail={"trial_results": flat})


def _tightness(data, flat):
    """Per-step worst observed against the bounds the plan states (push distance, encounter length)."""
    per_step = []
    tight = {}
    for si, st in enumerate(data["steps"]):
        recs = [r["steps"][si] for r in flat if len(r["steps"]) > si]
        row = {"step": si, "family": st["family"]}
        b = st.get("bounds", {})
        if st["family"] == "fence_push":
            d = np.array([x.get("distance", np.nan) for x in recs], dtype=float)
            d = d[np.isfinite(d)]
            bm = b.get("max_push_distance", {}).get("value")
            if d.size:
                row["distance_max"] = float(d.max())
            if bm not in (None, "inf") and d.size:
                row["max_push_distance"] = float(bm)
                row["tightness"] = float(d.max() / float(bm)) if float(bm) > 0 else float("nan")
        if st["family"] in ("push_aside", "spiral_herd"):
            cl = np.array([x.get("contact_length", np.nan) for x in recs], dtype=float)
            if cl.size:
                row["contact_length_max"] = float(np.nanmax(cl))
            em = b.get("encounter_max_used", {}).get("value")
            if st["family"] == "push_aside" and em not in (None, "inf") and cl.size and float(em) > 0:
                row["encounter_max_used"] = float(em)
                row["tightness"] = float(np.nanmax(cl) / float(em))
            fr = b.get("final_radius", {}).get("value")
            if st["family"] == "spiral_herd" and fr not in (None, "inf") and recs:
                C = np.asarray(st["params"]["center"], dtype=float)
                fd = np.array([np.linalg.norm(np.asarray(x["cm"]) - C) for x in recs])
                row["final_dist_max"] = float(fd.max())
                row["final_radius"] = float(fr)
                row["tightness"] = float(fd.max() / float(fr)) if float(fr) > 0 else float("nan")
        per_step.append(row)
        if "tightness" in row:
            tight[f"step{si}:{st['family']}"] = row["tightness"]
    return per_step, tight


def replay_trial(plan, seed: int, trial: int, k: int = 8) -> TrialResult:
    """Re-run one trial of :func:`verify_plan` (the world is rebuilt from ``seed`` and ``trial``)."""
    data = load_plan_data(plan)
    return run_batch(data, [int(trial)], int(seed), k)[0]


def replay_world(world: dict) -> dict:
    """Re-simulate a violation world reported by :mod:`simulator.attack` (by its ``kind``)."""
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
