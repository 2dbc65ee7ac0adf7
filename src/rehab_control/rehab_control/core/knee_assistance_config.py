"""Configuration of the knee assistance controller (report §3.2.2, §4.1).

Defaults equal the true parameters of rehab_sim.core.knee_sim_config (assumption: the
orthosis arm and the wearer's shank are known; in practice they come from the §4.1.3
characterisation and anthropometric tables).

Force-loop gains, tuned against the simulator (cuff 800 N m/rad, orthosis 0.79 kg m^2,
seed filter tau = 1/Bp = 0.05 s, i.e. a 3.2 Hz corner: the report's "Bp = 20 Hz" used as
tau = 1/20 s in App. [5]): kp = 2 (the report's Fig. 4.11 value), ki = 15 1/s. At 0.6 Hz,
+-25 deg the RMS interaction force falls from 10.5 N (off) to about 2.4 N; kp = 2 with
ki = 40 1/s oscillates, so ki = 15 keeps a factor of about 2.5 in integral gain. No
inertia feed-forward is used (the seed's structure sufficed).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
import math

KNEE_MODES = ('off', 'transparent', 'assist')


def check_assist_gain(gain: float) -> float:
    """Return gain if K in [0, 1) (report eq. (3.8)), else raise ValueError."""
    if not isinstance(gain, (int, float)) or not math.isfinite(gain) or not 0.0 <= gain < 1.0:
        raise ValueError(f'assist_gain must be in [0, 1), got {gain!r}')
    return float(gain)


def check_mode(mode: str) -> str:
    """Return mode if it is one of KNEE_MODES, else raise ValueError."""
    if mode not in KNEE_MODES:
        raise ValueError(f'mode must be one of {KNEE_MODES}, got {mode!r}')
    return mode


@dataclass(frozen=True)
class KneeAssistanceConfig:
    """Knee assistance controller parameters (units in the field names)."""

    sample_time_s: float = 0.001           # nominal sample time (first sample, bad dt), s
    torque_limit_nm: float = 50.0          # output clamp, N m (report ch. 1.2)
    torque_rate_limit_nm_s: float = 500.0  # output rate limit, N m/s
    cuff_lever_arm_m: float = 0.3          # force sensor lever arm, m (torque = F l)
    gravity_m_s2: float = 9.81             # g, m/s^2
    # Orthosis arm compensation (report §4.1.3).
    arm_mass_kg: float = 1.5               # arm mass, kg
    arm_com_m: float = 0.2                 # arm COM distance, m
    friction_extension_nm: float = 1.5     # dry friction compensated for theta' > 0, N m
    friction_flexion_nm: float = 1.0       # dry friction compensated for theta' < 0, N m
    friction_band_rad_s: float = 0.1       # w+ = 5 Res_theta / T_s (Res_theta = 2e-5 rad, 1 ms), rad/s
    # Force loop (report §4.1.2, §4.1.4).
    force_filter_tau_s: float = 0.05       # tau = 1/Bp with Bp = 20 (report §4.1.2, App. [5]), s
    force_kp: float = 2.0                  # proportional gain, N m per N m of cuff torque, -
    force_ki_1_s: float = 15.0             # integral gain, N m per (N m s) of cuff torque, 1/s
    integrator_limit_nm: float = 15.0      # anti-windup bound of the integral term, N m
    # Wearer model of report eq. (3.7) (defaults: simulator truth, an assumption).
    wearer_inertia_kgm2: float = 4.0 * 0.5 ** 2 / 3.0  # I about the knee, kg m^2
    wearer_mass_kg: float = 4.0            # m, kg
    wearer_com_m: float = 0.25             # l, m
    wearer_damping_nms_rad: float = 0.2    # b, N m s/rad
    assist_gain: float = 0.0               # K in [0, 1) of report eq. (3.8), -
    mode: str = 'off'                      # initial mode: 'off' | 'transparent' | 'assist'

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name == 'mode':
                continue
            if not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f'{f.name} must be a finite number, got {v!r}')
        for name in ('sample_time_s', 'torque_limit_nm', 'torque_rate_limit_nm_s',
                     'cuff_lever_arm_m', 'friction_band_rad_s', 'force_filter_tau_s',
                     'wearer_inertia_kgm2', 'wearer_mass_kg', 'wearer_com_m'):
            if getattr(self, name) <= 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        for name in ('gravity_m_s2', 'arm_mass_kg', 'arm_com_m', 'friction_extension_nm',
                     'friction_flexion_nm', 'force_kp', 'force_ki_1_s', 'integrator_limit_nm',
                     'wearer_damping_nms_rad'):
            if getattr(self, name) < 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        check_assist_gain(self.assist_gain)
        check_mode(self.mode)
