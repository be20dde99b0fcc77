"""``--fcs off`` for any aircraft (issue 14 item 1): the surface deflections the aerodynamics reads
become the inputs, in deg, and the FCS components that wrote them leave the runtime copy."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from jsblin.aircraft import generic_config, jsbsim_root, resolve_config
from jsblin.bare_airframe import find_surfaces
from jsblin.conditions import explicit_condition
from jsblin.linearize import linearize
from jsblin.session import Session
from jsblin.trim import trim

DEG = 180.0 / math.pi


def _surfaces(model):
    xml = jsbsim_root() / "aircraft" / model / f"{model}.xml"
    return {s.axis: s for s in find_surfaces(ET.parse(xml).getroot(), xml, jsbsim_root())}


def test_the_737s_surfaces_and_travel_are_read_from_its_files():
    """The 737's aerodynamics reads fcs/elevator-pos-rad, fcs/left-aileron-pos-rad and
    fcs/rudder-pos-rad; 737.xml's aerosurface_scales give them +-0.3, +-0.35 and +-0.35 rad
    (hand-read), in deg to 1e-12."""
    s = _surfaces("737")
    assert [(a, s[a].property, s[a].unit) for a in ("elevator", "aileron", "rudder")] == [
        ("elevator", "fcs/elevator-pos-rad", "deg"), ("aileron", "fcs/left-aileron-pos-rad", "deg"),
        ("rudder", "fcs/rudder-pos-rad", "deg")]
    for axis, rad in (("elevator", 0.3), ("aileron", 0.35), ("rudder", 0.35)):
        assert (s[axis].min, s[axis].max) == pytest.approx((-rad * DEG, rad * DEG), abs=1e-12)


def test_an_aerosurface_scales_gain_scales_its_travel():
    """The A320's elevator scale maps onto -25..35 and multiplies by 0.018 (A320.xml, hand-read;
    FGGain::Run applies the gain after the range): -0.45..0.63 rad, in deg to 1e-12."""
    e = _surfaces("A320")["elevator"]
    assert (e.min, e.max) == pytest.approx((-25 * 0.018 * DEG, 35 * 0.018 * DEG), abs=1e-12)


def test_any_737_bare_airframe_is_the_one_jsblins_folder_describes():
    """The 737 as a plain JSBSim model with --fcs off (its surface writers removed) and through
    jsblin's folder with [fcs_off] (only the yaw damper's input removed) are one airframe: at
    20000 ft, Mach 0.7 (stock mass) A agrees to 1e-9 of each column's largest entry and the surface
    columns of B, both per deg, too; the inputs are in deg."""
    cond = explicit_condition("737", altitude_ft=20000.0, mach=0.7, vc_kt=None, gamma_deg=None)
    root = jsbsim_root()
    generic = Session(generic_config("737", root), root, cond, "off")
    m1 = linearize(generic, trim(generic))
    config, root = resolve_config("737")
    folder = Session(config, root, cond, "off")
    m2 = linearize(folder, trim(folder))
    assert m1.inputs == ("thrust", "elevator", "aileron", "rudder")
    assert m1.input_units[1:] == ("deg", "deg", "deg")
    assert np.all(np.max(np.abs(m1.A - m2.A), axis=0) <= 1e-9 * np.max(np.abs(m2.A), axis=0) + 1e-15)
    b2 = m2.B[:, :4]
    assert np.all(np.max(np.abs(m1.B - b2), axis=0) <= 1e-9 * np.max(np.abs(b2), axis=0) + 1e-15)


def test_a_model_without_a_rudder_in_its_aerodynamics_is_refused_in_one_line(run_cli):
    """The paraglider's aerodynamics reads fcs/aileron-pos-norm and fcs/elevator-pos-norm and no
    rudder (paraglider.xml): --fcs off names the missing axis and what it reads, exit 2, one line,
    nothing on stdout."""
    status, out, err = run_cli(["trim", "paraglider", "--altitude-ft", "5000", "--vc-kts", "20", "--fcs", "off"])
    assert status == 2 and out == ""
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1 and "reads no rudder deflection" in lines[0] and "fcs/aileron-pos-norm" in lines[0]
    assert lines[0].endswith("use --fcs on")


def test_an_aerodynamics_file_is_read_for_the_surfaces():
    """The Short_S23's <aerodynamics> is Systems/datcom_aero.xml, which reads fcs/elevator-pos-rad,
    fcs/left-aileron-pos-rad and fcs/rudder-pos-rad (hand-read); its FCS writes them as outputs of
    aerosurface scales of +-0.3142 rad for the elevator (Short_S23.xml), in deg to 1e-12."""
    s = _surfaces("Short_S23")
    assert [s[a].property for a in ("elevator", "aileron", "rudder")] == [
        "fcs/elevator-pos-rad", "fcs/left-aileron-pos-rad", "fcs/rudder-pos-rad"]
    assert (s["elevator"].min, s["elevator"].max) == pytest.approx((-0.3142 * DEG, 0.3142 * DEG), abs=1e-12)


def test_the_f16s_bare_airframe_trims_with_its_own_deflections(run_cli, tmp_path):
    """The f16's aerodynamics reads fcs/aileron-pos-rad, a property only its FCS created (declared
    by the runtime copy): with --fcs off it trims at 10000 ft, 300 kt and its B has the elevator,
    aileron and rudder in deg, each surface moving its own motion only: the elevator pitches and
    moves no lateral state (below 1e-6 of its q_dot), aileron and rudder roll and yaw and do not
    pitch (below 1e-6 of their p_dot and r_dot), so no deflection went to another axis."""
    import json

    status, out, err = run_cli(["trim-and-linearize", "f16", "--altitude-ft", "10000", "--vc-kts", "300", "--fcs",
                                "off", "-o", tmp_path])
    assert status == 0, err
    doc = json.loads((tmp_path / "linear_model.json").read_text())
    assert doc["inputs"][1:] == ["elevator", "aileron", "rudder"]
    assert doc["input_units"][1:] == ["deg", "deg", "deg"]
    B = np.array(doc["B"])
    rows = {s: i for i, s in enumerate(doc["states"])}
    lon = [rows[s] for s in ("u", "w", "q")]
    lat = [rows[s] for s in ("v", "p", "r")]
    elevator, aileron, rudder = B[:, 1], B[:, 2], B[:, 3]
    assert abs(elevator[rows["q"]]) > 0 and np.max(np.abs(elevator[lat])) <= 1e-6 * abs(elevator[rows["q"]])
    for col in (aileron, rudder):
        scale = max(abs(col[rows["p"]]), abs(col[rows["r"]]))
        assert scale > 0 and np.max(np.abs(col[lon])) <= 1e-6 * scale


def test_a_deflection_without_a_unit_in_its_name_is_taken_in_rad_and_said_so():
    """The c172x's aerodynamics reads its aileron as fcs/effective-aileron-pos, half the difference of
    the two ailerons' fcs/*-aileron-pos-rad (c172x.xml, hand-read): taken in rad (180/pi deg per
    unit, to 1e-12), the note says so, and no travel is in the gain that writes it (+-30 deg)."""
    a = _surfaces("c172x")["aileron"]
    assert a.property == "fcs/effective-aileron-pos"
    assert a.per_property == pytest.approx(DEG, abs=1e-12)
    assert "taken in rad" in a.note and (a.min, a.max) == (-30.0, 30.0)


def test_a_bare_airframe_follows_jsbsims_bare_airframe_flight():
    """The global5000's bare airframe (--fcs off: its surface deflections in deg) at 5000 ft, 215 kt:
    validate's doublets on the elevator, aileron and rudder, flown in JSBSim from the trim with the
    same runtime copy, and the linear model agree within validate's 2 % normalized RMS on every
    judged state, and pass (measured 0.51 % on theta, the worst)."""
    from jsblin.validate import validate, validation_session

    root = jsbsim_root()
    session = Session(generic_config("global5000", root), root,
                      explicit_condition("global5000", altitude_ft=5000.0, vc_kt=215.0, mach=None, gamma_deg=None),
                      "off")
    tp = trim(session)
    model = linearize(session, tp)
    session, tp, step = validation_session(session, tp, model, strict=True)
    result = validate(session, tp, model, step=step, axes=["elevator", "aileron", "rudder"])
    for a in result.axes:
        assert a.verdict == "pass" and a.worst_normalized_rms < 0.02, (a.plan.axis, a.worst_normalized_rms)


def test_both_normalized_ailerons_move_together():
    """The T38's aerodynamics reads fcs/left-aileron-pos-norm and fcs/right-aileron-pos-norm (T38.xml):
    the aileron input is the left one, the right one its negative (the rule is in the note), and the
    runtime copy's writers of both no longer write them: with the right one left to its FCS the
    aileron column would carry half the roll."""
    from jsblin.aircraft import build_runtime

    s = _surfaces("T38")
    assert s["aileron"].property == "fcs/left-aileron-pos-norm" and s["aileron"].unit == "norm"
    assert "fcs/right-aileron-pos-norm is set to its negative" in s["aileron"].note
    root = jsbsim_root()
    condition = explicit_condition("T38", altitude_ft=5000.0, vc_kt=200.0, mach=None, gamma_deg=None)
    runtime = build_runtime(generic_config("T38", root), root, condition, "off")
    assert "added fcs/right-aileron-pos-norm = -fcs/left-aileron-pos-norm" in runtime.patch["fcs_off"]
    assert "Right Aileron Control: no longer writes fcs/right-aileron-pos-norm" in runtime.patch["fcs_off"]
