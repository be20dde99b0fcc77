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


_DAMPING_RATIOS = (0.1, 0.2, 0.35, 0.5, 0.7, 0.9)
"""Constant-damping-ratio lines of the s-plane map: 0.35 and 0.08-0.3 bracket MIL-F-8785C's
short-period and Dutch-roll level-1 limits; the others fill the quadrant."""


def plot_modes(table: Any, ax: Any = None, damping_ratios: Any = _DAMPING_RATIOS,
               inset: bool = True) -> dict[str, list[Any]]:
    """The s-plane map of a model: its roots, each labelled with its mode's name, over
    lines of constant damping ratio, with a zoomed inset of the roots near the origin.

    A root ``s = -zeta omega_n + i omega_n sqrt(1 - zeta^2)`` lies on the ray from the
    origin at angle ``arccos(zeta)`` from the negative real axis; each ray is drawn and
    labelled ``zeta = ...``. When some roots are within a tenth of the largest root's
    modulus (the phugoid, spiral and heading beside the short period), an inset draws
    the region around them at its own scale, so they do not sit on each other.

    Parameters
    ----------
    table : ModeTable
        From :func:`jsblin.modes.analyze_modes`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure is made when omitted.
    damping_ratios : sequence of float
        Damping ratios of the constant-damping lines, each in (0, 1); empty for none.
    inset : bool
        Draw the zoomed inset when the roots near the origin crowd (default True).

    Returns
    -------
    dict of str to list of artists
        Per mode name its marker collection(s) and label(s); ``"axes_lines"`` the zero
        lines; ``"damping_lines"`` per ratio its line and label; ``"inset"`` the inset
        axes (empty when none) followed by its marker collections; ``"legend"``.
    """
    import matplotlib.pyplot as plt
    import numpy as np

    if ax is None:
        _, ax = plt.subplots(figsize=(7.5, 5.2), layout="constrained")
    roots = np.array([x for m in table.modes for x in m.eigenvalues], dtype=complex)
    scale = float(np.max(np.abs(roots))) if roots.size else 1.0
    scale = scale if scale > 0.0 else 1.0
    near = roots[np.abs(roots) < 0.1 * scale]
    zoomed = inset and near.size >= 2
    # the modes the inset shows are named there, not in the crowd at the main map's origin
    named_in_inset = {m.name for m in table.modes if zoomed and all(abs(x) < 0.1 * scale for x in m.eigenvalues)}
    artists: dict[str, list[Any]] = _draw_roots(ax, table, label_modes={m.name for m in table.modes} - named_in_inset,
                                                legend=True)
    lines = [ax.axhline(0.0, color="0.6", linewidth=0.8, zorder=1),
             ax.axvline(0.0, color="0.6", linewidth=0.8, zorder=1)]
    artists["axes_lines"] = lines
    ax.set_xlabel("real part, 1/s")
    ax.set_ylabel("imaginary part, rad/s")
    ax.set_title("roots of A, with lines of constant damping ratio ζ", fontsize=10)
    ax.grid(True, linewidth=0.4, alpha=0.5)
    _frame(ax, roots, scale)
    artists["damping_lines"] = _damping_lines(ax, damping_ratios, labels=True)
    artists["inset"] = []
    if zoomed:
        zoom = 1.3 * float(np.max(np.abs(near))) or 0.01 * scale
        # lower left: the left half-plane far from the origin and below the axis holds no root
        # of an airplane's usual modes (the conjugates of the short period and Dutch roll are
        # nearer the origin than the roll root's |s|)
        box = ax.inset_axes((0.09, 0.05, 0.34, 0.38))
        inner = _draw_roots(box, table, label_modes=named_in_inset, legend=False, fontsize=6)
        box.axhline(0.0, color="0.6", linewidth=0.6, zorder=1)
        box.axvline(0.0, color="0.6", linewidth=0.6, zorder=1)
        box.set_xlim(-zoom, 0.35 * zoom + max(0.0, float(np.max(near.real))))
        box.set_ylim(-zoom if np.any(near.imag < 0) else -0.15 * zoom, zoom)
        _damping_lines(box, damping_ratios, labels=False)
        box.tick_params(labelsize=6)
        box.set_title(f"zoom near the origin, |s| < {zoom:.2g}", fontsize=7)
        box.grid(True, linewidth=0.3, alpha=0.5)
        box.set_facecolor("white")
        box.set_zorder(4)
        artists["inset"] = [box] + [a for v in inner.values() for a in v]
    artists["legend"] = [ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="mode",
                                   title_fontsize=8)]
    return artists


