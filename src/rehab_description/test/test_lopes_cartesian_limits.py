"""Pure App. B functions (thesis eqs. (B.1), (B.4)) on hand-made Jacobians, and their input rules."""
import numpy as np
import pytest

from rehab_description.core import cartesian_limits as cl
from rehab_description.core.lopes_actuators import SeaSpec

JAC = np.array([[0.5, -0.2], [0.3, -0.35]])
MPHI = np.array([[1.0, -0.3], [-0.3, 0.2]])


def test_b1_and_compliance_are_inverses():
    k_phi = np.diag([155.0, 120.0])
    kx = cl.cartesian_stiffness(JAC, k_phi)
    assert np.allclose(kx @ cl.cartesian_compliance(JAC, k_phi), np.eye(2))
    # Virtual work: tau = J^T F with F = K_x dx and dx = J dq gives tau = K_phi dq.
    dq = np.array([0.01, -0.02])
    assert np.allclose(JAC.T @ (kx @ (JAC @ dq)), k_phi @ dq)
    assert np.allclose(cl.stiffness_eigenvalues(JAC, k_phi), np.linalg.eigvalsh(kx))


def test_b4_eigenvalues_and_directional_mass():
    mx = cl.cartesian_mass(JAC, MPHI)
    assert np.allclose(cl.mass_eigenvalues(JAC, MPHI), np.linalg.eigvalsh(mx))
    u = np.array([1.0, 0.0])
    assert cl.directional_mass(JAC, MPHI, u) == pytest.approx(1.0 / np.linalg.inv(mx)[0, 0])


def test_directional_bound_equals_eigenvalue_when_aligned():
    jac = np.diag([0.4, 0.8])
    assert cl.directional_stiffness_bound(jac, 1.0, [1.0, 0.0]) == pytest.approx(1 / 0.16)
    assert cl.directional_stiffness_bound(jac, 1.0, [0.0, 2.0]) == pytest.approx(1 / 0.64)
    assert cl.stiffness_eigenvalues(jac, 1.0) == pytest.approx([1 / 0.64, 1 / 0.16])


def test_singular_posture_gives_infinite_not_nan():
    jac = np.array([[0.8, -0.37], [0.0, 0.0]])
    assert np.isinf(cl.stiffness_eigenvalues(jac, 155.0)[1])
    assert np.isinf(cl.mass_eigenvalues(jac, MPHI)[1])
    b = cl.cartesian_bounds(jac, MPHI, 155.0, 700.0, 1500.0)
    assert b.step_length_bandwidth_worst_hz == 0.0
    with pytest.raises(ValueError, match='singular'):
        cl.cartesian_mass(jac, MPHI)


@pytest.mark.parametrize('bad', [0.0, -1.0, [155.0, -1.0], np.nan, np.ones((3, 3))])
def test_joint_stiffness_rule(bad):
    with pytest.raises(ValueError, match='joint_stiffness_nm_rad'):
        cl.joint_stiffness_matrix(bad)


def test_jacobian_rule():
    with pytest.raises(ValueError, match='jacobian'):
        cl.cartesian_compliance(np.ones((2, 3)), 1.0)
    with pytest.raises(ValueError, match='jacobian'):
        cl.cartesian_compliance(np.full((2, 2), np.inf), 1.0)


def test_bandwidth_rule():
    assert cl.vmc_bandwidth_hz(700.0, np.inf) == 0.0
    with pytest.raises(ValueError, match='virtual_stiffness_n_m'):
        cl.vmc_bandwidth_hz(-1.0, 1.0)
    with pytest.raises(ValueError, match='mass_kg'):
        cl.vmc_bandwidth_hz(700.0, 0.0)


@pytest.mark.parametrize('field', ['power_w', 'reflected_inertia', 'disc_radius_m', 'spring_constant_n_m'])
def test_sea_spec_rules(field):
    kwargs = dict(dof='x', rotary=True, power_w=1.0, reflected_inertia=1.0, disc_radius_m=1.0,
                  spring_constant_n_m=1.0)
    kwargs[field] = 0.0
    with pytest.raises(ValueError, match=field):
        SeaSpec(**kwargs)
