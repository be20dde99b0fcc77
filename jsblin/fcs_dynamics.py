"""The FCS's dynamic elements, and how f(x, u) sees them at their steady state.

JSBSim's flight control system is a discrete-time system: every FCS pass steps each
filter (FGFilter: ``lag_filter``, ``lead_lag_filter``, ``washout_filter``,
``second_order_filter``) once, by the Tustin recursion of the time step the model was
loaded with, even in a zero-dt evaluation (``FGFCSChannel::Execute`` runs every component
while trimming; ``FGFCSComponent`` keeps the step of loading). So in a zero-dt evaluation
a filter moves a little from wherever the evaluation before left it: a rudder's 12 rad/s
lag filter passes about a sixth of a rudder change into one ``run_ic()`` and a washout
passes nearly all of a yaw rate, and f(x, u) depends on the order of evaluations (a trim
of such a model fails on r_dot). ``FGActuator`` needs nothing: in trim mode it resets
itself every pass, so its lag and rate limit pass their input.

jsblin puts each filter at its steady state instead (the FCS-residualized model): the
filter's output is its DC gain times its input (a lag passes its input, a washout
passes nothing, a lead-lag ``(c1 s + c2)/(c3 s + c4)`` passes ``c2/c4`` of it). The
mechanism keeps JSBSim's own filter: the runtime copy (:func:`jsblin.aircraft.build_runtime`)
rewrites every filter with constant coefficients as JSBSim's general form of the same
order (a lag or washout as the lead-lag with the same Tustin coefficients, so JSBSim's
flight is unchanged), whose coefficients are properties ``jsblin/fcs-dynamics/filter-N/cK``
(FGFilter recomputes its coefficients every pass when they are properties). The session
sets them to:

- **in flight**, the model's own coefficients (the element's dynamics as JSBSim flies it);
- **in evaluations**, coefficients of the same DC gain whose Tustin recursion at the
  channel's step is deadbeat in one pass: for the lead-lag ``c1 = K, c2 = 2K/dt, c3 = 1,
  c4 = 2/dt`` gives ``output = K input`` whatever the filter's past, and for the second
  order ``c1 = K, c2 = 4K/dt, c3 = 4K/dt^2, c4 = 1, c5 = 4/dt, c6 = 4/dt^2`` does the same.

A flight started after an evaluation then starts with every filter at its steady state
(its past inputs and outputs are those of the trim). Integrators (``integrator``, a
lead-lag with ``c4 = 0``, a second order with ``c6 = 0``) and filters with scheduled
coefficients are not residualized: they are listed with the reason. A PID (FGPID) also
integrates, and differentiates its input between passes by ``dt``: in evaluations its gains
``ki`` and (without ``<pvdot>``) ``kd`` are 0, so its integrator stays at its last output
instead of drifting each pass and its derivative is the steady state's 0; it is listed as
not residualized (its integrator is a trim unknown jsblin does not solve for yet).

This module reads and rewrites XML only; it never imports jsbsim.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from jsblin.carryover import component_property

__all__ = ["DynamicElement", "residualize_fcs", "evaluation_coefficients", "residualized_note", "system_sections",
           "inline_system", "COEFFICIENT_PREFIX"]

COEFFICIENT_PREFIX = "jsblin/fcs-dynamics"
"""Where the rewritten filters' coefficient properties live."""

_FILTERS = {"lag_filter": "lag", "washout_filter": "washout", "lead_lag_filter": "lead_lag",
            "second_order_filter": "second_order"}
_UNRESIDUALIZED = {"integrator": "integrator"}
_SECTIONS = ("system", "autopilot", "flight_control")


