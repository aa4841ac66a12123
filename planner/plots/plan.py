"""Drawing a plan: workspace, pusher paths, transits and the belief shrinking step by step.

One figure, one panel per stage (the initial belief, then the guaranteed
belief after each step). Every panel shows the workspace bounds, obstacles
and belt, the goal region, the belief's position region and occupancy, the
pusher path of the step that produced it (solid) and the transit before it
(dashed), and — for polygonal parts — the part drawn at its possible
orientations with an orientation dial (the arcs of possible orientations on a
circle around the part).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_plan"]

_MAX_PANELS = 16


def _poly_xy(geom):
    """Exterior rings of a (multi)polygon as arrays."""
    if geom is None or geom.is_empty:
        return []
    gt = geom.geom_type
    if gt == "Polygon":
        return [np.asarray(geom.exterior.coords)]
    if gt in ("MultiPolygon", "GeometryCollection"):
        out = []
        for g in geom.geoms:
            out += _poly_xy(g)
        return out
    return []


def _draw_geom(ax, geom, **kw):
    if geom is None or geom.is_empty:
        return
    gt = geom.geom_type
    if gt == "Point":
        ax.plot([geom.x], [geom.y], "o", ms=4, color=kw.get("edgecolor", kw.get("color", "k")))
    elif gt in ("LineString", "LinearRing"):
        xy = np.asarray(geom.coords)
        ax.plot(xy[:, 0], xy[:, 1], color=kw.get("edgecolor", "k"), lw=kw.get("lw", 1.0))
    elif gt in ("Polygon", "MultiPolygon", "GeometryCollection", "MultiPoint", "MultiLineString"):
        if gt in ("MultiPoint", "MultiLineString", "GeometryCollection"):
            for g in geom.geoms:
                _draw_geom(ax, g, **kw)
            return
        from matplotlib.patches import Polygon as MplPolygon

        polys = [geom] if gt == "Polygon" else list(geom.geoms)
        for p in polys:
            ax.add_patch(MplPolygon(np.asarray(p.exterior.coords), closed=True,
                                    facecolor=kw.get("facecolor", "none"), edgecolor=kw.get("edgecolor", "k"),
                                    lw=kw.get("lw", 1.0), alpha=kw.get("alpha", 1.0), ls=kw.get("ls", "-"),
                                    hatch=kw.get("hatch")))
            for hole in p.interiors:
                ax.add_patch(MplPolygon(np.asarray(hole.coords), closed=True, facecolor="white",
                                        edgecolor=kw.get("edgecolor", "k"), lw=kw.get("lw", 1.0) * 0.5))


def _draw_line(ax, line, **kw):
    if line is None or line.is_empty:
        return
    xy = np.asarray(line.coords)
    ax.plot(xy[:, 0], xy[:, 1], **kw)
    if len(xy) >= 2 and kw.get("ls", "-") == "-":
        ax.annotate("", xy=xy[-1], xytext=xy[-2], arrowprops=dict(arrowstyle="->", color=kw.get("color", "k")))


def _sample_orientations(arcs, k: int = 9) -> list[float]:
    out = []
    for a, b in arcs.intervals():
        if b - a < 1e-9:
            out.append(a)
        else:
            n = max(2, int(math.ceil(k * (b - a) / (2 * math.pi))) + 1)
            out += list(np.linspace(a, b, n))
    return out[:48]


def _draw_part(ax, belief, anchor, scale_dial: float):
    from shapely import affinity

    if belief.is_disk:
        return
    thetas = _sample_orientations(belief.orientations)
    for th in thetas:
        p = affinity.translate(affinity.rotate(belief.shape, th, origin=(0, 0), use_radians=True), *anchor)
        xy = np.asarray(p.exterior.coords)
        ax.plot(xy[:, 0], xy[:, 1], color="tab:blue", lw=0.8, alpha=0.35 if len(thetas) > 1 else 0.9)
    # orientation dial
    R = scale_dial
    circ = np.linspace(0, 2 * math.pi, 200)
    ax.plot(anchor[0] + R * np.cos(circ), anchor[1] + R * np.sin(circ), color="0.8", lw=0.6)
    for a, b in belief.orientations.intervals():
        if b - a < 1e-9:
            ax.plot([anchor[0], anchor[0] + R * math.cos(a)], [anchor[1], anchor[1] + R * math.sin(a)],
                    color="tab:red", lw=1.5)
        else:
            t = np.linspace(a, b, max(3, int(60 * (b - a) / math.pi)))
            ax.plot(anchor[0] + R * np.cos(t), anchor[1] + R * np.sin(t), color="tab:red", lw=2.5)


def _extent(plan):
    import shapely

    geoms = [b.occupancy() for b in plan.initial] + [s.belief.occupancy() for s in plan.steps]
    geoms += [s.pusher_path for s in plan.steps if s.pusher_path is not None]
    geoms += [s.transit for s in plan.steps if s.transit is not None]
    if plan.workspace.bounds is not None:
        x0, y0, x1, y1 = plan.workspace.bounds
    else:
        x0, y0, x1, y1 = shapely.union_all([g for g in geoms if g is not None]).bounds
    if plan.goal.positions is not None and plan.workspace.bounds is None:
        gx = plan.goal.positions.bounds
        x0, y0, x1, y1 = min(x0, gx[0]), min(y0, gx[1]), max(x1, gx[2]), max(y1, gx[3])
    pad = 0.05 * max(x1 - x0, y1 - y0, 1e-9)
    return x0 - pad, y0 - pad, x1 + pad, y1 + pad


def plot_plan(plan, path) -> Path:
    """Draw ``plan`` (a :class:`planner.api.Plan`) to ``path`` (PNG or SVG), atomically.

    Parameters
    ----------
    plan : planner.api.Plan
    path : str or Path
        Output file; the suffix picks the format.

    Returns
    -------
    Path
        The file written.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from planner import load_scenario, plan
    >>> result = plan(load_scenario("scenarios/fence_orient_rectangle.toml"))
    >>> out = plot_plan(result, pathlib.Path(tempfile.mkdtemp()) / "plan.png")
    >>> out.suffix, out.stat().st_size > 0
    ('.png', True)
    """
    import io

    import matplotlib.pyplot as plt

    from planner.io import atomic_write

    path = Path(path)
    stages = [(None, b, i) for i, b in enumerate(plan.initial)] if len(plan.initial) > 1 else [(None, plan.initial[0], 0)]
    stages += [(s, s.belief, s.object) for s in plan.steps]
    if not plan.success:
        stages += [("best", b, i) for i, b in enumerate(plan.final)]
    if len(stages) > _MAX_PANELS:
        stages = stages[:_MAX_PANELS // 2] + stages[-(_MAX_PANELS // 2):]
    n = len(stages)
    ncols = min(4, n)
    nrows = int(math.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 3.4 * nrows), squeeze=False)
    x0, y0, x1, y1 = _extent(plan)
    dial = 0.6 * max(plan.initial[0].radius, 0.05 * max(x1 - x0, y1 - y0))
    current = list(plan.initial)
    for k, ax in enumerate(axes.flat):
        if k >= n:
            ax.axis("off")
            continue
        step, belief, obj = stages[k]
        ws = plan.workspace
        if ws.bounds is not None:
            bx0, by0, bx1, by1 = ws.bounds
            ax.plot([bx0, bx1, bx1, bx0, bx0], [by0, by0, by1, by1, by0], color="k", lw=1.0)
        if ws.belt is not None:
            _draw_geom(ax, ws.belt, facecolor="0.93", edgecolor="0.6", lw=0.6)
        for o in ws.obstacles:
            _draw_geom(ax, o, facecolor="0.45", edgecolor="0.2")
        if plan.goal.positions is not None:
            _draw_geom(ax, plan.goal.positions, facecolor="tab:green", edgecolor="tab:green", alpha=0.15)
        if isinstance(step, type(None)) or step == "best":
            title = "initial" if step is None else "best reached"
            if len(plan.initial) > 1:
                title += f" (object {obj})"
        else:
            title = f"{k if len(plan.initial) == 1 else k - len(plan.initial) + 1}. {step.family}"
            if step.transit is not None:
                _draw_line(ax, step.transit, color="tab:purple", ls="--", lw=1.0)
            _draw_line(ax, step.pusher_path, color="tab:orange", ls="-", lw=1.6)
        if step not in (None, "best"):
            current[obj] = belief
        for j, b in enumerate(current):
            if j != obj:
                _draw_geom(ax, b.occupancy(), facecolor="0.85", edgecolor="0.6", alpha=0.6, lw=0.5)
        _draw_geom(ax, belief.occupancy(), facecolor="tab:blue", edgecolor="tab:blue", alpha=0.12, lw=0.5)
        _draw_geom(ax, belief.positions, facecolor="tab:blue", edgecolor="tab:blue", alpha=0.35, lw=1.0)
        c = belief.positions.representative_point() if belief.positions.geom_type != "Point" else belief.positions
        _draw_part(ax, belief, (c.x, c.y), dial)
        if not belief.is_disk:
            meas = math.degrees(belief.orientations.measure)
            title += f"\n{len(belief.orientations.arcs)} orientation arc(s), {meas:.3g}°"
        else:
            title += f"\nposition area {belief.positions.area:.3g}"
        ax.set_title(title, fontsize=8)
        ax.set_aspect("equal")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.tick_params(labelsize=6)
    status = "plan" if plan.success else "NO PLAN"
    fig.suptitle(f"{plan.name or 'plan'} — {status}: {plan.message}", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fmt = path.suffix.lower().lstrip(".") or "png"
    fig.savefig(buf, format=fmt, dpi=110)
    plt.close(fig)
    atomic_write(path, buf.getvalue())
    return path


