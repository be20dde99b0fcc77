"""Kinds of steady flight (jsblin/steady.py, the trim's turns, pull-ups, sideslips, engine out
and glides), on the 737 and the 787-8, and the gliders of the wheel.

Source: issue 13 item 2 and its "Done when": residuals within the trim's tolerances; the
bank and the turn rate, the pull-up's pitch rate g (N - 1) / V (JSBSim's FGTrim, tPullup),
the sideslip as asked within 0.1 %; the linear model there followed by JSBSim's own flight
(validate's doublets and bounds: 1.5 % of the elevator's travel, 2.5 % of the aileron's,
2 % normalized RMS on q, theta and p, phi); the turn still a turn after 20 s and coordinated (JSBSim's lateral
load factor Ny zero; FGTrim's g tan(phi) / V, exact for the lift's bank, within 1 %); the bad
combinations one line and their exit status. The kinematics are checked against the
direction-cosine matrix of the 3-2-1 Euler angles, computed here independently.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsblin.errors import UsageError
from jsblin.steady import body_rates_rad_s, pitch_attitude_rad, steady_flight
from jsblin.trim import TRIM_TOL_ANGULAR_RAD_S2, TRIM_TOL_LINEAR_M_S2
from jsblin.units import G0_M_S2

_DT_S = 1.0 / 480.0  # validate's rule for these models is 1/480-1/960 s; JSBSim's own error stays well under 2 %


def _dcm_body_to_ned(phi, theta, psi):
    """3-2-1 Euler angles' body-to-NED matrix (Stevens & Lewis, Eq. 1.3-20, transposed)."""
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    return np.array([[ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                     [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
                     [-st, sf * ct, cf * ct]])


@pytest.mark.parametrize("alpha_deg,beta_deg,phi_deg,gamma_deg",
                         [(4.0, 0.0, 0.0, 0.0), (6.0, 5.0, 12.0, 0.0), (2.0, -10.0, -25.0, -3.0), (9.0, 0.3, 60.0, 2.0)])
def test_pitch_attitude_gives_the_flight_path_angle(alpha_deg, beta_deg, phi_deg, gamma_deg):
    """The velocity (cos a cos b, sin b, sin a cos b) rotated to NED climbs at gamma: -v_down = sin(gamma) (1e-12)."""
    a, b, f, g = map(math.radians, (alpha_deg, beta_deg, phi_deg, gamma_deg))
    theta = pitch_attitude_rad(a, b, f, g)
    v_ned = _dcm_body_to_ned(f, theta, 0.0) @ np.array([math.cos(a) * math.cos(b), math.sin(b), math.sin(a) * math.cos(b)])
    assert -v_ned[2] == pytest.approx(math.sin(g), abs=1e-12)
    assert abs(theta - a) < math.radians(30)  # the root near alpha, not the inverted one


@pytest.mark.parametrize("phi_deg,theta_deg,theta_dot,psi_dot", [(30.0, 4.0, 0.0, 0.04), (0.0, 6.0, 0.03, 0.0),
                                                                  (-50.0, -2.0, 0.0, -0.1)])
def test_body_rates_give_the_euler_rates(phi_deg, theta_deg, theta_dot, psi_dot):
    """Euler kinematics inverted: phi_dot = p + (q sin f + r cos f) tan t = 0, theta_dot = q cos f - r sin f,
    psi_dot = (q sin f + r cos f) / cos t (1e-15)."""
    f, t = math.radians(phi_deg), math.radians(theta_deg)
    p, q, r = body_rates_rad_s(f, t, theta_dot, psi_dot)
    assert p + (q * math.sin(f) + r * math.cos(f)) * math.tan(t) == pytest.approx(0.0, abs=1e-15)
    assert q * math.cos(f) - r * math.sin(f) == pytest.approx(theta_dot, abs=1e-15)
    assert (q * math.sin(f) + r * math.cos(f)) / math.cos(t) == pytest.approx(psi_dot, abs=1e-15)


@pytest.mark.parametrize("kwargs,names", [
    (dict(glide=True, load_factor=2.0), ("--glide", "load_factor")),
    (dict(bank_deg=20.0, turn_rate_deg_s=3.0), ("bank_deg", "turn_rate_deg_s")),
    (dict(bank_deg=90.0), ("bank_deg",)),
    (dict(bank_deg=-90.0), ("bank_deg",)),
    (dict(sideslip_deg=5.0, bank_deg=10.0), ("sideslip_deg", "bank_deg")),
    (dict(load_factor=2.0, turn_rate_deg_s=3.0), ("load_factor", "turn_rate_deg_s")),
    (dict(glide=True, engine_out=0), ("--glide", "engine_out")),
    (dict(engine_out=-1), ("engine_out",)),
    (dict(load_factor=float("nan")), ("load_factor",)),
])
def test_bad_combinations_are_usage_errors(kwargs, names):
    """Each bad combination or value names its parameters (shown as flags by the CLI)."""
    with pytest.raises(UsageError) as err:
        steady_flight(**kwargs)
    assert err.value.parameter == names
    for name in names:
        assert name in str(err.value)


@pytest.mark.parametrize("flags,status,fragment", [
    (["--glide", "--load-factor", "2"], 2, "--glide cannot be combined with --load-factor"),
    (["--bank-deg", "90"], 2, "--bank-deg must be between -85 and 85 deg, got 90"),
    (["--bank-deg", "20", "--turn-rate-deg-s", "3"], 2, "--bank-deg cannot be combined with --turn-rate-deg-s"),
    (["--engine-out", "2"], 2, "--engine-out must be one of the throttle's engines (0, 1), got 2"),
    (["--glide", "--gamma-deg", "-2"], 2, "--glide solves the flight-path angle"),
    (["--sideslip-deg", "30"], 1, "the rudder and aileron cannot hold 30 deg of sideslip"),
])
def test_bad_combinations_on_the_command_line(run_cli, flags, status, fragment):
    """One line on stderr, exit 2 for a usage error, 1 for the trim that cannot hold a 30 deg sideslip."""
    code, out, err = run_cli(["trim", "737", "--altitude-ft", "10000", "--vc-kts", "250", *flags])
    assert code == status, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert fragment in err, err


# (aircraft, altitude ft, kt CAS): the 737 at a mid-weight cruise-climb speed, the 787-8 at CL 0.5 (the survey's).
_AIRCRAFT = {"737": (10000.0, 250.0), "787-8": (5000.0, 266.0)}
_KINDS = {
    "glide": dict(glide=True),
    "bank": dict(bank_deg=30.0),
    "turn_rate": dict(turn_rate_deg_s=3.0),
    "pullup": dict(load_factor=1.5),
    "sideslip": dict(sideslip_deg=2.0),
    "engine_out": dict(engine_out=1),
}


def _load(aircraft, kind, dt_s=_DT_S, with_states=()):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session
    from jsblin.trim import trim

    alt_ft, vc_kt = _AIRCRAFT[aircraft]
    config, root = resolve_config(aircraft, None)
    cond = explicit_condition(config.name, altitude_ft=alt_ft, mach=None, vc_kt=vc_kt, gamma_deg=None)
    cond = cond.with_steady(steady_flight(**_KINDS[kind]))
    session = Session(config, root, cond, config.default_fcs, dt_s=dt_s, with_states=with_states)
    return session, trim(session)


_CASES = [(a, k) for a in _AIRCRAFT for k in _KINDS]


@pytest.fixture(scope="module", params=_CASES, ids=[f"{a}-{k}" for a, k in _CASES])
def case(request):
    aircraft, kind = request.param
    session, tp = _load(aircraft, kind)
    return aircraft, kind, session, tp


def test_trim_flies_the_kind_asked(case):
    """Residuals within 1e-6 m/s^2 / 1e-7 rad/s^2; bank or turn rate (the turn coordinated: JSBSim's Ny
    within the residuals' tolerance), pitch rate g (N - 1) / V and sideslip within 0.1 % of what was asked
    (rates relative to the horizon: f's Euler-angle rates); the glide at idle descending; the engine out at
    idle thrust while the others carry the aircraft."""
    aircraft, kind, session, tp = case
    lin = [tp.residuals[n] for n in ("u_dot", "w_dot", "v_dot")]
    ang = [tp.residuals[n] for n in ("q_dot", "p_dot", "r_dot")]
    assert max(map(abs, lin)) <= TRIM_TOL_LINEAR_M_S2 and max(map(abs, ang)) <= TRIM_TOL_ANGULAR_RAD_S2
    asked, st = _KINDS[kind], tp.steady
    v = tp.vt_m_s
    phi, psi_dot, theta_dot = tp.x[7], tp.xdot[8], tp.xdot[3]
    if kind == "bank":
        assert math.degrees(phi) == pytest.approx(30.0, rel=1e-3)
        # Coordinated: no lateral load factor; the rate is FGTrim's g tan(phi) / V but for the lift's bank,
        # which is not the Euler bank (and JSBSim's gravity less the Earth's centrifugal is not 9.80665).
        assert abs(st["lateral_load_factor"]) <= TRIM_TOL_LINEAR_M_S2 / G0_M_S2
        assert psi_dot == pytest.approx(G0_M_S2 * math.tan(phi) / v, rel=0.01)
        assert tp.how == "turn"
    elif kind == "turn_rate":
        assert math.degrees(psi_dot) == pytest.approx(3.0, rel=1e-3)
        assert abs(st["lateral_load_factor"]) <= TRIM_TOL_LINEAR_M_S2 / G0_M_S2
        assert math.tan(phi) == pytest.approx(psi_dot * v / G0_M_S2, rel=0.015)
    elif kind == "pullup":
        assert theta_dot == pytest.approx(G0_M_S2 * 0.5 / v, rel=1e-3)
        assert abs(phi) < 1e-9 and tp.how == "pullup"
        # The load factor along the body z axis: N within the lift's tilt by alpha (cos alpha >= 0.99).
        assert st["load_factor"] == pytest.approx(1.5, rel=0.02)
    elif kind == "sideslip":
        assert tp.beta_deg == pytest.approx(asked["sideslip_deg"], rel=1e-3)
        assert abs(psi_dot) < 1e-9 and abs(theta_dot) < 1e-9  # straight: the bank holds the side force
        assert tp.how == "sideslip"
    elif kind == "glide":
        i = session.throttle_index
        assert tp.u[i] == session.controls[i].min and tp.gamma_deg < -1.0 and tp.how == "glide"
    elif kind == "engine_out":
        thrusts = tp.thrust_n
        assert thrusts[1] < 0.05 * thrusts[0], thrusts  # idle against the running engine's climb-cruise thrust
        assert tp.how == "engine_out" and abs(phi) < 1e-12


def test_linear_model_follows_the_flight_from_that_trim(case):
    """validate's doublets (1.5 % of the elevator's travel, 2.5 % of the aileron's) flown in JSBSim and in the
    linear model about the trim: q, theta and p, phi within 2 % normalized RMS about JSBSim's unforced flight, over
    10 s (the pull-up, an instant and not a steady state, over 4 s: theta moves 8 deg in that time)."""
    from jsblin.linearize import linearize
    from jsblin.response import parse_input_spec, run_mismatch, run_response

    aircraft, kind, session, tp = case
    model = linearize(session, tp)
    names = [c.name for c in session.controls]
    duration = 4.0 if kind == "pullup" else 10.0
    for control, fraction, states in (("elevator", 0.015, ("q", "theta")), ("aileron", 0.025, ("p", "phi"))):
        c = session.controls[names.index(control)]
        spec = [parse_input_spec(f"{control}:doublet:{fraction * c.range:.4g}:2s", session.controls)]
        run = run_response(session, tp, model, spec, duration)
        got = {m.state: m.normalized_rms for m in run_mismatch(run)}
        assert max(got[s] for s in states) < 0.02, (control, {s: got[s] for s in states})


@pytest.mark.parametrize("aircraft", list(_AIRCRAFT))
def test_turn_stays_a_turn_for_20_s(aircraft):
    """Flown unforced 20 s from the 30 deg bank trim: bank within 0.05 deg, turn rate within 0.1 %.

    The trim compensates the horizon's turn (round Earth) for its starting heading; as the heading
    swings (44 deg in 20 s on the 737) the compensation is off by up to V / R, 2.3e-5 rad/s at 148 m/s,
    so the attitude may wander by V T / R = 0.027 deg over 20 s: the bound is twice that."""
    session, tp = _load(aircraft, "bank")
    n = int(round(20.0 / session.dt_s)) + 1
    x = session.simulate(tp.x, np.tile(tp.u, (n, 1)))
    psi = np.unwrap(x[:, 8])
    rate = np.diff(psi) / session.dt_s
    assert np.degrees(np.abs(x[:, 7] - tp.x[7])).max() < 0.05
    assert np.abs(rate / tp.xdot[8] - 1.0).max() < 1e-3
    assert psi[-1] - psi[0] > math.radians(30.0)  # it did turn


@pytest.mark.parametrize("glider", ["SGS", "sgs126", "sgs233", "minisgs"])
def test_gliders_trim_a_glide(glider):
    """The wheel's gliders (no engine) trim with --glide at 3000 ft, 50 kt; flown 20 s in JSBSim with the
    altitude as a state, they sink at V sin(gamma) of the trim within 1 % (an independent measure of the
    flight-path angle the trim solved: JSBSim's integration of its own h_dot)."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config(glider, None)
    cond = explicit_condition(config.name, altitude_ft=3000.0, mach=None, vc_kt=50.0, gamma_deg=None)
    session = Session(config, root, cond.with_steady(steady_flight(glide=True)), config.default_fcs,
                      with_states=("altitude",))
    tp = trim(session)
    assert tp.how == "glide" and session.throttle_index is None and tp.gamma_deg < 0.0
    n = int(round(20.0 / session.dt_s)) + 1
    x = session.simulate(tp.x, np.tile(tp.u, (n, 1)))
    sink = (x[-1, 9] - x[0, 9]) / 20.0
    assert sink == pytest.approx(tp.vt_m_s * math.sin(math.radians(tp.gamma_deg)), rel=0.01)


@pytest.mark.parametrize("aircraft", list(_AIRCRAFT))
def test_engine_out_holds_that_throttle_at_idle(aircraft):
    """The engine out is taken out of the throttle control and its command held at idle, also in the
    properties that recreate the trim in plain JSBSim (the 737's and 787-8's throttles are per engine)."""
    session, tp = _load(aircraft, "engine_out")
    throttle = session.controls[session.throttle_index]
    held = "fcs/throttle-cmd-norm[1]"
    assert held not in throttle.properties and "fcs/throttle-cmd-norm[0]" in throttle.properties
    assert tp.properties[held] == throttle.min / throttle.per_property
    assert tp.properties["fcs/throttle-cmd-norm[0]"] == pytest.approx(tp.u[session.throttle_index])


def test_verbose_prints_the_solver_iterations(run_cli):
    """--verbose: the stages and one line per Newton iteration on stderr, the last of the first solve
    within the tolerances; stdout is the same trim as without it."""
    argv = ["trim", "737", "--altitude-ft", "10000", "--vc-kts", "250", "--bank-deg", "30"]
    code, quiet_out, quiet_err = run_cli(argv)
    code_v, out, err = run_cli(argv + ["--verbose"])
    assert code == code_v == 0 and out == quiet_out and quiet_err == ""
    lines = err.splitlines()
    assert lines[0].startswith("trim 737 at 10000 ft, 250 kt CAS, turn at 30 deg bank: turn")
    assert lines[1].startswith("newton: 6 unknowns (alpha, throttle, elevator, beta, aileron, rudder) on 6 residuals")
    first = []
    for line in lines[2:]:
        if not line.startswith("  ") or "Ny" in line:
            break
        first.append(line)
    assert len(first) >= 3 and all("| step " in line for line in first[1:])
    residuals = [float(v) for v in first[-1].split("|")[1].split()[1::2]]
    assert len(residuals) == 6 and max(abs(v) for v in residuals) <= TRIM_TOL_LINEAR_M_S2
    assert any(line.startswith("coordinating the turn: Ny") for line in lines)


def test_sweep_points_carry_the_kind():
    """A sweep's points fly the kind asked (in their name and condition); a level point's document has no
    ``steady`` key, so a sweep directory written before the kinds of flight resumes unchanged."""
    from jsblin.sweep import build_points, point_condition

    (turn,) = build_points("737", altitudes_ft=[10000.0], vcs_kt=[250.0], steady=steady_flight(bank_deg=30.0))
    (level,) = build_points("737", altitudes_ft=[10000.0], vcs_kt=[250.0])
    assert turn.name == "737_h10000ft_V250kt_bank30deg_p5" and level.name == "737_h10000ft_V250kt_p5"
    assert point_condition(turn).steady.bank_deg == 30.0 and point_condition(level).steady.kinds == ()
    assert turn.to_dict()["steady"]["bank_deg"] == 30.0 and "steady" not in level.to_dict()


def test_retarget_to_an_engine_out_reloads():
    """A session retargeted to a condition with another engine out is loaded again (its controls change),
    keeping its extra states; the trim there is the engine-out trim of a fresh session, bit for bit."""
    from jsblin.trim import trim

    session, _ = _load("737", "bank", with_states=("altitude",))
    _, fresh = _load("737", "engine_out", with_states=("altitude",))
    session.retarget(fresh.condition)
    assert session.with_states == ("altitude",)
    assert "fcs/throttle-cmd-norm[1]" not in session.controls[session.throttle_index].properties
    again = trim(session)
    assert again.how == "engine_out" and np.array_equal(again.x, fresh.x) and np.array_equal(again.u, fresh.u)


@pytest.mark.parametrize("flag", ["--bank-deg", "--turn-rate-deg-s"])
def test_a_turn_of_zero_is_level_flight(run_cli, flag):
    """A turn at zero bank or rate trims wings-level straight flight, the same states as the level trim."""
    import json

    argv = ["trim", "737", "--altitude-ft", "10000", "--vc-kts", "250", "--json"]
    code, out, err = run_cli(argv + [flag, "0"])
    code_l, out_l, _ = run_cli(argv)
    assert code == code_l == 0, err
    turn, level = json.loads(out)["trim"], json.loads(out_l)["trim"]
    assert turn["how"] == "turn" and any("wings-level straight flight" in n for n in turn["notes"])
    for name, value in level["states"].items():
        assert turn["states"][name] == pytest.approx(value, rel=1e-9, abs=1e-12), name
