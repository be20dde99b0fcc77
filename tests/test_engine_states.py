"""The engines' own states (``--with engines``, issue 14 item 4): names, the turbine's N2 on
the 737 at TM-78710 condition VI against JSBSim's own flight, the propeller RPM of a piston
engine against JSBSim's flight, and the plain 9-state path left alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsblin.engine_states import (REFERENCE_THROTTLE_STEP, engine_of_state, is_engine_state, mode_of_state,
                                  state_name, unit_of_state)
from jsblin.errors import UsageError
from jsblin.extra_states import kinds_of_states, parse_with, state_names
from jsblin.linear import BODY_STATES


# ------------------------------------------------------------------ names, pure

def test_engine_state_names_round_trip():
    """``engine<i>_n2`` and ``engine<i>_rpm`` name engine i's states, their units and modes
    (exact); anything else is not an engine state."""
    assert state_name(0) == "engine0_n2" and state_name(12, "rpm") == "engine12_rpm"
    assert engine_of_state("engine12_rpm") == 12
    assert (unit_of_state("engine1_n2"), unit_of_state("engine1_rpm")) == ("%", "rpm")
    assert (mode_of_state("engine0_n2"), mode_of_state("engine3_rpm")) == ("engine_0_spool", "engine_3_propeller")
    for name in ("engine_n2", "enginex_n2", "engine0_n1", "h", "u", "engine0"):
        assert not is_engine_state(name)
    with pytest.raises(UsageError, match="not an engine state"):
        engine_of_state("h")


def test_engines_is_a_with_kind_whose_states_the_session_names():
    """``--with engines`` parses, after altitude in registry order; its states are per engine, so
    the static names leave them out and a state list with one gives the kind back (exact)."""
    assert parse_with("engines,altitude") == ("altitude", "engines")
    assert state_names(("altitude", "engines")) == BODY_STATES + ("h",)
    assert kinds_of_states(BODY_STATES + ("h", "engine0_n2")) == ("altitude", "engines")
    assert kinds_of_states(BODY_STATES) == ()


# ------------------------------------------------------------------ the 737's turbines

@pytest.fixture(scope="module")
def engines_737(jsblin_cache):
    """The 737 at condition VI with --with engines: (session, trim, model)."""
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("737")
    session = Session(config, root, named_condition(config, "VI"), "off", with_states=("engines",))
    tp = trim(session)
    return session, tp, linearize(session, tp)


def test_737_has_one_n2_state_per_turbine(engines_737):
    """Two CFM56 turbines: states engine0_n2 and engine1_n2 [%] after psi; at the trim their
    value is JSBSim's steady N2 for the throttle (JSBSim's steady-state solve, read here) and
    their rate is zero (1e-9 %/s)."""
    session, tp, model = engines_737
    assert model.states[9:] == ("engine0_n2", "engine1_n2")
    assert model.state_units[9:] == ("%", "%")
    steady = session.engine_steady_values(tp.x, tp.u)
    np.testing.assert_allclose(tp.x[9:], steady, rtol=1e-12)
    np.testing.assert_allclose(tp.xdot[9:], 0.0, atol=1e-9)
    assert model.inputs[0] == "throttle"


def test_737_spool_root_matches_jsbsim_flight(engines_737):
    """The spool root's time constant against JSBSim's own N2 after a throttle step of
    REFERENCE_THROTTLE_STEP (5 %) flown from the trim: JSBSim ramps N2 at its spool rate, and
    the first-order lag that misses the same N2 area has tau = integral(N2_end - N2) dt /
    (N2_end - N2_start), integrated here from the whole flight (120 Hz, 2 s), independently
    of the one-step rate the model was built from. Tolerance 3 % (FGTurbine's rate changes
    with N2 along the ramp)."""
    from jsblin.modes import modes

    session, tp, model = engines_737
    k = session.throttle_index
    u = np.tile(tp.u, (241, 1))
    u[1:, k] += REFERENCE_THROTTLE_STEP * session.controls[k].range
    x = session.simulate(tp.x, u)
    n2 = x[:, 9]
    end = n2[-1]
    assert end - n2[0] > 1.0  # the step moved N2 (2 % here)
    tau_flight = float(np.sum(end - n2[:-1]) * session.dt_s / (end - n2[0]))
    table = modes(model)
    spool = [m for m in table.modes if m.name == "engine_0_spool"]
    assert len(spool) == 1
    tau_model = -1.0 / spool[0].eigenvalues[0].real
    assert tau_model == pytest.approx(tau_flight, rel=0.03)


def test_737_quasi_static_thrust_column_is_the_nine_state_one(engines_737, trimmed):
    """provenance["thrust_column"] (xdot per N of thrust with the N2 states at their steady
    value, by the chain rule through the N2 columns) against the nine-state model's thrust
    column (the throttle column divided by dT/d(throttle), no N2 in between): u_dot and q_dot
    rows within 1e-5 relative."""
    from jsblin.linearize import linearize

    _, _, model = engines_737
    session9, tp9 = trimmed("737", condition="VI", fcs="off")
    plain = linearize(session9, tp9)
    col = np.array(model.provenance["thrust_column"]["xdot_per_n"])[:9]
    j = plain.inputs.index("thrust")
    for row in (0, 2):
        assert col[row] == pytest.approx(plain.B[row, j], rel=1e-5)


def test_plain_nine_state_model_is_left_alone(engines_737, fresh_trimmed):
    """A session without --with engines, loaded after one with it in the same process, gives
    the same A and B to the last bit as another plain session (nothing of the engine states
    leaks into the plain path), and the engines model's airframe block agrees with it within
    1e-6 of each row's scale (the N2-held evaluations put the same thrust)."""
    from jsblin.linearize import linearize

    _, _, model = engines_737
    s1, tp1 = fresh_trimmed("737", condition="VI", fcs="off")
    m1 = linearize(s1, tp1)
    s2, tp2 = fresh_trimmed("737", condition="VI", fcs="off")
    m2 = linearize(s2, tp2)
    assert np.array_equal(m1.A, m2.A) and np.array_equal(m1.B, m2.B)
    scale = np.max(np.abs(m1.A), axis=1, keepdims=True)
    assert np.all(np.abs(model.A[:9, :9] - m1.A) <= 1e-6 * scale)


