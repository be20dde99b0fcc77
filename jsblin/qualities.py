"""Flying-qualities levels of MIL-F-8785C (5 November 1980) for a Class III airplane.

Class III (1.3): large, heavy, low-to-medium maneuverability airplanes (heavy transport,
cargo, tanker, bomber) -- the 737 is graded as one. Each mode of a
:class:`jsblin.modes.ModeTable` is given the best level (1, 2 or 3) whose limits it
meets, or None when it misses even Level 3:

=============  =======================================  ================================
mode           criterion                                MIL-F-8785C
=============  =======================================  ================================
short_period   damping ratio                            3.2.2.1.2, Table IV
phugoid        damping ratio; time to double (Level 3)  3.2.1.2
dutch_roll     damping, damping x frequency, frequency  3.3.1.1, Table VI
roll           time constant                            3.3.1.2, Table VIII
spiral         time to double amplitude                 3.3.1.3, Table IX
roll_spiral    damping x frequency                      3.3.1.4
=============  =======================================  ================================

The limits below were transcribed from the specification's tables as cited; a few
secondary sources copy MIL-F-8785B's older values (spiral Level 2 of 12 s, Dutch-roll
Category C zeta*omega of 0.15), which are not used here. The short-period frequency
requirement (3.2.2.1.1, Figures 1-3) needs n/alpha and is not checked.

The flight-phase category (1.5) follows from the condition: terminal phases (takeoff,
approach, landing, go-around, or flaps/gear down) are Category C, nonterminal phases
flown with gradual maneuvers (climb, cruise, loiter/holding, descent) Category B, and
rapid maneuvering or precision tracking (combat, ground attack, formation, terrain
following, receiver refuelling) Category A.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from jsblin.errors import UsageError

__all__ = [
    "CATEGORIES",
    "FlightPhase",
    "QualityCheck",
    "QualitiesReport",
    "flight_phase_category",
    "flying_qualities",
    "format_qualities",
]

CATEGORIES = ("A", "B", "C")

# MIL-F-8785C 1.5: flight phases and their abbreviations, by category.
_PHASES = {
    "A": {"CO": "air-to-air combat", "GA": "ground attack", "WD": "weapon delivery/launch",
          "AR": "aerial recovery", "RC": "reconnaissance", "RR": "in-flight refueling (receiver)",
          "TF": "terrain following", "AS": "antisubmarine search", "FF": "close formation flying"},
    "B": {"CL": "climb", "CR": "cruise", "LO": "loiter", "RT": "in-flight refueling (tanker)",
          "D": "descent", "ED": "emergency descent", "DE": "emergency deceleration", "AD": "aerial delivery"},
    "C": {"TO": "takeoff", "CT": "catapult takeoff", "PA": "powered approach", "WO": "wave-off/go-around",
          "L": "landing"},
}
_WORDS = (
    ("C", ("approach", "landing", "takeoff", "take-off", "go-around", "go around", "wave-off")),
    ("A", ("combat", "ground attack", "weapon", "tracking", "formation", "terrain following", "receiver",
           "reconnaissance", "antisubmarine")),
    ("B", ("climb", "cruise", "loiter", "holding", "hold", "descent", "tanker", "corner", "maximum",
           "dynamic pressure", "vmax", "mmax", "delivery")),
)

# 3.2.2.1.2, Table IV: short-period damping ratio, (min, max) per level.
_SHORT_PERIOD = {
    "AC": {1: (0.35, 1.30), 2: (0.25, 2.00), 3: (0.15, math.inf)},
    "B": {1: (0.30, 2.00), 2: (0.20, 2.00), 3: (0.15, math.inf)},
}
# 3.2.1.2: phugoid damping ratio >= 0.04 (Level 1), >= 0 (Level 2); T2 >= 55 s (Level 3).
_PHUGOID_ZETA = {1: 0.04, 2: 0.0}
_PHUGOID_T2_L3_S = 55.0
# 3.3.1.1, Table VI (Class III rows): minimum zeta_d, zeta_d*omega_nd (rad/s), omega_nd (rad/s).
_DUTCH_ROLL = {
    "A": {1: (0.19, 0.35, 0.4), 2: (0.02, 0.05, 0.4), 3: (0.0, None, 0.4)},
    "B": {1: (0.08, 0.15, 0.4), 2: (0.02, 0.05, 0.4), 3: (0.0, None, 0.4)},
    "C": {1: (0.08, 0.10, 0.4), 2: (0.02, 0.05, 0.4), 3: (0.0, None, 0.4)},
}
# 3.3.1.1: a zeta_d of 0.7 need not be exceeded for Class III; when
# omega_nd^2 |phi/beta|_d > 20 (rad/s)^2 the zeta_d*omega_nd minimum rises by
# k (omega_nd^2 |phi/beta|_d - 20), k = 0.014, 0.009, 0.005 for Levels 1, 2, 3.
_DUTCH_ROLL_ZETA_CAP_CLASS_III = 0.7
_DUTCH_ROLL_PHI_BETA_K = {1: 0.014, 2: 0.009, 3: 0.005}
# 3.3.1.2, Table VIII (Class III, every category): maximum roll-mode time constant, s.
_ROLL_TAU_S = {1: 1.4, 2: 3.0, 3: 10.0}
# 3.3.1.3, Table IX (Classes II and III, every category): minimum spiral time to double, s.
_SPIRAL_T2_S = {1: 20.0, 2: 8.0, 3: 4.0}
# 3.3.1.4: a coupled roll-spiral oscillation is permitted in Categories B and C when
# zeta_RS*omega_nRS exceeds these (rad/s).
_ROLL_SPIRAL_ZW = {1: 0.5, 2: 0.3, 3: 0.15}


@dataclass(frozen=True)
class FlightPhase:
    """A MIL-F-8785C flight-phase category and why it was chosen."""

    category: str
    reason: str


def flight_phase_category(
    condition: Mapping[str, Any] | Any | None = None,
    *,
    description: str | None = None,
    flap_deg: float | None = None,
    gear: str | bool | None = None,
    phase: str | None = None,
) -> FlightPhase:
    """The flight-phase category (MIL-F-8785C 1.5) that fits a flight condition.

    Parameters
    ----------
    condition : mapping or object, optional
        Anything with ``description``, ``flap_deg``, ``gear`` or ``phase`` keys or
        attributes (a Table VI row, a ``FlightCondition``, ``linear_model.json``'s
        ``condition``); the keyword arguments override it.
    description : str, optional
        Free text such as ``"Approach"`` or ``"Maximum altitude cruise"``.
    flap_deg : float, optional
        Flap deflection, deg; deflected flaps mean a terminal phase.
    gear : str or bool, optional
        ``"down"``/True or ``"up"``/False.
    phase : str, optional
        A MIL-F-8785C phase abbreviation (``"PA"``, ``"CR"``, ``"CO"``, ...).

    Returns
    -------
    FlightPhase
        Category ``"A"``, ``"B"`` or ``"C"`` and the reason.
    """
    description = _pick(condition, "description", description)
    flap_deg = _pick(condition, "flap_deg", flap_deg)
    gear = _pick(condition, "gear", gear)
    phase = _pick(condition, "phase", phase)
    if phase:
        code = str(phase).strip().upper()
        for cat, table in _PHASES.items():
            if code in table:
                return FlightPhase(cat, f"flight phase {code} ({table[code]})")
        known = ", ".join(c for t in _PHASES.values() for c in t)
        raise UsageError(f"flight phase {phase!r} is not a MIL-F-8785C abbreviation; allowed: {known}")
    if flap_deg is not None and float(flap_deg) > 0:
        return FlightPhase("C", f"flaps {float(flap_deg):g} deg: a terminal flight phase")
    if gear is not None and (gear is True or str(gear).strip().lower() == "down"):
        return FlightPhase("C", "gear down: a terminal flight phase")
    text = str(description or "").lower()
    for cat, words in _WORDS:
        for word in words:
            if word in text:
                return FlightPhase(cat, f"{word!r} in {description!r}")
    return FlightPhase("B", "no terminal configuration or precision task given: nonterminal, gradual maneuvers")


def _pick(condition, key, override):
    if override is not None:
        return override
    if condition is None:
        return None
    if isinstance(condition, Mapping):
        return condition.get(key)
    return getattr(condition, key, None)


@dataclass(frozen=True)
class QualityCheck:
    """One criterion of one mode.

    Attributes
    ----------
    mode : str
    criterion : str
        E.g. ``"damping ratio"``, ``"time constant"``.
    value : float or None
        The mode's value, in ``unit`` (None when it has none, e.g. a divergent root).
    unit : str
    level : int or None
        Best level met (1, 2, 3); None when Level 3 is missed.
    limits : str
        The limits applied, per level.
    paragraph : str
        Where MIL-F-8785C states them.
    note : str
    """

    mode: str
    criterion: str
    value: float | None
    unit: str
    level: int | None
    limits: str
    paragraph: str
    note: str


@dataclass(frozen=True)
class QualitiesReport:
    """MIL-F-8785C levels of every graded mode of one model.

    Attributes
    ----------
    aircraft_class : str
        ``"III"``.
    category : str
        Flight-phase category ``"A"``, ``"B"`` or ``"C"``.
    checks : tuple of QualityCheck
    levels : dict of str to int or None
        Worst level over each mode's checks (None: misses Level 3).
    """

    aircraft_class: str
    category: str
    checks: tuple[QualityCheck, ...]
    levels: dict[str, int | None]

    def to_dict(self, category_reason: str | None = None) -> dict[str, Any]:
        """The ``flying_qualities`` part of ``linear_model.json``.

        ``category_reason`` (:attr:`FlightPhase.reason`) is written after ``category`` when given.
        """
        doc: dict[str, Any] = {"specification": "MIL-F-8785C", "aircraft_class": self.aircraft_class,
                               "category": self.category}
        if category_reason is not None:
            doc["category_reason"] = category_reason
        doc.update(levels=dict(self.levels), checks=[dict(c.__dict__) for c in self.checks])
        return doc


# A value on a limit meets it: eigenvalues carry round-off of ~1e-15.
_SLACK = 1e-9


def _ge(value, limit):
    return value >= limit - _SLACK * max(1.0, abs(limit))


def _le(value, limit):
    return value <= limit + _SLACK * max(1.0, abs(limit))


def _worst(levels):
    if any(x is None for x in levels):
        return None
    return max(levels)


def flying_qualities(table: Any, category: str, *, aircraft_class: str = "III") -> QualitiesReport:
    """Grade each mode of a mode table against MIL-F-8785C for a Class III airplane.

    Parameters
    ----------
    table : ModeTable
        From :func:`jsblin.modes.analyze_modes` or :func:`jsblin.modes.modes`.
    category : {"A", "B", "C"}
        Flight-phase category (see :func:`flight_phase_category`).
    aircraft_class : str
        Only ``"III"`` is implemented.

    Returns
    -------
    QualitiesReport
    """
    cat = str(category).strip().upper()
    if cat not in CATEGORIES:
        raise UsageError(f"flight-phase category must be A, B or C, got {category!r}")
    if str(aircraft_class).strip().upper() != "III":
        raise UsageError(f"only MIL-F-8785C Class III is implemented, got class {aircraft_class!r}")
    checks: list[QualityCheck] = []
    for mode in table.modes:
        if mode.name == "short_period":
            checks.append(_short_period(mode, cat))
        elif mode.name == "phugoid":
            checks.append(_phugoid(mode))
        elif mode.name == "dutch_roll":
            checks.extend(_dutch_roll(mode, cat, _phi_beta(table, mode)))
        elif mode.name == "roll":
            checks.append(_roll(mode))
        elif mode.name == "spiral":
            checks.append(_spiral(mode))
        elif mode.name == "roll_spiral":
            checks.append(_roll_spiral(mode, cat))
    levels: dict[str, int | None] = {}
    for name in dict.fromkeys(c.mode for c in checks):
        levels[name] = _worst([c.level for c in checks if c.mode == name])
    return QualitiesReport("III", cat, tuple(checks), levels)


def _short_period(mode, cat):
    limits = _SHORT_PERIOD["B" if cat == "B" else "AC"]
    zeta = mode.damping_ratio
    text = "; ".join(f"Level {k}: {lo:g} <= zeta" + (f" <= {hi:g}" if math.isfinite(hi) else "")
                     for k, (lo, hi) in limits.items())
    paragraph = "MIL-F-8785C 3.2.2.1.2, Table IV"
    if zeta is None:
        return QualityCheck(mode.name, "damping ratio", None, "", None, text, paragraph,
                            "a divergent real root: no short-period damping (statically unstable)")
    level = next((k for k, (lo, hi) in limits.items() if _ge(zeta, lo) and _le(zeta, hi)), None)
    note = "Level 3's 0.15 may be reduced above 20,000 ft if the procuring activity approves" if level is None else ""
    return QualityCheck(mode.name, "damping ratio", zeta, "", level, text, paragraph, note)


def _phugoid(mode):
    text = "Level 1: zeta >= 0.04; Level 2: zeta >= 0; Level 3: T2 >= 55 s"
    paragraph = "MIL-F-8785C 3.2.1.2"
    zeta = mode.damping_ratio
    if zeta is not None and _ge(zeta, _PHUGOID_ZETA[2]):
        level = 1 if _ge(zeta, _PHUGOID_ZETA[1]) else 2
        return QualityCheck(mode.name, "damping ratio", zeta, "", level, text, paragraph, "")
    t2 = mode.t_double_s
    if t2 is None:
        return QualityCheck(mode.name, "damping ratio", zeta, "", None, text, paragraph, "no figure to grade")
    return QualityCheck(mode.name, "time to double amplitude", t2, "s", 3 if _ge(t2, _PHUGOID_T2_L3_S) else None,
                        text, paragraph, "divergent phugoid")


def _phi_beta(table, mode):
    """|phi/beta| of the Dutch roll (rad/rad), or None when beta cannot be formed."""
    from jsblin.modes import canonical_state

    canon = [canonical_state(s) for s in table.states]
    vec = mode.eigenvectors[0]
    if "phi" not in canon:
        return None
    phi = abs(vec[canon.index("phi")])
    if "beta" in canon:
        beta = abs(vec[canon.index("beta")])
    elif "v" in canon and table.trim_speed_m_s:
        beta = abs(vec[canon.index("v")]) / table.trim_speed_m_s
    else:
        return None
    return float(phi / beta) if beta > 0 else None


def _dutch_roll(mode, cat, phi_beta):
    rows = _DUTCH_ROLL[cat]
    paragraph = "MIL-F-8785C 3.3.1.1, Table VI"
    zeta, wn = mode.damping_ratio, mode.natural_frequency_rad_s
    x = None if (phi_beta is None or wn is None) else wn * wn * phi_beta
    extra = {k: (_DUTCH_ROLL_PHI_BETA_K[k] * (x - 20.0) if x is not None and x > 20.0 else 0.0) for k in rows}
    zw_limits = {k: (zw or 0.0) + extra[k] if (zw is not None or extra[k] > 0) else None
                 for k, (_, zw, _) in rows.items()}
    t_zeta = "; ".join(f"Level {k}: zeta >= {z:g}" for k, (z, _, _) in rows.items())
    t_zw = "; ".join(f"Level {k}: zeta*wn >= {v:.3g} rad/s" for k, v in zw_limits.items() if v is not None)
    t_zw += "; Class III: zeta >= 0.7 suffices"
    t_wn = "; ".join(f"Level {k}: wn >= {w:g} rad/s" for k, (_, _, w) in rows.items())
    note_x = "" if not extra[1] else f"wn^2 |phi/beta| = {x:.3g} > 20 (rad/s)^2 raises zeta*wn"
    if zeta is None or wn is None:
        none = "a divergent real root: no Dutch-roll damping"
        return [QualityCheck(mode.name, c, None, u, None, t, paragraph, none)
                for c, u, t in (("damping ratio", "", t_zeta), ("damping x frequency", "rad/s", t_zw),
                                ("natural frequency", "rad/s", t_wn))]
    lv_zeta = next((k for k, (z, _, _) in rows.items() if _ge(zeta, z)), None)
    lv_zw = next((k for k, v in zw_limits.items()
                  if v is None or _ge(zeta * wn, v) or _ge(zeta, _DUTCH_ROLL_ZETA_CAP_CLASS_III)), None)
    lv_wn = next((k for k, (_, _, w) in rows.items() if _ge(wn, w)), None)
    note_wn = "" if lv_wn is not None else \
        "Class III may be excepted from the omega_nd minimum if the procuring activity approves"
    return [
        QualityCheck(mode.name, "damping ratio", zeta, "", lv_zeta, t_zeta, paragraph, ""),
        QualityCheck(mode.name, "damping x frequency", zeta * wn, "rad/s", lv_zw, t_zw, paragraph, note_x),
        QualityCheck(mode.name, "natural frequency", wn, "rad/s", lv_wn, t_wn, paragraph, note_wn),
    ]


def _roll(mode):
    text = "; ".join(f"Level {k}: tau <= {v:g} s" for k, v in _ROLL_TAU_S.items())
    paragraph = "MIL-F-8785C 3.3.1.2, Table VIII"
    tau = mode.time_constant_s
    if tau is None or tau <= 0:
        return QualityCheck(mode.name, "time constant", tau, "s", None, text, paragraph, "the roll root is not convergent")
    level = next((k for k, v in _ROLL_TAU_S.items() if _le(tau, v)), None)
    return QualityCheck(mode.name, "time constant", tau, "s", level, text, paragraph, "")


def _spiral(mode):
    text = "; ".join(f"Level {k}: T2 >= {v:g} s" for k, v in _SPIRAL_T2_S.items()) + "; a convergent spiral meets Level 1"
    paragraph = "MIL-F-8785C 3.3.1.3, Table IX"
    t2 = mode.t_double_s
    if t2 is None:
        return QualityCheck(mode.name, "time to double amplitude", None, "s", 1, text, paragraph,
                            "convergent or neutral spiral")
    level = next((k for k, v in _SPIRAL_T2_S.items() if _ge(t2, v)), None)
    return QualityCheck(mode.name, "time to double amplitude", t2, "s", level, text, paragraph, "")


def _roll_spiral(mode, cat):
    text = "; ".join(f"Level {k}: zeta*wn >= {v:g} rad/s" for k, v in _ROLL_SPIRAL_ZW.items()) + \
        " (Categories B and C)"
    paragraph = "MIL-F-8785C 3.3.1.4"
    zeta, wn = mode.damping_ratio, mode.natural_frequency_rad_s
    zw = None if zeta is None or wn is None else zeta * wn
    if cat == "A":
        return QualityCheck(mode.name, "damping x frequency", zw, "rad/s", None, text, paragraph,
                            "a coupled roll-spiral oscillation is permitted in Categories B and C only")
    level = None if zw is None else next((k for k, v in _ROLL_SPIRAL_ZW.items() if _ge(zw, v)), None)
    return QualityCheck(mode.name, "damping x frequency", zw, "rad/s", level, text, paragraph, "")


def format_qualities(report: QualitiesReport) -> str:
    """Aligned text: mode, criterion, value, level, limits, paragraph."""
    header = ["mode", "criterion", "value", "level", "limits", "MIL-F-8785C", "note"]
    body = []
    for c in report.checks:
        value = "-" if c.value is None or not math.isfinite(c.value) else f"{c.value:.4g}" + (f" {c.unit}" if c.unit else "")
        body.append([c.mode, c.criterion, value, "worse than 3" if c.level is None else str(c.level),
                     c.limits, c.paragraph.replace("MIL-F-8785C ", ""), c.note])
    widths = [max([len(header[k])] + [len(b[k]) for b in body]) for k in range(len(header))]
    lines = [f"MIL-F-8785C, Class {report.aircraft_class}, Category {report.category}"]
    lines += ["  ".join(x.ljust(w) for x, w in zip(row, widths)).rstrip() for row in [header] + body]
    return "\n".join(lines) + "\n"
