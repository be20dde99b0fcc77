"""Kink-aware steps on JSBSim models: the project's test aircraft jsblin-kinks
(tests/data/jsbsim/aircraft, a CL breakpoint 0.08 deg below the trim alpha, asymmetric
elevator travel, abs(elevator) and abs(beta) drag), the A320 case of issue 12, and
``--steps appendix-b`` on the 737.

The reference everywhere is the model's local derivative at the trim, taken here with tiny
one-sided steps (1e-4 of Appendix B's, three-point formulas on each side): JSBSim's tables
interpolate linearly, so on the smooth side of every kink these are exact but for rounding.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from jsblin.jacobian import jacobian_with_error
from jsblin.linearize import error_flags, linearize
from jsblin.perturbation import appendix_b_state_steps, control_steps

_TINY = 1e-4


def _kinks_session(test_root):
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config("jsblin-kinks", test_root)
    cond = explicit_condition(config.name, altitude_ft=10000.0, mach=None, vc_kt=250.0, gamma_deg=None)
    session = Session(config, root, cond, "on")
    return session, trim(session)


def _z(session, tp):
    """Trim point and Appendix B steps of every column (states, then controls)."""
    x0, u0 = np.asarray(tp.x, float), np.asarray(tp.u, float)
    steps = np.concatenate([appendix_b_state_steps(*x0).as_array(),
                            control_steps([(c.min, c.max) for c in session.controls])])
    return np.concatenate([x0, u0]), steps


def _local_sides(session, tp):
    """Backward and forward derivatives of (xdot, thrust) at the trim by three-point one-sided
    formulas at 1e-4 of Appendix B's steps: two (10, n + m) arrays."""
    z0, steps = _z(session, tp)
    n = tp.x.size

    def f(z):
        return session.evaluate(z[:n], z[n:])

    f0 = f(z0)
    sides = []
    for d in (-1, +1):
        cols = []
        for j, h in enumerate(steps * _TINY):
            z1, z2 = z0.copy(), z0.copy()
            z1[j] += d * h
            z2[j] += 2 * d * h
            cols.append(d * (-3 * f0 + 4 * f(z1) - f(z2)) / (2 * h))
        sides.append(np.column_stack(cols))
    return sides


def _to_model(J: np.ndarray, session, n: int = 9) -> np.ndarray:
    """(A | B) of the 9 state rows, the throttle's column per N of thrust (as linearize does)."""
    out = J[:n].copy()
    k = session.throttle_index
    out[:, n + k] = J[:n, n + k] / J[n, n + k]
    return out


@pytest.fixture(scope="module")
def kinks(test_root):
    session, tp = _kinks_session(test_root)
    adaptive = linearize(session, tp)
    seed = linearize(session, tp, steps="appendix-b")
    backward, forward = _local_sides(session, tp)
    return session, tp, adaptive, seed, backward, forward


def test_the_test_aircraft_has_its_kinks_inside_the_stencils(kinks):
    """The aircraft's design (its XML header): trim alpha 0.08 deg (+-0.01) above the CL breakpoint,
    elevator command within the stencil (0.04) of 0; Appendix B's steps then miss the local
    A[w_dot, w] by > 5 % and B[u_dot, elevator] by > 20 % with estimates under half the miss."""
    session, tp, _, seed, backward, forward = kinks
    assert tp.converged and tp.how == "level"
    assert np.degrees(np.radians(tp.alpha_deg) - 0.0175) == pytest.approx(0.08, abs=0.01)
    el = session.control_index("elevator")
    assert 0.0 < tp.u[el] < 0.04
    local = _to_model(0.5 * (backward + forward), session)
    for i, j, worse in ((1, 1, 0.05), (0, 9 + el, 0.20)):
        value = seed.A[i, j] if j < 9 else seed.B[i, j - 9]
        error = seed.A_error[i, j] if j < 9 else seed.B_error[i, j - 9]
        miss = abs(value - local[i, j])
        assert miss > worse * abs(local[i, j]), (i, j, value, local[i, j])
        assert error < 0.5 * miss


def test_every_entry_meets_the_criterion_against_the_local_derivative(kinks):
    """Issue 12's criterion on every entry of A and B against the tiny-step local derivative (either
    side at a kink at the trim): within 2 % (+ the warnings' floors) or an estimate >= half the miss."""
    session, _, model, _, backward, forward = kinks
    value = np.hstack([model.A, model.B])
    error = np.hstack([model.A_error, model.B_error])
    left, right = _to_model(backward, session), _to_model(forward, session)
    floor = 1e-6 * np.max(np.abs(0.5 * (left + right)), axis=1, keepdims=True) + 1e-10
    miss = np.minimum(np.abs(value - left), np.abs(value - right))
    size = np.minimum(np.abs(left), np.abs(right))
    ok = (miss <= 0.02 * size + floor) | (error >= 0.5 * miss)
    names = list(model.states) + list(model.inputs)
    assert ok.all(), [(model.states[i], names[j], value[i, j], left[i, j], right[i, j], error[i, j])
                      for i, j in np.argwhere(~ok)]