@dataclass(frozen=True)
class DynamicElement:
    """One dynamic element of the model's FCS or systems.

    Attributes
    ----------
    name : str
        The component's ``name`` attribute (``"Yaw Damper Washout"``).
    kind : str
        ``"lag"``, ``"washout"``, ``"lead_lag"``, ``"second_order"``, ``"actuator"``,
        ``"integrator"`` or ``"pid"``.
    output : str
        The property holding its output (``fcs/yaw-damper-washout``).
    residualized : bool
        Whether evaluations put it at its steady state.
    steady_state : str
        What it passes at its steady state, or why it is not residualized.
    gain : float or None
        Its DC gain (output per input at steady state) when residualized.
    form : str
        ``"lead_lag"`` or ``"second_order"``: the JSBSim form it was rewritten as ("" if not).
    coefficients : tuple of (str, float)
        The coefficient properties and the model's own (flight) values.
    channel_rate : int
        The channel's ``execrate`` (its step is the simulation step times this).
    state : str
        With ``--with fcs`` (:func:`residualize_fcs` ``states=True``), the property a summer
        after the filter adds to its output (0 in flight): the session puts the element's state
        ``z = output - (c1/c3) input`` there; "" otherwise.
    input : str
        The filter's input property (``-`` first when JSBSim negates it), with ``state``.
    """

    name: str
    kind: str
    output: str
    residualized: bool
    steady_state: str
    gain: float | None = None
    form: str = ""
    coefficients: tuple[tuple[str, float], ...] = ()
    channel_rate: int = 1
    state: str = ""
    input: str = ""

    def to_dict(self) -> dict:
        """JSON-ready: name, kind, output property, residualized, steady state, gain."""
        return {"name": self.name, "kind": self.kind, "output": self.output, "residualized": self.residualized,
                "steady_state": self.steady_state, "gain": self.gain}

    @classmethod
    def from_dict(cls, doc: dict) -> "DynamicElement":
        """Inverse of the runtime manifest's record (:func:`residualize_fcs`'s ``records``)."""
        return cls(name=doc["name"], kind=doc["kind"], output=doc["output"], residualized=doc["residualized"],
                   steady_state=doc["steady_state"], gain=doc.get("gain"), form=doc.get("form", ""),
                   coefficients=tuple((p, float(v)) for p, v in doc.get("coefficients", ())),
                   channel_rate=int(doc.get("channel_rate", 1)), state=doc.get("state", ""),
                   input=doc.get("input", ""))

    def record(self) -> dict:
        """Everything, for the runtime copy's manifest."""
        out = {**self.to_dict(), "form": self.form, "coefficients": [list(c) for c in self.coefficients],
               "channel_rate": self.channel_rate}
        if self.state:
            out.update(state=self.state, input=self.input)
        return out


def _constant(elem: ET.Element, tag: str) -> float | None:
    """The coefficient ``tag`` of a filter as a number (0 when absent), None when it is a property."""
    child = elem.find(tag)
    if child is None:
        return 0.0
    if len(child):
        return None  # a function or table
    try:
        return float((child.text or "").strip())
    except ValueError:
        return None


def _rewrite(comp: ET.Element, form: str, values: list[float], index: int) -> tuple[tuple[str, float], ...]:
    """Turn ``comp`` into a filter of ``form`` whose coefficients are properties holding ``values``."""
    if comp.get("name") is None:
        # FGFCSComponent names the output after the element's tag, which changes.
        comp.set("name", comp.tag)
    comp.tag = f"{form}_filter"
    for k in range(1, 7):
        for old in comp.findall(f"c{k}"):
            comp.remove(old)
    coefficients = []
    for k, value in enumerate(values, start=1):
        prop = f"{COEFFICIENT_PREFIX}/filter-{index}/c{k}"
        e = ET.Element(f"c{k}")
        e.text = prop
        comp.append(e)
        coefficients.append((prop, value))
    return tuple(coefficients)