def test_without_turbines_or_pistons_the_kind_says_why(test_root):
    """An aircraft whose engines jsblin cannot make states of (the jsblin-turboprop test
    aircraft: FGTurboProp) gets a one-line UsageError naming what it has."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, root = resolve_config("jsblin-turboprop", test_root)
    cond = explicit_condition(config.name, altitude_ft=5000.0, vc_kt=120.0, mach=None, gamma_deg=None)
    with pytest.raises(UsageError, match=r"--with engines: jsblin-turboprop has no engine whose states jsblin models .*; it has: turboprop\)"):
        Session(config, root, cond, config.default_fcs, with_states=("engines",))


# ------------------------------------------------------------------ a piston engine's propeller

@pytest.fixture(scope="module")
def engines_c172p(jsblin_cache):
    """The piston c172p at 5000 ft, 80 kt with --with engines: (session, trim, model)."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("c172p")
    cond = explicit_condition(config.name, altitude_ft=5000.0, vc_kt=80.0, mach=None, gamma_deg=None)
    session = Session(config, root, cond, config.default_fcs, with_states=("engines",))
    tp = trim(session)
    return session, tp, linearize(session, tp)


def test_c172p_piston_states_and_their_lag(engines_c172p):
    """A piston engine has two states, its propeller's RPM and its manifold pressure [Pa],
    steady at the trim (rates within 1e-9 of their size); the manifold pressure's own slope
    is -1/lag with FGPiston's default lag of 1 s (the c172p's engine file sets none), measured
    here in one JSBSim step; tolerance 1e-6."""
    session, tp, model = engines_c172p
    assert model.states[9:] == ("engine0_rpm", "engine0_map")
    assert model.state_units[9:] == ("rpm", "Pa")
    assert abs(tp.xdot[9]) <= 1e-9 * tp.x[9] and abs(tp.xdot[10]) <= 1e-9 * tp.x[10]
    assert model.A[10, 10] == pytest.approx(-1.0, rel=1e-6)


def test_c172p_engine_states_follow_jsbsim_after_a_throttle_step(engines_c172p):
    """A 1 % throttle step from the trim, flown 5 s in JSBSim (its manifold-pressure lag and
    propeller RPM integrated in flight) and in the linear model: the RPM and the manifold
    pressure follow within 3 % normalized RMS, u and q within 1 % (measured: 1.5 %, 1.2 %,
    0.3 %, 0.3 %). Without the engine states the nine-state model puts the thrust at its
    steady value at once; the mode table names the engine's pair engine_0_propeller."""
    from jsblin.modes import modes
    from jsblin.response import parse_input_spec, run_mismatch, run_response

    session, tp, model = engines_c172p
    spec = parse_input_spec("throttle:step:0.01@0.5s", session.controls)
    mm = {m.state: m for m in run_mismatch(run_response(session, tp, model, [spec], 5.0))}
    assert mm["engine0_rpm"].normalized_rms <= 0.03
    assert mm["engine0_map"].normalized_rms <= 0.03
    assert mm["u"].normalized_rms <= 0.01 and mm["q"].normalized_rms <= 0.01
    names = [m.name for m in modes(model).modes]
    assert "engine_0_propeller" in names
