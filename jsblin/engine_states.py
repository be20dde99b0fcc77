"""The engines' own states (``--with engines``): each turbine's N2, with the throttle as input.

In a zero-dt evaluation JSBSim's engines sit at the steady state of their throttle
(FGTurbine's ``Trim()`` phase computes the thrust straight from the throttle), so the
nine-state model's thrust follows a throttle change at once. In flight FGTurbine moves N2
towards ``IdleN2 + throttle (MaxN2 - IdleN2)`` and the thrust follows N2
(``idle + mil N2norm^2``, ``N2norm = (N2 - IdleN2) / (MaxN2 - IdleN2)``). ``--with engines``
makes each turbine's N2 [%] a state, named ``engine<i>_n2``:

- **Its column** (how the aircraft responds to N2 at fixed throttle) comes from the same
  zero-dt evaluations as the rest of A: the engine's own throttle command is set, for that
  evaluation, to the one whose steady N2 is the state (``N2norm``), so JSBSim's own
  ``Trim()`` computes the thrust of that N2 (it is the only path from N2 to the forces in
  FGTurbine: ``Trim()`` and ``Run()`` share ``thrust(N2norm)``).
- **Its row** is ``dN2/dt = (N2_ss(throttle) - N2) / tau``. ``N2_ss`` is JSBSim's: two
  runs of FGPropulsion's steady-state solve at the trim throttle and 0.1 below give
  ``IdleN2`` and ``MaxN2 - IdleN2`` as the engine has them. FGTurbine does not lag N2, it
  moves it at a limited rate (``Seek()``: ``delay / (1 + 3 (1 - n)^3 + (1 - sigma))`` %/s
  up, three times that down, ``delay = 90 / (BPR + 3)``), whose small-signal lag is zero.
  The rate ``R`` is measured in one JSBSim step from the trim (the throttle 0.01 below it,
  then back), and ``tau = dN2 / (2 R)`` for the reference throttle step of
  :data:`REFERENCE_THROTTLE_STEP` (5 % of travel, ``validate``'s): the first-order lag that
  misses the same thrust impulse as JSBSim's ramp of ``dN2 / R`` s (an area of
  ``dN2^2 / (2 R)`` under the N2 error either way). ``provenance["engines"]`` records
  ``R``, ``tau`` and the steady-state constants.
- **The throttle's column** of B is then the N2 rows' ``(MaxN2 - IdleN2) / tau`` alone;
  the quasi-static thrust column (xdot per N of thrust at the engines' steady state, the
  nine-state model's ``thrust`` input) stays in ``provenance["thrust_column"]``.

FGTurbine's N1 does not enter its thrust (only N2 does), so it is not a state. Propellers
are not modelled here: JSBSim exposes no way to set a propeller's RPM (``propeller-rpm``
is read-only) and FGPiston's manifold pressure ``TMAP`` stays frozen at dt = 0 (its lag
multiplies by the time step) and cannot be written, so their states cannot be placed
for an evaluation; an aircraft with no turbine gets a one-line error saying so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jsblin.errors import UsageError

__all__ = ["EngineState", "EngineDynamics", "REFERENCE_THROTTLE_STEP", "turbine_engines", "state_name",
           "is_engine_state", "engine_of_state", "mode_of_state", "unit_of_state", "measure_dynamics"]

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


_QUANTITIES = {"n2": ("%", "spool"), "rpm": ("rpm", "propeller")}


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


def turbine_engines(session) -> tuple[EngineState, ...]:
    """The engine states of the session's aircraft: one per FGTurbine without a propeller.

    FGTurbine alone ties ``n2`` and not ``ielu_intervent`` (FGTurboProp's); an engine that
    drives a propeller has the propeller's RPM as its state instead, which jsblin cannot
    place (see the module docstring).

    Raises
    ------
    UsageError
        The aircraft has no such engine (the message says which engine models it has).
    """
    out = []
    kinds = []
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
        else:
            kinds.append("turboprop" if turboprop else "turbine-driven propeller" if has_prop else "engine without N2")
    if not out:
        have = ", ".join(sorted(set(kinds))) or "no engines"
        raise UsageError(f"--with engines: {session.config.name} has no turbine (FGTurbine) whose N2 jsblin can make "
                         f"a state (it has: {have}); propeller RPM and piston manifold pressure cannot be set for "
                         f"an evaluation in JSBSim 1.3, so they are not states yet", parameter="with_states")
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
