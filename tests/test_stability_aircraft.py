"""Cnb-Clb stability maps of the trimmed JSBSim 737, checked against the nonlinear model.

Sources and independent computations:

- AEDC-TR-75 Sec. 5.3-5.4 (the map's structure: a boundary that closes or ends on the
  limits, each stretch named by the root that crosses there);
- the patched nonlinear JSBSim 737 (derivative increments set, re-trimmed and
  re-linearized by TM-78710's JACMAT) for the verification points;
- the determinant of the lateral matrix written out with numpy: the spiral boundary is
  where a real root is zero, i.e. det A(X) = 0, and det A is affine in (Cnb, Clb)
  because both only change the v column;
- the Routh-Hurwitz conditions of the quartic (a0 = 0 for a real root at zero, the
  Hurwitz determinant Delta3 = a3 a2 a1 - a1^2 - a3^2 a0 = 0 for a complex pair on the
  imaginary axis), from numpy's characteristic polynomial of A(X).
"""

from __future__ import annotations

import numpy as np
import pytest

from jsblin import derivatives as D
from jsblin.stability.boundary import BoundarySample, base_point_margin
from jsblin.stability.lateral import lateral_problem

LIMITS = (-0.2, 0.6, -0.4, 0.2)


def _mapped(condition: str, fcs: str):
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session
    from jsblin.stability.region import stability_map
    from jsblin.trim import trim

    config, root = resolve_config("737")
    s = Session(config, root, named_condition(config, condition), fcs, D.increment_patch())
    tp = trim(s)
    prob = lateral_problem(linearize(s, tp), D.measure_lateral_derivatives(s, tp))
    eq = prob.equation(("Cnb", "Clb"))
    smap = stability_map(eq, "Cnb", "Clb", LIMITS)
    ver = D.verify_boundary_points(s, prob, smap, 5)
    return dict(session=s, problem=prob, eq=eq, map=smap, verification=ver, trim=tp)


@pytest.fixture(scope="module", params=["V", "VI"])
def mapped(request):
    """The bare-airframe 737 at Table VI condition V or VI, mapped and verified."""
    return _mapped(request.param, "off")


def _hurwitz(prob, cnb: float, clb: float) -> tuple[float, float]:
    """(a0, Delta3) of the lateral quartic lambda^4 + a3 lambda^3 + a2 lambda^2 + a1 lambda + a0
    at (Cnb, Clb), written out from numpy's characteristic polynomial of A(X): a real root
    crosses zero where a0 = det A = 0, a complex pair crosses the imaginary axis where the
    Hurwitz determinant Delta3 = a3 a2 a1 - a1^2 - a3^2 a0 = 0 (Routh-Hurwitz, quartic)."""
    _, a3, a2, a1, a0 = np.poly(prob.matrix({"Cnb": cnb, "Clb": clb}))
    return float(a0), float(a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0)


