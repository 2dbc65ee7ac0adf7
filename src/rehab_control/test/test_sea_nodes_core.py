"""Pure cores behind the SEA nodes: gain check, reference signals, closed loop (no ROS).

The closed-loop runs couple rehab_control's SeaTorqueController with rehab_sim's SeaPlant at
1 kHz, command of tick k applied over tick k -> k+1 as in lockstep (spec SEA-T7, SEA-T9).
"""
import pathlib
import sys

import numpy as np
import pytest

try:
    import rehab_sim  # noqa: F401
except ImportError:
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / 'rehab_sim'))

from rehab_control.core.frequency_response import bandwidth_from_frf, estimate_frf
from rehab_control.core.sea_controller import SeaControllerConfig, SeaTorqueController
from rehab_control.core.sea_gain_check import check_gains
from rehab_control.core.sea_linear import CascadeGains
from rehab_control.core.sea_reference import MultisineConfig, TrajectoryConfig, multisine_torque, trajectory
from rehab_sim.core.sea_params import SeaJointParams, SeaPlantConfig
from rehab_sim.core.sea_plant import SeaPlant

NO_INT = CascadeGains(i_i=0.0, i_o=0.0)


def test_force_loop_defaults_passive_and_td_violation_reported():
    assert check_gains(CascadeGains(), [155.0, 252.7], 0.13, 0.0).accepted
    bad = check_gains(CascadeGains(td_s=0.005), [155.0], 0.13, 0.0)
    assert not bad.accepted and not bad.passive
    assert 'rad/s' in bad.reason and 'Hz' in bad.reason and '|Z|' in bad.reason
    assert check_gains(CascadeGains(td_s=0.005), [155.0], 0.13, 0.0, allow_non_passive=True).accepted


def test_impedance_stiffness_bound_193_75():
    assert check_gains(NO_INT, [155.0, 252.7], 0.13, 0.0, 190.0).accepted
    bad = check_gains(NO_INT, [155.0, 252.7], 0.13, 0.0, 200.0)
    assert not bad.accepted and '75.4' in bad.reason   # worst violation at 75.45 rad/s
    assert bad.stiffness_bound_nm_rad == pytest.approx(193.75, rel=1e-6)
    # thesis integrators at 1/3: strict bound 0.829 Nm/rad (spec SEA-T5)
    assert not check_gains(CascadeGains(), [155.0], 0.13, 0.0, 155.0).accepted


def test_reference_signals():
    ms = MultisineConfig(0.3, 1.0, 30.0, 1.0)
    assert ms.frequencies_hz().tolist() == list(range(1, 31))
    t = np.arange(2000) * 1e-3
    x = np.array([multisine_torque(ms, ti) for ti in t])
    assert np.allclose(x[:1000], x[1000:]) and abs(x.mean()) < 1e-9 and abs(x).max() < 3.0
    tr = TrajectoryConfig('step', 0.0, 0.05, 0.5, 0.5)
    assert trajectory(tr, 0.4) == (0.0, 0.0) and trajectory(tr, 0.5) == (0.05, 0.0)
    with pytest.raises(ValueError):
        TrajectoryConfig('spiral')
    with pytest.raises(ValueError):
        MultisineConfig(0.3, 2.2, 2.8, 1.0)


def _bandwidth(v):
    plant = SeaPlant(SeaPlantConfig((SeaJointParams(motor_viscous_nm_s_per_rad=v),)))
    ctl, ms = SeaTorqueController(SeaControllerConfig(), 1), MultisineConfig(0.3, 1.0, 30.0, 1.0)
    u, y, tau = np.zeros(3000), np.zeros(3000), 0.0
    for k in range(3000):
        out = ctl.step(1e-3, np.array([tau]), np.zeros(1), np.zeros(1), np.array([1]),
                       np.array([multisine_torque(ms, k * 1e-3)]))
        u[k] = out.torque_ref_nm[0]
        tau = plant.step(1e-3, out.motor_velocity_ref_rad_s.copy(), np.zeros(1)).spring_torque_nm[0]
        y[k] = tau
    f = ms.frequencies_hz()   # u stamped k+1 is answered by y of stamp k+1 (= y[k] here)
    return bandwidth_from_frf(f, estimate_frf(u[1001:], y[1000:-1], f, 1e-3))


def test_discrete_loop_bandwidth_matches_thesis_model():
    bw, ph = _bandwidth(4.0)
    print(f'v = 4: {bw:.2f} Hz, {ph:.1f} deg (linear model 14.6 Hz, -111 deg)')
    assert bw == pytest.approx(14.6, abs=1.5) and ph == pytest.approx(-111.0, abs=10.0)


def _impedance_envelope(p):
    joint = SeaJointParams(load_model='inertia', load_inertia_kg_m2=0.3, drive_i_nm_per_rad=0.0)
    plant = SeaPlant(SeaPlantConfig((joint,)))
    ctl = SeaTorqueController(SeaControllerConfig(i_o_rad_s_per_nm_s=0.0, max_stiffness_nm_per_rad=1e3), 1)
    q = np.zeros(3000)
    tau, qq, qd = 0.0, 0.0, 0.0
    for k in range(3000):
        out = ctl.step(1e-3, np.array([tau]), np.array([qq]), np.array([qd]), np.array([2]), None,
                       np.array([0.05]), None, np.array([p]), np.zeros(1))
        o = plant.step(1e-3, out.motor_velocity_ref_rad_s.copy())
        tau, qq, qd = o.spring_torque_nm[0], o.joint_angle_rad[0], o.joint_velocity_rad_s[0]
        q[k] = qq
    e = np.abs(q - 0.05)
    return e[2000:].max() / e[500:1000].max()


def test_pure_mass_decays_below_and_grows_above_the_bound():
    below, above = _impedance_envelope(0.8 * 193.75), _impedance_envelope(1.1 * 193.75)
    print(f'envelope ratio late/early: P = 0.8 bound {below:.3f}, 1.1 bound {above:.3f}')
    assert below < 0.6 < 1.1 < above
