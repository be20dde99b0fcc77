"""Lateral stability derivatives of a trimmed JSBSim aircraft and their increments.

AEDC-TR-75 Sec. 5 maps stability in the plane of two of the nine lateral derivatives
(Eq. 92: CYb, CYp, CYr, Clb, Clp, Clr, Cnb, Cnp, Cnr). For a JSBSim aircraft jsblin

1. **measures** the aircraft's effective derivatives at the trim point from the
   model's own forces and moments (:func:`measure_lateral_derivatives`), not from its
   XML, which in general holds tables, nonlinear terms and moments about another point;
2. **patches** the runtime copy with increment terms (:func:`increment_patch`):
   ``Delta C = dC * s`` with ``s`` = beta, p b/2V or r b/2V, driven by the properties
   ``jsblin/delta-<name>`` that :func:`set_increments` writes;
3. builds the **affine dependence** of the linear model on the increments
   (:func:`increment_matrices`): one dimensional column set per derivative, with the
   product-of-inertia coupling, in the units and axes of :func:`jsblin.linearize.linearize`;
4. turns that into the characteristic equation of the lateral model in absolute
   coefficient coordinates (:func:`lateral_characteristic_equation`), whose base point
   is the measured derivatives.

Axes, reference point and normalization
---------------------------------------
Every derivative here is **body-axis and about the centre of gravity**: the side force
is ``forces/fby-aero-lbs`` (body y), the moments ``moments/l-aero-lbsft`` and
``moments/n-aero-lbsft``, which JSBSim has already transferred from the aerodynamic
reference point to the c.g. (``M = M_rp + r x F``, FGAerodynamics::Run). They are
normalized by ``qbar S`` (side force) and ``qbar S b`` (moments) with the trim dynamic
pressure, per radian of sideslip ``beta`` and per unit of ``p b/2V`` and ``r b/2V``
(``V`` the true airspeed, as JSBSim's ``aero/bi2vel``), the nomenclature of
AEDC-TR-75. They therefore differ from an XML's coefficients about its reference point:
for the stock 737 the c.g. lies ahead of and below the reference point, which adds the
side force's arm to Cnb and Clb, and the drag's turn with sideslip adds ``-CD`` to CYb.

The increment patch adds the same kind of term: side-force increments act at the c.g.
(``apply_at_cg``, so they carry no moment), moment increments are body-axis moments.
Sideslip is perturbed through ``v`` at constant true airspeed and angle of attack
(``u = V cos(alpha) cos(beta)``, ``v = V sin(beta)``, ``w = V sin(alpha) cos(beta)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from jsblin.errors import UnknownNameError, UsageError
from jsblin.linear import BODY_STATES
from jsblin.units import KG_M2_PER_SLUG_FT2, KG_PER_SLUG, M_PER_FT, PA_PER_PSF

__all__ = [
    "LATERAL_DERIVATIVES",
    "LATERAL_STATES",
    "LATERAL_STATE_UNITS",
    "increment_property",
    "LateralGeometry",
    "LateralDerivatives",
    "measure_lateral_derivatives",
    "increment_patch",
    "set_increments",
    "get_increments",
    "increment_matrices",
    "LateralProblem",
    "lateral_problem",
    "lateral_characteristic_equation",
    "BoundarySample",
    "sample_boundary",
    "VerificationPoint",
    "BoundaryVerification",
    "verify_points",
    "verify_boundary_points",
    "BaseMargin",
    "base_point_margin",
]

#: The nine design parameters of AEDC-TR-75 Eq. 92, in its order.
LATERAL_DERIVATIVES = ("CYb", "CYp", "CYr", "Clb", "Clp", "Clr", "Cnb", "Cnp", "Cnr")
#: The lateral states of the body-axis model (AEDC-TR-75 Appendix A uses beta for v).
LATERAL_STATES = ("v", "p", "r", "phi")
LATERAL_STATE_UNITS = ("m/s", "rad/s", "rad/s", "rad")

# What each derivative multiplies: (JSBSim aerodynamic axis, variable, needs span b).
_AXIS = {"CY": "SIDE", "Cl": "ROLL", "Cn": "YAW"}
_VARIABLE = {"b": "beta", "p": "p_hat", "r": "r_hat"}
_JSBSIM_VARIABLE = {
    "b": ("aero/beta-rad",),
    "p": ("aero/bi2vel", "velocities/p-aero-rad_sec"),
    "r": ("aero/bi2vel", "velocities/r-aero-rad_sec"),
}
_NOTE = ("body axes about the c.g.; side force / (qbar S), moments / (qbar S b); per rad of beta and "
         "per unit of p b/2V, r b/2V (V true airspeed)")


def _check_name(name: str) -> str:
    if name not in LATERAL_DERIVATIVES:
        raise UnknownNameError(f"unknown lateral derivative {name!r}; allowed: {', '.join(LATERAL_DERIVATIVES)}")
    return name


def increment_property(name: str) -> str:
    """The JSBSim property that holds the increment of derivative ``name`` (``jsblin/delta-Cnb``)."""
    return f"jsblin/delta-{_check_name(name)}"


# ----------------------------------------------------------------------------------
# Measured derivatives
# ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class LateralGeometry:
    """Reference data of the trim point the derivatives and increment columns use.

    Attributes
    ----------
    wing_area_m2, span_m : float
        JSBSim's ``metrics/Sw-sqft`` and ``metrics/bw-ft``, in SI.
    qbar_pa, vt_m_s, rho_kg_m3 : float
        Dynamic pressure, true airspeed and density at the trim.
    mass_kg : float
    ixx_kg_m2, izz_kg_m2, ixz_kg_m2 : float
        Inertias about the c.g.; ``ixz_kg_m2`` is the product ``int x z dm`` in body
        axes, so that ``Ixx p_dot - Ixz r_dot = L`` and ``Izz r_dot - Ixz p_dot = N``.
    alpha_rad, beta_rad, theta_rad : float
        Trim angle of attack, sideslip and pitch attitude.
    u_m_s, v_m_s, w_m_s, p_rad_s, r_rad_s : float
        Trim body velocities and rates.
    """

    wing_area_m2: float
    span_m: float
    qbar_pa: float
    vt_m_s: float
    rho_kg_m3: float
    mass_kg: float
    ixx_kg_m2: float
    izz_kg_m2: float
    ixz_kg_m2: float
    alpha_rad: float
    beta_rad: float
    theta_rad: float
    u_m_s: float
    v_m_s: float
    w_m_s: float
    p_rad_s: float
    r_rad_s: float

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {k: float(v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class LateralDerivatives:
    """The effective lateral derivatives of an aircraft at a trim point.

    Attributes
    ----------
    values : dict of str to float
        The nine derivatives (:data:`LATERAL_DERIVATIVES`), per rad (see module notes).
    errors : dict of str to float
        Estimated absolute error of each: the spread between the 5- and 3-point
        formulas on the same evaluations (:func:`jsblin.jacobian.jacobian_with_error`);
        large where the model is not linear over the steps.
    steps : dict of str to float
        The perturbations: ``beta_rad``, ``p_hat``, ``r_hat`` (and ``p_rad_s``, ``r_rad_s``).
    points : int
        The Lagrange formula used (3, 5 or 7).
    geometry : LateralGeometry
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
    geometry: LateralGeometry
    axes: str = "body"
    reference_point: str = "cg"
    note: str = _NOTE

    def array(self, names: Sequence[str] = LATERAL_DERIVATIVES) -> np.ndarray:
        """The values of ``names``, in that order."""
        return np.array([self.values[_check_name(n)] for n in names])

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return {"values": dict(self.values), "errors": dict(self.errors), "steps": dict(self.steps),
                "points": self.points, "axes": self.axes, "reference_point": self.reference_point,
                "note": self.note, "geometry": self.geometry.to_dict()}


