"""The LOPES scenarios give the simulator and the passivity analysis the same drive gains.

- lopes_impedance(_above): lopes_sim's drive P_i/I_i equal the drive.p_i/drive.i_i the controller
  and joint_impedance check with; the stiffness is placed relative to the bound the analysis
  computes for exactly that set (193.75 Nm/rad, spec SEA-T4); the "below" set passes the check
  by itself, the "above" set only with the logged override.
- Thesis defaults (I = P/3): the strict bound is 0.829 Nm/rad (spec SEA-T5), but the loop coupled
  to a pure mass stays stable far above it (why the scenarios keep the integrators off).
- sea_bandwidth_nonideal end to end (3 simulated seconds): the SEA-P4 transmission lowers the
  force bandwidth (pure core: ~8.4 Hz against 14.8 Hz ideal).
"""
import json

import numpy as np
import pytest

from rehab_common.testing.ros_graph import isolated_domain
from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_linear import CascadeGains
from rehab_control.nodes import joint_impedance, sea_torque_controller
from rehab_scenarios.lopes_scenarios import (
    BOUND_NM_RAD,
    LOPES_IMPEDANCE,
    LOPES_IMPEDANCE_ABOVE,
    SEA_BANDWIDTH,
    SEA_BANDWIDTH_NONIDEAL,
)
from rehab_scenarios.runner import main
from rehab_sim.nodes import lopes_sim


def _values(module, scenario, executable):
    launch = next(n for n in scenario.nodes if n.executable == executable)
    return {**{s.name: s.default for s in module.PARAMETERS}, **launch.parameters}


@pytest.mark.parametrize('scenario', [LOPES_IMPEDANCE, LOPES_IMPEDANCE_ABOVE, SEA_BANDWIDTH])
def test_simulator_and_analysis_use_the_same_drive_gains(scenario):
    sim = _values(lopes_sim, scenario, 'lopes_sim')
    for module, exe in ((sea_torque_controller, 'sea_torque_controller'), (joint_impedance, 'joint_impedance')):
        v = _values(module, scenario, exe)
        assert (v['drive.p_i'], v['drive.i_i']) == (sim['sea.drive_p_gain_nms_rad'], sim['sea.drive_i_gain_nm_rad'])
        assert v['plant.friction_nm_s_rad'] <= sim['sea.viscous_friction_nms_rad']   # check no laxer than the plant


def test_impedance_stiffness_is_placed_at_the_analysed_bound_and_below_passes_by_itself():
    assert BOUND_NM_RAD == pytest.approx(193.75, rel=1e-9)       # (2.22), spec SEA-T4
    below = _values(joint_impedance, LOPES_IMPEDANCE, 'joint_impedance')
    above = _values(joint_impedance, LOPES_IMPEDANCE_ABOVE, 'joint_impedance')
    assert below['stiffness_nm_rad'] == pytest.approx(0.8 * BOUND_NM_RAD)
    assert above['stiffness_nm_rad'] == pytest.approx(1.1 * BOUND_NM_RAD)
    assert below['allow_non_passive'] is False and joint_impedance.config_problem(below) is None
    assert joint_impedance.stiffness_check(below).stiffness_bound_nm_rad == pytest.approx(BOUND_NM_RAD)
    assert above['allow_non_passive'] is True and joint_impedance.config_problem(above) is None
    refused = joint_impedance.config_problem({**above, 'allow_non_passive': False})
    assert refused and refused.startswith('stiffness_nm_rad: not passive')
    ctrl = _values(sea_torque_controller, LOPES_IMPEDANCE, 'sea_torque_controller')
    assert sea_torque_controller.gain_check(ctrl).passive      # force loop of the same set


def test_thesis_default_bound_is_not_observable_against_a_pure_mass():
    g = CascadeGains()                                          # thesis §2.4.1: I = P/3
    assert check_gains(g, (155.0,), 0.13, 0.0, 0.8).passive
    above = check_gains(g, (155.0,), 0.13, 0.0, 0.9)
    assert above.stiffness_bound_nm_rad == pytest.approx(0.829, abs=1e-3) and not above.passive
    k, ja, psi = 155.0, 0.13, g.i_i * g.p_o + g.i_o * g.p_i

    def max_real_root(p, je):                                   # Z(s) + J_e s = 0 with (2.12)
        a = k * np.array([ja, g.p_i, g.p_i * g.p_o * p + g.i_i, psi * p, g.i_i * g.i_o * p])
        b = np.polymul([ja, g.p_i, g.p_i * g.p_o * k + k + g.i_i, psi * k, g.i_i * g.i_o * k], [1, 0])
        return np.roots(np.polyadd(a, np.polymul([je, 0], b))).real.max()
    for je in (0.13, 0.5):
        assert all(max_real_root(p, je) < 0 for p in (0.9, 10.0, 155.0))   # stable far above 0.829
        assert max_real_root(1.1 * BOUND_NM_RAD, je) > 0                    # unstable near (2.22)


def test_nonideal_transmission_lowers_the_bandwidth(tmp_path, monkeypatch):
    monkeypatch.setenv('ROS_DOMAIN_ID', isolated_domain())
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    out = tmp_path / SEA_BANDWIDTH_NONIDEAL.name
    assert main([SEA_BANDWIDTH_NONIDEAL.name, '--out', str(out), '--duration', '3.0']) == 0
    m = json.loads((out / 'metrics.json').read_text())
    print(f"sea_bandwidth_nonideal: {m['bandwidth_hz']:.2f} Hz, {m['phase_at_bandwidth_deg']:.1f} deg, "
          f"drop {m['bandwidth_drop_hz']:.2f} Hz, RTF {m['real_time_factor']}")
    assert 6.0 < m['bandwidth_hz'] < 11.0
    assert m['bandwidth_drop_hz'] == pytest.approx(14.6 - m['bandwidth_hz']) and m['bandwidth_drop_hz'] > 3.0
    assert m['deadline_misses'] == 0
