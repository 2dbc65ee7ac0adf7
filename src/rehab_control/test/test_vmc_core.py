"""VMC core at the LOPES ankle (LOPES-3, -5, -6): tau = J^T F, App. B bounds, clamping, config rules."""
import dataclasses
import importlib
import sys

import numpy as np
import pytest

from rehab_control.core.vmc import VirtualModelController, VmcConfig
from rehab_description.lopes_model import LopesModel

L1, L2 = 0.43, 0.37   # Table A.1


@pytest.fixture(scope='module')
def model() -> LopesModel:
    return LopesModel()


def ankle_xz(h: float, k: float) -> np.ndarray:
    return np.array([L1 * np.sin(h) + L2 * np.sin(h - k), -L1 * np.cos(h) - L2 * np.cos(h - k)])


def test_core_imports_without_rclpy():
    saved = sys.modules.get('rclpy')
    sys.modules['rclpy'] = None
    try:
        import rehab_control.core.vmc as vmc
        importlib.reload(vmc)
    finally:
        if saved is None:
            sys.modules.pop('rclpy', None)
        else:
            sys.modules['rclpy'] = saved


def test_defaults_respect_worst_case_bound():
    cfg = VmcConfig()
    worst = cfg.joint_stiffness_limit_nm_rad / ((L1 + L2) ** 2 + L2 ** 2)   # ~199.5 N/m, App. B
    assert cfg.step_length_stiffness_n_m < worst and cfg.step_height_stiffness_n_m < worst
    assert cfg.gravity_compensation is False  # LOPES-5


@pytest.mark.parametrize('side', ['left', 'right'])
def test_lopes3_spring_force_and_virtual_work(model, side):
    cfg = VmcConfig(step_length_stiffness_n_m=120.0, step_height_stiffness_n_m=80.0)
    vmc = VirtualModelController(cfg, model, side)
    h, k = 0.3, 0.9
    q = model.leg_configuration(h, k, side)
    x = ankle_xz(h, k)
    ref = x + np.array([0.05, 0.02])
    out = vmc.step(q, np.zeros(9), ref)
    assert not out.clamped
    assert np.allclose(out.force_n, [120.0 * 0.05, 80.0 * 0.02])
    # Independent tau = J^T F via finite differences of the planar ankle position.
    eps = 1e-7
    jac = np.column_stack([(ankle_xz(h + eps, k) - ankle_xz(h - eps, k)) / (2 * eps),
                           (ankle_xz(h, k + eps) - ankle_xz(h, k - eps)) / (2 * eps)])
    assert np.allclose(out.joint_torque_nm, jac.T @ out.force_n, atol=1e-6)
    ih, ik = model.sagittal_indices(side)
    assert np.allclose(out.tau_nm[[ih, ik]], out.joint_torque_nm)
    assert np.count_nonzero(out.tau_nm) == 2


def test_lopes3_damper_and_reference_scaling(model):
    cfg = VmcConfig(step_length_stiffness_n_m=0.0, step_height_stiffness_n_m=0.0,
                    step_length_damping_n_s_m=10.0, step_height_damping_n_s_m=20.0,
                    step_length_scale=1.2, step_height_scale=0.5, step_height_origin_m=-0.8)
    vmc = VirtualModelController(cfg, model, 'left')
    h, k = 0.2, 0.7
    q = model.leg_configuration(h, k)
    v = np.zeros(9)
    ih, ik = model.sagittal_indices('left')
    v[ih], v[ik] = 0.5, -0.3
    out = vmc.step(q, v, np.array([0.1, -0.6]))
    assert np.allclose(out.ankle_ref_m, [0.12, -0.7])
    eps = 1e-7
    xdot = ((ankle_xz(h + eps * 0.5, k - eps * 0.3) - ankle_xz(h - eps * 0.5, k + eps * 0.3)) / (2 * eps))
    assert np.allclose(out.force_n, [-10.0 * xdot[0], -20.0 * xdot[1]], atol=1e-6)


