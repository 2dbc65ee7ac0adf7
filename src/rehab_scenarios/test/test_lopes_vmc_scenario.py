"""lopes_vmc end to end (real processes, lockstep; ~1 min wall each here at RTF 0.1-0.25).

The wearer walks with the left leg paralysed; vmc's step-height spring (600 N/m, inside the App. B
bound at every posture met) lifts that ankle. The same scenario with the spring set to 0 is the
unassisted baseline. Measured here (4.5 s, 2 complete strides): step height 0.102 m assisted,
0.040 m unassisted, normal pattern 0.100 m; bound utilisation rho <= 0.62; peak F_z ~61 N.
"""
import json

import pytest

from rehab_common.testing.ros_graph import isolated_domain
from rehab_scenarios.lopes_scenarios import VMC_STEP_HEIGHT_STIFFNESS_N_M
from rehab_scenarios.runner import main

DURATION_S = 4.5   # 2 complete strides after the 1 s start-up at 0.73 Hz (3 km/h)


def run(tmp_path, monkeypatch, tag, *overrides):
    monkeypatch.setenv('ROS_DOMAIN_ID', isolated_domain())
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    out = tmp_path / tag
    args = ['lopes_vmc', '--out', str(out), '--duration', str(DURATION_S)]
    for item in overrides:
        args += ['--set', item]
    assert main(args) == 0
    return json.loads((out / 'metrics.json').read_text()), out / 'plots'


def test_vmc_brings_the_paralysed_legs_step_height_towards_normal(tmp_path, monkeypatch):
    on, plots = run(tmp_path, monkeypatch, 'assisted')
    off, _ = run(tmp_path, monkeypatch, 'unassisted', 'vmc:step_height_stiffness_n_m=0.0')
    print(f"lopes_vmc step height: assisted {on['step_height_m']:.3f} m {on['stride_step_heights_m']}, "
          f"unassisted {off['step_height_m']:.3f} m, normal {on['normal_step_height_m']:.3f} m; "
          f"rho max {on['vmc_bound_utilization_max']:.2f}, smallest step-height bound "
          f"{on['step_height_bound_min_n_m']:.0f} N/m, reported bound {on['vmc_step_height_bound_n_m']} N/m; "
          f"peak F_z {on['vmc_force_z_peak_n']:.1f} N; RTF {on['real_time_factor']}, {off['real_time_factor']}")
    assert on['strides_analysed'] >= 2 and off['strides_analysed'] >= 2
    assert on['normal_step_height_m'] == pytest.approx(0.10, abs=0.01)
    # the paralysed leg barely lifts its foot; VMC brings the step height near the normal pattern
    assert off['step_height_error_m'] > 0.04
    assert abs(on['step_height_error_m']) < 0.5 * abs(off['step_height_error_m'])
    assert on['ankle_height_rms_error_m'] < off['ankle_height_rms_error_m']
    # the springs stay inside the App. B bound, which the vmc node reports
    assert on['vmc_stiffness_applied_n_m'] == {'step_length': 0.0, 'step_height': VMC_STEP_HEIGHT_STIFFNESS_N_M}
    assert on['vmc_bound_exceeded'] == 'false' and 0.0 < on['vmc_bound_utilization'] <= 1.0
    assert on['vmc_step_height_bound_n_m'] > VMC_STEP_HEIGHT_STIFFNESS_N_M
    assert 0.0 < on['vmc_bound_utilization_max'] < 1.0
    assert on['step_height_bound_min_n_m'] > VMC_STEP_HEIGHT_STIFFNESS_N_M
    assert 10.0 < on['vmc_force_z_peak_n'] < 300.0 and off['vmc_force_z_peak_n'] == 0.0
    assert on['deadline_misses'] == 0 and off['deadline_misses'] == 0
    assert (plots / 'vmc.png').stat().st_size > 0
