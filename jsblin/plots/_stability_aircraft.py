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
    labels = [ax.annotate(f"{p.max_real_part:+.0e}", p.point, textcoords="offset points", xytext=(-30, 7),
                          fontsize=7) for p in verification.points]
    return {"points": line, "labels": labels}
