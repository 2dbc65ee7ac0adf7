"""Parameters of the simulated ("true") SEA plant, with LOPES defaults.

Implements the parameter set of thesis eq. (2.3) (J_A, K, viscous friction v) plus the
drive's inner PI motor-velocity loop of thesis eq. (2.5)/(2.7) (P_i, I_i), which on LOPES
is closed inside the drive amplifier ("inner velocity loop in the PWM", thesis §2.4.1).

Source of each default (thesis App. A, Table A.2 and §2.4.1):

- J_A = 0.13 kg m^2 for hip f/e, knee f/e, hip ab/ad (Table A.2, reflected to the joint).
- K = 2 k_s r_d^2: 155 Nm/rad hip/knee, 2*57.2e3*0.047^2 = 252.7 Nm/rad ab/ad (Table A.2).
- v = 4 Nm/(rad/s): "measured average viscous friction" (§2.4.1), used as hardware default.
- P_i = 5 Nm/(rad/s), I_i = P_i/3 (§2.4.1 "integrator gains at 1/3").
- T_d = 0: the drive measures motor velocity directly ("inner velocity loop in the PWM",
  §2.4.1, "the inner phase delay vanishes, T_d ~ 0", §2.2.2). T_d > 0 gives the velocity of
  eq. (2.7) from a first-order filtered derivative, s/(T_d s + 1) of the motor angle.

Assumptions (NOT from the source, which gives no limits, see spec §6 item 9):

- Motor torque limit 40 Nm (joint side): calibrated so that tracking a 5 Nm spring-torque
  sine at 16 Hz needs |tau_A| = 5 * |J_A s^2 + v s + K| / K ~= 40 Nm, matching the thesis
  remark that "motor saturation prohibits amplitudes larger than 5 Nm at this frequency".
- Motor velocity limit 14 rad/s (joint side) = 567 W DoF power / 40 Nm (Table A.2 power).
- Pelvis translations (units N, m, kg instead of Nm, rad, kg m^2): m_A 1.2 kg (L/R) and
  2.3 kg (B/F) from Table A.2; stiffness 2 k_s = 7960 N/m for L/R (two-spring reading of
  Table A.2) and the same, assumed, for B/F (no data); v, P_i, I_i and the limits scaled by
  m_A / J_A so the drive loop has the same time constant as on the rotary joints.

Non-ideal transmission (spec SEA-P4), all OFF by default and all NOT from the source (the
thesis names "high friction and stick-slip in the Bowden cables, as well as play in the
transmission" (§2.1) and peak torques "probably due to backlash and stick-slip" (§2.4.1) but
gives no values; App. A: motor -> Bowden cable -> pre-tensioned spring pair -> joint):

- coulomb_friction_nm / static_friction_nm: motor-side Coulomb friction (the cable friction
  lumped at the motor) with an optional higher breakaway (static) level -> stick-slip.
- backlash_rad: total play width b between motor and spring (zero-torque band |d| <= b/2).
- cable_stiffness_nm_per_rad: massless Bowden-cable compliance in series with the spring
  (math.inf = rigid cable).
- spring_preload_deflection_rad: deflection at which one of the two pre-tensioned antagonistic
  springs goes slack, beyond which the stiffness drops to K/2 (math.inf = never).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Tuple

LOAD_PRESCRIBED = "prescribed"
LOAD_INERTIA = "inertia"

LOPES_JOINT_NAMES: Tuple[str, ...] = (
    "pelvis_forward", "pelvis_sideways",
    "left_hip_abduction", "left_hip_flexion", "left_knee_flexion",
    "right_hip_abduction", "right_hip_flexion", "right_knee_flexion",
)


def _positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def _nonnegative(name: str, value: float) -> None:
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")


@dataclass(frozen=True)
class SeaJointParams:
    """Physical and drive parameters of one SEA joint (thesis eq. (2.3), (2.5)).

    Units are for a rotary joint; a translational SEA uses N, m, kg in the same fields.
    """

    motor_inertia_kg_m2: float = 0.13            # J_A, reflected to the joint
    spring_stiffness_nm_per_rad: float = 155.0   # K = 2 k_s r_d^2
    motor_viscous_nm_s_per_rad: float = 4.0      # v, motor side
    drive_p_nm_s_per_rad: float = 5.0            # P_i of the drive velocity PI
    drive_i_nm_per_rad: float = 5.0 / 3.0        # I_i of the drive velocity PI
    drive_velocity_filter_s: float = 0.0         # T_d of eq. (2.7); 0: w_A used directly
    motor_torque_limit_nm: float = 40.0          # |tau_A| max (assumed)
    motor_velocity_limit_rad_s: float = 14.0     # |omega_A,ref| max in the drive (assumed)
    load_model: str = LOAD_PRESCRIBED            # "prescribed" (angle input) or "inertia"
    load_inertia_kg_m2: float = 0.0              # J_e, used when load_model == "inertia"
    load_viscous_nm_s_per_rad: float = 0.0       # load-side damping, "inertia" only
    # non-ideal transmission, spec SEA-P4: NOT from the source, off by default
    coulomb_friction_nm: float = 0.0             # motor-side kinetic Coulomb friction, Nm
    static_friction_nm: float = 0.0              # breakaway friction, Nm (0: = Coulomb level)
    backlash_rad: float = 0.0                    # total play width between motor and spring
    cable_stiffness_nm_per_rad: float = math.inf  # Bowden cable in series (inf = rigid)
    spring_preload_deflection_rad: float = math.inf  # one spring slack beyond this (inf = never)

    @property
    def has_transmission_effects(self) -> bool:
        """True if any SEA-P4 non-ideality (friction, play, cable, preload) is enabled."""
        return (self.coulomb_friction_nm > 0.0 or self.static_friction_nm > 0.0
                or self.backlash_rad > 0.0 or math.isfinite(self.cable_stiffness_nm_per_rad)
                or math.isfinite(self.spring_preload_deflection_rad))

    def __post_init__(self) -> None:
        _positive("motor_inertia_kg_m2", self.motor_inertia_kg_m2)
        _positive("spring_stiffness_nm_per_rad", self.spring_stiffness_nm_per_rad)
        _nonnegative("motor_viscous_nm_s_per_rad", self.motor_viscous_nm_s_per_rad)
        _nonnegative("drive_p_nm_s_per_rad", self.drive_p_nm_s_per_rad)
        _nonnegative("drive_i_nm_per_rad", self.drive_i_nm_per_rad)
        _nonnegative("drive_velocity_filter_s", self.drive_velocity_filter_s)
        _positive("motor_torque_limit_nm", self.motor_torque_limit_nm)
        _positive("motor_velocity_limit_rad_s", self.motor_velocity_limit_rad_s)
        if self.load_model not in (LOAD_PRESCRIBED, LOAD_INERTIA):
            raise ValueError(
                f"load_model must be '{LOAD_PRESCRIBED}' or '{LOAD_INERTIA}', "
                f"got {self.load_model!r}")
        _nonnegative("load_inertia_kg_m2", self.load_inertia_kg_m2)
        _nonnegative("load_viscous_nm_s_per_rad", self.load_viscous_nm_s_per_rad)
        _nonnegative("coulomb_friction_nm", self.coulomb_friction_nm)
        _nonnegative("static_friction_nm", self.static_friction_nm)
        if 0.0 < self.static_friction_nm < self.coulomb_friction_nm:
            raise ValueError("static_friction_nm must be 0 or >= coulomb_friction_nm, got "
                             f"{self.static_friction_nm!r} < {self.coulomb_friction_nm!r}")
        _nonnegative("backlash_rad", self.backlash_rad)
        for name in ("cable_stiffness_nm_per_rad", "spring_preload_deflection_rad"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0.0):   # inf allowed (= off)
                raise ValueError(f"{name} must be > 0 (math.inf = off), got {value!r}")
        if self.load_model == LOAD_INERTIA and self.load_inertia_kg_m2 <= 0.0:
            raise ValueError(
                "load_inertia_kg_m2 must be > 0 when load_model is 'inertia', "
                f"got {self.load_inertia_kg_m2!r}")


@dataclass(frozen=True)
class SeaPlantConfig:
    """Plant configuration: one SeaJointParams per joint and the integration step.

    The drive PI and the mechanics are integrated at substep_s (default 0.1 ms = 10 kHz,
    i.e. 10 substeps per 1 ms controller tick). The fastest continuous mode of the LOPES
    loop is |s| ~ 80 rad/s (J_A s^2 + (v+P_i) s + K(1+P_i P_o)), so omega*h ~ 0.008 and
    the semi-implicit Euler error is far below the test tolerances; the drive's own
    sampling rate is not given in the source, we take the substep rate for it.
    """

    joints: Tuple[SeaJointParams, ...] = (SeaJointParams(),)
    substep_s: float = 1e-4    # integration and drive-PI step, s

    def __post_init__(self) -> None:
        if len(self.joints) < 1:
            raise ValueError(f"joints must hold at least one SeaJointParams, got {self.joints!r}")
        for j in self.joints:
            if not isinstance(j, SeaJointParams):
                raise ValueError(f"joints must hold SeaJointParams, got {type(j).__name__}")
        _positive("substep_s", self.substep_s)
        if self.substep_s > 1e-3:
            raise ValueError(f"substep_s must be <= 0.001 s, got {self.substep_s!r}")


def stiffness_from_springs(k_s_n_per_m: float, r_d_m: float) -> float:
    """Rotational stiffness of two antagonistic springs on a disc, App. A: K = 2 k_s r_d^2.

    Args:
        k_s_n_per_m: spring constant of one compression spring, N/m.
        r_d_m: disc radius, m.
    Returns:
        K in Nm/rad.
    """
    return 2.0 * k_s_n_per_m * r_d_m ** 2


def lopes_joint_params(load_model: str = LOAD_PRESCRIBED,
                       viscous_scale: float = 1.0) -> Tuple[SeaJointParams, ...]:
    """LOPES defaults for the 8 actuated DoFs in LOPES_JOINT_NAMES order (Table A.2).

    Args:
        load_model: "prescribed" (coupled to an external joint angle) for all joints.
        viscous_scale: multiplies the motor viscous friction (0 gives the v = 0 model).
    Returns:
        Tuple of 8 SeaJointParams.
    """
    j_a = 0.13
    hip_knee = SeaJointParams(
        spring_stiffness_nm_per_rad=stiffness_from_springs(35.1e3, 0.047),
        motor_viscous_nm_s_per_rad=4.0 * viscous_scale, load_model=load_model)
    abad = SeaJointParams(
        spring_stiffness_nm_per_rad=stiffness_from_springs(57.2e3, 0.047),
        motor_viscous_nm_s_per_rad=4.0 * viscous_scale, load_model=load_model)

    def pelvis(mass_kg: float) -> SeaJointParams:
        r = mass_kg / j_a
        return SeaJointParams(
            motor_inertia_kg_m2=mass_kg, spring_stiffness_nm_per_rad=2.0 * 3.98e3,
            motor_viscous_nm_s_per_rad=4.0 * r * viscous_scale,
            drive_p_nm_s_per_rad=5.0 * r, drive_i_nm_per_rad=5.0 * r / 3.0,
            motor_torque_limit_nm=40.0 * r, motor_velocity_limit_rad_s=14.0 / r,
            load_model=load_model)

    return (pelvis(2.3), pelvis(1.2), abad, hip_knee, hip_knee, abad, hip_knee, hip_knee)
