"""Virtual Model Control at the LOPES ankle: step length and step height springs (thesis §2.3.3, App. B).

F = K (x_ref - x) + D (v_ref - v) in the sagittal plane (x forward, z up, relative to the hip centre),
tau = J^T F on hip and knee flexion, which feeds tau_L,ref of the joint SEAs. No gravity or Coriolis
compensation by default (LOPES-5, App. B: "felt unnatural").

Choices where the thesis is silent (all tested in test_vmc_core.py):
- Passivity of the springs is checked as a matrix bound: J^T K_v J <= K_phi (K_phi = joint stiffness
  limit, 155 N m/rad from the SEA spring) <=> rho = lambda_max(K_v C_x) <= 1, C_x = J K_phi^-1 J^T.
  For one spring along u this is K <= 1/(u^T C_x u), the App. B worst-case bound (200 N/m horizontal
  at full extension). If rho > 1 both stiffnesses (and dampings) are scaled by 1/rho unless
  allow_exceed_bound is set; bound_exceeded is reported either way (the thesis saw 700/1500 N/m
  tolerated by healthy subjects, but advises against relying on that with patients).
- Reference scaling (step length / height): x_ref' = origin + scale (x_ref - origin) per axis, about
  step_length_origin_m / step_height_origin_m (default: ankle under the hip at full extension).
- ASSUMED: each force component is clipped to +-max_force_n (safety, not in the thesis).
"""
from dataclasses import dataclass
from typing import Any, Optional, Protocol

import numpy as np

__all__ = ['LegModel', 'VirtualModelController', 'VmcConfig', 'VmcOutput']


class LegModel(Protocol):
    """What VMC needs from a model (rehab_description.lopes_model.LopesModel satisfies it)."""

    nv: int

    def sagittal_indices(self, side: str) -> tuple: ...
    def sagittal_jacobian(self, q: np.ndarray, side: str) -> np.ndarray: ...
    def ankle_sagittal(self, q: np.ndarray, side: str) -> np.ndarray: ...
    def gravity_torques(self, q: np.ndarray) -> np.ndarray: ...
    def cartesian_bounds(self, q: np.ndarray, side: str, joint_stiffness_nm_rad: float,
                         step_length_stiffness_n_m: float, step_height_stiffness_n_m: float) -> Any: ...


@dataclass(frozen=True)
class VmcConfig:
    """VMC parameters. Defaults stay below the 200 N/m worst case of App. B (155 N m/rad joints)."""

    step_length_stiffness_n_m: float = 150.0   # horizontal virtual spring, N/m
    step_height_stiffness_n_m: float = 150.0   # vertical virtual spring, N/m
    step_length_damping_n_s_m: float = 0.0     # horizontal virtual damper, N s/m
    step_height_damping_n_s_m: float = 0.0     # vertical virtual damper, N s/m
    step_length_scale: float = 1.0             # reference scaling about step_length_origin_m, 1
    step_height_scale: float = 1.0             # reference scaling about step_height_origin_m, 1
    step_length_origin_m: float = 0.0          # ankle x (rel. hip) left fixed by the scaling, m
    step_height_origin_m: float = -0.80        # ankle z (rel. hip) left fixed by the scaling, m
    joint_stiffness_limit_nm_rad: float = 155.0  # passivity limit of hip/knee SEAs (App. A), N m/rad
    allow_exceed_bound: bool = False           # True: do not scale springs down when rho > 1
    max_force_n: float = 300.0                 # ASSUMED: clip of each force component, N
    gravity_compensation: bool = False         # optional g(q) feedforward, "felt unnatural" (App. B)

    def __post_init__(self) -> None:
        """Validate every field; raise ValueError naming the field."""
        for name in ('step_length_stiffness_n_m', 'step_height_stiffness_n_m',
                     'step_length_damping_n_s_m', 'step_height_damping_n_s_m'):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0.0):
                raise ValueError(f'{name} must be finite and >= 0, got {value}')
        for name in ('step_length_scale', 'step_height_scale', 'joint_stiffness_limit_nm_rad',
                     'max_force_n'):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} must be finite and > 0, got {value}')
        for name in ('step_length_origin_m', 'step_height_origin_m'):
            value = getattr(self, name)
            if not np.isfinite(value):
                raise ValueError(f'{name} must be finite, got {value}')
        for name in ('allow_exceed_bound', 'gravity_compensation'):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f'{name} must be a bool, got {getattr(self, name)!r}')


@dataclass(frozen=True)
class VmcOutput:
    """One VMC step (arrays are copies, safe to keep)."""

    force_n: np.ndarray            # (2,) [F_x, F_z] on the ankle, N
    joint_torque_nm: np.ndarray    # (2,) [hip_flexion, knee_flexion] = J^T F (+ g if enabled), N m
    tau_nm: np.ndarray             # (nv,) the same scattered into the full joint vector, N m
    ankle_m: np.ndarray            # (2,) ankle [x, z] relative to the hip, m
    ankle_ref_m: np.ndarray        # (2,) scaled reference, m
    stiffness_n_m: np.ndarray      # (2,) stiffness actually applied [length, height], N/m
    bound_utilization: float       # rho = lambda_max(K_v C_x); <= 1 means J^T K_v J <= K_phi
    bound_exceeded: bool           # requested springs exceed the posture bound (rho > 1)
    clamped: bool                  # springs were scaled down by 1/rho
    force_saturated: bool          # a force component hit max_force_n
    bounds: Any                    # CartesianBounds of App. B at this posture


