"""The results of a stability-region map (AEDC-TR-75 Sec. 4-5): the traced boundary, its
multiple-root points, the lines inside the region, and the maps themselves.

Points are (x, y) in the parameters' own units; the tracer's steps and zone are
fractions of the limit widths (see :mod:`jsblin.stability.region`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "LINE_KINDS",
    "BoundarySegment",
    "MultipleRootPoint",
    "RegionLine",
    "StabilityMap",
    "StackedStabilityMaps",
]

LINE_KINDS = ("lambda", "damping", "frequency")
"""Lines inside the region: constant real root, constant real part and constant
imaginary part of a complex pair (Sec. 4.3, Figs. 4, 12, 13)."""


@dataclass(frozen=True, eq=False)
class BoundarySegment:
    """One stretch of the traced boundary, or of the limit rectangle between two stretches.

    Attributes
    ----------
    crossing : str
        ``"real"`` (a real root has zero real part there), ``"complex"`` (a complex pair
        on the imaginary axis) or ``"limit"`` (the limit rectangle).
    mode : str or None
        The equation's mode name for the crossing (:meth:`CharacteristicEquation.crossing_mode`
        at the segment's first point), None for limits.
    points : ndarray, shape (m, 2)
        The traced points (x, y), in order of travel.
    frequency_rad_s : ndarray, shape (m,)
        |Im| of the crossing root at each point (0 for a real root, NaN on limits).
    resolved : ndarray of bool, shape (m,)
        Where G was solved at that point.
    product_error, sum_error : ndarray, shape (m,)
        Eq. 29 and 30 estimates of the moved roots at each point, before any re-solve.
    """

    crossing: str
    mode: str | None
    points: np.ndarray
    frequency_rad_s: np.ndarray
    resolved: np.ndarray
    product_error: np.ndarray
    sum_error: np.ndarray


@dataclass(frozen=True, eq=False)
class MultipleRootPoint:
    """A multiple-root point on the boundary (where the trace had to go around).

    Attributes
    ----------
    point : ndarray, shape (2,)
        (x, y): the vertex where the boundary tangents on both sides meet.
    roots : ndarray, shape (n,)
        G's roots solved there.
    """

    point: np.ndarray
    roots: np.ndarray


@dataclass(frozen=True, eq=False)
class RegionLine:
    """A line inside the region along which one root characteristic stays constant.

    Attributes
    ----------
    kind : str
        ``"lambda"`` (a real root), ``"damping"`` (real part of a complex pair) or
        ``"frequency"`` (imaginary part of a complex pair).
    level : float
        The constant value: 1/s for lambda and damping, rad/s for frequency.
    points : ndarray, shape (m, 2)
        (x, y) points of the line.
    seed : ndarray, shape (2,)
        The point on the abscissa line through the base point it was started from.
    """

    kind: str
    level: float
    points: np.ndarray
    seed: np.ndarray


@dataclass(frozen=True, eq=False)
class StabilityMap:
    """A traced stability-region map in the plane of two design parameters.

    Attributes
    ----------
    names : (str, str)
        Abscissa and ordinate parameters.
    labels : (str, str)
        Their axis labels (with units).
    limits : (float, float, float, float)
        x_min, x_max, y_min, y_max.
    fixed : dict of str to float
        The other parameters' values.
    base_point : ndarray, shape (2,)
        The base point P0 in the plane.
    base_roots : ndarray, shape (n,)
        Roots at the base point.
    base_stable : bool
        Whether the base point is stable.
    first_point : ndarray, shape (2,) or None
        P1, the first boundary point (None when the search reached the limit and the trace
        started on the limit line).
    boundary : tuple of BoundarySegment
        The traced boundary and limit stretches, in order of travel (clockwise).
    multiple_root_points : tuple of MultipleRootPoint
        Where the boundary passes a multiple root.
    corner_points : ndarray, shape (k, 2)
        Dual-direction corners, where the crossing root changed (Figs. 6-8).
    closed : bool
        The trace returned to its start.
    solves : int
        Characteristic-equation solves the boundary took (first point, trace, corners,
        limit walks).
    steps : int
        Tangent-vector steps taken.
    tolerance : float
        Control-error tolerance, root units.
    zone : float
        Boundary-zone half-width, fraction of the limit widths.
    max_product_error, max_sum_error : float
        Largest Eq. 29 and Eq. 30 estimates met on the boundary (before re-solving).
    lines : tuple of RegionLine
        Constant-lambda/damping/frequency lines (empty unless asked for).
    line_solves : int
        Solves the lines took.
    """

    names: tuple[str, str]
    labels: tuple[str, str]
    limits: tuple[float, float, float, float]
    fixed: dict[str, float]
    base_point: np.ndarray
    base_roots: np.ndarray
    base_stable: bool
    first_point: np.ndarray | None
    boundary: tuple[BoundarySegment, ...]
    multiple_root_points: tuple[MultipleRootPoint, ...]
    corner_points: np.ndarray
    closed: bool
    solves: int
    steps: int
    tolerance: float
    zone: float
    max_product_error: float
    max_sum_error: float
    lines: tuple[RegionLine, ...] = ()
    line_solves: int = 0

    def to_dict(self) -> dict:
        """JSON-ready dict: the traced map as ``stability_map.json`` holds it for any equation
        (``boundary`` polylines with their crossing root, the base point, the limits,
        ``solves``, the error estimates, the lines; complex numbers as ``[re, im]``, NaN as null)."""
        from jsblin.stability._json import num, nums, pairs, points

        smap = self
        return {
            "parameters": list(smap.names),
            "labels": list(smap.labels),
            "base_point": [float(v) for v in smap.base_point],
            "base_roots": pairs(smap.base_roots),
            "base_stable": bool(smap.base_stable),
            "limits": [float(v) for v in smap.limits],
            "fixed": {k: float(v) for k, v in smap.fixed.items()},
            "first_point": None if smap.first_point is None else [float(v) for v in smap.first_point],
            "closed": bool(smap.closed),
            "boundary": [{"crossing": s.crossing, "mode": s.mode, "points": points(s.points),
                          "frequency_rad_s": nums(s.frequency_rad_s), "resolved": [bool(r) for r in s.resolved],
                          "product_error": nums(s.product_error), "sum_error": nums(s.sum_error)}
                         for s in smap.boundary],
            "multiple_root_points": [{"point": [float(v) for v in m.point], "roots": pairs(m.roots)}
                                     for m in smap.multiple_root_points],
            "corner_points": points(smap.corner_points),
            "solves": int(smap.solves),
            "steps": int(smap.steps),
            "tolerance": float(smap.tolerance),
            "zone": float(smap.zone),
            "error_estimates": {"max_product_error": num(smap.max_product_error),
                                "max_sum_error": num(smap.max_sum_error),
                                "note": "Eq. 29 |prod(lambda) - (-1)^n F0/Fn| and Eq. 30 |sum(lambda) + F(n-1)/Fn| "
                                        "of the moved roots at each point, before re-solving"},
            "lines": [{"kind": ln.kind, "level": float(ln.level), "seed": [float(v) for v in ln.seed],
                       "points": points(ln.points)} for ln in smap.lines],
            "line_solves": int(smap.line_solves),
        }


@dataclass(frozen=True, eq=False)
class StackedStabilityMaps:
    """A three-dimensional region as 2-D maps at values of a third parameter (Sec. 4.4).

    Attributes
    ----------
    name : str
        The third parameter.
    values : ndarray, shape (k,)
        Its values, one per map.
    maps : tuple of StabilityMap
    """

    name: str
    values: np.ndarray
    maps: tuple[StabilityMap, ...]
