"""LOPES scenario definitions and metrics on synthetic series (no bag, no ROS graph)."""
import math

import numpy as np
import pytest

from rehab_scenarios import report
from rehab_scenarios.lopes_metrics import bandwidth_metrics, command_rate_metrics, envelope_metrics, torque_metrics
from rehab_scenarios.lopes_plots import plot_bandwidth, plot_impedance, plot_zero_torque
from rehab_scenarios.lopes_report import LOPES_ANALYSES, LOPES_HEADLINES
from rehab_scenarios.lopes_scenarios import LOPES_SCENARIOS, MULTISINE
from rehab_scenarios.scenarios import SCENARIOS


def test_scenarios_registered_with_analyses():
    names = {s.name for s in LOPES_SCENARIOS}
    assert {'sea_bandwidth', 'lopes_zero_torque', 'lopes_impedance'} <= names
    assert all(s.analysis in LOPES_ANALYSES and s.simulator == 'lopes_sim' for s in LOPES_SCENARIOS)
    assert all(s.duration_s <= 4.0 for s in LOPES_SCENARIOS)   # RTF ~0.25 here


def test_bandwidth_metrics_of_a_known_second_order_response(tmp_path):
    # H(s) = w0^2 / (s^2 + 2 z w0 s + w0^2), z = 1/sqrt(2): |H| = -3 dB exactly at w0, phase -90 deg
    f0, dt = 14.0, 1e-3
    freqs = np.arange(1.0, 31.0)
    t = np.arange(3000) * dt
    w = 2 * np.pi * freqs
    h = (2 * np.pi * f0) ** 2 / ((1j * w) ** 2 + math.sqrt(2) * 2 * np.pi * f0 * 1j * w + (2 * np.pi * f0) ** 2)
    u = np.sin(np.outer(t, w)).sum(axis=1)
    y = (np.abs(h) * np.sin(np.outer(t, w) + np.angle(h))).sum(axis=1)
    m = bandwidth_metrics(t, u, y, freqs, MULTISINE['period_s'], 1.0)
    assert m['bandwidth_hz'] == pytest.approx(f0, abs=0.2) and m['phase_at_bandwidth_deg'] == pytest.approx(-90, abs=3)
    assert m['frf_periods'] == 2
    assert plot_bandwidth(m, tmp_path).stat().st_size > 0


def test_torque_and_envelope_metrics(tmp_path):
    tau = np.column_stack([np.full(100, -2.0), np.linspace(0, 1, 100)])
    m = torque_metrics(['a', 'b'], tau)
    assert m['interaction_torque_peak_nm.a'] == 2.0 and m['interaction_torque_rms_nm.a'] == 2.0
    t = np.arange(3000) * 1e-3
    for rate, grows in ((-1.5, False), (1.0, True)):
        e = envelope_metrics(t, 0.05 * np.exp(rate * t) * np.sin(2 * np.pi * 4 * t), 0.5)
        assert e['oscillation_grows'] is grows and e['oscillation_growth_rate_1_s'] == pytest.approx(rate, abs=0.3)
        assert e['oscillation_envelope_ratio'] == pytest.approx(
            e['oscillation_peak_late_rad'] / e['oscillation_peak_first_rad'])
    assert torque_metrics(['p'], tau[:, :1], 'pelvis_spring_force', 'n')['pelvis_spring_force_peak_n.p'] == 2.0
    q = 0.05 * np.sin(2 * np.pi * 4 * t)
    assert plot_impedance(t, q, 0 * q, 'knee', 213.0, 193.75, tmp_path).name == 'impedance_above.png'
    assert plot_zero_torque(t[:100], tau, ['a', 'b'], tmp_path, t[:100], tau).is_file()


def test_command_rate_counts_one_answer_per_1_ms_state():
    # spec SEA-C3: states every 1 ms from 0 to 2.5 s (2501), each answered once with its stamp
    states = np.arange(2501, dtype=np.int64) * 1_000_000
    m = command_rate_metrics(np.concatenate([states[:1], states]), states)   # first state re-sent: one tick
    assert m == {'command_rate_hz': 1000.0, 'commands_missing': 0, 'commands_unmatched': 0,
                 'commands_duplicated': 0, 'commands_resent': 0, 'commands_per_simulated_second': [1000, 1000]}
    # one tick skipped, one answered twice, one command with a stamp no state had
    commands = np.concatenate([np.delete(states, 1700), states[5:6], [states[-1] + 500_000]])
    m = command_rate_metrics(states, commands)
    assert (m['commands_missing'], m['commands_duplicated'], m['commands_unmatched']) == (1, 1, 1)
    assert m['commands_per_simulated_second'] == [1000, 999]
    assert m['command_rate_hz'] == pytest.approx(2499 / 2.5)
    assert command_rate_metrics(states, states[:0])['command_rate_hz'] is None
    # with payloads: a byte-identical second answer is a re-sent one, a different one a duplicate
    commands = np.concatenate([states, states[:2]])
    payloads = [b'cmd%d' % k for k in range(states.size)] + [b'cmd0', b'other']
    m = command_rate_metrics(states, commands, payloads)
    assert (m['commands_resent'], m['commands_duplicated']) == (1, 1)


def test_headline_prints_the_scenarios_own_metrics(tmp_path, monkeypatch, capsys):
    assert set(report.HEADLINES) == set(report.ANALYSES)
    assert all(report.HEADLINES[s.analysis] for s in SCENARIOS.values())
    fake = {'bandwidth_hz': 14.81, 'phase_at_bandwidth_deg': -116.2, 'bandwidth_drop_hz': -0.21,
            'command_rate_hz': 1000.0, 'commands_missing': 0, 'deadline_misses': 0, 'real_time_factor': 0.25,
            'command_latency_median_ms': 1.9, 'command_latency_p99_ms': 4.8, 'human_torque_rms_nm': 3.0}
    monkeypatch.setitem(report.ANALYSES, 'sea_bandwidth', lambda bag, plots, wall_s: dict(fake))
    assert report.write_report(SCENARIOS['sea_bandwidth'], tmp_path, 1.0) == 0
    printed = {line.split()[0]: line.split()[1] for line in capsys.readouterr().out.splitlines()
               if line.startswith('  ')}
    assert list(printed) == list(LOPES_HEADLINES['sea_bandwidth'])     # not the knee keys
    assert printed['bandwidth_hz'] == '14.81' and printed['commands_missing'] == '0'
    assert 'human_torque_rms_nm' not in printed and 'oscillator_final_frequency_rad_s' not in printed
    zero = report.headline('lopes_zero_torque', {'interaction_torque_peak_nm.left_knee_flexion': 7.61})
    assert ['interaction_torque_peak_nm.left_knee_flexion', '7.61'] in [line.split() for line in zero]
    assert report.headline('knee_assist', {})[0].split() == ['oscillator_final_frequency_rad_s', 'None']
