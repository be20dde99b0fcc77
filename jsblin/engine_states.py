"""The engines' own states (``--with engines``), with the throttle as input.

In a zero-dt evaluation JSBSim's engines sit at the steady state of their throttle, so the
nine-state model's thrust follows a throttle change at once; in flight the engines lag.
``--with engines`` adds, after the other states, per engine:

- **a turbine's N2** [%] (``engine<i>_n2``, FGTurbine without a propeller). FGTurbine's
  thrust depends on N2 alone (``idle + mil N2norm^2``, ``N2norm = (N2 - IdleN2) / (MaxN2 -
  IdleN2)``; N1 is display only). *Its column:* for the evaluation the engine's own throttle
  command is set to the one whose steady N2 is the state, so JSBSim's zero-dt ``Trim()``
  computes the thrust of that N2 (``Trim()`` and ``Run()`` share ``thrust(N2norm)``).
  *Its row:* ``dN2/dt = (N2_ss(throttle) - N2) / tau``, with ``N2_ss`` from two runs of
  FGPropulsion's steady-state solve (``IdleN2`` and ``MaxN2 - IdleN2`` as the engine has
  them). FGTurbine does not lag N2, it moves it at a limited rate (``Seek()``: ``delay /
  (1 + 3 (1 - n)^3 + (1 - sigma))`` %/s up, three times that down, ``delay = 90 / (BPR + 3)``),
  whose small-signal lag is zero; the rate ``R`` is measured in one JSBSim step from the
  trim, and ``tau = dN2 / (2 R)`` for the throttle step :data:`REFERENCE_THROTTLE_STEP` (5 %
  of travel, ``validate``'s): the first-order lag that misses the same thrust impulse as
  JSBSim's ramp (an N2 error area of ``dN2^2 / (2 R)`` either way).
- **a piston engine's propeller RPM** (``engine<i>_rpm``) **and manifold pressure** [Pa]
  (``engine<i>_map``, FGPiston driving a propeller). JSBSim cannot set either: the RPM is
  read-only, and FGPiston's ``TMAP`` does not move at dt = 0 (its lag multiplies by the
  step). :func:`place_pistons` puts them at their states through FGPropulsion's
  steady-state solve, with the engine's throttle and static friction (``friction-hp``,
  which only subtracts from its power) as knobs, then puts the knobs back; the zero-dt
  evaluation then gives the forces and FGPropeller's excess torque over Ixx, the RPM's
  rate. The manifold pressure's rate is ``(target - MAP) / lag``: its target at the
  controls' throttle and this RPM from the same solve, the lag measured in one JSBSim step
  (:func:`measure_map_lags`). A supercharged engine's ``map-pa`` is the boosted, clipped
  pressure, not ``TMAP``: it has the RPM state only, its manifold pressure at its steady
  value for the RPM.

The throttle's column of B then acts on the engine rows alone; the quasi-static thrust
column (xdot per N at the engines' steady state, the nine-state model's ``thrust`` input)
is kept in ``provenance["thrust_column"]`` and ``provenance["engines"]`` records the
turbines' measured dynamics. FGTurboProp (no power at dt = 0) and turbine-driven
propellers have no engine state yet: an aircraft with none of the kinds above gets a
one-line error naming what it has.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jsblin.errors import UsageError

__all__ = ["EngineState", "EngineDynamics", "REFERENCE_THROTTLE_STEP", "find_engine_states", "state_name",
           "is_engine_state", "engine_of_state", "mode_of_state", "unit_of_state", "measure_dynamics",
           "measure_map_lags", "place_pistons"]

REFERENCE_THROTTLE_STEP = 0.05
"""The throttle step (fraction of travel) whose thrust impulse the N2 lag matches: ``validate``'s."""