def _draw_roots(ax: Any, table: Any, label_modes: set, legend: bool, fontsize: float = 8
                ) -> dict[str, list[Any]]:
    """One marker collection per mode (x oscillatory, o real), named beside it for ``label_modes``."""
    artists: dict[str, list[Any]] = {}
    # Real roots crowd near the origin (spiral, heading): stagger their labels.
    real_offsets = iter([(5, 6), (5, -12), (5, 18), (5, -24), (5, 30), (5, -36)] * 2)
    for m in table.modes:
        color = _MODE_COLORS.get(m.name, "k")
        xs = [x.real for x in m.eigenvalues]
        ys = [x.imag for x in m.eigenvalues]
        label = m.name.replace("_", " ") + (" (split)" if m.split else "") + (" (mixed)" if m.mixed else "")
        sc = ax.scatter(xs, ys, marker="x" if m.oscillatory else "o", s=48 if legend else 30, color=color,
                        facecolors=color if m.oscillatory else "none", label=label if legend else None,
                        zorder=3)
        artists.setdefault(m.name, []).append(sc)
        if m.name in label_modes:
            top = max(m.eigenvalues, key=lambda x: x.imag)
            offset = (5, 5) if m.oscillatory else next(real_offsets, (5, 5))
            artists[m.name].append(ax.annotate(m.name, (top.real, top.imag), textcoords="offset points",
                                               xytext=offset, fontsize=fontsize, color=color))
    return artists


def _frame(ax: Any, roots: Any, scale: float) -> None:
    """Limits that hold every root with a margin and show the left half-plane where the rays are."""
    import numpy as np

    re_lo = min(float(np.min(roots.real)) if roots.size else -scale, 0.0)
    re_hi = max(float(np.max(roots.real)) if roots.size else 0.0, 0.0)
    im_hi = max(float(np.max(np.abs(roots.imag))) if roots.size else 0.0, 0.25 * scale)
    pad_x = 0.12 * max(re_hi - re_lo, 1e-9)
    ax.set_xlim(re_lo - pad_x, re_hi + max(pad_x, 0.05 * scale))
    ax.set_ylim(-1.15 * im_hi, 1.15 * im_hi)


def _damping_lines(ax: Any, damping_ratios: Any, labels: bool) -> list[Any]:
    """Rays of constant damping ratio in both quadrants of the left half-plane, to the axes' edge."""
    import numpy as np

    x_lo, _ = ax.get_xlim()
    _, y_hi = ax.get_ylim()
    out: list[Any] = []
    for k, zeta in enumerate(damping_ratios):
        if not 0.0 < zeta < 1.0:
            from jsblin.errors import UsageError

            raise UsageError(f"damping ratios must be in (0, 1), got {zeta:g}")
        slope = np.sqrt(1.0 - zeta * zeta) / zeta  # |Im| / |Re| along the ray
        # the ray ends where it leaves the axes: at the left edge or at the top
        r = min(-x_lo, y_hi / slope)
        for sign in (1.0, -1.0):
            (line,) = ax.plot([0.0, -r], [0.0, sign * slope * r], color="0.45", linestyle=":", linewidth=0.8,
                              zorder=1)
            line.set_clip_on(True)
            out.append(line)
        if labels:
            # inside the axes, where the ray is still clear of the edge and the title
            at = 0.92 if k % 2 == 0 else 0.72  # neighbouring rays' labels at different heights
            out.append(ax.annotate(f"ζ = {zeta:g}", (-at * r, at * slope * r), textcoords="offset points",
                                   xytext=(3, -3), fontsize=7, color="0.35", ha="left", va="top"))
    ax.set_xlim(x_lo, ax.get_xlim()[1])
    ax.set_ylim(ax.get_ylim())
    return out