def _geometry(session, x0: np.ndarray, u0: np.ndarray) -> LateralGeometry:
    session.xdot(x0, u0)
    mp = session.mass_properties()
    u, w, theta, v, p, r = (float(x0[i]) for i in (0, 1, 3, 4, 5, 6))
    vt = math.sqrt(u * u + v * v + w * w)
    qbar = session.get_property("aero/qbar-psf") * PA_PER_PSF
    return LateralGeometry(
        wing_area_m2=session.get_property("metrics/Sw-sqft") * M_PER_FT**2,
        span_m=session.get_property("metrics/bw-ft") * M_PER_FT,
        qbar_pa=qbar,
        vt_m_s=vt,
        rho_kg_m3=2.0 * qbar / (vt * vt),
        mass_kg=session.get_property("inertia/mass-slugs") * KG_PER_SLUG,
        ixx_kg_m2=mp.ixx_kg_m2,
        izz_kg_m2=mp.izz_kg_m2,
        ixz_kg_m2=_ixz_integral_kg_m2(session),
        alpha_rad=math.atan2(w, u),
        beta_rad=math.asin(max(-1.0, min(1.0, v / vt))),
        theta_rad=theta,
        u_m_s=u, v_m_s=v, w_m_s=w, p_rad_s=p, r_rad_s=r,
    )


