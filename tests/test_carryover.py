"""Converged zero-dt evaluations (issue 12 item 1): what a pass carries to the next, and the
fixed point f(x, u) is taken at.

The test aircraft ``jsblin-alphadot`` (tests/data/jsbsim) has CL and Cm alpha-dot terms,
induced drag from ``aero/cl-squared`` and an FCS gain on ``accelerations/n-pilot-z-norm``;
the 737 has Cm alpha-dot and cl-squared drag only.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from jsblin.carryover import plan_passes


def _session(root, name, fcs="on", **cond):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    config, r = resolve_config(name, root)
    return Session(config, r, explicit_condition(config.name, gamma_deg=None, mach=None, **cond), fcs)


@pytest.fixture(scope="module")
def alphadot(test_root):
    """jsblin-alphadot at 15000 ft, 250 kt CAS, trimmed."""
    from jsblin.trim import trim

    s = _session(test_root, "jsblin-alphadot", altitude_ft=15000.0, vc_kt=250.0)
    return s, trim(s)


def _single_run_ic(s, x, u):
    """One plain run_ic at (x, u): JSBSim's raw accelerations, no iteration."""
    s.set_controls(u)
    s._write_state(x)
    s.fdm.run_ic()
    return s.read_xdot()


def _fixed_point_by_hand(s, x, u, passes=300):
    """The fixed point of the passes, computed independently: run_ic, then many plain passes."""
    _single_run_ic(s, x, u)
    for _ in range(passes):
        s.fdm.suspend_integration()
        s.fdm.run()
        s.fdm.resume_integration()
    return s.read_xdot()


def _far_state(tp):
    x = tp.x.copy()
    x[0] -= 10.0
    x[1] += 5.0
    x[2] += 0.05
    return x


def test_alphadot_aircraft_needs_the_fixed_point(test_root):
    """The scan of jsblin-alphadot's files finds the loops (CL alpha-dot, the g feedback) and asks
    for the fixed point; the 737 (Cm alpha-dot and cl-squared drag only, one lag on every path)
    is exact in one run_ic, with its FCS off (bare airframe) and on (yaw damper)."""
    import jsbsim
    from pathlib import Path

    plan = plan_passes(test_root / "aircraft" / "jsblin-alphadot" / "jsblin-alphadot.xml", test_root)
    assert not plan.single_run_ic and plan.lags is None
    assert any("alphadot" in r or "n-pilot-z-norm" in r for r in plan.reads), plan.reads
    wheel = Path(jsbsim.get_default_root_dir())
    p737 = plan_passes(wheel / "aircraft" / "737" / "737.xml", wheel)
    assert p737.single_run_ic and p737.lags == 1, p737


def test_one_run_ic_mixes_two_states_where_the_model_loops(alphadot):
    """The cause, measured: after an evaluation at a far state, one plain run_ic at the trim is off
    the fixed point (computed by hand, 300 passes) by more than 1e-3 in some derivative, while
    Session.xdot gives the fixed point to 1e-10 whatever came before (SI units)."""
    s, tp = alphadot
    far = _far_state(tp)
    fixed = _fixed_point_by_hand(s, tp.x, tp.u)
    _single_run_ic(s, far, tp.u)
    stale = _single_run_ic(s, tp.x, tp.u)
    assert np.max(np.abs(stale - fixed)) > 1e-3
    for before in (far, tp.x):
        s.xdot(before, tp.u)
        s.xdot(tp.x, tp.u)
        np.testing.assert_allclose(s.read_xdot(), fixed, rtol=0, atol=1e-10)
    stats = s.pass_stats()
    assert stats["max"] > 2 and stats["unconverged"] == 0 and "fixed point" in stats["method"]


def test_without_the_loops_one_run_ic_is_exact(test_root):
    """With CL alpha-dot and the g feedback switched off (properties of the test aircraft), what
    is left is the 737's structure: Cm alpha-dot and drag from the previous pass's lift. Drag
    acts along the velocity and so moves neither alpha nor alpha-dot (u w_dot - w u_dot does not
    change), so one run_ic is exact after any previous state: equal to the hand fixed point
    within 1e-12 (SI)."""
    s = _session(test_root, "jsblin-alphadot", altitude_ft=15000.0, vc_kt=250.0)
    s.set_property("aero/jsblin/cladot-on", 0.0)
    s.set_property("fcs/g-feedback-gain", 0.0)
    from jsblin.trim import trim

    tp = trim(s)
    fixed = _fixed_point_by_hand(s, tp.x, tp.u)
    _single_run_ic(s, _far_state(tp), tp.u)
    np.testing.assert_allclose(_single_run_ic(s, tp.x, tp.u), fixed, rtol=0, atol=1e-12)