def _element(comp: ET.Element, rate: int, index: int) -> DynamicElement | None:
    """The record of one component, rewriting it in place when it is a residualizable filter."""
    name = comp.get("name") or comp.tag
    output = component_property(name)
    if comp.tag == "actuator":
        if comp.find("lag") is None and comp.find("rate_limit") is None:
            return None
        return DynamicElement(name, "actuator", output, True,
                              "passes its input (FGActuator resets its lag and rate limit in trim mode)",
                              gain=1.0, channel_rate=rate)
    if comp.tag == "pid":
        return _pid(comp, name, output, rate, index)
    if comp.tag in _UNRESIDUALIZED:
        return DynamicElement(name, _UNRESIDUALIZED[comp.tag], output, False,
                              "not residualized: an integrator is an unknown of the trim, which jsblin does "
                              "not solve for yet (kept at its last output)", channel_rate=rate)
    kind = _FILTERS.get(comp.tag)
    if kind is None:
        return None
    tags = ("c1", "c2", "c3", "c4", "c5", "c6") if kind == "second_order" else ("c1", "c2", "c3", "c4")
    c = {t: _constant(comp, t) for t in tags}
    if any(v is None for v in c.values()):
        return DynamicElement(name, kind, output, False,
                              "not residualized: its coefficients are properties (scheduled)", channel_rate=rate)
    if kind == "lag":  # c1 / (s + c1): the lead-lag (0 s + c1) / (1 s + c1), same Tustin coefficients
        values, gain, form = [0.0, c["c1"], 1.0, c["c1"]], 1.0, "lead_lag"
    elif kind == "washout":  # s / (s + c1): the lead-lag (1 s + 0) / (1 s + c1)
        values, gain, form = [1.0, 0.0, 1.0, c["c1"]], 0.0, "lead_lag"
    elif kind == "lead_lag":
        values, form = [c[t] for t in tags], "lead_lag"
        gain = c["c2"] / c["c4"] if c["c4"] != 0.0 else None
    else:
        values, form = [c[t] for t in tags], "second_order"
        gain = c["c3"] / c["c6"] if c["c6"] != 0.0 else None
    if gain is None or (kind in ("lag", "washout") and c["c1"] <= 0.0):
        return DynamicElement(name, kind, output, False,
                              "not residualized: it integrates (no steady state for a constant input)",
                              channel_rate=rate)
    coefficients = _rewrite(comp, form, values, index)
    passes = {"lag": "passes its input", "washout": "passes nothing"}.get(kind, f"passes {gain:.6g} x its input")
    return DynamicElement(name, kind, output, True, passes, gain=gain, form=form, coefficients=coefficients,
                          channel_rate=rate)


def _pid(comp: ET.Element, name: str, output: str, rate: int, index: int) -> DynamicElement:
    """A PID: in evaluations its integrator stops (ki 0) and, without a ``<pvdot>``, its derivative
    of the input between passes ((input - last input) / dt, 0 at a steady state) goes (kd 0).

    Its integrator is an unknown of the trim that jsblin does not solve for: it is kept at its
    last output (0 from loading, as the flight starts), no longer drifting by ki dt input each
    zero-dt pass. The gains become properties as the filters' coefficients do; an element
    that is missing stays missing (FGPID takes its integration type from ``<ki type=...>``).
    """
    gains = {}
    for tag in ("kp", "ki", "kd"):
        if comp.find(tag) is not None:
            value = _constant(comp, tag)
            if value is None:
                return DynamicElement(name, "pid", output, False,
                                      "not residualized: its gains are properties (scheduled)", channel_rate=rate)
            gains[tag] = value
    coefficients = []
    for tag, value in gains.items():
        prop = f"{COEFFICIENT_PREFIX}/filter-{index}/{tag}"
        comp.find(tag).text = prop
        coefficients.append((prop, value))
    form = "pid_pvdot" if comp.find("pvdot") is not None else "pid"
    return DynamicElement(name, "pid", output, False,
                          "not residualized: an integrator is an unknown of the trim, which jsblin does not "
                          "solve for yet (kept at its last output, its integration stopped in evaluations)",
                          form=form, coefficients=tuple(coefficients), channel_rate=rate)


def _declare(section: ET.Element, coefficients: list[tuple[str, float]]) -> None:
    """Declare the coefficient properties, with the model's values, at the top of an FCS section
    (FGModelFunctions reads ``<property value=...>`` there before the channels)."""
    for pos, (prop, value) in enumerate(coefficients):
        e = ET.Element("property", value=repr(float(value)))
        e.text = prop
        section.insert(pos, e)


