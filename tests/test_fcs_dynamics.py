"""The FCS's dynamic elements at their steady state in f(x, u) (issue 14 item 3), on the test
aircraft jsblin-fcs737 (the JSBSim 737 with a 0.5 rad/s washout before its yaw damper, an
FGActuator lag of 12 rad/s on the elevator and the aileron and a 12 rad/s lag filter on the
rudder, tests/data/jsbsim/README.md)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from jsblin.aircraft import build_runtime, resolve_config
from jsblin.conditions import explicit_condition
from jsblin.fcs_dynamics import evaluation_coefficients, residualize_fcs
from jsblin.linearize import linearize
from jsblin.session import Session
from jsblin.trim import trim


def _condition(name):
    return explicit_condition(name, altitude_ft=20000.0, mach=0.7, vc_kt=None, gamma_deg=None)


@pytest.fixture(scope="module")
def fcs737(test_root):
    config, root = resolve_config("jsblin-fcs737", test_root)
    session = Session(config, root, _condition(config.name), "on")
    return session, trim(session)


def _tustin(form, c, dt):
    """FGFilter::CalculateDynamicFilters' coefficients (FGFilter.cpp), written out again here."""
    if form == "lead_lag":
        c1, c2, c3, c4 = c
        d = 2 * c3 + dt * c4
        return [(2 * c1 + dt * c2) / d, (dt * c2 - 2 * c1) / d, (2 * c3 - dt * c4) / d]
    c1, c2, c3, c4, c5, c6 = c
    d = 4 * c4 + 2 * c5 * dt + c6 * dt * dt
    return [(4 * c1 + 2 * c2 * dt + c3 * dt * dt) / d, (2 * c3 * dt * dt - 8 * c1) / d,
            (4 * c1 - 2 * c2 * dt + c3 * dt * dt) / d, (2 * c6 * dt * dt - 8 * c4) / d,
            (4 * c4 - 2 * c5 * dt + c6 * dt * dt) / d]


@pytest.mark.parametrize("form,gain", [("lead_lag", 1.0), ("lead_lag", 0.0), ("lead_lag", -2.5),
                                       ("second_order", 0.7)])
def test_evaluation_coefficients_are_deadbeat_at_the_dc_gain(form, gain):
    """The evaluation coefficients put FGFilter's Tustin recursion at output = K input in one pass:
    ca = K and every other coefficient 0, by FGFilter's formulas (recomputed in the test), at a
    step of 1/120 s times a channel rate of 2 (within 1e-12)."""
    from jsblin.fcs_dynamics import DynamicElement

    e = DynamicElement("f", "lead_lag", "fcs/f", True, "", gain=gain, form=form, channel_rate=2)
    coefficients = _tustin(form, evaluation_coefficients(e, 1.0 / 120.0), 2.0 / 120.0)
    assert coefficients[0] == pytest.approx(gain, abs=1e-12)
    assert np.max(np.abs(coefficients[1:])) <= 1e-12


def test_the_rewrite_keeps_each_filters_tustin_coefficients():
    """A lag c1/(s + c1) and a washout s/(s + c1) rewritten as lead-lags keep FGFilter's own
    coefficients (FGFilter.cpp: lag ca = dt c1/(2 + dt c1), cb = (2 - dt c1)/(2 + dt c1); washout
    ca = 2/(2 + dt c1)), so JSBSim flies them as before (within 1e-15); an integrator, a lead-lag
    with c4 = 0 and a lag with a scheduled coefficient are listed, not residualized."""
    top = ET.fromstring("""<fdm_config><flight_control><channel name="c">
      <lag_filter name="L"><input>a/b</input><c1>12</c1></lag_filter>
      <washout_filter name="W"><input>a/b</input><c1>0.5</c1></washout_filter>
      <lead_lag_filter name="I"><input>a/b</input><c1>0</c1><c2>1</c2><c3>1</c3><c4>0</c4></lead_lag_filter>
      <lag_filter name="S"><input>a/b</input><c1>aero/qbar-psf</c1></lag_filter>
      <integrator name="N"><input>a/b</input><c1>1</c1></integrator>
    </channel></flight_control></fdm_config>""")
    from pathlib import Path

    records = {e.name: e for e in residualize_fcs(top, Path("/nonexistent/x.xml"), Path("/nonexistent"))}
    dt, c1 = 1.0 / 120.0, 12.0
    lag = _tustin("lead_lag", [v for _, v in records["L"].coefficients], dt)
    assert lag == pytest.approx([dt * c1 / (2 + dt * c1), dt * c1 / (2 + dt * c1), (2 - dt * c1) / (2 + dt * c1)],
                                abs=1e-15)
    wash = _tustin("lead_lag", [v for _, v in records["W"].coefficients], dt)
    c1 = 0.5
    assert wash == pytest.approx([2 / (2 + dt * c1), -2 / (2 + dt * c1), (2 - dt * c1) / (2 + dt * c1)], abs=1e-15)
    assert (records["L"].gain, records["W"].gain) == (1.0, 0.0)
    assert [n for n, e in records.items() if not e.residualized] == ["I", "S", "N"]
    # Each rewritten filter reads its coefficients from the declared properties.
    declared = {p.text: float(p.get("value")) for p in top.find("flight_control").findall("property")}
    assert declared == dict(records["L"].coefficients + records["W"].coefficients)


