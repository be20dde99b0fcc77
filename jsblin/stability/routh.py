"""Exact stability regions from the Routh-Hurwitz conditions, to verify traced maps.

A real polynomial a_n lambda^n + ... + a_0 with a_n > 0 has every root in Re < 0 exactly
when the leading principal minors Delta_1 .. Delta_n of its Hurwitz matrix are all
positive. No root is solved: the conditions are evaluated on whole grids at once from the
coefficient functions. The boundary of the stable region lies where a_0 = 0 (a real root
at zero) or Delta_(n-1) = 0 (a complex pair on the imaginary axis); exact boundary points
are found by bisecting the stability indicator along the grid lines where it changes.

:func:`verify_stability_map` puts a traced :class:`~jsblin.stability.region.StabilityMap`
beside this exact answer: the distance of every traced point to the exact boundary, the
largest stretch of exact boundary the trace misses (the coverage gap), and the solves a
brute-force eigenvalue grid of the trace's accuracy would need.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from jsblin.errors import UsageError
from jsblin.stability.polynomial import CharacteristicEquation

__all__ = [
    "hurwitz_minors",
    "routh_hurwitz_stable",
    "RouthGrid",
    "ExactBoundary",
    "MapVerification",
    "routh_hurwitz_grid",
    "exact_boundary",
    "distances_to_polylines",
    "verify_stability_map",
    "brute_force_grid_solves",
]


def hurwitz_minors(coefficients: np.ndarray) -> np.ndarray:
    """Leading principal minors Delta_1 .. Delta_n of the Hurwitz matrix.

    Parameters
    ----------
    coefficients : ndarray, shape (..., n + 1)
        F_0 .. F_n ascending; normalized inside so that the leading one is positive.

    Returns
    -------
    ndarray, shape (..., n)
    """
    f = np.asarray(coefficients, dtype=float)
    f = f * np.sign(np.where(f[..., -1:] == 0, 1.0, f[..., -1:]))
    n = f.shape[-1] - 1
    batch = f.shape[:-1]
    h = np.zeros(batch + (n, n))
    for i in range(n):
        for j in range(n):
            k = n - 1 - 2 * j + i  # H[i, j] = a_(n-1-2j+i), zero outside 0..n
            if 0 <= k <= n:
                h[..., i, j] = f[..., k]
    return np.stack([np.linalg.det(h[..., :m, :m]) for m in range(1, n + 1)], axis=-1)


def routh_hurwitz_stable(coefficients: np.ndarray) -> np.ndarray:
    """True where every root has a negative real part (all Hurwitz minors > 0, F_n != 0)."""
    f = np.asarray(coefficients, dtype=float)
    return (f[..., -1] != 0) & np.all(hurwitz_minors(f) > 0.0, axis=-1)


def _boundary_functions(coefficients: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """a_0 / a_n (zero for a real root at 0) and Delta_(n-1) (zero for a pair at +-j omega)."""
    f = np.asarray(coefficients, dtype=float)
    minors = hurwitz_minors(f)
    a0 = f[..., 0] / f[..., -1]
    dn1 = minors[..., -2] if minors.shape[-1] >= 2 else np.ones_like(a0)
    return a0, dn1


@dataclass(frozen=True, eq=False)
class RouthGrid:
    """The stability indicator on a grid of the (x, y) plane.

    Attributes
    ----------
    names : (str, str)
    x, y : ndarray
        Grid coordinates (1-D).
    stable : ndarray of bool, shape (len(y), len(x))
        ``stable[j, i]`` at (x[i], y[j]).
    evaluations : int
        Coefficient evaluations used (no root was solved).
    """

    names: tuple[str, str]
    x: np.ndarray
    y: np.ndarray
    stable: np.ndarray
    evaluations: int


@dataclass(frozen=True, eq=False)
class ExactBoundary:
    """Exact boundary points of the stable region, on the grid lines.

    Attributes
    ----------
    points : ndarray, shape (m, 2)
    kinds : ndarray of str, shape (m,)
        ``"real"`` (a_0 changes sign), ``"complex"`` (Delta_(n-1) does) or ``"other"``.
    evaluations : int
        Coefficient evaluations used.
    """

    points: np.ndarray
    kinds: np.ndarray
    evaluations: int


@dataclass(frozen=True, eq=False)
class MapVerification:
    """A traced map beside the Routh-Hurwitz answer.

    Attributes
    ----------
    grid : RouthGrid
        The exact stable region on a grid (for drawing).
    exact : ExactBoundary
        Exact boundary points inside the limits.
    distances : ndarray, shape (k,)
        Distance of each traced boundary point (limit stretches excluded) to the exact
        boundary, in the parameters' units.
    max_distance : float
        The largest of them.
    coverage_gap : float
        The largest distance from an exact boundary point to the traced boundary: no
        stretch of exact boundary lies farther than this from the trace.
    max_scaled_distance, scaled_coverage_gap : float
        The same with each axis divided by its limit width (fractions of the rectangle,
        the units of the trace's zone), for planes whose axes differ in scale.
    kind_mismatches : int
        Traced points whose segment's crossing kind differs from the exact crossing
        nearest them.
    spacing : float
        Grid spacing of the exact boundary search (parameter units, both axes scaled by
        the limit widths: spacing / width is the same fraction on both).
    trace_solves : int
        Solves the traced map took.
    brute_force_solves : int
        Solves a brute-force eigenvalue grid needs to place the boundary as closely as
        the trace's zone (grid spacing twice the zone).
    evaluations : int
        Coefficient evaluations of the exact method (it solves nothing).
    """

    grid: RouthGrid
    exact: ExactBoundary
    distances: np.ndarray
    max_distance: float
    coverage_gap: float
    max_scaled_distance: float
    scaled_coverage_gap: float
    kind_mismatches: int
    spacing: float
    trace_solves: int
    brute_force_solves: int
    evaluations: int

    def to_dict(self) -> dict:
        """JSON-ready dict: the ``verification`` of ``stability_map.json`` (fractions of the
        limit widths; no grid or point arrays)."""
        from jsblin.stability._json import num

        return {
            "method": "Routh-Hurwitz minors on a grid of the limits, boundary bisected along the grid lines "
                      "(no root solved); distances of the traced points to that exact boundary",
            "max_distance": num(self.max_distance),
            "coverage_gap": num(self.coverage_gap),
            "max_distance_fraction_of_limits": num(self.max_scaled_distance),
            "coverage_gap_fraction_of_limits": num(self.scaled_coverage_gap),
            "kind_mismatches": int(self.kind_mismatches),
            "grid_spacing_fraction": float(self.spacing),
            "exact_boundary_points": int(self.exact.points.shape[0]),
            "solves": {"trace": int(self.trace_solves), "routh_hurwitz": 0,
                       "eigenvalue_grid_same_accuracy": int(self.brute_force_solves)},
            "routh_hurwitz_coefficient_evaluations": int(self.evaluations),
        }


class _PlaneEval:
    """Vectorized coefficients in the (x, y) plane and an evaluation counter."""

    def __init__(self, eq: CharacteristicEquation, x: str, y: str, fixed: Mapping[str, float] | None):
        self.eq = eq
        self.ij = (eq.index(x), eq.index(y))
        self.x_fixed = eq.point(fixed)
        self.count = 0

    def coefficients(self, pts: np.ndarray) -> np.ndarray:
        pts = np.asarray(pts, dtype=float)
        full = np.broadcast_to(self.x_fixed, pts.shape[:-1] + self.x_fixed.shape).copy()
        full[..., self.ij[0]] = pts[..., 0]
        full[..., self.ij[1]] = pts[..., 1]
        self.count += int(np.prod(pts.shape[:-1]))
        return self.eq.coefficients(full)

    def stable(self, pts: np.ndarray) -> np.ndarray:
        return routh_hurwitz_stable(self.coefficients(pts))


def _grid_axes(limits: Sequence[float], spacing_fraction: float) -> tuple[np.ndarray, np.ndarray]:
    n = int(math.ceil(1.0 / spacing_fraction)) + 1
    return np.linspace(limits[0], limits[1], n), np.linspace(limits[2], limits[3], n)


def routh_hurwitz_grid(eq: CharacteristicEquation, x: str, y: str, limits: Sequence[float], *,
                       spacing: float = 1.0 / 300.0, fixed: Mapping[str, float] | None = None) -> RouthGrid:
    """The Routh-Hurwitz stability indicator on a grid over ``limits``.

    Parameters
    ----------
    spacing : float
        Grid spacing as a fraction of each limit width.
    """
    ev = _PlaneEval(eq, x, y, fixed)
    gx, gy = _grid_axes(limits, spacing)
    pts = np.stack(np.meshgrid(gx, gy, indexing="xy"), axis=-1)
    return RouthGrid(names=(x, y), x=gx, y=gy, stable=ev.stable(pts), evaluations=ev.count)


def _bisect(ev: _PlaneEval, a: np.ndarray, b: np.ndarray, sa: np.ndarray, iterations: int = 48
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bisect the stability change on the segments a -> b (sa: stability at a)."""
    lo, hi = a.copy(), b.copy()
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        sm = ev.stable(mid)
        same = sm == sa
        lo = np.where(same[:, None], mid, lo)
        hi = np.where(same[:, None], hi, mid)
    return 0.5 * (lo + hi), lo, hi


def exact_boundary(eq: CharacteristicEquation, x: str, y: str, limits: Sequence[float], *,
                   spacing: float = 1.0 / 300.0, fixed: Mapping[str, float] | None = None,
                   grid: RouthGrid | None = None) -> ExactBoundary:
    """Exact boundary points where the grid lines cross the stable region's boundary.

    Parameters
    ----------
    spacing : float
        Grid-line spacing, fraction of each limit width (ignored when ``grid`` is given).
    grid : RouthGrid, optional
        A grid already evaluated over the same limits.
    """
    ev = _PlaneEval(eq, x, y, fixed)
    if grid is None:
        grid = routh_hurwitz_grid(eq, x, y, limits, spacing=spacing, fixed=fixed)
    gx, gy, st = grid.x, grid.y, grid.stable
    a_list, b_list, s_list = [], [], []
    jj, ii = np.nonzero(st[:, 1:] != st[:, :-1])  # along x
    a_list.append(np.stack([gx[ii], gy[jj]], axis=-1))
    b_list.append(np.stack([gx[ii + 1], gy[jj]], axis=-1))
    s_list.append(st[jj, ii])
    jj, ii = np.nonzero(st[1:, :] != st[:-1, :])  # along y
    a_list.append(np.stack([gx[ii], gy[jj]], axis=-1))
    b_list.append(np.stack([gx[ii], gy[jj + 1]], axis=-1))
    s_list.append(st[jj, ii])
    a, b, sa = np.concatenate(a_list), np.concatenate(b_list), np.concatenate(s_list)
    if a.size == 0:
        return ExactBoundary(points=np.zeros((0, 2)), kinds=np.zeros(0, dtype="<U7"), evaluations=ev.count)
    pts, lo, hi = _bisect(ev, a, b, sa)
    # the kind: which boundary function changes sign across the bracket (probed 1e-4 of
    # the spacing either side, where it is resolved)
    step = (b - a) * 1e-4
    a0_l, d_l = _boundary_functions(ev.coefficients(pts - step))
    a0_h, d_h = _boundary_functions(ev.coefficients(pts + step))
    kinds = np.where(np.sign(a0_l) != np.sign(a0_h), "real",
                     np.where(np.sign(d_l) != np.sign(d_h), "complex", "other"))
    return ExactBoundary(points=pts, kinds=kinds.astype("<U7"), evaluations=ev.count + grid.evaluations)


def distances_to_polylines(points: np.ndarray, polylines: Sequence[np.ndarray]) -> np.ndarray:
    """Euclidean distance from each point to the nearest segment of any polyline."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    best = np.full(pts.shape[0], np.inf)
    for line in polylines:
        line = np.asarray(line, dtype=float).reshape(-1, 2)
        if line.shape[0] == 1:
            best = np.minimum(best, np.linalg.norm(pts - line[0], axis=1))
            continue
        a, b = line[:-1], line[1:]
        ab = b - a
        den = np.einsum("ij,ij->i", ab, ab)
        den = np.where(den == 0, 1.0, den)
        w = np.clip(np.einsum("pij,ij->pi", pts[:, None, :] - a[None], ab) / den, 0.0, 1.0)
        foot = a[None] + w[..., None] * ab[None]
        best = np.minimum(best, np.min(np.linalg.norm(pts[:, None, :] - foot, axis=-1), axis=1))
    return best


def _projected_distances(ev: _PlaneEval, pts: np.ndarray, width: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance to the exact boundary by Newton projection onto a_0 = 0 and Delta_(n-1) = 0.

    A projection counts only where the stability indicator changes within 1e-6 of the
    limit widths around its foot (a point on the stable region's boundary, not on a part
    of the zero set inside the unstable region). Returns the distances in parameter
    units and in fractions of the limit widths.
    """
    best = np.full(pts.shape[0], np.inf)
    best_scaled = np.full(pts.shape[0], np.inf)
    h = 1e-7 * width
    for which in (0, 1):
        q = pts.copy()
        for _ in range(6):
            f = _boundary_functions(ev.coefficients(q))[which]
            fx = _boundary_functions(ev.coefficients(q + [h[0], 0.0]))[which]
            fy = _boundary_functions(ev.coefficients(q + [0.0, h[1]]))[which]
            g = np.stack([(fx - f) / h[0], (fy - f) / h[1]], axis=-1)
            gg = np.einsum("ij,ij->i", g, g)
            ok = gg > 0
            q = np.where(ok[:, None], q - (f / np.where(ok, gg, 1.0))[:, None] * g, q)
        angles = np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False)
        ring = q[:, None, :] + 1e-6 * width * np.stack([np.cos(angles), np.sin(angles)], axis=-1)[None]
        st = ev.stable(ring)
        on_boundary = np.any(st, axis=1) & np.any(~st, axis=1)
        d = np.linalg.norm(q - pts, axis=1)
        d_scaled = np.linalg.norm((q - pts) / width, axis=1)
        best = np.where(on_boundary, np.minimum(best, d), best)
        best_scaled = np.where(on_boundary, np.minimum(best_scaled, d_scaled), best_scaled)
    return best, best_scaled


