"""App. B numbers and LOPES-1/2/4 requirements, checked against an independent planar 2-link model."""
import numpy as np
import pytest

from rehab_description.core.cartesian_limits import vmc_bandwidth_hz
from rehab_description.core.lopes_actuators import LOPES_ACTUATORS, sea_spec_for_joint
from rehab_description.lopes_model import LOPES_JOINT_NAMES, LopesModel

# Table A.1 (thesis), typed in independently of the URDF.
L1, C1, M1, I1 = 0.43, 0.27, 2.9, 0.088
L2, C2, M2, I2 = 0.37, 0.17, 2.25, 0.064


def planar_jacobian(h: float, k: float) -> np.ndarray:
    """d[x, z]/d[h, k] of x = L1 sin h + L2 sin(h - k), z = -L1 cos h - L2 cos(h - k)."""
    return np.array([[L1 * np.cos(h) + L2 * np.cos(h - k), -L2 * np.cos(h - k)],
                     [L1 * np.sin(h) + L2 * np.sin(h - k), -L2 * np.sin(h - k)]])


def planar_mass(k: float) -> np.ndarray:
    """Textbook 2-link mass matrix in (hip, knee flexion = minus relative angle) coordinates."""
    m11 = I1 + I2 + M1 * C1 ** 2 + M2 * (L1 ** 2 + C2 ** 2 + 2 * L1 * C2 * np.cos(k))
    m12 = -(I2 + M2 * (C2 ** 2 + L1 * C2 * np.cos(k)))
    m22 = I2 + M2 * C2 ** 2
    return np.array([[m11, m12], [m12, m22]])


@pytest.fixture(scope='module')
def model() -> LopesModel:
    return LopesModel()


def kx_min(jac: np.ndarray, k_phi: float) -> float:
    ji = np.linalg.inv(jac)
    return float(np.linalg.eigvalsh(ji.T @ (k_phi * np.eye(2)) @ ji)[0])


def mx_eigs(jac: np.ndarray, m_phi: np.ndarray) -> np.ndarray:
    ji = np.linalg.inv(jac)
    return np.linalg.eigvalsh(ji.T @ m_phi @ ji)


# ---- LOPES-1 ---------------------------------------------------------------------------------------
def test_lopes1_nine_dofs_in_order(model):
    assert model.nq == model.nv == 9
    assert model.joint_names == LOPES_JOINT_NAMES
    assert model.model.effortLimit[LOPES_JOINT_NAMES.index('pelvis_vertical')] == 0.0  # passive


def test_lopes1_pelvis_moving_masses(model):
    assert model.moving_mass_kg('pelvis_forward') == pytest.approx(35.0)
    assert model.moving_mass_kg('pelvis_sideways') == pytest.approx(27.0)
    assert model.vertical_weight_n() == pytest.approx(9.81 * model.moving_mass_kg('pelvis_vertical'))


@pytest.mark.parametrize('side', ['left', 'right'])
def test_lopes1_segment_data_table_a1(model, side):
    for joint, mass, com, j_s1, j_s2 in ((f'{side}_hip_flexion', M1, C1, I1, 0.30),
                                         (f'{side}_knee_flexion', M2, C2, I2, 0.13)):
        inertia = model.model.inertias[model.model.getJointId(joint)]
        assert inertia.mass == pytest.approx(mass)
        assert np.allclose(inertia.lever, [0.0, 0.0, -com])
        assert inertia.inertia[1, 1] == pytest.approx(j_s1)
        # J_s2 about the proximal joint (Table A.1), within its two printed digits.
        assert inertia.inertia[1, 1] + mass * com ** 2 == pytest.approx(j_s2, abs=0.005)


def test_lopes1_actuators_table_a2():
    assert set(LOPES_ACTUATORS) == set(LOPES_JOINT_NAMES) - {'pelvis_vertical'}
    assert sea_spec_for_joint('left_knee_flexion').stiffness == pytest.approx(155.0, abs=0.1)
    assert sea_spec_for_joint('right_hip_flexion').stiffness == pytest.approx(2 * 35.1e3 * 0.047 ** 2)
    assert sea_spec_for_joint('left_hip_abduction').stiffness == pytest.approx(2 * 57.2e3 * 0.047 ** 2)
    assert sea_spec_for_joint('pelvis_sideways').reflected_inertia == 1.2
    assert sea_spec_for_joint('pelvis_forward').assumed
    with pytest.raises(ValueError, match='joint_name'):
        sea_spec_for_joint('pelvis_vertical')


# ---- LOPES-2 kinematics/dynamics against the independent planar model ---------------------------------
@pytest.mark.parametrize('side', ['left', 'right'])
@pytest.mark.parametrize('h,k', [(0.0, 0.0), (0.3, 0.5), (-0.4, 1.2), (1.0, 1.57)])
def test_lopes2_jacobian_and_mass_match_planar(model, side, h, k):
    q = model.leg_configuration(h, k, side)
    assert np.allclose(model.sagittal_jacobian(q, side), planar_jacobian(h, k), atol=1e-12)
    assert np.allclose(model.sagittal_mass_matrix(q, side), planar_mass(k), atol=1e-12)
    x = L1 * np.sin(h) + L2 * np.sin(h - k)
    z = -L1 * np.cos(h) - L2 * np.cos(h - k)
    assert np.allclose(model.ankle_sagittal(q, side), [x, z], atol=1e-12)