def test_kinked_columns_take_the_local_derivative_and_say_why(kinks):
    """The w and elevator columns take a smaller step with a reason, and their u_dot, w_dot, q_dot
    entries are the local derivative within 0.5 % (tiny steps on both sides agree within 0.1 %);
    smooth columns (q, theta) keep the base step."""
    session, _, model, _, backward, forward = kinks
    cols = model.provenance["columns"]
    local = _to_model(0.5 * (backward + forward), session)
    el = session.control_index("elevator")
    for name, j in (("w", 1), ("elevator", 9 + el)):
        rec = cols[name]
        assert rec["step"] < rec["base_step"] and rec["reason"] and not rec["kink_at_trim"], rec
        for i in (0, 1, 2):
            assert abs(backward[i, j] - forward[i, j]) <= 1e-3 * abs(local[i, j])
            value = model.A[i, j] if j < 9 else model.B[i, j - 9]
            assert value == pytest.approx(local[i, j], rel=5e-3), (name, i)
    for name in ("q", "theta"):
        assert cols[name]["step"] == cols[name]["base_step"] and cols[name]["reason"] == ""


def test_abs_beta_drag_is_a_kink_at_the_trim_with_both_slopes(kinks):
    """CD with abs(beta) at beta = 0: the v column is a kink at the trim whose u_dot slopes are the
    tiny backward and forward derivatives within 1 %; the entry is their mean and the warning says so."""
    _, _, model, _, backward, forward = kinks
    rec = model.provenance["columns"]["v"]
    assert rec["kink_at_trim"] and rec["formula"] == "mean-of-one-sided-3"
    assert rec["left_slopes"][0] == pytest.approx(backward[0, 4], rel=1e-2)
    assert rec["right_slopes"][0] == pytest.approx(forward[0, 4], rel=1e-2)
    assert abs(backward[0, 4] - forward[0, 4]) > 0.05  # a real V: opposite slopes of ~0.046
    assert model.A[0, 4] == pytest.approx(0.5 * (rec["left_slopes"][0] + rec["right_slopes"][0]), abs=1e-9)
    assert rec["left_slope_max_rel_diff"] > 1.0
    assert any(w.startswith("A[u_dot, v]: kink at the trim") for w in error_flags(model))


def test_column_records_follow_the_contract(kinks):
    """provenance["columns"] as the issue-12 contract has it (keys, fields), base steps equal to
    model.steps within 1e-12; appendix-b keeps every base step."""
    _, _, model, seed, _, _ = kinks
    for m in (model, seed):
        cols = m.provenance["columns"]
        assert list(cols) == list(m.states) + list(m.inputs)
        for name, rec in cols.items():
            assert {"base_step", "step", "formula", "reason", "kink_at_trim", "left_slope_max_rel_diff"} <= set(rec)
            assert rec["base_step"] == pytest.approx(m.steps[name], rel=1e-12)
            assert (rec["left_slope_max_rel_diff"] is None) == (not rec["kink_at_trim"])
    assert model.provenance["step_mode"] == "adaptive" and seed.provenance["step_mode"] == "appendix-b"
    assert all(r["step"] == r["base_step"] and r["reason"] == "" for r in seed.provenance["columns"].values())


def test_steps_flag_on_the_command_line(test_root, run_cli):
    """`trim-and-linearize jsblin-kinks ... --json` writes the column records; with `--steps
    appendix-b` its A is linearize(steps="appendix-b")'s exactly (JSON keeps doubles); a bad
    --steps exits 2."""
    args = ["trim-and-linearize", "jsblin-kinks", "--root", test_root, "--altitude-ft", "10000",
            "--vc-kts", "250", "--json"]
    status, out, err = run_cli(args)
    assert status == 0, err
    assert json.loads(out)["provenance"]["columns"]["w"]["reason"]
    status, out, err = run_cli(args + ["--steps", "appendix-b"])
    assert status == 0, err
    session, tp = _kinks_session(test_root)
    assert np.array_equal(np.asarray(json.loads(out)["A"]), linearize(session, tp, steps="appendix-b").A)
    status, _, err = run_cli(args + ["--steps", "tiny"])
    assert status == 2 and "--steps" in err


