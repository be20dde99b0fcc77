"""The schema of a JSBSim aircraft's ``aircraft.toml``, checked whole when the file is read.

:func:`check_aircraft_document` walks every table and key of the parsed TOML before
anything is built or cached: unknown keys, types (a number is a TOML integer or float,
never a string or a boolean), finiteness (TOML allows ``nan`` and ``inf``) and ranges
(positive weight and principal inertias forming a physical inertia tensor, c.g. within
0..1 MAC, Mach in (0, 5), altitude in JSBSim's standard atmosphere, positive airspeeds,
unique condition ids). The first violation is an :class:`~jsblin.errors.AircraftFileError`
of one line naming the file, the key and what is allowed (exit status 2).

A key added to the file format is added here, in :data:`_SCHEMA`, with its type and range.
"""

from __future__ import annotations

import math

from jsblin.conditions import MAX_ALTITUDE_FT
from jsblin.errors import AircraftFileError
from jsblin.units import ft_to_m

__all__ = ["check_aircraft_document"]

_MAX_ALTITUDE_M = ft_to_m(MAX_ALTITUDE_FT)
_MAX_MACH = 5.0
_MAX_VC_KT = 1500.0


class _Num:
    """A finite number within ``lo``..``hi`` (``open_lo``/``open_hi``: the bound excluded)."""

    def __init__(self, lo: float = -math.inf, hi: float = math.inf, unit: str = "", *,
                 open_lo: bool = False, open_hi: bool = False, nonzero: bool = False):
        self.lo, self.hi, self.unit = lo, hi, unit
        self.open_lo, self.open_hi, self.nonzero = open_lo, open_hi, nonzero

    def allowed(self) -> str:
        parts = []
        if self.lo > -math.inf:
            parts.append(f"{'>' if self.open_lo else '>='} {self.lo:g}")
        if self.hi < math.inf:
            parts.append(f"{'<' if self.open_hi else '<='} {self.hi:g}")
        if self.nonzero:
            parts.append("not 0")
        text = "a finite number" + (" " + " and ".join(parts) if parts else "")
        return text + (f" {self.unit}" if self.unit else "")

    def check(self, value) -> bool:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            return False
        if value < self.lo or value > self.hi or (self.open_lo and value == self.lo) \
                or (self.open_hi and value == self.hi):
            return False
        return not (self.nonzero and value == 0)


class _Str:
    def __init__(self, choices: tuple[str, ...] = (), *, nonempty: bool = False):
        self.choices, self.nonempty = choices, nonempty

    def allowed(self) -> str:
        if self.choices:
            return " or ".join(f'"{c}"' for c in self.choices)
        return "a non-empty string" if self.nonempty else "a string"

    def check(self, value) -> bool:
        if not isinstance(value, str):
            return False
        if self.choices:
            return value in self.choices
        return bool(value.strip()) or not self.nonempty


class _Bool:
    def allowed(self) -> str:
        return "true or false"

    def check(self, value) -> bool:
        return isinstance(value, bool)


class _List:
    """A list of ``item`` values (``or_one``: a single value stands for a list of one)."""

    def __init__(self, item, *, or_one: bool = False, nonempty: bool = False):
        self.item, self.or_one, self.nonempty = item, or_one, nonempty

    def allowed(self) -> str:
        many = f"a {'non-empty ' if self.nonempty else ''}list of {self.item.allowed()}"
        return f"{self.item.allowed()} or {many}" if self.or_one else many

    def check(self, value) -> bool:
        if self.or_one and not isinstance(value, list):
            return self.item.check(value)
        if not isinstance(value, list) or (self.nonempty and not value):
            return False
        return all(self.item.check(v) for v in value)


_TEXT = _Str()
_NAME = _Str(nonempty=True)
_DEG = _Num(-90.0, 90.0, "deg")

