"""Figures of a COR sketch (in the style of figure 3-3 of Peshkin & Sanderson, 1986) and of a COR locus.

Sketch figure: the support region and CM, the pushed edge through the
contact with the pusher's direction of motion (+x), the friction cone at the
contact, both elementary loci {COR}_{alpha +- nu} in outline, the slipping
loci shaded (up-slipping right of the sticking line, down-slipping left), the
sticking line with the sticking locus in bold, and the tip line dotted
(eq. 1 and figure 2-3). The title gives the kind of sketch (figure 3-6) and
its modes.

Locus figure: the support region, {COR}_f filled, its tip, the force line
through the contact.

matplotlib is imported inside the functions, with the Agg backend; files are
written atomically (temporary file in the same directory, then ``os.replace``).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["plot_sketch", "plot_locus"]

_UP = "#d95f02"     # up-slipping: orange
_DOWN = "#1b9e77"   # down-slipping: green
_STICK = "#7570b3"  # sticking: purple
_SUPPORT = "#9e9e9e"


def _atomic_save(fig, path):
    from planner.io import save_figure

    save_figure(fig, path, close=False, dpi=140, bbox_inches="tight")


def _support_ring(support):
    from primitives.geometry import Disk

    if isinstance(support, Disk):
        t = np.linspace(0, 2 * math.pi, 257)
        return support.radius * np.column_stack([np.cos(t), np.sin(t)])
    return np.asarray(support.exterior.coords)


def _scale(support):
    from primitives.geometry import circumradius

    return circumradius(support)


def _fill_geom(ax, geom, box, **kw):
    """Fill a shapely geometry clipped to ``box``; returns True if something was drawn."""
    if geom is None or geom.is_empty:
        return False
    g = geom.intersection(box)
    drawn = False
    for part in getattr(g, "geoms", [g]):
        if part.geom_type != "Polygon" or part.is_empty:
            continue
        x, y = part.exterior.xy
        ax.fill(x, y, **kw)
        kw = {k: v for k, v in kw.items() if k != "label"}
        drawn = True
    return drawn


def _outline(ax, ring, box, **kw):
    from shapely.geometry import LinearRing

    if ring is None or len(ring) < 3 or not np.all(np.isfinite(ring)):
        return
    g = LinearRing(ring).intersection(box)
    first = True
    for part in getattr(g, "geoms", [g]):
        if part.is_empty or part.geom_type not in ("LineString", "LinearRing"):
            continue
        x, y = part.xy
        ax.plot(x, y, **(kw if first else {k: v for k, v in kw.items() if k != "label"}))
        first = False


def _view_box(sketch_pts, a):
    """A square view around the support and the interesting points, at most 5 a wide from the CM."""
    from shapely.geometry import box

    pts = np.asarray([p for p in sketch_pts if np.all(np.isfinite(p))] + [[a, a], [-a, -a]])
    lim = min(float(np.max(np.abs(pts))) * 1.15, 5.0 * a)
    return box(-lim, -lim, lim, lim), lim


def plot_sketch(sketch, path=None, ax=None, title: str | None = None, part=None):
    """Draw a :class:`primitives.mechanics.sketch.disk.CORSketch` (figure 3-3 style).

    Parameters
    ----------
    sketch : CORSketch
    path : str or Path, optional
        Output file (``.png`` or ``.svg``), written atomically.
    ax : matplotlib Axes, optional
        Draw into this axes instead of a new figure.
    title : str, optional
    part : shapely Polygon, optional
        The part's own footprint, drawn over the support (when the sketch was
        computed on its circumscribed disk).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch, Wedge

    from primitives.mechanics.paper import tip_line

    sk = sketch
    a = _scale(sk.support)
    c = np.asarray(sk.contact, float)
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(9.6, 7.0))
    else:
        fig = ax.figure
    loci = []
    for L in (sk.locus_up, sk.locus_down):
        try:
            loci.append(None if L.unbounded else L.boundary(256))
        except Exception:  # pragma: no cover - a degenerate locus is simply not drawn
            loci.append(None)
    stick = sk.stick
    interesting = [c, [0.0, 0.0]]
    for b in loci:
        if b is not None:
            interesting.extend(b[::16])
    if stick is not None:
        interesting.extend([[sk.sticking_line_x, y] for y in stick if math.isfinite(y)])
    box, lim = _view_box(interesting, a)

    # support and CM
    ring = _support_ring(sk.support)
    ax.fill(ring[:, 0], ring[:, 1], color=_SUPPORT, alpha=0.12, zorder=0)
    ax.plot(ring[:, 0], ring[:, 1], color=_SUPPORT, lw=1.2, zorder=1,
            label="support region" if part is None else "circumscribed support disk")
    if part is not None:
        pr = np.asarray(part.exterior.coords)
        ax.fill(pr[:, 0], pr[:, 1], color="#555555", alpha=0.12, zorder=0)
        ax.plot(pr[:, 0], pr[:, 1], color="#555555", lw=1.4, zorder=1, label="part")
    ax.plot([0], [0], "o", color="black", ms=6, zorder=6)
    ax.annotate("CM", (0, 0), xytext=(6, -12), textcoords="offset points", fontsize=10)

    # slipping loci (shaded) and elementary loci (outline)
    _fill_geom(ax, sk.slip_up, box, color=_UP, alpha=0.35, lw=0, zorder=2, label="up-slipping locus")
    _fill_geom(ax, sk.slip_down, box, color=_DOWN, alpha=0.35, lw=0, zorder=2, label="down-slipping locus")
    nu = sk.nu[1]
    deg = math.degrees
    _outline(ax, loci[0], box, color=_UP, lw=1.3, ls="--", zorder=3,
             label=f"{{COR}} at $\\alpha-\\nu$ (force {deg(sk.friction_cone[0]):.1f}°)")
    _outline(ax, loci[1], box, color=_DOWN, lw=1.3, ls="--", zorder=3,
             label=f"{{COR}} at $\\alpha+\\nu$ (force {deg(sk.friction_cone[1]):.1f}°)")

    # sticking line and sticking locus
    xs = sk.sticking_line_x
    ax.plot([xs, xs], [-lim, lim], color=_STICK, lw=0.8, ls="-.", zorder=2, label="sticking line")
    if stick is not None:
        y0, y1 = (max(min(y, lim), -lim) for y in stick)
        ax.plot([xs, xs], [y0, y1], color=_STICK, lw=4.5, solid_capstyle="butt", zorder=5, label="sticking locus")
    # tip line (eq. 1, figure 2-3)
    try:
        tl = tip_line(c, a)
        p, u = tl.point, tl.direction
        seg = np.array([p - 3 * lim * u, p + 3 * lim * u])
        from shapely.geometry import LineString

        g = LineString(seg).intersection(box)
        if not g.is_empty and g.geom_type == "LineString":
            x, y = g.xy
            ax.plot(x, y, ls=":", color="black", lw=1.2, zorder=3, label="tip line")
    except Exception:  # pragma: no cover
        pass

    # the edge, the friction cone and the pusher's motion
    al = sk.edge_angle
    e = np.array([math.cos(al), math.sin(al)])
    edge = np.array([c - 0.6 * a * e, c + 0.6 * a * e])
    ax.plot(edge[:, 0], edge[:, 1], color="black", lw=3, solid_capstyle="round", zorder=6, label="pushed edge")
    lo, hi = sk.friction_cone
    rc = 0.45 * a
    ax.add_patch(Wedge(c, rc, deg(lo), deg(hi), color="#e7298a", alpha=0.25, zorder=4, lw=0))
    for phi in (lo, hi):
        ax.plot([c[0], c[0] + rc * math.cos(phi)], [c[1], c[1] + rc * math.sin(phi)], color="#e7298a", lw=1.2,
                zorder=4)
    ax.plot([], [], color="#e7298a", lw=6, alpha=0.4, label=f"friction cone ($\\nu$ = {deg(nu):.1f}°)")
    start = c - np.array([0.55 * a, 0.0])
    ax.add_patch(FancyArrowPatch(start, c - np.array([0.08 * a, 0.0]), arrowstyle="-|>", mutation_scale=16,
                                 color="black", lw=1.6, zorder=7))
    ax.annotate("pusher", start, xytext=(-4, 6), textcoords="offset points", fontsize=9, ha="right")
    ax.plot([c[0]], [c[1]], "s", color="black", ms=5, zorder=7)
    ax.annotate("c", c, xytext=(5, 5), textcoords="offset points", fontsize=10)

    # labels
    kind = sk.kind
    flags = []
    if getattr(sk, "mirrored", False):
        flags.append("mirrored")
    if getattr(sk, "ccw", False):
        flags.append("ccw")
    modes = ", ".join(f"{k.replace('_', ' ')}: {v}" for k, v in sk.modes.items())
    head = title or (f"COR sketch, kind {kind or '?'}" + (f" ({', '.join(flags)})" if flags else "")
                     + (" -- on the part's circumscribed disk" if part is not None else ""))
    mu = sk.mu
    mu_txt = f"$\\mu_c$ = {mu[1]:g}" if mu[0] == 0 else f"$\\mu_c$ in [{mu[0]:g}, {mu[1]:g}]"
    ax.set_title(f"{head}\n$\\alpha$ = {deg(al):.1f}°, {mu_txt}, rotation {sk.rotation_sense}"
                 + ("; translation possible" if sk.translation_possible else "") + f"\n{modes}", fontsize=10)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_xlabel("x (pusher motion)")
    ax.set_ylabel("y")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8.5, framealpha=0.9, borderaxespad=0.0)
    if path is not None:
        _atomic_save(fig, path)
    if own and path is not None:
        plt.close(fig)
    return fig


