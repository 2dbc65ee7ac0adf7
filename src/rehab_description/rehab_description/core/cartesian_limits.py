"""Cartesian stiffness and reflected-mass limits of an SEA-driven leg (thesis App. B).

Pure numpy on a 2x2 sagittal Jacobian J = d[x, z]/d[hip_flexion, knee_flexion] (m/rad).

Choices where the thesis is silent (tested in test_lopes_cartesian_limits.py):
- Eigenvalues of K_x (B.1) and M_x (B.4) are computed from the always-finite inverses
  C_x = J K_phi^-1 J^T (compliance, m/N) and Lambda = J M_phi^-1 J^T (mobility, 1/kg); an eigenvalue
  of zero there gives an infinite stiffness or mass (singular posture, e.g. the fully extended knee).
- The bound for a virtual spring along a unit direction u is 1 / (u^T C_x u) (N/m): the stiffness felt
  along u when the joints render K_phi and the orthogonal direction is free. When the K_x ellipse is
  aligned with u this equals the eigenvalue, which is the thesis's worst case (200 N/m horizontal,
  full extension, 155 N m/rad).
- Bandwidths use f = sqrt(K_virtual / m) / (2 pi) (thesis §2.4.2) with the smallest (best case) and
  largest (worst case) eigenvalue of M_x.
"""
from dataclasses import dataclass

import numpy as np

__all__ = [
    'CartesianBounds', 'cartesian_bounds', 'cartesian_compliance', 'cartesian_mass',
    'cartesian_stiffness', 'directional_mass', 'directional_stiffness_bound', 'joint_stiffness_matrix',
    'mass_eigenvalues', 'stiffness_eigenvalues', 'vmc_bandwidth_hz',
]

_HORIZONTAL = np.array([1.0, 0.0])
_VERTICAL = np.array([0.0, 1.0])
_SINGULAR_COND = 1e12


@dataclass(frozen=True)
class CartesianBounds:
    """App. B limits at the ankle for one posture (all from thesis eqs. (B.1), (B.4))."""

    stiffness_eigenvalues_n_m: np.ndarray      # (2,) ascending eigenvalues of K_x, N/m (inf if singular)
    stiffness_min_n_m: float                   # worst direction, smallest eigenvalue of K_x, N/m
    step_length_stiffness_bound_n_m: float     # horizontal bound 1/(e_x^T C_x e_x), N/m
    step_height_stiffness_bound_n_m: float     # vertical bound 1/(e_z^T C_x e_z), N/m (inf if singular)
    mass_eigenvalues_kg: np.ndarray            # (2,) ascending eigenvalues of M_x, kg (inf if singular)
    step_length_bandwidth_best_hz: float       # sqrt(K_len / lambda_min(M_x)) / 2pi, Hz
    step_length_bandwidth_worst_hz: float      # sqrt(K_len / lambda_max(M_x)) / 2pi, Hz
    step_height_bandwidth_best_hz: float       # sqrt(K_height / lambda_min(M_x)) / 2pi, Hz
    step_height_bandwidth_worst_hz: float      # sqrt(K_height / lambda_max(M_x)) / 2pi, Hz


def joint_stiffness_matrix(joint_stiffness_nm_rad: 'float | np.ndarray') -> np.ndarray:
    """Return the 2x2 joint stiffness K_phi (N m/rad) from a scalar, a (2,) diagonal or a (2, 2) matrix."""
    k = np.asarray(joint_stiffness_nm_rad, dtype=float)
    if k.ndim == 0:
        k = np.diag([float(k), float(k)])
    elif k.shape == (2,):
        k = np.diag(k)
    if k.shape != (2, 2) or not np.all(np.isfinite(k)):
        raise ValueError(f'joint_stiffness_nm_rad must be finite scalar, (2,) or (2, 2), got {k.shape}')
    if np.any(np.linalg.eigvalsh(0.5 * (k + k.T)) <= 0.0):
        raise ValueError('joint_stiffness_nm_rad must be positive definite')
    return k


def _check_jac(jac: np.ndarray) -> np.ndarray:
    j = np.asarray(jac, dtype=float)
    if j.shape != (2, 2) or not np.all(np.isfinite(j)):
        raise ValueError(f'jacobian must be a finite (2, 2) array, got shape {j.shape}')
    return j


def cartesian_compliance(jac: np.ndarray, joint_stiffness_nm_rad: 'float | np.ndarray') -> np.ndarray:
    """Return C_x = J K_phi^-1 J^T (m/N), the inverse of K_x of thesis eq. (B.1)."""
    j = _check_jac(jac)
    return j @ np.linalg.solve(joint_stiffness_matrix(joint_stiffness_nm_rad), j.T)


def _inverse_nonsingular(jac: np.ndarray, what: str) -> np.ndarray:
    if np.linalg.cond(jac) > _SINGULAR_COND:
        raise ValueError(f'{what}: jacobian is singular at this posture (knee fully extended?)')
    return np.linalg.inv(jac)


def cartesian_stiffness(jac: np.ndarray, joint_stiffness_nm_rad: 'float | np.ndarray') -> np.ndarray:
    """Return K_x = J^-T K_phi J^-1 (N/m). Implements thesis eq. (B.1).

    Raises:
        ValueError: at a singular posture, where K_x is unbounded.
    """
    j_inv = _inverse_nonsingular(_check_jac(jac), 'cartesian_stiffness')
    return j_inv.T @ joint_stiffness_matrix(joint_stiffness_nm_rad) @ j_inv


