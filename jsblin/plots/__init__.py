"""Every matplotlib figure jsblin draws.

Importing this package does not import matplotlib; each ``plot_*`` function does, when
called.
"""

from jsblin.plots._modes import plot_mode_comparison, plot_modes
from jsblin.plots._response import plot_envelope, plot_response
from jsblin.plots._stability import plot_root_locus, plot_stability_lines, plot_stability_map, plot_stacked_maps
from jsblin.plots._sweep import plot_sweep_modes
from jsblin.plots._validate import plot_validation

__all__ = ["plot_envelope", "plot_mode_comparison", "plot_modes", "plot_response", "plot_sweep_modes"]
__all__ += ["plot_validation"]
__all__ += ["plot_root_locus", "plot_stability_lines", "plot_stability_map", "plot_stacked_maps"]