def brute_force_grid_solves(limits: Sequence[float], accuracy: float) -> int:
    """Nodes (= solves) of an eigenvalue grid that places the boundary within ``accuracy``.

    The boundary between two grid nodes of different stability is known to half the
    spacing, so the spacing is twice the accuracy (fractions of the limit widths).
    """
    if not accuracy > 0:
        raise UsageError(f"accuracy must be positive, got {accuracy}")
    n = int(math.ceil(1.0 / (2.0 * accuracy))) + 1
    return n * n


def verify_stability_map(eq: CharacteristicEquation, smap, *, spacing: float | None = None) -> MapVerification:
    """Compare a traced map with the exact Routh-Hurwitz region.

    Parameters
    ----------
    eq : CharacteristicEquation
        The equation the map was traced for.
    smap : StabilityMap
    spacing : float, optional
        Exact-boundary grid spacing, fraction of the limit widths (default: the map's
        zone, i.e. 1/300).

    Returns
    -------
    MapVerification
    """
    x, y = smap.names
    spacing = float(spacing if spacing is not None else smap.zone)
    ev = _PlaneEval(eq, x, y, smap.fixed)
    grid = routh_hurwitz_grid(eq, x, y, smap.limits, spacing=spacing, fixed=smap.fixed)
    exact = exact_boundary(eq, x, y, smap.limits, fixed=smap.fixed, grid=grid)
    traced = [s for s in smap.boundary if s.crossing != "limit"]
    polylines = [s.points for s in traced]
    pts = np.concatenate(polylines) if polylines else np.zeros((0, 2))
    kinds = np.concatenate([[s.crossing] * len(s.points) for s in traced]) if traced else np.zeros(0)
    width = np.array([smap.limits[1] - smap.limits[0], smap.limits[3] - smap.limits[2]])
    mismatches = 0
    scaled = np.full(pts.shape[0], np.inf)
    if pts.size and exact.points.size:
        diff = pts[:, None, :] - exact.points[None]
        pair = np.linalg.norm(diff, axis=-1)
        nearest = np.argmin(pair, axis=1)
        d_sample = pair[np.arange(pts.shape[0]), nearest]
        d_proj, d_proj_scaled = _projected_distances(ev, pts, width)
        distances = np.minimum(d_sample, d_proj)
        scaled = np.minimum(np.min(np.linalg.norm(diff / width, axis=-1), axis=1), d_proj_scaled)
        # a traced point's kind against the exact crossing nearest it, away from corners
        far_from_corner = d_sample < 2.0 * spacing * float(np.max(width))
        ek = exact.kinds[nearest]
        mismatches = int(np.sum(far_from_corner & (ek != "other") & (ek != kinds)
                                & _not_near_kind_change(exact, nearest, spacing * float(np.max(width)))))
    else:
        distances = np.full(pts.shape[0], np.inf)
    if exact.points.size and polylines:
        gap = float(np.max(distances_to_polylines(exact.points, polylines)))
        gap_scaled = float(np.max(distances_to_polylines(exact.points / width, [q / width for q in polylines])))
    else:
        gap = gap_scaled = 0.0 if not exact.points.size else math.inf
    return MapVerification(
        grid=grid, exact=exact, distances=distances,
        max_distance=float(np.max(distances)) if distances.size else 0.0,
        coverage_gap=gap, max_scaled_distance=float(np.max(scaled)) if scaled.size else 0.0,
        scaled_coverage_gap=gap_scaled, kind_mismatches=mismatches, spacing=spacing, trace_solves=smap.solves,
        brute_force_solves=brute_force_grid_solves(smap.limits, smap.zone),
        evaluations=ev.count + exact.evaluations)


def _not_near_kind_change(exact: ExactBoundary, nearest: np.ndarray, radius: float) -> np.ndarray:
    """False for exact points within ``radius`` of an exact point of another kind (a corner)."""
    pts, kinds = exact.points, exact.kinds
    out = np.ones(nearest.size, dtype=bool)
    for m, idx in enumerate(nearest):
        d = np.linalg.norm(pts - pts[idx], axis=1)
        close = d < 3.0 * radius
        out[m] = bool(np.all(kinds[close] == kinds[idx]))
    return out
