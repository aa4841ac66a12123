"""Figures for the disk primitives: critical radius (figure 6-4), spiral performance
(figure 6-7), a spiral path, and a push-aside outcome.

Each function draws with matplotlib's Agg backend (imported lazily), writes
PNG or SVG (from the file suffix) atomically and returns the path.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

__all__ = ["plot_critical_radius", "plot_spiral_performance", "plot_spiral_path", "plot_push_aside"]


def _plt():
    import matplotlib.pyplot as plt

    return plt


def _check_path(path) -> Path:
    path = Path(path)
    fmt = path.suffix.lower().lstrip(".") or "png"
    if fmt not in ("png", "svg"):
        from primitives.errors import InputError

        raise InputError("path", f"figure format must be .png or .svg, got {path.suffix!r}")
    return path


def _save(fig, path) -> Path:
    from planner.io import save_figure

    return save_figure(fig, _check_path(path), dpi=120)


def _draw_geom(ax, g, **kw):

    if g is None or g.is_empty:
        return
    for part in getattr(g, "geoms", [g]):
        if part.geom_type == "Polygon":
            x, y = part.exterior.xy
            ax.fill(x, y, **kw)
        elif part.geom_type in ("LineString", "LinearRing"):
            x, y = part.xy
            ax.plot(x, y, color=kw.get("edgecolor", kw.get("color", "k")), lw=1)
        elif part.geom_type == "Point":
            ax.plot([part.x], [part.y], "o", color=kw.get("edgecolor", kw.get("color", "k")), ms=3)
        elif hasattr(part, "geoms"):
            _draw_geom(ax, part, **kw)


def plot_critical_radius(path, mu_values=(0.1, 0.25, 0.5, 1), radius=1.0, n: int = 200):
    """Figure 6-4: ``1/r*(β)`` against the collision parameter β for several μ_c.

    Dotted lines mark ``1/b_∞`` from eq. 32.
    """
    _check_path(path)
    from primitives.disk.herding import critical_radius, eq32
    from primitives.disk.rates import BETA_MIN

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.2))
    beta = np.linspace(max(BETA_MIN, 0.02), math.pi / 2 - 1e-4, n)
    for mu in mu_values:
        r = critical_radius(beta, mu, radius)
        line, = ax.plot(np.degrees(beta), 1.0 / r, label=f"μc = {mu:g}")
        ax.axhline(1.0 / eq32(mu, radius), color=line.get_color(), ls=":", lw=0.8)
    ax.set_xlabel("collision parameter β (degrees)")
    ax.set_ylabel(f"1 / r*(β)   (disk radius a = {radius:g})")
    ax.set_title("Critical radius vs collision parameter (figure 6-4); dotted: 1/b∞ of eq. 32", fontsize=9)
    ax.set_xlim(0, 90)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_spiral_performance(path, mu_c=0.25, radius=1.0, start=100.0, final_factor: float = 1.01):
    """Figure 6-7: ``(b_n - b_∞)/b_∞`` against the revolution number n, both spirals,
    logarithmic and linear axes."""
    _check_path(path)
    from primitives.disk.herding import herding_radii, limiting_radius

    plt = _plt()
    binf = limiting_radius(mu_c, radius)
    slow = herding_radii(mu_c, radius, start * radius, final_factor * binf, kind="too_slow")
    fast = herding_radii(mu_c, radius, start * radius, final_factor * binf, kind="too_fast")
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4.2))
    for b, lab, st in ((slow, "too-slow (guaranteed)", "-"), (fast, "too-fast (eq. 33)", "--")):
        n = np.arange(1, len(b) + 1)
        y = (b - binf) / binf
        ax1.loglog(n, y, st, label=f"{lab}: {len(b)} rev.")
        ax2.plot(n, y, st, label=lab)
    ax1.set_xlabel("revolution n")
    ax1.set_ylabel("(b_n − b∞) / b∞")
    ax1.grid(alpha=0.3, which="both")
    ax1.legend(fontsize=8)
    ax2.set_xlabel("revolution n")
    ax2.set_ylim(0, min(2.0, float((slow[0] - binf) / binf)))
    ax2.set_xlim(0, len(slow))
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle(f"Spiral performance (figure 6-7): μc = {mu_c}, a = {radius:g}, b1 = {start * radius:g}, "
                 f"b∞ = {binf:.6g}", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def plot_spiral_path(herd, belief, path, max_points: int = 20000):
    """Draw a :class:`primitives.disk.herding.SpiralHerd`'s pusher path, the initial belief and the
    guaranteed final region."""
    _check_path(path)

    plt = _plt()
    out = herd.apply(belief)
    fig, ax = plt.subplots(figsize=(6, 6))
    _draw_geom(ax, belief.positions, facecolor="tab:blue", alpha=0.3, edgecolor="tab:blue")
    if out.pusher_path is not None:
        c = np.asarray(out.pusher_path.coords)
        if len(c) > max_points:
            c = c[:: int(math.ceil(len(c) / max_points))]
        ax.plot(c[:, 0], c[:, 1], lw=0.4, color="k", label="pusher path")
    if out.success:
        _draw_geom(ax, out.belief.positions, facecolor="tab:green", alpha=0.5, edgecolor="tab:green")
    cx, cy = herd.center
    t = np.linspace(0, 2 * math.pi, 200)
    ax.plot(cx + herd.start_radius * np.cos(t), cy + herd.start_radius * np.sin(t), ":", color="gray", lw=0.8)
    ax.set_aspect("equal")
    ax.set_title(f"Spiral herd: {out.status.value} — {out.message}\nblue: initial centres, green: guaranteed final "
                 f"centres (radius {herd.final_radius - belief.radius:.4g})", fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def plot_push_aside(result, belief, path):
    """Draw a push-aside :class:`primitives.contract.Outcome`: initial centres, stroke,
    guaranteed final centres and the swept region."""
    _check_path(path)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    if result.swept_region is not None:
        _draw_geom(ax, result.swept_region, facecolor="0.9", edgecolor="0.7")
    _draw_geom(ax, belief.positions, facecolor="tab:blue", alpha=0.35, edgecolor="tab:blue")
    if result.belief is not None:
        _draw_geom(ax, result.belief.positions, facecolor="tab:green", alpha=0.7, edgecolor="tab:green")
    if result.pusher_path is not None:
        c = np.asarray(result.pusher_path.coords)
        ax.annotate("", xy=c[-1], xytext=c[0], arrowprops=dict(arrowstyle="->", color="k"))
        ax.plot(c[:, 0], c[:, 1], "k-", lw=1)
    band = result.detail.get("offending_band") if result.detail else None
    focus = result.swept_region if result.swept_region is not None else belief.positions.buffer(belief.radius)
    x0, y0, x1, y1 = focus.bounds
    m = 0.15 * max(x1 - x0, y1 - y0) + belief.radius
    ax.set_xlim(x0 - m, x1 + m)
    ax.set_ylim(y0 - m, y1 + m)
    ax.set_aspect("equal")
    ax.set_title(f"Push-aside: {result.status.value} — {result.message}"
                 + (f"\noffending band {band}" if band else "\nblue: initial centres, green: guaranteed final, "
                    "grey: swept"), fontsize=8)
    fig.tight_layout()
    return _save(fig, path)
