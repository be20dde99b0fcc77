"""FlightGear's properties at load, and piston engines started in flight.

Sources: the JSBSim wheel's L17, dr1, f104, fokker100, fokker50 and Pterosaur (a function that
reads a property only FlightGear creates stops the model's first pass), FlightGear's
FGControls::init (wing_fold false, mixture 1, magnetos off until started) and FGJSBsim
(the pilot's /controls/engines/engine[i]/throttle copied into fcs/throttle-cmd-norm[i]);
FGPropulsion::InitRunning and FGPiston::doEngineStartup (an engine whose steady-state solve
takes its RPM below 80 % of idle stops). Independent checks: standalone JSBSim on the same
runtime copy, the same airframe without the FlightGear systems (jsblin-kinks), JSBSim's own
trim (FGTrim) at the same condition.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

from jsblin.errors import ModelLoadError
from jsblin.flightgear import FLIGHTGEAR_PROPERTIES, properties_read
from jsblin.trim import trim


def _session(root, name, **cond):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, r = resolve_config(name, root)
    return Session(config, r, explicit_condition(config.name, gamma_deg=None, mach=None, **cond), "on")


_FG_READ = ("/gear/gear/wow", "/sim/model/pushback/position-norm", "/controls/flight/wing-fold")


def test_the_table_names_each_property_once_with_a_reason():
    """Every entry of the table has a unique name, a finite value and a reason."""
    names = [p.name for p in FLIGHTGEAR_PROPERTIES]
    assert len(names) == len(set(names))
    assert all(math.isfinite(p.value) and len(p.why) > 20 for p in FLIGHTGEAR_PROPERTIES)


def test_standalone_jsbsim_stops_on_the_properties_jsblin_provides(test_root, plain_fdm):
    """jsblin-flightgear in plain JSBSim: the first pass raises on a property the table
    provides; jsblin's session creates exactly the three the model reads and does not
    declare (the pilot throttle is the throttle control's, not the table's)."""
    s = _session(test_root, "jsblin-flightgear", altitude_ft=10000.0, vc_kt=250.0)
    fdm = plain_fdm(s.runtime)
    with pytest.raises(Exception, match="does not exist"):
        fdm.run_ic()
    assert tuple(p.name for p in s.flightgear_properties) == _FG_READ
    assert [p.value for p in s.flightgear_properties] == [0.0, 0.0, 0.0]
    throttle = s.controls[s.throttle_index]
    assert "/controls/engines/engine[0]/throttle" in throttle.properties


def test_flightgear_properties_at_their_defaults_leave_the_flight_alone(test_root):
    """At FlightGear's starting values the FlightGear systems change nothing: the trim of
    jsblin-flightgear is jsblin-kinks's (same airframe without them), its throttle reaching the
    engine through the pilot's throttle (alpha, throttle and elevator within 1e-9)."""
    fg = trim(_session(test_root, "jsblin-flightgear", altitude_ft=10000.0, vc_kt=250.0), strict=True)
    plain = trim(_session(test_root, "jsblin-kinks", altitude_ft=10000.0, vc_kt=250.0), strict=True)
    assert fg.how == plain.how == "level"
    assert fg.alpha_deg == pytest.approx(plain.alpha_deg, abs=1e-9)
    np.testing.assert_allclose(fg.u, plain.u, rtol=0, atol=1e-9)
    assert 0.3 < fg.u[0] < 0.9  # the throttle moved the engine (jsblin-kinks: 0.60)


def test_trim_names_the_provided_properties_on_one_stderr_line(test_root, run_cli):
    """The CLI says, in one line on stderr, which FlightGear properties it provided and at what."""
    status, out, err = run_cli(["trim", "jsblin-flightgear", "--root", str(test_root), "--altitude-ft", "10000",
                                "--vc-kts", "250"])
    assert status == 0 and "trim: level" in out
    lines = [ln for ln in err.splitlines() if "FlightGear" in ln]
    assert len(lines) == 1
    assert all(f"{name} = 0" in lines[0] for name in _FG_READ)


