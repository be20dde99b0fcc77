"""Stability-region maps by boundary tracing with tangent vectors (AEDC-TR-75 Sec. 4-5).

In the plane of two design parameters (x abscissa, y ordinate; the others fixed) the
region where every root of G has a negative real part is mapped as follows.

1. First boundary point P1: x is decreased from the base point (a root locus along the
   abscissa) until a root crosses the imaginary axis; the crossing is then refined with a
   few solves (Sec. 4.2). If the limit x_min comes first, the search goes on along the
   limit lines.
2. The boundary is traced with the tangent vector of the zero-real-part root: Re(Delta
   lambda_k) = a_1 Delta x + a_2 Delta y = 0 (Eq. 56-61), the larger of the two components
   set to the step and the other solved for (Fig. 5), in the direction that keeps the
   stable region on the right (clockwise about the base point): t = (a_2, -a_1) in the
   plane scaled by the limit widths. After a re-solve the step also aims back at the
   boundary (a_1 Delta x + a_2 Delta y = -Re lambda_k). The errors of Eq. 29-30 decide
   re-solving and the step (:class:`~jsblin.stability.movement.StepController`).
3. Boundary zone (Fig. 9): one Newton step on G at the moved zero root (no solve) tells
   where that root really is; a point is kept when its distance to the boundary is
   within half the zone and its real part within half of ``zone_re``, else the trace
   resets to the last point with half the step; a kept root takes the Newton value, so
   the next step aims at the boundary itself and no drift accumulates.
4. Dual directions (Figs. 6-7): when a second root reaches the zone the two boundary lines
   are intersected and the corner refined by Newton steps on both real parts (solved);
   the trace leaves along the tangent vector that turns right of the last movement and
   keeps the other root stable; an exploratory solve P* inside the corner confirms the
   travel direction (Fig. 8).
5. Multiple-root points (dG/dlambda -> 0): the approach is seen from the predicted root
   moves (:func:`collision_risk`, the squared gap extrapolated to zero) or from the zero
   root's gradient turning over; the trace closes in with smaller steps, then circles the
   point with exploratory solves and follows the stable arc counter-clockwise from where
   it came in to the boundary at its other end. On the boundary a double root is at
   lambda = 0, so the vertex is solved from F_0 = F_1 = 0 (coefficients only); elsewhere
   it is where the two boundary tangents meet.
7. The trace ends when it returns to P1 (within a few zone widths).

Constant-lambda, constant-damping (real part) and constant-frequency (imaginary part)
lines inside the region (Sec. 4.3) follow Re(Delta lambda_k) = 0 or Im(Delta lambda_k) = 0
from seeds along the abscissa through the base point. Three-dimensional regions are a
stack of 2-D maps at values of a third parameter (Sec. 4.4).

Plane units: steps, zone and distances are fractions of the limit rectangle's widths
(``zone=1/300`` on a 0.6-wide rectangle is 0.002 in the parameter's own units).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from jsblin.errors import UsageError
from jsblin.stability.movement import (
    StepController,
    _Solver,
    collision_risk,
    error_estimates,
    march,
    match_roots,
    tangents_from_coefficients,
)
from jsblin.stability.polynomial import CharacteristicEquation

__all__ = [
    "BoundarySegment",
    "MultipleRootPoint",
    "RegionLine",
    "StabilityMap",
    "StackedStabilityMaps",
    "stability_map",
    "stacked_stability_maps",
    "LINE_KINDS",
]

# The 1-D searches (first point, limit lines) only have to notice a crossing, which is
# then refined with exact solves; their roots may be rougher than the trace's.
_SEARCH_TOLERANCE = 10.0

# A point is kept when its first-order distance estimate is within this part of the zone:
# the estimate is first order, so the margin keeps the true distance inside the zone.
_ZONE_MARGIN = 0.5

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


# -- the plane ---------------------------------------------------------------------------

class _Plane:
    """The (x, y) plane of a map, with fast coefficients and gradients.

    The coefficients of an affine-matrix equation are polynomials of degree <= n in each
    plane coordinate; they are fitted exactly on (n+1)^2 Chebyshev points of the limit
    rectangle (one batched evaluation) and checked at other points; otherwise (or when
    the check fails) the equation's own gradient is used.
    """

    def __init__(self, eq: CharacteristicEquation, ij: tuple[int, int], x_fixed: np.ndarray,
                 limits: tuple[float, float, float, float]):
        self.eq = eq
        self.ij = ij
        self.x_fixed = x_fixed
        self.lo = np.array([limits[0], limits[2]])
        self.hi = np.array([limits[1], limits[3]])
        self.width = self.hi - self.lo
        self.center = 0.5 * (self.lo + self.hi)
        self.n = eq.degree
        self._cw = (float(self.center[0]), float(self.center[1]), float(self.width[0]), float(self.width[1]))
        self._scale = (2.0 / self.width[0], 2.0 / self.width[1])
        self._fit = self._make_fit()

    def full(self, p: np.ndarray) -> np.ndarray:
        x = self.x_fixed.copy()
        x[self.ij[0]] = p[0]
        x[self.ij[1]] = p[1]
        return x

    def full_many(self, p: np.ndarray) -> np.ndarray:
        p = np.asarray(p, dtype=float)
        x = np.broadcast_to(self.x_fixed, p.shape[:-1] + self.x_fixed.shape).copy()
        x[..., self.ij[0]] = p[..., 0]
        x[..., self.ij[1]] = p[..., 1]
        return x

    def _make_fit(self) -> np.ndarray | None:
        n = self.n
        nodes = np.cos(np.pi * (np.arange(n + 1) + 0.5) / (n + 1))
        uu, vv = np.meshgrid(nodes, nodes, indexing="ij")
        pts = self.center + 0.5 * self.width * np.stack([uu, vv], axis=-1)
        try:
            f = self.eq.coefficients(self.full_many(pts))  # (n+1, n+1, n+1 coeffs)
        except Exception:  # a coefficient function that does not vectorize: use it as is
            return None
        vinv = np.linalg.inv(np.polynomial.chebyshev.chebvander(nodes, n))
        c = np.einsum("ap,bq,pqk->abk", vinv, vinv, f)
        rng = np.random.default_rng(12345)
        probe = self.center + 0.5 * self.width * rng.uniform(-1.0, 1.0, (4, 2))
        exact = self.eq.coefficients(self.full_many(probe))
        approx = np.array([self._eval(c, p)[0] for p in probe])
        scale = np.max(np.abs(f), axis=(0, 1)) + 1e-300
        if not np.all(np.abs(approx - exact) <= 1e-9 * scale):
            return None
        return c

    def _eval(self, c: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        n = self.n
        u = 2.0 * (float(p[0]) - self._cw[0]) / self._cw[2]
        v = 2.0 * (float(p[1]) - self._cw[1]) / self._cw[3]
        tu, du = _cheb(u, n)
        tv, dv = _cheb(v, n)
        # T(u) T(v), T'(u) T(v) and T(u) T'(v) against the coefficient tensor in one product
        basis = np.array([[a * b for a in tu for b in tv], [a * b for a in du for b in tv],
                          [a * b for a in tu for b in dv]])
        res = basis @ c.reshape((n + 1) ** 2, -1)
        return res[0], np.column_stack([res[1] * self._scale[0], res[2] * self._scale[1]])

    def coefficients_and_gradient(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F (n+1,) and dF/d(x, y) (n+1, 2) at plane point ``p`` (raw parameter units)."""
        if self._fit is not None:
            return self._eval(self._fit, p)
        return self.eq.gradient(self.full(p), self.ij)

    def leaving(self, p: np.ndarray, dx: np.ndarray) -> bool:
        """``p`` is on a limit line and ``dx`` points out of the rectangle there."""
        tol = 1e-12 * self.width
        return bool(np.any((np.abs(p - self.lo) <= tol) & (dx < 0)) or np.any((np.abs(p - self.hi) <= tol) & (dx > 0)))

    def inside(self, p: np.ndarray, slack: float = 1e-12) -> bool:
        return bool(np.all(p >= self.lo - slack * self.width) and np.all(p <= self.hi + slack * self.width))


