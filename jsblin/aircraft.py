"""Aircraft jsblin knows, and the socket-free runtime copy of the JSBSim model it loads.

An aircraft folder (``aircraft/<name>/aircraft.toml``, installed as
``jsblin.aircraft_data``) says which JSBSim model the aircraft is, its controls, its
flight conditions and mass properties, and how to make its bare airframe. Any other
JSBSim aircraft (in the jsbsim wheel or under ``--root DIR``) is used with its stock
mass properties and a generic control set. The environment variable
``JSBLIN_AIRCRAFT_PATH`` (folders separated by ``os.pathsep``) names more folders of
``<name>/aircraft.toml``, searched before jsblin's own.

jsblin never loads an installed aircraft file: :func:`build_runtime` writes a copy into
a cache directory keyed by the content of the source file and of the patch, with every
top-level ``<input>`` and ``<output>`` element removed (the stock 737 opens a telnet
property server on port 5137 and a second socket on 5139; two processes that load it
collide, and anyone on the network could set any property), and with the condition's
mass properties and the bare-airframe option applied.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path

from jsblin._args import check_choice, check_has, check_path, check_text
from jsblin.aircraft_schema import check_aircraft_document
from jsblin.bare_airframe import apply_bare_airframe, find_surfaces
from jsblin.conditions import FlightCondition, mach_to_vc_kt, vc_kt_to_mach
from jsblin.errors import AircraftFileError, ModelLoadError, UnknownNameError, UsageError
from jsblin.fcs_dynamics import residualize_fcs
from jsblin.flightgear import pilot_throttles
from jsblin.runtime_cache import cache_dir, load_entry, store_entry
from jsblin.units import KG_M2_PER_SLUG_FT2, M_PER_IN, kg_to_lb

__all__ = [
    "AIRCRAFT_PATH_ENV",
    "Control",
    "AircraftConfig",
    "RuntimeModel",
    "known_aircraft",
    "aircraft_file",
    "load_config",
    "generic_config",
    "resolve_config",
    "named_condition",
    "condition_from_dict",
    "jsbsim_root",
    "build_runtime",
    "cache_dir",
]

_RUNTIME_FORMAT = 4  # bump when the patching changes, so old cache entries are not reused


@dataclass(frozen=True)
class Control:
    """One control input of an aircraft.

    Attributes
    ----------
    name : str
        jsblin's name (``"elevator"``).
    properties : tuple of str
        JSBSim properties written with the same value (e.g. both engines' throttles).
    unit : str
        Physical unit of the control (``"deg"``, ``"norm"``).
    per_property : float
        Control units per property unit (surfaces: deg per normalized command).
    min, max : float
        Range, in control units.
    table_iii : str
        The TM-78710 Table III symbol it stands for, if any.
    thrust_properties : tuple of str
        For a throttle: the engines' thrust properties (lbf), so the linear model's
        column can be given in thrust.
    note : str
        Anything a user should know.
    """

    name: str
    properties: tuple[str, ...]
    unit: str
    per_property: float
    min: float
    max: float
    table_iii: str = ""
    thrust_properties: tuple[str, ...] = ()
    note: str = ""

    @property
    def range(self) -> float:
        """max - min, in control units."""
        return self.max - self.min


@dataclass(frozen=True)
class AircraftConfig:
    """What jsblin knows about one aircraft.

    Attributes
    ----------
    name : str
        The name users type.
    jsbsim_model : str
        The JSBSim model folder and file name.
    description : str
    default_fcs : str
        ``"on"`` or ``"off"`` when the user gives no ``--fcs``.
    controls_fcs_off, controls_fcs_on : tuple of Control
        The controls with the bare airframe (surface deflections) and through the FCS
        (pilot commands).
    lacks : dict
        Table III controls the model does not have, and why.
    conditions : tuple of dict
        The named conditions as read from the TOML (validated).
    mac_leading_edge_x_in, mac_chord_ft : float or None
        Where c.g. fractions are measured from.
    mass_properties : dict
        Table inertias (kg m^2) and their weight; ``{}`` for a generic aircraft.
    fcs_off_removals : tuple of (str, str)
        (component name, input property) pairs dropped for the bare airframe.
    fcs_off_description : str
    flap_property, gear_property : str or None
    flap_detents_deg : tuple of float
    source : str
        Where the configuration came from (file path or ``"generic"``).
    """

    name: str
    jsbsim_model: str
    description: str
    default_fcs: str
    controls_fcs_off: tuple[Control, ...]
    controls_fcs_on: tuple[Control, ...]
    lacks: dict = field(default_factory=dict)
    conditions: tuple[dict, ...] = ()
    mac_leading_edge_x_in: float | None = None
    mac_chord_ft: float | None = None
    mass_properties: dict = field(default_factory=dict)
    mass_properties_ix: dict = field(default_factory=dict)
    fcs_off_removals: tuple[tuple[str, str], ...] = ()
    fcs_off_description: str = ""
    flap_property: str | None = None
    gear_property: str | None = None
    flap_detents_deg: tuple[float, ...] = ()
    source: str = "generic"

    def controls(self, fcs: str) -> tuple[Control, ...]:
        """The controls for ``fcs`` = ``"on"`` or ``"off"``."""
        return self.controls_fcs_on if fcs == "on" else self.controls_fcs_off

    def condition_ids(self) -> list[str]:
        """Names of the named conditions, in table order."""
        return [c["id"] for c in self.conditions]

    def to_dict(self) -> dict:
        """What ``jsblin conditions --json`` prints: ``name``, ``jsbsim_model``, ``description``,
        ``default_fcs``, ``source``, ``conditions`` (as the aircraft file gives them, each with
        ``vc_of_mach_kt``: the calibrated airspeed of its Mach at its altitude, kt), the mass
        properties, the MAC reference, ``controls`` (bare airframe, :class:`Control`'s fields)
        and ``lacks``."""
        return {"name": self.name, "jsbsim_model": self.jsbsim_model, "description": self.description,
                "default_fcs": self.default_fcs, "source": self.source,
                "conditions": [dict(c, vc_of_mach_kt=mach_to_vc_kt(c["mach"], c["altitude_m"]))
                               for c in self.conditions],
                "mass_properties": dict(self.mass_properties), "mass_properties_ix": dict(self.mass_properties_ix),
                "mac_leading_edge_x_in": self.mac_leading_edge_x_in, "mac_chord_ft": self.mac_chord_ft,
                "controls": [asdict(c) for c in self.controls("off")], "lacks": dict(self.lacks)}


AIRCRAFT_PATH_ENV = "JSBLIN_AIRCRAFT_PATH"


def _data_root() -> Path:
    return Path(str(resources.files("jsblin.aircraft_data")))


def _data_roots() -> list[Path]:
    """Folders searched for ``<name>/aircraft.toml``: those of ``$JSBLIN_AIRCRAFT_PATH``
    (``os.pathsep``-separated, searched first, so a user's folder can add an aircraft or
    stand in for a shipped one), then the folders shipped with jsblin."""
    extra = [Path(p).expanduser() for p in os.environ.get(AIRCRAFT_PATH_ENV, "").split(os.pathsep) if p]
    for path in extra:
        if not path.is_dir():
            raise UsageError(f"{AIRCRAFT_PATH_ENV} names {path}, which is not a directory")
    return extra + [_data_root()]


def aircraft_file(name: str) -> Path | None:
    """The ``<name>/aircraft.toml`` that wins in :func:`_data_roots`' order, or None."""
    return next((r / name / "aircraft.toml" for r in _data_roots() if (r / name / "aircraft.toml").is_file()), None)


def known_aircraft() -> list[str]:
    """Names of the aircraft that have a jsblin folder (see :func:`_data_roots`)."""
    return sorted({p.parent.name for root in _data_roots() for p in root.glob("*/aircraft.toml")})


def jsbsim_root(root: str | os.PathLike | None = None) -> Path:
    """The JSBSim root directory: ``root`` if given (it must exist), else the wheel's."""
    if root is not None:
        path = Path(root).expanduser()
        if not path.is_dir():
            raise UsageError(f"--root {root}: no such directory")
        if not (path / "aircraft").is_dir():
            raise UsageError(f"--root {root}: not a JSBSim root (it has no aircraft/ directory)")
        return path.resolve()
    from jsblin.session import default_jsbsim_root  # late: it needs jsbsim, loading jsblin.aircraft does not

    return default_jsbsim_root()


def _jsbsim_models(root: Path) -> list[str]:
    return sorted(p.parent.name for p in (root / "aircraft").glob("*/*.xml")
                  if p.stem == p.parent.name)


_TOML_CONTROL_KEYS = {"name", "table_iii", "property", "unit", "per_property", "fcs_on_unit",
                      "min", "max", "thrust", "note"}


def _need(table: dict, key: str, where: str, kind: type | tuple[type, ...]):
    if key not in table:
        raise AircraftFileError(f"{where}: missing key {key!r}")
    value = table[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise AircraftFileError(f"{where}: {key!r} must be {_kind_name(kind)}, got {value!r}")
    return value


def _kind_name(kind) -> str:
    names = {str: "a string", float: "a number", int: "an integer", list: "a list",
             dict: "a table", bool: "true or false"}
    if isinstance(kind, tuple):
        return " or ".join(names.get(k, k.__name__) for k in kind if k is not int) or "a number"
    return names.get(kind, kind.__name__)


def _parse_controls(doc: dict, where: str) -> tuple[tuple[Control, ...], tuple[Control, ...]]:
    off, on = [], []
    for i, c in enumerate(doc.get("controls", [])):
        w = f"{where}: [[controls]] #{i + 1}"
        unknown = set(c) - _TOML_CONTROL_KEYS
        if unknown:
            raise AircraftFileError(f"{w}: unknown key(s) {sorted(unknown)}; allowed: {sorted(_TOML_CONTROL_KEYS)}")
        name = _need(c, "name", w, str)
        props = _need(c, "property", w, (list, str))
        props = (props,) if isinstance(props, str) else tuple(props)
        per = float(_need(c, "per_property", w, (int, float)))
        lo = float(_need(c, "min", w, (int, float)))
        hi = float(_need(c, "max", w, (int, float)))
        if not hi > lo:
            raise AircraftFileError(f"{w}: max must exceed min, got min={lo}, max={hi}")
        thrust = c.get("thrust", ())
        thrust = (thrust,) if isinstance(thrust, str) else tuple(thrust)
        common = dict(name=name, properties=props, table_iii=c.get("table_iii", ""),
                      thrust_properties=thrust, note=c.get("note", ""))
        off.append(Control(unit=_need(c, "unit", w, str), per_property=per,
                           min=lo * per, max=hi * per, **common))
        on.append(Control(unit=c.get("fcs_on_unit", c["unit"]), per_property=1.0, min=lo, max=hi, **common))
    if not off:
        raise AircraftFileError(f"{where}: no [[controls]]")
    return tuple(off), tuple(on)


_CONDITION_KEYS = {"id", "description", "weight_kg", "cg_forward_mac", "cg_aft_mac", "flap_deg",
                   "gear", "altitude_m", "mach", "vc_kt", "note"}


def _parse_conditions(doc: dict, where: str) -> tuple[dict, ...]:
    out = []
    for i, c in enumerate(doc.get("conditions", [])):
        w = f"{where}: [[conditions]] #{i + 1}"
        unknown = set(c) - _CONDITION_KEYS
        if unknown:
            raise AircraftFileError(f"{w}: unknown key(s) {sorted(unknown)}; allowed: {sorted(_CONDITION_KEYS)}")
        _need(c, "id", w, str)
        for key in ("weight_kg", "cg_forward_mac", "cg_aft_mac", "altitude_m", "mach", "vc_kt"):
            _need(c, key, w, (int, float))
        if c.get("gear", "up") not in ("up", "down"):
            raise AircraftFileError(f"{w}: gear must be \"up\" or \"down\", got {c['gear']!r}")
        out.append(dict(c))
    return tuple(out)


def load_config(name: str) -> AircraftConfig:
    """Read ``<name>/aircraft.toml`` from ``$JSBLIN_AIRCRAFT_PATH``'s folders or jsblin's own.

    Raises
    ------
    UnknownNameError
        No folder of that name (the message lists the known ones).
    AircraftFileError
        The TOML is broken (file and line) or lacks what jsblin needs.
    """
    path = aircraft_file(name)
    if path is None:
        raise UnknownNameError(f"unknown aircraft {name!r}; jsblin folders: {', '.join(known_aircraft())}")
    return parse_config_file(path)


def parse_config_file(path: Path) -> AircraftConfig:
    """Parse and validate one aircraft TOML file (see :func:`load_config`)."""
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise AircraftFileError(f"{path}: {exc}") from None
    except UnicodeDecodeError as exc:
        raise AircraftFileError(f"{path}: not UTF-8 text (byte {exc.start}); an aircraft.toml is TOML") from None
    except OSError as exc:
        raise AircraftFileError(f"{path}: cannot be read ({exc.strerror or type(exc).__name__})") from None
    where = str(path)
    name = _need(doc, "name", where, str)
    kind = doc.get("kind", "jsbsim")
    if kind == "lateral-derivatives":
        # AEDC-TR-75's data sets (the twin-jet fighter) are characteristic equations,
        # not JSBSim models: there is nothing to trim or fly.
        raise UsageError(f"{name!r} is a lateral-derivative data set ({path.name}), not a JSBSim aircraft: "
                         "it works with `jsblin root-locus` and `jsblin stability-map` only")
    if kind != "jsbsim":
        raise AircraftFileError(f"{where}: kind must be \"jsbsim\" or \"lateral-derivatives\", got {kind!r}")
    check_aircraft_document(doc, where)  # whole, before anything reads it
    off, on = _parse_controls(doc, where)
    mac = doc.get("mac", {})
    fcs_off = doc.get("fcs_off", {})
    removals = tuple((_need(r, "component", f"{where}: [fcs_off]", str), _need(r, "input", f"{where}: [fcs_off]", str))
                     for r in fcs_off.get("remove_inputs", []))
    default_fcs = doc.get("default_fcs", "on")
    if default_fcs not in ("on", "off"):
        raise AircraftFileError(f"{where}: default_fcs must be \"on\" or \"off\", got {default_fcs!r}")
    if default_fcs == "off" and not removals:
        raise AircraftFileError(f"{where}: default_fcs is \"off\" but [fcs_off] removes nothing")
    return AircraftConfig(
        name=name,
        jsbsim_model=_need(doc, "jsbsim_model", where, str),
        description=doc.get("description", ""),
        default_fcs=default_fcs,
        controls_fcs_off=off,
        controls_fcs_on=on,
        lacks=dict(doc.get("lacks", {})),
        conditions=_parse_conditions(doc, where),
        mac_leading_edge_x_in=mac.get("leading_edge_x_in"),
        mac_chord_ft=mac.get("chord_ft"),
        mass_properties=dict(doc.get("mass_properties", {})),
        mass_properties_ix=dict(doc.get("mass_properties_ix", {})),
        fcs_off_removals=removals,
        fcs_off_description=fcs_off.get("description", ""),
        flap_property=doc.get("flaps", {}).get("property"),
        gear_property=doc.get("gear", {}).get("property"),
        flap_detents_deg=tuple(float(x) for x in doc.get("flaps", {}).get("detents_deg", ())),
        source=where,
    )


def generic_config(model: str, root: Path) -> AircraftConfig:
    """A configuration for a JSBSim aircraft without a jsblin folder.

    Its controls are the standard JSBSim pilot commands (normalized) with ``--fcs on``;
    with ``--fcs off`` the surface deflections its aerodynamics reads, in deg
    (:mod:`jsblin.bare_airframe`), or none when they are not found (``fcs_off_description``
    says why).
    """
    xml = root / "aircraft" / model / f"{model}.xml"
    if not xml.is_file():
        known = _jsbsim_models(root)
        raise UnknownNameError(
            f"unknown aircraft {model!r}: no jsblin folder ({', '.join(known_aircraft())}) and no "
            f"JSBSim model {model}/{model}.xml under {root / 'aircraft'} (it has {len(known)}: "
            f"{', '.join(known[:12])}{', ...' if len(known) > 12 else ''})")
    n_engines = _count_engines(xml)
    # FlightGear copies its pilot's throttle into fcs/throttle-cmd-norm[i]; a model that reads
    # the pilot's throttle instead (the fokker50's engine controls) gets it written as well.
    throttle = (tuple(f"fcs/throttle-cmd-norm[{i}]" for i in range(n_engines))
                + pilot_throttles(xml.parent, n_engines))
    thrust = tuple(f"propulsion/engine[{i}]/thrust-lbs" for i in range(n_engines))
    controls = []
    if n_engines:
        controls.append(Control("throttle", throttle, "norm", 1.0, 0.0, 1.0, "THRUST", thrust))
    controls += [
        Control("elevator", ("fcs/elevator-cmd-norm",), "norm", 1.0, -1.0, 1.0, "DELE"),
        Control("aileron", ("fcs/aileron-cmd-norm",), "norm", 1.0, -1.0, 1.0, "DELA"),
        Control("rudder", ("fcs/rudder-cmd-norm",), "norm", 1.0, -1.0, 1.0, "DELR"),
    ]
    surfaces = find_surfaces(_parse(xml), xml, root)
    if isinstance(surfaces, str):
        bare, bare_description = (), f"jsblin finds no bare airframe of {model!r}: {surfaces}"
    else:
        bare = tuple(controls[:-3]) + tuple(
            Control(s.axis, (s.property,), s.unit, s.per_property, s.min, s.max, c.table_iii, note=s.note)
            for s, c in zip(surfaces, controls[-3:]))
        bare_description = ("bare airframe: the components that write " + ", ".join(s.property for s in surfaces)
                            + " removed; those deflections are the inputs")
    return AircraftConfig(name=model, jsbsim_model=model, description=f"JSBSim model {model}",
                          default_fcs="on", controls_fcs_off=bare,
                          controls_fcs_on=tuple(controls), fcs_off_description=bare_description, source="generic")


def _parse(xml: Path) -> ET.Element:
    try:
        return ET.parse(xml).getroot()
    except ET.ParseError as exc:
        raise ModelLoadError(f"{xml}: not valid XML ({exc})") from None


def _count_engines(xml: Path) -> int:
    try:
        tree = ET.parse(xml)
    except ET.ParseError as exc:
        raise ModelLoadError(f"{xml}: not valid XML ({exc})") from None
    prop = tree.getroot().find("propulsion")
    return 0 if prop is None else len(prop.findall("engine"))


def resolve_config(name: str, root: str | os.PathLike | None = None) -> tuple[AircraftConfig, Path]:
    """The configuration and JSBSim root for an aircraft name.

    A name with a jsblin folder uses it (its model is looked up under ``root`` or the
    wheel); any other name must be a JSBSim model under the root.
    """
    check_text(name, "name")
    check_path(root, "root", none=True)
    jroot = jsbsim_root(root)
    if name in known_aircraft():
        config = load_config(name)
        xml = jroot / "aircraft" / config.jsbsim_model / f"{config.jsbsim_model}.xml"
        if not xml.is_file():
            raise ModelLoadError(f"aircraft {name!r} needs the JSBSim model {xml}, which does not exist")
        return config, jroot
    return generic_config(name, jroot), jroot


def named_condition(config: AircraftConfig, condition_id: str, *, cg: str | None = None,
                    hold: str = "mach") -> FlightCondition:
    """One of the aircraft's named conditions, at a c.g. and holding Mach or airspeed.

    Parameters
    ----------
    config : AircraftConfig
    condition_id : str
        E.g. ``"V"`` (case-insensitive).
    cg : str or None
        ``"fwd"`` (default), ``"aft"`` or a fraction of the MAC. A fraction must lie in
        the table's range widened by 0.05 MAC on either side.
    hold : str
        ``"mach"`` or ``"vc"``.
    """
    check_has(config, "config", "an AircraftConfig (from jsblin.resolve_config)", ("conditions", "mass_properties"))
    check_text(condition_id, "condition_id")
    check_text(cg, "cg", none=True)
    check_choice(hold, "hold", ("mach", "vc"))
    if not config.conditions:
        raise UsageError(f"aircraft {config.name!r} has no named conditions; "
                         "use --altitude-ft H (--mach M | --vc-kts V)")
    by_id = {c["id"].upper(): c for c in config.conditions}
    row = by_id.get(condition_id.upper())
    if row is None:
        raise UnknownNameError(f"unknown condition {condition_id!r} for {config.name}; "
                               f"known: {', '.join(config.condition_ids())}")
    lo, hi = float(row["cg_forward_mac"]), float(row["cg_aft_mac"])
    label = (cg or "fwd").lower()
    if label in ("fwd", "forward"):
        cg_mac, label = lo, "fwd"
    elif label == "aft":
        cg_mac = hi
    else:
        try:
            cg_mac = float(label)
        except ValueError:
            raise UsageError(f"--cg must be fwd, aft or a fraction of the MAC, got {cg!r}") from None
        if not (math.isfinite(cg_mac) and lo - 0.05 <= cg_mac <= hi + 0.05):
            raise UsageError(f"--cg {cg}: outside the range allowed for condition {row['id']} "
                             f"({lo - 0.05:.2f} to {hi + 0.05:.2f} MAC; the table's is {lo:.2f} to {hi:.2f})")
    if hold not in ("mach", "vc"):
        raise UsageError(f"--hold must be mach or vc, got {hold!r}")
    weight_kg = float(row["weight_kg"])
    mp = config.mass_properties
    notes = [row["note"]] if row.get("note") else []
    inertia = None
    source = "stock model"
    if mp:
        inertia = tuple(float(mp[k]) for k in ("ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2", "ixz_kg_m2"))
        source = mp.get("source", "aircraft.toml")
        if config.mass_properties_ix.get("scale_by_weight") and row["id"] == "IX":
            ratio = weight_kg / float(mp["for_weight_kg"])
            inertia = tuple(i * ratio for i in inertia)
            source = config.mass_properties_ix.get("source", "scaled by weight")
            notes.append(f"inertias: {source}")
    alt_m = float(row["altitude_m"])
    mach, vc = float(row["mach"]), float(row["vc_kt"])
    vc_of_mach = mach_to_vc_kt(mach, alt_m)
    if abs(vc_of_mach - vc) > 2.0:
        notes.append(f"the table's Mach {mach:.3f} is {vc_of_mach:.0f} kt CAS at {alt_m:.0f} m and its "
                     f"{vc:.0f} kt is Mach {vc_kt_to_mach(vc, alt_m):.3f}: they disagree; holding "
                     f"{'Mach' if hold == 'mach' else 'airspeed'} (--hold {'vc' if hold == 'mach' else 'mach'} for the other)")
    flap = float(row.get("flap_deg", 0.0))
    return FlightCondition(
        aircraft=config.name,
        condition_id=row["id"],
        description=row.get("description", ""),
        altitude_m=alt_m,
        hold=hold,
        mach=mach if hold == "mach" else None,
        vc_kt=vc if hold == "vc" else None,
        gamma_deg=0.0,
        weight_kg=weight_kg,
        cg_mac=cg_mac,
        cg_label=label if label in ("fwd", "aft") else f"{cg_mac:g}",
        inertia_kg_m2=inertia,
        inertia_source=source,
        flap_deg=flap,
        gear_down=row.get("gear", "up") == "down",
        table_mach=mach,
        table_vc_kt=vc,
        notes=tuple(notes),
    )


def condition_from_dict(config: AircraftConfig, doc: dict) -> FlightCondition:
    """The flight condition a result document was made at (its ``condition`` part).

    A named condition is rebuilt from the aircraft folder at the document's c.g. and
    held speed; explicit flags from the altitude, speed and flight-path angle.
    """
    try:
        if doc.get("id"):
            return named_condition(config, str(doc["id"]), cg=f"{float(doc['cg_mac'])!r}",
                                   hold=doc.get("hold", "mach"))
        from jsblin.conditions import explicit_condition
        from jsblin.units import m_to_ft

        return explicit_condition(config.name, altitude_ft=m_to_ft(float(doc["altitude_m"])),
                                  mach=doc.get("mach"), vc_kt=doc.get("vc_kt"), gamma_deg=doc.get("gamma_deg"))
    except (KeyError, TypeError, ValueError) as exc:
        raise UsageError(f"the document's condition cannot be rebuilt: {exc}") from None


# ----------------------------------------------------------------------------------
# The runtime copy
# ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class RuntimeModel:
    """A patched JSBSim model ready to load.

    Attributes
    ----------
    root : pathlib.Path
        A JSBSim root directory holding ``aircraft/<model>/<model>.xml``.
    model : str
        The model name to pass to ``load_model``.
    patch : dict
        What was changed (JSON-ready): removed elements, mass properties, FCS.
    """

    root: Path
    model: str
    patch: dict


def _mass_patch(condition: FlightCondition, config: AircraftConfig) -> dict | None:
    if condition.weight_kg is None:
        return None
    _check_mass(condition)
    if config.mac_leading_edge_x_in is None or config.mac_chord_ft is None:
        raise AircraftFileError(f"{config.source}: [mac] leading_edge_x_in and chord_ft are needed for a c.g. position")
    cg_x_in = config.mac_leading_edge_x_in + condition.cg_mac * config.mac_chord_ft * 12.0
    patch = {"weight_lb": kg_to_lb(condition.weight_kg), "cg_x_in": cg_x_in}
    if condition.inertia_kg_m2 is not None:
        patch["inertia_slug_ft2"] = [i / KG_M2_PER_SLUG_FT2 for i in condition.inertia_kg_m2]
    return patch


def _check_mass(condition: FlightCondition) -> None:
    """Refuse mass properties no airplane has before they reach JSBSim or the cache (a NaN
    weight would be written into the runtime copy and fail inside JSBSim, naming nothing)."""
    checks = [("weight_kg", condition.weight_kg, True), ("cg_mac", condition.cg_mac, False)]
    if condition.inertia_kg_m2 is not None:
        checks += [(f"inertia_kg_m2[{i}] ({n})", v, n != "ixz")
                   for i, (n, v) in enumerate(zip(("ixx", "iyy", "izz", "ixz"), condition.inertia_kg_m2))]
    for name, value, positive in checks:
        ok = isinstance(value, (int, float)) and math.isfinite(value) and (value > 0 or not positive)
        if not ok:
            raise UsageError(f"condition {condition.condition_id or condition.description!r}: {name} must be a finite "
                             f"number{' > 0' if positive else ''}, got {value!r}", parameter="condition")


def _location_in(elem: ET.Element) -> tuple[float, float, float]:
    unit = (elem.get("unit") or "IN").upper()
    scale = {"IN": 1.0, "FT": 12.0, "M": 1.0 / M_PER_IN}.get(unit)
    if scale is None:
        raise ModelLoadError(f"location unit {unit!r} not understood")
    return tuple(float((elem.findtext(k) or "0").strip()) * scale for k in ("x", "y", "z"))


def _set_location(elem: ET.Element, xyz_in: tuple[float, float, float]) -> None:
    elem.set("unit", "IN")
    for k, v in zip(("x", "y", "z"), xyz_in):
        child = elem.find(k)
        if child is None:
            child = ET.SubElement(elem, k)
        child.text = f" {v!r} "


def _weight_lb(elem: ET.Element | None, default: float = 0.0) -> float:
    if elem is None or elem.text is None:
        return default
    unit = (elem.get("unit") or "LBS").upper()
    value = float(elem.text.strip())
    return value / 0.45359237 if unit == "KG" else value


def _apply_mass(root: ET.Element, patch: dict, xml: Path) -> None:
    mb = root.find("mass_balance")
    if mb is None:
        raise ModelLoadError(f"{xml}: no <mass_balance> to patch")
    cg = mb.find("location[@name='CG']")
    if cg is None:
        raise ModelLoadError(f"{xml}: <mass_balance> has no CG location")
    _, _, cg_z = _location_in(cg)
    target = (patch["cg_x_in"], 0.0, cg_z)
    # Fuel tanks and point masses are moved onto the target c.g.: they then neither shift
    # it nor add parallel-axis inertia, so the totals JSBSim computes are exactly the
    # condition's weight, c.g. and inertias. Their mass still counts (and burns).
    carried_lb = 0.0
    for pm in mb.findall("pointmass"):
        carried_lb += _weight_lb(pm.find("weight"))
        loc = pm.find("location")
        if loc is not None:
            _set_location(loc, target)
    prop = root.find("propulsion")
    for tank in ([] if prop is None else prop.findall("tank")):
        carried_lb += _weight_lb(tank.find("contents"))
        loc = tank.find("location")
        if loc is not None:
            _set_location(loc, target)
        for k in ("radius", "inner_radius"):
            for e in tank.findall(k):
                tank.remove(e)
    empty_lb = patch["weight_lb"] - carried_lb
    if empty_lb < 0.1 * patch["weight_lb"]:
        raise UsageError(f"weight {patch['weight_lb']:.0f} lb leaves too little for the airframe after "
                         f"{carried_lb:.0f} lb of fuel and point masses in {xml.name}")
    ew = mb.find("emptywt")
    if ew is None:
        ew = ET.SubElement(mb, "emptywt")
    ew.set("unit", "LBS")
    ew.text = f" {empty_lb!r} "
    _set_location(cg, target)
    if "inertia_slug_ft2" in patch:
        ixx, iyy, izz, ixz = patch["inertia_slug_ft2"]
        # Table VI's Ixz is the product of inertia int(x z dm) in body axes, positive for
        # the 737 (its B matrix: an aileron's r_dot/p_dot is +0.084 in TM-78710 Table
        # III). With negated_crossproduct_inertia="true" JSBSim reads <ixz> as that
        # product NEGATED, the tensor's off-diagonal element, and reports the same
        # value in inertia/ixz-slugs_ft2 (measured: a pure rolling moment gives
        # r_dot/p_dot = -ixz/Izz), so the product goes in with its sign flipped.
        mb.set("negated_crossproduct_inertia", "true")
        for tag, value in (("ixx", ixx), ("iyy", iyy), ("izz", izz), ("ixz", -ixz), ("ixy", 0.0), ("iyz", 0.0)):
            e = mb.find(tag)
            if e is None:
                e = ET.SubElement(mb, tag)
            e.set("unit", "SLUG*FT2")
            e.text = f" {value!r} "


def _apply_fcs_off(root: ET.Element, removals: tuple[tuple[str, str], ...], xml: Path) -> list[str]:
    done = []
    for component, inp in removals:
        found = False
        for elem in root.iter():
            if elem.get("name") == component:
                for child in list(elem.findall("input")):
                    if (child.text or "").strip() == inp:
                        elem.remove(child)
                        found = True
        if not found:
            raise ModelLoadError(f"{xml}: bare airframe: no component {component!r} with input {inp!r}")
        done.append(f"{component}: input {inp} removed")
    return done


def _extra_xml(root: ET.Element, extra_functions: tuple[tuple[str, str], ...]) -> None:
    """Append ``(axis, xml_text)`` aerodynamic functions (derivative increments).

    An empty axis name puts the element directly into ``<aerodynamics>`` (first): that is
    where ``<property value="0">name</property>`` declares a property the functions use
    (JSBSim 1.3.3 reads it there before the axes).
    """
    aero = root.find("aerodynamics")
    if aero is None:
        raise ModelLoadError("model has no <aerodynamics> to extend")
    declarations = 0
    for axis_name, text in extra_functions:
        if not axis_name:
            aero.insert(declarations, ET.fromstring(text))
            declarations += 1
            continue
        axis = aero.find(f"axis[@name='{axis_name}']")
        if axis is None:
            axis = ET.SubElement(aero, "axis", name=axis_name)
        axis.append(ET.fromstring(text))


def build_runtime(config: AircraftConfig, root: Path, condition: FlightCondition, fcs: str,
                  extra_functions: tuple[tuple[str, str], ...] = (), fcs_states: bool = False) -> RuntimeModel:
    """Write (or reuse) the socket-free patched copy of the aircraft's JSBSim model.

    The copy lives in ``cache_dir()/runtime/<sha256>``, keyed by the source XML, the
    patch and the format version; it is built in a temporary directory and renamed into
    place, so two processes building the same copy at once both end with a whole one.

    Parameters
    ----------
    config, root : from :func:`resolve_config`
    condition : FlightCondition
        Its weight, c.g. and inertias are applied when given.
    fcs : str
        ``"on"`` (as JSBSim flies it) or ``"off"`` (bare airframe, per ``[fcs_off]``).
    extra_functions : tuple of (axis, xml) pairs
        Aerodynamic functions to add (used for derivative increments).
    fcs_states : bool
        ``--with fcs``: the FCS filters get states (:func:`jsblin.fcs_dynamics.residualize_fcs`).
    """
    if fcs not in ("on", "off"):
        raise UsageError(f"--fcs must be on or off, got {fcs!r}")
    bare = fcs == "off" and not config.fcs_off_removals
    if bare and not config.controls_fcs_off:
        why = config.fcs_off_description or f"jsblin does not know the bare airframe of {config.name!r}"
        raise UsageError(f"--fcs off: {why}; use --fcs on")
    model = config.jsbsim_model
    src_dir = root / "aircraft" / model
    xml = src_dir / f"{model}.xml"
    source_bytes = xml.read_bytes()
    mass = _mass_patch(condition, config)
    spec = {"format": _RUNTIME_FORMAT, "model": model, "mass": mass, "fcs": fcs,
            "removals": [list(r) for r in config.fcs_off_removals] if fcs == "off" else [],
            "bare": [list(c.properties) for c in config.controls_fcs_off] if bare else [],
            "extra": [list(e) for e in extra_functions], "source_dir": str(src_dir)}
    if fcs_states:  # only then, so the plain copies keep their keys; the state patch's layout
        spec["fcs_states"] = 2
    key = hashlib.sha256(source_bytes + json.dumps(spec, sort_keys=True).encode()).hexdigest()[:24]
    top_xml = f"aircraft/{model}/{xml.name}"
    cached = load_entry(key, spec, top_xml)
    if cached is not None:
        return RuntimeModel(cached.root, model, cached.patch)

    try:
        tree = ET.ElementTree(ET.fromstring(source_bytes))
    except ET.ParseError as exc:
        raise ModelLoadError(f"{xml}: not valid XML ({exc})") from None
    top = tree.getroot()
    removed = []
    for tag in ("input", "output"):
        for elem in top.findall(tag):
            removed.append(f"<{tag}" + "".join(f' {k}="{v}"' for k, v in elem.attrib.items()) + ">")
            top.remove(elem)
    patch: dict = {"removed": removed, "fcs": fcs}
    if bare:
        surfaces = find_surfaces(top, xml, root)
        if isinstance(surfaces, str):
            raise UsageError(f"--fcs off: jsblin finds no bare airframe of {config.name!r}: {surfaces}; use --fcs on")
        patch["fcs_off"] = apply_bare_airframe(top, xml, root, surfaces)
    elif fcs == "off":
        patch["fcs_off"] = _apply_fcs_off(top, config.fcs_off_removals, xml)
    # Dynamic FCS elements: steady in evaluations, JSBSim's own in flight (jsblin.fcs_dynamics).
    patch["fcs_dynamics"] = [e.record() for e in residualize_fcs(top, xml, root, fcs_states)]
    if mass is not None:
        _apply_mass(top, mass, xml)
        patch["mass"] = mass
    if extra_functions:
        _extra_xml(top, extra_functions)
        patch["extra_functions"] = [e[1] for e in extra_functions]

    def _fill(tmp: Path) -> dict:
        adir = tmp / "aircraft" / model
        adir.mkdir(parents=True)
        # Everything else of the model's folder (systems, engines, tables it includes)
        # is linked, not copied: only the top file is patched.
        for entry in src_dir.iterdir():
            if entry.name != xml.name:
                os.symlink(entry, adir / entry.name)
        for sub in ("engine", "systems", "scripts"):
            if (root / sub).exists():
                os.symlink(root / sub, tmp / sub)
        tree.write(adir / xml.name, encoding="utf-8", xml_declaration=True)
        return patch

    built = store_entry(key, spec, top_xml, _fill)
    return RuntimeModel(built.root, model, built.patch)


