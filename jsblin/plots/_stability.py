"""Figures of the modified root locus and of stability-region maps (AEDC-TR-75 Figs. 1-4, 10-13).

Every function draws data computed elsewhere (:mod:`jsblin.stability`) and returns the
artists it made; none of them computes a root, a boundary or a region.
"""

from __future__ import annotations

import re
from typing import Any, Sequence

import numpy as np

__all__ = ["plot_root_locus", "plot_stability_map", "plot_stability_lines", "plot_stacked_maps",
           "parameter_label", "label_lines", "save_figure_files", "save_map_figures", "save_root_locus_figure"]

_MODE_STYLE = {
    "spiral": {"color": "C0", "label": "spiral (a real root at zero)"},
    "dutch_roll": {"color": "C3", "label": "Dutch roll (a complex pair on the imaginary axis)"},
    "roll_spiral": {"color": "C2", "label": "roll-spiral oscillation (a complex pair on the axis)"},
}
_KIND_STYLE = {
    "real": {"color": "C0", "label": "a real root at zero"},
    "complex": {"color": "C3", "label": "a complex pair on the imaginary axis"},
}
_LIMIT_STYLE = {"color": "0.45", "linestyle": "--", "linewidth": 1.0}
_MODE_TEXT = {"spiral": "spiral", "dutch_roll": "Dutch roll", "roll": "roll", "roll_spiral": "roll-spiral"}
_LINE_STYLE = {"lambda": ("C2", "-", r"$\lambda$"), "damping": ("C1", "--", r"$\sigma$"),
               "frequency": ("C4", ":", r"$\omega$")}
_LINE_NAME = {"lambda": "constant real root λ", "damping": "constant real part σ of the pair (1/s)",
              "frequency": "constant imaginary part ω of the pair (rad/s)"}
_LINE_WHAT = {"lambda": "real root λ (1/s)", "damping": "real part σ (1/s)", "frequency": "frequency ω (rad/s)"}
_AXIS = {"Y": "Y", "l": r"\ell", "n": "n"}
_RATE = {"b": r"\beta", "p": "p", "r": "r"}


def parameter_label(label: str) -> str:
    """``"Cnb, 1/rad"`` -> ``"$C_{n_\\beta}$, 1/rad"`` for the lateral derivatives; others as given."""
    m = re.fullmatch(r"C([Yln])([bpr])(.*)", label)
    if not m:
        return label
    return f"$C_{{{_AXIS[m[1]]}_{{{_RATE[m[2]]}}}}}${m[3]}"


def _axes(ax: Any, figsize: tuple[float, float] = (7.0, 5.6)) -> Any:
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=figsize)
    return ax


def plot_root_locus(locus: Any, ax: Any = None, inset: bool = True) -> dict[str, Any]:
    """The modified root locus (Figs. 1, 2, 10): approximate roots with their tangent vectors,
    the exact loci beside them, poles, zeros and the first crossing into instability, with
    a zoomed inset of the region around the origin where the poles, zeros and crossings sit.

    The legend says what each mark is in plain words (the predicted roots are AEDC-TR-75's
    Eq. 21 Taylor steps, the zeros its Eq. 24, the exact locus the characteristic equation
    solved at each value).

    Parameters
    ----------
    locus : RootLocus
        From :func:`jsblin.stability.locus.root_locus`.
    ax : matplotlib Axes, optional
    inset : bool
        Draw the zoomed inset when the poles, zeros and crossings near the origin are small
        against the whole locus (default True).

    Returns
    -------
    dict of str to artists
        ``"exact"`` (lines), ``"approximate"`` (markers per branch), ``"tangents"`` (quiver
        per branch), ``"resolved"``, ``"poles"``, ``"zeros"``, ``"crossings"``, ``"legend"``;
        ``"inset"``: the inset axes (None when not drawn).
    """
    ax = _axes(ax)
    out = _draw_locus(locus, ax, labels=True)
    ax.set_xlabel(r"Re $\lambda$, 1/s")
    ax.set_ylabel(r"Im $\lambda$, rad/s")
    ax.set_title(f"Root locus in {parameter_label(locus.label)} ({locus.solves} solves)")
    ax.grid(True, alpha=0.3)
    out["legend"] = ax.legend(fontsize=7, loc="upper right", framealpha=0.9)
    out["inset"] = _locus_inset(locus, ax) if inset else None
    return out


