"""LOPES series elastic actuator data per actuated DoF (thesis Table A.2 and App. A text).

Rotary joints: two pretensioned compression springs on a disc give K = 2 k_s r_d^2 (N m/rad),
155 N m/rad for hip and knee flexion (App. A). Choices where the thesis is silent:
- ASSUMED: the translatory sideways SEA uses the same two-spring arrangement, stiffness 2 k_s (N/m).
- ASSUMED: back/forward has no spring data in Table A.2; it gets the sideways k_s and r_d.
- The vertical pelvis DoF is passive (weight-compensated) and has no actuator.
"""
from dataclasses import dataclass

__all__ = ['LOPES_ACTUATORS', 'SeaSpec', 'sea_spec_for_joint']


@dataclass(frozen=True)
class SeaSpec:
    """Table A.2 entry of one LOPES SEA (values in exoskeleton coordinates)."""

    dof: str                       # Table A.2 DoF name
    rotary: bool                   # True: rotary joint (N m/rad); False: translatory (N/m)
    power_w: float                 # DoF power, W
    reflected_inertia: float       # J_A in kg m^2 (rotary) or m_A in kg (translatory)
    disc_radius_m: float           # r_d, m
    spring_constant_n_m: float     # k_s of each of the two springs, N/m
    assumed: bool = False          # True where a value is not in Table A.2

    def __post_init__(self) -> None:
        """Validate the entry."""
        for name in ('power_w', 'reflected_inertia', 'disc_radius_m', 'spring_constant_n_m'):
            value = getattr(self, name)
            if not value > 0.0:
                raise ValueError(f'{name} must be > 0, got {value}')

    @property
    def stiffness(self) -> float:
        """Return the SEA stiffness: 2 k_s r_d^2 (N m/rad, App. A) if rotary, else 2 k_s (N/m, ASSUMED)."""
        if self.rotary:
            return 2.0 * self.spring_constant_n_m * self.disc_radius_m ** 2
        return 2.0 * self.spring_constant_n_m


_HIP_FLEX = SeaSpec('flex/ext hip', True, 567.0, 0.13, 0.047, 35.1e3)
_KNEE = SeaSpec('flex/ext knee', True, 567.0, 0.13, 0.047, 35.1e3)
_HIP_ABD = SeaSpec('ab/ad hip', True, 567.0, 0.13, 0.047, 57.2e3)
_LEFT_RIGHT = SeaSpec('left/right', False, 690.0, 1.2, 0.098, 3.98e3)
_BACK_FORWARD = SeaSpec('back/forward', False, 250.0, 2.3, 0.098, 3.98e3, assumed=True)

#: URDF joint name -> SeaSpec, for the eight actuated DoFs.
LOPES_ACTUATORS: dict = {
    'pelvis_forward': _BACK_FORWARD,
    'pelvis_sideways': _LEFT_RIGHT,
    'left_hip_abduction': _HIP_ABD,
    'left_hip_flexion': _HIP_FLEX,
    'left_knee_flexion': _KNEE,
    'right_hip_abduction': _HIP_ABD,
    'right_hip_flexion': _HIP_FLEX,
    'right_knee_flexion': _KNEE,
}


def sea_spec_for_joint(joint_name: str) -> SeaSpec:
    """Return the Table A.2 SeaSpec of an actuated URDF joint.

    Raises:
        ValueError: for an unknown or passive joint (e.g. pelvis_vertical).
    """
    try:
        return LOPES_ACTUATORS[joint_name]
    except KeyError:
        raise ValueError(f'joint_name must be an actuated LOPES joint, got {joint_name!r}') from None
