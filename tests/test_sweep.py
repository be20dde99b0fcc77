"""Sweeps: session reuse, point lists and grids, executors, resume, failures.

The reference for every matrix here is an independent computation: a freshly loaded
:class:`~jsblin.session.Session` trimmed and linearized in this process, or the same
sweep run by another executor. Nothing is compared with numbers copied from our own
output.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

from jsblin.aircraft import named_condition, resolve_config
from jsblin.conditions import explicit_condition
from jsblin.errors import UsageError
from jsblin.linearize import linearize
from jsblin.session import Session
from jsblin.trim import trim


def _fresh(config, root, condition, fcs):
    session = Session(config, root, condition, fcs)
    return linearize(session, trim(session))


@pytest.mark.parametrize("fcs", ["off", "on"])
def test_retargeted_session_is_bit_identical_to_a_fresh_one(fcs):
    """A session retargeted through conditions I-VIII (same Table VI mass) in a shuffled
    order, with a nonlinear run in between, gives exactly the trim, A and B of a freshly
    loaded session at each condition (reference: the fresh sessions). With the FCS on
    the 737's yaw damper filters carry state, which the retarget must reset too."""
    config, root = resolve_config("737")
    ids = ["I", "II", "IV", "VI", "VIII"]
    conditions = {i: named_condition(config, i, cg="aft") for i in ids}
    fresh = {i: _fresh(config, root, conditions[i], fcs) for i in ids}
    order = ids * 2
    random.Random(7).shuffle(order)
    session = Session(config, root, conditions[order[0]], fcs)
    for k, cid in enumerate(order):
        if k:
            session.retarget(conditions[cid])
        tp = trim(session)
        model = linearize(session, tp)
        assert np.array_equal(model.A, fresh[cid].A), cid
        assert np.array_equal(model.B, fresh[cid].B), cid
        assert np.array_equal(model.x0, fresh[cid].x0), cid
        assert model.trim == fresh[cid].trim, cid
        if k == 3:
            # Time integration moves filters, engines and actuators off their trim state.
            u = np.tile(tp.u, (120, 1))
            u[:30, 2] += 2.0
            session.simulate(tp.x, u)


def test_retarget_refuses_another_mass():
    """Session.retarget to another c.g. is a UsageError naming cg_mac: the runtime copy holds weight, c.g.
    and inertias."""
    config, root = resolve_config("737")
    session = Session(config, root, named_condition(config, "VI", cg="fwd"), "off")
    with pytest.raises(UsageError, match="cg_mac"):
        session.retarget(named_condition(config, "VI", cg="aft"))


# --------------------------------------------------------------------------- grids and points

import json  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from jsblin.sweep import (  # noqa: E402
    FAILURE_FILE,
    MODEL_FILE,
    SUMMARY_CSV,
    build_points,
    parse_grid,
    point_condition,
    read_sweep,
    run_sweep,
)
from jsblin.units import ft_to_m  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


@settings(max_examples=200, deadline=None)
@given(start=st.integers(-5000, 5000), step=st.integers(1, 500), count=st.integers(0, 60),
       past=st.integers(0, 499), decimals=st.integers(0, 3))
def test_grid_range_includes_both_ends(start, step, count, past, decimals):
    """START:STOP:STEP gives START + i STEP up to STOP, both ends included, for decimal grids too, within
    1e-12 of integer arithmetic then scaled (hypothesis)."""
    scale = 10.0 ** -decimals
    stop = start + count * step + min(past, step - 1)  # a STOP off the step is not reached
    text = f"{start * scale:.{decimals}f}:{stop * scale:.{decimals}f}:{step * scale:.{decimals}f}"
    values = parse_grid(text, "--x")
    expected = [(start + i * step) * scale for i in range(count + 1)]
    assert len(values) == len(expected)
    for v, e in zip(values, expected):
        assert math.isclose(v, e, rel_tol=1e-12, abs_tol=1e-12)


