"""Benchmark: the whole ``jsblin trim-and-linearize`` against a JSBSim script doing the same job.

Both run as fresh processes, as a user runs them, on the 737 at TM-78710 Table VI
condition VI (forward c.g., bare airframe), with stdout thrown away:

- jsblin: ``python -m jsblin trim-and-linearize 737 --condition VI --fcs off`` (imports,
  the runtime copy, loading, trim, the 5-point linearization with error estimates and
  the default kink-aware steps, modes, flying qualities, the printed report);
- JSBSim: a script that loads the same runtime copy, sets the condition's altitude and
  Mach number, runs JSBSim's full trim (``do_trim(1)``), ``jsbsim.FGLinearization`` and
  ``numpy.linalg.eig`` of its system matrix.

Modules are byte-compiled once before timing (in a temporary ``PYTHONPYCACHEPREFIX``), as
an installed package has them. The two alternate, so a change of load on the machine (it is shared) hits both alike; the
median of each is reported with the load average, and the last line is the ratio, the
script's time over jsblin's, as ``N.NNx`` (at least 1: jsblin is no slower).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time

_JSBSIM_SCRIPT = """\
import sys
import numpy as np
import jsbsim

root, model, alt_ft, mach, terrain_ft, engines = sys.argv[1:7]
fdm = jsbsim.FGFDMExec(root)
fdm.set_debug_level(0)
fdm.load_model(model)
fdm["ic/h-sl-ft"] = float(alt_ft)
fdm["ic/terrain-elevation-ft"] = float(terrain_ft)
fdm["ic/mach"] = float(mach)
fdm["ic/gamma-deg"] = 0.0
for i in range(int(engines)):
    fdm[f"propulsion/engine[{i}]/set-running"] = 1
fdm.run_ic()
fdm.do_trim(1)
lin = jsbsim.FGLinearization(fdm)
eigenvalues = np.linalg.eig(np.asarray(lin.system_matrix))[0]
print(eigenvalues)
"""


def _time_s(cmd: list[str], env: dict) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True, env=env)
    return time.perf_counter() - t0


def main(repeat: int = 7) -> int:
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.session import Session
    from jsblin.units import M_PER_FT

    config, root = resolve_config("737")
    condition = named_condition(config, "VI")
    session = Session(config, root, condition, "off")  # builds the runtime copy both load
    alt_ft = condition.altitude_m / M_PER_FT
    with tempfile.TemporaryDirectory(prefix="jsblin-bench-") as tmp:
        # Byte-compiled modules, as an installed package has them (pip compiles them; a
        # PYTHONDONTWRITEBYTECODE environment would recompile jsblin in every run), kept in
        # a temporary folder: the warm-up runs write them.
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = os.path.join(tmp, "pycache")
        script = os.path.join(tmp, "jsbsim_pipeline.py")
        with open(script, "w", encoding="utf-8") as fh:
            fh.write(_JSBSIM_SCRIPT)
        theirs_cmd = [sys.executable, script, str(session.runtime.root), session.runtime.model,
                      repr(alt_ft), repr(condition.mach), repr(alt_ft - 5000.0), str(session.n_engines)]
        ours_cmd = [sys.executable, "-m", "jsblin", "trim-and-linearize", "737", "--condition", "VI",
                    "--fcs", "off"]
        for _ in range(2):  # the file cache, the byte code and the runtime copy
            _time_s(ours_cmd, env)
            _time_s(theirs_cmd, env)
        ours, theirs = [], []
        load0 = os.getloadavg()[0]
        for _ in range(repeat):
            ours.append(_time_s(ours_cmd, env))
            theirs.append(_time_s(theirs_cmd, env))
        load1 = os.getloadavg()[0]
    ours_ms, theirs_ms = 1e3 * statistics.median(ours), 1e3 * statistics.median(theirs)
    print(f"aircraft: 737, condition VI fwd, bare airframe; {repeat} alternating runs of each, median "
          f"(load average {load0:.2f} -> {load1:.2f} on {os.cpu_count()} cores)")
    print(f"jsblin trim-and-linearize (whole command, fresh process):             {ours_ms:8.1f} ms")
    print(f"JSBSim script: load, do_trim(1), FGLinearization, eig (fresh process): {theirs_ms:8.1f} ms")
    print(f"ratio (JSBSim script / jsblin trim-and-linearize): {theirs_ms / ours_ms:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
