"""How far to trust a linear model: small inputs flown in JSBSim and in the model, and a verdict.

:func:`validate` flies, from the trim point, one small input per control axis in JSBSim
and in the linear model (:func:`jsblin.response.run_response`), measures the project's
normalized RMS mismatch (:func:`jsblin.response.mismatch`: RMS of linear minus nonlinear
over the run, divided by the largest nonlinear excursion from JSBSim's own unforced
run) on the states that axis is about, and says per axis and overall whether the model
follows, and why not when it does not.

The inputs are sized as a flight-test engineer sizes them for parameter
identification: small enough that the aircraft stays in its linear range, large
enough that the response stands well above what JSBSim does unprovoked (the unforced
drift, the integration error of its step), and shaped to the mode the axis excites.

- **Elevator**: a doublet of 1.5 % of the elevator's travel (0.52 deg on the 737's
  +-17.2 deg; the 737's 0.5 deg doublet follows within 0.7 %), judged on q and theta.
- **Aileron**: a doublet of 2.5 % of the travel (1.0 deg on the 737), on p and phi.
- **Rudder**: a doublet of 2.5 % of the travel, on r and phi.
  Lateral surfaces get the larger share because roll and yaw damping are weaker
  per unit of travel than pitch stiffness, and their responses are smaller.
  A doublet that would cross the surface's neutral is cut to 90 % of the trim's distance
  from it (if that keeps a third of the amplitude): JSBSim models often change slope at
  neutral (22 wheel models have an asymmetric elevator travel, 39 a drag with
  abs(elevator)), a kink a flight-test engineer keeps the input off. A doublet near the
  end of the travel is cut to 90 % of the room left, and not flown with less than a third.
- **Throttle**: a step of 5 % of full throttle (down when the trim has no room above),
  judged on u and theta within 5 %, not 2 %: the 9-state model has no engine state
  (a zero-dt evaluation gives the steady thrust of the throttle), while JSBSim's
  turbines and pistons spool over a second or more, so a thrust step cannot follow
  as closely as a surface input does.

A doublet of half-width T puts most of its energy at omega = 2.33 / T (the maximum of
``sin^2(omega T / 2) / omega``), so T = 2.33 / omega of the mode the axis excites: the
short period for the elevator, the roll mode's |lambda| for the aileron, the Dutch roll
for the rudder, held between 0.3 and 2.5 s (1 s when the mode is not found). Every input
begins at 1 s, so the figure shows the steady start it is measured against; the runs
last 15 s.

When an axis does not follow, the reasons are looked for in this order (each by a function
of :mod:`jsblin.diagnosis`) and all that apply are given:

- ``not linearizable at this point: kink exactly at the trim in ...``: the linear
  model's per-column record (``model.provenance["columns"][name]["kink_at_trim"]``,
  written by the kink-aware Jacobian) says the left and right derivatives differ at
  the trim in the axis's control or in a state of its own motion (u, w, q, theta for
  the elevator and throttle; v, p, r, phi, psi for aileron and rudder), and, where the
  record has both slopes, in a row of that motion (the 737's abs(beta) drag kinks the v
  column in u_dot, w_dot and q_dot only, which the lateral axes do not see); the verdict is
  then ``"not linearizable"``.
- ``not linearizable at this point: kink exactly at the trim in the v column, in u_dot ...``:
  a column of the axis's own motion is kinked at the trim only in rows outside it (the f15's
  drag with abs(beta): u_dot's slope in v is +0.82 on one side, -0.82 on the other), and the
  mismatch shrinks with the amplitude (the half-amplitude run below): the input moves that
  row at first order in its size whichever way it goes, and it comes back at second order.
  The verdict is ``"not linearizable"``.
- ``not linearizable at this point: kink near the trim in ...``: a column whose base
  stencil was not smooth (the record's ``rough_left_slopes``/``rough_right_slopes``
  differ in a row of the axis's motion other than u_dot) has its kink located from four
  evaluations; when the slope changes there by 10 % or more and JSBSim's flight moves the
  state (or the control) past it, the verdict is ``"not linearizable"``: the linear range
  is narrower than the input (the DHC6's dihedral, a V in beta 0.03 deg from the trim; the
  J3Cub's Cm breakpoint 0.04 deg of alpha above it; the c172r's aileron neutral).
- ``not linearizable at this point: hysteresis in ...``: an actuator of the axis (by
  its name or output) has a ``<hysteresis_width>``: inside it the surface holds what the
  command did before, which no derivative at the trim describes (the c172x's elevator
  actuator has 0.05 rad). The verdict is ``"not linearizable"``.
- ``not linearizable at this point: the kinematic ... is rate-limited ...``: a ``<kinematic>``
  or an ``<actuator>`` with a ``<rate_limit>`` of the axis (by name or output) is read from the
  runtime copy's files, the doublet flown again reading its command and output, and the share
  of the command's excursion its output misses is over the axis's bound (the zero-dt
  evaluations move it at once). A kinematic whose output property another component also
  writes is named with it: FGKinemat starts each step from that property, so it moves at most
  its rate times the step from the other's value (the f16's rudder: 5 per s, 0.0417 a step,
  under its 0.05 doublet). The verdict is ``"not linearizable"``.
- ``not linearizable at this point: an unstable mode ...``: A has a root growing by more
  than e over the run, and after the input JSBSim's attitude (theta or phi) moves more than
  0.25 rad from its unforced run (gravity's sin(phi) is 1 % off linear there): the flight
  grows out of the linear range, as the XB-70's lateral divergence (+0.725 1/s) rolls it over
  at 5000 ft, 172 kt. The mismatch is measured again up to that moment; when it is within
  the bound there the verdict is ``"not linearizable"``, otherwise the divergence is named
  and the axis fails.
- An unstable mode of the axis's own motion that grows more than e after the input (and
  stays in the linear range): whatever small difference the model has in that mode grows
  with it, so over the fixed run an unstable axis is judged on e^(lambda T) times the
  difference a stable one is. The axis is then judged, as a divergence is rated by its time
  to double amplitude, over the input and one doubling time after it, in which the mode has
  grown at most twofold; when it follows there it passes, with that window and the whole
  run's numbers in its plan's ``why`` (the XB-70's elevator at 5000 ft, 172 kt: +0.193 1/s,
  judged up to 7.9 s, q 0.27 %, 2.07 % over 15 s). It stays a real check: a model whose
  root is 50 % too fast is 41 % off by then.
- JSBSim's flight does not respond (the judged states move less than 1e-6 of what the
  linear model predicts: the control acts in the zero-dt evaluations, not in flight), or
  the linear model runs away (JSBSim moves less than 1 % of it).
- JSBSim's own step: the linear model stepped at the run's step as JSBSim integrates
  (:func:`jsblin.timestep.jsbsim_scheme_response`: rectangular Euler for the rates and the
  attitude, Adams-Bashforth 2 for the velocities) is compared with JSBSim; when it
  follows and the exact solution does not, the mismatch is JSBSim's integration
  error; the fastest mode is named when ``|lambda| h`` passes 0.1 (a step longer than a
  tenth of its time constant).
- The unforced flight drifts in a judged state by more than a tenth of the input's
  excursion. Then, after every axis is flown, the trim is evaluated once more: when its
  thrust is no longer the trim's (by 1 %), the engines do not hold the trim's steady state:
  JSBSim's steady-state solve left an engine state (the C130's propeller RPM: 50.9 kN at
  the trim, 0.2 kN after the flights) where the last flight put it.
- The amplitude test: the input flown again at half the amplitude. A mismatch that
  halves is JSBSim's nonlinearity at this amplitude; one that does not shrink means the
  model's slopes are not the local ones.
  When the half input follows, the axis's own states are scanned out to where the flight
  took them (:func:`_kink_in_the_flight`): a kink beyond the Jacobian's stencil that the
  full input crosses is placed and named (the c172x's abs(beta) drag, a V at beta = 0,
  0.30 m/s of v from its trim). A doublet is then flown again at 90 % of the share of its
  amplitude that reaches the kink (if that keeps a third of it), as a doublet is kept off a
  control's neutral; when that flight follows, the axis passes with the cut in its plan's
  ``why``.
- A state beyond the nine: when the mismatch does not shrink with the amplitude, the input is
  flown again reading JSBSim's accelerations, and the zero-dt evaluation is taken at the
  flown states and controls (:func:`jsblin.diagnosis.beyond_the_states`). The model is the local slope of
  that evaluation; their difference (less the unforced flight's, about which the mismatch is
  measured) is what the state and controls do not fix. When the
  model fed that difference follows, the failure is a state the 9-state model has not (the
  verdict stays ``"fail"``), named with the propellers' RPM (held at their steady value by
  the zero-dt evaluations) and the altitude and the share of the difference each explains:
  the Short_S23's rudder at 5000 ft, 98 kt (r 2.13 %): the outer propellers' inflow changes
  with r, their RPM trails its steady value by up to 1.1 rpm, r_dot differs by 2.3 % of its
  excursion, and fed that the model follows within 0.25 %.
- The other motion: the rows of the axis's own motion are flown again in the linear model,
  fed JSBSim's own flight of the other motion (:func:`_other_motion_fed`). When that
  follows, the mismatch comes through the other motion; when a column of the axis's motion
  is also kinked, at the trim or near it where the flight crosses, in the other motion's
  rows (the J3Cub's drag with abs(beta): v kinks u_dot, w_dot, q_dot, and the
  longitudinal motion it drives couples back into phi), the verdict is
  ``"not linearizable"``.
- The model's own error estimate passes 1 % in the axis's column of B.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np

from jsblin.diagnosis import (
    amplified,
    beyond_the_states,
    divergence,
    engine_history,
    over_bound,
    farthest,
    hysteresis_widths,
    judged_values,
    kink_in_the_flight,
    kinked_columns,
    kinks_in_the_other_motion,
    kinks_near_trim,
    kinks_outside,
    other_motion_fed,
    percent,
    rate_limit_hit,
    rate_limited_parts,
    worst_of,
)
from jsblin.errors import UsageError

__all__ = [
    "AXES",
    "DURATION_S",
    "MAX_DURATION_S",
    "check_duration",
    "VERDICTS",
    "AxisPlan",
    "AxisValidation",
    "Validation",
    "plan_inputs",
    "validate",
    "validation_excitations",
    "validation_session",
]

DURATION_S = 15.0
"""Length of every validation run, s."""

VERDICTS = ("pass", "fail", "not linearizable", "not flown")
"""Verdicts of an axis: ``not flown`` for a control the model lacks, that does nothing,
or that sits at the end of its travel."""


@dataclass(frozen=True)
class _AxisRule:
    control: str
    shape: str
    travel_fraction: float
    states: tuple[str, ...]
    bound: float
    mode: str | None


_RULES = (
    _AxisRule("elevator", "doublet", 0.015, ("q", "theta"), 0.02, "short_period"),
    _AxisRule("aileron", "doublet", 0.025, ("p", "phi"), 0.02, "roll"),
    _AxisRule("rudder", "doublet", 0.025, ("r", "phi"), 0.02, "dutch_roll"),
    _AxisRule("throttle", "step", 0.05, ("u", "theta"), 0.05, None),
)
AXES = tuple(r.control for r in _RULES)
"""The control axes validated, in order."""

_START_S = 1.0
_HALF_WIDTH_LIMITS_S = (0.3, 2.5)
_DEFAULT_HALF_WIDTH_S = 1.0
_DOUBLET_PEAK = 2.331  # omega T at the peak of a doublet's spectrum, |U| ~ sin^2(omega T/2)/omega
_DRIFT_SHARE = 0.1
# JSBSim "does not respond" when its excursion is under this share of the linear model's.
_STILL_SHARE = 0.01
# ... and does not move at all under this share (rounding, not motion).
_NOISE_SHARE = 1e-6
_NEUTRAL_SHARE = 0.9
_NEUTRAL_ZERO = 1e-9  # a trim this close to neutral (share of the amplitude) is at it
# A doublet cut (to stay off the neutral or the end of the travel) keeps at least this share
# of its planned amplitude, or it would sink into JSBSim's noise.
_MIN_AMPLITUDE_SHARE = 1.0 / 3.0
# A step resolves a mode when it is at most a tenth of its time constant: rectangular
# Euler's error on it is then about |lambda| h / 2 = 5 % of its motion per time constant.
_RESOLVED_LAMBDA_H = 0.1
# The rows of B whose error estimates bear on an axis: its own motion's states.
_LONGITUDINAL = ("u", "w", "q", "theta")
_LATERAL = ("v", "p", "r", "phi", "psi")
_ERROR_ESTIMATE_FLAG = 0.01
_TINY_ENTRY = 1e-3
# B column entries smaller than this share of the largest column's scaled effect count as
# no effect: a control the model carries (a generic rudder command) that moves nothing.
_NO_EFFECT_REL = 1e-9


@dataclass(frozen=True)
class AxisPlan:
    """The input flown on one axis.

    Attributes
    ----------
    axis : str
        The control (``"elevator"``, ``"aileron"``, ``"rudder"``, ``"throttle"``).
    spec : str
        The input in :data:`jsblin.response.INPUT_GRAMMAR` form, e.g.
        ``"elevator:doublet:0.5157:1.56@1"``.
    shape : str
        ``"doublet"`` or ``"step"``.
    amplitude : float
        Peak perturbation, in ``unit`` (signed: a throttle step may go down).
    unit : str
        The control's unit.
    duration_s : float or None
        Whole doublet length, s (None for a step).
    start_s : float
        When the input begins, s.
    states : tuple of str
        The states the axis is judged on.
    bound : float
        Pass bound on their normalized RMS mismatch (dimensionless).
    why : str
        How the amplitude and duration were chosen.
    skip : str
        Why the axis is not flown (empty when it is).
    """

    axis: str
    spec: str
    shape: str
    amplitude: float
    unit: str
    duration_s: float | None
    start_s: float
    states: tuple[str, ...]
    bound: float
    why: str
    skip: str = ""


@dataclass(frozen=True, eq=False)
class AxisValidation:
    """The outcome on one axis.

    Attributes
    ----------
    plan : AxisPlan
    mismatch : tuple of jsblin.response.Mismatch
        One per state of the model, in its order (empty when not flown).
    verdict : str
        One of :data:`VERDICTS`.
    reasons : tuple of str
        Why it failed (or why not flown); empty on a pass.
    worst_state : str
        The judged state with the largest normalized RMS ('' when not flown).
    worst_normalized_rms : float
        Its normalized RMS mismatch (NaN when not flown).
    jsbsim_scheme_normalized_rms : dict of str to float
        Judged states: the mismatch against JSBSim of the linear model stepped as JSBSim
        integrates, at the run's step (computed when the axis fails).
    half_amplitude_normalized_rms : dict of str to float
        Judged states: the mismatch at half the amplitude (computed when the axis fails
        for no reason found before).
    run : jsblin.response.ResponseRun or None
        The time histories (not in :meth:`to_dict`).
    """

    plan: AxisPlan
    mismatch: tuple[Any, ...]
    verdict: str
    reasons: tuple[str, ...]
    worst_state: str
    worst_normalized_rms: float
    jsbsim_scheme_normalized_rms: dict = field(default_factory=dict)
    half_amplitude_normalized_rms: dict = field(default_factory=dict)
    run: Any = field(default=None, repr=False)

    def normalized_rms(self, state: str) -> float:
        """The normalized RMS mismatch of ``state`` (NaN when not flown or still)."""
        for m in self.mismatch:
            if m.state == state:
                return m.normalized_rms
        return float("nan")

    def to_dict(self) -> dict:
        """JSON-ready: the plan, every state's mismatch, the verdict and its reasons."""
        p = self.plan
        return {
            "axis": p.axis, "input": p.spec, "shape": p.shape, "amplitude": _num(p.amplitude), "unit": p.unit,
            "duration_s": _num(p.duration_s), "start_s": p.start_s, "states": list(p.states),
            "bound": p.bound, "why": p.why, "verdict": self.verdict, "reasons": list(self.reasons),
            "worst_state": self.worst_state, "worst_normalized_rms": _num(self.worst_normalized_rms),
            "mismatch": [{"state": m.state, "unit": m.unit, "rms": _num(m.rms), "peak": _num(m.peak),
                          "excursion": _num(m.excursion), "normalized_rms": _num(m.normalized_rms),
                          "normalized_peak": _num(m.normalized_peak), "judged": m.state in p.states}
                         for m in self.mismatch],
            "jsbsim_scheme_normalized_rms": {k: _num(v) for k, v in self.jsbsim_scheme_normalized_rms.items()},
            "half_amplitude_normalized_rms": {k: _num(v) for k, v in self.half_amplitude_normalized_rms.items()},
        }


