"""The longitudinal and lateral-directional blocks of a linear model.

At a symmetric (wings-level, zero-sideslip) trim the body-axis model nearly decouples:
``u, w, q, theta`` (and the longitudinal extra states, such as ``h`` and the engines'
N2 or RPM) are driven by the
elevator, thrust, speedbrake, flaps, and ``v, p, r, phi, psi`` by the aileron and rudder.
Each block is a :class:`~jsblin.linear.LinearModel` of its own: the rows and columns of A
on its states, B's columns of its inputs, and the outputs of its axis (its states, then
``alpha, gamma, vt, nz, h_dot`` or ``beta, ny``) with the same blocks of C and D. The
coupling terms left out are what a symmetric trim makes small; the blocks' eigenvalues are
then the full model's modes of that axis (tests/test_submodels.py).

An input whose name is not known here joins the axis it drives most, measured by B's
column on each axis's rows scaled by the diagonal of A (so that m/s^2 and rad/s^2 compare).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from jsblin.errors import UsageError
from jsblin.extra_states import EXTRA_STATES
from jsblin.linear import LinearModel

__all__ = ["LONGITUDINAL_STATES", "LATERAL_STATES", "LONGITUDINAL_INPUTS", "LATERAL_INPUTS",
           "LONGITUDINAL_OUTPUTS", "LATERAL_OUTPUTS", "longitudinal", "lateral", "axis_of_input"]

LONGITUDINAL_STATES = ("u", "w", "q", "theta", "u_s", "w_s", "vt", "alpha") + tuple(
    e.name for e in EXTRA_STATES.values() if e.axis == "lon")
LATERAL_STATES = ("v", "p", "r", "phi", "psi", "p_s", "r_s", "beta") + tuple(
    e.name for e in EXTRA_STATES.values() if e.axis == "lat")
LONGITUDINAL_INPUTS = ("thrust", "throttle", "elevator", "speedbrake", "stabilizer", "flaps")
LATERAL_INPUTS = ("aileron", "rudder", "spoiler", "spoilers")
LONGITUDINAL_OUTPUTS = ("alpha", "gamma", "vt", "nz", "h_dot", "nz_p")
LATERAL_OUTPUTS = ("beta", "ny", "ny_p")


def axis_of_input(model: LinearModel, k: int) -> str:
    """``"lon"`` or ``"lat"``: the axis input ``k`` of ``model`` belongs to."""
    name = model.inputs[k]
    if name in LONGITUDINAL_INPUTS:
        return "lon"
    if name in LATERAL_INPUTS or name.startswith("spoiler"):
        return "lat"
    lon = [i for i, s in enumerate(model.states) if _state_axis(s) == "lon"]
    lat = [i for i, s in enumerate(model.states) if _state_axis(s) == "lat"]
    scale = np.abs(np.diag(np.asarray(model.A, dtype=float))) + 1e-12
    col = np.abs(np.asarray(model.B, dtype=float)[:, k]) / scale
    return "lon" if float(np.max(col[lon], initial=0.0)) >= float(np.max(col[lat], initial=0.0)) else "lat"


def _trim_speed(model: LinearModel) -> float | None:
    """The whole model's trim speed, m/s (a block's own x0 may hold none: the mode table needs it)."""
    from jsblin.modes import trim_speed_from_x0

    sub = model.provenance.get("submodel") or {}
    if sub.get("trim_speed_m_s"):
        return sub["trim_speed_m_s"]
    try:
        return trim_speed_from_x0(model.states, model.x0)
    except UsageError:  # states the mode namer does not know
        return None


def _state_axis(name: str) -> str | None:
    """``"lon"``, ``"lat"`` or None: the axis of a state (engine states join their registry
    entry's axis, the longitudinal one: thrust drives u, w and q)."""
    from jsblin.engine_states import is_engine_state

    if name in LONGITUDINAL_STATES:
        return "lon"
    if name in LATERAL_STATES:
        return "lat"
    if is_engine_state(name):
        return next((e.axis for e in EXTRA_STATES.values() if getattr(e, "per_engine", False)), None)
    return None


def _fcs_axes(model: LinearModel) -> dict[int, str]:
    """The axis of each FCS state (``--with fcs``), by index: the one of the inputs that drive it
    (an actuator lag) or, failing those, of the states it is coupled with in A (a washout of r,
    or an actuator behind it: chains are followed). A state coupled with neither stays out."""
    from jsblin.extra_states import is_fcs_state

    # Entries below 1e-6 of their row's largest are the differences' round-off, not a coupling.
    A = np.abs(np.asarray(model.A, dtype=float))
    B = np.abs(np.asarray(model.B, dtype=float))
    row = np.maximum(np.max(A, axis=1), np.max(B, axis=1, initial=0.0)) + 1e-300
    A = np.where(A > 1e-6 * row[:, None], A, 0.0)
    B = np.where(B > 1e-6 * row[:, None], B, 0.0)
    out: dict[int, str] = {}
    todo = [i for i, s in enumerate(model.states) if is_fcs_state(s)]
    for i in todo:
        driven = {axis_of_input(model, k) for k in range(B.shape[1]) if B[i, k] > 0.0}
        if len(driven) == 1:
            out[i] = driven.pop()
    for _ in range(len(todo)):
        for i in todo:
            if i in out:
                continue
            coupled = {out.get(j) or _state_axis(model.states[j]) for j in range(A.shape[0])
                       if j != i and (A[i, j] > 0.0 or A[j, i] > 0.0)} - {None}
            if len(coupled) == 1:
                out[i] = coupled.pop()
    return out


def _block(model: LinearModel, axis: str) -> LinearModel:
    states_of = LONGITUDINAL_STATES if axis == "lon" else LATERAL_STATES
    outputs_of = LONGITUDINAL_OUTPUTS if axis == "lon" else LATERAL_OUTPUTS
    fcs = _fcs_axes(model)
    xs = [i for i, s in enumerate(model.states) if (fcs.get(i) or _state_axis(s)) == axis]
    if not xs:
        raise UsageError(f"the model has no {'longitudinal' if axis == 'lon' else 'lateral'} states "
                         f"({', '.join(states_of[:5])}); it has {', '.join(model.states)}")
    us = [k for k in range(len(model.inputs)) if axis_of_input(model, k) == axis]
    ys = [k for k, o in enumerate(model.outputs) if (o in model.states and model.states.index(o) in xs)
          or o in outputs_of or (o in states_of and o not in model.states)]
    names = [model.states[i] for i in xs]
    ix, iu = np.ix_(xs, xs), np.ix_(xs, us)
    oy, od = np.ix_(ys, xs), np.ix_(ys, us)
    return replace(
        model,
        states=tuple(names), state_units=tuple(model.state_units[i] for i in xs),
        inputs=tuple(model.inputs[k] for k in us), input_units=tuple(model.input_units[k] for k in us),
        x0=np.asarray(model.x0)[xs], u0=np.asarray(model.u0)[us], xdot0=np.asarray(model.xdot0)[xs],
        A=np.asarray(model.A)[ix], B=np.asarray(model.B)[iu],
        A_error=np.asarray(model.A_error)[ix], B_error=np.asarray(model.B_error)[iu],
        steps={k: v for k, v in model.steps.items() if k in names or k in (model.inputs[j] for j in us)},
        outputs=tuple(model.outputs[k] for k in ys), output_units=tuple(model.output_units[k] for k in ys),
        C=model.C[oy], D=model.D[od], y0=model.y0[ys], C_error=model.C_error[oy], D_error=model.D_error[od],
        provenance={**model.provenance, "submodel": {"axis": "longitudinal" if axis == "lon" else "lateral",
                                                     "trim_speed_m_s": _trim_speed(model),
                                                     "of_states": list(model.states),
                                                     "of_inputs": list(model.inputs)}},
    )


def longitudinal(model: LinearModel) -> LinearModel:
    """The longitudinal block: states u, w, q, theta (their stability- or wind-axis forms)
    and the longitudinal extra states (h), the longitudinal inputs, and the outputs
    among the states and alpha, gamma, vt, nz, h_dot, nz_p.

    Raises
    ------
    UsageError
        A model without longitudinal states.
    """
    return _block(model, "lon")


def lateral(model: LinearModel) -> LinearModel:
    """The lateral-directional block: states v, p, r, phi, psi (their stability- or
    wind-axis forms), the lateral inputs (aileron, rudder, spoilers), and the outputs among
    the states and beta, ny, ny_p.

    Raises
    ------
    UsageError
        A model without lateral states.
    """
    return _block(model, "lat")