def test_grid_lists_and_mixtures():
    """Comma-separated values and ranges come in the order given and equal the decimal values exactly (no
    rounding noise; README's grid grammar)."""
    assert parse_grid("0.3:0.5:0.1", "--mach") == [0.3, 0.4, 0.5]
    assert parse_grid("0:10000:5000,20000", "--altitude-ft") == [0.0, 5000.0, 10000.0, 20000.0]
    assert parse_grid("0.8,0.3", "--mach") == [0.8, 0.3]


@pytest.mark.parametrize("text, fragment", [
    ("0.8:0.3:0.05", "runs backwards"),
    ("0:1000:0", "step"),
    ("0:1000:-5", "step"),
    ("0:1000", "START:STOP:STEP"),
    ("abc", "not a number"),
    ("1,,2", "separated by commas"),
    ("0.3,0.3", "appears twice"),
    ("0:1e9:1", "at most"),
])
def test_bad_grids_are_one_line_usage_errors(text, fragment):
    """Each malformed grid (DESIGN.md's START:STOP:STEP grammar) is a one-line UsageError naming the flag
    it came from."""
    with pytest.raises(UsageError, match=fragment) as info:
        parse_grid(text, "--mach")
    assert "\n" not in str(info.value) and "--mach" in str(info.value)


def test_named_points_names_and_count():
    """All 9 conditions of TM-78710 Table VI x 2 c.g. x 2 formulas make exactly 36 points with unique
    readable names and the 737 folder's fcs off."""
    pts = build_points("737", conditions="all", cgs=["fwd", "aft"], points=(3, 5))
    assert len(pts) == 9 * 2 * 2
    names = [p.name for p in pts]
    assert len(set(names)) == len(names)
    assert "737_V_fwd_p5" in names and "737_IX_aft_p3" in names
    assert {p.fcs for p in pts} == {"off"}  # the 737 folder's default


def test_weight_override_keeps_radii_of_gyration():
    """A weight override scales named_condition's inertias by W / W_table within rel 1e-12 (radii of
    gyration kept, README) and keeps c.g. and flaps exactly."""
    config, _ = resolve_config("737")
    table = named_condition(config, "VI", cg="aft")
    (p,) = build_points("737", conditions="VI", cgs=["aft"], weights_kg=[36000.0])
    assert p.name == "737_VI_aft_w36000kg_p5"
    cond = point_condition(p)
    assert cond.weight_kg == 36000.0
    for got, ref in zip(cond.inertia_kg_m2, table.inertia_kg_m2):
        assert math.isclose(got, ref * 36000.0 / table.weight_kg, rel_tol=1e-12)
    assert cond.cg_mac == table.cg_mac and cond.flap_deg == table.flap_deg


def test_grid_points_and_named_configuration_over_a_grid():
    """Grids fly stock mass at the grid's altitude and Mach exactly; --conditions with a grid keeps
    TM-78710 Table VI's configuration (condition I: flaps 40, gear down) and takes the grid's flight
    state."""
    pts = build_points("737", altitudes_ft=[0.0, 5000.0], machs=[0.3, 0.45])
    assert [p.name for p in pts] == ["737_h0ft_M0.30_p5", "737_h0ft_M0.45_p5", "737_h5000ft_M0.30_p5",
                                     "737_h5000ft_M0.45_p5"]
    cond = point_condition(pts[2])
    assert cond.weight_kg is None and cond.altitude_m == ft_to_m(5000.0) and cond.mach == 0.3
    (q,) = build_points("737", conditions="I", altitudes_ft=[1000.0], machs=[0.25])
    cq = point_condition(q)
    assert q.name == "737_I_fwd_h1000ft_M0.25_p5"
    assert cq.altitude_m == ft_to_m(1000.0) and cq.mach == 0.25 and cq.flap_deg == 40.0 and cq.gear_down
    assert cq.table_mach is None


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(cgs=["aft"], altitudes_ft=[0.0], machs=[0.3]), "--cg and --weight-kg need --conditions"),
    (dict(altitudes_ft=[0.0]), "needs a speed"),
    (dict(machs=[0.3]), "--altitude-ft"),
    (dict(altitudes_ft=[0.0], machs=[0.3], vcs_kt=[200.0]), "one grid speed"),
    (dict(altitudes_ft=[200000.0], machs=[0.3]), "--altitude-ft must be between"),
    (dict(conditions="I,XI"), "unknown condition"),
    (dict(conditions="V", cgs=["0.9"]), "outside the range"),
    (dict(), "nothing to sweep"),
])
def test_bad_selections_fail_before_any_work(kwargs, fragment):
    """Each contradictory or out-of-range point selection is a UsageError from build_points, before any
    trim, with the words given."""
    with pytest.raises(UsageError, match=fragment):
        build_points("737", **kwargs)


