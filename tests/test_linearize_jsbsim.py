"""The linear model of real JSBSim aircraft: against JSBSim's own FGLinearization, other
aircraft from the wheel, file round trips, and the trim-and-linearize command.

Sources: issue 3 "Done when" (eigenvalues of jsblin's A within 0.5 % of FGLinearization's
apart from its altitude-coupled mode, on the stock 737 at 20000 ft Mach 0.735 --fcs on;
two more wheel aircraft by explicit flags; JSON/NPZ/MAT round trips identical); DESIGN.md
(FGLinearization: 12 states Vt, alpha, theta, q, beta, phi, p, psi, r, lat, lon, alt; it
leaves the model with dt = 0, so it gets its own FGFDMExec; the linear_model.json keys).
"""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import jsbsim
import numpy as np
import pytest

from jsblin.linear import load_json, load_mat, load_npz, save_json, save_mat, save_npz, to_axes
from jsblin.linearize import linearize

_FT = 0.3048
_NOT_IN_9_STATE = ("Latitude", "Longitude", "Alt")


def _fglinearization(plain_fdm, session, alt_ft: float, mach: float):
    """JSBSim's FGTrim then FGLinearization on a fresh FGFDMExec of the session's runtime copy."""
    fdm = plain_fdm(session.runtime)
    for i in range(session.n_engines):
        fdm[f"propulsion/engine[{i}]/set-running"] = 1
    fdm["ic/h-sl-ft"] = alt_ft
    fdm["ic/mach"] = mach
    fdm["ic/gamma-deg"] = 0.0
    fdm.run_ic()
    fdm.do_trim(1)
    return jsbsim.FGLinearization(fdm)


def _without_position(lin):
    """FGLinearization's A, B on its 9 attitude/velocity states (lat, lon, alt rows and
    columns dropped), and their names."""
    names = list(lin.x_names)
    keep = [i for i, n in enumerate(names) if n not in _NOT_IN_9_STATE]
    A = np.asarray(lin.system_matrix, dtype=float)
    B = np.asarray(lin.input_matrix, dtype=float)
    return A[np.ix_(keep, keep)], B[keep, :], [names[i] for i in keep]


def _match_eigenvalues(ours: np.ndarray, theirs: np.ndarray) -> tuple[float, list[int]]:
    """Largest relative distance from each of ``ours`` to the nearest of ``theirs`` (the
    heading root, |lambda| < 1e-6 1/s, is held to 1e-6 absolute instead), and the indices
    matched."""
    worst, used = 0.0, []
    for lam in ours:
        d = np.abs(theirs - lam)
        k = int(np.argmin(d))
        used.append(k)
        worst = max(worst, d[k] / abs(lam) if abs(lam) > 1e-6 else d[k] / 1e-6 * 0.005)
    return worst, used


@pytest.fixture(scope="module")
def stock_737(trimmed, plain_fdm):
    s, tp = trimmed("737", altitude_ft=20000.0, mach=0.735, fcs="on")
    model = linearize(s, tp, points=5)
    lin = _fglinearization(plain_fdm, s, 20000.0, 0.735)
    return s, tp, model, lin


def test_eigenvalues_match_fglinearization_on_the_stock_737(stock_737):
    """Stock 737 at 20000 ft, Mach 0.735, --fcs on: each eigenvalue of jsblin's A is within 0.5 % of its
    own eigenvalue of JSBSim's FGLinearization without the position states (and more than 5 % off with
    them)."""
    # FGLinearization's lat, lon and altitude states are dropped, leaving Vt, alpha, theta, q, beta,
    # phi, p, psi, r: jsblin's state space in other coordinates. Its altitude/density root shifts the
    # phugoid by about 15 %, which the last check shows, so dropping it is necessary, not cosmetic.
    _, _, model, lin = stock_737
    A9, _, _ = _without_position(lin)
    ours = np.linalg.eigvals(model.A)
    worst, used = _match_eigenvalues(ours, np.linalg.eigvals(A9))
    assert worst <= 0.005, worst
    assert sorted(used) == list(range(9))
    # With the altitude state kept, the phugoid moves by far more than 0.5 %.
    full = np.linalg.eigvals(np.asarray(lin.system_matrix, dtype=float))
    worst_full, _ = _match_eigenvalues(ours, full)
    assert worst_full > 0.05


