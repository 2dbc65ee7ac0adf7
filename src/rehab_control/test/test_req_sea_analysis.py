"""Requirement gaps closed for the passivity analysis (docs/requirements-sea-lopes.md).

SEA-A3 (i) jw-axis poles and cancellation, SEA-A4 (2.10) sufficient-not-necessary, SEA-A6
(2.20) coefficients against R(w) of the printed (2.12), SEA-T2/T3 violation onsets of the spec.
Expected values come from the thesis's formulas or the spec (§2.3, §4 A3), evaluated here
without rehab_control.core.exact_poly.
"""
from fractions import Fraction
import importlib.util
import math
import pathlib

import numpy as np
import pytest

from rehab_control.core.passivity import analyse_tf, validate_gains
from rehab_control.core.passivity_formulas import coefficients_2_10, coefficients_2_20, sufficient_passive_2_10
from rehab_control.core.sea_linear import CascadeGains, RationalTF, SeaPlant

_spec = importlib.util.spec_from_file_location(
    "passivity_helpers", pathlib.Path(__file__).with_name("passivity_helpers.py"))
H = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(H)

F = Fraction
ONE = (F(1),)


def _tf(num, den):
    return RationalTF(tuple(F(x) for x in num), tuple(F(x) for x in den))


@pytest.mark.parametrize('num, den, passive, word', [
    ((1,), (0, 1), True, None),                     # 1/s: spring, residue +1
    ((-1,), (0, 1), False, 'residue'),              # -1/s
    ((1,), (0, 0, 1), False, 'order 2'),            # 1/s^2
    ((0, 0.3), (1,), True, None),                   # J_e s: mass, residue at infinity +0.3
    ((0, -0.3), (1,), False, 'infinity'),           # -J_e s
    ((0, 0, 1), (1,), False, 'relative degree'),    # s^2
    ((0, 1, 1), (0, 2, 1), True, None),             # s(s+1)/(s(s+2)): common factor cancelled
])
def test_sea_a3_jw_axis_poles_need_simple_poles_with_positive_residue(num, den, passive, word):
    res = analyse_tf(_tf(num, den), ONE)
    assert res['passive'] is passive
    if word:
        assert any(word in r for r in res['reasons']), res['reasons']


def test_sea_a3_cancelled_unstable_mode_still_counts_through_the_loop_polynomial():
    # Z = (s-1)/((s-1)(s+1)) reduces to 1/(s+1) (positive real), but the loop that produced it
    # has a root at s = +1: stability is judged on the closed-loop characteristic polynomial.
    z = _tf((-1, 1), (-1, 0, 1))
    assert analyse_tf(z, (F(1), F(1)))['passive']
    res = analyse_tf(z, (F(-1), F(0), F(1)))
    assert not res['stable'] and not res['passive']


@pytest.mark.parametrize('d_o, io, passive', [(5.0, 20.0, True), (2.0, 20.0, False),
                                              (10.0, 20.0, True), (1.0, 15.0, True)])
def test_sea_a4_2_10_is_sufficient_not_necessary(d_o, io, passive):
    # T_d = 0 -> a = 0 and Re Z = r x (b x^2 + c x + d), x = w^2. With c < 0 < b, d the loop is
    # still passive iff c^2 <= 4 b d: (2.10)'s all-coefficients test is only sufficient.
    plant, g = SeaPlant(), CascadeGains(p_i=1.0, i_i=0.5, p_o=1.0, i_o=io, d_o=d_o, t_s=0.01)
    a, b, c, d = coefficients_2_10(plant, g)
    assert a == 0 and b > 0 and d > 0 and c < 0
    assert not sufficient_passive_2_10(plant, g)
    assert (c * c <= 4 * b * d) is passive
    rep = validate_gains(plant, g)
    assert rep.stable and rep.passive is passive
    w = np.geomspace(1e-2, 1e5, 20000)
    z = H.loop_solve_z(w, k=155.0, ja=0.13, pi=1.0, ii=0.5, po=1.0, io=io, do=d_o, t=0.01)
    assert bool(np.min(z.real / np.abs(z)) > -1e-12) is passive


def test_sea_a6_2_20_coefficients_are_r_of_the_printed_2_12():
    # R(w) = Re{A}Re{B} + Im{A}Im{B} with A, B the numerator and denominator of (2.12)
    rng = np.random.default_rng(3)
    for _ in range(20):
        k, ja = 10 ** rng.uniform(1.5, 3), 10 ** rng.uniform(-2, 0)
        pi, po = 10 ** rng.uniform(-1, 1.5), 10 ** rng.uniform(-1.5, 0.5)
        ii, io = pi * rng.uniform(0, 1), po * rng.uniform(0, 1)
        p = k * 10 ** rng.uniform(-2, 0.5)
        psi = ii * po + io * pi
        plant, g = SeaPlant(k, ja), CascadeGains(p_i=pi, i_i=ii, p_o=po, i_o=io)
        d4, d6 = coefficients_2_20(plant, g, p)
        for w in (0.3, 2.0, 11.0, 70.0, 400.0):
            s = 1j * w
            a = k * (ja * s**4 + pi * s**3 + (pi * po * p + ii) * s**2 + psi * p * s + ii * io * p)
            b = (ja * s**4 + pi * s**3 + (pi * po * k + k + ii) * s**2 + psi * k * s + ii * io * k) * s
            r = a.real * b.real + a.imag * b.imag
            scale = abs(a) * abs(b)
            assert d4 * w**4 + d6 * w**6 == pytest.approx(r, abs=1e-9 * scale)


def _onset(td, t=0.0):
    (lo, hi), = validate_gains(SeaPlant(), CascadeGains(td_s=td, t_s=t)).violation_intervals_rad_s
    assert hi == math.inf
    return lo


def test_sea_t2_t3_violation_onsets_of_spec_a3():
    # spec §4 A3 (inferred there): T_d = 5 ms -> Re Z < 0 above "~1.74e3" rad/s, minimum about
    # -9e-9 Nm s/rad near 2.1e3 rad/s; T_d = 1 ms -> above "~8.7e3" rad/s; the SEA-T3
    # break-and-non-passive set (T_d = 5 ms, T = 10 ms, D_o = 0) as T_d = 5 ms. The independent
    # loop solution puts the onsets at 1.687e3 and 8.43e3 rad/s, 3 % below the spec's rounded
    # values: the onset is checked against the loop solution, the spec values within 4 %.
    w = np.geomspace(1e2, 1e5, 200001)
    for td, t, spec_onset in ((0.005, 0.0, 1.74e3), (0.001, 0.0, 8.7e3), (0.005, 0.01, 1.74e3)):
        lo = _onset(td, t)
        z = H.loop_solve_z(w, k=155.0, ja=0.13, pi=5.0, ii=5 / 3, po=0.8, io=0.8 / 3, t=t, td=td)
        first_negative = w[np.argmax(z.real < 0)]
        assert lo == pytest.approx(first_negative, rel=1e-4)
        assert lo == pytest.approx(spec_onset, rel=0.04)
    rep = validate_gains(SeaPlant(), CascadeGains(td_s=0.005))
    assert rep.min_real_part == pytest.approx(-9e-9, rel=0.05)
    assert rep.min_real_part_frequency_rad_s == pytest.approx(2.1e3, rel=0.05)
