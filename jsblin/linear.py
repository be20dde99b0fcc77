"""The linear perturbation model ``delta x_dot = A delta x + B delta u`` and its files.

States are ordered as TM-78710 Table II (``u, w, q, theta, v, p, r, phi, psi``) in
body axes; :func:`to_axes` gives the stability-axis and (V, alpha, beta) wind forms by
the similarity transform of TM-78710 (``A_D = S^-1 A S``, ``B_D = S^-1 B``).

Files: :func:`save_json` / :func:`load_json` (the ``linear_model.json`` of the CLI
contract), :func:`save_npz` / :func:`load_npz` and :func:`save_mat` / :func:`load_mat`
(MATLAB, via scipy.io). Every format round-trips the matrices bit for bit. Only
numpy is imported here at module level; scipy.io and python-control are imported by
the functions that need them.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from jsblin._json import jsonable
from jsblin._io import write_atomic, write_json_atomic
from jsblin.errors import UsageError

__all__ = [
    "LinearModel",
    "BODY_STATES",
    "BODY_STATE_UNITS",
    "AXES",
    "SCHEMA",
    "axes_transform",
    "to_axes",
    "to_control",
    "model_from_dict",
    "save_json",
    "load_json",
    "save_npz",
    "load_npz",
    "save_mat",
    "load_mat",
]

BODY_STATES = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
BODY_STATE_UNITS = ("m/s", "m/s", "rad/s", "rad", "m/s", "rad/s", "rad/s", "rad", "rad")

AXES = ("body", "stability", "wind")
"""Axis systems :func:`to_axes` knows."""

SCHEMA = "jsblin.linear_model/1"
"""Value of the ``schema`` key written into every model file."""


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A linear perturbation model about a trim point.

    Attributes
    ----------
    aircraft : str
        Aircraft name as given to jsblin (e.g. ``"737"``).
    states, state_units : tuple of str
        State names and units (SI), in the order of the rows of ``A``.
    inputs, input_units : tuple of str
        Input names and units (thrust in N, surfaces in deg), columns of ``B``.
    x0 : ndarray, shape (n,)
        Trim state, SI.
    u0 : ndarray, shape (m,)
        Trim inputs, in ``input_units``.
    xdot0 : ndarray, shape (n,)
        ``f(x0, u0)``: the state derivative left at the trim point, SI.
    A : ndarray, shape (n, n)
        State Jacobian, SI (1/s for like units).
    B : ndarray, shape (n, m)
        Input Jacobian, state-derivative units per input unit.
    A_error, B_error : ndarray
        Estimated absolute error of every entry of ``A`` and ``B`` (same units): the
        spread between the Lagrange formulas / step sizes, TM-78710 p. 9.
    axes : str
        ``"body"``, ``"stability"`` or ``"wind"``.
    points : int
        The Lagrange formula used: 3, 5 or 7.
    steps : dict
        Perturbation used per state and input name, in their units.
    condition : dict
        The flight condition requested and achieved (JSON-ready).
    trim : dict
        ``converged``, ``how``, ``residuals`` and ``properties`` (JSON-ready).
    provenance : dict
        Versions, options (``fcs``, ``step_scale``) and the runtime model used.
    outputs, output_units : tuple of str
        Output names and units, rows of ``C`` and ``D`` (:mod:`jsblin.outputs`): by
        default the states themselves (``C = I``, ``D = 0``); :func:`jsblin.linearize.linearize`
        adds ``alpha, beta, gamma, vt, nz, ny, h_dot``. An output keeps its meaning in
        every axis system (``to_axes`` turns C into ``C S``).
    C : ndarray, shape (k, n)
        ``delta y = C delta x + D delta u``.
    D : ndarray, shape (k, m)
    y0 : ndarray, shape (k,)
        The outputs at the trim.
    C_error, D_error : ndarray
        Estimated absolute errors of C and D (those of A and B carried into the load
        factors; 0 for exact rows).
    """

    aircraft: str
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    inputs: tuple[str, ...]
    input_units: tuple[str, ...]
    x0: np.ndarray
    u0: np.ndarray
    xdot0: np.ndarray
    A: np.ndarray
    B: np.ndarray
    A_error: np.ndarray
    B_error: np.ndarray
    axes: str = "body"
    points: int = 5
    steps: dict[str, float] = field(default_factory=dict)
    condition: dict[str, Any] = field(default_factory=dict)
    trim: dict[str, Any] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)
    outputs: tuple[str, ...] = ()
    output_units: tuple[str, ...] = ()
    C: np.ndarray | None = None
    D: np.ndarray | None = None
    y0: np.ndarray | None = None
    C_error: np.ndarray | None = None
    D_error: np.ndarray | None = None

    def __post_init__(self) -> None:
        n, m = len(self.states), len(self.inputs)
        if self.C is not None and np.shape(self.C)[1:] != (n,) and _only_states(self.C):
            # replace() changed the state set of a model whose outputs were its states: they
            # are the new states (derived outputs would have to be computed again: refused below).
            object.__setattr__(self, "C", None)
        if self.C is None:  # no outputs given: the states themselves
            values = {"outputs": tuple(self.states), "output_units": tuple(self.state_units), "C": np.eye(n),
                      "D": np.zeros((n, m)), "y0": np.asarray(self.x0, dtype=float).copy(),
                      "C_error": np.zeros((n, n)), "D_error": np.zeros((n, m))}
        else:
            k = len(self.outputs)
            values = {"outputs": tuple(self.outputs), "output_units": tuple(self.output_units),
                      "C": np.asarray(self.C, dtype=float),
                      "D": np.zeros((k, m)) if self.D is None else np.asarray(self.D, dtype=float),
                      "y0": np.full(k, np.nan) if self.y0 is None else np.asarray(self.y0, dtype=float),
                      "C_error": np.full((k, n), np.nan) if self.C_error is None else np.asarray(self.C_error, float),
                      "D_error": np.full((k, m), np.nan) if self.D_error is None else np.asarray(self.D_error, float)}
            shapes = {"output_units": (k,), "C": (k, n), "D": (k, m), "y0": (k,), "C_error": (k, n),
                      "D_error": (k, m)}
            for key, shape in shapes.items():
                got = (len(values[key]),) if key == "output_units" else np.shape(values[key])
                if tuple(got) != shape:
                    raise UsageError(f"{key} of a model with {k} outputs, {n} states and {m} inputs must have "
                                     f"shape {shape}; got {tuple(got)} (a model whose states or inputs change "
                                     "needs its outputs again: jsblin.outputs.output_set, or C=None for the states)")
        for key, value in values.items():
            object.__setattr__(self, key, value)

    def __str__(self) -> str:
        return self._render(html_output=False)

    def _repr_html_(self) -> str:
        return self._render(html_output=True)

    def _render(self, html_output: bool) -> str:
        """The model as the command line prints it: names with units, A, B, then C and D
        for the outputs beyond the states."""
        from jsblin._text import matrix_block, render_blocks

        rows = [f"{s}_dot" for s in self.states]
        blocks: list = [
            "\n".join([f"linear model of {self.aircraft}: {self.axes} axes, {self.points}-point Lagrange formula",
                       "states: " + ", ".join(f"{s} [{u}]" for s, u in zip(self.states, self.state_units)),
                       "inputs: " + ", ".join(f"{s} [{u}]" for s, u in zip(self.inputs, self.input_units))]),
            matrix_block("A", self.A, rows, self.states),
            matrix_block("B", self.B, rows, self.inputs),
        ]
        extra = [k for k, name in enumerate(self.outputs) if name not in self.states]
        if extra:
            blocks.append("outputs beyond the states: "
                          + ", ".join(f"{self.outputs[k]} [{self.output_units[k]}]" for k in extra))
            blocks.append(matrix_block("C", self.C[extra], [self.outputs[k] for k in extra], self.states))
            blocks.append(matrix_block("D", self.D[extra], [self.outputs[k] for k in extra], self.inputs))
        return render_blocks(blocks, html_output, separator="\n\n")

    @classmethod
    def from_fglinearization(cls, source, *, aircraft: str = "") -> "LinearModel":
        """A wind-axis model from JSBSim's ``FGLinearization`` (its names and units: Vt in ft/s,
        Alt in ft, ...), SI and jsblin's names (:func:`jsblin.fglinearization.from_fglinearization`)."""
        from jsblin.fglinearization import from_fglinearization

        return from_fglinearization(source, aircraft=aircraft)

    def longitudinal(self) -> "LinearModel":
        """The longitudinal block (u, w, q, theta and the longitudinal extra states, such as
        h) with its own inputs and outputs (:func:`jsblin.submodels.longitudinal`)."""
        from jsblin.submodels import longitudinal

        return longitudinal(self)

    def lateral(self) -> "LinearModel":
        """The lateral-directional block (v, p, r, phi, psi) with its own inputs and outputs
        (:func:`jsblin.submodels.lateral`)."""
        from jsblin.submodels import lateral

        return lateral(self)

    def to_axes(self, axes: str) -> "LinearModel":
        """This model in ``"body"``, ``"stability"`` or ``"wind"`` axes (:func:`to_axes`)."""
        return to_axes(self, axes)

    def to_control(self):
        """A python-control ``StateSpace`` with named signals (:func:`to_control`)."""
        return to_control(self)

    def to_dict(self, extra: dict[str, Any] | None = None) -> dict[str, Any]:
        """The JSON document of a model (DESIGN.md's ``linear_model.json``).

        Keys: ``schema``, ``aircraft``, ``condition``, ``trim``, ``axes``, ``states``,
        ``state_units``, ``inputs``, ``input_units``, ``x0``, ``u0``, ``xdot0``, ``A``,
        ``B``, ``A_error``, ``B_error`` (rows of lists), ``jacobian`` (``points``,
        ``steps``), ``provenance``, ``outputs``, ``output_units``, ``C``, ``D``, ``y0``,
        ``C_error``, ``D_error``, then the keys of ``extra`` (e.g. ``modes``).
        Floats are Python floats (``json`` writes their shortest round-trip repr, so they
        load back bit for bit); NaN and infinities become ``null``.

        Parameters
        ----------
        extra : dict, optional
            More top-level keys; they may not reuse a model key.

        Raises
        ------
        UsageError
            An ``extra`` key that is a model key.
        """
        extra = extra or {}
        clash = sorted(set(extra) & _MODEL_KEYS)
        if clash:
            raise UsageError(f"extra keys must not replace model keys; got {', '.join(clash)}")
        doc: dict[str, Any] = {
            "schema": SCHEMA,
            "aircraft": str(self.aircraft),
            "condition": jsonable(self.condition),
            "trim": jsonable(self.trim),
            "axes": str(self.axes),
            "states": [str(s) for s in self.states],
            "state_units": [str(s) for s in self.state_units],
            "inputs": [str(s) for s in self.inputs],
            "input_units": [str(s) for s in self.input_units],
            "x0": _matrix_list(self.x0),
            "u0": _matrix_list(self.u0),
            "xdot0": _matrix_list(self.xdot0),
            "A": _matrix_list(self.A),
            "B": _matrix_list(self.B),
            "A_error": _matrix_list(self.A_error),
            "B_error": _matrix_list(self.B_error),
            "jacobian": {"points": int(self.points), "steps": jsonable(dict(self.steps))},
            "provenance": jsonable(self.provenance),
            "outputs": [str(s) for s in self.outputs],
            "output_units": [str(s) for s in self.output_units],
            "C": _matrix_list(self.C),
            "D": _matrix_list(self.D),
            "y0": _matrix_list(self.y0),
            "C_error": _matrix_list(self.C_error),
            "D_error": _matrix_list(self.D_error),
        }
        doc.update(jsonable(extra))
        return doc


