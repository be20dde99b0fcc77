"""Altitude as a state (``--with altitude``): the registry, the step, the h row and column,
the height mode, and the 737's phugoid flown by JSBSim at TM-78710 condition VI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from jsblin.errors import UnknownNameError, UsageError
from jsblin.extra_states import EXTRA_STATES, parse_with, state_names, state_units
from jsblin.linear import BODY_STATES
from jsblin.modes import MODE_NAMES, analyze_modes, canonical_state
from jsblin.perturbation import altitude_step_m, appendix_b_state_steps, extra_state_steps
from jsblin.units import G0_M_S2

from _data import REFERENCE_DIR


# ------------------------------------------------------------------ the registry, pure

def test_parse_with_orders_and_rejects():
    """``--with`` takes a comma list of the registry's kinds; spaces and an empty list are fine,
    an unknown or repeated kind is a one-line error naming the allowed kinds (exact)."""
    assert parse_with("altitude") == ("altitude",)
    assert parse_with(" altitude ") == ("altitude",)
    assert parse_with("") == ()
    with pytest.raises(UnknownNameError, match="with_states takes kinds among: altitude"):
        parse_with("alt")
    with pytest.raises(UsageError, match="twice"):
        parse_with("altitude,altitude")


def test_state_names_put_h_after_psi():
    """State 10 is h [m], after Table II's nine (contract item 3), exact."""
    assert state_names(("altitude",)) == BODY_STATES + ("h",)
    assert state_units(("altitude",))[-1] == "m"
    assert state_names(()) == BODY_STATES


def test_every_kind_is_known_to_the_layers_that_need_it():
    """Each registered kind has a step rule, a mode name in the vocabulary, and a state name the
    mode namer accepts (exact; the session's side is checked by building sessions below)."""
    sx = appendix_b_state_steps(200.0, 5.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.0, 0.0)
    for kind, e in EXTRA_STATES.items():
        # A per-engine kind (engines) has one state per engine, named and stepped by the
        # session (tests/test_engine_states.py checks those).
        assert extra_state_steps((kind,), sx).shape == ((0,) if e.per_engine else (1,))
        assert e.mode in MODE_NAMES
        if not e.per_engine:
            assert canonical_state(e.name) == e.name
    assert "height" in MODE_NAMES


def test_altitude_step_is_the_energy_height_of_the_speed_step():
    """dh = V dV_T / g with Appendix B's dV_T = 0.01 V (perturbation.py): 55.03 m at the 737's
    condition VI speed (232.3 m/s), computed by hand; scaled by --step-scale; floored at 1 m
    (times the scale) at low speed. Tolerance 1e-12 relative."""
    assert altitude_step_m(232.3) == pytest.approx(0.01 * 232.3**2 / 9.80665, rel=1e-12)
    assert altitude_step_m(232.3) == pytest.approx(55.0270, rel=1e-5)
    assert altitude_step_m(232.3, scale=0.5) == pytest.approx(0.5 * 55.0270, rel=1e-5)
    assert altitude_step_m(20.0) == 1.0
    assert altitude_step_m(20.0, scale=2.0) == 2.0
    sx = appendix_b_state_steps(230.0, 10.0, 0.0, 0.04, 0.0, 0.0, 0.0, 0.0, 0.0, scale=2.0)
    assert extra_state_steps(("altitude",), sx)[0] == pytest.approx(sx.vt_m_s * sx.delta_vt_m_s / G0_M_S2, rel=1e-12)
    with pytest.raises(UsageError):
        altitude_step_m(232.3, scale=0.0)


# ---------------------------------------------------------------- the height mode, pure

def _isa_density_gradient_per_m(h_m: float) -> float:
    """(1/rho) drho/dh in the troposphere of the standard atmosphere, 1/m (independent of jsblin)."""
    t = 288.15 - 0.0065 * h_m
    return -(G0_M_S2 / (287.053 * t) - 0.0065 / t)


