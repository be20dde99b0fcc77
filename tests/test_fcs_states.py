"""``--with fcs`` (issue 14 item 2): the FCS's first-order dynamic elements as states, on the
test aircraft jsblin-fcs737 (the JSBSim 737 with a 0.5 rad/s washout before its yaw damper,
an FGActuator lag of 12 rad/s on the elevator and the aileron and a 12 rad/s lag filter on
the rudder: tests/data/jsbsim/aircraft/jsblin-fcs737/jsblin-fcs737.xml, whose coefficients
are the independent figures here)."""

from __future__ import annotations

import numpy as np
import pytest

from jsblin.aircraft import resolve_config
from jsblin.conditions import explicit_condition
from jsblin.linearize import linearize
from jsblin.modes import modes
from jsblin.session import Session
from jsblin.trim import trim
from jsblin.validate import validate, validation_session

FCS_STATES = ("fcs/elevator-actuator", "fcs/aileron-actuator", "fcs/yaw-damper-washout", "fcs/rudder-actuator")


def _condition(name):
    return explicit_condition(name, altitude_ft=20000.0, mach=0.7, vc_kt=None, gamma_deg=None)


@pytest.fixture(scope="module")
def both(test_root):
    """(plain session, its trim, its model), (--with fcs session, its trim, its model)."""
    config, root = resolve_config("jsblin-fcs737", test_root)
    out = []
    for with_states in ((), ("fcs",)):
        session = Session(config, root, _condition(config.name), "on", with_states=with_states)
        tp = trim(session)
        out.append((session, tp, linearize(session, tp)))
    return out


def test_the_states_are_named_after_the_elements(both):
    """The four first-order elements of the XML, named after their output property (an
    FGActuator lag after its actuator), follow the nine body states in the model's order."""
    _, _, model = both[1]
    assert tuple(model.states[9:]) == FCS_STATES


def test_fcs_rows_are_the_models_own_filters(both):
    """The FCS rows of A and B are the XML's filters (within 1e-6 absolute): the 12 rad/s lags
    give z_dot = -12 z + 12 command (norm), the washout s/(s + 0.5) with z = output - r gives
    z_dot = -0.5 z - 0.5 r; the open-loop actuator roots (elevator, aileron) are eigenvalues
    of A at -12 1/s within 1 %."""
    _, _, model = both[1]
    A, B = np.asarray(model.A), np.asarray(model.B)
    i = {s: k for k, s in enumerate(model.states)}
    j = {s: k for k, s in enumerate(model.inputs)}
    for state, control in (("fcs/elevator-actuator", "elevator"), ("fcs/aileron-actuator", "aileron")):
        assert A[i[state], i[state]] == pytest.approx(-12.0, abs=1e-6)
        assert B[i[state], j[control]] == pytest.approx(12.0, abs=1e-6)
        others = [k for k in range(A.shape[1]) if k != i[state]]
        assert np.max(np.abs(A[i[state], others])) <= 1e-6
    w = i["fcs/yaw-damper-washout"]
    assert A[w, w] == pytest.approx(-0.5, abs=1e-6)
    assert A[w, i["r"]] == pytest.approx(-0.5, abs=1e-6)
    assert A[i["fcs/rudder-actuator"], i["fcs/rudder-actuator"]] == pytest.approx(-12.0, abs=1e-6)
    lam = np.linalg.eigvals(A)
    near = sorted(lam, key=lambda x: abs(x + 12.0))[:2]
    assert all(abs(x + 12.0) <= 0.12 for x in near)


def test_the_body_block_is_the_plain_model_with_the_surfaces_behind_their_lags(both):
    """Independent of the FCS states' path (another runtime copy, the filters residualized):
    with the FCS states held, the body rows of A are the plain model's A (the washout passes
    nothing at its steady state, so the yaw damper acts only through the rudder's state), and
    the columns of the elevator and aileron actuators are the plain model's B columns
    (residualized, their lags pass the command). Within 1e-3 of each column's size."""
    (_, _, plain), (_, _, aug) = both
    A9, B9 = np.asarray(plain.A), np.asarray(plain.B)
    A, states = np.asarray(aug.A), list(aug.states)
    scale = np.maximum(np.max(np.abs(A9), axis=0), 1e-9)
    assert np.max(np.abs(A[:9, :9] - A9) / scale) <= 1e-3
    for state, control in (("fcs/elevator-actuator", "elevator"), ("fcs/aileron-actuator", "aileron"),
                           ("fcs/rudder-actuator", "rudder")):
        col = B9[:, list(plain.inputs).index(control)]
        assert np.max(np.abs(A[:9, states.index(state)] - col)) <= 1e-3 * np.max(np.abs(col))


def test_the_trim_is_the_same_with_and_without_the_states(both):
    """--with fcs trims at the filters' steady state: the body states and controls equal the
    plain trim's within 1e-9 (relative to 1), and the FCS states are the steady values
    z = (c2/c4 - c1/c3) input: the actuators at their commands, the washout at -r = 0."""
    (_, tp9, _), (s, tp, _) = both
    assert np.max(np.abs(np.asarray(tp.x)[:9] - np.asarray(tp9.x))) <= 1e-9
    assert np.max(np.abs(np.asarray(tp.u) - np.asarray(tp9.u))) <= 1e-9
    x = dict(zip(s.states, tp.x))
    assert x["fcs/yaw-damper-washout"] == pytest.approx(-x["r"], abs=1e-12)
    u = dict(zip([c.name for c in s.controls], tp.u))
    # the elevator lag's input is the pitch-trim sum: the command (norm) plus the 737's pitch trim 0
    assert x["fcs/elevator-actuator"] == pytest.approx(u["elevator"], abs=1e-9)


