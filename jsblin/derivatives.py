"""Lateral stability derivatives of a trimmed JSBSim aircraft, and the maps that fly them.

AEDC-TR-75 Sec. 5 maps stability in the plane of two of the nine lateral derivatives
(Eq. 92: CYb, CYp, CYr, Clb, Clp, Clr, Cnb, Cnp, Cnr). The algebra of the lateral model
(the derivatives' names, the aircraft data, dA/dC, the affine :class:`LateralProblem`)
is pure mathematics in :mod:`jsblin.stability.lateral`; this module holds what needs a
JSBSim aircraft:

1. **measuring** the aircraft's effective derivatives at the trim point from the
   model's own forces and moments (:func:`measure_lateral_derivatives`), not from its
   XML, which in general holds tables, nonlinear terms and moments about another point;
2. **patching** the runtime copy with increment terms (:func:`increment_patch`):
   ``Delta C = dC * s`` with ``s`` = beta, p b/2V or r b/2V, driven by the properties
   ``jsblin/delta-<name>`` that :func:`set_increments` writes;
3. **re-flying** points of a traced boundary (picked by
   :func:`jsblin.stability.boundary.sample_boundary`) in the patched, re-trimmed and
   re-linearized aircraft (:func:`verify_points`, :func:`verify_boundary_points`).

:func:`jsblin.aircraft_map.aircraft_stability_map` runs them all for a map.

Axes, reference point and normalization
---------------------------------------
Every derivative here is **body-axis and about the centre of gravity**: the side force
(body y) and the rolling and yawing moments, which JSBSim has already transferred from
the aerodynamic reference point to the c.g. (``M = M_rp + r x F``, FGAerodynamics::Run),
as :meth:`jsblin.session.Session.lateral_aero_coefficients` reads them. They are
normalized by ``qbar S`` (side force) and ``qbar S b`` (moments) with the trim dynamic
pressure, per radian of sideslip ``beta`` and per unit of ``p b/2V`` and ``r b/2V``
(``V`` the true airspeed, as JSBSim's ``aero/bi2vel``), the nomenclature of
AEDC-TR-75. They therefore differ from an XML's coefficients about its reference point:
for the stock 737 the c.g. lies ahead of and below the reference point, which adds the
side force's arm to Cnb and Clb, and the drag's turn with sideslip adds ``-CD`` to CYb.

The increment patch adds the same kind of term: side-force increments act at the c.g.
(so they carry no moment), moment increments are body-axis moments. Sideslip is
perturbed through ``v`` at constant true airspeed and angle of attack
(``u = V cos(alpha) cos(beta)``, ``v = V sin(beta)``, ``w = V sin(alpha) cos(beta)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from jsblin._numerics import ZeroSearch, bracketed_zero
from jsblin.errors import UsageError
from jsblin.linear import BODY_STATES
from jsblin.stability.boundary import BoundarySample, sample_boundary
from jsblin.stability.lateral import (
    LATERAL_BODY_STATES,
    LATERAL_DERIVATIVES,
    LateralAircraft,
    LateralProblem,
    check_derivative,
)

__all__ = [
    "increment_property",
    "LateralDerivatives",
    "measure_lateral_derivatives",
    "increment_patch",
    "set_increments",
    "get_increments",
    "VerificationPoint",
    "BoundaryVerification",
    "verify_points",
    "verify_boundary_points",
]

_NOTE = ("body axes about the c.g.; side force / (qbar S), moments / (qbar S b); per rad of beta and "
         "per unit of p b/2V, r b/2V (V true airspeed)")
# the trim data of the measured derivatives' document, in its order
_GEOMETRY_KEYS = (("wing_area_m2", "wing_area_m2"), ("span_m", "span_m"), ("qbar_pa", "qbar_pa"),
                  ("vt_m_s", "airspeed_m_s"), ("rho_kg_m3", "rho_kg_m3"), ("mass_kg", "mass_kg"),
                  ("ixx_kg_m2", "ixx_kg_m2"), ("izz_kg_m2", "izz_kg_m2"), ("ixz_kg_m2", "ixz_kg_m2"),
                  ("alpha_rad", "alpha_rad"), ("beta_rad", "beta_rad"), ("theta_rad", "theta_rad"),
                  ("u_m_s", "u_m_s"), ("v_m_s", "v_m_s"), ("w_m_s", "w_m_s"), ("p_rad_s", "p_rad_s"),
                  ("r_rad_s", "r_rad_s"))


def increment_property(name: str) -> str:
    """The property that holds the increment of derivative ``name`` (``jsblin/delta-Cnb``)."""
    return f"jsblin/delta-{check_derivative(name)}"


# ----------------------------------------------------------------------------------
# Measured derivatives
# ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class LateralDerivatives:
    """The effective lateral derivatives of an aircraft at a trim point.

    Attributes
    ----------
    values : dict of str to float
        The nine derivatives (:data:`~jsblin.stability.lateral.LATERAL_DERIVATIVES`),
        per rad (see module notes).
    errors : dict of str to float
        Estimated absolute error of each: the spread between the 5- and 3-point
        formulas on the same evaluations (:func:`jsblin.jacobian.jacobian_with_error`);
        large where the model is not linear over the steps.
    steps : dict of str to float
        The perturbations: ``beta_rad``, ``p_hat``, ``r_hat`` (and ``p_rad_s``, ``r_rad_s``).
    points : int
        The Lagrange formula used (3, 5 or 7).
    geometry : LateralAircraft
        The trim's mass, reference geometry, air data and state, with ``values`` as its
        derivatives.
    axes : str
        ``"body"``.
    reference_point : str
        ``"cg"``.
    note : str
        What the numbers are, in one line.
    """

    values: dict
    errors: dict
    steps: dict
    points: int
    geometry: LateralAircraft
    axes: str = "body"
    reference_point: str = "cg"
    note: str = _NOTE

    def array(self, names: Sequence[str] = LATERAL_DERIVATIVES) -> np.ndarray:
        """The values of ``names``, in that order."""
        return np.array([self.values[check_derivative(n)] for n in names])

    def to_dict(self) -> dict:
        """JSON-ready dict (``geometry``: the trim data, SI)."""
        geometry = {key: float(getattr(self.geometry, attr)) for key, attr in _GEOMETRY_KEYS}
        return {"values": dict(self.values), "errors": dict(self.errors), "steps": dict(self.steps),
                "points": self.points, "axes": self.axes, "reference_point": self.reference_point,
                "note": self.note, "geometry": geometry}


def _geometry(session, x0: np.ndarray, u0: np.ndarray) -> LateralAircraft:
    """The trim's data as a :class:`LateralAircraft` (derivatives not yet set)."""
    session.xdot(x0, u0)
    mp = session.mass_properties()
    ref = session.reference_geometry()
    u, w, theta, v, p, r = (float(x0[i]) for i in (0, 1, 3, 4, 5, 6))
    vt = math.sqrt(u * u + v * v + w * w)
    qbar = session.dynamic_pressure_pa()
    return LateralAircraft(
        name=session.config.name,
        mass_kg=session.mass_kg(),
        wing_area_m2=ref.area_m2,
        span_m=ref.span_m,
        ixx_kg_m2=mp.ixx_kg_m2,
        izz_kg_m2=mp.izz_kg_m2,
        # int x z dm: JSBSim reports the tensor element, its negative (measured: a pure
        # rolling-moment increment on the 737 gives r_dot / p_dot = Ixz / Izz only with the
        # sign flipped; the test of the increment patch checks it)
        ixz_kg_m2=mp.ixz_kg_m2,
        qbar_pa=qbar,
        airspeed_m_s=vt,
        alpha_rad=math.atan2(w, u),
        theta_rad=theta,
        source=f"measured in JSBSim at the trim of {session.config.name}",
        beta_rad=math.asin(max(-1.0, min(1.0, v / vt))),
        u_m_s=u, v_m_s=v, w_m_s=w, p_rad_s=p, r_rad_s=r,
        rho_kg_m3=2.0 * qbar / (vt * vt),
    )