def _draw_locus(locus: Any, ax: Any, labels: bool) -> dict[str, Any]:
    """The locus's marks into ``ax``; legend labels and the crossing's text only when ``labels``."""
    out: dict[str, Any] = {"exact": [], "approximate": [], "tangents": [], "resolved": [], "crossings": []}

    def named(text: str | None) -> str | None:
        return text if labels else None

    ax.axvline(0.0, color="0.3", linewidth=0.8)
    ax.axhline(0.0, color="0.8", linewidth=0.6)
    colors = {-1: "C0", 1: "C1"}
    for b in locus.branches:
        word = "decreases" if b.direction < 0 else "increases"
        for col in range(b.locus_roots.shape[1]):
            line, = ax.plot(b.locus_roots[:, col].real, b.locus_roots[:, col].imag, color="k", linewidth=0.9,
                            label=named("exact locus" if not out["exact"] else None))
            out["exact"].append(line)
        r = b.roots
        pts = ax.plot(r.real.ravel(), r.imag.ravel(), "o", mfc="none", mec=colors[b.direction], ms=4.5,
                      label=named(f"predicted roots as {locus.name} {word}"))[0]
        out["approximate"].append(pts)
        # tangent vector of each point: its move over the next step, d lambda/dx * dx
        dx = np.append(np.diff(b.values), 0.0)
        move = b.tangents * dx[:, None]
        ok = np.isfinite(move) & (np.abs(move) < 10 * max(1.0, float(np.nanmax(np.abs(r)))))
        q = ax.quiver(r.real[ok], r.imag[ok], move.real[ok], move.imag[ok], angles="xy", scale_units="xy",
                      scale=1.0, color=colors[b.direction], width=0.003, alpha=0.8)
        out["tangents"].append(q)
        res = b.resolved
        if np.any(res):
            rs = ax.plot(r[res].real.ravel(), r[res].imag.ravel(), "s", color=colors[b.direction], ms=3.5,
                         label=named("solved exactly (prediction restarted)" if not out["resolved"] else None))[0]
            out["resolved"].append(rs)
        c = b.first_unstable
        if c is not None:
            for z in (c.root, np.conj(c.root)):
                m = ax.plot(z.real, z.imag, "*", color="C3", ms=12, mec="k",
                            label=named("first crossing into instability" if not out["crossings"] else None))[0]
                out["crossings"].append(m)
            if labels:
                out["crossings"].append(ax.annotate(f"{locus.name} = {c.value:.4g}\n({c.mode or c.kind})",
                                                    (c.root.real, abs(c.root.imag)), textcoords="offset points",
                                                    xytext=(8, 8), fontsize=8))
    out["poles"] = ax.plot(locus.poles.real, locus.poles.imag, "x", color="k", ms=9, mew=2,
                           label=named(f"roots at the base value {locus.name} = {locus.base_value:g}"))[0]
    out["zeros"] = ax.plot(locus.zeros.real, locus.zeros.imag, "o", color="k", ms=7,
                           label=named(f"where roots end as |{locus.name}| grows (zeros)"))[0] \
        if locus.zeros.size else None
    return out