def test_appendix_b_steps_reproduce_the_seed_procedure_bit_for_bit_on_the_737(fresh_trimmed):
    """737 condition V: steps="appendix-b" equals bit for bit the seed's procedure written out here
    (JACMAT 5-point, the speedbrake's one-sided formula, thrust per dT/d(throttle)), each in a
    fresh session (f carries ~1e-14 m/s^2 from the evaluation before)."""
    s_model, tp_model = fresh_trimmed("737", condition="V")
    model = linearize(s_model, tp_model, steps="appendix-b")
    s, tp = fresh_trimmed("737", condition="V")
    assert np.array_equal(tp.x, tp_model.x) and np.array_equal(tp.u, tp_model.u)
    z0, steps = _z(s, tp)
    n = 9

    def f(z):
        return s.evaluate(z[:n], z[n:])

    est = jacobian_with_error(f, z0, steps, 5)
    J, E = est.value.copy(), est.error.copy()
    sb = n + s.control_index("speedbrake")
    assert tp.u[sb - n] == s.controls[sb - n].min
    f0, f1, f2 = (f(z0 + c * steps[sb] * np.eye(z0.size)[sb]) for c in (0, 1, 2))
    J[:, sb] = (-3 * f0 + 4 * f1 - f2) / (2 * steps[sb])
    E[:, sb] = np.abs(J[:, sb] - (f1 - f0) / steps[sb])
    k = n + s.throttle_index
    assert np.array_equal(model.A, J[:n, :n]) and np.array_equal(model.A_error, E[:n, :n])
    others = [j for j in range(n, z0.size) if j != k]
    assert np.array_equal(model.B[:, [j - n for j in others]], J[:n, others])
    assert np.array_equal(model.B[:, k - n], J[:n, k] / J[n, k])


def test_a320_breakpoint_case_of_issue_12(trimmed):
    """Issue 12's A320 at 10000 ft, 200 kt: Appendix B's A[w_dot, w] is -0.663 (0.5 %), the adaptive
    one the local -0.488 within 2 %, and tiny steps give -0.488 within 1 %."""
    s, tp = trimmed("A320", altitude_ft=10000.0, vc_kt=200.0)
    seed = linearize(s, tp, steps="appendix-b")
    model = linearize(s, tp)
    assert seed.A[1, 1] == pytest.approx(-0.663, rel=5e-3)
    assert model.A[1, 1] == pytest.approx(-0.488, rel=2e-2)
    backward, forward = _local_sides(s, tp)
    assert 0.5 * (backward[1, 1] + forward[1, 1]) == pytest.approx(-0.488, rel=1e-2)
    assert model.provenance["columns"]["w"]["halvings"] >= 1


@pytest.mark.parametrize("argv", [
    ["trim-and-linearize", "737", "--condition", "V"],
    ["response", "737", "--condition", "VI", "--input", "elevator:doublet:0.5deg:2s", "-o", "out"],
    ["sweep", "737", "--conditions", "all", "-o", "out"],
    ["stability-map", "737", "--condition", "VI", "--params", "Cnb,Clb", "-o", "out"],
    ["compare", "737", "--reference", "boeing"],
    ["validate", "737", "--condition", "VI"],
])
def test_every_linearizing_command_takes_steps(argv):
    """Issue 12 item 2: --steps is on every command that linearizes (one helper), default adaptive,
    choices exactly adaptive and appendix-b (parsed, not run)."""
    from jsblin.cli import build_parser

    parser = build_parser()
    assert parser.parse_args(argv).steps == "adaptive"
    assert parser.parse_args(argv + ["--steps", "appendix-b"]).steps == "appendix-b"
    with pytest.raises(SystemExit):
        parser.parse_args(argv + ["--steps", "small"])


def test_validate_counts_a_kink_only_in_the_rows_of_the_axis_motion(fresh_trimmed):
    """737 condition VI with a sign error put into A[r_dot, r] so the rudder axis fails: the v
    column's real kink at the trim (abs(beta) drag, in u_dot, w_dot, q_dot only) leaves it "fail";
    the same record with r_dot's right slope 10 % off makes it "not linearizable"."""
    from dataclasses import replace

    from jsblin.validate import validate

    session, tp = fresh_trimmed("737", condition="VI")
    model = linearize(session, tp)
    rec = model.provenance["columns"]["v"]
    assert rec["kink_at_trim"]
    i = model.states.index("r")
    A = model.A.copy()
    A[i, i] = -A[i, i]
    broken = replace(model, A=A)
    assert validate(session, tp, broken, axes=("rudder",), diagnose=False).axis("rudder").verdict == "fail"
    right = list(rec["right_slopes"])
    right[i] *= 1.1
    columns = dict(model.provenance["columns"], v=dict(rec, right_slopes=right))
    kinked = replace(broken, provenance=dict(model.provenance, columns=columns))
    assert validate(session, tp, kinked, axes=("rudder",), diagnose=False).axis("rudder").verdict == "not linearizable"
