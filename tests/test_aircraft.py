"""The socket-free runtime copy, its cache key, concurrent builds, and broken aircraft TOMLs.

Sources: issue 2 ("a runtime copy, never the installed file"), DESIGN.md (the stock
737.xml ends with ``<input port="5137"/>`` and a second socket on 5139), and the stock
737.xml itself (AERORP and chord, for the MAC leading edge).
"""

from __future__ import annotations

import multiprocessing
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from jsblin.aircraft import (
    build_runtime,
    known_aircraft,
    load_config,
    named_condition,
    parse_config_file,
    resolve_config,
)
from jsblin.conditions import explicit_condition
from jsblin.errors import AircraftFileError, UnknownNameError


def _xml(runtime) -> ET.Element:
    return ET.parse(Path(runtime.root) / "aircraft" / runtime.model / f"{runtime.model}.xml").getroot()


def test_runtime_copy_has_no_top_level_input_or_output():
    """The stock 737.xml's two top-level <input> sockets (5137, 5139, read from the wheel's file) are gone
    from the runtime copy, with no <output>, the removal recorded and every FCS <input> kept (exact
    counts; DESIGN.md)."""
    config, root = resolve_config("737")
    stock = ET.parse(root / "aircraft" / "737" / "737.xml").getroot()
    assert sorted(e.get("port") for e in stock.findall("input")) == ["5137", "5139"]
    for fcs in ("on", "off"):
        rt = build_runtime(config, root, named_condition(config, "V"), fcs)
        top = _xml(rt)
        assert top.findall("input") == [] and top.findall("output") == []
        assert any('port="5137"' in r for r in rt.patch["removed"])
        # Only the top-level sockets went: the FCS components keep their <input>s.
        assert len(list(top.iter("input"))) == len(list(stock.iter("input"))) - 2 - (fcs == "off")


def test_mac_leading_edge_follows_from_the_model_files_aerorp_and_chord():
    """aircraft.toml's MAC leading edge is the stock 737.xml's AERORP - 0.25 chord (Aeromatic's AERORP is
    at 25 % MAC) within 0.01 in, and its chord the file's within 1e-9 ft."""
    config, root = resolve_config("737")
    stock = ET.parse(root / "aircraft" / "737" / "737.xml").getroot()
    aerorp_x_in = float(stock.find("metrics/location[@name='AERORP']/x").text)
    chord_ft = float(stock.find("metrics/chord").text)
    assert config.mac_chord_ft == pytest.approx(chord_ft, abs=1e-9)
    assert config.mac_leading_edge_x_in == pytest.approx(aerorp_x_in - 0.25 * chord_ft * 12.0, abs=0.01)


def test_cache_key_changes_with_condition_cg_and_fcs_and_is_reused():
    """Distinct mass properties or FCS give distinct runtime copies and the same request the same
    directory, exactly (the content-keyed cache of issue 2)."""
    config, root = resolve_config("737")
    stock = explicit_condition("737", altitude_ft=20000, mach=0.7, vc_kt=None, gamma_deg=None)
    asks = {
        "V fwd off": (named_condition(config, "V"), "off"),
        "V aft off": (named_condition(config, "V", cg="aft"), "off"),
        "V fwd on": (named_condition(config, "V"), "on"),
        "IX fwd off": (named_condition(config, "IX"), "off"),
        "stock on": (stock, "on"),
        "stock off": (stock, "off"),
    }
    roots = {k: build_runtime(config, root, c, fcs).root for k, (c, fcs) in asks.items()}
    assert len(set(roots.values())) == len(roots)
    again = build_runtime(config, root, named_condition(config, "V", cg="aft"), "off").root
    assert again == roots["V aft off"]
    # Conditions V and VI share weight, c.g. and inertias: the altitude is not in the
    # model file, so they share the copy.
    assert build_runtime(config, root, named_condition(config, "VI"), "off").root == roots["V fwd off"]