def _locus_inset(locus: Any, ax: Any) -> Any:
    """A zoomed copy of the locus around the poles, zeros and crossings near the origin, in
    the corner of ``ax`` (other than the legend's, upper right) that covers fewest roots;
    None when fewer than two of them lie within an eighth of the view of the origin."""
    marks = [locus.poles, locus.zeros] + [np.array([b.first_unstable.root]) for b in locus.branches
                                          if b.first_unstable is not None]
    pts = np.concatenate([np.asarray(m, dtype=complex).ravel() for m in marks])
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    view = max(x1 - x0, y1 - y0)
    near = pts[np.abs(pts) < 0.125 * view]
    if near.size < 2:
        return None
    half = 1.25 * max(float(np.max(np.abs(near.real))), float(np.max(np.abs(near.imag))), 0.02 * view)
    everything = np.concatenate([b.roots.ravel() for b in locus.branches] + [pts])
    frac = ax.transAxes.inverted().transform(ax.transData.transform(np.column_stack([everything.real,
                                                                                     everything.imag])))
    # inside the frame, clear of the main axes' tick labels and title
    size = 0.34
    corners = {(0.1, 0.56): "upper left", (0.1, 0.07): "lower left", (0.62, 0.07): "lower right"}

    def covered(corner):
        cx, cy = corner
        inside = (frac[:, 0] > cx - 0.05) & (frac[:, 0] < cx + size + 0.05) \
            & (frac[:, 1] > cy - 0.05) & (frac[:, 1] < cy + size + 0.05)
        return int(inside.sum())
    corner = min(corners, key=covered)
    box = ax.inset_axes((corner[0], corner[1], size, size))
    _draw_locus(locus, box, labels=False)
    box.set_xlim(-half, half)
    box.set_ylim(-half, half)
    box.set_facecolor("white")
    box.set_zorder(5)
    box.tick_params(labelsize=6)
    box.grid(True, alpha=0.3)
    box.set_title(f"zoom: |Re|, |Im| < {half:.2g}", fontsize=7)
    ax.indicate_inset((-half, -half, 2 * half, 2 * half), box, edgecolor="0.4")
    return box


def _segment_style(seg: Any) -> dict[str, Any]:
    if seg.mode in _MODE_STYLE:
        return dict(_MODE_STYLE[seg.mode])
    style = dict(_KIND_STYLE.get(seg.crossing, {"color": "C5", "label": seg.crossing}))
    if seg.mode:
        style["label"] = f"{seg.mode} ({style['label']})"
    return style


def _boundary(smap: Any, ax: Any, out: dict[str, Any], labels: bool = True) -> None:
    seen: set[str] = set()
    for seg in smap.boundary:
        p = seg.points
        if seg.crossing == "limit":
            line, = ax.plot(p[:, 0], p[:, 1], **_LIMIT_STYLE, label="limit line" if "limit" not in seen else None)
            seen.add("limit")
            out["limits"].append(line)
            continue
        style = _segment_style(seg)
        label = style.pop("label")
        line, = ax.plot(p[:, 0], p[:, 1], "-", linewidth=2.2, marker=".", ms=4,
                        label=label if label not in seen else None, **style)
        seen.add(label)
        out["boundary"].append(line)
        if labels and len(p) >= 2:
            mid = p[len(p) // 2]
            text = _MODE_TEXT.get(seg.mode, seg.crossing)
            out["segment_labels"].append(ax.annotate(text, mid, textcoords="offset points", xytext=(6, -10),
                                                     color=style["color"], fontsize=9, fontweight="bold"))


def _frame(smap: Any, ax: Any, out: dict[str, Any]) -> None:
    x0, x1, y0, y1 = smap.limits
    out["rectangle"] = ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], color="0.6", linewidth=0.8)[0]
    bx, by = smap.base_point
    out["base"] = ax.plot(bx, by, "P", color="k", ms=10, label="base point P0")[0]
    out["markers"].append(ax.annotate(r"$P_0$", (bx, by), textcoords="offset points", xytext=(6, 6)))
    if smap.first_point is not None:
        fx, fy = smap.first_point
        out["first"] = ax.plot(fx, fy, "D", color="k", mfc="w", ms=7, label="first boundary point P1")[0]
        out["markers"].append(ax.annotate(r"$P_1$", (fx, fy), textcoords="offset points", xytext=(-16, 6)))
    for k, mr in enumerate(smap.multiple_root_points):
        out["multiple"].append(ax.plot(mr.point[0], mr.point[1], "*", color="gold", mec="k", ms=15,
                                       label="multiple-root point" if k == 0 else None)[0])
        out["markers"].append(ax.annotate("multiple root", mr.point, textcoords="offset points", xytext=(8, 8),
                                          fontsize=8))
    if len(smap.corner_points):
        out["corners"] = ax.plot(smap.corner_points[:, 0], smap.corner_points[:, 1], "v", color="k", ms=7,
                                 label="dual-direction corner")[0]
    pad_x, pad_y = 0.03 * (x1 - x0), 0.03 * (y1 - y0)
    ax.set_xlim(x0 - pad_x, x1 + pad_x)
    ax.set_ylim(y0 - pad_y, y1 + pad_y)
    ax.set_xlabel(parameter_label(smap.labels[0]))
    ax.set_ylabel(parameter_label(smap.labels[1]))
    ax.grid(True, alpha=0.25)


