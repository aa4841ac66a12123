"""Figure for a fence-alignment bound, in the spirit of figure 4-1 of Peshkin & Sanderson (1986).

Left panel: the part at its initial orientation in the fence frame (CM at the
origin, fence moving along +x), the fence's front line through the contact,
the contact and CM, and the COR sketch at the initial β (shaded slipping
loci, bold sticking segment, the circumscribed support disk dashed).
Right panel: the integrand — the maximal and minimal fence advance per unit
rotation over the exact sketch, against β, with the paper's tip-line rate
(eqs. 7/9) and its corrected form (eqs. 11/9 + 15).
"""
from __future__ import annotations

import math
import os
import tempfile

import numpy as np

__all__ = ["plot_fence_alignment"]


def _atomic_save(fig, path):
    path = os.fspath(path)
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    suffix = os.path.splitext(path)[1] or ".png"
    fd, tmp = tempfile.mkstemp(dir=d, suffix=suffix, prefix=".tmp-")
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=130, bbox_inches="tight", format=suffix.lstrip(".") or "png")
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _fill(ax, geom, **kw):
    if geom is None or geom.is_empty:
        return
    polys = getattr(geom, "geoms", [geom])
    for g in polys:
        if g.geom_type == "Polygon":
            x, y = g.exterior.xy
            ax.fill(x, y, **kw)
        elif g.geom_type in ("LineString", "LinearRing"):
            x, y = g.xy
            ax.plot(x, y, color=kw.get("edgecolor", "k"), lw=1)
        elif hasattr(g, "geoms"):
            _fill(ax, g, **kw)


