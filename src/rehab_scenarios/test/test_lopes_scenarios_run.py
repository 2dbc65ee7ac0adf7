"""The LOPES scenarios end to end (real processes, lockstep; ~3-4 min wall here at RTF 0.1-0.25).

- sea_bandwidth (spec SEA-T7): restrained joint, thesis gains, v = 4 Nm/(rad/s): 14.6 +- 1.5 Hz,
  -111 +- 10 deg.
- lopes_impedance / lopes_impedance_above (spec SEA-T9): after a 0.05 rad step the deviation
  decays below the 193.75 Nm/rad bound and grows above it (envelope of the last third vs the
  first 0.1 s after the step).
- lopes_zero_torque (thesis §2.4.1): the wearer walks, every SEA in zero-torque mode; peak spring
  (interaction) torques in a sane band (thesis hardware: ~5 Nm).
Every run (spec SEA-C3): each recorded state has exactly one command with its stamp, so the
controller ran at exactly 1000 Hz of simulated time and every whole simulated second holds 1000.
Durations are cut to 2.5 simulated seconds where the scenario allows it.
"""
import json

import pytest

from rehab_common.testing.ros_graph import isolated_domain
from rehab_scenarios.lopes_report import LEG_JOINTS
from rehab_scenarios.report import HEADLINES
from rehab_scenarios.runner import main
from rehab_scenarios.scenarios import SCENARIOS
from rehab_session.analysis.outside_readers import read_everywhere


def run(name, tmp_path, monkeypatch, duration=None):
    monkeypatch.setenv('ROS_DOMAIN_ID', isolated_domain())
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    args = [name, '--out', str(tmp_path / name)] + (['--duration', str(duration)] if duration else [])
    assert main(args) == 0
    assert read_everywhere(tmp_path / name / 'bag')  # rosbags, mcap-ros2-support, Go mcap_check, doctor
    return json.loads((tmp_path / name / 'metrics.json').read_text()), tmp_path / name / 'plots'


def assert_one_command_per_tick(m):
    # spec SEA-C3: the controller answers every 1 ms state once, with its stamp (lockstep key)
    assert m['command_rate_hz'] == pytest.approx(1000.0, rel=1e-9), m['command_rate_hz']
    assert (m['commands_missing'], m['commands_unmatched'], m['commands_duplicated']) == (0, 0, 0), m
    assert m['commands_per_simulated_second'] and set(m['commands_per_simulated_second']) == {1000}, m
    # and the headline scripts/scenario prints names metrics this scenario's analysis produced
    analysis = SCENARIOS[m['scenario']].analysis
    assert all(m.get(k) is not None for k in HEADLINES[analysis]), [k for k in HEADLINES[analysis] if m.get(k) is None]


def test_sea_bandwidth_reproduces_the_linear_model(tmp_path, monkeypatch):
    m, plots = run('sea_bandwidth', tmp_path, monkeypatch)
    print(f"sea_bandwidth: {m['bandwidth_hz']:.2f} Hz, {m['phase_at_bandwidth_deg']:.1f} deg, "
          f"RTF {m['real_time_factor']}")
    assert m['bandwidth_hz'] == pytest.approx(14.6, abs=1.5)
    assert m['phase_at_bandwidth_deg'] == pytest.approx(-111.0, abs=10.0)
    assert m['deadline_misses'] == 0
    assert_one_command_per_tick(m)
    assert (plots / 'sea_bandwidth.png').stat().st_size > 0


def test_impedance_decays_below_the_bound_and_grows_above(tmp_path, monkeypatch):
    below, plots_below = run('lopes_impedance', tmp_path, monkeypatch, 2.5)
    above, plots_above = run('lopes_impedance_above', tmp_path, monkeypatch, 2.5)
    print(f"impedance P = {below['stiffness_nm_rad']:.1f} Nm/rad: envelope ratio "
          f"{below['oscillation_envelope_ratio']:.3f}, rate {below['oscillation_growth_rate_1_s']:.2f} 1/s; "
          f"P = {above['stiffness_nm_rad']:.1f} Nm/rad: ratio {above['oscillation_envelope_ratio']:.3f}, "
          f"rate {above['oscillation_growth_rate_1_s']:.2f} 1/s; late peak above/below "
          f"{above['oscillation_peak_late_rad'] / below['oscillation_peak_late_rad']:.1f}; "
          f"RTF {below['real_time_factor']}, {above['real_time_factor']}")
    assert below['stiffness_nm_rad'] < below['stiffness_bound_nm_rad'] < above['stiffness_nm_rad']
    assert not below['oscillation_grows'] and below['oscillation_envelope_ratio'] < 0.6
    assert above['oscillation_grows'] and above['oscillation_envelope_ratio'] > 1.5
    assert above['oscillation_peak_late_rad'] > 4 * below['oscillation_peak_late_rad']
    assert below['deadline_misses'] == 0 and above['deadline_misses'] == 0
    assert_one_command_per_tick(below)
    assert_one_command_per_tick(above)
    assert (plots_below / 'impedance_below.png').is_file() and (plots_above / 'impedance_above.png').is_file()


def test_zero_torque_walking_keeps_interaction_torques_small(tmp_path, monkeypatch):
    m, plots = run('lopes_zero_torque', tmp_path, monkeypatch, 2.5)
    peaks = {j: m[f'interaction_torque_peak_nm.{j}'] for j in LEG_JOINTS}
    rms = {j: m[f'interaction_torque_rms_nm.{j}'] for j in LEG_JOINTS}
    print('zero torque peak/RMS [Nm]: ' + ', '.join(f'{j} {peaks[j]:.2f}/{rms[j]:.2f}' for j in LEG_JOINTS)
          + f"; RTF {m['real_time_factor']}, deadline misses {m['deadline_misses']}")
    assert all(0.05 < p < 15.0 for p in peaks.values()), peaks   # thesis hardware: ~5 Nm
    assert all(0.0 < r <= p for r, p in zip(rms.values(), peaks.values()))
    assert m['deadline_misses'] == 0 and m['real_time_factor'] > 0
    assert_one_command_per_tick(m)
    assert (plots / 'zero_torque.png').is_file()