def _ixz_integral_kg_m2(session) -> float:
    """``int x z dm`` (body axes), from JSBSim's ``inertia/ixz-slugs_ft2``.

    JSBSim 1.3.3 reports the product with the sign it carries in its inertia tensor's
    off-diagonal, i.e. ``-int x z dm`` (measured: a pure rolling-moment increment on
    the 737 gives ``r_dot / p_dot = Ixz / Izz`` only with the sign flipped; the test
    of the increment patch checks it). The runtime copy therefore carries Table VI's
    product negated in ``<ixz>`` (:func:`jsblin.aircraft.build_runtime`), and this equals
    ``Session.mass_properties().ixz_kg_m2``.
    """
    return -session.get_property("inertia/ixz-slugs_ft2") * KG_M2_PER_SLUG_FT2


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
    b_m, vt = geo.span_m, geo.vt_m_s
    to_hat = b_m / (2.0 * vt)
    qs = session.get_property("aero/qbar-psf") * session.get_property("metrics/Sw-sqft")
    b_ft = session.get_property("metrics/bw-ft")

    def coefficients(z: np.ndarray) -> np.ndarray:
        session.xdot(_air_state(x0, z[0], z[1], z[2], b_m), u0)
        return np.array([session.get_property("forces/fby-aero-lbs") / qs,
                         session.get_property("moments/l-aero-lbsft") / (qs * b_ft),
                         session.get_property("moments/n-aero-lbsft") / (qs * b_ft)])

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
    return LateralDerivatives(values=values, errors=errors, steps=steps, points=points, geometry=geo)


# ----------------------------------------------------------------------------------
# The increment patch
# ----------------------------------------------------------------------------------


def increment_patch(names: Sequence[str] = LATERAL_DERIVATIVES) -> tuple[tuple[str, str], ...]:
    """``extra_functions`` for :func:`jsblin.aircraft.build_runtime`: increment terms.

    For each derivative a property ``jsblin/delta-<name>`` is declared (value 0) in
    ``<aerodynamics>`` and a function is added to its axis:

    - ``CYb, CYp, CYr``: SIDE (wind y, which is body y at zero sideslip), applied at the
      c.g. (``apply_at_cg="true"``: no moment from the reference-point arm),
      ``qbar S dC s``;
    - ``Cl*``, ``Cn*``: ROLL, YAW (body axes), ``qbar S b dC s``,

    with ``s`` = ``aero/beta-rad``, or ``aero/bi2vel`` times the body rate
    ``velocities/p-aero-rad_sec`` or ``r-aero-rad_sec``. With every increment zero the
    patched model flies exactly as the stock one.

    Parameters
    ----------
    names : sequence of str
        Which derivatives to patch (default all nine, so one runtime copy serves every map).
    """
    out: list[tuple[str, str]] = []
    names = tuple(_check_name(n) for n in names)
    for name in names:
        out.append(("", f'<property value="0">{increment_property(name)}</property>'))
    for name in names:
        kind, var = name[:-1], name[-1]
        props = ["aero/qbar-psf", "metrics/Sw-sqft"]
        if kind != "CY":
            props.append("metrics/bw-ft")
        props += list(_JSBSIM_VARIABLE[var]) + [increment_property(name)]
        body = "".join(f"<property>{p}</property>" for p in props)
        at_cg = ' apply_at_cg="true"' if kind == "CY" else ""
        unit = "lbs" if kind == "CY" else "lbsft"
        out.append((_AXIS[kind],
                    f'<function name="jsblin/increment/{name}-{unit}"{at_cg}>'
                    f"<description>jsblin derivative increment: delta {name} times "
                    f"{_VARIABLE[var]}</description><product>{body}</product></function>"))
    return tuple(out)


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
# The affine dependence of A on the increments
# ----------------------------------------------------------------------------------


