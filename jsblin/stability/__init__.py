"""Root movement, the modified root locus and stability-region maps (AEDC-TR-75, Taylor 1975).

Pure mathematics on a parameterized characteristic equation G(lambda; X) = sum F_i(X)
lambda^i (:class:`CharacteristicEquation`): explicit coefficient functions, a matrix
affine in the parameters (a linear model with derivative increments), or any matrix
function. Nothing here imports jsbsim or matplotlib.

- :mod:`~jsblin.stability.polynomial`: the equation, its coefficients and derivatives.
- :mod:`~jsblin.stability.movement`: Eq. 20-21 tangents, Eq. 29-30 errors, step rule,
  multiple roots.
- :mod:`~jsblin.stability.locus`: the modified root locus (Sec. 3).
- :mod:`~jsblin.stability.region`: boundary tracing, lines inside, stacked maps (Sec. 4-5).
- :mod:`~jsblin.stability.routh`: exact Routh-Hurwitz regions and map verification.
- :mod:`~jsblin.stability.boundary`: points spread along a traced boundary and the base
  point's margin to it.
- :mod:`~jsblin.stability.lateral`: the lateral equation of Sec. 5 / Appendix A, the
  derivatives' names and dA/dC, and the affine lateral problem of a linearized aircraft.
"""

from jsblin.stability.lateral import (
    LATERAL_BODY_STATE_UNITS,
    LATERAL_BODY_STATES,
    LATERAL_CROSSING_MODES,
    LATERAL_DERIVATIVES,
    LATERAL_STATES,
    LateralAircraft,
    LateralProblem,
    lateral_aircraft_names,
    lateral_equation,
    lateral_matrix,
    lateral_problem,
    lateral_sensitivities,
    load_lateral_aircraft,
)
from jsblin.stability.locus import Crossing, LocusBranch, RootLocus, locus_zeros, root_locus
from jsblin.stability.movement import (
    ErrorEstimate,
    MultipleRoot,
    RootMovement,
    StepController,
    collision_risk,
    error_estimates,
    march,
    match_roots,
    tangent_matrix,
    tangents_from_coefficients,
)
from jsblin.stability.polynomial import (
    CharacteristicEquation,
    characteristic_coefficients,
    dg_dlambda,
    dg_dx,
    g_values,
)
from jsblin.stability.region import (
    LINE_KINDS,
    BoundarySegment,
    MultipleRootPoint,
    RegionLine,
    StabilityMap,
    StackedStabilityMaps,
    stability_map,
    stacked_stability_maps,
)
from jsblin.stability.routh import (
    ExactBoundary,
    MapVerification,
    RouthGrid,
    brute_force_grid_solves,
    distances_to_polylines,
    exact_boundary,
    hurwitz_minors,
    routh_hurwitz_grid,
    routh_hurwitz_stable,
    verify_stability_map,
)

__all__ = [
    "BoundarySegment",
    "CharacteristicEquation",
    "Crossing",
    "ErrorEstimate",
    "ExactBoundary",
    "LATERAL_BODY_STATES",
    "LATERAL_BODY_STATE_UNITS",
    "LATERAL_CROSSING_MODES",
    "LATERAL_DERIVATIVES",
    "LATERAL_STATES",
    "LINE_KINDS",
    "LateralAircraft",
    "LateralProblem",
    "LocusBranch",
    "MapVerification",
    "MultipleRoot",
    "MultipleRootPoint",
    "RegionLine",
    "RootLocus",
    "RootMovement",
    "RouthGrid",
    "StabilityMap",
    "StackedStabilityMaps",
    "StepController",
    "brute_force_grid_solves",
    "characteristic_coefficients",
    "collision_risk",
    "dg_dlambda",
    "dg_dx",
    "distances_to_polylines",
    "error_estimates",
    "exact_boundary",
    "g_values",
    "hurwitz_minors",
    "lateral_aircraft_names",
    "lateral_equation",
    "lateral_matrix",
    "lateral_problem",
    "lateral_sensitivities",
    "load_lateral_aircraft",
    "locus_zeros",
    "march",
    "match_roots",
    "root_locus",
    "routh_hurwitz_grid",
    "routh_hurwitz_stable",
    "stability_map",
    "stacked_stability_maps",
    "tangent_matrix",
    "tangents_from_coefficients",
    "verify_stability_map",
]