def _cheb(u: float, n: int) -> tuple[list[float], list[float]]:
    """Chebyshev T_0..T_n and their derivatives at u."""
    t = [1.0, u]
    d = [0.0, 1.0]
    for k in range(2, n + 1):
        t.append(2.0 * u * t[k - 1] - t[k - 2])
        d.append(2.0 * t[k - 1] + 2.0 * u * d[k - 1] - d[k - 2])
    return t[: n + 1], d[: n + 1]


def _partner(lam: np.ndarray, k: int) -> int | None:
    """The conjugate of root k when it is complex."""
    values = lam.tolist() if isinstance(lam, np.ndarray) else list(lam)
    scale = max(1.0, max(abs(v) for v in values))
    if abs(values[k].imag) <= 1e-9 * scale:
        return None
    target = values[k].conjugate()
    return min((i for i in range(len(values)) if i != k), key=lambda i: abs(values[i] - target))


def _newton_step(f: np.ndarray, lam: complex) -> complex:
    """G/G' at ``lam`` (Horner): the first-order error of an approximate root, no solve."""
    g, dg = 0j, 0j
    for c in reversed(f.tolist()):
        dg = dg * lam + g
        g = g * lam + c
    return g / dg if dg != 0 else complex(math.inf, 0.0)


def _kind(lam: np.ndarray, k: int) -> str:
    return "real" if _partner(lam, k) is None else "complex"


def _rot_right(v: np.ndarray) -> np.ndarray:
    return np.array([v[1], -v[0]])


class _SegmentBuilder:
    def __init__(self, crossing: str, mode: str | None):
        self.crossing, self.mode = crossing, mode
        self.points: list[np.ndarray] = []
        self.freq: list[float] = []
        self.resolved: list[bool] = []
        self.pe: list[float] = []
        self.se: list[float] = []

    def add(self, p: np.ndarray, freq: float, resolved: bool, pe: float = 0.0, se: float = 0.0) -> None:
        self.points.append(np.array(p, dtype=float))
        self.freq.append(float(freq))
        self.resolved.append(bool(resolved))
        self.pe.append(float(pe))
        self.se.append(float(se))

    def trim_beyond(self, vertex: np.ndarray, direction: np.ndarray, scale: np.ndarray) -> None:
        """Drop trailing points that went past ``vertex`` along ``direction`` (scaled plane):
        an overshoot the moved roots did not notice before the corner was found."""
        while len(self.points) > 1 and float(((self.points[-1] - vertex) / scale) @ direction) > 1e-12:
            for lst in (self.points, self.freq, self.resolved, self.pe, self.se):
                lst.pop()

    def build(self) -> BoundarySegment:
        return BoundarySegment(crossing=self.crossing, mode=self.mode, points=np.array(self.points).reshape(-1, 2),
                               frequency_rad_s=np.array(self.freq), resolved=np.array(self.resolved),
                               product_error=np.array(self.pe), sum_error=np.array(self.se))


class _LineResult:
    """What a 1-D search along a line met: its points and the crossing, if any."""

    def __init__(self) -> None:
        self.points: list[np.ndarray] = []
        self.resolved: list[bool] = []
        self.pe: list[float] = []
        self.se: list[float] = []
        self.roots: np.ndarray | None = None
        self.crossing: tuple[np.ndarray, np.ndarray, int] | None = None

    def add(self, p: np.ndarray, resolved: bool, pe: float, se: float) -> None:
        self.points.append(np.array(p, dtype=float))
        self.resolved.append(resolved)
        self.pe.append(float(pe))
        self.se.append(float(se))


# -- the tracer --------------------------------------------------------------------------

