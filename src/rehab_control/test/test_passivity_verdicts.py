"""Exact passivity verdicts: spec SEA-A3..A6, SEA-T1..T6, random and ~1e-9|Z| cross-checks."""
import importlib.util
import math
import pathlib

import numpy as np
import pytest

from rehab_control.core import exact_poly as ep
from rehab_control.core.passivity import exact_stiffness_bound, validate_gains
from rehab_control.core.passivity_formulas import (
    coefficients_2_10,
    coefficients_2_20,
    hurwitz_2_18,
    simple_rules_2_11,
    stiffness_bound_2_21,
    sufficient_passive_2_10,
)
from rehab_control.core.sea_linear import CascadeGains, SeaPlant, characteristic_polynomial

_spec = importlib.util.spec_from_file_location(
    "passivity_helpers", pathlib.Path(__file__).with_name("passivity_helpers.py"))
H = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(H)

K, JA = 155.0, 0.13
PL = SeaPlant()


def _g(pi=5.0, ii=5 / 3, po=0.8, io=0.8 / 3, do=0.0, t=0.0, td=0.0):
    return CascadeGains(p_i=pi, i_i=ii, p_o=po, i_o=io, d_o=do, t_s=t, td_s=td)


def _kw(g, plant=PL):
    return dict(k=plant.stiffness_nm_rad, ja=plant.motor_inertia_kg_m2, pi=g.p_i, ii=g.i_i,
                po=g.p_o, io=g.i_o, do=g.d_o, t=g.t_s, td=g.td_s, v=plant.friction_nm_s_rad)


def _re_norm(w, g, plant=PL, p=0.0):
    z = H.loop_solve_z(w, **_kw(g, plant), p=p)
    return z.real / np.abs(z)


def test_sea_t1_lopes_force_loop_stable_and_passive():
    g = _g()
    a, b, c, d = coefficients_2_10(PL, g)
    assert a == 0 and b == 0 and c > 0 and d > 0
    assert sufficient_passive_2_10(PL, g)
    r = validate_gains(PL, g)
    assert r.stable and r.passive and r.violation_frequency_rad_s is None
    assert r.reason == "passive" and r.violation_intervals_rad_s == ()


def test_sea_t2_encoder_delay_breaks_passivity_at_high_frequency():
    g = _g(td=0.005)
    r = validate_gains(PL, g)
    assert r.stable and not r.passive
    # independent: with T = D_o = 0, (2.10) is r w^2 (b w^4 + c w^2 + d), b < 0
    _, b, c, d = coefficients_2_10(PL, g)
    assert b == pytest.approx(-K**2 * JA * 0.005**2 * (5 / 3 * 0.8 + 0.8 / 3 * 5))
    x0 = (-c - math.sqrt(c * c - 4 * b * d)) / (2 * b)
    (lo, hi), = r.violation_intervals_rad_s
    assert lo == pytest.approx(math.sqrt(x0), rel=1e-9) and hi == math.inf
    assert 1.6e3 < lo < 1.8e3
    assert r.min_real_part == pytest.approx(-9e-9, rel=0.05)          # spec A3
    assert 1.9e3 < r.min_real_part_frequency_rad_s < 2.2e3
    assert _re_norm(r.violation_frequency_rad_s, g)[0] == pytest.approx(-r.violation_size, rel=1e-4)
    assert validate_gains(PL, _g(td=0.005, ii=0.0, io=0.0)).passive
    assert validate_gains(PL, _g(td=0.005, do=0.05, t=0.01)).passive


def test_sea_t3_rules_2_11_and_exact_verdict_kept_apart():
    g = _g(td=0.005, t=0.01)                                   # breaks D_o > 4 T^2 P_o
    rules = simple_rules_2_11(PL, g)
    assert rules.do_gt_4t2po is False and rules.premise_td_lt_t and not rules.all_hold
    assert coefficients_2_10(PL, g)[0] < 0 and not validate_gains(PL, g).passive
    for g2 in (_g(ii=3.0), _g(pi=0.1, ii=0.1 / 3)):            # break (2.11), still passive
        assert not simple_rules_2_11(PL, g2).all_hold
        rep = validate_gains(PL, g2)
        assert rep.passive and not rep.rules_2_11.all_hold
    r0 = simple_rules_2_11(PL, _g())
    assert r0.do_gt_4t2po is None and r0.premise_td_lt_t is None and r0.all_hold


def test_exact_verdict_flips_where_seed_coefficient_a_changes_sign():
    # (2.10): a = K^2 J_A T_d^2 [D_o (P_i - T I_i) - T^2 psi] -> threshold D_o* below
    td, t = 0.005, 0.01
    psi = 5 / 3 * 0.8 + 0.8 / 3 * 5
    d_star = t**2 * psi / (5 - t * 5 / 3)
    assert not validate_gains(PL, _g(td=td, t=t, do=d_star * (1 - 1e-6))).passive
    assert validate_gains(PL, _g(td=td, t=t, do=d_star * (1 + 1e-6))).passive