def _actuator_lag(channel: ET.Element, comp: ET.Element) -> None:
    """Move an actuator's constant ``<lag>`` into a lag filter just ahead of it (``--with fcs``).

    FGActuator's lag is the Tustin lag ``lag / (s + lag)`` at the channel's step, which
    FGLagFilter computes with the same coefficients, so the flight is unchanged; but the
    filter keeps its state in trim mode, where FGActuator resets its own. The filter is
    named after the actuator's output (``fcs/elevator-actuator-lag``); the actuator reads it.
    """
    lag = comp.find("lag")
    inp = comp.find("input")
    if lag is None or inp is None or len(lag):
        return
    try:
        value = float((lag.text or "").strip())
    except ValueError:
        return
    name = comp.get("name") or comp.tag
    filt = ET.Element("lag_filter", name=component_property(name) + "-lag")
    ET.SubElement(filt, "input").text = (inp.text or "").strip()
    ET.SubElement(filt, "c1").text = repr(value)
    comp.remove(lag)
    inp.text = filt.get("name")
    channel.insert(list(channel).index(comp), filt)


def _add_state(channel: ET.Element, comp: ET.Element, record: DynamicElement) -> DynamicElement:
    """Give a rewritten first-order filter a state (``--with fcs``): the filter is renamed
    (``<output>-hf``) and a summer of the element's own name adds ``jsblin/fcs-states/N/z``
    to it, taking the filter's ``<output>`` and ``<clipto>``. In flight the added property is
    0 and the summer passes the filter exactly; in evaluations the filter passes ``c1/c3``
    times its input (deadbeat) and the property is the state."""
    hf = record.output + "-hf"
    comp.set("name", hf)
    index = record.coefficients[0][0].split("/")[-2]
    state = f"jsblin/fcs-states/{index}/z"
    summer = ET.Element("summer", name=record.output)
    ET.SubElement(summer, "input").text = hf
    ET.SubElement(summer, "input").text = state
    for tag in ("clipto", "output"):
        for child in comp.findall(tag):
            comp.remove(child)
            summer.append(child)
    channel.insert(list(channel).index(comp) + 1, summer)
    inp = comp.find("input")
    return DynamicElement(record.name, record.kind, record.output, record.residualized, record.steady_state,
                          gain=record.gain, form=record.form, coefficients=record.coefficients,
                          channel_rate=record.channel_rate, state=state, input=(inp.text or "").strip())


def _section_elements(section: ET.Element, start: int, states: bool = False) -> list[DynamicElement]:
    found = []
    for channel in section.findall("channel"):
        try:
            rate = max(1, int(float(channel.get("execrate", "1"))))
        except ValueError:
            rate = 1
        if states:
            for comp in [c for c in channel if c.tag == "actuator"]:
                _actuator_lag(channel, comp)
        for comp in list(channel):
            record = _element(comp, rate, start + len(found))
            if record is not None:
                if states and record.residualized and record.form == "lead_lag":
                    record = _add_state(channel, comp, record)
                found.append(record)
    new = [c for r in found for c in r.coefficients] + [(r.state, 0.0) for r in found if r.state]
    if new:
        _declare(section, new)
    return found


def system_sections(top: ET.Element, xml: Path, root: Path) -> list[tuple[int, ET.Element, ET.Element]]:
    """The FCS sections of a model (``<flight_control>``, ``<autopilot>``, ``<system>``): (position
    in ``top``, the element in ``top``, its body: itself, or the file it names, read from the
    aircraft's folder, its ``Systems/`` or the root's ``systems/`` as JSBSim looks). A file not
    found or not valid XML is left out (JSBSim reports it when it loads the model)."""
    dirs = [xml.parent, xml.parent / "Systems", root / "systems"]
    out = []
    for pos, section in enumerate(list(top)):
        if section.tag not in _SECTIONS:
            continue
        body = section
        name = section.get("file")
        if name:
            names = [name] if name.endswith(".xml") else [name + ".xml", name]
            path = next((d / n for d in dirs for n in names if (d / n).is_file()), None)
            if path is None:
                continue
            try:
                body = ET.parse(path).getroot()
            except ET.ParseError:
                continue
        out.append((pos, section, body))
    return out


