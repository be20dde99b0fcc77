"""jsblin.validate: small inputs on every axis, linear against JSBSim, with a verdict.

The 737 at TM-78710 Table VI condition VI (c.g. fwd, bare airframe) is the reference
case: its 0.5 deg elevator doublet follows JSBSim within 0.7 % on q and theta (issue 5,
README). One validation of it is shared by the module; tests that need a wrong model
fly one axis only.
"""

from __future__ import annotations

import argparse
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from jsblin.response import mismatch, parse_input_spec, run_mismatch, run_response
from jsblin.validate import AXES, plan_inputs, validate

_ELEVATOR_RAD = 0.3  # 737.xml: elevator command +-1 -> +-0.3 rad
_SURFACE_RAD = 0.35  # aileron and rudder +-1 -> +-0.35 rad


def _vi_args(**over) -> argparse.Namespace:
    ns = dict(aircraft="737", condition="VI", cg=None, altitude_ft=None, mach=None, vc_kts=None, gamma_deg=None,
              hold="mach", strict=False, root=None, fcs=None)
    ns.update(over)
    return argparse.Namespace(**ns)


@pytest.fixture(scope="module")
def vi():
    """A session of its own (validation flies JSBSim), the trim, the 5-point model and its validation."""
    from jsblin.cli._common import load_trimmed
    from jsblin.linearize import linearize

    session, tp = load_trimmed(_vi_args())
    model = linearize(session, tp)
    return session, tp, model, validate(session, tp, model)


def test_737_vi_elevator_passes_with_run_responses_own_numbers(vi):
    """Condition VI: the elevator axis passes (q, theta under the 2 % bound; the README's 0.7 %
    doublet is the same size), and every state's figures equal run_response's own mismatch of
    the same input, flown first in a fresh session as validate flies it, within 1e-12."""
    from jsblin.cli._common import load_trimmed
    from jsblin.linearize import linearize

    *_, v = vi
    axis = v.axis("elevator")
    assert axis.verdict == "pass", axis.reasons
    assert axis.plan.states == ("q", "theta") and axis.plan.bound == 0.02
    # A JSBSim run leaves state behind (engines, filters, alpha-dot), so the comparison is with
    # the same input as the first run of a session of its own, as the elevator is in validate.
    session, tp = load_trimmed(_vi_args())
    model = linearize(session, tp)
    spec = [parse_input_spec(axis.plan.spec, session.controls)]
    own = {m.state: m for m in run_mismatch(run_response(session, tp, model, spec, 15.0))}
    for m in axis.mismatch:
        for key in ("rms", "peak", "excursion", "normalized_rms"):
            assert getattr(m, key) == pytest.approx(getattr(own[m.state], key), rel=1e-12, abs=1e-15), (m.state, key)
    assert axis.normalized_rms("q") < 0.01 and axis.normalized_rms("theta") < 0.01


def test_737_vi_inputs_are_sized_by_travel_and_mode(vi):
    """The plan (validate's docstring): elevator 1.5 % of its +-0.3 rad travel, aileron and rudder
    2.5 % of +-0.35 rad, throttle +5 %; the elevator doublet's half-width is 2.331 / omega of the
    short period, omega from numpy's eigenvalues of A (the complex pair of largest modulus in
    the longitudinal block); inputs begin at 1 s. Tolerance 1e-9 relative."""
    session, tp, model, v = vi
    assert tuple(a.plan.axis for a in v.axes) == AXES
    deg = math.degrees
    want = {"elevator": 0.015 * 2 * deg(_ELEVATOR_RAD), "aileron": 0.025 * 2 * deg(_SURFACE_RAD),
            "rudder": 0.025 * 2 * deg(_SURFACE_RAD), "throttle": 0.05}
    for name, amp in want.items():
        assert v.axis(name).plan.amplitude == pytest.approx(amp, rel=1e-9), name
        assert v.axis(name).plan.start_s == 1.0
    lam = np.linalg.eigvals(model.A[:4, :4])
    pair = max((x for x in lam if x.imag > 0), key=abs)
    assert v.axis("elevator").plan.duration_s == pytest.approx(2 * 2.331 / abs(pair), rel=1e-9)


def test_validation_document_and_csv_carry_the_same_numbers(vi):
    """to_dict() is strict JSON (no NaN) whose per-state figures are the mismatch objects' own,
    and the CSV has one row per axis and state with the same normalized RMS (to its 6 digits)."""
    *_, v = vi
    doc = json.loads(json.dumps(v.to_dict(), allow_nan=False))
    assert doc["verdict"] == v.verdict and [a["axis"] for a in doc["axes"]] == list(AXES)
    rows = v.csv().splitlines()
    assert len(rows) == 1 + len(AXES) * len(v.states)
    header = rows[0].split(",")
    by_key = {(r.split(",")[0], r.split(",")[2]): r.split(",") for r in rows[1:]}
    for a, d in zip(v.axes, doc["axes"]):
        for m, dm in zip(a.mismatch, d["mismatch"]):
            assert dm["normalized_rms"] == m.normalized_rms and dm["judged"] == (m.state in a.plan.states)
            cell = float(by_key[(a.plan.axis, m.state)][header.index("normalized_rms")])
            assert cell == pytest.approx(m.normalized_rms, rel=1e-5)


