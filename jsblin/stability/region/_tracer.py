"""The boundary tracer (AEDC-TR-75 Sec. 4.2, Eq. 56-61, Figs. 5 and 9).

The boundary is traced with the tangent vector of the zero-real-part root: Re(Delta
lambda_k) = a_1 Delta x + a_2 Delta y = 0 (Eq. 56-61), the larger of the two components
set to the step and the other solved for (Fig. 5), in the direction that keeps the stable
region on the right (clockwise about the base point): t = (a_2, -a_1) in the plane scaled
by the limit widths. After a re-solve the step also aims back at the boundary (a_1 Delta
x + a_2 Delta y = -Re lambda_k). The errors of Eq. 29-30 decide re-solving and the step
(:class:`~jsblin.stability.movement.StepController`).

Boundary zone (Fig. 9): one Newton step on G at the moved zero root (no solve) tells
where that root really is; a point is kept when its distance to the boundary is within
half the zone and its real part within half of ``zone_re``, else the trace resets to the
last point with half the step; a kept root takes the Newton value, so the next step aims
at the boundary itself and no drift accumulates.

Where a second root reaches the zone, or two roots are about to meet, the trace turns the
corner or goes around the point (:mod:`._corners`); where it leaves the limit rectangle
it walks the limit lines to the next crossing (:mod:`._limits`). The trace ends when it
returns to P1 (within a few zone widths). The 1-D line search here also finds P1 along
the abscissa and carries the walk along each limit line.
"""

from __future__ import annotations

import math

import numpy as np

from jsblin.stability.boundary import nearest_on_segment
from jsblin.stability.movement import (
    RootSolver,
    StepController,
    collision_risk,
    error_estimates,
    march,
    match_roots,
    tangents_from_coefficients,
)
from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.stability.region._corners import (
    conjugate_index,
    dual_direction,
    explore,
    meeting_distance,
    mutual_nearest,
    root_kind,
    upper_member,
)
from jsblin.stability.region._limits import walk_limits
from jsblin.stability.region._plane import Plane, rot_right
from jsblin.stability.region.results import BoundarySegment, MultipleRootPoint

__all__ = ["LineResult", "SegmentBuilder", "Tracer", "newton_step"]

# The 1-D searches (first point, limit lines) only have to notice a crossing, which is
# then refined with exact solves; their roots may be rougher than the trace's.
_SEARCH_TOLERANCE = 10.0

# A point is kept when its first-order distance estimate is within this part of the zone:
# the estimate is first order, so the margin keeps the true distance inside the zone.
_ZONE_MARGIN = 0.5


def newton_step(f: np.ndarray, lam: complex) -> complex:
    """G/G' at ``lam`` (Horner): the first-order error of an approximate root, no solve."""
    g, dg = 0j, 0j
    for c in reversed(f.tolist()):
        dg = dg * lam + g
        g = g * lam + c
    return g / dg if dg != 0 else complex(math.inf, 0.0)


class SegmentBuilder:
    """A :class:`~jsblin.stability.region.results.BoundarySegment` built point by point."""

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
        """The segment of the points so far."""
        return BoundarySegment(crossing=self.crossing, mode=self.mode, points=np.array(self.points).reshape(-1, 2),
                               frequency_rad_s=np.array(self.freq), resolved=np.array(self.resolved),
                               product_error=np.array(self.pe), sum_error=np.array(self.se))


class LineResult:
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