def test_sea_t4_impedance_loop_without_integrators():
    g = _g(ii=0.0, io=0.0)
    assert validate_gains(PL, g, 190.0).passive
    r = validate_gains(PL, g, 200.0)
    assert not r.passive and r.min_real_part == pytest.approx(-0.139, abs=2e-3)
    assert not validate_gains(PL, g, 194.0).passive
    bound = K * (1 + 4.0) / 4.0
    assert bound == 193.75 and stiffness_bound_2_21(PL, g) == bound
    assert exact_stiffness_bound(PL, g) == pytest.approx(bound, rel=1e-10)
    assert bound * 4.0 / 5.0 == pytest.approx(K)               # K_disp at the bound (2.17)
    d4, d6 = coefficients_2_20(PL, g, bound)
    assert d4 == 0 and d6 == pytest.approx(0, abs=1e-9)


def test_sea_t5_impedance_loop_with_integrators():
    g = _g()
    psi = 5 / 3 * 0.8 + 0.8 / 3 * 5
    bound = K * (5 / 3)**2 * 0.8 / ((5 / 3)**2 * 0.8 + psi * K)
    assert bound == pytest.approx(0.829, abs=1e-3)
    assert stiffness_bound_2_21(PL, g) == pytest.approx(bound, rel=1e-12)
    assert exact_stiffness_bound(PL, g) == pytest.approx(bound, rel=1e-9)
    r = validate_gains(PL, g, 155.0)
    assert not r.passive and r.stable
    (lo, hi), = r.violation_intervals_rad_s
    d4, d6 = coefficients_2_20(PL, g, 155.0)                   # R = d4 w^4 + d6 w^6
    assert lo == 0.0 and hi == pytest.approx(math.sqrt(-d4 / d6), rel=1e-9)
    assert hi == pytest.approx(9.09, abs=0.01)
    assert _re_norm([0.5 * hi, 2 * hi], g, p=155.0)[0] < 0 < _re_norm([2 * hi], g, p=155.0)[0]
    # friction v = 4 tightens the bound (spec §2.7: ~0.166)
    assert exact_stiffness_bound(SeaPlant(friction_nm_s_rad=4.0), g) == pytest.approx(0.166, abs=1e-3)


@pytest.mark.parametrize("p", [0.5, 100.0, 193.0, 200.0])
def test_sea_t6_load_inertia_leaves_verdict_unchanged(p):
    g = _g(ii=0.0, io=0.0) if p > 1 else _g()
    base = validate_gains(PL, g, p)
    for je in (0.05, 1.0):
        r = validate_gains(SeaPlant(load_inertia_kg_m2=je), g, p)
        assert r.passive == base.passive
        assert r.violation_intervals_rad_s == base.violation_intervals_rad_s


def test_hurwitz_2_18_agrees_with_exact_routh_for_random_gains():
    rng = np.random.default_rng(4)
    agree = 0
    for _ in range(200):
        pi, po = 10 ** rng.uniform(-2, 1.5), 10 ** rng.uniform(-2, 1)
        g = _g(pi=pi, po=po, ii=pi * 10 ** rng.uniform(-2, 1.5), io=po * 10 ** rng.uniform(-2, 1.5))
        lhs = hurwitz_2_18(PL, g)
        if abs(lhs) < 1e-9 * (abs(g.p_i * g.p_o * g.i_i**2) + 1):
            continue
        assert ep.is_hurwitz(characteristic_polynomial(PL, g)) == (lhs > 0)
        agree += 1
    assert agree > 150


def test_exact_bound_equals_d4_d6_bound_for_random_gains():
    rng = np.random.default_rng(7)
    for _ in range(15):
        pi, po = 10 ** rng.uniform(-0.5, 1.5), 10 ** rng.uniform(-1.5, 0.5)
        g = _g(pi=pi, po=po, ii=0.4 * pi * rng.uniform(), io=0.4 * po * rng.uniform())
        ps = g.i_i * po + g.i_o * pi
        b4 = K * g.i_i**2 * po / (g.i_i**2 * po + ps * K)             # d4 >= 0
        lead = pi**2 * po - ps * JA                                     # d6 >= 0
        b6 = K + pi * K / lead if lead > 0 else math.inf
        assert exact_stiffness_bound(PL, g) == pytest.approx(min(b4, b6), rel=1e-9)