def test_matrices_match_fglinearization_entry_by_entry(stock_737):
    """Same point: jsblin's wind-form A and B against FGLinearization's 9-state block, each entry within
    0.5 % plus 1e-4 of its row's largest entry plus 1e-10."""
    # Vt is converted to m/s and the thrust column times dT/d(throttle) gives FGLinearization's throttle
    # command. The row term covers FGLinearization's start from FGTrim's 1e-3 ft/s^2 trim and its 1e-4
    # steps; 1e-10 covers rows that are zero but for rounding (B's beta_dot row).
    _, _, model, lin = stock_737
    A9, B9, names = _without_position(lin)
    order = [names.index(n) for n in ("Vt", "Alpha", "Q", "Theta", "Beta", "P", "R", "Phi", "Psi")]
    scale = np.ones(9)
    scale[0] = _FT  # Vt ft/s -> m/s
    A_ref = A9[np.ix_(order, order)] * scale[:, None] / scale[None, :]
    B9 = B9[order, :] * scale[:, None]
    wind = to_axes(model, "wind")
    assert wind.states == ("vt", "alpha", "q", "theta", "beta", "p", "r", "phi", "psi")
    u_names = list(lin.u_names)
    dT = model.provenance["input_map"]["thrust"]["per_control_unit"]
    ours_b = {"ThtlCmd": wind.B[:, wind.inputs.index("thrust")] * dT,
              "DeCmd": wind.B[:, wind.inputs.index("elevator")],
              "DaCmd": wind.B[:, wind.inputs.index("aileron")],
              "DrCmd": wind.B[:, wind.inputs.index("rudder")]}
    B_ref = np.column_stack([B9[:, u_names.index(k)] for k in ours_b])
    B_ours = np.column_stack(list(ours_b.values()))
    for ours, ref, what in ((wind.A, A_ref, "A"), (B_ours, B_ref, "B")):
        tol = 0.005 * np.abs(ref) + 1e-4 * np.max(np.abs(ref), axis=1, keepdims=True) + 1e-10
        bad = np.argwhere(np.abs(ours - ref) > tol)
        assert bad.size == 0, [(what, int(i), int(j), ours[i, j], ref[i, j]) for i, j in bad]


def _short_period_like(A: np.ndarray) -> list[complex]:
    """Complex pairs of the longitudinal block (u, w, q, theta) faster than 0.5 rad/s and
    damped (0 < zeta < 1)."""
    lam = np.linalg.eigvals(A[:4, :4])
    return [z for z in lam if z.imag > 0 and abs(z) > 0.5 and 0 < -z.real / abs(z) < 1]


@pytest.mark.parametrize("aircraft, alt_ft, mach", [("A320", 20000.0, 0.6), ("global5000", 20000.0, 0.6)])
def test_other_wheel_aircraft_work_by_explicit_flags(trimmed, plain_fdm, aircraft, alt_ft, mach):
    """Wheel aircraft without a jsblin folder, by explicit flags (issue 3): trim residuals within 1e-6
    m/s^2 and 1e-7 rad/s^2, finite A and B, one short-period-like pair, eigenvalues within 0.5 % of
    FGLinearization's."""
    # The F-16, whose FCS holds filter states the 9-state model cannot carry, is not used; the piston
    # c172p has a test of its own below.
    s, tp = trimmed(aircraft, altitude_ft=alt_ft, mach=mach)
    assert tp.converged and tp.how == "level"
    xd = s.xdot(tp.x, tp.u)
    assert np.max(np.abs(xd[[0, 1, 4]])) <= 1e-6 and np.max(np.abs(xd[[2, 5, 6]])) <= 1e-7
    model = linearize(s, tp)
    assert np.all(np.isfinite(model.A)) and np.all(np.isfinite(model.B))
    assert model.A.shape == (9, 9) and model.B.shape == (9, len(s.controls))
    assert len(_short_period_like(model.A)) == 1
    A9, _, _ = _without_position(_fglinearization(plain_fdm, s, alt_ft, mach))
    worst, used = _match_eigenvalues(np.linalg.eigvals(model.A), np.linalg.eigvals(A9))
    assert worst <= 0.005 and sorted(used) == list(range(9)), worst


