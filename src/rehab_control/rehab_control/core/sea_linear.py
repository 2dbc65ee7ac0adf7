"""Linear SEA loop models: plant (2.3) with the cascaded controller (2.5)-(2.7).

Implements thesis eqs. (2.3), (2.5)-(2.9), (2.12), (2.16)-(2.17) and the bandwidth
bounds of thesis §2.3.1 as exact rational transfer functions.

Design choices (the thesis is silent or only gives special cases):
- The filter time constants T (D-term, eq. 2.5) and T_d (motor-velocity
  differentiation, eq. 2.7) enter as the first-order lowpasses 1/(Ts+1),
  1/(T_d s+1) exactly as in the thesis; no pure delay e^{-sT}, no Pade.
- Viscous motor friction v replaces J_A s^2 by J_A s^2 + v s (thesis §2.2.2).
- One general loop covers both cases: tau_L,ref = -P phi_L with P = 0 is the
  force loop of eq. (2.8)/(2.9), P > 0 the impedance loop of Fig. 2.4 / (2.12);
  T_d, D_o and v are kept in the impedance loop too (the thesis sets T_d = D_o = 0).
  A load inertia J_e adds J_e s to Z (thesis §2.3.1).
- Each controller block is reduced (exact gcd) before closing the loop, so a
  zero integrator gain does not create a spurious closed-loop pole at s = 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
import math

import numpy as np

from rehab_control.core import exact_poly as ep
from rehab_control.core.exact_poly import Poly


def _check(name: str, value: float, positive: bool) -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) \
            or not math.isfinite(value) or value < 0 or (positive and value == 0):
        rule = "a finite number > 0" if positive else "a finite number >= 0"
        raise ValueError(f"{name} must be {rule}, got {value!r}")


@dataclass(frozen=True)
class SeaPlant:
    """Linear SEA plant, thesis eq. (2.3), LOPES hip/knee defaults (Table A.2)."""

    stiffness_nm_rad: float = 155.0        # K, spring constant, Nm/rad
    motor_inertia_kg_m2: float = 0.13      # J_A, reflected drive inertia, kg m^2
    friction_nm_s_rad: float = 0.0         # v, motor viscous friction, Nm s/rad
    load_inertia_kg_m2: float = 0.0        # J_e, load-side inertia, kg m^2

    def __post_init__(self) -> None:
        _check("stiffness_nm_rad", self.stiffness_nm_rad, True)
        _check("motor_inertia_kg_m2", self.motor_inertia_kg_m2, True)
        _check("friction_nm_s_rad", self.friction_nm_s_rad, False)
        _check("load_inertia_kg_m2", self.load_inertia_kg_m2, False)


@dataclass(frozen=True)
class CascadeGains:
    """Cascaded force-controller gains, thesis eq. (2.5); defaults of §2.4.1."""

    p_i: float = 5.0           # inner velocity P gain, Nm/(rad/s)
    i_i: float = 5.0 / 3.0     # inner velocity I gain, Nm/rad
    p_o: float = 0.8           # outer torque P gain, (rad/s)/Nm
    i_o: float = 0.8 / 3.0     # outer torque I gain, (rad/s)/(Nm s)
    d_o: float = 0.0           # outer torque D gain, rad/Nm
    t_s: float = 0.0           # T, D-term filter time constant, s
    td_s: float = 0.0          # T_d, motor-velocity filter time constant, s

    def __post_init__(self) -> None:
        for name in ("p_i", "i_i", "p_o", "i_o", "d_o", "t_s", "td_s"):
            _check(name, getattr(self, name), False)


@dataclass(frozen=True)
class RationalTF:
    """Exact rational transfer function num(s)/den(s), ascending coefficients."""

    num: Poly
    den: Poly

    def __call__(self, s: complex | np.ndarray) -> np.ndarray:
        """Evaluate at complex frequency s (float precision)."""
        s = np.asarray(s, dtype=complex)
        return (np.polynomial.polynomial.polyval(s, ep.to_float(self.num))
                / np.polynomial.polynomial.polyval(s, ep.to_float(self.den)))

    def reduced(self) -> "RationalTF":
        """Cancel common factors exactly (monic denominator)."""
        g = ep.gcd(self.num, self.den) if self.num else self.den
        num, den = ep.divmod_poly(self.num, g)[0], ep.divmod_poly(self.den, g)[0]
        lead = den[-1]
        return RationalTF(ep.scale(num, 1 / lead), ep.scale(den, 1 / lead))


def _block(num: Poly, den: Poly) -> tuple[Poly, Poly]:
    tf = RationalTF(num, den).reduced()
    return (tf.num, tf.den) if tf.num else ((), (Fraction(1),))


def _loop_polys(plant: SeaPlant, gains: CascadeGains) -> dict[str, Poly]:
    """Numerator pieces and characteristic polynomial of the closed loop (2.3)+(2.7)."""
    f = Fraction
    k, ja, v = f(plant.stiffness_nm_rad), f(plant.motor_inertia_kg_m2), f(plant.friction_nm_s_rad)
    g = gains
    s = (f(0), f(1))
    ni, di = _block(ep.poly([g.i_i, g.p_i]), s)                          # G_PI,i (2.5)
    lp = ep.poly([1, g.t_s])                                             # T s + 1
    no, do = _block(ep.add(ep.mul(ep.poly([g.i_o, g.p_o]), lp),
                           ep.poly([0, 0, g.d_o])), ep.mul(s, lp))       # G_PID,o (2.5)
    nf, df = _block(s, ep.poly([1, g.td_s]))                             # s/(T_d s+1) (2.7)
    mech = ep.poly([0, v, ja])                                           # J_A s^2 + v s
    ldd = ep.mul(di, do, df)
    char = ep.add(ep.mul(ep.add(mech, (k,)), ldd),
                  ep.add(ep.scale(ep.mul(ni, no, df), k), ep.mul(ni, nf, do)))
    return {"char": char, "gigo": ep.mul(ni, no, df),
            "z0": ep.add(ep.mul(mech, ldd), ep.mul(ni, nf, do)), "k": (k,)}


def characteristic_polynomial(plant: SeaPlant, gains: CascadeGains) -> Poly:
    """Closed-loop characteristic polynomial (independent of P, thesis §2.3.2)."""
    return _loop_polys(plant, gains)["char"]


def impedance_tf(plant: SeaPlant, gains: CascadeGains,
                 stiffness_p_nm_rad: float = 0.0) -> RationalTF:
    """Z(s) = tau_L / (-phi_L s) (+ J_e s), thesis eq. (2.8)/(2.9) and (2.12).

    Args:
        plant: SEA plant (K, J_A, v, J_e).
        gains: cascade gains.
        stiffness_p_nm_rad: virtual stiffness P of Fig. 2.4, Nm/rad (0: force loop).
    Returns:
        Unreduced exact Z(s), in Nm s/rad.
    """
    _check("stiffness_p_nm_rad", stiffness_p_nm_rad, False)
    lp = _loop_polys(plant, gains)
    num = ep.scale(ep.add(lp["z0"], ep.scale(lp["gigo"], Fraction(stiffness_p_nm_rad))),
                   lp["k"][0])
    den = ep.mul((Fraction(0), Fraction(1)), lp["char"])
    je = Fraction(plant.load_inertia_kg_m2)
    if je:
        num = ep.add(num, ep.scale(ep.mul((Fraction(0), Fraction(1)), den), je))
    return RationalTF(num, den)


def force_tf(plant: SeaPlant, gains: CascadeGains) -> RationalTF:
    """Closed-loop torque tracking tau_L/tau_L,ref with the joint restrained (phi_L = 0).

    Implements thesis eqs. (2.3)+(2.7); E1 of the spec (K G_i G_o / (J_A s^2 + ...)).
    """
    lp = _loop_polys(plant, gains)
    return RationalTF(ep.scale(lp["gigo"], lp["k"][0]), lp["char"])


def impedance_2_9(s: complex, plant: SeaPlant, gains: CascadeGains) -> complex:
    """Closed form of thesis eq. (2.9) with d_0..d_6 as printed (v = J_e = 0 only)."""
    k, ja = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2
    pi, ii, po, io, do, t, td = (gains.p_i, gains.i_i, gains.p_o, gains.i_o,
                                 gains.d_o, gains.t_s, gains.td_s)
    d = [k * io * ii,
         k * (ii * io * (t + td) + io * pi + ii * po),
         ii + k * ((io * pi + ii * po) * (td + t) + po * pi + do * ii + 1 + io * ii * t * td),
         pi + t * ii + k * ((io * pi + po * ii) * td * t + (po * pi + 1) * (td + t)
                            + do * pi + do * ii * td),
         k * (po * pi + 1) * td * t + k * do * pi * td + ja + t * pi,
         ja * (td + t), ja * td * t]
    num = k * (pi * s + ii + ja * td * s**3 + ja * s**2) * s * (t * s + 1)
    return num / sum(di * s**i for i, di in enumerate(d))


def impedance_2_12(s: complex, plant: SeaPlant, gains: CascadeGains,
                   stiffness_p_nm_rad: float) -> complex:
    """Closed form of thesis eq. (2.12) (T_d = D_o = v = 0), plus J_e s (§2.3.1)."""
    k, ja, p = plant.stiffness_nm_rad, plant.motor_inertia_kg_m2, stiffness_p_nm_rad
    pi, ii, po, io = gains.p_i, gains.i_i, gains.p_o, gains.i_o
    psi = ii * po + io * pi
    num = k * (ja * s**4 + pi * s**3 + (pi * po * p + ii) * s**2 + psi * p * s + ii * io * p)
    den = (ja * s**4 + pi * s**3 + (pi * po * k + k + ii) * s**2 + psi * k * s + ii * io * k) * s
    return num / den + plant.load_inertia_kg_m2 * s


def display_stiffness_2_17(gains: CascadeGains, stiffness_p_nm_rad: float) -> float:
    """K_disp = P P_o P_i / (1 + P_o P_i), Nm/rad; thesis eq. (2.17) (no integrators)."""
    pp = gains.p_o * gains.p_i
    return stiffness_p_nm_rad * pp / (1.0 + pp)


def stiffness_gain_for_display_2_17(gains: CascadeGains, k_ref_nm_rad: float) -> float:
    """P that displays k_ref without integrators: P = K_ref (1 + P_o P_i)/(P_o P_i), eq. (2.17)."""
    pp = gains.p_o * gains.p_i
    if pp <= 0:
        raise ValueError(f"p_o * p_i must be > 0, got {pp!r}")
    return k_ref_nm_rad * (1.0 + pp) / pp


def bandwidth_bounds(gains: CascadeGains, stiffness_p_nm_rad: float,
                     load_inertia_kg_m2: float = 0.0) -> tuple[float, float | None]:
    """Impedance bandwidth bounds of thesis §2.3.1, rad/s.

    Returns:
        (P P_o, sqrt(K_disp/J_e) or None when J_e = 0), both in rad/s.
    """
    w1 = stiffness_p_nm_rad * gains.p_o
    if load_inertia_kg_m2 <= 0:
        return w1, None
    return w1, math.sqrt(display_stiffness_2_17(gains, stiffness_p_nm_rad) / load_inertia_kg_m2)


def cartesian_bandwidth_hz(k_virtual_n_m: float, mass_kg: float) -> float:
    """f = sqrt(K_virtual/m)/(2 pi), Hz; thesis §2.4.2."""
    return math.sqrt(k_virtual_n_m / mass_kg) / (2.0 * math.pi)