def test_lopes2_kx_smallest_eigenvalue_unit_joint_stiffness(model):
    for knee_deg, expected in ((90.0, 2.53), (10.0, 1.30)):
        q = model.leg_configuration(0.2, np.radians(knee_deg))
        b = model.cartesian_bounds(q, 'left', 1.0)
        assert b.stiffness_min_n_m == pytest.approx(expected, abs=0.01)
        assert b.stiffness_min_n_m == pytest.approx(kx_min(planar_jacobian(0.2, np.radians(knee_deg)), 1.0))
        kx = model.cartesian_stiffness(q, 'left', 1.0)
        assert np.linalg.eigvalsh(kx)[0] == pytest.approx(expected, abs=0.01)


def test_lopes2_worst_case_200_n_per_m_at_full_extension(model):
    b = model.cartesian_bounds(model.neutral(), 'left', 155.0)
    assert b.step_length_stiffness_bound_n_m == pytest.approx(200.0, abs=1.0)
    assert b.step_length_stiffness_bound_n_m == pytest.approx(155.0 / ((L1 + L2) ** 2 + L2 ** 2))
    assert b.stiffness_min_n_m == pytest.approx(b.step_length_stiffness_bound_n_m)
    assert np.isinf(b.step_height_stiffness_bound_n_m)  # singular (vertical) direction
    with pytest.raises(ValueError, match='singular'):
        model.cartesian_stiffness(model.neutral(), 'left', 155.0)


def test_lopes2_mx_eigenvalues(model):
    lam_min, lam_max = [], []
    for knee_deg in (10, 30, 60, 90, 110):
        k = np.radians(knee_deg)
        e = model.cartesian_bounds(model.leg_configuration(0.1, k), 'left').mass_eigenvalues_kg
        assert np.allclose(e, mx_eigs(planar_jacobian(0.1, k), planar_mass(k)))
        lam_min.append(e[0])
        lam_max.append(e[1])
    assert np.allclose(lam_min, 0.95, atol=0.02)           # "fairly constant around 0.95 kg"
    assert lam_max[3] == pytest.approx(3.9, abs=0.05)       # 90 deg
    assert lam_max[3] == min(lam_max)                       # minimal at 90 deg ...
    assert lam_max[0] > lam_max[1] > lam_max[2] > lam_max[3]  # ... and grows as the knee extends


def test_lopes2_mx_major_axis_along_shank(model):
    for h, k in ((0.2, 0.5), (-0.3, 1.0), (0.5, 1.57)):
        w, vec = np.linalg.eigh(model.cartesian_mass(model.leg_configuration(h, k), 'left'))
        shank = np.array([np.sin(h - k), -np.cos(h - k)])
        assert abs(vec[:, 1] @ shank) > np.cos(np.radians(2.0))


@pytest.mark.parametrize('side', ['left', 'right'])
def test_lopes2_eigenvalues_invariant_to_hip_angle(model, side):
    for k in (0.17, 0.8, 1.57):
        ref = model.cartesian_bounds(model.leg_configuration(0.0, k, side), side, 155.0)
        for h in (-0.5, 0.4, 1.2):
            b = model.cartesian_bounds(model.leg_configuration(h, k, side), side, 155.0)
            assert np.allclose(b.stiffness_eigenvalues_n_m, ref.stiffness_eigenvalues_n_m, rtol=1e-10)
            assert np.allclose(b.mass_eigenvalues_kg, ref.mass_eigenvalues_kg, rtol=1e-10)


# ---- LOPES-4 bandwidths ------------------------------------------------------------------------------
def test_lopes4_best_case_bandwidths(model):
    b = model.cartesian_bounds(model.leg_configuration(0.0, np.radians(90)), 'left', 155.0, 700.0, 1500.0)
    assert b.step_length_bandwidth_best_hz == pytest.approx(4.3, abs=0.05)
    assert b.step_height_bandwidth_best_hz == pytest.approx(6.3, abs=0.06)
    assert vmc_bandwidth_hz(700.0, 0.95) == pytest.approx(np.sqrt(700 / 0.95) / (2 * np.pi))


@pytest.mark.parametrize('knee_deg,expected_hz', [(90, 2.14), (60, 1.93), (30, 1.21), (10, 0.44)])
def test_lopes4_worst_case_bandwidths(model, knee_deg, expected_hz):
    q = model.leg_configuration(0.3, np.radians(knee_deg))
    b = model.cartesian_bounds(q, 'left', 155.0, 700.0, 700.0)
    assert b.step_length_bandwidth_worst_hz == pytest.approx(expected_hz, abs=0.02)


def test_lopes5_gravity_torques_match_planar_statics(model):
    h, k, g = 0.4, 0.9, 9.81
    q = model.leg_configuration(h, k, 'left')
    tau = model.gravity_torques(q)
    ih, ik = model.sagittal_indices('left')
    # Independent: torque holding the leg = d(potential)/dq with V = g sum m_i z_i.
    v_of = lambda hh, kk: g * (M1 * -C1 * np.cos(hh) + M2 * (-L1 * np.cos(hh) - C2 * np.cos(hh - kk)))  # noqa: E731
    eps = 1e-6
    assert tau[ih] == pytest.approx((v_of(h + eps, k) - v_of(h - eps, k)) / (2 * eps), rel=1e-6)
    assert tau[ik] == pytest.approx((v_of(h, k + eps) - v_of(h, k - eps)) / (2 * eps), rel=1e-6)
    assert tau[LOPES_JOINT_NAMES.index('pelvis_vertical')] == pytest.approx(model.vertical_weight_n())


def test_model_input_validation(model):
    with pytest.raises(ValueError, match='q must be'):
        model.sagittal_jacobian(np.zeros(8), 'left')
    with pytest.raises(ValueError, match='q must be'):
        model.gravity_torques(np.full(9, np.nan))
    with pytest.raises(ValueError, match='side'):
        model.sagittal_jacobian(model.neutral(), 'middle')
