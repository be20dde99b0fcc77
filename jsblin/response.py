"""Linear against nonlinear time histories: inputs, TM-78710's discrete solution, mismatch.

The linear response is TM-78710 Eq. 12-16, solved as its subroutines COEFF and INTEGRT
do::

    dx[k+1] = e^{Ah} dx[k] + P du[k] + Q du_dot[k] + D xdot0
    x[k]    = x0 + dx[k]

with ``P = A^-1 (e^{Ah} - I) B`` (Eq. 13), ``Q = A^-2 (e^{Ah} - Ah - I) B`` (Eq. 14) and
``D xdot0`` INTEGRT's drift term (``X0DOTH = f(x0, u0) h``), which carries the residual
state derivative left at the trim point. :func:`coeff` computes these either in the
paper's Pade form (``method="pade"``, local truncation error O(h^3))::

    e^{Ah} ~ (I + Ah/2)(I - Ah/2)^-1,   P ~ h (I - Ah/2)^-1 B,   Q ~ (h^2/2)(I + Ah/3) B,
    D = h I

or exactly (``method="exact"``) from one matrix exponential of the augmented block
matrix ``[[A, [B I], 0], [0, 0, I], [0, 0, 0]] h``, whose first block row is
``[e^{Ah}, Phi1 [B I], Phi2 [B I]]`` with ``Phi1 = int_0^h e^{As} ds`` and
``Phi2 = int_0^h e^{As} (h - s) ds``. Neither form inverts ``A``, which is singular for
an aircraft (nothing depends on the heading psi).

:func:`run_response` adds the linear perturbation to a reference trajectory: by default
JSBSim's own run from the trim point without input; ``reference="trim"`` gives Eq. 16 as
written. The two agree now that the trim is steady on JSBSim's round, rotating Earth
(the body turns with the horizon, q = -V/(R + h); see :mod:`jsblin.trim`): a level trim
with q = 0 drifted 3.6e-5 rad/s in theta at the 737's condition VI.

Inputs
------
An input is ``CONTROL:SHAPE:AMPLITUDE[:DURATION][@START]``, added to the trim value of
the control (see :data:`INPUT_GRAMMAR`).
"""

from __future__ import annotations

import math
import re
from contextlib import nullcontext
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, ContextManager, Mapping, Sequence

import numpy as np

from jsblin.errors import JsblinError, UnknownNameError, UsageError
from jsblin.units import RAD_PER_DEG

__all__ = [
    "INPUT_GRAMMAR",
    "SHAPES",
    "INPUT_RATES",
    "REFERENCES",
    "InputSpec",
    "Discretization",
    "ResponseRun",
    "Mismatch",
    "Envelope",
    "parse_input_spec",
    "input_signal",
    "input_rate",
    "coeff",
    "integrt",
    "to_model_inputs",
    "simulate_linear",
    "mismatch",
    "run_mismatch",
    "moving_states",
    "validity_envelope",
    "check_timing",
    "thrust_per_control_unit",
    "run_response",
    "run_responses",
    "format_mismatch",
    "format_envelope",
]

SHAPES = ("doublet", "step", "pulse", "sweep", "csv")
INPUT_RATES = ("backward", "forward", "zero")
REFERENCES = ("unforced", "trim")

_DEFAULT_DURATION_S = {"doublet": 2.0, "pulse": 1.0, "sweep": 20.0}
_DEFAULT_SWEEP_HZ = (0.1, 2.0)

INPUT_GRAMMAR = """\
input specs: CONTROL:SHAPE:AMPLITUDE[:DURATION][@START], added to the control's trim value
  CONTROL    a control of the aircraft (throttle, elevator, aileron, rudder, ...)
  SHAPE      doublet  +AMPLITUDE for DURATION/2, then -AMPLITUDE for DURATION/2 (default 2s)
             step     AMPLITUDE from START on (takes no DURATION)
             pulse    AMPLITUDE for DURATION (default 1s)
             sweep    AMPLITUDE*sin(2*pi*phase), frequency rising linearly from F0 to F1
                      over DURATION (default 20s, 0.1-2 Hz), then zero;
                      CONTROL:sweep:AMPLITUDE:DURATION:F0-F1 sets the range in Hz
             csv=FILE two columns, time (s) and value in the control's unit, an optional
                      header line; linearly interpolated, first and last values held
                      outside the file's times (CONTROL:csv=FILE, no amplitude)
  AMPLITUDE  a number with a unit: deg or rad (surfaces), % (percent of the control's
             range, max - min; for the throttle, percent of full throttle), N (thrust,
             for the throttle, through the model's dT/dthrottle), or a plain number in
             the control's own unit; may be negative
  DURATION   seconds, e.g. 2s, 0.5, 500ms
  START      when the input begins, e.g. @1s (default 0)
  examples   elevator:doublet:0.5deg:2s  aileron:pulse:2deg:1s  throttle:step:5%
             rudder:sweep:1deg:30s:0.2-3@2s  elevator:csv=stick.csv
  several --input may be given; inputs on the same control add."""

_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_NUMBER_RE = re.compile(rf"^\s*({_NUMBER})\s*(.*?)\s*$")
_EPS_S = 1e-9  # sample times k*h land a hair either side of an edge; this decides them


@dataclass(frozen=True)
class InputSpec:
    """One parsed input: a shape on one control, in the control's unit.

    Attributes
    ----------
    text : str
        The spec as given.
    control : str
        Control name (one of the session's controls).
    unit : str
        The control's unit (``"deg"``, ``"norm"``, ...); ``amplitude`` is in it.
    shape : str
        One of :data:`SHAPES`.
    amplitude : float
        Peak perturbation in ``unit``; for ``csv``, a scale factor on the file's values
        (1.0 as parsed).
    duration_s : float or None
        Length of the shape, s; None for ``step`` and ``csv``.
    start_s : float
        Time the shape begins, s.
    f0_hz, f1_hz : float or None
        Sweep frequency range, Hz; None for other shapes.
    csv_path : str or None
        The file a ``csv`` input came from.
    csv_t_s, csv_value : tuple of float or None
        The file's times (s, strictly increasing) and values (``unit``).
    """

    text: str
    control: str
    unit: str
    shape: str
    amplitude: float
    duration_s: float | None = None
    start_s: float = 0.0
    f0_hz: float | None = None
    f1_hz: float | None = None
    csv_path: str | None = None
    csv_t_s: tuple[float, ...] | None = None
    csv_value: tuple[float, ...] | None = None

    def scaled(self, factor: float) -> "InputSpec":
        """The same input with its amplitude multiplied by ``factor`` (dimensionless)."""
        return replace(self, amplitude=self.amplitude * float(factor))

    def signal(self, t_s: np.ndarray) -> np.ndarray:
        """The perturbation at times ``t_s`` (s), in ``unit``."""
        t = np.asarray(t_s, dtype=float)
        tau = t - self.start_s
        on = tau >= -_EPS_S
        if self.shape == "step":
            return np.where(on, self.amplitude, 0.0)
        if self.shape == "csv":
            values = np.interp(t, np.asarray(self.csv_t_s), np.asarray(self.csv_value))
            return self.amplitude * values
        d = float(self.duration_s)
        inside = on & (tau < d - _EPS_S)
        if self.shape == "pulse":
            return np.where(inside, self.amplitude, 0.0)
        if self.shape == "doublet":
            first = tau < d / 2.0 - _EPS_S
            return np.where(inside, np.where(first, self.amplitude, -self.amplitude), 0.0)
        if self.shape == "sweep":
            f0, f1 = float(self.f0_hz), float(self.f1_hz)
            tt = np.clip(tau, 0.0, d)
            phase = f0 * tt + (f1 - f0) * tt**2 / (2.0 * d)
            return np.where(inside, self.amplitude * np.sin(2.0 * math.pi * phase), 0.0)
        raise UsageError(f"input shape must be one of {', '.join(SHAPES)}, got {self.shape!r}")


