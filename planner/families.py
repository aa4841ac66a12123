"""Registry of primitive families the planner may compose.

A *family* is a class implementing :class:`primitives.contract.Primitive`:
a frozen dataclass with ``family``, ``apply(belief)``, ``params()`` and the
classmethod ``candidates(belief, **family_params)``. The search only ever
talks to a family through that contract, so adding a family is one entry in
:data:`FAMILIES` (or one call to :func:`register_family`).

Each entry is a :class:`FamilySpec`:

* ``target`` — ``"module:ClassName"``, imported lazily the first time the
  family is used (so ``sensorless validate`` does not import mechanics);
* ``angle_params`` — the ``[primitives.<family>]`` keys whose values are given
  in **degrees** in scenario files; they are converted to radians (scalars or
  lists, elementwise) before being passed to ``candidates``;
* ``point_params`` — keys whose values are points ``[x, y]`` (lists of points
  are accepted too); they are checked finite;
* ``geometry_params`` — keys whose values are polygons (lists of vertices);
  they are converted to shapely Polygons.

Transit
-------
Between two primitives the pusher moves freely (``planner.transit``). A
primitive says it needs **no transit** (a conveyor fence: the belt, not the
pusher, carries the part from one fence to the next) by either of

* a false ``transit`` attribute (class attribute or field),
* a registry predicate ``FamilySpec.transit(primitive)`` returning False
  (``fence_push``: conveyor fences, those with a ``side``), or
* an outcome whose ``pusher_path`` is ``None``.

Family state
------------
Some families' candidates depend on the previous step (conveyor fences
alternate sides). ``FamilySpec.context(previous_primitive)`` returns extra
keyword arguments for ``candidates`` (``fence_push``: ``last_side``); the
search keeps them in the node's state, so beliefs reached with different
contexts are not merged.

Such a step costs only its own ``Outcome.cost`` and leaves the pusher where
it was.

Examples
--------
>>> spec = FAMILIES["fence_push"]
>>> spec.target
'planner.families:ConveyorFencePush'
>>> convert_params("fence_push", {"angles": [90.0]})["angles"]  # degrees -> radians
[1.5707963267948966]
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, FrozenSet, Mapping, Optional

from primitives.errors import InputError

__all__ = ["FamilySpec", "FAMILIES", "register_family", "get_family", "convert_params", "needs_transit"]


@dataclass(frozen=True)
class FamilySpec:
    """How to find a family's class and how to convert its scenario parameters."""

    name: str
    target: Any  # "module:Class" or the class itself
    angle_params: FrozenSet[str] = frozenset()
    point_params: FrozenSet[str] = frozenset()
    geometry_params: FrozenSet[str] = frozenset()
    description: str = ""
    context: Optional[Callable[[Any], Dict[str, Any]]] = None
    transit: Optional[Callable[[Any], bool]] = None
    preview: Optional[Callable[[Any, Any], Any]] = None

    def load(self):
        """Import and return the family's class."""
        if not isinstance(self.target, str):
            return self.target
        mod, _, cls = self.target.partition(":")
        try:
            module = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name and mod.startswith(exc.name):
                raise InputError(f"primitives.{self.name}",
                                 f"primitive family {self.name!r} is not available in this build ({mod} missing)") from None
            raise
        try:
            return getattr(module, cls)
        except AttributeError:
            raise InputError(f"primitives.{self.name}",
                             f"primitive family {self.name!r} is not available ({self.target} missing)") from None


def _fence_context(previous) -> Dict[str, Any]:
    """Conveyor fences alternate sides: tell ``candidates`` the side of the previous fence."""
    side = getattr(previous, "side", None) if getattr(previous, "family", None) == "fence_push" else None
    return {"last_side": side}


def _fence_transit(primitive) -> bool:
    """A conveyor fence (``side`` set) needs no pusher transit: the belt carries the part."""
    return getattr(primitive, "side", None) is None


