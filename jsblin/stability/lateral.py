"""The lateral characteristic equation of AEDC-TR-75 Sec. 5 and Appendix A, as an affine matrix.

A body-axis lateral model in (beta or v, p, r, phi) whose matrix is affine in the nine
nondimensional derivatives X = (CYb, CYp, CYr, Clb, Clp, Clr, Cnb, Cnp, Cnr) (Eq. 92):

    beta_dot = Y_b beta + (Y_p + sin alpha) p - (cos alpha - Y_r) r + (g/V) cos theta phi
    p_dot    = C1 (L_b + C2 N_b) beta + ...        (product-of-inertia coupling)
    r_dot    = C1 (N_b + C3 L_b) beta + ...
    phi_dot  = p + tan theta r

with Y_b = qbar S CYb / (m V), Y_p = qbar S b CYp / (2 m V^2), L_b = qbar S b Clb / Ix,
L_p = qbar S b^2 Clp / (2 V Ix), ..., C1 = 1 / (1 - Ixz^2 / (Ix Iz)), C2 = Ixz / Ix,
C3 = Ixz / Iz (Ix p_dot - Ixz r_dot = L, Iz r_dot - Ixz p_dot = N; Ixz = integral of
x z dm). Its characteristic polynomial is Appendix A's F_0 .. F_3 once the print errors
listed in ``aircraft/twinjet-fighter/aircraft.toml`` are mended (checked symbolically).

The derivative sensitivities dA/dC (:func:`lateral_sensitivities`) come in the two
forms a lateral model is written in:

- states with ``beta`` (rad): Appendix A's wings-level equation above, for the data sets
  of AEDC-TR-75 (:data:`LATERAL_STATES`);
- states with ``v`` (m/s), among the 9 body states ``u, w, q, theta, v, p, r, phi, psi``
  of TM-78710: the chain rule of ``qbar(V) s(u, v, w, p, r)`` at the aircraft's trim
  state, exact at any trim (sideslip, rates), in the units of
  :func:`jsblin.linearize.linearize` -- the form a trimmed JSBSim aircraft's measured
  model needs (:data:`LATERAL_BODY_STATES`, :class:`LateralProblem`).

A trimmed aircraft's measured A matrix (or its lateral block) and its measured
derivatives then give a :class:`CharacteristicEquation` in absolute coefficient
coordinates (:func:`lateral_equation`, :meth:`LateralProblem.equation`). Everything is
SI (rad, s, kg, m).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from jsblin.errors import AircraftFileError, UnknownNameError, UsageError
from jsblin.linear import BODY_STATES
from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.units import G0_M_S2, KG_M2_PER_SLUG_FT2, KG_PER_SLUG, M_PER_FT, PA_PER_PSF, RAD_PER_DEG

__all__ = [
    "LATERAL_DERIVATIVES",
    "LATERAL_STATES",
    "LATERAL_BODY_STATES",
    "LATERAL_BODY_STATE_UNITS",
    "LATERAL_CROSSING_MODES",
    "LateralAircraft",
    "LateralProblem",
    "lateral_problem",
    "check_derivative",
    "load_lateral_aircraft",
    "lateral_aircraft_names",
    "lateral_sensitivities",
    "lateral_matrix",
    "lateral_equation",
]

LATERAL_DERIVATIVES = ("CYb", "CYp", "CYr", "Clb", "Clp", "Clr", "Cnb", "Cnp", "Cnr")
"""The nine design parameters of Eq. 92, in that order."""

LATERAL_STATES = ("beta", "p", "r", "phi")
"""State order of :func:`lateral_matrix`: sideslip (rad), roll and yaw rate (rad/s), bank (rad)."""

LATERAL_BODY_STATES = ("v", "p", "r", "phi")
"""The lateral states of the 9-state body-axis model (TM-78710): side velocity (m/s), roll
and yaw rate (rad/s), bank (rad); the states of :class:`LateralProblem`."""

LATERAL_BODY_STATE_UNITS = ("m/s", "rad/s", "rad/s", "rad")
"""Units of :data:`LATERAL_BODY_STATES`."""

LATERAL_CROSSING_MODES = {"real": "spiral", "complex": "dutch_roll", "complex_low": "roll_spiral"}
"""What a lateral stability boundary is named by the root crossing there (Figs. 12-13):
a real root through zero is the spiral mode, a complex pair through the imaginary axis
the Dutch roll, or the coupled roll-spiral oscillation when another (the Dutch-roll)
pair of higher frequency is present."""

# beta-derivatives are per rad of sideslip; p- and r-derivatives per rad of p b / 2V
_UNITS = ("1/rad",) * 9


@dataclass(frozen=True)
class LateralAircraft:
    """Aircraft and flight-condition data of the lateral equation, SI.

    Attributes
    ----------
    name : str
        Aircraft name.
    mass_kg, wing_area_m2, span_m : float
        m, S, b.
    ixx_kg_m2, izz_kg_m2, ixz_kg_m2 : float
        Body-axis inertias, Ixz = integral of x z dm (Ix p_dot - Ixz r_dot = L).
    qbar_pa, airspeed_m_s : float
        Dynamic pressure and true airspeed.
    alpha_rad, theta_rad : float
        Trim angle of attack (body x-axis to velocity) and pitch attitude.
    derivatives : mapping of str to float
        Base values of the nine nondimensional derivatives, 1/rad.
    g_m_s2 : float
        Gravity.
    source : str
        Where the data come from.
    reference_roots : tuple of complex
        The source's base-point roots, 1/s (empty when it gives none).
    reference_modes : tuple of str
        Their mode names.
    beta_rad, p_rad_s, r_rad_s : float
        Trim sideslip and body rates (default 0: wings level, as Appendix A).
    u_m_s, v_m_s, w_m_s : float
        Trim body velocities; by default ``V cos(alpha) cos(beta)``, ``V sin(beta)``,
        ``V sin(alpha) cos(beta)``. A measured trim gives its own, with
        ``airspeed_m_s = sqrt(u^2 + v^2 + w^2)``.
    rho_kg_m3 : float
        Air density, by default ``2 qbar / V^2``.

    Only the body-state (``v``) sensitivities use the trim state beyond ``alpha`` and
    ``theta``; Appendix A's ``beta`` form is the wings-level equation.
    """

    name: str
    mass_kg: float
    wing_area_m2: float
    span_m: float
    ixx_kg_m2: float
    izz_kg_m2: float
    ixz_kg_m2: float
    qbar_pa: float
    airspeed_m_s: float
    alpha_rad: float
    theta_rad: float
    derivatives: Mapping[str, float] = field(default_factory=dict)
    g_m_s2: float = G0_M_S2
    source: str = ""
    reference_roots: tuple[complex, ...] = ()
    reference_modes: tuple[str, ...] = ()
    beta_rad: float = 0.0
    p_rad_s: float = 0.0
    r_rad_s: float = 0.0
    u_m_s: float = math.nan
    v_m_s: float = math.nan
    w_m_s: float = math.nan
    rho_kg_m3: float = math.nan

    def __post_init__(self) -> None:
        v, a, b = self.airspeed_m_s, self.alpha_rad, self.beta_rad
        defaults = {"u_m_s": v * math.cos(a) * math.cos(b), "v_m_s": v * math.sin(b),
                    "w_m_s": v * math.sin(a) * math.cos(b), "rho_kg_m3": 2.0 * self.qbar_pa / (v * v)}
        for key, value in defaults.items():
            if math.isnan(getattr(self, key)):
                object.__setattr__(self, key, value)  # frozen: derived once, here

    def derivative_vector(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """The nine derivatives in :data:`LATERAL_DERIVATIVES` order, with ``overrides``."""
        values = dict(self.derivatives)
        for key, value in (overrides or {}).items():
            values[check_derivative(key)] = float(value)
        missing = [k for k in LATERAL_DERIVATIVES if k not in values]
        if missing:
            raise UsageError(f"lateral derivatives {', '.join(missing)} of {self.name} are not given")
        return np.array([values[k] for k in LATERAL_DERIVATIVES], dtype=float)


def check_derivative(name: str) -> str:
    """``name`` if it is one of :data:`LATERAL_DERIVATIVES`, else an UnknownNameError listing them."""
    if name not in LATERAL_DERIVATIVES:
        raise UnknownNameError(f"unknown lateral derivative {name!r}; allowed: {', '.join(LATERAL_DERIVATIVES)}")
    return name


def _state_indices(states: Sequence[str]) -> tuple[int, str, int, int]:
    states = list(states)
    side = "beta" if "beta" in states else ("v" if "v" in states else None)
    if side is None or "p" not in states or "r" not in states:
        raise UnknownNameError(f"the lateral states need 'beta' or 'v', 'p' and 'r'; got {', '.join(states)}")
    return states.index(side), side, states.index("p"), states.index("r")


def lateral_sensitivities(aircraft: LateralAircraft, states: Sequence[str] = LATERAL_STATES,
                          names: Sequence[str] = LATERAL_DERIVATIVES) -> np.ndarray:
    """dA/dC for each of ``names``: the change of the lateral matrix per unit of each derivative.

    Parameters
    ----------
    aircraft : LateralAircraft
    states : sequence of str
        The state order of the matrix the sensitivities are for. With ``beta`` (rad),
        ``p`` and ``r``: Appendix A's wings-level equation (any other states get zero
        rows and columns). With ``v`` (m/s) and no ``beta``: the body-axis model, any
        subset of the 9 body states (:data:`jsblin.linear.BODY_STATES`) in any order,
        exact at the aircraft's trim state (see :func:`_body_sensitivities`).
    names : sequence of str
        Derivatives (:data:`LATERAL_DERIVATIVES`, the default, in that order).

    Returns
    -------
    ndarray, shape (len(names), n, n), n = len(states)
        In the matrix's units per unit (1/rad) of each derivative.
    """
    names = tuple(check_derivative(n) for n in names)
    _, side, _, _ = _state_indices(states)
    if side == "v":
        return _body_sensitivities(aircraft, names, states)
    full = _beta_sensitivities(aircraft, states)
    return full[[LATERAL_DERIVATIVES.index(n) for n in names]]


def _beta_sensitivities(ac: LateralAircraft, states: Sequence[str]) -> np.ndarray:
    """Appendix A's dA/dC of the nine derivatives in states with ``beta``, shape (9, n, n)."""
    i_s, side, i_p, i_r = _state_indices(states)
    n = len(states)
    q, s, b, m, v = ac.qbar_pa, ac.wing_area_m2, ac.span_m, ac.mass_kg, ac.airspeed_m_s
    det = ac.ixx_kg_m2 * ac.izz_kg_m2 - ac.ixz_kg_m2**2
    # moment per unit state: beta, p and r (as p b / 2V)
    per_state = {i_s: 1.0, i_p: b / (2.0 * v), i_r: b / (2.0 * v)}
    # a side force per unit state enters beta_dot divided by m V
    side_scale = 1.0 / (m * v)
    out = np.zeros((9, n, n))
    for k, name in enumerate(LATERAL_DERIVATIVES):
        col = {"b": i_s, "p": i_p, "r": i_r}[name[-1]]
        axis = name[1]  # Y, l or n
        if axis == "Y":
            out[k, i_s, col] = q * s * per_state[col] * side_scale
        elif axis == "l":
            moment = q * s * b * per_state[col]
            out[k, i_p, col] = ac.izz_kg_m2 * moment / det
            out[k, i_r, col] = ac.ixz_kg_m2 * moment / det
        else:
            moment = q * s * b * per_state[col]
            out[k, i_p, col] = ac.ixz_kg_m2 * moment / det
            out[k, i_r, col] = ac.ixx_kg_m2 * moment / det
    return out


