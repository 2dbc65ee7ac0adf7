"""StepGate: lockstep handshake, start-up re-sends, deadline misses and command latency."""
import pytest

from rehab_sim.core.step_gate import StepGate, StepGateConfig


def test_a_command_with_the_waited_stamp_releases_the_tick_and_is_timed():
    gate = StepGate(StepGateConfig(lockstep=True, timeout_s=0.5))
    gate.expect(1000, wall_s=10.0)
    assert not gate.on_command(999, wall_s=10.001)          # an older tick's answer
    assert gate.late_commands == 1
    assert gate.on_command(1000, wall_s=10.002)
    assert gate.latencies_s == [pytest.approx(0.002)]
    assert gate.poll(20.0) == ''                             # nothing is awaited any more


def test_start_up_resends_without_counting_misses_then_misses_count():
    gate = StepGate(StepGateConfig(lockstep=True, timeout_s=0.5, resend_period_s=0.1))
    gate.expect(0, wall_s=0.0)
    assert gate.poll(0.05) == '' and gate.poll(0.11) == 'resend' and gate.deadline_misses == 0
    assert gate.on_command(0, wall_s=0.2)
    gate.expect(1, wall_s=1.0)
    assert gate.poll(1.4) == '' and gate.poll(1.6) == 'miss' and gate.deadline_misses == 1


def test_real_time_measures_latency_but_never_waits():
    gate = StepGate(StepGateConfig(lockstep=False, timeout_s=0.05))
    gate.expect(5, wall_s=1.0)
    assert not gate.on_command(5, wall_s=1.003)
    assert gate.latency_percentiles_ms() == pytest.approx((3.0, 3.0))
    assert gate.poll(100.0) == ''
    assert gate.command_stale(None, 0) and gate.command_stale(0, 60_000_000) and not gate.command_stale(0, 10)


def test_config_rules():
    with pytest.raises(ValueError):
        StepGateConfig(timeout_s=0.0)
    with pytest.raises(ValueError):
        StepGateConfig(resend_period_s=-1.0)
