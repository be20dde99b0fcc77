"""Import rules of the package, read from its source (issue 11 item 2: one door to JSBSim).

Every module under jsblin/ is parsed with ``ast``; nothing is imported, so a rule broken
inside a function that no test calls is found as well.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import jsblin

PACKAGE = Path(jsblin.__file__).resolve().parent
DOOR = "session.py"

# Modules that may name JSBSim properties besides the door, and why:
PROPERTY_NAMES_ALLOWED = {
    # the aircraft descriptions: the generic model's standard controls, and the runtime
    # copy's XML patches, are written in JSBSim's own names
    "aircraft.py",
    # which properties a model's files read from the previous zero-dt pass: the analysis
    # of the model's XML is in JSBSim's own names (it never imports jsbsim)
    "carryover.py",
    # the engines' own states (--with engines): which engine model JSBSim built and the
    # properties of its state and of what places it, read and written through the session
    # (it never imports jsbsim)
    "engine_states.py",
    # the bare airframe of any model: which deflections its aerodynamics reads, and the
    # FGFCS-tied ones it prefers, are JSBSim's own names (it reads and patches model files)
    "bare_airframe.py",
    # the properties only FlightGear provides, which a model may read: the table of their
    # names and values is in the model's own names (it reads model files, never jsbsim)
    "flightgear.py",
}
# The prefixes of JSBSim's property tree that jsblin's code has used.
_PROPERTY = re.compile(r"(ic|aero|fcs|velocities|accelerations|propulsion|inertia|metrics|forces|moments"
                       r"|attitude|simulation|position|atmosphere|gear|systems|flight-path)/\S*")


def _modules() -> list[tuple[str, ast.Module]]:
    mods = sorted(PACKAGE.rglob("*.py"))
    assert len(mods) > 20, f"found only {len(mods)} modules under {PACKAGE}"
    return [(p.relative_to(PACKAGE).as_posix(), ast.parse(p.read_text(encoding="utf-8"), str(p))) for p in mods]


def _imported_modules(tree: ast.Module) -> list[tuple[int, str]]:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module))
    return found


def _docstrings(tree: ast.Module) -> set[int]:
    ids = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            first = node.body[0] if node.body else None
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                ids.add(id(first.value))
    return ids


def test_only_the_session_imports_jsbsim():
    """No module of jsblin/ but session.py imports jsbsim or a submodule of it (import or
    from-import, at any depth, inside functions too): exact, no exceptions."""
    offenders = [f"{name}:{line} imports {mod}"
                 for name, tree in _modules() if name != DOOR
                 for line, mod in _imported_modules(tree) if mod == "jsbsim" or mod.startswith("jsbsim.")]
    assert offenders == []


def test_the_check_above_sees_a_nested_import():
    """Control for the test above: an import of jsbsim inside a function inside a class, and a
    from-import of a submodule, are both found."""
    tree = ast.parse("class A:\n    def f(self):\n        import jsbsim as j\n"
                     "def g():\n    from jsbsim._jsbsim import FGFDMExec\n")
    assert sorted(m for _, m in _imported_modules(tree)) == ["jsbsim", "jsbsim._jsbsim"]


def test_nothing_reaches_into_the_session():
    """No module of jsblin/ imports a private name (``_quiet_fds``, ``_IC_STATE``, ``_SI``, ...) from
    jsblin.session: what others need from JSBSim is a public, documented Session method. Exact."""
    offenders = [f"{name}:{node.lineno} imports {alias.name}"
                 for name, tree in _modules() if name != DOOR
                 for node in ast.walk(tree)
                 if isinstance(node, ast.ImportFrom) and node.module == "jsblin.session"
                 for alias in node.names if alias.name.startswith("_")]
    assert offenders == []


def test_property_names_stay_behind_the_session():
    """No string literal that is a JSBSim property name (``ic/...``, ``aero/...``, ``fcs/...``, the
    leading part of an f-string included) appears outside session.py and the modules listed in
    PROPERTY_NAMES_ALLOWED; docstrings and prose that mention a property are not names."""
    offenders = []
    for name, tree in _modules():
        if name == DOOR or name in PROPERTY_NAMES_ALLOWED:
            continue
        docs = _docstrings(tree)
        for node in ast.walk(tree):
            if (isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs
                    and _PROPERTY.fullmatch(node.value)):
                offenders.append(f"{name}:{node.lineno} {node.value!r}")
    assert offenders == []


def test_the_property_check_sees_plain_and_formatted_names():
    """Control for the test above: the forms trim.py used before issue 11 (a plain name, a name in
    a tuple, an f-string with an index) are found; a sentence naming a property is not."""
    tree = ast.parse('a = "aero/alpha-rad"\nb = ("ic/phi-rad", "x")\nc = f"propulsion/engine[{i}]/set-running"\n'
                     'd = "altitude, ft (JSBSim\'s ic/h-sl-ft)"\n')
    hits = [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
            and _PROPERTY.fullmatch(n.value)]
    assert hits == ["aero/alpha-rad", "ic/phi-rad", "propulsion/engine["]


def test_loading_the_aircraft_module_does_not_load_jsbsim():
    """``import jsblin.aircraft, jsblin.session, jsblin.trim`` in a fresh interpreter leaves jsbsim
    unloaded: only building a Session (or asking for the wheel's root) loads it."""
    code = ("import sys, jsblin.aircraft, jsblin.session, jsblin.trim; "
            "print('jsbsim' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
