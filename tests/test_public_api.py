"""The package's public surface: every name in ``jsblin.__all__`` resolves, and importing
jsblin loads none of the heavy libraries (DESIGN.md: the trim-and-linearize path must not
pay for python-control or matplotlib)."""

import subprocess
import sys

import jsblin


def test_every_public_name_resolves():
    """Each name of __all__ is an attribute of the package (the lazy table has no typo)."""
    missing = [n for n in jsblin.__all__ if not hasattr(jsblin, n)]
    assert missing == []


def test_import_is_light():
    """A fresh ``import jsblin`` imports neither jsbsim, control, matplotlib nor scipy."""
    code = ("import sys, jsblin; heavy = [m for m in ('jsbsim', 'control', 'matplotlib', 'scipy') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == ""