def _stable_fill(smap: Any, ax: Any, out: dict[str, Any], verification: Any) -> None:
    if verification is not None and getattr(verification, "grid", None) is not None:
        g = verification.grid
        out["stable"] = ax.contourf(g.x, g.y, g.stable.astype(float), levels=[0.5, 1.5], colors=["#d8f0d0"])
        ex = verification.exact.points
        if ex.size:
            out["exact"] = ax.plot(ex[:, 0], ex[:, 1], ".", color="0.35", ms=1.2,
                                   label="exact boundary (Routh-Hurwitz)")[0]
        ax.plot([], [], "s", color="#d8f0d0", ms=10, label="stable (Routh-Hurwitz)")
    elif smap.closed and smap.boundary:
        poly = np.concatenate([s.points for s in smap.boundary])
        out["stable"] = ax.fill(poly[:, 0], poly[:, 1], color="#d8f0d0", label="stable (traced)")[0]


def plot_stability_map(smap: Any, ax: Any = None, verification: Any = None) -> dict[str, Any]:
    """A traced stability-region map (Figs. 3, 11): the boundary by crossing root, the limit
    lines, P0, P1, multiple-root points, and the stable side shaded.

    Parameters
    ----------
    smap : StabilityMap
        From :func:`jsblin.stability.region.stability_map`.
    ax : matplotlib Axes, optional
    verification : MapVerification, optional
        From :func:`jsblin.stability.routh.verify_stability_map`: its exact (Routh-Hurwitz)
        region is shaded and its exact boundary points drawn beside the trace; without it
        the closed traced polygon is shaded.

    Returns
    -------
    dict of str to artists
    """
    ax = _axes(ax)
    out: dict[str, Any] = {"boundary": [], "limits": [], "segment_labels": [], "markers": [], "multiple": []}
    _stable_fill(smap, ax, out, verification)
    _boundary(smap, ax, out)
    _frame(smap, ax, out)
    x, y = smap.names
    extra = ""
    if verification is not None and hasattr(verification, "max_distance"):
        extra = f"; max distance to exact {verification.max_distance:.1e}"
    ax.set_title(f"Stability region in the {parameter_label(x)}-{parameter_label(y)} plane "
                 f"({smap.solves} solves{extra})", fontsize=10)
    out["legend"] = ax.legend(fontsize=7, loc="best", framealpha=0.9)
    return out