# Throttle offsets of the measurements: the steady-state slope is taken over 0.1 of travel
# (N2_ss is linear in the throttle), the rate over one step from 0.01 below the trim, which
# leaves N2 short of its target after the step (0.01 (MaxN2 - IdleN2) ~ 0.4 % against
# R dt ~ 0.06 % at 1/120 s) so that the step moves it at the full rate.
_SLOPE_DTHROTTLE = 0.1
_RATE_DTHROTTLE = 0.01


@dataclass(frozen=True)
class EngineState:
    """One engine state of the linear model.

    Attributes
    ----------
    engine : int
        JSBSim's engine index.
    name : str
        The state's name (``"engine0_n2"``).
    unit : str
        ``"%"`` (N2 in percent of its maximum, JSBSim's unit) or ``"rpm"``.
    mode : str
        The name of the root it adds (``"engine_0_spool"``, ``"engine_0_propeller"``).
    value_property : str
        Where JSBSim holds it in flight.
    knob_property : str
        What jsblin writes to place it for an evaluation: the engine's throttle command (N2:
        the command whose steady N2 it is) or FGPiston's static friction (RPM: the friction
        at which FGPropulsion's steady-state solve ends at that RPM).
    quantity : str
        ``"n2"`` (a turbine's N2) or ``"rpm"`` (a piston engine's propeller RPM).
    """

    engine: int
    name: str
    unit: str
    mode: str
    value_property: str
    knob_property: str
    quantity: str = "n2"


@dataclass(frozen=True)
class EngineDynamics:
    """One turbine's N2 dynamics at a trim, measured with JSBSim (see the module docstring).

    Attributes
    ----------
    engine : int
    idle_n2_pct, n2_span_pct : float
        ``N2_ss = idle_n2_pct + n2_span_pct * throttle`` from FGPropulsion's steady-state solve.
    rate_pct_s : float
        The spool-up rate N2 moved at in one JSBSim step from the trim, %/s.
    tau_s : float
        The lag of the linear model, ``REFERENCE_THROTTLE_STEP * n2_span_pct / (2 rate)``, s.
    """

    engine: int
    idle_n2_pct: float
    n2_span_pct: float
    rate_pct_s: float
    tau_s: float

    def steady_n2_pct(self, throttle_norm: float) -> float:
        """JSBSim's steady N2 for an engine throttle command, %."""
        return self.idle_n2_pct + self.n2_span_pct * throttle_norm

    def throttle_of_n2(self, n2_pct: float) -> float:
        """The throttle command whose steady N2 is ``n2_pct`` (what FGTurbine's thrust reads)."""
        return (n2_pct - self.idle_n2_pct) / self.n2_span_pct

    def n2_rate_pct_s(self, n2_pct: float, throttle_norm: float) -> float:
        """``dN2/dt`` of the linear model, %/s."""
        return (self.steady_n2_pct(throttle_norm) - n2_pct) / self.tau_s

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dict(self.__dict__)


_QUANTITIES = {"n2": ("%", "spool"), "rpm": ("rpm", "propeller"), "map": ("Pa", "manifold")}


def state_name(engine: int, quantity: str = "n2") -> str:
    """The state's name for JSBSim engine ``engine``: ``engine<i>_n2`` or ``engine<i>_rpm``."""
    return f"engine{int(engine)}_{quantity}"


def _split(name: str) -> tuple[int, str] | None:
    text = str(name)
    head, _, quantity = text.rpartition("_")
    if quantity in _QUANTITIES and head.startswith("engine") and head[6:].isdigit():
        return int(head[6:]), quantity
    return None


def is_engine_state(name: str) -> bool:
    """Whether ``name`` is an engine state's name (``engine<i>_n2``, ``engine<i>_rpm``)."""
    return _split(name) is not None


def engine_of_state(name: str) -> int:
    """The engine index of an engine state's name."""
    parts = _split(name)
    if parts is None:
        raise UsageError(f"{name!r} is not an engine state (engine<i>_n2 or engine<i>_rpm)")
    return parts[0]


