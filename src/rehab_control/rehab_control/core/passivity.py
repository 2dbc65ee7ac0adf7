"""Exact passivity (positive-realness) verdicts for SEA force and impedance loops.

Implements the conditions of thesis §2.2.2 / §2.3.2 for Z(s) of eq. (2.8)/(2.12):
Z passive <=> Z positive real <=>
  (i)  the closed loop is stable: the characteristic polynomial passes an exact
       Routh-Hurwitz test (rational arithmetic, fractions.Fraction);
  (ii) poles on the jw axis (only s = 0 can occur once (i) holds) are simple with a
       positive residue, and a pole at infinity (J_e > 0) has a positive residue
       (standard PR theory; the thesis omits this, spec §6 item 11);
  (iii) Re Z(jw) >= 0 for w > 0. With Z = N/D, Re Z(jw) = p(w^2)/|D(jw)|^2, where
       p(x) is the even part of N(s)D(-s) with s^2 = -x, an exact rational
       polynomial (the thesis's R(w), eq. (2.20)). p >= 0 on (0, inf) iff p has no
       root of odd multiplicity there (Yun square-free split + exact Sturm count)
       and its sign just right of 0 is positive.
Verdicts use only exact rational arithmetic on the float inputs, so violations of
any size (1e-9 |Z| and far below) are detected. The reported magnitudes
(minimum of Re Z, its normalized size Re Z/|Z| and their frequencies) come from a
log-spaced float scan inside the exact violation intervals, refined by
golden-section search, then re-evaluated exactly; they are evidence, not the verdict.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
import math

import numpy as np

from rehab_control.core import exact_poly as ep
from rehab_control.core.exact_poly import Poly
from rehab_control.core.passivity_formulas import Rules211, simple_rules_2_11, stiffness_bound_2_21
from rehab_control.core.sea_linear import CascadeGains, RationalTF, SeaPlant, characteristic_polynomial, impedance_tf

_S: Poly = (Fraction(0), Fraction(1))


@dataclass(frozen=True)
class PassivityReport:
    """Verdict and evidence of a passivity check (see module docstring)."""

    loop: str                                   # "force" (eq. 2.8) or "impedance" (Fig. 2.4)
    stable: bool                                # closed-loop poles in open LHP
    passive: bool                               # Z(s) positive real
    min_real_part: float                        # inf over w>0 of Re Z(jw), Nm s/rad
    min_real_part_frequency_rad_s: float        # where it occurs, rad/s (0/inf = limit)
    violation_frequency_rad_s: float | None     # w of most negative Re Z/|Z|; None if Re Z>=0
    violation_size: float | None                # -min Re Z/|Z| there (dimensionless)
    violation_intervals_rad_s: tuple[tuple[float, float], ...]  # Re Z < 0 on (lo, hi), rad/s
    rules_2_11: Rules211                        # sufficient tuning rules (not the verdict)
    stiffness_bound_nm_rad: float | None        # exact sup of passive P, Nm/rad (None: none)
    stiffness_bound_2_21_nm_rad: float          # thesis formula (2.21)/(2.22), Nm/rad
    reasons: tuple[str, ...] = field(default=())  # why not passive (empty if passive)

    @property
    def reason(self) -> str:
        """One-line human-readable verdict."""
        return "passive" if self.passive else "not passive: " + "; ".join(self.reasons)

    def to_dict(self) -> dict:
        """JSON-ready dict (inf -> None)."""
        def fin(x: float | None) -> float | None:
            return x if x is not None and math.isfinite(x) else None
        return {"loop": self.loop, "stable": self.stable, "passive": self.passive,
                "min_real_part": fin(self.min_real_part),
                "min_real_part_frequency_rad_s": fin(self.min_real_part_frequency_rad_s),
                "violation_frequency_rad_s": fin(self.violation_frequency_rad_s),
                "violation_size": fin(self.violation_size),
                "violation_intervals_rad_s": [[lo, fin(hi)] for lo, hi in
                                              self.violation_intervals_rad_s],
                "rules_2_11": self.rules_2_11.to_dict(),
                "stiffness_bound_nm_rad": fin(self.stiffness_bound_nm_rad),
                "stiffness_bound_2_21_nm_rad": fin(self.stiffness_bound_2_21_nm_rad),
                "reason": self.reason}


def real_part_polynomial(z: RationalTF) -> Poly:
    """p(x) with Re Z(jw) |D(jw)|^2 = p(w^2); thesis R(w) of eq. (2.20) / (2.10)."""
    return ep.even_part_in_x(ep.mul(z.num, ep.reflect(z.den)))


def negative_intervals(p: Poly) -> tuple[tuple[float, float], ...]:
    """Exact intervals (lo, hi) of x = w^2 > 0 on which p(x) < 0 (hi may be inf)."""
    q, _ = ep.strip_x(p)
    if not q:
        return ()
    roots = ep.positive_roots(ep.odd_multiplicity_part(q))
    edges = [0.0] + roots + [math.inf]
    negative = q[0] < 0
    out = []
    for lo, hi in zip(edges, edges[1:]):
        if negative:
            out.append((lo, hi))
        negative = not negative
    return tuple(out)


def nonnegative_on_positive_axis(p: Poly) -> bool:
    """Exact: p(x) >= 0 for all x > 0 (Sturm count on the odd-multiplicity part)."""
    q, _ = ep.strip_x(p)
    if not q:
        return True
    if q[0] < 0:
        return False
    odd = ep.odd_multiplicity_part(q)
    if ep.degree(odd) < 1:
        return True
    return ep.count_roots(ep.sturm_sequence(odd), Fraction(0), None) == 0


def _pole_checks(z: RationalTF) -> list[str]:
    zr = z.reduced()
    reasons = []
    d1, m = ep.strip_x(zr.den)
    if m > 1:
        reasons.append(f"pole of order {m} at s = 0")
    elif m == 1 and (not zr.num or zr.num[0] / d1[0] <= 0):
        reasons.append("pole at s = 0 with non-positive residue")
    excess = ep.degree(zr.num) - ep.degree(zr.den)
    if excess > 1:
        reasons.append("relative degree below -1 (not positive real at infinity)")
    elif excess == 1 and zr.num[-1] / zr.den[-1] <= 0:
        reasons.append("pole at infinity with non-positive residue")
    return reasons


def _scan(fun, lo: float, hi: float, n: int = 400) -> tuple[float, float]:
    """Minimise fun(log w) over [lo, hi] rad/s: log grid, then bounded refinement."""
    u = np.linspace(math.log(lo), math.log(hi), n)
    vals = fun(u)
    k = int(np.nanargmin(vals))
    a, b = u[max(k - 1, 0)], u[min(k + 1, n - 1)]
    gr = (math.sqrt(5.0) - 1.0) / 2.0                      # golden-section refinement
    c, d = b - gr * (b - a), a + gr * (b - a)
    fc, fd = fun(np.array([c]))[0], fun(np.array([d]))[0]
    while b - a > 1e-12:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - gr * (b - a)
            fc = fun(np.array([c]))[0]
        else:
            a, c, fc = c, d, fd
            d = a + gr * (b - a)
            fd = fun(np.array([d]))[0]
    best = min((vals[k], u[k]), (fc, c), (fd, d))
    return float(math.exp(best[1])), float(best[0])


def _range(z: RationalTF, char: Poly) -> tuple[float, float]:
    mags = []
    for p in (char, z.num):
        core, _ = ep.strip_x(p)
        if ep.degree(core) > 0:
            r = np.abs(np.roots(ep.to_float(core)[::-1]))
            mags += list(r[r > 0])
    mags = mags or [1.0]
    return max(min(mags) * 1e-3, 1e-9), min(max(mags) * 1e3, 1e12)


def analyse_tf(z: RationalTF, char: Poly) -> dict:
    """Exact PR verdict plus evidence for Z = z with characteristic polynomial char."""
    zr = z.reduced()
    stable = ep.is_hurwitz(char)
    reasons = [] if stable else ["closed loop not asymptotically stable (Routh-Hurwitz)"]
    reasons += _pole_checks(z)
    p = real_part_polynomial(zr)
    h = ep.even_part_in_x(ep.mul(zr.den, ep.reflect(zr.den)))
    nn = ep.even_part_in_x(ep.mul(zr.num, ep.reflect(zr.num)))
    xints = negative_intervals(p)
    pf, hf, nf = ep.to_float(p), ep.to_float(h), ep.to_float(nn)
    pv = np.polynomial.polynomial.polyval

    def re_z(u: np.ndarray) -> np.ndarray:
        x = np.exp(2 * u)
        return pv(x, pf) / pv(x, hf)

    def re_norm(u: np.ndarray) -> np.ndarray:
        x = np.exp(2 * u)
        return pv(x, pf) / (np.sqrt(np.abs(pv(x, nf))) * np.sqrt(np.abs(pv(x, hf))))

    lo, hi = _range(zr, char)
    wints = tuple((math.sqrt(a), math.sqrt(b)) for a, b in xints)
    if wints:
        lo, hi = min(lo, max(wints[0][0], 1e-9) / 10), max(hi, wints[-1][0] * 10)
    w_min, _ = _scan(re_z, lo, hi, 4000)
    x_min = Fraction(w_min) ** 2
    min_re = float(ep.evaluate(p, x_min) / ep.evaluate(h, x_min)) if p else 0.0
    viol_w = viol = None
    for a, b in wints:
        a_, b_ = max(a, lo / 1e3), min(b, hi * 1e3)
        w, _ = _scan(re_norm, a_ * (1 + 1e-9), b_ * (1 - 1e-9))
        x = Fraction(w) ** 2
        val = float(ep.evaluate(p, x) / ep.evaluate(h, x)) / math.sqrt(
            float(ep.evaluate(nn, x) / ep.evaluate(h, x)))
        if viol is None or val < -viol:
            viol_w, viol = w, -val
        re_a = float(ep.evaluate(p, x) / ep.evaluate(h, x))
        if re_a < min_re:
            min_re, w_min = re_a, w
    if wints:
        reasons.append("Re Z(jw) < 0 on " + ", ".join(f"({a:.6g}, {b:.6g})" for a, b in wints)
                       + f" rad/s, worst {viol:.3g}|Z| at {viol_w:.6g} rad/s")
    return {"stable": stable, "passive": not reasons, "reasons": tuple(reasons),
            "min_real_part": min_re, "min_real_part_frequency_rad_s": w_min,
            "violation_frequency_rad_s": viol_w, "violation_size": viol,
            "violation_intervals_rad_s": wints}


def exact_stiffness_bound(plant: SeaPlant, gains: CascadeGains,
                          rel_tol: float = 1e-12) -> float | None:
    """Largest virtual stiffness P (Nm/rad) keeping the impedance loop passive.

    Exact verdicts at each bisection step: p(x; P) = p0(x) + P p1(x) is affine in
    P, so the passive set of P is an interval; with P = 0 passive it is [0, P*].
    J_e does not matter (it adds only j w J_e). Returns None if the loop is
    unstable or P = 0 is already not passive, inf if no P breaks passivity.
    """
    char = characteristic_polynomial(plant, gains)
    if not ep.is_hurwitz(char):
        return None
    bare = SeaPlant(plant.stiffness_nm_rad, plant.motor_inertia_kg_m2, plant.friction_nm_s_rad)
    p0 = real_part_polynomial(impedance_tf(bare, gains, 0.0))
    p1 = ep.sub(real_part_polynomial(impedance_tf(bare, gains, 1.0)), p0)

    def ok(pk: float) -> bool:
        return nonnegative_on_positive_axis(ep.add(p0, ep.scale(p1, Fraction(pk))))

    if not ok(0.0):
        return None
    lo, hi = 0.0, 2.0 * max(plant.stiffness_nm_rad, 1.0)
    while ok(hi):
        lo, hi = hi, 2.0 * hi
        if hi > 1e6 * plant.stiffness_nm_rad:
            return math.inf
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def validate_gains(plant: SeaPlant, gains: CascadeGains,
                   stiffness_p_nm_rad: float | None = None) -> PassivityReport:
    """Exact passivity verdict for a gain set, for a node to accept or refuse it.

    Args:
        plant: SEA plant (K, J_A, v, J_e).
        gains: cascade gains of eq. (2.5).
        stiffness_p_nm_rad: None for the force loop (eq. 2.8), else the virtual
            stiffness P of the impedance loop (Fig. 2.4), Nm/rad.
    Returns:
        PassivityReport; ``report.passive`` is the verdict, ``report.reason`` the text.
    """
    loop = "force" if stiffness_p_nm_rad is None else "impedance"
    z = impedance_tf(plant, gains, stiffness_p_nm_rad or 0.0)
    res = analyse_tf(z, characteristic_polynomial(plant, gains))
    return PassivityReport(loop=loop, rules_2_11=simple_rules_2_11(plant, gains),
                           stiffness_bound_nm_rad=exact_stiffness_bound(plant, gains),
                           stiffness_bound_2_21_nm_rad=stiffness_bound_2_21(plant, gains),
                           **res)
