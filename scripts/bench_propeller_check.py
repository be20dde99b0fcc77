"""Benchmark: what the trim's propeller-RPM check (``trim._check_propellers_steady``) costs.

For each wheel aircraft given (default: the survey's steady propeller aircraft c172p, J3Cub,
DHC6, and the 737, which has none), at the survey's condition: the trim's median time with
the check and with it removed, and the check's own median time after a trim (its first call
also reads the propellers' files for their inertia).
"""

from __future__ import annotations

import sys

from _bench import median_ms

_CONDITIONS = {"c172p": (5000.0, 80.0), "J3Cub": (5000.0, 57.0), "DHC6": (5000.0, 119.0),
               "737": (5000.0, 232.0), "c172x": (5000.0, 92.0), "Camel": (5000.0, 66.0)}


def main(argv: list[str]) -> int:
    import importlib

    trim_module = importlib.import_module("jsblin.trim")
    from jsblin.aircraft import resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session

    check = trim_module._check_propellers_steady
    for name in argv or ["c172p", "J3Cub", "DHC6", "737"]:
        alt_ft, vc_kt = _CONDITIONS[name]
        config, root = resolve_config(name, None)
        s = Session(config, root, explicit_condition(config.name, altitude_ft=alt_ft, vc_kt=vc_kt, mach=None,
                                                      gamma_deg=None), config.default_fcs)
        with_ms = median_ms(lambda: trim_module.trim(s, strict=True), 7)
        trim_module._check_propellers_steady = lambda session: None
        try:
            without_ms = median_ms(lambda: trim_module.trim(s, strict=True), 7)
        finally:
            trim_module._check_propellers_steady = check
        tp = trim_module.trim(s, strict=True)
        fresh = Session(config, root, s.condition, config.default_fcs)  # its propellers' files not yet read
        fresh.xdot(tp.x, tp.u)
        first_ms = median_ms(lambda: check(fresh), 1)
        again_ms = median_ms(lambda: check(fresh), 51)
        print(f"{name:8s} trim {with_ms:8.2f} ms with the check, {without_ms:8.2f} ms without; "
              f"the check {first_ms:.3f} ms in a new session (reading the files), {again_ms:.4f} ms after")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