def test_a_sign_error_in_a_fails_with_a_reason(vi):
    """A deliberately wrong model: M_q (A[q_dot, q]) with its sign flipped makes the pitch damping
    an instability, so the elevator doublet cannot follow: the verdict is a fail, the reason names
    the bound, and the half-amplitude run shows the mismatch does not shrink with the amplitude
    (a wrong slope, not JSBSim's nonlinearity): its ratio within 10 % of 1."""
    session, tp, model, _ = vi
    i = model.states.index("q")
    A = model.A.copy()
    A[i, i] = -A[i, i]
    v = validate(session, tp, replace(model, A=A), axes=("elevator",))
    axis = v.axis("elevator")
    assert v.verdict == "fail" and axis.verdict == "fail"
    assert axis.worst_normalized_rms > 0.02
    assert any("over the 2.00 % bound" in r for r in axis.reasons)
    assert any("does not shrink with the amplitude" in r for r in axis.reasons), axis.reasons
    s = axis.worst_state
    assert axis.half_amplitude_normalized_rms[s] / axis.worst_normalized_rms == pytest.approx(1.0, rel=0.1)


def test_a_kink_at_the_trim_is_named_not_linearizable(vi):
    """A failing axis whose column the Jacobian records as kinked at the trim (contract item 1:
    provenance["columns"][name]["kink_at_trim"]) gets the verdict "not linearizable" and says so
    in those words; the same record on a passing axis changes nothing, and a kink in a state of
    the other motion (v, for the elevator) does not make it not linearizable."""
    session, tp, model, _ = vi
    i = model.states.index("q")
    A = model.A.copy()
    A[i, i] = -A[i, i]
    record = {"base_step": 0.1, "step": 0.1, "formula": "central-5", "reason": "", "kink_at_trim": True,
              "left_slope_max_rel_diff": 0.5}
    prov = dict(model.provenance, columns={"elevator": record, "q": dict(record, kink_at_trim=False)})
    bad = validate(session, tp, replace(model, A=A, provenance=prov), axes=("elevator",), diagnose=False)
    assert bad.verdict == "not linearizable" and bad.axis("elevator").verdict == "not linearizable"
    assert "not linearizable at this point: kink exactly at the trim in elevator" in bad.axis("elevator").reasons
    good = validate(session, tp, replace(model, provenance=prov), axes=("elevator",), diagnose=False)
    assert good.axis("elevator").verdict == "pass" and good.axis("elevator").reasons == ()
    # a kink in a lateral column says nothing about the elevator's failure
    lateral = dict(model.provenance, columns={"v": record})
    other = validate(session, tp, replace(model, A=A, provenance=lateral), axes=("elevator",), diagnose=False)
    assert other.axis("elevator").verdict == "fail"


def test_progress_hears_each_axis_before_it_is_flown(vi):
    """validate's progress callback is called once per axis asked, in plan order, before its flight
    (the CLI's progress line), and the axes flown are those asked."""
    session, tp, model, _ = vi
    heard = []
    v = validate(session, tp, model, axes=("elevator", "rudder"), diagnose=False, progress=lambda *a: heard.append(a))
    assert heard == [(0, 2, "elevator"), (1, 2, "rudder")]
    assert [a.plan.axis for a in v.axes] == ["elevator", "rudder"]


def test_a_control_without_effect_is_not_flown(vi):
    """A control whose column of B is zero (an axis the aircraft lacks) is "not flown" with its
    reason, and does not count against the overall verdict."""
    session, tp, model, _ = vi
    j = model.inputs.index("rudder")
    B = model.B.copy()
    B[:, j] = 0.0
    plans = {p.axis: p for p in plan_inputs(session.controls, tp.u, replace(model, B=B))}
    assert plans["rudder"].skip.startswith("rudder has no effect")
    v = validate(session, tp, replace(model, B=B), axes=("elevator", "rudder"))
    assert v.axis("rudder").verdict == "not flown" and v.verdict == "pass"


def test_step_diagnosis_flies_the_model_as_jsbsim_integrates(vi):
    """The step comparison of a failing axis is the linear model stepped by JSBSim's own schemes
    (timestep.jsbsim_scheme_response, itself checked against independent Euler and AB2 loops in
    test_timestep) about the same unforced run, within 1e-12 (the mismatch is response.mismatch)."""
    from jsblin.response import to_model_inputs
    from jsblin.timestep import jsbsim_scheme_response

    session, tp, model, _ = vi
    i = model.states.index("q")
    A = model.A.copy()
    A[i, i] = -A[i, i]
    wrong = replace(model, A=A)
    v = validate(session, tp, wrong, axes=("elevator",))
    run = v.axis("elevator").run
    dx = jsbsim_scheme_response(wrong, to_model_inputs(wrong, session.controls, run.du), run.dt_s)
    mm = {m.state: m.normalized_rms for m in mismatch(run.t_s, run.x_nonlinear, run.x_reference + dx, run.states,
                                                        x_ref=run.x_reference)}
    assert v.axis("elevator").jsbsim_scheme_normalized_rms
    for s, value in v.axis("elevator").jsbsim_scheme_normalized_rms.items():
        assert value == pytest.approx(mm[s], rel=1e-12)