def _tcv_with_height(density_terms: bool) -> tuple[np.ndarray, list[str], float]:
    """Table II's A (TCV B-737 on approach) with h appended: the flat-Earth h_dot row at the trim
    attitude, and, if asked, the lift's change with density in w_dot."""
    tcv = json.loads((REFERENCE_DIR / "tcv_b737_approach.json").read_text())
    A9 = np.array(tcv["A"], dtype=float)
    trim = tcv["trim_states"]
    u0, w0, theta0 = trim["UB"], trim["WB"], trim["THETA"]
    A = np.zeros((10, 10))
    A[:9, :9] = A9
    # h_dot = u sin(theta) - w cos(theta) (wings level): its gradient at the trim.
    A[9, 0], A[9, 1], A[9, 3] = math.sin(theta0), -math.cos(theta0), u0 * math.cos(theta0) + w0 * math.sin(theta0)
    if density_terms:
        # Z = -m g cos(theta) at the trim scales with density: dw_dot/dh = -g cos(theta) rho'/rho.
        A[1, 9] = -G0_M_S2 * math.cos(theta0) * _isa_density_gradient_per_m(tcv["flight_condition"]["altitude_m"])
    return A, ["UB", "WB", "QB", "THETA", "VB", "PB", "RB", "PHI", "PSI", "h"], tcv["flight_condition"]["airspeed_m_s"]


def test_height_root_of_a_decoupled_h_is_zero_and_the_rest_is_table_iv():
    """With no density terms h is a pure integrator: the height mode is the root 0, and the other
    modes keep Table IV's names and roots (TM-78710, to 4 significant digits: 0.05 % here)."""
    A, states, v = _tcv_with_height(density_terms=False)
    table = analyze_modes(A, states, trim_speed_m_s=v)
    assert table.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading", "height")
    assert abs(table.get("height").eigenvalues[0]) < 1e-12
    assert table.get("height").confidence == 1.0
    assert table.get("phugoid").eigenvalues[0] == pytest.approx(complex(-0.01635, 0.1778), rel=5e-4)
    assert table.get("short_period").eigenvalues[0] == pytest.approx(complex(-0.6145, 1.110), rel=5e-4)


def test_height_mode_with_density_is_a_slow_real_root_beside_a_faster_phugoid():
    """With the lift's density gradient (standard atmosphere) the height root is real, negative and
    slower than the phugoid, and the phugoid's frequency rises, as the classical third-order
    approximation says (omega_p^2 gains g/H_rho-like terms; here it rises by at least 1 %)."""
    A0, states, v = _tcv_with_height(density_terms=False)
    A, _, _ = _tcv_with_height(density_terms=True)
    before = analyze_modes(A0, states, trim_speed_m_s=v)
    table = analyze_modes(A, states, trim_speed_m_s=v)
    assert table.names() == ("short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading", "height")
    height = table.get("height")
    lam = height.eigenvalues[0]
    assert lam.imag == 0.0 and lam.real < 0.0
    assert abs(lam) < 0.5 * table.get("phugoid").natural_frequency_rad_s
    assert height.confidence >= 0.9 and not height.mixed
    assert table.get("phugoid").natural_frequency_rad_s > 1.01 * before.get("phugoid").natural_frequency_rad_s


def test_modes_cli_reads_a_matrix_with_h(tmp_path, run_cli):
    """``jsblin modes --matrix`` takes a CSV whose header names h and names the height mode
    (the same matrix as above, the same names: exact)."""
    A, states, v = _tcv_with_height(density_terms=True)
    path = tmp_path / "a.csv"
    path.write_text(",".join(states) + "\n" + "\n".join(",".join(repr(float(x)) for x in row) for row in A) + "\n")
    status, out, err = run_cli(["modes", "--matrix", path, "--trim-speed-m-s", v, "--json"])
    assert status == 0, err
    names = [m["name"] for m in json.loads(out)["modes"]]
    assert names == ["short_period", "phugoid", "dutch_roll", "roll", "spiral", "heading", "height"]


# ------------------------------------------------------------ the 737 at condition VI, JSBSim

_DOUBLET = "elevator:doublet:0.1deg:2s"


def _vi(with_states):
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("737")
    session = Session(config, root, named_condition(config, "VI"), config.default_fcs, with_states=with_states)
    tp = trim(session)
    return session, tp, linearize(session, tp)


@pytest.fixture(scope="module")
def vi_altitude(jsblin_cache):
    """A fresh session of the 737 at condition VI with h, trimmed and linearized (5 points)."""
    return _vi(("altitude",))


@pytest.fixture(scope="module")
def vi_nine(jsblin_cache):
    """The same without h: a session of its own (the shared ``trimmed`` one must not be
    linearized or flown here: a zero-dt pass keeps a trace of the one before)."""
    return _vi(())