def cartesian_mass(jac: np.ndarray, mass_matrix_kg_m2: np.ndarray) -> np.ndarray:
    """Return M_x = J^-T M_phi J^-1 (kg). Implements thesis eq. (B.4).

    Raises:
        ValueError: at a singular posture, where M_x is unbounded.
    """
    j_inv = _inverse_nonsingular(_check_jac(jac), 'cartesian_mass')
    return j_inv.T @ np.asarray(mass_matrix_kg_m2, dtype=float) @ j_inv


def _inverted_eigs(sym: np.ndarray) -> np.ndarray:
    lam = np.linalg.eigvalsh(0.5 * (sym + sym.T))
    scale = max(float(lam[-1]), 1e-300)
    with np.errstate(divide='ignore'):
        out = np.where(lam > 1e-12 * scale, 1.0 / np.maximum(lam, 1e-300), np.inf)
    return np.sort(out)


def stiffness_eigenvalues(jac: np.ndarray, joint_stiffness_nm_rad: 'float | np.ndarray') -> np.ndarray:
    """Return the ascending eigenvalues of K_x (N/m), thesis eq. (B.1); inf in a singular direction."""
    return _inverted_eigs(cartesian_compliance(jac, joint_stiffness_nm_rad))


def mass_eigenvalues(jac: np.ndarray, mass_matrix_kg_m2: np.ndarray) -> np.ndarray:
    """Return the ascending eigenvalues of M_x (kg), thesis eq. (B.4); inf in a singular direction."""
    j = _check_jac(jac)
    mobility = j @ np.linalg.solve(np.asarray(mass_matrix_kg_m2, dtype=float), j.T)
    return _inverted_eigs(mobility)


def directional_stiffness_bound(jac: np.ndarray, joint_stiffness_nm_rad: 'float | np.ndarray',
                                direction: np.ndarray) -> float:
    """Return 1 / (u^T C_x u) (N/m), the largest stiffness the joints can show along unit u (App. B)."""
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    c = float(u @ cartesian_compliance(jac, joint_stiffness_nm_rad) @ u)
    return float('inf') if c <= 0.0 else 1.0 / c


def directional_mass(jac: np.ndarray, mass_matrix_kg_m2: np.ndarray, direction: np.ndarray) -> float:
    """Return 1 / (u^T J M_phi^-1 J^T u) (kg), the mass felt along unit u (from thesis eq. (B.4))."""
    u = np.asarray(direction, dtype=float)
    u = u / np.linalg.norm(u)
    j = _check_jac(jac)
    lam = float(u @ j @ np.linalg.solve(np.asarray(mass_matrix_kg_m2, dtype=float), j.T) @ u)
    return float('inf') if lam <= 0.0 else 1.0 / lam


def vmc_bandwidth_hz(virtual_stiffness_n_m: float, mass_kg: float) -> float:
    """Return f = sqrt(K_virtual / m) / (2 pi) (Hz), thesis §2.4.2; 0 for an infinite mass."""
    if virtual_stiffness_n_m < 0.0 or not mass_kg > 0.0:
        raise ValueError(f'virtual_stiffness_n_m must be >= 0 and mass_kg > 0, got '
                         f'{virtual_stiffness_n_m}, {mass_kg}')
    return float(np.sqrt(virtual_stiffness_n_m / mass_kg) / (2.0 * np.pi))


def cartesian_bounds(jac: np.ndarray, mass_matrix_kg_m2: np.ndarray,
                     joint_stiffness_nm_rad: 'float | np.ndarray' = 155.0,
                     step_length_stiffness_n_m: float = 700.0,
                     step_height_stiffness_n_m: float = 1500.0) -> CartesianBounds:
    """Return the App. B stiffness bounds and VMC bandwidths for one posture.

    Implements thesis eqs. (B.1), (B.4) and f = sqrt(K/m)/(2 pi).

    Args:
        jac: (2, 2) sagittal ankle Jacobian, m/rad.
        mass_matrix_kg_m2: (2, 2) joint-space mass matrix of hip and knee flexion, kg m^2.
        joint_stiffness_nm_rad: joint stiffness limit (scalar, (2,) or (2, 2)), N m/rad.
        step_length_stiffness_n_m: horizontal virtual stiffness for the bandwidths, N/m.
        step_height_stiffness_n_m: vertical virtual stiffness for the bandwidths, N/m.

    Returns:
        CartesianBounds.
    """
    k_eigs = stiffness_eigenvalues(jac, joint_stiffness_nm_rad)
    m_eigs = mass_eigenvalues(jac, mass_matrix_kg_m2)
    return CartesianBounds(
        stiffness_eigenvalues_n_m=k_eigs,
        stiffness_min_n_m=float(k_eigs[0]),
        step_length_stiffness_bound_n_m=directional_stiffness_bound(jac, joint_stiffness_nm_rad, _HORIZONTAL),
        step_height_stiffness_bound_n_m=directional_stiffness_bound(jac, joint_stiffness_nm_rad, _VERTICAL),
        mass_eigenvalues_kg=m_eigs,
        step_length_bandwidth_best_hz=vmc_bandwidth_hz(step_length_stiffness_n_m, float(m_eigs[0])),
        step_length_bandwidth_worst_hz=vmc_bandwidth_hz(step_length_stiffness_n_m, float(m_eigs[1])),
        step_height_bandwidth_best_hz=vmc_bandwidth_hz(step_height_stiffness_n_m, float(m_eigs[0])),
        step_height_bandwidth_worst_hz=vmc_bandwidth_hz(step_height_stiffness_n_m, float(m_eigs[1])),
    )