FAMILIES: Dict[str, FamilySpec] = {
    "fence_push": FamilySpec(
        "fence_push", "planner.families:ConveyorFencePush",
        angle_params=frozenset({"angles", "directions", "fence_angles"}),
        description="a straight fence (conveyor or table) aligns an edge of the part (section 4)",
        context=_fence_context, transit=_fence_transit, preview=lambda p, b: fence_preview(p, b)),
    "push_aside": FamilySpec(
        "push_aside", "primitives.push_aside:PushAside",
        angle_params=frozenset({"directions", "direction"}),
        point_params=frozenset({"starts", "start"}),
        geometry_params=frozenset({"corridor"}),
        description="a point pusher moving along a line pushes a disk aside (section 5)"),
    "spiral_herd": FamilySpec(
        "spiral_herd", "primitives.herding:SpiralHerd",
        point_params=frozenset({"center", "centers", "goal"}),
        description="a point pusher spirals in and herds a disk towards the centre (section 6)"),
}


def register_family(spec: FamilySpec) -> None:
    """Add (or replace) a family in the registry."""
    FAMILIES[spec.name] = spec


def get_family(name: str):
    """The class of family ``name`` (imported lazily).

    Raises
    ------
    InputError
        If ``name`` is not registered or its module is missing.
    """
    spec = FAMILIES.get(name)
    if spec is None:
        raise InputError(f"primitives.{name}", f"unknown primitive family; known: {sorted(FAMILIES)}")
    return spec.load()