def _inertia_inverse(geo: LateralGeometry) -> np.ndarray:
    """``inv([[Ixx, -Ixz], [-Ixz, Izz]])``: (L, N) -> (p_dot, r_dot)."""
    m = np.array([[geo.ixx_kg_m2, -geo.ixz_kg_m2], [-geo.ixz_kg_m2, geo.izz_kg_m2]])
    return np.linalg.inv(m)


def _variable_gradient(geo: LateralGeometry, var: str) -> np.ndarray:
    """Gradient over the 9 body states of ``qbar * s`` (s = beta, p b/2V, r b/2V), Pa per state unit.

    Exact at any trim: the terms through ``qbar(V)`` and ``1/V`` vanish at a wings-level
    trim with zero sideslip and rates, but are kept so the columns stay right elsewhere.
    """
    u, v, w, vt, b = geo.u_m_s, geo.v_m_s, geo.w_m_s, geo.vt_m_s, geo.span_m
    q = geo.qbar_pa
    g = np.zeros(len(BODY_STATES))
    iu, iw, iv, ip, ir = (BODY_STATES.index(s) for s in ("u", "w", "v", "p", "r"))
    vel = np.array([u, v, w])
    dq = geo.rho_kg_m3 * vel  # d qbar / d(u, v, w)
    if var == "b":
        # beta = atan2(v, sqrt(u^2 + w^2)), as JSBSim's aero/beta-rad
        muw2 = u * u + w * w
        muw = math.sqrt(muw2)
        dbeta = np.array([-v * u / (muw * vt * vt), muw / (vt * vt), -v * w / (muw * vt * vt)])
        s = math.atan2(v, muw)
        grad_uvw = q * dbeta + s * dq
    else:
        rate = geo.p_rad_s if var == "p" else geo.r_rad_s
        s = rate * b / (2.0 * vt)
        grad_uvw = s * dq - q * rate * b / 2.0 * vel / vt**3
        g[ip if var == "p" else ir] = q * b / (2.0 * vt)
    g[iu], g[iv], g[iw] = grad_uvw
    return g