def test_random_gain_sets_agree_with_independent_loop_solution():
    rng = np.random.default_rng(11)
    w = np.geomspace(1e-3, 1e6, 6000)
    seen = {True: 0, False: 0}
    for _ in range(40):
        pl = SeaPlant(10 ** rng.uniform(1, 3.5), 10 ** rng.uniform(-2, 0), rng.choice([0, 2.0]))
        pi, po = 10 ** rng.uniform(-1.5, 1.5), 10 ** rng.uniform(-1.5, 0.5)
        t = rng.choice([0, 10 ** rng.uniform(-3, -1.5)])
        g = _g(pi=pi, po=po, ii=pi * rng.uniform(0, 1.2), io=po * rng.uniform(0, 1.2),
               t=t, td=rng.choice([0, 10 ** rng.uniform(-4, -2.5)]),
               do=rng.choice([0, 10 ** rng.uniform(-4, -1)]))
        p = None if rng.uniform() < 0.5 else float(pl.stiffness_nm_rad * 10 ** rng.uniform(-3, 0.5))
        r = validate_gains(pl, g, p)
        eig = np.linalg.eigvals(H.state_matrix(**_kw(g, pl)))
        assert r.stable == bool(np.max(eig.real) < 0)
        if not r.stable:
            continue
        rn = _re_norm(w, g, pl, p or 0.0)
        if r.passive:
            assert rn.min() > -1e-11
        else:
            w0 = r.violation_frequency_rad_s
            assert _re_norm(w0, g, pl, p or 0.0)[0] == pytest.approx(-r.violation_size, rel=1e-3)
            for lo, hi in r.violation_intervals_rad_s:
                inside = (w > lo * 1.001) & (w < hi / 1.001)
                assert np.all(rn[inside] < 1e-12)
        seen[r.passive] += 1
    assert seen[True] >= 5 and seen[False] >= 5


@pytest.mark.parametrize("eps", [1e-9, 1e-12])
def test_tiny_violation_above_2_22_bound_is_detected(eps):
    g = _g(ii=0.0, io=0.0)
    r = validate_gains(PL, g, 193.75 * (1 + eps))
    assert not r.passive
    # independent size: Re Z/|Z| from the loop solution at the reported frequency
    w0 = r.violation_frequency_rad_s
    ref = _re_norm(w0, g, p=193.75 * (1 + eps))[0]
    assert ref < 0 and r.violation_size == pytest.approx(-ref, rel=1e-2)
    assert 0.1 * eps < r.violation_size < 10 * eps
    assert validate_gains(PL, g, 193.75 * (1 - eps)).passive
    # float 0.8 is 0.8000000000000000444: the exact bound is just below 193.75
    assert not validate_gains(PL, g, 193.75).passive
    g_exact = _g(pi=8.0, po=0.5, ii=0.0, io=0.0)                  # P_i P_o = 4 exactly
    assert validate_gains(PL, g_exact, 193.75).passive             # R == 0: lossless, PR
    assert not validate_gains(PL, g_exact, float(np.nextafter(193.75, 1e3))).passive


def test_tiny_finite_interval_violation_with_integrators():
    g = _g()
    pb = stiffness_bound_2_21(PL, g)
    r = validate_gains(PL, g, pb * (1 + 1e-7))
    assert not r.passive
    (lo, hi), = r.violation_intervals_rad_s
    assert lo == 0 and 0 < hi < 0.1
    ref = _re_norm([0.5 * hi, 2 * hi], g, p=pb * (1 + 1e-7))
    assert ref[0] < 0 < ref[1] and -ref[0] < 1e-6
    assert validate_gains(PL, g, pb * (1 - 1e-7)).passive


def test_unstable_gains_reported_and_rejected():
    g = _g(pi=0.01, ii=5.0, po=5.0, io=50.0)
    assert hurwitz_2_18(PL, g) < 0
    r = validate_gains(PL, g)
    assert not r.stable and not r.passive and "stable" in r.reason
    assert r.stiffness_bound_nm_rad is None
    d = r.to_dict()
    assert d["passive"] is False and d["stiffness_bound_nm_rad"] is None


def test_sturm_sign_test_handles_touching_and_crossing_roots():
    from rehab_control.core.passivity import negative_intervals, nonnegative_on_positive_axis
    touch = ep.mul(ep.poly([-1, 1]), ep.poly([-1, 1]), ep.poly([2, 1]))      # (x-1)^2 (x+2)
    assert nonnegative_on_positive_axis(touch) and negative_intervals(touch) == ()
    cross = ep.mul(ep.poly([-1, 1]), ep.poly([-4, 1]), ep.poly([0, 1]))      # x (x-1)(x-4)
    assert not nonnegative_on_positive_axis(cross)
    assert negative_intervals(cross)[0] == pytest.approx((1.0, 4.0))
    assert len(negative_intervals(cross)) == 1
    tiny = ep.add(touch, ep.poly([0, -1e-12]))                              # dips below 0 near 1
    (lo, hi), = negative_intervals(tiny)
    assert lo < 1 < hi and hi - lo < 1e-5