def test_lopes3_reports_app_b_bounds_for_current_posture(model):
    vmc = VirtualModelController(VmcConfig(), model, 'left')
    out = vmc.step(model.neutral(), np.zeros(9), ankle_xz(0.0, 0.0))
    assert out.bounds.step_length_stiffness_bound_n_m == pytest.approx(200.0, abs=1.0)
    assert out.bound_utilization == pytest.approx(150.0 / 199.51, rel=1e-3)
    assert not out.bound_exceeded


def test_lopes6_clamps_above_bound_unless_override(model):
    cfg = VmcConfig(step_length_stiffness_n_m=700.0, step_height_stiffness_n_m=1500.0)
    q = model.leg_configuration(0.2, 0.3)
    ref = ankle_xz(0.2, 0.3) + np.array([0.01, 0.01])
    out = VirtualModelController(cfg, model, 'left').step(q, np.zeros(9), ref)
    assert out.bound_exceeded and out.clamped and out.bound_utilization > 1.0
    assert out.stiffness_n_m[1] / out.stiffness_n_m[0] == pytest.approx(1500.0 / 700.0)
    jac = model.sagittal_jacobian(q, 'left')
    joint_k = jac.T @ np.diag(out.stiffness_n_m) @ jac
    assert np.linalg.eigvalsh(155.0 * np.eye(2) - joint_k)[0] >= -1e-9   # J^T K_v J <= K_phi
    assert np.linalg.eigvalsh(155.0 * np.eye(2) - joint_k)[0] <= 1e-6    # and tight
    over = VirtualModelController(dataclasses.replace(cfg, allow_exceed_bound=True), model, 'left')
    out2 = over.step(q, np.zeros(9), ref)
    assert out2.bound_exceeded and not out2.clamped
    assert np.allclose(out2.stiffness_n_m, [700.0, 1500.0])


def test_lopes5_gravity_compensation_off_by_default(model):
    q = model.leg_configuration(0.4, 0.9)
    ref = ankle_xz(0.4, 0.9)
    out = VirtualModelController(VmcConfig(), model, 'left').step(q, np.zeros(9), ref)
    assert np.allclose(out.joint_torque_nm, 0.0, atol=1e-9)
    cfg = VmcConfig(gravity_compensation=True)
    out_g = VirtualModelController(cfg, model, 'left').step(q, np.zeros(9), ref)
    ih, ik = model.sagittal_indices('left')
    assert np.allclose(out_g.joint_torque_nm, model.gravity_torques(q)[[ih, ik]])


def test_force_clip(model):
    cfg = VmcConfig(max_force_n=5.0)
    out = VirtualModelController(cfg, model, 'left').step(
        model.leg_configuration(0.2, 0.8), np.zeros(9), np.array([0.5, -0.2]))
    assert out.force_saturated and np.all(np.abs(out.force_n) <= 5.0)


def test_input_rules(model):
    vmc = VirtualModelController(VmcConfig(), model, 'left')
    with pytest.raises(ValueError, match='ankle_ref_m'):
        vmc.step(model.neutral(), np.zeros(9), np.array([np.nan, 0.0]))
    with pytest.raises(ValueError, match='v must be'):
        vmc.step(model.neutral(), np.zeros(8), np.zeros(2))
    with pytest.raises(ValueError, match='side'):
        VirtualModelController(VmcConfig(), model, 'both')


@pytest.mark.parametrize('field,value', [
    ('step_length_stiffness_n_m', -1.0), ('step_height_stiffness_n_m', np.inf),
    ('step_length_damping_n_s_m', -0.1), ('step_height_damping_n_s_m', np.nan),
    ('step_length_scale', 0.0), ('step_height_scale', -1.0),
    ('joint_stiffness_limit_nm_rad', 0.0), ('max_force_n', -5.0),
    ('step_length_origin_m', np.nan), ('step_height_origin_m', np.inf),
    ('allow_exceed_bound', 1), ('gravity_compensation', 'yes'),
])
def test_config_rules(field, value):
    with pytest.raises(ValueError, match=field):
        VmcConfig(**{field: value})
