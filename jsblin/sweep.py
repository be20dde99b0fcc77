"""Sweeps: trim and linearize many points on a local process pool or a Dask cluster.

A sweep is a list of :class:`SweepPoint` (named conditions x c.g. x weight x Lagrange
formula, or an altitude/speed grid, or a named condition's configuration flown over a
grid) built by :func:`build_points`. :func:`run_sweep` computes every point not yet
done and writes, per point, ``DIR/<name>/linear_model.json`` (the document of
``jsblin trim-and-linearize -o``, with its modes, plus a ``sweep`` block saying which
run computed it, when, and on which worker) or, for a point that cannot be trimmed or
linearized, ``DIR/<name>/failure.json`` (the reason, the axis and residual of a trim
failure). Then ``DIR/summary.csv`` and ``DIR/summary.txt`` list every point, and
``DIR/models.npz`` and ``DIR/models.mat`` stack every point's A, B, C, D over the grid
(:mod:`jsblin.schedule`; :func:`jsblin.schedule.load_sweep` reads them back).

Nothing is lost on interruption: workers only compute; the calling process writes each
result atomically as it arrives (:mod:`jsblin._io`), so a killed sweep leaves whole
files or none. Rerunning the same sweep skips every point whose file exists and is a
valid document for that very point, and computes the rest. A file made by a different
sweep (another ``--fcs``, formula, axes...) under the same name is refused, not mixed in.

Executors
---------
``workers=N`` (default ``os.cpu_count()``) runs a :class:`concurrent.futures.ProcessPoolExecutor`;
``workers=0`` computes in the calling process. ``scheduler="tcp://HOST:PORT"`` (or an
existing ``distributed.Client`` as ``executor``) runs the same tasks on a Dask cluster;
the workers need jsblin installed (``pip install 'jsblin[dask]'``). JSBSim sessions are
not thread-safe and jsblin redirects file descriptors 1 and 2 while JSBSim loads, so a
worker process computes one point at a time: start Dask workers with ``--nthreads 1``
and as many processes as cores.

Each worker process keeps its JSBSim sessions, keyed by aircraft, JSBSim root, FCS and
mass properties (weight, c.g., inertias), and moves a session between points with
:meth:`Session.retarget <jsblin.session.Session.retarget>`, which gives bit-identical
results to a freshly loaded session: a stock-mass grid loads JSBSim once per worker,
and the results do not depend on which worker ran which point, in which order.
Points are submitted in chunks of the same mass so that a worker reuses its session.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import socket
import threading
import time
import uuid
from collections import OrderedDict
from dataclasses import asdict, dataclass, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Callable, Sequence

from jsblin._args import check_path
from jsblin._io import all_or_nothing, check_output_dir, make_output_dir, write_text_atomic
from jsblin._json import jsonable
from jsblin.errors import JsblinError, UsageError
from jsblin.steady import LEVEL, SteadyFlight

__all__ = [
    "SweepPoint",
    "SweepResult",
    "SweepSummary",
    "SweepProgress",
    "EnvelopeSeries",
    "parse_grid",
    "build_points",
    "point_condition",
    "run_sweep",
    "read_sweep",
    "format_summary",
    "summary_csv",
    "MODEL_FILE",
    "FAILURE_FILE",
    "SUMMARY_CSV",
    "SUMMARY_TXT",
    "FIGURE_FILE",
]

MODEL_FILE = "linear_model.json"
FAILURE_FILE = "failure.json"
SUMMARY_CSV = "summary.csv"
SUMMARY_TXT = "summary.txt"
FIGURE_FILE = "modes.png"
FAILURE_SCHEMA = "jsblin.sweep_failure/1"

_MAX_GRID_POINTS = 100000
_MAX_SESSIONS = 8  # per worker process; each holds a loaded JSBSim model


# --------------------------------------------------------------------------- points


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep: everything a worker needs to compute it.

    Attributes
    ----------
    name : str
        File-safe readable name, unique in the sweep (``737_V_fwd_p5``,
        ``737_h5000ft_M0.30_p5``); its results go to ``DIR/<name>/``.
    aircraft : str
    root : str or None
        JSBSim root directory (None: the jsbsim wheel's).
    fcs : str
        ``"on"`` or ``"off"`` (resolved from the aircraft's default when building).
    condition_id : str or None
        Named condition, or None for explicit flags.
    cg : str or None
        ``"fwd"``, ``"aft"`` or a MAC fraction as typed (named conditions only).
    weight_kg : float or None
        Weight replacing the condition's, kg (inertias scaled by the weight ratio).
    altitude_ft : float or None
        Grid altitude, ft (None: the named condition's).
    mach, vc_kt : float or None
        Grid speed (at most one), Mach or calibrated kt.
    gamma_deg : float or None
        Flight-path angle, deg (None: level).
    hold : str
        ``"mach"`` or ``"vc"``: which of a named condition's speeds the trim holds.
    points : int
        Lagrange formula, 3, 5 or 7.
    axes : str
        ``"body"``, ``"stability"`` or ``"wind"``.
    step_scale : float
        Multiplies every Appendix B perturbation.
    steps : str
        ``"adaptive"`` or ``"appendix-b"`` (:func:`jsblin.linearize.linearize`).
    strict : bool
        Fail instead of trimming a descent at the thrust limit.
    with_states : tuple of str
        Extra states of the model (:mod:`jsblin.extra_states`), e.g. ``("altitude",)``.
    steady : SteadyFlight
        The kind of steady flight trimmed (:mod:`jsblin.steady`; default level).
    """

    name: str
    aircraft: str
    root: str | None
    fcs: str
    condition_id: str | None = None
    cg: str | None = None
    weight_kg: float | None = None
    altitude_ft: float | None = None
    mach: float | None = None
    vc_kt: float | None = None
    gamma_deg: float | None = None
    hold: str = "mach"
    points: int = 5
    axes: str = "body"
    step_scale: float = 1.0
    strict: bool = False
    steps: str = "adaptive"
    with_states: tuple[str, ...] = ()
    steady: SteadyFlight = LEVEL

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (stored with every result, compared on resume).

        ``with_states`` is a list, and left out when empty, so that a sweep directory
        written before extra states existed still resumes.
        """
        doc = asdict(self)
        doc["with_states"] = list(self.with_states)
        if not self.with_states:
            del doc["with_states"]
        if self.steady == LEVEL:
            del doc["steady"]  # a level sweep written before the kinds of flight still resumes
        return doc


def _num(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise UsageError(f"{what}: {text!r} is not a finite number")
    return value


def _tidy(value: float) -> float:
    """Drop the rounding of ``start + i * step`` (0.30000000000000004 -> 0.3)."""
    return float(f"{value:.12g}") + 0.0


def parse_grid(text: str, what: str) -> list[float]:
    """Values of a grid: comma-separated numbers and ``START:STOP:STEP`` ranges.

    A range includes both ends (``0:40000:5000`` is 0, 5000, ..., 40000; a STOP that is
    not on the step is not reached: ``0:10:4`` is 0, 4, 8).

    Parameters
    ----------
    text : str
        E.g. ``"0:40000:5000"``, ``"0.3,0.5,0.7"``, ``"0:10000:5000,20000"``.
    what : str
        The flag, for error messages (``"--altitude-ft"``).

    Returns
    -------
    list of float
        In the order given.

    Raises
    ------
    UsageError
        Not numbers, a step that is not positive, STOP below START, a value given
        twice, an empty grid or more than 100000 values.
    """
    values: list[float] = []
    parts = [p.strip() for p in text.split(",")]
    if not text.strip() or any(not p for p in parts):
        raise UsageError(f"{what} takes numbers and START:STOP:STEP ranges separated by commas, got {text!r}")
    for part in parts:
        fields_ = part.split(":")
        if len(fields_) == 1:
            values.append(_tidy(_num(part, what)))
            continue
        if len(fields_) != 3:
            raise UsageError(f"{what}: a range is START:STOP:STEP, got {part!r}")
        start, stop, step = (_num(f, what) for f in fields_)
        if not step > 0:
            raise UsageError(f"{what}: the step of {part!r} must be positive, got {step:g}")
        if stop < start:
            raise UsageError(f"{what}: {part!r} runs backwards (STOP {stop:g} is below START {start:g})")
        count = math.floor((stop - start) / step * (1 + 1e-12) + 1e-9) + 1
        if len(values) + count > _MAX_GRID_POINTS:
            raise UsageError(f"{what}: {part!r} has {count} values; at most {_MAX_GRID_POINTS} are allowed")
        values.extend(_tidy(start + i * step) for i in range(count))
    seen: set[float] = set()
    for v in values:
        if v in seen:
            raise UsageError(f"{what}: {v:g} appears twice in {text!r}")
        seen.add(v)
    return values


def _label(value: float, decimals: int = 0) -> str:
    """``5000`` -> ``"5000"``, Mach ``0.3`` with 2 decimals -> ``"0.30"``, ``0.325`` -> ``"0.325"``."""
    text = f"{value:.{decimals}f}"
    if float(text) != value:
        text = f"{value:.12g}"
    return text


def _point_name(aircraft: str, condition_id: str | None, cg: str | None, weight_kg: float | None,
                altitude_ft: float | None, mach: float | None, vc_kt: float | None,
                gamma_deg: float | None, points: int, with_states: tuple[str, ...] = (),
                steady: SteadyFlight = LEVEL) -> str:
    parts = [aircraft]
    if condition_id is not None:
        parts.append(condition_id)
        parts.append(cg if cg in ("fwd", "aft") else f"cg{cg}")
    if weight_kg is not None:
        parts.append(f"w{_label(weight_kg)}kg")
    if altitude_ft is not None:
        parts.append(f"h{_label(altitude_ft)}ft")
    if mach is not None:
        parts.append(f"M{_label(mach, 2)}")
    if vc_kt is not None:
        parts.append(f"V{_label(vc_kt)}kt")
    if gamma_deg is not None and gamma_deg != 0.0:
        parts.append(f"g{_label(gamma_deg)}deg")
    for value, label in ((steady.glide or None, "glide"), (steady.bank_deg, "bank{}deg"),
                         (steady.turn_rate_deg_s, "turn{}degs"), (steady.load_factor, "n{}g"),
                         (steady.sideslip_deg, "beta{}deg"), (steady.engine_out, "engine{}out")):
        if value is not None:
            parts.append(label.format(_label(value)) if "{}" in label else label)
    parts.append(f"p{points}")
    if with_states:
        from jsblin.extra_states import state_names

        # per-engine kinds (engines) have no fixed state names: the kind stands for them
        parts.append("with-" + "-".join(state_names(with_states)[9:]
                                        + tuple(k for k in with_states if k == "engines")))
    name = "_".join(parts)
    return "".join(c if c.isalnum() or c in "._-+" else "-" for c in name)


def _cg_labels(config, cgs: Sequence[str]) -> list[str]:
    out = []
    for cg in cgs:
        label = cg.strip().lower()
        if label == "forward":
            label = "fwd"
        if label not in ("fwd", "aft"):
            try:
                fraction = float(label)
            except ValueError:
                raise UsageError(f"--cg takes fwd, aft or MAC fractions, got {cg!r}") from None
            label = f"{fraction:g}"
        if label in out:
            raise UsageError(f"--cg: {label} appears twice")
        out.append(label)
    return out


def build_points(aircraft: str, *, conditions: str | Sequence[str] | None = None,
                 cgs: Sequence[str] | None = None, weights_kg: Sequence[float] | None = None,
                 altitudes_ft: Sequence[float] | None = None, machs: Sequence[float] | None = None,
                 vcs_kt: Sequence[float] | None = None, gamma_deg: float | None = None,
                 hold: str = "mach", points: Sequence[int] = (5,), axes: str = "body",
                 step_scale: float = 1.0, fcs: str | None = None, root: str | os.PathLike | None = None,
                 steps: str = "adaptive",
                 strict: bool = False, with_states: tuple[str, ...] = (),
                 steady: SteadyFlight = LEVEL) -> tuple[SweepPoint, ...]:
    """The points of a sweep, in order (condition or altitude, then c.g., weight, speed, formula).

    Three kinds of sweep:

    - named conditions: ``conditions`` (``"all"`` or ids) x ``cgs`` (default fwd) x
      ``weights_kg`` (default the table's) x ``points``; needs an aircraft folder;
    - a grid for any JSBSim aircraft: ``altitudes_ft`` x (``machs`` or ``vcs_kt``) x
      ``points``, stock mass properties;
    - both: each named condition's configuration (weight, c.g., inertias, flaps, gear)
      flown at every grid altitude and speed.

    A weight override keeps the condition's radii of gyration: its inertias are scaled
    by the weight ratio (as jsblin does for Table VI's condition IX). ``with_states``
    (e.g. ``("altitude",)``) adds extra states to every point's model; the point names
    then end in ``_with-h``.

    Every point's flight condition is built here, so a bad value fails before any work
    starts, with a one-line :class:`~jsblin.errors.UsageError`. ``steps`` is the
    linearization's ``--steps`` (``adaptive`` or ``appendix-b``), the same for every point.

    Raises
    ------
    UsageError
        Missing or contradicting selections, values out of range, an unknown condition.
    UnknownNameError
        An unknown aircraft or condition.
    """
    from jsblin.aircraft import resolve_config

    from jsblin.extra_states import parse_with

    if not isinstance(aircraft, str):
        raise TypeError(f"aircraft must be a string, got {type(aircraft).__name__}")
    with_states = parse_with(",".join(with_states))
    config, jroot = resolve_config(aircraft, root)
    root_text = None if root is None else str(jroot)
    grid = altitudes_ft is not None or machs is not None or vcs_kt is not None
    if machs is not None and vcs_kt is not None:
        raise UsageError("give one grid speed: --mach or --vc-kts, not both")
    if conditions is None and grid and altitudes_ft is None:
        raise UsageError("a grid needs --altitude-ft as well as --mach or --vc-kts (or --conditions, "
                         "whose altitudes it keeps)")
    if conditions is None and grid and machs is None and vcs_kt is None:
        raise UsageError("a grid needs a speed: --mach GRID or --vc-kts GRID (or --conditions, whose speeds it keeps)")
    if conditions is None and not grid:
        known = config.condition_ids()
        hint = f"--conditions all|{','.join(known)} or " if known else ""
        raise UsageError(f"nothing to sweep: give {hint}--altitude-ft GRID (--mach GRID | --vc-kts GRID)")
    if conditions is None and (cgs is not None or weights_kg is not None):
        raise UsageError("--cg and --weight-kg need --conditions (grids alone fly the stock mass properties)")
    if conditions is None and hold != "mach":
        raise UsageError("--hold needs --conditions")
    if conditions is not None and (machs is not None or vcs_kt is not None) and hold != "mach":
        raise UsageError("--hold chooses a named condition's speed; a grid speed replaces it")
    if gamma_deg is not None and conditions is not None and not grid:
        raise UsageError("--gamma-deg applies to grids (named conditions are level)")
    if not points:
        raise UsageError("points needs at least one of 3, 5, 7", parameter="points")
    for p in points:
        if p not in (3, 5, 7):
            raise UsageError(f"points takes 3, 5 or 7, got {p}", parameter="points")
    if len(set(points)) != len(points):
        raise UsageError(f"points: a formula appears twice in {list(points)}", parameter="points")
    if axes not in ("body", "stability", "wind"):
        raise UsageError(f"axes must be body, stability or wind, got {axes!r}", parameter="axes")
    from jsblin.perturbation import check_step_scale

    check_step_scale(step_scale)
    from jsblin.linearize import STEP_MODES

    if steps not in STEP_MODES:
        raise UsageError(f"steps must be one of {', '.join(STEP_MODES)}, got {steps!r}", parameter="steps")
    fcs = fcs or config.default_fcs
    if fcs not in ("on", "off"):
        raise UsageError(f"--fcs must be on or off, got {fcs!r}")
    if fcs == "off" and not config.fcs_off_removals:
        raise UsageError(f"--fcs off: jsblin does not know the bare airframe of {config.name!r}; use --fcs on")

    if conditions is None:
        ids: list[str | None] = [None]
    else:
        known = config.condition_ids()
        if not known:
            raise UsageError(f"aircraft {config.name!r} has no named conditions (no jsblin folder); "
                             "sweep a grid: --altitude-ft GRID (--mach GRID | --vc-kts GRID)")
        if isinstance(conditions, str):
            conditions = known if conditions.strip().lower() == "all" else [c.strip() for c in conditions.split(",")]
        by_upper = {k.upper(): k for k in known}
        ids = []
        for c in conditions:
            if c.upper() not in by_upper:
                raise UsageError(f"unknown condition {c!r} for {config.name}; known: {', '.join(known)}")
            if by_upper[c.upper()] in ids:
                raise UsageError(f"--conditions: {by_upper[c.upper()]} appears twice")
            ids.append(by_upper[c.upper()])
    cg_list: list[str | None] = [None] if conditions is None else _cg_labels(config, cgs or ["fwd"])
    w_list: list[float | None] = [None] if weights_kg is None else list(weights_kg)
    for w in w_list:
        if w is not None and not (math.isfinite(w) and w > 0):
            raise UsageError(f"--weight-kg must be positive, got {w:g}")
    if weights_kg is not None and len(set(weights_kg)) != len(weights_kg):
        raise UsageError("--weight-kg: a weight appears twice")
    alt_list: list[float | None] = [None] if altitudes_ft is None else list(altitudes_ft)
    if machs is not None:
        speeds = [(m, None) for m in machs]
    elif vcs_kt is not None:
        speeds = [(None, v) for v in vcs_kt]
    else:
        speeds = [(None, None)]

    out: list[SweepPoint] = []
    for cid in ids:
        for alt in alt_list:
            for cg in cg_list:
                for w in w_list:
                    for mach, vc in speeds:
                        for p in points:
                            name = _point_name(config.name, cid, cg, w, alt, mach, vc, gamma_deg, p, with_states,
                                               steady)
                            out.append(SweepPoint(
                                name=name, aircraft=aircraft, root=root_text, fcs=fcs, condition_id=cid, cg=cg,
                                weight_kg=w, altitude_ft=alt, mach=mach, vc_kt=vc, gamma_deg=gamma_deg,
                                hold=hold, points=p, axes=axes, step_scale=step_scale, strict=strict,
                                steps=steps, with_states=with_states, steady=steady))
    names: set[str] = set()
    for pt in out:
        if pt.name in names:
            raise UsageError(f"two points would share the name {pt.name!r}: check the lists for repeats")
        names.add(pt.name)
        point_condition(pt, config)  # fail now, in one line, rather than in a worker
    return tuple(out)


def point_condition(point: SweepPoint, config=None):
    """The :class:`~jsblin.conditions.FlightCondition` of a point.

    Parameters
    ----------
    point : SweepPoint
    config : AircraftConfig, optional
        Resolved from ``point.aircraft`` and ``point.root`` when not given.

    Raises
    ------
    UsageError
        A value out of range (the message names the flag).
    """
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.units import ft_to_m, m_to_ft

    if config is None:
        config, _ = resolve_config(point.aircraft, point.root)
    if point.condition_id is None:
        return explicit_condition(config.name, altitude_ft=point.altitude_ft, mach=point.mach,
                                  vc_kt=point.vc_kt, gamma_deg=point.gamma_deg).with_steady(point.steady)
    cond = named_condition(config, point.condition_id, cg=point.cg, hold=point.hold)
    if point.weight_kg is not None:
        ratio = point.weight_kg / cond.weight_kg
        inertia = None if cond.inertia_kg_m2 is None else tuple(i * ratio for i in cond.inertia_kg_m2)
        cond = replace(cond, weight_kg=point.weight_kg, inertia_kg_m2=inertia,
                       inertia_source=f"{cond.inertia_source}, scaled by the weight ratio {ratio:.6g} "
                                      "(radii of gyration kept)",
                       notes=cond.notes + (f"weight {point.weight_kg:g} kg instead of the table's "
                                           f"{cond.weight_kg:g} kg (sweep)",))
    if point.altitude_ft is not None or point.mach is not None or point.vc_kt is not None:
        # The grid replaces the table's altitude and/or speed; explicit_condition checks them.
        alt_ft = point.altitude_ft if point.altitude_ft is not None else m_to_ft(cond.altitude_m)
        if point.mach is None and point.vc_kt is None:
            mach, vc = (cond.mach, None) if cond.hold == "mach" else (None, cond.vc_kt)
        else:
            mach, vc = point.mach, point.vc_kt
        flown = explicit_condition(config.name, altitude_ft=alt_ft, mach=mach, vc_kt=vc, gamma_deg=point.gamma_deg)
        notes = tuple(n for n in cond.notes if not n.startswith("the table's Mach"))
        cond = replace(cond, altitude_m=cond.altitude_m if point.altitude_ft is None else ft_to_m(point.altitude_ft),
                       hold=flown.hold, mach=flown.mach, vc_kt=flown.vc_kt, gamma_deg=flown.gamma_deg,
                       table_mach=None, table_vc_kt=None,
                       description=f"condition {cond.condition_id} configuration at {flown.description}",
                       notes=notes + ("altitude and/or speed from the sweep grid, not the table",))
    return cond.with_steady(point.steady)


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class SweepResult:
    """What became of one point.

    Attributes
    ----------
    point : SweepPoint
    status : str
        ``"ok"``, ``"failed"`` (recorded in ``failure.json``) or ``"missing"`` (not
        computed: the sweep was interrupted or a worker was lost).
    computed : bool
        Computed by this run (False: found on disk, or missing).
    path : str
        The point's file (``linear_model.json`` or ``failure.json``), or its directory.
    run_id : str or None
        Id of the run that computed it.
    elapsed_s : float or None
        Trim, linearization and modes on the worker, s.
    trim_how : str or None
        ``"level"``, ``"gamma"`` or ``"descent_at_thrust_limit"``.
    altitude_m, mach, vc_kt, gamma_deg, alpha_deg, weight_kg, cg_mac : float or None
        Achieved at the trim (SI, kt for vc_kt).
    short_period_damping, short_period_wn_rad_s : float or None
    phugoid_damping, phugoid_period_s : float or None
    dutch_roll_damping, dutch_roll_wn_rad_s : float or None
    roll_time_constant_s, spiral_time_constant_s : float or None
        Negative time constant: a divergent root (TM-78710 Table VIII).
    n_error_warnings : int or None
        Entries of A or B whose error estimate exceeds 1 % (``jsblin trim-and-linearize``).
    failure_kind, failure_message, failure_axis : str or None
        The exception's class, its message and, for a trim, the worst axis.
    failure_residual : float or None
        That axis' residual, SI.
    """

    point: SweepPoint
    status: str
    computed: bool
    path: str
    run_id: str | None = None
    elapsed_s: float | None = None
    trim_how: str | None = None
    altitude_m: float | None = None
    mach: float | None = None
    vc_kt: float | None = None
    gamma_deg: float | None = None
    alpha_deg: float | None = None
    weight_kg: float | None = None
    cg_mac: float | None = None
    short_period_damping: float | None = None
    short_period_wn_rad_s: float | None = None
    phugoid_damping: float | None = None
    phugoid_period_s: float | None = None
    dutch_roll_damping: float | None = None
    dutch_roll_wn_rad_s: float | None = None
    roll_time_constant_s: float | None = None
    spiral_time_constant_s: float | None = None
    n_error_warnings: int | None = None
    failure_kind: str | None = None
    failure_message: str | None = None
    failure_axis: str | None = None
    failure_residual: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON-ready data: ``point`` (:meth:`SweepPoint.to_dict`) and every other field."""
        doc: dict[str, Any] = {"point": self.point.to_dict()}
        doc.update((k, v) for k, v in asdict(self).items() if k != "point")
        return doc


# (column, SweepResult field, mode, figure) of the mode columns.
_MODE_COLUMNS = (
    ("short_period_damping", "short_period", "damping_ratio"),
    ("short_period_wn_rad_s", "short_period", "natural_frequency_rad_s"),
    ("phugoid_damping", "phugoid", "damping_ratio"),
    ("phugoid_period_s", "phugoid", "period_s"),
    ("dutch_roll_damping", "dutch_roll", "damping_ratio"),
    ("dutch_roll_wn_rad_s", "dutch_roll", "natural_frequency_rad_s"),
    ("roll_time_constant_s", "roll", "time_constant_s"),
    ("spiral_time_constant_s", "spiral", "time_constant_s"),
)


def _mode_figure(doc: dict, mode: str, figure: str) -> float | None:
    for rec in doc.get("modes") or []:
        if rec.get("name") == mode:
            value = rec.get(figure)
            return None if value is None else float(value)
    return None


def _float(value) -> float | None:
    return None if value is None else float(value)


def _result_from_model_doc(point: SweepPoint, doc: dict, path: str, computed: bool) -> SweepResult:
    achieved = (doc.get("condition") or {}).get("achieved") or {}
    trim_doc = doc.get("trim") or {}
    sweep = doc.get("sweep") or {}
    figures = {col: _mode_figure(doc, mode, fig) for col, mode, fig in _MODE_COLUMNS}
    return SweepResult(
        point=point, status="ok", computed=computed, path=path, run_id=sweep.get("run_id"),
        elapsed_s=_float(sweep.get("elapsed_s")), trim_how=trim_doc.get("how"),
        altitude_m=_float(achieved.get("altitude_m")), mach=_float(achieved.get("mach")),
        vc_kt=_float(achieved.get("vc_kt")), gamma_deg=_float(achieved.get("gamma_deg")),
        alpha_deg=_float(achieved.get("alpha_deg")), weight_kg=_float(achieved.get("weight_kg")),
        cg_mac=_float(achieved.get("cg_mac")), n_error_warnings=len(doc.get("error_warnings") or []),
        **figures)


def _result_from_failure_doc(point: SweepPoint, doc: dict, path: str, computed: bool) -> SweepResult:
    fail = doc.get("failure") or {}
    sweep = doc.get("sweep") or {}
    cond = fail.get("condition") or {}
    return SweepResult(
        point=point, status="failed", computed=computed, path=path, run_id=sweep.get("run_id"),
        elapsed_s=_float(sweep.get("elapsed_s")), altitude_m=_float(cond.get("altitude_m")),
        mach=_float(cond.get("mach")), vc_kt=_float(cond.get("vc_kt")), weight_kg=_float(cond.get("weight_kg")),
        cg_mac=_float(cond.get("cg_mac")), failure_kind=fail.get("kind"), failure_message=fail.get("message"),
        failure_axis=fail.get("axis") or None, failure_residual=_float(fail.get("residual")))


# --------------------------------------------------------------------------- the worker side

_WORKER_LOCK = threading.Lock()
_SESSIONS: "OrderedDict[tuple, Any]" = OrderedDict()
_CONFIGS: dict[tuple, Any] = {}


def _config(aircraft: str, root: str | None):
    key = (aircraft, root)
    if key not in _CONFIGS:
        from jsblin.aircraft import resolve_config

        _CONFIGS[key] = resolve_config(aircraft, root)
    return _CONFIGS[key]


def _session(point: SweepPoint, config, jroot, condition):
    """A session at ``condition``: this process' session of the same mass, retargeted, or a new one."""
    from jsblin.session import Session

    key = (point.aircraft, point.root, point.fcs, point.with_states, condition.weight_kg, condition.cg_mac,
           condition.inertia_kg_m2)
    session = _SESSIONS.pop(key, None)
    if session is not None:
        try:
            session.retarget(condition)
        except UsageError:  # flaps or gear back to the model's default: only a reload knows it
            session = None
    if session is None:
        session = Session(config, jroot, condition, point.fcs, with_states=point.with_states)
    _SESSIONS[key] = session
    while len(_SESSIONS) > _MAX_SESSIONS:
        _SESSIONS.popitem(last=False)
    return session


def _sweep_block(point: SweepPoint, run_id: str, elapsed_s: float) -> dict:
    return {"name": point.name, "point": point.to_dict(), "run_id": run_id,
            "finished_utc": datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
            "elapsed_s": elapsed_s, "worker": f"{socket.gethostname()}:{os.getpid()}"}


def _compute_point(point: SweepPoint, run_id: str) -> tuple[SweepResult, str, str]:
    """Trim, linearize and name the modes of one point: (result, file name, JSON text).

    Any exception of the point's own work becomes a failure record: one point must
    not stop the others.
    """
    from jsblin.linear import to_axes
    from jsblin.linearize import analyze_model, error_flags, linearize
    from jsblin.trim import trim

    t0 = time.perf_counter()
    condition = None
    try:
        config, jroot = _config(point.aircraft, point.root)
        condition = point_condition(point, config)
        session = _session(point, config, jroot, condition)
        tp = trim(session, strict=point.strict)
        model = linearize(session, tp, points=point.points, step_scale=point.step_scale, steps=point.steps)
        # Modes from the body-axis model: the roots do not depend on the axes, and the
        # mode namer knows the body-axis state names.
        extra = analyze_model(model, condition).to_dict()
        if point.axes != "body":
            model = to_axes(model, point.axes)
            extra["modes_axes"] = "body"
        extra["error_warnings"] = error_flags(model)
        extra["sweep"] = _sweep_block(point, run_id, time.perf_counter() - t0)
        doc = model.to_dict(extra)
        # Compact: json's C encoder; indent= falls back to the pure-Python one (+2.5 ms a point).
        text = json.dumps(doc, allow_nan=False) + "\n"
        return _result_from_model_doc(point, doc, MODEL_FILE, True), MODEL_FILE, text
    except Exception as exc:  # noqa: BLE001 - recorded, see the docstring
        residual = getattr(exc, "residual", None)
        doc = {
            "schema": FAILURE_SCHEMA,
            "sweep": _sweep_block(point, run_id, time.perf_counter() - t0),
            "failure": {
                "kind": type(exc).__name__,
                "message": str(exc).strip() or type(exc).__name__,
                "axis": getattr(exc, "axis", "") or None,
                "residual": residual if isinstance(residual, float) and math.isfinite(residual) else None,
                "condition": None if condition is None else condition.to_dict(),
            },
        }
        # jsonable: a non-finite number the point was asked at (a NaN weight) is null, so
        # the record itself cannot fail to be written.
        text = json.dumps(jsonable(doc), indent=2, allow_nan=False) + "\n"
        return _result_from_failure_doc(point, doc, FAILURE_FILE, True), FAILURE_FILE, text


def _run_chunk(points: Sequence[SweepPoint], run_id: str) -> list[tuple[SweepResult, str, str]]:
    """Compute points one after the other (the task a worker runs)."""
    with _WORKER_LOCK:
        return [_compute_point(p, run_id) for p in points]


def _init_worker() -> None:
    """Pool initializer: leave Ctrl-C to the parent (it stops the pool), and exit when
    the parent dies (a killed parent's pool workers would otherwise wait for work forever)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(0)

    threading.Thread(target=watch, name="jsblin-parent-watch", daemon=True).start()


# --------------------------------------------------------------------------- the calling side


@dataclass(frozen=True)
class SweepProgress:
    """Where a running sweep stands (passed to the ``progress`` callback).

    Attributes
    ----------
    total : int
        Points in the sweep.
    done : int
        Points with a result (found on disk or computed), failures included.
    failed : int
        Of ``done``, the recorded failures.
    skipped : int
        Found done on disk when the run started.
    computed : int
        Computed by this run so far.
    elapsed_s : float
        Since the run started, s.
    remaining_s : float or None
        Estimated time left, s (None until a point was computed).
    last : str or None
        Name of the point that just finished.
    """

    total: int
    done: int
    failed: int
    skipped: int
    computed: int
    elapsed_s: float
    remaining_s: float | None
    last: str | None


@dataclass(frozen=True)
class EnvelopeSeries:
    """One line (or set of markers) of a mode figure across the envelope.

    Attributes
    ----------
    label : str
        Legend text (``"h = 1524 m (5000 ft)"`` or ``"c.g. fwd"``).
    mach : tuple of float
        Achieved Mach of each point, ascending.
    value : tuple of float or None
        The figure at each point (None where the mode was not found).
    point_labels : tuple of str
        Text to mark each point with (the condition id), or empty strings.
    connect : bool
        Draw a line through the points (a grid at one altitude) or markers only
        (named conditions at different altitudes).
    """

    label: str
    mach: tuple[float, ...]
    value: tuple[float | None, ...]
    point_labels: tuple[str, ...]
    connect: bool


@dataclass(frozen=True)
class SweepSummary:
    """Every point of a sweep and what became of it.

    Attributes
    ----------
    out_dir : str
    run_id : str
        This run's id (written into every file it computed).
    results : tuple of SweepResult
        In the sweep's point order.
    total, ok, failed, missing : int
    skipped : int
        Found done on disk when the run started.
    computed : int
        Computed by this run.
    elapsed_s : float
        Wall time of this run, s.
    executor : str
        ``"inline"``, ``"local pool of N"`` or ``"dask <address>"``.
    failure_counts : tuple of (str, int)
        Failure reasons (exception class and trim axis) with their counts, most first.
    interrupted : bool
        The run stopped before every point had a result.
    """

    out_dir: str
    run_id: str
    results: tuple[SweepResult, ...]
    total: int
    ok: int
    failed: int
    missing: int
    skipped: int
    computed: int
    elapsed_s: float
    executor: str
    failure_counts: tuple[tuple[str, int], ...]
    interrupted: bool = False

    def to_dict(self) -> dict[str, Any]:
        """The summary as JSON-ready data: every field, ``results`` as :meth:`SweepResult.to_dict`
        and ``points_per_s``."""
        doc: dict[str, Any] = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "results"}
        doc["failure_counts"] = [list(c) for c in self.failure_counts]
        doc["points_per_s"] = self.points_per_s
        doc["results"] = [r.to_dict() for r in self.results]
        return doc

    @property
    def points_per_s(self) -> float | None:
        """Points computed by this run per second of wall time (None if none)."""
        return self.computed / self.elapsed_s if self.computed and self.elapsed_s > 0 else None

    def series(self, column: str) -> tuple[EnvelopeSeries, ...]:
        """The successful points' ``column`` (a :class:`SweepResult` mode field) against Mach.

        A grid gives one connected series per altitude (and per named configuration,
        c.g., weight and formula); named conditions give one marker series per c.g.,
        weight and formula, each point labelled with its condition.
        """
        if column not in {c for c, _, _ in _MODE_COLUMNS}:
            raise UsageError(f"unknown sweep column {column!r}; known: {', '.join(c for c, _, _ in _MODE_COLUMNS)}")
        groups: "OrderedDict[tuple, list[SweepResult]]" = OrderedDict()
        multi_points = len({r.point.points for r in self.results}) > 1
        for r in self.results:
            if r.status != "ok" or r.mach is None:
                continue
            p = r.point
            grid = p.altitude_ft is not None or p.mach is not None or p.vc_kt is not None
            key = (p.condition_id if grid else None, p.cg, p.weight_kg, p.altitude_ft, p.points)
            groups.setdefault(key, []).append(r)
        out = []
        for (cid, cg, weight, alt_ft, pts), rows in groups.items():
            grid = rows[0].point.condition_id is None or cid is not None
            rows = sorted(rows, key=lambda r: r.mach)
            parts = []
            if cid is not None:
                parts.append(f"{cid}")
            if cg is not None:
                parts.append(f"c.g. {cg}")
            if weight is not None:
                parts.append(f"{weight:g} kg")
            if alt_ft is not None:
                from jsblin.units import ft_to_m

                parts.append(f"h = {ft_to_m(alt_ft):.0f} m ({alt_ft:g} ft)")
            if multi_points:
                parts.append(f"{pts}-point")
            out.append(EnvelopeSeries(
                label=", ".join(parts) or self.results[0].point.aircraft,
                mach=tuple(r.mach for r in rows),
                value=tuple(getattr(r, column) for r in rows),
                point_labels=tuple("" if grid else (r.point.condition_id or "") for r in rows),
                connect=grid))
        return tuple(out)


def _check_existing(point: SweepPoint, path: Path, kind: str) -> dict | None:
    """The document at ``path`` if it is a whole result of this very point, else None.

    Raises UsageError when it is a result of a different sweep under the same name.
    """
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return None  # unreadable or not JSON: computed again (atomic writes make this rare)
    if not isinstance(doc, dict) or not isinstance(doc.get("sweep"), dict):
        return None
    if kind == MODEL_FILE and not _whole_model(doc):
        return None
    if kind == FAILURE_FILE and not isinstance(doc.get("failure"), dict):
        return None
    stored = doc["sweep"].get("point")
    if stored != point.to_dict():
        mine = point.to_dict()
        differ = sorted(k for k in set(mine) | set(stored or {}) if (stored or {}).get(k) != mine.get(k))
        raise UsageError(f"{path} holds {point.name} of a different sweep "
                         f"({', '.join(f'{k}: {(stored or {}).get(k)!r} there, {mine.get(k)!r} now' for k in differ[:3])}); "
                         "use another -o DIR or remove it")
    return doc


def _finite_matrix(value, rows: int, cols: int) -> bool:
    return (isinstance(value, list) and len(value) == rows
            and all(isinstance(row, list) and len(row) == cols
                    and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in row)
                    for row in value))


def _whole_model(doc: dict) -> bool:
    """A stored model counts as done only when A is n x n and B n x m for its own states and
    inputs, every entry finite (a null is a NaN written as JSON), and n is at least the nine
    body-axis states."""
    states, inputs = doc.get("states"), doc.get("inputs")
    if not (isinstance(states, list) and isinstance(inputs, list) and len(states) >= 9 and inputs):
        return False
    n, m = len(states), len(inputs)
    return _finite_matrix(doc.get("A"), n, n) and _finite_matrix(doc.get("B"), n, m)


def _scan(points: Sequence[SweepPoint], out: Path, retry_failed: bool) -> dict[str, SweepResult]:
    """Results already on disk, by point name."""
    found: dict[str, SweepResult] = {}
    for p in points:
        pdir = out / p.name
        if not pdir.is_dir():
            continue
        doc = _check_existing(p, pdir / MODEL_FILE, MODEL_FILE)
        if doc is not None:
            found[p.name] = _result_from_model_doc(p, doc, str(pdir / MODEL_FILE), False)
            continue
        if retry_failed:
            continue
        doc = _check_existing(p, pdir / FAILURE_FILE, FAILURE_FILE)
        if doc is not None:
            found[p.name] = _result_from_failure_doc(p, doc, str(pdir / FAILURE_FILE), False)
    return found


def _chunks(points: Sequence[SweepPoint], workers: int) -> list[list[SweepPoint]]:
    """Points grouped by mass case (so a worker reuses its session), in chunks that
    leave about four per worker for load balance."""
    groups: "OrderedDict[tuple, list[SweepPoint]]" = OrderedDict()
    for p in points:
        cond = point_condition(p, _config(p.aircraft, p.root)[0])
        key = (p.aircraft, p.root, p.fcs, cond.weight_kg, cond.cg_mac, cond.inertia_kg_m2)
        groups.setdefault(key, []).append(p)
    size = max(1, min(16, math.ceil(len(points) / (4 * max(1, workers)))))
    out = []
    for group in groups.values():
        out += [group[i:i + size] for i in range(0, len(group), size)]
    return out


class _DirLock:
    """An exclusive lock on the output directory, released by the OS if the process dies."""

    def __init__(self, out: Path):
        self.path = out / ".jsblin-sweep.lock"
        self.fh = None

    def __enter__(self):
        try:
            import fcntl
        except ImportError:  # not POSIX: no guard
            return self
        self.fh = open(self.path, "a+")
        try:
            fcntl.flock(self.fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.fh.close()
            self.fh = None
            raise UsageError(f"another jsblin sweep is writing into {self.path.parent}; "
                             "wait for it or use another -o DIR") from None
        return self

    def __exit__(self, *exc):
        if self.fh is not None:
            self.fh.close()  # closing releases the flock


def _write_result(out: Path, result: SweepResult, file_name: str, text: str) -> SweepResult:
    pdir = out / result.point.name
    pdir.mkdir(exist_ok=True)
    # A killed run may have left a temporary file (never a partial result file).
    for stale in pdir.glob(".*.json"):
        try:
            stale.unlink()
        except OSError:
            pass
    path = write_text_atomic(pdir / file_name, text)
    if file_name == MODEL_FILE:
        try:
            (pdir / FAILURE_FILE).unlink()  # a retried failure that now succeeded
        except FileNotFoundError:
            pass
    return replace(result, path=str(path))


def _is_dask_client(executor) -> bool:
    return type(executor).__module__.split(".")[0] == "distributed"


def _connect(scheduler: str):
    import re

    if not isinstance(scheduler, str) or not re.fullmatch(r"(tcp|tls)://[^\s/:]+:\d{1,5}", scheduler):
        raise UsageError(f"--scheduler takes tcp://HOST:PORT (or tls://HOST:PORT), got {scheduler!r}")
    try:
        from distributed import Client
    except ImportError:
        raise UsageError("--scheduler needs Dask: pip install 'jsblin[dask]'") from None
    try:
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise JsblinError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None


def run_sweep(points: Sequence[SweepPoint], out_dir: str | os.PathLike, *, workers: int | None = None,
              scheduler: str | None = None, executor: Any = None, retry_failed: bool = False,
              progress: Callable[[SweepProgress], None] | None = None,
              run_id: str | None = None) -> SweepSummary:
    """Compute every point not yet done and write its result under ``out_dir``.

    Parameters
    ----------
    points : sequence of SweepPoint
        From :func:`build_points`.
    out_dir : path-like
        Created if needed. ``<name>/linear_model.json`` or ``<name>/failure.json`` per
        point, then ``summary.csv`` and ``summary.txt``.
    workers : int, optional
        Local process pool size (default ``os.cpu_count()``); 0 computes in this process.
    scheduler : str, optional
        ``tcp://HOST:PORT`` of a Dask scheduler to run on instead.
    executor : concurrent.futures.Executor or distributed.Client, optional
        An executor to reuse (its workers keep their sessions between sweeps); it is
        not shut down.
    retry_failed : bool
        Compute again the points that have a failure record.
    progress : callable, optional
        Called with a :class:`SweepProgress` when the run starts and after each point.
    run_id : str, optional
        Id written into every result this run computes (default: a new random one).

    Returns
    -------
    SweepSummary
        Every point's result, in ``points`` order. After a KeyboardInterrupt or a failed
        executor the exception propagates instead, once the results received so far
        and a summary listing the missing points (``interrupted=True``) are written.

    Raises
    ------
    UsageError
        Contradicting executor options, a bad scheduler address, or ``out_dir`` holding
        results of a different sweep or being written by another sweep.
    JsblinError
        The executor failed (a worker process died, the cluster cannot run jsblin):
        the results received so far are on disk and a rerun resumes.
    """
    if sum(x is not None for x in (workers, scheduler, executor)) > 1:
        raise UsageError("give one of --workers, --scheduler (and an executor), not several")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)):
        raise TypeError(f"workers must be an integer or None, got {type(workers).__name__} {workers!r}")
    if workers is not None and workers < 0:
        raise UsageError(f"--workers must be 0 or more, got {workers!r}")
    if isinstance(points, (str, bytes)) or not isinstance(points, Sequence) \
            or not all(isinstance(p, SweepPoint) for p in points):
        raise TypeError(f"points must be a sequence of SweepPoint (from jsblin.build_points), got {points!r:.80}")
    check_path(out_dir, "out_dir")
    names = [p.name for p in points]
    if len(set(names)) != len(names):
        raise UsageError("sweep points must have unique names")
    out = check_output_dir(out_dir, (SUMMARY_CSV, SUMMARY_TXT))  # before any point is computed
    run_id = run_id or uuid.uuid4().hex[:12]
    own = None
    n_workers = (os.cpu_count() or 1) if workers is None else workers
    if executor is not None:
        how = (f"dask {getattr(getattr(executor, 'scheduler', None), 'address', '')}".rstrip()
               if _is_dask_client(executor) else "executor")
    elif scheduler is not None:
        executor = own = _connect(scheduler)
        how = f"dask {scheduler}"
    else:
        how = "inline" if n_workers == 0 else f"local pool of {n_workers}"
    t0 = time.perf_counter()
    try:
        make_output_dir(out)
        with _DirLock(out):
            return _sweep_locked(points, out, run_id, executor, how, n_workers, retry_failed, progress, t0)
    finally:
        if own is not None:
            own.close()


def _sweep_locked(points, out: Path, run_id: str, executor, how: str, n_workers: int, retry_failed: bool,
                  progress, t0: float) -> SweepSummary:
    found = _scan(points, out, retry_failed)
    todo = [p for p in points if p.name not in found]
    results: dict[str, SweepResult] = dict(found)
    n_failed = sum(r.status == "failed" for r in found.values())
    computed = 0

    def report(last: str | None) -> None:
        if progress is None:
            return
        elapsed = time.perf_counter() - t0
        left = len(todo) - computed
        remaining = elapsed / computed * left if computed else None
        progress(SweepProgress(total=len(points), done=len(results), failed=n_failed, skipped=len(found),
                               computed=computed, elapsed_s=elapsed, remaining_s=remaining, last=last))

    def take(batch: list[tuple[SweepResult, str, str]]) -> None:
        nonlocal computed, n_failed
        for result, file_name, text in batch:
            written = _write_result(out, result, file_name, text)
            results[result.point.name] = written
            computed += 1
            n_failed += written.status == "failed"
            report(result.point.name)

    report(None)
    interrupted = False
    try:
        if not todo:
            pass
        elif executor is not None:
            _run_on(executor, todo, run_id, take)
        elif n_workers == 0:
            for chunk in _chunks(todo, 1):
                take(_run_chunk(chunk, run_id))
        else:
            _run_local(todo, run_id, n_workers, take)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        # Also after an interruption or a lost worker: the summary lists what is missing.
        summary = _summarize(points, results, out, run_id, len(found), computed, time.perf_counter() - t0, how,
                             interrupted or len(results) < len(points))
        _write_summary(out, summary)
    if not summary.interrupted:
        from jsblin.schedule import write_stack

        write_stack(out, summary.results)  # models.npz, models.mat: the models stacked over the grid
    return summary


def _run_local(todo: list[SweepPoint], run_id: str, workers: int, take) -> None:
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    chunks = _chunks(todo, workers)
    import multiprocessing

    # forkserver, not fork: a forked worker would inherit the output directory's lock
    # and hold it after the parent was killed, until it noticed; a rerun must find it free.
    pool = ProcessPoolExecutor(max_workers=min(workers, len(chunks)), initializer=_init_worker,
                               mp_context=multiprocessing.get_context("forkserver"))
    pending = set()
    try:
        pending = {pool.submit(_run_chunk, c, run_id) for c in chunks}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                try:
                    take(fut.result())
                except BrokenProcessPool:
                    raise JsblinError("a sweep worker process died (out of memory, or killed); the results "
                                      "received so far are written: rerun the same command to finish") from None
    finally:
        for fut in pending:
            fut.cancel()
        pool.shutdown(wait=True, cancel_futures=True)


def _run_on(executor, todo: list[SweepPoint], run_id: str, take) -> None:
    if _is_dask_client(executor):
        from distributed import as_completed as dask_completed

        n_workers = max(1, len(executor.scheduler_info().get("workers", {})) or 1)
        # A Dask task costs milliseconds of scheduling and transfer, as much as a point:
        # two tasks per worker, each of several points (in mass-case order, so a worker
        # still reuses its sessions), keep that overhead small beside the work.
        ordered = [p for chunk in _chunks(todo, n_workers) for p in chunk]
        size = max(1, math.ceil(len(ordered) / (2 * n_workers)))
        chunks = [ordered[i:i + size] for i in range(0, len(ordered), size)]
        futures = [executor.submit(_run_chunk, c, run_id, key=f"jsblin-sweep-{run_id}-{c[0].name}", pure=False)
                   for c in chunks]
        try:
            for fut in dask_completed(futures):
                try:
                    batch = fut.result()
                except Exception as exc:  # noqa: BLE001 - the cluster's failure, not a point's
                    raise JsblinError(f"the Dask cluster could not run a sweep task: {type(exc).__name__}: "
                                      f"{str(exc).splitlines()[0] if str(exc) else ''} (do its workers have "
                                      "jsblin installed?); the results received so far are written") from None
                take(batch)
        finally:
            executor.cancel([f for f in futures if not f.done()])
        return
    from concurrent.futures import as_completed

    chunks = _chunks(todo, getattr(executor, "_max_workers", 1) or 1)
    futures = [executor.submit(_run_chunk, c, run_id) for c in chunks]
    try:
        for fut in as_completed(futures):
            take(fut.result())
    finally:
        for f in futures:
            f.cancel()


def _failure_reason(r: SweepResult) -> str:
    return f"{r.failure_kind} on {r.failure_axis}" if r.failure_axis else str(r.failure_kind)


def _summarize(points, results, out, run_id, skipped, computed, elapsed, how, interrupted) -> SweepSummary:
    rows = []
    for p in points:
        r = results.get(p.name)
        rows.append(r if r is not None else SweepResult(point=p, status="missing", computed=False,
                                                        path=str(out / p.name)))
    counts: dict[str, int] = {}
    for r in rows:
        if r.status == "failed":
            counts[_failure_reason(r)] = counts.get(_failure_reason(r), 0) + 1
    return SweepSummary(
        out_dir=str(out), run_id=run_id, results=tuple(rows), total=len(rows),
        ok=sum(r.status == "ok" for r in rows), failed=sum(r.status == "failed" for r in rows),
        missing=sum(r.status == "missing" for r in rows), skipped=skipped, computed=computed,
        elapsed_s=elapsed, executor=how, failure_counts=tuple(sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))),
        interrupted=interrupted)


def read_sweep(points: Sequence[SweepPoint], out_dir: str | os.PathLike) -> SweepSummary:
    """The summary of a sweep from what is on disk, without computing anything."""
    out = Path(out_dir)
    t0 = time.perf_counter()
    found = _scan(points, out, retry_failed=False)
    return _summarize(points, found, out, "", len(found), 0, time.perf_counter() - t0, "none",
                      len(found) < len(points))


# --------------------------------------------------------------------------- tables

_CSV_COLUMNS = ("name", "status", "aircraft", "condition", "cg", "weight_override_kg", "altitude_ft_asked",
                "mach_asked", "vc_kt_asked", "points", "fcs", "axes", "trim", "altitude_m", "mach", "vc_kt",
                "gamma_deg", "alpha_deg", "weight_kg", "cg_mac") + tuple(c for c, _, _ in _MODE_COLUMNS) + (
                "n_error_warnings", "failure_kind", "failure_axis", "failure_residual", "failure_message",
                "run_id", "elapsed_s", "path")


def _csv_value(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def summary_csv(summary: SweepSummary) -> str:
    """The summary as CSV text: one row per point, SI units named in the headers."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_CSV_COLUMNS)
    for r in summary.results:
        p = r.point
        row = [p.name, r.status, p.aircraft, p.condition_id, p.cg, p.weight_kg, p.altitude_ft, p.mach, p.vc_kt,
               p.points, p.fcs, p.axes, r.trim_how, r.altitude_m, r.mach, r.vc_kt, r.gamma_deg, r.alpha_deg,
               r.weight_kg, r.cg_mac] + [getattr(r, c) for c, _, _ in _MODE_COLUMNS] + [
               r.n_error_warnings, r.failure_kind, r.failure_axis, r.failure_residual, r.failure_message,
               r.run_id, r.elapsed_s, r.path]
        w.writerow([_csv_value(v) for v in row])
    return buf.getvalue()


def _g(v: float | None, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}g}"


def format_summary(summary: SweepSummary, *, table: bool = True) -> str:
    """Aligned text: one line per point (``table=True``), then the totals and failure reasons."""
    from jsblin._text import format_table

    lines = []
    if table:
        headers = ["point", "status", "trim", "alt_m", "mach", "sp_zeta", "sp_wn_rad_s", "ph_zeta", "ph_period_s",
                   "dr_zeta", "dr_wn_rad_s", "roll_tau_s", "spiral_tau_s", "note"]
        body = []
        for r in summary.results:
            if r.status == "ok":
                note = (f"{r.n_error_warnings} error warning{'s' if r.n_error_warnings > 1 else ''}"
                        if r.n_error_warnings else "")
                if r.trim_how == "descent_at_thrust_limit":
                    note = ("descent " + (f"{r.gamma_deg:.1f} deg" if r.gamma_deg is not None else "")
                            + (", " + note if note else ""))
            elif r.status == "failed":
                note = (r.failure_message or "").split(";")[0]
                note = note if len(note) <= 70 else note[:67] + "..."
            else:
                note = "not computed"
            body.append([r.point.name, r.status, {"descent_at_thrust_limit": "descent"}.get(r.trim_how, r.trim_how or "-"),
                         "-" if r.altitude_m is None else f"{r.altitude_m:.0f}", _g(r.mach), _g(r.short_period_damping),
                         _g(r.short_period_wn_rad_s), _g(r.phugoid_damping), _g(r.phugoid_period_s),
                         _g(r.dutch_roll_damping), _g(r.dutch_roll_wn_rad_s), _g(r.roll_time_constant_s),
                         _g(r.spiral_time_constant_s), note])
        lines.append(format_table(headers, body, "lllrrrrrrrrrrl"))
        lines.append("")
    rate = summary.points_per_s
    lines.append(f"{summary.total} points: {summary.ok} ok, {summary.failed} failed"
                 + (f", {summary.missing} not computed" if summary.missing else "")
                 + f"; {summary.computed} computed in {summary.elapsed_s:.1f} s"
                 + (f" ({rate:.1f} points/s, {summary.executor})" if rate else f" ({summary.executor})")
                 + (f", {summary.skipped} already in {summary.out_dir}" if summary.skipped else ""))
    if summary.failure_counts:
        lines.append("failed: " + "; ".join(f"{n} x {reason}" for reason, n in summary.failure_counts)
                     + f" (reasons in {summary.out_dir}/<point>/{FAILURE_FILE})")
    if summary.interrupted:
        lines.append("interrupted: rerun the same command to compute the rest")
    return "\n".join(lines)


def _write_summary(out: Path, summary: SweepSummary) -> None:
    with all_or_nothing():  # the two summaries agree: both or neither
        write_text_atomic(out / SUMMARY_CSV, summary_csv(summary))
        write_text_atomic(out / SUMMARY_TXT, format_summary(summary) + "\n")
