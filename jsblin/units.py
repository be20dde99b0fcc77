"""Unit conversions between JSBSim's English units and SI: the one place they live.

JSBSim works in ft, lbf, slug, lb (mass as weight), in, kt and deg; jsblin's outputs
are SI (m, m/s, rad, rad/s, N, kg, kg m^2), control surfaces in deg. Every factor is
exact by definition (international foot and pound, standard gravity).
"""

from __future__ import annotations

import math

__all__ = [
    "M_PER_FT",
    "M_PER_IN",
    "KG_PER_LB",
    "N_PER_LBF",
    "G0_M_S2",
    "KG_PER_SLUG",
    "KG_M2_PER_SLUG_FT2",
    "M_S_PER_KT",
    "PA_PER_PSF",
    "RAD_PER_DEG",
    "W_PER_FT_LBF_S",
    "ft_to_m",
    "m_to_ft",
    "kt_to_m_s",
    "m_s_to_kt",
    "lb_to_kg",
    "kg_to_lb",
    "slug_ft2_to_kg_m2",
    "kg_m2_to_slug_ft2",
    "lbf_to_n",
    "n_to_lbf",
]

M_PER_FT = 0.3048
M_PER_IN = 0.0254
KG_PER_LB = 0.45359237
G0_M_S2 = 9.80665
N_PER_LBF = KG_PER_LB * G0_M_S2
KG_PER_SLUG = N_PER_LBF / M_PER_FT  # 1 slug accelerates at 1 ft/s^2 under 1 lbf
KG_M2_PER_SLUG_FT2 = KG_PER_SLUG * M_PER_FT**2
M_S_PER_KT = 1852.0 / 3600.0
PA_PER_PSF = N_PER_LBF / M_PER_FT**2
RAD_PER_DEG = math.pi / 180.0
W_PER_FT_LBF_S = N_PER_LBF * M_PER_FT  # power: 1 ft lbf/s


def ft_to_m(x_ft: float) -> float:
    """Feet to metres."""
    return x_ft * M_PER_FT


def m_to_ft(x_m: float) -> float:
    """Metres to feet."""
    return x_m / M_PER_FT


def kt_to_m_s(v_kt: float) -> float:
    """Knots to metres per second."""
    return v_kt * M_S_PER_KT


def m_s_to_kt(v_m_s: float) -> float:
    """Metres per second to knots."""
    return v_m_s / M_S_PER_KT


def lb_to_kg(m_lb: float) -> float:
    """Pounds (mass) to kilograms."""
    return m_lb * KG_PER_LB


def kg_to_lb(m_kg: float) -> float:
    """Kilograms to pounds (mass), as JSBSim's weights are given."""
    return m_kg / KG_PER_LB


def slug_ft2_to_kg_m2(i_slug_ft2: float) -> float:
    """Moment of inertia, slug ft^2 to kg m^2."""
    return i_slug_ft2 * KG_M2_PER_SLUG_FT2


def kg_m2_to_slug_ft2(i_kg_m2: float) -> float:
    """Moment of inertia, kg m^2 to slug ft^2."""
    return i_kg_m2 / KG_M2_PER_SLUG_FT2


def lbf_to_n(f_lbf: float) -> float:
    """Pound-force to newtons."""
    return f_lbf * N_PER_LBF


def n_to_lbf(f_n: float) -> float:
    """Newtons to pound-force."""
    return f_n / N_PER_LBF