def _air_state(x0: np.ndarray, beta: float, p_hat: float, r_hat: float, b_m: float) -> np.ndarray:
    """The trim state with sideslip and nondimensional rates replaced, V and alpha kept."""
    x = np.array(x0, dtype=float)
    u, v, w = x[0], x[4], x[1]
    vt = math.sqrt(u * u + v * v + w * w)
    alpha = math.atan2(w, u)
    x[0] = vt * math.cos(alpha) * math.cos(beta)
    x[4] = vt * math.sin(beta)
    x[1] = vt * math.sin(alpha) * math.cos(beta)
    x[5] = p_hat * 2.0 * vt / b_m
    x[6] = r_hat * 2.0 * vt / b_m
    return x


def measure_lateral_derivatives(session, trim_point, *, points: int = 5, beta_step_rad: float | None = None,
                                p_step_rad_s: float | None = None, r_step_rad_s: float | None = None
                                ) -> LateralDerivatives:
    """The effective lateral derivatives at a trim point, from the model's own forces.

    Sideslip, ``p b/2V`` and ``r b/2V`` are perturbed about the trim one at a time
    (Lagrange ``points``-point formulas, steps of TM-78710 Appendix B unless given) in
    zero-dt evaluations of ``session``, and the body-axis aerodynamic side force and
    rolling and yawing moments about the c.g. are read back and normalized.

    Parameters
    ----------
    session : jsblin.session.Session
    trim_point : jsblin.trim.TrimPoint
    points : {3, 5, 7}
    beta_step_rad, p_step_rad_s, r_step_rad_s : float, optional
        Perturbation sizes; default Appendix B's ``0.1/57.3`` rad and its p and r steps.

    Returns
    -------
    LateralDerivatives
    """
    from jsblin.jacobian import jacobian_with_error
    from jsblin.perturbation import appendix_b_state_steps

    x0 = np.asarray(trim_point.x, dtype=float)
    u0 = np.asarray(trim_point.u, dtype=float)
    geo = _geometry(session, x0, u0)
    sx = appendix_b_state_steps(*x0)
    d_beta = sx.delta_beta_rad if beta_step_rad is None else float(beta_step_rad)
    d_p = sx.p_rad_s if p_step_rad_s is None else float(p_step_rad_s)
    d_r = sx.r_rad_s if r_step_rad_s is None else float(r_step_rad_s)
    for what, value in (("beta step", d_beta), ("p step", d_p), ("r step", d_r)):
        if not (math.isfinite(value) and value > 0):
            raise UsageError(f"{what} must be a positive number, got {value!r}")
    b_m, vt = geo.span_m, geo.airspeed_m_s
    to_hat = b_m / (2.0 * vt)

    def coefficients(z: np.ndarray) -> np.ndarray:
        session.xdot(_air_state(x0, z[0], z[1], z[2], b_m), u0)
        return session.lateral_aero_coefficients(qbar_pa=geo.qbar_pa)

    z0 = np.array([geo.beta_rad, geo.p_rad_s * to_hat, geo.r_rad_s * to_hat])
    est = jacobian_with_error(coefficients, z0, np.array([d_beta, d_p * to_hat, d_r * to_hat]), points)
    session.xdot(x0, u0)  # leave the model at the trim point
    values, errors = {}, {}
    for i, force in enumerate(("CY", "Cl", "Cn")):
        for j, var in enumerate(("b", "p", "r")):
            values[force + var] = float(est.value[i, j])
            errors[force + var] = float(est.error[i, j])
    values = {n: values[n] for n in LATERAL_DERIVATIVES}
    errors = {n: errors[n] for n in LATERAL_DERIVATIVES}
    steps = {"beta_rad": d_beta, "p_hat": d_p * to_hat, "r_hat": d_r * to_hat,
             "p_rad_s": d_p, "r_rad_s": d_r}
    geo = replace(geo, derivatives=dict(values))
    return LateralDerivatives(values=values, errors=errors, steps=steps, points=points, geometry=geo)


