"""Parts from CAD files, fence layouts to the shop floor.

* :mod:`.outline`: part outlines from DXF (ezdxf) and SVG (svgelements), flattened conservatively, in real
  units (:func:`read_outline`);
* :mod:`.curves`: the pieces of an outline, their flattening with convex containers, exact area integrals;
* :mod:`.units`: length units and DXF ``$INSUNITS`` codes;
* :mod:`.layout`: the fence layout of a plan (:func:`fence_segments`, :func:`plan_layout`) and its DXF,
  SVG and PNG drawings (:func:`write_layout`).

ezdxf and svgelements are the optional ``cad`` extra (``pip install 'sensorless[cad]'``); they are imported
only when a DXF or SVG file is read or a DXF layout is written.
"""
import lazy_loader as _lazy

__getattr__, __dir__, __all__ = _lazy.attach_stub(__name__, __file__)
