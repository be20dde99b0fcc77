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
    values exist."""
    ref = load_reference("langley")
    tables = {(r.condition, r.cg_mac): table for r in ref.rows if r.condition != "IX"}
    cmp = compare_modes(tables, ref)
    artists = plot_mode_comparison(cmp)
    fig = artists["figure"][0]
    for s in cmp.by_figure:
        panel = artists[f"{s.mode}.{s.figure}"]
        n_markers = sum(len(a.get_offsets()) for a in panel if hasattr(a, "get_offsets"))
        assert n_markers == s.count
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == len(cmp.by_figure)
    # (not rendered here: 16 panels take ~4 s to lay out on these machines)
    plt.close(fig)


def test_plot_mode_comparison_into_given_axes(table):
    """Given 5x4 axes are drawn into; fewer is a UsageError asking for 5x4 (DESIGN.md: plot_x(data,
    ax=None))."""
    from jsblin.errors import UsageError

    ref = load_reference("boeing")
    cmp = compare_modes({("I", 0.1): table}, ref)
    fig, axes = plt.subplots(5, 4)
    artists = plot_mode_comparison(cmp, axes=axes)
    assert artists["figure"][0] is fig
    with pytest.raises(UsageError, match="5x4 axes"):
        plot_mode_comparison(cmp, axes=axes[:2, :2])
    plt.close(fig)
