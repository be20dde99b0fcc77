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

The derivative sensitivities dA/dC are built for any state list that names ``beta`` or
``v``, ``p`` and ``r`` (e.g. the 9-state body-axis model u, w, q, theta, v, p, r, phi, psi
of TM-78710), so a trimmed aircraft's measured A matrix (or its lateral block) and its
measured derivatives give a :class:`CharacteristicEquation` in absolute coefficient
coordinates with :func:`lateral_equation`. Everything is SI (rad, s, kg, m).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from jsblin.errors import AircraftFileError, UnknownNameError, UsageError
from jsblin.stability.polynomial import CharacteristicEquation
from jsblin.units import G0_M_S2, KG_M2_PER_SLUG_FT2, KG_PER_SLUG, M_PER_FT, PA_PER_PSF, RAD_PER_DEG

__all__ = [
    "LATERAL_DERIVATIVES",
    "LATERAL_STATES",
    "LATERAL_CROSSING_MODES",
    "LateralAircraft",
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

    def derivative_vector(self, overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """The nine derivatives in :data:`LATERAL_DERIVATIVES` order, with ``overrides``."""
        values = dict(self.derivatives)
        for key, value in (overrides or {}).items():
            if key not in LATERAL_DERIVATIVES:
                raise UnknownNameError(f"unknown lateral derivative {key!r}; allowed: {', '.join(LATERAL_DERIVATIVES)}")
            values[key] = float(value)
        missing = [k for k in LATERAL_DERIVATIVES if k not in values]
        if missing:
            raise UsageError(f"lateral derivatives {', '.join(missing)} of {self.name} are not given")
        return np.array([values[k] for k in LATERAL_DERIVATIVES], dtype=float)


def _state_indices(states: Sequence[str]) -> tuple[int, str, int, int]:
    states = list(states)
    side = "beta" if "beta" in states else ("v" if "v" in states else None)
    if side is None or "p" not in states or "r" not in states:
        raise UnknownNameError(f"the lateral states need 'beta' or 'v', 'p' and 'r'; got {', '.join(states)}")
    return states.index(side), side, states.index("p"), states.index("r")


def lateral_sensitivities(aircraft: LateralAircraft, states: Sequence[str] = LATERAL_STATES) -> np.ndarray:
    """dA/dC for each of the nine derivatives, shape (9, n, n), n = len(states).

    Parameters
    ----------
    aircraft : LateralAircraft
    states : sequence of str
        The state order of the matrix the sensitivities are for; must contain ``beta``
        (rad) or ``v`` (m/s), ``p`` and ``r`` (rad/s); any other states get zero rows
        and columns (e.g. ``u, w, q, theta, v, p, r, phi, psi``).

    Returns
    -------
    ndarray, shape (9, n, n)
        In the matrix's units per unit (1/rad) of each derivative.
    """
    ac = aircraft
    i_s, side, i_p, i_r = _state_indices(states)
    n = len(states)
    q, s, b, m, v = ac.qbar_pa, ac.wing_area_m2, ac.span_m, ac.mass_kg, ac.airspeed_m_s
    det = ac.ixx_kg_m2 * ac.izz_kg_m2 - ac.ixz_kg_m2**2
    # moment per unit state: beta (or v = V beta), p and r (as p b / 2V)
    per_state = {i_s: 1.0 if side == "beta" else 1.0 / v, i_p: b / (2.0 * v), i_r: b / (2.0 * v)}
    # a side force per unit state enters beta_dot divided by m V, v_dot divided by m
    side_scale = 1.0 / (m * v) if side == "beta" else 1.0 / m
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


def _kinematic_matrix(ac: LateralAircraft, states: Sequence[str]) -> np.ndarray:
    """The part of the lateral matrix that no derivative changes (kinematics, gravity)."""
    if tuple(states) not in (("beta", "p", "r", "phi"), ("v", "p", "r", "phi")):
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
        ``("beta", "p", "r", "phi")`` (default) or ``("v", "p", "r", "phi")``.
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


# -- aircraft data files -------------------------------------------------------------------

def lateral_aircraft_names() -> list[str]:
    """Aircraft folders whose ``aircraft.toml`` is a lateral-derivative data set (searched
    as :func:`jsblin.aircraft.known_aircraft` searches, ``$JSBLIN_AIRCRAFT_PATH`` first)."""
    from jsblin.aircraft import aircraft_file, known_aircraft

    names = []
    for name in known_aircraft():
        try:
            doc = tomllib.loads(aircraft_file(name).read_text(encoding="utf-8"))
        except tomllib.TOMLDecodeError:
            continue
        if doc.get("kind") == "lateral-derivatives":
            names.append(name)
    return names


def _number(table: Mapping, key: str, where: str) -> float:
    if key not in table:
        raise AircraftFileError(f"{where}: missing key {key!r}")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise AircraftFileError(f"{where}: {key!r} must be a finite number, got {value!r}")
    return float(value)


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
    where = f"aircraft/{name}/aircraft.toml"
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise AircraftFileError(f"{where}: {exc}") from None
    mass, geo, cond = doc.get("mass", {}), doc.get("geometry", {}), doc.get("condition", {})
    deriv = doc.get("derivatives", {})
    derivatives = {k: _number(deriv, k, f"{where} [derivatives]") for k in LATERAL_DERIVATIVES}
    ref = doc.get("reference", {})
    roots = tuple(complex(float(r[0]), float(r[1])) for r in ref.get("roots", []))
    return LateralAircraft(
        name=str(doc.get("name", name)),
        mass_kg=_number(mass, "mass_slug", f"{where} [mass]") * KG_PER_SLUG,
        ixx_kg_m2=_number(mass, "ixx_slug_ft2", f"{where} [mass]") * KG_M2_PER_SLUG_FT2,
        izz_kg_m2=_number(mass, "izz_slug_ft2", f"{where} [mass]") * KG_M2_PER_SLUG_FT2,
        ixz_kg_m2=_number(mass, "ixz_slug_ft2", f"{where} [mass]") * KG_M2_PER_SLUG_FT2,
        wing_area_m2=_number(geo, "wing_area_ft2", f"{where} [geometry]") * M_PER_FT**2,
        span_m=_number(geo, "span_ft", f"{where} [geometry]") * M_PER_FT,
        qbar_pa=_number(cond, "qbar_psf", f"{where} [condition]") * PA_PER_PSF,
        airspeed_m_s=_number(cond, "airspeed_ft_s", f"{where} [condition]") * M_PER_FT,
        alpha_rad=_number(cond, "alpha_deg", f"{where} [condition]") * RAD_PER_DEG,
        theta_rad=_number(cond, "theta_deg", f"{where} [condition]") * RAD_PER_DEG,
        derivatives=derivatives,
        source=str(doc.get("source", "")),
        reference_roots=roots,
        reference_modes=tuple(str(m) for m in ref.get("modes", [])),
    )
