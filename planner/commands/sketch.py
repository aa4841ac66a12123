"""``sensorless sketch`` and ``sensorless locus``: the COR sketch and the COR locus of one push.

Angles are given in degrees on the command line and converted to radians at
once. Frames: the part frame with the CM at the origin and the pusher moving
along +x (the paper's sketch frame); the contact is relative to the CM.

Support region: ``--radius A`` (a disk, the paper's case; default 1) or
``--polygon FILE``, a JSON or TOML file holding ``vertices = [[x, y], ...]``
(a simple polygon, either orientation) and optionally ``cm = [x, y]`` (the
CM in the file's coordinates; default the origin). The vertices are shifted
so that the CM is the origin.

Exit codes: 0 success, 2 bad input (one line on stderr).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import typer

__all__ = ["register", "load_polygon_file", "sketch_json", "locus_json"]

_POLYGON_HELP = ("support polygon file (JSON or TOML): vertices = [[x, y], ...] and optional cm = [x, y]; "
                 "vertices are shifted so that the CM is the origin")


# ----------------------------------------------------------------- inputs
def load_polygon_file(path):
    """Read a support polygon file and return a validated shapely Polygon with the CM at the origin.

    Raises
    ------
    InputError
        Missing or unreadable file, bad syntax, missing/ill-formed ``vertices``
        or ``cm``, self-intersecting or degenerate polygon, CM outside it.
    """
    import numpy as np

    from planner.limits import MAX_VERTICES, check_nesting, read_text_file
    from primitives.errors import InputError
    from primitives.geometry import as_support, check_point

    p = Path(path)
    src = str(p)
    text = read_text_file(p, "--polygon", "support polygon file")
    data = None
    syntax = "json" if p.suffix.lower() == ".json" or text.lstrip().startswith(("{", "[")) else "toml"
    try:
        check_nesting(text, syntax, src)
    except InputError as exc:
        raise InputError("--polygon", exc.reason, src) from None
    if syntax == "json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError("file", f"invalid JSON ({exc.msg} at line {exc.lineno})", src) from None
    else:
        from planner.scenario import tomllib

        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError("file", f"invalid TOML ({exc})", src) from None
    if isinstance(data, list):
        data = {"vertices": data}
    if not isinstance(data, dict) or "vertices" not in data:
        raise InputError("vertices", "missing: the file must define vertices = [[x, y], ...]", src)
    try:
        verts = np.asarray(data["vertices"], dtype=float)
    except (TypeError, ValueError):
        raise InputError("vertices", "must be a list of [x, y] number pairs", src) from None
    if verts.ndim != 2 or verts.shape[1] != 2:
        raise InputError("vertices", f"must be a list of [x, y] pairs, got shape {verts.shape}", src)
    if len(verts) > MAX_VERTICES:
        raise InputError("vertices", f"has {len(verts)} vertices; the limit is {MAX_VERTICES}", src)
    cm = np.zeros(2)
    if "cm" in data:
        try:
            cm = check_point(data["cm"], "cm")
        except InputError as exc:
            raise exc.with_source(src) from None
    if not np.all(np.isfinite(verts)):
        raise InputError("vertices", "must be finite numbers", src)
    try:
        return as_support(verts - cm, "vertices")
    except InputError as exc:
        raise exc.with_source(src) from None


def _support(radius: float | None, polygon: Path | None):
    from primitives.errors import InputError
    from primitives.geometry import Disk, check_positive

    if radius is not None and polygon is not None:
        raise InputError("--radius/--polygon", "give one support region, not both")
    if polygon is not None:
        return load_polygon_file(polygon)
    return Disk(check_positive(1.0 if radius is None else radius, "--radius"))


def _check_plot(plot: Path | None):
    from primitives.errors import InputError

    if plot is None:
        return
    from planner.io import check_output_path

    if plot.suffix.lower() not in (".png", ".svg"):
        raise InputError("--plot", f"must end in .png or .svg, got {plot.name!r}")
    check_output_path(plot, "--plot", (".png", ".svg"))


def _contact(contact) -> tuple[float, float]:
    from primitives.geometry import check_point

    return tuple(check_point(contact, "--contact").tolist())


# ----------------------------------------------------------------- JSON
def _num(v):
    v = float(v)
    if math.isnan(v):
        return None
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def _pts(a) -> list:
    import numpy as np

    if a is None:
        return None
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    return [[_num(x), _num(y)] for x, y in a]


def _geom(g):
    if g is None or g.is_empty:
        return []
    out = []
    for part in getattr(g, "geoms", [g]):
        if part.geom_type == "Polygon" and not part.is_empty:
            out.append(_pts(list(part.exterior.coords)[:-1]))
    return out


def _support_json(support):
    from primitives.geometry import Disk

    if isinstance(support, Disk):
        return {"type": "disk", "radius": support.radius}
    return {"type": "polygon", "vertices": _pts(list(support.exterior.coords)[:-1])}


def _locus_json(L, n=256):
    if L.unbounded:
        return {"unbounded": True, "tip": None, "r_tip": "inf", "sense": L.sense, "boundary": []}
    nr = getattr(L, "n_rays", n)
    tip = L.tip
    out = {"unbounded": False, "sense": L.sense, "tip": _pts(tip)[0], "r_tip": _num(math.hypot(*tip)),
           "boundary": _pts(L.boundary(nr))}
    if hasattr(L, "error"):
        out["error"] = _num(L.error)
        out["error_direction"] = "inward (boundary vertices are proven CORs; the locus may extend by up to error)"
    return out


def sketch_json(sk) -> dict:
    """Machine-readable summary of a COR sketch (angles in radians and degrees)."""
    lo, hi = sk.friction_cone
    stick = sk.stick
    return {
        "contact": _pts(sk.contact)[0],
        "edge_angle": sk.edge_angle,
        "edge_angle_deg": math.degrees(sk.edge_angle),
        "mu_c": list(sk.mu),
        "nu": list(sk.nu),
        "support": _support_json(sk.support),
        "kind": sk.kind,
        "mirrored": bool(getattr(sk, "mirrored", False)),
        "ccw": bool(getattr(sk, "ccw", False)),
        "modes": dict(sk.modes),
        "rotation_sense": sk.rotation_sense,
        "translation_possible": bool(sk.translation_possible),
        "friction_cone": [lo, hi],
        "friction_cone_deg": [math.degrees(lo), math.degrees(hi)],
        "sticking_line_x": sk.sticking_line_x,
        "sticking_locus": None if stick is None else {
            "exact": [_num(stick[0]), _num(stick[1])],
            "tipline_low": _num(sk.stick_tipline_low),
            "note": "exact endpoints are numeric (to 1e-9); tipline_low is the paper's tip-line approximation "
                    "(section 3.3), not a bound",
        },
        "loci": {
            "alpha_minus_nu": _locus_json(sk.locus_up),
            "alpha_plus_nu": _locus_json(sk.locus_down),
        },
        "slip_up": _geom(sk.slip_up),
        "slip_down": _geom(sk.slip_down),
    }


def locus_json(L, force_angle: float) -> dict:
    """Machine-readable summary of a frictionless COR locus."""
    out = {"contact": _pts(L.contact)[0], "force_angle": force_angle, "force_angle_deg": math.degrees(force_angle),
           "support": _support_json(L.support)}
    out.update(_locus_json(L))
    return out


# ----------------------------------------------------------------- commands
def _sketch_for(c, al, mu, support):
    """The COR sketch on ``support``; for a polygon the sketch engine cannot take, the sketch on
    its circumscribed disk (a superset of CORs: sound for bounds, not tight), with a note."""
    from primitives.errors import InputError
    from primitives.geometry import Disk, circumradius
    from primitives.mechanics.sketch.factory import cor_sketch

    try:
        return cor_sketch(c, al, mu, support), ""
    except InputError as exc:
        if isinstance(support, Disk) or exc.field != "support":
            raise
    a = circumradius(support)
    note = (f"the COR sketch is computed on the circumscribed disk (radius {a:.6g}) of the polygon: every "
            "COR possible on the polygon is in it (a sound superset, not the tight polygon sketch)")
    return cor_sketch(c, al, mu, Disk(a)), note


def sketch_cmd(
    edge_angle: float = typer.Option(..., "--edge-angle", help="angle of the pushed edge to +x, degrees, in (0, 180)"),
    contact: tuple[float, float] = typer.Option(..., "--contact", help="contact point X Y relative to the CM"),
    mu_c: float = typer.Option(..., "--mu-c", help="pusher-part friction (upper end of the interval)"),
    mu_min: float | None = typer.Option(None, "--mu-min", help="lower end of the friction interval (default 0)"),
    radius: float | None = typer.Option(None, "--radius", help="disk support region radius (default 1)"),
    polygon: Path | None = typer.Option(None, "--polygon", help=_POLYGON_HELP),
    plot: Path | None = typer.Option(None, "--plot", help="write the figure (.png or .svg)"),
    json_out: bool = typer.Option(False, "--json", help="print the results as JSON"),
):
    """The COR sketch of a push with contact friction (section 3, figures 3-3 and 3-6)."""
    from primitives.geometry import check_finite, check_mu

    al = math.radians(check_finite(edge_angle, "--edge-angle"))
    c = _contact(contact)
    hi = check_finite(mu_c, "--mu-c")
    mu = check_mu(hi, "--mu-c") if mu_min is None else check_mu((check_finite(mu_min, "--mu-min"), hi), "--mu-c")
    support = _support(radius, polygon)
    _check_plot(plot)
    sk, note = _sketch_for(c, al, mu, support)
    if json_out:
        d = sketch_json(sk)
        if note:
            d["part_support"] = _support_json(support)
            d["note"] = note
        typer.echo(json.dumps(d, indent=2))
    else:
        if note:
            typer.echo(f"note: {note}")
        stick = sk.stick
        lo, hi_ = sk.friction_cone
        typer.echo(f"kind {sk.kind}  rotation {sk.rotation_sense}"
                   + ("  translation possible" if sk.translation_possible else ""))
        typer.echo("modes: " + ", ".join(f"{k} {v}" for k, v in sk.modes.items()))
        typer.echo(f"friction cone: {math.degrees(lo):.3f} .. {math.degrees(hi_):.3f} deg")
        if stick is None:
            typer.echo("sticking locus: empty")
        else:
            typer.echo(f"sticking locus on x = {sk.sticking_line_x:.6g}: y in [{stick[0]:.9g}, {stick[1]:.9g}]"
                       f" (tip-line approximation of the lower end: {sk.stick_tipline_low:.6g})")
    if plot is not None:
        from planner.plots.sketch import plot_sketch

        plot_sketch(sk, plot, part=None if not note else support)
        if not json_out:
            typer.echo(f"wrote {plot}")


def locus_cmd(
    force_angle: float = typer.Option(..., "--force-angle", help="direction of the pushing force, degrees from +x"),
    contact: tuple[float, float] = typer.Option(..., "--contact", help="contact point X Y relative to the CM"),
    radius: float | None = typer.Option(None, "--radius", help="disk support region radius (default 1)"),
    polygon: Path | None = typer.Option(None, "--polygon", help=_POLYGON_HELP),
    plot: Path | None = typer.Option(None, "--plot", help="write the figure (.png or .svg)"),
    json_out: bool = typer.Option(False, "--json", help="print the results as JSON"),
):
    """The frictionless COR locus {COR}_f of one push (section 2, eq. 1)."""
    from primitives.geometry import check_finite
    from primitives.mechanics.locus.factory import cor_locus

    phi = math.radians(check_finite(force_angle, "--force-angle"))
    c = _contact(contact)
    support = _support(radius, polygon)
    _check_plot(plot)
    L = cor_locus(c, (math.cos(phi), math.sin(phi)), support)
    if json_out:
        typer.echo(json.dumps(locus_json(L, phi), indent=2))
    else:
        sense = {1: "counter-clockwise", -1: "clockwise"}.get(L.sense, "none")
        if L.unbounded:
            typer.echo(f"unbounded locus (force line through the CM); rotation {sense}")
        else:
            tip = L.tip
            typer.echo(f"tip ({tip[0]:.9g}, {tip[1]:.9g}), r_tip {math.hypot(*tip):.9g}; rotation {sense}")
            if hasattr(L, "error"):
                typer.echo(f"numerical boundary error (inward, estimated): {L.error:.3g}")
    if plot is not None:
        from planner.plots.sketch import plot_locus

        plot_locus(L, plot)
        if not json_out:
            typer.echo(f"wrote {plot}")


def register(app: typer.Typer) -> None:
    """Add ``sketch`` and ``locus`` to the ``sensorless`` app."""
    app.command("sketch", help=sketch_cmd.__doc__ + "\n\n" + "Support polygon file: " + _POLYGON_HELP + ".")(sketch_cmd)
    app.command("locus", help=locus_cmd.__doc__ + "\n\n" + "Support polygon file: " + _POLYGON_HELP + ".")(locus_cmd)
