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
from jsblin.units import KG_M2_PER_SLUG_FT2, KG_PER_SLUG, M_PER_FT, N_PER_LBF, PA_PER_PSF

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
    of the increment patch checks it).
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
