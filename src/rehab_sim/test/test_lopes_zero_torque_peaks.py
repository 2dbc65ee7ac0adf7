"""Why lopes_zero_torque peaks at ~7.9 Nm at the knee (thesis §2.4.1 quotes ~5 Nm), pure core, no ROS.

In zero-torque mode (tau_L,ref = 0, outer PI of eq. (2.6), drive PI of eq. (2.5)/(2.7) with motor
friction v) the residual spring torque in the gait band is a damper on the joint velocity:
between the integrator corner (~0.5 rad/s) and K (1 + P_i P_o)/(P_i + v) (~86 rad/s), eq. (2.3)
with J_A omitted gives tau_L = -b phi_L' with b = (P_i + v)/(1 + P_i P_o) (spec §2.5: b_mid for
v = 0). Thesis gains and the measured v = 4 Nm/(rad/s): b = 1.8 Nm s/rad, so the knee's 4.2 rad/s
terminal-swing velocity at 3 km/h gives ~7.6-7.9 Nm. The cuffs and the wearer's gait gains do
not enter; v = 0 halves b and brings the peak under 5 Nm.
"""
import numpy as np
import pytest

from rehab_description import urdf_path
from rehab_sim.core.lopes_command import LopesCommand
from rehab_sim.core.lopes_sim_config import LopesSimConfig
from rehab_sim.core.lopes_simulator import ACTUATED_JOINT_NAMES, EXO_JOINT_NAMES, LopesSimulator

P_O, I_O, P_I = 0.8, 0.8 / 3.0, 5.0   # thesis §2.4.1
KNEE = ACTUATED_JOINT_NAMES.index('left_knee_flexion')
KNEE_Q = EXO_JOINT_NAMES.index('left_knee_flexion')


def zero_torque_knee(config, seconds=3.0, skip_s=1.0):
    """(peak |tau_L| Nm, peak |q'| rad/s, least-squares b in tau_L = -b q' Nm s/rad) of the left knee."""
    sim = LopesSimulator(config, urdf_path(), seed=1)
    s, integral, rows = sim.state, np.zeros(8), []
    for _ in range(int(seconds * 1000)):
        e = -s.spring_torque_nm
        integral += e * 1e-3
        sim.step(LopesCommand(np.zeros(8, dtype=bool), P_O * e + I_O * integral, 0))
        if s.time_s >= skip_s:
            rows.append((s.spring_torque_nm[KNEE], s.joint_velocity[KNEE_Q]))
    tau, vel = np.array(rows).T
    return float(np.abs(tau).max()), float(np.abs(vel).max()), float(-(tau @ vel) / (vel @ vel))


def test_zero_torque_residual_is_the_mid_band_damper():
    for v in (4.0, 0.0):
        peak, vel, b = zero_torque_knee(LopesSimConfig(viscous_friction_nms_rad=v))
        expected = (P_I + v) / (1.0 + P_I * P_O)
        print(f'v = {v:g}: knee peak {peak:.2f} Nm, peak velocity {vel:.2f} rad/s, b {b:.3f} '
              f'(predicted {expected:.2f}) Nm s/rad')
        assert b == pytest.approx(expected, rel=0.05)
        assert peak == pytest.approx(b * vel, rel=0.1)
        if v == 0.0:
            assert peak < 5.0          # the thesis's "around 5 Nm" needs b ~ 1 or a slower joint
        else:
            assert 7.0 < peak < 9.0    # lopes_zero_torque's 7.9 Nm


def test_cuffs_and_gait_gains_do_not_set_the_peak():
    base, _, _ = zero_torque_knee(LopesSimConfig())
    for change in (dict(cuff_stiffness_nm_rad=3000.0), dict(cuff_damping_nms_rad=30.0),
                   dict(wearer_kp_nm_rad=200.0, wearer_kd_nms_rad=20.0)):
        peak, _, _ = zero_torque_knee(LopesSimConfig(**change))
        print(f'{change}: knee peak {peak:.2f} Nm (default {base:.2f})')
        assert peak == pytest.approx(base, rel=0.06)
