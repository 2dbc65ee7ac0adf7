"""knee_assist metrics on synthetic series with known answers (no ROS, no bag)."""
import math

import numpy as np
import pytest

from rehab_scenarios.knee_metrics import KneeSeries, convergence_time, knee_metrics


def series(t_end=10.0, dt=0.001):
    t = np.arange(0.0, t_end + dt / 2, dt)
    omega_true = np.full_like(t, 2.0 * math.pi)
    learned = omega_true * (1.0 + 0.5 * np.exp(-t))              # within 5 % once 0.5 e^-t <= 0.05
    angle = 0.4 * np.sin(omega_true * t)
    estimate = angle + 0.01                                       # constant 0.01 rad estimation error
    human = 2.0 * np.sin(omega_true * t)                          # RMS sqrt(2)
    force = np.where(t > 0.79 * t_end, 3.0, 100.0)                # only the last 20 % counts
    return KneeSeries(t, angle, force, t, human, omega_true, t, learned, estimate, t,
                      0.5 * human, human)


def test_metrics_match_their_definitions():
    m = knee_metrics(series())
    assert m['oscillator_convergence_time_s'] == pytest.approx(math.log(10.0), abs=2e-3)
    assert m['oscillator_final_frequency_rad_s'] == pytest.approx(2 * math.pi, rel=1e-4)
    assert m['angle_estimate_rms_error_rad'] == pytest.approx(0.01, rel=1e-9)
    assert m['human_torque_rms_nm'] == pytest.approx(math.sqrt(2.0), rel=1e-2)
    assert m['interaction_force_rms_n'] == pytest.approx(3.0)
    assert m['duration_s'] == pytest.approx(10.0)


def test_convergence_is_null_when_the_band_is_left_at_the_end():
    t = np.linspace(0.0, 1.0, 11)
    assert convergence_time(t, np.ones(11) * 2.0, np.ones(11)) is None
    assert convergence_time(t, np.ones(11), np.ones(11)) == 0.0


def test_an_empty_session_is_an_error():
    empty = np.zeros(0)
    with pytest.raises(ValueError):
        knee_metrics(KneeSeries(*([empty] * 12)))


def test_bag_series_are_put_in_stamp_order_and_repeats_dropped():
    from rehab_scenarios.knee_bag import dedup_stamps
    # the first state re-sent, and delivered to the recorder after later ones
    t = np.array([0.001, 0.002, 0.0, 0.0, 0.003])
    v = np.array([1.0, 2.0, 0.5, 0.5, 3.0])
    w = -v
    t_out, v_out, w_out = dedup_stamps(t, v, w)
    assert t_out.tolist() == [0.0, 0.001, 0.002, 0.003] and v_out.tolist() == [0.5, 1.0, 2.0, 3.0]
    assert w_out.tolist() == [-0.5, -1.0, -2.0, -3.0]
    assert [x.tolist() for x in dedup_stamps(np.zeros(0), np.zeros(0))] == [[], []]
