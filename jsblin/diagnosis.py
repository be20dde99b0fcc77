"""Why an axis of a validation does not follow JSBSim: the evidence :mod:`jsblin.validate` names.

:func:`jsblin.validate.validate` flies each control axis in JSBSim and in the linear model
and judges the mismatch; when an axis fails, the functions here look for the cause in what
they can measure, each returning its reason as text (or None / an empty list when it does
not apply): kinks at, near or beyond the trim that the flight crosses (from the Jacobian's
per-column records and a few more zero-dt evaluations), kinks in the other motion's rows
(the axis's own motion fed JSBSim's flight of the other one), an unstable mode that carries
the flight out of the linear range or amplifies a small difference, rate limits and
hysteresis in the axis's actuators (read from the runtime copy's files), a state beyond the
model's (JSBSim's accelerations in flight against the zero-dt evaluations at the same
state), and engines that do not hold the trim's steady state. :mod:`jsblin.validate`'s
docstring lists the reasons and the verdicts they lead to.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

if TYPE_CHECKING:
    from jsblin.validate import AxisPlan

__all__ = [
    "judged_values",
    "worst_of",
    "over_bound",
    "percent",
    "kinked_columns",
    "divergence",
    "amplified",
    "kinks_outside",
    "rate_limited_parts",
    "rate_limit_hit",
    "kinks_near_trim",
    "beyond_the_states",
    "other_motion_fed",
    "kinks_in_the_other_motion",
    "kink_in_the_flight",
    "farthest",
    "engine_history",
    "hysteresis_widths",
]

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


def percent(x: float) -> str:
    """A share as text, ``"1.23 %"`` (``"-"`` when not finite)."""
    return "-" if not math.isfinite(x) else f"{100.0 * x:.2f} %"


def judged_values(mm: Sequence[Any], states: Sequence[str]) -> dict:
    """Normalized RMS mismatch of the judged ``states``, from :func:`jsblin.response.mismatch`'s records."""
    return {m.state: m.normalized_rms for m in mm if m.state in states}


def worst_of(values: dict) -> tuple[str, float]:
    """The state with the largest finite mismatch and that mismatch (NaN when none is finite)."""
    finite = {k: v for k, v in values.items() if math.isfinite(v)}
    if not finite:
        return (next(iter(values), ""), float("nan"))
    k = max(finite, key=finite.get)
    return k, finite[k]


def over_bound(values: dict, bound: float) -> bool:
    """Whether any mismatch passes ``bound`` (a NaN counts as passing it)."""
    return any(not (v <= bound) for v in values.values())


def kinked_columns(model: Any, axis_input: str, group: Sequence[str]) -> list[str]:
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


def divergence(run: Any, model: Any, plan: AxisPlan, group: Sequence[str]) -> tuple[str, bool] | None:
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
    judged = judged_values(mm, plan.states)
    follows = bool(judged) and not over_bound(judged, plan.bound)
    growth = float(lam[root].real)
    within = ", ".join(f"{st} {percent(v)}" for st, v in judged.items())
    text = (f"an unstable mode (A's root {growth:+.3g} 1/s, doubling in {math.log(2.0) / growth:.3g} s) carries "
            f"JSBSim's flight out of the linear range: {name} passes {_LINEAR_RANGE_RAD:g} rad from the unforced "
            f"run at {t_out:.3g} s and reaches {float(np.max(dev[:, j])):.3g} rad; until then the model "
            f"{'follows' if follows else 'misses'} ({within})")
    return ("not linearizable at this point: " + text if follows else text), follows


def amplified(run: Any, model: Any, plan: AxisPlan, group: Sequence[str]) -> tuple[str, tuple, float] | None:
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
    judged = judged_values(mm, plan.states)
    if not judged or over_bound(judged, plan.bound):
        return None
    whole = judged_values(mismatch(t, run.x_nonlinear, run.x_linear, run.states, run.state_units, run.x_reference),
                    plan.states)
    why = (f"judged up to {until_s:.3g} s, one doubling time after the input: an unstable mode of the "
           f"{plan.axis}'s motion (A's root {growth:+.3g} 1/s, doubling in {math.log(2.0) / growth:.3g} s) grows "
           f"{math.exp(growth * (t[-1] - input_end_s)):.3g} times over the {t[-1] - t[0]:g} s run, and any "
           f"difference with it ({', '.join(f'{st} {percent(v)}' for st, v in whole.items())} over the whole run)")
    return why, tuple(mm), float(t[k - 1])