def plot_mode_comparison(comparison: Any, axes: Any = None) -> dict[str, list[Any]]:
    """jsblin against the reference, one panel per mode figure, one marker per condition.

    Only the figures with at least one condition valued on both sides get a panel; they
    fill a grid of up to four columns in the reference's order, and the figures left out
    are named under the title. Each marker is one condition (its Roman numeral beside it,
    placed where it does not cover another label), its shape the c.g.; the dashed line is
    agreement. A panel whose values span more than 30:1 (all positive) has log axes, so
    one long spiral time does not squash the others. Entries missing on either side are
    counted in the panel.

    Parameters
    ----------
    comparison : Comparison
        From :func:`jsblin.reference.compare_modes`.
    axes : array of matplotlib Axes, optional
        At least one per panel (any shape, filled row by row); made when omitted.

    Returns
    -------
    dict of str to list of artists
        ``"figure"``: the figure; ``"mode.figure"``: that panel's markers, labels and line;
        ``"legend"``: the c.g. legend; ``"omitted"``: the note naming the figures without a
        panel (empty when none).
    """
    import matplotlib.pyplot as plt
    import numpy as np

    def both_of(s):
        return [r for r in comparison.rows if r.mode == s.mode and r.figure == s.figure
                and r.jsblin is not None and r.reference is not None]

    panels = [s for s in comparison.by_figure if both_of(s)]
    omitted = [s for s in comparison.by_figure if not both_of(s)]
    n = max(1, len(panels))
    n_cols = min(4, n)
    n_rows = -(-n // n_cols)
    if axes is None:
        fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.4 * n_cols, 3.0 * n_rows + 0.6), squeeze=False,
                                 layout="constrained")
    else:
        axes = np.atleast_1d(np.asarray(axes, dtype=object))
        if axes.size < n:
            from jsblin.errors import UsageError

            raise UsageError(f"plot_mode_comparison needs {n} axes (one per compared figure), got {axes.size}")
        fig = axes.flat[0].figure
    flat = list(np.asarray(axes, dtype=object).flat)
    cgs = sorted({r.cg_mac for r in comparison.rows})
    marker_of = {cg: _CG_MARKERS[k % len(_CG_MARKERS)] for k, cg in enumerate(cgs)}
    artists: dict[str, list[Any]] = {"figure": [fig]}
    pending = []  # (axes, rows, panel artists): labelled once the layout has placed the axes
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    for ax, s in zip(flat, panels):
        color = _MODE_COLORS.get(s.mode, "k")
        rows = [r for r in comparison.rows if r.mode == s.mode and r.figure == s.figure]
        both = both_of(s)
        panel: list[Any] = []
        for cg in cgs:
            pts = [r for r in both if r.cg_mac == cg]
            if pts:
                panel.append(ax.scatter([r.reference for r in pts], [r.jsblin for r in pts], color=color,
                                        marker=marker_of[cg], s=30, zorder=3,
                                        facecolors=color if _filled(cg, cgs) else "none"))
        values = [v for r in both for v in (r.reference, r.jsblin)]
        lo, hi = min(values), max(values)
        log = lo > 0.0 and hi / lo > 30.0
        if log:
            ax.set_xscale("log")
            ax.set_yscale("log")
            span = (lo / 1.3, hi * 1.3)
        else:
            pad = 0.08 * (hi - lo) if hi > lo else 0.05 * max(abs(hi), 1e-9)
            span = (lo - pad, hi + pad)
        (line,) = ax.plot(span, span, linestyle="--", color="0.5", linewidth=0.8, zorder=1)
        ax.set_xlim(span)
        ax.set_ylim(span)
        panel.append(line)
        pending.append((ax, both, panel))
        missing = len(rows) - len(both)
        if missing:
            panel.append(ax.text(0.02, 0.97, f"{missing} not compared", transform=ax.transAxes, fontsize=7,
                                 va="top", color="0.4"))
        ax.set_title(f"{s.mode.replace('_', ' ')}: {_FIGURE_LABELS.get(s.figure, s.figure)}"
                     + (" (log)" if log else ""), fontsize=8)
        ax.set_xlabel("reference", fontsize=8)
        ax.set_ylabel("jsblin", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both" if log else "major", linewidth=0.4, alpha=0.5)
        artists[f"{s.mode}.{s.figure}"] = panel
    handles = [plt.Line2D([], [], color="0.2", marker=marker_of[cg], linestyle="none",
                          markerfacecolor="0.2" if _filled(cg, cgs) else "none", label=f"c.g. {cg:g} MAC")
               for cg in cgs]
    handles.append(plt.Line2D([], [], color="0.5", linestyle="--", label="jsblin = reference"))
    engine = fig.get_layout_engine()
    loc = "outside lower center" if engine is not None and "Constrained" in type(engine).__name__ else "lower center"
    artists["legend"] = [fig.legend(handles=handles, loc=loc, ncols=len(handles), fontsize=8)]
    title = f"jsblin against {comparison.source}"
    if omitted:
        title += ("\nno condition valued on both sides, not drawn: "
                  + ", ".join(f"{s.mode.replace('_', ' ')} {_FIGURE_LABELS.get(s.figure, s.figure)}"
                              for s in omitted))
    suptitle = fig.suptitle(title, fontsize=10)
    artists["omitted"] = [suptitle] if omitted else []
    if engine is not None:
        engine.execute(fig)  # the labels are placed in display points of the final axes
    for ax, both, panel in pending:
        panel += _condition_labels(ax, both)
    return artists


def _condition_labels(ax: Any, rows: list[Any]) -> list[Any]:
    """Each row's condition beside its marker, at the first of a few offsets whose box overlaps
    no label placed before (in display points; the panel's limits are set first)."""
    import numpy as np

    fig = ax.figure
    to_points = 72.0 / fig.dpi
    placed: list[tuple[float, float, float, float]] = []
    out = []
    candidates = ((3, 2), (3, -8), (-4, 2), (-4, -8), (3, 9), (3, -15))
    xy = ax.transData.transform(np.array([[r.reference, r.jsblin] for r in rows])) * to_points
    for r, (px, py) in sorted(zip(rows, xy), key=lambda item: (item[1][0], item[1][1])):
        w, h = 3.6 * len(r.condition) + 1.0, 6.0
        choice = None
        for dx, dy in candidates:
            x0 = px + dx - (w if dx < 0 else 0.0)
            box = (x0, py + dy, x0 + w, py + dy + h)
            if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in placed):
                choice = (dx, dy, box)
                break
        if choice is None:  # crowded: the first place, over a neighbour
            dx, dy = candidates[0]
            choice = (dx, dy, (px + dx, py + dy, px + dx + w, py + dy + h))
        dx, dy, box = choice
        placed.append(box)
        label = ax.annotate(r.condition, (r.reference, r.jsblin), textcoords="offset points", xytext=(dx, dy),
                            fontsize=6, color="0.3", ha="right" if dx < 0 else "left")
        label.set_in_layout(False)  # hundreds of labels would make the layout crawl
        out.append(label)
    return out


def _filled(cg: float, cgs: list[float]) -> bool:
    """Forward (first) c.g. filled markers, the others hollow."""
    return cgs.index(cg) == 0
