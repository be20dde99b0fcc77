"""``jsblin root-locus`` and ``jsblin stability-map`` for the twin-jet fighter (AEDC-TR-75 Sec. 5).

Independent computations: the spiral crossing of the Cl_beta locus where F_0(Cl_beta) = 0
(F_0 is affine in Cl_beta: two coefficient evaluations give it) and the acceptance
figures of the issue (0.002 accuracy, 20x fewer solves than a grid).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from jsblin.cli import main
from jsblin.stability.lateral import lateral_equation, load_lateral_aircraft


@pytest.fixture(scope="module")
def locus_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("locus")
    status = main(["root-locus", "twinjet-fighter", "--param", "Clb", "--range", "-0.6,0.3", "-o", str(out)])
    return status, out


@pytest.fixture(scope="module")
def map_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("map")
    status = main(["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--limits=-0.3,0.3,-0.3,0.3",
                   "--lines", "lambda,damping", "-o", str(out)])
    return status, out


def test_root_locus_command_writes_the_locus(locus_run):
    """root_locus.json holds the poles (Sec. 5.4's base roots), both branches to the
    range ends, and the first crossing into instability: the spiral root at zero where
    F_0(Cl_beta) = 0, to 1e-8; PNG and SVG figures beside it."""
    status, out = locus_run
    assert status == 0
    doc = json.loads((out / "root_locus.json").read_text())
    assert doc["parameter"] == "Clb" and doc["aircraft"] == "twinjet-fighter"
    poles = sorted(complex(*p).real for p in doc["poles"])
    assert poles[0] == pytest.approx(-0.4956, abs=5e-4)
    ends = {b["direction"]: b["values"][-1] for b in doc["branches"]}
    assert ends == {"decreasing": pytest.approx(-0.6), "increasing": pytest.approx(0.3)}
    eq = lateral_equation(load_lateral_aircraft("twinjet-fighter"))
    f_a, f_b = (eq.coefficients(eq.point({"Clb": v}))[0] for v in (0.0, 1.0))
    clb_zero = -f_a / (f_b - f_a)
    up = next(b for b in doc["branches"] if b["direction"] == "increasing")
    assert up["first_unstable"]["mode"] == "spiral"
    assert up["first_unstable"]["value"] == pytest.approx(clb_zero, abs=1e-8)
    assert doc["solves"] < 30 and doc["exact_solves"] > doc["solves"]
    for name in ("root_locus.png", "root_locus.svg"):
        assert (out / name).stat().st_size > 1000
    assert (out / "root_locus.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_stability_map_command_writes_the_map(map_run):
    """stability_map.json: ``boundary`` polylines of [x, y] points, each with its crossing
    root (spiral and Dutch roll segments, limit lines), the base point (0.0808, -0.157),
    the limits, ``solves`` (at least 20x fewer than the 22801 of an eigenvalue grid of
    0.002 accuracy), the error estimates, the lines, and the Routh-Hurwitz verification
    (every traced point within 0.002); the Fig. 11-13 figures as PNG and SVG."""
    status, out = map_run
    assert status == 0
    doc = json.loads((out / "stability_map.json").read_text())
    assert doc["base_point"] == pytest.approx([0.0808, -0.157])
    assert doc["limits"] == [-0.3, 0.3, -0.3, 0.3]
    modes = {(s["crossing"], s["mode"]) for s in doc["boundary"]}
    assert modes == {("complex", "dutch_roll"), ("real", "spiral"), ("limit", None)}
    for s in doc["boundary"]:
        pts = np.array(s["points"])
        assert pts.ndim == 2 and pts.shape[1] == 2
        assert np.all(pts >= -0.3 - 1e-12) and np.all(pts <= 0.3 + 1e-12)
    assert doc["solves"] * 20 <= doc["verification"]["solves"]["eigenvalue_grid_same_accuracy"] == 22801
    assert doc["verification"]["max_distance"] <= 0.002 and doc["verification"]["coverage_gap"] <= 0.01
    assert set(doc["error_estimates"]) >= {"max_product_error", "max_sum_error"}
    assert {ln["kind"] for ln in doc["lines"]} == {"lambda", "damping"}
    assert len(doc["multiple_root_points"]) == 1 and np.hypot(*doc["multiple_root_points"][0]["point"]) < 0.002
    for stem in ("stability_map", "stability_map_real_roots", "stability_map_complex_roots"):
        for suffix in (".png", ".svg"):
            assert (out / f"{stem}{suffix}").stat().st_size > 1000
    assert not list(out.glob(".*"))  # no temporary files left behind


@pytest.mark.parametrize("argv, message", [
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Cmq"], "unknown design parameter 'Cmq'; allowed: CYb"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb"], "--params takes two names"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--limits", "0.3,-0.3,-0.3,0.3"], "XMIN < XMAX"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--limits", "-0.3,0.3,0.0,0.3"], "must lie inside"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--limits", "a,b,c,d"], "comma-separated numbers"),
    (["stability-map", "twinjet-fighter", "--params", "Cnb,Clb", "--lines", "ratio"], "unknown kind 'ratio'"),
    (["stability-map", "f-16", "--params", "Cnb,Clb"], "unknown aircraft 'f-16': no jsblin folder (737, twinjet-fighter)"),
    (["root-locus", "twinjet-fighter", "--param", "Cxx"], "unknown design parameter 'Cxx'"),
    (["root-locus", "737", "--param", "Clb"], "unknown lateral aircraft '737'; allowed: twinjet-fighter"),
    (["root-locus", "twinjet-fighter", "--param", "Clb", "--range", "0,0.3"], "must contain its base value"),
    (["root-locus", "twinjet-fighter", "--param", "Clb", "--tolerance", "-1"], "--tolerance must be a positive"),
])
def test_bad_arguments_are_one_line_usage_errors(argv, message, tmp_path, run_cli):
    """Exit status 2, one line on stderr naming what was wrong, no traceback, no output."""
    out = tmp_path / "out"
    status, _, err = run_cli(argv + ["-o", str(out)])
    assert status == 2
    assert message in err and err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()
