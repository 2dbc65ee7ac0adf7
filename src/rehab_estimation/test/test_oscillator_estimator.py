"""Movement estimator of report §3.2.1, Simulations 1-2 of §3.3, amplitude normalisation."""

import importlib
import math
import sys

import pytest

from rehab_estimation.core.movement_estimator import MovementEstimate, MovementEstimator, MovementEstimatorConfig

DT = 0.001  # control period (s), the node's 1 kHz joint-state rate


def simulate(cfg, angle, t_end_s, dt_s=DT, record_from_s=math.inf):
    """Feed angle(t) for t in [0, t_end_s]; return estimator and recorded (t, est)."""
    est = MovementEstimator(cfg)
    rec = []
    k = 0
    while k * dt_s <= t_end_s + 1e-9:
        t = k * dt_s
        e = est.step(angle(t), dt_s if k else 0.0)
        if t >= record_from_s:
            rec.append((t, e))
        k += 1
    return est, rec


def convergence_time(cfg, amp_rad, w_rad_s, t_end_s, f_tol=0.02, e_tol=0.05):
    """Last time the frequency (relative f_tol) or angle error (relative e_tol) was off."""
    est = MovementEstimator(cfg)
    last_bad = 0.0
    k = 0
    while k * DT <= t_end_s:
        t = k * DT
        e = est.step(amp_rad * math.sin(w_rad_s * t), DT if k else 0.0)
        off_f = abs(e.frequency_rad_s - w_rad_s) > f_tol * w_rad_s
        if off_f or abs(e.error_rad) > e_tol * amp_rad:
            last_bad = t
        k += 1
    return last_bad


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


A1 = math.pi / 2  # Simulation 1 amplitude (rad)
W1 = 2.0 * math.pi  # Simulation 1 frequency (rad/s)


@pytest.fixture(scope='module')
def sim1():
    # Report §3.3.1: theta = pi/2 sin(2 pi t), omega(0) = 7; record the last 5 s of 30 s.
    cfg = MovementEstimatorConfig(initial_frequency_rad_s=7.0)
    return simulate(cfg, lambda t: A1 * math.sin(W1 * t), 30.0, record_from_s=25.0)


def test_sim1_frequency_converges_within_25_s(sim1):
    _, rec = sim1
    assert all(abs(e.frequency_rad_s - W1) < 0.01 * W1 for _, e in rec)


def test_sim1_angle_error_vanishes(sim1):
    _, rec = sim1
    assert rms([A1 * math.sin(W1 * t) - e.angle_rad for t, e in rec]) < 0.005 * A1
    assert rms([e.error_rad for _, e in rec]) < 0.005 * A1
    assert max(abs(e.offset_rad) for _, e in rec) < 0.005


def test_sim1_velocity_and_acceleration_match_analytic_derivatives(sim1):
    # theta' = A w cos(w t), theta'' = -A w^2 sin(w t); this also checks the signs
    # that report eqs. (3.5)-(3.6) drop.
    _, rec = sim1
    v_err = [A1 * W1 * math.cos(W1 * t) - e.velocity_rad_s for t, e in rec]
    a_err = [-A1 * W1 ** 2 * math.sin(W1 * t) - e.acceleration_rad_s2 for t, e in rec]
    assert rms(v_err) < 0.01 * A1 * W1
    assert rms(a_err) < 0.01 * A1 * W1 ** 2


def test_sim1_phase_reconstructs_estimate(sim1):
    _, rec = sim1
    for _, e in rec[::97]:
        assert 0.0 <= e.phase_rad < 2.0 * math.pi
        r = e.angle_rad - e.offset_rad
        assert r == pytest.approx(e.amplitudes_rad[0] * math.cos(e.phase_rad), abs=0.01)


def test_sim1_with_report_code_parameters_converges_within_25_s():
    # The report's C code: eps = 1, gamma = 1, mu = 1, plain (un-normalised) rule; eta = 1
    # (the code does not state it).
    cfg = MovementEstimatorConfig(initial_frequency_rad_s=7.0, epsilon=1.0, gamma=1.0, eta=1.0,
                                  normalise_by_amplitude=False)
    assert convergence_time(cfg, A1, W1, 30.0) < 25.0


def test_sim2_readapts_when_frequency_halves():
    # Report §3.3.2: 2 pi rad/s for 40 s, then pi rad/s (phase-continuous), omega(0) = 7.
    def angle(t):
        phase = W1 * t if t < 40.0 else W1 * 40.0 + math.pi * (t - 40.0)
        return A1 * math.sin(phase)

    est = MovementEstimator(MovementEstimatorConfig(initial_frequency_rad_s=7.0))
    k = 0
    errs = []
    while k * DT <= 60.0:
        t = k * DT
        e = est.step(angle(t), DT if k else 0.0)
        if 35.0 <= t < 40.0:
            assert abs(e.frequency_rad_s - W1) < 0.01 * W1
        if t >= 55.0:
            assert abs(e.frequency_rad_s - math.pi) < 0.01 * math.pi
            errs.append(e.error_rad)
        k += 1
    assert rms(errs) < 0.005 * A1


KNEE_CASES = [  # (amplitude rad, frequency Hz, omega(0) / omega_true)
    (math.radians(20.0), 0.3, 1.5), (math.radians(20.0), 1.5, 0.6),
    (math.radians(90.0), 0.3, 0.6), (math.radians(90.0), 1.0, 1.5),
]


