"""The modes across a sweep's envelope: damping ratios against Mach."""

from __future__ import annotations

from typing import Any, Sequence

__all__ = ["plot_sweep_modes", "LEAST_SPAN"]

#: The least span of a panel's value axis, as a fraction of its largest |value|.
LEAST_SPAN = 0.1

_PANELS = (
    ("short_period_damping", "short-period damping ratio"),
    ("dutch_roll_damping", "Dutch-roll damping ratio"),
)
_MARKERS = ("o", "^", "s", "D", "v", "P", "X", "<", ">")


def plot_sweep_modes(summary: Any, columns: Sequence[tuple[str, str]] = _PANELS,
                     axes: Any = None) -> dict[str, Any]:
    """One panel per mode figure against the achieved Mach number.

    A panel's value axis spans at least a tenth of its largest value (:data:`LEAST_SPAN`), so
    two points 0.6 % apart do not fill it as if they differed much.

    A grid sweep draws one line per altitude (and configuration); named conditions
    draw one marker series per c.g. (and weight), each marker labelled with its
    condition. Failed points are left out; the title says how many.

    Parameters
    ----------
    summary : SweepSummary
        From :func:`jsblin.sweep.run_sweep` or :func:`jsblin.sweep.read_sweep`.
    columns : sequence of (column, title)
        :class:`~jsblin.sweep.SweepResult` mode fields to draw (default the short-period
        and Dutch-roll damping ratios).
    axes : sequence of matplotlib Axes, optional
        One per column; a new figure is made when omitted.

    Returns
    -------
    dict
        ``"figure"``; per column the list of its line artists; ``"labels"`` the
        condition labels; ``"title"``; ``"legend"``.
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(len(columns), 1, figsize=(7.5, 2.6 + 2.4 * len(columns)), sharex=True,
                                 layout="constrained", squeeze=False)
        axes = list(axes[:, 0])
    else:
        fig = axes[0].figure
    out: dict[str, Any] = {"figure": fig, "labels": []}
    handles = []
    for k, ((column, title), ax) in enumerate(zip(columns, axes)):
        series = summary.series(column)
        out[column] = []
        for i, s in enumerate(series):
            pts = [(m, v, t) for m, v, t in zip(s.mach, s.value, s.point_labels) if v is not None]
            if not pts:
                continue
            xs, ys, texts = zip(*pts)
            style = dict(marker=_MARKERS[i % len(_MARKERS)], markersize=5, color=f"C{i % 10}", label=s.label)
            (line,) = ax.plot(xs, ys, linestyle="-" if s.connect else "none", linewidth=1.3, **style)
            out[column].append(line)
            if k == 0:
                handles.append(line)
            for x, y, t in zip(xs, ys, texts):
                if t:
                    out["labels"].append(ax.annotate(t, (x, y), textcoords="offset points", xytext=(4, 4),
                                                     fontsize=7, color=f"C{i % 10}"))
        ax.set_ylabel(title)
        ax.margins(y=0.12)  # room for the condition labels above the top markers
        _least_span(ax, [float(v) for line in out[column] for v in line.get_ydata()])
        ax.grid(True, linewidth=0.4, alpha=0.5)
    axes[-1].set_xlabel("Mach number (achieved at the trim)")
    aircraft = summary.results[0].point.aircraft if summary.results else ""
    fcs = {r.point.fcs for r in summary.results}
    if len(fcs) == 1:
        aircraft += {"off": " (bare airframe, FCS off)", "on": " (FCS on)"}[fcs.pop()]
    note = f", {summary.failed} failed point{'s' if summary.failed != 1 else ''} not shown" if summary.failed else ""
    out["title"] = fig.suptitle(f"{aircraft}: modes across the sweep ({summary.ok} points{note})", fontsize=11)
    out["legend"] = None
    if handles:
        out["legend"] = fig.legend(handles=handles, loc="outside lower center", fontsize=8,
                                   ncols=min(4, len(handles)))
    return out


def _least_span(ax: Any, values: list[float]) -> None:
    """Widen the y axis about the values' middle to :data:`LEAST_SPAN` of their largest |value|."""
    if not values:
        return
    lo, hi = min(values), max(values)
    need = LEAST_SPAN * max(abs(lo), abs(hi))
    y0, y1 = ax.get_ylim()
    if y1 - y0 < need:
        mid = 0.5 * (lo + hi)
        ax.set_ylim(mid - 0.5 * need, mid + 0.5 * need)