def plot_stability_lines(smap: Any, ax: Any = None, kinds: Sequence[str] | None = None,
                         verification: Any = None) -> dict[str, Any]:
    """Lines of constant lambda, real part sigma (the ``"damping"`` lines: a decay rate, not a
    damping ratio) or imaginary part omega (``"frequency"``) inside the region (Figs. 4, 12,
    13), over the traced boundary. Each line is labelled with its level at one of its ends,
    where the lines from one seed fan apart, off the other labels.

    Parameters
    ----------
    smap : StabilityMap
        Traced with ``lines=...``.
    kinds : sequence of str, optional
        Which of ``"lambda"``, ``"damping"``, ``"frequency"`` to draw (default all present).
    verification : MapVerification, optional
        Shades the exact stable region.

    Returns
    -------
    dict of str to artists
        ``"lines"`` and ``"line_labels"`` besides the map's.
    """
    ax = _axes(ax)
    out: dict[str, Any] = {"boundary": [], "limits": [], "segment_labels": [], "markers": [], "multiple": [],
                           "lines": [], "line_labels": []}
    _stable_fill(smap, ax, out, verification)
    _boundary(smap, ax, out, labels=True)
    chosen = [ln for ln in smap.lines if kinds is None or ln.kind in kinds]
    seen: set[str] = set()
    for ln in chosen:
        color, style, sym = _LINE_STYLE[ln.kind]
        line, = ax.plot(ln.points[:, 0], ln.points[:, 1], style, color=color, linewidth=1.2,
                        label=_LINE_NAME[ln.kind] if ln.kind not in seen else None)
        if "seeds" not in out:
            out["seeds"] = ax.plot([q.seed[0] for q in chosen], [q.seed[1] for q in chosen], "o", color="0.3",
                                   ms=3, label="seeds (abscissa through P0)")[0]
        seen.add(ln.kind)
        out["lines"].append(line)
    _frame(smap, ax, out)
    out["line_labels"] = label_lines(ax, chosen, out["markers"] + out["segment_labels"])
    what = " and ".join(_LINE_WHAT[k] for k in ("lambda", "damping", "frequency") if k in seen) or "nothing"
    ax.set_title(f"Lines of constant {what} in the stability region", fontsize=10)
    out["legend"] = ax.legend(fontsize=7, loc="best", framealpha=0.9)
    return out


def label_lines(ax: Any, lines: Sequence[Any], avoid: Sequence[Any]) -> list[Any]:
    """Each line's level near one of its two ends (where the lines of a seed fan apart) or its
    seed: the first place whose label box stays inside the axes and overlaps no label placed
    before nor the texts in ``avoid`` (P0, P1, the boundary's mode names). The limits of
    ``ax`` must be final: the boxes are estimated in display points."""
    to_points = 72.0 / ax.figure.dpi
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    (fx0, fy0), (fx1, fy1) = ax.transData.transform([(x0, y0), (x1, y1)]) * to_points
    placed: list[tuple[float, float, float, float]] = []
    for a in avoid:  # a box of the text's estimated size at its anchor and offset
        px, py = ax.transData.transform(a.xy) * to_points
        ox, oy = a.xyann if a.anncoords == "offset points" else (0.0, 0.0)
        size = a.get_fontsize()
        w = 0.62 * size * len(a.get_text().replace("$", "").replace("_", "")) + 2.0
        placed.append((px + ox - 1.0, py + oy - 2.0, px + ox + w, py + oy + 1.3 * size))

    def cost(box: tuple[float, float, float, float]) -> int:
        """0 for a free place; a box leaving the axes is worse than one over a neighbour."""
        inside = fx0 <= box[0] and box[2] <= fx1 and fy0 <= box[1] and box[3] <= fy1
        return (0 if inside else 100) + sum(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3]
                                            for b in placed)

    out = []
    for ln in lines:
        color, _, sym = _LINE_STYLE[ln.kind]
        text = f"{sym}={ln.level:.3g}"
        w, h = 4.4 * len(text.replace("$", "").replace("\\", "")) + 3.0, 9.0
        anchors = []
        n = len(ln.points)
        for end, inner in ((ln.points[-1], ln.points[max(0, n - 4)]), (ln.points[0], ln.points[min(3, n - 1)])):
            # a little back along the line's last stretch from where it leaves the region
            px, py = ax.transData.transform((min(max(end[0], x0), x1), min(max(end[1], y0), y1))) * to_points
            qx, qy = ax.transData.transform(inner) * to_points
            norm = max(((px - qx) ** 2 + (py - qy) ** 2) ** 0.5, 1e-9)
            anchors.append((px - 12.0 * (px - qx) / norm, py - 12.0 * (py - qy) / norm))
        anchors.append(tuple(ax.transData.transform(ln.seed) * to_points))
        boxes = [(ax_ + dx, ay + dy - h / 2, ax_ + dx + w, ay + dy + h / 2)
                 for ax_, ay in anchors for dx in (3.0, -w - 3.0) for dy in (0.0, 10.0, -10.0, 20.0, -20.0)]
        box = min(boxes, key=cost)  # the first free place, else the least crowded
        placed.append(box)
        xy = ax.transData.inverted().transform((box[0] / to_points, (box[1] + h / 2) / to_points))
        out.append(ax.annotate(text, xy, fontsize=7, color=color, va="center",
                               bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.75}))
    return out