def plot_fence_alignment(result, part, path, n: int = 81):
    """Draw ``result`` (an :class:`primitives.fence.alignment.AlignmentBound`) for ``part`` to ``path``.

    Parameters
    ----------
    result : AlignmentBound
    part : (n, 2) array_like or shapely Polygon
        The same part (own frame) that produced ``result``.
    path : str or path-like
        Output file (.png or .svg); written atomically (temporary file + ``os.replace``).
    n : int
        Number of β samples in the integrand panel.

    Returns
    -------
    str
        The path written.
    """
    import matplotlib.pyplot as plt

    from primitives.fence.alignment import rate_profile
    from primitives.fence.geometry import fence_geometry
    from primitives.geometry import Disk
    from primitives.mechanics.sketch.factory import cor_sketch

    g = fence_geometry(part, result.cm)
    th = result.orientation
    ct, st = math.cos(th), math.sin(th)
    rot = np.array([[ct, -st], [st, ct]])
    verts = g.vertices @ rot.T
    a = result.radius
    alpha = result.fence_angle
    c = np.array(result.contact)
    ah = np.array([math.cos(alpha), math.sin(alpha)])

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.6), gridspec_kw={"width_ratios": [1.1, 1]})

    # ---- left: part, fence, sketch
    sk = cor_sketch(c, alpha, result.mu, Disk(a))
    disk = np.linspace(0, 2 * math.pi, 200)
    ax.plot(a * np.cos(disk), a * np.sin(disk), ls="--", lw=0.8, color="0.6", label="support disk")
    ax.fill(*np.vstack([verts, verts[:1]]).T, color="#c9d6ea", edgecolor="#203a60", lw=1.5, label="part")
    _fill(ax, getattr(sk, "slip_down", None), facecolor="#f4a582", edgecolor="#b2182b", alpha=0.6, lw=0.8)
    _fill(ax, getattr(sk, "slip_up", None), facecolor="#92c5de", edgecolor="#2166ac", alpha=0.6, lw=0.8)
    st_ = getattr(sk, "stick", None)
    xs = float(getattr(sk, "sticking_line_x", c[0]))
    pts = [verts, c[None]]
    if st_ is not None:
        y0, y1 = st_
        lo = y0 if math.isfinite(y0) else -6 * a
        hi = y1 if math.isfinite(y1) else 6 * a
        ax.plot([xs, xs], [lo, hi], color="k", lw=3.5, solid_capstyle="butt", label="sticking locus")
        pts.append(np.array([[xs, lo], [xs, hi]]))
    for geom in (getattr(sk, "slip_up", None), getattr(sk, "slip_down", None)):
        if geom is not None and not geom.is_empty:
            b = geom.bounds
            pts.append(np.array([[b[0], b[1]], [b[2], b[3]]]))
    allp = np.vstack(pts)
    lo_xy = np.minimum(allp.min(axis=0), -a) - 0.3 * a
    hi_xy = np.maximum(allp.max(axis=0), a) + 0.3 * a
    span = max(hi_xy - lo_xy)
    lo_xy = np.maximum(lo_xy, np.array([-8 * a, -8 * a]))
    hi_xy = np.minimum(hi_xy, np.array([8 * a, 8 * a]))
    ax.axvline(xs, color="k", lw=0.6, ls=":")
    ax.axhline(c[1], color="0.4", lw=0.6, ls="-.", label="line of motion")
    t = np.array([-3 * span, 3 * span])
    ax.plot(c[0] + t * ah[0], c[1] + t * ah[1], color="#444", lw=3, label=f"fence, α = {math.degrees(alpha):.1f}°")
    ax.annotate("", xy=(c[0] - 0.2 * a, c[1] + 0.35 * a), xytext=(c[0] - 0.8 * a, c[1] + 0.35 * a),
                arrowprops=dict(arrowstyle="->", lw=1.5))
    ax.plot(*c, "o", color="crimson", ms=7, label="contact")
    ax.plot(0, 0, "+", color="k", ms=12, mew=2, label="CM")
    ax.set_xlim(lo_xy[0], hi_xy[0])
    ax.set_ylim(lo_xy[1], hi_xy[1])
    ax.set_aspect("equal")
    kind = getattr(sk, "kind", "?")
    ax.set_title(f"initial configuration, COR sketch kind {kind}, μ ∈ [{result.mu[0]:g}, {result.mu[1]:g}]",
                 fontsize=10)
    ax.legend(loc="lower right", fontsize=7, framealpha=0.85)

    # ---- right: integrand over β
    prof = rate_profile(result, n=n)
    bd = np.degrees(prof["beta"])
    if result.mirrored:
        ax2.set_xlabel("β in the mirrored (clockwise) problem [deg]")
    else:
        ax2.set_xlabel("β [deg]")
    ax2.fill_between(bd, prof["min"], prof["max"], color="#dddddd", label="possible advance rates")
    ax2.plot(bd, prof["max"], color="k", lw=2, label="max over exact sketch (→ exact_max)")
    ax2.plot(bd, prof["min"], color="0.45", lw=1.5, label="min over exact sketch (→ exact_min)")
    ax2.plot(bd, prof["paper"], color="tab:orange", ls="--", lw=1.5, label="paper: eqs. 7/9 (tip line, eq. 4)")
    ax2.plot(bd, prof["paper_bound"], color="tab:green", ls=":", lw=1.5, label="paper: eqs. 11/9+15")
    for tb in result.beta_transitions:
        ax2.axvline(math.degrees(tb), color="tab:orange", lw=0.7, ls=":")
    ax2.set_ylabel("fence advance per radian of rotation, dx/dβ")
    ax2.set_ylim(bottom=0)

    def fmt(v):
        return f"{v:.4g}" if math.isfinite(v) else str(v)

    ax2.set_title(f"exact max {fmt(result.exact_max)}, min {fmt(result.exact_min)}; "
                  f"paper {fmt(result.paper_approx)} / {fmt(result.paper_bound)}", fontsize=10)
    ax2.legend(fontsize=7, loc="best")
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    try:
        _atomic_save(fig, path)
    finally:
        plt.close(fig)
    return os.fspath(path)