def plot_locus(locus, path=None, ax=None, title: str | None = None, n: int = 256):
    """Draw a frictionless COR locus {COR}_f: support, locus, tip, force line.

    Parameters
    ----------
    locus : CORLocus
    path : str or Path, optional
        Output file (``.png`` or ``.svg``), written atomically.
    ax : matplotlib Axes, optional
    title : str, optional
    n : int
        Boundary points (a polygon locus draws its cached boundary).

    Returns
    -------
    matplotlib Figure
    """
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    a = _scale(locus.support)
    c = np.asarray(locus.contact, float)
    f = np.asarray(locus.force_dir, float)
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(8.8, 6.4))
    else:
        fig = ax.figure
    nr = getattr(locus, "n_rays", n)
    b = None if locus.unbounded else locus.boundary(nr)
    tip = None if locus.unbounded else np.asarray(locus.tip, float)
    pts = [c, [0, 0]] + ([] if b is None else list(b[::8])) + ([] if tip is None else [tip])
    box, lim = _view_box(pts, a)
    ring = _support_ring(locus.support)
    ax.fill(ring[:, 0], ring[:, 1], color=_SUPPORT, alpha=0.15, zorder=0)
    ax.plot(ring[:, 0], ring[:, 1], color=_SUPPORT, lw=1.2, label="support region")
    if b is not None:
        from shapely.geometry import Polygon

        _fill_geom(ax, Polygon(b), box, color="#377eb8", alpha=0.3, lw=0, zorder=2, label="{COR}$_f$")
        _outline(ax, b, box, color="#377eb8", lw=1.5, zorder=3)
        outer = getattr(locus, "outer", None)
        if callable(outer):
            o = outer()
            if not o.is_empty and o.geom_type == "Polygon":
                _outline(ax, np.asarray(o.exterior.coords)[:-1], box, color="#377eb8", lw=0.8, ls=":", zorder=3,
                         label=f"outer bound (+{2 * locus.error:.2g})")
    if tip is not None and np.all(np.isfinite(tip)):
        ax.plot([tip[0]], [tip[1]], "*", color="#e41a1c", ms=13, zorder=6,
                label=f"tip, r = {float(np.hypot(*tip)):.4g}")
    seg = np.array([c - 3 * lim * f, c + 3 * lim * f])
    from shapely.geometry import LineString

    g = LineString(seg).intersection(box)
    if not g.is_empty and g.geom_type == "LineString":
        x, y = g.xy
        ax.plot(x, y, color="black", lw=0.9, ls="--", label="force line")
    ax.add_patch(FancyArrowPatch(c - 0.5 * a * f, c, arrowstyle="-|>", mutation_scale=16, color="black", lw=1.6,
                                 zorder=7))
    ax.plot([0], [0], "o", color="black", ms=6, zorder=6)
    ax.annotate("CM", (0, 0), xytext=(6, -12), textcoords="offset points", fontsize=10)
    ax.plot([c[0]], [c[1]], "s", color="black", ms=5, zorder=7)
    ax.annotate("c", c, xytext=(5, 5), textcoords="offset points", fontsize=10)
    sense = {1: "counter-clockwise", -1: "clockwise"}.get(locus.sense, "none")
    ax.set_title(title or f"frictionless COR locus, force at {math.degrees(math.atan2(f[1], f[0])):.1f}°, "
                          f"rotation {sense}" + ("\n(unbounded: force line through the CM)" if locus.unbounded else ""),
                 fontsize=10)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8.5, framealpha=0.9, borderaxespad=0.0)
    if path is not None:
        _atomic_save(fig, path)
    if own and path is not None:
        plt.close(fig)
    return fig