@dataclass(frozen=True, eq=False)
class Validation:
    """Linear against nonlinear on every control axis from one trim point.

    Attributes
    ----------
    aircraft : str
    condition : dict
        The model's condition (asked and achieved), JSON-ready.
    duration_s, dt_s : float
        Length and step of every run, s.
    states, state_units : tuple of str
        The model's states.
    axes : tuple of AxisValidation
        In :data:`AXES` order, for the controls the aircraft has.
    verdict : str
        ``"pass"`` when every flown axis passes; ``"not linearizable"`` when every axis
        that does not pass is not linearizable at the trim; ``"fail"`` otherwise.
    drift : dict of str to float
        Largest move of each state in JSBSim's unforced run from the trim, SI.
    fastest_mode_per_s : float
        Largest |eigenvalue| of A, 1/s (``|lambda| h`` against the step says whether
        JSBSim's step resolves it).
    step : jsblin.timestep.StepChoice or None
        The step flown and why: chosen by the rule of :mod:`jsblin.timestep`
        (:func:`validation_session`), or the session's own step checked against it, with
        JSBSim's integration error predicted on the linear model per axis and state.
    """

    aircraft: str
    condition: dict
    duration_s: float
    dt_s: float
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    axes: tuple[AxisValidation, ...]
    verdict: str
    drift: dict
    fastest_mode_per_s: float
    step: Any = None

    def axis(self, name: str) -> AxisValidation:
        """The result of axis ``name``; an axis not validated raises UnknownNameError."""
        from jsblin.errors import UnknownNameError

        for a in self.axes:
            if a.plan.axis == name:
                return a
        raise UnknownNameError(f"axis {name!r} was not validated; the axes are "
                               f"{', '.join(a.plan.axis for a in self.axes)}")

    def to_dict(self) -> dict:
        """The ``validation`` document (``validation.json``, and ``linear_model.json``'s key)."""
        from jsblin._json import jsonable

        return {
            "aircraft": self.aircraft, "condition": jsonable(self.condition), "duration_s": self.duration_s,
            "dt_s": self.dt_s, "metric": "normalized RMS: rms(linear - JSBSim) / max|JSBSim - JSBSim unforced|",
            "verdict": self.verdict, "states": list(self.states), "state_units": list(self.state_units),
            "drift": {k: _num(v) for k, v in self.drift.items()},
            "fastest_mode_per_s": _num(self.fastest_mode_per_s),
            "step": None if self.step is None else jsonable(self.step.to_dict()),
            "axes": [a.to_dict() for a in self.axes],
        }

    def csv(self) -> str:
        """One row per axis and state: the mismatch, whether judged, the bound and verdict."""
        lines = ["axis,input,state,unit,excursion,rms,peak,normalized_rms,normalized_peak,judged,bound,verdict"]
        for a in self.axes:
            for m in a.mismatch:
                judged = m.state in a.plan.states
                vals = [m.excursion, m.rms, m.peak, m.normalized_rms, m.normalized_peak]
                lines.append(",".join([a.plan.axis, a.plan.spec, m.state, m.unit]
                                      + [f"{v:.6g}" for v in vals]
                                      + [str(judged).lower(), f"{a.plan.bound:g}" if judged else "", a.verdict]))
        return "\n".join(lines) + "\n"

    def __str__(self) -> str:
        from jsblin._text import render_blocks

        return render_blocks(self._blocks(), separator="\n")

    def _repr_html_(self) -> str:
        from jsblin._text import render_blocks

        return render_blocks(self._blocks(), html_output=True, separator="\n")

    def _blocks(self) -> list:
        """The validation table and its lines (:func:`jsblin._text.render_blocks`)."""
        head = ["axis", "input"] + list(self.states) + ["bound", "verdict"]
        rows = []
        for a in self.axes:
            if not a.mismatch:
                rows.append([a.plan.axis, "-"] + ["-"] * len(self.states) + ["-", a.verdict])
                continue
            cells = []
            for m in a.mismatch:
                text = percent(m.normalized_rms)
                cells.append(f"[{text}]" if m.state in a.plan.states else text)
            rows.append([a.plan.axis, _describe(a.plan)] + cells + [f"{100 * a.plan.bound:g} %", a.verdict])
        out = [f"validation of the linear model of {self.aircraft} against JSBSim: normalized RMS mismatch over "
               f"{self.duration_s:g} s at {1.0 / self.dt_s:.4g} Hz, about JSBSim's run without input "
               f"([judged] states)",
               ("", head, rows, "ll" + "r" * len(self.states) + "rl")]
        if self.step is not None:
            out.append(f"  {'warning: ' if not self.step.ok else ''}{self.step.message}")
        for a in self.axes:
            for r in a.reasons:
                out.append(f"  {a.plan.axis}: {r}")
        out.append(f"verdict: {self.verdict}" + (" (JSBSim's step at the cap: its own integration error is not "
                                                 "well below the bound)" if self.step is not None
                                                 and self.step.capped else ""))
        return out


