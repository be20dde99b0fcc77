"""Kinds of steady flight: what a trim balances besides wings-level straight flight.

A :class:`SteadyFlight` says which kind of flight the trim solves (``trim.how`` names it):

- ``glide``: unpowered, the throttle at idle and the flight-path angle solved;
- ``turn``: a steady coordinated level turn at a bank ``phi`` (``bank_deg``) or a turn rate
  (``turn_rate_deg_s``); JSBSim's FGTrim (tTurn) relates them by psi_dot = g tan(phi) / V,
  which is exact for the bank of the lift (the wind axes') and is where the trim starts: it
  then moves the quantity not given until JSBSim's lateral load factor Ny is zero (the slip
  ball centred; on the 737 at 30 deg and 250 kt the rate is 0.66 % below g tan(phi) / V, and
  that relation would leave Ny = 0.0033 g);
- ``pullup``: a symmetric pull-up at a load factor N, wings level, the pitch rate at the
  instant q = g (N - cos(gamma)) / V (FGTrim's setupPullup; g (N - 1) / V level);
- ``sideslip``: steady straight flight at a sideslip angle, held with aileron and rudder;
  the bank angle is solved in the sideslip's place;
- ``engine_out``: one engine of the throttle at idle, the others and the controls trimming
  the asymmetry.

The kinematics are the Euler-angle relations FGTrim uses: with the Euler rates (phi_dot,
theta_dot, psi_dot) = (0, theta_dot, psi_dot) the body rates are p = -psi_dot sin(theta),
q = theta_dot cos(phi) + psi_dot sin(phi) cos(theta), r = psi_dot cos(phi) cos(theta) -
theta_dot sin(phi), and the pitch attitude of a flight-path angle gamma at (alpha, beta,
phi) solves sin(gamma) = a sin(theta) - b cos(theta), a = cos(alpha) cos(beta),
b = sin(beta) sin(phi) + sin(alpha) cos(beta) cos(phi) (the vertical component of the body
velocity, FGInitialCondition). Pure math: no jsbsim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from jsblin.errors import UsageError
from jsblin.units import G0_M_S2

__all__ = ["SteadyFlight", "LEVEL", "steady_flight", "pitch_attitude_rad", "body_rates_rad_s",
           "MAX_BANK_DEG", "MAX_TURN_RATE_DEG_S", "LOAD_FACTOR_RANGE", "MAX_SIDESLIP_DEG"]

# A level turn needs a load factor 1 / cos(phi): 85 deg is 11.5 g, past any airframe; 90 has none.
MAX_BANK_DEG = 85.0
MAX_TURN_RATE_DEG_S = 60.0
LOAD_FACTOR_RANGE = (-3.0, 9.0)
MAX_SIDESLIP_DEG = 30.0


@dataclass(frozen=True)
class SteadyFlight:
    """The kind of steady flight a trim solves (default: wings-level straight flight).

    Attributes
    ----------
    glide : bool
        Unpowered: throttle at idle, flight-path angle solved.
    bank_deg : float or None
        Bank angle of a steady level turn, deg (positive right wing down).
    turn_rate_deg_s : float or None
        Turn rate of a steady level turn, deg/s (positive to the right); the bank follows.
    load_factor : float or None
        Load factor of a symmetric pull-up, g.
    sideslip_deg : float or None
        Sideslip angle of a steady straight sideslip, deg (positive wind from the right).
    engine_out : int or None
        The engine (JSBSim's index, from 0) held at idle.
    """

    glide: bool = False
    bank_deg: float | None = None
    turn_rate_deg_s: float | None = None
    load_factor: float | None = None
    sideslip_deg: float | None = None
    engine_out: int | None = None

    @property
    def kinds(self) -> tuple[str, ...]:
        """The kinds asked for, in a fixed order (empty: level)."""
        return tuple(k for k, on in (("glide", self.glide), ("turn", self.turning),
                                     ("pullup", self.load_factor is not None),
                                     ("sideslip", self.sideslip_deg is not None),
                                     ("engine_out", self.engine_out is not None)) if on)

    @property
    def turning(self) -> bool:
        """Whether this is a steady turn."""
        return self.bank_deg is not None or self.turn_rate_deg_s is not None

    def bank_rad(self, vt_m_s: float) -> float:
        """Bank angle flown at true airspeed ``vt_m_s`` (m/s), rad: asked, from the turn rate
        (tan(phi) = psi_dot V / g), or 0."""
        if self.bank_deg is not None:
            return math.radians(self.bank_deg)
        if self.turn_rate_deg_s is not None:
            return math.atan(math.radians(self.turn_rate_deg_s) * vt_m_s / G0_M_S2)
        return 0.0

    def turn_rate_rad_s(self, vt_m_s: float) -> float:
        """Turn rate psi_dot at ``vt_m_s`` (m/s), rad/s: asked, g tan(phi) / V, or 0."""
        if self.turn_rate_deg_s is not None:
            return math.radians(self.turn_rate_deg_s)
        if self.bank_deg is not None:
            return G0_M_S2 * math.tan(math.radians(self.bank_deg)) / vt_m_s
        return 0.0

    def pull_rate_rad_s(self, vt_m_s: float, gamma_rad: float = 0.0) -> float:
        """Pitch rate of a pull-up at ``vt_m_s`` (m/s), rad/s: g (N - cos(gamma)) / V (FGTrim's
        setupPullup; g (N - 1) / V in level flight), or 0."""
        if self.load_factor is None:
            return 0.0
        return G0_M_S2 * (self.load_factor - math.cos(gamma_rad)) / vt_m_s

    def describe(self) -> str:
        """A few words for the condition's description ("" for level flight)."""
        parts = []
        if self.glide:
            parts.append("glide")
        if self.bank_deg is not None:
            parts.append(f"turn at {self.bank_deg:g} deg bank")
        if self.turn_rate_deg_s is not None:
            parts.append(f"turn at {self.turn_rate_deg_s:g} deg/s")
        if self.load_factor is not None:
            parts.append(f"pull-up at {self.load_factor:g} g")
        if self.sideslip_deg is not None:
            parts.append(f"sideslip {self.sideslip_deg:g} deg")
        if self.engine_out is not None:
            parts.append(f"engine {self.engine_out} out")
        return ", ".join(parts)

    def to_dict(self) -> dict:
        """JSON-ready: the asked values and ``kinds``."""
        # every field is a scalar: a shallow read, not asdict's deep copy (this runs in every trim)
        return {**{f.name: getattr(self, f.name) for f in fields(self)}, "kinds": list(self.kinds)}


LEVEL = SteadyFlight()


def _finite(value: float, name: str) -> float:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UsageError(f"{name} must be a finite number, got {value!r}", parameter=name)
    return float(value)


def steady_flight(*, glide: bool = False, bank_deg: float | None = None, turn_rate_deg_s: float | None = None,
                  load_factor: float | None = None, sideslip_deg: float | None = None,
                  engine_out: int | None = None) -> SteadyFlight:
    """The kind of steady flight for these parameters, checked.

    Raises
    ------
    UsageError
        A value out of range (a bank of +-90 deg has no level turn) or a combination that
        is not one steady flight: ``bank_deg`` with ``turn_rate_deg_s`` (one gives the
        other), ``glide`` with ``load_factor`` or ``engine_out``, a pull-up in a turn or a
        sideslip, a sideslip in a turn (the sideslip's bank is solved, a turn's is given).
    """
    def both(a: str, b: str, why: str) -> UsageError:
        return UsageError(f"{a} cannot be combined with {b}: {why}", parameter=(a, b))

    if bank_deg is not None and turn_rate_deg_s is not None:
        raise both("bank_deg", "turn_rate_deg_s", "a level turn's rate follows from its bank (g tan(phi) / V); "
                   "give one")
    if glide and load_factor is not None:
        raise both("--glide", "load_factor", "a glide is steady at 1 g with its flight-path angle solved; "
                   "a pull-up is an instant of level flight at N g")
    if glide and engine_out is not None:
        raise both("--glide", "engine_out", "a glide already holds every engine at idle")
    turn = "bank_deg" if bank_deg is not None else "turn_rate_deg_s" if turn_rate_deg_s is not None else None
    if load_factor is not None and turn is not None:
        raise both("load_factor", turn, "a pull-up is wings level")
    if sideslip_deg is not None and turn is not None:
        raise both("sideslip_deg", turn, "a steady sideslip solves the bank that holds it, a turn gives it")
    if sideslip_deg is not None and load_factor is not None:
        raise both("sideslip_deg", "load_factor", "a pull-up is symmetric")
    if bank_deg is not None:
        bank_deg = _finite(bank_deg, "bank_deg")
        if not abs(bank_deg) <= MAX_BANK_DEG:
            raise UsageError(f"bank_deg must be between -{MAX_BANK_DEG:g} and {MAX_BANK_DEG:g} deg, got "
                             f"{bank_deg:g} (a level turn needs a load factor 1 / cos(bank): "
                             f"{1.0 / math.cos(math.radians(MAX_BANK_DEG)):.1f} g at {MAX_BANK_DEG:g} deg, "
                             "none holds the weight at 90)", parameter="bank_deg")
    if turn_rate_deg_s is not None:
        turn_rate_deg_s = _finite(turn_rate_deg_s, "turn_rate_deg_s")
        if not abs(turn_rate_deg_s) <= MAX_TURN_RATE_DEG_S:
            raise UsageError(f"turn_rate_deg_s must be between -{MAX_TURN_RATE_DEG_S:g} and "
                             f"{MAX_TURN_RATE_DEG_S:g} deg/s, got {turn_rate_deg_s:g}", parameter="turn_rate_deg_s")
    if load_factor is not None:
        load_factor = _finite(load_factor, "load_factor")
        lo, hi = LOAD_FACTOR_RANGE
        if not lo <= load_factor <= hi:
            raise UsageError(f"load_factor must be between {lo:g} and {hi:g} g, got {load_factor:g}",
                             parameter="load_factor")
    if sideslip_deg is not None:
        sideslip_deg = _finite(sideslip_deg, "sideslip_deg")
        if not abs(sideslip_deg) <= MAX_SIDESLIP_DEG:
            raise UsageError(f"sideslip_deg must be between -{MAX_SIDESLIP_DEG:g} and {MAX_SIDESLIP_DEG:g} deg, "
                             f"got {sideslip_deg:g}", parameter="sideslip_deg")
    if engine_out is not None and (isinstance(engine_out, bool) or not isinstance(engine_out, int)
                                   or engine_out < 0):
        raise UsageError(f"engine_out must be an engine index (0, 1, ...), got {engine_out!r}",
                         parameter="engine_out")
    return SteadyFlight(glide=bool(glide), bank_deg=bank_deg, turn_rate_deg_s=turn_rate_deg_s,
                        load_factor=load_factor, sideslip_deg=sideslip_deg, engine_out=engine_out)


def pitch_attitude_rad(alpha_rad: float, beta_rad: float, phi_rad: float, gamma_rad: float) -> float:
    """theta of flight-path angle ``gamma_rad`` at (alpha, beta, phi), rad (all in rad).

    sin(gamma) = a sin(theta) - b cos(theta) = R sin(theta - delta), R = hypot(a, b),
    delta = atan2(b, a); the root nearer alpha is taken (wings level: theta = alpha +
    asin(sin(gamma) / cos(beta))).
    """
    ca, sa, cb, sb = math.cos(alpha_rad), math.sin(alpha_rad), math.cos(beta_rad), math.sin(beta_rad)
    a = ca * cb
    b = sb * math.sin(phi_rad) + sa * cb * math.cos(phi_rad)
    big_r = math.hypot(a, b)
    return math.atan2(b, a) + math.asin(max(-1.0, min(1.0, math.sin(gamma_rad) / big_r)))


def body_rates_rad_s(phi_rad: float, theta_rad: float, theta_dot_rad_s: float,
                     psi_dot_rad_s: float) -> tuple[float, float, float]:
    """Body rates (p, q, r), rad/s, of the Euler rates (0, theta_dot, psi_dot) at (phi, theta)."""
    sf, cf, st, ct = math.sin(phi_rad), math.cos(phi_rad), math.sin(theta_rad), math.cos(theta_rad)
    return (-psi_dot_rad_s * st, theta_dot_rad_s * cf + psi_dot_rad_s * sf * ct,
            psi_dot_rad_s * cf * ct - theta_dot_rad_s * sf)
