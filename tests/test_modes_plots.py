"""The mode figures draw what the data say: one marker per root / per compared condition.

Data: TM-78710 Table II's model (roots of Table IV) and Table VIII's reference rows.
"""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from jsblin.modes import analyze_modes  # noqa: E402
from jsblin.plots import plot_mode_comparison, plot_modes  # noqa: E402
from jsblin.reference import compare_modes, load_reference  # noqa: E402

from _data import REFERENCE_DIR

REF = REFERENCE_DIR


@pytest.fixture(scope="module")
def table():
    tcv = json.loads((REF / "tcv_b737_approach.json").read_text())
    return analyze_modes(tcv["A"], tcv["states"], trim_speed_m_s=63.09)


def test_plot_modes_marks_every_root(table, tmp_path):
    """plot_modes puts one marker exactly at each root of TM-78710 Table II's modes in the s-plane and one
    label per mode (in the main map, or in the zoomed inset for the modes near the origin)."""
    artists = plot_modes(table)
    inset_texts = [a.get_text() for a in artists["inset"][1:] if hasattr(a, "get_text")]
    for m in table:
        scatter = artists[m.name][0]
        offsets = np.asarray(scatter.get_offsets())
        assert sorted(map(tuple, offsets)) == sorted((x.real, x.imag) for x in m.eigenvalues)
        labels = [a.get_text() for a in artists[m.name][1:]] + [t for t in inset_texts if t == m.name]
        assert labels == [m.name]
    fig = artists["legend"][0].figure
    fig.savefig(tmp_path / "splane.png")
    assert (tmp_path / "splane.png").stat().st_size > 0
    plt.close(fig)


def test_plot_modes_constant_damping_lines(table):
    """Each constant-damping line of the s-plane map is the ray at arccos(zeta) from the negative real axis
    (Im/Re = -sqrt(1 - zeta^2)/zeta, from s = -zeta wn + i wn sqrt(1 - zeta^2)), both quadrants, labelled
    "ζ = ..." (slope to 1e-12)."""
    ratios = (0.2, 0.5, 0.8)
    artists = plot_modes(table, damping_ratios=ratios)
    lines = [a for a in artists["damping_lines"] if hasattr(a, "get_xydata")]
    texts = [a.get_text() for a in artists["damping_lines"] if hasattr(a, "get_text")]
    assert texts == ["ζ = 0.2", "ζ = 0.5", "ζ = 0.8"]
    assert len(lines) == 2 * len(ratios)
    for k, zeta in enumerate(ratios):
        for line in lines[2 * k:2 * k + 2]:
            (x0, y0), (x1, y1) = line.get_xydata()
            assert (x0, y0) == (0.0, 0.0) and x1 < 0.0
            assert abs(abs(y1 / x1) - np.sqrt(1 - zeta ** 2) / zeta) < 1e-12
    plt.close(artists["legend"][0].figure)


def test_plot_mode_comparison_one_marker_per_condition(table):
    """Each comparison panel against TM-78710 Table VIII holds exactly one marker per condition where both
    values exist; a figure with none gets no panel (issue 17: no empty cells)."""
    ref = load_reference("langley")
    tables = {(r.condition, r.cg_mac): table for r in ref.rows if r.condition != "IX"}
    cmp = compare_modes(tables, ref)
    artists = plot_mode_comparison(cmp)
    fig = artists["figure"][0]
    drawn = [s for s in cmp.by_figure if s.count]
    for s in drawn:
        panel = artists[f"{s.mode}.{s.figure}"]
        n_markers = sum(len(a.get_offsets()) for a in panel if hasattr(a, "get_offsets"))
        assert n_markers == s.count
    assert all(f"{s.mode}.{s.figure}" not in artists for s in cmp.by_figure if not s.count)
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == len(drawn)
    # (not saved here: the layout alone takes seconds on these machines)
    plt.close(fig)


def test_plot_mode_comparison_into_given_axes(table):
    """Given axes are drawn into, one per compared figure; fewer is a UsageError naming how many (DESIGN.md:
    plot_x(data, ax=None))."""
    from jsblin.errors import UsageError

    ref = load_reference("boeing")
    cmp = compare_modes({("I", 0.1): table}, ref)
    n = sum(1 for s in cmp.by_figure if s.count)
    fig, axes = plt.subplots(5, 4)
    artists = plot_mode_comparison(cmp, axes=axes)
    assert artists["figure"][0] is fig
    with pytest.raises(UsageError, match=f"needs {n} axes"):
        plot_mode_comparison(cmp, axes=axes[:2, :2])
    plt.close(fig)


def test_plot_mode_comparison_fits_a_report(table):
    """Against TM-78710 Table VII (Boeing), all 18 conditions (issue 17's compare_boeing.png): every panel
    holds values (11 of them on a grid of 4 columns, not 20 cells with 8 empty); the figure valued on no
    condition on both sides (the phugoid's time to double amplitude) is named under the title instead; a
    panel spanning more than 30:1 (the spiral's time to half or double) has log axes; the panel titles are
    the plain-words figure names; fewer than 2 % of the condition-label pairs of a panel overlap (rendered
    extents)."""
    ref = load_reference("boeing")
    cmp = compare_modes({(r.condition, r.cg_mac): table for r in ref.rows}, ref)
    artists = plot_mode_comparison(cmp)
    fig = artists["figure"][0]
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == 11 and len(fig.axes) == 12
    assert "phugoid time to double amplitude, s" in artists["omitted"][0].get_text()
    spiral = artists["spiral.t_half_or_double_s"][0].axes
    assert spiral.get_xscale() == spiral.get_yscale() == "log"
    assert spiral.get_title() == "spiral: time to half or double, s (log)"
    assert artists["short_period.damping_ratio"][0].axes.get_xscale() == "linear"
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    pairs = overlapping = 0
    for key, panel in artists.items():
        if "." not in key:
            continue
        boxes = [a.get_window_extent(renderer) for a in panel if hasattr(a, "get_text")
                 and a.get_text() in {r.condition for r in cmp.rows}]
        for i in range(len(boxes)):
            for j in range(i):
                pairs += 1
                overlapping += bool(boxes[i].overlaps(boxes[j]))
    assert pairs > 1000 and overlapping < 0.02 * pairs
    plt.close(fig)
