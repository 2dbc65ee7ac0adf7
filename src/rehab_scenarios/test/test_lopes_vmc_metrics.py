"""lopes_vmc step-height metric (pure arrays, no bag): strides, start-up skip, errors."""
import numpy as np
import pytest

from rehab_scenarios.lopes_metrics import step_height_metrics


def strides(n_strides=4, period_s=1.0, dt=1e-3):
    t = np.arange(0.0, n_strides * period_s, dt)
    phase = np.mod(2 * np.pi * t / period_s, 2 * np.pi)
    swing = np.maximum(0.0, np.sin(phase - np.pi))      # ankle lifts in the second half of the stride
    return t, phase, swing


def test_step_height_per_complete_stride_after_the_start():
    t, phase, swing = strides()
    normal = -0.80 + 0.10 * swing
    leg = -0.80 + 0.05 * swing
    leg[t < 1.0] += 0.2                                   # start-up transient: skipped
    m = step_height_metrics(t, leg, normal, phase, 1.0, 0.80)
    assert m['strides_analysed'] == 2                     # [1, 2) and [2, 3); [3, 4) has no closing heel strike
    assert m['step_height_m'] == pytest.approx(0.05, abs=1e-4)
    assert m['normal_step_height_m'] == pytest.approx(0.10, abs=1e-4)
    assert m['step_height_error_m'] == pytest.approx(0.05, abs=1e-4)
    assert m['stride_step_heights_m'] == pytest.approx([0.05, 0.05], abs=1e-4)
    assert m['ankle_height_rms_error_m'] > 0.0


def test_too_short_a_run_is_refused():
    t, phase, swing = strides(n_strides=2)
    with pytest.raises(ValueError, match='no complete stride'):
        step_height_metrics(t, swing, swing, phase, 0.5, 0.8)
