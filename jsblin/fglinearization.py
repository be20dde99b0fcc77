"""JSBSim's own linear models (``jsbsim.FGLinearization``) as jsblin models, and back.

FGLinearization (JSBSim's ``src/math/FGStateSpace``) names its 12 states ``Vt, Alpha,
Theta, Q, Beta, Phi, P, Psi, R, Latitude, Longitude, Alt`` in ``ft/s, rad, rad, rad/s,
rad, rad, rad/s, rad, rad/s, rad, rad, ft`` and its inputs ``ThtlCmd, DaCmd, DeCmd,
DrCmd`` (normalized commands); its outputs are the states again. jsblin's wind-axis form
of the same state set is ``vt, alpha, q, theta, beta, p, r, phi, psi`` (SI) and ``h`` [m]
(``--with altitude``); the commands are the generic controls ``throttle, aileron,
elevator, rudder`` [norm].

:func:`from_fglinearization` turns one into a wind-axis :class:`~jsblin.linear.LinearModel`:
states renamed, reordered and converted to SI (``A_si = T A T^-1``, ``B_si = T B``, ``C_si
= T_y C T^-1``), the position states ``Latitude`` and ``Longitude`` left out (nothing in
the airframe's dynamics depends on them but gravity's slight variation, ~2e-4 of A's
largest column entry on the 737, and their rows are the ground track; they are recorded
in ``provenance["fglinearization"]``), and the wind-axis transform recorded so that
``model.to_axes("body")`` gives the body-axis model jsblin makes. :func:`to_fglinearization`
gives FGLinearization's names, order and units back (the two position states as zero rows
and columns). :func:`convert_fgl_states` is what ``jsblin modes --matrix`` uses on a bare
A. Pure math: never imports jsbsim.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from jsblin.errors import UsageError
from jsblin.units import M_PER_FT

__all__ = ["FGL_STATES", "FGL_INPUTS", "is_fgl_state_set", "convert_fgl_states", "from_fglinearization",
           "to_fglinearization"]

FGL_STATES = {
    # FGLinearization's name: (its unit, jsblin's name, SI unit, SI per its unit)
    "Vt": ("ft/s", "vt", "m/s", M_PER_FT),
    "Alpha": ("rad", "alpha", "rad", 1.0),
    "Theta": ("rad", "theta", "rad", 1.0),
    "Q": ("rad/s", "q", "rad/s", 1.0),
    "Beta": ("rad", "beta", "rad", 1.0),
    "Phi": ("rad", "phi", "rad", 1.0),
    "P": ("rad/s", "p", "rad/s", 1.0),
    "Psi": ("rad", "psi", "rad", 1.0),
    "R": ("rad/s", "r", "rad/s", 1.0),
    "Latitude": ("rad", None, "rad", 1.0),
    "Longitude": ("rad", None, "rad", 1.0),
    "Alt": ("ft", "h", "m", M_PER_FT),
}
"""FGLinearization's states, in its order, and what they are in jsblin (None: left out)."""

FGL_INPUTS = {"ThtlCmd": "throttle", "DaCmd": "aileron", "DeCmd": "elevator", "DrCmd": "rudder"}
"""FGLinearization's inputs (normalized commands) and jsblin's generic controls."""

_ORDER = ("vt", "alpha", "q", "theta", "beta", "p", "r", "phi", "psi", "h")
_BY_JSBLIN = {v[1]: k for k, v in FGL_STATES.items() if v[1] is not None}
_BODY = {"vt": "u", "alpha": "w", "beta": "v"}


def is_fgl_state_set(names) -> bool:
    """Whether ``names`` are FGLinearization's state names (all of them known, case as JSBSim
    writes them, and at least one that jsblin's own vocabulary lacks or spells otherwise)."""
    names = [str(n) for n in names]
    return bool(names) and all(n in FGL_STATES for n in names) and any(n != FGL_STATES[n][1] for n in names)


