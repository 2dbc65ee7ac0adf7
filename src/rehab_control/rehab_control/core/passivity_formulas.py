"""Closed-form passivity results of thesis ch. 2 (sufficient tests and bounds).

Implements thesis eqs. (2.10), (2.11), (2.18), (2.20)-(2.22). These are the
thesis's own formulas: (2.10) all-coefficients-nonnegative and the tuning rules
(2.11) are SUFFICIENT, not necessary, conditions and must never be the only
passivity verdict; the exact verdict is in ``passivity.validate_gains``.
(2.18)-(2.22) hold for T_d = D_o = v = 0 (Fig. 2.4); ``passivity`` computes the
exact bound for any gains.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from rehab_control.core.sea_linear import CascadeGains, SeaPlant


def coefficients_2_10(plant: SeaPlant, gains: CascadeGains) -> tuple[float, float, float, float]:
    """Coefficients a, b, c, d of Re Z(jw) = r (a w^8 + b w^6 + c w^4 + d w^2), eq. (2.10).

    Valid for the force loop with v = 0 (as in the thesis). Units: K^2-scaled SI.
    """
    k, ja = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2
    pi, ii, po, io, do, t, td = (gains.p_i, gains.i_i, gains.p_o, gains.i_o,
                                 gains.d_o, gains.t_s, gains.td_s)
    psi = io * pi + po * ii
    a = k**2 * ja * td**2 * (do * (pi - t * ii) - t**2 * psi)
    b = k**2 * (do * ((pi - ii * t) * ja + (t - td) * pi**2)
                + t**2 * ((pi - ii * td) + pi**2 * (io * td + po))
                - ja * (t**2 + td**2) * psi)
    c = k**2 * (ii**2 * (do * (t - td) + t**2 * (po + io * td)) + pi**2 * (io * td + po)
                - ja * (ii * po + pi * io) + pi - ii * td)
    d = k**2 * ii**2 * (io * td + po)
    return a, b, c, d


def sufficient_passive_2_10(plant: SeaPlant, gains: CascadeGains) -> bool:
    """True if a, b, c, d of eq. (2.10) are all >= 0 (sufficient, NOT necessary)."""
    return all(x >= 0 for x in coefficients_2_10(plant, gains))


@dataclass(frozen=True)
class Rules211:
    """Which simple tuning rules of eq. (2.11) hold (a sufficient tuning aid only)."""

    pi_gt_ja: bool                 # P_i > J_A
    ii_lt_half_pi: bool            # I_i < 0.5 P_i
    io_lt_half_po: bool            # I_o < 0.5 P_o
    do_gt_4t2po: bool | None       # D_o > 4 T^2 P_o; None if T_d = 0 (not needed)
    premise_td_lt_t: bool | None   # premise T_d < T; None if T_d = 0
    all_hold: bool                 # every applicable rule and the premise hold

    def to_dict(self) -> dict[str, bool | None]:
        """Plain dict for JSON output."""
        return asdict(self)


def simple_rules_2_11(plant: SeaPlant, gains: CascadeGains) -> Rules211:
    """Evaluate the tuning rules of thesis eq. (2.11), numerically in SI units.

    With T_d = 0 only the first three rules apply (thesis §2.2.2).
    """
    g = gains
    r1 = g.p_i > plant.motor_inertia_kg_m2
    r2 = g.i_i < 0.5 * g.p_i
    r3 = g.i_o < 0.5 * g.p_o
    if g.td_s > 0:
        r4: bool | None = g.d_o > 4.0 * g.t_s**2 * g.p_o
        prem: bool | None = g.td_s < g.t_s
    else:
        r4 = prem = None
    return Rules211(r1, r2, r3, r4, prem, all((r1, r2, r3, r4 is not False, prem is not False)))


def psi(gains: CascadeGains) -> float:
    """psi = I_i P_o + I_o P_i, thesis eq. (2.12)."""
    return gains.i_i * gains.p_o + gains.i_o * gains.p_i


def hurwitz_2_18(plant: SeaPlant, gains: CascadeGains) -> float:
    """Left side of eq. (2.18); > 0 is the impedance-loop stability condition."""
    k, ja, g = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2, gains
    ps = psi(g)
    return g.p_i * g.p_o * g.i_i**2 + k * g.p_i * (1 + g.p_o * g.p_i) * ps - k * ja * ps**2


def coefficients_2_20(plant: SeaPlant, gains: CascadeGains,
                      stiffness_p_nm_rad: float) -> tuple[float, float]:
    """Nonzero coefficients (d_4, d_6) of R(w) in eq. (2.20) (T_d = D_o = v = 0)."""
    k, ja, g, p = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2, gains, stiffness_p_nm_rad
    ps = psi(g)
    d6 = k * ((g.p_i**2 * g.p_o - ps * ja) * (k - p) + g.p_i * k)
    d4 = k * (g.i_i**2 * g.p_o * (k - p) - ps * k * p)
    return d4, d6


def stiffness_bound_2_21(plant: SeaPlant, gains: CascadeGains) -> float:
    """Passivity bound on P, Nm/rad: eq. (2.21) with integrators, (2.22) without.

    (2.22) rearranged: P <= K (1 + P_i P_o)/(P_i P_o); inf if P_i P_o = 0.
    """
    k, g = plant.stiffness_nm_rad, gains
    if g.i_i > 0 or g.i_o > 0:
        den = g.i_i**2 * g.p_o + psi(g) * k
        return k * g.i_i**2 * g.p_o / den if den > 0 else float("inf")
    pp = g.p_i * g.p_o
    return k * (1 + pp) / pp if pp > 0 else float("inf")
