"""Figures of the locus and the maps: they draw what they are given and name what they draw.

Source: AEDC-TR-75 Figs. 10-13 (what such a figure shows: poles, zeros, approximate and
exact loci; the boundary by mode, the base point, the stable side, lines inside).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from jsblin.plots import plot_root_locus, plot_stability_lines, plot_stability_map, plot_stacked_maps  # noqa: E402
from jsblin.plots._stability import parameter_label  # noqa: E402
from jsblin.stability import (  # noqa: E402
    lateral_equation,
    load_lateral_aircraft,
    root_locus,
    stability_map,
    stacked_stability_maps,
    verify_stability_map,
)


@pytest.fixture(scope="module")
def fighter():
    eq = lateral_equation(load_lateral_aircraft("twinjet-fighter"))
    smap = stability_map(eq, "Cnb", "Clb", (-0.3, 0.3, -0.3, 0.3), lines=("lambda", "damping"))
    return eq, smap, verify_stability_map(eq, smap)


def test_parameter_labels():
    """Lateral derivative names become their symbols; anything else stays as given."""
    assert parameter_label("Cnb, 1/rad") == r"$C_{n_{\beta}}$, 1/rad"
    assert parameter_label("Clp") == r"$C_{\ell_{p}}$"
    assert parameter_label("x1") == "x1"


def test_map_figure_draws_the_map(fighter):
    """One line per traced boundary stretch with its mode in the legend, the stable region
    shaded from the exact grid, P0 at the base point, the multiple-root point marked, axes
    labelled with the coefficient symbols and units."""
    eq, smap, ver = fighter
    ax = Figure().add_subplot()
    art = plot_stability_map(smap, ax, verification=ver)
    traced = [s for s in smap.boundary if s.crossing != "limit"]
    assert len(art["boundary"]) == len(traced)
    for line, seg in zip(art["boundary"], traced):
        assert np.allclose(np.column_stack(line.get_data()), seg.points)
    labels = [t.get_text() for t in art["legend"].get_texts()]
    assert any("spiral" in t for t in labels) and any("Dutch roll" in t for t in labels)
    assert np.allclose(np.column_stack(art["base"].get_data()).ravel(), smap.base_point)
    assert len(art["multiple"]) == 1 and art["stable"] is not None
    assert "C_{n_{\\beta}}" in ax.get_xlabel() and "1/rad" in ax.get_ylabel()
    assert f"{smap.solves} solves" in ax.get_title()


def test_line_labels_do_not_collide(fighter, tmp_path):
    """The fighter's line maps (issue 17's stability_map_real_roots / _complex_roots): each line's level
    label lies inside the axes and overlaps no other level label, P0, P1 nor a mode name (rendered
    extents); the legend calls the "damping" lines a constant real part sigma (a decay rate, not a
    damping ratio); the SVG the command writes keeps these words as text."""
    from jsblin.plots._stability import save_figure_files

    eq, smap, ver = fighter
    for kinds in (("lambda",), ("damping",)):
        fig = Figure(figsize=(7.2, 5.8))
        fig.subplots_adjust(left=0.11, right=0.97, bottom=0.09, top=0.89)
        ax = fig.add_subplot()
        art = plot_stability_lines(smap, ax, kinds=kinds, verification=ver)
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        r = FigureCanvasAgg(fig).get_renderer()
        labels = [t.get_window_extent(r) for t in art["line_labels"]]
        others = [t.get_window_extent(r) for t in art["markers"] + art["segment_labels"]]
        frame = ax.get_window_extent(r)
        assert len(labels) == sum(1 for ln in smap.lines if ln.kind in kinds) > 0
        for i, b in enumerate(labels):
            assert frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1
            assert not any(b.overlaps(o) for o in labels[:i] + others), art["line_labels"][i].get_text()
        legend = [t.get_text() for t in art["legend"].get_texts()]
        if kinds == ("damping",):
            assert "constant real part σ of the pair (1/s)" in legend
            assert not any("damping" in t for t in legend) and "real part σ" in ax.get_title()
            svg = (save_figure_files(fig, tmp_path, "complex")[1]).read_text(encoding="utf-8")
            assert "constant real part σ of the pair (1/s)" in svg


def test_root_locus_zooms_on_the_origin(fighter):
    """The fighter's locus in Clb (its branches reach |lambda| ~ 4 1/s): an inset zooms on the poles,
    zeros and first crossing within an eighth of the view of the origin (the spiral's crossing at
    Clb = -0.048 among them), holding each of them inside its limits, at under a fifth of the view."""
    eq, _, _ = fighter
    loc = root_locus(eq, "Clb")
    ax = Figure(figsize=(7.2, 5.8)).add_subplot()
    art = plot_root_locus(loc, ax)
    box = art["inset"]
    assert box is not None
    (x0, x1), (y0, y1) = box.get_xlim(), box.get_ylim()
    (X0, X1), (Y0, Y1) = ax.get_xlim(), ax.get_ylim()
    assert x1 - x0 < 0.2 * (X1 - X0)
    crossing = next(b.first_unstable.root for b in loc.branches if b.first_unstable is not None)
    view = max(X1 - X0, Y1 - Y0)
    near = [z for z in list(loc.poles) + list(loc.zeros) + [crossing] if abs(z) < 0.125 * view]
    assert len(near) >= 3 and crossing in near
    assert all(x0 < z.real < x1 and y0 < z.imag < y1 for z in near)


def test_lines_and_locus_and_stack_figures(fighter):
    """The line map draws each requested line with its level; the locus draws the poles,
    zeros and one tangent quiver per branch; the stack one contour set per value."""
    eq, smap, ver = fighter
    ax = Figure().add_subplot()
    art = plot_stability_lines(smap, ax, kinds=("damping",))
    damping = [ln for ln in smap.lines if ln.kind == "damping"]
    assert len(art["lines"]) == len(damping) > 0
    assert all("\\sigma" in t.get_text() for t in art["line_labels"])
    loc = root_locus(eq, "Clb", value_range=(-0.4, 0.1))
    ax = Figure().add_subplot()
    art = plot_root_locus(loc, ax)
    assert np.allclose(np.column_stack(art["poles"].get_data()), np.column_stack([loc.poles.real, loc.poles.imag]))
    assert len(art["tangents"]) == len(loc.branches) == 2
    assert "Re" in ax.get_xlabel() and "rad/s" in ax.get_ylabel()
    legend = [t.get_text() for t in art["legend"].get_texts()]
    assert legend[0] == "exact locus" and "predicted roots as Clb decreases" in legend
    assert not any("Eq." in t or "G solved" in t for t in legend)  # issue 17: not the paper's jargon
    stack = stacked_stability_maps(eq, "Cnb", "Clb", "Cnr", [-0.606, -0.4], (-0.3, 0.3, -0.3, 0.3))
    art = plot_stacked_maps(stack, Figure().add_subplot())
    assert len(art["contours"]) == 2 and all(art["contours"])