def _only_states(C) -> bool:
    """Whether every row of C picks one state (the default outputs, or a choice of states)."""
    C = np.asarray(C, dtype=float)
    return C.ndim == 2 and bool(np.all((C == 0.0) | (C == 1.0))) and bool(np.all(C.sum(axis=1) == 1.0))


# --------------------------------------------------------------------------- axes

_STABILITY_NAMES = {"u": ("u_s", "m/s"), "w": ("w_s", "m/s"), "p": ("p_s", "rad/s"), "r": ("r_s", "rad/s")}
_WIND_NAMES = {"u": ("vt", "m/s"), "w": ("alpha", "rad"), "v": ("beta", "rad")}


def _index(states: tuple[str, ...], name: str, axes: str) -> int:
    try:
        return states.index(name)
    except ValueError:
        raise UsageError(f"the {axes}-axis transform needs body state {name!r}; "
                         f"the model has states {', '.join(states)}") from None


def _check_axes(axes: str) -> str:
    if axes not in AXES:
        raise UsageError(f"axes must be one of {', '.join(AXES)}; got {axes!r}")
    return axes


def axes_transform(states: tuple[str, ...] | list[str], x0_body: np.ndarray, axes: str
                   ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...], dict[int, str]]:
    """The similarity transform ``x_b = S x_D`` of TM-78710 at a body-axis trim state.

    Parameters
    ----------
    states : sequence of str
        Body-axis state names (must contain ``u, w`` and ``p, r`` for stability axes,
        ``u, w, v`` for wind axes; other states map to themselves).
    x0_body : ndarray, shape (n,)
        Trim state in body axes, SI.
    axes : {"body", "stability", "wind"}
        Target axes.

    Returns
    -------
    S : ndarray, shape (n, n)
        ``delta x_b = S delta x_D``.
    x0_d : ndarray, shape (n,)
        The trim state in the new variables.
    names : tuple of str
        New state names, in the same positions.
    units : dict of int to str
        New units of the positions whose unit changes.

    Notes
    -----
    Stability axes: body x rotated by the trim angle of attack ``alpha0 =
    atan2(w0, u0)`` about y, so ``u_b = cos(alpha0) u_s - sin(alpha0) w_s`` and
    ``w_b = sin(alpha0) u_s + cos(alpha0) w_s``, and the same for ``(p_b, r_b)`` in
    ``(p_s, r_s)``. S is a rotation (``S^-1 = S^T``); ``x0_d = S^T x0``, so
    ``w_s0 = 0``.

    Wind form: ``(u, w, v)`` replaced, in place, by ``(vt, alpha, beta)`` (m/s, rad,
    rad) with ``u = vt cos(alpha) cos(beta)``, ``w = vt sin(alpha) cos(beta)``,
    ``v = vt sin(beta)``; S is the Jacobian of that map at the trim values (the
    only linear change of variables consistent with the nonlinear one to first
    order); the rates stay body axis. ``x0_d`` holds the trim ``vt0, alpha0, beta0``
    (the nonlinear map of ``x0``, not ``S^-1 x0``). The speed is named ``vt``, not
    ``V``, so that no case-insensitive reader confuses it with the side velocity ``v``.
    """
    states = tuple(states)
    _check_axes(axes)
    x0 = np.asarray(x0_body, dtype=float)
    n = len(states)
    S = np.eye(n)
    names = list(states)
    units: dict[int, str] = {}
    x0_d = x0.copy()
    if axes == "stability":
        iu, iw, ip, ir = (_index(states, s, axes) for s in ("u", "w", "p", "r"))
        alpha0 = math.atan2(x0[iw], x0[iu])
        c, s = math.cos(alpha0), math.sin(alpha0)
        for i, k in ((iu, iw), (ip, ir)):
            S[i, i], S[i, k], S[k, i], S[k, k] = c, -s, s, c
        x0_d = S.T @ x0
        x0_d[iw] = 0.0  # by definition of the stability axes; S.T @ x0 leaves ~1e-16
        for name, (new, unit) in _STABILITY_NAMES.items():
            i = states.index(name)
            names[i], units[i] = new, unit
    elif axes == "wind":
        iu, iw, iv = (_index(states, s, axes) for s in ("u", "w", "v"))
        u, w, v = x0[iu], x0[iw], x0[iv]
        vt = math.sqrt(u * u + v * v + w * w)
        if vt <= 0.0:
            raise UsageError("the wind-axis transform needs a trim speed V > 0 m/s; got 0")
        alpha = math.atan2(w, u)
        beta = math.asin(max(-1.0, min(1.0, v / vt)))
        ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
        # Columns: d(u, w, v)/dV, d/dalpha, d/dbeta, placed at the u, w, v positions.
        S[iu, iu], S[iu, iw], S[iu, iv] = ca * cb, -vt * sa * cb, -vt * ca * sb
        S[iw, iu], S[iw, iw], S[iw, iv] = sa * cb, vt * ca * cb, -vt * sa * sb
        S[iv, iu], S[iv, iw], S[iv, iv] = sb, 0.0, vt * cb
        x0_d[iu], x0_d[iw], x0_d[iv] = vt, alpha, beta
        for name, (new, unit) in _WIND_NAMES.items():
            i = states.index(name)
            names[i], units[i] = new, unit
    return S, x0_d, tuple(names), units