def test_verification_points_are_on_the_nonlinear_boundary(mapped):
    """Five traced boundary points, each projected along the trace's normal onto the affine
    model's exact boundary and re-flown there in the patched, re-trimmed and re-linearized
    JSBSim model:

    - the projection moves each point by less than the tracer's zone (1/300 of the limit
      widths, measured as the tracer measures it: each axis divided by its width), and the
      projected point is on the exact boundary: the Routh-Hurwitz function of its crossing
      (a0 for the spiral, Delta3 for the Dutch roll; numpy's characteristic polynomial)
      changes sign within 1e-8 per rad along the normal;
    - |max Re lambda| < 0.005 1/s there after re-linearization (issue 7), and within 1e-5
      1/s of the affine model's value (about 0): the increments reproduce the nonlinear
      model;
    - the re-linearized crossing (bracketed solve, converged) lies within the zone of the
      traced boundary."""
    ver, smap, prob = mapped["verification"], mapped["map"], mapped["problem"]
    assert len(ver.points) == 5
    assert {p.crossing for p in ver.points} == {"spiral", "dutch_roll"}
    assert ver.zone == smap.zone and ver.scales == pytest.approx((LIMITS[1] - LIMITS[0], LIMITS[3] - LIMITS[2]))
    for p in ver.points:
        assert p.projection_converged, p.projection_note
        assert p.projection_scaled < smap.zone
        q, n = np.array(p.point), np.array(p.normal)
        assert np.allclose(q, np.array(p.traced_point) + p.projection_offset * n, atol=1e-15)
        which = 0 if p.crossing == "spiral" else 1
        lo, hi = _hurwitz(prob, *(q - 1e-8 * n))[which], _hurwitz(prob, *(q + 1e-8 * n))[which]
        assert lo * hi < 0, (p.crossing, lo, hi)
        assert abs(p.predicted_max_real_part) < 1e-10
        assert abs(p.max_real_part) < 0.005
        assert abs(p.max_real_part - p.predicted_max_real_part) < 1e-5
        assert p.offset_converged, p.offset_note
        assert p.crossing_scaled < smap.zone
        assert p.crossing_offset == pytest.approx(p.projection_offset + p.model_offset, abs=1e-15)
        assert p.trim_how == mapped["trim"].how
        assert p.increments == pytest.approx({"Cnb": q[0] - smap.base_point[0], "Clb": q[1] - smap.base_point[1]})
    assert ver.converged and ver.max_abs_real_part < 0.005 and ver.max_projection_scaled < smap.zone
    # the increments are reset: the session flies the measured aircraft again
    assert all(v == 0.0 for v in D.get_increments(mapped["session"]).values())


def test_verification_does_not_depend_on_where_the_trace_put_its_points(mapped):
    """The same boundary points moved off the trace by half a zone either way along their
    normals (as a less accurate tracer would leave them) project back onto the same points
    of the affine boundary (1e-9 per rad), and the re-flown values do not change (1e-9 1/s):
    the verification checks the model, not the tracer."""
    smap, ver = mapped["map"], mapped["verification"]
    widths = np.array(ver.scales)
    pts = np.array([p.traced_point for p in ver.points])
    nrm = np.array([p.normal for p in ver.points])
    for sign in (-1.0, 1.0):
        shift = sign * 0.5 * smap.zone / np.hypot(*(nrm / widths).T)
        moved = BoundarySample(points=pts + shift[:, None] * nrm, normals=nrm,
                                 polyline=(0,) * len(pts), segment=(0,) * len(pts))
        again = D.verify_points(mapped["session"], mapped["problem"], smap.names, moved,
                                [p.crossing for p in ver.points], scales=ver.scales, zone=ver.zone)
        for a, b in zip(again.points, ver.points):
            assert a.projection_converged and 0.4 * smap.zone < a.projection_scaled < 0.6 * smap.zone + b.projection_scaled
            assert np.allclose(a.point, b.point, rtol=0, atol=1e-9)
            assert abs(a.max_real_part - b.max_real_part) < 1e-9


def _on_rectangle(p: np.ndarray, tol: float = 1e-9) -> bool:
    x0, x1, y0, y1 = LIMITS
    return (min(abs(p[0] - x0), abs(p[0] - x1)) < tol and y0 - tol <= p[1] <= y1 + tol) or \
           (min(abs(p[1] - y0), abs(p[1] - y1)) < tol and x0 - tol <= p[0] <= x1 + tol)