class Tracer:
    """State and steps of one boundary trace (see the module docstring).

    Parameters
    ----------
    eq : CharacteristicEquation
    plane : Plane
        The map's plane (coordinates, limits, fast coefficients).
    solver : RootSolver
        Counts the solves (the map reports the total, its base point's solve included).
    tolerance : float
        Control-error tolerance, root units (1/s).
    step, min_step, max_step : float
        Initial, smallest and largest step, fractions of the limit widths.
    zone : float
        Boundary-zone half-width, fraction of the limit widths.
    zone_re : float
        Largest |Re lambda| of the zero root at a kept point, 1/s.
    max_steps : int
        Safety bound on tangent steps.
    ring : int
        Exploratory solves around a multiple-root point.

    Attributes
    ----------
    steps : int
        Tangent steps taken so far (trace and line searches).
    segments : list of BoundarySegment
        The boundary and limit stretches traced so far, in order of travel.
    multiple : list of MultipleRootPoint
    corners : list of ndarray
        Dual-direction corners.
    max_pe, max_se : float
        Largest Eq. 29 and Eq. 30 estimates met on the boundary.
    """

    def __init__(self, eq: CharacteristicEquation, plane: Plane, solver: RootSolver, *, tolerance: float,
                 step: float, min_step: float, max_step: float, zone: float, zone_re: float, max_steps: int,
                 ring: int):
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
        self.solver = solver
        self.steps = 0
        self.segments: list[BoundarySegment] = []
        self.multiple: list[MultipleRootPoint] = []
        self.corners: list[np.ndarray] = []
        self.max_pe = 0.0
        self.max_se = 0.0

    # small pieces

    def solve(self, p: np.ndarray) -> np.ndarray:
        """G's roots at plane point ``p``, counted on the solver."""
        return self.solver.solve(self.plane.full(p))

    def tangents(self, p: np.ndarray, lam: np.ndarray) -> np.ndarray:
        """Eq. 20 in the plane: d lambda_i / d(x, y), shape (n, 2)."""
        f, df = self.plane.coefficients_and_gradient(p)
        return tangents_from_coefficients(f, df, lam)

    def new_controller(self) -> StepController:
        """A fresh step controller with the trace's step bounds and tolerance."""
        return StepController(self.step0, tolerance=self.tolerance, min_step=self.min_step, max_step=self.max_step)

    def scaled_gradients(self, t: np.ndarray) -> np.ndarray:
        """d Re(lambda_i) / d(scaled x, y), shape (n, 2)."""
        return t.real * self.W

    def stable(self, lam: np.ndarray) -> bool:
        """Every root has a negative real part."""
        return bool(np.all(lam.real < 0.0))

    def segment(self, lam: np.ndarray, k: int) -> SegmentBuilder:
        """A new boundary segment for root k's crossing, named by the equation."""
        return SegmentBuilder(root_kind(lam, k), self.eq.crossing_mode(lam, k))

    def limit_segment(self) -> SegmentBuilder:
        """A new segment along the limit rectangle."""
        return SegmentBuilder("limit", None)

    def scaled_distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """Distance of two plane points, each axis divided by its limit width."""
        return float(np.linalg.norm((np.asarray(a) - np.asarray(b)) / self.W))

    # 1-D searches (first point, limit lines)

    def line_search(self, p: np.ndarray, lam: np.ndarray | None, direction: np.ndarray, length: float,
                    start_stable: bool) -> LineResult:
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

        out = LineResult()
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
        return p_a + s * seg, lam, upper_member(lam, k)

    # the trace

    def trace(self, p1: np.ndarray, lam1: np.ndarray, k1: int, start_sigma: float | None) -> bool:
        """Trace from the boundary point p1 (exact roots lam1, crossing root k1) back to it.

        ``start_sigma`` is the perimeter position where the trace started on the limit
        lines (None when it started at P1). True when the trace closed.
        """
        zone = self.zone
        close_r = 4.0 * zone
        ctrl = self.new_controller()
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
            partner = conjugate_index(lam, k)
            if not np.isfinite(gn) or gn == 0.0:
                direction = last if last is not None else np.array([0.0, 1.0])
                around = self._go_around(seg, p, lam, np.nan_to_num(t), k, direction, True, ctrl.step)
                if around is None:
                    break
                seg, p, lam, k, t, ctrl, sign, last = around
                continue
            direction = sign * rot_right(g) / gn
            h = ctrl.step
            du = direction * h / max(abs(direction[0]), abs(direction[1])) - lam[k].real * g / gn**2
            dx = du * self.W
            dl = t @ dx
            risk = collision_risk(lam, dl)
            # root k at risk only from its own neighbour (a pair meeting elsewhere moves fast
            # without concerning the boundary)
            crit = (risk[k] and mutual_nearest(lam, k)) or (partner is not None and risk[partner])
            if not no_explore and (crit or meeting_distance(lam, t, k, direction * self.W) < 1.5 * h):
                # a multiple root ahead: come closer in small steps, then go around it
                if h > 8.0 * zone and ctrl.halve():
                    continue
                around = self._go_around(seg, p, lam, t, k, direction, True, ctrl.step)
                if around is not None:
                    seg, p, lam, k, t, ctrl, sign, last = around
                    continue
                no_explore = True  # no way around found here: step on and look again later
            # cut the step at the limit rectangle
            tau = self.plane.exit_fraction(p, dx)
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
            delta = newton_step(f_new, complex(lam_new[k]))
            corrected = complex(lam_new[k]) - delta
            off = max(abs(corrected.real) / gn, abs(corrected.real) * zone / self.zone_re)
            force = bool(np.any(risk)) or not math.isfinite(off)
            if off > _ZONE_MARGIN * zone:
                if ctrl.halve():
                    continue
                force = True
            elif math.isfinite(off):
                lam_new[k] = corrected
                if partner is not None:
                    lam_new[partner] = corrected.conjugate()
            excessive = ctrl.update(err.control_error)
            resolved = excessive or force
            if resolved:
                lam_new = match_roots(lam_new, self.solve(p_new))
                re_k = abs(lam_new[k].real)
                lost = max(re_k / gn, re_k * zone / self.zone_re) > _ZONE_MARGIN * zone \
                    or root_kind(lam_new, k) != root_kind(lam, k)
                if lost and ctrl.halve():
                    continue  # lost contact with the boundary zone: back to P_i, smaller step
            t_new = tangents_from_coefficients(f_new, df_new, lam_new)
            g_new = t_new[k].real * self.W
            if not np.isfinite(g_new).all() or float(g_new @ g) < 0.0:
                # the zero root's gradient turned over: the step passed a multiple root
                if h > 8.0 * zone and ctrl.halve():
                    continue
                around = self._go_around(seg, p, lam, t, k, direction, True, ctrl.step)
                if around is None:
                    break
                seg, p, lam, k, t, ctrl, sign, last = around
                continue
            self.max_pe = max(self.max_pe, err.product_error)
            self.max_se = max(self.max_se, err.sum_error)
            # another root reaching the zone: a dual-direction corner
            if excluded is not None and self._zone_distance(lam_new, t_new, excluded) < -2.0 * zone:
                excluded = None  # the root left at the last corner is clear of the zone now
            j = self._entering(lam_new, t_new, k, partner, excluded)
            if j is not None:
                out = dual_direction(self, p, lam, t, k, j, direction, ctrl.step)
                if out is None:
                    around = self._go_around(seg, p, lam, t, k, direction, False, ctrl.step)
                    if around is not None:
                        seg, p, lam, k, t, ctrl, sign, last = around
                        continue
                    j = None  # neither resolves a corner here: take the step as it is
            if j is not None:
                corner, roots_c, k_new, sign_new = out
                seg.trim_beyond(corner, direction, self.W)
                seg.add(corner, abs(roots_c[k].imag), True)
                if k_new != k:
                    excluded = upper_member(roots_c, k)  # at zero here by construction, not a new corner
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
            if armed and nearest_on_segment(p1 / self.W, p / self.W, p_new / self.W)[0] < close_r:
                seg.points[-1] = np.array(p1, dtype=float)
                self.segments.append(seg.build())
                return True
            p, lam, t, last = p_new, lam_new, t_new, direction
            if hit:
                self.segments.append(seg.build())
                limit_seg, crossing, closed = walk_limits(self, p, lam, start_sigma)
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
                ctrl = self.new_controller()
        self.segments.append(seg.build())
        return False

    def _go_around(self, seg: SegmentBuilder, p: np.ndarray, lam: np.ndarray, t: np.ndarray, k: int,
                   direction: np.ndarray, multiple: bool, step: float) -> tuple | None:
        """Go around the point ahead of ``p`` (:func:`~._corners.explore`) and start anew beyond it.

        ``seg`` ends at the vertex and a new segment runs from the vertex through the exit
        point. Returns the state the trace goes on from: (segment, exit point, its exact
        roots, the crossing root, its tangents, a fresh step controller, travel sign 1,
        no last direction); None when no way around is found (``seg`` is then untouched).
        """
        out = explore(self, p, lam, t, k, direction, multiple, step)
        if out is None:
            return None
        vertex, point, roots, k1 = out
        seg.trim_beyond(vertex, direction, self.W)
        seg.add(vertex, 0.0, True)
        self.segments.append(seg.build())
        new = self.segment(roots, k1)
        new.add(vertex, 0.0, True)
        new.add(point, abs(roots[k1].imag), True)
        return new, point, roots, k1, self.tangents(point, roots), self.new_controller(), 1.0, None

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
