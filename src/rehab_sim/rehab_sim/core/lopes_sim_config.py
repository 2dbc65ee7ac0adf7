"""Parameters of the simulated LOPES exoskeleton (9 DoFs, 8 SEAs) and of its wearer.

SEA values come from rehab_sim.core.sea_params.lopes_joint_params (thesis Table A.2, §2.4.1;
thesis eq. (2.3)); this module only overrides what the node exposes as parameters. Wearer and
body-weight-support values are ASSUMPTIONS (the seeds give none); each is named below.

Wearer anthropometry (ASSUMED, Winter 2009 Table 4.1 segment fractions of body mass M):
thigh 0.100 M with its COM at 0.433 of the thigh length from the hip and radius of gyration
0.323 L about the COM; "leg and foot" 0.061 M, COM 0.606 L from the knee, radius of gyration
0.416 L; head-arms-trunk 0.678 M, carried by the pelvis frame. Segment lengths equal the
exoskeleton's (0.43 m thigh, 0.37 m shank, Table A.1): the wearer is aligned with the device.

Cuffs (ASSUMED, as knee_sim): a rotational spring-damper per leg joint between the wearer's
joint and the exoskeleton's, 800 Nm/rad and 8 Nm s/rad (soft tissue + strap compliance).

Wearer gait controller (ASSUMED): per joint tau = w_leg sat(g + kp (q_d - q) + kd (qd_d - qd)),
g = the bias (gravity + Coriolis) torque of the wearer's own leg, w_leg the leg's strength
(1 - weakness). Gains 400 Nm/rad and 40 Nm s/rad as the knee wearer (report eq. (3.1)) without
the integral term; saturation 120 / 100 / 80 Nm for hip flexion / knee / hip ab/ad.

Body-weight support (ASSUMED): the passive pelvis_vertical DoF gets
F_z = f m_v g - k z - c z', with m_v the total mass moving vertically (pelvis frame, both
exoskeleton legs and the whole wearer), f = bws_fraction (1 = full support, needed while the
treadmill contact is left out), k = 2000 N/m and c = 400 N s/m (the support's compliance).

Drive and transmission (rehab_sim.core.sea_params, sea_plant): the drive's inner PI
motor-velocity loop P_i, I_i of thesis eq. (2.5)/(2.7) (§2.4.1: P_i = 5, I_i = P_i/3) is set for
the rotary joints; the pelvis SEAs get P_i, I_i scaled by m_A/J_A as in lopes_joint_params. The
drive's motor-velocity filter T_d of eq. (2.7) (0 = w_A used directly, the LOPES case of §2.4.1)
is a time constant and applies unscaled to all 8 SEAs. The
non-ideal transmission of spec SEA-P4 (Coulomb friction with breakaway level, backlash, Bowden
cable elasticity, spring-pair preload) is NOT from the source (no values given, spec §6 item 9),
OFF by default, and applies to the six rotary leg SEAs only; the pelvis SEAs stay ideal.
0 means "off" for cable_stiffness_nm_rad (rigid cable) and spring_preload_torque_nm (the
springs never go slack); the preload torque T_p maps to the slack deflection d_0 = T_p/K.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
import math

from .sea_params import stiffness_from_springs

_BOOLS = ('restrained', 'wearer_enabled')


@dataclass(frozen=True)
class LopesSimConfig:
    """LOPES + wearer parameters (units in the field names)."""

    timestep_s: float = 0.001                    # MuJoCo step = SEA tick = control tick unit, s
    gravity_m_s2: float = 9.81                   # gravity, m/s^2
    # SEAs (thesis eq. (2.3), Table A.2); rotary values, the pelvis SEAs are scaled by m_A/J_A.
    viscous_friction_nms_rad: float = 4.0        # v, thesis §2.4.1, Nm/(rad/s)
    hip_knee_stiffness_nm_rad: float = stiffness_from_springs(35.1e3, 0.047)  # K = 2 k_s r_d^2, Nm/rad
    motor_torque_limit_nm: float = 40.0          # |tau_A| max, ASSUMED (sea_params), Nm
    motor_velocity_limit_rad_s: float = 14.0     # |omega_A,ref| max, ASSUMED (sea_params), rad/s
    drive_substep_s: float = 1e-4                # SeaPlant drive-PI / spring substep, s
    off_relax_rate_1_s: float = 10.0             # MODE_OFF: omega_ref = qd - rate (phi_A - phi_L), 1/s
    restrained: bool = False                     # exoskeleton joints locked at 0 (bandwidth test)
    # Drive inner PI (thesis eq. (2.5), §2.4.1), rotary values; pelvis scaled by m_A/J_A.
    drive_p_nms_rad: float = 5.0                 # P_i, Nm/(rad/s)
    drive_i_nm_rad: float = 5.0 / 3.0            # I_i, Nm/rad (= Nm/(rad/s) per s)
    drive_velocity_filter_s: float = 0.0         # T_d of eq. (2.7), all 8 SEAs, s (0 = off, LOPES)
    # Non-ideal transmission of the rotary SEAs (spec SEA-P4, NOT from the source, 0 = off).
    coulomb_friction_nm: float = 0.0             # motor-side kinetic Coulomb friction, Nm
    static_friction_nm: float = 0.0              # breakaway level, Nm (0 = the Coulomb level)
    backlash_rad: float = 0.0                    # total play width between motor and spring, rad
    cable_stiffness_nm_rad: float = 0.0          # Bowden cable in series, Nm/rad (0 = rigid)
    spring_preload_torque_nm: float = 0.0        # spring-pair pretension torque, Nm (0 = never slack)
    # Body-weight support of the passive pelvis_vertical DoF.
    bws_fraction: float = 1.0                    # share of the vertically moving weight carried, -
    bws_stiffness_n_m: float = 2000.0            # support spring, N/m
    bws_damping_n_s_m: float = 400.0             # support damper, N s/m
    # Wearer.
    wearer_enabled: bool = True                  # False: no wearer bodies' torques (legs still attached)
    wearer_mass_kg: float = 75.0                 # body mass M, kg (thesis §5: subjects 68-82 kg)
    walking_speed_m_s: float = 0.8333            # treadmill speed, 3 km/h as in thesis §5.3, m/s
    weakness_left: float = 0.0                   # 0 healthy .. 1 paralysed, -
    weakness_right: float = 0.0                  # 0 healthy .. 1 paralysed, -
    stride_time_cv: float = 0.02                 # stride-time coefficient of variation, -
    cuff_stiffness_nm_rad: float = 800.0         # cuff spring per joint, Nm/rad
    cuff_damping_nms_rad: float = 8.0            # cuff damper per joint, Nm s/rad
    wearer_kp_nm_rad: float = 400.0              # gait-controller stiffness, Nm/rad
    wearer_kd_nms_rad: float = 40.0              # gait-controller damping, Nm s/rad
    wearer_hip_limit_nm: float = 120.0           # hip flexion voluntary torque limit, Nm
    wearer_knee_limit_nm: float = 100.0          # knee voluntary torque limit, Nm
    wearer_abduction_limit_nm: float = 80.0      # hip ab/ad voluntary torque limit, Nm

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name in _BOOLS:
                if not isinstance(v, bool):
                    raise ValueError(f'{f.name} must be a bool, got {v!r}')
            elif isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f'{f.name} must be a finite number, got {v!r}')
        positive = ('timestep_s', 'hip_knee_stiffness_nm_rad', 'motor_torque_limit_nm',
                    'motor_velocity_limit_rad_s', 'drive_substep_s', 'drive_p_nms_rad', 'wearer_mass_kg',
                    'cuff_stiffness_nm_rad', 'wearer_hip_limit_nm', 'wearer_knee_limit_nm',
                    'wearer_abduction_limit_nm')
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        for f in fields(self):
            if f.name not in _BOOLS and f.name not in positive and getattr(self, f.name) < 0.0:
                raise ValueError(f'{f.name} must be >= 0, got {getattr(self, f.name)}')
        if self.timestep_s > 0.002:
            raise ValueError(f'timestep_s must be <= 0.002 s (stiff SEA springs), got {self.timestep_s}')
        if self.drive_substep_s > self.timestep_s:
            raise ValueError(f'drive_substep_s must be <= timestep_s, got {self.drive_substep_s}')
        for name in ('weakness_left', 'weakness_right', 'bws_fraction'):
            if getattr(self, name) > 1.0:
                raise ValueError(f'{name} must be in [0, 1], got {getattr(self, name)}')
        if self.walking_speed_m_s > 2.0:
            raise ValueError(f'walking_speed_m_s must be in [0, 2] m/s, got {self.walking_speed_m_s}')
        if 0.0 < self.static_friction_nm < self.coulomb_friction_nm:
            raise ValueError(f'static_friction_nm must be 0 or >= coulomb_friction_nm '
                             f'({self.coulomb_friction_nm}), got {self.static_friction_nm}')
        if self.stride_time_cv > 0.2:
            raise ValueError(f'stride_time_cv must be in [0, 0.2], got {self.stride_time_cv}')