def _to_body(model: LinearModel) -> LinearModel:
    """Undo a stored transform: ``A_b = S A_D S^-1``, from the record :func:`to_axes` keeps."""
    rec = model.provenance.get("axes_transform")
    if not isinstance(rec, dict) or rec.get("from") != "body" or "S" not in rec:
        raise UsageError(f"this {model.axes}-axis model does not record the transform from body axes "
                         "(provenance['axes_transform']); convert from the body-axis model instead")
    S = np.asarray(rec["S"], dtype=float)
    S_inv = np.linalg.inv(S)
    prov = {k: v for k, v in model.provenance.items() if k != "axes_transform"}
    return replace(
        model,
        states=tuple(rec["body_states"]), state_units=tuple(rec["body_state_units"]),
        x0=np.asarray(rec["body_x0"], dtype=float), xdot0=S @ model.xdot0,
        A=S @ model.A @ S_inv, B=S @ model.B,
        A_error=np.abs(S) @ model.A_error @ np.abs(S_inv), B_error=np.abs(S) @ model.B_error,
        axes="body", provenance=prov, C=model.C @ S_inv, C_error=model.C_error @ np.abs(S_inv),
    )


def to_axes(model: LinearModel, axes: str) -> LinearModel:
    """The model in another axis system by TM-78710's similarity transform.

    ``A_D = S^-1 A S``, ``B_D = S^-1 B``, ``xdot0_D = S^-1 xdot0`` with S from
    :func:`axes_transform` at the body-axis trim state. The error estimates are
    propagated conservatively, entry by entry, as ``|S^-1| |A_error| |S|`` and
    ``|S^-1| |B_error|`` (absolute values taken elementwise): a bound on
    ``|S^-1 dA S|`` for any ``dA`` within the body-axis estimates. Eigenvalues are
    unchanged. ``steps`` stay those of the body-axis differentiation. Outputs keep their
    meaning (body ``u`` stays body ``u``): ``C_D = C S``, D unchanged. The result
    records ``S`` and the body-axis names and trim state in
    ``provenance["axes_transform"]``, so it can be converted back or onward.

    Parameters
    ----------
    model : LinearModel
        A body-axis model, or one this function produced.
    axes : {"body", "stability", "wind"}

    Returns
    -------
    LinearModel

    Raises
    ------
    UsageError
        Unknown ``axes``, or a model lacking the states the transform needs.
    """
    _check_axes(axes)
    if model.axes == axes:
        return model
    if model.axes != "body":
        body = _to_body(model)
        return body if axes == "body" else to_axes(body, axes)
    states = tuple(model.states)
    x0 = np.asarray(model.x0, dtype=float)
    S, x0_d, names, new_units = axes_transform(states, x0, axes)
    S_inv = np.linalg.inv(S)
    units = [new_units.get(i, u) for i, u in enumerate(model.state_units)]
    record = {
        "from": "body", "to": axes, "S": S.tolist(),
        "body_states": list(states), "body_state_units": list(model.state_units),
        "body_x0": x0.tolist(),
    }
    A = np.asarray(model.A, dtype=float)
    B = np.asarray(model.B, dtype=float)
    return replace(
        model,
        states=names, state_units=tuple(units), x0=x0_d,
        xdot0=S_inv @ np.asarray(model.xdot0, dtype=float),
        A=S_inv @ A @ S, B=S_inv @ B,
        A_error=np.abs(S_inv) @ np.asarray(model.A_error, dtype=float) @ np.abs(S),
        B_error=np.abs(S_inv) @ np.asarray(model.B_error, dtype=float),
        axes=axes, provenance={**model.provenance, "axes_transform": record},
        C=model.C @ S, C_error=model.C_error @ np.abs(S),
    )