def test_boundary_closes_or_ends_on_the_limits(mapped):
    """As the fighter's Fig. 11: the trace returns to its start, consecutive stretches join,
    and the limit stretches run along the limit rectangle. Only the spiral and the Dutch
    roll bound the region: the spiral above (Clb below 0.03, out to the right limit), the
    Dutch roll on the left and below, from the multiple-root point near the origin (within
    0.03 in both) down to the lower limit, where the limit walk takes over."""
    smap = mapped["map"]
    assert smap.closed and smap.base_stable
    segs = smap.boundary
    for a, b in zip(segs, segs[1:] + segs[:1]):
        assert np.allclose(a.points[-1], b.points[0], atol=1e-9)
    for s in segs:
        if s.crossing == "limit":
            assert all(_on_rectangle(p) for p in s.points)
    modes = [s.mode for s in segs if s.crossing != "limit"]
    assert set(modes) == {"spiral", "dutch_roll"}
    for s in segs:
        if s.mode == "spiral":
            assert np.all(s.points[:, 1] < 0.03) and np.max(s.points[:, 0]) == pytest.approx(LIMITS[1])
    dutch = np.vstack([s.points for s in segs if s.mode == "dutch_roll"])
    assert np.min(dutch[:, 1]) == pytest.approx(LIMITS[2]) and np.max(dutch[:, 1]) < 0.03
    assert len(smap.multiple_root_points) == 1
    assert np.all(np.abs(smap.multiple_root_points[0].point) < 0.03)


def test_dutch_roll_boundary_is_where_the_hurwitz_determinant_vanishes(mapped):
    """The Dutch-roll stretch against Delta3(Cnb, Clb) = 0 solved directly (numpy's
    characteristic polynomial, brentq on the largest zero in Cnb at fixed Clb, scanned from
    Cnb = 0.4 down): at Clb = -0.05, -0.2 and -0.35 the traced Cnb lies within the zone
    (1/300 of the Cnb width). The boundary's Cnb grows as Clb goes more negative (more
    dihedral effect needs more weathercock stability)."""
    from scipy.optimize import brentq

    prob, smap = mapped["problem"], mapped["map"]
    dutch = np.vstack([s.points for s in smap.boundary if s.mode == "dutch_roll"])
    order = np.argsort(dutch[:, 1])
    found = []
    for clb in (-0.05, -0.2, -0.35):
        grid = np.linspace(0.4, -0.2, 241)
        d3 = np.array([_hurwitz(prob, c, clb)[1] for c in grid])
        k = int(np.flatnonzero(np.sign(d3[1:]) != np.sign(d3[:-1]))[0])
        cnb = brentq(lambda c: _hurwitz(prob, c, clb)[1], grid[k + 1], grid[k], xtol=1e-12)
        traced = np.interp(clb, dutch[order, 1], dutch[order, 0])
        assert abs(traced - cnb) < smap.zone * (LIMITS[1] - LIMITS[0]), (clb, traced, cnb)
        found.append(cnb)
    assert found[0] < found[1] < found[2]


def test_spiral_boundary_is_where_the_lateral_determinant_vanishes(mapped):
    """The spiral stretch against det A(Cnb, Clb) = 0 solved directly: det is affine in
    (Cnb, Clb) (both change only A's v column), so at the base Cnb the boundary's Clb is
    base - det0 / (d det / d Clb). The trace there agrees within the zone (0.002)."""
    prob, smap = mapped["problem"], mapped["map"]
    cnb0, clb0 = smap.base_point
    det = lambda clb: np.linalg.det(prob.matrix({"Cnb": cnb0, "Clb": clb}))
    slope = det(clb0 + 0.01) - det(clb0)
    clb_star = clb0 - det(clb0) * 0.01 / slope
    assert abs(det(clb_star)) < 1e-9 * abs(det(clb0))
    spiral = np.vstack([s.points for s in smap.boundary if s.mode == "spiral"])
    order = np.argsort(spiral[:, 0])
    traced = np.interp(cnb0, spiral[order, 0], spiral[order, 1])
    assert abs(traced - clb_star) < smap.zone * (LIMITS[3] - LIMITS[2])
    # the base point is stable and below the spiral line (more negative Clb)
    assert clb_star > clb0


