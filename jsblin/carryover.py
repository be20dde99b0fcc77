"""How many zero-dt passes ``f(x, u)`` needs: what a JSBSim model carries from one pass to the next.

``FGFDMExec::RunIC`` runs every model twice (``Initialize`` runs them once, then ``Run``
again) in a fixed order: Propagate, Atmosphere, the FCS and systems (channel by channel,
component by component), MassBalance, Auxiliary, Propulsion, Aerodynamics (its functions
in document order, then the axes), Aircraft, Accelerations. A model that reads a quantity
computed later in that order gets the value of the *previous* pass (source: FGFDMExec.cpp
``LoadInputs``, FGAuxiliary.cpp ``Run``, FGAerodynamics.cpp ``Run``):

- ``aero/alphadot-*``, ``aero/betadot-*``, the pilot-station accelerations
  (``accelerations/n-pilot-*``, ``a-pilot-*``, ``Nx/Ny/Nz``): FGAuxiliary computes them
  from FGAccelerations' output of the previous pass;
- ``forces/load-factor`` (FGAuxiliary) and ``aero/cl-squared`` (computed at the start of
  FGAerodynamics::Run) from the previous pass's lift;
- everything the FCS reads from Auxiliary, Propulsion, Aerodynamics, Aircraft or
  Accelerations (``aero/qbar-psf``, ``velocities/mach``, thrust, ``forces/*``, ...), and
  FCS components that read the output of a later component.

Each such read is a *lag*: the accelerations of pass k depend on the quantities of pass
k - 1. If no path from the state to the accelerations crosses more than one lag (the
737: ``Cmadot`` reads alpha-dot in the pitch axis only, ``CDi`` reads ``aero/cl-squared``,
and neither alpha-dot nor the lift depends on anything lagged), the two passes of one
``run_ic()`` are exact whatever ran before. If a path crosses more, or a lag closes a
loop (CL with an alpha-dot term: alpha-dot from w-dot, w-dot from CL; a g-command FCS
reading ``n-pilot-z-norm``), ``f`` is the fixed point of the passes, E xdot = A x + B u
in the implicit form, and :class:`jsblin.session.Session` repeats them until xdot stops
moving.

This module reads the model's XML files (the aircraft file and the system, engine and
thruster files it names) and builds that graph; it never imports jsbsim. It errs one way
only: a file it cannot read, or a property it cannot place, makes it ask for the
fixed-point iteration, which is always right and costs only passes.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

__all__ = ["PassPlan", "component_property", "is_fcs_property", "plan_passes"]

# Positions in JSBSim's pass (FGFDMExec's model order); FCS components and aero functions
# get fractional positions in document order within their model.
_POS_FCS, _POS_AUX, _POS_PROP, _POS_AERO, _POS_AXES, _POS_FORCES, _POS_ACC = 2.0, 3.0, 4.0, 5.0, 5.9, 6.0, 7.0
_PROPERTY = re.compile(r"(?<![\w/.\-])([A-Za-z_][\w\-.]*(?:\[\d+\])?(?:/[\w\-.]+(?:\[\d+\])?)+)")
_SKIP_TEXT = {"output", "description", "documentation", "tableData", "author", "license", "note",
              "filedate", "version", "copyright", "reference", "limitation"}
# Bound by FGPropagate, which runs first: fresh in every pass.
_PROPAGATE_VELOCITIES = {"u-fps", "v-fps", "w-fps", "p-rad_sec", "q-rad_sec", "r-rad_sec", "pi-rad_sec",
                         "qi-rad_sec", "ri-rad_sec", "v-north-fps", "v-east-fps", "v-down-fps", "h-dot-fps",
                         "eci-x-fps", "eci-y-fps", "eci-z-fps", "ecef-x-fps", "ecef-y-fps", "ecef-z-fps",
                         "eci-velocity-mag-fps", "ned-velocity-mag-fps"}
# FGAuxiliary quantities computed from the previous pass's accelerations: alpha-dot and
# beta-dot from the translational acceleration normal to the velocity (a force along the
# velocity, drag, changes the speed and neither angle: u w_dot - w u_dot is then 0), the
# load factors from the whole translational one, the pilot station's from the angular
# ones too (its lever arm).
_AUX_FROM_NORMAL = re.compile(r"^aero/(alpha|beta)dot-")
_AUX_FROM_FORCES = re.compile(r"^accelerations/N[xyz]$")
_AUX_FROM_ALL = re.compile(r"^accelerations/(n-pilot-|a-pilot-)")
_ACC_TRANSLATIONAL = re.compile(r"^accelerations/[uvw]i?dot-")
_ACC_ANGULAR = re.compile(r"^accelerations/[pqr]i?dot-")
_MOMENT_AXES = ("ROLL", "PITCH", "YAW")
# Engine properties that are commands (inputs written by the FCS or the user), not outputs.
_ENGINE_COMMANDS = re.compile(r"(cmd|set-running|starter|cutoff|magneto|mixture|throttle|reverser|"
                              r"feather|condition|ignit|augmentation|injection|tank.*select|priority)", re.I)


@dataclass(frozen=True)
class PassPlan:
    """How ``f(x, u)`` must be evaluated for a model.

    Attributes
    ----------
    single_run_ic : bool
        True: the two passes of one ``run_ic()`` are exact, whatever was evaluated before.
    lags : int or None
        Most lags on a path from the state to the accelerations; None when a lag closes a
        loop (the passes converge to a fixed point, or not at all).
    reads : tuple of str
        The carried-over reads that decided it, as ``"where reads property"``.
    reason : str
        One line saying why.
    """

    single_run_ic: bool
    lags: int | None
    reads: tuple[str, ...]
    reason: str


@dataclass
class _Node:
    name: str
    pos: float
    reads: set
    lagged_inputs: tuple[str, ...] = ()  # nodes read from the previous pass by construction


def _mk(name: str) -> str:
    """FGPropertyManager::mkPropertyName(name, lowercase=true): spaces to dashes, lowercase."""
    return re.sub(r"\s+", "-", name.strip()).lower()


def is_fcs_property(name: str) -> bool:
    """Whether ``name`` lies in FGFCS's own tree (``fcs/...``), where FCS components without a
    ``/`` in their name put their output (and ``--with fcs`` names its states)."""
    return str(name).startswith("fcs/")


def component_property(name: str) -> str:
    """The property holding an FCS component's output, from its ``name`` attribute (FGFCSComponent:
    a name with a ``/`` is the property itself, any other lives under ``fcs/``, spaces to dashes,
    lowercase)."""
    return name if "/" in name else "fcs/" + _mk(name)


def _tokens(elem: ET.Element, skip=_SKIP_TEXT) -> set:
    out: set = set()
    stack = [elem]
    while stack:
        e = stack.pop()
        if e.tag in skip:
            continue
        for text in (e.text, *(v for k, v in e.attrib.items() if k in ("value", "property"))):
            if text and "/" in text:
                out.update(m.group(1).lstrip("-") for m in _PROPERTY.finditer(text))
        stack.extend(list(e))
    return out


def _find(name: str, dirs: list[Path]) -> Path | None:
    names = [name] if name.endswith(".xml") else [name + ".xml", name]
    for d in dirs:
        for n in names:
            if (d / n).is_file():
                return d / n
    return None


class _Graph:
    def __init__(self):
        self.nodes: dict[str, _Node] = {}
        self.producers: dict[str, list[str]] = {}
        self.unreadable: list[str] = []
        self.axes: tuple = ()
        self.force_axes: tuple = ()

    def add(self, name: str, pos: float, reads: set, produces=(), lagged=()) -> None:
        self.nodes[name] = _Node(name, pos, set(reads), tuple(lagged))
        for p in produces:
            self.producers.setdefault(p, []).append(name)


def _load(path: Path, graph: _Graph) -> ET.Element | None:
    try:
        return ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        graph.unreadable.append(f"{path.name}: {exc}")
        return None


def _fcs_section(elem: ET.Element, graph: _Graph, counter: list) -> None:
    """Channels and components of a <system>, <autopilot> or <flight_control> element."""
    for child in elem:
        if child.tag == "function" and child.get("name"):
            counter[0] += 1
            graph.add(f"fcs#{counter[0]}", _POS_FCS + 1e-6 * counter[0], _tokens(child), [child.get("name")])
        if child.tag != "channel":
            continue
        for comp in child:
            if comp.tag in ("description", "documentation"):
                continue
            counter[0] += 1
            produces = [o.text.strip() for o in comp.findall("output") if o.text]
            name = comp.get("name")
            if name:
                produces.append(component_property(name))
            lagged = ("ACC_F", "ACC_M") if comp.tag == "accelerometer" else ()
            graph.add(f"fcs#{counter[0]}:{name or comp.tag}", _POS_FCS + 1e-6 * counter[0], _tokens(comp),
                      produces, lagged)


def _build(xml_path: Path, root: Path) -> _Graph:
    g = _Graph()
    top = _load(xml_path, g)
    if top is None:
        return g
    adir = xml_path.parent
    sys_dirs = [adir, adir / "Systems", root / "systems"]
    eng_dirs = [adir / "Engines", root / "engine", adir]
    counter = [0]
    axes: list[str] = []
    engine_reads: set = set()
    for section in top:
        tag = section.tag
        if tag in ("system", "autopilot", "flight_control"):
            body = section
            if section.get("file"):
                path = _find(section.get("file"), sys_dirs)
                body = _load(path, g) if path else None
                if path is None:
                    g.unreadable.append(f"system file {section.get('file')!r} not found")
            if body is not None:
                _fcs_section(body, g, counter)
        elif tag == "propulsion":
            engine_reads |= _tokens(section)
            for item in section.iter():
                if item.tag in ("engine", "thruster") and item.get("file"):
                    path = _find(item.get("file"), eng_dirs)
                    body = _load(path, g) if path else None
                    if path is None:
                        g.unreadable.append(f"{item.tag} file {item.get('file')!r} not found")
                    elif body is not None:
                        engine_reads |= _tokens(body)
        elif tag == "aerodynamics":
            body = section
            if section.get("file"):
                path = _find(section.get("file"), [adir])
                body = _load(path, g) if path else None
            if body is None:
                g.unreadable.append("aerodynamics file not found")
                continue
            k = 0
            for child in body:
                if child.tag == "function" and child.get("name"):
                    k += 1
                    g.add(f"aero#{k}", _POS_AERO + 1e-4 * k, _tokens(child), [child.get("name")])
                elif child.tag == "axis":
                    for fn in child.iter("function"):
                        if fn.get("name"):
                            k += 1
                            g.add(f"aero#{k}", _POS_AERO + 1e-4 * k, _tokens(fn), [fn.get("name")])
                    axis = f"axis:{(child.get('name') or '?').upper()}"
                    g.add(axis, _POS_AXES, _tokens(child))
                    axes.append(axis)
        elif tag == "external_reactions":
            g.add("external", _POS_AXES, _tokens(section))
            axes.append("external")
    g.add("PROP", _POS_PROP, engine_reads)
    # Fixed producers of JSBSim's own properties.
    force_axes = tuple(a for a in axes if a.split(":")[-1] not in _MOMENT_AXES)
    g.add("AUX", _POS_AUX, set())
    g.add("AUX<-ACC_N", _POS_AUX, set(), lagged=("ACC_N",))
    g.add("AUX<-ACC_F", _POS_AUX, set(), lagged=("ACC_F",))
    g.add("AUX<-ACC", _POS_AUX, set(), lagged=("ACC_F", "ACC_M"))
    # Both come from the lift of the previous pass (FGAerodynamics' vFw): the LIFT axis, or
    # every force axis of a model written in body axes.
    lift = ("axis:LIFT",) if "axis:LIFT" in axes else force_axes
    g.add("LOADFACTOR", _POS_AUX, set(), lagged=lift)
    g.add("CLSQ", _POS_AERO, set(), lagged=lift)
    # Same-pass inputs of the sums (set in _inputs): translational accelerations from the
    # forces, angular ones from the moments and the forces' arms.
    g.add("FORCES", _POS_FORCES, set())
    g.add("ACC_N", _POS_ACC, set())
    g.add("ACC_F", _POS_ACC, set())
    g.add("ACC_M", _POS_ACC, set())
    g.axes, g.force_axes = axes, force_axes
    return g


def _producer(g: _Graph, prop: str) -> list[str]:
    """The nodes that compute ``prop``; [] for a constant or an input."""
    if prop in g.producers:
        return g.producers[prop]
    head, _, tail = prop.partition("/")
    if _AUX_FROM_NORMAL.match(prop):
        return ["AUX<-ACC_N"]
    if _AUX_FROM_FORCES.match(prop):
        return ["AUX<-ACC_F"]
    if _AUX_FROM_ALL.match(prop):
        return ["AUX<-ACC"]
    if _ACC_TRANSLATIONAL.match(prop):
        return ["ACC_F"]
    if _ACC_ANGULAR.match(prop):
        return ["ACC_M"]
    if head == "accelerations":
        return ["ACC_F", "ACC_M"]
    if prop == "forces/load-factor":
        return ["LOADFACTOR"]
    if prop == "aero/cl-squared":
        return ["CLSQ"]
    if head in ("forces", "moments"):
        return ["FORCES"]
    if head == "aero" or (head == "velocities" and tail not in _PROPAGATE_VELOCITIES) or head == "flight-path":
        return ["AUX"]
    if head == "propulsion" and not _ENGINE_COMMANDS.search(tail):
        return ["PROP"]
    return []


def _inputs(g: _Graph, node: _Node) -> list[tuple[str, int, str]]:
    """``(input node, lag 0/1, property)`` for every input of ``node``."""
    out = []
    if node.name == "ACC_F":
        return [(a, 0, a) for a in g.force_axes] + [("PROP", 0, "thrust")]
    if node.name == "ACC_N":
        return [(a, 0, a) for a in g.force_axes if a != "axis:DRAG"] + [("PROP", 0, "thrust")]
    if node.name in ("ACC_M", "FORCES"):
        return [(a, 0, a) for a in g.axes] + [("PROP", 0, "thrust")]
    for lagged in node.lagged_inputs:
        out.append((lagged, 1, lagged))
    for prop in node.reads:
        for src in _producer(g, prop):
            if src == node.name and not src.startswith(("fcs#", "aero#")):
                continue  # a lumped model (the engines) reading its own state: not a pass lag
            lag = 1 if (src == node.name or g.nodes[src].pos >= node.pos) else 0
            out.append((src, lag, prop))
    return out


def _loop_reads(edges: dict) -> list[str]:
    """``"reader reads property"`` for the property reads that lie on a loop (every loop
    crosses a lag: within a pass, models only read what ran before them)."""
    succ: dict = {}
    for name, ins in edges.items():
        for src, _, _ in ins:
            succ.setdefault(src, set()).add(name)

    def reaches(a: str, b: str) -> bool:
        seen, stack = {a}, [a]
        while stack:
            n = stack.pop()
            if n == b:
                return True
            for m in succ.get(n, ()):
                if m not in seen:
                    seen.add(m)
                    stack.append(m)
        return False

    # A read of a quantity carried over (a lag, or one JSBSim computes from the previous
    # pass: alpha-dot, the load factors, cl-squared) names the loop best: those first.
    carried = ("AUX<-", "CLSQ", "LOADFACTOR", "ACC_", "FORCES")
    out = {(0 if lag or src.startswith(carried) else 1, f"{name.split(':')[-1]} reads {prop}")
           for name, ins in edges.items() for src, lag, prop in ins
           if "/" in prop and not prop.startswith("axis:") and reaches(name, src)}
    return [text for _, text in sorted(out)][:8]


def plan_passes(xml_path: Path, root: Path) -> PassPlan:
    """Read a model's files and say whether one ``run_ic()`` evaluates ``f(x, u)`` exactly.

    Parameters
    ----------
    xml_path : pathlib.Path
        The aircraft file (``aircraft/NAME/NAME.xml``).
    root : pathlib.Path
        The JSBSim root (for ``systems/`` and ``engine/``).

    Returns
    -------
    PassPlan
    """
    g = _build(Path(xml_path), Path(root))
    if g.unreadable:
        return PassPlan(False, None, (), f"fixed point: could not read {g.unreadable[0]}")
    edges = {name: _inputs(g, node) for name, node in g.nodes.items()}
    # Longest path in lags (Bellman-Ford on a small graph); still growing past the bound
    # means a lag closes a loop.
    depth = {name: 0 for name in g.nodes}
    cap = len(g.nodes) + 1  # no simple path has more lags than nodes
    for _ in range(cap + 1):
        changed = False
        for name, ins in edges.items():
            best = min(max((depth[src] + lag for src, lag, _ in ins), default=0), cap)
            if best > depth[name]:
                depth[name] = best
                changed = True
        if not changed:
            break
    lags = max(depth["ACC_F"], depth["ACC_M"])
    loop = changed or lags >= cap
    # The carried-over reads on the deepest paths, for the report.
    reads = sorted({f"{name.split(':')[-1]} reads {prop}" for name, ins in edges.items() for src, lag, prop in ins
                    if lag and depth[src] + lag == depth[name] and depth[name] >= 1
                    and not prop.startswith(("axis:", "ACC_", "external"))})[:8]
    if loop:
        reads = _loop_reads(edges)
        return PassPlan(False, None, tuple(reads), "fixed point: a quantity of the previous pass closes a loop "
                        f"({'; '.join(reads[:3])})")
    if lags <= 1:
        why = f"one lag at most ({'; '.join(reads[:3])})" if reads else "nothing read from the previous pass"
        return PassPlan(True, lags, tuple(reads), f"one run_ic (2 passes) is exact: {why}")
    return PassPlan(False, lags, tuple(reads), f"fixed point: {lags} lags in series ({'; '.join(reads[:3])})")