def mode_of_state(name: str) -> str:
    """The name of the root an engine state adds: ``engine_<i>_spool`` or ``engine_<i>_propeller``."""
    engine = engine_of_state(name)
    return f"engine_{engine}_{_QUANTITIES[_split(name)[1]][1]}"


def unit_of_state(name: str) -> str:
    """An engine state's unit: ``%`` (N2) or ``rpm``."""
    engine_of_state(name)
    return _QUANTITIES[_split(name)[1]][0]


def find_engine_states(session) -> tuple[EngineState, ...]:
    """The engine states of the session's aircraft, in engine order: a turbine's N2 (FGTurbine
    without a propeller: it ties ``n2`` and not ``ielu_intervent``, FGTurboProp's), a piston
    engine's propeller RPM and, unless supercharged, manifold pressure (FGPiston, which alone
    ties ``friction-hp``). Other engines (turboprops, turbine-driven propellers, engines
    without a per-engine throttle command) get none (see the module docstring).

    Raises
    ------
    UsageError
        The aircraft has no such engine (the message says which engine models it has).
    """
    out = []
    kinds = []
    boosted = _boosted_engines(session)
    for i in range(session.n_engines):
        base = f"propulsion/engine[{i}]/"
        has_prop = session.has_property(base + "propeller-rpm")
        turboprop = session.has_property(base + "ielu_intervent")
        turbine = session.has_property(base + "n2") and not turboprop
        # FGPiston alone ties friction-hp (its StaticFriction_HP), the knob that places the RPM.
        piston = session.has_property(base + "friction-hp")
        throttle = f"fcs/throttle-cmd-norm[{i}]"
        if not session.has_property(throttle):
            kinds.append("engine without a throttle command")
        elif turbine and not has_prop:
            out.append(EngineState(engine=i, name=state_name(i, "n2"), unit="%", mode=f"engine_{i}_spool",
                                   value_property=base + "n2", knob_property=throttle))
        elif piston and has_prop:
            out.append(EngineState(engine=i, name=state_name(i, "rpm"), unit="rpm", mode=f"engine_{i}_propeller",
                                   value_property=base + "propeller-rpm", knob_property=base + "friction-hp",
                                   quantity="rpm"))
            if i in boosted:
                # map-pa is the boosted (and clipped) pressure, not the lagged TMAP: the
                # manifold pressure stays at its steady value for the RPM (quasi-static).
                continue
            out.append(EngineState(engine=i, name=state_name(i, "map"), unit="Pa", mode=f"engine_{i}_manifold",
                                   value_property=base + "map-pa", knob_property=throttle, quantity="map"))
        else:
            kinds.append("turboprop" if turboprop else "turbine-driven propeller" if has_prop else "engine without N2")
    if not out:
        have = ", ".join(sorted(set(kinds))) or "no engines"
        raise UsageError(f"--with engines: {session.config.name} has no engine whose states jsblin models "
                         f"(FGTurbine's N2, FGPiston's propeller RPM and manifold pressure; it has: {have})",
                         parameter="with_states")
    return tuple(out)


