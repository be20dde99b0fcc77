"""Benchmark: jsblin's trim-and-linearize against JSBSim's own FGLinearization.

Both run in this process on the same socket-free runtime copy of the 737 at TM-78710
Table VI condition VI (forward c.g., bare airframe):

- jsblin: trim (JSBSim's full trim as a seed, then Newton to 1e-6 m/s^2) and the
  5-point JACMAT of the 9 body-axis states and all 5 controls (A 9x9, B 9x5, with
  error estimates), with the default kink-aware steps and, alternating with them,
  ``--steps appendix-b`` (the seed's steps: what the kink checks cost);
- FGLinearization: JSBSim's own linearization of the same trim point (12 states, 4
  normalized inputs, 5-point stencil), on a second FGFDMExec of the same copy, after
  JSBSim's own trim.

Each is repeated and the median time reported; the last line is the speed-up,
FGLinearization's time over jsblin's, as ``NN.Nx``.
"""

from __future__ import annotations

import statistics
import sys
import time

from _bench import median_ms


def main(repeat: int = 15) -> int:
    import jsbsim

    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.linearize import linearize
    from jsblin.session import Session, _quiet_fds
    from jsblin.trim import trim

    config, root = resolve_config("737")
    condition = named_condition(config, "VI")
    session = Session(config, root, condition, "off")

    def ours(steps="adaptive"):
        tp = trim(session)
        linearize(session, tp, points=5, steps=steps)

    ours()  # warm caches (property nodes, runtime copy)
    # The two step modes alternate, so a load change on the machine hits both alike.
    times = {"adaptive": [], "appendix-b": []}
    for _ in range(repeat):
        for mode in times:
            t0 = time.perf_counter()
            ours(mode)
            times[mode].append((time.perf_counter() - t0) * 1e3)
    jsblin_ms = statistics.median(times["adaptive"])
    seed_ms = statistics.median(times["appendix-b"])
    tp = trim(session)
    t0 = time.perf_counter()
    model = linearize(session, tp, points=5)
    lin_only_ms = (time.perf_counter() - t0) * 1e3
    seed_evaluations = linearize(session, tp, points=5, steps="appendix-b").provenance["evaluations"]

    with _quiet_fds():
        fdm = jsbsim.FGFDMExec(str(session.runtime.root))
        fdm.set_debug_level(0)
        fdm.load_model(session.runtime.model)
    for name, value in tp.properties.items():
        fdm[name] = value
    fdm["ic/terrain-elevation-ft"] = fdm["ic/h-sl-ft"] - 5000.0
    for i in range(session.n_engines):
        fdm[f"propulsion/engine[{i}]/set-running"] = 1
    fdm.run_ic()
    with _quiet_fds():
        fdm.do_trim(1)

    def theirs():
        jsbsim.FGLinearization(fdm)

    fgl_ms = median_ms(theirs, max(3, repeat // 3))
    lin = jsbsim.FGLinearization(fdm)
    print(f"aircraft: 737, condition VI fwd, bare airframe; {repeat} repeats, median")
    print(f"jsblin trim + 5-point linearization, --steps appendix-b: {seed_ms:8.2f} ms "
          f"({seed_evaluations} evaluations)")
    print(f"jsblin trim + 5-point linearization (9 states x 5 controls, --steps adaptive): {jsblin_ms:8.2f} ms "
          f"(linearization alone {lin_only_ms:.2f} ms, {model.provenance['evaluations']} evaluations)")
    print(f"jsbsim.FGLinearization ({len(lin.x_names)} states x {len(lin.u_names)} inputs):      {fgl_ms:8.2f} ms")
    print(f"speed-up with --steps appendix-b: {fgl_ms / seed_ms:.1f}x")
    print(f"speed-up (FGLinearization / jsblin trim-and-linearize): {fgl_ms / jsblin_ms:.1f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
