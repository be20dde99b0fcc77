"""The one module that talks to JSBSim.

A :class:`Session` loads the socket-free runtime copy of an aircraft (see
:mod:`jsblin.aircraft`), sets and reads the nine body-axis states
(``u, w, q, theta, v, p, r, phi, psi``, SI), then any extra states it was built with
(``with_states``, :mod:`jsblin.extra_states`: the altitude ``h``), and the controls by
name, evaluates
``xdot = f(x, u)`` without integrating, and runs the nonlinear simulation forward.

How ``f(x, u)`` is evaluated (measured on jsbsim 1.3.3): position, then attitude,
then body velocities and rates are written into ``ic/`` properties and ``run_ic()``
runs every model twice with dt = 0 (``FGFDMExec::RunIC``: ``Initialize`` runs them
once, then ``Run`` again); the body accelerations are then read from
``accelerations/*`` and the Euler-angle rates from ``velocities/*dot-rad_sec``. Writing
``velocities/u-fps`` or ``attitude/*`` instead is silently ignored by JSBSim, and a
misspelt property is silently created, so every property jsblin writes is checked to
exist first. Trim status is held on during evaluations so kinematic components (flaps,
gear, speedbrake) sit at their commanded positions and turbines at the steady thrust of
their throttle.

**Converged evaluations.** Some quantities a pass reads come from the pass before
(alpha-dot and the pilot-station accelerations from the previous accelerations,
``aero/cl-squared`` from the previous lift, whatever the FCS reads from later models):
see :mod:`jsblin.carryover`. When the model's files show that no path from the state to
the accelerations crosses more than one such lag, the two passes of one ``run_ic()`` are
exact whatever was evaluated before (the 737). Otherwise the passes are repeated until
xdot stops moving: ``f`` is then the fixed point, the implicit model E xdot = A x + B u
with alpha-dot included. :meth:`Session.pass_stats` says how many passes evaluations took.

**The round Earth.** JSBSim flies a rotating WGS84 Earth. Its Euler-angle rates
(``velocities/thetadot-rad_sec``...) are those of the body rates relative to the Earth,
so on a level flight path, where the local horizon turns under the aircraft at the
transport rate (V_north / (R_meridian + h) about the east axis, V_east / (R_normal + h)
about north), they are not zero although the attitude relative to the horizon does not
change. :meth:`Session.xdot` subtracts the horizon's turn, so ``f`` gives the rates of
the attitude JSBSim reports (``attitude/theta-rad``...), and a steady flight has
``f = 0``; :meth:`Session.horizon_rates_rad_s` gives the body rates of that steady flight.

This is jsblin's one door to JSBSim: no other module of the package imports jsbsim,
names a JSBSim property (besides the aircraft descriptions of :mod:`jsblin.aircraft`) or
sees JSBSim's ft/lbf/slug units; what they need (JSBSim's own trim as a seed, the
properties that recreate a point, fuel freezing) is a method here, in SI.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import re
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator

import numpy as np

from jsblin.aircraft import AircraftConfig, Control, RuntimeModel, build_runtime
from jsblin.carryover import PassPlan, plan_passes
from jsblin.conditions import FlightCondition
from jsblin.engine_states import measure_dynamics, measure_map_lags, place_pistons, find_engine_states
from jsblin.errors import ModelLoadError, PropertyError, UsageError
from jsblin.extra_states import resolve_with, state_names, state_units
from jsblin.carryover import is_fcs_property
from jsblin.fcs_dynamics import DynamicElement, evaluation_coefficients
from jsblin.flightgear import FlightGearProperty, properties_read
from jsblin.linear import BODY_STATES
from jsblin.units import (
    KG_M2_PER_SLUG_FT2,
    KG_PER_LB,
    M_PER_FT,

    N_PER_LBF,
    W_PER_FT_LBF_S,

)

__all__ = ["Session", "MassProperties", "ReferenceGeometry", "JsbsimTrimSeed", "default_jsbsim_root",
           "jsbsim_version", "DEFAULT_DT_S"]

_IC_STATE = ("ic/u-fps", "ic/w-fps", "ic/q-rad_sec", "ic/theta-rad", "ic/v-fps",
             "ic/p-rad_sec", "ic/r-rad_sec", "ic/phi-rad", "ic/psi-true-rad")
# JSBSim's order of writing matters: position, then attitude, then velocities.
_IC_ORDER = (7, 3, 8, 0, 4, 1, 5, 2, 6)
_XDOT = ("accelerations/udot-ft_sec2", "accelerations/wdot-ft_sec2", "accelerations/qdot-rad_sec2",
         "velocities/thetadot-rad_sec", "accelerations/vdot-ft_sec2", "accelerations/pdot-rad_sec2",
         "accelerations/rdot-rad_sec2", "velocities/phidot-rad_sec", "velocities/psidot-rad_sec")
_STATE = ("velocities/u-fps", "velocities/w-fps", "velocities/q-rad_sec", "attitude/theta-rad",
          "velocities/v-fps", "velocities/p-rad_sec", "velocities/r-rad_sec", "attitude/phi-rad",
          "attitude/psi-rad")
_GROUND_CLEARANCE_FT = 5000.0
_STEADY_SOLVES_MAX = 8
_STEADY_STEP_S = 0.5  # FGPropulsion::GetSteadyState's time step
# Zero-dt passes repeated for a model whose files read quantities of the previous pass:
# stop when xdot moves less than this (relative to 1 + |xdot|) and, at the contraction
# rate seen, would move less than that in all the passes to come.
_PASS_TOL = 1e-12
_PASSES_MAX = 60
DEFAULT_DT_S = 1.0 / 120.0
# WGS84 as JSBSim has it (FGInertial: semi-major and semi-minor axes, ft).
_WGS84_A_M = 20925646.32546 * M_PER_FT
_WGS84_B_M = 20855486.5951 * M_PER_FT
_WGS84_E2 = 1.0 - (_WGS84_B_M / _WGS84_A_M) ** 2
# ft -> m for velocities and their derivatives, 1 for angles and rates.
_SI = np.array([M_PER_FT, M_PER_FT, 1.0, 1.0, M_PER_FT, 1.0, 1.0, 1.0, 1.0])


@dataclass(frozen=True)
class _ExtraIO:
    """The JSBSim side of one kind of extra state (:mod:`jsblin.extra_states`).

    ``ic`` sets it for an evaluation (written after the default position and before the
    attitude, so it replaces the default); ``value`` holds it while JSBSim flies; ``rate``
    is its derivative, computed by the same zero-dt pass as the body accelerations;
    ``si`` converts JSBSim's unit to SI; ``at_condition`` is its value at the session's
    flight condition (the trim's).
    """

    ic: str
    value: str
    rate: str
    si: float
    at_condition: Callable[["Session"], float]


_EXTRA_IO = {
    # FGPropagate: position/h-sl-ft is the radius less the sea-level radius (what
    # ic/h-sl-ft sets), velocities/h-dot-fps is -v_down of Tb2l * (u, v, w).
    "altitude": _ExtraIO(ic="ic/h-sl-ft", value="position/h-sl-ft", rate="velocities/h-dot-fps",
                         si=M_PER_FT, at_condition=lambda session: session.alt_m),
}


def _fcs_state_name(element: DynamicElement) -> str:
    """An FCS state's name: the element's output property (an actuator lag's, its actuator's); one
    outside ``fcs/`` (a component named ``ap/roll-cmd-smoother``) under ``fcs/`` all the same
    (``fcs/ap/roll-cmd-smoother``), so that every FCS state is known as one by its name."""
    name = element.output[:-len("-lag")] if element.output.endswith("-actuator-lag") else element.output
    return name if is_fcs_property(name) else "fcs/" + name.lstrip("/")


@dataclass(frozen=True)
class MassProperties:
    """Mass properties read back from JSBSim after loading.

    Attributes
    ----------
    weight_kg : float
        Total mass, kg.
    cg_x_in, cg_z_in : float
        c.g. in JSBSim's structural frame, in.
    cg_mac : float or None
        c.g. as a fraction of the MAC (None if the aircraft has no MAC definition).
    ixx_kg_m2, iyy_kg_m2, izz_kg_m2, ixz_kg_m2 : float
        Inertias about the c.g., kg m^2; ``ixz_kg_m2`` is the product of inertia
        int(x z dm) in body axes, as Table VI gives it (JSBSim's own
        ``inertia/ixz-slugs_ft2`` is its negative).
    """

    weight_kg: float
    cg_x_in: float
    cg_z_in: float
    cg_mac: float | None
    ixx_kg_m2: float
    iyy_kg_m2: float
    izz_kg_m2: float
    ixz_kg_m2: float

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class JsbsimTrimSeed:
    """What JSBSim's own full trim (FGTrim) reached, in radians and control units.

    Attributes
    ----------
    status : str
        ``"converged"``, or ``"failed (<JSBSim's reason>)"``.
    alpha_rad, beta_rad : float or None
        Angle of attack and sideslip FGTrim ended at, rad (None if it failed).
    u : ndarray, shape (m,), or None
        The controls it ended at, in ``Session.controls`` order and control units, with
        the pitch trim it moved folded into the ``elevator`` (None if it failed).
    """

    status: str
    alpha_rad: float | None = None
    beta_rad: float | None = None
    u: np.ndarray | None = None

    @property
    def converged(self) -> bool:
        """Whether FGTrim reported success."""
        return self.u is not None

    def to_dict(self) -> dict:
        """JSON-ready dict (``u`` as a list, or None)."""
        return {"status": self.status, "alpha_rad": self.alpha_rad, "beta_rad": self.beta_rad,
                "u": None if self.u is None else self.u.tolist()}


def default_jsbsim_root() -> Path:
    """The JSBSim root directory of the installed jsbsim wheel (imports jsbsim)."""
    import jsbsim

    return Path(jsbsim.get_default_root_dir())


def jsbsim_version() -> str:
    """The installed jsbsim package's version (imports jsbsim): what ``jsblin --version`` and
    every model's provenance name."""
    import jsbsim

    return jsbsim.__version__


@contextmanager
def _quiet_fds():
    """Send C++ stdout/stderr to a file while JSBSim loads; yield a reader of it.

    JSBSim prints its banner and loading messages on stdout, which would corrupt
    ``--json`` output; on a failure the captured text says why. The jsbsim package
    sends C++ ``std::cout`` through Python's ``sys.stdout``, so that is swapped too:
    redirecting the file descriptors alone misses it whenever ``sys.stdout`` is not the
    process's fd 1 (pytest, Jupyter, ``contextlib.redirect_stdout``).
    """
    import io
    import sys

    captured = tempfile.TemporaryFile(mode="w+b")
    py_text = io.StringIO()
    saved = [os.dup(1), os.dup(2)]
    saved_py = sys.stdout, sys.stderr
    try:
        for stream in saved_py:
            if stream is not None:
                stream.flush()
        os.dup2(captured.fileno(), 1)
        os.dup2(captured.fileno(), 2)
        sys.stdout = sys.stderr = py_text

        def read() -> str:
            captured.flush()
            captured.seek(0)
            return captured.read().decode("utf-8", "replace") + py_text.getvalue()

        yield read
    finally:
        sys.stdout, sys.stderr = saved_py
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved:
            os.close(fd)
        captured.close()


def _last_error_line(text: str) -> str:
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    bad = [ln for ln in lines if any(w in ln.lower() for w in ("error", "could not", "unable", "not found", "fail"))]
    pick = bad[-1] if bad else (lines[-1] if lines else "no message")
    # JSBSim colours its messages with ANSI escapes.
    import re

    return re.sub(r"\x1b\[[0-9;]*m", "", pick)


@dataclass(frozen=True)
class PropellerRpmRate:
    """One propeller's RPM rate at the state last evaluated (:meth:`Session.propeller_rpm_rates`).

    Attributes
    ----------
    engine : int
        JSBSim's engine index.
    rpm : float
        The propeller's RPM (rpm).
    rate_rpm_s : float
        Its rate in flight, FGPropeller's excess torque over its polar inertia (rpm/s).
    engine_power_w, absorbed_power_w : float
        The shaft power the engine gives the propeller and the power the propeller
        absorbs at this RPM and airspeed (W).
    pass_step_s : float
        The time step of the propeller's last pass, s: 0 (a zero-dt pass, whose RPM is
        ``rpm``) or FGPropulsion's steady-state solve's 0.5 (FGTurboProp: its last step
        ended at ``rpm`` from ``rpm - rate_rpm_s * pass_step_s``).
    """

    engine: int
    rpm: float
    rate_rpm_s: float
    engine_power_w: float
    absorbed_power_w: float
    pass_step_s: float

    @property
    def relative_rate_per_s(self) -> float:
        """``|rate| / rpm`` (1/s); the rate itself for a stopped propeller."""
        return abs(self.rate_rpm_s) / self.rpm if self.rpm > 0.0 else abs(self.rate_rpm_s)


def _propeller_inertias_slug_ft2(xml: Path, root: Path) -> dict[int, float]:
    """Each propeller's polar inertia (slug ft^2) by engine index, from the thruster files the
    aircraft's ``<propulsion>`` names (FGPropeller reads ``<ixx>``; JSBSim exposes no property
    of it). Engines whose file or ``<ixx>`` is not found are left out."""
    import xml.etree.ElementTree as ET

    try:
        top = ET.parse(xml).getroot()
    except (OSError, ET.ParseError):
        return {}
    dirs = [xml.parent / "Engines", root / "engine", xml.parent]
    out: dict[int, float] = {}
    for i, engine in enumerate(top.iter("engine")):
        thruster = engine.find("thruster")
        name = thruster.get("file") if thruster is not None else None
        if not name:
            continue
        names = [name] if name.endswith(".xml") else [name + ".xml", name]
        path = next((d / n for d in dirs for n in names if (d / n).is_file()), None)
        try:
            ixx = ET.parse(path).getroot().find("ixx") if path is not None else None
        except (OSError, ET.ParseError):
            ixx = None
        if ixx is None or not (ixx.text or "").strip():
            continue
        value = float(ixx.text)
        if (ixx.get("unit") or "SLUG*FT2").upper() == "KG*M2":
            value /= KG_M2_PER_SLUG_FT2
        out[i] = max(value, 1e-6)  # FGPropeller's floor
    return out


def _engine_out_controls(controls: tuple[Control, ...], engine: int | None
                         ) -> tuple[tuple[Control, ...], tuple[tuple[str, float], ...]]:
    """The controls with engine ``engine``'s throttle taken out of the throttle control, and
    that throttle's property with its idle command (``(name, value)``, JSBSim's units).

    The engine keeps its thrust property, so the trim reports every engine's thrust.

    Raises
    ------
    UsageError
        No throttle, a single engine, or no such engine among the throttle's.
    """
    if engine is None:
        return controls, ()
    k = next((i for i, c in enumerate(controls) if c.thrust_properties), None)
    if k is None or len(controls[k].thrust_properties) < 2:
        n = 0 if k is None else len(controls[k].thrust_properties)
        raise UsageError(f"engine_out needs a throttle of two engines or more; this model's throttle has {n}",
                         parameter="engine_out")
    thr = controls[k]
    want = f"propulsion/engine[{engine}]/thrust-lbs"
    if want not in thr.thrust_properties or len(thr.properties) != len(thr.thrust_properties):
        engines = [re.sub(r"\D", "", p) for p in thr.thrust_properties]
        raise UsageError(f"engine_out must be one of the throttle's engines ({', '.join(engines)}), got {engine}",
                         parameter="engine_out")
    j = thr.thrust_properties.index(want)
    kept = Control(thr.name, thr.properties[:j] + thr.properties[j + 1:], thr.unit, thr.per_property, thr.min,
                   thr.max, thr.table_iii, thr.thrust_properties,
                   (thr.note + "; " if thr.note else "") + f"engine {engine} out (held at idle)")
    return controls[:k] + (kept,) + controls[k + 1:], ((thr.properties[j], thr.min / thr.per_property),)


def _engine_files(xml: Path, root: Path) -> list[tuple[str, str, float | None]]:
    """Each ``<engine>`` of the aircraft, in engine order: its file name, the root tag of that
    file (``piston_engine``, ``turbine_engine``, ``turboprop_engine``, ``rocket_engine``,
    ``electric_engine``; empty when the file is not found) and, for an electric engine, its
    ``<power>`` in W (None otherwise)."""
    import xml.etree.ElementTree as ET

    try:
        top = ET.parse(xml).getroot()
    except (OSError, ET.ParseError):
        return []
    dirs = [xml.parent / "Engines", xml.parent / "engine", root / "engine", xml.parent]
    out: list[tuple[str, str, float | None]] = []
    for engine in top.iter("engine"):
        name = engine.get("file") or ""
        names = [name] if name.endswith(".xml") else [name + ".xml", name]
        path = next((d / n for d in dirs for n in names if name and (d / n).is_file()), None)
        kind, power_w = "", None
        try:
            doc = ET.parse(path).getroot() if path is not None else None
        except (OSError, ET.ParseError):
            doc = None
        if doc is not None:
            kind = doc.tag
            power = doc.find("power")
            if kind == "electric_engine" and power is not None:
                try:
                    factor = 1.0 if (power.get("unit") or "WATTS").upper().startswith("WATT") else 745.7
                    power_w = float(power.text) * factor
                except (TypeError, ValueError):
                    power_w = None
        out.append((name, kind, power_w))
    return out


class Session:
    """A loaded JSBSim aircraft at a flight condition's configuration.

    Parameters
    ----------
    config : AircraftConfig
    root : pathlib.Path
        The JSBSim root the model comes from.
    condition : FlightCondition
        Its weight, c.g., inertias, flaps and gear are applied.
    fcs : str
        ``"on"`` or ``"off"`` (bare airframe).
    extra_functions : tuple
        Extra aerodynamic functions for the runtime copy (see :func:`build_runtime`).
    dt_s : float
        Integration step of :meth:`simulate`, s (default 1/120, JSBSim's usual rate).
        It is set before the model is loaded because JSBSim's FCS components (filters,
        actuators, kinematic elements) compute their coefficients from the step they
        see at loading and keep them: ``set_dt`` afterwards does not change them.
    with_states : tuple of str
        Extra states after the nine body-axis ones, by kind (``("altitude",)`` adds ``h``
        [m]); every state vector this session takes or returns has them.

    Attributes
    ----------
    states : tuple of str
        ``("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")``, then the extra states'
        names (``"h"``).
    state_units : tuple of str
        Their SI units.
    with_states : tuple of str
        The extra states' kinds, in state order.
    engine_states : tuple of EngineState
        With ``engines`` among them, the engine states (:mod:`jsblin.engine_states`), last.
    controls : tuple of Control
    runtime : RuntimeModel
    dt_s : float
    pass_plan : PassPlan
        How many zero-dt passes ``f(x, u)`` needs, from the model's files.
    flightgear_properties : tuple of FlightGearProperty
        The properties only FlightGear provides that the model reads, which jsblin created
        at loading (:mod:`jsblin.flightgear`; empty for most models).
    """

    states = BODY_STATES

    def __init__(self, config: AircraftConfig, root: Path, condition: FlightCondition, fcs: str,
                 extra_functions: tuple[tuple[str, str], ...] = (), dt_s: float = DEFAULT_DT_S,
                 with_states: tuple[str, ...] = ()):
        import jsbsim

        from jsblin._args import check_choice, check_has, check_path

        check_has(config, "config", "an AircraftConfig (from jsblin.resolve_config)", ("controls", "jsbsim_model"))
        check_path(root, "root")
        check_has(condition, "condition", "a FlightCondition (jsblin.named_condition or explicit_condition)",
                  ("altitude_m", "weight_kg"))
        check_choice(fcs, "fcs", ("on", "off"))
        if not (isinstance(dt_s, (int, float)) and math.isfinite(dt_s) and 0.0 < dt_s <= 0.1):
            raise UsageError(f"--dt must be between 0 and 0.1 s, got {dt_s}")
        self.dt_s = float(dt_s)
        extras = resolve_with(with_states)
        self.with_states = tuple(e.kind for e in extras)
        self.states = state_names(self.with_states)
        self.state_units = state_units(self.with_states)
        self.config = config
        self.condition = condition
        self.fcs = fcs
        self._root, self._extra_functions = root, tuple(extra_functions)
        # An engine out leaves the throttle control; its own throttle is held at idle.
        self.controls, held = _engine_out_controls(config.controls(fcs), condition.steady.engine_out)
        self._load_args = (config, root, fcs, extra_functions, dt_s)  # for a retarget that must reload
        self.runtime: RuntimeModel = build_runtime(config, root, condition, fcs, extra_functions,
                                                   fcs_states="fcs" in self.with_states)
        with _quiet_fds() as read:
            fdm = jsbsim.FGFDMExec(str(self.runtime.root))
            fdm.set_debug_level(0)
            fdm.set_dt(self.dt_s)
            try:
                ok = fdm.load_model(self.runtime.model)
            except Exception as exc:  # jsbsim raises BaseError subclasses
                ok = False
                message = str(exc)
            else:
                message = ""
            log = read()
        if not ok:
            raise ModelLoadError(f"JSBSim could not load {config.jsbsim_model!r}: "
                                 f"{message or _last_error_line(log)}")
        self._fdm = fdm
        self._pm = fdm.get_property_manager()
        self.flightgear_properties = self._provide_flightgear_properties()
        # Property nodes by name, once found to exist: JSBSim never removes a node, and a
        # node reads and writes the live value (a name not found is looked up every time).
        self._nodes: dict[str, object] = {}
        self._jsbsim_version = jsbsim_version()
        self.n_engines = fdm.get_propulsion().get_num_engines()
        self._propeller_engines = [i for i in range(self.n_engines)
                                   if self._pm.hasNode(f"propulsion/engine[{i}]/propeller-rpm")]
        # FGTurboProp (it alone ties ielu_intervent) gives no power in its zero-dt phase.
        self._turboprop_engines = [i for i in range(self.n_engines)
                                   if self._pm.hasNode(f"propulsion/engine[{i}]/ielu_intervent")]
        self._propeller_ixx: dict[int, float] | None = None  # slug ft^2 by engine, read when first needed
        self._torque_rates = np.zeros(3)  # p, q, r accelerations of the missing torque, rad/s^2
        self._ic_nodes = [self._node(p) for p in _IC_STATE]
        self._pos_nodes = [self._node(p) for p in ("ic/lat-geod-rad", "ic/long-gc-rad", "ic/h-sl-ft")]
        self._xdot_nodes = [self._node(p) for p in _XDOT]
        self._state_nodes = [self._node(p) for p in _STATE]
        io = [_EXTRA_IO[e.kind] for e in extras if not e.per_engine]
        self._extra_io = io
        self._extra_ic_nodes = [self._node(x.ic) for x in io]
        self._state_nodes += [self._node(x.value) for x in io]
        self._xdot_nodes += [self._node(x.rate) for x in io]
        # --with engines: one state per turbine after the others (jsblin.engine_states); the
        # zero-dt evaluation reads no rate of theirs, the session computes it.
        self.engine_states = find_engine_states(self) if "engines" in self.with_states else ()
        self._engine_dynamics = None  # the turbines', measured at the trim (engine_trim_values)
        self._engines_ready = False  # engine states may be held (after a trim placed them)
        self._holding_rpm = False  # inside an evaluation whose propellers are placed at their states
        self._rpm_states = [j for j, e in enumerate(self.engine_states) if e.quantity == "rpm"]
        self._map_states = [j for j, e in enumerate(self.engine_states) if e.quantity == "map"]
        self._map_lags: dict[int, float] = {}  # FGPiston's manifold-pressure lag by engine, s
        base = 9 + len(io)
        self._engine_slice = slice(base, base + len(self.engine_states))
        self.states = self.states + tuple(e.name for e in self.engine_states)
        self.state_units = self.state_units + tuple(e.unit for e in self.engine_states)
        self._state_nodes += [self._node(e.value_property) for e in self.engine_states]
        self._engine_knob_nodes = [self._node(e.knob_property) for e in self.engine_states]
        # FGPiston's static friction as loaded: what placing a piston engine moves and puts back.
        self.piston_friction0 = [self._engine_knob_nodes[j].get_double_value() for j in self._rpm_states]
        # jsblin.engine_states.place_pistons's warm start: each piston engine's knob Jacobian.
        self.piston_jacobians: dict[int, np.ndarray] = {}
        self._si = np.concatenate([_SI, [x.si for x in io], np.ones(len(self.engine_states))])
        self._control_nodes = [[self._node(p) for p in c.properties] for c in self.controls]
        self._held_controls = [(name, self._node(name).set_double_value, value) for name, value in held]
        self._thrust_nodes = [[self._node(p) for p in c.thrust_properties] for c in self.controls]
        self.throttle_index = next((i for i, c in enumerate(self.controls) if c.thrust_properties), None)
        self._lat_rad, self._lon_rad = 0.0, 0.0
        xml = self.runtime.root / "aircraft" / self.runtime.model / f"{self.runtime.model}.xml"
        self.pass_plan: PassPlan = plan_passes(xml, self.runtime.root)
        self._pass_counts = [0, 0, 0, 0]  # evaluations, passes, most passes, unconverged (since a reset)
        self._vn_node, self._ve_node = self._node("velocities/v-north-fps"), self._node("velocities/v-east-fps")
        self._radii_key = None
        self.fcs_elements: tuple[DynamicElement, ...] = tuple(
            DynamicElement.from_dict(d) for d in self.runtime.patch.get("fcs_dynamics", ()))
        self._fcs_coefficients = self._bind_fcs_coefficients()
        self._bind_fcs_states()
        self._set_fcs_dynamics(flight=False)
        self._bind_hot_paths()
        self._place(condition)

    def _provide_flightgear_properties(self) -> tuple[FlightGearProperty, ...]:
        """Create the properties only FlightGear provides that the model reads and does not
        declare (:mod:`jsblin.flightgear`), before its first pass; the pilot throttles that the
        controls write (``/controls/engines/engine[i]/throttle``) too. Returns the table's
        entries provided, for the one line that names them."""
        provided = []
        for prop in properties_read(self.runtime.root / "aircraft" / self.runtime.model):
            if not self._pm.hasNode(prop.name):
                self._fdm[prop.name] = prop.value  # JSBSim creates a property it is given
                provided.append(prop)
        for c in self.controls:
            for name in c.properties:
                if name.startswith("/controls/") and not self._pm.hasNode(name):
                    self._fdm[name] = 0.0
        return tuple(provided)

    def _bind_hot_paths(self) -> None:
        """Bound node methods for the property reads and writes of ``f(x, u)``.

        A linearization evaluates ``f`` about a hundred times, each with some thirty
        property accesses; looking up a node's method costs about as much as the C++ call
        behind it, so the methods are looked up once here. The nodes themselves are those
        checked to exist at loading.
        """
        self._set_pos = [n.set_double_value for n in self._pos_nodes]
        self._set_ic = [(self._ic_nodes[i].set_double_value, i) for i in _IC_ORDER]
        self._set_extra_ic = [n.set_double_value for n in self._extra_ic_nodes]
        self._get_xdot = [n.get_double_value for n in self._xdot_nodes]
        self._xdot_si = self._si.tolist()
        self._set_control = [(c.per_property, tuple(n.set_double_value for n in nodes))
                             for c, nodes in zip(self.controls, self._control_nodes)]
        self._get_thrust = ([] if self.throttle_index is None else
                            [n.get_double_value for n in self._thrust_nodes[self.throttle_index]])
        self._get_horizon = (self._vn_node.get_double_value, self._ve_node.get_double_value,
                             self._state_nodes[3].get_double_value, self._state_nodes[8].get_double_value)

    def _bind_fcs_coefficients(self) -> list[tuple[object, tuple[float, ...], tuple[float, ...]]]:
        """(node, flight value, evaluation value) of every rewritten filter coefficient
        (:mod:`jsblin.fcs_dynamics`)."""
        out = []
        for element in self.fcs_elements:
            if not element.coefficients:
                continue
            steady = evaluation_coefficients(element, self.dt_s)
            for (prop, flight), evaluation in zip(element.coefficients, steady):
                out.append((self._node(prop), flight, evaluation))
        return out

    def _bind_fcs_states(self) -> None:
        """``--with fcs``: the FCS elements' states after the others (:mod:`jsblin.fcs_dynamics`)."""
        self.fcs_states: tuple[DynamicElement, ...] = ()
        self._fcs_ready = False  # the FCS states may be held (after a trim placed them)
        if "fcs" not in self.with_states:
            return
        second = [e.name for e in self.fcs_elements if e.residualized and e.form == "second_order"]
        if second:
            raise UsageError(f"--with fcs: the second-order filter {second[0]!r} has no state in jsblin yet; "
                             f"--with fcs takes lag, washout, lead-lag filters and actuator lags")
        self.fcs_states = tuple(e for e in self.fcs_elements if e.state)
        if not self.fcs_states:
            raise UsageError(f"--with fcs: {self.config.name!r} has no FCS lag, washout or lead-lag filter "
                             f"nor actuator lag with constant coefficients")
        self._fcs_base = len(self.states)
        self.states = self.states + tuple(_fcs_state_name(e) for e in self.fcs_states)
        self.state_units = self.state_units + ("fcs",) * len(self.fcs_states)
        self._si = np.concatenate([self._si, np.ones(len(self.fcs_states))])
        self._fcs_io = []
        for e in self.fcs_states:
            c1, c2, c3, c4 = (v for _, v in e.coefficients)
            d = c1 / c3  # the high-frequency gain: what the filter passes at once
            dt = self.dt_s * e.channel_rate
            held = (d, 2.0 * d / dt, 1.0, 2.0 / dt)  # deadbeat: output d x input in one pass
            sign, prop = (-1.0, e.input[1:]) if e.input.startswith("-") else (1.0, e.input)
            nodes = [self._node(p) for p, _ in e.coefficients]
            self._fcs_io.append((nodes, held, evaluation_coefficients(e, self.dt_s), self._node(e.state),
                                 self._node(prop).get_double_value, sign, self._node(e.output).get_double_value,
                                 d, (-c4 / c3, (c2 - c1 * c4 / c3) / c3)))

    def fcs_trim_values(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``x`` with the FCS states at their steady values for the trim ``(x, u)``
        (``z = (c2/c4 - c1/c3) input``); ``x`` itself for a session without them."""
        if not self.fcs_states:
            return x
        out = np.array(x, dtype=float)
        out[self._fcs_base:] = math.nan
        self._fcs_ready = False
        self.xdot(out, u)  # the filters at their steady state
        out[self._fcs_base:] = [sign * get_v() * (-b / a) if a != 0.0 else 0.0
                                for _, _, _, _, get_v, sign, _, _, (a, b) in self._fcs_io]
        self._fcs_ready = True
        return out

    def _derivatives_with_fcs(self, x: np.ndarray, u: np.ndarray) -> list[float]:
        """:meth:`_derivatives` with the FCS states: each filter passes ``c1/c3`` of its input
        in the evaluation and the summer after it adds the state; the states' rates
        ``-(c4/c3) z + (c2 - c1 c4/c3)/c3 input`` (JSBSim's lead-lag form, the model's
        coefficients) appended. Entries not finite (the trim's) mean the filters' steady state."""
        z = np.asarray(x, dtype=float)[self._fcs_base:].tolist()
        held = self._fcs_ready and all(math.isfinite(v) for v in z)
        if held:
            for (nodes, coeffs, _, z_node, *_), value in zip(self._fcs_io, z):
                for node, c in zip(nodes, coeffs):
                    node.set_double_value(c)
                z_node.set_double_value(value)
        try:
            xd = self._derivatives_with_engines(x, u) if self.engine_states else self._derivatives_plain(x, u)
            if held:
                rates = [a * value + b * sign * get_v()
                         for (_, _, _, _, get_v, sign, _, _, (a, b)), value in zip(self._fcs_io, z)]
            else:
                rates = [0.0] * len(z)
        finally:
            if held:  # back to the steady state every other user of the session expects
                for nodes, _, steady, z_node, *_ in self._fcs_io:
                    for node, c in zip(nodes, steady):
                        node.set_double_value(c)
                    z_node.set_double_value(0.0)
        xd.extend(rates)
        return xd

    def _set_fcs_dynamics(self, flight: bool) -> None:
        """The FCS filters as JSBSim flies them (``flight``) or at their steady state (evaluations)."""
        for node, flight_value, evaluation_value in self._fcs_coefficients:
            node.set_double_value(flight_value if flight else evaluation_value)

    def _place(self, condition: FlightCondition) -> None:
        """Start the engines and apply the condition's altitude, flaps and gear (not its mass)."""
        config = self.config
        self.condition = condition
        self.alt_m = condition.altitude_m
        # Engine states are placed only after a trim at this condition has measured them.
        self._engines_ready, self._engine_dynamics = False, None
        for i in range(self.n_engines):
            self.set_property(f"propulsion/engine[{i}]/set-running", 1)
        if self._propeller_engines:
            self._start_pistons(condition)
        if condition.flap_deg is not None and config.flap_property:
            self.set_property(config.flap_property, self._flap_norm(condition.flap_deg))
        if condition.gear_down is not None and config.gear_property:
            self.set_property(config.gear_property, 1.0 if condition.gear_down else 0.0)
        # Free air: the terrain goes far below the aircraft so that neither gear contact
        # nor ground effect acts (TM-78710's condition I is at 0 m with the gear down,
        # and its modes are free-air data).
        self.set_property("ic/terrain-elevation-ft", self.alt_m / M_PER_FT - _GROUND_CLEARANCE_FT)
        self.set_property("ic/h-sl-ft", self.alt_m / M_PER_FT)
        self._fdm.set_trim_status(True)
        # JSBSim names the file and line of a failing function on C++ stdout before it raises:
        # kept out of the output, and put in the one-line error.
        with _quiet_fds() as read:
            try:
                self._fdm.run_ic()
                failure = None
            except Exception as exc:  # noqa: BLE001 - jsbsim raises its own BaseError subclasses
                failure = " ".join(str(exc).split()) or type(exc).__name__
                where = re.search(r"In file (.+?): line (\d+)", read())
        if failure is not None:
            at = "" if where is None else f" ({Path(where.group(1)).name}, line {where.group(2)})"
            hint = ""
            if "does not exist" in failure:
                hint = ("; the model reads a property that neither JSBSim, the model nor jsblin's table of "
                        "FlightGear's properties (jsblin/flightgear.py) provides")
            raise ModelLoadError(f"JSBSim cannot run {self.config.jsbsim_model!r}{at}: {failure}{hint}")

    def _start_pistons(self, condition: FlightCondition) -> None:
        """Start the engines; a piston engine that stalls where JSBSim loaded it is started again in
        flight at the condition, as FlightGear starts a model "in air, running".

        ``set-running`` does not start a piston engine; FGPropulsion::InitRunning does, and
        its steady-state solve (0.5-s steps) then decides whether the engine keeps running:
        FGPiston stops it when the RPM falls below 80 % of idle, with no spark (magnetos
        off) or no fuel flow, and nothing restarts it. Started at JSBSim's load state (standing
        still, before any pass has computed the air data) the constant-speed propellers of the
        c182, c310 and Boeing314 stalled their engines there. For them the position, altitude
        and airspeed of the condition are written and the models run, the controls FlightGear
        gives every engine (mixture full rich, magnetos both: FGControls' defaults,
        ``/sim/presets/running``) are set, and InitRunning starts them again. Engines that run
        from the first start keep it (the Short_S23's, whose propellers a start in flight
        leaves at other RPM: it would no longer trim at 98 kt), and so do models without a
        piston engine (FGPiston alone ties ``map-inhg``).
        """
        fdm = self._fdm
        if self.has_property("propulsion/magneto_cmd"):
            self.set_property("propulsion/magneto_cmd", 3)
        fdm.get_propulsion().init_running(-1)
        stalled = [i for i in range(self.n_engines) if self._pm.hasNode(f"propulsion/engine[{i}]/map-inhg")
                   and self.get_property(f"propulsion/engine[{i}]/set-running") < 0.5]
        if not stalled:
            return
        for name, value in (("ic/lat-geod-rad", 0.0), ("ic/long-gc-rad", 0.0),
                            ("ic/h-sl-ft", self.alt_m / M_PER_FT),
                            ("ic/terrain-elevation-ft", self.alt_m / M_PER_FT - _GROUND_CLEARANCE_FT)):
            self.set_property(name, value)
        if condition.mach is not None and condition.hold == "mach":
            self.set_property("ic/mach", condition.mach)
        elif condition.vc_kt is not None:
            self.set_property("ic/vc-kts", condition.vc_kt)
        for i in range(self.n_engines):
            mixture = f"fcs/mixture-cmd-norm[{i}]"
            if self.has_property(mixture):
                self.set_property(mixture, 1.0)
        with _quiet_fds():
            try:
                fdm.run_ic()
            except Exception:  # noqa: BLE001 - the first pass of _place names the failure
                pass
        fdm.get_propulsion().init_running(-1)

    def at_step(self, dt_s: float) -> "Session":
        """A new session of the same aircraft, condition and FCS, loaded for the step ``dt_s`` (s).

        JSBSim's FCS keeps the step of loading, so a flight at another step needs another
        load; this one is untouched. The zero-dt trim and linear model do not depend on it.
        """
        return Session(self.config, self._root, self.condition, self.fcs, self._extra_functions, dt_s=dt_s,
                       with_states=self.with_states)

    def retarget(self, condition: FlightCondition) -> None:
        """Move the loaded aircraft to another condition of the same mass, without reloading.

        The runtime copy holds the mass properties, so only a condition with the same
        weight, c.g. and inertias can reuse it: a sweep then loads JSBSim once per mass
        case instead of once per point (loading costs about 6 ms, a retarget under 1 ms).

        JSBSim is first returned to its state just after loading, then the condition is
        applied exactly as on loading, so ``trim`` and ``linearize`` after a retarget give
        the same numbers, bit for bit, as in a freshly loaded session whatever ran before.
        A plain ``reset_to_initial_conditions`` would not: it keeps JSBSim's initial
        condition, whose aero angles and implied wind (``ic/vw-*``, about 1e-11 ft/s)
        carry the rounding of the last state written, and JSBSim's trim starts from
        them. Loading a ``<planet>`` element that changes nothing is the one call the
        Python binding exposes that runs ``FGInitialCondition::InitializeIC`` and
        re-initializes every model (FCS, engines, tanks).

        That re-initialization loses one thing a model file can hold: FGAerodynamics::InitModel
        drops the ``<aero_ref_pt_shift_x>`` function (``AeroRPShift = 0``), so the aerodynamic
        reference point would stop moving with Mach (the Concorde's moves 50 ft aft at Mach
        0.38, and its retargeted trim came out statically unstable). A model with one (see
        :attr:`_reinit_drops`) is loaded again instead, at the cost of a load.

        Parameters
        ----------
        condition : FlightCondition
            Same ``aircraft``, ``weight_kg``, ``cg_mac`` and ``inertia_kg_m2`` as the
            current condition.

        Raises
        ------
        UsageError
            The mass properties differ (build a new Session), or the condition leaves
            flaps or gear at the model's default where the current one set them (the
            default is not known after loading).
        """
        old = self.condition
        mass = ("weight_kg", "cg_mac", "inertia_kg_m2")
        differ = [k for k in mass if getattr(condition, k) != getattr(old, k)]
        if condition.aircraft != old.aircraft or differ:
            raise UsageError(f"retarget needs the same aircraft and mass properties; "
                             f"{', '.join(differ) or 'aircraft'} differ ({old.aircraft} "
                             f"{[getattr(old, k) for k in differ]} vs {condition.aircraft} "
                             f"{[getattr(condition, k) for k in differ]}): load a new Session")
        for what in ("flap_deg", "gear_down"):
            if getattr(condition, what) is None and getattr(old, what) is not None:
                raise UsageError(f"retarget: the condition leaves {what} at the model's default, which "
                                 f"the loaded session no longer has ({what}={getattr(old, what)!r}): "
                                 "load a new Session")
        if self._reinit_drops or condition.steady.engine_out != old.steady.engine_out:
            # JSBSim's re-initialization would lose part of the model, or the controls
            # change with the engine out: load it again.
            config, root, fcs, extra, dt_s = self._load_args
            self.__init__(config, root, condition, fcs, extra, dt_s, with_states=self.with_states)
            return
        fd, planet = tempfile.mkstemp(prefix="jsblin-planet-", suffix=".xml")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write('<?xml version="1.0"?>\n<planet name="Earth"/>\n')
            with _quiet_fds() as read:
                try:
                    ok, message = self._fdm.load_planet(planet, False), ""
                except Exception as exc:  # jsbsim raises BaseError subclasses
                    ok, message = False, str(exc)
                log = read()
        finally:
            os.unlink(planet)
        if not ok:
            raise ModelLoadError(f"JSBSim could not reset {self.config.jsbsim_model!r} for a retarget: "
                                 f"{message or _last_error_line(log)}")
        self._place(condition)

    # -- properties -------------------------------------------------------------------

    def _node(self, name: str):
        node = self._nodes.get(name)
        if node is None:
            node = self._pm.get_node(name) if self._pm.hasNode(name) else None
            if node is None:
                raise PropertyError(f"JSBSim property {name!r} does not exist in {self.config.jsbsim_model}")
            self._nodes[name] = node
        return node

    def has_property(self, name: str) -> bool:
        """Whether the loaded model has the property ``name``."""
        return bool(self._pm.hasNode(name))

    def set_property(self, name: str, value: float) -> None:
        """Write an existing property; a name that does not exist raises PropertyError."""
        self._node(name).set_double_value(float(value))

    def get_property(self, name: str) -> float:
        """Read an existing property; a name that does not exist raises PropertyError."""
        return self._node(name).get_double_value()

    @functools.cached_property
    def _reinit_drops(self) -> tuple[str, ...]:
        """What JSBSim's model re-initialization (``FGFDMExec::InitializeModels``, run by
        :meth:`retarget`'s planet load) would drop from this model: its aerodynamics'
        ``aero_ref_pt_shift_x`` (FGAerodynamics::InitModel sets the shift function to null)."""
        import xml.etree.ElementTree as ET

        xml = self.runtime.root / "aircraft" / self.runtime.model / f"{self.runtime.model}.xml"
        try:
            top = ET.parse(xml).getroot()
        except (OSError, ET.ParseError):
            return ("an unreadable model file",)
        return ("aero_ref_pt_shift_x",) if top.find("aerodynamics/aero_ref_pt_shift_x") is not None else ()

    @functools.cached_property
    def kinematic_outputs(self) -> tuple[str, ...]:
        """Output properties of the model file's ``<kinematic>`` components (flaps, gear,
        speedbrake): a plain ``run_ic()`` moves them only one frame, so recreating a trim
        in plain JSBSim needs their positions."""
        import xml.etree.ElementTree as ET

        xml = self.runtime.root / "aircraft" / self.runtime.model / f"{self.runtime.model}.xml"
        try:
            top = ET.parse(xml).getroot()
        except (OSError, ET.ParseError):
            return ()
        names = [(k.findtext("output") or "").strip() for k in top.iter("kinematic")]
        return tuple(n for n in names if n and self.has_property(n))

    @property
    def fdm(self):
        """The underlying ``jsbsim.FGFDMExec`` (for cross-checks against JSBSim's own tools)."""
        return self._fdm

    @property
    def jsbsim_version(self) -> str:
        """The jsbsim package version."""
        return self._jsbsim_version

    def _flap_norm(self, flap_deg: float) -> float:
        detents = self.config.flap_detents_deg
        if not detents:
            raise UsageError(f"aircraft {self.config.name!r} has no flap detents to set {flap_deg} deg")
        if not detents[0] <= flap_deg <= detents[-1]:
            raise UsageError(f"flap {flap_deg} deg outside {detents[0]}..{detents[-1]} deg")
        norms = np.linspace(0.0, 1.0, len(detents))
        return float(np.interp(flap_deg, detents, norms))

    # -- states and controls ----------------------------------------------------------

    def _write_state(self, x: np.ndarray) -> None:
        x = np.asarray(x, dtype=float)
        if x.shape != self._si.shape:
            raise UsageError(f"a state of this session has {self._si.size} entries ({', '.join(self.states)}); "
                             f"got shape {x.shape}")
        xe = (x / self._si).tolist()
        set_lat, set_lon, set_h = self._set_pos
        set_lat(self._lat_rad)
        set_lon(self._lon_rad)
        set_h(self.alt_m / M_PER_FT)
        for set_value, value in zip(self._set_extra_ic, xe[9:]):
            set_value(value)
        for set_value, i in self._set_ic:
            set_value(xe[i])

    def full_state(self, x_body: np.ndarray | list[float]) -> np.ndarray:
        """The session's state vector for body-axis states ``x_body`` (9, SI), the extra
        states at their values at the session's condition (``h`` = its altitude)."""
        # One array from one list: the trim builds a state for every residual.
        body = x_body.tolist() if isinstance(x_body, np.ndarray) else list(x_body)
        extra = [io.at_condition(self) for io in self._extra_io]
        if self.engine_states:
            # Not given: at the steady state of the controls (see _hold_engines).
            extra += [math.nan] * len(self.engine_states)
        if self.fcs_states:
            extra += [math.nan] * len(self.fcs_states)  # at their steady state
        return np.array(body + extra, dtype=float)

    def set_controls(self, u: np.ndarray) -> None:
        """Write the controls (control units, in ``self.controls`` order)."""
        for (per, setters), value in zip(self._set_control, u.tolist() if isinstance(u, np.ndarray) else u):
            v = float(value) / per
            for set_value in setters:
                set_value(v)
        for _, set_value, v in self._held_controls:  # an engine out's throttle (JSBSim's trim moves it)
            set_value(v)

    def read_state(self) -> np.ndarray:
        """The current states of the running simulation (``self.states``), SI (psi in (-pi, pi])."""
        x = np.array([n.get_double_value() for n in self._state_nodes]) * self._si[:len(self._state_nodes)]
        x[8] = math.remainder(x[8], 2 * math.pi)
        if self.fcs_states:  # z = output - (c1/c3) input
            x = np.concatenate([x, [get_y() - d * sign * get_v()
                                    for _, _, _, _, get_v, sign, get_y, d, _ in self._fcs_io]])
        return x

    def read_xdot(self) -> np.ndarray:
        """The current state derivative (of ``self.states``), SI."""
        return np.array(self._read_xdot_list())

    def _read_xdot_list(self) -> list[float]:
        # Float by float, as numpy's product rounds them (IEEE double), without its overhead.
        return [get() * si for get, si in zip(self._get_xdot, self._xdot_si)]

    def thrust_n(self) -> float:
        """Total thrust of the throttle's engines now, N (0 if the aircraft has no throttle)."""
        if self.throttle_index is None:
            return 0.0
        return sum([get() for get in self._get_thrust]) * N_PER_LBF

    def engines_without_thrust(self) -> str:
        """Why the engines may give no thrust, in the model's terms: each engine's file and kind,
        and whether JSBSim has it running (for a trim whose thrust does not move with the throttle).

        A liquid rocket's thrust is its propellant flow over the time step (FGRocket), which a
        zero-dt evaluation has not; an electric engine of 0 W is a model without power (the
        Pterosaur's ``dummy``); a piston engine stops when its RPM falls below 80 % of idle,
        without spark or without fuel flow (FGPiston::doEngineStartup).
        """
        xml = self.runtime.root / "aircraft" / self.runtime.model / f"{self.runtime.model}.xml"
        parts = []
        for i, (name, kind, power_w) in enumerate(_engine_files(xml, self.runtime.root)):
            kind_text = kind.replace("_", " ") if kind else "engine of unknown kind"
            if kind == "electric_engine" and power_w == 0.0:
                state = "of 0 W: the model gives it no power"
            elif kind == "rocket_engine":
                state = "whose thrust JSBSim computes from the propellant burnt over a time step, none at dt = 0"
            else:
                running = self.has_property(f"propulsion/engine[{i}]/set-running") and \
                    self.get_property(f"propulsion/engine[{i}]/set-running") > 0.5
                state = "running" if running else "not running"
            article = "an" if kind_text[0] in "aeiou" else "a"
            parts.append(f"engine {i} {name!r}, {article} {kind_text} {state}")
        return "; ".join(parts) if parts else "no engine"

    def propeller_rpms(self) -> list[float]:
        """RPM of each engine's propeller now, in engine order (engines without one left out)."""
        return [self.get_property(f"propulsion/engine[{i}]/propeller-rpm") for i in self._propeller_engines]

    def propeller_rpm_rates(self) -> list[PropellerRpmRate]:
        """Each propeller's RPM rate in flight at the state last evaluated, from JSBSim's own
        quantities: no evaluation leaves the RPM, which FGPropeller integrates over the time
        step (zero in an evaluation) as ``(engine power - absorbed power) / omega / Ixx``.

        FGPropeller exposes the absorbed power (``propeller-power-ftlbps``) and its torque
        reaction ``-sense * engine power / max(omega, 0.01)`` (``propeller-torque-ftlb``), from
        which the engine's power follows; the polar inertia comes from the thruster's file.
        An evaluation computes them at the trim's airframe state, at the engine power of
        flight: FGTurbine's and FGPiston's zero-dt passes give their running power (the
        C130's rate from them, -20696 rpm/s, is the one its first flight step takes); for
        FGTurboProp, which gives no power at dt = 0, the evaluation ends with a pass of the
        steady-state solve (see :meth:`_settle`), a 0.5-s step whose rate this is.

        Returns
        -------
        list of PropellerRpmRate
            In engine order; engines without a propeller, or whose ``<ixx>`` is not found,
            left out.
        """
        if not self._propeller_engines:
            return []
        if self._propeller_ixx is None:
            xml = self.runtime.root / "aircraft" / self.runtime.model / f"{self.runtime.model}.xml"
            self._propeller_ixx = _propeller_inertias_slug_ft2(xml, self.runtime.root)
        out = []
        for i in self._propeller_engines:
            ixx = self._propeller_ixx.get(i)
            if ixx is None:
                continue
            base = f"propulsion/engine[{i}]/"
            rpm = self.get_property(base + "propeller-rpm")
            omega = rpm / 60.0 * 2.0 * math.pi
            engine_power = -self.get_property(base + "propeller-sense") * self.get_property(
                base + "propeller-torque-ftlb") * max(omega, 0.01)
            absorbed = self.get_property(base + "propeller-power-ftlbps")
            excess_torque = (engine_power - absorbed) / (omega if omega > 0.01 else 1.0)
            out.append(PropellerRpmRate(engine=i, rpm=rpm, rate_rpm_s=excess_torque / ixx / (2.0 * math.pi) * 60.0,
                                        engine_power_w=engine_power * W_PER_FT_LBF_S,
                                        absorbed_power_w=absorbed * W_PER_FT_LBF_S,
                                        pass_step_s=_STEADY_STEP_S if i in self._turboprop_engines else 0.0))
        return out

    def body_load_factors(self) -> tuple[float, float, float]:
        """JSBSim's load factors (Nx, Ny, Nz) at the state last evaluated, g: the specific force
        (aerodynamic and propulsive, no gravity) along the body axes over standard gravity, Nz
        positive up (FGAuxiliary; Ny is what a slip ball shows)."""
        return (self.get_property("accelerations/Nx"), self.get_property("accelerations/Ny"),
                self.get_property("accelerations/Nz"))

    def engine_thrusts_n(self) -> list[float]:
        """Thrust of each engine of the throttle control, N."""
        if self.throttle_index is None:
            return []
        return [n.get_double_value() * N_PER_LBF for n in self._thrust_nodes[self.throttle_index]]

    def xdot(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``f(x, u)``: the state derivative at state ``x`` (SI) and controls ``u``, SI.

        Nothing is integrated: the aircraft is placed at ``x`` and the models run with
        dt = 0 until the derivatives are those of ``x`` alone (see :meth:`_settle`). The
        Euler-angle rates are relative to the local horizon, which turns under a moving
        aircraft (see :meth:`horizon_rates_rad_s`).
        """
        return np.array(self._derivatives(x, u))

    def _derivatives(self, x: np.ndarray, u: np.ndarray) -> list[float]:
        """:meth:`xdot` as a list of floats (:meth:`xdot` and :meth:`evaluate` make one array of it)."""
        if self.engine_states or self.fcs_states:
            if self.fcs_states:
                return self._derivatives_with_fcs(x, u)
            return self._derivatives_with_engines(x, u)
        return self._derivatives_plain(x, u)

    def _derivatives_plain(self, x: np.ndarray, u: np.ndarray) -> list[float]:
        self.set_controls(u)
        self._write_state(x)
        settled = self._settle()
        xd = settled.tolist() if settled is not None else self._read_xdot_list()
        self._finish(x, xd)
        return xd

    @property
    def fcs_state_steps(self) -> np.ndarray:
        """The FCS states' perturbation sizes (their properties' units): 1e-3, or 1e-3 of the state
        when larger (the rates are linear in the state; the step is only for the airframe's side)."""
        return np.array([1e-3] * len(self.fcs_states), dtype=float)

    def _finish(self, x: np.ndarray, xd: list[float]) -> None:
        """The turboprops' missing torque, and the horizon's turn taken out of the Euler rates (in place)."""
        if self._turboprop_engines:
            tp, tq, tr = self._torque_rates.tolist()
            xd[5] += tp
            xd[2] += tq
            xd[6] += tr
        self._remove_horizon_turn(x, xd)

    def _derivatives_with_engines(self, x: np.ndarray, u: np.ndarray) -> list[float]:
        """:meth:`_derivatives` of a session with engine states (kept apart so the plain path
        costs nothing more): the engines placed at their states, their rates appended."""
        self.set_controls(u)
        engine_rates, held_rpm = self._hold_engines(x, u)
        self._write_state(x)
        base = self._engine_slice.start
        if held_rpm:
            # Each piston engine's propeller RPM and manifold pressure at their states.
            map_targets = place_pistons(self, [float(x[base + j]) for j in self._rpm_states],
                                        [float(x[base + j]) for j in self._map_states])
        self._holding_rpm = held_rpm
        try:
            settled = self._settle()
        finally:
            self._holding_rpm = False
        xd = settled.tolist() if settled is not None else self._read_xdot_list()
        if held_rpm:
            rates = {r.engine: r.rate_rpm_s for r in self.propeller_rpm_rates()}
            for j in self._rpm_states:
                engine_rates[j] = rates.get(self.engine_states[j].engine, 0.0)
            for j, target in zip(self._map_states, map_targets):
                lag = self._map_lags[self.engine_states[j].engine]
                engine_rates[j] = (target - float(x[base + j])) / lag
        xd.extend(engine_rates)
        self._finish(x, xd)
        return xd

    def _hold_engines(self, x, u) -> tuple[list[float], bool]:
        """Put each turbine's thrust at its N2 state for this evaluation: the engine states'
        rates (N2 in %/s; NaN for the pistons', which the evaluation gives) and whether the
        pistons are to be placed at theirs (:func:`jsblin.engine_states.place_pistons`).

        The engine's own throttle command is set to the one whose steady N2 is the state, so
        FGTurbine's zero-dt ``Trim()`` computes the thrust of that N2 (see
        :mod:`jsblin.engine_states`). Engine entries that are not finite (a state built by
        :meth:`full_state` during the trim) mean the engines' steady state for ``u``: the
        throttle acts directly and the rates are zero.
        """
        n = len(self.engine_states)
        values = np.asarray(x, dtype=float)[self._engine_slice]
        if not self._engines_ready or not np.all(np.isfinite(values)):
            return [0.0] * n, False
        k = self.throttle_index
        cmd = float(u[k]) / self.controls[k].per_property
        dynamics = {d.engine: d for d in self._engine_dynamics}
        rates = []
        for state, node, value in zip(self.engine_states, self._engine_knob_nodes, values.tolist()):
            if state.quantity == "n2":
                dyn = dynamics[state.engine]
                node.set_double_value(dyn.throttle_of_n2(value))
                rates.append(dyn.n2_rate_pct_s(value, cmd))
            else:
                rates.append(math.nan)  # filled after the evaluation (propeller_rpm_rates)
        return rates, bool(self._rpm_states)

    def engine_steady_values(self, x: np.ndarray, u: np.ndarray) -> list[float]:
        """Each engine state's value (N2, %) at FGPropulsion's steady state for ``(x, u)``.

        Runs JSBSim's steady-state solve (0.5-s steps until the thrust is steady), after which
        FGTurbine's N2 is the throttle's target; later zero-dt evaluations are not moved by
        it (FGTurbine's zero-dt phase reads the throttle alone).
        """
        self.set_controls(u)
        self._write_state(x)
        self._fdm.run_ic()
        self._fdm.get_propulsion().get_steady_state()
        return [self.get_property(e.value_property) for e in self.engine_states]

    def engine_trim_values(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``x`` with the engine states at their steady values for the trim ``(x, u)``, and
        the engines' dynamics measured there (:func:`jsblin.engine_states.measure_dynamics`);
        ``x`` itself for a session without engine states."""
        if not self.engine_states:
            return x
        n = len(self.engine_states)
        body = np.array(x, dtype=float)
        body[self._engine_slice] = math.nan
        self._engines_ready = False
        self._engine_dynamics = measure_dynamics(self, body, u)
        self._map_lags = measure_map_lags(self, body, u)
        dynamics = {d.engine: d for d in self._engine_dynamics}
        k = self.throttle_index
        cmd = float(u[k]) / self.controls[k].per_property
        self.xdot(body, u)  # the propellers at their steady RPM for the trim
        out = body.copy()
        out[self._engine_slice] = [dynamics[e.engine].steady_n2_pct(cmd) if e.quantity == "n2" else self.get_property(e.value_property)
                    for e in self.engine_states]
        self._engines_ready = True
        return out

    @property
    def engine_dynamics(self):
        """The engines' dynamics measured at the last trim (:class:`jsblin.engine_states.EngineDynamics`), or ()."""
        return self._engine_dynamics or ()

    def _transport_rate(self, v_north: float, v_east: float) -> tuple[float, float, float]:
        """The local NED frame's turn rate (north, east, down components), rad/s, for a
        ground velocity (m/s) over JSBSim's WGS84 ellipsoid at the session's position:
        (V_east / (R_n + h), -V_north / (R_m + h), -V_east tan(lat) / (R_n + h)), R_m and
        R_n the meridian and prime-vertical radii of curvature."""
        key = (self.alt_m, self._lat_rad)
        if self._radii_key != key:
            s_lat = math.sin(self._lat_rad)
            k = 1.0 - _WGS84_E2 * s_lat * s_lat
            self._inv_rn = 1.0 / (_WGS84_A_M / math.sqrt(k) + self.alt_m)
            self._inv_rm = 1.0 / (_WGS84_A_M * (1.0 - _WGS84_E2) / k**1.5 + self.alt_m)
            self._tan_lat = math.tan(self._lat_rad)
            self._radii_key = key
        return v_east * self._inv_rn, -v_north * self._inv_rm, -v_east * self._tan_lat * self._inv_rn

    @property
    def latitude_rad(self) -> float:
        """Geodetic latitude the session flies at, rad (the equator)."""
        return self._lat_rad

    def horizon_rates_rad_s(self, x: np.ndarray) -> np.ndarray:
        """Body rates (p, q, r) at which the local horizon turns for state ``x``, rad/s.

        The transport rate of the local NED frame (see :meth:`_transport_rate`) in body
        axes. A body that turns at these rates relative to the Earth (as JSBSim's p, q, r
        are) keeps its attitude to the horizon: level flight north at the equator at
        232.3 m/s and 6096 m (the 737 at TM-78710 condition VI) needs q = -3.66e-5 rad/s.
        """
        # The nine body-axis states lead any state vector (extra states follow psi).
        u, w, _, theta, v, _, _, phi, psi = (x.tolist() if isinstance(x, np.ndarray) else list(x))[:9]
        if phi == 0.0 and psi == 0.0:  # wings level, heading north: every trim
            return np.array(self.level_horizon_rates_rad_s(u, w, v, theta))
        st, ct = math.sin(theta), math.cos(theta)
        sf, cf, sp, cp = math.sin(phi), math.cos(phi), math.sin(psi), math.cos(psi)
        # Body to NED (the transpose of T_l2b for the 3-2-1 Euler angles).
        r11, r12, r13 = ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp
        r21, r22, r23 = ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp
        r31, r32, r33 = -st, sf * ct, cf * ct
        rn, re, rd = self._transport_rate(r11 * u + r12 * v + r13 * w, r21 * u + r22 * v + r23 * w)
        return np.array([r11 * rn + r21 * re + r31 * rd, r12 * rn + r22 * re + r32 * rd,
                         r13 * rn + r23 * re + r33 * rd])

    def level_horizon_rates_rad_s(self, u_m_s: float, w_m_s: float, v_m_s: float,
                                  theta_rad: float) -> tuple[float, float, float]:
        """(p, q, r) of :meth:`horizon_rates_rad_s` for wings level flight heading north
        (phi = psi = 0, every trim), rad/s, on floats: the trim needs them in every residual."""
        st, ct = math.sin(theta_rad), math.cos(theta_rad)
        rn, re, rd = self._transport_rate(ct * u_m_s + st * w_m_s, v_m_s)
        return ct * rn - st * rd, re, st * rn + ct * rd

    def _remove_horizon_turn(self, x: np.ndarray, xd: list[float]) -> None:
        """Turn JSBSim's Euler-angle rates (of the body rates relative to the Earth) into
        the rates of the attitude to the local horizon, in place.

        The Euler kinematics are linear in the body rates, so the horizon's share is
        subtracted; for a turn (rho_n, rho_e, rho_d) of the reference frame it is
        theta_dot = rho_e cos(psi) - rho_n sin(psi), phi_dot = (rho_n cos(psi) +
        rho_e sin(psi)) / cos(theta), psi_dot = rho_d + phi_dot sin(theta). The ground
        velocity is JSBSim's own (``velocities/v-north-fps``, ``v-east-fps``).
        """
        if self._radii_key != (self.alt_m, self._lat_rad):
            self._transport_rate(0.0, 0.0)  # refreshes the radii
        # Scalars straight from JSBSim's nodes: this runs in every evaluation.
        get_vn, get_ve, get_theta, get_psi = self._get_horizon
        v_n = get_vn() * M_PER_FT
        v_e = get_ve() * M_PER_FT
        rn, re, rd = v_e * self._inv_rn, -v_n * self._inv_rm, -v_e * self._tan_lat * self._inv_rn
        theta, psi = get_theta(), get_psi()
        sp, cp = math.sin(psi), math.cos(psi)
        roll = (rn * cp + re * sp) / math.cos(theta)
        xd[3] -= re * cp - rn * sp
        xd[7] -= roll
        xd[8] -= rd + roll * math.sin(theta)

    def _settle(self) -> np.ndarray | None:
        """Run the models at dt = 0 until the derivatives belong to the state written.

        ``run_ic()`` runs them twice. When :attr:`pass_plan` says that is exact (no path
        from the state to the accelerations crosses more than one quantity of the previous
        pass), nothing more is done. Otherwise single passes (``run()`` with integration
        suspended, which moves nothing) are repeated until xdot moves less than 1e-12
        relative and, at the contraction rate seen between passes, would move less than
        that in all the passes to come; a model whose passes do not contract (a loop gain
        of 1 or more) stops at 60 passes and counts as unconverged in :meth:`pass_stats`.

        With propellers, FGPropulsion's steady-state solve (what FGTrim uses) first puts
        the RPM, a state of its own that a zero-dt evaluation would leave where the last
        one put it, at the steady value of these controls and airspeed; it is repeated
        until the accelerations stop moving (about 3 solves, leaving ~1e-13). Turboprops
        give no power at dt = 0, so their propellers' torque is added (see
        :meth:`_turboprop_torque_rates`).

        Returns the state derivative it last read (SI) when nothing has run since, so that
        the caller need not read it again, else None.
        """
        fdm = self._fdm
        fdm.run_ic()
        passes = 2
        # The last xdot read while settling, when nothing has run since (None: not read).
        settled = None
        if self._propeller_engines and not self._holding_rpm:
            prop = fdm.get_propulsion()
            before = self.read_xdot()
            for _ in range(_STEADY_SOLVES_MAX):
                prop.get_steady_state()
                fdm.run_ic()
                passes += 2
                now = self.read_xdot()
                if np.all(np.abs(now - before) <= 1e-12 * (1.0 + np.abs(now))):
                    break
                before = now
            settled = now
        if not self.pass_plan.single_run_ic:
            more, settled = self._iterate_passes(settled)
            passes += more
        if self._turboprop_engines:
            self._torque_rates = self._turboprop_torque_rates()
            settled = None  # its steady-state solve ran the engines
        counts = self._pass_counts
        counts[0] += 1
        counts[1] += passes
        counts[2] = max(counts[2], passes)
        return settled

    def _turboprop_torque_rates(self) -> np.ndarray:
        """Body angular accelerations (p, q, r), rad/s^2, of the propeller torque that a
        zero-dt pass leaves out for turboprops.

        In its zero-dt phase FGTurboProp gives no power (``HP = 0``), so FGPropeller's
        torque reaction ``-sense * power / omega`` is zero in every evaluation while the
        thrust (from the RPM) is right; in flight the torque is there (the DHC6: -1880
        lbf ft of roll per engine at 5000 ft, 100 kt, both turning the same way). A steady-
        state solve runs the engines as in flight; the change of the propulsion moments it
        makes, through the inertia tensor, is added to f. Only the moments change (the
        thrust and the RPM are already steady), and they enter the angular accelerations
        linearly.
        """
        names = ("moments/l-prop-lbsft", "moments/m-prop-lbsft", "moments/n-prop-lbsft")
        zero_dt = np.array([self.get_property(n) for n in names])
        self._fdm.get_propulsion().get_steady_state()
        flying = np.array([self.get_property(n) for n in names])
        g = self.get_property
        # FGMassBalance: ixz is the tensor element J13, ixy and iyz the negatives of theirs.
        ixy, ixz, iyz = -g("inertia/ixy-slugs_ft2"), g("inertia/ixz-slugs_ft2"), -g("inertia/iyz-slugs_ft2")
        J = np.array([[g("inertia/ixx-slugs_ft2"), ixy, ixz], [ixy, g("inertia/iyy-slugs_ft2"), iyz],
                      [ixz, iyz, g("inertia/izz-slugs_ft2")]])
        return np.linalg.solve(J, flying - zero_dt)

    def _iterate_passes(self, before: np.ndarray | None = None) -> tuple[int, np.ndarray]:
        """Repeat zero-dt passes until xdot is the fixed point: the passes it took and the
        last xdot read (SI). ``before`` is xdot now, when it was just read."""
        fdm = self._fdm
        if before is None:
            before = self.read_xdot()
        last_move = math.inf
        fdm.suspend_integration()
        try:
            for n in range(1, _PASSES_MAX + 1):
                fdm.run()
                now = self.read_xdot()
                move = float(np.max(np.abs(now - before) / (1.0 + np.abs(now))))
                rate = move / last_move  # 0 on the first pass (last_move is inf)
                # Contracting at ``rate``, the passes to come still move xdot by
                # move * rate / (1 - rate) in all.
                if move == 0.0 or (move <= _PASS_TOL and rate < 1.0 and move * rate / (1.0 - rate) <= _PASS_TOL):
                    return n, now
                before, last_move = now, move
        finally:
            fdm.resume_integration()
        self._pass_counts[3] += 1
        return _PASSES_MAX, before

    def pass_stats(self, reset: bool = True) -> dict:
        """How many zero-dt model passes the evaluations since the last reset took.

        Returns
        -------
        dict
            ``max`` and ``mean`` passes per evaluation (``run_ic()`` counts 2),
            ``evaluations``, ``unconverged`` (evaluations whose passes did not settle)
            and ``method`` (why: one ``run_ic`` is exact, or the fixed point of the
            passes, from :attr:`pass_plan`).
        """
        n, total, most, unconverged = self._pass_counts
        stats = {"max": most, "mean": total / n if n else 0.0, "evaluations": n, "unconverged": unconverged,
                 "method": self.pass_plan.reason}
        if reset:
            self._pass_counts = [0, 0, 0, 0]
        return stats

    def evaluate(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``f(x, u)`` followed by the total thrust (N): a vector of ``len(self.states) + 1``.

        The thrust rides along so the throttle's column of B can be divided by
        dT/d(throttle) from the very same evaluations.
        """
        xd = self._derivatives(x, u)
        xd.append(self.thrust_n())
        return np.array(xd)

    # -- the atmosphere, as JSBSim has it ------------------------------------------------

    def true_airspeed_m_s(self, *, mach: float | None = None, vc_kt: float | None = None) -> float:
        """True airspeed for a Mach number or calibrated airspeed at the session's altitude."""
        self.set_property("ic/h-sl-ft", self.alt_m / M_PER_FT)
        if mach is not None:
            self.set_property("ic/mach", mach)
        elif vc_kt is not None:
            self.set_property("ic/vc-kts", vc_kt)
        else:
            raise UsageError("a speed is needed: Mach or calibrated airspeed")
        return self.get_property("ic/vt-fps") * M_PER_FT

    def air_data(self) -> dict:
        """Mach, calibrated airspeed (kt), true airspeed (m/s), alpha, beta (rad) and dynamic
        pressure (Pa) of the state last evaluated."""
        return {
            "mach": self.get_property("velocities/mach"),
            "vc_kt": self.get_property("velocities/vc-kts"),
            "vt_m_s": self.get_property("velocities/vt-fps") * M_PER_FT,
            "alpha_rad": self.get_property("aero/alpha-rad"),
            "beta_rad": self.get_property("aero/beta-rad"),
            "qbar_pa": self.get_property("aero/qbar-psf") * N_PER_LBF / M_PER_FT**2,
        }

    def mass_properties(self) -> MassProperties:
        """Weight, c.g. and inertias as JSBSim has them now."""
        cg_x = self.get_property("inertia/cg-x-in")
        le, chord = self.config.mac_leading_edge_x_in, self.config.mac_chord_ft
        return MassProperties(
            weight_kg=self.get_property("inertia/weight-lbs") * KG_PER_LB,
            cg_x_in=cg_x,
            cg_z_in=self.get_property("inertia/cg-z-in"),
            cg_mac=None if le is None or chord is None else (cg_x - le) / (chord * 12.0),
            ixx_kg_m2=self.get_property("inertia/ixx-slugs_ft2") * KG_M2_PER_SLUG_FT2,
            iyy_kg_m2=self.get_property("inertia/iyy-slugs_ft2") * KG_M2_PER_SLUG_FT2,
            izz_kg_m2=self.get_property("inertia/izz-slugs_ft2") * KG_M2_PER_SLUG_FT2,
            # JSBSim's inertia/ixz-slugs_ft2 is the tensor element, -int(x z dm).
            ixz_kg_m2=-self.get_property("inertia/ixz-slugs_ft2") * KG_M2_PER_SLUG_FT2,
        )

    # -- JSBSim's own trim, and the point in plain JSBSim ----------------------------------

    def jsbsim_trim_seed(self, vt_m_s: float, gamma_rad: float, u_start: np.ndarray) -> JsbsimTrimSeed:
        """Run JSBSim's full trim (FGTrim mode 1) from wings-level flight and read its answer.

        FGTrim starts at the session's altitude, true airspeed ``vt_m_s`` and flight-path
        angle ``gamma_rad``, with zero bank, sideslip, heading and body rates, and the
        controls ``u_start``. It stops at body accelerations of about 1e-3 ft/s^2, so its
        answer is a starting point for a finer solve, not a trim.

        FGTrim balances pitch with the pitch-trim command, which the FCS adds to the
        elevator command: on success that command is folded into the ``elevator`` control
        of the answer and zeroed in JSBSim, and so are the roll- and yaw-trim commands, so
        that later evaluations see ``u`` alone. On failure FGTrim itself has put the
        commands back where it found them.

        Parameters
        ----------
        vt_m_s : float
            True airspeed, m/s.
        gamma_rad : float
            Flight-path angle, rad.
        u_start : ndarray, shape (m,)
            Controls to start from, control units.

        Returns
        -------
        JsbsimTrimSeed
            Its status, and on success the angle of attack, sideslip and controls reached.
        """
        import jsbsim

        self.set_property("ic/h-sl-ft", self.alt_m / M_PER_FT)
        self.set_property("ic/vt-fps", vt_m_s / M_PER_FT)
        self.set_property("ic/gamma-deg", math.degrees(gamma_rad))
        for p in ("ic/phi-rad", "ic/beta-rad", "ic/psi-true-rad", "ic/p-rad_sec", "ic/q-rad_sec", "ic/r-rad_sec"):
            self.set_property(p, 0.0)
        self.set_controls(u_start)
        self._fdm.run_ic()
        try:
            # Through FGFDMExec.do_trim: a write of simulation/do_simple_trim would let the
            # C++ exception abort. FGTrim prints its verdicts on stdout, which --json
            # output must not carry.
            with _quiet_fds():
                self._fdm.do_trim(1)
        except jsbsim.TrimFailureError as exc:
            return JsbsimTrimSeed(f"failed ({str(exc).strip() or 'TrimFailureError'})")
        except Exception as exc:  # noqa: BLE001 - JSBSim raises its own BaseError
            return JsbsimTrimSeed(f"failed ({exc})")
        finally:
            # FGTrim ends by switching trim status off; the session's evaluations need it
            # on, or kinematic parts (the speedbrake) move one frame per f(x, u) and every
            # evaluation depends on the one before.
            self._fdm.set_trim_status(True)
        alpha = self.get_property("aero/alpha-rad")
        beta = self.get_property("aero/beta-rad")
        u = []
        for c in self.controls:
            norm = self.get_property(c.properties[0])
            if c.name == "elevator" and self.has_property("fcs/pitch-trim-cmd-norm"):
                norm += self.get_property("fcs/pitch-trim-cmd-norm")
                self.set_property("fcs/pitch-trim-cmd-norm", 0.0)
            u.append(norm * c.per_property)
        for p in ("fcs/roll-trim-cmd-norm", "fcs/yaw-trim-cmd-norm"):
            if self.has_property(p):
                self.set_property(p, 0.0)
        return JsbsimTrimSeed("converged", alpha, beta, np.array(u))

    def recreate_properties(self, x: np.ndarray, u: np.ndarray) -> dict[str, float]:
        """Property values that put a fresh FGFDMExec of the runtime copy at ``(x, u)`` on ``run_ic()``.

        Besides the state and the controls: the terrain the session put far below the
        aircraft (without it TM-78710's condition I, at 0 m, sits on the runway), the
        engines running, and the positions of kinematic parts (a plain ``run_ic()``
        without trim status moves the gear, flaps and speedbrake only one frame from the
        model's initial positions).

        Parameters
        ----------
        x : ndarray, shape (n,)
            States (``self.states``), SI; extra states sit at their condition values, which
            the position written here already gives.
        u : ndarray, shape (m,)
            Controls in ``self.controls`` order, control units.

        Returns
        -------
        dict
            JSBSim property name -> value in JSBSim's units (ft, rad, normalized commands).
        """
        props = {"ic/terrain-elevation-ft": self.get_property("ic/terrain-elevation-ft"),
                 "ic/lat-geod-rad": 0.0, "ic/long-gc-rad": 0.0, "ic/h-sl-ft": self.alt_m / M_PER_FT}
        for i in range(self.n_engines):
            props[f"propulsion/engine[{i}]/set-running"] = 1.0
        for name, value in zip(_IC_STATE, np.asarray(x, dtype=float)[:len(_IC_STATE)] / _SI):
            props[name] = float(value)
        for c, value in zip(self.controls, u):
            for p in c.properties:
                props[p] = float(value) / c.per_property
        for name, _, value in self._held_controls:
            props[name] = value
        if self.condition.flap_deg is not None and self.config.flap_property:
            props[self.config.flap_property] = self.get_property(self.config.flap_property)
        if self.condition.gear_down is not None and self.config.gear_property:
            props[self.config.gear_property] = self.get_property(self.config.gear_property)
        for name in self.kinematic_outputs:
            props[name] = self.get_property(name)
        return props

    @contextmanager
    def constant_mass(self) -> Iterator[None]:
        """Freeze fuel burn while JSBSim flies inside the block, then restore the setting.

        A linear model is for a constant mass, and JSBSim keeps the fuel it burns across
        runs: at TM-78710's condition VI the 737 burns about 2 lb/s, so each 20 s run
        would start 40 lb lighter than the last, off its trim, and the unforced drift
        would grow run after run. A model without ``propulsion/fuel_freeze`` is left alone.
        """
        prop = "propulsion/fuel_freeze"
        if not self.has_property(prop):
            yield
            return
        old = self.get_property(prop)
        self.set_property(prop, 1.0)
        try:
            yield
        finally:
            self.set_property(prop, old)

    # -- the nonlinear simulation -------------------------------------------------------

    def simulate(self, x0: np.ndarray, u: np.ndarray, dt_s: float | None = None, *,
                 constant_mass: bool = True) -> np.ndarray:
        """Run JSBSim forward from ``x0`` with the control history ``u``.

        The flight starts steady when ``x0, u[0]`` is a trim of :func:`jsblin.trim.trim`:
        the state is settled by the same converged zero-dt passes as ``f(x, u)``, the
        engines leave JSBSim's zero-dt trim phase at their steady state (FGTurboProp
        would otherwise put N1 back to idle on the first step: the DHC6 loses 45 % of
        its thrust), and the fuel is frozen (the linear model is for a constant mass).

        Parameters
        ----------
        x0 : ndarray, shape (n,)
            Initial state (``self.states``), SI.
        u : ndarray, shape (N, m)
            Controls at each sample, control units; ``u[k]`` acts during step k.
        dt_s : float, optional
            Integration step, s: the session's :attr:`dt_s`, the only step its FCS was
            loaded for (given, it must equal it).
        constant_mass : bool
            Freeze the fuel while flying (:meth:`constant_mass`), then restore it.

        Returns
        -------
        ndarray, shape (N, n)
            The states at each sample, SI; row 0 is the state JSBSim starts from.
        """
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if dt_s is not None and not math.isclose(float(dt_s), self.dt_s, rel_tol=1e-12, abs_tol=0.0):
            raise UsageError(f"this session was loaded for a step of {self.dt_s:g} s, not {dt_s:g} s: JSBSim's "
                             f"FCS filters keep the step of loading, so load a Session with dt_s={dt_s:g}")
        n = u.shape[0]
        fdm = self._fdm
        # FGLinearization and FGTrim can leave the step at 0.
        fdm.set_dt(self.dt_s)
        self.set_controls(u[0])
        self._write_state(x0)
        fdm.set_trim_status(True)
        self._settle()
        if not self.pass_plan.single_run_ic:
            # At the fixed point now: once more through run_ic, so that the integrators'
            # derivative history (FGPropagate::InitializeDerivatives) is the fixed point's.
            fdm.run_ic()
        if self.n_engines:
            # Leaves the engines' zero-dt trim phase at their steady state (FGTurboProp
            # resets N1 to idle on leaving it inside a time step, FGTurbine sets its
            # spools to the throttle's steady values); nothing else moves.
            fdm.get_propulsion().get_steady_state()
        # From here the engines and kinematic parts follow their own dynamics, and the FCS
        # filters, left at their steady state by the evaluation, theirs.
        fdm.set_trim_status(False)
        self._set_fcs_dynamics(flight=True)
        out = np.empty((n, len(self.states)))
        out[0] = self.read_state()
        try:
            with self.constant_mass() if constant_mass else contextlib.nullcontext():
                # FGFDMExec::Run() first integrates with the derivatives of the previous
                # frame, then runs the models. So the forces that carry x[k] to x[k+1] are
                # computed at the end of the run() that returns x[k]: u[k] is set before that
                # run, which holds it over [t_k, t_k+1] (the first step uses the settled
                # evaluation at u[0]).
                for k in range(1, n):
                    self.set_controls(u[k])
                    fdm.run()
                    out[k] = self.read_state()
        finally:
            fdm.set_trim_status(True)
            self._set_fcs_dynamics(flight=False)
        return out

    def _simulate_sampling(self, x0: np.ndarray, u: np.ndarray, sample) -> np.ndarray:
        """:meth:`simulate`, calling ``sample()`` at every sample just before its state is read."""
        read = self.read_state

        def read_and_sample() -> np.ndarray:
            sample()
            return read()

        self.read_state = read_and_sample  # simulate reads every sample through it
        try:
            return self.simulate(x0, u)
        finally:
            del self.read_state

    def simulate_recording(self, x0: np.ndarray, u: np.ndarray,
                           properties: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`simulate`, also reading JSBSim properties at every sample.

        For what validation must see inside the FCS (an actuator's command and output),
        which no state holds.

        Parameters
        ----------
        x0, u
            As :meth:`simulate` (the session's step, fuel frozen).
        properties : tuple of str
            Existing JSBSim properties (a name that does not exist raises PropertyError).

        Returns
        -------
        states : ndarray, shape (N, 9)
            As :meth:`simulate`, SI.
        values : ndarray, shape (N, len(properties))
            The properties at each sample, in their own (JSBSim) units; row 0 at the start.
        """
        nodes = [self._node(p) for p in properties]
        values: list[list[float]] = []
        states = self._simulate_sampling(x0, u, lambda: values.append([n.get_double_value() for n in nodes]))
        return states, np.array(values, dtype=float).reshape(len(values), len(nodes))

    def simulate_derivatives(self, x0: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                                          np.ndarray]:
        """:meth:`simulate`, also reading the state derivative, the propellers' RPM and the altitude.

        For what validation compares with the zero-dt evaluations at the flown states: the
        accelerations JSBSim's flight integrates, and the quantities outside the nine states
        that shape them.

        Parameters
        ----------
        x0, u
            As :meth:`simulate` (the session's step, fuel frozen).

        Returns
        -------
        states : ndarray, shape (N, 9)
            As :meth:`simulate`, SI.
        xdot : ndarray, shape (N, 9)
            The state derivative JSBSim computed at each sample (:meth:`read_xdot`, SI: the
            Euler-angle rates relative to the Earth); row k is that of ``states[k]`` and ``u[k]``.
        rpm : ndarray, shape (N, number of propellers)
            :meth:`propeller_rpms` at each sample.
        alt_m : ndarray, shape (N,)
            Altitude above sea level, m.
        """
        altitude = self._node("position/h-sl-ft")
        xdot: list[np.ndarray] = []
        rpm: list[list[float]] = []
        alt: list[float] = []

        def sample() -> None:
            xdot.append(self.read_xdot())
            rpm.append(self.propeller_rpms())
            alt.append(altitude.get_double_value() * M_PER_FT)

        states = self._simulate_sampling(x0, u, sample)
        return (states, np.array(xdot), np.array(rpm, dtype=float).reshape(len(rpm), len(self._propeller_engines)),
                np.array(alt))

    def control_index(self, name: str) -> int:
        """Position of the control ``name``; an unknown name raises UnknownNameError."""
        from jsblin.errors import UnknownNameError

        for i, c in enumerate(self.controls):
            if c.name == name:
                return i
        raise UnknownNameError(f"unknown control {name!r}; {self.config.name} has: "
                               f"{', '.join(c.name for c in self.controls)}")

    # -- aerodynamic reference data and coefficients, SI -------------------------------

    def reference_geometry(self) -> ReferenceGeometry:
        """The loaded model's aerodynamic reference lengths and area (``metrics/*``), SI."""
        return ReferenceGeometry(span_m=self.get_property("metrics/bw-ft") * M_PER_FT,
                                 area_m2=self.get_property("metrics/Sw-sqft") * M_PER_FT**2,
                                 chord_m=self.get_property("metrics/cbarw-ft") * M_PER_FT)

    def dynamic_pressure_pa(self) -> float:
        """Dynamic pressure of the state last evaluated, Pa."""
        from jsblin.units import PA_PER_PSF

        return self.get_property("aero/qbar-psf") * PA_PER_PSF

    def mass_kg(self) -> float:
        """Total mass as JSBSim has it now, kg."""
        from jsblin.units import KG_PER_SLUG

        return self.get_property("inertia/mass-slugs") * KG_PER_SLUG

    def lateral_aero_coefficients(self, qbar_pa: float | None = None) -> np.ndarray:
        """``(CY, Cl, Cn)`` of the state last evaluated: body-axis aerodynamics about the c.g.

        The side force (``forces/fby-aero-lbs``, body y) over ``qbar S`` and the rolling and
        yawing moments (``moments/l-aero-lbsft``, ``n-aero-lbsft``, which JSBSim has
        transferred from the aerodynamic reference point to the c.g.) over ``qbar S b``.

        Parameters
        ----------
        qbar_pa : float, optional
            The dynamic pressure to normalize by, Pa (default: the state's own). A
            derivative measured about a trim normalizes every perturbed state by the
            trim's, so that the rounding of ``V`` in the perturbed states does not enter.
        """
        from jsblin.units import PA_PER_PSF

        qbar_psf = self.get_property("aero/qbar-psf") if qbar_pa is None else qbar_pa / PA_PER_PSF
        qs = qbar_psf * self.get_property("metrics/Sw-sqft")
        qsb = qs * self.get_property("metrics/bw-ft")
        return np.array([self.get_property("forces/fby-aero-lbs") / qs,
                         self.get_property("moments/l-aero-lbsft") / qsb,
                         self.get_property("moments/n-aero-lbsft") / qsb])

    @staticmethod
    def lateral_increment_functions(increments: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
        """``extra_functions`` (see :func:`jsblin.aircraft.build_runtime`) adding lateral
        derivative increments ``Delta C = dC s`` to the aerodynamics.

        Parameters
        ----------
        increments : tuple of (str, str)
            ``(name, property)``: a derivative of AEDC-TR-75 Eq. 92 (``CYb`` ... ``Cnr``)
            and the property that will hold its increment ``dC`` (declared here, value 0).

        Side-force terms go to the SIDE axis (wind y, which is body y at zero sideslip),
        applied at the c.g. (``apply_at_cg``: no moment from the reference-point arm),
        ``qbar S dC s``; rolling and yawing terms to ROLL and YAW (body axes),
        ``qbar S b dC s``; ``s`` is ``aero/beta-rad``, or ``aero/bi2vel`` times the body
        rate ``velocities/p-aero-rad_sec`` or ``r-aero-rad_sec``.
        """
        out: list[tuple[str, str]] = []
        for _, prop in increments:
            out.append(("", f'<property value="0">{prop}</property>'))
        for name, prop in increments:
            kind, var = name[:-1], name[-1]
            props = ["aero/qbar-psf", "metrics/Sw-sqft"]
            if kind != "CY":
                props.append("metrics/bw-ft")
            props += list(_INCREMENT_VARIABLE[var]) + [prop]
            body = "".join(f"<property>{p}</property>" for p in props)
            at_cg = ' apply_at_cg="true"' if kind == "CY" else ""
            unit = "lbs" if kind == "CY" else "lbsft"
            out.append((_INCREMENT_AXIS[kind],
                        f'<function name="jsblin/increment/{name}-{unit}"{at_cg}>'
                        f"<description>jsblin derivative increment: delta {name} times "
                        f"{_INCREMENT_DESCRIPTION[var]}</description><product>{body}</product></function>"))
        return tuple(out)


@dataclass(frozen=True)
class ReferenceGeometry:
    """The aerodynamic reference data of a JSBSim model (its ``<metrics>``), SI.

    Attributes
    ----------
    span_m : float
        Wing span b (``metrics/bw-ft``).
    area_m2 : float
        Wing area S (``metrics/Sw-sqft``).
    chord_m : float
        Mean aerodynamic chord (``metrics/cbarw-ft``).
    """

    span_m: float
    area_m2: float
    chord_m: float


# What a lateral derivative increment multiplies, for Session.lateral_increment_functions:
# the JSBSim aerodynamic axis of each force, and the properties of each variable.
_INCREMENT_AXIS = {"CY": "SIDE", "Cl": "ROLL", "Cn": "YAW"}
_INCREMENT_VARIABLE = {
    "b": ("aero/beta-rad",),
    "p": ("aero/bi2vel", "velocities/p-aero-rad_sec"),
    "r": ("aero/bi2vel", "velocities/r-aero-rad_sec"),
}
_INCREMENT_DESCRIPTION = {"b": "beta", "p": "p_hat", "r": "r_hat"}
