"""Stability-region maps by boundary tracing with tangent vectors (AEDC-TR-75 Sec. 4-5).

In the plane of two design parameters (x abscissa, y ordinate; the others fixed) the
region where every root of G has a negative real part is mapped as follows.

1. First boundary point P1: x is decreased from the base point (a root locus along the
   abscissa) until a root crosses the imaginary axis; the crossing is then refined with a
   few solves (Sec. 4.2). If the limit x_min comes first, the search goes on along the
   limit lines.
2. The boundary is traced with the tangent vector of the zero-real-part root (Eq. 56-61,
   Fig. 5), clockwise about the base point, the errors of Eq. 29-30 deciding re-solving
   and the step.
3. Boundary zone (Fig. 9): a traced point is kept within half the zone of the boundary,
   else the trace resets with half the step.
4. Dual directions (Figs. 6-8): where a second root reaches the zone, the corner is
   found and the trace turns onto the other root's boundary.
5. Multiple-root points (dG/dlambda -> 0): the trace circles the point with exploratory
   solves and goes on along the stable arc's other end.
6. Where the boundary leaves the limit rectangle, the trace walks the limit lines to the
   next crossing.
7. The trace ends when it returns to P1 (within a few zone widths).

Constant-lambda, constant-damping (real part) and constant-frequency (imaginary part)
lines inside the region (Sec. 4.3) follow Re(Delta lambda_k) = 0 or Im(Delta lambda_k) = 0
from seeds along the abscissa through the base point. Three-dimensional regions are a
stack of 2-D maps at values of a third parameter (Sec. 4.4).

Plane units: steps, zone and distances are fractions of the limit rectangle's widths
(``zone=1/300`` on a 0.6-wide rectangle is 0.002 in the parameter's own units).

Modules, one mechanism each:

- :mod:`~jsblin.stability.region.maps`: the entry points :func:`stability_map` and
  :func:`stacked_stability_maps` (steps 1 and 7);
- :mod:`~jsblin.stability.region.results`: the result types;
- ``_plane``: the plane, its limit rectangle and the Chebyshev surrogate of the
  coefficients;
- ``_tracer``: the tracer, its line search and the boundary zone (steps 2-3);
- ``_corners``: root pairs, dual-direction corners and multiple-root points (steps 4-5);
- ``_limits``: the walk along the limit lines (step 6);
- ``_lines``: the lines inside the region.
"""

from jsblin.stability.region.maps import stability_map, stacked_stability_maps
from jsblin.stability.region.results import (
    LINE_KINDS,
    BoundarySegment,
    MultipleRootPoint,
    RegionLine,
    StabilityMap,
    StackedStabilityMaps,
)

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