# ------------------------------------------------------------------ python-control

def to_control(model: LinearModel):
    """The model as a python-control ``StateSpace`` with named signals and their units.

    Outputs are the model's (``C``, ``D``, :mod:`jsblin.outputs`: the states, then
    alpha, beta, gamma, vt, nz, ny, h_dot for a linearized aircraft).

    Parameters
    ----------
    model : LinearModel

    Returns
    -------
    control.StateSpace
        Continuous time, ``inputs=model.inputs``, ``outputs=model.outputs``,
        ``states=model.states``, named after the aircraft and axes. Its ``state_units``,
        ``input_units`` and ``output_units`` attributes map every signal name to its unit
        (python-control has no place of its own for units; they do not survive
        interconnection).
    """
    import control  # ~1 s to import: only when asked for

    sys = control.ss(np.asarray(model.A, dtype=float), np.asarray(model.B, dtype=float),
                     np.asarray(model.C, dtype=float), np.asarray(model.D, dtype=float),
                     inputs=list(model.inputs), outputs=list(model.outputs),
                     states=list(model.states), name=f"{model.aircraft}_{model.axes}")
    sys.state_units = dict(zip(model.states, model.state_units))
    sys.input_units = dict(zip(model.inputs, model.input_units))
    sys.output_units = dict(zip(model.outputs, model.output_units))
    return sys