def _build_in_child(args):
    cache, barrier = args
    import os

    os.environ["JSBLIN_CACHE"] = cache
    import jsblin.runtime_cache as runtime_cache

    built = []
    mkdtemp = runtime_cache.tempfile.mkdtemp

    def racing_mkdtemp(*a, **k):
        # Both processes hold a temporary copy before either renames it into place, so every
        # attempt is a real race whatever the machine's load.
        path = mkdtemp(*a, **k)
        built.append(1)
        barrier.wait(timeout=60)
        return path

    runtime_cache.tempfile.mkdtemp = racing_mkdtemp
    config, root = resolve_config("737")
    cond = named_condition(config, "III", cg="0.2")
    rt = build_runtime(config, root, cond, "off")
    top = _xml(rt)  # a whole, parseable copy
    return str(rt.root), top.find("mass_balance/emptywt").text.strip(), len(built)


def test_two_processes_building_the_same_copy_at_once(tmp_path):
    """Two processes that both build the same copy on an empty cache and rename it into place at once
    (held together at the rename, 3 fresh caches) get the same whole copy and leave exactly one
    directory: the content-keyed cache of issue 2, checked exactly."""
    ctx = multiprocessing.get_context("fork")
    both_built = 0
    for attempt in range(3):
        cache = tmp_path / f"cache{attempt}"
        with ctx.Manager() as manager:
            barrier = manager.Barrier(2)
            with ctx.Pool(2) as pool:
                results = pool.map(_build_in_child, [(str(cache), barrier)] * 2)
        assert results[0][:2] == results[1][:2]
        entries = sorted(p.name for p in (cache / "runtime").iterdir())
        assert entries == [Path(results[0][0]).name], entries
        assert (Path(results[0][0]) / "jsblin-runtime.json").is_file()
        both_built += results[0][2] + results[1][2] == 2
    assert both_built == 3  # every attempt was a real race


_GOOD_HEAD = 'name = "bad"\njsbsim_model = "737"\n'
_GOOD_CONTROL = ('[[controls]]\nname = "elevator"\nproperty = "fcs/elevator-cmd-norm"\nunit = "norm"\n'
                 'per_property = 1.0\nmin = -1.0\nmax = 1.0\n')


def test_broken_toml_names_file_and_line(tmp_path):
    """A TOML syntax error on line 3 is a one-line AircraftFileError naming the file and "line 3"
    (errors.py's rule, exact text)."""
    path = tmp_path / "aircraft.toml"
    path.write_text(_GOOD_HEAD + "this line is broken\n" + _GOOD_CONTROL, encoding="utf-8")
    with pytest.raises(AircraftFileError) as err:
        parse_config_file(path)
    text = str(err.value)
    assert str(path) in text and "line 3" in text, text
    assert "\n" not in text


@pytest.mark.parametrize("body, says", [
    ('name = "bad"\n' + _GOOD_CONTROL, "jsbsim_model"),
    (_GOOD_HEAD + _GOOD_CONTROL.replace("max = 1.0", "max = -2.0"), "max must exceed min"),
    (_GOOD_HEAD + _GOOD_CONTROL + '[[conditions]]\nid = "I"\nweight_kg = "heavy"\n', "weight_kg"),
    (_GOOD_HEAD, "no [[controls]]"),
])
def test_invalid_toml_content_names_file_and_what(tmp_path, body, says):
    """Valid TOML lacking what aircraft.toml needs is an AircraftFileError naming the file and the key
    (errors.py's rule, exact words)."""
    path = tmp_path / "aircraft.toml"
    path.write_text(body, encoding="utf-8")
    with pytest.raises(AircraftFileError) as err:
        parse_config_file(path)
    assert str(path) in str(err.value) and says in str(err.value), str(err.value)


def test_aircraft_path_env_adds_folders_searched_first(tmp_path, monkeypatch):
    """$JSBLIN_AIRCRAFT_PATH adds folders searched before jsblin's own; a missing folder is an error naming
    the variable and unknown names list the known (README, exact names)."""
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "aircraft.toml").write_text(_GOOD_HEAD.replace('"bad"', '"mine"') + _GOOD_CONTROL,
                                                      encoding="utf-8")
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(tmp_path))
    assert {"737", "mine"} <= set(known_aircraft())
    assert load_config("mine").source == str(tmp_path / "mine" / "aircraft.toml")
    assert load_config("737").conditions  # the shipped one is still found
    with pytest.raises(UnknownNameError, match="737, mine"):
        load_config("nosuch")
    monkeypatch.setenv("JSBLIN_AIRCRAFT_PATH", str(tmp_path / "missing"))
    with pytest.raises(Exception, match="JSBLIN_AIRCRAFT_PATH"):
        known_aircraft()