def _inertia_inverse(ac: LateralAircraft) -> np.ndarray:
    """``inv([[Ixx, -Ixz], [-Ixz, Izz]])``: (L, N) -> (p_dot, r_dot)."""
    m = np.array([[ac.ixx_kg_m2, -ac.ixz_kg_m2], [-ac.ixz_kg_m2, ac.izz_kg_m2]])
    return np.linalg.inv(m)


def _variable_gradient(ac: LateralAircraft, var: str) -> np.ndarray:
    """Gradient over the 9 body states of ``qbar * s`` (s = beta, p b/2V, r b/2V), Pa per state unit.

    Exact at any trim: the terms through ``qbar(V)`` and ``1/V`` vanish at a wings-level
    trim with zero sideslip and rates, but are kept so the columns stay right elsewhere.
    """
    u, v, w, vt, b = ac.u_m_s, ac.v_m_s, ac.w_m_s, ac.airspeed_m_s, ac.span_m
    q = ac.qbar_pa
    g = np.zeros(len(BODY_STATES))
    iu, iw, iv, ip, ir = (BODY_STATES.index(s) for s in ("u", "w", "v", "p", "r"))
    vel = np.array([u, v, w])
    dq = ac.rho_kg_m3 * vel  # d qbar / d(u, v, w)
    if var == "b":
        # beta = atan2(v, sqrt(u^2 + w^2)), as JSBSim's aero/beta-rad
        muw2 = u * u + w * w
        muw = math.sqrt(muw2)
        dbeta = np.array([-v * u / (muw * vt * vt), muw / (vt * vt), -v * w / (muw * vt * vt)])
        s = math.atan2(v, muw)
        grad_uvw = q * dbeta + s * dq
    else:
        rate = ac.p_rad_s if var == "p" else ac.r_rad_s
        s = rate * b / (2.0 * vt)
        grad_uvw = s * dq - q * rate * b / 2.0 * vel / vt**3
        g[ip if var == "p" else ir] = q * b / (2.0 * vt)
    g[iu], g[iv], g[iw] = grad_uvw
    return g