class VirtualModelController:
    """Cartesian virtual springs/dampers at one ankle, tau = J^T F (thesis §2.3.3, eq. (B.1))."""

    def __init__(self, config: VmcConfig, model: LegModel, side: str = 'left') -> None:
        """Bind a config, a leg model and a side ('left' or 'right'); allocate buffers."""
        if side not in ('left', 'right'):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.config = config
        self.model = model
        self.side = side
        self._idx = list(model.sagittal_indices(side))
        self._k = np.array([config.step_length_stiffness_n_m, config.step_height_stiffness_n_m])
        self._d = np.array([config.step_length_damping_n_s_m, config.step_height_damping_n_s_m])
        self._scale = np.array([config.step_length_scale, config.step_height_scale])
        self._origin = np.array([config.step_length_origin_m, config.step_height_origin_m])
        self._ref = np.zeros(2)
        self._force = np.zeros(2)
        self._tau = np.zeros(model.nv)

    def scaled_reference(self, ankle_ref_m: np.ndarray) -> np.ndarray:
        """Return origin + scale (ref - origin) per axis, (2,) m (step length / height scaling)."""
        ref = np.asarray(ankle_ref_m, dtype=float)
        if ref.shape != (2,) or not np.all(np.isfinite(ref)):
            raise ValueError(f'ankle_ref_m must be a finite (2,) array, got {ref!r}')
        np.multiply(self._scale, ref - self._origin, out=self._ref)
        self._ref += self._origin
        return self._ref.copy()

    def utilization(self, jac: np.ndarray) -> float:
        """Return rho = lambda_max(K_v C_x), C_x = J K_phi^-1 J^T; rho <= 1 <=> J^T K_v J <= K_phi."""
        compliance = jac @ jac.T / self.config.joint_stiffness_limit_nm_rad
        sk = np.sqrt(self._k)
        return float(np.max(np.linalg.eigvalsh(sk[:, None] * compliance * sk[None, :])))

    def step(self, q: np.ndarray, v: np.ndarray, ankle_ref_m: np.ndarray,
             ankle_ref_vel_m_s: Optional[np.ndarray] = None) -> VmcOutput:
        """Compute the VMC joint torques for one control tick.

        Implements F = K (x_ref - x) + D (v_ref - v), tau = J^T F (thesis §2.3.3 / App. B).

        Args:
            q: (nq,) configuration, m / rad.
            v: (nv,) joint velocities, m/s / rad/s.
            ankle_ref_m: (2,) unscaled reference ankle [x, z] relative to the hip, m.
            ankle_ref_vel_m_s: (2,) reference ankle velocity, m/s (default zero; scaled like the path).

        Returns:
            VmcOutput.
        """
        cfg = self.config
        va = np.asarray(v, dtype=float)
        if va.shape != (self.model.nv,) or not np.all(np.isfinite(va)):
            raise ValueError(f'v must be a finite ({self.model.nv},) array, got shape {va.shape}')
        ref = self.scaled_reference(ankle_ref_m)
        ref_vel = np.zeros(2) if ankle_ref_vel_m_s is None else self._scale * np.asarray(
            ankle_ref_vel_m_s, dtype=float)
        jac = self.model.sagittal_jacobian(q, self.side)
        ankle = self.model.ankle_sagittal(q, self.side)
        ankle_vel = jac @ va[self._idx]
        rho = self.utilization(jac)
        exceeded = rho > 1.0
        clamped = exceeded and not cfg.allow_exceed_bound
        gain = 1.0 / rho if clamped else 1.0
        k_eff = gain * self._k
        self._force[:] = k_eff * (ref - ankle) + gain * self._d * (ref_vel - ankle_vel)
        saturated = bool(np.any(np.abs(self._force) > cfg.max_force_n))
        np.clip(self._force, -cfg.max_force_n, cfg.max_force_n, out=self._force)
        joint_torque = jac.T @ self._force
        if cfg.gravity_compensation:
            joint_torque += self.model.gravity_torques(q)[self._idx]
        self._tau[:] = 0.0
        self._tau[self._idx] = joint_torque
        bounds = self.model.cartesian_bounds(q, self.side, cfg.joint_stiffness_limit_nm_rad,
                                             float(k_eff[0]), float(k_eff[1]))
        return VmcOutput(force_n=self._force.copy(), joint_torque_nm=joint_torque, tau_nm=self._tau.copy(),
                         ankle_m=ankle, ankle_ref_m=ref, stiffness_n_m=k_eff, bound_utilization=rho,
                         bound_exceeded=bool(exceeded), clamped=bool(clamped), force_saturated=saturated,
                         bounds=bounds)