def test_base_point_margin_matches_the_determinant_line(mapped):
    """The base point's one-parameter margin in Clb is the distance to det A = 0 (above),
    within the zone; the nearest boundary is the spiral's, and the straight-line distance
    to it is at most the Clb margin."""
    prob, smap = mapped["problem"], mapped["map"]
    m = base_point_margin(smap)
    cnb0, clb0 = smap.base_point
    det = lambda clb: np.linalg.det(prob.matrix({"Cnb": cnb0, "Clb": clb}))
    clb_star = clb0 - det(clb0) * 0.01 / (det(clb0 + 0.01) - det(clb0))
    assert m.along_axes["Clb"] == pytest.approx(clb_star - clb0, abs=smap.zone * (LIMITS[3] - LIMITS[2]))
    assert m.mode == "spiral" and m.distance <= m.along_axes["Clb"] + 1e-12
    assert m.along_axes["Cnb"] < 0 and m.by_mode["dutch_roll"] > m.distance


# -- the command --------------------------------------------------------------------------


@pytest.mark.slow
def test_command_writes_the_map_document_and_figures(tmp_path, run_cli, monkeypatch):
    """The 737 at condition VI with its yaw damper: stability_map.json holds the boundary
    polylines with a crossing mode each, the base point (the measured Cnb, Clb), the limits,
    the solves and ``verification`` (a ``max_real_part`` per re-flown point, |.| < 0.005 1/s);
    the Fig. 11 and Fig. 13 style figures are written."""
    import json

    monkeypatch.setenv("MPLBACKEND", "Agg")
    out = tmp_path / "map"
    rc, text, _ = run_cli(["stability-map", "737", "--condition", "VI", "--fcs", "on", "--params", "Cnb,Clb",
                          "--lines", "damping", "--verify", "3", "-o", str(out)])
    assert rc == 0
    doc = json.loads((out / "stability_map.json").read_text())
    assert doc["aircraft"] == "737" and doc["fcs"] == "on"
    assert doc["parameters"] == ["Cnb", "Clb"]
    assert doc["base_point"] == pytest.approx([doc["derivatives"]["values"]["Cnb"], doc["derivatives"]["values"]["Clb"]])
    # the yaw damper shows in the measured (effective) yaw damping: far beyond 737.xml's -0.35
    assert doc["derivatives"]["values"]["Cnr"] < -1.0
    x0, x1, y0, y1 = doc["limits"]
    assert x0 < doc["base_point"][0] < x1 and y0 < doc["base_point"][1] < y1
    assert doc["closed"] and doc["solves"] > 0
    assert {s["mode"] for s in doc["boundary"] if s["crossing"] != "limit"} == {"spiral", "dutch_roll"}
    assert all(len(s["points"]) >= 2 for s in doc["boundary"])
    assert len(doc["verification"]) == 3
    assert all(abs(v["max_real_part"]) < 0.005 for v in doc["verification"])
    zone = doc["exact_check"]["zone"]
    for v in doc["verification"]:
        assert v["projection_converged"] and v["offset_converged"]
        assert v["projection_scaled"] < zone and v["crossing_scaled"] < zone
        moved = np.array(v["traced_point"]) + v["projection_offset"] * np.array(v["normal"])
        assert np.allclose(moved, v["point"], atol=1e-12)
    assert doc["verification_summary"]["converged"] and doc["verification_summary"]["zone"] == zone
    assert doc["exact_check"]["max_distance"] < 0.002 and doc["exact_check"]["max_scaled_distance"] < zone
    for stem in ("stability_map", "stability_map_complex_roots"):
        assert (out / f"{stem}.png").stat().st_size > 10_000
        # issue 17: the aircraft's maps have their SVG too, with the figure's words in it as text
        svg = (out / f"{stem}.svg").read_text(encoding="utf-8")
        assert svg.lstrip().startswith("<?xml") and "</svg>" in svg and "base point P0" in svg
    assert not (out / "stability_map_real_roots.png").exists()
    assert "verification in the patched nonlinear model" in text and "base point to boundary" in text


