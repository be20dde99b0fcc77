"""Figures of a JSBSim aircraft's stability map: the verification points on the traced boundary.

Drawn over :func:`jsblin.plots._stability.plot_stability_map` or
:func:`~jsblin.plots._stability.plot_stability_lines`; nothing here computes.
"""

from __future__ import annotations

from typing import Any

__all__ = ["plot_verification_points", "save_aircraft_map_figures"]


def plot_verification_points(verification: Any, ax: Any = None) -> dict[str, Any]:
    """The boundary points re-flown in the patched nonlinear model (traced points projected
    onto the affine model's exact boundary), labelled by the largest real part of their
    re-linearized lateral roots.

    Parameters
    ----------
    verification : jsblin.derivatives.BoundaryVerification
    ax : matplotlib Axes, optional

    Returns
    -------
    dict of str to artists
        ``"points"`` (one Line2D) and ``"labels"`` (annotations).
    """
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7.0, 5.6))
    xs = [p.point[0] for p in verification.points]
    ys = [p.point[1] for p in verification.points]
    worst = verification.max_abs_real_part
    what = "a trim failed" if worst != worst else f"|max Re| <= {worst:.1e} 1/s"  # NaN: a failed trim
    line, = ax.plot(xs, ys, "o", ms=8, mfc="none", mec="k", mew=1.4, label=f"re-flown in JSBSim: {what}")
    labels = []
    for p in verification.points:
        # outside the region, along the (outward) normal as drawn, clear of the lines inside
        a = ax.transData.transform(p.point)
        b = ax.transData.transform((p.point[0] + 1e-3 * p.normal[0], p.point[1] + 1e-3 * p.normal[1]))
        d = (b - a) / max(float(((b - a) ** 2).sum()) ** 0.5, 1e-12)
        labels.append(ax.annotate(f"{p.max_real_part:+.0e}", p.point, textcoords="offset points",
                                  xytext=(16 * d[0], 16 * d[1]), fontsize=7,
                                  ha="left" if d[0] > 0.3 else ("right" if d[0] < -0.3 else "center"),
                                  va="bottom" if d[1] > 0.3 else ("top" if d[1] < -0.3 else "center")))
    return {"points": line, "labels": labels}


def save_aircraft_map_figures(smap: Any, out: Any, *, exact: Any = None, verification: Any = None,
                              title: str = "") -> list:
    """``stability_map`` (Fig. 11), ``stability_map_real_roots`` (Fig. 12: spiral and roll
    constant-lambda lines) and ``stability_map_complex_roots`` (Fig. 13: Dutch-roll
    constant real-part and frequency lines) of a JSBSim aircraft, PNG and SVG (as the
    dataset maps', :func:`jsblin.plots._stability.save_map_figures`), with the verification
    points, written atomically into the directory ``out``.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from jsblin.plots._stability import label_lines, plot_stability_lines, plot_stability_map, save_figure_files

    out = Path(out)
    written = []
    kinds = {ln.kind for ln in smap.lines}
    for stem, group in (("stability_map", None), ("stability_map_real_roots", ("lambda",)),
                        ("stability_map_complex_roots", ("damping", "frequency"))):
        if group is not None and not kinds & set(group):
            continue
        fig = Figure(figsize=(9.6, 5.8), layout="constrained")
        ax = fig.add_subplot()
        if group is None:
            art = plot_stability_map(smap, ax, verification=exact)
        else:
            art = plot_stability_lines(smap, ax, kinds=group, verification=exact)
        if verification is not None:
            reflown = plot_verification_points(verification, ax)
            if group is not None:  # the level labels placed again, off the re-flown points' labels too
                for text in art["line_labels"]:
                    text.remove()
                art["line_labels"] = label_lines(ax, [ln for ln in smap.lines if ln.kind in group],
                                                 art["markers"] + art["segment_labels"] + reflown["labels"])
        # beside the axes: inside, it hides the labels of the re-flown points outside the region
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, framealpha=0.9)
        if title:
            fig.suptitle(title, fontsize=10)
        written += save_figure_files(fig, out, stem)
    return written
