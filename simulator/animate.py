"""Animation of one simulated execution (part, pusher, COR trace) with matplotlib.

GIF files use matplotlib's Pillow writer (Pillow comes with matplotlib); MP4
needs ffmpeg on the PATH, and :func:`check_writer` fails with a clear message
when it is absent.
"""
from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

__all__ = ["check_writer", "animate_plan", "animate_frames", "plan_frames"]


def check_writer(path) -> str:
    """The matplotlib writer for ``path`` (``"pillow"`` for .gif, ``"ffmpeg"`` for .mp4)."""
    from primitives.errors import InputError

    suffix = Path(path).suffix.lower()
    if suffix == ".gif":
        return "pillow"
    if suffix == ".mp4":
        if shutil.which("ffmpeg") is None:
            raise InputError("--animate", "writing .mp4 needs ffmpeg on the PATH (not found); use a .gif instead")
        return "ffmpeg"
    raise InputError("--animate", f"must end in .gif or .mp4, got {Path(path).name!r}")


class _Disk:
    def __init__(self, radius):
        self.radius = float(radius)


def plan_frames(plan, seed: int, trial: int, max_frames: int = 240, adversarial: bool = True, k: int = 8):
    """Frames of trial ``trial`` of a plan (as :func:`simulator.replay.verify_plan` runs it): per frame the
    part pose, the pusher point or the fence's front segment, and the COR (world frame)."""
    import shapely

    from .fence import FenceSpec, simulate_fence_push
    from .integrate import simulate_point
    from .plan_data import load_plan_data, read_plan_data
    from .replay import _make_trials
    from .shape import part_shape

    spec = read_plan_data(load_plan_data(plan))
    t = _make_trials(spec, [int(trial)], int(seed), k, adversarial)[0]
    shape = _Disk(spec.radius) if spec.is_disk else shapely.Polygon(spec.polygon)
    sim_shape = spec.radius if spec.is_disk else part_shape(spec.polygon)
    state = {o: (np.asarray(w["X"], float), float(w["theta"])) for o, w in enumerate(t.objects)}
    frames = []
    for si, step in enumerate(spec.steps):
        if si < t.start:
            continue
        o = step.object
        X, th = state[o]
        w = t.objects[o]
        if step.family in ("push_aside", "spiral_herd"):
            r = simulate_point(spec.radius, step.pusher_path, X[None], th, w["W"][None], w["P"][None], w["mu"],
                               record=[0])
            tr = r.trace[0]
            for q in range(len(tr["s"])):
                frames.append({"step": si, "cm": tr["cm"][q], "theta": float(tr["theta"][q]),
                               "pusher": tr["pusher"][q], "cor": tr["cor"][q], "fence": None})
            state[o] = (r.final_cm[0], float(r.final_theta[0]))
            continue
        rec = step.fence
        h0, tlo, thi = rec.fence_frame()
        fs = FenceSpec(rec.angle, h0, tlo, thi, rec.travel)
        c, s_ = math.cos(rec.direction), math.sin(rec.direction)
        Rw = np.array([[c, -s_], [s_, c]])
        Xf = X @ Rw
        r = simulate_fence_push(sim_shape, Xf[None], th - rec.direction, fs, w["W"][None], w["P"][None], w["mu"],
                                record=[0])
        tr = r.trace[0]
        R = spec.radius
        for q in range(len(tr["s"])):
            sq = float(tr["s"][q])
            foot = (h0 + sq * math.sin(rec.angle)) * fs.normal
            cmf = np.asarray(tr["cm"][q])
            tc = cmf @ fs.tangent
            lo = tlo if math.isfinite(tlo) else tc - 3 * R
            hi = thi if math.isfinite(thi) else tc + 3 * R
            ends = np.array([foot + (lo + sq * math.cos(rec.angle)) * fs.tangent,
                             foot + (hi + sq * math.cos(rec.angle)) * fs.tangent])
            frames.append({"step": si, "cm": Rw @ cmf, "theta": float(tr["theta"][q]) + rec.direction,
                           "pusher": None, "cor": np.array([np.nan, np.nan]), "fence": ends @ Rw.T})
        state[o] = (Rw @ r.final_cm[0], float(r.final_theta[0]) + rec.direction)
        if r.status[0] != 0:
            break
    if len(frames) > max_frames:
        keep = np.linspace(0, len(frames) - 1, max_frames).round().astype(int)
        frames = [frames[i] for i in keep]
    return frames, shape, spec


