#!/usr/bin/env python
"""Traced stability map against a brute-force eigenvalue grid of the same accuracy.

The twin-jet fighter's Cn_beta-Cl_beta map over |Cn_beta|, |Cl_beta| <= 0.3 (AEDC-TR-75
Fig. 11), in one process:

- traced: :func:`jsblin.stability.region.stability_map` (boundary only, zone 0.002);
- grid: the roots of G (eigenvalues of A(X), batched in one numpy call) at every node of
  a grid whose spacing, 0.004, places the boundary within 0.002 (half a spacing) -- the
  fastest brute force there is; a per-node loop of single solves is timed too.

Both are checked against the exact (Routh-Hurwitz) boundary. Prints solves and times of
both and the ratios; the issue's targets are 20x fewer solves and 5x less time.

Usage: ``python scripts/bench_stability_map.py [--repeat N]``
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from jsblin.stability import (
    brute_force_grid_solves,
    exact_boundary,
    lateral_equation,
    load_lateral_aircraft,
    stability_map,
    verify_stability_map,
)

LIMITS = (-0.3, 0.3, -0.3, 0.3)
ACCURACY = 0.002


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=7, help="timing repeats; the best is kept (default 7)")
    args = parser.parse_args()

    eq = lateral_equation(load_lateral_aircraft("twinjet-fighter"))
    i, j = eq.index("Cnb"), eq.index("Clb")
    width = LIMITS[1] - LIMITS[0]
    zone = ACCURACY / width
    n_nodes = brute_force_grid_solves(LIMITS, zone)
    n = int(round(np.sqrt(n_nodes)))
    axis = np.linspace(LIMITS[0], LIMITS[1], n)

    def traced():
        return stability_map(eq, "Cnb", "Clb", LIMITS, zone=zone)

    def grid():
        x = np.broadcast_to(eq.base_values, (n, n, len(eq.names))).copy()
        x[..., i] = axis[None, :]
        x[..., j] = axis[:, None]
        roots = eq.roots_many(x.reshape(-1, len(eq.names)))
        return np.all(roots.real < 0.0, axis=1).reshape(n, n)

    def grid_loop():
        stable = np.empty((n, n), dtype=bool)
        x = eq.base_values.copy()
        for a, yv in enumerate(axis):
            for b, xv in enumerate(axis):
                x[i], x[j] = xv, yv
                stable[a, b] = np.all(eq.roots(x).real < 0.0)
        return stable

    traced()  # warm-up: imports (scipy.optimize) and caches, for both
    grid()
    t_trace, smap = _best(traced, args.repeat)
    t_grid, stable = _best(grid, args.repeat)
    t_loop, stable_loop = _best(grid_loop, 1)
    assert np.array_equal(stable, stable_loop)

    ver = verify_stability_map(eq, smap)
    # the grid's boundary: midpoints of neighbouring nodes of different stability
    mids = [np.column_stack([(axis[:-1][b] + axis[1:][b]) / 2, axis[a]])
            for a, b in zip(*np.nonzero(stable[:, 1:] != stable[:, :-1]))]
    mids += [np.column_stack([axis[b], (axis[:-1][a] + axis[1:][a]) / 2])
             for a, b in zip(*np.nonzero(stable[1:, :] != stable[:-1, :]))]
    grid_pts = np.concatenate(mids) if mids else np.zeros((0, 2))
    exact = exact_boundary(eq, "Cnb", "Clb", LIMITS, spacing=1 / 600)
    # nearest exact point (0.001 apart): an upper bound of the distance to the exact boundary
    grid_err = float(np.max(np.min(np.linalg.norm(grid_pts[:, None] - exact.points[None], axis=-1), axis=1)))

    print(f"twin-jet fighter, Cnb-Clb map over {list(LIMITS)}, accuracy {ACCURACY} (best of {args.repeat})")
    print(f"  traced map      : {smap.solves:6d} solves  {t_trace * 1e3:8.1f} ms   "
          f"max distance to exact boundary {ver.max_distance:.1e}, coverage gap {ver.coverage_gap:.1e}, "
          f"closed {smap.closed}")
    print(f"  grid (batched)  : {n_nodes:6d} solves  {t_grid * 1e3:8.1f} ms   "
          f"{n}x{n} nodes, spacing {axis[1] - axis[0]:.4f}; its boundary midpoints within {grid_err:.1e} "
          f"of exact boundary points")
    print(f"  grid (loop)     : {n_nodes:6d} solves  {t_loop * 1e3:8.1f} ms   one solve per node")
    print(f"  ratio           : {n_nodes / smap.solves:6.0f}x fewer solves, {t_grid / t_trace:5.1f}x less time "
          f"than the batched grid ({t_loop / t_trace:.0f}x than the loop); targets 20x and 5x")


if __name__ == "__main__":
    main()