@pytest.mark.parametrize("argv, message", [
    (["--params", "Cnb,Cnx"], "unknown design parameter 'Cnx'"),
    (["--params", "Cnb"], "--params takes two names"),
    (["--params", "Cnb,Cnb"], "two different parameters"),
    (["--params", "Cnb,Clb", "--verify", "-1"], "--verify takes 0 to 50"),
    (["--params", "Cnb,Clb", "--lines", "spiral"], "--lines: unknown kind 'spiral'"),
    (["--params", "Cnb,Clb", "--limits", "0,1,2"], "--limits takes 4"),
    (["--params", "Cnb,Clb", "--limits", "0.5,1,0,1"], "must lie inside the limits"),
    (["--params", "Cnb,Clb", "--limits", "0.2,0.35,-0.2,-0.1"], "no stability boundary inside the limits"),
])
def test_command_usage_errors_are_one_line(argv, message, tmp_path, run_cli):
    """Bad parameters get exit status 2, one line on stderr naming the problem, and no output."""
    out = tmp_path / "never"
    rc, _, err = run_cli(["stability-map", "737", "--condition", "VI", *argv, "-o", str(out)])
    assert rc == 2
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_library_pipeline_is_the_steps_in_order(mapped):
    """aircraft_stability_map at the fixture's trim traces the same map and re-flies the same
    points as the steps called one by one (linearize, measure, lateral_problem,
    stability_map, verify_boundary_points): boundary points within 1e-12 per rad, re-flown
    max real parts within 1e-9 1/s (each re-trim starts from the session's last state, which
    moves them by about 1e-12); its document's verification holds those points. Its progress
    callback hears every stage once, in order, before it runs (the CLI's progress line)."""
    import json

    from jsblin.aircraft_map import aircraft_stability_map

    heard = []
    res = aircraft_stability_map(mapped["session"], mapped["trim"], params=("Cnb", "Clb"), limits=LIMITS,
                                 lines=(), verify=5, progress=lambda *a: heard.append(a))
    assert heard == [(0, 9, "trim"), (1, 9, "linearization"), (2, 9, "derivatives"), (3, 9, "trace")] + [
        (4 + k, 9, f"re-flying point {k + 1} of 5") for k in range(5)]
    smap, ver = mapped["map"], mapped["verification"]
    assert [s.mode for s in res.map.boundary] == [s.mode for s in smap.boundary]
    for a, b in zip(res.map.boundary, smap.boundary):
        assert np.allclose(a.points, b.points, rtol=0, atol=1e-12)
    assert np.allclose([p.max_real_part for p in res.verification.points],
                       [p.max_real_part for p in ver.points], rtol=0, atol=1e-9)
    doc = json.loads(json.dumps(res.to_dict()))
    assert [v["max_real_part"] for v in doc["verification"]] == [p.max_real_part for p in res.verification.points]
    assert doc["verification_summary"]["points"] == 5 and doc["parameters"] == ["Cnb", "Clb"]


@pytest.mark.parametrize("kwargs, parameter, message", [
    (dict(params=("Cnb", "Cnx")), "params", "unknown design parameter 'Cnx'"),
    (dict(params=("Cnb", "Cnb")), "params", "params needs two different parameters"),
    (dict(lines=("spiral",)), "lines", "lines: unknown kind 'spiral'"),
    (dict(limits=(0.0, 1.0, 2.0)), "limits", "limits takes 4 finite numbers"),
    (dict(tolerance=-1.0), "tolerance", "tolerance must be a positive number"),
    (dict(verify=51), "verify", "verify takes 0 to 50 points"),
    (dict(points=4), "points", "points must be 3, 5 or 7"),
])
def test_library_errors_name_the_parameter(kwargs, parameter, message):
    """A bad argument of aircraft_stability_map is a UsageError naming the parameter (in
    ``parameter``), raised before any work; the CLI shows it as the flag (cli._common.FLAGS)."""
    from jsblin.aircraft_map import aircraft_stability_map
    from jsblin.cli._common import flag_message
    from jsblin.errors import UsageError

    with pytest.raises(UsageError) as err:
        aircraft_stability_map(None, **kwargs)
    text = str(err.value)
    assert err.value.parameter == (parameter,) and text.startswith(message)
    flagged = "--" + text if text.startswith(parameter) else text
    assert flag_message(err.value) == flagged
