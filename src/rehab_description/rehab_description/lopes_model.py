"""Pinocchio model of LOPES built once from the shared URDF (thesis App. A, App. B).

Arrays in, arrays out; no ROS imports. The sagittal quantities of App. B use the hip flexion and
knee flexion joints of one leg and the ankle frame position (x forward, z up) in world axes relative
to the hip joint centre. Choices where the thesis is silent:
- M_phi of (B.4) is the 2x2 hip/knee block of the full mass matrix (pelvis and ab/ad held by their
  actuators), which equals the planar 2-link mass matrix of Table A.1 at zero ab/ad.
- No gravity or Coriolis compensation is applied anywhere here (LOPES-5); gravity_torques() is offered
  for an optional compensation that the thesis reports "felt unnatural".
"""
from typing import Optional

import numpy as np
import pinocchio as pin

from rehab_description import urdf_path as _default_urdf_path
from rehab_description.core.cartesian_limits import (
    CartesianBounds,
    cartesian_bounds,
    cartesian_mass,
    cartesian_stiffness,
)

__all__ = ['LOPES_JOINT_NAMES', 'LopesModel', 'SIDES']

LOPES_JOINT_NAMES: tuple = (
    'pelvis_forward', 'pelvis_sideways', 'pelvis_vertical',
    'left_hip_abduction', 'left_hip_flexion', 'left_knee_flexion',
    'right_hip_abduction', 'right_hip_flexion', 'right_knee_flexion',
)
SIDES: tuple = ('left', 'right')
_ROWS_XZ = [0, 2]