def measure_dynamics(session, x: np.ndarray, u: np.ndarray) -> tuple[EngineDynamics, ...]:
    """Each engine state's dynamics at the trim ``(x, u)``, measured with JSBSim.

    The steady-state constants come from the session's own FGPropulsion steady-state solve
    (:meth:`Session.engine_steady_values` at two throttles); the spool rate from one step
    of a flight of a copy loaded at the session's step (:meth:`Session.at_step`), so this
    session's models are not moved.
    """
    turbine = [j for j, e in enumerate(session.engine_states) if e.quantity == "n2"]
    if not turbine:
        return ()
    turbines = [session.engine_states[j] for j in turbine]
    k = session.throttle_index
    if k is None:
        raise UsageError(f"--with engines: {session.config.name} has no throttle control", parameter="with_states")
    control = session.controls[k]
    thr0 = float(u[k])
    lower = thr0 - _SLOPE_DTHROTTLE * control.range
    if lower < control.min:
        lower = thr0 + _SLOPE_DTHROTTLE * control.range
    u_lo = np.array(u, dtype=float)
    u_lo[k] = lower
    steady0 = session.engine_steady_values(x, u)
    steady1 = session.engine_steady_values(x, u_lo)
    n2_0 = [steady0[j] for j in turbine]
    n2_1 = [steady1[j] for j in turbine]
    cmd0, cmd1 = thr0 / control.per_property, lower / control.per_property
    copy = session.at_step(session.dt_s)
    u_flight = np.tile(np.asarray(u, dtype=float), (2, 1))
    u_flight[0, k] = thr0 - _RATE_DTHROTTLE * control.range
    props = tuple(e.value_property for e in turbines)
    _, n2 = copy.simulate_recording(x, u_flight, props)
    out = []
    for j, e in enumerate(turbines):
        span = (n2_0[j] - n2_1[j]) / (cmd0 - cmd1)
        rate = (n2[1, j] - n2[0, j]) / session.dt_s
        if not (math.isfinite(span) and span > 0.0 and math.isfinite(rate) and rate > 0.0):
            raise UsageError(f"--with engines: engine {e.engine}'s N2 does not respond to the throttle at the trim "
                             f"(steady N2 {n2_0[j]:.4g} % and {n2_1[j]:.4g} % at throttle {cmd0:.4g} and {cmd1:.4g}; "
                             f"spool rate {rate:.4g} %/s)", parameter="with_states")
        tau = REFERENCE_THROTTLE_STEP * span / (2.0 * rate)
        out.append(EngineDynamics(engine=e.engine, idle_n2_pct=float(n2_0[j] - span * cmd0), n2_span_pct=float(span),
                                  rate_pct_s=float(rate), tau_s=float(tau)))
    return tuple(out)


def _boosted_engines(session) -> set[int]:
    """Indices of the engines whose file declares supercharger speeds (``<numboostspeeds>`` > 0):
    their ``map-pa`` is the boosted pressure, not FGPiston's lagged ``TMAP``."""
    import xml.etree.ElementTree as ET

    xml = session.runtime.root / "aircraft" / session.runtime.model / f"{session.runtime.model}.xml"
    try:
        top = ET.parse(xml).getroot()
    except (OSError, ET.ParseError):
        return set()
    dirs = [xml.parent / "Engines", session.runtime.root / "engine", xml.parent]
    out = set()
    for i, engine in enumerate(top.iter("engine")):
        name = engine.get("file")
        if not name:
            continue
        path = next((d / n for d in dirs for n in (name + ".xml", name) if (d / n).is_file()), None)
        try:
            text = ET.parse(path).getroot().findtext("numboostspeeds") if path is not None else None
        except (OSError, ET.ParseError):
            text = None
        try:
            if text is not None and float(text) > 0:
                out.add(i)
        except ValueError:
            pass
    return out


# Placing a piston engine (place_pistons): FGPropulsion's steady-state solve is repeated until
# the RPM and manifold pressure move less than _STEADY_TOL relative (at most _STEADY_MAX
# solves); the knobs are searched until both are within _PLACE_TOL of their states (at most
# _PLACE_MAX solves per search). The first secant slope of the friction is a guess the method
# replaces; the Jacobian of the two-knob search starts from differences of these sizes.
_STEADY_TOL = 1e-12
_STEADY_MAX = 8
_PLACE_TOL = 1e-10
_PLACE_MAX = 12
_SLOPE0_RPM_PER_HP = 5.0
_DTHROTTLE = 1e-3
_DFRICTION_HP = 0.5


def _pistons(session) -> tuple[list, list]:
    states = session.engine_states
    return ([e for e in states if e.quantity == "rpm"], [e for e in states if e.quantity == "map"])