def _deg(value, field: str):
    if isinstance(value, (list, tuple)):
        return [_deg(v, f"{field}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(field, f"must be an angle in degrees (a number), got {value!r}")
    if not math.isfinite(value):
        raise InputError(field, f"must be finite, got {value}")
    return math.radians(float(value))


def _point(value, field: str):
    from primitives.geometry import check_point

    if isinstance(value, (list, tuple)) and value and isinstance(value[0], (list, tuple)):
        return [tuple(check_point(v, f"{field}[{i}]").tolist()) for i, v in enumerate(value)]
    return tuple(check_point(value, field).tolist())


def _geometry(value, field: str):
    from primitives.geometry import as_polygon

    if hasattr(value, "geom_type"):
        return value
    return as_polygon(value, field)


def convert_params(name: str, params: Mapping[str, Any]) -> Dict[str, Any]:
    """Convert a scenario's ``[primitives.<name>]`` table to ``candidates`` keyword arguments.

    Degrees become radians for the family's ``angle_params``; points and
    polygons are validated. Other values pass through unchanged (the family's
    own ``candidates`` validates them).

    Raises
    ------
    InputError
        Naming ``primitives.<name>.<key>`` and the reason.
    """
    spec = FAMILIES.get(name)
    if spec is None:
        raise InputError(f"primitives.{name}", f"unknown primitive family; known: {sorted(FAMILIES)}")
    out: Dict[str, Any] = {}
    for key, value in params.items():
        fld = f"primitives.{name}.{key}"
        if key in spec.angle_params and value is not None:
            out[key] = _deg(value, fld)
        elif key in spec.point_params and value is not None:
            out[key] = _point(value, fld)
        elif key in spec.geometry_params and value is not None:
            out[key] = _geometry(value, fld)
        else:
            out[key] = value
    return out


def needs_transit(primitive, outcome=None, spec: Optional[FamilySpec] = None) -> bool:
    """Whether the pusher must transit to this primitive's start (see module docstring)."""
    if spec is None:
        spec = FAMILIES.get(getattr(primitive, "family", None))
    if spec is not None and spec.transit is not None and not spec.transit(primitive):
        return False
    if not getattr(primitive, "transit", True):
        return False
    if outcome is not None and outcome.pusher_path is None:
        return False
    return True


# --------------------------------------------------------------------------- fence adapter
_EQ_DELTA = 1e-7


def _split_equilibria(fmap, A_f):
    """``(equilibria, remainder)``: the frictionless unstable equilibria (fence frame) inside the
    orientation set ``A_f``, and ``A_f`` without an open ``_EQ_DELTA`` neighbourhood of each;
    ``None`` when there are none, when the translating set has positive measure, or when the
    remainder would be empty."""
    import numpy as np

    from primitives.arcs import ArcSet

    U = fmap.unbounded_set()
    if U.measure > 1e-12:
        return None
    eq = [float(s) for s, _ in U.arcs if bool(A_f.contains(s, tol=1e-12))]
    if not eq:
        return None
    b = np.sort(np.asarray(fmap.breakpoints, dtype=float))
    gaps = np.diff(np.concatenate([b, [b[0] + 2 * np.pi]]))
    if len(b) and float(np.min(gaps)) <= 4 * _EQ_DELTA:
        return None
    rem = []
    for s, e in A_f.intervals():
        cuts = sorted(((p - s) % (2 * np.pi)) + s for p in eq if ((p - s) % (2 * np.pi)) <= e - s + 1e-12)
        lo = s
        for p in cuts:
            if p - _EQ_DELTA >= lo:
                rem.append((lo, p - _EQ_DELTA))
            lo = p + _EQ_DELTA
        if e >= lo:
            rem.append((lo, e))
    if not rem:
        return None
    return eq, ArcSet.from_arcs(rem)


def fence_preview(primitive, belief):
    """Cheap preview of a **conveyor** fence push: the exact orientation outcome, nothing else.

    The orientation map (:func:`primitives.fence_map.fence_push_map`) is fast;
    the guaranteed travel (integrals over COR sketches) is not. For a
    conveyor fence under the ``"steps"`` objective only the orientations
    matter to the search, so the search may run on previews and then replay
    the plan's steps with the full :meth:`ConveyorFencePush.apply`
    (``planner.search`` re-plans if a replayed step fails). Returns ``None``
    (no preview: use ``apply``) for table fences and disks. The preview's
    orientations are those ``apply`` returns (same map, same equilibrium
    handling); its positions are the input's (unknown until replay).
    """
    from primitives.arcs import ArcSet
    from primitives.contract import Outcome, Status

    if belief.is_disk or getattr(primitive, "side", None) is None:
        return None
    fmap = primitive.fence_map(belief)
    A_f = belief.orientations.shift(-primitive.direction)
    if fmap.bounded(A_f):
        img = fmap.image(A_f)
    else:
        split = _split_equilibria(fmap, A_f) if belief.mu_c[1] == 0.0 else None
        if split is None:
            return Outcome.fail(Status.UNBOUNDED, "a pure translation along the fence is possible (preview)")
        eq, rem = split
        img = fmap.image(rem).union(ArcSet.from_arcs([(p, p) for p in eq]))
    return Outcome(Status.OK, "preview: orientation map only", belief.with_(orientations=img.shift(primitive.direction)),
                   None, 0.0, {}, None, None, {"preview": True})


def _make_conveyor_fence_push():
    """Build :class:`ConveyorFencePush` (imports the fence mechanics only when first used)."""
    from dataclasses import dataclass

    import numpy as np
    import shapely
    from shapely import affinity
    from shapely.geometry import LineString, Point

    from primitives.arcs import ArcSet
    from primitives.contract import Bound, ErrorDirection, Guarantee, Outcome, Status
    from primitives.fence import FencePush
    from primitives.fence_geometry import fence_normal, fence_tangent

    @dataclass(frozen=True)
    class ConveyorFencePush(FencePush):
        """:class:`primitives.fence.FencePush`, plus the frictionless unstable equilibria.

        At ``mu_max = 0`` the orientations from which a fence push may not
        terminate are isolated points: the unstable equilibria, where the line
        of force through the contact vertex passes through the CM. A part
        exactly there translates along the fence normal without turning (the
        frictionless contact force is normal to the fence and the table's
        friction is then one force through the CM), and leaves the fence
        unchanged. :class:`FencePush` reports any belief containing such a
        point as ``UNBOUNDED``; this adapter instead returns the sound
        outcome of a finite push:

        * orientations: the image of the rest of the belief (``FencePush`` on
          the belief with an open ``1e-7`` rad neighbourhood of each point
          removed) **plus the equilibrium orientations themselves**;
        * travel: the remainder's required travel with its alignment
          distance replaced by the largest *whole-piece* bound of every map
          piece the belief meets (so the removed neighbourhoods, which lie in
          those pieces, are covered), padded by ``1e-7·R`` for the radius
          function over the removed neighbourhoods;
        * positions: the remainder's final positions plus, for each
          equilibrium, its CM line ``n̂·cm = h_final + r(θ_eq)`` (translation
          along ``n̂``; no tangential motion at μ = 0).

        With ``mu_max > 0`` the translating set is a union of arcs and
        ``FencePush``'s ``UNBOUNDED`` is returned unchanged. Everything else
        (family name, parameters, candidates) is ``FencePush``'s.
        """

        def apply(self, belief):
            out = FencePush.apply(self, belief)
            if out.status is not Status.UNBOUNDED or belief.is_disk or belief.mu_c[1] > 0.0:
                return out
            fmap = self.fence_map(belief)
            U = fmap.unbounded_set()
            if U.measure > 1e-12:
                return out
            delta = _EQ_DELTA
            A_f = belief.orientations.shift(-self.direction)
            split = _split_equilibria(fmap, A_f)
            if split is None:
                return out
            eq, rem_f = split
            rem_belief = belief.with_(orientations=rem_f.shift(self.direction))
            first = FencePush.apply(self, rem_belief)
            if first.status is not Status.OK:
                return first
            # whole-piece distances of every piece the full belief meets
            pm, bm, _, _ = fmap._overlap(A_f)
            dists = np.asarray(fmap.max_push_distances, dtype=float)
            met = [i for i in np.flatnonzero(pm | bm) if not fmap.piece_unbounded[i]]
            D_full = max([float(dists[i]) for i in met] + [first.bounds["max_push_distance"].value])
            if not np.isfinite(D_full):
                return out
            R = belief.radius
            T_need = first.bounds["required_travel"].value - first.bounds["max_push_distance"].value + D_full \
                + delta * R
            if self.travel is not None and self.travel < T_need - 1e-12 * max(1.0, T_need):
                return Outcome.fail(Status.INFEASIBLE, f"travel {self.travel:.6g} is below the guaranteed "
                                    f"{T_need:.6g}", required_travel=T_need)
            T = T_need if self.travel is None else float(self.travel)
            again = FencePush(self.direction, self.angle, T, self.support, self.fence_length, self.side, self.gamma)
            res = again.apply(rem_belief)
            if res.status is not Status.OK:
                return res
            # translating parts: CM line at h_final + r(θ_eq), tangential range unchanged
            alpha = float(self.angle)
            n = fence_normal(alpha)
            t_hat = fence_tangent(alpha)
            P_f = affinity.rotate(belief.positions, -self.direction, origin=(0.0, 0.0), use_radians=True)
            c = np.asarray(shapely.get_coordinates(P_f), dtype=float)
            pn, pt = c @ n, c @ t_hat
            h_final = float(pn.min()) - R + T * np.sin(alpha)
            hull = np.asarray(fmap.geometry.hull, dtype=float)
            geoms = []
            for p in eq:
                cs, sn = np.cos(p), np.sin(p)
                rv = np.stack([cs * hull[:, 0] - sn * hull[:, 1], sn * hull[:, 0] + cs * hull[:, 1]], axis=1)
                r_p = float(np.max(-(rv @ n)))
                hh = h_final + r_p
                a0, a1 = hh * n + float(pt.min()) * t_hat, hh * n + float(pt.max()) * t_hat
                geoms.append(LineString([a0, a1]) if float(pt.max() - pt.min()) > 1e-12 else Point(a0))
            extra = affinity.rotate(shapely.union_all(geoms), self.direction, origin=(0.0, 0.0), use_radians=True)
            positions = shapely.union_all([res.belief.positions, extra])
            orients = res.belief.orientations.union(ArcSet.from_arcs([(p + self.direction, p + self.direction)
                                                                      for p in eq]))
            bounds = dict(res.bounds)
            bounds["translating_equilibria"] = Bound(
                float(len(eq)), Guarantee.EXACT_NUMERIC, True, 0.0, ErrorDirection.EXACT,
                "frictionless unstable equilibria in the belief: these parts translate and keep their orientation")
            detail = dict(res.detail)
            detail["translating_orientations"] = [p + self.direction for p in eq]
            return Outcome(Status.OK, res.message + f"; {len(eq)} unstable equilibrium orientation(s) kept",
                           belief.with_(positions=positions, orientations=orients), res.pusher_path, res.cost,
                           bounds, res.swept_region, res.pusher_swept, detail)

    ConveyorFencePush.__module__ = __name__
    ConveyorFencePush.__qualname__ = "ConveyorFencePush"
    return ConveyorFencePush


def __getattr__(name):
    if name == "ConveyorFencePush":
        cls = _make_conveyor_fence_push()
        globals()[name] = cls
        return cls
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