@pytest.mark.parametrize("extra, fragment", [
    (["--altitude-ft", "0:40000:-5000", "--mach", "0.3"], "step"),
    (["--altitude-ft", "0", "--mach", "0.8:0.3:0.1"], "runs backwards"),
    (["--altitude-ft", "0", "--mach", "0.3", "--cg", "aft"], "need --conditions"),
    (["--conditions", "V", "--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "--workers"),
    (["--conditions", "V", "--scheduler", "127.0.0.1:8786"], "tcp://HOST:PORT"),
    (["--conditions", "V", "--points", "4"], "3, 5 or 7"),
])
def test_cli_usage_errors_are_one_line(extra, fragment, tmp_path, run_cli):
    """`jsblin sweep` with a bad grid or option exits 2 with exactly one stderr line (DESIGN.md's CLI
    contract) and creates no output directory."""
    status, out, err = run_cli(["sweep", "737", "-o", str(tmp_path / "out")] + extra)
    assert status == 2
    assert err.count("\n") == 1 and fragment in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_summary_to_dict_is_its_fields_as_json():
    """SweepSummary.to_dict holds every field and each result's point and figures exactly, and passes
    strict JSON (allow_nan=False) unchanged."""
    from jsblin.sweep import SweepResult, SweepSummary

    (p,) = build_points("737", conditions="V")
    r = SweepResult(point=p, status="ok", computed=True, path="x/linear_model.json", mach=0.9,
                    short_period_damping=0.41)
    s = SweepSummary(out_dir="x", run_id="r1", results=(r,), total=1, ok=1, failed=0, missing=0, skipped=0,
                     computed=1, elapsed_s=2.0, executor="inline", failure_counts=(("TrimError on w_dot", 0),))
    doc = s.to_dict()
    assert json.loads(json.dumps(doc, allow_nan=False)) == doc
    assert doc["results"][0]["point"] == p.to_dict() and doc["results"][0]["short_period_damping"] == 0.41
    assert doc["points_per_s"] == 0.5 and doc["failure_counts"] == [["TrimError on w_dot", 0]]
    assert set(doc) == set(SweepSummary.__dataclass_fields__) | {"points_per_s"}


# --------------------------------------------------------------------------- running


def _matrices(path):
    doc = json.loads(Path(path).read_text())
    return np.array(doc["A"]), np.array(doc["B"]), doc


def test_failing_point_is_recorded_and_the_others_finish(tmp_path):
    """In a sweep of Mach 0.2 and 0.3 at sea level the 0.2 point's record holds exactly the TrimError an
    independent in-process trim raises (w_dot), and the 0.3 point's A and B equal a fresh
    trim-and-linearize bit for bit."""
    from jsblin.conditions import explicit_condition
    from jsblin.errors import TrimError

    pts = build_points("737", altitudes_ft=[0.0], machs=[0.2, 0.3])
    states = []
    summary = run_sweep(pts, tmp_path, workers=1, progress=states.append)
    assert (summary.total, summary.ok, summary.failed, summary.missing) == (2, 1, 1, 0)
    assert summary.failure_counts == (("TrimError on w_dot", 1),)

    config, root = resolve_config("737")
    with pytest.raises(TrimError) as info:
        trim(Session(config, root, explicit_condition("737", altitude_ft=0.0, mach=0.2, vc_kt=None,
                                                      gamma_deg=None), "off"))
    record = json.loads((tmp_path / pts[0].name / FAILURE_FILE).read_text())
    assert record["failure"]["kind"] == "TrimError"
    assert record["failure"]["axis"] == info.value.axis == "w_dot"
    assert record["failure"]["residual"] == info.value.residual
    assert record["failure"]["message"] == str(info.value)
    assert not (tmp_path / pts[0].name / MODEL_FILE).exists()

    A, B, doc = _matrices(tmp_path / pts[1].name / MODEL_FILE)
    ref = _fresh(config, root, explicit_condition("737", altitude_ft=0.0, mach=0.3, vc_kt=None, gamma_deg=None), "off")
    assert np.array_equal(A, ref.A) and np.array_equal(B, ref.B)
    assert [m["name"] for m in doc["modes"]]  # the modes ride along, as in trim-and-linearize

    # Progress: one report at the start, one per point, counts never going back.
    assert [s.done for s in states] == [0, 1, 2] and states[-1].failed == 1 and states[-1].total == 2
    rows = (tmp_path / SUMMARY_CSV).read_text().splitlines()
    assert len(rows) == 3 and rows[0].startswith("name,status")
    by_name = {r.split(",")[0]: r.split(",")[1] for r in rows[1:]}
    assert by_name == {pts[0].name: "failed", pts[1].name: "ok"}


def test_rerun_skips_done_points_and_refuses_another_sweeps_files(tmp_path):
    """A rerun computes and rewrites nothing (same mtimes, exactly), a removed result is computed again
    alone, and another sweep's files under the same name are refused (README: resumable sweeps)."""
    pts = build_points("737", conditions="II,VI", cgs=["fwd", "aft"])
    first = run_sweep(pts, tmp_path, workers=0)
    assert first.computed == 4 and first.ok == 4
    stamp = {p.name: (tmp_path / p.name / MODEL_FILE).stat().st_mtime_ns for p in pts}
    again = run_sweep(pts, tmp_path, workers=0)
    assert (again.computed, again.skipped, again.ok) == (0, 4, 4)
    assert stamp == {p.name: (tmp_path / p.name / MODEL_FILE).stat().st_mtime_ns for p in pts}
    (tmp_path / pts[2].name / MODEL_FILE).unlink()
    third = run_sweep(pts, tmp_path, workers=0)
    assert third.computed == 1 and [r.point.name for r in third.results if r.computed] == [pts[2].name]
    other = build_points("737", conditions="II,VI", cgs=["fwd", "aft"], fcs="on")
    with pytest.raises(UsageError, match="different sweep"):
        run_sweep(other, tmp_path, workers=0)


def test_summary_and_figure_read_the_files(tmp_path):
    """The summary's mode figures equal exactly those in each linear_model.json, and the figure draws one
    series per c.g. through exactly those values (the files are the reference)."""
    import matplotlib

    matplotlib.use("Agg")
    from jsblin.plots import plot_sweep_modes

    pts = build_points("737", conditions="II,VI,VIII", cgs=["fwd", "aft"])
    run_sweep(pts, tmp_path, workers=0)
    summary = read_sweep(pts, tmp_path)
    assert summary.ok == 6
    for r in summary.results:
        doc = json.loads(Path(r.path).read_text())
        sp = next(m for m in doc["modes"] if m["name"] == "short_period")
        dr = next(m for m in doc["modes"] if m["name"] == "dutch_roll")
        assert r.short_period_damping == sp["damping_ratio"]
        assert r.dutch_roll_wn_rad_s == dr["natural_frequency_rad_s"]
        assert r.mach == doc["condition"]["achieved"]["mach"]
    series = summary.series("dutch_roll_damping")
    assert [s.label for s in series] == ["c.g. fwd", "c.g. aft"] and not series[0].connect
    assert sorted(series[1].point_labels) == ["II", "VI", "VIII"]
    artists = plot_sweep_modes(summary)
    lines = artists["dutch_roll_damping"]
    assert len(lines) == 2
    fwd = sorted((r.mach, r.dutch_roll_damping) for r in summary.results if r.point.cg == "fwd")
    assert list(lines[0].get_xdata()) == [m for m, _ in fwd] and list(lines[0].get_ydata()) == [z for _, z in fwd]
    import matplotlib.pyplot as plt

    plt.close(artists["figure"])


def test_sweep_figure_axis_spans_a_tenth_of_the_value():
    """Two points whose damping ratios differ by 0.7 % (0.4965 and 0.5000, issue 17) get a value axis
    at least 0.05 wide (LEAST_SPAN x 0.5) centred on them; points 0.1 and 0.5 apart keep matplotlib's
    own span (wider than that). A stand-in summary: plot_sweep_modes reads only series() and results."""
    from types import SimpleNamespace

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from jsblin.plots import plot_sweep_modes

    def summary(values):
        series = [SimpleNamespace(mach=(0.5, 0.6), value=tuple(values), point_labels=("", ""), label="737",
                                  connect=True)]
        point = SimpleNamespace(aircraft="737", fcs="off")
        return SimpleNamespace(series=lambda column: series, results=[SimpleNamespace(point=point)], ok=2, failed=0)

    art = plot_sweep_modes(summary((0.4965, 0.5000)), columns=(("short_period_damping", "zeta"),))
    y0, y1 = art["short_period_damping"][0].axes.get_ylim()
    assert y1 - y0 == pytest.approx(0.05, rel=1e-9) and (y0 + y1) / 2 == pytest.approx(0.49825, rel=1e-12)
    plt.close(art["figure"])
    art = plot_sweep_modes(summary((0.4, 0.5)), columns=(("short_period_damping", "zeta"),))
    y0, y1 = art["short_period_damping"][0].axes.get_ylim()
    assert y1 - y0 > 0.1
    plt.close(art["figure"])


@pytest.mark.slow
def test_dask_local_cluster_gives_the_local_pools_matrices_bit_for_bit(tmp_path):
    """The same sweep on a Dask LocalCluster (2 worker processes on 127.0.0.1) and on the
    local process pool: A and B identical bit for bit, and both equal to a fresh
    in-process computation (reference), though different processes computed them."""
    distributed = pytest.importorskip("distributed")

    pts = build_points("737", conditions="I,V,IX", cgs=["fwd", "aft"])
    pool_summary = run_sweep(pts, tmp_path / "pool", workers=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        dask_summary = run_sweep(pts, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert pool_summary.ok == dask_summary.ok == len(pts)
    config, root = resolve_config("737")
    for p in pts:
        A1, B1, d1 = _matrices(tmp_path / "pool" / p.name / MODEL_FILE)
        A2, B2, d2 = _matrices(tmp_path / "dask" / p.name / MODEL_FILE)
        assert np.array_equal(A1, A2) and np.array_equal(B1, B2), p.name
        assert d1["sweep"]["worker"] != d2["sweep"]["worker"]
        ref = _fresh(config, root, point_condition(p, config), p.fcs)
        assert np.array_equal(A1, ref.A) and np.array_equal(B1, ref.B), p.name


def _outputs(out: Path) -> dict[str, tuple[str, int, int]]:
    """name -> (run id, mtime ns, inode) of every result file."""
    found = {}
    for path in out.glob(f"*/{MODEL_FILE}"):
        st_ = path.stat()
        found[path.parent.name] = (json.loads(path.read_text())["sweep"]["run_id"], st_.st_mtime_ns, st_.st_ino)
    return found


@pytest.mark.slow
def test_killed_sweep_resumes_with_nothing_lost_and_nothing_repeated(tmp_path):
    """After SIGKILL part-way the same `jsblin sweep` computes exactly the missing points, leaves the first
    run's files untouched (same run id, mtime and inode) and ends with one result per point (README:
    resumable)."""
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "jsblin", "sweep", "737", "--altitude-ft", "2500:22500:2500", "--mach",
           "0.45:0.7:0.05", "-o", str(out), "--workers", "2", "--quiet", "--no-figure"]
    total = 9 * 6
    env = dict(os.environ, PYTHONPATH=str(REPO))
    # its own process group, so the workers the killed parent orphans can be reaped after the check
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                            start_new_session=True)
    deadline = time.monotonic() + 60
    while len(list(out.glob(f"*/{MODEL_FILE}"))) < 8:
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.monotonic() < deadline
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    first = _outputs(out)
    assert 8 <= len(first) < total, "the first run was to be stopped part-way"
    assert len({run for run, _, _ in first.values()}) == 1

    done = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"{total} points: {total} ok, 0 failed; {total - len(first)} computed" in done.stdout
    final = _outputs(out)
    assert len(final) == total
    for name, stamp in first.items():
        assert final[name] == stamp, name
    second_runs = {final[n][0] for n in final if n not in first}
    assert len(second_runs) == 1 and second_runs.isdisjoint({run for run, _, _ in first.values()})
    assert not list(out.glob("*/.*.json"))  # no temporary file left behind


def _moment_arm_ft(session, x, u) -> tuple[float, float]:
    """The x arm (ft) JSBSim transfers the aerodynamic force through at (x, u), and the Mach:
    c.g., reference point and thrust line all at z = 0, so m_total - m_reference_point = -dx fz."""
    session.xdot(x, u)
    g = session.get_property
    mrc = sum(g(f"aero/moment/{n}") for n in ("Cm0", "Cm_alpha", "Cm_de", "Cm_q"))
    return -(g("moments/m-aero-lbsft") - mrc) / g("forces/fbz-aero-lbs"), g("velocities/mach")


def test_retarget_keeps_the_aerodynamic_reference_point_shift(test_root):
    """The jsblin-rpshift test aircraft (an <aero_ref_pt_shift_x>, which JSBSim's model
    re-initialization drops): a session retargeted from 5000 ft 200 kt to 10000 ft 250 kt
    gives exactly the trim, A and B of a fresh session there (reference: the fresh session),
    and in both the force acts 0.05 to 0.15 chord aft of the reference point, at the arm the
    model's table gives at the trim's Mach (hand computation: (cg - rp) - shift cbar, 1e-6 ft)."""
    config, root = resolve_config("jsblin-rpshift", test_root)
    there = explicit_condition(config.name, altitude_ft=10000.0, vc_kt=250.0, mach=None, gamma_deg=None)
    fresh = Session(config, root, there, config.default_fcs)
    tp_fresh = trim(fresh)
    model_fresh = linearize(fresh, tp_fresh)
    session = Session(config, root, explicit_condition(config.name, altitude_ft=5000.0, vc_kt=200.0, mach=None,
                                                       gamma_deg=None), config.default_fcs)
    trim(session)
    session.retarget(there)
    tp = trim(session)
    model = linearize(session, tp)
    assert np.array_equal(model.A, model_fresh.A)
    assert np.array_equal(model.B, model_fresh.B)
    assert model.trim == model_fresh.trim
    for s in (fresh, session):
        arm_ft, mach = _moment_arm_ft(s, tp.x, tp.u)
        # CG and AERORP both at x = 600 in: the arm is the shift alone, aft (body x negative).
        assert arm_ft == pytest.approx(-float(np.interp(mach, [0.2, 0.6], [0.05, 0.15])) * 11.3, abs=1e-6)