def _body_sensitivities(ac: LateralAircraft, names: Sequence[str], states: Sequence[str]) -> np.ndarray:
    """dA/dC in body states (``v``, m/s): the chain rule at the trim state.

    A side-force increment changes ``v_dot`` by ``dFy/m``; a rolling- or yawing-moment
    increment changes ``p_dot`` and ``r_dot`` through the product-of-inertia coupling
    ``[Ixx -Ixz; -Ixz Izz] [p_dot r_dot] = [L N]``. ``states`` must be body states.
    """
    idx = []
    for s in states:
        if s not in BODY_STATES:
            raise UnknownNameError(f"unknown state {s!r}; allowed: {', '.join(BODY_STATES)}")
        idx.append(BODY_STATES.index(s))
    inv = _inertia_inverse(ac)
    iv, ip, ir = (BODY_STATES.index(s) for s in ("v", "p", "r"))
    n = len(BODY_STATES)
    out = np.zeros((len(names), n, n))
    for k, name in enumerate(names):
        kind, var = name[:-1], name[-1]
        grad = _variable_gradient(ac, var) * ac.wing_area_m2  # N per state unit, per unit dC
        if kind == "CY":
            out[k, iv] = grad / ac.mass_kg
        else:
            grad = grad * ac.span_m  # N m
            lm = (1.0, 0.0) if kind == "Cl" else (0.0, 1.0)
            pr = inv @ np.array(lm)
            out[k, ip] = pr[0] * grad
            out[k, ir] = pr[1] * grad
    return out[:, idx][:, :, idx]