def _check_units(names, units, where: str) -> None:
    if units is None:
        return
    units = [str(u) for u in units]
    if len(units) != len(names):
        raise UsageError(f"{where}: {len(names)} FGLinearization states need as many units; got {len(units)}")
    for n, u in zip(names, units):
        if u != FGL_STATES[n][0]:
            raise UsageError(f"{where}: FGLinearization's {n} is in {FGL_STATES[n][0]}; got {u!r}")


def _plan(names, where: str):
    """(kept indices in jsblin's order, their jsblin names, SI units, scale factors, dropped names)."""
    names = [str(n) for n in names]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise UsageError(f"{where}: state {twice[0]!r} appears twice")
    unknown = [n for n in names if n not in FGL_STATES]
    if unknown:
        raise UsageError(f"{where}: {unknown[0]!r} is not a state of FGLinearization "
                         f"({', '.join(FGL_STATES)})")
    present = {FGL_STATES[n][1]: i for i, n in enumerate(names) if FGL_STATES[n][1] is not None}
    keep = [present[s] for s in _ORDER if s in present]
    new = [FGL_STATES[names[i]][1] for i in keep]
    units = [FGL_STATES[names[i]][2] for i in keep]
    scale = np.array([FGL_STATES[names[i]][3] for i in keep])
    dropped = [n for n in names if FGL_STATES[n][1] is None]
    return keep, new, units, scale, dropped


def convert_fgl_states(names, A, x0=None, units=None, where: str = "<matrix>"):
    """A bare A (and x0) in FGLinearization's states as jsblin's: ``(states, A, x0, dropped)``.

    Parameters
    ----------
    names : sequence of str
        FGLinearization state names (any subset, any order).
    A : array_like, shape (n, n)
    x0 : array_like, shape (n,), optional
    units : sequence of str, optional
        Their units; when given they must be FGLinearization's (``ft/s`` for Vt, ``ft`` for Alt).
    where : str
        The source, for messages.

    Returns
    -------
    (tuple of str, ndarray, ndarray or None, list of str)
        jsblin's names in its order, A in SI (``T A T^-1``), x0 in SI, the states left out
        (Latitude, Longitude).
    """
    _check_units(names, units, where)
    keep, new, _, scale, dropped = _plan(names, where)
    A = np.asarray(A, dtype=float)
    A_si = scale[:, None] * A[np.ix_(keep, keep)] / scale[None, :]
    x_si = None if x0 is None else np.asarray(x0, dtype=float)[keep] * scale
    return tuple(new), A_si, x_si, dropped


def _get(source: Any, *keys: str):
    for key in keys:
        if isinstance(source, Mapping):
            if key in source:
                return source[key]
        elif hasattr(source, key):
            return getattr(source, key)
    return None


