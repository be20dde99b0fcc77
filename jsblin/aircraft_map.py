"""Stability maps and root loci of an aircraft in its lateral derivatives, end to end.

``jsblin stability-map`` and ``jsblin root-locus`` as library calls. For a lateral
data set (a jsblin folder of ``kind = "lateral-derivatives"``, AEDC-TR-75's twin-jet
fighter): :func:`dataset_stability_map` and :func:`dataset_root_locus` trace the map or
the locus of its characteristic equation. For a JSBSim aircraft,
``jsblin stability-map AIRCRAFT CONDITION-FLAGS`` is
:func:`aircraft_stability_map`: trim, linearize, measure the lateral derivatives
(:mod:`jsblin.derivatives`), trace the map on the affine lateral model
(:mod:`jsblin.stability`), check it against the exact Routh-Hurwitz region, and re-fly
boundary points in the patched nonlinear model. The result
(:class:`AircraftStabilityMap`) holds every stage, and its ``to_dict`` is the command's
``stability_map.json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

from jsblin.derivatives import (
    BoundaryVerification,
    LateralDerivatives,
    measure_lateral_derivatives,
    verify_boundary_points,
)
from jsblin.errors import UsageError
from jsblin.stability import LINE_KINDS
from jsblin.stability.boundary import BaseMargin, base_point_margin
from jsblin.stability.lateral import LATERAL_DERIVATIVES, LateralProblem

__all__ = ["AircraftStabilityMap", "aircraft_stability_map", "default_limits", "DEFAULT_HALF_WIDTH",
           "DataSetStabilityMap", "dataset_stability_map", "DataSetRootLocus", "dataset_root_locus",
           "dataset_default_limits"]


#: Half-width of the default limits about the base point, per rad: wide enough to hold
#: both boundaries of a conventional aircraft's Cnb-Clb plane and the origin (AEDC-TR-75
#: Fig. 11 spans +-0.3).
DEFAULT_HALF_WIDTH = 0.4



def default_limits(base: Sequence[float]) -> tuple[float, float, float, float]:
    """Limits (x_min, x_max, y_min, y_max): the base point +-0.4 per rad, widened to multiples of 0.05."""
    h, grid = DEFAULT_HALF_WIDTH, 0.05
    lo = [math.floor(round((b - h) / grid, 9)) * grid for b in base]
    hi = [math.ceil(round((b + h) / grid, 9)) * grid for b in base]
    return (round(lo[0], 10), round(hi[0], 10), round(lo[1], 10), round(hi[1], 10))


@dataclass(frozen=True, eq=False)
class AircraftStabilityMap:
    """A JSBSim aircraft's stability map in two lateral derivatives, and its checks.

    Attributes
    ----------
    aircraft, fcs : str
        The session's aircraft and FCS setting.
    runtime_root : str
        The patched runtime copy the map was flown in.
    runtime_patch : dict
        What the runtime copy patches (:class:`jsblin.aircraft.RuntimeModel`).
    trim : jsblin.trim.TrimPoint
    model : jsblin.linear.LinearModel
        The 9-state body-axis linear model at the trim.
    derivatives : LateralDerivatives
        The measured derivatives: the map's base point.
    problem : LateralProblem
        The affine lateral model the map is traced on.
    base_modes : jsblin.modes.ModeTable
        Modes of the lateral block at the base point.
    map : jsblin.stability.region.StabilityMap
    exact : jsblin.stability.routh.MapVerification
        The traced points against the exact Routh-Hurwitz boundary of the same model.
    margin : BaseMargin
    verification : BoundaryVerification or None
        Boundary points re-flown in the patched nonlinear model (None with ``verify=0``).
    """

    aircraft: str
    fcs: str
    runtime_root: str
    runtime_patch: dict
    trim: object
    model: object
    derivatives: LateralDerivatives
    problem: LateralProblem
    base_modes: object
    map: object
    exact: object
    margin: BaseMargin
    verification: BoundaryVerification | None

    def to_dict(self) -> dict:
        """The ``stability_map.json`` document of ``jsblin stability-map`` for a JSBSim aircraft.

        The traced map as for any equation (``boundary`` polylines with the crossing mode
        of each, the base point, the limits, ``solves``, lines, error estimates), plus
        the aircraft, condition, trim, the measured derivatives, the lateral model, the
        base point's margin, the exact Routh-Hurwitz comparison (``exact_check``) and
        ``verification``: one entry per re-flown boundary point with its ``max_real_part``.
        """
        smap, problem, exact, ver = self.map, self.problem, self.exact, self.verification
        doc = {"aircraft": self.aircraft, "fcs": self.fcs, "condition": self.model.condition}
        doc.update(smap.to_dict())
        doc["base_modes"] = [{"name": m.name, "eigenvalues": [[z.real, z.imag] for z in m.eigenvalues],
                              "damping_ratio": m.damping_ratio, "natural_frequency_rad_s": m.natural_frequency_rad_s,
                              "time_constant_s": m.time_constant_s} for m in self.base_modes.modes]
        doc["derivatives"] = self.derivatives.to_dict()
        doc["lateral_model"] = {"states": list(problem.states), "state_units": list(problem.state_units),
                                "A": problem.A.tolist(),
                                "sensitivities": {n: problem.sensitivities[n].tolist() for n in smap.names},
                                "coupling": problem.coupling,
                                "note": "A(X) = A + sum (X - X0) dA/dX over the map's two derivatives, X0 the "
                                        "measured derivatives; the v, p, r, phi block of the 9-state body-axis "
                                        "model"}
        doc["base_margin"] = self.margin.to_dict()
        doc["exact_check"] = {"max_distance": exact.max_distance, "coverage_gap": exact.coverage_gap,
                              "max_scaled_distance": exact.max_scaled_distance,
                              "scaled_coverage_gap": exact.scaled_coverage_gap, "zone": smap.zone,
                              "kind_mismatches": int(exact.kind_mismatches),
                              "note": "traced points against the exact Routh-Hurwitz boundary of the same affine "
                                      "model, per rad (scaled: divided by the limit widths, to compare with zone)"}
        checked = None if ver is None else ver.to_dict()
        doc["verification"] = [] if checked is None else checked["points"]
        doc["verification_summary"] = None if checked is None else checked["summary"]
        doc["trim"] = self.trim.to_dict()["trim"]
        doc["runtime_model"] = {"root": self.runtime_root, "patch": self.runtime_patch}
        return doc


def _check_map_options(params, limits, lines, tolerance, verify, points,
                       allowed: Sequence[str] = LATERAL_DERIVATIVES) -> tuple:
    from jsblin.errors import UnknownNameError

    params = tuple(params)
    if len(params) != 2:
        raise UsageError(f"params takes two derivatives (x, y), got {len(params)}: {', '.join(map(str, params))}",
                         parameter="params")
    for n in params:
        if n not in allowed:
            raise UnknownNameError(f"unknown design parameter {n!r}; allowed: {', '.join(allowed)}",
                                   parameter="params")
    if params[0] == params[1]:
        raise UsageError(f"params needs two different parameters, got {params[0]},{params[1]}", parameter="params")
    lines = tuple(lines)
    bad = [k for k in lines if k not in LINE_KINDS]
    if bad:
        raise UsageError(f"lines: unknown kind {bad[0]!r}; allowed: {', '.join(LINE_KINDS)}", parameter="lines")
    if limits is not None:
        limits = tuple(float(v) for v in limits)
        if len(limits) != 4 or not all(math.isfinite(v) for v in limits):
            raise UsageError(f"limits takes 4 finite numbers (x_min, x_max, y_min, y_max), got {list(limits)}",
                             parameter="limits")
    if tolerance is not None and not (math.isfinite(tolerance) and tolerance > 0):
        raise UsageError(f"tolerance must be a positive number, got {tolerance}", parameter="tolerance")
    if isinstance(verify, bool) or not isinstance(verify, int) or not 0 <= verify <= 50:
        raise UsageError(f"verify takes 0 to 50 points, got {verify}", parameter="verify")
    if points not in (3, 5, 7):
        raise UsageError(f"points must be 3, 5 or 7, got {points}", parameter="points")
    return params, limits, lines


def aircraft_stability_map(session, trim_point=None, *, params: Sequence[str] = ("Cnb", "Clb"),
                           limits: Sequence[float] | None = None, lines: Sequence[str] = LINE_KINDS,
                           tolerance: float | None = None, verify: int = 5, points: int = 5,
                           strict: bool = False, steps: str = "adaptive",
                           progress: Callable[[int, int, str], None] | None = None) -> AircraftStabilityMap:
    """The stability map of a trimmed JSBSim aircraft in two of its lateral derivatives.

    Trim (unless ``trim_point`` is given), linearize (body axes), measure the lateral
    derivatives (:func:`jsblin.derivatives.measure_lateral_derivatives`), trace the map on the affine
    lateral model (:meth:`LateralProblem.equation`,
    :func:`jsblin.stability.region.stability_map`), compare it with the exact
    Routh-Hurwitz region (:func:`jsblin.stability.routh.verify_stability_map`), take the
    base point's margin (:func:`jsblin.stability.boundary.base_point_margin`) and re-fly ``verify`` boundary
    points in the patched nonlinear model (:func:`jsblin.derivatives.verify_boundary_points`).

    Parameters
    ----------
    session : jsblin.session.Session
        Loaded with :func:`jsblin.derivatives.increment_patch` (all increments zero) when ``verify > 0``,
        without extra states (the lateral map has none).
    trim_point : jsblin.trim.TrimPoint, optional
        The trim to map about; default ``trim(session, strict=strict)``.
    params : (str, str)
        Abscissa and ordinate, two different :data:`LATERAL_DERIVATIVES`.
    limits : (float, float, float, float), optional
        ``x_min, x_max, y_min, y_max``, absolute per rad; default :func:`default_limits`
        of the measured base point.
    lines : sequence of str
        Lines traced inside the region: any of ``lambda``, ``damping``, ``frequency``.
    tolerance : float, optional
        The tracer's error tolerance, 1/s.
    verify : int
        Boundary points re-flown, 0 to 50 (0: none).
    points : {3, 5, 7}
        Lagrange formula of the linearizations and the derivative measurement.
    strict : bool
        Passed to every :func:`jsblin.trim.trim`.
    steps : {"adaptive", "appendix-b"}
        Steps of the linearizations (:func:`jsblin.linearize.linearize`).
    progress : callable, optional
        Called as ``progress(done_before, total, what)`` before each stage: the trim, the
        linearization, the derivative measurement, the trace, then each re-flown point.

    Raises
    ------
    UsageError
        A bad argument (its ``parameter`` names it), limits that do not hold the base
        point, no boundary inside the limits, or a session with extra states.
    """
    from jsblin.linearize import linearize
    from jsblin.modes import analyze_modes
    from jsblin.stability.lateral import lateral_problem
    from jsblin.stability.region import stability_map
    from jsblin.stability.routh import verify_stability_map
    from jsblin.trim import trim

    params, limits, lines = _check_map_options(params, limits, lines, tolerance, verify, points)
    if getattr(session, "with_states", ()):
        # The map is of the lateral characteristic equation; an extra state of the other axis
        # (altitude) does not enter it, and no kind of the lateral axis exists yet.
        raise UsageError(f"the stability map is of the lateral modes (beta, p, r, phi), which with_states "
                         f"{','.join(session.with_states)} does not enter; map a session without extra states",
                         parameter="with_states")
    total = 4 + verify

    def stage(done: int, what: str) -> None:
        if progress is not None:
            progress(done, total, what)

    stage(0, "trim")
    tp = trim(session, strict=strict) if trim_point is None else trim_point
    stage(1, "linearization")
    model = linearize(session, tp, points=points, steps=steps)
    stage(2, "derivatives")
    derivatives = measure_lateral_derivatives(session, tp, points=points)
    problem = lateral_problem(model, derivatives)
    eq = problem.equation(params)
    base = (derivatives.values[params[0]], derivatives.values[params[1]])
    limits = default_limits(base) if limits is None else limits
    stage(3, "trace")
    smap = stability_map(eq, params[0], params[1], limits, lines=lines, tolerance=tolerance)
    exact = verify_stability_map(eq, smap)
    margin = base_point_margin(smap)
    verification = None
    if verify:
        verification = verify_boundary_points(session, problem, smap, verify, trim_kwargs={"strict": strict},
                                              points=points, steps=steps,
                                              progress=None if progress is None else
                                              lambda i, n: progress(4 + i, 4 + n, f"re-flying point {i + 1} of {n}"))
    modes = analyze_modes(problem.A, problem.states, trim_speed_m_s=derivatives.geometry.airspeed_m_s)
    return AircraftStabilityMap(
        aircraft=session.config.name, fcs=session.fcs, runtime_root=str(session.runtime.root),
        runtime_patch=session.runtime.patch, trim=tp, model=model, derivatives=derivatives, problem=problem,
        base_modes=modes, map=smap, exact=exact, margin=margin, verification=verification)


# -- lateral data sets -----------------------------------------------------------------

def dataset_default_limits(eq, names: Sequence[str]) -> tuple[float, ...]:
    """Limits of a data set's map: +-max(0.3, 1.5 |base value|) per parameter (AEDC-TR-75
    Fig. 11 spans +-0.3 about the origin, which holds the multiple-root point)."""
    out: list[float] = []
    for n in names:
        half = max(0.3, 1.5 * abs(float(eq.base_values[eq.index(n)])))
        out += [-half, half]
    return tuple(out)


@dataclass(frozen=True, eq=False)
class DataSetStabilityMap:
    """A lateral data set's stability map and its exact Routh-Hurwitz check.

    Attributes
    ----------
    aircraft : str
        The data set's name.
    map : jsblin.stability.region.StabilityMap
    exact : jsblin.stability.routh.MapVerification
    """

    aircraft: str
    map: object
    exact: object

    def to_dict(self) -> dict:
        """The ``stability_map.json`` document of ``jsblin stability-map`` for a data set."""
        return {"aircraft": self.aircraft, **self.map.to_dict(), "verification": self.exact.to_dict()}


def dataset_stability_map(name: str, *, params: Sequence[str] = ("Cnb", "Clb"),
                          limits: Sequence[float] | None = None, lines: Sequence[str] = (),
                          tolerance: float | None = None) -> DataSetStabilityMap:
    """Trace the stability map of the lateral data set ``name`` and check it exactly.

    Parameters
    ----------
    name : str
        A lateral data set (:func:`jsblin.stability.lateral.lateral_aircraft_names`).
    params : (str, str)
        Abscissa and ordinate, two different derivatives of the data set's equation.
    limits : (float, float, float, float), optional
        ``x_min, x_max, y_min, y_max``, absolute per rad; default
        :func:`dataset_default_limits`.
    lines : sequence of str
        Lines traced inside the region: any of ``lambda``, ``damping``, ``frequency``.
    tolerance : float, optional
        The tracer's error tolerance, 1/s.

    Raises
    ------
    UsageError
        A bad argument (its ``parameter`` names it), limits that do not hold the base
        point, or no boundary inside the limits.
    """
    from jsblin.stability.region import stability_map
    from jsblin.stability.routh import verify_stability_map

    eq = _dataset_equation(name)
    params, limits, lines = _check_map_options(params, limits, lines, tolerance, 0, 5, allowed=eq.names)
    limits = dataset_default_limits(eq, params) if limits is None else limits
    smap = stability_map(eq, params[0], params[1], limits, lines=lines, tolerance=tolerance)
    return DataSetStabilityMap(aircraft=name, map=smap, exact=verify_stability_map(eq, smap))


@dataclass(frozen=True, eq=False)
class DataSetRootLocus:
    """A lateral data set's modified root locus in one parameter.

    Attributes
    ----------
    aircraft : str
    locus : jsblin.stability.locus.RootLocus
    """

    aircraft: str
    locus: object

    def to_dict(self) -> dict:
        """The ``root_locus.json`` document of ``jsblin root-locus``."""
        return {"aircraft": self.aircraft, **self.locus.to_dict()}


def dataset_root_locus(name: str, param: str, *, value_range: Sequence[float] | None = None,
                       step: float | None = None, tolerance: float | None = None) -> DataSetRootLocus:
    """The modified root locus (AEDC-TR-75 Sec. 3) of the data set ``name`` in ``param``.

    ``value_range`` is ``(a, b)``, absolute values (default: run to the zeros of Eq. 24);
    ``step`` the initial step of the parameter and ``tolerance`` the error tolerance, 1/s.
    """
    from jsblin.stability.locus import root_locus

    eq = _dataset_equation(name)
    eq.index(param)
    for what, value in (("step", step), ("tolerance", tolerance)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise UsageError(f"{what} must be a positive number, got {value}", parameter=what)
    return DataSetRootLocus(aircraft=name, locus=root_locus(eq, param, value_range=value_range, step=step,
                                                            tolerance=tolerance))


def _dataset_equation(name: str):
    from jsblin.stability.lateral import lateral_equation, load_lateral_aircraft

    return lateral_equation(load_lateral_aircraft(name))