def increment_matrices(geometry: LateralGeometry, names: Sequence[str] = LATERAL_DERIVATIVES,
                       states: Sequence[str] = BODY_STATES) -> np.ndarray:
    """dA/d(derivative) for each of ``names``: the change of the linear model per unit increment.

    A side-force increment changes ``v_dot`` by ``dFy/m``; a rolling- or
    yawing-moment increment changes ``p_dot`` and ``r_dot`` through the
    product-of-inertia coupling ``[Ixx -Ixz; -Ixz Izz] [p_dot r_dot] = [L N]``.

    Parameters
    ----------
    geometry : LateralGeometry
    names : sequence of str
        Derivatives (:data:`LATERAL_DERIVATIVES`).
    states : sequence of str
        Rows and columns wanted: any subset of the 9 body states, in any order (e.g.
        :data:`LATERAL_STATES`); the units are those of :func:`jsblin.linearize.linearize`.

    Returns
    -------
    ndarray, shape (len(names), n, n)
        In A's units (1/s, rad/s^2 per m/s, ...) per unit of the derivative (per rad).
    """
    names = tuple(_check_name(n) for n in names)
    idx = []
    for s in states:
        if s not in BODY_STATES:
            raise UnknownNameError(f"unknown state {s!r}; allowed: {', '.join(BODY_STATES)}")
        idx.append(BODY_STATES.index(s))
    geo = geometry
    inv = _inertia_inverse(geo)
    iv, ip, ir = (BODY_STATES.index(s) for s in ("v", "p", "r"))
    n = len(BODY_STATES)
    out = np.zeros((len(names), n, n))
    for k, name in enumerate(names):
        kind, var = name[:-1], name[-1]
        grad = _variable_gradient(geo, var) * geo.wing_area_m2  # N per state unit, per unit dC
        if kind == "CY":
            out[k, iv] = grad / geo.mass_kg
        else:
            grad = grad * geo.span_m  # N m
            lm = (1.0, 0.0) if kind == "Cl" else (0.0, 1.0)
            pr = inv @ np.array(lm)
            out[k, ip] = pr[0] * grad
            out[k, ir] = pr[1] * grad
    return out[:, idx][:, :, idx]


