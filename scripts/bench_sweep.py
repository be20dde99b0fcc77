"""Benchmark: the 18 points of TM-78710 conditions I-IX x (fwd, aft) through ``run_sweep``.

Runs, in one process, the same sweep on

- this process alone (no pool): the compute rate without any inter-process cost, with
  a breakdown of one point into trim, linearization, modes and the JSON document;
- a local process pool of 1 worker and of 2 workers;
- a Dask ``LocalCluster`` of 2 worker processes (one thread each) on loopback;

and prints points per second and the parallel efficiency ``rate(2) / (2 rate(1))``.

"cold" is the first sweep on a new pool or cluster: worker start-up, imports and the
JSBSim loads (one per mass case and worker) included; the Dask cluster's own start is
timed separately. "warm" repeats the sweep on the same workers, into new directories,
so every worker already holds its sessions: the steady state of a long sweep. Each warm
figure is the median of ``--repeat`` sweeps; the best round (the least disturbed by other
processes) is printed too, with the efficiency it gives.

Targets (issue 8): 100 points/s per worker for trim-and-linearize, 80 % parallel
efficiency on 2 cores. The machine's load average is printed before and after: other
processes on the same cores make every figure here worse.

Usage: python scripts/bench_sweep.py [--repeat 7] [--points 5]
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import tempfile
import time


def _timed_sweep(points, out_dir, **kwargs) -> float:
    from jsblin.sweep import run_sweep

    t0 = time.perf_counter()
    summary = run_sweep(points, out_dir, **kwargs)
    elapsed = time.perf_counter() - t0
    if summary.computed != len(points) or summary.ok != len(points):
        raise SystemExit(f"bench: expected {len(points)} fresh successful points, got {summary.computed} computed, "
                         f"{summary.ok} ok, {summary.failed} failed")
    return elapsed


def _breakdown(points, repeat: int) -> dict[str, float]:
    """Median ms per point of each phase, in this process, sessions already loaded."""
    import json

    from jsblin.linearize import analyze_model, linearize
    from jsblin.sweep import _config, _session, point_condition
    from jsblin.trim import trim

    phases: dict[str, list[float]] = {k: [] for k in ("retarget", "trim", "linearize", "modes", "document", "json")}
    for _ in range(repeat):
        for p in points:
            config, root = _config(p.aircraft, p.root)
            cond = point_condition(p, config)
            t0 = time.perf_counter()
            s = _session(p, config, root, cond)
            t1 = time.perf_counter()
            tp = trim(s)
            t2 = time.perf_counter()
            model = linearize(s, tp, points=p.points)
            t3 = time.perf_counter()
            extra = analyze_model(model, cond).to_dict()
            t4 = time.perf_counter()
            doc = model.to_dict(extra)
            t5 = time.perf_counter()
            json.dumps(doc)
            t6 = time.perf_counter()
            for key, dt in zip(phases, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5)):
                phases[key].append(dt * 1e3)
    return {k: statistics.median(v) for k, v in phases.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=7, help="warm sweeps per executor (default 7)")
    parser.add_argument("--points", type=int, choices=(3, 5, 7), default=5, help="Lagrange formula (default 5)")
    args = parser.parse_args()

    from concurrent.futures import ProcessPoolExecutor
    from contextlib import ExitStack

    from jsblin.sweep import _init_worker, build_points

    points = build_points("737", conditions="all", cgs=["fwd", "aft"], points=(args.points,))
    n = len(points)
    print(f"bench_sweep: {n} points (737 conditions I-IX x fwd, aft; {args.points}-point JACMAT, FCS "
          f"{points[0].fcs}), {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start")
    base = tempfile.mkdtemp(prefix="jsblin-bench-sweep-")
    executors: dict[str, tuple[int, dict]] = {"this process (no pool)": (1, {"workers": 0})}
    cold: dict[str, float] = {}
    warm: dict[str, list[float]] = {}
    start_s = None
    try:
        with ExitStack() as stack:
            for workers in (1, 2):
                # A pool starts its processes on the first submit: the cold sweep includes them.
                pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker)
                stack.callback(pool.shutdown)
                executors[f"local pool, {workers} worker{'s' if workers > 1 else ''}"] = (workers, {"executor": pool})
            try:
                from distributed import Client, LocalCluster
            except ImportError:
                print("dask: not installed (pip install 'jsblin[dask]'): skipped")
            else:
                t0 = time.perf_counter()
                cluster = stack.enter_context(LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                                           host="127.0.0.1", dashboard_address=None))
                client = stack.enter_context(Client(cluster))
                start_s = time.perf_counter() - t0
                executors["dask LocalCluster, 2 workers"] = (2, {"executor": client})
            for k, (label, (_, kwargs)) in enumerate(executors.items()):
                cold[label] = n / _timed_sweep(points, os.path.join(base, f"cold{k}"), **kwargs)
            # Interleaved rounds: whatever else loads the machine weighs on every executor alike.
            for r in range(args.repeat):
                for k, (label, (_, kwargs)) in enumerate(executors.items()):
                    rate = n / _timed_sweep(points, os.path.join(base, f"warm{k}-{r}"), **kwargs)
                    warm.setdefault(label, []).append(rate)
            phases = _breakdown(points, args.repeat)
    finally:
        shutil.rmtree(base, ignore_errors=True)

    print()
    if start_s is not None:
        print(f"dask LocalCluster start-up (2 worker processes): {start_s:.2f} s, not in the figures below")
    print("one point in this process, median ms (sessions loaded): " +
          ", ".join(f"{k} {v:.2f}" for k, v in phases.items()) +
          f"; trim + linearize {phases['trim'] + phases['linearize']:.2f} ms = "
          f"{1e3 / (phases['trim'] + phases['linearize']):.0f} points/s")
    print()
    header = (f"{'executor':30s} {'workers':>7s} {'cold pts/s':>11s} {'warm pts/s':>11s} {'min':>6s} {'max':>6s} "
              f"{'warm/worker':>12s}")
    print(header)
    print("-" * len(header))
    med = {label: statistics.median(v) for label, v in warm.items()}
    for label, (workers, _) in executors.items():
        print(f"{label:30s} {workers:7d} {cold[label]:11.1f} {med[label]:11.1f} {min(warm[label]):6.1f} "
              f"{max(warm[label]):6.1f} {med[label] / workers:12.1f}")
    print()
    r1, r2 = med["local pool, 1 worker"], med["local pool, 2 workers"]
    c1, c2 = cold["local pool, 1 worker"], cold["local pool, 2 workers"]
    print(f"parallel efficiency, local pool, warm: {r2:.1f} / (2 x {r1:.1f}) = {100 * r2 / (2 * r1):.0f} % (target 80 %)")
    print(f"parallel efficiency, local pool, cold: {c2:.1f} / (2 x {c1:.1f}) = {100 * c2 / (2 * c1):.0f} %")
    b1, b2 = max(warm["local pool, 1 worker"]), max(warm["local pool, 2 workers"])
    # The best round is the one least disturbed by other processes on the same cores.
    print(f"parallel efficiency, local pool, best warm rounds: {b2:.1f} / (2 x {b1:.1f}) = {100 * b2 / (2 * b1):.0f} %")
    if "dask LocalCluster, 2 workers" in med:
        rd, cd = med["dask LocalCluster, 2 workers"], cold["dask LocalCluster, 2 workers"]
        print(f"parallel efficiency, dask, warm:       {rd:.1f} / (2 x {r1:.1f}) = {100 * rd / (2 * r1):.0f} %")
        print(f"parallel efficiency, dask, cold:       {cd:.1f} / (2 x {c1:.1f}) = {100 * cd / (2 * c1):.0f} %")
        bd = max(warm["dask LocalCluster, 2 workers"])
        print(f"parallel efficiency, dask, best warm rounds: {bd:.1f} / (2 x {b1:.1f}) = {100 * bd / (2 * b1):.0f} %")
    print(f"per worker: {r1:.1f} points/s (warm pool of 1) for a whole sweep point (trim, linearize, modes, JSON "
          f"document, file); target 100 points/s for trim-and-linearize")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
