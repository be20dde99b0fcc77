"""Session: no sockets, no silently created properties, and f(x, u) without memory.

Sources: issue 2 items 3-4 and DESIGN.md ("The stock aircraft/737/737.xml ends with
<input port="5137"/> ... Loading it as-is opens them"; "a misspelt property name ... is
created"; f(x, u) by run_ic "reproduces the trim accelerations to 1e-13").
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from jsblin.aircraft import named_condition, resolve_config
from jsblin.errors import PropertyError
from jsblin.session import Session

psutil = pytest.importorskip("psutil")


def _inet_sockets() -> set:
    proc = psutil.Process()
    conns = proc.net_connections(kind="inet") if hasattr(proc, "net_connections") else proc.connections(kind="inet")
    return {(c.fd, c.type, c.laddr, c.status) for c in conns}


def test_loading_through_jsblin_opens_no_socket():
    """Loading the 737 through jsblin (both FCS variants, a fresh runtime copy each) and
    evaluating it opens no inet socket at all, listening or not, in this process."""
    config, root = resolve_config("737")
    before = _inet_sockets()
    sessions = [Session(config, root, named_condition(config, "II", cg="0.2"), fcs) for fcs in ("off", "on")]
    for s in sessions:
        s.fdm.run_ic()
        s.fdm.run()
    after = _inet_sockets()
    assert after - before == set(), f"new sockets: {after - before}"


_CONTROL = textwrap.dedent("""
    import json, socket, jsbsim, psutil
    probe = socket.socket()
    try:
        probe.bind(("", 5137))
    except OSError:
        print(json.dumps("busy")); raise SystemExit
    probe.close()
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_model("737")
    fdm.run_ic()  # JSBSim opens its <input> sockets here, not in load_model
    proc = psutil.Process()
    conns = proc.net_connections(kind="inet") if hasattr(proc, "net_connections") else proc.connections(kind="inet")
    print(json.dumps({"listen": sorted(c.laddr.port for c in conns if c.status == psutil.CONN_LISTEN),
                      "all": sorted(c.laddr.port for c in conns)}))
""")


def test_control_stock_737_opens_port_5137():
    """Control that makes the check above able to fail: loading the STOCK installed 737.xml
    with a plain jsbsim.FGFDMExec and running it once (run_ic, as Session does on loading)
    listens on TCP 5137 and binds 5139 (in a subprocess, so the ports are released when it
    exits). Skipped if something else holds 5137 already."""
    out = subprocess.run([sys.executable, "-c", _CONTROL], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    ports = json.loads(out.stdout.strip().splitlines()[-1])
    if ports == "busy":
        pytest.skip("port 5137 is in use by another process")
    assert 5137 in ports["listen"] and 5139 in ports["all"], ports


def test_writing_a_missing_property_raises_and_creates_nothing(trimmed):
    """set_property / get_property of a name the model lacks raise PropertyError and the
    name is not created; the control shows plain JSBSim would have created it silently."""
    s, _ = trimmed("737", condition="VI")
    name = "fcs/elevator-cmd-norn"  # misspelt
    with pytest.raises(PropertyError, match="elevator-cmd-norn"):
        s.set_property(name, 0.3)
    with pytest.raises(PropertyError):
        s.get_property(name)
    assert not s.has_property(name)
    assert s.has_property("fcs/elevator-cmd-norm")


def test_plain_jsbsim_creates_a_misspelt_property(plain_fdm, trimmed):
    """Control for the test above (DESIGN.md): plain JSBSim takes fdm[name] = v for a
    misspelt name without complaint and the name then exists."""
    s, _ = trimmed("737", condition="VI")
    fdm = plain_fdm(s.runtime)
    pm = fdm.get_property_manager()
    assert not pm.hasNode("fcs/elevator-cmd-norn")
    fdm["fcs/elevator-cmd-norn"] = 0.3
    assert pm.hasNode("fcs/elevator-cmd-norn")


def test_xdot_at_the_trim_is_the_trim_residual(trimmed):
    """f(x_trim, u_trim) reproduces the trim's xdot and its six residuals to 1e-12 SI
    (DESIGN.md measured 1e-13), at a flaps-down, gear-down condition and a clean one."""
    rows = {"u_dot": 0, "w_dot": 1, "q_dot": 2, "v_dot": 4, "p_dot": 5, "r_dot": 6}
    for cond in ("I", "VI"):
        s, tp = trimmed("737", condition=cond)
        xd = s.xdot(tp.x, tp.u)
        np.testing.assert_allclose(xd, tp.xdot, rtol=0, atol=1e-12)
        for name, i in rows.items():
            assert xd[i] == pytest.approx(tp.residuals[name], abs=1e-12)


def test_xdot_does_not_depend_on_the_previous_evaluation(trimmed):
    """Evaluate A, B, B, A with B far from A in every state and control (speedbrake too, a
    kinematic part): the two B results are identical and so are the two A results, to
    1e-12 in every derivative and 1e-9 N in the thrust."""
    s, tp = trimmed("737", condition="VI")
    xa, ua = tp.x.copy(), tp.u.copy()
    xb = xa + np.array([3.0, 1.5, 0.02, 0.01, 2.0, 0.03, 0.02, 0.05, 0.1])
    ub = ua + np.array([0.05, 1.0, 0.5, -0.7, 0.2])
    ea1 = s.evaluate(xa, ua)
    eb1 = s.evaluate(xb, ub)
    eb2 = s.evaluate(xb, ub)
    ea2 = s.evaluate(xa, ua)
    assert np.max(np.abs(eb1[:9] - ea1[:9])) > 0.1  # B is far from A: the check can fail
    np.testing.assert_allclose(eb2[:9], eb1[:9], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ea2[:9], ea1[:9], rtol=0, atol=1e-12)
    assert abs(eb2[9] - eb1[9]) < 1e-9 and abs(ea2[9] - ea1[9]) < 1e-9
    # Each control alone, stepped and back: no control leaves a trace in the next call.
    for k in range(ua.size):
        u = ua.copy()
        u[k] += 0.2 * (s.controls[k].max - s.controls[k].min)
        s.evaluate(xa, u)
        np.testing.assert_allclose(s.evaluate(xa, ua)[:9], ea1[:9], rtol=0, atol=1e-12,
                                   err_msg=s.controls[k].name)


def test_simulate_starts_at_x0_and_holds_the_trim(fresh_trimmed):
    """simulate from the trim with the trim controls: row 0 is x0 (1e-9), and after 2 s at
    120 Hz u, w stay within 0.01 m/s and theta within 1e-4 rad (a trim to 1e-6 m/s^2 drifts
    about 2e-6 m/s in 2 s; the margin is for the engines' spool and fuel burn)."""
    s, tp = fresh_trimmed("737", condition="VI")
    out = s.simulate(tp.x, np.tile(tp.u, (241, 1)))
    assert out.shape == (241, 9)
    np.testing.assert_allclose(out[0], tp.x, rtol=0, atol=1e-9)
    assert np.max(np.abs(out[-1, [0, 1, 4]] - tp.x[[0, 1, 4]])) < 0.01
    assert abs(out[-1, 3] - tp.x[3]) < 1e-4