def test_residualized_model_is_the_737_without_its_yaw_damper(fcs737):
    """At 20000 ft, Mach 0.7 the residualized 9-state model of jsblin-fcs737 (lags pass their input,
    the washout passes nothing, so the yaw damper acts on no steady yaw rate) is the model of the
    wheel's 737 with its yaw damper removed (jsblin's [fcs_off], stock mass), B in the same
    normalized commands: an independent model of the same airframe (A and B within 1e-9 of the
    largest entry of each column)."""
    session, tp = fcs737
    m1 = linearize(session, tp)
    config, root = resolve_config("737")
    bare = Session(config, root, _condition(config.name), "off")
    m2 = linearize(bare, trim(bare))
    assert m1.inputs == ("thrust", "elevator", "aileron", "rudder")
    per = np.array([1.0] + [c.per_property for c in bare.controls[1:4]])
    b2 = m2.B[:, :4] * per
    assert np.all(np.max(np.abs(m1.A - m2.A), axis=0) <= 1e-9 * np.max(np.abs(m2.A), axis=0) + 1e-15)
    assert np.all(np.max(np.abs(m1.B - b2), axis=0) <= 1e-9 * np.max(np.abs(b2), axis=0) + 1e-15)
    names = {e.name: e for e in session.fcs_elements}
    assert names["Yaw Damper Washout"].steady_state == "passes nothing"
    assert names["Rudder Actuator"].kind == "lag" and names["Rudder Actuator"].residualized


def test_an_evaluation_does_not_remember_the_one_before(fcs737):
    """With the filters deadbeat, f at the trim after an evaluation with the rudder and the yaw rate
    moved is f at the trim (within 1e-12 m/s^2, rad/s^2: the 737's own memory is 1e-14); with the
    model's own coefficients (the filters stepping once per zero-dt pass, as before the rewrite)
    the same sequence leaves 0.023 in the accelerations."""
    session, tp = fcs737
    before = session.xdot(tp.x, tp.u)
    u = tp.u.copy()
    u[session.control_index("rudder")] += 0.1
    x = tp.x.copy()
    x[6] += 0.01
    session.xdot(x, u)
    assert np.max(np.abs(session.xdot(tp.x, tp.u) - before)) <= 1e-12


def test_the_runtime_copy_flies_as_the_model_file(test_root, plain_fdm):
    """JSBSim flies the runtime copy, its filters rewritten and their coefficients set to the model's,
    as it flies the test aircraft's own file: 5 s from 20000 ft, Mach 0.7 with a yaw rate and a rudder
    pulse, the rudder actuator, the washout and p, r agree to 1e-12 (the rewrite keeps FGFilter's
    coefficients; any difference in kind or order would show at 1e-3)."""
    config, root = resolve_config("jsblin-fcs737", test_root)
    runtime = build_runtime(config, root, _condition(config.name), "on")
    from jsblin.aircraft import RuntimeModel

    original = RuntimeModel(root, "jsblin-fcs737", {})

    def fly(rt, coefficients):
        fdm = plain_fdm(rt)
        for prop, value in coefficients:
            fdm[prop] = value
        for name, value in (("ic/h-sl-ft", 20000.0), ("ic/mach", 0.7), ("ic/r-rad_sec", 0.02)):
            fdm[name] = value
        fdm.run_ic()
        out = []
        for k in range(600):
            fdm["fcs/rudder-cmd-norm"] = 0.05 if 60 <= k < 180 else 0.0
            fdm.run()
            out.append([fdm[p] for p in ("fcs/rudder-actuator", "fcs/yaw-damper-washout", "velocities/r-rad_sec",
                                         "velocities/p-rad_sec")])
        return np.array(out)

    coefficients = [c for e in runtime.patch["fcs_dynamics"] for c in e["coefficients"]]
    assert len(coefficients) == 8  # the washout's and the rudder lag's four each
    a, b = fly(original, []), fly(runtime, coefficients)
    assert np.max(np.abs(a), axis=0).min() > 1e-3
    assert np.max(np.abs(a - b)) <= 1e-12


