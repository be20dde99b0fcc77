"""Perturbation sizes of TM-78710 Appendix B.

The steps are chosen in variables an engineer has a feel for, total velocity V_T,
angle of attack alpha, sideslip beta and the Euler angles::

    dV_T = 0.01 V_T     dalpha = 0.2/57.3 rad    dbeta = 0.1/57.3 rad
    dtheta = dphi = dpsi = 1/57.3 rad

and mapped to the body-axis states by (Appendix B, as printed)::

    du = dV_T u/V_T - w dalpha - v cos(alpha) dbeta
    dw = dV_T w/V_T + u dalpha - v sin(alpha) dbeta
    dq = da sin(phi) cos(theta) + r dphi + p sin(phi) dtheta
    dv = dV_T v/V_T + V_T cos(beta) dbeta
    dp = -da sin(theta) - a cos(theta) dbeta
    dr = da cos(phi) cos(theta) - q dphi + p cos(phi) dtheta

    a  = g tan(phi) / V_T                                (turn rate for the bank)
    da = g dphi / (V_T cos^2(phi)) - (a / V_T) dV_T

Every variable takes its trim value except phi, whose magnitude "was not allowed to
be less than 2/57.3 rad so that a nonzero value for dq would be calculated": the
rate formulas use ``phi_used = sign(phi) * max(|phi|, 2/57.3)`` (sign + for phi = 0).
The degree factor is 57.3 as printed (0.002 % off 180/pi), so the steps are the
paper's. The ``dbeta`` in ``dp`` is as printed; a ``dtheta`` would be the kinematic
analogue of the other rows, but a step is only a size and the print is kept.

A step is a size: each formula's absolute value is used. Where the terms cancel
(e.g. ``du`` at alpha ~ 71 deg) a step could come out zero, so each is floored at
:data:`FLOOR_FRACTION` of a natural scale of its kind: ``dV_T`` for u, v, w; the
leading term of ``da``, ``g dphi / V_T``, for p, q, r. The states whose floor was
used are listed in :attr:`StateSteps.guards`. Controls are stepped by 1 % of their
range (:func:`control_steps`).

Extra states (:mod:`jsblin.extra_states`) are not in Appendix B, whose state vector is
Table II's nine; their steps are chosen here in the same spirit, each with its reason
(:func:`extra_state_steps`):

- altitude ``h``: ``dh = V_T dV_T / g`` (55 m for the 737 at condition VI, V_T = 232 m/s),
  the height that trades, at constant total energy (``g dh = V_T dV``), for Appendix B's
  own speed step: the phugoid exchanges the two in that ratio, so the step is as large
  in the motion the state is there for as ``dV_T`` is. Checks: the density changes by
  ``dh / H_rho``, 0.6 % at condition VI (``H_rho``, about 9 km, the density scale height),
  a third of the 2 % the speed step makes in dynamic pressure, and the response of the
  accelerations to it (``g dh / H_rho``, about 6e-2 m/s^2 in w_dot) stands ten orders of
  magnitude above the 1e-13 round-off of an evaluation; the 5-point stencil (``+-2 dh``,
  110 m) stays inside one layer of the standard atmosphere except within 110 m of the
  tropopause (11 km). It is floored at 1 m.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from jsblin.errors import UsageError
from jsblin.linear import BODY_STATES
from jsblin.units import G0_M_S2

__all__ = [
    "StateSteps",
    "altitude_step_m",
    "extra_state_steps",
    "appendix_b_state_steps",
    "control_steps",
    "check_step_scale",
    "MAX_STEP_SCALE",
    "DEG_PER_RAD_APPENDIX_B",
    "FLOOR_FRACTION",
    "PHI_MIN_RAD",
]

DEG_PER_RAD_APPENDIX_B = 57.3
"""The degrees-per-radian factor Appendix B uses."""

PHI_MIN_RAD = 2.0 / DEG_PER_RAD_APPENDIX_B
"""Smallest bank magnitude used in the rate formulas (Appendix B), rad."""

FLOOR_FRACTION = 1e-3
"""Smallest step allowed, as a fraction of its natural scale (dV_T, or g dphi / V_T)."""

MAX_STEP_SCALE = 100.0
"""Largest factor on the Appendix B steps a linearization accepts (exclusive)."""

_CONTROL_FRACTION = 0.01
_ALTITUDE_STEP_MIN_M = 1.0


def check_step_scale(step_scale: float) -> float:
    """``step_scale`` if it is in (0, :data:`MAX_STEP_SCALE`), else a UsageError naming it."""
    if isinstance(step_scale, bool) or not isinstance(step_scale, numbers.Real):
        raise TypeError(f"step_scale must be a real number, got {type(step_scale).__name__} {step_scale!r}")
    if not (math.isfinite(step_scale) and 0 < step_scale < MAX_STEP_SCALE):
        raise UsageError(f"step_scale must be between 0 and {MAX_STEP_SCALE:g}, got {step_scale:g}",
                         parameter="step_scale")
    return step_scale


@dataclass(frozen=True)
class StateSteps:
    """Body-axis perturbation sizes of TM-78710 Appendix B.

    Attributes
    ----------
    u_m_s, w_m_s, q_rad_s, theta_rad, v_m_s, p_rad_s, r_rad_s, phi_rad, psi_rad : float
        Step of each body-axis state (Table II order), SI, all > 0.
    vt_m_s, alpha_rad, beta_rad : float
        Trim total velocity, angle of attack and sideslip the formulas used.
    delta_vt_m_s, delta_alpha_rad, delta_beta_rad : float
        The primary perturbations (``0.01 V_T``, ``0.2/57.3``, ``0.1/57.3``, times ``scale``).
    delta_theta_rad, delta_phi_rad, delta_psi_rad : float
        ``1/57.3`` rad times ``scale``.
    phi_used_rad : float
        Bank angle in the rate formulas: trim phi, at least 2/57.3 rad in magnitude.
    a_hat_rad_s, delta_a_hat_rad_s : float
        ``a = g tan(phi_used)/V_T`` and its perturbation ``da``.
    scale : float
        The ``--step-scale`` factor applied to every step.
    guards : tuple of str
        Names of the states whose formula gave less than the floor, so the floor was used.
    """

    u_m_s: float
    w_m_s: float
    q_rad_s: float
    theta_rad: float
    v_m_s: float
    p_rad_s: float
    r_rad_s: float
    phi_rad: float
    psi_rad: float
    vt_m_s: float
    alpha_rad: float
    beta_rad: float
    delta_vt_m_s: float
    delta_alpha_rad: float
    delta_beta_rad: float
    delta_theta_rad: float
    delta_phi_rad: float
    delta_psi_rad: float
    phi_used_rad: float
    a_hat_rad_s: float
    delta_a_hat_rad_s: float
    scale: float
    guards: tuple[str, ...]

    def as_array(self) -> np.ndarray:
        """Steps in the state order ``u, w, q, theta, v, p, r, phi, psi``, SI."""
        return np.array([self.u_m_s, self.w_m_s, self.q_rad_s, self.theta_rad, self.v_m_s,
                         self.p_rad_s, self.r_rad_s, self.phi_rad, self.psi_rad])

    def as_dict(self) -> dict[str, float]:
        """Steps keyed by state name (``"u"``, ``"w"``, ...), SI."""
        return dict(zip(BODY_STATES, (float(v) for v in self.as_array())))


def _finite(name: str, value: float, unit: str) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise UsageError(f"{name} must be finite ({unit}); got {value!r}")
    return value


def appendix_b_state_steps(u: float, w: float, q: float, theta: float, v: float, p: float,
                           r: float, phi: float, psi: float, *, g_m_s2: float = G0_M_S2,
                           scale: float = 1.0) -> StateSteps:
    """Body-axis state steps at a trim point by TM-78710 Appendix B.

    Parameters
    ----------
    u, w, v : float
        Trim body-axis velocities, m/s; their magnitude V_T must be > 0.
    q, p, r : float
        Trim body-axis rates, rad/s.
    theta, phi, psi : float
        Trim Euler angles, rad. ``psi`` does not enter the formulas.
    g_m_s2 : float
        Acceleration of gravity, m/s^2.
    scale : float
        Multiplies every step (``--step-scale``); finite and > 0.

    Returns
    -------
    StateSteps

    Raises
    ------
    UsageError
        A non-finite input, ``V_T = 0``, ``scale <= 0``, or a bank angle so close to
        90 deg that a step is not finite.
    """
    names = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    units = ("m/s", "m/s", "rad/s", "rad", "m/s", "rad/s", "rad/s", "rad", "rad")
    u, w, q, theta, v, p, r, phi, psi = (_finite(n, x, un) for n, x, un in
                                         zip(names, (u, w, q, theta, v, p, r, phi, psi), units))
    scale = _finite("scale", scale, "dimensionless")
    if scale <= 0.0:
        raise UsageError(f"step scale must be > 0; got {scale!r}")
    g = _finite("g_m_s2", g_m_s2, "m/s^2")
    vt = math.sqrt(u * u + v * v + w * w)
    if vt <= 0.0:
        raise UsageError("total velocity V_T must be > 0 m/s for the Appendix B steps; got 0")
    alpha = math.atan2(w, u)
    beta = math.asin(max(-1.0, min(1.0, v / vt)))

    d_vt = 0.01 * vt * scale
    d_alpha = 0.2 / DEG_PER_RAD_APPENDIX_B * scale
    d_beta = 0.1 / DEG_PER_RAD_APPENDIX_B * scale
    d_theta = d_phi = d_psi = 1.0 / DEG_PER_RAD_APPENDIX_B * scale

    phi_used = math.copysign(max(abs(phi), PHI_MIN_RAD), 1.0 if phi == 0.0 else phi)
    a_hat = g * math.tan(phi_used) / vt
    d_a_hat = g * d_phi / (vt * math.cos(phi_used) ** 2) - a_hat / vt * d_vt

    raw = {
        "u": d_vt * u / vt - w * d_alpha - v * math.cos(alpha) * d_beta,
        "w": d_vt * w / vt + u * d_alpha - v * math.sin(alpha) * d_beta,
        "q": d_a_hat * math.sin(phi_used) * math.cos(theta) + r * d_phi + p * math.sin(phi_used) * d_theta,
        "v": d_vt * v / vt + vt * math.cos(beta) * d_beta,
        "p": -d_a_hat * math.sin(theta) - a_hat * math.cos(theta) * d_beta,
        "r": d_a_hat * math.cos(phi_used) * math.cos(theta) - q * d_phi + p * math.cos(phi_used) * d_theta,
    }
    floors = {"u": d_vt, "w": d_vt, "v": d_vt,
              "p": g * d_phi / vt, "q": g * d_phi / vt, "r": g * d_phi / vt}
    steps: dict[str, float] = {}
    guards: list[str] = []
    for name in ("u", "w", "q", "v", "p", "r"):
        size = abs(raw[name])
        if not math.isfinite(size):
            raise UsageError(f"Appendix B step for {name} is not finite at phi = {phi!r} rad, "
                             f"theta = {theta!r} rad; bank and pitch must be well inside +-90 deg")
        floor = FLOOR_FRACTION * floors[name]
        if size < floor:
            size = floor
            guards.append(name)
        steps[name] = size
    return StateSteps(
        u_m_s=steps["u"], w_m_s=steps["w"], q_rad_s=steps["q"], theta_rad=d_theta,
        v_m_s=steps["v"], p_rad_s=steps["p"], r_rad_s=steps["r"], phi_rad=d_phi, psi_rad=d_psi,
        vt_m_s=vt, alpha_rad=alpha, beta_rad=beta,
        delta_vt_m_s=d_vt, delta_alpha_rad=d_alpha, delta_beta_rad=d_beta,
        delta_theta_rad=d_theta, delta_phi_rad=d_phi, delta_psi_rad=d_psi,
        phi_used_rad=phi_used, a_hat_rad_s=a_hat, delta_a_hat_rad_s=d_a_hat,
        scale=scale, guards=tuple(g_name for g_name in BODY_STATES if g_name in guards),
    )


def control_steps(ranges: Mapping[str, Sequence[float]] | Sequence[Sequence[float]],
                  scale: float = 1.0) -> np.ndarray:
    """Control steps: 1 % of each control's range (TM-78710 Appendix B), times ``scale``.

    Parameters
    ----------
    ranges : mapping of name to (min, max), or sequence of (min, max)
        Travel of each control in its own unit (N, deg, or normalized).
    scale : float
        Multiplies every step (``--step-scale``); finite and > 0.

    Returns
    -------
    ndarray, shape (m,)
        ``0.01 * (max - min) * scale`` per control, in the order given.

    Raises
    ------
    UsageError
        A range that is not a finite pair with ``max > min``, or ``scale <= 0``.
    """
    scale = float(scale)
    if not (math.isfinite(scale) and scale > 0.0):
        raise UsageError(f"step scale must be a finite number > 0; got {scale!r}")
    items = list(ranges.items()) if isinstance(ranges, Mapping) else list(enumerate(ranges))
    out = np.empty(len(items))
    for k, (key, pair) in enumerate(items):
        label = f"control {key!r}" if isinstance(ranges, Mapping) else f"control #{key}"
        try:
            lo, hi = (float(x) for x in pair)
        except (TypeError, ValueError):
            raise UsageError(f"range of {label} must be a (min, max) pair; got {pair!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
            raise UsageError(f"range of {label} must be finite with max > min; got ({lo!r}, {hi!r})")
        out[k] = _CONTROL_FRACTION * (hi - lo) * scale
    return out


def altitude_step_m(vt_m_s: float, g_m_s2: float = G0_M_S2, scale: float = 1.0) -> float:
    """The altitude step ``dh = V_T dV_T / g = 0.01 V_T^2 / g`` (at least 1 m), times ``scale``, m.

    The module docstring gives the reason for the size.

    Parameters
    ----------
    vt_m_s : float
        Trim total velocity, m/s.
    g_m_s2 : float
        Acceleration of gravity, m/s^2.
    scale : float
        The ``--step-scale`` factor.
    """
    vt, g, scale = (_finite(n, x, u) for n, x, u in (("vt_m_s", vt_m_s, "m/s"), ("g_m_s2", g_m_s2, "m/s^2"),
                                                        ("scale", scale, "dimensionless")))
    if not (g > 0.0 and scale > 0.0):
        raise UsageError(f"the altitude step needs g > 0 and a step scale > 0; got {g!r} m/s^2 and {scale!r}")
    return max(0.01 * vt * vt / g, _ALTITUDE_STEP_MIN_M) * scale


_EXTRA_STEPS = {
    "altitude": lambda sx, g: altitude_step_m(sx.vt_m_s, g, sx.scale),
}


def extra_state_steps(with_states, state_steps: StateSteps, g_m_s2: float = G0_M_S2) -> np.ndarray:
    """Steps of the extra states, in their SI units, in the state order of :mod:`jsblin.extra_states`.

    Parameters
    ----------
    with_states : sequence of str
        Kinds, e.g. ``("altitude",)``.
    state_steps : StateSteps
        The body-axis steps at the same trim point (their ``V_T`` and ``dV_T``).
    g_m_s2 : float
        Acceleration of gravity, m/s^2.

    Returns
    -------
    ndarray, shape (number of kinds in ``with_states`` that are not per-engine,)
    """
    from jsblin.extra_states import resolve_with

    # Per-engine kinds (``engines``) have one state per engine, whose steps the linearization
    # takes from the session (jsblin.linearize); they have none here.
    return np.array([_EXTRA_STEPS[e.kind](state_steps, g_m_s2) for e in resolve_with(with_states)
                     if not e.per_engine], dtype=float)