class _Tracer:
    """State and steps of one boundary trace (see the module docstring)."""

    def __init__(self, eq: CharacteristicEquation, plane: _Plane, *, tolerance: float, step: float,
                 min_step: float, max_step: float, zone: float, zone_re: float, max_steps: int, ring: int):
        self.eq = eq
        self.plane = plane
        self.W = plane.width
        self.tolerance = tolerance
        self.step0 = step
        self.min_step = min_step
        self.max_step = max_step
        self.zone = zone
        self.zone_re = zone_re
        self.max_steps = max_steps
        self.ring = ring
        self.solver = _Solver(eq)
        self.steps = 0
        self.segments: list[BoundarySegment] = []
        self.multiple: list[MultipleRootPoint] = []
        self.corners: list[np.ndarray] = []
        self.max_pe = 0.0
        self.max_se = 0.0

    # small pieces

    def solve(self, p: np.ndarray) -> np.ndarray:
        return self.solver.solve(self.plane.full(p))

    def tangents(self, p: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """Eq. 20 in the plane: d lambda_i / d(x, y), shape (n, 2)."""
        f, df = self.plane.coefficients_and_gradient(p)
        return tangents_from_coefficients(f, df, lam)

    def new_controller(self) -> StepController:
        return StepController(self.step0, tolerance=self.tolerance, min_step=self.min_step, max_step=self.max_step)

    def scaled_gradients(self, t: np.ndarray) -> np.ndarray:
        """d Re(lambda_i) / d(scaled x, y), shape (n, 2)."""
        return t.real * self.W

    def stable(self, lam: np.ndarray) -> bool:
        return bool(np.all(lam.real < 0.0))

    def segment(self, lam: np.ndarray, k: int) -> _SegmentBuilder:
        """A new boundary segment for root k's crossing, named by the equation."""
        return _SegmentBuilder(_kind(lam, k), self.eq.crossing_mode(lam, k))

    def scaled_distance(self, a: np.ndarray, b: np.ndarray) -> float:
        return float(np.linalg.norm((np.asarray(a) - np.asarray(b)) / self.W))

    # 1-D searches (first point, limit lines)

    def line_search(self, p: np.ndarray, lam: np.ndarray | None, direction: np.ndarray, length: float,
                    start_stable: bool) -> "_LineResult":
        """Follow the roots from ``p`` along ``direction`` (raw unit vector) for ``length``.

        Stops at the first change of stability, confirmed by a solve (a change seen only
        on the moved roots is a false alarm: the march goes on from the solved roots) and
        refined onto the boundary.
        """
        e = np.asarray(direction, dtype=float)
        scale_e = float(np.linalg.norm(e / self.W))  # scaled length of one raw unit along e
        ij = list(self.plane.ij)

        def changed(s: float, x: np.ndarray, roots: np.ndarray, t: np.ndarray) -> bool:
            if s == 0.0:
                return False
            if start_stable:
                # a root past zero by more than the zone (distance along the line, scaled)
                margin = self.zone * np.abs(t.real) / scale_e
                return bool(np.any(roots.real > margin + 1e-12 * (1.0 + np.abs(roots))))
            return bool(np.all(roots.real < 0.0))

        def along(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            f, df = self.plane.coefficients_and_gradient(x[ij])
            return f, df @ e

        out = _LineResult()
        start = np.array(p, dtype=float)
        roots = lam
        done = 0.0
        step = self.step0 / scale_e
        while done < length * (1.0 - 1e-12):
            rest = length - done
            mv = march(self.eq, self.plane.full(start), self._full_direction(e), length=rest,
                       step=min(step, rest), tolerance=_SEARCH_TOLERANCE * self.tolerance,
                       min_step=min(self.min_step / scale_e, step, rest),
                       max_step=max(self.max_step / scale_e, step), roots=roots, stop=changed,
                       solver=self.solver, evaluate=along)
            self.steps += len(mv.s) - 1
            for m in range(1, len(mv.s)):
                out.add(mv.points[m][ij], bool(mv.resolved[m]), mv.product_error[m], mv.sum_error[m])
            out.roots = mv.roots[-1]
            noticed = changed(mv.s[-1], mv.points[-1], mv.roots[-1], mv.tangents[-1])
            # the end is solved either way: a change the moved roots missed shows there
            exact = match_roots(mv.roots[-1], self.solve(mv.points[-1][ij]))
            out.resolved[-1] = True
            if not noticed and self.stable(exact) == start_stable:
                out.roots = exact
                break
            if self.stable(exact) != start_stable:
                out.crossing = self.refine_march(mv, start_stable, exact)
                out.points[-1] = out.crossing[0]
                out.roots = out.crossing[1]
                break
            # a false alarm: go on from the solved roots
            start, roots, done = mv.points[-1][ij], exact, done + float(mv.s[-1])
            out.roots = exact
        return out

    def _full_direction(self, e: np.ndarray) -> np.ndarray:
        d = np.zeros_like(self.plane.x_fixed)
        d[self.plane.ij[0]] = e[0]
        d[self.plane.ij[1]] = e[1]
        return d

    def refine_march(self, mv, start_stable: bool, exact_last: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
        """The boundary crossing that stopped the 1-D search ``mv``, refined with solves.

        The stop was seen on moved roots; ``exact_last`` are the solved roots at the last
        point. Earlier points are solved until one is on the starting side (the
        approximation may have noticed the crossing late); then :meth:`refine_on_line`
        works inside that bracket.
        """
        ij = list(self.plane.ij)
        b = len(mv.s) - 1
        lam_b = exact_last
        a = b - 1
        lam_a = match_roots(mv.roots[a], self.solve(mv.points[a][ij]))
        while a > 0 and self.stable(lam_a) != start_stable:
            b, lam_b = a, lam_a
            a -= 1
            lam_a = match_roots(mv.roots[a], self.solve(mv.points[a][ij]))
        return self.refine_on_line(mv.points[a][ij], lam_a, mv.points[b][ij], lam_b, start_stable)

    def refine_on_line(self, p_a: np.ndarray, lam_a: np.ndarray, p_b: np.ndarray, lam_b: np.ndarray,
                       start_stable: bool) -> tuple[np.ndarray, np.ndarray, int]:
        """Refine the stability change between p_a (old side) and p_b (new side) onto the boundary.

        ``lam_a`` and ``lam_b`` are G's exact roots at the two ends, matched. Newton on the
        real part of the crossing root along the segment, each iterate solved, kept
        inside the bracket; returns the point, its exact roots and the crossing root.
        """
        lam_b = match_roots(lam_a, lam_b)
        # the crossing root: the rightmost one on the unstable side
        k = int(np.argmax(lam_b.real)) if start_stable else int(np.argmax(lam_a.real))
        seg = p_b - p_a
        s_lo, s_hi = 0.0, 1.0
        s = 1.0
        lam = lam_b
        for _ in range(12):
            t = self.tangents(p_a + s * seg, lam)
            slope = float((t[k] @ seg).real)
            re = float(lam[k].real)
            # keep the bracket: re > 0 beyond the boundary when starting stable
            if (re > 0) == start_stable:
                s_hi = s
            else:
                s_lo = s
            g = np.abs(t[k].real * self.W)
            if abs(re) <= 1e-3 * self.zone * max(float(np.linalg.norm(g)), 1e-300):
                break
            s_new = s - re / slope if slope != 0.0 and np.isfinite(slope) else 0.5 * (s_lo + s_hi)
            if not (s_lo < s_new < s_hi):
                s_new = 0.5 * (s_lo + s_hi)
            s = s_new
            lam = match_roots(lam, self.solve(p_a + s * seg))
        return p_a + s * seg, lam, _upper(lam, k)

    # limit rectangle

    def perimeter_position(self, p: np.ndarray) -> float:
        """Clockwise perimeter coordinate (scaled units, 0 at the top-left corner)."""
        u = (np.asarray(p) - self.plane.lo) / self.W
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

    def perimeter_point(self, sigma: float) -> tuple[np.ndarray, np.ndarray, float]:
        """Point at perimeter coordinate sigma, the clockwise edge direction (raw unit) and the
        scaled distance to that edge's end."""
        sigma = sigma % 4.0
        edge = min(int(sigma), 3)
        f = sigma - edge
        lo, hi = self.plane.lo, self.plane.hi
        if edge == 0:
            return np.array([lo[0] + f * self.W[0], hi[1]]), np.array([1.0, 0.0]), 1.0 - f
        if edge == 1:
            return np.array([hi[0], hi[1] - f * self.W[1]]), np.array([0.0, -1.0]), 1.0 - f
        if edge == 2:
            return np.array([hi[0] - f * self.W[0], lo[1]]), np.array([-1.0, 0.0]), 1.0 - f
        return np.array([lo[0], lo[1] + f * self.W[1]]), np.array([0.0, 1.0]), 1.0 - f

    def walk_limits(self, p: np.ndarray, lam: np.ndarray, stop_sigma: float | None
                    ) -> tuple[_SegmentBuilder, tuple[np.ndarray, np.ndarray, int] | None, bool]:
        """Walk the limit rectangle clockwise from ``p`` to the next boundary crossing.

        Returns the limit segment, the crossing (point, exact roots, root index) or None,
        and whether the walk reached ``stop_sigma`` (the start of the trace) first.
        """
        seg = _SegmentBuilder("limit", None)
        seg.add(p, math.nan, False)
        sigma0 = self.perimeter_position(p)
        walked = 0.0
        sigma = sigma0
        cur_p, cur_lam = np.array(p, dtype=float), lam
        while walked < 4.0 - 1e-9:
            q, e, remaining = self.perimeter_point(sigma)
            if remaining <= 1e-12:
                sigma = math.floor(sigma + 0.5)  # exactly at a corner: the next edge
                continue
            q = cur_p if self.scaled_distance(q, cur_p) < 1e-9 else q
            span = remaining
            closing = False
            if stop_sigma is not None:
                ahead = (stop_sigma - sigma) % 4.0
                if 1e-9 < ahead <= span:
                    span, closing = ahead, True
            length = span * self.W[0 if e[0] != 0 else 1]
            res = self.line_search(q, cur_lam, e, length, start_stable=True)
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

    # corners and multiple roots

    def explore(self, p: np.ndarray, lam: np.ndarray, t: np.ndarray, k: int, direction: np.ndarray,
                multiple: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
        """Go around a multiple-root (or unresolved corner) point ahead of ``p``.

        The vertex is recorded as a multiple-root point when ``multiple`` (a meeting of
        roots was seen coming) or when a double root at zero (F_0 = F_1 = 0) lies there,
        as a corner otherwise. Returns (vertex, exit point, exact roots at the exit,
        crossing root there), or None.
        """
        h = self.ctrl.step
        # distance along the boundary to where root k meets its nearest neighbour
        s_star = _meeting_distance(lam, t, k, direction * self.W)
        s_star = float(np.clip(s_star if np.isfinite(s_star) else h, 2.0 * self.zone, 4.0 * max(h, 2.0 * self.zone)))
        c = p + s_star * direction * self.W
        r = max(1.6 * s_star, 4.0 * self.zone)
        # on the boundary a double root is at lambda = 0: F_0 = F_1 = 0 there; circle it
        v = self.double_zero_root(c)
        if v is not None and self.plane.inside(v) and self.scaled_distance(v, c) <= 3.0 * r:
            # a small circle about the exact point: the wedge's other side, however narrow
            # the region becomes beyond it, is the first boundary met
            c, r = v, 4.0 * self.zone
            multiple = True
        else:
            v = None
        rel = (p - c) / self.W
        phi0 = math.atan2(rel[1], rel[0]) if np.hypot(*rel) > 1e-9 else math.atan2(-direction[1], -direction[0])

        def probe(phi: float) -> tuple[bool, np.ndarray, np.ndarray]:
            q = c + r * np.array([math.cos(phi), math.sin(phi)]) * self.W
            if not self.plane.inside(q):
                return False, q, np.full(lam.shape, np.nan + 0j)
            roots = self.solve(q)
            return self.stable(roots), q, roots

        def arc(angles: np.ndarray):
            """The first stable sample counter-clockwise from the entry and the unstable one after it."""
            flags = [probe(a) for a in angles]
            stable = [f[0] for f in flags]
            j_s = next((j for j in range(len(angles)) if stable[j]), None)
            if j_s is None:
                return None
            j_u = next((j for j in range(j_s + 1, len(angles)) if not stable[j]), None)
            return None if j_u is None else (angles, flags, j_u)

        found = arc(phi0 + 2.0 * math.pi * np.arange(self.ring) / self.ring)
        if found is None:
            # a narrow wedge (a cusp) slips between the samples: look closely beside the entry
            found = arc(phi0 + np.linspace(-math.pi / 8, math.pi / 2, 4 * self.ring))
        if found is None:
            return None
        angles, flags, j_u = found
        a_lo, a_hi = angles[j_u - 1], angles[j_u]
        hi_roots = flags[j_u][2]
        for _ in range(10):
            mid = 0.5 * (a_lo + a_hi)
            ok, _, roots = probe(mid)
            if ok:
                a_lo = mid
            else:
                a_hi, hi_roots = mid, roots
        q_in = c + r * np.array([math.cos(a_lo), math.sin(a_lo)]) * self.W
        q_out = c + r * np.array([math.cos(a_hi), math.sin(a_hi)]) * self.W
        if not np.all(np.isfinite(hi_roots)):
            return None
        k1 = _upper(hi_roots, int(np.argmax(hi_roots.real)))
        point, roots, k1 = self.refine_on_line(q_in, match_roots(hi_roots, self.solve(q_in)), q_out, hi_roots, True)
        t1 = self.tangents(point, roots)
        g0 = t[k].real * self.W
        g1 = t1[k1].real * self.W
        vertex = _intersect(p / self.W, _rot_right(g0), point / self.W, _rot_right(g1))
        if vertex is None or self.scaled_distance(vertex * self.W, c) > 3.0 * r:
            vertex_p = c
        else:
            vertex_p = vertex * self.W
        if multiple and v is not None:
            vertex_p = v
        vertex_p = np.clip(vertex_p, self.plane.lo, self.plane.hi)
        if self.scaled_distance(point, p) < self.zone and _kind(roots, k1) == _kind(lam, k):
            return None  # back where it came in: no way around found
        roots_v = self.solve(vertex_p)
        if multiple:
            self.multiple.append(MultipleRootPoint(point=vertex_p, roots=roots_v))
        else:
            self.corners.append(vertex_p)
        return vertex_p, point, roots, k1

    def double_zero_root(self, start: np.ndarray) -> np.ndarray | None:
        """Newton on F_0 = F_1 = 0 (G(0) = G'(0) = 0, a double root at zero) from ``start``.

        Uses only the coefficients and their plane gradients (no root is solved); None
        when it does not converge.
        """
        p = np.array(start, dtype=float)
        for _ in range(12):
            f, df = self.plane.coefficients_and_gradient(p)
            res = f[:2]
            jac = df[:2]
            scale = np.abs(jac).sum(axis=1) * self.W  # size of a full-width change
            if np.all(np.abs(res) <= 1e-12 * np.maximum(scale, 1e-300)):
                return p
            try:
                dp = np.linalg.solve(jac, -res)
            except np.linalg.LinAlgError:
                return None
            if not np.isfinite(dp).all():
                return None
            p = p + dp
        return None

    def dual_direction(self, p: np.ndarray, lam: np.ndarray, t: np.ndarray, k: int, j: int,
                       last: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, float] | None:
        """The corner where root j's boundary meets root k's (Figs. 6-8).

        Returns (corner, exact roots there, the root to follow on, travel sign), or None
        when the corner is not resolved by the tangent lines (then :meth:`explore`).
        """
        gs = self.scaled_gradients(t)
        a = np.array([gs[k], gs[j]])
        b = -np.array([lam[k].real, lam[j].real])
        try:
            du = np.linalg.solve(a, b)
        except np.linalg.LinAlgError:
            return None
        if not np.all(np.isfinite(du)) or np.linalg.norm(du) > 4.0 * max(self.ctrl.step, self.zone):
            return None
        corner = np.clip(p + du * self.W, self.plane.lo, self.plane.hi)
        roots = match_roots(lam + t @ (du * self.W), self.solve(corner))
        tc = self.tangents(corner, roots)
        gc = self.scaled_gradients(tc)
        # Newton on both real parts with solved roots: the linearized corner from p is only
        # first order; no convergence means no simple corner (a multiple root: explore)
        for _ in range(4):
            if not np.all(np.isfinite(gc[[k, j]])):
                return None
            if max(abs(roots[k].real) / np.linalg.norm(gc[k]), abs(roots[j].real) / np.linalg.norm(gc[j])) \
                    <= 0.01 * self.zone:
                break
            try:
                du = np.linalg.solve(np.array([gc[k], gc[j]]), -np.array([roots[k].real, roots[j].real]))
            except np.linalg.LinAlgError:
                return None
            if not np.all(np.isfinite(du)) or np.linalg.norm(du) > 4.0 * max(self.ctrl.step, self.zone):
                return None
            corner = np.clip(corner + du * self.W, self.plane.lo, self.plane.hi)
            roots = match_roots(roots, self.solve(corner))
            tc = self.tangents(corner, roots)
            gc = self.scaled_gradients(tc)
        else:
            return None
        # root j not actually at its boundary: no corner, go on along k
        if roots[j].real < -2.0 * self.zone * np.linalg.norm(gc[j]):
            return corner, roots, k, 1.0
        best = None
        for r_idx, other in ((k, j), (j, k)):
            tr = _rot_right(gc[r_idx])
            norm = np.linalg.norm(tr)
            if norm == 0:
                continue
            tr = tr / norm
            if tr @ gc[other] > 1e-9 * np.linalg.norm(gc[other]):
                continue  # would make the other root unstable
            turn = math.atan2(last[0] * tr[1] - last[1] * tr[0], last @ tr)
            if best is None or turn < best[0]:
                best = (turn, r_idx, tr)
        if best is None:
            return None
        _, r_idx, tr = best
        # exploratory point P* (Fig. 8): inside the corner, on the bisector of the way out and
        # the way back, which stays inside even a narrow wedge
        inward = tr - last
        if np.linalg.norm(inward) < 1e-6:
            inward = _rot_right(tr)
        probe = corner + 3.0 * self.zone * inward / np.linalg.norm(inward) * self.W
        sign = 1.0
        if self.plane.inside(probe) and not self.stable(self.solve(probe)):
            sign = -1.0
        self.corners.append(corner)
        return corner, roots, _upper(roots, r_idx), sign

    # the trace

    def trace(self, p1: np.ndarray, lam1: np.ndarray, k1: int, start_sigma: float | None) -> bool:
        """Trace from the boundary point p1 (exact roots lam1, crossing root k1) back to it."""
        zone = self.zone
        close_r = 4.0 * zone
        self.ctrl = self.new_controller()
        p, lam, k = np.array(p1, dtype=float), lam1, k1
        seg = self.segment(lam, k)
        seg.add(p, abs(lam[k].imag), True)
        t = self.tangents(p, lam)
        sign = 1.0
        armed = False
        last = None
        excluded = None
        no_explore = False
        while self.steps < self.max_steps:
            self.steps += 1
            gs = self.scaled_gradients(t)
            g = gs[k]
            gn = float(np.linalg.norm(g))
            partner = _partner(lam, k)
            if not np.isfinite(gn) or gn == 0.0:
                direction = last if last is not None else np.array([0.0, 1.0])
                out = self.explore(p, lam, np.nan_to_num(t), k, direction, True)
                if out is None:
                    break
                seg, p, lam, k, t = self._switch(seg, out, direction)
                sign, last = 1.0, None
                continue
            direction = sign * _rot_right(g) / gn
            h = self.ctrl.step
            du = direction * h / max(abs(direction[0]), abs(direction[1])) - lam[k].real * g / gn**2
            dx = du * self.W
            dl = t @ dx
            risk = collision_risk(lam, dl)
            # root k at risk only from its own neighbour (a pair meeting elsewhere moves fast
            # without concerning the boundary)
            crit = (risk[k] and _mutual_nearest(lam, k)) or (partner is not None and risk[partner])
            if not no_explore and (crit or _meeting_distance(lam, t, k, direction * self.W) < 1.5 * h):
                # a multiple root ahead: come closer in small steps, then go around it
                if h > 8.0 * zone and self.ctrl.halve():
                    continue
                out = self.explore(p, lam, t, k, direction, True)
                if out is not None:
                    seg, p, lam, k, t = self._switch(seg, out, direction)
                    sign, last = 1.0, None
                    continue
                no_explore = True  # no way around found here: step on and look again later
            # cut the step at the limit rectangle
            tau = _exit_fraction(p, dx, self.plane.lo, self.plane.hi)
            p_new = p + tau * dx
            hit = tau < 1.0 or self.plane.leaving(p_new, dx)
            if hit:
                p_new = np.clip(p_new, self.plane.lo, self.plane.hi)
            lam_new = lam + tau * dl
            f_new, df_new = self.plane.coefficients_and_gradient(p_new)
            err = error_estimates(f_new, lam_new)
            # boundary zone (Fig. 9): one Newton step on G at the moved zero root (no solve)
            # estimates where it really is; outside the zone the trace resets to P_i with a
            # smaller step, inside it the root is corrected so that the next step aims at
            # the boundary itself and no drift accumulates
            delta = _newton_step(f_new, complex(lam_new[k]))
            corrected = complex(lam_new[k]) - delta
            off = max(abs(corrected.real) / gn, abs(corrected.real) * zone / self.zone_re)
            force = bool(np.any(risk)) or not math.isfinite(off)
            if off > _ZONE_MARGIN * zone:
                if self.ctrl.halve():
                    continue
                force = True
            elif math.isfinite(off):
                lam_new[k] = corrected
                if partner is not None:
                    lam_new[partner] = corrected.conjugate()
            excessive = self.ctrl.update(err.control_error)
            resolved = excessive or force
            if resolved:
                lam_new = match_roots(lam_new, self.solve(p_new))
                re_k = abs(lam_new[k].real)
                lost = max(re_k / gn, re_k * zone / self.zone_re) > _ZONE_MARGIN * zone \
                    or _kind(lam_new, k) != _kind(lam, k)
                if lost and self.ctrl.halve():
                    continue  # lost contact with the boundary zone: back to P_i, smaller step
            t_new = tangents_from_coefficients(f_new, df_new, lam_new)
            g_new = t_new[k].real * self.W
            if not np.isfinite(g_new).all() or float(g_new @ g) < 0.0:
                # the zero root's gradient turned over: the step passed a multiple root
                if h > 8.0 * zone and self.ctrl.halve():
                    continue
                out = self.explore(p, lam, t, k, direction, True)
                if out is None:
                    break
                seg, p, lam, k, t = self._switch(seg, out, direction)
                sign, last = 1.0, None
                continue
            self.max_pe = max(self.max_pe, err.product_error)
            self.max_se = max(self.max_se, err.sum_error)
            # another root reaching the zone: a dual-direction corner
            if excluded is not None and self._zone_distance(lam_new, t_new, excluded) < -2.0 * zone:
                excluded = None  # the root left at the last corner is clear of the zone now
            j = self._entering(lam_new, t_new, k, partner, excluded)
            if j is not None:
                out = self.dual_direction(p, lam, t, k, j, direction)
                if out is None:
                    out2 = self.explore(p, lam, t, k, direction, False)
                    if out2 is not None:
                        seg, p, lam, k, t = self._switch(seg, out2, direction)
                        sign, last = 1.0, None
                        continue
                    j = None  # neither resolves a corner here: take the step as it is
            if j is not None:
                corner, roots_c, k_new, sign_new = out
                seg.trim_beyond(corner, direction, self.W)
                seg.add(corner, abs(roots_c[k].imag), True)
                if k_new != k:
                    excluded = _upper(roots_c, k)  # at zero here by construction, not a new corner
                if k_new != k or sign_new != 1.0:
                    self.segments.append(seg.build())
                    seg = self.segment(roots_c, k_new)
                    seg.add(corner, abs(roots_c[k_new].imag), True)
                    sign = sign_new
                p, lam, k = corner, roots_c, k_new
                t = self.tangents(p, lam)
                last = None
                continue
            # accept the point
            no_explore = False
            seg.add(p_new, abs(lam_new[k].imag), resolved, err.product_error, err.sum_error)
            if not armed and self.scaled_distance(p_new, p1) > 3.0 * close_r:
                armed = True
            if armed and _segment_distance(p1 / self.W, p / self.W, p_new / self.W) < close_r:
                seg.points[-1] = np.array(p1, dtype=float)
                self.segments.append(seg.build())
                return True
            p, lam, t, last = p_new, lam_new, t_new, direction
            if hit:
                self.segments.append(seg.build())
                limit_seg, crossing, closed = self.walk_limits(p, lam, start_sigma)
                self.segments.append(limit_seg.build())
                if closed:
                    return True
                if crossing is None:
                    return False
                p, lam, k = crossing
                if start_sigma is None and self.scaled_distance(p, p1) < close_r and armed:
                    return True
                seg = self.segment(lam, k)
                seg.add(p, abs(lam[k].imag), True)
                t = self.tangents(p, lam)
                sign, last = 1.0, None
                self.ctrl = self.new_controller()
        self.segments.append(seg.build())
        return False

    def _switch(self, seg: _SegmentBuilder, out: tuple, direction: np.ndarray) -> tuple:
        vertex, point, roots, k1 = out
        seg.trim_beyond(vertex, direction, self.W)
        seg.add(vertex, 0.0, True)
        self.segments.append(seg.build())
        new = self.segment(roots, k1)
        new.add(vertex, 0.0, True)
        new.add(point, abs(roots[k1].imag), True)
        self.ctrl = self.new_controller()
        return new, point, roots, k1, self.tangents(point, roots)

    def _zone_distance(self, lam: np.ndarray, t: np.ndarray, i: int) -> float:
        """Re(lambda_i) / |grad Re(lambda_i)|: signed scaled distance to root i's boundary."""
        g = t[i].real * self.W
        nrm = float(np.hypot(g[0], g[1]))
        return float(lam[i].real) / nrm if nrm > 0 and math.isfinite(nrm) else -math.inf

    def _entering(self, lam: np.ndarray, t: np.ndarray, k: int, partner: int | None,
                  excluded: int | None = None) -> int | None:
        """A root other than k (and its conjugate, and ``excluded``) within the zone of its
        own zero real part."""
        gs = self.scaled_gradients(t)
        norms = np.sqrt((gs * gs).sum(axis=1)).tolist()
        values = lam.tolist()
        scale = max(1.0, max(abs(v) for v in values))
        best, best_d = None, math.inf
        for i, (z, nrm) in enumerate(zip(values, norms)):
            if i in (k, partner, excluded) or not math.isfinite(nrm):
                continue
            if z.imag < -1e-9 * scale:
                continue  # the upper member of a pair stands for both
            gap = min(abs(z - w) for m, w in enumerate(values) if m != i)
            if gap < abs(z.real):
                continue  # nearer another root than the axis: a multiple root inside, not a crossing
            d = z.real / nrm if nrm > 0 else (math.inf if z.real < 0 else -math.inf)
            if -self.zone < d < best_d:
                best, best_d = i, d
        return best


def _upper(lam: np.ndarray, k: int) -> int:
    """The member with Im >= 0 of root k's pair (k itself when real)."""
    j = _partner(lam, k)
    if j is not None and lam[k].imag < 0:
        return j
    return k


def _mutual_nearest(lam: np.ndarray, k: int) -> bool:
    """Root k's nearest root has k as its own nearest one."""
    values = lam.tolist()
    n = len(values)
    if n < 2:
        return False

    def nearest(i: int) -> int:
        return min((m for m in range(n) if m != i), key=lambda m: abs(values[m] - values[i]))

    return nearest(nearest(k)) == k


def _meeting_distance(lam: np.ndarray, t: np.ndarray, k: int, step: np.ndarray) -> float:
    """How many ``step`` vectors away root k meets another root.

    Linear extrapolation of each squared gap (lambda_k - lambda_m)^2, which passes zero
    linearly through a multiple root; the nearest meeting, inf when no root approaches.
    """
    move = (t @ step).tolist()
    values = lam.tolist()
    if not (math.isfinite(move[k].real) and math.isfinite(move[k].imag)):
        return math.inf
    best = math.inf
    n = len(values)
    for m in range(n):
        if m == k:
            continue
        # only a root whose nearest neighbour is k can be meeting it (a pair meeting
        # elsewhere has tangents that blow up without concerning k)
        if min((i for i in range(n) if i != m), key=lambda i: abs(values[i] - values[m])) != k:
            continue
        diff = values[k] - values[m]
        d = diff * diff
        rate = (d.conjugate() * 2.0 * diff * (move[k] - move[m])).real
        if math.isfinite(rate) and rate < 0.0:
            best = min(best, abs(d) ** 2 / -rate)
    return best


def _intersect(p: np.ndarray, u: np.ndarray, q: np.ndarray, v: np.ndarray) -> np.ndarray | None:
    """Intersection of the lines p + a u and q + b v (None when parallel)."""
    m = np.array([[u[0], -v[0]], [u[1], -v[1]]])
    if abs(np.linalg.det(m)) < 1e-12 * (np.linalg.norm(u) * np.linalg.norm(v) + 1e-300):
        return None
    a, _ = np.linalg.solve(m, q - p)
    return p + a * u


def _exit_fraction(p: np.ndarray, dx: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    tau = 1.0
    for i in range(2):
        if dx[i] > 0 and p[i] + dx[i] > hi[i]:
            tau = min(tau, (hi[i] - p[i]) / dx[i])
        elif dx[i] < 0 and p[i] + dx[i] < lo[i]:
            tau = min(tau, (lo[i] - p[i]) / dx[i])
    return max(tau, 0.0)


def _segment_distance(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    den = float(ab @ ab)
    w = 0.0 if den == 0 else float(np.clip((c - a) @ ab / den, 0.0, 1.0))
    return float(np.linalg.norm(a + w * ab - c))


# -- public entry points -----------------------------------------------------------------

def _check_limits(limits: Sequence[float], base: np.ndarray, names: tuple[str, str]) -> tuple[float, float, float, float]:
    if len(limits) != 4:
        raise UsageError(f"limits take 4 numbers XMIN,XMAX,YMIN,YMAX, got {len(limits)}")
    lim = tuple(float(v) for v in limits)
    if not all(math.isfinite(v) for v in lim):
        raise UsageError(f"limits must be finite, got {list(lim)}")
    if not (lim[0] < lim[1] and lim[2] < lim[3]):
        raise UsageError(f"limits need XMIN < XMAX and YMIN < YMAX, got {list(lim)}")
    if not (lim[0] <= base[0] <= lim[1] and lim[2] <= base[1] <= lim[3]):
        raise UsageError(f"the base point {names[0]}={base[0]:g}, {names[1]}={base[1]:g} must lie inside "
                         f"the limits {list(lim)}")
    return lim  # type: ignore[return-value]


def stability_map(eq: CharacteristicEquation, x: str, y: str, limits: Sequence[float], *,
                  fixed: Mapping[str, float] | None = None, tolerance: float | None = None,
                  step: float = 1.0 / 40.0, min_step: float = 1.0 / 8192.0, max_step: float = 1.0 / 6.0,
                  zone: float = 1.0 / 300.0, zone_re: float | None = None, lines: Sequence[str] = (),
                  line_count: int = 5,
                  ring: int = 24, max_steps: int = 5000) -> StabilityMap:
    """Map the stability region of ``eq`` in the (x, y) plane by boundary tracing (Sec. 4-5).

    Parameters
    ----------
    eq : CharacteristicEquation
        Any parameterized characteristic equation (explicit coefficients or a matrix).
    x, y : str
        Abscissa and ordinate parameters (absolute values).
    limits : sequence of 4 floats
        x_min, x_max, y_min, y_max; the base point must lie inside.
    fixed : mapping, optional
        Values of other parameters (default: their base values).
    tolerance : float, optional
        Control-error tolerance (root units); default 0.4 % of the largest base root
        modulus.
    step, min_step, max_step : float
        Initial, smallest and largest step, fractions of the limit widths.
    zone : float
        Boundary-zone half-width, fraction of the limit widths (the traced points' target
        accuracy).
    zone_re : float, optional
        The zone in root terms: the largest |Re lambda| of the zero root at a traced point,
        1/s (default a quarter of the tolerance). A traced point keeps both.
    lines : sequence of str
        Any of ``"lambda"``, ``"damping"``, ``"frequency"`` (Sec. 4.3).
    line_count : int
        Seeds per line kind along the abscissa through the base point.
    ring : int
        Exploratory solves around a multiple-root point.
    max_steps : int
        Safety bound on tangent steps.

    Returns
    -------
    StabilityMap

    Raises
    ------
    UnknownNameError
        ``x``, ``y`` or a ``fixed`` name is not a parameter.
    UsageError
        Bad limits (order, finiteness, base point outside), x == y, an unknown line kind,
        or no stability boundary reachable along the abscissa from an unstable base point.
    """
    i, j = eq.index(x), eq.index(y)
    if i == j:
        raise UsageError(f"the map needs two different parameters, got {x} twice")
    bad = [k for k in lines if k not in LINE_KINDS]
    if bad:
        raise UsageError(f"unknown line kind {bad[0]!r}; allowed: {', '.join(LINE_KINDS)}")
    x_fixed = eq.point(fixed)
    base = x_fixed[[i, j]].copy()
    lim = _check_limits(limits, base, (x, y))
    plane = _Plane(eq, (i, j), x_fixed, lim)
    tr = _Tracer(eq, plane, tolerance=1.0, step=step, min_step=min_step, max_step=max_step, zone=zone,
                 zone_re=1.0, max_steps=max_steps, ring=ring)
    base_roots = tr.solver.solve(x_fixed)
    scale = float(np.max(np.abs(base_roots))) if base_roots.size else 1.0
    tol = float(tolerance if tolerance is not None else 4e-3 * max(scale, 1e-12))
    tr.tolerance = tol
    tr.zone_re = float(zone_re if zone_re is not None else tol / 4.0)
    if not tr.zone_re > 0:
        raise UsageError(f"zone_re must be positive, got {zone_re}")
    base_stable = tr.stable(base_roots)

    # 1. the first boundary point, along -x (then +x for an unstable base point)
    first = None
    start_sigma = None
    for sgn in ((-1.0,) if base_stable else (-1.0, 1.0)):
        length = (base[0] - lim[0]) if sgn < 0 else (lim[1] - base[0])
        if length <= 0:
            continue
        res = tr.line_search(base, base_roots, np.array([sgn, 0.0]), length, base_stable)
        if res.crossing is not None:
            first = res.crossing
            break
        if base_stable:
            # reached x_min: the trace starts on the limit line
            p_lim = res.points[-1]
            start_sigma = tr.perimeter_position(p_lim)
            limit_seg, crossing, closed = tr.walk_limits(p_lim, res.roots, start_sigma)
            tr.segments.append(limit_seg.build())
            if crossing is not None:
                first = crossing
            break
    if first is None and not base_stable:
        raise UsageError(f"the base point {x}={base[0]:g}, {y}={base[1]:g} is unstable and no stable "
                         f"point lies on the abscissa line within the limits {list(lim)}; widen the limits")
    closed = True
    p1 = None
    if first is not None:
        p1, lam1, k1 = first
        closed = tr.trace(p1, lam1, k1, start_sigma)
    boundary_solves = tr.solver.count
    region_lines: tuple[RegionLine, ...] = ()
    line_solves = 0
    if lines:
        region_lines, line_solves = _region_lines(tr, base, base_roots, p1, lines, line_count)
    return StabilityMap(
        names=(x, y), labels=(eq.label(x), eq.label(y)), limits=lim,
        fixed={n: float(v) for k, (n, v) in enumerate(zip(eq.names, x_fixed)) if k not in (i, j)},
        base_point=base, base_roots=base_roots, base_stable=base_stable,
        first_point=None if (p1 is None or start_sigma is not None) else np.array(p1),
        boundary=tuple(s for s in tr.segments if len(s.points) > 0),
        multiple_root_points=tuple(tr.multiple),
        corner_points=np.array(tr.corners).reshape(-1, 2), closed=closed, solves=boundary_solves,
        steps=tr.steps, tolerance=tol, zone=zone, max_product_error=tr.max_pe, max_sum_error=tr.max_se,
        lines=region_lines, line_solves=line_solves)


def stacked_stability_maps(eq: CharacteristicEquation, x: str, y: str, z: str, z_values: Sequence[float],
                           limits: Sequence[float], **kwargs) -> StackedStabilityMaps:
    """A three-dimensional region as 2-D maps of (x, y) at each value of ``z`` (Sec. 4.4).

    ``kwargs`` go to :func:`stability_map` (``fixed`` may set other parameters; ``z`` is
    set per map).
    """
    eq.index(z)
    if z in (x, y):
        raise UsageError(f"the third parameter must differ from {x} and {y}, got {z}")
    fixed = dict(kwargs.pop("fixed", None) or {})
    maps = []
    for value in z_values:
        fixed[z] = float(value)
        maps.append(stability_map(eq, x, y, limits, fixed=dict(fixed), **kwargs))
    return StackedStabilityMaps(name=z, values=np.array(z_values, dtype=float), maps=tuple(maps))


# -- lines inside the region (Sec. 4.3) ----------------------------------------------------

def _region_lines(tr: _Tracer, base: np.ndarray, base_roots: np.ndarray, p1, kinds: Sequence[str],
                  count: int) -> tuple[tuple[RegionLine, ...], int]:
    """Constant-lambda/damping/frequency lines through seeds on the abscissa line of the base point."""
    solves0 = tr.solver.count
    plane = tr.plane
    # the stable stretch of the abscissa line: from P1 (or x_min) to the first change on +x
    x_left = float(p1[0]) if (p1 is not None and abs(p1[1] - base[1]) < 1e-9 * tr.W[1]) else plane.lo[0]
    res = tr.line_search(base, base_roots, np.array([1.0, 0.0]), plane.hi[0] - base[0], True)
    x_right = float(res.points[-1][0]) if res.points else float(base[0])
    seeds_x = x_left + (x_right - x_left) * (np.arange(count) + 0.5) / count
    out: list[RegionLine] = []
    for sx in seeds_x:
        seed = np.array([sx, base[1]])
        lam = tr.solve(seed)
        if not tr.stable(lam):
            continue
        for k in range(lam.size):
            complex_root = _partner(lam, k) is not None
            if complex_root and lam[k].imag < 0:
                continue
            for kind in kinds:
                if (kind == "lambda") == complex_root:
                    continue
                part = "im" if kind == "frequency" else "re"
                level = float(lam[k].imag if part == "im" else lam[k].real)
                pts = _follow_level(tr, seed, lam, k, part)
                out.append(RegionLine(kind=kind, level=level, points=pts, seed=seed))
    return tuple(out), tr.solver.count - solves0


def _follow_level(tr: _Tracer, seed: np.ndarray, lam0: np.ndarray, k0: int, part: str,
                  max_points: int = 400) -> np.ndarray:
    """Points where Re (or Im) of root k stays at its seed value, both ways from the seed."""
    halves = []
    target = float(lam0[k0].imag if part == "im" else lam0[k0].real)
    for sgn in (1.0, -1.0):
        ctrl = tr.new_controller()
        p, lam, k = seed.copy(), lam0.copy(), k0
        was_complex = _partner(lam, k) is not None
        t = tr.tangents(p, lam)
        pts = [p.copy()]
        length = 0.0
        while len(pts) < max_points and length < 6.0:
            tk = (t[k].imag if part == "im" else t[k].real) * tr.W
            gn = float(np.linalg.norm(tk))
            if not np.isfinite(gn) or gn == 0.0:
                break
            val = float(lam[k].imag if part == "im" else lam[k].real)
            d = sgn * _rot_right(tk) / gn
            h = ctrl.step
            du = d * h / max(abs(d[0]), abs(d[1])) + (target - val) * tk / gn**2
            dx = du * tr.W
            dl = t @ dx
            risk = collision_risk(lam, dl)
            partner = _partner(lam, k)
            if (risk[k] and _mutual_nearest(lam, k)) or (partner is not None and risk[partner]):
                if ctrl.halve():
                    continue
                break  # the root is about to meet another: the line ends (e.g. at zero frequency)
            tau = _exit_fraction(p, dx, tr.plane.lo, tr.plane.hi)
            p_new = np.clip(p + tau * dx, tr.plane.lo, tr.plane.hi)
            lam_new = lam + tau * dl
            f_new, df_new = tr.plane.coefficients_and_gradient(p_new)
            err = error_estimates(f_new, lam_new)
            # the followed root's own first-order error, -G/G' (no solve), as on the boundary
            own = abs(_newton_step(f_new, complex(lam_new[k])))
            if ctrl.update(max(err.control_error, own)) or np.any(risk):
                lam_new = match_roots(lam_new, tr.solve(p_new))
            if (_partner(lam_new, k) is not None) != was_complex or not tr.stable(lam_new):
                # crossed the boundary or the zero-frequency line: stop at the last good point
                if not tr.stable(lam_new):
                    crit = int(np.argmax(lam_new.real))
                    a, b = float(lam[crit].real), float(lam_new[crit].real)
                    w = a / (a - b) if a != b else 0.0
                    pts.append(p + w * (p_new - p))
                break
            pts.append(p_new)
            length += float(np.linalg.norm(du)) * tau
            p, lam = p_new, lam_new
            t = tangents_from_coefficients(f_new, df_new, lam_new)
            k = _upper(lam, k) if was_complex else k
            if tau < 1.0:
                break
        # the moved roots may miss the end (a pair turned real): check the last points
        while len(pts) > 1:
            exact = tr.solve(pts[-1])
            m = int(np.argmin(np.abs(exact - lam[k])))
            same_kind = (_partner(exact, m) is not None) == was_complex
            value = float(exact[m].imag if part == "im" else exact[m].real)
            if same_kind and abs(value - target) <= 2.0 * tr.tolerance:
                break
            pts.pop()
        halves.append(np.array(pts))
    return np.concatenate([halves[1][::-1], halves[0][1:]], axis=0)