# table -> {key: (checker, required)}; "[[x]]" marks an array of tables.
_SCHEMA: dict[str, dict[str, tuple[object, bool]]] = {
    "": {
        "name": (_NAME, True), "description": (_TEXT, False), "kind": (_Str(("jsbsim", "lateral-derivatives")), False),
        "jsbsim_model": (_NAME, True), "default_fcs": (_Str(("on", "off")), False), "mac": ("table", False),
        "fcs_off": ("table", False), "controls": ("[[controls]]", True), "lacks": ("table", False),
        "flaps": ("table", False), "gear": ("table", False), "mass_properties": ("table", False),
        "mass_properties_ix": ("table", False), "conditions": ("[[conditions]]", False),
    },
    "mac": {"chord_ft": (_Num(0.0, 1000.0, "ft", open_lo=True), True),
            "leading_edge_x_in": (_Num(-1e5, 1e5, "in"), True),
            "reference_fraction": (_Num(0.0, 1.0), False)},
    "fcs_off": {"description": (_TEXT, False), "remove_inputs": ("[[fcs_off.remove_inputs]]", False)},
    "fcs_off.remove_inputs": {"component": (_NAME, True), "input": (_NAME, True)},
    "controls": {
        "name": (_NAME, True), "table_iii": (_TEXT, False), "property": (_List(_NAME, or_one=True, nonempty=True), True),
        "unit": (_NAME, True), "per_property": (_Num(nonzero=True), True), "fcs_on_unit": (_NAME, False),
        "min": (_Num(), True), "max": (_Num(), True), "thrust": (_List(_NAME, or_one=True), False),
        "note": (_TEXT, False),
    },
    "lacks": {},  # free keys (Table III symbols), string values
    "flaps": {"property": (_NAME, True), "detents_deg": (_List(_DEG, nonempty=True), False)},
    "gear": {"property": (_NAME, True)},
    "mass_properties": {
        "source": (_TEXT, False), "for_weight_kg": (_Num(0.0, 1e7, "kg", open_lo=True), False),
        "ixx_kg_m2": (_Num(0.0, 1e10, "kg m^2", open_lo=True), True),
        "iyy_kg_m2": (_Num(0.0, 1e10, "kg m^2", open_lo=True), True),
        "izz_kg_m2": (_Num(0.0, 1e10, "kg m^2", open_lo=True), True),
        "ixz_kg_m2": (_Num(-1e10, 1e10, "kg m^2"), True),
    },
    "mass_properties_ix": {"source": (_TEXT, False), "scale_by_weight": (_Bool(), False)},
    "conditions": {
        "id": (_NAME, True), "description": (_TEXT, False),
        "weight_kg": (_Num(0.0, 1e7, "kg", open_lo=True), True),
        "cg_forward_mac": (_Num(0.0, 1.0, "MAC"), True), "cg_aft_mac": (_Num(0.0, 1.0, "MAC"), True),
        "flap_deg": (_DEG, False), "gear": (_Str(("up", "down")), False),
        "altitude_m": (_Num(0.0, _MAX_ALTITUDE_M, "m"), True),
        "mach": (_Num(0.0, _MAX_MACH, open_lo=True, open_hi=True), True),
        "vc_kt": (_Num(0.0, _MAX_VC_KT, "kt", open_lo=True), True),
        "note": (_TEXT, False),
    },
}


def _fail(where: str, key: str, allowed: str, value) -> AircraftFileError:
    return AircraftFileError(f"{where}: {key} must be {allowed}, got {value!r}")


def _check_table(table: dict, name: str, where: str) -> None:
    schema = _SCHEMA[name]
    if name == "lacks":
        for key, value in table.items():
            if not isinstance(value, str):
                raise _fail(where, f"[lacks] {key!r}", "a string (why the model lacks it)", value)
        return
    unknown = sorted(set(table) - set(schema))
    if unknown:
        raise AircraftFileError(f"{where}: unknown key {unknown[0]!r}; allowed: {', '.join(sorted(schema))}")
    for key, (kind, required) in schema.items():
        if key not in table:
            if required and isinstance(kind, str) and kind.startswith("[["):
                raise AircraftFileError(f"{where}: no {kind} (at least one is needed)")
            if required:
                raise AircraftFileError(f"{where}: missing key {key!r} ({_allowed(kind)})")
            continue
        value = table[key]
        if kind == "table":
            if not isinstance(value, dict):
                raise _fail(where, f"[{key}]", "a table", value)
            _check_table(value, key if not name else f"{name}.{key}", f"{where} [{key}]")
        elif isinstance(kind, str) and kind.startswith("[["):
            sub = kind[2:-2]
            if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
                raise _fail(where, kind, "an array of tables", value)
            if required and not value:
                raise AircraftFileError(f"{where}: no {kind} (at least one is needed)")
            for i, item in enumerate(value):
                label = f" (id {item['id']!r})" if isinstance(item.get("id"), str) else ""
                _check_table(item, sub, f"{where} [{kind.strip('[]')}] #{i + 1}{label}")
        elif not kind.check(value):
            raise _fail(where, key, kind.allowed(), value)


