"""The properties FlightGear gives the JSBSim models it flies, which standalone JSBSim does not.

Several models of the JSBSim wheel are written for FlightGear and read properties that
FlightGear's own subsystems create and write every frame: its pilot controls
(``/controls/...``, FGControls), its gear and pushback models (``/gear/...``,
``/sim/model/pushback/...``). Loaded by JSBSim alone, a function that reads one stops the
model's first pass (``FGPropertyValue::GetValue() The property ... does not exist``).
jsblin provides them before that pass, at the value FlightGear starts them with (FGControls'
initial values; its pushback detached; free air), and says which it provided.

:data:`FLIGHTGEAR_PROPERTIES` is the table: name, value, and why that value. Two entries are
not FlightGear's but the model's own slips, which FlightGear would trip on too: they are
provided at the value that leaves the flight they model alone, and the table says so.

FlightGear also copies its pilot's throttle, ``/controls/engines/engine[i]/throttle``, into
JSBSim's ``fcs/throttle-cmd-norm[i]`` every frame; a model that reads the former (the
fokker50, the p51d) gets jsblin's throttle written to both (:func:`pilot_throttles`).

This module never imports jsbsim; it reads the model's files as text.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

__all__ = ["FlightGearProperty", "FLIGHTGEAR_PROPERTIES", "properties_read", "pilot_throttles",
           "describe_provided"]


@dataclass(frozen=True)
class FlightGearProperty:
    """One property a model may read that only FlightGear provides.

    Attributes
    ----------
    name : str
        The property as the model's files name it.
    value : float
        The value jsblin sets it to before the model's first pass.
    why : str
        Where FlightGear (or the model) would take it from, and why that value.
    """

    name: str
    value: float
    why: str


FLIGHTGEAR_PROPERTIES: tuple[FlightGearProperty, ...] = (
    FlightGearProperty("/gear/gear/wow", 0.0,
                       "FlightGear's weight on wheels of gear 0 (FGJSBsim copies gear/unit[0]/WOW); jsblin flies "
                       "free air, so 0 (dr1, fokker100: their pushback system's test)"),
    FlightGearProperty("/sim/model/pushback/position-norm", 0.0,
                       "FlightGear's pushback tractor's position; 0: not attached, so the pushback force stays 0 "
                       "(dr1, fokker100)"),
    FlightGearProperty("/sim/model/pushback/kp", 0.0,
                       "the pushback PID's gains, from FlightGear's pushback configuration; the PID is not "
                       "triggered while the tractor is detached, 0 (dr1, fokker100)"),
    FlightGearProperty("/sim/model/pushback/ki", 0.0, "as /sim/model/pushback/kp"),
    FlightGearProperty("/sim/model/pushback/kd", 0.0, "as /sim/model/pushback/kp"),
    FlightGearProperty("/controls/flight/wing-fold", 0.0,
                       "FGControls' wing_fold, false at start: wings spread (Pterosaur)"),
    FlightGearProperty("fcs/flaps-pos-deg", 0.0,
                       "not FlightGear's: the L17's flap normalizer reads it while its flap kinematic writes "
                       "fcs/flap-pos-deg (a misspelling in L17.xml); 0: flaps up, where jsblin's generic "
                       "controls leave the flaps"),
    FlightGearProperty("systems/radar/range", 1.0,
                       "not FlightGear's: the f104's radar scope scale (Systems/radar.xml) divides by it, set by its "
                       "FlightGear instruments; no force or moment reads the scale, 1 keeps it finite"),
)

# The pilot's throttle of engine i, as FlightGear's FGControls names it ("engine" is engine[0]).
_THROTTLE = re.compile(r"/controls/engines/engine(?:\[(\d+)\])?/throttle\b")


def _model_text(model_dir: Path) -> str:
    """Every XML file of a model's folder (systems and engines included), as one text."""
    parts = []
    for dirpath, _, files in os.walk(model_dir, followlinks=True):
        for name in sorted(files):
            if name.lower().endswith(".xml"):
                try:
                    parts.append((Path(dirpath) / name).read_text(encoding="utf-8", errors="replace"))
                except OSError:
                    continue
    return "\n".join(parts)


def properties_read(model_dir: Path) -> tuple[FlightGearProperty, ...]:
    """The entries of :data:`FLIGHTGEAR_PROPERTIES` that the model's files name.

    Parameters
    ----------
    model_dir : pathlib.Path
        The model's folder (``<root>/aircraft/<model>``).

    Returns
    -------
    tuple of FlightGearProperty
        In table order. Whether JSBSim already has one (a model may declare it with
        ``<property>``) is for the caller to check after loading: those are left alone.
    """
    text = _model_text(model_dir)
    return tuple(p for p in FLIGHTGEAR_PROPERTIES if re.search(re.escape(p.name) + r"(?![\w\[/-])", text))


def pilot_throttles(model_dir: Path, n_engines: int) -> tuple[str, ...]:
    """FlightGear's pilot throttles (``/controls/engines/engine[i]/throttle``) that the model
    reads, for its engines ``0 .. n_engines - 1``, in engine order."""
    found = {int(m.group(1) or 0) for m in _THROTTLE.finditer(_model_text(model_dir))}
    return tuple(f"/controls/engines/engine[{i}]/throttle" for i in range(n_engines) if i in found)


def describe_provided(provided: tuple[FlightGearProperty, ...]) -> str:
    """One line naming the properties provided and their values (empty when none)."""
    if not provided:
        return ""
    items = ", ".join(f"{p.name} = {p.value:g}" for p in provided)
    return f"FlightGear properties the model reads, provided as FlightGear starts them (jsblin/flightgear.py): {items}"