def _num(x: Any) -> Any:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _describe(plan: AxisPlan) -> str:
    text = f"{plan.shape} {plan.amplitude:+.3g} {plan.unit}"
    if plan.duration_s is not None:
        text += f" {plan.duration_s:.3g} s"
    return text


# ---------------------------------------------------------------- planning


def _mode_omega(table: Any, name: str | None) -> float | None:
    """The mode's frequency, 1/s: omega_n of a pair, sqrt(l1 l2) of a split pair, |l| of one root."""
    if name is None or table is None:
        return None
    mode = table.get(name)
    if mode is None:
        return None
    mags = [abs(complex(x)) for x in mode.eigenvalues]
    if not mags or not all(math.isfinite(v) and v > 0.0 for v in mags):
        return None
    return float(math.sqrt(mags[0] * mags[1])) if len(mags) == 2 else float(mags[0])


def plan_inputs(controls: Sequence[Any], u0: Sequence[float], model: Any,
                mode_table: Any = None) -> tuple[AxisPlan, ...]:
    """The input of every axis the aircraft has (see the module docstring for the sizes).

    Parameters
    ----------
    controls : sequence of jsblin.aircraft.Control
        The session's controls (``name``, ``unit``, ``min``, ``max``).
    u0 : sequence of float
        Trim controls, control units.
    model : LinearModel
        For the inputs' effect (a control whose B column is zero is not flown).
    mode_table : jsblin.modes.ModeTable, optional
        The model's modes, for the doublet widths (computed when omitted).

    Returns
    -------
    tuple of AxisPlan
        In :data:`AXES` order, for the controls present.
    """
    if mode_table is None:
        from jsblin.modes import modes

        try:
            mode_table = modes(model)
        except Exception:  # an unnameable set of roots only costs the mode-matched widths
            mode_table = None
    by_name = {c.name: (i, c) for i, c in enumerate(controls)}
    imap = (getattr(model, "provenance", None) or {}).get("input_map", {}) or {}
    control_to_input = {v.get("control", k): k for k, v in imap.items()}
    plans = []
    for rule in _RULES:
        if rule.control not in by_name:
            continue
        i, c = by_name[rule.control]
        lo, hi, trim_value = float(c.min), float(c.max), float(u0[i])
        travel = hi - lo
        amp = rule.travel_fraction * travel
        base = dict(axis=rule.control, shape=rule.shape, unit=str(c.unit), start_s=_START_S,
                    states=rule.states, bound=rule.bound)
        inp = control_to_input.get(rule.control, rule.control)
        col = list(model.inputs).index(inp) if inp in model.inputs else None
        if col is None or not np.any(np.abs(np.asarray(model.B)[:, col]) > 0.0):
            plans.append(AxisPlan(spec="", amplitude=0.0, duration_s=None, why="",
                                  skip=f"{rule.control} has no effect in the linear model (its column of B is zero)",
                                  **base))
            continue
        if rule.shape == "step":
            room_up, room_down = hi - trim_value, trim_value - lo
            if room_up >= amp:
                signed = amp
            elif room_down >= amp:
                signed = -amp
            else:
                plans.append(AxisPlan(spec="", amplitude=0.0, duration_s=None, why="",
                                      skip=f"{rule.control} at {trim_value:.4g} {c.unit} has less than "
                                           f"{100 * rule.travel_fraction:g} % of travel either way", **base))
                continue
            why = (f"{100 * rule.travel_fraction:g} % of full {rule.control}, "
                   f"{'up' if signed > 0 else 'down (no room above the trim)'}")
            spec = f"{rule.control}:step:{signed:.10g}@{_START_S:g}"
            plans.append(AxisPlan(spec=spec, amplitude=signed, duration_s=None, why=why, **base))
            continue
        room = min(hi - trim_value, trim_value - lo)
        why = f"{100 * rule.travel_fraction:g} % of the {travel:.4g} {c.unit} travel"
        # JSBSim models often change slope at a surface's neutral (an asymmetric travel, a
        # drag with abs(surface)): a doublet that needs not cross it stays short of it.
        if 0.0 < abs(trim_value) < amp and _NEUTRAL_SHARE * abs(trim_value) >= amp * _MIN_AMPLITUDE_SHARE:
            amp = _NEUTRAL_SHARE * abs(trim_value)
            why += (f", cut to 90 % of the trim's {abs(trim_value):.3g} {c.unit} from neutral, where models "
                    f"often change slope")
        if room < amp:
            if room < _MIN_AMPLITUDE_SHARE * amp:
                plans.append(AxisPlan(spec="", amplitude=0.0, duration_s=None, why="",
                                      skip=f"{rule.control} trims at {trim_value:.4g} {c.unit}, at the end of its "
                                           f"travel {lo:.4g}..{hi:.4g}: no room for a doublet", **base))
                continue
            amp = _NEUTRAL_SHARE * room
            why += f", cut to 90 % of the {room:.3g} {c.unit} left to the end of the travel"
        omega = _mode_omega(mode_table, rule.mode)
        if omega is None:
            half = _DEFAULT_HALF_WIDTH_S
            why += f"; {2 * half:g} s ({rule.mode.replace('_', ' ')} not found)"
        else:
            half = min(max(_DOUBLET_PEAK / omega, _HALF_WIDTH_LIMITS_S[0]), _HALF_WIDTH_LIMITS_S[1])
            why += (f"; half-width 2.33/omega of the {rule.mode.replace('_', ' ')} "
                    f"({omega:.3g} rad/s){', held to ' + format(half, 'g') + ' s' if half != _DOUBLET_PEAK / omega else ''}")
        duration = 2.0 * half
        spec = f"{rule.control}:doublet:{amp:.10g}:{duration:.10g}@{_START_S:g}"
        plans.append(AxisPlan(spec=spec, amplitude=amp, duration_s=duration, why=why, **base))
    return tuple(plans)