def inline_system(top: ET.Element, pos: int, section: ET.Element, body: ET.Element) -> None:
    """Put a system file's ``body`` in ``top`` in place of the ``section`` that named it.

    FGModel::Upload reads the file's ``<property>`` declarations, then the referring element's
    (the Short_S23's planing floats set their parameters so): those override here too.
    """
    if body is section:
        return
    body.tag = section.tag
    declared = {(e.text or "").strip(): e for e in body.findall("property")}
    for override in section.findall("property"):
        name = (override.text or "").strip()
        if name in declared:
            declared[name].attrib.update(override.attrib)
        else:
            body.insert(0, override)
    top.remove(section)
    top.insert(pos, body)


def residualize_fcs(top: ET.Element, xml: Path, root: Path, states: bool = False) -> tuple[DynamicElement, ...]:
    """Find the dynamic elements of a model's FCS and systems and rewrite its filters (in place).

    A ``<system file=...>`` holding a dynamic element is read and put inline in ``top``
    (:func:`inline_system`), so that only the runtime copy's one file is patched.

    Parameters
    ----------
    top : xml.etree.ElementTree.Element
        The runtime copy's ``<fdm_config>``, changed in place.
    xml : pathlib.Path
        The aircraft file it was read from (for its folder).
    root : pathlib.Path
        The JSBSim root (for ``systems/``).
    states : bool
        ``--with fcs``: actuator lags become lag filters ahead of their actuators and every
        residualized first-order filter gets a state (:attr:`DynamicElement.state`).

    Returns
    -------
    tuple of DynamicElement
        In the model's order; the rewritten filters' and PIDs' records carry their coefficient properties.
    """
    found: list[DynamicElement] = []
    for pos, section, body in system_sections(top, xml, root):
        if body is not section and not any(e.tag in _FILTERS or e.tag in _UNRESIDUALIZED or e.tag in ("actuator", "pid")
                                           for e in body.iter()):
            continue
        records = _section_elements(body, len(found), states)
        if any(r.coefficients or r.state for r in records):
            inline_system(top, pos, section, body)
        found += records
    return tuple(found)


def evaluation_coefficients(element: DynamicElement, dt_s: float) -> tuple[float, ...]:
    """The coefficients that make ``element``'s Tustin recursion output its DC gain times its
    input in one pass, at the simulation step ``dt_s`` (s) times the channel's rate.

    The lead-lag ``(K s + 2K/dt) / (s + 2/dt)`` and the second order
    ``(K s^2 + 4K/dt s + 4K/dt^2) / (s^2 + 4/dt s + 4/dt^2)`` have FGFilter coefficients
    ``ca = K`` and all others 0 (FGFilter::CalculateDynamicFilters).
    """
    if element.form.startswith("pid"):
        # kp as in flight; ki 0; kd 0 unless it multiplies a <pvdot> property (a real rate).
        keep = {"kp": True, "ki": False, "kd": element.form == "pid_pvdot"}
        return tuple(v if keep[p.rsplit("/", 1)[1]] else 0.0 for p, v in element.coefficients)
    dt = dt_s * element.channel_rate
    k = float(element.gain)
    if element.form == "lead_lag":
        return (k, 2.0 * k / dt, 1.0, 2.0 / dt)
    return (k, 4.0 * k / dt, 4.0 * k / dt**2, 1.0, 4.0 / dt, 4.0 / dt**2)


def residualized_note(elements) -> str | None:
    """One line naming the dynamic elements and what each passes at its steady state (None if none)."""
    if not elements:
        return None
    done = [f"{e.name} ({e.kind}: {e.steady_state.split(' (')[0]})" for e in elements
            if e.residualized and not e.state]
    states = [f"{e.name} ({e.kind})" for e in elements if e.state]
    kept = [f"{e.name} ({e.kind}{', scheduled coefficients' if 'scheduled' in e.steady_state else ''})"
            for e in elements if not e.residualized]
    parts = []
    if states:
        parts.append("FCS dynamic elements as states (--with fcs), at their steady state in the trim: "
                     + "; ".join(states))
    if done:
        parts.append("FCS dynamic elements at their steady state (residualized): " + "; ".join(done))
    if kept:
        parts.append("not residualized, kept at their last output: " + "; ".join(kept))
    return ". ".join(parts)
