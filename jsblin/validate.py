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

When an axis does not follow, the reasons are looked for in this order and all that
apply are given:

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
  flown states and controls (:func:`_beyond_the_states`). The model is the local slope of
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
from typing import Any, Sequence

import numpy as np

from jsblin.errors import UsageError

__all__ = [
    "AXES",
    "DURATION_S",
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
# The attitude's share of gravity goes with sin(phi), sin(theta): within 1 % of linear up to
# 0.245 rad. A flight whose attitude moves further from the unforced run has left the linear range.
_LINEAR_RANGE_RAD = 0.25
_ATTITUDE = ("theta", "phi")
# The engines hold the trim when the trim's thrust, evaluated again after the flights, stays
# within this share of what the trim found (the C130: 50.9 kN, then 0.2 kN).
_ENGINE_HOLD_SHARE = 0.01
# A kink near the trim explains a failure when the slope of a row changes there by at least
# this share of its size (the DHC6's dihedral V in beta: 200 %; the J3Cub's Cm breakpoint in
# alpha: 69 %; the c172r's aileron travel at neutral: 33 %).
_NEAR_KINK_CHANGE = 0.1
# An axis with an unstable mode of its own motion is judged until that mode has grown by this
# factor after the input: one doubling time, the measure a divergence is rated by.
_UNSTABLE_WINDOW_GROWTH = 2.0
# The rate rows of the state derivative: the kinematic ones are fixed by the state alone.
_RATES = ("u", "w", "q", "v", "p", "r")
# Spacing of the zero-dt evaluations along a flight (linearly interpolated between), s.
_HIDDEN_SAMPLE_S = 0.05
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
        from jsblin._text import format_table

        head = ["axis", "input"] + list(self.states) + ["bound", "verdict"]
        rows = []
        for a in self.axes:
            if not a.mismatch:
                rows.append([a.plan.axis, "-"] + ["-"] * len(self.states) + ["-", a.verdict])
                continue
            cells = []
            for m in a.mismatch:
                text = _pct(m.normalized_rms)
                cells.append(f"[{text}]" if m.state in a.plan.states else text)
            rows.append([a.plan.axis, _describe(a.plan)] + cells + [f"{100 * a.plan.bound:g} %", a.verdict])
        out = [f"validation of the linear model of {self.aircraft} against JSBSim: normalized RMS mismatch over "
               f"{self.duration_s:g} s at {1.0 / self.dt_s:.4g} Hz, about JSBSim's run without input "
               f"([judged] states)",
               format_table(head, rows, "ll" + "r" * len(self.states) + "rl")]
        if self.step is not None:
            out.append(f"  {'warning: ' if not self.step.ok else ''}{self.step.message}")
        for a in self.axes:
            for r in a.reasons:
                out.append(f"  {a.plan.axis}: {r}")
        out.append(f"verdict: {self.verdict}" + (" (JSBSim's step at the cap: its own integration error is not "
                                                 "well below the bound)" if self.step is not None
                                                 and self.step.capped else ""))
        return "\n".join(out)


def _num(x: Any) -> Any:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _pct(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{100.0 * x:.2f} %"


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


def _kinked_columns(model: Any, axis_input: str, group: Sequence[str]) -> list[str]:
    """Columns of the axis's own motion (``group``) and of its control recorded as kinked at the trim.

    When the record has the slopes on each side (``left_slopes``, ``right_slopes``, one per
    state row), the kink must also be in a row of that motion, by more than 1 % of the larger
    side and 1e-6 of the row's largest entry: the 737's drag with abs(beta) kinks u_dot, w_dot
    and q_dot in the v column, which the lateral axes' motion does not see to first order.
    """
    columns = (getattr(model, "provenance", None) or {}).get("columns")
    if not isinstance(columns, dict):
        return []
    names = [s for s in model.states if s in group] + [axis_input]
    rows = [i for i, s in enumerate(model.states) if s in group]
    row_max = np.max(np.abs(np.hstack([np.asarray(model.A), np.asarray(model.B)])), axis=1)
    out = []
    for n in names:
        rec = columns.get(n)
        if not (isinstance(rec, dict) and rec.get("kink_at_trim")):
            continue
        left, right = rec.get("left_slopes"), rec.get("right_slopes")
        if left is None or right is None or len(left) != len(model.states):
            out.append(n)
            continue
        if any(abs(right[i] - left[i]) > max(0.01 * max(abs(left[i]), abs(right[i])), 1e-6 * row_max[i])
               for i in rows):
            out.append(n)
    return out


def _divergence(run: Any, model: Any, plan: AxisPlan, group: Sequence[str]) -> tuple[str, bool] | None:
    """An unstable mode that carries JSBSim's flight out of the linear range after the input.

    When A has a root growing by more than e over the run and JSBSim's attitude (theta or phi)
    moves more than 0.25 rad from its unforced run after the input has ended, no linear model
    can follow the rest of the run: the motion grows until the nonlinear terms (gravity's
    sin(phi), the tables' ends) stop it, while the linear one grows on. The mismatch is then
    measured again up to the moment the range is left: within the bound, the model is the
    local one and the point is not linearizable over the run.

    Returns
    -------
    tuple or None
        ``(reason, follows)``: the text, and whether the model follows until the range is
        left; None when no unstable mode carries the flight out.
    """
    from jsblin.response import mismatch

    A = np.asarray(model.A, dtype=float)
    lam, vec = np.linalg.eig(A)
    duration_s = float(run.t_s[-1] - run.t_s[0])
    growing = [i for i in range(lam.size) if lam[i].real * duration_s > 1.0]
    if not growing:
        return None
    rows = [i for i, st in enumerate(model.states) if st in group]
    # The root of the axis's own motion (its eigenvector largest in a state of the group), or the fastest.
    own = [i for i in growing if int(np.argmax(np.abs(vec[:, i]))) in rows]
    root = max(own or growing, key=lambda i: lam[i].real)
    att = [j for j, st in enumerate(run.states) if st in _ATTITUDE]
    if not att:
        return None
    dev = np.abs(np.asarray(run.x_nonlinear)[:, att] - np.asarray(run.x_reference)[:, att])
    input_end_s = plan.start_s + (plan.duration_s or 0.0)
    out = np.flatnonzero(np.any(dev > _LINEAR_RANGE_RAD, axis=1) & (np.asarray(run.t_s) > input_end_s))
    if out.size == 0 or np.any(dev[: out[0]] > _LINEAR_RANGE_RAD):
        return None
    k = int(out[0])
    j = int(np.argmax(dev[k]))
    name = run.states[att[j]]
    t_out = float(run.t_s[k])
    mm = mismatch(run.t_s[:k], run.x_nonlinear[:k], run.x_linear[:k], run.states, run.state_units,
                  run.x_reference[:k])
    judged = _judged(mm, plan.states)
    follows = bool(judged) and not _fails(judged, plan.bound)
    growth = float(lam[root].real)
    within = ", ".join(f"{st} {_pct(v)}" for st, v in judged.items())
    text = (f"an unstable mode (A's root {growth:+.3g} 1/s, doubling in {math.log(2.0) / growth:.3g} s) carries "
            f"JSBSim's flight out of the linear range: {name} passes {_LINEAR_RANGE_RAD:g} rad from the unforced "
            f"run at {t_out:.3g} s and reaches {float(np.max(dev[:, j])):.3g} rad; until then the model "
            f"{'follows' if follows else 'misses'} ({within})")
    return ("not linearizable at this point: " + text if follows else text), follows


def _amplified(run: Any, model: Any, plan: AxisPlan, group: Sequence[str]) -> tuple[str, tuple, float] | None:
    """The axis judged over the window in which an unstable mode of its own motion has at most doubled.

    When A has a root of the axis's own motion growing by more than e between the end of the
    input and the end of the run, whatever small difference the model and JSBSim have in that
    mode grows with it: over a fixed run an unstable axis is judged on e^(lambda T) times the
    difference a stable one is. A flight-test engineer judges it, as a divergence is rated
    (its time to double amplitude), over the time in which the mode has grown by at most a
    factor 2 after the input: the input and one doubling time after it. A wrong model still
    misses there (a root 50 % too fast puts the linear run 2^0.5 - 1 = 41 % off by then).

    Returns
    -------
    tuple or None
        ``(why, mismatch over the window, end of the window s)`` when the model follows in the
        window; None when no such root, or when the model misses already by then.
    """
    from jsblin.response import mismatch

    lam, vec = np.linalg.eig(np.asarray(model.A, dtype=float))
    t = np.asarray(run.t_s)
    input_end_s = plan.start_s + (plan.duration_s or 0.0)
    rows = [i for i, st in enumerate(model.states) if st in group]
    own = [i for i in range(lam.size) if lam[i].real * (t[-1] - input_end_s) > 1.0
           and int(np.argmax(np.abs(vec[:, i]))) in rows]
    if not own:
        return None
    growth = float(max(lam[i].real for i in own))
    until_s = input_end_s + math.log(_UNSTABLE_WINDOW_GROWTH) / growth
    k = int(np.searchsorted(t, until_s, side="right"))
    if k >= t.size or k < 2:
        return None
    mm = mismatch(t[:k], run.x_nonlinear[:k], run.x_linear[:k], run.states, run.state_units, run.x_reference[:k])
    judged = _judged(mm, plan.states)
    if not judged or _fails(judged, plan.bound):
        return None
    whole = _judged(mismatch(t, run.x_nonlinear, run.x_linear, run.states, run.state_units, run.x_reference),
                    plan.states)
    why = (f"judged up to {until_s:.3g} s, one doubling time after the input: an unstable mode of the "
           f"{plan.axis}'s motion (A's root {growth:+.3g} 1/s, doubling in {math.log(2.0) / growth:.3g} s) grows "
           f"{math.exp(growth * (t[-1] - input_end_s)):.3g} times over the {t[-1] - t[0]:g} s run, and any "
           f"difference with it ({', '.join(f'{st} {_pct(v)}' for st, v in whole.items())} over the whole run)")
    return why, tuple(mm), float(t[k - 1])


def _kinks_outside(model: Any, group: Sequence[str]) -> list[tuple[str, str, float, float]]:
    """Columns of the axis's own motion (``group``) kinked at the trim only in rows outside it.

    :func:`_kinked_columns` leaves these out: to first order the axis's motion does not see
    them. But a V at the trim (a drag with abs(beta)) moves its row at first order in the
    input's size whichever way the input goes, which no slope does, and that motion comes
    back into the axis's own at second order, so the mismatch shrinks with the amplitude.

    Returns
    -------
    list of (column, row, left slope, right slope)
        The row whose slopes differ most (relative to the row's largest entry), per column.
    """
    columns = (getattr(model, "provenance", None) or {}).get("columns")
    if not isinstance(columns, dict):
        return []
    row_max = np.max(np.abs(np.hstack([np.asarray(model.A), np.asarray(model.B)])), axis=1)
    out = []
    for col in (st for st in model.states if st in group):
        rec = columns.get(col)
        if not (isinstance(rec, dict) and rec.get("kink_at_trim")):
            continue
        left, right = rec.get("left_slopes"), rec.get("right_slopes")
        if left is None or right is None or len(left) != len(model.states):
            continue
        differ = [i for i in range(len(model.states))
                  if abs(right[i] - left[i]) > max(0.01 * max(abs(left[i]), abs(right[i])), 1e-6 * row_max[i])]
        if not differ or any(model.states[i] in group for i in differ):
            continue
        i = max(differ, key=lambda i: abs(right[i] - left[i]) / max(row_max[i], 1e-300))
        out.append((col, model.states[i], float(left[i]), float(right[i])))
    return out


def _rate_limited_parts(session: Any, axis: str) -> list[dict]:
    """The model's rate-limited FCS parts of ``axis`` (by name or output), from the runtime copy's XML.

    A ``<kinematic>`` moves its output toward its input at the rates of its traverse
    (position change over time between settings) once trim status is off; an
    ``<actuator>`` with a numeric ``<rate_limit>`` at that rate. In the zero-dt evaluations
    of the Jacobian both follow their input at once.

    Returns
    -------
    list of dict
        ``name`` (the component's own property, which holds its output), ``input`` (the
        property it reads), ``sign`` (-1 for an input written ``-property``), ``rate`` (the
        slowest rate, the output's units per s) and ``kind``.
    """
    import xml.etree.ElementTree as ET
    from pathlib import Path

    from jsblin.carryover import component_property

    runtime = getattr(session, "runtime", None)
    if runtime is None:
        return []
    folder = Path(runtime.root) / "aircraft" / runtime.model
    found = []
    tops = []
    for xml in sorted(folder.rglob("*.xml")) if folder.is_dir() else ():
        try:
            tops.append(ET.parse(xml).getroot())
        except (ET.ParseError, OSError):
            continue
    writers: dict[str, list[str]] = {}
    for top in tops:
        for comp in top.iter():
            out_text = (comp.findtext("output") or "").strip() if comp.get("name") else ""
            if out_text:
                writers.setdefault(out_text, []).append(comp.get("name", ""))
    for top in tops:
        for comp in [*top.iter("kinematic"), *top.iter("actuator")]:
            name = comp.get("name", "")
            label = f"{name} {comp.findtext('output') or ''}".lower()
            text = (comp.findtext("input") or "").strip()
            if axis not in label or not text or not name:
                continue
            rate = math.inf
            if comp.tag == "kinematic":
                settings = [(float(st.findtext("position") or "nan"), float(st.findtext("time") or "nan"))
                            for st in comp.iter("setting")]
                for (p0, _), (p1, t1) in zip(settings, settings[1:]):
                    if t1 > 0.0:
                        rate = min(rate, abs(p1 - p0) / t1)
            else:
                try:
                    rate = float((comp.findtext("rate_limit") or "").strip())
                except ValueError:
                    continue
            if not (0.0 < rate < math.inf):
                continue
            prop = component_property(name)
            output = (comp.findtext("output") or "").strip()
            # FGKinemat starts each step from the value in its output property: another
            # component writing it moves that start every step.
            others = [w for w in writers.get(output, []) if w != name] if comp.tag == "kinematic" else []
            found.append({"name": prop, "input": text.lstrip("-"), "sign": -1.0 if text.startswith("-") else 1.0,
                          "rate": rate, "kind": comp.tag, "output": output, "also_written_by": others})
    return found


def _rate_limit_hit(session: Any, trim_point: Any, run: Any, parts: list[dict],
                    bound: float) -> list[str]:
    """The rate-limited parts whose output trails its command in the axis's flight by more than ``bound``.

    The input is flown again, reading each part's command and output at every sample. A
    part trails when its output differs from its command after a step; the share of the
    command's own excursion from the trim that it misses (sum |command - output| over sum
    |command - trim command|) is about the share of the input the flight loses, so a share
    above the axis's bound explains a mismatch above it.
    """
    props = []
    for part in parts:
        if not (session.has_property(part["name"]) and session.has_property(part["input"])):
            continue
        props.append(part)
    if not props:
        return []
    u = np.asarray(trim_point.u, dtype=float) + np.asarray(run.du, dtype=float)
    _, values = session.simulate_recording(np.asarray(trim_point.x, dtype=float), u,
                                           tuple(p for part in props for p in (part["input"], part["name"])))
    out = []
    for k, part in enumerate(props):
        command, output = part["sign"] * values[:, 2 * k], values[:, 2 * k + 1]
        gap = np.abs(command - output)
        excursion = float(np.sum(np.abs(command - command[0])))
        share = float(np.sum(gap)) / excursion if excursion > 0.0 else 0.0
        if share > bound:
            trailing = int(np.count_nonzero(gap > 1e-9 * (1.0 + np.max(np.abs(command)))))
            dt_s = float(run.t_s[1] - run.t_s[0])
            text = (f"the {part['kind']} {part['name']} is rate-limited at {part['rate']:.3g} per s and the "
                    f"input hits it: its output trails its command in {trailing} samples ({trailing * dt_s:.3g} "
                    f"s), by up to {float(np.max(gap)):.3g}, {_pct(share)} of the command's excursion (the zero-dt "
                    f"evaluations move it at once)")
            if part["also_written_by"]:
                text += (f"; its output {part['output']} is also written by {', '.join(part['also_written_by'])}, so "
                         f"every step starts from that value and moves at most {part['rate'] * dt_s:.3g} (rate times "
                         f"the {dt_s:.4g} s step)")
            out.append(text)
    return out


def _kinks_near_trim(session: Any, trim_point: Any, model: Any, run: Any, axis_input: str, axis: str,
                     group: Sequence[str], row_states: Sequence[str] | None = None
                     ) -> list[tuple[str, float, float, str]]:
    """Columns with a kink near (not at) the trim that the flight of the axis crosses.

    The kink-aware Jacobian records, for a column whose base stencil was not smooth, the
    slopes on each side of the last stencil that was not (``rough_left_slopes``,
    ``rough_right_slopes``) and the distance within which it is not smooth
    (``kink_within``). A column is a candidate when those slopes differ by more than 1 % of
    the larger side and 1e-6 of the row's largest entry in a row of the axis's own motion
    other than u_dot (the 737's drag breakpoint in w kinks u_dot, which its elevator
    doublet does not feel). The kink is then located by :func:`_locate_kink` from four
    evaluations, and counts when the slope changes there by at least
    :data:`_NEAR_KINK_CHANGE` of its size and JSBSim's flight moves that state (or the
    control) past it.

    ``row_states`` replaces the rows looked at (the other motion's, for
    :func:`_kinks_in_the_other_motion`).

    Returns (name, distance of the kink from the trim, signed, flown excursion on that
    side, unit) per column that counts.
    """
    columns = (getattr(model, "provenance", None) or {}).get("columns")
    if not isinstance(columns, dict):
        return []
    if row_states is None:
        row_states = [s for s in group if s != "u"]
    rows = [i for i, s in enumerate(model.states) if s in row_states]
    row_max = np.max(np.abs(np.hstack([np.asarray(model.A), np.asarray(model.B)])), axis=1)
    names = [s for s in model.states if s in group] + [axis_input]
    out = []
    for n in names:
        rec = columns.get(n)
        if not isinstance(rec, dict) or rec.get("kink_at_trim") or not rec.get("kink_within"):
            continue
        left, right = rec.get("rough_left_slopes"), rec.get("rough_right_slopes")
        if left is None or right is None or len(left) != len(model.states):
            continue
        kinked = [i for i in rows if abs(right[i] - left[i]) > max(0.01 * max(abs(left[i]), abs(right[i])),
                                                                    1e-6 * row_max[i])]
        if not kinked:
            continue
        if n in model.states:
            j = list(model.states).index(n)
            moved = run.x_nonlinear[:, j] - run.x_nonlinear[0, j]
            unit, slope = model.state_units[j], np.asarray(model.A)[:, j]
        elif n == axis and axis in run.controls:
            # the control's own column, in its unit (the throttle's is per newton: not here)
            k = list(run.controls).index(axis)
            moved = run.du[:, k]
            unit, slope = run.control_units[k], np.asarray(model.B)[:, list(model.inputs).index(n)]
        else:
            continue
        where = _locate_kink(session, trim_point, n, slope, float(rec["kink_within"]), kinked)
        if where is None:
            continue
        where, change = where
        if change < _NEAR_KINK_CHANGE:
            continue
        flown = float(np.max(np.sign(where) * moved))
        if flown > abs(where):
            out.append((n, where, flown, unit))
    return out


def _acceleration_gap(session: Any, x0: np.ndarray, u: np.ndarray, t: np.ndarray, rows: Sequence[int]) -> dict:
    """JSBSim's flight of the control history ``u`` against the zero-dt evaluations along it.

    Returns ``picks`` (the samples evaluated, every :data:`_HIDDEN_SAMPLE_S`), ``flown`` (the
    flight's derivative rows ``rows`` at every sample), ``gap`` (flown minus zero-dt at the
    picks), ``rpm_lag`` (flown RPM minus the zero-dt's steady RPM at the picks) and ``alt_m``
    (the flight's altitude at the picks).
    """
    flown_x, flown_xdot, rpm, alt_m = session.simulate_derivatives(x0, u)
    every = max(1, int(round(_HIDDEN_SAMPLE_S / float(t[1] - t[0]))))
    picks = sorted(set(range(0, t.size, every)) | {t.size - 1})
    zero_dt = np.empty((len(picks), len(rows)))
    steady_rpm = np.empty((len(picks), rpm.shape[1]))
    for n, k in enumerate(picks):
        zero_dt[n] = np.asarray(session.xdot(flown_x[k], u[k]), dtype=float)[list(rows)]
        if rpm.shape[1]:
            steady_rpm[n] = session.propeller_rpms()
    flown = np.asarray(flown_xdot, dtype=float)[:, list(rows)]
    return {"picks": picks, "flown": flown, "gap": flown[picks] - zero_dt, "rpm_lag": rpm[picks] - steady_rpm,
            "alt_m": np.asarray(alt_m, dtype=float)[picks]}


def _beyond_the_states(session: Any, trim_point: Any, model: Any, run: Any, du_model: np.ndarray,
                       plan: AxisPlan, unforced: dict | None = None) -> str | None:
    """A state of JSBSim's flight the nine states do not hold, named from the flight's own accelerations.

    The input is flown again (``session.simulate_derivatives``), reading JSBSim's state
    derivative (its u, w, q, v, p, r rows), the propellers' RPM and the altitude at every
    sample; the zero-dt evaluation (``session.xdot``) is taken at the flown states and
    controls every 0.05 s. The linear model is the local slope of that evaluation, so what
    it cannot describe is their difference: the share of the accelerations that the state
    and controls do not fix (an RPM that the zero-dt evaluations hold at its steady value and
    that trails it in flight, the altitude the evaluations hold at the trim's, a lag in the
    FCS). The same is done for the unforced flight, about which the mismatch is measured, and
    its difference taken off: d(t). The linear model is flown again with d added to its state
    derivative (zero-order hold, as the input); when it then follows within the bound, the
    failure is that state, a limitation of the 9-state model, and the RPM and altitude moves
    are given with the share of d's worst judged row their deviation explains (least
    squares, R^2).

    ``unforced`` caches the unforced flight's record between the axes (filled on first use).

    Returns
    -------
    str or None
        The reason, or None when the session cannot record or the fed model still misses.
    """
    from types import SimpleNamespace

    from jsblin.response import mismatch, simulate_linear

    if not hasattr(session, "simulate_derivatives"):
        return None
    states = list(model.states)
    rows = [states.index(st) for st in _RATES if st in states]
    x0, u0 = np.asarray(trim_point.x, dtype=float), np.asarray(trim_point.u, dtype=float)
    t = np.asarray(run.t_s)
    try:
        forced = _acceleration_gap(session, x0, u0 + np.asarray(run.du, dtype=float), t, rows)
        if unforced is None:
            unforced = {}
        if unforced.get("t_size") != t.size:
            unforced.clear()
            unforced.update(_acceleration_gap(session, x0, np.tile(u0, (t.size, 1)), t, rows), t_size=t.size)
    finally:
        session.xdot(x0, u0)
    picks = forced["picks"]
    flown = forced["flown"]
    d_picks = forced["gap"] - unforced["gap"]
    d = np.column_stack([np.interp(t, t[picks], d_picks[:, c]) for c in range(len(rows))])
    B = np.asarray(model.B, dtype=float)
    feed = np.zeros((B.shape[0], len(rows)))
    for c, i in enumerate(rows):
        feed[i, c] = 1.0
    fed_model = SimpleNamespace(A=model.A, B=np.hstack([B, feed]), x0=model.x0, xdot0=None)
    dx = simulate_linear(fed_model, np.hstack([du_model, d]), float(t[1] - t[0]), drift=False) \
        - np.asarray(model.x0, dtype=float)
    x_fed = run.x_reference + dx
    fed = _judged(mismatch(t, run.x_nonlinear, x_fed, run.states, run.state_units, run.x_reference), plan.states)
    if not fed or _fails(fed, plan.bound):
        return None
    # the judged rate whose difference is the largest share of its flown excursion
    share = []
    for c, i in enumerate(rows):
        if states[i] not in plan.states:
            continue
        excursion = float(np.max(np.abs(flown[:, c] - unforced["flown"][:, c])))
        if excursion > 0.0:
            share.append((float(np.max(np.abs(d[:, c]))) / excursion, c))
    if not share:
        return None
    worst_share, c = max(share)
    name = states[rows[c]]
    s_fed, v_fed = _worst(fed)
    text = (f"a state the 9-state model has not shapes the flight: along it JSBSim's {name}_dot differs from the "
            f"zero-dt evaluation at the same state and controls by up to {float(np.max(np.abs(d[:, c]))):.3g} "
            f"more than in the unforced flight ({_pct(worst_share)} of its excursion); fed that difference, the "
            f"linear model follows within {_pct(v_fed)} on {s_fed}")
    found = []
    target = d_picks[:, c]
    lag = forced["rpm_lag"] - unforced["rpm_lag"]
    if lag.size and float(np.max(np.abs(lag))) > 0.0:
        found.append(f"the propellers' RPM, held at its steady value by the zero-dt evaluations, trails it "
                     f"in the flight by up to {float(np.max(np.abs(lag))):.3g} rpm (a fit of the difference on "
                     f"it: R^2 {_r_squared(lag, target):.3f})")
    climb = (forced["alt_m"] - unforced["alt_m"])[:, None]
    if float(np.max(np.abs(climb))) > 0.0:
        found.append(f"the altitude, held at the trim's, moves {float(np.max(np.abs(climb))):.3g} m "
                     f"(R^2 {_r_squared(climb, target):.3f})")
    if found:
        text += ": " + "; ".join(found)
    return text + "; a limitation of the 9-state model (issue 14 adds such states)"


def _r_squared(columns: np.ndarray, target: np.ndarray) -> float:
    """R^2 of the least-squares fit of ``target`` on ``columns`` and a constant (0 for a constant target)."""
    fit = np.column_stack([np.asarray(columns, dtype=float), np.ones(target.size)])
    coef, *_ = np.linalg.lstsq(fit, target, rcond=None)
    total = float(np.sum((target - np.mean(target)) ** 2))
    return max(0.0, 1.0 - float(np.sum((target - fit @ coef) ** 2)) / total) if total > 0.0 else 0.0


def _other_motion_fed(model: Any, run: Any, du_model: np.ndarray, group: Sequence[str],
                      judged: Sequence[str]) -> dict:
    """Judged states' mismatch of the axis's own motion in the linear model, driven by the
    input and by JSBSim's own flight of the other motion.

    The rows of ``group`` are integrated exactly (zero-order hold on the input, the other
    motion's perturbation from JSBSim's unforced run held at each step's mean), so what is
    left is the axis's own motion: when this follows and the whole model does not, the
    mismatch comes through the other motion, which the input drives and the linear model
    misses.
    """
    from scipy.linalg import expm

    from jsblin.response import mismatch

    own = [i for i, s in enumerate(model.states) if s in group]
    other = [i for i in range(len(model.states)) if i not in own]
    A, B = np.asarray(model.A, dtype=float), np.asarray(model.B, dtype=float)
    d_other = run.x_nonlinear[:, other] - run.x_reference[:, other]
    h = float(run.t_s[1] - run.t_s[0])
    n, m = len(own), B.shape[1]
    big = np.zeros((n + m + len(other),) * 2)
    big[:n, :n] = A[np.ix_(own, own)]
    big[:n, n:n + m] = B[own]
    big[:n, n + m:] = A[np.ix_(own, other)]
    e = expm(big * h)
    phi, gamma = e[:n, :n], e[:n, n:]
    forcing = np.hstack([du_model[:-1], 0.5 * (d_other[:-1] + d_other[1:])]) @ gamma.T
    dx = np.zeros((run.t_s.size, n))
    for k in range(run.t_s.size - 1):
        dx[k + 1] = phi @ dx[k] + forcing[k]
    x_lin = np.array(run.x_nonlinear, dtype=float)
    x_lin[:, own] = run.x_reference[:, own] + dx
    return _judged(mismatch(run.t_s, run.x_nonlinear, x_lin, run.states, run.state_units, run.x_reference), judged)


def _kinks_in_the_other_motion(session: Any, trim_point: Any, model: Any, run: Any, axis_input: str,
                               axis: str, group: Sequence[str]) -> list[tuple[str, str]]:
    """Columns of the axis's own motion kinked, at the trim or near it where the flight crosses,
    in the other motion's rows (the 737's, J3Cub's drag with abs(beta): v kinks u_dot, w_dot,
    q_dot): (name, where) per column, ``where`` as the reason says it."""
    other = [s for s in model.states if s not in group]
    columns = (getattr(model, "provenance", None) or {}).get("columns")
    out = []
    if isinstance(columns, dict):
        rows = [i for i, s in enumerate(model.states) if s in other]
        row_max = np.max(np.abs(np.hstack([np.asarray(model.A), np.asarray(model.B)])), axis=1)
        for n in [s for s in model.states if s in group] + [axis_input]:
            rec = columns.get(n)
            if not (isinstance(rec, dict) and rec.get("kink_at_trim")):
                continue
            left, right = rec.get("left_slopes"), rec.get("right_slopes")
            if left is None or right is None or len(left) != len(model.states):
                continue
            kinked = [model.states[i] for i in rows
                      if abs(right[i] - left[i]) > max(0.01 * max(abs(left[i]), abs(right[i])), 1e-6 * row_max[i])]
            if kinked:
                out.append((n, f"exactly at the trim in {n} (in {', '.join(k + '_dot' for k in kinked)})"))
    for n, d, flown, unit in _kinks_near_trim(session, trim_point, model, run, axis_input, axis, group,
                                              row_states=other):
        out.append((n, f"near the trim in {n} at {d:+.3g} {unit} from it, which the flight crosses "
                       f"({n} moves {flown:.3g} {unit} that way)"))
    return out


def _kink_in_the_flight(session: Any, trim_point: Any, model: Any, run: Any, group: Sequence[str],
                        points: int = 8) -> list[tuple[str, float, tuple[str, ...], str]]:
    """Kinks beyond the Jacobian's stencil that the flight crosses, in the columns of the axis's
    own motion (an abs(beta) drag when the trim has some sideslip: the c172x's V at beta = 0
    lies 0.30 m/s of v from its trim).

    Each state of ``group`` (the angles of the motion's kinematics left out) is scanned at
    ``points`` equal steps from the trim to the farthest the flight took it; a row's secant
    slopes that stay on one value up to a segment and on another from the next one on, the
    jump more than :data:`_NEAR_KINK_CHANGE` of the larger and four times the spread on
    either side, are a kink in that segment, placed where the two lines meet.

    Returns (name, signed distance from the trim, rows, unit) per column.
    """
    x0, u0 = np.asarray(trim_point.x, dtype=float), np.asarray(trim_point.u, dtype=float)
    states = list(model.states)
    out = []
    for n in [s for s in states if s in group and s not in ("theta", "phi", "psi")]:
        j = states.index(n)
        moved = run.x_nonlinear[:, j] - run.x_nonlinear[0, j]
        reach = float(moved[np.argmax(np.abs(moved))])
        if reach == 0.0:
            continue
        t = np.linspace(0.0, reach, points + 1)
        f = []
        try:
            for tk in t:
                x = x0.copy()
                x[j] += tk
                f.append(np.asarray(session.xdot(x, u0), dtype=float))
        finally:
            session.xdot(x0, u0)
        f = np.array(f)
        slopes = np.diff(f, axis=0) / np.diff(t)[:, None]
        rows, where = [], []
        for i in range(f.shape[1]):
            si = slopes[:, i]
            for k in range(1, points - 1):
                before, after = si[:k], si[k + 1:]
                jump = float(np.mean(after) - np.mean(before))
                spread = max(float(np.ptp(before)), float(np.ptp(after)))
                size = max(abs(float(np.mean(before))), abs(float(np.mean(after))))
                if abs(jump) > _NEAR_KINK_CHANGE * size and abs(jump) > 4.0 * spread and size > 0.0:
                    # the segment's secant is the mean of the lines over it: where they meet
                    share = (si[k] - np.mean(before)) / jump
                    rows.append(states[i] if i < len(states) else str(i))
                    where.append(t[k + 1] - share * (t[k + 1] - t[k]))
                    break
        if rows:
            out.append((n, float(np.median(where)), tuple(r + "_dot" for r in rows), model.state_units[j]))
    return out


def _farthest(run: Any, model: Any, name: str) -> float:
    """How far from the trim JSBSim's flight took state ``name`` (absolute, its unit)."""
    j = list(model.states).index(name)
    return float(np.max(np.abs(run.x_nonlinear[:, j] - run.x_nonlinear[0, j])))


def _recut(session: Any, trim_point: Any, model: Any, plan: AxisPlan, spec: Any, share: float,
           duration_s: float, dt_s: float, unforced: Any, crossed: Sequence[tuple], worst: tuple):
    """The axis flown again at ``share`` of its amplitude, which keeps the flight on the trim's
    side of the kinks it crossed: an AxisValidation that passes (with the cut in its plan's
    ``why``), or None when it does not."""
    from jsblin.response import run_mismatch, run_response

    run = run_response(session, trim_point, model, [spec.scaled(share)], duration_s, dt_s, x_unforced=unforced)
    mm = run_mismatch(run)
    judged = _judged(mm, plan.states)
    if _fails(judged, plan.bound):
        return None
    amp = plan.amplitude * share
    head, _, tail = plan.spec.partition(":doublet:")
    spec_text = f"{head}:doublet:{amp:.10g}:{tail.split(':', 1)[1]}"
    kinks = "; ".join(f"{n} at {d:+.3g} {unit}" for n, d, _, unit in crossed)
    why = (f"{plan.why}; cut to {100 * share:.0f} % so that the flight stays on the trim's side of the kink in "
           f"{kinks} from the trim (the full doublet crossed it: {worst[0]} {_pct(worst[1])})")
    s, v = _worst(judged)
    return AxisValidation(plan=replace(plan, spec=spec_text, amplitude=amp, why=why), mismatch=mm, verdict="pass",
                          reasons=(), worst_state=s, worst_normalized_rms=v, run=run)


def _locate_kink(session: Any, trim_point: Any, name: str, slope: np.ndarray, within: float,
                 rows: Sequence[int]) -> float | None:
    """Signed distance from the trim of the kink in column ``name`` (a state or a control),
    known to lie within ``within`` of it on one side; None when not found there.

    On each side, f at ``within`` and ``2 within`` against the trim's slope ``slope``:
    beyond a kink at ``d`` with a slope change ``D`` (JSBSim interpolates its tables
    linearly) the deviation is ``D (t - d)``, so two points give both. The side is the one
    where the deviation (scaled by the row's slope) is larger.
    """
    x0, u0 = np.asarray(trim_point.x, dtype=float), np.asarray(trim_point.u, dtype=float)
    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")

    def f(t: float) -> np.ndarray:
        x, u = x0.copy(), u0.copy()
        if name in states:
            x[states.index(name)] += t
        else:
            u[session.control_index(name)] += t
        return np.asarray(session.xdot(x, u), dtype=float)

    try:
        f0 = f(0.0)
        best = None
        for side in (+1.0, -1.0):
            t1, t2 = side * within, side * 2.0 * within
            dev1 = f(t1) - f0 - slope[: f0.size] * t1
            dev2 = f(t2) - f0 - slope[: f0.size] * t2
            for i in rows:
                size = max(abs(slope[i]), 1e-300)
                score = abs(dev1[i]) / (size * within)
                change = (dev2[i] - dev1[i]) / (t2 - t1)
                if change == 0.0:
                    continue
                d = t1 - dev1[i] / change
                if side * d > 0.0 and abs(d) <= within * (1.0 + 1e-9) and (best is None or score > best[0]):
                    best = (score, d, abs(change) / size)
    finally:
        # leave JSBSim at the trim, as every evaluation of the Jacobian does
        session.xdot(x0, u0)
    # a deviation of under 1 % of the slope over the stencil is curvature or rounding
    return None if best is None or best[0] < 0.01 else (float(best[1]), float(best[2]))


def _engine_history(session: Any, trim_point: Any) -> str:
    """The reason when the engines' state at the trim depends on the flights before ('' if not).

    Every zero-dt evaluation puts the engines at FGPropulsion's steady-state solve, and the
    linear model is about the thrust the trim found there (``trim_point.thrust_n``). After
    the validation's flights the trim is evaluated again: when its thrust has moved by more
    than :data:`_ENGINE_HOLD_SHARE`, the solve did not settle an engine state (a propeller's
    RPM) but left it where the last flight put it, so the trim was not an equilibrium of
    the flight (the C130: 50.9 kN at the trim, 0.2 kN after its flights).
    """
    trim_thrust = getattr(trim_point, "thrust_n", None)
    if not trim_thrust:
        return ""
    x0, u0 = np.asarray(trim_point.x, dtype=float), np.asarray(trim_point.u, dtype=float)
    session.xdot(x0, u0)
    t0, t1 = float(sum(trim_thrust)), float(session.thrust_n())
    if not abs(t1 - t0) > _ENGINE_HOLD_SHARE * max(abs(t0), 1.0):
        return ""
    rpm = session.propeller_rpms()
    state = (f"the propeller's RPM, a state of its own, now {max(rpm):.4g} rpm," if rpm else "an engine state")
    return (f"the engines do not hold the trim's steady state: the trim evaluated after the validation's flights "
            f"gives {t1 / 1000.0:.4g} kN of thrust, the trim itself had {t0 / 1000.0:.4g} kN; JSBSim's "
            f"steady-state solve leaves {state} where the last flight put it, so the trim is not an "
            f"equilibrium of the flight and each run starts from the engine state the one before left")


def _hysteresis(session: Any, axis: str) -> list[tuple[str, float]]:
    """(name, width) of the model's actuators with a hysteresis on ``axis`` (by name or output).

    A hysteresis is not linearizable: inside its width the surface holds whatever the
    command did before, and the zero-dt evaluations of the Jacobian never see it.
    """
    import xml.etree.ElementTree as ET
    from pathlib import Path

    runtime = getattr(session, "runtime", None)
    if runtime is None:
        return []
    folder = Path(runtime.root) / "aircraft" / runtime.model
    found = []
    for xml in sorted(folder.rglob("*.xml")) if folder.is_dir() else ():
        try:
            top = ET.parse(xml).getroot()
        except (ET.ParseError, OSError):
            continue
        for act in top.iter("actuator"):
            try:
                width = float((act.findtext("hysteresis_width") or "").strip())
            except ValueError:
                continue
            label = f"{act.get('name', '')} {act.findtext('output') or ''}".lower()
            if width > 0.0 and axis in label:
                found.append((act.get("name", "") or (act.findtext("output") or "").strip(), width))
    return found


def _judged(mm: Sequence[Any], states: Sequence[str]) -> dict:
    return {m.state: m.normalized_rms for m in mm if m.state in states}


def _worst(values: dict) -> tuple[str, float]:
    finite = {k: v for k, v in values.items() if math.isfinite(v)}
    if not finite:
        return (next(iter(values), ""), float("nan"))
    k = max(finite, key=finite.get)
    return k, finite[k]


def _fails(values: dict, bound: float) -> bool:
    return any(not (v <= bound) for v in values.values())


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
    step = _step_choice(session, trim_point, model, duration_s, None)
    if math.isclose(step.dt_s, session.dt_s, rel_tol=1e-12):
        return session, trim_point, step
    from jsblin.trim import trim

    reloaded = session.at_step(step.dt_s)
    return reloaded, trim(reloaded, strict=strict), step


# ---------------------------------------------------------------- validate


def validate(session: Any, trim_point: Any, model: Any, *, duration_s: float = DURATION_S,
             dt_s: float | None = None, axes: Sequence[str] | None = None,
             diagnose: bool = True, step: Any = None) -> Validation:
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
    if not (duration_s > 2 * _START_S and math.isfinite(duration_s)):
        raise UsageError(f"the validation runs must last more than {2 * _START_S:g} s, got {duration_s:g} s")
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
    unforced_gap: dict = {}  # the unforced flight against the zero-dt evaluations, for _beyond_the_states
    drifting_axes: list[int] = []  # the engines are checked once, after every axis is flown
    results = []
    for plan in plans:
        if plan.skip:
            results.append(AxisValidation(plan=plan, mismatch=(), verdict="not flown", reasons=(plan.skip,),
                                          worst_state="", worst_normalized_rms=float("nan")))
            continue
        spec = parse_input_spec(plan.spec, session.controls, newton_per_unit=newton)
        run = run_response(session, trim_point, model, [spec], duration_s, dt_s, x_unforced=unforced)
        unforced = run.x_reference
        mm = run_mismatch(run)
        judged = _judged(mm, plan.states)
        worst = _worst(judged)
        if not _fails(judged, plan.bound):
            results.append(AxisValidation(plan=plan, mismatch=mm, verdict="pass", reasons=(), worst_state=worst[0],
                                          worst_normalized_rms=worst[1], run=run))
            continue
        reasons: list[str] = []
        verdict = "fail"
        over = ", ".join(f"{s} {_pct(v)}" for s, v in judged.items() if not (v <= plan.bound))
        reasons.append(f"{over} over the {_pct(plan.bound)} bound")
        axis_input = next((k for k, v in ((model.provenance or {}).get("input_map", {}) or {}).items()
                           if v.get("control") == plan.axis), plan.axis)
        group = _LONGITUDINAL if set(plan.states) <= set(_LONGITUDINAL) else _LATERAL
        kinks = _kinked_columns(model, axis_input, group)
        if kinks:
            verdict = "not linearizable"
            reasons.append(f"not linearizable at this point: kink exactly at the trim in {', '.join(kinks)}")
        diverges = _divergence(run, model, plan, group)
        if diverges is not None:
            reasons.append(diverges[0])
            if diverges[1]:
                verdict = "not linearizable"
        else:
            grows = _amplified(run, model, plan, group)
            if grows:
                why, mm_window, until_s = grows
                worst_window = _worst(_judged(mm_window, plan.states))
                results.append(AxisValidation(plan=replace(plan, why=f"{plan.why}; {why}"), mismatch=mm_window,
                                              verdict="pass", reasons=(), worst_state=worst_window[0],
                                              worst_normalized_rms=worst_window[1], run=run))
                continue
        near = _kinks_near_trim(session, trim_point, model, run, axis_input, plan.axis, group)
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
        parts = _rate_limited_parts(session, plan.axis) if plan.shape == "doublet" else []
        if parts and hasattr(session, "simulate_recording"):
            rate_hits = _rate_limit_hit(session, trim_point, run, parts, plan.bound)
        if rate_hits:
            verdict = "not linearizable"
            reasons.extend("not linearizable at this point: " + r for r in rate_hits)
        hysteresis = _hysteresis(session, plan.axis)
        if hysteresis:
            verdict = "not linearizable"
            reasons.append("not linearizable at this point: hysteresis in " + ", ".join(
                f"{name} (width {width:g})" for name, width in hysteresis))
        euler, half = {}, {}
        if diagnose:
            du_model = to_model_inputs(model, session.controls, run.du)
            x_scheme = run.x_reference + jsbsim_scheme_response(model, du_model, dt_s)
            euler = _judged(mismatch(run.t_s, run.x_nonlinear, x_scheme, run.states, run.state_units,
                                     run.x_reference), plan.states)
            step_limited = not _fails(euler, plan.bound)
            if step_limited:
                s, v = _worst(euler)
                reasons.append(f"JSBSim's own {1.0 / dt_s:.4g} Hz step accounts for it: the linear model stepped at "
                               f"{dt_s:.4g} s as JSBSim integrates (rectangular Euler for rates and attitude, "
                               f"Adams-Bashforth 2 for velocities) follows within {_pct(v)} on {s}; a smaller step "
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
                half = _judged(run_mismatch(half_run), plan.states)
                s, v_full = worst
                v_half = half.get(s, float("nan"))
                if math.isfinite(v_half) and math.isfinite(v_full) and v_full > 0.0:
                    ratio = v_half / v_full
                    if ratio < 0.7:
                        reasons.append(f"the mismatch shrinks with the amplitude ({s}: {_pct(v_half)} at half the "
                                       f"input, {_pct(v_full)} at the full one): JSBSim leaves its linear range "
                                       f"even at this amplitude")
                        for col, row, left, right in _kinks_outside(model, group):
                            outside = True
                            verdict = "not linearizable"
                            reasons.append(f"not linearizable at this point: kink exactly at the trim in the {col} "
                                           f"column, in {row}_dot (slopes {left:+.3g} and {right:+.3g} on either side), "
                                           f"outside the {plan.axis}'s own motion: the input moves {row} at first "
                                           f"order in its size whichever way {col} goes, and {row} comes back into "
                                           f"the {plan.axis}'s motion at second order")
                    elif plan.shape == "step":
                        reasons.append(f"the mismatch does not shrink with the amplitude ({s}: {_pct(v_half)} at half "
                                       f"the input, {_pct(v_full)} at the full one): the engine's own dynamics "
                                       f"(spool-up, propeller speed), which the 9-state model has not, or a thrust "
                                       f"slope that is not the local one")
                    else:
                        reasons.append(f"the mismatch does not shrink with the amplitude ({s}: {_pct(v_half)} at half "
                                       f"the input, {_pct(v_full)} at the full one): the model's slopes are not the "
                                       f"local ones at the trim")
                    if ratio >= 0.7:
                        beyond = _beyond_the_states(session, trim_point, model, run, du_model, plan,
                                                    unforced_gap)
                        if beyond:
                            reasons.append(beyond)
            if not kinks and not near and not hysteresis and not step_limited and not outside:
                fed = _other_motion_fed(model, run, du_model, group, plan.states)
                if not _fails(fed, plan.bound):
                    s_fed, v_fed = _worst(fed)
                    own = "longitudinal" if group is _LONGITUDINAL else "lateral"
                    other_motion = "lateral" if group is _LONGITUDINAL else "longitudinal"
                    other_mm = ", ".join(f"{m.state} {_pct(m.normalized_rms)}" for m in mm
                                         if m.state not in group and math.isfinite(m.normalized_rms))
                    crossing = _kinks_in_the_other_motion(session, trim_point, model, run, axis_input, plan.axis,
                                                          group)
                    if crossing:
                        verdict = "not linearizable"
                        reasons.append("not linearizable at this point: kink " + "; ".join(w for _, w in crossing)
                                       + f", in the {other_motion} motion the {plan.axis} drives ({other_mm}); "
                                       f"fed JSBSim's own {other_motion} motion, the {own} model follows within "
                                       f"{_pct(v_fed)} on {s_fed}")
                    else:
                        reasons.append(f"the {own} model follows within {_pct(v_fed)} on {s_fed} when fed JSBSim's "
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
            if half and not _fails(half, plan.bound) and not kinks and not near and not outside:
                # the half input follows: look for what the full one crosses
                crossed = _kink_in_the_flight(session, trim_point, model, run, group)
                for n, d, rows, unit in crossed:
                    s_half, v_half = _worst(half)
                    reasons.append(f"the flight crosses a kink in {n} at {d:+.3g} {unit} from the trim (in "
                                   f"{', '.join(rows)}), beyond the Jacobian's stencil: the half input, which "
                                   f"goes half as far, follows within {_pct(v_half)} on {s_half}")
                if crossed and plan.shape == "doublet":
                    # As a doublet is kept off a control's neutral, keep it on the trim's side of the
                    # state's kink: flown again at the share of the amplitude that stops short of it.
                    share = min(_NEUTRAL_SHARE * abs(d) / _farthest(run, model, n) for n, d, _, _ in crossed)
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
        departure = _engine_history(session, trim_point)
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