def kinks_outside(model: Any, group: Sequence[str]) -> list[tuple[str, str, float, float]]:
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


def rate_limited_parts(session: Any, axis: str) -> list[dict]:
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


def rate_limit_hit(session: Any, trim_point: Any, run: Any, parts: list[dict],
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
                    f"s), by up to {float(np.max(gap)):.3g}, {percent(share)} of the command's excursion (the zero-dt "
                    f"evaluations move it at once)")
            if part["also_written_by"]:
                text += (f"; its output {part['output']} is also written by {', '.join(part['also_written_by'])}, so "
                         f"every step starts from that value and moves at most {part['rate'] * dt_s:.3g} (rate times "
                         f"the {dt_s:.4g} s step)")
            out.append(text)
    return out


def kinks_near_trim(session: Any, trim_point: Any, model: Any, run: Any, axis_input: str, axis: str,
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


def beyond_the_states(session: Any, trim_point: Any, model: Any, run: Any, du_model: np.ndarray,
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
    fed = judged_values(mismatch(t, run.x_nonlinear, x_fed, run.states, run.state_units, run.x_reference), plan.states)
    if not fed or over_bound(fed, plan.bound):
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
    s_fed, v_fed = worst_of(fed)
    text = (f"a state the 9-state model has not shapes the flight: along it JSBSim's {name}_dot differs from the "
            f"zero-dt evaluation at the same state and controls by up to {float(np.max(np.abs(d[:, c]))):.3g} "
            f"more than in the unforced flight ({percent(worst_share)} of its excursion); fed that difference, the "
            f"linear model follows within {percent(v_fed)} on {s_fed}")
    found = []
    remedies = []
    target = d_picks[:, c]
    lag = forced["rpm_lag"] - unforced["rpm_lag"]
    if lag.size and float(np.max(np.abs(lag))) > 0.0:
        found.append(f"the propellers' RPM, held at its steady value by the zero-dt evaluations, trails it "
                     f"in the flight by up to {float(np.max(np.abs(lag))):.3g} rpm (a fit of the difference on "
                     f"it: R^2 {_r_squared(lag, target):.3f})")
        remedies.append("--with engines (the piston engines' propeller RPM as states)")
    climb = (forced["alt_m"] - unforced["alt_m"])[:, None]
    if float(np.max(np.abs(climb))) > 0.0:
        found.append(f"the altitude, held at the trim's, moves {float(np.max(np.abs(climb))):.3g} m "
                     f"(R^2 {_r_squared(climb, target):.3f})")
        remedies.append("--with altitude")
    if found:
        text += ": " + "; ".join(found)
    # The state the fit names first is the one to add.
    return text + "; a limitation of the 9-state model" + (f"; add it with {remedies[0]}" if remedies else "")


def _r_squared(columns: np.ndarray, target: np.ndarray) -> float:
    """R^2 of the least-squares fit of ``target`` on ``columns`` and a constant (0 for a constant target)."""
    fit = np.column_stack([np.asarray(columns, dtype=float), np.ones(target.size)])
    coef, *_ = np.linalg.lstsq(fit, target, rcond=None)
    total = float(np.sum((target - np.mean(target)) ** 2))
    return max(0.0, 1.0 - float(np.sum((target - fit @ coef) ** 2)) / total) if total > 0.0 else 0.0


def other_motion_fed(model: Any, run: Any, du_model: np.ndarray, group: Sequence[str],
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
    return judged_values(mismatch(run.t_s, run.x_nonlinear, x_lin, run.states, run.state_units, run.x_reference), judged)


def kinks_in_the_other_motion(session: Any, trim_point: Any, model: Any, run: Any, axis_input: str,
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
    for n, d, flown, unit in kinks_near_trim(session, trim_point, model, run, axis_input, axis, group,
                                              row_states=other):
        out.append((n, f"near the trim in {n} at {d:+.3g} {unit} from it, which the flight crosses "
                       f"({n} moves {flown:.3g} {unit} that way)"))
    return out


def kink_in_the_flight(session: Any, trim_point: Any, model: Any, run: Any, group: Sequence[str],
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


def farthest(run: Any, model: Any, name: str) -> float:
    """How far from the trim JSBSim's flight took state ``name`` (absolute, its unit)."""
    j = list(model.states).index(name)
    return float(np.max(np.abs(run.x_nonlinear[:, j] - run.x_nonlinear[0, j])))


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


def engine_history(session: Any, trim_point: Any) -> str:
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


def hysteresis_widths(session: Any, axis: str) -> list[tuple[str, float]]:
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