# ------------------------------------------------------------------------- JSON

_REQUIRED = ("aircraft", "states", "state_units", "inputs", "input_units",
             "x0", "u0", "xdot0", "A", "B", "axes", "jacobian")
_OUTPUT_KEYS = ("outputs", "output_units", "C", "D", "y0", "C_error", "D_error")
_MODEL_KEYS = (frozenset(_REQUIRED) | {"schema", "condition", "trim", "A_error", "B_error", "provenance"}
               | frozenset(_OUTPUT_KEYS))


def _matrix_list(a: np.ndarray) -> list:
    return jsonable(np.asarray(a, dtype=float))


def _array(doc: dict, key: str, shape: tuple[int, ...], source: str) -> np.ndarray:
    raw = doc[key]
    try:
        a = np.array(raw, dtype=float)  # null -> NaN
    except (TypeError, ValueError):
        raise UsageError(f"{source}: {key!r} must be numbers; got {str(raw)[:60]}") from None
    if a.size == 0 and np.prod(shape) == 0:
        a = a.reshape(shape)
    if a.shape != shape:
        raise UsageError(f"{source}: {key!r} must have shape {shape}; got {a.shape}")
    return a


def model_from_dict(doc: dict[str, Any], source: str = "<dict>") -> LinearModel:
    """Rebuild a :class:`LinearModel` from :meth:`LinearModel.to_dict`'s document.

    Keys outside the model (``schema``, ``modes``, ...) are ignored. ``A_error`` and
    ``B_error`` may be absent (older or foreign files): they load as NaN. Without
    ``outputs`` (files before issue 15) the outputs are the states.

    Parameters
    ----------
    doc : dict
    source : str
        Where the document came from, for error messages (a file name).

    Raises
    ------
    UsageError
        A missing key (named), or arrays of inconsistent shapes.
    """
    if not isinstance(doc, dict):
        raise UsageError(f"{source}: not a jsblin linear model (expected a JSON object; got {type(doc).__name__})")
    for key in _REQUIRED:
        if key not in doc:
            raise UsageError(f"{source}: not a jsblin linear model (missing key {key!r})")
    jac = doc["jacobian"]
    if not isinstance(jac, dict) or "points" not in jac:
        raise UsageError(f"{source}: not a jsblin linear model (missing key 'jacobian.points')")
    states = tuple(str(s) for s in doc["states"])
    inputs = tuple(str(s) for s in doc["inputs"])
    n, m = len(states), len(inputs)
    if len(doc["state_units"]) != n or len(doc["input_units"]) != m:
        raise UsageError(f"{source}: {n} states and {m} inputs need as many units; got "
                         f"{len(doc['state_units'])} and {len(doc['input_units'])}")
    nan_n, nan_b = np.full((n, n), np.nan), np.full((n, m), np.nan)
    out: dict[str, Any] = {}
    if doc.get("outputs") is not None and "C" in doc:
        names = tuple(str(s) for s in doc["outputs"])
        k = len(names)
        units = tuple(str(s) for s in doc.get("output_units") or ())
        if len(units) != k:
            raise UsageError(f"{source}: {k} outputs need as many output_units; got {len(units)}")
        out = {"outputs": names, "output_units": units, "C": _array(doc, "C", (k, n), source),
               "D": _array(doc, "D", (k, m), source) if "D" in doc else np.zeros((k, m)),
               "y0": _array(doc, "y0", (k,), source) if "y0" in doc else None,
               "C_error": _array(doc, "C_error", (k, n), source) if "C_error" in doc else None,
               "D_error": _array(doc, "D_error", (k, m), source) if "D_error" in doc else None}
    return LinearModel(
        aircraft=str(doc["aircraft"]),
        states=states, state_units=tuple(str(s) for s in doc["state_units"]),
        inputs=inputs, input_units=tuple(str(s) for s in doc["input_units"]),
        x0=_array(doc, "x0", (n,), source), u0=_array(doc, "u0", (m,), source),
        xdot0=_array(doc, "xdot0", (n,), source),
        A=_array(doc, "A", (n, n), source), B=_array(doc, "B", (n, m), source),
        A_error=_array(doc, "A_error", (n, n), source) if "A_error" in doc else nan_n,
        B_error=_array(doc, "B_error", (n, m), source) if "B_error" in doc else nan_b,
        axes=str(doc["axes"]), points=int(jac["points"]),
        steps={str(k): (math.nan if v is None else float(v)) for k, v in (jac.get("steps") or {}).items()},
        condition=dict(doc.get("condition") or {}), trim=dict(doc.get("trim") or {}),
        provenance=dict(doc.get("provenance") or {}), **out,
    )


