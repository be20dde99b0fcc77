"""Stability-region maps: the public entry points (AEDC-TR-75 Sec. 4-5).

:func:`stability_map` finds the first boundary point P1 (along -x from the base point,
then +x for an unstable base; the limit lines when x_min comes first), traces the
boundary from there (:class:`~._tracer.Tracer`) and, when asked, the lines inside the
region (:mod:`._lines`). :func:`stacked_stability_maps` maps a three-dimensional region
as 2-D maps at values of a third parameter (Sec. 4.4).
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

from jsblin._args import check_has, check_int, check_real, check_reals
from jsblin.errors import UsageError
from jsblin.stability.movement import RootSolver
from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.stability.region._limits import perimeter_position, walk_limits
from jsblin.stability.region._lines import region_lines
from jsblin.stability.region._plane import Plane
from jsblin.stability.region._tracer import Tracer
from jsblin.stability.region.results import LINE_KINDS, RegionLine, StabilityMap, StackedStabilityMaps

__all__ = ["stability_map", "stacked_stability_maps"]


def _check_limits(limits: Sequence[float], base: np.ndarray, names: tuple[str, str]) -> tuple[float, float, float, float]:
    """The limits as four floats, or a UsageError naming what is wrong with them."""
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
    check_has(eq, "eq", "a CharacteristicEquation (jsblin.stability)", ("index", "point"))
    for name, value in (("x", x), ("y", y)):
        if not isinstance(value, str):
            raise TypeError(f"{name} must be a parameter name (str), got {type(value).__name__} {value!r}")
    check_reals(limits, "limits", length=4)
    check_real(tolerance, "tolerance", lo=0.0, open_lo=True, unit="1/s", none=True)
    check_real(zone_re, "zone_re", lo=0.0, open_lo=True, unit="1/s", none=True)
    for name, value in (("step", step), ("min_step", min_step), ("max_step", max_step), ("zone", zone)):
        check_real(value, name, lo=0.0, hi=1.0, open_lo=True)
    if isinstance(lines, str) or not all(isinstance(k, str) for k in lines):
        raise TypeError(f"lines must be a sequence of line kinds (str), got {lines!r}")
    for name, value in (("line_count", line_count), ("ring", ring), ("max_steps", max_steps)):
        check_int(value, name, lo=1)
    i, j = eq.index(x), eq.index(y)
    if i == j:
        raise UsageError(f"the map needs two different parameters, got {x} twice")
    bad = [k for k in lines if k not in LINE_KINDS]
    if bad:
        raise UsageError(f"unknown line kind {bad[0]!r}; allowed: {', '.join(LINE_KINDS)}")
    x_fixed = eq.point(fixed)
    base = x_fixed[[i, j]].copy()
    lim = _check_limits(limits, base, (x, y))
    plane = Plane(eq, (i, j), x_fixed, lim)
    solver = RootSolver(eq)
    base_roots = solver.solve(x_fixed)
    # before the tracer is built: the default tolerances scale with the base roots
    scale = float(np.max(np.abs(base_roots))) if base_roots.size else 1.0
    tol = float(tolerance if tolerance is not None else 4e-3 * max(scale, 1e-12))
    zone_re_value = float(zone_re if zone_re is not None else tol / 4.0)
    if not zone_re_value > 0:
        raise UsageError(f"zone_re must be positive, got {zone_re}")
    tr = Tracer(eq, plane, solver, tolerance=tol, step=step, min_step=min_step, max_step=max_step, zone=zone,
                zone_re=zone_re_value, max_steps=max_steps, ring=ring)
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
            start_sigma = perimeter_position(plane, p_lim)
            limit_seg, crossing, closed = walk_limits(tr, p_lim, res.roots, start_sigma)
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
    inside_lines: tuple[RegionLine, ...] = ()
    line_solves = 0
    if lines:
        inside_lines, line_solves = region_lines(tr, base, base_roots, p1, lines, line_count)
    return StabilityMap(
        names=(x, y), labels=(eq.label(x), eq.label(y)), limits=lim,
        fixed={n: float(v) for k, (n, v) in enumerate(zip(eq.names, x_fixed)) if k not in (i, j)},
        base_point=base, base_roots=base_roots, base_stable=base_stable,
        first_point=None if (p1 is None or start_sigma is not None) else np.array(p1),
        boundary=tuple(s for s in tr.segments if len(s.points) > 0),
        multiple_root_points=tuple(tr.multiple),
        corner_points=np.array(tr.corners).reshape(-1, 2), closed=closed, solves=boundary_solves,
        steps=tr.steps, tolerance=tol, zone=zone, max_product_error=tr.max_pe, max_sum_error=tr.max_se,
        lines=inside_lines, line_solves=line_solves)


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
