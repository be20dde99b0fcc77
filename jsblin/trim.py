"""Trim: steady wings-level flight at a flight condition, to machine-level residuals.

JSBSim's own full trim (FGTrim, run by ``Session.jsbsim_trim_seed``) stops when the
body accelerations are below about 1e-3 ft/s^2, too coarse for a Jacobian whose smallest
entries are 1e-5. jsblin takes JSBSim's answer as a starting point (when it has one)
and solves the six body-axis balances itself by Newton's method on ``f(x, u)``:

- unknowns: angle of attack, throttle, elevator (longitudinal); sideslip, aileron,
  rudder (lateral); the true airspeed is held (from the Mach number or calibrated
  airspeed) and theta follows from alpha, beta and the flight-path angle;
- residuals: u_dot, w_dot, q_dot, v_dot, p_dot, r_dot.

The trim is steady on JSBSim's round, rotating Earth, not on a flat one: the body turns
with the local horizon at the transport rate (:meth:`jsblin.session.Session.horizon_rates_rad_s`),
so a level trim has q = -V / (R_meridian + h) flying north at the equator (-3.66e-5 rad/s
for the 737 at TM-78710 condition VI, where a flat-Earth trim has q = 0), and Coriolis and
the Earth's rate are in the accelerations the residuals are taken from. Flown unforced
in JSBSim, the 737 at condition VI then stays within 3e-6 m/s in u and 2e-8 rad in
theta over 100 s (the flat-Earth trim drifted 0.16 m/s and 6e-4 rad); the notes say
the rates used.

Where the condition cannot be flown level because the throttle would have to pass its
maximum (the 737 at TM-78710 Table VI condition V), jsblin says so with the axial
acceleration left at full throttle and, unless ``strict``, trims the steady descent at
the thrust limit instead: the flight-path angle becomes the unknown in the throttle's
place. ``TrimPoint.how`` says which kind of trim was made.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from jsblin.conditions import FlightCondition
from jsblin.errors import TrimError
from jsblin.extra_states import kinds_of_states, state_units
from jsblin.fcs_dynamics import residualized_note
from jsblin.units import G0_M_S2
from jsblin.session import MassProperties, Session
from jsblin.steady import LEVEL, SteadyFlight, body_rates_rad_s, pitch_attitude_rad

__all__ = ["TrimPoint", "trim", "format_trim", "TRIM_TOL_LINEAR_M_S2", "TRIM_TOL_ANGULAR_RAD_S2", "RESIDUAL_NAMES"]

TRIM_TOL_LINEAR_M_S2 = 1e-6
TRIM_TOL_ANGULAR_RAD_S2 = 1e-7
RESIDUAL_NAMES = ("u_dot", "w_dot", "q_dot", "v_dot", "p_dot", "r_dot")
_RESIDUAL_ROWS = np.array([0, 1, 2, 4, 5, 6])  # rows of xdot
_RESIDUAL_UNITS = ("m/s^2", "m/s^2", "rad/s^2", "m/s^2", "rad/s^2", "rad/s^2")
# The largest relative RPM rate, 1/s, of a propeller at a trim that still counts as
# steady (thrust goes as RPM^2: 1e-3/s moves it 0.2 % per second). FGPropulsion's
# steady-state solve leaves a steady propeller within rounding of its equilibrium: the
# survey's propeller aircraft (c172p/r/x, J3Cub, Camel, DHC6, Short_S23, jsblin-turboprop)
# measure 6e-17 to 2e-16/s; the unsteady ones 0.9/s (pogo-jsbsim) and 15/s (C130).
RPM_RATE_TOL_PER_S = 1e-3
_TOL = np.array([TRIM_TOL_LINEAR_M_S2, TRIM_TOL_LINEAR_M_S2, TRIM_TOL_ANGULAR_RAD_S2,
                 TRIM_TOL_LINEAR_M_S2, TRIM_TOL_ANGULAR_RAD_S2, TRIM_TOL_ANGULAR_RAD_S2])
_MAX_ITER = 40
# A coordinated turn's lateral load factor, g: the linear residuals' tolerance in g.
_NY_TOL_G = TRIM_TOL_LINEAR_M_S2 / G0_M_S2
_COORDINATE_MAX = 12
# A glide's first flight-path angle, deg: about a lift-to-drag ratio of 20.
_GLIDE_SEED_DEG = -3.0
# The throttle's bracket (see _unpin_throttle): stop at this u_dot, m/s^2, and Newton finishes.
_BRACKET_TOL_M_S2 = 1e-3
_BRACKET_MAX = 30
_BUT_U_DOT = np.array([1, 2, 3, 4, 5])
_THROTTLE_ONLY = np.array([0, 1, 0, 0, 0, 0], dtype=bool)


@dataclass(frozen=True)
class TrimPoint:
    """A trimmed steady flight.

    Attributes
    ----------
    condition : FlightCondition
        What was asked for.
    x : ndarray, shape (n,)
        States ``state_names``: body-axis u, w, q, theta, v, p, r, phi, psi, then the
        session's extra states at the condition (``h``, its altitude), SI.
    u : ndarray, shape (m,)
        Controls in ``control_names`` order, control units.
    control_names, control_units : tuple of str
    xdot : ndarray, shape (n,)
        ``f(x, u)`` at the trim, SI.
    residuals : dict
        The six body accelerations left, SI (``u_dot`` ... ``r_dot``).
    converged : bool
        Every residual within 1e-6 m/s^2 and 1e-7 rad/s^2.
    how : str
        ``"level"``, ``"gamma"`` (the flight-path angle asked for),
        ``"descent_at_thrust_limit"`` (level flight needed more than full throttle) or
        ``"glide"`` (at idle, the flight-path angle solved); a turn, pull-up, sideslip or
        engine out adds its kind (``turn``, ``pullup``, ``sideslip``, ``engine_out``),
        joined by ``+`` (see :mod:`jsblin.steady`).
    gamma_deg : float
        Flight-path angle flown, deg.
    alpha_deg, beta_deg : float
    vt_m_s, mach, vc_kt, altitude_m, qbar_pa : float
        Air data achieved.
    thrust_n : tuple of float
        Thrust of each engine, N.
    level_deficit_m_s2 : float or None
        For a thrust-limited trim: the axial acceleration (u_dot) left in level flight
        at full throttle, m/s^2 (negative: decelerating).
    iterations : int
        Newton iterations used.
    jsbsim_trim : str
        What JSBSim's own trim did: ``"not needed"`` when Newton converged from jsblin's
        own seed, else ``"converged"`` (its answer seeded Newton) or its failure.
    mass : MassProperties
        Read back from JSBSim.
    properties : dict
        JSBSim property values that recreate the trim point in plain JSBSim.
    fcs : str
        The session's FCS setting (``"on"`` or ``"off"``, the bare airframe).
    runtime_model : dict
        The runtime copy the trim was made in: its ``root`` and its ``patch``.
    notes : tuple of str
    state_names : tuple of str
        Names of the entries of ``x`` and ``xdot`` (the session's ``states``).
    steady : dict
        The kind of steady flight asked (``asked``) and what the trim flies: ``bank_deg``,
        ``sideslip_deg``, ``turn_rate_deg_s`` and ``pitch_rate_deg_s`` (relative to the
        horizon), JSBSim's ``load_factor`` (Nz) and ``lateral_load_factor`` (Ny) [g].
    """

    condition: FlightCondition
    x: np.ndarray
    u: np.ndarray
    control_names: tuple[str, ...]
    control_units: tuple[str, ...]
    xdot: np.ndarray
    residuals: dict
    converged: bool
    how: str
    gamma_deg: float
    alpha_deg: float
    beta_deg: float
    vt_m_s: float
    mach: float
    vc_kt: float
    altitude_m: float
    qbar_pa: float
    thrust_n: tuple[float, ...]
    level_deficit_m_s2: float | None
    iterations: int
    jsbsim_trim: str
    mass: MassProperties
    properties: dict
    fcs: str
    runtime_model: dict
    notes: tuple[str, ...] = field(default_factory=tuple)
    state_names: tuple[str, ...] = Session.states
    steady: dict = field(default_factory=dict)

    def __str__(self) -> str:
        return format_trim(self)

    def _repr_html_(self) -> str:
        from jsblin._text import render_blocks

        return render_blocks(_trim_blocks(self), html_output=True)

    def to_dict(self) -> dict:
        """The trim's document (``jsblin trim --json``), JSON-ready.

        Keys: ``aircraft``, ``fcs``, ``condition`` (asked for, and ``achieved``),
        ``trim`` (states, controls, residuals, air data, mass, the properties that
        recreate the point, notes) and ``runtime_model``. A linear model's document
        carries its ``condition`` and ``trim`` parts.
        """
        condition = self.condition.to_dict()
        condition["achieved"] = {"altitude_m": self.altitude_m, "mach": self.mach, "vc_kt": self.vc_kt,
                                 "vt_m_s": self.vt_m_s, "gamma_deg": self.gamma_deg, "alpha_deg": self.alpha_deg,
                                 "weight_kg": self.mass.weight_kg, "cg_mac": self.mass.cg_mac}
        return {"aircraft": self.condition.aircraft, "fcs": self.fcs, "condition": condition,
                "trim": self._trim_part(), "runtime_model": dict(self.runtime_model)}

    def _trim_part(self) -> dict:
        return {
            "converged": self.converged,
            "how": self.how,
            "residuals": dict(self.residuals),
            "residual_units": dict(zip(RESIDUAL_NAMES, _RESIDUAL_UNITS)),
            "tolerances": {"linear_m_s2": TRIM_TOL_LINEAR_M_S2, "angular_rad_s2": TRIM_TOL_ANGULAR_RAD_S2},
            "states": dict(zip(self.state_names, self.x.tolist())),
            "controls": dict(zip(self.control_names, self.u.tolist())),
            "control_units": dict(zip(self.control_names, self.control_units)),
            "alpha_deg": self.alpha_deg,
            "beta_deg": self.beta_deg,
            "gamma_deg": self.gamma_deg,
            "vt_m_s": self.vt_m_s,
            "mach": self.mach,
            "vc_kt": self.vc_kt,
            "altitude_m": self.altitude_m,
            "qbar_pa": self.qbar_pa,
            "thrust_per_engine_n": list(self.thrust_n),
            "level_deficit_m_s2": self.level_deficit_m_s2,
            "iterations": self.iterations,
            "jsbsim_trim": self.jsbsim_trim,
            "mass": self.mass.to_dict(),
            "properties": dict(self.properties),
            "notes": list(self.notes),
            "steady": dict(self.steady),
        }


class _Problem:
    """The trim equations: unknowns -> (x, u) -> the six residuals.

    The unknowns are (alpha, throttle, elevator, beta, aileron, rudder); the kind of steady
    flight (:class:`jsblin.steady.SteadyFlight`) changes two of them: a glide (and a descent
    at the thrust limit) solves the flight-path angle in the throttle's place, a sideslip
    solves the bank angle in the sideslip's place. A turn fixes the bank and the turn rate,
    a pull-up the pitch rate; the body rates follow from them and the attitude.
    """

    def __init__(self, session: Session, vt_m_s: float, gamma_rad: float, steady: SteadyFlight = LEVEL):
        self.s = session
        self.vt = vt_m_s
        self.gamma = gamma_rad
        self.steady = steady
        self.phi = steady.bank_rad(vt_m_s)  # the bank when given (0 wings level)
        self.psi_dot = steady.turn_rate_rad_s(vt_m_s)
        self.theta_dot = steady.pull_rate_rad_s(vt_m_s, gamma_rad)
        # A sideslip is given, and the bank that holds it is the fourth unknown.
        self.beta = None if steady.sideslip_deg is None else math.radians(steady.sideslip_deg)
        names = [c.name for c in session.controls]
        self.i_thr = session.throttle_index
        self.i_ele = names.index("elevator") if "elevator" in names else None
        self.i_ail = names.index("aileron") if "aileron" in names else None
        self.i_rud = names.index("rudder") if "rudder" in names else None
        if self.i_ele is None:
            raise TrimError(f"{session.config.name}: no elevator control to trim the pitch axis", "q_dot")
        self.u_base = np.array([0.0 if c.min <= 0.0 <= c.max else c.min for c in session.controls])
        self.free_gamma = False  # True: gamma is the unknown in the throttle's place
        self.throttle_fixed = None
        self.log: Callable[[str], None] | None = None  # where --verbose's iterations go
        if steady.glide:
            self.free_gamma = True
            if self.i_thr is not None:
                self.throttle_fixed = session.controls[self.i_thr].min

    @property
    def unknown_names(self) -> list[str]:
        """Names of the six unknowns, in ``z``'s order."""
        return ["alpha", "gamma" if self.free_gamma else "throttle", "elevator",
                "beta" if self.beta is None else "phi", "aileron", "rudder"]

    def state(self, alpha: float, beta: float, gamma: float, phi: float = 0.0) -> np.ndarray:
        if phi == 0.0 and self.psi_dot == 0.0 and self.theta_dot == 0.0:
            # Wings level: sin(gamma) = cos(beta) sin(theta - alpha).
            ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
            theta = alpha + math.asin(max(-1.0, min(1.0, math.sin(gamma) / cb)))
            u, w, v = self.vt * ca * cb, self.vt * sa * cb, self.vt * sb
            # Steady on JSBSim's round Earth: the body turns with the local horizon.
            p, q, r = self.s.level_horizon_rates_rad_s(u, w, v, theta)
            return self.s.full_state([u, w, q, theta, v, p, r, 0.0, 0.0])
        theta = pitch_attitude_rad(alpha, beta, phi, gamma)
        ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        u, w, v = self.vt * ca * cb, self.vt * sa * cb, self.vt * sb
        # A pull-up's rate follows the flight-path angle, which a descent at the thrust limit solves.
        theta_dot = self.theta_dot if self.steady.load_factor is None else self.steady.pull_rate_rad_s(self.vt, gamma)
        p, q, r = body_rates_rad_s(phi, theta, theta_dot, self.psi_dot)
        # The rates relative to the horizon, plus the horizon's own turn (round Earth).
        hp, hq, hr = self.s.horizon_rates_rad_s([u, w, 0.0, theta, v, 0.0, 0.0, phi, 0.0]).tolist()
        return self.s.full_state([u, w, q + hq, theta, v, p + hp, r + hr, phi, 0.0])

    def unpack(self, z: np.ndarray | list[float]) -> tuple[np.ndarray, np.ndarray, float]:
        alpha, third, ele, fourth, ail, rud = z.tolist() if isinstance(z, np.ndarray) else z
        u = self.u_base.copy()
        if self.free_gamma:
            gamma = third
            if self.i_thr is not None:
                u[self.i_thr] = self.throttle_fixed
        else:
            gamma = self.gamma
            if self.i_thr is not None:
                u[self.i_thr] = third
        u[self.i_ele] = ele
        if self.i_ail is not None:
            u[self.i_ail] = ail
        if self.i_rud is not None:
            u[self.i_rud] = rud
        beta, phi = (fourth, self.phi) if self.beta is None else (self.beta, fourth)
        return self.state(alpha, beta, gamma, phi), u, gamma

    def residual(self, z: np.ndarray | list[float]) -> np.ndarray:
        x, u, _ = self.unpack(z)
        return self.s.xdot(x, u)[_RESIDUAL_ROWS]

    def active(self) -> np.ndarray:
        """Which unknowns are solved for (a missing control stays fixed at its base)."""
        act = np.ones(6, dtype=bool)
        if self.i_thr is None and not self.free_gamma:
            act[1] = False
        if self.i_ail is None:
            act[4] = False
        if self.i_rud is None:
            act[5] = False
        return act

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the unknowns: alpha and beta within a plausible envelope, the flight-path
        angle (when free) within +-30 deg, the bank (when solved) within +-80 deg, controls
        within their travel (0 when absent)."""
        def travel(i: int | None) -> tuple[float, float]:
            return (0.0, 0.0) if i is None else (self.s.controls[i].min, self.s.controls[i].max)

        third = (-math.radians(30), math.radians(30)) if self.free_gamma else travel(self.i_thr)
        fourth = (-math.radians(20), math.radians(20)) if self.beta is None else (-math.radians(80), math.radians(80))
        pairs = [(-math.radians(20), math.radians(25)), third, travel(self.i_ele),
                 fourth, travel(self.i_ail), travel(self.i_rud)]
        lo, hi = zip(*pairs)
        return np.array(lo), np.array(hi)


def _newton(problem: _Problem, z0: np.ndarray, rows: np.ndarray | None = None,
            fixed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, int, np.ndarray]:
    """Damped Newton on the residual rows ``rows`` over the active unknowns.

    Returns the unknowns, the full residual, the iterations and a mask of unknowns
    that ended pinned at a bound.
    """
    act = problem.active()
    if fixed is not None:
        act &= ~fixed
    rows = np.arange(6) if rows is None else rows
    lo, hi = problem.bounds()
    z = np.clip(z0.astype(float), lo, hi)
    r = problem.residual(z)
    scale = np.array([1e-4, 1e-4, 1e-5, 1e-4, 1e-5, 1e-5, ])
    h = np.array([1e-5, 1e-5, 1e-5 * max(1.0, problem.s.controls[problem.i_ele].range), 1e-5,
                  1e-5 * (problem.s.controls[problem.i_ail].range if problem.i_ail is not None else 1),
                  1e-5 * (problem.s.controls[problem.i_rud].range if problem.i_rud is not None else 1)])
    if problem.free_gamma:
        h[1] = 1e-5
    elif problem.i_thr is not None:
        h[1] = 1e-5 * problem.s.controls[problem.i_thr].range
    it = 0
    idx = np.flatnonzero(act)
    pinned = np.zeros(6, dtype=bool)
    J = None
    # The row selections of the loop, made once.
    tol_rows, scale_rows, scale_col = _TOL[rows] * 0.1, scale[rows], scale[rows, None]
    merit = ((r[rows] / scale_rows) ** 2).sum()
    if problem.log is not None:
        problem.log(f"newton: {len(idx)} unknowns ({', '.join(problem.unknown_names[j] for j in idx)}) "
                    f"on {len(rows)} residuals ({', '.join(RESIDUAL_NAMES[i] for i in rows)}); angles in deg, "
                    f"controls in their units, residuals in m/s^2 and rad/s^2")
        problem.log(_iteration_line(problem, 0, z, r, None, 1.0))
    for it in range(1, _MAX_ITER + 1):
        if (np.abs(r[rows]) <= tol_rows).all():
            break
        fresh = J is None
        if fresh:
            J = np.empty((len(rows), len(idx)))
            # On lists of floats (the same sums as numpy's), 12 residuals per Jacobian.
            zl, hl = z.tolist(), h.tolist()
            for k, j in enumerate(idx.tolist()):
                zp, zm = zl.copy(), zl.copy()
                zp[j] += hl[j]
                zm[j] -= hl[j]
                J[:, k] = (problem.residual(zp)[rows] - problem.residual(zm)[rows]) / (2 * hl[j])
            if not np.isfinite(J).all():
                # The model is not finite beside this point (a table or a solver that blows up):
                # stop at the last finite point, whose residual the caller reports.
                break
        step, *_ = np.linalg.lstsq(J / scale_col, -r[rows] / scale_rows, rcond=None)
        full = np.zeros(6)
        full[idx] = step
        lam = 1.0
        while True:
            zt = (z + lam * full).clip(lo, hi)
            rt = problem.residual(zt)
            new_merit = ((rt[rows] / scale_rows) ** 2).sum()
            if new_merit < merit or lam < 1e-3:
                break
            lam *= 0.5
        if not math.isfinite(new_merit):
            if fresh:
                break  # not finite even at 1/1000 of the step: stop at the last finite point
            J = None
            continue
        if new_merit >= merit and not fresh:
            J = None  # the kept Jacobian no longer points downhill: rebuild it here
            continue
        if problem.log is not None:
            problem.log(_iteration_line(problem, it, zt, rt, full, lam, fresh))
        z, r = zt, rt
        pinned = (z <= lo) | (z >= hi)
        # The trim equations are nearly linear in the unknowns, so one Jacobian usually
        # serves several steps (a chord method: one evaluation per step instead of 13);
        # it is rebuilt as soon as a step gains less than a factor of 10 in residual.
        if new_merit > 1e-2 * merit or lam < 1.0:
            J = None
        merit = new_merit  # r's merit from here
    return z, r, it, pinned & act


def _iteration_line(problem: _Problem, it: int, z: np.ndarray, r: np.ndarray, step: np.ndarray | None,
                    lam: float, fresh: bool = True) -> str:
    """One line of ``--verbose``: the unknowns after iteration ``it``, the residuals there and
    the step taken to reach them (angles in deg, controls in their units; ``x lam`` the line
    search's fraction of the Newton step; ``J kept`` when the last Jacobian served again)."""
    names = problem.unknown_names
    angle = {"alpha", "gamma", "beta", "phi"}

    def value(name: str, v: float) -> str:
        return f"{name} {math.degrees(v) if name in angle else v:+.6g}"

    unknowns = " ".join(value(n, v) for n, v in zip(names, z.tolist()))
    residuals = " ".join(f"{n} {v:+.2e}" for n, v in zip(RESIDUAL_NAMES, r.tolist()))
    line = f"  {it:2d}: {unknowns} | {residuals}"
    if step is not None:
        moved = " ".join(value(n, v) for n, v in zip(names, (lam * step).tolist()) if v != 0.0)
        line += f" | step {moved} (x {lam:g}{'' if fresh else ', J kept'})"
    return line


def _thrust_is_dead(problem: _Problem, z: np.ndarray) -> bool:
    """Whether thrust is the same at idle and full throttle at the unknowns ``z``."""
    thr = problem.s.controls[problem.i_thr]
    thrusts = []
    for value in (thr.min, thr.max):
        zt = z.copy()
        zt[1] = value
        x, u, _ = problem.unpack(zt)
        problem.s.xdot(x, u)
        thrusts.append(problem.s.thrust_n())
    return abs(thrusts[1] - thrusts[0]) <= 1e-6 * (1.0 + abs(thrusts[0]))


def _held_throttle(problem: _Problem, z: np.ndarray, throttle: float) -> tuple[np.ndarray, np.ndarray, int]:
    """The five other balances solved with the throttle held at ``throttle``: (unknowns, residual, iterations)."""
    zt = z.copy()
    zt[1] = throttle
    zs, rs, it, _ = _newton(problem, zt, rows=_BUT_U_DOT, fixed=_THROTTLE_ONLY)
    return zs, rs, it


def _unpin_throttle(problem: _Problem, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, np.ndarray] | None:
    """A new start for Newton when it left the throttle at a bound the balance does not put it at.

    A turbine's thrust in JSBSim's trim phase is idle + (mil - idle) N2norm^2 with N2norm the
    throttle (FGTurbine::Trim): its slope is zero at idle, and an afterburner above military
    thrust (augmethod 2) makes it much steeper there. A Newton step taken in the afterburner
    range overshoots to idle, and at idle the throttle column of the Jacobian is zero, so
    Newton stays there decelerating (the wheel's f16 at 5000 ft, 202 kt). A bound is the
    answer only when u_dot there, with the other five balances solved, says to go further
    out (full throttle and still decelerating: a thrust limit). Otherwise u_dot(throttle)
    changes sign between the bounds and its root is bracketed (regula falsi, Illinois
    variant, each point a solve of the other five balances), and Newton restarts there,
    where the thrust has a slope. Thrust grows with the throttle, so u_dot does.

    Returns
    -------
    tuple or None
        Newton's result from the new start, ``(z, residual, iterations, pinned)`` with the
        iterations of the bracketing included; from full throttle when u_dot is negative at
        both bounds (a thrust limit, which the caller then trims as a descent); None when
        the bound is the answer or the thrust does not change.
    """
    thr = problem.s.controls[problem.i_thr]
    at = thr.min if z[1] <= thr.min else thr.max
    other = thr.max if at == thr.min else thr.min
    z_at, r_at, iters = _held_throttle(problem, z, at)
    if (r_at[0] >= 0.0) if at == thr.min else (r_at[0] <= 0.0):
        return None
    z_o, r_o, more = _held_throttle(problem, z_at, other)
    iters += more
    if r_o[0] == r_at[0]:
        return None
    if (r_o[0] < 0.0) == (r_at[0] < 0.0):
        # Decelerating at both ends: the thrust limit, start from full throttle; accelerating
        # at both: more thrust than the balance wants even at idle, start from idle.
        end = thr.max if r_o[0] < 0.0 else thr.min
        start = z_o if other == end else z_at
    else:
        (a, ga, za), (b, gb, zb) = (at, r_at[0], z_at), (other, r_o[0], z_o)
        start, side = zb, 0
        for _ in range(_BRACKET_MAX):
            t = b - gb * (b - a) / (gb - ga)
            zt, rt, more = _held_throttle(problem, za if abs(t - a) < abs(t - b) else zb, t)
            iters += more
            start = zt
            if abs(rt[0]) <= _BRACKET_TOL_M_S2 or abs(b - a) <= 1e-6 * thr.range:
                break
            if (rt[0] < 0.0) == (gb < 0.0):
                b, gb, zb = t, rt[0], zt
                if side == 1:
                    ga *= 0.5  # Illinois: the end kept twice is halved, so the bracket shrinks from both sides
                side = 1
            else:
                a, ga, za = t, rt[0], zt
                if side == -1:
                    gb *= 0.5
                side = -1
    z2, r2, more, pinned = _newton(problem, start)
    return z2, r2, iters + more, pinned


def _jsbsim_seed(session: Session, vt_m_s: float, gamma_rad: float,
                 problem: _Problem) -> tuple[np.ndarray | None, str]:
    """JSBSim's full trim as a starting point for the unknowns, or None with the reason it failed.

    A control the aircraft lacks starts at 0, as in ``_Problem.unpack``.
    """
    found = session.jsbsim_trim_seed(vt_m_s, gamma_rad, problem.u_base)
    if not found.converged:
        return None, found.status
    u = found.u

    def control(i: int | None) -> float:
        return u[i] if i is not None else 0.0

    return np.array([found.alpha_rad, control(problem.i_thr), u[problem.i_ele], found.beta_rad,
                     control(problem.i_ail), control(problem.i_rud)]), found.status


def _check_finite(cond: FlightCondition, r: np.ndarray) -> None:
    """Raise the trim's failure when Newton ended where the model's accelerations are not finite."""
    bad = [n for n, v in zip(RESIDUAL_NAMES, r) if not math.isfinite(v)]
    if bad:
        raise TrimError(f"no trim at {cond.description or 'this condition'}: the model's accelerations are not "
                        f"finite where the trim ends ({', '.join(bad)}): it blows up near this condition", bad[0],
                        math.nan)


def _worst(r: np.ndarray) -> tuple[str, float]:
    ratio = np.abs(r) / _TOL
    i = int(np.argmax(ratio))
    return RESIDUAL_NAMES[i], float(r[i])


def trim(session: Session, *, strict: bool = False, log: Callable[[str], None] | None = None) -> TrimPoint:
    """Trim the session's aircraft in steady wings-level flight at its condition.

    Parameters
    ----------
    session : Session
        Loaded at the condition (weight, c.g., flaps, gear applied).
    strict : bool
        If level flight needs more than full throttle, raise instead of trimming the
        steady descent at the thrust limit.
    log : callable, optional
        Called with one line of text per stage of the solve and per Newton iteration (the
        unknowns, the six residuals, the step): ``jsblin trim --verbose`` prints them on stderr.

    Returns
    -------
    TrimPoint

    Raises
    ------
    TrimError
        No trim within the tolerances; the message names the axis with the largest
        residual, its value, and the control that ran out.
    """
    from jsblin._args import check_bool, check_has

    check_has(session, "session", "a jsblin Session (jsblin.Session)", ("evaluate", "controls", "condition"))
    check_bool(strict, "strict")
    # Newton may pass through states where the model overflows; such steps are rejected and a
    # trim that ends there is reported as not finite, so numpy's warnings would only be noise
    # on stderr beside the one-line error.
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        return _trim(session, strict, log)


def _trim(session: Session, strict: bool, log: Callable[[str], None] | None) -> TrimPoint:
    cond = session.condition
    session.pass_stats(reset=True)  # count this trim's zero-dt passes alone
    vt = session.true_airspeed_m_s(mach=cond.mach, vc_kt=cond.vc_kt if cond.mach is None else None)
    gamma = math.radians(cond.gamma_deg)
    steady = cond.steady
    problem = _Problem(session, vt, gamma, steady)
    problem.log = log
    if log is not None:
        log(f"trim {session.config.name} at {cond.description or 'the condition'}: "
            f"{'+'.join(steady.kinds) or 'level'}, V {vt:.4g} m/s; tolerances {TRIM_TOL_LINEAR_M_S2:g} m/s^2, "
            f"{TRIM_TOL_ANGULAR_RAD_S2:g} rad/s^2; from jsblin's seed")
    # jsblin's own seed first: Newton from it converged at every Table VI condition in
    # 4-6 steps, in less time than JSBSim's full trim takes; FGTrim's answer is the
    # fallback starting point when it does not.
    seed = np.array([math.radians(3.0), 0.0, 0.0, 0.0, 0.0, 0.0])
    if problem.free_gamma:
        seed[1] = math.radians(_GLIDE_SEED_DEG)
    elif problem.i_thr is not None:
        thr = problem.s.controls[problem.i_thr]
        seed[1] = thr.min + 0.6 * thr.range
    z, r, iters, pinned = _newton(problem, seed)
    jsb = "not needed"
    thr_pinned = problem.i_thr is not None and pinned[1] and not problem.free_gamma
    if not np.all(np.abs(r) <= _TOL) and not thr_pinned:
        jseed, jsb = _jsbsim_seed(session, vt, gamma, problem)
        if log is not None:
            log(f"not converged from jsblin's seed; JSBSim's own trim: {jsb}")
        if jseed is not None:
            # FGTrim's answer is wings-level straight powered flight: its alpha and controls
            # start the other kinds too, with their own unknowns at their seeds.
            if problem.free_gamma:
                jseed[1] = seed[1]
            if problem.beta is not None:
                jseed[3] = 0.0
            z2, r2, more, pinned2 = _newton(problem, jseed)
            iters += more
            if np.max(np.abs(r2) / _TOL) < np.max(np.abs(r) / _TOL):
                z, r, pinned = z2, r2, pinned2
    if (not np.all(np.abs(r) <= _TOL) and problem.i_thr is not None and pinned[1] and not problem.free_gamma
            and not _thrust_is_dead(problem, z)):
        if log is not None:
            log("the throttle ended at a bound: bracketing u_dot's sign change over the throttle")
        unpinned = _unpin_throttle(problem, z)
        if unpinned is not None:
            z2, r2, more, pinned2 = unpinned
            iters += more
            if np.max(np.abs(r2) / _TOL) < np.max(np.abs(r) / _TOL):
                z, r, pinned = z2, r2, pinned2
    notes: list[str] = []
    how = "glide" if steady.glide else "level" if gamma == 0.0 else "gamma"
    deficit = None
    ok = bool(np.all(np.abs(r) <= _TOL))
    thr_pinned_hi = (problem.i_thr is not None and pinned[1] and not problem.free_gamma
                     and z[1] >= problem.s.controls[problem.i_thr].max)
    thr_pinned_any = problem.i_thr is not None and bool(pinned[1]) and not problem.free_gamma
    if not ok and thr_pinned_any and _thrust_is_dead(problem, z):
        # Not a thrust limit: an engine that does not run would trim a glide (Newton
        # may leave the useless throttle at either end).
        axis, value = _worst(r)
        raise TrimError(f"no trim at {cond.description or 'this condition'}: the engines give the same thrust "
                        f"({session.thrust_n():.0f} N) at every throttle ({session.engines_without_thrust()}); {axis} residual "
                        f"{value:+.3g} {_RESIDUAL_UNITS[RESIDUAL_NAMES.index(axis)]}", axis, value)
    if not ok and thr_pinned_hi:
        # Level flight needs more thrust than the engines give: how much short is it?
        zl, rl, _, _ = _newton(problem, z, rows=_BUT_U_DOT, fixed=_THROTTLE_ONLY)
        _check_finite(cond, rl)
        deficit = float(rl[0])
        # Accelerating at full throttle is no thrust limit (the error below names the throttle).
        thr_pinned_hi = deficit < 0.0
        if not thr_pinned_hi:
            deficit = None
    if not ok and thr_pinned_hi:
        message = (f"level flight at {cond.description or 'this condition'} needs more thrust than the engines give: "
                   f"at full throttle u_dot is still {deficit:+.3f} m/s^2")
        if strict:
            raise TrimError(f"{message} (--strict: no descent trimmed)", "u_dot", deficit)
        problem.free_gamma = True
        problem.throttle_fixed = problem.s.controls[problem.i_thr].max
        if log is not None:
            log(message + "; solving the descent at full throttle (gamma in the throttle's place)")
        z0 = zl.copy()
        z0[1] = gamma + math.asin(max(-0.5, min(0.5, deficit / 9.80665)))
        z, r, more, pinned = _newton(problem, z0)
        iters += more
        how = "descent_at_thrust_limit"
        notes.append(message + f"; trimmed the steady descent at full throttle instead "
                               f"(gamma {math.degrees(z[1]):.2f} deg)")
        ok = bool(np.all(np.abs(r) <= _TOL))
    if ok and steady.turning:
        z, r, more, pinned, coordination = _coordinate(problem, z, log)
        iters += more
        notes.append(coordination)
        ok = bool(np.all(np.abs(r) <= _TOL))
    _check_finite(cond, r)
    if not ok:
        axis, value = _worst(r)
        names = problem.unknown_names
        limits = [names[i] for i in np.flatnonzero(pinned)]
        lim = f"; at its limit: {', '.join(limits)}" if limits else ""
        held = [c for c in ("rudder", "aileron") if c in limits]
        if problem.beta is not None and held:
            lim += (f" (the {' and '.join(held)} cannot hold {steady.sideslip_deg:g} deg of sideslip at "
                    f"this condition)")
        if problem.i_thr is not None and not problem.free_gamma and _thrust_is_dead(problem, z):
            lim += f"; the engines give the same thrust at every throttle ({session.engines_without_thrust()})"
        unit = _RESIDUAL_UNITS[RESIDUAL_NAMES.index(axis)]
        raise TrimError(f"no trim at {cond.description or 'this condition'}: {axis} residual {value:+.3g} {unit} "
                        f"(allowed {_TOL[RESIDUAL_NAMES.index(axis)]:g}){lim}", axis, value)
    x, u, gamma_flown = problem.unpack(z)
    # --with engines: the engine states at their steady values, their dynamics measured here.
    x = session.engine_trim_values(x, u)
    x = session.fcs_trim_values(x, u)  # --with fcs: the FCS states at their steady values
    xdot = session.xdot(x, u)
    load_factors = session.body_load_factors()
    _check_propellers_steady(session)
    air = session.air_data()
    thrusts = tuple(session.engine_thrusts_n())
    residuals = dict(zip(RESIDUAL_NAMES, xdot[_RESIDUAL_ROWS].tolist()))
    props = session.recreate_properties(x, u)
    notes.append(_round_earth_note(session, x))
    passes = session.pass_stats(reset=True)
    notes.append(f"f(x, u): {passes['mean']:.1f} zero-dt passes per evaluation on average, at most "
                 f"{passes['max']} ({passes['method']})"
                 + (f"; {passes['unconverged']} evaluations did not settle" if passes["unconverged"] else ""))
    fcs_note = residualized_note(session.fcs_elements)
    if fcs_note:
        notes.append(fcs_note)
    if cond.table_mach is not None and cond.table_vc_kt is not None:
        notes.append(f"table: Mach {cond.table_mach:.3f}, {cond.table_vc_kt:.0f} kt; achieved: Mach {air['mach']:.3f}, "
                     f"{air['vc_kt']:.1f} kt (held {'Mach' if cond.hold == 'mach' else 'airspeed'})")
    return TrimPoint(
        condition=cond, x=x, u=u, control_names=tuple(c.name for c in session.controls),
        control_units=tuple(c.unit for c in session.controls), xdot=xdot, residuals=residuals,
        converged=True, how=_how(how, steady), gamma_deg=math.degrees(gamma_flown),
        alpha_deg=math.degrees(air["alpha_rad"]),
        beta_deg=math.degrees(air["beta_rad"]), vt_m_s=air["vt_m_s"], mach=air["mach"], vc_kt=air["vc_kt"],
        altitude_m=session.alt_m, qbar_pa=air["qbar_pa"], thrust_n=thrusts, level_deficit_m_s2=deficit,
        iterations=iters, jsbsim_trim=jsb, mass=session.mass_properties(), properties=props, fcs=session.fcs,
        runtime_model={"root": str(session.runtime.root), "patch": session.runtime.patch}, notes=tuple(notes),
        state_names=tuple(session.states), steady=_steady_achieved(steady, x, xdot, vt, load_factors),
    )


def _how(base: str, steady: SteadyFlight) -> str:
    """``TrimPoint.how``: the kinds of steady flight joined by ``+`` (``turn``,
    ``turn+engine_out``), after the vertical path when it is not level (``glide+turn``,
    ``descent_at_thrust_limit+sideslip``); ``level`` alone for wings-level straight flight."""
    kinds = [k for k in steady.kinds if k != "glide"]
    return "+".join(([base] if base != "level" or not kinds else []) + kinds)


def _steady_achieved(steady: SteadyFlight, x: np.ndarray, xdot: np.ndarray, vt_m_s: float,
                     load_factors: tuple[float, float, float]) -> dict:
    """What the trim flies, to compare with what was asked (``asked``): bank and sideslip angles,
    deg, the turn rate and pitch rate relative to the horizon (f's Euler-angle rates), deg/s, and
    JSBSim's load factors Nz and Ny (:meth:`Session.body_load_factors`), g."""
    return {"asked": steady.to_dict(), "bank_deg": math.degrees(x[7]),
            "sideslip_deg": math.degrees(math.asin(max(-1.0, min(1.0, x[4] / vt_m_s)))),
            "turn_rate_deg_s": math.degrees(xdot[8]), "pitch_rate_deg_s": math.degrees(xdot[3]),
            "load_factor": load_factors[2], "lateral_load_factor": load_factors[1]}


def _coordinate(problem: _Problem, z: np.ndarray, log: Callable[[str], None] | None
                ) -> tuple[np.ndarray, np.ndarray, int, np.ndarray, str]:
    """Coordinate a trimmed turn: no lateral load factor (JSBSim's Ny, the slip ball, zero).

    The textbook turn rate g tan(phi) / V (FGTrim's tTurn divides by u instead) is exact for
    the bank of the lift (the wind axes'), not for the Euler bank phi: at phi it leaves a side
    force (Ny 0.0033 g on the 737 at 30 deg, 250 kt; 0.013 g at 60 deg) that the sideslip then
    holds. The quantity not given
    (the turn rate for a bank, the bank for a turn rate) is moved by the secant method, each
    point a Newton trim of the six balances, until |Ny| is the linear residuals' tolerance
    over g.

    Returns
    -------
    z, residual, iterations, pinned, note
    """
    by_bank = problem.steady.bank_deg is not None
    session = problem.s

    def ny(zc: np.ndarray) -> float:
        x, u, _ = problem.unpack(zc)
        session.xdot(x, u)
        return session.body_load_factors()[1]

    def put(c: float) -> None:
        if by_bank:
            problem.psi_dot = c
        else:
            problem.phi = c

    c0 = problem.psi_dot if by_bank else problem.phi
    start, n0 = c0, ny(z)
    what = "turn rate" if by_bank else "bank"
    if log is not None:
        log(f"coordinating the turn: Ny {n0:+.3e} g at the {what} of g tan(phi) / V; secant on the {what}")
    iters, r, pinned = 0, problem.residual(z), np.zeros(6, dtype=bool)
    c1, z1, n1 = c0, z, n0
    if abs(n0) > _NY_TOL_G:
        c1 = c0 * (1.0 + 1e-3) if c0 != 0.0 else 1e-6
        for _ in range(_COORDINATE_MAX):
            put(c1)
            z1, r, more, pinned = _newton(problem, z1)
            iters += more
            n1 = ny(z1)
            if log is not None:
                log(f"  {what} {math.degrees(c1):+.8g} {'deg/s' if by_bank else 'deg'}: Ny {n1:+.3e} g")
            if abs(n1) <= _NY_TOL_G or n1 == n0:
                break
            c0, n0, c1 = c1, n1, c1 - n1 * (c1 - c0) / (n1 - n0)
    if abs(n1) > _NY_TOL_G:
        raise TrimError(f"no coordinated turn at {session.condition.description}: the lateral load factor stays "
                        f"{n1:+.3g} g (allowed {_NY_TOL_G:.2g})", "v_dot", n1 * G0_M_S2)
    if start == 0.0 and c1 == 0.0:
        return (z1, r, iters, pinned,
                f"a turn at zero {'bank' if by_bank else 'turn rate'}: wings-level straight flight (Ny {n1:+.1e} g)")
    rel = (c1 - start) / start if start != 0.0 else math.inf
    if by_bank:
        note = (f"coordinated turn (Ny {n1:+.1e} g): turn rate {math.degrees(c1):.5g} deg/s, {100 * rel:+.3f} % "
                f"from g tan(phi) / V ({math.degrees(start):.5g} deg/s), the bank of the lift not being the "
                f"Euler bank")
    else:
        note = (f"coordinated turn (Ny {n1:+.1e} g): bank {math.degrees(c1):.5g} deg, {100 * rel:+.3f} % from "
                f"atan(psi_dot V / g) ({math.degrees(start):.5g} deg), the bank of the lift not being the Euler bank")
    return z1, r, iters, pinned, note


def _check_propellers_steady(session: Session) -> None:
    """Raise TrimError when a propeller's RPM is not steady at the trim just evaluated.

    The RPM is an engine state that f(x, u) does not hold (an evaluation leaves it where
    it is, and FGPropulsion's steady-state solve, marching in 0.5-s steps, can leave it
    where the propeller has no equilibrium): a trim whose propeller runs down in flight is
    no equilibrium of the flight, however small its residuals. The rate is JSBSim's own
    (:meth:`Session.propeller_rpm_rates`), held against :data:`RPM_RATE_TOL_PER_S`.
    """
    bad = [r for r in session.propeller_rpm_rates() if r.relative_rate_per_s > RPM_RATE_TOL_PER_S]
    if not bad:
        return
    r = max(bad, key=lambda r: r.relative_rate_per_s)
    cond = session.condition
    way = "decays" if r.rate_rpm_s < 0.0 else "rises"
    power = f"{r.engine_power_w / 1e3:.4g} kW"
    if r.absorbed_power_w <= 0.0:
        why = f"the propeller windmills ({r.absorbed_power_w / 1e3:.4g} kW absorbed) and its engine gives it {power}"
    elif r.engine_power_w < 1e-3 * r.absorbed_power_w:
        why = f"its engine gives the propeller no shaft power ({power} of the {r.absorbed_power_w / 1e3:.4g} kW it absorbs)"
    else:
        why = f"its engine gives the propeller {power}, which absorbs {r.absorbed_power_w / 1e3:.4g} kW"
    if r.pass_step_s > 0.0:
        what = (f"JSBSim's steady-state solve does not settle it: its last {r.pass_step_s:g}-s step moves it at "
                f"{r.rate_rpm_s:+.5g} rpm/s, to {r.rpm:.0f} rpm")
    else:
        what = f"{r.rpm:.0f} rpm {way} at {abs(r.rate_rpm_s):.5g} rpm/s"
    raise TrimError(f"no steady flight at {cond.description or 'this condition'}: engine {r.engine}'s propeller is not "
                    f"at a steady RPM ({what}, "
                    f"{r.relative_rate_per_s:.3g}/s of its RPM, allowed {RPM_RATE_TOL_PER_S:g}/s: {why})",
                    "rpm_dot", r.rate_rpm_s * 2.0 * math.pi / 60.0)


def _round_earth_note(session: Session, x: np.ndarray) -> str:
    """What the round Earth does to the trim: the body rates that follow the horizon."""
    p, q, r = x[5], x[2], x[6]
    return (f"round Earth: steady flight turns with the local horizon (WGS84, at lat "
            f"{math.degrees(session.latitude_rad):.1f} deg), so the trim has body rates "
            f"p {p:+.3g}, q {q:+.3g}, r {r:+.3g} rad/s (a flat-Earth trim has 0) and f's Euler-angle rates "
            f"are relative to the horizon")


def _units_of(names) -> tuple[str, ...]:
    """The units of a trim's states: the kinds' (:func:`state_units`), then the engine states'."""
    from jsblin.engine_states import is_engine_state, unit_of_state
    from jsblin.extra_states import is_fcs_state

    return (state_units(kinds_of_states(names)) + tuple(unit_of_state(n) for n in names if is_engine_state(n))
            + tuple("fcs" for n in names if is_fcs_state(n)))


def format_trim(tp: TrimPoint) -> str:
    """The trim summary as aligned text (what ``jsblin trim`` prints)."""
    from jsblin._text import render_blocks

    return render_blocks(_trim_blocks(tp))


def _trim_blocks(tp: TrimPoint) -> list:
    """The trim summary as prose lines and ``(caption, headers, rows, align)`` tables
    (:func:`jsblin._text.render_blocks` gives its text and its HTML)."""
    c = tp.condition
    lines = [f"{c.aircraft}  {('condition ' + c.condition_id + ': ') if c.condition_id else ''}"
             f"{c.description}  (c.g. {c.cg_label}, fcs {tp.fcs})"]
    if "descent_at_thrust_limit" in tp.how.split("+"):
        lines.append(f"NOT LEVEL: level flight needs more thrust than the engines give (u_dot "
                     f"{tp.level_deficit_m_s2:+.3f} m/s^2 left at full throttle); trimmed the steady descent at "
                     f"full throttle: gamma {tp.gamma_deg:.2f} deg")
    else:
        lines.append(f"trim: {tp.how}, gamma {tp.gamma_deg:.2f} deg, {tp.iterations} Newton iterations "
                     f"(JSBSim's own trim: {tp.jsbsim_trim})")
    if tp.steady and tp.steady["asked"]["kinds"] and tp.steady["asked"]["kinds"] != ["glide"]:
        st = tp.steady
        lines.append(f"steady flight: bank {st['bank_deg']:.3f} deg, sideslip {st['sideslip_deg']:.3f} deg, turn rate "
                     f"{st['turn_rate_deg_s']:.4f} deg/s, pitch rate {st['pitch_rate_deg_s']:.4f} deg/s (relative to "
                     f"the horizon), load factors Nz {st['load_factor']:.4f} g, Ny {st['lateral_load_factor']:+.2e} g")
    rows = [["altitude_m", f"{c.altitude_m:.1f}", f"{tp.altitude_m:.1f}"],
            ["mach", "" if c.table_mach is None and c.mach is None else f"{(c.table_mach or c.mach):.3f}", f"{tp.mach:.4f}"],
            ["vc_kt", "" if c.table_vc_kt is None and c.vc_kt is None else f"{(c.table_vc_kt or c.vc_kt):.1f}", f"{tp.vc_kt:.1f}"],
            ["gamma_deg", f"{c.gamma_deg:.2f}", f"{tp.gamma_deg:.3f}"]]
    if c.weight_kg is not None:
        rows.append(["weight_kg", f"{c.weight_kg:.1f}", f"{tp.mass.weight_kg:.1f}"])
        rows.append(["cg_mac", f"{c.cg_mac:.3f}", f"{tp.mass.cg_mac:.4f}"])
    held = "Mach" if c.hold == "mach" else "calibrated airspeed"
    lines.append(("", ["", "asked" if c.condition_id is None else "table", f"achieved (held {held})"], rows, "lrr"))
    srows = [[n, f"{v:.6g}", u] for n, v, u in zip(tp.state_names, tp.x, _units_of(tp.state_names))]
    srows += [["alpha", f"{tp.alpha_deg:.4f}", "deg"], ["beta", f"{tp.beta_deg:.4f}", "deg"],
              ["qbar", f"{tp.qbar_pa:.1f}", "Pa"]]
    lines.append(("", ["state", "value", "unit"], srows, "lrl"))
    crow = [[n, f"{v:.6g}", u] for n, v, u in zip(tp.control_names, tp.u, tp.control_units)]
    crow += [[f"thrust engine {i}", f"{t:.1f}", "N"] for i, t in enumerate(tp.thrust_n)]
    lines.append(("", ["control", "value", "unit"], crow, "lrl"))
    rrow = [[n, f"{v:+.2e}", "m/s^2" if n in ("u_dot", "w_dot", "v_dot") else "rad/s^2"] for n, v in tp.residuals.items()]
    lines.append(("", ["residual", "value", "unit"], rrow, "lrl"))
    lines += [f"note: {n}" for n in tp.notes + c.notes if not n.startswith("table:")]
    return lines