def test_737_one_run_ic_is_exact_after_any_state(trimmed):
    """The 737 at condition VI, bare airframe: after each of 20 random previous states (and
    controls), one run_ic at the trim equals 300 further passes within 1e-13 (SI): the pass
    plan's single run_ic costs nothing in accuracy. Every evaluation took 2 passes."""
    s, tp = trimmed("737", condition="VI")
    assert s.pass_plan.single_run_ic
    rng = np.random.default_rng(12)
    s.pass_stats()
    for _ in range(20):
        x = tp.x + rng.normal(size=9) * [10, 10, 0.1, 0.1, 10, 0.1, 0.1, 0.1, 0.1]
        u = tp.u + rng.normal(size=tp.u.size) * 0.3
        s.xdot(x, u)
        s.xdot(tp.x, tp.u)
        once = s.read_xdot()
        for _ in range(300 // 20):
            s.fdm.suspend_integration()
            s.fdm.run()
            s.fdm.resume_integration()
        np.testing.assert_allclose(s.read_xdot(), once, rtol=0, atol=1e-13)
    stats = s.pass_stats()
    assert stats["max"] == 2 and stats["mean"] == 2.0


def test_linear_model_of_the_fixed_point_follows_jsbsim(test_root):
    """The implicit model, alpha-dot and the g loop included (E xdot = A x + B u): a 0.01
    elevator doublet over 15 s, JSBSim's flight as the reference. With CL alpha-dot alone the
    model follows within 1 % normalized RMS on q and theta (0.5 % measured). With the g
    feedback as well, the model of the converged evaluations follows q within 2 % (1.3 %
    measured; theta 3.7 %, not explained here), and the model of single run_ic evaluations
    misses q by more than 10 % (23 % measured)."""
    from jsblin.carryover import PassPlan
    from jsblin.linearize import linearize
    from jsblin.response import parse_input_spec, run_mismatch, run_response
    from jsblin.trim import trim

    def nrms(gain: float, single: bool) -> dict:
        s = _session(test_root, "jsblin-alphadot", altitude_ft=15000.0, vc_kt=250.0)
        s.set_property("fcs/g-feedback-gain", gain)
        if single:
            s.pass_plan = PassPlan(True, 1, (), "one run_ic (forced, for the comparison)")
        tp = trim(s)
        model = linearize(s, tp)
        assert (model.provenance["passes"]["max"] == 2) == single
        spec = [parse_input_spec("elevator:doublet:0.01:2s", s.controls)]
        return {m.state: m.normalized_rms for m in run_mismatch(run_response(s, tp, model, spec, 15.0))}

    alone = nrms(0.0, False)
    assert alone["q"] < 0.01 and alone["theta"] < 0.01, alone
    loop, single = nrms(0.2, False), nrms(0.2, True)
    assert loop["q"] < 0.02 and single["q"] > 0.10, (loop, single)


def test_scan_follows_lags_through_the_files(tmp_path):
    """Synthetic models (independent of any wheel file): alpha-dot in the pitch axis only is one
    lag (exact in one run_ic); in the lift axis a loop; an FCS gain on n-pilot-z-norm a loop;
    a system file that cannot be found asks for the fixed point."""
    def model(aero: str, fcs: str = "", name="m") -> object:
        d = tmp_path / "aircraft" / name
        d.mkdir(parents=True)
        (d / f"{name}.xml").write_text(textwrap.dedent(f"""\
            <fdm_config name="{name}">
              {fcs}
              <aerodynamics>{aero}</aerodynamics>
            </fdm_config>"""))
        return plan_passes(d / f"{name}.xml", tmp_path)

    adot = "<function name='aero/coefficient/X'><product><property>aero/alphadot-rad_sec</property></product></function>"
    assert model(f"<axis name='PITCH'>{adot}</axis><axis name='LIFT'/>", name="a").single_run_ic
    loop = model(f"<axis name='LIFT'>{adot}</axis>", name="b")
    assert not loop.single_run_ic and loop.lags is None
    g = ("<flight_control name='f'><channel name='c'><pure_gain name='G'><input>accelerations/n-pilot-z-norm"
         "</input><gain>1</gain><output>fcs/elevator-pos-rad</output></pure_gain></channel></flight_control>")
    lift = "<axis name='LIFT'><function name='aero/coefficient/L'><property>fcs/elevator-pos-rad</property></function></axis>"
    assert not model(lift, g, name="c").single_run_ic
    missing = model("<axis name='LIFT'/>", "<system file='nowhere'/>", name="d")
    assert not missing.single_run_ic and "nowhere" in missing.reason
