"""The 737's flight conditions against TM-78710 Table VI, and the ISA / Mach-CAS conversions.

Sources: tests/data/reference/b737_conditions_table_vi.csv and
b737_mass_properties_table_vi.json (TM-78710 Table VI), ICAO Doc 7488 (standard
atmosphere), DESIGN.md, and JSBSim's own standard atmosphere as an independent
implementation.
"""

from __future__ import annotations

import csv
import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin.aircraft import load_config
from jsblin.conditions import isa, mach_to_vc_kt, vc_kt_to_mach

_FT = 0.3048            # m per ft (exact)
_KT = 1852.0 / 3600.0   # m/s per kt (exact)
_R_EARTH_M = 6356766.0  # ICAO radius used for geopotential altitude


def _table_vi(reference_dir):
    with open(reference_dir / "b737_conditions_table_vi.csv", newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def _words_in_order(short: str, long: str) -> bool:
    """Every word of ``short`` appears in ``long`` in the same order."""
    it = iter(long.lower().replace("(", " ").replace(")", " ").split())
    return all(any(w == x for x in it) for w in short.lower().split())


def test_toml_conditions_equal_table_vi_field_by_field(reference_dir):
    """aircraft/737/aircraft.toml's nine conditions equal TM-78710 Table VI (reference CSV) with tolerance
    0, notes holding every word of the CSV's note in order."""
    # Both are transcriptions of the same printed digits; a note may add the footnote letter and the
    # seed's wording ("chosen as being 10 percent ...", seed line 962).
    rows = _table_vi(reference_dir)
    config = load_config("737")
    assert [c["id"] for c in config.conditions] == [r["condition"] for r in rows] == \
        ["I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX"]
    for row, cond in zip(rows, config.conditions):
        where = f"condition {row['condition']}"
        assert cond["description"] == row["description"], where
        for key in ("weight_kg", "cg_forward_mac", "cg_aft_mac", "flap_deg", "altitude_m", "mach", "vc_kt"):
            assert float(cond[key]) == float(row[key]), f"{where}: {key}"
        assert cond["gear"] == row["gear"], where
        if row["note"]:
            assert _words_in_order(row["note"], cond.get("note", "")), f"{where}: note {cond.get('note')!r}"


def test_toml_inertias_equal_table_vi(reference_dir):
    """The TOML's inertias and their weight equal Table VI footnote a (reference JSON), exactly."""
    ref = json.loads((reference_dir / "b737_mass_properties_table_vi.json").read_text(encoding="utf-8"))
    mp = load_config("737").mass_properties
    assert float(mp["for_weight_kg"]) == float(ref["for_weight_kg"])
    for axis in ("xx", "yy", "zz", "xz"):
        assert float(mp[f"i{axis}_kg_m2"]) == float(ref[f"I{axis}_kg_m2"]), axis


def test_isa_matches_icao_table():
    """ISA against ICAO Doc 7488 printed values: sea level 288.15 K, 101325 Pa, 340.294 m/s;
    11 000 m 216.65 K, 22632.1 Pa, 295.070 m/s; 20 000 m 5474.9 Pa. Tolerances: 0.01 K,
    1 Pa (0.5 Pa at 20 km), 0.005 m/s (the table's last digit)."""
    for alt_m, t_k, p_pa, a_m_s, p_tol in ((0.0, 288.15, 101325.0, 340.294, 1.0),
                                          (11000.0, 216.65, 22632.1, 295.070, 1.0),
                                          (20000.0, 216.65, 5474.9, 295.070, 0.5)):
        t, p, a = isa(alt_m)
        assert t == pytest.approx(t_k, abs=0.01)
        assert p == pytest.approx(p_pa, abs=p_tol)
        assert a == pytest.approx(a_m_s, abs=0.005)


def test_design_note_403_kt_at_6096_m_is_mach_0_859():
    """DESIGN.md: "403 kt is Mach 0.859" at 6096 m (Table VI condition V). Tolerance 0.001
    (DESIGN.md prints three decimals)."""
    assert vc_kt_to_mach(403.0, 6096.0) == pytest.approx(0.859, abs=0.001)


@settings(max_examples=200, deadline=None)
@given(mach=st.floats(0.05, 0.99), alt_m=st.floats(0.0, 20000.0))
def test_cas_round_trip_and_sea_level_identity(mach, alt_m):
    """vc_kt_to_mach inverts mach_to_vc_kt within 1e-10, CAS falls with altitude at fixed Mach, and at sea
    level CAS is M a0 within 1e-9 kt (the definition of calibrated airspeed)."""
    vc = mach_to_vc_kt(mach, alt_m)
    assert vc_kt_to_mach(vc, alt_m) == pytest.approx(mach, abs=1e-10)
    assert mach_to_vc_kt(mach, alt_m + 100.0) < vc
    a0_m_s = math.sqrt(1.4 * 287.05287 * 288.15)
    assert mach_to_vc_kt(mach, 0.0) == pytest.approx(mach * a0_m_s / _KT, abs=1e-9)


@pytest.fixture(scope="module")
def atmosphere_session(trimmed):
    session, _ = trimmed("737", altitude_ft=20000.0, mach=0.735, fcs="on")
    return session


def _jsbsim_vc_kt(session, alt_m: float, mach: float) -> float:
    session.set_property("ic/h-sl-ft", alt_m / _FT)
    session.set_property("ic/mach", mach)
    return session.get_property("ic/vc-kts")


def _jsbsim_mach(session, alt_m: float, vc_kt: float) -> float:
    session.set_property("ic/h-sl-ft", alt_m / _FT)
    session.set_property("ic/vc-kts", vc_kt)
    return session.get_property("ic/mach")


def test_cas_against_jsbsim_atmosphere_at_table_vi_altitudes(reference_dir, atmosphere_session):
    """mach_to_vc_kt and vc_kt_to_mach against JSBSim's standard atmosphere at Table VI's points: within
    0.005 kt and 1e-5 Mach at geopotential altitude, 0.35 kt and 1e-3 Mach at the geometric altitude the
    trim uses."""
    # JSBSim's ic/h-sl-ft is geometric, jsblin's ISA geopotential (r0 h / (r0 + h), 16 m lower at 10 058
    # m): converted they differ by constant rounding only; unconverted the 16 m give 0.31 kt at
    # condition VIII.
    s = atmosphere_session
    for row in _table_vi(reference_dir):
        alt_m, mach, vc = float(row["altitude_m"]), float(row["mach"]), float(row["vc_kt"])
        h_gp = _R_EARTH_M * alt_m / (_R_EARTH_M + alt_m)
        vc_jsb = _jsbsim_vc_kt(s, alt_m, mach)
        mach_jsb = _jsbsim_mach(s, alt_m, vc)
        assert mach_to_vc_kt(mach, h_gp) == pytest.approx(vc_jsb, abs=0.005), row["condition"]
        assert vc_kt_to_mach(vc, h_gp) == pytest.approx(mach_jsb, abs=1e-5), row["condition"]
        assert mach_to_vc_kt(mach, alt_m) == pytest.approx(vc_jsb, abs=0.35), row["condition"]
        assert vc_kt_to_mach(vc, alt_m) == pytest.approx(mach_jsb, abs=1e-3), row["condition"]


def test_conditions_command_lists_table_vi(reference_dir, run_cli):
    """`jsblin conditions 737` prints one row per TM-78710 Table VI condition holding the reference CSV's
    weight, c.g. range, altitude, Mach and airspeed as exact strings."""
    status, out, _ = run_cli(["conditions", "737"])
    assert status == 0
    lines = out.splitlines()
    for row in _table_vi(reference_dir):
        hits = [ln for ln in lines if ln.split()[:1] == [row["condition"]]]
        assert len(hits) == 1, row["condition"]
        cells = hits[0].split()
        for value in (row["weight_kg"], row["cg_forward_mac"], row["cg_aft_mac"], row["altitude_m"],
                      f"{float(row['mach']):.3f}", row["vc_kt"]):
            assert value in cells, (row["condition"], value, hits[0])
