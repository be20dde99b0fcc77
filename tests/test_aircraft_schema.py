"""aircraft.toml validated whole when read: one line naming file, key and what is allowed, exit 2,
nothing built or cached.

Source: issue 16 item 4, every case it lists (negative Ixx accepted with a roll root of
+2.58 1/s; NaN/inf weight reaching JSBSim; ``mach = nan``; a missing ``izz_kg_m2``;
``chord_ft = "12.31"``; ``leading_edge_x_in = "x"``; ``detents_deg = ["zero", 1]``; negative
airspeed, duplicate ids, c.g. of 5.0 MAC, Mach 0, altitude -30 km), applied to a copy of the
shipped 737 aircraft.toml under ``$JSBLIN_AIRCRAFT_PATH``.
"""

from __future__ import annotations

import re

import pytest

from jsblin.aircraft import aircraft_file

_CASES = [
    # (what, old text, new text, key the message must name)
    ("negative Ixx", "ixx_kg_m2 = 508432.0", "ixx_kg_m2 = -508432.0", "ixx_kg_m2"),
    ("NaN weight", "weight_kg = 40816.3", "weight_kg = nan", "weight_kg"),
    ("inf weight", "weight_kg = 31746.0", "weight_kg = inf", "weight_kg"),
    ("NaN Mach", "mach = 0.900", "mach = nan", "mach"),
    ("Mach 0", "mach = 0.735", "mach = 0", "mach"),
    ("Mach 5", "mach = 0.735", "mach = 5.0", "mach"),
    ("missing Izz", "izz_kg_m2 = 1626981.0\n", "", "izz_kg_m2"),
    ("chord as a string", "chord_ft = 12.31", 'chord_ft = "12.31"', "chord_ft"),
    ("leading edge not a number", "leading_edge_x_in = 588.07", 'leading_edge_x_in = "x"', "leading_edge_x_in"),
    ("detents not numbers", "detents_deg = [0, 1, 2, 5, 10, 15, 25, 30, 40]", 'detents_deg = ["zero", 1]', "detents_deg"),
    ("negative airspeed", "vc_kt = 330", "vc_kt = -330", "vc_kt"),
    ("duplicate id", 'id = "VII"', 'id = "vi"', "id"),
    ("c.g. of 5 MAC", "cg_aft_mac = 0.33", "cg_aft_mac = 5.0", "cg_aft_mac"),
    ("altitude -30 km", "altitude_m = 6102", "altitude_m = -30000", "altitude_m"),
    ("altitude above the atmosphere", "altitude_m = 6102", "altitude_m = 1e6", "altitude_m"),
    ("unknown key", "flap_deg = 40\n", "flap_deg = 40\nflaps_deg = 40\n", "flaps_deg"),
    ("boolean as a number", "per_property = 1.0\nfcs_on_unit", "per_property = true\nfcs_on_unit", "per_property"),
    ("non-physical inertia", "izz_kg_m2 = 1626981.0", "izz_kg_m2 = 1726981.0", "izz_kg_m2"),
    ("cg forward aft of aft", "cg_forward_mac = 0.10\ncg_aft_mac = 0.33", "cg_forward_mac = 0.40\ncg_aft_mac = 0.33",
     "cg_forward_mac"),
]


@pytest.fixture
def mutated(tmp_path, monkeypatch):
    """``mutated(old, new) -> path``: a copy of the shipped 737 aircraft.toml with ``old`` replaced
    once by ``new``, found first through $JSBLIN_AIRCRAFT_PATH (so ``737`` means the copy)."""
    shipped = aircraft_file("737")
    text = shipped.read_text(encoding="utf-8")
    folder = tmp_path / "aircraft" / "737"
    folder.mkdir(parents=True)
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(tmp_path / "aircraft"))
    monkeypatch.setenv("JSBLIN_CACHE", str(tmp_path / "cache"))

    def make(old: str, new: str):
        assert old in text, old
        path = folder / "aircraft.toml"
        path.write_text(text.replace(old, new, 1), encoding="utf-8")
        return path

    return make


def test_shipped_737_file_is_valid(mutated, run_cli):
    """The unmutated copy passes: `jsblin conditions 737` exits 0 (the control for every case below)."""
    mutated("name", "name")
    status, out, err = run_cli(["conditions", "737"])
    assert status == 0 and err == "", err


@pytest.mark.parametrize("what, old, new, key", _CASES, ids=[c[0] for c in _CASES])
def test_bad_aircraft_file_is_one_line_naming_file_and_key(mutated, run_cli, tmp_path, what, old, new, key):
    """Each mutation of issue 16 item 4: `jsblin conditions` and `jsblin trim` exit 2 with one stderr line
    naming the file and the key, print nothing on stdout and build no runtime copy."""
    path = mutated(old, new)
    for argv in (["conditions", "737"], ["trim", "737", "--condition", "VI"]):
        status, out, err = run_cli(argv)
        assert status == 2, (argv, err)
        assert err.count("\n") == 1 and "Traceback" not in err, err
        assert str(path) in err and re.search(rf"\b{re.escape(key)}\b", err), err
        assert out == ""
    assert not (tmp_path / "cache" / "runtime").exists() or not any((tmp_path / "cache" / "runtime").iterdir())


_LATERAL_CASES = [
    ("negative Ixx", "ixx_slug_ft2 = 29950.0", "ixx_slug_ft2 = -29950.0", "ixx_slug_ft2"),
    ("zero span", "span_ft = 38.41", "span_ft = 0", "span_ft"),
    ("NaN mass", "mass_slug = 1215.0", "mass_slug = nan", "mass_slug"),
    ("derivative as a string", "Cnb = 0.0808", 'Cnb = "x"', "Cnb"),
    ("Ixz too large", "ixz_slug_ft2 = 5241.0", "ixz_slug_ft2 = 90000.0", "ixz_slug_ft2"),
]


@pytest.mark.parametrize("what, old, new, key", _LATERAL_CASES, ids=[c[0] for c in _LATERAL_CASES])
def test_bad_lateral_data_set_is_one_line_naming_file_and_key(tmp_path, monkeypatch, run_cli, what, old, new, key):
    """The twin-jet fighter's data set (AEDC-TR-75 sec. 5.4) mutated under $JSBLIN_AIRCRAFT_PATH: `jsblin
    root-locus` exits 2 with one line naming the user's file (not the shipped one) and the key."""
    text = aircraft_file("twinjet-fighter").read_text(encoding="utf-8")
    assert old in text, old
    folder = tmp_path / "twinjet-fighter"
    folder.mkdir()
    path = folder / "aircraft.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(tmp_path))
    status, out, err = run_cli(["root-locus", "twinjet-fighter", "--param", "Clb"])
    assert status == 2 and err.count("\n") == 1 and str(path) in err and key in err, err


def test_aircraft_file_that_is_not_text_is_one_line(tmp_path, monkeypatch, run_cli):
    """An aircraft.toml of binary bytes: `jsblin conditions` and `jsblin stability-map` (which scans every
    folder for data sets) exit 2 with one line naming the file, no UnicodeDecodeError traceback."""
    folder = tmp_path / "737"
    folder.mkdir()
    path = folder / "aircraft.toml"
    path.write_bytes(b"\xff\xfe" + bytes(range(256)))
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(tmp_path))
    for argv in (["conditions", "737"], ["stability-map", "737", "--condition", "VI", "--params", "Cnb,Clb"]):
        status, out, err = run_cli(argv)
        assert status == 2 and err.count("\n") == 1 and str(path) in err and "UTF-8" in err, err