# ----------------------------------------------------------------------------------
# The increment patch
# ----------------------------------------------------------------------------------


def increment_patch(names: Sequence[str] = LATERAL_DERIVATIVES) -> tuple[tuple[str, str], ...]:
    """``extra_functions`` for :func:`jsblin.aircraft.build_runtime`: increment terms.

    For each derivative the property ``jsblin/delta-<name>`` is declared (value 0) and
    the term ``Delta C = dC s`` is added to its axis, side force at the c.g., moments in
    body axes (:meth:`jsblin.session.Session.lateral_increment_functions` writes the
    JSBSim functions). With every increment zero the patched model flies exactly as the
    stock one.

    Parameters
    ----------
    names : sequence of str
        Which derivatives to patch (default all nine, so one runtime copy serves every map).
    """
    from jsblin.session import Session

    names = tuple(check_derivative(n) for n in names)
    return Session.lateral_increment_functions(tuple((n, increment_property(n)) for n in names))


def set_increments(session, increments: Mapping[str, float]) -> None:
    """Write derivative increments (per rad) into a session loaded with :func:`increment_patch`.

    Names not given are left as they are. A session without the patch raises
    :class:`jsblin.errors.PropertyError` (the properties do not exist).
    """
    for name, value in increments.items():
        value = float(value)
        if not math.isfinite(value):
            raise UsageError(f"increment of {name} must be finite, got {value!r}")
        session.set_property(increment_property(name), value)