@pytest.mark.parametrize('amp, f_hz, ratio', KNEE_CASES)
def test_normalised_rule_converges_within_30_s_across_knee_range(amp, f_hz, ratio):
    w = 2.0 * math.pi * f_hz
    cfg = MovementEstimatorConfig(initial_frequency_rad_s=ratio * w)
    assert convergence_time(cfg, amp, w, 30.0) < 25.0  # converged and stayed for >= 5 s


def test_plain_rule_is_much_slower_for_small_movements():
    # Without normalisation F scales with the amplitude, so a +/-20 deg movement learns
    # its frequency several times slower than +/-90 deg (same eps, same omega error).
    w = 2.0 * math.pi * 0.3
    plain = MovementEstimatorConfig(initial_frequency_rad_s=0.6 * w, normalise_by_amplitude=False)
    t_small = convergence_time(plain, math.radians(20.0), w, 30.0)
    t_large = convergence_time(plain, math.radians(90.0), w, 30.0)
    assert t_small > 3.0 * t_large
    norm = MovementEstimatorConfig(initial_frequency_rad_s=0.6 * w)
    t_small_n = convergence_time(norm, math.radians(20.0), w, 30.0)
    assert t_small_n < 0.5 * t_small


def test_two_oscillators_learn_a_two_harmonic_movement():
    # n > 1: theta_hat = alpha_0 + sum alpha_i x_i (Fig. 2.5 pool + offset).
    w = 2.0 * math.pi * 0.8

    def angle(t):
        return 0.2 + 0.6 * math.sin(w * t) + 0.2 * math.sin(2.0 * w * t + 0.5)

    cfg = MovementEstimatorConfig(n_oscillators=2, initial_frequency_rad_s=0.85 * w)
    est, rec = simulate(cfg, angle, 40.0, record_from_s=35.0)
    e = est.last
    assert e.frequencies_rad_s == pytest.approx((w, 2.0 * w), rel=0.01)
    assert [abs(a) for a in e.amplitudes_rad] == pytest.approx([0.6, 0.2], abs=0.02)
    assert e.offset_rad == pytest.approx(0.2, abs=0.01)
    assert rms([angle(t) - r.angle_rad for t, r in rec]) < 0.01


def test_substeps_equal_fine_steps():
    # One 20 ms sample with 1 ms sub-steps == twenty 1 ms samples on the interpolated line.
    cfg = MovementEstimatorConfig(max_step_s=0.001)
    a, b = MovementEstimator(cfg), MovementEstimator(cfg)
    a.step(0.1, 0.001)
    b.step(0.1, 0.001)
    a.step(0.5, 0.02)
    for k in range(1, 21):
        b.step(0.1 + 0.4 * k / 20, 0.001)
    assert a.last.angle_rad == pytest.approx(b.last.angle_rad, abs=1e-12)
    assert a.last.frequency_rad_s == pytest.approx(b.last.frequency_rad_s, abs=1e-12)


def test_nan_angle_raises_and_keeps_state():
    est = MovementEstimator(MovementEstimatorConfig())
    before = est.step(0.3, DT)
    for bad in (float('nan'), float('inf')):
        with pytest.raises(ValueError):
            est.step(bad, DT)
    with pytest.raises(ValueError):
        est.step(0.3, float('nan'))
    assert est.last == before
    assert est.step(0.4, 0.0) is before  # dt <= 0 ignored
    assert est.step(0.4, -0.01) is before


def test_reset_forgets_learning():
    est = MovementEstimator(MovementEstimatorConfig(initial_frequency_rad_s=5.0))
    for k in range(2000):
        est.step(math.sin(3.0 * k * DT), DT)
    est.reset()
    e = est.last
    assert isinstance(e, MovementEstimate)
    got = (e.frequency_rad_s, e.offset_rad, e.amplitudes_rad, e.angle_rad)
    assert got == (5.0, 0.0, (0.0,), 0.0)


def test_core_imports_without_ros(monkeypatch):
    monkeypatch.setitem(sys.modules, 'rclpy', None)
    for name in list(sys.modules):
        if name.startswith('rehab_estimation.core'):
            monkeypatch.delitem(sys.modules, name)
    mod = importlib.import_module('rehab_estimation.core.movement_estimator')
    assert hasattr(mod, 'MovementEstimator')


@pytest.mark.parametrize('field, value', [
    ('n_oscillators', 0), ('n_oscillators', 1.5), ('n_oscillators', True),
    ('epsilon', 0.0), ('mu', -1.0), ('gamma', 0.0), ('eta', float('nan')),
    ('amplitude_floor_rad', 0.0), ('max_step_s', 0.0), ('coupling_tau', -0.1),
    ('frequency_min_rad_s', 0.0), ('frequency_max_rad_s', 0.1),
    ('initial_frequency_rad_s', 0.1), ('initial_frequency_rad_s', 100.0),
])
def test_config_rules(field, value):
    with pytest.raises(ValueError, match=field):
        MovementEstimatorConfig(**{field: value})


def test_config_rule_harmonics_fit_frequency_range():
    with pytest.raises(ValueError, match='frequency_max_rad_s'):
        MovementEstimatorConfig(n_oscillators=4, initial_frequency_rad_s=20.0)
