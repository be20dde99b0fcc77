"""Geometry of a traced stability boundary: points spread along it, and the base point's margin.

Pure geometry on the polylines of a :class:`~jsblin.stability.region.StabilityMap`:
:func:`sample_boundary` picks points evenly by arc length (with their normals), where a
map is checked against the nonlinear model (:mod:`jsblin.derivatives`);
:func:`base_point_margin` measures how far the base point lies from the boundary, in the
plane and along each parameter alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from jsblin.errors import UsageError

__all__ = ["nearest_on_segment", "BoundarySample", "sample_boundary", "BaseMargin", "base_point_margin"]


def nearest_on_segment(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
    """Distance from ``c`` to the segment from ``a`` to ``b``, and the segment's point nearest ``c``."""
    ab = b - a
    den = float(ab @ ab)
    w = 0.0 if den == 0 else float(np.clip((c - a) @ ab / den, 0.0, 1.0))
    q = a + w * ab
    return float(np.linalg.norm(q - c)), q


@dataclass(frozen=True)
class BoundarySample:
    """Points picked along traced boundary polylines, with their local normals.

    Attributes
    ----------
    points : ndarray, shape (n, 2)
        Absolute parameter values on the trace.
    normals : ndarray, shape (n, 2)
        Unit normals of the trace there (perpendicular to the local chord).
    polyline : tuple of int
        Which polyline each point lies on.
    segment : tuple of int
        Which segment of that polyline (points ``segment`` to ``segment + 1``).
    """

    points: np.ndarray
    normals: np.ndarray
    polyline: tuple[int, ...]
    segment: tuple[int, ...]

    def to_dict(self) -> dict:
        """JSON-ready dict (points and normals as ``[x, y]`` lists)."""
        from jsblin.stability._json import points

        return {"points": points(self.points), "normals": points(self.normals),
                "polyline": list(self.polyline), "segment": list(self.segment)}


def sample_boundary(polylines: Sequence[np.ndarray], count: int = 5,
                    scales: Sequence[float] = (1.0, 1.0)) -> BoundarySample:
    """``count`` points spread evenly by arc length over the traced polylines.

    The points sit at arc-length fractions ``(i + 1/2) / count`` of the whole trace (so
    none at an end, where a trace meets a limit or a corner), on the trace's own
    segments. Arc length and normals are measured after dividing each axis by
    ``scales`` (the limit box's sides), so a map whose axes differ in size is sampled
    evenly as drawn.

    Parameters
    ----------
    polylines : sequence of ndarray (m_k, 2)
    count : int
        At least 1.
    scales : (float, float)
    """
    if count < 1:
        raise UsageError(f"the number of verification points must be at least 1, got {count}")
    sx = np.asarray(scales, dtype=float)
    lines = [np.asarray(p, dtype=float).reshape(-1, 2) for p in polylines]
    pieces = []  # (polyline, segment, start, end, length), scaled coordinates
    for k, line in enumerate(lines):
        for j in range(len(line) - 1):
            a, b = line[j] / sx, line[j + 1] / sx
            length = float(np.hypot(*(b - a)))
            if length > 0:
                pieces.append((k, j, a, b, length))
    if not pieces:
        raise UsageError("the traced boundary has no segment to verify (no boundary inside the limits)")
    lengths = np.array([p[4] for p in pieces])
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    pts, nrm, pl, sg = [], [], [], []
    for i in range(count):
        s = (i + 0.5) / count * cum[-1]
        m = int(min(np.searchsorted(cum, s, side="right") - 1, len(pieces) - 1))
        k, j, a, b, length = pieces[m]
        t = (s - cum[m]) / length
        tangent = (b - a) / length
        normal = np.array([-tangent[1], tangent[0]]) / sx  # back to parameter units
        pts.append((a + t * (b - a)) * sx)
        nrm.append(normal / np.hypot(*normal))
        pl.append(k)
        sg.append(j)
    return BoundarySample(points=np.array(pts), normals=np.array(nrm), polyline=tuple(pl), segment=tuple(sg))


@dataclass(frozen=True)
class BaseMargin:
    """How far a map's base point lies from its traced boundary.

    Attributes
    ----------
    distance : float
        Euclidean distance in the parameter plane to the nearest traced boundary point
        (limit stretches excluded), per rad.
    nearest_point : tuple of float
        That point.
    mode : str
        The mode that crosses there.
    by_mode : dict of str to float
        The distance to each mode's stretches.
    along_axes : dict of str to float or None
        Signed change of each parameter alone (the other at its base value) that
        reaches the boundary first, per rad; None if no boundary lies along that line.
    """

    distance: float
    nearest_point: tuple[float, float]
    mode: str
    by_mode: dict
    along_axes: dict

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"distance": self.distance, "nearest_point": list(self.nearest_point), "mode": self.mode,
                "by_mode": dict(self.by_mode), "along_axes": dict(self.along_axes)}


def base_point_margin(stability_map) -> BaseMargin:
    """Distance from the base point of a traced map to its boundary, nearest mode, and the
    one-parameter changes that reach it (the trace's polylines, straight between points)."""
    c = np.asarray(stability_map.base_point, dtype=float)
    best = (math.inf, c, "")
    by_mode: dict[str, float] = {}
    hits: dict[str, list[float]] = {stability_map.names[0]: [], stability_map.names[1]: []}
    for seg in stability_map.boundary:
        if seg.crossing == "limit":
            continue
        mode = seg.mode or seg.crossing
        pts = np.asarray(seg.points, dtype=float)
        for a, b in zip(pts[:-1], pts[1:]):
            dist, q = nearest_on_segment(c, a, b)
            by_mode[mode] = min(by_mode.get(mode, math.inf), dist)
            if dist < best[0]:
                best = (dist, q, mode)
            for axis, name in enumerate(stability_map.names):
                other = 1 - axis
                lo, hi = sorted((a[other], b[other]))
                if lo <= c[other] <= hi and b[other] != a[other]:
                    t = (c[other] - a[other]) / (b[other] - a[other])
                    hits[name].append(float(a[axis] + t * (b[axis] - a[axis]) - c[axis]))
    if not by_mode:
        raise UsageError(f"the map has no stability boundary inside the limits {list(stability_map.limits)} "
                         f"(the base point is {'stable' if stability_map.base_stable else 'unstable'} and so is "
                         "all of it); widen the limits")
    along = {n: (min(v, key=abs) if v else None) for n, v in hits.items()}
    return BaseMargin(distance=float(best[0]), nearest_point=(float(best[1][0]), float(best[1][1])),
                      mode=best[2], by_mode=by_mode, along_axes=along)