def test_h_leaves_the_nine_state_model_as_it_was(vi_altitude, vi_nine):
    """The first nine rows and columns of the 10-state model are the 9-state model's: A bit for
    bit (the same evaluations: h at the trim writes the altitude the 9-state session writes), B to
    round-off, 1e-12 of each column's largest entry (a zero-dt pass keeps a trace of the one
    before, and the h column's evaluations come before the controls'); the trim state gets
    h = Table VI's 6096 m."""
    _, tp9, m9 = vi_nine
    _, tp, m = vi_altitude
    assert m.states == BODY_STATES + ("h",) and m.state_units[-1] == "m"
    assert np.array_equal(m.A[:9, :9], m9.A)
    assert np.all(np.abs(m.B[:9] - m9.B) <= 1e-12 * np.max(np.abs(m9.B), axis=0))
    assert np.array_equal(tp.x[:9], tp9.x) and tp.x[9] == 6096.0
    assert tp.to_dict()["trim"]["states"]["h"] == 6096.0
    assert m.steps["h"] == pytest.approx(0.01 * float(np.hypot(tp.x[0], tp.x[1])) ** 2 / G0_M_S2, rel=1e-12)
    assert m.provenance["with_states"] == ["altitude"]


def test_h_dot_row_is_the_flat_earth_climb_rate(vi_altitude):
    """JSBSim's velocities/h-dot-fps differentiated: the h_dot row is the gradient of
    h_dot = u sin(theta) - v sin(phi) cos(theta) - w cos(phi) cos(theta) at the wings-level trim
    (independent; 1e-6 relative: the formula is linear in u, v, w and the 5-point rule is O(h^4)
    in theta), and no control moves h directly (B row below 1e-20)."""
    _, tp, m = vi_altitude
    u, w, theta = tp.x[0], tp.x[1], tp.x[3]
    expected = np.zeros(10)
    expected[0], expected[1] = math.sin(theta), -math.cos(theta)
    expected[3] = u * math.cos(theta) + w * math.sin(theta)
    assert m.A[9] == pytest.approx(expected, rel=1e-6, abs=1e-9)
    assert np.max(np.abs(m.B[9])) < 1e-20


def test_h_column_carries_the_density_gradient_into_w_dot(vi_altitude):
    """A[w_dot, h] is the lift's change with density: at the trim Z/m = -g cos(theta), and Z goes
    with rho, so dw_dot/dh = g cos(theta) (-rho'/rho) less the gravity gradient 2 g cos(theta) / R,
    with rho'/rho of the standard atmosphere at 6096 m in geopotential height (computed here,
    not by JSBSim). 1 %: the Mach change of the aero tables with height is left out."""
    _, tp, m = vi_altitude
    r_earth_m, h_m = 6.371e6, tp.x[9]
    g_h = G0_M_S2 * (r_earth_m / (r_earth_m + h_m)) ** 2
    geopotential = (r_earth_m / (r_earth_m + h_m)) ** 2
    h_geopotential = r_earth_m * h_m / (r_earth_m + h_m)
    rho_gradient = _isa_density_gradient_per_m(h_geopotential) * geopotential
    expected = g_h * math.cos(tp.x[3]) * (-rho_gradient) - 2.0 * g_h * math.cos(tp.x[3]) / r_earth_m
    assert m.A[1, 9] == pytest.approx(expected, rel=0.01)


def test_thrust_table_column_at_the_trim_altitude_is_a_kink_in_h(vi_altitude):
    """The CFM56's MilThrust table has a column at a density altitude of 20000 ft, condition VI's
    altitude: u_dot's one-sided slopes in h (1 m either side, evaluated here) differ by more than
    half, the model records the h column as a kink at the trim, and A[u_dot, h] is within 5 % of
    the slopes' mean (what a phugoid swinging both ways sees)."""
    session, tp, model = vi_altitude
    dh = np.zeros(10)
    dh[9] = 1.0
    f0 = session.xdot(tp.x, tp.u)[0]
    up = session.xdot(tp.x + dh, tp.u)[0] - f0
    down = f0 - session.xdot(tp.x - dh, tp.u)[0]
    assert abs(up - down) > 0.5 * max(abs(up), abs(down))
    assert model.provenance["columns"]["h"]["kink_at_trim"] is True
    assert model.A[0, 9] == pytest.approx(0.5 * (up + down), rel=0.05)


def test_height_mode_and_the_phugoid_at_vi(vi_altitude, vi_nine):
    """With h the mode table gains ``height``, a slow real root (below the phugoid's frequency),
    and the phugoid shortens from the 9-state 117.9 s toward the ~100 s JSBSim flies (the period
    of the nonlinear run is checked in the response test below); the other names are unchanged."""
    from jsblin.modes import modes

    t9 = modes(vi_nine[2])
    t10 = modes(vi_altitude[2])
    assert t10.names() == t9.names() + ("height",)
    height = t10.get("height")
    assert height.eigenvalues[0].imag == 0.0 and abs(height.eigenvalues[0]) < t10.get("phugoid").natural_frequency_rad_s
    assert height.confidence >= 0.9
    assert t9.get("phugoid").period_s == pytest.approx(117.9, abs=0.05)
    assert 98.0 < t10.get("phugoid").period_s < 106.0