def test_json_npz_mat_round_trips_of_a_real_737_model(trimmed, tmp_path):
    """A real 737 condition V model saved and loaded as JSON, NPZ and MAT comes back bit for bit
    (np.array_equal) with the same names, units, points and steps (DESIGN.md's file formats)."""
    s, tp = trimmed("737", condition="V")
    model = linearize(s, tp)
    for fmt, save, load in (("json", save_json, load_json), ("npz", save_npz, load_npz),
                            ("mat", save_mat, load_mat)):
        path = tmp_path / f"linear_model.{fmt}"
        save(model, path)
        back = load(path)
        for field in ("A", "B", "A_error", "B_error", "x0", "u0", "xdot0"):
            assert np.array_equal(np.asarray(getattr(back, field)), np.asarray(getattr(model, field))), (fmt, field)
        for field in ("states", "state_units", "inputs", "input_units", "points", "axes", "aircraft"):
            assert tuple(np.atleast_1d(getattr(back, field))) == tuple(np.atleast_1d(getattr(model, field))), \
                (fmt, field)
        assert dict(back.steps) == dict(model.steps), fmt


def test_trim_and_linearize_command_writes_the_documented_files(tmp_path):
    """`jsblin trim-and-linearize 737 --condition V -o DIR --format json,npz,mat` (a real
    subprocess): exit 0, the three files and the s-plane map (a PNG that decodes to a picture, not a
    blank), and linear_model.json with DESIGN.md's keys and shapes; its A equals the NPZ's and the
    MAT's exactly."""
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "jsblin", "trim-and-linearize", "737", "--condition", "V",
                           "-o", str(out), "--format", "json,npz,mat"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    files = sorted(p.name for p in out.iterdir())
    assert files == ["linear_model.json", "linear_model.mat", "linear_model.npz", "s_plane.png"]
    import matplotlib.image

    picture = matplotlib.image.imread(out / "s_plane.png")
    assert picture.shape[0] > 300 and picture.shape[1] > 500 and float(picture[..., :3].std()) > 0.05
    doc = json.loads((out / "linear_model.json").read_text(encoding="utf-8"))
    for key in ("aircraft", "condition", "trim", "states", "state_units", "inputs", "input_units",
                "x0", "u0", "xdot0", "A", "B", "jacobian", "modes"):
        assert key in doc, key
    assert doc["aircraft"] == "737"
    assert doc["condition"]["id"] == "V" and "achieved" in doc["condition"]
    for key in ("converged", "how", "residuals", "properties"):
        assert key in doc["trim"], key
    assert doc["trim"]["converged"] is True and doc["trim"]["how"] == "level"
    assert max(abs(v) for v in doc["trim"]["residuals"].values()) <= 1e-6
    assert "ic/u-fps" in doc["trim"]["properties"]
    assert doc["states"] == ["u", "w", "q", "theta", "v", "p", "r", "phi", "psi"]
    assert "thrust" in doc["inputs"] and doc["input_units"][doc["inputs"].index("thrust")] == "N"
    n, m = len(doc["states"]), len(doc["inputs"])
    assert np.asarray(doc["A"]).shape == (n, n) and np.asarray(doc["B"]).shape == (n, m)
    assert len(doc["x0"]) == n and len(doc["xdot0"]) == n and len(doc["u0"]) == m
    assert doc["jacobian"]["points"] == 5
    assert set(doc["states"]) | set(doc["inputs"]) <= set(doc["jacobian"]["steps"])
    mode_keys = {"name", "eigenvalues", "damping_ratio", "natural_frequency_rad_s", "period_s", "t_half_s",
                 "t_double_s", "time_constant_s"}
    assert doc["modes"] and all(mode_keys <= set(mode) for mode in doc["modes"])
    assert {"short_period", "phugoid", "dutch_roll"} <= {mode["name"] for mode in doc["modes"]}
    A = np.asarray(doc["A"], dtype=float)
    assert np.array_equal(load_npz(out / "linear_model.npz").A, A)
    assert np.array_equal(load_mat(out / "linear_model.mat").A, A)