def get_increments(session, names: Sequence[str] = LATERAL_DERIVATIVES) -> dict:
    """The increments now set in a patched session, name -> value per rad."""
    return {n: session.get_property(increment_property(n)) for n in names}


# ----------------------------------------------------------------------------------
# Verification of a traced boundary against the nonlinear model
# ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class VerificationPoint:
    """One traced boundary point, projected onto the affine model's exact boundary and
    re-flown there in the patched nonlinear model.

    Lengths are per rad along ``normal`` in the parameter plane; ``*_scaled`` ones are
    the same displacements measured as the tracer measures its zone, each axis divided
    by its limit width.

    Attributes
    ----------
    traced_point : tuple of float
        The point on the traced polyline, absolute values of the map's two derivatives.
    point : tuple of float
        ``traced_point`` moved along ``normal`` to where the affine lateral model's
        largest real part is zero: the point re-flown.
    normal : tuple of float
        Unit normal of the trace there (parameter units), pointing out of the stable
        region: the affine model's largest real part grows along it.
    crossing : str
        The mode the trace says crosses there (``spiral``, ``dutch_roll``, ...).
    projection_offset : float
        Signed distance from ``traced_point`` to ``point`` along ``normal``, per rad
        (positive: the traced point lay inside the stable region).
    projection_scaled : float
        Its length as a fraction of the limit widths: the trace's accuracy, to compare
        with the tracer's zone.
    projection_converged : bool
    projection_note : str
        How the projection solve ended.
    traced_max_real_part : float
        Largest real part of the affine model's roots at ``traced_point``, 1/s: what the
        tracer left (not a property of the nonlinear model).
    predicted_max_real_part : float
        The same at ``point``, 1/s (about 0 when the projection converged).
    max_real_part : float
        Largest real part of the lateral roots (v, p, r, phi block) of the patched model
        re-trimmed and re-linearized at ``point``, 1/s: near 0 when the increments
        reproduce the nonlinear model; NaN when the trim failed.
    eigenvalues : tuple of complex
        Those re-linearized lateral roots, 1/s.
    increments : dict
        The increments set at ``point`` (point minus measured base), per rad.
    model_offset : float
        Signed distance along ``normal`` from ``point`` to where the re-linearized
        models' largest real part is zero (a bracketed solve), per rad: how far the
        nonlinear model's boundary lies from the affine one. The last estimate when the
        solve did not converge, NaN when it found no sign change.
    crossing_offset : float
        ``projection_offset + model_offset``: the re-linearized crossing's signed
        distance from the traced boundary, per rad.
    crossing_scaled : float
        ``|crossing_offset|`` as a fraction of the limit widths.
    offset_converged : bool
    offset_note : str
        How the crossing solve ended (why, when it did not converge).
    relinearizations : int
        Trims and linearizations this point used.
    trim_how : str
        How the patched model trimmed at ``point`` (``level``, ...; ``failed: ...``).
    """

    traced_point: tuple[float, ...]
    point: tuple[float, ...]
    normal: tuple[float, ...]
    crossing: str
    projection_offset: float
    projection_scaled: float
    projection_converged: bool
    projection_note: str
    traced_max_real_part: float
    predicted_max_real_part: float
    max_real_part: float
    eigenvalues: tuple[complex, ...]
    increments: dict
    model_offset: float
    crossing_offset: float
    crossing_scaled: float
    offset_converged: bool
    offset_note: str
    relinearizations: int
    trim_how: str

    def to_dict(self) -> dict:
        """JSON-ready dict (``eigenvalues`` as ``[re, im]`` pairs, NaN as null)."""
        def num(v: float):
            return None if not math.isfinite(v) else float(v)

        return {"traced_point": list(self.traced_point), "point": list(self.point), "normal": list(self.normal),
                "crossing": self.crossing, "projection_offset": num(self.projection_offset),
                "projection_scaled": num(self.projection_scaled),
                "projection_converged": self.projection_converged, "projection_note": self.projection_note,
                "traced_max_real_part": num(self.traced_max_real_part),
                "predicted_max_real_part": num(self.predicted_max_real_part),
                "max_real_part": num(self.max_real_part),
                "eigenvalues": [[z.real, z.imag] for z in self.eigenvalues], "increments": dict(self.increments),
                "model_offset": num(self.model_offset), "crossing_offset": num(self.crossing_offset),
                "crossing_scaled": num(self.crossing_scaled), "offset_converged": self.offset_converged,
                "offset_note": self.offset_note, "relinearizations": self.relinearizations,
                "trim_how": self.trim_how}


