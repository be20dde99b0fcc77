"""Stacked sweeps (issue 15 item 4): models.npz / models.mat over the grid and ModelSchedule.at --
exact at grid points, bounded by the cell's corners between them (multilinear interpolation),
no extrapolation; the files load in numpy and scipy.io; a real sweep writes them."""

import json

import numpy as np
import pytest

import jsblin
from jsblin.errors import UsageError
from jsblin.linear import LinearModel, save_json
from jsblin.schedule import load_sweep, write_stack
from jsblin.sweep import SweepPoint, SweepResult

ALTS = (0.0, 5000.0, 10000.0)
MACHS = (0.3, 0.4)


def _model(alt, mach, seed):
    rng = np.random.default_rng(seed)
    n, m = 3, 2
    return LinearModel(aircraft="toy", states=("u", "w", "q"), state_units=("m/s", "m/s", "rad/s"),
                       inputs=("elevator", "thrust"), input_units=("deg", "N"), x0=rng.normal(size=n),
                       u0=rng.normal(size=m), xdot0=np.zeros(n), A=rng.normal(size=(n, n)), B=rng.normal(size=(n, m)),
                       A_error=np.zeros((n, n)), B_error=np.zeros((n, m)),
                       condition={"achieved": {"altitude_m": alt * 0.3048, "mach": mach}},
                       provenance={"controls_u0": {"elevator": -1.0, "throttle": 0.5}})


@pytest.fixture
def stack_dir(tmp_path):
    results = []
    seed = 0
    # Points in a scrambled order: the grid comes from their coordinates, not their order.
    for mach in MACHS[::-1]:
        for alt in ALTS:
            seed += 1
            name = f"toy_h{alt:g}_M{mach:g}"
            point = SweepPoint(name=name, aircraft="toy", root=None, fcs="on", altitude_ft=alt, mach=mach)
            (tmp_path / name).mkdir()
            path = save_json(_model(alt, mach, seed), tmp_path / name / "linear_model.json")
            results.append(SweepResult(point=point, status="ok", computed=True, path=str(path)))
    write_stack(tmp_path, results)
    return tmp_path


def test_exact_at_grid_points_and_bounded_between(stack_dir):
    """at() returns every grid point's matrices bit for bit; at a cell's centre every entry of A,
    B, C, D lies between the smallest and largest corner value (and is their mean, rel 1e-12)."""
    s = load_sweep(stack_dir)
    assert s.coordinates == ("altitude_ft", "mach") and s.shape == (3, 2)
    assert repr(s) == ("ModelSchedule(toy, body axes: altitude_ft (3) x mach (2), 6 of 6 points with a model; "
                       "3 states, 2 inputs, 3 outputs)")
    for i, alt in enumerate(ALTS):
        for j, mach in enumerate(MACHS):
            got = s.at(altitude_ft=alt, mach=mach)
            ref = json.loads((stack_dir / f"toy_h{alt:g}_M{mach:g}" / "linear_model.json").read_text())
            assert np.array_equal(got.A, np.array(ref["A"])) and np.array_equal(got.C, np.array(ref["C"]))
    mid = s.at(altitude_ft=2500.0, mach=0.35)
    for key in ("A", "B", "C", "D"):
        corners = getattr(s, key)[0:2, 0:2]
        value = getattr(mid, key)
        assert np.all(value >= corners.min(axis=(0, 1)) - 1e-15) and np.all(value <= corners.max(axis=(0, 1)) + 1e-15)
        assert np.allclose(value, corners.mean(axis=(0, 1)), rtol=1e-12, atol=1e-15)


def test_refuses_extrapolation_and_unknown_names(stack_dir):
    s = load_sweep(stack_dir)
    with pytest.raises(UsageError, match="outside the schedule's 0 to 10000"):
        s.at(altitude_ft=12000.0, mach=0.3)
    with pytest.raises(UsageError, match="unknown coordinate 'vc_kt'"):
        s.at(altitude_ft=0.0, mach=0.3, vc_kt=200.0)
    with pytest.raises(UsageError, match="mach missing"):
        s.at(altitude_ft=0.0)


def test_files_load_in_their_tools(stack_dir):
    """models.npz with numpy, models.mat with scipy.io: shapes grid + (n, n), names and the
    operating-point table; python-control systems for every point."""
    import scipy.io

    with np.load(stack_dir / "models.npz") as z:
        assert z["A"].shape == (3, 2, 3, 3) and z["C"].shape == (3, 2, 3, 3) and list(z["inputs"]) == ["elevator",
                                                                                                       "thrust"]
        assert list(z["op_names"])[:2] == ["altitude_m", "mach"] and z["op"].shape == (3, 2, 10)
        assert np.allclose(z["op"][..., 1], np.array(MACHS)[None, :])
    mat = scipy.io.loadmat(stack_dir / "models.mat")
    assert mat["B"].shape == (3, 2, 3, 2) and mat["grid_shape"].tolist() == [[3.0, 2.0]]
    systems = load_sweep(stack_dir).to_control()
    assert systems.shape == (3, 2) and systems[2, 1].output_units["q"] == "rad/s"


def test_a_sweep_writes_its_stack(tmp_path, jsblin_cache):
    """A real 2-point sweep (737 conditions V and VI, in-process) stacks the models of its
    linear_model.json files; at(condition="VI") is that point's model bit for bit."""
    points = jsblin.build_points("737", conditions="V,VI", fcs="off")
    jsblin.run_sweep(points, tmp_path, workers=0)
    s = jsblin.load_sweep(tmp_path)
    assert s.coordinates == ("condition",) and s.values["condition"] == ("V", "VI")
    ref = jsblin.load_json(tmp_path / points[1].name / "linear_model.json")
    got = s.at(condition="VI")
    assert np.array_equal(got.A, ref.A) and np.array_equal(got.D, ref.D) and got.outputs == ref.outputs
