"""Pool of coupled adaptive oscillators, report Fig. 2.5."""

import math

import pytest

from rehab_estimation.core.oscillator_pool import AdaptiveOscillatorPool, OscillatorPoolConfig, hopf_phase


def teach(t):
    """Report §2.3.2 teaching signal."""
    return math.sin(10.0 * t) + math.cos(25.0 * t) + math.sin(32.0 * t)


def run_pool(cfg, t_end_s, dt_s=0.005):
    pool = AdaptiveOscillatorPool(cfg)
    err2 = 0.0
    n_err = 0
    k = 0
    while k * dt_s <= t_end_s:
        t = k * dt_s
        pool.step(teach(t), dt_s if k else 0.0)
        if t > t_end_s - 5.0:
            err2 += (teach(t) - pool.learned()) ** 2
            n_err += 1
        k += 1
    return pool, math.sqrt(err2 / n_err)


@pytest.fixture(scope='module')
def learned_pool():
    # eps = 0.9, eta = 0.5, gamma = 8, mu = 1 as in Righetti/Buchli; omega(0) = 8, 22, 35.
    cfg = OscillatorPoolConfig(initial_frequencies_rad_s=(8.0, 22.0, 35.0))
    return run_pool(cfg, 150.0)


def test_pool_recovers_all_three_frequencies(learned_pool):
    pool, _ = learned_pool
    assert sorted(pool.frequencies_rad_s()) == pytest.approx([10.0, 25.0, 32.0], abs=0.05)


def test_pool_recovers_unit_amplitudes(learned_pool):
    # Each component has amplitude 1 and the limit cycle radius is sqrt(mu) = 1,
    # so alpha_i -> 1 (Fourier-like decomposition, report §2.4).
    pool, _ = learned_pool
    assert [abs(a) for a in pool.amplitudes()] == pytest.approx([1.0, 1.0, 1.0], abs=0.03)


def test_pool_reproduces_teaching_signal(learned_pool):
    _, rms = learned_pool
    # sum of three unit sines has RMS sqrt(1.5) = 1.22; residual must be tiny.
    assert rms < 0.03


def test_pool_with_phase_coupling_still_learns():
    cfg = OscillatorPoolConfig(initial_frequencies_rad_s=(8.0, 22.0, 35.0), coupling_tau=1.0)
    pool, rms = run_pool(cfg, 120.0)
    assert sorted(pool.frequencies_rad_s()) == pytest.approx([10.0, 25.0, 32.0], abs=0.1)
    assert rms < 0.1


def test_harmonic_pool_keeps_integer_frequency_ratios():
    cfg = OscillatorPoolConfig(initial_frequencies_rad_s=(4.0, 9.0, 11.0), harmonic=True)
    pool = AdaptiveOscillatorPool(cfg)
    assert pool.frequencies_rad_s() == (4.0, 8.0, 12.0)
    for k in range(2000):
        t = k * 0.005
        pool.step(math.sin(5.0 * t) + 0.5 * math.sin(10.0 * t), 0.005)
    w = pool.frequencies_rad_s()
    assert w[0] != 4.0
    assert w[1] == pytest.approx(2.0 * w[0], rel=1e-12)
    assert w[2] == pytest.approx(3.0 * w[0], rel=1e-12)


@pytest.mark.parametrize('angle', [0.0, 0.5, 1.4, 2.0, 3.0, -0.5, -1.4, -2.0, -3.0])
def test_phase_definition_is_quarter_turn_ahead_of_atan2(angle):
    # theta = sgn(x) acos(-y / r) equals atan2(y, x) + pi/2, wrapped to (-pi, pi].
    x, y = 2.0 * math.cos(angle), 2.0 * math.sin(angle)
    expected = math.atan2(math.sin(angle + math.pi / 2), math.cos(angle + math.pi / 2))
    assert hopf_phase(x, y) == pytest.approx(expected, abs=1e-9)


def test_offset_learning_uses_half_rate():
    # alpha_off' = (eta / 2) F (report eq. (3.2)); with a constant teaching signal c and
    # only the offset term active at t = 0, the initial rate is eta c / 2.
    cfg = OscillatorPoolConfig(initial_frequencies_rad_s=(5.0,), eta=0.4, learn_offset=True)
    pool = AdaptiveOscillatorPool(cfg)
    pool.step(2.0, 0.0)
    pool.step(2.0, 1e-4)
    # alpha_1 x also grows at eta x F, with x = 1: theta_hat rate = eta c (1/2 + 1).
    assert pool.offset() == pytest.approx(0.5 * 0.4 * 2.0 * 1e-4, rel=1e-3)
    assert pool.amplitudes()[0] == pytest.approx(0.4 * 2.0 * 1e-4, rel=1e-3)


def test_nonfinite_input_raises_and_keeps_state():
    pool = AdaptiveOscillatorPool(OscillatorPoolConfig())
    pool.step(0.3, 0.001)
    before = list(pool.state)
    with pytest.raises(ValueError):
        pool.step(float('nan'), 0.001)
    pool.step(0.3, 0.0)
    assert pool.state == before


@pytest.mark.parametrize('field, value', [
    ('initial_frequencies_rad_s', ()), ('initial_frequencies_rad_s', (5.0, 500.0)),
    ('epsilon', 0.0), ('mu', 0.0), ('gamma', -1.0), ('eta', 0.0),
    ('amplitude_floor', 0.0), ('max_step_s', -0.1), ('coupling_tau', -1.0),
    ('frequency_min_rad_s', -1.0), ('frequency_max_rad_s', 0.05),
])
def test_config_rules(field, value):
    with pytest.raises(ValueError, match=field):
        OscillatorPoolConfig(**{field: value})
