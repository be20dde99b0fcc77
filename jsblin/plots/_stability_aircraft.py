"""Figures of a JSBSim aircraft's stability map: the verification points on the traced boundary.

Drawn over :func:`jsblin.plots._stability.plot_stability_map` or
:func:`~jsblin.plots._stability.plot_stability_lines`; nothing here computes.
"""

from __future__ import annotations

from typing import Any

__all__ = ["plot_verification_points"]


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