def test_a_property_not_in_the_table_is_a_one_line_error(test_root, tmp_path, run_cli):
    """A property neither JSBSim, the model nor the table provides still stops the load with one
    line naming it and its file and line, not a traceback."""
    root = tmp_path / "root"
    (root / "aircraft" / "jsblin-unknown").mkdir(parents=True)
    for sub in ("engine", "systems"):
        (root / sub).symlink_to(test_root / sub)
    text = (test_root / "aircraft" / "jsblin-flightgear" / "jsblin-flightgear.xml").read_text()
    text = text.replace("/controls/flight/wing-fold eq 1", "/controls/flight/jsblin-unknown eq 1")
    text = text.replace('name="jsblin-flightgear"', 'name="jsblin-unknown"', 1)
    (root / "aircraft" / "jsblin-unknown" / "jsblin-unknown.xml").write_text(text)
    status, out, err = run_cli(["trim", "jsblin-unknown", "--root", str(root), "--altitude-ft", "10000",
                                "--vc-kts", "250"])
    assert status == 1 and out == "" and "Traceback" not in err
    line = [ln for ln in err.splitlines() if "error" in ln]
    assert len(line) == 1
    assert "/controls/flight/jsblin-unknown does not exist" in line[0]
    assert "jsblin-unknown.xml, line " in line[0] and "flightgear.py" in line[0]


@pytest.mark.parametrize("name, read", [
    ("L17", ("fcs/flaps-pos-deg",)),
    ("dr1", ("/gear/gear/wow", "/sim/model/pushback/position-norm", "/sim/model/pushback/kp",
             "/sim/model/pushback/ki", "/sim/model/pushback/kd")),
    ("f104", ("systems/radar/range",)),
    ("fokker100", ("/gear/gear/wow", "/sim/model/pushback/position-norm", "/sim/model/pushback/kp",
                   "/sim/model/pushback/ki", "/sim/model/pushback/kd")),
    ("fokker50", ()),
    ("Pterosaur", ("/controls/flight/wing-fold",)),
])
def test_the_wheels_flightgear_models_load(name, read):
    """The wheel's models that read FlightGear's properties load and pass their first pass (their
    missing properties found by standalone JSBSim, one by one: tests/data/jsbsim/README.md);
    the fokker50's two pilot throttles are its throttle control's."""
    s = _session(None, name, altitude_ft=5000.0, vc_kt=150.0)
    assert tuple(p.name for p in s.flightgear_properties) == read
    if name == "fokker50":
        props = s.controls[s.throttle_index].properties
        assert {"/controls/engines/engine[0]/throttle", "/controls/engines/engine[1]/throttle"} <= set(props)


def test_properties_read_skips_what_the_model_does_not_name(tmp_path):
    """A model folder that names none of the table's properties reads none; one that names a
    longer property with a table name as its prefix does not read that entry."""
    (tmp_path / "m.xml").write_text("<x><property>/gear/gear/wow-extra</property> fcs/flap-pos-deg</x>")
    assert properties_read(tmp_path) == ()
    shutil.copy(tmp_path / "m.xml", tmp_path / "n.xml")
    (tmp_path / "n.xml").write_text("<x> /gear/gear/wow == 1 </x>")
    assert tuple(p.name for p in properties_read(tmp_path)) == ("/gear/gear/wow",)


def test_piston_engine_starts_in_flight_and_trims(test_root):
    """jsblin-piston (the c182's engine and constant-speed propeller) at 5000 ft, 100 kt: the
    engine runs after loading, the level trim converges, and JSBSim flying that trim for 5 s
    (its governor and RPM free) keeps the engine running and the flight steady (u within
    0.05 m/s, theta within 1e-3 rad: a stalled engine would lose ~0.6 m/s^2 of thrust)."""
    s = _session(test_root, "jsblin-piston", altitude_ft=5000.0, vc_kt=100.0)
    assert s.get_property("propulsion/engine[0]/set-running") == 1.0
    tp = trim(s, strict=True)
    assert tp.how == "level" and tp.converged
    out = s.simulate(tp.x, np.tile(tp.u, (601, 1)))
    assert s.get_property("propulsion/engine[0]/set-running") == 1.0
    assert abs(out[-1, 0] - tp.x[0]) < 0.05
    assert abs(out[-1, 3] - tp.x[3]) < 1e-3


@pytest.mark.parametrize("name", ["c182", "c310"])
def test_wheel_pistons_that_stalled_at_load_now_trim(name):
    """The wheel's c182 and c310 (constant-speed propellers; JSBSim's own trim trims them) trim
    level at 5000 ft, 100 kt with every engine running, where the engines gave no thrust."""
    s = _session(None, name, altitude_ft=5000.0, vc_kt=100.0)
    tp = trim(s, strict=True)
    assert tp.how == "level"
    assert all(s.get_property(f"propulsion/engine[{i}]/set-running") == 1.0 for i in range(s.n_engines))
    assert all(t > 100.0 for t in s.engine_thrusts_n())
