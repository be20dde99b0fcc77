"""Walking the limit rectangle (AEDC-TR-75 Sec. 4.2, Fig. 3).

Where the traced boundary leaves the limit rectangle, or the search for the first
boundary point reaches x_min, the map goes on clockwise along the limit lines: a 1-D
root march along each edge (the tracer's line search) until a root crosses the imaginary
axis there, where the trace starts again, or until the walk is back at the trace's start.

Positions on the rectangle are a perimeter coordinate sigma in [0, 4): one unit per edge,
clockwise from the top-left corner (top, right, bottom, left), each edge scaled by its
limit width.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from jsblin.stability.region._plane import Plane

if TYPE_CHECKING:
    from jsblin.stability.region._tracer import SegmentBuilder, Tracer

__all__ = ["perimeter_position", "perimeter_point", "walk_limits"]


def perimeter_position(plane: Plane, p: np.ndarray) -> float:
    """Clockwise perimeter coordinate of ``p`` (scaled units, 0 at the top-left corner)."""
    u = (np.asarray(p) - plane.lo) / plane.width
    u = np.clip(u, 0.0, 1.0)
    d = np.abs(np.array([u[1] - 1.0, u[0] - 1.0, u[1], u[0]]))  # top, right, bottom, left
    edge = int(np.argmin(d))
    if edge == 0:
        return float(u[0])
    if edge == 1:
        return 1.0 + float(1.0 - u[1])
    if edge == 2:
        return 2.0 + float(1.0 - u[0])
    return 3.0 + float(u[1])


def perimeter_point(plane: Plane, sigma: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Point at perimeter coordinate sigma, the clockwise edge direction (raw unit) and the
    scaled distance to that edge's end."""
    sigma = sigma % 4.0
    edge = min(int(sigma), 3)
    f = sigma - edge
    lo, hi, w = plane.lo, plane.hi, plane.width
    if edge == 0:
        return np.array([lo[0] + f * w[0], hi[1]]), np.array([1.0, 0.0]), 1.0 - f
    if edge == 1:
        return np.array([hi[0], hi[1] - f * w[1]]), np.array([0.0, -1.0]), 1.0 - f
    if edge == 2:
        return np.array([hi[0] - f * w[0], lo[1]]), np.array([-1.0, 0.0]), 1.0 - f
    return np.array([lo[0], lo[1] + f * w[1]]), np.array([0.0, 1.0]), 1.0 - f


def walk_limits(tr: Tracer, p: np.ndarray, lam: np.ndarray, stop_sigma: float | None
                ) -> tuple[SegmentBuilder, tuple[np.ndarray, np.ndarray, int] | None, bool]:
    """Walk the limit rectangle clockwise from ``p`` to the next boundary crossing.

    Parameters
    ----------
    tr : Tracer
        The trace (its line search, solves and step count).
    p : ndarray, shape (2,)
        Start, on a limit line.
    lam : ndarray, shape (n,)
        Roots at ``p``.
    stop_sigma : float or None
        Perimeter coordinate of the trace's start, where the walk ends.

    Returns
    -------
    segment : SegmentBuilder
        The limit segment walked, from ``p`` on.
    crossing : (point, exact roots, root index) or None
        Where a root crosses the imaginary axis on the limit lines.
    closed : bool
        The walk reached ``stop_sigma`` first.
    """
    seg = tr.limit_segment()
    seg.add(p, math.nan, False)
    sigma0 = perimeter_position(tr.plane, p)
    walked = 0.0
    sigma = sigma0
    cur_p, cur_lam = np.array(p, dtype=float), lam
    while walked < 4.0 - 1e-9:
        q, e, remaining = perimeter_point(tr.plane, sigma)
        if remaining <= 1e-12:
            sigma = math.floor(sigma + 0.5)  # exactly at a corner: the next edge
            continue
        q = cur_p if tr.scaled_distance(q, cur_p) < 1e-9 else q
        span = remaining
        closing = False
        if stop_sigma is not None:
            ahead = (stop_sigma - sigma) % 4.0
            if 1e-9 < ahead <= span:
                span, closing = ahead, True
        length = span * tr.W[0 if e[0] != 0 else 1]
        res = tr.line_search(q, cur_lam, e, length, start_stable=True)
        for pt, r, pe, se in zip(res.points, res.resolved, res.pe, res.se):
            seg.add(pt, math.nan, r, pe, se)
        if res.crossing is not None:
            return seg, res.crossing, False
        walked += span
        sigma = sigma + span
        cur_p = res.points[-1] if res.points else cur_p
        cur_lam = res.roots
        if closing:
            return seg, None, True
    return seg, None, False