# ----------------------------------------------------------------------------------
# The lateral problem
# ----------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LateralProblem:
    """A trimmed, linearized aircraft's lateral model as an affine function of its derivatives.

    ``A(X) = A + sum_k (X_k - X0_k) dA_k`` with ``X0`` the measured derivatives.

    Attributes
    ----------
    aircraft : str
    condition : dict
        The linear model's condition document.
    fcs : str
    states : tuple of str
        :data:`LATERAL_STATES`.
    state_units : tuple of str
    A : ndarray, shape (4, 4)
        The lateral block (rows and columns v, p, r, phi) of the 9-state body-axis A.
    sensitivities : dict of str to ndarray (4, 4)
        dA/dX for each of the nine derivatives.
    derivatives : LateralDerivatives
        The base point X0 (and how it was measured).
    coupling : float
        Largest |entry| of the 9-state A coupling lateral and longitudinal states
        (rows or columns u, w, q, theta against v, p, r, phi), after scaling velocities
        by V: the error of treating the lateral block alone.
    lateral_eigenvalues : tuple of complex
        The 9-state model's roots named dutch_roll, roll, spiral (or roll_spiral) by
        :func:`jsblin.modes.analyze_modes`, 1/s.
    """

    aircraft: str
    condition: dict
    fcs: str
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    A: np.ndarray
    sensitivities: dict
    derivatives: LateralDerivatives
    coupling: float
    lateral_eigenvalues: tuple[complex, ...] = field(default_factory=tuple)

    def matrix(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """The lateral A with some derivatives set to absolute ``values`` (name -> per rad)."""
        a = self.A.copy()
        for name, value in (values or {}).items():
            a += (float(value) - self.derivatives.values[_check_name(name)]) * self.sensitivities[name]
        return a

    def roots(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """Eigenvalues of :meth:`matrix`, 1/s."""
        return np.linalg.eigvals(self.matrix(values))

    def to_dict(self) -> dict:
        """JSON-ready dict (matrices as nested lists)."""
        return {"aircraft": self.aircraft, "fcs": self.fcs, "states": list(self.states),
                "state_units": list(self.state_units), "A": self.A.tolist(),
                "sensitivities": {k: v.tolist() for k, v in self.sensitivities.items()},
                "derivatives": self.derivatives.to_dict(), "coupling": self.coupling,
                "lateral_eigenvalues": [[z.real, z.imag] for z in self.lateral_eigenvalues]}


_LATERAL_MODES = ("dutch_roll", "roll", "spiral", "roll_spiral")


def lateral_problem(model, derivatives: LateralDerivatives) -> LateralProblem:
    """The lateral problem of a body-axis :class:`~jsblin.linear.LinearModel` and its derivatives.

    Parameters
    ----------
    model : LinearModel
        From :func:`jsblin.linearize.linearize` with ``axes="body"`` (the 9 body states).
    derivatives : LateralDerivatives
        Measured at the same trim point (:func:`measure_lateral_derivatives`).
    """
    from jsblin.modes import analyze_modes

    if tuple(model.states) != BODY_STATES:
        raise UsageError(f"the lateral problem needs the body-axis model ({', '.join(BODY_STATES)}); "
                         f"got states {', '.join(model.states)}")
    A9 = np.asarray(model.A, dtype=float)
    lat = [BODY_STATES.index(s) for s in LATERAL_STATES]
    lon = [BODY_STATES.index(s) for s in ("u", "w", "q", "theta")]
    vt = derivatives.geometry.vt_m_s
    scale = np.array([vt if s in ("u", "v", "w") else 1.0 for s in BODY_STATES])
    scaled = A9 * scale[None, :] / scale[:, None]  # velocities as angles v/V
    coupling = float(max(np.abs(scaled[np.ix_(lat, lon)]).max(), np.abs(scaled[np.ix_(lon, lat)]).max()))
    dA = increment_matrices(derivatives.geometry, LATERAL_DERIVATIVES, LATERAL_STATES)
    table = analyze_modes(A9, BODY_STATES, trim_speed_m_s=vt)
    eig = tuple(complex(z) for m in table.modes if m.name in _LATERAL_MODES for z in m.eigenvalues)
    return LateralProblem(
        aircraft=model.aircraft,
        condition=dict(model.condition),
        fcs=str(model.provenance.get("fcs", "")),
        states=LATERAL_STATES,
        state_units=LATERAL_STATE_UNITS,
        A=A9[np.ix_(lat, lat)].copy(),
        sensitivities={n: dA[k] for k, n in enumerate(LATERAL_DERIVATIVES)},
        derivatives=derivatives,
        coupling=coupling,
        lateral_eigenvalues=eig,
    )


def lateral_characteristic_equation(problem: LateralProblem, params: Sequence[str]):
    """det(lambda I - A(X)) of the lateral model in the derivatives ``params``.

    Parameters
    ----------
    problem : LateralProblem
    params : sequence of str
        Any of :data:`LATERAL_DERIVATIVES` (two for a map, one for a locus, more for
        stacked maps), in absolute coefficient coordinates with the measured values as
        the base point.

    Returns
    -------
    jsblin.stability.polynomial.CharacteristicEquation
        Affine in ``params`` (exact gradients); a real-root crossing is named ``spiral``
        and a complex one ``dutch_roll``.
    """
    from jsblin.stability.polynomial import CharacteristicEquation

    params = tuple(_check_name(p) for p in params)
    if not params:
        raise UsageError(f"give at least one design parameter among {', '.join(LATERAL_DERIVATIVES)}")
    if len(set(params)) != len(params):
        raise UsageError(f"design parameters must be distinct, got {', '.join(params)}")
    base = [problem.derivatives.values[p] for p in params]
    return CharacteristicEquation.from_affine_matrix(
        problem.A, [problem.sensitivities[p] for p in params], params, base,
        units=tuple("1/rad" for _ in params),
        crossing_modes={"real": "spiral", "complex": "dutch_roll"},
        description=f"lateral characteristic equation of {problem.aircraft} (v, p, r, phi; body axes) "
                    f"in {', '.join(params)}, base point = measured derivatives")


# ----------------------------------------------------------------------------------
# Verification of a traced boundary against the nonlinear model
# ----------------------------------------------------------------------------------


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
class _ZeroSearch:
    """How a bracketed solve of ``f(s) = 0`` along a line ended (see :func:`_bracketed_zero`)."""

    s: float
    value: float
    converged: bool
    evaluations: int
    note: str


def _bracketed_zero(f, f0: float, guess: float, *, xtol: float, ftol: float, max_evals: int,
                    max_distance: float, min_step: float) -> _ZeroSearch:
    """The zero of ``f`` nearest ``s = 0`` (``f(0) = f0`` given): bracket, then Illinois.

    The search steps from 0 by 1.5 ``guess`` (clipped to ``[min_step, max_distance]``), then
    by secant extrapolations overshot by half again (so a locally linear ``f`` is
    bracketed by the next step), at most 4 times the previous step; if ``|f|`` grows on
    the first step it tries the other side once. Inside a sign change it runs the
    Illinois variant of false position, which keeps the zero bracketed and so converges
    on any continuous ``f`` (``max Re`` of a set of roots is continuous but has kinks
    where the largest root changes). Converged when ``|f| <= ftol`` or the bracket is
    at most ``xtol`` wide; otherwise ``note`` says why not and ``s`` is the last
    estimate (NaN when no sign change was found). A non-finite ``f`` stops the solve.
    """
    if not math.isfinite(f0):
        return _ZeroSearch(math.nan, f0, False, 0, "f is not finite at the start")
    if abs(f0) <= ftol:
        return _ZeroSearch(0.0, f0, True, 0, "already within ftol at the start")
    evals = 0
    # the first step overshoots the guess by half, so a good guess brackets at once
    step = 1.5 * guess if (math.isfinite(guess) and guess != 0.0) else min_step
    step = math.copysign(min(max(abs(step), min_step), max_distance), step)
    s_prev, f_prev, s = 0.0, f0, step
    turned = False
    while True:
        if evals >= max_evals:
            return _ZeroSearch(math.nan, math.nan, False, evals,
                               f"no sign change after {evals} evaluations (searched to s = {s_prev:+.3g})")
        fs = f(s)
        evals += 1
        if not math.isfinite(fs):
            return _ZeroSearch(math.nan, fs, False, evals, f"f is not finite at s = {s:+.3g}")
        if abs(fs) <= ftol:
            return _ZeroSearch(s, fs, True, evals, "within ftol")
        if (fs > 0.0) != (f_prev > 0.0):
            break
        if abs(fs) < abs(f_prev):
            last = s - s_prev
            d = -1.5 * fs * last / (fs - f_prev)  # same sign as last: f approaches zero that way
            d = math.copysign(min(max(abs(d), xtol), 4.0 * abs(last)), last)
            s_prev, f_prev, s = s, fs, s + d
        elif not turned:
            turned = True
            s_prev, f_prev, s = 0.0, f0, -step
        else:
            return _ZeroSearch(math.nan, math.nan, False, evals,
                               "|f| grows on both sides of the start: no zero found nearby")
        if abs(s) > max_distance:
            return _ZeroSearch(math.nan, math.nan, False, evals,
                               f"no sign change within {max_distance:.3g} of the start")
    a, fa, b, fb = s_prev, f_prev, s, fs
    while abs(b - a) > xtol:
        if evals >= max_evals:
            c = b - fb * (b - a) / (fb - fa)
            return _ZeroSearch(c, math.nan, False, evals,
                               f"bracket still {abs(b - a):.2g} wide after {evals} evaluations")
        c = b - fb * (b - a) / (fb - fa)
        if not min(a, b) < c < max(a, b):
            c = 0.5 * (a + b)
        fc = f(c)
        evals += 1
        if not math.isfinite(fc):
            return _ZeroSearch(math.nan, fc, False, evals, f"f is not finite at s = {c:+.3g}")
        if abs(fc) <= ftol:
            return _ZeroSearch(c, fc, True, evals, "within ftol")
        if (fc > 0.0) != (fb > 0.0):
            a, fa = b, fb
        else:
            fa *= 0.5  # Illinois: the end kept twice in a row has its weight halved
        b, fb = c, fc
    return _ZeroSearch(b, fb, True, evals, "bracket within xtol")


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

    def to_records(self) -> list[dict]:
        """The ``verification`` list of the map document."""
        return [p.to_dict() for p in self.points]


def _relinearized_roots(session, trim_kwargs: Mapping, points: int) -> tuple[np.ndarray, str]:
    from jsblin.linearize import linearize
    from jsblin.trim import trim

    tp = trim(session, **dict(trim_kwargs))
    model = linearize(session, tp, points=points)
    lat = [BODY_STATES.index(s) for s in LATERAL_STATES]
    return np.linalg.eigvals(np.asarray(model.A)[np.ix_(lat, lat)]), tp.how


def _worst(values) -> float:
    values = [abs(v) for v in values]
    return math.nan if any(math.isnan(v) for v in values) else max(values, default=0.0)


def verify_points(session, problem: LateralProblem, params: Sequence[str], sample: BoundarySample,
                  crossings: Sequence[str] | None = None, *, scales: Sequence[float] = (1.0, 1.0),
                  zone: float = 1.0 / 300.0, trim_kwargs: Mapping | None = None, points: int = 5,
                  max_solves: int = 10) -> BoundaryVerification:
    """Check sampled boundary points in the patched, re-trimmed and re-linearized aircraft.

    For each point of ``sample``:

    1. **projection** onto the affine model's exact boundary: along the trace's normal,
       ``max Re`` of the roots of :func:`lateral_characteristic_equation` is driven to
       zero by :func:`_bracketed_zero` (pure numpy, to 1e-12 per rad). How far that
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
        From :func:`sample_boundary`.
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
    """
    from jsblin.errors import JsblinError

    params = tuple(_check_name(p) for p in params)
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
    eq = lateral_characteristic_equation(problem, params)
    base = np.array([problem.derivatives.values[p] for p in params])
    crossings = tuple(crossings) if crossings is not None else ("",) * len(sample.points)

    def affine(x: np.ndarray) -> float:
        return float(np.max(eq.roots(x).real))

    out = []
    total = 0
    try:
        for i, (pt, nrm) in enumerate(zip(sample.points, sample.normals)):
            pt, nrm = np.asarray(pt, dtype=float), np.asarray(nrm, dtype=float)
            per_scaled = float(np.hypot(*(nrm / widths)))  # scaled length of a unit step along nrm
            reach = 20.0 * zone / per_scaled  # per rad along nrm

            # 1. projection onto the affine model's boundary
            m_traced = affine(pt)
            h = 1e-3 * zone / per_scaled
            slope = (affine(pt + h * nrm) - affine(pt - h * nrm)) / (2.0 * h)
            if slope < 0.0:  # orient the normal out of the stable region
                nrm, slope = -nrm, -slope
            proj = _bracketed_zero(lambda s: affine(pt + s * nrm), m_traced, -m_traced / slope if slope else math.nan,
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
                    lam, how = _relinearized_roots(session, trim_kwargs, points)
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
                cross = _ZeroSearch(math.nan, math.nan, False, 0,
                                    "not solved (max_solves 1)" if max_solves <= 1 else "the trim failed")
            else:
                cross = _bracketed_zero(flown, m0, -m0 / slope_q if slope_q else math.nan,
                                        xtol=1e-9, ftol=0.0, max_evals=max_solves - 1, max_distance=reach,
                                        min_step=1e-8)
                if failure:
                    cross = _ZeroSearch(cross.s, cross.value, False, cross.evaluations,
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
                           max_solves: int = 10) -> BoundaryVerification:
    """Check ``count`` points of a traced map's boundary against the patched nonlinear model.

    The points are spread by arc length over the boundary segments (not the limit
    stretches) of ``stability_map`` (:func:`jsblin.stability.region.stability_map` on
    :func:`lateral_characteristic_equation` of ``problem``), scaled by the limit widths;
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
    trim_kwargs, points, max_solves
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
                         zone=stability_map.zone, trim_kwargs=trim_kwargs, points=points, max_solves=max_solves)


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


def _point_segment(c: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[float, np.ndarray]:
    d = b - a
    t = 0.0 if not np.any(d) else float(np.clip(np.dot(c - a, d) / np.dot(d, d), 0.0, 1.0))
    q = a + t * d
    return float(np.hypot(*(c - q))), q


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
            dist, q = _point_segment(c, a, b)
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
