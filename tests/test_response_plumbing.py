"""run_response, mismatch, validity envelope, figures and `jsblin response` on a fake session.

The fake session flies a known linear system discretized independently (scipy.signal's
zero-order hold), so the linear side must reproduce it to round-off; a fake with a known
quadratic nonlinearity gives the envelope a crossing that can be computed by hand.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from contextlib import contextmanager
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from scipy.signal import cont2discrete

from jsblin.errors import UsageError
from jsblin.linear import BODY_STATE_UNITS, BODY_STATES, LinearModel
from jsblin.response import (
    ResponseRun,
    check_timing,
    mismatch,
    parse_input_spec,
    run_response,
    run_responses,
    to_model_inputs,
    validity_envelope,
)

CONTROLS = (
    SimpleNamespace(name="throttle", unit="norm", min=0.0, max=1.0),
    SimpleNamespace(name="elevator", unit="deg", min=-17.19, max=17.19),
    SimpleNamespace(name="aileron", unit="deg", min=-20.05, max=20.05),
)
THRUST_PER_THROTTLE_N = 80000.0


def _system() -> tuple[np.ndarray, np.ndarray]:
    """A stable 9-state A with a zero psi column (as an aircraft's) and B for (thrust, elevator, aileron)."""
    rng = np.random.default_rng(7)
    A = -np.eye(9) * 0.8 + 0.3 * rng.standard_normal((9, 9))
    A[:, 8] = 0.0
    A[8, 8] = 0.0
    B = rng.standard_normal((9, 3)) * np.array([1e-5, 0.05, 0.03])
    return A, B


def _model(xdot0: np.ndarray | None = None) -> LinearModel:
    A, B = _system()
    x0 = np.array([200.0, 10.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.3])
    return LinearModel(
        aircraft="fake", states=BODY_STATES, state_units=BODY_STATE_UNITS,
        inputs=("thrust", "elevator", "aileron"), input_units=("N", "deg", "deg"),
        x0=x0, u0=np.array([30000.0, -2.0, 0.0]), xdot0=np.zeros(9) if xdot0 is None else xdot0,
        A=A, B=B, A_error=np.zeros((9, 9)), B_error=np.zeros((9, 3)),
        provenance={"input_map": {"thrust": {"control": "throttle", "per_control_unit": THRUST_PER_THROTTLE_N},
                                  "elevator": {"control": "elevator", "per_control_unit": 1.0},
                                  "aileron": {"control": "aileron", "per_control_unit": 1.0}}})


class FakeSession:
    """A session whose 'nonlinear' run is the model itself, zero-order hold, plus an optional
    quadratic term k * (dx_q)^2 on theta_dot so that the mismatch grows with amplitude."""

    states = BODY_STATES
    controls = CONTROLS
    dt_s = 1.0 / 120.0  # loaded at JSBSim's default step, as Session is unless told otherwise

    def __init__(self, model: LinearModel, quad: float = 0.0):
        self.model, self.quad, self.calls = model, quad, 0

    def simulate(self, x0, u, dt_s):
        self.calls += 1
        m = self.model
        # the drift xdot0 rides as a fourth input held at 1
        b_aug = np.hstack([m.B, m.xdot0[:, None]])
        ad, bd, *_ = cont2discrete((m.A, b_aug, np.eye(9), np.zeros((9, 4))), dt_s, method="zoh")
        du_model = to_model_inputs(m, self.controls, u - TRIM_U)
        x = np.empty((u.shape[0], 9))
        x[0] = x0
        for k in range(u.shape[0] - 1):
            dx = x[k] - m.x0
            x[k + 1] = m.x0 + ad @ dx + bd @ np.append(du_model[k], 1.0)
            x[k + 1, 3] += self.quad * dt_s * dx[2] ** 2
        return x


TRIM_U = np.array([0.4, -2.0, 0.0])


def _trim(model: LinearModel) -> SimpleNamespace:
    return SimpleNamespace(x=model.x0.copy(), u=TRIM_U.copy())


def _specs(*texts: str):
    return [parse_input_spec(t, CONTROLS, newton_per_unit={"throttle": THRUST_PER_THROTTLE_N}) for t in texts]


def test_linear_side_reproduces_an_identical_zoh_system():
    """With the fake flying the model itself (scipy ZOH, drift as an input), the exact linear
    solution with a held input matches to round-off: 1e-10 in every state, the drift included."""
    model = _model(xdot0=np.array([1e-3, -2e-3, 1e-5, 0.0, 0.0, 0.0, 0.0, 0.0, 1e-4]))
    session = FakeSession(model)
    specs = _specs("elevator:doublet:0.5deg:2s@1s", "throttle:step:2%", "aileron:pulse:1deg:1s")
    for reference in ("trim", "unforced"):
        run = run_response(session, _trim(model), model, specs, duration_s=10.0, dt_s=1 / 120, method="exact",
                           input_rate_kind="zero", reference=reference)
        assert run.x_linear.shape == run.x_nonlinear.shape == (1201, 9)
        assert np.max(np.abs(run.x_linear - run.x_nonlinear)) < 1e-10, reference
    # about the unforced run, the reference carries the drift and dx only the input's response
    assert np.max(np.abs(run.x_reference[-1] - run.x_reference[0])) > 1e-3
    assert np.allclose(run.x_linear, run.x_reference + run.dx_linear, rtol=0, atol=0)
    assert session.calls == 3  # the trim reference needs no unforced run
    assert np.allclose(run.u[:, 0], 0.42) and run.du[0, 0] == pytest.approx(0.02)
    # the Pade form differs by its O(h^2) global error only
    pade = run_response(session, _trim(model), model, _specs("elevator:doublet:0.5deg:2s@1s"), 10.0,
                        method="pade", reference="trim")
    mm = mismatch(pade.t_s, pade.x_nonlinear, pade.x_linear, pade.states)
    assert all(m.normalized_rms < 1e-3 for m in mm if m.excursion > 0)


class _FreezingSession(FakeSession):
    """A fake with Session's ``constant_mass`` block, recording whether each run flies inside it."""

    def __init__(self, model):
        super().__init__(model)
        self.frozen = False
        self.frozen_seen = []

    @contextmanager
    def constant_mass(self):
        self.frozen = True
        try:
            yield
        finally:
            self.frozen = False

    def simulate(self, x0, u, dt_s):
        self.frozen_seen.append(self.frozen)
        return super().simulate(x0, u, dt_s)


def test_fuel_is_frozen_while_flying_and_restored():
    """run_response flies both runs inside the session's constant_mass block and leaves it after, exactly
    (JSBSim keeps burnt fuel across runs, 2 lb/s for the 737 at condition VI; the block in JSBSim:
    tests/test_session_methods.py)."""
    model = _model()
    session = _FreezingSession(model)
    run_response(session, _trim(model), model, _specs("elevator:pulse:1deg"), 2.0)
    assert session.frozen_seen == [True, True] and not session.frozen


def test_thrust_input_goes_through_the_input_map():
    """A 5 % throttle step becomes 0.05 dT/dthrottle N on the model's thrust input through linearize's
    input_map (np.allclose, rel 1e-5)."""
    model = _model()
    du = np.zeros((3, 3))
    du[:, 0] = 0.05
    du[:, 1] = 1.0
    out = to_model_inputs(model, CONTROLS, du)
    assert np.allclose(out[:, 0], 0.05 * THRUST_PER_THROTTLE_N) and np.allclose(out[:, 1], 1.0)


def test_range_check_refuses_a_clipped_input():
    """An input beyond the control's range is a UsageError saying so: JSBSim would clip it where the linear
    model does not."""
    model = _model()
    with pytest.raises(UsageError, match="beyond its range"):
        run_response(FakeSession(model), _trim(model), model, _specs("elevator:step:20deg"), 2.0)


def test_mismatch_normalization_by_hand():
    """For x_nl = sin t, x_lin = 1.1 sin t over whole periods the RMS is 0.1/sqrt(2) (rel 1e-9), peak 0.1
    and excursion 1 (rel 1e-6), by hand; a still state normalizes to NaN."""
    t = np.linspace(0, 4 * math.pi, 4001)[:-1]
    x_nl = np.column_stack([np.sin(t), np.zeros_like(t)])
    x_lin = np.column_stack([1.1 * np.sin(t), np.zeros_like(t)])
    a, b = mismatch(t, x_nl, x_lin, ["q", "psi"], ["rad/s", "rad"])
    assert a.rms == pytest.approx(0.1 / math.sqrt(2), rel=1e-9)
    assert a.peak == pytest.approx(0.1, rel=1e-6)
    assert a.excursion == pytest.approx(1.0, rel=1e-6)
    assert a.normalized_rms == pytest.approx(0.1 / math.sqrt(2), rel=1e-6)
    assert math.isnan(b.normalized_rms) and b.excursion == 0.0


def _synthetic_run(scale: float, c: float) -> ResponseRun:
    """x_nl = a s(t), x_lin = x_nl + c a^2 s(t): normalized RMS = c a rms(s) (max|s| = 1)."""
    t = np.linspace(0.0, 10.0, 1001)
    s = np.sin(t) * np.exp(-0.1 * t)
    s = s / np.max(np.abs(s))
    x_nl = np.zeros((t.size, 9))
    x_nl[:, 2] = scale * s
    x_lin = x_nl.copy()
    x_lin[:, 2] += c * scale**2 * s
    spec = parse_input_spec("elevator:doublet:1deg", CONTROLS).scaled(scale)
    return ResponseRun(t_s=t, states=BODY_STATES, state_units=BODY_STATE_UNITS, x_nonlinear=x_nl,
                       x_reference=np.zeros_like(x_nl), dx_linear=x_lin, x_linear=x_lin, reference="trim",
                       controls=("elevator",), control_units=("deg",), u=np.zeros((t.size, 1)),
                       du=np.zeros((t.size, 1)), inputs=(spec,), method="exact", input_rate="zero", dt_s=0.01)


def test_envelope_crossing_is_found_where_it_is_by_hand():
    """With normalized RMS = c a rms(s) the 10 % crossing is at a* = 0.1 / (c rms(s)) by hand, found within
    rel 1e-9 (log-log interpolation is exact for this power law)."""
    c = 0.04
    runs = {a: _synthetic_run(a, c) for a in (0.5, 1.0, 2.0, 5.0)}
    t = runs[1.0].t_s
    s = runs[1.0].x_nonlinear[:, 2]
    expected = 0.10 / (c * float(np.sqrt(np.mean(s**2))))
    assert 2.0 < expected < 5.0
    env = validity_envelope(runs, threshold=0.10, states=["q", "p"])
    assert env.scales == (0.5, 1.0, 2.0, 5.0)
    assert env.status == ("crosses", "still")
    assert env.limit_scale[0] == pytest.approx(expected, rel=1e-9)
    assert math.isnan(env.limit_scale[1])
    low = validity_envelope({a: _synthetic_run(a, 1e-4) for a in (1.0, 2.0)}, states=["q"])
    high = validity_envelope({a: _synthetic_run(a, 10.0) for a in (1.0, 2.0)}, states=["q"])
    assert low.status == ("holds",) and high.status == ("fails",)
    assert t.size == 1001


def test_csv_documents_read_back_to_the_arrays():
    """response.csv and envelope.csv (the README's outputs) parse back to the arrays within their printed
    precision, rel 1e-9 and 1e-5, and to_dict holds the same columns exactly."""
    run = _synthetic_run(2.0, 0.04)
    rows = list(csv.reader(run.to_csv().splitlines()))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert len(header) == 1 + 2 * 9 + 1 + 9 and data.shape == (run.t_s.size, len(header))
    expected = {"time_s": run.t_s, "q_nonlinear": run.x_nonlinear[:, 2], "q_linear": run.x_linear[:, 2],
                "elevator_deg": run.u[:, 0], "q_reference": run.x_reference[:, 2]}
    for name, values in expected.items():
        np.testing.assert_allclose(data[:, header.index(name)], values, rtol=1e-9, atol=1e-300)
        assert run.to_dict()["columns"][name] == [float(v) for v in values]
    env = validity_envelope({a: _synthetic_run(a, 0.04) for a in (0.5, 2.0)}, states=["q"])
    erows = list(csv.reader(env.to_csv().splitlines()))
    assert erows[0] == ["scale", "q_normalized_rms", "q_normalized_peak"]
    got = np.array(erows[1:], dtype=float)
    np.testing.assert_allclose(got[:, 0], env.scales, rtol=1e-12)
    np.testing.assert_allclose(got[:, 1], env.normalized_rms[:, 0], rtol=1e-5)
    np.testing.assert_allclose(got[:, 2], env.normalized_peak[:, 0], rtol=1e-5)


def test_run_responses_flies_the_unforced_reference_once():
    """Three amplitudes: one unforced JSBSim run plus one forced run each (4 simulate calls, exact),
    and each run equals run_response at its factor bit for bit; the progress callback hears each
    run before it flies."""
    model = _model()
    session = FakeSession(model)
    specs = _specs("elevator:doublet:0.5deg:1s")
    heard = []
    runs = run_responses(session, _trim(model), model, specs, 3.0, 0.05, scales=[0.5, 1.0, 2.0],
                         progress=lambda *a: heard.append(a))
    assert list(runs) == [0.5, 1.0, 2.0] and session.calls == 4
    assert heard == [(0, 3, 0.5), (1, 3, 1.0), (2, 3, 2.0)]
    alone = run_response(FakeSession(model), _trim(model), model, [s.scaled(2.0) for s in specs], 3.0, 0.05)
    np.testing.assert_array_equal(runs[2.0].x_linear, alone.x_linear)


@pytest.mark.parametrize("duration_s, dt_s, parameter", [
    (0.0, 0.01, ("duration_s",)), (math.inf, 0.01, ("duration_s",)), (1.0, 0.6, ("dt_s", "duration_s")),
    (1.0, 0.0, ("dt_s", "duration_s")),
])
def test_check_timing_names_the_parameter(duration_s, dt_s, parameter):
    """A duration not finite and positive, or a step not in (0, duration/2] (the CLI's documented --dt
    range), is a UsageError whose parameter is exactly the tuple given; 0.5 s of 1 s passes."""
    with pytest.raises(UsageError) as info:
        check_timing(duration_s, dt_s)
    assert info.value.parameter == parameter and parameter[0] in str(info.value)
    check_timing(1.0, 0.5)


def test_plot_response_draws_both_curves_with_units():
    """plot_response draws the run's nonlinear (solid), linear (dashed) and reference (dotted) curves with
    the run's data (np.allclose, rel 1e-5; angles and rates converted to deg and deg/s by 180/pi) and
    their units on the axes, the title the inputs alone; plot_envelope the envelope's."""
    from jsblin.plots import plot_envelope, plot_response

    model = _model()
    run = run_response(FakeSession(model, quad=5.0), _trim(model), model, _specs("elevator:doublet:0.5deg:2s@1s"),
                       6.0)
    art = plot_response(run, states=["q", "theta"])
    nl, lin, ref = art["q"]
    assert nl.get_linestyle() == "-" and lin.get_linestyle() == "--" and ref.get_linestyle() == ":"
    deg = 180.0 / np.pi
    assert np.allclose(ref.get_ydata(), deg * run.x_reference[:, 2])
    assert np.allclose(nl.get_ydata(), deg * run.x_nonlinear[:, 2])
    assert np.allclose(lin.get_ydata(), deg * run.x_linear[:, 2])
    assert nl.axes.get_ylabel() == "q (deg/s)" and art["theta"][0].axes.get_ylabel() == "theta (deg)"
    assert nl.figure._suptitle.get_text() == "fake: elevator doublet 0.5 deg 2 s @1 s"
    assert [ln.get_label() for ln in art["input"]] == ["elevator (deg)"]
    assert art["input"][0].axes.get_xlabel() == "time (s)"
    assert len(art["legend"]) == 1
    env = validity_envelope({a: _synthetic_run(a, 0.04) for a in (0.5, 1.0, 2.0, 5.0)}, states=["q"])
    eart = plot_envelope(env)
    assert np.allclose(eart["q"][0].get_ydata(), 100 * env.normalized_rms[:, 0])
    assert eart["q"][1].get_xdata()[0] == pytest.approx(env.limit_scale[0])


def test_plot_response_shows_by_default_only_the_states_that_move():
    """Without ``states`` plot_response draws a panel for each state whose excursion is at least 1 % of the
    largest of its unit (issue 17: an elevator doublet's 1e-6 lateral noise gets no panel): a synthetic run
    moving u by 1 m/s and w by 0.5 m/s, v by 1e-6 m/s, q by 0.02 rad/s, p by 1e-7 rad/s, theta by 0.01 rad
    and phi by 2e-4 rad (exactly 2 %: kept) shows u, w, q, theta, phi and the input panel, by hand."""
    from jsblin.plots import plot_response
    from jsblin.response import moving_states

    run = _synthetic_run(1.0, 0.0)
    s = run.x_nonlinear[:, 2].copy()
    moves = {"u": 1.0, "w": 0.5, "v": 1e-6, "q": 0.02, "p": 1e-7, "theta": 0.01, "phi": 2e-4}
    x = np.zeros_like(run.x_nonlinear)
    for name, size in moves.items():
        x[:, BODY_STATES.index(name)] = size * s
    run = dataclasses.replace(run, x_nonlinear=x, x_linear=x.copy(), dx_linear=x.copy())
    assert moving_states(run) == ("u", "w", "q", "theta", "phi")
    art = plot_response(run)
    assert [k for k in art if k in BODY_STATES] == ["u", "w", "q", "theta", "phi"]
    assert sum(ax.get_visible() for ax in art["u"][0].figure.axes) == 6
    import matplotlib.pyplot as plt

    plt.close(art["u"][0].figure)


def _fake_loader(quad: float = 0.0):
    model = _model()
    session = FakeSession(model, quad=quad)
    return lambda args: (session, _trim(model), model)


def test_cli_writes_csv_and_figures(tmp_path, monkeypatch, run_cli):
    """`jsblin response -o DIR` writes response.csv with the documented columns (exact header, 601 rows,
    the throttle step within rel 1e-6), response.png and .svg, no temporary file, and prints the
    mismatch table."""
    import jsblin.cli._response as cli_response

    monkeypatch.setattr(cli_response, "_load_model", _fake_loader(quad=2.0))
    out = tmp_path / "out"
    status, text, _ = run_cli(["response", "737", "--condition", "VI", "--input", "elevator:doublet:0.5deg:2s@1s",
                               "--input", "throttle:step:1000N", "--duration", "5", "--states", "q,theta,u",
                               "-o", str(out)])
    assert status == 0
    assert "rms/excursion" in text and "theta" in text
    with open(out / "response.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "time_s" and header[1:3] == ["u_nonlinear", "u_linear"]
    assert header[19:22] == ["throttle_norm", "elevator_deg", "aileron_deg"]
    assert header[22] == "u_reference" and header[-1] == "psi_reference"
    assert len(header) == 1 + 18 + 3 + 9 and len(rows) == 1 + 601
    assert float(rows[-1][19]) == pytest.approx(0.4 + 1000 / THRUST_PER_THROTTLE_N)
    assert (out / "response.png").stat().st_size > 10000 and (out / "response.svg").exists()
    assert not list(out.glob(".*"))  # no temporary files left behind


def test_cli_envelope(tmp_path, monkeypatch, run_cli):
    """`jsblin response --amplitudes` writes the documented envelope.csv/.png/.svg and response_xF files
    (exact names) and prints the envelope table."""
    import jsblin.cli._response as cli_response

    monkeypatch.setattr(cli_response, "_load_model", _fake_loader(quad=40.0))
    out = tmp_path / "env"
    status, text, _ = run_cli(["response", "737", "--condition", "VI", "--input", "elevator:doublet:0.5deg:2s",
                               "--duration", "6", "--dt", "0.05", "--amplitudes", "0.5,2,5", "--states", "q,theta",
                               "-o", str(out)])
    assert status == 0
    assert "validity envelope" in text and "x0.5" in text
    for name in ("envelope.csv", "envelope.png", "envelope.svg", "response_x0.5.csv", "response_x5.png"):
        assert (out / name).exists(), name


@pytest.mark.parametrize("argv, words", [
    (["--input", "elevatr:doublet:1deg"], "unknown control 'elevatr'"),
    (["--input", "elevator:doublet:1deg", "--states", "q,alpha"], "--states"),
    (["--input", "elevator:doublet:1deg", "--amplitudes", "1,-2"], "--amplitudes"),
    (["--input", "elevator:step:40deg"], "beyond its range"),
])
def test_cli_usage_errors_exit_2_with_one_line(tmp_path, monkeypatch, run_cli, argv, words):
    """Bad --input, --states or --amplitudes exit 2 with exactly one stderr line holding the given words
    and write nothing (DESIGN.md's CLI contract)."""
    import jsblin.cli._response as cli_response

    monkeypatch.setattr(cli_response, "_load_model", _fake_loader())
    out = tmp_path / "nothing"
    status, _, err = run_cli(["response", "737", "--condition", "VI", "--duration", "2", "-o", str(out), *argv])
    assert status == 2
    assert words in err and err.count("\n") == 1
    assert not out.exists()
