"""Write ``bracket.dxf``: the shipped example part, an L-bracket drawn as a mechanical drawing would be.

Run ``python scenarios/parts/make_bracket.py`` (needs ezdxf: ``pip install 'sensorless[cad]'``). The file is
committed; this script is how it was made, and ``tests/planner/test_cad.py`` checks that it still makes the
same drawing.

The bracket (millimetres, ``$INSUNITS = 4``), on layer ``BRACKET``:

* an L of legs 60 and 40, 14 wide, with sharp outer corners and an R6 fillet in the inner corner (a bulge
  of the LWPOLYLINE): its convex hull is straight, so fence contact is exact;
* two Ø6.5 mounting holes (CIRCLE) and a 6 wide slot of length 16 (two LINEs and two ARCs, a chain);

and, as a drawing has them, a centre line and a dimension line on other layers, which the import ignores.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

A, B, W, R = 60.0, 40.0, 14.0, 6.0       # legs, width, inner fillet radius
HOLES = [((7.0, 33.0), 3.25), ((52.0, 7.0), 3.25)]
SLOT = ((22.0, 7.0), (38.0, 7.0), 3.0)   # centres of the end arcs, half width


def bracket_rows():
    """The outer boundary as LWPOLYLINE rows ``(x, y, bulge)``, counter-clockwise."""
    q = math.tan(math.radians(90.0) / 4.0)  # a quarter circle
    return [(0.0, 0.0, 0.0), (A, 0.0, 0.0), (A, W, 0.0), (W + R, W, -q), (W, W + R, 0.0), (W, B, 0.0), (0.0, B, 0.0)]


def make(path: Path = HERE / "bracket.dxf") -> Path:
    import ezdxf

    doc = ezdxf.new("R2010", setup=True)
    doc.units = 4                     # millimetres
    doc.header["$MEASUREMENT"] = 1
    for name, color in (("BRACKET", 7), ("CENTER", 1), ("DIMENSIONS", 3)):
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    on = {"layer": "BRACKET"}
    msp.add_lwpolyline(bracket_rows(), format="xyb", close=True, dxfattribs=on)
    for c, r in HOLES:
        msp.add_circle(c, r, dxfattribs=on)
    (x0, y), (x1, _), h = SLOT
    msp.add_line((x0, y - h), (x1, y - h), dxfattribs=on)
    msp.add_arc((x1, y), h, -90.0, 90.0, dxfattribs=on)
    msp.add_line((x1, y + h), (x0, y + h), dxfattribs=on)
    msp.add_arc((x0, y), h, 90.0, 270.0, dxfattribs=on)
    msp.add_line((x0 - 6, y), (x1 + 6, y), dxfattribs={"layer": "CENTER"})
    msp.add_line((0.0, -8.0), (A, -8.0), dxfattribs={"layer": "DIMENSIONS"})
    msp.add_text("60", height=3.0, dxfattribs={"layer": "DIMENSIONS"}).set_placement((A / 2, -7.0))
    doc.saveas(path)
    return path


if __name__ == "__main__":
    out = make(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE / "bracket.dxf")
    print(f"wrote {out}")