@dataclass(frozen=True)
class BoundaryVerification:
    """Traced boundary points checked against the patched nonlinear model.

    Attributes
    ----------
    params : tuple of str
        The map's two derivatives.
    points : tuple of VerificationPoint
    zone : float
        The tracer's zone, fraction of the limit widths.
    scales : tuple of float
        The limit widths the ``*_scaled`` lengths are divided by, per rad.
    max_abs_real_part : float
        Largest ``|max_real_part|`` over the points, 1/s (NaN if a trim failed).
    max_projection_scaled : float
        Largest ``projection_scaled`` (fraction of the limit widths).
    max_abs_offset : float
        Largest ``|crossing_offset|``, per rad (NaN if a solve found no crossing).
    max_offset_scaled : float
        Largest ``crossing_scaled``.
    max_abs_model_offset : float
        Largest ``|model_offset|``, per rad.
    converged : bool
        Every projection and crossing solve converged.
    relinearizations : int
        Trims and linearizations used in all.
    """

    params: tuple[str, ...]
    points: tuple[VerificationPoint, ...]
    zone: float
    scales: tuple[float, ...]
    max_abs_real_part: float
    max_projection_scaled: float
    max_abs_offset: float
    max_offset_scaled: float
    max_abs_model_offset: float
    converged: bool
    relinearizations: int

    def to_dict(self) -> dict:
        """JSON-ready dict: ``points`` (the ``verification`` list of the map document, one
        :meth:`VerificationPoint.to_dict` each) and ``summary`` (its ``verification_summary``)."""
        from jsblin.stability._json import num

        return {
            "params": list(self.params),
            "scales": list(self.scales),
            "points": [p.to_dict() for p in self.points],
            "summary": {
                "points": len(self.points),
                "max_abs_real_part": num(self.max_abs_real_part),
                "max_projection_scaled": num(self.max_projection_scaled),
                "zone": self.zone,
                "max_abs_crossing_offset": num(self.max_abs_offset),
                "max_crossing_scaled": num(self.max_offset_scaled),
                "max_abs_model_offset": num(self.max_abs_model_offset),
                "converged": self.converged,
                "relinearizations": self.relinearizations,
                "how": "each traced point is projected along the trace's normal onto the affine lateral model's "
                       "exact boundary (max Re of its roots = 0); there the increments are set in the patched "
                       "runtime copy (jsblin/delta-* properties), the aircraft re-trimmed and re-linearized "
                       "(JACMAT), and max_real_part is the largest real part of the v, p, r, phi roots; "
                       "model_offset: bracketed solve along the normal on re-linearized models, per rad; "
                       "crossing_offset = projection_offset + model_offset, from the trace; *_scaled: lengths "
                       "divided by the limit widths, to compare with zone",
            },
        }


