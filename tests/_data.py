"""Where the test suite's data live: the one place that knows the paths.

``tests/data/reference/`` holds the seed documents' tables as transcribed (see its
README), ``tests/data/seeds/`` the two documents themselves as text (NASA TM-78710 and
AEDC-TR-75, both US Government works), ``tests/data/jsbsim/`` small JSBSim aircraft of the
project's own that each carry one feature of real models (see its README). The
``reference_dir`` fixture in ``conftest.py`` hands out the first; modules that need the
tables at import time (for ``parametrize``) import from here.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent / "data"
REFERENCE_DIR = DATA_DIR / "reference"
SEED_DIR = DATA_DIR / "seeds"
TM_78710 = SEED_DIR / "001_83605857e201491f.txt"
AEDC_TR_75 = SEED_DIR / "000_61d35095e472d55d.txt"
JSBSIM_AIRCRAFT_DIR = DATA_DIR / "jsbsim" / "aircraft"


@lru_cache(maxsize=None)
def _json_text(name: str) -> str:
    return (REFERENCE_DIR / name).read_text(encoding="utf-8")


def reference_json(name: str) -> dict:
    """A fresh copy of the transcribed JSON table ``name`` (callers may change it)."""
    return json.loads(_json_text(name))
