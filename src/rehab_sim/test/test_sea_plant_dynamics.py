"""SEA plant (thesis eq. (2.3) + drive PI) against independent linear solutions (SEA-P1..P3)."""

import sys

import numpy as np
import pytest
from scipy.linalg import expm

from rehab_sim.core.sea_params import (
    LOPES_JOINT_NAMES,
    SeaJointParams,
    SeaPlantConfig,
    lopes_joint_params,
    stiffness_from_springs,
)
from rehab_sim.core.sea_plant import SeaPlant


def _run(plant, n, wref, **kw):
    out = []
    for _ in range(n):
        o = plant.step(1e-3, wref, **kw)
        out.append((o.motor_angle_rad.copy(), o.spring_torque_nm.copy()))
    return out


def test_stiffness_from_table_a2():
    # App. A: K = 2 k_s r_d^2 = 155 Nm/rad (+-0.1 %); ab/ad from the same formula
    assert stiffness_from_springs(35.1e3, 0.047) == pytest.approx(155.0, rel=1e-3)
    assert stiffness_from_springs(57.2e3, 0.047) == pytest.approx(252.7, rel=1e-3)
    joints = lopes_joint_params()
    assert len(joints) == len(LOPES_JOINT_NAMES) == 8
    assert joints[3].spring_stiffness_nm_per_rad == pytest.approx(155.07, abs=0.01)
    assert joints[3].motor_inertia_kg_m2 == 0.13 and joints[3].motor_viscous_nm_s_per_rad == 4.0


def test_uncontrolled_locked_plant_oscillates_at_sqrt_k_over_ja():
    # eq. (2.3) with tau_A = 0, phi_L = 0: phi_A'' = -(K/J_A) phi_A
    j = SeaJointParams(drive_p_nm_s_per_rad=0.0, drive_i_nm_per_rad=0.0,
                       motor_viscous_nm_s_per_rad=0.0)
    p = SeaPlant(SeaPlantConfig(joints=(j,)))
    p.reset(np.array([0.01]))
    x = np.array([a for a, _ in _run(p, 2000, np.zeros(1), joint_angle_rad=np.zeros(1))])[:, 0]
    crossings = np.nonzero(np.diff(np.sign(x)) != 0)[0]
    period_s = 2.0 * np.mean(np.diff(crossings)) * 1e-3
    assert 2 * np.pi / period_s == pytest.approx(np.sqrt(155.0 / 0.13), rel=5e-3)
    assert np.max(np.abs(x)) == pytest.approx(0.01, rel=1e-2)   # no artificial damping


def test_drive_loop_matches_exact_linear_solution():
    # independent: x' = A x + B w_ref, x = [phi_A, w_A, z], phi_L = 0, ZOH over 1 ms
    J, K, v, Pi, Ii = 0.13, 155.0, 4.0, 5.0, 5.0 / 3.0
    A = np.array([[0, 1, 0], [-K / J, -(v + Pi) / J, 1 / J], [0, -Ii, 0]])
    B = np.array([0, Pi / J, Ii])
    M = expm(np.block([[A, B[:, None]], [np.zeros((1, 4))]]) * 1e-3)
    p = SeaPlant(SeaPlantConfig(joints=(SeaJointParams(),)))
    x = np.zeros(3)
    rng = np.random.default_rng(1)
    for _ in range(300):
        w = rng.uniform(-2, 2)
        x = M[:3, :3] @ x + M[:3, 3] * w
        o = p.step(1e-3, np.array([w]), joint_angle_rad=np.zeros(1))
    assert o.motor_angle_rad[0] == pytest.approx(x[0], abs=2e-3 * np.max(np.abs(x[:2])) + 1e-6)
    assert o.motor_velocity_rad_s[0] == pytest.approx(x[1], rel=1e-2, abs=1e-3)
    assert o.spring_torque_nm[0] == pytest.approx(K * x[0], rel=1e-2, abs=1e-3)


def test_two_mass_oscillation_with_inertia_load():
    # free motor + load J_e: omega = sqrt(K (1/J_A + 1/J_e)) (thesis §2.3.1 load mass)
    j = SeaJointParams(drive_p_nm_s_per_rad=0.0, drive_i_nm_per_rad=0.0,
                       motor_viscous_nm_s_per_rad=0.0, load_model="inertia",
                       load_inertia_kg_m2=0.3)
    p = SeaPlant(SeaPlantConfig(joints=(j,)))
    p._phi_a[:] = 0.01          # initial spring deflection
    d = np.array([p.step(1e-3, np.zeros(1)).spring_deflection_rad[0] for _ in range(2000)])
    crossings = np.nonzero(np.diff(np.sign(d)) != 0)[0]
    w = np.pi / (np.mean(np.diff(crossings)) * 1e-3)
    assert w == pytest.approx(np.sqrt(155.0 * (1 / 0.13 + 1 / 0.3)), rel=5e-3)
    o = p.output   # momentum conservation: J_A w_A + J_e w_L = 0
    assert 0.13 * o.motor_velocity_rad_s[0] + 0.3 * o.joint_velocity_rad_s[0] == \
        pytest.approx(0.0, abs=1e-6)