def _relinearized_roots(session, trim_kwargs: Mapping, points: int,
                        steps: str = "adaptive") -> tuple[np.ndarray, str]:
    from jsblin.linearize import linearize
    from jsblin.trim import trim

    tp = trim(session, **dict(trim_kwargs))
    model = linearize(session, tp, points=points, steps=steps)
    lat = [BODY_STATES.index(s) for s in LATERAL_BODY_STATES]
    return np.linalg.eigvals(np.asarray(model.A)[np.ix_(lat, lat)]), tp.how


def _worst(values) -> float:
    values = [abs(v) for v in values]
    return math.nan if any(math.isnan(v) for v in values) else max(values, default=0.0)


def verify_points(session, problem: LateralProblem, params: Sequence[str], sample: BoundarySample,
                  crossings: Sequence[str] | None = None, *, scales: Sequence[float] = (1.0, 1.0),
                  zone: float = 1.0 / 300.0, trim_kwargs: Mapping | None = None, points: int = 5,
                  max_solves: int = 10, steps: str = "adaptive",
                  progress: Callable[[int, int], None] | None = None) -> BoundaryVerification:
    """Check sampled boundary points in the patched, re-trimmed and re-linearized aircraft.

    For each point of ``sample``:

    1. **projection** onto the affine model's exact boundary: along the trace's normal,
       ``max Re`` of the roots of :meth:`LateralProblem.equation` is driven to
       zero by :func:`jsblin._numerics.bracketed_zero` (pure numpy, to 1e-12 per rad). How far that
       moves the point is the trace's accuracy (compare with ``zone``);
    2. the increments ``projected - base`` are written into ``session`` (loaded with
       :func:`increment_patch`), the aircraft is trimmed and linearized again, and the
       largest real part of its lateral roots is taken: near 0 when the increments
       reproduce the nonlinear model;
    3. a bracketed solve along the same normal on re-linearized models (first step from
       the affine slope, at most ``max_solves`` re-linearizations per point in all)
       finds where that real part is zero: ``model_offset`` from the projected point,
       ``crossing_offset`` from the trace.

    A failed trim ends that point's solve with a note (its ``max_real_part`` is NaN
    when it fails at the projected point). The increments are reset to zero afterwards.

    Parameters
    ----------
    session : Session
        Loaded with the increment patch (every increment zero on entry).
    problem : LateralProblem
        The affine model the boundary was traced on.
    params : (str, str)
        The map's axes.
    sample : BoundarySample
        From :func:`jsblin.stability.boundary.sample_boundary`.
    crossings : sequence of str, optional
        Mode name of the traced segment at each point.
    scales : (float, float)
        The limit widths, per rad: lengths are also reported divided by them.
    zone : float
        The tracer's zone (fraction of the limit widths); the solves search up to 20
        zones from their start.
    trim_kwargs : mapping, optional
        Passed to :func:`jsblin.trim.trim` (``strict``).
    points : int
        Lagrange formula of the re-linearizations.
    max_solves : int
        Re-linearizations per point, at least 1 (1: no crossing solve).
    steps : {"adaptive", "appendix-b"}
        Steps of the re-linearizations (:func:`jsblin.linearize.linearize`).
    progress : callable, optional
        Called as ``progress(done_before, count)`` before each point is flown.
    """
    from jsblin.errors import JsblinError

    params = tuple(check_derivative(p) for p in params)
    if len(params) != 2:
        raise UsageError(f"a stability map has two parameters, got {len(params)}: {', '.join(params)}")
    if max_solves < 1:
        raise UsageError(f"max_solves must be at least 1, got {max_solves}")
    if not (math.isfinite(zone) and zone > 0):
        raise UsageError(f"zone must be a positive fraction of the limit widths, got {zone!r}")
    widths = np.asarray(scales, dtype=float)
    if widths.shape != (2,) or not np.all(np.isfinite(widths)) or np.any(widths <= 0):
        raise UsageError(f"scales must be two positive limit widths, got {list(scales)}")
    trim_kwargs = dict(trim_kwargs or {})
    eq = problem.equation(params)
    base = np.array([problem.derivatives.values[p] for p in params])
    crossings = tuple(crossings) if crossings is not None else ("",) * len(sample.points)

    def affine(x: np.ndarray) -> float:
        return float(np.max(eq.roots(x).real))

    out = []
    total = 0
    try:
        for i, (pt, nrm) in enumerate(zip(sample.points, sample.normals)):
            if progress is not None:
                progress(i, len(sample.points))
            pt, nrm = np.asarray(pt, dtype=float), np.asarray(nrm, dtype=float)
            per_scaled = float(np.hypot(*(nrm / widths)))  # scaled length of a unit step along nrm
            reach = 20.0 * zone / per_scaled  # per rad along nrm

            # 1. projection onto the affine model's boundary
            m_traced = affine(pt)
            h = 1e-3 * zone / per_scaled
            slope = (affine(pt + h * nrm) - affine(pt - h * nrm)) / (2.0 * h)
            if slope < 0.0:  # orient the normal out of the stable region
                nrm, slope = -nrm, -slope
            proj = bracketed_zero(lambda s: affine(pt + s * nrm), m_traced, -m_traced / slope if slope else math.nan,
                                   xtol=1e-12, ftol=1e-15, max_evals=200, max_distance=reach,
                                   min_step=1e-3 * zone / per_scaled)
            s_proj = proj.s if math.isfinite(proj.s) else 0.0
            q = pt + s_proj * nrm
            predicted = affine(q)
            slope_q = (affine(q + h * nrm) - affine(q - h * nrm)) / (2.0 * h)

            # 2. the nonlinear model at the projected point
            failure: list[str] = []
            last: list = [np.array([], dtype=complex), ""]  # roots and trim of the first flight
            solves = 0

            def flown(s: float) -> float:
                nonlocal solves
                x = q + s * nrm
                set_increments(session, {p: float(x[k] - base[k]) for k, p in enumerate(params)})
                solves += 1
                try:
                    lam, how = _relinearized_roots(session, trim_kwargs, points, steps)
                except JsblinError as exc:
                    failure.append(str(exc))
                    return math.nan
                if solves == 1:
                    last[:] = [lam, how]
                return float(np.max(lam.real))

            m0 = flown(0.0)
            lam0, how = last if not failure else (np.array([], dtype=complex), f"failed: {failure[0]}")

            # 3. the re-linearized crossing along the normal
            if max_solves <= 1 or not math.isfinite(m0):
                cross = ZeroSearch(math.nan, math.nan, False, 0,
                                    "not solved (max_solves 1)" if max_solves <= 1 else "the trim failed")
            else:
                cross = bracketed_zero(flown, m0, -m0 / slope_q if slope_q else math.nan,
                                        xtol=1e-9, ftol=0.0, max_evals=max_solves - 1, max_distance=reach,
                                        min_step=1e-8)
                if failure:
                    cross = ZeroSearch(cross.s, cross.value, False, cross.evaluations,
                                        f"{cross.note}; trim failed: {failure[-1]}")
            total += solves
            offset = s_proj + cross.s
            out.append(VerificationPoint(
                traced_point=tuple(float(v) for v in pt), point=tuple(float(v) for v in q),
                normal=tuple(float(v) for v in nrm), crossing=crossings[i],
                projection_offset=float(s_proj), projection_scaled=abs(s_proj) * per_scaled,
                projection_converged=proj.converged, projection_note=proj.note,
                traced_max_real_part=m_traced, predicted_max_real_part=predicted, max_real_part=m0,
                eigenvalues=tuple(complex(z) for z in np.sort_complex(lam0)),
                increments={p: float(q[k] - base[k]) for k, p in enumerate(params)},
                model_offset=float(cross.s), crossing_offset=float(offset),
                crossing_scaled=abs(offset) * per_scaled, offset_converged=cross.converged,
                offset_note=cross.note, relinearizations=solves, trim_how=how))
    finally:
        set_increments(session, {p: 0.0 for p in params})
    return BoundaryVerification(
        params=params, points=tuple(out), zone=float(zone), scales=tuple(float(w) for w in widths),
        max_abs_real_part=_worst(p.max_real_part for p in out),
        max_projection_scaled=_worst(p.projection_scaled for p in out),
        max_abs_offset=_worst(p.crossing_offset for p in out),
        max_offset_scaled=_worst(p.crossing_scaled for p in out),
        max_abs_model_offset=_worst(p.model_offset for p in out),
        converged=all(p.projection_converged and p.offset_converged for p in out),
        relinearizations=total)