def _crossing_period_s(t_s: np.ndarray, signal: np.ndarray, after_s: float) -> float:
    """Twice the mean spacing of the zero crossings of ``signal`` after ``after_s`` (linear interpolation)."""
    keep = t_s >= after_s
    t, y = t_s[keep], signal[keep]
    k = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    crossings = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    return 2.0 * float(np.mean(np.diff(crossings)))


@pytest.mark.slow
def test_737_vi_with_altitude_follows_jsbsim_over_100_s(vi_altitude, vi_nine):
    """Issue 12's criterion: a small elevator doublet (0.1 deg, 2 s: alpha stays on one side of
    the CD0 table's kink at alpha = 0) at condition VI, 100 s, about JSBSim's unforced run and
    about the (round-Earth, steady) trim itself: with h the normalized RMS mismatch is within
    5 % on u and 2 % on theta. Without h the 9-state model
    misses u by more than 10 % (its phugoid is 16 % too long), which is why h is there. JSBSim's
    own phugoid period, from the zero crossings of its u response, is within 3 % of the 10-state
    model's (200 s of flight)."""
    from jsblin.modes import modes
    from jsblin.response import parse_input_spec, run_mismatch, run_response

    session, tp, model = vi_altitude
    spec = parse_input_spec(_DOUBLET, session.controls)
    run = run_response(session, tp, model, [spec], 100.0)
    mm = {m.state: m for m in run_mismatch(run)}
    assert mm["u"].normalized_rms <= 0.05
    assert mm["theta"].normalized_rms <= 0.02
    assert mm["h"].normalized_rms <= 0.05
    about_trim = {m.state: m for m in run_mismatch(run_response(session, tp, model, [spec], 100.0,
                                                                reference="trim"))}
    assert about_trim["u"].normalized_rms <= 0.05 and about_trim["theta"].normalized_rms <= 0.02

    s9, tp9, m9 = vi_nine
    run9 = run_response(s9, tp9, m9, [spec], 100.0)
    mm9 = {m.state: m for m in run_mismatch(run9)}
    assert mm9["u"].normalized_rms > 0.10

    long = run_response(session, tp, model, [spec], 200.0)
    du = long.x_nonlinear[:, 0] - long.x_reference[:, 0]
    period = _crossing_period_s(long.t_s, du, after_s=10.0)
    assert period == pytest.approx(modes(model).get("phugoid").period_s, rel=0.03)


# ------------------------------------------------------------------------ the commands

def test_trim_and_linearize_with_altitude_writes_h_in_every_format(tmp_path, run_cli):
    """``trim-and-linearize --with altitude -o DIR --format json,npz,mat --axes stability``: the
    files hold 10 states ending in h [m], the same matrices in each format (exact), a height mode
    in the JSON; converted back to body axes h keeps its row and column (the transform leaves it
    alone: exact), and python-control's system has it as its 10th state."""
    from jsblin.linear import load_json, load_mat, load_npz

    status, _, err = run_cli(["trim-and-linearize", "737", "--condition", "VI", "--with", "altitude",
                              "--axes", "stability", "-o", tmp_path, "--format", "json,npz,mat"])
    assert status == 0, err
    doc = json.loads((tmp_path / "linear_model.json").read_text())
    assert doc["states"][-1] == "h" and doc["state_units"][-1] == "m" and len(doc["A"]) == 10
    assert "height" in [m["name"] for m in doc["modes"]]
    assert doc["provenance"]["with_states"] == ["altitude"]
    a, b, c = (load(tmp_path / f"linear_model.{ext}") for load, ext in
               ((load_json, "json"), (load_npz, "npz"), (load_mat, "mat")))
    assert a.states == b.states == c.states and np.array_equal(a.A, b.A) and np.array_equal(a.A, c.A)
    body = a.to_axes("body")
    assert body.states == BODY_STATES + ("h",)
    assert np.array_equal(body.A[9, [2, 3, 9]], a.A[9, [2, 3, 9]]) and body.A[1, 9] != 0.0
    assert body.to_control().nstates == 10