# ---------------------------------------------------------------- diagnosis



def _recut(session: Any, trim_point: Any, model: Any, plan: AxisPlan, spec: Any, share: float,
           duration_s: float, dt_s: float, unforced: Any, crossed: Sequence[tuple], worst: tuple):
    """The axis flown again at ``share`` of its amplitude, which keeps the flight on the trim's
    side of the kinks it crossed: an AxisValidation that passes (with the cut in its plan's
    ``why``), or None when it does not."""
    from jsblin.response import run_mismatch, run_response

    run = run_response(session, trim_point, model, [spec.scaled(share)], duration_s, dt_s, x_unforced=unforced)
    mm = run_mismatch(run)
    judged = judged_values(mm, plan.states)
    if over_bound(judged, plan.bound):
        return None
    amp = plan.amplitude * share
    head, _, tail = plan.spec.partition(":doublet:")
    spec_text = f"{head}:doublet:{amp:.10g}:{tail.split(':', 1)[1]}"
    kinks = "; ".join(f"{n} at {d:+.3g} {unit}" for n, d, _, unit in crossed)
    why = (f"{plan.why}; cut to {100 * share:.0f} % so that the flight stays on the trim's side of the kink in "
           f"{kinks} from the trim (the full doublet crossed it: {worst[0]} {percent(worst[1])})")
    s, v = worst_of(judged)
    return AxisValidation(plan=replace(plan, spec=spec_text, amplitude=amp, why=why), mismatch=mm, verdict="pass",
                          reasons=(), worst_state=s, worst_normalized_rms=v, run=run)



