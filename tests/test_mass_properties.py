"""Mass properties read back from JSBSim match TM-78710 Table VI, for I-IX at both c.g.s.

Sources: tests/data/reference/b737_conditions_table_vi.csv (weight, c.g.) and
b737_mass_properties_table_vi.json (footnote a inertias, for 40 823 kg); issue 2 item 3
(inertias within 0.5 %, c.g. within 0.002 MAC). Condition IX has no inertias in Table VI:
jsblin scales footnote a's by the weight ratio (radii of gyration kept, as
aircraft/737/aircraft.toml documents), so IX is checked against that scaling. The
properties are read straight from JSBSim (``inertia/*``) and converted here with the
exact unit definitions, not through jsblin's own conversion.
"""

from __future__ import annotations

import csv
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

_LB_KG = 0.45359237
_SLUG_KG = _LB_KG * 9.80665 / 0.3048       # 1 slug = 1 lbf s^2/ft
_SLUG_FT2_KG_M2 = _SLUG_KG * 0.3048 ** 2


@pytest.fixture(scope="module")
def table(reference_dir):
    with open(reference_dir / "b737_conditions_table_vi.csv", newline="", encoding="utf-8") as fh:
        rows = {r["condition"]: r for r in csv.DictReader(fh)}
    inertia = json.loads((reference_dir / "b737_mass_properties_table_vi.json").read_text(encoding="utf-8"))
    return rows, inertia


def _mac_leading_edge_in(session) -> tuple[float, float]:
    """MAC leading edge and chord from the model file: AERORP at 25 % MAC (Aeromatic)."""
    top = ET.parse(session.runtime.root / "aircraft" / "737" / "737.xml").getroot()
    aerorp = float(top.find("metrics/location[@name='AERORP']/x").text)
    chord_in = float(top.find("metrics/chord").text) * 12.0
    return aerorp - 0.25 * chord_in, chord_in


@pytest.mark.parametrize("cg", ["fwd", "aft"])
@pytest.mark.parametrize("cid", ["I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX"])
def test_jsbsim_reads_back_table_vi_mass_properties(trimmed, table, cid, cg):
    """JSBSim's inertia/weight-lbs, cg-x-in and ixx/iyy/izz/ixz-slugs_ft2 after loading the
    runtime copy: weight within 0.5 % of Table VI's, c.g. within 0.002 MAC of its forward
    or aft value, inertias within 0.5 % of footnote a's (IX: times 31 746.0 / 40 823)."""
    rows, ref = table
    row = rows[cid]
    s, _ = trimmed("737", condition=cid, cg=cg)
    weight_kg = s.get_property("inertia/weight-lbs") * _LB_KG
    assert weight_kg == pytest.approx(float(row["weight_kg"]), rel=0.005)
    le_in, chord_in = _mac_leading_edge_in(s)
    cg_mac = (s.get_property("inertia/cg-x-in") - le_in) / chord_in
    want_cg = float(row["cg_forward_mac"] if cg == "fwd" else row["cg_aft_mac"])
    assert cg_mac == pytest.approx(want_cg, abs=0.002)
    scale = float(row["weight_kg"]) / float(ref["for_weight_kg"]) if cid == "IX" else 1.0
    for axis in ("xx", "yy", "zz", "xz"):
        # inertia/ixz-slugs_ft2 is JSBSim's tensor element, -int(x z dm); Table VI gives
        # the product int(x z dm) itself (see jsblin.aircraft._apply_mass).
        sign = -1.0 if axis == "xz" else 1.0
        got = sign * s.get_property(f"inertia/i{axis}-slugs_ft2") * _SLUG_FT2_KG_M2
        want = float(ref[f"I{axis}_kg_m2"]) * scale
        assert got == pytest.approx(want, rel=0.005), axis
    # jsblin's own read-back (used in trim documents) says the same.
    mp = s.mass_properties()
    assert mp.cg_mac == pytest.approx(cg_mac, abs=1e-9)
    assert mp.ixz_kg_m2 > 0


def _stock_weight_lb(xml: Path) -> float:
    """Empty weight + tank contents + point masses of a JSBSim model file, lb."""
    top = ET.parse(xml).getroot()

    def lb(elem):
        value = float(elem.text)
        return value / _LB_KG if (elem.get("unit") or "LBS").upper() == "KG" else value

    total = lb(top.find("mass_balance/emptywt"))
    total += sum(lb(e) for e in top.findall("propulsion/tank/contents"))
    total += sum(lb(e) for e in top.findall("mass_balance/pointmass/weight"))
    return total


def test_stock_mass_properties_are_left_alone(trimmed):
    """Explicit flags fly the stock model's mass (DESIGN.md: 107 000 lb, no point masses):
    JSBSim's weight read-back equals the stock 737.xml's empty weight plus its tanks'
    contents within 0.5 %, and no mass patch is recorded."""
    from jsblin.aircraft import jsbsim_root

    s, _ = trimmed("737", altitude_ft=20000.0, mach=0.735, fcs="on")
    assert "mass" not in s.runtime.patch
    stock = _stock_weight_lb(jsbsim_root() / "aircraft" / "737" / "737.xml")
    assert s.get_property("inertia/weight-lbs") == pytest.approx(stock, rel=0.005)
    assert stock == pytest.approx(107000.0, rel=0.005)