def from_fglinearization(source: Any, *, aircraft: str = "", source_name: str = "FGLinearization"):
    """A jsblin :class:`~jsblin.linear.LinearModel` (wind axes) from FGLinearization's model.

    Parameters
    ----------
    source : jsbsim.FGLinearization or mapping
        Anything with FGLinearization's attributes or keys: ``system_matrix``,
        ``input_matrix``, ``output_matrix``, ``feedforward_matrix`` (or ``A, B, C, D``),
        ``x0``, ``u0``, ``y0``, ``x_names``, ``u_names``, ``y_names`` and optionally
        ``x_units``, ``u_units``, ``y_units`` (checked against FGLinearization's).
    aircraft : str
        The aircraft's name, for the model.
    source_name : str
        Where it came from, for messages.

    Returns
    -------
    LinearModel
        States ``vt, alpha, q, theta, beta, p, r, phi, psi`` (and ``h``) in SI, axes
        ``"wind"`` with the transform from body axes recorded (``to_axes("body")`` works);
        inputs jsblin's generic control names [norm]; outputs FGLinearization's, converted
        alike. Error estimates are NaN (FGLinearization gives none).

    Raises
    ------
    UsageError
        Missing matrices or names, unknown names, units other than FGLinearization's, or
        shapes that do not match the names.
    """
    from jsblin.linear import LinearModel, axes_transform, BODY_STATES, BODY_STATE_UNITS

    where = source_name
    A = _get(source, "system_matrix", "A")
    B = _get(source, "input_matrix", "B")
    x_names = _get(source, "x_names", "states")
    u_names = _get(source, "u_names", "inputs")
    if A is None or B is None or x_names is None or u_names is None:
        raise UsageError(f"{where}: an FGLinearization model needs system_matrix, input_matrix, x_names and u_names")
    x_names = [str(n) for n in x_names]
    u_names = [str(n) for n in u_names]
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(len(x_names), len(u_names)) if np.size(B) else np.zeros((len(x_names), 0))
    n = len(x_names)
    if A.shape != (n, n):
        raise UsageError(f"{where}: system_matrix must be {n}x{n} for {n} states; got {A.shape}")
    _check_units(x_names, _get(source, "x_units", "state_units"), where)
    u_units = _get(source, "u_units", "input_units")
    if u_units is not None and any(str(u) != "norm" for u in u_units):
        raise UsageError(f"{where}: FGLinearization's inputs are normalized commands (norm); got {list(u_units)}")
    unknown_u = [u for u in u_names if u not in FGL_INPUTS]
    if unknown_u:
        raise UsageError(f"{where}: {unknown_u[0]!r} is not an input of FGLinearization ({', '.join(FGL_INPUTS)})")
    keep, states, units, scale, dropped = _plan(x_names, where)
    for need in ("vt", "alpha", "beta"):
        if need not in states:
            raise UsageError(f"{where}: the wind-axis model needs FGLinearization's {_BY_JSBLIN[need]}")
    x0_raw = np.asarray(_get(source, "x0") if _get(source, "x0") is not None else np.zeros(n), dtype=float)
    u0 = np.asarray(_get(source, "u0") if _get(source, "u0") is not None else np.zeros(len(u_names)), dtype=float)
    ix = np.ix_(keep, keep)
    A_si = scale[:, None] * A[ix] / scale[None, :]
    B_si = scale[:, None] * B[keep]
    x0 = x0_raw[keep] * scale
    # Outputs: FGLinearization's are its states again; converted the same way.
    C = _get(source, "output_matrix", "C")
    D = _get(source, "feedforward_matrix", "D")
    y_names = [str(s) for s in (_get(source, "y_names", "outputs") or x_names)]
    out: dict[str, Any] = {}
    if C is not None:
        _check_units(y_names, _get(source, "y_units", "output_units"), where)
        ky, ynew, yunits, yscale, _ = _plan(y_names, where)
        C = np.asarray(C, dtype=float).reshape(len(y_names), n)
        D = np.zeros((len(y_names), len(u_names))) if D is None else np.asarray(D, dtype=float).reshape(
            len(y_names), len(u_names))
        y0_raw = _get(source, "y0")
        y0 = None if y0_raw is None else np.asarray(y0_raw, dtype=float)[ky] * yscale
        out = {"outputs": tuple(ynew), "output_units": tuple(yunits),
               "C": yscale[:, None] * C[np.ix_(ky, keep)] / scale[None, :], "D": yscale[:, None] * D[ky],
               "y0": y0, "C_error": np.full((len(ky), len(keep)), np.nan),
               "D_error": np.full((len(ky), len(u_names)), np.nan)}
    # The wind-axis transform from the body states at the trim (jsblin.linear.axes_transform).
    vt, alpha, beta = (float(x0[states.index(s)]) for s in ("vt", "alpha", "beta"))
    body_x0 = []
    body_states, body_units = [], []
    for s, u, val in zip(states, units, x0):
        b = _BODY.get(s, s)
        body_states.append(b)
        body_units.append(dict(zip(BODY_STATES, BODY_STATE_UNITS)).get(b, u))
        body_x0.append(val)
    iu, iw, iv = body_states.index("u"), body_states.index("w"), body_states.index("v")
    body_x0[iu] = vt * math.cos(alpha) * math.cos(beta)
    body_x0[iw] = vt * math.sin(alpha) * math.cos(beta)
    body_x0[iv] = vt * math.sin(beta)
    S, _, _, _ = axes_transform(tuple(body_states), np.array(body_x0), "wind")
    record = {"from": "body", "to": "wind", "S": S.tolist(), "body_states": body_states,
              "body_state_units": body_units, "body_x0": body_x0}
    lost = {nm: float(np.max(np.abs(A[:, x_names.index(nm)]))) for nm in dropped}
    m = len(u_names)
    return LinearModel(
        aircraft=aircraft, states=tuple(states), state_units=tuple(units),
        inputs=tuple(FGL_INPUTS[u] for u in u_names), input_units=("norm",) * m,
        x0=x0, u0=u0, xdot0=np.zeros(len(keep)), A=A_si, B=B_si,
        A_error=np.full((len(keep), len(keep)), np.nan), B_error=np.full((len(keep), m), np.nan),
        axes="wind", points=5,
        provenance={"fglinearization": {"source": where, "x_names": x_names, "u_names": u_names,
                                        "y_names": y_names, "dropped_states": dropped,
                                        "dropped_columns_max_abs": lost},
                    "axes_transform": record},
        **out,
    )


