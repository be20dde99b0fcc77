"""Linearize a trimmed JSBSim aircraft: JACMAT over the states and the controls.

This is TM-78710's procedure (Fig. 1): trim, then the state Jacobian A and the control
Jacobian B by the Lagrange 3/5/7-point formulas (:func:`jsblin.jacobian.jacmat`) with
Appendix B's perturbation sizes (:mod:`jsblin.perturbation`). The states are the nine
body-axis ones of Table II and the session's extra states (``Session(...,
with_states=("altitude",))`` adds the altitude ``h``), whose columns come from the same
evaluations as the others. Every evaluation also
returns the total thrust, so the throttle's column of B is turned into a thrust column
(Table III's THRUST, in N) by dividing by dT/d(throttle) from the same evaluations.

A control sitting at an end of its travel (the throttle of a thrust-limited trim, a
retracted speedbrake) cannot be perturbed both ways: JSBSim clips it, and a central
formula would return half the one-sided slope. Those columns use the one-sided
three-point Lagrange formula into the travel instead, and say so in the model's
provenance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from jsblin._args import check_choice, check_has, check_int
from jsblin.jacobian import (
    ColumnRecord,
    adaptive_jacobian,
    flag_large_errors,
    jacobian_with_error,
    one_sided_derivative,
    one_sided_direction,
)
from jsblin.linear import LinearModel
from jsblin.units import G0_M_S2
from jsblin.perturbation import appendix_b_state_steps, check_step_scale, control_steps, extra_state_steps

__all__ = ["linearize", "error_flags", "ModelAnalysis", "analyze_model", "STEP_MODES"]


STEP_MODES = ("adaptive", "appendix-b")
"""``--steps``: ``adaptive`` (Appendix B's sizes as base steps, smaller or one-sided where the
model is not smooth inside a column's stencil) or ``appendix-b`` (the seed's steps exactly)."""


RPM_STEP_FRACTION = 2e-3
"""The step of a propeller-RPM state (``--with engines``), a fraction of its trim RPM."""
MAP_STEP_FRACTION = 1e-3
"""The step of a manifold-pressure state (``--with engines``), a fraction of its trim value."""


def _one_sided(f, z0: np.ndarray, j: int, h: float, direction: int) -> tuple[np.ndarray, np.ndarray]:
    """Three-point one-sided derivative of ``f`` along ``z_j`` and its error estimate
    (:func:`jsblin.jacobian.one_sided_derivative` on three fresh evaluations, the centre
    included, as the ``appendix-b`` steps always took them)."""
    zs = []
    for k in range(3):
        z = z0.copy()
        z[j] += direction * k * h
        zs.append(f(z))
    return one_sided_derivative(zs[0], zs[1], zs[2], h, direction)


def _appendix_b_jacobian(f, z0, steps, points, lower, upper):
    """Appendix B's steps exactly: JACMAT on every column, then the one-sided formula for the
    controls at an end of their travel. Returns (J, E, evaluations, records)."""
    est = jacobian_with_error(f, z0, steps, points)
    J, E = est.value.copy(), est.error.copy()
    reach = (points - 1) // 2
    records = []
    evaluations = est.evaluations
    for j in range(z0.size):
        direction = one_sided_direction(z0[j], steps[j], reach, lower[j], upper[j])
        formula = f"central-{points}"
        if direction:
            J[:, j], E[:, j] = _one_sided(f, z0, j, steps[j], direction)
            evaluations += 3
            formula = "forward-3" if direction > 0 else "backward-3"
        records.append(ColumnRecord(float(steps[j]), float(steps[j]), formula, "", False, None, None, 0,
                                    est.evaluations // z0.size + (3 if direction else 0)))
    return J, E, evaluations, tuple(records)


def linearize(session, trim_point, *, points: int = 5, step_scale: float = 1.0,
              axes: str = "body", steps: str = "adaptive", outputs=None, nz_at_m=None) -> LinearModel:
    """The linear model of the session's aircraft about ``trim_point``.

    Parameters
    ----------
    session : jsblin.session.Session
        The session the trim was made in; its ``states`` (the nine body-axis states and
        any extra states it was built with) are the model's.
    trim_point : jsblin.trim.TrimPoint
    points : {3, 5, 7}
        Lagrange formula (TM-78710 Eq. 8, 9, 10).
    step_scale : float
        Multiplies every Appendix B step (``--step-scale``); in (0, 100).
    axes : {"body", "stability", "wind"}
        Axes of the returned model (TM-78710's similarity transform).
    steps : {"adaptive", "appendix-b"}
        ``adaptive`` (default): Appendix B's sizes are the base steps, and a column whose
        stencil is not smooth (a table breakpoint, an ``abs()``, an asymmetric travel, a
        clip) takes a smaller or one-sided step (:func:`jsblin.jacobian.adaptive_jacobian`);
        ``appendix-b``: the seed's steps exactly. Either way
        ``provenance["columns"]`` records each column's step, formula and reason.
    outputs : sequence of str, optional
        The model's outputs (:mod:`jsblin.outputs`): default the states, then alpha, beta,
        gamma, vt, nz, ny, h_dot (and nz_p, ny_p with ``nz_at_m``), from the same Jacobian.
    nz_at_m : (x, y, z), optional
        A point, m from the c.g. in body axes (x forward, y right, z down), whose load
        factors are the outputs ``nz_p`` and ``ny_p``.

    Returns
    -------
    LinearModel
        States u, w, q, theta, v, p, r, phi, psi (or their transformed set), then the
        session's extra states (``h`` [m]), SI;
        inputs the aircraft's controls in their units, the throttle as ``thrust`` in N.

    Raises
    ------
    UsageError
        ``points`` not 3, 5 or 7, ``step_scale`` outside (0, 100) or ``steps`` not a mode of
        :data:`STEP_MODES` (named in ``parameter``).
    """
    from jsblin import __version__
    from jsblin.linear import to_axes
    from jsblin.outputs import output_set, resolve_outputs

    check_has(session, "session", "a jsblin Session (jsblin.Session)", ("evaluate", "controls", "with_states"))
    check_has(trim_point, "trim_point", "a jsblin TrimPoint (from jsblin.trim)", ("x", "u", "condition"))
    check_choice(check_int(points, "points"), "points", (3, 5, 7))
    check_choice(axes, "axes", ("body", "stability", "wind"))
    check_choice(steps, "steps", STEP_MODES)
    check_step_scale(step_scale)
    resolve_outputs(session.states, outputs, nz_at_m)  # a bad name fails before the evaluations
    x0 = np.asarray(trim_point.x, dtype=float)
    u0 = np.asarray(trim_point.u, dtype=float)
    n, m = x0.size, u0.size
    sx = appendix_b_state_steps(*x0[:9], scale=step_scale)
    sh = extra_state_steps(session.with_states, sx)
    su = control_steps([(c.min, c.max) for c in session.controls], scale=step_scale)
    engines = tuple(getattr(session, "engine_states", ()))
    if engines:
        # An N2 step of the throttle's step (N2_ss is linear in the throttle command).
        thr = session.controls[session.throttle_index]
        spans = {d.engine: d.n2_span_pct for d in session.engine_dynamics}
        # A propeller's RPM: a step of RPM_STEP_FRACTION of its trim RPM (Appendix B has none).
        sh = np.concatenate([sh, [su[session.throttle_index] / thr.per_property * spans[e.engine]
                                  if e.quantity == "n2" else RPM_STEP_FRACTION * abs(x0[n - len(engines) + j])
                                  if e.quantity == "rpm" else MAP_STEP_FRACTION * abs(x0[n - len(engines) + j])
                                  for j, e in enumerate(engines)]])
    if getattr(session, "fcs_states", ()):
        sh = np.concatenate([sh, session.fcs_state_steps])
    z0 = np.concatenate([x0, u0])
    step_sizes = np.concatenate([sx.as_array(), sh, su])
    lower = np.concatenate([np.full(n, -math.inf), [c.min for c in session.controls]])
    upper = np.concatenate([np.full(n, math.inf), [c.max for c in session.controls]])

    def f(z: np.ndarray) -> np.ndarray:
        return session.evaluate(z[:n], z[n:])

    session.pass_stats(reset=True)  # count this linearization's zero-dt passes alone

    if steps == "appendix-b":
        J, E, evaluations, records = _appendix_b_jacobian(f, z0, step_sizes, points, lower, upper)
        estimate_doc = f"|D{points} - D{ {3: 5, 5: 3, 7: 5}[points] }| from the same stencil"
    else:
        est = adaptive_jacobian(f, z0, step_sizes, points, lower=lower, upper=upper)
        J, E, evaluations, records = est.value.copy(), est.error.copy(), est.evaluations, est.columns
        estimate_doc = ("max(|Dp - Dq|, |forward - backward 3-point slopes|) at the accepted step "
                        "(jsblin.jacobian.adaptive_jacobian)")
    one_sided = {c.name: ("forward" if records[n + k].formula == "forward-3" else "backward")
                 for k, c in enumerate(session.controls) if records[n + k].formula in ("forward-3", "backward-3")}
    A, A_err = J[:n, :n], E[:n, :n]
    B, B_err = J[:n, n:], E[:n, n:]
    inputs = [c.name for c in session.controls]
    units = [c.unit for c in session.controls]
    u0_model = u0.copy()
    input_map = {c.name: {"control": c.name, "per_control_unit": 1.0} for c in session.controls}
    input_steps = dict(zip(inputs, su.tolist()))
    k = session.throttle_index
    dT_scale = None
    thrust_column = None
    if k is not None and engines:
        # The throttle drives the engine rows alone; the thrust acts through the engine states.
        # The quasi-static thrust column (the nine-state model's) is xdot per N at the engines'
        # steady state; the throttle's column stays per unit throttle.
        e = np.arange(n - len(engines), n)
        de = -np.linalg.solve(J[np.ix_(e, e)], J[e, n + k])  # steady engine states per unit throttle
        dxdot = J[:n, n + k] + J[:n, e] @ de
        dT = float(J[n, n + k] + J[n, e] @ de)
        if math.isfinite(dT) and abs(dT) > 1e-9:
            thrust_column = {"states": list(session.states), "xdot_per_n": (dxdot / dT).tolist(),
                             "thrust_n_per_throttle": dT}
        k = None
    if k is not None and not (math.isfinite(J[n, n + k]) and abs(J[n, n + k]) > 1e-9):
        # No thrust slope at the trim (a turbine at idle in a glide: FGTurbine's trim-phase thrust
        # grows as the throttle squared from idle): the column stays per unit of the throttle.
        input_map[session.controls[k].name]["note"] = ("thrust does not respond to the throttle at the trim "
                                                       f"(dT/dthrottle {J[n, n + k]:.3g} N): the column is per "
                                                       "unit throttle")
        k = None
    if k is not None:
        dT = J[n, n + k]  # N per unit throttle
        dT_err = E[n, n + k]
        B = B.copy()
        B_err = B_err.copy()
        col = B[:, k] / dT
        B_err[:, k] = B_err[:, k] / abs(dT) + np.abs(col) * dT_err / abs(dT)
        B[:, k] = col
        inputs[k], units[k] = "thrust", "N"
        u0_model[k] = float(np.sum(trim_point.thrust_n))
        input_map = {("thrust" if name == session.controls[k].name else name): v for name, v in input_map.items()}
        input_map["thrust"] = {"control": session.controls[k].name, "per_control_unit": float(dT)}
        input_steps = {("thrust" if name == session.controls[k].name else name): v for name, v in input_steps.items()}
        input_steps["thrust"] = float(su[k] * abs(dT))
        dT_scale = float(dT)
    passes = session.pass_stats(reset=True)
    step_doc = dict(sx.as_dict())
    step_doc.update(zip(session.states[9:], sh.tolist()))
    step_doc.update(input_steps)
    trim_doc = trim_point.to_dict()
    xdot0 = np.asarray(trim_point.xdot, dtype=float).copy()
    out = output_set(session.states, session.state_units, x0, xdot0, A, B, A_err, B_err, outputs=outputs,
                     nz_at_m=nz_at_m, latitude_rad=session.latitude_rad)
    model = LinearModel(
        aircraft=session.config.name,
        states=tuple(session.states),
        state_units=tuple(session.state_units),
        inputs=tuple(inputs),
        input_units=tuple(units),
        x0=x0.copy(),
        u0=u0_model,
        xdot0=xdot0,
        A=A.copy(),
        B=B,
        A_error=A_err.copy(),
        B_error=B_err,
        outputs=out.names,
        output_units=out.units,
        C=out.C,
        D=out.D,
        y0=out.y0,
        C_error=out.C_error,
        D_error=out.D_error,
        axes="body",
        points=points,
        steps=step_doc,
        condition=trim_doc["condition"],
        trim=trim_doc["trim"],
        provenance={
            "jsblin": __version__,
            "jsbsim": session.jsbsim_version,
            "fcs": session.fcs,
            "step_scale": step_scale,
            "with_states": list(session.with_states),
            **({"engines": [d.to_dict() for d in session.engine_dynamics],
                "thrust_column": thrust_column} if engines else {}),
            "appendix_b": {"phi_used_rad": sx.phi_used_rad, "guards": list(sx.guards),
                           "delta_vt_m_s": sx.delta_vt_m_s, "delta_alpha_rad": sx.delta_alpha_rad,
                           "delta_beta_rad": sx.delta_beta_rad},
            "control_steps": dict(zip([c.name for c in session.controls], su.tolist())),
            "one_sided_controls": one_sided,
            "input_map": input_map,
            "controls_u0": dict(zip([c.name for c in session.controls], u0.tolist())),
            "evaluations": int(evaluations),
            "passes": {k: passes[k] for k in ("max", "mean", "method", "unconverged")},
            "fcs_dynamics": [e.to_dict() for e in session.fcs_elements],
            "error_estimate": estimate_doc,
            "step_mode": steps,
            "columns": _column_records(records, tuple(session.states) + tuple(inputs), n,
                                       None if engines else session.throttle_index, dT_scale),
            "runtime_model": {"root": str(session.runtime.root), "patch": session.runtime.patch},
            "outputs": {"nz_at_m": None if nz_at_m is None else [float(c) for c in nz_at_m],
                        "g_m_s2": G0_M_S2, "method": "jsblin.outputs: kinematic outputs analytic at the trim; "
                                                     "load factors from the rows of A and B"},
        },
    )
    return model if axes == "body" else to_axes(model, axes)


def _column_records(records, names: tuple[str, ...], n: int, throttle: int | None,
                    dT: float | None) -> dict[str, dict]:
    """``provenance["columns"]``: one JSON-ready record per column, keyed by state then input
    name, in the model's units (the throttle's column as ``thrust``: steps in N, slopes per N).
    Slopes are the 9 state-derivative rows (the thrust row only serves dT/d(throttle))."""
    out = {}
    for j, (name, rec) in enumerate(zip(names, records)):
        per = 1.0
        if throttle is not None and dT is not None and j == n + throttle:
            per = dT
        left = None if rec.left_slope is None else (np.asarray(rec.left_slope)[:n] / per).tolist()
        right = None if rec.right_slope is None else (np.asarray(rec.right_slope)[:n] / per).tolist()
        rough = getattr(rec, "rough_step", None)
        rough_left = None if rough is None else (np.asarray(rec.rough_left_slope)[:n] / per).tolist()
        rough_right = None if rough is None else (np.asarray(rec.rough_right_slope)[:n] / per).tolist()
        out[name] = {"base_step": float(rec.base_step * abs(per)), "step": float(rec.step * abs(per)),
                     "formula": rec.formula, "reason": rec.reason, "kink_at_trim": bool(rec.kink_at_trim),
                     "left_slope_max_rel_diff": rec.left_right_max_rel_diff(slice(0, n), floor=(
                         0.0 if rec.slope_floor is None else rec.slope_floor)),
                     "left_slopes": left, "right_slopes": right, "halvings": int(rec.halvings),
                     "evaluations": int(rec.evaluations),
                     # a kink near (not at) the trim: smooth within smooth_within, not within kink_within
                     "smooth_within": (None if rough is None else
                                       float(2.0 * rec.step * abs(per)) if rec.rough_step > rec.step else 0.0),
                     "kink_within": None if rough is None else float(2.0 * rough * abs(per)),
                     "rough_left_slopes": rough_left, "rough_right_slopes": rough_right}
    return out


def large_error_entries(model: LinearModel, rel_tol: float = 0.01) -> list[tuple[str, Any]]:
    """``(matrix, flag)`` for each entry of A ("A") or B ("B") whose error estimate passes
    ``rel_tol`` of its size (:func:`jsblin.jacobian.flag_large_errors`'s rule); the one
    place :func:`error_flags` and the report take them from."""
    from jsblin.jacobian import JacobianEstimate

    rows = [f"{s}_dot" for s in model.states]
    out = []
    for name, value, error, cols in (("A", model.A, model.A_error, model.states),
                                     ("B", model.B, model.B_error, model.inputs)):
        est = JacobianEstimate(value=value, error=error, points=model.points, steps=np.zeros(value.shape[1]),
                               evaluations=0)
        out += [(name, flag) for flag in flag_large_errors(est, rows, cols, rel_tol=rel_tol)]
    return out


def error_flags(model: LinearModel, rel_tol: float = 0.01) -> list[str]:
    """One line per entry of A or B whose error estimate passes ``rel_tol`` of its size."""
    rows = [f"{s}_dot" for s in model.states]
    # The column records name the body-axis Jacobian's columns: they apply as they are only
    # to a body-axis model (another axis set mixes the columns).
    columns = model.provenance.get("columns") or {} if model.axes == "body" else {}
    out = []
    for name, flag in large_error_entries(model, rel_tol):
        rec = columns.get(flag.col) or {}
        if rec.get("kink_at_trim") and rec.get("left_slopes") is not None:
            i = rows.index(flag.row)
            out.append(f"{name}[{flag.row}, {flag.col}]: kink at the trim: left slope "
                       f"{rec['left_slopes'][i]:.6g}, right slope {rec['right_slopes'][i]:.6g}; "
                       f"the model takes their mean, {flag.value:.6g}")
        else:
            out.append(flag.text(name))
    return out


@dataclass(frozen=True, eq=False)
class ModelAnalysis:
    """What ``linear_model.json`` holds beside the model: modes, flying qualities, warnings.

    Attributes
    ----------
    modes : jsblin.modes.ModeTable
        Named modes of the body-axis model (the roots do not depend on the axes).
    qualities : jsblin.qualities.QualitiesReport or None
        MIL-F-8785C levels, Class III, in the flight-phase category of the condition
        (None when no condition is given).
    category_reason : str
        Why that category.
    warnings : tuple of str
        Entries of A and B whose error estimate passes 1 % of their size.
    linearity : jsblin.linearity.LinearityReport or None
        The spread of the modes across the 3-, 5- and 7-point models, when asked for.
    """

    modes: Any
    qualities: Any
    category_reason: str
    warnings: tuple[str, ...]
    linearity: Any = None

    def to_dict(self) -> dict:
        """What ``linear_model.json`` holds beside the model: ``modes``, ``error_warnings``,
        ``flying_qualities`` (with a condition) and ``linearity`` (when computed)."""
        doc: dict = {"modes": self.modes.to_dict()["modes"], "error_warnings": list(self.warnings)}
        if self.qualities is not None:
            doc["flying_qualities"] = self.qualities.to_dict(self.category_reason)
        if self.linearity is not None:
            doc["linearity"] = self.linearity.to_dict()
        return doc


def analyze_model(model: LinearModel, condition=None) -> ModelAnalysis:
    """Modes, flying qualities (when ``condition`` is given) and error warnings of a model."""
    check_has(model, "model", "a LinearModel (from jsblin.linearize)", ("A", "B", "states", "x0"))
    if condition is not None:
        check_has(condition, "condition", "a FlightCondition", ("altitude_m", "condition_id"))
    from jsblin.modes import modes
    from jsblin.qualities import flight_phase_category, flying_qualities

    table = modes(model)
    qualities, reason = None, ""
    if condition is not None:
        phase = flight_phase_category(condition)
        qualities, reason = flying_qualities(table, phase.category), phase.reason
    return ModelAnalysis(table, qualities, reason, tuple(error_flags(model)))