def _kinematic_matrix(ac: LateralAircraft, states: Sequence[str]) -> np.ndarray:
    """The part of the lateral matrix that no derivative changes (kinematics, gravity)."""
    if tuple(states) not in (LATERAL_STATES, LATERAL_BODY_STATES):
        raise UsageError(f"lateral_matrix builds states beta|v, p, r, phi; got {', '.join(states)}")
    v = ac.airspeed_m_s
    scale = 1.0 if states[0] == "beta" else v  # v_dot = V beta_dot
    a = np.zeros((4, 4))
    a[0, 1] = scale * math.sin(ac.alpha_rad)
    a[0, 2] = -scale * math.cos(ac.alpha_rad)
    a[0, 3] = scale * ac.g_m_s2 * math.cos(ac.theta_rad) / v
    a[3, 1] = 1.0
    a[3, 2] = math.tan(ac.theta_rad)
    return a


def lateral_matrix(aircraft: LateralAircraft, derivatives: Mapping[str, float] | None = None,
                   states: Sequence[str] = LATERAL_STATES) -> np.ndarray:
    """The 4x4 lateral matrix at the aircraft's derivatives (with ``derivatives`` overriding some).

    Parameters
    ----------
    states : sequence of str
        :data:`LATERAL_STATES` (beta, p, r, phi; default) or :data:`LATERAL_BODY_STATES` (v, p, r, phi).
    """
    x = aircraft.derivative_vector(derivatives)
    return _kinematic_matrix(aircraft, states) + np.tensordot(x, lateral_sensitivities(aircraft, states), axes=1)