# ---------------------------------------------------------------- the step


def validation_excitations(controls: Sequence[Any], model: Any, plans: Sequence[AxisPlan]) -> tuple:
    """The planned inputs as :class:`jsblin.timestep.Excitation` s: what the step rule is applied to.

    Parameters
    ----------
    controls : sequence of jsblin.aircraft.Control
        The session's controls.
    model : LinearModel
    plans : sequence of AxisPlan
        From :func:`plan_inputs`; the axes not flown are left out.

    Returns
    -------
    tuple of jsblin.timestep.Excitation
        One per flown axis, judged on its states with its bound.
    """
    from jsblin.response import input_signal, parse_input_spec, thrust_per_control_unit, to_model_inputs
    from jsblin.timestep import Excitation

    newton = thrust_per_control_unit(model)
    out = []
    for plan in plans:
        if plan.skip:
            continue
        spec = parse_input_spec(plan.spec, controls, newton_per_unit=newton)
        out.append(Excitation(label=f"{plan.axis} {plan.shape}",
                              du_model=lambda t_s, spec=spec: to_model_inputs(model, controls,
                                                                              input_signal([spec], controls, t_s)),
                              states=plan.states, bound=plan.bound))
    return tuple(out)


def _step_choice(session: Any, trim_point: Any, model: Any, duration_s: float, dt_s: float | None) -> Any:
    from jsblin.timestep import choose_time_step

    plans = plan_inputs(session.controls, trim_point.u, model)
    return choose_time_step(model, dt_s, excitations=validation_excitations(session.controls, model, plans),
                            duration_s=duration_s)


MAX_DURATION_S = 600.0  # ten minutes: several phugoid periods; every run's samples are held in memory


def check_duration(duration_s: float) -> float:
    """``duration_s`` if a validation can last that long: more than twice the input's start and at
    most :data:`MAX_DURATION_S`, else a UsageError naming it (before any trim or flight)."""
    if isinstance(duration_s, bool) or not isinstance(duration_s, (int, float)):
        raise TypeError(f"duration_s must be a number of seconds, got {type(duration_s).__name__}")
    if not (2 * _START_S < duration_s <= MAX_DURATION_S and math.isfinite(duration_s)):
        raise UsageError(f"duration_s must be more than {2 * _START_S:g} s and at most {MAX_DURATION_S:g} s "
                         f"(the validation runs), got {duration_s:g} s", parameter="duration_s")
    return float(duration_s)


