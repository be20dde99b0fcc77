"""Eigen-analysis of a linear model: the roots of ``A``, their figures and a name per mode.

Every root of ``A`` lands in exactly one :class:`Mode`. A mode is a complex pair, a
single real root, or two real roots that stand for one second-order mode (a phugoid or
a short period split into two real roots, TM-78710 Table VII note a). Names are the
exact strings of DESIGN.md: ``short_period``, ``phugoid``, ``dutch_roll``, ``roll``,
``spiral``, ``heading`` and ``roll_spiral``, and for a model with extra states
(:mod:`jsblin.extra_states`) the mode each adds: ``height`` for the altitude ``h``; a
root the rules cannot place is ``other`` (only with unusual state sets).

How names are given
-------------------
1. *Participation.* Each eigenvector is scaled so that its components compare: the
   velocities ``u, w, v`` (and airspeed ``vt``) are divided by the trim speed V, which
   makes them the angles ``u/V``, ``alpha ~ w/V`` and ``beta ~ v/V`` in rad; rates stay in
   rad/s and angles in rad; the altitude ``h`` is divided by ``V^2 / g``, which makes
   ``g h / V^2`` the same size as ``u/V`` in the phugoid's exchange of height for speed
   (or every state is divided by a given scale, e.g. the Appendix B perturbation steps).
   The energy of state i is ``|x_i / s_i|^2`` over the whole scaled eigenvector, so the
   shares do not depend on how the eigenvector is normalized. The longitudinal fraction
   is the share of ``u, w, q, theta`` (and ``h``).
2. *Axis.* Each root (a pair counts twice) goes to the longitudinal or lateral group.
   The roots are taken in order of longitudinal fraction until the longitudinal group
   holds as many roots as there are longitudinal states: weak coupling then never
   moves a mode to the wrong axis. When no such split exists, the fraction decides
   (>= 0.5 is longitudinal).
3. *Extra states.* An extra state adds one root to its axis: of that axis' real roots,
   the one whose eigenvector holds the largest share of the state (of the axis' energy)
   is its mode (``height`` for ``h``: the slow real root of density and thrust changing
   with height; when it couples into the phugoid its share falls and so does its
   confidence). The rules below then name the rest as in a model without it.
4. *Role within the axis*, by the kind of root and its speed:

   - longitudinal: two pairs -> the faster is the short period, the slower the
     phugoid. One pair and two real roots -> the real roots are one split mode; if
     the pair is faster than the real roots' geometric mean ``sqrt(|l1 l2|)`` the
     pair is the short period and the real roots a split phugoid, otherwise the pair
     is the phugoid and the real roots a split short period (light propeller
     aircraft). Four real roots -> the two slower are a split phugoid, the two
     faster a split short period. Without a second mode to compare with, the
     eigenvector decides: speed ``u/V`` dominant over ``alpha`` is phugoid-like.
   - lateral: the real root whose eigenvector is the most purely ``psi`` (share >
     0.5) is the heading root (the zero root of ``psi``). Of the remaining real roots
     the fastest with ``|p| >= |r|`` is the roll subsidence and the slowest the spiral.
     A lateral pair is the Dutch roll; with two lateral pairs the one with the larger
     ``|phi/beta|`` is the coupled roll-spiral oscillation; a single pair with
     ``|phi/beta| >= 5`` and no separate roll root is ``roll_spiral`` too (its real
     roots, if two, are then a split Dutch roll).

Confidence
----------
``confidence = c_axis * c_role``, in [0, 1]:

- ``c_axis = min(1, f / 0.8)``, where ``f`` is the eigenvector's energy share in the
  axis its mode was placed in (the longitudinal fraction, or one minus it). A mode
  with 80 % or more of its energy in its own axis has ``c_axis = 1``; below that it
  is flagged ``mixed`` (longitudinal fraction between 0.2 and 0.8) and a 50/50 mode
  has 0.625.
- ``c_role`` is 1 unless the eigenvector contradicts the role the rules gave it:
  ``min(1, 2 s)`` where ``s`` is the share of the role's signature against its rival
  (short period: ``alpha`` against ``u/V``; phugoid the reverse; roll: ``p`` against
  ``r``; spiral the reverse; heading: the ``psi`` share). For two lateral pairs it is
  ``min(1, log10(rho_rs / rho_dr))`` with ``rho = |phi/beta|``: an order of magnitude
  between the two is certain, equal ratios are a guess. An extra state's mode (``height``)
  has ``min(1, 2 s)`` with ``s`` its state's share of the axis' energy. ``other`` has 0.

Figures (TM-78710 Tables IV, VII, VIII)
---------------------------------------
For a complex pair ``lambda = sigma +- j omega_d``: ``omega_n = |lambda|``,
``zeta = -sigma / omega_n``, ``period = 2 pi / omega_d``, ``t_half = ln 2 / -sigma``
(sigma < 0), ``t_double = ln 2 / sigma`` (sigma > 0), ``cycles_to_half = t_half /
period``; no time constant (Table IV prints it for real roots only).
For a real root: ``time_constant = -1 / lambda`` (negative for a divergent root, as in
Table VIII), ``t_half`` or ``t_double``; no damping, frequency or period.
For a split mode (two real roots l1, l2): the quadratic ``(s - l1)(s - l2)`` gives
``omega_n = sqrt(l1 l2)`` and ``zeta = -(l1 + l2) / (2 omega_n)`` (|zeta| >= 1) when
``l1 l2 > 0``; ``t_half`` is the slowest convergent root's, ``t_double`` the fastest
divergent root's; no period, damped frequency or time constant.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field, fields, replace
from typing import Any, Iterator, Mapping, Sequence

import numpy as np

from jsblin.errors import UnknownNameError, UsageError
from jsblin.engine_states import engine_of_state, is_engine_state, mode_of_state
from jsblin.extra_states import EXTRA_STATES, is_fcs_state
from jsblin.units import G0_M_S2

__all__ = [
    "MODE_NAMES",
    "Mode",
    "ModeFigures",
    "ModeTable",
    "analyze_modes",
    "modes",
    "mode_figures",
    "canonical_state",
    "format_mode_table",
    "mode_table_rows",
    "mode_table_csv",
    "trim_speed_from_x0",
]

#: Mode names in the order tables list them: the nine-state modes, the extra states' (``height``), ``other``.
MODE_NAMES = (("short_period", "phugoid", "dutch_roll", "roll_spiral", "roll", "spiral", "heading")
              + tuple(e.mode for e in EXTRA_STATES.values()) + ("other",))

_LN2 = math.log(2.0)

# canonical state -> (axis, physical role). Roles that share a letter (u and vt are
# both "speed") may not appear twice in one model.
_STATES = {
    "u": ("lon", "speed"),
    "vt": ("lon", "speed"),
    "w": ("lon", "alpha"),
    "alpha": ("lon", "alpha"),
    "q": ("lon", "q"),
    "theta": ("lon", "theta"),
    "v": ("lat", "beta"),
    "beta": ("lat", "beta"),
    "p": ("lat", "p"),
    "r": ("lat", "r"),
    "phi": ("lat", "phi"),
    "psi": ("lat", "psi"),
    # stability axes (jsblin.linear.to_axes(model, "stability"))
    "u_s": ("lon", "speed"),
    "w_s": ("lon", "alpha"),
    "p_s": ("lat", "p"),
    "r_s": ("lat", "r"),
}
# Extra states (jsblin.extra_states): their role is the name of the mode they add.
_EXTRA = {e.name: e for e in EXTRA_STATES.values() if not e.per_engine}
_STATES.update({e.name: (e.axis, e.mode) for e in _EXTRA.values()})


class _StateTable(dict):
    """``_STATES`` that also knows the engine states (``engine<i>_n2``, :mod:`jsblin.engine_states`),
    whose names depend on the aircraft: each joins the longitudinal axis with a role of its own."""

    def __missing__(self, key):
        if is_engine_state(key):
            return ("lon", mode_of_state(key))
        if is_fcs_state(key):  # --with fcs: an axis of their own, named apart (_take_fcs)
            return ("fcs", key)
        raise KeyError(key)

    def __contains__(self, key):
        return dict.__contains__(self, key) or is_engine_state(key) or is_fcs_state(key)


_STATES = _StateTable(_STATES)
_VELOCITIES = frozenset({"u", "w", "v", "vt", "u_s", "w_s"})
_ENERGY_HEIGHTS = frozenset(e.name for e in _EXTRA.values() if e.scale == "energy_height")
_ALIASES = {"ub": "u", "wb": "w", "qb": "q", "vb": "v", "pb": "p", "rb": "r", "v_t": "vt", "vtrue": "vt"}

_MIXED_BELOW = 0.8  # own-axis energy share under which a mode is "mixed"
_ROLL_SPIRAL_PHI_BETA = 5.0  # |phi/beta| from which a lone lateral pair is roll-spiral


def canonical_state(name: str) -> str:
    """The canonical name of a state (``"UB"`` -> ``"u"``), or raise UnknownNameError.

    Recognized: ``u w q theta v p r phi psi`` (TM-78710 Table II, also as ``UB WB QB VB
    PB RB``), ``vt alpha beta`` (wind-axis forms), ``u_s w_s p_s r_s`` (stability axes),
    the extra states (``h``); case-insensitive.
    """
    key = str(name).strip().lower()
    key = _ALIASES.get(key, key)
    if key not in _STATES:
        allowed = ", ".join(_STATES)
        raise UnknownNameError(f"state {name!r} is not one jsblin can name modes from; allowed: {allowed}")
    return key


@dataclass(frozen=True)
class ModeFigures:
    """The figures of TM-78710 Tables IV, VII and VIII for one mode; None where n/a.

    Attributes
    ----------
    damping_ratio : float or None
        zeta (pairs; split modes when both roots have one sign).
    natural_frequency_rad_s : float or None
        Undamped natural frequency omega_n, rad/s.
    damped_frequency_rad_s : float or None
        |Im lambda|, rad/s (pairs only).
    period_s : float or None
        2 pi / omega_d, s (pairs only).
    t_half_s, t_double_s : float or None
        Time to half / double amplitude, s.
    time_constant_s : float or None
        -1 / lambda, s (single real roots only; negative when divergent).
    cycles_to_half : float or None
        t_half / period.
    """

    damping_ratio: float | None
    natural_frequency_rad_s: float | None
    damped_frequency_rad_s: float | None
    period_s: float | None
    t_half_s: float | None
    t_double_s: float | None
    time_constant_s: float | None
    cycles_to_half: float | None


def mode_figures(eigenvalues: Sequence[complex]) -> ModeFigures:
    """Figures of a mode from its roots (see the module docstring for the rules).

    Parameters
    ----------
    eigenvalues : sequence of complex
        One real root, a complex pair (either or both members), or two real roots of a
        split mode; 1/s.

    Returns
    -------
    ModeFigures
    """
    lams = [complex(x) for x in eigenvalues]
    if not lams or len(lams) > 2:
        raise UsageError(f"a mode has 1 or 2 eigenvalues, got {len(lams)}")
    if any(not (math.isfinite(x.real) and math.isfinite(x.imag)) for x in lams):
        raise UsageError(f"eigenvalues must be finite, got {lams}")
    upper = [x for x in lams if x.imag != 0.0]
    if upper:
        lam = max(upper, key=lambda x: x.imag)
        sigma, wd = lam.real, abs(lam.imag)
        wn = abs(lam)
        period = 2.0 * math.pi / wd
        t_half = _LN2 / -sigma if sigma < 0 else None
        t_double = _LN2 / sigma if sigma > 0 else None
        return ModeFigures(
            damping_ratio=-sigma / wn,
            natural_frequency_rad_s=wn,
            damped_frequency_rad_s=wd,
            period_s=period,
            t_half_s=t_half,
            t_double_s=t_double,
            time_constant_s=None,
            cycles_to_half=None if t_half is None else t_half / period,
        )
    roots = [x.real for x in lams]
    convergent = [-_LN2 / s for s in roots if s < 0]
    divergent = [_LN2 / s for s in roots if s > 0]
    t_half = max(convergent) if convergent else None
    t_double = min(divergent) if divergent else None
    if len(roots) == 1:
        s = roots[0]
        return ModeFigures(None, None, None, None, t_half, t_double, -1.0 / s if s != 0 else None, None)
    product = roots[0] * roots[1]
    if product > 0:
        wn = math.sqrt(product)
        zeta = -(roots[0] + roots[1]) / (2.0 * wn)
    else:
        wn = zeta = None
    return ModeFigures(zeta, wn, None, None, t_half, t_double, None, None)


@dataclass(frozen=True, eq=False)
class Mode:
    """One named mode of a linear model.

    Attributes
    ----------
    name : str
        One of :data:`MODE_NAMES`.
    eigenvalues : tuple of complex
        Its roots, 1/s: a pair (upper first), one real root, or two real roots (split).
    eigenvectors : tuple of ndarray
        Right eigenvector of each root in the model's state units, scaled so that the
        largest scaled component is 1 + 0j.
    split : bool
        Two real roots of a mode that is normally oscillatory.
    mixed : bool
        Less than 80 % of the scaled energy lies in the mode's own axis.
    confidence : float
        ``c_axis * c_role`` in [0, 1] (module docstring).
    longitudinal_fraction : float
        Share of ``u, w, q, theta`` (or ``vt, alpha``) in the scaled energy.
    participation : dict of str to float
        Share of each state (names as given) in the scaled energy; sums to 1.
    damping_ratio, natural_frequency_rad_s, damped_frequency_rad_s, period_s, \
    t_half_s, t_double_s, time_constant_s, cycles_to_half : float or None
        The figures of :class:`ModeFigures`; None where a figure does not apply.
    """

    name: str
    eigenvalues: tuple[complex, ...]
    eigenvectors: tuple[np.ndarray, ...]
    split: bool
    mixed: bool
    confidence: float
    longitudinal_fraction: float
    participation: dict[str, float]
    damping_ratio: float | None
    natural_frequency_rad_s: float | None
    damped_frequency_rad_s: float | None
    period_s: float | None
    t_half_s: float | None
    t_double_s: float | None
    time_constant_s: float | None
    cycles_to_half: float | None

    @property
    def figures(self) -> ModeFigures:
        """The figures alone."""
        return ModeFigures(**{k: getattr(self, k) for k in _FIGURE_NAMES})

    @property
    def oscillatory(self) -> bool:
        """True for a complex pair."""
        return any(x.imag != 0.0 for x in self.eigenvalues)

    @property
    def stable(self) -> bool:
        """True when every root has a negative real part."""
        return all(x.real < 0 for x in self.eigenvalues)

    def to_dict(self) -> dict[str, Any]:
        """This mode as a JSON-ready object (DESIGN.md's ``modes`` entries)."""
        rec: dict[str, Any] = {
            "name": self.name,
            "eigenvalues": [[float(x.real), float(x.imag)] for x in self.eigenvalues],
        }
        for key in _FIGURE_NAMES:
            rec[key] = _json_float(getattr(self, key))
        rec.update(
            split=self.split,
            mixed=self.mixed,
            confidence=round(float(self.confidence), 4),
            longitudinal_fraction=round(float(self.longitudinal_fraction), 6),
            participation={k: round(float(v), 6) for k, v in self.participation.items()},
            eigenvectors=[[[float(c.real), float(c.imag)] for c in vec] for vec in self.eigenvectors],
        )
        return rec


_FIGURE_NAMES = tuple(f.name for f in fields(ModeFigures))


@dataclass(frozen=True, eq=False)
class ModeTable:
    """Every mode of one linear model.

    Attributes
    ----------
    modes : tuple of Mode
        In the order of :data:`MODE_NAMES`, faster first within a name.
    states : tuple of str
        State names as given.
    state_scales : tuple of float
        Divisor of each state in the participation (m/s for velocities, 1 otherwise).
    trim_speed_m_s : float or None
        V used to scale velocities, m/s (None when no velocity state needs it).
    trim_speed_source : str
        ``"given"``, ``"x0"`` (from the trim state), ``"estimated from A[w,q]"``,
        ``"estimated from A[v,r]"``, ``"state scales"`` or ``"not needed"``.
    eigenvalues : ndarray of complex
        All roots of A as numpy returned them, 1/s.
    """

    modes: tuple[Mode, ...]
    states: tuple[str, ...]
    state_scales: tuple[float, ...]
    trim_speed_m_s: float | None
    trim_speed_source: str
    eigenvalues: np.ndarray = field(repr=False)

    def __iter__(self) -> Iterator[Mode]:
        return iter(self.modes)

    def __len__(self) -> int:
        return len(self.modes)

    def get(self, name: str) -> Mode | None:
        """The first (fastest) mode called ``name``, or None."""
        for m in self.modes:
            if m.name == name:
                return m
        return None

    def names(self) -> tuple[str, ...]:
        """The mode names in table order."""
        return tuple(m.name for m in self.modes)

    def __str__(self) -> str:
        return format_mode_table(self)

    def _repr_html_(self) -> str:
        return _mode_table_html(self)

    def to_dict(self) -> dict[str, Any]:
        """The document of ``jsblin modes --json``: ``states``, ``trim_speed_m_s``,
        ``trim_speed_source`` and ``modes`` (the list ``linear_model.json`` also holds)."""
        return {"states": list(self.states), "trim_speed_m_s": self.trim_speed_m_s,
                "trim_speed_source": self.trim_speed_source, "modes": [m.to_dict() for m in self.modes]}


# --------------------------------------------------------------------------- analysis


@dataclass
class _Item:
    """A pair or a single real root, before naming."""

    lams: list[complex]
    vecs: list[np.ndarray]
    energy: np.ndarray  # scaled, normalized energy per state (sums to 1)
    f_lon: float

    @property
    def size(self) -> int:
        return len(self.lams)

    @property
    def complex(self) -> bool:
        return self.lams[0].imag != 0.0

    @property
    def magnitude(self) -> float:
        return abs(self.lams[0])


def analyze_modes(
    A: Any,
    states: Sequence[str],
    *,
    trim_speed_m_s: float | None = None,
    state_scales: Mapping[str, float] | None = None,
) -> ModeTable:
    """Eigenvalues, eigenvectors, figures and names of the modes of ``A``.

    Parameters
    ----------
    A : array_like, shape (n, n)
        State matrix, SI (TM-78710 Table II for the 9-state body-axis model).
    states : sequence of str
        Name of each state (row/column of ``A``), any subset of ``u w q theta v p r phi
        psi`` (or ``vt alpha beta``), in any order; ``UB``-style names are accepted.
    trim_speed_m_s : float, optional
        Trim speed V, m/s, dividing ``u, w, v, vt`` in the participation. Without it
        V is estimated from the kinematic terms ``|A[w,q]|`` or ``|A[v,r]|`` (both are
        about the trim ``u`` in body axes); a velocity state with neither raises.
    state_scales : mapping of str to float, optional
        Divisor per state in its own unit (e.g. Appendix B perturbation steps);
        overrides the default for the states it names.

    Returns
    -------
    ModeTable

    Raises
    ------
    UsageError
        A not square, not finite, or not matching ``states``; a scale not positive; a
        duplicate state; trim speed needed but unknown.
    UnknownNameError
        A state name jsblin does not know.
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise UsageError(f"A must be a square matrix, got shape {'x'.join(map(str, A.shape))}")
    n = A.shape[0]
    states = tuple(str(s) for s in states)
    if len(states) != n:
        raise UsageError(f"A is {n}x{n} but {len(states)} state names were given: {', '.join(states)}")
    if n == 0:
        raise UsageError("A is empty: give at least one state")
    if not np.all(np.isfinite(A)):
        raise UsageError("A has non-finite entries (nan or inf)")
    canon = tuple(canonical_state(s) for s in states)
    roles = [_STATES[c][1] for c in canon]
    for role in set(roles):
        dup = [states[i] for i, r in enumerate(roles) if r == role]
        if len(dup) > 1:
            raise UsageError(f"states {', '.join(dup)} describe the same motion ({role}); give only one")
    scales, speed, source = _scales(A, states, canon, trim_speed_m_s, state_scales)

    lam, vec = np.linalg.eig(A)
    # A real part at round-off level (the heading root of an exactly zero psi column
    # comes out as 1e-33) is zero: otherwise it prints as t_half = 1e32 s.
    tol = 1e-12 * max(1.0, float(np.linalg.norm(A, ord=np.inf)))
    lam = np.where(np.abs(lam.real) <= tol, 1j * lam.imag, lam)
    is_lon = np.array([_STATES[c][0] == "lon" for c in canon])
    items = _items(lam, vec, scales, is_lon)
    fcs_named, items = _take_fcs(items, canon)
    lon_items, lat_items = _split_axes(items, int(is_lon.sum()))
    index = {c: i for i, c in enumerate(canon)}
    named = fcs_named + _name_extra(lon_items, lat_items, index)
    named += _name_longitudinal(lon_items, index) + _name_lateral(lat_items, index)
    named = _fcs_from_other(named, canon)

    out = []
    for name, group, split, c_role, axis in named:
        lams = [x for it in group for x in it.lams]
        vecs = [v for it in group for v in it.vecs]
        energy = sum(it.energy for it in group) / len(group)
        f_lon = float(energy[is_lon].sum())
        f_fcs = float(energy[[_STATES[c][0] == "fcs" for c in canon]].sum())
        own = f_lon if axis == "lon" else f_fcs if axis == "fcs" else 1.0 - f_lon - f_fcs
        c_axis = min(1.0, own / _MIXED_BELOW)
        out.append(
            Mode(
                name=name,
                eigenvalues=tuple(lams),
                eigenvectors=tuple(vecs),
                split=split,
                mixed=own < _MIXED_BELOW,
                confidence=float(max(0.0, min(1.0, c_axis * c_role))) if name != "other" else 0.0,
                longitudinal_fraction=f_lon,
                participation={s: float(e) for s, e in zip(states, energy)},
                **vars(mode_figures(lams)),
            )
        )
    order = {nm: i for i, nm in enumerate(MODE_NAMES)}
    # Engine modes (engine_<i>_spool) sit where MODE_NAMES has the engines' place, by engine.
    # FCS modes (fcs_<element>) where the registry has the FCS's place.
    out.sort(key=lambda m: (order.get(m.name, order["fcs" if m.name.startswith("fcs_") else "engine_spool"]), m.name,
                            -max(abs(x) for x in m.eigenvalues)))
    return ModeTable(
        modes=tuple(out),
        states=states,
        state_scales=tuple(float(s) for s in scales),
        trim_speed_m_s=speed,
        trim_speed_source=source,
        eigenvalues=lam,
    )


def modes(model: Any, *, scaling: str = "speed") -> ModeTable:
    """The mode table of a :class:`jsblin.linear.LinearModel`.

    Parameters
    ----------
    model : LinearModel
        Needs ``A``, ``states`` and ``x0`` (and ``steps`` for ``scaling="steps"``).
    scaling : {"speed", "steps"}
        ``"speed"``: velocities divided by the trim speed ``sqrt(u^2 + v^2 + w^2)`` from
        ``x0`` (or ``x0[vt]``). ``"steps"``: every state divided by its perturbation step
        (TM-78710 Appendix B) from ``model.steps``.

    Returns
    -------
    ModeTable
    """
    from jsblin._args import check_has

    check_has(model, "model", "a LinearModel (A, states, x0)", ("A", "states", "x0"))
    states = tuple(model.states)
    if scaling == "steps":
        steps = dict(getattr(model, "steps", {}) or {})
        missing = [s for s in states if not steps.get(s)]
        if missing:
            raise UsageError(f"scaling='steps' needs a step for every state; none for {', '.join(missing)}")
        return analyze_modes(model.A, states, state_scales={s: abs(float(steps[s])) for s in states})
    if scaling != "speed":
        raise UsageError(f"scaling must be 'speed' or 'steps', got {scaling!r}")
    # A sub-model (jsblin.submodels) keeps the whole model's trim speed: its x0 may hold no speed.
    sub = (getattr(model, "provenance", None) or {}).get("submodel") or {}
    speed = sub.get("trim_speed_m_s") or trim_speed_from_x0(states, model.x0)
    # Engine states (N2 in %, RPM) relative to their trim values, as velocities are to V.
    x0 = np.asarray(model.x0, dtype=float).ravel()
    engines = {st: abs(float(v)) for st, v in zip(states, x0) if is_engine_state(st) and abs(float(v)) > 0.0}
    table = analyze_modes(model.A, states, trim_speed_m_s=speed, state_scales=engines or None)
    return replace(table, trim_speed_source="x0") if table.trim_speed_source == "given" else table


def trim_speed_from_x0(states: Sequence[str], x0: Any) -> float | None:
    """Trim speed, m/s, from a trim state: ``x0[vt]`` or ``sqrt(u^2 + v^2 + w^2)``; None if absent."""
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.size != len(states):
        raise UsageError(f"x0 has {x0.size} entries for {len(states)} states")
    canon = [canonical_state(s) for s in states]
    if "vt" in canon:
        return float(abs(x0[canon.index("vt")]))
    comps = [x0[canon.index(c)] for c in ("u", "v", "w", "u_s", "w_s") if c in canon]
    if not comps:
        return None
    return float(math.sqrt(sum(c * c for c in comps)))


def _scales(A, states, canon, speed, state_scales):
    given = {}
    for key, value in (state_scales or {}).items():
        c = canonical_state(key)
        if c not in canon:
            raise UnknownNameError(f"state_scales names {key!r}, which is not a state of A ({', '.join(states)})")
        value = float(value)
        if not (value > 0 and math.isfinite(value)):
            raise UsageError(f"state scale of {key!r} must be a positive number, got {value}")
        given[c] = value
    need_speed = [c for c in canon if (c in _VELOCITIES or c in _ENERGY_HEIGHTS) and c not in given]
    if not need_speed:
        speed = None
        source = "state scales" if any(c in _VELOCITIES for c in canon) else "not needed"
    elif speed is not None:
        speed = float(speed)
        if not (speed > 0 and math.isfinite(speed)):
            raise UsageError(f"trim speed must be a positive number of m/s, got {speed}")
        source = "given"
    else:
        speed, source = _estimate_speed(A, canon)
        if speed is None:
            raise UsageError(
                f"the trim speed is needed to compare {', '.join(need_speed)} (m/s) with angles; "
                "give trim_speed_m_s (or --trim-speed-m-s, or x0 in the file)"
            )
    scales = [given.get(c, speed if c in _VELOCITIES else speed * speed / G0_M_S2 if c in _ENERGY_HEIGHTS else 1.0)
              for c in canon]
    return np.array(scales, dtype=float), speed, source


def _estimate_speed(A, canon):
    # In body (and stability) axes w_dot = ... + u0 q and v_dot = ... - u0 r: the
    # kinematic terms carry the trim speed, aerodynamic Z_q, Y_r are small beside it.
    for row, col in (("w", "q"), ("v", "r")):
        if row in canon and col in canon:
            value = abs(A[canon.index(row), canon.index(col)])
            if value > 1.0:
                return float(value), f"estimated from A[{row},{col}]"
    return None, ""


def _items(lam, vec, scales, is_lon):
    """Group the roots into complex pairs and real roots with their scaled energies."""
    used = np.zeros(lam.size, dtype=bool)
    items = []
    order = np.argsort(-np.abs(lam), kind="stable")
    for i in order:
        if used[i]:
            continue
        used[i] = True
        lams, vecs = [complex(lam[i])], [vec[:, i]]
        if lam[i].imag != 0.0:
            # LAPACK returns exact conjugates for a real matrix; take the nearest anyway.
            cand = [j for j in range(lam.size) if not used[j] and lam[j].imag * lam[i].imag < 0]
            if cand:
                j = min(cand, key=lambda k: abs(lam[k] - np.conj(lam[i])))
                used[j] = True
                lams.append(complex(lam[j]))
                vecs.append(vec[:, j])
            if lams[0].imag < 0:
                lams.reverse()
                vecs.reverse()
        y = vecs[0] / scales
        energy = np.abs(y) ** 2
        total = energy.sum()
        energy = energy / total if total > 0 else np.full(energy.size, 1.0 / energy.size)
        vecs = [_normalize(v, scales) for v in vecs]
        items.append(_Item(lams, vecs, energy, float(energy[is_lon].sum())))
    return items


def _normalize(v, scales):
    y = v / scales
    k = int(np.argmax(np.abs(y)))
    return v / y[k] if y[k] != 0 else v


def _take_fcs(items, canon):
    """(named, rest): the roots the FCS states bring (``--with fcs``), named ``fcs_<element>``
    after the FCS state carrying most of their energy, taken out of ``items``.

    As many roots as there are FCS states are taken, those whose energy lies most in the FCS
    states and at least half of it; the aircraft's modes keep the rest.
    """
    is_fcs = np.array([_STATES[c][0] == "fcs" for c in canon])
    if not is_fcs.any():
        return [], items
    wanted = int(is_fcs.sum())
    named, taken = [], []
    for it in sorted(items, key=lambda it: -float(it.energy[is_fcs].sum())):
        share = float(it.energy[is_fcs].sum())
        if share < 0.5 or it.size > wanted:
            continue
        top = max((i for i in range(len(canon)) if is_fcs[i]), key=lambda i: float(it.energy[i]))
        named.append(("fcs_" + canon[top].split("/", 1)[1], [it], False, _sig(share), "fcs"))
        taken.append(it)
        wanted -= it.size
        if wanted == 0:
            break
    return named, [it for it in items if all(it is not t for t in taken)]


def _fcs_from_other(named, canon):
    """An FCS state whose root :func:`_take_fcs` did not find (a filter inside a loop: its root
    moved and mixed with the aircraft's, as the jsblin-fcs737 washout's at -0.65 1/s, mostly
    roll) takes the ``other`` root that carries most of its energy, with the confidence of that
    share: the aircraft has as many roots of its own as the plain model."""
    fcs = [i for i, c in enumerate(canon) if _STATES[c][0] == "fcs"]
    names = {entry[0] for entry in named}
    out = list(named)
    for i in fcs:
        mode = "fcs_" + canon[i].split("/", 1)[1]
        others = [k for k, entry in enumerate(out) if entry[0] == "other"]
        if mode in names or not others:
            continue
        k = max(others, key=lambda k: float(sum(it.energy[i] for it in out[k][1])))
        share = float(sum(it.energy[i] for it in out[k][1]))
        if share <= 0.0:
            continue
        out[k] = (mode, out[k][1], out[k][2], _sig(share), "fcs")
        names.add(mode)
    return out


def _split_axes(items, n_lon):
    """Place items in the longitudinal group until it holds n_lon roots."""
    if n_lon == 0:
        return [], list(items)
    total = sum(it.size for it in items)
    if n_lon == total:
        return list(items), []
    lon, remaining = [], n_lon
    for it in sorted(items, key=lambda it: -it.f_lon):
        if it.size <= remaining:
            lon.append(it)
            remaining -= it.size
            if remaining == 0:
                break
    if remaining == 0:
        ids = {id(it) for it in lon}
        return lon, [it for it in items if id(it) not in ids]
    lon = [it for it in items if it.f_lon >= 0.5]
    return lon, [it for it in items if it.f_lon < 0.5]


def _share(energy, index, num, den):
    a = sum(energy[index[c]] for c in num if c in index)
    b = sum(energy[index[c]] for c in den if c in index)
    return a / (a + b) if a + b > 0 else 0.5


def _phugoid_likeness(items, index):
    energy = sum(it.energy for it in items) / len(items)
    return _share(energy, index, ("u", "vt"), ("w", "alpha"))


def _rolliness(item, index):
    return _share(item.energy, index, ("p",), ("r",))


def _phi_beta(item, index):
    phi = item.energy[index["phi"]] if "phi" in index else 0.0
    beta = sum(item.energy[index[c]] for c in ("v", "beta") if c in index)
    if beta == 0:
        return math.inf if phi > 0 else math.nan
    return math.sqrt(phi / beta)


def _sig(s):
    return min(1.0, 2.0 * s)


def _name_extra(lon_items, lat_items, index):
    """(name, items, split, c_role, axis) for the root each extra state adds; those items are
    taken out of ``lon_items`` / ``lat_items``."""
    out = []
    for name, extra in _EXTRA.items():
        if name not in index:
            continue
        group = lon_items if extra.axis == "lon" else lat_items
        reals = [it for it in group if not it.complex]
        if not reals:
            continue
        axis = [index[c] for c in index if _STATES[c][0] == extra.axis]
        share = [it.energy[index[name]] / max(float(it.energy[axis].sum()), 1e-300) for it in reals]
        best = max(range(len(reals)), key=lambda k: (share[k], -reals[k].magnitude))
        out.append((extra.mode, [reals[best]], False, _sig(share[best]), extra.axis))
        group.remove(reals[best])
    # Each engine adds its own roots: a turbine's N2 a real spool root, a piston engine's RPM
    # and manifold pressure a real pair or a complex one. A root (or pair) is the engine's when
    # that engine's states carry most of its longitudinal energy; it is named after the state
    # that carries the most (identical engines give nearly equal roots, which eig may return
    # as a pair whose imaginary part is rounding: one engine mode too).
    engines: dict[int, list[str]] = {}
    for c in index:
        if is_engine_state(c):
            engines.setdefault(engine_of_state(c), []).append(c)
    axis = [index[c] for c in index if _STATES[c][0] == "lon"]
    for engine, names in sorted(engines.items()):
        cols = [index[c] for c in names]
        wanted = len(names)
        while wanted > 0:
            share = [float(it.energy[cols].sum()) / max(float(it.energy[axis].sum()), 1e-300) for it in lon_items]
            if not share:
                break
            best = max(range(len(lon_items)), key=lambda k: (share[k], -lon_items[k].magnitude))
            if share[best] < 0.5:
                break
            item = lon_items[best]
            top = max(names, key=lambda c: float(item.energy[index[c]]))
            out.append((_STATES[top][1], [item], False, _sig(share[best]), "lon"))
            lon_items.remove(item)
            wanted -= len(item.lams)
    return out


def _name_longitudinal(items, index):
    """(name, items, split, c_role, axis) for the longitudinal roots."""
    pairs = sorted([it for it in items if it.complex], key=lambda it: -it.magnitude)
    reals = sorted([it for it in items if not it.complex], key=lambda it: -it.magnitude)
    out = []

    def add(name, group, split, axis="lon"):
        s = _phugoid_likeness(group, index)
        c = _sig(s) if name == "phugoid" else _sig(1.0 - s) if name == "short_period" else 0.0
        out.append((name, group, split, c, axis))

    def by_signature(group, split):
        add("phugoid" if _phugoid_likeness(group, index) > 0.5 else "short_period", group, split)

    if len(pairs) >= 2:
        add("short_period", [pairs[0]], False)
        add("phugoid", [pairs[-1]], False)
        for it in pairs[1:-1] + reals:
            add("other", [it], False)
    elif len(pairs) == 1:
        pair = pairs[0]
        if len(reals) == 2:
            wn_real = math.sqrt(reals[0].magnitude * reals[1].magnitude)
            if pair.magnitude > wn_real:
                add("short_period", [pair], False)
                add("phugoid", reals, True)
            else:
                add("phugoid", [pair], False)
                add("short_period", reals, True)
        elif len(reals) == 1:
            name = "phugoid" if _phugoid_likeness([pair], index) > 0.5 else "short_period"
            add(name, [pair], False)
            add("short_period" if name == "phugoid" else "phugoid", reals, False)
        elif not reals:
            by_signature([pair], False)
        else:
            add("short_period", [pair], False)
            for it in reals:
                add("other", [it], False)
    else:
        if len(reals) >= 4:
            add("short_period", reals[:2], True)
            add("phugoid", reals[-2:], True)
            for it in reals[2:-2]:
                add("other", [it], False)
        elif len(reals) == 3:
            add("short_period", reals[:2], True)
            add("phugoid", reals[2:], False)
        elif len(reals) == 2:
            by_signature(reals, True)
        elif reals:
            by_signature(reals, False)
    return out


def _name_lateral(items, index):
    """(name, items, split, c_role, axis) for the lateral roots."""
    pairs = sorted([it for it in items if it.complex], key=lambda it: -it.magnitude)
    reals = sorted([it for it in items if not it.complex], key=lambda it: -it.magnitude)
    out = []
    if "psi" in index and reals:
        lat = [index[c] for c in index if _STATES[c][0] == "lat"]
        lat_share = [it.energy[index["psi"]] / max(it.energy[lat].sum(), 1e-300) for it in reals]
        best = max(range(len(reals)), key=lambda k: (lat_share[k], -reals[k].magnitude))
        if lat_share[best] > 0.5:
            out.append(("heading", [reals[best]], False, _sig(lat_share[best]), "lat"))
            reals = reals[:best] + reals[best + 1:]

    roll_spiral_pair = None
    if len(pairs) >= 2:
        ratios = [_phi_beta(it, index) for it in pairs]
        rank = sorted(range(len(pairs)), key=lambda k: (ratios[k] if not math.isnan(ratios[k]) else 0.0))
        dr, rs = rank[0], rank[-1]
        lo, hi = ratios[dr], ratios[rs]
        if math.isnan(lo) or math.isnan(hi):
            c = 0.5
        elif hi == math.inf:
            c = 1.0 if lo < math.inf else 0.0
        else:
            c = min(1.0, max(0.0, math.log10(hi / lo))) if lo > 0 else 1.0
        out.append(("dutch_roll", [pairs[dr]], False, c, "lat"))
        out.append(("roll_spiral", [pairs[rs]], False, c, "lat"))
        roll_spiral_pair = pairs[rs]
        for k in rank[1:-1]:
            out.append(("other", [pairs[k]], False, 0.0, "lat"))
    elif len(pairs) == 1:
        pair = pairs[0]
        has_roll_root = any(_rolliness(it, index) >= 0.5 for it in reals)
        ratio = _phi_beta(pair, index)
        if not has_roll_root and not math.isnan(ratio) and ratio >= _ROLL_SPIRAL_PHI_BETA:
            c = 1.0 if ratio == math.inf else min(1.0, 0.5 + math.log10(ratio / _ROLL_SPIRAL_PHI_BETA))
            out.append(("roll_spiral", [pair], False, c, "lat"))
            roll_spiral_pair = pair
        else:
            out.append(("dutch_roll", [pair], False, 1.0, "lat"))

    if roll_spiral_pair is not None:
        # Roll and spiral have merged into the oscillation; what real roots remain
        # (two at most in a 4-state lateral model) are a split Dutch roll.
        if len(pairs) == 1 and len(reals) == 2:
            c = min(_sig(1.0 - _rolliness(it, index)) for it in reals)
            out.append(("dutch_roll", reals, True, c, "lat"))
        else:
            out.extend(("other", [it], False, 0.0, "lat") for it in reals)
        return out

    if len(reals) == 1:
        s = _rolliness(reals[0], index)
        out.append(("roll", reals, False, _sig(s), "lat") if s >= 0.5 else ("spiral", reals, False, _sig(1 - s), "lat"))
    elif len(reals) >= 2:
        rolly = [k for k, it in enumerate(reals) if _rolliness(it, index) >= 0.5]
        k_roll = rolly[0] if rolly else 0
        roll = reals[k_roll]
        rest = reals[:k_roll] + reals[k_roll + 1:]
        spiral = rest[-1]
        middle = rest[:-1]
        out.append(("roll", [roll], False, _sig(_rolliness(roll, index)), "lat"))
        out.append(("spiral", [spiral], False, _sig(1.0 - _rolliness(spiral, index)), "lat"))
        if len(middle) == 2 and not pairs:
            c = min(_sig(1.0 - _rolliness(it, index)) for it in middle)
            out.append(("dutch_roll", middle, True, c, "lat"))
        else:
            out.extend(("other", [it], False, 0.0, "lat") for it in middle)
    return out


# --------------------------------------------------------------------------- formatting


def _json_float(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _g(x, digits=4):
    return "-" if x is None else f"{x:.{digits}g}"


def _eig_text(lam: complex) -> str:
    if lam.imag == 0.0:
        return f"{lam.real:.4g}"
    return f"{lam.real:.4g} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.4g}j"


_TEXT_COLUMNS = (
    ("mode", None),
    ("eigenvalue 1/s", None),
    ("zeta", "damping_ratio"),
    ("wn rad/s", "natural_frequency_rad_s"),
    ("wd rad/s", "damped_frequency_rad_s"),
    ("period s", "period_s"),
    ("t1/2 s", "t_half_s"),
    ("t2 s", "t_double_s"),
    ("tau s", "time_constant_s"),
    ("N1/2", "cycles_to_half"),
    ("lon", None),
    ("conf", None),
    ("flags", None),
)


def format_mode_table(table: ModeTable) -> str:
    """The mode table as aligned text (one line per mode, as TM-78710 Table IV).

    A pair is printed as ``re + imj``; a split mode's second root on its own line.
    Figures have 4 significant digits; ``-`` where a figure does not apply.
    """
    rows, header, note = _mode_rows(table)
    widths = [max(len(header[k]), *(len(r[k]) for r in rows)) if rows else len(header[k]) for k in range(len(header))]
    lines = ["  ".join(h.ljust(w) if k < 2 else h.rjust(w) for k, (h, w) in enumerate(zip(header, widths))).rstrip()]
    for r in rows:
        lines.append("  ".join(c.ljust(w) if k < 2 or k == len(r) - 1 else c.rjust(w)
                               for k, (c, w) in enumerate(zip(r, widths))).rstrip())
    return "\n".join(lines + ([note] if note else [])) + "\n"


def mode_table_rows(table: ModeTable) -> tuple[list[str], list[list[str]]]:
    """The header and the rows of text of the mode table (what :func:`format_mode_table` aligns).

    One row per mode; a split mode's second root on a row of its own with the other cells
    empty. Figures have 4 significant digits; ``-`` where a figure does not apply.
    """
    rows, header, _ = _mode_rows(table)
    return header, rows


def _mode_table_html(table: ModeTable) -> str:
    """The mode table of :func:`format_mode_table` as HTML (a notebook's view)."""
    from jsblin._text import html_table

    rows, header, note = _mode_rows(table)
    return html_table(header, rows, "ll" + "r" * (len(header) - 3) + "l", note)


def _mode_rows(table: ModeTable) -> tuple[list[list[str]], list[str], str]:
    """The rows, header and footnote of the mode table."""
    rows = []
    for m in table.modes:
        flags = ",".join(f for f, on in (("split", m.split), ("mixed", m.mixed)) if on)
        row = [m.name, _eig_text(m.eigenvalues[0])]
        row += [_g(getattr(m, key)) for _, key in _TEXT_COLUMNS[2:10]]
        row += [f"{m.longitudinal_fraction:.2f}", f"{m.confidence:.2f}", flags]
        rows.append(row)
        if m.split:
            rows.append(["", _eig_text(m.eigenvalues[1])] + [""] * (len(_TEXT_COLUMNS) - 2))
    header = [name for name, _ in _TEXT_COLUMNS]
    note = ""
    if table.trim_speed_m_s is not None:
        note = f"velocities scaled by V = {table.trim_speed_m_s:.4g} m/s ({table.trim_speed_source})"
        heights = [s for s in table.states if canonical_state(s) in _ENERGY_HEIGHTS]
        if heights:
            note += f", {', '.join(heights)} by V^2/g = {table.trim_speed_m_s ** 2 / G0_M_S2:.4g} m"
    elif table.trim_speed_source == "state scales":
        note = "states scaled by the given state scales"
    return rows, header, note


_CSV_FIELDS = (
    "name", "eigenvalue_1_re", "eigenvalue_1_im", "eigenvalue_2_re", "eigenvalue_2_im",
    *_FIGURE_NAMES, "split", "mixed", "confidence", "longitudinal_fraction",
)


def mode_table_csv(table: ModeTable) -> str:
    """The mode table as CSV with a header; empty cells where a figure does not apply.

    Columns: ``name``, the first and second eigenvalue (``eigenvalue_1_re`` ...;
    the second is the conjugate for a pair, the other root for a split mode, empty for a
    single root), the figures of :class:`ModeFigures`, ``split``, ``mixed``,
    ``confidence``, ``longitudinal_fraction``.
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(_CSV_FIELDS)
    for m in table.modes:
        e1 = m.eigenvalues[0]
        e2 = m.eigenvalues[1] if len(m.eigenvalues) > 1 else None
        row = [m.name, repr(e1.real), repr(e1.imag),
               "" if e2 is None else repr(e2.real), "" if e2 is None else repr(e2.imag)]
        row += ["" if getattr(m, k) is None else repr(float(getattr(m, k))) for k in _FIGURE_NAMES]
        row += [str(m.split).lower(), str(m.mixed).lower(), f"{m.confidence:.4f}", f"{m.longitudinal_fraction:.6f}"]
        writer.writerow(row)
    return buf.getvalue()