def lateral_equation(aircraft: LateralAircraft, derivatives: Mapping[str, float] | None = None, *,
                     base_matrix: np.ndarray | None = None,
                     states: Sequence[str] = LATERAL_STATES) -> CharacteristicEquation:
    """The lateral characteristic equation with the nine derivatives as design parameters.

    Parameters
    ----------
    aircraft : LateralAircraft
        Mass, geometry and flight condition (they set dA/dC), and the base derivatives.
    derivatives : mapping, optional
        Base values replacing some of ``aircraft.derivatives`` (e.g. a trimmed JSBSim
        aircraft's measured derivatives).
    base_matrix : ndarray (n, n), optional
        The matrix at the base point, e.g. a trimmed aircraft's linear model (or its
        lateral block) in ``states`` order; the parameters then move it by
        (C - C_base) dA/dC. When omitted it is :func:`lateral_matrix`.
    states : sequence of str
        State order of ``base_matrix`` (see :func:`lateral_sensitivities`).

    Returns
    -------
    CharacteristicEquation
        Affine in the derivatives, exact gradients, with ``crossing_modes``
        :data:`LATERAL_CROSSING_MODES`.
    """
    base = aircraft.derivative_vector(derivatives)
    sens = lateral_sensitivities(aircraft, states)
    if base_matrix is None:
        a0 = _kinematic_matrix(aircraft, states) + np.tensordot(base, sens, axes=1)
    else:
        a0 = np.asarray(base_matrix, dtype=float)
        if a0.shape != (len(states), len(states)):
            raise UsageError(f"base_matrix must be {len(states)}x{len(states)} for states "
                             f"{', '.join(states)}, got shape {a0.shape}")
    return CharacteristicEquation.from_affine_matrix(
        a0, sens, LATERAL_DERIVATIVES, base, units=_UNITS, crossing_modes=LATERAL_CROSSING_MODES,
        description=f"lateral characteristic equation of {aircraft.name} (AEDC-TR-75 Appendix A)")