def test_cli_names_the_residualized_elements(run_cli, test_root, tmp_path):
    """trim-and-linearize on jsblin-fcs737 trims (it failed on r_dot before) and says which dynamic
    elements were put at their steady state, in the text and in linear_model.json."""
    import json

    status, out, err = run_cli(["trim-and-linearize", "jsblin-fcs737", "--root", test_root, "--altitude-ft", "20000",
                                "--mach", "0.7", "-o", tmp_path])
    assert status == 0, err
    text = out + err
    assert ("FCS dynamic elements at their steady state (residualized): Elevator Actuator (actuator: passes its "
            "input); Aileron Actuator (actuator: passes its input); Yaw Damper Washout (washout: passes nothing); "
            "Rudder Actuator (lag: passes its input)") in text
    doc = json.loads((tmp_path / "linear_model.json").read_text())
    assert [(e["name"], e["output"], e["gain"]) for e in doc["provenance"]["fcs_dynamics"]] == [
        ("Elevator Actuator", "fcs/elevator-actuator", 1.0), ("Aileron Actuator", "fcs/aileron-actuator", 1.0),
        ("Yaw Damper Washout", "fcs/yaw-damper-washout", 0.0), ("Rudder Actuator", "fcs/rudder-actuator", 1.0)]


def test_a_pids_integrator_and_pass_derivative_stop_in_evaluations():
    """FGPID integrates ki dt input and differentiates (input - last input) / dt on every zero-dt
    pass (FGPID.cpp): in evaluations ki is 0 and, without <pvdot>, kd too, kp as in flight; with a
    <pvdot> (a real rate property) kd stays. The gains become properties holding the model's
    values, <ki type=...> (the integration scheme) is kept, and a missing gain stays missing."""
    from pathlib import Path

    top = ET.fromstring("""<fdm_config><flight_control><channel name="c">
      <pid name="P"><input>a/b</input><kp>3</kp><ki type="trap">0.5</ki><kd>-0.1</kd></pid>
      <pid name="V"><input>a/b</input><kp>2</kp><kd>0.2</kd><pvdot>a/c</pvdot></pid>
    </channel></flight_control></fdm_config>""")
    records = {e.name: e for e in residualize_fcs(top, Path("/nonexistent/x.xml"), Path("/nonexistent"))}
    p, v = records["P"], records["V"]
    assert [val for _, val in p.coefficients] == [3.0, 0.5, -0.1]
    assert evaluation_coefficients(p, 1.0 / 120.0) == (3.0, 0.0, 0.0)
    assert evaluation_coefficients(v, 1.0 / 120.0) == (2.0, 0.2)
    pid = top.find("flight_control/channel/pid")
    assert pid.find("ki").get("type") == "trap" and pid.find("ki").text == p.coefficients[1][0]
    assert top.find("flight_control/channel/pid[@name='V']").find("ki") is None
    assert not p.residualized and "kept at its last output" in p.steady_state


def test_an_inlined_system_keeps_the_referring_elements_property_overrides():
    """FGModel::Upload reads a system file's <property> declarations, then the referring element's,
    which override them (the Short_S23's planing floats, Short_S23.xml): inlined, the file's body takes
    the override's value, keeps its own other declarations and gains the new ones."""
    from jsblin.fcs_dynamics import inline_system

    top = ET.fromstring('<fdm_config><a/><system file="s"><property value="2">p/x</property>'
                        '<property value="5">p/new</property></system><b/></fdm_config>')
    body = ET.fromstring('<system name="s"><property value="1">p/x</property><property value="3">p/y</property>'
                         '<channel name="c"/></system>')
    inline_system(top, 1, top[1], body)
    assert [e.tag for e in top] == ["a", "system", "b"] and top[1].get("name") == "s"
    assert {e.text: e.get("value") for e in top[1].findall("property")} == {"p/x": "2", "p/y": "3", "p/new": "5"}
    assert top[1].find("channel") is not None


def test_a_sideslip_trim_sees_the_rudder_through_its_lag(run_cli, test_root):
    """A steady 2-deg sideslip at 10000 ft, 250 kt needs rudder: with the rudder's lag filter stepping
    once per zero-dt pass the trim of jsblin-fcs737 failed (r_dot -0.0165 rad/s^2, measured before
    the residualization); residualized, its controls are the wheel's 737 without its yaw damper at
    the same point ([fcs_off], deflections in deg over 737.xml's 0.3 and 0.35 rad per command),
    within 1e-6 of each command."""
    import json

    status, out, err = run_cli(["trim", "jsblin-fcs737", "--root", test_root, "--altitude-ft", "10000",
                                "--vc-kts", "250", "--sideslip-deg", "2", "--json"])
    assert status == 0, err
    ours = json.loads(out)["trim"]["controls"]
    status, out, err = run_cli(["trim", "737", "--altitude-ft", "10000", "--vc-kts", "250", "--sideslip-deg", "2",
                                "--fcs", "off", "--json"])
    assert status == 0, err
    bare = json.loads(out)["trim"]["controls"]
    deg_per = {"elevator": math.degrees(0.3), "aileron": math.degrees(0.35), "rudder": math.degrees(0.35)}
    assert abs(ours["rudder"]) > 0.1
    for name, per in deg_per.items():
        assert ours[name] == pytest.approx(bare[name] / per, abs=1e-6)
    assert ours["throttle"] == pytest.approx(bare["throttle"], abs=1e-6)
