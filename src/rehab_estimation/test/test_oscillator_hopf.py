"""Single adaptive Hopf oscillator: report eqs. (2.1)-(2.3), Figs. 2.1-2.3."""

import math

import pytest

from rehab_estimation.core.hopf_oscillator import AdaptiveHopfOscillator, HopfOscillatorConfig, hopf_derivatives


def converge_time(osc, forcing, target, tol, dt, t_max, hold_s=30.0):
    """Time after which |omega - target| <= tol holds for hold_s (inf if never)."""
    t_enter = None
    k = 0
    while k * dt <= t_max:
        t = k * dt
        w = osc.step(forcing(t), dt if k else 0.0)
        if abs(w - target) <= tol:
            if t_enter is None:
                t_enter = t
            elif t - t_enter >= hold_s:
                return t_enter
        else:
            t_enter = None
        k += 1
    return math.inf


def test_derivatives_match_equations():
    # Independent evaluation of eqs. (2.1)-(2.3) at a hand-picked state.
    x, y, w, f, eps, mu, gam = 0.3, -0.4, 12.0, 0.7, 0.9, 1.0, 8.0
    r2 = 0.25
    dx, dy, dw = hopf_derivatives(x, y, w, f, eps, mu, gam)
    assert dx == pytest.approx(gam * (mu - r2) * x - w * y + eps * f)
    assert dy == pytest.approx(gam * (mu - r2) * y + w * x)
    assert dw == pytest.approx(-eps * f * y / 0.5)


def test_free_oscillator_follows_analytic_limit_cycle():
    # With F = 0 the solution from (1, 0) is x = cos(wt), y = sin(wt), omega constant.
    # Forward Euler at 1 kHz, w = 30, gamma = 1 would drift to r ~ 1.2 (module docstring).
    osc = AdaptiveHopfOscillator(HopfOscillatorConfig(gamma=1.0, initial_frequency_rad_s=30.0))
    dt = 0.001
    for k in range(1, 20001):
        osc.step(0.0, dt)
    t = 20000 * dt
    assert osc.x == pytest.approx(math.cos(30.0 * t), abs=1e-5)
    assert osc.y == pytest.approx(math.sin(30.0 * t), abs=1e-5)
    assert osc.omega_rad_s == 30.0


FIG_2_1_W0 = (5.0, 10.0, 20.0, 30.0, 35.0)


@pytest.fixture(scope='module')
def fig_2_1_times():
    """Fig. 2.1 runs: F = sin(20 t), eps = 1 (report default), gamma = 8, mu = 1.

    gamma, mu as in Righetti et al. 2006. Convergence: |omega - 20| <= 0.2 rad/s held
    for 30 s. Returns {omega(0): (convergence time s, final omega rad/s)}.
    """
    out = {}
    for w0 in FIG_2_1_W0:
        osc = AdaptiveHopfOscillator(HopfOscillatorConfig(epsilon=1.0, initial_frequency_rad_s=w0))
        t = converge_time(osc, lambda t: math.sin(20.0 * t), 20.0, 0.2, 0.005, 1800.0)
        out[w0] = (t, osc.omega_rad_s)
    return out


@pytest.mark.parametrize('w0', FIG_2_1_W0)
def test_fig_2_1_all_initial_frequencies_converge_to_20(fig_2_1_times, w0):
    # The slowest (w0 = 5) was measured at ~1474 s; the report's Fig. 2.1 gives no time axis.
    t, w_end = fig_2_1_times[w0]
    assert t < 1700.0
    assert abs(w_end - 20.0) < 0.2


def test_fig_2_1_convergence_time_grows_with_initial_mismatch(fig_2_1_times):
    t = {w0: v[0] for w0, v in fig_2_1_times.items()}
    assert t[20.0] < 30.0
    assert t[20.0] < t[30.0] < t[35.0]
    assert t[20.0] < t[10.0] < t[5.0]