def _solve(session, rpm_states, map_states, throttles, frictions) -> tuple[list[float], list[float]]:
    """Each piston engine's (RPM, manifold pressure) at FGPropulsion's steady state with these
    throttle commands and static frictions, at the state and controls written."""
    for e, t in zip(map_states, throttles):
        session.set_property(e.knob_property, t)
    for e, f in zip(rpm_states, frictions):
        session.set_property(e.knob_property, f)
    fdm = session.fdm
    fdm.run_ic()  # the engines' inputs (throttle positions, air data) of this state
    prop = fdm.get_propulsion()
    last = None
    for _ in range(_STEADY_MAX):
        prop.get_steady_state()
        now = [session.get_property(e.value_property) for e in rpm_states + map_states]
        if last is not None and all(abs(a - b) <= _STEADY_TOL * (1.0 + abs(a)) for a, b in zip(now, last)):
            break
        last = now
    n = len(rpm_states)
    return now[:n], now[n:]


def _close(values, targets) -> bool:
    return all(abs(a - b) <= _PLACE_TOL * max(abs(b), 1.0) for a, b in zip(values, targets))


def place_pistons(session, rpms: list[float], maps: list[float] | None) -> list[float]:
    """Put each piston engine's propeller RPM and manifold pressure at their states for a
    zero-dt evaluation, the aircraft's state and controls just written; the manifold
    pressures' targets at these controls and RPMs (what FGPiston's lag moves them towards).

    JSBSim cannot set a propeller's RPM, and FGPiston's manifold pressure ``TMAP`` does not
    move at dt = 0 (its lag multiplies by the step) and cannot be written. FGPropulsion's
    steady-state solve puts both at the equilibrium of the engine's throttle and of its static
    friction (``friction-hp``, which only subtracts from the engine's power). So:

    1. with the controls' throttle, the friction at which the steady RPM is the state (the
       secant method; each engine's steady state depends on its own knobs alone): the
       manifold pressure is then its target at this throttle and RPM;
    2. throttle and friction together (Newton's method, Jacobian from differences, Broyden
       updates) until RPM and manifold pressure are both at their states.

    The knobs are put back after (the zero-dt evaluation that follows computes the engine's
    power with its own friction, at this RPM and manifold pressure; the throttle acts at
    dt = 0 only on the manifold pressure's target).
    """
    rpm_states, map_states = _pistons(session)
    f0 = list(session.piston_friction0)
    t0 = [session.get_property(e.knob_property) for e in map_states]
    # The knobs' Jacobians of the last placement (they barely change about a trim): a warm start.
    cache = session.piston_jacobians
    try:
        frictions = list(f0)
        r, m = _solve(session, rpm_states, map_states, t0, frictions)
        previous = None
        for _ in range(_PLACE_MAX):
            if _close(r, rpms):
                break
            new = []
            for j, (f, rv, target) in enumerate(zip(frictions, r, rpms)):
                if previous is None or previous[0][j] == f or previous[1][j] == rv:
                    # more friction, fewer rpm: the last placement's slope, or a guess
                    engine = rpm_states[j].engine
                    slope = cache[engine][0, 1] if engine in cache else -_SLOPE0_RPM_PER_HP
                else:
                    slope = (rv - previous[1][j]) / (f - previous[0][j])
                new.append(f - (rv - target) / slope)
            previous = (frictions, r)
            frictions = new
            r, m = _solve(session, rpm_states, map_states, t0, frictions)
        targets = list(m)
        if maps is None or not map_states or (_close(r, rpms) and _close(m, maps)):
            return targets
        # 2: both knobs of each engine with a manifold-pressure state, a 2x2 Newton step each;
        # the others keep the friction found above (each engine's steady state is its own).
        pos = [next(j for j, e in enumerate(rpm_states) if e.engine == me.engine) for me in map_states]

        def solve(z: list) -> tuple[list[float], list[float]]:
            f = list(frictions)
            for p, zj in zip(pos, z):
                f[p] = float(zj[1])
            return _solve(session, rpm_states, map_states, [float(zj[0]) for zj in z], f)

        def residual(r: list[float], m: list[float]) -> list:
            return [np.array([r[p] - rpms[p], m[k] - maps[k]]) for k, p in enumerate(pos)]

        z = [np.array([t, frictions[p]]) for t, p in zip(t0, pos)]
        F = residual(r, m)
        if all(me.engine in cache for me in map_states):
            J = [cache[me.engine].copy() for me in map_states]
        else:
            r_t, m_t = solve([zj + [_DTHROTTLE, 0.0] for zj in z])
            r_f, m_f = solve([zj + [0.0, _DFRICTION_HP] for zj in z])
            J = [np.array([[(r_t[p] - r[p]) / _DTHROTTLE, (r_f[p] - r[p]) / _DFRICTION_HP],
                           [(m_t[k] - m[k]) / _DTHROTTLE, (m_f[k] - m[k]) / _DFRICTION_HP]])
                 for k, p in enumerate(pos)]
        for _ in range(_PLACE_MAX):
            step = [-np.linalg.solve(Jk, Fk) for Jk, Fk in zip(J, F)]
            z_new = [zk + sk for zk, sk in zip(z, step)]
            r, m = solve(z_new)
            F_new = residual(r, m)
            for k in range(len(z)):
                dz, dF = step[k], F_new[k] - F[k]
                if float(dz @ dz) > 0.0:
                    J[k] = J[k] + np.outer(dF - J[k] @ dz, dz) / float(dz @ dz)
            z, F = z_new, F_new
            if _close(r, rpms) and _close(m, maps):
                break
        for me, Jk in zip(map_states, J):
            cache[me.engine] = Jk
        return targets
    finally:
        for e, t in zip(map_states, t0):
            session.set_property(e.knob_property, t)
        for e, f in zip(rpm_states, f0):
            session.set_property(e.knob_property, f)