def test_figure_has_a_panel_per_axis_with_the_runs_perturbations(vi):
    """plot_validation: per flown axis, nonlinear and linear lines of each judged state, drawn as
    the move from JSBSim's unforced run (exactly the run's arrays)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsblin.plots import plot_validation

    *_, v = vi
    artists = plot_validation(v)
    try:
        for a in v.axes:
            lines = artists[a.plan.axis]
            assert len(lines) == 2 * len(a.plan.states)
            j = a.run.states.index(a.plan.states[0])
            np.testing.assert_array_equal(lines[0].get_ydata(), a.run.x_nonlinear[:, j] - a.run.x_reference[:, j])
            np.testing.assert_array_equal(lines[1].get_ydata(), a.run.x_linear[:, j] - a.run.x_reference[:, j])
    finally:
        plt.close(artists["title"][0].figure)


class _NoModes:
    def get(self, name):
        return None


class _Stub:
    inputs = ("aileron",)
    B = np.ones((9, 1))
    provenance: dict = {}


@pytest.mark.parametrize("trim_value, want", [
    (0.02, 0.9 * 0.02),    # 0.018 keeps more than a third of 0.05: cut short of neutral
    (-0.03, 0.9 * 0.03),   # either side of neutral
    (0.01, 0.05),          # 0.009 would be under a third: the doublet crosses neutral as planned
    (0.0, 0.05),           # trimmed at neutral: nothing to stay off
    (0.2, 0.05),           # far from neutral: the planned 2.5 % of the travel
    (0.96, 0.9 * 0.04),    # near the end of the travel: 90 % of the room left
])
def test_doublet_amplitude_stays_off_neutral_and_inside_the_travel(trim_value, want):
    """Plan rules of the validate docstring, on a +-1 aileron (planned 2.5 % of the travel, 0.05):
    the amplitudes computed by hand above, to 1e-12; a 1 s default half-width when the roll
    mode is not found."""
    from jsblin.aircraft import Control

    ail = Control("aileron", ("fcs/aileron-cmd-norm",), "norm", 1.0, -1.0, 1.0)
    (plan,) = plan_inputs([ail], [trim_value], _Stub, mode_table=_NoModes())
    assert plan.amplitude == pytest.approx(want, rel=1e-12) and plan.duration_s == 2.0 and not plan.skip


def test_doublet_at_the_end_of_the_travel_is_not_flown():
    """A surface trimmed within a third of the planned amplitude of its stop is not flown, and says why."""
    from jsblin.aircraft import Control

    ail = Control("aileron", ("fcs/aileron-cmd-norm",), "norm", 1.0, -1.0, 1.0)
    (plan,) = plan_inputs([ail], [0.99], _Stub, mode_table=_NoModes())
    assert plan.skip.startswith("aileron trims at 0.99 norm, at the end of its travel")


def test_hysteresis_is_found_on_the_axis_actuator(tmp_path):
    """_hysteresis reads the model's files: an elevator actuator with a 0.05 rad hysteresis_width is
    found for the elevator (by name), not for the rudder; an actuator without one is not listed."""
    from types import SimpleNamespace

    from jsblin.diagnosis import hysteresis_widths

    folder = tmp_path / "aircraft" / "toy"
    (folder / "Systems").mkdir(parents=True)
    (folder / "toy.xml").write_text(
        "<fdm_config><flight_control><channel name='Pitch'>"
        "<actuator name='fcs/elevator-actuator'><input>fcs/elevator-cmd-norm</input>"
        "<hysteresis_width> 0.05 </hysteresis_width><output>fcs/elevator-pos-rad</output></actuator>"
        "</channel></flight_control></fdm_config>", encoding="utf-8")
    (folder / "Systems" / "yaw.xml").write_text(
        "<system><channel name='Yaw'><actuator name='fcs/rudder-actuator'><input>x</input>"
        "<lag>10</lag></actuator></channel></system>", encoding="utf-8")
    session = SimpleNamespace(runtime=SimpleNamespace(root=tmp_path, model="toy"))
    assert hysteresis_widths(session, "elevator") == [("fcs/elevator-actuator", 0.05)]
    assert hysteresis_widths(session, "rudder") == []


def test_737_vi_rudder_follows_at_the_step_the_rule_chooses(vi):
    """Condition VI: at JSBSim's 1/120 s the rudder's r misses by 2.61 %, and the rule, checking that
    step, predicts JSBSim's own integration error on the linear model at 2.77 % (within 0.5 % of the
    miss: the rest is the linearization's 0.24 %). validation_session reloads at 1/1920 s (1/120 s
    halved four times, to 1e-15), the new trim is the old one exactly (the zero-dt trim does not
    depend on the step), and there the rudder passes with r under 0.5 % (0.25 % measured)."""
    from jsblin.validate import validation_session

    session, tp, model, v120 = vi
    assert not v120.step.ok and v120.step.given
    predicted = {(e, s): val for e, s, val, _ in v120.step.integration_error}[("rudder doublet", "r")]
    assert abs(predicted - v120.axis("rudder").normalized_rms("r")) < 0.005
    flight, ftp, step = validation_session(session, tp, model)
    assert step.ok and not step.given and step.dt_s == pytest.approx(1 / 1920, rel=1e-15)
    assert flight is not session and flight.dt_s == step.dt_s
    np.testing.assert_array_equal(ftp.x, tp.x)
    np.testing.assert_array_equal(ftp.u, tp.u)
    v = validate(flight, ftp, model, axes=("rudder",), step=step)
    assert v.dt_s == step.dt_s and v.to_dict()["step"]["dt_s"] == step.dt_s
    assert v.axis("rudder").verdict == "pass" and v.axis("rudder").normalized_rms("r") < 0.005


def _diverging_case(growth_per_s: float, miss: float = 0.0):
    """A run whose phi (and p) grow as exp(growth t) from the end of a 1 s doublet at 1 s:
    linear exactly, JSBSim saturating at pi (pi tanh(x / pi), within 0.1 % of x below 0.25 rad),
    times (1 + miss); A diagonal with the growth on phi and -1 elsewhere."""
    from types import SimpleNamespace

    from jsblin.validate import AxisPlan

    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    t = np.arange(0.0, 15.0 + 1e-9, 0.01)
    grow = np.where(t > 2.0, 1e-3 * np.exp(abs(growth_per_s) * (t - 2.0)), 1e-3 * np.clip(t - 1.0, 0.0, 1.0))
    x_lin = np.zeros((t.size, 9))
    x_lin[:, 7] = grow
    x_lin[:, 5] = abs(growth_per_s) * grow
    x_nl = np.pi * np.tanh(x_lin / np.pi) * (1.0 + miss)
    run = SimpleNamespace(t_s=t, states=states, state_units=("m/s",) * 2 + ("rad/s", "rad", "m/s") + ("rad/s",) * 2
                          + ("rad", "rad"), x_reference=np.zeros_like(x_lin), x_linear=x_lin, x_nonlinear=x_nl)
    A = -np.eye(9)
    A[7, 7] = growth_per_s
    model = SimpleNamespace(A=A, states=states)
    plan = AxisPlan(axis="aileron", spec="aileron:doublet:0.05:1@1", shape="doublet", amplitude=0.05, unit="norm",
                    duration_s=1.0, start_s=1.0, states=("p", "phi"), bound=0.02, why="")
    return run, model, plan, t, x_nl


def test_an_unstable_mode_that_leaves_the_linear_range_is_named():
    """Analytic case: phi grows at +0.7 1/s after the doublet and JSBSim saturates it (pi tanh).
    validate's divergence finder names the root (+0.7 1/s, doubling in ln 2 / 0.7 = 0.990 s), the
    time JSBSim's phi passes 0.25 rad (closed form, within one 0.01 s sample) and, as the model
    follows until then, says "not linearizable at this point"."""
    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import divergence

    run, model, plan, t, x_nl = _diverging_case(0.7)
    text, follows = divergence(run, model, plan, _LATERAL)
    assert follows
    assert text.startswith("not linearizable at this point: an unstable mode (A's root +0.7 1/s, doubling in 0.99 s)")
    # pi tanh(1e-3 exp(0.7 (t - 2)) / pi) = 0.25
    t_cross = 2.0 + math.log(np.pi * math.atanh(0.25 / np.pi) / 1e-3) / 0.7
    said = float(text.split("rad from the unforced run at ")[1].split(" s")[0])
    assert said == pytest.approx(t_cross, abs=0.011)


def test_a_stable_or_missed_run_is_not_called_a_divergence():
    """Analytic cases: with the root at -0.7 1/s nothing is named (no growing mode); with JSBSim 10 %
    off the model from the start the divergence is named, but not as "not linearizable" (the model
    misses before the range is left: normalized RMS about 10 %, over the 2 % bound)."""
    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import divergence

    run, model, plan, *_ = _diverging_case(-0.7)
    assert divergence(run, model, plan, _LATERAL) is None
    run, model, plan, *_ = _diverging_case(0.7, miss=0.1)
    text, follows = divergence(run, model, plan, _LATERAL)
    assert not follows
    assert text.startswith("an unstable mode") and "misses" in text


def test_a_rate_limited_rudder_is_named_with_its_measured_share(test_root):
    """The jsblin-ratelimit test aircraft (rudder through a kinematic of 1 norm per s) at 8000 ft,
    300 kt: the rudder doublet is not linearizable, and the share of the command the output misses
    is the hand count for a ramp of 1/120 norm per 1/120 s step after each of the doublet's steps
    (a, 2a, a): sum over each step h of (h - k/120) for k below 120 h, over sum |command - trim|
    (within 0.01 percentage points, the reason's rounding)."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("jsblin-ratelimit", test_root)
    s = Session(config, root, explicit_condition(config.name, altitude_ft=8000.0, vc_kt=300.0, mach=None,
                                                 gamma_deg=None), config.default_fcs)
    tp = trim(s)
    v = validate(s, tp, linearize(s, tp), axes=["rudder"])
    a = v.axis("rudder")
    assert a.verdict == "not linearizable"
    said = next(r for r in a.reasons if "rate-limited at 1 per s" in r)
    assert said.startswith("not linearizable at this point: the kinematic fcs/rudder-position")
    du = a.run.du[:, s.control_index("rudder")]
    amp = float(np.max(np.abs(du)))
    step = 1.0 / 120.0

    def missed(h: float) -> float:
        return sum(h - k * step for k in range(1, int(round(h / step))))

    share = (2 * missed(amp) + missed(2 * amp)) / float(np.sum(np.abs(du)))
    assert float(said.split("by up to ")[1].split(", ")[1].split(" %")[0]) == pytest.approx(100 * share, abs=0.01)


def test_rate_limited_parts_are_read_from_the_model_files(tmp_path):
    """_rate_limited_parts reads the model's files: a rudder kinematic of 0.4 s per half travel
    (-1..0..1: 2.5 norm per s, the slowest of its settings) whose output a PID also writes, and an
    actuator with a numeric rate_limit of 0.6; an actuator without one, and the elevator's
    kinematic, are not listed for the rudder (hand-read from the toy file)."""
    from types import SimpleNamespace

    from jsblin.diagnosis import rate_limited_parts

    folder = tmp_path / "aircraft" / "toy"
    folder.mkdir(parents=True)
    (folder / "toy.xml").write_text(
        "<fdm_config><flight_control><channel name='Yaw'>"
        "<pid name='fcs/yaw-pid'><input>fcs/yaw-error</input><kp>0.1</kp><output>fcs/rudder-pos-norm</output></pid>"
        "<kinematic name='rudder position'><input>-fcs/yaw-sum</input><traverse>"
        "<setting><position>-1</position><time>0</time></setting>"
        "<setting><position>0</position><time>0.4</time></setting>"
        "<setting><position>1</position><time>0.3</time></setting></traverse>"
        "<output>fcs/rudder-pos-norm</output></kinematic>"
        "<actuator name='fcs/rudder-actuator'><input>fcs/rudder-pos-norm</input><rate_limit>0.6</rate_limit>"
        "</actuator><actuator name='fcs/rudder-lag'><input>x</input><lag>10</lag></actuator>"
        "<kinematic name='fcs/elevator-position'><input>fcs/elevator-cmd-norm</input><traverse>"
        "<setting><position>-1</position><time>0</time></setting><setting><position>1</position><time>1</time>"
        "</setting></traverse></kinematic>"
        "</channel></flight_control></fdm_config>", encoding="utf-8")
    session = SimpleNamespace(runtime=SimpleNamespace(root=tmp_path, model="toy"))
    parts = {p["name"]: p for p in rate_limited_parts(session, "rudder")}
    assert set(parts) == {"fcs/rudder-position", "fcs/rudder-actuator"}
    kin = parts["fcs/rudder-position"]
    assert kin["rate"] == pytest.approx(2.5) and kin["sign"] == -1.0 and kin["input"] == "fcs/yaw-sum"
    assert kin["also_written_by"] == ["fcs/yaw-pid"]
    assert parts["fcs/rudder-actuator"]["rate"] == pytest.approx(0.6)
    assert parts["fcs/rudder-actuator"]["also_written_by"] == []


def test_kinks_outside_the_axis_motion_are_found_from_the_column_records():
    """_kinks_outside on hand-made column records: a V in u_dot of the v column (slopes +0.82 and
    -0.82, the f15's abs(beta) drag) is found for the lateral axes' motion; a kink that is also in a
    lateral row (p_dot), one under 1 % of its slopes, and a longitudinal column are not."""
    from types import SimpleNamespace

    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import kinks_outside

    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    A = np.eye(9)
    B = np.zeros((9, 1))

    def rec(diff_rows, left=0.82, right=-0.82):
        lo, hi = [0.5] * 9, [0.5] * 9
        for i in diff_rows:
            lo[i], hi[i] = left, right
        return {"kink_at_trim": True, "left_slopes": lo, "right_slopes": hi}

    def model(columns):
        return SimpleNamespace(states=states, A=A, B=B, provenance={"columns": columns})

    assert kinks_outside(model({"v": rec([0])}), _LATERAL) == [("v", "u", 0.82, -0.82)]
    assert kinks_outside(model({"v": rec([0, 5])}), _LATERAL) == []
    assert kinks_outside(model({"v": rec([0], 0.82, 0.8201)}), _LATERAL) == []
    assert kinks_outside(model({"w": rec([4])}), _LATERAL) == []


def test_an_unstable_mode_is_judged_over_one_doubling_after_the_input():
    """Analytic case: phi grows at +0.2 1/s after a doublet ending at 2 s and stays far inside the
    linear range; JSBSim 0.5 % off the model throughout. The axis is judged up to one doubling
    after the input, 2 + ln 2 / 0.2 = 5.47 s (within one 0.01 s sample), where the mismatch is the
    0.5 % difference's normalized RMS, 0.005 rms(phi) / max|phi| there (within 2 %), and the reason
    names the root, its doubling time (3.47 s) and its growth over the 13 s after the input
    (e^2.6 = 13.5); JSBSim 10 % off is a miss, and nothing is named."""
    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import amplified, divergence, judged_values

    run, model, plan, *_ = _diverging_case(0.2, miss=0.005)
    assert divergence(run, model, plan, _LATERAL) is None
    why, mm, until_s = amplified(run, model, plan, _LATERAL)
    assert why.startswith("judged up to 5.47 s, one doubling time after the input: an unstable mode of the "
                          "aileron's motion (A's root +0.2 1/s, doubling in 3.47 s) grows 13.5 times")
    assert until_s == pytest.approx(2.0 + math.log(2.0) / 0.2, abs=0.011)
    # a 0.5 % difference of a signal x over the window: 0.005 rms(x) / max|x| (tanh is linear there)
    x = run.x_linear[run.t_s <= until_s + 1e-9, 7]
    assert judged_values(mm, plan.states)["phi"] == pytest.approx(0.005 * np.sqrt(np.mean(x**2)) / np.max(np.abs(x)),
                                                            rel=0.02)
    run, model, plan, *_ = _diverging_case(0.2, miss=0.1)
    assert amplified(run, model, plan, _LATERAL) is None


def test_a_wrong_unstable_root_still_fails_in_the_doubling_window():
    """Analytic case: JSBSim's phi grows at +0.2 1/s; a model whose A puts the root at +0.3 1/s
    (50 % too fast) is judged up to its own doubling after the input (2 + ln 2 / 0.3 = 4.31 s),
    where it is 2 / e^(0.2 * 2.31) - 1 = 26 % off its peak: no window pass; the same model with
    the right root follows there."""
    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import amplified

    true_run, *_ = _diverging_case(0.2)
    run, model, plan, *_ = _diverging_case(0.3)
    run.x_nonlinear = true_run.x_nonlinear
    assert amplified(run, model, plan, _LATERAL) is None
    assert amplified(true_run, _diverging_case(0.2)[1], plan, _LATERAL) is not None


def test_a_kink_near_the_trim_that_the_flight_crosses_is_named_not_linearizable(test_root):
    """jsblin-kinks (tests/data) trims 0.08 deg of alpha above its CL breakpoint at
    alpha = 0.0175 rad: the elevator doublet crosses it, and validate names it not
    linearizable, locating the kink in w at u tan(0.0175) - w_trim from the trim (within 2 %:
    the tables are piecewise linear, qbar's change with w is the rest)."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("jsblin-kinks", test_root)
    cond = explicit_condition(config.name, altitude_ft=10000.0, mach=None, vc_kt=250.0, gamma_deg=None)
    session = Session(config, root, cond, "on")
    tp = trim(session)
    model = linearize(session, tp)
    v = validate(session, tp, model, axes=("elevator",), diagnose=False)
    axis = v.axis("elevator")
    assert axis.verdict == "not linearizable"
    found = [r for r in axis.reasons if r.startswith("not linearizable at this point: kink near the trim in w at ")]
    assert found, axis.reasons
    d_m_s = float(found[0].split(" at ")[2].split(" m/s")[0])
    u, w = float(tp.x[0]), float(tp.x[1])
    assert d_m_s == pytest.approx(u * math.tan(0.0175) - w, rel=0.02)


class _EngineStub:
    """A session whose trim evaluation gives ``thrust_n`` now, with one propeller at ``rpm``."""

    def __init__(self, thrust_n: float, rpm: float):
        self._thrust_n, self._rpm = thrust_n, rpm

    def xdot(self, x, u):
        return np.zeros(9)

    def thrust_n(self):
        return self._thrust_n

    def propeller_rpms(self):
        return [self._rpm]


@pytest.mark.parametrize("now_n, named", [(198.8, True), (50920.0 * 1.005, False)])
def test_engines_that_do_not_hold_the_trim_are_named_with_both_thrusts(now_n, named):
    """The C130's case (its flights leave the propellers at 390 rpm, 0.2 kN against the trim's
    50.92 kN): the reason gives both thrusts and the RPM to 4 digits; a trim thrust that moved
    0.5 %, inside the 1 % share, is not named."""
    from types import SimpleNamespace

    from jsblin.diagnosis import engine_history

    tp = SimpleNamespace(x=np.zeros(9), u=np.zeros(4), thrust_n=(12730.0,) * 4)
    text = engine_history(_EngineStub(now_n, 390.3), tp)
    if named:
        assert "gives 0.1988 kN of thrust, the trim itself had 50.92 kN" in text
        assert "the propeller's RPM, a state of its own, now 390.3 rpm" in text
    else:
        assert text == ""


def test_the_own_motion_fed_the_other_motion_follows_where_the_whole_model_does_not():
    """A 9-state toy (stable, lateral rows coupled to u): the "flight" is that linear system
    solved exactly (block matrix exponential, zero-order hold) with an extra push on u_dot that
    the model lacks. Fed the flight's own longitudinal motion, the lateral model follows it on
    p and phi within 0.5 % (only the held mean of the fed states differs), while the whole
    model, which misses the push, is off by more than 10 %."""
    from types import SimpleNamespace

    from scipy.linalg import expm

    from jsblin.response import mismatch
    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import other_motion_fed

    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    A = -np.eye(9) * np.array([0.3, 1.0, 2.0, 0.5, 0.4, 3.0, 1.0, 0.6, 0.2])
    A[5, 0] = 0.8  # p_dot from u: the coupling the push travels through
    A[7, 5] = 1.0  # phi_dot = p
    B = np.zeros((9, 1))
    B[5, 0] = 2.0
    h, n = 0.01, 1500
    t = np.arange(n) * h
    du = np.where((t >= 1.0) & (t < 2.0), 0.1, np.where((t >= 2.0) & (t < 3.0), -0.1, 0.0))[:, None]
    push = np.where(t >= 1.0, 0.2 * np.sin(2.0 * (t - 1.0)), 0.0)[:, None]  # on u_dot only

    def solve(with_push: bool) -> np.ndarray:
        Bx = np.hstack([B, np.eye(9)[:, :1] * (1.0 if with_push else 0.0)])
        big = np.zeros((11, 11))
        big[:9, :9], big[:9, 9:] = A, Bx
        e = expm(big * h)
        x = np.zeros((n, 9))
        w = np.hstack([du, push])
        for k in range(n - 1):
            x[k + 1] = e[:9, :9] @ x[k] + e[:9, 9:] @ w[k]
        return x

    x_nl, x_model = solve(True), solve(False)
    ref = np.zeros((n, 9))
    run = SimpleNamespace(t_s=t, states=states, state_units=("",) * 9, x_nonlinear=x_nl, x_reference=ref)
    model = SimpleNamespace(states=states, A=A, B=B)
    fed = other_motion_fed(model, run, du, _LATERAL, ("p", "phi"))
    whole = {m.state: m.normalized_rms for m in mismatch(t, x_nl, x_model, states, None, ref)}
    assert max(fed.values()) < 0.005, fed
    assert whole["phi"] > 0.10, whole


def test_a_kink_at_the_trim_in_the_other_motions_rows_is_found_for_the_lateral_axes(vi):
    """A record of v kinked at the trim whose left and right slopes differ only in u_dot (a
    drag with abs(beta), as on the J3Cub and the 737) is a kink in the other motion's rows for
    the rudder; one differing only in p_dot is not (that is the axis's own motion, which
    _kinked_columns covers)."""
    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import kinks_in_the_other_motion

    session, tp, model, v = vi
    run = v.axis("rudder").run
    slopes = list(np.asarray(model.A)[:, model.states.index("v")])

    def record(row: str) -> dict:
        right = list(slopes)
        right[model.states.index(row)] += 1.0
        return {"kink_at_trim": True, "left_slopes": slopes, "right_slopes": right}

    drag = replace(model, provenance=dict(model.provenance, columns={"v": record("u")}))
    assert kinks_in_the_other_motion(session, tp, drag, run, "rudder", "rudder", _LATERAL) == [
        ("v", "exactly at the trim in v (in u_dot)")]
    roll = replace(model, provenance=dict(model.provenance, columns={"v": record("p")}))
    assert kinks_in_the_other_motion(session, tp, roll, run, "rudder", "rudder", _LATERAL) == []


def test_a_kink_beyond_the_stencil_is_placed_where_the_flight_crosses_it():
    """A stub aircraft f(x) = A x plus a V in v at v = -0.3 m/s (0.17 |v + 0.3| on u_dot, as the
    c172x's abs(beta) drag with 0.33 deg of trim sideslip), flown to v = -0.52: the scan finds
    it in v on u_dot only, at -0.3 within 1e-9 (the tables are piecewise linear, so the two
    lines meet exactly there); a flight to -0.25 does not reach it and finds nothing."""
    from types import SimpleNamespace

    from jsblin.validate import _LATERAL
    from jsblin.diagnosis import kink_in_the_flight

    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")
    A = -np.eye(9) * 0.5
    A[5, 4] = -0.2

    class Stub:
        def xdot(self, x, u):
            out = A @ x
            out[0] += 0.17 * abs(x[4] + 0.3)
            return out

    model = SimpleNamespace(states=states, state_units=("m/s",) * 9, A=A)
    tp = SimpleNamespace(x=np.zeros(9), u=np.zeros(4))
    for reach, expected in ((-0.52, [("v", -0.3, ("u_dot",), "m/s")]), (-0.25, [])):
        x_nl = np.zeros((50, 9))
        x_nl[:, 4] = np.linspace(0.0, reach, 50)
        found = kink_in_the_flight(Stub(), tp, model, SimpleNamespace(x_nonlinear=x_nl), _LATERAL)
        assert [(n, rows, unit) for n, _, rows, unit in found] == [(n, rows, unit) for n, _, rows, unit in expected]
        for (_, d, _, _), (_, want, _, _) in zip(found, expected):
            assert d == pytest.approx(want, abs=1e-9)


def test_a_doublet_that_crosses_a_kink_beyond_the_stencil_is_cut_to_stay_on_the_trims_side(test_root):
    """jsblin-sideslip (tests/data) trims with 0.50 deg of sideslip, off the V of its roll moment
    with abs(beta) at beta = 0, beyond the Jacobian's stencil. The planned rudder doublet crosses
    it (phi over 2 %); validate places the kink at -v_trim (within 1 %: the V is exact, the scan's
    segments are straight on each side) and flies the doublet again at 90 % of the share that
    reaches it: that flight stays on the trim's side, follows within the 2 % bound, and its plan
    says so."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim
    from jsblin.validate import validation_session

    config, root = resolve_config("jsblin-sideslip", test_root)
    cond = explicit_condition(config.name, altitude_ft=10000.0, mach=None, vc_kt=250.0, gamma_deg=None)
    session = Session(config, root, cond, "on")
    tp = trim(session)
    model = linearize(session, tp)
    flight, ftp, step = validation_session(session, tp, model)
    axis = validate(flight, ftp, model, axes=("rudder",), step=step).axis("rudder")
    v_trim = float(tp.x[4])
    assert v_trim > 2 * model.provenance["columns"]["v"]["base_step"]  # the V is beyond the stencil
    assert axis.verdict == "pass" and axis.worst_normalized_rms <= 0.02
    why = axis.plan.why
    assert "so that the flight stays on the trim's side of the kink in v at " in why
    d = float(why.split("kink in v at ")[1].split(" m/s")[0])
    assert d == pytest.approx(-v_trim, rel=0.01)
    first = float(why.split("the full doublet crossed it: ")[1].split(" ")[1])
    assert first > 2.0
    moved = axis.run.x_nonlinear[:, 4] - axis.run.x_nonlinear[0, 4]
    assert np.min(moved) > d


class _LagSession:
    """A 9-state linear toy with a slow state z the zero-dt evaluations hold at its steady value.

    f(x, u) = A x + B u is what a zero-dt evaluation gives (z at its steady value k r); the
    flight has r_dot += z - k r with z' = (k r - z) / tau, as a propeller's RPM trails the inflow
    r gives it (its propeller reads 1000 + 100 z rpm). ``lag=False`` flies
    z = k r exactly (no state beyond the nine). The flight is solved exactly (zero-order hold).
    """

    states = ("u", "w", "q", "theta", "v", "p", "r", "phi", "psi")

    def __init__(self, A, B, k=0.2, tau_s=2.0, dt_s=0.01, lag=True):
        self.A, self.B, self.k, self.tau_s, self.dt_s, self.lag = A, B, k, tau_s, dt_s, lag
        self._r = 0.0

    def xdot(self, x, u):
        self._r = float(x[6])
        return self.A @ x + self.B @ u

    def propeller_rpms(self):
        return [1000.0 + 100.0 * self.k * self._r]

    def augmented(self):
        n, m = 9, self.B.shape[1]
        big = np.zeros((n + 1 + m,) * 2)
        big[:n, :n] = self.A
        big[:n, n + 1:] = self.B
        if self.lag:
            big[6, 6] -= self.k
            big[6, n] = 1.0
            big[n, 6] = self.k / self.tau_s
            big[n, n] = -1.0 / self.tau_s
        return big

    def fly(self, u):
        from scipy.linalg import expm

        big = self.augmented()
        e = expm(big * self.dt_s)
        z = np.zeros((u.shape[0], 10))
        for k in range(u.shape[0] - 1):
            z[k + 1] = e[:10, :10] @ z[k] + e[:10, 10:] @ u[k]
        zdot = z @ big[:10, :10].T + u @ big[:10, 10:].T
        if not self.lag:
            z[:, 9] = self.k * z[:, 6]
        return z, zdot

    def simulate_derivatives(self, x0, u):
        z, zdot = self.fly(u)
        return z[:, :9], zdot[:, :9], 1000.0 + 100.0 * z[:, 9:10], np.full(u.shape[0], 1524.0)


def _lag_case(lag=True, wrong=1.0):
    from types import SimpleNamespace

    from jsblin.response import simulate_linear
    from jsblin.validate import AxisPlan

    A = -np.eye(9)
    # The Short_S23's lateral block at 5000 ft, 98 kt (v, p, r, phi), rounded.
    A[4:8, 4:8] = [[-0.148, 1.41, -54.2, 9.77], [-0.042, -2.05, 1.07, 0.0], [0.0141, -0.392, -0.558, 0.0],
                   [0.0, 1.0, 0.0395, 0.0]]
    A[8, 8] = 0.0
    B = np.zeros((9, 1))
    B[5, 0], B[6, 0] = -0.00107, -0.255
    dt = 0.01
    t = np.arange(0.0, 15.0 + 1e-9, dt)
    du = np.where((t >= 1.0) & (t < 2.95), 0.05, np.where((t >= 2.95) & (t < 4.9), -0.05, 0.0))[:, None]
    session = _LagSession(A, B, dt_s=dt, lag=lag)
    z, _ = session.fly(du)
    A_model = A.copy()
    A_model[6, 6] *= wrong
    model = SimpleNamespace(A=A_model, B=B, x0=np.zeros(9), xdot0=None, states=session.states)
    x_lin = simulate_linear(model, du, dt, drift=False)
    units = ("m/s", "m/s", "rad/s", "rad", "m/s", "rad/s", "rad/s", "rad", "rad")
    run = SimpleNamespace(t_s=t, du=du, states=session.states, state_units=units, x_nonlinear=z[:, :9],
                          x_reference=np.zeros((t.size, 9)), x_linear=x_lin)
    plan = AxisPlan(axis="rudder", spec="rudder:doublet:0.05:3.9@1", shape="doublet", amplitude=0.05, unit="norm",
                    duration_s=3.9, start_s=1.0, states=("r", "phi"), bound=0.02, why="")
    tp = SimpleNamespace(x=np.zeros(9), u=np.zeros(1))
    return session, tp, model, run, plan, z


def test_a_slow_state_beyond_the_nine_is_named_from_the_flights_accelerations():
    """Analytic toy (_LagSession: the Short_S23's lateral block, and an RPM-like lag of 2 s that
    the zero-dt evaluations hold at its steady value): the whole model misses r by more than the
    2 % bound; fed the flight's accelerations minus the zero-dt ones, it follows within it. The
    difference named is max |z - k r| of the exact solution (within 1 %, plus the 0.05 s sampling),
    and the RPM's trail is 100 max |z - k r| (within 1 %) with R^2 above 0.99."""
    import re

    from jsblin.diagnosis import beyond_the_states, judged_values

    session, tp, model, run, plan, z = _lag_case()
    whole = judged_values(mismatch(run.t_s, run.x_nonlinear, run.x_linear, run.states, run.state_units,
                             run.x_reference), plan.states)
    assert whole["r"] > 0.02
    text = beyond_the_states(session, tp, model, run, run.du, plan)
    assert text.startswith("a state the 9-state model has not shapes the flight: along it JSBSim's r_dot differs")
    trail = np.abs(z[:, 9] - 0.2 * z[:, 6])
    said = float(re.search(r"by up to ([0-9.e+-]+) more", text).group(1))
    assert said == pytest.approx(float(np.max(trail)), rel=0.01)
    fed = float(re.search(r"follows within ([0-9.]+) %", text).group(1)) / 100.0
    assert fed < 0.02 < whole["r"]
    rpm = float(re.search(r"trails it in the flight by up to ([0-9.e+-]+) rpm", text).group(1))
    assert rpm == pytest.approx(100.0 * float(np.max(trail)), rel=0.01)
    assert float(re.search(r"R\^2 ([0-9.]+)\)", text).group(1)) > 0.99


def test_a_wrong_slope_is_not_called_a_state_beyond_the_nine():
    """The same toy with no lag (z = k r at every instant) and a model whose N_r is 30 % off:
    the flight's accelerations are the zero-dt evaluations', so feeding their difference leaves
    the model as wrong as it was, and nothing is named."""
    from jsblin.diagnosis import beyond_the_states, judged_values

    session, tp, model, run, plan, _ = _lag_case(lag=False, wrong=1.3)
    whole = judged_values(mismatch(run.t_s, run.x_nonlinear, run.x_linear, run.states, run.state_units,
                             run.x_reference), plan.states)
    assert whole["r"] > 0.02
    assert beyond_the_states(session, tp, model, run, run.du, plan) is None


def test_the_xb70_elevator_is_judged_over_its_doubling_window_and_a_wrong_model_still_fails():
    """The wheel's XB-70 at 5000 ft, 172 kt (its pitch motion has a root near +0.19 1/s): the
    elevator doublet is judged up to one doubling after the input, input end + ln 2 / root
    (within one sample), and passes there on the 2 % bound; the same model with M_w (A[q_dot, w])
    3 % off, which moves that root about 4 %, fails on the same bound."""
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.trim import trim
    from jsblin.validate import validation_session

    config, root = resolve_config("XB-70", None)
    cond = explicit_condition(config.name, altitude_ft=5000.0, vc_kt=172.0, mach=None, gamma_deg=None)
    session = Session(config, root, cond, config.default_fcs)
    tp = trim(session, strict=True)
    model = linearize(session, tp)
    session, tp, step = validation_session(session, tp, model, strict=True)
    axis = validate(session, tp, model, step=step, axes=["elevator"]).axis("elevator")
    lam = np.linalg.eigvals(np.asarray(model.A))
    root_per_s = float(max(v.real for v in lam if 0.1 < v.real < 0.3))
    until_s = axis.plan.start_s + axis.plan.duration_s + math.log(2.0) / root_per_s
    assert axis.verdict == "pass"
    said = float(axis.plan.why.split("judged up to ")[1].split(" s")[0])
    assert said == pytest.approx(until_s, abs=max(step.dt_s, 0.005 * until_s))
    assert axis.worst_normalized_rms <= 0.02
    A = np.array(model.A)
    A[2, 1] *= 1.03
    wrong = validate(session, tp, replace(model, A=A), step=step, axes=["elevator"], diagnose=False).axis("elevator")
    assert wrong.verdict == "fail" and wrong.worst_normalized_rms > 0.02
