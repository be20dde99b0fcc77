"""A steady start for JSBSim's nonlinear flight and its time step (issue 12 items 4, 5).

Causes of drift, each on an aircraft that has it: the flat-Earth trim on JSBSim's round
Earth (the 737), the turboprop's N1 reset after a zero-dt evaluation (jsblin-turboprop,
tests/data/jsbsim), fuel burn; and the step JSBSim's FCS keeps from loading.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

# WGS84 (the ellipsoid of JSBSim's FGInertial), m
_A_M = 6378137.0
_F = 1.0 / 298.257223563


def _session(root, name, dt_s=None, **cond):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, r = resolve_config(name, root)
    condition = explicit_condition(config.name, gamma_deg=None, mach=None, **cond)
    return Session(config, r, condition, "on") if dt_s is None else Session(config, r, condition, "on", dt_s=dt_s)


def test_737_condition_vi_unforced_flight_is_steady(fresh_trimmed):
    """The issue's goal: the 737 at condition VI flown 100 s at 120 Hz from the trim with the trim
    controls stays within 0.01 m/s in u and 1e-4 rad in theta (3e-6 m/s and 2e-8 rad measured;
    the flat-Earth trim drifted 0.16 m/s and 6e-4 rad), and the fuel is the same after."""
    s, tp = fresh_trimmed("737", condition="VI")
    fuel_lb = s.get_property("propulsion/total-fuel-lbs")
    out = s.simulate(tp.x, np.tile(tp.u, (12001, 1)))
    assert np.max(np.abs(out[:, 0] - tp.x[0])) < 0.01
    assert np.max(np.abs(out[:, 3] - tp.x[3])) < 1e-4
    assert s.get_property("propulsion/total-fuel-lbs") == fuel_lb


def test_trim_turns_with_the_horizon(trimmed):
    """The round Earth: flying north at the equator, the local horizon turns at
    V_north / (R_m + h) about the east axis, R_m = a (1 - e^2) the WGS84 meridian radius there
    (computed here from a and the flattening). The trim's q is minus that within 1e-9
    relative, p = r = 0, and f at the trim has every Euler-angle rate below 1e-12 rad/s."""
    s, tp = trimmed("737", condition="VI")
    assert abs(s.get_property("ic/lat-geod-rad")) < 1e-12 and abs(tp.x[8]) < 1e-12
    e2 = _F * (2.0 - _F)
    v_north = tp.x[0] * math.cos(tp.x[3]) + tp.x[1] * math.sin(tp.x[3])
    q_expected = -v_north / (_A_M * (1.0 - e2) + s.alt_m)
    assert tp.x[2] == pytest.approx(q_expected, rel=1e-9)
    assert abs(tp.x[5]) < 1e-15 and abs(tp.x[6]) < 1e-15
    assert np.max(np.abs(tp.xdot[[3, 7, 8]])) < 1e-12
    assert any(n.startswith("round Earth") for n in tp.notes)


def test_turboprop_keeps_its_power_on_the_first_frame(test_root):
    """FGTurboProp resets N1 to idle (the engine file's idlen1, 60 %) on the first time step
    after a zero-dt evaluation; checked on a plain run from the same settled state. simulate
    leaves the zero-dt phase at the steady state first: after 10 s N1 is the trim's within 1e-9
    relative and each engine's thrust within 1e-5 (2e-6 measured; the reset would cost tens
    of percent)."""
    from jsblin.trim import trim

    s = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    tp = trim(s)
    n1 = s.get_property("propulsion/engine[0]/n1")
    assert n1 > 70.0
    s.simulate(tp.x, np.tile(tp.u, (1201, 1)))
    assert s.get_property("propulsion/engine[0]/n1") == pytest.approx(n1, rel=1e-9)
    np.testing.assert_allclose(s.engine_thrusts_n(), tp.thrust_n, rtol=1e-5)
    # The cause: a plain JSBSim start from the same state, a zero-dt run_ic then a step.
    s.xdot(tp.x, tp.u)
    s.fdm.run_ic()
    s.fdm.set_trim_status(False)
    s.fdm.run()
    s.fdm.set_trim_status(True)
    assert s.get_property("propulsion/engine[0]/n1") < 0.5 * (60.0 + n1)


def test_turboprop_torque_is_in_the_trim(test_root):
    """At dt = 0 FGTurboProp gives no power, so JSBSim's zero-dt accelerations leave out the
    propellers' torque reaction (both turn the same way): raw p_dot at the trim is above
    0.01 rad/s^2 while f's is within the trim tolerance (1e-7), the aileron holding the
    torque. Flown 10 s unforced, phi stays within 1e-3 rad and u within 1e-3 m/s (1.3e-4 and
    8e-5 measured; without the torque in f the trim rolls 0.13 rad and u moves 0.13 m/s)."""
    from jsblin.trim import trim

    s = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    tp = trim(s)
    s.xdot(tp.x, tp.u)
    assert abs(s.read_xdot()[5]) > 0.01 and abs(tp.xdot[5]) < 1e-7
    assert abs(tp.u[[c.name for c in s.controls].index("aileron")]) > 1e-3
    out = s.simulate(tp.x, np.tile(tp.u, (1201, 1)))
    assert np.max(np.abs(out[:, 7] - tp.x[7])) < 1e-3
    assert np.max(np.abs(out[:, 0] - tp.x[0])) < 1e-3


def test_alphadot_aircraft_unforced_flight_is_steady(test_root):
    """From the fixed-point trim (alpha-dot in CL and Cm, the g feedback), 20 s of unforced
    flight stay within 1e-4 m/s in u and 1e-6 rad in theta (1e-7 and 7e-9 measured): the
    flight starts from the same converged passes."""
    from jsblin.trim import trim

    s = _session(test_root, "jsblin-alphadot", altitude_ft=15000.0, vc_kt=250.0)
    tp = trim(s)
    out = s.simulate(tp.x, np.tile(tp.u, (2401, 1)))
    assert np.max(np.abs(out[:, 0] - tp.x[0])) < 1e-4
    assert np.max(np.abs(out[:, 3] - tp.x[3])) < 1e-6


def test_step_is_set_before_loading(test_root):
    """Session(dt_s=...) loads JSBSim at that step: the model reports it, a flight of N samples
    ends at (N - 1) dt of simulated time (to 1e-12 s), and simulate refuses another step
    (JSBSim's FCS keeps the step of loading)."""
    from jsblin.errors import UsageError
    from jsblin.trim import trim

    s = _session(test_root, "jsblin-turboprop", dt_s=1.0 / 240.0, altitude_ft=5000.0, vc_kt=100.0)
    assert s.fdm.get_delta_t() == pytest.approx(1.0 / 240.0, rel=1e-15)
    tp = trim(s)
    t0 = s.get_property("simulation/sim-time-sec")
    s.simulate(tp.x, np.tile(tp.u, (241, 1)))
    assert s.get_property("simulation/sim-time-sec") - t0 == pytest.approx(1.0, abs=1e-12)
    with pytest.raises(UsageError, match="loaded for a step"):
        s.simulate(tp.x, np.tile(tp.u, (3, 1)), dt_s=1.0 / 120.0)


@pytest.mark.parametrize(("fastest", "expected_dt"), [(3.0, 1 / 120), (48.0, 1 / 480), (20.0, 1 / 240)])
def test_default_step_resolves_the_fastest_mode(fastest, expected_dt):
    """The rule |lambda|max dt <= 0.1: JSBSim's 1/120 s is kept for the 737's fastest modes
    (about 3 1/s) and halved until the rule holds (the Camel's -48 1/s short period needs
    1/480 s); exact binary fractions, so compared to 1e-15."""
    from jsblin.timestep import choose_time_step

    A = np.diag([-fastest, -0.5, 0.0])
    step = choose_time_step(A)
    assert step.ok and not step.given
    assert step.dt_s == pytest.approx(expected_dt, rel=1e-15)
    assert step.product <= 0.1


def test_given_or_unreachable_step_warns():
    """A given step is kept and checked (48 1/s at 1/120 s: 0.4 > 0.1, and the message names the
    step that would do, 0.1/48 s); a mode faster than the finest step the cap allows (65536 steps a
    run: 1/3840 s for 15 s) can resolve is reported as capped, not hidden."""
    from jsblin.timestep import choose_time_step

    A = np.array([[-48.0, 0.0], [0.0, -1.0]])
    given = choose_time_step(A, 1.0 / 120.0)
    assert given.given and not given.ok and given.dt_s == 1.0 / 120.0
    assert given.product == pytest.approx(0.4, rel=1e-12) and f"{0.1 / 48:.3g}" in given.message
    fast = choose_time_step(np.diag([-1000.0, -1.0]))
    assert not fast.ok and fast.capped and fast.dt_s == pytest.approx(1.0 / 3840.0, rel=1e-15)


def test_a_turboprop_that_holds_its_steady_state_is_not_named(test_root):
    """jsblin-turboprop's propellers hold the trim's steady state in flight (the N1 reset is
    removed): after 10 s of unforced flight the trim evaluated again gives the trim's thrust
    within the 1 % share, so validate's engine check says nothing; propeller_rpms reads
    each engine's propeller-rpm property (two engines, exactly)."""
    from jsblin.trim import trim
    from jsblin.diagnosis import engine_history

    s = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    tp = trim(s)
    s.simulate(tp.x, np.tile(tp.u, (1201, 1)))
    assert engine_history(s, tp) == ""
    assert s.propeller_rpms() == [s.get_property(f"propulsion/engine[{i}]/propeller-rpm") for i in range(2)]