def validation_session(session: Any, trim_point: Any, model: Any, *, duration_s: float = DURATION_S,
                       strict: bool = False) -> tuple[Any, Any, Any]:
    """The session, trim and step to validate in: reloaded at the step the rule asks for.

    The rule (:func:`jsblin.timestep.choose_time_step`) is applied to the validation's own
    inputs with the linear model made at the session's step; when it asks for another
    step, the aircraft is loaded again at it (JSBSim's FCS keeps the step of loading) and
    trimmed again. The zero-dt trim does not depend on the step (it is the same to the
    last bit on the 737), so ``model`` stays valid.

    Parameters
    ----------
    session : jsblin.session.Session
        Loaded at JSBSim's default step (or any): it is not changed.
    trim_point : jsblin.trim.TrimPoint
    model : LinearModel
        Body axes, at ``trim_point``.
    duration_s : float
        Length of every run, s.
    strict : bool
        Passed to the new trim (:func:`jsblin.trim.trim`).

    Returns
    -------
    (session, trim_point, jsblin.timestep.StepChoice)
        The session to fly (``session`` itself when its step is the rule's).
    """
    check_duration(duration_s)
    step = _step_choice(session, trim_point, model, duration_s, None)
    if math.isclose(step.dt_s, session.dt_s, rel_tol=1e-12):
        return session, trim_point, step
    from jsblin.trim import trim

    reloaded = session.at_step(step.dt_s)
    return reloaded, trim(reloaded, strict=strict), step


# ---------------------------------------------------------------- validate


