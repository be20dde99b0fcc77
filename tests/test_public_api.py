"""The package's public surface: ``jsblin.__all__`` is what the package docstring lists,
every name resolves, and importing jsblin loads none of the heavy libraries (docs/DESIGN.md:
the trim-and-linearize path must not pay for python-control or matplotlib)."""

import re
import subprocess
import sys

import jsblin


def test_every_public_name_resolves():
    """Every name of __all__ is an attribute of the package: the lazy table has no typo (exact, none
    missing)."""
    missing = [n for n in jsblin.__all__ if not hasattr(jsblin, n)]
    assert missing == []


def test_public_names_are_the_documented_ones():
    """__all__ holds exactly the :func:/:class: names the package docstring documents (issue 11 item 4),
    set equality."""
    documented = set(re.findall(r":(?:func|class):`(\w+)`", jsblin.__doc__))
    assert set(jsblin.__all__) - {"__version__"} == documented


def test_import_is_light():
    """A fresh ``import jsblin`` imports neither jsbsim, control, matplotlib nor scipy (exact: none)."""
    code = ("import sys, jsblin; heavy = [m for m in ('jsbsim', 'control', 'matplotlib', 'scipy') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == ""