def animate_frames(frames, shape, path, fps: int = 20, title: str = "") -> Path:
    """Render frames (see :func:`plan_frames`) to ``path`` (.gif or .mp4)."""
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.patches import Circle
    from matplotlib.patches import Polygon as MPoly

    writer = check_writer(path)
    pts = np.array([f["cm"] for f in frames])
    R = shape.radius if hasattr(shape, "radius") else float(np.max(np.hypot(*np.asarray(shape.exterior.coords).T)))
    lo = pts.min(axis=0) - 3 * R
    hi = pts.max(axis=0) + 3 * R
    pp = np.array([f["pusher"] for f in frames if f["pusher"] is not None])
    if len(pp):
        lo = np.minimum(lo, pp.min(axis=0) - R)
        hi = np.maximum(hi, pp.max(axis=0) + R)
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_title(title or "simulated execution")
    if hasattr(shape, "radius"):
        body = Circle((0, 0), R, fc="#9ecae1", ec="k")
        mark, = ax.plot([], [], "k-", lw=1)
    else:
        base = np.asarray(shape.exterior.coords)[:-1]
        body = MPoly(base, closed=True, fc="#9ecae1", ec="k")
        mark = None
    ax.add_patch(body)
    pusher, = ax.plot([], [], "ro", ms=5)
    fence, = ax.plot([], [], "k-", lw=3)
    cor_tr, = ax.plot([], [], "g.", ms=3, label="COR")
    cm_tr, = ax.plot([], [], "b-", lw=0.8, label="CM")
    ax.legend(loc="upper right", fontsize=7)
    cors = []

    def draw(i):
        f = frames[i]
        c, th = np.asarray(f["cm"]), f["theta"]
        if hasattr(shape, "radius"):
            body.center = tuple(c)
            mark.set_data([c[0], c[0] + R * math.cos(th)], [c[1], c[1] + R * math.sin(th)])
        else:
            Rm = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
            body.set_xy(base @ Rm.T + c)
        if f["pusher"] is not None:
            pusher.set_data([f["pusher"][0]], [f["pusher"][1]])
        else:
            pusher.set_data([], [])
        if f["fence"] is not None:
            ends = np.asarray(f["fence"])
            fence.set_data(ends[:, 0], ends[:, 1])
        else:
            fence.set_data([], [])
        cor = np.asarray(f["cor"], dtype=float)
        if np.all(np.isfinite(cor)) and np.all(np.abs(cor - c) < 20 * R):
            cors.append(cor)
        if cors:
            cc = np.array(cors)
            cor_tr.set_data(cc[:, 0], cc[:, 1])
        cm_tr.set_data(pts[: i + 1, 0], pts[: i + 1, 1])
        return body, pusher, fence, cor_tr, cm_tr

    anim = animation.FuncAnimation(fig, draw, frames=len(frames), interval=1000 / fps, blit=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    anim.save(str(path), writer=writer, fps=fps)
    plt.close(fig)
    return path


def animate_plan(plan, seed: int, trial: int, path) -> Path:
    """Simulate trial ``trial`` of ``plan`` and render it to ``path``."""
    frames, shape, _ = plan_frames(plan, seed, trial)
    if not frames:
        from primitives.errors import InputError

        raise InputError("--animate", "the plan has no simulated step to animate")
    return animate_frames(frames, shape, path, title=f"trial {trial} (seed {seed})")