class LopesModel:
    """LOPES kinematics and dynamics (Pinocchio), model and data built once."""

    def __init__(self, urdf_path: Optional[str] = None) -> None:
        """Load the URDF (default: the package's lopes.urdf) and allocate the Pinocchio data."""
        self.urdf_path: str = urdf_path if urdf_path is not None else _default_urdf_path()
        self.model = pin.buildModelFromUrdf(self.urdf_path)
        self.data = self.model.createData()
        self.joint_names: tuple = tuple(self.model.names[1:])
        if self.joint_names != LOPES_JOINT_NAMES:
            raise ValueError(f'urdf_path must describe the LOPES joints {LOPES_JOINT_NAMES}, '
                             f'got {self.joint_names}')
        self.nq: int = self.model.nq
        self.nv: int = self.model.nv
        self._ankle_frame = {s: self.model.getFrameId(f'{s}_ankle') for s in SIDES}
        self._hip_joint = {s: self.model.getJointId(f'{s}_hip_flexion') for s in SIDES}
        self._sag_idx = {s: [self.model.joints[self.model.getJointId(f'{s}_{j}')].idx_v
                             for j in ('hip_flexion', 'knee_flexion')] for s in SIDES}
        self._q = np.zeros(self.nq)
        self._jac6 = np.zeros((6, self.nv))
        self._jac = np.zeros((2, 2))

    # ---- configurations -------------------------------------------------------------------------
    def _side(self, side: str) -> str:
        if side not in SIDES:
            raise ValueError(f'side must be one of {SIDES}, got {side!r}')
        return side

    def _config(self, q: np.ndarray) -> np.ndarray:
        qa = np.asarray(q, dtype=float)
        if qa.shape != (self.nq,) or not np.all(np.isfinite(qa)):
            raise ValueError(f'q must be a finite ({self.nq},) array, got shape {qa.shape}')
        self._q[:] = qa
        return self._q

    def neutral(self) -> np.ndarray:
        """Return the zero configuration (pelvis centred, legs straight down), (9,) m / rad."""
        return pin.neutral(self.model)

    def leg_configuration(self, hip_flexion_rad: float, knee_flexion_rad: float, side: str = 'left',
                          hip_abduction_rad: float = 0.0, q: Optional[np.ndarray] = None) -> np.ndarray:
        """Return a copy of q (default neutral) with one leg's joint angles set (rad)."""
        out = self.neutral() if q is None else np.array(q, dtype=float)
        s = self._side(side)
        for name, value in (('hip_abduction', hip_abduction_rad), ('hip_flexion', hip_flexion_rad),
                            ('knee_flexion', knee_flexion_rad)):
            out[self.model.joints[self.model.getJointId(f'{s}_{name}')].idx_q] = value
        return out

    def sagittal_indices(self, side: str) -> tuple:
        """Return the velocity indices (hip_flexion, knee_flexion) of one leg."""
        return tuple(self._sag_idx[self._side(side)])

    # ---- kinematics -----------------------------------------------------------------------------
    def ankle_position(self, q: np.ndarray, side: str) -> np.ndarray:
        """Return the ankle position in the world frame, (3,) m."""
        qq = self._config(q)
        pin.forwardKinematics(self.model, self.data, qq)
        pin.updateFramePlacements(self.model, self.data)
        return self.data.oMf[self._ankle_frame[self._side(side)]].translation.copy()

    def ankle_sagittal(self, q: np.ndarray, side: str) -> np.ndarray:
        """Return the ankle [x, z] relative to the hip joint centre in world axes, (2,) m."""
        p_ankle = self.ankle_position(q, side)
        p_hip = self.data.oMi[self._hip_joint[side]].translation
        return (p_ankle - p_hip)[_ROWS_XZ]

    def sagittal_jacobian(self, q: np.ndarray, side: str) -> np.ndarray:
        """Return J = d[x_ankle, z_ankle]/d[hip_flexion, knee_flexion], (2, 2) m/rad (thesis App. B)."""
        qq = self._config(q)
        s = self._side(side)
        self._jac6[:] = pin.computeFrameJacobian(self.model, self.data, qq, self._ankle_frame[s],
                                                 pin.LOCAL_WORLD_ALIGNED)
        self._jac[:] = self._jac6[np.ix_(_ROWS_XZ, self._sag_idx[s])]
        return self._jac.copy()

    # ---- dynamics -------------------------------------------------------------------------------
    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Return the joint-space mass matrix M_phi(q), (9, 9) in kg, kg m, kg m^2 (thesis eq. (B.2))."""
        m = pin.crba(self.model, self.data, self._config(q))
        return np.triu(m) + np.triu(m, 1).T

    def sagittal_mass_matrix(self, q: np.ndarray, side: str) -> np.ndarray:
        """Return the hip/knee flexion block of M_phi(q), (2, 2) kg m^2."""
        idx = self._sag_idx[self._side(side)]
        return self.mass_matrix(q)[np.ix_(idx, idx)]

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Return g(q) of thesis eq. (B.2), (9,) in N (prismatic) and N m (revolute)."""
        return pin.computeGeneralizedGravity(self.model, self.data, self._config(q)).copy()

    def moving_mass_kg(self, joint_name: str) -> float:
        """Return the total mass downstream of a joint (kg), e.g. 35 kg for pelvis_forward."""
        jid = self.model.getJointId(joint_name)
        if jid >= self.model.njoints:
            raise ValueError(f'joint_name must be a LOPES joint, got {joint_name!r}')
        return float(sum(self.model.inertias[j].mass for j in range(1, self.model.njoints)
                         if j == jid or jid in self.model.supports[j]))

    def vertical_weight_n(self) -> float:
        """Return the weight carried by the passive vertical DoF (N), the target of its compensation."""
        return self.moving_mass_kg('pelvis_vertical') * float(np.linalg.norm(self.model.gravity.linear))

    # ---- App. B ---------------------------------------------------------------------------------
    def cartesian_stiffness(self, q: np.ndarray, side: str,
                            joint_stiffness_nm_rad: 'float | np.ndarray') -> np.ndarray:
        """Return K_x = J^-T K_phi J^-1, (2, 2) N/m. Implements thesis eq. (B.1)."""
        return cartesian_stiffness(self.sagittal_jacobian(q, side), joint_stiffness_nm_rad)

    def cartesian_mass(self, q: np.ndarray, side: str) -> np.ndarray:
        """Return M_x = J^-T M_phi J^-1, (2, 2) kg. Implements thesis eq. (B.4)."""
        jac = self.sagittal_jacobian(q, side)
        return cartesian_mass(jac, self.sagittal_mass_matrix(q, side))

    def cartesian_bounds(self, q: np.ndarray, side: str, joint_stiffness_nm_rad: 'float | np.ndarray' = 155.0,
                         step_length_stiffness_n_m: float = 700.0,
                         step_height_stiffness_n_m: float = 1500.0) -> CartesianBounds:
        """Return the App. B stiffness bounds and VMC bandwidths at posture q (thesis eqs. (B.1), (B.4)).

        Args:
            q: (9,) configuration, m / rad.
            side: 'left' or 'right'.
            joint_stiffness_nm_rad: hip/knee joint stiffness limit, N m/rad (155 = SEA spring, App. A).
            step_length_stiffness_n_m: horizontal virtual stiffness, N/m.
            step_height_stiffness_n_m: vertical virtual stiffness, N/m.
        """
        jac = self.sagittal_jacobian(q, side)
        return cartesian_bounds(jac, self.sagittal_mass_matrix(q, side), joint_stiffness_nm_rad,
                                step_length_stiffness_n_m, step_height_stiffness_n_m)
