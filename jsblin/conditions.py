"""Flight conditions: what jsblin trims at, and the standard atmosphere behind them.

A :class:`FlightCondition` is either one of an aircraft folder's named conditions
(TM-78710 Table VI for the 737, with its weight, c.g. and inertias) or explicit flags
for any JSBSim aircraft (altitude and Mach or calibrated airspeed, stock mass
properties). The ISA functions here are used for tables and for checks; the trim itself
asks JSBSim's own atmosphere for the true airspeed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from jsblin.errors import UsageError
from jsblin.steady import LEVEL, SteadyFlight
from jsblin.units import G0_M_S2, M_S_PER_KT

__all__ = [
    "FlightCondition",
    "isa",
    "mach_to_vc_kt",
    "vc_kt_to_mach",
    "explicit_condition",
    "MAX_ALTITUDE_FT",
]

_R_AIR = 287.05287  # J/(kg K), ICAO
_GAMMA = 1.4
_T0_K = 288.15
_P0_PA = 101325.0
_LAPSE_K_M = 0.0065
_TROPOPAUSE_M = 11000.0
_A0_M_S = math.sqrt(_GAMMA * _R_AIR * _T0_K)

# JSBSim's standard atmosphere is tabulated to about 280 000 ft; aircraft fly far below.
MAX_ALTITUDE_FT = 100000.0
_MAX_MACH = 5.0
_MAX_VC_KT = 1500.0


def isa(alt_m: float) -> tuple[float, float, float]:
    """ICAO standard atmosphere below 20 km (geopotential altitude).

    Parameters
    ----------
    alt_m : float
        Geopotential altitude, m (0 <= alt_m <= 20000).

    Returns
    -------
    temperature_k, pressure_pa, speed_of_sound_m_s : float
    """
    if alt_m <= _TROPOPAUSE_M:
        t_k = _T0_K - _LAPSE_K_M * alt_m
        p_pa = _P0_PA * (t_k / _T0_K) ** (G0_M_S2 / (_LAPSE_K_M * _R_AIR))
    else:
        t_k = _T0_K - _LAPSE_K_M * _TROPOPAUSE_M
        p11 = _P0_PA * (t_k / _T0_K) ** (G0_M_S2 / (_LAPSE_K_M * _R_AIR))
        p_pa = p11 * math.exp(-G0_M_S2 * (alt_m - _TROPOPAUSE_M) / (_R_AIR * t_k))
    return t_k, p_pa, math.sqrt(_GAMMA * _R_AIR * t_k)


def mach_to_vc_kt(mach: float, alt_m: float) -> float:
    """Calibrated airspeed (kt) of a subsonic Mach number at an ISA altitude.

    Uses the isentropic impact pressure qc = p((1 + 0.2 M^2)^3.5 - 1) and the
    sea-level calibration Vc = a0 sqrt(5((qc/p0 + 1)^(2/7) - 1)).
    """
    _, p_pa, _ = isa(alt_m)
    qc_pa = p_pa * ((1.0 + 0.2 * mach * mach) ** 3.5 - 1.0)
    vc_m_s = _A0_M_S * math.sqrt(5.0 * ((qc_pa / _P0_PA + 1.0) ** (2.0 / 7.0) - 1.0))
    return vc_m_s / M_S_PER_KT


def vc_kt_to_mach(vc_kt: float, alt_m: float) -> float:
    """The subsonic Mach number whose calibrated airspeed at ``alt_m`` is ``vc_kt``."""
    _, p_pa, _ = isa(alt_m)
    vc_m_s = vc_kt * M_S_PER_KT
    qc_pa = _P0_PA * ((1.0 + 0.2 * (vc_m_s / _A0_M_S) ** 2) ** 3.5 - 1.0)
    return math.sqrt(5.0 * ((qc_pa / p_pa + 1.0) ** (2.0 / 7.0) - 1.0))


@dataclass(frozen=True)
class FlightCondition:
    """Where to trim, and in what configuration.

    Attributes
    ----------
    aircraft : str
        Aircraft name.
    condition_id : str or None
        The named condition (e.g. ``"V"``), or None for explicit flags.
    description : str
        Table VI's description, or a summary of the flags.
    altitude_m : float
        Altitude above sea level, m.
    hold : str
        ``"mach"`` or ``"vc"``: which speed the trim holds.
    mach : float or None
        Mach number to hold (when ``hold == "mach"``) or as tabulated.
    vc_kt : float or None
        Calibrated airspeed to hold (when ``hold == "vc"``) or as tabulated, kt.
    gamma_deg : float
        Flight-path angle asked for, deg (0: level).
    weight_kg : float or None
        Total weight as mass, kg; None keeps the model's stock mass properties.
    cg_mac : float or None
        c.g. x position as a fraction of the MAC from its leading edge.
    cg_label : str
        ``"fwd"``, ``"aft"``, a fraction as given, or ``"stock"``.
    inertia_kg_m2 : tuple of 4 floats or None
        (Ixx, Iyy, Izz, Ixz) about the c.g. in body axes, kg m^2 (Ixz positive for
        the usual nose-down principal axis, the sign convention of Table VI).
    inertia_source : str
        Where the inertias come from.
    flap_deg : float or None
        Flap deflection, deg; None leaves the model's default.
    gear_down : bool or None
        Landing gear; None leaves the model's default.
    table_mach, table_vc_kt : float or None
        The table's printed Mach and airspeed (both are kept: they can disagree).
    notes : tuple of str
        The table's notes and anything jsblin assumed.
    steady : SteadyFlight
        The kind of steady flight to trim (default wings-level straight flight; see
        :mod:`jsblin.steady`).
    """

    aircraft: str
    condition_id: str | None
    description: str
    altitude_m: float
    hold: str
    mach: float | None
    vc_kt: float | None
    gamma_deg: float = 0.0
    weight_kg: float | None = None
    cg_mac: float | None = None
    cg_label: str = "stock"
    inertia_kg_m2: tuple[float, float, float, float] | None = None
    inertia_source: str = "stock model"
    flap_deg: float | None = None
    gear_down: bool | None = None
    table_mach: float | None = None
    table_vc_kt: float | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)
    steady: SteadyFlight = LEVEL

    def with_steady(self, steady: SteadyFlight) -> "FlightCondition":
        """This condition flown as the kind of steady flight ``steady`` (its description says so)."""
        if steady.glide and self.gamma_deg != 0.0:
            raise UsageError(f"--glide solves the flight-path angle: it cannot be combined with gamma_deg "
                             f"({self.gamma_deg:g} deg)", parameter="gamma_deg")
        words = steady.describe()
        return replace(self, steady=steady,
                       description=f"{self.description}, {words}" if words else self.description)

    def to_dict(self) -> dict:
        """The requested condition as a JSON-ready dict."""
        return {
            "aircraft": self.aircraft,
            "id": self.condition_id,
            "description": self.description,
            "altitude_m": self.altitude_m,
            "hold": self.hold,
            "mach": self.mach,
            "vc_kt": self.vc_kt,
            "gamma_deg": self.gamma_deg,
            "weight_kg": self.weight_kg,
            "cg_mac": self.cg_mac,
            "cg": self.cg_label,
            "inertia_kg_m2": None if self.inertia_kg_m2 is None else dict(
                zip(("ixx", "iyy", "izz", "ixz"), self.inertia_kg_m2)),
            "inertia_source": self.inertia_source,
            "flap_deg": self.flap_deg,
            "gear": None if self.gear_down is None else ("down" if self.gear_down else "up"),
            "table_mach": self.table_mach,
            "table_vc_kt": self.table_vc_kt,
            "notes": list(self.notes),
            "steady": self.steady.to_dict(),
        }


def _check_range(value: float | None, what: str, lo: float, hi: float, unit: str) -> None:
    if value is None:
        return
    if not math.isfinite(value) or not lo <= value <= hi:
        raise UsageError(f"{what} must be between {lo:g} and {hi:g} {unit}".rstrip()
                         + f", got {value:g}")


def explicit_condition(aircraft: str, *, altitude_ft: float | None, mach: float | None,
                       vc_kt: float | None, gamma_deg: float | None) -> FlightCondition:
    """A condition from explicit flags, for any JSBSim aircraft (stock mass properties).

    Raises
    ------
    UsageError
        A missing altitude or speed, both speeds, or a value out of range.
    """
    import numbers

    from jsblin._args import check_text

    check_text(aircraft, "aircraft")
    for name, value in (("altitude_ft", altitude_ft), ("mach", mach), ("vc_kt", vc_kt), ("gamma_deg", gamma_deg)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Real)):
            raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")  # ranges below
    if altitude_ft is None:
        raise UsageError("--altitude-ft is required with explicit flags (or use --condition ID)")
    if mach is None and vc_kt is None:
        raise UsageError("a speed is required: give --mach M or --vc-kts V")
    if mach is not None and vc_kt is not None:
        raise UsageError("give one speed: --mach or --vc-kts, not both")
    _check_range(altitude_ft, "--altitude-ft", 0.0, MAX_ALTITUDE_FT, "ft")
    _check_range(mach, "--mach", 0.01, _MAX_MACH, "")
    _check_range(vc_kt, "--vc-kts", 5.0, _MAX_VC_KT, "kt")
    _check_range(gamma_deg, "--gamma-deg", -30.0, 30.0, "deg")
    from jsblin.units import ft_to_m

    speed = f"Mach {mach:g}" if mach is not None else f"{vc_kt:g} kt CAS"
    return FlightCondition(
        aircraft=aircraft,
        condition_id=None,
        description=f"{altitude_ft:g} ft, {speed}",
        altitude_m=ft_to_m(altitude_ft),
        hold="mach" if mach is not None else "vc",
        mach=mach,
        vc_kt=vc_kt,
        gamma_deg=0.0 if gamma_deg is None else gamma_deg,
    )