def validate(session: Any, trim_point: Any, model: Any, *, duration_s: float = DURATION_S,
             dt_s: float | None = None, axes: Sequence[str] | None = None,
             diagnose: bool = True, step: Any = None,
             progress: Callable[[int, int, str], None] | None = None) -> Validation:
    """Fly a small input on every control axis in JSBSim and in the model, and judge.

    Parameters
    ----------
    session : jsblin.session.Session
        The session the trim was made in (it runs JSBSim forward: a shared session is
        moved, as by :func:`jsblin.response.run_response`).
    trim_point : jsblin.trim.TrimPoint
    model : LinearModel
        Linearized at ``trim_point`` in body axes.
    duration_s : float
        Length of every run, s (default 15).
    dt_s : float, optional
        Step of the runs, s: the session's ``dt_s`` by default (the step its FCS was loaded
        for, JSBSim's 1/120 s unless the Session was built with another).
    axes : sequence of str, optional
        A subset of :data:`AXES` (default all the aircraft has).
    diagnose : bool
        Look for the reasons of a failure (the Euler comparison and the half-amplitude
        run, one more JSBSim run per failing axis).
    step : jsblin.timestep.StepChoice, optional
        How the step was chosen (:func:`validation_session`); by default the session's
        step is checked against the rule of :mod:`jsblin.timestep` and recorded as given.
    progress : callable, optional
        Called as ``progress(done_before, total, axis)`` before each axis is flown.

    Returns
    -------
    Validation
    """
    if dt_s is None:
        dt_s = float(getattr(session, "dt_s", 1.0 / 120.0))  # the step the session's FCS was loaded for
    from jsblin.response import mismatch, parse_input_spec, run_mismatch, run_response, to_model_inputs
    from jsblin.timestep import jsbsim_scheme_response

    if model.axes != "body":
        raise UsageError(f"validate needs the model in body axes, got {model.axes!r}")
    check_duration(duration_s)
    plans = plan_inputs(session.controls, trim_point.u, model)
    if axes is not None:
        unknown = [a for a in axes if a not in AXES]
        if unknown:
            raise UsageError(f"axes must be among {', '.join(AXES)}, got {', '.join(unknown)}")
        plans = tuple(p for p in plans if p.axis in axes)
    lam = np.linalg.eigvals(np.asarray(model.A, dtype=float))
    fastest = float(np.max(np.abs(lam))) if lam.size else 0.0
    if step is None or not math.isclose(step.dt_s, dt_s, rel_tol=1e-12):
        step = _step_choice(session, trim_point, model, duration_s, dt_s)
    newton = {}
    for inp, entry in ((model.provenance or {}).get("input_map", {}) or {}).items():
        j = list(model.inputs).index(inp) if inp in model.inputs else None
        if j is not None and model.input_units[j] == "N":
            newton[entry.get("control", inp)] = float(entry.get("per_control_unit", 0.0))
    unforced = None
    unforced_gap: dict = {}  # the unforced flight against the zero-dt evaluations, for beyond_the_states
    drifting_axes: list[int] = []  # the engines are checked once, after every axis is flown
    results = []
    for k, plan in enumerate(plans):
        if progress is not None:
            progress(k, len(plans), plan.axis)
        if plan.skip:
            results.append(AxisValidation(plan=plan, mismatch=(), verdict="not flown", reasons=(plan.skip,),
                                          worst_state="", worst_normalized_rms=float("nan")))
            continue
        spec = parse_input_spec(plan.spec, session.controls, newton_per_unit=newton)
        run = run_response(session, trim_point, model, [spec], duration_s, dt_s, x_unforced=unforced)
        unforced = run.x_reference
        mm = run_mismatch(run)
        judged = judged_values(mm, plan.states)
        worst = worst_of(judged)
        if not over_bound(judged, plan.bound):
            results.append(AxisValidation(plan=plan, mismatch=mm, verdict="pass", reasons=(), worst_state=worst[0],
                                          worst_normalized_rms=worst[1], run=run))
            continue
        reasons: list[str] = []
        verdict = "fail"
        over = ", ".join(f"{s} {percent(v)}" for s, v in judged.items() if not (v <= plan.bound))
        reasons.append(f"{over} over the {percent(plan.bound)} bound")
        axis_input = next((k for k, v in ((model.provenance or {}).get("input_map", {}) or {}).items()
                           if v.get("control") == plan.axis), plan.axis)
        group = _LONGITUDINAL if set(plan.states) <= set(_LONGITUDINAL) else _LATERAL
        kinks = kinked_columns(model, axis_input, group)
        if kinks:
            verdict = "not linearizable"
            reasons.append(f"not linearizable at this point: kink exactly at the trim in {', '.join(kinks)}")
        diverges = divergence(run, model, plan, group)
        if diverges is not None:
            reasons.append(diverges[0])
            if diverges[1]:
                verdict = "not linearizable"
        else:
            grows = amplified(run, model, plan, group)
            if grows:
                why, mm_window, until_s = grows
                worst_window = worst_of(judged_values(mm_window, plan.states))
                results.append(AxisValidation(plan=replace(plan, why=f"{plan.why}; {why}"), mismatch=mm_window,
                                              verdict="pass", reasons=(), worst_state=worst_window[0],
                                              worst_normalized_rms=worst_window[1], run=run))
                continue
        near = kinks_near_trim(session, trim_point, model, run, axis_input, plan.axis, group)
        if near:
            verdict = "not linearizable"
            reasons.append("not linearizable at this point: kink near the trim in " + "; ".join(
                f"{n} at {d:+.3g} {unit} from it, which the flight crosses ({n} moves {flown:.3g} {unit} that way)"
                for n, d, flown, unit in near))
        still = []
        for j, m in enumerate(mm):
            lin = float(np.max(np.abs(run.dx_linear[:, j])))
            if m.state in plan.states:
                still.append((m, lin))
        if still and all(m.excursion < _STILL_SHARE * lin for m, lin in still):
            m, lin = still[0]
            growth = float(np.max(lam.real)) if lam.size else 0.0
            if m.excursion < _NOISE_SHARE * lin:
                reasons.append(f"JSBSim's flight does not respond to the {plan.axis}: {m.state} moves "
                               f"{m.excursion:.2g} {m.unit} against the linear model's {lin:.2g} (the control "
                               f"acts in the zero-dt evaluations, not in flight)")
            else:
                reasons.append(f"the linear model runs away: {m.state} moves {lin:.2g} {m.unit} in it, {m.excursion:.2g} "
                               f"in JSBSim" + (f" (A has a root growing at {growth:.3g} 1/s that JSBSim's flight "
                                               f"does not show)" if growth * duration_s > 1.0 else ""))
        rate_hits = []
        parts = rate_limited_parts(session, plan.axis) if plan.shape == "doublet" else []
        if parts and hasattr(session, "simulate_recording"):
            rate_hits = rate_limit_hit(session, trim_point, run, parts, plan.bound)
        if rate_hits:
            verdict = "not linearizable"
            reasons.extend("not linearizable at this point: " + r for r in rate_hits)
        hysteresis = hysteresis_widths(session, plan.axis)
        if hysteresis:
            verdict = "not linearizable"
            reasons.append("not linearizable at this point: hysteresis in " + ", ".join(
                f"{name} (width {width:g})" for name, width in hysteresis))
        euler, half = {}, {}
        if diagnose:
            du_model = to_model_inputs(model, session.controls, run.du)
            x_scheme = run.x_reference + jsbsim_scheme_response(model, du_model, dt_s)
            euler = judged_values(mismatch(run.t_s, run.x_nonlinear, x_scheme, run.states, run.state_units,
                                     run.x_reference), plan.states)
            step_limited = not over_bound(euler, plan.bound)
            if step_limited:
                s, v = worst_of(euler)
                reasons.append(f"JSBSim's own {1.0 / dt_s:.4g} Hz step accounts for it: the linear model stepped at "
                               f"{dt_s:.4g} s as JSBSim integrates (rectangular Euler for rates and attitude, "
                               f"Adams-Bashforth 2 for velocities) follows within {percent(v)} on {s}; a smaller step "
                               f"resolves it")
            if fastest * dt_s > _RESOLVED_LAMBDA_H:
                reasons.append(f"the fastest mode ({-fastest:.3g} 1/s) is not resolved by the {1.0 / dt_s:.4g} Hz "
                               f"step (|lambda| h = {fastest * dt_s:.2f})")
            u_trim = float(np.asarray(trim_point.u, dtype=float)[session.control_index(plan.axis)])
            if plan.shape == "doublet" and abs(u_trim) < _NEUTRAL_ZERO * abs(plan.amplitude):
                reasons.append(f"the doublet is centred on the {plan.axis}'s neutral (trimmed at 0), where JSBSim "
                               f"models often change slope")
            elif plan.shape == "doublet" and abs(u_trim) < abs(plan.amplitude):
                reasons.append(f"the doublet crosses the {plan.axis}'s neutral (trim {u_trim:.3g} {plan.unit}, "
                               f"+-{abs(plan.amplitude):.3g}), where JSBSim models often change slope")
            drift = np.max(np.abs(run.x_reference - run.x_reference[0]), axis=0)
            drifting = False
            for j, m in enumerate(mm):
                if m.state in plan.states and m.excursion > 0.0 and drift[j] > _DRIFT_SHARE * m.excursion:
                    drifting = True
                    reasons.append(f"the unforced flight drifts: {m.state} moves {drift[j]:.3g} {m.unit} in "
                                   f"{duration_s:g} s with no input, {100 * drift[j] / m.excursion:.0f} % of the "
                                   f"input's excursion")
            if drifting:
                drifting_axes.append(len(results))
            outside = False
            if not step_limited and not kinks and not near and not hysteresis and not (diverges and diverges[1]):
                half_run = run_response(session, trim_point, model, [spec.scaled(0.5)], duration_s, dt_s,
                                        x_unforced=unforced)
                half = judged_values(run_mismatch(half_run), plan.states)
                s, v_full = worst
                v_half = half.get(s, float("nan"))
                if math.isfinite(v_half) and math.isfinite(v_full) and v_full > 0.0:
                    ratio = v_half / v_full
                    if ratio < 0.7:
                        reasons.append(f"the mismatch shrinks with the amplitude ({s}: {percent(v_half)} at half the "
                                       f"input, {percent(v_full)} at the full one): JSBSim leaves its linear range "
                                       f"even at this amplitude")
                        for col, row, left, right in kinks_outside(model, group):
                            outside = True
                            verdict = "not linearizable"
                            reasons.append(f"not linearizable at this point: kink exactly at the trim in the {col} "
                                           f"column, in {row}_dot (slopes {left:+.3g} and {right:+.3g} on either side), "
                                           f"outside the {plan.axis}'s own motion: the input moves {row} at first "
                                           f"order in its size whichever way {col} goes, and {row} comes back into "
                                           f"the {plan.axis}'s motion at second order")
                    elif plan.shape == "step" and "engines" in getattr(session, "with_states", ()):
                        reasons.append(f"the mismatch does not shrink with the amplitude ({s}: {percent(v_half)} at half "
                                       f"the input, {percent(v_full)} at the full one): a thrust or engine slope that "
                                       f"is not the local one, or engine dynamics beyond the model's engine states")
                    elif plan.shape == "step":
                        reasons.append(f"the mismatch does not shrink with the amplitude ({s}: {percent(v_half)} at half "
                                       f"the input, {percent(v_full)} at the full one): the engine's own dynamics "
                                       f"(spool-up, propeller speed), which the 9-state model has not (--with engines "
                                       f"adds them), or a thrust slope that is not the local one")
                    else:
                        reasons.append(f"the mismatch does not shrink with the amplitude ({s}: {percent(v_half)} at half "
                                       f"the input, {percent(v_full)} at the full one): the model's slopes are not the "
                                       f"local ones at the trim")
                    if ratio >= 0.7:
                        beyond = beyond_the_states(session, trim_point, model, run, du_model, plan,
                                                    unforced_gap)
                        if beyond:
                            reasons.append(beyond)
            if not kinks and not near and not hysteresis and not step_limited and not outside:
                fed = other_motion_fed(model, run, du_model, group, plan.states)
                if not over_bound(fed, plan.bound):
                    s_fed, v_fed = worst_of(fed)
                    own = "longitudinal" if group is _LONGITUDINAL else "lateral"
                    other_motion = "lateral" if group is _LONGITUDINAL else "longitudinal"
                    other_mm = ", ".join(f"{m.state} {percent(m.normalized_rms)}" for m in mm
                                         if m.state not in group and math.isfinite(m.normalized_rms))
                    crossing = kinks_in_the_other_motion(session, trim_point, model, run, axis_input, plan.axis,
                                                          group)
                    if crossing:
                        verdict = "not linearizable"
                        reasons.append("not linearizable at this point: kink " + "; ".join(w for _, w in crossing)
                                       + f", in the {other_motion} motion the {plan.axis} drives ({other_mm}); "
                                       f"fed JSBSim's own {other_motion} motion, the {own} model follows within "
                                       f"{percent(v_fed)} on {s_fed}")
                    else:
                        reasons.append(f"the {own} model follows within {percent(v_fed)} on {s_fed} when fed JSBSim's "
                                       f"own {other_motion} motion: the mismatch comes through the {other_motion} "
                                       f"motion the {plan.axis} drives ({other_mm}), which the linear model misses")
            if axis_input in model.inputs:
                col = list(model.inputs).index(axis_input)
                B, E = np.asarray(model.B), np.asarray(model.B_error)
                units = list(model.state_units)
                # an entry a thousand times smaller than the largest of its unit in the column
                # (a cross-coupling at rounding level) has no error worth naming
                size = {u: max(abs(B[k, col]) for k in range(B.shape[0]) if units[k] == u) for u in set(units)}
                flagged = [(model.states[i], E[i, col] / abs(B[i, col])) for i in range(B.shape[0])
                           if model.states[i] in group and abs(B[i, col]) > _TINY_ENTRY * size[units[i]]
                           and E[i, col] > _ERROR_ESTIMATE_FLAG * abs(B[i, col])]
                if flagged:
                    reasons.append("the model's own error estimate passes 1 % in " + ", ".join(
                        f"B[{s}_dot, {axis_input}] ({100 * r:.1f} %)" for s, r in flagged))
            if half and not over_bound(half, plan.bound) and not kinks and not near and not outside:
                # the half input follows: look for what the full one crosses
                crossed = kink_in_the_flight(session, trim_point, model, run, group)
                for n, d, rows, unit in crossed:
                    s_half, v_half = worst_of(half)
                    reasons.append(f"the flight crosses a kink in {n} at {d:+.3g} {unit} from the trim (in "
                                   f"{', '.join(rows)}), beyond the Jacobian's stencil: the half input, which "
                                   f"goes half as far, follows within {percent(v_half)} on {s_half}")
                if crossed and plan.shape == "doublet":
                    # As a doublet is kept off a control's neutral, keep it on the trim's side of the
                    # state's kink: flown again at the share of the amplitude that stops short of it.
                    share = min(_NEUTRAL_SHARE * abs(d) / farthest(run, model, n) for n, d, _, _ in crossed)
                    if _MIN_AMPLITUDE_SHARE <= share < 1.0:
                        recut = _recut(session, trim_point, model, plan, spec, share, duration_s, dt_s, unforced,
                                       crossed, worst)
                        if recut is not None:
                            results.append(recut)
                            continue
        results.append(AxisValidation(plan=plan, mismatch=mm, verdict=verdict, reasons=tuple(reasons),
                                      worst_state=worst[0], worst_normalized_rms=worst[1],
                                      jsbsim_scheme_normalized_rms=euler, half_amplitude_normalized_rms=half, run=run))
    if drifting_axes:
        # After every flight: what they left in the engines is the evidence.
        departure = engine_history(session, trim_point)
        if departure:
            for i in drifting_axes:
                results[i] = replace(results[i], reasons=results[i].reasons + (departure,))
    flown = [r for r in results if r.verdict != "not flown"]
    if all(r.verdict == "pass" for r in flown):
        verdict = "pass"
    elif all(r.verdict in ("pass", "not linearizable") for r in flown):
        verdict = "not linearizable"
    else:
        verdict = "fail"
    if unforced is not None:
        drift_all = np.max(np.abs(unforced - unforced[0]), axis=0)
        drift = {s: float(v) for s, v in zip(model.states, drift_all)}
    else:
        drift = {}
    return Validation(aircraft=str(model.aircraft), condition=dict(model.condition or {}), duration_s=float(duration_s),
                      dt_s=float(dt_s), states=tuple(model.states), state_units=tuple(model.state_units),
                      axes=tuple(results), verdict=verdict, drift=drift, fastest_mode_per_s=fastest, step=step)