def test_response_with_altitude_tabulates_h(run_cli):
    """``response --with altitude --states u,theta,h`` prints the mismatch of h beside u and theta;
    ``--states h`` without ``--with altitude`` is an unknown state (exit 2, the allowed names listed)."""
    status, out, err = run_cli(["response", "737", "--condition", "VI", "--with", "altitude",
                                "--input", _DOUBLET, "--duration", "5", "--states", "u,theta,h"])
    assert status == 0, err
    rows = [line.split()[0] for line in out.splitlines() if line[:2] in ("u ", "th", "h ")]
    assert rows == ["u", "theta", "h"]
    status, _, err = run_cli(["response", "737", "--condition", "VI", "--input", _DOUBLET,
                              "--duration", "5", "--states", "h"])
    assert status == 2 and "psi" in err and "\n" not in err.strip()


def test_validate_with_altitude_judges_the_10_state_model(run_cli):
    """``validate --with altitude`` flies the 10-state model: its document lists h [m] among the
    states and the elevator axis passes its 2 % bound on q and theta, as the 9-state model's does
    (validate's own bounds)."""
    status, out, err = run_cli(["validate", "737", "--condition", "VI", "--with", "altitude", "--json"])
    assert status == 0, err
    doc = json.loads(out)
    assert doc["states"][-1] == "h" and doc["state_units"][-1] == "m"
    elevator = next(a for a in doc["axes"] if a["axis"] == "elevator")
    assert elevator["verdict"] == "pass" and elevator["mismatch"][-1]["state"] == "h"


def test_with_is_refused_where_it_does_not_apply(run_cli):
    """An unknown kind is argparse's one-line error (exit 2); stability-map, whose lateral map no
    longitudinal state enters, refuses --with altitude in one line (exit 2) before it trims."""
    status, _, err = run_cli(["trim-and-linearize", "737", "--condition", "VI", "--with", "alt"])
    assert status == 2 and "unknown extra state 'alt'" in err and len(err.strip().splitlines()) == 1
    status, _, err = run_cli(["stability-map", "737", "--condition", "VI", "--params", "Cnb,Clb",
                              "--with", "altitude"])
    assert status == 2 and "lateral" in err and len(err.strip().splitlines()) == 1


def test_sweep_points_carry_the_extra_states(tmp_path):
    """A sweep with ``with_states`` names its points ``..._with-h``, stores the kinds in the point
    record and writes 10-state models with a height mode, and a second run finds the point done;
    without, the record is as before extra states existed (so old sweep directories still
    resume): exact."""
    from jsblin.sweep import build_points, run_sweep

    plain = build_points("737", conditions="VI")
    withh = build_points("737", conditions="VI", with_states=("altitude",))
    assert [p.name for p in withh] == [p.name + "_with-h" for p in plain]
    assert "with_states" not in plain[0].to_dict()
    assert withh[0].to_dict()["with_states"] == ["altitude"]
    first = run_sweep(withh, tmp_path, workers=0)
    assert (first.ok, first.computed) == (1, 1)
    doc = json.loads((tmp_path / withh[0].name / "linear_model.json").read_text())
    assert doc["states"][-1] == "h" and "height" in [m["name"] for m in doc["modes"]]
    again = run_sweep(withh, tmp_path, workers=0)
    assert (again.ok, again.computed, again.skipped) == (1, 0, 1)


def test_session_refuses_a_state_of_the_wrong_length(vi_altitude):
    """A 10-state session takes 10-entry states only: a 9-entry one is a one-line UsageError naming
    the states (it would otherwise fly at a stale altitude)."""
    session, tp, _ = vi_altitude
    with pytest.raises(UsageError, match="10 entries"):
        session.xdot(tp.x[:9], tp.u)
    assert session.xdot(tp.x, tp.u)[9] == pytest.approx(0.0, abs=1e-9)


@given(u=st.floats(30.0, 400.0), w=st.floats(-40.0, 40.0), v=st.floats(-20.0, 20.0),
       theta=st.floats(-0.5, 0.5), scale=st.floats(0.1, 10.0))
@settings(max_examples=60, deadline=None)
def test_altitude_step_trades_for_the_speed_step(u, w, v, theta, scale):
    """At any trim state the altitude step and Appendix B's speed step are the same energy,
    g dh = V_T dV_T (perturbation.py's reason for the size), to 1e-12 relative; where that is
    below the 1 m floor (times the step scale) the floor is the step."""
    sx = appendix_b_state_steps(u, w, 0.0, theta, v, 0.0, 0.0, 0.0, 0.0, scale=scale)
    dh = extra_state_steps(("altitude",), sx)[0]
    energy = sx.vt_m_s * sx.delta_vt_m_s / G0_M_S2
    if energy >= 1.0 * scale:
        assert dh == pytest.approx(energy, rel=1e-12)
    else:
        assert dh == pytest.approx(scale, rel=1e-12)