def verify_boundary_points(session, problem: LateralProblem, stability_map, count: int = 5, *,
                           trim_kwargs: Mapping | None = None, points: int = 5,
                           max_solves: int = 10, steps: str = "adaptive",
                           progress: Callable[[int, int], None] | None = None) -> BoundaryVerification:
    """Check ``count`` points of a traced map's boundary against the patched nonlinear model.

    The points are spread by arc length over the boundary segments (not the limit
    stretches) of ``stability_map`` (:func:`jsblin.stability.region.stability_map` on
    :meth:`LateralProblem.equation` of ``problem``), scaled by the limit widths;
    each is projected onto the affine model's boundary and re-flown by
    :func:`verify_points`, with the map's zone and limit widths.

    Parameters
    ----------
    session : Session
        Loaded with :func:`increment_patch`, all increments zero.
    problem : LateralProblem
    stability_map : jsblin.stability.region.StabilityMap
    count : int
        Points to check (default 5).
    trim_kwargs, points, max_solves, steps, progress
        As for :func:`verify_points`.
    """
    segs = [s for s in stability_map.boundary if s.crossing != "limit" and len(s.points) > 1]
    if not segs:
        raise UsageError(f"the map has no stability boundary inside the limits {list(stability_map.limits)}: "
                         "nothing to verify; widen the limits")
    lim = stability_map.limits
    widths = (lim[1] - lim[0], lim[3] - lim[2])
    sample = sample_boundary([s.points for s in segs], count, scales=widths)
    crossings = [segs[k].mode or segs[k].crossing for k in sample.polyline]
    return verify_points(session, problem, stability_map.names, sample, crossings, scales=widths,
                         zone=stability_map.zone, trim_kwargs=trim_kwargs, points=points, max_solves=max_solves,
                         steps=steps, progress=progress)