def test_the_flight_is_the_model_files(both):
    """Moving an FGActuator's lag into a lag filter and adding the summers leaves JSBSim's
    flight as it was: a 2-s elevator and rudder input flown by both sessions from their trims
    gives the same body states within 1e-9 of their excursion (FGActuator::Lag and FGFilter's
    lag share the Tustin coefficients)."""
    (s9, tp9, _), (s, tp, _) = both
    n = 240
    u = np.tile(np.asarray(tp9.u, dtype=float), (n, 1))
    for name, du in (("elevator", 0.03), ("rudder", 0.05)):
        u[60:120, s9.control_index(name)] += du
    x9 = s9.simulate(np.asarray(tp9.x), u)
    x = s.simulate(np.asarray(tp.x), u)
    excursion = np.maximum(np.ptp(x9, axis=0), 1e-12)
    assert np.max(np.abs(x[:, :9] - x9) / excursion) <= 1e-9


def test_the_mode_table_names_the_fcs_roots(both):
    """The FCS roots are named after their elements, apart from the aircraft's modes;
    the aircraft keeps its short period and Dutch roll (within 1 % of the plain model's
    short-period eigenvalue: no FCS loop on pitch)."""
    (_, _, plain), (_, _, aug) = both
    table, table9 = modes(aug), modes(plain)
    names = {m.name for m in table.modes}
    assert {"fcs_elevator-actuator", "fcs_aileron-actuator", "fcs_rudder-actuator"} <= names
    assert {"short_period", "dutch_roll", "phugoid"} <= names
    # The washout inside the yaw-damper loop: its root moved (-0.65 1/s) and is mostly roll, so
    # it is named after the washout as a mixed mode, and the aircraft keeps the plain model's
    # modes, root for root.
    washout = next(m for m in table.modes if m.name == "fcs_yaw-damper-washout")
    assert washout.mixed and len(washout.eigenvalues) == 1
    aircraft = [m.name for m in table.modes if not m.name.startswith("fcs_")]
    assert sorted(aircraft) == sorted(m.name for m in table9.modes)
    sp = next(m for m in table.modes if m.name == "short_period").eigenvalues[0]
    sp9 = next(m for m in table9.modes if m.name == "short_period").eigenvalues[0]
    assert abs(sp - sp9) <= 0.01 * abs(sp9)


def test_the_augmented_model_follows_jsbsim_within_two_percent(both):
    """issue 14's bound: after doublets on the elevator, aileron and rudder, the --with fcs
    model follows JSBSim's flight within 2 % normalized RMS on each axis's judged states
    (the plain 9-state model misses by 5.35 % on q, 5.47 % on p and 35.5 % on r)."""
    session, tp, model = both[1]
    session, tp, step = validation_session(session, tp, model)
    result = validate(session, tp, model, axes=("elevator", "aileron", "rudder"), step=step, diagnose=False)
    for axis in result.axes:
        assert axis.worst_normalized_rms <= 0.02, (axis.plan.axis, axis.worst_normalized_rms)


def test_a_second_order_filter_is_refused_in_one_line(run_cli, test_root):
    """A model whose washout is a second-order filter (s^2 / (s^2 + 2 s + 1), constant
    coefficients, so residualized) is refused by --with fcs in one line naming the element,
    with a non-zero exit (jsblin gives second-order filters no states yet)."""
    import shutil

    src = test_root / "aircraft" / "jsblin-fcs737"
    dst = test_root / "aircraft" / "jsblin-fcs737so"
    if not dst.exists():
        shutil.copytree(src, dst)
        (dst / "jsblin-fcs737.xml").rename(dst / "jsblin-fcs737so.xml")
        xml = dst / "jsblin-fcs737so.xml"
        text = xml.read_text()
        washout = ('<washout_filter name="Yaw Damper Washout">\n'
                   '                <input>velocities/r-aero-rad_sec</input>\n'
                   '                <c1>0.5</c1>\n'
                   '            </washout_filter>')
        assert washout in text
        xml.write_text(text.replace(washout, '<second_order_filter name="Yaw Damper Washout">'
                                    '<input>velocities/r-aero-rad_sec</input><c1>1</c1><c2>0</c2><c3>0</c3>'
                                    '<c4>1</c4><c5>2</c5><c6>1</c6></second_order_filter>'))
    status, out, err = run_cli(["trim-and-linearize", "jsblin-fcs737so", "--root", test_root, "--altitude-ft",
                                "20000", "--mach", "0.7", "--with", "fcs", "-q"])
    assert status != 0
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "second-order filter 'Yaw Damper Washout'" in lines[0]


def test_the_sub_models_carry_the_fcs_states_of_their_axis(both):
    """--split: the elevator's actuator joins the longitudinal block (driven by the elevator),
    the aileron's, the washout (of r) and the rudder's the lateral one; the blocks' roots
    together are the whole model's within 2 % each (the 737's axes barely couple at a wings-
    level trim; independent: numpy's eigenvalues of the whole A)."""
    from jsblin.submodels import lateral, longitudinal

    _, _, model = both[1]
    lon, lat = longitudinal(model), lateral(model)
    assert lon.states[-1:] == ("fcs/elevator-actuator",)
    assert lat.states[-3:] == ("fcs/aileron-actuator", "fcs/yaw-damper-washout", "fcs/rudder-actuator")
    blocks = np.concatenate([np.linalg.eigvals(lon.A), np.linalg.eigvals(lat.A)])
    whole = np.linalg.eigvals(np.asarray(model.A))
    assert len(blocks) == len(whole)
    for lam in whole:
        assert np.min(np.abs(blocks - lam)) <= 0.02 * max(abs(lam), 1e-2)