def plot_stacked_maps(stack: Any, ax: Any = None) -> dict[str, Any]:
    """A three-dimensional region as contours: each 2-D map's boundary at its value of the
    third parameter (Sec. 4.4).

    Returns
    -------
    dict of str to artists
        ``"contours"`` (one list of lines per map) and ``"legend"``.
    """
    import matplotlib.pyplot as plt

    ax = _axes(ax)
    out: dict[str, Any] = {"contours": []}
    cmap = plt.get_cmap("viridis")
    n = max(1, len(stack.maps) - 1)
    for k, (value, mp) in enumerate(zip(stack.values, stack.maps)):
        color = cmap(k / n)
        lines = []
        for m, seg in enumerate(s for s in mp.boundary if s.crossing != "limit"):
            lines.append(ax.plot(seg.points[:, 0], seg.points[:, 1], color=color, linewidth=1.6,
                                 label=f"{parameter_label(stack.name)} = {value:g}" if m == 0 else None)[0])
        out["contours"].append(lines)
    if stack.maps:
        first = stack.maps[0]
        x0, x1, y0, y1 = first.limits
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_xlabel(parameter_label(first.labels[0]))
        ax.set_ylabel(parameter_label(first.labels[1]))
    ax.set_title(f"Stability boundaries at values of {parameter_label(stack.name)}", fontsize=10)
    ax.grid(True, alpha=0.25)
    out["legend"] = ax.legend(fontsize=7)
    return out


# -- figure files of the commands -----------------------------------------------------------

def _figure():
    from matplotlib.figure import Figure

    # fixed margins: a layout engine would redraw every figure several times
    fig = Figure(figsize=(7.2, 5.8))
    fig.subplots_adjust(left=0.11, right=0.97, bottom=0.09, top=0.89)
    return fig


def save_figure_files(fig: Any, out: Any, stem: str) -> list:
    """``fig`` as ``out/stem.png`` and ``out/stem.svg``, atomically; the SVG keeps its words as
    text (searchable, and what a test reads), not as outlines."""
    from pathlib import Path

    import matplotlib

    from jsblin._io import write_atomic

    written = []
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        for suffix in (".png", ".svg"):
            written.append(write_atomic(Path(out) / f"{stem}{suffix}", lambda tmp: fig.savefig(tmp, dpi=130)))
    return written


def save_map_figures(smap: Any, out: Any, *, exact: Any = None, title: str = "") -> list:
    """The map (Fig. 11) and, when lines were traced, the real-root (Fig. 12) and
    complex-root (Fig. 13) line maps, PNG and SVG, written atomically into ``out``.

    Parameters
    ----------
    smap : jsblin.stability.region.StabilityMap
    out : path-like
        An existing directory.
    exact : jsblin.stability.routh.MapVerification, optional
        Shaded beside the trace.
    title : str

    Returns
    -------
    list of pathlib.Path
    """
    written = []
    fig = _figure()
    plot_stability_map(smap, fig.add_subplot(), verification=exact)
    if title:
        fig.suptitle(title, fontsize=10)
    written += save_figure_files(fig, out, "stability_map")
    kinds = {ln.kind for ln in smap.lines}
    for stem, group in (("stability_map_real_roots", ("lambda",)),
                        ("stability_map_complex_roots", ("damping", "frequency"))):
        if kinds & set(group):
            fig = _figure()
            plot_stability_lines(smap, fig.add_subplot(), kinds=group, verification=exact)
            if title:
                fig.suptitle(title, fontsize=10)
            written += save_figure_files(fig, out, stem)
    return written


def save_root_locus_figure(loc: Any, out: Any, *, title: str = "") -> list:
    """The modified root locus (Figs. 1-4), PNG and SVG, written atomically into ``out``."""
    fig = _figure()
    plot_root_locus(loc, fig.add_subplot())
    if title:
        fig.suptitle(title, fontsize=10)
    return save_figure_files(fig, out, "root_locus")
