"""The figure of a validation: one panel per control axis, JSBSim against the linear model."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_validation"]

_STATE_COLORS = ("C0", "C3")


def plot_validation(validation: Any, fig: Any = None) -> dict[str, list[Any]]:
    """One panel per flown axis: the judged states' perturbations, nonlinear solid, linear dashed.

    Each state is drawn as its move from JSBSim's unforced run (what the mismatch is
    measured about); the second state of a panel has its own y axis on the right, since
    the states of an axis differ in unit (q in rad/s, theta in rad).

    Parameters
    ----------
    validation : jsblin.validate.Validation
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (cleared); a new one is made when omitted.

    Returns
    -------
    dict of str to list of matplotlib artists
        Per axis its lines, nonlinear and linear for each judged state in turn; under
        ``"title"`` the figure's title.
    """
    import matplotlib.pyplot as plt

    flown = [a for a in validation.axes if a.run is not None]
    n = max(len(flown), 1)
    if fig is None:
        fig = plt.figure(figsize=(8.0, 2.3 * n + 0.8))
    else:
        fig.clear()
    axes = fig.subplots(n, 1, squeeze=False)[:, 0]
    artists: dict[str, list[Any]] = {}
    for ax, a in zip(axes, flown):
        run = a.run
        t = np.asarray(run.t_s)
        lines = []
        host = ax
        for k, name in enumerate(a.plan.states):
            j = run.states.index(name)
            unit = run.state_units[j]
            target = host if k == 0 else host.twinx()
            color = _STATE_COLORS[k % len(_STATE_COLORS)]
            nl, = target.plot(t, run.x_nonlinear[:, j] - run.x_reference[:, j], color=color, linewidth=1.6,
                              label=f"{name} JSBSim")
            lin, = target.plot(t, run.x_linear[:, j] - run.x_reference[:, j], color=color, linestyle="--",
                               linewidth=1.3, label=f"{name} linear")
            target.set_ylabel(f"Δ{name} ({unit})", color=color)
            target.tick_params(axis="y", colors=color)
            lines += [nl, lin]
        nrms = ", ".join(f"{s} {100 * a.normalized_rms(s):.2f} %" for s in a.plan.states)
        ax.set_title(f"{a.plan.axis} {a.plan.shape} {a.plan.amplitude:+.3g} {a.plan.unit}: {nrms} "
                     f"(bound {100 * a.plan.bound:g} %) — {a.verdict}", fontsize="small")
        ax.grid(True, alpha=0.3)
        ax.set_xlim(float(t[0]), float(t[-1]))
        ax.legend(lines, [ln.get_label() for ln in lines], loc="best", fontsize="x-small", ncol=2,
                  framealpha=0.6)
        artists[a.plan.axis] = lines
    axes[-1].set_xlabel("time (s)")
    title = fig.suptitle(f"{validation.aircraft}: linear model against JSBSim, about its unforced run — "
                         f"{validation.verdict}", fontsize="medium")
    artists["title"] = [title]
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return artists
