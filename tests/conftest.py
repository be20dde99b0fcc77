"""Fixtures shared by the test suite.

- Every test run gets its own runtime-copy cache: ``JSBLIN_CACHE`` points at a
  session-scoped temporary directory (subprocesses inherit it), so no test reads or
  writes ``~/.cache/jsblin``.
- ``trimmed(...)`` loads and trims an aircraft once per test session and hands the same
  ``(session, trim_point)`` to every test that asks for the same flags. Tests may call
  ``session.xdot`` / ``evaluate`` on it (evaluations do not depend on each other) but
  must not change its configuration or run ``simulate`` (that burns fuel): use
  ``fresh_trimmed`` for those.
- ``test_root`` is a JSBSim root holding the project's own test aircraft
  (``tests/data/jsbsim/aircraft/*``) beside the wheel's engines and systems: use it as
  ``--root`` / ``resolve_config(name, test_root)``.
- ``run_cli(argv) -> (status, stdout, stderr)`` runs ``jsblin.cli.main`` in this process
  (an argparse exit becomes its status) and returns what that call wrote to file
  descriptors 1 and 2 (so JSBSim's own output counts too).
- ``plain_fdm(runtime)`` is a bare ``jsbsim.FGFDMExec`` on a runtime copy, for checks
  against JSBSim's own tools.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from _data import JSBSIM_AIRCRAFT_DIR, REFERENCE_DIR



@pytest.fixture(scope="session", autouse=True)
def jsblin_cache(tmp_path_factory):
    """A private runtime-copy cache for the whole test session (``$JSBLIN_CACHE``)."""
    path = tmp_path_factory.mktemp("jsblin-cache")
    old = os.environ.get("JSBLIN_CACHE")
    os.environ["JSBLIN_CACHE"] = str(path)
    yield path
    if old is None:
        os.environ.pop("JSBLIN_CACHE", None)
    else:
        os.environ["JSBLIN_CACHE"] = old


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """``tests/data/reference`` (the transcribed seed tables)."""
    return REFERENCE_DIR


def _load_and_trim(aircraft: str, *, condition: str | None = None, cg: str | None = None,
                   hold: str = "mach", fcs: str | None = None, altitude_ft: float | None = None,
                   mach: float | None = None, vc_kt: float | None = None,
                   gamma_deg: float | None = None, strict: bool = False):
    from jsblin.aircraft import named_condition, resolve_config
    from jsblin.conditions import explicit_condition
    from jsblin.session import Session
    from jsblin.trim import trim

    config, root = resolve_config(aircraft)
    if condition is not None:
        cond = named_condition(config, condition, cg=cg, hold=hold)
    else:
        cond = explicit_condition(config.name, altitude_ft=altitude_ft, mach=mach, vc_kt=vc_kt,
                                  gamma_deg=gamma_deg)
    session = Session(config, root, cond, fcs or config.default_fcs)
    return session, trim(session, strict=strict)


@pytest.fixture(scope="session")
def trimmed(jsblin_cache):
    """``trimmed(aircraft, **flags) -> (session, trim_point)``, loaded once per flag set.

    Flags: ``condition``, ``cg``, ``hold``, ``fcs``, ``altitude_ft``, ``mach``, ``vc_kt``,
    ``gamma_deg`` (as the CLI's CONDITION-FLAGS). Shared: do not reconfigure it.
    """
    cache: dict = {}

    def get(aircraft: str = "737", **flags):
        key = (aircraft, tuple(sorted(flags.items())))
        if key not in cache:
            cache[key] = _load_and_trim(aircraft, **flags)
        return cache[key]

    return get


@pytest.fixture
def fresh_trimmed(jsblin_cache):
    """Like ``trimmed`` but a new session each call (for tests that change it)."""
    return lambda aircraft="737", **flags: _load_and_trim(aircraft, **flags)


@pytest.fixture
def run_cli(capfd):
    """``run_cli(argv) -> (status, out, err)``: ``jsblin.cli.main(argv)`` with its output captured.

    Any exception other than SystemExit escapes, so a traceback fails the test.
    """
    from jsblin.cli import main

    def run(argv):
        capfd.readouterr()  # only this call's output
        try:
            status = main([str(a) for a in argv])
        except SystemExit as exc:
            status = exc.code
        out, err = capfd.readouterr()
        return status, out, err

    return run


@pytest.fixture(scope="session")
def plain_fdm(jsblin_cache):
    """``plain_fdm(runtime) -> jsbsim.FGFDMExec`` with the runtime copy's model loaded."""
    import jsbsim

    def make(runtime):
        fdm = jsbsim.FGFDMExec(str(runtime.root))
        fdm.set_debug_level(0)
        assert fdm.load_model(runtime.model), f"JSBSim could not load {runtime.model} from {runtime.root}"
        return fdm

    return make


@pytest.fixture(scope="session")
def test_root(tmp_path_factory) -> Path:
    """A JSBSim root with the test aircraft of ``tests/data/jsbsim/aircraft`` (copied) and the
    wheel's ``engine/`` and ``systems/`` folders (linked), for ``--root``."""
    import shutil

    import jsbsim

    wheel = Path(jsbsim.get_default_root_dir())
    root = tmp_path_factory.mktemp("jsbsim-root")
    (root / "aircraft").mkdir()
    for folder in sorted(JSBSIM_AIRCRAFT_DIR.iterdir()) if JSBSIM_AIRCRAFT_DIR.is_dir() else ():
        if folder.is_dir():
            shutil.copytree(folder, root / "aircraft" / folder.name)
    for sub in ("engine", "systems"):
        (root / sub).symlink_to(wheel / sub)
    return root