@dataclass(frozen=True, eq=False)
class Discretization:
    """Coefficients of the discrete linear solution (TM-78710 COEFF).

    Attributes
    ----------
    eah : ndarray, shape (n, n)
        ``e^{Ah}`` (or its Pade approximation).
    p : ndarray, shape (n, m)
        ``A^-1 (e^{Ah} - I) B``: multiplies ``du[k]`` (state units per input unit).
    q : ndarray, shape (n, m)
        ``A^-2 (e^{Ah} - Ah - I) B``: multiplies ``du_dot[k]`` (state units per input
        unit per second).
    drift : ndarray, shape (n, n)
        Multiplies the trim residual ``xdot0`` (s): ``h I`` in the Pade form, as INTEGRT's
        ``X0DOTH``; ``int_0^h e^{As} ds`` in the exact form.
    h_s : float
        Step, s.
    method : str
        ``"pade"`` or ``"exact"``.
    """

    eah: np.ndarray
    p: np.ndarray
    q: np.ndarray
    drift: np.ndarray
    h_s: float
    method: str


@dataclass(frozen=True, eq=False)
class ResponseRun:
    """Nonlinear and linear time histories of the same input from the same trim point.

    Attributes
    ----------
    t_s : ndarray, shape (N,)
        Sample times, s (step ``dt_s``).
    states, state_units : tuple of str
        State names and SI units, columns of the state arrays.
    x_nonlinear : ndarray, shape (N, n)
        JSBSim's states with the input, SI; row 0 is the trim state.
    x_reference : ndarray, shape (N, n)
        The trajectory the linear model perturbs: JSBSim's run from the trim point
        without input (``reference="unforced"``), or the trim state at every sample
        (``reference="trim"``).
    dx_linear : ndarray, shape (N, n)
        The linear model's perturbation ``dx(t)`` (TM-78710 Eq. 12), SI.
    x_linear : ndarray, shape (N, n)
        The linear prediction compared with ``x_nonlinear``:
        ``x_reference + dx_linear``; with ``reference="trim"`` this is Eq. 16,
        ``x0 + dx``.
    reference : str
        ``"unforced"`` or ``"trim"``, see :data:`REFERENCES`.
    controls, control_units : tuple of str
        Control names and units, columns of ``u`` and ``du``.
    u : ndarray, shape (N, m)
        Control values applied (trim plus input), control units; ``u[k]`` acts during
        step k.
    du : ndarray, shape (N, m)
        The input: ``u`` minus the trim controls.
    inputs : tuple of InputSpec
        The inputs applied.
    method : str
        Discretization of the linear solution, ``"pade"`` or ``"exact"``.
    input_rate : str
        How ``du_dot`` was formed, one of :data:`INPUT_RATES`.
    dt_s : float
        Step, s.
    aircraft : str
        Aircraft name.
    """

    t_s: np.ndarray
    states: tuple[str, ...]
    state_units: tuple[str, ...]
    x_nonlinear: np.ndarray
    x_reference: np.ndarray
    dx_linear: np.ndarray
    x_linear: np.ndarray
    reference: str
    controls: tuple[str, ...]
    control_units: tuple[str, ...]
    u: np.ndarray
    du: np.ndarray
    inputs: tuple[InputSpec, ...]
    method: str
    input_rate: str
    dt_s: float
    aircraft: str = ""

    def _columns(self) -> list[tuple[str, np.ndarray]]:
        cols = [("time_s", self.t_s)]
        for j, s in enumerate(self.states):
            cols += [(f"{s}_nonlinear", self.x_nonlinear[:, j]), (f"{s}_linear", self.x_linear[:, j])]
        cols += [(f"{c}_{u}", self.u[:, i]) for i, (c, u) in enumerate(zip(self.controls, self.control_units))]
        cols += [(f"{s}_reference", self.x_reference[:, j]) for j, s in enumerate(self.states)]
        return cols

    def to_dict(self) -> dict[str, Any]:
        """The run as JSON-ready data: what it is (``aircraft``, ``inputs``, ``method``,
        ``input_rate``, ``reference``, ``dt_s``) and ``columns``, the columns of :meth:`to_csv`."""
        return {"aircraft": self.aircraft, "inputs": [s.text for s in self.inputs], "method": self.method,
                "input_rate": self.input_rate, "reference": self.reference, "dt_s": self.dt_s,
                "columns": {name: [float(v) for v in col] for name, col in self._columns()}}

    def to_csv(self) -> str:
        """``response.csv``: ``time_s``, ``<state>_nonlinear`` and ``<state>_linear`` per state,
        the controls (``<control>_<unit>``), then ``<state>_reference``; SI, 10 digits."""
        cols = self._columns()
        table = np.column_stack([c for _, c in cols])
        lines = [",".join(name for name, _ in cols)]
        lines += [",".join(f"{v:.10g}" for v in row) for row in table]
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Mismatch:
    """How far the linear response is from the nonlinear one for one state.

    Attributes
    ----------
    state, unit : str
        State name and SI unit.
    rms : float
        Root mean square of ``x_linear - x_nonlinear`` over the run, ``unit``.
    peak : float
        Largest ``|x_linear - x_nonlinear|``, ``unit``.
    excursion : float
        Largest ``|x_nonlinear - x_reference|``: how far the input moved JSBSim's state
        from the reference trajectory (by default its own first value), ``unit``.
    normalized_rms, normalized_peak : float
        ``rms / excursion`` and ``peak / excursion`` (dimensionless); NaN when the state
        did not move.
    """

    state: str
    unit: str
    rms: float
    peak: float
    excursion: float
    normalized_rms: float
    normalized_peak: float

    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict (NaN stays NaN)."""
        return {f: getattr(self, f) for f in self.__dataclass_fields__}


@dataclass(frozen=True, eq=False)
class Envelope:
    """Normalized mismatch against input amplitude, and where it passes a threshold.

    Attributes
    ----------
    scales : tuple of float
        Amplitude factors applied to every input, increasing (dimensionless).
    inputs : tuple of str
        The base input specs the factors multiply.
    states : tuple of str
        State names, columns of ``normalized_rms``.
    normalized_rms, normalized_peak : ndarray, shape (len(scales), len(states))
        Mismatch per amplitude and state (see :class:`Mismatch`).
    threshold : float
        The normalized RMS that marks the end of the linear range (e.g. 0.10).
    limit_scale : tuple of float
        Per state, the amplitude factor where the normalized RMS first rises through
        ``threshold``, interpolated log-log between the bracketing runs; NaN when it
        stays below at every amplitude (status ``"holds"``) or is above already at the
        smallest (``"fails"``).
    status : tuple of str
        Per state: ``"holds"``, ``"crosses"``, ``"fails"`` or ``"still"`` (the state
        did not move, so no mismatch can be normalized).
    """

    scales: tuple[float, ...]
    inputs: tuple[str, ...]
    states: tuple[str, ...]
    normalized_rms: np.ndarray
    normalized_peak: np.ndarray
    threshold: float
    limit_scale: tuple[float, ...]
    status: tuple[str, ...]

    def to_dict(self) -> dict[str, Any]:
        """The fields as a JSON-ready dict, the arrays as lists of rows (one per scale)."""
        return {"scales": list(self.scales), "inputs": list(self.inputs), "states": list(self.states),
                "normalized_rms": self.normalized_rms.tolist(), "normalized_peak": self.normalized_peak.tolist(),
                "threshold": self.threshold, "limit_scale": list(self.limit_scale), "status": list(self.status)}

    def to_csv(self) -> str:
        """``envelope.csv``: ``scale``, then ``<state>_normalized_rms`` and ``<state>_normalized_peak``."""
        lines = ["scale," + ",".join(f"{s}_normalized_rms,{s}_normalized_peak" for s in self.states)]
        for i, scale in enumerate(self.scales):
            vals = []
            for j in range(len(self.states)):
                vals += [self.normalized_rms[i, j], self.normalized_peak[i, j]]
            lines.append(f"{scale:g}," + ",".join(f"{v:.6g}" for v in vals))
        return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- input specs


def _parse_time(text: str, what: str, spec: str) -> float:
    m = _NUMBER_RE.match(text)
    unit = m.group(2).lower() if m else None
    if m is None or unit not in ("", "s", "ms"):
        raise UsageError(f"--input {spec!r}: {what} must be a time such as 2s, 0.5 or 500ms, got {text!r}")
    value = float(m.group(1)) * (1e-3 if unit == "ms" else 1.0)
    if not math.isfinite(value):
        raise UsageError(f"--input {spec!r}: {what} must be finite, got {text!r}")
    return value


def _amplitude_in_control_unit(text: str, control: Any, spec: str,
                               newton_per_unit: Mapping[str, float] | None) -> float:
    m = _NUMBER_RE.match(text)
    if m is None:
        raise UsageError(f"--input {spec!r}: AMPLITUDE must be a number with an optional unit "
                         f"(deg, rad, %, N or {control.unit}), got {text!r}")
    value = float(m.group(1))
    unit = m.group(2)
    own = str(control.unit)
    if not math.isfinite(value):
        raise UsageError(f"--input {spec!r}: AMPLITUDE must be finite, got {text!r}")
    if unit == "" or unit == own:
        return value
    low = unit.lower()
    if low in ("deg", "rad") and own in ("deg", "rad"):
        if low == own:
            return value
        return value / RAD_PER_DEG if low == "rad" else value * RAD_PER_DEG
    if unit == "%":
        lo, hi = getattr(control, "min", None), getattr(control, "max", None)
        if lo is None or hi is None or not (float(hi) > float(lo)):
            raise UsageError(f"--input {spec!r}: % needs the range of {control.name}, which is unknown; "
                             f"give the amplitude in {own}")
        return value / 100.0 * (float(hi) - float(lo))
    if unit in ("N", "n"):
        if own == "N":
            return value
        factor = (newton_per_unit or {}).get(control.name)
        if factor is None or not (abs(float(factor)) > 0.0):
            raise UsageError(f"--input {spec!r}: an amplitude in N needs {control.name}'s thrust per "
                             f"{own}, which the model does not give; use {own} or %")
        return value / float(factor)
    allowed = ["deg", "rad"] if own in ("deg", "rad") else []
    allowed += ["%", "N" if (own == "N" or (newton_per_unit or {}).get(control.name)) else None, own,
                "a plain number"]
    raise UsageError(f"--input {spec!r}: unit {unit!r} does not apply to {control.name} ({own}); "
                     f"allowed: {', '.join(a for a in allowed if a)}")


def _read_input_csv(path_text: str, spec: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    path = Path(path_text).expanduser()
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise UsageError(f"--input {spec!r}: cannot read {path_text!r}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise UsageError(f"--input {spec!r}: {path_text!r} is not a UTF-8 text CSV (byte {exc.start} is "
                         f"0x{exc.object[exc.start]:02x}); allowed: lines of TIME,VALUE") from None
    times: list[float] = []
    values: list[float] = []
    first_row = True
    for lineno, raw in enumerate(lines, start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.replace(";", ",").split(",")]
        if len(cells) == 1:
            cells = line.split()
        try:
            t, v = float(cells[0]), float(cells[1])
        except (ValueError, IndexError):
            if first_row:
                first_row = False
                continue  # a header line
            raise UsageError(f"{path_text}:{lineno}: input CSV rows must be 'time_s,value', "
                             f"got {raw.strip()!r}") from None
        first_row = False
        if not (math.isfinite(t) and math.isfinite(v)):
            raise UsageError(f"{path_text}:{lineno}: time and value must be finite, got {raw.strip()!r}")
        if times and not t > times[-1]:
            raise UsageError(f"{path_text}:{lineno}: times must increase strictly, got {t:g} s after {times[-1]:g} s")
        times.append(t)
        values.append(v)
    if len(times) < 1:
        raise UsageError(f"--input {spec!r}: {path_text} holds no 'time_s,value' rows")
    return tuple(times), tuple(values)


def parse_input_spec(text: str, controls: Sequence[Any], *,
                     newton_per_unit: Mapping[str, float] | None = None) -> InputSpec:
    """Parse ``CONTROL:SHAPE:AMPLITUDE[:DURATION][@START]`` (see :data:`INPUT_GRAMMAR`).

    Parameters
    ----------
    text : str
        The spec, e.g. ``"elevator:doublet:0.5deg:2s"``.
    controls : sequence
        The session's controls: objects with ``name``, ``unit``, ``min`` and ``max``.
    newton_per_unit : mapping, optional
        Thrust per control unit (N per unit) for controls that produce thrust, so that
        ``throttle:step:2000N`` can be converted; from the linear model's input map.

    Returns
    -------
    InputSpec

    Raises
    ------
    UsageError
        One line naming what is wrong, what is allowed and what came.
    UnknownNameError
        For a control the aircraft does not have.
    """
    from jsblin._args import check_text

    check_text(text, "text")
    spec = text.strip()
    body, start_s = spec, 0.0
    m = re.match(r"^(.*)@([^@:]+)$", spec)
    if m is not None:
        try:
            start_s = _parse_time(m.group(2), "START", spec)
            body = m.group(1)
        except UsageError:
            if ":csv=" not in spec:
                raise
            # an '@' inside a file name, not a start time
    parts = body.split(":", 1)
    if len(parts) < 2 or not parts[0] or not parts[1]:
        raise UsageError(f"--input must be CONTROL:SHAPE:AMPLITUDE[:DURATION], got {text!r}")
    name = parts[0].strip()
    by_name = {c.name: c for c in controls}
    if name not in by_name:
        raise UnknownNameError(f"--input {spec!r}: unknown control {name!r}; "
                               f"the controls are {', '.join(by_name) or '(none)'}")
    control = by_name[name]
    rest = parts[1]
    if start_s < 0.0:
        raise UsageError(f"--input {spec!r}: START must be >= 0 s, got {start_s:g} s")
    if rest.startswith("csv="):
        path_text = rest[len("csv="):]
        if not path_text:
            raise UsageError(f"--input {spec!r}: csv= needs a file, e.g. {name}:csv=input.csv")
        t_s, v = _read_input_csv(path_text, spec)
        return InputSpec(text=spec, control=name, unit=str(control.unit), shape="csv", amplitude=1.0,
                         start_s=start_s, csv_path=path_text,
                         csv_t_s=tuple(t + start_s for t in t_s), csv_value=v)
    fields = rest.split(":")
    shape = fields[0].strip().lower()
    if shape not in SHAPES or shape == "csv":
        raise UsageError(f"--input {spec!r}: SHAPE must be doublet, step, pulse, sweep or csv=FILE, "
                         f"got {fields[0]!r}")
    max_fields = {"step": 2, "doublet": 3, "pulse": 3, "sweep": 4}[shape]
    if len(fields) < 2 or not fields[1].strip():
        raise UsageError(f"--input {spec!r}: {shape} needs an AMPLITUDE, e.g. {name}:{shape}:1{control.unit}")
    if len(fields) > max_fields:
        what = {"step": "a step takes no DURATION (a pulse has one)",
                "doublet": "a doublet takes AMPLITUDE[:DURATION]",
                "pulse": "a pulse takes AMPLITUDE[:DURATION]",
                "sweep": "a sweep takes AMPLITUDE[:DURATION[:F0-F1]]"}[shape]
        raise UsageError(f"--input {spec!r}: {what}, got {len(fields) - 1} fields after {shape}")
    amplitude = _amplitude_in_control_unit(fields[1], control, spec, newton_per_unit)
    duration_s = None
    if shape != "step":
        duration_s = (_parse_time(fields[2], "DURATION", spec) if len(fields) > 2 and fields[2].strip()
                      else _DEFAULT_DURATION_S[shape])
        if not duration_s > 0.0:
            raise UsageError(f"--input {spec!r}: DURATION must be > 0 s, got {duration_s:g} s")
    f0 = f1 = None
    if shape == "sweep":
        f0, f1 = _DEFAULT_SWEEP_HZ
        if len(fields) > 3:
            fm = re.match(r"^\s*(\d+\.?\d*|\.\d+)\s*-\s*(\d+\.?\d*|\.\d+)\s*(?:hz)?\s*$", fields[3], re.I)
            if fm is None:
                raise UsageError(f"--input {spec!r}: the sweep range must be F0-F1 in Hz, e.g. 0.1-2, "
                                 f"got {fields[3]!r}")
            f0, f1 = float(fm.group(1)), float(fm.group(2))
            if not (0.0 <= f0 and f1 > 0.0):
                raise UsageError(f"--input {spec!r}: sweep frequencies must be >= 0 Hz and F1 > 0, "
                                 f"got {f0:g}-{f1:g} Hz")
    return InputSpec(text=spec, control=name, unit=str(control.unit), shape=shape, amplitude=amplitude,
                     duration_s=duration_s, start_s=start_s, f0_hz=f0, f1_hz=f1)


def input_signal(specs: Sequence[InputSpec], controls: Sequence[Any], t_s: np.ndarray) -> np.ndarray:
    """The control perturbations of ``specs`` sampled at ``t_s``.

    Parameters
    ----------
    specs : sequence of InputSpec
        Inputs; several on one control add.
    controls : sequence
        Controls (objects with ``name``, or plain names), fixing the column order.
    t_s : ndarray, shape (N,)
        Sample times, s.

    Returns
    -------
    ndarray, shape (N, m)
        ``du``, in each control's unit.
    """
    names = [getattr(c, "name", c) for c in controls]
    t = np.asarray(t_s, dtype=float)
    du = np.zeros((t.size, len(names)))
    for spec in specs:
        if spec.control not in names:
            raise UnknownNameError(f"input {spec.text!r}: control {spec.control!r} is not one of "
                                   f"{', '.join(names)}")
        du[:, names.index(spec.control)] += spec.signal(t)
    return du


def input_rate(du: np.ndarray, h_s: float, kind: str = "backward") -> np.ndarray:
    """The input rate ``du_dot[k]`` that multiplies Q in TM-78710 Eq. 12.

    Parameters
    ----------
    du : ndarray, shape (N, m)
        Input perturbations at the sample times.
    h_s : float
        Step, s.
    kind : {"backward", "forward", "zero"}
        ``backward``: TM-78710 Eq. 15, ``(du[k] - du[k-1]) / h`` with ``du[-1] = 0``
        (causal; the input extrapolated linearly over each step). ``forward``:
        ``(du[k+1] - du[k]) / h``, the input interpolated linearly between samples.
        ``zero``: the input held over each step (zero-order hold), as a simulation that
        sets ``u[k]`` for step k applies it.

    Returns
    -------
    ndarray, shape (N, m)
        Input units per second.
    """
    du = np.asarray(du, dtype=float)
    if kind == "zero":
        return np.zeros_like(du)
    if kind == "backward":
        prev = np.vstack([np.zeros((1, du.shape[1])), du[:-1]])
        return (du - prev) / h_s
    if kind == "forward":
        nxt = np.vstack([du[1:], du[-1:]])
        return (nxt - du) / h_s
    raise UsageError(f"input rate must be one of {', '.join(INPUT_RATES)}, got {kind!r}")


# ---------------------------------------------------------------- COEFF and INTEGRT


def coeff(A: np.ndarray, B: np.ndarray, h_s: float, method: str = "pade") -> Discretization:
    """TM-78710 subroutine COEFF: ``e^{Ah}``, P and Q for the step ``h_s``.

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix, 1/s. May be singular.
    B : ndarray, shape (n, m)
        Input matrix.
    h_s : float
        Integration step, s (> 0).
    method : {"pade", "exact"}
        ``pade``: COEFF as listed in Appendix A, ``e^{Ah} ~ (I + Ah/2)(I - Ah/2)^-1``,
        ``P = h (I - Ah/2)^-1 B``, ``Q = (h^2/2)(I + Ah/3) B``, drift ``h I``.
        ``exact``: ``scipy.linalg.expm`` of the augmented block matrix.

    Returns
    -------
    Discretization
    """
    from scipy.linalg import expm, solve

    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n, m = B.shape
    h = float(h_s)
    if not (h > 0.0 and math.isfinite(h)):
        raise UsageError(f"the integration step must be a positive number of seconds, got {h_s!r}")
    eye = np.eye(n)
    if method == "pade":
        w = eye - A * (h / 2.0)
        # (I + Ah/2) and (I - Ah/2)^-1 commute, so solving W X = (I + Ah/2) gives EAH.
        eah = solve(w, eye + A * (h / 2.0))
        p = h * solve(w, B)
        q = (h * h / 2.0) * B + (h**3 / 6.0) * (A @ B)
        drift = h * eye
    elif method == "exact":
        bx = np.hstack([B, eye])
        k = m + n
        big = np.zeros((n + 2 * k, n + 2 * k))
        big[:n, :n] = A
        big[:n, n:n + k] = bx
        big[n:n + k, n + k:] = np.eye(k)
        e = expm(big * h)
        eah = e[:n, :n]
        phi1_bx = e[:n, n:n + k]
        phi2_bx = e[:n, n + k:]
        p, drift = phi1_bx[:, :m], phi1_bx[:, m:]
        q = phi2_bx[:, :m]
    else:
        raise UsageError(f"discretization method must be 'pade' or 'exact', got {method!r}")
    return Discretization(eah=eah, p=p, q=q, drift=drift, h_s=h, method=method)


def integrt(disc: Discretization, x0: np.ndarray, xdot0: np.ndarray | None, du: np.ndarray,
            du_dot: np.ndarray | None = None, dx_start: np.ndarray | None = None) -> np.ndarray:
    """TM-78710 subroutine INTEGRT run over a whole input sequence (Eq. 12 and 16).

    ``dx[k+1] = eah dx[k] + p du[k] + q du_dot[k] + drift xdot0``, ``x[k] = x0 + dx[k]``.

    Parameters
    ----------
    disc : Discretization
        From :func:`coeff`.
    x0 : ndarray, shape (n,)
        The state the model was linearized about, SI.
    xdot0 : ndarray, shape (n,) or None
        ``f(x0, u0)``, the state derivative left at that point (INTEGRT's ``X0DOTH / H``);
        None for zero.
    du : ndarray, shape (N, m)
        Input perturbations ``u[k] - u0``, input units.
    du_dot : ndarray, shape (N, m), optional
        Input rates (input units per second); None for zero. See :func:`input_rate`.
    dx_start : ndarray, shape (n,), optional
        Initial perturbation ``dx[0]`` (default zero: start at ``x0``).

    Returns
    -------
    ndarray, shape (N, n)
        States ``x[k]``; row 0 is ``x0 + dx_start``; row k+1 follows from ``du[k]``.
    """
    x0 = np.asarray(x0, dtype=float)
    du = np.asarray(du, dtype=float).reshape(len(du), -1)
    n_steps = du.shape[0]
    # Everything that does not depend on dx is summed for all steps at once.
    forcing = du @ disc.p.T
    if du_dot is not None:
        forcing = forcing + np.asarray(du_dot, dtype=float).reshape(du.shape) @ disc.q.T
    if xdot0 is not None:
        forcing = forcing + disc.drift @ np.asarray(xdot0, dtype=float)
    dx = np.empty((n_steps, x0.size))
    dx[0] = 0.0 if dx_start is None else np.asarray(dx_start, dtype=float)
    eah_t = disc.eah.T
    for k in range(n_steps - 1):
        dx[k + 1] = dx[k] @ eah_t + forcing[k]
    return x0 + dx


def to_model_inputs(model: Any, controls: Sequence[Any], du_control: np.ndarray) -> np.ndarray:
    """Convert control perturbations into the linear model's input perturbations.

    Uses ``model.provenance["input_map"]`` = ``{input: {"control": name,
    "per_control_unit": factor}}`` (e.g. thrust in N per unit throttle); an input
    missing from the map is taken as the control of the same name, factor 1.

    Parameters
    ----------
    model : LinearModel
    controls : sequence
        Controls (objects with ``name`` or plain names), the columns of ``du_control``.
    du_control : ndarray, shape (N, len(controls))
        In control units.

    Returns
    -------
    ndarray, shape (N, len(model.inputs))
        In the model's input units.
    """
    names = [getattr(c, "name", c) for c in controls]
    du_control = np.asarray(du_control, dtype=float)
    imap = dict((getattr(model, "provenance", None) or {}).get("input_map", {}) or {})
    out = np.zeros((du_control.shape[0], len(model.inputs)))
    used = set()
    for j, inp in enumerate(model.inputs):
        entry = imap.get(inp, {"control": inp, "per_control_unit": 1.0})
        ctl = entry.get("control", inp)
        if ctl not in names:
            continue
        used.add(ctl)
        out[:, j] = float(entry.get("per_control_unit", 1.0)) * du_control[:, names.index(ctl)]
    for i, ctl in enumerate(names):
        if ctl not in used and np.any(du_control[:, i] != 0.0):
            raise UnknownNameError(f"control {ctl!r} is not an input of the linear model; "
                                   f"its inputs are {', '.join(model.inputs)}")
    return out


def simulate_linear(model: Any, du_model_inputs: np.ndarray, dt_s: float, method: str = "exact",
                    input_rate_kind: str = "zero", drift: bool = True) -> np.ndarray:
    """Linear response of ``model`` to input perturbations, TM-78710 Eq. 12-16.

    Parameters
    ----------
    model : LinearModel
        Uses ``A``, ``B``, ``x0`` and ``xdot0``.
    du_model_inputs : ndarray, shape (N, m)
        Perturbations of the model's inputs at each sample, in ``model.input_units``.
    dt_s : float
        Step h, s.
    method : {"exact", "pade"}
        See :func:`coeff`.
    input_rate_kind : {"zero", "backward", "forward"}
        How ``du_dot`` is formed, see :func:`input_rate`.
    drift : bool
        Include INTEGRT's ``xdot0 h`` term (the motion the trim residual drives).

    Returns
    -------
    ndarray, shape (N, n)
        ``x(t) = x0 + dx(t)``, SI.
    """
    disc = coeff(model.A, model.B, dt_s, method)
    du = np.asarray(du_model_inputs, dtype=float)
    rate = input_rate(du, dt_s, input_rate_kind)
    xdot0 = getattr(model, "xdot0", None) if drift else None
    return integrt(disc, np.asarray(model.x0, dtype=float), xdot0, du, rate)


# ---------------------------------------------------------------- comparison


def mismatch(t_s: np.ndarray, x_nl: np.ndarray, x_lin: np.ndarray, states: Sequence[str],
             units: Sequence[str] | None = None, x_ref: np.ndarray | None = None) -> tuple[Mismatch, ...]:
    """RMS and peak difference per state, normalized by the nonlinear excursion.

    Parameters
    ----------
    t_s : ndarray, shape (N,)
        Sample times, s (uniform; the RMS is over samples).
    x_nl, x_lin : ndarray, shape (N, n)
        Nonlinear and linear states.
    states : sequence of str
        Names of the n columns.
    units : sequence of str, optional
        Their units.
    x_ref : ndarray, shape (N, n) or (n,), optional
        What the excursion is measured from: the reference trajectory (default
        ``x_nl[0]``, the trim state).

    Returns
    -------
    tuple of Mismatch
        One per state, in order.
    """
    x_nl = np.asarray(x_nl, dtype=float)
    x_lin = np.asarray(x_lin, dtype=float)
    if x_nl.shape != x_lin.shape or x_nl.shape[0] != np.asarray(t_s).size:
        raise JsblinError(f"time histories disagree in shape: t {np.asarray(t_s).shape}, "
                          f"nonlinear {x_nl.shape}, linear {x_lin.shape}")
    units = tuple(units) if units is not None else ("",) * len(states)
    ref = x_nl[0] if x_ref is None else np.asarray(x_ref, dtype=float)
    moved = np.abs(x_nl - ref)
    out = []
    for j, name in enumerate(states):
        diff = x_lin[:, j] - x_nl[:, j]
        rms = float(np.sqrt(np.mean(diff**2)))
        peak = float(np.max(np.abs(diff)))
        excursion = float(np.max(moved[:, j]))
        nrms = rms / excursion if excursion > 0.0 else float("nan")
        npeak = peak / excursion if excursion > 0.0 else float("nan")
        out.append(Mismatch(state=name, unit=units[j], rms=rms, peak=peak, excursion=excursion,
                            normalized_rms=nrms, normalized_peak=npeak))
    return tuple(out)


def run_mismatch(run: ResponseRun) -> tuple[Mismatch, ...]:
    """:func:`mismatch` of a run, its excursion measured from the run's reference trajectory."""
    return mismatch(run.t_s, run.x_nonlinear, run.x_linear, run.states, run.state_units, run.x_reference)


def moving_states(run: ResponseRun, fraction: float = 0.01) -> tuple[str, ...]:
    """The states of ``run`` that move: JSBSim's excursion from the reference is at least
    ``fraction`` of the largest excursion among the states of the same unit.

    States of one unit compare with each other only (a velocity in m/s with velocities):
    an elevator doublet moves u and w by metres per second and v by JSBSim's 1e-6 m/s
    rounding, which is not motion worth a panel. A unit held by one state alone keeps it
    when it moves at all.

    Parameters
    ----------
    run : ResponseRun
    fraction : float
        Of the largest same-unit excursion (default 0.01).

    Returns
    -------
    tuple of str
        In the run's state order.
    """
    excursion = {m.state: (m.unit, m.excursion) for m in run_mismatch(run)}
    largest: dict[str, float] = {}
    for unit, e in excursion.values():
        largest[unit] = max(largest.get(unit, 0.0), e)
    return tuple(s for s in run.states if excursion[s][1] > 0.0
                 and excursion[s][1] >= fraction * largest[excursion[s][0]])


def validity_envelope(runs_by_amplitude: Mapping[float, ResponseRun] | Sequence[tuple[float, ResponseRun]],
                      threshold: float = 0.10, states: Sequence[str] | None = None) -> Envelope:
    """Where the linear model stops holding: normalized RMS mismatch against amplitude.

    Parameters
    ----------
    runs_by_amplitude : mapping or sequence of (scale, ResponseRun)
        The same inputs at several amplitude factors.
    threshold : float
        Normalized RMS mismatch that marks the end of the linear range (default 10 %).
    states : sequence of str, optional
        States to report (default all).

    Returns
    -------
    Envelope
    """
    items = sorted((dict(runs_by_amplitude) if not isinstance(runs_by_amplitude, Mapping)
                    else runs_by_amplitude).items())
    if not items:
        raise UsageError("the validity envelope needs at least one amplitude, got none")
    first = items[0][1]
    names = tuple(states) if states is not None else first.states
    for name in names:
        if name not in first.states:
            raise UnknownNameError(f"state {name!r} is not one of {', '.join(first.states)}")
    cols = [first.states.index(s) for s in names]
    scales = tuple(float(s) for s, _ in items)
    nrms = np.empty((len(items), len(names)))
    npeak = np.empty_like(nrms)
    for i, (_, run) in enumerate(items):
        mm = run_mismatch(run)
        nrms[i] = [mm[c].normalized_rms for c in cols]
        npeak[i] = [mm[c].normalized_peak for c in cols]
    limits, status = [], []
    for j in range(len(names)):
        col = nrms[:, j]
        if np.all(np.isnan(col)):
            limits.append(float("nan"))
            status.append("still")
            continue
        over = np.nan_to_num(col, nan=0.0) > threshold
        if not over.any():
            limits.append(float("nan"))
            status.append("holds")
        elif over[0]:
            limits.append(float("nan"))
            status.append("fails")
        else:
            i = int(np.argmax(over))
            s0, s1, e0, e1 = scales[i - 1], scales[i], col[i - 1], col[i]
            if s0 > 0.0 and e0 > 0.0:
                frac = (math.log(threshold) - math.log(e0)) / (math.log(e1) - math.log(e0))
                limits.append(float(math.exp(math.log(s0) + frac * (math.log(s1) - math.log(s0)))))
            else:
                limits.append(float(s0 + (threshold - e0) / (e1 - e0) * (s1 - s0)))
            status.append("crosses")
    return Envelope(scales=scales, inputs=tuple(s.text for s in first.inputs), states=names,
                    normalized_rms=nrms, normalized_peak=npeak, threshold=float(threshold),
                    limit_scale=tuple(limits), status=tuple(status))


# A run holds every sample of the nonlinear and the linear solution: 1e6 steps (2.3 h of flight
# at JSBSim's 1/120 s) is a few hundred MB; a typo such as --duration 1e9 must not ask for 900 GB.
MAX_RUN_STEPS = 1_000_000


def check_timing(duration_s: float, dt_s: float) -> None:
    """A UsageError naming ``duration_s`` or ``dt_s`` unless ``0 < 2 dt_s <= duration_s < inf`` and the
    run has at most :data:`MAX_RUN_STEPS` steps."""
    if not (duration_s > 0.0 and math.isfinite(duration_s)):
        raise UsageError(f"duration_s must be a positive number of seconds, got {duration_s:g}",
                         parameter="duration_s")
    if not (dt_s > 0.0 and dt_s <= duration_s / 2.0):
        raise UsageError(f"dt_s must be > 0 s and at most half of duration_s, got {dt_s:g} s",
                         parameter=("dt_s", "duration_s"))
    if duration_s / dt_s > MAX_RUN_STEPS:
        raise UsageError(f"duration_s of {duration_s:g} s at dt_s {dt_s:g} s is {duration_s / dt_s:.3g} steps; "
                         f"at most {MAX_RUN_STEPS} are allowed (a shorter duration_s or a larger dt_s)",
                         parameter=("duration_s", "dt_s"))


def thrust_per_control_unit(model: Any) -> dict[str, float]:
    """Thrust per control unit, N, of each control the model takes as a thrust (N) input.

    From ``provenance.input_map`` (:func:`jsblin.linearize.linearize`), for
    :func:`parse_input_spec`'s ``newton_per_unit``.
    """
    imap = (getattr(model, "provenance", None) or {}).get("input_map", {}) or {}
    out = {}
    for inp, entry in imap.items():
        j = list(model.inputs).index(inp) if inp in model.inputs else None
        if j is not None and model.input_units[j] == "N" and entry.get("control") not in (None, inp):
            out[entry["control"]] = float(entry.get("per_control_unit", 0.0))
    return out


def _constant_mass(session: Any) -> ContextManager[None]:
    """The session's fuel freeze while JSBSim flies (see ``Session.constant_mass``), if it has one."""
    freeze = getattr(session, "constant_mass", None)
    return nullcontext() if freeze is None else freeze()


def run_response(session: Any, trim_point: Any, model: Any, specs: Sequence[InputSpec],
                 duration_s: float, dt_s: float | None = None, method: str = "exact",
                 input_rate_kind: str = "zero", reference: str = "unforced",
                 x_unforced: np.ndarray | None = None) -> ResponseRun:
    """Fly the inputs from the trim point in JSBSim and in the linear model.

    Parameters
    ----------
    session : Session
        Gives ``controls``, ``states`` and ``simulate(x0, u, dt_s)``.
    trim_point : TrimPoint
        ``x`` (SI states) and ``u`` (controls, control units) to start from.
    model : LinearModel
        Linearized at ``trim_point`` in body axes, states in ``session.states`` order.
    specs : sequence of InputSpec
        Inputs added to the trim controls.
    duration_s : float
        Length of the run, s.
    dt_s : float, optional
        Step of both simulations, s: the session's ``dt_s`` (the step its FCS was loaded
        for; JSBSim's 1/120 s by default), which a given value must equal. See
        :mod:`jsblin.timestep` for the step a model's fastest mode needs.
    method : {"exact", "pade"}
        Discretization of the linear solution, see :func:`coeff`.
    input_rate_kind : {"zero", "backward", "forward"}
        The ``du_dot`` term, see :func:`input_rate`; ``zero`` matches the held input
        JSBSim is given.
    reference : {"unforced", "trim"}
        The trajectory the linear perturbation is added to. ``unforced``: JSBSim's own
        run from the trim point with no input, so that whatever JSBSim does unprovoked is
        not counted against the linear model. ``trim``: the trim state itself, TM-78710
        Eq. 16 as written. The trim is steady in JSBSim (it turns with the horizon of the
        round Earth; the engines start at their steady state; the fuel is frozen): at
        condition VI the 737's unforced run stays within 3e-6 m/s in u and 2e-8 rad in
        theta over 100 s, so the two references agree.
    x_unforced : ndarray, shape (N, n), optional
        A previous unforced run of the same length and step to reuse.

    Returns
    -------
    ResponseRun
    """
    from jsblin._args import check_has, check_real

    check_has(session, "session", "a jsblin Session (jsblin.Session)", ("simulate", "states", "controls"))
    check_has(trim_point, "trim_point", "a jsblin TrimPoint (from jsblin.trim)", ("x", "u"))
    check_has(model, "model", "a LinearModel (from jsblin.linearize)", ("A", "B", "states"))
    if isinstance(specs, (str, bytes)) or not all(hasattr(s, "control") for s in specs):
        raise TypeError(f"specs must be a sequence of InputSpec (from jsblin.parse_input_spec), got {specs!r}")
    check_real(duration_s, "duration_s")
    check_real(dt_s, "dt_s", none=True)
    if reference not in REFERENCES:
        raise UsageError(f"reference must be one of {', '.join(REFERENCES)}, got {reference!r}")
    if dt_s is None:
        dt_s = float(getattr(session, "dt_s", 1.0 / 120.0))
    if not (duration_s > 0.0 and dt_s > 0.0):
        raise UsageError(f"duration and step must be > 0 s, got {duration_s:g} s and {dt_s:g} s")
    n_steps = int(round(duration_s / dt_s))
    if n_steps < 2:
        raise UsageError(f"the run must span at least two steps of {dt_s:g} s, got {duration_s:g} s")
    states = tuple(session.states)
    if tuple(model.states) != states:
        raise UsageError(f"the linear model's states {', '.join(model.states)} are not the simulation's "
                         f"{', '.join(states)}; linearize in body axes")
    controls = tuple(session.controls)
    names = tuple(c.name for c in controls)
    t_s = np.arange(n_steps + 1) * dt_s
    du = input_signal(specs, controls, t_s)
    u0 = np.asarray(trim_point.u, dtype=float)
    u = u0 + du
    for i, c in enumerate(controls):
        if not np.any(du[:, i]):
            continue
        lo = -math.inf if getattr(c, "min", None) is None else float(c.min)
        hi = math.inf if getattr(c, "max", None) is None else float(c.max)
        reached_lo, reached_hi = float(np.min(u[:, i])), float(np.max(u[:, i]))
        # JSBSim would clip the surface where the linear model does not: no fair comparison.
        if reached_lo < lo - 1e-12 or reached_hi > hi + 1e-12:
            raise UsageError(f"the input takes {c.name} to {reached_lo:g}..{reached_hi:g} {c.unit} from trim "
                             f"{u0[i]:g}, beyond its range {lo:g}..{hi:g} {c.unit}; use a smaller amplitude")
    x_start = np.asarray(trim_point.x, dtype=float)
    shape = (t_s.size, len(states))
    with _constant_mass(session):
        x_nl = np.asarray(session.simulate(x_start, u, dt_s), dtype=float)
        if reference == "unforced" and x_unforced is None:
            x_unforced = session.simulate(x_start, np.tile(u0, (t_s.size, 1)), dt_s)
    if x_nl.shape != shape:
        raise JsblinError(f"the nonlinear run returned shape {x_nl.shape}, expected {shape}")
    x0 = np.asarray(model.x0, dtype=float)
    if reference == "unforced":
        x_ref = np.asarray(x_unforced, dtype=float)
        if x_ref.shape != shape:
            raise UsageError(f"the unforced run to reuse has shape {x_ref.shape}, expected {shape}")
    else:
        x_ref = np.tile(x0, (t_s.size, 1))
    du_model = to_model_inputs(model, controls, du)
    # About the unforced run, the trim residual's motion is already in the reference.
    dx_lin = simulate_linear(model, du_model, dt_s, method, input_rate_kind,
                             drift=reference == "trim") - x0
    state_units = tuple(getattr(model, "state_units", ("",) * len(states)))
    return ResponseRun(t_s=t_s, states=states, state_units=state_units, x_nonlinear=x_nl, x_reference=x_ref,
                       dx_linear=dx_lin, x_linear=x_ref + dx_lin, reference=reference,
                       controls=names, control_units=tuple(str(c.unit) for c in controls), u=u, du=du,
                       inputs=tuple(specs), method=method, input_rate=input_rate_kind, dt_s=float(dt_s),
                       aircraft=str(getattr(model, "aircraft", "")))


def run_responses(session: Any, trim_point: Any, model: Any, specs: Sequence[InputSpec], duration_s: float,
                  dt_s: float | None = None, *, scales: Sequence[float] | None = None, method: str = "exact",
                  input_rate_kind: str = "zero", reference: str = "unforced",
                  progress: Callable[[int, int, float], None] | None = None) -> dict[float, ResponseRun]:
    """:func:`run_response` at each amplitude factor in ``scales`` (default just 1).

    JSBSim's unforced run does not depend on the amplitude: it is flown once and reused.
    ``dt_s`` defaults to the session's step (the one its FCS was loaded for).
    ``progress``, if given, is called as ``progress(done_before, total, factor)`` before each run.

    Returns
    -------
    dict of float to ResponseRun
        By factor, in the order of ``scales``; feed it to :func:`validity_envelope`.
    """
    if dt_s is None:
        dt_s = float(getattr(session, "dt_s", 1.0 / 120.0))
    check_timing(duration_s, dt_s)
    unforced = None
    runs = {}
    factors = list(scales or [1.0])
    for k, factor in enumerate(factors):
        if progress is not None:
            progress(k, len(factors), factor)
        run = run_response(session, trim_point, model, [s.scaled(factor) for s in specs], duration_s, dt_s,
                           method=method, input_rate_kind=input_rate_kind, reference=reference,
                           x_unforced=unforced)
        if reference == "unforced":
            unforced = run.x_reference
        runs[factor] = run
    return runs


# ---------------------------------------------------------------- text

def _fmt(value: float, digits: int = 4) -> str:
    return "-" if not math.isfinite(value) else f"{value:.{digits}g}"


def _pct(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{100.0 * value:.2f} %"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    right = [i > 1 for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(c.rjust(w) if r else c.ljust(w) for c, w, r in zip(cells, widths, right)).rstrip()

    return "\n".join([line(header), line(["-" * w for w in widths]), *(line(r) for r in rows)])


def format_mismatch(run: ResponseRun, mismatches: Sequence[Mismatch], states: Sequence[str] | None = None) -> str:
    """The mismatch per state as aligned text, with the drift of the reference trajectory.

    Columns: state, unit, excursion, rms, peak, rms/excursion, peak/excursion, drift
    (the largest distance of the reference from its first value); ``states`` picks rows.
    """
    states = run.states if states is None else states
    drift = np.max(np.abs(run.x_reference - run.x_reference[0]), axis=0)
    rows = [[m.state, m.unit, _fmt(m.excursion), _fmt(m.rms), _fmt(m.peak), _pct(m.normalized_rms),
             _pct(m.normalized_peak), _fmt(float(drift[j]), 3)] for j, m in enumerate(mismatches) if m.state in states]
    return _table(["state", "unit", "excursion", "rms", "peak", "rms/excursion", "peak/excursion", "drift"], rows)


def format_envelope(env: Envelope) -> str:
    """The envelope as aligned text: per state its status, the normalized RMS at each factor,
    and the factor where it passes the threshold."""
    header = ["state", "status"] + [f"x{s:g}" for s in env.scales] + [f"{100 * env.threshold:g} % at x"]
    rows = []
    for j, name in enumerate(env.states):
        cells = [name, env.status[j]] + [_pct(v) for v in env.normalized_rms[:, j]]
        cells.append(_fmt(env.limit_scale[j], 3) if env.status[j] == "crosses" else
                     {"holds": f"> {env.scales[-1]:g}", "fails": f"< {env.scales[0]:g}"}.get(env.status[j], "-"))
        rows.append(cells)
    return _table(header, rows)
