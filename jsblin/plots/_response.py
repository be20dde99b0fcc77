"""Figures of linear against nonlinear responses and of the linear model's validity envelope."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

__all__ = ["plot_response", "plot_envelope"]

_NL_STYLE = {"color": "C0", "linestyle": "-", "linewidth": 1.6}
_LIN_STYLE = {"color": "C3", "linestyle": "--", "linewidth": 1.4}
_INPUT_COLORS = ("C2", "C1", "C4", "C5", "C6", "C8", "C9")
_NL_LABEL = "nonlinear (JSBSim)"
_LIN_LABEL = "linear (TM-78710 Eq. 12)"
_REF_STYLE = {"color": "0.55", "linestyle": ":", "linewidth": 1.2}
_REF_LABEL = "JSBSim without input (the linear model's reference)"
_DEGREES = {"rad": (180.0 / np.pi, "deg"), "rad/s": (180.0 / np.pi, "deg/s")}


def _grid(n_panels: int) -> tuple[int, int]:
    cols = 1 if n_panels <= 4 else 2
    return (n_panels + cols - 1) // cols, cols


def _describe(spec: Any) -> str:
    if spec.shape == "csv":
        scale = "" if spec.amplitude == 1.0 else f" x{spec.amplitude:g}"
        return f"{spec.control} csv {spec.csv_path}{scale}"
    text = f"{spec.control} {spec.shape} {spec.amplitude:.4g} {spec.unit}"
    if spec.duration_s is not None:
        text += f" {spec.duration_s:g} s"
    if spec.shape == "sweep":
        text += f" {spec.f0_hz:g}-{spec.f1_hz:g} Hz"
    return text + (f" @{spec.start_s:g} s" if spec.start_s else "")


def plot_response(run: Any, states: Sequence[str] | None = None, fig: Any = None) -> dict[str, list[Any]]:
    """One panel per state, nonlinear solid and linear dashed, and the input in its own panel.

    Parameters
    ----------
    run : ResponseRun
        From :func:`jsblin.response.run_response`.
    states : sequence of str, optional
        States to draw, in order (default the states that move,
        :func:`jsblin.response.moving_states`). Angles and angular rates are drawn in deg
        and deg/s.
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (cleared); a new one is made when omitted.

    Returns
    -------
    dict of str to list of matplotlib artists
        Per state name its ``[nonlinear_line, linear_line]``, then the reference line
        (JSBSim without input) when ``run.reference == "unforced"``; under ``"input"``
        one line per perturbed control; under ``"legend"`` the figure legend.
    """
    import matplotlib.pyplot as plt

    from jsblin.response import moving_states

    names = list(moving_states(run) if states is None else states)
    for name in names:
        if name not in run.states:
            from jsblin.errors import UnknownNameError

            raise UnknownNameError(f"state {name!r} is not one of {', '.join(run.states)}")
    rows, cols = _grid(len(names) + 1)
    if fig is None:
        fig = plt.figure(figsize=(6.4 * cols, 1.9 * rows + 0.9))
    else:
        fig.clear()
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    flat = [ax for row in axes for ax in row]
    t = np.asarray(run.t_s)
    artists: dict[str, list[Any]] = {}
    for ax, name in zip(flat, names):
        j = run.states.index(name)
        unit = run.state_units[j] if j < len(run.state_units) else ""
        # a reader reads attitudes and rates in degrees
        scale, unit = _DEGREES.get(unit, (1.0, unit))
        if run.reference == "unforced":
            ref, = ax.plot(t, scale * run.x_reference[:, j], label=_REF_LABEL, **_REF_STYLE)
        nl, = ax.plot(t, scale * run.x_nonlinear[:, j], label=_NL_LABEL, **_NL_STYLE)
        lin, = ax.plot(t, scale * run.x_linear[:, j], label=_LIN_LABEL, **_LIN_STYLE)
        ax.set_ylabel(f"{name} ({unit})" if unit else name)
        # absolute states (u ~ 200 m/s moving by mm/s) would otherwise get an offset label
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(True, alpha=0.3)
        artists[name] = [nl, lin] + ([ref] if run.reference == "unforced" else [])
    ax_in = flat[len(names)]
    moved = [i for i in range(len(run.controls)) if np.any(run.du[:, i] != 0.0)]
    units = list(dict.fromkeys(run.control_units[i] for i in moved))
    # Two units (deg and a throttle's norm) share the panel on twin y axes; more fall back
    # to one axis in mixed units.
    ax_by_unit = {units[0]: ax_in} if units else {}
    if len(units) == 2:
        ax_by_unit[units[1]] = ax_in.twinx()
    lines = []
    for k, i in enumerate(moved):
        unit = run.control_units[i]
        ax = ax_by_unit.get(unit, ax_in)
        line, = ax.plot(t, run.du[:, i], color=_INPUT_COLORS[k % len(_INPUT_COLORS)], linewidth=1.4,
                        label=f"{run.controls[i]} ({unit})", drawstyle="steps-post")
        lines.append(line)
    if len(units) == 2:
        ax_in.set_ylabel(f"input Δ ({units[0]})")
        ax_by_unit[units[1]].set_ylabel(f"input Δ ({units[1]})")
    else:
        ax_in.set_ylabel(f"input Δ ({units[0]})" if len(units) == 1 else "input Δ (control units)")
    ax_in.grid(True, alpha=0.3)
    if lines:
        ax_in.legend(lines, [ln.get_label() for ln in lines], loc="best", fontsize="small")
    artists["input"] = lines
    for ax in flat[len(names) + 1:]:
        ax.set_visible(False)
    # The time label goes under the lowest visible panel of each column.
    for c in range(cols):
        col_axes = [axes[r][c] for r in range(rows) if axes[r][c].get_visible()]
        if col_axes:
            col_axes[-1].set_xlabel("time (s)")
            col_axes[-1].xaxis.set_tick_params(labelbottom=True)
    for ax in flat:
        ax.set_xlim(float(t[0]), float(t[-1]))
    # from the amplitudes actually flown, which a scaled spec's text no longer states
    inputs = ", ".join(_describe(spec) for spec in run.inputs)
    title = f"{run.aircraft}: {inputs}" if run.aircraft else inputs
    fig.suptitle(title, fontsize="medium")
    first = artists[names[0]] if names else []
    legend = fig.legend(first, [a.get_label() for a in first], loc="upper center", ncol=len(first),
                        bbox_to_anchor=(0.5, 0.965), frameon=False, fontsize="small") if first else None
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    artists["legend"] = [legend] if legend is not None else []
    return artists


def plot_envelope(envelope: Any, ax: Any = None) -> dict[str, list[Any]]:
    """Normalized RMS mismatch against input amplitude, per state, with the threshold.

    Parameters
    ----------
    envelope : Envelope
        From :func:`jsblin.response.validity_envelope`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure is made when omitted.

    Returns
    -------
    dict of str to list of matplotlib artists
        Per state its ``[curve]`` plus the crossing marker when there is one; under
        ``"threshold"`` the threshold line.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 4.6))
    scales = np.asarray(envelope.scales, dtype=float)
    artists: dict[str, list[Any]] = {}
    for j, name in enumerate(envelope.states):
        col = np.asarray(envelope.normalized_rms[:, j], dtype=float)
        if not np.any(np.isfinite(col) & (col > 0.0)):
            continue
        line, = ax.plot(scales, 100.0 * col, marker="o", linewidth=1.4, label=name)
        artists[name] = [line]
        limit = envelope.limit_scale[j]
        if np.isfinite(limit):
            mark, = ax.plot([limit], [100.0 * envelope.threshold], marker="x", markersize=9,
                            color=line.get_color(), linestyle="none")
            artists[name].append(mark)
    thr = ax.axhline(100.0 * envelope.threshold, color="k", linestyle=":", linewidth=1.2,
                     label=f"threshold {100.0 * envelope.threshold:g} %")
    artists["threshold"] = [thr]
    if np.all(scales > 0.0):
        ax.set_xscale("log")
        ax.xaxis.set_minor_locator(plt.NullLocator())
    ax.set_xticks(scales, [f"{s:g}" for s in scales])
    ax.set_yscale("log")
    ax.set_xlabel("amplitude factor (× each --input amplitude)")
    ax.set_ylabel("normalized RMS mismatch (%)")
    ax.set_title("validity envelope: " + ", ".join(envelope.inputs), fontsize="medium")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small", ncol=2)
    ax.figure.tight_layout()
    return artists