def test_fig_2_2_larger_epsilon_converges_faster_as_one_over_epsilon_squared():
    # Fig. 2.2: F = sin(30 t), omega(0) = 35. Far from locking the averaged frequency
    # drift is O(eps^2) (Righetti et al. 2006), so T(eps) * eps^2 should be constant.
    times = []
    for eps in (0.2, 0.5, 0.8, 1.0):
        cfg = HopfOscillatorConfig(epsilon=eps, initial_frequency_rad_s=35.0)
        osc = AdaptiveHopfOscillator(cfg)
        times.append(converge_time(osc, lambda t: math.sin(30.0 * t), 30.0, 1.0, 0.01, 3200.0))
    assert times[0] > times[1] > times[2] > times[3]
    for eps, t in zip((0.2, 0.5, 0.8), times[:3]):
        assert t * eps ** 2 == pytest.approx(times[3], rel=0.2)


@pytest.mark.parametrize('w0, component', [(9.0, 10.0), (24.0, 25.0), (33.0, 32.0)])
def test_fig_2_3_single_oscillator_locks_to_nearest_component(w0, component):
    # Fig. 2.3: F = sin 10t + cos 25t + sin 32t; omega(0) picks the component learned.
    osc = AdaptiveHopfOscillator(HopfOscillatorConfig(initial_frequency_rad_s=w0))

    def forcing(t):
        return math.sin(10.0 * t) + math.cos(25.0 * t) + math.sin(32.0 * t)

    t = converge_time(osc, forcing, component, 0.3, 0.005, 200.0, hold_s=20.0)
    assert t < 150.0


def test_frequency_is_clamped_to_range():
    cfg = HopfOscillatorConfig(initial_frequency_rad_s=5.0, frequency_min_rad_s=4.0,
                               frequency_max_rad_s=6.0, epsilon=1.0)
    osc = AdaptiveHopfOscillator(cfg)
    for k in range(20000):
        w = osc.step(math.sin(1.0 * k * 0.005), 0.005)  # target 1 rad/s is below the range
        assert 4.0 <= w <= 6.0
    assert w == pytest.approx(4.0, abs=0.3)


def test_zero_radius_is_finite_and_recovers():
    osc = AdaptiveHopfOscillator(HopfOscillatorConfig())
    osc.x, osc.y = 0.0, 0.0
    osc.step(0.1, 0.001)
    for _ in range(3000):
        osc.step(0.0, 0.001)
    assert math.isfinite(osc.omega_rad_s)
    assert math.hypot(osc.x, osc.y) == pytest.approx(1.0, abs=1e-3)


def test_bad_input_raises_and_keeps_state():
    osc = AdaptiveHopfOscillator(HopfOscillatorConfig())
    osc.step(0.5, 0.001)
    before = (osc.x, osc.y, osc.omega_rad_s)
    with pytest.raises(ValueError):
        osc.step(float('nan'), 0.001)
    with pytest.raises(ValueError):
        osc.step(0.5, float('inf'))
    assert osc.step(0.5, 0.0) == before[2]
    osc.step(0.5, -1.0)
    assert (osc.x, osc.y, osc.omega_rad_s) == before


def test_reset_restores_initial_state():
    osc = AdaptiveHopfOscillator(HopfOscillatorConfig(initial_frequency_rad_s=12.0))
    for k in range(100):
        osc.step(math.sin(k * 0.01), 0.01)
    osc.reset()
    assert (osc.x, osc.y, osc.omega_rad_s) == (1.0, 0.0, 12.0)


@pytest.mark.parametrize('field, value', [
    ('epsilon', 0.0), ('epsilon', float('nan')), ('mu', -1.0), ('gamma', 0.0),
    ('max_step_s', 0.0), ('frequency_min_rad_s', 0.0), ('frequency_max_rad_s', 0.05),
    ('initial_frequency_rad_s', 200.0), ('initial_frequency_rad_s', 0.01),
])
def test_config_rules(field, value):
    with pytest.raises(ValueError, match=field):
        HopfOscillatorConfig(**{field: value})
