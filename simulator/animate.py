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


def plan_frames(plan, seed: int, trial: int, max_frames: int = 240):
    """Frames of one trial of a plan: per frame the part pose, the pusher, the COR (world frame)."""
    from .integrate import convex_hull_ccw, rot, simulate_fence, simulate_point
    from .replay import _fence_detail, _plan_objects, _sample_trial, b0_prev, load_plan_data

    data = load_plan_data(plan)
    P_ = _plan_objects(data)
    children = np.random.SeedSequence(seed).spawn(int(trial) + 1)
    rng = np.random.default_rng(children[int(trial)])
    worlds = [_sample_trial(rng, P_.initial[o], 8) for o in range(len(P_.initial))]
    state = {o: (np.asarray(w[0], float), float(w[1])) for o, w in enumerate(worlds)}
    frames = []
    shapes = {o: P_.initial[o].shape for o in range(len(P_.initial))}
    for si, step in enumerate(P_.steps):
        o = step.object
        X, th = state[o]
        w = worlds[o]
        shape = shapes[o]
        a = P_.initial[o].radius
        if step.family in ("push_aside", "spiral_herd") and step.pusher_path is not None:
            path = np.asarray(step.pusher_path.coords)
            r = simulate_point(a, path, X[None], th, w[2][None], w[3][None], w[4], record=[0])
            t = r.trace[0]
            for k in range(len(t["s"])):
                frames.append({"step": si, "cm": t["cm"][k], "theta": float(t["theta"][k]),
                               "pusher": t["pusher"][k], "cor": t["cor"][k], "fence": None})
            state[o] = (r.final_cm[0], float(r.final_theta[0]))
        elif step.family == "fence_push" and not hasattr(shape, "radius"):
            d = float(step.params["direction"])
            al = float(step.params.get("angle", math.pi / 2))
            nh = np.array([math.sin(al), -math.cos(al)])
            Rd = rot(-d)
            Xf = Rd @ X
            poly = np.asarray(shape.exterior.coords)[:-1]
            hull = convex_hull_ccw(poly)
            rmin = float((np.einsum("ij,mj->mi", rot(th - d), hull) @ nh).min())
            h0 = _fence_detail(step, b0_prev(P_, si))["fence_frame"]["h0"]
            s_c = (Xf @ nh + rmin - h0) / math.sin(al)
            r = simulate_fence(poly, th - d, al, w[2][None], w[3][None], w[4], record=[0])
            t = r.trace[0]
            for k in range(len(t["s"])):
                cmf = Xf + t["cm"][k]
                cor = t["cor"][k - 1] if k > 0 else np.array([np.nan, np.nan])
                frames.append({"step": si, "cm": Rd.T @ cmf, "theta": float(t["theta"][k]) + d,
                               "pusher": None, "cor": Rd.T @ (cmf + cor),
                               "fence": (d, al, h0 + (s_c + t["s"][k]) * math.sin(al))})
            state[o] = (Rd.T @ (Xf + r.final_cm[0]), float(r.final_theta[0]) + d)
    if len(frames) > max_frames:
        keep = np.linspace(0, len(frames) - 1, max_frames).round().astype(int)
        frames = [frames[i] for i in keep]
    return frames, shapes[P_.steps[0].object] if P_.steps else shapes[0], P_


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
            d, al, h = f["fence"]
            nh = np.array([math.sin(al), -math.cos(al)])
            ah = np.array([math.cos(al), math.sin(al)])
            Rt = np.array([[math.cos(d), -math.sin(d)], [math.sin(d), math.cos(d)]])
            cf = Rt.T @ c
            foot = cf - ((cf @ nh) - h) * nh
            ends = np.array([foot - 3 * R * ah, foot + 3 * R * ah]) @ Rt.T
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
