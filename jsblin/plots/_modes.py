"""Figures of the modes: the s-plane of one model, and jsblin against a reference table."""

from __future__ import annotations

from typing import Any

__all__ = ["plot_modes", "plot_mode_comparison"]

_MODE_COLORS = {
    "short_period": "C0", "phugoid": "C1", "dutch_roll": "C2", "roll_spiral": "C6",
    "roll": "C3", "spiral": "C4", "heading": "C7", "height": "C5", "other": "C8",
}
_FIGURE_LABELS = {
    "damping_ratio": "damping ratio",
    "natural_frequency_rad_s": "natural frequency, rad/s",
    "period_s": "period, s",
    "t_half_s": "time to half amplitude, s",
    "t_double_s": "time to double amplitude, s",
    "time_constant_s": "time constant, s",
    "root_1_s": "root, 1/s",
    "t_half_or_double_s": "time to half or double, s",
}
_CG_MARKERS = ("o", "^", "s", "D", "v")


def plot_modes(table: Any, ax: Any = None) -> dict[str, list[Any]]:
    """The roots of a model in the s-plane, each labelled with its mode's name.

    Parameters
    ----------
    table : ModeTable
        From :func:`jsblin.modes.analyze_modes`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure is made when omitted.

    Returns
    -------
    dict of str to list of artists
        Per mode name its marker collection(s) and label(s); ``"axes_lines"`` the zero lines.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 4.8), layout="constrained")
    artists: dict[str, list[Any]] = {}
    # Real roots crowd near the origin (spiral, heading): stagger their labels.
    real_offsets = iter([(5, 6), (5, -12), (5, 18), (5, -24), (5, 30), (5, -36)] * 2)
    for m in table.modes:
        color = _MODE_COLORS.get(m.name, "k")
        xs = [x.real for x in m.eigenvalues]
        ys = [x.imag for x in m.eigenvalues]
        label = m.name + (" (split)" if m.split else "") + (" (mixed)" if m.mixed else "")
        sc = ax.scatter(xs, ys, marker="x" if m.oscillatory else "o", s=48, color=color,
                        facecolors=color if m.oscillatory else "none", label=label, zorder=3)
        top = max(m.eigenvalues, key=lambda x: x.imag)
        offset = (5, 5) if m.oscillatory else next(real_offsets, (5, 5))
        txt = ax.annotate(m.name, (top.real, top.imag), textcoords="offset points", xytext=offset,
                          fontsize=8, color=color)
        artists.setdefault(m.name, []).extend([sc, txt])
    lines = [ax.axhline(0.0, color="0.6", linewidth=0.8, zorder=1),
             ax.axvline(0.0, color="0.6", linewidth=0.8, zorder=1)]
    artists["axes_lines"] = lines
    ax.set_xlabel("real part, 1/s")
    ax.set_ylabel("imaginary part, rad/s")
    ax.set_title("roots of A")
    ax.grid(True, linewidth=0.4, alpha=0.5)
    artists["legend"] = [ax.legend(fontsize=8, loc="best")]
    return artists


def plot_mode_comparison(comparison: Any, axes: Any = None) -> dict[str, list[Any]]:
    """jsblin against the reference, one panel per mode figure, one marker per condition.

    Rows of panels are modes, columns their figures (as the reference gives them). Each
    marker is one condition (its Roman numeral beside it), its shape the c.g.; the
    dashed line is agreement. Entries missing on either side are counted in the panel.

    Parameters
    ----------
    comparison : Comparison
        From :func:`jsblin.reference.compare_modes`.
    axes : 2-D array of matplotlib Axes, optional
        At least (number of modes) x (most figures of a mode); made when omitted.

    Returns
    -------
    dict of str to list of artists
        ``"figure"``: the figure; ``"mode.figure"``: that panel's markers, labels and line;
        ``"legend"``: the c.g. legend.
    """
    import matplotlib.pyplot as plt
    import numpy as np

    layout: dict[str, list[str]] = {}
    for s in comparison.by_figure:
        layout.setdefault(s.mode, []).append(s.figure)
    n_rows = max(1, len(layout))
    n_cols = max([1] + [len(v) for v in layout.values()])
    if axes is None:
        fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.3 * n_cols, 2.9 * n_rows), squeeze=False,
                                 layout="constrained")
    else:
        axes = np.atleast_2d(np.asarray(axes, dtype=object))
        if axes.shape[0] < n_rows or axes.shape[1] < n_cols:
            from jsblin.errors import UsageError

            raise UsageError(f"plot_mode_comparison needs {n_rows}x{n_cols} axes, got {axes.shape[0]}x{axes.shape[1]}")
        fig = axes[0, 0].figure
    cgs = sorted({r.cg_mac for r in comparison.rows})
    marker_of = {cg: _CG_MARKERS[k % len(_CG_MARKERS)] for k, cg in enumerate(cgs)}
    artists: dict[str, list[Any]] = {"figure": [fig]}
    for i, (mode, figures) in enumerate(layout.items()):
        color = _MODE_COLORS.get(mode, "k")
        for j in range(axes.shape[1]):
            ax = axes[i, j]
            if j >= len(figures):
                ax.set_visible(False)
                continue
            figure = figures[j]
            rows = [r for r in comparison.rows if r.mode == mode and r.figure == figure]
            both = [r for r in rows if r.jsblin is not None and r.reference is not None]
            panel: list[Any] = []
            for cg in cgs:
                pts = [r for r in both if r.cg_mac == cg]
                if pts:
                    panel.append(ax.scatter([r.reference for r in pts], [r.jsblin for r in pts], color=color,
                                            marker=marker_of[cg], s=30, zorder=3,
                                            facecolors=color if _filled(cg, cgs) else "none"))
            for r in both:
                label = ax.annotate(r.condition, (r.reference, r.jsblin), textcoords="offset points",
                                    xytext=(3, 2), fontsize=6, color="0.3")
                label.set_in_layout(False)  # hundreds of labels would make the layout crawl
                panel.append(label)
            if both:
                lo = min(min(r.reference, r.jsblin) for r in both)
                hi = max(max(r.reference, r.jsblin) for r in both)
                pad = 0.05 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1e-9)
                (line,) = ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], linestyle="--", color="0.5",
                                  linewidth=0.8, zorder=1)
                panel.append(line)
            missing = len(rows) - len(both)
            if not both:
                panel.append(ax.text(0.5, 0.5, "no value on both sides", transform=ax.transAxes, fontsize=8,
                                     ha="center", va="center", color="0.4"))
                ax.set_xticks([])
                ax.set_yticks([])
            elif missing:
                panel.append(ax.text(0.02, 0.97, f"{missing} not compared", transform=ax.transAxes, fontsize=7,
                                     va="top", color="0.4"))
            ax.set_title(f"{mode.replace('_', ' ')}: {_FIGURE_LABELS.get(figure, figure)}", fontsize=8)
            ax.set_xlabel("reference", fontsize=8)
            ax.set_ylabel("jsblin", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(True, linewidth=0.4, alpha=0.5)
            artists[f"{mode}.{figure}"] = panel
    handles = [plt.Line2D([], [], color="0.2", marker=marker_of[cg], linestyle="none",
                          markerfacecolor="0.2" if _filled(cg, cgs) else "none", label=f"c.g. {cg:g} MAC")
               for cg in cgs]
    handles.append(plt.Line2D([], [], color="0.5", linestyle="--", label="jsblin = reference"))
    engine = fig.get_layout_engine()
    loc = "outside lower center" if engine is not None and "Constrained" in type(engine).__name__ else "lower center"
    artists["legend"] = [fig.legend(handles=handles, loc=loc, ncols=len(handles), fontsize=8)]
    fig.suptitle(f"jsblin against {comparison.source}", fontsize=10)
    return artists


def _filled(cg: float, cgs: list[float]) -> bool:
    """Forward (first) c.g. filled markers, the others hollow."""
    return cgs.index(cg) == 0