def _allowed(kind) -> str:
    if kind == "table":
        return "a table"
    if isinstance(kind, str):
        return f"an array of tables {kind}"
    return kind.allowed()


def check_aircraft_document(doc: dict, where: str) -> None:
    """Check a parsed ``aircraft.toml`` of ``kind = "jsbsim"`` whole.

    Parameters
    ----------
    doc : dict
        The TOML document.
    where : str
        The file, for the message.

    Raises
    ------
    AircraftFileError
        The first key that is unknown, missing, of the wrong type, not finite or out of
        range, or conditions that contradict each other; one line naming file, key and
        what is allowed.
    """
    _check_table(doc, "", where)
    names = [c["name"] for c in doc["controls"]]
    for i, c in enumerate(doc["controls"]):
        w = f"{where} [controls] #{i + 1}"
        if not c["max"] > c["min"]:
            raise AircraftFileError(f"{w}: max must exceed min, got min={c['min']!r}, max={c['max']!r}")
        if names.count(c["name"]) > 1:
            raise AircraftFileError(f"{w}: name {c['name']!r} repeats; control names must be unique")
    mp = doc.get("mass_properties")
    if mp:
        ixx, iyy, izz, ixz = (mp[k] for k in ("ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2", "ixz_kg_m2"))
        # A rigid body's principal moments obey the triangle inequalities, and the x-z block
        # of its inertia tensor is positive definite: anything else is no physical airplane.
        for a, b, c, label in ((ixx, iyy, izz, "izz_kg_m2 <= ixx_kg_m2 + iyy_kg_m2"),
                               (ixx, izz, iyy, "iyy_kg_m2 <= ixx_kg_m2 + izz_kg_m2"),
                               (iyy, izz, ixx, "ixx_kg_m2 <= iyy_kg_m2 + izz_kg_m2")):
            if c > a + b:
                raise AircraftFileError(f"{where} [mass_properties]: the inertias must satisfy {label} "
                                        f"(a rigid body's), got ixx={ixx!r}, iyy={iyy!r}, izz={izz!r}")
        if ixz * ixz >= ixx * izz:
            raise AircraftFileError(f"{where} [mass_properties]: ixz_kg_m2^2 must be below ixx_kg_m2 * izz_kg_m2 "
                                    f"(a positive-definite inertia tensor), got ixz={ixz!r}")
        if doc.get("mass_properties_ix", {}).get("scale_by_weight") and "for_weight_kg" not in mp:
            raise AircraftFileError(f"{where} [mass_properties]: missing key 'for_weight_kg' "
                                    "(needed by [mass_properties_ix] scale_by_weight)")
    conditions = doc.get("conditions", [])
    if conditions and "mac" not in doc:
        raise AircraftFileError(f"{where}: missing table [mac] (chord_ft, leading_edge_x_in): "
                                "named conditions place their c.g. on the MAC")
    seen: dict[str, int] = {}
    for i, c in enumerate(conditions):
        w = f"{where} [conditions] #{i + 1} (id {c['id']!r})"
        key = c["id"].upper()  # ids are looked up case-insensitively
        if key in seen:
            raise AircraftFileError(f"{w}: id repeats condition #{seen[key]}; condition ids must be unique "
                                    "(case-insensitive)")
        seen[key] = i + 1
        if c["cg_forward_mac"] > c["cg_aft_mac"]:
            raise AircraftFileError(f"{w}: cg_forward_mac must not exceed cg_aft_mac, got "
                                    f"{c['cg_forward_mac']!r} and {c['cg_aft_mac']!r}")
