"""The bare airframe of any JSBSim aircraft: the surface deflections its aerodynamics reads as inputs.

``--fcs off`` on an aircraft without a jsblin folder (or one without ``[fcs_off]``) takes the
flight control system out of the loop: the runtime copy keeps every FCS and system
component except those that write the surface deflections the aerodynamics reads, and
jsblin writes those deflections itself, in deg. Feedback paths into the surfaces (yaw
dampers, stability augmentation, autopilots) then act on nothing; what the FCS computes
for the aerodynamics besides the surfaces (flaps, speedbrakes, leading-edge schedules,
``fcs/elevator-pos-norm`` from the deflection) keeps being computed from the same inputs.

How the surfaces are found (from the model's own files, never from a list of aircraft):

- the properties under ``fcs/`` that the ``<aerodynamics>`` functions read (``<property>``
  and ``<independentVar>``);
- per axis, the one that names it (``elevator``, ``aileron``, ``rudder``), in JSBSim's order
  of preference: FGFCS's own tied deflections (``fcs/elevator-pos-rad``,
  ``fcs/left-aileron-pos-rad``, ``fcs/rudder-pos-rad``, which keep ``fcs/mag-*`` in step),
  then any ``-rad``, ``-deg``, ``-norm`` deflection, then one ending in ``-pos`` (taken in
  rad, and said so: the c172x's ``fcs/effective-aileron-pos``); commands (``-cmd-``) and
  magnitudes (``mag-``) are not deflections;
- when the aerodynamics reads both ailerons, the right one is the left one negated (the
  convention of JSBSim's aircraft: the right aileron's scale reads ``-roll command``), by a
  ``pure_gain`` the runtime copy adds: the input is the antisymmetric deflection (a model
  with differential travel, the T38's +0.75/-1 left and +0.65/-1 right, keeps its
  differential only through its FCS, ``--fcs on``);
- the travel from the component that wrote the deflection: an ``aerosurface_scale``'s
  ``<range>``, else its ``<clipto>``; else +-30 deg, said in the control's note.

An axis without a deflection the aerodynamics reads (an elevon airplane, a model whose
aerodynamics is in another file) makes the bare airframe unknown, with the reason.

This module reads and rewrites XML only; it never imports jsbsim.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from jsblin.carryover import component_property
from jsblin.fcs_dynamics import inline_system, system_sections

__all__ = ["BareSurface", "find_surfaces", "apply_bare_airframe"]

_AXES = ("elevator", "aileron", "rudder")
_PREFERRED = {"elevator": "fcs/elevator-pos-rad", "aileron": "fcs/left-aileron-pos-rad", "rudder": "fcs/rudder-pos-rad"}


def _right_of(prop: str) -> str | None:
    """The right aileron's deflection for a left one (``fcs/left-aileron-pos-norm`` ->
    ``fcs/right-aileron-pos-norm``), None for any other property."""
    return prop.replace("fcs/left-aileron-", "fcs/right-aileron-", 1) if prop.startswith("fcs/left-aileron-") else None
_DEG_PER = {"rad": 180.0 / math.pi, "deg": 1.0, "norm": 1.0}
_DEFAULT_TRAVEL_DEG = 30.0
# FGFCS::bind: the deflections it ties itself.
_FGFCS_TIED = re.compile(r"fcs/(elevator|left-aileron|right-aileron|rudder|flap|speedbrake|spoiler)-pos-(rad|deg|norm)")


@dataclass(frozen=True)
class BareSurface:
    """One surface deflection of the bare airframe.

    Attributes
    ----------
    axis : str
        ``"elevator"``, ``"aileron"`` or ``"rudder"``.
    property : str
        The deflection the aerodynamics reads (``fcs/elevator-pos-rad``).
    unit : str
        The control's unit: ``"deg"`` for a ``-rad`` or ``-deg`` deflection, ``"norm"`` for a normalized one.
    per_property : float
        Control units per property unit (180/pi for ``-rad``).
    min, max : float
        The travel, in control units.
    note : str
        Where the travel came from, and the right aileron's rule.
    """

    axis: str
    property: str
    unit: str
    per_property: float
    min: float
    max: float
    note: str


def _aerodynamics(top: ET.Element, xml: Path) -> ET.Element | str | None:
    """The ``<aerodynamics>`` element, read from its file when it names one (the Short_S23's
    ``Systems/datcom_aero``), or why it cannot be read."""
    aero = top.find("aerodynamics")
    if aero is None or not aero.get("file"):
        return aero
    name = aero.get("file")
    for path in (xml.parent / name, xml.parent / f"{name}.xml"):
        if path.is_file():
            try:
                return ET.parse(path).getroot()
            except ET.ParseError as exc:
                return f"its aerodynamics file {name} is not valid XML ({exc})"
    return f"its aerodynamics file {name} is not found"


def _aero_reads(top: ET.Element, xml: Path) -> set[str]:
    aero = _aerodynamics(top, xml)
    if not isinstance(aero, ET.Element):
        return set()
    return {e.text.strip() for e in aero.iter() if e.tag in ("property", "independentVar") and e.text
            and e.text.strip().startswith("fcs/")}


def _unit(prop: str) -> str | None:
    m = re.search(r"-(rad|deg|norm)$", prop)
    return m.group(1) if m else None


def _unit_or_rad(prop: str) -> str:
    return _unit(prop) or "rad"


def _choose(axis: str, reads: set[str]) -> str | None:
    if _PREFERRED[axis] in reads:
        return _PREFERRED[axis]
    candidates = sorted(p for p in reads if axis in p and "-cmd" not in p and "mag-" not in p and _unit(p)
                        and "right-" not in p)
    candidates += sorted(p for p in reads if axis in p and "-cmd" not in p and "mag-" not in p and _unit(p)
                         and "right-" in p)
    for unit in ("rad", "deg", "norm"):
        for p in candidates:
            if _unit(p) == unit:
                return p
    # A deflection whose name carries no unit (the c172x's fcs/effective-aileron-pos): taken
    # in rad, the unit of FGFCS's own deflections, and said so in the control's note.
    bare = sorted(p for p in reads if axis in p and p.endswith("-pos") and "mag-" not in p)
    return bare[0] if bare else None


def _writes(comp: ET.Element) -> set[str]:
    out = {o.text.strip() for o in comp.findall("output") if o.text}
    if comp.get("name"):
        out.add(component_property(comp.get("name")))
    return out


def _travel(comp: ET.Element | None) -> tuple[float, float] | None:
    """The output's travel: an aerosurface_scale's ``<range>`` times its ``<gain>``
    (FGGain::Run multiplies by the gain after mapping onto the range), else the ``<clipto>``."""
    if comp is None:
        return None
    for tag in ("range", "clipto"):
        e = comp.find(tag)
        if e is None:
            continue
        try:
            lo, hi = float((e.findtext("min") or "").strip()), float((e.findtext("max") or "").strip())
            gain = float((comp.findtext("gain") or "1").strip()) if tag == "range" else 1.0
        except ValueError:
            continue
        lo, hi = sorted((lo * gain, hi * gain))
        if hi > lo:
            return lo, hi
    return None


def find_surfaces(top: ET.Element, xml: Path, root: Path) -> tuple[BareSurface, ...] | str:
    """The bare airframe's surfaces of a model, or the reason there are none.

    Parameters
    ----------
    top : xml.etree.ElementTree.Element
        The model's ``<fdm_config>`` (not changed).
    xml, root : pathlib.Path
        The aircraft file and the JSBSim root (for system files).

    Returns
    -------
    tuple of BareSurface or str
        Elevator, aileron and rudder; or one line saying what was not found.
    """
    aero = _aerodynamics(top, xml)
    if isinstance(aero, str):
        return aero
    reads = _aero_reads(top, xml)
    chosen = {axis: _choose(axis, reads) for axis in _AXES}
    missing = [a for a, p in chosen.items() if p is None]
    if missing:
        return (f"its aerodynamics reads no {' or '.join(missing)} deflection (it reads: "
                f"{', '.join(sorted(reads)) or 'no fcs/ property'})")
    writers: dict[str, ET.Element] = {}
    for _, _, body in system_sections(top, xml, root):
        for channel in body.findall("channel"):
            for comp in channel:
                for p in _writes(comp):
                    writers.setdefault(p, comp)
    out = []
    for axis in _AXES:
        prop = chosen[axis]
        unit = _unit_or_rad(prop)
        per = _DEG_PER[unit]
        travel = _travel(writers.get(prop))
        if travel is None:
            lo, hi = (-_DEFAULT_TRAVEL_DEG, _DEFAULT_TRAVEL_DEG) if unit != "norm" else (-1.0, 1.0)
            note = f"{prop}: no travel in the model's FCS, +-{hi:g} {'deg' if unit != 'norm' else 'norm'} assumed"
        else:
            lo, hi = travel[0] * per, travel[1] * per
            note = f"{prop}, travel from the FCS component that wrote it"
        if _unit(prop) is None:
            note += "; its name carries no unit: taken in rad"
        if axis == "aileron" and _right_of(prop) in reads:
            note += f"; {_right_of(prop)} is set to its negative"
        out.append(BareSurface(axis, prop, "deg" if unit != "norm" else "norm", per, lo, hi, note))
    return tuple(out)


def apply_bare_airframe(top: ET.Element, xml: Path, root: Path, surfaces: tuple[BareSurface, ...]) -> list[str]:
    """Stop, in place, every FCS and system component from writing one of ``surfaces``' deflections
    (a component whose own property is the deflection goes; one that also writes it as an
    ``<output>`` loses that output; a system file holding one is put inline), and add the right
    aileron's rule when needed.

    Returns what was done, one line each.
    """
    targets = {s.property for s in surfaces}
    reads = _aero_reads(top, xml)
    left = next((s.property for s in surfaces if s.axis == "aileron"), "")
    right = _right_of(left) if _right_of(left) in reads else None
    if right:
        targets.add(right)
    done = []
    for pos, section, body in system_sections(top, xml, root):
        removed_here = []
        for channel in body.findall("channel"):
            for comp in list(channel):
                hit = sorted(_writes(comp) & targets)
                if not hit:
                    continue
                name = comp.get("name") or comp.tag
                if comp.get("name") and component_property(comp.get("name")) in targets:
                    channel.remove(comp)
                    removed_here.append(f"removed {name} (wrote {', '.join(hit)})")
                else:
                    # Others may read the component's own property (the Short_S23 reads
                    # fcs/elevator/pos-rad): it stays, without the outputs to the deflections.
                    for out in list(comp.findall("output")):
                        if (out.text or "").strip() in targets:
                            comp.remove(out)
                    removed_here.append(f"{name}: no longer writes {', '.join(hit)}")
        if removed_here:
            inline_system(top, pos, section, body)
        done += removed_here
    # A deflection FGFCS does not tie exists only as some component's output: declared here.
    undeclared = sorted(p for p in targets if not _FGFCS_TIED.fullmatch(p))
    if right or undeclared:
        system = ET.SubElement(top, "system", name="jsblin bare airframe")
        for prop in undeclared:
            ET.SubElement(system, "property", value="0").text = prop
            done.append(f"declared {prop} (no FGFCS property)")
    if right:
        channel = ET.SubElement(system, "channel", name="jsblin right aileron")
        gain = ET.SubElement(channel, "pure_gain", name="jsblin right aileron")
        ET.SubElement(gain, "input").text = left
        ET.SubElement(gain, "gain").text = "-1"
        ET.SubElement(gain, "output").text = right
        done.append(f"added {right} = -{left}")
    return done