def measure_map_lags(session, x: np.ndarray, u: np.ndarray) -> dict[int, float]:
    """FGPiston's manifold-pressure lag (s) of each piston engine with a state, measured with
    JSBSim at the trim ``(x, u)`` (engine states not finite: at their steady state).

    One step of a flight of a copy (:meth:`Session.at_step`) after a throttle step of 0.02 of
    travel moves the manifold pressure by ``(target - MAP) dt / lag``; the target (at the new
    throttle and the trim's RPM) comes from :func:`place_pistons` in this session.
    """
    rpm_states, map_states = _pistons(session)
    if not map_states:
        return {}
    k = session.throttle_index
    control = session.controls[k]
    u1 = np.array(u, dtype=float)
    u1[k] = u[k] + 0.02 * control.range if u[k] + 0.02 * control.range <= control.max else u[k] - 0.02 * control.range
    session.xdot(x, u)
    rpm0 = [session.get_property(e.value_property) for e in rpm_states]
    session.set_controls(u1)
    session.xdot(x, u1)  # the state and controls written (the steady RPM moves: placed back next)
    targets = place_pistons(session, rpm0, None)
    copy = session.at_step(session.dt_s)
    _, flown = copy.simulate_recording(x, np.vstack([u, u1]), tuple(e.value_property for e in map_states))
    out = {}
    for j, e in enumerate(map_states):
        moved = flown[1, j] - flown[0, j]
        lag = session.dt_s * (targets[j] - flown[0, j]) / moved if moved != 0.0 else math.nan
        if not (math.isfinite(lag) and lag > 0.0):
            raise UsageError(f"--with engines: engine {e.engine}'s manifold pressure does not follow the throttle in "
                             f"flight (it moved {moved:.4g} Pa in one step towards {targets[j]:.6g} Pa)",
                             parameter="with_states")
        out[e.engine] = float(lag)
    session.xdot(x, u)
    return out