# -- the lateral problem of a trimmed, linearized aircraft ----------------------------------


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
        :data:`LATERAL_BODY_STATES`.
    state_units : tuple of str
    A : ndarray, shape (4, 4)
        The lateral block (rows and columns v, p, r, phi) of the 9-state body-axis A.
    sensitivities : dict of str to ndarray (4, 4)
        dA/dX for each of the nine derivatives (:func:`lateral_sensitivities`, body form).
    derivatives : jsblin.derivatives.LateralDerivatives
        The base point X0 (``values``), how it was measured, and the trim's mass,
        geometry and state (``geometry``, a :class:`LateralAircraft`).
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
    derivatives: object
    coupling: float
    lateral_eigenvalues: tuple[complex, ...] = field(default_factory=tuple)

    def matrix(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """The lateral A with some derivatives set to absolute ``values`` (name -> per rad)."""
        a = self.A.copy()
        for name, value in (values or {}).items():
            a += (float(value) - self.derivatives.values[check_derivative(name)]) * self.sensitivities[name]
        return a

    def roots(self, values: Mapping[str, float] | None = None) -> np.ndarray:
        """Eigenvalues of :meth:`matrix`, 1/s."""
        return np.linalg.eigvals(self.matrix(values))

    def equation(self, params: Sequence[str]) -> CharacteristicEquation:
        """det(lambda I - A(X)) of the lateral model in the derivatives ``params``.

        Parameters
        ----------
        params : sequence of str
            Any of :data:`LATERAL_DERIVATIVES` (two for a map, one for a locus, more for
            stacked maps), in absolute coefficient coordinates with the measured values
            as the base point.

        Returns
        -------
        CharacteristicEquation
            Affine in ``params`` (exact gradients); a real-root crossing is named
            ``spiral`` and a complex one ``dutch_roll``.
        """
        params = tuple(check_derivative(p) for p in params)
        if not params:
            raise UsageError(f"give at least one design parameter among {', '.join(LATERAL_DERIVATIVES)}")
        if len(set(params)) != len(params):
            raise UsageError(f"design parameters must be distinct, got {', '.join(params)}")
        base = [self.derivatives.values[p] for p in params]
        return CharacteristicEquation.from_affine_matrix(
            self.A, [self.sensitivities[p] for p in params], params, base,
            units=tuple("1/rad" for _ in params),
            crossing_modes={"real": "spiral", "complex": "dutch_roll"},
            description=f"lateral characteristic equation of {self.aircraft} (v, p, r, phi; body axes) "
                        f"in {', '.join(params)}, base point = measured derivatives")

    def to_dict(self) -> dict:
        """JSON-ready dict (matrices as nested lists)."""
        return {"aircraft": self.aircraft, "fcs": self.fcs, "states": list(self.states),
                "state_units": list(self.state_units), "A": self.A.tolist(),
                "sensitivities": {k: v.tolist() for k, v in self.sensitivities.items()},
                "derivatives": self.derivatives.to_dict(), "coupling": self.coupling,
                "lateral_eigenvalues": [[z.real, z.imag] for z in self.lateral_eigenvalues]}


_LATERAL_MODES = ("dutch_roll", "roll", "spiral", "roll_spiral")


def lateral_problem(model, derivatives) -> LateralProblem:
    """The lateral problem of a body-axis :class:`~jsblin.linear.LinearModel` and its derivatives.

    Parameters
    ----------
    model : LinearModel
        From :func:`jsblin.linearize.linearize` with ``axes="body"`` (the 9 body states).
    derivatives : jsblin.derivatives.LateralDerivatives
        Measured at the same trim point (:func:`jsblin.derivatives.measure_lateral_derivatives`).
    """
    from jsblin.modes import analyze_modes

    if tuple(model.states) != BODY_STATES:
        raise UsageError(f"the lateral problem needs the body-axis model ({', '.join(BODY_STATES)}); "
                         f"got states {', '.join(model.states)}")
    A9 = np.asarray(model.A, dtype=float)
    lat = [BODY_STATES.index(s) for s in LATERAL_BODY_STATES]
    lon = [BODY_STATES.index(s) for s in ("u", "w", "q", "theta")]
    vt = derivatives.geometry.airspeed_m_s
    scale = np.array([vt if s in ("u", "v", "w") else 1.0 for s in BODY_STATES])
    scaled = A9 * scale[None, :] / scale[:, None]  # velocities as angles v/V
    coupling = float(max(np.abs(scaled[np.ix_(lat, lon)]).max(), np.abs(scaled[np.ix_(lon, lat)]).max()))
    dA = lateral_sensitivities(derivatives.geometry, LATERAL_BODY_STATES)
    table = analyze_modes(A9, BODY_STATES, trim_speed_m_s=vt)
    eig = tuple(complex(z) for m in table.modes if m.name in _LATERAL_MODES for z in m.eigenvalues)
    return LateralProblem(
        aircraft=model.aircraft,
        condition=dict(model.condition),
        fcs=str(model.provenance.get("fcs", "")),
        states=LATERAL_BODY_STATES,
        state_units=LATERAL_BODY_STATE_UNITS,
        A=A9[np.ix_(lat, lat)].copy(),
        sensitivities={n: dA[k] for k, n in enumerate(LATERAL_DERIVATIVES)},
        derivatives=derivatives,
        coupling=coupling,
        lateral_eigenvalues=eig,
    )


# -- aircraft data files -------------------------------------------------------------------

def lateral_aircraft_names() -> list[str]:
    """Aircraft folders whose ``aircraft.toml`` is a lateral-derivative data set (searched
    as :func:`jsblin.aircraft.known_aircraft` searches, ``$JSBLIN_AIRCRAFT_PATH`` first)."""
    from jsblin.aircraft import aircraft_file, known_aircraft

    names = []
    for name in known_aircraft():
        try:
            doc = tomllib.loads(aircraft_file(name).read_text(encoding="utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError, OSError):
            continue  # not readable as a data set: the JSBSim-aircraft reader names what is wrong
        if doc.get("kind") == "lateral-derivatives":
            names.append(name)
    return names


def _number(table: Mapping, key: str, where: str, positive: bool = False) -> float:
    if not isinstance(table, Mapping):
        raise AircraftFileError(f"{where}: must be a table, got {table!r}")
    if key not in table:
        raise AircraftFileError(f"{where}: missing key {key!r}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or (positive and not value > 0):
        raise AircraftFileError(f"{where}: {key!r} must be a finite number{' > 0' if positive else ''}, "
                                f"got {value!r}")
    return float(value)


def _roots(ref, where: str) -> tuple[complex, ...]:
    raw = ref.get("roots", []) if isinstance(ref, Mapping) else None
    ok = isinstance(raw, list) and all(
        isinstance(r, list) and len(r) == 2
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in r) for r in raw)
    if not ok:
        raise AircraftFileError(f"{where} [reference]: roots must be a list of [re, im] pairs of finite numbers, "
                                f"got {raw!r}")
    return tuple(complex(float(r[0]), float(r[1])) for r in raw)


def load_lateral_aircraft(name: str) -> LateralAircraft:
    """Read ``aircraft/<name>/aircraft.toml`` (``kind = "lateral-derivatives"``) into SI.

    Raises
    ------
    UnknownNameError
        No such lateral data set (the message lists the known ones).
    AircraftFileError
        The file lacks a key or has a bad value (file and key named).
    """
    from jsblin.aircraft import aircraft_file

    known = lateral_aircraft_names()
    if name not in known:
        raise UnknownNameError(f"unknown lateral aircraft {name!r}; allowed: {', '.join(known)}")
    path = aircraft_file(name)
    where = str(path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise AircraftFileError(f"{where}: {exc}") from None
    except (UnicodeDecodeError, OSError) as exc:
        raise AircraftFileError(f"{where}: cannot be read as TOML ({type(exc).__name__})") from None
    mass, geo, cond = doc.get("mass", {}), doc.get("geometry", {}), doc.get("condition", {})
    deriv = doc.get("derivatives", {})
    derivatives = {k: _number(deriv, k, f"{where} [derivatives]") for k in LATERAL_DERIVATIVES}
    ref = doc.get("reference", {})
    roots = _roots(ref, where)
    ixx, izz = (_number(mass, k, f"{where} [mass]", positive=True) for k in ("ixx_slug_ft2", "izz_slug_ft2"))
    ixz = _number(mass, "ixz_slug_ft2", f"{where} [mass]")
    if ixz * ixz >= ixx * izz:  # the x-z block of an inertia tensor is positive definite
        raise AircraftFileError(f"{where} [mass]: ixz_slug_ft2^2 must be below ixx_slug_ft2 * izz_slug_ft2, "
                                f"got ixz={ixz!r}")
    return LateralAircraft(
        name=str(doc.get("name", name)),
        mass_kg=_number(mass, "mass_slug", f"{where} [mass]", positive=True) * KG_PER_SLUG,
        ixx_kg_m2=ixx * KG_M2_PER_SLUG_FT2,
        izz_kg_m2=izz * KG_M2_PER_SLUG_FT2,
        ixz_kg_m2=ixz * KG_M2_PER_SLUG_FT2,
        wing_area_m2=_number(geo, "wing_area_ft2", f"{where} [geometry]", positive=True) * M_PER_FT**2,
        span_m=_number(geo, "span_ft", f"{where} [geometry]", positive=True) * M_PER_FT,
        qbar_pa=_number(cond, "qbar_psf", f"{where} [condition]", positive=True) * PA_PER_PSF,
        airspeed_m_s=_number(cond, "airspeed_ft_s", f"{where} [condition]", positive=True) * M_PER_FT,
        alpha_rad=_number(cond, "alpha_deg", f"{where} [condition]") * RAD_PER_DEG,
        theta_rad=_number(cond, "theta_deg", f"{where} [condition]") * RAD_PER_DEG,
        derivatives=derivatives,
        source=str(doc.get("source", "")),
        reference_roots=roots,
        reference_modes=tuple(str(m) for m in ref.get("modes", [])),
    )