def save_json(model: LinearModel, path: str | os.PathLike, extra: dict[str, Any] | None = None) -> Path:
    """Write ``model`` (plus ``extra`` keys) as ``linear_model.json``, atomically.

    See :meth:`LinearModel.to_dict` for the document. Returns the path written.
    """
    return write_json_atomic(path, model.to_dict(extra))


def _read_error(path: str | os.PathLike, exc: Exception, what: str) -> UsageError:
    if isinstance(exc, OSError) and exc.strerror:
        return UsageError(f"{os.fspath(path)}: cannot read ({exc.strerror})")
    return UsageError(f"{os.fspath(path)}: cannot read as {what} ({type(exc).__name__}: {exc})")


def load_json(path: str | os.PathLike) -> LinearModel:
    """Read a model written by :func:`save_json`.

    Raises
    ------
    UsageError
        The file is missing, is not JSON, or is not a jsblin model (the message names
        the file and the missing key).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file path (str or os.PathLike), got {type(path).__name__}")
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as exc:
        raise _read_error(path, exc, "JSON") from None
    return model_from_dict(doc, source=os.fspath(path))


# -------------------------------------------------------------------------- NPZ

def _metadata(model: LinearModel) -> str:
    return json.dumps({
        "schema": SCHEMA, "aircraft": str(model.aircraft), "axes": str(model.axes),
        "jacobian": {"points": int(model.points), "steps": jsonable(dict(model.steps))},
        "condition": jsonable(model.condition), "trim": jsonable(model.trim),
        "provenance": jsonable(model.provenance),
    })


def _arrays(model: LinearModel) -> dict[str, np.ndarray]:
    return {
        "A": np.asarray(model.A, dtype=float), "B": np.asarray(model.B, dtype=float),
        "A_error": np.asarray(model.A_error, dtype=float), "B_error": np.asarray(model.B_error, dtype=float),
        "x0": np.asarray(model.x0, dtype=float), "u0": np.asarray(model.u0, dtype=float),
        "xdot0": np.asarray(model.xdot0, dtype=float),
        "C": np.asarray(model.C, dtype=float), "D": np.asarray(model.D, dtype=float),
        "y0": np.asarray(model.y0, dtype=float), "C_error": np.asarray(model.C_error, dtype=float),
        "D_error": np.asarray(model.D_error, dtype=float),
    }


_ARRAY_KEYS = ("A", "B", "A_error", "B_error", "x0", "u0", "xdot0")
_NAME_KEYS = ("states", "state_units", "inputs", "input_units")
# Written since issue 15; optional on reading (older files: the outputs are the states).
_OUTPUT_ARRAYS = ("C", "D", "y0", "C_error", "D_error")
_OUTPUT_NAMES = ("outputs", "output_units")


def save_npz(model: LinearModel, path: str | os.PathLike) -> Path:
    """Write ``model`` as a NumPy ``.npz`` archive, atomically.

    Arrays ``A, B, A_error, B_error, x0, u0, xdot0, C, D, y0, C_error, D_error``
    (float64); ``states, state_units, inputs, input_units, outputs, output_units``
    (unicode arrays); ``metadata``: a JSON string
    with ``schema, aircraft, axes, jacobian, condition, trim, provenance``. Readable
    with ``np.load(path, allow_pickle=False)``.
    """
    arrays = _arrays(model)
    for key in (*_NAME_KEYS, *_OUTPUT_NAMES):
        arrays[key] = np.array([str(s) for s in getattr(model, key)], dtype=str)
    arrays["metadata"] = np.array(_metadata(model))

    def _write(tmp: str) -> None:
        with open(tmp, "wb") as fh:  # a file object: np.savez adds no ".npz" to it
            np.savez(fh, **arrays)

    return write_atomic(path, _write)


def _from_parts(arrays: dict[str, np.ndarray], names: dict[str, list[str]], meta_json: str,
                source: str) -> LinearModel:
    try:
        meta = json.loads(meta_json)
    except ValueError as exc:
        raise UsageError(f"{source}: not a jsblin linear model (bad metadata: {exc})") from None
    doc = {**meta, **names, **arrays}
    return model_from_dict(doc, source=source)


def load_npz(path: str | os.PathLike) -> LinearModel:
    """Read a model written by :func:`save_npz`.

    Raises
    ------
    UsageError
        The file is missing, not an ``.npz``, or not a jsblin model (missing key named).
    """
    source = os.fspath(path)
    try:
        loaded = np.load(path, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise UsageError(f"{source}: not a jsblin linear model (a single .npy array, not an .npz archive)")
        with loaded as z:
            files = set(z.files)
            for key in (*_ARRAY_KEYS, *_NAME_KEYS, "metadata"):
                if key not in files:
                    raise UsageError(f"{source}: not a jsblin linear model (missing key {key!r})")
            arrays = {k: z[k] for k in _ARRAY_KEYS}
            if all(k in files for k in (*_OUTPUT_ARRAYS, *_OUTPUT_NAMES)):
                arrays.update({k: z[k] for k in _OUTPUT_ARRAYS})
            names = {k: [str(s) for s in z[k].tolist()] for k in _NAME_KEYS}
            if "C" in arrays:
                names.update({k: [str(s) for s in z[k].tolist()] for k in _OUTPUT_NAMES})
            meta = str(z["metadata"])
    except UsageError:
        raise
    except (OSError, ValueError) as exc:
        raise _read_error(path, exc, "NPZ") from None
    return _from_parts(arrays, names, meta, source)


# -------------------------------------------------------------------------- MAT

def save_mat(model: LinearModel, path: str | os.PathLike) -> Path:
    """Write ``model`` as a MATLAB ``.mat`` (v5) file via scipy.io, atomically.

    Variables: ``A, B, A_error, B_error, C, D, C_error, D_error`` (double matrices),
    ``x0, u0, xdot0, y0`` (double row vectors), ``states, state_units, inputs,
    input_units, outputs, output_units`` (cell arrays of char), ``aircraft``, ``axes`` (char), ``points`` (double), ``step_names`` (cell),
    ``step_values`` (double row) and ``metadata_json`` (char: the JSON of
    ``schema, aircraft, axes, jacobian, condition, trim, provenance``).
    """
    import scipy.io

    mdict: dict[str, Any] = dict(_arrays(model))
    for key in ("x0", "u0", "xdot0", "y0"):
        mdict[key] = mdict[key].reshape(1, -1)
    for key in (*_NAME_KEYS, *_OUTPUT_NAMES):
        mdict[key] = _cell([str(s) for s in getattr(model, key)])
    mdict["aircraft"] = str(model.aircraft)
    mdict["axes"] = str(model.axes)
    mdict["points"] = float(model.points)
    mdict["step_names"] = _cell([str(k) for k in model.steps])
    mdict["step_values"] = np.array([float(v) for v in model.steps.values()], dtype=float).reshape(1, -1)
    mdict["metadata_json"] = _metadata(model)

    def _write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            scipy.io.savemat(fh, mdict, format="5", do_compression=False, oned_as="row")

    return write_atomic(path, _write)


def _cell(items: list[str]) -> np.ndarray:
    cell = np.empty((1, len(items)), dtype=object)
    for k, s in enumerate(items):
        cell[0, k] = s
    return cell


def _mat_str(x: Any) -> str:
    a = np.asarray(x)
    return "".join(str(c) for c in a.ravel()) if a.size else ""


def load_mat(path: str | os.PathLike) -> LinearModel:
    """Read a model written by :func:`save_mat`.

    Raises
    ------
    UsageError
        The file is missing, not a MAT file, or not a jsblin model (missing key named).
    """
    import scipy.io

    source = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            d = scipy.io.loadmat(fh, squeeze_me=False, chars_as_strings=True)
    except (OSError, ValueError, TypeError, scipy.io.matlab.MatReadError) as exc:
        raise _read_error(path, exc, "MAT") from None
    for key in (*_ARRAY_KEYS, *_NAME_KEYS, "metadata_json"):
        if key not in d:
            raise UsageError(f"{source}: not a jsblin linear model (missing key {key!r})")
    with_outputs = all(k in d for k in (*_OUTPUT_ARRAYS, *_OUTPUT_NAMES))
    names = {k: [_mat_str(c) for c in np.asarray(d[k]).ravel()]
             for k in (*_NAME_KEYS, *(_OUTPUT_NAMES if with_outputs else ()))}
    n, m = len(names["states"]), len(names["inputs"])
    shapes = {"A": (n, n), "B": (n, m), "A_error": (n, n), "B_error": (n, m),
              "x0": (n,), "u0": (m,), "xdot0": (n,)}
    if with_outputs:
        k = len(names["outputs"])
        shapes.update({"C": (k, n), "D": (k, m), "y0": (k,), "C_error": (k, n), "D_error": (k, m)})
    arrays = {}
    for key, shape in shapes.items():
        a = np.asarray(d[key], dtype=float)
        if a.size != int(np.prod(shape)):
            raise UsageError(f"{source}: {key!r} must have shape {shape}; got {a.shape}")
        arrays[key] = a.reshape(shape)
    return _from_parts(arrays, names, _mat_str(d["metadata_json"]), source)
