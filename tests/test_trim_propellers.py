"""Trim: a propeller whose RPM is not steady at the trim fails it; a steady one changes nothing.

Sources: the survey's C130 and pogo-jsbsim (a jet-type turbine_engine driving an FGPropeller:
FGTurbine passes its thrust, lbf, as the propeller's shaft power, ft lbf/s, so the RPM runs
down in flight while a zero-dt evaluation leaves it), FGPropeller::Calculate (the RPM
integrates excess torque / Ixx over TotalDeltaT). Independent checks: the session itself
flown from the state, and the trim with the check removed.
"""

from __future__ import annotations

import numpy as np
import pytest

import jsblin.trim as trim_module
from jsblin.errors import TrimError
from jsblin.trim import RPM_RATE_TOL_PER_S, trim


def _session(root, name, **cond):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, r = resolve_config(name, root)
    return Session(config, r, explicit_condition(config.name, gamma_deg=None, mach=None, **cond), "on")


def test_windmilling_propeller_is_not_a_trim(test_root):
    """jsblin-windmill at 5000 ft, 100 kt after JSBSim's FGTrim (trim's fallback, which left the
    C130 its 1361 rpm): the check raises on the RPM axis, and the session itself flown 0.5 s
    from that state leaves or moves the evaluations' RPM by more than the tolerance (1e-3/s) allows, 100 times over."""
    s = _session(test_root, "jsblin-windmill", altitude_ft=5000.0, vc_kt=100.0)
    u = np.zeros(len(s.controls))
    u[s.throttle_index] = 0.6
    s.jsbsim_trim_seed(s.true_airspeed_m_s(vc_kt=100.0), 0.0, u)
    x = s.read_state()
    rpm0 = s.propeller_rpms()[0]
    assert rpm0 > 100.0  # the propeller turns: FGTrim's steady-state solves left it there
    with pytest.raises(TrimError) as err:
        trim_module._check_propellers_steady(s, x, u)
    message = str(err.value)
    assert err.value.axis == "rpm_dot"
    assert "\n" not in message and "propeller is not at a steady RPM" in message, message
    n = int(round(0.5 / s.dt_s)) + 1
    _, rpm = s.simulate_recording(x, np.tile(u, (n, 1)), ("propulsion/engine[0]/propeller-rpm",))
    # The flight does not even start at the evaluations' RPM (no fixed point of the
    # steady-state solve), or runs away from it.
    moved = max(abs(rpm[-1, 0] - rpm[0, 0]), abs(rpm[0, 0] - rpm0))
    relative = moved / 0.5 / max(abs(rpm[:, 0]).max(), rpm0)
    assert relative > 100.0 * RPM_RATE_TOL_PER_S, relative


def test_steady_turboprop_trims_unchanged(test_root, monkeypatch):
    """jsblin-turboprop at 5000 ft, 100 kt (FGTurboProp, steady RPM: 4e-8/s measured): the
    trim with the RPM check equals, bit for bit, the trim with the check removed."""
    s = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    checked = trim(s, strict=True)
    monkeypatch.setattr(trim_module, "_check_propellers_steady", lambda session, x, u: None)
    s2 = _session(test_root, "jsblin-turboprop", altitude_ft=5000.0, vc_kt=100.0)
    plain = trim(s2, strict=True)
    for a, b in ((checked.x, plain.x), (checked.u, plain.u), (checked.xdot, plain.xdot),
                 (np.array(checked.thrust_n), np.array(plain.thrust_n))):
        assert np.array_equal(a, b), (a, b)
    flights = s.propeller_rpm_flight(checked.x, checked.u)
    assert len(flights) == 2 and all(f.relative_rate_per_s <= RPM_RATE_TOL_PER_S for f in flights)
