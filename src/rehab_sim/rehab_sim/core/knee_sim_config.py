"""Physical parameters of the simulated 1-DoF knee orthosis and its wearer.

Sources: report ch. 1.2 (DC motor + harmonic drive, n = 120, 50 Nm and 110 deg/s at
the joint), report §3.1 (shank pendulum I th'' = -m g l sin th - b th' + u, wearer PID
eq. (3.1)), report Appendix [6] EstimatedTorqueFct (rotor 0.134e-4 and harmonic drive
0.360e-4 kg m^2 reflected through n; leg inertia m l^2 / 3).

Choices where the seed is silent (tested in test_knee_sim_*):
- Shank: 4 kg, leg length 0.5 m as a uniform rod -> COM 0.25 m, I = m L^2 / 3 = 0.333 kg m^2
  about the knee (the report's m l^2 / 3), damping b = 0.2 N m s/rad.
- Arm: 1.5 kg, COM 0.2 m, 0.08 kg m^2 about the hinge; viscous 0.3 N m s/rad.
- Dry friction: the report §4.1.3 tables are motor voltages (half-difference of the flexing
  and extension columns ~0.1 V); we use torques 1.5 N m in extension (theta' > 0) and
  1.0 N m in flexion (theta' < 0), smoothed by tanh(v / 0.02 rad/s).
- Speed limit: above (1 - speed_derating_fraction) * speed_limit_rad_s the motor torque that
  drives further in the direction of motion is derated linearly to zero at the limit
  (back-EMF of a current-limited amplifier); braking torque is never derated.
- Cuff: 800 N m/rad, 8 N m s/rad at a lever arm of 0.3 m (sensor F = torque / lever).
- Wearer PID (eq. (3.1)) on the shank angle, D term on the analytic desired velocity:
  kp 400 N m/rad, ki 800 N m/(rad s), kd 40 N m s/rad, saturated at +-60 N m (plausible
  knee flexion/extension torque for swing movements). Routh check with total inertia J:
  kd kp > J ki holds for J < 20 kg m^2.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
import math


@dataclass(frozen=True)
class KneeSimConfig:
    """Orthosis + wearer parameters (units in the field names)."""

    timestep_s: float = 0.001                    # MuJoCo timestep, s
    gravity_m_s2: float = 9.81                   # gravity, m/s^2
    # Orthosis drive (report ch. 1.2, Appendix [6]).
    gear_ratio: float = 120.0                    # harmonic drive ratio n, -
    motor_rotor_inertia_kgm2: float = 0.134e-4   # rotor inertia at motor side, kg m^2
    harmonic_drive_inertia_kgm2: float = 0.360e-4  # wave generator inertia at motor side, kg m^2
    torque_limit_nm: float = 50.0                # joint torque limit, N m
    speed_limit_rad_s: float = math.radians(110.0)  # joint speed limit, rad/s
    speed_derating_fraction: float = 0.1         # derating band / speed limit, -
    # Orthosis arm.
    arm_mass_kg: float = 1.5                     # arm mass, kg
    arm_com_m: float = 0.2                       # arm COM distance from the hinge, m
    arm_inertia_kgm2: float = 0.08               # arm inertia about the hinge (no gear), kg m^2
    arm_viscous_nms_rad: float = 0.3             # viscous friction, N m s/rad
    friction_extension_nm: float = 1.5           # dry friction for theta' > 0, N m
    friction_flexion_nm: float = 1.0             # dry friction for theta' < 0, N m
    friction_smoothing_rad_s: float = 0.02       # tanh smoothing velocity, rad/s
    # Wearer shank (report §3.1).
    shank_mass_kg: float = 4.0                   # shank + foot mass m, kg
    shank_com_m: float = 0.25                    # COM distance l from the knee, m
    shank_inertia_kgm2: float = 4.0 * 0.5 ** 2 / 3.0  # inertia I about the knee, kg m^2
    shank_damping_nms_rad: float = 0.2           # damping b, N m s/rad
    # Cuff coupling and force sensor.
    cuff_stiffness_nm_rad: float = 800.0         # rotational cuff stiffness, N m/rad
    cuff_damping_nms_rad: float = 8.0            # rotational cuff damping, N m s/rad
    cuff_lever_arm_m: float = 0.3                # sensor lever arm, m
    force_noise_std_n: float = 0.1               # Gaussian sensor noise std, N
    # Simulated wearer, PID of report eq. (3.1).
    wearer_enabled: bool = True                  # False: shank torque is zero
    wearer_kp_nm_rad: float = 400.0              # proportional gain, N m/rad
    wearer_ki_nm_rad_s: float = 800.0            # integral gain, N m/(rad s)
    wearer_kd_nms_rad: float = 40.0              # derivative gain, N m s/rad
    wearer_torque_limit_nm: float = 60.0         # voluntary torque saturation, N m

    @property
    def reflected_inertia_kgm2(self) -> float:
        """Motor + harmonic drive inertia at the joint, (I_rotor + I_HD) n^2, kg m^2."""
        return (self.motor_rotor_inertia_kgm2 + self.harmonic_drive_inertia_kgm2) * self.gear_ratio ** 2

    @property
    def orthosis_inertia_kgm2(self) -> float:
        """Total orthosis inertia about the joint (reflected + arm), kg m^2."""
        return self.reflected_inertia_kgm2 + self.arm_inertia_kgm2

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == 'wearer_enabled':
                if not isinstance(v, bool):
                    raise ValueError(f'wearer_enabled must be a bool, got {v!r}')
                continue
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f'{f.name} must be a finite number, got {v!r}')
        positive = ('timestep_s', 'gear_ratio', 'torque_limit_nm', 'speed_limit_rad_s',
                    'arm_inertia_kgm2', 'shank_mass_kg', 'shank_com_m', 'shank_inertia_kgm2',
                    'cuff_stiffness_nm_rad', 'cuff_lever_arm_m', 'friction_smoothing_rad_s',
                    'wearer_torque_limit_nm')
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        nonneg = ('gravity_m_s2', 'motor_rotor_inertia_kgm2', 'harmonic_drive_inertia_kgm2',
                  'arm_mass_kg', 'arm_com_m', 'arm_viscous_nms_rad', 'friction_extension_nm',
                  'friction_flexion_nm', 'shank_damping_nms_rad', 'cuff_damping_nms_rad',
                  'force_noise_std_n', 'wearer_kp_nm_rad', 'wearer_ki_nm_rad_s',
                  'wearer_kd_nms_rad')
        for name in nonneg:
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        if self.timestep_s > 0.01:
            raise ValueError(f'timestep_s must be <= 0.01, got {self.timestep_s}')
        if not 0.0 < self.speed_derating_fraction <= 1.0:
            raise ValueError('speed_derating_fraction must be in (0, 1], '
                             f'got {self.speed_derating_fraction}')
        if self.arm_inertia_kgm2 <= self.arm_mass_kg * self.arm_com_m ** 2:
            raise ValueError('arm_inertia_kgm2 must be > arm_mass_kg * arm_com_m^2 '
                             f'(parallel axis), got {self.arm_inertia_kgm2}')
        if self.shank_inertia_kgm2 <= self.shank_mass_kg * self.shank_com_m ** 2:
            raise ValueError('shank_inertia_kgm2 must be > shank_mass_kg * shank_com_m^2 '
                             f'(parallel axis), got {self.shank_inertia_kgm2}')