def test_propeller_aircraft_c172p_by_explicit_flags(trimmed):
    """JSBSim's piston c172p at 4000 ft, 100 kt CAS: f(x0) agrees within 1e-9 after a slow and after a fast
    evaluation (FGPropulsion's steady RPM, as FGTrim), the trim is level within 1e-6 m/s^2 and 1e-7
    rad/s^2, and thrust responds to the throttle."""
    # A propeller's RPM is a state the 9-state model does not carry: without the steady-state solve the
    # RPM, and the thrust, stayed where the last evaluation left them.
    # A propeller's RPM is a state the 9-state model does not carry: without the steady-state solve the
    # RPM, and the thrust, stayed where the last evaluation left them.
    s, tp = trimmed("c172p", altitude_ft=4000.0, vc_kt=100.0)
    assert tp.converged and tp.how == "level"
    x_slow, u_low = tp.x * np.array([0.8, 1, 1, 1, 1, 1, 1, 1, 1]), tp.u.copy()
    u_low[s.throttle_index] = 0.3
    x_fast, u_full = tp.x * np.array([1.2, 1, 1, 1, 1, 1, 1, 1, 1]), tp.u.copy()
    u_full[s.throttle_index] = 1.0
    s.xdot(x_slow, u_low)
    after_slow = s.xdot(tp.x, tp.u)
    s.xdot(x_fast, u_full)
    after_fast = s.xdot(tp.x, tp.u)
    assert np.max(np.abs(after_slow - after_fast)) < 1e-9
    assert np.max(np.abs(after_fast[[0, 1, 4]])) <= 1e-6 and np.max(np.abs(after_fast[[2, 5, 6]])) <= 1e-7
    model = linearize(s, tp)
    k = model.inputs.index("thrust")
    assert np.all(np.isfinite(model.B)) and model.B[0, k] > 0  # more thrust, more u_dot
    assert len(_short_period_like(model.A)) == 1


def test_root_dir_aircraft_work_the_same_way(tmp_path):
    """`--root DIR` (issue 2): the A320 copied into a JSBSim root of its own (its engines and
    systems linked from the wheel) trims and linearizes to exactly the matrices of the
    wheel's A320 at the same flags: the runtime copy is built from whichever root holds the
    model, and nothing else differs."""
    import shutil


    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session
    from jsblin.trim import trim

    wheel = Path(jsbsim.get_default_root_dir())
    root = tmp_path / "root"
    (root / "aircraft").mkdir(parents=True)
    shutil.copytree(wheel / "aircraft" / "A320", root / "aircraft" / "A320")
    for sub in ("engine", "systems"):
        (root / sub).symlink_to(wheel / sub)
    models = []
    for r in (None, root):
        config, jroot = resolve_config("A320", r)
        cond = explicit_condition("A320", altitude_ft=20000.0, mach=0.6, vc_kt=None, gamma_deg=None)
        s = Session(config, jroot, cond, "on")
        models.append(linearize(s, trim(s)))
    assert np.array_equal(models[0].A, models[1].A) and np.array_equal(models[0].B, models[1].B)