def test_prescribed_load_ramps_and_spring_torque_sign():
    j = SeaJointParams(drive_p_nm_s_per_rad=0.0, drive_i_nm_per_rad=0.0)
    p = SeaPlant(SeaPlantConfig(joints=(j,)))
    o = p.step(1e-3, np.zeros(1), joint_angle_rad=np.zeros(1), joint_velocity_rad_s=np.ones(1))
    assert o.joint_angle_rad[0] == pytest.approx(1e-3)
    assert o.spring_torque_nm[0] < 0.0     # tau_L = K (phi_A - phi_L)


def test_torque_saturation_and_velocity_clamp_flags():
    j = SeaJointParams(motor_torque_limit_nm=8.0, motor_velocity_limit_rad_s=2.0)
    p = SeaPlant(SeaPlantConfig(joints=(j, SeaJointParams())))
    o = p.step(1e-3, np.array([5.0, 0.1]), joint_angle_rad=np.zeros(2))
    assert o.velocity_ref_clamped.tolist() == [True, False]
    # P_i * 2 rad/s = 10 Nm > 8 Nm: saturated in the first substep
    assert o.torque_saturated[0]
    for _ in range(50):
        o = p.step(1e-3, np.array([5.0, 0.1]), joint_angle_rad=np.zeros(2))
        assert abs(o.motor_torque_nm[0]) <= 8.0 + 1e-12
    assert o.motor_velocity_rad_s[0] <= 2.0 + 1e-9


def test_fast_path_equals_substeps_and_is_deterministic():
    cfg = SeaPlantConfig(joints=lopes_joint_params())
    a, b = SeaPlant(cfg), SeaPlant(cfg)
    w = 0.3 * np.sin(np.arange(8))
    for _ in range(100):
        oa = a.step(1e-3, w, joint_angle_rad=np.zeros(8))
        b._wref[:] = w
        b._text[:] = 0.0
        b._substeps(10, 1e-4, b._text)
    np.testing.assert_allclose(oa.motor_angle_rad, b._phi_a, rtol=1e-9, atol=1e-14)
    c = SeaPlant(cfg)
    for _ in range(100):
        oc = c.step(1e-3, w, joint_angle_rad=np.zeros(8))
    np.testing.assert_array_equal(oc.spring_torque_nm, oa.spring_torque_nm)


@pytest.mark.parametrize("kw", [
    dict(motor_inertia_kg_m2=0.0), dict(spring_stiffness_nm_per_rad=-1.0),
    dict(motor_viscous_nm_s_per_rad=-0.1), dict(drive_p_nm_s_per_rad=-1.0),
    dict(drive_i_nm_per_rad=float("nan")), dict(motor_torque_limit_nm=0.0),
    dict(motor_velocity_limit_rad_s=float("inf")), dict(load_model="spring"),
    dict(load_inertia_kg_m2=-1.0), dict(load_viscous_nm_s_per_rad=-1.0),
    dict(load_model="inertia", load_inertia_kg_m2=0.0)])
def test_joint_params_validation(kw):
    field = next(iter(kw)) if "load_model" not in kw or len(kw) == 1 else "load_inertia_kg_m2"
    with pytest.raises(ValueError, match=field):
        SeaJointParams(**kw)


def test_plant_config_and_step_validation():
    with pytest.raises(ValueError, match="joints"):
        SeaPlantConfig(joints=())
    with pytest.raises(ValueError, match="joints"):
        SeaPlantConfig(joints=(1.0,))
    with pytest.raises(ValueError, match="substep_s"):
        SeaPlantConfig(substep_s=0.0)
    with pytest.raises(ValueError, match="substep_s"):
        SeaPlantConfig(substep_s=0.01)
    p = SeaPlant(SeaPlantConfig())
    with pytest.raises(ValueError, match="dt_s"):
        p.step(0.0, np.zeros(1))
    with pytest.raises(ValueError, match="motor_velocity_ref_rad_s"):
        p.step(1e-3, np.zeros(2))
    with pytest.raises(ValueError, match="joint_angle_rad"):
        p.step(1e-3, np.zeros(1), joint_angle_rad=np.array([np.nan]))


def test_core_imports_without_rclpy(monkeypatch):
    monkeypatch.setitem(sys.modules, "rclpy", None)
    import importlib

    import rehab_sim.core.sea_plant as mod
    importlib.reload(mod)