def to_fglinearization(model) -> dict[str, Any]:
    """FGLinearization's form of a model :func:`from_fglinearization` made (or any wind-axis
    model over the same states): ``x_names, x_units, u_names, u_units, y_names, y_units, A, B,
    C, D, x0, u0, y0`` in FGLinearization's order and units, the position states
    (Latitude, Longitude) as zero rows and columns where they were left out.

    Raises
    ------
    UsageError
        A model with states FGLinearization has not (``u``, ``w``, ...: convert it with
        ``to_axes("wind")`` first) or inputs other than the four commands.
    """
    back = {v: k for k, v in FGL_INPUTS.items()}
    rec = model.provenance.get("fglinearization") or {}
    x_names = list(rec.get("x_names") or [k for k in FGL_STATES if FGL_STATES[k][1] in model.states
                                          or FGL_STATES[k][1] is None])
    u_names = [back.get(u) for u in model.inputs]
    if None in u_names:
        raise UsageError(f"FGLinearization's inputs are {', '.join(FGL_INPUTS)}; the model has {', '.join(model.inputs)}")
    for s in model.states:
        if s not in _BY_JSBLIN:
            raise UsageError(f"state {s!r} is not one FGLinearization has; convert the model with to_axes('wind')")

    n = len(x_names)
    pos = {FGL_STATES[nm][1]: k for k, nm in enumerate(x_names) if FGL_STATES[nm][1] is not None}
    scale = np.array([FGL_STATES[nm][3] for nm in x_names])
    sel = [pos[s] for s in model.states]
    A = np.zeros((n, n))
    A[np.ix_(sel, sel)] = np.asarray(model.A)
    A = A / scale[:, None] * scale[None, :]
    B = np.zeros((n, len(u_names)))
    B[sel] = np.asarray(model.B)
    B = B / scale[:, None]
    x0 = np.zeros(n)
    x0[sel] = np.asarray(model.x0)
    x0 = x0 / scale
    y_names = list(rec.get("y_names") or x_names)
    ypos = {FGL_STATES[nm][1]: k for k, nm in enumerate(y_names) if FGL_STATES[nm][1] is not None}
    yscale = np.array([FGL_STATES[nm][3] for nm in y_names])
    C = np.zeros((len(y_names), n))
    D = np.zeros((len(y_names), len(u_names)))
    y0 = np.zeros(len(y_names))
    for k, o in enumerate(model.outputs):
        if o in ypos:
            C[ypos[o], sel] = np.asarray(model.C)[k]
            D[ypos[o]] = np.asarray(model.D)[k]
            y0[ypos[o]] = np.asarray(model.y0)[k]
    C = C / yscale[:, None] * scale[None, :]
    D = D / yscale[:, None]
    y0 = y0 / yscale
    return {"x_names": x_names, "x_units": [FGL_STATES[nm][0] for nm in x_names], "u_names": u_names,
            "u_units": ["norm"] * len(u_names), "y_names": y_names, "y_units": [FGL_STATES[nm][0] for nm in y_names],
            "A": A, "B": B, "C": C, "D": D, "x0": x0, "u0": np.asarray(model.u0, dtype=float), "y0": y0}
